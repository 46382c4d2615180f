"""Loops over one specular function, the template for the chapter-2 kernel benchmarks and
the error analysis (:mod:`renderer.codegen` instantiates it per function and dtype).

- ``apply(xs, c, out)``: ``out[i] = f(xs[i], c)``, the analysis's vector evaluation;
- ``throughput(xs, c, out, reps)``: the same ``reps`` times; results go to an array, no
  loop-carried dependency, so LLVM may vectorise it (SIMD) where ``f`` allows;
- ``latency(xs, c, eps, reps)``: a dependent chain ``a = f(xs[i] + eps a, c)``, as a scalar
  shader's instruction stream is (``eps`` is a run-time 0-ish value the compiler cannot
  fold, so each call waits for the previous result);
- ``copy(xs, c, out, reps)``: ``out[i] = xs[i]``, the memory-bound floor of ``throughput``.
"""
import numba

from shadebench.renderer.shading.specular import F, b0_pow as fn  # codegen: function


@numba.njit(cache=True, inline="always", error_model="numpy")
def coefficients(c):
    """The coefficient vector as a tuple of scalars: loop-invariant, cannot alias ``out``."""
    return (c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7])


@numba.njit(cache=True, error_model="numpy")
def apply(xs, c, out):
    """``out[i] = f(xs[i], c)`` for every ``i``: the specular function over an array."""
    ct = coefficients(c)
    for i in range(xs.shape[0]):
        out[i] = fn(xs[i], ct)


@numba.njit(cache=True, error_model="numpy")
def throughput(xs, c, out, reps):
    """``out[i] = f(xs[i], c)`` over the array, ``reps`` times, with no loop-carried
    dependency (the throughput benchmark)."""
    ct = coefficients(c)
    for _ in range(reps):
        for i in range(xs.shape[0]):
            out[i] = fn(xs[i], ct)


@numba.njit(cache=True, error_model="numpy")
def latency(xs, c, eps, reps):
    """The dependent chain ``a = f(xs[i] + eps a, c)`` over the array, ``reps`` times; returns
    the last ``a`` (the latency benchmark)."""
    ct = coefficients(c)
    a = F(0.0)
    for _ in range(reps):
        for i in range(xs.shape[0]):
            a = fn(xs[i] + eps * a, ct)
    return a


@numba.njit(cache=True, error_model="numpy")
def copy(xs, c, out, reps):
    """``out[i] = xs[i]`` over the array, ``reps`` times: the memory-bound floor of
    :func:`throughput` (``c`` unused)."""
    for _ in range(reps):
        for i in range(xs.shape[0]):
            out[i] = xs[i]
