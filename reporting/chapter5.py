"""Report section for chapter 5 (thesis section L): lines, circles, second-order curves and
antialiasing scored against the exact pixel coverage: the scores of every primitive method,
accuracy against speed (Pareto front), zoomed crops beside the exact coverage and the error,
intensity profiles across a line, the L10 crack maps, the Mitsuba cross-check and the
claims."""
from __future__ import annotations

import numpy as np

from shadebench.reporting.plots import interval_bars, pareto_front

CROP = (slice(None), slice(None))



def chapter_claims() -> tuple:
    """This chapter's claims, from their registrations (``register_claim(..., chapter=5)``)."""
    from shadebench.evaluation.claims.claim_registry import claims
    return tuple(claims(chapter=5))

def build(img_dir, quick: bool, claim_results: dict, log=print):
    """The report section for chapter 5: (markdown lines, HTML lines), its figures written to
    ``img_dir``; primitive methods scored and timed, crops, profiles, crack maps and the claims."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
    from shadebench.evaluation.runner.primitive_scores import crack_map, score_primitives
    from shadebench.evaluation.benchmarks.primitive_speed import circle_benchmark
    from shadebench.evaluation.claims.line_claims import line_runs
    from shadebench.references.coverage import reference_coverage
    from shadebench.renderer.registry import PRIMITIVE, methods as registered_methods

    log("[report] chapter 5: lines, circles, curves")
    methods = list(registered_methods(PRIMITIVE).values())
    specs = [get_primitive_set(n, quick) for n in primitive_set_names()]
    recs = score_primitives(methods, specs, repeats=3 if quick else 5, log=lambda *a: None,
                            keep_fragments=True)
    df = pd.DataFrame([{k: v for k, v in r.items() if k != "fragments_data"} for r in recs])
    cols = ["scene", "method", "status", "failure", "rms_coverage_error", "max_abs_coverage_error", "intensity_error",
            "endpoint_error", "ns_per_pixel", "unsupported"]  # ns_per_pixel: the draw call (set venue)
    table = df[cols].copy()
    for c in ("missed_pixels", "doubled_pixels", "rms_intensity_error"):
        if c in df:
            table[c] = df[c]
    table = table.set_index(["scene", "method"])

    # accuracy vs speed, every method in one venue (the set venue: one draw call per
    # primitive, as the peers can only be called) so that the Pareto front compares like with
    # like; the own kernels' kernel-venue times are drawn hollow beside it, outside the front
    lb = line_runs(quick)  # the claims' one run
    cb = circle_benchmark("circles", quick, 7)
    # a method's own kernel in the kernel venue: the first speed-table label it declares
    kernel_name = {m.name: next(iter(m.speed_labels)) for m in methods if m.kernel}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, scene, bench in ((axes[0], "lines-random", lb), (axes[1], "circles", cb)):
        acc = df[df.scene == scene].set_index("method").rms_coverage_error
        rows, hollow = [], []
        for m, e in acc.items():
            if not np.isfinite(e):
                continue
            sel = bench[(bench.method == m) & (bench.venue == "set")]
            if len(sel):
                rows.append((m, float(sel.ns_per_primitive.iloc[0]), float(e),
                             float(sel.ns_per_primitive_low.iloc[0]), float(sel.ns_per_primitive_high.iloc[0])))
            k = kernel_name.get(m) if scene == "lines-random" else None
            ker = bench[(bench.method == k) & (bench.venue == "kernel")] if k else bench.iloc[:0]
            if len(ker):
                hollow.append((m, float(ker.ns_per_primitive.iloc[0]), float(e)))
        front = set(np.flatnonzero(pareto_front([r[1] for r in rows], [r[2] for r in rows]))) if rows else set()
        for i, (m, t, e, lo, hi) in enumerate(rows):
            ax.scatter(t, e, c="C3" if i in front else "C0", s=28)
            interval_bars(ax, [t], [lo], [hi], [e], color="C3" if i in front else "C0")
            ax.annotate(m, (t, e), fontsize=6.5, xytext=(3, 2), textcoords="offset points")
        if hollow:
            ax.scatter([t for _, t, _ in hollow], [e for _, _, e in hollow], facecolors="none",
                       edgecolors="C2", s=28, label="own kernel, kernel venue (not in the front)")
            ax.legend(fontsize=7, loc="upper right")
        fr = sorted((rows[i][1], rows[i][2]) for i in front)
        if fr:
            ax.plot(*zip(*fr), "C3--", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("ns per primitive (median, bar: 95 % interval; set venue)")
        ax.set_ylabel("RMS coverage error vs exact")
        ax.set_title(f"{scene}: accuracy vs speed, set venue (red: Pareto front)", fontsize=9)
        ax.grid(lw=0.3)
    fig.tight_layout()
    fig.savefig(img_dir / "ch5-pareto.png", dpi=90)
    plt.close(fig)

    # zoomed crops: lines-star, exact coverage beside each line method and its error
    star = get_primitive_set("lines-star", quick)
    sp = star.build()
    W, H = sp.resolution
    ref = reference_coverage(star).image(sp.resolution)
    cx, cy = W // 2, H // 2
    z = 20 if quick else 40
    crop = (slice(cy + 2, cy + 2 + z), slice(cx + 2, cx + 2 + z))
    line_methods = [r for r in recs if r["scene"] == "lines-star" and r.get("fragments_data") is not None]
    n = len(line_methods) + 1
    fig, axes = plt.subplots(2, n, figsize=(1.25 * n, 2.8))
    axes[0, 0].imshow(ref[crop], cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    axes[0, 0].set_title("exact", fontsize=6)
    axes[1, 0].axis("off")
    for j, r in enumerate(line_methods, 1):
        img = r["fragments_data"].image(sp.resolution)
        axes[0, j].imshow(img[crop], cmap="gray", vmin=0, vmax=1, interpolation="nearest")
        axes[0, j].set_title(r["method"], fontsize=5.5)
        axes[1, j].imshow((img - ref)[crop], cmap="RdBu_r", vmin=-1, vmax=1, interpolation="nearest")
    for ax in axes.ravel():
        ax.set_xticks([]); ax.set_yticks([])
    fig.suptitle("lines-star, zoomed: method (top) and method - exact (bottom, blue -1 .. red +1)", fontsize=7)
    fig.tight_layout()
    fig.savefig(img_dir / "ch5-crops.png", dpi=110)
    plt.close(fig)

    # intensity profiles across a line: every pixel of one long line, value vs signed distance
    L = sp.lines
    k = int(np.argmin(np.abs(np.degrees(np.arctan2(L[:, 3] - L[:, 1], L[:, 2] - L[:, 0])) % 180 - 22.5)))
    x0, y0, x1, y1 = L[k]
    nx, ny = -(y1 - y0), (x1 - x0)
    nn = np.hypot(nx, ny)
    fig, ax = plt.subplots(figsize=(7, 3.4))
    ex = reference_coverage(star)

    def profile(f, **kw):
        s = f.pid == k
        x, y, v = f.x[s], f.y[s], f.v[s]
        t = ((x - x0) * (x1 - x0) + (y - y0) * (y1 - y0)) / nn ** 2
        inner = (t > 0.1) & (t < 0.9)
        d = ((x - x0) * nx + (y - y0) * ny) / nn
        order = np.argsort(d[inner])
        ax.plot(d[inner][order], v[inner][order], **kw)

    profile(ex, color="k", lw=0, marker="o", ms=3, label="exact coverage")
    for r, mk in zip([r for r in line_methods if r["method"] in ("l3-area", "l5-circular", "square-model",
                                                                 "l6-conical", "gupta-sproull", "skimage-line-aa")],
                     "s^vD<>"):
        profile(r["fragments_data"], lw=0, marker=mk, ms=3, alpha=0.7, label=r["method"])
    ax.set_xlabel("signed distance of the pixel centre from the line, px (22.5 deg line, interior pixels)")
    ax.set_ylabel("pixel value")
    ax.legend(fontsize=6.5, ncol=2)
    ax.grid(lw=0.3)
    fig.tight_layout()
    fig.savefig(img_dir / "ch5-profiles.png", dpi=90)
    plt.close(fig)

    # L10 crack maps
    mesh = get_primitive_set("mesh-edges", quick)
    mp = mesh.build()
    maps = {}
    for r in recs:
        if r["scene"] == "mesh-edges" and r["method"] in ("trajectory-raster", "l10-crack-fill"):
            maps[r["method"]] = crack_map(r["fragments_data"], mp)
    if maps:
        from matplotlib.colors import ListedColormap
        cmap = ListedColormap(["white", "#bbbbbb", "#3070d0", "#e02020"])
        order = [m for m in ("trajectory-raster", "l10-crack-fill") if m in maps]
        base = maps[order[0]] == 3
        win = max(17, min(mp.resolution) // 8) | 1
        from scipy.ndimage import uniform_filter
        dens = uniform_filter(base.astype(float), win)
        cy_, cx_ = np.unravel_index(np.argmax(dens), dens.shape)
        y0_ = int(np.clip(cy_ - win // 2, 0, mp.resolution[1] - win))
        x0_ = int(np.clip(cx_ - win // 2, 0, mp.resolution[0] - win))
        zoom = (slice(y0_, y0_ + win), slice(x0_, x0_ + win))
        fig, axes = plt.subplots(1, 2 * len(order), figsize=(3.2 * 2 * len(order), 3.4))
        for j, m in enumerate(order):
            cm = maps[m]
            for ax, part, label in ((axes[2 * j], cm, ""), (axes[2 * j + 1], cm[zoom], " (zoom)")):
                ax.imshow(part, cmap=cmap, vmin=0, vmax=3, interpolation="nearest")
                ax.set_title(f"{m}{label}: missed {int((cm == 3).sum())} (red),"
                             f" doubled {int((cm == 2).sum())} (blue)", fontsize=6)
                ax.set_xticks([]); ax.set_yticks([])
        fig.tight_layout()
        fig.savefig(img_dir / "ch5-cracks.png", dpi=90)
        plt.close(fig)

    try:
        from shadebench.references.coverage_mitsuba import crosscheck
        xc = crosscheck(k=16 if quick else 64, log=log)
        xc_line = (f"Mitsuba cross-check (`references/coverage_mitsuba.py`, 48x48, three lines and a"
                   f" circle, orthographic, box filter, {xc['k']}x{xc['k']} stratified samples without"
                   f" jitter): max |Mitsuba - the same grid on the shapely polygons| ="
                   f" {xc['max_abs_mitsuba_vs_grid']:.2e} (one sample = {xc['one_sample']:.2e});"
                   f" max |Mitsuba - exact area| = {xc['max_abs_mitsuba_vs_exact']:.2e}, the grid's own"
                   f" quantisation (bound 1/{xc['k']} for an edge along a sample row). So the exact"
                   " coverage and Mitsuba agree to one sample where they sample the same points;"
                   " against the area itself a 64x64 grid is only good to ~2e-3, not 1/4096.")
    except Exception as e:  # Mitsuba missing: say so
        xc_line = f"Mitsuba cross-check not run: {type(e).__name__}: {e}"

    fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)  # noqa: E731
    claim_rows = []
    for cid in chapter_claims():
        res = claim_results.get(cid)
        if res is not None:
            claim_rows.append(f"| {cid} | {res.thesis_figure} | {res.summary} | **{res.verdict}** |")
    md = ["## Chapter 5: lines, circles, second-order curves and antialiasing (L1-L10)", "",
          "Reference: the exact area of each pixel square covered by the primitive (a width-1"
          " line is its rectangle, a circle the annulus r ± 1/2, a conic arc the width-1 band),"
          " computed with shapely in float64 (`references/coverage.py`). Every method and peer"
          " is scored by the same code (`evaluation/runner/primitive_scores.py`) over the union of the"
          " pixels it draws and the pixels the primitive covers; `shadebench score METHOD"
          " --scene lines-star --json` gives one record. Integer methods (Bresenham family,"
          " L4-L7, Gupta-Sproull, scikit-image) get rounded end points, centres and radii: that"
          " error is theirs. Peers that cannot draw a primitive (e.g. ellipse_perimeter on a"
          " hyperbola) leave it out and say how many (`unsupported`).", "",
          xc_line, "",
          "### Scores against the exact coverage", "",
          table.to_markdown(floatfmt=".3g"), "",
          "![accuracy vs speed](img/ch5-pareto.png)", "",
          "Every method is placed by its time in the set venue (one draw call per primitive, the"
          " only way scikit-image's functions can be called), so the Pareto front compares like"
          " with like; the hollow points are the own kernels in the kernel venue (the compiled"
          " kernel drawing the whole set), which the peers have no counterpart for and which"
          " are left out of the front.", "",
          "### Zoomed crops", "", "![crops](img/ch5-crops.png)", "",
          "### Intensity profile across a line", "", "![profiles](img/ch5-profiles.png)", "",
          "The square and circular models and Wu's line give the two pixels of a step values"
          " that sum to about one; the cone-filtered methods (Gupta-Sproull, L6) spread the line"
          " over three pixels with a peak below one, which the box-filter reference counts as"
          " error; L3 reproduces the box-filter coverage away from the caps.", "",
          "### L10: pixels missed between adjacent triangles", "", "![cracks](img/ch5-cracks.png)", "",
          "The trajectory rasteriser (`renderer/primitives/edges.py`) fills each row between the first"
          " trajectory points of a triangle's edges, both ends included, so shared-edge pixels are"
          " usually filled twice (blue); red pixels are holes in a row between two triangles."
          " L10 fills them while rasterising, once each.", "",
          "### Findings (derivations)", "",
          "- **L5's 17/32**: the best slope-1 line `h + c` to the disk-pixel coverage over the"
          " nearest pixel's range 0 ≤ h ≤ 1/2 (minimax) has c = 0.5289; 17/32 = 0.53125 is it"
          " rounded to 1/32. For the far pixel (h < 0) the same condition gives 15/32: the"
          " printed +17/32 over-estimates it by 1/16.",
          "- **L6's V(h)**: the printed fits are the least-squares fits (on 0 ≤ h ≤ 1) of the"
          " unit cone's volume between its axis plane and a parallel plane at distance h"
          " (recovered to 1e-3); read as the volume beyond a plane reaching h into the base they"
          " are off by 0.28.",
          "- **L5's h**: the printed h = (BP/2 - OF)/sqrt(BP² + MP²) is BP/(2L) - d (d the pixel"
          " centre's distance from the line): the distance to the edge of a strip one pixel thick"
          " along the minor axis (Wu's line, perpendicular width BP/L), not of a width-1 line; the"
          " reference is the width-1 line, so L5 and the square model lose accuracy on diagonals.",
          "- **L7**: the printed `17 I_M/32 - I_M OF/(2R)` is L5's formula with h = -OF/(2R);"
          " for a ring of width 1 the implementation uses h = 1/2 - |OF|/(2R).", "",
          "### Claims", "", "| claim | thesis | measured | verdict |", "|---|---|---|---|"] + claim_rows + [""]
    for cid in chapter_claims():
        res = claim_results.get(cid)
        if res is not None:
            md += [f"- **{cid}** ({res.verdict}): {res.definition}. {res.detail}"]
    md.append("")
    html = ["<h2>Chapter 5: lines, circles, second-order curves and antialiasing</h2>",
            f"<p>{xc_line}</p>", table.to_html(float_format=fmt, border=0, classes="t"),
            "<img src='img/ch5-pareto.png'><img src='img/ch5-crops.png'>",
            "<img src='img/ch5-profiles.png'><img src='img/ch5-cracks.png'>", "<ul>"]
    for cid in chapter_claims():
        res = claim_results.get(cid)
        if res is not None:
            html.append(f"<li><b>{cid}</b>: {res.summary}</li>")
    html.append("</ul>")
    return md, html
