"""Report section for thesis chapter 4 (perspective-correct colour, normals, textures):
time against error with the Pareto front per textured scene, counted operations per pixel,
error maps (affine swimming, subdivision seams, constant-depth lines without the fix), the
P1-P3 colour and normal methods, and the claims C-P1, C-P4, C-P5."""
from __future__ import annotations

import numpy as np
import pandas as pd

from shadebench.reporting.plots import interval_bars, pareto, time_error_axes

TEXTURED = ("checker-plane", "checker-plane-bilinear", "textured-cube", "textured-cube-nearest",
            "textured-sphere", "textured-sphere-nearest")
PERSPECTIVE_SCENES = ("near", "cylinder", "sphere-low", "torus")


def _variants() -> list:
    """The chapter's methods with each parameter set they declare besides their defaults
    (``MethodInfo.variants``), e.g. ``tex-subdivide[k=4]``."""
    from shadebench.renderer.registry import methods
    return [m.with_params(**p) for m in methods().values() if m.chapter == 4 for p in m.variants]


def _maps() -> list:
    """(file stem, scene, method, what it shows) of every error map the chapter's methods
    declare (``MethodInfo.figures``)."""
    import re
    from shadebench.renderer.registry import methods
    out = []
    for m in methods().values():
        for scene, params, what in (m.figures if m.chapter == 4 else ()):
            shown = m.with_params(**params)
            out.append(("ch4-" + re.sub(r"[^a-z0-9]+", "-", shown.label.lower()).strip("-"), scene, shown, what))
    return out



def chapter_claims() -> tuple:
    """This chapter's claims, from their registrations (``register_claim(..., chapter=4)``)."""
    from shadebench.evaluation.claims.claim_registry import claims
    return tuple(claims(chapter=4))

