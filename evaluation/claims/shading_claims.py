"""Claims of chapters 2-3 about normal computation (V1-V4), accelerated shading (S1-S3),
structure-adaptive shading (SA) and the combination (C-COMB).

Every claim declares its reading (``../shared/READINGS.md``) at registration: the deciding
venue and unit, the baseline, the in-scope scenes (the corpus tags ``medium-detail`` and
``n>=30``, :func:`shadebench.core.corpus.tagged`) and the threshold T. Venues: "vector
computation" claims are decided on the normals alone over the real spans of the in-scope
scenes (:func:`evaluation.benchmarks.specular_speed.normals_benchmark`, the measurement engine);
C-S3b on the diffuse and the specular term alone (:func:`evaluation.benchmarks.terms.term_benchmark`);
shading claims on the renderer's shading pass (:mod:`evaluation.runner.frames`, the records
of results.csv). "Average triangle" and "on average" are the ratio of the times summed over
the in-scope scenes (R6); a timed figure's verdict comes from its 95 % interval (R3).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from shadebench.core.corpus import tagged
from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (BEST, EVERY, FAILS, HOLDS, MEDIAN, SUM, UNDECIDED, Part, Reading,
                                                   Rule, about, at_most, cost_down, productivity, range_of, timed_verdict,
                                                   times, up_to, weakest, with_secondary)

MEDIUM = tagged("medium-detail")  # the thesis's medium-detail test objects
N30 = tagged("n>=30")  # the single objects whose material has n >= 30 (SA, COMB)
VISUAL = 2.5e-4  # the thesis's NMSE for realistic graphics (L436)
VISUAL_RULE = at_most("0.00025", "NMSE <= 0.00025 (visual identity, L436)")
AGG = {SUM: "sum", MEDIAN: "median"}


def _render(methods, scenes, quick):
    from shadebench.core.corpus import get_scene
    from shadebench.renderer.registry import get_method
    from shadebench.evaluation.runner.frames import default_repeats, score
    specs = [s if not isinstance(s, str) else get_scene(s, quick) for s in scenes]
    recs = score([get_method(m) for m in dict.fromkeys(methods)], specs,
                 repeats=default_repeats(quick), log=lambda *_: None, targets=timing_targets())
    return {(r["method"], r["scene"]): r for r in recs}


def timing_targets() -> dict:
    """``{(method, scene): T}``: the shading-pass ratios against ``phong`` that a claim's
    reading decides, each with its "speed" part's T (READINGS.md): the main table times these
    pairs until their interval clears T and 1, every other pair to the table's precision.
    Fixed by the registered readings, before anything is measured."""
    out = {}
    for method, reading, scenes in _SPEED_READINGS():
        t = reading.part("speed" if "speed" in [p.name for p in reading.parts] else reading.parts[0].name).rule.threshold
        for s in scenes:
            out[(method, s)] = float(t)
    return out


def _SPEED_READINGS():
    """(method, reading, in-scope scene names) of the claims that read main-table ratios."""
    sa3 = [f"sphere-med-n{n}" for n in SA3_EXPONENTS]
    return (("s1-quadratic", S1, S1.part("speed").scenes), ("s2-surface", S2, S2.part("speed").scenes),
            ("sa-adaptive", SA2, SA2.part("speed").scenes), ("comb-b7-v4-sa", COMB, COMB.part("speed").scenes),
            ("v4-approx", V4C, V4C.part("speed").scenes),
            ("sa-adaptive", SA3, tuple(sa3)))


FLOOR = "flat"  # walks the spans, tests the id, writes three floats: what no method avoids


def same_kernel_baseline(method: str) -> str | None:
    """The baseline run through ``method``'s own kernel structure (its registration's
    ``same_kernel``: ``v0-span``, phong's arithmetic in the span kernel of the V*, S3, SA and
    COMB methods; S1 and S2 have none: their kernels shade samples, not pixels), or None."""
    from shadebench.renderer.registry import get_method
    return get_method(method).same_kernel


@dataclasses.dataclass
class Speed:
    """One method against a baseline over scenes, every figure from the same timing run of
    each scene (the records of results.csv): per-scene ratios with 95 % intervals, their
    median and the ratio of the summed times (the average triangle) with intervals, the
    venue's ceiling (baseline / floor) and the speed-up above the floor, and NMSE."""
    ratio: dict
    interval: dict
    median: tuple
    summed: tuple
    ceiling: dict
    above_floor: dict
    nmse: dict
    records: tuple  # (result key, timing run) of every record read
    timing: dict = dataclasses.field(default_factory=dict)  # scene -> how its pair was timed

    def figure(self, aggregate: str) -> tuple[float, tuple, str]:
        """(value, 95 % interval, scene or "") of the aggregate the reading names."""
        if aggregate == SUM:
            return self.summed[0], self.summed[1:], ""
        if aggregate == MEDIAN:
            return self.median[0], self.median[1:], ""
        if aggregate == BEST:
            finite = {k: v for k, v in self.ratio.items() if v == v}
            best = max(finite or self.ratio, key=(finite or self.ratio).get)
            return self.ratio[best], self.interval[best], best
        raise ValueError(f"no speed aggregate {aggregate!r}")

    def as_measured(self, digits: int = 3) -> dict:
        r = lambda v: round(float(v), digits)  # noqa: E731
        return {"speedup": {k: r(v) for k, v in self.ratio.items()},
                "interval_95": {k: [r(lo), r(hi)] for k, (lo, hi) in self.interval.items()},
                "median": r(self.median[0]), "median_interval_95": [r(self.median[1]), r(self.median[2])],
                "summed": r(self.summed[0]), "summed_interval_95": [r(self.summed[1]), r(self.summed[2])],
                "ceiling": {k: r(v) for k, v in self.ceiling.items()},
                "ceiling_median": r(np.median(list(self.ceiling.values()))),
                "speedup_above_floor": {k: r(v) for k, v in self.above_floor.items()},
                "nmse": {k: float(f"{v:.3g}") for k, v in self.nmse.items()}}


def measure_speed(method, scenes, quick, baseline="phong", also=()) -> Speed:
    """:class:`Speed` of ``method`` over ``baseline`` on ``scenes`` (with the floor ``flat``
    timed in the same runs). ``also``: other methods the claim reads, scored in the same call
    so that a later call finds them cached and does not time the scenes again."""
    from shadebench.evaluation.runner.records import paired_rounds, speedup
    from shadebench.evaluation.timing.engine import estimate_over, look_level
    recs = _render([baseline, method, FLOOR, *also], scenes, quick)
    names = [s if isinstance(s, str) else s.name for s in scenes]
    ratio, interval, ceiling, above, nmse, groups, timing = {}, {}, {}, {}, {}, [], {}
    for s in names:
        b, m, f = recs[(baseline, s)], recs[(method, s)], recs[(FLOOR, s)]
        ratio[s], lo, hi = speedup(b, m)
        interval[s] = (lo, hi)
        ceiling[s] = speedup(b, f)[0]
        above[s] = (b["time_ms"] - f["time_ms"]) / (m["time_ms"] - f["time_ms"]) \
            if m["time_ms"] > f["time_ms"] else float("nan")  # at or below the floor: undefined
        nmse[s] = m["nmse"]
        groups.append(paired_rounds(b, m))
        timing[s] = timing_words(m)
    keys = tuple((r["key"], r.get("timing_run")) for r in recs.values())
    nan3 = (float("nan"),) * 3
    if groups and all(groups) and len({len(g) for g in groups}) == 1:
        # the scenes' runs have as many processes; a sum pairs round i of every scene
        n = [min(min(len(a), len(b)) for a, b in g) for g in groups]
        same = [[(a[:min(n)], b[:min(n)]) for a, b in g] for g in groups]
        median = estimate_over(groups, "median", look_level()).as_tuple()
        summed = estimate_over(same, "sum", look_level()).as_tuple()
    else:
        median = summed = nan3
    return Speed(ratio, interval, median, summed, ceiling, above, nmse, keys, timing)


