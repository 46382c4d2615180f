"""Build the comparison report: ``REPORT.md`` and ``index.html`` with images beside them.

Every number comes from the run that writes the report (or from the cache of an earlier
run of the same code on the same inputs, which the report says); only the thesis's own
figures are typed in, and they are quoted as such.

The page (``index.html``, :mod:`shadebench.reporting.page`): a navigation column; the entry
figure (time against error per scene, Pareto front marked); the claims in one line each
(:mod:`shadebench.reporting.claims_section`); the results tables with methods as rows and
scenes as columns, coloured on a log scale and sortable (:mod:`shadebench.reporting.tables`);
the image comparison viewer (:mod:`shadebench.reporting.viewer`); then one section per chapter.

Adding a chapter's section: write ``reporting/<name>.py`` with ``build(img_dir, quick,
claim_results, log) -> (md_lines, html_lines)`` (it may also take ``records_df``, the
results table) and add its name to :data:`SECTIONS`; its first ``<h2>`` becomes its
navigation entry, its tables scroll inside the section and sort like the others.
"""
from __future__ import annotations

import datetime as _dt
import html
import importlib
import inspect
import os
import platform
import subprocess

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from shadebench.core.progress import progress, stage  # noqa: E402
from shadebench.core.stage_times import parts_note  # noqa: E402
from shadebench.reporting.stage_budgets import budget_table_md, with_budgets  # noqa: E402
from shadebench.reporting import claims_section, page, tables, viewer  # noqa: E402
from shadebench.reporting.plots import VISUAL_IDENTITY, interval_bars, pareto_front  # noqa: E402

SOURCE_DIR = Path(__file__).resolve().parent  # the builder's own folder: its git commit, never output


def default_out_dir(quick: bool) -> Path:
    """Where a report goes without ``--out``: ``./reports`` under the current directory
    (``./reports/quick`` for ``--quick``), never next to the installed package."""
    out = Path.cwd() / "reports"
    return out / "quick" if quick else out

# The chapter sections, in page order: module names under reports/, one line each.
SECTIONS = (
    "chapter2",
    "chapter3",
    "chapter4",
    "chapter5",
    "chapter6",
    "references_section",
    "performance",
)

SPEEDUP_NOTE = ("Each ratio comes from its pair's own run of the measurement engine (columns"
                " `timing_run`, `timing_seed`, `timing_stopped` of results.csv): a scene's fresh"
                " pairs are timed with phong in the report's timing processes, rounds in random"
                " order, until each ratio against phong is decided against the T a claim reads it"
                " with, or is known to ±5 % when only a table reads it, or the scene's budget is"
                " spent; a calibration job in every round measures the machine (`timing_noise`)"
                " and rounds it shows disturbed are left out (`timing_dropped`). A speed-up is"
                " the engine's estimate t(phong) / t(method) with its 95 % interval over the"
                " processes; the claims read these same records, and a cached record keeps its run.")

FAMILY_ORDER = ("classic", "specular", "normals", "accelerated", "adaptive")
NMSE_FLOOR = 1e-12  # plots: Phong's ~1e-13 (float rounding) is drawn at this floor


def _measure_claims(claim_infos: dict, quick: bool, use_cache: bool, log, parts=None) -> dict:
    """Every claim's result; a claim whose runner records changed after it read them (a later
    claim wrote them anew: :func:`evaluation.stored.stale_records`) is measured again from the
    records as they now are (cheap: cached scores), until none is out of date, so every claim
    and results.csv read the same records."""
    from shadebench.evaluation import stored as claim_cache
    from shadebench.evaluation.stored import stale_records
    from shadebench.core.stage_times import StageClock
    from shadebench.evaluation.timing import timed_seconds, warmup_seconds
    results = {}
    clock = StageClock({"timed_s": timed_seconds, "warmup_s": warmup_seconds})
    bar = progress(total=len(claim_infos), desc="claims", unit="claims")
    with bar:
        for c in claim_infos.values():
            bar.update(0, note=c.id)
            log(f"[report] claim {c.id}")
            with clock.stage(c.id):
                results[c.id] = claim_cache.measure(c, quick=quick, log=log, use_cache=use_cache)
            bar.update()
    if parts is not None:  # each claim's own cost (the stage table's note, --profile's JSON)
        parts.extend(r for r in clock.rows() if r["stage"] != "total")
    for _ in range(3):
        stale = [cid for cid, r in results.items() if stale_records(r)]
        if not stale:
            break
        log(f"[report] claims whose records a later claim wrote anew: {', '.join(stale)}")
        for cid in stale:  # the stored result is out of date: measured again from the records
            results[cid] = claim_cache.measure(claim_infos[cid], quick=quick, log=log, use_cache=True)
    return results


def write_claims_json(path, claim_results: dict) -> None:
    """Every claim's verdict, headline (with its 95 % interval for speed figures), measured
    values and definition, written atomically: the machine-readable form of the claims
    section (``claims.json`` beside ``results.csv``)."""
    import json
    import os
    rows = [{"id": cid, "verdict": r.verdict, "headline": r.headline, "unit": r.headline_unit,
             "interval_95": list(r.headline_interval) if r.headline_interval else None,
             "thesis": r.thesis_figure, "summary": r.summary, "measured": r.measured,
             "definition": r.definition, "rules": list(getattr(r, "rules", ()) or ()),
             "parts": dict(getattr(r, "parts", {}) or {}), "context": list(getattr(r, "context", ()) or ()),
             "by_construction": bool(getattr(r, "by_construction", False)), "detail": r.detail}
            for cid, r in claim_results.items()]

    def plain(o):
        try:
            return float(o)
        except (TypeError, ValueError):
            return list(o) if isinstance(o, (tuple, set, frozenset)) else str(o)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(rows, indent=1, default=plain) + "\n")
    os.replace(tmp, path)


