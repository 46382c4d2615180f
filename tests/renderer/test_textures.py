"""Textures: the lookup, the uv convention against Mitsuba, the texture methods' derivations
(P4 recurrences, P5 holes and doubles), operation counts, and bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest

from shadebench.core.scenes import Camera, Light, Material, SceneError, SceneObject, SceneSpec
from shadebench.core.textures import TextureError, sample, texture_array, validate_texture

TEXTURED = ["checker-plane", "checker-plane-bilinear", "textured-cube", "textured-cube-nearest",
            "textured-sphere", "textured-sphere-nearest"]


@pytest.mark.parametrize("filt", ["nearest", "bilinear"])
@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_compiled_lookup_matches_numpy(filt, wrap):
    from shadebench.renderer.texture.sampling import FILTER_CODES, WRAP_CODES, sample_texture
    tex = texture_array(validate_texture({"source": "pattern", "size": 16}, "t"))
    rng = np.random.default_rng(0)
    uv = rng.uniform(-2.5, 2.5, size=(500, 2))
    want = sample(tex, uv[:, 0], uv[:, 1], filt, wrap)
    got = np.array([sample_texture(tex[None], 0, 16, 16, FILTER_CODES[filt], WRAP_CODES[wrap],
                                   u, v) for u, v in uv])
    assert np.abs(got - want).max() < 1e-6


def test_wrap_modes_and_bilinear_reproduce_texels():
    tex = texture_array(validate_texture({"source": "checker", "size": 8, "checks": 2}, "t"))
    c = (np.arange(8) + 0.5) / 8  # texel centres: bilinear returns the texel itself
    u, v = np.meshgrid(c, c)
    assert np.allclose(sample(tex, u, v, "bilinear", "repeat"), tex)
    assert np.allclose(sample(tex, u + 1, v - 3, "nearest", "repeat"), tex)
    assert np.allclose(sample(tex, -u, v, "nearest", "mirror"), tex)
    assert np.allclose(sample(tex, u * 0 + 7.0, v, "nearest", "clamp"), tex[:, [-1] * 8])


def _arrow_scene(filt):
    """A quad seen at an angle with the asymmetric ``arrow`` texture."""
    verts = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    return SceneSpec(
        name=f"arrow-{filt}", description="asymmetric texture on a tilted quad",
        objects=(SceneObject({"kind": "triangles", "vertices": verts, "faces": [[0, 1, 2], [0, 2, 3]],
                              "uvs": [[0, 0], [1, 0], [1, 1], [0, 1]]},
                             Material("phong", ka=1.0, kd=(1, 1, 1), ks=0.0, n=1),
                             {"rotate_deg": (-50.0, 20.0, 0.0)},
                             texture={"source": "arrow", "size": 32, "filter": filt,
                                      "wrap": "clamp"}),),
        lights=(Light("directional", (0.0, 0.0, -1.0), (0.5, 0.5, 0.5)),),
        camera=Camera((0.0, 0.0, 2.6), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 60.0),
        resolution=(96, 96))


@pytest.mark.parametrize("filt", ["nearest", "bilinear"])
def test_uv_orientation_matches_mitsuba_with_an_asymmetric_texture(filt):
    """tex-perspective agrees with Mitsuba; with the texture flipped in u or v (a wrong
    convention) it would not."""
    from shadebench.evaluation.metrics import score_image
    from shadebench.evaluation.runner.frames import prepare
    from shadebench.references.render import render_reference
    from tests.conftest import render_method
    spec = _arrow_scene(filt)
    prep = prepare(spec)
    ref = render_reference(spec)
    img = render_method("tex-perspective", prep)
    assert score_image(img, ref.rgb, ref.alpha, prep.raster.ids)["nmse"] <= 1e-6
    for flip in (0, 1):
        tex = prep.scene.textures
        saved = tex.texels.copy()
        tex.texels[0] = np.flip(saved[0], axis=flip)
        try:
            bad = render_method("tex-perspective", prep)
        finally:
            tex.texels[:] = saved
        assert score_image(bad, ref.rgb, ref.alpha, prep.raster.ids)["nmse"] > 1e-2


@pytest.mark.parametrize("scene", TEXTURED)
def test_exact_methods_agree_with_each_other(prepared, scene):
    """P4's recurrences and Heckbert's form give the exact texture coordinates (to rounding):
    the same image as tex-perspective, except at nearest-filter texel boundaries."""
    from tests.conftest import render_method
    prep = prepared[scene]
    ref = render_method("tex-perspective", prep)
    for m in ("tex-cross-ratio", "tex-heckbert"):
        img = render_method(m, prep)
        diff = np.abs(img - ref).max(axis=-1)
        assert (diff > 1e-9).mean() < 1e-3, m


def test_cross_ratio_recurrence_against_direct_evaluation():
    """n_{i+1} = n_i + W_B, d_{i+1} = d_i + (W_B - W_A) give s_i = t z_A / (z_B - t (z_B - z_A))."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        za, zb = rng.uniform(0.1, 50, size=2)
        wa, wb = 1 / za, 1 / zb
        m = int(rng.integers(1, 400))
        num, den = 0.0, m * wa
        for i in range(m + 1):
            t = i / m
            direct = t * za / (zb - t * (zb - za))
            assert abs(num / den - direct) < 1e-12
            num += wb
            den += wb - wa


def _counts(scene_name, kernel, prepared, **extra):
    from shadebench.renderer.texture.uv_pass import counting_module, run_kernel
    prep = prepared[scene_name]
    out = np.zeros((prep.raster.height, prep.raster.width, 3))
    ops, visits, _ = run_kernel(kernel, prep.scene, prep.raster, out, "none",
                             module=counting_module(), extra=extra.get("extra", ()))
    r = prep.raster
    pixels = int(np.maximum(r.span_x1 - r.span_x0 + 1, 0).sum())
    spans = int((r.span_x1 >= r.span_x0).sum())
    return ops, pixels, spans, visits, prep


