"""Scene specifications: pure data, validated, with a stable content hash.

A :class:`SceneSpec` is everything both renderers need to know about a scene: objects
(a geometry recipe or a mesh file, a transform, a Phong or Blinn material), lights, the
ambient light, the camera and the resolution. Nothing about a scene is written twice:
the rasteriser (``renderer``) and the Mitsuba translation (``references``) read the same
spec. ``spec.hash`` keys every cache (references, results).

The illumination model both renderers evaluate (per RGB channel)::

    I = ka * kd * A + sum_l E_l * (kd * max(N.L, 0) + ks * s^n * [N.L > 0])

with ``s = max(V.R, 0)`` (material ``phong``) or ``s = max(N.H, 0)`` (``blinn``),
``E_l = intensity / d^2`` for point lights (inverse-square falloff) and
``E_l = irradiance`` for directional lights.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from shadebench.core.textures import TextureError, file_bytes, validate_texture


NEAR_CLIP = 1e-2  # the camera near clip plane: Mitsuba's default near_clip; both renderers use it


class SceneError(ValueError):
    """A scene spec, or a file it names, is invalid. The message names the field."""


def _vec3(value, where: str) -> tuple[float, float, float]:
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise SceneError(f"{where}: expected 3 numbers, got {value!r}") from None
    if len(out) != 3 or not all(math.isfinite(v) for v in out):
        raise SceneError(f"{where}: expected 3 finite numbers, got {value!r}")
    return out


@dataclass(frozen=True)
class Material:
    """Phong (``V.R``) or Blinn (``N.H``) material: ``ka, kd (rgb), ks, n``."""
    model: str = "phong"
    ka: float = 0.1
    kd: tuple = (0.7, 0.7, 0.7)
    ks: float = 0.5
    n: float = 30.0

    def validate(self, where: str) -> "Material":
        if self.model not in ("phong", "blinn"):
            raise SceneError(f"{where}.model: must be 'phong' or 'blinn', got {self.model!r}")
        kd = _vec3(self.kd, f"{where}.kd")
        for name in ("ka", "ks", "n"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise SceneError(f"{where}.{name}: expected a finite number, got {v!r}")
        if self.n <= 0:
            raise SceneError(f"{where}.n: the specular exponent must be positive, got {self.n!r}")
        if self.ka < 0 or self.ks < 0 or min(kd) < 0:
            raise SceneError(f"{where}: ka, kd, ks must be non-negative")
        return dataclasses.replace(self, kd=kd, ka=float(self.ka), ks=float(self.ks),
                                   n=float(self.n))


@dataclass(frozen=True)
class Light:
    """``point`` (``position``, radiant ``intensity``, inverse-square falloff) or
    ``directional`` (``direction`` the light travels in, ``intensity`` = irradiance)."""
    kind: str
    vector: tuple  # position (point) or direction of travel (directional)
    intensity: tuple

    def validate(self, where: str) -> "Light":
        if self.kind not in ("point", "directional"):
            raise SceneError(f"{where}.kind: must be 'point' or 'directional', got {self.kind!r}")
        vec = _vec3(self.vector, f"{where}.vector")
        if self.kind == "directional" and sum(v * v for v in vec) == 0:
            raise SceneError(f"{where}.vector: a direction must not be zero")
        rgb = _vec3(self.intensity, f"{where}.intensity")
        if min(rgb) < 0:
            raise SceneError(f"{where}.intensity: must be non-negative, got {rgb}")
        return dataclasses.replace(self, vector=vec, intensity=rgb)


@dataclass(frozen=True)
class Camera:
    """Pinhole camera: ``origin``, ``target``, ``up``, horizontal field of view in degrees."""
    origin: tuple = (0.0, 0.0, 4.0)
    target: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 1.0, 0.0)
    fov_x: float = 40.0

    def validate(self, where: str) -> "Camera":
        o, t, u = (_vec3(getattr(self, k), f"{where}.{k}") for k in ("origin", "target", "up"))
        if o == t:
            raise SceneError(f"{where}: origin and target coincide")
        if not 0 < self.fov_x < 180:
            raise SceneError(f"{where}.fov_x: must be in (0, 180) degrees, got {self.fov_x!r}")
        return dataclasses.replace(self, origin=o, target=t, up=u, fov_x=float(self.fov_x))


@dataclass(frozen=True)
class SceneObject:
    """A mesh from a recipe (``geometry['kind']`` in :data:`evaluation.geometry.RECIPES`)
    or a file (``{'kind': 'mesh', 'path': ...}``), placed by ``transform``
    (``scale``, ``rotate_deg`` = xyz Euler angles applied x then y then z, ``translate``)."""
    geometry: dict
    material: Material = field(default_factory=Material)
    transform: dict = field(default_factory=dict)
    texture: dict | None = None  # see shadebench.core.textures; diffuse reflectance kd * T(u, v)


@dataclass(frozen=True)
class SceneSpec:
    """A scene: ``objects``, ``lights``, ``camera``, ``ambient`` and ``resolution``
    (width, height), validated on construction (:class:`SceneError` names the field).
    ``hash`` keys the caches (canonical JSON plus the bytes of mesh and texture files)."""
    name: str
    description: str
    objects: tuple
    lights: tuple
    camera: Camera = field(default_factory=Camera)
    ambient: tuple = (1.0, 1.0, 1.0)
    resolution: tuple = (512, 512)

    def __post_init__(self):
        where = f"scene {self.name!r}"
        if not self.objects:
            raise SceneError(f"{where}.objects: a scene needs at least one object")
        if not self.lights:
            raise SceneError(f"{where}.lights: a scene needs at least one light")
        objs = []
        for i, ob in enumerate(self.objects):
            w = f"{where}.objects[{i}]"
            if not isinstance(ob.geometry, dict) or "kind" not in ob.geometry:
                raise SceneError(f"{w}.geometry: needs a 'kind', got {ob.geometry!r}")
            unknown = set(ob.transform) - {"scale", "rotate_deg", "translate"}
            if unknown:
                raise SceneError(f"{w}.transform: unknown keys {sorted(unknown)}")
            tex = None if ob.texture is None else validate_texture(ob.texture, f"{w}.texture")
            objs.append(dataclasses.replace(ob, material=ob.material.validate(f"{w}.material"),
                                            texture=tex))
        object.__setattr__(self, "objects", tuple(objs))
        object.__setattr__(self, "lights", tuple(
            lt.validate(f"{where}.lights[{i}]") for i, lt in enumerate(self.lights)))
        object.__setattr__(self, "camera", self.camera.validate(f"{where}.camera"))
        object.__setattr__(self, "ambient", _vec3(self.ambient, f"{where}.ambient"))
        res = tuple(self.resolution)
        if len(res) != 2 or not all(isinstance(r, int) and 1 <= r <= 16384 for r in res):
            raise SceneError(f"{where}.resolution: expected (width, height) in 1..16384, got {res!r}")
        object.__setattr__(self, "resolution", res)

    @property
    def provides(self) -> frozenset:
        """What the scene has, for methods' ``needs``: ``mesh``, ``specular`` (some
        ``ks > 0``), the material models (``phong``, ``blinn``)."""
        has = {"mesh"} | {ob.material.model for ob in self.objects}
        if any(ob.material.ks > 0 for ob in self.objects):
            has.add("specular")
        if any(ob.texture is not None for ob in self.objects):
            has.add("texture")
        return frozenset(has)

    # -- data ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        for o in d["objects"]:  # untextured objects keep the hash they had before textures
            if o.get("texture") is None:
                o.pop("texture", None)
        return d

    @property
    def hash(self) -> str:
        """sha256 of the canonical JSON of the spec, plus the bytes of any mesh file."""
        h = hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode())
        for ob in self.objects:
            if ob.geometry.get("kind") == "mesh":
                path = Path(ob.geometry["path"])
                try:
                    h.update(path.read_bytes())
                except OSError as e:
                    raise SceneError(f"scene {self.name!r}: mesh file {path}: {e.strerror}") from None
            if ob.texture is not None:
                h.update(file_bytes(ob.texture, f"scene {self.name!r} texture"))
        return h.hexdigest()[:16]

    def with_resolution(self, width: int, height: int | None = None) -> "SceneSpec":
        return dataclasses.replace(self, resolution=(int(width), int(height or width)))


def spec_from_dict(data: dict, source: str = "<dict>") -> SceneSpec:
    """Build a spec from JSON-like data (as written by ``shadebench scene NAME --json``)."""
    try:
        objects = tuple(SceneObject(geometry=dict(o["geometry"]),
                                    material=Material(**o.get("material", {})),
                                    transform=dict(o.get("transform", {})),
                                    texture=o.get("texture"))
                        for o in data["objects"])
        lights = tuple(Light(**lt) for lt in data["lights"])
        camera = Camera(**data.get("camera", {}))
        return SceneSpec(name=data["name"], description=data.get("description", ""),
                         objects=objects, lights=lights, camera=camera,
                         ambient=tuple(data.get("ambient", (1.0, 1.0, 1.0))),
                         resolution=tuple(data.get("resolution", (512, 512))))
    except (SceneError, TextureError) as e:
        raise SceneError(f"{source}: {e}") from None
    except (KeyError, TypeError, AttributeError, ValueError) as e:
        raise SceneError(f"{source}: malformed scene spec ({type(e).__name__}: {e})") from None


def load_spec_file(path: str | Path) -> SceneSpec:
    """Read a scene spec from JSON file ``path``; relative mesh and texture paths are
    resolved against the file's directory. Raises :class:`SceneError` on unreadable or
    malformed input."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as e:
        raise SceneError(f"{path}: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise SceneError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(data, dict):
        raise SceneError(f"{path}: expected a JSON object (a scene spec), got {type(data).__name__}")
    # mesh paths in a spec file are relative to the file
    objects = data.get("objects", [])
    for o in objects if isinstance(objects, list) else []:
        g = o.get("geometry", {}) if isinstance(o, dict) else {}
        if isinstance(g, dict) and g.get("kind") == "mesh" and isinstance(g.get("path"), str) \
                and not Path(g["path"]).is_absolute():
            g["path"] = str((path.parent / g["path"]).resolve())
        t = o.get("texture")
        if isinstance(t, dict) and "path" in t and not Path(str(t["path"])).is_absolute():
            t["path"] = str((path.parent / str(t["path"])).resolve())
    return spec_from_dict(data, source=str(path))