def timing_words(rec: dict) -> str:
    """How a record's pair was timed: processes, rounds, why timing stopped, and the
    target (T or the table's precision)."""
    if not rec.get("timing_run"):
        return "not timed"
    t = rec.get("timing_target") or {}
    target = (f"until decided against T = {t['threshold']:.3g}" if "threshold" in t else
              f"to ±{100 * t['precision']:.0f} %" if "precision" in t else "no target")
    return (f"{rec.get('timing_processes', 0)} processes x {rec.get('rounds', 0)} rounds, stopped: "
            f"{rec.get('timing_stopped')} ({target})"
            + (f", {rec.get('timing_dropped')} rounds left out as disturbed" if rec.get("timing_dropped") else ""))


# --- the normals-only venue --------------------------------------------------------------
NORMALS_VENUE = "normals only (no shading) over the real spans of the in-scope scenes, float64, one thread"


def normals_venue(quick=False):
    """The normals venue's one run for every claim that reads it, V2 at the tolerance chosen
    from images (:func:`evaluation.analysis.v2_tolerance.v2_tolerance`; the venue's default
    when none keeps visual identity, and C-V2b then fails without timing), timed until every
    claim's figure (:func:`normals_figures`) is decided or the budget is spent."""
    from shadebench.evaluation.analysis.v2_tolerance import v2_tolerance
    from shadebench.evaluation.benchmarks.specular_speed import V2_TOLERANCE, normals_benchmark, normals_counts
    tol = v2_tolerance(quick)["tolerance"]
    _, normals, vectors = normals_counts(MEDIUM, quick)
    scale = sum(vectors.values()) / sum(normals.values())
    return normals_benchmark(MEDIUM, quick, v2_tolerance=float(tol if tol == tol else V2_TOLERANCE),
                             figures=normals_figures(round(scale, 12)))


def normals_figures(v1_scale: float) -> tuple:
    """The figures the normals claims decide on, from their declared readings: (claim,
    method, baseline, reading, scale) as engine figures over the in-scope scenes, float64."""
    from shadebench.evaluation.timing.engine import Figure
    wanted = (("C-V1c", "V1 quadratic fit", "V0", V1C, v1_scale), ("C-V2b", "V2", "V0", V2B, 1.0),
              ("C-V3a", "V3 forward diff.", "V0", V3A, 1.0), ("C-V3b", "V3 direct", "V0", V3B, 1.0),
              ("C-V4b", "V4 cos approx", "V4 recurrence", V4B, 1.0),
              ("C-V4b secondary", "V4 cos approx", "V0", V4B, 1.0))
    out = []
    for name, method, base, reading, scale in wanted:
        part = reading.part("speed")
        out.append(Figure(name, tuple(((base, "float64", s), (method, "float64", s)) for s in part.scenes),
                          AGG[part.aggregate], part.rule.threshold, scale))
    return tuple(out)


def _normals_ratio(nb, label, base="V0", dtype="float64", aggregate=SUM, scenes=None):
    """time(base) / time(label) over the in-scope scenes of the normals benchmark ``nb``: the
    measurement engine's estimator over its processes (:func:`evaluation.timing.engine.estimate_over`)."""
    from shadebench.evaluation.timing.engine import estimate_over, look_level
    groups = []
    for s in scenes or tuple(nb.attrs["scenes"]):
        sel = nb[(nb.dtype == dtype) & (nb.scene == s)].set_index("method")
        if base not in sel.index or label not in sel.index:
            continue
        groups.append(list(zip(sel.runs_s[base], sel.runs_s[label])))
    return estimate_over(groups, AGG[aggregate], look_level()).as_tuple() if groups else (float("nan"),) * 3


def _normals_claim(label, reading: Reading, base="V0", quick=False, per_vector=False):
    """``label`` against ``base`` in the normals-only venue, decided by the reading's "speed"
    part (its aggregate over the in-scope scenes, float64); float32 and per-scene ratios are
    context."""
    from shadebench.evaluation.benchmarks.specular_speed import FLOOR as NFLOOR
    nb = normals_venue(quick)
    part = reading.part("speed")
    rule = part.rule
    r, lo, hi = _normals_ratio(nb, label, base, aggregate=part.aggregate)
    scale = 1.0
    if per_vector:  # time per computed vector: V1 computes more vectors than a span has pixels
        normals = sum(nb.attrs["normals"][s] for s in nb.attrs["scenes"])
        vectors = sum(nb.attrs["v1_vectors"][s] for s in nb.attrs["scenes"])
        scale = vectors / normals
    r, lo, hi = r * scale, lo * scale, hi * scale
    verdict = rule.decide(r, (lo, hi))
    ceiling = _normals_ratio(nb, NFLOOR, base, aggregate=part.aggregate)[0]
    first = nb.attrs["scenes"][0]
    per_scene = {s: _normals_ratio(nb, label, base, scenes=(s,))[0] * scale for s in nb.attrs["scenes"]}
    f32 = _normals_ratio(nb, label, base, dtype="float32", scenes=(first,))
    context = (tuple(f"{s}: {sig3(v)}×" for s, v in per_scene.items())
               + (f"float32 ({first}): {sig3(f32[0] * scale)}× (95 % {sig3(f32[1] * scale)}-{sig3(f32[2] * scale)})",))
    unreachable = rule.threshold > ceiling * scale
    measured = {"speedup": round(r, 3), "interval_95": [round(lo, 3), round(hi, 3)],
                "per_scene": {k: round(v, 3) for k, v in per_scene.items()},
                "float32_first_scene": round(f32[0] * scale, 3), "ceiling": round(ceiling * scale, 3)}
    if per_vector:
        measured["vectors_per_pixel_v1"] = round(scale, 3)
        measured["per_pixel"] = round(r / scale, 3)
    res = ClaimResult(
        measured=measured, spread={"interval_95": [round(lo, 3), round(hi, 3)]},
        unit=f"time({base}) / time({label})" + (" per computed vector" if per_vector else ""),
        definition=f"{NORMALS_VENUE}: scenes {', '.join(nb.attrs['scenes'])}; {nb.attrs.get('timing', '')};"
                   " estimate: the mean over the processes of each process's median per-round log ratio,"
                   " its 95 % interval a Student-t interval over the processes, valid under the engine's"
                   " looks; the venue's floor (the span walk and one store"
                   f" per normal) gives the ceiling {ceiling * scale:.2f}x"
                   + ("" if nb.attrs.get("converged") else
                      " (timing stopped before every figure was decided: the intervals are as wide"
                      " as measured)"),
        verdict=verdict, parts={"speed": verdict},
        detail=f"speed {verdict} ({rule.describe()}); timing: {nb.attrs.get('timing', 'not recorded')}; context: "
               + "; ".join(context)
               + (f"; the thesis's figure is above this venue's ceiling {ceiling * scale:.2f}x" if unreachable else ""))
    return headline(res, what=f"speed-up of {label} over {base} (normals only, {AGG[part.aggregate]} over"
                              f" {len(nb.attrs['scenes'])} scenes" + (", per computed vector" if per_vector else "") + ")",
                    value=r, unit="x", interval=(lo, hi), thesis=rule.words,
                    verdict_words=(f"unreachable in this venue (ceiling {sig3(ceiling * scale)}×)")
                    if unreachable and verdict != HOLDS else None,
                    note=f"ceiling {sig3(ceiling * scale)}×; " + "; ".join(context), context=context)


