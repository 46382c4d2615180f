"""Chapter-5 claims: C-L2, C-L5a, C-L5b, C-L6a, C-L6b, C-L10, C-L-AA.

Speed claims are measured in the ``compute`` venue of :mod:`evaluation.benchmarks.primitive_speed`
(the compiled kernel computing every coordinate and intensity of the ``lines-random`` set
into a cache-resident ring instead of a fragment list: the thesis's claims are about the cost of
interpolation; single-threaded, timed by the measurement engine in the report's timing
processes, every round a new random order; ratios and intervals by the engine's estimator); the kernel venue (fragment list written), latency and set
venues and a control (a kernel timed against itself) are in the detail. Accuracy claims are measured against the exact coverage
(:mod:`references.coverage`) unless the definition says otherwise.
"""
from __future__ import annotations

import numpy as np

from shadebench.evaluation.claims.headline import headline, sig3
from shadebench.evaluation.claims.claim_registry import ClaimResult, register_claim
from shadebench.evaluation.claims.verdicts import (BEST, FAILS, HOLDS, MEDIAN, Part, Reading, at_most,
                                                   nearly, range_of, times, up_to, weakest, with_secondary)

REPEATS = 15
PRIMARY = "compute"  # the thesis's speed claims are about computing trajectories and intensities


COMPUTE_VENUE = ("software generation, compute venue (coordinates and intensities computed, fragments into a"
                 " cache-resident ring), lines-random, integer end points, one thread")


CONTROLS = ("bresenham", "l5-circular", "gupta-sproull")  # each claim's first kernel, timed twice


def line_runs(quick: bool):
    """The report's line benchmark, read by every line claim and chapter 5's figure, in two runs
    of disjoint jobs: the verdicts' run (every line kernel in the compute venue, Bresenham and
    L2 by length class (:data:`LENGTH_CLASSES`), and a control per claim: its first kernel timed
    twice, the timing noise), timed until C-L2's classes, C-L5b's pair and C-L-AA's median are
    decided (their T and 1) or its budget is spent; and the context run (every kernel in the
    kernel and latency venues, every registered line method in the set venue), timed for its
    budget. Each ratio pairs two rows of one run (``run`` column)."""
    import pandas as pd

    from shadebench.evaluation.benchmarks.primitive_speed import line_benchmark, line_kernels
    from shadebench.evaluation.runner.frames import CLAIM_BUDGET_S
    kernels = tuple(line_kernels())
    verdicts = tuple((f"bresenham|compute {c}", f"l2-counter|compute {c}", L2.part("speed").rule.threshold)
                     for c, _, _ in LENGTH_CLASSES) + (
        ("l5-circular|compute", "l5-symmetric|compute", L5B.part("speed").rule.threshold),)
    figures = (("C-L-AA", tuple(("gupta-sproull|compute", f"{n}|compute") for n in LAA_METHODS), "median",
                LAA.part("speed").rule.threshold),)
    decided = line_benchmark("lines-random", quick, REPEATS, kernels + tuple(f"{n}#2" for n in CONTROLS),
                             ("compute",), LENGTH_CLASSES, ("bresenham", "l2-counter"), verdicts, figures,
                             CLAIM_BUDGET_S)
    context = line_benchmark("lines-random", quick, REPEATS, kernels, ("kernel", "latency", "set"))
    df = pd.concat([decided, context], ignore_index=True)
    df.attrs.update(decided.attrs)
    df.attrs["context_timing"] = context.attrs.get("timing", "")
    return df


def _speed(quick: bool, names: tuple, classes: tuple = ()):
    """The line benchmark a claim reads (``names``: the kernels it compares, each in
    :func:`line_runs`, the one run of the report)."""
    df = line_runs(quick)
    missing = [n for n in names if n not in set(df.method)]
    if missing:
        raise KeyError(f"line kernels {missing} are not in the report's line benchmark")
    return df


