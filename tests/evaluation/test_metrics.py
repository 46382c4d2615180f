"""Metrics against scikit-image where it has them, and on explicit masks."""
import numpy as np
import pytest
from skimage.metrics import normalized_root_mse, peak_signal_noise_ratio, structural_similarity

from shadebench.evaluation import metrics


@pytest.fixture
def pair():
    rng = np.random.default_rng(0)
    ref = rng.uniform(0.1, 1.0, (40, 50, 3))
    img = ref + rng.normal(0, 0.02, ref.shape)
    return img, ref


def test_nmse_is_squared_euclidean_nrmse(pair):
    img, ref = pair
    full = np.ones(ref.shape[:2], bool)
    assert metrics.nmse(img, ref, full) == pytest.approx(
        normalized_root_mse(ref, img, normalization="euclidean") ** 2, rel=1e-12)


def test_psnr_matches_skimage(pair):
    img, ref = pair
    full = np.ones(ref.shape[:2], bool)
    assert metrics.psnr(img, ref, full) == pytest.approx(
        peak_signal_noise_ratio(ref, img, data_range=ref.max()), rel=1e-12)


def test_ssim_matches_skimage_on_full_mask(pair):
    img, ref = pair
    full = np.ones(ref.shape[:2], bool)
    expect = structural_similarity(ref, img, channel_axis=-1, data_range=ref.max())
    assert metrics.ssim(img, ref, full) == pytest.approx(expect, rel=1e-9)


def test_metrics_only_see_masked_pixels(pair):
    img, ref = pair
    mask = np.zeros(ref.shape[:2], bool); mask[5:20, 5:30] = True
    broken = img.copy(); broken[~mask] = 1e6
    assert metrics.nmse(broken, ref, mask) == metrics.nmse(img, ref, mask)
    assert metrics.max_abs(broken, ref, mask) == metrics.max_abs(img, ref, mask)
    assert metrics.nmse(ref, ref, mask) == 0.0 and metrics.psnr(ref, ref, mask) == np.inf


def test_masks():
    ids = -np.ones((10, 10), int); ids[2:8, 2:8] = 0
    alpha = np.zeros((10, 10)); alpha[2:8, 2:9] = 1
    m = metrics.masks(ids, alpha)
    assert m["both"].sum() == 36 and m["mismatch"].sum() == 6
    assert m["interior"].sum() == 16 and m["silhouette"].sum() == 20


def test_score_image_record(pair):
    pytest.importorskip("flip_evaluator", reason="the flip extra (pip install -e .[flip]) is not installed")
    img, ref = pair
    ids = np.zeros(ref.shape[:2], int)
    rec = metrics.score_image(img, ref, np.ones(ref.shape[:2]), ids, with_flip=True)
    full = np.ones(ref.shape[:2], bool)
    # the record's values are the single metrics' (computed once over the same masks)
    assert rec["nmse"] == pytest.approx(metrics.nmse(img, ref, full), rel=1e-12)
    assert rec["psnr"] == pytest.approx(metrics.psnr(img, ref, full), rel=1e-12)
    assert rec["max_abs"] == pytest.approx(np.abs(img - ref).max(), rel=1e-12)
    assert rec["pixels"] == ids.size and rec["finite"] and rec["nonfinite_pixels"] == 0
    assert rec["coverage_mismatch"] == 0 and 0 < rec["flip"] < 1 and rec["failure"] is None
    assert 0 < rec["ssim"] < 1


def test_visibility_scores_split_ties_from_shading():
    """Pixels where the two renderers see different triangles are counted, and the NMSE over
    the pixels where they see the same triangle leaves them out."""
    ref = np.full((4, 4, 3), 0.5)
    img = ref.copy()
    ours = np.arange(16).reshape(4, 4)
    theirs = ours.copy()
    theirs[0, 0], theirs[1, 2] = 99, -1  # a different triangle; a miss (background there)
    img[0, 0] = 1.0                      # the tie's pixel differs in colour
    alpha = np.ones((4, 4))
    alpha[1, 2] = 0.0
    rec = metrics.visibility_scores(img, ref, alpha, ours, theirs)
    assert rec["visibility_mismatch"] == 1  # (1, 2) is covered in one only: coverage, not a tie
    assert rec["same_triangle_pixels"] == 14 and rec["nmse_same_triangle"] == 0.0
    img[3, 3] = 0.6  # a shading error where both see the same triangle is kept
    rec = metrics.visibility_scores(img, ref, alpha, ours, theirs)
    assert rec["nmse_same_triangle"] == pytest.approx(3 * 0.01 / (14 * 3 * 0.25))
    none = metrics.visibility_scores(img, ref, np.zeros((4, 4)), ours, theirs)
    assert none["same_triangle_pixels"] == 0 and np.isnan(none["nmse_same_triangle"])
