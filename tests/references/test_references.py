"""Mitsuba references: the BSDF plugins against the analytic model, agreement with the
rasteriser, image orientation, the cache."""
import numpy as np
import pytest

from shadebench.core.scenes import Camera, Light, Material, SceneObject, SceneSpec
from tests.conftest import render_method


@pytest.fixture(scope="module")
def mi():
    from shadebench.references.mitsuba_setup import load_mitsuba
    return load_mitsuba()


def _analytic(model, ka, kd, ks, n, wi, wo):
    """Reference formula in the local frame (N = z): kd cos + ks s^n, for cos > 0."""
    cos_l = wo[:, 2]
    if model == "phong":
        s = 2 * cos_l * wi[:, 2] - (wo * wi).sum(1)
    else:
        h = wi + wo
        s = h[:, 2] / np.linalg.norm(h, axis=1)
    spec = ks * np.where(s > 0, np.maximum(s, 0) ** n, 0)
    return np.where((cos_l > 0)[:, None], kd[None] * cos_l[:, None] + spec[:, None], 0)


def _directions(rng, k):
    v = rng.normal(size=(k, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("model", ["phong", "blinn"])
@pytest.mark.parametrize("n", [1.0, 30.0, 1000.0])
def test_bsdf_eval_equals_analytic_model(mi, model, n):
    import drjit as dr
    rng = np.random.default_rng(3)
    k = 2000
    wi = _directions(rng, k); wi[:, 2] = np.abs(wi[:, 2])
    wo = _directions(rng, k)
    kd = np.array([0.7, 0.5, 0.3])
    bsdf = mi.load_dict({"type": f"shadebench_{model}", "ka": 0.1, "ks": 0.6, "n": n,
                         "kd_r": kd[0], "kd_g": kd[1], "kd_b": kd[2]})
    expect = _analytic(model, 0.1, kd, 0.6, n, wi, wo)
    scalar = not dr.is_jit_v(mi.Float)
    if scalar:
        got = []
        for a, b in zip(wi[:200], wo[:200]):
            si = dr.zeros(mi.SurfaceInteraction3f); si.wi = mi.Vector3f(a)
            got.append(np.array(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(b))))
        got, expect = np.array(got), expect[:200]
    else:
        si = dr.zeros(mi.SurfaceInteraction3f, k)
        si.wi = mi.Vector3f(wi.T.astype(np.float32))
        got = np.array(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(wo.T.astype(np.float32)))).T
    # float32 inputs: relative error of s^n grows like n * 2^-24
    tol = 1e-5 + 4e-7 * n
    assert np.abs(got - expect).max() / max(expect.max(), 1e-6) < tol


def test_phong_agrees_with_mitsuba_on_every_quick_scene(prepared, quick_specs):
    from shadebench.evaluation.metrics import score_image
    from shadebench.references.render import render_reference
    for name, spec in quick_specs.items():
        ref = render_reference(spec)
        # textured scenes: the exact texture method is Phong with kd T(u, v)
        method = "tex-perspective" if "texture" in spec.provides else "phong"
        img = render_method(method, prepared[name])
        rec = score_image(img, ref.rgb, ref.alpha, prepared[name].raster.ids)
        assert rec["nmse"] <= 1e-6, (name, rec["nmse"])
        assert rec["coverage_mismatch"] <= 5, (name, rec["coverage_mismatch"])


