import os
import tempfile

import numpy as np
import pytest

# Each test session gets its own cache, so tests never read results of another code version;
# each xdist worker its own part of it: two workers timing the same pair at once had left a
# claim with one record of each run (a NaN speed-up: "one timing run only")
os.environ.setdefault("SHADEBENCH_CACHE", tempfile.mkdtemp(prefix="shadebench-test-cache-"))
if os.environ.get("PYTEST_XDIST_WORKER") and not os.environ.get("SHADEBENCH_TEST_WORKER_CACHE"):
    os.environ["SHADEBENCH_CACHE"] = os.path.join(os.environ["SHADEBENCH_CACHE"],
                                                  os.environ["PYTEST_XDIST_WORKER"])
    os.environ["SHADEBENCH_TEST_WORKER_CACHE"] = "1"  # once per process
# Tests assert correctness, not timing precision: a short timing budget per scene
os.environ.setdefault("SHADEBENCH_TIMING_BUDGET", "0.5")
# ... but compiled kernels are shared across sessions: a generated kernel module is named by
# the hash of its source, and Numba checks its own cache against that file
os.environ.setdefault("SHADEBENCH_KERNELS", os.path.join(os.path.expanduser("~"), ".cache",
                                                         "shadebench", "kernels"))


def pytest_configure(config):
    """In the controller of a distributed run, before its workers start: compile every
    registered method's kernels once, split over the cores (``evaluation.precompile``), so
    that the workers load them from Numba's cache instead of each compiling them all
    (``SHADEBENCH_TEST_NO_PRECOMPILE=1`` skips it)."""
    if os.environ.get("PYTEST_XDIST_WORKER") or os.environ.get("SHADEBENCH_TEST_NO_PRECOMPILE"):
        return
    if not getattr(config.option, "numprocesses", None) or getattr(config.option, "collectonly", False):
        return
    import sys

    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.evaluation.benchmarks.specular_speed import render_methods
    from shadebench.evaluation.precompile import compile_note, precompile
    from shadebench.evaluation.timing import Stopwatch
    from shadebench.renderer.registry import methods
    clock = Stopwatch()
    specs = [get_scene(n, quick=True) for n in scene_names()]
    took = precompile(list(methods().values()) + list(render_methods(("float32",))), specs,
                      log=lambda line: print(line, file=sys.stderr))
    print(f"[conftest] kernels compiled or loaded for the workers in {clock.seconds():.0f} s:"
          f" {compile_note(took)}", file=sys.stderr)


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """One cold quick report per test session, ``shadebench report --quick --out DIR
    --profile DIR/p.json`` in a fresh process, shared by every test that reads a report
    (mark them ``@pytest.mark.xdist_group("quick-report")`` so that they share one worker);
    ``SHADEBENCH_TEST_REPORT`` names an already generated one (debugging)."""
    import subprocess
    import sys
    from pathlib import Path
    reuse = os.environ.get("SHADEBENCH_TEST_REPORT")
    if reuse:
        return Path(reuse)
    out = tmp_path_factory.mktemp("quick-report")
    proc = subprocess.run([sys.executable, "-m", "shadebench", "report", "--quick", "--out", str(out),
                           "--profile", str(out / "p.json")], capture_output=True, text=True, timeout=1500,
                          env={**os.environ, "SHADEBENCH_PROGRESS": "plain"})
    (out / "report.stderr.txt").write_text(proc.stderr)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


@pytest.fixture(scope="session")
def quick_specs():
    from shadebench.core.corpus import get_scene, scene_names
    return {n: get_scene(n, quick=True) for n in scene_names()}


@pytest.fixture(scope="session")
def prepared(quick_specs):
    from shadebench.evaluation.runner.frames import prepare
    return {n: prepare(s) for n, s in quick_specs.items()}


def render_method(name, prep, fill=0.0, **params):
    from shadebench.renderer.registry import get_method
    m = get_method(name).with_params(**params)
    out = np.full((prep.raster.height, prep.raster.width, 3), fill)
    m.shade(prep.scene, prep.raster, out, **m.params)
    return out


def write_face_normal_cube(path):
    """A unit cube as OBJ with one ``vn`` per face (hard edges, ``f 1//1 2//1 3//1``)."""
    import trimesh
    box = trimesh.creation.box()
    un, inv = np.unique(np.round(box.face_normals, 6), axis=0, return_inverse=True)
    lines = [f"v {x} {y} {z}" for x, y, z in box.vertices] + [f"vn {x} {y} {z}" for x, y, z in un]
    lines += [f"f {a + 1}//{inv[i] + 1} {b + 1}//{inv[i] + 1} {c + 1}//{inv[i] + 1}"
              for i, (a, b, c) in enumerate(box.faces)]
    path.write_text("\n".join(lines) + "\n")
    return path