def _control(df, name):
    from shadebench.evaluation.benchmarks.primitive_speed import ratio
    r, s = ratio(df, name, name + "#2", PRIMARY)
    return (f"control ({name} against itself, {PRIMARY} venue): {r:.2f}x (95 % {s[0]:.2f}-{s[1]:.2f}),"
            " the timing noise")


def _venue_ratios(df, slow, fast):
    from shadebench.evaluation.benchmarks.primitive_speed import ratio
    out = []
    for venue in ("compute", "kernel", "latency", "set"):
        if ((df.method == slow) & (df.venue == venue)).any() and ((df.method == fast) & (df.venue == venue)).any():
            r, s = ratio(df, slow, fast, venue)
            out.append(f"{venue} {r:.2f}x (95 % {s[0]:.2f}-{s[1]:.2f})")
    return "; ".join(out)


def _scores(methods, sets, quick):
    from shadebench.core.primitive_sets import get_primitive_set
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.renderer.registry import PRIMITIVE, get_method
    ms = [get_method(m, PRIMITIVE) if isinstance(m, str) else m for m in methods]
    recs = score_primitives(ms, [get_primitive_set(s, quick) for s in sets], repeats=3, log=lambda *a: None)
    return {(r["method"], r["scene"]): r for r in recs}


# line-length classes of the major axis (px), fixed before measuring: low <= length < high
LENGTH_CLASSES = (("short", 1, 8), ("medium", 8, 64), ("long", 64, 1 << 20))
L2 = Reading(parts=(Part("speed", up_to("2", "up to two times faster (до двох)"),
                         venue=COMPUTE_VENUE + "; the best of the line-length classes short (1-8 px), medium"
                               " (8-64 px), long (>= 64 px)", unit="time ratio", baseline="Bresenham",
                         scenes=("lines-random",), aggregate=BEST),
                    Part("accuracy", at_most("0.5", "maximum accuracy: the same pixels (<= 1/2 px)"),
                         venue="max minor-axis deviation of L2 from the ideal line", unit="px")),
             context="the whole set, the kernel and latency venues, L1, a control; the cycle count"
                     " BP/floor(BP/2) is true by construction")


@register_claim("C-L2", chapter=5, thesis="counter-directional generation (L2): up to 2x faster linear interpolation"
                " at maximum accuracy, floor(BP/2) iterations",
                description="L2 counter-directional lines vs one-directional Bresenham", reading=L2)
