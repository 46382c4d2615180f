"""The Mach-band metric on synthetic stimuli (evaluation/analysis/mach_bands.py), and that these tests can
fail: a deliberately broken metric (no edge/band distinction) fails the step test."""
import numpy as np
import pytest
from scipy import ndimage

import shadebench.evaluation.analysis.mach_bands as mach

W, H = 256, 64
COVERED = np.ones((H, W), bool)


def ids_for(offset=0):
    return (np.arange(W)[None, :] >= 128 + offset).astype(int).repeat(H, 0)


def score(img, ref, offset=0, ppd=60.0):
    return mach.visibility(img, ref, ids_for(offset), COVERED, ppd)[0]


REF = mach.synthetic_ramp(slope1=0.2, slope2=0.2)
# "same contrast": the step's height equals the slope break's deviation from the smooth
# reference at the lateral-inhibition surround's reach (2 sigma_s = 2 * 3 * 0.04 deg * 60 ppd)
REACH = 2 * 3 * 0.04 * 60


def break_vs_step(metric_score=score):
    brk = metric_score(mach.synthetic_ramp(slope1=0.2, slope2=0.0), REF)
    step = metric_score(mach.synthetic_ramp(slope1=0.2, slope2=0.2, step=0.2 * REACH), REF)
    return brk, step


def test_slope_break_score_grows_with_the_break():
    scores = [score(mach.synthetic_ramp(slope1=0.2, slope2=0.2 - d), REF) for d in (0.05, 0.1, 0.2, 0.4)]
    assert all(b > a > 0 for a, b in zip(scores, scores[1:]))


def test_smooth_ramp_and_reference_score_zero():
    assert score(REF, REF) == 0.0
    other = mach.synthetic_ramp(slope1=0.35, slope2=0.35)  # another smooth ramp: no break
    assert score(other, REF) < 1e-6


def test_a_step_is_not_mistaken_for_a_slope_break_of_the_same_contrast():
    brk, step = break_vs_step()
    assert step < 0.05 * brk


def test_translation_invariance():
    vals = [score(mach.synthetic_ramp(slope1=0.2, slope2=0.0, offset=o),
                  mach.synthetic_ramp(slope1=0.2, slope2=0.2, offset=o), offset=o) for o in (0, 5, -11)]
    assert max(vals) - min(vals) < 1e-9 * max(vals)


def test_a_broken_metric_fails_the_step_test(monkeypatch):
    """Without the odd (edge) suppression and sampled over a window around the edges, a
    plain DoG rates the step above the slope break: the step test above catches that."""
    def plain_dog(err, sigma_c):
        return np.abs(ndimage.gaussian_filter(err, sigma_c) - ndimage.gaussian_filter(err, 3 * sigma_c))

    def window(ids, covered, sigma_c):
        inner = ndimage.binary_erosion(covered, iterations=int(np.ceil(6 * sigma_c)))
        edge = np.zeros_like(covered)
        edge[:, 1:] |= ids[:, 1:] != ids[:, :-1]
        return inner & ndimage.binary_dilation(edge, iterations=int(np.ceil(2 * sigma_c)))

    monkeypatch.setattr(mach, "band_response", plain_dog)
    monkeypatch.setattr(mach, "region", window)
    brk, step = break_vs_step()
    assert not step < 0.05 * brk


def test_colour_spaces_and_bad_space():
    rgb = np.full((4, 4, 3), 0.5)
    for s in mach.SPACES:
        assert mach.to_space(rgb, s).shape[:2] == (4, 4)
    with pytest.raises(ValueError, match="colour space"):
        mach.to_space(rgb, "hsv")


def test_gouraud_shows_bands_phong_none(quick_specs):
    from shadebench.evaluation.analysis.mach_table import mach_table
    t = mach_table(True, methods=("gouraud", "phong"))
    assert (t[t.method == "phong"].score < 1e-3).all()
    g = t[t.method == "gouraud"].groupby("triangles").score.mean()
    assert g.iloc[0] > g.iloc[-1] > 0  # bands fade with denser tessellation
