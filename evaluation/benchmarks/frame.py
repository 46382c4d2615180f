"""A whole frame, shadebench against Mesa's llvmpipe, and the GLSL venue of the chapter-2 speed
claims, both timed by the measurement engine (:mod:`evaluation.timing.engine`, through
:func:`evaluation.benchmarks.venue.venue_runs`).

shadebench's frame is the raster pass (:func:`renderer.scene_arrays.prepare_raster`:
projection, near clipping, culling, spans, z-buffer) plus the shading pass of one method
(for ``phong`` at one thread the fused frame of :mod:`renderer.fused_frame`: after the spans,
z-buffer and shading band by band, the same image) into its frame buffer, kept from frame to
frame as a GPU keeps its render target (:class:`renderer.raster.frame_buffer.FrameBuffer`: the
pixels the previous frame covered and this one does not are cleared, not the whole 6 MB image,
and the visibility buffers are kept too, as llvmpipe keeps its depth buffer; the diagnostics
only the tests read, camera depth and the coverage count, are not computed); llvmpipe's is
clear + draw (GLSL vertex and fragment shaders of :mod:`renderer.glsl`, depth test, back faces
culled) + ``glFinish`` into a float32 RGBA framebuffer (its readback is not included:
shadebench's frame is already in host memory, llvmpipe's in its tiled render target).

llvmpipe runs two fragment shaders: the suite's generic one (lights and materials as
uniforms, a light loop, model branches) and the one specialised for the scene
(:func:`renderer.glsl.specialised_fragment_source`: lights, materials and the specular
function as constants, as an application or a driver's shader cache would compile it; the
same image bit for bit); the headline ratio is against the faster of the two.

**Frame timing** (:func:`frame_benchmark`). Each timing process builds the scene, its own GL
context and the frame buffers (:func:`frame_jobs`); every venue is one job of
``BLOCK - DISCARD`` frames, its time divided by that count (ms per frame), each timed call
preceded by ``DISCARD`` untimed frames of the same venue (the frames that pay for the traces
the previous job, another venue, left in the caches). The engine times the jobs in a new
random order every round, in several fresh processes, until every ratio
``t(shadebench) / t(llvmpipe)`` has its 95 % interval within +-3 % (:data:`FRAME_PRECISION`)
or the budget is spent. A venue's ms is the engine's per-job figure
(:func:`~evaluation.timing.engine.job_estimate`: the geometric mean over the processes of each
process's median, Student-t interval over the processes); a ratio is the engine's estimator
(:func:`~evaluation.timing.engine.estimate`: < 1, shadebench faster). First-call and readback
ms are one wall-clock call each in the calling process (compile or cache load; not speed
figures). Every venue renders one frame in the calling process, untimed, scored against the
Mitsuba reference (NMSE, coverage mismatch), so all venues are seen to render the same thing.

The result records the timing processes' environment variables that change timings
(:func:`evaluation.timing.speed_environment`) and warns when the allocator is tuned (glibc's
malloc tuned as dask's nanny sets ``MALLOC_TRIM_THRESHOLD_`` makes the raster pass's
per-frame arrays fresh mmaps, another frame time).

``threads``: Numba threads of shadebench's kernels (:func:`renderer.threads.set_render_threads`;
1 = the single-threaded kernels every thesis-claim timing uses) and ``LP_NUM_THREADS`` of
llvmpipe, which a process reads at its first GL context: at one thread the report's shared
single-threaded timing processes (or ``processes`` fresh ones), at more a pool of fresh
processes started with ``LP_NUM_THREADS`` and ``NUMBA_NUM_THREADS`` set, closed after use.

**GLSL venue** (:func:`glsl_specular_benchmark`): llvmpipe frame time (one thread) of every GLSL
specular function and the diffuse-only shader ``none`` on the chapter-2 scenes, one job per
(scene, function), all timed in the same rounds until each scene's ``t(b1) / t(b7)`` is known
to +-3 %; :func:`glsl_ratio` is the engine's estimator over the processes per scene and the
median over the scenes.
"""
from __future__ import annotations

