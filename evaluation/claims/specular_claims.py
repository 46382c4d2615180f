"""Claims of chapter 2 about the specular approximations B2-B8 (thesis figures quoted as
such; everything else measured by :mod:`evaluation.analysis.specular_errors` and
:mod:`evaluation.benchmarks.specular_speed`).

A bound "<= X %" holds when the measured error does not exceed X (no rounding tolerance;
:mod:`evaluation.claims.verdicts` has every rule). Errors are decided in the epicentre up to the
inflection point (READINGS.md, C-B7a's primary epicentre, applied to every B* error claim);
the zone ``cos^n >= 1/2`` is the secondary reading, reported beside it ("holds under another
reading" when only it holds). C-B6's formula is the ``cos^n >= 1/2`` zone's, so it is decided
there.
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (FAILS, HOLDS, EVERY, Part, Reading, at_least, at_most,
                                                   nearly, times, weakest, with_secondary)

DEFS = {"half": "epicentre cos^n >= 1/2", "inflection": "epicentre up to the inflection point"}
ZONE = {"half": "for cos^n >= 1/2", "inflection": "up to the inflection point"}  # short, in lines
PRIMARY, SECONDARY = "inflection", "half"  # READINGS.md C-B7a: the epicentre up to the inflection point
ERROR_VENUE = "max relative error |f - cos^n| / cos^n over n in [{lo}, {hi}], epicentre up to the inflection point"


def _error_reading(printed: str, lo="1", hi="1000", *more, zone_secondary=True) -> Reading:
    """The reading of a B* error bound "<= ``printed`` %" (and any ``more`` parts)."""
    return Reading(parts=(Part("error", at_most(printed, f"<= {printed} %"), venue=ERROR_VENUE.format(lo=lo, hi=hi),
                               unit="% (worst n)"),) + tuple(more),
                   secondary="the same bound in the epicentre cos^n >= 1/2" if zone_secondary else "",
                   context="the errors over the blooming zone and the whole range (chapter 2's table)")


def _ok(flag: bool) -> str:
    return HOLDS if flag else FAILS


def _pct(v):
    return round(100 * v, 4)


def _table():
    from shadebench.evaluation.analysis.specular_errors import error_table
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


def _error_claim(key, reading_: Reading, n_min=1.0, n_max=1000.0, extra="", zone=PRIMARY) -> ClaimResult:
    """Max relative error of ``key`` against the reading's bound, in the primary epicentre
    ``zone`` (deciding) and the other one (the secondary reading, where the reading lists it)."""
    from shadebench.evaluation.analysis.specular_errors import worst
    df = _table()
    rule = reading_.part("error").rule
    other = next(z for z in DEFS if z != zone)
    measured, where, by_zone = {}, {}, {}
    for z in DEFS:
        v, n_at = worst(df, key, f"rel_{z}", n_min, n_max)
        measured[z] = _pct(v)
        where[z] = n_at
        by_zone[z] = rule.decide(100 * v)
    verdict = with_secondary(by_zone[zone], by_zone[other]) if reading_.secondary else by_zone[zone]
    where_ok = _holds_range(df, key, f"rel_{zone}", rule.threshold / 100, n_min, n_max)
    res = ClaimResult(
        measured=measured, spread=None, unit="% max relative error (worst n)",
        definition=f"max over n in [{n_min:g}, {n_max:g}] of |f - cos^n| / cos^n; zones: "
                   + "; ".join(f"{z} = {d} (worst at n = {where[z]:g})" for z, d in DEFS.items())
                   + f"; decided in the {DEFS[zone]}; {rule.describe()} %",
        verdict=verdict, parts={"error": by_zone[zone]},
        detail=f"{DEFS[zone]} (deciding): {by_zone[zone]}; {DEFS[other]}"
               f" ({'secondary reading' if reading_.secondary else 'context'}): {by_zone[other]}"
               + (f". {extra}" if extra else ""))
    return headline(res, what=f"max relative error {ZONE[zone]}", value=measured[zone], unit="%",
                    thesis=f"<= {rule.words.replace('<= ', '')}",
                    note=", ".join(x for x in (where_ok, f"{sig3(measured[other])} % {ZONE[other]}") if x),
                    context=(f"{DEFS[other]}: {sig3(measured[other])} % ({by_zone[other]})",))


B2 = _error_reading("3.14")


@register_claim("C-B2", chapter=2, thesis="B2 quadratic: max relative error in the epicentre <= 3.14 %;"
                " a visible highlight border for high n",
                description="quadratic approximation a x^2 + (1-a) x matched at the inflection level", reading=B2)
def claim_b2(quick=False, log=print):
    """C-B2: max relative error of the B2 quadratic against ``cos^n`` over ``n`` in the epicentre,
    with the printed coefficient ``a`` checked against its own condition and the highlight
    border at high ``n``."""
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
    return _error_claim("b2", B2, extra=(
        "The printed coefficient a = cos^(n-1)(e^(ln q/n) - 1)/cos(arctg(e^(ln q/n) - 1)) misses"
        f" its own condition f(x_q) = q by up to {max(misses):.3f} (n = 5..1000); the derived"
        " a = (x_q - q)/(x_q (1 - x_q)) is used. Border: " + "; ".join(borders)))


B3 = _error_reading("0.67", "1", "1000", Part("ratio to Schlick's", times("17", "17 times less than Schlick's"),
                                              venue="worst-case error of Schlick's function / B3's, the same zone",
                                              unit="ratio", baseline="Schlick (B1)"))


@register_claim("C-B3", chapter=2, thesis="B3 cubic (approach 1, Q = 1/2): max relative error in the"
                " epicentre <= 0.67 %, 17 times less than Schlick's",
                description="cubic matched in value at 1 and in value and slope at cos^n = 1/2", reading=B3)
def claim_b3(quick=False, log=print):
    """C-B3: max relative error of the B3 cubic (approach 1) against ``cos^n`` in the epicentre,
    and the ratio of Schlick's worst-case error to B3's; both parts must hold."""
    from shadebench.evaluation.analysis.specular_errors import worst
    base = _error_claim("b3", B3)
    df = _table()
    ratios = {z: round(worst(df, "b1", f"rel_{z}")[0] / worst(df, "b3", f"rel_{z}")[0], 2) for z in DEFS}
    err, less = B3.part("error").rule, B3.part("ratio to Schlick's").rule
    by_zone = {z: weakest(err.decide(base.measured[z]), less.decide(ratios[z])) for z in DEFS}
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured, "schlick_over_b3": ratios}, spread=None,
        unit="% max relative error; ratio of Schlick's to B3's",
        definition=base.definition + f"; ratio of the worst-case errors over n, {less.describe()}",
        verdict=with_secondary(by_zone[PRIMARY], by_zone[SECONDARY]),
        parts={"error": err.decide(base.measured[PRIMARY]), "ratio to Schlick's": less.decide(ratios[PRIMARY])},
        detail="Below its cut-off (the largest root or stationary point under x_Q) the raw"
               " cubic rises again (for n = 30 to ~34 at x ~ 0.3): the suite sets it to 0 there."
               " The monomial coefficients grow like n^2 (~3e5 at n = 1000); the suite evaluates"
               " the same cubic in powers of (x - 1), stable in float32.")
    return headline(res, what=f"max relative error {ZONE[PRIMARY]}", value=base.measured[PRIMARY], unit="%",
                    thesis="<= 0.67 %, 17× less than Schlick's",
                    note=f"Schlick's error is {sig3(ratios[PRIMARY])}× B3's; {_note(base)}",
                    context=(f"{DEFS[SECONDARY]}: {sig3(base.measured[SECONDARY])} %, Schlick's error"
                             f" {sig3(ratios[SECONDARY])}× B3's ({by_zone[SECONDARY]})",))


B4 = _error_reading("3", "1", "1000", Part("monotone", at_most("0", "positive and monotonically decreasing in the blooming zone"),
                                           venue="n values of the grid where the cubic is not strictly decreasing"
                                                 " on [x_G, x_Q] (2001 points)", unit="count"))


@register_claim("C-B4", chapter=2, thesis="B4 cubic (approach 2, Q = 1/2, G = 1/18): <= 3 % in the"
                " epicentre; positive and monotonically decreasing to G in the blooming zone",
                description="cubic through 1, Q and G", reading=B4)
def claim_b4(quick=False, log=print):
    """C-B4: max relative error of the B4 cubic (approach 2) in the epicentre, and whether it stays
    positive and decreasing over the blooming zone for every ``n``."""
    from shadebench.evaluation.analysis.specular_errors import N_GRID
    from shadebench.renderer.shading.specular import setup_b4
    base = _error_claim("b4", B4)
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
    mono = B4.part("monotone").rule.decide(len(non_mono))
    err = base.verdict
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured,
                  "not_monotone_for_n_from": float(min(non_mono)) if non_mono else None,
                  "not_monotone_count": len(non_mono)},
        spread=None, unit="% max relative error; smallest n where the blooming part is not monotone",
        definition=base.definition + "; monotone: the cubic strictly decreases from x_Q to"
                   " x_G = G^(1/n) (checked on 2001 points); both parts must hold",
        verdict=weakest(err, mono), parts={"error": base.parts["error"], "monotone": mono},
        detail=("the cubic is monotone on [x_G, x_Q] for every n" if mono_ok else
                f"for n >= {min(non_mono):.3g} the cubic has a minimum between x_G and x_Q and rises"
                " back to G: not monotone in the blooming zone (the suite cuts it to 0 below"
                " that minimum)"))
    return headline(res, what=f"max relative error {ZONE[PRIMARY]}",
                    value=base.measured[PRIMARY], unit="%",
                    thesis="<= 3 %, monotone in the blooming zone",
                    note=_note(base) + ("; monotone for every n" if mono_ok else
                                        f"; not monotone for n >= {sig3(min(non_mono))}"),
                    context=base.context)


B5 = _error_reading("4")


@register_claim("C-B5", chapter=2, thesis="B5 piecewise cubic + x/(alpha - beta x): max relative error <= 4 %",
                description="piecewise approximation, C1 at cos^n = 1/2", reading=B5)
def claim_b5(quick=False, log=print):
    """C-B5: max relative error of the B5 piecewise approximation against ``cos^n`` in the epicentre."""
    return _error_claim("b5", B5, extra="alpha = 2 n 0.5^(1/n), beta = 2 (n - 1) as printed"
                        " match value and slope at x_Q (tested); relative error over the whole"
                        " range is unbounded as x -> 0 (x/alpha vs x^n), so only the epicentre"
                        " zones are meaningful")


B6 = Reading(parts=(Part("error", at_most("0.29", "<= 0.29 %"),
                         venue="max relative error over n in [1, 1000], epicentre cos^n >= 1/2 (the zone"
                               " of its formula, u <= 1)", unit="% (worst n)"),
                    Part("location", at_most("1", "the maximum at the printed gamma (within 1 %)"),
                         venue="relative deviation of the maximum's gamma from the printed Lambert-W angle",
                         unit="%")),
             context="the error up to the inflection point")


@register_claim("C-B6", chapter=2, thesis="B6 logarithmic: max relative error in the epicentre <= 0.29 %,"
                " at gamma = arccos(e^kappa), kappa = (1 + ln2 W(-1/(4 ln2))) / (n W(-1/(4 ln2)))",
                description="1 - log2(1 - n log2 cos gamma)/2", reading=B6)
def claim_b6(quick=False, log=print):
    """C-B6: max relative error of the B6 logarithmic approximation in the ``cos^n >= 1/2`` epicentre,
    and where its maximum lies against the printed Lambert-W angle."""
    from shadebench.renderer.shading.specular import printed_b6_kappa
    df = _table()
    base = _error_claim("b6", B6, zone="half")
    sel = df[df.function == "b6"]
    dev = max(abs(r.rel_half_at_gamma - math.acos(math.exp(printed_b6_kappa(r.n))))
              / math.acos(math.exp(printed_b6_kappa(r.n))) for r in sel.itertuples())
    err = base.parts["error"]
    loc = B6.part("location").rule.decide(100 * dev)
    res = ClaimResult(
        measured={"max_rel_error_pct": base.measured, "location_rel_deviation": round(dev, 5)},
        spread=None, unit="% max relative error; relative deviation of the max's gamma",
        definition=base.definition + "; location compared on the 2001-point grid; both parts must hold",
        verdict=weakest(err, loc), parts={"error": err, "location": loc}, detail=base.detail)
    return headline(res, what=f"max relative error {ZONE['half']}", value=base.measured["half"],
                    unit="%", thesis="<= 0.29 % at the printed gamma",
                    note=(f"exceeds the bound by {sig3(base.measured['half'] - 0.29)} points; " if err != HOLDS else "")
                    + f"location of the maximum off the printed gamma by {sig3(100 * dev)} %",
                    context=base.context)


B7A = Reading(parts=(Part("error n >= 25", at_most("2", "<= 2 % (25 <= n <= 1000)"),
                          venue=ERROR_VENUE.format(lo=25, hi=1000), unit="% (worst n)"),
                     Part("error n < 25", at_most("3", "<= 3 % (n < 25)"),
                          venue=ERROR_VENUE.format(lo=1, hi=25), unit="% (worst n)"),
                     Part("ratio to Schlick's", nearly("5", "nearly five times less than Schlick's (L219)"),
                          venue="worst-case error of Schlick's function / B7's over 25 <= n <= 1000",
                          unit="ratio", baseline="Schlick (B1)")),
              secondary="the same three parts in the epicentre cos^n >= 1/2")


@register_claim("C-B7a", chapter=2, thesis="B7 cosine-quadratic: max relative error in the epicentre"
                " <= 2 % for 25 <= n <= 1000, <= 3 % otherwise; about 5 times less than Schlick's",
                description="(zeta (cos gamma - 1) + 1)^2, zeta = 7n/16", reading=B7A)
def claim_b7a(quick=False, log=print):
    """C-B7a: max relative error of the B7 cosine-quadratic for ``25 <= n <= 1000`` and for smaller
    ``n`` in the epicentre up to the inflection point, and the ratio of Schlick's worst-case error
    to B7's; the ``cos^n >= 1/2`` zone is the secondary reading."""
    from shadebench.evaluation.analysis.specular_errors import worst
    df = _table()
    measured, by_zone, parts = {}, {}, {}
    r_hi, r_lo, r_less = (B7A.part("error n >= 25").rule, B7A.part("error n < 25").rule,
                          B7A.part("ratio to Schlick's").rule)
    for z in DEFS:
        hi = worst(df, "b7", f"rel_{z}", 25, 1000)[0]
        lo = worst(df, "b7", f"rel_{z}", 1, 25)[0]
        ratio = worst(df, "b1", f"rel_{z}", 25, 1000)[0] / hi
        measured[z] = {"n_25_1000_pct": _pct(hi), "n_below_25_pct": _pct(lo),
                       "schlick_over_b7": round(ratio, 2)}
        parts[z] = {"error n >= 25": r_hi.decide(100 * hi), "error n < 25": r_lo.decide(100 * lo),
                    "ratio to Schlick's": r_less.decide(ratio)}
        by_zone[z] = weakest(*parts[z].values())
    m, o = measured[PRIMARY], measured[SECONDARY]
    res = ClaimResult(
        measured=measured, spread=None, unit="% max relative error; ratio Schlick/B7",
        definition="; ".join(f"{z} = {d}" for z, d in DEFS.items()) + "; decided up to the inflection"
                   " point; 'nearly five times' " + r_less.describe() + "; all three parts must hold",
        verdict=with_secondary(by_zone[PRIMARY], by_zone[SECONDARY]), parts=parts[PRIMARY],
        detail="for n < 16/7 the root 1 - 16/(7n) is negative: B7 does not reach 0 at grazing"
               " (at n = 1 its value at x = 0 is (9/16)^2 = 0.32)")
    return headline(res, what=f"max relative error for 25 <= n <= 1000, {ZONE[PRIMARY]}",
                    value=m["n_25_1000_pct"], unit="%",
                    thesis="<= 2 % (n >= 25), <= 3 % (n < 25), nearly 5× less than Schlick's",
                    note=f"{sig3(m['n_below_25_pct'])} % for n < 25; Schlick's error is"
                         f" {sig3(m['schlick_over_b7'])}× B7's",
                    context=(f"{DEFS[SECONDARY]} (secondary): {sig3(o['n_25_1000_pct'])} % (n >= 25),"
                             f" {sig3(o['n_below_25_pct'])} % (n < 25), Schlick's {sig3(o['schlick_over_b7'])}×"
                             f" ({by_zone[SECONDARY]})",))


