"""Report section for chapter 6's Mach-band table (C-MACH): the metric, its validation, the
table by colour, density and method, the ranking, images and score maps, the density
threshold plot, agreement with FLIP, and the claim."""
from __future__ import annotations

import numpy as np

from shadebench.core.stage_times import part


def build(img_dir, quick: bool, claim_results: dict, log=print):
    """The report section for chapter 6's Mach-band table and C-MACH: (markdown lines, HTML lines),
    its figures written to ``img_dir``."""
    import matplotlib.pyplot as plt

    from shadebench.evaluation.analysis import mach_bands as mach
    from shadebench.core.corpus import COLOURS
    from shadebench.evaluation.analysis.mach_table import (THRESHOLD_JND, density_threshold, flip_agreement,
                                       mach_images, mach_table, ranking, pixels_per_degree)

    log("[report] chapter 6: Mach bands")
    with part("Mach table against surface (every method, 5 colours, 7 densities)"):
        table = mach_table(quick, reference="surface")  # the local-reference variant: references_section.py
    piv = table.pivot_table(index=["method", "triangles"], columns="colour", values="score")
    piv = piv[list(COLOURS)]
    classic = piv.loc[["flat", "gouraud", "phong"]]
    per_method = table[table.triangles == 80].pivot_table(index="method", columns="colour",
                                                          values="score")[list(COLOURS)]
    rank = ranking(table)
    thresholds = density_threshold(table)
    with part("agreement with FLIP"):
        flip = flip_agreement(quick)

    fig, ax = plt.subplots(figsize=(7, 4))
    g = table[table.method == "gouraud"]
    for colour, rgb in COLOURS.items():
        sel = g[g.colour == colour].sort_values("triangles")
        c = np.clip(np.array(rgb) / 0.8 * 0.85, 0, 1) if colour != "white" else (0.4, 0.4, 0.4)
        ax.loglog(sel.triangles, sel.score, "o-", color=c, label=colour)
    ax.axhline(THRESHOLD_JND, color="k", ls="--", lw=0.8)
    ax.set_xlabel("triangles per sphere")
    ax.set_ylabel("Gouraud Mach-band visibility, JND")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(img_dir / "ch6-density.png", dpi=120)
    plt.close(fig)

    # images and score maps of the 80-triangle colours scene
    with part("images and score maps"):
        for spec, ref, prep, images in mach_images(quick, ("flat", "gouraud", "phong"), "surface"):
            if prep.triangles // len(spec.objects) != 80:
                continue
            covered = (prep.raster.ids >= 0) & (ref.alpha > 0.5)
            for method in ("flat", "gouraud", "phong"):
                img = images[method].astype(np.float64)
                plt.imsave(img_dir / f"ch6-{method}.png", mach.srgb_encode(img))
                _, bmap = mach.visibility(img, ref.rgb, prep.raster.ids, covered, pixels_per_degree(60.0, spec))
                plt.imsave(img_dir / f"ch6-{method}-map.png", np.clip(bmap, 0, 4), cmap="magma", vmin=0, vmax=4)

    res = claim_results.get("C-MACH")
    md = ["## Chapter 6: Mach bands by surface colour (C-MACH)", "",
          "Metric (`evaluation/analysis/mach_bands.py`, full formula and literature in its docstring): the"
          " method's image minus the smooth Mitsuba reference (the `surface` kind: analytic"
          " spheres, so Phong's own bands count; the original definition against `local` is"
          " the stated variant in the reference-kinds section), in CIELAB L*; a difference of"
          " Gaussians (lateral inhibition; centre 0.04 deg, surround 3x, 60 pixels per degree"
          " for the 512-px images) gives the band response, suppressed where the error is an"
          " edge (a step) rather than a ridge (a slope break); sampled on the pixels adjacent to"
          " triangle edges, away from the silhouette; score = 99th percentile per sphere, in"
          " JND (1 ΔE76). Validated on synthetic stimuli (`tests/evaluation/test_mach.py`): it grows with"
          " the slope break, is 0 for smooth ramps and the reference, rates a step of the same"
          " contrast below 5 % of the break, is translation invariant; a plain DoG fails that"
          " step test.", "",
          f"Agreement with FLIP (LDR, per sphere, flat/Gouraud/Phong): Spearman"
          f" {flip['spearman']} over {flip['points']} spheres ({flip['note']}).", "",
          "### Flat, Gouraud, Phong: score (JND) by colour and triangles per sphere", "",
          classic.to_markdown(floatfmt=".3g"), "",
          "### Every registered method, 80-triangle spheres", "", per_method.to_markdown(floatfmt=".3g"), "",
          f"**Ranking (Gouraud, 80 triangles): {', '.join(rank)}**; the thesis names white,"
          " yellow and violet as the most visible.", "",
          "### Density at which Gouraud's bands fall below one JND", "",
          "| colour | triangles per sphere |", "|---|---|"]
    md += [f"| {c} | {v if v is not None else '> 1280'} |" for c, v in thresholds.items()]
    md += ["", "![density](img/ch6-density.png)", "",
           "Images and band maps (80 triangles; map scale 0-4 JND):", "",
           "| flat | Gouraud | Phong |", "|---|---|---|",
           "| ![](img/ch6-flat.png) | ![](img/ch6-gouraud.png) | ![](img/ch6-phong.png) |",
           "| ![](img/ch6-flat-map.png) | ![](img/ch6-gouraud-map.png) | ![](img/ch6-phong-map.png) |", ""]
    if res is not None:
        md += ["### Claim C-MACH", "", f"- {res.summary}", f"- definition: {res.definition}",
               f"- detail: {res.detail}", ""]
    fmt = lambda v: f"{v:.3g}"  # noqa: E731
    html = ["<h2>Chapter 6: Mach bands by surface colour</h2>",
            f"<p>FLIP agreement: Spearman {flip['spearman']} ({flip['points']} spheres)</p>",
            classic.to_html(float_format=fmt, border=0, classes="t"),
            per_method.to_html(float_format=fmt, border=0, classes="t"),
            f"<p><b>Ranking (Gouraud, 80 triangles): {', '.join(rank)}</b></p>",
            "<img src='img/ch6-density.png'><div class='row'>"]
    html += [f"<figure><img src='img/ch6-{m}.png'><img src='img/ch6-{m}-map.png'><figcaption>{m}"
             "</figcaption></figure>" for m in ("flat", "gouraud", "phong")]
    html.append("</div>")
    if res is not None:
        from shadebench.evaluation.claims.claim_registry import claims
        from shadebench.reporting.claims_section import claims_html
        html.append(claims_html(claims(), claim_results, ("C-MACH",)))
    return md, html
