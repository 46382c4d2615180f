"""Claims of chapters 2-3 about normal computation (V1-V4), accelerated shading (S1-S3),
structure-adaptive shading (SA) and the combination (C-COMB).

Venues: "vector computation" claims are measured on the normals alone over the real spans
of ``sphere-med`` (:func:`evaluation.benchmarks.shading.normals_benchmark`); shading claims on the
renderer's shading pass (:mod:`evaluation.runner.frames`, median over scenes of per-scene time
ratios against ``phong``; the span-kernel baseline ``v0-span`` is reported beside it, since
the V methods share its kernel structure). Thesis figures are quoted; each claim states its
rule (:mod:`evaluation.claims.verdicts`): a speed figure "X times faster" holds from X less
half a unit of its last printed digit, falls short when the method is faster (its 95 %
interval above 1) but below that, and fails when it is not faster.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (rule_records, DEPENDS, FAILS, HOLDS, Rule, about, at_least, at_most,
                                                   both, combine, less, reading)

MEDIUM = ("sphere-med", "bumpy", "torus")  # the corpus's medium-detail objects
VISUAL = 2.5e-4  # the thesis's NMSE for realistic graphics


def _render(methods, scenes, quick):
    from shadebench.core.corpus import get_scene
    from shadebench.renderer.registry import get_method
    from shadebench.evaluation.runner.frames import default_repeats, score
    specs = [s if not isinstance(s, str) else get_scene(s, quick) for s in scenes]
    recs = score([get_method(m) for m in dict.fromkeys(methods)], specs,
                 repeats=default_repeats(quick), log=lambda *_: None)
    return {(r["method"], r["scene"]): r for r in recs}


FLOOR = "flat"  # walks the spans, tests the id, writes three floats: what no method avoids
# phong's arithmetic through the method's own kernel structure (the span kernel of the normal
# strategies V*, S3, of SA and COMB); S1 and S2 have none: their kernels shade samples, not pixels
SAME_KERNEL = {"v": "v0-span", "s3": "v0-span", "sa": "v0-span", "comb": "v0-span"}


def same_kernel_baseline(method: str) -> str | None:
    """The baseline run through ``method``'s own kernel structure (``v0-span``: phong's
    arithmetic in the span kernel of the V*, SA and COMB methods), or None."""
    for prefix, base in SAME_KERNEL.items():
        if method.startswith(prefix) and method != base:
            return base
    return None


@dataclasses.dataclass
class Speed:
    """One method against a baseline over scenes, every figure from the same timing run of
    each scene (the records of results.csv): per-scene ratios with 95 % intervals, their
    median with its interval, the venue's ceiling (baseline / floor) and the speed-up above
    the floor, and NMSE."""
    ratio: dict
    interval: dict
    median: tuple
    ceiling: dict
    above_floor: dict
    nmse: dict
    records: tuple  # (result key, timing run) of every record read

    def as_measured(self, digits: int = 3) -> dict:
        r = lambda v: round(float(v), digits)  # noqa: E731
        return {"speedup": {k: r(v) for k, v in self.ratio.items()},
                "interval_95": {k: [r(lo), r(hi)] for k, (lo, hi) in self.interval.items()},
                "median": r(self.median[0]), "median_interval_95": [r(self.median[1]), r(self.median[2])],
                "ceiling": {k: r(v) for k, v in self.ceiling.items()},
                "ceiling_median": r(np.median(list(self.ceiling.values()))),
                "speedup_above_floor": {k: r(v) for k, v in self.above_floor.items()},
                "nmse": {k: float(f"{v:.3g}") for k, v in self.nmse.items()}}


def measure_speed(method, scenes, quick, baseline="phong", also=()) -> Speed:
    """:class:`Speed` of ``method`` over ``baseline`` on ``scenes`` (with the floor ``flat``
    timed in the same runs). ``also``: other methods the claim reads, scored in the same call
    so that a later call finds them cached and does not time the scenes again."""
    from shadebench.evaluation.runner.records import speedup
    from shadebench.evaluation.timing import median_ratio
    recs = _render([baseline, method, FLOOR, *also], scenes, quick)
    names = sorted({s if isinstance(s, str) else s.name for s in scenes}, key=str)
    ratio, interval, ceiling, above, nmse, pairs = {}, {}, {}, {}, {}, []
    for s in names:
        b, m, f = recs[(baseline, s)], recs[(method, s)], recs[(FLOOR, s)]
        ratio[s], lo, hi = speedup(b, m)
        interval[s] = (lo, hi)
        ceiling[s] = speedup(b, f)[0]
        above[s] = (b["time_ms"] - f["time_ms"]) / (m["time_ms"] - f["time_ms"]) \
            if m["time_ms"] > f["time_ms"] else float("nan")  # at or below the floor: undefined
        nmse[s] = m["nmse"]
        pairs.append((b.get("times_ms") or [], m.get("times_ms") or []))
    keys = tuple((r["key"], r.get("timing_run")) for r in recs.values())
    return Speed(ratio, interval, median_ratio(pairs), ceiling, above, nmse, keys)


def _speedup(method, scenes, quick, baseline="phong"):
    sp = measure_speed(method, scenes, quick, baseline)
    return sp.ratio, sp.nmse


def _normals_ratio(label, base="V0"):
    """Per dtype: time(base) / time(label) of the normals benchmark, pooled over its fresh
    processes, and its 95 % interval (processes, then their rounds, resampled: the spread
    between processes is part of it)."""
    from shadebench.evaluation.benchmarks.shading import normals_benchmark
    from shadebench.evaluation.timing import pooled_ratio
    df = normals_benchmark()
    out, interval = {}, {}
    for dtype in ("float64", "float32"):
        a = df[(df.method == base) & (df.dtype == dtype)].runs.iloc[0]
        b = df[(df.method == label) & (df.dtype == dtype)].runs.iloc[0]
        r, lo, hi = pooled_ratio(list(zip(a, b)))
        out[dtype], interval[dtype] = round(r, 3), [round(lo, 3), round(hi, 3)]
    return out, interval


NORMALS_DEF = ("normals only (no shading) over the {n} spans of sphere-med, time(V0 classic) /"
               " time(method) of {rounds} interleaved rounds in each of {processes} fresh processes"
               " (95 % interval: processes, then their rounds, resampled, paired); the venue's floor"
               " (the span walk and one store per normal, no"
               " arithmetic) is {floor:.2f} ns a normal against V0's {v0:.2f}: no strategy can"
               " beat V0 by more than the ceiling {ceiling:.2f}x here")


def _normals_claim(label, rule: Rule, base="V0"):
    """``label`` against ``base`` in the normals-only venue; float64 and float32 are readings."""
    from shadebench.evaluation.benchmarks.shading import normals_benchmark
    ratio, interval = _normals_ratio(label, base)
    figure = rule.figure
    flags = {d: reading(r, rule, interval[d]) for d, r in ratio.items()}
    verdict = combine(flags)
    from shadebench.evaluation.benchmarks.shading import FLOOR
    nb = normals_benchmark()
    ns = nb[nb.dtype == "float64"].set_index("method").ns
    ceiling = _normals_ratio(FLOOR, base)[0]
    unreachable = rule.threshold > ceiling["float64"]
    res = ClaimResult(measured={**ratio, "ceiling": ceiling["float64"], "ceiling_float32": ceiling["float32"]},
                      spread=interval, unit=f"time({base}) / time({label})",
                      definition=NORMALS_DEF.format(n=nb.attrs["spans"], rounds=nb.attrs["rounds"],
                                                    processes=nb.attrs["processes"], floor=ns[FLOOR], v0=ns[base],
                                                    ceiling=ceiling["float64"])
                      + ("" if nb.attrs.get("converged") else
                         f" (the +-3 % target of every ratio was not reached in {nb.attrs['processes']}"
                         " processes: the intervals are as wide as measured)")
                      + f"; thesis {rule.words}: {rule.describe()}, short if below but the 95 %"
                      " interval above 1; float64 and float32 are readings",
                      verdict=verdict, rules=rule_records(rule),
                      detail=f"float64 {flags['float64']}, float32 {flags['float32']}"
                      + (f"; the thesis's {figure:g}x is above this venue's ceiling"
                         f" {ceiling['float64']:.2f}x: unreachable here" if unreachable else ""))
    return headline(res, what=f"speed-up of {label} over {base} (normals only, float64)",
                    value=ratio["float64"], unit="x", interval=interval["float64"], thesis=rule.words,
                    verdict_words=(f"unreachable in this venue (ceiling {sig3(ceiling['float64'])}×)")
                    if unreachable and verdict != "holds" else None,
                    note=f"ceiling {sig3(ceiling['float64'])}×; float32 {sig3(ratio['float32'])}× (95 % {sig3(interval['float32'][0])}-"
                         f"{sig3(interval['float32'][1])})")


def _fit_error(fit, z_lo, z_hi):
    z = np.linspace(z_lo, z_hi, 100001)
    exact = 1 / np.sqrt(2 + z)
    approx = -0.07 * z + 0.64 if fit == 1 else (0.014 * z - 0.119) * z + 0.681
    return float(np.abs(approx / exact - 1).max())


@register_claim("C-V1a", chapter=3, thesis="V1: 1/sqrt(2+z) ~ -0.07 z + 0.64, max relative error 0.12 %",
                description="linear Chebyshev fit of the dichotomy's normalising factor")
def claim_v1a(quick=False, log=print):
    """C-V1a: max relative error of the linear Chebyshev fit of V1's normalising factor
    ``1/sqrt(2 + z)`` against the exact factor, over a narrow and a wide range of ``z`` (readings)."""
    return _fit_claim(1, "0.12")


@register_claim("C-V1b", chapter=3, thesis="V1: 1/sqrt(2+z) ~ 0.014 z^2 - 0.119 z + 0.681, max relative error 0.004 %",
                description="quadratic Chebyshev fit of the dichotomy's normalising factor")
def claim_v1b(quick=False, log=print):
    """C-V1b: max relative error of the quadratic Chebyshev fit of V1's normalising factor
    ``1/sqrt(2 + z)`` against the exact factor, over a narrow and a wide range of ``z`` (readings)."""
    return _fit_claim(2, "0.004")


def _fit_claim(fit, printed: str):
    """A fit's printed max relative error, a bound, over the narrow and the wide z range (readings)."""
    ranges = {"z in [sqrt2, 2] (psi <= pi/2)": (math.sqrt(2), 2.0), "z in [0, 2] (psi <= pi)": (0.0, 2.0)}
    measured = {k: round(100 * _fit_error(fit, *v), 5) for k, v in ranges.items()}
    rule = at_most(printed, f"max relative error {printed} %")
    verdict = combine({k: reading(v, rule) for k, v in measured.items()})
    narrow, wide = measured
    res = ClaimResult(measured=measured, spread=None, unit="% max relative error",
                       definition="z = 2 cos(theta/2) of the pair being averaged; 100 001 points;"
                                  f" the printed maximum is a bound: {rule.describe()} %",
                       verdict=verdict, rules=rule_records(rule),
                       detail="at z = 2 (equal normals) the fit gives "
                              f"{(-0.07 * 2 + 0.64) if fit == 1 else ((0.014 * 2 - 0.119) * 2 + 0.681):.4f}"
                              " for 1/2; errors compound over the dichotomy's levels")
    return headline(res, what="max relative error for z in [sqrt 2, 2] (psi <= pi/2)",
                    value=measured[narrow], unit="%", thesis=f"{printed} %",
                    note=f"{sig3(measured[wide])} % for z in [0, 2] (psi <= pi)")


