"""Source fingerprints: which of shadebench's own modules a piece of code can run, and a hash
of their text, so that a cache entry is recomputed when, and only when, code it depends on
changes (a warm report re-measures only what changed).

``closure(["shadebench.renderer.methods.classic"])`` is the set of shadebench modules that
module imports, directly or through others, counting every ``import`` statement in the file
(also those inside functions: the package imports lazily to keep start-up quick). A registry
that imports a package's submodules at run time (:func:`shadebench.core.modules.
import_submodules`) is taken to import all of them (:data:`DYNAMIC`). ``source_hash(names)``
hashes the text of that closure. Third-party packages are not followed: their versions are
part of the keys that need them.
"""
from __future__ import annotations

import ast
import hashlib
from functools import lru_cache
from pathlib import Path

PACKAGE = "shadebench"
ROOT = Path(__file__).resolve().parent.parent

# modules that import a package's submodules at run time: (module, package whose modules count)
DYNAMIC = {
    "shadebench.renderer.registry": "shadebench.renderer.methods",
    "shadebench.evaluation.claims.registry": "shadebench.evaluation.claims",
}


def module_path(name: str) -> Path | None:
    """The file of shadebench module ``name`` (a package's ``__init__.py``), or None."""
    if name != PACKAGE and not name.startswith(PACKAGE + "."):
        return None
    if name == PACKAGE:
        return ROOT / "__init__.py"
    rel = Path(*name.split(".")[1:])
    for p in (ROOT / rel.with_suffix(".py"), ROOT / rel / "__init__.py"):
        if p.is_file():
            return p
    return None


def _package_modules(package: str) -> list[str]:
    path = module_path(package)
    if path is None or path.name != "__init__.py":
        return []
    return sorted(f"{package}.{p.stem}" for p in path.parent.glob("*.py") if p.stem != "__init__")


@lru_cache(maxsize=None)
def _imports(name: str) -> tuple[str, ...]:
    """The shadebench modules named by the import statements of module ``name``."""
    path = module_path(name)
    if path is None:
        return ()
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".")[: len(name.split(".")) - node.level + (1 if is_pkg else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            found.add(mod)
            found.update(f"{mod}.{a.name}" for a in node.names)  # `from pkg import module`
    out = set()
    for mod in found:
        parts = mod.split(".")
        for i in range(1, len(parts) + 1):  # importing a.b.c runs a and a.b as well
            m = ".".join(parts[:i])
            if module_path(m) is not None:
                out.add(m)
    out.discard(name)
    return tuple(sorted(out))


def closure(names, dynamic=True) -> set[str]:
    """``names`` and every shadebench module they import, transitively; with ``dynamic``
    (True, or the registry modules to follow), a registry module counts the modules it
    imports at run time (:data:`DYNAMIC`). A method's fingerprint leaves that out
    (registering the other methods does not run them); a claim follows the method registry
    (it may run any method) but not the claim registry (the other claims do not run)."""
    follow = set(DYNAMIC) if dynamic is True else set(dynamic or ())
    seen: set[str] = set()
    stack = [n for n in names if module_path(n) is not None]
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        stack.extend(_imports(n))
        if n in follow:
            stack.extend(_package_modules(DYNAMIC[n]))
    return seen


@lru_cache(maxsize=None)
def _file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def source_hash(names, dynamic=True) -> str:
    """Hash of the text of :func:`closure` (``names``, ``dynamic``), 16 hex digits."""
    h = hashlib.sha256()
    for n in sorted(closure(names, dynamic)):
        h.update(n.encode())
        h.update(_file_hash(module_path(n)).encode())
    return h.hexdigest()[:16]


def module_of(fn) -> str | None:
    """The module name of function ``fn`` if it is a shadebench module, else None (a plug-in
    outside the package: its own source is hashed by the caller)."""
    name = getattr(fn, "__module__", None)
    return name if name and module_path(name) is not None else None