def measure_l2(quick: bool = True, log=print) -> ClaimResult:
    """C-L2: time ratio of one-directional Bresenham to L2's counter-directional generation on
    ``lines-random`` per line-length class (compute venue, the measurement engine), the best class
    deciding "up to two", provided L2 stays within half a pixel of the ideal line."""
    from shadebench.core.primitive_sets import get_primitive_set
    from shadebench.renderer.registry import PRIMITIVE, get_method
    df = _speed(quick, ("bresenham", "l2-counter", "l1-statistical"), LENGTH_CLASSES)
    from shadebench.evaluation.benchmarks.primitive_speed import ratio
    r, s = ratio(df, "bresenham", "l2-counter", PRIMARY)
    by_class = {}
    for label, low, high in LENGTH_CLASSES:
        venue = f"compute {label}"
        if (df.venue == venue).any():
            by_class[label] = ratio(df, "bresenham", "l2-counter", venue)
    prims = get_primitive_set("lines-random", quick).build()
    f = get_method("l2-counter", PRIMITIVE).shade(prims)
    worst = 0.0
    for i, (x0, y0, x1, y1) in enumerate(np.floor(prims.lines + 0.5)):
        sel = f.pid == i
        x, y = f.x[sel], f.y[sel]
        if abs(y1 - y0) > abs(x1 - x0):
            ideal = x0 + (x1 - x0) * (y - y0) / (y1 - y0)
            worst = float(np.maximum(worst, np.abs(x - ideal).max()))
        elif x1 != x0:
            ideal = y0 + (y1 - y0) * (x - x0) / (x1 - x0)
            worst = float(np.maximum(worst, np.abs(y - ideal).max()))
    rule, accuracy = L2.part("speed").rule, L2.part("accuracy").rule
    best = max(by_class, key=lambda k: by_class[k][0]) if by_class else None
    bv, biv = by_class[best] if best else (float("nan"), (float("nan"), float("nan")))
    parts = {"speed": rule.decide(bv, biv), "accuracy": accuracy.decide(worst)}
    context = tuple(f"{k}: {v[0]:.2f}x (95 % {v[1][0]:.2f}-{v[1][1]:.2f})" for k, v in by_class.items()) + (
        f"whole set: {r:.2f}x (95 % {s[0]:.2f}-{s[1]:.2f})",
        f"all venues: {_venue_ratios(df, 'bresenham', 'l2-counter')}",
        f"L1 (run slices) in {PRIMARY}: {ratio(df, 'bresenham', 'l1-statistical', PRIMARY)[0]:.2f}x",
        _control(df, "bresenham"))
    return headline(ClaimResult(
        measured={"best_class": best, "speedup": bv, "by_class": {k: v[0] for k, v in by_class.items()},
                  "whole_set": r, "max_deviation_px": worst},
        spread={"interval_95": list(biv), "by_class": {k: list(v[1]) for k, v in by_class.items()}},
        unit="x (Bresenham time / L2 time)",
        definition=f"{PRIMARY} venue, lines-random ({len(prims.lines)} lines) split by major-axis length into the"
                   " classes " + ", ".join(f"{k} [{lo}, {hi})" for k, lo, hi in LENGTH_CLASSES)
                   + f"; {df.attrs.get('timing', '')}; the engine's estimate and interval; both kernels produce the"
                   f" same pixels (L2 differs only at ties); max minor-axis deviation {worst:.3f} px;"
                   f" speed: the best class, {rule.describe()}, R3 on its interval; both parts must hold",
        verdict=weakest(*parts.values()), parts=parts,
        detail="context: " + "; ".join(context) + ". With the fragment list written (kernel venue) the writes,"
               " the same for both, dominate; L2 halves only the decision updates."),
        what=f"L2 speed-up over Bresenham, best length class ({best})", value=bv, unit="x", interval=biv,
        thesis="up to 2x", note="; ".join(context[:len(by_class) + 1]), context=context)


L5A = Reading(parts=(Part("accuracy", times("1.27", "intensities 1.27 times more accurate"),
                          venue="intensity error against the disc pixel's exact coverage F(h) (diameter 1) over a"
                                " whole step, h in [-1/2, 1/2] (both pixels the model writes): the max absolute"
                                " error (the thesis's figure for its pixel models, L406), 100 001 points",
                          unit="error ratio", baseline="the square pixel model (h + 1/2)"),),
              secondary="the rms error over the same step",
              context="the box-pixel coverage (lines-random, lines-star), the nearest pixel alone, F'(0) = 4/pi")


@register_claim("C-L5a", chapter=5, thesis="circular pixel model: intensities 1.27x more accurate than the square model",
                description="L5 (h + 17/32) vs the square model (h + 1/2)", reading=L5A)
