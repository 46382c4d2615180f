"""Normal vectors along a span (thesis chapter 2, V0-V5, and S3's symmetric root).

Every strategy is a pair ``init(nl, nr, m, p, buf) -> state`` and
``step(state, i, buf) -> (nx, ny, nz, state)`` for pixels ``i = 0..m`` of a span whose end
normals ``nl`` (``i = 0``) and ``nr`` (``i = m``) are unit vectors; ``p`` is the method's
parameter (a float), ``buf`` a scratch array ``(W + 2, 3)`` for strategies that fill the span
at once. :mod:`renderer.shading.kernels` compiles the span kernel with one pair inlined.

- ``V0`` classic: ``N = nl + i (nr - nl)/m``, normalised (sqrt + division).
- ``V5`` finite differences: components by additions; the squared length
  ``q_i = |nl + i d|^2`` by second differences (``q_{i+1} = q_i + dq_i``,
  ``dq_{i+1} = dq_i + 2|d|^2``): no multiplication for the modulus; one ``1/sqrt`` per pixel.
- ``V3`` quadratic: with the normalised midpoint ``nc``, ``N(g) = G g^2 + P g + Q``,
  ``G = 2(nr - 2nc + nl)``, ``P = nr - nl - G``, ``Q = nl``, ``g = i/m``; direct (``p = 0``) or
  by forward differences (``p = 1``): ``N(g + dg) = N(g) + W``, ``W(g) = dg (G (2g + dg) + P)``,
  ``W(g + dg) = W(g) + 2 G dg^2`` (the abstract prints ``N + dg W``: an extra factor ``dg``).
- ``V4`` spherical-angular: ``N(t) = nl cos(t phi) + nk sin(t phi)``, ``phi = psi/m``,
  ``psi = acos(nl.nr)``, ``nk = (nr - nl (nl.nr)) / sqrt(1 - (nl.nr)^2)``: exact (``p = 0``); the
  recurrence ``N(t+1) = 2 cos(phi) N(t) - N(t-1)`` (``p = 1``); the recurrence with
  ``cos(psi/m) ~ (cos psi - 1)/m^2 + 1`` (``p = 2``).
- ``V1`` dichotomy: the span extended to ``M = 2^k >= m``, the end normal at ``M`` computed
  classically; midpoints ``(N_a + N_b) / z_j`` level by level, ``z_1 = sqrt(2(1 + cos psi))``,
  ``z_{j+1} = sqrt(2 + z_j)``; ``1/sqrt(2 + z)`` exact (``p = 0``) or by the Chebyshev fits
  ``-0.07 z + 0.64`` (``p = 1``, C-V1a) and ``0.014 z^2 - 0.119 z + 0.681`` (``p = 2``, C-V1b)
  as printed, or the minimax fits they round (``p = 3`` linear, ``p = 4`` quadratic).
- ``V2`` adaptive normalisation: halve the (extended) span while the mid-segment deviation
  from unit length ``d_j = 1 - z_j/2`` exceeds the tolerance ``p``; normalise at the segment
  borders, interpolate linearly inside.
- ``S3`` symmetric root: ``|N_x|^2 = c x^2 + s x + 1`` is symmetric about the span's middle,
  so ``1/|N_x|`` is computed for one half and mirrored; exact (``p = 0``) or by the Chebyshev
  fit ``1 - (1/4 + 1/8 + 1/32) M + (1/2 + 1/4 + 1/16) M^2``, ``M = |N|^2 - 1`` (``p = 1``).
"""
import math

import numba
import numpy as np

from shadebench.renderer.shading.specular import F  # codegen: specular

_jit = numba.njit(cache=True, inline="always", error_model="numpy")


@_jit
def _unit(x, y, z):
    """Normalise; a zero vector (opposite end normals meet at a span's middle) stays zero
    instead of becoming NaN."""
    q = x * x + y * y + z * z
    inv = F(1.0) / math.sqrt(q if q > F(1e-30) else F(1e-30))
    return x * inv, y * inv, z * inv


