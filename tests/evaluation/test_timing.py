"""The timing package's bookkeeping around the engine: the clocks that are not speed
figures, the job sizes, the environment, the seconds a run spends timing, and the worker's
handling of a job's ``units`` and untimed ``setup``."""
import time

import numpy as np
import pytest

from shadebench.evaluation.timing import (Stopwatch, calibrate_reps, calibration_job, speed_environment,
                                          timed_seconds, tuned_allocator, warmup_seconds)
from shadebench.evaluation.timing.worker import time_rounds


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_a_job_s_setup_is_untimed_and_its_units_divide_its_time():
    clock = FakeClock()

    def job():
        clock.now += 6.0
    job.units = 3

    def setup():
        clock.now += 100.0  # the frames that pay for the other job's traces: not timed
    job.setup = setup
    calls = []
    other = lambda: calls.append(1) or setattr(clock, "now", clock.now + 1.0)  # noqa: E731
    got = time_rounds({"a": job, "b": other}, [["a", "b"], ["b", "a"]], timer=clock)
    assert got == {"a": [2.0, 2.0], "b": [1.0, 1.0]} and len(calls) == 2


def test_a_job_that_raises_gets_nan_for_that_round_never_a_fast_time():
    state = {"n": 0}

    def flaky():
        state["n"] += 1
        if state["n"] == 2:
            raise RuntimeError("once")
    got = time_rounds({"f": flaky}, [["f"], ["f"], ["f"]])
    assert np.isnan(got["f"][1]) and all(x >= 0 for x in (got["f"][0], got["f"][2]))


def test_calibrate_reps_sizes_a_call_to_its_target():
    calls = []
    reps = calibrate_reps(lambda r: (calls.append(r), time.sleep(1e-4 * r)), 0.02)
    assert calls[0] == 1 and 100 <= reps <= 400  # about 0.02 s / 1e-4 s a pass


def test_stopwatch_and_calibration_job():
    w = Stopwatch()
    time.sleep(0.01)
    assert 0.009 <= w.seconds() < 5 and w.ms() >= 9
    assert calibration_job(1000)() == pytest.approx(16 * float(np.linspace(0, 1, 1000) @ np.linspace(0, 1, 1000)))


def test_speed_environment_names_what_changes_timings():
    env = {"MALLOC_TRIM_THRESHOLD_": "65536", "HOME": "/root", "NUMBA_NUM_THREADS": "1"}
    assert speed_environment(env) == {"MALLOC_TRIM_THRESHOLD_": "65536", "NUMBA_NUM_THREADS": "1"}
    assert tuned_allocator(speed_environment(env)) == {"MALLOC_TRIM_THRESHOLD_": "65536"}


def test_the_engine_counts_its_timed_and_build_seconds():
    from shadebench.evaluation.timing.engine import Comparison, Pair, run
    from shadebench.evaluation.timing.pool import LocalPool
    t0, w0 = timed_seconds(), warmup_seconds()
    comp = Comparison("count", "shadebench.evaluation.timing.engine:demo_jobs", (2000, 6000),
                      (Pair("large", "small", precision=1e-9),), budget_s=60)
    res = run(comp, LocalPool(2), looks=(3,), seed=1)
    assert timed_seconds() - t0 == pytest.approx(res.timed_s) and res.timed_s > 0
    assert warmup_seconds() - w0 > 0
