"""Report section "Performance": a whole frame against Mesa's llvmpipe (one thread), frame
time against thread count for both renderers, the GLSL venue of the chapter-2 speed claims,
big scenes (raster cost per triangle, the up-front refusal), and the work skipped for what a
scene does not need.

Every timing here is the measurement engine's (:mod:`evaluation.timing.engine`; the frame,
thread-count and GLSL tables via :mod:`evaluation.benchmarks.frame`, the big scenes and the
skipped work via :func:`evaluation.benchmarks.venue.venue_runs`): several timing processes,
jobs in a new random order every round, a job's time the geometric mean over the processes of
each process's median and a ratio the engine's estimator, both with Student-t 95 % intervals
over the processes. Measurements are stored by :func:`evaluation.stored.memo` (keyed
by this module's code and everything it imports, the libraries and the machine;
``--no-cache`` measures them again; the report lists them among the cached analyses).
"""
from __future__ import annotations

import dataclasses
import os

import numpy as np
from shadebench.evaluation.runner.frames import scaled_budget_s

FRAME_SCENES = ("sphere-med", "sphere-high")
BIG_SUBDIVISIONS = (5, 6, 7, 8)


def _cached(name: str, quick: bool, make, log):
    """``make()``, or its value stored by an earlier run (:func:`evaluation.stored.memo`:
    keyed by the code of this module and everything it imports, the libraries, the machine;
    ``report --no-cache`` measures it again; the report lists it among the cached analyses)."""
    from shadebench.core.stage_times import part
    from shadebench.evaluation.stored import memo
    with part(PART_NAMES.get(name, name)):
        return memo(f"performance-{name}", __name__, (bool(quick), "v7"), make, log=log)


PART_NAMES = {"frames": "frame vs llvmpipe (timed)", "threads": "thread scaling (a process per count)",
              "big": "big scenes (built in a fresh process, timed)", "skips": "skip savings (timed)"}


def frame_comparison(quick: bool, log=print) -> dict:
    """:func:`evaluation.benchmarks.frame.frame_benchmark` at one thread on each frame scene,
    in the report's shared timing processes."""
    from shadebench.evaluation.benchmarks.frame import frame_benchmark
    return {s: frame_benchmark(s, threads=1, quick=quick, log=log) for s in FRAME_SCENES}


def frame_target_line(frames: dict) -> str:
    """Whether shadebench's exact float64 ``phong`` frame is no slower than the faster
    llvmpipe shader on each frame scene (the headline ratio <= 1; "clearly" when its whole 95 %
    interval is), and the float32 build's ratio beside it (llvmpipe shades in float32)."""
    parts = []
    for sc, res in frames.items():
        h = res["headline"]
        if h["ratio"] <= 1.0:
            met = "met"
            sure = " (whole interval <= 1)" if h["high"] <= 1.0 else " (its interval reaches above 1)"
        else:
            met = "NOT met"
            sure = " (whole interval above 1)" if h["low"] > 1.0 else " (its interval reaches below 1)"
        f32 = res["ratios"].get("shadebench phong[dtype=float32]", {}).get(h["vs"])
        extra = (f"; float32 `phong` (exact powf) {f32['ratio']:.3f} ({f32['low']:.3f}-{f32['high']:.3f})"
                 if f32 else "")
        parts.append(f"{sc}: {met}, {h['ratio']:.3f}{sure}{extra}")
    return ("**Target** (float64 `phong` at one thread no slower than the faster llvmpipe"
            " shader, ratio <= 1): " + "; ".join(parts) + ".")


def _environment_text(env) -> str:
    """The variables of :func:`evaluation.timing.speed_environment` a timing ran with."""
    if env is None:
        return "not recorded"
    if not env:
        return "none set (the default allocator and thread settings)"
    return ", ".join(f"`{k}={v}`" for k, v in env.items())


SCALING_SCENE = "sphere-high"


