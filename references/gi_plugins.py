"""Physically plausible, importance-sampled versions of the local model for the ``gi``
reference kind (BSDFs ``shadebench_phong_pb`` and ``shadebench_blinn_pb``).

The lobes are the local model's, divided by pi (``references/plugins.py`` has no 1/pi)::

    f(V, L) cos = (kd max(L.z, 0) + ks s^n [L.z > 0]) / pi,   s = V.R (Phong) or N.H (Blinn)

and ``references/kinds.py`` multiplies every light's intensity by pi, so that for a delta
light the direct term *without visibility* ``E_l pi f cos`` is the local model's
``E_l (kd cos + ks s^n)`` exactly (``tests/references/test_reference_kinds.py`` renders both).
Then ``kd`` is a Lambertian albedo and the directional albedo is

    a(V) = int f cos dw = kd + (ks / pi) int s^n [L.z > 0] cos dw  <=  kd + 2 ks / (n + 1)

(for Phong the lobe integral is at most that of a full cosine-power lobe, ``2 pi / (n + 1)``;
Blinn's half-vector Jacobian ``4 V.H`` can raise it at grazing viewing angles), so energy
conservation is a condition on the material: :func:`directional_albedo` integrates ``a(V)``
numerically and ``evaluation/analysis/error_budget.py`` checks every corpus material with it.

Importance sampling (``sample`` / ``pdf``): a mixture of the cosine-weighted hemisphere
(probability ``1 - p``) and the specular lobe (probability ``p``, ``p = a_s / (a_s + kd_mean)``
with ``a_s = 2 ks / (n + 2)``): for Phong the power-cosine lobe around the mirror direction
``R = 2 (N.V) N - V``, ``pdf = (n + 1) / (2 pi) (L.R)^n``; for Blinn the half vector
``H`` with ``pdf_H = (n + 1) / (2 pi) (N.H)^n``, ``L = 2 (V.H) H - V``,
``pdf_L = pdf_H / (4 V.H)``. Samples below the horizon have weight 0 (the mixture pdf
counts them, so the estimator stays unbiased). Checked with Mitsuba's chi-square test and a
white-furnace comparison of ``E[weight]`` with the quadrature of ``eval``.
"""
from __future__ import annotations

import math

_registered: set = set()


