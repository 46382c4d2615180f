"""The local illumination model as GLSL vertex + fragment shaders, run by Mesa's llvmpipe
(a software rasteriser, SIMD over 8 float32 lanes) through ``moderngl``'s EGL backend.

This is the "real shader pipeline" venue of the speed claims: the same scene arrays as the
Numba rasteriser (world positions, vertex normals, materials, lights, the pinhole view of
:mod:`renderer.raster.camera`), a GL projection built from that view, and per fragment the model of
:mod:`renderer.shading.classic_kernels` in float32::

    I = ka kd A + sum_l E_l (kd max(N.L, 0) + ks spec(s, c) [N.L > 0])

with ``specular`` one of the ``B*`` functions of :mod:`renderer.shading.specular` written in GLSL:
the method files ``renderer/glsl_methods/b*.glsl`` (:data:`GLSL_SPECULAR`), each of the form
a user's file has (``float specular(float x, float n)``, :mod:`renderer.glsl_method`), the
same formulas with the same coefficient vectors ``c`` from ``setup(n)``: a file that reads
them names its setup (``// shadebench: coefficients b3``) and reads ``sb_c0, sb_c1`` =
``setup(n)[:8]``, set per material. ``b0`` is GLSL's ``pow``, which llvmpipe computes as
``exp2(n log2 x)`` in float32; ``b0-exp2`` writes that form out.

Projection (clip space, ``w_clip`` = camera depth): ``x_clip = x_c / tan_x``,
``y_clip = y_c / tan_y``, ``z_clip = A w + B`` (near plane of the view, far plane past the
scene). GL's window row 0 is the bottom row; images are flipped to the rasteriser's
top-down rows. Perspective-correct interpolation of position and normal is GL's default.

``moderngl`` and the EGL/Mesa libraries are an optional extra (``pip install
shadebench[gl]``; Debian ``libegl1 libgl1-mesa-dri``). ``LP_NUM_THREADS`` (llvmpipe's
rasteriser threads, 0 = render on the calling thread) is read when the first context of a
process is created: :func:`GLRenderer` sets it, and a second thread count needs a new
process.
"""
from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np

from shadebench.renderer.shading.specular import FUNCTIONS

MAX_MATERIALS = 16
MAX_LIGHTS = 4

VERTEX_SHADER = """
#version 330
uniform vec3 origin, right_, up_, forward;
uniform vec2 inv_tan;
uniform vec2 depth_ab;
in vec3 in_pos;
in vec3 in_nrm;
in int in_mat;
out vec3 v_pos;
out vec3 v_nrm;
flat out int v_mat;
void main() {
    vec3 d = in_pos - origin;
    float w = dot(d, forward);
    gl_Position = vec4(dot(d, right_) * inv_tan.x, dot(d, up_) * inv_tan.y,
                       depth_ab.x * w + depth_ab.y, w);
    v_pos = in_pos;
    v_nrm = in_nrm;
    v_mat = in_mat;
}
"""

# the light loop's head both fragment shaders share (this one and renderer.glsl_method's BRDF
# form): per light its unit direction L, its attenuation att and N.L, lights behind skipped
LIGHT_LOOP_HEAD = """    for (int li = 0; li < n_lights; ++li) {
        vec3 L;
        float att;
        if (light_kind[li] == 0) {
            L = light_vec[li] - v_pos;
            float d2 = dot(L, L);
            L *= inversesqrt(d2);
            att = 1.0 / d2;
        } else {
            L = light_vec[li];
            att = 1.0;
        }
        float ndl = dot(N, L);
        if (ndl <= 0.0) continue;
"""

