"""Which triangle Mitsuba sees at each pixel centre, numbered as the rasteriser numbers them
(objects in scene order, each mesh's faces in order), so that a score can tell a visibility
tie from a shading error.

Where two renderers disagree only on *which* triangle a pixel centre sees (a centre exactly on
an edge shared by two faces, e.g. the edges of a cube seen face-on: the rasteriser's fill rule
gives the pixel to one face, Mitsuba's watertight ray test may return the other face, seen at
grazing incidence, or miss), the pixel's colour differs although both shade correctly. The
reference's own camera rays (the same sensor, one sample at the pixel centre) are rendered
with Mitsuba's ``aov`` integrator, ``shape_index`` and ``prim_index``: the shape index is the
shape's registry index (:func:`mitsuba.ShapePtr` reinterpreted as an integer, not its position
in the scene), mapped back to the object through ``scene.shapes()``.

The map is cached beside the references, keyed by the local reference's key.
"""
from __future__ import annotations

import os

import numpy as np

from shadebench.core.cache import cache_dir, note_read, unreadable
from shadebench.core.geometry import scene_meshes
from shadebench.references.mitsuba_setup import load_mitsuba
from shadebench.references.translate import scene_dict


def visible_triangles(spec, log=print, use_cache: bool = True) -> np.ndarray:
    """``(H, W)`` int64: the index of the triangle (over all objects, in scene order) that
    Mitsuba's camera ray through each pixel centre hits first, -1 where it hits nothing."""
    from shadebench.references.render import reference_key
    key, _ = reference_key(spec, 1, log)
    path = cache_dir("references") / f"{spec.name}-{key}-visible.npy"
    if use_cache and path.exists():
        note_read(path)
        try:
            return np.load(path)
        except (OSError, ValueError, EOFError) as e:
            unreadable(path, e, "rendering it again")
    mi = load_mitsuba(log)
    import drjit as dr
    meshes = scene_meshes(spec)
    d = scene_dict(mi, spec, meshes, 1)
    d["integrator"] = {"type": "aov", "aovs": "si:shape_index,pi:prim_index"}
    scene = mi.load_dict(d)
    img = np.array(mi.render(scene, spp=1), dtype=np.float64)
    shape_idx = np.rint(img[..., 0]).astype(np.int64)  # 0: no hit
    prim_idx = np.rint(img[..., 1]).astype(np.int64)
    offsets = np.cumsum([0] + [len(m.faces) for m in meshes])
    shapes = scene.shapes()
    registry = np.array(dr.reinterpret_array(mi.UInt32, mi.ShapePtr(shapes)), dtype=np.int64)
    objects = np.array([int(s.id().rsplit("_", 1)[1]) for s in shapes], dtype=np.int64)
    lookup = np.full(max(int(registry.max()), int(shape_idx.max())) + 1, -1, dtype=np.int64)
    lookup[registry] = offsets[objects]
    base = lookup[shape_idx]
    out = np.where((shape_idx > 0) & (base >= 0), base + prim_idx, -1)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npy")  # one per process: two runs may race
    np.save(tmp, out)
    os.replace(tmp, path)
    return out
