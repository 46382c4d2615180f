"""Structure-adaptive shading (``SA``, thesis chapters 2-3): choose per triangle the model and
the shading method before shading.

Edge maxima: on edge AB with unit vertex normals, the normalised linear interpolation
``N(t)`` maximises ``N(t).H`` at ``t* = (q - p c) / ((p + q)(1 - c))``, ``p = N_A.H``,
``q = N_B.H``, ``c = N_A.N_B`` (the thesis's ``t1`` with its angles' cosines), used when
``t*`` is in (0, 1); otherwise the maximum is at a vertex. A maximum wholly inside the
triangle happens when ``H`` lies inside the spherical triangle of the vertex normals: then
the specular term is always computed (the thesis's rule for that risk).

Per triangle and light (``H`` taken at the centroid and at each vertex, the largest
``N.H`` kept, since a local light and viewer make ``H`` vary; ``L`` at the centroid): the
highest specular value
``ks E spec(s_max)`` (Blinn ``s = N.H``; Phong ``V.R = 2(N.H)^2 - 1`` at the normal of the
maximum) decides whether the specular term can be visible (``>= threshold``); the range of
the diffuse term ``E kd (max N.L - min N.L)`` over vertices and edge maxima decides between
per-pixel diffuse, Gouraud (``< gouraud_delta``) and flat (``< flat_delta``).
Modes (:data:`MODES`): ``MODE_FULL`` (0), ``MODE_DIFFUSE`` per pixel (1), ``MODE_GOURAUD`` (2),
``MODE_FLAT`` (3).

The thesis's rule takes ``H`` and ``L`` constant over a triangle (distant light and viewer).
With a local light and viewer both move over a triangle, and over a long or large one (the
``near`` scene's receding side strips, the ``cylinder``'s caps) by tens of degrees: sampling
them at four points missed highlights between the samples (``near``) and a point light's
diffuse gradient over a flat cap (``cylinder``; the errors that caused before this bound:
docs/measurements.md). So the specular test uses the bound
``N.H <= cos(max(0, angle(N, H_c)_min - delta))`` with ``delta`` the angle the vertices'
``H`` span around the centroid's ``H_c``, and the diffuse range is taken with ``L`` and
``1/d^2`` at the centroid and every vertex.
"""
import math

import numba
import numpy as np

# SA's per-triangle modes, cheapest last (a triangle takes the cheapest mode no light rules out)
MODE_FULL = 0  # the whole model per pixel
MODE_DIFFUSE = 1  # diffuse + ambient per pixel (no visible highlight)
MODE_GOURAUD = 2  # diffuse + ambient at the vertices, interpolated
MODE_FLAT = 3  # one diffuse + ambient colour
MODES = {MODE_FULL: "full", MODE_DIFFUSE: "diffuse", MODE_GOURAUD: "Gouraud", MODE_FLAT: "flat"}


@numba.njit(cache=True, inline="always")
def edge_t_star(na, nb, h):
    """SA's edge maximum on edge AB (unit normals ``na``, ``nb``): the ``t`` where the
    normalised ``N(t).h`` is largest, ``t* = (q - p c) / ((p + q)(1 - c))``, ``p = na.h``,
    ``q = nb.h``, ``c = na.nb``; -1 when the denominator vanishes. The caller checks
    ``t*`` in (0, 1)."""
    p = na[0] * h[0] + na[1] * h[1] + na[2] * h[2]
    q = nb[0] * h[0] + nb[1] * h[1] + nb[2] * h[2]
    c = na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2]
    den = (p + q) * (1.0 - c)
    if abs(den) < 1e-15:
        return -1.0
    return (q - p * c) / den


@numba.njit(cache=True)
def _lerp_dot(na, nb, t, h):
    x = na[0] + t * (nb[0] - na[0])
    y = na[1] + t * (nb[1] - na[1])
    z = na[2] + t * (nb[2] - na[2])
    return (x * h[0] + y * h[1] + z * h[2]) / math.sqrt(x * x + y * y + z * z)