@_jit
def _dot(ax, ay, az, bx, by, bz):
    return ax * bx + ay * by + az * bz


# --- V0 ---------------------------------------------------------------------------------
@_jit
def v0_init(nl, nr, m, p, buf):
    """V0 (classic) set-up: state ``(nl, d)``, ``d = (nr - nl) / m``."""
    inv_m = F(1.0) / F(max(m, 1))
    return (nl[0], nl[1], nl[2], (nr[0] - nl[0]) * inv_m, (nr[1] - nl[1]) * inv_m,
            (nr[2] - nl[2]) * inv_m)


@_jit
def v0_step(s, i, buf):
    """V0 (classic): the normal at pixel ``i``, ``N = nl + i d`` normalised (sqrt + division)."""
    fi = F(i)
    x, y, z = _unit(s[0] + fi * s[3], s[1] + fi * s[4], s[2] + fi * s[5])
    return x, y, z, s


# --- V5 ---------------------------------------------------------------------------------
@_jit
def v5_init(nl, nr, m, p, buf):
    """V5 (finite differences) set-up: state ``(N_0 = nl, d = (nr - nl) / m, q_0 = |nl|^2,
    dq_0 = 2 nl.d + |d|^2, 2 |d|^2)``."""
    inv_m = F(1.0) / F(max(m, 1))
    dx, dy, dz = (nr[0] - nl[0]) * inv_m, (nr[1] - nl[1]) * inv_m, (nr[2] - nl[2]) * inv_m
    dd = _dot(dx, dy, dz, dx, dy, dz)
    q = _dot(nl[0], nl[1], nl[2], nl[0], nl[1], nl[2])
    dq = F(2.0) * _dot(nl[0], nl[1], nl[2], dx, dy, dz) + dd
    return (nl[0], nl[1], nl[2], dx, dy, dz, q, dq, F(2.0) * dd)


@_jit
def v5_step(s, i, buf):
    """V5 (finite differences): ``N_i / sqrt(q_i)``, then ``N_{i+1} = N_i + d`` and
    ``q_{i+1} = q_i + dq_i``, ``dq_{i+1} = dq_i + 2 |d|^2`` by additions; call for
    ``i = 0, 1, ...`` in order."""
    q = s[6] if s[6] > F(1e-30) else F(1e-30)
    inv = F(1.0) / math.sqrt(q)
    out = (s[0] * inv, s[1] * inv, s[2] * inv)
    s = (s[0] + s[3], s[1] + s[4], s[2] + s[5], s[3], s[4], s[5], s[6] + s[7], s[7] + s[8], s[8])
    return out[0], out[1], out[2], s


# --- V3 ---------------------------------------------------------------------------------
@_jit
def v3_init(nl, nr, m, p, buf):
    """V3 (quadratic) set-up: the normalised midpoint ``nc``, ``G = 2(nr - 2nc + nl)``,
    ``P = nr - nl - G``, ``Q = nl``, ``dg = 1/m``, and the forward differences
    ``W(0) = dg (G dg + P)``, ``2 dg^2``; ``p`` = 0 direct, 1 forward differences."""
    cx, cy, cz = _unit(F(0.5) * (nl[0] + nr[0]), F(0.5) * (nl[1] + nr[1]), F(0.5) * (nl[2] + nr[2]))
    gx = F(2.0) * (nr[0] - F(2.0) * cx + nl[0])
    gy = F(2.0) * (nr[1] - F(2.0) * cy + nl[1])
    gz = F(2.0) * (nr[2] - F(2.0) * cz + nl[2])
    px, py, pz = nr[0] - nl[0] - gx, nr[1] - nl[1] - gy, nr[2] - nl[2] - gz
    dg = F(1.0) / F(max(m, 1))
    # forward differences: W(0) = dg (G dg + P), second difference 2 G dg^2
    wx, wy, wz = dg * (gx * dg + px), dg * (gy * dg + py), dg * (gz * dg + pz)
    d2 = F(2.0) * dg * dg
    return (nl[0], nl[1], nl[2], gx, gy, gz, px, py, pz, dg, wx, wy, wz, d2, p)


