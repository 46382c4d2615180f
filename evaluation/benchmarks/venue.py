"""A benchmark venue's jobs timed by the measurement engine (:mod:`evaluation.timing.engine`):
the venue supplies a builder (a module-level function returning ``{job: callable}``, run in
each timing process), the engine times it in the report's timing processes, in random order,
and :func:`venue_runs` hands back each process's rounds and the run's description."""
from __future__ import annotations

import math

from shadebench.evaluation.timing import calibrate_reps  # noqa: F401 - the venues' import
from shadebench.evaluation.timing.engine import CALIBRATION, Comparison, Pair, Result, run, seed_of


def venue_runs(name: str, builder: str, args: tuple, pairs, precision: float, budget_s: float,
               processes: int | None = None, pool=None, figures: tuple = (),
               verdicts: tuple = ()) -> tuple[list, Result]:
    """Time the venue's jobs: per process ``{"times": {job: [seconds per unit, per round]}``
    (the rounds the engine's estimates rest on: disturbed ones left out, as many in every
    process), ``"noise": calibration spread, "failures": {job: error}}`` and the engine's
    :class:`~evaluation.timing.engine.Result`. ``pairs``: (baseline job, method job) whose
    ratios the venue's tables and claims read, each timed until its interval's half-width is
    within ``precision`` of the estimate (or the budget is spent); ``figures``
    (:class:`~evaluation.timing.engine.Figure`): the aggregates the verdicts read, each timed
    until its interval clears its T and 1; ``verdicts``: (baseline job, method job, T) pairs a
    verdict reads, each timed until its interval clears its T and 1."""
    from shadebench.evaluation.timing.pool import shared_pool
    comp = Comparison(name, builder, tuple(args), tuple(Pair(a, b, precision=precision) for a, b in pairs)
                      + tuple(Pair(a, b, threshold=t) for a, b, t in verdicts),
                      warmup=1, budget_s=budget_s, figures=tuple(figures))
    pool = pool or shared_pool(processes)
    try:
        res = run(comp, pool, seed=seed_of(name, tuple(args)))
    finally:
        pool.drop(comp)
    runs = [{"times": {k: v for k, v in res.kept_times(p).items() if k != CALIBRATION},
             "noise": res.noise[p] if res.noise else math.nan,
             "failures": dict(res.failures)} for p in range(len(res.times))]
    return runs, res