@register_claim("C-V1c", chapter=3, thesis="V1 with the quadratic fit: vector computation 1.83 times faster than classic",
                description="dichotomy normals vs classic normals, normals-only venue")
def claim_v1c(quick=False, log=print):
    """The thesis counts time per computed vector; V1's dichotomy computes more vectors than
    a span has pixels (a power-of-two grid): both readings are reported."""
    from shadebench.evaluation.benchmarks.shading import normals_benchmark
    res = _normals_claim("V1 quadratic fit", at_least("1.83", "1.83 times faster"))
    nb = normals_benchmark()
    per_vector = nb.attrs["v1_vectors"] / nb.attrs["normals"]
    r = res.measured["float64"] * per_vector
    measured = {**res.measured, "vectors_per_pixel_v1": round(per_vector, 3),
                "speedup_per_computed_vector_float64": round(r, 3)}
    return dataclasses.replace(
        res, measured=measured,
        detail=res.detail + f"; per computed vector (V1 computes {per_vector:.2f}x as many vectors"
               f" as pixels, its power-of-two grid): {r:.3f}x",
        summary=res.summary + f"; per computed vector {sig3(r)}× (V1 computes {sig3(per_vector)}×"
                              " as many vectors as pixels)")


@register_claim("C-V2a", chapter=3, thesis="V2: the deviation from unit length shrinks ~4 times per halving;"
                " d_(j+1) = 1 - sqrt(1 - d_j)/2 (as printed)",
                description="unit-length deviation of the midpoint at successive halvings")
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
    rule = about("4", "~4 times per halving")
    res = ClaimResult(
        measured={"ratios_d_j_over_d_j+1": ratios, "printed_recurrence_max_miss": round(printed_miss, 4)},
        spread=None, unit="d_j / d_(j+1) for j = 1..6",
        definition="d_j = 1 - z_j/2 with z_(j+1) = sqrt(2 + z_j); the ratio at j = 6 for each psi"
                   f" (a reading): {rule.describe()}",
        verdict=combine({k: reading(r[-1], rule) for k, r in ratios.items()}), rules=rule_records(rule),
        detail="derived: d_(j+1) = 1 - sqrt(1 - d_j/2); the printed 1 - sqrt(1 - d_j)/2 misses"
               f" by up to {printed_miss:.3f} (a typo: it would give d ~ 1/2)")
    far = max(last, key=lambda r: abs(r - 4))
    return headline(res, what="shrink factor d_6/d_7 farthest from 4 (psi = 10, 45, 90 deg)",
                    value=far, unit="x", thesis="~4× per halving",
                    note=f"the printed recurrence misses by up to {sig3(printed_miss)}")


