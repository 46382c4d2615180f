"""One conformance suite for every registered method (scikit-learn's
``parametrize_with_checks`` model): finite, non-negative, deterministic, background
untouched, and within the method's declared NMSE bound against the references."""
import pytest

from shadebench.core.corpus import get_scene, scene_names
from shadebench import conformance
from shadebench.renderer.registry import methods
from tests.conftest import render_method

METHODS = sorted(methods())


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene", scene_names())
def test_method_conforms(method, scene, prepared):
    """shadebench.conformance.check_frame: the checks a plug-in author runs on their own."""
    findings = conformance.check_frame(methods()[method], prepared[scene])
    if findings and findings[0].check == "applicable":
        pytest.skip(findings[0].message)
    failed = [f"{f.check}: {f.message}" for f in findings if f.passed is False]
    assert not failed, failed
    assert {f.check for f in findings} == {"covered-only", "all-covered", "finite", "non-negative",
                                           "deterministic", "within-bound"}


def test_gouraud_is_worse_than_phong_and_improves_with_density(prepared):
    from shadebench.evaluation.metrics import score_image
    from shadebench.references.render import render_reference
    errs = {}
    for scene in ("sphere-low", "sphere-med", "sphere-high"):
        ref = render_reference(get_scene(scene, quick=True))
        for m in ("gouraud", "phong"):
            img = render_method(m, prepared[scene])
            errs[m, scene] = score_image(img, ref.rgb, ref.alpha, prepared[scene].raster.ids)["nmse"]
    assert errs["gouraud", "sphere-low"] > 1e3 * errs["phong", "sphere-low"]
    assert errs["gouraud", "sphere-low"] > errs["gouraud", "sphere-med"] > errs["gouraud", "sphere-high"]
