"""Near-plane clipping (Sutherland-Hodgman against ``w = near``) and back-face culling.

A triangle with every vertex at ``w >= near`` passes unchanged, one with none is dropped,
and the rest are clipped to a polygon of 3 or 4 vertices and fanned back into triangles;
attributes (world position, normal) are interpolated linearly in 3-D, which is exact for
attributes that are linear over the triangle. Culling keeps triangles whose projected
signed area shows them front-facing (counter-clockwise seen from outside); zero-area
triangles cover no pixel centre and are dropped.
"""
from __future__ import annotations

import numpy as np


def clip_near(cam_pos, attrs, near):
    """``cam_pos``: (T, 3, 3) camera-space vertices; ``attrs``: list of (T, 3, k) arrays.
    Returns the kept/created triangles' camera positions, attributes and source indices."""
    w = cam_pos[:, :, 2]
    inside = w >= near
    full = inside.all(axis=1)
    partial = np.flatnonzero(inside.any(axis=1) & ~full)
    keep = np.flatnonzero(full)
    out_pos, out_attrs, out_src = [cam_pos[keep]], [[a[keep]] for a in attrs], [keep]
    for t in partial:
        poly = []  # list of (cam position, [attributes])
        for i in range(3):
            j = (i + 1) % 3
            pi, pj = cam_pos[t, i], cam_pos[t, j]
            if inside[t, i]:
                poly.append((pi, [a[t, i] for a in attrs]))
            if inside[t, i] != inside[t, j]:
                s = (near - pi[2]) / (pj[2] - pi[2])
                p = pi + s * (pj - pi)
                p[2] = near
                poly.append((p, [a[t, i] + s * (a[t, j] - a[t, i]) for a in attrs]))
        for k in range(1, len(poly) - 1):
            tri = (poly[0], poly[k], poly[k + 1])
            out_pos.append(np.array([v[0] for v in tri])[None])
            for m in range(len(attrs)):
                out_attrs[m].append(np.array([v[1][m] for v in tri])[None])
            out_src.append(np.array([t]))
    return (np.concatenate(out_pos), [np.concatenate(a) for a in out_attrs],
            np.concatenate(out_src).astype(np.int64))


def front_facing(sx, sy):
    """Signed screen area (y down) is negative for triangles counter-clockwise in the world
    as seen from the camera."""
    area2 = (sx[:, 1] - sx[:, 0]) * (sy[:, 2] - sy[:, 0]) - (sx[:, 2] - sx[:, 0]) * (sy[:, 1] - sy[:, 0])
    return area2 < 0
