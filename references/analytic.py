"""The smooth object a scene's mesh approximates, for the ``surface`` reference kind.

Per scene object, with the object's own transform ``p' = R (s p) + t`` (``core/geometry.py``):

- ``icosphere`` (radius ``r``): Mitsuba's analytic ``sphere``, ``to_world = [R s | t] S(r)``;
- ``cylinder`` (radius ``r``, height ``h``, axis z, centred): Mitsuba's analytic open
  ``cylinder`` from ``z = -h/2`` to ``h/2`` plus two analytic ``disk`` caps (outward normals:
  the mesh's caps are hard-edged, split-normal faces);
- ``torus`` and ``bumpy`` (no analytic primitive), and any object with a non-uniform scale:
  the same recipe at a much higher density (:data:`DENSE`; the torus recipe has exact
  normals, the dense bumpy sphere gets its exact normals here), whose own error is shown by a
  convergence series (:func:`dense_geometry` at each level of :data:`SERIES`, scored in
  ``evaluation/analysis/error_budget.py``);
- ``mesh`` files have no smooth counterpart: :class:`SurfaceUnavailable`.

Camera, lights, materials, integrator and sampling points are the ``local`` reference's.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from shadebench.core.geometry import rotation_matrix, build_mesh

# densification of the recipes without an analytic primitive: (parameter, finest value)
DENSE = {"torus": {"major_sections": 32, "minor_sections": 32},   # multipliers
         "bumpy": {"subdivisions": 4},                              # added levels
         "icosphere": {"subdivisions": 3},                          # (non-uniform scale only)
         "cylinder": {"sections": 16}}
# the convergence series: the finest level is the reference, the coarser ones show its error
# (finest: torus 2.4 M, bumpy 1.3 M triangles; trimesh's icosphere breaks down beyond that.
# The series shows how far Phong's NMSE against them still moves per level at the end.)
SERIES = {"torus": (2, 4, 8, 16, 32), "bumpy": (0, 1, 2, 3, 4), "icosphere": (1, 2, 3),
          "cylinder": (2, 4, 8, 16)}


class SurfaceUnavailable(ValueError):
    """The object has no analytic shape and no dense version (e.g. a mesh file)."""


def _object_matrix(obj) -> tuple[np.ndarray, np.ndarray]:
    tf = obj.transform
    s = np.broadcast_to(np.asarray(tf.get("scale", 1.0), dtype=float), (3,))
    m = np.eye(4)
    m[:3, :3] = rotation_matrix(tf.get("rotate_deg", (0, 0, 0))) * s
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


def _bumpy_exact_normals(obj, mesh):
    """The dense bumpy mesh with the surface's exact normals: for ``p = r(u) u``,
    ``r = R (1 + d(u))``, ``n ~ u - grad_S d / (1 + d)`` with ``grad_S d = g - (g.u) u`` and
    ``g = a mean_k f_k w_k cos(f_k u.w_k + phi_k)`` (the recipe's ``d``, same random draws as
    ``core/geometry._bumpy``), transformed like ``build_mesh`` does (``R n / s``)."""
    from shadebench.core.geometry import Mesh
    g = obj.geometry
    rng = np.random.default_rng(int(g.get("seed", 7)))
    k = int(g.get("waves", 6))
    w = rng.normal(size=(k, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    freq = rng.uniform(2.0, float(g.get("max_frequency", 4.0)), size=k)
    phase = rng.uniform(0, 2 * np.pi, size=k)
    m, s = _object_matrix(obj)
    rot = m[:3, :3] / s
    local = (mesh.vertices - m[:3, 3]) @ rot / s  # back to object space
    u = local / np.linalg.norm(local, axis=1, keepdims=True)
    arg = u @ w.T * freq + phase
    a = float(g.get("amplitude", 0.12))
    d = a * np.sin(arg).mean(axis=1)
    grad = a * (np.cos(arg) * freq) @ w / k
    grad_s = grad - (grad * u).sum(1, keepdims=True) * u
    n = u - grad_s / (1 + d)[:, None]
    n = (n / s) @ rot.T
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return Mesh(mesh.vertices, mesh.faces, n.astype(np.float32).astype(np.float64))


def dense_mesh(obj, level=None):
    """The world-space dense mesh of :func:`dense_object` (bumpy: with its exact normals)."""
    mesh = build_mesh(dense_object(obj, level))
    return _bumpy_exact_normals(obj, mesh) if obj.geometry["kind"] == "bumpy" else mesh


def dense_triangles(obj, level=None) -> int:
    """Triangle count of :func:`dense_object` without building it (the recipes' formulas:
    icosphere 20 4^s, torus 2 M m, cylinder 4 sections)."""
    g = dense_object(obj, level).geometry
    kind = g["kind"]
    if kind in ("icosphere", "bumpy"):
        return 20 * 4 ** int(g["subdivisions"])
    if kind == "torus":
        return 2 * int(g["major_sections"]) * int(g["minor_sections"])
    return 4 * int(g["sections"])


def is_analytic(obj) -> bool:
    """Whether scene object ``obj`` has an analytic Mitsuba counterpart: an ``icosphere`` or
    ``cylinder`` under a uniform scale."""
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
    """One line per object of ``spec`` naming its ``surface`` reference shape: the analytic
    sphere or cylinder plus two disks, or the dense mesh and its triangle count."""
    out = []
    for obj in spec.objects:
        kind = obj.geometry["kind"]
        if is_analytic(obj):
            out.append(f"analytic {'sphere' if kind == 'icosphere' else 'cylinder + 2 disks'}")
        else:
            out.append(f"dense {kind} mesh, {dense_triangles(obj)} triangles")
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
            dense = dense_mesh(obj, level)
            d[f"object_{i}"] = _mesh(mi, f"object_{i}", dense, obj.material, bsdf_suffix=bsdf_suffix)
    return d