@numba.njit(cache=True)
def extremes_over_triangle(n, h):
    """(max, min) of the normalised interpolated normal's dot with ``h`` over the vertices
    and the edge maxima; max = 1 when ``h`` is inside the vertex normals' spherical triangle."""
    hi, lo = -2.0, 2.0
    for i in range(3):
        d = n[i, 0] * h[0] + n[i, 1] * h[1] + n[i, 2] * h[2]
        hi, lo = max(hi, d), min(lo, d)
    for e in range(3):
        a, b = e, (e + 1) % 3
        t = edge_t_star(n[a], n[b], h)
        if 0.0 < t < 1.0:
            d = _lerp_dot(n[a], n[b], t, h)
            hi, lo = max(hi, d), min(lo, d)
    pos_ = 0
    neg_ = 0
    for e in range(3):
        a, b = n[e], n[(e + 1) % 3]
        cx = a[1] * b[2] - a[2] * b[1]
        cy = a[2] * b[0] - a[0] * b[2]
        cz = a[0] * b[1] - a[1] * b[0]
        sd = cx * h[0] + cy * h[1] + cz * h[2]
        pos_ += sd > 0
        neg_ += sd < 0
    inside = pos_ == 3 or neg_ == 3
    if inside and (n[0, 0] + n[1, 0] + n[2, 0]) * h[0] + (n[0, 1] + n[1, 1] + n[2, 1]) * h[1] \
            + (n[0, 2] + n[1, 2] + n[2, 2]) * h[2] > 0:
        hi = 1.0
    return hi, lo


@numba.njit(cache=True)
def _centre_and_view(pos, nrm, t, eye, n):
    for i in range(3):
        inv = 1.0 / math.sqrt(nrm[t, i, 0] ** 2 + nrm[t, i, 1] ** 2 + nrm[t, i, 2] ** 2)
        for k in range(3):
            n[i, k] = nrm[t, i, k] * inv
    cx = (pos[t, 0, 0] + pos[t, 1, 0] + pos[t, 2, 0]) / 3.0
    cy = (pos[t, 0, 1] + pos[t, 1, 1] + pos[t, 2, 1]) / 3.0
    cz = (pos[t, 0, 2] + pos[t, 1, 2] + pos[t, 2, 2]) / 3.0
    vx, vy, vz = eye[0] - cx, eye[1] - cy, eye[2] - cz
    inv = 1.0 / math.sqrt(vx * vx + vy * vy + vz * vz)
    return (cx, cy, cz), (vx * inv, vy * inv, vz * inv)


@numba.njit(cache=True)
def _light_dir(light_kind, light_vec, light_rgb, li, c):
    if light_kind[li] == 0:
        lx, ly, lz = light_vec[li, 0] - c[0], light_vec[li, 1] - c[1], light_vec[li, 2] - c[2]
        d2 = lx * lx + ly * ly + lz * lz
        inv = 1.0 / math.sqrt(d2)
        e = max(light_rgb[li, 0], max(light_rgb[li, 1], light_rgb[li, 2])) / d2
        return (lx * inv, ly * inv, lz * inv), e
    e = max(light_rgb[li, 0], max(light_rgb[li, 1], light_rgb[li, 2]))
    return (light_vec[li, 0], light_vec[li, 1], light_vec[li, 2]), e


