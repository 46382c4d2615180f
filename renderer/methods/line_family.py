"""Line methods of chapter 5 (``L1``-``L6``) and their peers: Bresenham's line, the square
pixel model, Gupta-Sproull's filtered line, scikit-image's ``line`` and ``line_aa``
(kernels in :mod:`renderer.primitives.lines`).

Each compiled method declares its kernel (``kernel=``, :mod:`renderer.primitives.fragments`):
``draw`` and the chapter-5 speed tables call the same builder, and ``speed_labels`` names the
parameter variants the tables time. scikit-image's functions get integer end points
(rounded), as they take them.
"""
from __future__ import annotations

import numpy as np

from shadebench.renderer.registry import PRIMITIVE, register_method
from shadebench.renderer.primitives import lines as L
from shadebench.renderer.primitives.fragments import per_primitive, round_half_up, run_kernel
from shadebench.renderer.primitives.pixel_models import OFFSET_17_32, strip_table

LINE = ("primitives", "line")
L6_APPROX = ("quadratic", "simple", "exact")


def _lines(lines):
    return np.ascontiguousarray(lines, np.float64)


def bresenham_kernel(lines, width):
    """``(kernel, args, capacity)`` of Bresenham's line (:func:`lines.bresenham`) for ``lines``
    (``width`` unused)."""
    return L.bresenham, (_lines(lines),), L.capacity_lines(lines, 1)


def l1_kernel(lines, width):
    """``(kernel, args, capacity)`` of L1, the statistical segment method
    (:func:`lines.l1_statistical`), for ``lines`` (``width`` unused)."""
    return L.l1_statistical, (_lines(lines),), L.capacity_lines(lines, 1)


def l2_kernel(lines, width):
    """``(kernel, args, capacity)`` of L2, counter-directional generation from both ends
    (:func:`lines.l2_counter`), for ``lines`` (``width`` unused)."""
    return L.l2_counter, (_lines(lines),), L.capacity_lines(lines, 1)


def l3_kernel(lines, width):
    """``(kernel, args, capacity)`` of L3, antialiasing from pixel-fragment areas
    (:func:`lines.l3_area`), for ``lines`` of width ``width``."""
    return L.l3_area, (_lines(lines), float(width)), L.capacity_lines(lines, 4)


def l4_kernel(lines, width, levels: int = 16):
    """``(kernel, args, capacity)`` of L4, antialiasing by linear interpolation of
    ``levels`` quantised intensity levels (:func:`lines.l4_levels`, :func:`lines.wu_tables`);
    ``width`` unused."""
    near, far = L.wu_tables(levels)
    return L.l4_levels, (_lines(lines), levels, near, far), L.capacity_lines(lines, 2)


def l5_kernel(lines, width, symmetric: bool = False, offset: float = OFFSET_17_32):
    """``(kernel, args, capacity)`` of L5 (:func:`lines.l5_circular`), the circular pixel
    model ``I = (h + offset) I_M`` (default ``offset = 17/32``; ``symmetric``: C-L5b's mirrored
    half); ``width`` unused."""
    return L.l5_circular, (_lines(lines), float(offset), bool(symmetric)), L.capacity_lines(lines, 2)


def square_kernel(lines, width):
    """``(kernel, args, capacity)`` of the square pixel model ``I = (h + 1/2) I_M``: L5's
    kernel with offset 1/2 (``width`` unused)."""
    return L.l5_circular, (_lines(lines), 0.5, False), L.capacity_lines(lines, 2)


def l6_kernel(lines, width, approx: str = "quadratic", levels: int = 64):
    """``(kernel, args, capacity)`` of L6, the conical pixel model: the strip-filtered
    line with a table (``levels`` steps over distances up to 1.5 px) of the cone-volume fit
    ``approx``: quadratic, simple or exact (:func:`pixel_models.strip_table`); ``width`` unused."""
    return (L.strip_filtered, (_lines(lines), strip_table(approx, levels, 1.5), 1.5),
            L.capacity_lines(lines, 3))


def gs_kernel(lines, width):
    """``(kernel, args, capacity)`` of Gupta-Sproull's filtered line: the strip-filtered line
    with the exact cone-filter table (:func:`lines.gs_table`); ``width`` unused."""
    return L.strip_filtered, (_lines(lines), L.gs_table(), 1.5), L.capacity_lines(lines, 3)


@register_method("bresenham", kind=PRIMITIVE, family="line", needs=LINE, kernel=bresenham_kernel,
                 description="Bresenham's line (one pixel per step, no antialiasing), own kernel")
def draw_bresenham(prims):
    """The fragments of Bresenham's line for every line of ``prims`` (value 1 per pixel)."""
    return run_kernel(bresenham_kernel(prims.lines, prims.width))


@register_method("l1-statistical", kind=PRIMITIVE, thesis_ids=("L1",), family="line", needs=LINE,
                 kernel=l1_kernel,
                 description="L1 statistical segment method: runs of the most probable length first")
def draw_l1(prims):
    """L1: the fragments of the statistical segment method for every line of ``prims``."""
    return run_kernel(l1_kernel(prims.lines, prims.width))


