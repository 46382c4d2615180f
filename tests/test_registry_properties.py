"""Method properties live on the registry, not beside it.

A module-level tuple, list, set or dict naming two or more registered methods, outside the
two registries' own modules (``renderer/methods/``: where methods are registered;
``evaluation/claims/``: where each claim's reading names what it compares), is a side list:
a new method silently gets nothing from it. Such a property is a field of ``MethodInfo``
(``tags``, ``variants``, ``figures``, ``animations``, ``same_kernel``, ``fused_frame``), of
``SpecularFunction``, or a scene tag (``core.corpus.TAGS``).
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from shadebench.renderer.registry import RegistryError, methods, register_method, tagged, unregister

ROOT = Path(__file__).resolve().parent.parent
REGISTRIES = (ROOT / "renderer" / "methods", ROOT / "evaluation" / "claims")


def _names() -> set:
    return set(methods(None))


def side_lists(source: str, names: set) -> list[tuple[int, str, list]]:
    """(line, target, method names) of every module-level assignment in ``source`` whose value
    holds two or more string constants that are method names or labels (``name[k=v]``)."""
    found = []
    for node in ast.parse(source).body:
        value = getattr(node, "value", None) if isinstance(node, (ast.Assign, ast.AnnAssign)) else None
        if value is None:
            continue
        hits = [n.value for n in ast.walk(value) if isinstance(n, ast.Constant)
                and isinstance(n.value, str) and n.value.partition("[")[0] in names]
        if len(hits) >= 2:
            target = node.targets[0] if isinstance(node, ast.Assign) else node.target
            found.append((node.lineno, ast.unparse(target), hits))
    return found


def test_the_check_finds_a_side_list():
    names = {"phong", "flat", "tex-subdivide"}
    src = ('FAST = ("phong", "flat")\nX = {"a": "tex-subdivide[k=4]", "b": "phong"}\n'
           'ONE = "phong"\nPAIR = ("phong", "other")\n')
    assert [(line, target) for line, target, _ in side_lists(src, names)] == [(1, "FAST"), (2, "X")]


def test_no_module_level_list_of_method_names_outside_the_registries():
    names = _names()
    assert len(names) >= 50
    offenders = []
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT)
        if rel.parts[0] in ("tests", "scripts") or "__pycache__" in rel.parts \
                or any(r in path.parents for r in REGISTRIES):
            continue
        offenders += [f"{rel}:{line} {target} names {hits}" for line, target, hits
                      in side_lists(path.read_text(), names)]
    assert not offenders, "side lists of methods (make them registry properties):\n" + "\n".join(offenders)


def test_tags_select_the_methods_that_carry_them():
    assert set(tagged("op-counts")) == {"phong", "flat", "s1-quadratic", "s2-surface", "s3-chebyshev",
                                        "sa-adaptive", "comb-b7-v4-sa", "v4-approx", "v0-span"}
    assert set(tagged("v1-fit")) == {"v1-dichotomy", "v1-dichotomy-linear", "v1-dichotomy-minimax",
                                     "v1-dichotomy-minimax-linear"}
    register_method("tag-probe", family="demo", description="probe", tags=("op-counts",))(
        lambda scene, raster, out: None)
    try:
        assert tagged("op-counts")[-1] == "tag-probe"  # a new method joins by its tag alone
    finally:
        unregister("tag-probe")
    with pytest.raises(RegistryError, match="unknown tag"):
        register_method("tag-bad", family="demo", description="probe", tags=("no-such-tag",))
    with pytest.raises(RegistryError, match="unknown method tag"):
        tagged("no-such-tag")


def test_texture_configs_and_chapter_4_figures_come_from_the_registry():
    from shadebench.evaluation.analysis.texture_costs import uv_configs
    labels = [c[0] for c in uv_configs()]
    assert {"tex-affine", "tex-subdivide", "tex-subdivide[k=4]", "tex-subdivide[k=32]",
            "tex-constant-z", "tex-constant-z[fixed=False]", "tex-heckbert", "tex-cross-ratio"} <= set(labels)
    by_label = {c[0]: c for c in uv_configs()}
    assert by_label["tex-subdivide[k=32]"][1:] == ("subdivide_kernel", (32,))
    assert by_label["tex-constant-z"][1:] == ("constant_z_kernel", (True,))
    from shadebench.reporting.chapter4 import _maps, _variants
    assert {m.label for m in _variants()} == {"tex-subdivide[k=4]", "tex-subdivide[k=8]",
                                               "tex-subdivide[k=32]", "tex-constant-z[fixed=False]"}
    assert [(stem, scene) for stem, scene, _, _ in _maps()][0] == ("ch4-tex-affine", "checker-plane")


def test_every_registered_method_takes_its_contracts_positional_arguments():
    """renderer/contracts.py: a frame method's first three parameters are (scene, raster,
    out), a primitive method's first is the set; the rest have defaults (its --param)."""
    import inspect
    from shadebench.renderer.contracts import CONTRACTS, FrameMethod, PrimitiveMethod
    assert CONTRACTS["frame"][0] is FrameMethod and CONTRACTS["primitive"][0] is PrimitiveMethod
    for kind, (_, positional) in CONTRACTS.items():
        for m in methods(kind).values():
            params = list(inspect.signature(m.shade).parameters.values())
            assert len(params) >= positional, m.name
            assert all(p.default is inspect.Parameter.empty for p in params[:positional]), m.name
            assert all(p.default is not inspect.Parameter.empty or p.kind is p.VAR_KEYWORD
                       for p in params[positional:]), m.name