import functools
import os
import platform
import weakref

from shadebench.evaluation.benchmarks.specular_speed import RENDER_SCENES
from shadebench.evaluation.metrics import score_image
from shadebench.evaluation.runner.frames import scaled_budget_s

BASELINE = "phong"  # shadebench's side of the frame comparison, in each of DTYPES
DTYPES = ("float64", "float32")
# frames per timed call + the untimed frames before it (a block). DISCARD frames at a block's
# start are where the other venues' traces in the caches wear off; the figure is the rest.
BLOCK, DISCARD = 16, 8
FRAME_PRECISION = 0.03     # target half-width of every ratio shadebench / llvmpipe, relative
FRAME_BUDGET_S = 10.0      # timed seconds of one frame comparison at the default budget
SCALING_PROCESSES = 3      # fresh processes of a thread-scaling pool (threads > 1)


def shadebench_frame(scene, method, threads: int = 1, buffer=None):
    """One frame: raster pass + shading pass into ``buffer``
    (:class:`renderer.raster.frame_buffer.FrameBuffer`, kept from frame to frame: only the
    pixels the last frame covered and this one does not are cleared) or, None, into a new
    zeroed image; on one thread into a buffer, a method with a fused whole frame
    (``MethodInfo.fused_frame``: ``phong``'s) runs that instead (the same image).
    Returns (image, raster)."""
    import numpy as np
    from shadebench.renderer.scene_arrays import prepare_raster
    fused = method.fused_frame if buffer is not None and threads == 1 else None
    if fused is not None:
        out, raster, _ = fused(scene, buffer, **method.params)
        return out, raster
    raster = prepare_raster(scene, threads=threads, target=buffer.target if buffer else None,
                            diagnostics=False)
    out = buffer.frame(raster) if buffer is not None else np.zeros((raster.height, raster.width, 3))
    method.shade(scene, raster, out, **method.params)
    return out, raster


def _shadebench_venues() -> list:
    """(label, method) of shadebench's venues: ``phong`` in float64 and float32."""
    from shadebench.renderer.registry import get_method
    ms = [get_method(BASELINE).with_params(dtype=dtype) for dtype in DTYPES]
    return [(f"shadebench {m.label}", m) for m in ms]


def _gl_venues(gl_specs) -> list:
    """(label, specular function, specialised) of llvmpipe's venues."""
    return [(f"llvmpipe glsl-{s}" + (" specialised" if sp else ""), s, sp)
            for s in gl_specs for sp in (False, True)]


def _scene(spec):
    from shadebench.core.geometry import scene_meshes
    from shadebench.renderer.scene_arrays import SceneArrays
    return SceneArrays.from_spec(spec, scene_meshes(spec))


def _released_when_dropped(gl):
    """Release ``gl``'s context once the renderer is garbage (its comparison dropped)."""
    weakref.finalize(gl, gl.ctx.release)
    return gl


def _current(gl) -> None:
    """Make ``gl``'s context the current one (a process may hold several)."""
    gl.ctx.__enter__()


def _shadebench_frames(scene, method, threads, buffer, n: int) -> None:
    for _ in range(n):
        shadebench_frame(scene, method, threads, buffer)


def _gl_frames(gl, specular, specialised, n: int) -> None:
    for _ in range(n):
        gl.draw(specular, specialised)  # clear + draw + ctx.finish()


def _gl_setup(gl, specular, specialised, n: int) -> None:
    _current(gl)
    _gl_frames(gl, specular, specialised, n)


def _block_job(run, setup):
    """A job of ``BLOCK - DISCARD`` frames (``units``: the engine reports seconds per frame),
    ``setup``: ``DISCARD`` frames, untimed, before each timed call."""
    job = functools.partial(run, BLOCK - DISCARD)
    job.units = BLOCK - DISCARD
    job.setup = functools.partial(setup, DISCARD)
    return job


