"""The 2-D corpus of chapter 5 (thesis section L): primitive sets as declarative, hashed specs.

A :class:`PrimitiveSet` is pure data (a name, a kind, a frame, a recipe); :meth:`build`
turns it into validated float64 arrays, the same arrays for the exact-coverage reference
(:mod:`shadebench.references.coverage`) and for every rasteriser
(:mod:`shadebench.renderer.methods.line_family` and its siblings). ``spec.hash`` keys the caches.

Conventions (shared by reference and methods):

- pixel ``(x, y)`` is the unit square ``[x - 1/2, x + 1/2] x [y - 1/2, y + 1/2]``: pixel
  centres at integers (scikit-image's convention); the frame of ``W x H`` pixels is the box
  ``[-1/2, W - 1/2] x [-1/2, H - 1/2]``;
- a line of width ``w`` is the rectangle of width ``w`` around the segment, flat caps (a
  zero-length line is empty); a circle of radius ``r`` is the annulus
  ``r - w/2 <= |p - c| <= r + w/2`` (inner radius clipped at 0); a conic arc is the band of
  width ``w`` around the arc, flat caps; a triangle set is the union of its triangles.

Bad input has a defined behaviour: end points outside the frame are clipped to it
(Liang-Barsky, float64), a line entirely outside or of zero length is empty, and non-finite
values, non-positive widths, negative radii and degenerate conics raise
:class:`PrimitiveError` naming the set, the field and the value.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shadebench.core.scenes import SceneError


class PrimitiveError(SceneError):
    """A primitive set or one of its primitives is invalid; the message names the field."""


KINDS = ("line", "circle", "conic", "triangles")
FAR = 4  # circles, conics and triangles must lie within FAR x the frame size of the origin
# (lines are clipped to the frame instead): bounds the work of every method and reference


# ------------------------------------------------------------------------------- conics
@dataclass(frozen=True)
class ConicArc:
    """A second-order curve arc, kept parametric (for the reference polyline) and in the
    general form ``a11 x^2 + a22 y^2 + 2 a12 xy + 2 a13 x + 2 a23 y + a33 = 0`` (for L8).

    ``type``: ``ellipse`` (centre, semi-axes ``a, b``, rotation; the whole curve),
    ``hyperbola`` (one branch ``(a cosh t, b sinh t)`` rotated and moved, ``t0 <= t <= t1``)
    or ``parabola`` (a quadratic Bezier arc ``p0, p1, p2``: always a parabola)."""
    type: str
    params: tuple

    def coefficients(self) -> np.ndarray:
        """(a11, a22, a12, a13, a23, a33) of the implicit form, normalised to max |a| = 1."""
        if self.type in ("ellipse", "hyperbola"):
            cx, cy, a, b, th = self.params[:5]
            s = 1.0 if self.type == "ellipse" else -1.0
            c, sn = math.cos(math.radians(th)), math.sin(math.radians(th))
            # u = c (x-cx) + s (y-cy), v = -s (x-cx) + c (y-cy); u^2/a^2 +- v^2/b^2 - 1
            A, B = 1 / a**2, s / b**2
            a11 = A * c * c + B * sn * sn
            a22 = A * sn * sn + B * c * c
            a12 = (A - B) * c * sn
            a13 = -(a11 * cx + a12 * cy)
            a23 = -(a12 * cx + a22 * cy)
            a33 = a11 * cx * cx + a22 * cy * cy + 2 * a12 * cx * cy - 1.0
            out = np.array([a11, a22, a12, a13, a23, a33])
        else:  # implicit form of the Bezier parabola by implicitisation of B(t)
            (x0, y0), (x1, y1), (x2, y2) = np.array(self.params, float).reshape(3, 2)
            # barycentric (u, v) of p in the control triangle; curve: v^2 = 4 u w, w = 1-u-v
            # with p = u p0 + v p1 + w p2  (t: u=(1-t)^2, v=2t(1-t), w=t^2)
            M = np.array([[x0 - x2, x1 - x2], [y0 - y2, y1 - y2]])
            Mi = np.linalg.inv(M)
            # u = Mi[0].(p - p2), v = Mi[1].(p - p2): linear forms lu, lv (coeffs x, y, 1)
            lu = np.array([Mi[0, 0], Mi[0, 1], -(Mi[0] @ [x2, y2])])
            lv = np.array([Mi[1, 0], Mi[1, 1], -(Mi[1] @ [x2, y2])])
            lw = np.array([-lu[0] - lv[0], -lu[1] - lv[1], 1 - lu[2] - lv[2]])
            Q = np.outer(lv, lv) - 2 * (np.outer(lu, lw) + np.outer(lw, lu))
            out = np.array([Q[0, 0], Q[1, 1], Q[0, 1], Q[0, 2], Q[1, 2], Q[2, 2]])
        return out / np.abs(out).max()

    def polyline(self, max_step: float = 0.05) -> np.ndarray:
        """Points of the arc, consecutive points at most ``max_step`` px apart (float64)."""
        n = int(min(200_000, max(64, math.ceil(self.length_bound() / max_step))))
        if self.type == "ellipse":
            cx, cy, a, b, th = self.params
            t = np.linspace(0, 2 * math.pi, n + 1)
            u, v = a * np.cos(t), b * np.sin(t)
        elif self.type == "hyperbola":
            cx, cy, a, b, th, t0, t1 = self.params
            t = np.linspace(t0, t1, n + 1)
            u, v = a * np.cosh(t), b * np.sinh(t)
        else:
            p = np.array(self.params, float).reshape(3, 2)
            t = np.linspace(0, 1, n + 1)[:, None]
            return (1 - t) ** 2 * p[0] + 2 * t * (1 - t) * p[1] + t ** 2 * p[2]
        c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
        return np.stack([cx + c * u - s * v, cy + s * u + c * v], axis=1)

    def length_bound(self) -> float:
        if self.type == "ellipse":
            return 2 * math.pi * max(self.params[2], self.params[3])
        if self.type == "hyperbola":
            a, b, t0, t1 = self.params[2], self.params[3], self.params[5], self.params[6]
            return (abs(t1 - t0)) * math.hypot(a, b) * math.cosh(max(abs(t0), abs(t1)))
        p = np.array(self.params, float).reshape(3, 2)
        return float(np.linalg.norm(p[1] - p[0]) + np.linalg.norm(p[2] - p[1]))

    def to_dict(self) -> dict:
        return {"type": self.type, "params": list(self.params)}


def conic_from(d, where: str) -> ConicArc:
    """Parse ``{'type': ..., 'params': [...]}`` into a validated :class:`ConicArc`.

    ``where`` names the entry in error messages; a wrong type or parameter count, a
    non-finite value, a non-positive semi-axis or collinear parabola control points raise
    :class:`PrimitiveError`."""
    if not isinstance(d, dict) or "type" not in d or "params" not in d:
        raise PrimitiveError(f"{where}: expected {{'type': ..., 'params': [...]}}, got {d!r}")
    kind = d["type"]
    nparams = {"ellipse": 5, "hyperbola": 7, "parabola": 6}
    if kind not in nparams:
        raise PrimitiveError(f"{where}.type: must be ellipse, hyperbola or parabola, got {kind!r}")
    try:
        params = tuple(float(v) for v in d["params"])
    except (TypeError, ValueError):
        raise PrimitiveError(f"{where}.params: expected numbers, got {d['params']!r}") from None
    if len(params) != nparams[kind]:
        raise PrimitiveError(f"{where}.params: {kind} takes {nparams[kind]} numbers, got {len(params)}")
    bad = [i for i, v in enumerate(params) if not math.isfinite(v)]
    if bad:
        raise PrimitiveError(f"{where}.params[{bad[0]}]: non-finite value {params[bad[0]]!r}")
    if kind in ("ellipse", "hyperbola"):
        for i, name in ((2, "a"), (3, "b")):
            if params[i] <= 0:
                raise PrimitiveError(f"{where}.params[{i}] ({name}): degenerate {kind}, semi-axis"
                                     f" must be > 0, got {params[i]!r}")
        if kind == "hyperbola" and not params[5] < params[6]:
            raise PrimitiveError(f"{where}.params[5:7] (t0, t1): need t0 < t1, got {params[5:7]}")
        if kind == "hyperbola" and max(abs(params[5]), abs(params[6])) > 20:
            raise PrimitiveError(f"{where}.params[5:7] (t0, t1): |t| <= 20 expected, got {params[5:7]}")
    else:
        p = np.array(params).reshape(3, 2)
        cross = (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[1, 1] - p[0, 1]) * (p[2, 0] - p[0, 0])
        if abs(cross) < 1e-9 * max(1.0, float(np.abs(p).max())) ** 2:
            raise PrimitiveError(f"{where}.params: degenerate parabola, control points collinear"
                                 f" ({params})")
    return ConicArc(kind, params)


# ------------------------------------------------------------------------------- validation
def _finite_array(values, cols: int, names: tuple, where: str) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise PrimitiveError(f"{where}: expected rows of {cols} numbers") from None
    if arr.size == 0:
        return arr.reshape(0, cols)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise PrimitiveError(f"{where}: expected rows of {cols} numbers ({', '.join(names)}),"
                             f" got shape {arr.shape}")
    bad = np.argwhere(~np.isfinite(arr))
    if len(bad):
        i, j = bad[0]
        raise PrimitiveError(f"{where}[{i}].{names[j]}: non-finite value {arr[i, j]!r}")
    return arr


def clip_segment(x0, y0, x1, y1, box) -> tuple | None:
    """Liang-Barsky clip of one segment to ``box = (xmin, ymin, xmax, ymax)``; None if outside."""
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = 0.0, 1.0
    for p, q in ((-dx, x0 - box[0]), (dx, box[2] - x0), (-dy, y0 - box[1]), (dy, box[3] - y0)):
        if p == 0:
            if q < 0:
                return None
        else:
            r = q / p
            if p < 0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
    if t0 > t1:
        return None
    return (x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy)


@dataclass
class Primitives:
    """The built arrays of a set (float64). ``lines`` (N, 4) ``x0 y0 x1 y1`` clipped to the
    frame, ``circles`` (N, 3) ``cx cy r``, ``conics`` a list of :class:`ConicArc`,
    ``triangles`` (T, 3, 2) screen vertices with ``intensities`` (T, 3); ``dropped``: how
    many lines clipping or zero length emptied (their exact coverage in the frame is 0, so
    leaving them out changes no score; the count is reported)."""
    kind: str
    width: float
    resolution: tuple
    lines: np.ndarray = None
    circles: np.ndarray = None
    conics: list = None
    triangles: np.ndarray = None
    intensities: np.ndarray = None
    dropped: int = 0

    @property
    def count(self) -> int:
        return {"line": lambda: len(self.lines), "circle": lambda: len(self.circles),
                "conic": lambda: len(self.conics), "triangles": lambda: len(self.triangles)}[self.kind]()

    @property
    def frame_box(self) -> tuple:
        W, H = self.resolution
        return (-0.5, -0.5, W - 0.5, H - 0.5)


# ------------------------------------------------------------------------------- recipes
def _star(r, W, H):
    n = int(r["directions"])
    angles = set(np.round(np.linspace(0, 360, n, endpoint=False), 9).tolist())
    angles |= {45.0 * k for k in range(8)}  # axis-aligned lines and exact diagonals
    for k in range(4):  # slopes 1/2 and 2 in every octant (rational: ties in Bresenham)
        for a in (math.degrees(math.atan2(1, 2)), math.degrees(math.atan2(2, 1))):
            angles.add(round(90.0 * k + a, 9))
    cx, cy, L = float(r["cx"]), float(r["cy"]), float(r["length"])
    rows = []
    for a in sorted(angles):
        t = math.radians(a)
        rows.append((cx, cy, round(cx + L * math.cos(t), 6), round(cy + L * math.sin(t), 6)))
    return np.array(rows)


def _random_lines(r, W, H):
    g = np.random.default_rng(int(r["seed"]))
    n = int(r["count"])
    L = np.exp(g.uniform(math.log(r["min_length"]), math.log(r["max_length"]), n))
    t = g.uniform(0, 2 * math.pi, n)
    dx, dy = L * np.cos(t), L * np.sin(t)
    x0 = g.uniform(np.maximum(0, -dx), np.minimum(W - 1, W - 1 - dx))
    y0 = g.uniform(np.maximum(0, -dy), np.minimum(H - 1, H - 1 - dy))
    return np.stack([x0, y0, x0 + dx, y0 + dy], axis=1)


def _random_circles(r, W, H):
    g = np.random.default_rng(int(r["seed"]))
    n = int(r["count"])
    rad = np.exp(g.uniform(math.log(r["min_radius"]), math.log(r["max_radius"]), n))
    cx = W / 2 + g.uniform(-0.5, 0.5, n) * np.maximum(0, W - 2 * rad - 4)
    cy = H / 2 + g.uniform(-0.5, 0.5, n) * np.maximum(0, H - 2 * rad - 4)
    return np.stack([cx, cy, rad], axis=1)


def _conic_corpus(r, W, H):
    g = np.random.default_rng(int(r["seed"]))
    s = float(r["scale"])
    out = []
    for th in (0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 120.0):
        for a, b in ((0.4 * s, 0.2 * s), (0.25 * s, 0.1 * s)):
            cx, cy = W / 2 + g.uniform(-0.5, 0.5), H / 2 + g.uniform(-0.5, 0.5)
            out.append({"type": "ellipse", "params": [cx, cy, a, b, th]})
    for th in (0.0, 30.0, 75.0):
        out.append({"type": "hyperbola", "params": [W / 2 + g.uniform(-0.5, 0.5), H / 2 + 0.3, 0.1 * s,
                                                    0.15 * s, th, -1.2, 1.2]})
    for k in range(6):
        p = g.uniform(0.1 * W, 0.9 * W, 6)
        out.append({"type": "parabola", "params": p.tolist()})
    return out


def _mesh_triangles(r, W, H):
    """Triangles of a corpus mesh, projected orthographically (x, y) to the frame,
    front faces only, with Lambert vertex intensities for a light along (-1, -1, 2)."""
    from shadebench.core.corpus import get_scene
    from shadebench.core.geometry import scene_meshes
    mesh = scene_meshes(get_scene(r["scene"]))[0]
    v = mesh.vertices.astype(np.float64)
    f = mesh.faces
    lo, hi = v[:, :2].min(0), v[:, :2].max(0)
    scale = float(r["fill"]) * min(W, H) / float((hi - lo).max())
    centre = (lo + hi) / 2
    xy = (v[:, :2] - centre) * scale * np.array([1.0, -1.0]) + np.array([(W - 1) / 2, (H - 1) / 2])
    if r.get("snap"):
        xy = np.round(xy * r["snap"]) / r["snap"]
    tri = v[f]
    nz = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, 2]
    keep = nz > 1e-12 * scale
    light = np.array([-1.0, -1.0, 2.0]) / math.sqrt(6)
    inten = np.clip(mesh.normals @ light, 0, 1) * 0.8 + 0.2
    return xy[f[keep]], inten[f[keep]]


@dataclass(frozen=True)
class PrimitiveSet:
    """A named 2-D test set of chapter 5: ``kind`` (line, circle, conic, triangles), frame
    ``resolution`` (W, H), primitive ``width`` and a ``recipe`` (explicit data or a generator).
    ``hash`` (of everything but the description) keys the caches; :meth:`build` validates it
    into :class:`Primitives` arrays."""
    name: str
    kind: str
    description: str
    resolution: tuple
    recipe: dict = field(default_factory=dict)
    width: float = 1.0

    @property
    def provides(self) -> tuple:
        return ("primitives", self.kind) + (("curve",) if self.kind in ("circle", "conic") else ())

    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind, "description": self.description,
                "resolution": list(self.resolution), "recipe": self.recipe, "width": self.width}

    @property
    def hash(self) -> str:
        raw = json.dumps({k: v for k, v in self.to_dict().items() if k != "description"},
                         sort_keys=True, default=str)
        return hashlib.sha256(raw.encode()).hexdigest()[:16]

    def build(self) -> Primitives:
        where = self.name
        if self.kind not in KINDS:
            raise PrimitiveError(f"{where}.kind: must be one of {KINDS}, got {self.kind!r}")
        try:
            W, H = (int(v) for v in self.resolution)
        except (TypeError, ValueError):
            raise PrimitiveError(f"{where}.resolution: expected [W, H], got {self.resolution!r}") from None
        if not (1 <= W <= 8192 and 1 <= H <= 8192):
            raise PrimitiveError(f"{where}.resolution: 1..8192 expected, got {self.resolution!r}")
        w = self.width
        if not isinstance(w, (int, float)) or not math.isfinite(w) or w <= 0 or w > 64:
            raise PrimitiveError(f"{where}.width: expected a finite width in (0, 64], got {w!r}")
        r = self.recipe
        gen = r.get("generator", "explicit")
        p = Primitives(self.kind, float(w), (W, H))
        if self.kind == "line":
            raw = {"star": _star, "random": _random_lines}.get(gen, lambda r, W, H: r.get("lines"))(r, W, H)
            arr = _finite_array(raw if raw is not None else [], 4, ("x0", "y0", "x1", "y1"), f"{where}.lines")
            box = p.frame_box
            kept = []
            for row in arr:
                with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
                    c = clip_segment(*row, box)
                if c is None or math.hypot(c[2] - c[0], c[3] - c[1]) < 1e-9:
                    p.dropped += 1  # empty inside the frame: exact coverage 0 as well
                else:
                    kept.append(c)
            p.lines = np.array(kept, dtype=np.float64).reshape(-1, 4)
        elif self.kind == "circle":
            raw = _random_circles(r, W, H) if gen == "random" else r.get("circles", [])
            arr = _finite_array(raw, 3, ("cx", "cy", "r"), f"{where}.circles")
            neg = np.flatnonzero(arr[:, 2] < 0) if len(arr) else []
            if len(neg):
                raise PrimitiveError(f"{where}.circles[{neg[0]}].r: negative radius {arr[neg[0], 2]!r}")
            lim = FAR * max(W, H)
            if len(arr) and np.abs(arr).max() > lim:
                i, j = (int(v) for v in np.argwhere(np.abs(arr) > lim)[0])
                raise PrimitiveError(f"{where}.circles[{i}].{('cx', 'cy', 'r')[j]}: |value| <= {lim}"
                                     f" ({FAR} x the frame) expected, got {arr[i, j]!r}")
            p.circles = arr
        elif self.kind == "conic":
            raw = _conic_corpus(r, W, H) if gen == "corpus" else r.get("conics", [])
            p.conics = [conic_from(d, f"{where}.conics[{i}]") for i, d in enumerate(raw)]
            lim = FAR * max(W, H)
            for i, c in enumerate(p.conics):
                span = np.abs(c.polyline(max(1.0, c.length_bound() / 64))).max()
                if span > lim:
                    raise PrimitiveError(f"{where}.conics[{i}]: the arc reaches {span:.3g} px from the"
                                         f" origin; <= {lim} ({FAR} x the frame) expected")
        else:
            if gen == "mesh":
                tri, inten = _mesh_triangles(r, W, H)
            else:
                tri = np.asarray(r.get("triangles", []), dtype=np.float64).reshape(-1, 3, 2)
                inten = np.asarray(r.get("intensities", np.ones(tri.shape[:2])), np.float64)
            flat = _finite_array(tri.reshape(-1, 6), 6, ("x0", "y0", "x1", "y1", "x2", "y2"),
                                 f"{where}.triangles")
            lim = FAR * max(W, H)
            if len(flat) and np.abs(flat).max() > lim:
                i, j = (int(v) for v in np.argwhere(np.abs(flat) > lim)[0])
                raise PrimitiveError(f"{where}.triangles[{i}].{('x0', 'y0', 'x1', 'y1', 'x2', 'y2')[j]}:"
                                     f" |value| <= {lim} ({FAR} x the frame) expected, got {flat[i, j]!r}")
            if inten.size != flat.shape[0] * 3 or not np.all(np.isfinite(inten)):
                raise PrimitiveError(f"{where}.intensities: expected 3 finite numbers per triangle")
            p.triangles, p.intensities = flat.reshape(-1, 3, 2), inten.reshape(-1, 3)
        return p


def _build_corpus(quick: bool) -> dict[str, PrimitiveSet]:
    W = 128 if quick else 512
    sets = [
        PrimitiveSet("lines-star", "line", "star of lines from one centre: every octant, the"
                     " axes, the exact diagonals and slopes 1/2, 2", (W, W),
                     {"generator": "star", "directions": 16 if quick else 64, "cx": W // 2,
                      "cy": W // 2, "length": 0.45 * W}),
        PrimitiveSet("lines-random", "line", "random segments, log-uniform lengths, sub-pixel"
                     " end points", (W, W),
                     {"generator": "random", "count": 60 if quick else 2000, "seed": 5,
                      "min_length": 1.0, "max_length": 100.0 if quick else 500.0}),
        PrimitiveSet("circles", "circle", "circles, log-uniform radii, sub-pixel centres", (W, W),
                     {"generator": "random", "count": 16 if quick else 120, "seed": 6,
                      "min_radius": 0.5, "max_radius": 50.0 if quick else 200.0}),
        PrimitiveSet("conics", "conic", "ellipses at 8 rotations, hyperbola and parabola arcs",
                     (W, W), {"generator": "corpus", "seed": 7, "scale": W}),
        PrimitiveSet("mesh-edges", "triangles", "front triangles of the sphere-low (quick) or sphere-med mesh,"
                     " orthographic, vertices snapped to 1/16 px", (W, W),
                     {"generator": "mesh", "scene": "sphere-low" if quick else "sphere-med",
                      "fill": 0.8, "snap": 16}),
    ]
    return {s.name: s for s in sets}


PRIMITIVE_CORPUS = _build_corpus(False)
PRIMITIVE_CORPUS_QUICK = _build_corpus(True)


def primitive_set_names() -> list[str]:
    """The names of the chapter-5 primitive corpus sets."""
    return list(PRIMITIVE_CORPUS)


def is_primitive_scene(name: str) -> bool:
    """Whether ``name`` is a primitive corpus set, or a ``.json`` file whose ``kind`` is a
    primitive kind (rather than a 3-D scene)."""
    if name in PRIMITIVE_CORPUS:
        return True
    if name.endswith(".json") and Path(name).is_file():
        try:
            return json.loads(Path(name).read_text()).get("kind") in KINDS
        except (OSError, json.JSONDecodeError, AttributeError):
            return False
    return False


def get_primitive_set(name_or_path: str, quick: bool = False) -> PrimitiveSet:
    """A corpus set by name, or a JSON file ``{"kind": "line", "resolution": [W, H],
    "width": 1, "lines": [[x0, y0, x1, y1], ...]}`` (or ``circles``, ``conics``,
    ``triangles``)."""
    corpus = PRIMITIVE_CORPUS_QUICK if quick else PRIMITIVE_CORPUS
    if name_or_path in corpus:
        return corpus[name_or_path]
    path = Path(name_or_path)
    if not path.is_file():
        raise PrimitiveError(f"unknown primitive set {name_or_path!r}; known: {', '.join(corpus)}")
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise PrimitiveError(f"{path}: not valid JSON ({e})") from None
    kind = d.get("kind")
    if kind not in KINDS:
        raise PrimitiveError(f"{path}: field 'kind' must be one of {KINDS}, got {kind!r}")
    data_key = {"line": "lines", "circle": "circles", "conic": "conics", "triangles": "triangles"}[kind]
    recipe = {"generator": "explicit", data_key: d.get(data_key, [])}
    if "intensities" in d:
        recipe["intensities"] = d["intensities"]
    spec = PrimitiveSet(d.get("name", str(path)), kind, d.get("description", str(path)),
                        tuple(d.get("resolution", (128, 128))), recipe, d.get("width", 1.0))
    spec.build()  # validate now: errors name the file's field
    return spec


# ------------------------------------------------------------------------------- fragments
@dataclass
class Fragments:
    """Pixel values of every primitive of a set: ``pid`` (index into the built set), ``x``,
    ``y`` and ``v`` (coverage or intensity in [0, 1]), one row per (primitive, pixel).
    Methods may emit a pixel twice (e.g. where two halves of a line meet): :meth:`merged`
    keeps the larger value, as drawing onto a black frame with ``max`` would, and the
    number of repeats is reported as ``repeats``."""
    pid: np.ndarray
    x: np.ndarray
    y: np.ndarray
    v: np.ndarray

    @classmethod
    def empty(cls) -> "Fragments":
        z = np.zeros(0, np.int64)
        return cls(z, z.copy(), z.copy(), np.zeros(0))

    @classmethod
    def concat(cls, parts) -> "Fragments":
        parts = [p for p in parts if len(p.pid)]
        if not parts:
            return cls.empty()
        return cls(*(np.concatenate([getattr(p, k) for p in parts]).astype(t)
                     for k, t in (("pid", np.int64), ("x", np.int64), ("y", np.int64), ("v", np.float64))))

    def keys(self, resolution) -> np.ndarray:
        W, H = resolution
        return (self.pid * H + self.y) * W + self.x

    def merged(self, resolution) -> tuple["Fragments", int]:
        """(fragments with unique (pid, x, y), keeping the max value; number of repeats)."""
        W, H = resolution
        inside = (self.x >= 0) & (self.x < W) & (self.y >= 0) & (self.y < H)
        k = self.keys(resolution)[inside]
        v = self.v[inside]
        uk, inv = np.unique(k, return_inverse=True)
        out = np.full(len(uk), -np.inf)
        np.maximum.at(out, inv, v)
        pid, rest = np.divmod(uk, W * H)
        y, x = np.divmod(rest, W)
        return Fragments(pid, x, y, out), int(len(k) - len(uk))

    def image(self, resolution, pids=None) -> np.ndarray:
        """The frame with these fragments drawn by ``max`` (all primitives, or ``pids``)."""
        W, H = resolution
        img = np.zeros((H, W))
        sel = np.ones(len(self.pid), bool) if pids is None else np.isin(self.pid, pids)
        inside = sel & (self.x >= 0) & (self.x < W) & (self.y >= 0) & (self.y < H)
        np.maximum.at(img, (self.y[inside], self.x[inside]), self.v[inside])
        return img
