"""Textures of scene objects: a validated spec, the texel array, and the reference lookup.

A textured object's diffuse reflectance at a surface point with texture coordinates
``(u, v)`` is ``kd * T(u, v)`` (per RGB channel; ``ka kd`` likewise for the ambient term),
where ``T`` is a linear float32 RGB image of ``H x W`` texels. Convention (the one Mitsuba 3's
``bitmap`` texture uses, checked with an asymmetric texture in ``tests/renderer/test_textures.py``):
texel row ``r`` and column ``c`` cover ``v in [r/H, (r+1)/H)`` and ``u in [c/W, (c+1)/W)``
(row 0 at ``v = 0``).

Filters (Mitsuba's ``filter_type``):

- ``nearest``: ``T(u, v) = texel[wrap(floor(v H)), wrap(floor(u W))]``;
- ``bilinear``: with ``x = u W - 1/2``, ``y = v H - 1/2``, ``x0 = floor(x)``, ``fx = x - x0``
  (same for y), the weighted mean of the four texels ``(x0 + {0,1}, y0 + {0,1})``, each
  index wrapped.

Wrap modes (Mitsuba's ``wrap_mode``) for an integer index ``i`` of ``n`` texels:
``repeat``: ``i mod n``; ``clamp``: ``min(max(i, 0), n - 1)``; ``mirror``: ``j = i mod 2n``,
``2n - 1 - j`` if ``j >= n`` else ``j``.

Sources: ``checker`` (``checks`` x ``checks`` squares of two colours, ``size`` texels),
``pattern`` (a band-limited, photo-like high-frequency pattern: a sum of fixed random
oriented sinusoids in three channels, ``size`` texels, ``seed``), ``arrow`` (an asymmetric
test image: no mirror symmetry, used to check the uv orientation), or an image file
(``path``: EXR, PNG, ... through OpenImageIO; 8-bit files are converted from sRGB to linear).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

FILTERS = ("nearest", "bilinear")
WRAPS = ("repeat", "clamp", "mirror")
PROCEDURAL = ("checker", "pattern", "arrow")
_KEYS = {"source", "path", "size", "checks", "seed", "filter", "wrap", "colours"}


class TextureError(ValueError):
    """A texture spec or texture file is invalid (a ``ValueError``: the CLI exits with 2)."""


def validate_texture(tex, where: str) -> dict:
    """A normalised copy of an object's ``texture`` dict; raises naming field and value."""
    if not isinstance(tex, dict):
        raise TextureError(f"{where}: expected a dict, got {tex!r}")
    unknown = set(tex) - _KEYS
    if unknown:
        raise TextureError(f"{where}: unknown keys {sorted(unknown)}")
    out = dict(tex)
    out.setdefault("filter", "bilinear")
    out.setdefault("wrap", "repeat")
    if out["filter"] not in FILTERS:
        raise TextureError(f"{where}.filter: must be one of {FILTERS}, got {out['filter']!r}")
    if out["wrap"] not in WRAPS:
        raise TextureError(f"{where}.wrap: must be one of {WRAPS}, got {out['wrap']!r}")
    if "path" in out:
        if "source" in out and out["source"] != "file":
            raise TextureError(f"{where}: give either 'path' or a procedural 'source', not both")
        out["source"] = "file"
        out["path"] = str(out["path"])
        return out
    src = out.get("source")
    if src not in PROCEDURAL:
        raise TextureError(f"{where}.source: must be one of {PROCEDURAL} (or give 'path'),"
                           f" got {src!r}")
    size = out.setdefault("size", 256)
    if not isinstance(size, int) or isinstance(size, bool) or not 1 <= size <= 8192:
        raise TextureError(f"{where}.size: expected an integer texel count in 1..8192,"
                           f" got {size!r}")
    if src == "checker":
        checks = out.setdefault("checks", 8)
        if not isinstance(checks, int) or not 1 <= checks <= size:
            raise TextureError(f"{where}.checks: expected an integer in 1..size, got {checks!r}")
        cols = out.setdefault("colours", [[0.9, 0.9, 0.85], [0.15, 0.2, 0.35]])
        try:
            arr = np.asarray(cols, dtype=float)
        except (TypeError, ValueError):
            arr = np.zeros(0)
        if arr.shape != (2, 3) or not np.all(np.isfinite(arr)) or arr.min() < 0:
            raise TextureError(f"{where}.colours: expected two non-negative RGB triples,"
                               f" got {cols!r}")
        out["colours"] = arr.tolist()
    if src == "pattern":
        out.setdefault("seed", 3)
    return out


def _checker(size, checks, colours):
    idx = (np.arange(size) * checks) // size
    parity = (idx[:, None] + idx[None, :]) % 2
    return np.asarray(colours, np.float32)[parity]


