"""Is the reference's ray-triangle test watertight? Rays through a shared edge of two tiny
triangles, as on a dense mesh, counted when they hit neither.

The case: an icosphere of 8 subdivisions (1 310 720 triangles) at 512 px, scored
with ``phong`` (NMSE 2.1e-5, ``max_abs`` 0.97). All of the error is one pixel, (127, 276):
the rasteriser shades the front triangle the pixel centre lies in (float64 barycentrics
(1.1e-5, 0.317, 0.683): inside, 1e-5 from the edge it shares with its neighbour, at depth
3.2372), Mitsuba's ray misses both triangles of that edge and hits the inside of the far
side at t = 4.609, whose outward normal faces away from the light: ambient only. The
rasteriser is the correct one: its edge functions with the top-left rule give every pixel
centre of a closed mesh to exactly one triangle (``tests/renderer/test_raster.py``); Mitsuba's
single-precision ray-triangle test leaves a gap along shared edges, a fixed fraction of the
edge length in float32 units of the coordinates, so it matters only for triangles a few
thousand float32 ulps across.

:func:`shared_edge_misses` measures the gap: two triangles sharing an edge of the given
length, placed as on the dense sphere (unit radius, seen from 4 units away), and rays from
the camera through points within ``band`` edge lengths of the shared edge.
"""
from __future__ import annotations

import numpy as np

from shadebench.references.mitsuba_setup import load_mitsuba


def _pair(edge: float):
    """Vertices (4, 3) and faces (2, 3) of two triangles sharing edge 0-1 of length ``edge``
    on the unit sphere near (0.09, 0.58, 0.81), counter-clockwise seen from outside."""
    a = np.array([0.0914, 0.5815, 0.8084])
    a /= np.linalg.norm(a)
    t1 = np.cross(a, [0.0, 0.0, 1.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(a, t1)
    b = a + edge * t1
    mid = (a + b) / 2
    c = mid + 0.866 * edge * t2
    d = mid - 0.866 * edge * t2
    verts = np.array([a, b, c, d]).astype(np.float32)
    faces = np.array([[0, 1, 2], [1, 0, 3]])
    n = np.cross(verts[1] - verts[0], verts[2] - verts[0])
    if n @ a < 0:  # outward winding
        faces = faces[:, ::-1]
    return verts.astype(np.float64), faces


def shared_edge_misses(edge: float = 0.0043, rays: int = 100_000, band: float = 3e-5,
                       seed: int = 0, log=print) -> dict:
    """``{"rays", "misses", "fraction", "gap": max |offset| of a miss in edge lengths,
    "variant"}`` for rays from (0, 0, 4) through points within ``band`` edge lengths of the
    shared edge of :func:`_pair` (``edge`` = 0.0043: the 8-subdivision icosphere's)."""
    mi = load_mitsuba(log)
    verts, faces = _pair(edge)
    mesh = mi.Mesh("pair", vertex_count=4, face_count=2, has_vertex_normals=False,
                   has_vertex_texcoords=False)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(verts.astype(np.float32).ravel())
    params["faces"] = mi.UInt32(faces.astype(np.uint32).ravel())
    params.update()
    scene = mi.load_dict({"type": "scene", "pair": mesh})
    rng = np.random.default_rng(seed)
    a, b, c = verts[0], verts[1], verts[2]
    e = b - a
    perp = np.cross(np.cross(e, c - a), e)
    perp /= np.linalg.norm(perp)
    s = rng.uniform(0.02, 0.98, rays)
    off = rng.uniform(-band, band, rays)
    p = a + s[:, None] * e + (off * np.linalg.norm(e))[:, None] * perp
    o = np.array([0.0, 0.0, 4.0])
    d = p - o
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    ray = mi.Ray3f(mi.Point3f(*(mi.Float(np.full(rays, v, np.float32)) for v in o)),
                   mi.Vector3f(*(mi.Float(d[:, k].astype(np.float32)) for k in range(3))))
    hit = np.array(scene.ray_intersect(ray).is_valid(), dtype=bool)
    miss = ~hit
    return {"rays": rays, "misses": int(miss.sum()), "fraction": float(miss.mean()),
            "gap": float(np.abs(off[miss]).max()) if miss.any() else 0.0,
            "edge": edge, "band": band, "variant": mi.variant()}