def _srgb(rgb):
    c = np.clip(rgb, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def _scatter(sel, scene, path):
    import matplotlib.pyplot as plt
    sel = sel.set_index("method")
    front = pareto(sel, "time_ms", "nmse_plot")
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.scatter(sel.time_ms, sel.nmse_plot, s=18)
    interval_bars(ax, sel.time_ms, sel.time_ms_low, sel.time_ms_high, sel.nmse_plot, color="C0")
    time_error_axes(ax, sel, front, scene,
                    "shading time, ms (median, bar: 95 % interval; uv pass + shading)", 6, 0.85)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return front


def _p1_plot(path):
    import matplotlib.pyplot as plt

    from shadebench.renderer.texture import perspective_math as pm
    mu = np.geomspace(1 / 50, 50, 200)
    num = np.array([pm.p1_numerical_max(m, 20001)[0] for m in mu])
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.semilogx(mu, np.abs(num), "k-", lw=2.5, alpha=0.4, label="dense numerical max")
    ax.semilogx(mu, np.abs(pm.p1_max_difference(mu)), "C0--", label="derived (√μ−1)/(√μ+1)")
    with np.errstate(invalid="ignore"):
        ax.semilogx(mu, np.abs(pm.p1_printed(mu)), "C3:", label="printed √μ(√μ−1)²/(√μ−1)")
    ax.set_ylim(0, 1.2)
    ax.set_xlabel("μ = z_B / z_A")
    ax.set_ylabel("max |I_linear − I_correct| / |I_B − I_A|")
    ax.legend(fontsize=7)
    ax.grid(lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def variant_records(quick: bool, log=print, keep_images: bool = False) -> list:
    """The records of the chapter's texture variants (:func:`_variants`) on the textured
    scenes. Scoring a new pair times the scene's cached pairs again with it (one timing run
    per scene), so the report calls this before it reads the main table for its tables and
    ``results.csv``: they then hold the times of the run the variants were timed in (called
    after, a rerun's tables would differ from the first run's with nothing measured again)."""
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner import score
    from shadebench.evaluation.runner.frames import default_repeats
    specs = [get_scene(n, quick) for n in TEXTURED]
    variants = _variants()
    return score(variants, specs, repeats=default_repeats(quick), keep_images=keep_images, log=log)


def build(img_dir, quick: bool, records_df: pd.DataFrame, claim_results: dict, log=print):
    """The report section for chapter 4: (markdown lines, HTML lines), its figures written to
    ``img_dir``; texture methods' scores, times and counted operations, error maps and the claims."""
    df = records_df
    import matplotlib.pyplot as plt

    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner import score
    from shadebench.evaluation.runner.frames import default_repeats
    from shadebench.evaluation.claims.perspective_claims import counts, times
    from shadebench.references.render import render_reference

    log("[report] chapter 4: perspective-correct colour, normals and textures")
    extra = variant_records(quick, log, keep_images=True)
    images = {(r["scene"], r["method"]): r.pop("image") for r in extra}
    base = df[df.scene.isin(TEXTURED) & (df.family == "texture")]
    tex = pd.concat([base, pd.DataFrame(extra)], ignore_index=True)
    tex["nmse_plot"] = tex.nmse.clip(lower=1e-12)

    md = ["## Chapter 4: perspective-correct colour, normals and textures (P1-P5)", "",
          "Textured scenes: the diffuse reflectance is `kd T(u, v)`; Mitsuba renders the same"
          " texels through its `bitmap` texture (`raw`, same filter and wrap, row 0 at v = 0,"
          " checked with an asymmetric texture in `tests/renderer/test_textures.py`), sampled at the"
          " same pixel centres. Texture methods light per pixel (exact normals) and differ only"
          " in how `(u, v)` is found; untextured methods skip textured scenes.", "",
          "### Time against error (texture methods, Pareto front dashed)", ""]
    html = ["<h2>Chapter 4: perspective-correct colour, normals and textures</h2>"]
    nm = tex.pivot_table(index="method", columns="scene", values="nmse")[list(TEXTURED)]
    for name in TEXTURED:
        sel = tex[tex.scene == name][["method", "time_ms", "time_ms_low", "time_ms_high", "nmse_plot"]]
        front = _scatter(sel, name, img_dir / f"ch4-pareto-{name}.png")
        md += [f"![{name}](img/ch4-pareto-{name}.png)", "",
               f"Pareto front on {name}: {', '.join(front[front].index)}", ""]
        html.append(f"<img src='img/ch4-pareto-{name}.png'>")
    md += ["#### NMSE against Mitsuba", "", nm.to_markdown(floatfmt=".2e"), ""]
    html.append(nm.to_html(float_format=lambda v: f"{v:.2e}", border=0, classes="t"))
    tl = df[df.scene.isin(TEXTURED) & (df.family == "texture-lighting")]
    if len(tl):
        tl = tl.pivot_table(index="method", columns="scene", values="nmse")
        md += ["#### Texture x lighting: chapter 2-3 methods on the textured scenes", "",
               "`<method>+tex`: the method's diffuse part times `kd T(u, v)` (exact uv) plus its"
               " specular part; NMSE against Mitsuba (the lighting method's own error; times"
               " not comparable, three passes):", "", tl.to_markdown(floatfmt=".2e"), ""]
        html.append(tl.to_html(float_format=lambda v: f"{v:.2e}", border=0, classes="t"))

    c = counts(quick)
    ops = c.pivot_table(index="method", columns="scene",
                        values="div_per_pixel")[list(c.scene.unique())]
    per = c.groupby("method")[["div_per_pixel", "mul_per_pixel", "add_per_pixel",
                               "div_per_span"]].mean()
    holes = c.dropna(subset=["holes"]).set_index(["method", "scene"])[["lines", "holes", "doubles"]]
    md += ["### Operations per pixel, counted by the running kernels", "",
           "Counting build of `renderer/texture/uv_kernels.py`: every division, multiplication and"
           " addition on texture coordinates increments a counter as it executes (per pixel,"
           " per span, per triangle; totals divided by the pixels of the spans).", "",
           "Divisions per pixel (all phases):", "", ops.to_markdown(floatfmt=".3f"), "",
           "Mean over the scenes (per pixel; divisions per span separately):", "",
           per.to_markdown(floatfmt=".3f"), "",
           "Constant-depth lines: lines, holes (visible pixels no line reached), doubles"
           " (extra visits):", "", holes.to_markdown(floatfmt=".0f"), ""]
    html += [ops.to_html(float_format=lambda v: f"{v:.3f}", border=0, classes="t"),
             per.to_html(float_format=lambda v: f"{v:.3f}", border=0, classes="t"),
             holes.to_html(border=0, classes="t")]

    t = times(quick)
    tt = t.pivot_table(index="method", columns=["venue", "scene"], values="time_ms")
    md += ["### Texturing time by venue, ms (the measurement engine's per-job figure)", "",
           "`uv`: the method's texture-coordinate pass; `texturing`: that and the texel fetch"
           " (unlit); `render`: the lit pass. Each time is the geometric mean over the timing"
           " processes of each process's median, the jobs timed in a new random order every"
           " round.", "", tt.to_markdown(floatfmt=".3f"), ""]
    html.append(tt.to_html(float_format=lambda v: f"{v:.3f}", border=0, classes="t"))

    # error maps
    maps = _maps()
    md += ["### Error maps (|I - I_ref|, sRGB-encoded image above, error below)", "",
           "| " + " | ".join(w for _, _, _, w in maps) + " |", "|" + "---|" * len(maps)]
    row_img, row_err, figures = [], [], []
    for stem, scene, shown, what in maps:
        label = shown.label
        spec = get_scene(scene, quick)
        ref = render_reference(spec, log=log)
        img = images.get((spec.name, label))
        if img is None:
            recs = score([shown], [spec], repeats=default_repeats(quick),
                         keep_images=True, log=log)
            img = recs[0]["image"]
        if img is None:  # the method failed on this scene (reliability section)
            log(f"[chapter4] {label} on {spec.name} failed: no error map")
            row_img.append(f"**{label} failed on {spec.name}** (reliability section)")
            row_err.append("no error map")
            figures.append(f"<figure><figcaption><b>{label} failed on {spec.name}</b> "
                           f"(reliability section): no error map. {what}</figcaption></figure>")
            continue
        step = 2 if img.shape[0] > 256 else 1
        plt.imsave(img_dir / f"{stem}.png", _srgb(img[::step, ::step]))
        err = np.abs(img - ref.rgb).max(axis=-1)
        err[~(ref.alpha > 0.5)] = 0
        plt.imsave(img_dir / f"{stem}-error.png", err[::step, ::step], cmap="inferno", vmin=0,
                   vmax=0.5)
        row_img.append(f"![](img/{stem}.png)")
        row_err.append(f"![](img/{stem}-error.png)")
        figures.append(f"<figure><img src='img/{stem}.png'><img src='img/{stem}-error.png'>"
                       f"<figcaption>{what}</figcaption></figure>")
    md += ["| " + " | ".join(row_img) + " |", "| " + " | ".join(row_err) + " |", "",
           "Error scale 0-0.5 (inferno).", ""]
    html.append("<div class='row'>" + "".join(figures) + "</div>")

    # P1-P3: colour and normals on untextured scenes
    _p1_plot(img_dir / "ch4-p1.png")
    pn = df[df.family == "perspective"]
    pn_tab = pn.pivot_table(index="method", columns="scene", values="nmse")
    pn_tab = pn_tab[[s for s in pn_tab.columns if any(s.startswith(p) for p in PERSPECTIVE_SCENES)]]
    md += ["### P1-P3: perspective-correct intensities and normals", "",
           "P1: the derived maximum of the screen-linear error and the printed form:", "",
           "![P1](img/ch4-p1.png)", "",
           "P2 uses the corrected factor `s(u) = u / (mu - u (mu - 1))` (the printed"
           " `u / (mu - u (1 - mu))` gives `1 / (2 mu - 1)` at `u = 1`, a pole at `mu = 1/2`);"
           " quadratic and cubic approximations interpolate `s` at `u = 0, 1/2, 1` and"
           " `u = 0, 1/3, 2/3, 1`. P3 with the printed `sigma` is unit length by construction;"
           " it equals the perspective map of the *chord* parameter applied to the spherical"
           " angle (`tests/renderer/test_perspective.py`). NMSE against Mitsuba:", "",
           pn_tab.to_markdown(floatfmt=".2e"), ""]
    html += ["<img src='img/ch4-p1.png'>",
             pn_tab.to_html(float_format=lambda v: f"{v:.2e}", border=0, classes="t")]

    md += ["### Findings (printed formulas against the derivations)", "",
           "- P1: the printed maximum `√μ(√μ−1)²/(√μ−1)` reduces to `√μ(√μ−1)`, which exceeds"
           " the whole intensity range for μ > 2.62; the derived maximum is"
           " `(√μ−1)/(√μ+1)` at `u* = √μ/(√μ+1)` (tested against a dense numerical maximum).",
           "- P2: the printed factor `u/(μ − u(1 − μ))` is `1/(2μ − 1)` at `u = 1` (and has a"
           " pole at μ = 1/2); the factor meeting `s(1) = 1` is `u/(μ − u(μ − 1))`, which the"
           " methods use.",
           "- P3: the printed σ gives unit normals and the right end points; it is the"
           " perspective map of the chord parameter applied to the spherical angle, not the"
           " exact perspective-correct slerp (`--param sigma=exact`); the two differ by the NMSE"
           " in the table above.",
           "- P4: the abstract does not print the recurrences; the ones implemented follow from"
           " the invariance of the cross-ratio (`s = n/d`, `n += W_B`, `d += W_B − W_A`). They"
           " need one division per pixel plus two per span: half of Heckbert's two-division form"
           " only on long spans, and no fewer than the reciprocal form (`tex-perspective`).",
           "- P5: on a ground plane seen without camera roll the rows are lines of constant"
           " depth, so `tex-subdivide` and `tex-constant-z` are exact on `checker-plane`; elsewhere"
           " the texture is sampled on the line, up to half a pixel from the pixel centre.", ""]
    rows = []
    for cid in chapter_claims():
        res = claim_results.get(cid)
        if res is None:
            continue
        rows.append({"claim": cid, "verdict": res.verdict, "summary": res.summary,
                     "definition": res.definition, "detail": res.detail})
    if rows:
        ct = pd.DataFrame(rows).set_index("claim")
        md += ["### Claims", "", ct.to_markdown(), ""]
        html.append(ct.to_html(border=0, classes="t"))
    return md, html
