"""A scene flattened into the arrays the Numba kernels read, and the shared raster pass.

``SceneArrays`` holds per-triangle world positions and vertex normals, a material table
(model 0 = Phong ``V.R``, 1 = Blinn ``N.H``; ``ka, kd, ks, n``), a light table (kind
0 = point with position, 1 = directional with the unit vector *towards* the light; RGB
intensity), the ambient light and the view. ``prepare_raster`` projects, clips, culls and
rasterises once per scene; every method then shades the same spans.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadebench.renderer.raster.camera import View
from shadebench.renderer.raster.spans import Raster
from shadebench.renderer.raster.compiled import prepare_raster_fast
from shadebench.renderer.texture.sampling import TextureTable, mesh_uvs

MODEL_CODES = {"phong": 0, "blinn": 1}
LIGHT_CODES = {"point": 0, "directional": 1}


@dataclass
class SceneArrays:
    """A scene as the kernels read it: what a ``frame`` method's ``shade(scene, raster,
    out)`` gets as ``scene``.

    Per triangle ``T``: world ``positions`` and unit vertex ``normals`` ``(T, 3, 3)``, the
    ``material`` index. Per material ``M``: ``mat_model`` (0 Phong ``V.R``, 1 Blinn ``N.H``:
    :data:`MODEL_CODES`), ``mat_ka``, ``mat_kd`` (RGB), ``mat_ks``, ``mat_n``. Per light
    ``L``: ``light_kind`` (0 point, 1 directional: :data:`LIGHT_CODES`), ``light_vec``
    (position, or unit direction towards the light), ``light_rgb``. ``ambient`` RGB, the
    camera ``view`` (``eye`` its origin), and for textured scenes ``uvs`` ``(T, 3, 2)`` and
    ``textures`` (:class:`~shadebench.renderer.texture.sampling.TextureTable`).
    """
    positions: np.ndarray  # (T, 3, 3)
    normals: np.ndarray    # (T, 3, 3)
    material: np.ndarray   # (T,) int64
    mat_model: np.ndarray  # (M,) int64
    mat_ka: np.ndarray     # (M,)
    mat_kd: np.ndarray     # (M, 3)
    mat_ks: np.ndarray     # (M,)
    mat_n: np.ndarray      # (M,)
    light_kind: np.ndarray  # (L,) int64
    light_vec: np.ndarray   # (L, 3)
    light_rgb: np.ndarray   # (L, 3)
    ambient: np.ndarray     # (3,)
    view: View
    uvs: np.ndarray | None = None  # (T, 3, 2) per-corner texture coordinates (chapter 4)
    textures: object = None        # renderer.texture.sampling.TextureTable or None

    @property
    def eye(self) -> np.ndarray:
        return self.view.origin

    @classmethod
    def from_spec(cls, spec, meshes) -> "SceneArrays":
        pos, nrm, mat = [], [], []
        for m, mesh in enumerate(meshes):
            pos.append(mesh.vertices[mesh.faces])
            nrm.append(mesh.normals[mesh.faces])
            mat.append(np.full(len(mesh.faces), m, dtype=np.int64))
        mats = [o.material for o in spec.objects]
        vec = []
        for lt in spec.lights:
            v = np.asarray(lt.vector, float)
            vec.append(v if lt.kind == "point" else -v / np.linalg.norm(v))
        return cls(
            positions=np.concatenate(pos), normals=np.concatenate(nrm), material=np.concatenate(mat),
            mat_model=np.array([MODEL_CODES[m.model] for m in mats], dtype=np.int64),
            mat_ka=np.array([m.ka for m in mats]), mat_kd=np.array([m.kd for m in mats]),
            mat_ks=np.array([m.ks for m in mats]), mat_n=np.array([m.n for m in mats]),
            light_kind=np.array([LIGHT_CODES[lt.kind] for lt in spec.lights], dtype=np.int64),
            light_vec=np.array(vec), light_rgb=np.array([lt.intensity for lt in spec.lights]),
            ambient=np.asarray(spec.ambient, float),
            view=View.from_camera(spec.camera, *spec.resolution),
            uvs=mesh_uvs(meshes), textures=TextureTable.from_spec(spec))


def prepare_raster(scene: SceneArrays, threads: int = 1, target=None,
                   diagnostics: bool = True) -> Raster:
    """Project, clip at the near plane, cull back faces, walk spans, resolve visibility
    (compiled: :func:`renderer.raster.compiled.prepare_raster_fast`; its NumPy oracle is
    :func:`renderer.raster.compiled.prepare_raster_numpy`), into the buffers of ``target``
    (a :class:`renderer.raster.compiled.RasterTarget` kept from frame to frame) or new ones;
    ``diagnostics`` False: no depth and coverage buffers (None), only what a frame needs."""
    return prepare_raster_fast(scene, threads, target, diagnostics)
