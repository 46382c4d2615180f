"""One-off cross-check of the exact coverage (:mod:`references.coverage`) with Mitsuba 3.

The same shapes (a line's rectangle, a circle's annulus band: the very shapely polygons,
triangulated with ``shapely.constrained_delaunay_triangles``) become an emitting mesh
(``area`` emitter, radiance 1) in the plane ``z = 0``, seen by an ``orthographic`` camera
whose film maps pixel ``(x, y)`` to the square ``[x - 1/2, x + 1/2] x [y - 1/2, y + 1/2]``,
a ``box`` filter and a ``stratified`` sampler with ``jitter: false`` and ``k x k`` samples
(default 64 x 64 = 4096): the pixel value is the fraction of the regular sub-pixel grid
that hits the shape.

Two comparisons, because a regular grid is not an area integral:

- against the same grid evaluated on the shapely polygon (``shapely.contains_xy`` at the
  same sample points): equal up to samples that lie within float32 rounding of an edge, so
  within ``1/4096`` per pixel (one sample);
- against the exact area: the grid's quantisation allows up to ``(perimeter inside the
  pixel) / k`` (an edge parallel to the grid rows moves a whole row of 64 samples at once,
  ``1/64``), so the measured maximum is reported beside that bound, not asserted at 1/4096.
"""
from __future__ import annotations

import numpy as np
import shapely

from shadebench.references.mitsuba_setup import load_mitsuba


def triangulate(polys) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3), faces (F, 3)) of the polygons, z = 0."""
    tris = []
    for p in polys:
        for t in shapely.get_parts(shapely.constrained_delaunay_triangles(p)):
            tris.append(np.asarray(t.exterior.coords)[:3])
    tri = np.array(tris, dtype=np.float64).reshape(-1, 3, 2)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    cw = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    tri[cw] = tri[cw][:, ::-1]  # counter-clockwise: normal +z, towards the camera (area
    # emitters emit on their front side only)
    verts = np.concatenate([tri.reshape(-1, 2), np.zeros((tri.size // 2, 1))], 1)
    return verts, np.arange(len(verts)).reshape(-1, 3)


def mitsuba_coverage(polys, resolution, k: int = 64, log=print) -> np.ndarray:
    """(H, W) fraction of the k x k sample grid of each pixel that sees the polygons."""
    mi = load_mitsuba(log)
    W, H = resolution
    verts, faces = triangulate(polys)
    m = mi.Mesh("shape", len(verts), len(faces))
    params = mi.traverse(m)
    params["vertex_positions"] = np.ravel(verts).astype(np.float32)
    params["faces"] = np.ravel(faces).astype(np.uint32)
    params.update()
    cx, cy = (W - 1) / 2, (H - 1) / 2
    T = mi.ScalarTransform4f
    # camera above the plane looking down -z; up = -y puts row 0 at y = 0 (image rows grow
    # with y) but mirrors x, undone by the scale -W/2; the film spans [-1, 1] before scaling
    to_world = T().look_at(origin=[cx, cy, 10.0], target=[cx, cy, 0.0], up=[0.0, -1.0, 0.0]) @ \
        T().scale([-W / 2, H / 2, 1.0])
    scene = mi.load_dict({
        "type": "scene", "integrator": {"type": "direct"},
        "sensor": {"type": "orthographic", "to_world": to_world,
                   "sampler": {"type": "stratified", "sample_count": k * k, "jitter": False},
                   "film": {"type": "hdrfilm", "width": W, "height": H, "rfilter": {"type": "box"},
                            "pixel_format": "luminance", "component_format": "float32"}},
        "shape": {"type": "ply", "filename": _write_ply(verts, faces),
                  "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}},
                  "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}},
    })
    img = np.array(mi.render(scene, spp=k * k), dtype=np.float64)
    return img.reshape(H, W)


def _write_ply(verts, faces) -> str:
    import tempfile
    import trimesh
    path = tempfile.NamedTemporaryFile(suffix=".ply", delete=False).name
    trimesh.Trimesh(verts, faces, process=False).export(path)
    return path


def grid_coverage(polys, resolution, k: int = 64) -> np.ndarray:
    """(H, W) the same k x k grid evaluated on the shapely polygons (box filter)."""
    W, H = resolution
    u = (np.arange(k) + 0.5) / k - 0.5
    out = np.zeros((H, W))
    union = shapely.union_all(polys)
    shapely.prepare(union)
    x0, y0, x1, y1 = union.bounds
    for y in range(max(0, int(np.floor(y0))), min(H, int(np.ceil(y1)) + 1)):
        for x in range(max(0, int(np.floor(x0))), min(W, int(np.ceil(x1)) + 1)):
            sx, sy = np.meshgrid(x + u, y + u)
            out[y, x] = shapely.contains_xy(union, sx, sy).mean()
    return out


def crosscheck(k: int = 64, log=print) -> dict:
    """Max per-pixel differences on a 48 x 48 frame: lines of several slopes and a circle."""
    from shadebench.references.coverage import curve_polyline, line_rectangle, polygon_coverage
    res = (48, 48)
    polys = [line_rectangle(4.3, 5.1, 40.7, 17.45, 1.0), line_rectangle(6.0, 30.0, 42.0, 30.0, 1.0),
             line_rectangle(30.2, 3.3, 33.9, 44.6, 1.0)]
    pts, _ = curve_polyline("circle", (16.4, 33.2, 9.3), 1.0)
    polys.append(shapely.buffer(shapely.LineString(pts), 0.5, cap_style="flat"))
    exact = np.zeros((res[1], res[0]))
    x, y, a = polygon_coverage(shapely.union_all(polys), res)  # the lines cross: the union
    exact[y, x] = a
    mit = mitsuba_coverage(polys, res, k, log)
    grid = grid_coverage(polys, res, k)
    return {"k": k, "max_abs_mitsuba_vs_grid": float(np.abs(mit - grid).max()),
            "max_abs_mitsuba_vs_exact": float(np.abs(mit - exact).max()),
            "max_abs_grid_vs_exact": float(np.abs(grid - exact).max()),
            "one_sample": 1.0 / (k * k), "grid_row_bound": 1.0 / k,
            "pixels_over_one_sample_vs_grid": int((np.abs(mit - grid) > 1.0 / (k * k) + 1e-6).sum())}