def _fit_error(fit, z_lo, z_hi):
    z = np.linspace(z_lo, z_hi, 100001)
    exact = 1 / np.sqrt(2 + z)
    approx = -0.07 * z + 0.64 if fit == 1 else (0.014 * z - 0.119) * z + 0.681
    return float(np.abs(approx / exact - 1).max())




def _fit_reading(printed: str) -> Reading:
    return Reading(parts=(Part("error", at_most(printed, f"max relative error {printed} %"),
                               venue="max relative error of the fit against 1/sqrt(2 + z) for z in [sqrt 2, 2]"
                                     " (psi <= pi/2, the span angles the thesis's V methods assume), 100 001 points",
                               unit="%"),),
                   context="z in [0, 2] (psi <= pi)")


V1A, V1B = _fit_reading("0.12"), _fit_reading("0.004")


@register_claim("C-V1a", chapter=3, thesis="V1: 1/sqrt(2+z) ~ -0.07 z + 0.64, max relative error 0.12 %",
                description="linear Chebyshev fit of the dichotomy's normalising factor", reading=V1A)
def claim_v1a(quick=False, log=print):
    """C-V1a: max relative error of the linear Chebyshev fit of V1's normalising factor
    ``1/sqrt(2 + z)`` against the exact factor for ``z`` in ``[sqrt 2, 2]``."""
    return _fit_claim(1, V1A)


@register_claim("C-V1b", chapter=3, thesis="V1: 1/sqrt(2+z) ~ 0.014 z^2 - 0.119 z + 0.681, max relative error 0.004 %",
                description="quadratic Chebyshev fit of the dichotomy's normalising factor", reading=V1B)
def claim_v1b(quick=False, log=print):
    """C-V1b: max relative error of the quadratic Chebyshev fit of V1's normalising factor
    ``1/sqrt(2 + z)`` against the exact factor for ``z`` in ``[sqrt 2, 2]``."""
    return _fit_claim(2, V1B)


def _fit_claim(fit, reading: Reading):
    """A fit's printed max relative error, a bound, decided on ``z`` in ``[sqrt 2, 2]``; the wide
    range is context."""
    ranges = {"z in [sqrt2, 2] (psi <= pi/2)": (math.sqrt(2), 2.0), "z in [0, 2] (psi <= pi)": (0.0, 2.0)}
    measured = {k: round(100 * _fit_error(fit, *v), 5) for k, v in ranges.items()}
    rule = reading.part("error").rule
    narrow, wide = measured
    verdict = rule.decide(measured[narrow])
    res = ClaimResult(measured=measured, spread=None, unit="% max relative error",
                      definition="z = 2 cos(theta/2) of the pair being averaged; 100 001 points;"
                                 f" the printed maximum is a bound: {rule.describe()} %",
                      verdict=verdict, parts={"error": verdict},
                      detail="at z = 2 (equal normals) the fit gives "
                             f"{(-0.07 * 2 + 0.64) if fit == 1 else ((0.014 * 2 - 0.119) * 2 + 0.681):.4f}"
                             " for 1/2; errors compound over the dichotomy's levels")
    return headline(res, what="max relative error for z in [sqrt 2, 2] (psi ≤ pi/2)",
                    value=measured[narrow], unit="%", thesis=f"{rule.figure:g} %",
                    note=f"context: {sig3(measured[wide])} % for z in [0, 2] (psi ≤ pi)",
                    context=(f"z in [0, 2] (psi <= pi): {sig3(measured[wide])} %",))


V1C = Reading(parts=(Part("speed", times("1.83", "1.83 times faster vector computation"),
                          venue=NORMALS_VENUE + ", time per computed vector N(1/2^j) (one dichotomy step, L242)",
                          unit="time per vector", baseline="the same vector normalised classically (V0)",
                          scenes=MEDIUM, aggregate=SUM),),
              context="per pixel (V1 computes more vectors than pixels), float32, per scene")


@register_claim("C-V1c", chapter=3, thesis="V1 with the quadratic fit: vector computation 1.83 times faster than classic",
                description="dichotomy normals vs classic normals, per computed vector", reading=V1C)
def claim_v1c(quick=False, log=print):
    """C-V1c: time per computed vector of V1's dichotomy (quadratic fit) against the classic
    normalisation, normals-only venue, summed over the medium-detail scenes; per pixel is context."""
    return _normals_claim("V1 quadratic fit", V1C, quick=quick, per_vector=True)


V2A = Reading(parts=(Part("shrink", about("4", "~4 times per halving"),
                          venue="d_6 / d_7 of the dichotomy's unit-length deviations, end normals 10, 45 and 90 deg apart",
                          unit="ratio", aggregate=EVERY),),
              context="the printed recurrence against the derived one")


@register_claim("C-V2a", chapter=3, thesis="V2: the deviation from unit length shrinks ~4 times per halving;"
                " d_(j+1) = 1 - sqrt(1 - d_j)/2 (as printed)",
                description="unit-length deviation of the midpoint at successive halvings", reading=V2A)
def claim_v2a(quick=False, log=print):
    """C-V2a: the ratios of successive unit-length deviations ``d_j / d_(j+1)`` of the dichotomy's
    midpoints for several end-normal angles, against the thesis's shrink per halving, and the
    printed recurrence against the derived one."""
    ratios, printed_miss = {}, 0.0
    for psi_deg in (10, 45, 90):
        z = math.sqrt(2 * (1 + math.cos(math.radians(psi_deg))))
        d = [1 - z / 2]
        for _ in range(6):
            d_prev = d[-1]
            z = math.sqrt(2 + z)
            d.append(1 - z / 2)
            printed_miss = max(printed_miss, abs((1 - math.sqrt(1 - d_prev) / 2) - d[-1]))
        ratios[f"psi={psi_deg}"] = [round(d[j] / d[j + 1], 3) for j in range(6)]
    last = [r[-1] for r in ratios.values()]
    rule = V2A.part("shrink").rule
    res = ClaimResult(
        measured={"ratios_d_j_over_d_j+1": ratios, "printed_recurrence_max_miss": round(printed_miss, 4)},
        spread=None, unit="d_j / d_(j+1) for j = 1..6",
        definition="d_j = 1 - z_j/2 with z_(j+1) = sqrt(2 + z_j); the ratio at j = 6 for each psi"
                   f" (every one must hold): {rule.describe()}",
        verdict=weakest(*(rule.decide(r[-1]) for r in ratios.values())),
        parts={"shrink": weakest(*(rule.decide(r[-1]) for r in ratios.values()))},
        detail="derived: d_(j+1) = 1 - sqrt(1 - d_j/2); the printed 1 - sqrt(1 - d_j)/2 misses"
               f" by up to {printed_miss:.3f} (a typo: it would give d ~ 1/2)")
    far = max(last, key=lambda r: abs(r - 4))
    return headline(res, what="shrink factor d_6/d_7 farthest from 4 (psi = 10, 45, 90 deg)",
                    value=far, unit="x", thesis="~4× per halving",
                    note=f"the printed recurrence misses by up to {sig3(printed_miss)}")