@register_claim("C-V2b", chapter=3, thesis="V2: 20-30 % faster vector computation for objects of medium detail",
                description="adaptive normalisation vs classic normals, normals-only venue")
def claim_v2b(quick=False, log=print):
    """C-V2b: time ratio of classic normals (V0) to V2's adaptive normalisation in the normals-only
    venue (the spans of ``sphere-med``; float64 and float32 are readings)."""
    return _normals_claim("V2 tol 1e-3", at_least("1.2", "20-30 % faster"))


@register_claim("C-V3a", chapter=3, thesis="V3 by forward differences: vector computation 2.56 times faster than classic (chapter 2)",
                description="quadratic normal interpolation with forward differences, normals-only venue")
def claim_v3a(quick=False, log=print):
    """C-V3a: time ratio of V0 to V3's quadratic interpolation by forward differences in the normals-only
    venue (chapter 2's figure), and the printed forward-difference step against the derived one."""
    res = _normals_claim("V3 forward diff.", at_least("2.56", "2.56 times faster"))
    g, p, dg = np.array([0.3, -0.2, 0.1]), np.array([0.5, 0.1, -0.3]), 0.125
    quad = lambda x: g * x * x + p * x  # noqa: E731
    w = dg * (g * (2 * 0.25 + dg) + p)
    printed = float(np.abs(quad(0.25) + dg * w - quad(0.25 + dg)).max())
    derived = float(np.abs(quad(0.25) + w - quad(0.25 + dg)).max())
    return dataclasses.replace(res, detail=res.detail + f"; printed step N + dg W misses the"
                               f" quadratic by {printed:.3f}, N + W by {derived:.1e}: the suite uses N + W")


