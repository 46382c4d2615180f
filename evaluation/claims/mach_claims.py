"""C-MACH (chapter 6): Mach bands are most visible on white, yellow and violet surfaces."""
from __future__ import annotations

import dataclasses
import itertools

from shadebench.evaluation.claims.headline import headline
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import Part, Reading, at_most

THESIS_TOP = ("white", "yellow", "violet")


def _measure(quick, reference):
    from shadebench.evaluation.analysis.mach_bands import SPACES
    from shadebench.evaluation.analysis.mach_table import density_threshold, mach_table, ranking
    classic = ("flat", "gouraud", "phong")
    base = mach_table(quick, methods=classic, reference=reference)
    tops = {}
    for ppd, space in itertools.product((30.0, 60.0, 120.0), SPACES):
        t = base if (ppd, space) == (60.0, "lab") else mach_table(quick, ppd, space, classic, reference)
        tops[f"ppd={ppd:g},{space}"] = ranking(t)[:3]
    match = {k: set(v) == set(THESIS_TOP) for k, v in tops.items()}
    verdict = ("holds" if all(match.values()) else "fails" if not any(match.values()) else "depends")
    phong80 = base[(base.method == "phong") & (base.triangles == 80)].score
    return {"ranking": ranking(base), "top3_by_parameters": tops, "match": match, "verdict": verdict,
            "gouraud_density_below_1_jnd": density_threshold(base),
            "phong_density_below_1_jnd": density_threshold(base, "phong"),
            "phong_ranking": ranking(base, "phong"),
            "phong_80_median_jnd": float(phong80.median()), "phong_80_max_jnd": float(phong80.max())}


MACH = Reading(parts=(Part("top three", at_most("0", "white, yellow and violet are the three most visible"),
                           venue="Gouraud's Mach-band visibility (JND) on the colours scene's 80-triangle spheres"
                                 " against the surface reference, ppd 60, CIELAB: thesis colours missing from the"
                                 " top three", unit="colours", baseline="the surface reference",
                           scenes=("colours",)),),
               context="ppd 30 and 120, the other colour spaces, the local reference, Phong's own bands")


@register_claim("C-MACH", chapter=6, thesis="Mach bands are most visible on white, yellow and violet surfaces,"
                " which therefore deserve denser triangulation",
                description="Mach-band visibility by surface colour (Gouraud, colours scene)", reading=MACH)
def claim_mach(quick=False, log=print):
    """C-MACH: ranks the colours of the ``colours`` scene by Gouraud's Mach-band visibility against the
    surface reference and checks the top three against the thesis's white, yellow and violet, over
    ppd and colour-space variations (the local reference is a stated variant)."""
    from shadebench.evaluation.analysis.mach_bands import SPACES
    new, old = _measure(quick, "surface"), _measure(quick, "local")
    match = new["match"]
    default = match["ppd=60,lab"]
    stable = len({tuple(sorted(v)) for v in new["top3_by_parameters"].values()}) == 1
    changed = new["verdict"] != old["verdict"]
    res = ClaimResult(
        measured={"ranking": new["ranking"], "top3_by_parameters": new["top3_by_parameters"],
                  "gouraud_density_below_1_jnd": new["gouraud_density_below_1_jnd"],
                  "phong_ranking": new["phong_ranking"],
                  "phong_density_below_1_jnd": new["phong_density_below_1_jnd"],
                  "variant_local_reference": {k: old[k] for k in ("ranking", "verdict",
                                                                  "gouraud_density_below_1_jnd",
                                                                  "phong_80_max_jnd")}},
        spread=None, unit="colours by decreasing Mach-band visibility (JND)",
        definition="evaluation/analysis/mach_bands.py: DoG lateral inhibition (sigma_c = 0.04 deg, surround 3x)"
                   " on CIELAB L* of Gouraud minus the *surface* reference (Mitsuba's analytic"
                   " spheres: every method, Phong included, is scored for its own bands),"
                   " edge-centred, 99th percentile per sphere; 80-triangle spheres of linear RGB"
                   " max 0.8; ppd 60 for 512 px; sensitivity over ppd 30/60/120 and colour spaces "
                   + ", ".join(SPACES) + ". Stated variant: the original definition against the"
                   " local reference (same model on the same mesh), in measured"
                   "['variant_local_reference']",
        verdict=MACH.part("top three").rule.decide(3 - len(set(new["ranking"][:3]) & set(THESIS_TOP))),
        detail=("decided at the default parameters (ppd 60, CIELAB, surface reference); the other"
                " parameters and the local reference are context. "
                f"default parameters: top 3 {'match' if default else 'do not match'} the thesis;"
                f" the top 3 {'are the same' if stable else 'change'} across the parameter variations"
                f" ({sum(match.values())}/{len(match)} variations match). Phong's own bands (80"
                f" triangles): median {new['phong_80_median_jnd']:.2f}, max {new['phong_80_max_jnd']:.2f}"
                f" JND against surface (local variant: max {old['phong_80_max_jnd']:.2g}). Against"
                f" the local reference the verdict is {old['verdict']} (ranking"
                f" {', '.join(old['ranking'][:3])}): the verdict "
                f"{'changes' if changed else 'does not change'} with the reference"))
    rank = new["ranking"]
    overlap = len(set(rank[:3]) & set(THESIS_TOP))
    res = dataclasses.replace(res, parts={"top three": res.verdict})
    return headline(res, what=f"top 3 by visibility against the surface reference {', '.join(rank[:3])}:"
                    " thesis colours in it", value=overlap, unit="of 3", thesis=", ".join(THESIS_TOP),
                    note=f"context: {sum(match.values())}/{len(match)} parameter variations give the thesis's top 3;"
                         f" local-reference variant: {old['verdict']}",
                    context=(f"{sum(match.values())}/{len(match)} parameter variations give the thesis's top 3",
                             f"local reference: {old['verdict']} (top 3 {', '.join(old['ranking'][:3])})"))
