"""The ``shadebench`` command line.

    shadebench report [--quick]                 regenerate reports/REPORT.md and index.html
    shadebench score METHOD [--scene S ...]     score one method on the corpus (--json)
    shadebench render METHOD SCENE -o F.exr     render one frame with the rasteriser
    shadebench reference SCENE -o F.exr         render (or fetch cached) Mitsuba reference
    shadebench list methods|scenes|claims|primitives   what is registered (--json)
    shadebench scene NAME --json                a scene's full spec (--export-mesh F.ply)
    shadebench claim ID                         measure one thesis claim (--json)
    shadebench animate METHOD SCENE --frames N  turntable / orbit sequence, temporal metrics
    shadebench bench frame [--scene S]          a frame: shadebench vs llvmpipe (--json)
    shadebench sweep METHOD... [--grid K=V,..]  a grid of (method, scene, params) on Dask

Progress goes to stderr; results to stdout. Errors name the problem and exit with 2; a
(method, scene) result that failed (the method raised, timed out, wrote NaN/inf or outside
its pixels, or nothing was comparable) is named on stderr and the exit status is 1.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

from shadebench.core.scenes import SceneError


class UsageError(Exception):
    """A malformed command line (bad option value); :func:`main` reports it and exits 2."""
    pass


def _log(msg: str) -> None:
    from shadebench.core.progress import write
    write(msg)  # to stderr, above a progress bar if one is drawn


def _parse_params(items) -> dict:
    params = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise UsageError(f"--param {item!r}: expected KEY=VALUE")
        low = value.lower()
        if low in ("true", "false"):
            params[key] = low == "true"
        else:
            try:
                params[key] = json.loads(value)
            except json.JSONDecodeError:
                params[key] = value
    return params


def _method(args):
    from shadebench.renderer.registry import FRAME, get_method
    m = get_method(args.method, FRAME)
    return m.with_params(**_parse_params(getattr(args, "param", None)))


def _specs(names, quick):
    from shadebench.core.corpus import get_scene, scene_names
    return [get_scene(n, quick) for n in (names or scene_names())]


def _jsonable(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    return obj


def _is_primitive(args) -> bool:
    from shadebench.core.primitive_sets import is_primitive_scene
    from shadebench.renderer.registry import PRIMITIVE, methods as registered_methods
    return args.method in registered_methods(PRIMITIVE) or any(is_primitive_scene(s) for s in args.scene or ())


def cmd_score(args):
    """``shadebench score``: score one method on scenes (all corpus scenes by default).

    A chapter-5 primitive method or set is scored against the exact coverage, any other
    method against the references; prints a table or JSON. Returns 1 if any result failed."""
    from shadebench.evaluation.runner import failures
    if _is_primitive(args):  # chapter 5: 2-D primitives against the exact coverage
        from shadebench.evaluation.runner.primitive_scores import score_command
        records = score_command(args.method, args.scene, args.quick, _parse_params(args.param),
                                args.repeats, not args.no_cache, log=_log)
        if args.json:
            print(json.dumps(_jsonable(records), indent=1))
        else:
            import pandas as pd
            print(pd.DataFrame(records)[["scene", "status", "rms_coverage_error", "max_abs_coverage_error",
                                         "intensity_error", "endpoint_error", "time_ms",
                                         "ns_per_pixel"]].to_string(index=False))
        failed = failures(records)
        for r in failed:
            _log(f"shadebench: warning: {r.get('method')} on {r.get('scene')}: failed: {r.get('failure')}")
        return EXIT_FAILED if failed else 0
    from shadebench.evaluation.runner import score
    records = score([_method(args)], _specs(args.scene, args.quick), repeats=args.repeats or None,
                    use_cache=not args.no_cache, with_flip=args.flip, log=_log,
                    reference=args.reference, spp=args.spp)
    if args.json:
        print(json.dumps(_jsonable(records), indent=1))
    else:
        cols = ["scene", "status", "nmse", "nmse_interior", "coverage_mismatch", "psnr", "ssim",
                "max_abs", "time_ms", "speedup", "speedup_low", "speedup_high", "timing_processes",
                "rounds", "timing_stopped"]
        import pandas as pd
        print(pd.DataFrame(records).reindex(columns=cols).to_string(index=False))
    return _report_failures(records)


# -- failures: a failed (method, scene) is named on stderr and the exit status is 1 --------
EXIT_FAILED = 1


def _report_failures(records) -> int:
    from shadebench.evaluation.runner import failures
    failed = failures(records)
    for r in failed:
        _log(f"shadebench: warning: {r['method']} on {r['scene']} failed: {r['failure']}")
    if failed:
        _log(f"shadebench: {len(failed)} of {len(records)} (method, scene) results failed"
             " (recorded with their reasons, NaN metrics; exit status 1)")
    return EXIT_FAILED if failed else 0


def cmd_render(args):
    """``shadebench render``: render one frame of SCENE with METHOD to an EXR (RGB, coverage
    as alpha); returns 1 if the method failed or wrote non-finite pixels."""
    from shadebench.core.image_io import write_exr
    from shadebench.evaluation.runner.frames import prepare, render
    from shadebench.renderer.threads import set_render_threads
    if args.threads < 1:
        raise UsageError(f"--threads {args.threads}: must be >= 1")
    method = _method(args)
    spec = _specs([args.scene], args.quick)[0]
    from shadebench.evaluation.runner.frames import render_checked
    prep = prepare(spec)
    set_render_threads(args.threads)  # the shading pass of phong / phong-b* (same image)
    try:
        img, failure = render_checked(method, prep)
    finally:
        set_render_threads(1)
    if img is None:
        _log(f"shadebench: warning: {method.label} on {spec.name} failed: {failure}")
        return EXIT_FAILED
    import numpy as np
    failure = failure or (None if np.isfinite(img).all() else
                          f"{int((~np.isfinite(img)).any(axis=-1).sum())} pixels are NaN or infinite")
    write_exr(args.output, img, (prep.raster.ids >= 0).astype(float),
              {"method": method.label, "scene": spec.name, "scene_hash": spec.hash})
    _log(f"wrote {args.output} ({spec.resolution[0]}x{spec.resolution[1]}, {method.label})")
    if failure:
        _log(f"shadebench: warning: {method.label} on {spec.name} failed: {failure}")
        return EXIT_FAILED
    return 0


def cmd_reference(args):
    """``shadebench reference``: render (or take from the cache) the reference image of a
    scene for ``--reference`` KIND and write it to an EXR; ``--json`` prints its record."""
    from shadebench.references.kinds import render_kind
    from shadebench.core.image_io import write_exr
    spec = _specs([args.scene], args.quick)[0]
    ref = render_kind(spec, args.reference, args.spp, log=_log, use_cache=not args.no_cache)
    write_exr(args.output, ref.rgb, ref.alpha, ref.meta)
    _log(f"wrote {args.output} ({'cached' if ref.cached else 'rendered'}, {ref.meta['variant']})")
    if args.json:
        print(json.dumps(_jsonable({k: v for k, v in ref.meta.items()}), indent=1, default=str))
    return 0


def cmd_list(args):
    """``shadebench list``: print the registered methods, scenes, claims, or primitive methods
    and sets, as a table or JSON."""
    from shadebench.core.corpus import CORPUS
    from shadebench.renderer.registry import methods
    from shadebench.evaluation.claims.claim_registry import claims
    if args.what == "methods":
        rows = [{k: v for k, v in m.as_record().items()} for m in methods().values()]
    elif args.what == "primitives":  # chapter-5 methods and the 2-D corpus
        from shadebench.core.primitive_sets import PRIMITIVE_CORPUS
        from shadebench.renderer.registry import PRIMITIVE, methods as registered_methods
        rows = [m.as_record() for m in registered_methods(PRIMITIVE).values()] + [
            {"set": s.name, "kind": s.kind, "hash": s.hash, "description": s.description,
             "resolution": list(s.resolution)} for s in PRIMITIVE_CORPUS.values()]
    elif args.what == "scenes":
        rows = [{"name": s.name, "hash": s.hash, "description": s.description,
                 "resolution": list(s.resolution)} for s in CORPUS.values()]
    else:
        rows = [c.as_record() for c in claims().values()]
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        for r in rows:
            name = r.get("name", r.get("id", r.get("set")))
            extra = r.get("description", "")
            ids = r.get("thesis_ids")
            print(f"{name:<14} {('[' + ', '.join(ids) + '] ') if ids else ''}{extra}")
    return 0


def cmd_scene(args):
    """``shadebench scene``: print a scene's full spec (hash, triangle counts, units), and with
    ``--export-mesh`` write its world-space mesh (all objects concatenated) as PLY."""
    from shadebench.core.geometry import export_ply, scene_meshes
    spec = _specs([args.name], args.quick)[0]
    meshes = scene_meshes(spec)
    if args.export_mesh:
        if len(meshes) == 1:
            export_ply(meshes[0], args.export_mesh)
        else:  # several objects: one file, all meshes concatenated
            import numpy as np
            from shadebench.core.geometry import Mesh
            offs = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
            export_ply(Mesh(np.concatenate([m.vertices for m in meshes]),
                            np.concatenate([m.faces + o for m, o in zip(meshes, offs)]),
                            np.concatenate([m.normals for m in meshes])), args.export_mesh)
        _log(f"wrote {args.export_mesh}")
    data = {**spec.to_dict(), "hash": spec.hash,
            "triangles": [m.triangle_count for m in meshes],
            "units": {"camera": "world units, fov_x in degrees",
                      "lights": "point: position, intensity (inverse-square); "
                                "directional: direction of travel, irradiance"}}
    if args.json:
        print(json.dumps(data, indent=1))
    else:
        print(f"{spec.name}: {spec.description}\n  hash {spec.hash}, {sum(data['triangles'])}"
              f" triangles, {spec.resolution[0]}x{spec.resolution[1]}")
        print(f"  camera {spec.camera}")
        for lt in spec.lights:
            print(f"  light {lt}")
        for ob in spec.objects:
            print(f"  object {ob.geometry} {ob.material}")
    return 0


def cmd_claim(args):
    """``shadebench claim``: measure one thesis claim by ID (now, or from the claim cache with
    ``--cached``) and print its measured value, definition and verdict."""
    from shadebench.evaluation import stored as claim_cache
    from shadebench.evaluation.claims.claim_registry import get_claim
    from shadebench.core.progress import stage
    claim = get_claim(args.id)
    # "now": its benchmarks too, not the analysis cache; for this command only
    with claim_cache.disabled_unless(args.cached), stage(f"claim {claim.id}"):
        res = claim_cache.measure(claim, quick=args.quick, log=_log, use_cache=args.cached)
    rec = res.of(claim).to_dict()
    if args.json:
        print(json.dumps(_jsonable(rec), indent=1, ensure_ascii=False))
    else:
        print(f"{claim.id}: {res.summary or res.verdict}\n  description: {claim.description}\n"
              f"  thesis:     {claim.thesis}\n"
              f"  measured:   {res.measured} {res.unit} (spread {res.spread})\n"
              f"  definition: {res.definition}\n  verdict:    {res.verdict}")
        if res.parts:
            print("  parts:      " + "; ".join(f"{k} {v}" for k, v in res.parts.items()))
        if res.detail:
            print(f"  detail:     {res.detail}")
        for line in res.context:
            print(f"  context:    {line}")
    return 0


def cmd_animate(args):
    """``shadebench animate``: render METHOD on a turntable or orbit sequence of SCENE, write
    the frames, animation and metrics, print the summary; returns 1 if any frame failed."""
    from pathlib import Path

    from shadebench.evaluation.animate import animate, summary_json, write_sequence
    method = _method(args)
    spec = _specs([args.scene], args.quick)[0]
    result = animate(method, spec, args.frames, args.mode, args.reference, log=_log)
    out = Path(args.out or f"animate-{method.name}-{spec.name}-{args.mode}")
    paths = write_sequence(result, out)
    _log(f"wrote {len(paths['frames'])} frames, {paths['animation']} and {paths['metrics']}")
    if args.json:
        print(summary_json(result))
    else:
        for k, v in result["summary"].items():
            print(f"{k:>20}: {v}")
    if result["summary"].get("failed_frames"):
        _log(f"shadebench: warning: {result['summary']['failed_frames']} of {args.frames} frames"
             " failed (NaN in the metrics; see metrics.json)")
        return EXIT_FAILED
    return 0


def cmd_bench(args):
    """``shadebench bench frame``: time a whole frame of shadebench against llvmpipe with the
    chosen GLSL specular functions (the measurement engine, ``--processes`` fresh timing
    processes; the engine sets the rounds), and print ms per frame, ratios with intervals and
    NMSE."""
    from shadebench.evaluation.benchmarks.frame import frame_benchmark
    from shadebench.renderer.glsl import GLSL_SPECULAR, GLUnavailable
    specs = list(GLSL_SPECULAR) if args.glsl == "all" else [s for s in args.glsl.split(",") if s]
    unknown = [s for s in specs if s not in GLSL_SPECULAR]
    if unknown or not specs:
        raise UsageError(f"--glsl {args.glsl!r}: unknown specular function(s) {unknown};"
                         f" known: {', '.join(GLSL_SPECULAR)} or 'all'")
    if args.threads < 1:
        raise UsageError(f"--threads {args.threads}: must be >= 1")
    if args.processes < 1:
        raise UsageError(f"--processes {args.processes}: must be >= 1")
    if args.processes == 1:
        _log("shadebench: --processes 1: one timing process, so no interval (it is over processes)")
    try:
        res = frame_benchmark(args.scene, threads=args.threads, processes=args.processes,
                              quick=args.quick, gl_specs=tuple(specs), log=_log)
    except GLUnavailable as e:
        raise UsageError(f"the llvmpipe venue is unavailable: {e}") from None
    if args.json:
        print(json.dumps(_jsonable(res), indent=1))
        return 0
    print(f"{res['scene']} {res['resolution'][0]}x{res['resolution'][1]}, {res['triangles']}"
          f" triangles, {res['threads']} thread(s), jobs of {res['block'] - res['discard']} frames"
          f" after {res['discard']} untimed on {res['host']} ({res['gl_renderer']})")
    print(f"  timing: {res['timing']}")
    for r in res["rows"]:
        print(f"  {r['label']:<36} {r['median_ms']:8.3f} ms (95 % {r['low_ms']:.3f}-{r['high_ms']:.3f});"
              f" first call {r['first_call_ms']:.0f} ms  nmse {r['nmse']:.3e}  mismatch {r['coverage_mismatch']}")
    for sb, vs in res["ratios"].items():
        for g, x in vs.items():
            print(f"  {sb} / {g}: {x['ratio']:.3f} (95 % {x['low']:.3f}-{x['high']:.3f})")
    h = res["headline"]
    print(f"  headline: {h['shadebench']} / {h['vs']} = {h['ratio']:.3f} (95 % {h['low']:.3f}-{h['high']:.3f});"
          " ratio = time(shadebench) / time(llvmpipe), < 1: shadebench faster")
    return 0


def _list_values(items, what, cast=json.loads) -> dict:
    out = {}
    for item in items or []:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise UsageError(f"{what} {item!r}: expected KEY=V1,V2,...")
        vals = []
        for v in values.split(","):
            low = v.lower()
            if low in ("true", "false"):
                vals.append(low == "true")
                continue
            try:
                vals.append(cast(v))
            except ValueError:
                vals.append(v)
        out[key] = vals
    return out


def _numbers(text, what, cast):
    if not text:
        return None
    try:
        vals = [cast(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"{what} {text!r}: expected comma-separated numbers") from None
    if any(v <= 0 for v in vals):
        raise UsageError(f"{what} {text!r}: values must be positive")
    return vals


def cmd_sweep(args):
    """``shadebench sweep``: run a grid of (methods, scenes, exponents, resolutions, parameters)
    on Dask and print the records and the speed-ups against the first METHOD."""
    from shadebench.evaluation.runner.frames import default_repeats
    from shadebench.evaluation.sweep import grid, run_sweep, speedups
    tasks = grid(args.methods, _specs(args.scene, args.quick),
                 _list_values(args.param, "--param"),
                 _numbers(args.exponent, "--exponent", float),
                 _numbers(args.resolution, "--resolution", int),
                 repeats=args.repeats or default_repeats(args.quick))
    try:
        records = run_sweep(tasks, scheduler=args.scheduler, workers=args.workers, log=_log)
    except RuntimeError as e:
        raise UsageError(str(e)) from None
    ups = speedups(records, args.methods[0])
    if args.json:
        print(json.dumps(_jsonable({"records": records, "speedups": ups,
                                    "speedups_against": args.methods[0]}), indent=1))
        return _report_failures(records)
    import pandas as pd
    cols = ["task", "method", "nmse", "coverage_mismatch", "time_ms", "time_ms_low", "time_ms_high", "host", "cached"]
    print(pd.DataFrame(records)[cols].to_string(index=False))
    if ups:
        print(f"\nspeed-up against {args.methods[0]} (same host, run and task only):")
        print(pd.DataFrame(ups).to_string(index=False))
    return _report_failures(records)


def _repeats(text: str) -> int:
    """``--repeats``: a whole number, at least 1 (part of the records' cache key; the
    measurement engine decides the timed rounds)."""
    import argparse
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--repeats: {text!r} is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--repeats: {n}; give 1 or more")
    return n


def cmd_report(args):
    """``shadebench report``: rebuild the report, log wall time and peak memory; returns 1
    if any (method, scene) result in ``results.csv`` failed."""
    import time
    from shadebench.reporting.build import build_report
    t0 = time.perf_counter()
    out = build_report(quick=args.quick, out_dir=args.out, repeats=args.repeats,
                       use_cache=not args.no_cache, log=_log, only_methods=args.method,
                       extra_methods=args.add_method, only_scenes=args.scene, chapters=not args.no_chapters,
                       reference=args.reference, profile=args.profile)
    from shadebench.core.memory import peak_memory_text
    _log(f"[report] wall time {time.perf_counter() - t0:.1f} s, peak memory {peak_memory_text()}")
    import pandas as pd
    results = pd.read_csv(out / "results.csv")
    return _report_failures(results.to_dict("records") if "status" in results else [])


def _reference_option(sp, spp: bool = True):
    """``--reference KIND`` (and ``--spp``): references/kinds.py; checked there, so an
    unknown kind is a clear error naming scene and kind (exit 2)."""
    sp.add_argument("--reference", default="local", metavar="KIND",
                    help="reference kind: local (default: same model on the same mesh),"
                    " surface (the smooth object), gi (path traced: shadows, interreflection),"
                    " aa (k x k sub-pixel grid)")
    if spp:
        sp.add_argument("--spp", type=int, default=None, help="reference samples per pixel"
                        " (default per kind: local/surface 1, aa 256 = 16x16, gi 64 per each"
                        " of two renders); a square except for gi")


def build_parser() -> argparse.ArgumentParser:
    """The ``argparse`` parser of all subcommands, each with ``func`` set to its ``cmd_*``."""
    p = argparse.ArgumentParser(prog="shadebench", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="Run 'shadebench COMMAND --help' for each command.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def common(sp, quick=True):
        if quick:
            sp.add_argument("--quick", action="store_true",
                            help="use the quick 128x128 resolution instead of 512x512")

    sp = sub.add_parser("report", help="regenerate the comparison report",
                        description="Render references (cached) and every registered method on"
                        " every scene; write REPORT.md and index.html with images.")
    common(sp)
    sp.add_argument("--out", default=None, help="output directory (default: ./reports under the"
                    " current directory, ./reports/quick with --quick)")
    sp.add_argument("--repeats", type=_repeats, default=None, help="the records' repeats, part of"
                    " their cache key (default 9, --quick 5); the engine decides the rounds")
    sp.add_argument("--no-cache", action="store_true", help="ignore cached results")
    sp.add_argument("--profile", metavar="FILE", default=None,
                    help="also write the run's stage table (wall time, CPU-seconds) as JSON to FILE")
    sp.add_argument("--method", action="append", help="only this method (repeatable; a name,"
                    " module:function or file.py:function)")
    sp.add_argument("--add-method", action="append", metavar="METHOD", help="this method too, beside"
                    " every registered one (or the --method ones): e.g. one just scored with"
                    " 'shadebench score', whose records the report then reads (repeatable)")
    sp.add_argument("--scene", action="append", help="only this scene (repeatable)")
    sp.add_argument("--no-chapters", action="store_true", help="skip the claims and the"
                    " chapter sections (tables and reliability only; for quick checks)")
    _reference_option(sp, spp=False)
    sp.set_defaults(func=cmd_report)

    sp = sub.add_parser("score", help="score one method on the corpus",
                        description="Score METHOD (a registered name or module:function) on"
                        " the corpus scenes against the Mitsuba references.")
    sp.add_argument("method")
    sp.add_argument("--scene", action="append", help="scene name or .json spec (repeatable;"
                    " default: the whole corpus)")
    sp.add_argument("--param", action="append", metavar="KEY=VALUE", help="method parameter")
    sp.add_argument("--json", action="store_true", help="print the records as JSON")
    sp.add_argument("--repeats", type=_repeats, default=None,
                    help="part of the results cache key (default 9, --quick 5); the engine"
                    " decides the rounds")
    sp.add_argument("--flip", action="store_true", help="also compute mean FLIP")
    sp.add_argument("--no-cache", action="store_true", help="ignore cached results")
    _reference_option(sp)
    common(sp)
    sp.set_defaults(func=cmd_score)

    sp = sub.add_parser("render", help="render one frame with the rasteriser")
    sp.add_argument("method")
    sp.add_argument("scene")
    sp.add_argument("-o", "--output", required=True, help="output .exr (RGB + coverage alpha)")
    sp.add_argument("--param", action="append", metavar="KEY=VALUE", help="method parameter")
    sp.add_argument("--threads", type=int, default=1, help="shading threads (phong, phong-b*;"
                    " the same image; default 1)")
    common(sp)
    sp.set_defaults(func=cmd_render)

    sp = sub.add_parser("reference", help="render a Mitsuba 3 reference image")
    sp.add_argument("scene")
    sp.add_argument("-o", "--output", required=True, help="output .exr (RGB + alpha)")
    sp.add_argument("--no-cache", action="store_true", help="render even if cached")
    sp.add_argument("--json", action="store_true", help="print the reference's record (render"
                    " time, threads, gi noise) as JSON")
    _reference_option(sp)
    common(sp)
    sp.set_defaults(func=cmd_reference)

    sp = sub.add_parser("animate", help="a method on a turntable or camera-orbit sequence",
                        description="Render METHOD on N frames of SCENE (turntable: the objects"
                        " turn about the vertical axis; orbit: the camera does), each frame with"
                        " its own reference; per-frame NMSE, temporal flicker, SA decision flips,"
                        " frames per second; writes frame PNGs (method | reference | error x10),"
                        " an animated PNG and metrics.json.")
    sp.add_argument("method")
    sp.add_argument("scene")
    sp.add_argument("--frames", type=int, default=24, help="frames in one revolution (default 24)")
    sp.add_argument("--mode", default="turntable", help="turntable (default) or orbit")
    sp.add_argument("--out", default=None, help="output directory (default"
                    " ./animate-METHOD-SCENE-MODE)")
    sp.add_argument("--param", action="append", metavar="KEY=VALUE", help="method parameter")
    sp.add_argument("--json", action="store_true", help="print the summary and temporal metrics")
    _reference_option(sp, spp=False)
    common(sp)
    sp.set_defaults(func=cmd_animate)

    sp = sub.add_parser("list", help="list registered methods, scenes or claims")
    sp.add_argument("what", choices=["methods", "scenes", "claims", "primitives"])
    sp.add_argument("--json", action="store_true")
    sp.set_defaults(func=cmd_list)

    sp = sub.add_parser("scene", help="show a scene's full spec")
    sp.add_argument("name", help="corpus scene name or .json spec file")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--export-mesh", metavar="FILE.ply", help="write the world-space mesh")
    common(sp)
    sp.set_defaults(func=cmd_scene)

    sp = sub.add_parser("bench", help="benchmarks: a whole frame against Mesa's llvmpipe",
                        description="bench frame: the raster + shading pass of phong (float64"
                        " and float32) and the same scene through llvmpipe (GLSL shaders,"
                        " moderngl EGL), each venue a job of frames timed by the measurement"
                        " engine: fresh timing processes, a new random order every round, until"
                        " every ratio is known to +-3 % or the budget is spent; ms per frame and"
                        " ratios with 95 % intervals over the processes; every image scored"
                        " against the Mitsuba reference.")
    sp.add_argument("what", choices=["frame"])
    sp.add_argument("--scene", default="sphere-med", help="scene name or .json (default sphere-med)")
    sp.add_argument("--threads", type=int, default=1, help="threads for both renderers (default 1)")
    sp.add_argument("--repeats", type=_repeats, default=15, help="kept for compatibility; the"
                    " engine decides the rounds")
    sp.add_argument("--processes", type=int, default=5, help="fresh timing processes the engine"
                    " times every venue in, one at a time (default 5; 1: one process, so no"
                    " interval: it is over the processes)")
    sp.add_argument("--glsl", default="b0", help="GLSL specular functions, comma-separated"
                    " (b0 = pow, b1 ... b8k3) or 'all' (default b0)")
    sp.add_argument("--json", action="store_true")
    common(sp)
    sp.set_defaults(func=cmd_bench)

    sp = sub.add_parser("sweep", help="evaluate a grid of methods x scenes x parameters on Dask",
                        description="Every grid point (scene, exponent, resolution, method"
                        " parameters) is one task, all METHODs (with phong) timed in one run of the"
                        " measurement engine on one worker;"
                        " records go to the results cache, each naming the host that timed it;"
                        " speed-ups only within one host, run and task.")
    sp.add_argument("methods", nargs="+", metavar="METHOD")
    sp.add_argument("--scene", action="append", help="scene name or .json (repeatable; default: the corpus)")
    sp.add_argument("--param", action="append", metavar="KEY=V1,V2", help="method parameter values (grid)")
    sp.add_argument("--exponent", metavar="N1,N2", help="replace every material's exponent n (grid)")
    sp.add_argument("--resolution", metavar="R1,R2", help="square resolutions (grid)")
    sp.add_argument("--repeats", type=_repeats, default=None, help="part of the results cache key"
                    " (default 9, --quick 5); the engine decides the rounds")
    sp.add_argument("--scheduler", metavar="ADDRESS", help="dask scheduler (default: a LocalCluster)")
    sp.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    sp.add_argument("--json", action="store_true")
    common(sp)
    sp.set_defaults(func=cmd_sweep)

    sp = sub.add_parser("claim", help="measure one thesis claim")
    sp.add_argument("id")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--cached", action="store_true", help="take the result from the claim cache"
                    " when the same code, libraries and machine measured it before (the report"
                    " does); default: measure now")
    common(sp)
    sp.set_defaults(func=cmd_claim)
    return p


# commands that run methods: a method that hangs or crashes the process is recorded as
# failed and the command resumes (shadebench.evaluation.watchdog)
SUPERVISED_COMMANDS = ("score", "report")


def main(argv=None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``) and return the exit status.

    ``score`` and ``report`` from the real command line run under the watchdog in a child
    process; known errors print ``shadebench: error: ...`` and return 2, Ctrl-C returns 130."""
    args = build_parser().parse_args(argv)
    from shadebench.renderer.registry import RegistryError
    if args.command in SUPERVISED_COMMANDS and argv is None:
        from shadebench.evaluation import watchdog
        if not watchdog.supervised():  # run the work in a child that may hang or crash
            return watchdog.supervise(sys.argv[1:])
    try:
        return args.func(args)
    except (SceneError, RegistryError, UsageError, ValueError, OSError) as e:
        print(f"shadebench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("shadebench: interrupted (completed results are cached; run again to resume)",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
