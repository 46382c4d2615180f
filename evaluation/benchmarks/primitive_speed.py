"""Speed of the chapter-5 line and circle methods, in the venues of chapter 2
(:mod:`evaluation.benchmarks.specular_speed`): a ratio depends on how it is measured, so each row says where.

- ``kernel``: the compiled kernel alone drawing the whole set into preallocated fragment
  buffers (single-threaded throughput: independent primitives, no Python in the loop);
- ``latency``: one call per primitive of median length (Numba dispatch included: the cost
  of drawing one primitive from Python);
- ``set``: the registered method's ``draw`` on the whole set (buffers allocated, peers'
  per-primitive Python calls included): what ``shadebench score`` times;
- ``compute``: the same kernel source compiled with its fragment output going to a ring of
  1 024 fragments (32 KiB, resident in the L1/L2 cache) instead of the whole list, so every
  coordinate and intensity is still computed and stored, without the memory traffic of a
  list of hundreds of thousands of fragments: the cost of the interpolation itself, the
  thesis's venue for "faster linear interpolation".

Each job is ``reps`` calls sized to about 1 ms in each timing process (:func:`batched`); all
jobs of a benchmark are timed by the measurement engine
(:func:`evaluation.benchmarks.venue.venue_runs`: the report's timing processes, one at a
time, every round a new random order of the jobs, until the budget is spent or the last look);
reported per job: the engine's per-job figure (the geometric mean over the processes of each
process's median) with its Student-t interval over the processes, in ns per call, per pixel
written and per primitive, and speed-ups by the engine's estimator (:func:`ratio`). A control
(a kernel timed against itself, ``name#2``) shows the remaining noise.
"""
from __future__ import annotations

import functools

import types

import numba
import numpy as np
import pandas as pd

from shadebench.evaluation.timing.engine import job_estimate, look_level

from shadebench.core.primitive_sets import get_primitive_set
from shadebench.evaluation.stored import stored
from shadebench.renderer.primitives.fragments import fragment_buffers
from shadebench.evaluation.runner.frames import scaled_budget_s

def kernel_jobs(need: str) -> dict:
    """Speed-table label -> (method, its parameters) of every registered primitive method
    that declares a compiled kernel and draws ``need`` (``line``, ``circle``), in
    registration order (``register_method(..., kernel=, speed_labels=)``)."""
    from shadebench.renderer.registry import PRIMITIVE, methods
    return {label: (m, params) for m in methods(PRIMITIVE).values() if m.kernel and need in m.needs
            for label, params in m.speed_labels.items()}


def line_kernels() -> tuple:
    """The labels of the line kernels (e.g. ``l5-symmetric``: ``l5-circular`` with
    ``symmetric=True``)."""
    return tuple(kernel_jobs("line"))

RING = 1024


@numba.njit(cache=False, inline="always")
def _put_ring(P, X, Y, V, n, pid, a, b, v, steep):
    i = n & (RING - 1)
    P[i] = pid
    if steep:
        X[i] = b
        Y[i] = a
    else:
        X[i] = a
        Y[i] = b
    V[i] = v
    return n + 1


@functools.lru_cache(maxsize=None)
def compute_only(kernel):
    """``kernel`` recompiled with ``_put`` writing into a ring of RING fragments (see
    ``compute``)."""
    fn = kernel.py_func
    g = dict(fn.__globals__, _put=_put_ring)
    clone = types.FunctionType(fn.__code__, g, fn.__name__ + "_compute", fn.__defaults__, fn.__closure__)
    return numba.njit(cache=False)(clone)


def line_kernel_job(name: str, lines: np.ndarray, width: float = 1.0, compute: bool = False):
    """(callable drawing ``lines`` once, returning the fragment count) for the line kernel
    labelled ``name`` (``name#2``: the same kernel again, a control); ``compute``: the
    ring-buffer build of the kernel (``compute`` venue)."""
    method, params = kernel_jobs("line")[name.split("#")[0]]
    kernel, args, capacity = method.kernel(np.ascontiguousarray(lines, np.float64), width, **params)
    if compute:
        kernel = compute_only(kernel)
        bufs = fragment_buffers(RING)
        return lambda: kernel(*args, *bufs)
    bufs = fragment_buffers(capacity)
    return lambda: kernel(*args, *bufs)

def circle_kernel_job(label: str, circles: np.ndarray):
    """(callable drawing ``circles`` once, returning the fragment count) for the circle
    kernel labelled ``label`` (``l7-circular``, ``l7-conical``)."""
    method, params = kernel_jobs("circle")[label]
    kernel, args, capacity = method.kernel(circles, 1.0, **params)
    bufs = fragment_buffers(capacity)
    return lambda: kernel(*args, *bufs)

SUB = 5


def _calibrate(run, target_s: float = 0.001) -> int:
    from shadebench.evaluation.timing import calibrate_reps

    def passes(reps):
        for _ in range(reps):
            run()
    return calibrate_reps(passes, target_s)


