"""Second-order curve methods of chapter 5 (``L8``) and scikit-image's ``ellipse_perimeter``
and ``bezier_curve`` peers (kernel in :mod:`renderer.primitives.curves`). The peers get the
primitives as their functions take them: ``ellipse_perimeter`` integer centre and semi-axes
with the rotation in radians (ellipses only), ``bezier_curve`` the control points rounded
(parabola arcs only, weight 1); a primitive a peer cannot draw is reported as unsupported and
left out of its score (the count is in the record).
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.core.primitive_sets import Fragments
from shadebench.renderer.primitives import curves as K
from shadebench.renderer.primitives.fragments import fragment_buffers, per_primitive, round_half_up
from shadebench.renderer.registry import PRIMITIVE, register_method

CURVE = ("primitives", "curve")
CONIC = ("primitives", "conic")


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


@register_method("l8-subpixel", kind=PRIMITIVE, thesis_ids=("L8",), family="curve", needs=CURVE,
                 description="L8 second-order curves: decision-function signs at k x k sub-pixel points")
def draw_l8(prims, k: int = 4):
    """L8: the fragments of every curve of ``prims`` (circles or conic arcs): per pixel near
    the curve, the fraction of its ``k x k`` sub-pixel points inside the band of width ``w``
    (:func:`curves.l8_subpixel`); ``k`` an integer in 1..64, else ValueError."""
    if not isinstance(k, int) or not 1 <= k <= 64:
        raise ValueError(f"l8-subpixel: parameter k must be an integer in 1..64, got {k!r}")
    coeffs, polys = conic_list(prims)
    reach = int(math.ceil(prims.width / 2 + 0.5))
    pid, px, py = K.candidate_pixels(polys, prims.resolution, reach)
    bufs = fragment_buffers(len(pid) + 1)
    n = K.l8_subpixel(np.ascontiguousarray(coeffs), pid, px, py, k, float(prims.width), *bufs)
    return Fragments(*(b[:n] for b in bufs))


@register_method("skimage-ellipse", kind=PRIMITIVE, family="curve", needs=CONIC,
                 description="scikit-image draw.ellipse_perimeter (ellipses only), integer centre and axes")
def draw_skimage_ellipse(prims):
    """The fragments of scikit-image's ``draw.ellipse_perimeter`` for the ellipses of ``prims``
    (integer centre and semi-axes, rotation in radians); other arcs are unsupported."""
    from skimage.draw import ellipse_perimeter
    r = round_half_up

    def one(a):
        if a.type != "ellipse":
            return None
        cx, cy, ra, rb, th = a.params
        # r_radius along rows (y), c_radius along columns (x); orientation = our rotation
        # from x towards y (checked against the parametric ellipse in tests/renderer/test_primitives.py)
        rr, cc = ellipse_perimeter(r(cy), r(cx), r(rb), r(ra), orientation=math.radians(th))
        return rr, cc, np.ones(len(rr))
    return per_primitive(prims.conics, one)


@register_method("skimage-bezier", kind=PRIMITIVE, family="curve", needs=CONIC,
                 description="scikit-image draw.bezier_curve (parabola arcs only, weight 1)")
def draw_skimage_bezier(prims):
    """The fragments of scikit-image's ``draw.bezier_curve`` (weight 1, control points rounded)
    for the parabola arcs of ``prims``; other arcs are unsupported."""
    from skimage.draw import bezier_curve
    r = round_half_up

    def one(a):
        if a.type != "parabola":
            return None
        x0, y0, x1, y1, x2, y2 = a.params
        rr, cc = bezier_curve(r(y0), r(x0), r(y1), r(x1), r(y2), r(x2), 1.0)
        return rr, cc, np.ones(len(rr))
    return per_primitive(prims.conics, one)
