"""Coverage of the engine's interval with its stopping rule on (:mod:`evaluation.timing.engine`),
on synthetic processes with a host's spread: does the stated 95 % cover the true ratio at
least 95 % of the time when timing stops as soon as the verdict looks decided?

The synthetic host: a pair's true ratio ``R``; each process shifts the log ratio by
``delta_p ~ N(0, sigma_process)`` (layout, code placement); each round adds
``eps ~ N(0, sigma_round)``, and with probability ``tail_p`` instead ``N(0, tail_sigma)``
(a slow spell or an interrupt that hits one job of the round and not the other).
:func:`host_spread` measures ``sigma_process`` and ``sigma_round`` from the rounds of a real
benchmark (per process, the rounds' log ratios).
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.evaluation.timing.engine import LOOKS, PROCESSES, Comparison, Pair, run


class SyntheticPool:
    """Two jobs, ``a`` (the baseline) and ``b``, whose per-round times follow the model above."""

    def __init__(self, size, ratio, sigma_process, sigma_round, tail_p, tail_sigma, rng):
        self.size, self.ratio, self.rng = size, ratio, rng
        self.sigma_round, self.tail_p, self.tail_sigma = sigma_round, tail_p, tail_sigma
        self.delta = rng.normal(0.0, sigma_process, size)

    def build(self, comparison) -> dict:
        return {"a": None, "b": None}

    def rounds(self, comparison, p: int, orders: list) -> dict:
        n = len(orders)
        eps = np.where(self.rng.random(n) < self.tail_p, self.rng.normal(0, self.tail_sigma, n),
                       self.rng.normal(0, self.sigma_round, n))
        b = np.exp(self.rng.normal(0, 0.02, n))  # the method's own time; the ratio carries the rest
        a = b * self.ratio * np.exp(self.delta[p] + eps)
        return {"a": list(a), "b": list(b)}


def host_spread(per_process: list) -> dict:
    """``sigma_process`` and ``sigma_round`` of a pair's log ratio from real rounds:
    ``per_process`` holds one (baseline rounds, method rounds) pair per process. The round
    spread is the median within-process standard deviation; the process spread what the
    process medians vary by beyond what their rounds explain (never below 0)."""
    logs = [np.log(np.asarray(a, float) / np.asarray(b, float)) for a, b in per_process]
    within = float(np.median([np.std(x, ddof=1) for x in logs]))
    meds = [float(np.median(x)) for x in logs]
    n = min(len(x) for x in logs)
    between = float(np.var(meds, ddof=1)) - (1.2533 * within) ** 2 / n  # var of a median ~ (pi/2) s^2/n
    tails = float(np.mean(np.concatenate([np.abs(x - np.median(x)) > 3 * within for x in logs])))
    return {"sigma_process": math.sqrt(max(between, 0.0)), "sigma_round": within, "tail_share": tails}


def wilson(hits: int, trials: int, z: float = 1.96) -> list:
    """The Wilson 95 % interval of a binomial proportion (stays within [0, 1]).

    >>> [round(x, 3) for x in wilson(297, 300)]
    [0.971, 0.997]
    """
    p = hits / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return [max(0.0, centre - half), min(1.0, centre + half)]


def simulate_coverage(trials: int = 400, processes: int = PROCESSES, looks: tuple = LOOKS,
                      ratio: float = 1.5, threshold: float | None = 1.55, sigma_process: float = 0.02,
                      sigma_round: float = 0.08, tail_p: float = 0.1, tail_sigma: float = 0.3,
                      seed: int = 0) -> dict:
    """Run ``trials`` synthetic comparisons through the engine (stopping rule on) and count
    how often the final interval contains the true ``ratio``. ``threshold``: the verdict
    boundary the stopping rule looks at (near the ratio, so that stopping happens at
    different looks). Returns the coverage with its 95 % binomial interval, the stated level
    and how timing stopped."""
    rng = np.random.default_rng(seed)
    comp = Comparison("synthetic", "synthetic:none", pairs=(Pair("a", "b", threshold=threshold),),
                      budget_s=math.inf)
    hits, stops, looks_used = 0, {}, []
    for i in range(trials):
        pool = SyntheticPool(processes, ratio, sigma_process, sigma_round, tail_p, tail_sigma, rng)
        res = run(comp, pool, looks, seed=int(rng.integers(1 << 31)))
        est = res.estimate("a", "b")
        hits += est.low <= ratio <= est.high
        stops[res.stopped] = stops.get(res.stopped, 0) + 1
        looks_used.append(res.looks)
    cover = hits / trials
    return {"coverage": cover, "coverage_interval_95": wilson(hits, trials), "stated": 0.95,
            "trials": trials, "processes": processes, "looks": list(looks), "ratio": ratio,
            "threshold": threshold, "sigma_process": sigma_process, "sigma_round": sigma_round,
            "tail_p": tail_p, "tail_sigma": tail_sigma, "stopped": stops,
            "mean_looks": float(np.mean(looks_used))}
