"""Chapter-5 primitive methods (L1-L10) and their peers (scikit-image's ``draw`` functions,
Gupta-Sproull's filtered line), registered in
:mod:`shadebench.renderer.primitive_registry`. Each returns the pixels of every primitive of
a built set as :class:`~shadebench.core.primitives.Fragments`.

scikit-image peers get the primitives as their functions take them: ``line``, ``line_aa``
and ``circle_perimeter(_aa)`` integer end points, centres and radii (rounded),
``ellipse_perimeter`` integer centre and semi-axes with the rotation in radians (ellipses
only), ``bezier_curve`` the control points rounded (parabola arcs only, weight 1). A
primitive a peer cannot draw is reported as unsupported and left out of its score (the
count is in the record).
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.core.primitives import Fragments
from shadebench.renderer import circles as C
from shadebench.renderer import curves as K
from shadebench.renderer import edges as E
from shadebench.renderer import lines as L
from shadebench.renderer.pixel_models import OFFSET_17_32, strip_table
from shadebench.renderer.primitive_registry import register_primitive_method

LINE = ("primitives", "line")
CIRCLE = ("primitives", "circle")
CURVE = ("primitives", "curve")
CONIC = ("primitives", "conic")
TRIS = ("primitives", "triangles")


def _buffers(cap):
    return (np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap, np.int64),
            np.empty(cap, np.float64))


def run_line_kernel(kernel, lines, per_step, *args) -> Fragments:
    bufs = _buffers(L.capacity_lines(lines, per_step))
    n = kernel(np.ascontiguousarray(lines, np.float64), *args, *bufs)
    return Fragments(*(b[:n] for b in bufs))


# --------------------------------------------------------------------------- line methods
@register_primitive_method("bresenham", family="line", needs=LINE,
                           description="Bresenham's line (one pixel per step, no antialiasing), own kernel")
def draw_bresenham(prims, raster=None, out=None):
    return run_line_kernel(L.bresenham, prims.lines, 1)


@register_primitive_method("l1-statistical", thesis_ids=("L1",), family="line", needs=LINE,
                           description="L1 statistical segment method: runs of the most probable length first")
def draw_l1(prims, raster=None, out=None):
    return run_line_kernel(L.l1_statistical, prims.lines, 1)


@register_primitive_method("l2-counter", thesis_ids=("L2",), family="line", needs=LINE,
                           description="L2 counter-directional generation from both ends, floor(BP/2) iterations")
def draw_l2(prims, raster=None, out=None):
    return run_line_kernel(L.l2_counter, prims.lines, 1)


@register_primitive_method("l3-area", thesis_ids=("L3",), family="line", needs=LINE,
                           description="L3 antialiasing from fragment areas tied to the decision function (sub-pixel ends)")
def draw_l3(prims, raster=None, out=None):
    return run_line_kernel(L.l3_area, prims.lines, 4, float(prims.width))


@register_primitive_method("l4-levels", thesis_ids=("L4",), family="line", needs=LINE,
                           description="L4 antialiasing as linear interpolation of quantised intensity levels")
def draw_l4(prims, raster=None, out=None, levels: int = 16):
    if not isinstance(levels, int) or not 2 <= levels <= 1024:
        raise ValueError(f"l4-levels: parameter levels must be an integer in 2..1024, got {levels!r}")
    near, far = L.wu_tables(levels)
    return run_line_kernel(L.l4_levels, prims.lines, 2, levels, near, far)


@register_primitive_method("l5-circular", thesis_ids=("L5",), family="line", needs=LINE,
                           description="L5 circular pixel model I = (h + 17/32) I_M (symmetric=true: C-L5b)")
def draw_l5(prims, raster=None, out=None, symmetric: bool = False, offset: float = OFFSET_17_32):
    return run_line_kernel(L.l5_circular, prims.lines, 2, float(offset), bool(symmetric))


@register_primitive_method("square-model", family="line", needs=LINE,
                           description="square pixel model I = (h + 1/2) I_M (L5's comparison)")
def draw_square(prims, raster=None, out=None):
    return run_line_kernel(L.l5_circular, prims.lines, 2, 0.5, False)


@register_primitive_method("l6-conical", thesis_ids=("L6",), family="line", needs=LINE,
                           description="L6 conical pixel model, cone-volume table of a fit (approx=quadratic|simple|exact)")
def draw_l6(prims, raster=None, out=None, approx: str = "quadratic", levels: int = 64):
    if approx not in ("quadratic", "simple", "exact"):
        raise ValueError(f"l6-conical: parameter approx must be quadratic, simple or exact, got {approx!r}")
    return run_line_kernel(L.strip_filtered, prims.lines, 3, strip_table(approx, levels, 1.5), 1.5)


@register_primitive_method("gupta-sproull", family="line", needs=LINE,
                           description="Gupta-Sproull 1981 filtered line: cone filter r=1, 24-entry distance table")
def draw_gs(prims, raster=None, out=None):
    return run_line_kernel(L.strip_filtered, prims.lines, 3, L.gs_table(), 1.5)


def _per_primitive(items, fn):
    parts, unsupported = [], []
    for i, item in enumerate(items):
        res = fn(item)
        if res is None:
            unsupported.append(i)
            continue
        rr, cc, val = res
        parts.append(Fragments(np.full(len(rr), i), np.asarray(cc, np.int64), np.asarray(rr, np.int64),
                               np.asarray(val, np.float64)))
    f = Fragments.concat(parts)
    f.unsupported = unsupported
    return f


def _ri(v):
    return int(math.floor(v + 0.5))


@register_primitive_method("skimage-line", family="line", needs=LINE,
                           description="scikit-image draw.line (Bresenham), integer end points")
def draw_skimage_line(prims, raster=None, out=None):
    from skimage.draw import line

    def one(l):
        rr, cc = line(_ri(l[1]), _ri(l[0]), _ri(l[3]), _ri(l[2]))
        return rr, cc, np.ones(len(rr))
    return _per_primitive(prims.lines, one)


@register_primitive_method("skimage-line-aa", family="line", needs=LINE,
                           description="scikit-image draw.line_aa (Wu's antialiased line), integer end points")
def draw_skimage_line_aa(prims, raster=None, out=None):
    from skimage.draw import line_aa
    return _per_primitive(prims.lines, lambda l: line_aa(_ri(l[1]), _ri(l[0]), _ri(l[3]), _ri(l[2])))


# ------------------------------------------------------------------------- circle methods
@register_primitive_method("l7-circle", thesis_ids=("L7",), family="circle", needs=CIRCLE,
                           description="L7 antialiased midpoint circle, circular or conical model (model=...), integer loop")
def draw_l7(prims, raster=None, out=None, model: str = "circular"):
    c = prims.circles
    centres = np.floor(c[:, :2] + 0.5).astype(np.int64)
    radii = np.floor(c[:, 2] + 0.5).astype(np.int64)
    tables, offsets = C.circle_tables(radii, model)
    bufs = _buffers(C.capacity_circles(radii))
    n = C.l7_circles(centres, radii, tables, offsets, *bufs)
    return Fragments(*(b[:n] for b in bufs))


@register_primitive_method("skimage-circle", family="circle", needs=CIRCLE,
                           description="scikit-image draw.circle_perimeter, integer centre and radius")
def draw_skimage_circle(prims, raster=None, out=None):
    from skimage.draw import circle_perimeter

    def one(c):
        rr, cc = circle_perimeter(_ri(c[1]), _ri(c[0]), _ri(c[2]))
        return rr, cc, np.ones(len(rr))
    return _per_primitive(prims.circles, one)


@register_primitive_method("skimage-circle-aa", family="circle", needs=CIRCLE,
                           description="scikit-image draw.circle_perimeter_aa (Wu's circle), integer centre and radius")
def draw_skimage_circle_aa(prims, raster=None, out=None):
    from skimage.draw import circle_perimeter_aa
    return _per_primitive(prims.circles, lambda c: circle_perimeter_aa(_ri(c[1]), _ri(c[0]), _ri(c[2])))


# -------------------------------------------------------------------------- curve methods
def conic_list(prims):
    """(coefficients (N, 6), polylines) of a circle or conic set."""
    if prims.kind == "circle":
        cf, polys = [], []
        for cx, cy, r in prims.circles:
            cf.append([1.0, 1.0, 0.0, -cx, -cy, cx * cx + cy * cy - r * r])
            t = np.linspace(0, 2 * math.pi, max(16, int(8 * r)) + 1)
            polys.append(np.stack([cx + r * np.cos(t), cy + r * np.sin(t)], 1))
        return np.array(cf).reshape(-1, 6), polys
    return (np.array([a.coefficients() for a in prims.conics]).reshape(-1, 6),
            [a.polyline(0.25) for a in prims.conics])


@register_primitive_method("l8-subpixel", thesis_ids=("L8",), family="curve", needs=CURVE,
                           description="L8 second-order curves: decision-function signs at k x k sub-pixel points")
def draw_l8(prims, raster=None, out=None, k: int = 4):
    if not isinstance(k, int) or not 1 <= k <= 64:
        raise ValueError(f"l8-subpixel: parameter k must be an integer in 1..64, got {k!r}")
    coeffs, polys = conic_list(prims)
    reach = int(math.ceil(prims.width / 2 + 0.5))
    pid, px, py = K.candidate_pixels(polys, prims.resolution, reach)
    bufs = _buffers(len(pid) + 1)
    n = K.l8_subpixel(np.ascontiguousarray(coeffs), pid, px, py, k, float(prims.width), *bufs)
    return Fragments(*(b[:n] for b in bufs))


@register_primitive_method("skimage-ellipse", family="curve", needs=CONIC,
                           description="scikit-image draw.ellipse_perimeter (ellipses only), integer centre and axes")
def draw_skimage_ellipse(prims, raster=None, out=None):
    from skimage.draw import ellipse_perimeter

    def one(a):
        if a.type != "ellipse":
            return None
        cx, cy, ra, rb, th = a.params
        # r_radius along rows (y), c_radius along columns (x); orientation = our rotation
        # from x towards y (checked against the parametric ellipse in tests/test_primitives.py)
        rr, cc = ellipse_perimeter(_ri(cy), _ri(cx), _ri(rb), _ri(ra), orientation=math.radians(th))
        return rr, cc, np.ones(len(rr))
    return _per_primitive(prims.conics, one)


@register_primitive_method("skimage-bezier", family="curve", needs=CONIC,
                           description="scikit-image draw.bezier_curve (parabola arcs only, weight 1)")
def draw_skimage_bezier(prims, raster=None, out=None):
    from skimage.draw import bezier_curve

    def one(a):
        if a.type != "parabola":
            return None
        x0, y0, x1, y1, x2, y2 = a.params
        rr, cc = bezier_curve(_ri(y0), _ri(x0), _ri(y1), _ri(x1), _ri(y2), _ri(x2), 1.0)
        return rr, cc, np.ones(len(rr))
    return _per_primitive(prims.conics, one)


# ------------------------------------------------------------------------ triangle edges
@register_primitive_method("l9-abuffer", thesis_ids=("L9",), family="edges", needs=TRIS,
                           description="L9 Gouraud + edge antialiasing in one pass, 4x4 logical A-buffer")
def draw_l9(prims, raster=None, out=None):
    W, H = prims.resolution
    abuf = np.zeros((H, W), np.int64)
    ibuf = np.zeros((H, W))
    E.l9_abuffer(np.ascontiguousarray(prims.triangles), np.ascontiguousarray(prims.intensities), W, H, abuf, ibuf)
    y, x = np.nonzero(abuf)
    cnt = np.array([bin(int(m)).count("1") for m in abuf[y, x]], dtype=np.float64)
    f = Fragments(np.zeros(len(x), np.int64), x.astype(np.int64), y.astype(np.int64), cnt / 16.0)
    f.intensity = ibuf
    return f


def _l10(prims, fix):
    W, H = prims.resolution
    tri = np.ascontiguousarray(prims.triangles)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) / 2
    cap = int((area.sum() * 2 + 8 * np.ptp(tri[:, :, 1], axis=1).sum() + 64 * len(tri))) + 64
    bufs = _buffers(cap)
    n = E.l10_trajectory(tri, W, H, bool(fix), *bufs)
    return Fragments(*(b[:n] for b in bufs))


@register_primitive_method("l10-crack-fill", thesis_ids=("L10",), family="edges", needs=TRIS,
                           description="L10: trajectory rasteriser that detects and fills pixels missed between adjacent polygons")
def draw_l10(prims, raster=None, out=None, fix: bool = True):
    return _l10(prims, fix)


@register_primitive_method("trajectory-raster", family="edges", needs=TRIS,
                           description="the same trajectory rasteriser without L10's fix (shows the missed pixels)")
def draw_trajectory(prims, raster=None, out=None):
    return _l10(prims, False)