@register_method("l2-counter", kind=PRIMITIVE, thesis_ids=("L2",), family="line", needs=LINE,
                 kernel=l2_kernel,
                 description="L2 counter-directional generation from both ends, floor(BP/2) iterations")
def draw_l2(prims):
    """L2: the fragments of counter-directional generation for every line of ``prims``."""
    return run_kernel(l2_kernel(prims.lines, prims.width))


@register_method("l3-area", kind=PRIMITIVE, thesis_ids=("L3",), family="line", needs=LINE,
                 kernel=l3_kernel,
                 description="L3 antialiasing from fragment areas tied to the decision function (sub-pixel ends)")
def draw_l3(prims):
    """L3: the antialiased fragments (pixel-fragment areas) of every line of ``prims``."""
    return run_kernel(l3_kernel(prims.lines, prims.width))


@register_method("l4-levels", kind=PRIMITIVE, thesis_ids=("L4",), family="line", needs=LINE,
                 kernel=l4_kernel,
                 description="L4 antialiasing as linear interpolation of quantised intensity levels")
def draw_l4(prims, levels: int = 16):
    """L4: the antialiased fragments of every line of ``prims`` with ``levels`` quantised
    intensity levels (an integer in 2..1024, else ValueError)."""
    if not isinstance(levels, int) or not 2 <= levels <= 1024:
        raise ValueError(f"l4-levels: parameter levels must be an integer in 2..1024, got {levels!r}")
    return run_kernel(l4_kernel(prims.lines, prims.width, levels))


@register_method("l5-circular", kind=PRIMITIVE, thesis_ids=("L5",), family="line", needs=LINE,
                 kernel=l5_kernel, speed_labels={"l5-circular": {}, "l5-symmetric": {"symmetric": True}},
                 description="L5 circular pixel model I = (h + 17/32) I_M (symmetric=true: C-L5b)")
def draw_l5(prims, symmetric: bool = False, offset: float = OFFSET_17_32):
    """L5: the fragments of every line of ``prims`` by the circular pixel model
    ``I = (h + offset) I_M`` (``symmetric``: the C-L5b mirrored form)."""
    return run_kernel(l5_kernel(prims.lines, prims.width, symmetric, offset))


@register_method("square-model", kind=PRIMITIVE, family="line", needs=LINE, kernel=square_kernel,
                 description="square pixel model I = (h + 1/2) I_M (L5's comparison)")
def draw_square(prims):
    """The fragments of every line of ``prims`` by the square pixel model ``I = (h + 1/2) I_M``."""
    return run_kernel(square_kernel(prims.lines, prims.width))


@register_method("l6-conical", kind=PRIMITIVE, thesis_ids=("L6",), family="line", needs=LINE,
                 kernel=l6_kernel, speed_labels={"l6-quadratic": {}, "l6-simple": {"approx": "simple"}},
                 description="L6 conical pixel model, cone-volume table of a fit (approx=quadratic|simple|exact)")
def draw_l6(prims, approx: str = "quadratic", levels: int = 64):
    """L6: the fragments of every line of ``prims`` by the conical pixel model with cone-volume
    fit ``approx`` (quadratic, simple or exact, else ValueError), tabulated in ``levels`` steps."""
    if approx not in L6_APPROX:
        raise ValueError(f"l6-conical: parameter approx must be quadratic, simple or exact, got {approx!r}")
    return run_kernel(l6_kernel(prims.lines, prims.width, approx, levels))


@register_method("gupta-sproull", kind=PRIMITIVE, family="line", needs=LINE, kernel=gs_kernel,
                 description="Gupta-Sproull 1981 filtered line: cone filter r=1, 24-entry distance table")
def draw_gs(prims):
    """The fragments of every line of ``prims`` by Gupta-Sproull's filtered line."""
    return run_kernel(gs_kernel(prims.lines, prims.width))


@register_method("skimage-line", kind=PRIMITIVE, family="line", needs=LINE,
                 description="scikit-image draw.line (Bresenham), integer end points")
def draw_skimage_line(prims):
    """The fragments of scikit-image's ``draw.line`` for every line of ``prims``, end points
    rounded half up to integers (value 1 per pixel)."""
    from skimage.draw import line
    r = round_half_up

    def one(l):
        rr, cc = line(r(l[1]), r(l[0]), r(l[3]), r(l[2]))
        return rr, cc, np.ones(len(rr))
    return per_primitive(prims.lines, one)


@register_method("skimage-line-aa", kind=PRIMITIVE, family="line", needs=LINE,
                 description="scikit-image draw.line_aa (Wu's antialiased line), integer end points")
def draw_skimage_line_aa(prims):
    """The fragments of scikit-image's ``draw.line_aa`` (antialiased) for every line of
    ``prims``, end points rounded half up to integers."""
    from skimage.draw import line_aa
    r = round_half_up
    return per_primitive(prims.lines, lambda l: line_aa(r(l[1]), r(l[0]), r(l[3]), r(l[2])))
