"""Methods written in GLSL: a shader file scored like any method (``shadebench score
my_spec.glsl``, ``report --method my_spec.glsl``), drawn by whatever GL device EGL finds
(:class:`renderer.glsl.GLRenderer`: Mesa's llvmpipe on a machine without a GPU).

A file has one of two forms, told apart by what it defines:

- **a specular term** ``float specular(float x, float n)``: ``x = cos γ`` of the scene's
  material model (Phong ``V·R``, Blinn ``N·H``, as :mod:`renderer.shading.classic_kernels`
  computes it), ``n`` the material's exponent. The fragment shader is the suite's local
  model (:data:`renderer.glsl.FRAGMENT_SHADER`, float32)::

      I = ka kd A + sum_l E_l (kd max(N·L, 0) + ks specular(x, n) [N·L > 0]),

  ``specular`` called only where ``x > 0``, with ``x`` clamped to at most 1 (so the file
  ``return pow(x, n);`` is Phong; thesis B0). A function with per-material coefficients
  names the suite's set-up that computes them, in a line ``// shadebench: coefficients
  KEY`` (KEY one of :data:`renderer.shading.specular.FUNCTIONS`, ``b1`` ... ``b8k3``), and
  reads them as the globals ``vec4 sb_c0, sb_c1`` (``setup_KEY(n)[:8]``, computed once per
  material on the CPU, as the Numba kernels do); without that line ``sb_c0.x = n``;
- **a lighting function in BRDF Explorer's convention** (Disney's ``.brdf`` files): a
  ``::begin shader`` ... ``::end shader`` block defining ``vec3 BRDF(vec3 L, vec3 V, vec3 N,
  vec3 X, vec3 Y)`` and a ``::begin parameters`` ... ``::end parameters`` block (``float name
  min max default``, ``color name r g b``, ``bool name default``). The fragment shader
  multiplies it by the light and ``N·L`` as BRDF Explorer does and keeps the scene's ambient
  term::

      I = ka kd A + sum_l E_l BRDF(L, V, N, X, Y) max(N·L, 0),

  ``X, Y``: a tangent frame around ``N`` (``X = normalize(cross(U, N))``, ``Y = cross(N, X)``,
  ``U`` the axis least parallel to ``N``). Parameters named ``n`` (float), ``kd``/``Kd``
  (color), ``ks``/``Ks`` (float), ``ka``/``Ka`` (float) and ``blinn`` (bool: the material's
  model is Blinn's) take the material's values (so a Phong or Blinn lobe written as a BRDF is
  scored against the scene's own material); the others keep their default.

The suite's examples are in ``renderer/glsl_methods/`` (``b0.glsl`` ... ``b8k3.glsl``: the thesis's B functions; ``schlick.glsl``;
``blinn_phong.brdf``: the local model as a BRDF).

The driver's compile log is reported with the file's own line numbers (the file's code
follows a ``#line`` directive). A file that does not compile makes a failed record naming
the file, the driver's log and the line; the other methods still run.
"""
from __future__ import annotations

import hashlib
import re
import sys
import weakref
from dataclasses import dataclass
from pathlib import Path

from shadebench.renderer.glsl import (FRAGMENT_SHADER, LIGHT_LOOP_HEAD, MAX_LIGHTS, MAX_MATERIALS,
                                      WRAPPER_LINE, GLSLCompileError, coefficients_of, specular_wrapper)

SPECULAR = "specular"
BRDF = "brdf"
EXTENSIONS = (".glsl", ".frag", ".brdf")

_SPECULAR_SIGNATURE = re.compile(r"\bfloat\s+specular\s*\(\s*float\s+\w+\s*,\s*float\s+\w+\s*\)")
_BRDF_SIGNATURE = re.compile(r"\bvec3\s+BRDF\s*\(\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*,"
                             r"\s*vec3\s+\w+\s*,\s*vec3\s+\w+\s*\)")