@register_claim("C-V3b", chapter=3, thesis="V3 quadratic interpolation: 1.7 times faster normal computation (chapter 6)",
                description="quadratic normal interpolation evaluated directly, normals-only venue")
def claim_v3b(quick=False, log=print):
    """C-V3b: time ratio of V0 to V3's quadratic interpolation evaluated directly, in the normals-only
    venue (chapter 6's figure)."""
    return _normals_claim("V3 direct", at_least("1.7", "1.7 times faster"))


@register_claim("C-V3c", chapter=3, thesis="finite differences: 2.6 times faster normal computation (chapter 6)",
                description="V3 by forward differences (and V5 finite differences), normals-only venue")
def claim_v3c(quick=False, log=print):
    """C-V3c: time ratio of V0 to V3 by forward differences in the normals-only venue (chapter 6's
    finite-difference figure), with V5's finite differences beside it."""
    res = _normals_claim("V3 forward diff.", at_least("2.6", "2.6 times faster"))
    v5, _ = _normals_ratio("V5 finite diff.")
    return dataclasses.replace(res, detail=res.detail + f"; V5 finite differences: {v5}",
                               summary=res.summary + f"; V5 finite differences {sig3(v5['float64'])}×")


@register_claim("C-V4a", chapter=3, thesis="V4: cos(psi/m) ~ (cos psi - 1)/m^2 + 1, max relative error < 1 % for m >= 4, 0 <= psi <= pi/2",
                description="the angle-free approximation of cos(psi/m)")
def claim_v4a(quick=False, log=print):
    """C-V4a: max relative error of the angle-free ``cos(psi/m) ~ (cos psi - 1)/m^2 + 1`` on
    ``0 <= psi <= pi/2`` for several ``m``, and the printed parallel relations against the recurrence."""
    psi = np.linspace(0, math.pi / 2, 20001)
    worst = {}
    for m in (2, 3, 4, 8, 64, 4096):
        worst[f"m={m}"] = float(np.abs(((np.cos(psi) - 1) / m ** 2 + 1) / np.cos(psi / m) - 1).max())
    rule = at_most("1", "< 1 % for m >= 4")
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
        verdict=HOLDS if ok else FAILS, rules=rule_records(rule),
        detail=f"the tiny error in cos hides a larger one in the angle: at m = 4 the implied"
               f" phi is off by up to {math.degrees(phi_err):.2f} deg, which the recurrence"
               " accumulates along the span (see the V4 cos-approx rows of the stability table)."
               f" Printed parallel relations: N(t+2) misses the recurrence by {t2_miss:.1e} (holds);"
               f" N(t+3) = cos2phi (4 N(t) cos phi - N(t-1)) - 3 N(t-1) misses by {t3_miss:.2f}"
               " (fails; derived: 4 cos phi cos 2phi N(t) - (2 cos 2phi + 1) N(t-1))")
    return headline(res, what="max relative error of cos(psi/m) at m = 4", value=100 * worst["m=4"],
                    unit="%", thesis="< 1 % for m >= 4",
                    note=f"the implied angle is off by up to {sig3(math.degrees(phi_err))} deg at m = 4")


