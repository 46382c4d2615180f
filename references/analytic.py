"""The smooth object a scene's mesh approximates, for the ``surface`` reference kind.

Per scene object, with the object's own transform ``p' = R (s p) + t`` (``core/geometry.py``):

- ``icosphere`` (radius ``r``): Mitsuba's analytic ``sphere``, ``to_world = [R s | t] S(r)``;
- ``cylinder`` (radius ``r``, height ``h``, axis z, centred): Mitsuba's analytic open
  ``cylinder`` from ``z = -h/2`` to ``h/2`` plus two analytic ``disk`` caps (outward normals:
  the mesh's caps are hard-edged, split-normal faces);
- ``torus`` and ``bumpy`` (no analytic primitive), and any object with a non-uniform scale:
  the same recipe at a much higher density (:data:`DENSE`), whose own error is shown by a
  convergence series (:func:`dense_geometry` at each level of :data:`SERIES`, scored in
  ``evaluation/budget.py``);
- ``mesh`` files have no smooth counterpart: :class:`SurfaceUnavailable`.

Camera, lights, materials, integrator and sampling points are the ``local`` reference's.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from shadebench.core.geometry import _rotation, build_mesh

# densification of the recipes without an analytic primitive: (parameter, finest value)
DENSE = {"torus": {"major_sections": 16, "minor_sections": 16},   # multipliers
         "bumpy": {"subdivisions": 3},                              # added levels
         "icosphere": {"subdivisions": 3},                          # (non-uniform scale only)
         "cylinder": {"sections": 16}}
# the convergence series: the finest level is the reference, the coarser ones show its error
SERIES = {"torus": (2, 4, 8, 16), "bumpy": (0, 1, 2, 3), "icosphere": (1, 2, 3),
          "cylinder": (2, 4, 8, 16)}


class SurfaceUnavailable(ValueError):
    """The object has no analytic shape and no dense version (e.g. a mesh file)."""


def _object_matrix(obj) -> tuple[np.ndarray, np.ndarray]:
    tf = obj.transform
    s = np.broadcast_to(np.asarray(tf.get("scale", 1.0), dtype=float), (3,))
    m = np.eye(4)
    m[:3, :3] = _rotation(tf.get("rotate_deg", (0, 0, 0))) * s
    m[:3, 3] = np.asarray(tf.get("translate", (0, 0, 0)), dtype=float)
    return m, s


def _uniform(s) -> bool:
    return bool(np.all(np.abs(np.abs(s) - abs(s[0])) <= 1e-12 * abs(s[0])))


def dense_object(obj, level=None):
    """The object's recipe densified to ``level`` of :data:`SERIES` (default: the finest)."""
    g = dict(obj.geometry)
    kind = g["kind"]
    if kind not in DENSE:
        raise SurfaceUnavailable(f"geometry kind {kind!r} has no analytic shape and no dense version")
    level = SERIES[kind][-1] if level is None else level
    defaults = {"major_sections": 48, "minor_sections": 24, "subdivisions": 4 if kind == "bumpy" else 2,
                "sections": 32}
    for key in DENSE[kind]:
        base = int(g.get(key, defaults[key]))
        g[key] = base + level if key == "subdivisions" else base * level
    return dataclasses.replace(obj, geometry=g)


def is_analytic(obj) -> bool:
    _, s = _object_matrix(obj)
    return obj.geometry.get("kind") in ("icosphere", "cylinder") and _uniform(s)


def check_surface(spec) -> None:
    """Raise :class:`SurfaceUnavailable` naming the object when the scene has no surface."""
    for i, obj in enumerate(spec.objects):
        kind = obj.geometry.get("kind")
        if not is_analytic(obj) and kind not in DENSE:
            raise SurfaceUnavailable(
                f"scene {spec.name!r}, reference kind 'surface': objects[{i}] ({kind!r}"
                f"{' ' + str(obj.geometry.get('path')) if kind == 'mesh' else ''}) has no analytic"
                " shape and no dense version")


def surface_description(spec) -> list[str]:
    out = []
    for obj in spec.objects:
        kind = obj.geometry["kind"]
        if is_analytic(obj):
            out.append(f"analytic {'sphere' if kind == 'icosphere' else 'cylinder + 2 disks'}")
        else:
            dense = build_mesh(dense_object(obj))
            out.append(f"dense {kind} mesh, {dense.triangle_count} triangles")
    return out


def _shapes(mi, obj, bsdf: dict) -> list[dict]:
    m, _ = _object_matrix(obj)
    g = obj.geometry
    T = mi.ScalarTransform4f
    if g["kind"] == "icosphere":
        r = float(g.get("radius", 1.0))
        return [{"type": "sphere", "to_world": T(m @ np.diag([r, r, r, 1.0])), "bsdf": bsdf}]
    r, h = float(g.get("radius", 1.0)), float(g.get("height", 2.0))
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # rotate 180 deg about x: the disk's normal to -z

    def at(z):
        t = np.eye(4)
        t[2, 3] = z
        return t
    disk = np.diag([r, r, 1.0, 1.0])
    return [{"type": "cylinder", "p0": [0.0, 0.0, -h / 2], "p1": [0.0, 0.0, h / 2], "radius": r,
             "to_world": T(m), "bsdf": bsdf},
            {"type": "disk", "to_world": T(m @ at(h / 2) @ disk), "bsdf": bsdf},
            {"type": "disk", "to_world": T(m @ at(-h / 2) @ flip @ disk), "bsdf": bsdf}]


def surface_scene_dict(mi, spec, base: dict, level=None, bsdf_suffix: str = "") -> dict:
    """``base`` (the ``local`` scene dict of ``spec``) with every object replaced by its
    analytic shapes or its dense mesh (``level`` of the convergence series; None: finest;
    analytic objects ignore ``level``)."""
    from shadebench.references.translate import _mesh, bsdf_dict
    check_surface(spec)
    d = dict(base)
    for i, obj in enumerate(spec.objects):
        del d[f"object_{i}"]
        if is_analytic(obj):
            for j, shape in enumerate(_shapes(mi, obj, bsdf_dict(obj.material, bsdf_suffix))):
                d[f"object_{i}_{j}"] = shape
        else:
            dense = build_mesh(dense_object(obj, level))
            d[f"object_{i}"] = _mesh(mi, f"object_{i}", dense, obj.material, bsdf_suffix)
    return d
