"""The public Python API and its documentation: every example in the numpydoc docstrings of
the public modules runs (doctest), imported as ``shadebench.*`` as a user imports them."""
import doctest
import importlib

import pytest

DOCUMENTED = ("shadebench.api", "shadebench.conformance", "shadebench.renderer.registry",
              "shadebench.evaluation.runner.records", "shadebench.evaluation.timing",
              "shadebench.evaluation.analysis.size_curve", "shadebench.evaluation.claims.headline")


@pytest.mark.parametrize("name", DOCUMENTED)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name}: no examples"
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


def test_top_level_names():
    import shadebench
    assert set(shadebench.__all__) == {"score", "claim", "methods", "scenes", "render", "conformance",
                                       "register_method"}
    assert callable(shadebench.score) and callable(shadebench.conformance.check)
    assert set(shadebench.__all__) <= set(dir(shadebench))
    with pytest.raises(AttributeError):
        shadebench.no_such_function  # noqa: B018


def test_score_of_a_primitive_method_has_the_same_schema():
    import shadebench
    frame = shadebench.score("phong", scenes=["sphere-low"], quick=True, repeats=1)
    prim = shadebench.score("l2-counter", scenes=["lines-star"], quick=True, repeats=1)
    for df in (frame, prim):
        assert list(df.index.names) == ["method", "scene"]
        assert {"status", "failure", "time_ms", "time_ms_low", "time_ms_high"} <= set(df.columns)
        assert (df.status == "ok").all() and df.failure.isna().all()
    assert prim.rms_coverage_error.iloc[0] < 0.5


def test_render_refuses_a_primitive_method():
    import shadebench
    from shadebench.renderer.registry import RegistryError
    with pytest.raises(RegistryError, match="primitive method"):
        shadebench.render("l2-counter", "sphere-low", quick=True)


NOTEBOOK = """
import shadebench

@shadebench.register_method("nb-grey", family="demo", description="one grey over the coverage")
def nb_grey(scene, raster, out, level: float = 0.5):
    out[raster.ids >= 0] = level

df = shadebench.score("nb-grey", scenes=["sphere-low", "torus"], quick=True, repeats=1)
assert list(df.index) == [("nb-grey", "sphere-low"), ("nb-grey", "torus")], df.index
assert (df.status == "ok").all(), df.failure.tolist()
assert (df.timing_processes >= 2).all() and (df.speedup_low <= df.speedup).all()

def plain(scene, raster, out):  # not registered: the function itself
    out[raster.ids >= 0] = 0.25
one = shadebench.score(plain, scenes=["sphere-low"], quick=True, repeats=1)
assert one.loc[("plain", "sphere-low"), "status"] == "ok"
print("notebook ok")
"""


def test_a_method_defined_in_main_is_registered_and_scored(tmp_path):
    """A notebook-style script: a method defined in ``__main__`` (so the timing processes get
    it by value), registered, scored on two scenes: a (method, scene)-indexed DataFrame."""
    import os
    import subprocess
    import sys
    script = tmp_path / "notebook.py"
    script.write_text(NOTEBOOK)
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                          timeout=600, env=dict(os.environ))
    assert proc.returncode == 0 and "notebook ok" in proc.stdout, proc.stderr[-3000:]


def test_claim_returns_a_result_with_its_json_form():
    import shadebench
    r = shadebench.claim("C-S3a")
    d = r.to_dict()
    assert d["id"] == "C-S3a" and d["verdict"] == r.verdict and d["thesis"].startswith("S3")
