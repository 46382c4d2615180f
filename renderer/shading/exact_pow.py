"""B0's exact ``x^n`` over a batch, SIMD, equal bit for bit to the C library's ``pow``.

The specular stage of the Phong kernels needs ``min(s, 1)^n`` at every lit pixel; the C
library's ``pow`` (what Numba's ``**`` calls) is scalar here (no SVML), a large part of the
shading pass (docs/measurements.md, "The exact pow"). For an integer exponent
``1 <= n <= MAX_N`` (every material of the corpus) this module computes ``x^n`` for ``x`` in
``(0, 1]`` by binary powering in double-double arithmetic (a product's exact rounding error
by an FMA: ``x^2, x^4, ...`` squared and the set bits of ``n`` multiplied in), each loop over
the batch SIMD, and returns the double nearest to it where that is provably what the library
returns:

glibc's ``pow`` (2.28 and later) is documented with a worst-case error of 0.54 ULP. Let
``v = x^n`` exactly, ``(h, l)`` the normalised double-double result (``h = fl(h + l)``),
``E >= |v - (h + l)|`` and ``u`` the spacing of the doubles at ``h``. If ``h`` is a normal
number, not a power of two (there the spacing halves below ``h``), and ``|l| + E <= 0.45 u``,
then ``v`` is within ``0.45 u`` of ``h`` and at least ``0.55 u`` from every other double, so the
only double within 0.54 ULP of ``v`` is ``h``: the library returns ``h``. Everywhere else (``|l|``
near half a spacing: about one pixel in ten; a non-integer or too large ``n``; results below
``2^-900``, where the low parts would lose bits; ``h`` a power of two, e.g. ``x = 1``) the
library's ``pow`` itself is called. ``E``: each double-double product has a relative error
below ``d = 2^-102``; squaring doubles a relative error and adds ``d``, so ``x^(2^j)`` is
within ``(2^j - 1) d`` and the product of the squares ``n`` needs within ``3 n d``:
``E <= n 2^-100 h`` (generous). ``tests/renderer/test_exact_pow.py`` checks the equality on millions of
arguments and the corpus images against the pixel-at-a-time kernel that calls ``pow``.
"""
import math
from fractions import Fraction

import numba
import numpy as np
from numba.core import types
from numba.extending import intrinsic, overload

F = np.float64  # the counted type where op_counts runs this module as Python

MAX_N = 1 << 16  # the largest exponent taken by binary powering (E stays tiny: n 2^-100)
F2 = 2.0
_TINY = 2.0 ** -900  # below this the fallback: low parts near the subnormal range
_REL = 2.0 ** -100  # per unit of n, the bound E / h
_MARGIN = 0.45  # of a spacing: |l| + E within it, so at least 0.55 from the neighbours
_PHI = 2.0 ** -53 + 2.0 ** -105  # successor / predecessor of h: h +- fl(_PHI |h|)


@intrinsic
def _fma_intrinsic(typingctx, a, b, c):
    """LLVM's ``llvm.fma.f64``: one instruction, SIMD in a loop, where the CPU has FMA (the C
    library's ``fma`` elsewhere, exact too)."""
    if not all(isinstance(x, types.Float) for x in (a, b, c)):
        return None
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        return builder.fma(*(context.cast(builder, v, t, types.float64)
                             for v, t in zip(args, signature.args)))
    return sig, codegen


def fma(a, b, c):
    """``a b + c`` rounded once. Compiled: :func:`_fma_intrinsic`. As Python (the operation
    counter of :mod:`evaluation.analysis.op_counts` runs the kernels so): exact by fractions,
    after doing ``a * b + c`` once for the counter (the operations it stands for)."""
    a * b + c
    return F(float(Fraction(float(a)) * Fraction(float(b)) + Fraction(float(c))))


@overload(fma, jit_options={"cache": True})
def _fma_compiled(a, b, c):
    if all(isinstance(x, types.Float) for x in (a, b, c)):
        return lambda a, b, c: _fma_intrinsic(a, b, c)
    return None


# compiled as functions LLVM inlines (not Numba's IR inlining: see classic_kernels.py)
@numba.njit(cache=True, inline="never", error_model="numpy")
def mul_dd(ah, al, bh, bl):
    """``(ah + al)(bh + bl)`` as a normalised double-double: ``p = ah bh`` and its exact
    rounding error ``fma(ah, bh, -p)``, the cross terms added, renormalised (relative error
    below ``2^-102``; ``al bl`` is below ``2^-106`` of the product)."""
    p = ah * bh
    e = fma(ah, bh, -p) + (ah * bl + al * bh)
    h = p + e
    return h, e - (h - p)


@numba.njit(cache=True, inline="never", error_model="numpy")
def sqr_dd(ah, al):
    """``(ah + al)^2``: :func:`mul_dd` with one cross term doubled (exact by 2)."""
    p = ah * ah
    e = fma(ah, ah, -p) + F2 * (ah * al)
    h = p + e
    return h, e - (h - p)


@numba.njit(cache=True, inline="never", error_model="numpy")
def integer_exponent(n):
    """True when ``n`` is an integer in ``1 .. MAX_N`` (binary powering applies)."""
    return n >= 1.0 and n <= MAX_N and math.floor(n) == n


@numba.njit(cache=True, inline="never", error_model="numpy")
def power_rows(bh, bl, ah, al, count, n):
    """``(ah, al)[i] = bh[i]^n`` (double-double) for ``i < count``, ``n`` an integer >= 1;
    ``bh`` holds ``x`` on entry (overwritten: the squares), ``bl`` is scratch."""
    for i in range(count):
        bl[i] = 0.0
    k = np.int64(n)
    first = True
    while True:
        if k & 1:
            if first:
                for i in range(count):
                    ah[i], al[i] = bh[i], bl[i]
                first = False
            else:
                for i in range(count):
                    ah[i], al[i] = mul_dd(ah[i], al[i], bh[i], bl[i])
        k >>= 1
        if k == 0:
            break
        for i in range(count):
            bh[i], bl[i] = sqr_dd(bh[i], bl[i])


@numba.njit(cache=True, inline="never", error_model="numpy")
def certify_rows(ah, al, ok, count, n):
    """``ok[i] = 1.0`` where ``ah[i]`` is provably the library's ``pow`` of the value
    ``ah[i] + al[i]`` stands for (module docstring), else 0.0. The spacings of the doubles
    above and below ``h`` come from its neighbours ``h +- e``, ``e = fl(phi |h|)``,
    ``phi = 2^-53 + 2^-105`` (Rump, Zimmermann, Boldo and Melquiond's successor and predecessor
    in round-to-nearest; exact for normal ``h``, tested against ``nextafter``); unequal
    spacings mean ``h`` is a power of two."""
    rel = n * _REL
    for i in range(count):
        h = ah[i]
        e = _PHI * abs(h)
        up, down = (h + e) - h, h - (h - e)
        good = (up == down) & (h >= _TINY) & (abs(al[i]) + rel * h <= _MARGIN * up)
        ok[i] = 1.0 if good else 0.0