B7B = Reading(parts=(Part("root", at_most("1e-9", "root at arccos(1 - 16/(7n))"),
                          venue="relative deviation of the compiled function's first zero (bisection) from the"
                                " printed angle, worst of n in {3, 5, 10, 30, 100, 300, 1000}", unit="relative"),
                     Part("radius", at_most("1", "radius of curvature 4/(7n - 8) there"),
                          venue="relative deviation of 1/y'' at the root (second difference, Richardson)",
                          unit="%")))


@register_claim("C-B7b", chapter=2, thesis="B7 reaches zero at gamma = arccos(1 - 16/(7n)); radius of"
                " curvature there 4/(7n - 8)",
                description="root and curvature of the cosine-quadratic, measured on the function", reading=B7B)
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
    parts = {"root": B7B.part("root").rule.decide(worst_root),
             "radius": B7B.part("radius").rule.decide(100 * worst_radius)}
    res = ClaimResult(
        measured={"root_rel_deviation": worst_root, "radius_rel_deviation": round(float(worst_radius), 6)},
        spread=None, unit="relative deviation from the printed formulas (worst n)",
        definition="n in {3, 5, 10, 30, 100, 300, 1000}; root by bisection on the compiled"
                   " function; radius 1/y'' of y(gamma) by a one-sided second difference"
                   " (h = 1e-3 gamma_0, Richardson-extrapolated) at the root, where y' = 0; the printed '16/7 n' read as 16/(7n);"
                   " holds if the root is the printed one to 1e-9 and the radius to 1 % (the"
                   " second difference's accuracy)",
        verdict=weakest(*parts.values()), parts=parts,
        detail="derivation: y = (zeta(cos g - 1) + 1)^2 vanishes with y' = 0 and"
               " y'' = 2 zeta^2 sin^2 g0 = 2(2 zeta - 1), so r = 1/(4 zeta - 2) = 4/(7n - 8)")
    return headline(res, what="radius of curvature at the root off 4/(7n - 8) by",
                    value=100 * worst_radius, unit="%",
                    thesis="root arccos(1 - 16/(7n)), radius 4/(7n - 8)",
                    note=f"root off the printed angle by {sig3(worst_root)} (relative)")