def measure_l5a(quick: bool = True, log=print) -> ClaimResult:
    """C-L5a: the ratio of the square pixel model's max absolute intensity error to L5's circular
    one, both against the disc pixel's exact coverage over a whole step; the rms is the secondary
    reading; the box-filter coverage and F'(0) are context and never decide."""
    from shadebench.renderer.primitives.pixel_models import OFFSET_17_32, disk_fraction
    sc = _scores(["l5-circular", "square-model"], ["lines-random", "lines-star"], quick)
    rr = {s: sc[("square-model", s)]["rms_coverage_error"] / sc[("l5-circular", s)]["rms_coverage_error"]
          for s in ("lines-random", "lines-star")}
    h = np.linspace(-0.5, 0.5, 100001)
    F = disk_fraction(h)
    e_sq = F - (h + 0.5)
    e_ci = F - (h + OFFSET_17_32)
    near = h >= 0
    primary = float(np.abs(e_sq).max() / np.abs(e_ci).max())
    secondary = float(np.sqrt(np.mean(e_sq ** 2)) / np.sqrt(np.mean(e_ci ** 2)))
    context = {"max, nearest pixel (h >= 0)": float(np.abs(e_sq[near]).max() / np.abs(e_ci[near]).max()),
               "rms, nearest pixel (h >= 0)": float(np.sqrt(np.mean(e_sq[near] ** 2)) / np.sqrt(np.mean(e_ci[near] ** 2))),
               "box coverage, lines-random (the square model's own definition)": float(rr["lines-random"]),
               "box coverage, lines-star": float(rr["lines-star"]),
               "F'(0) of the disc coverage (4/pi), a constant": 4 / np.pi}
    rule = L5A.part("accuracy").rule
    v_primary, v_secondary = rule.decide(primary), rule.decide(secondary)
    verdict = with_secondary(v_primary, v_secondary)
    lines = tuple(f"{k}: {v:.3f}" for k, v in context.items())
    return headline(ClaimResult(
        measured={"max_abs_error_ratio": round(primary, 4), "rms_error_ratio": round(secondary, 4),
                  "max_abs_error_square": float(np.abs(e_sq).max()), "max_abs_error_circular": float(np.abs(e_ci).max()),
                  "context": {k: round(v, 4) for k, v in context.items()}},
        spread=None, unit="x (error of the square model / error of the circular model)",
        definition="both models (h + 1/2 and h + 17/32 for a pixel at signed distance h, two pixels a"
                   " step) against the disc pixel's exact coverage F(h); deciding: the ratio of the max"
                   f" absolute errors over h in [-1/2, 1/2], {rule.describe()}; the rms over the same step"
                   " is the secondary reading; the box coverage and F'(0) = 4/pi (a constant) never decide",
        verdict=verdict, parts={"accuracy": v_primary},
        detail=f"max (deciding): {primary:.3f} ({v_primary}); rms (secondary): {secondary:.3f} ({v_secondary});"
               " context: " + "; ".join(lines)),
        what="square/circular max abs. error against the disc pixel's coverage", value=primary, unit="x",
        thesis="1.27x", note=f"rms (secondary) {sig3(secondary)}x; context: box coverage {sig3(rr['lines-random'])}x,"
                             f" F'(0) = 4/pi = {4 / np.pi:.3f} (never decides)", context=lines)


L5B = Reading(parts=(Part("speed", nearly("2", "nearly doubles the antialiasing speed"),
                          venue=COMPUTE_VENUE + "; L5 with against without its symmetry, the same loop",
                          unit="time ratio", baseline="L5 without the mirror (l5-circular)",
                          scenes=("lines-random",)),),
              context="kernel and latency venues, a control")


@register_claim("C-L5b", chapter=5, thesis="symmetry I(BP - x, MP - y) = I(x, y) nearly doubles antialiasing speed",
                description="L5 with mirrored half vs the full loop", reading=L5B)