@_jit
def v3_step(s, i, buf):
    """V3 (quadratic): ``N(g) = G g^2 + P g + Q`` at ``g = i/m``, directly (``p = 0``) or by
    forward differences (``p = 1``: ``N += W``, ``W += 2 G dg^2``, call for ``i = 0, 1, ...`` in
    order); not renormalised."""
    if s[14] == F(0.0):  # direct evaluation
        g = F(i) * s[9]
        return (s[3] * g * g + s[6] * g + s[0], s[4] * g * g + s[7] * g + s[1],
                s[5] * g * g + s[8] * g + s[2], s)
    out = (s[0], s[1], s[2])
    s = (s[0] + s[10], s[1] + s[11], s[2] + s[12], s[3], s[4], s[5], s[6], s[7], s[8], s[9],
         s[10] + s[13] * s[3], s[11] + s[13] * s[4], s[12] + s[13] * s[5], s[13], s[14])
    return out[0], out[1], out[2], s


# --- V4 ---------------------------------------------------------------------------------
@_jit
def v4_init(nl, nr, m, p, buf):
    """V4 (spherical-angular) set-up: ``psi = acos(nl.nr)``, ``phi = psi/m``,
    ``nk = (nr - nl (nl.nr)) / sqrt(1 - (nl.nr)^2)``, ``cos phi`` exact or, for ``p = 2``,
    ``(cos psi - 1)/m^2 + 1``; the state also holds ``N(-1)`` for the recurrence and flags
    (near-)equal or opposite end normals."""
    c = _dot(nl[0], nl[1], nl[2], nr[0], nr[1], nr[2])
    c = F(1.0) if c > F(1.0) else (F(-1.0) if c < F(-1.0) else c)
    kx, ky, kz = nr[0] - nl[0] * c, nr[1] - nl[1] * c, nr[2] - nl[2] * c
    k2 = kx * kx + ky * ky + kz * kz
    degenerate = k2 < F(1e-24)  # psi -> 0 (or pi: no unique great circle)
    if not degenerate:
        inv = F(1.0) / math.sqrt(k2)
        kx, ky, kz = kx * inv, ky * inv, kz * inv
    fm = F(max(m, 1))
    psi = math.acos(c)
    phi = psi / fm
    if p == F(2.0):
        cphi = (c - F(1.0)) / (fm * fm) + F(1.0)
    else:
        cphi = math.cos(phi)
    sphi = math.sqrt(max(F(1.0) - cphi * cphi, F(0.0)))
    # state: N(t-1), N(t), 2 cos phi, phi, nk, mode, degenerate
    prev = (nl[0] * cphi - kx * sphi, nl[1] * cphi - ky * sphi, nl[2] * cphi - kz * sphi)
    return (prev[0], prev[1], prev[2], nl[0], nl[1], nl[2], F(2.0) * cphi, phi, kx, ky, kz,
            p, F(1.0) if degenerate else F(0.0), nl[0], nl[1], nl[2])


@_jit
def v4_step(s, i, buf):
    """V4 (spherical-angular): ``N(i) = nl cos(i phi) + nk sin(i phi)`` exactly (``p = 0``) or
    by ``N(t+1) = 2 cos(phi) N(t) - N(t-1)`` (``p = 1, 2``; call for ``i = 0, 1, ...`` in
    order); ``nl`` throughout when the end normals are (nearly) equal or opposite."""
    if s[12] == F(1.0):  # equal (or opposite) end normals: hold nl
        return s[13], s[14], s[15], s
    if s[11] == F(0.0):  # exact trigonometric form
        a = F(i) * s[7]
        ca, sa = math.cos(a), math.sin(a)
        return (s[13] * ca + s[8] * sa, s[14] * ca + s[9] * sa, s[15] * ca + s[10] * sa, s)
    out = (s[3], s[4], s[5])
    nx = s[6] * s[3] - s[0]
    ny = s[6] * s[4] - s[1]
    nz = s[6] * s[5] - s[2]
    s = (s[3], s[4], s[5], nx, ny, nz, s[6], s[7], s[8], s[9], s[10], s[11], s[12], s[13], s[14], s[15])
    return out[0], out[1], out[2], s