@register_claim("C-V4b", chapter=3, thesis="V4: about 15 % less computation on average",
                description="spherical-angular recurrence (cos approx) vs classic normals, normals-only venue")
def claim_v4b(quick=False, log=print):
    """C-V4b: the computation V4's spherical-angular recurrence (cos approximation) saves against V0,
    read as a time ratio in the normals-only venue."""
    return _normals_claim("V4 cos approx", less("15", "about 15 % less computation"))


def _shading_claim(method, rule: Rule, scenes, quick, nmse_limit=None, baseline="phong",
                   up_to: bool = False):
    """Speed decides on the median over the scenes (the thesis speaks of an average triangle
    or scene): :func:`~evaluation.claims.verdicts.reading` of the median and its 95 % interval
    against ``rule`` (holds, short: faster but below the figure, fails: no speed-up); the
    scenes that reach the figure are counted beside it, never in its place. With
    ``nmse_limit`` the error must hold on every scene as well (both parts must hold: the
    weaker verdict). ``up_to``: the thesis's figure is a best case ("up to 12 times"): the
    best scene that meets the error limit decides, and the headline says so. Where the
    figure is above the venue's ceiling (``phong`` / ``flat`` on every scene) it is
    "unreachable in this venue".

    Every ratio is ``time_ms`` over ``time_ms`` of two records of one timing run (the
    records results.csv holds), with its 95 % interval; the headline (median or best scene)
    carries its interval. Beside the best-effort ratio against ``baseline`` the same-kernel
    ratio (against phong's arithmetic through the method's own kernel structure, where one
    is registered), the ceiling and the speed-up above the floor."""
    same = same_kernel_baseline(method) if baseline == "phong" else None
    sp = measure_speed(method, scenes, quick, baseline, also=(same,) if same else ())
    ratio, nmse = sp.ratio, sp.nmse
    med = sp.median[0]
    # "up to N times at NMSE <= L": the best scene among those that meet the error limit
    eligible = {k: v for k, v in ratio.items() if not (up_to and nmse_limit) or nmse[k] <= nmse_limit}
    best_scene = max(eligible or ratio, key=(eligible or ratio).get)
    best = ratio[best_scene]
    figure = rule.figure
    n_ok = sum(rule.meets(v) for v in ratio.values())
    decider = best if up_to else med
    decider_iv = sp.interval[best_scene] if up_to else sp.median[1:]
    speed = reading(decider, rule, decider_iv)
    err_rule = at_most(f"{nmse_limit:g}", f"NMSE <= {nmse_limit:g} (visual identity)") if nmse_limit else None
    ok_err = all(err_rule.meets(v) for v in nmse.values()) if nmse_limit else True
    measured = sp.as_measured()
    measured["scenes_reaching_figure"] = n_ok
    records = sp.records
    if same:
        sk = measure_speed(method, scenes, quick, same)
        measured["same_kernel"] = {"baseline": same, "speedup": sk.as_measured()["speedup"],
                                   "median": round(sk.median[0], 3),
                                   "median_interval_95": [round(sk.median[1], 3), round(sk.median[2], 3)]}
        records += sk.records
    else:
        measured["same_kernel"] = {"baseline": None, "why": "no baseline runs phong's arithmetic"
                                   " through this method's kernel structure (it shades samples,"
                                   " not pixels): the headline is the only ratio"}
    ceiling = max(sp.ceiling.values())
    unreachable = rule.threshold > ceiling
    size_note = _size_curve(method, rule, quick, measured) if baseline == "phong" else ""
    ops_note = _operations(method, baseline, quick, measured)
    verdict = both(speed, HOLDS if ok_err else FAILS)
    where = "best scene (the thesis says 'up to')" if up_to else "median"
    speed_words = {"holds": f"holds ({where})", "short": f"falls short ({where}: faster, below the figure)",
                   "fails": f"fails ({where}: no speed-up)"}[speed] \
        + f", {n_ok} of {len(ratio)} scenes reach the figure"
    res = ClaimResult(
        measured=measured,
        spread={"median_interval_95": measured["median_interval_95"],
                "interval_95": measured["interval_95"]},
        unit=f"time({baseline}) / time({method}) per scene; NMSE vs Mitsuba",
        definition=f"shading pass, scenes {', '.join(ratio)}; every ratio is time_ms / time_ms of"
                   " two records of one interleaved timing run (results.csv), 95 % interval by a"
                   " paired bootstrap of the rounds; speed holds if the "
                   + ("best scene (the thesis's figure is an 'up to')" if up_to else "median over the scenes")
                   + f" {rule.describe()} (thesis: {rule.words}), falls short if below with its 95 %"
                   " interval above 1, fails if not"
                   + (f"; error holds if NMSE <= {nmse_limit:g} on every scene; both must hold" if nmse_limit else "")
                   + f"; ceiling = time({baseline}) / time({FLOOR}) (the floor walks the spans, tests"
                   " the id and writes the pixel); speed-up above the floor ="
                   f" (t_{baseline} - t_floor) / (t_method - t_floor)",
        verdict=verdict, rules=rule_records(rule, *([err_rule] if err_rule else [])),
        detail=f"speed {speed_words}, error {'holds' if ok_err else 'fails'}; venue ceiling"
               f" {sig3(min(sp.ceiling.values()))}-{sig3(ceiling)}×"
               + (f" < the thesis's {figure:g}×: unreachable in this venue" if unreachable else "")
               + (f"; same-kernel ratio (against {same}, phong's arithmetic in the method's own"
                  f" kernel) median {sig3(measured['same_kernel']['median'])}×" if same else ""),
        records=records)
    worst_scene = max(nmse, key=nmse.get)
    what = (f"best-scene speed-up over {baseline} ({best_scene})" if up_to
            else f"median speed-up over {baseline} ({len(ratio)} scenes)")
    other = f"median {sig3(med)}×" if up_to else f"best scene {sig3(best)}× ({best_scene})"
    words = None
    if unreachable and verdict != "holds":
        words = f"unreachable in this venue (the scenes' ceiling is at most {sig3(ceiling)}×)"
    return headline(res, what=what, value=decider, unit="x", interval=decider_iv,
                    thesis=("up to " if up_to else "") + f"{figure:g}×"
                    + (f" at NMSE <= {nmse_limit:g}" if nmse_limit else ""), verdict_words=words,
                    note=f"{other}; speed {speed_words};"
                         f" ceiling {sig3(np.median(list(sp.ceiling.values())))}× (median; up to"
                         f" {sig3(ceiling)}×), above the floor"
                         f" {sig3(np.median(list(sp.above_floor.values())))}×"
                         + (f"; same kernel (vs {same}) {sig3(measured['same_kernel']['median'])}×" if same else "")
                         + (f"; {size_note}" if size_note else "") + (f"; {ops_note}" if ops_note else "")
                         + f"; worst NMSE {sig3(nmse[worst_scene])} ({worst_scene})"
                         + (f", error {'holds' if ok_err else 'fails'}" if nmse_limit else ""))



