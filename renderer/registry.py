"""The method registry, one for every kind of method: the report, the CLI and the
conformance suite iterate it.

A method is registered with its name, kind, thesis IDs, family, description, declared bound,
parameters, what a scene must provide (``needs``) and the chapter of the report it belongs
to. Each kind has its own call signature (:data:`KINDS`; the protocols of
:mod:`renderer.contracts`):

- ``frame`` (chapters 2-4): ``shade(scene, raster, out, **params)`` writes RGB radiance into
  ``out[y, x]`` for every pixel whose visible triangle (``raster.ids``) it shades; ``scene``
  is a :class:`~shadebench.renderer.scene_arrays.SceneArrays`, ``raster`` a
  :class:`~shadebench.renderer.raster.spans.Raster`;
- ``primitive`` (chapter 5): ``draw(prims, **params) -> Fragments`` returns the pixels of
  every primitive of a built :class:`~shadebench.core.primitive_sets.Primitives` set
  (``pid, x, y, v``); its ``needs`` name the set's kind (``line``, ``circle``, ``conic``,
  ``curve``, ``triangles``), and ``kernel`` (optional) gives the compiled kernel the speed
  tables time: ``kernel(data, width, **params) -> (compiled function, its arguments,
  fragment capacity)`` (``data``: the set's lines or circles; called as
  :func:`shadebench.renderer.primitives.fragments.run_kernel` calls it), under the labels of
  ``speed_labels`` (label -> parameters).

Methods come from three places: the modules of :mod:`shadebench.renderer.methods` (imported
on first use), the entry-point group ``shadebench.methods`` of any installed distribution
(the entry point names a module, which registers its methods when imported, or a
``module:function`` shade function, registered under the entry point's name, or a
``module:NAME`` whose value is the path of a GLSL method file, e.g. one in the package's data,
registered under the entry point's name), and a
``module:function`` or ``path/to/file.py:function`` given on the command line, or a GLSL
method file (``my_spec.glsl``, ``lobe.brdf``: :mod:`renderer.glsl_method`).
"""
from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.metadata
import importlib.util
import inspect
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from shadebench.core.modules import import_submodules
from shadebench.renderer.contracts import CONTRACTS, signature

ENTRY_POINT_GROUP = "shadebench.methods"

FRAME = "frame"
PRIMITIVE = "primitive"
# tag -> what the report does with a method carrying it (MethodInfo.tags)
TAGS = {"error-budget": "a row of the error budget's table (reporting/references_section.py)",
        "op-counts": "its operations are counted per pixel and it is timed over frame sizes"
                     " (chapter 3: evaluation/analysis/op_counts.py, size_curve.py)",
        "v1-fit": "one of chapter 3's fits of V1's normalising factor (reporting/chapter3.py)"}
# kind -> its call signature in words, the number of positional arguments before the
# parameters (the protocols of renderer/contracts.py)
KINDS = {kind: (signature(kind), positional) for kind, (_, positional) in CONTRACTS.items()}


class RegistryError(LookupError):
    """An unknown method or claim, a bad parameter name, a method of the wrong kind: the
    commands print it as ``shadebench: error: ...`` and exit with status 2."""


