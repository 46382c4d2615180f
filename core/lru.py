"""A memo bounded by count and bytes: the most recently used entries are kept, the oldest
dropped first, so that a report that visits many scenes (dense meshes of millions of
triangles among them) does not hold every scene's arrays until it ends.

``nbytes(value)`` counts the NumPy arrays reachable through a value's attributes, lists,
tuples and dicts (two levels deep is enough for meshes, scene arrays and raster buffers).
"""
from __future__ import annotations

from collections import OrderedDict

import numpy as np


def nbytes(value, depth: int = 3) -> int:
    """Bytes of the NumPy arrays reachable from ``value`` through dicts, lists, tuples and
    object attributes, at most ``depth`` levels deep."""
    if isinstance(value, np.ndarray):
        return value.nbytes
    if depth <= 0:
        return 0
    if isinstance(value, dict):
        return sum(nbytes(v, depth - 1) for v in value.values())
    if isinstance(value, (list, tuple)):
        return sum(nbytes(v, depth - 1) for v in value)
    fields = getattr(value, "__dict__", None)
    return sum(nbytes(v, depth - 1) for v in fields.values()) if fields else 0


class BoundedMemo:
    """``get(key)`` / ``put(key, value)``; at most ``max_items`` entries and about
    ``max_bytes`` (the newest entry is always kept, however large)."""

    def __init__(self, max_items: int, max_bytes: int):
        self.max_items, self.max_bytes = max_items, max_bytes
        self._data: OrderedDict = OrderedDict()
        self._sizes: dict = {}

    def __contains__(self, key) -> bool:
        return key in self._data

    def __len__(self) -> int:
        return len(self._data)

    def get(self, key, default=None):
        if key not in self._data:
            return default
        self._data.move_to_end(key)
        return self._data[key]

    def put(self, key, value) -> None:
        self._data[key] = value
        self._data.move_to_end(key)
        self._sizes[key] = nbytes(value)
        while len(self._data) > 1 and (len(self._data) > self.max_items
                                       or sum(self._sizes.values()) > self.max_bytes):
            old, _ = self._data.popitem(last=False)
            del self._sizes[old]

    def pop(self, key, default=None):
        self._sizes.pop(key, None)
        return self._data.pop(key, default)

    def clear(self) -> None:
        self._data.clear()
        self._sizes.clear()
