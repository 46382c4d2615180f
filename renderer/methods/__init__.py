"""Shading methods. Every module in this package registers its methods with
:func:`evaluation.claims.registry.register_method` when imported; the registry imports them all,
so adding a method means adding a module here (or passing ``module:object`` to the CLI)."""