def _pattern(size, seed):
    """Sum of 24 random oriented sinusoids (periods 3-40 texels) per channel, in [0.05, 0.95]."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size].astype(np.float64) / size
    img = np.zeros((size, size, 3))
    for c in range(3):
        for _ in range(24):
            ang = rng.uniform(0, np.pi)
            freq = size / rng.uniform(3.0, 40.0)
            freq = max(1, round(freq))  # whole periods: the pattern tiles seamlessly
            kx, ky = round(freq * np.cos(ang)), round(freq * np.sin(ang))
            img[..., c] += np.sin(2 * np.pi * (kx * x + ky * y) + rng.uniform(0, 2 * np.pi))
    img = (img - img.min()) / (img.max() - img.min())
    return (0.05 + 0.9 * img).astype(np.float32)


def _arrow(size):
    """Dark background, a bright red bar along v = 0..1 at u ~ 0.2 and a green bar along
    u at v ~ 0.8, and a blue square near (u, v) = (0.8, 0.2): no symmetry."""
    img = np.full((size, size, 3), 0.05, np.float32)
    s = lambda f: int(f * size)  # noqa: E731
    img[:, s(0.15):max(s(0.25), s(0.15) + 1), 0] = 0.9
    img[s(0.75):max(s(0.85), s(0.75) + 1), :, 1] = 0.9
    img[s(0.1):max(s(0.3), s(0.1) + 1), s(0.7):max(s(0.9), s(0.7) + 1), 2] = 0.9
    return img


def _read_file(path: Path, where: str) -> np.ndarray:
    import OpenImageIO as oiio
    if not path.is_file():
        raise TextureError(f"{where}.path: texture file {path}: not found")
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise TextureError(f"{where}.path: texture file {path}: cannot be read as an image"
                           f" ({oiio.geterror().strip() or 'unknown format'})")
    try:
        spec = inp.spec()
        fmt = str(spec.format)
        data = inp.read_image(0, 0, 0, spec.nchannels, "float")
    finally:
        inp.close()
    if data is None or data.ndim != 3 or data.shape[0] == 0 or data.shape[1] == 0:
        raise TextureError(f"{where}.path: texture file {path}: has size 0 or no pixels")
    if data.shape[2] == 1:
        data = np.repeat(data, 3, axis=2)
    data = np.asarray(data[..., :3], np.float64)
    if fmt in ("uint8", "uint16"):  # display-referred files: sRGB to linear
        data = np.where(data <= 0.04045, data / 12.92, ((data + 0.055) / 1.055) ** 2.4)
    if not np.all(np.isfinite(data)) or data.min() < 0:
        raise TextureError(f"{where}.path: texture file {path}: texels must be finite and"
                           " non-negative")
    # files store the top row first; row 0 of the texel array is v = 0 (the bottom)
    return np.ascontiguousarray(data[::-1], dtype=np.float32)


_CACHE: dict = {}


def texture_array(tex: dict, where: str = "texture") -> np.ndarray:
    """``(H, W, 3)`` float32 linear texels of a validated texture spec (memoised)."""
    key = repr(sorted(tex.items()))
    if tex.get("source") == "file":
        p = Path(tex["path"])
        key += repr(p.stat().st_mtime_ns) if p.is_file() else ""
    if key not in _CACHE:
        src = tex["source"]
        if src == "file":
            arr = _read_file(Path(tex["path"]), where)
        elif src == "checker":
            arr = _checker(tex["size"], tex["checks"], tex["colours"])
        elif src == "pattern":
            arr = _pattern(tex["size"], tex["seed"])
        else:
            arr = _arrow(tex["size"])
        if arr.size == 0:
            raise TextureError(f"{where}: texture of size 0")
        _CACHE[key] = np.ascontiguousarray(arr, dtype=np.float32)
    return _CACHE[key]


def file_bytes(tex: dict, where: str) -> bytes:
    """The bytes of a texture file (for the scene hash), or b'' for procedural ones."""
    if tex.get("source") != "file":
        return b""
    try:
        return Path(tex["path"]).read_bytes()
    except OSError as e:
        raise TextureError(f"{where}.path: texture file {tex['path']}: {e.strerror}") from None


def wrap_index(i: np.ndarray, n: int, mode: str) -> np.ndarray:
    """Texel index ``i`` brought into ``[0, n)`` by ``mode``: ``repeat`` (modulo),
    ``clamp``, or otherwise mirrored repeat."""
    if mode == "repeat":
        return np.mod(i, n)
    if mode == "clamp":
        return np.clip(i, 0, n - 1)
    j = np.mod(i, 2 * n)
    return np.where(j >= n, 2 * n - 1 - j, j)


def sample(texels: np.ndarray, u, v, filt: str, wrap: str) -> np.ndarray:
    """The reference lookup ``T(u, v)`` in NumPy (float64), for tests and analysis."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    h, w = texels.shape[:2]
    t = texels.astype(np.float64)
    if filt == "nearest":
        return t[wrap_index(np.floor(v * h).astype(np.int64), h, wrap),
                 wrap_index(np.floor(u * w).astype(np.int64), w, wrap)]
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
    xa, xb = wrap_index(x0, w, wrap), wrap_index(x0 + 1, w, wrap)
    ya, yb = wrap_index(y0, h, wrap), wrap_index(y0 + 1, h, wrap)
    return ((1 - fy) * ((1 - fx) * t[ya, xa] + fx * t[ya, xb])
            + fy * ((1 - fx) * t[yb, xa] + fx * t[yb, xb]))


def check_uvs(uvs, n_vertices: int, where: str) -> np.ndarray:
    """Validated ``(V, 2)`` float texture coordinates, one pair per vertex."""
    arr = np.asarray(uvs, dtype=np.float64)
    if arr.ndim != 2 or arr.shape != (n_vertices, 2):
        raise TextureError(f"{where}: uv array must have shape ({n_vertices}, 2),"
                           f" got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int((~np.isfinite(arr)).any(axis=1).sum())
        raise TextureError(f"{where}: uv array contains NaN or infinity ({bad} vertices)")
    return arr.astype(np.float32).astype(np.float64)