V2B = Reading(parts=(Part("speed", productivity("20", "20-30 % faster vector computation (range, lower end)"),
                          venue=NORMALS_VENUE + "; V2 at the loosest tolerance of a fixed ladder that keeps NMSE <= 0.00025"
                                " on each in-scope scene (chosen from images, before timing)",
                          unit="speed ratio", baseline="V0", scenes=MEDIUM, aggregate=MEDIAN),),
              context="per scene, float32, whether 30 % is reached")


@register_claim("C-V2b", chapter=3, thesis="V2: 20-30 % faster vector computation for objects of medium detail",
                description="adaptive normalisation vs classic normals, normals-only venue", reading=V2B)
def claim_v2b(quick=False, log=print):
    """C-V2b: time ratio of classic normals (V0) to V2's adaptive normalisation in the normals-only
    venue, median over the medium-detail scenes, V2's tolerance the loosest one whose images keep
    visual identity on every in-scope scene (chosen before timing)."""
    from shadebench.evaluation.analysis.v2_tolerance import v2_tolerance
    choice = v2_tolerance(quick)
    tol = choice["tolerance"]
    if not tol == tol:  # no tolerance keeps visual identity: nothing to time
        res = ClaimResult(measured={"tolerance_choice": choice}, spread=None, unit="speed ratio",
                          definition="no tolerance of the ladder keeps NMSE <= 0.00025 on every in-scope scene",
                          verdict=FAILS, parts={"speed": FAILS}, detail="V2 loses visual identity at every tolerance")
        return headline(res, what="V2 tolerance keeping visual identity", value=None, thesis="20-30 %")
    res = _normals_claim("V2", V2B, quick=quick)
    measured = dict(res.measured, tolerance=tol, tolerance_nmse=choice["nmse"].get(tol, choice["nmse"]),
                    reaches_30_percent=bool(res.measured["speedup"] >= 1.3))
    return dataclasses.replace(res, measured=measured,
                               summary=res.summary + f"; V2 tolerance {tol:g} (loosest keeping NMSE ≤ 0.00025)",
                               detail=res.detail + f"; tolerance {tol:g} chosen from the images of the ladder"
                                                   f" {', '.join(f'{t:g}' for t in choice['ladder'])}")


def _v3_reading(printed: str, label: str, note: str = "") -> Reading:
    return Reading(parts=(Part("speed", times(printed, f"{printed} times faster normal computation"),
                               venue=NORMALS_VENUE + f", {label}", unit="time ratio", baseline="V0",
                               scenes=MEDIUM, aggregate=SUM),),
                   context=note or "per scene, float32")


# C-V3a and C-V3c are one quantity printed twice (2.56, 2.6): both read at the finer 2.56
V3A = _v3_reading("2.56", "V3 by forward differences, normals of the average triangle", "V5 finite differences, per scene, float32")
V3B = _v3_reading("1.7", "V3 evaluated directly, normals of the average triangle")
V3C = Reading(parts=(Part("speed", dataclasses.replace(times("2.56"), words="2.6 times faster (C-V3a's 2.56 printed again)"),
                          venue=V3A.parts[0].venue, unit="time ratio", baseline="V0", scenes=MEDIUM, aggregate=SUM),),
              context="V5 finite differences, per scene, float32")


@register_claim("C-V3a", chapter=3, thesis="V3 by forward differences: vector computation 2.56 times faster than classic (chapter 2)",
                description="quadratic normal interpolation with forward differences, normals-only venue", reading=V3A)
def claim_v3a(quick=False, log=print):
    """C-V3a: time ratio of V0 to V3's quadratic interpolation by forward differences in the
    normals-only venue, summed over the medium-detail scenes, and the printed forward-difference
    step against the derived one."""
    res = _normals_claim("V3 forward diff.", V3A, quick=quick)
    g, p, dg = np.array([0.3, -0.2, 0.1]), np.array([0.5, 0.1, -0.3]), 0.125
    quad = lambda x: g * x * x + p * x  # noqa: E731
    w = dg * (g * (2 * 0.25 + dg) + p)
    printed = float(np.abs(quad(0.25) + dg * w - quad(0.25 + dg)).max())
    derived = float(np.abs(quad(0.25) + w - quad(0.25 + dg)).max())
    return dataclasses.replace(res, detail=res.detail + f"; printed step N + dg W misses the"
                               f" quadratic by {printed:.3f}, N + W by {derived:.1e}: the suite uses N + W")


@register_claim("C-V3b", chapter=3, thesis="V3 quadratic interpolation: 1.7 times faster normal computation (chapter 6)",
                description="quadratic normal interpolation evaluated directly, normals-only venue", reading=V3B)
def claim_v3b(quick=False, log=print):
    """C-V3b: time ratio of V0 to V3's quadratic interpolation evaluated directly, normals-only
    venue, summed over the medium-detail scenes."""
    return _normals_claim("V3 direct", V3B, quick=quick)


@register_claim("C-V3c", chapter=3, thesis="finite differences: 2.6 times faster normal computation (chapter 6)",
                description="V3 by forward differences (the quantity of C-V3a), normals-only venue", reading=V3C)
def claim_v3c(quick=False, log=print):
    """C-V3c: the quantity of C-V3a (V3 by forward differences against V0, summed over the
    medium-detail scenes) read at 2.56, with V5's finite differences beside it as context."""
    res = _normals_claim("V3 forward diff.", V3C, quick=quick)
    v5 = _normals_ratio(normals_venue(quick), "V5 finite diff.")
    line = f"V5 finite differences: {sig3(v5[0])}× (95 % {sig3(v5[1])}-{sig3(v5[2])})"
    return dataclasses.replace(res, detail=res.detail + f"; {line}", summary=res.summary + f"; {line}",
                               context=res.context + (line,))


V4A = Reading(parts=(Part("error", at_most("1", "< 1 % for m >= 4"),
                          venue="max relative error of (cos psi - 1)/m^2 + 1 against cos(psi/m), 0 <= psi <= pi/2,"
                                " 20 001 points", unit="%", aggregate=EVERY, scenes=()),),
              context="m = 2, 3; the implied angle; the printed parallel relations")


@register_claim("C-V4a", chapter=3, thesis="V4: cos(psi/m) ~ (cos psi - 1)/m^2 + 1, max relative error < 1 % for m >= 4, 0 <= psi <= pi/2",
                description="the angle-free approximation of cos(psi/m)", reading=V4A)