@dataclass(frozen=True)
class MethodInfo:
    """One registered method.

    Attributes
    ----------
    name : str
        The name every command and table uses.
    shade : callable
        The method itself, called as its kind says (:data:`KINDS`).
    thesis_ids : tuple of str
        The thesis's method IDs it implements (``THESIS.md``), e.g. ``("B7", "V0")``.
    family : str
        Its family in the tables (``classic``, ``specular``, ``normals``, ``line``, ...).
    description : str
        One line for the tables.
    nmse_bound : float or None
        The NMSE it promises against the reference on every corpus scene (None: no promise).
    params : dict
        Keyword parameters with their defaults (``--param K=V``).
    needs : tuple of str
        What a scene must provide (``SceneSpec.provides`` / ``PrimitiveSet.provides``).
    kind : str
        ``frame`` or ``primitive``.
    chapter : int or None
        The thesis chapter whose section of the report shows it.
    kernel : callable or None
        ``primitive`` methods: the compiled kernel of the speed tables (module docstring).
    speed_labels : dict
        ``primitive`` methods: label -> parameters of each speed-table row of ``kernel``.
    """
    name: str
    shade: Callable
    thesis_ids: tuple
    family: str
    description: str
    nmse_bound: float | None  # declared max NMSE vs the reference on every corpus scene
    params: dict = field(default_factory=dict)
    # what a scene must provide for the method to mean anything (see
    # shadebench.core.scenes.SceneSpec.provides), e.g. ("texture",) or ("specular",)
    needs: tuple = ()
    kind: str = FRAME
    chapter: int | None = None
    kernel: Callable | None = None
    speed_labels: dict = field(default_factory=dict)
    # what the report does with it beyond every table (:data:`TAGS`)
    tags: tuple = ()
    # ``frame(scene, ...)``: the same image in one fused pass (raster and shading; the frame
    # venue times it at one thread, renderer/fused_frame.py), or None
    fused_frame: Callable | None = None
    # the method that is phong's arithmetic through this method's own kernel structure (the
    # span kernel of the V*, S3, SA and COMB methods: ``v0-span``), a speed claim's context
    same_kernel: str | None = None
    # parameter sets besides the defaults that its chapter's section scores and shows
    variants: tuple = ()
    # the images its chapter's section shows: (scene, parameters, what it shows)
    figures: tuple = ()
    # the animations the report shows: (scene, mode of shadebench.evaluation.animate)
    animations: tuple = ()

    def with_params(self, **params) -> "MethodInfo":
        """The same method with some parameters changed (unknown names are an error)."""
        unknown = set(params) - set(self.params)
        if unknown:
            raise RegistryError(f"method {self.name!r}: unknown parameter(s) {sorted(unknown)};"
                                f" it takes {sorted(self.params) or 'none'}")
        return dataclasses.replace(self, params={**self.params, **params})

    def applicable(self, spec) -> str | None:
        """None if ``spec`` provides what the method needs, else the reason to skip the pair."""
        missing = sorted(set(self.needs) - set(spec.provides))
        if not missing and "texture" in spec.provides and "texture" not in self.needs:
            return f"ignores textures; scene {spec.name!r} is textured"  # it would shade kd alone
        return f"needs {', '.join(missing)}; scene {spec.name!r} has none" if missing else None

    @property
    def label(self) -> str:
        """``name`` with the parameters that differ from the defaults, e.g. ``tex-subdivide[k=4]``."""
        extra = ",".join(f"{k}={v}" for k, v in sorted(self.params.items())
                         if v != _defaults(self.shade, self.kind).get(k))
        return f"{self.name}[{extra}]" if extra else self.name

    def fingerprint(self) -> str:
        """Changes whenever the method's parameters change, or the source of any shadebench
        module its shading function can run (:func:`shadebench.core.fingerprint.closure` of
        its module) or the raster pass can run (its frame depends on both)."""
        from shadebench.core.fingerprint import module_of, source_hash
        h = hashlib.sha256(repr((self.name, sorted(self.params.items()))).encode())
        mods = list(RASTER_PASS) + ([module_of(self.shade)] if module_of(self.shade) else [])
        h.update(source_hash(mods, dynamic=False).encode())
        try:
            h.update(inspect.getsource(self.shade).encode())
        except (OSError, TypeError):
            pass
        extra = getattr(self.shade, "fingerprint_extra", None)  # e.g. a GLSL method's file
        if extra:
            h.update(str(extra).encode())
        return h.hexdigest()[:16]

    def as_record(self) -> dict:
        """The JSON form ``shadebench list methods --json`` prints."""
        return {"name": self.name, "kind": self.kind, "thesis_ids": list(self.thesis_ids),
                "family": self.family, "chapter": self.chapter,
                "description": self.description, "nmse_bound": self.nmse_bound,
                "params": dict(self.params), "needs": list(self.needs)}


def _defaults(fn, kind: str = FRAME) -> dict:
    """The keyword parameters of ``fn`` (those after its kind's positional arguments)."""
    sig = inspect.signature(fn)
    return {k: p.default for k, p in list(sig.parameters.items())[KINDS[kind][1]:]
            if p.default is not inspect.Parameter.empty}


# every frame's input: the meshes (core.geometry) and the raster pass (scene_arrays: projection,
# clipping, span walk, z-buffer)
RASTER_PASS = ("shadebench.core.geometry", "shadebench.renderer.scene_arrays")
_METHODS: dict[str, MethodInfo] = {}
_loaded = False


