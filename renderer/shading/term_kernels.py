"""The diffuse and specular terms alone along spans: the classic term against S3's "two points
at once" (thesis chapter 2, method ``S3``; the speed claim ``C-S3b``: "diffuse and specular
terms 1.83x and 1.71x faster"; its deciding venue, READINGS.md row C-S3b: the diffuse term
alone and the specular term alone, against the classic term with a square root and a
division, float64, one thread).

A span has ``m + 1`` pixels ``x = 0..m`` between the unit end normals ``N_l`` (``x = 0``) and
``N_p`` (``x = m``); the normal is interpolated linearly and not normalised:
``N_x = N_l + x dN``, ``dN = (N_p - N_l) / m``. For a unit vector ``V`` (the light ``L`` for
the diffuse term, the halfway vector ``H`` for the specular term)

    N_x.V / |N_x| = (w x + r) / sqrt(c x^2 + s x + 1) = p_x / sqrt(q_x),
    s = 2 dN.N_l,  c = dN.dN,  r = N_l.V,  w = dN.V,

and, with ``M = q - 1``, by additions only:

    p_{x+1} = p_x + w,    M_{x+1} = M_x + D_x,    D_x = 2 c x + (c + s),  D_{x+1} = D_x + 2 c.

Symmetry: ``q_x = |N_l + x dN|^2`` and ``q_{m-x} = |N_p - x dN|^2`` (``N_l + m dN = N_p``)
differ by ``|N_l|^2 - |N_p|^2 + 2 x dN.(N_l + N_p) = (|N_l|^2 - |N_p|^2)(1 - 2x/m)``, since
``dN.(N_l + N_p) = (|N_p|^2 - |N_l|^2) / m``: ``q`` is symmetric about the span's middle
exactly when ``|N_l| = |N_p|``, which holds (to rounding) for unit end normals, for any ``m``
and in pixel units (no normalised span parametrisation needed). So
``1/sqrt(q_x)`` is computed for ``x = 0 .. ceil(m/2) - 1`` only and serves both pixel ``x``
and pixel ``m - x``: the left end walks right (``p_x += w``), the right end walks left
(``p_{m-x} -= w``, starting at ``N_p.V``), and for even ``m`` the middle pixel ``m/2`` comes
last, once. ``1/sqrt(M + 1)`` is the Chebyshev fit

    1/sqrt(M + 1) ~ 1 - (1/4 + 1/8 + 1/32) M + (1/2 + 1/4 + 1/16) M^2 = 1 - 0.40625 M + 0.8125 M^2

(``C-S3a``; the span's middle has ``M = -sin^2(psi/2)`` for end normals ``psi`` apart: 40 deg
gives ``M >= -0.117``, where the fit's relative error is at most 0.52 %, see
tests/renderer/test_term_kernels.py), or, in the ``s3_exact_*`` loops kept for the tests, the
exact ``1/sqrt(1 + M)``.

The loops (all four: one float per pixel into the reusable row ``out``, size
``>= max(m) + 1``, each span overwriting it; every value clamped at 0):

- :func:`classic_diffuse_spans`: ``N = N_l + i dN`` per pixel, ``max(N.L / sqrt(N.N), 0)``;
- :func:`s3_diffuse_spans`: ``max(p_x / sqrt(q_x), 0)`` in the S3 form above;
- :func:`classic_specular_spans`: ``max(N.H / sqrt(N.N), 0) ** n``;
- :func:`s3_specular_spans`: ``max(p_x / sqrt(q_x), 0) ** n``, ``p`` for ``H``.

Each pair shares one body (:func:`_classic_body`, :func:`_s3_body`, inlined with constant
flags, so that a public loop carries no test of them): the same per-span set-up, one store
per pixel, and no work in the baseline that the S3 loop does not also do.

The value returned is a checksum, ``out[m] + out[m // 2]`` summed over the spans (as
:func:`renderer.shading.normals.bench_spans` does), not the sum of every written value: the
stores into ``out`` (the caller's array) cannot be dropped anyway, and a per-pixel float sum
is a loop-carried chain in strict IEEE order that stops LLVM from vectorising the classic
loop (its square root and division run 4 wide in ymm registers without it) while the S3
loop, serial through its recurrences, is not vectorised either way: such a sum would slow
the baseline far more than S3 and inflate the ratio, an artefact of the harness, against
the equal-effort rule (DESIGN.md: both vectorised where their arithmetic allows; the
figures measured when this module was written: docs/measurements.md, "The term venue's
checksum").
"""
import math

import numba
import numpy as np

F = np.float64

_inline = numba.njit(cache=True, inline="always", error_model="numpy")
_jit = numba.njit(cache=True, error_model="numpy")

CHEB_1 = 0.40625  # 1/4 + 1/8 + 1/32
CHEB_2 = 0.8125   # 1/2 + 1/4 + 1/16


@_inline
def chebyshev_inv_sqrt(mm):
    """The thesis's Chebyshev fit of ``1/sqrt(M + 1)``: ``1 - 0.40625 M + 0.8125 M^2``."""
    return F(1.0) + mm * (F(CHEB_2) * mm - F(CHEB_1))


@_inline
def _term(v, n, specular):
    """The clamped term: ``max(v, 0)``, raised to ``n`` for the specular term."""
    v = v if v > F(0.0) else F(0.0)
    if specular:
        return v ** n
    return v


