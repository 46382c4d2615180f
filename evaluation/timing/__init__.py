"""One timing estimator for speed ratios (DESIGN.md "Rules that keep the numbers honest";
issue 18): interleaved rounds in one process, per-round ratios, the median ratio and a
bootstrap 95 % interval, as many rounds as a stated precision needs (within a time budget).

A round times every job once (after ``warmup`` untimed calls), in an order rotated from
round to round so that no job always follows the same one. For a baseline ``A`` and a method
``B`` the round's ratio is ``t_A / t_B`` (> 1: ``B`` is faster); the machine's slow spells
hit both jobs of a round alike and largely cancel in the ratio, which is why ratios, not
absolute times, are reported. The estimate is the median of the per-round ratios; its 95 %
interval is the 2.5 and 97.5 percentiles of the medians of ``resamples`` bootstrap resamples
of the rounds (fixed seed: the same rounds give the same interval). Rounds go on until the
interval's half-width is at most ``precision`` times the median for every ratio asked for,
or ``budget_s`` seconds have passed (then :attr:`Timing.converged` is False and says so).

The ratio of two jobs is the ratio of their median times (so that it equals the ratio of
the two ``time_ms`` a table shows), its interval a *paired* bootstrap: the same resampled
rounds for both jobs, so a slow spell that hits a round moves both and cancels.
:func:`median_ratio` is a claim's figure over several scenes (the median of per-scene
ratios, the rounds of every scene resampled together). A ``calibration`` job (fixed work)
timed in every round measures the machine itself: its spread (:attr:`Timing.noise`) above
:data:`DISTURBED` flags a disturbed run.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["DISTURBED", "Blocked", "Ratio", "Timing", "blocked", "bootstrap_interval", "calibration_job",
           "interleaved", "median_ratio", "pooled_interval", "pooled_ratio", "ratio_of_medians",
           "timed_seconds", "warmup_seconds", "add_worker_seconds", "speed_environment",
           "tuned_allocator"]

DISTURBED = 0.10  # calibration IQR / median above this: the machine was disturbed
CALIBRATION = "calibration"

# the ids of the timing runs this process made (the frames runner adds them): a claim's
# provenance tells its timings of this run from those read from the results cache
TIMED_HERE: set = set()

# wall seconds of the job calls this process's timing loops made (:func:`interleaved`,
# :func:`blocked`): those of the timed rounds, the part of a run that must run alone on an
# idle machine and cannot be spread over cores, and those of the untimed warm-up calls before
# them (a first call may compile a kernel: work a pool could have done); the loop's own work
# between calls (the bootstrap estimates after each round) is in neither. The report's stage
# table shows both per stage
_TIMED_S = [0.0]
_WARMUP_S = [0.0]


def timed_seconds() -> float:
    """Wall seconds of the job calls of this process's timed rounds so far (warm-up calls and
    the estimator's work between calls excluded)."""
    return _TIMED_S[0]


def warmup_seconds() -> float:
    """Wall seconds of the untimed warm-up calls of this process's timing loops so far."""
    return _WARMUP_S[0]


# environment variables that change how fast the timed code runs. glibc's malloc tuning
# above all: MALLOC_TRIM_THRESHOLD_ (dask's nanny sets 65536 in its workers and, before each
# spawn, in its own process) turns off malloc's dynamic mmap threshold, so every array over
# 128 KiB a frame allocates is a fresh mmap whose pages fault in again: sphere-high's raster
# pass took 10.7 ms a frame instead of 3.1 ms. Then thread counts, preloaded libraries
SPEED_ENVIRONMENT = ("MALLOC_", "GLIBC_TUNABLES", "LD_PRELOAD", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                     "OPENBLAS_NUM_THREADS", "NUMBA_", "GALLIUM_", "LP_", "PYTHONHASHSEED")
ALLOCATOR_ENVIRONMENT = ("MALLOC_", "GLIBC_TUNABLES", "LD_PRELOAD")


def speed_environment(environ=None) -> dict:
    """The variables of :data:`SPEED_ENVIRONMENT` set in ``environ`` (None: this process's),
    sorted: a timing records the environment it ran in, so that two runs can be told apart."""
    import os
    env = os.environ if environ is None else environ
    return {k: env[k] for k in sorted(env) if k.startswith(SPEED_ENVIRONMENT)}


def tuned_allocator(env: dict) -> dict:
    """The allocator settings (:data:`ALLOCATOR_ENVIRONMENT`) among ``env``'s variables."""
    return {k: v for k, v in env.items() if k.startswith(ALLOCATOR_ENVIRONMENT)}