def register_method(name: str, *, thesis_ids=(), family: str, description: str,
                    nmse_bound: float | None = None, needs=(), kind: str = FRAME,
                    chapter: int | None = None, kernel: Callable | None = None,
                    speed_labels: dict | None = None, tags=(), fused_frame: Callable | None = None,
                    same_kernel: str | None = None, variants=(), figures=(), animations=()):
    """Decorator: register a method under ``name``.

    Parameters
    ----------
    name : str
        The method's name.
    thesis_ids : tuple of str
        The thesis's IDs of what it implements.
    family, description : str
        Its family and one-line description in the tables.
    nmse_bound : float or None
        The NMSE the method promises on every corpus scene (None: no promise, as for flat
        and Gouraud shading, which are not approximations of Phong shading).
    needs : tuple of str
        Capabilities a scene must provide (``SceneSpec.provides``); pairs without them are
        skipped, and listed as skipped, by the runner and the report.
    kind : {"frame", "primitive"}
        Its call signature (:data:`KINDS`).
    chapter : int, optional
        The thesis chapter whose report section shows it (default: 5 for primitives, none
        for frame methods from outside the package).
    kernel, speed_labels
        ``primitive`` methods: the compiled kernel the speed tables time (module docstring).
    tags : tuple of str
        What the report does with it beyond every table, keys of :data:`TAGS` (an unknown
        tag is an error).
    fused_frame : callable, optional
        The whole frame in one fused pass (renderer/fused_frame.py), the same image.
    same_kernel : str, optional
        The registered method that runs phong's arithmetic through this method's kernel
        structure (its speed claims' same-kernel baseline).
    variants : tuple of dict
        Parameter sets besides the defaults that its chapter's section scores and shows,
        e.g. ``({"k": 4}, {"k": 32})``.
    figures : tuple of (scene, dict, str)
        Images its chapter's section shows: the scene, the parameters, what the image shows.
    animations : tuple of (scene, mode)
        Animations the report shows (``shadebench animate`` modes).

    Examples
    --------
    >>> from shadebench.renderer.registry import register_method
    >>> @register_method("doc-black", family="demo", description="writes black")
    ... def doc_black(scene, raster, out):
    ...     out[raster.ids >= 0] = 0.0
    >>> get_method("doc-black").kind
    'frame'
    >>> unregister("doc-black")
    """
    if kind not in KINDS:
        raise RegistryError(f"method {name!r}: unknown kind {kind!r}; known: {', '.join(KINDS)}")
    unknown = sorted(set(tags) - set(TAGS))
    if unknown:
        raise RegistryError(f"method {name!r}: unknown tag(s) {unknown}; known: {', '.join(TAGS)}")

    def deco(fn):
        if name in _METHODS and _METHODS[name].shade.__qualname__ != fn.__qualname__:
            raise RegistryError(f"method {name!r} registered twice")
        _METHODS[name] = MethodInfo(
            name, fn, tuple(thesis_ids), family, description,
            None if nmse_bound is None else float(nmse_bound), _defaults(fn, kind), tuple(needs),
            kind, chapter if chapter is not None else (5 if kind == PRIMITIVE else None),
            kernel, dict(speed_labels) if speed_labels else ({name: {}} if kernel else {}),
            tuple(tags), fused_frame, same_kernel, tuple(dict(v) for v in variants),
            tuple((sc, dict(p), str(w)) for sc, p, w in figures), tuple(tuple(a) for a in animations))
        return fn
    return deco


def unregister(name: str) -> None:
    """Remove a registered method (for tests and notebooks that register throw-away ones)."""
    _METHODS.pop(name, None)


def _load_all():
    global _loaded
    if _loaded:
        return
    _loaded = True
    from shadebench.renderer import methods as pkg
    import_submodules(pkg)
    for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP):
        try:
            obj = ep.load()
        except Exception as e:  # an installed plug-in that cannot load is named, not fatal
            print(f"shadebench: warning: entry point {ep.name!r} ({ep.value}) of group"
                  f" {ENTRY_POINT_GROUP} failed to load: {type(e).__name__}: {e}", file=sys.stderr)
            continue
        if isinstance(obj, (str, os.PathLike)) and ep.name not in _METHODS:
            try:  # a GLSL method file's path (renderer.glsl_method), e.g. one in the package's data
                _METHODS[ep.name] = _glsl_method(ep.name, os.fspath(obj))
            except RegistryError as e:
                print(f"shadebench: warning: entry point {ep.name!r} ({ep.value}) of group"
                      f" {ENTRY_POINT_GROUP}: {e}", file=sys.stderr)
            continue
        if callable(obj) and not isinstance(obj, MethodInfo) and ep.name not in _METHODS \
                and not any(info.shade is obj for info in _METHODS.values()):
            _METHODS[ep.name] = _external(ep.name, obj, family="plug-in")


def methods(kind: str | None = FRAME) -> dict[str, MethodInfo]:
    """The registered methods of ``kind`` (``frame`` by default, ``primitive``, or None:
    all), by name."""
    _load_all()
    return {k: m for k, m in _METHODS.items() if kind is None or m.kind == kind}


def tagged(tag: str, kind: str | None = FRAME) -> tuple[str, ...]:
    """The names of the registered methods of ``kind`` carrying ``tag`` (:data:`TAGS`), in
    registration order."""
    if tag not in TAGS:
        raise RegistryError(f"unknown method tag {tag!r}; known: {', '.join(TAGS)}")
    return tuple(n for n, m in methods(kind).items() if tag in m.tags)