B7C = Reading(parts=(Part("B7", at_most("1", "no unnatural lighting for B7 (<= 1 %)"),
                          venue="excess light of the blooming zone, worst n in [5, 1000]",
                          unit="% of the specular energy"),
                     Part("Schlick", at_least("5", "unnatural lighting for Schlick (> 5 %)"),
                          venue="the same for Schlick's function", unit="% of the specular energy")))


@register_claim("C-B7c", chapter=2, thesis="B7: no unnatural lighting in the blooming zone, unlike Schlick",
                description="excess light of the blooming zone: B7 vs Schlick", reading=B7C)
def claim_b7c(quick=False, log=print):
    """C-B7c: the excess light that B7 and Schlick's function add in the blooming zone, as a share of
    the total specular energy, worst over ``n``."""
    from shadebench.evaluation.analysis.specular_errors import worst
    df = _table()
    b7, n7 = worst(df, "b7", "excess_bloom", 5, 1000)
    b7_all, _ = worst(df, "b7", "excess_bloom", 1, 1000)
    b1, n1 = worst(df, "b1", "excess_bloom", 5, 1000)
    parts = {"B7": B7C.part("B7").rule.decide(100 * b7), "Schlick": B7C.part("Schlick").rule.decide(100 * b1)}
    res = ClaimResult(
        measured={"b7_excess_pct_n5_1000": _pct(b7), "b7_excess_pct_all_n": _pct(b7_all),
                  "schlick_excess_pct_n5_1000": _pct(b1), "schlick_worst_n": n1},
        spread=None, unit="% of the total specular energy added in the blooming zone",
        definition="excess = int over gamma_Q..pi/2 of max(f - cos^n, 0) / int over 0..pi/2 of"
                   " cos^n (uniform in gamma); 'no unnatural lighting': <= 1 % for n >= 5;"
                   " Schlick's 'unnatural' tail: > 5 %; both parts must hold",
        verdict=weakest(*parts.values()), parts=parts,
        detail="for n < 5 B7 exceeds cos^n in the blooming zone too (it does not reach 0 for"
               " n < 16/7)")
    return headline(res, what="B7's excess light in the blooming zone (n >= 5)", value=_pct(b7),
                    unit="% of the specular energy", thesis="none for B7 (<= 1 %), unnatural for Schlick",
                    note=f"Schlick's {sig3(_pct(b1))} % (worst at n = {sig3(n1)})")


