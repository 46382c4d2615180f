"""Claims of chapter 2 about the specular approximations B2-B8 (thesis figures quoted as
such; everything else measured by :mod:`evaluation.analysis.specular` and
:mod:`evaluation.benchmarks.shading`).

A bound "<= X %" holds when the measured error does not exceed X (no rounding tolerance;
:mod:`evaluation.claims.verdicts` has every rule). Errors are checked under both epicentre
definitions (``half``: ``cos^n >= 1/2``; ``inflection``: up to the inflection point); a
claim that holds under one and not the other is ``depends`` (holds under another reading).
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (rule_records, FAILS, HOLDS, about, at_least, at_most, both, combine,
                                                   reading)

DEFS = {"half": "epicentre cos^n >= 1/2", "inflection": "epicentre up to the inflection point"}
ZONE = {"half": "for cos^n >= 1/2", "inflection": "up to the inflection point"}  # short, in lines


def _ok(flag: bool) -> str:
    return HOLDS if flag else FAILS


def _pct(v):
    return round(100 * v, 4)


def _table():
    from shadebench.evaluation.analysis.specular import error_table
    return error_table()


def _holds_range(df, key, column, limit, n_min=1.0, n_max=1000.0) -> str:
    """Where on the n grid the error stays within ``limit``: "" if everywhere, else in words."""
    sel = df[(df.function == key) & (df.n >= n_min) & (df.n <= n_max)].sort_values("n")
    ok = (sel[column] <= limit).to_numpy()
    if ok.all():
        return ""
    if not ok[0]:
        good = sel.n[ok]
        return ("holds for no n" if good.empty else
                f"holds only for {int(ok.sum())} of {len(ok)} n values ({sig3(good.min())} <= n <= {sig3(good.max())})")
    return f"holds for n <= {sig3(sel.n.to_numpy()[np.argmin(ok) - 1])}"


def _note(res) -> str:
    """The note of a one-line summary (what follows the verdict)."""
    return res.summary.split("; ", 1)[1] if "; " in res.summary else ""


def _best_zone(measured: dict) -> tuple[str, str]:
    """(the zone with the smaller error, the other one): the headline reads the favourable one,
    the note the other."""
    best = min(DEFS, key=lambda z: measured[z])
    return best, next(z for z in DEFS if z != best)


def _error_claim(key, printed: str, n_min=1.0, n_max=1000.0, extra="") -> ClaimResult:
    """Max relative error of ``key`` against the bound "<= ``printed`` %", per epicentre zone."""
    from shadebench.evaluation.analysis.specular import worst
    df = _table()
    rule = at_most(printed, f"<= {printed} %")
    measured, flags, where = {}, {}, {}
    for zone in DEFS:
        v, n_at = worst(df, key, f"rel_{zone}", n_min, n_max)
        measured[zone] = _pct(v)
        where[zone] = n_at
        flags[zone] = reading(100 * v, rule)
    held = [DEFS[z] for z, ok in flags.items() if ok == HOLDS]
    best, other = _best_zone(measured)
    where_ok = _holds_range(df, key, f"rel_{best}", rule.threshold / 100, n_min, n_max)
    res = ClaimResult(
        measured=measured, spread=None, unit="% max relative error (worst n)",
        definition=f"max over n in [{n_min:g}, {n_max:g}] of |f - cos^n| / cos^n; zones: "
                   + "; ".join(f"{z} = {d} (worst at n = {where[z]:g})" for z, d in DEFS.items())
                   + f"; {rule.describe()} %",
        verdict=combine(flags), rules=rule_records(rule),
        detail=(f"holds under: {', '.join(held)}" if held else "holds under neither definition")
               + (f". {extra}" if extra else ""))
    return headline(res, what=f"max relative error {ZONE[best]}", value=measured[best], unit="%",
                    thesis=f"<= {printed} %",
                    note=", ".join(x for x in (where_ok, f"{sig3(measured[other])} % {ZONE[other]}") if x))


@register_claim("C-B2", chapter=2, thesis="B2 quadratic: max relative error in the epicentre <= 3.14 %;"
                " a visible highlight border for high n",
                description="quadratic approximation a x^2 + (1-a) x matched at the inflection level")
def claim_b2(quick=False, log=print):
    """C-B2: max relative error of the B2 quadratic against ``cos^n`` over ``n`` in both epicentre
    definitions, with the printed coefficient ``a`` checked against its own condition and the
    highlight border at high ``n``."""
    from shadebench.renderer.shading.specular import inflection, printed_b2_a, setup_b2
    misses = []
    for n in (5, 30, 100, 1000):
        _, q = inflection(n)
        x_q = q ** (1 / n)
        a = printed_b2_a(n)
        misses.append(abs(a * x_q ** 2 + (1 - a) * x_q - q))
    borders = []
    for n in (100, 1000):
        a = setup_b2(n)[0]
        root = (a - 1) / a  # where a x^2 + (1 - a) x = 0
        borders.append(f"n={n}: B2 cuts to 0 where the exact term is still {root ** n:.3f}")
    return _error_claim("b2", "3.14", extra=(
        "The printed coefficient a = cos^(n-1)(e^(ln q/n) - 1)/cos(arctg(e^(ln q/n) - 1)) misses"
        f" its own condition f(x_q) = q by up to {max(misses):.3f} (n = 5..1000); the derived"
        " a = (x_q - q)/(x_q (1 - x_q)) is used. Border: " + "; ".join(borders)))


@register_claim("C-B3", chapter=2, thesis="B3 cubic (approach 1, Q = 1/2): max relative error in the"
                " epicentre <= 0.67 %, 17 times less than Schlick's",
                description="cubic matched in value at 1 and in value and slope at cos^n = 1/2")
def claim_b3(quick=False, log=print):
    """C-B3: max relative error of the B3 cubic (approach 1) against ``cos^n`` in both epicentre
    definitions, and the ratio of Schlick's worst-case error to B3's."""
    from shadebench.evaluation.analysis.specular import worst
    base = _error_claim("b3", "0.67")
    df = _table()
    ratios = {z: round(worst(df, "b1", f"rel_{z}")[0] / worst(df, "b3", f"rel_{z}")[0], 2) for z in DEFS}
    err, less = at_most("0.67", "<= 0.67 %"), at_least("17", "17 times less than Schlick's")
    flags = {z: both(reading(base.measured[z], err), reading(ratios[z], less)) for z in DEFS}
    best, _ = _best_zone(base.measured)
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured, "schlick_over_b3": ratios}, spread=None,
        unit="% max relative error; ratio of Schlick's to B3's",
        definition=base.definition + f"; ratio of the worst-case errors over n, {less.describe()}",
        verdict=combine(flags), rules=rule_records(err, less),
        detail="Below its cut-off (the largest root or stationary point under x_Q) the raw"
               " cubic rises again (for n = 30 to ~34 at x ~ 0.3): the suite sets it to 0 there."
               " The monomial coefficients grow like n^2 (~3e5 at n = 1000); the suite evaluates"
               " the same cubic in powers of (x - 1), stable in float32.")
    return headline(res, what=f"max relative error {ZONE[best]}", value=base.measured[best], unit="%",
                    thesis="<= 0.67 %, 17× less than Schlick's",
                    note=f"Schlick's error is {sig3(ratios[best])}× B3's; {_note(base)}")


@register_claim("C-B4", chapter=2, thesis="B4 cubic (approach 2, Q = 1/2, G = 1/18): <= 3 % in the"
                " epicentre; positive and monotonically decreasing to G in the blooming zone",
                description="cubic through 1, Q and G")
def claim_b4(quick=False, log=print):
    """C-B4: max relative error of the B4 cubic (approach 2) in both epicentre definitions, and
    whether it stays positive and decreasing over the blooming zone for every ``n``."""
    from shadebench.evaluation.analysis.specular import N_GRID
    from shadebench.renderer.shading.specular import setup_b4
    base = _error_claim("b4", "3")
    non_mono = []
    for n in N_GRID[N_GRID > 1]:
        c = setup_b4(n)
        xg, xq = (1 / 18) ** (1 / n), 0.5 ** (1 / n)
        x = np.linspace(xg, xq, 2001)
        u = x - 1
        raw = 1 + u * (c[0] + u * (c[1] + u * c[2]))
        if (np.diff(raw) < -1e-12).any() or raw.min() <= 0:
            non_mono.append(n)
    mono_ok = not non_mono
    err = combine({z: reading(base.measured[z], at_most("3")) for z in DEFS})
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured,
                  "not_monotone_for_n_from": float(min(non_mono)) if non_mono else None},
        spread=None, unit="% max relative error; smallest n where the blooming part is not monotone",
        definition=base.definition + "; monotone: the cubic strictly decreases from x_Q to"
                   " x_G = G^(1/n) (checked on 2001 points); both parts must hold",
        verdict=both(err, _ok(mono_ok)), rules=base.rules,
        detail=("the cubic is monotone on [x_G, x_Q] for every n" if mono_ok else
                f"for n >= {min(non_mono):.3g} the cubic has a minimum between x_G and x_Q and rises"
                " back to G: not monotone in the blooming zone (the suite cuts it to 0 below"
                " that minimum)"))
    return headline(res, what=f"max relative error {ZONE[_best_zone(base.measured)[0]]}",
                    value=min(base.measured.values()), unit="%",
                    thesis="<= 3 %, monotone in the blooming zone",
                    note=_note(base) + ("; monotone for every n" if mono_ok else
                                        f"; not monotone for n >= {sig3(min(non_mono))}"))


@register_claim("C-B5", chapter=2, thesis="B5 piecewise cubic + x/(alpha - beta x): max relative error <= 4 %",
                description="piecewise approximation, C1 at cos^n = 1/2")
def claim_b5(quick=False, log=print):
    """C-B5: max relative error of the B5 piecewise approximation against ``cos^n`` in both epicentre
    definitions."""
    return _error_claim("b5", "4", extra="alpha = 2 n 0.5^(1/n), beta = 2 (n - 1) as printed"
                        " match value and slope at x_Q (tested); relative error over the whole"
                        " range is unbounded as x -> 0 (x/alpha vs x^n), so only the epicentre"
                        " zones are meaningful")


@register_claim("C-B6", chapter=2, thesis="B6 logarithmic: max relative error in the epicentre <= 0.29 %,"
                " at gamma = arccos(e^kappa), kappa = (1 + ln2 W(-1/(4 ln2))) / (n W(-1/(4 ln2)))",
                description="1 - log2(1 - n log2 cos gamma)/2")
def claim_b6(quick=False, log=print):
    """C-B6: max relative error of the B6 logarithmic approximation in the ``cos^n >= 1/2`` epicentre,
    and where its maximum lies against the printed Lambert-W angle."""
    from shadebench.renderer.shading.specular import printed_b6_kappa
    df = _table()
    base = _error_claim("b6", "0.29")
    sel = df[df.function == "b6"]
    dev = max(abs(r.rel_half_at_gamma - math.acos(math.exp(printed_b6_kappa(r.n))))
              / math.acos(math.exp(printed_b6_kappa(r.n))) for r in sel.itertuples())
    err = reading(base.measured["half"], at_most("0.29"))
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured, "location_rel_deviation": round(dev, 5)},
        spread=None, unit="% max relative error; relative deviation of the max's gamma",
        definition=base.definition + " (the formula is the highlight zone's, u <= 1, i.e. the"
                   " half definition); location compared on the 2001-point grid (holds within 1 %"
                   " of the printed gamma); both parts must hold",
        verdict=both(err, _ok(dev < 1e-2)), rules=base.rules, detail=base.detail)
    return headline(res, what=f"max relative error {ZONE['half']}", value=base.measured["half"],
                    unit="%", thesis="<= 0.29 % at the printed gamma",
                    note=(f"exceeds the bound by {sig3(base.measured['half'] - 0.29)} points; " if err != HOLDS else "")
                    + f"location of the maximum off the printed gamma by {sig3(100 * dev)} %")


@register_claim("C-B7a", chapter=2, thesis="B7 cosine-quadratic: max relative error in the epicentre"
                " <= 2 % for 25 <= n <= 1000, <= 3 % otherwise; about 5 times less than Schlick's",
                description="(zeta (cos gamma - 1) + 1)^2, zeta = 7n/16")
def claim_b7a(quick=False, log=print):
    """C-B7a: max relative error of the B7 cosine-quadratic for ``25 <= n <= 1000`` and for smaller
    ``n``, in both epicentre definitions, and the ratio of Schlick's worst-case error to B7's."""
    from shadebench.evaluation.analysis.specular import worst
    df = _table()
    measured, flags = {}, {}
    r_hi, r_lo, r_less = at_most("2", "<= 2 % (n >= 25)"), at_most("3", "<= 3 % (n < 25)"), \
        at_least("5", "about 5 times less than Schlick's")
    for z in DEFS:
        hi = worst(df, "b7", f"rel_{z}", 25, 1000)[0]
        lo = worst(df, "b7", f"rel_{z}", 1, 25)[0]
        ratio = worst(df, "b1", f"rel_{z}", 25, 1000)[0] / hi
        measured[z] = {"n_25_1000_pct": _pct(hi), "n_below_25_pct": _pct(lo),
                       "schlick_over_b7": round(ratio, 2)}
        flags[z] = both(both(reading(100 * hi, r_hi), reading(100 * lo, r_lo)), reading(ratio, r_less))
    best = min(DEFS, key=lambda z: measured[z]["n_25_1000_pct"])
    m = measured[best]
    res = ClaimResult(
        measured=measured, spread=None, unit="% max relative error; ratio Schlick/B7",
        definition="; ".join(f"{z} = {d}" for z, d in DEFS.items()) + "; 'about 5 times' "
                   + r_less.describe() + " (a larger ratio is better still); all three parts must hold",
        verdict=combine(flags), rules=rule_records(r_hi, r_lo, r_less),
        detail="for n < 16/7 the root 1 - 16/(7n) is negative: B7 does not reach 0 at grazing"
               " (at n = 1 its value at x = 0 is (9/16)^2 = 0.32)")
    return headline(res, what=f"max relative error for 25 <= n <= 1000, {ZONE[best]}",
                    value=m["n_25_1000_pct"], unit="%",
                    thesis="<= 2 % (n >= 25), <= 3 % (n < 25), ~5× less than Schlick's",
                    note=f"{sig3(m['n_below_25_pct'])} % for n < 25; Schlick's error is"
                         f" {sig3(m['schlick_over_b7'])}× B7's")


@register_claim("C-B7b", chapter=2, thesis="B7 reaches zero at gamma = arccos(1 - 16/(7n)); radius of"
                " curvature there 4/(7n - 8)",
                description="root and curvature of the cosine-quadratic, measured on the function")
def claim_b7b(quick=False, log=print):
    """C-B7b: the first zero of the compiled B7 (by bisection) and its radius of curvature there,
    against the printed ``arccos(1 - 16/(7n))`` and ``4/(7n - 8)``, over several ``n``."""
    from shadebench.renderer.shading.kernels import evaluate_specular
    worst_root = worst_radius = 0.0
    for n in (3, 5, 10, 30, 100, 300, 1000):
        lo, hi = 0.0, math.pi / 2  # bisection on the compiled function's first zero
        for _ in range(80):
            mid = (lo + hi) / 2
            if evaluate_specular("b7", [math.cos(mid)], n)[0] > 0:
                lo = mid
            else:
                hi = mid
        g0 = hi
        worst_root = max(worst_root, abs(g0 - math.acos(1 - 16 / (7 * n))) / g0)
        def second(h):  # one-sided second difference, left of the root
            y = evaluate_specular("b7", np.cos([g0 - 2 * h, g0 - h, g0]), n)
            return (y[0] - 2 * y[1] + y[2]) / h ** 2
        h = g0 * 1e-3
        y2 = 2 * second(h / 2) - second(h)  # Richardson: O(h^2); y' = 0, so r = 1 / y''
        worst_radius = max(worst_radius, abs(1 / y2 - 4 / (7 * n - 8)) / (4 / (7 * n - 8)))
    verdict = both(_ok(worst_root < 1e-9), _ok(worst_radius < 1e-2))
    res = ClaimResult(
        measured={"root_rel_deviation": worst_root, "radius_rel_deviation": round(float(worst_radius), 6)},
        spread=None, unit="relative deviation from the printed formulas (worst n)",
        definition="n in {3, 5, 10, 30, 100, 300, 1000}; root by bisection on the compiled"
                   " function; radius 1/y'' of y(gamma) by a one-sided second difference"
                   " (h = 1e-3 gamma_0, Richardson-extrapolated) at the root, where y' = 0; the printed '16/7 n' read as 16/(7n);"
                   " holds if the root is the printed one to 1e-9 and the radius to 1 % (the"
                   " second difference's accuracy)",
        verdict=verdict,
        detail="derivation: y = (zeta(cos g - 1) + 1)^2 vanishes with y' = 0 and"
               " y'' = 2 zeta^2 sin^2 g0 = 2(2 zeta - 1), so r = 1/(4 zeta - 2) = 4/(7n - 8)")
    return headline(res, what="radius of curvature at the root off 4/(7n - 8) by",
                    value=100 * worst_radius, unit="%",
                    thesis="root arccos(1 - 16/(7n)), radius 4/(7n - 8)",
                    note=f"root off the printed angle by {sig3(worst_root)} (relative)")


@register_claim("C-B7c", chapter=2, thesis="B7: no unnatural lighting in the blooming zone, unlike Schlick",
                description="excess light of the blooming zone: B7 vs Schlick")
def claim_b7c(quick=False, log=print):
    """C-B7c: the excess light that B7 and Schlick's function add in the blooming zone, as a share of
    the total specular energy, worst over ``n``."""
    from shadebench.evaluation.analysis.specular import worst
    df = _table()
    b7, n7 = worst(df, "b7", "excess_bloom", 5, 1000)
    b7_all, _ = worst(df, "b7", "excess_bloom", 1, 1000)
    b1, n1 = worst(df, "b1", "excess_bloom", 5, 1000)
    none = at_most("1", "none for B7 (<= 1 %)")
    verdict = both(reading(100 * b7, none), _ok(b1 > 0.05))
    res = ClaimResult(
        measured={"b7_excess_pct_n5_1000": _pct(b7), "b7_excess_pct_all_n": _pct(b7_all),
                  "schlick_excess_pct_n5_1000": _pct(b1), "schlick_worst_n": n1},
        spread=None, unit="% of the total specular energy added in the blooming zone",
        definition="excess = int over gamma_Q..pi/2 of max(f - cos^n, 0) / int over 0..pi/2 of"
                   " cos^n (uniform in gamma); 'no unnatural lighting': <= 1 % for n >= 5;"
                   " Schlick's 'unnatural' tail: > 5 %; both parts must hold",
        verdict=verdict, rules=rule_records(none),
        detail="for n < 5 B7 exceeds cos^n in the blooming zone too (it does not reach 0 for"
               " n < 16/7)")
    return headline(res, what="B7's excess light in the blooming zone (n >= 5)", value=_pct(b7),
                    unit="% of the specular energy", thesis="none for B7 (<= 1 %), unnatural for Schlick",
                    note=f"Schlick's {sig3(_pct(b1))} % (worst at n = {sig3(n1)})")


@register_claim("C-B7d", chapter=2, thesis="B7 is computed 1.7 times faster than Schlick's function (software)",
                description="speed ratio Schlick / B7 in each venue")
def claim_b7d(quick=False, log=print):
    """C-B7d: time ratio of Schlick's function to B7 in the kernel (throughput, latency), render and,
    where available, GLSL venues, in float64 and float32; each venue is a reading."""
    from shadebench.evaluation.benchmarks.shading import kernel_benchmark, ratio, render_benchmark
    kb = kernel_benchmark()  # the same (cached) run as the report's chapter-2 kernel table
    measured, spread, flags = {}, {}, {}
    rule = at_least("1.7", "1.7 times faster")
    for dtype in ("float64", "float32"):
        for venue in ("throughput", "latency"):
            r, lo, hi = ratio(kb, "b1", "b7", dtype, venue)
            key = f"kernel_{venue}_{dtype}"
            measured[key], spread[key] = round(r, 3), [round(lo, 3), round(hi, 3)]
            flags[key] = reading(r, rule, (lo, hi))
    from shadebench.evaluation.timing import median_ratio
    rb = render_benchmark(quick)
    for dtype in ("float64", "float32"):
        sel = rb[rb.dtype == dtype]
        b1, b7 = sel[sel.function == "b1"].set_index("scene"), sel[sel.function == "b7"].set_index("scene")
        r, lo, hi = median_ratio([(b1.times_ms[s], b7.times_ms[s]) for s in b1.index])  # same runs
        key = f"render_{dtype}"
        measured[key], spread[key] = round(r, 3), [round(lo, 3), round(hi, 3)]
        flags[key] = reading(r, rule, (lo, hi))
    glsl_note = ""
    try:  # the real shader pipeline: GLSL fragment shaders on Mesa's llvmpipe, one thread
        from shadebench.evaluation.benchmarks.frame import glsl_ratio, glsl_specular_benchmark_cached
        times, gl_name = glsl_specular_benchmark_cached(quick)
        for key, base in (("glsl_frame", None), ("glsl_specular_only", "none")):
            r = glsl_ratio(times, "b1", "b7", base)
            measured[key], spread[key] = round(r["median"], 3), [round(r["low"], 3), round(r["high"], 3)]
            flags[key] = reading(r["median"], rule, (r["low"], r["high"]))
        glsl_note = (f". glsl: {gl_name}, LP_NUM_THREADS=1, frame = clear + draw + glFinish on"
                     " the chapter-2 scenes, b1 and b7 in the fragment shader (float32);"
                     " glsl_frame = t(b1)/t(b7) per round; glsl_specular_only = the same of the"
                     " times above the diffuse-only shader's; per scene a ratio of medians,"
                     " the median over scenes with a 95 % interval (bootstrap of the rounds)")
    except Exception as e:  # noqa: BLE001 - the venue is optional; say why it is missing
        glsl_note = f". glsl venue unavailable ({type(e).__name__}: {e})"
    res = ClaimResult(
        measured=measured, spread=spread, unit="time(Schlick) / time(B7)",
        definition="kernel_throughput: out[i] = f(x[i]), 4096 in-cache values, SIMD where it"
                   " vectorises; kernel_latency: dependent chain a = f(x + eps a); inputs over the"
                   " epicentre at n = 30. render: shading pass of phong-b1 / phong-b7 (median over"
                   " the chapter-2 scenes of ratios within one timing run per scene). spread: the"
                   " 95 % interval (kernel: the rounds of at least 3 fresh processes pooled, a two-level"
                   " bootstrap of processes then rounds; render: a paired bootstrap of the"
                   " rounds). glsl_*: the same functions as GLSL fragment shaders on llvmpipe (see detail)."
                   f" Every timing single-threaded. Per venue: {rule.describe()} (1.7 as printed),"
                   " short if below but the interval above 1; venues are readings",
        verdict=combine(flags), rules=rule_records(rule),
        detail="per venue: " + ", ".join(f"{k} {v}" for k, v in flags.items()) + glsl_note)
    key = "kernel_throughput_float64"
    return headline(res, what="speed-up Schlick/B7, kernel throughput (float64)", value=measured[key],
                    unit="x", interval=spread[key], thesis="1.7×",
                    note="other venues " + ", ".join(f"{k.replace('_', ' ')} {sig3(v)}×"
                                                     for k, v in measured.items() if k != key))


@register_claim("C-B8a", chapter=2, thesis="B8 cos^k(eta gamma): max relative error in the epicentre"
                " <= 1.1 % for k = 2, <= 0.7 % for k = 3",
                description="cos^k(eta gamma) matched at the inflection point")
def claim_b8a(quick=False, log=print):
    """C-B8a: max relative error of B8's ``cos^k(eta gamma)`` for ``k = 2`` and ``k = 3`` against
    ``cos^n`` (``n >= 2``) in both epicentre definitions."""
    k2 = _error_claim("b8k2", "1.1", n_min=2)
    k3 = _error_claim("b8k3", "0.7", n_min=2)
    by_def = {z: both(reading(k2.measured[z], at_most("1.1")), reading(k3.measured[z], at_most("0.7")))
              for z in DEFS}
    held = [DEFS[z] for z, ok in by_def.items() if ok == HOLDS]
    best, other = _best_zone(k2.measured)
    res = ClaimResult(
        measured={"k2": k2.measured, "k3": k3.measured}, spread=None,
        unit="% max relative error (worst n)",
        definition=k2.definition.replace("[2, 1000]", "[2, 1000] (eta is undefined at n = 1)"),
        verdict=combine(by_def), rules=k2.rules + k3.rules,
        detail=(f"holds under: {', '.join(held)}" if held else "holds under neither definition")
               + ". The printed eta = arccos((n/(n-1))^(n/2k))/arctg(1/sqrt(n-1)) takes arccos of a"
               " number > 1 (undefined for every n > 1); derived: arccos(((n-1)/n)^(n/2k)).")
    return headline(res, what=f"max relative error k = 2 {ZONE[best]}", value=k2.measured[best],
                    unit="%", thesis="<= 1.1 % (k = 2), <= 0.7 % (k = 3)",
                    note=f"k = 3: {sig3(k3.measured[best])} %; {ZONE[other]}: k = 2"
                         f" {sig3(k2.measured[other])} %, k = 3 {sig3(k3.measured[other])} %")


@register_claim("C-B8b", chapter=2, thesis="B8 needs a table for one power instead of all n: three orders"
                " of magnitude less table data",
                description="table sizes: cos^n for every n vs cos^k once plus eta per n")
def claim_b8b(quick=False, log=print):
    """C-B8b: the ratio of the classic table entries (``cos^n`` for every integer ``n``) to B8's (one
    ``cos^k`` table plus ``eta`` per ``n``), in orders of magnitude, for several table lengths."""
    n_values = 1000  # integer exponents 1..1000, the thesis's range
    ratios = {f"T={t}": round(n_values * t / (t + n_values), 1) for t in (256, 1024, 4096, 65536)}
    orders = {k: round(math.log10(v), 2) for k, v in ratios.items()}
    rule = about("3", "three orders of magnitude")
    flags = {k: reading(v, rule) for k, v in orders.items()}
    res = ClaimResult(
        measured={"ratio": ratios, "orders_of_magnitude": orders}, spread=None,
        unit="classic table entries / B8 table entries",
        definition="classic: a T-entry table of cos^n for each integer n in 1..1000 (1000 T);"
                   " B8: one T-entry table of cos^k plus 1000 values of eta (T + 1000);"
                   f" 'three orders' {rule.describe()} (one printed digit); the table length T is"
                   " the reading",
        verdict=combine(flags), rules=rule_records(rule),
        detail="the ratio 1000 T/(T + 1000) approaches 10^3 only for tables much longer than"
               " 1000 entries")
    return headline(res, what="table-size saving with 4096-entry tables", value=orders["T=4096"],
                    unit="orders of magnitude", thesis="3 orders of magnitude",
                    note="; ".join(f"{k}: {sig3(v)}" for k, v in orders.items() if k != "T=4096"))


@register_claim("C-B9", chapter=2, thesis="all approximations give images visually identical to the classic"
                " one, except B2, whose NMSE lies in [0.00025, 0.001]",
                description="in-render NMSE of phong-bX against the Mitsuba reference")
def claim_b9(quick=False, log=print):
    """C-B9: the worst in-render NMSE of each ``phong-bX`` over the chapter-2 scenes against the
    Mitsuba reference: visual identity for every function but B2, B2 inside the thesis's band."""
    from shadebench.evaluation.benchmarks.shading import render_benchmark
    rb = render_benchmark(quick)
    sel = rb[(rb.dtype == "float64") & (rb.function != "b0")]
    worst_nmse = sel.groupby("function").nmse.max()
    visual, b2_lo, b2_hi = at_most("0.00025"), at_least("0.00025"), at_most("0.001")
    flags = {}
    for key, v in worst_nmse.items():
        flags[key] = (b2_lo.meets(v) and b2_hi.meets(v)) if key == "b2" else visual.meets(v)
    failing = [k for k, ok in flags.items() if not ok]
    others = worst_nmse.drop(index="b2", errors="ignore")
    res = ClaimResult(
        measured={k: float(f"{v:.3g}") for k, v in worst_nmse.items()}, spread=None,
        unit="max NMSE over the chapter-2 scenes",
        definition="visual identity = the thesis's NMSE <= 0.00025 on every scene of "
                   + ", ".join(sorted(sel.scene.unique())) + " (float64 kernels, Mitsuba"
                   " reference with exact cos^n)",
        verdict=HOLDS if not failing else FAILS, rules=rule_records(visual),
        detail=("every function as claimed" if not failing
                else "not as claimed: " + ", ".join(failing)))
    return headline(res, what=f"worst NMSE of the functions other than B2 ({others.idxmax()})",
                    value=others.max(), thesis="<= 0.00025, B2 in [0.00025, 0.001]",
                    note=f"B2 {sig3(worst_nmse.get('b2'))}" + (f"; not as claimed: {', '.join(failing)}"
                                                              if failing else ""))