FRAGMENT_SHADER = """
#version 330
#define MAX_MATERIALS %(nm)d
#define MAX_LIGHTS %(nl)d
uniform vec3 eye;
uniform vec3 ambient;
uniform int n_lights;
uniform int light_kind[MAX_LIGHTS];
uniform vec3 light_vec[MAX_LIGHTS];
uniform vec3 light_rgb[MAX_LIGHTS];
uniform int mat_model[MAX_MATERIALS];
uniform float mat_ka[MAX_MATERIALS];
uniform vec3 mat_kd[MAX_MATERIALS];
uniform float mat_ks[MAX_MATERIALS];
uniform vec4 mat_c0[MAX_MATERIALS];
uniform vec4 mat_c1[MAX_MATERIALS];
uniform float mat_n[MAX_MATERIALS];
in vec3 v_pos;
in vec3 v_nrm;
flat in int v_mat;
out vec4 frag;
%(spec)s
void main() {
    int m = v_mat;
    vec4 c0 = mat_c0[m];
    vec4 c1 = mat_c1[m];
    vec3 N = v_nrm * inversesqrt(max(dot(v_nrm, v_nrm), 1e-30));
    vec3 V = normalize(eye - v_pos);
    vec3 kd = mat_kd[m];
    vec3 I = mat_ka[m] * kd * ambient;
""" + LIGHT_LOOP_HEAD + """        float s;
        if (mat_model[m] == 1) {
            vec3 H = L + V;
            float hn = length(H);
            s = hn > 0.0 ? dot(N, H) / hn : 0.0;
        } else {
            s = 2.0 * ndl * dot(N, V) - dot(L, V);
        }
        float sp = s > 0.0 ? mat_ks[m] * spec(s, c0, c1) : 0.0;
        I += att * light_rgb[li] * (kd * ndl + sp);
    }
    frag = vec4(I, 1.0);
}
"""

METHOD_DIR = Path(__file__).parent / "glsl_methods"  # the suite's GLSL method files, users' examples
_COEFFICIENTS = re.compile(r"^\s*//\s*shadebench:\s*coefficients\s+(\S+)\s*$", re.M)
# the specular functions of the GLSL venue: each B* of renderer.shading.specular as its file,
# then b0-exp2 (pow written out as llvmpipe compiles it)
GLSL_SPECULAR = {k: METHOD_DIR / f"{k}.glsl" for k in [*FUNCTIONS, "b0-exp2"]
                 if (METHOD_DIR / f"{k}.glsl").is_file()}

# the diffuse-only baseline of the GLSL specular timings: what a frame costs without the
# specular function (the compiler drops the unused specular arithmetic)
GLSL_BASELINE = "none"
WRAPPER_LINE = 100000  # the suite's own lines after a file's code are numbered from here


def coefficients_of(code: str) -> tuple[str, int | None]:
    """The setup a specular-form file names (``// shadebench: coefficients KEY``, a key of
    :data:`renderer.shading.specular.FUNCTIONS`) and its line; ``("b0", None)`` when it
    names none (then ``sb_c0.x = n``). ValueError naming the line for an unknown key."""
    m = _COEFFICIENTS.search(code)
    if m is None:
        return "b0", None
    line = code.count("\n", 0, m.start(1)) + 1
    if m.group(1) not in FUNCTIONS:
        raise ValueError(f"line {line}: unknown coefficients {m.group(1)!r}; known: {', '.join(FUNCTIONS)}")
    return m.group(1), line


def specular_wrapper(code: str, first_line: int, n_expr: str) -> str:
    """A specular-form file's code (``float specular(float x, float n)``) as the fragment
    shader's ``spec(x, c0, c1)``: ``sb_c0, sb_c1`` set to the material's coefficients,
    ``specular`` called where ``x > 0`` with ``x`` clamped to at most 1 and ``n =
    n_expr``; the file's code after ``#line first_line`` (the driver's log names the file's
    own lines), the suite's after ``#line`` :data:`WRAPPER_LINE`."""
    return (f"vec4 sb_c0;\nvec4 sb_c1;\n#line {first_line}\n{code}\n#line {WRAPPER_LINE}\n"
            "float spec(float x, vec4 c0, vec4 c1) {\n    if (x <= 0.0) return 0.0;\n"
            f"    sb_c0 = c0;\n    sb_c1 = c1;\n    return specular(min(x, 1.0), {n_expr});\n}}\n")


def _suite_spec(specular: str, n_expr: str) -> tuple[str, str]:
    """(the ``spec`` definition, its coefficients key) of one of the suite's functions."""
    if specular == GLSL_BASELINE:
        return "float spec(float x, vec4 c0, vec4 c1) { return 0.0; }\n", "b0"
    if specular not in GLSL_SPECULAR:
        raise ValueError(f"no GLSL version of specular function {specular!r};"
                         f" known: {', '.join(GLSL_SPECULAR)}")
    code = GLSL_SPECULAR[specular].read_text()
    return specular_wrapper(code, 1, n_expr), coefficients_of(code)[0]


