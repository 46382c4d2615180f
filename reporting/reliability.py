"""Report section "Reliability": failed (method, scene) results and the robustness tests.

A failed result (the method raised, timed out, crashed the process, wrote NaN/inf or
outside its pixels, or the comparison had no common pixel) is listed here with its reason
and taken out of every table, plot and ranking of the report (``split``); ``results.csv``
keeps it with ``status = failed``. The robustness tests (``tests/test_robustness.py``:
property-based scene and mesh fuzzing, SIGKILL-and-resume, two concurrent reports on one
cache) write their counts to a log (see ``_log_path``); this section quotes the latest run, with its
time and commit, rather than re-running minutes of tests inside the report.
"""
from __future__ import annotations

import html
import json
import os
import sys
from pathlib import Path

import pandas as pd

COMMITTED_LOG = Path(__file__).resolve().parent / "robustness.json"


def _log_path(for_writing: bool = False) -> Path:
    """``$SHADEBENCH_ROBUSTNESS_LOG`` if set; else the cache's log (the tests write there, so
    ``make test`` never rewrites a tracked file); for reading, the committed log when the
    cache has none. Refresh the committed one with
    ``SHADEBENCH_ROBUSTNESS_LOG=reporting/robustness.json pytest tests/test_robustness.py``."""
    env = os.environ.get("SHADEBENCH_ROBUSTNESS_LOG")
    if env:
        return Path(env)
    from shadebench.core.cache import cache_dir
    cached = cache_dir() / "robustness.json"
    return cached if for_writing or cached.exists() else COMMITTED_LOG




def split(records: list[dict], df: pd.DataFrame):
    """``(ok records, ok rows of df, failed records)``."""
    failed = [r for r in records if r.get("status") == "failed"]
    ok = [r for r in records if r.get("status") != "failed"]
    rows = df[df["status"] != "failed"] if "status" in df else df
    return ok, rows.reset_index(drop=True), failed


def load_robustness(path: Path | None = None) -> dict:
    """The robustness tests' log (``{test: counts}``), or {} when there is none."""
    path = path or _log_path()
    try:
        return json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError):
        return {}


def record_robustness(test: str, summary: dict, path: Path | None = None) -> None:
    """Merge one robustness test's counts into the log (called by the tests)."""
    path = path or _log_path(for_writing=True)
    from shadebench.core.cache import write_json
    import datetime as dt
    import subprocess
    data = load_robustness(path)
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=Path(__file__).parent,
                                capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = "?"
    data[test] = {**summary, "when": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                  "commit": commit or "?"}
    write_json(Path(path), data)


def build(img_dir, quick, claim_results, log, failed=(), dense_case: str | None = None):
    """``dense_case``: the dense-icosphere sentence, measured earlier in the run by
    :func:`dense_case` (the report does it while the kernels compile, in a fresh process);
    None: now."""
    md = ["## Reliability", ""]
    md += ["A result that cannot be a score is a failure shown as such, never a number: a"
           " method that raises, overruns `$SHADEBENCH_METHOD_TIMEOUT`, crashes the process,"
           " writes NaN/inf or pixels outside its coverage, or a comparison over no common"
           " pixel (NMSE is NaN there, never 0). Failed pairs are listed here, left out of"
           " every table and ranking above, kept in `results.csv` with `status = failed`; the"
           " `report` and `score` commands then exit with status 1.", ""]
    if failed:
        tab = pd.DataFrame([{"method": r["method"], "scene": r["scene"], "reason": r["failure"]}
                            for r in failed])
        md += [f"**{len(failed)} failed (method, scene) results:**", "",
               tab.to_markdown(index=False), ""]
    else:
        md += ["No (method, scene) result of this run failed.", ""]
    md += _reference_gap(quick, log, dense_case)
    rob = load_robustness()
    rows = []
    for test, s in sorted(rob.items()):
        failed = s.get("failed")
        if failed is None and s.get("cases") is not None and s.get("passed") is not None:
            failed = s["cases"] - s["passed"]
        rows.append({"test": test, "what": s.get("what", ""), "cases": s.get("cases"),
                     "passed": s.get("passed"), "failed": failed,
                     "detail": s.get("detail", "") + ("; failures: " + " | ".join(s["failures"])
                                                      if s.get("failures") else ""),
                     "run": f"{s.get('when', '?')}, commit {s.get('commit', '?')}"})
    if rows:
        md += ["### Robustness tests (latest `pytest tests/test_robustness.py` run)", "",
               pd.DataFrame(rows).to_markdown(index=False), ""]
    else:
        md += [f"No robustness-test log at `{_log_path()}`: run"
               " `pytest tests/test_robustness.py`.", ""]
    body = ["<h2>Reliability</h2>", f"<p>{html.escape(md[2])}</p>",
            "<h3>A limit of the references: rays slipping through shared edges</h3>",
            f"<p>{html.escape(_GAP_TEXT[0]) if _GAP_TEXT else ''}</p>"]
    if failed:
        body.append(tab.to_html(index=False, border=0, classes="t"))
    else:
        body.append("<p>No (method, scene) result of this run failed.</p>")
    if rows:
        body += ["<h3>Robustness tests</h3>",
                 pd.DataFrame(rows).to_html(index=False, border=0, classes="t")]
    return md, body


