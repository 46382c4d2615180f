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
the branch, not the function; those inputs are cheap for every function alike. Each
measurement is a call of ``reps`` passes sized to about 2.5 ms in each timing process, all
(function, dtype, venue) triples timed by the measurement engine
(:mod:`evaluation.timing.engine`: the report's timing processes, each round a new random
order) until the Schlick / B7 ratios are known to +-2 % or the budget is spent; reported per
value: the engine's per-job figure (the geometric mean over the processes of each process's
median ns, Student-t interval over the processes), and ratios by the engine's estimator
(:func:`ratio`).

The render venue is the runner's shading-pass timing of ``phong-bX`` methods (see
:mod:`evaluation.runner.frames`).
"""
from __future__ import annotations

import functools
import re

import numpy as np
import pandas as pd

from shadebench.core.corpus import tagged
from shadebench.evaluation.stored import stored
from shadebench.evaluation.timing.engine import job_estimate, look_level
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


KERNEL_ROUNDS = 7              # kept for the stored benchmark's key; the engine sets the rounds
KERNEL_PROCESSES = (3, 8)      # kept for the stored benchmark's key; the engine sets the processes
KERNEL_CALL_S = 0.0025         # seconds per timed call: the engine pools many rounds
KERNEL_PRECISION = 0.02        # target half-width of the Schlick / B7 ratios over the processes


def _kernel_jobs(specs, dtypes):
    jobs = []
    for dtype in dtypes:
        for spec in specs:
            for venue in ("throughput", "latency"):
                jobs.append((spec, dtype, venue))
        jobs.append(("b0", dtype, "copy"))
    return jobs


def kernel_jobs(specs: tuple, dtypes: tuple) -> dict:
    """The kernel venue's builder (run in each timing process): one job per (function, dtype,
    venue), a call of ``reps`` passes over the :data:`SIZE` inputs, ``reps`` calibrated to
    about :data:`KERNEL_CALL_S` in that process; a job's ``units`` make the engine report ns per value."""
    from shadebench.evaluation.benchmarks.venue import calibrate_reps
    jobs = {}
    for j in _kernel_jobs(specs, dtypes):
        r = _runner(*j)
        reps = calibrate_reps(r, KERNEL_CALL_S)
        job = functools.partial(r, reps)
        job.units = reps * SIZE * 1e-9  # seconds -> ns per value
        jobs[j] = job
    return jobs


