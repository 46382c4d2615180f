"""Sweeps: a grid of (scene, scene parameters, method parameters) x methods evaluated on
``dask.distributed`` (a ``LocalCluster`` by default, or the scheduler at an address).

One task is one grid point: a scene (with its exponent ``n`` or resolution replaced, when
the grid names them) and one assignment of method parameters, with every method of the
sweep. A worker runs :func:`evaluation.runner.frames.score` on it, so the fresh methods of a task
are timed with ``phong`` in one run of the measurement engine (:mod:`evaluation.timing.engine`,
in the worker's timing processes), and the records are the runner's records, in its cache
(``$SHADEBENCH_CACHE/results``, keyed as always by method fingerprint, scene hash,
reference and repeats; a cached record keeps its own run) — on a cluster whose workers do not
share that directory the client writes each returned record and image into its own cache too.
Each record computed by a sweep names the ``host`` (and worker address) that timed it, the
sweep's ``run`` id and the environment variables that change timings
(:func:`evaluation.timing.speed_environment`: the workers run in the client's environment, not
with dask's malloc tuning);
:func:`speedups` divides times only between records of the same host, run and task
(records from the cache keep the host and run that measured them).
"""
from __future__ import annotations

import dataclasses
import itertools
import os
import socket
import uuid
from pathlib import Path

import numpy as np


@dataclasses.dataclass(frozen=True)
class Task:
    """One grid point of a sweep: the scene (variant), the methods, one assignment of method
    parameters, the repeats, the sweep's run id and the task's label."""
    scene: object          # SceneSpec
    methods: tuple         # method names
    params: tuple          # ((key, value), ...) method parameters
    repeats: int
    run: str
    label: str
    with_ssim: bool = True  # False: records without SSIM (a sweep that reads NMSE and speed only)


def _scene_variant(spec, exponent=None, resolution=None):
    name = spec.name
    if exponent is not None:
        objs = tuple(dataclasses.replace(o, material=dataclasses.replace(o.material, n=float(exponent)))
                     for o in spec.objects)
        spec = dataclasses.replace(spec, objects=objs)
        name += f"@n={exponent:g}"
    if resolution is not None:
        spec = spec.with_resolution(int(resolution))
        name += f"@{int(resolution)}px"
    return dataclasses.replace(spec, name=name)


def grid(methods, scenes, params: dict | None = None, exponents=None, resolutions=None,
         repeats: int = 5, run: str | None = None) -> list[Task]:
    """Tasks of the cartesian product scenes x exponents x resolutions x method params."""
    from shadebench.renderer.registry import FRAME, get_method
    run = run or uuid.uuid4().hex[:12]
    for m in methods:  # unknown methods / parameters fail here, before any cluster starts
        info = get_method(m, FRAME)
        if params:
            info.with_params(**{k: v[0] for k, v in params.items()})
    keys = sorted(params or {})
    combos = list(itertools.product(*[params[k] for k in keys])) if keys else [()]
    tasks = []
    for spec in scenes:
        for n in (exponents or [None]):
            for res in (resolutions or [None]):
                variant = _scene_variant(spec, n, res)
                for values in combos:
                    p = tuple(zip(keys, values))
                    label = variant.name + ("[" + ",".join(f"{k}={v}" for k, v in p) + "]" if p else "")
                    tasks.append(Task(variant, tuple(methods), p, int(repeats), run, label))
    return tasks


def run_task(task: Task, client_cache: str | None = None) -> list[dict]:
    """On a worker: score the task's methods on its scene; records plus their images (none
    when the worker's cache is ``client_cache``, the client's: the worker wrote them there,
    and holding every frame of a 2048² task to send it back costs 0.4 GB)."""
    from shadebench.core.cache import cache_dir, write_json
    from shadebench.evaluation.runner.frames import record_cache_key, score
    from shadebench.references.render import render_reference
    from shadebench.renderer.registry import get_method
    try:
        from distributed import get_worker
        worker = get_worker().address
    except (ImportError, ValueError):
        worker = "local"
    host = socket.gethostname()
    from shadebench.evaluation.timing import speed_environment, timed_seconds, warmup_seconds
    methods = [get_method(m).with_params(**dict(task.params)) for m in task.methods]
    timed0, warm0 = timed_seconds(), warmup_seconds()
    shared = client_cache is not None and Path(client_cache) == cache_dir()
    images = _Float32Images()  # each frame kept as float32 as it is handed on, not all as float64
    recs = score(methods, [task.scene], repeats=task.repeats, on_image=None if shared else images,
                 log=lambda *_: None, with_ssim=task.with_ssim)
    timed = {"timed_s": timed_seconds() - timed0, "warmup_s": warmup_seconds() - warm0}
    ref = render_reference(task.scene, log=lambda *_: None)
    out = []
    for i, (m, rec) in enumerate(zip([m for m in methods if m.applicable(task.scene) is None], recs)):
        key = record_cache_key(m, task.scene, ref, task.repeats)
        img = images.frames.get(m.label)
        cached = rec.pop("cached")
        if not cached or "host" not in rec:
            rec.update({"host": host, "worker": worker, "run": task.run,
                        "environment": speed_environment()} if not cached else
                       {"host": rec.get("host", "unknown"), "run": rec.get("run", "unknown")})
            write_json(cache_dir("results") / f"{key}.json", rec)
        out.append({**rec, "task": task.label, "record_key": key, "cached": cached,
                    "image": img,  # None: failed
                    "task_seconds": timed if i == 0 else None})  # the worker's timing loops, once
    return out