# --- V1 and V2: fill the span at once -------------------------------------------------------
# Minimax (least maximum relative error) fits of 1/sqrt(2 + z) on z in [1.4, 2] (pairs of
# normals up to ~91 degrees apart): linear, max rel. error 0.124 %, and quadratic, 0.0042 %:
# the thesis's stated errors (0.12 %, 0.004 %) are these fits', and its printed coefficients
# are them rounded. Rounded, the quadratic gives 0.499 at z = 2 (-0.2 %: where nearly
# parallel normals put most dichotomy levels) and the bias compounds over the levels; the
# printed linear fit happens to give exactly 0.5 there. Recomputed by linear programming in
# tests/renderer/test_normals.py.
MINIMAX_RANGE = (1.4, 2.0)
MINIMAX_LINEAR = (-0.07045629161700845, 0.6402939398754464)
MINIMAX_QUADRATIC = (0.014306726872273273, -0.11911370653457991, 0.681021441179523)


@_jit
def _inv_sqrt_2pz(z, fit):
    """1/sqrt(2 + z): exact (0), the printed linear (1) and quadratic (2) fits, the minimax
    linear (3) and quadratic (4) fits."""
    if fit == 1:
        return F(-0.07) * z + F(0.64)
    if fit == 2:
        return (F(0.014) * z - F(0.119)) * z + F(0.681)
    if fit == 3:
        return F(-0.07045629161700845) * z + F(0.6402939398754464)
    if fit == 4:
        return (F(0.014306726872273273) * z - F(0.11911370653457991)) * z + F(0.681021441179523)
    return F(1.0) / math.sqrt(F(2.0) + z)


@_jit
def _extend(nl, nr, m, buf):
    """Power-of-two extension: ``buf[0] = nl``, ``buf[M]`` = the classic normal at ``M``."""
    big = 1
    while big < m:
        big *= 2
    inv_m = F(1.0) / F(max(m, 1))
    ex = nl[0] + F(big) * (nr[0] - nl[0]) * inv_m
    ey = nl[1] + F(big) * (nr[1] - nl[1]) * inv_m
    ez = nl[2] + F(big) * (nr[2] - nl[2]) * inv_m
    ex, ey, ez = _unit(ex, ey, ez)
    buf[0, 0], buf[0, 1], buf[0, 2] = nl[0], nl[1], nl[2]
    buf[big, 0], buf[big, 1], buf[big, 2] = ex, ey, ez
    return big


@_jit
def v1_init(nl, nr, m, p, buf):
    """V1 (dichotomy): fill ``buf[0..M]`` (``M = 2^k >= m``, ``buf[M]`` the classic normal at
    ``M``) with midpoints ``(N_a + N_b) / z_j`` level by level, ``z_1 = sqrt(2(1 + cos psi))``
    exactly, later ``1/sqrt(2 + z)`` exact or fitted by ``p`` (0 exact, 1/2 the printed
    Chebyshev fits, 3/4 the minimax fits)."""
    big = _extend(nl, nr, m, buf)
    if big == 1:
        return (F(0.0),)
    fit = int(p)
    c = _dot(buf[0, 0], buf[0, 1], buf[0, 2], buf[big, 0], buf[big, 1], buf[big, 2])
    z = math.sqrt(max(F(2.0) * (F(1.0) + c), F(1e-30)))
    inv = F(1.0) / z  # first level: exact (one root per span), as the thesis's N(1/2)
    step = big // 2
    while step >= 1:
        for q in range(step, big, 2 * step):
            buf[q, 0] = (buf[q - step, 0] + buf[q + step, 0]) * inv
            buf[q, 1] = (buf[q - step, 1] + buf[q + step, 1]) * inv
            buf[q, 2] = (buf[q - step, 2] + buf[q + step, 2]) * inv
        inv = _inv_sqrt_2pz(z, fit)
        z = math.sqrt(F(2.0) + z) if fit == 0 else F(1.0) / inv
        step //= 2
    return (F(0.0),)


