"""Speed of the specular functions in several venues (a ratio depends on how it is measured).

Kernel venues (:mod:`renderer.shading.specular_loops`, compiled per function and dtype):

- ``throughput``: ``out[i] = f(x[i])`` over an in-cache array (4 096 values, 32/64 KiB for
  in + out), no loop-carried dependency, SIMD where LLVM can vectorise ``f`` (checked in
  the assembly: packed arithmetic on xmm/ymm/zmm registers); ``copy`` is its memory floor;
- ``latency``: the dependent chain ``a = f(x[i] + eps a)``, as a scalar shader runs.

Inputs ``x = cos gamma`` with ``gamma`` uniform over the epicentre ``cos^n gamma >= 1/2``
(``n = 30``: ``gamma <= 12.4 deg``), shuffled: there every function computes its main
branch. Where a function returns a constant 0 through a branch (B2, B3, B7 past their roots)
the CPU's branch prediction breaks the dependency chain, and the "latency" would then time
the branch, not the function; those inputs are cheap for every function alike. Each measurement is a call of ``reps`` passes sized to
about 10 ms, repeated ``repeats`` times with all (function, dtype, venue) triples
interleaved in rotated rounds (:mod:`evaluation.timing`), in at least 3 fresh processes one
after another (until the Schlick / B7 ratios are known to +-2 %, at most 8 or a minute);
reported per value: the median ns of the pooled rounds with its 95 % interval, and ratios of
medians with their intervals by the two-level bootstrap (processes, then rounds).

The render venue is the runner's shading-pass timing of ``phong-bX`` methods (see
:mod:`evaluation.runner.frames`).
"""
from __future__ import annotations

import functools
import re
import time

import numpy as np
import pandas as pd

from shadebench.evaluation.stored import stored
from shadebench.evaluation.timing import (calibration_job, interleaved,
                                         pooled_interval, pooled_ratio)
from shadebench.renderer.shading.kernels import DTYPES, specular_loops
from shadebench.renderer.shading.specular import FUNCTIONS
from shadebench.renderer.shading import normals as N
from shadebench.evaluation.runner.frames import scaled_budget_s

SIZE = 4096
N_EXPONENT = 30.0
_PACKED = re.compile(r"\bv?(add|sub|mul|div|max|min|sqrt|fmadd\w*|fmsub\w*|fnmadd\w*|cmp\w*|blendv)p[sd]\b"
                     r"[^\n]*%[xyz]mm")


def inputs(dtype: str, size: int = SIZE, seed: int = 1, n: float = N_EXPONENT) -> np.ndarray:
    """``size`` values of ``cos(gamma)`` over the epicentre at exponent ``n`` (gamma uniform on
    [0, arccos(0.5^(1/n))], shuffled), in ``dtype``: the kernel benchmark's inputs."""
    top = np.arccos(0.5 ** (1 / n))
    g = np.random.default_rng(seed).permutation(np.linspace(0, top, size))
    return np.cos(g).astype(DTYPES[dtype])


def packed_ops(spec: str, dtype: str) -> int:
    """Packed (SIMD) arithmetic instructions in the throughput loop's assembly."""
    import numba
    mod = specular_loops(spec, dtype)
    fresh = numba.njit(error_model="numpy")(mod.throughput.py_func)  # cached code cannot be inspected
    f = DTYPES[dtype]
    fresh(np.zeros(8, f), FUNCTIONS[spec].setup(N_EXPONENT).astype(f), np.zeros(8, f), 1)
    asm = "\n".join(fresh.inspect_asm().values())
    return len(_PACKED.findall(asm))


def _runner(spec, dtype, venue):
    mod = specular_loops(spec, dtype)
    f = DTYPES[dtype]
    xs = inputs(dtype)
    c = FUNCTIONS[spec].setup(N_EXPONENT).astype(f)
    out = np.empty_like(xs)
    eps = f(1e-30)
    if venue == "throughput":
        return lambda reps: mod.throughput(xs, c, out, reps)
    if venue == "copy":
        return lambda reps: mod.copy(xs, c, out, reps)
    return lambda reps: mod.latency(xs, c, eps, reps)


