"""The illumination model and the classic span kernels, as one kernel template.

Per RGB channel, with unit normal ``N``, unit view vector ``V = normalise(eye - P)``::

    I = ka kd A + sum_l E_l (kd max(N.L, 0) + ks spec(s, c) [N.L > 0])

``s = V.R = 2 (N.L)(N.V) - L.V`` (Phong, ``R`` the reflection of ``L``) or
``s = N.H``, ``H = normalise(L + V)`` (Blinn). ``E_l = I_l / d^2`` and ``L = (P_l - P)/d`` for a
point light, ``E_l`` and the fixed ``L`` for a directional one. ``spec`` is a ``B*`` function
of :mod:`renderer.shading.specular` with the material's coefficients ``c`` (default ``B0``, exact
``x^n``); :mod:`renderer.shading.kernels` instantiates this module for other functions and dtypes.

Kernels (every one shades only the pixels whose visible triangle it is walking):

- ``phong_kernel``: per pixel the interpolated normal, normalised (sqrt + division): thesis
  "classic" / ``V0``; pixels are gathered into batches of ``CHUNK`` and shaded stage by
  stage (:func:`shade_batch`, SIMD where LLVM vectorises), with exactly the arithmetic of
  the pixel-at-a-time ``phong_kernel_scalar`` (the same image bit for bit);
  ``phong_kernel_parallel`` runs it on several threads.
- ``gouraud_kernel``: the model at the vertices; along a span the constant per-triangle
  increments of ``I`` (screen-linear) or of ``I/w`` and ``1/w`` (perspective-correct):
  ``C-G1``.
- ``flat_kernel``: the model once per triangle, face normal at the centroid.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from shadebench.renderer.shading.specular import F, b0_pow as spec_fn  # codegen: specular
from shadebench.renderer.shading.exact_pow import certify_rows, integer_exponent, power_rows
from shadebench.renderer.raster.compiled import band_span_range, depth_test_rows

EXACT_POW = True  # codegen: exact pow (B0 in float64: the batched exact pow of exact_pow.py)
POW_BATCH = 16  # the fewest pixels a batch hands to the batched exact pow

CHUNK = 256  # pixels per batch of the Phong kernel (shade_batch)
# The helpers below are compiled as functions that LLVM inlines into the kernels
# (inline="never", Numba's default). Numba's own inlining (inline="always") gives the same
# images but type-infers every helper again inside every kernel: each phong-bX kernel took
# several times as long to compile.


@numba.njit(cache=True, inline="never", error_model="numpy")
def interpolate3(a, t, b0, b1, b2):
    """``b0 a[t, 0] + b1 a[t, 1] + b2 a[t, 2]``: a vertex attribute of triangle ``t`` (an
    ``(T, 3, 3)`` array) at the point with barycentric weights ``b``."""
    return (b0 * a[t, 0, 0] + b1 * a[t, 1, 0] + b2 * a[t, 2, 0],
            b0 * a[t, 0, 1] + b1 * a[t, 1, 1] + b2 * a[t, 2, 1],
            b0 * a[t, 0, 2] + b1 * a[t, 1, 2] + b2 * a[t, 2, 2])


@numba.njit(cache=True, inline="never", error_model="numpy")
def plane_at(planes, t, xc, yc):
    """Screen-linear barycentrics ``lambda_i = A_i x + B_i y + C_i`` of triangle ``t``."""
    return (planes[t, 0, 0] * xc + planes[t, 0, 1] * yc + planes[t, 0, 2],
            planes[t, 1, 0] * xc + planes[t, 1, 1] * yc + planes[t, 1, 2],
            planes[t, 2, 0] * xc + planes[t, 2, 1] * yc + planes[t, 2, 2])


@numba.njit(cache=True, inline="never", error_model="numpy")
def perspective_weights(l0, l1, l2, w0, w1, w2):
    """Perspective-correct weights ``b_i = lambda_i w_i / sum_j lambda_j w_j`` (``w = 1/depth``;
    all ``w = 1``: the screen-linear weights)."""
    b0, b1, b2 = l0 * w0, l1 * w1, l2 * w2
    s = F(1.0) / (b0 + b1 + b2)
    return b0 * s, b1 * s, b2 * s


@numba.njit(cache=True, inline="never", error_model="numpy")
def specular_cosine(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndl, blinn):
    """``s``: ``N.H`` with ``H = normalise(L + V)`` (Blinn; 0 if ``L + V = 0``) or
    ``V.R = 2 (N.L)(N.V) - L.V`` (Phong), ``ndl = N.L``."""
    if blinn:
        hx, hy, hz = lx + vx, ly + vy, lz + vz
        hn = math.sqrt(hx * hx + hy * hy + hz * hz)
        return (nx * hx + ny * hy + nz * hz) / hn if hn > F(0.0) else F(0.0)
    return F(2.0) * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)


@numba.njit(cache=True, error_model="numpy")
def shade_point(px, py, pz, nx, ny, nz, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                light_kind, light_vec, light_rgb, ambient, eye, spec_on=True):
    """RGB radiance at world point P with unit normal N for material ``m`` (without the
    specular term when ``spec_on`` is False: structure-adaptive shading's diffuse model)."""
    vx, vy, vz = eye[0] - px, eye[1] - py, eye[2] - pz
    inv = F(1.0) / math.sqrt(vx * vx + vy * vy + vz * vz)
    vx, vy, vz = vx * inv, vy * inv, vz * inv
    ka = mat_ka[m]
    kr, kg, kb = mat_kd[m, 0], mat_kd[m, 1], mat_kd[m, 2]
    ks, blinn = mat_ks[m], mat_model[m] == 1
    coef = mat_coef[m]
    r, g, b = ka * kr * ambient[0], ka * kg * ambient[1], ka * kb * ambient[2]
    for li in range(light_kind.shape[0]):
        if light_kind[li] == 0:
            lx, ly, lz = light_vec[li, 0] - px, light_vec[li, 1] - py, light_vec[li, 2] - pz
            d2 = lx * lx + ly * ly + lz * lz
            inv = F(1.0) / math.sqrt(d2)
            lx, ly, lz = lx * inv, ly * inv, lz * inv
            att = F(1.0) / d2
        else:
            lx, ly, lz = light_vec[li, 0], light_vec[li, 1], light_vec[li, 2]
            att = F(1.0)
        ndl = nx * lx + ny * ly + nz * lz
        if ndl <= F(0.0):
            continue
        if not spec_on:
            r += att * light_rgb[li, 0] * kr * ndl
            g += att * light_rgb[li, 1] * kg * ndl
            b += att * light_rgb[li, 2] * kb * ndl
            continue
        s = specular_cosine(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndl, blinn)
        spec = ks * spec_fn(s, coef) if s > F(0.0) else F(0.0)
        r += att * light_rgb[li, 0] * (kr * ndl + spec)
        g += att * light_rgb[li, 1] * (kg * ndl + spec)
        b += att * light_rgb[li, 2] * (kb * ndl + spec)
    return r, g, b


# scratch rows of the batched Phong kernel, CHUNK values each at constant offsets
_PX, _PY, _PZ, _NX, _NY, _NZ, _VX, _VY, _VZ, _R, _G, _B, _NDL, _S, _ATT, _SPEC = range(16)
_L0, _L1, _L2 = _VX, _VY, _VZ  # the screen-linear weights, until interpolate_batch
_BH, _BL, _AH, _AL, _IDX = range(16, 21)  # the exact pow's double-doubles (exact_pow.py)
_ROWS = 21
# the rows a kernel that gathers its own batches writes (span_kernels)
ROWS, L0, L1, L2, NX, NY, NZ = _ROWS, _L0, _L1, _L2, _NX, _NY, _NZ


@numba.njit(cache=True, inline="never", error_model="numpy")
def _interpolate(sc, lo, hi, t, w0, w1, w2, pos, nrm, normals):
    """Batch entries ``lo .. hi - 1`` (pixels of triangle ``t``): the perspective-correct
    weights from the screen-linear ones, then position and (``normals``) normal, the sums of
    :func:`interpolate3` in its order. The vertex attributes are read into scalars first, so
    that the loop touches only the batch; its indices are unsigned: an index Numba cannot
    prove non-negative (``lo`` is an argument) gets a negative-index wraparound test on every
    access, which also kept LLVM from vectorising this loop (0.85 ms -> 0.35 ms on sphere-med)."""
    C = CHUNK
    U = np.uint64
    p00, p01, p02 = pos[t, 0, 0], pos[t, 0, 1], pos[t, 0, 2]
    p10, p11, p12 = pos[t, 1, 0], pos[t, 1, 1], pos[t, 1, 2]
    p20, p21, p22 = pos[t, 2, 0], pos[t, 2, 1], pos[t, 2, 2]
    n00, n01, n02 = nrm[t, 0, 0], nrm[t, 0, 1], nrm[t, 0, 2]
    n10, n11, n12 = nrm[t, 1, 0], nrm[t, 1, 1], nrm[t, 1, 2]
    n20, n21, n22 = nrm[t, 2, 0], nrm[t, 2, 1], nrm[t, 2, 2]
    for j in range(hi - lo):
        i = U(lo) + U(j)
        b0, b1, b2 = perspective_weights(sc[U(_L0 * C) + i], sc[U(_L1 * C) + i], sc[U(_L2 * C) + i],
                                         w0, w1, w2)
        sc[U(_PX * C) + i] = b0 * p00 + b1 * p10 + b2 * p20
        sc[U(_PY * C) + i] = b0 * p01 + b1 * p11 + b2 * p21
        sc[U(_PZ * C) + i] = b0 * p02 + b1 * p12 + b2 * p22
        if normals:
            sc[U(_NX * C) + i] = b0 * n00 + b1 * n10 + b2 * n20
            sc[U(_NY * C) + i] = b0 * n01 + b1 * n11 + b2 * n21
            sc[U(_NZ * C) + i] = b0 * n02 + b1 * n12 + b2 * n22


@numba.njit(cache=True, error_model="numpy")
def interpolate_batch(sc, lo, hi, t, w0, w1, w2, pos, nrm):
    """Batch entries ``lo .. hi - 1``: position and normal (:func:`_interpolate`)."""
    _interpolate(sc, lo, hi, t, w0, w1, w2, pos, nrm, True)


@numba.njit(cache=True, error_model="numpy")
def interpolate_positions(sc, lo, hi, t, w0, w1, w2, pos):
    """:func:`interpolate_batch` for the positions only (the normals of batch entries
    ``lo .. hi - 1`` are already in ``sc[_N*]``: a V* strategy computed them)."""
    _interpolate(sc, lo, hi, t, w0, w1, w2, pos, pos, False)


@numba.njit(cache=True, inline="never", error_model="numpy")
def _light_stage(sc, count, qx, qy, qz, point, specular, blinn):
    """One light over the batch: ``L`` (towards the point light at ``q``, or the direction
    ``q``), its attenuation, ``N.L`` and ``s`` (0 where ``N.L <= 0``) into ``sc``, with
    :func:`shade_point`'s arithmetic. ``point``, ``specular`` and ``blinn`` are constants at
    every call, so that each combination compiles to its own branch-free (SIMD) loop."""
    C = CHUNK
    for i in range(count):  # L, attenuation, N.L, s
        nx, ny, nz = sc[_NX * C + i], sc[_NY * C + i], sc[_NZ * C + i]
        vx, vy, vz = sc[_VX * C + i], sc[_VY * C + i], sc[_VZ * C + i]
        if point:
            lx, ly, lz = qx - sc[_PX * C + i], qy - sc[_PY * C + i], qz - sc[_PZ * C + i]
            d2 = lx * lx + ly * ly + lz * lz
            inv = F(1.0) / math.sqrt(d2)
            lx, ly, lz = lx * inv, ly * inv, lz * inv
            att = F(1.0) / d2
        else:
            lx, ly, lz = qx, qy, qz
            att = F(1.0)
        ndl = nx * lx + ny * ly + nz * lz
        if not specular:  # diffuse + ambient: no s
            s = F(0.0)
        else:
            s = specular_cosine(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndl, blinn)
        sc[_NDL * C + i] = ndl
        sc[_S * C + i] = s if ndl > F(0.0) else F(0.0)
        sc[_ATT * C + i] = att


@numba.njit(cache=True, inline="never", error_model="numpy")
def _exact_pow_stage(sc, count, ks, coef):
    """``sc[_SPEC] = ks spec_fn(s, coef)`` where ``s > 0``, else 0, for B0 with an integer
    exponent: the lit pixels' ``min(s, 1)`` compacted, raised to ``n`` in double-double
    (:func:`exact_pow.power_rows`, SIMD), kept where that is provably the library's ``pow``
    (:func:`exact_pow.certify_rows`) and computed by ``spec_fn`` (the library) elsewhere."""
    C = CHUNK
    n = coef[0]
    j = 0
    for i in range(count):  # compact the lit pixels (branch-free: the slot j is overwritten
        s = sc[_S * C + i]  # until a lit pixel keeps it)
        sc[_SPEC * C + i] = F(0.0)
        sc[_BH * C + j] = s if s < F(1.0) else F(1.0)  # specular._min(s, 1)
        sc[_IDX * C + j] = F(i)
        j += s > F(0.0)
    bh, bl = sc[_BH * C:_BH * C + C], sc[_BL * C:_BL * C + C]
    ah, al = sc[_AH * C:_AH * C + C], sc[_AL * C:_AL * C + C]
    power_rows(bh, bl, ah, al, j, n)
    certify_rows(ah, al, bh, j, n)  # bh: the verdicts
    m = 0
    for k in range(j):  # every lit pixel its value; the rejected ones listed (in bl)
        sc[_SPEC * C + np.int64(sc[_IDX * C + k])] = ks * ah[k]
        bl[m] = F(k)
        m += bh[k] == F(0.0)
    for q in range(m):  # the rejected ones from the library (no branch to mispredict)
        i = np.int64(sc[_IDX * C + np.int64(bl[q])])
        sc[_SPEC * C + i] = ks * spec_fn(sc[_S * C + i], coef)


@numba.njit(cache=True, inline="never", error_model="numpy")
def shade_stages(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                 light_vec, light_rgb, ambient, eye, out, normalise, specular):
    """:func:`shade_point` for ``count`` pixels of material ``m`` at once: interpolated
    positions ``sc[_P*]`` and normals ``sc[_N*]`` (made unit first when ``normalise``; a V*
    strategy's normals are used as they are), written to ``out`` at the flat pixel indices
    ``pix``. Each stage is a loop over the batch (the branch-free ones compile to SIMD),
    with the arithmetic of :func:`shade_point` in the same order (``specular`` False: its
    diffuse + ambient model). Work a scene has no use for is skipped: the specular function
    where ``ks = 0`` (its term is exactly 0 then), the distance, its square root and the
    attenuation for directional lights."""
    C = CHUNK
    ka = mat_ka[m]
    kr, kg, kb = mat_kd[m, 0], mat_kd[m, 1], mat_kd[m, 2]
    ks, blinn = mat_ks[m], mat_model[m] == 1
    coef = mat_coef[m]
    ar, ag, ab = ka * kr * ambient[0], ka * kg * ambient[1], ka * kb * ambient[2]
    ex, ey, ez = eye[0], eye[1], eye[2]
    for i in range(count):  # unit N, unit V, the ambient term
        if normalise:
            nx, ny, nz = sc[_NX * C + i], sc[_NY * C + i], sc[_NZ * C + i]
            q = nx * nx + ny * ny + nz * nz
            inv = F(1.0) / math.sqrt(q if q > F(1e-30) else F(1e-30))
            sc[_NX * C + i], sc[_NY * C + i], sc[_NZ * C + i] = nx * inv, ny * inv, nz * inv
        vx, vy, vz = ex - sc[_PX * C + i], ey - sc[_PY * C + i], ez - sc[_PZ * C + i]
        inv = F(1.0) / math.sqrt(vx * vx + vy * vy + vz * vz)
        sc[_VX * C + i], sc[_VY * C + i], sc[_VZ * C + i] = vx * inv, vy * inv, vz * inv
        sc[_R * C + i], sc[_G * C + i], sc[_B * C + i] = ar, ag, ab
    for li in range(light_kind.shape[0]):
        point = light_kind[li] == 0
        qx, qy, qz = light_vec[li, 0], light_vec[li, 1], light_vec[li, 2]
        er, eg, eb = light_rgb[li, 0], light_rgb[li, 1], light_rgb[li, 2]
        # one loop per (light kind, model): a branch on either inside the loop kept LLVM
        # from vectorising it (0.85 ms of sphere-med's 2.6 ms shading pass)
        if point and blinn:
            _light_stage(sc, count, qx, qy, qz, True, specular, True)
        elif point:
            _light_stage(sc, count, qx, qy, qz, True, specular, False)
        elif blinn:
            _light_stage(sc, count, qx, qy, qz, False, specular, True)
        else:
            _light_stage(sc, count, qx, qy, qz, False, specular, False)
        if not specular:
            for i in range(count):  # diffuse + ambient, shade_point's spec_on=False sums
                ndl, att = sc[_NDL * C + i], sc[_ATT * C + i]
                lit = ndl > F(0.0)
                r = sc[_R * C + i] + att * er * kr * ndl
                g = sc[_G * C + i] + att * eg * kg * ndl
                b = sc[_B * C + i] + att * eb * kb * ndl
                sc[_R * C + i] = r if lit else sc[_R * C + i]
                sc[_G * C + i] = g if lit else sc[_G * C + i]
                sc[_B * C + i] = b if lit else sc[_B * C + i]
            continue
        if ks == F(0.0):  # no specular term (ks * f = 0 exactly): skip the function
            for i in range(count):
                sc[_SPEC * C + i] = F(0.0)
        elif EXACT_POW and count >= POW_BATCH and integer_exponent(coef[0]):  # B0 in SIMD, the
            # library's pow bit for bit (a batch of a few pixels goes to the library: the SIMD
            # loops' set-up is not worth it there; the threshold is chosen, not tuned)
            _exact_pow_stage(sc, count, ks, coef)
        else:
            for i in range(count):  # the specular function where N.L > 0 and s > 0
                s = sc[_S * C + i]
                sc[_SPEC * C + i] = ks * spec_fn(s, coef) if s > F(0.0) else F(0.0)
        for i in range(count):  # accumulate where N.L > 0
            ndl, att, spec = sc[_NDL * C + i], sc[_ATT * C + i], sc[_SPEC * C + i]
            lit = ndl > F(0.0)
            r = sc[_R * C + i] + att * er * (kr * ndl + spec)
            g = sc[_G * C + i] + att * eg * (kg * ndl + spec)
            b = sc[_B * C + i] + att * eb * (kb * ndl + spec)
            sc[_R * C + i] = r if lit else sc[_R * C + i]
            sc[_G * C + i] = g if lit else sc[_G * C + i]
            sc[_B * C + i] = b if lit else sc[_B * C + i]
    flat = out.reshape(-1, 3)
    for i in range(count):
        p = np.uint64(pix[i])
        flat[p, 0] = sc[_R * C + i]
        flat[p, 1] = sc[_G * C + i]
        flat[p, 2] = sc[_B * C + i]


@numba.njit(cache=True, error_model="numpy")
def shade_batch(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                light_vec, light_rgb, ambient, eye, out):
    """:func:`shade_stages` for Phong: normals made unit, the full model."""
    shade_stages(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                 light_vec, light_rgb, ambient, eye, out, True, True)


@numba.njit(cache=True, error_model="numpy")
def shade_batch_given_normals(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                              light_kind, light_vec, light_rgb, ambient, eye, out, specular):
    """:func:`shade_stages` with a strategy's normals as they are; the full model, or
    diffuse + ambient (``specular`` False, structure-adaptive shading's second mode)."""
    if specular:
        shade_stages(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                     light_vec, light_rgb, ambient, eye, out, False, True)
    else:
        shade_stages(sc, pix, count, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
                     light_vec, light_rgb, ambient, eye, out, False, False)


@numba.njit(cache=True, error_model="numpy")
def phong_tris(t_lo, t_hi, ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0,
               span_x1, perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind,
               light_vec, light_rgb, ambient, eye, out):
    """Triangles ``t_lo .. t_hi - 1`` of :func:`phong_kernel`."""
    C = CHUNK
    width = ids.shape[1]
    sc = np.empty(_ROWS * C, dtype=F)
    pix = np.empty(C, dtype=np.int64)
    count = 0
    cur = -1
    for t in range(t_lo, t_hi):
        m = tri_mat[t]
        if m != cur:
            if count:
                shade_batch(sc, pix, np.int64(count), np.int64(cur), mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                            light_kind, light_vec, light_rgb, ambient, eye, out)
                count = 0
            cur = m
        a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
        if perspective:
            w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
        else:
            w0, w1, w2 = F(1.0), F(1.0), F(1.0)
        start = count
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            yc = F(y) + F(0.5)
            xc = F(span_x0[k]) + F(0.5)
            l0, l1, l2 = plane_at(planes, t, xc, yc)
            uy = np.uint64(y)  # unsigned indices: no negative-index wraparound per access
            for x in range(span_x0[k], span_x1[k] + 1):
                if ids[uy, np.uint64(x)] == t:
                    uc = np.uint64(count)
                    sc[np.uint64(_L0 * C) + uc] = l0
                    sc[np.uint64(_L1 * C) + uc] = l1
                    sc[np.uint64(_L2 * C) + uc] = l2
                    pix[uc] = y * width + x
                    count += 1
                    if count == C:
                        interpolate_batch(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos, nrm)
                        shade_batch(sc, pix, np.int64(count), np.int64(m), mat_model, mat_ka, mat_kd, mat_ks,
                                    mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out)
                        count = start = 0
                l0 += a0
                l1 += a1
                l2 += a2
        if count > start:
            interpolate_batch(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos, nrm)
    if count:
        shade_batch(sc, pix, np.int64(count), np.int64(cur), mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                    light_kind, light_vec, light_rgb, ambient, eye, out)


@numba.njit(cache=True, error_model="numpy")
def phong_frame_kernel(rows, band_start, band_tris, clear_lo, clear_hi, fresh, out_lo, out_hi,
                       zplane, ids, inv_depth, planes, inv_w, pos, nrm, tri_mat, span_start,
                       span_y, span_x0, span_x1, perspective, mat_model, mat_ka, mat_kd, mat_ks,
                       mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out):
    """A whole Phong frame after the spans, band by band (``rows`` rows each; band ``b``'s
    triangles ``band_tris[band_start[b]:band_start[b + 1]]``, in triangle order), so that a
    band's ids and depth are still in the cache when its pixels are shaded: the band's
    visibility buffers cleared (``fresh``: every pixel; else each row's ``clear_lo ..
    clear_hi``, what the last frame wrote), its triangles depth-tested
    (:func:`renderer.raster.compiled.depth_test_rows`: the z-buffer of
    :func:`renderer.raster.compiled.raster_core`, whose ids are the same for any order of
    bands), the pixels of ``out`` on each row's ``out_lo .. out_hi`` (the last frame's) that
    no triangle covers now set to zero, then its triangles' spans on the band shaded as
    :func:`phong_kernel` shades them (batches may span triangles and bands: every pixel gets
    the same arithmetic, so the image is :func:`phong_kernel`'s bit for bit)."""
    C = CHUNK
    height, width = ids.shape
    sc = np.empty(_ROWS * C, dtype=F)
    pix = np.empty(C, dtype=np.int64)
    count = 0
    cur = -1
    for b in range(band_start.shape[0] - 1):
        y_lo, y_hi = b * rows, min((b + 1) * rows, height)
        for y in range(y_lo, y_hi):
            uy = np.uint64(y)
            x_lo, x_hi = (0, width - 1) if fresh else (clear_lo[y], clear_hi[y])
            for x in range(x_lo, x_hi + 1):
                ids[uy, np.uint64(x)] = -1
                inv_depth[uy, np.uint64(x)] = 0.0
        for j in range(band_start[b], band_start[b + 1]):
            depth_test_rows(band_tris[j], y_lo, y_hi, span_start, span_y, span_x0, span_x1,
                            zplane, ids, inv_depth)
        for y in range(y_lo, min(y_hi, out_lo.shape[0])):
            uy = np.uint64(y)
            for x in range(out_lo[y], out_hi[y] + 1):
                ux = np.uint64(x)
                if ids[uy, ux] < 0:
                    out[uy, ux, 0] = 0.0
                    out[uy, ux, 1] = 0.0
                    out[uy, ux, 2] = 0.0
        for j in range(band_start[b], band_start[b + 1]):
            t = band_tris[j]
            m = tri_mat[t]
            if m != cur:
                if count:
                    shade_batch(sc, pix, np.int64(count), np.int64(cur), mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                                light_kind, light_vec, light_rgb, ambient, eye, out)
                    count = 0
                cur = m
            # the walk of phong_tris, on the band's rows (written out again: as an inline helper
            # shared with phong_tris it made phong_tris slower; docs/measurements.md)
            a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
            if perspective:
                w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
            else:
                w0, w1, w2 = F(1.0), F(1.0), F(1.0)
            start = count
            k_lo, k_hi = band_span_range(t, y_lo, y_hi, span_start, span_y)
            for k in range(k_lo, k_hi):
                y = span_y[k]
                yc = F(y) + F(0.5)
                xc = F(span_x0[k]) + F(0.5)
                l0, l1, l2 = plane_at(planes, t, xc, yc)
                uy = np.uint64(y)  # unsigned indices: no negative-index wraparound per access
                for x in range(span_x0[k], span_x1[k] + 1):
                    if ids[uy, np.uint64(x)] == t:
                        uc = np.uint64(count)
                        sc[np.uint64(_L0 * C) + uc] = l0
                        sc[np.uint64(_L1 * C) + uc] = l1
                        sc[np.uint64(_L2 * C) + uc] = l2
                        pix[uc] = y * width + x
                        count += 1
                        if count == C:
                            interpolate_batch(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos, nrm)
                            shade_batch(sc, pix, np.int64(count), np.int64(m), mat_model, mat_ka, mat_kd, mat_ks,
                                        mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out)
                            count = start = 0
                    l0 += a0
                    l1 += a1
                    l2 += a2
            if count > start:
                interpolate_batch(sc, np.int64(start), np.int64(count), t, w0, w1, w2, pos, nrm)
    if count:
        shade_batch(sc, pix, np.int64(count), np.int64(cur), mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                    light_kind, light_vec, light_rgb, ambient, eye, out)


@numba.njit(cache=True, error_model="numpy")
def phong_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                 light_rgb, ambient, eye, out):
    """Phong shading in batches: walking the spans, each pixel the triangle owns gets its
    perspective-correct position and normal (the weights incremented along x, as in
    :func:`phong_kernel_scalar`); every ``CHUNK`` pixels (or at a change of material) the
    batch is shaded by :func:`shade_batch`, stage by stage over the batch. Every pixel gets
    the arithmetic of :func:`shade_point` in the same order: the image equals
    :func:`phong_kernel_scalar`'s bit for bit."""
    phong_tris(0, planes.shape[0], ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y,
               span_x0, span_x1, perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
               light_kind, light_vec, light_rgb, ambient, eye, out)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def phong_kernel_parallel(parts, ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y,
                          span_x0, span_x1, perspective, mat_model, mat_ka, mat_kd, mat_ks,
                          mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out):
    """:func:`phong_kernel` on Numba's threads: ``parts`` contiguous runs of triangles in
    parallel (each pixel is written only by the triangle that owns it: the same image)."""
    n = planes.shape[0]
    for p in numba.prange(parts):
        phong_tris(p * n // parts, (p + 1) * n // parts, ids, planes, inv_w, pos, nrm, tri_mat,
                   span_start, span_y, span_x0, span_x1, perspective, mat_model, mat_ka, mat_kd,
                   mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out)