@_jit
def v1_step(s, i, buf):
    """V1 (dichotomy): the normal at pixel ``i``, ``buf[i]`` as filled by :func:`v1_init`."""
    return buf[i, 0], buf[i, 1], buf[i, 2], s


@_jit
def v2_init(nl, nr, m, p, buf):
    """V2 (adaptive normalisation): on the span extended to ``M = 2^k``, halve the segment
    while the deviation ``1 - z_j/2`` exceeds the tolerance ``p``; classic normals at the
    segment borders, linear interpolation inside, into ``buf``; state ``(segment length,)``."""
    big = _extend(nl, nr, m, buf)
    c = _dot(buf[0, 0], buf[0, 1], buf[0, 2], buf[big, 0], buf[big, 1], buf[big, 2])
    z = math.sqrt(max(F(2.0) * (F(1.0) + c), F(0.0)))
    seg = big
    while seg > 1 and F(1.0) - F(0.5) * z > p:  # d_j = 1 - z_j / 2
        z = math.sqrt(F(2.0) + z)
        seg //= 2
    inv_m = F(1.0) / F(max(m, 1))
    # classic normals at the segment borders, linear interpolation inside
    for b in range(0, big + 1, seg):
        if b != 0 and b != big:
            buf[b, 0], buf[b, 1], buf[b, 2] = _unit(nl[0] + F(b) * (nr[0] - nl[0]) * inv_m,
                                                    nl[1] + F(b) * (nr[1] - nl[1]) * inv_m,
                                                    nl[2] + F(b) * (nr[2] - nl[2]) * inv_m)
    inv_seg = F(1.0) / F(seg)
    for b in range(0, big, seg):
        for q in range(1, seg):
            u = F(q) * inv_seg
            for k in range(3):
                buf[b + q, k] = buf[b, k] + u * (buf[b + seg, k] - buf[b, k])
    return (F(seg),)


@_jit
def v2_step(s, i, buf):
    """V2 (adaptive normalisation): the normal at pixel ``i``, ``buf[i]`` as filled by
    :func:`v2_init`."""
    return buf[i, 0], buf[i, 1], buf[i, 2], s


# --- S3's symmetric inverse length ----------------------------------------------------------
@_jit
def s3_init(nl, nr, m, p, buf):
    """S3 (symmetric root) set-up: ``1/|N_x|`` for ``x = 0..m/2`` from
    ``M_{x+1} = M_x + 2 c x + (c + s)`` (``M = |N|^2 - 1``), exactly (``p = 0``) or by the
    Chebyshev fit ``1 - (1/4 + 1/8 + 1/32) M + (1/2 + 1/4 + 1/16) M^2`` (``p = 1``), mirrored
    into ``buf[m - x, 0]``; state ``(nl, d)``."""
    inv_m = F(1.0) / F(max(m, 1))
    dx, dy, dz = (nr[0] - nl[0]) * inv_m, (nr[1] - nl[1]) * inv_m, (nr[2] - nl[2]) * inv_m
    cc = _dot(dx, dy, dz, dx, dy, dz)
    ss = F(2.0) * _dot(nl[0], nl[1], nl[2], dx, dy, dz)
    half = m // 2
    mm = F(0.0)  # M_x = q_x - 1 = c x^2 + s x, by M_{x+1} = M_x + 2 c x + (c + s)
    for x in range(half + 1):
        if p == F(1.0):
            inv = F(1.0) - F(0.40625) * mm + F(0.8125) * mm * mm
        else:
            inv = F(1.0) / math.sqrt(max(F(1.0) + mm, F(1e-30)))
        buf[x, 0] = inv
        buf[m - x, 0] = inv  # the mirrored pixel of the other half
        mm += F(2.0) * cc * F(x) + (cc + ss)
    return (nl[0], nl[1], nl[2], dx, dy, dz)


