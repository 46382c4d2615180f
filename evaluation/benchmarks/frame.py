"""A whole frame, shadebench against Mesa's llvmpipe, interleaved in one process.

shadebench's frame is the raster pass (:func:`renderer.scene_arrays.prepare_raster`:
projection, near clipping, culling, spans, z-buffer) plus the shading pass of one method
(for ``phong`` at one thread the fused frame of :mod:`renderer.fused_frame`: after the spans,
z-buffer and shading band by band, the same image) into its frame buffer, kept from frame to frame as a GPU keeps its render target
(:class:`renderer.raster.frame_buffer.FrameBuffer`: the pixels the previous frame covered
and this one does not are cleared, not the whole 6 MB image, and the visibility buffers are
kept too, as llvmpipe keeps its depth buffer; the diagnostics only the tests read, camera
depth and the coverage count, are not computed); llvmpipe's is clear + draw (GLSL vertex and fragment shaders
of :mod:`renderer.glsl`, depth test, back faces culled) + ``glFinish`` into a float32 RGBA
framebuffer (its readback is timed separately and not included: shadebench's frame is
already in host memory, llvmpipe's in its tiled render target).

llvmpipe runs two fragment shaders: the suite's generic one (lights and materials as
uniforms, a light loop, model branches) and the one specialised for the scene
(:func:`renderer.glsl.specialised_fragment_source`: lights, materials and the specular
function as constants, as an application or a driver's shader cache would compile it; the
same image bit for bit); the headline ratio is against the faster of the two.

Timing rule (:func:`evaluation.timing.blocked`): the venues disturb each other (one frame of
llvmpipe leaves its traces in the caches for the next frame of shadebench and back), so each
venue is timed alone first, then in blocks: every round runs ``BLOCK`` frames of each venue
in turn (order rotated), the first ``DISCARD`` frames of a block dropped, the block's figure
the median of the rest; per venue the median of the block medians with a 95 % bootstrap
interval and the alone time beside it, and per pair the median of the rounds' own ratios (a
round's two blocks, moments apart, share the host's state: its ratio cancels it; 11 runs of
the command gave 0.79-0.95 on sphere-med by this figure and 0.85-1.12 by the ratio of the two
venues' median blocks, which moves with how many of each venue's blocks fell into the host's
slow states; the latter is kept beside it as ``of_medians``) with its bootstrap interval.
Every image is scored against the Mitsuba reference (NMSE, coverage
mismatch), so all venues are seen to render the same thing.

Every result records the environment variables that change timings
(:func:`evaluation.timing.speed_environment`; all pooled processes must have the same): with
glibc's malloc tuned (``MALLOC_TRIM_THRESHOLD_``, as dask's nanny sets it) the raster pass's
per-frame arrays are fresh mmaps and sphere-high's frame took 1.47x llvmpipe's instead of
0.71x; the benchmark warns.

``threads``: Numba threads of shadebench's kernels (``numba.set_num_threads``; 1 = the
single-threaded kernels every thesis-claim timing uses) and ``LP_NUM_THREADS`` of llvmpipe
(read at the first GL context of a process: :func:`frame_benchmark_subprocess` runs each
thread count in its own process).
"""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

from shadebench.evaluation.metrics import score_image

SHADEBENCH_METHODS = (("phong", "float64"), ("phong", "float32"))


def shadebench_frame(scene, method, threads: int = 1, buffer=None):
    """One frame: raster pass + shading pass into ``buffer``
    (:class:`renderer.raster.frame_buffer.FrameBuffer`, kept from frame to frame: only the
    pixels the last frame covered and this one does not are cleared) or, None, into a new
    zeroed image; on one thread into a buffer, a method with a fused whole frame
    (:data:`renderer.fused_frame.FUSED_FRAMES`: ``phong``) runs that instead (the same image;
    its "raster seconds" then cover projection, clipping, culling, spans and the binning into
    bands, the z-buffer being part of the fused pass). Returns (image, raster, raster seconds, total seconds)."""
    from shadebench.renderer.fused_frame import FUSED_FRAMES
    from shadebench.renderer.scene_arrays import prepare_raster
    fused = FUSED_FRAMES.get(method.name) if buffer is not None and threads == 1 else None
    t0 = time.perf_counter()
    if fused is not None:
        out, raster, prepared = fused(scene, buffer, **method.params)
        return out, raster, prepared, time.perf_counter() - t0
    raster = prepare_raster(scene, threads=threads, target=buffer.target if buffer else None,
                            diagnostics=False)
    t1 = time.perf_counter()
    out = buffer.frame(raster) if buffer is not None else np.zeros((raster.height, raster.width, 3))
    method.shade(scene, raster, out, **method.params)
    t2 = time.perf_counter()
    return out, raster, t1 - t0, t2 - t0


