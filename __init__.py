"""shadebench: the real-time shading methods of Romanyuk (2009) against Mitsuba 3 references.

The Python API (:mod:`shadebench.api`), for notebooks and scripts::

    import shadebench
    shadebench.methods()                        # the registered methods (a DataFrame)
    shadebench.scenes()                         # the scene corpus
    shadebench.score("phong", scenes=["sphere-low"])   # records, as `score --json`
    shadebench.render("phong", "sphere-low")    # one frame, (H, W, 3)
    shadebench.claim("C-B7d")                   # one thesis claim (a ClaimResult; .to_dict())
    shadebench.conformance.check(method)        # the conformance suite on your method

    @shadebench.register_method("my-grey", family="demo", description="one grey")
    def my_grey(scene, raster, out):            # defined in a notebook cell: scored as any
        out[raster.ids >= 0] = 0.5
    shadebench.score("my-grey", scenes=["sphere-low", "torus"])   # indexed by (method, scene)

Sub-packages (the repository's top-level folders), imports pointing down only::

    shadebench.cli, shadebench.reporting     commands; tables, plots, HTML
    shadebench.api, .conformance           the Python API
    shadebench.evaluation                  metrics, runner, claims
    shadebench.renderer | .references      methods + method registry | Mitsuba
    shadebench.core                        scene specs, corpus, geometry, image I/O, caches
"""
import os as _os
import sysconfig as _sysconfig

__version__ = "0.1.0"

# An installed package (under site-packages) keeps Numba's compiled kernels in the user's
# cache, not beside its modules: a run writes nothing into the installation. A checkout keeps
# them in its __pycache__ folders, Numba's default. Either way $NUMBA_CACHE_DIR wins.
if _os.path.realpath(__file__).startswith(_os.path.realpath(_sysconfig.get_paths()["purelib"]) + _os.sep):
    _os.environ.setdefault("NUMBA_CACHE_DIR", _os.path.join(
        _os.environ.get("SHADEBENCH_CACHE") or _os.path.join(_os.path.expanduser("~"), ".cache", "shadebench"),
        "numba"))
__all__ = ["score", "claim", "methods", "scenes", "render", "conformance", "register_method"]


def __getattr__(name):  # the API imports numpy, pandas, numba... only when first used
    if name in ("score", "claim", "methods", "scenes", "render", "register_method"):
        from shadebench import api
        return getattr(api, name)
    if name == "conformance":
        import importlib
        return importlib.import_module("shadebench.conformance")
    raise AttributeError(f"module 'shadebench' has no attribute {name!r}")


def __dir__():
    return sorted({n for n in globals() if not n.startswith("_") or n.startswith("__")} | set(__all__))
