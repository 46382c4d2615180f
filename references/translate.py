"""Translate a scene spec into a Mitsuba 3 scene: the same triangle meshes and vertex
normals (float32, world space), the same camera (``perspective``, ``fov_axis='x'``, the
rasteriser's near clip), the same lights, the shadebench BSDFs and local integrator (a textured object: its
``vertex_texcoords`` and a ``bitmap`` texture as the BSDF's ``kd``); the
``stratified`` sampler without jitter and a ``box`` filter put the ``spp = k^2`` samples on a
regular sub-pixel grid (``spp = 1``: the pixel centre)."""
from __future__ import annotations

import math

import numpy as np

from shadebench.core.scenes import NEAR_CLIP
from shadebench.core.textures import texture_array


def bsdf_dict(material, suffix: str = "") -> dict:
    """The shadebench BSDF of ``material`` (``suffix='_pb'``: the physically based one)."""
    return {"type": f"shadebench_{material.model}{suffix}", "ka": material.ka, "ks": material.ks,
            "n": material.n, "kd_r": material.kd[0], "kd_g": material.kd[1], "kd_b": material.kd[2]}


def _mesh(mi, name, mesh, material, texture=None, bsdf_suffix: str = ""):
    props = mi.Properties()
    bsdf = bsdf_dict(material, bsdf_suffix)
    if texture is not None:
        if bsdf_suffix:
            raise ValueError(f"object {name}: a textured material has no physically based"
                             " (gi) BSDF; use the local, surface or aa reference")
        bsdf["kd"] = bitmap_texture(mi, texture)
    props["bsdf"] = mi.load_dict(bsdf)
    textured = texture is not None
    m = mi.Mesh(name, len(mesh.vertices), len(mesh.faces), props=props, has_vertex_normals=True,
                has_vertex_texcoords=textured)
    params = mi.traverse(m)
    params["vertex_positions"] = np.ravel(mesh.vertices).astype(np.float32)
    params["faces"] = np.ravel(mesh.faces).astype(np.uint32)
    params["vertex_normals"] = np.ravel(mesh.normals).astype(np.float32)
    if textured:
        params["vertex_texcoords"] = np.ravel(mesh.uvs).astype(np.float32)
    params.update()
    return m


def bitmap_texture(mi, texture: dict) -> dict:
    """Mitsuba's ``bitmap`` texture of the same texels (row 0 at ``v = 0``, as
    :mod:`shadebench.core.textures`), ``raw`` (linear, no colour conversion), the same filter
    and wrap mode."""
    return {"type": "bitmap", "data": mi.TensorXf(texture_array(texture)), "raw": True,
            "filter_type": texture["filter"], "wrap_mode": texture["wrap"]}


def scene_dict(mi, spec, meshes, spp: int = 1, bsdf_suffix: str = "") -> dict:
    """The Mitsuba scene dict of ``spec`` with its ``meshes`` (see the module docstring);
    ``spp`` must be a square, ``bsdf_suffix`` selects the BSDF variant (``'_pb'``: physically
    based)."""
    k = math.isqrt(spp)
    if spp < 1 or k * k != spp:
        raise ValueError(f"spp must be a square (1, 4, 9, ...), got {spp}")
    cam = spec.camera
    width, height = spec.resolution
    d = {
        "type": "scene",
        "integrator": {"type": "shadebench_local", "ambient_r": spec.ambient[0],
                       "ambient_g": spec.ambient[1], "ambient_b": spec.ambient[2]},
        "sensor": {
            "type": "perspective", "fov": cam.fov_x, "fov_axis": "x", "near_clip": NEAR_CLIP,
            "to_world": mi.ScalarTransform4f().look_at(origin=list(cam.origin),
                                                       target=list(cam.target), up=list(cam.up)),
            "sampler": {"type": "stratified", "sample_count": spp, "jitter": False},
            "film": {"type": "hdrfilm", "width": width, "height": height,
                     "rfilter": {"type": "box"}, "pixel_format": "rgba",
                     "component_format": "float32"},
        },
    }
    for i, (obj, mesh) in enumerate(zip(spec.objects, meshes)):
        d[f"object_{i}"] = _mesh(mi, f"object_{i}", mesh, obj.material, obj.texture, bsdf_suffix)
    for i, lt in enumerate(spec.lights):
        rgb = {"type": "rgb", "value": list(lt.intensity)}
        if lt.kind == "point":
            d[f"light_{i}"] = {"type": "point", "position": list(lt.vector), "intensity": rgb}
        else:
            d[f"light_{i}"] = {"type": "directional", "direction": list(lt.vector),
                               "irradiance": rgb}
    return d
