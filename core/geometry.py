"""Triangle meshes for scene objects, built with trimesh from declarative recipes.

Every mesh leaves here in world space as float32-representable positions and unit vertex
normals, so that the rasteriser and Mitsuba see bit-identical geometry. Hard edges (the
cylinder's caps) are made by splitting vertices whose adjacent face normals differ by more
than a crease angle.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shadebench.core.lru import BoundedMemo
from shadebench.core.scenes import SceneError, SceneObject
from shadebench.core.textures import TextureError, check_uvs
from shadebench.core.uv_meshes import RECIPES as UV_RECIPES


@dataclass(frozen=True)
class Mesh:
    """A world-space triangle mesh: float32-representable ``vertices`` (V, 3), ``faces``
    (F, 3) counter-clockwise seen from outside, unit vertex ``normals`` (V, 3) and optional
    texture coordinates ``uvs`` (V, 2)."""
    vertices: np.ndarray  # (V, 3) float64 holding float32 values
    faces: np.ndarray     # (F, 3) int64, counter-clockwise seen from outside
    normals: np.ndarray   # (V, 3) unit vertex normals
    uvs: np.ndarray | None = None  # (V, 2) texture coordinates (core.uv_meshes), or None
    # where the normals came from: "recipe" (built with the shape), "file" (a mesh file's
    # own), "faces" (a mesh file without normals: recomputed, area-weighted)
    normals_source: str = "recipe"

    @property
    def triangle_count(self) -> int:
        return len(self.faces)


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _split_normals(tm, crease_deg: float):
    """Per-corner normals: the area-weighted mean of the normals of the faces around the
    corner's vertex whose normal is within ``crease_deg`` of the corner's face normal;
    corners with different normals become different vertices."""
    fn = tm.face_normals
    area = tm.area_faces
    cos_c = np.cos(np.radians(crease_deg))
    corner_normals = np.zeros((len(tm.faces), 3, 3))
    vf = tm.vertex_faces  # (V, k) padded with -1
    for f, face in enumerate(tm.faces):
        for c, v in enumerate(face):
            nbrs = vf[v][vf[v] >= 0]
            keep = nbrs[fn[nbrs] @ fn[f] >= cos_c]
            corner_normals[f, c] = (fn[keep] * area[keep, None]).sum(0)
    corner_normals = _unit(corner_normals)
    pos = tm.vertices[tm.faces].reshape(-1, 3)
    nrm = corner_normals.reshape(-1, 3)
    key = np.concatenate([pos, np.round(nrm, 6)], axis=1)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    first = np.zeros(len(uniq), dtype=np.int64)
    first[inverse[::-1]] = np.arange(len(inverse))[::-1]
    return pos[first], inverse.reshape(-1, 3), nrm[first]


def _icosphere(g):
    import trimesh
    tm = trimesh.creation.icosphere(subdivisions=int(g.get("subdivisions", 2)),
                                    radius=float(g.get("radius", 1.0)))
    return tm.vertices, tm.faces, _unit(tm.vertices)


def _torus(g):
    import trimesh
    R, r = float(g.get("major_radius", 1.0)), float(g.get("minor_radius", 0.4))
    tm = trimesh.creation.torus(R, r, int(g.get("major_sections", 48)),
                                int(g.get("minor_sections", 24)))
    v = tm.vertices
    ring = v.copy()
    ring[:, 2] = 0
    centre = _unit(ring) * R
    return v, tm.faces, _unit(v - centre)


def _cylinder(g):
    import trimesh
    tm = trimesh.creation.cylinder(radius=float(g.get("radius", 1.0)),
                                   height=float(g.get("height", 2.0)),
                                   sections=int(g.get("sections", 32)))
    return _split_normals(tm, float(g.get("crease_deg", 45.0)))


def _bumpy(g):
    """A sphere displaced radially by a smooth band-limited function
    ``d(u) = a * sum_k sin(f_k u.w_k + phi_k) / K`` with fixed random directions ``w_k``."""
    import trimesh
    tm = trimesh.creation.icosphere(subdivisions=int(g.get("subdivisions", 4)),
                                    radius=1.0)
    rng = np.random.default_rng(int(g.get("seed", 7)))
    k = int(g.get("waves", 6))
    w = _unit(rng.normal(size=(k, 3)))
    freq = rng.uniform(2.0, float(g.get("max_frequency", 4.0)), size=k)
    phase = rng.uniform(0, 2 * np.pi, size=k)
    u = _unit(tm.vertices)
    d = float(g.get("amplitude", 0.12)) * np.sin(u @ w.T * freq + phase).mean(axis=1)
    radius = float(g.get("radius", 1.0)) * (1 + d[:, None])
    bumped = trimesh.Trimesh(u * radius, tm.faces, process=False)
    return bumped.vertices, bumped.faces, bumped.vertex_normals


def _mesh_file(g):
    """A user's mesh file (:func:`core.mesh_files.read_mesh_file`: the file's own normals
    where it has them, per corner; recomputed from the faces where it has none), checked:
    finite positions and normals, no zero normal on a triangle of non-zero area."""
    from shadebench.core.mesh_files import FILE, read_mesh_file
    path = Path(g.get("path", ""))
    data = read_mesh_file(path)
    _check_finite_vertices(path, data)
    v, f, normals = data.vertices, data.faces, data.normals
    if f.min() < 0 or f.max() >= len(v):
        raise SceneError(f"mesh file {path}: face indices out of range")
    _first_bad(normals, ("nx", "ny", "nz"), path, "normal")
    # a zero normal shades as NaN; it is harmless only on vertices that no triangle of
    # non-zero area uses (unreferenced vertices, corners of degenerate faces: no pixels)
    area = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    used = np.zeros(len(v), bool)
    used[f[area > 0].ravel()] = True
    zero = used & (np.linalg.norm(normals, axis=1) == 0)
    if zero.any():
        i = int(np.argmax(zero))
        whose = "the file's normal" if data.normals_source == FILE else "the normal recomputed from the faces"
        raise SceneError(f"mesh file {path}: vertex {i}: {whose} is zero (the vertex belongs"
                         " to a triangle of non-zero area)")
    uv = data.uvs
    if uv is not None:
        try:
            uv = check_uvs(uv, len(v), f"mesh file {path}: texture coordinates")
        except TextureError as e:
            raise SceneError(str(e)) from None
    return v, f, normals, uv, data.normals_source


def _first_bad(values: np.ndarray, names, path, what: str) -> None:
    bad = ~np.isfinite(np.asarray(values, dtype=float))
    if bad.any():
        i, c = (int(v[0]) for v in np.nonzero(bad))
        raise SceneError(f"mesh file {path}: vertex {i}: {what} {names[c]} = {values[i][c]}"
                         f" is not finite ({int(bad.any(axis=1).sum())} vertices affected)")


def _check_finite_vertices(path, data) -> None:
    """A non-finite value in the file is an error naming the file, vertex and field: trimesh
    silently recomputes non-finite vertex normals from the faces, so a PLY file's own vertex
    fields are checked too (never a silent repair)."""
    raw = data.metadata.get("_ply_raw", {}).get("vertex", {}).get("data")
    if raw is not None:  # a dict of columns (ASCII) or a structured array (binary)
        names = list(raw.keys()) if isinstance(raw, dict) else list(raw.dtype.names or ())
        arrays = {n: np.asarray(raw[n]) for n in names}
        cols = [n for n, a in arrays.items() if a.dtype.kind == "f" and a.size == len(a)]
        if cols:
            _first_bad(np.stack([arrays[n].reshape(-1) for n in cols], axis=1), cols, path,
                       "field")
    _first_bad(data.vertices, ("x", "y", "z"), path, "position")


RECIPES = {"icosphere": _icosphere, "torus": _torus, "cylinder": _cylinder,
           "bumpy": _bumpy, "mesh": _mesh_file, **UV_RECIPES}


def rotation_matrix(deg) -> np.ndarray:
    ax, ay, az = np.radians(deg)
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _recipe(kind: str, g: dict) -> tuple:
    """``RECIPES[kind](g)`` as ``(vertices, faces, normals, uvs or None, normals source)``; a
    recipe's arrays (not a mesh file's) are kept on disk under ``$SHADEBENCH_CACHE/meshes``,
    keyed by the recipe, this module's code and trimesh's version, so that a process that
    finds them there needs neither trimesh nor the build."""
    def built():
        v, f, n, *rest = RECIPES[kind](g)
        return v, f, n, rest[0] if rest else None, rest[1] if len(rest) > 1 else "recipe"
    if kind == "mesh":
        return built()
    import hashlib
    import json
    import zipfile
    from importlib.metadata import version
    from shadebench.core.cache import atomic, cache_dir, note_read, unreadable
    from shadebench.core.fingerprint import source_hash
    raw = json.dumps([kind, g, source_hash([__name__], dynamic=False), version("trimesh"),
                      np.__version__], sort_keys=True, default=str)
    path = cache_dir("meshes") / f"{hashlib.sha256(raw.encode()).hexdigest()[:20]}.npz"
    if path.exists():
        note_read(path)
        try:
            with np.load(path) as z:
                return (z["v"], z["f"], z["n"], z["uv"] if "uv" in z else None, str(z["source"]))
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as e:  # built again
            unreadable(path, e, "building the mesh again")
    v, f, n, uv, source = built()
    arrays = {"v": np.asarray(v, float), "f": np.asarray(f, np.int64), "n": np.asarray(n, float),
              "source": np.array(source)}
    if uv is not None:
        arrays["uv"] = np.asarray(uv, float)
    with atomic(path, keep_suffix=True) as tmp:
        np.savez(tmp, **arrays)
    return arrays["v"], arrays["f"], arrays["n"], arrays.get("uv"), source


def build_mesh(obj: SceneObject) -> Mesh:
    """The object's mesh in world space: ``p' = R (s * p) + t``, ``n' = normalise(R n / s)``."""
    kind = obj.geometry.get("kind")
    if kind not in RECIPES:
        raise SceneError(f"geometry kind {kind!r} unknown; known: {sorted(RECIPES)}")
    v, f, n, uv, source = _recipe(kind, obj.geometry)
    if getattr(obj, "texture", None) is not None and uv is None:
        raise SceneError(f"texture: geometry kind {kind!r} has no texture coordinates"
                         f" (use one of {sorted(UV_RECIPES)} or a mesh file with uvs)")
    tf = obj.transform
    s = np.broadcast_to(np.asarray(tf.get("scale", 1.0), dtype=float), (3,))
    if np.any(s == 0):
        raise SceneError(f"transform.scale must be non-zero, got {tf.get('scale')}")
    rot = rotation_matrix(tf.get("rotate_deg", (0, 0, 0)))
    t = np.asarray(tf.get("translate", (0, 0, 0)), dtype=float)
    v = (np.asarray(v, float) * s) @ rot.T + t
    n = _unit((np.asarray(n, float) / s) @ rot.T)
    if np.prod(np.sign(s)) < 0:  # a mirroring scale flips the winding
        f = f[:, ::-1]
    return Mesh(vertices=v.astype(np.float32).astype(np.float64),
                faces=np.ascontiguousarray(f, dtype=np.int64),
                normals=n.astype(np.float32).astype(np.float64),
                uvs=None if uv is None else np.asarray(uv, np.float32).astype(np.float64),
                normals_source=source)