def register(mi):
    """Register the physically based BSDFs for the current variant (idempotent)."""
    import drjit as dr

    variant = mi.variant()
    if variant in _registered:
        return
    _registered.add(variant)
    inv_pi = 1.0 / math.pi

    class _PBModelBSDF(mi.BSDF):
        blinn = False

        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            self.ka = props.get("ka", 0.1)
            kd = (props.get("kd_r", 0.5), props.get("kd_g", 0.5), props.get("kd_b", 0.5))
            self.kd = mi.Color3f(*kd)
            self.ks = props.get("ks", 0.5)
            self.n = props.get("n", 30.0)
            if not self.n > 0:
                raise ValueError(f"shadebench BSDF: exponent n must be positive, got {self.n}")
            a_s = 2.0 * self.ks / (self.n + 2.0)
            kd_mean = sum(kd) / 3.0
            self.p_spec = a_s / (a_s + kd_mean) if a_s + kd_mean > 0 else 0.0
            self.m_flags = (mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.GlossyReflection
                            | mi.BSDFFlags.FrontSide)
            self.m_components = [self.m_flags]

        # -- the model ---------------------------------------------------------------------
        def specular_cosine(self, wi, wo):
            if self.blinn:
                h = wi + wo
                return h.z / dr.norm(h)
            return 2.0 * wo.z * wi.z - dr.dot(wo, wi)

        def eval(self, ctx, si, wo, active=True):
            cos_l = mi.Frame3f.cos_theta(wo)
            s = self.specular_cosine(si.wi, wo)
            s = dr.select(s > 0, s, 0.0)
            spec = dr.select(s > 0, self.ks * dr.power(s, self.n), 0.0)
            value = (self.kd * cos_l + spec) * inv_pi
            return dr.select(active & (cos_l > 0), value, 0.0)

        def eval_diffuse_reflectance(self, si, active=True):
            return self.kd * self.ka

        # -- sampling ----------------------------------------------------------------------
        def _lobe_pdf(self, wi, wo):
            """Solid-angle density of the specular strategy at ``wo``."""
            norm = (self.n + 1.0) / (2.0 * math.pi)
            if self.blinn:
                h = dr.normalize(wi + wo)
                cos_h = dr.maximum(h.z, 0.0)
                v_h = dr.dot(wi, h)
                return dr.select(v_h > 0, norm * dr.power(cos_h, self.n) / (4.0 * v_h), 0.0)
            r = mi.Vector3f(-wi.x, -wi.y, wi.z)
            c = dr.dot(wo, r)
            return dr.select(c > 0, norm * dr.power(dr.maximum(c, 0.0), self.n), 0.0)

        def pdf(self, ctx, si, wo, active=True):
            wi = si.wi
            ok = active & (mi.Frame3f.cos_theta(wi) > 0) & (mi.Frame3f.cos_theta(wo) > 0)
            diffuse = mi.warp.square_to_cosine_hemisphere_pdf(wo)
            value = (1.0 - self.p_spec) * diffuse + self.p_spec * self._lobe_pdf(wi, wo)
            return dr.select(ok, value, 0.0)

        def _power_cosine(self, sample2):
            """A direction around +z with density ``(n + 1) / (2 pi) cos^n``."""
            cos_t = dr.power(sample2.x, 1.0 / (self.n + 1.0))
            sin_t = dr.safe_sqrt(1.0 - cos_t * cos_t)
            phi = 2.0 * math.pi * sample2.y
            return mi.Vector3f(sin_t * dr.cos(phi), sin_t * dr.sin(phi), cos_t)

        def sample(self, ctx, si, sample1, sample2, active=True):
            wi = si.wi
            use_spec = sample1 < self.p_spec
            diffuse_dir = mi.warp.square_to_cosine_hemisphere(sample2)
            lobe = self._power_cosine(sample2)
            if self.blinn:  # the lobe is the half vector's, around N = +z
                spec_dir = 2.0 * dr.dot(wi, lobe) * lobe - wi
            else:
                r = mi.Vector3f(-wi.x, -wi.y, wi.z)
                spec_dir = mi.Frame3f(r).to_world(lobe)
            wo = dr.select(use_spec, spec_dir, diffuse_dir)
            bs = dr.zeros(mi.BSDFSample3f)
            bs.wo = wo
            bs.pdf = self.pdf(ctx, si, wo, active)
            bs.eta = 1.0
            bs.sampled_component = mi.UInt32(0)
            bs.sampled_type = dr.select(use_spec, mi.UInt32(int(mi.BSDFFlags.GlossyReflection)),
                                        mi.UInt32(int(mi.BSDFFlags.DiffuseReflection)))
            ok = active & (mi.Frame3f.cos_theta(wi) > 0) & (bs.pdf > 0)
            weight = self.eval(ctx, si, wo, ok) / dr.select(ok, bs.pdf, 1.0)
            return bs, dr.select(ok, weight, 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def traverse(self, callback):
            pass

        def to_string(self):
            return (f"{type(self).__name__}[ka={self.ka}, kd={self.kd}, ks={self.ks},"
                    f" n={self.n}, p_spec={self.p_spec:.3f}]")

    class PhongPB(_PBModelBSDF):
        blinn = False

    class BlinnPB(_PBModelBSDF):
        blinn = True

    class PathIntegrator(mi.SamplingIntegrator):
        """Unidirectional path tracer for delta lights: at every vertex next-event
        estimation to *every* light with a shadow ray (deterministic: Mitsuba's ``path``
        integrator picks one light at random per vertex, which adds noise to the scenes with
        two lights), continuation by the BSDF's importance sampling, Russian roulette from
        depth ``rr_depth``; plus the local model's ``ka kd A`` at the first hit. Converges to
        Mitsuba's ``path`` (same lights, no ambient): ``tests/references/test_reference_kinds.py``.
        Beyond the first hit, hits on the back of a face end the path (one-sided surfaces:
        without this, rays leaving below a coarse mesh's geometric face reach the inside of
        the closed mesh, whose faces toward the light then "see" it: light leaks).
        ``visibility=False`` and ``max_depth=1`` give the local model exactly."""

        def __init__(self, props):
            mi.SamplingIntegrator.__init__(self, props)
            self.ambient = mi.Color3f(props.get("ambient_r", 1.0), props.get("ambient_g", 1.0),
                                      props.get("ambient_b", 1.0))
            self.max_depth = int(props.get("max_depth", 8))
            self.rr_depth = int(props.get("rr_depth", 5))
            self.visibility = bool(props.get("visibility", True))

        def sample(self, scene, sampler, ray, medium=None, active=True):
            ctx = mi.BSDFContext()
            si = scene.ray_intersect(ray, active)
            first = active & si.is_valid()
            if scalar and not first:
                return mi.Color3f(0.0), False, []
            bsdf = si.bsdf(ray)
            result = self.ambient * bsdf.eval_diffuse_reflectance(si, first)
            throughput = mi.Color3f(1.0)
            alive = mi.Bool(first)
            for depth in range(self.max_depth):
                for emitter in scene.emitters():
                    ds, weight = emitter.sample_direction(si, mi.Point2f(0.5, 0.5), alive)
                    lit = alive
                    if self.visibility:
                        lit = lit & ~scene.ray_test(si.spawn_ray_to(ds.p), alive)
                    value = bsdf.eval(ctx, si, si.to_local(ds.d), lit)
                    result += dr.select(lit, throughput * weight * value, 0.0)
                if depth + 1 == self.max_depth:
                    break
                bs, bw = bsdf.sample(ctx, si, sampler.next_1d(alive), sampler.next_2d(alive), alive)
                throughput = throughput * bw
                peak = dr.maximum(dr.maximum(throughput.x, throughput.y), throughput.z)
                alive = alive & (peak > 0)
                if depth + 1 >= self.rr_depth:
                    q = dr.minimum(peak, 0.95)
                    alive = alive & (sampler.next_1d(alive) < q)
                    throughput = throughput / dr.select(q > 0, q, 1.0)
                if scalar and not alive:
                    break
                ray = si.spawn_ray(si.to_world(bs.wo))
                si = scene.ray_intersect(ray, alive)
                # surfaces are one-sided beyond the first hit: a ray that reaches the back of
                # a face (it left below the geometric surface, where the interpolated shading
                # normal still allowed it) is absorbed, so no light leaks through closed meshes
                alive = alive & si.is_valid() & (dr.dot(si.n, ray.d) < 0)
                bsdf = si.bsdf(ray)
            return dr.select(first, result, 0.0), first, []

        def aov_names(self):
            return []

        def to_string(self):
            return f"PathIntegrator[max_depth={self.max_depth}, visibility={self.visibility}]"

    scalar = not dr.is_jit_v(mi.Float)
    mi.register_integrator("shadebench_path", lambda props: PathIntegrator(props))
    mi.register_bsdf("shadebench_phong_pb", lambda props: PhongPB(props))
    mi.register_bsdf("shadebench_blinn_pb", lambda props: BlinnPB(props))


def directional_albedo(mi, model: str, ka, kd, ks, n, cos_v: float, res: int = 256):
    """``a(V) = int f cos dw`` of the ``_pb`` BSDF for a viewer at ``cos_v`` from the normal,
    by the midpoint rule on a (theta, phi) grid of the hemisphere (per RGB channel), and the
    white-furnace estimate ``E[weight]`` of its sampling routine with as many samples."""
    import drjit as dr
    import numpy as np
    bsdf = mi.load_dict({"type": f"shadebench_{model}_pb", "ka": ka, "ks": ks, "n": n,
                         "kd_r": kd[0], "kd_g": kd[1], "kd_b": kd[2]})
    sin_v = math.sqrt(max(0.0, 1.0 - cos_v * cos_v))
    # quadrature in (cos theta, phi): dw = d(cos theta) d phi, so the midpoint rule is exact
    # to O(h^2) for smooth integrands; the lobe of n up to 1000 needs the fine grid
    m = res * 4
    u = (np.arange(m) + 0.5) / m
    ct, ph = np.meshgrid(u, 2 * np.pi * (np.arange(2 * m) + 0.5) / (2 * m), indexing="ij")
    st = np.sqrt(1 - ct ** 2)
    wo = np.stack([st * np.cos(ph), st * np.sin(ph), ct], -1).reshape(-1, 3)
    k = len(wo)
    si = dr.zeros(mi.SurfaceInteraction3f, k)
    si.wi = mi.Vector3f(np.full(k, sin_v, np.float32), np.zeros(k, np.float32),
                        np.full(k, cos_v, np.float32))
    ctx = mi.BSDFContext()
    val = np.array(bsdf.eval(ctx, si, mi.Vector3f(wo.T.astype(np.float32))))
    val = val.T if val.shape[0] == 3 else val
    quad = val.sum(0) * (1.0 / m) * (2 * np.pi / (2 * m))
    rng = np.random.default_rng(1)
    s1 = mi.Float(rng.random(k).astype(np.float32))
    s2 = mi.Point2f(rng.random(k).astype(np.float32), rng.random(k).astype(np.float32))
    _, weight = bsdf.sample(ctx, si, s1, s2)
    w = np.array(weight)
    w = w.T if w.shape[0] == 3 else w
    return quad, w.mean(0), w.std(0) / math.sqrt(k)
