"""The method registry: the report, the CLI and the conformance tests iterate it.

A method is a function ``shade(scene, raster, out, **params)`` that writes RGB radiance into
``out[y, x]`` for every pixel whose visible triangle (``raster.ids``) it shades, registered
with its name, thesis IDs, family, description, declared NMSE bound and parameters.

Methods come from three places: the modules of :mod:`shadebench.renderer.methods` (imported
on first use), the entry-point group ``shadebench.methods`` of any installed distribution
(the entry point names a module, which registers its methods when imported, or a
``module:function`` shade function, registered under the entry point's name), and a
``module:function`` or ``path/to/file.py:function`` given on the command line.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.metadata
import importlib.util
import inspect
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from shadebench.core.modules import import_submodules

ENTRY_POINT_GROUP = "shadebench.methods"


class RegistryError(LookupError):
    pass


@dataclass(frozen=True)
class MethodInfo:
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

    def with_params(self, **params) -> "MethodInfo":
        unknown = set(params) - set(self.params)
        if unknown:
            raise RegistryError(f"method {self.name!r}: unknown parameter(s) {sorted(unknown)};"
                                f" it takes {sorted(self.params) or 'none'}")
        return MethodInfo(self.name, self.shade, self.thesis_ids, self.family, self.description,
                          self.nmse_bound, {**self.params, **params}, self.needs)

    def applicable(self, spec) -> str | None:
        """None if ``spec`` provides what the method needs, else the reason to skip the pair."""
        missing = sorted(set(self.needs) - set(spec.provides))
        if not missing and "texture" in spec.provides and "texture" not in self.needs:
            return f"ignores textures; scene {spec.name!r} is textured"  # it would shade kd alone
        return f"needs {', '.join(missing)}; scene {spec.name!r} has none" if missing else None

    @property
    def label(self) -> str:
        extra = ",".join(f"{k}={v}" for k, v in sorted(self.params.items())
                         if v != _defaults(self.shade).get(k))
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
        return h.hexdigest()[:16]

    def as_record(self) -> dict:
        return {"name": self.name, "thesis_ids": list(self.thesis_ids), "family": self.family,
                "description": self.description, "nmse_bound": self.nmse_bound,
                "params": dict(self.params), "needs": list(self.needs)}


def _defaults(fn) -> dict:
    sig = inspect.signature(fn)
    return {k: p.default for k, p in list(sig.parameters.items())[3:]
            if p.default is not inspect.Parameter.empty}


# every frame's input: the meshes (core.geometry) and the raster pass (scene_arrays: projection,
# clipping, span walk, z-buffer)
RASTER_PASS = ("shadebench.core.geometry", "shadebench.renderer.scene_arrays")
_METHODS: dict[str, MethodInfo] = {}
_loaded = False


def register_method(name: str, *, thesis_ids=(), family: str, description: str,
                    nmse_bound: float | None, needs=()):
    """Decorator: register ``shade(scene, raster, out, **params)`` under ``name``.
    ``nmse_bound``: the NMSE the method promises on every corpus scene (None: no promise,
    as for flat and Gouraud shading, which are not approximations of Phong shading).
    ``needs``: capabilities a scene must provide (``SceneSpec.provides``); pairs without
    them are skipped, and listed as skipped, by the runner and the report."""
    def deco(fn):
        if name in _METHODS and _METHODS[name].shade.__qualname__ != fn.__qualname__:
            raise RegistryError(f"method {name!r} registered twice")
        _METHODS[name] = MethodInfo(name, fn, tuple(thesis_ids), family, description,
                                    None if nmse_bound is None else float(nmse_bound),
                                    _defaults(fn), tuple(needs))
        return fn
    return deco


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
        if callable(obj) and not isinstance(obj, MethodInfo) and ep.name not in _METHODS \
                and not any(info.shade is obj for info in _METHODS.values()):
            _METHODS[ep.name] = _external(ep.name, obj, family="plug-in")


def methods() -> dict[str, MethodInfo]:
    _load_all()
    return dict(_METHODS)


def _external(name: str, obj, family: str = "external") -> MethodInfo:
    return MethodInfo(name, obj, (), family, (obj.__doc__ or "").strip().split("\n")[0],
                      None, _defaults(obj))


def _import_target(spec: str, target: str):
    """The module named by ``target``: a dotted module name (the current directory is
    searched too) or a path to a ``.py`` file."""
    if target.endswith(".py") or "/" in target or "\\" in target:
        path = Path(target).expanduser().resolve()
        if not path.is_file():
            raise RegistryError(f"method {spec!r}: no such file {str(path)!r}")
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
            raise RegistryError(f"method {spec!r}: importing {str(path)!r} failed:"
                                f" {type(e).__name__}: {e}") from None
        return module
    cwd = str(Path.cwd())
    added = cwd not in sys.path
    if added:
        sys.path.append(cwd)
    try:
        return importlib.import_module(target)
    except ImportError as e:
        raise RegistryError(f"method {spec!r}: cannot import module {target!r} ({e})") from None
    except Exception as e:
        raise RegistryError(f"method {spec!r}: importing {target!r} failed:"
                            f" {type(e).__name__}: {e}") from None
    finally:
        if added:
            sys.path.remove(cwd)


def get_method(spec: str) -> MethodInfo:
    """A registered name, or ``module:object`` / ``path/to/file.py:object`` naming a
    registered or plain shade function."""
    _load_all()
    if spec in _METHODS:
        return _METHODS[spec]
    if ":" in spec:
        target, _, obj_name = spec.rpartition(":")
        mod = _import_target(spec, target)
        obj = getattr(mod, obj_name, None)
        if obj is None:
            raise RegistryError(f"method {spec!r}: module {target!r} has no {obj_name!r}")
        for info in _METHODS.values():
            if info.shade is obj:
                return info
        if isinstance(obj, MethodInfo):
            return obj
        if callable(obj):
            return _external(spec, obj)
        raise RegistryError(f"method {spec!r}: {obj_name!r} is not callable")
    raise RegistryError(f"unknown method {spec!r}; registered: {', '.join(sorted(_METHODS))}"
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