def frame_benchmark(scene_name: str = "sphere-med", *, threads: int = 1, quick: bool = False,
                    repeats: int = 15, gl_specs: tuple = ("b0",), log=print) -> dict:
    """Frame times of shadebench (phong, float64 and float32) and llvmpipe (GLSL, each
    specular function of ``gl_specs``) on one scene, interleaved; images scored."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.references.render import render_reference
    from shadebench.renderer.glsl import GLRenderer
    from shadebench.renderer.scene_arrays import SceneArrays
    from shadebench.renderer.threads import set_render_threads
    from shadebench.evaluation.timing import speed_environment, tuned_allocator
    env = speed_environment()
    tuned = tuned_allocator(env)
    if tuned:
        log(f"[bench] warning: the allocator is tuned ({', '.join(f'{k}={v}' for k, v in tuned.items())});"
            " shadebench's frame allocates its per-frame arrays with malloc, so its times are not"
            " those of the default environment")
    spec = get_scene(scene_name, quick)
    scene = SceneArrays.from_spec(spec, scene_meshes(spec))
    ref = render_reference(spec, log=log)
    gl = GLRenderer(scene, threads=threads)
    actual = set_render_threads(threads)  # clamped to Numba's pool: say so, never the request
    if actual != threads:
        log(f"[bench] shadebench runs {actual} thread(s), not the {threads} asked for"
            " (Numba's pool size); llvmpipe gets LP_NUM_THREADS={threads}")
    try:
        res = _interleave(spec, scene, ref, gl, threads, repeats, gl_specs)
    finally:
        set_render_threads(1)
    res["shadebench_threads"] = actual
    res["environment"] = env
    for row in res.get("rows", []):
        if row.get("venue") == "shadebench":
            row["threads"] = actual
    return res


def _interleave(spec, scene, ref, gl, threads, repeats, gl_specs):
    """Block-interleaved frames of every venue (:func:`evaluation.timing.blocked`): each venue
    alone first, then rounds of a block of frames per venue, the first frames of a block
    dropped, so that the figures measure each venue, not the other's traces in the caches."""
    from shadebench.evaluation.timing import blocked
    from shadebench.renderer.registry import get_method
    from shadebench.renderer.raster.frame_buffer import FrameBuffer
    venues, raster_s, ours, buffers = {}, {}, {}, {}
    for name, dtype in SHADEBENCH_METHODS:
        m = get_method(name).with_params(dtype=dtype)
        label = f"shadebench {m.label}"
        raster_s[label], ours[label], buffers[label] = [], m, FrameBuffer()

        def run(m=m, label=label):
            _, _, tr, _ = shadebench_frame(scene, m, threads, buffers[label])
            raster_s[label].append(tr)
        venues[label] = run
    for s in gl_specs:
        venues[f"llvmpipe glsl-{s}"] = lambda s=s: gl.draw(s)
        venues[f"llvmpipe glsl-{s} specialised"] = lambda s=s: gl.draw(s, specialised=True)
    first = {}
    for label, run in venues.items():  # first call: compile, cache load, shader compile
        t0 = time.perf_counter()
        run()
        first[label] = 1e3 * (time.perf_counter() - t0)
    res = blocked(venues, block=BLOCK, discard=DISCARD, rounds=repeats, alone=ALONE)
    rows = []
    for label in venues:
        med, lo, hi = res.blocked_ms(label)
        amed, alo, ahi = res.alone_ms(label)
        row = {"venue": label.split()[0], "label": label, "threads": int(threads),
               "first_call_ms": first[label], "median_ms": med, "low_ms": lo, "high_ms": hi,
               "alone_ms": amed, "alone_low_ms": alo, "alone_high_ms": ahi,
               "blocks_ms": [round(1e3 * x, 4) for x in res.blocks[label]],
               "by_position_ms": [round(x, 4) for x in res.by_position_ms(label)],
               "alone_frames_ms": [round(1e3 * x, 4) for x in res.alone[label]]}
        if label in ours:
            img, raster, _, _ = shadebench_frame(scene, ours[label], threads, buffers[label])
            row["raster_median_ms"] = 1e3 * float(np.median(raster_s[label]))
            row["triangles_rastered"] = int(len(raster.positions))
            ids = raster.ids
        else:
            spec_key = label.split("glsl-")[1].split()[0]
            img, alpha = gl.render(spec_key, specialised=label.endswith("specialised"))
            ids = np.where(alpha > 0.5, 0, -1)
        sc = score_image(img, ref.rgb, ref.alpha, ids)
        row.update({k: sc[k] for k in ("nmse", "coverage_mismatch", "pixels", "finite")})
        rows.append(row)
    gl_labels = [lb for lb in venues if lb.startswith("llvmpipe")]
    ratios = {}
    for lb in ours:
        ratios[lb] = {g: _ratio_record(res.paired_ratio(lb, g), res.ratio(lb, g))
                      for g in gl_labels}
    fastest = min((lb for lb in gl_labels if lb.startswith(f"llvmpipe glsl-{gl_specs[0]}")),
                  key=lambda lb: np.median(res.blocks[lb]))
    head = "shadebench phong"
    t0 = time.perf_counter()
    gl.read()
    readback_ms = 1e3 * (time.perf_counter() - t0)
    return {"scene": spec.name, "resolution": list(spec.resolution), "threads": int(threads),
            "repeats": repeats, "block": BLOCK, "discard": DISCARD, "alone_frames": ALONE,
            "host": platform.node(), "gl_renderer": gl.renderer_name,
            "gl_vertices": gl.vertices, "gl_indices": gl.indices,
            "triangles": int(len(scene.positions)), "llvmpipe_readback_ms": readback_ms,
            "rows": rows, "ratios": ratios, "reference": ref.path.name,
            "headline": {"shadebench": head, "vs": fastest, **ratios[head][fastest],
                         "why": "against the faster of llvmpipe's two shaders (generic or"
                                " specialised for the scene) with the first specular function"},
            "note": "shadebench frame = raster pass + shading pass (phong at one thread: the fused"
                    " frame, z-buffer and shading band by band: renderer/fused_frame.py; its"
                    " raster ms = projection, clipping, culling, spans, binning) into the frame buffer kept from"
                    " frame to frame (the previous frame's pixels this one does not cover are"
                    " cleared: renderer/raster/frame_buffer.py); llvmpipe"
                    " frame = clear + draw + glFinish (readback not included); 'specialised':"
                    " the fragment shader with the scene's lights and materials as constants"
                    " (renderer/glsl.py, the same image bit for bit); times: median of the block"
                    " medians (blocks of frames per venue, the first frames of a block dropped)"
                    " with a 95 % bootstrap interval, and each venue alone; ratio = median over"
                    " the rounds of time(shadebench) / time(llvmpipe) of the round's two blocks,"
                    " 95 % interval by a bootstrap of the rounds (< 1: shadebench faster;"
                    " of_medians: the ratio of the two median blocks); glsl-b0 is GLSL pow, float32"
                    " (llvmpipe: exp2(n log2 x)); shadebench phong is exact pow (float64 or"
                    " float32 libm)"}