# parameter name -> (GLSL type, the material array it is bound to)
BOUND = {"n": ("float", "mat_n[m]"), "kd": ("vec3", "mat_kd[m]"), "Kd": ("vec3", "mat_kd[m]"),
         "ks": ("float", "mat_ks[m]"), "Ks": ("float", "mat_ks[m]"),
         "ka": ("float", "mat_ka[m]"), "Ka": ("float", "mat_ka[m]"),
         "blinn": ("bool", "mat_model[m] == 1")}


class GLSLFileError(ValueError):
    """A GLSL method file that cannot be read as either form (file, line, what is wrong):
    the commands print it and exit with status 2."""


@dataclass(frozen=True)
class Parameter:
    name: str
    type: str  # GLSL type: float, vec3, bool
    default: tuple


@dataclass(frozen=True)
class GLSLSource:
    """A parsed GLSL method file: its form, its code with the file line it starts at, and its
    parameters (BRDF form)."""
    path: str
    form: str
    code: str
    first_line: int
    parameters: tuple = ()
    coefficients: str = "b0"  # specular form: the setup whose coefficients sb_c0, sb_c1 hold

    @property
    def digest(self) -> str:
        return hashlib.sha256(f"{self.form}\n{self.code}\n{self.parameters!r}\n{self.coefficients}"
                              .encode()).hexdigest()[:16]


def parse(path) -> GLSLSource:
    """Read ``path`` as one of the two forms (module docstring); :class:`GLSLFileError` when
    it is neither or a parameter line is malformed."""
    p = Path(path).expanduser().resolve()
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise GLSLFileError(f"{p}: cannot read the GLSL method file ({e})") from None
    lines = text.splitlines()
    if any(line.strip() == "::begin shader" for line in lines):
        return _parse_brdf(p, lines)
    if _SPECULAR_SIGNATURE.search(text):
        try:
            key, _ = coefficients_of(text)
        except ValueError as e:
            raise GLSLFileError(f"{p}:{str(e).removeprefix('line ')}") from None
        return GLSLSource(str(p), SPECULAR, text, 1, coefficients=key)
    if _BRDF_SIGNATURE.search(text):
        return GLSLSource(str(p), BRDF, text, 1)
    raise GLSLFileError(f"{p}: defines neither 'float specular(float x, float n)' nor"
                        " 'vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)' (in a"
                        " '::begin shader' block)")


def _block(p, lines, name) -> tuple[int, list[str]] | None:
    begin = [i for i, line in enumerate(lines) if line.strip() == f"::begin {name}"]
    if not begin:
        return None
    end = [i for i, line in enumerate(lines) if line.strip() == f"::end {name}" and i > begin[0]]
    if not end:
        raise GLSLFileError(f"{p}:{begin[0] + 1}: '::begin {name}' has no '::end {name}'")
    return begin[0] + 1, lines[begin[0] + 1:end[0]]


def _parse_brdf(p, lines) -> GLSLSource:
    start, code = _block(p, lines, "shader")
    if not _BRDF_SIGNATURE.search("\n".join(code)):
        raise GLSLFileError(f"{p}:{start}: the shader block does not define"
                            " 'vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)'")
    params = []
    got = _block(p, lines, "parameters")
    for k, line in enumerate(got[1] if got else ()):
        fields = line.split("#")[0].split()
        if not fields:
            continue
        where = f"{p}:{got[0] + k + 1}"
        kind, name, values = fields[0], fields[1] if len(fields) > 1 else "", fields[2:]
        if not re.fullmatch(r"[A-Za-z_]\w*", name):
            raise GLSLFileError(f"{where}: parameter name {name!r} is not a GLSL identifier")
        try:
            nums = tuple(float(v) for v in values)
        except ValueError:
            raise GLSLFileError(f"{where}: parameter {name!r}: values {values} are not numbers") from None
        if kind == "float" and len(nums) == 3:
            params.append(Parameter(name, "float", (nums[2],)))
        elif kind == "color" and len(nums) == 3:
            params.append(Parameter(name, "vec3", nums))
        elif kind == "bool" and len(nums) == 1:
            params.append(Parameter(name, "bool", (bool(nums[0]),)))
        else:
            raise GLSLFileError(f"{where}: expected 'float NAME MIN MAX DEFAULT', 'color NAME R G B'"
                                f" or 'bool NAME DEFAULT', got {line.strip()!r}")
    return GLSLSource(str(p), BRDF, "\n".join(code), start + 1, tuple(params))