def claim_v4a(quick=False, log=print):
    """C-V4a: max relative error of the angle-free ``cos(psi/m) ~ (cos psi - 1)/m^2 + 1`` on
    ``0 <= psi <= pi/2`` for several ``m``, and the printed parallel relations against the recurrence."""
    psi = np.linspace(0, math.pi / 2, 20001)
    worst = {}
    for m in (2, 3, 4, 8, 64, 4096):
        worst[f"m={m}"] = float(np.abs(((np.cos(psi) - 1) / m ** 2 + 1) / np.cos(psi / m) - 1).max())
    rule = V4A.part("error").rule
    ok = all(rule.meets(100 * v) for k, v in worst.items() if int(k[2:]) >= 4)
    phi_err = float(np.abs(np.arccos((np.cos(psi[1:]) - 1) / 16 + 1) - psi[1:] / 4).max())
    # the printed parallel relations, checked against the recurrence on a unit circle
    ph = 0.1
    ang = np.arange(12) * ph
    n = np.stack([np.cos(ang), np.sin(ang)], 1)
    c, c2 = math.cos(ph), math.cos(2 * ph)
    t2_miss = float(np.abs(n[6] - (n[4] * (2 * c2 + 1) - 2 * n[3] * c)).max())
    t3_miss = float(np.abs(n[7] - (c2 * (4 * n[4] * c - n[3]) - 3 * n[3])).max())
    res = ClaimResult(
        measured={k: float(f"{100 * v:.4g}") for k, v in worst.items()}, spread=None,
        unit="% max relative error of the cosine",
        definition=f"20 001 values of psi in [0, pi/2]; every m >= 4: {rule.describe()} %",
        verdict=HOLDS if ok else FAILS, parts={"error": HOLDS if ok else FAILS},
        detail=f"the tiny error in cos hides a larger one in the angle: at m = 4 the implied"
               f" phi is off by up to {math.degrees(phi_err):.2f} deg, which the recurrence"
               " accumulates along the span (see the V4 cos-approx rows of the stability table)."
               f" Printed parallel relations: N(t+2) misses the recurrence by {t2_miss:.1e} (holds);"
               f" N(t+3) = cos2phi (4 N(t) cos phi - N(t-1)) - 3 N(t-1) misses by {t3_miss:.2f}"
               " (fails; derived: 4 cos phi cos 2phi N(t) - (2 cos 2phi + 1) N(t-1))")
    return headline(res, what="max relative error of cos(psi/m) at m = 4", value=100 * worst["m=4"],
                    unit="%", thesis="< 1 % for m >= 4",
                    note=f"the implied angle is off by up to {sig3(math.degrees(phi_err))} deg at m = 4")




V4B = Reading(parts=(Part("speed", cost_down("15", "about 15 % less computation on average"),
                          venue=NORMALS_VENUE + "; the 15 % credited to dropping the angle determination (L124)",
                          unit="time ratio", baseline="spherical-angular interpolation with the angle (V4 recurrence:"
                                                      " arccos, then cos(psi/m))", scenes=MEDIUM, aggregate=SUM),),
              secondary="the same against classic normals (V0)", context="per scene, float32")


@register_claim("C-V4b", chapter=3, thesis="V4: about 15 % less computation on average",
                description="spherical-angular recurrence without the angle vs with it (arccos), normals-only venue",
                reading=V4B)
def claim_v4b(quick=False, log=print):
    """C-V4b: the time V4's angle-free recurrence (cos approximation) saves against the same
    recurrence with the angle determined by arccos (``v4-recurrence``), summed over the
    medium-detail scenes; against V0 is the secondary reading."""
    res = _normals_claim("V4 cos approx", V4B, base="V4 recurrence", quick=quick)
    rule = V4B.part("speed").rule
    r, lo, hi = _normals_ratio(normals_venue(quick), "V4 cos approx", "V0")
    secondary = rule.decide(r, (lo, hi))
    verdict = with_secondary(res.verdict, secondary)
    line = f"against V0 (secondary reading): {sig3(r)}× (95 % {sig3(lo)}-{sig3(hi)}), {secondary}"
    return dataclasses.replace(res, verdict=verdict, measured=dict(res.measured, against_v0=round(r, 3),
                                                                   against_v0_interval_95=[round(lo, 3), round(hi, 3)]),
                               detail=res.detail + f"; {line}",
                               summary=_reverdict(res.summary, res.verdict, verdict) + f"; {line}",
                               context=res.context + (line,))


def _reverdict(summary: str, old: str, new: str) -> str:
    """A headline line whose verdict words changed from ``old`` to ``new``."""
    from shadebench.evaluation.claims.verdicts import WORDS
    return summary.replace(f": {WORDS[old]}", f": {WORDS[new]}", 1) if old != new else summary


# --- the shading pass ----------------------------------------------------------------------
SHADING_VENUE = "shading pass of the renderer (float64, one thread; the records of results.csv)"


def _speed_reading(method_words: str, rule, scenes, aggregate, *, nmse=True, extra=(), context="") -> Reading:
    parts = (Part("speed", rule, venue=SHADING_VENUE + f", {method_words}", unit="time(phong) / time(method)",
                  baseline="classic Phong (phong)", scenes=scenes, aggregate=aggregate),) + tuple(extra)
    if nmse:
        parts += (Part("NMSE", VISUAL_RULE, venue="NMSE against the Mitsuba local reference", unit="NMSE",
                       scenes=scenes, aggregate=EVERY),)
    return Reading(parts=parts, context=context or "per-scene ratios, the median, the same-kernel ratio, the"
                   " venue's ceiling, the size curve, operation counts")


