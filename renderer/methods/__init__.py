"""Method registrations, one file per family (chapters 2-5). Every module in this package
registers its methods with :func:`shadebench.renderer.registry.register_method` when
imported; the registry imports them all, so adding a method means adding a module here (or
passing ``module:object`` to the CLI). Kernels live in the concept packages beside this one
(``raster``, ``shading``, ``texture``, ``primitives``); these modules only register."""
