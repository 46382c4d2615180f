"""Floating-point operations per covered pixel of a shading method, counted as its own code
executes (to tell whether a speed claim holds in arithmetic and fails on memory traffic,
or the reverse).

The method's shading function and every compiled kernel it reaches run as plain Python
(each Numba dispatcher replaced by its ``py_func``, recursively through the modules it
imports), on a scene whose float arrays hold :class:`Counted` numbers: every ``+ - * /``,
comparison, square root and transcendental call (``pow``/``**``, ``exp``, ``log``, ``cos``,
``acos``...) on a float is counted once as it executes, branches as taken. Integer work
(span walking, the id test, indexing) and NumPy set-up outside the kernels (SA's per-frame
triangle modes) are not counted. The counts divided by the scene's covered pixels are the
machine-independent half of a speed claim, beside the measured ratio and the venue's
ceiling. It is slow (a Python interpreter per operation): the quick corpus scenes.
"""
from __future__ import annotations

import collections
import functools
import math
import types

import numpy as np

KINDS = ("add/sub", "mul", "div", "sqrt", "compare", "transcendental")
_TRANSCENDENTAL = {"pow", "exp", "log", "log2", "exp2", "cos", "sin", "tan", "acos", "asin",
                   "atan", "atan2"}


class Counter:
    """The operations counted since :meth:`reset`."""
    def __init__(self):
        self.n = collections.Counter()

    def reset(self):
        self.n.clear()


COUNTS = Counter()


class Counted:
    """A float that counts the operations done with it (the result is Counted again)."""
    __slots__ = ("v",)

    def __init__(self, v):
        self.v = float(v)

    def __float__(self):
        return self.v

    def __int__(self):
        return int(self.v)

    def __index__(self):
        return int(self.v)

    def __bool__(self):
        return self.v != 0.0

    def __neg__(self):
        return Counted(-self.v)

    def __abs__(self):
        return Counted(abs(self.v))

    def __hash__(self):
        return hash(self.v)

    def __repr__(self):
        return f"Counted({self.v!r})"


def _value(x):
    return x.v if isinstance(x, Counted) else x


def _arith(name: str, kind: str):
    op = getattr(float, name)

    def f(a, b):
        COUNTS.n[kind] += 1
        return Counted(op(a.v, float(_value(b))))
    return f


def _compare(name: str):
    op = getattr(float, name)

    def f(a, b):
        COUNTS.n["compare"] += 1
        return op(a.v, float(_value(b)))
    return f


for _n, _k in (("__add__", "add/sub"), ("__radd__", "add/sub"), ("__sub__", "add/sub"),
               ("__rsub__", "add/sub"), ("__mul__", "mul"), ("__rmul__", "mul"),
               ("__truediv__", "div"), ("__rtruediv__", "div"), ("__pow__", "transcendental"),
               ("__rpow__", "transcendental")):
    setattr(Counted, _n, _arith(_n, _k))
for _n in ("__lt__", "__le__", "__gt__", "__ge__", "__eq__", "__ne__"):
    setattr(Counted, _n, _compare(_n))


class _Math:
    """``math`` with its float functions counted."""
    def __getattr__(self, name):
        f = getattr(math, name)
        if not callable(f):
            return f
        kind = "sqrt" if name == "sqrt" else ("transcendental" if name in _TRANSCENDENTAL else None)

        def g(*args):
            if kind:
                COUNTS.n[kind] += 1
            r = f(*[float(_value(a)) for a in args])
            return Counted(r) if isinstance(r, float) else r
        return g


def counted_array(a):
    """A float array as an object array of :class:`Counted`; other arrays unchanged."""
    if not isinstance(a, np.ndarray) or a.dtype.kind != "f":
        return a
    out = np.empty(a.shape, dtype=object)
    flat, src = out.reshape(-1), a.reshape(-1)
    for i in range(src.size):
        flat[i] = Counted(src[i])
    return out


class _NumPy:
    """``numpy`` whose float buffers (zeros, empty, ...) hold :class:`Counted` zeros."""
    _INT = (np.int64, np.int32, int, bool, np.bool_)

    def __getattr__(self, name):
        return getattr(np, name)

    def _buffer(self, shape, dtype=float):
        if dtype in self._INT:
            return np.zeros(shape, dtype)
        return counted_array(np.zeros(shape))

    zeros = empty = _buffer

    def zeros_like(self, a):
        return self._buffer(a.shape, a.dtype.type)

    empty_like = zeros_like


def _is_dispatcher(v) -> bool:
    from numba.core.registry import CPUDispatcher
    return isinstance(v, CPUDispatcher)


