"""The fixed scene corpus. One spec per scene; ``quick`` variants lower the resolution.

Scenes and what they exercise:

- ``sphere-low|med|high``: icospheres of 80 / 1 280 / 20 480 triangles (the thesis's
  "medium-detail test objects" sit in between), Phong material, a point light.
- ``torus`` (Blinn, directional light), ``cylinder`` (caps with hard edges: split vertex
  normals; point + directional light), ``bumpy`` (smooth-noise displaced sphere: varying
  curvature).
- ``colours``: seven low-poly spheres, white, yellow, violet, red, green, blue, cyan, as
  linear RGB of equal maximum 0.8 (the Mach-band table, thesis chapter 6).
- ``exponents``, ``exponents-blinn``: spheres with n = 5, 30, 100, 300, 1000, Phong and
  Blinn materials (chapter 2).
- ``near``: a long cylinder receding from the camera, depth ratio >= 4 within its side
  triangles (perspective-correct interpolation, chapter 4).
- Textured (chapter 4; ``provides`` ``texture``), each with a ``nearest`` and a ``bilinear``
  version: ``checker-plane[-bilinear]`` (a ground plane of two triangles receding to a depth
  ratio >= 20, a checkerboard: the classic case where affine mapping breaks),
  ``textured-cube[-nearest]`` (a cube seen from close by, large faces at grazing angles, the
  photo-like ``pattern`` texture), ``textured-sphere[-nearest]`` (a latitude-longitude sphere
  with the ``pattern`` texture).
"""
from __future__ import annotations

import dataclasses

from shadebench.core.scenes import Camera, Light, Material, SceneError, SceneObject, SceneSpec, load_spec_file

DEFAULT_RESOLUTION = 512
QUICK_RESOLUTION = 128

COLOURS = {
    "white": (0.8, 0.8, 0.8), "yellow": (0.8, 0.8, 0.0), "violet": (0.4, 0.0, 0.8),
    "red": (0.8, 0.0, 0.0), "green": (0.0, 0.8, 0.0), "blue": (0.0, 0.0, 0.8),
    "cyan": (0.0, 0.8, 0.8),
}
EXPONENTS = (5, 30, 100, 300, 1000)