@_inline
def _span(nl, nr, m, k):
    """Span ``k``'s pixel count ``m``, left end normal and step ``d = (nr - nl) / m``."""
    mk = m[k]
    lx, ly, lz = nl[k, 0], nl[k, 1], nl[k, 2]
    inv_m = F(1.0) / F(max(mk, 1))
    return mk, lx, ly, lz, (nr[k, 0] - lx) * inv_m, (nr[k, 1] - ly) * inv_m, (nr[k, 2] - lz) * inv_m


@_inline
def _classic_body(nl, nr, m, V, n, out, specular):
    """Classic: per pixel ``N = nl + i d``, ``max(N.V / sqrt(N.N), 0)`` (``** n``)."""
    vx, vy, vz = V[0], V[1], V[2]
    acc = F(0.0)
    for k in range(m.shape[0]):
        mk, lx, ly, lz, dx, dy, dz = _span(nl, nr, m, k)
        for i in range(mk + 1):
            fi = F(i)
            x, y, z = lx + fi * dx, ly + fi * dy, lz + fi * dz
            out[i] = _term((x * vx + y * vy + z * vz) / math.sqrt(x * x + y * y + z * z), n,
                           specular)
        acc += out[mk] + out[mk // 2]  # the checksum (see the module docstring)
    return acc


@_inline
def _s3_body(nl, nr, m, V, n, out, specular, exact):
    """S3: ``p_x / sqrt(q_x)`` with ``p`` and ``M = q - 1`` by additions, the root for one half
    of the span, mirrored; Chebyshev fit (``exact`` False) or exact ``1/sqrt(1 + M)``."""
    vx, vy, vz = V[0], V[1], V[2]
    acc = F(0.0)
    for k in range(m.shape[0]):
        mk, lx, ly, lz, dx, dy, dz = _span(nl, nr, m, k)
        c = dx * dx + dy * dy + dz * dz
        s = F(2.0) * (dx * lx + dy * ly + dz * lz)
        w = dx * vx + dy * vy + dz * vz
        pl = lx * vx + ly * vy + lz * vz                      # p_0 = r = N_l.V
        pr = nr[k, 0] * vx + nr[k, 1] * vy + nr[k, 2] * vz   # p_m = N_p.V
        mm = F(0.0)        # M_0 = 0 (|N_l| = 1)
        dm = c + s         # D_0 = c + s
        c2 = F(2.0) * c
        j = mk
        for x in range((mk + 1) // 2):  # the pairs (x, m - x), x < m - x
            inv = F(1.0) / math.sqrt(F(1.0) + mm) if exact else chebyshev_inv_sqrt(mm)
            out[x] = _term(pl * inv, n, specular)
            out[j] = _term(pr * inv, n, specular)
            pl += w
            pr -= w
            mm += dm
            dm += c2
            j -= 1
        if mk % 2 == 0:  # the middle pixel m/2 (for m = 0 the only one)
            inv = F(1.0) / math.sqrt(F(1.0) + mm) if exact else chebyshev_inv_sqrt(mm)
            out[mk // 2] = _term(pl * inv, n, specular)
        acc += out[mk] + out[mk // 2]  # the checksum (see the module docstring)
    return acc


@_jit
def classic_diffuse_spans(nl, nr, m, L, out):
    """Classic diffuse term over spans ``(nl[k], nr[k], m[k])``: per pixel ``N = nl + i d``,
    ``max(N.L / sqrt(N.N), 0)`` into ``out[i]``; returns the sum of the values."""
    return _classic_body(nl, nr, m, L, F(1.0), out, False)


@_jit
def s3_diffuse_spans(nl, nr, m, L, out):
    """S3 diffuse term: ``max(p_x / sqrt(q_x), 0)``, ``1/sqrt(q)`` by the Chebyshev fit for
    one half of each span, mirrored; returns the sum of the values."""
    return _s3_body(nl, nr, m, L, F(1.0), out, False, False)


@_jit
def classic_specular_spans(nl, nr, m, H, n, out):
    """Classic specular term: ``max(N.H / sqrt(N.N), 0) ** n`` per pixel; returns the sum."""
    return _classic_body(nl, nr, m, H, n, out, True)


@_jit
def s3_specular_spans(nl, nr, m, H, n, out):
    """S3 specular term: ``max(p_x / sqrt(q_x), 0) ** n``, ``p`` for ``H``, the symmetric
    Chebyshev root; returns the sum."""
    return _s3_body(nl, nr, m, H, n, out, True, False)


@_jit
def s3_exact_diffuse_spans(nl, nr, m, L, out):
    """:func:`s3_diffuse_spans` with the exact symmetric root ``1/sqrt(1 + M)`` (for the tests:
    the S3 form itself, without the fit, equals the classic term)."""
    return _s3_body(nl, nr, m, L, F(1.0), out, False, True)


@_jit
def s3_exact_specular_spans(nl, nr, m, H, n, out):
    """:func:`s3_specular_spans` with the exact symmetric root (for the tests)."""
    return _s3_body(nl, nr, m, H, n, out, True, True)


LOOPS = {("diffuse", "classic"): classic_diffuse_spans, ("diffuse", "s3"): s3_diffuse_spans,
         ("specular", "classic"): classic_specular_spans, ("specular", "s3"): s3_specular_spans}
