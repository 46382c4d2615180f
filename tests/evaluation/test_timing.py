"""The timing estimator (evaluation/timing.py) on synthetic workloads with a known answer:
a fake clock, so the tests assert the estimator's logic, not this machine's speed."""
import numpy as np
import pytest

from shadebench.evaluation.timing import bootstrap_interval, interleaved


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def _jobs(clock, costs, noise, seed=1, log=None):
    """Jobs that advance ``clock`` by cost x (a slow spell common to the round) x (own noise)."""
    rng = np.random.default_rng(seed)
    state = {"spell": 1.0, "calls": 0}

    def make(name):
        def run():
            if state["calls"] % len(costs) == 0:  # a new round: the machine's speed drifts
                state["spell"] = float(rng.uniform(0.6, 1.8))
            state["calls"] += 1
            clock.now += costs[name] * state["spell"] * float(rng.lognormal(0, noise))
            if log is not None:
                log.append(name)
        return run
    return {n: make(n) for n in costs}


def test_ratio_and_interval_cover_the_truth_under_common_slow_spells():
    clock = FakeClock()
    t = interleaved(_jobs(clock, {"base": 2.0, "fast": 1.0}, noise=0.02), [("base", "fast")],
                    warmup=0, timer=clock, min_rounds=9, max_rounds=61, precision=0.02)
    r = t.ratios["base", "fast"]
    assert r.low <= 2.0 <= r.high and abs(r.median - 2.0) < 0.05
    # absolute times swing with the spells (0.6x-1.8x): the ratio does not
    assert np.ptp(t.times["base"]) > 0.5
    assert t.converged and r.rounds < 61


def test_stops_unconverged_when_the_noise_is_too_large():
    clock = FakeClock()
    t = interleaved(_jobs(clock, {"base": 2.0, "fast": 1.0}, noise=0.5), [("base", "fast")],
                    warmup=0, timer=clock, min_rounds=5, max_rounds=9, precision=0.01)
    assert not t.converged and t.ratios["base", "fast"].rounds == 9
    assert t.ratios["base", "fast"].half_width > 0.01


def test_rounds_rotate_the_order():
    clock, log = FakeClock(), []
    interleaved(_jobs(clock, {"a": 1.0, "b": 1.0, "c": 1.0}, 0.0, log=log), [("a", "b")],
                warmup=0, timer=clock, min_rounds=3, max_rounds=3)
    assert [log[0], log[3], log[6]] == ["a", "b", "c"]


def test_bad_input_is_named():
    with pytest.raises(KeyError, match="no job named 'x'"):
        interleaved({"a": lambda: None}, [("a", "x")])
    with pytest.raises(ValueError, match="min_rounds"):
        interleaved({"a": lambda: None}, min_rounds=5, max_rounds=2)


def test_bootstrap_is_deterministic_and_nan_is_not_a_number():
    v = [1.0, 1.2, 0.9, 1.1, 1.0, 1.3]
    assert bootstrap_interval(v) == bootstrap_interval(v)
    m, lo, hi = bootstrap_interval(v)
    assert lo <= m <= hi and m == float(np.median(v))
    assert all(np.isnan(x) for x in bootstrap_interval([1.0, float("nan")]))


def test_a_job_that_raises_leaves_the_rotation_and_is_named():
    from shadebench.evaluation.timing import interleaved
    calls = {"n": 0}

    def flaky():
        calls["n"] += 1
        if calls["n"] > 3:
            raise RuntimeError("broke")
    t = interleaved({"ok": lambda: None, "flaky": flaky}, [("ok", "flaky")], min_rounds=5,
                    max_rounds=5, warmup=1)
    assert isinstance(t.failures["flaky"], RuntimeError)
    assert t.times["flaky"] == [] and len(t.times["ok"]) == 5
    assert ("ok", "flaky") not in t.ratios


def test_ratio_of_medians_is_the_ratio_of_the_two_medians_and_pairs_the_rounds():
    from shadebench.evaluation.timing import ratio_of_medians
    rng = np.random.default_rng(3)
    spell = rng.uniform(0.6, 1.8, 40)  # both jobs of a round slowed alike
    a, b = 2.0 * spell * rng.lognormal(0, 0.01, 40), spell * rng.lognormal(0, 0.01, 40)
    m, lo, hi = ratio_of_medians(a, b)
    assert m == float(np.median(a) / np.median(b))
    assert lo <= m <= hi
    # the paired interval is narrow although each job's own times swing by 3x
    assert (hi - lo) / m < 0.25
    assert all(np.isnan(ratio_of_medians(a, b[:-1])))  # rounds of different runs


