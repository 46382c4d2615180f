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
    assert set(shadebench.__all__) == {"score", "claim", "methods", "scenes", "render", "conformance"}
    assert callable(shadebench.score) and callable(shadebench.conformance.check)
    with pytest.raises(AttributeError):
        shadebench.no_such_function  # noqa: B018


def test_score_of_a_primitive_method_has_the_same_schema():
    import shadebench
    frame = shadebench.score("phong", scenes=["sphere-low"], quick=True, repeats=1)
    prim = shadebench.score("l2-counter", scenes=["lines-star"], quick=True, repeats=1)
    for df in (frame, prim):
        assert {"scene", "method", "status", "failure", "time_ms", "time_ms_low", "time_ms_high"} <= set(df.columns)
        assert (df.status == "ok").all() and df.failure.isna().all()
    assert prim.rms_coverage_error.iloc[0] < 0.5


def test_render_refuses_a_primitive_method():
    import shadebench
    from shadebench.renderer.registry import RegistryError
    with pytest.raises(RegistryError, match="primitive method"):
        shadebench.render("l2-counter", "sphere-low", quick=True)