def coefficients_key(specular: str) -> str:
    """The setup whose coefficients the suite's GLSL function ``specular`` reads."""
    return _suite_spec(specular, "0.0")[1]


def fragment_source(specular: str = "b0") -> str:
    """The fragment shader's GLSL source with specular function ``specular`` (a key of
    :data:`GLSL_SPECULAR`, or :data:`GLSL_BASELINE` for no specular term); ValueError for an
    unknown key."""
    spec, _ = _suite_spec(specular, "mat_n[v_mat]")
    return FRAGMENT_SHADER % {"nm": MAX_MATERIALS, "nl": MAX_LIGHTS, "spec": spec}


class GLUnavailable(RuntimeError):
    """moderngl or an EGL/llvmpipe driver is missing."""


class GLSLCompileError(RuntimeError):
    """The driver rejected a shader: ``log`` is its compile or link log, ``source`` the
    fragment shader it was given."""

    def __init__(self, log: str, source: str):
        super().__init__(log)
        self.log, self.source = log, source


def _f(x) -> str:
    """A GLSL float literal that reads back as the float32 nearest ``x``."""
    return f"{float(np.float32(x))!r}".replace("inf", "1e38")


def _vec(v) -> str:
    return f"vec{len(v)}(" + ", ".join(_f(x) for x in v) + ")"


def specialised_fragment_source(scene, specular: str = "b0") -> str:
    """The fragment shader an application (or a driver's shader cache) would compile for
    this one scene: the eye, the ambient term, every light (kind, position or direction,
    colour) and every material (ka kd A, kd, ks, the specular function's coefficients for its
    n, the Phong or Blinn model) as compile-time constants, the light loop unrolled, no
    uniforms but the vertex stage's. It evaluates the same model as :data:`FRAGMENT_SHADER`
    (same operations, same order), so it renders the same image; only the loads, the loop and
    the branches the constants decide are gone."""
    nm = len(scene.mat_model)
    body, key = _suite_spec(specular, "NS0" if nm == 1 else "NS[v_mat]")
    coef = [FUNCTIONS[key].setup(n) for n in scene.mat_n]

    def table(name, typ, values):
        if nm == 1:
            return f"const {typ} {name}0 = {values[0]};\n", f"{name}0"
        return (f"const {typ} {name}[{nm}] = {typ}[{nm}](" + ", ".join(values) + ");\n", f"{name}[m]")
    decl, ref = {}, {}
    for name, typ, vals in (("KA", "float", [_f(scene.mat_ka[m]) for m in range(nm)]),
                            ("KD", "vec3", [_vec(scene.mat_kd[m]) for m in range(nm)]),
                            ("KS", "float", [_f(scene.mat_ks[m]) for m in range(nm)]),
                            ("NS", "float", [_f(scene.mat_n[m]) for m in range(nm)]),
                            ("C0", "vec4", [_vec(c[:4]) for c in coef]),
                            ("C1", "vec4", [_vec(c[4:8]) for c in coef])):
        decl[name], ref[name] = table(name, typ, vals)
    models = {int(x) for x in scene.mat_model}
    blinn = "vec3 H = L + V; float hn = length(H); s = hn > 0.0 ? dot(N, H) / hn : 0.0;"
    phong = "s = 2.0 * ndl * dot(N, V) - dot(L, V);"
    if models == {1}:
        model = blinn
    elif models == {0}:
        model = phong
    else:
        decl["MODEL"], ref["MODEL"] = table("MODEL", "int", [str(int(x)) for x in scene.mat_model])
        model = f"if ({ref['MODEL']} == 1) {{ {blinn} }} else {{ {phong} }}"
    lights = []
    for li in range(len(scene.light_kind)):
        vec, rgb = _vec(scene.light_vec[li]), _vec(scene.light_rgb[li])
        if int(scene.light_kind[li]) == 0:
            head = (f"L = {vec} - v_pos; d2 = dot(L, L); L *= inversesqrt(d2); att = 1.0 / d2;")
        else:
            head = f"L = {vec}; att = 1.0;"
        lights.append(f"""    {{
        vec3 L; float d2; float att; float s;
        {head}
        float ndl = dot(N, L);
        if (ndl > 0.0) {{
            {model}
            float sp = s > 0.0 ? {ref['KS']} * spec(s, {ref['C0']}, {ref['C1']}) : 0.0;
            I += att * {rgb} * (kd * ndl + sp);
        }}
    }}""")
    return ("#version 330\nin vec3 v_pos;\nin vec3 v_nrm;\nflat in int v_mat;\nout vec4 frag;\n"
            + f"const vec3 EYE = {_vec(scene.view.origin)};\n" + "".join(decl.values()) + body
            + "void main() {\n    int m = v_mat;\n"
            "    vec3 N = v_nrm * inversesqrt(max(dot(v_nrm, v_nrm), 1e-30));\n"
            "    vec3 V = normalize(EYE - v_pos);\n"
            f"    vec3 kd = {ref['KD']};\n    vec3 I = {ref['KA']} * kd * {_vec(scene.ambient)};\n"
            + "\n".join(lights) + "\n    frag = vec4(I, 1.0);\n}\n")