def test_median_ratio_over_scenes_covers_the_true_median():
    from shadebench.evaluation.timing import median_ratio
    rng = np.random.default_rng(4)
    pairs = [(k * rng.lognormal(0, 0.05, 30), rng.lognormal(0, 0.05, 30)) for k in (1.5, 2.0, 3.0)]
    m, lo, hi = median_ratio(pairs)
    assert lo <= 2.0 <= hi and abs(m - 2.0) < 0.1
    assert all(np.isnan(median_ratio(pairs + [([1.0], [])])))


def test_calibration_noise_flags_a_disturbed_machine():
    clock = FakeClock()
    rng = np.random.default_rng(5)

    def cal():
        clock.now += float(rng.choice([1.0, 3.0]))  # the machine's speed jumps
    steady = interleaved({"a": lambda: None}, min_rounds=9, max_rounds=9, warmup=0, timer=clock,
                         calibration=lambda: setattr(clock, "now", clock.now + 1.0))
    noisy = interleaved({"a": lambda: None}, min_rounds=9, max_rounds=9, warmup=0, timer=clock,
                        calibration=cal)
    assert steady.noise == 0.0 and not steady.disturbed
    assert noisy.disturbed and "calibration" not in noisy.times


def _interfering(clock, alone, penalty, noise=0.01, seed=3):
    """Two jobs whose frame costs ``alone[name]`` after a frame of itself and ``alone + penalty``
    right after the other job (cold caches): the interference of two venues."""
    rng = np.random.default_rng(seed)
    state = {"last": None}

    def make(name):
        def run():
            cost = alone[name] + (penalty[name] if state["last"] not in (None, name) else 0.0)
            clock.now += cost * float(rng.lognormal(0, noise))
            state["last"] = name
        return run
    return {n: make(n) for n in alone}


def test_blocks_measure_each_venue_not_their_interference():
    """One frame per venue in rotated rounds (most frames right after the other venue's)
    measures the interference: far from the true 3.0 (4/2 = 2.0 in strict alternation).
    Blocks with their first frames discarded give the alone ratio, within the interval,
    whatever the block and discard sizes."""
    from shadebench.evaluation.timing import blocked, ratio_of_medians
    alone, penalty = {"a": 3.0, "b": 1.0}, {"a": 1.0, "b": 1.0}
    clock = FakeClock()
    strict = interleaved(_interfering(clock, alone, penalty), [("a", "b")], warmup=0, timer=clock,
                         min_rounds=15, max_rounds=15)
    assert abs(strict.ratios["a", "b"].median - 3.0) > 0.5  # the interference, not the venues
    for block, discard in ((8, 2), (5, 1), (12, 4)):
        clock = FakeClock()
        res = blocked(_interfering(clock, alone, penalty), block=block, discard=discard, rounds=9,
                      alone=16, timer=clock)
        r, lo, hi = res.ratio("a", "b")
        ra, *_ = ratio_of_medians(res.alone["a"], res.alone["b"][:len(res.alone["a"])])
        assert lo <= 3.0 <= hi and abs(r - 3.0) < 0.05, (block, discard, r, lo, hi)
        assert abs(ra - 3.0) < 0.05 and abs(r - ra) <= max(hi - lo, 0.02 * ra)  # agree
        assert abs(res.alone_ms("a")[0] - 3000.0) < 60 and abs(res.blocked_ms("b")[0] - 1000.0) < 20


def test_frames_by_position_show_how_long_the_interference_lasts():
    """The penalty of the synthetic venues falls on the first frame of a block only: the
    position profile shows it there and nowhere else (three jobs: with the rotation every
    block follows another job's, also across rounds)."""
    from shadebench.evaluation.timing import blocked
    clock = FakeClock()
    res = blocked(_interfering(clock, {"a": 3.0, "b": 1.0, "c": 2.0}, {"a": 1.0, "b": 0.5, "c": 0.2}),
                  block=6, discard=2, rounds=10, alone=8, timer=clock)
    for job, cost, pen in (("a", 3000.0, 1000.0), ("b", 1000.0, 500.0), ("c", 2000.0, 200.0)):
        prof = res.by_position_ms(job)
        assert len(prof) == 6
        assert abs(prof[0] - (cost + pen)) < 0.05 * cost, (job, prof)
        assert all(abs(x - cost) < 0.05 * cost for x in prof[1:]), (job, prof)
    with pytest.raises(KeyError, match="no frames"):
        res.by_position_ms("d")


