"""shadebench: the real-time shading methods of Romanyuk (2009) against Mitsuba 3 references.

Sub-packages (the repository's top-level folders), imports pointing down only::

    shadebench.cli, shadebench.reports     commands; tables, plots, HTML
    shadebench.evaluation                  metrics, runner, claims
    shadebench.renderer | .references      methods + method registry | Mitsuba
    shadebench.core                        scene specs, corpus, geometry, image I/O, caches
"""
__version__ = "0.1.0"