def thread_scaling(quick: bool, log=print, one_thread: dict | None = None) -> list:
    """Both venues at 1 .. cpu_count threads on :data:`SCALING_SCENE`: one thread is
    ``one_thread`` when given (the frame comparison's run of that scene: it is timed once),
    every other thread count timed by the engine in 3 fresh timing processes started with that
    thread count (llvmpipe reads ``LP_NUM_THREADS`` once per process)."""
    from shadebench.evaluation.benchmarks.frame import frame_benchmark
    rows = []
    for n in range(1, (os.cpu_count() or 1) + 1):
        log(f"[report] performance: frame at {n} thread(s)")
        res = one_thread if n == 1 and one_thread is not None else \
            frame_benchmark(SCALING_SCENE, threads=n, processes=3, quick=quick, log=log)
        for r in res["rows"]:
            rows.append({"threads": n, "venue": r["label"], "median_ms": r["median_ms"],
                         "low_ms": r["low_ms"], "high_ms": r["high_ms"], "nmse": r["nmse"]})
    return rows


def big_sphere(quick: bool, subdivisions: int):
    """sphere-high's scene with its sphere an icosphere of ``subdivisions``."""
    from shadebench.core.corpus import get_scene
    base = get_scene("sphere-high", quick)
    return dataclasses.replace(base, name=f"icosphere-{subdivisions}", objects=(dataclasses.replace(
        base.objects[0], geometry={"kind": "icosphere", "subdivisions": subdivisions}),))


def big_scene_jobs(quick: bool, subdivisions: int) -> dict:
    """The builder of :func:`big_scenes` (run in each timing process): the raster pass of the
    icosphere of ``subdivisions``, its meshes dropped once the scene arrays are built."""
    from shadebench.core import geometry
    from shadebench.core.geometry import scene_meshes
    from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster
    spec = big_sphere(quick, subdivisions)
    scene = SceneArrays.from_spec(spec, scene_meshes(spec))
    geometry.forget_meshes(spec)
    return {"raster pass": lambda: prepare_raster(scene)}


def big_scene_builds(quick: bool, sizes: tuple) -> list:
    """Per size of ``sizes``: (seconds to build the mesh and scene arrays once, triangles,
    triangles kept after culling), untimed; :func:`big_scenes` runs it in a fresh process, so
    the largest scene's arrays do not set the report's peak memory."""
    from shadebench.core import geometry
    from shadebench.core.geometry import scene_meshes
    from shadebench.evaluation.timing import Stopwatch
    from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster
    out = []
    for s in sizes:
        spec = big_sphere(quick, s)
        watch = Stopwatch()
        scene = SceneArrays.from_spec(spec, scene_meshes(spec))
        build_s = watch.seconds()
        out.append((build_s, len(scene.positions), len(prepare_raster(scene).positions)))
        del scene
        geometry.forget_meshes(spec)
    return out


def big_scenes(quick: bool, log=print) -> dict:
    """Raster pass of icospheres of growing size, each timed by the measurement engine (the
    report's timing processes, one comparison per size: no ratio is read, so it runs until its
    budget or last look); the refusal of one that cannot fit. ``mesh + arrays s`` is the wall
    time of building the scene once, in a fresh process (:func:`big_scene_builds`; untimed
    work, not a speed figure)."""
    from shadebench.core.fresh_process import call_fresh
    from shadebench.core.memory import SceneTooLarge, check_spec, frame_bytes
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import job_estimate, look_level
    sizes = BIG_SUBDIVISIONS[:2] if quick else BIG_SUBDIVISIONS
    builds = call_fresh(big_scene_builds, bool(quick), tuple(sizes))
    rows, timing = [], []
    for s, (build_s, triangles, kept) in zip(sizes, builds):
        spec = big_sphere(quick, s)
        runs, res = venue_runs(f"big scene {s}", "shadebench.reporting.performance:big_scene_jobs",
                               (bool(quick), s), (), 0.03, scaled_budget_s(2.0))
        if res.failures:
            raise RuntimeError(f"big scene {s}: {res.failures}")
        t = job_estimate([[1e3 * x for x in r["times"]["raster pass"]] for r in runs], look_level())
        timing.append(f"icosphere-{s}: {res.describe()}")
        rows.append({"subdivisions": s, "triangles": triangles,
                     "kept after culling": kept, "mesh + arrays s": round(build_s, 2),
                     "raster ms": t.value,
                     "raster 95 % interval ms": f"{t.low:.1f}-{t.high:.1f}",
                     "ns per triangle": 1e6 * t.value / triangles,
                     "estimated GiB": frame_bytes(triangles, *spec.resolution) / 2 ** 30})
    try:
        check_spec(big_sphere(quick, 12))
        refusal = "not refused (this machine has the memory)"
    except SceneTooLarge as e:
        refusal = str(e)
    return {"rows": rows, "refusal": refusal, "timing": timing}


