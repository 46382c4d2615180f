"""A whole frame, shadebench against Mesa's llvmpipe, interleaved in one process.

shadebench's frame is the raster pass (:func:`renderer.scene_arrays.prepare_raster`:
projection, near clipping, culling, spans, z-buffer) plus the shading pass of one method
into a freshly zeroed frame; llvmpipe's is clear + draw (GLSL vertex and fragment shaders
of :mod:`renderer.glsl`, depth test, back faces culled) + ``glFinish`` into a float32 RGBA
framebuffer (its readback is timed separately and not included: shadebench's frame is
already in host memory, llvmpipe's in its tiled render target).

Timing rule (as :mod:`evaluation.runner.frames`): warm-up first, then ``repeats`` rounds, each
round one frame of every venue in turn, the order rotated from round to round (A B C, B C
A, C A B, ...: a venue's frame is not always the one after llvmpipe's, whose caches it
would find cold); per venue the median and IQR in
ms, and per pair the median and IQR of the per-round ratios, which a machine shared with
other work disturbs much less than the absolute times. Every image is scored against the
Mitsuba reference (NMSE, coverage mismatch), so both venues are seen to render the same
thing.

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


def _stats(t) -> dict:
    t = np.asarray(t, float)
    return {"median_ms": float(np.median(t)), "iqr_ms": float(np.percentile(t, 75) - np.percentile(t, 25)),
            "min_ms": float(t.min()), "runs_ms": [round(float(x), 4) for x in t]}


def _ratio(a, b) -> dict:
    r = np.asarray(a, float) / np.asarray(b, float)
    return {"median": float(np.median(r)), "iqr": float(np.percentile(r, 75) - np.percentile(r, 25))}


def shadebench_frame(scene, method, threads: int = 1):
    """One frame: raster pass + shading pass into a new zeroed image. Returns (image, raster,
    raster seconds, total seconds)."""
    from shadebench.renderer.scene_arrays import prepare_raster
    t0 = time.perf_counter()
    raster = prepare_raster(scene, threads=threads)
    t1 = time.perf_counter()
    out = np.zeros((raster.height, raster.width, 3))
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
    for row in res.get("rows", []):
        if row.get("venue") == "shadebench":
            row["threads"] = actual
    return res


def _interleave(spec, scene, ref, gl, threads, repeats, gl_specs):
    from shadebench.renderer.registry import get_method
    venues, images = {}, {}
    for name, dtype in SHADEBENCH_METHODS:
        m = get_method(name).with_params(dtype=dtype)
        label = f"shadebench {m.label}"
        venues[label] = lambda m=m: shadebench_frame(scene, m, threads)
    for s in gl_specs:
        venues[f"llvmpipe glsl-{s}"] = lambda s=s: gl.time_draw(s)
    # first call (compile / cache load / shader compile) and warm-up
    first = {}
    for label, run in venues.items():
        t0 = time.perf_counter()
        run()
        first[label] = 1e3 * (time.perf_counter() - t0)
        run()
    times = {label: [] for label in venues}
    raster_times = {label: [] for label in venues if label.startswith("shadebench")}
    order = list(venues)
    for k in range(repeats):  # rotated each round: every venue follows every other equally
        for label in order[k % len(order):] + order[:k % len(order)]:
            run = venues[label]
            if label.startswith("shadebench"):
                _, _, tr, tt = run()
                times[label].append(1e3 * tt)
                raster_times[label].append(1e3 * tr)
            else:
                times[label].append(1e3 * run())
    rows = []
    for label in venues:
        row = {"venue": label.split()[0], "label": label, "threads": int(threads),
               "first_call_ms": first[label], **_stats(times[label])}
        if label.startswith("shadebench"):
            img, raster, _, _ = venues[label]()
            row["raster_median_ms"] = float(np.median(raster_times[label]))
            row["triangles_rastered"] = int(len(raster.positions))
            ids = raster.ids
        else:
            img, alpha = gl.render(label.split("glsl-")[1])
            ids = np.where(alpha > 0.5, 0, -1)
        sc = score_image(img, ref.rgb, ref.alpha, ids)
        row.update({k: sc[k] for k in ("nmse", "coverage_mismatch", "pixels", "finite")})
        rows.append(row)
    t_gl = times[f"llvmpipe glsl-{gl_specs[0]}"]
    ratios = {label: _ratio(times[label], t_gl) for label in venues if label.startswith("shadebench")}
    t0 = time.perf_counter()
    gl.read()
    readback_ms = 1e3 * (time.perf_counter() - t0)
    return {"scene": spec.name, "resolution": list(spec.resolution), "threads": int(threads),
            "repeats": repeats, "host": platform.node(), "gl_renderer": gl.renderer_name,
            "gl_vertices": gl.vertices, "gl_indices": gl.indices,
            "triangles": int(len(scene.positions)), "llvmpipe_readback_ms": readback_ms,
            "rows": rows, "ratio_vs": f"llvmpipe glsl-{gl_specs[0]}",
            "ratios": ratios, "reference": ref.path.name,
            "note": "shadebench frame = raster pass + shading pass (new zeroed frame); llvmpipe"
                    " frame = clear + draw + glFinish (readback not included); ratio ="
                    " median of per-round time ratios shadebench / llvmpipe (< 1: shadebench"
                    " faster); glsl-b0 is GLSL pow, float32 (llvmpipe: exp2(n log2 x));"
                    " shadebench phong is exact pow (float64 or float32 libm)"}


def frame_benchmark_subprocess(scene_name: str, threads: int, quick: bool = False,
                               repeats: int = 15, gl_specs: tuple = ("b0",)) -> dict:
    """:func:`frame_benchmark` in a fresh process (llvmpipe reads ``LP_NUM_THREADS`` once
    per process)."""
    cmd = [sys.executable, "-m", "shadebench", "bench", "frame", "--scene", scene_name,
           "--threads", str(threads), "--repeats", str(repeats), "--json",
           "--glsl", ",".join(gl_specs)] + (["--quick"] if quick else [])
    env = dict(os.environ, LP_NUM_THREADS=str(threads))
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if res.returncode != 0:
        raise RuntimeError(f"bench frame --threads {threads} failed: {res.stderr.strip()[-500:]}")
    return json.loads(res.stdout)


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
    """Per scene and round ``t(slow) / t(fast)`` (``baseline`` given: of the times above the
    diffuse-only frame, i.e. the specular function's own cost); median over all scenes and
    rounds, IQR, and per-scene medians."""
    per_scene, allr = {}, []
    for sc, t in times.items():
        a, b = np.asarray(t[slow]), np.asarray(t[fast])
        if baseline is not None:
            z = np.asarray(t[baseline])
            a, b = a - z, b - z
        r = a / b
        per_scene[sc] = float(np.median(r))
        allr.extend(r.tolist())
    allr = np.asarray(allr)
    return {"median": float(np.median(allr)),
            "iqr": float(np.percentile(allr, 75) - np.percentile(allr, 25)), "per_scene": per_scene}
