"""Report section "Performance": a whole frame against Mesa's llvmpipe (one thread), frame
time against thread count for both renderers, the GLSL venue of the chapter-2 speed claims,
big scenes (raster cost per triangle, the up-front refusal), and the work skipped for what a
scene does not need.

Frames are timed in alternating blocks per venue with each venue's time alone beside them
(:func:`evaluation.timing.blocked`), the other timings in interleaved rounds; every figure
is a median with a 95 % bootstrap interval, every ratio one of medians in one process with a
paired-bootstrap interval. Measurements are stored by :func:`evaluation.stored.memo` (keyed
by this module's code and everything it imports, the libraries and the machine;
``--no-cache`` measures them again; the report lists them among the cached analyses).
"""
from __future__ import annotations

import dataclasses
import os
import time

import numpy as np
from shadebench.evaluation.runner.frames import scaled_budget_s

FRAME_SCENES = ("sphere-med", "sphere-high")
BIG_SUBDIVISIONS = (5, 6, 7, 8)


def _cached(name: str, quick: bool, make, log):
    """``make()``, or its value stored by an earlier run (:func:`evaluation.stored.memo`:
    keyed by the code of this module and everything it imports, the libraries, the machine;
    ``report --no-cache`` measures it again; the report lists it among the cached analyses)."""
    from shadebench.evaluation.stored import memo
    return memo(f"performance-{name}", __name__, (bool(quick), "v6"), make, log=log)


def frame_comparison(quick: bool, log=print) -> dict:
    """:func:`evaluation.benchmarks.frame.frame_benchmark_pooled` at one thread on each frame
    scene (as ``shadebench bench frame`` runs it: 5 fresh processes pooled; the quick report 2)."""
    from shadebench.evaluation.benchmarks.frame import PROCESSES, frame_benchmark_pooled
    return {s: frame_benchmark_pooled(s, threads=1, processes=2 if quick else PROCESSES,
                                      quick=quick, repeats=7 if quick else 15, log=log)
            for s in FRAME_SCENES}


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


def thread_scaling(quick: bool, log=print) -> list:
    """Both venues at 1 .. cpu_count threads, each thread count in 3 fresh processes pooled."""
    from shadebench.evaluation.benchmarks.frame import frame_benchmark_pooled
    rows = []
    for n in range(1, (os.cpu_count() or 1) + 1):
        log(f"[report] performance: frame at {n} thread(s)")
        res = frame_benchmark_pooled("sphere-high", threads=n, processes=3, quick=quick,
                                     repeats=11, log=log)
        for r in res["rows"]:
            rows.append({"threads": n, "venue": r["label"], "median_ms": r["median_ms"],
                         "low_ms": r["low_ms"], "high_ms": r["high_ms"], "alone_ms": r["alone_ms"],
                         "nmse": r["nmse"]})
    return rows


