"""The registry of 2-D primitive methods (chapter 5: lines, circles, curves, edges).

A sibling of :mod:`shadebench.renderer.registry` with the same record
(:class:`~shadebench.renderer.registry.MethodInfo`: name, thesis IDs, family, parameters,
``needs``) but another signature, so that the 3-D runner, report and conformance suite,
which iterate ``methods()``, never meet a method they cannot call:

    draw(prims, raster=None, out=None, **params) -> Fragments

``prims`` is a built :class:`shadebench.core.primitives.Primitives`; the method returns
the pixels of every primitive (``Fragments``: ``pid, x, y, v``). ``raster`` and ``out`` are
unused (2-D methods make their own pixels); they keep the registry's convention that
parameters follow three positional arguments. ``needs`` names what the set must provide
(``PrimitiveSet.provides``: ``primitives`` and its kind ``line``, ``circle``, ``conic``,
``triangles``, and ``curve`` for circles and conics). Methods are the modules of
:mod:`shadebench.renderer.methods` that call :func:`register_primitive_method`.
"""
from __future__ import annotations

from shadebench.renderer.registry import MethodInfo, RegistryError, _defaults, _load_all

_PRIMITIVE_METHODS: dict[str, MethodInfo] = {}


def register_primitive_method(name: str, *, thesis_ids=(), family: str, description: str,
                              needs=("primitives",)):
    def deco(fn):
        if name in _PRIMITIVE_METHODS and _PRIMITIVE_METHODS[name].shade.__qualname__ != fn.__qualname__:
            raise RegistryError(f"primitive method {name!r} registered twice")
        _PRIMITIVE_METHODS[name] = MethodInfo(name, fn, tuple(thesis_ids), family, description,
                                              None, _defaults(fn), tuple(needs))
        return fn
    return deco


def primitive_methods() -> dict[str, MethodInfo]:
    _load_all()
    return dict(_PRIMITIVE_METHODS)


def get_primitive_method(name: str) -> MethodInfo:
    _load_all()
    if name not in _PRIMITIVE_METHODS:
        raise RegistryError(f"unknown primitive method {name!r}; registered: "
                            f"{', '.join(sorted(_PRIMITIVE_METHODS))}")
    return _PRIMITIVE_METHODS[name]