def test_orientation_matches_on_an_asymmetric_scene():
    """A sphere up and to the right, a smaller one down and left, light from the left:
    the two renderers must agree pixel for pixel, so neither image is flipped."""
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.references.render import render_reference
    spec = SceneSpec(
        name="asymmetric", description="orientation test",
        objects=(SceneObject({"kind": "icosphere", "subdivisions": 2, "radius": 0.6},
                             Material("blinn", kd=(0.9, 0.2, 0.1)), {"translate": (0.8, 0.6, 0)}),
                 SceneObject({"kind": "icosphere", "subdivisions": 2, "radius": 0.3},
                             Material("phong", kd=(0.1, 0.8, 0.2)), {"translate": (-0.9, -0.7, 0)})),
        lights=(Light("point", (-3.0, 1.0, 3.0), (20.0, 20.0, 20.0)),),
        camera=Camera((0.0, 0.0, 4.0), (0, 0, 0), (0, 1, 0), 50.0), resolution=(96, 64))
    ref = render_reference(spec)
    prep = prepare(spec)
    ours = prep.raster.ids >= 0
    assert (ours ^ (ref.alpha > 0.5)).sum() <= 2
    h, w = ours.shape
    assert ours[: h // 2, w // 2:].sum() > ours[h // 2:, : w // 2].sum() > 0  # big one top right
    img = render_method("phong", prep)
    both = ours & (ref.alpha > 0.5)
    assert np.abs(img[both] - ref.rgb[both]).max() < 1e-4


def test_reference_cache_hit_is_identical_and_atomic(quick_specs):
    from shadebench.core.cache import cache_dir
    from shadebench.references.render import render_reference
    spec = quick_specs["sphere-low"]
    a = render_reference(spec)
    b = render_reference(spec)
    assert b.cached and a.path == b.path
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.alpha, b.alpha)
    assert set(np.unique(b.alpha)) <= {0.0, 1.0}
    assert not list(cache_dir("references").glob(".*tmp*"))
    assert b.meta["scene_hash"] == spec.hash and b.meta["variant"] in ("llvm_ad_rgb", "scalar_rgb")


def test_supersampled_reference_averages_subpixel_grid(quick_specs):
    from shadebench.references.render import render_reference
    spec = quick_specs["sphere-low"].with_resolution(32)
    one = render_reference(spec, spp=1)
    four = render_reference(spec, spp=4)
    edge = (four.alpha > 0) & (four.alpha < 1)
    assert edge.any()  # partial coverage on the silhouette
    assert set(np.unique(four.alpha)) <= {0.0, 0.25, 0.5, 0.75, 1.0}
    with pytest.raises(ValueError, match="square"):
        render_reference(spec, spp=3)


def test_variant_probe_reports_a_reason():
    from shadebench.references.mitsuba_setup import probe_variant
    ok, reason = probe_variant("scalar_rgb")
    assert ok and "scalar_rgb" in reason


def test_scalar_fallback_renders_the_same_reference(tmp_path):
    """The fallback variant (used when the LLVM probe fails) gives the same image."""
    import os

    from shadebench.references.mitsuba_setup import probe_variant
    if not probe_variant("llvm_ad_rgb")[0]:
        pytest.skip("llvm_ad_rgb does not work on this machine: nothing to compare with")
    import subprocess
    import sys
    code = ("from shadebench.core.corpus import get_scene; from shadebench.references.render import render_reference;"
            "import numpy as np; s = get_scene('sphere-low', quick=True).with_resolution(48);"
            "r = render_reference(s); np.save(r'%s', np.dstack([r.rgb, r.alpha])); print(r.meta['variant'])")
    out = {}
    for variant in ("scalar_rgb", "llvm_ad_rgb"):
        env = dict(os.environ, SHADEBENCH_MITSUBA_VARIANT=variant,
                   SHADEBENCH_CACHE=str(tmp_path / variant))
        path = tmp_path / f"{variant}.npy"
        proc = subprocess.run([sys.executable, "-c", code % path], capture_output=True, text=True,
                              env=env, timeout=300)
        assert proc.returncode == 0, proc.stderr[-500:]
        assert proc.stdout.strip().endswith(variant)
        out[variant] = np.load(path)
    assert np.array_equal(out["scalar_rgb"][..., 3], out["llvm_ad_rgb"][..., 3])
    assert np.abs(out["scalar_rgb"] - out["llvm_ad_rgb"]).max() < 1e-4
