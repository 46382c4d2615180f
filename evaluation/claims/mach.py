"""C-MACH (chapter 6): Mach bands are most visible on white, yellow and violet surfaces."""
from __future__ import annotations

import itertools

from shadebench.evaluation.claim_line import headline
from shadebench.evaluation.registry import ClaimResult, register_claim

THESIS_TOP = ("white", "yellow", "violet")


@register_claim("C-MACH", thesis="Mach bands are most visible on white, yellow and violet surfaces,"
                " which therefore deserve denser triangulation",
                description="Mach-band visibility by surface colour (Gouraud, colours scene)")
def claim_mach(quick=False, log=print):
    from shadebench.evaluation.mach import SPACES
    from shadebench.evaluation.mach_table import density_threshold, mach_table, ranking
    base = mach_table(quick, methods=("flat", "gouraud", "phong"))
    rank = ranking(base)
    tops = {}
    for ppd, space in itertools.product((30.0, 60.0, 120.0), SPACES):
        t = base if (ppd, space) == (60.0, "lab") else mach_table(quick, ppd, space, ("flat", "gouraud", "phong"))
        tops[f"ppd={ppd:g},{space}"] = ranking(t)[:3]
    match = {k: set(v) == set(THESIS_TOP) for k, v in tops.items()}
    default = match["ppd=60,lab"]
    verdict = ("holds" if all(match.values()) else "fails" if not any(match.values()) else "depends")
    stable = len({tuple(sorted(v)) for v in tops.values()}) == 1
    res = ClaimResult(
        measured={"ranking": rank, "top3_by_parameters": tops,
                  "gouraud_density_below_1_jnd": density_threshold(base)},
        spread=None, unit="colours by decreasing Mach-band visibility (JND)",
        definition="evaluation/mach.py: DoG lateral inhibition (sigma_c = 0.04 deg, surround 3x)"
                   " on CIELAB L* of Gouraud minus the Mitsuba reference, edge-centred, 99th"
                   " percentile per sphere; 80-triangle spheres of linear RGB max 0.8; ppd 60 for"
                   " 512 px; sensitivity over ppd 30/60/120 and colour spaces " + ", ".join(SPACES),
        verdict=verdict,
        detail=(f"default parameters: top 3 {'match' if default else 'do not match'} the thesis;"
                f" the top 3 {'are the same' if stable else 'change'} across the parameter variations"
                f" ({sum(match.values())}/{len(match)} variations match)"))
    overlap = len(set(rank[:3]) & set(THESIS_TOP))
    return headline(res, what=f"top 3 by visibility {', '.join(rank[:3])}: thesis colours in it",
                    value=overlap, unit="of 3", thesis=", ".join(THESIS_TOP),
                    note=f"{sum(match.values())}/{len(match)} parameter variations give the thesis's top 3")
