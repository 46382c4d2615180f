"""Edges of 3-D objects in screen space, chapter 5: ``L9`` (Gouraud intensity and edge
antialiasing in one pass, logical A-buffer) and ``L10`` (pixels missed between adjacent
polygons, against the same trajectory rasteriser without the fix); kernels in
:mod:`renderer.primitives.edges`."""
from __future__ import annotations

import numpy as np

from shadebench.renderer.registry import PRIMITIVE, register_method
from shadebench.renderer.primitives import edges as E
from shadebench.renderer.primitives.fragments import fragment_buffers
from shadebench.core.primitive_sets import Fragments

TRIS = ("primitives", "triangles")


@register_method("l9-abuffer", kind=PRIMITIVE, thesis_ids=("L9",), family="edges", needs=TRIS,
                 description="L9 Gouraud + edge antialiasing in one pass, 4x4 logical A-buffer")
def draw_l9(prims):
    """L9: Gouraud intensity and edge antialiasing of a triangle set in one pass with a 4x4
    logical A-buffer: fragments (``pid`` 0) of coverage = set bits / 16, and the intensity
    image as ``.intensity``."""
    W, H = prims.resolution
    abuf = np.zeros((H, W), np.int64)
    ibuf = np.zeros((H, W))
    E.l9_abuffer(np.ascontiguousarray(prims.triangles), np.ascontiguousarray(prims.intensities), W, H, abuf, ibuf)
    y, x = np.nonzero(abuf)
    cnt = np.array([bin(int(m)).count("1") for m in abuf[y, x]], dtype=np.float64)
    f = Fragments(np.zeros(len(x), np.int64), x.astype(np.int64), y.astype(np.int64), cnt / 16.0)
    f.intensity = ibuf
    return f


def _l10(prims, fix):
    W, H = prims.resolution
    tri = np.ascontiguousarray(prims.triangles)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]) / 2
    cap = int((area.sum() * 2 + 8 * np.ptp(tri[:, :, 1], axis=1).sum() + 64 * len(tri))) + 64
    bufs = fragment_buffers(cap)
    n = E.l10_trajectory(tri, W, H, bool(fix), *bufs)
    return Fragments(*(b[:n] for b in bufs))


@register_method("l10-crack-fill", kind=PRIMITIVE, thesis_ids=("L10",), family="edges", needs=TRIS,
                 description="L10: trajectory rasteriser that detects and fills pixels missed between adjacent polygons")
def draw_l10(prims, fix: bool = True):
    """L10: the fragments (``pid`` = triangle) of the trajectory rasteriser with the fill of
    pixels missed between adjacent polygons (``fix=False``: without it)."""
    return _l10(prims, fix)


@register_method("trajectory-raster", kind=PRIMITIVE, family="edges", needs=TRIS,
                 description="the same trajectory rasteriser without L10's fix (shows the missed pixels)")
def draw_trajectory(prims):
    """The fragments of the trajectory rasteriser without L10's fix (the missed pixels show)."""
    return _l10(prims, False)