def _shading_claim(method, reading: Reading, quick, baseline="phong"):
    """Decide a shading claim by its reading: the "speed" part's aggregate (sum = the average
    triangle, median, best scene) over the in-scope scenes with R3 on its 95 % interval; an
    "NMSE" part on every in-scope scene; a "speed (up to)" part on the best scene. Beside them,
    as context: every scene's ratio, the same-kernel ratio (phong's arithmetic through the
    method's own kernel structure), the ceiling (``phong`` / ``flat``), the speed-up above the
    floor, the size curve and the operation counts.

    Every ratio is the engine's estimate on the rounds of one timing run of the pair
    (:func:`evaluation.runner.records.speedup`)."""
    speed_part = reading.part("speed")
    scenes = speed_part.scenes
    same = same_kernel_baseline(method) if baseline == "phong" else None
    sp = measure_speed(method, scenes, quick, baseline, also=(same,) if same else ())
    rule = speed_part.rule
    value, iv, at = sp.figure(speed_part.aggregate)
    parts = {"speed": rule.decide(value, iv)}
    names = [p.name for p in reading.parts]
    if "speed (up to)" in names:
        up = reading.part("speed (up to)")
        bv, biv, bat = sp.figure(BEST)
        parts["speed (up to)"] = up.rule.decide(bv, biv)
    if "NMSE" in names:
        parts["NMSE"] = HOLDS if all(VISUAL_RULE.meets(v) for v in sp.nmse.values()) else FAILS
    verdict = weakest(*parts.values())
    measured = sp.as_measured()
    measured["parts"] = parts
    records = sp.records
    if same:
        sk = measure_speed(method, scenes, quick, same)
        measured["same_kernel"] = {"baseline": same, "speedup": sk.as_measured()["speedup"],
                                   "summed": round(sk.summed[0], 3), "median": round(sk.median[0], 3)}
        records += sk.records
    ceiling = max(sp.ceiling.values())
    unreachable = rule.threshold > ceiling
    size_note = _size_curve(method, rule, quick, measured) if baseline == "phong" else ""
    ops_note = _operations(method, baseline, quick, measured)
    agg_words = {SUM: "summed over the in-scope scenes (the average triangle)", MEDIAN: "median over the scenes",
                 BEST: "best scene"}[speed_part.aggregate]
    worst_scene = max(sp.nmse, key=sp.nmse.get)
    context = (tuple(f"{s}: {sig3(sp.ratio[s])}× (95 % {sig3(sp.interval[s][0])}-{sig3(sp.interval[s][1])}),"
                     f" NMSE {sig3(sp.nmse[s])}" for s in sp.ratio)
               + (f"median {sig3(sp.median[0])}×, summed {sig3(sp.summed[0])}×",)
               + ((f"same kernel (vs {same}): summed {sig3(measured['same_kernel']['summed'])}×",) if same else ())
               + (f"ceiling {sig3(np.median(list(sp.ceiling.values())))}× (median; up to {sig3(ceiling)}×),"
                  f" above the floor {sig3(np.median(list(sp.above_floor.values())))}×",)
               + tuple(x for x in (size_note, ops_note) if x))
    res = ClaimResult(
        measured=measured,
        spread={"interval_95": measured["interval_95"], "summed_interval_95": measured["summed_interval_95"],
                "median_interval_95": measured["median_interval_95"]},
        unit=f"time({baseline}) / time({method}) per scene; NMSE vs Mitsuba",
        definition=f"{SHADING_VENUE}, scenes {', '.join(sp.ratio)}; every per-scene ratio is the measurement"
                   " engine's estimate on the rounds of one run of the pair (the mean over the timing"
                   " processes of each one's median per-round log ratio, a Student-t 95 % interval over"
                   f" the processes, valid under the engine's looks); the speed figure is the {agg_words} ({rule.describe()}, R3 on its"
                   " interval); ceiling = time(phong) / time(flat) (the floor walks the spans, tests the"
                   " id and writes the pixel); speed-up above the floor = (t_phong - t_floor) /"
                   " (t_method - t_floor)",
        verdict=verdict, parts=parts,
        detail="parts: " + ", ".join(f"{k} {v}" for k, v in parts.items())
               + (f"; the thesis's figure is above the venue's ceiling {sig3(ceiling)}×: unreachable" if unreachable else "")
               + "; timing: " + "; ".join(f"{k}: {v}" for k, v in sp.timing.items())
               + "; context: " + "; ".join(context),
        records=records)
    what = {SUM: f"speed-up over {baseline}, times summed over {len(sp.ratio)} scenes",
            MEDIAN: f"median speed-up over {baseline} ({len(sp.ratio)} scenes)",
            BEST: f"best-scene speed-up over {baseline} ({at})"}[speed_part.aggregate]
    words = None
    if unreachable and verdict not in (HOLDS,):
        words = f"unreachable in this venue (the scenes' ceiling is at most {sig3(ceiling)}×)"
    nmse_part = parts.get("NMSE")
    note = "; ".join(x for x in (
        (f"best scene {sig3(sp.figure(BEST)[0])}× ({sp.figure(BEST)[2]}): {parts['speed (up to)']}"
         if "speed (up to)" in parts else ""),
        f"worst NMSE {sig3(sp.nmse[worst_scene])} ({worst_scene})" + (f", error {nmse_part}" if nmse_part else ""),
        f"median {sig3(sp.median[0])}×" if speed_part.aggregate != MEDIAN else f"summed {sig3(sp.summed[0])}×",
        f"ceiling up to {sig3(ceiling)}×") if x)
    return headline(res, what=what, value=value, unit="x", interval=iv, thesis=rule.words,
                    verdict_words=words, note=note, context=context)


def _operations(method, baseline, quick, measured) -> str:
    """Float operations per covered pixel of baseline and method, counted as their code runs
    (:mod:`evaluation.analysis.op_counts`), into ``measured["operations_per_pixel"]``."""
    from shadebench.evaluation.analysis.op_counts import SCENE, counted_methods, operation_table
    if method not in counted_methods() or baseline not in counted_methods():
        measured["operations_per_pixel"] = None
        return ""
    table = operation_table(quick)
    b, m, f = table[baseline], table[method], table[FLOOR]
    ratio = b["total"] / m["total"] if m["total"] else float("inf")
    measured["operations_per_pixel"] = {
        "scene": SCENE, baseline: {k: round(v, 2) for k, v in b.items()},
        method: {k: round(v, 2) for k, v in m.items()}, FLOOR: {k: round(v, 2) for k, v in f.items()},
        "ratio_total": round(ratio, 3)}
    return (f"{sig3(m['total'])} float operations a pixel against {baseline}'s {sig3(b['total'])}"
            f" ({SCENE}: {sig3(ratio)}× fewer)")


def _size_curve(method, rule: Rule, quick, measured) -> str:
    """The claim's curve of speed-up and NMSE against pixels per span
    (:mod:`evaluation.analysis.size_curve`) into ``measured["size_curve"]``, and where the
    figure is reached, in words."""
    from shadebench.evaluation.analysis.size_curve import counted_methods, curve_of, reached_at, size_curve
    if method not in counted_methods():
        measured["size_curve"] = None
        return ""
    try:
        curve = size_curve(quick)
    except Exception as e:  # noqa: BLE001 - dask missing or a worker died: say so, go on
        measured["size_curve"] = {"failure": f"{type(e).__name__}: {e}"}
        return f"size curve unavailable ({type(e).__name__})"
    figure = rule.figure
    at = reached_at(curve, method, rule.threshold)
    measured["size_curve"] = {"points": curve_of(curve, method), "figure_reached": at}
    if at["reached"]:
        return f"{figure:g}× reached from about {sig3(at['pixels_per_span'])} pixels per span"
    return (f"{figure:g}× not reached from {sig3(curve.pixels_per_span.min())} to"
            f" {sig3(curve.pixels_per_span.max())} pixels per span (best {sig3(at['best'])}× at"
            f" {sig3(at['at_pixels_per_span'])})")



V4C = _speed_reading("phong with V4's angle-free spherical-angular normals (v4-approx)",
                     times("1.5", "1.5 times faster shading (on average)"), MEDIUM, SUM, nmse=False)


@register_claim("C-V4c", chapter=3, thesis="V4: shading 1.5 times faster (chapter 6)",
                description="Phong with spherical-angular normals (recurrence + cos approx) vs classic Phong",
                reading=V4C)
def claim_v4c(quick=False, log=print):
    """C-V4c: shading-pass time ratio of ``phong`` to ``v4-approx``, times summed over the
    medium-detail scenes (on average)."""
    return _shading_claim("v4-approx", V4C, quick)


S1 = _speed_reading("S1 quadratic intensity along the span (s1-quadratic), whole shading of the average triangle",
                    times("6", "6 times faster shading of an average triangle"), MEDIUM, SUM, nmse=False,
                    context="NMSE, per-scene ratios, the median, the ceiling, the size curve, operation counts")


@register_claim("C-S1", chapter=3, thesis="S1 quadratic intensity along the span: shading of an average triangle 6 times faster than Phong",
                description="quadratic intensity interpolation vs Phong", reading=S1)
def claim_s1(quick=False, log=print):
    """C-S1: shading-pass time ratio of ``phong`` to S1's quadratic intensity interpolation
    (``s1-quadratic``), times summed over the medium-detail scenes (the average triangle)."""
    return _shading_claim("s1-quadratic", S1, quick)


S2 = _speed_reading("S2 second-order intensity surface (s2-surface), medium-detail scenes (L448)",
                    up_to("12", "up to 12 times faster"), MEDIUM, BEST,
                    context="the dense sphere-high's NMSE, per-scene ratios, the ceiling, the size curve")


@register_claim("C-S2", chapter=3, thesis="S2 second-order surface: up to 12 times faster than classic Phong at NMSE <= 0.00025"
                " for medium-detail objects; visual identity for dense meshes",
                description="second-order intensity surface vs Phong", reading=S2)