SKIP_BASE = "corpus (ks 0.5, point light)"


def skip_variants(quick: bool) -> dict:
    """sphere-med as in the corpus, with ``ks = 0``, and with a directional light."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.scenes import Light
    base = get_scene("sphere-med", quick)
    ob = base.objects[0]
    return {
        SKIP_BASE: base,
        "ks = 0": dataclasses.replace(base, name="sphere-med-ks0", objects=(dataclasses.replace(
            ob, material=dataclasses.replace(ob.material, ks=0.0)),)),
        "directional light": dataclasses.replace(base, name="sphere-med-dir", lights=(
            Light("directional", (-2.5, -3.0, -3.5), (1.4, 1.4, 1.4)),)),
    }


def skip_jobs(quick: bool) -> dict:
    """The builder of :func:`skip_savings` (run in each timing process): ``phong``'s shading
    pass on each of :func:`skip_variants`, each into its own frame buffer."""
    import functools
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.renderer.registry import get_method
    m = get_method("phong")
    jobs = {}
    for k, spec in skip_variants(quick).items():
        prep = prepare(spec)
        out = np.zeros((prep.raster.height, prep.raster.width, 3))
        jobs[k] = functools.partial(m.shade, prep.scene, prep.raster, out, **m.params)
    return jobs


def skip_savings(quick: bool) -> dict:
    """Shading-pass time of phong where the scene needs less: ``ks = 0`` (the specular
    function is skipped) against the same scene with ``ks`` as in the corpus, and a
    directional light (no distance, square root or attenuation) against the point light;
    timed by the measurement engine (the report's timing processes, rounds in random order)
    until each ratio ``t(variant) / t(corpus)`` is known to +-3 % or the budget is spent."""
    from shadebench.evaluation.benchmarks.venue import venue_runs
    from shadebench.evaluation.timing.engine import job_estimate, look_level
    names = list(skip_variants(quick))
    pairs = [(k, SKIP_BASE) for k in names if k != SKIP_BASE]
    runs, res = venue_runs("skip savings", "shadebench.reporting.performance:skip_jobs", (bool(quick),),
                           pairs, 0.03, scaled_budget_s(5.0))
    if res.failures:
        raise RuntimeError(f"skip savings: {res.failures}")
    level = look_level()
    rows = []
    for k in names:
        t = job_estimate([[1e3 * x for x in r["times"][k]] for r in runs], level)
        row = {"scene": k, "phong shading ms": t.value, "95 % interval ms": f"{t.low:.3g}-{t.high:.3g}",
               "time / corpus": 1.0, "95 % interval": ""}
        if k != SKIP_BASE:
            r = res.estimate(k, SKIP_BASE)  # the engine's estimate, on the rounds of ``runs``
            row.update({"time / corpus": r.value, "95 % interval": f"{r.low:.3g}-{r.high:.3g}"})
        rows.append(row)
    return {"rows": rows, "timing": res.describe()}


def skipped_pairs(quick: bool) -> list:
    """The (method, scene) pairs the runner skips for what the scene lacks, with the reason."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.renderer.registry import methods
    rows = []
    for name in scene_names():
        spec = get_scene(name, quick)
        for m in methods().values():
            why = m.applicable(spec)
            if why:
                rows.append({"scene": name, "method": m.name, "reason": why})
    return rows


def _table(rows, cols, fmts=None):
    fmts = fmts or {}
    head = "| " + " | ".join(cols) + " |"
    out = [head, "|" + "---|" * len(cols)]
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c, "")
            f = fmts.get(c)
            cells.append(format(v, f) if f and isinstance(v, (int, float)) else str(v))
        out.append("| " + " | ".join(cells) + " |")
    return out


