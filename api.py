"""The public Python API, for notebooks and scripts: what the commands do, as DataFrames and
arrays. ``import shadebench`` exposes these functions (:func:`score`, :func:`claim`,
:func:`methods`, :func:`scenes`, :func:`render`) and :mod:`shadebench.conformance`.

Every function takes the names the commands take: a registered method (``phong``), or
``module:function`` / ``path/file.py:function`` naming an unregistered shade function; a
corpus scene (``sphere-low``), a primitive set (``lines-star``) or a scene ``.json`` file.
Bad input raises :class:`shadebench.core.scenes.SceneError` or
:class:`shadebench.renderer.registry.RegistryError` (the commands' exit status 2).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from shadebench.renderer.registry import register_method  # noqa: F401 - shadebench.register_method

__all__ = ["score", "claim", "methods", "scenes", "render", "register_method"]


def _specs(method, scenes, quick: bool):
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
    from shadebench.renderer.registry import PRIMITIVE
    if method.kind == PRIMITIVE:
        names = scenes or [n for n in primitive_set_names()
                           if method.applicable(get_primitive_set(n, quick)) is None]
        return [get_primitive_set(n, quick) for n in names]
    return [get_scene(n, quick) for n in (scenes or scene_names())]


def _method(method):
    """A :class:`~shadebench.renderer.registry.MethodInfo` from a name (``phong``,
    ``module:function``, ``path/file.py:function``), a MethodInfo, or a shade function (one
    defined in a notebook cell too: it is named by its ``__name__`` and reaches the timing
    processes by value)."""
    from shadebench.renderer.registry import MethodInfo, external_method, get_method
    if isinstance(method, MethodInfo):
        return method
    if isinstance(method, str):
        return get_method(method)
    if callable(method):
        return external_method(method)
    raise TypeError(f"method: a name, a MethodInfo or a shade function, got {type(method).__name__}")


def score(method, scenes=None, reference: str = "local", *, quick: bool = False,
          repeats: int | None = None, params: dict | None = None, use_cache: bool = True,
          log=None) -> pd.DataFrame:
    """Score one method on scenes against a reference, as ``shadebench score --json``.

    Parameters
    ----------
    method : str, MethodInfo or callable
        A registered method, ``module:function`` or ``path/file.py:function``, or the shade
        function itself (``shade(scene, raster, out, **params)``, e.g. defined in a notebook).
    scenes : list of str, optional
        Scene names or ``.json`` paths (default: every corpus scene; for a ``primitive``
        method every primitive set it can draw).
    reference : str
        The reference kind: ``local``, ``surface``, ``gi`` or ``aa`` (frame methods).
    quick : bool
        128x128 instead of 512x512.
    repeats : int, optional
        The records' repeats, part of their cache key (default: the runner's; 0: untimed;
        the measurement engine decides the timed rounds).
    params : dict, optional
        The method's parameters (``--param K=V``).
    use_cache : bool
        Reuse unchanged records from the results cache.
    log : callable, optional
        Progress lines (default: silent).

    Returns
    -------
    pandas.DataFrame
        One row per (method, scene), indexed by ``(method, scene)``, in the record schema of
        :mod:`shadebench.evaluation.runner.records`: ``status`` (``ok`` / ``failed``),
        ``failure`` (why, or None), ``nmse``, ``nmse_interior``, ``nmse_silhouette``,
        ``coverage_mismatch``, ``psnr``, ``ssim``, ``max_abs``, ``time_ms`` with
        ``time_ms_low`` / ``time_ms_high`` (the shading pass, ms, 95 % interval),
        ``speedup`` with ``speedup_low`` / ``speedup_high`` (against ``baseline``, from the
        pair's own timing run ``timing_run``), ``timing_processes``, ``rounds``,
        ``timing_stopped``, ``reference_kind``, ``cached``; primitive methods add
        ``rms_coverage_error``, ``max_abs_coverage_error``, ``ns_per_pixel``, ... Skipped
        pairs (a scene without what the method needs) have no row.

    Notes
    -----
    Cost: the references it needs are rendered once (Mitsuba; seconds per scene, cached);
    each fresh (method, scene) pair is rendered, scored and timed against ``phong`` by the
    measurement engine in its timing processes, started on first use (a table's figure to
    about ±5 %, within each scene's timing budget, which ``score`` prints before it starts); a
    cached pair costs a file read. Cache writes, under ``$SHADEBENCH_CACHE`` (default ``~/.cache/shadebench``):
    ``references/`` (EXR and JSON), ``results/`` (one JSON record and one EXR frame per pair);
    Numba's compiled kernels go to ``$NUMBA_CACHE_DIR``.

    Examples
    --------
    >>> import shadebench
    >>> df = shadebench.score("phong", scenes=["sphere-low"], quick=True, repeats=1)
    >>> df.loc[("phong", "sphere-low"), "status"]
    'ok'
    >>> bool(df.loc[("phong", "sphere-low"), "nmse"] < 1e-9)
    True
    """
    from shadebench.evaluation.runner import score as run
    from shadebench.renderer.registry import PRIMITIVE
    m = _method(method)
    if params:
        m = m.with_params(**params)
    opts = {} if m.kind == PRIMITIVE else {"reference": reference}
    records = run([m], _specs(m, list(scenes) if scenes else None, quick), repeats=repeats,
                  use_cache=use_cache, log=log or (lambda *a: None), **opts)
    return pd.DataFrame(records).set_index(["method", "scene"])


def claim(claim_id: str, *, quick: bool = False, cached: bool = False):
    """Measure one thesis claim, as ``shadebench claim ID --json``.

    Parameters
    ----------
    claim_id : str
        A registered claim (``shadebench list claims``), e.g. ``"C-B7d"``.
    quick : bool
        Measure it on the quick (128x128) corpus.
    cached : bool
        Take it from the claim cache when the same code, libraries and machine measured it;
        otherwise it and the benchmarks it reads are measured now.

    Returns
    -------
    ClaimResult
        :class:`shadebench.evaluation.claims.claim_registry.ClaimResult`: ``verdict`` (``holds`` /
        ``depends`` / ``undecided`` / ``short`` / ``fails``), ``summary`` (its one line),
        ``headline`` with ``headline_interval``, ``measured``, ``definition``, ``parts``,
        ``rules``, ``context``, ...; ``.to_dict()`` is the JSON form ``claim --json`` prints.

    Notes
    -----
    Cost: from seconds (an arithmetic claim) to minutes (a claim that renders, scores and
    times its scenes); it writes its result to the claim cache (``$SHADEBENCH_CACHE/claims``)
    and the records it scores to ``results/``, as the report does.

    Examples
    --------
    >>> import shadebench
    >>> r = shadebench.claim("C-P1", quick=True)
    >>> r.verdict in ("holds", "depends", "undecided", "short", "fails")
    True
    >>> r.to_dict()["id"]
    'C-P1'
    """
    from shadebench.evaluation import stored
    from shadebench.evaluation.claims.claim_registry import get_claim
    info = get_claim(claim_id)
    with stored.disabled_unless(cached):
        res = stored.measure(info, quick=quick, log=lambda *a: None, use_cache=cached)
    return res.of(info)


def methods(kind: str | None = None) -> pd.DataFrame:
    """The registered methods, as ``shadebench list methods --json`` (and ``primitives``).

    Parameters
    ----------
    kind : {None, "frame", "primitive"}
        Only methods of that kind (default: all).

    Returns
    -------
    pandas.DataFrame
        Indexed by name: ``kind``, ``thesis_ids``, ``family``, ``chapter``,
        ``description``, ``nmse_bound``, ``params``, ``needs``.

    Examples
    --------
    >>> import shadebench
    >>> m = shadebench.methods()
    >>> m.loc["phong-b7", "kind"], int(m.loc["phong-b7", "chapter"])
    ('frame', 2)
    >>> m.loc["l2-counter", "kind"]
    'primitive'
    """
    from shadebench.renderer.registry import methods as registered
    rows = [m.as_record() for m in registered(kind).values()]
    return pd.DataFrame(rows).set_index("name")


def scenes(primitives: bool = False, quick: bool = False) -> pd.DataFrame:
    """The scene corpus (``primitives=True``: the 2-D primitive sets of chapter 5).

    Returns
    -------
    pandas.DataFrame
        Indexed by name: ``description``, ``hash``, ``resolution``, ``provides``.

    Examples
    --------
    >>> import shadebench
    >>> "sphere-low" in shadebench.scenes().index
    True
    >>> shadebench.scenes(primitives=True).loc["lines-star", "kind"]
    'line'
    """
    if primitives:
        from shadebench.core.primitive_sets import get_primitive_set, primitive_set_names
        specs = [get_primitive_set(n, quick) for n in primitive_set_names()]
        rows = [{"name": s.name, "kind": s.kind, "description": s.description, "hash": s.hash,
                 "resolution": tuple(s.resolution), "provides": tuple(s.provides)} for s in specs]
    else:
        from shadebench.core.corpus import get_scene, scene_names
        specs = [get_scene(n, quick) for n in scene_names()]
        rows = [{"name": s.name, "description": s.description, "hash": s.hash,
                 "resolution": tuple(s.resolution), "provides": tuple(s.provides)} for s in specs]
    return pd.DataFrame(rows).set_index("name")


def render(method: str, scene: str, *, quick: bool = False, params: dict | None = None) -> np.ndarray:
    """One rasterised frame of a ``frame`` method, as ``shadebench render`` (without the file).

    Returns
    -------
    numpy.ndarray
        ``(H, W, 3)`` float64 linear RGB radiance; pixels no triangle covers are 0.

    Raises
    ------
    RuntimeError
        When the method fails (raises, writes NaN or outside its triangles' coverage): the
        reason, never a partial image.

    Examples
    --------
    >>> import shadebench
    >>> img = shadebench.render("phong", "sphere-low", quick=True)
    >>> img.shape, bool(img.max() > 0)
    ((128, 128, 3), True)
    """
    from shadebench.core.corpus import get_scene
    from shadebench.evaluation.runner.frames import prepare, render_checked
    from shadebench.renderer.registry import FRAME, get_method
    m = get_method(method, FRAME)
    if params:
        m = m.with_params(**params)
    prep = prepare(get_scene(scene, quick))
    img, failure = render_checked(m, prep)
    if img is None or failure:
        raise RuntimeError(f"{m.label} on {scene}: {failure}")
    return img
