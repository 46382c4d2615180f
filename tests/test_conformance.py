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
    findings = conformance.check_frame(methods()[method], prepared[scene], quick=True)
    if findings and findings[0].check == "applicable":
        pytest.skip(findings[0].message)
    failed = [f"{f.check}: {f.message}" for f in findings if f.passed is False]
    assert not failed, failed
    by = {f.check: f for f in findings}
    assert set(by) == {"writes-only-out", "covered-only", "all-covered", "finite", "non-negative",
                       "deterministic", "within-bound", "within-measured-bound"}
    # the structural checks run on every scene the method runs on, textured or not
    for c in ("writes-only-out", "covered-only", "all-covered", "finite", "non-negative", "deterministic"):
        assert by[c].passed is True, c
    if methods()[method].applicable(prepared[scene].spec) is None:
        # every registered method has a measured bound on every scene it applies to
        assert by["within-measured-bound"].passed is True, by["within-measured-bound"].message


DOUBLED = [("gouraud", "sphere-low"), ("phong-b7", "exponents"), ("v4-approx", "sphere-med"),
           ("s2-surface", "torus"), ("sa-adaptive", "sphere-high")]


@pytest.mark.parametrize("method,scene", DOUBLED)
def test_a_doubled_error_on_one_scene_fails_conformance(method, scene, prepared):
    """The method's frame with its error against the reference scaled by sqrt(2) (NMSE exactly
    doubled) on one scene fails its measured bound, and only that check fails."""
    import dataclasses
    import functools

    import numpy as np

    from shadebench.references.render import render_reference
    info = methods()[method]
    ref = render_reference(prepared[scene].spec)

    @functools.wraps(info.shade)  # the same signature and defaults: the same label
    def doubled(scene_arrays, raster, out, **params):
        info.shade(scene_arrays, raster, out, **params)
        covered = raster.ids >= 0
        out[covered] = ref.rgb[covered] + np.sqrt(2.0) * (out[covered] - ref.rgb[covered])
        np.maximum(out, 0.0, out=out)  # stays a valid (non-negative) image

    worse = dataclasses.replace(info, shade=doubled)
    assert worse.label == info.label  # the same method, so its measured bounds apply
    clean = {f.check: f.passed for f in conformance.check_frame(info, prepared[scene], ref, quick=True)}
    assert clean["within-measured-bound"] is True
    with pytest.raises(conformance.ConformanceError, match="within-measured-bound"):
        conformance.check(worse, scenes=[scene], quick=True)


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


def test_a_method_that_writes_the_scene_fails_writes_only_out_and_the_scene_is_restored(prepared):
    import dataclasses

    import numpy as np
    info = methods()["phong"]

    def vandal(scene_arrays, raster, out, **params):
        info.shade(scene_arrays, raster, out, **params)
        scene_arrays.mat_kd[...] = 0.0
    prep = prepared["sphere-low"]
    kd = prep.scene.mat_kd.copy()
    findings = {f.check: f for f in conformance.check_frame(dataclasses.replace(info, shade=vandal), prep, quick=True)}
    assert findings["writes-only-out"].passed is False and "scene (mat_kd)" in findings["writes-only-out"].message
    assert np.array_equal(prep.scene.mat_kd, kd)  # restored for every later test on this scene