def kernel_venue():
    """The kernel venue's one run (C-B7d and the chapter-2 kernel table), timed until C-B7d's
    deciding ratio (Schlick / B7, throughput, float64) clears its T and 1."""
    from shadebench.evaluation.benchmarks.specular_speed import kernel_benchmark
    t = B7D.part("speed").rule.threshold
    return kernel_benchmark(thresholds=((("b1", "float64", "throughput"), ("b7", "float64", "throughput"), t),))


B7D = Reading(parts=(Part("speed", times("1.7", "1.7 times faster"),
                          venue="kernel throughput: one evaluation of the function after per-material set-up"
                                " (out[i] = f(x[i]), 4096 in-cache values over the epicentre at n = 30), float64,"
                                " one thread", unit="time(Schlick) / time(B7)", baseline="Schlick (B1)"),),
              context="kernel latency, float32, the render venue, GLSL on llvmpipe")


@register_claim("C-B7d", chapter=2, thesis="B7 is computed 1.7 times faster than Schlick's function (software)",
                description="speed ratio Schlick / B7, kernel throughput float64", reading=B7D)
def claim_b7d(quick=False, log=print):
    """C-B7d: time ratio of Schlick's function to B7 in the kernel throughput venue, float64 (the
    deciding venue, READINGS.md R1); latency, float32, render and GLSL venues are context."""
    from shadebench.evaluation.benchmarks.specular_speed import ratio, render_benchmark
    kb = kernel_venue()  # the same (cached) run as the report's chapter-2 kernel table
    measured, spread = {}, {}
    rule = B7D.part("speed").rule
    for dtype in ("float64", "float32"):
        for venue in ("throughput", "latency"):
            r, lo, hi = ratio(kb, "b1", "b7", dtype, venue)
            key = f"kernel_{venue}_{dtype}"
            measured[key], spread[key] = round(r, 3), [round(lo, 3), round(hi, 3)]
    from shadebench.evaluation.runner.records import paired_rounds
    from shadebench.evaluation.timing.engine import estimate_over, look_level
    rb = render_benchmark(quick)
    for dtype in ("float64", "float32"):
        sel = rb[rb.dtype == dtype]
        b1, b7 = sel[sel.function == "b1"].set_index("scene"), sel[sel.function == "b7"].set_index("scene")
        groups = [paired_rounds(b1.loc[s].to_dict(), b7.loc[s].to_dict()) for s in b1.index]
        r, lo, hi = (estimate_over(groups, "median", look_level()).as_tuple() if all(groups)
                     else (float("nan"),) * 3)  # same runs only
        key = f"render_{dtype}"
        measured[key], spread[key] = round(r, 3), [round(lo, 3), round(hi, 3)]
    glsl_note = ""
    try:  # the real shader pipeline: GLSL fragment shaders on Mesa's llvmpipe, one thread
        from shadebench.evaluation.benchmarks.frame import (glsl_ratio, glsl_specular_benchmark_cached,
                                                             glsl_timing)
        times_, gl_name = glsl_specular_benchmark_cached(quick)
        for key, base in (("glsl_frame", None), ("glsl_specular_only", "none")):
            r = glsl_ratio(times_, "b1", "b7", base)
            measured[key], spread[key] = round(r["median"], 3), [round(r["low"], 3), round(r["high"], 3)]
        glsl_note = (f". glsl: {gl_name}, LP_NUM_THREADS=1, frame = clear + draw + glFinish on"
                     " the chapter-2 scenes, b1 and b7 in the fragment shader (float32); median over"
                     " the scenes of each scene's engine estimate over the timing processes"
                     f" ({glsl_timing(quick)})")
    except Exception as e:  # noqa: BLE001 - the venue is optional; say why it is missing
        glsl_note = f". glsl venue unavailable ({type(e).__name__}: {e})"
    key = "kernel_throughput_float64"
    verdict = rule.decide(measured[key], spread[key])
    context = tuple(f"{k.replace('_', ' ')}: {sig3(v)}× (95 % {sig3(spread[k][0])}-{sig3(spread[k][1])})"
                    f" [{rule.decide(v, spread[k])} if it decided]" for k, v in measured.items() if k != key)
    res = ClaimResult(
        measured=measured, spread=spread, unit="time(Schlick) / time(B7)",
        definition="kernel_throughput: out[i] = f(x[i]), 4096 in-cache values, SIMD where it"
                   " vectorises; kernel_latency: dependent chain a = f(x + eps a); inputs over the"
                   " epicentre at n = 30. render: shading pass of phong-b1 / phong-b7 (median over"
                   " the chapter-2 scenes). spread: the measurement engine's 95 % interval (a"
                   " Student-t interval over its timing processes of each process's median per-round"
                   " log ratio; render: the median over the scenes of one run per scene). Decided by kernel throughput float64 alone"
                   f" (R3 on its interval, {rule.describe()}); every other venue is context",
        verdict=verdict, parts={"speed": verdict},
        detail=f"timing (kernel venue): {kb.attrs.get('timing', 'not recorded')}; context venues (never"
               " deciding): " + "; ".join(context) + glsl_note)
    return headline(res, what="speed-up Schlick/B7, kernel throughput (float64)", value=measured[key],
                    unit="x", interval=spread[key], thesis="1.7×",
                    note="context: " + ", ".join(f"{k.replace('_', ' ')} {sig3(v)}×"
                                                 for k, v in measured.items() if k != key),
                    context=context)