# frames per block, dropped at a block's start, run alone. The frame times by position in the
# block (each row's ``by_position_ms``, printed by the report) show how long the other venues'
# traces last: in a diagnostic loop of the four venues (16-frame blocks, not in the repository),
# shadebench's sphere-med frame took 1.44, 1.20, 1.11, 1.06 times its settled time at positions
# 1-4 and was within 2 % of it from position 8 (llvmpipe's specialised shader 1.04 at position 1);
# the committed report's profile: 3.29, 2.79, 2.65, 2.64, 2.63 ms at positions 1-5, 2.51-2.65
# from position 6. Blocks of 8 frames with 2 dropped had kept part of it in the figure.
BLOCK, DISCARD, ALONE = 16, 8, 24


def _ratio_record(paired, of_medians) -> dict:
    """A ratio shadebench / llvmpipe: ``ratio`` (with ``low``, ``high``) the median of the rounds'
    own ratios (:func:`evaluation.timing.pooled_paired_ratio`: the host state a round's two
    blocks share cancels), ``of_medians`` the ratio of the two venues' median blocks (the
    figure before 2026-12-22: it moves with how many of each venue's blocks fell into the
    host's slow states), both with their 95 % intervals."""
    return {**dict(zip(("ratio", "low", "high"), paired)),
            "of_medians": dict(zip(("ratio", "low", "high"), of_medians))}


