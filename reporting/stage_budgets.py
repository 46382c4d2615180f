"""Each stage's budget: the wall seconds a cold full report may spend in it, and what it spends
them on, so that the stage table shows the stage that grew past its share.

The budgets are fixed for the reference machine (2 cores, x86-64 with AVX-512; the report's
"machine" line), from a cold run's stages with some headroom, and sum to the whole run's,
600 s; a slower machine shows every stage over and the total with it. A quick report has no
budget; a warm full run (its stages read their caches) meets them by far. ``reason`` says
what the budget pays for; the stage's note gives, in each run, the measured parts
(``core.stage_times.part``) it spent its time on. A stage over its budget is marked in the
table (a finding of the run, like a slow test: nothing fails)."""
from __future__ import annotations

from typing import NamedTuple

TOTAL_S = 600.0  # the cold full report's target, on the reference machine


class Budget(NamedTuple):
    seconds: float
    reason: str


BUDGETS = {
    "references (local)": Budget(
        3, "one Mitsuba render per scene at one sample per pixel (16 scenes, 512 px)"),
    "kernels (compile or load, all cores), references and dense case alongside": Budget(
        175, "Numba compiles every method's kernels, a process per core; alongside, this process"
             " renders the untextured scenes' aa (256 spp, the costliest), gi (two renders of"
             " 64 spp) and surface references, and the dense icosphere case (1.3 M triangles)"
             " runs in a fresh process: all CPU-bound, so the stage takes about their"
             " CPU-seconds over the cores"),
    "main table (scored, timed) and gallery": Budget(
        88, "452 (method, scene) pairs: a raster pass per scene, every frame scored against"
            " local, surface and aa on both cores (SSIM, coverage, gallery PNGs), and the"
            " measurement engine's timed rounds of the fresh pairs"),
    "claims": Budget(
        204, "43 claims: their comparisons' timed rounds and warm-up calls (single-threaded and"
             " alone), the size curve's 2048-px frames (rendered, scored and timed in a sweep"
             " worker, under C-V4c, its first reader) and the Mach table (under C-MACH)"),
    "chapter 4 variants (timed with their scenes' pairs)": Budget(12, "the texture variants' timed rounds"),
    "main table read again": Budget(2, "452 cached records read"),
    "summary plots": Budget(3, "two matplotlib figures"),
    "section chapter2": Budget(4, "tables and figures of cached analyses"),
    "section chapter3": Budget(2, "tables and figures of cached analyses"),
    "section chapter4": Budget(3, "tables and figures of cached analyses"),
    "section chapter5": Budget(26, "the line kernels' speed table (timed rounds) and coverage maps"),
    "section chapter6": Budget(
        27, "the Mach table against surface for every method (5 colours x 7 densities, on both"
            " cores), FLIP's agreement (FLIP per sphere), images and score maps"),
    "section references_section": Budget(
        11, "the error budget (every method against the four kinds, its references rendered in"
            " the kernels stage), the direct-term check, the dense-mesh convergence series,"
            " the Mach table against local, two animations"),
    "section performance": Budget(
        38, "timed rounds: the frame against llvmpipe, thread scaling (a process per thread"
            " count), big scenes (built in a fresh process), the GLSL venue, skip savings"),
    "measurement engine": Budget(1, "the coverage simulation at the run's measured spread"),
    "section reliability": Budget(1, "the failed pairs' table"),
}
assert abs(sum(b.seconds for b in BUDGETS.values()) - TOTAL_S) < 1e-9, sum(b.seconds for b in BUDGETS.values())


def with_budgets(rows: list[dict], quick: bool) -> list[dict]:
    """``rows`` (``StageClock.rows()``) with ``budget_s`` and, past it, an ``over budget``
    remark in the note; none for a quick report or a stage without a budget (the budgets are
    the default run's: ``--reference surface``'s references stage has none, shown as such)."""
    out = []
    for r in rows:
        r = dict(r)
        b = None if quick else (TOTAL_S if r["stage"] == "total" else BUDGETS.get(r["stage"], Budget(None, ""))[0])
        r["budget_s"] = b
        if b is not None and r["wall_s"] > b:
            r["note"] = f"OVER BUDGET ({r['wall_s']:.1f} s of {b:.0f} s). " + r.get("note", "")
        out.append(r)
    return out


def budget_table_md() -> list[str]:
    """The budgets and what each pays for, as Markdown lines (the report's stage section)."""
    return (["| stage | budget s | what it pays for |", "|---|---|---|"]
            + [f"| {name} | {b.seconds:.0f} | {b.reason} |" for name, b in BUDGETS.items()]
            + [f"| total | {TOTAL_S:.0f} | the cold full report on the reference machine |"])