def measure_l5b(quick: bool = True, log=print) -> ClaimResult:
    """C-L5b: time ratio of L5's full loop to its symmetric (mirrored-half) loop on ``lines-random``
    (compute venue, the measurement engine)."""
    from shadebench.evaluation.benchmarks.primitive_speed import ratio
    df = _speed(quick, ("l5-circular", "l5-symmetric"))
    r, s = ratio(df, "l5-circular", "l5-symmetric", PRIMARY)
    rule = L5B.part("speed").rule
    verdict = rule.decide(r, s)
    context = (f"all venues: {_venue_ratios(df, 'l5-circular', 'l5-symmetric')}", _control(df, "l5-circular"))
    return headline(ClaimResult(
        measured=r, spread=s, unit="x (full loop time / symmetric loop time)",
        definition=f"{PRIMARY} venue (intensities computed, fragments into a cache-resident ring), lines-random,"
                   f" same pixels and intensities (tested); 'nearly double' {rule.describe()}, R3 on its interval",
        verdict=verdict, parts={"speed": verdict},
        detail="context: " + "; ".join(context) + ". The symmetric loop halves the decision and"
               " intensity updates, not the pixel writes."),
        what="speed-up of L5 from its symmetry", value=r, unit="x", interval=s, thesis="nearly 2x", context=context)


def _l6(fit, printed: str):
    """Max abs. error of ``fit`` against the cone's volume on [0, 1] and the verdict of the
    bound "<= ``printed``" (a bound: no rounding tolerance)."""
    from shadebench.renderer.primitives.pixel_models import cone_slab_volume
    h = np.linspace(0, 1, 200001)
    e = np.abs(cone_slab_volume(h) - fit(h))
    worst = float(e.max())
    at = float(h[np.argmax(e)])
    rule = at_most(printed)
    inner = float(e[h >= 0.05].max())
    return worst, at, inner, rule, rule.decide(worst)


def _l6_reading(printed: str, fit: str) -> Reading:
    return Reading(parts=(Part("error", at_most(printed, f"abs. error <= {printed}"),
                               venue=f"max |V_exact(h) - {fit}| over 0 <= h <= 1 (200 001 points), unit-volume cone",
                               unit="volume"),),
                   context="the error for h >= 0.05; the best any quadratic can reach")


L6A, L6B = _l6_reading("0.0025", "V_fit(h)"), _l6_reading("0.015", "h(1 - h/2)")


@register_claim("C-L6a", chapter=5, thesis="conical pixel: V ~ -0.571 h^2 + 1.076 h - 6.774e-3 with abs. error <= 0.0025",
                description="L6 quadratic fit of the cone volume", reading=L6A)
def measure_l6a(quick: bool = True, log=print) -> ClaimResult:
    """C-L6a: max abs. error of L6's quadratic fit against the exact volume of the conical pixel on
    ``0 <= h <= 1``, beside the smallest error any quadratic can reach (minimax)."""
    from shadebench.renderer.primitives.pixel_models import L6A, cone_slab_volume
    fit = lambda t: L6A[0] * t * t + L6A[1] * t + L6A[2]  # noqa: E731
    worst, at, inner, rule, verdict = _l6(fit, "0.0025")
    h = np.linspace(0, 1, 20001)
    lsq = np.polyfit(h, cone_slab_volume(h), 2)
    best = _minimax_quadratic(cone_slab_volume)
    return headline(ClaimResult(
        measured={"max_abs_error": worst, "max_abs_error_h_ge_0.05": inner,
                  "best_possible_quadratic_max_abs_error": best},
        spread=None, unit="max |V_exact(h) - V_fit(h)|, 0 <= h <= 1",
        definition="unit-volume cone of base radius 1; V(h) = volume between the axis plane and a"
                   " parallel plane at distance h (the reading under which the least-squares quadratic"
                   f" is the printed one: {lsq[0]:.4f} h^2 + {lsq[1]:.4f} h {lsq[2]:+.5f}); exact V by"
                   f" integrating the cone's marginal; {rule.describe()}",
        verdict=verdict, parts={"error": verdict}, detail=f"worst at h = {at:.3f} (the constant term: V_fit(0) = -0.0068);"
                                f" {inner:.5f} on 0.05 <= h <= 1 (away from the end point). The printed"
                                " fit is the least-squares one, whose max error cannot be below its"
                                " constant term; and no quadratic can meet 0.0025 on [0, 1]: the"
                                f" minimax quadratic's max error is {best:.5f} (linear programme on"
                                " 4001 points).",
    ), what="max abs. error of the quadratic volume fit", value=worst, thesis="<= 0.0025",
        note=f"{sig3(inner)} for h >= 0.05; no quadratic can reach 0.0025 on [0, 1] (the minimax"
             f" one: {sig3(best)})")


