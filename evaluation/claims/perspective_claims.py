"""Chapter 4 claims: C-P1 (closed form of the screen-linear intensity error), C-P4 (cross-ratio
texturing: half of Heckbert's divisions, 20 % faster), C-P5 (constant-depth lines remove
``P - U`` divisions). Counts from the counting kernels, times from the measurement engine
(:func:`evaluation.analysis.texture_costs.texturing_benchmark`)."""
from __future__ import annotations

import functools

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (SUM, Part, Reading, at_most, productivity, weakest)
from shadebench.renderer.texture import perspective_math as pm

MU_GRID = np.geomspace(1 / 50, 50, 81)


P1 = Reading(parts=(Part("closed form", at_most("1e-8", "a closed form in mu"),
                         venue="max |derived closed form - dense numerical max| over 81 mu in [1/50, 50]",
                         unit="per unit (I_B - I_A)"),),
             context="the printed form against the numerical max")


@register_claim("C-P1", chapter=4, thesis="max difference between screen-linear and perspective-correct"
                " intensity along a span: (I_B - I_A) sqrt(mu)(sqrt(mu) - 1)^2/(sqrt(mu) - 1),"
                " mu = z_B/z_A", description="P1: closed form of the linear-interpolation error", reading=P1)
def claim_p1(quick=True, log=print) -> ClaimResult:
    """C-P1: the derived and the printed closed forms of the max difference between screen-linear and
    perspective-correct intensity, each against a dense numerical maximum over a grid of ``mu``."""
    derived = pm.p1_max_difference(MU_GRID)
    numeric = np.array([pm.p1_numerical_max(m)[0] for m in MU_GRID])
    printed = pm.p1_printed(MU_GRID)
    ok = np.abs(MU_GRID - 1) > 1e-9
    err_derived = float(np.max(np.abs(derived - numeric)))
    err_printed = float(np.nanmax(np.abs(printed[ok] - numeric[ok])))
    at20 = float(pm.p1_max_difference(20.0))
    same_form = float(np.max(np.abs((np.sqrt(MU_GRID[ok]) - 1) ** 2 / (MU_GRID[ok] - 1) - derived[ok])))
    verdict = P1.part("closed form").rule.decide(err_derived)
    res = ClaimResult(parts={"closed form": verdict},
        measured={"derived_vs_numeric_max_abs": err_derived,
                  "printed_vs_numeric_max_abs": err_printed,
                  "max_difference_at_mu_20": at20,
                  "derived_equals_(sqrt_mu-1)^2/(mu-1)_max_abs": same_form},
        spread=None, unit="|closed form - dense numerical max| per unit (I_B - I_A)",
        definition=f"max over u in [0, 1] of u - s(u), s = u/(mu - u(mu - 1)), on 200 001"
                   f" samples, for {len(MU_GRID)} mu in [1/50, 50]; derived closed form"
                   " (sqrt(mu) - 1)/(sqrt(mu) + 1) at u* = sqrt(mu)/(sqrt(mu) + 1)",
        verdict=verdict,
        detail="A closed form in mu exists and is derived here. How the printed form is garbled:"
               " the derived (sqrt(mu) - 1)/(sqrt(mu) + 1) equals (sqrt(mu) - 1)^2/(mu - 1)"
               f" (checked on the grid to {same_form:.1e}); the printed"
               " sqrt(mu)(sqrt(mu) - 1)^2/(sqrt(mu) - 1) has sqrt(mu) - 1 where mu - 1 belongs"
               " in the denominator and a spurious factor sqrt(mu) (the numerator of the"
               " maximiser u* = sqrt(mu)/(sqrt(mu) + 1)). As printed it reduces to"
               " sqrt(mu)(sqrt(mu) - 1), which exceeds the whole intensity range for mu > 2.62.",
    )
    return headline(res, what="derived closed form (sqrt mu - 1)/(sqrt mu + 1) vs the dense"
                    " numerical max: max abs difference", value=err_derived, unit="",
                    thesis="a closed form in mu (printed form garbled)",
                    note="printed = the derived (sqrt mu - 1)^2/(mu - 1) with mu - 1 misprinted as"
                         " sqrt mu - 1 and a stray factor sqrt mu")


