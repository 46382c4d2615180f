"""A run's own time table: wall time and CPU-seconds of each stage (this process and its
child processes, with what their own children spent once they waited for them), so that the next change that makes a run slower is seen.

    clock = StageClock()
    with clock.stage("references"):
        ...
    clock.rows()  # [{"stage", "wall_s", "cpu_s", "children_cpu_s", "note", *counters}]

``counters``: name -> a callable returning a cumulative figure of the process (the report
passes the evaluation layer's ``timing.timed_seconds`` as ``timed_s``, the seconds of timed
rounds: the part that runs alone, single-threaded, and no pool can shorten; and
``timing.warmup_seconds`` as ``warmup_s``); each row has the stage's increase of each.

``peak_mb`` / ``children_peak_mb``: the peak resident memory (MiB) of this process and of its
largest child as of the stage's end, the children that ended (and were waited for) and those
still running (a pool's workers: their ``VmHWM``) alike; a peak only grows (the stage where
it grows is the one that made it).

``children_cpu_s``: the CPU-seconds the stage's children spent in it: those that ended during
the stage (``resource.getrusage(RUSAGE_CHILDREN)``, less what they had spent before it) and
those still running at its end (a pool's workers, whose pool outlives the stage: what they
spent since its start, from ``psutil``).

:func:`part` times a piece of the innermost open stage (its ``parts``: what the stage spent
its time on, measured in each run).
"""
from __future__ import annotations

import contextlib
import resource
import time
from pathlib import Path

import psutil

_OPEN: list[dict] = []  # the stages open now, innermost last (a StageClock may nest in another's)


def _live_children() -> dict:
    """pid -> (create time, CPU-seconds so far incl. its own waited-for children) of this
    process's running direct children."""
    out = {}
    for p in psutil.Process().children():
        try:
            with p.oneshot():
                t = p.cpu_times()
                out[p.pid] = (p.create_time(), t.user + t.system + t.children_user + t.children_system)
        except psutil.Error:  # ended meanwhile: counted by RUSAGE_CHILDREN once waited for
            pass
    return out


def _live_peak_mb() -> float:
    """The largest peak resident memory (VmHWM, MiB) of this process's running descendants."""
    peak = 0.0
    for p in psutil.Process().children(recursive=True):
        try:
            for line in Path(f"/proc/{p.pid}/status").read_text().splitlines():
                if line.startswith("VmHWM:"):
                    peak = max(peak, int(line.split()[1]) / 1024)
        except (OSError, ValueError):  # ended meanwhile, or no /proc (not Linux)
            pass
    return peak


def _peaks_mb() -> tuple[float, float]:
    """Peak resident memory so far (MiB) of this process and of its largest child (ended or running)."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return own, max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, _live_peak_mb())


def _ended_children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _children_mark() -> tuple[float, dict]:
    """The ended children's CPU-seconds and the running ones' (:func:`_live_children`), read
    together: again if a child was waited for between the two reads (it would be in both, or
    in neither)."""
    while True:
        ended = _ended_children_cpu()
        live = _live_children()
        if _ended_children_cpu() == ended:
            return ended, live


def _children_cpu_since(start: tuple[float, dict]) -> float:
    """CPU-seconds this process's children spent since ``start`` (:func:`_children_mark`)."""
    ended0, live0 = start
    ended1, live = _children_mark()
    ended = ended1 - ended0  # whole lives of the children waited for since
    ended -= sum(cpu for pid, (born, cpu) in live0.items() if live.get(pid, (None,))[0] != born)
    running = sum(cpu - (live0[pid][1] if live0.get(pid, (None,))[0] == born else 0.0)
                  for pid, (born, cpu) in live.items())
    return max(ended, 0.0) + running  # max: the two clocks' rounding (a few ms), not a sign error


@contextlib.contextmanager
def part(name: str):
    """Time the block as a part of the stage innermost when it began (nothing when none is
    open; a part timed in a thread goes to the stage open when the thread began it)."""
    target = _OPEN[-1] if _OPEN else None
    t0 = time.perf_counter()
    try:
        yield
    finally:
        add_part(name, time.perf_counter() - t0, target)


def add_part(name: str, wall_s: float, stage: dict | None = None) -> None:
    """A part timed elsewhere (e.g. in a child process) added to ``stage`` (a stage's row;
    default: the innermost open stage)."""
    stage = stage if stage is not None else (_OPEN[-1] if _OPEN else None)
    if stage is not None:
        stage.setdefault("parts", []).append({"stage": name, "wall_s": float(wall_s)})


def parts_note(row: dict, top: int = 4) -> str:
    """The stage's costliest parts (:func:`part`; those of one name summed), e.g.
    ``"gi references 31 s, animations 9 s"``."""
    sums: dict = {}
    for r in row.get("parts", ()):
        sums[r["stage"]] = sums.get(r["stage"], 0.0) + r["wall_s"]
    return ", ".join(f"{n} {s:.0f} s" for n, s in sorted(sums.items(), key=lambda kv: -kv[1])[:top])


class StageClock:
    """Stages in the order they ran, each with its wall time and CPU-seconds."""

    def __init__(self, counters: dict | None = None):
        self._rows: list[dict] = []
        self._counters = dict(counters or {})
        self._child_peak = 0.0

    @contextlib.contextmanager
    def stage(self, name: str):
        """Time the block as stage ``name``; :meth:`note` adds a remark (e.g. cache hits)."""
        t0, c0, k0 = time.perf_counter(), time.process_time(), _children_mark()
        n0 = {k: f() for k, f in self._counters.items()}
        row = {"stage": name, "note": ""}
        self._rows.append(row)
        _OPEN.append(row)
        try:
            yield row
        finally:
            del _OPEN[next(i for i in reversed(range(len(_OPEN))) if _OPEN[i] is row)]
            own, child = _peaks_mb()
            self._child_peak = child = max(child, self._child_peak)  # a running child's may end unseen
            row.update(wall_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0,
                       peak_mb=own, children_peak_mb=child,
                       children_cpu_s=_children_cpu_since(k0),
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