def _operations(method, baseline, quick, measured) -> str:
    """Float operations per covered pixel of baseline and method, counted as their code runs
    (:mod:`evaluation.analysis.op_counts`), into ``measured["operations_per_pixel"]``."""
    from shadebench.evaluation.analysis.op_counts import METHODS, SCENE, operation_table
    if method not in METHODS or baseline not in METHODS:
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
    from shadebench.evaluation.analysis.size_curve import METHODS, curve_of, reached_at, size_curve
    if method not in METHODS:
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


@register_claim("C-V4c", chapter=3, thesis="V4: shading 1.5 times faster (chapter 6)",
                description="Phong with spherical-angular normals (recurrence + cos approx) vs classic Phong")
def claim_v4c(quick=False, log=print):
    """C-V4c: shading-pass time ratio of ``phong`` to ``v4-approx`` (spherical-angular normals), median
    over the medium-detail scenes, with the same-kernel ratio against ``v0-span`` beside it."""
    return _shading_claim("v4-approx", at_least("1.5", "1.5 times faster"), MEDIUM, quick)


@register_claim("C-S1", chapter=3, thesis="S1 quadratic intensity along the span: shading of an average triangle 6 times faster than Phong",
                description="quadratic intensity interpolation vs Phong")
def claim_s1(quick=False, log=print):
    """C-S1: shading-pass time ratio of ``phong`` to S1's quadratic intensity interpolation
    (``s1-quadratic``), median over the medium-detail scenes."""
    return _shading_claim("s1-quadratic", at_least("6", "6 times faster"), MEDIUM, quick)


