"""A run's own time table: wall time and CPU-seconds of each stage (this process and the
child processes it waited for), so that the next change that makes a run slower is seen.

    clock = StageClock()
    with clock.stage("references"):
        ...
    clock.rows()  # [{"stage", "wall_s", "cpu_s", "children_cpu_s", "note", *counters}]

``counters``: name -> a callable returning a cumulative figure of the process (the report
passes the evaluation layer's ``timing.timed_seconds`` as ``timed_s``, the seconds of timed
rounds: the part that runs alone, single-threaded, and no pool can shorten; and
``timing.warmup_seconds`` as ``warmup_s``); each row has the stage's increase of each.

``peak_mb`` / ``children_peak_mb``: the peak resident memory (MiB) of this process and of its
largest waited-for child as of the stage's end (a peak only grows: the stage where it grows
is the one that made it).

CPU-seconds of children are those of the children that ended (and were waited for) during
the stage (``resource.getrusage(RUSAGE_CHILDREN)``): a pool's workers count when they exit.
"""
from __future__ import annotations

import contextlib
import resource
import time


def _peaks_mb() -> tuple[float, float]:
    """Peak resident memory so far (MiB) of this process and of its largest waited-for child."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return own, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


class StageClock:
    """Stages in the order they ran, each with its wall time and CPU-seconds."""

    def __init__(self, counters: dict | None = None):
        self._rows: list[dict] = []
        self._counters = dict(counters or {})

    @contextlib.contextmanager
    def stage(self, name: str):
        """Time the block as stage ``name``; :meth:`note` adds a remark (e.g. cache hits)."""
        t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
        n0 = {k: f() for k, f in self._counters.items()}
        row = {"stage": name, "note": ""}
        self._rows.append(row)
        try:
            yield row
        finally:
            own, child = _peaks_mb()
            row.update(wall_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0,
                       peak_mb=own, children_peak_mb=child,
                       children_cpu_s=_children_cpu() - k0,
                       **{k: f() - n0[k] for k, f in self._counters.items()})

    def rows(self) -> list[dict]:
        """The stages, with a ``total`` row (CPU per wall: how many cores the run kept busy)."""
        out = [dict(r) for r in self._rows if "wall_s" in r]
        if out:
            wall = sum(r["wall_s"] for r in out)
            cpu = sum(r["cpu_s"] + r["children_cpu_s"] for r in out)
            out.append({"stage": "total", "wall_s": wall, "cpu_s": sum(r["cpu_s"] for r in out),
                        "children_cpu_s": sum(r["children_cpu_s"] for r in out),
                        "peak_mb": max(r["peak_mb"] for r in out),
                        "children_peak_mb": max(r["children_peak_mb"] for r in out),
                        **{k: sum(r[k] for r in out) for k in self._counters},
                        "note": f"{cpu / wall:.2f} CPU-seconds per second" if wall > 0 else ""})
        return out