def add_worker_seconds(timed_s: float, warmup_s: float) -> None:
    """Count a worker process's timing loops (a sweep task's) as this process's: the run
    waited for them."""
    _TIMED_S[0] += float(timed_s)
    _WARMUP_S[0] += float(warmup_s)


@dataclass(frozen=True)
class Ratio:
    """``baseline / method`` over the rounds: median, 95 % interval, number of rounds."""
    baseline: str
    method: str
    median: float
    low: float
    high: float
    rounds: int

    @property
    def half_width(self) -> float:
        """Half the interval's width relative to the median (0.05: +-5 %)."""
        return (self.high - self.low) / 2 / self.median if self.median else float("inf")


@dataclass
class Timing:
    """Per-job times (seconds, one per round, in round order) and the ratios asked for."""
    times: dict
    ratios: dict = field(default_factory=dict)
    converged: bool = False
    elapsed_s: float = 0.0
    failures: dict = field(default_factory=dict)  # job -> the exception that removed it
    noise: float = float("nan")  # the calibration job's IQR / median (NaN: none timed)

    @property
    def disturbed(self) -> bool:
        """The calibration job's times spread more than :data:`DISTURBED` (False if none)."""
        return bool(self.noise > DISTURBED)

    def median_s(self, job: str) -> float:
        """The median time of one call of ``job``, in seconds."""
        return float(np.median(self.times[job]))


