"""The method contracts, stated once: what a method of each kind receives and returns.

A method is a plain function; these :class:`typing.Protocol` classes are its signature, for
readers and type checkers. The registry (:data:`renderer.registry.KINDS`) maps each kind to
its protocol and reads a registered function's parameters after the positional ones as its
``--param`` defaults.

- **frame** (chapters 2-4): ``shade(scene, raster, out, **params) -> None``.

  - ``scene``: :class:`~shadebench.renderer.scene_arrays.SceneArrays`, the scene as arrays
    (per-vertex world positions and normals, per-triangle material, lights, camera).
  - ``raster``: :class:`~shadebench.renderer.raster.spans.Raster`, the raster pass's output:
    ``ids[y, x]`` (the visible triangle, -1 where none), the spans of each triangle and the
    per-pixel interpolation inputs.
  - ``out``: ``float64 (height, width, 3)``, zeroed; the method writes linear RGB radiance
    into ``out[y, x]`` for every pixel with ``ids[y, x] >= 0`` and nothing else. It may write
    nothing but ``out``: the runner makes what it passes read-only or checks it afterwards
    (``evaluation/runner/isolation.py``).

- **primitive** (chapter 5): ``draw(prims, **params) -> Fragments``.

  - ``prims``: a built :class:`~shadebench.core.primitive_sets.Primitives` set (lines, circles,
    conics, curves or triangles, by its ``kind``).
  - returns :class:`~shadebench.core.primitive_sets.Fragments`: ``pid, x, y, v`` per fragment
    (the primitive, the pixel, the intensity in [0, 1]).

- **primitive kernel** (optional, a primitive method's ``kernel=``): ``kernel(data, width,
  **params) -> (compiled function, its arguments, fragment capacity)``: what the speed
  tables time (:func:`shadebench.renderer.primitives.fragments.run_kernel`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Protocol

if TYPE_CHECKING:  # the argument types, for readers and type checkers only
    import numpy as np

    from shadebench.core.primitive_sets import Fragments, Primitives
    from shadebench.renderer.raster.spans import Raster
    from shadebench.renderer.scene_arrays import SceneArrays


class FrameMethod(Protocol):
    """``shade(scene, raster, out, **params) -> None``: writes ``out[y, x]`` where
    ``raster.ids[y, x] >= 0``, nothing else."""

    def __call__(self, scene: "SceneArrays", raster: "Raster", out: "np.ndarray", **params: Any) -> None: ...


class PrimitiveMethod(Protocol):
    """``draw(prims, **params) -> Fragments``: the pixels of every primitive of ``prims``."""

    def __call__(self, prims: "Primitives", **params: Any) -> "Fragments": ...


class PrimitiveKernel(Protocol):
    """``kernel(data, width, **params) -> (function, arguments, capacity)``: the compiled
    kernel a primitive method's speed rows time."""

    def __call__(self, data: "np.ndarray", width: int, **params: Any) -> tuple[Callable, tuple, int]: ...


# kind -> (its protocol, the number of positional arguments before the parameters)
CONTRACTS: dict[str, tuple[type, int]] = {"frame": (FrameMethod, 3), "primitive": (PrimitiveMethod, 1)}


def signature(kind: str) -> str:
    """The call signature of ``kind`` in words, e.g. ``shade(scene, raster, out, **params) -> None``."""
    return (CONTRACTS[kind][0].__doc__ or "").split("``")[1]
