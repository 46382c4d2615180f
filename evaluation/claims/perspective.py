"""Chapter 4 claims: C-P1 (closed form of the screen-linear intensity error), C-P4 (cross-ratio
texturing: half of Heckbert's divisions, 20 % faster), C-P5 (constant-depth lines remove
``P - U`` divisions). Counts from the counting kernels, times from interleaved repeats
(:mod:`evaluation.analysis.texture`)."""
from __future__ import annotations

import functools

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import FAILS, HOLDS, Rule, at_least, both, combine, half_unit, reading, rule_records
from shadebench.renderer.texture import perspective_math as pm

MU_GRID = np.geomspace(1 / 50, 50, 81)


@register_claim("C-P1", chapter=4, thesis="max difference between screen-linear and perspective-correct"
                " intensity along a span: (I_B - I_A) sqrt(mu)(sqrt(mu) - 1)^2/(sqrt(mu) - 1),"
                " mu = z_B/z_A", description="P1: closed form of the linear-interpolation error")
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
    verdict = "holds" if err_derived <= 1e-8 else "fails"
    res = ClaimResult(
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
    from shadebench.evaluation.analysis.texture import operation_table
    return operation_table(quick)


@functools.lru_cache(maxsize=4)
def _times(quick):
    from shadebench.evaluation.analysis.texture import texturing_benchmark
    return texturing_benchmark(quick, repeats=7 if quick else 11)


def counts(quick=True):
    """The texture methods' counted operations per textured scene
    (:func:`evaluation.analysis.texture.operation_table`), cached per ``quick``."""
    return _counts(bool(quick))


def times(quick=True):
    """The texture methods' interleaved timings per scene and venue
    (:func:`evaluation.analysis.texture.texturing_benchmark`), cached per ``quick``."""
    return _times(bool(quick))


@register_claim("C-P4", chapter=4, thesis="cross-ratio texturing halves the divisions of Heckbert's method"
                " and textures an average triangle 20% faster",
                description="P4: cross-ratio recurrences vs Heckbert's incremental rational form")
def claim_p4(quick=True, log=print) -> ClaimResult:
    """C-P4: cross-ratio texturing against Heckbert's method: the counted divisions on the textured
    scenes and the texturing-venue time ratio from interleaved repeats; both parts must hold."""
    from shadebench.evaluation.analysis.texture import time_ratio
    c = counts(quick)
    t = times(quick)
    div = c.groupby("method").div_total.sum()
    pix = c.groupby("method").pixels.sum()
    div_ratio = float(div["tex-cross-ratio"] / div["tex-heckbert"])
    tex, tex_sp, tex_each = time_ratio(t, "tex-heckbert", "tex-cross-ratio", "texturing")
    ren, ren_sp, _ = time_ratio(t, "tex-heckbert", "tex-cross-ratio", "render")
    uv, uv_sp, _ = time_ratio(t, "tex-heckbert", "tex-cross-ratio", "uv")
    vs_persp, _, _ = time_ratio(t, "tex-perspective", "tex-cross-ratio", "texturing")
    # "1/2 the divisions": at most a half, read at its printed precision (0.5 + 0.05)
    half_rule = Rule("at_most", 0.5, "1/2 the divisions", 0.5 + half_unit("0.5"))
    fast_rule = at_least("1.2", "1.2 times faster")
    verdict = both(reading(div_ratio, half_rule), reading(tex, fast_rule, tex_sp))  # both parts
    res = ClaimResult(
        measured={"division_ratio_cross_ratio_over_heckbert": div_ratio,
                  "divisions_per_pixel": {m: float(div[m] / pix[m]) for m in
                                          ("tex-heckbert", "tex-cross-ratio", "tex-perspective")},
                  "speedup_uv_pass": uv, "speedup_texturing": tex, "speedup_render": ren,
                  "speedup_texturing_per_scene": tex_each,
                  "perspective_over_cross_ratio_texturing": vs_persp},
        spread={"speedup_uv_pass_interval_95": uv_sp, "speedup_texturing_interval_95": tex_sp,
                "speedup_render_interval_95": ren_sp},
        unit="counted divisions ratio; time ratio heckbert / cross-ratio",
        definition="divisions counted by the counting kernels on the textured scenes"
                   f" ({'128' if quick else '512'} px; per pixel, per span, per triangle);"
                   " time: median of interleaved rotated rounds per scene (95 % interval: bootstrap of the rounds), median over"
                   " checker-plane, textured-cube, textured-sphere; venues: 'uv' = the"
                   " method's texture-coordinate pass alone, 'texturing' = that pass and the"
                   " texel fetch (the headline), 'render' = the lit shading pass. Half the divisions:"
                   f" {half_rule.describe()} (1/2 at its printed precision; fewer is better still);"
                   f" faster: {fast_rule.describe()}, falls short if below"
                   " with its 95 % interval above 1; both parts must hold",
        verdict=verdict, rules=rule_records(half_rule, fast_rule),
        detail=f"Heckbert's form as the thesis counts it divides twice per pixel (U/W, V/W);"
               f" P4 once per pixel plus two per span (the end points' exact uv). Against the"
               f" reciprocal-then-multiply form (tex-perspective, one division per pixel) P4"
               f" saves nothing: time ratio perspective/cross-ratio {vs_persp:.2f}.",
    )
    return headline(res, what="texturing speed-up over Heckbert's method", value=tex, unit="x",
                    interval=tex_sp, thesis="1.2x, with 1/2 the divisions",
                    note=f"divisions {sig3(div_ratio)} of Heckbert's; uv pass {sig3(uv)}x,"
                         f" lit render {sig3(ren)}x")


@register_claim("C-P5", chapter=4, thesis="rasterising along lines of constant depth removes P - U divisions"
                " for a triangle of P pixels and U lines",
                description="P5: non-orthogonal rasterisation along lines of constant depth")
def claim_p5(quick=True, log=print) -> ClaimResult:
    """C-P5: the divisions that rasterising along lines of constant depth removes against the exact
    per-pixel method, as a fraction of ``P - U`` per textured scene, with no holes or doubled pixels
    (the times are a separate finding)."""
    from shadebench.evaluation.analysis.texture import time_ratio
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
                      "fraction_of_P_minus_spans": removed / max(int(p.pixels - p.spans), 1),
                      "holes_fixed": int(z.holes), "doubles_fixed": int(z.doubles),
                      "holes_unfixed": int(n.holes), "doubles_unfixed": int(n.doubles)}
    frac = float(np.median([v["fraction_of_P_minus_U"] for v in per.values()]))
    sp, sp_iqr, sp_each = time_ratio(t, "tex-perspective", "tex-constant-z", "texturing")
    ren, ren_iqr, _ = time_ratio(t, "tex-perspective", "tex-constant-z", "render")
    uv, uv_iqr, _ = time_ratio(t, "tex-perspective", "tex-constant-z", "uv")
    # "all" read two ways: every one of P - U (strict), or 1.00 at three significant digits
    every = Rule("at_least", 1.0, "all P - U removed (every one)", 1.0)
    rounded = Rule("at_least", 1.0, "all P - U removed (1.00 to three digits)", 1.0 - half_unit("1.00"))
    clean = all(v["holes_fixed"] == 0 and v["doubles_fixed"] == 0 for v in per.values())
    # the thesis states no time condition: the time is a separate finding, not the verdict
    verdict = both(combine({"every": reading(frac, every), "rounded": reading(frac, rounded)}),
                   HOLDS if clean else FAILS)
    res = ClaimResult(
        measured={"per_scene": per, "removed_over_P_minus_U": frac,
                  "speedup_uv_pass": uv, "speedup_texturing": sp,
                  "speedup_texturing_per_scene": sp_each, "speedup_render": ren},
        spread={"speedup_uv_pass_interval_95": uv_iqr, "speedup_texturing_interval_95": sp_iqr,
                "speedup_render_interval_95": ren_iqr},
        unit="removed divisions / (P - U); time ratio perspective / constant-z",
        definition="P = pixels of the spans, U = the method's lines of constant depth (its"
                   " lines replace the spans: one division each); divisions counted by the counting"
                   " kernels (exact per-pixel method: one per pixel; constant-z: one per"
                   " line of constant depth that meets the triangle, lines phased alike and"
                   " walked over the bounding rectangle: the fix). Two readings of"
                   " 'all': every one of P - U removed (the median fraction over the scenes is 1),"
                   " or 1.00 to three significant digits (>= 0.995); holds under both, holds under"
                   " another reading under the second only; and no holes or doubles; the thesis states no time condition,"
                   " so the times are reported as a separate finding (fraction_of_P_minus_spans:"
                   " the same count against P minus the scanline spans).",
        verdict=verdict, rules=rule_records(every, rounded),
        detail="Without the fix (one line per span with its own phase) the counts of holes and"
               " doubled pixels are in per_scene; the fixed walk over the bounding rectangle"
               " pays additions for pixels outside the triangle, and the texture is sampled"
               " on the line, up to half a pixel from the pixel centre (its NMSE is in the"
               " report).",
    )
    return headline(res, what="fraction of the P - U divisions removed", value=frac, unit="",
                    thesis="all P - U removed",
                    note=f"median fraction {frac:.5f}; with the fix {sum(v['holes_fixed'] for v in per.values())} holes and"
                         f" {sum(v['doubles_fixed'] for v in per.values())} doubled pixels"
                         f" (without: {sum(v['holes_unfixed'] for v in per.values())} and"
                         f" {sum(v['doubles_unfixed'] for v in per.values())}); a separate"
                         f" finding on time: texturing {sig3(sp)}x (uv pass {sig3(uv)}x) against"
                         " the exact per-pixel method")
