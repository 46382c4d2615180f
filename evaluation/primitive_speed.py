"""Speed of the chapter-5 line and circle methods, in the venues of chapter 2
(:mod:`evaluation.speed`): a ratio depends on how it is measured, so each row says where.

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

Each measurement (one job in one round) is the fastest of ``SUB`` sub-batches of calls of
about 1 ms each (the machine is shared: another process preempting a sub-batch only ever
adds time, so the fastest sub-batch rejects it), repeated ``repeats`` times with all jobs
interleaved (A B C A B C ...); reported per job: median and IQR over the rounds of ns per
pixel written and per primitive, and per-round ratios for speed-ups. A control (a kernel
timed against itself, ``name#2``) shows the remaining noise.
"""
from __future__ import annotations

import functools
import time
import types

import numba
import numpy as np
import pandas as pd

from shadebench.core.primitives import get_primitive_set
from shadebench.evaluation.claim_cache import stored
from shadebench.renderer import circles as C
from shadebench.renderer import lines as L
from shadebench.renderer.pixel_models import OFFSET_17_32, strip_table

LINE_KERNELS = ("bresenham", "l1-statistical", "l2-counter", "l3-area", "l4-levels", "l5-circular",
                "l5-symmetric", "square-model", "l6-quadratic", "l6-simple", "gupta-sproull")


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


def _buffers(cap):
    return (np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap))


def line_kernel_job(name: str, lines: np.ndarray, width: float = 1.0, compute: bool = False):
    """(callable drawing ``lines`` once, returning the fragment count); ``compute``: the
    running-sum build of the kernel."""
    lines = np.ascontiguousarray(lines, np.float64)
    near, far = L.wu_tables(16)
    table = {"bresenham": (L.bresenham, (), 1), "l1-statistical": (L.l1_statistical, (), 1),
             "l2-counter": (L.l2_counter, (), 1), "l3-area": (L.l3_area, (float(width),), 4),
             "l4-levels": (L.l4_levels, (16, near, far), 2),
             "l5-circular": (L.l5_circular, (OFFSET_17_32, False), 2),
             "l5-symmetric": (L.l5_circular, (OFFSET_17_32, True), 2),
             "square-model": (L.l5_circular, (0.5, False), 2),
             "l6-quadratic": (L.strip_filtered, (strip_table("quadratic", 64, 1.5), 1.5), 3),
             "l6-simple": (L.strip_filtered, (strip_table("simple", 64, 1.5), 1.5), 3),
             "gupta-sproull": (L.strip_filtered, (L.gs_table(), 1.5), 3)}
    kernel, args, per = table[name.split("#")[0]]  # "name#2": the same kernel again (a control)
    if compute:
        kernel = compute_only(kernel)
        bufs = _buffers(RING)
        return lambda: kernel(lines, *args, *bufs)
    bufs = _buffers(L.capacity_lines(lines, per))
    return lambda: kernel(lines, *args, *bufs)


def circle_kernel_job(model: str, circles: np.ndarray):
    centres = np.floor(circles[:, :2] + 0.5).astype(np.int64)
    radii = np.floor(circles[:, 2] + 0.5).astype(np.int64)
    tables, offsets = C.circle_tables(radii, model)
    bufs = _buffers(C.capacity_circles(radii))
    return lambda: C.l7_circles(centres, radii, tables, offsets, *bufs)


SUB = 5


def _calibrate(run, target_s: float = 0.001) -> int:
    run()
    reps = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(reps):
            run()
        dt = time.perf_counter() - t0
        if dt > target_s / 4 or reps > 1 << 20:
            return max(1, int(reps * target_s / max(dt, 1e-9)))
        reps *= 4


