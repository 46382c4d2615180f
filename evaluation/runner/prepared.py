"""A scene ready for any frame method: its meshes, the kernels' arrays and the shared raster
pass, memoised per process (the runner, the timing processes and the analyses share it)."""
from __future__ import annotations

from dataclasses import dataclass

from shadebench.core.geometry import normals_sources, scene_meshes
from shadebench.core.lru import BoundedMemo
from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster


@dataclass
class Prepared:
    """A scene ready for any method: its ``spec``, the kernels' arrays (``scene``:
    :class:`~shadebench.renderer.scene_arrays.SceneArrays`), the shared ``raster`` pass
    (:class:`~shadebench.renderer.raster.spans.Raster`), the raster pass's time and the
    triangle count (``raster_ms``: NaN until the scene is timed,
    :mod:`evaluation.runner.frame_timing`). :func:`prepare` memoises it per scene."""
    spec: object
    scene: SceneArrays
    raster: object
    raster_ms: float
    triangles: int
    normals: str = "recipe"  # where the meshes' normals came from (core.geometry.normals_sources)


_PREPARED = BoundedMemo(max_items=6, max_bytes=200 * 2**20)


def prepare(spec) -> Prepared:
    """Meshes, scene arrays and the raster pass of ``spec`` (memoised per process: the most
    recent scenes, up to about 200 MB)."""
    key = spec.hash
    hit = _PREPARED.get(key)
    if hit is not None:
        return hit
    meshes = scene_meshes(spec)
    scene = SceneArrays.from_spec(spec, meshes)
    raster = prepare_raster(scene)
    prep = Prepared(spec, scene, raster, float("nan"), sum(m.triangle_count for m in meshes),
                    normals_sources(meshes))
    _PREPARED.put(key, prep)
    return prep


def forget(spec) -> None:
    """Drop ``spec``'s meshes and raster pass from the memos (a very large scene used once)."""
    from shadebench.core import geometry
    _PREPARED.pop(spec.hash)
    geometry.forget_meshes(spec)