B8A = Reading(parts=(Part("error", at_most("1.1", "<= 1.1 % (k = 2)"), venue=ERROR_VENUE.format(lo=2, hi=1000),
                          unit="% (worst n)"),
                     Part("error k = 3", at_most("0.7", "<= 0.7 % (k = 3)"), venue=ERROR_VENUE.format(lo=2, hi=1000),
                          unit="% (worst n)")),
              secondary="the same bounds in the epicentre cos^n >= 1/2")


@register_claim("C-B8a", chapter=2, thesis="B8 cos^k(eta gamma): max relative error in the epicentre"
                " <= 1.1 % for k = 2, <= 0.7 % for k = 3",
                description="cos^k(eta gamma) matched at the inflection point", reading=B8A)
def claim_b8a(quick=False, log=print):
    """C-B8a: max relative error of B8's ``cos^k(eta gamma)`` for ``k = 2`` and ``k = 3`` against
    ``cos^n`` (``n >= 2``) in the epicentre; both must hold."""
    k2 = _error_claim("b8k2", B8A, n_min=2)
    k3_reading = Reading(parts=(Part("error", B8A.part("error k = 3").rule),), secondary=B8A.secondary)
    k3 = _error_claim("b8k3", k3_reading, n_min=2)
    r2, r3 = B8A.part("error").rule, B8A.part("error k = 3").rule
    by_zone = {z: weakest(r2.decide(k2.measured[z]), r3.decide(k3.measured[z])) for z in DEFS}
    res = ClaimResult(
        measured={"k2": k2.measured, "k3": k3.measured}, spread=None,
        unit="% max relative error (worst n)",
        definition=k2.definition.replace("[2, 1000]", "[2, 1000] (eta is undefined at n = 1)"),
        verdict=with_secondary(by_zone[PRIMARY], by_zone[SECONDARY]),
        parts={"error": r2.decide(k2.measured[PRIMARY]), "error k = 3": r3.decide(k3.measured[PRIMARY])},
        detail=f"{DEFS[PRIMARY]} (deciding): {by_zone[PRIMARY]}; {DEFS[SECONDARY]} (secondary): {by_zone[SECONDARY]}"
               ". The printed eta = arccos((n/(n-1))^(n/2k))/arctg(1/sqrt(n-1)) takes arccos of a"
               " number > 1 (undefined for every n > 1); derived: arccos(((n-1)/n)^(n/2k)).")
    return headline(res, what=f"max relative error k = 2 {ZONE[PRIMARY]}", value=k2.measured[PRIMARY],
                    unit="%", thesis="<= 1.1 % (k = 2), <= 0.7 % (k = 3)",
                    note=f"k = 3: {sig3(k3.measured[PRIMARY])} %",
                    context=(f"{DEFS[SECONDARY]} (secondary): k = 2 {sig3(k2.measured[SECONDARY])} %,"
                             f" k = 3 {sig3(k3.measured[SECONDARY])} % ({by_zone[SECONDARY]})",))


