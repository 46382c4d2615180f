"""Exact pixel coverage of 2-D primitives (the chapter-5 reference), with shapely, float64.

The value of pixel ``(x, y)`` for a primitive ``P`` is ``area(P ∩ [x-1/2, x+1/2] x
[y-1/2, y+1/2])``: the box filter of the ideal primitive (see
:mod:`shadebench.core.primitive_sets` for the shapes). Shapely (GEOS) computes the areas:

- a line is its rectangle (4 exact vertices): exact to float64 rounding;
- a circle or a conic arc is the band of width ``w`` around its centre curve: the buffer
  (flat caps) of a polyline whose chords deviate from the curve by at most
  ``SAGITTA = 1e-6`` px, so the area error per pixel is below ~2e-6 (the buffer's round
  joins between nearly collinear chords add far less). To keep GEOS's cost local, the
  curve is cut per 8x8 tile of pixels into the runs of polyline that come within 2 px of
  the tile; a cut end is then more than ``w/2`` from every pixel of the tile, so only true
  arc ends are capped;
- a triangle set is the union of its triangles (``shapely.union_all``).

Only pixels within ``w/2 + 0.75`` px of the primitive are evaluated (a pixel farther away
cannot overlap it). Results are cached per set hash and reference code
(``$SHADEBENCH_CACHE/coverage``), written atomically.
"""
from __future__ import annotations

import hashlib
import math
import os
import zipfile
from pathlib import Path

import numpy as np
import shapely

from shadebench.core.cache import cache_dir, note_read, source_hash, unreadable
from shadebench.core.primitive_sets import ConicArc, Fragments, Primitives

SAGITTA = 1e-6
TILE = 8


def _boxes(x, y):
    return shapely.box(x - 0.5, y - 0.5, x + 0.5, y + 0.5)


def _frame_pixels(x, y, resolution):
    W, H = resolution
    ok = (x >= 0) & (x < W) & (y >= 0) & (y < H)
    return x[ok], y[ok]


def line_rectangle(x0, y0, x1, y1, width) -> shapely.Polygon:
    """The rectangle of width ``width`` around segment (x0, y0)-(x1, y1), flat caps, as a
    shapely polygon (the segment must have non-zero length)."""
    dx, dy = x1 - x0, y1 - y0
    L = math.hypot(dx, dy)
    nx, ny = -dy / L * width / 2, dx / L * width / 2
    return shapely.Polygon([(x0 + nx, y0 + ny), (x1 + nx, y1 + ny), (x1 - nx, y1 - ny), (x0 - nx, y0 - ny)])


def _segment_distance(px, py, x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    t = np.clip(((px - x0) * dx + (py - y0) * dy) / (dx * dx + dy * dy), 0, 1)
    return np.hypot(px - x0 - t * dx, py - y0 - t * dy)


def line_coverage(line, width, resolution):
    """(x, y, area) of one segment's rectangle."""
    x0, y0, x1, y1 = line
    reach = width / 2 + 0.75
    xs = np.arange(math.floor(min(x0, x1) - reach), math.ceil(max(x0, x1) + reach) + 1)
    ys = np.arange(math.floor(min(y0, y1) - reach), math.ceil(max(y0, y1) + reach) + 1)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
    X, Y = _frame_pixels(X, Y, resolution)
    near = _segment_distance(X, Y, x0, y0, x1, y1) <= reach
    X, Y = X[near], Y[near]
    a = shapely.area(shapely.intersection(line_rectangle(x0, y0, x1, y1, width), _boxes(X, Y)))
    keep = a > 0
    return X[keep], Y[keep], a[keep]


def curve_polyline(kind: str, prim, width: float) -> tuple[np.ndarray, bool]:
    """(points, closed) of a circle ``(cx, cy, r)`` or a :class:`ConicArc`, chords within
    ``SAGITTA`` of the curve."""
    if kind == "circle":
        cx, cy, r = prim
        r_eff = max(r, 1e-3)
        step = min(0.02, math.sqrt(8 * SAGITTA * r_eff))
        n = max(64, math.ceil(2 * math.pi * r_eff / step))
        t = np.linspace(0, 2 * math.pi, n + 1)
        return np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], 1), True
    arc: ConicArc = prim
    rough = arc.polyline(0.05)
    seg = np.diff(rough, axis=0)
    # curvature radius from the turning of the rough polyline, the smallest along the arc
    ang = np.abs(np.diff(np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))))
    ds = np.linalg.norm(seg, axis=1)
    rmin = float(np.min(ds[1:] / np.maximum(ang, 1e-12))) if len(ang) else 1.0
    step = min(0.02, math.sqrt(8 * SAGITTA * max(rmin, 1e-3)))
    return arc.polyline(step), arc.type == "ellipse"