def _calibrate(run, target_s: float = 0.01) -> int:
    run(1)
    reps = 4
    while True:
        t0 = time.perf_counter()
        run(reps)
        dt = time.perf_counter() - t0
        if dt > target_s / 4 or reps > 1 << 22:
            return max(1, int(reps * target_s / dt))
        reps *= 4


KERNEL_ROUNDS = 7              # interleaved rounds of every job in one process
KERNEL_PROCESSES = (3, 8)      # fresh processes: at least, at most
KERNEL_PRECISION = 0.02        # target half-width of the Schlick / B7 ratios over the processes


def _kernel_jobs(specs, dtypes):
    jobs = []
    for dtype in dtypes:
        for spec in specs:
            for venue in ("throughput", "latency"):
                jobs.append((spec, dtype, venue))
        jobs.append(("b0", dtype, "copy"))
    return jobs


def kernel_rounds(specs: tuple, dtypes: tuple, rounds: int) -> dict:
    """One process's run of the kernel benchmark: ``rounds`` interleaved rounds of every
    (function, dtype, venue) job, each a call of ``reps`` passes calibrated to about 10 ms in
    this process, as ns per value; the calibration job's noise; the wall seconds of the job
    calls (for the parent's stage table)."""
    from shadebench.evaluation import timing
    t0, w0 = timing.timed_seconds(), timing.warmup_seconds()
    jobs = _kernel_jobs(specs, dtypes)
    runners = {j: _runner(*j) for j in jobs}
    reps = {j: _calibrate(r) for j, r in runners.items()}
    t = interleaved({j: (lambda r=runners[j], n=reps[j]: r(n)) for j in jobs}, (),
                    min_rounds=rounds, max_rounds=rounds, precision=0.0, budget_s=float("inf"),
                    warmup=0, calibration=calibration_job())
    ns = {j: list(np.array(t.times[j]) / (reps[j] * SIZE) * 1e9) for j in jobs}
    return {"times": ns, "noise": t.noise, "timed_s": timing.timed_seconds() - t0,
            "warmup_s": timing.warmup_seconds() - w0}


def _pooled_runs(fn, args, pairs, processes, precision: float, budget_s: float):
    """Runs of ``fn(*args)`` (a dict with per-job round lists in ``times``), each in a fresh
    process, one after another: at least ``processes[0]``, then until every ratio of
    ``pairs`` pooled over the processes (:func:`evaluation.timing.pooled_ratio`: processes,
    then rounds, resampled) is known to +-``precision``, at most ``processes[1]`` or until
    ``budget_s`` has passed. Returns (runs, converged)."""
    from shadebench.evaluation import timing
    from shadebench.evaluation.timing import pooled_ratio
    lo_p, hi_p = processes
    start = time.perf_counter()
    runs, converged = [], False
    while len(runs) < hi_p:
        run = _in_fresh_process(fn, *args)
        timing.add_worker_seconds(run.pop("timed_s"), run.pop("warmup_s"))
        runs.append(run)
        if len(runs) < 2:
            continue
        widths = []
        for a, b in pairs:
            m, lo, hi = pooled_ratio([(r["times"][a], r["times"][b]) for r in runs])
            widths.append((hi - lo) / 2 / m if m == m and m else float("inf"))
        converged = max(widths, default=0.0) <= precision  # no pairs: nothing to converge
        if (len(runs) >= lo_p and converged) or time.perf_counter() - start > budget_s:
            break
    return runs, converged