def frame_jobs(spec, threads: int, gl_specs: tuple) -> dict:
    """The frame venue's builder (run in each timing process): the scene's arrays, a GL
    context (:class:`renderer.glsl.GLRenderer`, ``LP_NUM_THREADS = threads``) and a frame
    buffer per shadebench venue; one job per venue label (:func:`_block_job`)."""
    from shadebench.renderer.glsl import GLRenderer
    from shadebench.renderer.raster.frame_buffer import FrameBuffer
    from shadebench.renderer.threads import set_render_threads
    actual = set_render_threads(threads)
    if actual != threads:
        raise RuntimeError(f"the timing process runs {actual} Numba thread(s), not {threads}")
    scene = _scene(spec)
    gl = _released_when_dropped(GLRenderer(scene, threads=threads))
    jobs = {}
    for label, m in _shadebench_venues():
        run = functools.partial(_shadebench_frames, scene, m, threads, FrameBuffer())
        jobs[label] = _block_job(run, run)
    for label, s, sp in _gl_venues(gl_specs):
        gl.program(s, sp)  # compile the shader here, not in a timed call
        jobs[label] = _block_job(functools.partial(_gl_frames, gl, s, sp),
                                 functools.partial(_gl_setup, gl, s, sp))
    return jobs


def _pool_env(threads: int) -> dict:
    """The timing processes' extra environment: the thread counts above one."""
    return {} if threads == 1 else {"LP_NUM_THREADS": str(threads), "NUMBA_NUM_THREADS": str(threads)}


def _timing_pool(threads: int, processes: int | None):
    """(pool, owned): the report's shared single-threaded timing processes at one thread
    without ``processes``; else ``processes`` fresh ones (at more threads
    :data:`SCALING_PROCESSES` by default) with :func:`_pool_env`, which the caller closes."""
    from shadebench.evaluation.timing.pool import TimingPool, shared_pool
    if threads == 1 and processes is None:
        return shared_pool(), False
    return TimingPool(processes or SCALING_PROCESSES, _pool_env(threads)), True


def _score_in_this_process(scene, ref, threads, gl_specs, log) -> tuple[dict, dict]:
    """(per venue label: the first call's ms, compile or cache load, and the score of a frame
    into the venue's kept buffer, rendered here, untimed; the GL context's facts and
    llvmpipe's readback ms)."""
    from shadebench.evaluation.timing import Stopwatch
    from shadebench.renderer.glsl import GLRenderer
    from shadebench.renderer.raster.frame_buffer import FrameBuffer
    from shadebench.renderer.threads import set_render_threads
    import numpy as np
    gl = GLRenderer(scene, threads=threads)
    actual = set_render_threads(threads)
    if actual != threads:
        log(f"[bench] the images are rendered here on {actual} thread(s), not {threads} (Numba's"
            f" pool; the same image at every count); the timing processes run {threads}")
    out, readback = {}, []
    try:
        for label, m in _shadebench_venues():
            buffer = FrameBuffer()
            watch = Stopwatch()
            shadebench_frame(scene, m, threads, buffer)
            first = watch.ms()
            img, raster = shadebench_frame(scene, m, threads, buffer)
            sc = score_image(img, ref.rgb, ref.alpha, raster.ids)
            out[label] = {"first_call_ms": first, "triangles_rastered": int(len(raster.positions)), **sc}
        for label, s, sp in _gl_venues(gl_specs):
            _current(gl)
            watch = Stopwatch()
            gl.draw(s, sp)
            first = watch.ms()
            gl.draw(s, sp)
            watch = Stopwatch()
            img, alpha = gl.read()
            readback.append(watch.ms())
            sc = score_image(img, ref.rgb, ref.alpha, np.where(alpha > 0.5, 0, -1))
            out[label] = {"first_call_ms": first, **sc}
        info = {"gl_renderer": gl.renderer_name, "gl_vertices": gl.vertices, "gl_indices": gl.indices,
                "llvmpipe_readback_ms": float(np.median(readback))}
    finally:
        set_render_threads(1)
        gl.release()
    return out, info