def _minimax_quadratic(fn, points: int = 4001) -> float:
    """The smallest max |fn(h) - q(h)| over quadratics q on [0, 1] (a linear programme in
    the three coefficients and the bound, on ``points`` samples)."""
    from scipy.optimize import linprog
    h = np.linspace(0, 1, points)
    v = fn(h)
    A = np.stack([h * h, h, np.ones_like(h)], 1)
    ones = np.ones((points, 1))
    # minimise t subject to  A c - v <= t  and  v - A c <= t
    a_ub = np.vstack([np.hstack([A, -ones]), np.hstack([-A, -ones])])
    b_ub = np.concatenate([v, -v])
    res = linprog(np.array([0, 0, 0, 1.0]), A_ub=a_ub, b_ub=b_ub,
                  bounds=[(None, None)] * 3 + [(0, None)], method="highs")
    if not res.success:
        raise RuntimeError(f"minimax quadratic: {res.message}")
    return float(res.x[3])


@register_claim("C-L6b", chapter=5, thesis="conical pixel: V ~ h (1 - 0.5 h) with abs. error <= 0.015",
                description="L6 simple fit of the cone volume", reading=L6B)
def measure_l6b(quick: bool = True, log=print) -> ClaimResult:
    """C-L6b: max abs. error of L6's simple fit ``h (1 - h/2)`` against the exact volume of the conical
    pixel on ``0 <= h <= 1``."""
    fit = lambda t: t * (1 - 0.5 * t)  # noqa: E731
    worst, at, inner, rule, verdict = _l6(fit, "0.015")
    return headline(ClaimResult(
        measured=worst, spread=None, unit="max |V_exact(h) - h(1 - h/2)|, 0 <= h <= 1",
        definition=f"as C-L6a; {rule.describe()}",
        verdict=verdict, parts={"error": verdict},
        detail=f"worst at h = {at:.3f}; " + (f"exceeds 0.015 by {worst - 0.015:.5f}" if verdict != HOLDS
                                            else "within the bound"),
    ), what="max abs. error of h(1 - h/2)", value=worst, thesis="<= 0.015",
        note=(f"exceeds the bound by {sig3(worst - 0.015)} ({sig3(100 * (worst / 0.015 - 1))} %)"
              if verdict != HOLDS else "within the bound"))


def edge_gaps(tri) -> dict:
    """{(row, x): True} for every pixel strictly between the first points, on a row, of an
    edge's two walks (each direction, as two adjacent triangles walk a shared edge) when
    those points are >= 2 steps apart: where C-L10 says missed pixels are possible."""
    from shadebench.renderer.primitives.edges import trace_edge
    out = set()
    for t in tri:
        v = np.floor(t + 0.5).astype(np.int64)
        y0, y1 = int(v[:, 1].min()), int(v[:, 1].max())
        rows = y1 - y0 + 1
        for k in range(3):
            a, b = v[k], v[(k + 1) % 3]
            firsts = []
            for p, q in ((a, b), (b, a)):
                first = np.full(rows, -(1 << 30), np.int64)
                trace_edge(p[0], p[1], q[0], q[1], first, np.full(rows, 1 << 30, np.int64),
                       np.full(rows, -(1 << 30), np.int64), y0)
                firsts.append(first)
            for r in range(rows):
                f, g = firsts[0][r], firsts[1][r]
                if f != -(1 << 30) and g != -(1 << 30) and abs(f - g) >= 2:
                    for x in range(min(f, g) + 1, max(f, g)):
                        out.add((y0 + r, x))
    return out