def _noise_text(records) -> str:
    """The calibration job's spread over the scenes' timing runs (a disturbed run says so)."""
    from shadebench.evaluation.timing import DISTURBED
    vals = [r.get("timing_noise") for r in records if r.get("timing_noise") is not None]
    vals = [v for v in vals if v == v]
    if not vals:
        return "n/a (no scene timed in this run)"
    hi = max(vals)
    return (f"median {np.median(vals):.3f}, worst {hi:.3f}"
            + (f" (above {DISTURBED}: the machine was disturbed during some scene)" if hi > DISTURBED else ""))


def _versions() -> dict:
    from shadebench.core.machine import package_versions
    return {"python": platform.python_version(),
            **package_versions(("numpy", "numba", "mitsuba", "drjit", "trimesh", "OpenImageIO",
                                "scikit-image", "pandas", "matplotlib"))}


def _machine() -> str:
    from shadebench.core.machine import cpu_model
    cpu = cpu_model()
    mem = ""
    try:
        kb = int(Path("/proc/meminfo").read_text().split()[1])
        mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{platform.system()} {platform.machine()}, {cpu}, {os.cpu_count()} cores{mem}"


def _git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=SOURCE_DIR,
                              capture_output=True, text=True, timeout=10).stdout.strip() or "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def _fmt_bound(v) -> str:
    return "none declared" if v is None or v != v else f"{v:g}"


def _family_rank(family: str) -> int:
    return FAMILY_ORDER.index(family) if family in FAMILY_ORDER else len(FAMILY_ORDER)


def _family_colours(families) -> dict:
    """The same colour per family in every plot and table (tables.group_colour)."""
    return {f: tables.group_colour(f) for f in sorted(set(families), key=_family_rank)}


