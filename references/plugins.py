"""Mitsuba 3 plugins that reproduce the rasteriser's analytic model exactly.

BSDFs ``shadebench_phong`` and ``shadebench_blinn``: in the local shading frame
(``N = (0, 0, 1)``, ``V = si.wi``, ``L = wo``) ``eval`` returns the model *with* the cosine
foreshortening, as Mitsuba's ``eval`` does::

    f(V, L) cos = kd max(L.z, 0) + ks s^n [L.z > 0],   s = 2 L.z V.z - L.V  (Phong, V.R)
                                                       s = H.z, H = normalise(L + V) (Blinn)

with no 1/pi: the radiance toward the viewer is then ``E_l * eval`` per light, exactly the
rasteriser's sum. ``eval_diffuse_reflectance`` returns the *ambient* reflectance ``ka kd``.
A textured material (property ``kd``: a texture, e.g. ``bitmap``) uses ``kd * kd.eval(si)``
in place of ``kd`` in both.

Integrator ``shadebench_local``: Mitsuba's ``direct`` integrator reduced to what a local
shading model means: at the primary hit, ``ka kd A`` plus, for every delta light
(``point`` / ``directional``), ``bsdf.eval * emitter weight`` evaluated deterministically and
*without* the shadow ray (the rasteriser's methods are local models: ``direct``'s visibility
test would darken the terminator band of coarse meshes, where the shading normal faces the
light but the geometric face does not, and would add cast shadows no method computes).
"""
from __future__ import annotations

_registered: set = set()


def register(mi):
    """Register the plugins for the current variant (idempotent)."""
    import drjit as dr

    variant = mi.variant()
    scalar = not dr.is_jit_v(mi.Float)
    if variant in _registered:
        return
    _registered.add(variant)

    class _LocalModelBSDF(mi.BSDF):
        blinn = False

        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            self.ka = props.get("ka", 0.1)
            self.kd = mi.Color3f(props.get("kd_r", 0.5), props.get("kd_g", 0.5), props.get("kd_b", 0.5))
            # a textured material: kd(uv) = kd * T(uv), T a bitmap texture (chapter 4)
            self.kd_texture = props["kd"] if "kd" in props else None
            self.ks = props.get("ks", 0.5)
            self.n = props.get("n", 30.0)
            if not self.n > 0:
                raise ValueError(f"shadebench BSDF: exponent n must be positive, got {self.n}")
            self.m_flags = (mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.GlossyReflection
                            | mi.BSDFFlags.FrontSide)
            self.m_components = [self.m_flags]

        def specular_cosine(self, wi, wo):
            if self.blinn:
                h = wi + wo
                return h.z / dr.norm(h)
            return 2.0 * wo.z * wi.z - dr.dot(wo, wi)

        def diffuse(self, si, active):
            if self.kd_texture is None:
                return self.kd
            return self.kd * self.kd_texture.eval(si, active)

        def eval(self, ctx, si, wo, active=True):
            cos_l = mi.Frame3f.cos_theta(wo)
            s = self.specular_cosine(si.wi, wo)
            s = dr.select(s > 0, s, 0.0)
            spec = dr.select(s > 0, self.ks * dr.power(s, self.n), 0.0)
            value = self.diffuse(si, active) * cos_l + spec
            return dr.select(active & (cos_l > 0), value, 0.0)

        def eval_diffuse_reflectance(self, si, active=True):
            return self.diffuse(si, active) * self.ka

        def sample(self, ctx, si, sample1, sample2, active=True):
            return dr.zeros(mi.BSDFSample3f), mi.Color3f(0.0)  # never sampled: lights are deltas

        def pdf(self, ctx, si, wo, active=True):
            return mi.Float(0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), mi.Float(0.0)

        def traverse(self, callback):
            pass

        def to_string(self):
            return (f"{type(self).__name__}[ka={self.ka}, kd={self.kd}, ks={self.ks},"
                    f" n={self.n}]")

    class PhongBSDF(_LocalModelBSDF):
        blinn = False

    class BlinnBSDF(_LocalModelBSDF):
        blinn = True

    class LocalIntegrator(mi.SamplingIntegrator):
        def __init__(self, props):
            mi.SamplingIntegrator.__init__(self, props)
            self.ambient = mi.Color3f(props.get("ambient_r", 1.0), props.get("ambient_g", 1.0),
                                      props.get("ambient_b", 1.0))

        def sample(self, scene, sampler, ray, medium=None, active=True):
            si = scene.ray_intersect(ray, active)
            valid = active & si.is_valid()
            if scalar and not valid:  # scalar variants: a miss has no BSDF to call
                return mi.Color3f(0.0), False, []
            bsdf = si.bsdf(ray)
            ctx = mi.BSDFContext()
            result = self.ambient * bsdf.eval_diffuse_reflectance(si, valid)
            for emitter in scene.emitters():
                ds, weight = emitter.sample_direction(si, mi.Point2f(0.5, 0.5), valid)
                wo = si.to_local(ds.d)
                result += weight * bsdf.eval(ctx, si, wo, valid)
            return dr.select(valid, result, 0.0), valid, []

        def aov_names(self):
            return []

        def to_string(self):
            return "LocalIntegrator[]"

    mi.register_bsdf("shadebench_phong", lambda props: PhongBSDF(props))
    mi.register_bsdf("shadebench_blinn", lambda props: BlinnBSDF(props))
    mi.register_integrator("shadebench_local", lambda props: LocalIntegrator(props))