def bootstrap_interval(values, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """(median, 2.5 %, 97.5 %) of the medians of bootstrap resamples of ``values``.

    >>> m, lo, hi = bootstrap_interval([1.0, 1.1, 0.9, 1.0, 1.05])
    >>> m, lo <= m <= hi
    (1.0, True)
    """
    v = np.asarray(values, float)
    if v.size == 0 or not np.isfinite(v).all():
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    meds = np.median(v[rng.integers(0, v.size, size=(resamples, v.size))], axis=1)
    return float(np.median(v)), float(np.percentile(meds, 2.5)), float(np.percentile(meds, 97.5))


def _resampled_ratios(pairs, resamples: int, seed: int) -> np.ndarray:
    """(resamples, len(pairs)): median(a)/median(b) of each pair over resampled rounds (one
    draw of round indices per pair and resample, used for both of its jobs)."""
    rng = np.random.default_rng(seed)
    out = np.empty((resamples, len(pairs)))
    for j, (a, b) in enumerate(pairs):
        idx = rng.integers(0, a.size, size=(resamples, a.size))
        out[:, j] = np.median(a[idx], axis=1) / np.median(b[idx], axis=1)
    return out


def _clean_pairs(pairs):
    out = []
    for a, b in pairs:
        a, b = np.asarray(a, float), np.asarray(b, float)
        if a.size == 0 or a.size != b.size or not (np.isfinite(a).all() and np.isfinite(b).all()):
            return None
        out.append((a, b))
    return out or None


def ratio_of_medians(baseline_times, method_times, resamples: int = 2000,
                     seed: int = 0) -> tuple[float, float, float]:
    """(median(baseline)/median(method), 2.5 %, 97.5 %): the ratio of two jobs timed in the
    same rounds, its interval by a paired bootstrap of the rounds. NaN for no rounds, rounds
    of different runs (unequal counts) or non-finite times.

    >>> m, lo, hi = ratio_of_medians([2.0, 2.2, 1.8, 2.0], [1.0, 1.1, 0.9, 1.0])
    >>> m, lo <= m <= hi
    (2.0, True)
    """
    pairs = _clean_pairs([(baseline_times, method_times)])
    if pairs is None:
        return float("nan"), float("nan"), float("nan")
    a, b = pairs[0]
    r = _resampled_ratios(pairs, resamples, seed)[:, 0]
    return (float(np.median(a) / np.median(b)), float(np.percentile(r, 2.5)),
            float(np.percentile(r, 97.5)))


def median_ratio(pairs, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """The median over several (baseline times, method times) pairs (e.g. one per scene) of
    their ratios of medians, and its 95 % interval: every resample redraws the rounds of
    every pair, then takes the median over the pairs. NaN if any pair is unusable.

    >>> m, lo, hi = median_ratio([([2.0, 2.1, 1.9], [1.0] * 3), ([3.0] * 3, [1.0] * 3),
    ...                           ([4.0] * 3, [1.0, 1.1, 0.9])])
    >>> m, lo <= m <= hi
    (3.0, True)
    """
    clean = _clean_pairs(pairs)
    if clean is None:
        return float("nan"), float("nan"), float("nan")
    point = float(np.median([np.median(a) / np.median(b) for a, b in clean]))
    r = np.median(_resampled_ratios(clean, resamples, seed), axis=1)
    return point, float(np.percentile(r, 2.5)), float(np.percentile(r, 97.5))


def summed_ratio(pairs, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """The ratio of the times summed over several (baseline times, method times) pairs (one
    per in-scope scene: the time per "average triangle", READINGS.md R6),
    ``sum_s median(a_s) / sum_s median(b_s)``, and its 95 % interval: every resample redraws
    the rounds of every pair (paired within a pair), then sums the medians. NaN if any pair
    is unusable.

    >>> m, lo, hi = summed_ratio([([2.0, 2.1, 1.9], [1.0] * 3), ([4.0] * 3, [3.0] * 3)])
    >>> round(m, 3), lo <= m <= hi
    (1.5, True)
    """
    clean = _clean_pairs(pairs)
    if clean is None:
        return float("nan"), float("nan"), float("nan")
    point = float(sum(np.median(a) for a, _ in clean) / sum(np.median(b) for _, b in clean))
    rng = np.random.default_rng(seed)
    num, den = np.zeros(resamples), np.zeros(resamples)
    for a, b in clean:
        idx = rng.integers(0, a.size, size=(resamples, a.size))
        num += np.median(a[idx], axis=1)
        den += np.median(b[idx], axis=1)
    r = num / den
    return point, float(np.percentile(r, 2.5)), float(np.percentile(r, 97.5))


def pooled_scene_ratio(groups_by_scene, aggregate: str = "sum", resamples: int = 2000,
                       seed: int = 0) -> tuple[float, float, float]:
    """A ratio over several in-scope scenes timed in the same fresh processes:
    ``groups_by_scene`` holds, per scene, one (baseline times, method times) pair of equally
    many rounds per process. ``aggregate="sum"``: the ratio of the times summed over the
    scenes (the average triangle, READINGS.md R6), ``sum_s med(a_s) / sum_s med(b_s)``;
    ``"median"``: the median over the scenes of ``med(a_s) / med(b_s)``. Medians are of the
    pooled rounds; the 95 % interval is a two-level bootstrap (processes drawn with
    replacement, the same draw for every scene since they share the processes, then each
    drawn process's rounds, paired). NaN for no usable groups.

    >>> m, lo, hi = pooled_scene_ratio([[([2.0] * 3, [1.0] * 3), ([2.0] * 3, [1.0] * 3)],
    ...                                 [[[1.0] * 3, [1.0] * 3], [[1.0] * 3, [1.0] * 3]]])
    >>> round(m, 3)
    1.5
    """
    if aggregate not in ("sum", "median"):
        raise ValueError(f"aggregate must be 'sum' or 'median', got {aggregate!r}")
    arrays = [_process_groups(g) for g in groups_by_scene]
    if not arrays or any(a is None for a in arrays) or len({a[0].shape for a in arrays}) != 1:
        return float("nan"), float("nan"), float("nan")
    procs, rounds = _resampled_processes(arrays[0][0].shape, resamples, seed)
    num = np.stack([np.median(a) for a, _ in arrays])
    den = np.stack([np.median(b) for _, b in arrays])
    rnum = np.stack([np.median(a[procs, rounds].reshape(resamples, -1), axis=1) for a, _ in arrays])
    rden = np.stack([np.median(b[procs, rounds].reshape(resamples, -1), axis=1) for _, b in arrays])
    if aggregate == "sum":
        point, r = float(num.sum() / den.sum()), rnum.sum(0) / rden.sum(0)
    else:
        point, r = float(np.median(num / den)), np.median(rnum / rden, axis=0)
    return point, float(np.percentile(r, 2.5)), float(np.percentile(r, 97.5))


def _process_groups(groups):
    """(P, n) arrays of the rounds of P processes (each a (baseline, method) pair of equal,
    finite round lists, every process the same number of rounds), or None."""
    clean = _clean_pairs(groups)
    if clean is None or len({a.size for a, _ in clean}) != 1:
        return None
    return np.stack([a for a, _ in clean]), np.stack([b for _, b in clean])


def _resampled_processes(shape, resamples: int, seed: int):
    """Index arrays drawing, per resample, P processes with replacement and, in each drawn
    process, its n rounds with replacement: the two levels of a hierarchical bootstrap."""
    p, n = shape
    rng = np.random.default_rng(seed)
    procs = rng.integers(0, p, size=(resamples, p, 1))
    rounds = rng.integers(0, n, size=(resamples, p, n))
    return procs, rounds


def pooled_ratio(groups, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """``baseline / method`` over runs in several fresh processes (``groups``: one
    (baseline times, method times) pair of equally many rounds per process): the ratio of
    the medians of the pooled rounds, and its 95 % interval by a two-level bootstrap
    (processes drawn with replacement, then each drawn process's rounds, paired). Memory
    layout and code alignment differ per process (pyperf's reason for many processes), so
    the spread between processes is part of the interval, not hidden by one process's
    rounds. NaN for no usable groups.

    >>> m, lo, hi = pooled_ratio([([2.0, 2.1, 1.9], [1.0] * 3), ([2.2, 2.0, 2.1], [1.0, 1.1, 1.0])])
    >>> round(m, 3), lo <= m <= hi
    (2.05, True)
    """
    arrays = _process_groups(groups)
    if arrays is None:
        return float("nan"), float("nan"), float("nan")
    a, b = arrays
    procs, rounds = _resampled_processes(a.shape, resamples, seed)
    r = (np.median(a[procs, rounds].reshape(resamples, -1), axis=1)
         / np.median(b[procs, rounds].reshape(resamples, -1), axis=1))
    return (float(np.median(a) / np.median(b)), float(np.percentile(r, 2.5)),
            float(np.percentile(r, 97.5)))


def pooled_paired_ratio(groups, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """``baseline / method`` over runs in several fresh processes (``groups`` as in
    :func:`pooled_ratio`), paired: the median over all pooled rounds of each round's own ratio,
    and its 95 % interval by the same two-level bootstrap (processes, then their rounds).
    Where the host's speed changes from round to round (a co-tenant's load) and both jobs of a
    round see the same state, each round's ratio cancels it, while the ratio of the two
    medians (:func:`pooled_ratio`) moves with how many of each job's rounds fell into slow
    states (tests/evaluation/test_timing.py). NaN for no usable groups.

    >>> m, lo, hi = pooled_paired_ratio([([2.0, 3.0, 2.0], [1.0, 1.5, 1.0]), ([3.0, 2.0, 3.0], [1.5, 1.0, 1.5])])
    >>> m, lo <= m <= hi
    (2.0, True)
    """
    arrays = _process_groups(groups)
    if arrays is None:
        return float("nan"), float("nan"), float("nan")
    a, b = arrays
    ratio = a / b
    procs, rounds = _resampled_processes(a.shape, resamples, seed)
    r = np.median(ratio[procs, rounds].reshape(resamples, -1), axis=1)
    return float(np.median(ratio)), float(np.percentile(r, 2.5)), float(np.percentile(r, 97.5))


def pooled_interval(groups, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """(median, 2.5 %, 97.5 %) of one job's rounds over several processes (``groups``: one
    list of equally many rounds per process), the two-level bootstrap of :func:`pooled_ratio`.

    >>> m, lo, hi = pooled_interval([[1.0, 1.1, 0.9], [1.2, 1.0, 1.1]])
    >>> m, lo <= m <= hi
    (1.05, True)
    """
    arrays = _process_groups([(g, g) for g in groups])
    if arrays is None:
        return float("nan"), float("nan"), float("nan")
    v = arrays[0]
    procs, rounds = _resampled_processes(v.shape, resamples, seed)
    meds = np.median(v[procs, rounds].reshape(resamples, -1), axis=1)
    return float(np.median(v)), float(np.percentile(meds, 2.5)), float(np.percentile(meds, 97.5))


def _ratio(times: dict, baseline: str, method: str, resamples: int) -> Ratio:
    med, lo, hi = ratio_of_medians(times[baseline], times[method], resamples)
    return Ratio(baseline, method, med, lo, hi, len(times[method]))


def _half_width(times, resamples: int) -> float:
    m, lo, hi = bootstrap_interval(times, resamples)
    return (hi - lo) / 2 / m if m else float("inf")


def calibration_job(size: int = 100_000) -> Callable:
    """Fixed work (a dot product of ``size`` float64s, repeated 16 times) whose time says
    how steady the machine is during a run; it does not depend on any shadebench code."""
    x = np.linspace(0.0, 1.0, size)

    def run():
        acc = 0.0
        for _ in range(16):
            acc += float(x @ x)
        return acc
    return run


def interleaved(jobs: dict[str, Callable], pairs=(), *, min_rounds: int = 7, max_rounds: int = 101,
                precision: float = 0.05, budget_s: float = 30.0, warmup: int = 1,
                resamples: int = 2000, timer=time.perf_counter, calibration: Callable | None = None,
                on_round=None) -> Timing:
    """Time ``jobs`` (name -> callable) in interleaved rounds; ``pairs``: (baseline, method)
    names whose ratio is estimated (rounds continue until each is within ``precision``).

    Parameters
    ----------
    jobs : dict
        Name -> a callable doing one unit of work (e.g. one frame).
    pairs : sequence of (str, str)
        The ratios to estimate, ``baseline / method``; none: the precision applies to
        every job's own median time.
    min_rounds, max_rounds : int
        Bounds on the number of rounds.
    precision : float
        The target half-width of every 95 % interval, relative to its median.
    budget_s : float
        Stop after this much wall time even if the precision is not reached.
    warmup : int
        Untimed calls of every job before the first round (compilation, caches).
    timer : callable
        The clock (seconds); a test passes a synthetic one.
    calibration : callable, optional
        Fixed work timed in every round as job ``"calibration"`` (:func:`calibration_job`);
        its spread is :attr:`Timing.noise`.
    on_round : callable, optional
        Called after every round with the number of rounds done (progress).

    A job that raises is dropped from the following rounds, its exception kept in
    :attr:`Timing.failures`, and the ratios involving it are not estimated.

    Examples
    --------
    >>> t = interleaved({"a": lambda: sum(range(2000)), "b": lambda: sum(range(1000))},
    ...                 [("a", "b")], min_rounds=5, max_rounds=9)
    >>> r = t.ratios["a", "b"]
    >>> r.rounds >= 5 and r.low <= r.median <= r.high
    True
    """
    if min_rounds < 1 or max_rounds < min_rounds:
        raise ValueError(f"rounds: need 1 <= min_rounds <= max_rounds, got {min_rounds}, {max_rounds}")
    for a, b in pairs:
        for name in (a, b):
            if name not in jobs:
                raise KeyError(f"pair ({a!r}, {b!r}): no job named {name!r}; jobs: {', '.join(jobs)}")
    jobs = dict(jobs)
    if calibration is not None:
        jobs[CALIBRATION] = calibration
    failures: dict = {}
    live = list(jobs)

    spent = _WARMUP_S  # the wall seconds of the job calls: warm-up calls, then timed rounds

    def call(n):
        w0 = time.perf_counter()
        try:
            t0 = timer()
            jobs[n]()
            return timer() - t0
        except Exception as e:  # the job leaves the rotation; the others go on
            failures[n] = e
            live.remove(n)
            return None
        finally:
            spent[0] += time.perf_counter() - w0

    for _ in range(warmup):
        for n in list(live):
            call(n)
    spent = _TIMED_S
    times = {n: [] for n in jobs}
    start = time.perf_counter()

    def estimate():
        ok = [(a, b) for a, b in pairs if a not in failures and b not in failures]
        ratios = {(a, b): _ratio(times, a, b, resamples) for a, b in ok}
        if pairs:
            widths = [r.half_width for r in ratios.values()]
        else:
            widths = [_half_width(times[n], resamples) for n in live if n != CALIBRATION]
        return ratios, bool(widths) and all(w <= precision for w in widths)

    # the stop rule between rounds needs only to know whether every width is within the
    # precision: it checks first the ratio (or job) that was too wide last time and stops
    # at the first one still too wide (the same decision as estimating all of them, at a
    # fraction of the bootstrap work); the figures are estimated once, after the last round
    widest: list = []

    def within_precision() -> bool:
        if pairs:
            items = [(a, b) for a, b in pairs if a not in failures and b not in failures]
            width = lambda ab: _ratio(times, ab[0], ab[1], resamples).half_width  # noqa: E731
        else:
            items = [n for n in live if n != CALIBRATION]
            width = lambda n: _half_width(times[n], resamples)  # noqa: E731
        if not items:
            return False
        for item in sorted(items, key=lambda it: it not in widest):  # last too wide first
            if not width(item) <= precision:
                widest[:] = [item]
                return False
        return True

    converged = False
    for k in range(max_rounds):
        if not live:
            break
        names = list(live)
        order = names[k % len(names):] + names[:k % len(names)]  # rotated each round
        for n in order:
            if n in live:
                dt = call(n)
                if dt is not None:
                    times[n].append(dt)
        for n in failures:  # a dropped job's partial rounds are not used
            times[n] = []
        if on_round is not None:
            on_round(k + 1)
        if k + 1 >= min_rounds:
            converged = within_precision()
            if converged or time.perf_counter() - start > budget_s:
                break
    ratios, converged = estimate()
    cal = np.asarray(times.get(CALIBRATION, []), float)
    noise = float((np.percentile(cal, 75) - np.percentile(cal, 25)) / np.median(cal)) \
        if cal.size >= 3 and np.median(cal) > 0 else float("nan")
    times.pop(CALIBRATION, None)
    return Timing(times, ratios, converged, time.perf_counter() - start, failures, noise)


@dataclass
class Blocked:
    """Block-interleaved times (:func:`blocked`): per job the median of each block's kept
    frames (seconds, one per round) and the frames of its run alone."""
    blocks: dict   # job -> [median of the block's kept frames, one per round]
    alone: dict    # job -> [frame times of its run alone, first frames discarded]
    block: int
    discard: int
    frames: dict = field(default_factory=dict)  # job -> [[every frame of the block], one per round]

    def by_position_ms(self, job: str) -> list[float]:
        """The job's frame time at each position of a block (median over the rounds, ms):
        how long the other jobs' traces take to wear off, i.e. whether ``discard`` covers it."""
        if job not in self.frames:
            raise KeyError(f"no frames recorded for job {job!r} (recorded: {sorted(self.frames)})")
        return [1e3 * float(x) for x in np.median(np.asarray(self.frames[job]), axis=0)]

    def ratio(self, baseline: str, method: str) -> tuple[float, float, float]:
        """``baseline / method`` of the block medians: (ratio, 2.5 %, 97.5 %), a paired
        bootstrap of the rounds (> 1: ``method`` is faster)."""
        return ratio_of_medians(self.blocks[baseline], self.blocks[method])

    def paired_ratio(self, baseline: str, method: str) -> tuple[float, float, float]:
        """``baseline / method``, the median of each round's ratio of the two block medians:
        (ratio, 2.5 %, 97.5 %), a bootstrap of the rounds (:func:`pooled_paired_ratio`)."""
        return pooled_paired_ratio([(self.blocks[baseline], self.blocks[method])])

    def alone_ms(self, job: str) -> tuple[float, float, float]:
        """The job's frame time alone: median and its 95 % interval, in ms."""
        return bootstrap_interval([1e3 * t for t in self.alone[job]])

    def blocked_ms(self, job: str) -> tuple[float, float, float]:
        """The job's frame time in the blocks: median of the block medians and its interval, ms."""
        return bootstrap_interval([1e3 * t for t in self.blocks[job]])


def blocked(jobs: dict[str, Callable], *, block: int = 8, discard: int = 2, rounds: int = 9,
            alone: int = 24, timer=time.perf_counter) -> Blocked:
    """Time ``jobs`` that disturb each other (two renderers sharing the caches and the memory
    bus, e.g. shadebench and llvmpipe) in *blocks*: each round runs ``block`` frames of every
    job in turn (the order rotated from round to round), the first ``discard`` frames of a
    block untimed-in-effect (they pay for the other job's traces in the caches); the block's
    figure is the median of its kept frames. Before the rounds each job runs ``alone`` frames
    by itself (the first ``discard`` dropped): its time with nobody in between. A ratio of
    block medians then measures the jobs, not their interference, and agrees with the ratio
    of the alone times (tests/evaluation/test_timing.py checks this on two synthetic jobs
    whose cost depends on which job ran before)."""
    if block <= discard:
        raise ValueError(f"block ({block}) must exceed discard ({discard})")
    names = list(jobs)

    def frame(name):
        w0 = time.perf_counter()
        try:
            t0 = timer()
            jobs[name]()
            return timer() - t0
        finally:
            _TIMED_S[0] += time.perf_counter() - w0

    solo = {}
    for name in names:
        ts = [frame(name) for _ in range(alone + discard)]
        solo[name] = ts[discard:]
    blocks = {name: [] for name in names}
    frames = {name: [] for name in names}
    for k in range(rounds):
        order = names[k % len(names):] + names[:k % len(names)]
        for name in order:
            ts = [frame(name) for _ in range(block)]
            blocks[name].append(float(np.median(ts[discard:])))
            frames[name].append(ts)
    return Blocked(blocks, solo, block, discard, frames)
