"""Report section for thesis chapter 2: the specular approximations B1-B8.

Error table (function x measure, thesis figure beside it), curves and max-error plots,
operation counts, kernel timings (throughput / latency, float64 / float32, SIMD), render
timings and NMSE, the exponents-scene image grid, and the chapter's claim verdicts.
"""
from __future__ import annotations

import pandas as pd



def chapter_claims() -> tuple:
    """This chapter's claims, from their registrations (``register_claim(..., chapter=2)``)."""
    from shadebench.evaluation.claims.claim_registry import claims
    return tuple(claims(chapter=2))

def build(img_dir, quick: bool, claim_results: dict, log=print) -> tuple[list, list]:
    """(markdown lines, html fragments) of the section; images written into ``img_dir``."""
    from shadebench.evaluation.analysis.specular_errors import (error_table, plot_curves, plot_max_error,
                                              summary, worst)
    from shadebench.evaluation.benchmarks.specular_speed import render_benchmark
    from shadebench.evaluation.claims.specular_claims import kernel_venue
    from shadebench.renderer.shading.specular import FUNCTIONS

    log("[report] chapter 2: error analysis")
    df = error_table()
    errs = summary(df)
    for key in ("b8k2", "b8k3"):  # eta is undefined at n = 1: worst case over n >= 2
        for col in ("rel_half", "rel_inflection", "abs_half", "abs_bloom", "abs_whole",
                    "rms_whole", "excess_bloom"):
            errs.loc[key, col] = worst(df, key, col, 2, 1000)[0]
    err_tab = pd.DataFrame({
        "ID": errs["thesis ID"], "thesis figure": [FUNCTIONS[k].thesis_error for k in errs.index],
        "max rel % (cos^n>=1/2)": 100 * errs.rel_half,
        "max rel % (to inflection)": 100 * errs.rel_inflection,
        "max abs (epicentre)": errs.abs_half, "max abs (blooming)": errs.abs_bloom,
        "RMS (0..pi/2)": errs.rms_whole, "excess light % (blooming)": 100 * errs.excess_bloom})
    plot_curves(img_dir / "ch2-curves.png")
    plot_max_error(df, img_dir / "ch2-max-error-half.png", "rel_half")
    plot_max_error(df, img_dir / "ch2-max-error-inflection.png", "rel_inflection")

    from shadebench.evaluation.benchmarks.specular_speed import operation_counts
    ops = pd.DataFrame({k: operation_counts(k) for k in FUNCTIONS}).T
    ops.insert(0, "ID", [f.thesis_id for f in FUNCTIONS.values()])

    log("[report] chapter 2: kernel benchmark")
    kb = kernel_venue()  # the run C-B7d reads
    kt = kb[kb.venue != "copy"].pivot_table(index="function", columns=["dtype", "venue"], values="ns")
    kt.columns = [f"{v} ns ({d})" for d, v in kt.columns]
    simd = kb[kb.venue == "throughput"].pivot(index="function", columns="dtype", values="simd_ops")
    simd.columns = [f"SIMD ops ({d})" for d in simd.columns]
    kern = kt.join(simd)
    for d in ("float64", "float32"):
        for v in ("throughput", "latency"):
            col = f"{v} ns ({d})"
            kern[f"Schlick/f {v} ({d})"] = kern.loc["b1", col] / kern[col]
    kern = kern.drop(index="copy", errors="ignore")
    copy_ns = {d: float(kb[(kb.function == "copy") & (kb.dtype == d)].ns.iloc[0]) for d in ("float64", "float32")}

    log("[report] chapter 2: render benchmark")
    rb = render_benchmark(quick)
    rt = rb[rb.dtype == "float64"].pivot(index="function", columns="scene", values="time_ms")
    rn = rb[rb.dtype == "float64"].pivot(index="function", columns="scene", values="nmse")
    r32 = rb[rb.dtype == "float32"].pivot(index="function", columns="scene", values="time_ms")
    render_ratio = (rt.loc["b0"] / rt).median(axis=1).rename("pow/f (median over scenes)").to_frame()
    render_ratio["Schlick/f (median)"] = (rt.loc["b1"] / rt).median(axis=1)
    render_ratio["float32 pow/f (median)"] = (r32.loc["b0"] / r32).median(axis=1)

    glsl_md, glsl_html = _glsl_table(quick, rb, log)

    claims_rows = []
    for cid in chapter_claims():
        res = claim_results.get(cid)
        if res is not None:
            claims_rows.append({"claim": cid, "verdict": res.verdict, "measured": res.measured,
                                "definition": res.definition, "detail": res.detail})
    claims_tab = pd.DataFrame(claims_rows).set_index("claim") if claims_rows else None

    md = ["## Chapter 2: approximations of the specular term cos^n (B1-B8)", "",
          "Coefficients derived from the conditions the thesis states (`renderer/shading/specular.py`);"
          " each function is compiled into the same Phong kernel in place of `pow`"
          " (methods `phong-bX`). Errors: worst case over n in [1, 1000] (B8: [2, 1000]),"
          " γ sampled densely per zone (`evaluation/analysis/specular_errors.py`).", "",
          "### Error against cos^n", "", err_tab.to_markdown(floatfmt=".4g"), "",
          "![curves](img/ch2-curves.png)", "",
          "![max error, half](img/ch2-max-error-half.png) ![max error, inflection](img/ch2-max-error-inflection.png)", "",
          "### Operation count per evaluation (after per-material set-up)", "",
          "Counted in the LLVM IR Numba compiles for each function (float64; every branch"
          " counted once, e.g. B5's cubic and rational; `select` = branch-free choices);"
          " transcendental calls (pow, log2, acos, cos) would be table look-ups in the thesis's"
          " hardware form.", "",
          ops.to_markdown(), "",
          "### Kernel speed (ns per value; the measurement engine's per-job figure)", "",
          f"Inputs over the epicentre at n = 30 (`evaluation/benchmarks/specular_speed.py`); timed by the"
          f" measurement engine in {kb.attrs.get('processes', 1)} fresh timing processes, every round"
          " a new random order: per job the geometric mean over the processes of each process's"
          " median, with its Student-t 95 % interval over the processes. Copy-only floor:"
          f" {copy_ns['float64']:.3f} ns (float64), {copy_ns['float32']:.3f} ns (float32)."
          " SIMD ops: packed arithmetic instructions in the throughput loop's assembly (0 ="
          " not vectorised: the transcendental functions have no vector form here).", "",
          kern.to_markdown(floatfmt=".3g"), "",
          "### In the renderer: shading-pass time (ms, float64) and NMSE against Mitsuba", "",
          rt.to_markdown(floatfmt=".3g"), "", rn.to_markdown(floatfmt=".3e"), "",
          "Speed-up ratios (same runs):", "", render_ratio.to_markdown(floatfmt=".3g"), "",
          *glsl_md,
          "Image grid of the `exponents` scene for every function: see the `exponents` entry of"
          " the image gallery below (each `phong-bX` beside its error heat map).", ""]
    from shadebench.evaluation.claims.claim_registry import claims
    from shadebench.reporting.claims_section import claims_html, claims_md
    if claims_tab is not None:
        md += ["### Chapter 2 claims", ""] + claims_md(claims(), claim_results, chapter_claims(), details=False) + [""]
    html = ["<h2>Chapter 2: approximations of the specular term</h2>",
            "<h3>Error against cos^n</h3>", err_tab.to_html(float_format=lambda v: f"{v:.4g}", border=0, classes="t"),
            "<img src='img/ch2-curves.png' style='max-width:100%'><br>",
            "<img src='img/ch2-max-error-half.png'><img src='img/ch2-max-error-inflection.png'>",
            "<h3>Operation count</h3>", ops.to_html(border=0, classes="t"),
            f"<h3>Kernel speed (ns per value)</h3><p>copy floor {copy_ns['float64']:.3f} / {copy_ns['float32']:.3f} ns</p>",
            kern.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t"),
            "<h3>Render time (ms) and NMSE</h3>", rt.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t"),
            rn.to_html(float_format=lambda v: f"{v:.3e}", border=0, classes="t"),
            render_ratio.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t"), *glsl_html]
    if claims_tab is not None:
        html += ["<h3>Chapter 2 claims</h3>", claims_html(claims(), claim_results, chapter_claims())]
    return md, html


def _glsl_table(quick: bool, rb: pd.DataFrame, log) -> tuple[list, list]:
    """The B functions as GLSL method files beside their Numba versions: per function the
    worst-scene NMSE of each against the same reference, the GLSL / Numba NMSE ratio (median
    over the scenes), and each one's speed against its own venue's Phong (Numba: t(phong) /
    t(phong-bX), median over the scenes of the render benchmark; GLSL: the GLSL venue's
    t(b0) / t(bX), median with its 95 % interval)."""
    from shadebench.evaluation.benchmarks.frame import glsl_beside_numba, glsl_ratio, glsl_specular_benchmark_cached
    from shadebench.renderer.glsl import GLUnavailable
    from shadebench.renderer.shading.specular import FUNCTIONS
    head = ["### The B functions in GLSL beside their Numba versions", ""]
    log("[report] chapter 2: the B functions as GLSL files")
    try:
        gdf = glsl_beside_numba(quick)
        times, gl_name = glsl_specular_benchmark_cached(quick)
    except GLUnavailable as e:
        line = f"GLSL venue unavailable here ({e}): not measured."
        return head + [line, ""], [f"<h3>The B functions in GLSL</h3><p>{line}</p>"]
    nb = rb[rb.dtype == "float64"].set_index(["function", "scene"])
    t64 = rb[rb.dtype == "float64"].pivot(index="function", columns="scene", values="time_ms")
    rows = []
    for key, f in FUNCTIONS.items():
        g = gdf[gdf.function == key].set_index("scene")
        failed = g[g.status != "ok"]
        r = glsl_ratio(times, "b0", key) if key != "b0" else None
        gl_nmse = g.nmse.where(g.status == "ok")
        nb_nmse = nb.loc[key].nmse.reindex(g.index)
        rows.append({"ID": f.thesis_id, "function": key,
                     "GLSL file": f"renderer/glsl_methods/{key}.glsl",
                     "NMSE Numba (worst scene)": float(nb_nmse.max(skipna=False)),  # a failed scene: NaN
                     "NMSE GLSL (worst scene)": float(gl_nmse.max()) if failed.empty else float("nan"),
                     "NMSE GLSL / Numba (median)": float((gl_nmse / nb_nmse).median(skipna=False)) if key != "b0" else float("nan"),
                     "Numba t(phong)/t (median)": float((t64.loc["b0"] / t64.loc[key]).median()),
                     "GLSL t(b0)/t (median)": r["median"] if r else float("nan"),
                     "GLSL 95 %": f"{r['low']:.3g}-{r['high']:.3g}" if r else "baseline",
                     "failed": "; ".join(f"{sc}: {x}" for sc, x in failed.failure.items())})
    tab = pd.DataFrame(rows).set_index("function")
    if not tab.failed.any():
        tab = tab.drop(columns="failed")
    text = (f"Each B function is a GLSL method file of the specular form (`float specular(float x,"
            f" float n)`, the form a user's file has), scored by the runner like any method on"
            f" the scenes above: NMSE against the same reference as its Numba `phong-bX` (float32"
            f" on the GL device, float64 in Numba; b0's NMSE is the float32 rounding alone). Time:"
            f" Numba's is the render benchmark's t(phong) / t(phong-bX); GLSL's is {gl_name}'s"
            f" t(b0.glsl) / t(bX.glsl), one thread, from the GLSL venue (the engine's median over"
            f" the scenes, 95 % interval; the performance section gives its frame times).")
    md = head + [text, "", tab.to_markdown(floatfmt=".3g"), ""]
    html = ["<h3>The B functions in GLSL beside their Numba versions</h3>", f"<p>{text}</p>",
            tab.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t")]
    return md, html
