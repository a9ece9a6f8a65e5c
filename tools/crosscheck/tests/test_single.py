"""The single-scattering estimator against brute-force quadrature of method.md §1's integral,
written out here in numpy (the medium, the lights and a sphere's shadow in closed form).

Run: tools/crosscheck/run -m unittest discover -s tools/crosscheck/tests
"""

from __future__ import annotations

import math
import unittest

import numpy as np
from support import hg, parse

from crosscheck import single

ONE_PIXEL = """
[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 1.0, 0.0]
fov_y_deg = 10.0
width = 1
height = 1
"""


def sphere_blocks(p, w, dist, centre, radius):
    """Whether the segments p + s w, s in (0, dist), meet the sphere (w unit)."""
    oc = p - centre
    b = np.sum(oc * w, axis=-1)
    c = np.sum(oc * oc, axis=-1) - radius * radius
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    s0, s1 = -b - root, -b + root
    return (disc > 0) & (s1 > 0) & (s0 < dist)


def estimate(text: str, samples: int) -> np.ndarray:
    s = parse(text)
    r = single.SingleScattering(s)
    return (r.surface_image() + r.scattering(samples, 1))[0, 0]


class AgainstQuadrature(unittest.TestCase):
    def test_a_point_light_in_an_unbounded_medium(self):
        # The ray along -z from (0, 1, 4) passes 0.3 m from the light at (0.3, 1, 1).
        g, sigma_t, albedo, intensity = 0.5, np.array([0.2, 0.3, 0.5]), 0.8, np.array([5.0, 4.0, 3.0])
        text = ONE_PIXEL + f"""
[medium]
sigma_t = {sigma_t.tolist()}
albedo = [{albedo}, {albedo}, {albedo}]
phase = {{ model = "henyey-greenstein", g = {g} }}
[[lights]]
type = "point"
position = [0.3, 1.0, 1.0]
intensity = {intensity.tolist()}
"""
        # Quadrature in the angle seen from the light, t = 3 + 0.3 tan(θ), θ from atan(-3/0.3)
        # to π/2: the integrand σ_s p I exp(-σ_t (s + t)) / s² dt becomes smooth in θ.
        theta = np.linspace(math.atan2(-3.0, 0.3), math.pi / 2, 400_001)[:-1]
        t = 3.0 + 0.3 * np.tan(theta)
        x = np.array([0.0, 1.0, 4.0]) + t[:, None] * np.array([0.0, 0.0, -1.0])
        to_light = np.array([0.3, 1.0, 1.0]) - x
        s = np.linalg.norm(to_light, axis=1)
        cos = np.sum((-to_light / s[:, None]) * np.array([0.0, 0.0, 1.0]), axis=1)
        dt = 0.3 / np.cos(theta) ** 2
        f = albedo * sigma_t[None, :] * hg(g, cos)[:, None] * intensity * np.exp(-sigma_t[None, :] * (s + t)[:, None]) / (s * s)[:, None]
        want = np.trapezoid(f * dt[:, None], theta, axis=0)
        np.testing.assert_allclose(estimate(text, 2048), want, rtol=2e-3)

    def test_a_directional_light_in_a_box_behind_a_sphere(self):
        # The medium fills a box; the sun comes down at an angle; a sphere above the ray casts
        # a shadow across it. Uniform quadrature with the shadow and the box in closed form.
        sigma_t, g = 0.4, -0.3
        d_sun = np.array([0.3, -1.0, 0.2])
        d_sun /= np.linalg.norm(d_sun)
        lo, hi = np.array([-2.0, 0.0, -3.0]), np.array([2.0, 2.5, 3.0])
        centre, radius = np.array([-0.24, 1.8, 0.5]), 0.3
        text = ONE_PIXEL + f"""
[medium]
sigma_t = [{sigma_t}, {sigma_t}, {sigma_t}]
albedo = [0.9, 0.9, 0.9]
phase = {{ model = "henyey-greenstein", g = {g} }}
bounds = {{ min = {lo.tolist()}, max = {hi.tolist()} }}
[[lights]]
type = "directional"
direction = {d_sun.tolist()}
irradiance = [2.0, 2.0, 2.0]
[[objects]]
shape = "sphere"
center = {centre.tolist()}
radius = {radius}
"""
        # The view ray enters the box at z = 3 (t = 1) and leaves at z = -3 (t = 7).
        t = np.linspace(1.0, 7.0, 2_000_001)
        x = np.array([0.0, 1.0, 4.0]) + t[:, None] * np.array([0.0, 0.0, -1.0])
        w = -d_sun
        # The sun's path inside the box back from x: to the box's exit along w.
        with np.errstate(divide="ignore"):
            exits = np.where(w > 0, (hi - x) / w, np.where(w < 0, (lo - x) / w, np.inf))
        s_in = exits.min(axis=1)
        lit = ~sphere_blocks(x, w[None, :], np.inf, centre, radius)
        cos = float(d_sun @ np.array([0.0, 0.0, 1.0]))
        f = 0.9 * sigma_t * hg(g, cos) * 2.0 * np.exp(-sigma_t * (s_in + (t - 1.0))) * lit
        want = np.trapezoid(f, t)
        self.assertLess(lit.mean(), 0.99)  # the shadow does cross the ray
        got = estimate(text, 4096)
        np.testing.assert_allclose(got, [want] * 3, rtol=2e-3)

    def test_a_spot_across_the_ray(self):
        # A spot above the ray, pointing down and forwards: its cone (with a soft edge) crosses
        # the ray over a part of it; a second ray misses the cone and must read 0.
        pos, axis = np.array([0.2, 2.5, 0.0]), np.array([0.0, -1.0, 0.4])
        axis /= np.linalg.norm(axis)
        cone, edge, sigma_t = 25.0, 6.0, 0.3
        text = ONE_PIXEL + f"""
[medium]
sigma_t = [{sigma_t}, {sigma_t}, {sigma_t}]
albedo = [1.0, 1.0, 1.0]
[[lights]]
type = "spot"
position = {pos.tolist()}
direction = {axis.tolist()}
intensity = [8.0, 8.0, 8.0]
cone_deg = {cone}
edge_deg = {edge}
"""
        t = np.linspace(0.0, 60.0, 3_000_001)
        x = np.array([0.0, 1.0, 4.0]) + t[:, None] * np.array([0.0, 0.0, -1.0])
        w = x - pos
        s = np.linalg.norm(w, axis=1)
        angle = np.degrees(np.arccos(np.clip(w @ axis / s, -1, 1)))
        profile = np.clip((cone - angle) / edge, 0.0, 1.0)
        f = sigma_t / (4 * math.pi) * 8.0 * profile * np.exp(-sigma_t * (s + t)) / s**2
        want = np.trapezoid(f, t)
        self.assertGreater(profile.max(), 0.99)
        self.assertGreater((profile == 0).mean(), 0.5)  # most of the ray is outside the cone
        np.testing.assert_allclose(estimate(text, 1024), [want] * 3, rtol=2e-3)
        missed = text.replace("look_at = [0.0, 1.0, 0.0]", "look_at = [0.0, 1.0, 8.0]")
        np.testing.assert_array_equal(estimate(missed, 16), [0.0, 0.0, 0.0])

    def test_rays_that_pass_a_spot_s_apex(self):
        # The eye 10 m from a spot; rays 1 mm and 1 cm past its position, inside its cone: the
        # glow in 1/v that equiangular sampling must find (and the cone interval must keep).
        for miss in (1e-3, 1e-2):
            pos = np.array([miss, 1.0, -6.0])
            axis = np.array([0.0, 0.0, 1.0])  # towards the eye: the ray runs along the axis
            text = ONE_PIXEL + f"""
[medium]
sigma_t = [0.2, 0.2, 0.2]
albedo = [1.0, 1.0, 1.0]
[[lights]]
type = "spot"
position = {pos.tolist()}
direction = {axis.tolist()}
intensity = [3.0, 3.0, 3.0]
cone_deg = 30.0
"""
            # The ray from (0, 1, 4) along -z; t = 10 + miss tan θ, θ over (-π/2, π/2): only
            # θ < 0 (in front of the light, t < 10) lies in the cone, up to 30° off the axis.
            theta = np.linspace(math.atan2(-10.0, miss), math.pi / 2, 2_000_001)[:-1]
            t = 10.0 + miss * np.tan(theta)
            x = np.array([0.0, 1.0, 4.0]) + t[:, None] * np.array([0.0, 0.0, -1.0])
            w = x - pos
            s = np.linalg.norm(w, axis=1)
            inside = (w @ axis) >= s * math.cos(math.radians(30.0))
            dt = miss / np.cos(theta) ** 2
            f = 0.2 / (4 * math.pi) * 3.0 * inside * np.exp(-0.2 * (s + t)) / s**2 * dt
            want = np.trapezoid(f, theta)
            np.testing.assert_allclose(estimate(text, 1024), [want] * 3, rtol=2e-3, err_msg=f"{miss} m")

    def test_a_lit_surface_behind_the_medium(self):
        # No scattering (albedo 0): the floor's Lambertian light, attenuated both ways.
        text = """
[camera]
position = [0.0, 2.0, 0.0]
look_at = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov_y_deg = 10.0
width = 1
height = 1
[medium]
sigma_t = [0.1, 0.2, 0.3]
albedo = [0.0, 0.0, 0.0]
[[lights]]
type = "point"
position = [1.0, 1.5, 0.0]
intensity = [10.0, 10.0, 10.0]
[[objects]]
shape = "quad"
corner = [-5.0, 0.0, 5.0]
edge_u = [10.0, 0.0, 0.0]
edge_v = [0.0, 0.0, -10.0]
albedo = [0.6, 0.6, 0.6]
"""
        s2 = 1.0 + 1.5**2
        cos = 1.5 / math.sqrt(s2)
        sigma = np.array([0.1, 0.2, 0.3])
        want = 0.6 / math.pi * 10.0 / s2 * cos * np.exp(-sigma * math.sqrt(s2)) * np.exp(-sigma * 2.0)
        np.testing.assert_allclose(estimate(text, 1), want, rtol=1e-4)


if __name__ == "__main__":
    unittest.main()
