"""The raster pass compiled: projection, culling, span walking, barycentric planes and the
z-buffer in Numba loops over triangles, with no per-triangle NumPy temporaries.

It computes exactly what the NumPy formulation does (:func:`prepare_raster_numpy`, kept as
the test oracle), operation for operation and in the same order, so every ``Raster`` field
is bit-identical:

- camera coordinates ``x_c = (P - O).r``, ``y_c = (P - O).u``, ``w = (P - O).f``, each dot
  product summed left to right (as NumPy's ``d @ r``);
- ``1/w``, ``sx = (W/2) (1 + x_c (1/w) / tan_x)``, ``sy = (H/2) (1 - y_c (1/w) / tan_y)``
  (:mod:`renderer.raster.camera`);
- a triangle with every corner at ``w >= near`` is kept if front-facing (signed area < 0,
  :func:`renderer.raster.clipping.front_facing`); one with no corner there is dropped; the rest
  (rare: they cross the near plane) go through :func:`renderer.raster.clipping.clip_near` and are
  appended after the unclipped ones, in the order the NumPy path produces;
- spans, planes ``(A_i, B_i, C_i)``, the ``1/w`` plane ``sum_i w_i^-1 (A_i, B_i, C_i)`` and
  the z-buffer as in :mod:`renderer.raster.spans`.

The memory a frame needs is estimated up front (:mod:`core.memory`): a scene that cannot
fit is refused with the estimate in the error instead of running out of memory.
"""
from __future__ import annotations

import numba
import numpy as np

from shadebench.core.memory import check_fits
from shadebench.renderer.raster.clipping import clip_near, front_facing
from shadebench.renderer.raster.spans import Raster, _row_range, _sorted_by_y, edge_x


@numba.njit(cache=True, error_model="numpy")
def project_and_cull(positions, origin, right, up, forward, tan_x, tan_y, width, height, near):
    """Per input triangle: status (1 kept: all corners in front of the near plane and
    front-facing; 0 dropped; 2 crosses the near plane), its camera coordinates and, for
    kept ones, the screen coordinates."""
    n = positions.shape[0]
    status = np.zeros(n, dtype=np.int8)
    cam = np.empty((n, 3, 3))
    sx = np.empty((n, 3))
    sy = np.empty((n, 3))
    inv_w = np.empty((n, 3))
    hw = 0.5 * width
    hh = 0.5 * height
    for t in range(n):
        inside = 0
        for i in range(3):
            d0 = positions[t, i, 0] - origin[0]
            d1 = positions[t, i, 1] - origin[1]
            d2 = positions[t, i, 2] - origin[2]
            xc = d0 * right[0] + d1 * right[1] + d2 * right[2]
            yc = d0 * up[0] + d1 * up[1] + d2 * up[2]
            w = d0 * forward[0] + d1 * forward[1] + d2 * forward[2]
            cam[t, i, 0] = xc
            cam[t, i, 1] = yc
            cam[t, i, 2] = w
            if w >= near:
                inside += 1
        if inside == 0:
            continue
        if inside < 3:
            status[t] = 2
            continue
        for i in range(3):
            iw = 1.0 / cam[t, i, 2]
            inv_w[t, i] = iw
            sx[t, i] = hw * (1.0 + cam[t, i, 0] * iw / tan_x)
            sy[t, i] = hh * (1.0 - cam[t, i, 1] * iw / tan_y)
        area2 = (sx[t, 1] - sx[t, 0]) * (sy[t, 2] - sy[t, 0]) - (sx[t, 2] - sx[t, 0]) * (sy[t, 1] - sy[t, 0])
        if area2 < 0:
            status[t] = 1
    return status, cam, sx, sy, inv_w


@numba.njit(cache=True, error_model="numpy")
def gather(status, positions, normals, material, sx, sy, inv_w):
    """The kept triangles (status 1), in input order, as contiguous arrays."""
    n = 0
    for t in range(status.shape[0]):
        if status[t] == 1:
            n += 1
    pos = np.empty((n, 3, 3))
    nrm = np.empty((n, 3, 3))
    mat = np.empty(n, dtype=np.int64)
    src = np.empty(n, dtype=np.int64)
    osx = np.empty((n, 3))
    osy = np.empty((n, 3))
    oiw = np.empty((n, 3))
    k = 0
    for t in range(status.shape[0]):
        if status[t] != 1:
            continue
        for i in range(3):
            for c in range(3):
                pos[k, i, c] = positions[t, i, c]
                nrm[k, i, c] = normals[t, i, c]
            osx[k, i] = sx[t, i]
            osy[k, i] = sy[t, i]
            oiw[k, i] = inv_w[t, i]
        mat[k] = material[t]
        src[k] = t
        k += 1
    return pos, nrm, mat, src, osx, osy, oiw