def export_ply(mesh: Mesh, path: str | Path) -> None:
    """Write ``mesh`` (positions, faces, vertex normals) to ``path`` as a PLY file."""
    import trimesh
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, vertex_normals=mesh.normals, process=False)
    Path(path).write_bytes(trimesh.exchange.ply.export_ply(tm, vertex_normal=True))


_MESH_CACHE = BoundedMemo(max_items=12, max_bytes=150 * 2**20)


def scene_meshes(spec) -> list[Mesh]:
    """The world-space meshes of every object of ``spec`` (memoised by the spec's hash, the
    most recent scenes up to about 150 MB)."""
    key = spec.hash
    hit = _MESH_CACHE.get(key)
    if hit is not None:
        return hit
    from shadebench.core.memory import check_spec
    check_spec(spec)  # refuse a scene that cannot fit before building anything
    meshes = []
    for i, obj in enumerate(spec.objects):
        try:
            meshes.append(build_mesh(obj))
        except SceneError as e:
            raise SceneError(f"scene {spec.name!r}.objects[{i}]: {e}") from None
    _MESH_CACHE.put(key, meshes)
    return meshes


def forget_meshes(spec) -> None:
    """Drop ``spec``'s meshes from :func:`scene_meshes`'s memo (a very large scene used once)."""
    _MESH_CACHE.pop(spec.hash, None)


_DIGESTS = BoundedMemo(max_items=64, max_bytes=2**20)


def scene_digest(spec) -> str:
    """:func:`mesh_digest` of ``spec``'s meshes, hashed once per scene (memoised by its hash)."""
    hit = _DIGESTS.get(spec.hash)
    if hit is None:
        hit = mesh_digest(scene_meshes(spec))
        _DIGESTS.put(spec.hash, hit)
    return hit


def mesh_digest(meshes) -> str:
    """A hash of the meshes' arrays (positions, faces, normals, uvs): what a reference and a
    frame are rendered from, so a cache keyed by it follows any change of the geometry code
    or of a mesh file's content, and nothing else."""
    import hashlib
    h = hashlib.sha256()
    for m in meshes:
        for a in (m.vertices, m.faces, m.normals, m.uvs):
            if a is not None:
                h.update(np.ascontiguousarray(a).tobytes())
            h.update(b"|")
    return h.hexdigest()[:16]


def normals_sources(meshes) -> str:
    """Where the scene's normals came from, e.g. ``recipe`` or ``file`` or ``faces, file``."""
    return ", ".join(sorted({m.normals_source for m in meshes}))