@numba.njit(cache=True)
def classify(pos, nrm, tri_mat, mat_model, mat_kd, mat_ks, mat_n, light_kind, light_vec,
             light_rgb, eye, threshold, gouraud_delta, flat_delta):
    """SA's per-triangle mode (:data:`MODES`), the cheapest that no light rules out:
    ``MODE_FULL`` when ``ks E s_max^n`` (``s_max`` a bound on the triangle's ``N.H`` or ``V.R``)
    reaches ``threshold`` for some light; otherwise, by the range of ``kd E N.L`` over the
    triangle, ``MODE_DIFFUSE`` (``>= gouraud_delta``), ``MODE_GOURAUD`` (``>= flat_delta``) or
    ``MODE_FLAT``. See the module docstring for the bounds."""
    T = pos.shape[0]
    mode = np.empty(T, dtype=np.int64)
    n = np.empty((3, 3))
    for t in range(T):
        c, v = _centre_and_view(pos, nrm, t, eye, n)
        m = tri_mat[t]
        kd = max(mat_kd[m, 0], max(mat_kd[m, 1], mat_kd[m, 2]))
        best = MODE_FLAT
        for li in range(light_kind.shape[0]):
            l, e = _light_dir(light_kind, light_vec, light_rgb, li, c)
            s_max = -1.0
            s_c = -1.0
            h_c = (0.0, 0.0, 0.0)
            spread_cos = 1.0
            for j in range(4):  # H at the centroid and at each vertex (local light and viewer)
                if j == 0:
                    lj, vj = l, v
                else:
                    q = (pos[t, j - 1, 0], pos[t, j - 1, 1], pos[t, j - 1, 2])
                    lj, _ = _light_dir(light_kind, light_vec, light_rgb, li, q)
                    wx, wy, wz = eye[0] - q[0], eye[1] - q[1], eye[2] - q[2]
                    wn = math.sqrt(wx * wx + wy * wy + wz * wz)
                    vj = (wx / wn, wy / wn, wz / wn)
                hx, hy, hz = lj[0] + vj[0], lj[1] + vj[1], lj[2] + vj[2]
                hn = math.sqrt(hx * hx + hy * hy + hz * hz)
                if hn > 0:
                    hj = (hx / hn, hy / hn, hz / hn)
                    s_j, _ = extremes_over_triangle(n, hj)
                    s_max = max(s_max, s_j)
                    if j == 0:
                        s_c, h_c = s_j, hj
                    else:
                        spread_cos = min(spread_cos, hj[0] * h_c[0] + hj[1] * h_c[1] + hj[2] * h_c[2])
            # H moves over the triangle (local light and viewer): its direction at an interior
            # point lies within the angle ``delta`` of the centroid's H that the vertices' H span,
            # so N.H anywhere is at most cos(max(0, angle(N, H_c)_min - delta)). Without this
            # bound a highlight inside a long or large triangle, between the samples, is missed
            # (the ``near`` and ``cylinder`` scenes).
            if s_c > -1.0:
                delta = math.acos(min(1.0, max(-1.0, spread_cos)))
                theta = math.acos(min(1.0, max(-1.0, s_c)))
                s_max = max(s_max, math.cos(max(0.0, theta - delta)))
            s = s_max if mat_model[m] == 1 else 2.0 * s_max * s_max - 1.0
            if s > 0 and mat_ks[m] * e * s ** mat_n[m] >= threshold:
                best = MODE_FULL
                break
            # the diffuse term's range over the triangle: the normals' spread under L and E at
            # the centroid and at each vertex (a point light's L and 1/d^2 move over a large
            # triangle: a flat cap under a near light is not of one colour)
            top, bottom = -1.0, 1e300
            for j in range(4):
                if j == 0:
                    lj, ej = l, e
                else:
                    q = (pos[t, j - 1, 0], pos[t, j - 1, 1], pos[t, j - 1, 2])
                    lj, ej = _light_dir(light_kind, light_vec, light_rgb, li, q)
                d_hi, d_lo = extremes_over_triangle(n, lj)
                top = max(top, ej * max(d_hi, 0.0))
                bottom = min(bottom, ej * max(d_lo, 0.0))
            spread = kd * (top - bottom)
            want = MODE_DIFFUSE if spread >= gouraud_delta else (MODE_GOURAUD if spread >= flat_delta else MODE_FLAT)
            best = min(best, want)
        mode[t] = best
    return mode


@numba.njit(cache=True)
def edge_maxima(pos, nrm, eye, light_kind, light_vec):
    """Per triangle the parameter ``t*`` of each edge (12, 13, 23) where ``N.H`` of the first
    light is largest, or 0.5 where ``t*`` is outside (0.02, 0.98): S2's edge-maximum samples."""
    T = pos.shape[0]
    out = np.full((T, 3), 0.5)
    n = np.empty((3, 3))
    ones = np.ones((1, 3))
    for t in range(T):
        c, v = _centre_and_view(pos, nrm, t, eye, n)
        l, _ = _light_dir(light_kind, light_vec, ones, 0, c)
        hx, hy, hz = l[0] + v[0], l[1] + v[1], l[2] + v[2]
        hn = math.sqrt(hx * hx + hy * hy + hz * hz)
        h = (hx / hn, hy / hn, hz / hn)
        for e in range(3):
            a, b = (0, 1) if e == 0 else ((0, 2) if e == 1 else (1, 2))
            ts = edge_t_star(n[a], n[b], h)
            if 0.02 < ts < 0.98:
                out[t, e] = ts
    return out


def sa_modes(scene, raster, threshold, gouraud_delta, flat_delta):
    """SA's per-triangle mode (:data:`renderer.shading.adaptive.MODES`: ``MODE_FULL``,
    ``MODE_DIFFUSE`` per pixel, ``MODE_GOURAUD``, ``MODE_FLAT``)."""
    return classify(raster.positions, raster.normals, raster.material, scene.mat_model,
                             scene.mat_kd, scene.mat_ks, scene.mat_n, scene.light_kind,
                             scene.light_vec, scene.light_rgb, scene.eye, float(threshold),
                             float(gouraud_delta), float(flat_delta))
