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

This module is the estimator only; wiring every speed figure of the report through it is
the rest of issue 18.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

__all__ = ["Ratio", "Timing", "bootstrap_interval", "interleaved"]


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


def _ratio(times: dict, baseline: str, method: str, resamples: int) -> Ratio:
    r = np.asarray(times[baseline]) / np.asarray(times[method])
    med, lo, hi = bootstrap_interval(r, resamples)
    return Ratio(baseline, method, med, lo, hi, len(r))


def interleaved(jobs: dict[str, Callable], pairs=(), *, min_rounds: int = 7, max_rounds: int = 101,
                precision: float = 0.05, budget_s: float = 30.0, warmup: int = 1,
                resamples: int = 2000, timer=time.perf_counter) -> Timing:
    """Time ``jobs`` (name -> callable) in interleaved rounds; ``pairs``: (baseline, method)
    names whose ratio is estimated (rounds continue until each is within ``precision``).

    Parameters
    ----------
    jobs : dict
        Name -> a callable doing one unit of work (e.g. one frame).
    pairs : sequence of (str, str)
        The ratios to estimate, ``baseline / method``.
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
    names = list(jobs)
    for _ in range(warmup):
        for n in names:
            jobs[n]()
    times = {n: [] for n in names}
    start = time.perf_counter()
    converged = False
    for k in range(max_rounds):
        order = names[k % len(names):] + names[:k % len(names)]  # rotated each round
        for n in order:
            t0 = timer()
            jobs[n]()
            times[n].append(timer() - t0)
        if k + 1 >= min_rounds:
            ratios = {(a, b): _ratio(times, a, b, resamples) for a, b in pairs}
            converged = all(r.half_width <= precision for r in ratios.values())
            if converged or time.perf_counter() - start > budget_s:
                break
    ratios = {(a, b): _ratio(times, a, b, resamples) for a, b in pairs}
    converged = bool(pairs) and all(r.half_width <= precision for r in ratios.values())
    return Timing(times, ratios, converged, time.perf_counter() - start)