def curve_coverage(points: np.ndarray, closed: bool, width: float, resolution):
    """(x, y, area) of the band of width ``width`` around a polyline, tile by tile."""
    reach = width / 2 + 0.75
    W, H = resolution
    # candidate pixels: within `reach` of some polyline point (points are <= 0.02 px apart)
    K = 1 << 20  # 1-D pixel keys (np.unique over rows is slow)
    ip = np.floor(points + 0.5).astype(np.int64) + 16
    base = np.unique(ip[:, 1] * K + ip[:, 0])
    r = int(math.ceil(reach)) + 1
    offs = (np.arange(-r, r + 1)[:, None] * K + np.arange(-r, r + 1)[None, :]).ravel()
    ck = np.unique((base[:, None] + offs[None]).ravel())
    cand = np.stack([ck % K - 16, ck // K - 16], 1)
    cand = cand[(cand[:, 0] >= 0) & (cand[:, 0] < W) & (cand[:, 1] >= 0) & (cand[:, 1] < H)]
    if not len(cand):
        return (np.zeros(0, np.int64),) * 2 + (np.zeros(0),)
    margin = reach + 1.5  # < TILE: a point is near at most 2 x 2 tiles
    ntx = W // TILE + 2
    # (tile, point) pairs: the point lies in the tile's window grown by `margin`
    lo = np.floor((points + 0.5 - margin) / TILE).astype(np.int64)
    hi = np.floor((points + 0.5 + margin) / TILE).astype(np.int64)
    keys, idxs = [], []
    ar = np.arange(len(points))
    for tx in (lo[:, 0], hi[:, 0]):
        for ty in (lo[:, 1], hi[:, 1]):
            keys.append((ty + 1) * ntx + tx + 1); idxs.append(ar)
    pk = np.unique(np.concatenate(keys) * len(points) + np.concatenate(idxs))
    pairs = np.stack([pk // len(points), pk % len(points)], 1)
    tile_of_pix = (cand[:, 1] // TILE + 1) * ntx + cand[:, 0] // TILE + 1
    order = np.argsort(tile_of_pix, kind="stable")
    pix_keys, pix_start = np.unique(tile_of_pix[order], return_index=True)
    pix_groups = np.split(cand[order], pix_start[1:])
    pt_keys, pt_start = np.unique(pairs[:, 0], return_index=True)
    pt_groups = dict(zip(pt_keys.tolist(), np.split(pairs[:, 1], pt_start[1:])))
    out_x, out_y, out_a = [], [], []
    for key, pix in zip(pix_keys.tolist(), pix_groups):
        idx = pt_groups.get(key)
        if idx is None or not len(idx):
            continue
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        if closed and len(runs) > 1 and runs[0][0] == 0 and runs[-1][-1] == len(points) - 1:
            runs = [np.concatenate([runs[-1], runs[0][1:]])] + runs[1:-1]  # wrap past the seam
        lines = []
        for run in runs:
            # one point beyond each cut (inside the margin) so the chord is not lost
            a, b = max(run[0] - 1, 0), min(run[-1] + 1, len(points) - 1)
            seg = points[np.r_[a, run, b]] if len(run) > 1 or a != b else points[run]
            seg = seg[np.r_[True, np.any(np.diff(seg, axis=0) != 0, axis=1)]]
            if len(seg) >= 2:
                lines.append(shapely.LineString(seg))
        if not lines:
            continue
        band = shapely.union_all([shapely.buffer(l, width / 2, cap_style="flat", quad_segs=16)
                                  for l in lines])
        x0, y0 = pix.min(0) - 0.5
        x1, y1 = pix.max(0) + 0.5
        band = shapely.clip_by_rect(band, x0 - 0.25, y0 - 0.25, x1 + 0.25, y1 + 0.25)
        a = np.array([shapely.clip_by_rect(band, x - 0.5, y - 0.5, x + 0.5, y + 0.5).area
                      for x, y in pix.tolist()])  # GEOS's rectangle clipper: exact, fast
        keep = a > 0
        out_x.append(pix[keep, 0]); out_y.append(pix[keep, 1]); out_a.append(a[keep])
    if not out_x:
        return (np.zeros(0, np.int64),) * 2 + (np.zeros(0),)
    return np.concatenate(out_x), np.concatenate(out_y), np.concatenate(out_a)


def polygon_coverage(poly, resolution):
    """(x, y, area) of a polygon (e.g. the union of a triangle set)."""
    if poly.is_empty:
        return (np.zeros(0, np.int64),) * 2 + (np.zeros(0),)
    x0, y0, x1, y1 = poly.bounds
    xs = np.arange(math.floor(x0), math.ceil(x1) + 1)
    ys = np.arange(math.floor(y0), math.ceil(y1) + 1)
    X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
    X, Y = _frame_pixels(X, Y, resolution)
    shapely.prepare(poly)
    a = shapely.area(shapely.intersection(poly, _boxes(X, Y)))
    keep = a > 0
    return X[keep], Y[keep], a[keep]


def triangle_union(prims: Primitives):
    """The union of a triangle set's triangles, as one shapely geometry."""
    return shapely.union_all(shapely.polygons(prims.triangles))


def exact_coverage(prims: Primitives) -> Fragments:
    """Exact coverage of every primitive of a built set (triangle sets: one primitive, the
    union, with ``pid`` 0)."""
    parts = []
    W, H = prims.resolution
    if prims.kind == "line":
        for i, line in enumerate(prims.lines):
            x, y, a = line_coverage(line, prims.width, prims.resolution)
            parts.append(Fragments(np.full(len(x), i), x, y, a))
    elif prims.kind in ("circle", "conic"):
        items = prims.circles if prims.kind == "circle" else prims.conics
        for i, prim in enumerate(items):
            pts, closed = curve_polyline(prims.kind, prim, prims.width)
            x, y, a = curve_coverage(pts, closed, prims.width, prims.resolution)
            parts.append(Fragments(np.full(len(x), i), x, y, a))
    else:
        x, y, a = polygon_coverage(triangle_union(prims), prims.resolution)
        parts.append(Fragments(np.zeros(len(x), np.int64), x, y, a))
    f = Fragments.concat(parts)
    f.v = np.minimum(f.v, 1.0)  # GEOS rounding can exceed 1 by an ulp
    return f


def coverage_key(spec) -> str:
    """Cache key of a primitive set's exact coverage: its name and hash, a hash of the
    ``core`` sources and this module, and the shapely version."""
    code = source_hash(Path(__file__).parent.parent / "core")[:8] + hashlib.sha256(
        Path(__file__).read_bytes()).hexdigest()[:8]
    return f"{spec.name}-{spec.hash}-{code}-shapely{shapely.__version__}"


def reference_coverage(spec, use_cache: bool = True, log=print) -> Fragments:
    """Exact coverage of a :class:`~shadebench.core.primitive_sets.PrimitiveSet`, cached."""
    path = cache_dir("coverage") / f"{coverage_key(spec)}.npz"
    if use_cache and path.exists():
        note_read(path)
        try:
            with np.load(path) as d:
                return Fragments(d["pid"], d["x"], d["y"], d["v"])
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as e:
            unreadable(path, e)
    import time
    t0 = time.perf_counter()
    f = exact_coverage(spec.build())
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, pid=f.pid, x=f.x, y=f.y, v=f.v)
    os.replace(tmp, path)
    log(f"[coverage] {spec.name}: {len(f.v)} pixels, exact coverage in {time.perf_counter() - t0:.1f} s")
    return f


def gouraud_intensity(prims: Primitives) -> np.ndarray:
    """(H, W) exact box-filtered Gouraud intensity of a triangle set: per pixel, the sum over
    triangles of ``area(T ∩ pixel) * I(centroid(T ∩ pixel))`` with ``I`` the linear
    interpolation of the vertex intensities (exact: the mean of a linear function over a
    polygon is its value at the centroid). Triangles are assumed not to overlap (the front
    faces of a convex object)."""
    W, H = prims.resolution
    out = np.zeros((H, W))
    for tri, inten in zip(prims.triangles, prims.intensities):
        poly = shapely.Polygon(tri)
        if poly.area <= 0:
            continue
        x0, y0, x1, y1 = poly.bounds
        xs = np.arange(max(0, math.floor(x0)), min(W - 1, math.ceil(x1)) + 1)
        ys = np.arange(max(0, math.floor(y0)), min(H - 1, math.ceil(y1)) + 1)
        if not len(xs) or not len(ys):
            continue
        X, Y = (a.ravel() for a in np.meshgrid(xs, ys))
        parts = shapely.intersection(poly, _boxes(X, Y))
        a = shapely.area(parts)
        keep = a > 0
        if not keep.any():
            continue
        c = shapely.centroid(parts[keep])
        cx, cy = shapely.get_x(c), shapely.get_y(c)
        (ax, ay), (bx, by), (qx, qy) = tri
        det = (bx - ax) * (qy - ay) - (qx - ax) * (by - ay)
        l1 = ((cx - ax) * (qy - ay) - (qx - ax) * (cy - ay)) / det
        l2 = ((bx - ax) * (cy - ay) - (cx - ax) * (by - ay)) / det
        val = (1 - l1 - l2) * inten[0] + l1 * inten[1] + l2 * inten[2]
        np.add.at(out, (Y[keep], X[keep]), a[keep] * val)
    return out