_HEAD = FRAGMENT_SHADER.split("%(spec)s")[0] % {"nm": MAX_MATERIALS, "nl": MAX_LIGHTS}


def fragment_source(src: GLSLSource) -> str:
    """The fragment shader of a parsed file: the file's code after ``#line`` (the driver's log
    then names the file's own lines), then the suite's main (module docstring)."""
    if src.form == SPECULAR:
        return _HEAD + specular_wrapper(src.code, src.first_line, "mat_n[v_mat]") + FRAGMENT_SHADER.split("%(spec)s")[1]
    user = f"#line {src.first_line}\n{src.code}\n#line {WRAPPER_LINE}\n"
    globals_ = "".join(f"{q.type} {q.name};\n" for q in src.parameters)
    assign = []
    for q in src.parameters:
        if q.name in BOUND and BOUND[q.name][0] == q.type:
            assign.append(f"    {q.name} = {BOUND[q.name][1]};")
        elif q.type == "vec3":
            assign.append(f"    {q.name} = vec3({', '.join(repr(float(v)) for v in q.default)});")
        elif q.type == "bool":
            assign.append(f"    {q.name} = {'true' if q.default[0] else 'false'};")
        else:
            assign.append(f"    {q.name} = {float(q.default[0])!r};")
    return _HEAD + globals_ + user + """void main() {
    int m = v_mat;
""" + "\n".join(assign) + """
    vec3 N = v_nrm * inversesqrt(max(dot(v_nrm, v_nrm), 1e-30));
    vec3 V = normalize(eye - v_pos);
    vec3 U = abs(N.x) < 0.57 ? vec3(1.0, 0.0, 0.0) : (abs(N.y) < 0.57 ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0));
    vec3 X = normalize(cross(U, N));
    vec3 Y = cross(N, X);
    vec3 I = mat_ka[m] * mat_kd[m] * ambient;
""" + LIGHT_LOOP_HEAD + """        I += att * light_rgb[li] * BRDF(L, V, N, X, Y) * ndl;
    }
    frag = vec4(I, 1.0);
}
"""


def compile_failure(src: GLSLSource, err: GLSLCompileError) -> str:
    """The failure text of a shader the driver rejected: the file, the line (the log's first
    ``0:LINE(COL)``, in the file's numbering) and the driver's log."""
    log = " ".join(err.log.split())
    lines = [int(x) for x in re.findall(r"\b0:(\d+)\(\d+\)", err.log)]
    where = src.path + (f":{lines[0]}" if lines and lines[0] < WRAPPER_LINE else "")
    return f"{where}: the GL driver did not compile it: {log}"