class _Float32Images:
    """``score``'s ``on_image``: every frame (a cached one read too), kept as float32."""

    def __init__(self):
        self.frames: dict = {}

    def wants(self, spec, label, key) -> bool:
        return True

    def __call__(self, spec, label, image, key) -> None:
        self.frames[label] = image.astype(np.float32)


def _store_locally(rec: dict) -> None:
    """The client's cache gets every record (a no-op when workers share it)."""
    from shadebench.core.cache import cache_dir, read_json, write_json
    from shadebench.core.image_io import write_exr
    path = cache_dir("results") / f"{rec['record_key']}.json"
    img_path = path.with_suffix(".exr")
    if not img_path.exists() and rec["image"] is not None:  # a failed record has no image
        write_exr(img_path, rec["image"])
    if read_json(path) is None:
        write_json(path, {k: v for k, v in rec.items()
                          if k not in ("image", "task", "record_key", "cached", "task_seconds")})


def run_sweep(tasks: list[Task], scheduler: str | None = None, workers: int = 2,
              threads_per_worker: int = 1, log=print) -> list[dict]:
    """Evaluate ``tasks`` on a dask.distributed cluster; records in task order."""
    from shadebench.evaluation.timing import add_worker_seconds
    try:
        from distributed import Client, LocalCluster
    except ImportError as e:
        raise RuntimeError(f"dask.distributed is not installed ({e}); pip install shadebench[sweep]") from None
    cluster = None
    saved = dict(os.environ)
    if scheduler:
        client = Client(scheduler)
    else:
        import dask
        # dask's nanny sets its "pre-spawn-environ" (MALLOC_TRIM_THRESHOLD_=65536,
        # OMP_NUM_THREADS=1, ...) in each worker and, before each spawn, in this process's
        # os.environ, which every process started afterwards inherits. The malloc setting
        # makes every large array a fresh mmap: the workers' timings and, after a sweep, the
        # report's timing processes ran slower (a frame's raster pass 3.5x). The workers run
        # in this process's environment instead, and this process's is restored.
        try:
            with dask.config.set({"distributed.nanny.pre-spawn-environ": {}}):
                cluster = LocalCluster(n_workers=workers, threads_per_worker=threads_per_worker,
                                       processes=True, dashboard_address=None)
        finally:  # the nanny still sets PYTHONHASHSEED; a failed start must not keep it
            _restore_environ(saved)
        client = Client(cluster)
    try:
        log(f"[sweep] {len(tasks)} tasks on {scheduler or f'a LocalCluster of {workers} workers'}")
        from shadebench.core.cache import cache_dir
        futures = client.map(run_task, tasks, pure=False, client_cache=str(cache_dir()))
        records = []
        for task, fut in zip(tasks, futures):
            recs = fut.result()
            for rec in recs:
                _store_locally(rec)
                rec.pop("image")
                seconds = rec.pop("task_seconds", None)
                if seconds:  # the worker's seconds in timing loops count as this run's
                    add_worker_seconds(**seconds)
                log(f"[sweep] {task.label}: {rec['method']} nmse={rec['nmse']:.3e}"
                    f" {rec['time_ms']:.2f} ms on {rec.get('host')}{' (cached)' if rec['cached'] else ''}")
            records.extend(recs)
        return records
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
        _restore_environ(saved)  # a worker the nanny restarted sets its variables again


def _restore_environ(saved: dict) -> None:
    """``os.environ`` back to ``saved`` (variables added removed, changed ones reset)."""
    for k in set(os.environ) - set(saved):
        del os.environ[k]
    os.environ.update(saved)


def speedups(records: list[dict], baseline: str) -> list[dict]:
    """``time(baseline) / time(method)`` for every record that shares host, run and task
    with a record of the ``baseline`` method; never across hosts or runs."""
    groups: dict = {}
    for r in records:
        groups.setdefault((r.get("host"), r.get("run"), r["task"]), []).append(r)
    rows = []
    for (host, run, task), recs in groups.items():
        base = [r for r in recs if r["method_name"] == baseline]
        if not base:
            continue
        for r in recs:
            if r is base[0]:
                continue
            rows.append({"task": task, "method": r["method"], "host": host, "run": run,
                         "speedup": base[0]["time_ms"] / r["time_ms"]})
    return rows
