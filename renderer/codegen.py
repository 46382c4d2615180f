"""Specialised kernels by source instantiation.

A kernel module is written once against default parts (``F = np.float64``, the exact
``pow``); :func:`instantiate` copies its source with marked lines replaced (another dtype,
another specular function), writes it under ``$SHADEBENCH_CACHE/kernels/`` and imports it.
Each configuration is thereby its own compiled Numba code, with the chosen parts inlined,
and Numba's on-disk cache works for it as for any module (a closure or a function passed as
an argument would be recompiled in every process).
"""
from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
from types import ModuleType

from shadebench.core.cache import cache_dir
from shadebench.core.fingerprint import source_hash

_MODULES: dict[str, ModuleType] = {}


_BY_REQUEST: dict[tuple, ModuleType] = {}  # (template, replacements) -> module, this process


def instantiate(template: ModuleType, replacements: dict[str, str]) -> ModuleType:
    """``template``'s source with each line containing a marker key replaced by its value.

    Memoised per process by (template, replacements): a method calls this on every frame,
    and reading and hashing the sources costs a sizeable part of a 512² Phong shading pass
    (docs/measurements.md; a Python module's code does not change under a running process
    either)."""
    request = (template.__name__, tuple(sorted(replacements.items())))
    hit = _BY_REQUEST.get(request)
    if hit is not None:
        return hit
    module = _instantiate(template, replacements)
    _BY_REQUEST[request] = module
    return module


def _instantiate(template: ModuleType, replacements: dict[str, str]) -> ModuleType:
    source = inspect.getsource(template)
    lines = source.splitlines()
    for marker, new in replacements.items():
        hits = [i for i, line in enumerate(lines) if marker in line]
        if len(hits) != 1:
            raise ValueError(f"{template.__name__}: marker {marker!r} found {len(hits)} times")
        indent = lines[hits[0]][: len(lines[hits[0]]) - len(lines[hits[0]].lstrip())]
        lines[hits[0]] = indent + new + f"  # {marker}"
    # Numba's on-disk cache checks only the generated file's own time stamp, not the modules
    # its code inlines (normals, specular, ...): the source hash of every module the template
    # imports, in the text, gives a new module, hence a fresh compile, whenever any of them
    # changes (otherwise a change to renderer/shading/normals.py is served stale compiled code)
    text = "\n".join(lines) + f"\n# sources {source_hash([template.__name__], dynamic=False)}\n"
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    name = f"_sbgen_{template.__name__.rsplit('.', 1)[-1]}_{digest}"
    if name in _MODULES:
        return _MODULES[name]
    path = cache_dir("kernels") / f"{name}.py"
    if not path.exists() or path.read_text() != text:
        tmp = path.with_name(f".{name}.{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _MODULES[name] = module
    return module