def indexed_mesh(scene):
    """The scene's corners deduplicated into an indexed mesh (each distinct (position,
    normal, material) once): what an application would hand to GL, so the vertex shader runs
    once per vertex, not once per triangle corner."""
    pos = scene.positions.reshape(-1, 3).astype(np.float32)
    nrm = scene.normals.reshape(-1, 3).astype(np.float32)
    mat = np.repeat(scene.material, 3).astype(np.int32)
    rec = np.empty(len(pos), dtype=[("p", np.float32, 3), ("n", np.float32, 3), ("m", np.int32)])
    rec["p"], rec["n"], rec["m"] = pos, nrm, mat
    uniq, inverse = np.unique(rec.view(np.void(rec.dtype.itemsize)), return_inverse=True)
    verts = uniq.view(rec.dtype).ravel()
    return verts, inverse.astype(np.int32).ravel()


class GLRenderer:
    """One llvmpipe context rendering one scene with one program per specular function.
    ``threads``: llvmpipe's ``LP_NUM_THREADS`` (1 = one rasteriser thread; applies only to
    the first context of the process)."""

    def __init__(self, scene, threads: int = 1):
        try:
            import moderngl
        except ImportError as e:
            raise GLUnavailable(f"moderngl is not installed ({e}); pip install shadebench[gl]") from None
        if len(scene.mat_model) > MAX_MATERIALS or len(scene.light_kind) > MAX_LIGHTS:
            raise ValueError(f"the GLSL venue takes at most {MAX_MATERIALS} materials and"
                             f" {MAX_LIGHTS} lights; scene has {len(scene.mat_model)} and"
                             f" {len(scene.light_kind)}")
        os.environ["LP_NUM_THREADS"] = str(int(threads))
        try:
            self.ctx = moderngl.create_context(standalone=True, backend="egl", require=330)
        except Exception as e:
            raise GLUnavailable(f"no EGL context ({type(e).__name__}: {e}); install libegl1"
                                " libgl1-mesa-dri") from None
        self.moderngl = moderngl
        self.renderer_name = self.ctx.info.get("GL_RENDERER", "?")
        self.driver_version = self.ctx.info.get("GL_VERSION", "?")
        self.threads = int(threads)
        self.scene = scene
        v = scene.view
        self.size = (v.width, v.height)
        ctx = self.ctx
        self.fbo = ctx.framebuffer(color_attachments=[ctx.renderbuffer(self.size, 4, dtype="f4")],
                                   depth_attachment=ctx.depth_renderbuffer(self.size))
        verts, index = indexed_mesh(scene)
        self.vertices, self.indices = len(verts), len(index)
        self.vbo = ctx.buffer(verts.tobytes())
        self.ibo = ctx.buffer(index.tobytes())
        d = (scene.positions.reshape(-1, 3) - v.origin) @ v.forward
        near, far = v.near, max(float(d.max()) * 2.0, v.near * 10)
        self.depth_ab = ((far + near) / (far - near), -2 * far * near / (far - near))
        self._programs = {}

    def program(self, specular: str = "b0", specialised: bool = False, fragment: str | None = None,
                coefficients: str = "b0"):
        """The (program, vertex array) of ``specular``: the generic shader (lights and
        materials as uniforms) or, ``specialised``, :func:`specialised_fragment_source`;
        ``fragment``: that fragment shader's source instead (a GLSL method's,
        :mod:`renderer.glsl_method`; its uniforms as the generic shader's, plus ``mat_n``),
        cached under ``specular`` as its key, its ``mat_c0, mat_c1`` the setup ``coefficients``
        names (the suite's functions: the setup their file names). A shader the driver rejects raises
        :class:`GLSLCompileError` with the driver's log."""
        pkey = (specular, bool(specialised), fragment is not None)
        if pkey not in self._programs:
            ctx, s, v = self.ctx, self.scene, self.scene.view
            frag = fragment if fragment is not None else (
                specialised_fragment_source(s, specular) if specialised else fragment_source(specular))
            try:
                prog = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=frag)
            except self.moderngl.Error as e:
                raise GLSLCompileError(str(e), frag) from None
            vals = {"origin": v.origin, "right_": v.right, "up_": v.up, "forward": v.forward,
                    "inv_tan": (1 / v.tan_x, 1 / v.tan_y), "depth_ab": self.depth_ab,
                    "eye": v.origin, "ambient": s.ambient}
            for k, val in vals.items():
                if k in prog:
                    prog[k].value = tuple(float(x) for x in val)
            if "n_lights" in prog:
                prog["n_lights"].value = len(s.light_kind)
            arrays = {
                "light_kind": [int(k) for k in s.light_kind],
                "light_vec": [tuple(map(float, x)) for x in s.light_vec],
                "light_rgb": [tuple(map(float, x)) for x in s.light_rgb],
                "mat_model": [int(k) for k in s.mat_model],
                "mat_ka": [float(k) for k in s.mat_ka],
                "mat_kd": [tuple(map(float, x)) for x in s.mat_kd],
                "mat_ks": [float(k) for k in s.mat_ks],
                "mat_n": [float(k) for k in s.mat_n]}
            key = coefficients if fragment is not None else coefficients_key(specular)
            coef = np.stack([FUNCTIONS[key].setup(n) for n in s.mat_n])
            arrays["mat_c0"] = [tuple(map(float, c[:4])) for c in coef]
            arrays["mat_c1"] = [tuple(map(float, c[4:8])) for c in coef]
            for k, vals_ in arrays.items():
                if k in prog:
                    n = prog[k].array_length
                    prog[k].value = vals_ + [vals_[0]] * (n - len(vals_))
            vao = ctx.vertex_array(prog, [(self.vbo, "3f 3f 1i", "in_pos", "in_nrm", "in_mat")],
                                   skip_errors=True,  # a one-material specialised shader reads no in_mat
                                   index_buffer=self.ibo, index_element_size=4)
            self._programs[pkey] = (prog, vao)
        return self._programs[pkey]

    def draw(self, specular: str = "b0", specialised: bool = False, fragment: str | None = None,
             coefficients: str = "b0") -> None:
        """One frame: clear, draw every triangle (depth test, back faces culled), finish."""
        _, vao = self.program(specular, specialised, fragment, coefficients)
        mgl = self.moderngl
        self.fbo.use()
        self.ctx.enable(mgl.DEPTH_TEST | mgl.CULL_FACE)
        self.ctx.front_face = "ccw"
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        vao.render(mgl.TRIANGLES)
        self.ctx.finish()

    def read(self) -> tuple[np.ndarray, np.ndarray]:
        """The last frame as (H, W, 3) float64 RGB and (H, W) coverage alpha, rows top-down."""
        w, h = self.size
        data = np.frombuffer(self.fbo.read(components=4, dtype="f4"), np.float32).reshape(h, w, 4)
        img = data[::-1].astype(np.float64)
        return img[..., :3].copy(), img[..., 3].copy()

    def render(self, specular: str = "b0", specialised: bool = False):
        """Draw one frame and read it back: (H, W, 3) RGB and (H, W) alpha."""
        self.draw(specular, specialised)
        return self.read()

    def time_draw(self, specular: str = "b0", specialised: bool = False) -> float:
        """Seconds of one :meth:`draw` (clear + draw + glFinish)."""
        t0 = time.perf_counter()
        self.draw(specular, specialised)
        return time.perf_counter() - t0

    def release(self):
        self.ctx.release()
