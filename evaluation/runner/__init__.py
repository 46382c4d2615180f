"""Render or draw methods on scenes and primitive sets, score them against the references,
time them: one entry point, :func:`score`, for every kind of method, and one record schema
(:mod:`evaluation.runner.records`).

- :mod:`evaluation.runner.frames`: ``frame`` methods on scene specs (the raster pass, the
  method's shading pass, Mitsuba's reference of the chosen kind);
- :mod:`evaluation.runner.primitive_scores`: ``primitive`` methods on 2-D primitive sets (their
  fragments against the exact coverage).
"""
from __future__ import annotations


def score(methods, specs, *, repeats: int | None = None, use_cache: bool = True, log=print,
          **options) -> list[dict]:
    """One record per applicable (method, scene or primitive set), in the schema of
    :mod:`evaluation.runner.records`.

    Parameters
    ----------
    methods : list of MethodInfo
        Registered methods (:func:`shadebench.renderer.registry.get_method`), of one kind or
        both; each kind is scored on the specs of its kind (scene specs for ``frame``
        methods, primitive sets for ``primitive`` methods).
    specs : list
        ``SceneSpec`` and/or ``PrimitiveSet`` objects.
    repeats : int, optional
        Timed repeats per pair (default: frames 9, quick 5; primitives 7, quick 3; 0: untimed).
    use_cache : bool
        Read unchanged pairs from the results cache.
    **options
        Passed to the runner of the kind: ``reference``, ``spp``, ``with_flip``,
        ``keep_images`` for frames; ``keep_fragments`` for primitives.
    """
    from shadebench.core.corpus import QUICK_RESOLUTION
    from shadebench.core.primitive_sets import PrimitiveSet
    from shadebench.renderer.registry import FRAME, PRIMITIVE
    frame_m = [m for m in methods if m.kind == FRAME]
    prim_m = [m for m in methods if m.kind == PRIMITIVE]
    frame_s = [s for s in specs if not isinstance(s, PrimitiveSet)]
    prim_s = [s for s in specs if isinstance(s, PrimitiveSet)]
    records = []
    if frame_m and frame_s:
        from shadebench.evaluation.runner.frames import default_repeats, score as score_frames
        quick = all(s.resolution[0] <= QUICK_RESOLUTION for s in frame_s)
        records += score_frames(frame_m, frame_s, repeats=default_repeats(quick) if repeats is None else repeats,
                                use_cache=use_cache, log=log,
                                **{k: v for k, v in options.items() if k != "keep_fragments"})
    if prim_m and prim_s:
        from shadebench.evaluation.runner.primitive_scores import default_primitive_repeats as prim_repeats, score_primitives
        quick = all(s.resolution[0] <= QUICK_RESOLUTION for s in prim_s)
        records += score_primitives(prim_m, prim_s, repeats=prim_repeats(quick) if repeats is None else repeats,
                                    use_cache=use_cache, log=log,
                                    keep_fragments=options.get("keep_fragments", False))
    return records


def failures(records) -> list[dict]:
    """The failed records (``status == "failed"``), each with its ``failure``."""
    from shadebench.evaluation.runner.records import is_failed
    return [r for r in records if is_failed(r)]
