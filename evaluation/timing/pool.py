"""The timing processes the engine times in (:mod:`evaluation.timing.engine`): ``K`` fresh
interpreters started once (:mod:`evaluation.timing.worker`), single-threaded, used one at a
time; and an in-process stand-in for tests and for a machine where subprocesses are not
wanted."""
from __future__ import annotations

import os
import subprocess
import sys

from shadebench.evaluation.timing import worker

SINGLE_THREAD = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                 "MKL_NUM_THREADS": "1", "LP_NUM_THREADS": "1"}


class TimingError(RuntimeError):
    """A timing process failed: the comparison and the process's message are named."""


class TimingPool:
    """``size`` fresh timing processes, single-threaded unless ``env`` says otherwise (e.g.
    ``{"LP_NUM_THREADS": "4", "NUMBA_NUM_THREADS": "4"}`` for a thread-scaling venue). Use as
    a context manager; :meth:`build` builds a comparison in every process, :meth:`rounds`
    times rounds in one of them."""

    def __init__(self, size: int, env: dict | None = None):
        if size < 1:
            raise ValueError(f"a timing pool needs at least one process, got {size}")
        self.extra_env = dict(env or {})
        env = {**os.environ, **SINGLE_THREAD, **self.extra_env}
        self.size = size
        # started at once: each imports shadebench's modules (worker.PRELOAD) while the parent works
        self.procs = [subprocess.Popen([sys.executable, "-m", "shadebench.evaluation.timing.worker"],
                                       stdin=subprocess.PIPE, stdout=subprocess.PIPE, env=env)
                      for _ in range(size)]
        self.built: set = set()

    def _send(self, p: int, msg) -> None:
        worker.write(self.procs[p].stdin, msg)

    def _reply(self, p: int, msg):
        proc = self.procs[p]
        reply = worker.read(proc.stdout)
        if reply is None:
            raise TimingError(f"timing process {p} exited (status {proc.poll()}) during {msg[0]} {msg[1]!r}")
        status, value = reply
        if status != "ok":
            raise TimingError(f"timing process {p}, {msg[0]} {msg[1]!r}: {value}")
        return value

    def _ask(self, p: int, msg):
        self._send(p, msg)
        return self._reply(p, msg)

    def _ask_all(self, msg) -> list:
        """``msg`` to every process at once, then their replies: untimed work (a build, a drop)
        runs in all of them together (timed rounds never do: :meth:`rounds` asks one)."""
        for p in range(self.size):
            self._send(p, msg)
        return [self._reply(p, msg) for p in range(self.size)]

    def build(self, comparison) -> dict:
        """Build ``comparison`` in every process, all at once (untimed): ``{job: None | error
        text}`` (a job that failed in any process is left out everywhere)."""
        merged: dict = {}
        for status in self._ask_all(("build", comparison.name, comparison.builder, comparison.args,
                                     comparison.warmup)):
            for n, s in status.items():
                if s != "ok" or n not in merged:
                    merged[n] = s if s != "ok" else merged.get(n)
        self.built.add(comparison.name)
        return merged

    def rounds(self, comparison, p: int, orders: list) -> dict:
        return self._ask(p, ("rounds", comparison.name, orders))

    def drop(self, comparison) -> None:
        self._ask_all(("drop", comparison.name))
        self.built.discard(comparison.name)

    def close(self) -> None:
        for proc in self.procs:
            try:
                worker.write(proc.stdin, ("exit",))
                proc.stdin.close()
                proc.wait(timeout=30)
            except Exception:  # noqa: BLE001 - a dead worker is simply gone
                proc.kill()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LocalPool:
    """The same interface in this process (``size`` simulated processes sharing one
    interpreter): for tests, never for a reported figure."""

    def __init__(self, size: int = 2):
        self.size = size
        self.jobs: dict = {}

    def build(self, comparison) -> dict:
        jobs, status = worker.build(comparison.builder, comparison.args, comparison.warmup)
        self.jobs[comparison.name] = jobs
        return {n: (None if s == "ok" else s) for n, s in status.items()}

    def rounds(self, comparison, p: int, orders: list) -> dict:
        return worker.time_rounds(self.jobs[comparison.name], orders)

    def drop(self, comparison) -> None:
        self.jobs.pop(comparison.name, None)

    def close(self) -> None:
        self.jobs.clear()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_SHARED: list = []


def shared_pool(size: int | None = None, env: dict | None = None):
    """The report's timing processes: started on first use, kept for every later comparison
    (each process loads the kernels once), closed when this interpreter exits. ``size``
    defaults to :data:`evaluation.timing.engine.PROCESSES`; ``env``: extra environment of the
    processes (a pool with another ``env`` replaces the shared one)."""
    import atexit
    from shadebench.evaluation.timing.engine import PROCESSES
    size = size or PROCESSES
    env = dict(env or {})
    if _SHARED and _SHARED[0].size == size and _SHARED[0].extra_env == env \
            and all(p.poll() is None for p in _SHARED[0].procs):
        return _SHARED[0]
    while _SHARED:
        _SHARED.pop().close()
    pool = TimingPool(size, env)
    _SHARED.append(pool)
    if len(_SHARED) == 1 and not getattr(shared_pool, "_registered", False):
        atexit.register(lambda: [q.close() for q in _SHARED])
        shared_pool._registered = True
    return pool