def batched(run):
    """``run`` as a job of ``reps`` calls sized to about 1 ms in this process, its ``units``
    making the engine report ns per call."""
    reps = _calibrate(run)

    def go():
        for _ in range(reps):
            run()
    go.units = reps * 1e-9
    return go


def benchmark(specs: dict, builder: str, args: tuple, budget: float = 10.0, verdicts: tuple = (),
              figures: tuple = ()) -> pd.DataFrame:
    """``specs``: label -> (run, pixels per run, primitives per run, venue), built in this
    process for the counts; ``builder(*args)`` builds the same jobs, batched
    (:func:`batched`), in each timing process. Timed by the measurement engine
    (:func:`evaluation.benchmarks.venue.venue_runs`: the report's timing processes, each
    round a new random order, every look) until ``verdicts`` ((baseline label, method label, T))
    and ``figures`` ((name, ((baseline, method), ...), aggregate, T)) are decided or the budget
    (``budget`` nominal seconds, :func:`scaled_budget_s`) is spent (without them: the budget).
    Rows: label, venue, ns_per_call, ns_per_pixel, ns_per_primitive with ``_low`` / ``_high`` (the engine's interval over the processes), runs (per
    process, ns per call per round), timing_noise, run (the comparison: a ratio pairs two rows of
    one run only)."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import Figure
    name = builder.rsplit(":", 1)[1]
    figs = tuple(Figure(n, tuple(tuple(p) for p in pairs), agg, t) for n, pairs, agg, t in figures)
    runs, res = venue_runs(name, builder, args, [], 0.0, scaled_budget_s(budget),
                           verdicts=tuple(verdicts), figures=figs)
    run_id = f"{name}:{res.seed}"
    rows = []
    for k, (run, pixels, prims, venue) in specs.items():
        if k in res.failures:
            raise RuntimeError(f"benchmark job {k}: {res.failures[k]}")
        per_process = [list(r["times"][k]) for r in runs]
        med, lo, hi = job_estimate(per_process, look_level()).as_tuple()
        rows.append({"method": k, "venue": venue, "ns_per_call": med,
                     "ns_per_pixel": med / max(pixels, 1), "ns_per_pixel_low": lo / max(pixels, 1),
                     "ns_per_pixel_high": hi / max(pixels, 1),
                     "ns_per_primitive": med / max(prims, 1), "ns_per_primitive_low": lo / max(prims, 1),
                     "ns_per_primitive_high": hi / max(prims, 1), "pixels": pixels, "primitives": prims,
                     "runs": per_process, "timing_noise": _worst([r["noise"] for r in runs]), "run": run_id})
    df = pd.DataFrame(rows)
    df.attrs.update(timing=res.describe(), seed=res.seed, processes=len(runs), stopped=res.stopped)
    return df


def _worst(noise) -> float:
    finite = [x for x in noise if x == x]
    return max(finite) if finite else float("nan")


def line_specs(scene: str, quick: bool, names, venues: tuple, classes: tuple,
               class_kernels: tuple | None = None) -> tuple[dict, np.ndarray]:
    """("name|venue" -> (run, pixels per run, primitives per run, venue), the lines) of
    :func:`line_benchmark`."""
    from shadebench.renderer.registry import PRIMITIVE, methods as registered_methods
    every = names is None
    names = line_kernels() if every else names
    prims = get_primitive_set(scene, quick).build()
    lines = prims.lines
    major = np.maximum(np.abs(lines[:, 2] - lines[:, 0]), np.abs(lines[:, 3] - lines[:, 1]))
    one = lines[np.argsort(major)[len(major) // 2]][None, :]
    jobs = {}
    for name in names:
        run = line_kernel_job(name, lines, prims.width)
        count = run()
        if "kernel" in venues:
            jobs[(name, "kernel")] = (run, count, len(lines), "kernel")
        if "compute" in venues:
            jobs[(name, "compute")] = (line_kernel_job(name, lines, prims.width, True), count, len(lines), "compute")
        for label, low, high in (classes if class_kernels is None or name in class_kernels else ()):
            sub = lines[(major >= low) & (major < high)]
            if len(sub):
                job = line_kernel_job(name, sub, prims.width, True)
                jobs[(name, f"compute {label}")] = (job, line_kernel_job(name, sub, prims.width)(), len(sub), "compute")
        if "latency" in venues:
            run1 = line_kernel_job(name, one, prims.width)
            jobs[(name, "latency")] = (run1, run1(), 1, "latency")
    if "set" in venues:
        for name, m in registered_methods(PRIMITIVE).items():
            if "line" in m.needs:  # the set venue: every registered line method
                f = m.shade(prims, **m.params)
                jobs[(name, "set")] = (lambda m=m: m.shade(prims, **m.params), len(f.v),
                                       len(lines), "set")
    return {f"{k[0]}|{k[1]}": v for k, v in jobs.items()}, lines


def line_batch_jobs(scene: str, quick: bool, names, venues: tuple, classes: tuple,
                    class_kernels: tuple | None = None) -> dict:
    """The line venue's builder (run in each timing process): :func:`line_specs`' runs, batched."""
    return {k: batched(v[0]) for k, v in line_specs(scene, quick, names, venues, classes, class_kernels)[0].items()}


@functools.lru_cache(maxsize=16)
@stored("line-benchmark")
def line_benchmark(scene: str = "lines-random", quick: bool = False, repeats: int = 7,
                   names: tuple | None = None, venues: tuple = ("kernel", "compute", "latency", "set"),
                   classes: tuple = (), class_kernels: tuple | None = None, verdicts: tuple = (),
                   figures: tuple = (), budget: float = 10.0) -> pd.DataFrame:
    """Line kernels ``names`` in the kernel, compute and latency venues and every
    registered line method (thesis, Gupta-Sproull, scikit-image) in the set venue, timed
    together by the measurement engine in the report's timing processes (a claim benchmarks
    only the jobs it compares, so that they are measured close together in time). ``classes``: (label, low, high) line-length classes of
    the major-axis length in pixels, ``low <= length < high``; each adds, per kernel (of
    ``class_kernels``; None: every kernel), a compute venue ``"compute LABEL"`` over the lines
    of that class only. ``verdicts``, ``figures``, ``budget``: the stopping rule
    (:func:`benchmark`; job labels ``"name|venue"``). Stored by its code, libraries and machine
    (``evaluation/claim_cache.stored``): a warm report times it again only when that changed."""
    args = (scene, bool(quick), None if names is None else tuple(names), tuple(venues), tuple(classes),
            None if class_kernels is None else tuple(class_kernels))
    specs, lines = line_specs(*args)
    df = benchmark(specs, "shadebench.evaluation.benchmarks.primitive_speed:line_batch_jobs", args, budget,
                   tuple(verdicts), tuple(figures))
    df["method"], df["venue"] = zip(*(s.split("|") for s in df.method))
    df.attrs["scene"], df.attrs["lines"] = scene, len(lines)
    return df


def circle_specs(scene: str, quick: bool) -> dict:
    """"label|venue" -> (run, pixels per run, primitives per run, venue) of :func:`circle_benchmark`."""
    from shadebench.renderer.registry import PRIMITIVE, methods as registered_methods
    prims = get_primitive_set(scene, quick).build()
    jobs = {}
    for label in kernel_jobs("circle"):
        run = circle_kernel_job(label, prims.circles)
        jobs[f"{label}|kernel"] = (run, run(), len(prims.circles), "kernel")
    for name, m in registered_methods(PRIMITIVE).items():
        if "circle" in m.needs or "curve" in m.needs:
            f = m.shade(prims, **m.params)
            jobs[f"{name}|set"] = (lambda m=m: m.shade(prims, **m.params), len(f.v),
                                   len(prims.circles), "set")
    return jobs


def circle_batch_jobs(scene: str, quick: bool) -> dict:
    """The circle venue's builder (run in each timing process)."""
    return {k: batched(v[0]) for k, v in circle_specs(scene, quick).items()}