def claim_s2(quick=False, log=print):
    """C-S2: best-scene shading-pass time ratio of ``phong`` to S2's second-order surface
    (``s2-surface``) over the medium-detail scenes, and NMSE <= 0.00025 on every one of them;
    its NMSE on the dense ``sphere-high`` is context."""
    res = _shading_claim("s2-surface", S2, quick)
    dense = measure_speed("s2-surface", ("sphere-high",), quick).nmse["sphere-high"]
    line = f"dense sphere-high NMSE {sig3(dense)}"
    return dataclasses.replace(res, detail=res.detail + f"; {line}", summary=res.summary + f"; {line}",
                               context=res.context + (line,))


S3A = Reading(parts=(Part("error", at_most("0.51", "max relative error 0.51 %"),
                          venue="max relative error of the fit against 1/sqrt(M + 1) for M in [-0.5, 0] (span end"
                                " normals up to psi = pi/2 apart, as for V1 and V4), 100 001 points", unit="%"),),
              context="narrower ranges of M")


@register_claim("C-S3a", chapter=3, thesis="S3: 1/sqrt(M+1) ~ 1 - (1/4+1/8+1/32) M + (1/2+1/4+1/16) M^2, max relative error 0.51 %",
                description="Chebyshev fit of the inverse root, by range of M", reading=S3A)
def claim_s3a(quick=False, log=print):
    """C-S3a: max relative error of S3's Chebyshev fit of ``1/sqrt(M + 1)`` against the exact inverse
    root for ``M`` in ``[-0.5, 0]`` (psi <= pi/2); narrower ranges are context."""
    out = {}
    for lo in (-0.05, -0.1, -0.134, -0.25, -0.5):
        M = np.linspace(lo, 0, 100001)
        approx = 1 - 0.40625 * M + 0.8125 * M * M
        out[f"M in [{lo}, 0]"] = float(f"{100 * np.abs(approx * np.sqrt(1 + M) - 1).max():.4g}")
    rule = S3A.part("error").rule
    key = "M in [-0.5, 0]"
    verdict = rule.decide(out[key])
    holds_for = [k for k, v in out.items() if rule.meets(v)]
    res = ClaimResult(
        measured=out, spread=None, unit="% max relative error",
        definition="M = |N_x|^2 - 1 along a span of unit end normals lies in [(cos psi - 1)/2, 0];"
                   f" M = -0.5 is psi = 90 deg; the printed maximum is a bound ({rule.describe()} %)",
        verdict=verdict, parts={"error": verdict},
        detail=("context: 0.51 % holds for " + ", ".join(holds_for)) if holds_for else "no range reaches 0.51 %")
    return headline(res, what="max relative error for M in [-0.5, 0] (psi ≤ 90 deg)",
                    value=out[key], unit="%", thesis="0.51 %",
                    note=("context: 0.51 % holds for " + ", ".join(holds_for)) if holds_for else "",
                    context=tuple(f"{k}: {sig3(v)} %" for k, v in out.items() if k != key))


TERMS_VENUE = ("the term alone along the real spans of the in-scope scenes (the measurement engine's"
               " timing processes, float64, one thread): ")
S3B = Reading(parts=(Part("diffuse", times("1.83", "diffuse term 1.83 times faster"),
                          venue=TERMS_VENUE + "N_x.L/|N_x| by S3 (incremental p, symmetric Chebyshev root)",
                          unit="time ratio", baseline="the classic term (square root and division)",
                          scenes=MEDIUM, aggregate=SUM),
                     Part("specular", times("1.71", "specular term 1.71 times faster"),
                          venue=TERMS_VENUE + "(N_x.H/|N_x|)^n by S3", unit="time ratio",
                          baseline="the classic term (square root and division, then pow)",
                          scenes=MEDIUM, aggregate=SUM)),
              context="the whole shading pass (phong / s3-chebyshev), per scene")


@register_claim("C-S3b", chapter=3, thesis="S3: diffuse and specular terms computed 1.83 and 1.71 times faster",
                description="S3's diffuse and specular terms alone vs the classic terms", reading=S3B)
def claim_s3b(quick=False, log=print):
    """C-S3b: two parts (L354): the time ratio of the classic diffuse term to S3's, and of the
    classic specular term to S3's, each computed alone over the spans of the medium-detail
    scenes (times summed); the whole shading pass is context."""
    from shadebench.evaluation.benchmarks.terms import term_benchmark, term_ratio
    tb = term_benchmark(MEDIUM, quick, thresholds=tuple((t, S3B.part(t).rule.threshold)
                                                        for t in ("diffuse", "specular")))
    measured, spread, parts = {}, {}, {}
    for term in ("diffuse", "specular"):
        r, lo, hi = term_ratio(tb, term)
        measured[term], spread[term] = round(r, 3), [round(lo, 3), round(hi, 3)]
        parts[term] = S3B.part(term).rule.decide(r, (lo, hi))
    whole = measure_speed("s3-chebyshev", MEDIUM, quick)
    line = (f"whole shading pass (phong / s3-chebyshev, summed): {sig3(whole.summed[0])}× (95 %"
            f" {sig3(whole.summed[1])}-{sig3(whole.summed[2])})")
    verdict = weakest(*parts.values())
    res = ClaimResult(
        measured={**measured, "whole_pass_summed": round(whole.summed[0], 3),
                  "processes": int(tb.attrs.get("processes", 0)), "rounds": int(tb.attrs.get("rounds", 0))},
        spread=spread, unit="time(classic term) / time(S3 term), summed over the in-scope scenes",
        definition="each term computed alone per pixel of every span of the in-scope scenes, written to a"
                   " row buffer; classic: N = N_l + i dN, then N.L / sqrt(N.N); S3: p_x and M_x by"
                   " increments, 1/sqrt(M + 1) by the Chebyshev fit for one half of the span, mirrored;"
                   " the specular term the same with H, then x^n; both parts must hold",
        verdict=verdict, parts=parts,
        detail=f"diffuse {parts['diffuse']}, specular {parts['specular']}; timing: {tb.attrs.get('timing', 'not recorded')};"
               f" context: {line}",
        records=whole.records)
    return headline(res, what="diffuse-term speed-up of S3 (summed over 3 scenes)", value=measured["diffuse"],
                    unit="x", interval=spread["diffuse"], thesis="1.83× diffuse, 1.71× specular",
                    note=f"specular {sig3(measured['specular'])}× (95 % {sig3(spread['specular'][0])}-"
                         f"{sig3(spread['specular'][1])}): {parts['specular']}; context: {line}",
                    context=(line,))


def _highlight_fraction(prep):
    from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args
    r = prep.raster
    full = np.zeros((r.height, r.width, 3))
    kernels().phong_kernel(*raster_args(r), True, *shading_args(prep.scene), full)
    no_spec = dataclasses.replace(prep.scene, mat_ks=np.zeros_like(prep.scene.mat_ks))
    diffuse = np.zeros_like(full)
    kernels().phong_kernel(*raster_args(r), True, *shading_args(no_spec), diffuse)
    covered = r.ids >= 0
    return float(((full - diffuse).max(-1)[covered] >= 1 / 255).mean())




SA1 = Reading(parts=(Part("area", about("10", "about 10 % of the object's area"),
                          venue="share of covered pixels whose specular term (exact Phong) is >= 1/255 in some"
                                " channel, mean over the corpus", unit="%", aggregate="mean over the corpus"),),
              context="per scene")


