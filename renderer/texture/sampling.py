"""Texture tables for the kernels and the compiled texel lookup (nearest / bilinear).

The lookup is :func:`shadebench.core.textures.sample` (Mitsuba's ``bitmap`` convention: row
0 at ``v = 0``; nearest ``texel[floor(v H), floor(u W)]``; bilinear about texel centres,
``x = u W - 1/2``) compiled with Numba. ``TextureTable`` packs every textured object's texels
into one ``(K, Hmax, Wmax, 3)`` float32 array with per-material index, size, filter and wrap
codes; ``raster_uvs`` gives each raster triangle's vertex texture coordinates.

A clipped triangle's vertices are not mesh vertices, so its uvs are found from the world
positions of its vertices: the barycentric coordinates of each in its source triangle
(``raster.source``) weight the source's uvs; for an unclipped triangle they are the
source's own uvs (to rounding). The raster pass itself is left untouched.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from shadebench.core.textures import FILTERS, WRAPS, texture_array

FILTER_CODES = {f: i for i, f in enumerate(FILTERS)}   # nearest 0, bilinear 1
WRAP_CODES = {w: i for i, w in enumerate(WRAPS)}       # repeat 0, clamp 1, mirror 2


@dataclass
class TextureTable:
    """Every textured object's texels packed for the kernels: ``texels`` (K, Hmax, Wmax, 3)
    float32, each material's texture index ``mat_tex`` (-1: untextured), each texture's
    ``height``, ``width`` and filter / wrap codes; :meth:`from_spec` builds it (None without
    textures)."""
    texels: np.ndarray   # (K, Hmax, Wmax, 3) float32
    mat_tex: np.ndarray  # (M,) int64 texture index of each material, -1 untextured
    height: np.ndarray   # (K,) int64
    width: np.ndarray    # (K,) int64
    filt: np.ndarray     # (K,) int64 FILTER_CODES
    wrap: np.ndarray     # (K,) int64 WRAP_CODES

    @classmethod
    def from_spec(cls, spec) -> "TextureTable | None":
        texs = [(m, o.texture) for m, o in enumerate(spec.objects) if o.texture is not None]
        if not texs:
            return None
        arrays = [texture_array(t, f"scene {spec.name!r}.objects[{m}].texture") for m, t in texs]
        hmax, wmax = max(a.shape[0] for a in arrays), max(a.shape[1] for a in arrays)
        texels = np.zeros((len(arrays), hmax, wmax, 3), np.float32)
        for k, a in enumerate(arrays):
            texels[k, : a.shape[0], : a.shape[1]] = a
        mat_tex = np.full(len(spec.objects), -1, np.int64)
        for k, (m, _) in enumerate(texs):
            mat_tex[m] = k
        return cls(texels, mat_tex,
                   np.array([a.shape[0] for a in arrays], np.int64),
                   np.array([a.shape[1] for a in arrays], np.int64),
                   np.array([FILTER_CODES[t["filter"]] for _, t in texs], np.int64),
                   np.array([WRAP_CODES[t["wrap"]] for _, t in texs], np.int64))


def mesh_uvs(meshes) -> np.ndarray | None:
    """``(T, 3, 2)`` per-corner uvs of the concatenated meshes (zeros for untextured ones)."""
    if all(m.uvs is None for m in meshes):
        return None
    parts = [m.uvs[m.faces] if m.uvs is not None else np.zeros((len(m.faces), 3, 2))
             for m in meshes]
    return np.ascontiguousarray(np.concatenate(parts))


_UV_CACHE: dict = {}


def raster_uvs(scene, raster) -> np.ndarray:
    """``(T, 3, 2)`` uvs of the raster's triangles (memoised per raster)."""
    key = id(raster)
    hit = _UV_CACHE.get(key)
    if hit is not None and hit[0] is raster.source:
        return hit[1]
    src = raster.source
    p0, p1, p2 = (scene.positions[src, i] for i in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d11, d12, d22 = (e1 * e1).sum(-1), (e1 * e2).sum(-1), (e2 * e2).sum(-1)
    det = d11 * d22 - d12 * d12
    det = np.where(det == 0, 1.0, det)
    out = np.empty((len(src), 3, 2))
    suv = scene.uvs[src]
    for c in range(3):
        d = raster.positions[:, c] - p0
        a, b = (d * e1).sum(-1), (d * e2).sum(-1)
        l1 = (d22 * a - d12 * b) / det
        l2 = (d11 * b - d12 * a) / det
        out[:, c] = (1 - l1 - l2)[:, None] * suv[:, 0] + l1[:, None] * suv[:, 1] + l2[:, None] * suv[:, 2]
    same = np.all(raster.positions == scene.positions[src], axis=(1, 2))
    out[same] = suv[same]
    if len(_UV_CACHE) > 32:
        _UV_CACHE.clear()
    _UV_CACHE[key] = (raster.source, np.ascontiguousarray(out))
    return _UV_CACHE[key][1]


@numba.njit(cache=True, inline="always")
def wrap_index(i, n, mode):
    """Texel index ``i`` brought into ``[0, n)`` by wrap code ``mode``: 0 repeat, 1 clamp,
    2 mirror (compiled :func:`shadebench.core.textures.wrap_index`)."""
    if mode == 0:
        j = i % n
        return j + n if j < 0 else j
    if mode == 1:
        return min(max(i, 0), n - 1)
    j = i % (2 * n)
    if j < 0:
        j += 2 * n
    return 2 * n - 1 - j if j >= n else j


@numba.njit(cache=True, inline="always")
def sample_texture(texels, k, h, w, filt, wrap, u, v):
    """RGB of texture ``k`` at ``(u, v)`` (``h x w`` texels, filter and wrap codes)."""
    if filt == 0:
        r = wrap_index(int(math.floor(v * h)), h, wrap)
        c = wrap_index(int(math.floor(u * w)), w, wrap)
        return (np.float64(texels[k, r, c, 0]), np.float64(texels[k, r, c, 1]),
                np.float64(texels[k, r, c, 2]))
    x = u * w - 0.5
    y = v * h - 0.5
    x0 = math.floor(x)
    y0 = math.floor(y)
    fx = x - x0
    fy = y - y0
    xa = wrap_index(int(x0), w, wrap)
    xb = wrap_index(int(x0) + 1, w, wrap)
    ya = wrap_index(int(y0), h, wrap)
    yb = wrap_index(int(y0) + 1, h, wrap)
    w00, w01, w10, w11 = (1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy
    r = w00 * texels[k, ya, xa, 0] + w01 * texels[k, ya, xb, 0] + w10 * texels[k, yb, xa, 0] + w11 * texels[k, yb, xb, 0]
    g = w00 * texels[k, ya, xa, 1] + w01 * texels[k, ya, xb, 1] + w10 * texels[k, yb, xa, 1] + w11 * texels[k, yb, xb, 1]
    b = w00 * texels[k, ya, xa, 2] + w01 * texels[k, ya, xb, 2] + w10 * texels[k, yb, xa, 2] + w11 * texels[k, yb, xb, 2]
    return r, g, b
