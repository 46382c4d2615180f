"""Regenerate ``renderer/bounds.json``, the per-method, per-scene regression bounds
(:mod:`shadebench.renderer.bounds`), from a measured run.

    python scripts/generate_bounds.py                 # both corpora
    python scripts/generate_bounds.py --corpus quick  # the 128x128 corpus only (minutes)

Every registered frame method is scored untimed against the ``local`` reference on every
corpus scene it applies to (the results cache is used: a warm run takes seconds), every
primitive method on every primitive set; the bound of each pair is
``max(1.5 * measured, floor)``. A failed pair gets no bound and is listed at the end (exit
status 1). The file records the commit, date, machine and libraries of the run; it is
written atomically, and a corpus not asked for keeps its entries.
"""
from __future__ import annotations

import argparse
import datetime as dt
import platform
import subprocess
import sys
from pathlib import Path


def _commit() -> str:
    try:
        root = Path(__file__).resolve().parents[1]
        out = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return out + ("+changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def measure(quick: bool, log=print) -> tuple[dict, list[str]]:
    """``{label: {scene: {"metric", "measured", "bound"}}}`` of one corpus and the failed pairs."""
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
    from shadebench.evaluation.runner.frames import score
    from shadebench.evaluation.runner.primitive_scores import score_primitives
    from shadebench.renderer.bounds import bound_of
    from shadebench.renderer.registry import FRAME, PRIMITIVE, methods
    table, failed = {}, []
    frame = list(methods(FRAME).values())
    recs = score(frame, [get_scene(n, quick) for n in scene_names()], repeats=0, log=lambda *_: None)
    prim = list(methods(PRIMITIVE).values())
    recs += score_primitives(prim, [get_primitive_set(n, quick) for n in primitive_set_names()],
                             repeats=0, log=lambda *_: None)
    for r in recs:
        metric = "rms_coverage_error" if "rms_coverage_error" in r else "nmse"
        if r.get("status") != "ok":
            failed.append(f"{r['method']} on {r['scene']}: {r.get('failure')}")
            continue
        v = float(r[metric])
        table.setdefault(r["method"], {})[r["scene"]] = {"metric": metric, "measured": v,
                                                         "bound": bound_of(v, metric)}
    log(f"{'quick' if quick else 'full'} corpus: {sum(map(len, table.values()))} pairs,"
        f" {len(failed)} failed")
    return table, failed


def main(argv=None) -> int:
    """The command: measure the corpora asked for, write the file; 1 if a pair failed."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--corpus", choices=("quick", "full", "both"), default="both")
    ap.add_argument("--out", type=Path, default=None, help="default: renderer/bounds.json")
    args = ap.parse_args(argv)
    from shadebench.core.cache import read_json, write_json
    from shadebench.core.machine import cpu_model, package_versions
    from shadebench.renderer.bounds import BOUNDS_FILE, FACTOR, FLOOR
    out = args.out or BOUNDS_FILE
    data = read_json(out) or {}
    failed = []
    for name in (("quick", "full") if args.corpus == "both" else (args.corpus,)):
        data[name], f = measure(name == "quick", log=lambda m: print(m, file=sys.stderr))
        failed += f
    data["measured"] = {
        "command": "python scripts/generate_bounds.py --corpus " + args.corpus,
        "commit": _commit(), "date": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.node()} {cpu_model()}", "reference": "local",
        "libraries": package_versions(("numpy", "numba", "mitsuba", "drjit")),
        "factor": FACTOR, "floor": FLOOR}
    write_json(out, data)
    print(f"wrote {out}", file=sys.stderr)
    for f in failed:
        print(f"failed (no bound): {f}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