@_jit
def s3_step(s, i, buf):
    """S3 (symmetric root): the normal at pixel ``i``, ``(nl + i d) / |N_i|`` with ``1/|N_i|``
    from ``buf[i, 0]``."""
    fi = F(i)
    inv = buf[i, 0]
    return (s[0] + fi * s[3]) * inv, (s[1] + fi * s[4]) * inv, (s[2] + fi * s[5]) * inv, s


STRATEGIES = ("v0", "v1", "v2", "v3", "v4", "v5", "s3")

# The strategy parameter ``p`` of ``init(nl, nr, m, p, buf)``, one name per meaning (V2's is
# its tolerance on the unit-length deviation, V0's and V5's is unused):
V1_EXACT = 0.0  # V1: 1/sqrt(2 + z) exactly
V1_CHEBYSHEV_LINEAR = 1.0  # V1: the thesis's linear Chebyshev fit of 1/sqrt(2 + z)
V1_CHEBYSHEV_QUADRATIC = 2.0  # V1: the thesis's quadratic Chebyshev fit
V1_MINIMAX_LINEAR = 3.0  # V1: the minimax linear fit on [1.4, 2] (the thesis's stated error)
V1_MINIMAX_QUADRATIC = 4.0  # V1: the minimax quadratic fit on [1.4, 2]
V3_DIRECT = 0.0  # V3: the quadratic evaluated directly
V3_FORWARD_DIFFERENCES = 1.0  # V3: by forward differences
V4_EXACT = 0.0  # V4: exact cos/sin of the angle
V4_RECURRENCE = 1.0  # V4: N(t+1) = 2 cos(phi) N(t) - N(t-1)
V4_COS_APPROX = 2.0  # V4: the recurrence with cos(psi/m) ~ (cos psi - 1)/m^2 + 1
S3_EXACT = 0.0  # S3: the symmetric 1/|N| exactly
S3_CHEBYSHEV = 1.0  # S3: by the Chebyshev fit of 1/sqrt(M + 1)
FLOOR_KIND = -1  # _trace / bench_spans: no strategy, the left normal stored at every pixel


@numba.njit(cache=True, error_model="numpy")
def _trace(kind, nl, nr, m, p, buf, out):
    if kind == FLOOR_KIND:  # the venue's floor: the walk and one store per normal
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2] = nl[0], nl[1], nl[2]
    elif kind == 0:
        s = v0_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s = v0_step(s, i, buf)
    elif kind == 1:
        s1 = v1_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s1 = v1_step(s1, i, buf)
    elif kind == 2:
        s2 = v2_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s2 = v2_step(s2, i, buf)
    elif kind == 3:
        s3 = v3_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s3 = v3_step(s3, i, buf)
    elif kind == 4:
        s4 = v4_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s4 = v4_step(s4, i, buf)
    elif kind == 5:
        s5 = v5_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s5 = v5_step(s5, i, buf)
    else:
        s6 = s3_init(nl, nr, m, p, buf)
        for i in range(m + 1):
            out[i, 0], out[i, 1], out[i, 2], s6 = s3_step(s6, i, buf)


@numba.njit(cache=True, error_model="numpy")
def bench_spans(kind, nls, nrs, ms, p, buf, out):
    """Normals along every span ``(nls[k], nrs[k], ms[k])`` with strategy ``kind``; returns
    a checksum so the work cannot be dropped (the normals-only speed venue)."""
    acc = F(0.0)
    for k in range(ms.shape[0]):
        _trace(kind, nls[k], nrs[k], ms[k], p, buf, out)
        acc += out[ms[k], 0] + out[ms[k] // 2, 1]
    return acc