def frame_benchmark_subprocess(scene_name: str, threads: int, quick: bool = False,
                               repeats: int = 15, gl_specs: tuple = ("b0",)) -> dict:
    """:func:`frame_benchmark` in a fresh process (llvmpipe reads ``LP_NUM_THREADS`` once
    per process)."""
    cmd = [sys.executable, "-m", "shadebench", "bench", "frame", "--scene", scene_name,
           "--threads", str(threads), "--repeats", str(repeats), "--json", "--processes", "1",
           "--glsl", ",".join(gl_specs)] + (["--quick"] if quick else [])
    env = dict(os.environ, LP_NUM_THREADS=str(threads))
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise RuntimeError(f"bench frame --threads {threads} failed: {res.stderr.strip()[-500:]}")
    return json.loads(res.stdout)


PROCESSES = 5  # fresh processes pooled by default (each about 8 s of sphere-med)


def frame_benchmark_pooled(scene_name: str = "sphere-med", *, threads: int = 1,
                           processes: int = PROCESSES, quick: bool = False, repeats: int = 15,
                           gl_specs: tuple = ("b0",), log=print) -> dict:
    """:func:`frame_benchmark` in ``processes`` fresh processes one after another, pooled.

    One process's blocks share its memory layout and code placement, so its interval leaves
    out the spread between processes (pyperf's reason for many processes; here two runs of one
    process each gave 1.82 (1.47-1.99) and 1.21 (1.18-1.22) on one host). Per venue the block
    medians of all processes give the median and a 95 % interval by the two-level bootstrap
    of :func:`evaluation.timing.pooled_interval` (processes drawn with replacement, then each
    drawn process's rounds), the alone frames likewise; per pair the median of the pooled
    rounds' own ratios (:func:`evaluation.timing.pooled_paired_ratio`) and, as ``of_medians``,
    the ratio of the pooled medians (:func:`evaluation.timing.pooled_ratio`), each with its
    interval. Each process's own headline
    is kept (``processes``) so that the spread is visible; every image must score the same in
    every process (else RuntimeError: the venues did not render one scene)."""
    from shadebench.evaluation.timing import pooled_interval, pooled_paired_ratio, pooled_ratio
    if processes < 1:
        raise ValueError(f"processes must be >= 1, got {processes}")
    runs = []
    for k in range(processes):
        log(f"[bench] frame {scene_name}: process {k + 1} of {processes}")
        runs.append(frame_benchmark_subprocess(scene_name, threads, quick, repeats, gl_specs))
    first = runs[0]
    labels = [r["label"] for r in first["rows"]]
    by = [{r["label"]: r for r in run["rows"]} for run in runs]
    rows = []
    for label in labels:
        per = [b[label] for b in by]
        for r in per[1:]:  # NaN scores agree with NaN (a NaN image stays a NaN row, not an error)
            a, b = r["nmse"], per[0]["nmse"]
            same = a == b or (a != a and b != b)
            if not same or r["coverage_mismatch"] != per[0]["coverage_mismatch"]:
                raise RuntimeError(f"{label}: the image differs between processes (NMSE"
                                   f" {per[0]['nmse']!r} vs {r['nmse']!r})")
        med, lo, hi = pooled_interval([r["blocks_ms"] for r in per])
        amed, alo, ahi = pooled_interval([r["alone_frames_ms"] for r in per])
        row = dict(per[0], median_ms=med, low_ms=lo, high_ms=hi, alone_ms=amed,
                   alone_low_ms=alo, alone_high_ms=ahi,
                   first_call_ms=float(np.median([r["first_call_ms"] for r in per])),
                   blocks_ms=[r["blocks_ms"] for r in per],
                   by_position_ms=[float(x) for x in np.median([r["by_position_ms"] for r in per], axis=0)],
                   alone_frames_ms=[r["alone_frames_ms"] for r in per])
        if "raster_median_ms" in row:
            row["raster_median_ms"] = float(np.median([r["raster_median_ms"] for r in per]))
        rows.append(row)
    blocks = {lb: [b[lb]["blocks_ms"] for b in by] for lb in labels}
    ratios = {}
    for sb in first["ratios"]:
        ratios[sb] = {g: _ratio_record(pooled_paired_ratio(list(zip(blocks[sb], blocks[g]))),
                                       pooled_ratio(list(zip(blocks[sb], blocks[g]))))
                      for g in first["ratios"][sb]}
    envs = [run.get("environment", {}) for run in runs]
    if any(e != envs[0] for e in envs):
        raise RuntimeError(f"the processes ran in different environments: {envs}")
    from shadebench.evaluation.timing import tuned_allocator
    tuned = tuned_allocator(envs[0])
    if tuned:
        log(f"[bench] warning: the processes ran with a tuned allocator ({tuned}): not the"
            " default environment's times")
    head = first["headline"]["shadebench"]
    gl = [lb for lb in labels if lb.startswith(f"llvmpipe glsl-{gl_specs[0]}")]
    fastest = min(gl, key=lambda lb: np.median(np.concatenate(blocks[lb])))
    return dict(first, rows=rows, ratios=ratios, processes=processes,
                per_process=[{"headline": run["headline"], "host": run["host"]} for run in runs],
                llvmpipe_readback_ms=float(np.median([run["llvmpipe_readback_ms"] for run in runs])),
                headline=dict(first["headline"], vs=fastest, **ratios[head][fastest],
                              why="against the faster of llvmpipe's two shaders (generic or"
                                  " specialised for the scene) with the first specular"
                                  f" function; pooled over {processes} fresh processes"),
                note=first["note"] + f"; pooled over {processes} fresh processes run one after"
                     " another (median of all block medians; 95 % intervals by a two-level"
                     " bootstrap: processes, then their rounds)")