@functools.lru_cache(maxsize=4)
def _counts(quick):
    from shadebench.evaluation.analysis.texture_costs import operation_table
    return operation_table(quick)


@functools.lru_cache(maxsize=4)
def _times(quick):
    from shadebench.evaluation.analysis.texture_costs import texturing_benchmark
    # C-P4's deciding figure: timed until its interval clears T and 1 (READINGS.md R3)
    speed = float(P4.part("speed").rule.threshold)
    return texturing_benchmark(quick, deciding=(("tex-heckbert", "tex-cross-ratio", "texturing", "sum", speed),),
                               read=READ_PAIRS)


def counts(quick=True):
    """The texture methods' counted operations per textured scene
    (:func:`evaluation.analysis.texture_costs.operation_table`), cached per ``quick``."""
    return _counts(bool(quick))


def times(quick=True):
    """The texture methods' timings per scene and venue, one run of the measurement engine
    (:func:`evaluation.analysis.texture_costs.texturing_benchmark`), cached per ``quick``."""
    return _times(bool(quick))


TEXTURED = ("checker-plane", "textured-cube", "textured-sphere")
# the ratios t(baseline) / t(method) the chapter-4 claims read, per scene, and their venues
# (evaluation.analysis.texture_costs.VENUES): timed until each is known to its precision
READ_PAIRS = (("tex-heckbert", "tex-cross-ratio", ("uv", "texturing", "render")),  # C-P4
              ("tex-perspective", "tex-cross-ratio", ("texturing",)),             # C-P4's context
              ("tex-perspective", "tex-constant-z", ("uv", "texturing", "render")))  # C-P5's context
P4 = Reading(parts=(Part("divisions", at_most("0.5", "half the divisions of Heckbert's method (per pixel)"),
                         venue="per-pixel divisions counted by the counting kernels, cross-ratio / Heckbert",
                         unit="ratio", baseline="Heckbert", scenes=TEXTURED, aggregate=SUM),
                    Part("speed", productivity("20", "an average triangle textured 20 % faster (на 20 %)"),
                         venue="texturing pass (texture coordinates and texel fetch) of the average triangle,"
                               " float64, one thread", unit="speed ratio", baseline="Heckbert",
                         scenes=TEXTURED, aggregate=SUM)),
             context="the uv pass alone, the lit render, per scene, the reciprocal-then-multiply form")


@register_claim("C-P4", chapter=4, thesis="cross-ratio texturing halves the divisions of Heckbert's method"
                " and textures an average triangle 20% faster",
                description="P4: cross-ratio recurrences vs Heckbert's incremental rational form", reading=P4)
