"""The package layout and its layers (README "Layout", DESIGN.md "The layers").

Every import of a shadebench module, at module level or inside a function, is read from the
source with :mod:`ast` and checked against the picture: a package may import only packages
of lower layers (and itself); ``renderer`` and ``references`` do not know each other; no
bare ``renderer``/``evaluation``/... import; no import circle between modules.
"""
from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
# package -> the shadebench packages it may import (besides itself)
ALLOWED = {
    "core": set(),
    "renderer": {"core"},
    "references": {"core"},
    "evaluation": {"core", "renderer", "references"},
    "reporting": {"core", "renderer", "references", "evaluation"},
    "api": {"core", "renderer", "references", "evaluation"},
    "conformance": {"core", "renderer", "references", "evaluation"},
    "cli": {"core", "renderer", "references", "evaluation", "reporting", "api"},
    "__main__": {"cli"},
    "shadebench": {"api", "conformance"},  # the package's __init__: the public API, lazily
}
BARE = {"core", "renderer", "references", "evaluation", "reporting"}
# inside a package: sub-package (or top-level module) -> the siblings it may import. A name
# missing here may import no sibling (renderer.raster, renderer.primitives, evaluation.metrics).
INTERNAL = {
    "renderer": {
        # the fused frame's kernel runs the raster pass's z-buffer band by band (never back up)
        "shading": {"codegen", "raster"},
        "fused_frame": {"raster", "shading"},  # a whole phong frame: spans, then the fused kernel
        "texture": {"codegen", "shading"},
        "scene_arrays": {"raster", "texture"},
        "glsl": {"shading"},
        "registry": {"methods", "glsl_method", "contracts"},  # the registrations at run time; GLSL files
        "contracts": {"raster", "scene_arrays"},  # the methods' argument types (type checking only)
        "glsl_method": {"glsl"},  # a GLSL method file drawn by renderer.glsl's GL context
        # ... and fused_frame: phong's registration declares its fused whole frame
        "methods": {"registry", "codegen", "threads", "raster", "shading", "texture", "primitives",
                    "fused_frame"},
    },
    "evaluation": {
        # timing: the estimator, no shadebench imports, under every timed layer
        "runner": {"metrics", "watchdog", "stored", "timing"},
        "benchmarks": {"metrics", "runner", "stored", "timing"},
        "analysis": {"metrics", "runner", "stored", "benchmarks", "timing", "sweep"},
        "claims": {"metrics", "runner", "stored", "benchmarks", "analysis", "timing"},
        "animate": {"metrics", "runner", "timing"},
        "sweep": {"runner", "timing"},  # a worker's seconds in timing loops, counted by the client
        "precompile": {"runner", "timing"},  # timing.Stopwatch: each first call's seconds
        "stored": {"timing"},  # the run ids timed in this process (a claim's provenance)
    },
}


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT)
        if rel.parts[0] in {"tests", "build", ".git"} or any(p.startswith(".") for p in rel.parts):
            continue
        if rel.parts[0] not in ALLOWED and rel.stem not in ALLOWED and rel.name != "__init__.py":
            continue
        name = ".".join(("shadebench",) + rel.with_suffix("").parts)
        name = name.removesuffix(".__init__")
        yield name, path