@functools.lru_cache(maxsize=8)
@stored("kernel-benchmark")
def kernel_benchmark(specs: tuple = tuple(FUNCTIONS), dtypes: tuple = ("float64", "float32"),
                     repeats: int = KERNEL_ROUNDS, processes: tuple = KERNEL_PROCESSES) -> pd.DataFrame:
    """Rows: function, dtype, venue, ns (median per value), ns_low / ns_high (its 95 %
    interval), simd_ops, and ``runs`` (per process, the per-round ns list, for ratio
    intervals). ``repeats`` rounds in each of ``processes`` fresh processes
    (:func:`_pooled_runs`, until the Schlick / B7 ratios are known to +-2 % or a minute has
    passed): one process is not enough, two single-process runs of the same code gave
    Schlick / B7 throughput 1.47 (1.44-1.48) and 1.23 (1.20-1.25)."""
    pairs = [(("b1", d, v), ("b7", d, v)) for d in dtypes for v in ("throughput", "latency")
             if "b1" in specs and "b7" in specs]
    runs, converged = _pooled_runs(kernel_rounds, (tuple(specs), tuple(dtypes), int(repeats)),
                                   pairs, processes, KERNEL_PRECISION, scaled_budget_s(60.0))
    rows = []
    for (spec, dtype, venue) in _kernel_jobs(specs, dtypes):
        per_process = [r["times"][(spec, dtype, venue)] for r in runs]
        med, lo, hi = pooled_interval(per_process)
        rows.append({"function": "copy" if venue == "copy" else spec, "dtype": dtype,
                     "venue": venue, "ns": med, "ns_low": lo, "ns_high": hi,
                     "simd_ops": packed_ops(spec, dtype) if venue != "latency" else None,
                     "runs": per_process, "timing_noise": _worst([r["noise"] for r in runs])})
    df = pd.DataFrame(rows)
    df.attrs.update(processes=len(runs), rounds=int(repeats), converged=bool(converged))
    return df


def ratio(df: pd.DataFrame, slow: str, fast: str, dtype: str, venue: str) -> tuple[float, float, float]:
    """(median(slow) / median(fast), 2.5 %, 97.5 %) of the kernel benchmark's rounds pooled
    over its processes (:func:`shadebench.evaluation.timing.pooled_ratio`)."""
    a = df[(df.function == slow) & (df.dtype == dtype) & (df.venue == venue)].runs.iloc[0]
    b = df[(df.function == fast) & (df.dtype == dtype) & (df.venue == venue)].runs.iloc[0]
    return pooled_ratio(list(zip(a, b)))


RENDER_SCENES = ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high")


def render_methods(dtypes: tuple = ("float64", "float32")) -> list:
    """The render venue's methods: ``phong`` and every ``phong-bX``, in each dtype (the
    float32 ones are variants the report's kernel stage compiles with the registered ones)."""
    from shadebench.renderer.registry import get_method
    names = ["phong"] + [f"phong-{k}" for k in FUNCTIONS if k != "b0"]
    return [get_method(n).with_params(dtype=d) for d in dtypes for n in names]