B8B_LENGTH = 4096  # the chapter-2 kernel tables' length (evaluation.benchmarks.specular_speed.SIZE)
B8B = Reading(parts=(Part("table size", at_least("2.5", "three orders of magnitude less table data (~3: >= 2.5)"),
                          venue=f"table entries for n in [1, 1000] (L227): a {B8B_LENGTH}-entry table of cos^n per n"
                                " against one cos^k table plus eta per n", unit="orders of magnitude",
                          baseline="a table per n"),),
              context="other table lengths (256, 1024, 65536)", by_construction=True)


@register_claim("C-B8b", chapter=2, thesis="B8 needs a table for one power instead of all n: three orders"
                " of magnitude less table data",
                description="table sizes: cos^n for every n vs cos^k once plus eta per n", reading=B8B)
def claim_b8b(quick=False, log=print):
    """C-B8b: the ratio of the classic table entries (``cos^n`` for every integer ``n``) to B8's (one
    ``cos^k`` table plus ``eta`` per ``n``), in orders of magnitude, at the chapter-2 table length
    (arithmetic: true by construction); other lengths are context."""
    from shadebench.evaluation.benchmarks.specular_speed import SIZE
    assert SIZE == B8B_LENGTH, "the chapter-2 table length changed: update C-B8b's declared reading"
    n_values = 1000  # integer exponents 1..1000, the thesis's range
    ratios = {f"T={t}": round(n_values * t / (t + n_values), 1) for t in (256, 1024, 4096, 65536)}
    orders = {k: round(math.log10(v), 2) for k, v in ratios.items()}
    rule = B8B.part("table size").rule
    key = f"T={B8B_LENGTH}"
    verdict = rule.decide(orders[key])
    res = ClaimResult(
        measured={"ratio": ratios, "orders_of_magnitude": orders}, spread=None,
        unit="classic table entries / B8 table entries",
        definition="classic: a T-entry table of cos^n for each integer n in 1..1000 (1000 T);"
                   f" B8: one T-entry table of cos^k plus 1000 values of eta (T + 1000); T = {B8B_LENGTH};"
                   f" {rule.describe()}; arithmetic, true by construction (R5)",
        verdict=verdict, parts={"table size": verdict},
        detail="the ratio 1000 T/(T + 1000) approaches 10^3 only for tables much longer than"
               " 1000 entries; not an empirical finding")
    return headline(res, what=f"table-size saving with {B8B_LENGTH}-entry tables", value=orders[key],
                    unit="orders of magnitude", thesis="3 orders of magnitude", by_construction=True,
                    note="context: " + "; ".join(f"{k}: {sig3(v)}" for k, v in orders.items() if k != key),
                    context=tuple(f"{k}: {sig3(v)} orders" for k, v in orders.items() if k != key))