@numba.njit(cache=True, inline="always", error_model="numpy")
def _walk_and_planes(t, sx, sy, inv_w, width, height, span_start, span_y, span_x0, span_x1,
                     planes, zplane):
    """Triangle ``t``'s spans (:func:`renderer.raster.spans.walk_spans`), barycentric planes
    (:func:`renderer.raster.spans.barycentric_planes`) and 1/w plane (einsum ``tik,ti->tk``, summed
    i = 0, 1, 2)."""
    i0, i1, i2 = _sorted_by_y(sx, sy, t)
    x0, y0 = sx[t, i0], sy[t, i0]
    x1, y1 = sx[t, i1], sy[t, i1]
    x2, y2 = sx[t, i2], sy[t, i2]
    j0, j1 = _row_range(y0, y2, height)
    k = span_start[t]
    for j in range(j0, j1 + 1):
        yc = j + 0.5
        xa = edge_x(x0, y0, x2, y2, yc)
        if yc < y1:
            xb = edge_x(x0, y0, x1, y1, yc)
        else:
            xb = edge_x(x1, y1, x2, y2, yc)
        xl = min(xa, xb)
        xr = max(xa, xb)
        span_y[k] = j
        span_x0[k] = max(int(np.ceil(xl - 0.5)), 0)
        span_x1[k] = min(int(np.ceil(xr - 0.5)) - 1, width - 1)
        k += 1
    ax, bx, cx = sx[t, 0], sx[t, 1], sx[t, 2]
    ay, by, cy = sy[t, 0], sy[t, 1], sy[t, 2]
    area2 = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    for i in range(3):
        if i == 0:
            xa, ya, xb, yb = bx, by, cx, cy
        elif i == 1:
            xa, ya, xb, yb = cx, cy, ax, ay
        else:
            xa, ya, xb, yb = ax, ay, bx, by
        planes[t, i, 0] = (ya - yb) / area2
        planes[t, i, 1] = (xb - xa) / area2
        planes[t, i, 2] = (xa * yb - xb * ya) / area2
    for c in range(3):
        zplane[t, c] = planes[t, 0, c] * inv_w[t, 0] + planes[t, 1, c] * inv_w[t, 1] \
            + planes[t, 2, c] * inv_w[t, 2]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _zbuffer_rows(t, y_lo, y_hi, span_start, span_y, span_x0, span_x1, zplane, ids, inv_depth,
                  coverage):
    """Triangle ``t``'s spans on rows ``y_lo .. y_hi - 1`` into the z-buffer
    (:func:`renderer.raster.spans.resolve_visibility`)."""
    k0, k1 = span_start[t], span_start[t + 1]
    if k1 == k0:
        return
    first = span_y[k0]
    lo = k0 + max(0, y_lo - first)
    hi = min(k1, k0 + max(0, y_hi - first))
    pa, pb, pc = zplane[t, 0], zplane[t, 1], zplane[t, 2]
    for k in range(lo, hi):
        y = span_y[k]
        yc = y + 0.5
        for x in range(span_x0[k], span_x1[k] + 1):
            iw = pa * (x + 0.5) + pb * yc + pc
            coverage[y, x] += 1
            if iw > inv_depth[y, x]:
                inv_depth[y, x] = iw
                ids[y, x] = t


