"""Memory a scene needs, estimated from its spec before any mesh is built, so that a scene
the machine cannot render is refused up front with the estimate in the error (instead of
running until memory is exhausted).

Triangles per recipe (:mod:`core.geometry`): icosphere and bumpy ``20 * 4^s``; torus
``2 * major * minor``; cylinder ``4 * sections``; a mesh file its face count
(:func:`mesh_file_triangles`: PLY, STL, OBJ and GLB; other formats are checked after
loading). Bytes per triangle, measured on
icospheres of 327 680 and 1 310 720 triangles (peak RSS growth, rounded up):

- building the mesh (trimesh: vertices, faces, normals, caches): ~140 B;
- the scene arrays (unshared ``(T, 3, 3)`` positions and normals, materials): ~290 B;
- the raster pass (camera and screen coordinates of every triangle, the kept triangles'
  copies, planes, spans): ~230 B at most;

so :data:`BYTES_PER_TRIANGLE` = 800 (with margin), plus per pixel the frame buffers (ids,
1/w, depth, coverage, RGB): :data:`BYTES_PER_PIXEL` = 48.
"""
from __future__ import annotations

import os
from pathlib import Path

from shadebench.core.scenes import SceneError

BYTES_PER_TRIANGLE = 800
BYTES_PER_PIXEL = 48
SMALL_FRAME = 256 * 2 ** 20  # below this only $SHADEBENCH_MAX_FRAME_GB is checked


class SceneTooLarge(SceneError):
    """The scene's estimated memory exceeds what a frame may use."""


def recipe_triangles(geometry: dict) -> int | None:
    """Triangles a geometry recipe will produce (None: unknown until loaded)."""
    kind = geometry.get("kind")
    try:
        if kind in ("icosphere", "bumpy"):
            return 20 * 4 ** int(geometry.get("subdivisions", 2 if kind == "icosphere" else 4))
        if kind == "torus":
            return 2 * int(geometry.get("major_sections", 48)) * int(geometry.get("minor_sections", 24))
        if kind == "cylinder":
            return 4 * int(geometry.get("sections", 32))
    except (TypeError, ValueError):
        return None
    if kind == "mesh":
        path = Path(geometry.get("path", ""))
        try:
            return mesh_file_triangles(path) if path.is_file() else None
        except (OSError, ValueError, KeyError, IndexError, TypeError):
            return None  # unreadable here: the mesh reader names the problem
    return None


def mesh_file_triangles(path: Path) -> int | None:
    """Triangles in a mesh file, read from its header where the format has one (PLY's
    ``element face``, binary STL's count, glTF's index accessors) or counted in one streaming
    pass (OBJ ``f`` lines, fanned: a face of k corners is k - 2 triangles; ASCII STL
    ``facet`` lines); None for another format."""
    suffix = path.suffix.lower()
    with open(path, "rb") as f:
        if suffix == ".ply":
            for _ in range(64):
                line = f.readline()
                if line.startswith(b"element face"):
                    return int(line.split()[2])
                if not line or line.startswith(b"end_header"):
                    break
            return None
        if suffix == ".stl":
            head = f.read(84)
            if not head.lstrip().startswith(b"solid") and len(head) == 84:
                return int.from_bytes(head[80:84], "little")
            f.seek(0)
            return sum(line.lstrip().startswith(b"facet") for line in f)
        if suffix == ".obj":
            n = 0
            for line in f:
                if line.startswith(b"f ") or line.startswith(b"f\t"):
                    n += max(len(line.split()) - 3, 0)
            return n
        if suffix == ".glb":
            import json
            import struct
            magic, _, _ = struct.unpack("<4sII", f.read(12))
            size, kind = struct.unpack("<I4s", f.read(8))
            if magic != b"glTF" or kind != b"JSON":
                return None
            gltf = json.loads(f.read(size))
            acc = gltf.get("accessors", [])
            return sum(acc[p["indices"]]["count"] // 3 if "indices" in p
                       else acc[p["attributes"]["POSITION"]]["count"] // 3
                       for m in gltf.get("meshes", []) for p in m.get("primitives", []))
    return None


def frame_bytes(triangles: int, width: int, height: int) -> int:
    """Estimated bytes to render a frame of ``triangles`` triangles at ``width`` x
    ``height``: :data:`BYTES_PER_TRIANGLE` per triangle plus :data:`BYTES_PER_PIXEL` per pixel."""
    return int(triangles) * BYTES_PER_TRIANGLE + int(width) * int(height) * BYTES_PER_PIXEL


def memory_budget() -> int:
    """Bytes a frame may use: ``$SHADEBENCH_MAX_FRAME_GB`` GiB if set, else half the memory
    available now (``/proc/meminfo`` MemAvailable; 8 GiB when unknown)."""
    env = os.environ.get("SHADEBENCH_MAX_FRAME_GB")
    if env:
        try:
            return int(float(env) * 2 ** 30)
        except ValueError:
            raise SceneError(f"$SHADEBENCH_MAX_FRAME_GB: expected a number of GiB, got {env!r}") from None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024 // 2
    except OSError:
        pass
    return 8 * 2 ** 30


def check_fits(triangles: int, width: int, height: int, what: str) -> int:
    """The estimate in bytes; :class:`SceneTooLarge` if it exceeds :func:`memory_budget`."""
    need = frame_bytes(triangles, width, height)
    if need <= SMALL_FRAME and "SHADEBENCH_MAX_FRAME_GB" not in os.environ:
        # surely fits: skip reading /proc/meminfo on every frame
        return need
    budget = memory_budget()
    if need > budget:
        raise SceneTooLarge(
            f"{what}: {triangles:,} triangles at {width}x{height} need an estimated"
            f" {need / 2 ** 30:,.1f} GiB to build and rasterise ({BYTES_PER_TRIANGLE} B per"
            f" triangle), more than the {budget / 2 ** 30:.1f} GiB a frame may use (half the"
            " available memory; set $SHADEBENCH_MAX_FRAME_GB to change it)")
    return need


def check_spec(spec) -> int:
    """Refuse ``spec`` before building its meshes if its recipes' triangles cannot fit."""
    total = sum(recipe_triangles(o.geometry) or 0 for o in spec.objects)
    return check_fits(total, *spec.resolution, what=f"scene {spec.name!r}")


def peak_memory_text() -> str:
    """Peak resident memory so far of this process and of its (waited-for) children."""
    import resource
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return (f"{own:.0f} MiB (this process; child processes peaked at {kids:.0f} MiB, a"
            " forked child counting the pages it shares with this one)")