@numba.njit(cache=True, error_model="numpy")
def phong_kernel_scalar(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                 perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                 light_rgb, ambient, eye, out):
    """The pixel-at-a-time form of :func:`phong_kernel` (same arithmetic, same image):
    the baseline the span-staged kernel is measured against."""
    for t in range(planes.shape[0]):
        m = tri_mat[t]
        a0, a1, a2 = planes[t, 0, 0], planes[t, 1, 0], planes[t, 2, 0]
        if perspective:
            w0, w1, w2 = inv_w[t, 0], inv_w[t, 1], inv_w[t, 2]
        else:
            w0, w1, w2 = F(1.0), F(1.0), F(1.0)
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            uy = np.uint64(y)
            yc = F(y) + F(0.5)
            xc = F(span_x0[k]) + F(0.5)
            l0, l1, l2 = plane_at(planes, t, xc, yc)
            for x in range(span_x0[k], span_x1[k] + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] == t:
                    b0, b1, b2 = perspective_weights(l0, l1, l2, w0, w1, w2)
                    px, py, pz = interpolate3(pos, t, b0, b1, b2)
                    nx, ny, nz = interpolate3(nrm, t, b0, b1, b2)
                    q = nx * nx + ny * ny + nz * nz
                    inv = F(1.0) / math.sqrt(q if q > F(1e-30) else F(1e-30))
                    r, g, b = shade_point(px, py, pz, nx * inv, ny * inv, nz * inv, m, mat_model,
                                          mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                                          light_rgb, ambient, eye)
                    out[uy, ux, 0] = r
                    out[uy, ux, 1] = g
                    out[uy, ux, 2] = b
                l0 += a0
                l1 += a1
                l2 += a2