class GLSLShade:
    """The ``shade(scene, raster, out)`` of a GLSL method: the scene drawn with the file's
    fragment shader on a GL context of this process (one per scene's arrays), read back, and
    written into ``out`` at the pixels the raster pass covers (a covered pixel the device did
    not draw, a pixel centre on an edge GL's rule gives to no drawn triangle, stays black: it
    counts as error, and one line on stderr says how many). ``gl_jobs`` gives the main
    table's timing the draw alone and the suite's GLSL Phong (``b0``) on the same context."""

    def __init__(self, src: GLSLSource):
        self.src = src
        self.fragment = fragment_source(src)
        self.fingerprint_extra = src.digest
        self.__doc__ = f"GLSL {src.form} method from {src.path}"

    def renderer(self, scene):
        """This process's :class:`~renderer.glsl.GLRenderer` of ``scene``, shared by every GLSL
        method (one context per scene, each method a program on it; made on first use)."""
        return scene_renderer(scene)

    def program(self, gl):
        try:
            return gl.program(self.src.digest, fragment=self.fragment, coefficients=self.src.coefficients)
        except GLSLCompileError as e:
            raise GLSLMethodError(compile_failure(self.src, e)) from None

    def __call__(self, scene, raster, out):
        gl = self.renderer(scene)
        gl.ctx.__enter__()  # this context current (several may exist in one process)
        self.program(gl)
        gl.draw(self.src.digest, fragment=self.fragment, coefficients=self.src.coefficients)
        img, alpha = gl.read()
        covered = raster.ids >= 0
        missed = int((covered & (alpha <= 0)).sum())
        if missed and (id(scene), self.src.digest) not in _TOLD:
            # GL's edge rule left a pixel centre on an edge to no triangle: black, so counted
            # as error in the score (never better than the truth), and said once per scene
            _TOLD.add((id(scene), self.src.digest))
            print(f"[glsl] {self.src.path}: the GL device left {missed} of the raster pass's"
                  f" {int(covered.sum())} covered pixels undrawn (its edge rule); they are black",
                  file=sys.stderr)
        out[covered] = img[covered]

    def gl_jobs(self, scene, label: str, baseline: str) -> dict:
        """``{label: one draw of this method, baseline: one draw of GLSL Phong}`` on one context,
        made current untimed before each (``job.setup``); clear + draw + ``glFinish``, no
        readback (as the GLSL venue times llvmpipe)."""
        import functools
        gl = self.renderer(scene)
        gl.ctx.__enter__()
        self.program(gl)
        gl.program("b0")
        jobs = {label: functools.partial(gl.draw, self.src.digest, False, self.fragment, self.src.coefficients),
                baseline: functools.partial(gl.draw, "b0")}
        for job in jobs.values():
            job.setup = gl.ctx.__enter__
        return jobs

    def venue(self, scene) -> str:
        """The renderer string and driver version (``GL_RENDERER``, ``GL_VERSION``)."""
        gl = self.renderer(scene)
        return f"{gl.renderer_name} ({gl.driver_version})"


_TOLD: set = set()  # (scene, file) pairs whose undrawn pixels were reported
_CONTEXTS: dict = {}  # id(scene arrays) -> (weakref to them, GLRenderer): one GL context per scene


def scene_renderer(scene):
    """The :class:`~renderer.glsl.GLRenderer` of ``scene`` in this process, shared by every
    GLSL method (released when the scene's arrays are)."""
    from shadebench.renderer.glsl import GLRenderer
    hit = _CONTEXTS.get(id(scene))
    if hit is not None and hit[0]() is scene:
        return hit[1]
    gl = GLRenderer(scene, threads=1)
    weakref.finalize(scene, _drop, id(scene))
    _CONTEXTS[id(scene)] = (weakref.ref(scene), gl)
    return gl


def _drop(key) -> None:
    hit = _CONTEXTS.pop(key, None)
    if hit is not None:
        hit[1].release()


def release_contexts() -> None:
    """Release every GL context this module made (their framebuffers and programs)."""
    for key in list(_CONTEXTS):
        _drop(key)


class GLSLMethodError(RuntimeError):
    """A GLSL method that cannot be drawn (its shader does not compile): a failed record."""


_LOADED: dict = {}  # (resolved path, digest) -> shade: one GL context per scene and process


def glsl_shade(path) -> tuple[GLSLShade, str, tuple]:
    """A GLSL method file's ``(shade, description, needs)`` for the registry (the same shade
    object while the file is unchanged, so its GL contexts are made once per process)."""
    src = parse(path)
    shade = _LOADED.get((src.path, src.digest))
    if shade is None:
        shade = _LOADED[(src.path, src.digest)] = GLSLShade(src)
    what = "specular term" if src.form == SPECULAR else "BRDF"
    return (shade, f"GLSL {what} from {Path(path).name} (on the GL device EGL finds; timed"
                   " against GLSL Phong there)", ("specular",) if src.form == SPECULAR else ())