@functools.lru_cache(maxsize=8)
@stored("kernel-benchmark")
def kernel_benchmark(specs: tuple = tuple(FUNCTIONS), dtypes: tuple = ("float64", "float32"),
                     repeats: int = KERNEL_ROUNDS, processes: tuple = KERNEL_PROCESSES,
                     thresholds: tuple = ()) -> pd.DataFrame:
    """Rows: function, dtype, venue, ns (per value: the geometric mean over the processes of
    each process's median), ns_low / ns_high (its 95 % interval over the processes), simd_ops,
    and ``runs`` (per process, the per-round ns list, for ratio intervals). Timed by the
    measurement engine (:func:`evaluation.benchmarks.venue.venue_runs`: the report's timing
    processes, rounds in random order) until the Schlick / B7 ratios are known to +-2 % or
    the budget is spent (``repeats`` and ``processes`` are kept for the cache key; the engine
    sets both)."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import Figure
    # ``thresholds``: (slow job, fast job, T) of the ratios verdicts read: timing stops when
    # they are decided; without, the Schlick / B7 ratios are timed to the venue's precision
    pairs = [] if thresholds else [(("b1", d, v), ("b7", d, v)) for d in dtypes
                                   for v in ("throughput", "latency") if "b1" in specs and "b7" in specs]
    figures = tuple(Figure(f"{a} / {b}", ((a, b),), "sum", float(t)) for a, b, t in thresholds)
    runs, res = venue_runs("kernel", "shadebench.evaluation.benchmarks.specular_speed:kernel_jobs",
                           (tuple(specs), tuple(dtypes)), pairs, KERNEL_PRECISION, scaled_budget_s(20.0),
                           figures=figures)
    converged = res.stopped == "decided"
    rows = []
    for (spec, dtype, venue) in _kernel_jobs(specs, dtypes):
        per_process = [r["times"][(spec, dtype, venue)] for r in runs]
        med, lo, hi = job_estimate(per_process, look_level()).as_tuple()
        rows.append({"function": "copy" if venue == "copy" else spec, "dtype": dtype,
                     "venue": venue, "ns": med, "ns_low": lo, "ns_high": hi,
                     "simd_ops": packed_ops(spec, dtype) if venue != "latency" else None,
                     "runs": per_process, "timing_noise": _worst([r["noise"] for r in runs])})
    df = pd.DataFrame(rows)
    df.attrs.update(processes=len(runs), rounds=len(runs[0]["times"][next(iter(runs[0]["times"]))]),
                    converged=bool(converged), timing=res.describe(), seed=res.seed)
    return df


def ratio(df: pd.DataFrame, slow: str, fast: str, dtype: str, venue: str) -> tuple[float, float, float]:
    """``t(slow) / t(fast)`` of the kernel benchmark with its interval: the engine's estimator
    (:func:`evaluation.timing.engine.estimate`) over the processes' rounds."""
    from shadebench.evaluation.timing.engine import estimate, look_level
    a = df[(df.function == slow) & (df.dtype == dtype) & (df.venue == venue)].runs.iloc[0]
    b = df[(df.function == fast) & (df.dtype == dtype) & (df.venue == venue)].runs.iloc[0]
    return estimate(list(zip(a, b)), look_level()).as_tuple()


RENDER_SCENES = tagged("chapter-2 speed")  # the render venue's scenes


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
    each dtype, a scene's fresh methods timed with ``phong`` in one engine run (the runner's
    timing, :mod:`evaluation.runner.frame_timing`; results cached by the runner)."""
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


NORMALS_ROUNDS = 15         # kept for the stored benchmark's key; the engine sets the rounds
NORMALS_PROCESSES = (5, 10)  # kept for the stored benchmark's key; the engine sets the processes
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


def normals_jobs(scenes: tuple, quick: bool, v2_tolerance: float = V2_TOLERANCE) -> dict:
    """The normals venue's builder (run in each timing process): the jobs of
    :func:`_normals_jobs`."""
    return _normals_jobs(tuple(scenes), quick, v2_tolerance)[0]


def normals_counts(scenes: tuple, quick: bool) -> tuple[dict, dict, dict]:
    """Per scene: its non-empty spans, its normals ``sum(m + 1)`` and the vectors V1's
    dichotomy computes (``sum(2^ceil(log2 m) + 1)``)."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    spans, normals, v1_vectors = {}, {}, {}
    for scene in scenes:
        ms = span_end_normals(prepare(get_scene(scene, quick)))[2]
        big = 2 ** np.ceil(np.log2(np.maximum(ms, 1))).astype(np.int64)
        spans[scene], normals[scene], v1_vectors[scene] = len(ms), int((ms + 1).sum()), int((big + 1).sum())
    return spans, normals, v1_vectors


def _worst(noise) -> float:
    """The largest calibration noise of the processes (NaN only if none measured one)."""
    finite = [x for x in noise if x == x]
    return max(finite) if finite else float("nan")


