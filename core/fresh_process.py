"""One call in a fresh interpreter, for work whose peak memory the caller must not keep.

A process's peak resident memory is a peak: freeing a 1.3 M-triangle scene does not lower
it, and every process started from it afterwards counts the parent's pages at its start in
its own peak (``fork`` then ``exec``). A one-off case that large, run inside the report,
would set the whole run's peak. :func:`call_fresh` runs ``fn(*args, **kwargs)`` in a spawned
interpreter (spawned, not forked: Mitsuba's and Numba's threads may be running) that ends
when the call returns; its result comes back pickled, its exception is raised here.
``fn`` must be importable by name (a module-level function).
"""
from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor


def call_fresh(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` in a fresh spawned process; its return value."""
    with ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn")) as pool:
        return pool.submit(fn, *args, **kwargs).result()