class _ModuleView:
    """A kernel module whose compiled functions run as counted Python."""
    def __init__(self, module, state):
        self._m, self._s = module, state

    def __getattr__(self, name):
        v = getattr(self._m, name)
        return self._s.plain(v) if _is_dispatcher(v) else v


class _State:
    def __init__(self):
        self.globals_memo: dict = {}

    def namespace(self, g: dict) -> dict:
        key = id(g)
        if key in self.globals_memo:
            return self.globals_memo[key]
        new = dict(g)
        self.globals_memo[key] = new
        for k, v in g.items():
            if _is_dispatcher(v):
                new[k] = self.plain(v)
            elif isinstance(v, types.FunctionType) and v.__globals__ is g:  # the module's own glue
                new[k] = self.plain(v)
            elif isinstance(v, types.ModuleType) and v.__name__.startswith(("shadebench", "_sbgen")):
                new[k] = _ModuleView(v, self)
            elif callable(v) and getattr(v, "__module__", "") in _ARRAY_SOURCES:
                new[k] = self._wrap(v)
        new["math"], new["np"] = _Math(), _NumPy()
        if isinstance(new.get("F"), type) and issubclass(new["F"], np.floating):
            new["F"] = Counted
        return new

    def plain(self, fn):
        """``fn`` (a dispatcher or a function) as Python over counted numbers."""
        f = fn.py_func if _is_dispatcher(fn) else fn
        return types.FunctionType(f.__code__, self.namespace(f.__globals__), f.__name__,
                                  f.__defaults__, f.__closure__)

    def _wrap(self, fn):
        """A helper of the kernels module: its arrays counted, its modules and kernels plain."""
        def g(*a, **k):
            r = fn(*a, **k)
            if isinstance(r, tuple):
                return tuple(counted_array(x) for x in r)
            if isinstance(r, types.ModuleType):
                return _ModuleView(r, self)
            if _is_dispatcher(r):
                return self.plain(r)
            return r
        return g


# the modules whose helpers return the kernels' arrays, kernel modules or kernels
_ARRAY_SOURCES = ("shadebench.renderer.shading.kernels", "shadebench.renderer.threads")


def per_pixel(method, prep) -> dict:
    """Operations per covered pixel of ``method`` (a registered frame method) on a prepared
    scene (:func:`shadebench.evaluation.runner.frames.prepare`), by kind, and ``total``."""
    state = _State()
    shade = state.plain(method.shade)
    r = prep.raster
    covered = int((r.ids >= 0).sum())
    out = counted_array(np.zeros((r.height, r.width, 3)))
    COUNTS.reset()
    shade(prep.scene, r, out, **method.params)
    n = dict(COUNTS.n)
    res = {k: n.get(k, 0) / covered for k in KINDS}
    res["total"] = sum(res.values())
    return res


SCENE = "sphere-med"  # the medium-detail object every shading speed claim includes


def counted_methods() -> tuple[str, ...]:
    """The methods whose operations are counted (and that are timed over frame sizes): those
    tagged ``op-counts`` in the registry."""
    from shadebench.renderer.registry import tagged
    return tagged("op-counts")


@functools.lru_cache(maxsize=2)
def _prepared(quick: bool, scene: str):
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare
    return prepare(get_scene(scene, quick))


def _count_one(quick: bool, scene: str, method: str) -> dict:
    """:func:`per_pixel` of registered ``method`` on ``scene`` (run in a counting process)."""
    from shadebench.renderer.registry import get_method
    return per_pixel(get_method(method), _prepared(quick, scene))


def _table(quick: bool, scene: str, methods: tuple, processes: int | None = None) -> dict:
    """:func:`per_pixel` of each method, the methods counted in ``processes`` fresh processes
    at once (default: the cores; counting is pure Python, one core per process; each method's
    count is the same wherever it runs)."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor
    n = max(1, min(processes or os.cpu_count() or 1, len(methods)))
    if n == 1:
        return {m: _count_one(quick, scene, m) for m in methods}
    with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn")) as pool:
        counts = list(pool.map(_count_one, [quick] * len(methods), [scene] * len(methods), methods))
    return dict(zip(methods, counts))


def operation_table(quick: bool = False, scene: str = SCENE, methods: tuple | None = None) -> dict:
    """method -> :func:`per_pixel` on ``scene`` of ``methods`` (default
    :func:`counted_methods`), stored by this module's code: counting runs the kernels as
    Python, seconds per method."""
    from shadebench.evaluation.stored import memo
    methods = counted_methods() if methods is None else methods
    return memo("operation-counts", __name__, (bool(quick), scene, tuple(methods)),
                lambda: _table(bool(quick), scene, tuple(methods)), log=lambda *_: None)
