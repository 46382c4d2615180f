"""Kernel configurations: :mod:`renderer.shading.classic_kernels` compiled with a chosen specular function
(``B*`` of :mod:`renderer.shading.specular`) and dtype, and the arrays it reads, cast once.

``kernels(key="b0", dtype="float64")`` returns a module with ``phong_kernel``,
``gouraud_kernel``, ``flat_kernel``; ``args(scene, raster, key, dtype)`` the argument tuples.
"""
from __future__ import annotations

import functools

import numpy as np

from shadebench.renderer.shading import classic_kernels as shading

from shadebench.renderer.shading import specular
from shadebench.renderer.codegen import instantiate

DTYPES = {"float64": np.float64, "float32": np.float32}


def _check(key: str, dtype: str):
    if key not in specular.FUNCTIONS:
        raise ValueError(f"unknown specular function {key!r}; known: {', '.join(specular.FUNCTIONS)}")
    if dtype not in DTYPES:
        raise ValueError(f"dtype must be float32 or float64, got {dtype!r}")


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def specular_module(dtype: str = "float64"):
    """:mod:`renderer.shading.specular` built for ``dtype`` (the module itself for float64)."""
    if dtype == "float64":
        return specular
    return instantiate(specular, {"# codegen: dtype line": f"F = np.{dtype}"})


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def normals_module(dtype: str = "float64"):
    """:mod:`renderer.shading.normals` built for ``dtype`` (the module itself for float64)."""
    from shadebench.renderer.shading import normals
    if dtype == "float64":
        return normals
    return instantiate(normals, {"# codegen: specular": f"from {specular_module(dtype).__name__} import F"})


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def span_kernels(normals: str = "v0", key: str = "b0", dtype: str = "float64"):
    """:mod:`renderer.shading.span_kernels` with normal strategy ``normals`` (``v0``..``v5``, ``s3``),
    specular function ``key`` and ``dtype``."""
    from shadebench.renderer.shading import normals as nmod
    from shadebench.renderer.shading import span_kernels as span_shading
    _check(key, dtype)
    if normals not in nmod.STRATEGIES:
        raise ValueError(f"unknown normal strategy {normals!r}; known: {', '.join(nmod.STRATEGIES)}")
    return instantiate(span_shading, {
        "# codegen: normals": f"from {normals_module(dtype).__name__} import {normals}_init as n_init,"
                              f" {normals}_step as n_step",
        "# codegen: shading": f"from {kernels(key, dtype).__name__} import F, CHUNK, ROWS, L0, L1, L2,"
                              " NX, NY, NZ, interpolate3, interpolate_positions, perspective_weights,"
                              " plane_at, shade_batch_given_normals, shade_point"})


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def intensity_kernels(key: str = "b0", dtype: str = "float64"):
    """:mod:`renderer.shading.intensity_kernels` (S1, S2, S5) with ``key`` and ``dtype``."""
    from shadebench.renderer.shading import intensity_kernels as intensity_shading
    _check(key, dtype)
    return instantiate(intensity_shading, {
        "# codegen: shading": f"from {kernels(key, dtype).__name__} import F, CHUNK, ROWS, L0, L1, L2,"
                              " interpolate3, interpolate_batch, perspective_weights, plane_at,"
                              " shade_batch, shade_point"})


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def kernels(key: str = "b0", dtype: str = "float64"):
    """:mod:`renderer.shading.classic_kernels` compiled with specular function ``key``
    (``b0``..``b8k3``) and ``dtype`` (the module itself for ``b0``, float64); raises ValueError
    for an unknown key or dtype."""
    _check(key, dtype)
    if key == "b0" and dtype == "float64":
        return shading
    fn = specular.FUNCTIONS[key].scalar.py_func.__name__
    src = specular_module(dtype).__name__ if dtype != "float64" else specular.__name__
    return instantiate(shading, {"# codegen: specular": f"from {src} import F, {fn} as spec_fn",
                                 "# codegen: exact pow": "EXACT_POW = False  # not B0 in float64"})


def _memo(obj, key, make):
    store = obj.__dict__.setdefault("_cast_memo", {})
    if key not in store:
        store[key] = make()
    return store[key]


def raster_args(raster, dtype: str = "float64"):
    """The raster arrays the kernels read, in kernel argument order (ids, planes, 1/w,
    positions, normals, material, span start, y, x0, x1), floats cast to ``dtype`` (the
    raster's own arrays when they have it: a frame's raster is new, and copying 2 MB of
    sphere-high's per frame showed in the frame time); memoised on ``raster``."""
    f = DTYPES[dtype]
    return _memo(raster, ("raster", dtype), lambda: (
        raster.ids, raster.planes.astype(f, copy=False), raster.inv_w.astype(f, copy=False),
        raster.positions.astype(f, copy=False), raster.normals.astype(f, copy=False), raster.material, raster.span_start, raster.span_y,
        raster.span_x0, raster.span_x1))


def shading_args(scene, key: str = "b0", dtype: str = "float64"):
    """The scene arrays the kernels read, in kernel argument order (materials, with
    ``setup(n)`` coefficients of specular function ``key`` per material, lights, ambient, eye),
    floats cast to ``dtype``; memoised on ``scene``."""
    f = DTYPES[dtype]
    setup = specular.FUNCTIONS[key].setup
    return _memo(scene, ("shading", key, dtype), lambda: (
        scene.mat_model, scene.mat_ka.astype(f), scene.mat_kd.astype(f), scene.mat_ks.astype(f),
        np.stack([setup(n) for n in scene.mat_n]).astype(f), scene.light_kind,
        scene.light_vec.astype(f), scene.light_rgb.astype(f), scene.ambient.astype(f),
        scene.eye.astype(f)))


@functools.lru_cache(maxsize=None)  # a method asks on every frame
def specular_loops(key: str = "b0", dtype: str = "float64"):
    """:mod:`renderer.shading.specular_loops` compiled for one ``B*`` function and dtype."""
    from shadebench.renderer.shading import specular_loops as template
    _check(key, dtype)
    fn = specular.FUNCTIONS[key].scalar.py_func.__name__
    src = specular_module(dtype).__name__ if dtype != "float64" else specular.__name__
    return instantiate(template, {"# codegen: function": f"from {src} import F, {fn} as fn"})


def evaluate_specular(key: str, x, n: float, dtype: str = "float64"):
    """``f(x)`` of function ``key`` with exponent ``n`` over an array ``x``."""
    f = DTYPES[dtype]
    xs = np.ascontiguousarray(x, dtype=f)
    out = np.empty_like(xs)
    specular_loops(key, dtype).apply(xs, specular.FUNCTIONS[key].setup(n).astype(f), out)
    return out


def trace_span(strategy: str, nl, nr, m: int, p: float = 0.0, dtype: str = "float64") -> np.ndarray:
    """The ``(m + 1, 3)`` normals a strategy produces along one span, in the float64 or the
    float32 build (for tests and the stability analysis; the kernels inline the same code)."""
    from shadebench.renderer.shading import normals
    f = DTYPES[dtype]
    nl = np.asarray(nl, f)
    nr = np.asarray(nr, f)
    buf = np.zeros((2 * m + 4, 3), f)
    out = np.zeros((m + 1, 3), f)
    normals_module(dtype)._trace(normals.STRATEGIES.index(strategy), nl, nr, int(m), f(p), buf, out)
    return out