@pytest.mark.parametrize("scene", ["textured-cube", "textured-sphere"])
def test_division_counts_are_counted(prepared, scene):
    ops, pixels, spans, _, _ = _counts(scene, "perspective_kernel", prepared)
    assert ops[0] == pixels and ops[1] == 2 * pixels and ops[2] == 3 * pixels
    ops, *_ = _counts(scene, "heckbert_kernel", prepared)
    assert ops[0] == 2 * pixels and ops[1] == 0
    ops, _, _, _, prep = _counts(scene, "cross_ratio_kernel", prepared)
    r = prep.raster
    single = int((r.span_x1 == r.span_x0).sum())  # one-pixel spans: u_A, no recurrence
    assert ops[0] == pixels - single and ops[3] == 2 * spans - single
    ops, *_ = _counts(scene, "affine_kernel", prepared)
    assert ops[0] == 0 and ops[3] == 0 and ops[2] == 2 * pixels


def test_p5_holes_and_doubles_with_and_without_the_fix(prepared):
    """Phased lines (fixed) reach every visible pixel exactly once with one division per line;
    unphased lines started at every span leave holes and visit pixels twice."""
    for scene in ("textured-cube", "textured-sphere"):
        for fixed in (True, False):
            ops, pixels, spans, visits, prep = _counts(scene, "constant_z_kernel", prepared,
                                                       extra=(fixed,))
            visible = prep.raster.ids >= 0
            holes = int((visible & (visits == 0)).sum())
            doubles = int(np.maximum(visits - 1, 0).sum())
            assert ops[0] == 0 and ops[3] == ops[9]  # divisions: one per line, none per pixel
            if fixed:
                assert holes == 0 and doubles == 0, scene
            else:
                assert holes > 0 and doubles > 0, scene
                assert ops[9] <= spans


# -- bad input --------------------------------------------------------------------------

def _spec(texture, geometry=None):
    return SceneSpec(name="bad", description="", objects=(SceneObject(
        geometry or {"kind": "plane"}, Material(), texture=texture),),
        lights=(Light("point", (0, 2, 0), (1, 1, 1)),))


@pytest.mark.parametrize("texture, field", [
    ({"source": "checker", "filter": "trilinear"}, "filter"),
    ({"source": "checker", "wrap": "border"}, "wrap"),
    ({"source": "checker", "size": 0}, "size"),
    ({"source": "noise"}, "source"),
])
def test_bad_texture_specs_name_the_field(texture, field):
    with pytest.raises((SceneError, TextureError), match=field):
        _spec(texture)


@pytest.mark.parametrize("uvs, what", [([[0, 0], [1, 0]], "shape"), ([[0, 0], [1, 0], [np.nan, 1]], "NaN")])
def test_bad_uvs_are_rejected(uvs, what):
    from shadebench.core.geometry import scene_meshes
    spec = _spec({"source": "checker"}, {"kind": "triangles", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                                         "faces": [[0, 1, 2]], "uvs": uvs})
    with pytest.raises((SceneError, TextureError), match=what):
        scene_meshes(spec)


def test_cli_bad_texture_file_exits_2_and_caches_nothing(tmp_path):
    from shadebench.core.corpus import CORPUS
    d = CORPUS["checker-plane"].with_resolution(32).to_dict()
    env_cache = tmp_path / "cache"
    cases = {"missing.exr": None, "garbage.exr": b"not an image", "empty.png": b""}
    for name, content in cases.items():
        if content is not None:
            (tmp_path / name).write_bytes(content)
        d["objects"][0]["texture"] = {"path": name, "filter": "nearest"}
        path = tmp_path / f"scene-{name}.json"
        path.write_text(json.dumps(d))
        proc = subprocess.run([sys.executable, "-m", "shadebench", "score", "tex-perspective",
                               "--scene", str(path)], capture_output=True, text=True,
                              env={**__import__("os").environ, "SHADEBENCH_CACHE": str(env_cache)})
        assert proc.returncode == 2, proc.stderr
        assert "shadebench: error:" in proc.stderr and name in proc.stderr
    written = [p for p in env_cache.rglob("*") if p.is_file() and p.parent.name in ("references", "results")]
    assert written == []


def test_texture_file_is_read_bottom_row_first(tmp_path):
    from shadebench.core.image_io import write_exr
    img = np.zeros((4, 6, 3), np.float32)
    img[0, 0] = 1.0  # top-left of the file
    write_exr(tmp_path / "t.exr", img)
    arr = texture_array(validate_texture({"path": str(tmp_path / "t.exr")}, "t"))
    assert arr.shape == (4, 6, 3) and arr[3, 0, 0] == 1.0  # row 3 = top (v near 1)


def test_textured_corpus():
    from shadebench.core.corpus import CORPUS
    from shadebench.core.geometry import scene_meshes
    from shadebench.evaluation.runner.frames import prepare
    for name in TEXTURED:
        spec = CORPUS[name]
        assert "texture" in spec.provides and scene_meshes(spec)[0].uvs is not None
        assert spec.objects[0].texture["filter"] == ("bilinear" if name in (
            "checker-plane-bilinear", "textured-cube", "textured-sphere") else "nearest")
    assert "texture" not in CORPUS["sphere-low"].provides
    r = prepare(CORPUS["checker-plane"].with_resolution(64)).raster
    depth = 1 / r.inv_w
    assert (depth.max(axis=1) / depth.min(axis=1)).max() >= 20  # affine mapping's worst case
