"""Single scattering and direct light, estimated by Monte Carlo inside Mitsuba 3.

What is rendered is method.md §1's integral along the ray through each pixel's centre,

    L = ∫_a^b σ_s p(cos) E_l(x(t)) V(x(t)) exp(-σ_t (t - a)) dt + exp(-σ_t (b - a)) L_surface,

[a, b] the part of [0, T] inside the medium (T the first surface hit): what Mitsuba's `volpath`
with `max_depth = 2` computes, by a cheaper estimator. Mitsuba supplies the camera's rays
(`sensor.sample_ray` at pixel centres), the surfaces and their ray tracing (`ray_intersect`,
`ray_test`), the lights' emission towards a point (`Emitter.sample_direction`: intensity,
spot fall-off, projected texture, inverse square), the phase function and the BSDFs. This file
adds the sampling and the homogeneous medium's transmittance, which are closed forms:

- Point and spot lights: equiangular sampling (Kulla and Fajardo 2012, "Importance Sampling
  Techniques for Path Tracing in Participating Media"). With Δ the ray parameter of the foot of
  the perpendicular from the light and v the light's distance to the ray, the angle
  θ = atan((t - Δ) / v) is drawn uniformly in [θ_a, θ_b]: t = Δ + v tan θ, pdf(t) =
  v / ((θ_b - θ_a)(v² + (t - Δ)²)), which cancels the 1/s² of E_l exactly.
- Directional lights: t drawn with density ∝ exp(-σ (t - a)) on [a, b] (σ the mean of σ_t's
  channels), which cancels the view ray's transmittance; uniform where σ (b - a) is small.
- Strata: sample k of n draws u in [k/n, (k+1)/n) for every light, so a smooth integrand's
  error falls faster than 1/sqrt(n).
- The surfaces' direct light (delta lights: one shadow ray each) and the background are
  evaluated once, exactly.
- Transmittance: exp(-σ_t l), l the length of the segment inside the medium's box (slab test)
  or the whole segment where the medium is unbounded; a directional light is not attenuated
  before it enters the box, nor at all in an unbounded medium (scene-format.md).

Two halves with independent seeds give the estimate's noise: the mean M = (A + B) / 2 errs by
(e_A + e_B) / 2, and A - M = (e_A - e_B) / 2 has the same distribution, so the error of half A
against the mean is the mean's noise (`check.py`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import convert, mitsuba_env
from .scene import Scene

mi, dr = mitsuba_env.mi, mitsuba_env.dr

BIG = 1e30  # stands for an infinite length (0 * BIG stays 0 where a channel does not absorb)


def box_clip(o, d, lo, hi, t0, t1):
    """The part [enter, leave] of the segment o + t d, t in [t0, t1], inside the box
    [lo, hi] (slab test); enter > leave where it misses."""
    eps = 1e-30
    dd = mi.Vector3f(*(dr.select(dr.abs(c) < eps, eps, c) for c in (d.x, d.y, d.z)))
    inv = dr.rcp(dd)
    ta, tb = (mi.Vector3f(lo) - o) * inv, (mi.Vector3f(hi) - o) * inv
    near, far = dr.minimum(ta, tb), dr.maximum(ta, tb)
    enter = dr.maximum(t0, dr.maximum(near.x, dr.maximum(near.y, near.z)))
    leave = dr.minimum(t1, dr.minimum(far.x, dr.minimum(far.y, far.z)))
    return enter, leave


class SingleScattering:
    """Everything that does not change between samples: the Mitsuba objects, each pixel's ray,
    its first hit and medium segment, and the exact surface term."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.ms, self.emissive = convert.mitsuba_scene(scene)
        self.lights = [(l, convert.light(l)) for l in scene.lights]
        # The directional lights' maps (Mitsuba's directional emitter has none), by index.
        self.maps = {k: convert.light_map_texture(l) for k, l in enumerate(scene.lights) if l.kind == "directional" and l.light_map}
        cam = scene.camera
        self.width, self.height = cam.width, cam.height
        n = cam.width * cam.height
        idx = dr.arange(mi.UInt32, n)
        pos = mi.Point2f((mi.Float(idx % cam.width) + 0.5) / cam.width, (mi.Float(idx // cam.width) + 0.5) / cam.height)
        ray, _ = convert.sensor(cam).sample_ray(0.0, 0.5, pos, mi.Point2f(0.5, 0.5))
        # The eye itself, not Mitsuba's near-clip offset of it.
        self.o = mi.Point3f(*[float(c) for c in cam.position])
        self.d = dr.normalize(ray.d)
        primary = mi.Ray3f(self.o, self.d)
        self.si = self.ms.ray_intersect(primary)
        self.hit_t = dr.select(self.si.is_valid(), self.si.t, BIG)
        m = scene.medium
        if m is None:
            self.a, self.b = mi.Float(0.0), mi.Float(0.0)
        elif m.bounds is None:
            self.a, self.b = mi.Float(0.0), mi.Float(self.hit_t)
        else:
            self.a, self.b = box_clip(self.o, self.d, m.bounds[0], m.bounds[1], mi.Float(0.0), self.hit_t)
        if m is not None:
            self.sigma_t = mi.Color3f(*map(float, m.sigma_t))
            self.sigma_s = mi.Color3f(*map(float, m.sigma_s))
            self.phase = convert.phase(m.phase)
        self.a = dr.minimum(self.a, self.b)  # an empty segment where the ray misses the box
        dr.eval(self.si, self.a, self.b)
        self.surface = self._surface()
        dr.eval(self.surface)
        # Each spot's part of the medium segment, by the light's index.
        self.cone_segments = {}
        for k, (light, _) in enumerate(self.lights):
            if light.kind == "spot" and m is not None:
                self.cone_segments[k] = self._cone_segment(light)
                dr.make_opaque(self.cone_segments[k])

    def transmittance(self, length):
        if self.scene.medium is None:
            return mi.Color3f(1.0)
        return dr.exp(-self.sigma_t * dr.minimum(length, BIG))

    def medium_length(self, p, w, dist):
        """The length inside the medium of p + s w, s in [0, dist] (dist = BIG for a ray)."""
        m = self.scene.medium
        if m is None:
            return mi.Float(0.0)
        if m.bounds is None:
            return mi.Float(dist)
        enter, leave = box_clip(p, w, m.bounds[0], m.bounds[1], mi.Float(0.0), mi.Float(dist))
        return dr.maximum(leave - enter, 0.0)

    def _light_at(self, k, p, active):
        """(direction to light k, its distance or BIG, the emitted irradiance-like term at p
        before the medium: I/s² with fall-off and texture, or E times its map) from Mitsuba's
        emitter."""
        light, emitter = self.lights[k]
        it = dr.zeros(mi.Interaction3f, dr.width(p.x))
        it.p = p
        ds, spec = emitter.sample_direction(it, mi.Point2f(0.5, 0.5), active)
        dist = ds.dist if light.kind != "directional" else mi.Float(BIG)
        if k in self.maps:
            spec = spec * self._directional_map(light, self.maps[k], p, active)
        return ds.d, dist, spec

    def _directional_map(self, light, texture, p, active):
        """A directional light's map at p: s = 1/2 + (p - c)·right / w from the left,
        t = 1/2 - (p - c)·up' / h from the top (scene-format.md); 0 outside the rectangle."""
        right, up2 = convert.directional_map_frame(light)
        rel = p - mi.Point3f(*map(float, light.map_center))
        s = 0.5 + dr.dot(rel, mi.Vector3f(*map(float, right))) / light.map_size[0]
        t = 0.5 - dr.dot(rel, mi.Vector3f(*map(float, up2))) / light.map_size[1]
        si = dr.zeros(mi.SurfaceInteraction3f, dr.width(p.x))
        si.uv = mi.Point2f(s, t)
        inside = (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
        return dr.select(inside, texture.eval(si, active), 0.0)

    def _visible(self, p, w, dist, active):
        ray = mi.Ray3f(p, w)
        ray.maxt = dr.select(dist >= BIG, dr.largest(mi.Float), dist * (1.0 - 1e-5))
        return active & ~self.ms.ray_test(ray, active)

    def _light_path_medium(self, light, p, w, dist):
        """The length the light travels in the medium before p: to the light's position, or
        back to where a directional light enters the box (none in an unbounded medium)."""
        m = self.scene.medium
        if light.kind == "directional" and (m is None or m.bounds is None):
            return mi.Float(0.0)
        return self.medium_length(p, w, dist)

    def _surface(self):
        """Direct light on the first surface, its emission, and the background, attenuated."""
        si = self.si
        hit = si.is_valid()
        out = mi.Color3f(0.0)
        ctx = mi.BSDFContext()
        bsdf = si.bsdf(mi.Ray3f(self.o, self.d))
        for k, (light, _) in enumerate(self.lights):
            w, dist, spec = self._light_at(k, si.p, hit)
            # The shadow ray leaves the surface by 1e-6 (1 + max |p|) along the normal (about
            # 16 f32 steps of p) and aims at the light. Larger offsets move hard shadow edges:
            # 0.26 mm with the direction kept (as first written here), or Mitsuba's own
            # `spawn_ray_to` (also 0.26 mm), moved the shadow of the lamp shade's rim on the floor
            # by up to 2 mm, which flipped 235 (then 35) pixels whose centres lie that close to
            # the edge.
            scale = 1.0 + dr.maximum(dr.abs(si.p.x), dr.maximum(dr.abs(si.p.y), dr.abs(si.p.z)))
            p0 = si.p + si.n * (dr.sign(dr.dot(si.n, w)) * 1e-6 * scale)
            if light.kind != "directional":
                target = si.p + w * dist
                w, dist = dr.normalize(target - p0), dr.norm(target - p0)
            seen = self._visible(p0, w, dist, hit)
            f = bsdf.eval(ctx, si, si.to_local(w), hit)
            tr = self.transmittance(self._light_path_medium(light, si.p, w, dist))
            out += dr.select(seen, f * spec * tr, 0.0)
        for shape, emission in self.emissive:
            out += dr.select(hit & (si.shape == mi.ShapePtr(shape)), mi.Color3f(*map(float, emission)), 0.0)
        background = mi.Color3f(*map(float, self.scene.background))
        out = dr.select(hit, out, background)
        return out * self.transmittance(self.b - self.a)

    def _cone_segment(self, light):
        """The part of [a, b] inside a spot's cone, so that no sample is spent where the spot
        sheds nothing. The cone (half angle at most 90°) is convex, so a line meets it in one
        interval, bounded by roots of ((x - P)·n)² = cos² θ |x - P|². Solved about the foot F
        of the perpendicular from the light (t = Δ + τ, x - P = (F - P) + τ d): the
        coefficients are then of the order of v², the ray's distance to the light squared, not
        of |o - P|², and a ray passing a millimetre from the apex keeps its interval in f32
        (solved about the eye, such a ray lost its whole interval). Of the three pieces cut at
        the roots, those whose midpoint is inside are joined. The cone is widened by 1°: a
        sample outside it costs variance (the emitter returns 0), a lost piece would be bias."""
        o, d = self.o, self.d
        lp = mi.Point3f(*[float(c) for c in light.position])
        n = mi.Vector3f(*[float(c) for c in light.direction])
        cos = math.cos(math.radians(min(light.cone_deg + 1.0, 90.0)))
        delta = dr.dot(lp - o, d)
        f = (o - lp) + delta * d  # F - P, perpendicular to d
        a, b = self.a - delta, dr.minimum(self.b, BIG) - delta
        dn, fn = dr.dot(d, n), dr.dot(f, n)
        qa = dn * dn - cos * cos
        qb = 2.0 * dn * fn
        qc = fn * fn - cos * cos * dr.dot(f, f)
        disc = qb * qb - 4.0 * qa * qc
        root = dr.sqrt(dr.maximum(disc, 0.0))
        # Roots as q / qa and qc / q with q = -(qb + sign(qb) root) / 2: no cancellation.
        q = -0.5 * (qb + dr.select(qb >= 0, root, -root))
        r1 = dr.select(dr.abs(qa) > 1e-12, q / dr.select(dr.abs(qa) > 1e-12, qa, 1.0), -qc / dr.select(qb == 0, 1e-30, qb))
        r2 = dr.select(q != 0, qc / dr.select(q == 0, 1.0, q), r1)
        lo_r = dr.clip(dr.select(disc >= 0, dr.minimum(r1, r2), b), a, b)
        hi_r = dr.clip(dr.select(disc >= 0, dr.maximum(r1, r2), b), a, b)

        def inside(tau):
            x = f + tau * d
            return dr.dot(x, n) >= cos * dr.norm(x)

        start, end = mi.Float(BIG), mi.Float(-BIG)
        for s0, s1 in ((a, lo_r), (lo_r, hi_r), (hi_r, b)):
            hit = (s1 > s0) & inside(0.5 * (s0 + s1))
            start = dr.select(hit, dr.minimum(start, s0), start)
            end = dr.select(hit, dr.maximum(end, s1), end)
        return start + delta, end + delta

    def _point_sample(self, k, light, u):
        """σ_s p E_l V exp(-σ_t (t - a)) / pdf(t) at an equiangular sample t, over the part of
        the medium segment a spot's cone holds (all of it for a point light)."""
        o, d, a, b = self.o, self.d, self.a, self.b
        if k in self.cone_segments:
            a, b = self.cone_segments[k]
        lp = mi.Point3f(*[float(c) for c in light.position])
        delta = dr.dot(lp - o, d)
        v = dr.maximum(dr.norm(o + delta * d - lp), 1e-9)
        # θ_b below π/2 by a few f32 steps, so that t - Δ < 1e7 v and (t - Δ)² stays finite
        # (an infinite ray: the tail beyond 1e7 v carries less than 1e-7 of an unattenuated
        # integral, exp(-σ_t t) of the rest).
        th_a = dr.atan2(a - delta, v)
        th_b = dr.minimum(dr.atan2(dr.minimum(b, BIG) - delta, v), 0.5 * math.pi - 1e-7)
        t = delta + v * dr.tan(th_a + u * (th_b - th_a))
        t = dr.clip(t, a, b)
        inv_pdf = dr.maximum(th_b - th_a, 0.0) * (v * v + (t - delta) * (t - delta)) / v
        return t, inv_pdf

    def _directional_sample(self, u):
        a, b = self.a, self.b
        sigma = float(np.mean(self.scene.medium.sigma_t))
        span = dr.minimum(b - a, BIG)
        mass = 1.0 - dr.exp(-sigma * span)  # ∫_a^b σ exp(-σ (t - a)) dt
        exponential = mass > 1e-4
        # 1 - u·mass at least 1e-6: t - a at most 14/σ, where exp(-σ (t - a)) is still normal
        # (beyond, the weight would be 0·∞).
        t_exp = a - dr.log(dr.maximum(1.0 - u * mass, 1e-6)) / sigma if sigma > 0 else a
        inv_exp = mass / (sigma * dr.exp(-sigma * (t_exp - a))) if sigma > 0 else span
        t = dr.select(exponential, t_exp, a + u * span)
        return dr.clip(t, a, b), dr.select(exponential, inv_exp, span)

    def _scattering_sample(self, u):
        """One sample of every light's in-scattering at every pixel (u: the stratified
        uniform number of each light)."""
        out = mi.Color3f(0.0)
        active = self.b > self.a
        ctx = mi.PhaseFunctionContext()
        for k, ((light, emitter), ul) in enumerate(zip(self.lights, u)):
            if light.kind == "directional":
                t, inv_pdf = self._directional_sample(ul)
            else:
                t, inv_pdf = self._point_sample(k, light, ul)
            x = self.o + t * self.d
            w, dist, spec = self._light_at(k, x, active)
            seen = self._visible(x, w, dist, active)
            mei = dr.zeros(mi.MediumInteraction3f, dr.width(x.x))
            mei.p, mei.wi = x, -self.d
            mei.sh_frame = mi.Frame3f(mei.wi)
            p_val, _ = self.phase.eval_pdf(ctx, mei, w, active)
            tr = self.transmittance(self._light_path_medium(light, x, w, dist) + (t - self.a))
            # (an empty cone segment has inv_pdf 0 and t anywhere: select, do not multiply)
            out += dr.select(seen & (inv_pdf > 0), self.sigma_s * p_val * spec * tr * inv_pdf, 0.0)
        return out

    def scattering(self, samples: int, seed: int, progress=None) -> np.ndarray:
        """The in-scattered radiance, averaged over `samples` stratified samples a pixel."""
        n = self.width * self.height
        acc = mi.Color3f(0.0)
        if self.scene.medium is None or not self.lights or samples == 0:
            return np.zeros((self.height, self.width, 3))
        rng = mi.PCG32(size=n, initstate=mi.UInt64(seed), initseq=dr.arange(mi.UInt64, n))
        start = time.monotonic()
        # The stratum as an array in memory (a Python number would be a literal in the kernel,
        # a new kernel to compile for every sample).
        stratum = dr.opaque(mi.Float, 0.0, n)
        for k in range(samples):
            u = [(stratum + rng.next_float32()) / samples for _ in self.lights]
            acc += self._scattering_sample(u)
            stratum += 1.0
            # Into memory, each of them: dr.eval leaves a literal (a one-pixel image's random
            # state, the stratum) a literal, and a literal is compiled into the kernel.
            dr.make_opaque(acc, rng, stratum)
            if progress is not None and ((k + 1) % 16 == 0 or k + 1 == samples):
                dr.sync_thread()  # kernels run asynchronously: report what is done
                progress(k + 1, samples, time.monotonic() - start)
        return self._image(acc / samples)

    def _image(self, c) -> np.ndarray:
        return np.array(mi.TensorXf(dr.ravel(c), shape=(self.height, self.width, 3)), dtype=np.float64)

    def surface_image(self) -> np.ndarray:
        return self._image(self.surface)


def render_halves(scene: Scene, samples: int, seed: int = 1, progress=None):
    """Two independent estimates of `samples / 2` samples a pixel each, (H, W, 3) arrays."""
    r = SingleScattering(scene)
    half = max(samples // 2, 1)
    surface = r.surface_image()
    a = surface + r.scattering(half, seed, progress)
    b = surface + r.scattering(half, seed + 7919, progress)
    return a, b

