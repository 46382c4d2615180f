"""Fragments of 2-D primitives (chapter 5): buffers, one compiled kernel call, per-primitive
peers.

A compiled primitive kernel is called as ``n = kernel(*args, P, X, Y, V)`` with four
preallocated fragment buffers (primitive id, pixel ``x``, ``y``, value) of a capacity its
method computes, and returns the number of fragments written. A method's kernel builder
(``register_method(..., kind="primitive", kernel=...)``) returns ``(kernel, args,
capacity)``: the draw call (:func:`run_kernel`) and the speed tables time the very same call.
"""
from __future__ import annotations

import math

import numpy as np

from shadebench.core.primitive_sets import Fragments


def fragment_buffers(capacity: int):
    """Four empty fragment arrays: ``pid, x, y`` (int64) and ``v`` (float64)."""
    return (np.empty(capacity, np.int64), np.empty(capacity, np.int64), np.empty(capacity, np.int64),
            np.empty(capacity, np.float64))


def run_kernel(job) -> Fragments:
    """Call ``kernel(*args, *buffers)`` of ``job = (kernel, args, capacity)``; its fragments."""
    kernel, args, capacity = job
    bufs = fragment_buffers(capacity)
    n = kernel(*args, *bufs)
    return Fragments(*(b[:n] for b in bufs))


def per_primitive(items, fn) -> Fragments:
    """Fragments of ``fn(item) -> (rows, cols, values)`` for every item; an item ``fn``
    returns None for is unsupported (its index listed in ``.unsupported``)."""
    parts, unsupported = [], []
    for i, item in enumerate(items):
        res = fn(item)
        if res is None:
            unsupported.append(i)
            continue
        rr, cc, val = res
        parts.append(Fragments(np.full(len(rr), i), np.asarray(cc, np.int64), np.asarray(rr, np.int64),
                               np.asarray(val, np.float64)))
    f = Fragments.concat(parts)
    f.unsupported = unsupported
    return f


def round_half_up(v) -> int:
    """``floor(v + 0.5)``: the integer coordinates handed to the scikit-image peers."""
    return int(math.floor(v + 0.5))
