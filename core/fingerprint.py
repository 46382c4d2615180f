"""Source fingerprints: which of shadebench's own modules a piece of code can run, and a hash
of their text, so that a cache entry is recomputed when, and only when, code it depends on
changes (a warm report re-measures only what changed).

``closure(["shadebench.renderer.methods.classic"])`` is the set of shadebench modules that
module imports, directly or through others, counting every ``import`` statement in the file
(also those inside functions: the package imports lazily to keep start-up quick). A registry
that imports a package's submodules at run time (:func:`shadebench.core.modules.
import_submodules`) is taken to import all of them (:data:`DYNAMIC`). ``source_hash(names)``
hashes the text of that closure, and of the data files a module of it reads as code
(:data:`READS`). Third-party packages are not followed: their versions are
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
    "shadebench.evaluation.claims.claim_registry": "shadebench.evaluation.claims",
}

# data files a module reads as code: their text counts in its hash (the GLSL venue draws the
# suite's specular functions from their method files)
READS = {"shadebench.renderer.glsl": (ROOT / "renderer" / "glsl_methods", "*.glsl")}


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


def _executed_nodes(tree, at_import: bool):
    """The nodes of ``tree``; ``at_import``: only those that run when the module is imported
    (not the bodies of its functions)."""
    if not at_import:
        yield from ast.walk(tree)
        return
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(c for c in ast.iter_child_nodes(node)
                     if not isinstance(c, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))


@lru_cache(maxsize=None)
def _imports(name: str, at_import: bool = False) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(used, parents): the shadebench modules whose code module ``name`` can run through its
    import statements (``at_import``: only the statements that run when it is imported), and
    the packages that only run as parents of those (importing ``a.b.c`` runs ``a/__init__``
    and ``a/b/__init__`` at import, not the bodies of their functions: the package's lazy
    API, ``shadebench.__getattr__``, is not run by a module that imports ``shadebench.core``)."""
    path = module_path(name)
    if path is None:
        return (), ()
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    used = set()
    for node in _executed_nodes(tree, at_import):
        if isinstance(node, ast.Import):
            used.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".")[: len(name.split(".")) - node.level + (1 if is_pkg else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:  # `from pkg import module` uses the module; else pkg's names
                sub = f"{mod}.{a.name}"
                used.add(sub if module_path(sub) is not None else mod)
    used = {m for m in used if module_path(m) is not None}
    parents = set()
    for mod in used:
        parts = mod.split(".")
        parents.update(".".join(parts[:i]) for i in range(1, len(parts)))
    parents = {m for m in parents if module_path(m) is not None} - used
    used.discard(name)
    parents.discard(name)
    return tuple(sorted(used)), tuple(sorted(parents))


def closure(names, dynamic=True) -> set[str]:
    """``names`` and every shadebench module they import, transitively; with ``dynamic``
    (True, or the registry modules to follow), a registry module counts the modules it
    imports at run time (:data:`DYNAMIC`). A method's fingerprint leaves that out
    (registering the other methods does not run them); a claim follows the method registry
    (it may run any method) but not the claim registry (the other claims do not run). A
    package reached only as the parent of an imported module counts with what it imports
    at import time, not with the imports inside its functions (:func:`_imports`)."""
    follow = set(DYNAMIC) if dynamic is True else set(dynamic or ())
    used: set[str] = set()
    as_parent: set[str] = set()
    stack = [(n, True) for n in names if module_path(n) is not None]
    for n in names:
        parts = n.split(".")
        stack += [(".".join(parts[:i]), False) for i in range(1, len(parts))
                  if module_path(".".join(parts[:i])) is not None]
    while stack:
        n, is_used = stack.pop()
        if n in used or (not is_used and n in as_parent):
            continue
        (used if is_used else as_parent).add(n)
        run, parents = _imports(n, at_import=not is_used)
        stack.extend((m, True) for m in run)
        stack.extend((m, False) for m in parents)
        if is_used and n in follow:
            stack.extend((m, True) for m in _package_modules(DYNAMIC[n]))
    return used | as_parent


@lru_cache(maxsize=None)
def _closure(names: tuple, dynamic) -> tuple:
    return tuple(sorted(closure(names, dynamic if isinstance(dynamic, bool) else set(dynamic))))


@lru_cache(maxsize=None)
def _file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def source_hash(names, dynamic=True) -> str:
    """Hash of the text of :func:`closure` (``names``, ``dynamic``), 16 hex digits (the
    closure memoised per process, as the modules' imports are)."""
    key = dynamic if isinstance(dynamic, bool) else tuple(sorted(dynamic or ()))
    h = hashlib.sha256()
    for n in _closure(tuple(names), key):
        h.update(n.encode())
        h.update(_file_hash(module_path(n)).encode())
        if n in READS:
            folder, pattern = READS[n]
            for f in sorted(folder.glob(pattern)):
                h.update(f.name.encode())
                h.update(hashlib.sha256(f.read_bytes()).hexdigest().encode())
    return h.hexdigest()[:16]


def module_of(fn) -> str | None:
    """The module name of function ``fn`` if it is a shadebench module, else None (a plug-in
    outside the package: its own source is hashed by the caller)."""
    name = getattr(fn, "__module__", None)
    return name if name and module_path(name) is not None else None

