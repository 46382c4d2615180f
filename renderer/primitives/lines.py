"""Line rasterisers of chapter 5 (L1-L6) and Gupta-Sproull's filtered line, as Numba kernels.

Every kernel takes the lines of a set (``(N, 4)`` float64 ``x0 y0 x1 y1``, pixel centres at
integers) and fragment buffers ``pid, x, y, v`` and returns the number of fragments written.
The step-wise methods (Bresenham, L1, L2, L4, L5, L6, Gupta-Sproull) work on integer end
points, as the thesis's decision-function methods do: end points are rounded to the nearest
pixel centre (their end-point error is part of their score). L3 takes the sub-pixel end
points.

Common frame: the line is put into its canonical octant (``x`` the major axis ``BP = dx``,
``MP = dy >= 0`` the minor increment, ``x0 <= x1``). Along the major axis at step ``t`` the
ideal minor coordinate is ``y0 + t dy/dx``; Bresenham's decision function is kept as the
remainder ``r = (2 dy t + dx) mod 2 dx`` (so ``y = floor((2 dy t + dx) / (2 dx))``: rounding
half up in the canonical direction), and the minor offset of the chosen pixel from the line
is ``delta = 1/2 - r / (2 dx)``, ``-1/2 < delta <= 1/2``. ``OF = |delta| dx`` is the
thesis's decision function value in pixel units times ``BP``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from shadebench.renderer.primitives.pixel_models import OFFSET_17_32, strip_table


@numba.njit(cache=True, inline="always")
def _put(P, X, Y, V, n, pid, a, b, v, steep):
    P[n] = pid
    if steep:
        X[n] = b
        Y[n] = a
    else:
        X[n] = a
        Y[n] = b
    V[n] = v
    return n + 1


@numba.njit(cache=True, inline="always")
def _canonical(x0f, y0f, x1f, y1f):
    x0 = int(math.floor(x0f + 0.5))
    y0 = int(math.floor(y0f + 0.5))
    x1 = int(math.floor(x1f + 0.5))
    y1 = int(math.floor(y1f + 0.5))
    steep = abs(y1 - y0) > abs(x1 - x0)
    if steep:
        x0, y0 = y0, x0
        x1, y1 = y1, x1
    if x0 > x1:
        x0, x1 = x1, x0
        y0, y1 = y1, y0
    sy = 1 if y1 >= y0 else -1
    return x0, y0, x1, y1, abs(y1 - y0), sy, steep


@numba.njit(cache=True)
def bresenham(lines, P, X, Y, V):
    """Bresenham's line (one pixel per major step), the reference stepping of L1, L2."""
    n = 0
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        r = dx
        y = y0
        for x in range(x0, x1 + 1):
            n = _put(P, X, Y, V, n, i, x, y, 1.0, steep)
            r += 2 * dy
            if r >= 2 * dx and dx > 0:
                r -= 2 * dx
                y += sy
    return n


@numba.njit(cache=True)
def l1_statistical(lines, P, X, Y, V):
    """L1, the statistical segment method (my reading; the abstract gives no table).

    The coordinate space of slopes is split into regions ``1/(q+1) < dy/dx <= 1/q``; in a
    region a straight line's step sequence consists of horizontal runs ("combinations of
    step increments") of only two kinds, ``q`` and ``q + 1`` pixels, with probabilities
    ``1 - f`` and ``f``, ``f = frac(dx/dy)``. The tables the thesis obtains by simulation
    are, for straight lines, these exact frequencies, computed once per line. Each run is
    generated with the most probable length first and one comparison of the decision
    function confirms it or switches to the other kind, instead of one test per pixel.
    Output: exactly Bresenham's pixels (tested)."""
    n = 0
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        if dy == 0:
            for x in range(x0, x1 + 1):
                n = _put(P, X, Y, V, n, i, x, y0, 1.0, steep)
            continue
        two_dy = 2 * dy
        q = dx // dy
        rr = 2 * dx - q * two_dy          # 2 dx = q 2dy + rr, 0 <= rr < 2 dy
        likely_long = rr * 2 > two_dy     # the run of q + 1 is the more probable combination
        # s_1 = ceil(dx / (2 dy)): the first step of y; rem = s 2dy - N, N_k = 2 dx k - dx
        s = (dx + two_dy - 1) // two_dy
        rem = s * two_dy - dx
        x = x0
        y = y0
        while x < x0 + s:
            n = _put(P, X, Y, V, n, i, x, y, 1.0, steep)
            x += 1
        for _k in range(1, dy):
            y += sy
            if likely_long:
                run = q + 1
                rem2 = rem - rr + two_dy
                if rem2 >= two_dy:        # not the likely one after all: the short run
                    run = q
                    rem2 -= two_dy
            else:
                run = q
                rem2 = rem - rr
                if rem2 < 0:              # the less probable long run
                    run = q + 1
                    rem2 += two_dy
            rem = rem2
            for _j in range(run):
                n = _put(P, X, Y, V, n, i, x, y, 1.0, steep)
                x += 1
        y += sy
        while x <= x1:
            n = _put(P, X, Y, V, n, i, x, y, 1.0, steep)
            x += 1
    return n


