"""The measurement engine (evaluation/timing/engine.py): random order, the estimator and its
interval, the stopping rule, real timing processes, and the coverage of the stated 95 % with
the stopping rule on (evaluation/timing/simulation.py)."""
import itertools
import math

import numpy as np
import pytest

from shadebench.evaluation.timing.engine import (Comparison, Pair, estimate, look_level, permutation_rounds,
                                                 run)
from shadebench.evaluation.timing.pool import LocalPool, TimingPool, TimingError
from shadebench.evaluation.timing.simulation import host_spread, simulate_coverage

DEMO = "shadebench.evaluation.timing.engine:demo_jobs"


def test_every_job_follows_every_other():
    names = ["a", "b", "c", "d", "e"]
    orders = permutation_rounds(names, 200, np.random.default_rng(3))
    follows = {(x, y) for o in orders for x, y in zip(o, o[1:])}
    assert follows == {(x, y) for x, y in itertools.permutations(names, 2)}
    assert all(sorted(o) == names for o in orders)
    # a new permutation each round, not a rotation of one
    assert len({tuple(o) for o in orders}) > 50


def test_the_estimate_is_the_mean_of_the_process_medians_with_a_t_interval():
    rng = np.random.default_rng(1)
    per = [(list(2.0 * np.exp(rng.normal(0, 0.05, 20))), [1.0] * 20) for _ in range(5)]
    e = estimate(per, 0.95)
    meds = [np.median(np.log(np.array(a))) for a, _ in per]
    assert e.value == pytest.approx(math.exp(np.mean(meds)))
    assert e.low < e.value < e.high and e.processes == 5 and e.rounds == 20
    assert math.isnan(estimate(per[:1], 0.95).low)  # one process: no interval
    assert math.isnan(estimate([([float("nan")] * 3, [1.0] * 3)], 0.95).value)


@pytest.mark.parametrize("low,high,t,want", [
    (1.7, 1.9, 1.65, True), (1.6, 1.7, 1.65, False), (1.2, 1.6, 1.65, True), (0.9, 1.2, 1.65, False),
    (0.8, 0.95, 1.65, True), (float("nan"), 2.0, 1.65, False)])
def test_a_pair_is_decided_when_its_interval_clears_t_and_1(low, high, t, want):
    from shadebench.evaluation.timing.engine import Estimate
    assert Pair("a", "b", threshold=t).decided(Estimate((low + high) / 2, low, high, 4, 8, 0.99)) is want


def test_the_engine_times_in_several_processes_and_stops_when_decided():
    comp = Comparison("demo", DEMO, pairs=(Pair("large", "small", threshold=1.2),), budget_s=30)
    res = run(comp, LocalPool(3), looks=(4, 8, 16), seed=7)
    assert len(res.times) == 3 and res.seed == 7
    e = res.estimate("large", "small")
    assert e.low <= e.value <= e.high and e.value > 1.2
    assert res.stopped in ("decided", "last look", "budget")
    # every round of every process timed every job, in its recorded order
    for p in range(3):
        assert len(res.orders[p]) == len(res.times[p]["small"]) >= e.rounds  # disturbed rounds left out
        assert all(sorted(o) == sorted(res.times[p]) for o in res.orders[p])


def test_real_timing_processes():
    comp = Comparison("demo", DEMO, pairs=(Pair("large", "small", precision=0.5),))
    with TimingPool(2) as pool:
        res = run(comp, pool, looks=(3,), seed=1)
        assert len(res.times) == 2 and res.estimate("large", "small").value > 1
        with pytest.raises(TimingError, match="no-such"):
            pool.rounds(Comparison("no-such", DEMO), 0, [["small"]])


def test_the_stated_95_percent_covers_with_the_stopping_rule_on():
    """On synthetic processes with this host's kind of spread, the final interval (after
    stopping at whichever look decided) contains the true ratio at least 95 % of the time."""
    r = simulate_coverage(trials=300, seed=11)
    assert r["coverage"] >= 0.95, r
    assert r["stopped"].get("decided", 0) > 0  # the rule did stop early in some trials
    assert look_level() == pytest.approx(1 - 0.05 / 4)


def test_host_spread_recovers_the_synthetic_spread():
    rng = np.random.default_rng(5)
    per = []
    for _ in range(40):
        d = rng.normal(0, 0.05)
        per.append((list(np.exp(d + rng.normal(0, 0.08, 60))), [1.0] * 60))
    s = host_spread(per)
    assert s["sigma_round"] == pytest.approx(0.08, rel=0.15)
    assert s["sigma_process"] == pytest.approx(0.05, rel=0.35)


