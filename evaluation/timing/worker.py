"""A timing process of :class:`evaluation.timing.pool.TimingPool`: a fresh interpreter that
builds comparisons' jobs once and times rounds on request, one request at a time,
single-threaded.

Protocol (stdin/stdout, each message a pickled tuple behind an 8-byte length):
``("build", name, builder, args, warmup)`` -> ``{job: "ok" | error text}``;
``("rounds", name, orders)`` -> ``{job: [seconds per round]}``; ``("drop", name)``;
``("exit",)``.
"""
from __future__ import annotations

import importlib
import pickle
import struct
import sys
import time


def read(stream):
    head = stream.read(8)
    if len(head) < 8:
        return None
    (n,) = struct.unpack("<Q", head)
    return pickle.loads(stream.read(n))


def write(stream, obj) -> None:
    data = pickle.dumps(obj)
    stream.write(struct.pack("<Q", len(data)) + data)
    stream.flush()


def build(builder: str, args: tuple, warmup: int) -> tuple[dict, dict]:
    """``{name: callable}`` of the comparison plus the calibration job, each warmed up;
    a job that raises is left out and its error reported."""
    from shadebench.evaluation.timing import calibration_job
    from shadebench.evaluation.timing.engine import CALIBRATION
    module, _, fn = builder.partition(":")
    jobs = dict(getattr(importlib.import_module(module), fn)(*args))
    jobs[CALIBRATION] = calibration_job()
    status = {}
    for name, job in list(jobs.items()):
        try:
            for _ in range(warmup):
                job()
            status[name] = "ok"
        except Exception as e:  # noqa: BLE001 - reported to the parent, the others go on
            status[name] = f"{type(e).__name__}: {e}"
            del jobs[name]
    return jobs, status


def time_rounds(jobs: dict, orders: list, timer=time.perf_counter) -> dict:
    """Each round in its given order, every job once; seconds per job per round (NaN for a
    job that raised in that round), divided by the job's ``units`` attribute when it has one
    (a job that runs ``reps`` passes reports seconds per pass). A job's ``setup`` attribute,
    when it has one, is called untimed right before each timed call (e.g. the frames of a
    block that pay for the previous job's traces in the caches)."""
    out = {n: [] for n in jobs}
    for order in orders:
        for n in order:
            if n not in jobs:
                continue
            try:
                setup = getattr(jobs[n], "setup", None)
                if setup is not None:
                    setup()
                t0 = timer()
                jobs[n]()
                out[n].append((timer() - t0) / getattr(jobs[n], "units", 1))
            except Exception:  # noqa: BLE001 - a NaN round, never a fast one
                out[n].append(float("nan"))
    return out


# run when the process starts, before its first request (the parent meanwhile does its own
# work): the imports every frame comparison's build needs, ``module`` or ``module:function``
PRELOAD = ("shadebench.evaluation.runner.frame_timing", "shadebench.evaluation.runner.prepared",
           "shadebench.renderer.registry:methods")


def main() -> int:
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    sys.stdout = sys.stderr  # nothing a job prints may corrupt the protocol
    for target in PRELOAD:
        module, _, fn = target.partition(":")
        try:
            loaded = importlib.import_module(module)
            if fn:
                getattr(loaded, fn)()
        except Exception:  # noqa: BLE001 - the build that needs it reports the error
            pass
    comparisons: dict = {}
    while True:
        msg = read(stdin)
        if msg is None or msg[0] == "exit":
            return 0
        try:
            if msg[0] == "build":
                _, name, builder, args, warmup = msg
                jobs, status = build(builder, args, warmup)
                comparisons[name] = jobs
                write(stdout, ("ok", status))
            elif msg[0] == "rounds":
                _, name, orders = msg
                write(stdout, ("ok", time_rounds(comparisons[name], orders)))
            elif msg[0] == "drop":
                comparisons.pop(msg[1], None)
                write(stdout, ("ok", None))
            else:
                write(stdout, ("error", f"unknown request {msg[0]!r}"))
        except Exception as e:  # noqa: BLE001 - the parent names the comparison and the error
            write(stdout, ("error", f"{type(e).__name__}: {e}"))


if __name__ == "__main__":
    sys.exit(main())