def _sphere(subdivisions: int) -> SceneSpec:
    faces = 20 * 4 ** subdivisions
    label = {1: "low", 3: "med", 5: "high"}[subdivisions]
    return SceneSpec(
        name=f"sphere-{label}",
        description=f"icosphere, {faces} triangles, Phong n=30, point light",
        objects=(SceneObject({"kind": "icosphere", "subdivisions": subdivisions},
                             Material("phong", ka=0.1, kd=(0.75, 0.6, 0.5), ks=0.5, n=30)),),
        lights=(Light("point", (2.5, 3.0, 3.5), (28.0, 28.0, 28.0)),),
        camera=Camera((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0),
        ambient=(1.0, 1.0, 1.0))


def _build() -> dict[str, SceneSpec]:
    scenes = [_sphere(1), _sphere(3), _sphere(5)]
    scenes.append(SceneSpec(
        name="torus", description="torus 48x24 sections, Blinn n=60, directional light",
        objects=(SceneObject({"kind": "torus", "major_radius": 1.0, "minor_radius": 0.4,
                              "major_sections": 48, "minor_sections": 24},
                             Material("blinn", ka=0.1, kd=(0.5, 0.65, 0.8), ks=0.6, n=60),
                             {"rotate_deg": (-60.0, 0.0, 15.0)}),),
        lights=(Light("directional", (-1.0, -1.5, -1.0), (1.4, 1.35, 1.3)),),
        camera=Camera((0.0, 0.3, 4.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0)))
    scenes.append(SceneSpec(
        name="cylinder", description="capped cylinder (hard edges, split normals), Blinn n=20,"
                                     " point + directional light",
        objects=(SceneObject({"kind": "cylinder", "radius": 0.8, "height": 1.8, "sections": 32,
                              "crease_deg": 45.0},
                             Material("blinn", ka=0.1, kd=(0.7, 0.7, 0.55), ks=0.4, n=20),
                             {"rotate_deg": (-55.0, 25.0, 0.0)}),),
        lights=(Light("point", (-2.0, 2.5, 3.0), (18.0, 18.0, 18.0)),
                Light("directional", (1.0, -0.3, -1.0), (0.5, 0.5, 0.6))),
        camera=Camera((0.0, 0.0, 4.5), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0)))
    scenes.append(SceneSpec(
        name="bumpy", description="sphere displaced by smooth noise (5 120 triangles),"
                                  " Phong n=40, point light",
        objects=(SceneObject({"kind": "bumpy", "subdivisions": 4, "amplitude": 0.12, "seed": 7},
                             Material("phong", ka=0.1, kd=(0.6, 0.7, 0.6), ks=0.5, n=40)),),
        lights=(Light("point", (3.0, 2.0, 3.5), (26.0, 26.0, 26.0)),),
        camera=Camera((0.0, 0.0, 4.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0)))
    colour_objects = []
    for i, (name, kd) in enumerate(COLOURS.items()):
        row, col = divmod(i, 4)
        x = (col - 1.5) * 1.15 if row == 0 else (col - 1.0) * 1.15
        colour_objects.append(SceneObject(
            {"kind": "icosphere", "subdivisions": 1, "radius": 0.5},
            Material("blinn", ka=0.1, kd=kd, ks=0.3, n=20),
            {"translate": (x, 0.62 - 1.24 * row, 0.0)}))
    scenes.append(SceneSpec(
        name="colours", description="seven 80-triangle spheres: " + ", ".join(COLOURS)
                                    + "; Blinn n=20, directional light",
        objects=tuple(colour_objects),
        lights=(Light("directional", (-0.6, -0.5, -1.0), (1.2, 1.2, 1.2)),),
        camera=Camera((0.0, 0.0, 6.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0)))
    exponent_objects = []
    for i, n in enumerate(EXPONENTS):
        row, col = divmod(i, 3)
        x = (col - 1.0) * 1.3 if row == 0 else (col - 0.5) * 1.3
        exponent_objects.append(SceneObject(
            {"kind": "icosphere", "subdivisions": 3, "radius": 0.6},
            Material("phong", ka=0.1, kd=(0.55, 0.55, 0.7), ks=0.6, n=n),
            {"translate": (x, 0.68 - 1.36 * row, 0.0)}))
    scenes.append(SceneSpec(
        name="exponents", description="five 1 280-triangle spheres, Phong n = "
                                      + ", ".join(map(str, EXPONENTS)) + "; point + directional",
        objects=tuple(exponent_objects),
        lights=(Light("point", (0.0, 2.0, 5.0), (30.0, 30.0, 30.0)),
                Light("directional", (1.0, -1.0, -0.5), (0.3, 0.3, 0.3))),
        camera=Camera((0.0, 0.0, 5.5), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0)))
    blinn_objects = tuple(dataclasses.replace(o, material=dataclasses.replace(o.material, model="blinn"))
                          for o in exponent_objects)
    scenes.append(dataclasses.replace(
        scenes[-1], name="exponents-blinn", objects=blinn_objects,
        description=scenes[-1].description.replace("Phong n", "Blinn n")))
    scenes.append(SceneSpec(
        name="near", description="long cylinder receding from a close camera (depth ratio"
                                 " ~7 within side triangles), Blinn n=40, point light",
        objects=(SceneObject({"kind": "cylinder", "radius": 0.5, "height": 8.0, "sections": 24,
                              "crease_deg": 45.0},
                             Material("blinn", ka=0.1, kd=(0.7, 0.55, 0.45), ks=0.5, n=40),
                             {"translate": (0.0, 0.0, -5.0)}),),
        lights=(Light("point", (0.8, 1.5, -2.0), (5.0, 5.0, 5.0)),),
        camera=Camera((0.0, 0.9, 0.0), (0.0, 0.2, -5.0), (0.0, 1.0, 0.0), 60.0)))
    scenes += _textured()
    return {s.name: s for s in scenes}


def _textured() -> list[SceneSpec]:
    def both(spec: SceneSpec, other_name: str, other_filter: str) -> list[SceneSpec]:
        obj = spec.objects[0]
        tex = dict(obj.texture, filter=other_filter)
        other = dataclasses.replace(
            spec, name=other_name, objects=(dataclasses.replace(obj, texture=tex),),
            description=spec.description.replace(obj.texture["filter"], other_filter))
        return [spec, other]

    plane = SceneSpec(
        name="checker-plane", description="ground plane of 2 triangles receding to depth ratio"
                                          " > 20, 8x8 checker tiled 4x4, nearest, Phong n=20",
        objects=(SceneObject({"kind": "plane", "width": 6.0, "depth": 30.0, "uv_scale": 4.0},
                             Material("phong", ka=0.25, kd=(1.0, 1.0, 1.0), ks=0.15, n=20),
                             {"translate": (0.0, 0.0, -0.4)},
                             texture={"source": "checker", "size": 512, "checks": 8,
                                      "filter": "nearest", "wrap": "repeat"}),),
        lights=(Light("point", (0.5, 2.5, -3.0), (14.0, 14.0, 14.0)),),
        camera=Camera((0.0, 0.7, 0.0), (0.0, 0.25, -6.0), (0.0, 1.0, 0.0), 60.0))
    cube = SceneSpec(
        name="textured-cube", description="cube seen from close by (large faces at grazing"
                                          " angles), photo-like pattern, bilinear, Blinn n=30",
        objects=(SceneObject({"kind": "box", "size": 1.6},
                             Material("blinn", ka=0.2, kd=(1.0, 1.0, 1.0), ks=0.2, n=30),
                             {"rotate_deg": (-25.0, 50.0, 0.0)},
                             texture={"source": "pattern", "size": 256, "seed": 3,
                                      "filter": "bilinear", "wrap": "repeat"}),),
        lights=(Light("point", (1.5, 2.5, 3.0), (16.0, 16.0, 16.0)),
                Light("directional", (-1.0, -0.2, -0.6), (0.4, 0.4, 0.4))),
        camera=Camera((0.0, 0.0, 2.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 75.0))
    sphere = SceneSpec(
        name="textured-sphere", description="latitude-longitude sphere 16x32, photo-like"
                                            " pattern tiled 2x, bilinear, Phong n=30",
        objects=(SceneObject({"kind": "uvsphere", "rings": 16, "segments": 32, "uv_scale": 2.0},
                             Material("phong", ka=0.2, kd=(1.0, 1.0, 1.0), ks=0.3, n=30),
                             {"rotate_deg": (20.0, -30.0, 0.0)},
                             texture={"source": "pattern", "size": 256, "seed": 5,
                                      "filter": "bilinear", "wrap": "repeat"}),),
        lights=(Light("point", (2.5, 3.0, 3.5), (28.0, 28.0, 28.0)),),
        camera=Camera((0.0, 0.0, 3.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 45.0))
    return (both(plane, "checker-plane-bilinear", "bilinear")
            + both(cube, "textured-cube-nearest", "nearest")
            + both(sphere, "textured-sphere-nearest", "nearest"))


CORPUS: dict[str, SceneSpec] = _build()


def get_scene(name_or_path: str, quick: bool = False) -> SceneSpec:
    """A corpus scene by name, or a scene spec JSON file by path."""
    if name_or_path in CORPUS:
        spec = CORPUS[name_or_path]
    elif name_or_path.endswith(".json"):
        spec = load_spec_file(name_or_path)
    else:
        raise SceneError(f"unknown scene {name_or_path!r}; known: {', '.join(CORPUS)}"
                         " (or give a path to a scene .json file)")
    if quick:
        spec = spec.with_resolution(QUICK_RESOLUTION)
    return spec


def scene_names() -> list[str]:
    """The names of the corpus scenes, in corpus order."""
    return list(CORPUS)


# Scene tags: properties of corpus scenes that claims select by (READINGS.md R6), kept beside
# the specs and out of them (a tag is not part of what is rendered, so not of the spec's hash).
TAGS: dict[str, tuple[str, ...]] = {
    # the thesis's "medium-detail test objects": between the 80- and 20 480-triangle spheres
    "medium-detail": ("sphere-med", "bumpy", "torus"),
    # single shaded objects whose material has n >= 30 (the structure-adaptive claims' scope)
    "n>=30": ("sphere-low", "sphere-med", "sphere-high", "bumpy", "torus"),
    # the chapter-2 speed claims' scenes, drawn on the render venue and the GLSL venue
    "chapter-2 speed": ("exponents", "exponents-blinn", "sphere-low", "sphere-med", "sphere-high"),
}


def tagged(tag: str) -> tuple[str, ...]:
    """The corpus scenes carrying ``tag`` (:data:`TAGS`), in the tag's order."""
    if tag not in TAGS:
        raise SceneError(f"unknown scene tag {tag!r}; known: {', '.join(TAGS)}")
    missing = [n for n in TAGS[tag] if n not in CORPUS]
    if missing:
        raise SceneError(f"scene tag {tag!r} names scenes not in the corpus: {', '.join(missing)}")
    return TAGS[tag]