@register_claim("C-S2", chapter=3, thesis="S2 second-order surface: up to 12 times faster than classic Phong at NMSE <= 0.00025"
                " for medium-detail objects; visual identity for dense meshes",
                description="second-order intensity surface vs Phong")
def claim_s2(quick=False, log=print):
    """C-S2: best-scene shading-pass time ratio of ``phong`` to S2's second-order surface
    (``s2-surface``) among the medium-detail scenes within the thesis's NMSE, and its NMSE on the
    dense ``sphere-high``."""
    res = _shading_claim("s2-surface", at_least("12", "up to 12 times faster"), MEDIUM, quick,
                         nmse_limit=VISUAL, up_to=True)
    dense = _speedup("s2-surface", ("sphere-high",), quick)[1]["sphere-high"]
    return dataclasses.replace(res, detail=res.detail + f"; sphere-high (dense) NMSE {dense:.2e}",
                               summary=res.summary + f"; dense sphere-high NMSE {sig3(dense)}")


@register_claim("C-S3a", chapter=3, thesis="S3: 1/sqrt(M+1) ~ 1 - (1/4+1/8+1/32) M + (1/2+1/4+1/16) M^2, max relative error 0.51 %",
                description="Chebyshev fit of the inverse root, by range of M")
def claim_s3a(quick=False, log=print):
    """C-S3a: max relative error of S3's Chebyshev fit of ``1/sqrt(M + 1)`` against the exact inverse
    root, over several ranges of ``M`` (the range is the reading)."""
    out = {}
    for lo in (-0.05, -0.1, -0.134, -0.25, -0.5):
        M = np.linspace(lo, 0, 100001)
        approx = 1 - 0.40625 * M + 0.8125 * M * M
        out[f"M in [{lo}, 0]"] = float(f"{100 * np.abs(approx * np.sqrt(1 + M) - 1).max():.4g}")
    rule = at_most("0.51", "max relative error 0.51 %")
    holds_for = [k for k, v in out.items() if rule.meets(v)]
    res = ClaimResult(
        measured=out, spread=None, unit="% max relative error",
        definition="M = |N_x|^2 - 1 along a span of unit end normals lies in [(cos psi - 1)/2, 0];"
                   f" M = -0.134 is psi = 43 deg; the printed maximum is a bound ({rule.describe()} %);"
                   " the range of M is the reading",
        verdict=combine({k: reading(v, rule) for k, v in out.items()}), rules=rule_records(rule),
        detail=("0.51 % holds for " + ", ".join(holds_for)) if holds_for else "no range reaches 0.51 %")
    return headline(res, what="max relative error for M in [-0.5, 0] (psi <= 90 deg)",
                    value=out["M in [-0.5, 0]"], unit="%", thesis="0.51 %",
                    note=("0.51 % holds for " + ", ".join(holds_for)) if holds_for else "")


@register_claim("C-S3b", chapter=3, thesis="S3: diffuse and specular terms computed 1.83 and 1.71 times faster",
                description="two points at once with the symmetric root (full model) vs Phong")
def claim_s3b(quick=False, log=print):
    """C-S3b: shading-pass time ratio of ``phong`` to S3's two points at once (``s3-chebyshev``, full
    model), median over the medium-detail scenes, against the thesis's specular figure."""
    res = _shading_claim("s3-chebyshev", at_least("1.71", "1.71 times faster (specular)"), MEDIUM, quick)
    return dataclasses.replace(res, detail=res.detail + "; measured on the full model (diffuse +"
                               " specular together), the thesis's two figures are for each term")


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


@register_claim("C-SA1", chapter=3, thesis="highlights cover about 10 % of an object's area on average",
                description="fraction of covered pixels with a visible specular term")