@register_claim("C-SA1", chapter=3, thesis="highlights cover about 10 % of an object's area on average",
                description="fraction of covered pixels with a visible specular term", reading=SA1)
def claim_sa1(quick=False, log=print):
    """C-SA1: the mean share of covered pixels whose specular term in the exact Phong image is visible
    (at least one 8-bit level in some channel), over the corpus scenes."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.runner.frames import prepare
    frac = {n: round(_highlight_fraction(prepare(get_scene(n, quick))), 4) for n in scene_names()}
    mean = float(np.mean(list(frac.values())))
    rule = SA1.part("area").rule
    verdict = rule.decide(100 * mean)
    res = ClaimResult(
        measured={"per_scene": frac, "mean": round(mean, 4)}, spread=round(float(np.std(list(frac.values()))), 4),
        unit="fraction of covered pixels", verdict=verdict, parts={"area": verdict},
        definition="visible highlight: the specular part of the Phong image (exact model) >= 1/255"
                   f" in some channel; mean over the corpus; '~10 %' {rule.describe()} % (one"
                   " significant digit); spread = std",
        detail="")
    return headline(res, what="mean highlight area", value=100 * mean, unit="% of the object",
                    spread=100 * res.spread, thesis="~10 %",
                    note=f"{sig3(100 * min(frac.values()))}-{sig3(100 * max(frac.values()))} % over"
                         f" {len(frac)} scenes (spread: std)")


SA2 = _speed_reading("structure-adaptive shading (sa-adaptive) including its analysis, in-scope scenes n >= 30",
                     range_of("1.5", "2", "1.5-2 times faster (L114)"), N30, MEDIAN,
                     extra=(Part("speed (up to)", up_to("2", "up to two times faster (L446)"),
                                 venue=SHADING_VENUE + ", sa-adaptive", unit="time(phong) / time(method)",
                                 baseline="classic Phong (phong)", scenes=N30, aggregate=BEST),))


@register_claim("C-SA2", chapter=3, thesis="structure-adaptive shading: 1.5-2 times faster than classic at visual identity (up to 2x)",
                description="SA vs Phong, time and NMSE", reading=SA2)
def claim_sa2(quick=False, log=print):
    """C-SA2: shading-pass time ratio of ``phong`` to structure-adaptive shading (``sa-adaptive``):
    the median over the in-scope scenes (n >= 30) meets the range's lower end, the best scene
    "up to two", and NMSE <= 0.00025 on every scene; all three parts must hold."""
    return _shading_claim("sa-adaptive", SA2, quick)


SA3_EXPONENTS = (5, 10, 30, 100, 300)
SA3 = Reading(parts=(Part("no gain below n = 30", range_of("1.5", "2", "the 1.5-2x gain vanishes below n = 30"),
                          venue=SHADING_VENUE + ", sa-adaptive on sphere-med with the material's n replaced,"
                                " n in {5, 10}: every one below T", unit="time(phong) / time(method)",
                          baseline="classic Phong (phong)", scenes=("sphere-med",), aggregate=EVERY),
                     Part("gain at n >= 30", range_of("1.5", "2", "the gain exists for n >= 30"),
                          venue=SHADING_VENUE + ", the same for n in {30, 100, 300}: some one reaches T"
                                " (if none does: undecided, no gain to lose)", unit="time(phong) / time(method)",
                          baseline="classic Phong (phong)", scenes=("sphere-med",), aggregate=BEST)))


def _with_exponent(spec, n):
    objs = tuple(dataclasses.replace(o, material=dataclasses.replace(o.material, n=float(n)))
                 for o in spec.objects)
    return dataclasses.replace(spec, name=f"{spec.name}-n{n}", objects=objs)


@register_claim("C-SA3", chapter=3, thesis="the structure-adaptive gain vanishes for n < 30 (large highlights)",
                description="SA speed-up on sphere-med as a function of n", reading=SA3)
def claim_sa3(quick=False, log=print):
    """C-SA3: time ratio of ``phong`` to ``sa-adaptive`` on ``sphere-med`` with the exponent ``n``
    replaced: below ``n = 30`` every speed-up is below the SA gain's T (1.45), while at some
    ``n >= 30`` it reaches it; if no ``n >= 30`` reaches it there is no gain to lose: undecided."""
    from shadebench.core.corpus import get_scene
    base = get_scene("sphere-med", quick)
    specs = [_with_exponent(base, n) for n in SA3_EXPONENTS]
    sp = measure_speed("sa-adaptive", specs, quick)
    t = SA3.part("gain at n >= 30").rule.threshold
    n_of = {k: int(k.rsplit("-n", 1)[1]) for k in sp.ratio}
    below = {k: timed_verdict(*sp.interval[k], t) for k in sp.ratio if n_of[k] < 30}
    above = {k: timed_verdict(*sp.interval[k], t) for k in sp.ratio if n_of[k] >= 30}
    # below: "holds" there means a gain below 30, which contradicts the claim
    if any(v == HOLDS for v in below.values()):
        low = FAILS
    elif all(v in ("short", "fails") for v in below.values()):
        low = HOLDS
    else:
        low = UNDECIDED
    high = HOLDS if any(v == HOLDS for v in above.values()) else UNDECIDED
    verdict = weakest(low, high)
    measured = sp.as_measured()
    measured["below_30"], measured["at_or_above_30"] = below, above
    why = ("" if high == HOLDS else "no n >= 30 reaches the SA gain's T = "
           f"{t:.3g} (the whole interval at or above it): there is no gain to lose, undecided")
    res = ClaimResult(
        measured=measured, spread={"interval_95": measured["interval_95"]},
        unit="time(phong) / time(sa-adaptive)",
        definition="sphere-med with the material's n replaced; ratios of one timing run per scene"
                   f" (95 % intervals, R3 against T = {t:.3g}, the SA range's lower end); holds if every"
                   " n < 30 is below T (hi < T) and some n >= 30 reaches it (lo >= T); fails if some"
                   " n < 30 reaches T; undecided if no n >= 30 reaches it or an interval straddles T",
        verdict=verdict, parts={"no gain below n = 30": low, "gain at n >= 30": high},
        detail=f"below 30: {below}; n >= 30: {above}" + (f"; {why}" if why else ""),
        records=sp.records)
    small = [sp.ratio[k] for k in below]
    large = [sp.ratio[k] for k in above]
    return headline(res, what="largest SA speed-up at n ≥ 30", value=max(large), unit="x",
                    interval=sp.interval[max(above, key=sp.ratio.get)],
                    thesis="gain (≥ 1.45×) vanishes for n < 30",
                    verdict_words="no gain at any n to lose" if high != HOLDS else None,
                    note=f"{sig3(min(small))}-{sig3(max(small))}× for n < 30")


COMB = _speed_reading("B7 + V4 + SA together (comb-b7-v4-sa), in-scope scenes n >= 30",
                      range_of("3", "5", "3-5 times faster"), N30, MEDIAN)


@register_claim("C-COMB", chapter=3, thesis="B7 + V4 + SA together shade 3-5 times faster than Phong at visual identity",
                description="the combination vs Phong", reading=COMB)
def claim_comb(quick=False, log=print):
    """C-COMB: shading-pass time ratio of ``phong`` to the B7 + V4 + SA combination
    (``comb-b7-v4-sa``), median over the in-scope scenes (n >= 30), and NMSE <= 0.00025 on every
    one; both parts must hold."""
    return _shading_claim("comb-b7-v4-sa", COMB, quick)