@functools.lru_cache(maxsize=4)
@stored("circle-benchmark")
def circle_benchmark(scene: str = "circles", quick: bool = False, repeats: int = 7) -> pd.DataFrame:
    """The circle kernels (kernel venue) and every circle or curve method (set venue), timed
    together by the measurement engine; stored like :func:`line_benchmark` (``repeats`` is
    kept for the cache key; the engine sets the rounds)."""
    df = benchmark(circle_specs(scene, bool(quick)), "shadebench.evaluation.benchmarks.primitive_speed:circle_batch_jobs",
                   (scene, bool(quick)))
    df["method"], df["venue"] = zip(*(s.split("|") for s in df.method))
    return df


def ratio(df: pd.DataFrame, slow: str, fast: str, venue: str = "kernel",
          per: str = "call") -> tuple[float, tuple[float, float]]:
    """(t(slow) / t(fast), its 95 % interval) of one run: the engine's estimator over the
    processes (:func:`shadebench.evaluation.timing.engine.estimate`); ``per='pixel'`` divides
    each by its pixels written first. Both rows must come from one run (their rounds are
    paired): a ratio across runs is refused."""
    a = df[(df.method == slow) & (df.venue == venue)].iloc[0]
    b = df[(df.method == fast) & (df.venue == venue)].iloc[0]
    if "run" in df and a.run != b.run:
        raise ValueError(f"{slow} and {fast} ({venue} venue) were timed in different runs ({a.run}, {b.run}):"
                         " their rounds are not paired")
    from shadebench.evaluation.timing.engine import estimate, look_level
    r, lo, hi = estimate(list(zip(a.runs, b.runs)), look_level()).as_tuple()
    k = b.pixels / a.pixels if per == "pixel" else 1.0
    return r * k, (lo * k, hi * k)
