"""C-G1: with linear interpolation along the edges and then along the spans, the intensity
increment along every scanline of a triangle is one constant (set-up, not per span).

Measured on the corpus: vertex intensities ``I_i`` by the model; for every span, the
textbook edge walk interpolates ``I`` along the two crossed edges at the row's centre line
(``I_e = I_a + (y - y_a)/(y_b - y_a) (I_b - I_a)``) and divides the difference by the span's
width; this is compared with the per-triangle constant ``dI/dx = sum_i A_i I_i`` of the
screen-space barycentric planes. The deviation is relative to the triangle's largest vertex
intensity.
"""
from __future__ import annotations

import numpy as np

from shadebench.evaluation.claims.headline import headline
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import Part, Reading, at_most

G1 = Reading(parts=(Part("constant", at_most("1e-9", "one constant per triangle (rounding only)"),
                         venue="max |dI_span - dI_triangle| / max I_vertex over every span of the corpus,"
                               " screen-linear interpolation, float64", unit="of max I"),))


def span_increment_deviation(prep) -> tuple[float, int]:
    """(max relative deviation of edge-walked span increments from the triangle constant,
    number of spans checked) for one prepared scene."""
    from shadebench.renderer.shading.numpy_model import shade_numpy
    r = prep.raster
    T = len(r.positions)
    if T == 0:
        return 0.0, 0
    vert = shade_numpy(r.positions.reshape(-1, 3), r.normals.reshape(-1, 3),
                       np.repeat(r.material, 3), prep.scene).reshape(T, 3, 3)
    tri = np.repeat(np.arange(T), np.diff(r.span_start))
    yc = r.span_y + 0.5
    order = np.lexsort((r.sx, r.sy), axis=-1)  # per triangle, vertices by (y, x)
    sx = np.take_along_axis(r.sx, order, 1)[tri]
    sy = np.take_along_axis(r.sy, order, 1)[tri]
    I = np.take_along_axis(vert, order[..., None], 1)[tri]

    def along(a, b):
        u = ((yc - sy[:, a]) / (sy[:, b] - sy[:, a]))[:, None]
        return (sx[:, a] + u[:, 0] * (sx[:, b] - sx[:, a]), I[:, a] + u * (I[:, b] - I[:, a]))

    with np.errstate(divide="ignore", invalid="ignore"):
        x_long, i_long = along(0, 2)
        upper = yc < sy[:, 1]
        x_up, i_up = along(0, 1)
        x_lo, i_lo = along(1, 2)
    x_short = np.where(upper, x_up, x_lo)
    i_short = np.where(upper[:, None], i_up, i_lo)
    width = x_short - x_long
    ok = np.abs(width) >= 1.0  # spans at least a pixel wide
    inc_span = (i_short - i_long)[ok] / width[ok, None]
    inc_tri = np.einsum("ti,tic->tc", r.planes[:, :, 0], vert)[tri[ok]]
    scale = np.maximum(vert.max(axis=(1, 2)), 1e-12)[tri[ok]]
    dev = np.abs(inc_span - inc_tri).max(axis=1) / scale
    return (float(dev.max()) if dev.size else 0.0), int(ok.sum())


@register_claim("C-G1", chapter=3, thesis="the intensity increment along every scanline of a triangle is"
                " the same constant (computed once per triangle)",
                description="Gouraud shading: constant per-triangle span increments", reading=G1)
def measure_g1(quick: bool = True, log=print) -> ClaimResult:
    """C-G1: the largest deviation of the edge-walked (screen-linear) span intensity increments from the
    triangle's constant ``dI/dx``, over the spans of every corpus scene; holds at rounding level."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.runner.frames import prepare
    worst, spans = 0.0, 0
    for name in scene_names():
        dev, n = span_increment_deviation(prepare(get_scene(name, quick)))
        worst, spans = float(np.maximum(worst, dev)), spans + n  # NaN stays NaN
    verdict = G1.part("constant").rule.decide(worst)
    res = ClaimResult(parts={"constant": verdict},
        measured=worst, spread=None, unit="max |dI_span - dI_triangle| / max I_vertex per pixel",
        definition=f"screen-linear interpolation; {spans} spans of the corpus"
                   f" ({'128x128' if quick else '512x512'}); float64; holds if <= 1e-9"
                   " (rounding)",
        verdict=verdict,
        detail="With perspective-correct interpolation the constants are the increments of"
               " I/w and 1/w, not of I (the gouraud kernel uses those).")
    return headline(res, what="max deviation of a span's increment from the triangle's constant",
                    value=worst, unit="of max I", thesis="one constant per triangle (deviation 0)",
                    note=f"{spans} spans checked (screen-linear interpolation)")