def test_disturbed_rounds_are_left_out():
    """A round whose calibration is more than 10 % above its process's median is left out of
    the estimates and counted."""
    from shadebench.evaluation.timing.engine import undisturbed
    keep = undisturbed([1.0, 1.02, 0.99, 1.5, 1.0], 5)
    assert keep.tolist() == [True, True, True, False, True]
    assert undisturbed(None, 3).tolist() == [True] * 3

    class Pool:
        size = 2

        def build(self, comparison):
            return {"a": None, "b": None, "calibration": None}

        def rounds(self, comparison, p, orders):
            n = len(orders)
            cal = [1.0] * n
            a = [2.0] * n
            cal[0], a[0] = 3.0, 100.0  # the first round of each look disturbed, and wild
            return {"a": a, "b": [1.0] * n, "calibration": cal}
    res = run(Comparison("d", "x:y", pairs=(Pair("a", "b", precision=0.01),)), Pool(), looks=(4, 8))
    assert res.estimate("a", "b").value == pytest.approx(2.0)
    assert res.stopped == "decided" and res.looks == 1  # the first look decided it
    assert sum(res.dropped) == 2 and "left out as disturbed" in res.describe()


def test_a_figure_over_scenes_is_decided_by_its_aggregate():
    """A sum over two scenes' pairs, decided against T (and 1) like a pair."""
    from shadebench.evaluation.timing.engine import Figure

    class Pool:
        size = 3

        def build(self, comparison):
            return {n: None for n in ("a1", "b1", "a2", "b2")}

        def rounds(self, comparison, p, orders):
            n = len(orders)
            return {"a1": [3.0 + 0.01 * p] * n, "b1": [1.0] * n, "a2": [1.0] * n, "b2": [1.0] * n}
    fig = Figure("sum", (("a1", "b1"), ("a2", "b2")), "sum", threshold=1.5)
    res = run(Comparison("f", "x:y", figures=(fig,)), Pool(), looks=(4, 8))
    assert res.figures["sum"].value == pytest.approx(2.005, rel=1e-3)  # (3 + 0.01 p + 1) / (1 + 1), p = 0, 1, 2
    assert res.stopped == "decided" and res.looks == 1
    assert not Figure("x", (), "sum", threshold=2.0, scale=1.0).decided(res.figures["sum"])  # T inside


def test_the_line_venue_is_timed_in_the_timing_processes():
    """The chapter-5 line kernels are timed by the engine: every row holds one list of rounds
    per timing process, and a ratio is the engine's estimate over them."""
    from shadebench.evaluation.benchmarks.primitive_speed import line_benchmark, ratio
    from shadebench.evaluation.timing.engine import PROCESSES, estimate, look_level
    df = line_benchmark.__wrapped__.__wrapped__("lines-random", True, 7, ("bresenham", "bresenham#2"), ("compute",))
    assert set(df.venue) == {"compute"} and len(df) == 2
    assert all(len(r) == PROCESSES and len({len(x) for x in r}) == 1 for r in df.runs)
    r, (lo, hi) = ratio(df, "bresenham", "bresenham#2", "compute")
    a, b = df.runs.iloc[0], df.runs.iloc[1]
    assert (r, lo, hi) == estimate(list(zip(a, b)), look_level()).as_tuple()
    assert lo < 1.0 < hi or abs(r - 1) < 0.1  # a kernel against itself: no speed-up to speak of
    assert "random order" in df.attrs["timing"]


def test_the_budget_is_a_bound_the_next_look_must_fit_in():
    """A look is started only if, at the cost per round so far, it ends within the budget:
    a budget below the first look's cost stops after it (the first look always runs)."""
    from shadebench.evaluation.timing.engine import Comparison, Pair, run
    from shadebench.evaluation.timing.pool import LocalPool
    comp = Comparison("bound", "shadebench.evaluation.timing.engine:demo_jobs", (2000, 6000),
                      (Pair("large", "small", precision=1e-12),), budget_s=1e-9)
    res = run(comp, LocalPool(2), looks=(3, 6, 12), seed=2)
    assert res.stopped == "budget" and res.looks == 1 and len(res.times[0]["small"]) == 3
    # an unbounded budget runs every look the pair needs (here: all, 1e-12 is never reached)
    comp2 = Comparison("bound2", comp.builder, comp.args, comp.pairs, budget_s=1e9)
    res2 = run(comp2, LocalPool(2), looks=(3, 6, 12), seed=2)
    assert res2.stopped == "last look" and res2.looks == 3
