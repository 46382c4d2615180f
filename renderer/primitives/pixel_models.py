"""Pixel models of chapter 5: the circular pixel (L5, L7) and the conical pixel (L6, L7,
Gupta-Sproull's filter), with the thesis's approximations and the exact functions they
approximate.

Circular pixel (L5): the pixel is the inscribed disk of diameter 1. A line of width 1 whose
centre line passes at perpendicular distance ``d`` from the pixel centre leaves one chord of
the disk at distance ``h = 1/2 - d`` from the centre (the other edge is at ``1/2 + d >=``
the radius); the covered fraction is

    F(h) = 1/2 + (h sqrt(r^2 - h^2) + r^2 asin(h / r)) / (pi r^2),   r = 1/2, |h| <= r.

The thesis approximates ``F(h) ~ h + 17/32``. Derivation (tested in tests/renderer/test_primitives.py):
the straight line of slope 1 closest to ``F`` in the max norm over ``0 <= h <= 1/2`` (the
nearest pixel of a step) has the offset ``c* = (1/2 + max_h (F(h) - h)) / 2 = 0.5289``;
``17/32 = 0.53125`` is ``c*`` rounded to 1/32 (shift arithmetic). For the far pixel
(``h < 0``), ``F(-h) = 1 - F(h)`` makes the best offset ``1 - c* = 0.471``: the printed
``+17/32`` over-estimates it by 1/16 (a finding). The square pixel's counterpart is
``h + 1/2`` (exact for an axis-aligned line).

Conical pixel (L6): a cone of base radius 1 and unit volume (height ``3/pi``) on the pixel
centre. Its marginal across a straight edge at distance ``u`` from the axis is

    p(u) = (3/pi) (s - u^2 ln((1 + s)/|u|)),   s = sqrt(1 - u^2),

and the thesis's ``V(h)`` is the volume between the vertical plane through the axis and a
parallel plane at distance ``h`` (``0 <= h <= 1``), ``V(h) = int_0^h p``, ``V(1) = 1/2``,
odd in ``h``. (Read as "the volume beyond a plane reaching ``h`` into the base" the printed
fits are off by 0.28; with the reading above the least-squares quadratic over [0, 1] is
``-0.5711 h^2 + 1.0758 h - 0.0069``: the printed coefficients, so this is the definition.)
The thesis's fits: ``V ~ -0.571 h^2 + 1.076 h - 6.774e-3`` (C-L6a, ``<= 0.0025``) and
``V ~ h (1 - h/2)`` (C-L6b, ``<= 0.015``). A width-1 line at distance ``d`` gives the cone
the intensity ``V(d + 1/2) - V(d - 1/2)`` (``V = 1/2`` beyond 1): this is also Gupta and
Sproull's filtered line (1981), whose table holds exactly this function of ``d``.
"""
from __future__ import annotations

import math

import numpy as np

R_DISK = 0.5
OFFSET_17_32 = 17.0 / 32.0
L6A = (-0.571, 1.076, -6.774e-3)


def disk_fraction(h):
    """F(h): fraction of the disk pixel (diameter 1) beyond a chord at signed distance h."""
    h = np.clip(np.asarray(h, float), -R_DISK, R_DISK)
    r = R_DISK
    return 0.5 + (h * np.sqrt(r * r - h * h) + r * r * np.arcsin(h / r)) / (math.pi * r * r)


def minimax_offset(n: int = 20001) -> float:
    """The offset c minimising max |F(h) - (h + c)| over 0 <= h <= 1/2."""
    h = np.linspace(0, R_DISK, n)
    e = disk_fraction(h) - h
    return float((e.max() + e.min()) / 2)


def cone_marginal(u):
    """The unit cone's marginal across an edge at axis distance ``u``:
    ``p(u) = (3/pi) (s - u^2 ln((1 + s)/|u|))``, ``s = sqrt(1 - u^2)`` (``3/pi`` at 0, 0 for
    ``|u| >= 1``)."""
    u = np.abs(np.asarray(u, float))
    out = np.zeros_like(u)
    m = (u < 1) & (u > 0)
    s = np.sqrt(1 - u[m] ** 2)
    out[m] = 3 / math.pi * (s - u[m] ** 2 * np.log((1 + s) / u[m]))
    out[u == 0] = 3 / math.pi
    return out


_GRID = np.linspace(-1.0, 1.0, 400001)
_CDF = np.concatenate([[0.0], np.cumsum((cone_marginal(_GRID[1:]) + cone_marginal(_GRID[:-1])) / 2
                                        * np.diff(_GRID))])
_CDF /= _CDF[-1]


def cone_cdf(u):
    """Volume of the unit cone with axis distance < u along one axis (u in [-1, 1])."""
    return np.interp(np.asarray(u, float), _GRID, _CDF)


def cone_slab_volume(h):
    """Exact V(h): cone volume between the axis plane and the plane at distance h (odd;
    1/2 for |h| >= 1)."""
    return cone_cdf(np.clip(np.asarray(h, float), -1, 1)) - 0.5


def cone_strip(d, width: float = 1.0):
    """Cone-filtered intensity of a strip of ``width`` whose centre is at distance ``d``."""
    d = np.asarray(d, float)
    return cone_cdf(np.clip(d + width / 2, -1, 1)) - cone_cdf(np.clip(d - width / 2, -1, 1))


def _odd(f):
    def g(h):
        h = np.asarray(h, float)
        a = np.clip(np.abs(h), 0, 1)
        return np.sign(h) * np.where(np.abs(h) >= 1, 0.5, f(a))
    return g


v_quadratic = _odd(lambda t: L6A[0] * t * t + L6A[1] * t + L6A[2])
v_quadratic.__doc__ = "L6 first fit -0.571 h^2 + 1.076 h - 6.774e-3 (odd extension)."
v_simple = _odd(lambda t: t * (1 - 0.5 * t))
v_simple.__doc__ = "L6 second fit h (1 - h/2) (odd extension)."


CONE_MODELS = {"exact": cone_slab_volume, "quadratic": v_quadratic, "simple": v_simple}


def strip_table(model: str, levels: int = 64, dmax: float = 1.5) -> np.ndarray:
    """Intensity of a width-1 strip at distance d = i * dmax / levels, i = 0..levels, for a
    cone model (``exact`` = Gupta-Sproull's table) or a circular-pixel model
    (``circular`` = h + 17/32, ``square`` = h + 1/2, ``disk`` = exact F(h))."""
    d = np.linspace(0, dmax, levels + 1)
    if model in CONE_MODELS:
        V = CONE_MODELS[model]
        out = V(d + 0.5) - V(d - 0.5)
    else:
        h = 0.5 - d
        if model == "circular":
            out = h + OFFSET_17_32
        elif model == "square":
            out = h + 0.5
        elif model == "disk":
            out = disk_fraction(h)
        else:
            raise ValueError(f"pixel model: unknown {model!r}")
    return np.clip(out, 0.0, 1.0)