@functools.lru_cache(maxsize=4)
@stored("normals-benchmark")
def normals_benchmark(scenes: tuple = NORMALS_SCENES, quick: bool = False, rounds: int = NORMALS_ROUNDS,
                      processes: tuple = NORMALS_PROCESSES, v2_tolerance: float = V2_TOLERANCE,
                      figures: tuple = ()) -> pd.DataFrame:
    """ns per normal of each strategy over the real spans of each scene of ``scenes`` (a
    tuple; normals only, no shading: the thesis's "vector computation" venue): float64 on
    every scene, float32 on the first one only; V2 (label ``"V2"``) at ``v2_tolerance``.

    What is timed: one call ``bench_spans`` of the compiled span loop computing the normals
    of every non-empty span of the scene (:func:`_normals_jobs`); a row's ``ns`` is
    ``seconds per call / normals * 1e9`` with ``normals = sum over spans of (m + 1)``
    (``attrs["normals"][scene]``). The measurement engine
    (:func:`evaluation.benchmarks.venue.venue_runs`: the report's timing processes, one at a
    time, every round a new random order of the jobs) times every (strategy, dtype, scene)
    job until every ratio ``time(V0) / time(method)`` of the same dtype and scene (the
    engine's estimator over the processes) is known to +-3 % or, with ``figures``, until those
    are decided, or the budget is spent (``attrs["converged"]``: it stopped decided; one
    process is not enough: its layout and code placement move the ratios by more than the
    rounds' spread). ``rounds`` and ``processes`` are kept for the cache key; the engine
    sets both.

    Rows: one per (method, dtype, scene), first scene first; columns ``method``, ``dtype``,
    ``scene``, ``ns`` (the engine's per-job figure: geometric mean over the processes of each
    process's median), ``ns_low`` / ``ns_high`` (its 95 % Student-t interval over the
    processes), ``runs`` (per process, that job's ns per normal per round: ``runs[p]``),
    ``runs_s`` (per process, the same rounds as raw seconds per call, to sum times over
    scenes) and ``timing_noise``. ``attrs``: ``spans``, ``normals``, ``v1_vectors`` (dicts
    keyed by scene), ``scenes``, ``v2_tolerance``, ``processes``, ``rounds``, ``converged``,
    ``failures``. ``figures``: the claims' aggregates (:class:`evaluation.timing.engine.Figure`
    over the jobs ``(label, dtype, scene)``), timed until decided."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    scenes = tuple(scenes)
    keys = [(label, dtype, scene) for label, _, _, dtype, scene in _normals_keys(scenes, v2_tolerance)]
    # with the figures the verdicts read, timing stops when they are decided; without, every
    # ratio against V0 is timed to the venue's precision
    pairs = [] if figures else [(("V0", d, sc), (label, d, sc)) for label, d, sc in keys if label != "V0"]
    spans, normals, v1_vectors = normals_counts(scenes, quick)
    runs, res = venue_runs("normals", "shadebench.evaluation.benchmarks.specular_speed:normals_jobs",
                           (scenes, bool(quick), float(v2_tolerance)), pairs, NORMALS_PRECISION,
                           scaled_budget_s(20.0), figures=tuple(figures))
    converged = res.stopped == "decided"
    rows = []
    for key in keys:
        label, dtype, scene = key
        if key not in runs[0]["times"]:
            continue
        per_process_s = [list(r["times"][key]) for r in runs]
        per_process = [list(np.array(t) / normals[scene] * 1e9) for t in per_process_s]
        med, lo, hi = job_estimate(per_process, look_level()).as_tuple()
        rows.append({"method": label, "dtype": dtype, "scene": scene, "ns": med, "ns_low": lo,
                     "ns_high": hi, "runs": per_process, "runs_s": per_process_s,
                     "timing_noise": _worst([r["noise"] for r in runs])})
    df = pd.DataFrame(rows)
    df.attrs.update(spans=spans, normals=normals, v1_vectors=v1_vectors,
                    scenes=scenes, v2_tolerance=float(v2_tolerance),
                    processes=len(runs), rounds=len(rows[0]["runs_s"][0]) if rows else 0,
                    converged=bool(converged), timing=res.describe(), seed=res.seed,
                    failures=sorted(f"{k}: {v}" for k, v in res.failures.items()))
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
