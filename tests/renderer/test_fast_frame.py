"""The compiled raster pass and the batched Phong kernel compute exactly what their plain
forms compute (every buffer and every image bit for bit), on one thread and on several;
scenes too large for the machine are refused before anything is built; the GLSL venue
renders the scene llvmpipe is timed on (skipped without moderngl / EGL)."""
import dataclasses
import json

import numpy as np
import pytest

from shadebench.core.corpus import get_scene, scene_names
from shadebench.core.geometry import scene_meshes
from shadebench.renderer.shading.kernels import kernels, raster_args, shading_args
from shadebench.renderer.raster.compiled import prepare_raster_fast, prepare_raster_numpy
from shadebench.renderer.scene_arrays import SceneArrays
from shadebench.renderer.threads import set_render_threads


def _scene(name):
    spec = get_scene(name, quick=True)
    return SceneArrays.from_spec(spec, scene_meshes(spec))


def _same_raster(a, b):
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert np.array_equal(x, y), f.name
        assert getattr(x, "dtype", None) == getattr(y, "dtype", None), f.name


@pytest.mark.parametrize("name", scene_names())
def test_compiled_raster_pass_equals_numpy_oracle(name):
    s = _scene(name)
    _same_raster(prepare_raster_numpy(s), prepare_raster_fast(s))


def test_compiled_raster_pass_clips_like_the_oracle():
    """A camera beside the near scene's cylinder, half a radius off its surface: its side
    triangles pass the camera and cross the near plane."""
    spec = get_scene("near", quick=True)
    spec = dataclasses.replace(spec, camera=dataclasses.replace(spec.camera, origin=(0.52, 0.0, -3.0),
                                                                target=(0.3, 0.0, -9.0)))
    s = SceneArrays.from_spec(spec, scene_meshes(spec))
    a, b = prepare_raster_numpy(s), prepare_raster_fast(s)
    assert len(a.positions) > len(np.unique(a.source)), "no triangle was clipped into two"
    _same_raster(a, b)


@pytest.mark.parametrize("spec_fn,dtype,perspective", [
    ("b0", "float64", True), ("b0", "float32", True), ("b0", "float64", False),
    ("b7", "float32", True), ("b8k2", "float64", True)])
@pytest.mark.parametrize("name", ["exponents", "cylinder", "near"])
def test_batched_phong_kernel_equals_pixel_kernel(name, spec_fn, dtype, perspective):
    s = _scene(name)
    r = prepare_raster_fast(s)
    k = kernels(spec_fn, dtype)
    a = np.zeros((r.height, r.width, 3), k.F)
    b = a.copy()
    args = (*raster_args(r, dtype), perspective, *shading_args(s, spec_fn, dtype))
    k.phong_kernel_scalar(*args, a)
    k.phong_kernel(*args, b)
    assert (a > 0).any()
    assert np.array_equal(a, b)


@pytest.mark.parametrize("name", ["exponents", "near", "sphere-high"])
def test_threads_give_the_same_buffers_and_image(name):
    from shadebench.renderer.registry import get_method
    s = _scene(name)
    r1 = prepare_raster_fast(s)
    a = np.zeros((r1.height, r1.width, 3))
    get_method("phong").shade(s, r1, a)
    try:
        set_render_threads(2)
        r2 = prepare_raster_fast(s, threads=2)
        b = np.zeros_like(a)
        get_method("phong").shade(s, r2, b)
    finally:
        set_render_threads(1)
    _same_raster(r1, r2)
    assert np.array_equal(a, b)


def test_too_large_scene_is_refused_up_front_naming_the_memory(tmp_path, capsys):
    from shadebench.cli import main
    scene = {"name": "ico12", "description": "icosphere, 12 subdivisions",
             "objects": [{"geometry": {"kind": "icosphere", "subdivisions": 12}}],
             "lights": [{"kind": "point", "vector": [2, 3, 3], "intensity": [20, 20, 20]}]}
    path = tmp_path / "ico12.json"
    path.write_text(json.dumps(scene))
    assert main(["render", "phong", str(path), "-o", str(tmp_path / "x.exr")]) == 2
    err = capsys.readouterr().err
    assert "shadebench: error:" in err and "335,544,320 triangles" in err and "GiB" in err


def test_memory_budget_variable_is_honoured(monkeypatch):
    from shadebench.core.memory import SceneTooLarge, check_spec
    spec = get_scene("sphere-high")
    check_spec(spec)
    monkeypatch.setenv("SHADEBENCH_MAX_FRAME_GB", "0.001")
    with pytest.raises(SceneTooLarge, match="sphere-high"):
        check_spec(spec)


def test_glsl_venue_renders_the_rasterisers_pixels():
    pytest.importorskip("moderngl")
    from shadebench.renderer.glsl import GLRenderer, GLUnavailable
    from shadebench.renderer.registry import get_method
    s = _scene("exponents")
    try:
        gl = GLRenderer(s, threads=1)
    except GLUnavailable as e:
        pytest.skip(str(e))
    r = prepare_raster_fast(s)
    ours = np.zeros((r.height, r.width, 3))
    get_method("phong").shade(s, r, ours)
    for spec_fn in ("b0", "b7"):
        img, alpha = gl.render(spec_fn)
        cov = alpha > 0.5
        assert (cov ^ (r.ids >= 0)).sum() <= 0.002 * cov.sum()
        both = cov & (r.ids >= 0)
        if spec_fn == "b0":  # float32 GLSL against the float64 kernel
            assert np.abs(img[both] - ours[both]).max() < 1e-3
        # the shader specialised for the scene renders the same image bit for bit
        img_s, alpha_s = gl.render(spec_fn, specialised=True)
        assert np.array_equal(img_s, img) and np.array_equal(alpha_s, alpha), spec_fn
    gl.release()


