"""Build the comparison report: ``REPORT.md`` and ``index.html`` with images beside them.

Every number comes from the run that writes the report (or from the cache of an earlier
run of the same code on the same inputs, which the report says); only the thesis's own
figures are typed in, and they are quoted as such.
"""
from __future__ import annotations

import datetime as _dt
import html
import os
import platform
import subprocess
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

REPORT_DIR = Path(__file__).resolve().parent
ERROR_RANGE = (1e-7, 1.0)  # log10 colour scale of the error heat maps


def _srgb(rgb: np.ndarray) -> np.ndarray:
    x = np.clip(rgb, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


GALLERY_STEP = 2  # gallery images at half resolution: ~35 methods x 10 scenes x 2 images


def _save_image(path: Path, rgb: np.ndarray, step: int = 1) -> None:
    plt.imsave(path, _srgb(rgb[::step, ::step]))


def _save_error(path: Path, img: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> None:
    err = np.abs(img - ref).max(axis=-1)
    lo, hi = np.log10(ERROR_RANGE[0]), np.log10(ERROR_RANGE[1])
    v = (np.log10(np.maximum(err, ERROR_RANGE[0])) - lo) / (hi - lo)
    rgba = plt.get_cmap("inferno")(np.clip(v, 0, 1))
    rgba[~mask] = (0.25, 0.25, 0.25, 1.0)
    plt.imsave(path, rgba[::GALLERY_STEP, ::GALLERY_STEP])


def _versions() -> dict:
    out = {"python": platform.python_version()}
    for pkg in ("numpy", "numba", "mitsuba", "drjit", "trimesh", "OpenImageIO", "scikit-image",
                "pandas", "matplotlib"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{platform.system()} {platform.machine()}, {cpu}, {os.cpu_count()} cores{mem}"


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPORT_DIR,
                              capture_output=True, text=True, timeout=10).stdout.strip() or "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def _md_table(df: pd.DataFrame, floatfmt: str = ".3g") -> str:
    return df.to_markdown(floatfmt=floatfmt)


def _fmt_bound(v) -> str:
    return "none declared" if v is None or v != v else f"{v:g}"


def _fmt_time(row) -> str:
    return f"{row['time_ms']:.2f} ± {row['time_ms_spread']:.2f}"


def _gouraud_density_plot(df: pd.DataFrame, path: Path) -> None:
    spheres = df[df.scene.str.startswith("sphere-")]
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for method, grp in spheres.groupby("method"):
        grp = grp.sort_values("triangles")
        ax.loglog(grp.triangles, grp.nmse, "o-", label=method)
    ax.axhline(0.00025, ls="--", c="grey", lw=0.8)
    ax.text(90, 0.00025 * 1.3, "thesis: NMSE 0.00025 acceptable", fontsize=7, color="grey")
    ax.set_xlabel("triangles (icosphere)")
    ax.set_ylabel("NMSE vs Mitsuba reference")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _colourbar(path: Path) -> None:
    fig, ax = plt.subplots(figsize=(4.5, 0.6))
    norm = matplotlib.colors.LogNorm(*ERROR_RANGE)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="inferno"), cax=ax,
                 orientation="horizontal", label="max-channel |I - I_ref| (linear radiance)")
    fig.subplots_adjust(left=0.05, right=0.95, bottom=0.55, top=0.95)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def build_report(quick: bool = False, out_dir=None, repeats=None, use_cache: bool = True,
                 log=print) -> Path:
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.metrics import masks
    from shadebench.renderer.registry import methods
    from shadebench.evaluation.registry import claims
    from shadebench.evaluation.runner import default_repeats, prepare, score
    from shadebench.references.mitsuba_setup import load_mitsuba, variant_info
    from shadebench.references.render import render_reference

    t_start = time.perf_counter()
    out = Path(out_dir) if out_dir else (REPORT_DIR / "quick" if quick else REPORT_DIR)
    img_dir = out / "img"
    img_dir.mkdir(parents=True, exist_ok=True)
    gallery_dir = out / "gallery"  # generated locally, ignored by git (.gitignore)
    gallery_dir.mkdir(parents=True, exist_ok=True)
    load_mitsuba(log)
    vinfo = variant_info()
    specs = [get_scene(n, quick) for n in scene_names()]
    method_list = list(methods().values())
    repeats = repeats or default_repeats(quick)
    log(f"[report] {len(method_list)} methods x {len(specs)} scenes"
        f" ({'quick' if quick else 'full'}), references with {vinfo['variant']}")
    refs = {s.name: render_reference(s, log=log) for s in specs}
    records = score(method_list, specs, repeats=repeats, use_cache=use_cache,
                    keep_images=True, log=log)
    df = pd.DataFrame([{k: v for k, v in r.items() if k != "image"} for r in records])
    df.to_csv(out / "results.csv", index=False)

    # images
    _colourbar(img_dir / "error-scale.png")
    gallery = {}
    for spec in specs:
        ref = refs[spec.name]
        mask = masks(prepare(spec).raster.ids, ref.alpha)["both"]
        _save_image(gallery_dir / f"{spec.name}-reference.png", ref.rgb, GALLERY_STEP)
        gallery[spec.name] = []
        for rec in (r for r in records if r["scene"] == spec.name):
            stem = f"{spec.name}-{rec['method']}"
            _save_image(gallery_dir / f"{stem}.png", rec["image"], GALLERY_STEP)
            _save_error(gallery_dir / f"{stem}-error.png", rec["image"], ref.rgb, mask)
            gallery[spec.name].append((rec["method"], f"gallery/{stem}.png", f"gallery/{stem}-error.png",
                                       rec["nmse"]))
    _gouraud_density_plot(df, img_dir / "nmse-vs-density.png")

    # tables
    nmse = df.pivot(index="scene", columns="method", values="nmse").loc[[s.name for s in specs]]
    mismatch = df.pivot(index="scene", columns="method", values="coverage_mismatch").loc[nmse.index]
    df["time"] = df.apply(_fmt_time, axis=1)
    timing = df.pivot(index="scene", columns="method", values="time").loc[nmse.index]
    first_call = df.pivot(index="scene", columns="method", values="first_call_ms").loc[nmse.index]
    psnr_tab = df.pivot(index="scene", columns="method", values="psnr").loc[nmse.index]
    ssim_tab = df.pivot(index="scene", columns="method", values="ssim").loc[nmse.index]
    scenes_tab = pd.DataFrame([{"scene": s.name, "triangles": int(df[df.scene == s.name].triangles.iloc[0]),
                                "resolution": f"{s.resolution[0]}x{s.resolution[1]}",
                                "hash": s.hash, "raster ms": df[df.scene == s.name].raster_ms.iloc[0],
                                "description": s.description} for s in specs]).set_index("scene")
    method_tab = pd.DataFrame([{"method": m.name, "thesis IDs": ", ".join(m.thesis_ids),
                                "family": m.family, "declared NMSE bound": _fmt_bound(m.nmse_bound),
                                "description": m.description} for m in method_list]).set_index("method")
    claim_rows, claim_results = [], {}
    for c in claims().values():
        log(f"[report] claim {c.id}")
        res = c.measure(quick=quick, log=log)
        claim_results[c.id] = res
        claim_rows.append({"claim": c.id, "thesis": c.thesis, "measured": res.measured,
                           "unit": res.unit, "verdict": res.verdict})
    claims_tab = pd.DataFrame(claim_rows).set_index("claim") if claim_rows else None
    from shadebench.reports import chapter2, chapter3, chapter6
    ch2_md, ch2_html = chapter2.build(img_dir, quick, claim_results, log)
    ch3_md, ch3_html = chapter3.build(img_dir, quick, df, claim_results, log)
    ch6_md, ch6_html = chapter6.build(img_dir, quick, claim_results, log)
    from shadebench.reports import performance
    pf_md, pf_html = performance.build(img_dir, quick, claim_results, log)

    phong_ok = df[df.method == "phong"]
    wall = time.perf_counter() - t_start
    stamp = {
        "generated": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "mode": "quick (128x128)" if quick else "full (512x512)",
        "machine": _machine(), "git commit": _git_commit(),
        "Mitsuba variant": f"{vinfo['variant']} ({vinfo['reason']})",
        "versions": ", ".join(f"{k} {v}" for k, v in _versions().items()),
        "timing": f"median ± IQR of {repeats} interleaved repeats, single-threaded Numba kernels;"
                  " shading pass only (raster pass separate)",
        "report wall time": f"{wall:.1f} s (results cache: {cache_note(records)})",
    }

    md = ["# shadebench comparison report", ""]
    md += [f"- **{k}**: {v}" for k, v in stamp.items()]
    md += ["", "Reference images: Mitsuba 3 with the shadebench Phong/Blinn BSDF plugins and the"
           " local direct-lighting integrator (no shadow rays), `stratified` sampler without"
           " jitter, `box` filter, 1 sample at each pixel centre. Rasteriser: scanline, top-left"
           " fill rule, z-buffer, perspective-correct attributes. Metrics over the pixels covered"
           " in both images; NMSE = Σ(I−I_ref)²/ΣI_ref² (the thesis's metric).", "",
           "## Scenes", "", _md_table(scenes_tab), "",
           "## Methods", "", _md_table(method_tab), "",
           "## NMSE against the Mitsuba reference", "",
           "The thesis calls NMSE ≤ 0.00025 acceptable for realistic graphics.", "",
           _md_table(nmse, ".3e"), "",
           f"Phong against Mitsuba: max NMSE {phong_ok.nmse.max():.2e} over the corpus"
           f" (float rounding only: same geometry, camera and sampling points).", "",
           "### Coverage mismatch (pixels covered in only one of method / reference)", "",
           _md_table(mismatch, "d"), "",
           "### NMSE against mesh density (icospheres)", "",
           "![NMSE vs density](img/nmse-vs-density.png)", "",
           "## PSNR (dB)", "", _md_table(psnr_tab, ".1f"), "",
           "## SSIM (averaged over the covered pixels)", "", _md_table(ssim_tab, ".5f"), "",
           "## Shading time, ms (median ± IQR)", "", _md_table(timing), "",
           "### First call, ms (Numba compile, or load from its on-disk cache; not in the times above)",
           "", _md_table(first_call, ".1f"), ""]
    if claims_tab is not None:
        md += ["## Thesis claims", "", "Each claim's definition and details are in its"
               " chapter's section; `shadebench claim ID` measures one.", "",
               _md_table(claims_tab), ""]
    md += ch2_md + ch3_md + ch6_md + pf_md
    md += ["## Images", "", "The image gallery (per scene: the reference, each method and its"
           " error heat map) is written to `gallery/` beside this file and shown in `index.html`;"
           " it is generated locally by `make report` and not committed (its NMSE values are the"
           " tables above).", "", "![error scale](img/error-scale.png)", ""]
    (out / "REPORT.md").write_text("\n".join(md))

    def table_html(df_, fmt="{:.3e}"):
        return df_.to_html(float_format=lambda v: fmt.format(v), border=0, classes="t")

    body = ["<h1>shadebench comparison report</h1><ul>"]
    body += [f"<li><b>{html.escape(k)}</b>: {html.escape(str(v))}</li>" for k, v in stamp.items()]
    body += ["</ul>", "<h2>Scenes</h2>", table_html(scenes_tab, "{:.2f}"),
             "<h2>Methods</h2>", table_html(method_tab, "{:g}"),
             "<h2>NMSE against the Mitsuba reference</h2>", table_html(nmse),
             "<h3>Coverage mismatch</h3>", mismatch.to_html(border=0, classes="t"),
             "<h3>NMSE against mesh density</h3><img src='img/nmse-vs-density.png'>",
             "<h2>PSNR (dB)</h2>", table_html(psnr_tab, "{:.1f}"),
             "<h2>SSIM</h2>", table_html(ssim_tab, "{:.5f}"),
             "<h2>Shading time, ms (median ± IQR)</h2>", timing.to_html(border=0, classes="t"),
             "<h3>First call, ms (Numba compile or cache load)</h3>", table_html(first_call, "{:.1f}")]
    if claims_tab is not None:
        body += ["<h2>Thesis claims</h2>", claims_tab.to_html(border=0, classes="t")]
    body += ch2_html + ch3_html + ch6_html + pf_html
    body += ["<h2>Images</h2><img src='img/error-scale.png'>"]
    for spec in specs:
        body.append(f"<h3>{spec.name}</h3><div class='row'><figure><img src='gallery/{spec.name}-reference.png'>"
                    "<figcaption>reference</figcaption></figure>")
        for method, img, err, v in gallery[spec.name]:
            body.append(f"<figure><img src='{img}'><img src='{err}'><figcaption>{method}: NMSE {v:.2e}"
                        "</figcaption></figure>")
        body.append("</div>")
    style = ("body{font-family:sans-serif;max-width:1400px;margin:auto}table.t{border-collapse:collapse;"
             "font-size:13px}table.t td,table.t th{padding:2px 8px;border-bottom:1px solid #ddd}"
             ".row{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0}figure img{width:192px;"
             "display:block}figcaption{font-size:12px}")
    (out / "index.html").write_text(f"<!doctype html><meta charset='utf-8'><title>shadebench report"
                                    f"</title><style>{style}</style>" + "\n".join(body))
    log(f"[report] wrote {out / 'REPORT.md'} and {out / 'index.html'} in {wall:.1f} s")
    return out


def cache_note(records) -> str:
    hits = sum(1 for r in records if r.get("cached"))
    return f"{len(records) - hits} (method, scene) records computed now, {hits} from cache"
