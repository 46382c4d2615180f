"""L7: antialiased circles with the circular and the conical pixel model, integer loop.

The circle is stepped by the midpoint method in the first octant (``0 <= x <= y``) with the
integer decision function ``OF = x^2 + y^2 - R^2`` of the pixel (advanced by additions:
``x -> x + 1`` adds ``2x + 1``, ``y -> y - 1`` subtracts ``2y - 1``), the pixel of least
``|OF|`` chosen per column, its neighbour across the circle added, and both mirrored into
the eight octants. ``OF / (2R)`` is the pixel centre's distance from the circle (first
order). The thesis's circular-model intensity ``I = 17 I_M/32 - I_M OF/(2R)`` is L5's
``(h + 17/32) I_M`` with ``h = -OF/(2R)``; for a ring of width 1 (the reference) the
distance to the ring's far edge is ``h = 1/2 - |OF|/(2R)``, which is what is used (a
choice: the printed form reads as the edge of a filled disk). To keep the loop free of
multiplications and floating point, the intensity is read from a per-circle integer-indexed
table ``I[|OF|]`` (``|OF| <= 3R + 3``) built at set-up: ``model='circular'`` (h + 17/32) or
``'conical'`` (the cone volume of the strip with L6's ``h (1 - h/2)`` fit). Centres and
radii are rounded to integers (integer method; the rounding is part of its error).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from shadebench.renderer.primitives.pixel_models import OFFSET_17_32, v_simple


@numba.njit(cache=True, inline="always")
def _put8(P, X, Y, V, n, pid, cx, cy, x, y, v):
    for sx in (-1, 1):
        for sy in (-1, 1):
            P[n] = pid; X[n] = cx + sx * x; Y[n] = cy + sy * y; V[n] = v; n += 1
            P[n] = pid; X[n] = cx + sx * y; Y[n] = cy + sy * x; V[n] = v; n += 1
    return n


@numba.njit(cache=True)
def l7_circles(centres, radii, tables, offsets, P, X, Y, V):
    """L7: the midpoint circle in the first octant with the integer decision function
    ``OF = x^2 + y^2 - R^2`` advanced by additions, per column the pixel of least ``|OF|`` and
    its neighbour across the circle, intensities read from the circle's table ``I[|OF|]``,
    mirrored into eight octants; returns the number of fragments written."""
    n = 0
    for i in range(radii.shape[0]):
        R = radii[i]
        cx, cy = centres[i, 0], centres[i, 1]
        tb = tables[offsets[i]:offsets[i + 1]]
        last = tb.shape[0] - 1
        x = 0
        y = R
        of = 0  # x^2 + y^2 - R^2 at (0, R)
        while x <= y:
            # the pixel of least |OF| in this column: step y down while y - 1 is closer
            while y > 0 and 2 * of - 2 * y + 1 > 0:
                of -= 2 * y - 1
                y -= 1
            n = _put8(P, X, Y, V, n, i, cx, cy, x, y, tb[min(abs(of), last)])
            if of > 0:
                ofar, yf = of - 2 * y + 1, y - 1
            else:
                ofar, yf = of + 2 * y + 1, y + 1
            if yf >= 0:
                n = _put8(P, X, Y, V, n, i, cx, cy, x, yf, tb[min(abs(ofar), last)])
            of += 2 * x + 1
            x += 1
    return n


def circle_tables(radii: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Concatenated per-circle tables I[|OF|] and their offsets."""
    tabs = []
    for R in radii:
        m = 3 * int(R) + 4
        s = np.arange(m + 1) / max(2.0 * R, 1.0)
        if model == "circular":
            t = 0.5 - s + OFFSET_17_32
        elif model == "conical":
            t = v_simple(s + 0.5) - v_simple(s - 0.5)
        else:
            raise ValueError(f"L7 model: 'circular' or 'conical', got {model!r}")
        tabs.append(np.clip(t, 0.0, 1.0))
    offsets = np.concatenate([[0], np.cumsum([len(t) for t in tabs])]).astype(np.int64)
    return (np.concatenate(tabs) if tabs else np.zeros(1)), offsets


def capacity_circles(radii: np.ndarray) -> int:
    """An upper bound on the fragments :func:`l7_circles` writes for circles of ``radii``."""
    return int(16 * (np.ceil(radii / math.sqrt(2)) + 3).sum()) + 16
