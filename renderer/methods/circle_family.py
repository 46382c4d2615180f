"""Circle methods of chapter 5 (``L7``) and scikit-image's ``circle_perimeter(_aa)`` peers
(kernel in :mod:`renderer.primitives.circles`); integer centres and radii (rounded)."""
from __future__ import annotations

import numpy as np

from shadebench.renderer.registry import PRIMITIVE, register_method
from shadebench.renderer.primitives import circles as C
from shadebench.renderer.primitives.fragments import per_primitive, round_half_up, run_kernel

CIRCLE = ("primitives", "circle")


def l7_kernel(circles, width, model: str = "circular"):
    """``(kernel, args, capacity)`` of L7 (:func:`circles.l7_circles`) for ``circles``: centres
    and radii rounded to integers, per-circle intensity tables of pixel model ``model``
    (``circular`` or ``conical``); ``width`` unused."""
    centres = np.floor(circles[:, :2] + 0.5).astype(np.int64)
    radii = np.floor(circles[:, 2] + 0.5).astype(np.int64)
    tables, offsets = C.circle_tables(radii, model)
    return C.l7_circles, (centres, radii, tables, offsets), C.capacity_circles(radii)


@register_method("l7-circle", kind=PRIMITIVE, thesis_ids=("L7",), family="circle", needs=CIRCLE,
                 kernel=l7_kernel, speed_labels={"l7-circular": {}, "l7-conical": {"model": "conical"}},
                 description="L7 antialiased midpoint circle, circular or conical model (model=...), integer loop")
def draw_l7(prims, model: str = "circular"):
    """L7: the antialiased fragments of every circle of ``prims`` by the integer midpoint
    loop, circular or conical pixel ``model``."""
    return run_kernel(l7_kernel(prims.circles, prims.width, model))


@register_method("skimage-circle", kind=PRIMITIVE, family="circle", needs=CIRCLE,
                 description="scikit-image draw.circle_perimeter, integer centre and radius")
def draw_skimage_circle(prims):
    """The fragments of scikit-image's ``draw.circle_perimeter`` for every circle of ``prims``,
    centre and radius rounded half up (value 1 per pixel)."""
    from skimage.draw import circle_perimeter
    r = round_half_up

    def one(c):
        rr, cc = circle_perimeter(r(c[1]), r(c[0]), r(c[2]))
        return rr, cc, np.ones(len(rr))
    return per_primitive(prims.circles, one)


@register_method("skimage-circle-aa", kind=PRIMITIVE, family="circle", needs=CIRCLE,
                 description="scikit-image draw.circle_perimeter_aa (Wu's circle), integer centre and radius")
def draw_skimage_circle_aa(prims):
    """The fragments of scikit-image's ``draw.circle_perimeter_aa`` (antialiased) for every
    circle of ``prims``, centre and radius rounded half up."""
    from skimage.draw import circle_perimeter_aa
    r = round_half_up
    return per_primitive(prims.circles, lambda c: circle_perimeter_aa(r(c[1]), r(c[0]), r(c[2])))