@numba.njit(cache=True, error_model="numpy")
def gouraud_kernel(ids, planes, inv_w, pos, nrm, tri_mat, span_start, span_y, span_x0, span_x1,
                   perspective, mat_model, mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec,
                   light_rgb, ambient, eye, out):
    """Gouraud shading (``C-G1``): the full model at the three vertices, then along each span
    the per-triangle constant x-increments of ``I`` (screen-linear) or of ``w I`` and ``w``
    (perspective-correct, ``w = 1/depth``), written where the triangle is visible."""
    weighted = np.empty((3, 4), dtype=F)  # per vertex: w_i * (I_r, I_g, I_b, 1)
    for t in range(planes.shape[0]):
        m = tri_mat[t]
        for i in range(3):
            nx, ny, nz = nrm[t, i, 0], nrm[t, i, 1], nrm[t, i, 2]
            inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
            r, g, b = shade_point(pos[t, i, 0], pos[t, i, 1], pos[t, i, 2], nx * inv, ny * inv,
                                  nz * inv, m, mat_model, mat_ka, mat_kd, mat_ks, mat_coef,
                                  light_kind, light_vec, light_rgb, ambient, eye)
            w = inv_w[t, i] if perspective else F(1.0)
            weighted[i, 0], weighted[i, 1], weighted[i, 2], weighted[i, 3] = w * r, w * g, w * b, w
        # C-G1: the increments along x are per-triangle constants
        ir = planes[t, 0, 0] * weighted[0, 0] + planes[t, 1, 0] * weighted[1, 0] + planes[t, 2, 0] * weighted[2, 0]
        ig = planes[t, 0, 0] * weighted[0, 1] + planes[t, 1, 0] * weighted[1, 1] + planes[t, 2, 0] * weighted[2, 1]
        ib = planes[t, 0, 0] * weighted[0, 2] + planes[t, 1, 0] * weighted[1, 2] + planes[t, 2, 0] * weighted[2, 2]
        iw = planes[t, 0, 0] * weighted[0, 3] + planes[t, 1, 0] * weighted[1, 3] + planes[t, 2, 0] * weighted[2, 3]
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            uy = np.uint64(y)
            yc = F(y) + F(0.5)
            xc = F(span_x0[k]) + F(0.5)
            cr, cg, cb, cw = F(0.0), F(0.0), F(0.0), F(0.0)
            for i in range(3):
                lam = planes[t, i, 0] * xc + planes[t, i, 1] * yc + planes[t, i, 2]
                cr += lam * weighted[i, 0]
                cg += lam * weighted[i, 1]
                cb += lam * weighted[i, 2]
                cw += lam * weighted[i, 3]
            for x in range(span_x0[k], span_x1[k] + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] == t:
                    s = F(1.0) / cw
                    out[uy, ux, 0] = cr * s
                    out[uy, ux, 1] = cg * s
                    out[uy, ux, 2] = cb * s
                cr += ir
                cg += ig
                cb += ib
                cw += iw


