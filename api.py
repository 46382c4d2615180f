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

__all__ = ["score", "claim", "methods", "scenes", "render"]


def _specs(method, scenes, quick: bool):
    from shadebench.core.corpus import get_scene, scene_names
    from shadebench.core.primitives import get_primitive_set, primitive_set_names
    from shadebench.renderer.registry import PRIMITIVE
    if method.kind == PRIMITIVE:
        names = scenes or [n for n in primitive_set_names()
                           if method.applicable(get_primitive_set(n, quick)) is None]
        return [get_primitive_set(n, quick) for n in names]
    return [get_scene(n, quick) for n in (scenes or scene_names())]


def score(method: str, scenes=None, reference: str = "local", *, quick: bool = False,
          repeats: int | None = None, params: dict | None = None, use_cache: bool = True,
          log=None) -> pd.DataFrame:
    """Score one method on scenes against a reference, as ``shadebench score --json``.

    Parameters
    ----------
    method : str
        A registered method, ``module:function`` or ``path/file.py:function``.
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
        One row per (method, scene) in the record schema of
        :mod:`shadebench.evaluation.runner.records` (``status``, ``failure``, ``nmse``,
        ``time_ms``, ``time_ms_low``, ``time_ms_high``, ...). Skipped pairs (a scene without what the
        method needs) have no row.

    Examples
    --------
    >>> import shadebench
    >>> df = shadebench.score("phong", scenes=["sphere-low"], quick=True, repeats=1)
    >>> df.loc[0, ["scene", "method", "status"]].tolist()
    ['sphere-low', 'phong', 'ok']
    >>> bool(df.loc[0, "nmse"] < 1e-9)
    True
    """
    from shadebench.evaluation.runner import score as run
    from shadebench.renderer.registry import PRIMITIVE, get_method
    m = get_method(method)
    if params:
        m = m.with_params(**params)
    opts = {} if m.kind == PRIMITIVE else {"reference": reference}
    records = run([m], _specs(m, list(scenes) if scenes else None, quick), repeats=repeats,
                  use_cache=use_cache, log=log or (lambda *a: None), **opts)
    return pd.DataFrame(records)


def claim(claim_id: str, *, quick: bool = False, cached: bool = False) -> dict:
    """Measure one thesis claim, as ``shadebench claim ID --json``.

    Parameters
    ----------
    claim_id : str
        A registered claim (``shadebench list claims``), e.g. ``"C-B7d"``.
    quick : bool
        Measure it on the quick (128x128) corpus.
    cached : bool
        Take it from the claim cache when the same code, libraries and machine measured it.

    Returns
    -------
    dict
        ``id``, ``thesis``, ``summary`` (its one line), ``headline`` with unit and spread,
        ``thesis_figure``, ``measured``, ``spread``, ``unit``, ``definition``, ``verdict``
        (``holds`` / ``depends`` / ``undecided`` / ``short`` / ``fails``), ``detail``,
        ``provenance``, ``parts`` (each deciding part's verdict), ``rules`` (the claim's declared
        reading: venue, unit, baseline, in-scope scenes, T per part), ``context`` (figures that
        never decide), ``by_construction``.

    Examples
    --------
    >>> import shadebench
    >>> r = shadebench.claim("C-P1", quick=True)
    >>> r["verdict"] in ("holds", "depends", "undecided", "short", "fails")
    True
    """
    from shadebench.evaluation import stored
    from shadebench.evaluation.claims.registry import get_claim
    info = get_claim(claim_id)
    before = stored.disabled()
    stored.disable(not cached)
    try:
        res = stored.measure(info, quick=quick, log=lambda *a: None, use_cache=cached)
    finally:
        stored.disable(before)
    return claim_record(info, res)


def claim_record(info, res) -> dict:
    """The JSON form of a claim's result (``claim --json`` and :func:`claim`)."""
    return {"id": info.id, "thesis": info.thesis, "summary": res.summary,
            "headline": res.headline, "headline_unit": res.headline_unit,
            "headline_spread": res.headline_spread, "thesis_figure": res.thesis_figure,
            "measured": res.measured, "spread": res.spread, "unit": res.unit,
            "definition": res.definition, "verdict": res.verdict, "detail": res.detail,
            "provenance": res.provenance, "headline_interval": res.headline_interval,
            "by_construction": res.by_construction, "parts": dict(res.parts), "rules": list(res.rules),
            "context": list(res.context)}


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
        from shadebench.core.primitives import get_primitive_set, primitive_set_names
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
