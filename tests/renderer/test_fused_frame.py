"""The fused Phong frame (renderer/fused_frame.py: z-buffer and shading band by band) gives
the two-pass frame's image and ids bit for bit, frame after frame into one buffer, mixed with
two-pass frames, across band boundaries; the frame benchmark runs it for phong."""
import dataclasses

import numpy as np
import pytest

from shadebench.core.corpus import get_scene
from shadebench.core.geometry import scene_meshes
from shadebench.renderer import fused_frame
from shadebench.renderer.fused_frame import phong_frame
from shadebench.renderer.raster.frame_buffer import FrameBuffer
from shadebench.renderer.registry import get_method
from shadebench.renderer.scene_arrays import SceneArrays, prepare_raster


def _scene(name):
    spec = get_scene(name, quick=True)
    return SceneArrays.from_spec(spec, scene_meshes(spec))


def _two_pass(s, **params):
    raster = prepare_raster(s)
    out = np.zeros((raster.height, raster.width, 3))
    m = get_method("phong").with_params(**params)
    m.shade(s, raster, out, **m.params)
    return out, raster.ids


# one material / light; several materials and two lights (batches flushed at material
# changes); triangles clipped at the near plane; many small triangles
SCENES = ("sphere-low", "exponents", "colours", "near", "sphere-high", "cylinder")


@pytest.mark.parametrize("params", [{}, {"dtype": "float32"}, {"perspective": False}])
@pytest.mark.parametrize("rows", [fused_frame.ROWS, 7])  # 7: most triangles span two bands
def test_the_fused_frame_is_the_two_pass_frame_bit_for_bit(monkeypatch, rows, params):
    monkeypatch.setattr(fused_frame, "ROWS", rows)
    buf = FrameBuffer()
    for name in SCENES + SCENES[::-1]:  # each frame into the buffer the last one left
        s = _scene(name)
        want, ids = _two_pass(s, **params)
        got, raster, _ = phong_frame(s, buf, **params)
        assert (want > 0).any()
        assert np.array_equal(got, want), name
        assert np.array_equal(raster.ids, ids), name
        assert raster.depth is None and raster.coverage is None


def _variant(name, **changes):
    spec = get_scene(name, quick=True)
    spec = dataclasses.replace(spec, **changes)
    return SceneArrays.from_spec(spec, scene_meshes(spec))


def _away(name):
    """The scene with its camera turned round: nothing in view, no spans."""
    spec = get_scene(name, quick=True)
    cam = spec.camera
    target = tuple(2 * o - t for o, t in zip(cam.origin, cam.target))
    return _variant(name, camera=dataclasses.replace(cam, target=target))


def test_fused_and_two_pass_frames_share_one_buffer():
    """A two-pass frame (one thread or two, with or without diagnostics) after a fused one
    clears what the fused one wrote, and back; across changes of resolution and a frame with
    nothing in view."""
    from shadebench.renderer.threads import set_render_threads
    buf, phong = FrameBuffer(), get_method("phong")
    frames = [_scene("sphere-high"), _scene("sphere-low"), _variant("colours", resolution=(100, 70)),
              _scene("near"), _away("sphere-high"), _scene("sphere-high"), _scene("torus"),
              _away("sphere-low"), _variant("sphere-low", resolution=(100, 70)), _scene("sphere-low")]
    assert _two_pass(frames[4])[1].max() == -1  # nothing in view
    for k, s in enumerate(frames):
        want, ids = _two_pass(s)
        if k % 2:
            threads = 2 if k % 4 == 3 else 1
            set_render_threads(threads)
            try:
                raster = prepare_raster(s, threads=threads, target=buf.target,
                                        diagnostics=k % 4 == 1)
                got = buf.frame(raster)
                phong.shade(s, raster, got)
            finally:
                set_render_threads(1)
        else:
            got, raster, _ = phong_frame(s, buf)
        assert np.array_equal(got, want), k
        assert np.array_equal(raster.ids, ids), k


def test_the_frame_benchmark_runs_the_fused_frame_for_phong():
    from shadebench.evaluation.benchmarks.frame import shadebench_frame
    import dataclasses
    calls = []
    assert get_method("phong").fused_frame is phong_frame  # declared on its registration
    spy = dataclasses.replace(get_method("phong"),
                              fused_frame=lambda *a, **k: calls.append(k) or phong_frame(*a, **k))
    s = _scene("exponents")
    want, _ = _two_pass(s, dtype="float32")
    got, raster = shadebench_frame(s, spy.with_params(dtype="float32"), 1, FrameBuffer())
    assert calls == [{"perspective": True, "dtype": "float32"}]
    assert np.array_equal(got, want) and np.array_equal(raster.ids, _two_pass(s, dtype="float32")[1])
    # without a kept buffer, or on several threads, the two-pass frame
    from shadebench.renderer.threads import set_render_threads
    got, _ = shadebench_frame(s, spy, 1, None)
    assert len(calls) == 1 and np.array_equal(got, _two_pass(s)[0])
    set_render_threads(2)
    try:
        got, _ = shadebench_frame(s, spy, 2, FrameBuffer())
    finally:
        set_render_threads(1)
    assert len(calls) == 1 and np.array_equal(got, _two_pass(s)[0])