def test_the_paired_ratio_cancels_a_host_state_both_blocks_of_a_round_share():
    """A host that is slow (x1.5) in some rounds and fast in others, mostly the same for both
    jobs of a round (a co-tenant's load lasting longer than a round; a quarter of the blocks
    draw their own state, as the real venues' block times correlate only partly), true ratio
    0.8: the median of the rounds' own ratios gives 0.8 in every sample; the ratio of the two
    jobs' median blocks depends on how many of each job's blocks fell into slow states and
    misses by far in some."""
    from shadebench.evaluation.timing import pooled_paired_ratio, pooled_ratio
    worst_of_medians = 0.0
    for seed in range(12):
        rng = np.random.default_rng(seed)
        groups = []
        for _ in range(5):  # processes
            shared = rng.random(15) < 0.5

            def state():  # mostly the round's shared state, sometimes the job's own
                own = rng.random(15) < 0.25
                return 1.0 + 0.5 * np.where(own, rng.random(15) < 0.5, shared)
            a = 0.8 * state() * rng.lognormal(0, 0.01, 15)
            b = state() * rng.lognormal(0, 0.01, 15)
            groups.append((list(a), list(b)))
        r, lo, hi = pooled_paired_ratio(groups)
        assert abs(r - 0.8) < 0.02 and lo <= 0.8 <= hi, (seed, r, lo, hi)
        worst_of_medians = max(worst_of_medians, abs(pooled_ratio(groups)[0] - 0.8))
    assert worst_of_medians > 0.1


def test_blocked_refuses_a_block_that_discards_everything():
    from shadebench.evaluation.timing import blocked
    with pytest.raises(ValueError, match="block"):
        blocked({"a": lambda: None}, block=2, discard=2)


def test_pooled_ratio_carries_the_spread_between_processes():
    """Each process has its own layout: here its own true ratio (1.0 to 1.3). One process's
    rounds give a tight interval around its own ratio that misses the others'; the pooled
    interval over the processes is wider and covers every process's own ratio's median."""
    from shadebench.evaluation.timing import pooled_interval, pooled_ratio, ratio_of_medians
    rng = np.random.default_rng(3)
    truth = [1.0, 1.1, 1.2, 1.3, 1.15, 1.05]
    groups = []
    for r in truth:
        b = 1.0 + 0.01 * rng.standard_normal(15)
        groups.append((r * b * (1 + 0.005 * rng.standard_normal(15)), b))
    first = ratio_of_medians(*groups[0])
    last = ratio_of_medians(*groups[3])
    assert first[2] < last[1]  # single processes disagree beyond their intervals
    m, lo, hi = pooled_ratio(groups)
    assert lo <= m <= hi and lo < 1.1 < 1.2 < hi
    assert (hi - lo) > 3 * (first[2] - first[1])
    # deterministic (fixed seed); no usable groups, unequal rounds or NaN: NaN, not a figure
    assert pooled_ratio(groups) == (m, lo, hi)
    assert all(np.isnan(v) for v in pooled_ratio([]))
    assert all(np.isnan(v) for v in pooled_ratio([groups[0], (groups[1][0][:5], groups[1][1][:5])]))
    assert all(np.isnan(v) for v in pooled_ratio([([1.0, np.nan], [1.0, 1.0])]))
    # one job's median: the pooled rounds' median, its interval over processes and rounds
    med, lo1, hi1 = pooled_interval([a for a, _ in groups])
    assert med == np.median(np.concatenate([a for a, _ in groups])) and lo1 < med < hi1


@pytest.mark.parametrize("with_pairs", [True, False])
def test_the_stop_rule_stops_at_the_first_round_where_every_width_is_within_precision(with_pairs):
    """The loop checks widths lazily (the one too wide last time first); the round it stops
    at must be the first where *every* ratio (or job, without pairs) is within the precision,
    recomputed here from the recorded times by estimating all of them."""
    from shadebench.evaluation.timing import _half_width, _ratio
    costs = {"base": 2.0, "a": 1.0, "b": 1.5, "c": 0.7}
    pairs = [("base", m) for m in ("a", "b", "c")] if with_pairs else []
    clock = FakeClock()
    precision = 0.03 if with_pairs else 0.12  # a job's own time swings with the slow spells
    t = interleaved(_jobs(clock, costs, noise=0.02, seed=7), pairs, warmup=0, timer=clock,
                    min_rounds=5, max_rounds=81, precision=precision, budget_s=float("inf"))
    n = len(t.times["base"])
    assert t.converged and 5 < n < 81

    def all_within(k):
        cut = {j: v[:k] for j, v in t.times.items()}
        if with_pairs:
            return all(_ratio(cut, a, b, 2000).half_width <= precision for a, b in pairs)
        return all(_half_width(cut[j], 2000) <= precision for j in costs)
    assert all_within(n) and not any(all_within(k) for k in range(5, n))