def _imports(name: str, path: Path):
    """(imported module, line) for every shadebench import in the file."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    package = name if is_pkg else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            yield mod, node.lineno
            for a in node.names:  # "from shadebench.renderer import kernels" imports a module
                yield f"{mod}.{a.name}", node.lineno


def _layer(mod: str) -> str | None:
    parts = mod.split(".")
    if parts[0] != "shadebench" or len(parts) < 2:
        return None
    return parts[1]


def test_every_package_folder_is_installed():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    found = {"shadebench"} | {
        ".".join(("shadebench",) + p.parent.relative_to(ROOT).parts)
        for p in ROOT.rglob("__init__.py")
        if p.parent != ROOT and p.parent.relative_to(ROOT).parts[0] in BARE}
    assert found == listed, f"pyproject packages differ from the folders: {found ^ listed}"


def test_imports_point_down_only():
    bad = []
    for name, path in _modules():
        own = _layer(name)
        own = own if own else name
        for mod, line in _imports(name, path):
            head = mod.split(".")[0]
            if head in BARE:
                bad.append(f"{path.relative_to(ROOT)}:{line}: bare import {mod!r}")
                continue
            layer = _layer(mod)
            if layer is None or layer == own:
                continue
            if layer not in ALLOWED.get(own, set()):
                bad.append(f"{path.relative_to(ROOT)}:{line}: {own} imports {mod}")
    assert not bad, "layer violations:\n" + "\n".join(bad)


def test_no_import_circles():
    names = dict(_modules())
    graph = {n: set() for n in names}
    for name, path in names.items():
        for mod, _ in _imports(name, path):
            if mod in names and mod != name and not name.startswith(mod + "."):
                graph[name].add(mod)
    # Tarjan-free: depth-first search for a back edge
    state, stack, cycles = {}, [], []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                cycles.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)
    # a package __init__ importing its own sub-module is not a circle of ideas
    cycles = [c for c in cycles if not all(c[0].startswith(x) or x.startswith(c[0]) for x in c)]
    assert not cycles, "import circles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_layer_checker_catches_a_violation(tmp_path):
    """The checker itself can fail: a renderer module importing evaluation is reported."""
    f = tmp_path / "bad.py"
    f.write_text("from shadebench.evaluation.metrics import nmse\nimport renderer.raster\n")
    found = [(m, _layer(m)) for m, _ in _imports("shadebench.renderer.bad", f)]
    assert ("shadebench.evaluation.metrics", "evaluation") in found
    assert "evaluation" not in ALLOWED["renderer"]
    assert any(m.split(".")[0] in BARE for m, _ in found)


def test_no_generic_top_level_names_outside_the_checkout(tmp_path):
    """Run from another directory: shadebench.* imports, the bare folder names do not."""
    code = ("import importlib.util, shadebench.renderer, shadebench.core.scenes;"
            "print([n for n in ('evaluation', 'renderer', 'references', 'reporting', 'core')"
            " if importlib.util.find_spec(n) is not None])")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, check=True, env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


def _sibling(mod: str, package: str) -> str | None:
    parts = mod.split(".")
    if len(parts) >= 3 and parts[0] == "shadebench" and parts[1] == package:
        return parts[2]
    return None


def _internal_violations(name: str, path: Path) -> list[str]:
    parts = name.split(".")
    if len(parts) < 3 or parts[1] not in INTERNAL:
        return []
    package, own = parts[1], parts[2]
    allowed = INTERNAL[package].get(own, set())
    bad = []
    for mod, line in _imports(name, path):
        other = _sibling(mod, package)
        if other and other != own and other not in allowed:
            bad.append(f"{path.name}:{line}: {package}.{own} imports {mod}")
    return bad


def test_sub_packages_import_down_only():
    """renderer/ and evaluation/ by concept: e.g. the 2-D primitives know nothing of shading,
    the raster pass nothing of the methods, the runner nothing of the claims."""
    bad = []
    for name, path in _modules():
        bad += [f"{path.relative_to(ROOT)}: {b}" for b in _internal_violations(name, path)]
    assert not bad, "sub-package violations:\n" + "\n".join(bad)


def test_sub_package_checker_catches_a_violation(tmp_path):
    f = tmp_path / "bad.py"
    f.write_text("from shadebench.renderer.shading.specular import FUNCTIONS\n"
                 "from shadebench.renderer.primitives import pixel_models\n")
    bad = _internal_violations("shadebench.renderer.primitives.bad", f)
    assert bad and all("renderer.shading" in b for b in bad)
    f.write_text("from shadebench.evaluation.claims.claim_registry import claims\n")
    assert _internal_violations("shadebench.evaluation.runner.bad", f)


TIMERS = ("perf_counter", "process_time", "monotonic")


def _timer_uses(folders) -> list:
    """(file, line, name) of every clock read in ``folders`` outside the measurement engine
    (``evaluation/timing/``): every speed figure is timed by the engine."""
    found = []
    for folder in folders:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if "timing" in path.relative_to(ROOT).parts[:2]:
                continue
            tree = ast.parse(path.read_text(), str(path))
            for node in ast.walk(tree):
                name = None
                if isinstance(node, ast.Attribute) and node.attr in TIMERS:
                    name = node.attr
                elif isinstance(node, ast.ImportFrom) and node.module == "time":
                    hit = [a.name for a in node.names if a.name in TIMERS]
                    name = hit[0] if hit else None
                if name:
                    found.append((str(path.relative_to(ROOT)), node.lineno, name))
    return sorted(found)


def test_no_clock_outside_the_measurement_engine():
    """No timing loop or ratio estimator outside ``evaluation/timing``: evaluation/ and
    reporting/ read no clock (a first call, a stage's wall time, a watchdog limit use the
    engine's ``Stopwatch``)."""
    assert _timer_uses(("evaluation", "reporting")) == []


def test_clock_checker_catches_a_clock(tmp_path, monkeypatch):
    import tests.test_layers as me
    (tmp_path / "evaluation").mkdir()
    (tmp_path / "evaluation" / "loop.py").write_text("import time\nt0 = time.perf_counter()\n"
                                                    "from time import process_time\n")
    monkeypatch.setattr(me, "ROOT", tmp_path)
    assert [(f, n) for f, _, n in me._timer_uses(("evaluation",))] == [
        ("evaluation/loop.py", "perf_counter"), ("evaluation/loop.py", "process_time")]


def _private_uses(root: Path) -> list:
    """(file, line, name) of every private name (``_x``) of a shadebench module in another
    folder that a module outside tests/ imports or reads (``from m import _x``, ``m._x``)."""
    found = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root)
        if rel.parts[0] in {"tests", "scripts", "build"} or "__pycache__" in rel.parts:
            continue
        tree = ast.parse(path.read_text(), str(path))
        here, modules = rel.parent.parts, {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("shadebench"):
                parts = tuple(node.module.split(".")[1:])
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__") and parts[:-1] != here:
                        found.append((str(rel), node.lineno, f"{node.module}.{a.name}"))
                    modules[a.asname or a.name] = parts + (a.name,)  # may be a module
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.attr.startswith("_") and not node.attr.startswith("__"):
                mod = modules.get(node.value.id)
                if mod is not None and mod[:-1] != here:
                    found.append((str(rel), node.lineno, ".".join(("shadebench",) + mod + (node.attr,))))
    return sorted(found)


def test_no_module_reads_another_folders_private_names():
    """A name another folder needs is public: its module documents it."""
    assert _private_uses(ROOT) == []


def test_private_name_checker_catches_both_forms(tmp_path):
    (tmp_path / "reporting").mkdir()
    (tmp_path / "reporting" / "page.py").write_text(
        "from shadebench.core.geometry import _rotation\nfrom shadebench.core import geometry\n"
        "geometry._MESH_CACHE.pop(1)\nfrom shadebench.reporting.tables import _fmt\n")
    assert [(n, line) for _, line, n in _private_uses(tmp_path)] == [
        ("shadebench.core.geometry._rotation", 1), ("shadebench.core.geometry._MESH_CACHE", 3)]
