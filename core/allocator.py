"""Freed memory handed back to the system at once, in the process that asks for it.

glibc's malloc raises its mmap threshold each time a large block allocated by ``mmap`` is
freed (up to 32 MiB), so after the first frames a long run allocates its frame-sized NumPy
arrays on the heap, and a heap keeps its free pages until its top is free: a long run's
process holds its freed frames and temporaries, and its peak (the run's peak) grows with them. :func:`return_freed_memory` fixes the threshold at
:data:`THRESHOLD` (``mallopt(M_MMAP_THRESHOLD)``, which also turns off the dynamic rise) and
trims the heap's top above it (``mallopt(M_TRIM_THRESHOLD)``): a block of 1 MiB or more is
its own mapping, unmapped when freed.

Process-local: it changes no environment variable, so the timing processes the report
starts keep glibc's default allocator (the allocator is part of what a timing measures:
``evaluation.timing.SPEED_ENVIRONMENT``). On a C library other than glibc it does nothing.
"""
from __future__ import annotations

import ctypes
import ctypes.util

THRESHOLD = 1 << 20  # bytes
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's <malloc.h>


def return_freed_memory() -> bool:
    """Set this process's mmap and trim thresholds to :data:`THRESHOLD`; False where glibc's
    ``mallopt`` is not available."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    return bool(mallopt(M_MMAP_THRESHOLD, THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, THRESHOLD))
