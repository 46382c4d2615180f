"""The measurement engine: every speed figure timed once, in several processes, in random
order, until its verdict is decided (DESIGN.md "Rules that keep the numbers honest";
READINGS.md R3).

A :class:`Comparison` is a set of jobs (built in each timing process by a ``builder``, a
module-level function returning ``{name: callable}``) and the :class:`Pair` s whose ratios
``t(baseline) / t(method)`` are wanted, each with its verdict boundary ``threshold`` (T; the
other boundary is always 1) or, for a figure no verdict reads, a relative ``precision``.

**Processes.** :class:`TimingPool` starts ``K`` fresh interpreters once
(:mod:`evaluation.timing.worker`); a comparison is built (and warmed up) in each of them and
timed in each, one process at a time, so every interval includes the process-to-process
spread (memory layout, code placement) and no verdict rests on one process.

**Order.** Every round times every job once, in a new random permutation drawn from a
seeded generator (the seed is recorded): each job follows every other about equally often,
so a job's carry-over from its predecessor is noise, not a fixed bias (the old cyclic
rotation gave every job the same predecessor in all rounds but one).

**One estimator, one interval.** Per process ``p`` the pair's figure is the median over its
rounds of the rounds' own ratios, ``m_p = median_r log(t_b / t_m)``; the estimate is
``exp(mean_p m_p)`` and the interval ``exp(mean_p m_p ± t_{K-1}(1 - a/2) s / sqrt(K))``, a
Student-t interval over the processes (the process is the unit that varies: rounds within a
process are not independent of its layout). With ``K = 1`` there is no interval (NaN).

**Stopping.** Looks happen at a fixed schedule of rounds per process (:data:`LOOKS`); the 5 %
error is spent equally over the looks (Bonferroni: level ``0.05 / len(looks)`` at each), so the
interval stays valid however early timing stops. A comparison stops at the first look at
which every pair is decided (its interval contains neither T nor 1; a precision pair: its
half-width within the target), or when the next look would not end within its budget (at the
cost per round so far; the first look always runs) (then the verdict is "undecided"
where the interval still contains T). :mod:`evaluation.timing.simulation` checks the
coverage with the stopping rule on, on synthetic processes with this host's spread.

**Disturbance.** A calibration job (fixed work, no shadebench code) runs in every round. A
round whose calibration time exceeds its process's median calibration time by more than
:data:`DISTURBED` is disturbed: it is left out of every estimate (the later looks time more
rounds), every process keeping its first undisturbed rounds, as many as the process with the
fewest has; the count is printed with the figures; a process whose calibration spread
(IQR / median) exceeds :data:`DISTURBED` marks the comparison ``disturbed``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

# wall seconds this process spent in the engine's timed rounds and in its builds (the jobs'
# warm-up calls) so far: the report's stage table reads them (evaluation.timing.timed_seconds)
SPENT = {"timed": 0.0, "build": 0.0}

ALPHA = 0.05
LOOKS = (4, 8, 16, 32)  # rounds per process at which a comparison may stop
PROCESSES = 4
DISTURBED = 0.10  # calibration IQR / median above this in a process: that look is disturbed
CALIBRATION = "calibration"


@dataclass(frozen=True)
class Pair:
    """A wanted ratio ``t(baseline) / t(method)`` (> 1: the method is faster): with
    ``threshold`` (READINGS.md's T) it is decided when its interval contains neither T nor 1;
    with ``precision`` when its half-width is at most that share of the estimate."""
    baseline: str
    method: str
    threshold: float | None = None
    precision: float | None = None

    def decided(self, est: "Estimate") -> bool:
        if self.threshold is not None:
            return self.decided_between(est, (self.threshold, 1.0))
        if self.precision is not None and math.isfinite(est.low) and math.isfinite(est.high):
            return (est.high - est.low) / 2 <= self.precision * est.value
        return False

    @staticmethod
    def decided_between(est: "Estimate", bounds) -> bool:
        """Whether the interval contains none of ``bounds`` (R3's T and 1)."""
        if not (math.isfinite(est.low) and math.isfinite(est.high)):
            return False
        t, one = bounds
        return not (est.low < t <= est.high) and not (est.low <= one < est.high)


@dataclass(frozen=True)
class Figure:
    """A figure a verdict reads that aggregates several pairs timed in the same rounds (one
    per in-scope scene): ``aggregate`` ``"sum"`` (the average triangle) or ``"median"``
    (:func:`estimate_over`), times ``scale`` (e.g. per computed vector instead of per pixel),
    decided when its interval contains neither ``threshold`` nor 1."""
    name: str
    pairs: tuple  # ((baseline, method), ...), one per in-scope scene
    aggregate: str
    threshold: float
    scale: float = 1.0

    def decided(self, est: "Estimate") -> bool:
        return Pair("", "", threshold=self.threshold / self.scale).decided_between(est, (
            self.threshold / self.scale, 1.0 / self.scale))


@dataclass(frozen=True)
class Comparison:
    """Jobs to time and the pairs whose ratios are wanted. ``builder`` is ``"module:function"``
    called as ``function(*args)`` in each timing process, returning ``{name: callable}``;
    ``budget_s`` bounds the timed seconds of the comparison over all processes."""
    name: str
    builder: str
    args: tuple = ()
    pairs: tuple = ()
    warmup: int = 1
    budget_s: float = 20.0
    figures: tuple = ()  # Figure: aggregates over pairs that verdicts read


@dataclass(frozen=True)
class Estimate:
    """A pair's figure: the estimate with its (1 - alpha) interval, and what it rests on."""
    value: float
    low: float
    high: float
    processes: int
    rounds: int  # per process
    level: float  # the confidence level of this look's interval

    def as_tuple(self) -> tuple:
        return self.value, self.low, self.high


@dataclass
class Result:
    """A timed comparison: per process, each job's times per round (seconds) and the round
    orders; the pairs' estimates at the last look, why timing stopped, the seed."""
    comparison: Comparison
    times: list  # per process: {job: [seconds per round]}
    orders: list  # per process: [[job names in the order timed] per round]
    estimates: dict = field(default_factory=dict)  # (baseline, method) -> Estimate
    figures: dict = field(default_factory=dict)  # Figure name -> Estimate (unscaled)
    stopped: str = ""  # "decided" | "budget" | "last look"
    looks: int = 0
    seed: int = 0
    timed_s: float = 0.0
    noise: list = field(default_factory=list)  # per process: the calibration's IQR / median
    dropped: list = field(default_factory=list)  # per process: rounds left out as disturbed
    kept: list = field(default_factory=list)  # per process: the indices of the rounds estimated on

    def kept_times(self, p: int) -> dict:
        """Process ``p``'s times of the rounds the estimates rest on (the same count in every
        process)."""
        idx = self.kept[p] if self.kept else slice(None)
        return {n: list(np.asarray(v)[idx]) for n, v in self.times[p].items()}
    failures: dict = field(default_factory=dict)  # job -> error text

    @property
    def disturbed(self) -> bool:
        return any(x > DISTURBED for x in self.noise if x == x)

    def estimate(self, baseline: str, method: str) -> Estimate:
        return self.estimates[(baseline, method)]

    def describe(self) -> str:
        """How the figures were made, for a claim's detail."""
        k = len(self.times)
        n = max((len(v) for v in self.times[0].values()), default=0) if self.times else 0
        drop = sum(self.dropped)
        return (f"{k} fresh processes x {n} rounds in random order (seed {self.seed}), stopped:"
                f" {self.stopped} after {self.looks} look(s); {self.timed_s:.1f} s timed"
                + (f"; {drop} of {k * n} rounds left out as disturbed (calibration more than"
                   f" {100 * DISTURBED:.0f} % above its median)" if drop else "")
                + ("; the host was disturbed during the run (calibration spread above"
                   f" {DISTURBED:.2f})" if self.disturbed else ""))


def student_t_quantile(p: float, df: int) -> float:
    """The ``p`` quantile of Student's t with ``df`` degrees of freedom (scipy's ``stdtrit``,
    what ``scipy.stats.t.ppf`` computes, without importing scipy.stats)."""
    from scipy.special import stdtrit
    return float(stdtrit(df, p))


def estimate(per_process: list, level: float) -> Estimate:
    """The engine's one estimator and interval from ``per_process``: one (baseline rounds,
    method rounds) pair of equally long, paired sequences per process (see the module
    docstring)."""
    meds, rounds = [], 0
    for a, b in per_process:
        a, b = np.asarray(a, float), np.asarray(b, float)
        ok = np.isfinite(a) & np.isfinite(b) & (a > 0) & (b > 0)
        if ok.sum() == 0:
            return Estimate(math.nan, math.nan, math.nan, len(per_process), 0, level)
        meds.append(float(np.median(np.log(a[ok] / b[ok]))))
        rounds = max(rounds, int(ok.sum()))
    k = len(meds)
    if k == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, 0, level)
    m = float(np.mean(meds))
    if k < 2:
        return Estimate(math.exp(m), math.nan, math.nan, k, rounds, level)
    s = float(np.std(meds, ddof=1))
    half = student_t_quantile(1 - (1 - level) / 2, k - 1) * s / math.sqrt(k)
    return Estimate(math.exp(m), math.exp(m - half), math.exp(m + half), k, rounds, level)


def job_estimate(per_process: list, level: float) -> Estimate:
    """One job's time from its rounds in each process (``per_process``: one sequence per
    process): the geometric mean over the processes of each process's median, with the
    Student-t interval over the processes at ``level`` (NaN ends with one process); the
    engine's estimator applied to a job alone."""
    meds, rounds = [], 0
    for v in per_process:
        v = np.asarray(v, float)
        v = v[np.isfinite(v) & (v > 0)]
        if v.size:
            meds.append(math.log(float(np.median(v))))
            rounds = max(rounds, int(v.size))
    if not meds:
        return Estimate(math.nan, math.nan, math.nan, 0, 0, level)
    m = float(np.mean(meds))
    if len(meds) < 2:
        return Estimate(math.exp(m), math.nan, math.nan, 1, rounds, level)
    half = student_t_quantile(1 - (1 - level) / 2, len(meds) - 1) * float(np.std(meds, ddof=1)) / math.sqrt(len(meds))
    return Estimate(math.exp(m), math.exp(m - half), math.exp(m + half), len(meds), rounds, level)


def estimate_over(groups_by_scene: list, aggregate: str, level: float) -> Estimate:
    """The estimator over several in-scope scenes timed in the same processes and rounds:
    ``groups_by_scene`` holds, per scene, one (baseline rounds, method rounds) pair per
    process. ``"sum"``: each round's times summed over the scenes first (the average triangle,
    READINGS.md R6), then :func:`estimate`. ``"median"``: the median over the scenes of their
    estimates, with the median of their interval ends, each scene's interval at the level
    that makes the scenes' intervals simultaneous (Bonferroni), so the median's interval keeps
    ``level``."""
    if not groups_by_scene:
        return Estimate(math.nan, math.nan, math.nan, 0, 0, level)
    k = len(groups_by_scene[0])
    if aggregate == "sum":
        per = []
        for p in range(k):
            a = np.sum([np.asarray(g[p][0], float) for g in groups_by_scene], axis=0)
            b = np.sum([np.asarray(g[p][1], float) for g in groups_by_scene], axis=0)
            per.append((a, b))
        return estimate(per, level)
    if aggregate == "median":
        each = [estimate(g, 1 - (1 - level) / len(groups_by_scene)) for g in groups_by_scene]
        return Estimate(float(np.median([e.value for e in each])), float(np.median([e.low for e in each])),
                        float(np.median([e.high for e in each])), k, min(e.rounds for e in each), level)
    raise ValueError(f"aggregate must be 'sum' or 'median', got {aggregate!r}")


def look_level(looks: tuple = LOOKS, alpha: float = ALPHA) -> float:
    """The confidence level of each look's interval: alpha spent equally over the looks."""
    return 1 - alpha / len(looks)


def seed_of(name: str, args: tuple) -> int:
    """A comparison's seed: fixed by what it times (recorded with its figures)."""
    import hashlib
    return int(hashlib.sha256(repr((name, args)).encode()).hexdigest()[:8], 16)


def permutation_rounds(names: list, rounds: int, rng: np.random.Generator) -> list:
    """``rounds`` orders of ``names`` (any hashable job names), each a new random permutation."""
    names = list(names)
    return [[names[i] for i in rng.permutation(len(names))] for _ in range(rounds)]


def run(comparison: Comparison, pool, looks: tuple = LOOKS, seed: int = 0, log=None,
        on_round=None) -> Result:
    """Time ``comparison`` in every process of ``pool`` (:class:`TimingPool`, or any object with
    ``build(comparison)``, ``rounds(comparison, orders) -> {job: [s]}`` and ``size``), look at
    the fixed schedule ``looks``, stop when every pair is decided or the budget is spent.
    ``on_round(n)`` is told each time ``n`` more rounds of one process are timed (progress)."""
    rng = np.random.default_rng(seed)
    b0 = time.perf_counter()
    names = pool.build(comparison)
    SPENT["build"] += time.perf_counter() - b0
    failures = {n: e for n, e in names.items() if isinstance(e, str)}
    jobs = [n for n in names if n not in failures]
    k = pool.size
    times = [{n: [] for n in jobs} for _ in range(k)]
    orders = [[] for _ in range(k)]
    level = look_level(looks)
    res = Result(comparison, times, orders, seed=seed, failures=failures)
    t0 = time.perf_counter()
    done = 0
    for i, target in enumerate(looks):
        for p in rng.permutation(k):  # the processes in random order too
            order = permutation_rounds(jobs, target - done, rng)
            got = pool.rounds(comparison, int(p), order)
            for n in jobs:
                times[p][n].extend(got.get(n, []))
            orders[p].extend(order)
            if on_round:
                on_round(len(order))
        done = target
        res.looks = i + 1
        res.timed_s = time.perf_counter() - t0
        masks = [undisturbed(times[p].get(CALIBRATION), len(orders[p])) for p in range(k)]
        res.dropped = [int((~m).sum()) for m in masks]
        # the same number of rounds in every process: each process's first undisturbed ones
        n_keep = min(int(m.sum()) for m in masks)
        keep = [np.flatnonzero(m)[:n_keep] for m in masks]
        res.kept = keep
        res.estimates = {(pr.baseline, pr.method): estimate(
            [(np.asarray(times[p][pr.baseline])[keep[p]], np.asarray(times[p][pr.method])[keep[p]])
             for p in range(k)], level)
            for pr in comparison.pairs if pr.baseline in jobs and pr.method in jobs}
        res.figures = {f.name: estimate_over(
            [[(np.asarray(times[p][a])[keep[p]], np.asarray(times[p][b])[keep[p]]) for p in range(k)]
             for a, b in f.pairs if a in jobs and b in jobs], f.aggregate, level)
            for f in comparison.figures}
        if log:
            log(f"[timing] {comparison.name}: look {i + 1}/{len(looks)}, {target} rounds x {k} processes")
        wanted = [pr.decided(res.estimates[(pr.baseline, pr.method)])
                  for pr in comparison.pairs if (pr.baseline, pr.method) in res.estimates]
        wanted += [f.decided(res.figures[f.name]) for f in comparison.figures]
        if wanted and all(wanted):
            res.stopped = "decided"
            break
        # the budget is a bound: the next look is started only if, at this look's cost per
        # round, it ends within it (the first look always runs)
        nxt = looks[i + 1] if i + 1 < len(looks) else None
        if nxt is not None and res.timed_s * nxt / max(target, 1) > comparison.budget_s:
            res.stopped = "budget"
            break
    else:
        res.stopped = "last look"
    SPENT["timed"] += res.timed_s
    if CALIBRATION in jobs:
        res.noise = [_spread(times[p][CALIBRATION]) for p in range(k)]
    return res


def undisturbed(calibration, rounds: int) -> np.ndarray:
    """The rounds to keep (a mask of ``rounds``): those whose calibration time is at most
    (1 + DISTURBED) times the process's median calibration time; every round when there is no
    calibration job."""
    if calibration is None or len(calibration) != rounds:
        return np.ones(rounds, bool)
    c = np.asarray(calibration, float)
    return np.isfinite(c) & (c <= (1 + DISTURBED) * np.nanmedian(c)) if rounds else np.ones(0, bool)


def _spread(v) -> float:
    v = np.asarray(v, float)
    if v.size < 4:
        return math.nan
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return float((q3 - q1) / med) if med > 0 else math.nan


def demo_jobs(small: int = 20_000, large: int = 60_000) -> dict:
    """A builder for examples and tests: two NumPy sums, ``large`` about ``large/small`` times
    the work of ``small``."""
    a, b = np.ones(small), np.ones(large)
    return {"small": lambda: float(a.sum()), "large": lambda: float(b.sum())}