def claim_p4(quick=True, log=print) -> ClaimResult:
    """C-P4: cross-ratio texturing against Heckbert's method: (i) the counted per-pixel divisions on
    the textured scenes, halved by construction; (ii) the texturing-pass time ratio of the average
    triangle (times summed over the textured scenes); both parts must hold."""
    from shadebench.evaluation.analysis.texture_costs import time_ratio
    c = counts(quick)
    t = times(quick)
    assert tuple(sorted(c.scene.unique())) == tuple(sorted(TEXTURED)), "the textured scenes changed: update C-P4"
    div = c.groupby("method").div_total.sum()
    inner = c.groupby("method").div_pixel_total.sum()
    pix = c.groupby("method").pixels.sum()
    div_ratio = float(div["tex-cross-ratio"] / div["tex-heckbert"])
    inner_ratio = float(inner["tex-cross-ratio"] / inner["tex-heckbert"])

    def summed(slow, fast, venue):  # the average triangle: each round's times summed over the scenes
        r, interval, _ = time_ratio(t, slow, fast, venue, aggregate="sum")
        return r, interval
    tex, tex_sp = summed("tex-heckbert", "tex-cross-ratio", "texturing")
    ren, ren_sp = summed("tex-heckbert", "tex-cross-ratio", "render")
    uv, uv_sp = summed("tex-heckbert", "tex-cross-ratio", "uv")
    _, _, tex_each = time_ratio(t, "tex-heckbert", "tex-cross-ratio", "texturing")
    vs_persp, _ = summed("tex-perspective", "tex-cross-ratio", "texturing")
    parts = {"divisions": P4.part("divisions").rule.decide(inner_ratio),
             "speed": P4.part("speed").rule.decide(tex, tex_sp)}
    verdict = weakest(*parts.values())
    context = (f"uv pass {uv:.3f}x (95 % {uv_sp[0]:.3f}-{uv_sp[1]:.3f})", f"lit render {ren:.3f}x",
               "per scene (texturing): " + ", ".join(f"{v:.3f}x" for v in tex_each),
               f"all divisions (pixel, span, triangle): {div_ratio:.3f} of Heckbert's",
               f"against the reciprocal-then-multiply form (tex-perspective): {vs_persp:.2f}x",
               f"timing: {t.attrs.get('timing', 'not recorded')}")
    res = ClaimResult(
        measured={"per_pixel_division_ratio": inner_ratio, "division_ratio_cross_ratio_over_heckbert": div_ratio,
                  "divisions_per_pixel": {m: float(div[m] / pix[m]) for m in
                                          ("tex-heckbert", "tex-cross-ratio", "tex-perspective")},
                  "speedup_uv_pass": uv, "speedup_texturing": tex, "speedup_render": ren,
                  "speedup_texturing_per_scene": tex_each,
                  "perspective_over_cross_ratio_texturing": vs_persp},
        spread={"speedup_uv_pass_interval_95": uv_sp, "speedup_texturing_interval_95": tex_sp,
                "speedup_render_interval_95": ren_sp},
        unit="counted division ratio; time ratio heckbert / cross-ratio (times summed over the scenes)",
        definition="(i) per-pixel divisions counted by the counting kernels on the textured scenes"
                   f" ({'128' if quick else '512'} px): Heckbert's form divides twice a pixel (U/W, V/W), P4 once:"
                   " halved by construction; (ii) time: the measurement engine (the report's fresh timing"
                   " processes, rounds in random order, until the deciding ratio clears T and 1 and every read"
                   " ratio is known to +-3 %, or the budget is spent), the ratio of the times summed over"
                   " checker-plane, textured-cube, textured-sphere in each round (the average triangle;"
                   " per process the median of the rounds' log ratios, a Student-t interval over the"
                   " processes at the engine's look level); venues: 'uv' = the texture-coordinate"
                   " pass alone, 'texturing' = that pass and the texel fetch (deciding), 'render' = the lit"
                   " shading pass (context); both parts must hold",
        verdict=verdict, parts=parts,
        detail=f"divisions {parts['divisions']} (per pixel {inner_ratio:.3f} of Heckbert's), speed {parts['speed']};"
               " context: " + "; ".join(context))
    return headline(res, what="texturing speed-up over Heckbert's method (average triangle)", value=tex, unit="x",
                    interval=tex_sp, thesis="20 % faster, with 1/2 the divisions",
                    note=f"per-pixel divisions {sig3(inner_ratio)} of Heckbert's (by construction); uv pass {sig3(uv)}x,"
                         f" lit render {sig3(ren)}x", context=context)


P5 = Reading(parts=(Part("per-pixel divisions", at_most("0", "no division per pixel"),
                         venue="divisions counted in the pixel loop of the artefact-free variant (tex-constant-z)",
                         unit="divisions", baseline="exact per-pixel division (tex-perspective)",
                         scenes=TEXTURED, aggregate=SUM),
                    Part("per-line divisions", at_most("0", "one division per line of constant depth"),
                         venue="|divisions in the line loop - lines of constant depth| of the same variant"
                               " (the per-triangle set-up is neither per pixel nor per line: context)",
                         unit="divisions", scenes=TEXTURED, aggregate=SUM)),
             context="the time against the exact per-pixel method; holes and doubled pixels with and without"
                     " the fix; the removed fraction of P - U", by_construction=True)


@register_claim("C-P5", chapter=4, thesis="rasterising along lines of constant depth removes P - U divisions"
                " for a triangle of P pixels and U lines",
                description="P5: non-orthogonal rasterisation along lines of constant depth", reading=P5)
