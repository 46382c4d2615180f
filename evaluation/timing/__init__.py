"""Timing: the measurement engine (:mod:`evaluation.timing.engine`, its processes in
:mod:`evaluation.timing.pool` and :mod:`evaluation.timing.worker`, its coverage check in
:mod:`evaluation.timing.simulation`) and the bookkeeping around it: the timed seconds of a
run (the report's stage table), the environment variables that change timings, the
calibration job every comparison times, and :class:`Stopwatch` for what is not a speed
figure (a first call, a stage's wall time). Every speed figure is timed by the engine; no
clock is read outside this package (tests/test_layers.py).
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

__all__ = ["DISTURBED", "Stopwatch", "calibrate_reps", "calibration_job", "timed_seconds", "warmup_seconds",
           "add_worker_seconds", "speed_environment", "tuned_allocator"]

from shadebench.evaluation.timing.engine import CALIBRATION, DISTURBED  # noqa: E402,F401 - one definition

# the ids of the timing runs this process made (the frames runner adds them): a claim's
# provenance tells its timings of this run from those read from the results cache
TIMED_HERE: set = set()

def timed_seconds() -> float:
    """Wall seconds of this process's timed rounds so far (the engine's, and those of the
    worker processes it waited for: :func:`add_worker_seconds`)."""
    from shadebench.evaluation.timing.engine import SPENT
    return SPENT["timed"]


def warmup_seconds() -> float:
    """Wall seconds of the engine's builds so far (the jobs' warm-up calls in every timing
    process, compiles and cache loads)."""
    from shadebench.evaluation.timing.engine import SPENT
    return SPENT["build"]


# environment variables that change how fast the timed code runs. glibc's malloc tuning
# above all: MALLOC_TRIM_THRESHOLD_ (dask's nanny sets 65536 in its workers and, before each
# spawn, in its own process) turns off malloc's dynamic mmap threshold, so every array over
# 128 KiB a frame allocates is a fresh mmap whose pages fault in again, several times the
# frame's raster time (docs/measurements.md, "Dask's malloc tuning"). Then thread counts,
# preloaded libraries
SPEED_ENVIRONMENT = ("MALLOC_", "GLIBC_TUNABLES", "LD_PRELOAD", "OMP_NUM_THREADS", "MKL_NUM_THREADS",
                     "OPENBLAS_NUM_THREADS", "NUMBA_", "GALLIUM_", "LP_", "PYTHONHASHSEED")
ALLOCATOR_ENVIRONMENT = ("MALLOC_", "GLIBC_TUNABLES", "LD_PRELOAD")


def speed_environment(environ=None) -> dict:
    """The variables of :data:`SPEED_ENVIRONMENT` set in ``environ`` (None: this process's),
    sorted: a timing records the environment it ran in, so that two runs can be told apart.

    >>> speed_environment({"HOME": "/root", "MALLOC_TRIM_THRESHOLD_": "65536", "LP_NUM_THREADS": "1"})
    {'LP_NUM_THREADS': '1', 'MALLOC_TRIM_THRESHOLD_': '65536'}
    """
    import os
    env = os.environ if environ is None else environ
    return {k: env[k] for k in sorted(env) if k.startswith(SPEED_ENVIRONMENT)}


def tuned_allocator(env: dict) -> dict:
    """The allocator settings (:data:`ALLOCATOR_ENVIRONMENT`) among ``env``'s variables."""
    return {k: v for k, v in env.items() if k.startswith(ALLOCATOR_ENVIRONMENT)}


def add_worker_seconds(timed_s: float, warmup_s: float) -> None:
    """Count a worker process's timing loops (a sweep task's) as this process's: the run
    waited for them."""
    from shadebench.evaluation.timing.engine import SPENT
    SPENT["timed"] += float(timed_s)
    SPENT["build"] += float(warmup_s)


class Stopwatch:
    """Wall-clock seconds since it was made, for what is not a speed figure: a first call
    (compile or cache load), a stage's wall time, the watchdog's time limit. Every speed
    figure is timed by the engine (:mod:`evaluation.timing.engine`)."""

    def __init__(self):
        self.start = time.perf_counter()

    def seconds(self) -> float:
        return time.perf_counter() - self.start

    def ms(self) -> float:
        return 1e3 * self.seconds()


def calibrate_reps(run, target_s: float) -> int:
    """Passes per timed call so that one call of ``run(reps)`` takes about ``target_s``
    (after one untimed call: compilation, caches); a job's size, not a speed figure."""
    run(1)
    reps = 1
    while True:
        watch = Stopwatch()
        run(reps)
        dt = watch.seconds()
        if dt > target_s / 4 or reps > 1 << 22:
            return max(1, int(round(reps * target_s / max(dt, 1e-9))))
        reps *= 4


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