def claim_sa1(quick=False, log=print):
    """C-SA1: the mean share of covered pixels whose specular term in the exact Phong image is visible
    (at least one 8-bit level in some channel), over the corpus scenes."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.runner.frames import prepare
    frac = {n: round(_highlight_fraction(prepare(get_scene(n, quick))), 4) for n in scene_names()}
    mean = float(np.mean(list(frac.values())))
    rule = about("10", "about 10 %")
    res = ClaimResult(
        measured={"per_scene": frac, "mean": round(mean, 4)}, spread=round(float(np.std(list(frac.values()))), 4),
        unit="fraction of covered pixels", verdict=reading(100 * mean, rule), rules=rule_records(rule),
        definition="visible highlight: the specular part of the Phong image (exact model) >= 1/255"
                   f" in some channel; mean over the corpus; '~10 %' {rule.describe()} % (one"
                   " significant digit); spread = std",
        detail="")
    return headline(res, what="mean highlight area", value=100 * mean, unit="% of the object",
                    spread=100 * res.spread, thesis="~10 %",
                    note=f"{sig3(100 * min(frac.values()))}-{sig3(100 * max(frac.values()))} % over"
                         f" {len(frac)} scenes (spread: std)")


@register_claim("C-SA2", chapter=3, thesis="structure-adaptive shading: 1.5-2 times faster than classic at visual identity (up to 2x)",
                description="SA vs Phong, time and NMSE")
def claim_sa2(quick=False, log=print):
    """C-SA2: shading-pass time ratio of ``phong`` to structure-adaptive shading (``sa-adaptive``),
    median over the medium-detail and the low- and high-density spheres, at visual-identity NMSE
    on every scene."""
    return _shading_claim("sa-adaptive", at_least("1.5", "1.5-2 times faster"), MEDIUM + ("sphere-low", "sphere-high"),
                          quick, nmse_limit=VISUAL)


def _with_exponent(spec, n):
    objs = tuple(dataclasses.replace(o, material=dataclasses.replace(o.material, n=float(n)))
                 for o in spec.objects)
    return dataclasses.replace(spec, name=f"{spec.name}-n{n}", objects=objs)


@register_claim("C-SA3", chapter=3, thesis="the structure-adaptive gain vanishes for n < 30 (large highlights)",
                description="SA speed-up on sphere-med as a function of n")
def claim_sa3(quick=False, log=print):
    """C-SA3: time ratio of ``phong`` to ``sa-adaptive`` on ``sphere-med`` with the exponent ``n``
    replaced: no gain below ``n = 30``, a larger ratio for every ``n >= 30``, and a real gain at
    some ``n``."""
    from shadebench.core.corpus import get_scene
    base = get_scene("sphere-med", quick)
    specs = [_with_exponent(base, n) for n in (5, 10, 30, 100, 300)]
    sp = measure_speed("sa-adaptive", specs, quick)
    ratio, nmse = sp.ratio, sp.nmse
    small = [v for k, v in ratio.items() if int(k.rsplit("-n", 1)[1]) < 30]
    large = [v for k, v in ratio.items() if int(k.rsplit("-n", 1)[1]) >= 30]
    rule = at_most("1.1", "no gain (<= 1.1x) for n < 30")
    shape = all(rule.meets(v) for v in small) and min(large) > max(small)
    # a gain that can vanish: SA faster than phong (the whole 95 % interval above 1) at some n >= 30
    gain = any(sp.interval[k][0] > 1.0 for k in ratio if int(k.rsplit("-n", 1)[1]) >= 30)
    verdict = (HOLDS if gain else DEPENDS) if shape else FAILS
    measured = sp.as_measured()
    res = ClaimResult(
        measured=measured, spread={"interval_95": measured["interval_95"]},
        unit="time(phong) / time(sa-adaptive)",
        definition="sphere-med with the material's n replaced; ratios of one timing run per scene"
                   " (95 % intervals); holds if the speed-up is <= 1.1 for n < 30, larger for"
                   " every n >= 30, and SA is faster than phong (the 95 % interval above 1) at some"
                   " n >= 30; with no gain at any n the pattern holds only vacuously: depends",
        verdict=verdict, rules=rule_records(rule),
        detail=("" if gain else "SA is slower than phong at every n: there is no gain to vanish,"
                " the claim holds only vacuously") + (f"; the pattern fails" if not shape else ""),
        records=sp.records)
    return headline(res, what="largest SA speed-up for n < 30", value=max(small), unit="x",
                    thesis="no gain (<= 1.1×) for n < 30",
                    verdict_words=None if gain or not shape else "only vacuously (no gain at any n)",
                    note=f"{sig3(min(large))}-{sig3(max(large))}× for n >= 30")


@register_claim("C-COMB", chapter=3, thesis="B7 + V4 + SA together shade 3-5 times faster than Phong at visual identity",
                description="the combination vs Phong")
def claim_comb(quick=False, log=print):
    """C-COMB: shading-pass time ratio of ``phong`` to the B7 + V4 + SA combination
    (``comb-b7-v4-sa``), median over the medium-detail and the low- and high-density spheres, at
    visual-identity NMSE on every scene."""
    return _shading_claim("comb-b7-v4-sa", at_least("3", "3-5 times faster"), MEDIUM + ("sphere-low", "sphere-high"),
                          quick, nmse_limit=VISUAL)