def _glsl_method(name: str, path: str) -> MethodInfo:
    """The GLSL method file at ``path`` (either form, :mod:`renderer.glsl_method`) as method
    ``name``; RegistryError naming the file for one that is neither form or has another
    extension."""
    from shadebench.renderer import glsl_method
    if not path.lower().endswith(glsl_method.EXTENSIONS):
        raise RegistryError(f"method {name!r}: {path!r} is not a GLSL method file"
                            f" ({', '.join(glsl_method.EXTENSIONS)})")
    try:
        shade, description, needs = glsl_method.glsl_shade(path)
    except glsl_method.GLSLFileError as e:
        raise RegistryError(f"method {name!r}: {e}") from None
    return MethodInfo(name, shade, (), "glsl", description, None, {}, needs)


def _external(name: str, obj, family: str = "external") -> MethodInfo:
    return MethodInfo(name, obj, (), family, (obj.__doc__ or "").strip().split("\n")[0],
                      None, _defaults(obj))


def external_method(fn: Callable, name: str | None = None) -> MethodInfo:
    """An unregistered frame shade function ``fn(scene, raster, out, **params)`` as a method
    (named ``name``, default ``fn.__name__``; its keyword defaults are its parameters): what
    ``score`` takes for a function defined in a notebook cell or a script's ``__main__``.

    Examples
    --------
    >>> def grey(scene, raster, out, level: float = 0.5):
    ...     out[raster.ids >= 0] = level
    >>> m = external_method(grey)
    >>> m.name, m.params
    ('grey', {'level': 0.5})
    """
    if not callable(fn):
        raise RegistryError(f"external_method: {fn!r} is not a function")
    return _external(name or getattr(fn, "__name__", "method"), fn)


def _import_target(ref: str, target: str):
    """The module named by ``target``: a dotted module name (the current directory is
    searched too) or a path to a ``.py`` file."""
    if target.endswith(".py") or "/" in target or "\\" in target:
        path = Path(target).expanduser().resolve()
        if not path.is_file():
            raise RegistryError(f"method {ref!r}: no such file {str(path)!r}")
        name = f"_sbext_{hashlib.sha256(str(path).encode()).hexdigest()[:10]}_{path.stem}"
        if name in sys.modules:
            return sys.modules[name]
        mspec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(mspec)
        sys.modules[name] = module
        try:
            mspec.loader.exec_module(module)
        except Exception as e:
            del sys.modules[name]
            raise RegistryError(f"method {ref!r}: importing {str(path)!r} failed:"
                                f" {type(e).__name__}: {e}") from None
        return module
    cwd = str(Path.cwd())
    added = cwd not in sys.path
    if added:
        sys.path.append(cwd)
    try:
        return importlib.import_module(target)
    except ImportError as e:
        raise RegistryError(f"method {ref!r}: cannot import module {target!r} ({e})") from None
    except Exception as e:
        raise RegistryError(f"method {ref!r}: importing {target!r} failed:"
                            f" {type(e).__name__}: {e}") from None
    finally:
        if added:
            sys.path.remove(cwd)


def get_method(ref: str, kind: str | None = None) -> MethodInfo:
    """A registered name, or ``module:object`` / ``path/to/file.py:object`` naming a
    registered or plain shade function; ``kind``: the method must be of that kind."""
    info = _get_method(ref)
    if kind is not None and info.kind != kind:
        raise RegistryError(f"method {ref!r} is a {info.kind} method, not a {kind} method"
                            f" ({KINDS[info.kind][0]})")
    return info


def _get_method(ref: str) -> MethodInfo:
    _load_all()
    if ref in _METHODS:
        return _METHODS[ref]
    from shadebench.renderer.glsl_method import EXTENSIONS
    if ref.lower().endswith(EXTENSIONS) and ":" not in Path(ref).name:
        return _glsl_method(ref, ref)
    if ":" in ref:
        target, _, obj_name = ref.rpartition(":")
        mod = _import_target(ref, target)
        obj = getattr(mod, obj_name, None)
        if obj is None:
            raise RegistryError(f"method {ref!r}: module {target!r} has no {obj_name!r}")
        for info in _METHODS.values():
            if info.shade is obj:
                return info
        if isinstance(obj, MethodInfo):
            return obj
        if callable(obj):
            return _external(ref, obj)
        raise RegistryError(f"method {ref!r}: {obj_name!r} is not callable")
    raise RegistryError(f"unknown method {ref!r}; registered: {', '.join(sorted(_METHODS))}"
                        " (or give module:function or path/file.py:function)")


_SRC_HASH: str | None = None


def _renderer_source_hash() -> str:
    global _SRC_HASH
    if _SRC_HASH is None:
        root = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for p in sorted(root.rglob("*.py")):
            h.update(p.read_bytes())
        _SRC_HASH = h.hexdigest()[:16]
    return _SRC_HASH
