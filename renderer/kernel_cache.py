"""Numba's on-disk cache of compiled kernels, guarded: an unreadable entry is compiled again.

Numba raises when a cached kernel's index (``.nbi``) or data (``.nbc``) file is truncated or
corrupt (an ``UnpicklingError`` from ``numba/core/caching.py``), and the method whose kernel
it is then fails on every later run too. :func:`guard` wraps ``Cache.load_overload`` (once per
process, from ``renderer/__init__.py``): such an entry's index file is removed, one line naming
it goes to stderr, and Numba compiles the kernel and writes the entry again, as for a kernel
never compiled.
"""
from __future__ import annotations

import os

_GUARDED = "_shadebench_guarded"


def guard() -> None:
    """Install the guard (idempotent)."""
    from numba.core import caching
    original = caching.Cache.load_overload
    if getattr(original, _GUARDED, False):
        return

    def load_overload(self, sig, target_context):
        from shadebench.core.cache import note_read, unreadable
        index = getattr(self._cache_file, "_index_path", None)
        if index and os.path.exists(index):
            note_read(index)
        try:
            return original(self, sig, target_context)
        except Exception as e:  # noqa: BLE001 - any unreadable entry: compiled again
            unreadable(index or self._name, e, "compiling the kernel again")
            if index:
                try:
                    os.unlink(index)  # a fresh index: the new entry is written as for a new kernel
                except FileNotFoundError:
                    pass
            return None

    setattr(load_overload, _GUARDED, True)
    caching.Cache.load_overload = load_overload
