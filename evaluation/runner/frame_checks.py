"""What a checked render (:func:`evaluation.runner.frames.render_checked`) asks of a frame,
in one pass over its pixels: the covered pixels set to a sentinel before the method runs,
and afterwards the count of background pixels it wrote (non-zero) and of covered pixels it
left unwritten (all three channels still the sentinel), the background then set to 0.

The same counts as ``(out[~covered] != 0).any(-1).sum()`` and ``(out[covered] ==
sentinel).all(-1).sum()``, with ``covered = ids >= 0``, without the masked copies (a 2048²
frame's boolean indexing cost more than most methods' shading).
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def fill_covered(out, ids, value):
    """``out[ids >= 0] = value`` (every channel)."""
    h, w, c = out.shape
    for y in range(h):
        for x in range(w):
            if ids[y, x] >= 0:
                for k in range(c):
                    out[y, x, k] = value


@numba.njit(cache=True)
def check_and_clear(out, ids, sentinel):
    """``(outside, unshaded)``: background pixels with a non-zero channel, covered pixels
    whose every channel is ``sentinel``; the background is then set to 0."""
    h, w, c = out.shape
    outside = 0
    unshaded = 0
    for y in range(h):
        for x in range(w):
            if ids[y, x] >= 0:
                same = True
                for k in range(c):
                    if out[y, x, k] != sentinel:
                        same = False
                unshaded += same
            else:
                wrote = False
                for k in range(c):
                    if out[y, x, k] != 0.0:
                        wrote = True
                    out[y, x, k] = 0.0
                outside += wrote
    return outside, unshaded
