"""Report section for the reference kinds (``references/kinds.py``): what each kind answers,
its render time and noise, the checks of the ``gi`` mapping, the error budget (method error
vs ``local``, mesh error Phong vs ``surface``, what the local model omits ``local`` vs ``gi``,
edge sampling vs ``aa``; coverage mismatches counted separately), the NMSE-against-``surface``
column family for every method, the dense-mesh convergence series, Mach bands under both
definitions, and the animated (dynamic-mode) comparison."""
from __future__ import annotations

import math

from shadebench.core.stage_times import part

import numpy as np
import pandas as pd

ANIMATION_FRAMES = 12


def _fmt(v, f=".2e"):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, f)


def _direct_term_check(specs):
    """NMSE of the gi scene's direct term without visibility against ``local``, per scene."""
    from shadebench.evaluation.metrics import nmse
    from shadebench.references.kinds import gi_direct_dict, load, render_kind
    mi = load(lambda *_: None)
    worst = 0.0
    for spec in specs:
        loc = render_kind(spec, "local", log=lambda *_: None)
        img = np.array(mi.render(mi.load_dict(gi_direct_dict(mi, spec)), spp=1), dtype=np.float64)
        worst = float(np.maximum(worst, nmse(img[..., :3], loc.rgb, loc.alpha > 0.5)))  # NaN stays NaN
    return worst