GLSL_SCENES = ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high")


def glsl_specular_benchmark(quick: bool = False, repeats: int = 9, scenes=GLSL_SCENES,
                            log=print):
    """llvmpipe frame time of every GLSL specular function (and the diffuse-only baseline
    ``none``) on the chapter-2 scenes, one thread (``LP_NUM_THREADS=1``), all functions
    interleaved per round. Returns ``{scene: {function: [ms per round]}}`` and the GL renderer
    name; raises :class:`renderer.glsl.GLUnavailable` without moderngl / EGL."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR, GLRenderer
    from shadebench.renderer.scene_arrays import SceneArrays
    funcs = [GLSL_BASELINE] + list(GLSL_SPECULAR)
    out, name = {}, None
    for sc in scenes:
        spec = get_scene(sc, quick)
        gl = GLRenderer(SceneArrays.from_spec(spec, scene_meshes(spec)), threads=1)
        name = gl.renderer_name
        for f in funcs:  # compile, warm up
            gl.draw(f)
            gl.draw(f)
        times = {f: [] for f in funcs}
        for _ in range(repeats):
            for f in funcs:
                times[f].append(1e3 * gl.time_draw(f))
        out[sc] = times
        gl.release()
        log(f"[glsl] {sc}: " + ", ".join(f"{f} {np.median(t):.2f}" for f, t in times.items()) + " ms")
    return out, name


_GLSL_CACHE: dict = {}


def glsl_specular_benchmark_cached(quick: bool = False):
    """:func:`glsl_specular_benchmark` once: memoised in the process (the claim and the report
    share it) and stored on disk by :func:`evaluation.stored.memo` (keyed by this module's code
    and what it imports, the libraries, the machine; ``--no-cache`` measures it again)."""
    if quick not in _GLSL_CACHE:
        from shadebench.evaluation.stored import memo

        def make():
            times, name = glsl_specular_benchmark(quick, repeats=5 if quick else 9, log=lambda *_: None)
            return {"times": times, "gl_renderer": name, "host": platform.node()}
        rec = memo("glsl-specular", __name__, (bool(quick), "v2"), make, log=lambda *_: None)
        _GLSL_CACHE[quick] = (rec["times"], rec["gl_renderer"])
    return _GLSL_CACHE[quick]


def glsl_ratio(times: dict, slow: str, fast: str, baseline: str | None = None) -> dict:
    """``t(slow) / t(fast)`` (``baseline`` given: of the times above the diffuse-only frame,
    round by round, i.e. the specular function's own cost): per scene the ratio of the two
    medians of one interleaved run, over the scenes their median with a 95 % interval (a
    bootstrap of every scene's rounds, :func:`evaluation.timing.median_ratio`)."""
    from shadebench.evaluation.timing import median_ratio, ratio_of_medians
    pairs, per_scene = [], {}
    for sc, t in times.items():
        a, b = np.asarray(t[slow], float), np.asarray(t[fast], float)
        if baseline is not None:
            z = np.asarray(t[baseline], float)
            a, b = a - z, b - z
        pairs.append((a.tolist(), b.tolist()))
        per_scene[sc] = ratio_of_medians(a, b)[0]
    med, lo, hi = median_ratio(pairs)
    return {"median": med, "low": lo, "high": hi, "per_scene": per_scene}
