"""Compile the methods' kernels on every core before anything is timed.

Compiling is not timed work, and on a fresh clone it is most of the report's first minutes
(Numba compiles each method's kernels at its first call, a few seconds each, on one core).
:func:`precompile` splits the registered methods over ``workers`` processes; each calls
each of its methods once on a small (quick, 128 px) scene of every kind it needs (an
untextured and a textured one), which writes the compiled code to Numba's on-disk cache.
The runner's first call then loads it from there, so on a cold run the report's "first
call" table shows cache loads, not compiles. Methods that are not registered by name (a file or a
``module:function`` given on the command line) compile in the main process as before.

A worker's failure only costs time: a method that raises, a worker that crashes or hangs
(:data:`PRECOMPILE_TIMEOUT`) stops the precompile, and the method compiles (or fails, with
its reason, under the runner's watchdog) in the main process when it is scored.
"""
from __future__ import annotations

import multiprocessing as mp
import os
from concurrent.futures import ProcessPoolExecutor

PRECOMPILE_TIMEOUT = 900.0  # s for all of a worker's kernels and the work alongside; a hung method is then scored as usual


def _compile(jobs) -> tuple[list[str], list[tuple]]:
    """In a worker: one call of each (method name, params, scene name); the errors seen and,
    per job, ``(name, params, scene, seconds)``: the wall seconds of its first call (compile or
    cache load; a helper several methods share is counted with the first that compiles it)."""
    import dataclasses

    import numpy as np

    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.evaluation.timing import Stopwatch
    from shadebench.renderer.registry import get_method
    errors, seconds = [], []
    for name, params, scene in jobs:
        try:
            m = dataclasses.replace(get_method(name), params=dict(params))
            prep = prepare(get_scene(scene, quick=True))
            out = np.zeros((prep.raster.height, prep.raster.width, 3))
            clock = Stopwatch()
            m.shade(prep.scene, prep.raster, out, **m.params)
            seconds.append((name, params, scene, clock.seconds()))
        except Exception as e:  # noqa: BLE001 - reported, then compiled again in the main process
            errors.append(f"{name} on {scene}: {type(e).__name__}: {e}")
    return errors, seconds


def jobs_for(methods, specs) -> list[tuple]:
    """(method name, params, scene) for each registered method: the first scene of ``specs``
    it applies to that provides a texture, and the first that does not (each is its own
    compiled code)."""
    from shadebench.renderer.registry import methods as registered
    names = registered()
    out = []
    for m in methods:
        if names.get(m.name) is None or names[m.name].shade is not m.shade:
            continue  # not registered by this name: compiled where it is scored
        seen = set()
        for spec in specs:
            kind = "texture" in spec.provides
            if kind in seen or m.applicable(spec) is not None:
                continue
            seen.add(kind)
            out.append((m.name, tuple(sorted(m.params.items())), spec.name))
    return out


def deal_out(jobs, workers: int) -> list[list]:
    """The jobs split over ``workers`` chunks of about equal length: the jobs of the default
    dtype (float64) interleaved (a mix of method families on each worker), the jobs of
    another dtype (``dtype=float32``: its shared helpers compile once per process) kept
    together on one worker, the largest group first on the shortest chunk."""
    chunks = [[] for _ in range(workers)]
    groups: dict = {}
    for job in jobs:
        groups.setdefault(dict(job[1]).get("dtype", "float64"), []).append(job)
    default = groups.pop("float64", [])
    for group in sorted(groups.values(), key=len, reverse=True):
        min(chunks, key=len).extend(group)
    for job in default:
        min(chunks, key=len).append(job)
    return [c for c in chunks if c]


def precompile(methods, specs, workers: int | None = None, log=print, alongside=None) -> list[tuple]:
    """Populate Numba's cache for ``methods`` on the kinds of scene in ``specs``; per
    (method, scene) call made, ``(name, params, scene, seconds)`` (its compile or cache-load
    time, :func:`_compile`). ``workers`` defaults to the core count. ``alongside``: a
    callable run in this process while the workers compile (untimed work such as reference
    renders: the compile leaves a core idle at its tail, a render's JIT phase leaves one idle
    at its start); it runs in any case, also when there is nothing to compile."""
    jobs = jobs_for(methods, specs)
    workers = min(workers or os.cpu_count() or 1, len(jobs))
    if workers < 2:
        if alongside is not None:
            alongside()
        return []  # one core: the runner's own first calls compile, nothing to gain
    seconds = []
    chunks = deal_out(jobs, workers)
    from shadebench.core.progress import stage
    with stage(f"compiling {len(jobs)} kernels on {workers} processes"):
        ctx = mp.get_context("spawn")  # not fork: Mitsuba's and Numba's threads may be running
        pool = None
        try:
            try:
                pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
                results = pool.map(_compile, chunks, timeout=PRECOMPILE_TIMEOUT)  # submitted now
            except Exception as e:  # noqa: BLE001 - a pool that cannot start only costs time
                results = _stopped(e, pool, log)
            if alongside is not None:
                try:
                    alongside()
                except BaseException as e:  # its error is the caller's: the workers are stopped first
                    _stopped(e, pool, log)
                    raise
            try:
                for errors, took in results:
                    seconds += took
                    for e in errors:
                        log(f"[precompile] {e} (it is compiled, or fails, again when scored)")
            except Exception as e:  # noqa: BLE001 - a crashed or hung worker only costs time
                _stopped(e, pool, log)
        finally:
            if pool is not None:
                pool.shutdown(wait=False, cancel_futures=True)
    return seconds


def _stopped(e, pool, log) -> tuple:
    """Log why the precompile stopped and kill its workers (a hung one is not waited for)."""
    log(f"[precompile] stopped: {type(e).__name__}: {e}; the remaining kernels compile"
        " (or fail, with their reason, under the watchdog) when they are scored")
    for proc in list((getattr(pool, "_processes", None) or {}).values()):  # pool may be None
        proc.kill()
    return ()


def compile_note(seconds: list) -> str:
    """The stage table's note on :func:`precompile`'s calls: their sum and the costliest."""
    if not seconds:
        return "no kernel compiled ahead (one core, or every method cached)"
    top = sorted(seconds, key=lambda r: -r[3])[:5]
    label = lambda n, p: n + (f"[{','.join(f'{k}={v}' for k, v in p)}]" if p else "")  # noqa: E731
    return (f"{len(seconds)} first calls, {sum(r[3] for r in seconds):.0f} s summed over the"
            " compile processes; costliest: " + ", ".join(f"{label(n, p)} {s:.0f} s" for n, p, _, s in top))