L10 = Reading(parts=(Part("condition", at_most("0", "missed pixels only where the walks are >= 2 steps apart"),
                          venue="missed pixels of the trajectory rasteriser on mesh-edges that do not meet the"
                                " >= 2-step condition", unit="pixels", scenes=("mesh-edges",)),
                     Part("fix", at_most("0", "L10 leaves no missed pixel"), venue="missed pixels left with L10",
                          unit="pixels", scenes=("mesh-edges",))),
              context="how many pixels meet the condition; doubled pixels")


@register_claim("C-L10", chapter=5, thesis="missed pixels between adjacent polygons are possible when trajectory"
                " points are >= 2 steps apart; L10 detects and fills them during rasterisation",
                description="L10 crack detection and filling on mesh edges", reading=L10)
def measure_l10(quick: bool = True, log=print) -> ClaimResult:
    """C-L10: the missed pixels between adjacent triangles of ``mesh-edges`` with the trajectory
    rasteriser, whether each lies where an edge's two walks are >= 2 steps apart, and how many
    L10's crack filling leaves."""
    from shadebench.core.primitive_sets import get_primitive_set
    from shadebench.evaluation.runner.primitive_scores import crack_map
    from shadebench.renderer.registry import PRIMITIVE, get_method
    spec = get_primitive_set("mesh-edges", quick)
    prims = spec.build()
    base = crack_map(get_method("trajectory-raster", PRIMITIVE).shade(prims), prims)
    fixed = crack_map(get_method("l10-crack-fill", PRIMITIVE).shade(prims), prims)
    missed = np.argwhere(base == 3)
    gaps = edge_gaps(prims.triangles)
    explained = sum((int(y), int(x)) in gaps for y, x in missed)
    n_missed, n_fixed = len(missed), int((fixed == 3).sum())
    parts = {"condition": L10.part("condition").rule.decide(n_missed - explained) if n_missed > 0 else FAILS,
             "fix": L10.part("fix").rule.decide(n_fixed)}
    verdict = weakest(*parts.values())  # no missed pixel at all: "possible" is not shown
    return headline(ClaimResult(
        measured=n_missed, spread=None, unit="missed pixels without the fix",
        definition=f"mesh-edges ({len(prims.triangles)} triangles, vertices rounded to pixel centres),"
                   " trajectory rasteriser of renderer/primitives/edges.py (each triangle walks its edges in its"
                   " own winding order; spans between the first trajectory points per row); missed ="
                   " centre inside the union, filled by no triangle, filled pixels on both sides in"
                   " its row (a crack, not a silhouette pixel); condition = the pixel lies between"
                   " the first points, on its row, of the two walks of an edge (one per direction, as"
                   " two adjacent triangles walk a shared edge) that are >= 2 steps apart (along the"
                   " scanline); holds if every missed pixel meets the condition and L10 leaves none"
                   " (with no missed pixel at all the 'possible' part is not shown: fails)",
        verdict=verdict, parts=parts,
        detail=f"{explained}/{n_missed} missed pixels meet the condition ({len(gaps)} pixels meet it, so"
               f" the condition is necessary, not sufficient: 'possible'); with L10 {n_fixed} missed,"
               f" doubled pixels {int((base == 2).sum())} -> {int((fixed == 2).sum())}",
    ), what="missed pixels left with L10", value=int(n_fixed), unit="",
        thesis="possible when >= 2 steps apart; removed by the fix",
        note=f"{n_missed} missed without it, {explained} of them meeting the >= 2-step condition"
             " (the gap measured along the scanline, between the two walks' first points on a row)")