@numba.njit(cache=True)
def l2_counter(lines, P, X, Y, V):
    """L2: counter-directional generation from both ends with one decision function.

    The step sequence of a maximally accurate line is symmetric about its centre, so each
    of ``floor(BP/2)`` iterations plots the pixel ``(x0 + t, y0 + y_t)`` and its mirror
    ``(x1 - t, y1 - y_t)`` (plus the centre pixel when ``BP`` is even). Where the ideal
    line passes exactly half-way between two pixels (a tie) the mirrored half rounds the
    other way, so the result is symmetric and still within 1/2 of the line on the minor
    axis; it can differ from one-directional Bresenham at ties only."""
    n = 0
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        r = dx
        yf = y0                            # front pixel's minor coordinate
        yb = y1                            # its mirror's
        xb = x1
        two_dx = 2 * dx
        two_dy = 2 * dy
        for xf in range(x0, x0 + (dx + 1) // 2):   # the two ends, then floor(BP/2) steps
            n = _put(P, X, Y, V, n, i, xf, yf, 1.0, steep)
            n = _put(P, X, Y, V, n, i, xb, yb, 1.0, steep)
            xb -= 1
            r += two_dy
            if r >= two_dx:
                r -= two_dx
                yf += sy
                yb -= sy
        if dx % 2 == 0:                    # the centre pixel (BP even)
            n = _put(P, X, Y, V, n, i, x0 + dx // 2, yf, 1.0, steep)
    return n


@numba.njit(cache=True, inline="always")
def _below(e, a):
    """Area of the unit pixel column below a line of |slope| a <= 1 crossing the column's
    centre at height e above the pixel's bottom edge."""
    if a < 1e-12:
        return min(max(e, 0.0), 1.0)
    h = 0.5 * a
    if e <= -h:
        return 0.0
    if e >= 1.0 + h:
        return 1.0
    if e < h:
        return (e + h) * (e + h) / (2.0 * a)
    if e > 1.0 - h:
        return 1.0 - (1.0 + h - e) * (1.0 + h - e) / (2.0 * a)
    return e


@numba.njit(cache=True)
def l3_area(lines, width, P, X, Y, V):
    """L3: antialiasing from pixel-fragment areas tied to the decision function.

    Per major step the two edges of the width-``w`` strip cross the column at heights
    ``y_c +- w L / (2 dx)``; their offsets from each pixel's bottom edge are the (scaled)
    decision function, advanced by one addition per step, and the fragment area below an
    edge is the trapezoid ``e`` (plus the corner-triangle correction where the edge leaves
    through the top or bottom: one multiplication by the precomputed ``1/(2a)``). The
    pixel's coverage is the difference of the two areas; foreground over background is then
    ``v fg + (1 - v) bg`` (here ``fg = 1, bg = 0``). Choices: float arithmetic (the
    hardware form of additions, shifts and counting is a fixed-point version of the same),
    sub-pixel end points taken as given, caps cut vertically at the end points (the exact
    caps are perpendicular: an end-point error remains)."""
    n = 0
    for i in range(lines.shape[0]):
        ax, ay, bx, by = lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3]
        steep = abs(by - ay) > abs(bx - ax)
        if steep:
            ax, ay = ay, ax
            bx, by = by, bx
        if ax > bx:
            ax, bx = bx, ax
            ay, by = by, ay
        dx = bx - ax
        dy = by - ay
        if dx <= 0.0:
            continue
        k = dy / dx
        a = abs(k)
        half = 0.5 * width * math.sqrt(dx * dx + dy * dy) / dx
        xs = int(math.floor(ax + 0.5))
        xe = int(math.floor(bx + 0.5))
        yc = ay + k * (xs - ax)
        for x in range(xs, xe + 1):
            lo = max(x - 0.5, ax)
            hi = min(x + 0.5, bx)
            frac = hi - lo
            if frac > 0.0:
                top = yc + half
                bot = yc - half
                ylo = int(math.floor(bot - 0.5 * a + 0.5))
                yhi = int(math.floor(top + 0.5 * a + 0.5))
                for y in range(ylo, yhi + 1):
                    v = (_below(top - (y - 0.5), a) - _below(bot - (y - 0.5), a)) * frac
                    if v > 0.0:
                        n = _put(P, X, Y, V, n, i, x, y, min(v, 1.0), steep)
            yc += k
    return n


@numba.njit(cache=True)
def l4_levels(lines, levels, table_near, table_far, P, X, Y, V):
    """L4: antialiasing as linear interpolation of intensities with quantised levels.

    The intensity of the two pixels of a step is a linear function of the decision
    function, so it is interpolated along the line like a coordinate: a second
    Bresenham-type counter advances the level ``floor((levels-1) r / (2 dx))`` by additions
    and comparisons only (no multiplication in the loop), and the intensities are read
    from two tables of ``levels`` entries (near pixel ``1 - |delta|``, far pixel ``|delta|``,
    the square-pixel (Wu) intensities)."""
    n = 0
    Q = levels - 1
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        if dx == 0:
            n = _put(P, X, Y, V, n, i, x0, y0, 1.0, steep)
            continue
        r = dx
        y = y0
        two_dx = 2 * dx
        lev = (Q * r) // two_dx
        lrem = (Q * r) % two_dx
        step_lev = (Q * 2 * dy) // two_dx
        step_rem = (Q * 2 * dy) % two_dx
        for x in range(x0, x1 + 1):
            n = _put(P, X, Y, V, n, i, x, y, table_near[lev], steep)
            if r != dx:  # delta = 1/2 - r/(2dx) > 0: the line passes below, the far pixel too
                far = y - sy if r < dx else y + sy
                n = _put(P, X, Y, V, n, i, x, far, table_far[lev], steep)
            r += 2 * dy
            lev += step_lev
            lrem += step_rem
            if lrem >= two_dx:
                lrem -= two_dx
                lev += 1
            if r >= two_dx:
                r -= two_dx
                y += sy
                lev -= Q
    return n


@numba.njit(cache=True)
def l5_circular(lines, offset, symmetric, P, X, Y, V):
    """L5: circular pixel model, ``I = (h + 17/32) I_M`` with
    ``h = (BP/2 - OF)/sqrt(BP^2 + MP^2)`` for the pixel of the step and
    ``h = (OF - BP/2)/sqrt(...)`` for its neighbour across the line (``OF = |delta| BP``).
    As printed, ``h = BP/(2L) - d`` (``d`` the pixel centre's distance from the line): the
    distance to the edge of a strip of thickness 1 along the minor axis (perpendicular width
    ``BP/L``, Wu's line), not of a width-1 line; the reference is the width-1 line, so the
    mismatch (up to 29 % narrower at 45 degrees) is part of L5's measured error.
    With ``symmetric`` the intensities are computed for the first half only and mirrored,
    ``I(BP - x, MP - y) = I(x, y)`` (C-L5b); the mirrored half then steps like L2. The
    loop has one multiplication by the precomputed ``1/(2 L)`` (no division, no root)."""
    n = 0
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        if dx == 0:
            n = _put(P, X, Y, V, n, i, x0, y0, 1.0, steep)
            continue
        inv2L = 1.0 / (2.0 * math.sqrt(dx * dx + dy * dy))
        r = dx
        yo = 0
        last = dx // 2 if symmetric else dx
        for t in range(last + 1):
            a = abs(dx - r)               # 2 OF
            i_near = min(max((dx - a) * inv2L + offset, 0.0), 1.0)
            i_far = min(max((a - dx) * inv2L + offset, 0.0), 1.0)
            fo = -1 if r < dx else 1      # side of the far pixel (delta > 0: below)
            n = _put(P, X, Y, V, n, i, x0 + t, y0 + sy * yo, i_near, steep)
            if r != dx:
                n = _put(P, X, Y, V, n, i, x0 + t, y0 + sy * (yo + fo), i_far, steep)
            if symmetric and 2 * t != dx:
                n = _put(P, X, Y, V, n, i, x1 - t, y1 - sy * yo, i_near, steep)
                if r != dx:
                    n = _put(P, X, Y, V, n, i, x1 - t, y1 - sy * (yo + fo), i_far, steep)
            r += 2 * dy
            if r >= 2 * dx:
                r -= 2 * dx
                yo += 1
    return n


@numba.njit(cache=True)
def strip_filtered(lines, table, dmax, P, X, Y, V):
    """Three pixels per major step, intensity ``table[round(d levels / dmax)]`` of the
    perpendicular distance ``d`` of each pixel centre from the line, ``d`` advanced
    incrementally from the decision function (``D = (2 dx delta) / (2 L)``): the loop of
    Gupta and Sproull (1981; the table is their cone-filter table) and of L6 (the table of
    a conical-pixel approximation)."""
    n = 0
    levels = table.shape[0] - 1
    scale = levels / dmax
    for i in range(lines.shape[0]):
        x0, y0, x1, y1, dy, sy, steep = _canonical(lines[i, 0], lines[i, 1], lines[i, 2], lines[i, 3])
        dx = x1 - x0
        if dx == 0:
            n = _put(P, X, Y, V, n, i, x0, y0, table[0], steep)
            continue
        L = math.sqrt(dx * dx + dy * dy)
        inv2L = 1.0 / (2.0 * L)
        step = 2 * dx * inv2L            # perpendicular distance between minor neighbours
        r = dx
        y = y0
        for x in range(x0, x1 + 1):
            D = (dx - r) * inv2L          # signed perpendicular distance (delta dx / L)
            for j in (-1, 0, 1):
                d = abs(D + j * step)
                k = int(d * scale + 0.5)
                if k <= levels:
                    v = table[k]
                    if v > 0.0:
                        n = _put(P, X, Y, V, n, i, x, y + sy * j, v, steep)
            r += 2 * dy
            if r >= 2 * dx:
                r -= 2 * dx
                y += sy
    return n


# ---------------------------------------------------------------------------------- tables
def wu_tables(levels: int) -> tuple[np.ndarray, np.ndarray]:
    """L4's tables: for level l (fraction f = l/(levels-1) = r/(2dx)), delta = 1/2 - f."""
    f = np.arange(levels) / (levels - 1)
    delta = np.abs(0.5 - f)
    return 1.0 - delta, delta


GS_LEVELS = 24  # table entries over 0 <= d <= 1.5 (Gupta & Sproull index by distance)


def gs_table(levels: int = GS_LEVELS) -> np.ndarray:
    """Gupta-Sproull's intensity table: the exact cone-filtered intensity of a width-1 strip
    at distances ``d = i 1.5 / levels``, ``i = 0..levels``."""
    return strip_table("exact", levels, 1.5)


def capacity_lines(lines: np.ndarray, per_step: int) -> int:
    """An upper bound on the fragments a kernel writes for ``lines`` with at most
    ``per_step`` pixels per major step (the total rounded-up major extent plus end slack)."""
    if not len(lines):
        return 1
    major = np.maximum(np.abs(lines[:, 2] - lines[:, 0]), np.abs(lines[:, 3] - lines[:, 1]))
    return int((np.ceil(major).sum() + 3 * len(lines)) * per_step) + 16


__all__ = ["bresenham", "l1_statistical", "l2_counter", "l3_area", "l4_levels", "l5_circular",
           "strip_filtered", "wu_tables", "gs_table", "capacity_lines", "OFFSET_17_32"]
