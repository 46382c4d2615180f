"""Image error metrics on explicit masks.

Masks (boolean ``(H, W)``):

- ``both``: covered in the method's image (``ids >= 0``) and the reference (``alpha > 0.5``);
- ``interior``: ``both`` eroded by one pixel (3x3), i.e. away from silhouettes;
- ``silhouette``: ``both`` minus ``interior``;
- ``coverage_mismatch``: the count of pixels covered in exactly one of the two.

Metrics over the masked pixels ``M`` and all three channels:

- NMSE, the thesis's image metric: ``sum (I - I_ref)^2 / sum I_ref^2`` (equals the square of
  scikit-image's ``normalized_root_mse(..., normalization='euclidean')``);
- ``max_abs = max |I - I_ref|``;
- PSNR ``= 10 log10(peak^2 / MSE)`` with ``peak = max I_ref`` over ``M``;
- SSIM (Wang et al. 2004, scikit-image's ``structural_similarity``, 7x7 window, data range
  ``peak``), the SSIM map averaged over ``M`` less the 3-pixel image border (as scikit-image's
  mean does);
- optionally FLIP (Andersson et al. 2020, ``flip-evaluator``, LDR mode on the images clipped
  to [0, 1]), the mean of the FLIP map over ``M``.

No metric reads better than the truth: over an empty mask, or a mask where the reference is
black (``sum I_ref^2 = 0``, so NMSE is 0/0), NMSE, ``max_abs``, PSNR and SSIM are NaN, never
0; :func:`comparison_failure` names why a record cannot be scored (no common pixel, NaN or
infinity in the image), and the runner records it as a failure.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from skimage.metrics import structural_similarity
from skimage.morphology import erosion


_SSIM_PAD = 3  # (7 - 1) / 2 for the 7x7 window


def masks(ids: np.ndarray, ref_alpha: np.ndarray) -> dict:
    """The boolean (H, W) masks of the module docstring from the method's triangle ``ids``
    and the reference's ``ref_alpha``: ``both``, ``interior``, ``silhouette``, and
    ``mismatch`` (covered in exactly one of the two)."""
    ours = ids >= 0
    theirs = ref_alpha > 0.5
    both = ours & theirs
    interior = erosion(both, np.ones((3, 3), bool))
    return {"both": both, "interior": interior, "silhouette": both & ~interior,
            "mismatch": ours ^ theirs}


def nmse(img, ref, mask) -> float:
    """``sum (I - I_ref)^2 / sum I_ref^2`` over ``mask``; NaN over an empty mask or when both
    sums are 0 (0/0: no evidence either way), infinity when only the reference is black."""
    if not mask.any():
        return math.nan
    num = float(((img[mask] - ref[mask]) ** 2).sum())
    den = float((ref[mask] ** 2).sum())
    if den > 0:
        return num / den
    return math.nan if num == 0 else math.inf


def max_abs(img, ref, mask) -> float:
    """``max |I - I_ref|`` over ``mask`` and all channels; NaN over an empty mask."""
    return float(np.abs(img[mask] - ref[mask]).max()) if mask.any() else math.nan


def psnr(img, ref, mask) -> float:
    """``10 log10(peak^2 / MSE)`` over ``mask``, ``peak = max I_ref`` there; infinity for
    MSE 0, NaN over an empty mask, a non-finite MSE or a black reference."""
    if not mask.any():
        return math.nan
    mse = float(((img[mask] - ref[mask]) ** 2).mean())
    peak = float(ref[mask].max())
    if not (math.isfinite(mse) and peak > 0):
        return math.nan
    return math.inf if mse == 0 else 10.0 * math.log10(peak * peak / mse)


def ssim(img, ref, mask) -> float:
    """Mean SSIM (scikit-image, 7x7 window, data range ``max I_ref`` over ``mask``) over
    ``mask`` less the 3-pixel image border; NaN over an empty selection, a non-finite image
    or an image smaller than the window."""
    if not mask.any() or not np.isfinite(img).all() or min(mask.shape) < 2 * _SSIM_PAD + 1:
        return math.nan  # (an image smaller than the 7x7 window has no SSIM)
    peak = float(ref[mask].max()) or 1.0
    inner = np.zeros_like(mask)
    inner[_SSIM_PAD:-_SSIM_PAD, _SSIM_PAD:-_SSIM_PAD] = True  # skimage's mean crops this border
    sel = mask & inner
    if not sel.any():
        return math.nan
    # the SSIM map at a pixel reads the 7x7 window around it only: computing it on the bounding
    # box of the selected pixels grown by the window's half-width gives the same values there
    rows, cols = np.flatnonzero(sel.any(axis=1)), np.flatnonzero(sel.any(axis=0))
    r0, r1 = max(rows[0] - _SSIM_PAD, 0), min(rows[-1] + _SSIM_PAD + 1, mask.shape[0])
    c0, c1 = max(cols[0] - _SSIM_PAD, 0), min(cols[-1] + _SSIM_PAD + 1, mask.shape[1])
    if min(r1 - r0, c1 - c0) < 2 * _SSIM_PAD + 1:  # too small a box for the window: whole image
        r0, r1, c0, c1 = 0, mask.shape[0], 0, mask.shape[1]
    _, smap = structural_similarity(ref[r0:r1, c0:c1], img[r0:r1, c0:c1], channel_axis=-1,
                                    data_range=peak, full=True)
    return float(smap.mean(axis=-1)[sel[r0:r1, c0:c1]].mean())


def flip(img, ref, mask) -> float:
    """Mean FLIP over the mask; NaN when ``flip-evaluator`` is not installed."""
    try:
        import flip_evaluator
    except ImportError:
        return math.nan
    fmap, _, _ = flip_evaluator.evaluate(np.clip(ref, 0, 1).astype(np.float32),
                                         np.clip(img, 0, 1).astype(np.float32), "LDR",
                                         applyMagma=False)
    return float(np.asarray(fmap)[mask].mean())


def visibility_scores(img, ref_rgb, ref_alpha, raster_triangles, reference_triangles) -> dict:
    """Visibility told apart from shading (two renderers may give a pixel centre on an edge to
    different triangles, both correctly): ``visibility_mismatch`` counts the pixels covered in
    both where the visible triangle differs (``raster_triangles``: the rasteriser's input
    triangle per pixel; ``reference_triangles``: Mitsuba's, :mod:`references.visibility`; -1
    for none); ``nmse_same_triangle`` is the NMSE over the pixels where both see the same
    triangle, ``same_triangle_pixels`` their count (NaN NMSE over none)."""
    ours, theirs = np.asarray(raster_triangles), np.asarray(reference_triangles)
    num, den, same, mismatch = _same_triangle_sums(np.ascontiguousarray(img, dtype=np.float64),
                                                   np.ascontiguousarray(ref_rgb, dtype=np.float64),
                                                   np.ascontiguousarray(ref_alpha), ours, theirs)
    return {"visibility_mismatch": int(mismatch), "same_triangle_pixels": int(same),
            "nmse_same_triangle": _ratio(num, den) if same else math.nan}


@numba.njit(cache=True)
def _same_triangle_sums(img, ref, alpha, ours, theirs):
    """Over the pixels covered in both (``ours >= 0``, ``alpha > 0.5``): ``sum |I - I_ref|^2``
    and ``sum |I_ref|^2`` where both renderers see the same triangle, the count of those
    pixels and of the others."""
    h, w, _ = img.shape
    num = den = 0.0
    same = other = 0
    for y in range(h):
        for x in range(w):
            if ours[y, x] < 0 or not alpha[y, x] > 0.5:
                continue
            if ours[y, x] != theirs[y, x]:
                other += 1
                continue
            same += 1
            for k in range(3):
                d = img[y, x, k] - ref[y, x, k]
                num += d * d
                den += ref[y, x, k] * ref[y, x, k]
    return num, den, same, other


def comparison_failure(rec: dict) -> str | None:
    """Why the metric record ``rec`` (from :func:`score_image`) is not a valid score, or None."""
    if rec["pixels"] == 0:
        return (f"no pixel is covered in both the image and the reference (coverage mismatch"
                f" {rec['coverage_mismatch']} pixels): nothing to compare, NMSE undefined")
    if not rec["finite"]:
        return f"{rec['nonfinite_pixels']} pixels of the image are NaN or infinite"
    if not math.isfinite(rec["nmse"]):
        return f"NMSE is {rec['nmse']} (reference black over the {rec['pixels']} common pixels)"
    return None


def _ratio(num: float, den: float) -> float:
    """NMSE from its sums, as :func:`nmse`: NaN for 0/0, infinity for a black reference."""
    if den > 0:
        return num / den
    return math.nan if num == 0 else math.inf


def _channel_max(rgb: np.ndarray) -> np.ndarray:
    """``rgb.max(axis=-1)`` of an (H, W, 3) image, the same values, as two elementwise maxima
    (a reduction over the short last axis is several times slower)."""
    return np.maximum(np.maximum(rgb[..., 0], rgb[..., 1]), rgb[..., 2])


@numba.njit(cache=True)
def _pixel_sums(img, ref, both, interior):
    """One pass over the pixels: ``(d2, r2)`` summed over ``both``, ``interior`` and the
    silhouette (``both`` and not ``interior``), with ``d2 = |I - I_ref|^2``, ``r2 = |I_ref|^2``
    per pixel; the largest reference channel and the largest ``|I - I_ref|`` over ``both``
    (NaN when a difference there is NaN); the count of pixels of ``img`` with a NaN or
    infinite channel."""
    h, w, _ = img.shape
    d_both = r_both = d_int = r_int = d_sil = r_sil = 0.0
    peak = -np.inf
    mabs = -np.inf
    bad = 0
    for y in range(h):
        for x in range(w):
            finite = True
            for k in range(3):
                if not np.isfinite(img[y, x, k]):
                    finite = False
            bad += not finite
            if not both[y, x]:
                continue
            d2 = 0.0
            r2 = 0.0
            for k in range(3):
                d = img[y, x, k] - ref[y, x, k]
                d2 += d * d
                r2 += ref[y, x, k] * ref[y, x, k]
                peak = max(peak, ref[y, x, k])
                a = abs(d)
                if a != a:  # NaN: the maximum is NaN, as numpy's
                    mabs = a
                elif mabs == mabs:
                    mabs = max(mabs, a)
            d_both += d2
            r_both += r2
            if interior[y, x]:
                d_int += d2
                r_int += r2
            else:
                d_sil += d2
                r_sil += r2
    return d_both, r_both, d_int, r_int, d_sil, r_sil, peak, mabs, bad


def score_image(img, ref_rgb, ref_alpha, ids, with_flip: bool = False, with_ssim: bool = True) -> dict:
    """The metric record of one image against its reference; ``failure`` is
    :func:`comparison_failure` (None for a valid score); ``with_ssim=False`` leaves ``ssim``
    out (the costliest metric, for records no table reads it from). The per-pixel squared error and
    reference energy are summed over each mask in one compiled pass (:func:`_pixel_sums`: the
    same sums as :func:`nmse`, :func:`max_abs` and :func:`psnr`, in another order)."""
    m = masks(ids, ref_alpha)
    both, interior, sil = m["both"], m["interior"], m["silhouette"]
    img = np.ascontiguousarray(img, dtype=np.float64)
    ref_rgb = np.ascontiguousarray(ref_rgb, dtype=np.float64)
    d_b, r_b, d_i, r_i, d_s, r_s, peak, mabs, nbad = _pixel_sums(img, ref_rgb, both, interior)
    n = int(np.count_nonzero(both))

    def nm(mask, num, den):
        return math.nan if not mask.any() else _ratio(num, den)
    if n:
        mse = d_b / (3 * n)
        p = math.nan if not (math.isfinite(mse) and peak > 0) else \
            (math.inf if mse == 0 else 10.0 * math.log10(peak * peak / mse))
    else:
        p = mabs = math.nan
    bad = nbad
    rec = {"nmse": nm(both, d_b, r_b),
           "nmse_interior": nm(interior, d_i, r_i),
           "nmse_silhouette": nm(sil, d_s, r_s),
           "coverage_mismatch": int(m["mismatch"].sum()),
           "pixels": n,
           "max_abs": mabs,
           "psnr": p,
           **({"ssim": ssim(img, ref_rgb, both)} if with_ssim else {}),
           "finite": not bad,
           "nonfinite_pixels": int(bad)}
    if with_flip:
        rec["flip"] = flip(img, ref_rgb, both)
    rec["failure"] = comparison_failure(rec)
    return rec