def frame_benchmark(scene_name: str = "sphere-med", *, threads: int = 1, processes: int | None = None,
                    quick: bool = False, gl_specs: tuple = ("b0",), log=print) -> dict:
    """Frame times of shadebench (``phong``, float64 and float32) and llvmpipe (the generic and
    the specialised shader of each specular function of ``gl_specs``) on one scene, timed by
    the engine (see the module docstring) in ``processes`` timing processes (None: the
    report's shared ones at one thread, :data:`SCALING_PROCESSES` fresh ones at more); every
    image scored. Raises :class:`renderer.glsl.GLUnavailable` without moderngl / EGL and
    RuntimeError when a venue cannot run in the timing processes."""
    from shadebench.core.corpus import get_scene
    from shadebench.references.render import render_reference
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing import speed_environment, tuned_allocator
    from shadebench.evaluation.timing.engine import job_estimate, look_level
    from shadebench.evaluation.timing.pool import SINGLE_THREAD
    if processes is not None and processes < 1:
        raise ValueError(f"processes must be >= 1, got {processes}")
    gl_specs = tuple(gl_specs)
    spec = get_scene(scene_name, quick)
    scene = _scene(spec)
    ref = render_reference(spec, log=log)
    scored, info = _score_in_this_process(scene, ref, threads, gl_specs, log)
    ours = [label for label, _ in _shadebench_venues()]
    gls = [label for label, _, _ in _gl_venues(gl_specs)]
    env = speed_environment({**os.environ, **SINGLE_THREAD, **_pool_env(threads)})  # as the pool starts them
    tuned = tuned_allocator(env)
    if tuned:
        log(f"[bench] warning: the allocator is tuned ({', '.join(f'{k}={v}' for k, v in tuned.items())});"
            " shadebench's frame allocates its per-frame arrays with malloc, so its times are not"
            " those of the default environment")
    pool, owned = _timing_pool(threads, processes)
    log(f"[bench] frame {spec.name}: {threads} thread(s), {pool.size} timing processes")
    try:
        runs, res = venue_runs(f"frame {spec.name} {spec.hash[:8]} threads={threads}",
                               "shadebench.evaluation.benchmarks.frame:frame_jobs",
                               (spec, int(threads), gl_specs), [(sb, g) for sb in ours for g in gls],
                               FRAME_PRECISION, scaled_budget_s(FRAME_BUDGET_S), pool=pool)
    finally:
        if owned:
            pool.close()
    if res.failures:
        raise RuntimeError("the timing processes could not run "
                           + "; ".join(f"{k}: {v}" for k, v in res.failures.items()))
    level = look_level()
    rows, est = [], {}
    for label in ours + gls:
        ms = [[1e3 * x for x in r["times"][label]] for r in runs]
        t = est[label] = job_estimate(ms, level)
        rows.append({"venue": label.split()[0], "label": label, "threads": int(threads),
                     "median_ms": t.value, "low_ms": t.low, "high_ms": t.high, "times_ms": ms,
                     **scored[label]})
    ratios = {sb: {g: dict(zip(("ratio", "low", "high"), res.estimate(sb, g).as_tuple())) for g in gls}
              for sb in ours}
    head = "shadebench phong"
    fastest = min((g for g in gls if g.startswith(f"llvmpipe glsl-{gl_specs[0]}")),
                  key=lambda g: est[g].value)
    return {"scene": spec.name, "resolution": list(spec.resolution), "threads": int(threads),
            "shadebench_threads": int(threads), "block": BLOCK, "discard": DISCARD,
            "host": platform.node(), **info, "triangles": int(len(scene.positions)),
            "rows": rows, "ratios": ratios, "reference": ref.path.name,
            "headline": {"shadebench": head, "vs": fastest, **ratios[head][fastest],
                         "why": "against the faster of llvmpipe's two shaders (generic or"
                                " specialised for the scene) with the first specular function"},
            "processes": len(runs), "rounds": min(len(r["times"][head]) for r in runs),
            "stopped": res.stopped, "seed": res.seed, "timing": res.describe(),
            "timing_noise": max((r["noise"] for r in runs if r["noise"] == r["noise"]), default=float("nan")),
            "environment": env,
            "note": "shadebench frame = raster pass + shading pass (phong at one thread: the fused"
                    " frame, z-buffer and shading band by band: renderer/fused_frame.py) into the"
                    " frame buffer kept from frame to frame (the previous frame's pixels this one"
                    " does not cover are cleared: renderer/raster/frame_buffer.py); llvmpipe frame ="
                    " clear + draw + glFinish (readback not included); 'specialised': the fragment"
                    " shader with the scene's lights and materials as constants (renderer/glsl.py,"
                    " the same image bit for bit); timed by the measurement engine: per venue a job"
                    f" of {BLOCK - DISCARD} frames after {DISCARD} untimed ones, jobs in random order"
                    " every round, in several fresh processes; ms per frame = geometric mean over the"
                    " processes of each process's median, ratio = time(shadebench) / time(llvmpipe)"
                    " by the engine's estimator (mean over the processes of each one's median log"
                    " ratio; < 1: shadebench faster), intervals Student-t over the processes at the"
                    " look's level; glsl-b0 is GLSL pow, float32 (llvmpipe: exp2(n log2 x));"
                    " shadebench phong is exact pow (float64 or float32 libm)"}