_GAP_TEXT: list = []


def dense_case(quick: bool, log) -> str:
    """The full report measures the dense icosphere (sphere-low at 8 subdivisions) now, in a
    fresh process (:func:`core.fresh_process.call_fresh`): its 1.3 M triangles and their
    Mitsuba scene would otherwise set the report's peak memory for the rest of the run. Its
    parts' wall seconds go to the open stage (``core.stage_times.add_part``)."""
    if quick:
        return ("an icosphere of 8 subdivisions (1 310 720 triangles; measured in the full"
                " report, 512 px)")
    from shadebench.core.fresh_process import call_fresh
    from shadebench.core.stage_times import add_part
    log("[report] reliability: dense icosphere (1.3 M triangles, in a fresh process)")
    sentence, parts = call_fresh(_dense_sentence)
    for name, seconds in parts:
        add_part(f"dense case: {name}", seconds)
    return sentence


def _log_stderr(*parts) -> None:
    print(*parts, file=sys.stderr, flush=True)


def _dense_sentence() -> tuple[str, list]:
    """:func:`dense_case`'s measurement: phong on the icosphere against its reference (NMSE,
    max_abs, pixels off by more than 0.1), untimed (no figure of it is a time); and the wall
    seconds of its parts."""
    import dataclasses
    import numpy as np
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner import score
    from shadebench.references.mitsuba_setup import load_mitsuba
    from shadebench.references.render import render_reference
    from shadebench.renderer.registry import get_method
    from shadebench.evaluation.timing import Stopwatch
    parts = []
    clock = Stopwatch()
    load_mitsuba(_log_stderr)
    base = get_scene("sphere-low")
    ob = base.objects[0]
    spec = dataclasses.replace(base, name="sphere-ico8", objects=(dataclasses.replace(
        ob, geometry={**ob.geometry, "subdivisions": 8}),))
    parts.append(("start-up", clock.seconds()))
    clock = Stopwatch()
    rec = score([get_method("phong")], [spec], repeats=0, keep_images=True, log=_log_stderr)[0]
    parts.append(("mesh, Mitsuba reference, phong frame and scores", clock.seconds()))
    clock = Stopwatch()
    ref = render_reference(spec, log=_log_stderr)  # from the cache the scoring wrote
    parts.append(("reference read again", clock.seconds()))
    if rec["image"] is None:
        return (f"an icosphere of 8 subdivisions: `phong` FAILED in this run ({rec.get('failure')});"
                " the case investigated had one pixel off"), parts
    bad = int((np.abs(rec["image"] - ref.rgb).max(axis=-1) > 0.1).sum())
    return (f"an icosphere of 8 subdivisions ({rec['triangles']:,} triangles, {spec.resolution[0]} px, measured"
            f" now) `phong` has NMSE {rec['nmse']:.2e} and max_abs {rec['max_abs']:.2f}, from"
            f" {bad} of {rec['pixels']:,} pixels off by more than 0.1; in the case investigated"
            " (measured then) had one such pixel"), parts


def _reference_gap(quick: bool, log, dense: str | None = None) -> list:
    """Measured now: how many rays through a shared edge Mitsuba's intersection misses."""
    from shadebench.references.watertight import shared_edge_misses
    rows = [shared_edge_misses(edge=e, log=log) for e in (0.0043, 0.017, 0.27)]
    r = rows[0]
    text = (f"Dense meshes: on {dense if dense is not None else dense_case(quick, log)}"
            " (`references/watertight.py`): the rasteriser shades the front triangle its"
            " centre lies in (1e-5 inside a shared edge), Mitsuba's ray misses both triangles of"
            " that edge and hits the inside of the far side (ambient only). The reference is"
            " the wrong one: its single-precision ray-triangle test is not watertight, the"
            " rasteriser's top-left rule is (tests/renderer/test_raster.py). Measured now"
            f" ({r['variant']}), rays from 4 units away through points within"
            f" {r['band']:g} edge lengths of the shared edge of two triangles on the unit"
            " sphere: " + "; ".join(f"edge {x['edge']:g}: {x['misses']} of {x['rays']} miss"
                                    f" (gap up to {x['gap']:.1e} edge lengths)" for x in rows)
            + ". The gap is a few float32 ulps of the coordinates, so it is a fraction of a"
            " triangle only for triangles a few thousand ulps across: the corpus meshes"
            " (<= 20 480 triangles) are not affected; a dense mesh's score can carry a few"
            " such pixels (seen in max_abs, barely in NMSE).")
    _GAP_TEXT[:] = [text]
    return ["### A limit of the references: rays slipping through shared edges", "", text, ""]
