"""One conformance suite for every registered method (scikit-learn's
``parametrize_with_checks`` model): finite, non-negative, deterministic, background
untouched, and within the method's declared NMSE bound against the references."""
import numpy as np
import pytest

from shadebench.core.corpus import get_scene, scene_names
from shadebench.renderer.registry import methods
from tests.conftest import render_method

METHODS = sorted(methods())


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scene", scene_names())
def test_method_conforms(method, scene, prepared):
    from shadebench.evaluation.metrics import score_image
    from shadebench.references.render import render_reference
    prep = prepared[scene]
    skip = methods()[method].applicable(prep.spec)
    if skip:
        pytest.skip(skip)
    a = render_method(method, prep, fill=-1.0)  # -1: a sentinel no method writes
    b = render_method(method, prep, fill=-1.0)
    covered = prep.raster.ids >= 0
    assert (a[~covered] == -1).all(), "wrote outside the covered pixels"
    assert (a[covered] != -1).all(axis=-1).all(), "left a covered pixel unshaded"
    a[~covered] = 0
    assert np.isfinite(a).all(), "NaN or infinity reached a pixel"
    assert (a >= 0).all(), "negative radiance"
    assert np.array_equal(a[covered], b[covered]), "not deterministic"
    bound = methods()[method].nmse_bound
    if bound is not None:
        ref = render_reference(get_scene(scene, quick=True))
        assert score_image(a, ref.rgb, ref.alpha, prep.raster.ids)["nmse"] <= bound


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