def build(img_dir, quick: bool, claim_results: dict, log=print, records_df=None):
    """The report section for the reference kinds: (markdown lines, HTML lines), its figures written
    to ``img_dir``; ``records_df`` (the report's records) gives the repeats of its local scores."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.analysis import error_budget as budget
    from shadebench.evaluation.animate import animate, comparison_frames
    from shadebench.evaluation.analysis.mach_table import mach_table
    from shadebench.references.kinds import DEFAULT_SPP, GI_MAX_DEPTH
    from shadebench.renderer.registry import get_method, methods

    log("[report] reference kinds: references, budget, convergence, animation")
    # the textured scenes (chapter 4) have only the local and aa kinds: the error budget
    # needs all four, so this section covers the untextured corpus and says so
    all_specs = [get_scene(n, quick) for n in scene_names()]
    specs = [s for s in all_specs if "texture" not in s.provides]
    textured = [s.name for s in all_specs if "texture" in s.provides]
    with part("references of every kind (gi rendered here)"):
        refs = budget.reference_records(specs, log=log)
    times = refs.dropna(subset=["render_s"]).groupby("kind").render_s.agg(["median", "sum", "count"])
    gi_rows = refs[refs.kind == "gi"].set_index("scene")
    with part("gi direct-term check (a render per scene)"):
        direct = _direct_term_check(specs)
    energy = budget.energy_table()
    violators = energy[~energy.conserves]

    all_methods = list(methods().values())
    from shadebench.evaluation.runner.frames import default_repeats
    # the report's own repeats (also a --repeats N), so the local scores are its records
    repeats = (int(records_df.repeats.iloc[0]) if records_df is not None and len(records_df)
               and "repeats" in records_df else default_repeats(quick))
    with part("error budget (every method scored against 4 kinds)"):
        table = budget.error_budget(all_methods, specs, repeats, log=log)
    vs_surface = table.pivot(index="scene", columns="method", values="vs_surface").loc[[s.name for s in specs]]
    surf_mismatch = table.pivot(index="scene", columns="method", values="surface_mismatch").loc[vs_surface.index]
    per_scene = table.drop_duplicates("scene").set_index("scene")[
        ["mesh_error", "mesh_error_interior", "mesh_mismatch", "omission", "omission_interior",
         "gi_noise", "gi_mismatch"]].loc[vs_surface.index]
    per_scene["noise / omission"] = per_scene.gi_noise / per_scene.omission
    unresolved = per_scene.index[per_scene["noise / omission"] > 0.1].tolist()
    in_budget = [m.name for m in methods().values() if "error-budget" in m.tags]
    chosen = table[table.method.isin(in_budget)].set_index(["scene", "method"])[
        ["method_error", "vs_surface", "surface_mismatch", "mesh_error", "omission", "gi_noise",
         "vs_aa_silhouette", "aa_mismatch"]]
    (img_dir.parent / "budget.csv").write_text(table.to_csv(index=False))

    with part("dense-mesh convergence series (torus, bumpy)"):
        series = pd.concat([budget.convergence_series(s, quick, log=log) for s in ("torus", "bumpy")])
    phong_surface = table[table.method == "phong"].set_index("scene").vs_surface
    series_effect = []
    for scene, grp in series.groupby("scene"):
        own = float(grp[grp.estimated].nmse_vs_finest.iloc[0])
        ph = float(phong_surface.get(scene, math.nan))
        ch = grp.phong_change.dropna().to_numpy()
        ratio = ch[-2] / ch[-1] if len(ch) >= 2 and ch[-1] > 0 else math.nan
        remaining = ch[-1] / (ratio - 1) if ratio > 1 else math.nan
        series_effect.append({"scene": scene, "finest triangles": int(grp.triangles.max()),
                              "finest's error (extrapolated)": own, "Phong vs surface": ph,
                              "Phong's NMSE, last relative change": float(ch[-1]),
                              "remaining relative change (geometric extrapolation)": remaining,
                              "3 digits hold": bool(remaining < 0.005),
                              "worst-case relative effect 2√(e/NMSE)": 2 * math.sqrt(own / ph) if ph > 0 else math.nan})
    series_effect = pd.DataFrame(series_effect).set_index("scene")

    # Mach bands: both definitions
    mach_rows = []
    for ref in ("local", "surface"):
        with part(f"Mach table against {ref}"):
            t = mach_table(quick, methods=("flat", "gouraud", "phong"), reference=ref)
        t80 = t[t.triangles == 80].groupby("method").score.agg(["median", "max"])
        for m, r in t80.iterrows():
            mach_rows.append({"reference": ref, "method": m, "median JND (80 tri)": r["median"],
                              "max JND (80 tri)": r["max"]})
    mach_tab = pd.DataFrame(mach_rows).set_index(["method", "reference"]).sort_index()
    mach_res = claim_results.get("C-MACH")

    # animations (always at the quick resolution: the committed report stays small)
    from PIL import Image
    anims = []
    animations = [(m.name, scene, mode) for m in methods().values() for scene, mode in m.animations]
    with part(f"{len(animations)} animations ({ANIMATION_FRAMES} frames each, quick scenes)"):
        for mname, scene, mode in animations:
            res = animate(get_method(mname), get_scene(scene, True), ANIMATION_FRAMES, mode,
                          repeats=3, log=lambda *_: None)
            strips = [Image.fromarray(s) for s in comparison_frames(res)]
            path = img_dir / f"anim-{mname}-{scene}-{mode}.png"
            strips[0].save(path, save_all=True, append_images=strips[1:], duration=120, loop=0)
            anims.append((mname, scene, mode, path.name, res["summary"]))
    anim_tab = pd.DataFrame([{"method": a[0], "scene": a[1], "mode": a[2],
                              **{k: a[4].get(k) for k in ("nmse_median", "flicker_median",
                                                          "flicker_rel_median", "sa_flip_rate_mean",
                                                          "fps_median", "fps_iqr")}}
                             for a in anims]).set_index("method")

    gi_noise_max = float(gi_rows.noise_nmse.max()) if len(gi_rows) else math.nan
    md = ["## Reference kinds and the error budget", "",
          "Every score says which reference it used (`--reference local|surface|gi|aa`; the"
          " tables above use `local`). This section covers the untextured corpus; the textured"
          f" scenes ({', '.join(textured) or 'none'}) have only the `local` and `aa` kinds. `local`: the same local model on the same mesh, one sample"
          " at each pixel centre (the method's own approximation error). `surface`: the smooth"
          " object the mesh approximates: Mitsuba's analytic sphere, analytic cylinder plus two"
          " disks, and for the torus and the bumpy sphere a dense mesh of the same recipe (its"
          " convergence below). `gi`: a path tracer (shadows and interreflection, max depth"
          f" {GI_MAX_DEPTH}, next-event estimation to every light) with the local model's lobes"
          " made a BSDF (model / π, light intensities × π), importance-sampled (mixture of"
          " cosine and lobe sampling; chi-square and white-furnace tests); the ambient term"
          " `ka kd A` is kept, unoccluded, at the first hit, so `local` vs `gi` is exactly the"
          " shadows and interreflection a local model omits. Camera rays through the pixel"
          f" centres; {DEFAULT_SPP['gi']} samples per pixel in each of two independent renders"
          " (seeds 1, 2), averaged; the noise is their difference. `aa`: the local model on a"
          " 16×16 sub-pixel grid with a box filter (silhouettes, edge antialiasing).", "",
          f"- gi direct term without visibility vs `local`: max NMSE {direct:.1e} over the corpus"
          " (float32 rounding of the π factors: the mapping is exact).",
          f"- gi noise (expected NMSE of the averaged reference against the converged one): max"
          f" {_fmt(gi_noise_max)} over the corpus; per scene beside the omission it qualifies below.",
          "- energy conservation of the gi lobes (max directional albedo over viewing angles and"
          " channels): " + ("every corpus material conserves energy." if violators.empty else
                            "**not conserved** for " + "; ".join(
                                f"{r.scene} ({r.model} n={r.n:g}, kd {r.kd}, ks {r.ks:g}): albedo"
                                f" {r.max_albedo:.3f}" for r in violators.itertuples())
                            + " (Blinn's unnormalised low-exponent lobe; the gi images of that"
                            " scene overstate interreflection)."), "",
          "### Reference render time per kind (s, the run that made each cache entry; Mitsuba's"
          f" thread pool, {int(refs.threads.max()) if refs.threads.notna().any() else '?'} threads)", "",
          times.rename(columns={"median": "median per scene", "sum": "corpus total",
                                "count": "scenes"}).to_markdown(floatfmt=".2f"), "",
          "### Per scene: the mesh's own error and what the local model omits", "",
          "`mesh_error` = NMSE(Phong, surface); `omission` = NMSE(local, gi); `gi_noise` its"
          " noise; `*_mismatch` = pixels covered in only one of the two images (silhouette"
          " differences, not in the NMSE).", "",
          per_scene.to_markdown(floatfmt=".2e"), "",
          ("Where noise / omission > 0.1 (" + ", ".join(unresolved) + ") the gi reference does not"
           " resolve the omission: it is of the order of the noise or below (single convex objects:"
           " only the terminator's self-shadowing); elsewhere the omission is resolved."
           if unresolved else "The omission is resolved (noise < 0.1 × omission) on every scene.")
          + (" A noise of 0 means the estimator has no variance on that scene: the lights are"
             " sampled deterministically at the first hit and every bounce escapes or is absorbed"
             " (single convex objects), so the two renders agree bit for bit."
             if (per_scene.gi_noise == 0).any() else ""), "",
          "### Error budget, selected methods (all methods: `budget.csv`)", "",
          "`method_error` = NMSE(method, local); `vs_surface` = NMSE(method, surface) (what a"
          " viewer of the smooth object sees); `vs_aa_silhouette` = NMSE on the silhouette"
          " pixels against the 16×16 `aa` reference.", "",
          chosen.to_markdown(floatfmt=".2e"), "",
          "### NMSE against the `surface` reference, every method", "",
          vs_surface.to_markdown(floatfmt=".2e"), "",
          "Coverage mismatch against `surface`: "
          + ("the same for every method (the shared raster pass), the `mesh_mismatch` column above."
             if (surf_mismatch.nunique(axis=1) <= 1).all() else "per method:\n\n"
             + surf_mismatch.to_markdown(floatfmt=".0f")), "",
          "### Dense-mesh convergence of the `surface` kind", "",
          "NMSE of each level against the finest (the finest's own error extrapolated from the"
          " last ratio); `phong_nmse` = the scene's Phong image against each level and"
          " `phong_change` its relative change from the previous level; extrapolating the changes"
          " geometrically gives how far the reported mesh error is still from the smooth"
          " object's (`remaining`): its 3 digits hold when that is < 0.005. The worst case (errors"
          " fully correlated, Cauchy-Schwarz) is 2 √(e / NMSE).", "",
          series.to_markdown(index=False, floatfmt=".2e"), "", series_effect.to_markdown(floatfmt=".2e"), "",
          "### Mach bands against `local` (original definition) and `surface` (C-MACH now)", "",
          mach_tab.to_markdown(floatfmt=".3g"), ""]
    if mach_res is not None:
        var = mach_res.measured.get("variant_local_reference", {})
        md += [f"C-MACH against `surface`: **{mach_res.verdict}** (ranking"
               f" {', '.join(mach_res.measured.get('ranking', [])[:3])}); against `local`:"
               f" **{var.get('verdict')}** (ranking {', '.join(var.get('ranking', [])[:3])}). "
               + ("The verdict changes with the reference." if var.get("verdict") != mach_res.verdict
                  else "The verdict does not change with the reference; what changes is that"
                       " Phong now has bands of its own (above)."), ""]
    md += ["### Dynamic mode (animated, 128 px, one revolution)", "",
           "Per frame a scene spec of its own and its own reference; strip = method | reference |"
           " |error| × 10. `flicker` = Σ(ΔI − ΔR)² / ΣR² over consecutive frames, `flicker_rel` ="
           " Σ(ΔI − ΔR)² / ΣΔR²; `sa_flip_rate` = share of triangles visible in both frames whose"
           " SA mode changes; fps = 1000 / (shading + raster ms), single-threaded.", "",
           anim_tab.to_markdown(floatfmt=".3g"), ""]
    md += [f"![{a[0]} {a[1]} {a[2]}](img/{a[3]})" for a in anims] + [""]

    f3 = lambda v: _fmt(v)  # noqa: E731
    html = ["<h2>Reference kinds and the error budget</h2>",
            f"<p>gi direct term without visibility vs local: max NMSE {direct:.1e}; gi noise max"
            f" {_fmt(gi_noise_max)}; energy: {'all conserve' if violators.empty else ', '.join(violators.scene + ' n=' + violators.n.astype(str)) + ' do not conserve'}</p>",
            "<h3>Reference render time per kind (s)</h3>", times.to_html(float_format=lambda v: f"{v:.2f}", border=0, classes="t"),
            "<h3>Per scene: mesh error, omission, gi noise</h3>", per_scene.to_html(float_format=f3, border=0, classes="t"),
            "<h3>Error budget (selected methods)</h3>", chosen.to_html(float_format=f3, border=0, classes="t"),
            "<h3>NMSE against surface</h3>", vs_surface.to_html(float_format=f3, border=0, classes="t"),
            "<h3>Dense-mesh convergence</h3>", series.to_html(float_format=f3, border=0, classes="t", index=False),
            series_effect.to_html(float_format=f3, border=0, classes="t"),
            "<h3>Mach bands: local vs surface reference</h3>", mach_tab.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t"),
            "<h3>Dynamic mode</h3>", anim_tab.to_html(float_format=lambda v: f"{v:.3g}", border=0, classes="t"),
            "<div class='row'>"]
    html += [f"<figure><img src='img/{a[3]}' style='width:auto'><figcaption>{a[0]} on {a[1]}, {a[2]}:"
             " method | reference | error ×10</figcaption></figure>" for a in anims]
    html.append("</div>")
    return md, html
