"""Report section for thesis chapters 2-3 beyond the specular term: normal computation
(V0-V5, S3), accelerated shading (S1, S2, S5), structure-adaptive shading (SA) and the
combination (C-COMB): time against error with the Pareto front, the normals-only venue,
the stability tables, SA's decision maps, and the claims.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shadebench.reporting.plots import interval_bars, pareto, time_error_axes

FAMILIES = ("classic", "normals", "accelerated", "adaptive")
MODE_COLOURS = np.array([[0.85, 0.2, 0.15], [0.95, 0.75, 0.2], [0.3, 0.6, 0.9], [0.5, 0.5, 0.5]])



def chapter_claims() -> tuple:
    """This chapter's claims, from their registrations (``register_claim(..., chapter=3)``)."""
    from shadebench.evaluation.claims.claim_registry import claims
    return tuple(claims(chapter=3))

def _scatter(df, scene, path):
    import matplotlib.pyplot as plt
    sel = df[df.scene == scene].set_index("method")
    front = pareto(sel, "time_ms", "nmse_plot")
    fig, ax = plt.subplots(figsize=(8.5, 5))
    for fam, grp in sel.groupby("family"):
        pts = ax.scatter(grp.time_ms, grp.nmse_plot, s=18, label=fam)
        interval_bars(ax, grp.time_ms, grp.time_ms_low, grp.time_ms_high, grp.nmse_plot,
                      color=pts.get_facecolor()[0])
    time_error_axes(ax, sel, front, scene, "shading time, ms (median, bar: 95 % interval)", 5.5, 0.8)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(lw=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return front


def build(img_dir, quick: bool, records_df: pd.DataFrame, claim_results: dict, log=print):
    """The report section for chapters 2-3: (markdown lines, HTML lines), its figures written to
    ``img_dir``, from the runner's records and the claims' results."""
    import matplotlib.pyplot as plt

    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.evaluation.claims.shading_claims import normals_venue
    from shadebench.evaluation.analysis.stability import error_growth, extreme_cases
    from shadebench.renderer.shading.adaptive import sa_modes

    df = records_df[records_df.family.isin(FAMILIES)].copy()
    df["nmse_plot"] = df.nmse.clip(lower=1e-12)
    df["speedup_vs_phong"] = df.speedup  # same timing run (evaluation/runner/records.py)

    log("[report] chapters 2-3: time against error")
    fronts = {}
    for scene in ("sphere-med", "sphere-low", "exponents"):
        fronts[scene] = _scatter(df, scene, img_dir / f"ch3-pareto-{scene}.png")
    med = df[df.scene == "sphere-med"].set_index("method")
    med_tab = pd.DataFrame({"family": med.family, "time ms": med.time_ms,
                            "95 % interval ms": [f"{lo:.3g}-{hi:.3g}" for lo, hi in zip(med.time_ms_low, med.time_ms_high)],
                            "speed-up vs phong": med.speedup_vs_phong, "NMSE": med.nmse,
                            "on Pareto front": fronts["sphere-med"]}).sort_values("time ms")
    speed = df.pivot(index="method", columns="scene", values="speedup_vs_phong")
    nm = df.pivot(index="method", columns="scene", values="nmse")

    log("[report] chapters 2-3: normals venue, stability")
    nb = normals_venue(quick)  # the same run the claims read
    nb_scene = nb.attrs["scenes"][0]  # the table: the first scene, the only one timed in both dtypes
    nt = nb[nb.scene == nb_scene].pivot(index="method", columns="dtype", values="ns")
    for d in ("float64", "float32"):
        nt[f"V0/method ({d})"] = nt.loc["V0", d] / nt[d]
    growth = error_growth()
    extremes = extreme_cases()

    log("[report] chapters 2-3: SA decision maps")
    maps = []
    for scene in ("sphere-low", "sphere-med", "exponents", "torus"):
        prep = prepare(get_scene(scene, quick))
        mode = sa_modes(prep.scene, prep.raster, 2e-3, 0.05, 0.004)
        ids = prep.raster.ids
        img = np.ones(ids.shape + (3,))
        img[ids >= 0] = MODE_COLOURS[mode[ids[ids >= 0]]]
        plt.imsave(img_dir / f"ch3-sa-{scene}.png", img)
        counts = np.bincount(mode, minlength=4)
        area = np.bincount(mode[ids[ids >= 0]], minlength=4) / max((ids >= 0).sum(), 1)
        maps.append({"scene": scene, "full": f"{counts[0]} ({area[0]:.0%})",
                     "diffuse": f"{counts[1]} ({area[1]:.0%})", "Gouraud": f"{counts[2]} ({area[2]:.0%})",
                     "flat": f"{counts[3]} ({area[3]:.0%})"})
    maps_tab = pd.DataFrame(maps).set_index("scene")

    v1_tab, v1_text = _v1_fits(nm)
    v0 = df[df.method == "v0-span"].speedup.dropna()
    v0_text = (f"{v0.min():.2f}-{v0.max():.2f}x (median {v0.median():.2f}x over {len(v0)} scenes)"
               if len(v0) else "n/a (not timed)")
    log("[report] chapters 2-3: speed-up against triangle size")
    size_md, size_html = _size_section(img_dir, quick, log)
    sa_text = _sa_local_light(nm)

    rows = [{"claim": c, "verdict": claim_results[c].verdict, "measured": claim_results[c].measured,
             "definition": claim_results[c].definition, "detail": claim_results[c].detail}
            for c in chapter_claims() if c in claim_results]
    claims_tab = pd.DataFrame(rows).set_index("claim") if rows else None

    md = ["## Chapters 2-3: normals, accelerated and structure-adaptive shading", "",
          "Methods of the `normals`, `accelerated` and `adaptive` families (`shadebench list"
          " methods`), each a compiled span kernel (`renderer/shading/span_kernels.py`,"
          " `renderer/shading/intensity_kernels.py`, `renderer/shading/adaptive.py`), shaded in"
          " batches by the same staged code as `phong` (equal implementation effort; each"
          " batched kernel equals its pixel-at-a-time oracle bit for bit, tested). Speed-ups are"
          " the measurement engine's estimates t(phong) / t(method) of the shading pass, each"
          " from the engine run the method was timed in with `phong` (95 % intervals over the"
          " timing processes in the claims and the main table); `v0-span` is the classic"
          " normal computation through the V-methods' span kernel: the span formulation"
          " computes and normalises the two end normals of every span and steps the strategy"
          f" along it; measured here it runs at {v0_text} of `phong`'s speed; compare V"
          " methods with it (the claims' same-kernel ratio) for the strategy's own effect.", "",
          "### Time against error on sphere-med (1 280 triangles, the medium-detail object)", "",
          med_tab.to_markdown(floatfmt=".3g"), "",
          "![pareto sphere-med](img/ch3-pareto-sphere-med.png)", "",
          "![pareto sphere-low](img/ch3-pareto-sphere-low.png) ![pareto exponents](img/ch3-pareto-exponents.png)", "",
          "### Speed-up against phong, every scene", "", speed.to_markdown(floatfmt=".3g"), "",
          "### NMSE, every scene", "", nm.to_markdown(floatfmt=".2e"), "",
          "### V1: the printed fits of 1/sqrt(2+z) against the minimax fits", "", v1_text, "",
          v1_tab.to_markdown(floatfmt=".3g"), "",
          f"### Normal computation alone (ns per normal over {nb_scene}'s "
          f"{nb.attrs['spans'][nb_scene]} spans, {nb.attrs['normals'][nb_scene]} normals;"
          f" V2 at tolerance {nb.attrs['v2_tolerance']:g})", "",
          nt.to_markdown(floatfmt=".3g"), "",
          "### Stability: max angle error (degrees) against span length, end normals 30 deg apart", "",
          "Reference: the exact curve each method approximates (normalised lerp; the great circle"
          " for V4; V1's exact dichotomy; V3's direct evaluation for its forward differences).", "",
          growth.to_markdown(floatfmt=".2e"), "",
          "Extreme inputs (equal, nearly equal, nearly opposite, opposite, back-facing end normals;"
          " spans of 0-4096 pixels; every parameter): all outputs finite.", "",
          extremes.to_markdown(floatfmt=".3g"), "",
          "### SA decisions (triangles, and share of covered pixels): red full, yellow diffuse"
          " per pixel, blue Gouraud, grey flat", "", maps_tab.to_markdown(), "",
          " ".join(f"![SA {s}](img/ch3-sa-{s}.png)" for s in maps_tab.index), "", sa_text, "",
          *size_md]
    from shadebench.evaluation.claims.claim_registry import claims
    from shadebench.reporting.claims_section import claims_html, claims_md
    if claims_tab is not None:
        md += ["### Chapters 2-3 claims", ""] + claims_md(claims(), claim_results, chapter_claims(), details=False) + [""]
    fmt = lambda v: f"{v:.3g}"  # noqa: E731
    html = ["<h2>Chapters 2-3: normals, accelerated and structure-adaptive shading</h2>",
            "<h3>Time against error, sphere-med</h3>", med_tab.to_html(float_format=fmt, border=0, classes="t"),
            "<img src='img/ch3-pareto-sphere-med.png'><img src='img/ch3-pareto-sphere-low.png'>"
            "<img src='img/ch3-pareto-exponents.png'>",
            "<h3>Speed-up against phong</h3>", speed.to_html(float_format=fmt, border=0, classes="t"),
            "<h3>NMSE</h3>", nm.to_html(float_format=lambda v: f"{v:.2e}", border=0, classes="t"),
            "<h3>V1: printed against minimax fits of 1/sqrt(2+z)</h3>", f"<p>{v1_text}</p>",
            v1_tab.to_html(float_format=fmt, border=0, classes="t"),
            "<h3>Normal computation alone (ns per normal)</h3>", nt.to_html(float_format=fmt, border=0, classes="t"),
            "<h3>Stability (max angle error, degrees)</h3>", growth.to_html(float_format=lambda v: f"{v:.2e}", border=0, classes="t"),
            extremes.to_html(float_format=fmt, border=0, classes="t"),
            "<h3>SA decisions</h3>", maps_tab.to_html(border=0, classes="t"),
            "".join(f"<img src='img/ch3-sa-{s}.png' width=256>" for s in maps_tab.index),
            f"<p>{sa_text}</p>", *size_html]
    if claims_tab is not None:
        html += ["<h3>Chapters 2-3 claims</h3>", claims_html(claims(), claim_results, chapter_claims())]
    return md, html


def _fit_table() -> dict:
    """V1's fit parameter (``renderer.shading.normals.V1_*``) -> (label, coefficients, highest
    power first), as ``normals._inv_sqrt_2pz`` evaluates them."""
    from shadebench.renderer.shading import normals as N
    return {N.V1_CHEBYSHEV_QUADRATIC: ("printed quadratic (C-V1b)", (0.014, -0.119, 0.681)),
            N.V1_CHEBYSHEV_LINEAR: ("printed linear (C-V1a)", (-0.07, 0.64)),
            N.V1_MINIMAX_QUADRATIC: ("minimax quadratic on [1.4, 2]", N.MINIMAX_QUADRATIC),
            N.V1_MINIMAX_LINEAR: ("minimax linear on [1.4, 2]", N.MINIMAX_LINEAR)}


def _v1_fits(nm: pd.DataFrame):
    """The four fits of V1's normalising factor: error at z = 2, max error on [1.4, 2], and
    the measured NMSE (why the printed quadratic is 1 000x worse than the linear)."""
    from shadebench.renderer.shading import normals
    from shadebench.renderer.registry import get_method, tagged
    fits = _fit_table()
    z = np.linspace(*normals.MINIMAX_RANGE, 20001)
    rows = []
    for method in tagged("v1-fit"):  # the methods' fits (MethodInfo.params["param_value"])
        label, c = fits[get_method(method).params["param_value"]]
        rows.append({"method": method, "fit": label,
                     "value at z = 2 (exact 0.5)": float(np.polyval(c, 2.0)),
                     "rel. error at z = 2, %": 100 * (2 * float(np.polyval(c, 2.0)) - 1),
                     "max rel. error on [1.4, 2], %": 100 * float(np.abs(np.polyval(c, z) * np.sqrt(2 + z) - 1).max()),
                     **{f"NMSE {s}": nm.loc[method, s] if method in nm.index and s in nm.columns else np.nan
                        for s in ("sphere-med", "sphere-low", "torus")}})
    tab = pd.DataFrame(rows).set_index("method")
    get = lambda m: tab.loc[m, "NMSE sphere-med"]  # noqa: E731
    text = ("The thesis's error figures (0.12 %, 0.004 %) are those of the minimax fits of"
            " 1/sqrt(2+z) on z in [1.4, 2] (pairs of normals up to ~91 degrees apart;"
            " recomputed by linear programming in tests/renderer/test_normals.py), and its printed"
            " coefficients are them rounded to 2-3 digits. What decides the image is the error"
            " at z = 2, where nearly parallel normals put most dichotomy levels, because every"
            " level multiplies the previous level's (already scaled) normals by the fit and the"
            " bias compounds: the printed quadratic gives"
            f" {tab.loc['v1-dichotomy', 'value at z = 2 (exact 0.5)']:.4f} there"
            f" ({tab.loc['v1-dichotomy', 'rel. error at z = 2, %']:+.2f} %) and has NMSE"
            f" {get('v1-dichotomy'):.2e} on sphere-med, the printed linear fit gives exactly"
            f" 0.5 and has {get('v1-dichotomy-linear'):.2e}, although its maximum error is larger."
            " The minimax fits confirm it: the minimax quadratic (error at z = 2"
            f" {tab.loc['v1-dichotomy-minimax', 'rel. error at z = 2, %']:+.4f} %) has"
            f" {get('v1-dichotomy-minimax'):.2e}, the minimax linear fit, whose equioscillating"
            f" error is largest at the end z = 2 ({tab.loc['v1-dichotomy-minimax-linear', 'rel. error at z = 2, %']:+.3f} %),"
            f" {get('v1-dichotomy-minimax-linear'):.2e}. So C-V1b's printed digits, not the"
            " dichotomy, make `v1-dichotomy` the worst V method; a fit for the dichotomy should"
            " be exact at z = 2.")
    return tab, text


def _sa_local_light(nm: pd.DataFrame) -> str:
    """SA with a local light and viewer, with the measured NMSE of this run."""
    vals = {s: nm.loc["sa-adaptive", s] for s in ("near", "cylinder")
            if "sa-adaptive" in nm.index and s in nm.columns}
    got = ", ".join(f"{s} {v:.2e}" for s, v in vals.items())
    return ("SA's decision rule takes H and L constant over a triangle (distant light and"
            " viewer). With a point light and a near camera they move by tens of degrees over"
            " a long or large triangle: sampling H at the centroid and vertices only missed"
            " highlights inside the `near` scene's receding side strips and a point light's"
            " diffuse gradient over the `cylinder`'s flat caps (the code before the fix:"
            " docs/measurements.md). The classification now bounds"
            " N.H over the triangle by the angle the vertices' H span around the centroid's,"
            " and takes the diffuse range with L and 1/d^2 at every vertex"
            f" (`renderer/shading/adaptive.py`); measured now: {got or 'not in this run'}. The cost is"
            " more triangles in full mode on such scenes (the decision table above).")


SIZE_TEXT = ("The thesis's speed figures are for \"an average triangle\". The span methods pay a"
             " set-up per span and save per pixel, so their speed-up depends on the span length:"
             " icospheres of three densities at several resolutions, every point's methods timed"
             " with `phong` in one run of the measurement engine (`shadebench sweep`, one worker"
             " so the timed work runs alone), speed-up against `phong` with its 95 % interval,"
             " the dashed line the venue's ceiling"
             " (`phong` / `flat`, the floor that only walks the spans and writes the pixels).")


def _size_section(img_dir, quick: bool, log=print):
    """The speed-up-against-span-length figure and table, or why it is missing."""
    from shadebench.evaluation.analysis import size_curve as sc
    try:
        curve = sc.size_curve(quick)
    except Exception as e:  # noqa: BLE001 - dask missing or a worker died: shown, not hidden
        msg = f"Speed-up against triangle size: not measured ({type(e).__name__}: {e})."
        return [f"### Speed-up against triangle size", "", msg, ""], [f"<p>{msg}</p>"]
    methods = [m for m in sc.counted_methods() if m != "phong"]
    sc.plot(curve, methods, img_dir / "ch3-speedup-vs-span.png", "speed-up against mean span length")
    tab = curve[curve.method != "phong"].pivot_table(index="method", columns="task", values="speedup")
    spans = curve.drop_duplicates("task").set_index("task").pixels_per_span
    tab = tab[sorted(tab.columns, key=lambda t: spans[t])]
    tab.columns = [f"{t} ({spans[t]:.1f} px/span)" for t in tab.columns]
    md = ["### Speed-up against triangle size (mean pixels per span)", "", SIZE_TEXT, "",
          "![speed-up vs span](img/ch3-speedup-vs-span.png)", "", tab.to_markdown(floatfmt=".3g"), ""]
    html = ["<h3>Speed-up against triangle size</h3>", f"<p>{SIZE_TEXT}</p>",
            "<img src='img/ch3-speedup-vs-span.png'>",
            tab.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t")]
    return md, html
