"""Users' mesh files: OBJ, PLY, STL, glTF/GLB (and any other format trimesh reads), with the
file's own vertex normals where it has them.

What is read from each file:

- positions and triangles (OBJ quads and polygons are fanned into triangles by trimesh;
  several objects or groups become one mesh; a glTF/GLB scene's node transforms are applied);
- **vertex normals from the file** (OBJ ``vn`` referenced by ``f v//vn``, PLY ``nx ny nz``,
  glTF ``NORMAL``), per corner: a vertex whose corners carry different normals (hard edges
  written ``f 1//1 2//1 3//1``) is split into one vertex per normal. A file without normals
  (STL, a PLY without ``nx``, an OBJ without ``vn``) gets area-weighted normals recomputed
  from its faces; :attr:`MeshData.normals_source` says which (``file`` or ``faces``);
- texture coordinates (OBJ ``vt``, PLY ``s t`` / ``u v``, glTF ``TEXCOORD_0``) when every
  part has them;
- materials, colours, lines and points are ignored.

An OBJ is checked line by line before trimesh reads it (trimesh fails on a short vertex line
with a NumPy message): a malformed line is an error naming the file and the line.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from shadebench.core.scenes import SceneError

FILE, FACES = "file", "faces"  # where a mesh's normals came from


@dataclass(frozen=True)
class MeshData:
    """A mesh as read from a file: ``vertices`` (V, 3), ``faces`` (F, 3), ``normals`` (V, 3)
    (the file's, or recomputed from the faces: ``normals_source``), ``uvs`` (V, 2) or None."""
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray | None
    normals_source: str
    metadata: dict  # trimesh's metadata of the loaded file (a PLY's raw vertex fields)


# the counts of numbers an OBJ statement takes: (fewest, most)
_OBJ_ARITY = {"v": (3, 7), "vn": (3, 3), "vt": (1, 3)}
_OBJ_WHAT = {"v": "a vertex needs 3 coordinates (x y z, optionally w or r g b)",
             "vn": "a normal needs 3 components", "vt": "a texture coordinate needs 1 to 3 values"}


def check_obj(path: Path) -> None:
    """Raise :class:`SceneError` naming the file, line and field for the first malformed
    ``v``, ``vn``, ``vt`` or ``f`` line (a wrong count of numbers, a value that is no
    number, a face index that is zero or refers to a vertex the file does not define)."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        lines = fh.readlines()
    totals = {"v": 0, "vt": 0, "vn": 0}
    for line in lines:
        head = line.split(maxsplit=1)[0] if line.strip() else ""
        if head in totals:
            totals[head] += 1
    seen = {"v": 0, "vt": 0, "vn": 0}
    for n, line in enumerate(lines, 1):
        parts = line.split("#", 1)[0].split()
        if not parts:
            continue
        head, args = parts[0], parts[1:]
        where = f"mesh file {path}: line {n}: {line.strip()[:60]!r}"
        if head in _OBJ_ARITY:
            lo, hi = _OBJ_ARITY[head]
            if not lo <= len(args) <= hi:
                raise SceneError(f"{where}: {_OBJ_WHAT[head]}, got {len(args)}")
            for k, a in enumerate(args):
                try:
                    float(a)
                except ValueError:
                    raise SceneError(f"{where}: value {k + 1} ({a!r}) is not a number") from None
            seen[head] += 1
        elif head == "f":
            if len(args) < 3:
                raise SceneError(f"{where}: a face needs at least 3 vertices, got {len(args)}")
            for a in args:
                for idx, kind in zip(a.split("/"), ("v", "vt", "vn")):
                    if idx == "":
                        continue
                    try:
                        i = int(idx)
                    except ValueError:
                        raise SceneError(f"{where}: face index {a!r} is not an integer") from None
                    # positive: 1..(all of the file's); negative: relative to those read so far
                    limit = totals[kind] if i > 0 else seen[kind]
                    if i == 0 or abs(i) > limit:
                        raise SceneError(f"{where}: face index {a!r} refers to {kind} {i}; the"
                                         f" file has {limit} {kind} lines"
                                         + (" before it" if i < 0 else ""))


def _file_normals(geom: trimesh.Trimesh) -> np.ndarray | None:
    """The vertex normals the file gave (trimesh keeps them in its cache as loaded), or None
    when it gave none (then ``vertex_normals`` would be recomputed from the faces)."""
    cache = getattr(getattr(geom, "_cache", None), "cache", {})
    n = cache.get("vertex_normals")
    if n is None or len(n) != len(geom.vertices):
        return None
    return np.asarray(n, dtype=float).copy()


def _parts(loaded) -> list[tuple[trimesh.Trimesh, np.ndarray]]:
    """(triangle mesh, 4x4 world transform) of every triangle mesh in what trimesh loaded."""
    if isinstance(loaded, trimesh.Trimesh):
        return [(loaded, np.eye(4))]
    if isinstance(loaded, trimesh.Scene):
        out = []
        for node in loaded.graph.nodes_geometry:
            transform, name = loaded.graph[node]
            geom = loaded.geometry.get(name)
            if isinstance(geom, trimesh.Trimesh) and len(geom.faces):
                out.append((geom, np.asarray(transform, dtype=float)))
        return out
    return []


def read_mesh_file(path: Path) -> MeshData:
    """The triangles, normals (the file's where it has them) and uvs of ``path``; a file that
    cannot be read, has no triangles or a malformed OBJ line is a :class:`SceneError`."""
    path = Path(path)
    if not path.is_file():
        raise SceneError(f"mesh file {path}: not found")
    if path.suffix.lower() == ".obj":
        check_obj(path)
    try:
        loaded = trimesh.load(path, process=False)
    except Exception as e:  # trimesh raises many types for bad files
        raise SceneError(f"mesh file {path}: cannot be read as a mesh ({type(e).__name__}: {e})") from None
    parts = _parts(loaded)
    if not parts or sum(len(g.vertices) for g, _ in parts) < 3:
        raise SceneError(f"mesh file {path}: contains no triangles")
    verts, faces, normals, uvs, sources, offset = [], [], [], [], set(), 0
    for geom, tf in parts:
        v = np.asarray(geom.vertices, dtype=float)
        f = np.asarray(geom.faces, dtype=np.int64)
        if len(f) and (f.min() < 0 or f.max() >= len(v)):  # before anything reads the faces
            bad = int(np.argmax((f < 0).any(axis=1) | (f >= len(v)).any(axis=1)))
            raise SceneError(f"mesh file {path}: face {bad}: indices {f[bad].tolist()} out of range"
                             f" (0-{len(v) - 1}): face indices out of range")
        given = _file_normals(geom)
        sources.add(FILE if given is not None else FACES)
        n = given if given is not None else np.asarray(geom.vertex_normals, dtype=float)
        if not np.allclose(tf, np.eye(4)):
            rot = tf[:3, :3]
            v = v @ rot.T + tf[:3, 3]
            n = n @ np.linalg.inv(rot)  # normals transform by the inverse transpose
            if np.linalg.det(rot) < 0:
                f = f[:, ::-1]
        uv = getattr(geom.visual, "uv", None)
        verts.append(v)
        faces.append(f + offset)
        normals.append(n)
        uvs.append(None if uv is None or len(uv) != len(v) else np.asarray(uv, dtype=float))
        offset += len(v)
    source = sources.pop() if len(sources) == 1 else f"{FILE} (some parts), {FACES} (others)"
    return MeshData(np.concatenate(verts), np.concatenate(faces), np.concatenate(normals),
                    None if any(u is None for u in uvs) else np.concatenate(uvs), source,
                    dict(getattr(loaded, "metadata", {}) or {}))