def benchmark(jobs: dict, repeats: int = 7) -> pd.DataFrame:
    """``jobs``: label -> (run, pixels per run, primitives per run, venue). Rows: label,
    venue, ns_per_pixel, ns_per_pixel_iqr, ns_per_primitive, ns_per_primitive_iqr, runs."""
    reps = {k: _calibrate(j[0]) for k, j in jobs.items()}
    times = {k: [] for k in jobs}
    for _ in range(repeats):
        for k, (run, _, _, _) in jobs.items():  # interleaved: every job once per round
            n = reps[k]
            best = float("inf")
            for _ in range(SUB):
                t0 = time.perf_counter()
                for _ in range(n):
                    run()
                best = min(best, time.perf_counter() - t0)
            times[k].append(best / n * 1e9)
    rows = []
    for k, (run, pixels, prims, venue) in jobs.items():
        t = np.array(times[k])
        iqr = float(np.percentile(t, 75) - np.percentile(t, 25))
        rows.append({"method": k, "venue": venue, "ns_per_call": float(np.median(t)),
                     "ns_per_pixel": float(np.median(t)) / max(pixels, 1), "ns_per_pixel_iqr": iqr / max(pixels, 1),
                     "ns_per_primitive": float(np.median(t)) / max(prims, 1),
                     "ns_per_primitive_iqr": iqr / max(prims, 1), "pixels": pixels, "primitives": prims,
                     "runs": t.tolist()})
    return pd.DataFrame(rows)


@functools.lru_cache(maxsize=16)
@stored("line-benchmark")
def line_benchmark(scene: str = "lines-random", quick: bool = False, repeats: int = 7,
                   names: tuple = LINE_KERNELS, venues: tuple = ("kernel", "compute", "latency", "set")
                   ) -> pd.DataFrame:
    """Line kernels ``names`` in the kernel, compute and latency venues and every
    registered line method (thesis, Gupta-Sproull, scikit-image) in the set venue,
    interleaved in one run (a claim benchmarks only the jobs it compares, so that they are
    measured close together in time). Stored by its code, libraries and machine
    (``evaluation/claim_cache.stored``): a warm report times it again only when that changed."""
    from shadebench.renderer.primitive_registry import primitive_methods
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
        if "latency" in venues:
            run1 = line_kernel_job(name, one, prims.width)
            jobs[(name, "latency")] = (run1, run1(), 1, "latency")
    if "set" in venues:
        for name, m in primitive_methods().items():
            if "line" in m.needs and (names == LINE_KERNELS or name in names):
                f = m.shade(prims, None, None, **m.params)
                jobs[(name, "set")] = (lambda m=m: m.shade(prims, None, None, **m.params), len(f.v),
                                       len(lines), "set")
    df = benchmark({f"{k[0]}|{k[1]}": v for k, v in jobs.items()}, repeats)
    df["method"], df["venue"] = zip(*(s.split("|") for s in df.method))
    df.attrs["scene"], df.attrs["lines"] = scene, len(lines)
    return df


@functools.lru_cache(maxsize=4)
@stored("circle-benchmark")
def circle_benchmark(scene: str = "circles", quick: bool = False, repeats: int = 7) -> pd.DataFrame:
    """The circle kernels (kernel venue) and every circle or curve method (set venue),
    interleaved; stored like :func:`line_benchmark`."""
    from shadebench.renderer.primitive_registry import primitive_methods
    prims = get_primitive_set(scene, quick).build()
    jobs = {}
    for model in ("circular", "conical"):
        run = circle_kernel_job(model, prims.circles)
        jobs[f"l7-{model}|kernel"] = (run, run(), len(prims.circles), "kernel")
    for name, m in primitive_methods().items():
        if "circle" in m.needs or "curve" in m.needs:
            f = m.shade(prims, None, None, **m.params)
            jobs[f"{name}|set"] = (lambda m=m: m.shade(prims, None, None, **m.params), len(f.v),
                                   len(prims.circles), "set")
    df = benchmark(jobs, repeats)
    df["method"], df["venue"] = zip(*(s.split("|") for s in df.method))
    return df


def ratio(df: pd.DataFrame, slow: str, fast: str, venue: str = "kernel", per: str = "call") -> tuple[float, float]:
    """(median of per-round time ratios slow/fast, IQR of those ratios); ``per='pixel'``
    divides each by its pixels written first."""
    a = df[(df.method == slow) & (df.venue == venue)].iloc[0]
    b = df[(df.method == fast) & (df.venue == venue)].iloc[0]
    r = np.array(a.runs) / np.array(b.runs)
    if per == "pixel":
        r = r * b.pixels / a.pixels
    return float(np.median(r)), float(np.percentile(r, 75) - np.percentile(r, 25))