def test_the_specialised_shader_holds_the_scene_as_constants():
    from shadebench.renderer.glsl import specialised_fragment_source
    for name in ("exponents", "sphere-med", "colours"):
        src = specialised_fragment_source(_scene(name), "b7")
        assert "uniform" not in src and "for (" not in src and src.count("float ndl") == len(_scene(name).light_kind)
    with pytest.raises(ValueError, match="no GLSL version"):
        specialised_fragment_source(_scene("exponents"), "b99")


@pytest.mark.parametrize("strategy,param,spec_fn,dtype", [
    ("v0", 0.0, "b0", "float64"), ("v1", 2.0, "b0", "float64"), ("v3", 1.0, "b7", "float64"),
    ("v4", 2.0, "b7", "float32"), ("v5", 0.0, "b0", "float64"), ("s3", 1.0, "b0", "float32")])
@pytest.mark.parametrize("name", ["exponents", "near", "sphere-med"])
def test_batched_span_kernel_equals_its_scalar_oracle(name, strategy, param, spec_fn, dtype):
    """The V*/SA/COMB span kernel, batched as phong is, against its pixel-at-a-time form:
    every mode (full, diffuse, skipped) mixed over the triangles, bit for bit."""
    from shadebench.renderer.shading.kernels import span_kernels
    s = _scene(name)
    r = prepare_raster_fast(s)
    mod = span_kernels(strategy, spec_fn, dtype)
    f = mod.F
    mode = (np.arange(len(r.positions)) % 3).astype(np.int64)  # full, diffuse, Gouraud
    args = (*raster_args(r, dtype), True, f(param), mode, *shading_args(s, spec_fn, dtype))
    a = np.zeros((r.height, r.width, 3), f)
    b = a.copy()
    mod.pixel_kernel_scalar(*args, a)
    mod.pixel_kernel(*args, b)
    shaded = mode[r.ids[r.ids >= 0]] <= 1
    assert shaded.any() and (~shaded).any()
    assert (a > 0).any()
    assert np.array_equal(a, b)


@pytest.mark.parametrize("spec_fn,dtype,perspective", [
    ("b0", "float64", True), ("b7", "float32", True), ("b0", "float64", False)])
@pytest.mark.parametrize("name", ["exponents", "near", "sphere-med"])
def test_batched_s1_kernel_equals_its_scalar_oracle(name, spec_fn, dtype, perspective):
    from shadebench.renderer.shading.kernels import intensity_kernels
    s = _scene(name)
    r = prepare_raster_fast(s)
    mod = intensity_kernels(spec_fn, dtype)
    args = (*raster_args(r, dtype), perspective, *shading_args(s, spec_fn, dtype))
    a = np.zeros((r.height, r.width, 3), mod.F)
    b = a.copy()
    mod.s1_kernel_scalar(*args, a)
    mod.s1_kernel(*args, b)
    assert (a > 0).any()
    assert np.array_equal(a, b)


def test_a_kept_raster_target_gives_the_fresh_raster_bit_for_bit():
    """RasterTarget: frames of different scenes rasterised into one target's buffers equal
    rasters into new buffers (the buffers are cleared by the pass), one thread and two."""
    from shadebench.renderer.raster.compiled import RasterTarget
    target = RasterTarget()
    for name in ("sphere-high", "sphere-low", "colours", "near", "sphere-low"):
        s = _scene(name)
        for threads in (1, 2):
            set_render_threads(threads)
            try:
                kept = prepare_raster_fast(s, threads, target)
            finally:
                set_render_threads(1)
            assert kept.ids is target.buffers[0]
            _same_raster(prepare_raster_fast(s), kept)
            lean = prepare_raster_fast(s, 1, target, diagnostics=False)
            assert lean.ids is kept.ids  # one set, reused
            assert lean.depth is None and lean.coverage is None
            assert np.array_equal(lean.ids, prepare_raster_fast(s).ids)
    # frames without diagnostics one after another: each clears only what the last one wrote
    for name in ("sphere-high", "near", "sphere-low", "colours", "sphere-high", "torus"):
        s = _scene(name)
        lean = prepare_raster_fast(s, 1, target, diagnostics=False)
        new = RasterTarget()
        fresh = prepare_raster_fast(s, 1, new, diagnostics=False)
        assert np.array_equal(lean.ids, fresh.ids), name
        assert np.array_equal(target.buffers[1], new.buffers[1]), name  # 1/w, 0 uncovered


def test_a_kept_frame_buffer_gives_the_zeroed_frame_bit_for_bit(prepared):
    """FrameBuffer: frames of different coverage into one buffer equal frames into np.zeros
    (the pixels a frame no longer covers are cleared), in any order."""
    from shadebench.renderer.raster.frame_buffer import FrameBuffer
    from shadebench.renderer.registry import get_method
    from shadebench.renderer.scene_arrays import prepare_raster
    phong = get_method("phong")
    buf = FrameBuffer()
    order = ("sphere-high", "sphere-low", "colours", "sphere-low", "torus", "sphere-high")
    for own in (False, True, True):  # rasters of the buffer's own target: the ids compared
        for name in order:
            prep = prepared[name]
            raster = prepare_raster(prep.scene, target=buf.target) if own else prep.raster
            fresh = np.zeros((raster.height, raster.width, 3))
            phong.shade(prep.scene, raster, fresh)
            kept = buf.frame(raster)
            phong.shade(prep.scene, raster, kept)
            assert np.array_equal(kept, fresh), (name, own)
    assert buf.frame(raster) is kept  # one buffer, not one per frame