B9_SCENES = ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high")
B9 = Reading(parts=(Part("visual identity", at_most("0.00025", "NMSE <= 0.00025 (visual identity, L436)"),
                         venue="in-render NMSE of every phong-bX but B2 against the Mitsuba local reference, float64",
                         unit="NMSE", baseline="classic Phong's model (the reference)", scenes=B9_SCENES,
                         aggregate=EVERY),
                    Part("B2 band", at_most("0.001", "B2's NMSE in [0.00025, 0.001]"),
                         venue="worst in-render NMSE of phong-b2, float64", unit="NMSE", scenes=B9_SCENES,
                         aggregate=EVERY)))


@register_claim("C-B9", chapter=2, thesis="all approximations give images visually identical to the classic"
                " one, except B2, whose NMSE lies in [0.00025, 0.001]",
                description="in-render NMSE of phong-bX against the Mitsuba reference", reading=B9)
def claim_b9(quick=False, log=print):
    """C-B9: the worst in-render NMSE of each ``phong-bX`` over the chapter-2 scenes against the
    Mitsuba reference: visual identity for every function but B2, B2 inside the thesis's band."""
    from shadebench.evaluation.benchmarks.specular_speed import RENDER_SCENES, render_benchmark
    assert tuple(RENDER_SCENES) == B9_SCENES, "the render venue's scenes changed: update C-B9's reading"
    rb = render_benchmark(quick)
    sel = rb[(rb.dtype == "float64") & (rb.function != "b0")]
    worst_nmse = sel.groupby("function").nmse.max()
    visual, b2_hi = B9.part("visual identity").rule, B9.part("B2 band").rule
    b2_lo = at_least("0.00025")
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
        verdict=HOLDS if not failing else FAILS,
        parts={"visual identity": HOLDS if not [k for k in failing if k != "b2"] else FAILS,
               "B2 band": HOLDS if "b2" not in failing else FAILS},
        detail=("every function as claimed" if not failing
                else "not as claimed: " + ", ".join(failing)))
    worst = others.idxmax() if others.notna().any() else "none measured: every record failed"
    return headline(res, what=f"worst NMSE of the functions other than B2 ({worst})",
                    value=others.max(), thesis="<= 0.00025, B2 in [0.00025, 0.001]",
                    note=f"B2 {sig3(worst_nmse.get('b2'))}" + (f"; not as claimed: {', '.join(failing)}"
                                                              if failing else ""))
