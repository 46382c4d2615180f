"""One conformance suite for every registered method (scikit-learn's
``parametrize_with_checks`` model): finite, non-negative, deterministic, background
untouched, and within the method's declared NMSE bound against the references."""
import pytest

from shadebench.core.corpus import get_scene
from shadebench import conformance
from shadebench.renderer.registry import PRIMITIVE, get_method, methods
from tests.conftest import render_method

METHODS = sorted(methods()) + sorted(methods(PRIMITIVE))
# {method: {check: why}}: checks a registered method is known to fail (strict expected failures)
_PAST_EDGE = ("draws antialiasing fragments past the image edge on lines-random (1-4 in the quick"
              " set); the scoring drops them (Fragments.merged keeps the image's pixels only), the"
              " check names them")
EXPECTED_FAILED_CHECKS: dict = {m: {"in-image": _PAST_EDGE} for m in ("gupta-sproull", "l3-area", "l6-conical")}
STRUCTURAL = {"writes-only-out", "covered-only", "all-covered", "finite", "non-negative", "deterministic",
              "drew", "in-range", "in-image"}


@conformance.parametrize_with_checks(METHODS, expected_failed_checks=EXPECTED_FAILED_CHECKS)
def test_method_conforms(method, check, prepared):
    """shadebench.conformance's named checks, one item per (method, check), every corpus
    scene (or primitive set) it runs on: the checks a plug-in author runs on their own."""
    found = conformance.assert_check(method, check, quick=True, prepared=prepared)
    ran = [f for f in found if f.check == check]
    assert ran, f"{method} runs on no corpus scene"
    m = get_method(method, PRIMITIVE) if method in methods(PRIMITIVE) else get_method(method)
    if check in STRUCTURAL:  # run on every scene the method runs on, textured or not
        assert all(f.passed is True for f in ran), [f for f in ran if f.passed is not True]
    if check == "within-measured-bound":
        from shadebench.core.primitive_sets import get_primitive_set
        spec = (lambda n: get_primitive_set(n, True)) if m.kind == PRIMITIVE else (lambda n: get_scene(n, True))
        # every registered method has a measured bound on every scene it applies to
        assert all(f.passed is True for f in ran if m.applicable(spec(f.scene)) is None), ran


def test_the_helper_marks_expected_failures_strict_and_groups_a_methods_checks():
    mark = conformance.parametrize_with_checks(["phong", "bresenham"],
                                               expected_failed_checks={"phong": {"finite": "a reason"}})
    params = {p.id: p for p in mark.args[1]}
    assert set(params) == {f"phong-{c}" for c in conformance.FRAME_CHECKS} | {
        f"bresenham-{c}" for c in conformance.PRIMITIVE_CHECKS}
    xfail = [m for m in params["phong-finite"].marks if m.name == "xfail"]
    assert xfail and xfail[0].kwargs == {"reason": "a reason", "strict": True}
    assert not [m for m in params["phong-deterministic"].marks if m.name == "xfail"]
    groups = {m.args[0] for p in params.values() for m in p.marks if m.name == "xdist_group"}
    assert groups == {"conformance-phong", "conformance-bresenham"}
    with pytest.raises(ValueError, match="unknown check"):
        conformance.run_check("phong", "in-range")


def test_a_failing_check_names_the_method_scene_and_check():
    import dataclasses
    info = methods()["phong"]

    def negative(scene_arrays, raster, out, **params):
        info.shade(scene_arrays, raster, out, **params)
        out[raster.ids >= 0] *= -1.0
    bad = dataclasses.replace(info, shade=negative)
    with pytest.raises(conformance.ConformanceError, match=r"phong\S* on sphere-low: non-negative: negative radiance"):
        conformance.assert_check(bad, "non-negative", scenes=["sphere-low"])
    assert all(f.passed for f in conformance.assert_check(bad, "deterministic", scenes=["sphere-low"]))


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