def claim_p5(quick=True, log=print) -> ClaimResult:
    """C-P5: the divisions of rasterising along lines of constant depth (the artefact-free variant):
    none in the pixel loop and one per line of constant depth, so P - U of the exact per-pixel
    method's P divisions are removed; arithmetic, true by construction (R5); the time is context."""
    from shadebench.evaluation.analysis.texture_costs import time_ratio
    c = counts(quick).set_index(["scene", "method"])
    t = times(quick)
    per = {}
    for scene in c.index.get_level_values(0).unique():
        p = c.loc[(scene, "tex-perspective")]
        z = c.loc[(scene, "tex-constant-z")]
        n = c.loc[(scene, "tex-constant-z[fixed=False]")]
        removed = int(p.div_total - z.div_total)
        lines = int(z.lines)  # the method's U: its lines of constant depth
        per[scene] = {"P": int(p.pixels), "U_lines": lines, "U_spans": int(p.spans),
                      "removed": removed, "P_minus_U": int(p.pixels - lines),
                      "fraction_of_P_minus_U": removed / max(int(p.pixels - lines), 1),
                      "pixel_loop_divisions": int(z.div_pixel_total),
                      "line_divisions": int(z.div_span_total), "set_up_divisions": int(z.div_triangle_total),
                      "holes_fixed": int(z.holes), "doubles_fixed": int(z.doubles),
                      "holes_unfixed": int(n.holes), "doubles_unfixed": int(n.doubles)}
    in_pixels = sum(v["pixel_loop_divisions"] for v in per.values())
    off_lines = sum(abs(v["line_divisions"] - v["U_lines"]) for v in per.values())
    set_up = sum(v["set_up_divisions"] for v in per.values())
    tris = sum(int(c.loc[(s, "tex-constant-z")].triangles) for s in per)
    parts = {"per-pixel divisions": P5.part("per-pixel divisions").rule.decide(in_pixels),
             "per-line divisions": P5.part("per-line divisions").rule.decide(off_lines)}
    verdict = weakest(*parts.values())
    frac = float(np.median([v["fraction_of_P_minus_U"] for v in per.values()]))
    sp, sp_iqr, sp_each = time_ratio(t, "tex-perspective", "tex-constant-z", "texturing")
    ren, ren_iqr, _ = time_ratio(t, "tex-perspective", "tex-constant-z", "render")
    uv, uv_iqr, _ = time_ratio(t, "tex-perspective", "tex-constant-z", "uv")
    holes = sum(v["holes_fixed"] for v in per.values())
    doubles = sum(v["doubles_fixed"] for v in per.values())
    context = (f"time against the exact per-pixel method: texturing {sp:.3f}x, uv pass {uv:.3f}x, render {ren:.3f}x",
               f"with the fix {holes} holes and {doubles} doubled pixels (without:"
               f" {sum(v['holes_unfixed'] for v in per.values())} and {sum(v['doubles_unfixed'] for v in per.values())})",
               f"median removed fraction of P - U {frac:.5f}",
               f"per-triangle set-up: {set_up} divisions for {tris} triangles")
    res = ClaimResult(
        measured={"per_scene": per, "pixel_loop_divisions": in_pixels,
                  "outside_loop_minus_lines": off_lines, "removed_over_P_minus_U": frac,
                  "speedup_uv_pass": uv, "speedup_texturing": sp,
                  "speedup_texturing_per_scene": sp_each, "speedup_render": ren},
        spread={"speedup_uv_pass_interval_95": uv_iqr, "speedup_texturing_interval_95": sp_iqr,
                "speedup_render_interval_95": ren_iqr},
        unit="divisions counted; time ratio perspective / constant-z",
        definition="P = pixels of the spans, U = the method's lines of constant depth (its lines replace"
                   " the spans: one division each); divisions counted by the counting kernels (exact"
                   " per-pixel method: one per pixel; constant-z: one per line of constant depth that meets"
                   " the triangle, lines phased alike and walked over the bounding rectangle: the fix);"
                   " holds (by construction) if the pixel loop divides nowhere and the line loop exactly"
                   " once per line; the per-triangle set-up and the time are context",
        verdict=verdict, parts=parts,
        detail="context: " + "; ".join(context) + ". The fixed walk over the bounding rectangle pays"
               " additions for pixels outside the triangle, and the texture is sampled on the line, up"
               " to half a pixel from the pixel centre (its NMSE is in the report).")
    return headline(res, what="divisions in the pixel loop", value=in_pixels, unit="",
                    thesis="P - U removed (0 per pixel, 1 per line)", by_construction=True,
                    note=f"{off_lines} divisions off one per line; " + "; ".join(context), context=context)