@numba.njit(cache=True, inline="always", error_model="numpy")
def _span_count(t, sx, sy, height):
    i0, i1, i2 = _sorted_by_y(sx, sy, t)
    j0, j1 = _row_range(sy[t, i0], sy[t, i2], height)
    return max(j1 - j0 + 1, 0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _depth_rows(y_lo, y_hi, ids, inv_depth):
    """``1/w`` to camera depth in place (inf where no triangle is visible)."""
    for y in range(y_lo, y_hi):
        for x in range(ids.shape[1]):
            inv_depth[y, x] = 1.0 / inv_depth[y, x] if ids[y, x] >= 0 else np.inf


BAND = 32  # rows per band of the parallel z-buffer


@numba.njit(cache=True, error_model="numpy")
def bin_by_band(span_start, span_y, n_bands, rows=BAND):
    """Each band's triangles (those with a span on one of its ``rows`` rows), in triangle
    order: ``(band_start, band_tris)``, band ``b``'s list ``band_tris[band_start[b]:band_start[b + 1]]``."""
    n = span_start.shape[0] - 1
    band_start = np.zeros(n_bands + 1, dtype=np.int64)
    for t in range(n):
        k0, k1 = span_start[t], span_start[t + 1]
        if k1 > k0:
            for b in range(span_y[k0] // rows, span_y[k1 - 1] // rows + 1):
                band_start[b + 1] += 1
    for b in range(n_bands):
        band_start[b + 1] += band_start[b]
    fill = band_start[:n_bands].copy()
    band_tris = np.empty(band_start[n_bands], dtype=np.int64)
    for t in range(n):
        k0, k1 = span_start[t], span_start[t + 1]
        if k1 > k0:
            for b in range(span_y[k0] // rows, span_y[k1 - 1] // rows + 1):
                band_tris[fill[b]] = t
                fill[b] += 1
    return band_start, band_tris


@numba.njit(cache=True, inline="always", error_model="numpy")
def _zbuffer_band(b, band_start, band_tris, span_start, span_y, span_x0, span_x1, zplane, ids,
                  inv_depth, coverage, diagnostics):
    """Band ``b``: its rows cleared, its triangles' spans depth-tested in triangle order,
    ``1/w`` turned into depth (``diagnostics``: coverage counted and depth made)."""
    height = ids.shape[0]
    y_lo, y_hi = b * BAND, min((b + 1) * BAND, height)
    ids[y_lo:y_hi] = -1
    inv_depth[y_lo:y_hi] = 0.0
    coverage[y_lo:y_hi] = 0
    for j in range(band_start[b], band_start[b + 1]):
        _zbuffer_rows(band_tris[j], y_lo, y_hi, span_start, span_y, span_x0, span_x1, zplane,
                      ids, inv_depth, coverage)
    if diagnostics:
        _depth_rows(y_lo, y_hi, ids, inv_depth)


@numba.njit(cache=True, error_model="numpy")
def spans_and_planes(sx, sy, inv_w, width, height):
    n = sx.shape[0]
    span_start = np.zeros(n + 1, dtype=np.int64)
    for t in range(n):
        span_start[t + 1] = span_start[t] + _span_count(t, sx, sy, height)
    n_spans = span_start[n]
    span_y = np.empty(n_spans, dtype=np.int64)
    span_x0 = np.empty(n_spans, dtype=np.int64)
    span_x1 = np.empty(n_spans, dtype=np.int64)
    planes = np.empty((n, 3, 3))
    zplane = np.empty((n, 3))
    for t in range(n):
        _walk_and_planes(t, sx, sy, inv_w, width, height, span_start, span_y, span_x0, span_x1,
                         planes, zplane)
    return span_start, span_y, span_x0, span_x1, planes, zplane


@numba.njit(cache=True, inline="always", error_model="numpy")
def _depth_test_span(uy, yc, x0, x1, pa, pb, pc, tid, ids, inv_depth):
    """Pixels ``x0 .. x1`` of row ``uy`` (centre ``yc``) depth-tested against the ``1/w``
    plane ``(pa, pb, pc)``, ``ids`` set to ``tid`` where nearer: branch-free (selects), ``x + 0.5``
    counted in float (integers and halves are exact in float64), so the loop compiles to SIMD."""
    xc = x0 + 0.5
    for x in range(x0, x1 + 1):
        ux = np.uint64(x)
        iw = pa * xc + pb * yc + pc
        d = inv_depth[uy, ux]
        nearer = iw > d
        inv_depth[uy, ux] = iw if nearer else d
        ids[uy, ux] = tid if nearer else ids[uy, ux]
        xc += 1.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def band_span_range(t, y_lo, y_hi, span_start, span_y):
    """The spans ``lo .. hi - 1`` of triangle ``t`` that lie on rows ``y_lo .. y_hi - 1`` (its
    spans are consecutive rows from ``span_y[span_start[t]]``)."""
    k0, k1 = span_start[t], span_start[t + 1]
    if k1 == k0:
        return k0, k0
    first = span_y[k0]
    return k0 + min(k1 - k0, max(0, y_lo - first)), min(k1, k0 + max(0, y_hi - first))


@numba.njit(cache=True, inline="always", error_model="numpy")
def depth_test_rows(t, y_lo, y_hi, span_start, span_y, span_x0, span_x1, zplane, ids, inv_depth):
    """Triangle ``t``'s spans on rows ``y_lo .. y_hi - 1`` into the z-buffer, branch-free
    (:func:`_depth_test_span`; no coverage count): the band-by-band z-buffer of a fused frame."""
    lo, hi = band_span_range(t, y_lo, y_hi, span_start, span_y)
    pa, pb, pc = zplane[t, 0], zplane[t, 1], zplane[t, 2]
    tid = np.int32(t)
    for k in range(lo, hi):
        y = span_y[k]
        _depth_test_span(np.uint64(y), y + 0.5, span_x0[k], span_x1[k], pa, pb, pc, tid, ids,
                         inv_depth)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _zbuffer_triangle(t, span_start, span_y, span_x0, span_x1, zplane, ids, inv_depth, coverage,
                      count):
    """All of triangle ``t``'s spans into the z-buffer (``count``: the coverage count too):
    :func:`_zbuffer_rows` without the row window, the pixel indices unsigned (Numba then
    emits no negative-index wraparound per access). Both make the loop faster here: 0.52 ms
    against 1.1 ms for the 46 000 spans of sphere-high."""
    pa, pb, pc = zplane[t, 0], zplane[t, 1], zplane[t, 2]
    tid = np.int32(t)
    for k in range(span_start[t], span_start[t + 1]):
        y = span_y[k]
        uy = np.uint64(y)
        yc = y + 0.5
        x0 = span_x0[k]
        if count:
            for x in range(x0, span_x1[k] + 1):
                ux = np.uint64(x)
                iw = pa * (x + 0.5) + pb * yc + pc
                coverage[uy, ux] += 1
                if iw > inv_depth[uy, ux]:
                    inv_depth[uy, ux] = iw
                    ids[uy, ux] = t
        else:
            _depth_test_span(uy, yc, x0, span_x1[k], pa, pb, pc, tid, ids, inv_depth)


@numba.njit(cache=True, error_model="numpy")
def raster_core(sx, sy, inv_w, width, height, ids, inv_depth, coverage, diagnostics=True,
                clear=True):
    """Spans, barycentric planes and the z-buffer (see :mod:`renderer.raster.spans`), one
    thread, into the ``(height, width)`` buffers given (any contents: they are cleared
    first; ``clear`` False: the caller has cleared ``ids`` to -1 and ``inv_depth`` to 0).
    ``diagnostics`` False: no coverage count and ``inv_depth`` left as ``1/w`` (only the tests
    read depth and coverage; a frame needs the ids)."""
    span_start, span_y, span_x0, span_x1, planes, zplane = spans_and_planes(sx, sy, inv_w,
                                                                             width, height)
    if clear:
        ids[:] = -1
        inv_depth[:] = 0.0
    if diagnostics:
        coverage[:] = 0
        for t in range(sx.shape[0]):
            _zbuffer_triangle(t, span_start, span_y, span_x0, span_x1, zplane, ids, inv_depth,
                              coverage, True)
        _depth_rows(0, height, ids, inv_depth)
    else:
        for t in range(sx.shape[0]):
            _zbuffer_triangle(t, span_start, span_y, span_x0, span_x1, zplane, ids, inv_depth,
                              coverage, False)
    return span_start, span_y, span_x0, span_x1, planes


@numba.njit(cache=True, parallel=True, error_model="numpy")
def raster_core_parallel(sx, sy, inv_w, width, height, ids, inv_depth, coverage,
                         diagnostics=True):
    """:func:`raster_core` on Numba's threads: spans and planes in parallel over triangles,
    the bands of the z-buffer in parallel (each band takes its triangles in order: the same
    buffers; ``diagnostics`` as there)."""
    n = sx.shape[0]
    counts = np.empty(n, dtype=np.int64)
    for t in numba.prange(n):
        counts[t] = _span_count(t, sx, sy, height)
    span_start = np.zeros(n + 1, dtype=np.int64)
    for t in range(n):
        span_start[t + 1] = span_start[t] + counts[t]
    n_spans = span_start[n]
    span_y = np.empty(n_spans, dtype=np.int64)
    span_x0 = np.empty(n_spans, dtype=np.int64)
    span_x1 = np.empty(n_spans, dtype=np.int64)
    planes = np.empty((n, 3, 3))
    zplane = np.empty((n, 3))
    for t in numba.prange(n):
        _walk_and_planes(t, sx, sy, inv_w, width, height, span_start, span_y, span_x0, span_x1,
                         planes, zplane)
    n_bands = (height + BAND - 1) // BAND
    band_start, band_tris = bin_by_band(span_start, span_y, n_bands)
    for b in numba.prange(n_bands):
        _zbuffer_band(b, band_start, band_tris, span_start, span_y, span_x0, span_x1, zplane,
                      ids, inv_depth, coverage, diagnostics)
    return span_start, span_y, span_x0, span_x1, planes


@numba.njit(cache=True, error_model="numpy")
def row_extents(span_y, span_x0, span_x1, height):
    """Per row the first and last pixel any span covers (``lo > hi``: none)."""
    lo = np.full(height, np.iinfo(np.int64).max, dtype=np.int64)
    hi = np.full(height, -1, dtype=np.int64)
    for k in range(span_y.shape[0]):
        y = span_y[k]
        if span_x0[k] <= span_x1[k]:
            lo[y] = min(lo[y], span_x0[k])
            hi[y] = max(hi[y], span_x1[k])
    return lo, hi


@numba.njit(cache=True, error_model="numpy")
def clear_extents(ids, inv_depth, lo, hi):
    """``ids`` to -1 and ``inv_depth`` to 0 on every row's ``lo .. hi``."""
    for y in range(lo.shape[0]):
        for x in range(lo[y], hi[y] + 1):
            ids[y, x] = -1
            inv_depth[y, x] = 0.0


class RasterTarget:
    """The visibility buffers (ids, depth, coverage) kept from frame to frame, as a GPU keeps
    its depth buffer: a frame rasterised into a target reuses memory (no new 4 MB of pages to
    fault in per frame), and only what the last frame wrote is cleared: per row the extent of
    its spans (:func:`row_extents`), or all of it after a frame with diagnostics (their depth
    and coverage cover the image) and for new buffers. The ``Raster`` a frame returns shares
    the buffers: valid until the next frame into the same target."""

    def __init__(self):
        self.buffers = None  # (ids, depth, coverage)
        self.written = None  # (lo, hi) per row of the last frame; None: clear everything

    def get(self, width: int, height: int):
        """The buffers for the next frame of ``width`` x ``height``, and whether they are
        already clear (ids -1, depth 0 everywhere)."""
        buffers, written = self.take(width, height)
        if written is not None:
            clear_extents(buffers[0], buffers[1], *written)
        return buffers, written is not None

    def take(self, width: int, height: int):
        """The buffers for the next frame of ``width`` x ``height`` as they are, and what the
        last frame wrote in them (per row ``(lo, hi)``; None: unknown, clear everything); the
        caller clears them (a fused frame does, band by band)."""
        if self.buffers is None or self.buffers[0].shape != (height, width):
            self.buffers = (np.empty((height, width), dtype=np.int32),
                            np.empty((height, width)), np.empty((height, width), dtype=np.int32))
            self.written = None
        written, self.written = self.written, None  # until the frame says what it wrote
        return self.buffers, written


def rasterise_fast(positions, normals, material, source, sx, sy, inv_w, width, height,
                   threads: int = 1, target: RasterTarget | None = None,
                   diagnostics: bool = True) -> Raster:
    """:func:`renderer.raster.spans.rasterise`, compiled in one pass (``threads > 1``: on Numba's
    threads, the same buffers), into ``target``'s buffers (None: new ones); ``diagnostics``
    False: ``depth`` and ``coverage`` are None (not computed: a frame needs only the ids)."""
    sx = np.ascontiguousarray(sx, dtype=np.float64)
    sy = np.ascontiguousarray(sy, dtype=np.float64)
    inv_w = np.ascontiguousarray(inv_w, dtype=np.float64)
    tgt = target or RasterTarget()
    (ids, depth, coverage), clean = tgt.get(int(width), int(height))
    if threads > 1:  # its bands clear their own rows
        span_start, span_y, span_x0, span_x1, planes = raster_core_parallel(
            sx, sy, inv_w, int(width), int(height), ids, depth, coverage, bool(diagnostics))
    else:
        span_start, span_y, span_x0, span_x1, planes = raster_core(
            sx, sy, inv_w, int(width), int(height), ids, depth, coverage, bool(diagnostics),
            not clean)
    if not diagnostics:
        tgt.written = row_extents(span_y, span_x0, span_x1, int(height))
        depth = coverage = None
    return Raster(width, height, positions, normals, material, source, sx, sy, inv_w, planes,
                  span_start, span_y, span_x0, span_x1, ids, depth, coverage)


def prepare_raster_fast(scene, threads: int = 1, target: RasterTarget | None = None,
                        diagnostics: bool = True) -> Raster:
    """Project, clip at the near plane, cull back faces, walk spans, resolve visibility (into
    ``target``'s buffers, kept from frame to frame; None: new ones; ``diagnostics`` as in
    :func:`rasterise_fast`)."""
    view = scene.view
    return rasterise_fast(*visible_triangles(scene), view.width, view.height, threads, target,
                          diagnostics)


def visible_triangles(scene):
    """Projected, clipped at the near plane, back faces culled: the kept triangles'
    ``(positions, normals, material, source, sx, sy, 1/w)``, unclipped ones in input order,
    then the clipped ones (the order of :func:`prepare_raster_numpy`)."""
    view = scene.view
    check_fits(len(scene.positions), view.width, view.height, "scene arrays")
    positions = np.ascontiguousarray(scene.positions, dtype=np.float64)
    normals = np.ascontiguousarray(scene.normals, dtype=np.float64)
    status, cam, sx, sy, inv_w = project_and_cull(
        positions, view.origin, view.right, view.up, view.forward, float(view.tan_x),
        float(view.tan_y), int(view.width), int(view.height), float(view.near))
    pos, nrm, mat, src, ksx, ksy, kiw = gather(status, positions, normals, scene.material,
                                               sx, sy, inv_w)
    partial = np.flatnonzero(status == 2)
    if len(partial):  # triangles crossing the near plane: the NumPy clipper, appended
        m = np.repeat(scene.material[partial, None, None].astype(float), 3, axis=1)
        c, (p2, n2, m2), s2 = clip_near(cam[partial], [positions[partial], normals[partial], m],
                                        view.near)
        s2 = partial[s2]
        csx, csy, ciw = view.to_screen(c)
        keep = front_facing(csx, csy)
        pos = np.concatenate([pos, p2[keep]])
        nrm = np.concatenate([nrm, n2[keep]])
        mat = np.concatenate([mat, m2[keep, 0, 0].astype(np.int64)])
        src = np.concatenate([src, s2[keep]])
        ksx = np.concatenate([ksx, csx[keep]])
        ksy = np.concatenate([ksy, csy[keep]])
        kiw = np.concatenate([kiw, ciw[keep]])
    return pos, nrm, mat, src, ksx, ksy, kiw


def prepare_raster_numpy(scene) -> Raster:
    """The NumPy formulation of the raster pass (the oracle the compiled pass must equal)."""
    from shadebench.renderer.raster.spans import rasterise
    view = scene.view
    cam = view.to_camera(scene.positions)
    mat = np.repeat(scene.material[:, None, None].astype(float), 3, axis=1)
    cam, (pos, nrm, mat), src = clip_near(cam, [scene.positions, scene.normals, mat], view.near)
    sx, sy, inv_w = view.to_screen(cam)
    keep = front_facing(sx, sy)
    return rasterise(np.ascontiguousarray(pos[keep]), np.ascontiguousarray(nrm[keep]),
                     mat[keep, 0, 0].astype(np.int64), src[keep],
                     sx[keep], sy[keep], inv_w[keep], view.width, view.height)
