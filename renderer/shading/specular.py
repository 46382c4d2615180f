"""Approximations of the specular term ``x^n`` (``x = cos gamma``), thesis chapter 2, B0-B8.

Each function is a Numba scalar ``f(x, c)`` usable inside any span kernel, with a
coefficient vector ``c`` computed once per material by its ``setup(n)`` (never per pixel).
Every function returns 0 for ``x <= 0`` (back-facing) and reads ``min(x, 1)``.
Constants are written ``F(...)``: this module is instantiated for float32 by
:mod:`renderer.codegen`, which rewrites the ``F = np.float64`` line.

Coefficients are derived from the conditions the thesis states (the printed formulas of the
abstract are partly garbled; ``printed_b2_a``, ``printed_b8_eta`` and ``printed_b6_kappa`` evaluate
them as printed, for the findings):

- ``B0`` exact ``x^n``.
- ``B1`` Schlick (Graphics Gems IV, 1994): ``x / (n - n x + x)``.
- ``B2`` quadratic ``a x^2 + (1 - a) x`` (value 1 at ``x = 1``, 0 at ``x = 0``) equal to
  ``x^n`` at ordinate ``q`` = the value at the inflection point of ``cos^n gamma``:
  ``tan^2 gamma_i = 1/(n-1)``, ``x_i = sqrt((n-1)/n)``, ``q = x_i^n``; so
  ``a = (x_q - q) / (x_q (1 - x_q))``, ``x_q = q^(1/n)``. Clamped at 0 below its root.
- ``B3`` cubic, approach 1: ``a x^3 + b x^2 + c x`` (``d = 0``) with value 1 at ``x = 1``
  and value ``Q`` and slope ``n Q / x_Q`` at ``x_Q = Q^(1/n)``; ``Q = 1/2``.
- ``B4`` cubic, approach 2: ``d = 0``, values 1 at ``x = 1``, ``Q`` at ``x_Q``, ``G`` at
  ``x_G = G^(1/n)``; ``Q = 1/2``, ``G = 1/18``.
  Both are evaluated in powers of ``u = x - 1`` (the same polynomial; the monomial
  coefficients reach ~3e5 at n = 1000 and cancel in float32) and are 0 below their cut-off
  (:func:`cubic_cutoff`): the raw cubics rise again below the highlight (finding).
- ``B5`` piecewise: ``B3`` where ``x^n >= 1/2``, else ``x / (alpha - beta x)`` with
  ``alpha = 2 n 0.5^(1/n)``, ``beta = 2 (n - 1)`` (value and slope matched at ``x_Q``).
- ``B6`` logarithmic: ``x^n = 2^(-u)``, ``u = -n log2 x``, approximated as
  ``1 - log2(1 + u) / 2`` (clamped at 0, reached at ``u = 3``, i.e. ``x^n = 1/8``).
- ``B7`` cosine-quadratic ``(zeta (x - 1) + 1)^2``, zero past its root, ``zeta = 7 n / 16``.
- ``B8`` ``cos^k(eta gamma)``, ``gamma = acos x``, zero for ``eta gamma >= pi/2``; ``eta`` makes
  it equal ``cos^n gamma`` at the inflection point:
  ``eta = arccos(((n-1)/n)^(n/(2k))) / arctan(1/sqrt(n-1))``; ``k = 2, 3``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numba
import numpy as np

F = np.float64  # codegen: dtype line

NCOEF = 8
HALF_PI = math.pi / 2


def _jit(fn):
    return numba.njit(cache=True, inline="always", error_model="numpy")(fn)


@_jit
def _min(a, b):
    """``min`` as a select (Numba's builtin ``min``/``max`` branch on NaN checks)."""
    return a if a < b else b


@_jit
def _max(a, b):
    return a if a > b else b


@_jit
def b0_pow(x, c):
    """B0, exact: ``min(x, 1)^n``, ``c = (n,)``; 0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    return _min(x, F(1.0)) ** c[0]


@_jit
def b1_schlick(x, c):
    """B1, Schlick: ``x / (n - n x + x)`` written ``x / (c0 - c1 x)``, ``c = (n, n - 1)``;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    x = _min(x, F(1.0))
    return x / (c[0] - c[1] * x)


@_jit
def b2_quadratic(x, c):
    """B2, quadratic: ``max(a x^2 + (1 - a) x, 0)``, ``c = (a, 1 - a)`` from :func:`setup_b2`;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    x = _min(x, F(1.0))
    return _max(x * (c[0] * x + c[1]), F(0.0))


@_jit
def _cubic(x, c):
    """The cubic in powers of u = x - 1: 1 + p1 u + p2 u^2 + p3 u^3 (c = p1, p2, p3)."""
    u = x - F(1.0)
    return F(1.0) + u * (c[0] + u * (c[1] + u * c[2]))


@_jit
def b3_cubic(x, c):
    """B3 / B4: the cubic on [x_c, 1], 0 below its cut-off x_c = c[3]."""
    if x <= F(0.0):
        return F(0.0)
    x = _min(x, F(1.0))
    if x < c[3]:
        return F(0.0)
    return _min(_max(_cubic(x, c), F(0.0)), F(1.0))


@_jit
def b5_piecewise(x, c):
    """B5, piecewise: the B3 cubic (in ``u = x - 1``, ``c[0:3]``) for ``x >= x_Q = c[3]``
    (clamped to [0, 1]), else ``x / (alpha - beta x)`` with ``alpha = c[4]``, ``beta = c[5]``;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    x = _min(x, F(1.0))
    if x >= c[3]:
        return _min(_max(_cubic(x, c), F(0.0)), F(1.0))
    return x / (c[4] - c[5] * x)


@_jit
def b6_log(x, c):
    """B6, logarithmic: ``max(1 - log2(1 + u) / 2, 0)``, ``u = -n log2 x``, ``c = (n,)``;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    u = -c[0] * math.log2(_min(x, F(1.0)))
    return _max(F(1.0) - F(0.5) * math.log2(F(1.0) + u), F(0.0))


@_jit
def b7_cosquad(x, c):
    """B7, cosine-quadratic: ``(zeta (x - 1) + 1)^2`` written ``(c0 x + c1)^2``,
    ``c = (zeta, 1 - zeta)``, zero past its root; 0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    t = c[0] * _min(x, F(1.0)) + c[1]
    return t * t if t > F(0.0) else F(0.0)


@_jit
def _cos_eta_gamma(x, c):
    """``cos(eta acos x)``, or 0 once ``eta gamma >= pi/2``."""
    a = c[0] * math.acos(_min(x, F(1.0)))
    return math.cos(a) if a < F(HALF_PI) else F(0.0)


@_jit
def b8_k2(x, c):
    """B8 with k = 2: ``cos^2(eta acos x)``, ``c = (eta,)``, zero once ``eta gamma >= pi/2``;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    v = _cos_eta_gamma(x, c)
    return v * v


@_jit
def b8_k3(x, c):
    """B8 with k = 3: ``cos^3(eta acos x)``, ``c = (eta,)``, zero once ``eta gamma >= pi/2``;
    0 for ``x <= 0``."""
    if x <= F(0.0):
        return F(0.0)
    v = _cos_eta_gamma(x, c)
    return v * v * v


# --- set-up: coefficients once per material (NumPy, float64) -------------------------------
def _coef(*values) -> np.ndarray:
    c = np.zeros(NCOEF)
    c[: len(values)] = values
    return c


def inflection(n: float) -> tuple[float, float]:
    """``(x_i, q)``: cosine and value of ``cos^n gamma`` at its inflection point."""
    if n <= 1:
        return 0.0, 0.0
    x_i = math.sqrt((n - 1) / n)
    return x_i, x_i ** n


def setup_b0(n):
    """B0's coefficients for exponent ``n``: ``(n,)`` (padded to :data:`NCOEF`)."""
    return _coef(n)


def setup_b1(n):
    """B1's coefficients for exponent ``n``: ``(n, n - 1)`` (padded to :data:`NCOEF`)."""
    return _coef(n, n - 1)


def setup_b2(n):
    """B2's coefficients ``(a, 1 - a)``: ``a = (x_q - q) / (x_q (1 - x_q))``,
    ``q`` = the value at the inflection point of ``cos^n gamma``, ``x_q = q^(1/n)``; ``(0, 1)``
    (``f = x``) for ``n <= 1``."""
    _, q = inflection(n)
    if q <= 0:  # n = 1: x^1 itself
        return _coef(0.0, 1.0)
    x_q = q ** (1 / n)
    a = (x_q - q) / (x_q * (1 - x_q))
    return _coef(a, 1 - a)


def cubic_value_slope(n, Q=0.5):
    """B3's monomial ``(a, b, c)`` of ``a x^3 + b x^2 + c x``: value 1 at 1; value Q and slope
    ``n Q / x_Q`` at ``x_Q = Q^(1/n)`` (``d = 0``: value 0 at 0)."""
    x = Q ** (1 / n)
    A = np.array([[1.0, 1.0, 1.0], [x ** 3, x ** 2, x], [3 * x ** 2, 2 * x, 1.0]])
    return np.linalg.solve(A, np.array([1.0, Q, n * Q / x]))


def cubic_three_values(n, Q=0.5, G=1 / 18):
    """B4's monomial ``(a, b, c)``: values 1 at 1, Q at Q^(1/n), G at G^(1/n), 0 at 0."""
    xq, xg = Q ** (1 / n), G ** (1 / n)
    A = np.array([[1.0, 1.0, 1.0], [xq ** 3, xq ** 2, xq], [xg ** 3, xg ** 2, xg]])
    return np.linalg.solve(A, np.array([1.0, Q, G]))


def shifted_cubic(n, rows, rhs):
    """Solve for ``(p1, p2, p3)`` of ``1 + p1 u + p2 u^2 + p3 u^3``, ``u = x - 1`` (the same
    polynomial as the monomial form, but well conditioned near ``x = 1``, where the monomial
    coefficients grow like ``n^2`` and cancel catastrophically in float32)."""
    return np.linalg.solve(np.array(rows, float), np.array(rhs, float))


def _b3_shifted(n, Q=0.5):
    u = Q ** (1 / n) - 1
    return shifted_cubic(n, [[u, u ** 2, u ** 3], [1, 2 * u, 3 * u ** 2], [-1, 1, -1]],
                         [Q - 1, n * Q / (u + 1), -1])


def _b4_shifted(n, Q=0.5, G=1 / 18):
    uq, ug = Q ** (1 / n) - 1, G ** (1 / n) - 1
    return shifted_cubic(n, [[uq, uq ** 2, uq ** 3], [ug, ug ** 2, ug ** 3], [-1, 1, -1]],
                         [Q - 1, G - 1, -1])


def cubic_cutoff(p, x_top) -> float:
    """The largest ``x < x_top`` in (0, 1) where the cubic has a root or a stationary point:
    below it the raw cubic would rise again (a spurious highlight at grazing angles), so the
    function is 0 there. 0 when there is none."""
    p1, p2, p3 = p
    # in u = x - 1: f = 1 + p1 u + p2 u^2 + p3 u^3, f' = p1 + 2 p2 u + 3 p3 u^2
    cands = list(np.roots([p3, p2, p1, 1.0])) + list(np.roots([3 * p3, 2 * p2, p1]))
    xs = [float(r.real) + 1 for r in cands if abs(r.imag) < 1e-12]
    xs = [x for x in xs if 1e-12 < x < x_top]
    return max(xs, default=0.0)


def _identity_cubic():
    return np.array([1.0, 0.0, 0.0])  # f = 1 + u = x: the n = 1 limit, where x^n = x


def setup_b3(n):
    """B3's coefficients: the shifted cubic ``(p1, p2, p3)`` (value 1 at 1, value and slope
    of ``x^n`` at ``x_Q``, ``Q = 1/2``, 0 at 0) and its cut-off (:func:`cubic_cutoff`); for
    ``n <= 1`` the identity ``f = x``."""
    if n <= 1 + 1e-9:
        return _coef(*_identity_cubic(), 0.0)
    p = _b3_shifted(n)
    return _coef(*p, cubic_cutoff(p, 0.5 ** (1 / n)))


def setup_b4(n):
    """B4's coefficients: the shifted cubic ``(p1, p2, p3)`` (values 1 at 1, ``Q = 1/2`` at
    ``x_Q``, ``G = 1/18`` at ``x_G``, 0 at 0) and its cut-off (:func:`cubic_cutoff`); for
    ``n <= 1`` the identity ``f = x``."""
    if n <= 1 + 1e-9:
        return _coef(*_identity_cubic(), 0.0)
    p = _b4_shifted(n)
    return _coef(*p, cubic_cutoff(p, 0.5 ** (1 / n)))


def setup_b5(n):
    """B5's coefficients: B3's shifted cubic ``(p1, p2, p3)``, ``x_Q = 0.5^(1/n)``,
    ``alpha = 2 n x_Q`` and ``beta = 2 (n - 1)``."""
    p = _identity_cubic() if n <= 1 + 1e-9 else _b3_shifted(n)
    x_q = 0.5 ** (1 / n)
    return _coef(*p, x_q, 2 * n * x_q, 2 * (n - 1))


def setup_b6(n):
    """B6's coefficients for exponent ``n``: ``(n,)`` (padded to :data:`NCOEF`)."""
    return _coef(n)


def setup_b7(n, zeta_factor=7 / 16):
    """B7's coefficients ``(zeta, 1 - zeta)``, ``zeta = zeta_factor n`` (the thesis's
    ``7 n / 16`` by default)."""
    zeta = zeta_factor * n
    return _coef(zeta, 1 - zeta)


def eta_b8(n, k):
    """B8's ``eta = arccos(((n-1)/n)^(n/(2k))) / arctan(1/sqrt(n-1))``, so that
    ``cos^k(eta gamma)`` equals ``cos^n gamma`` at its inflection point; 1 for ``n <= 1``."""
    if n <= 1:
        return 1.0
    return math.acos(((n - 1) / n) ** (n / (2 * k))) / math.atan(1 / math.sqrt(n - 1))


def setup_b8k2(n):
    """B8's coefficients for ``k = 2``: ``(eta,)`` from :func:`eta_b8`."""
    return _coef(eta_b8(n, 2))


def setup_b8k3(n):
    """B8's coefficients for ``k = 3``: ``(eta,)`` from :func:`eta_b8`."""
    return _coef(eta_b8(n, 3))


@dataclass(frozen=True)
class SpecularFunction:
    """One approximation of ``x^n``: everything the suite needs of it, declared here.

    Attributes
    ----------
    key, thesis_id, title : str
        Its key (``b7``), thesis ID (``B7``) and a short title.
    scalar : numba function
        ``f(x, c)``, inlined into every span kernel.
    setup : callable
        ``setup(n) -> c``, the coefficient vector for exponent ``n`` (once per material).
    nmse_bound : float or None
        The NMSE that ``phong-<key>`` (Phong shading with this function) is designed to meet
        on every corpus scene (:mod:`renderer.methods.specular_family`; None for ``b0``,
        which is exact).
    thesis_error : str
        The thesis's own figure for its max relative error in the epicentre, quoted, with the
        claim that checks it (chapter 2's table; "" where the thesis gives none).
    """
    key: str
    thesis_id: str
    title: str
    scalar: Callable
    setup: Callable
    nmse_bound: float | None = None
    thesis_error: str = ""


# Declared bounds (nmse_bound) are what a method is designed to meet on every corpus scene:
# 3x the largest NMSE measured on the quick corpus (128 px) when the method was validated,
# rounded up to 1-2-5; loose by design, they catch gross breakage only. What
# catches a regression (a doubled error on any one scene) are the per-scene measured bounds
# of renderer/bounds.py (1.5x a measured run, tests/test_conformance.py). Whether a method
# meets the thesis's own figure (visual identity, NMSE <= 2.5e-4) is judged by the claims
# (C-B9, C-V*, C-S*, C-SA*), which may fail.
FUNCTIONS: dict[str, SpecularFunction] = {f.key: f for f in (
    SpecularFunction("b0", "B0", "exact pow", b0_pow, setup_b0, None),
    SpecularFunction("b1", "B1", "Schlick rational", b1_schlick, setup_b1, 0.05,
                     thesis_error="(baseline)"),
    SpecularFunction("b2", "B2", "quadratic", b2_quadratic, setup_b2, 0.01,
                     thesis_error="<= 3.14 % (C-B2)"),
    SpecularFunction("b3", "B3", "cubic, approach 1 (Q=1/2)", b3_cubic, setup_b3, 0.005,
                     thesis_error="<= 0.67 % (C-B3)"),
    SpecularFunction("b4", "B4", "cubic, approach 2 (Q=1/2, G=1/18)", b3_cubic, setup_b4, 0.002,
                     thesis_error="<= 3 % (C-B4)"),
    SpecularFunction("b5", "B5", "piecewise cubic + rational", b5_piecewise, setup_b5, 0.01,
                     thesis_error="<= 4 % (C-B5)"),
    SpecularFunction("b6", "B6", "logarithmic", b6_log, setup_b6, 0.005,
                     thesis_error="<= 0.29 % (C-B6)"),
    SpecularFunction("b7", "B7", "cosine-quadratic (zeta=7n/16)", b7_cosquad, setup_b7, 0.005,
                     thesis_error="<= 2 % for n >= 25, 3 % else (C-B7a)"),
    SpecularFunction("b8k2", "B8", "cos^2(eta gamma)", b8_k2, setup_b8k2, 0.002,
                     thesis_error="<= 1.1 % (C-B8a)"),
    SpecularFunction("b8k3", "B8", "cos^3(eta gamma)", b8_k3, setup_b8k3, 0.001,
                     thesis_error="<= 0.7 % (C-B8a)"),
)}



# --- the abstract's printed formulas, literally (for the findings) -------------------------
def printed_b2_a(n):
    """Printed: a = cos^(n-1)(e^(ln q / n) - 1) / cos(arctg(e^(ln q / n) - 1))."""
    _, q = inflection(n)
    e = math.exp(math.log(q) / n) - 1
    return math.cos(e) ** (n - 1) / math.cos(math.atan(e))


def printed_b8_eta(n, k):
    """Printed: eta = arccos((n/(n-1))^(n/2k)) / arctg(1/sqrt(n-1)); NaN where undefined."""
    v = (n / (n - 1)) ** (n / (2 * k))
    return math.acos(v) / math.atan(1 / math.sqrt(n - 1)) if abs(v) <= 1 else math.nan


def printed_b6_kappa(n):
    """Printed: kappa = (1 + ln2 W(-1/(4 ln 2))) / (n W(-1/(4 ln 2))); the max-error point
    is claimed at gamma = arccos(e^kappa)."""
    from scipy.special import lambertw
    w = float(lambertw(-1 / (4 * math.log(2))).real)
    return (1 + math.log(2) * w) / (n * w)
