"""Mesh recipes with texture coordinates (chapter 4's textured scenes).

Each recipe returns ``(vertices, faces, normals, uvs)``: ``uvs`` is ``(V, 2)``, one pair per
vertex (seams and hard edges are split vertices). ``uv_scale`` (default 1) multiplies the
texture coordinates, so a texture with ``wrap: repeat`` tiles that many times.

- ``plane``: the rectangle ``x in [-width/2, width/2]``, ``z in [-depth, 0]`` at ``y = 0``
  (normal ``+y``), cut into ``cells x cells`` squares of two triangles; ``u`` along ``x``,
  ``v`` along ``-z``, both in ``[0, 1] * uv_scale``.
- ``box``: an axis-aligned cube of edge ``size`` centred at the origin, 24 vertices (each
  face its own four, flat normals), each face mapped to ``[0, 1]^2``, upright when seen from
  outside.
- ``uvsphere``: a latitude-longitude sphere (``rings x segments``), ``u`` = longitude / 2 pi,
  ``v`` = (latitude + pi/2) / pi, the seam's vertices doubled (``u = 0`` and ``u = 1``), one
  triangle per cell at the poles; normals radial.
- ``triangles``: an inline mesh, ``vertices`` (V, 3), ``faces`` (F, 3), ``uvs`` (V, 2);
  normals are the area-weighted vertex normals.
"""
from __future__ import annotations

import numpy as np

from shadebench.core.scenes import SceneError
from shadebench.core.textures import check_uvs


def _scale(g) -> float:
    s = g.get("uv_scale", 1.0)
    if not isinstance(s, (int, float)) or not np.isfinite(s) or s == 0:
        raise SceneError(f"geometry.uv_scale: expected a non-zero finite number, got {s!r}")
    return float(s)


def plane(g):
    """The ``plane`` recipe: ``(vertices, faces, normals, uvs)`` of a ``width`` x ``depth``
    rectangle at ``y = 0`` in ``cells`` x ``cells`` squares (see the module docstring)."""
    width, depth = float(g.get("width", 2.0)), float(g.get("depth", 10.0))
    n = int(g.get("cells", 1))
    if n < 1 or width <= 0 or depth <= 0:
        raise SceneError(f"plane: width, depth and cells must be positive, got {g!r}")
    a = np.linspace(0.0, 1.0, n + 1)
    uu, vv = np.meshgrid(a, a, indexing="xy")
    verts = np.stack([(uu - 0.5) * width, np.zeros_like(uu), -vv * depth], axis=-1).reshape(-1, 3)
    uvs = np.stack([uu, vv], axis=-1).reshape(-1, 2) * _scale(g)
    faces = []
    for j in range(n):
        for i in range(n):
            a0, a1 = j * (n + 1) + i, j * (n + 1) + i + 1
            b0, b1 = a0 + n + 1, a1 + n + 1
            faces += [(a0, a1, b1), (a0, b1, b0)]  # counter-clockwise seen from +y
    normals = np.tile([0.0, 1.0, 0.0], (len(verts), 1))
    return verts, np.array(faces), normals, uvs


# per face: outward normal n, and the face's right (u) and up (v) directions seen from outside
_BOX_FACES = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
              ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
              ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]


def box(g):
    """The ``box`` recipe: a cube of edge ``size``, 24 vertices with flat normals, each face
    mapped to ``[0, 1]^2`` times ``uv_scale``."""
    h = float(g.get("size", 1.0)) / 2
    verts, normals, uvs, faces = [], [], [], []
    for n, r, u in _BOX_FACES:
        n, r, u = (np.array(x, float) for x in (n, r, u))
        base = len(verts)
        for su, sv in ((0, 0), (1, 0), (1, 1), (0, 1)):
            verts.append(h * (n + (2 * su - 1) * r + (2 * sv - 1) * u))
            normals.append(n)
            uvs.append((su, sv))
        faces += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return np.array(verts), np.array(faces), np.array(normals), np.array(uvs, float) * _scale(g)


def uvsphere(g):
    """The ``uvsphere`` recipe: a latitude-longitude sphere of ``radius`` (``rings`` x
    ``segments``), radial normals, ``u`` = longitude / 2 pi, ``v`` = (latitude + pi/2) / pi."""
    r = float(g.get("radius", 1.0))
    rings, segs = int(g.get("rings", 16)), int(g.get("segments", 32))
    if rings < 2 or segs < 3:
        raise SceneError(f"uvsphere: needs rings >= 2 and segments >= 3, got {rings}, {segs}")
    lat = np.linspace(-np.pi / 2, np.pi / 2, rings + 1)
    lon = np.linspace(0.0, 2 * np.pi, segs + 1)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    # longitude increases counter-clockwise seen from +y (x -> -z), so u runs left to right
    # on the side facing +z when seen from outside
    n = np.stack([np.cos(la) * np.sin(lo), np.sin(la), np.cos(la) * np.cos(lo)], axis=-1)
    uvs = np.stack([lo / (2 * np.pi), (la + np.pi / 2) / np.pi], axis=-1).reshape(-1, 2)
    faces = []
    for j in range(rings):
        for i in range(segs):
            a0, a1 = j * (segs + 1) + i, j * (segs + 1) + i + 1
            b0, b1 = a0 + segs + 1, a1 + segs + 1
            if j > 0:
                faces.append((a0, a1, b1))
            if j < rings - 1:
                faces.append((a0, b1, b0))
    n = n.reshape(-1, 3)
    return r * n, np.array(faces), n, uvs * _scale(g)


def triangles(g):
    """The ``triangles`` recipe: an inline mesh (``vertices``, ``faces``, optional
    ``uvs``), validated, with area-weighted vertex normals."""
    try:
        v = np.asarray(g["vertices"], float)
        f = np.asarray(g["faces"], np.int64)
    except (KeyError, TypeError, ValueError) as e:
        raise SceneError(f"triangles: needs 'vertices' (V, 3) and 'faces' (F, 3) ({e})") from None
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise SceneError(f"triangles: vertices must be (V, 3) and faces (F, 3), got"
                         f" {v.shape} and {f.shape}")
    if not np.all(np.isfinite(v)) or f.min() < 0 or f.max() >= len(v):
        raise SceneError("triangles: vertices must be finite and face indices in range")
    uvs = check_uvs(g.get("uvs"), len(v), "geometry.uvs") if "uvs" in g else None
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    n = np.zeros_like(v)
    for c in range(3):
        np.add.at(n, f[:, c], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    if np.any(length == 0):
        raise SceneError("triangles: a vertex belongs to no triangle of non-zero area")
    return v, f, n / length, uvs


RECIPES = {"plane": plane, "box": box, "uvsphere": uvsphere, "triangles": triangles}
