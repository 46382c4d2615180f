"""Mach-band visibility (thesis chapter 6, ``C-MACH``): a lateral-inhibition model applied to
a perceptual colour representation of the method's image *relative to* the smooth reference.

Model. Lateral inhibition in the retina is classically modelled by a difference of Gaussians
(Ratliff 1965; Marr & Hildreth 1980; Pessoa 1996 reviews Mach-band models); its band-pass
peak is placed near the peak of the human contrast sensitivity function (~3-5 cycles/degree,
Campbell & Robson 1968). With ``ppd`` pixels per degree of visual angle (default 60: a
desktop display at arm's length), centre ``sigma_c = 0.04 deg`` and surround
``sigma_s = 3 sigma_c``:

    E   = C(method) - C(reference)        per channel of the colour representation C
    e   = (G_sc - G_ss) * E                even (band) response: lateral inhibition
    o   = sigma_c |grad (G_sc * E)|        odd (edge) response at the same scale
    B   = |e| e^2 / (e^2 + (k o)^2)        band response where the error is a ridge or
                                           trough (a slope break), suppressed where it is an
                                           edge (a step), k = 2
    score = 99th percentile of B over interior pixels near triangle edges, in JND units

``C`` is CIELAB (``lab``: L* only, the default, since Mach bands are a lightness effect;
``lab-full``: L*, a*, b* combined as a Euclidean norm, a ΔE76-like difference) or a linear
opponent space (``opponent``: luminance Y, R-G, B-Y scaled to L*-like units). One JND is
one ΔE76 unit (≈ 1 L*). A slope break — the C¹ discontinuity of Gouraud shading at triangle
edges — gives a ridge in ``E`` and a band response; a step (flat shading's C⁰ discontinuity)
gives an edge, suppressed by the odd response: it is visible, but it is not a Mach band.

Region: covered pixels at least ``2 sigma_s`` from the silhouette (the filters must not see
the background) and adjacent to a triangle edge (from the rasteriser's triangle ids): a
band is centred on its slope break, while a step's odd response crosses zero there.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage import color

SPACES = ("lab", "lab-full", "opponent")
K_ODD = 2.0


def srgb_encode(rgb):
    """sRGB-encoded values (the standard transfer curve) of linear RGB, clipped to [0, 1]."""
    x = np.clip(rgb, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def to_space(rgb, space: str = "lab") -> np.ndarray:
    """``(H, W, k)`` channels of the perceptual representation (linear RGB in)."""
    if space not in SPACES:
        raise ValueError(f"colour space must be one of {SPACES}, got {space!r}")
    if space == "opponent":
        x = np.clip(rgb, 0, 1)
        y = 0.2126 * x[..., 0] + 0.7152 * x[..., 1] + 0.0722 * x[..., 2]
        rg = x[..., 0] - x[..., 1]
        by = x[..., 2] - 0.5 * (x[..., 0] + x[..., 1])
        return 100.0 * np.stack([y, 0.5 * rg, 0.5 * by], -1)
    lab = color.rgb2lab(srgb_encode(rgb))
    return lab[..., :1] if space == "lab" else lab


def band_response(err: np.ndarray, sigma_c: float) -> np.ndarray:
    """``B`` of the module docstring for one channel ``err`` (2-D)."""
    sigma_s = 3.0 * sigma_c
    e = ndimage.gaussian_filter(err, sigma_c) - ndimage.gaussian_filter(err, sigma_s)
    gy = ndimage.gaussian_filter(err, sigma_c, order=(1, 0))
    gx = ndimage.gaussian_filter(err, sigma_c, order=(0, 1))
    o = sigma_c * np.hypot(gx, gy)
    e2 = e * e
    return np.abs(e) * e2 / (e2 + (K_ODD * o) ** 2 + 1e-30)


def region(ids: np.ndarray, covered: np.ndarray, sigma_c: float) -> np.ndarray:
    """Covered pixels at least ``2 sigma_s`` from the silhouette whose 4-neighbour belongs to
    another triangle: a Mach band is centred on the slope discontinuity, where a step's
    (odd) response crosses zero."""
    sigma_s = 3.0 * sigma_c
    inner = ndimage.binary_erosion(covered, iterations=max(1, int(np.ceil(2 * sigma_s))))
    edge = np.zeros_like(covered)
    dx = ids[:, 1:] != ids[:, :-1]
    dy = ids[1:, :] != ids[:-1, :]
    edge[:, 1:] |= dx
    edge[:, :-1] |= dx
    edge[1:, :] |= dy
    edge[:-1, :] |= dy
    return inner & edge


def band_map(img, ref, ppd: float = 60.0, space: str = "lab", sigma_deg: float = 0.04):
    """The band response ``B`` (JND) of ``img`` against ``ref`` (linear RGB), channels
    combined as a Euclidean norm."""
    sigma_c = sigma_deg * ppd
    a, b = to_space(img, space), to_space(ref, space)
    maps = [band_response(a[..., k] - b[..., k], sigma_c) for k in range(a.shape[-1])]
    return np.sqrt(sum(m * m for m in maps))


def region_score(bmap, ids, covered, ppd: float = 60.0, sigma_deg: float = 0.04, select=None):
    """99th percentile of ``bmap`` over the scored region (``select`` restricts it further);
    NaN over an empty region (nothing to score is not "no visible bands")."""
    sel = region(ids, covered, sigma_deg * ppd)
    if select is not None:
        sel &= select
    return float(np.percentile(bmap[sel], 99)) if sel.any() else float("nan")


def visibility(img, ref, ids, covered, ppd: float = 60.0, space: str = "lab",
               sigma_deg: float = 0.04, select=None) -> tuple[float, np.ndarray]:
    """(score in JND, band-response map) of ``img`` against ``ref`` (linear RGB).
    ``select``: an optional boolean mask restricting the scored region (e.g. one object)."""
    bmap = band_map(img, ref, ppd, space, sigma_deg)
    return region_score(bmap, ids, covered, ppd, sigma_deg, select), np.where(covered, bmap, 0.0)


def synthetic_ramp(width=256, height=64, break_at=128, slope1=0.2, slope2=0.2, step=0.0,
                   base=30.0, offset=0):
    """A horizontal L* profile (as grey linear RGB): two linear pieces with slopes
    ``slope1``/``slope2`` (L* per pixel) meeting at ``break_at + offset``, plus a ``step``."""
    x = np.arange(width, dtype=float) - offset
    prof = base + np.where(x < break_at, slope1 * (x - break_at), slope2 * (x - break_at))
    prof = prof + np.where(x >= break_at, step, 0.0)
    lab = np.zeros((height, width, 3))
    lab[..., 0] = np.clip(prof, 0, 100)[None, :]
    return _srgb_decode(color.lab2rgb(lab))


def _srgb_decode(s):
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)