@numba.njit(cache=True, error_model="numpy")
def flat_kernel(ids, pos, tri_mat, span_start, span_y, span_x0, span_x1, mat_model, mat_ka,
                mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb, ambient, eye, out):
    """Flat shading: per triangle the model once, at the centroid with the face normal,
    written to every pixel the triangle owns."""
    third = F(1.0) / F(3.0)
    for t in range(pos.shape[0]):
        ex, ey, ez = pos[t, 1, 0] - pos[t, 0, 0], pos[t, 1, 1] - pos[t, 0, 1], pos[t, 1, 2] - pos[t, 0, 2]
        vx, vy, vz = pos[t, 2, 0] - pos[t, 0, 0], pos[t, 2, 1] - pos[t, 0, 1], pos[t, 2, 2] - pos[t, 0, 2]
        nx, ny, nz = ey * vz - ez * vy, ez * vx - ex * vz, ex * vy - ey * vx
        inv = F(1.0) / math.sqrt(nx * nx + ny * ny + nz * nz)
        cx = (pos[t, 0, 0] + pos[t, 1, 0] + pos[t, 2, 0]) * third
        cy = (pos[t, 0, 1] + pos[t, 1, 1] + pos[t, 2, 1]) * third
        cz = (pos[t, 0, 2] + pos[t, 1, 2] + pos[t, 2, 2]) * third
        r, g, b = shade_point(cx, cy, cz, nx * inv, ny * inv, nz * inv, tri_mat[t], mat_model,
                              mat_ka, mat_kd, mat_ks, mat_coef, light_kind, light_vec, light_rgb,
                              ambient, eye)
        for k in range(span_start[t], span_start[t + 1]):
            y = span_y[k]
            uy = np.uint64(y)
            for x in range(span_x0[k], span_x1[k] + 1):
                ux = np.uint64(x)  # unsigned: no wraparound test per access
                if ids[uy, ux] == t:
                    out[uy, ux, 0] = r
                    out[uy, ux, 1] = g
                    out[uy, ux, 2] = b