def _html(md_lines):
    import html
    out, in_table = [], False
    for line in md_lines:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set(line) <= {"|", "-"}:
                continue
            if not in_table:
                out.append("<table class='t'>")
                in_table = True
                out.append("<tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cells) + "</tr>")
            else:
                out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if line.startswith("## "):
            out.append(f"<h2>{html.escape(line[3:])}</h2>")
        elif line.startswith("### "):
            out.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("!["):
            src = line[line.index("(") + 1:-1]
            out.append(f"<img src='{html.escape(src)}'>")
        elif line:
            out.append(f"<p>{html.escape(line)}</p>")
    if in_table:
        out.append("</table>")
    return out


def build(img_dir, quick: bool, claim_results: dict, log=print):
    """The Performance section: (Markdown lines, HTML pieces)."""
    log("[report] performance: frame vs llvmpipe, threads, GLSL venue, big scenes, skips")
    from shadebench.renderer.glsl import GLUnavailable
    md = ["## Performance", "",
          "Timings on this machine, which may be shared with other work. The frame, thread"
          " and GLSL tables are timed by the measurement engine in several timing processes"
          " (jobs in random order every round; ms = the geometric mean over the processes of"
          " each process's median, ratios by the engine's estimator, 95 % Student-t intervals"
          " over the processes). Ratios are robust to the load, unlike the absolute times."
          " Every thesis-claim timing elsewhere in this report is single-threaded; only the"
          " thread-scaling table below uses more threads.", ""]
    try:
        frames = _cached("frames", quick, lambda: frame_comparison(quick, log), log)
        # a process per thread count: the full report only (the quick one stays quick)
        scaling = None if quick else _cached("threads", quick, lambda: thread_scaling(
            quick, log, frames.get(SCALING_SCENE)), log)
        from shadebench.evaluation.benchmarks.frame import glsl_specular_benchmark_cached
        from shadebench.core.stage_times import part
        with part("GLSL specular venue (timed)"):
            glsl_times, gl_name = glsl_specular_benchmark_cached(quick)  # cached on disk itself
        gl_ok = True
    except (GLUnavailable, RuntimeError) as e:
        md += [f"The llvmpipe venue is unavailable here ({e}); its tables are omitted.", ""]
        gl_ok = False
    if gl_ok:
        any_frame = next(iter(frames.values()))
        md += ["### A frame: shadebench against Mesa's llvmpipe, one thread", "",
               f"shadebench frame = raster pass + `phong` shading pass into its frame buffer (kept"
               " from frame to frame, the pixels no longer covered cleared, as a GPU keeps its"
               " render target; at one thread the fused frame of `renderer/fused_frame.py`:"
               " after projection, clipping, culling and spans, z-buffer and shading band by"
               " band, the same image and ids; on"
               " several threads the two-pass frame on Numba's threads, so the thread-count"
               " table's 1-thread row is the fused frame, its others the two-pass one);"
               f" llvmpipe ({any_frame['gl_renderer']}, `LP_NUM_THREADS=1`) frame = clear +"
               " draw (GLSL vertex + fragment shaders of the same local model, float32,"
               " indexed mesh) + glFinish, readback not included; two fragment shaders: the"
               " generic one (lights and materials as uniforms) and the one specialised for the"
               " scene (its lights and materials as constants, as an application would compile"
               " it; the same image bit for bit). `phong` keeps the exact `pow`: the C library's"
               " value bit for bit (for an integer exponent computed in SIMD double-double and"
               " kept where provably equal to it, the library's call elsewhere:"
               " `renderer/shading/exact_pow.py`); GLSL's"
               " `pow` is llvmpipe's float32 exp2(n log2 x). Timed by the measurement engine"
               f" in {any_frame.get('processes', '?')} timing processes, each building the scene,"
               " its GL context and the frame buffers: per venue a job of"
               f" {any_frame['block'] - any_frame['discard']} frames after"
               f" {any_frame['discard']} untimed ones (where the other venues' traces in the"
               " caches wear off), the jobs in a new random order every round, until every"
               " ratio is known to +-3 % or the budget is spent; ms per frame = the geometric"
               " mean over the processes of each process's median (95 % interval over the"
               " processes); ratio = time(shadebench) / time(llvmpipe) by the engine's"
               " estimator (the mean over the processes of each process's median log ratio of"
               " the rounds; <= 1: shadebench at least as fast), its 95 % Student-t interval"
               " over the processes. The headline is against the faster shader. How each"
               " scene's figures were made is listed below the tables. NMSE against the"
               " Mitsuba reference (one frame per venue, untimed) shows that all render the"
               " same image."
               f" The timing processes' environment (variables that change timings): "
               f"{_environment_text(any_frame.get('environment'))}.", ""]
        rows = []
        for sc in FRAME_SCENES:
            res = frames[sc]
            for r in res["rows"]:
                row = {"scene": sc, "venue": r["label"], "ms": r["median_ms"],
                       "95 % interval ms": f"{r['low_ms']:.2f}-{r['high_ms']:.2f}",
                       "first call ms": r["first_call_ms"], "NMSE": r["nmse"],
                       "mismatch px": r["coverage_mismatch"]}
                rows.append(row)
        md += _table(rows, list(rows[0]), {"ms": ".2f", "first call ms": ".0f", "NMSE": ".2e"}) + [""]
        ratio_rows = []
        for sc in FRAME_SCENES:
            res = frames[sc]
            for sb, vs in res["ratios"].items():
                for g, x in vs.items():
                    ratio_rows.append({"scene": sc, "shadebench": sb, "llvmpipe": g, "ratio": x["ratio"],
                                       "95 % interval": f"{x['low']:.3f}-{x['high']:.3f}"})
        md += _table(ratio_rows, list(ratio_rows[0]), {"ratio": ".3f"}) + [""]
        heads = [f"{sc}: {frames[sc]['headline']['ratio']:.3f} (95 %"
                 f" {frames[sc]['headline']['low']:.3f}-{frames[sc]['headline']['high']:.3f}) against"
                 f" {frames[sc]['headline']['vs']}" for sc in FRAME_SCENES]
        md += ["**Headline** (shadebench `phong` / the faster llvmpipe shader, one thread): "
               + "; ".join(heads) + ".", ""]
        md += ["Timing: " + "; ".join(f"{sc}: {frames[sc].get('timing', 'not recorded')}"
                                      for sc in FRAME_SCENES) + ".", ""]
        md += [frame_target_line(frames), ""]
        md += ["### Frame time against thread count (sphere-high)", "",
               "Each thread count timed by the engine in 3 fresh timing processes started with it"
               " (llvmpipe reads `LP_NUM_THREADS` once per process);"
               " shadebench's raster pass in bands of rows, its shading pass in runs of"
               " triangles (the same image at every count); at one thread shadebench's frame"
               " is the fused frame (`renderer/fused_frame.py`), at more the two-pass one, so"
               " the step from 1 to 2 threads includes the change of frame.", ""]
        if scaling:
            md += _table(scaling, ["threads", "venue", "median_ms", "low_ms", "high_ms", "nmse"],
                         {"median_ms": ".2f", "low_ms": ".2f", "high_ms": ".2f", "nmse": ".2e"}) + [""]
            _scaling_plot(scaling, img_dir / "perf-threads.png")
            md += ["![frame time vs threads](img/perf-threads.png)", ""]
        else:
            md += ["(measured in the full report only: `shadebench report`, or `shadebench"
                   " bench frame --threads N`)", ""]
        from shadebench.evaluation.benchmarks.frame import glsl_ratio, glsl_timing
        md += ["### The chapter-2 speed claims in GLSL (llvmpipe, one thread)", "",
               f"{gl_name}: each B* function in the fragment shader, one job per (scene,"
               " function), one frame each (clear + draw + glFinish), all timed by the engine in"
               " the same rounds until each scene's t(b1) / t(b7) is known to +-3 %; frame ms"
               " per scene = the geometric mean over the processes of each process's median;"
               " t / t(b7) = the median over the scenes of each scene's engine estimate, with"
               " its 95 % interval; `none` is the diffuse-only shader (the frame without a"
               " specular function); `b0-exp2` writes pow as exp2(n log2 x). Timing:"
               f" {glsl_timing(quick)}.", ""]
        from shadebench.evaluation.benchmarks.specular_speed import RENDER_SCENES
        from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR
        from shadebench.evaluation.timing.engine import job_estimate, look_level
        funcs = [GLSL_BASELINE] + list(GLSL_SPECULAR)
        grows = []
        for f in funcs:
            row = {"function": f}
            for sc in RENDER_SCENES:
                row[sc] = job_estimate(glsl_times[sc][f], look_level()).value
            if f != "none":
                rf = glsl_ratio(glsl_times, f, "b7")
                row["t / t(b7), frame"] = rf["median"]
                row["95 % interval"] = f"{rf['low']:.2f}-{rf['high']:.2f}"
            grows.append(row)
        md += _table(grows, list(grows[1]), {k: ".2f" for k in list(grows[1])[1:]}) + [""]
        b7d = claim_results.get("C-B7d")
        if b7d is not None:
            md += [f"C-B7d (Schlick / B7): {b7d.measured} (spread {b7d.spread}); verdict"
                   f" {b7d.verdict}.", ""]
    big = _cached("big", quick, lambda: big_scenes(quick, log), log)
    md += ["### Big scenes", "",
           "Icospheres at the report's resolution: the raster pass (projection, culling,"
           " spans, z-buffer; one thread) per input triangle. A scene whose estimated memory"
           " exceeds half the available memory is refused before any mesh is built:", "",
           f"`shadebench: error: {big['refusal']}`", ""]
    md += _table(big["rows"], list(big["rows"][0]),
                 {"raster ms": ".1f", "ns per triangle": ".0f",
                  "estimated GiB": ".2f"}) + [""]
    skips = skipped_pairs(quick)
    md += ["### Work skipped for what a scene does not need", "",
           "Methods declare what a scene must provide (`needs`); pairs without it are not run"
           " and are listed here."]
    if skips:
        md += [""] + _table(skips, ["scene", "method", "reason"]) + [""]
    else:
        md += [" None in this corpus: every scene provides what every method needs (the"
               " `phong-b*` methods need a specular term, which every corpus scene has).", ""]
    sv = _cached("skips", quick, lambda: skip_savings(quick), log)
    md += ["Inside the kernels: the specular function is skipped where `ks = 0`, the distance,"
           " its square root and the attenuation for directional lights (sphere-med, `phong`"
           " shading pass, timed by the measurement engine):", ""]
    md += _table(sv["rows"], list(sv["rows"][0]), {"phong shading ms": ".2f", "time / corpus": ".3f"}) + [""]
    return md, _html(md)


def _scaling_plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for venue in sorted({r["venue"] for r in rows}):
        sel = sorted((r for r in rows if r["venue"] == venue), key=lambda r: r["threads"])
        ax.errorbar([r["threads"] for r in sel], [r["median_ms"] for r in sel],
                    yerr=[[r["median_ms"] - r["low_ms"] for r in sel], [r["high_ms"] - r["median_ms"] for r in sel]],
                    marker="o", capsize=3, label=venue)
    ax.set_xlabel("threads")
    ax.set_ylabel("frame ms (sphere-high; bar: 95 % interval)")
    ax.set_xticks(sorted({r["threads"] for r in rows}))
    ax.legend(fontsize=7)
    ax.grid(lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