LAA_METHODS = ("l3-area", "l4-levels", "l5-symmetric")  # the complete proposed methods (L5 with its symmetry)
LAA_CONTEXT = ("l5-circular", "l6-simple", "l6-quadratic")  # L5 without its mirror; L6 is a control
LAA = Reading(parts=(Part("speed", range_of("2.2", "4.4", "2.2-4.4 times faster (2,2÷4,4)"),
                          venue=COMPUTE_VENUE + "; the median over the complete proposed antialiasing methods"
                                " L3, L4 and L5 with its symmetry", unit="time ratio",
                          baseline="Gupta-Sproull (cone filter, radius 1, 24-entry table)",
                          scenes=("lines-random",), aggregate=MEDIAN),),
              context="L5 without its mirror; L6 (Gupta-Sproull's loop with another table: a control);"
                      " the kernel venue; whether 4.4 is reached")


@register_claim("C-L-AA", chapter=5, thesis="line antialiasing 2.2-4.4x faster than Gupta-Sproull",
                description="thesis antialiasing methods (L3, L4, L5 with its symmetry) vs Gupta-Sproull", reading=LAA)
def measure_laa(quick: bool = True, log=print) -> ClaimResult:
    """C-L-AA: time ratios of Gupta-Sproull to the complete proposed antialiasing methods (L3, L4,
    L5 with its symmetry) on ``lines-random`` (compute venue, the measurement engine); the median
    over them decides; L5's full loop and L6 are context."""
    from shadebench.evaluation.benchmarks.primitive_speed import ratio
    from shadebench.evaluation.timing.engine import estimate_over, look_level
    names = LAA_METHODS + LAA_CONTEXT
    df = _speed(quick, ("gupta-sproull",) + names)
    rs = {n: ratio(df, "gupta-sproull", n, PRIMARY) for n in names}
    acc = _scores(["gupta-sproull", "l3-area", "l4-levels", "l5-circular", "l6-conical"], ["lines-random"], quick)
    gs = df[(df.method == "gupta-sproull") & (df.venue == PRIMARY)].runs.iloc[0]
    r, *s = estimate_over([list(zip(gs, df[(df.method == n) & (df.venue == PRIMARY)].runs.iloc[0]))
                           for n in LAA_METHODS], "median", look_level()).as_tuple()
    rule = LAA.part("speed").rule
    verdict = rule.decide(r, s)
    vals = [rs[n][0] for n in LAA_METHODS]
    rms = {k[0]: v["rms_coverage_error"] for k, v in acc.items()}
    context = (tuple(f"{n} (context): {rs[n][0]:.2f}x" for n in LAA_CONTEXT)
               + ("kernel venue (fragment list written): "
                  + ", ".join(f"{n} {ratio(df, 'gupta-sproull', n, 'kernel')[0]:.2f}x" for n in names),
                  _control(df, "gupta-sproull"),
                  f"4.4 reached by the median: {'yes' if r >= 4.4 else 'no'}"))
    return headline(ClaimResult(
        measured={n: round(v[0], 3) for n, v in rs.items()} | {"median_L3_L4_L5sym": round(r, 3)},
        spread={n: [round(v[1][0], 3), round(v[1][1], 3)] for n, v in rs.items()} | {"median_interval_95": list(s)},
        unit="x (Gupta-Sproull time / method time)",
        definition=f"{PRIMARY} venue (coordinates and intensities computed, fragments into a cache-resident ring),"
                   " lines-random, integer end points, Gupta-Sproull with its cone filter (radius 1), a 24-entry"
                   " distance table and three pixels per step; deciding: the median over L3, L4 and L5 with its"
                   f" symmetry, {rule.describe()}, R3 on its interval",
        verdict=verdict, parts={"speed": verdict},
        detail=f"L3, L4, L5 with symmetry: {', '.join(f'{n} {rs[n][0]:.2f}x' for n in LAA_METHODS)}; context: "
               + "; ".join(context) + ". RMS coverage error vs exact: "
               + ", ".join(f"{k} {v:.3f}" for k, v in rms.items())),
        what="median speed-up of L3, L4, L5 (symmetric) over Gupta-Sproull", value=r, unit="x",
        interval=s, thesis="2.2-4.4x", note=f"range {sig3(min(vals))}-{sig3(max(vals))}x", context=context)