GLSL_PRECISION = 0.03      # target half-width of each scene's t(b1) / t(b7), relative
GLSL_BUDGET_S = 10.0       # timed seconds of the GLSL venue at the default budget


def _glsl_functions() -> list:
    from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR
    return [GLSL_BASELINE] + list(GLSL_SPECULAR)


def glsl_jobs(scenes: tuple, quick: bool) -> dict:
    """The GLSL venue's builder (run in each timing process): a GL context per scene
    (``LP_NUM_THREADS=1``), one job per (scene, function): one frame, clear + draw +
    ``glFinish``, its context made current untimed before."""
    from shadebench.core.corpus import get_scene
    from shadebench.renderer.glsl import GLRenderer
    jobs = {}
    for sc in scenes:
        gl = _released_when_dropped(GLRenderer(_scene(get_scene(sc, quick)), threads=1))
        for f in _glsl_functions():
            gl.draw(f)  # compile the shader here (this context is current), not in a timed call
            job = functools.partial(_gl_frames, gl, f, False, 1)
            job.setup = functools.partial(_current, gl)
            jobs[(sc, f)] = job
    return jobs


def glsl_specular_benchmark(quick: bool = False, scenes=RENDER_SCENES, log=print):
    """llvmpipe frame time of every GLSL specular function (and the diffuse-only baseline
    ``none``) on the chapter-2 scenes, one thread, all (scene, function) jobs timed by the
    engine in the same rounds until each scene's ``t(b1) / t(b7)`` is known to
    :data:`GLSL_PRECISION`. Returns ``{scene: {function: [[ms per round] per process]}}``, the
    GL renderer name and how the figures were made; raises
    :class:`renderer.glsl.GLUnavailable` without moderngl / EGL."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.renderer.glsl import GLRenderer
    scenes = tuple(scenes)
    probe = GLRenderer(_scene(get_scene(scenes[0], quick)), threads=1)  # GL here, or GLUnavailable now
    name = probe.renderer_name
    probe.release()
    funcs = _glsl_functions()
    pairs = [((sc, "b1"), (sc, "b7")) for sc in scenes if "b1" in funcs and "b7" in funcs]
    runs, res = venue_runs("glsl specular", "shadebench.evaluation.benchmarks.frame:glsl_jobs",
                           (scenes, bool(quick)), pairs, GLSL_PRECISION, scaled_budget_s(GLSL_BUDGET_S))
    if res.failures:
        raise RuntimeError("the timing processes could not run "
                           + "; ".join(f"{k}: {v}" for k, v in res.failures.items()))
    out = {sc: {f: [[1e3 * x for x in r["times"][(sc, f)]] for r in runs] for f in funcs} for sc in scenes}
    log(f"[glsl] {res.describe()}")
    return out, name, res.describe()


_GLSL_CACHE: dict = {}


def _glsl_record(quick: bool) -> dict:
    if quick not in _GLSL_CACHE:
        from shadebench.evaluation.stored import memo

        def make():
            times, name, how = glsl_specular_benchmark(quick, log=lambda *_: None)
            return {"times": times, "gl_renderer": name, "timing": how, "host": platform.node()}
        _GLSL_CACHE[quick] = memo("glsl-specular", __name__, (bool(quick), "v3"), make, log=lambda *_: None)
    return _GLSL_CACHE[quick]


def glsl_specular_benchmark_cached(quick: bool = False):
    """:func:`glsl_specular_benchmark`'s (times, GL renderer name), once: memoised in the
    process (the claim and the report share it) and stored on disk by
    :func:`evaluation.stored.memo` (keyed by this module's code and what it imports, the
    libraries, the machine; ``--no-cache`` measures it again)."""
    rec = _glsl_record(quick)
    return rec["times"], rec["gl_renderer"]


def glsl_timing(quick: bool = False) -> str:
    """How the cached GLSL figures were made (the engine's description of the run)."""
    return _glsl_record(quick).get("timing", "not recorded")


def glsl_ratio(times: dict, slow: str, fast: str, baseline: str | None = None) -> dict:
    """``t(slow) / t(fast)`` over ``times`` (:func:`glsl_specular_benchmark`'s; ``baseline``
    given: of the times above the baseline job's, round by round in each process, i.e. the
    specular function's own cost): per scene the engine's estimator over the processes
    (:func:`~evaluation.timing.engine.estimate`), over the scenes the median with its interval
    (:func:`~evaluation.timing.engine.estimate_over`, the scenes' intervals simultaneous),
    at the engine's look level."""
    import numpy as np
    from shadebench.evaluation.timing.engine import estimate, estimate_over, look_level
    level = look_level()
    groups, per_scene = [], {}
    for sc, t in times.items():
        per = []
        for p, (a, b) in enumerate(zip(t[slow], t[fast])):
            a, b = np.asarray(a, float), np.asarray(b, float)
            if baseline is not None:
                z = np.asarray(t[baseline][p], float)
                a, b = a - z, b - z
            per.append((a, b))
        groups.append(per)
        per_scene[sc] = estimate(per, level).value
    e = estimate_over(groups, "median", level)
    return {"median": e.value, "low": e.low, "high": e.high, "per_scene": per_scene}


def glsl_beside_numba(quick: bool = False):
    """Chapter 2's B functions as GLSL method files (``renderer/glsl_methods/<key>.glsl``)
    beside their Numba versions ``phong-<key>`` on the chapter-2 scenes: each file scored by
    the runner like any method (NMSE against the same reference, untimed there), its time the
    GLSL venue's (:func:`glsl_specular_benchmark_cached`: ``t(b0) / t(f)``, the engine's median
    over the scenes with its 95 % interval, GLSL Phong = ``b0.glsl`` on the same device).
    Rows: function, scene, method, nmse, status, failure. Raises :class:`renderer.glsl.GLUnavailable`
    without GL."""
    import pandas as pd
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import score
    from shadebench.renderer.glsl import GLSL_SPECULAR
    from shadebench.renderer.registry import get_method
    from shadebench.renderer.shading.specular import FUNCTIONS
    glsl_specular_benchmark_cached(quick)  # GL here, or GLUnavailable before any scoring
    files = {k: str(GLSL_SPECULAR[k]) for k in FUNCTIONS}
    from shadebench.renderer.glsl_method import release_contexts
    try:
        recs = score([get_method(p) for p in files.values()], [get_scene(s, quick) for s in RENDER_SCENES],
                     repeats=0, with_ssim=False, log=lambda *_: None)
    finally:
        release_contexts()  # the scenes' GL contexts: not held for the rest of the report
    key_of = {p: k for k, p in files.items()}
    return pd.DataFrame([{"function": key_of[r["method"]], "scene": r["scene"], "method": r["method"],
                          "nmse": r["nmse"], "status": r["status"], "failure": r.get("failure")} for r in recs])