@functools.lru_cache(maxsize=4)
@stored("render-benchmark")
def render_benchmark(quick: bool = False, dtypes: tuple = ("float64", "float32")):
    """Shading-pass time and NMSE of phong (B0) and phong-bX on the chapter-2 scenes, for
    each dtype, interleaved per scene (results cached by the runner)."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import default_repeats, score
    recs = score(render_methods(dtypes), [get_scene(s, quick) for s in RENDER_SCENES],
                 repeats=default_repeats(quick), log=lambda *_: None)
    df = pd.DataFrame(recs)
    df["function"] = df.method_name.str.replace("phong-", "").replace({"phong": "b0"})
    df["dtype"] = df.params.map(lambda p: p.get("dtype", "float64"))
    return df


V2_TOLERANCE = 1e-3  # V2's default tolerance on the unit-length deviation (the registered v2-adaptive's)
V2 = "V2"  # V2's label in the normals venue, whatever its tolerance (``attrs["v2_tolerance"]``)


def normal_variants(v2_tolerance: float = V2_TOLERANCE) -> tuple:
    """(label, strategy, parameter) of every strategy the normals venue times; V2's parameter
    is ``v2_tolerance``."""
    return (("V0", "v0", 0.0), ("V1 quadratic fit", "v1", N.V1_CHEBYSHEV_QUADRATIC),
            ("V1 linear fit", "v1", N.V1_CHEBYSHEV_LINEAR), (V2, "v2", float(v2_tolerance)),
            ("V3 direct", "v3", N.V3_DIRECT), ("V3 forward diff.", "v3", N.V3_FORWARD_DIFFERENCES),
            ("V4 exact", "v4", N.V4_EXACT), ("V4 recurrence", "v4", N.V4_RECURRENCE),
            ("V4 cos approx", "v4", N.V4_COS_APPROX), ("V5 finite diff.", "v5", 0.0),
            ("S3 symmetric", "s3", N.S3_EXACT), ("S3 Chebyshev", "s3", N.S3_CHEBYSHEV))


NORMAL_VARIANTS = normal_variants()  # at the default V2 tolerance


FLOOR = "floor (store only)"  # the normals venue's floor: the span walk and the stores


def span_end_normals(prep):
    """(nl, nr, m) of every non-empty span of a prepared scene, perspective-correct ends."""
    r = prep.raster
    tri = np.repeat(np.arange(len(r.positions)), np.diff(r.span_start))
    ok = r.span_x1 >= r.span_x0
    tri, y, x0, x1 = tri[ok], r.span_y[ok] + 0.5, r.span_x0[ok] + 0.5, r.span_x1[ok] + 0.5

    def normal(x):
        lam = r.planes[tri, :, 0] * x[:, None] + r.planes[tri, :, 1] * y[:, None] + r.planes[tri, :, 2]
        lam = lam * r.inv_w[tri]
        n = np.einsum("ki,kij->kj", lam, r.normals[tri])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    return normal(x0), normal(x1), (r.span_x1[ok] - r.span_x0[ok]).astype(np.int64)


NORMALS_ROUNDS = 15         # interleaved rounds of every job in one process
NORMALS_PROCESSES = (5, 10)  # fresh processes: at least, at most
NORMALS_PRECISION = 0.03     # target half-width of every ratio's interval over the processes
NORMALS_SCENES = ("sphere-med", "bumpy", "torus")  # the corpus's medium-detail objects


def _normals_keys(scenes: tuple, v2_tolerance: float = V2_TOLERANCE) -> list:
    """The normals venue's jobs, as (label, strategy, parameter, dtype, scene), in the
    order they are timed and reported: for each scene, float64, then (first scene only)
    float32; in each, every strategy of :func:`normal_variants`, then the floor."""
    keys = []
    for i, scene in enumerate(scenes):
        for dtype in ("float64", "float32") if i == 0 else ("float64",):
            for label, s, p in normal_variants(v2_tolerance) + ((FLOOR, None, 0.0),):
                keys.append((label, s, p, dtype, scene))
    return keys


def _normals_jobs(scenes: tuple, quick: bool, v2_tolerance: float = V2_TOLERANCE):
    """(jobs, spans, normals, v1_vectors): one job per (strategy label, dtype, scene)
    (:func:`_normals_keys`: float64 on every scene of ``scenes``, float32 on the first only),
    each a call ``bench_spans(kind, nl, nr, m, p, buf, out)`` of the compiled span loop over
    every non-empty span of that scene (a :class:`functools.partial`: ``job.args[4]`` is
    the strategy's parameter in the job's dtype, V2's is ``v2_tolerance``); per scene, its
    span count, its normal count ``sum(m + 1)`` and the vectors V1's dichotomy computes
    (``sum(2^ceil(log2 m) + 1)``, its power-of-two grid)."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.renderer.shading.kernels import normals_module
    from shadebench.renderer.shading.normals import STRATEGIES
    if isinstance(scenes, str):
        scenes = (scenes,)
    ends = {scene: span_end_normals(prepare(get_scene(scene, quick))) for scene in scenes}
    arrays = {}  # (dtype, scene) -> the end normals and buffers in that dtype
    jobs = {}
    for label, s, p, dtype, scene in _normals_keys(tuple(scenes), v2_tolerance):
        f = DTYPES[dtype]
        if (dtype, scene) not in arrays:
            nl, nr, ms = ends[scene]
            arrays[dtype, scene] = (nl.astype(f), nr.astype(f), ms,
                                    np.zeros((2 * int(ms.max()) + 8, 3), f),
                                    np.zeros((int(ms.max()) + 2, 3), f))
        a, b, ms, buf, out = arrays[dtype, scene]
        kind = N.FLOOR_KIND if s is None else STRATEGIES.index(s)
        jobs[(label, dtype, scene)] = functools.partial(normals_module(dtype).bench_spans,
                                                        kind, a, b, ms, f(p), buf, out)
    spans, normals, v1_vectors = {}, {}, {}
    for scene, (_, _, ms) in ends.items():
        # V1's dichotomy fills a power-of-two grid over each span: its computed vectors
        big = 2 ** np.ceil(np.log2(np.maximum(ms, 1))).astype(np.int64)
        spans[scene], normals[scene], v1_vectors[scene] = len(ms), int((ms + 1).sum()), int((big + 1).sum())
    return jobs, spans, normals, v1_vectors


def normals_rounds(scenes: tuple, quick: bool, rounds: int, v2_tolerance: float = V2_TOLERANCE) -> dict:
    """One process's run of the normals benchmark: ``rounds`` interleaved rounds of every
    job of :func:`_normals_jobs` (after one warm-up call each), their times (seconds per
    call), the calibration job's noise, the per-scene span counts and the wall seconds of the
    job calls (for the parent's stage table)."""
    from shadebench.evaluation import timing
    t0, w0 = timing.timed_seconds(), timing.warmup_seconds()
    jobs, spans, normals, v1_vectors = _normals_jobs(scenes, quick, v2_tolerance)
    t = interleaved(jobs, (), min_rounds=rounds, max_rounds=rounds, precision=0.0, budget_s=float("inf"),
                    warmup=1, calibration=calibration_job())
    failed = {f"{k[0]} ({k[1]}, {k[2]})": repr(e) for k, e in t.failures.items()}
    return {"times": {k: list(v) for k, v in t.times.items()}, "noise": t.noise, "failures": failed,
            "spans": spans, "normals": normals, "v1_vectors": v1_vectors,
            "timed_s": timing.timed_seconds() - t0, "warmup_s": timing.warmup_seconds() - w0}


_CHILD = """import pickle, sys, importlib
with open(sys.argv[1], "rb") as f:
    module, name, args = pickle.load(f)
result = getattr(importlib.import_module(module), name)(*args)
with open(sys.argv[2], "wb") as f:
    pickle.dump(result, f)
"""


def _in_fresh_process(fn, *args):
    """``fn(*args)`` in a new Python interpreter (its own memory layout and code placement)
    that exits afterwards. A plain subprocess, not ``multiprocessing``: the caller's own
    script is not imported again, so it needs no ``if __name__ == "__main__"`` guard."""
    import pickle
    import subprocess
    import sys
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory(prefix="shadebench-child-") as tmp:
        job, result = Path(tmp) / "job.pkl", Path(tmp) / "result.pkl"
        job.write_bytes(pickle.dumps((fn.__module__, fn.__name__, args)))
        proc = subprocess.run([sys.executable, "-c", _CHILD, str(job), str(result)],
                              capture_output=True, text=True)
        if proc.returncode != 0 or not result.exists():
            tail = "\n".join(proc.stderr.strip().splitlines()[-5:])
            raise RuntimeError(f"{fn.__module__}.{fn.__name__} in a fresh process exited with"
                               f" status {proc.returncode}: {tail}")
        return pickle.loads(result.read_bytes())


def _worst(noise) -> float:
    """The largest calibration noise of the processes (NaN only if none measured one)."""
    finite = [x for x in noise if x == x]
    return max(finite) if finite else float("nan")


@functools.lru_cache(maxsize=4)
@stored("normals-benchmark")
def normals_benchmark(scenes: tuple = NORMALS_SCENES, quick: bool = False, rounds: int = NORMALS_ROUNDS,
                      processes: tuple = NORMALS_PROCESSES, v2_tolerance: float = V2_TOLERANCE) -> pd.DataFrame:
    """ns per normal of each strategy over the real spans of each scene of ``scenes`` (a
    tuple; normals only, no shading: the thesis's "vector computation" venue): float64 on
    every scene, float32 on the first one only; V2 (label ``"V2"``) at ``v2_tolerance``.

    What is timed: one call ``bench_spans`` of the compiled span loop computing the normals
    of every non-empty span of the scene (:func:`_normals_jobs`); a row's ``ns`` is
    ``seconds per call / normals * 1e9`` with ``normals = sum over spans of (m + 1)``
    (``attrs["normals"][scene]``). Each fresh process (one after another, never two at
    once) times every (strategy, dtype, scene) job in ``rounds`` interleaved rounds;
    processes are added (at least ``processes[0]``, at most ``processes[1]``) until every
    ratio ``time(V0) / time(method)`` of the same dtype and scene, pooled over the processes
    (:func:`evaluation.timing.pooled_ratio`: processes, then rounds, resampled), is known to
    +-3 % (``attrs["converged"]``) or the budget is spent (one process is not enough: its
    layout and code placement move the ratios by more than the rounds' spread).

    Rows: one per (method, dtype, scene), first scene first; columns ``method``, ``dtype``,
    ``scene``, ``ns`` (median of the pooled rounds), ``ns_low`` / ``ns_high`` (its 95 %
    interval), ``runs`` (per process, that job's ns per normal per round: ``runs[p]``),
    ``runs_s`` (per process, the same rounds as raw seconds per call, to sum times over
    scenes) and ``timing_noise``. ``attrs``: ``spans``, ``normals``, ``v1_vectors`` (dicts
    keyed by scene), ``scenes``, ``v2_tolerance``, ``processes``, ``rounds``, ``converged``,
    ``failures``."""
    scenes = tuple(scenes)
    keys = [(label, dtype, scene) for label, _, _, dtype, scene in _normals_keys(scenes, v2_tolerance)]
    pairs = [(("V0", d, sc), (label, d, sc)) for label, d, sc in keys if label != "V0"]
    runs, converged = _pooled_runs(normals_rounds, (scenes, quick, rounds, float(v2_tolerance)), pairs,
                                   processes, NORMALS_PRECISION, scaled_budget_s(60.0))
    rows = []
    for key in runs[0]["times"]:
        label, dtype, scene = key
        per_process_s = [list(r["times"][key]) for r in runs]
        per_process = [list(np.array(t) / r["normals"][scene] * 1e9) for t, r in zip(per_process_s, runs)]
        med, lo, hi = pooled_interval(per_process)
        rows.append({"method": label, "dtype": dtype, "scene": scene, "ns": med, "ns_low": lo,
                     "ns_high": hi, "runs": per_process, "runs_s": per_process_s,
                     "timing_noise": _worst([r["noise"] for r in runs])})
    df = pd.DataFrame(rows)
    first = runs[0]
    df.attrs.update(spans=first["spans"], normals=first["normals"], v1_vectors=first["v1_vectors"],
                    scenes=scenes, v2_tolerance=float(v2_tolerance),
                    processes=len(runs), rounds=rounds, converged=bool(converged),
                    failures=sorted({f for r in runs for f in r["failures"]}))
    return df


_TRANSCENDENTAL = re.compile(r"call [^\n]*@(llvm\.(?:pow|log2?|exp2?|cos|sin)\.f\d+|acos\w*|asin\w*|atan\w*|pow\w*|log2\w*)\(")


def operation_counts(spec: str, dtype: str = "float64") -> dict:
    """Floating-point operations of one specular function as compiled (its LLVM IR, every
    branch counted once): the machine-independent half of the speed story."""
    import numba
    fn = FUNCTIONS[spec].scalar.py_func
    fresh = numba.njit(error_model="numpy")(fn)  # cached code cannot be inspected
    f = DTYPES[dtype]
    fresh(f(0.9), FUNCTIONS[spec].setup(N_EXPONENT).astype(f))
    ir = next(iter(fresh.inspect_llvm().values()))
    body = ir.split("define ", 2)[1]  # the function itself, not the Python wrapper
    count = lambda op: len(re.findall(rf"= {op} ", body))  # noqa: E731
    return {"mul": count("fmul"), "add/sub": count("fadd") + count("fsub"), "div": count("fdiv"),
            "compare": count("fcmp"), "select": count("select"),
            "transcendental calls": len(_TRANSCENDENTAL.findall(body))}