def big_scenes(quick: bool, log=print) -> dict:
    """Raster pass of icospheres of growing size; the refusal of one that cannot fit."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    from shadebench.core.memory import SceneTooLarge, check_spec, frame_bytes
    from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster
    from shadebench.evaluation.timing import bootstrap_interval
    base = get_scene("sphere-high", quick)

    def sphere(s):
        return dataclasses.replace(base, name=f"icosphere-{s}", objects=(dataclasses.replace(
            base.objects[0], geometry={"kind": "icosphere", "subdivisions": s}),))
    rows = []
    for s in BIG_SUBDIVISIONS[:2] if quick else BIG_SUBDIVISIONS:
        spec = sphere(s)
        t0 = time.perf_counter()
        scene = SceneArrays.from_spec(spec, scene_meshes(spec))
        build_s = time.perf_counter() - t0
        prepare_raster(scene)
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            r = prepare_raster(scene)
            times.append(time.perf_counter() - t0)
        med = float(np.median(times))
        rows.append({"subdivisions": s, "triangles": len(scene.positions),
                     "kept after culling": len(r.positions), "mesh + arrays s": round(build_s, 2),
                     "raster ms": 1e3 * med,
                     "raster 95 % interval ms": "{:.1f}-{:.1f}".format(*(1e3 * x for x in bootstrap_interval(times)[1:])),
                     "ns per triangle": 1e9 * med / len(scene.positions),
                     "estimated GiB": frame_bytes(len(scene.positions), *spec.resolution) / 2 ** 30})
        del scene, r
        from shadebench.core import geometry
        geometry._MESH_CACHE.pop(spec.hash, None)
    try:
        check_spec(sphere(12))
        refusal = "not refused (this machine has the memory)"
    except SceneTooLarge as e:
        refusal = str(e)
    return {"rows": rows, "refusal": refusal}


def skip_savings(quick: bool, repeats: int = 11) -> dict:
    """Shading-pass time of phong where the scene needs less: ``ks = 0`` (the specular
    function is skipped) against the same scene with ``ks`` as in the corpus, and a
    directional light (no distance, square root or attenuation) against the point light;
    interleaved rounds (:mod:`evaluation.timing`), ratios of medians with 95 % intervals."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.scenes import Light
    from shadebench.evaluation.runner.frames import prepare, time_interleaved
    from shadebench.renderer.registry import get_method
    base = get_scene("sphere-med", quick)
    ob = base.objects[0]
    variants = {
        "corpus (ks 0.5, point light)": base,
        "ks = 0": dataclasses.replace(base, name="sphere-med-ks0", objects=(dataclasses.replace(
            ob, material=dataclasses.replace(ob.material, ks=0.0)),)),
        "directional light": dataclasses.replace(base, name="sphere-med-dir", lights=(
            Light("directional", (-2.5, -3.0, -3.5), (1.4, 1.4, 1.4)),)),
    }
    from shadebench.evaluation.runner.frames import _call
    from shadebench.evaluation.timing import bootstrap_interval, calibration_job, interleaved
    m = get_method("phong")
    preps = {k: prepare(v) for k, v in variants.items()}
    outs = {k: np.zeros((p.raster.height, p.raster.width, 3)) for k, p in preps.items()}
    base = "corpus (ks 0.5, point light)"
    t = interleaved({k: (lambda k=k: _call(m, preps[k], outs[k])) for k in preps},
                    [(k, base) for k in preps if k != base], min_rounds=repeats,
                    max_rounds=4 * repeats + 1, precision=0.03, budget_s=scaled_budget_s(15.0), warmup=1,
                    calibration=calibration_job())
    rows = []
    for k in preps:
        ms = [1e3 * x for x in t.times[k]]
        med, lo, hi = bootstrap_interval(ms)
        r = t.ratios.get((k, base))
        rows.append({"scene": k, "phong shading ms": med, "95 % interval ms": f"{lo:.3g}-{hi:.3g}",
                     "time / corpus": r.median if r else 1.0,
                     "95 % interval": f"{r.low:.3g}-{r.high:.3g}" if r else ""})
    return {"rows": rows}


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
          "Timings on this machine, which may be shared with other work: medians with 95 %"
          " bootstrap intervals, ratios with paired-bootstrap intervals (robust to the load,"
          " unlike the absolute times; the frame ratio is the median of the rounds' own"
          " ratios, the other tables' the ratio of medians); the frame and thread tables pool several"
          " fresh processes, the other tables are one process's. Every thesis-claim timing elsewhere in this report is"
          " single-threaded; only the thread-scaling table below uses more threads.", ""]
    try:
        frames = _cached("frames", quick, lambda: frame_comparison(quick, log), log)
        # a process per thread count: the full report only (the quick one stays quick)
        scaling = None if quick else _cached("threads", quick, lambda: thread_scaling(quick, log), log)
        from shadebench.evaluation.benchmarks.frame import glsl_specular_benchmark_cached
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
               " band, the same image and ids; raster ms = the part before the fused pass; on"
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
               " `pow` is llvmpipe's float32 exp2(n log2 x). Timed in blocks of"
               f" {any_frame['block']} frames per venue ({any_frame['discard']} dropped at a"
               " block's start: the other venue's traces in the caches), the venues' blocks"
               " alternating, and each venue alone; ms = median of the block medians (95 %"
               " interval); ratio = the median over the rounds of time(shadebench) /"
               " time(llvmpipe) of the round's two blocks (<= 1: shadebench at least as fast;"
               " the two blocks of a round, moments apart, share much of the host's state, and"
               " the round's ratio cancels what they share), 95 % interval by a bootstrap of the rounds; beside it"
               " the ratio of the two venues' median blocks (the figure before 2026-12-22,"
               " which moves with how many of each venue's blocks fell into the host's slow"
               " states). The headline is against the faster shader. Each scene is measured in"
               f" {any_frame.get('processes', 1)} fresh processes one after another, pooled"
               " (medians of all block medians; intervals by a two-level bootstrap: processes,"
               " then their rounds), since one process's interval leaves out the spread"
               " between processes; each process's own headline is listed below the table."
               " NMSE against the Mitsuba reference shows that all render the same image."
               f" The timing processes' environment (variables that change timings): "
               f"{_environment_text(any_frame.get('environment'))}.", ""]
        rows = []
        for sc in FRAME_SCENES:
            res = frames[sc]
            for r in res["rows"]:
                row = {"scene": sc, "venue": r["label"], "ms": r["median_ms"],
                       "95 % interval ms": f"{r['low_ms']:.2f}-{r['high_ms']:.2f}", "alone ms": r["alone_ms"],
                       "raster ms": r.get("raster_median_ms", ""), "NMSE": r["nmse"],
                       "mismatch px": r["coverage_mismatch"]}
                rows.append(row)
        md += _table(rows, list(rows[0]), {"ms": ".2f", "alone ms": ".2f", "raster ms": ".2f",
                                           "NMSE": ".2e"}) + [""]
        ratio_rows = []
        for sc in FRAME_SCENES:
            res = frames[sc]
            for sb, vs in res["ratios"].items():
                for g, x in vs.items():
                    om = x.get("of_medians")
                    ratio_rows.append({"scene": sc, "shadebench": sb, "llvmpipe": g, "ratio": x["ratio"],
                                       "95 % interval": f"{x['low']:.3f}-{x['high']:.3f}",
                                       "ratio of medians": (f"{om['ratio']:.3f} ({om['low']:.3f}-"
                                                            f"{om['high']:.3f})" if om else "")})
        md += _table(ratio_rows, list(ratio_rows[0]), {"ratio": ".3f"}) + [""]
        heads = [f"{sc}: {frames[sc]['headline']['ratio']:.3f} (95 %"
                 f" {frames[sc]['headline']['low']:.3f}-{frames[sc]['headline']['high']:.3f}) against"
                 f" {frames[sc]['headline']['vs']}" for sc in FRAME_SCENES]
        md += ["**Headline** (shadebench `phong` / the faster llvmpipe shader, one thread): "
               + "; ".join(heads) + ".", ""]
        for sc in FRAME_SCENES:
            per = frames[sc].get("per_process", [])
            if per:
                md += [f"{sc}, each process's headline: " + "; ".join(
                    f"{p['headline']['ratio']:.3f} ({p['headline']['low']:.3f}-"
                    f"{p['headline']['high']:.3f})" for p in per) + ".", ""]
        for sc in FRAME_SCENES:
            prof = [f"{r['label']} " + " ".join(f"{x:.2f}" for x in r["by_position_ms"])
                    for r in frames[sc]["rows"] if r.get("by_position_ms")]
            if prof:
                md += [f"{sc}, frame ms by position in a block (each process's median over its"
                       " rounds, then the median over the processes;"
                       f" the first {frames[sc]['discard']} are dropped: the other venues' traces"
                       " wear off there): " + "; ".join(prof) + ".", ""]
        md += [frame_target_line(frames), ""]
        md += ["### Frame time against thread count (sphere-high)", "",
               "Each thread count in 3 fresh processes, pooled (llvmpipe reads `LP_NUM_THREADS` once);"
               " shadebench's raster pass in bands of rows, its shading pass in runs of"
               " triangles (the same image at every count); at one thread shadebench's frame"
               " is the fused frame (`renderer/fused_frame.py`), at more the two-pass one, so"
               " the step from 1 to 2 threads includes the change of frame.", ""]
        if scaling:
            md += _table(scaling, ["threads", "venue", "median_ms", "low_ms", "high_ms", "alone_ms", "nmse"],
                         {"median_ms": ".2f", "low_ms": ".2f", "high_ms": ".2f", "alone_ms": ".2f",
                          "nmse": ".2e"}) + [""]
            _scaling_plot(scaling, img_dir / "perf-threads.png")
            md += ["![frame time vs threads](img/perf-threads.png)", ""]
        else:
            md += ["(measured in the full report only: `shadebench report`, or `shadebench"
                   " bench frame --threads N`)", ""]
        from shadebench.evaluation.benchmarks.frame import glsl_ratio
        md += ["### The chapter-2 speed claims in GLSL (llvmpipe, one thread)", "",
               f"{gl_name}: each B* function in the fragment shader; median frame ms over the"
               " chapter-2 scenes' rounds; `none` is the diffuse-only shader (the frame"
               " without a specular function); `b0-exp2` writes pow as exp2(n log2 x).", ""]
        from shadebench.evaluation.benchmarks.frame import GLSL_SCENES
        from shadebench.renderer.glsl import GLSL_BASELINE, GLSL_SPECULAR
        funcs = [GLSL_BASELINE] + list(GLSL_SPECULAR)
        grows = []
        for f in funcs:
            row = {"function": f}
            for sc in GLSL_SCENES:
                row[sc] = float(np.median(glsl_times[sc][f]))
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
           " shading pass, interleaved):", ""]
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