def time_error_plot(df: pd.DataFrame, scenes: list[str], path: Path) -> None:
    """Small multiples: shading time against NMSE for every method on every scene, colour by
    family, the Pareto front (no method both faster and more accurate) joined and labelled.
    A method timed on a GL device (a GLSL file: its draw time against GLSL Phong there) is a
    triangle, labelled, and not on the front: its time is another venue's."""
    from shadebench.evaluation.runner.frame_timing import GL_BASELINE
    on_gl_all = (df["baseline"] == GL_BASELINE) if "baseline" in df else pd.Series(False, index=df.index)
    ncol = 5
    nrow = -(-len(scenes) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(14, 3.0 * nrow + 0.7), squeeze=False)
    colours = _family_colours(df.family)
    for ax, scene in zip(axes.flat, scenes):
        keep = (df.scene == scene) & np.isfinite(df.nmse) & np.isfinite(df.time_ms)
        gl = df[keep & on_gl_all]
        for r in gl.itertuples():
            yv = max(r.nmse, NMSE_FLOOR)
            ax.scatter([r.time_ms], [yv], s=30, marker="^", color=colours[r.family], edgecolors="k", lw=0.6)
            ax.annotate(f"{Path(str(r.method)).name} (GL)", (r.time_ms, yv), xytext=(4, -10),
                        textcoords="offset points", fontsize=7)
        sel = df[keep & ~on_gl_all]
        y = sel.nmse.clip(lower=NMSE_FLOOR).to_numpy()
        x = sel.time_ms.to_numpy()
        for fam in sorted(set(sel.family), key=_family_rank):
            m = (sel.family == fam).to_numpy()
            ax.scatter(x[m], y[m], s=14, color=colours[fam], alpha=0.85, lw=0)
            interval_bars(ax, x[m], sel.time_ms_low.to_numpy()[m], sel.time_ms_high.to_numpy()[m],
                          y[m], color=colours[fam])
        front = pareto_front(x, y)
        order = np.argsort(x[front])
        ax.step(x[front][order], y[front][order], where="post", color="k", lw=0.9, ls="--")
        ax.scatter(x[front], y[front], s=40, facecolors="none", edgecolors="k", lw=0.9)
        names = sel.method.to_numpy()[front]
        for k, i in enumerate(order):  # alternate the label offsets so neighbours do not overlap
            ax.annotate(names[i], (x[front][i], y[front][i]), xytext=(4, 4 if k % 2 == 0 else -10),
                        textcoords="offset points", fontsize=7)
        ax.axhline(VISUAL_IDENTITY, color="#c0392b", lw=0.7, ls=":")
        ax.set_yscale("log")
        ax.set_xscale("log")
        ax.set_ylim(bottom=NMSE_FLOOR / 20)  # room for the labels of points at the floor
        ax.set_title(scene, fontsize=10)
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.tick_params(labelsize=7.5)
        ax.grid(lw=0.3, which="both", alpha=0.6)
    for ax in axes.flat[len(scenes):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("NMSE vs Mitsuba", fontsize=9)
    for ax in axes[-1, :]:
        ax.set_xlabel("shading time, ms (bar: 95 % interval)", fontsize=9)
    handles = [plt.Line2D([], [], marker="o", ls="", color=c, label=f) for f, c in colours.items()]
    handles += [plt.Line2D([], [], color="k", ls="--", marker="o", mfc="none", label="Pareto front"),
                plt.Line2D([], [], color="#c0392b", ls=":", label="NMSE 0.00025 (thesis: acceptable)")]
    if on_gl_all.any():
        handles.append(plt.Line2D([], [], marker="^", ls="", color="grey", mec="k",
                                  label="GLSL on the GL device (draw time; not on the front)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=9, frameon=False)
    fig.tight_layout(rect=(0, 0.06 if nrow > 1 else 0.1, 1, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def density_plot(df: pd.DataFrame, path: Path) -> None:
    """NMSE against the icosphere's triangle count, one line per method, colour by family;
    the legend beside the axes, not over the data."""
    spheres = df[df.scene.str.startswith("sphere-") & np.isfinite(df.nmse)]
    fig, ax = plt.subplots(figsize=(11, 5.2))
    colours = _family_colours(spheres.family)
    styles = ("-", "--", "-.", ":")
    seen = {}
    for method, grp in sorted(spheres.groupby("method"), key=lambda g: (_family_rank(g[1].family.iloc[0]), g[0])):
        fam = grp.family.iloc[0]
        k = seen[fam] = seen.get(fam, -1) + 1
        grp = grp.sort_values("triangles")
        ax.loglog(grp.triangles, grp.nmse.clip(lower=NMSE_FLOOR), marker="o", ms=3,
                  ls=styles[k % 4], lw=1, color=colours[fam], label=f"{method} ({fam})")
    ax.axhline(VISUAL_IDENTITY, ls=":", c="#c0392b", lw=0.9, label="thesis: NMSE 0.00025 acceptable")
    ax.set_xlabel("triangles (icosphere)")
    ax.set_ylabel(f"NMSE vs Mitsuba reference (floor {NMSE_FLOOR:g})")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _pivot(df: pd.DataFrame, value: str, methods: list[str], scenes: list[str]) -> pd.DataFrame:
    return df.pivot(index="method", columns="scene", values=value).reindex(index=methods, columns=scenes)


def _call_section(mod, img_dir, quick, claim_results, log, df):
    """``mod.build`` by keyword (img_dir, quick, claim_results, log and, if it asks for it,
    records_df); a build whose parameters are named otherwise gets the four positionally."""
    params = inspect.signature(mod.build).parameters
    kwargs = {"img_dir": img_dir, "quick": quick, "claim_results": claim_results, "log": log,
              "records_df": df}
    required = [n for n, p in params.items() if p.default is inspect.Parameter.empty
                and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    if all(n in kwargs for n in required):
        return mod.build(**{k: v for k, v in kwargs.items() if k in params})
    return mod.build(img_dir, quick, claim_results, log)


def compact_figures(img_dir: Path) -> None:
    """The committed summary figures as 256-colour palette PNGs (plots and maps lose nothing
    visible; about a third of the bytes), so the committed reports/ stays small. Animated
    PNGs are left as written."""
    for path in sorted(Path(img_dir).glob("*.png")):
        compact_png(path)


def compact_png(path: Path) -> None:
    """One figure as a 256-colour palette PNG (:func:`compact_figures`); a palette or
    animated PNG, or a file that is not a PNG, is left as it is."""
    from PIL import Image
    if Path(path).suffix != ".png":
        return
    with Image.open(path) as im:
        if getattr(im, "n_frames", 1) > 1 or im.mode == "P":
            return
        q = im.convert("RGBA").quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    tmp = path.with_name(f".{path.name}.tmp")
    q.save(tmp, format="PNG", optimize=True)
    tmp.replace(path)


STAGE_NOTE = ("Wall time and CPU-seconds of each stage (this process; children: the CPU-seconds its"
              " child processes spent in the stage, a pool's running workers included), its seconds of"
              " timed rounds (timed: the measurement engine's rounds, in its timing processes one at a"
              " time, single-threaded; no pool can shorten them) and of the untimed warm-up calls before"
              " them (a first call may compile a kernel), and the peak resident memory so far of this"
              " process and of its largest child, ended or running (a peak only grows); the note gives"
              " what the stage spent its time on, measured in this run; the page is written after the"
              " last stage. `shadebench report --profile FILE` writes the same table as JSON.")
BUDGET_NOTE = ("Each stage's budget (reporting/stage_budgets.py): the wall seconds a cold full report may"
               " spend in it on the reference machine (2 cores, x86-64 with AVX-512), summing to"
               " the run's 600 s, and what it pays for; a stage past it is marked OVER BUDGET in"
               " the table above. A quick report has no budget.")
THRESHOLD_NOTE = ("Each claim is read by ../shared/READINGS.md, fixed from the thesis's words before"
                  " measuring (evaluation/claims/verdicts.py; each claim declares its reading when it is"
                  " registered): one deciding venue and unit, a baseline, the in-scope scenes and how"
                  " they are aggregated (the average triangle: times summed), and T(X) = max(X - h, 0.9 X),"
                  " h half a unit of the figure's last printed digit. A timed figure holds if its 95 %"
                  " interval's lower end is >= T, falls short if the whole interval is below T and above 1,"
                  " fails if it is below T and not above 1, and is undecided if the interval contains T. A"
                  " claim of several parts takes the weakest part's verdict; 'holds under another reading'"
                  " only where READINGS.md lists a secondary reading; an arithmetic claim holds"
                  " '(by construction)'. Other venues, dtypes and definitions are context lines under the"
                  " claim and never decide.")


def build_report(quick: bool = False, out_dir=None, repeats=None, use_cache: bool = True,
                 log=print, only_methods=None, only_scenes=None, chapters: bool = True,
                 reference: str = "local", profile=None, extra_methods=None) -> Path:
    """``only_methods`` / ``only_scenes``: a subset (method specs as ``shadebench score``
    takes them); ``extra_methods``: methods added to the registered ones (or to
    ``only_methods``), in every table; ``chapters=False``: no claims and chapter sections (tables only);
    ``reference``: the reference kind of the main tables (references/kinds.py); ``repeats``:
    the records' repeats (part of their cache key; the measurement engine decides the rounds)
    of the whole run, main table and claims alike; ``profile``: a
    path to write the run's stage table to as JSON (the "This run" section shows it too)."""
    from shadebench.core.stage_times import StageClock
    from shadebench.evaluation.runner.frames import repeats_of_run
    from shadebench.evaluation import stored
    from shadebench.evaluation.timing import timed_seconds, warmup_seconds
    clock = StageClock({"timed_s": timed_seconds, "warmup_s": warmup_seconds})
    was_disabled = stored.disabled()
    try:
        with repeats_of_run(repeats):
            out = _build_report(quick, out_dir, repeats, use_cache, log, only_methods,
                                only_scenes, chapters, reference, clock, tuple(extra_methods or ()))
    finally:  # --no-cache holds for this run only (a caller's later memo calls use the cache)
        stored.disable(was_disabled)
    if profile:
        from shadebench.core.cache import write_json
        write_json(Path(profile), {"stages": with_budgets(clock.rows(), quick), "quick": bool(quick),
                                   "out": str(out)})
        log(f"[report] stage table written to {profile}")
    return out


def stage_table_md(rows) -> list[str]:
    """The run's stage table (core/stage_times.py) as Markdown lines."""
    out = ["| stage | wall s | budget s | CPU s (this process) | CPU s (children) | timed s | warm-up s"
           " | peak MiB (this process / a child) | note |", "|---|---|---|---|---|---|---|---|---|"]
    budget = lambda r: "–" if r.get("budget_s") is None else f"{r['budget_s']:.0f}"  # noqa: E731
    out += [f"| {r['stage']} | {r['wall_s']:.1f} | {budget(r)} | {r['cpu_s']:.1f} | {r['children_cpu_s']:.1f}"
            f" | {r.get('timed_s', 0.0):.1f} | {r.get('warmup_s', 0.0):.1f}"
            f" | {r['peak_mb']:.0f} / {r['children_peak_mb']:.0f} | {r['note']} |" for r in rows]
    return out


STAGE_COLUMNS = {"stage": "stage", "wall_s": "wall s", "budget_s": "budget s", "cpu_s": "CPU s", "children_cpu_s": "children CPU s",
                 "timed_s": "timed s", "warmup_s": "warm-up s", "peak_mb": "peak MiB",
                 "children_peak_mb": "child peak MiB", "note": "note"}


def _stage_table_html(rows) -> str:
    """The stage table as HTML, with short column names (the page stays within its width)."""
    df = pd.DataFrame(rows).reindex(columns=list(STAGE_COLUMNS)).rename(columns=STAGE_COLUMNS)
    from shadebench.reporting.page import wrap_tables
    return wrap_tables(df.round({"wall s": 1, "budget s": 0, "CPU s": 1, "children CPU s": 1, "timed s": 1, "warm-up s": 1,
                                 "peak MiB": 0, "child peak MiB": 0}).to_html(index=False, border=0, na_rep=""))


def _budget_table_html() -> str:
    """The stages' budgets and what each pays for, as HTML."""
    from shadebench.reporting.page import wrap_tables
    from shadebench.reporting.stage_budgets import BUDGETS, TOTAL_S
    df = pd.DataFrame([{"stage": n, "budget s": b.seconds, "what it pays for": b.reason} for n, b in BUDGETS.items()]
                      + [{"stage": "total", "budget s": TOTAL_S, "what it pays for": "the cold full report"}])
    return wrap_tables(df.to_html(index=False, border=0))


BUDGET_KINDS = ("surface", "aa")  # the error budget's other reference kinds


def _alongside_compile(specs, reference, chapters, quick, log):
    """The untimed work done while the kernels compile (:func:`evaluation.precompile.precompile`'s
    ``alongside``): the dense icosphere case (the full report's; in a fresh process, from a
    thread: its 1.3 M triangles' peak memory is not this run's) and, in this process, the
    references the main table scores against besides ``reference`` (``surface``, ``aa``) and
    the reference section's ``gi``, into their cache; the stages that read them find them
    there (a reference already there is not read here). Returns the dense case's sentence
    (None without the chapters)."""
    from concurrent.futures import ThreadPoolExecutor

    from shadebench.core.stage_times import part
    from shadebench.references.kinds import check_kind, in_cache, render_kind
    from shadebench.reporting import reliability

    kinds = BUDGET_KINDS + (("gi",) if chapters and "references_section" in SECTIONS else ())
    with ThreadPoolExecutor(1) as thread:
        dense = thread.submit(reliability.dense_case, quick, log) if chapters else None  # its parts: "dense case: ..."
        for kind in kinds:
            if kind == reference:
                continue
            with part(f"{kind} references"):
                for spec in specs:
                    try:
                        check_kind(spec, kind, None)
                    except ValueError:
                        continue
                    # the kinds' scenes: the untextured ones; a cached one is read where it is used
                    if "texture" not in spec.provides and not in_cache(spec, kind):
                        render_kind(spec, kind, None, log=log)
        return dense.result() if dense is not None else None


def _build_report(quick, out_dir, repeats, use_cache, log, only_methods, only_scenes, chapters,
                  reference, clock, extra_methods=()) -> Path:
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.core.memory import peak_memory_text
    from shadebench.evaluation import stored as claim_cache
    from shadebench.evaluation.claims.claim_registry import claims
    from shadebench.evaluation.runner import score
    from shadebench.evaluation.runner.frames import default_repeats
    from shadebench.references.mitsuba_setup import load_mitsuba, variant_info
    from shadebench.renderer.registry import methods

    from shadebench.evaluation.timing import Stopwatch
    t_start = Stopwatch()
    from shadebench.core.allocator import return_freed_memory
    return_freed_memory()  # this process only: its freed frames do not raise the run's peak
    claim_cache.disable(not use_cache)
    from shadebench.reporting.publish import publish, staging_dir
    final = Path(out_dir) if out_dir else default_out_dir(quick)
    out = staging_dir(final)  # everything but the gallery, published into ``final`` at the end
    img_dir = out / "img"
    img_dir.mkdir(parents=True, exist_ok=True)
    gallery_dir = final / "gallery"  # generated locally, ignored by git (.gitignore)
    gallery_dir.mkdir(parents=True, exist_ok=True)
    load_mitsuba(log)
    vinfo = variant_info()
    from shadebench.reporting import reliability  # failed pairs: listed there, out of every table
    specs = [get_scene(n, quick) for n in (only_scenes or scene_names())]
    from shadebench.renderer.registry import FRAME, get_method
    method_list = [get_method(n, FRAME) for n in only_methods] if only_methods else list(methods().values())
    method_list += [m for m in (get_method(n, FRAME) for n in extra_methods) if m.label not in
                    {x.label for x in method_list}]
    repeats = repeats or default_repeats(quick)
    log(f"[report] {len(method_list)} methods x {len(specs)} scenes"
        f" ({'quick' if quick else 'full'}), references with {vinfo['variant']}")
    from shadebench.references.kinds import render_kind
    with clock.stage(f"references ({reference})") as st:
        refs = {s.name: render_kind(s, reference, log=log)
                for s in progress(specs, desc="references", unit="scenes")}
        st["note"] = f"{sum(r.cached for r in refs.values())} of {len(refs)} from the cache"
    from shadebench.evaluation.precompile import precompile
    dense = []  # the dense icosphere case's sentence, measured while the kernels compile
    with clock.stage("kernels (compile or load, all cores), references and dense case alongside") as st:
        # not timed: compile on every core first, the claims' own variants too (the render
        # venue's float32 phong-bX: on one core inside the claims otherwise)
        # not for a scene whose records are all cached (a warm run renders nothing there)
        from shadebench.evaluation.benchmarks.specular_speed import RENDER_SCENES, render_methods
        from shadebench.evaluation.runner.frames import needs_rendering
        need = needs_rendering(method_list, specs, refs, repeats, use_cache)
        if chapters and not only_methods:
            need += needs_rendering(render_methods(("float32",)),
                                    [s for s in specs if s.name in RENDER_SCENES], refs, repeats, use_cache)
        cached_everywhere = sum(m not in need for m in method_list)
        st["note"] = (f"{len(need)} methods and variants to render; {cached_everywhere} of the"
                      " table's methods cached on every scene")
        from shadebench.evaluation.precompile import compile_note
        took = precompile(need, specs, log=log, alongside=lambda: dense.append(
            _alongside_compile(specs, reference, chapters, quick, log)))
        st["note"] += ("; " + compile_note(took) + " (sharing the cores with the work alongside); alongside: "
                       + parts_note(st, top=6))
        st["compile"] = [{"stage": n, "params": dict(p), "scene": s, "wall_s": sec} for n, p, s, sec in took]
    from shadebench.reporting.gallery import GalleryWriter, image_stem
    gallery = GalleryWriter(gallery_dir, refs)  # frames go to PNG as they are scored, not kept
    try:
        with clock.stage("main table (scored, timed) and gallery") as st:
            # every frame scored against the error budget's kinds too, while it is in memory
            # (reporting/references_section.py: the untextured scenes against surface and aa)
            from shadebench.evaluation.claims.shading_claims import timing_targets
            records = score(method_list, specs, repeats=repeats, use_cache=use_cache,
                            reference=reference, on_image=gallery, log=log,
                            also=lambda s: () if "texture" in s.provides else BUDGET_KINDS,
                            targets=timing_targets() if reference == "local" else {})
            for spec in specs:
                gallery.reference(spec, refs[spec.name].path.name)
            st["note"] = f"results cache: {cache_note(records)}"
    finally:
        gallery.close()
    log(f"[report] gallery: {gallery.written} frames written, {gallery.kept} unchanged")
    # the claims, before the tables: they read the main table's records (each pair timed once,
    # against the T its claim reads it with) and add their own (variants of scenes), and the
    # main table is read again afterwards so results.csv holds exactly the records they read
    claim_infos = claims() if chapters else {}
    with clock.stage("claims") as st:
        parts = []
        claim_results = _measure_claims(claim_infos, quick, use_cache, log, parts)
        cached = sum(1 for r in claim_results.values() if r.provenance.startswith("from the cache"))
        costliest = sorted(parts, key=lambda r: -r["wall_s"])[:5]
        st["note"] = (f"{len(claim_results) - cached} measured, {cached} from the claim cache"
                      + ("; costliest (wall s / timed s): " + ", ".join(
                          f"{r['stage']} {r['wall_s']:.0f}/{r['timed_s']:.0f}" for r in costliest)
                         if costliest else ""))
        st.setdefault("parts", []).extend(parts)
    if claim_results:
        write_claims_json(out / "claims.json", claim_results)
        if "chapter4" in SECTIONS:  # also with --method: chapter 4 times its variants anyway
            from shadebench.reporting import chapter4
            with clock.stage("chapter 4 variants (timed with their scenes' pairs)"):
                chapter4.variant_records(quick, log)  # before the tables read the records
        with clock.stage("main table read again"):
            records = score(method_list, specs, repeats=repeats, use_cache=True,
                            reference=reference, log=lambda *_: None)
    from shadebench.evaluation.runner.records import with_speedups
    records = with_speedups(records)  # against phong, same timing run only
    df = pd.DataFrame(records)
    df.drop(columns=["key"], errors="ignore").to_csv(out / "results.csv", index=False)
    df_all = df
    records, df, failed = reliability.split(records, df)
    scenes = [s.name for s in specs]
    method_names = [m.label for m in sorted(method_list, key=lambda m: _family_rank(m.family))
                    if m.label in set(df.method)]
    families = df.drop_duplicates("method").set_index("method").family
    tables.set_groups(sorted(set(families), key=_family_rank))

    # the viewer's entries (its files were written by the gallery writer above)
    viewer.colourbar(img_dir / "error-scale.png")
    entries = []
    for spec in specs:
        ref = refs[spec.name]
        recs = {r["method"]: r for r in records if r["scene"] == spec.name}
        ms = [{"name": name, "image": f"gallery/{image_stem(spec.name, name)}.png",
               "error": f"gallery/{image_stem(spec.name, name)}-error.png", "nmse": f"{recs[name]['nmse']:.2e}"}
              for name in method_names if name in recs]
        entries.append({"name": spec.name, "width": int(ref.rgb.shape[1]), "height": int(ref.rgb.shape[0]),
                        "reference": f"gallery/{spec.name}-reference.png", "methods": ms})
    with stage("summary plots"), clock.stage("summary plots"):
        time_error_plot(df, scenes, img_dir / "time-vs-error.png")
        density_plot(df, img_dir / "nmse-vs-density.png")

    # tables: methods as rows, scenes as columns
    nmse = _pivot(df, "nmse", method_names, scenes)
    df["speedup_half"] = (df.speedup_high - df.speedup_low) / 2
    # one speed table per venue: phong's (Numba), and each GL device's against its GLSL Phong
    from shadebench.evaluation.runner.frame_timing import GL_BASELINE
    on_gl = df[df.get("baseline", pd.Series(index=df.index, dtype=object)) == GL_BASELINE]
    gl_names = [m for m in method_names if m in set(on_gl.method)]
    numba_names = [m for m in method_names if m not in gl_names]
    speed = _pivot(df, "speedup", numba_names, scenes)
    speed_half = _pivot(df, "speedup_half", numba_names, scenes)
    gl_speed = [(venue, _pivot(grp, "speedup", [m for m in gl_names if m in set(grp.method)], scenes),
                 _pivot(grp, "speedup_half", [m for m in gl_names if m in set(grp.method)], scenes))
                for venue, grp in on_gl.groupby((on_gl["timing_venue"] if "timing_venue" in on_gl
                                                 else pd.Series(None, index=on_gl.index, dtype=object)).fillna("GL device"))]
    times = _pivot(df, "time_ms", method_names, scenes)
    df["time_ms_half"] = (df.time_ms_high - df.time_ms_low) / 2
    times_iqr = _pivot(df, "time_ms_half", method_names, scenes)
    mismatch = _pivot(df, "coverage_mismatch", method_names, scenes)
    first_call = _pivot(df, "first_call_ms", method_names, scenes)
    psnr_tab = _pivot(df, "psnr", method_names, scenes)
    ssim_tab = _pivot(df, "ssim", method_names, scenes)
    fam_s = families.reindex(method_names)
    scenes_tab = pd.DataFrame([{"scene": s.name, "triangles": int(df_all[df_all.scene == s.name].triangles.iloc[0]),
                                "resolution": f"{s.resolution[0]}x{s.resolution[1]}",
                                "raster ms": df_all[df_all.scene == s.name].raster_ms.iloc[0],
                                "hash": s.hash, "description": s.description}
                               for s in specs if (df_all.scene == s.name).any()]).set_index("scene")
    method_tab = pd.DataFrame([{"method": m.name, "thesis IDs": ", ".join(m.thesis_ids),
                                "family": m.family, "declared NMSE bound": _fmt_bound(m.nmse_bound),
                                "description": m.description} for m in method_list]).set_index("method")

    # the chapter sections (the claims were measured above, before results.csv)
    chapter_parts = []
    for name in (SECTIONS if chapters else ()):
        try:
            mod = importlib.import_module(f"shadebench.reporting.{name}")
        except ModuleNotFoundError as e:
            if e.name != f"shadebench.reporting.{name}":
                raise
            log(f"[report] section {name}: no module reports/{name}.py yet, skipped")
            continue
        from shadebench.reporting.section_cache import cached_section
        with stage(f"section {name}"), clock.stage(f"section {name}") as st:
            md_lines, html_lines, hit = cached_section(
                name, mod.__name__, img_dir, quick, df, claim_results,
                lambda mod=mod: _call_section(mod, img_dir, quick, claim_results, log, df),
                log=log, use_cache=use_cache, finish_image=compact_png)
            st["note"] = "from the section cache (same code, records and claims)" if hit else parts_note(st)
        chapter_parts.append((name, md_lines, html_lines))
    engine_md, engine_html = [], ""
    if chapters:  # the simulated coverage at the spread this run's timing processes measured
        from shadebench.reporting import engine_section
        with stage("measurement engine"), clock.stage("measurement engine"):
            engine_md, engine_html = engine_section.build(quick, log)
    with clock.stage("section reliability"):
        rel_md, rel_html = reliability.build(img_dir, quick, claim_results, log, failed=failed,
                                             dense_case=dense[0] if dense else None)
    chapter_parts.append(("reliability", rel_md, rel_html))

    phong_ok = df[df.method == "phong"]
    from shadebench.evaluation.timing.engine import LOOKS
    wall = t_start.seconds()
    stamp = {
        "generated": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "mode": "quick (128x128)" if quick else "full (512x512)",
        "machine": _machine(), "git commit": _git_commit(),
        "Mitsuba variant": f"{vinfo['variant']} ({vinfo['reason']})",
        "versions": ", ".join(f"{k} {v}" for k, v in _versions().items()),
        "timing": "the measurement engine (evaluation/timing/engine.py): a scene's fresh pairs timed"
                  " with phong in fresh timing processes, a new seeded random order every round, looks"
                  f" at {', '.join(map(str, LOOKS))} rounds per process, until each ratio against phong is decided"
                  " against its claim's T and 1 or known to ±5 % (or the budget is spent); a time is the"
                  " geometric mean over the processes of each process's median, with its Student-t 95 %"
                  " interval over the processes; single-threaded Numba kernels; shading pass only (raster"
                  f" pass separate); machine noise (calibration IQR / median): {_noise_text(records)}",
        "report wall time": f"{wall:.1f} s (results cache: {cache_note(records)})",
        "peak memory": peak_memory_text() + "; until the page was written",
    }
    if claim_results:
        stamp["claims"] = claims_section.provenance_note(claim_results)
    if claim_cache.HITS:
        when = {}
        for name, at in claim_cache.HITS:
            when.setdefault(name, set()).add(at)
        stamp["analyses from the cache"] = (
            ", ".join(f"{k} (measured {', '.join(sorted(v))})" for k, v in sorted(when.items()))
            + "; stored by an earlier run of the same code, libraries and machine, and timings"
              " in them are that run's")
    method_text = ("Reference images: Mitsuba 3 with the shadebench Phong/Blinn BSDF plugins and the"
                   " local direct-lighting integrator (no shadow rays), `stratified` sampler without"
                   " jitter, `box` filter, 1 sample at each pixel centre. Rasteriser: scanline, top-left"
                   " fill rule, z-buffer, perspective-correct attributes. Metrics over the pixels"
                   " covered in both images; NMSE = Σ(I−I_ref)²/ΣI_ref² (the thesis's metric).")
    phong_max = phong_ok.nmse.max() if len(phong_ok) else float("nan")
    phong_line = (f"Phong against Mitsuba: max NMSE {phong_max:.2e} over the corpus"
                  + ((" (float rounding only: same geometry, camera and sampling points)."
                      if phong_max < 1e-9 else " (more than float rounding: see the failures"
                      " and the reliability section).")
                     if reference == "local" else
                     f" against the {reference!r} reference (not float rounding: that reference"
                     " differs from the local model on the mesh by construction)."))
    nmse_fmt = lambda v: f"{v:.2e}"  # noqa: E731
    int_fmt = lambda v: f"{v:.0f}"  # noqa: E731

    # ---------------- REPORT.md ----------------
    md = ["# shadebench comparison report", "",
          f"{len(method_names)} methods × {len(scenes)} scenes, {stamp['mode']}; "
          f"{claims_section.counts(claim_results)}. The HTML version (`index.html`) has sortable,"
          " coloured tables and an image comparison viewer.", "",
          "## Time against error", "",
          "Every method on every scene; the dashed line joins the Pareto front (no other method is"
          " both faster and more accurate).", "", "![time against error](img/time-vs-error.png)", "",
          "## Thesis claims", "", "One line each: the measured figure (unit, spread), the thesis's"
          " figure, the verdict. `shadebench claim ID` measures one."
          + (f" Of these, {claims_section.provenance_note(claim_results)}." if claim_results else ""), ""]
    md += claims_section.claims_md(claim_infos, claim_results)
    md += ["### Verdict rules", "", THRESHOLD_NOTE, "", *claims_section.thresholds_md(claim_results, list(claim_infos)), ""]
    md += ["## Results", "", method_text, "", phong_line, "",
           "### NMSE against the Mitsuba reference", "",
           "The thesis calls NMSE ≤ 0.00025 acceptable for realistic graphics.", "",
           tables.md_table(nmse, fmt=nmse_fmt), "",
           "### Speed-up against phong (time(phong) / time(method))", "", SPEEDUP_NOTE, "",
           tables.md_table(speed, spread=speed_half, max_columns=5), "",
           *[line for venue, sp, half in gl_speed for line in (
               f"### Speed-up against {GL_BASELINE} on {venue}", "",
               f"GLSL methods: time({GL_BASELINE}) / time(method), each a draw (clear + draw +"
               " glFinish, no readback) on the same GL device, timed by the measurement engine.",
               "", tables.md_table(sp, spread=half, max_columns=5), "")],
           "### Shading time, ms (median ± half its 95 % interval)", "", tables.md_table(times, spread=times_iqr, max_columns=5), "",
           "### NMSE against mesh density (icospheres)", "", "![NMSE vs density](img/nmse-vs-density.png)", "",
           "### PSNR (dB)", "", tables.md_table(psnr_tab), "",
           "### SSIM (averaged over the covered pixels)", "", tables.md_table(ssim_tab, fmt=lambda v: f"{v:.5f}"), "",
           "### Coverage mismatch (pixels covered in only one of method / reference)", "",
           tables.md_table(mismatch, fmt=int_fmt), "",
           "### First call, ms (Numba compile, or load from its on-disk cache; not in the times above)", "",
           tables.md_table(first_call), "",
           "### Scenes", "", scenes_tab.to_markdown(floatfmt=".3g"), "",
           "### Methods", "", method_tab.to_markdown(), ""]
    for _, md_lines, _ in chapter_parts:
        md += list(md_lines)
    md += ["## Images", "", "The image gallery (per scene: the reference, each method and its"
           " error map) is written to `gallery/` beside this file and shown by the viewer in"
           " `index.html`; it is generated locally by `make report` and not committed (its NMSE"
           " values are the tables above).", "", "![error scale](img/error-scale.png)", "",
           "## This run", ""]
    md += [f"- **{k}**: {v}" for k, v in stamp.items()]
    md += ["", *engine_md]
    stage_rows = with_budgets(clock.rows(), quick)
    md += ["", "### Stages of this run", "", STAGE_NOTE, "", *stage_table_md(stage_rows), "",
           BUDGET_NOTE, "", *budget_table_md(), ""]
    from shadebench.reporting.digest import stamped  # the last line: this run's output, unedited
    (out / "REPORT.md").write_text(stamped("\n".join(md) + "\n", (out / "results.csv").read_bytes()),
                                   encoding="utf-8")

    # ---------------- index.html ----------------
    def h(s):
        return html.escape(str(s))

    lo, hi = tables.NMSE_SCALE
    legend = ("<p class='legend'>Cells coloured on a log scale: NMSE <span class='swatch' style="
              f"'background:linear-gradient(90deg,{tables.nmse_colour(lo)},{tables.nmse_colour((lo * hi) ** 0.5)},"
              f"{tables.nmse_colour(hi)})'></span> {lo:g} … {hi:g} (yellow = the thesis's 0.00025, green ="
              " smaller); speed-up"
              f" <span class='swatch' style='background:linear-gradient(90deg,{tables.speedup_colour(0.25)},"
              f"{tables.speedup_colour(1)},{tables.speedup_colour(4)})'></span> ¼× … 4× (blue = faster"
              " than phong). Click a column header to sort; <b>-</b> = no value: not run (the scene lacks what"
              " the method needs), failed (listed with its reason in the reliability section) or"
              " undefined (e.g. no phong time to compare with); <b>n/a</b> on grey = a non-finite"
              " result.</p>")
    sections = []
    sections.append(("overview", "Overview", "".join([
        "<h1>shadebench comparison report</h1>",
        f"<p>{len(method_names)} methods × {len(scenes)} scenes, {h(stamp['mode'])}, generated"
        f" {h(stamp['generated'])} at commit {h(stamp['git commit'])}; {h(claims_section.counts(claim_results))}."
        " Thesis: O. N. Romanyuk (2009); references: Mitsuba 3.</p>",
        "<h2>Time against error</h2><p>Shading time against NMSE for every method on every scene"
        " (log-log); circled points joined by the dashed line are the Pareto front (no other method"
        " is both faster and more accurate), red dotted: the thesis's acceptable NMSE.</p>",
        "<a href='img/time-vs-error.png'><img src='img/time-vs-error.png' alt='time against error per scene'></a>"])))
    sections.append(("claims", "Thesis claims", "".join([
        "<h2>Thesis claims</h2><p>One line each: the measured figure with its unit and spread, the"
        " thesis's figure in brackets, the verdict. Click a line for the thesis's statement, the"
        " definition used and every measured figure; <code>shadebench claim ID</code> measures one."
        + (f" Of these, {h(claims_section.provenance_note(claim_results))}." if claim_results else "")
        + "</p>",
        claims_section.claims_html(claim_infos, claim_results, anchors=True),
        f"<details><summary>Verdict rules: the thesis's words, the threshold, the verdict</summary><p>{h(THRESHOLD_NOTE)}</p>",
        pd.DataFrame(claims_section.threshold_rows(claim_results, list(claim_infos))).to_html(index=False, border=0),
        "</details>"])))
    sections.append(("results", "Results tables", "".join([
        "<h2>Results: methods × scenes</h2>", f"<p>{h(method_text)} {h(phong_line)}</p>", legend,
        f"<p class='legend'>Families (row edge): {tables.group_legend()}</p>",
        "<h3>NMSE against the Mitsuba reference</h3><p>The thesis calls NMSE ≤ 0.00025 acceptable.</p>",
        tables.html_table(nmse, fmt=nmse_fmt, colour=tables.nmse_colour, groups=fam_s),
        f"<h3>Speed-up against phong</h3><p>time(phong) / time(method), shading pass. {h(SPEEDUP_NOTE)}</p>",
        tables.html_table(speed, colour=tables.speedup_colour, groups=fam_s),
        *[f"<h3>Speed-up against {h(GL_BASELINE)} on {h(venue)}</h3><p>GLSL methods: time({h(GL_BASELINE)})"
          " / time(method), each a draw (clear + draw + glFinish, no readback) on the same GL"
          f" device.</p>{tables.html_table(sp, colour=tables.speedup_colour)}" for venue, sp, _ in gl_speed],
        "<h3>Shading time, ms (median ± IQR)</h3>",
        tables.html_table(times, spread=times_iqr, groups=fam_s),
        "<h3>NMSE against mesh density</h3><img src='img/nmse-vs-density.png' alt='NMSE against density'>",
        "<p>More tables (click to open):</p>",
        page.fold("PSNR (dB)", tables.html_table(psnr_tab, groups=fam_s)),
        page.fold("SSIM", tables.html_table(ssim_tab, fmt=lambda v: f"{v:.5f}", groups=fam_s)),
        page.fold("Coverage mismatch (pixels covered in only one of method / reference)",
                  tables.html_table(mismatch, fmt=int_fmt, groups=fam_s)),
        page.fold("First call, ms (Numba compile or cache load; not in the times above)",
                  tables.html_table(first_call, groups=fam_s)),
        page.fold("Scenes", tables.html_table(scenes_tab[["triangles", "raster ms"]], index_label="scene",
                                              extra=scenes_tab[["resolution", "description", "hash"]])),
        page.fold("Methods", page.wrap_tables(method_tab.to_html(border=0, classes="t")))])))
    view_html, view_js = viewer.viewer_html(
        entries, f"{'128×128' if quick else '512×512'} PNG files in <code>gallery/</code> (generated"
        " locally, not committed), sRGB; error maps on the log scale shown below the image")
    sections.append(("images", "Image viewer", view_html))
    for name, _, html_lines in chapter_parts:
        frag = page.wrap_tables("\n".join(html_lines))
        sections.append((name, page.first_heading(list(html_lines), name), frag))
    sections.append(("run", "This run", "<h2>This run</h2><ul>" + "".join(
        f"<li><b>{h(k)}</b>: {h(v)}</li>" for k, v in stamp.items()) + "</ul>" + engine_html
        + f"<h3>Stages of this run</h3><p>{h(STAGE_NOTE)}</p>"
        + _stage_table_html(stage_rows) + f"<p>{h(BUDGET_NOTE)}</p>" + _budget_table_html()))
    (out / "index.html").write_text(page.page("shadebench report", sections, [view_js]))
    compact_figures(img_dir)
    publish(out, final)
    log(f"[report] wrote {final / 'REPORT.md'} and {final / 'index.html'} in {wall:.1f} s")
    return final


def cache_note(records) -> str:
    """How many records of the run were computed now and how many read from the cache."""
    hits = sum(1 for r in records if r.get("cached"))
    return f"{len(records) - hits} (method, scene) records computed now, {hits} from cache"
