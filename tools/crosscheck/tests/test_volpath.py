"""The single-scattering estimator against Mitsuba's own `volpath` with `max_depth = 2`
(single scattering plus the surfaces' direct light), on the same pixel-centre rays: the
estimator written here must agree with Mitsuba's integrator within its statistical error.

Run: tools/crosscheck/run -m unittest discover -s tools/crosscheck/tests
"""

from __future__ import annotations

import math
import sys
import unittest

import numpy as np
from support import parse

from crosscheck import convert, single
from crosscheck.mitsuba_env import dr, mi

# A homogeneous medium everywhere, a point light and a spot, and a sphere that shadows part of
# the view and is lit itself.
TEXT = """
[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 1.0, 0.0]
fov_y_deg = 30.0
width = 4
height = 3
[medium]
sigma_t = [0.3, 0.3, 0.3]
albedo = [0.8, 0.8, 0.8]
phase = { model = "henyey-greenstein", g = 0.4 }
[[lights]]
type = "point"
position = [0.3, 1.4, 0.5]
intensity = [5.0, 5.0, 5.0]
[[lights]]
type = "spot"
position = [-0.6, 2.2, 1.0]
direction = [0.3, -1.0, -0.2]
intensity = [9.0, 9.0, 9.0]
cone_deg = 30.0
edge_deg = 5.0
[[objects]]
shape = "sphere"
center = [0.1, 1.1, 1.5]
radius = 0.2
albedo = [0.6, 0.6, 0.6]
"""

PATHS = 200_000  # volpath's paths a pixel


class AgainstVolpath(unittest.TestCase):
    def test_the_estimator_is_mitsuba_s_volpath_at_depth_two(self):
        s = parse(TEXT)
        r = single.SingleScattering(s)
        ours = (r.surface_image() + r.scattering(4096, 1))[..., 0].reshape(-1)

        m = s.medium
        medium = mi.load_dict(
            {"type": "homogeneous", "sigma_t": float(m.sigma_t[0]), "albedo": float(m.albedo[0]), "phase": {"type": "hg", "g": m.phase.g}}
        )
        d: dict = {"type": "scene"}
        for k, l in enumerate(s.lights):
            d[f"light_{k}"] = convert.light_dict(l) | {"medium": medium}  # the converter's, in the medium
        d["ball"] = convert.shape(s.objects[0], "ball") | {"interior": medium, "exterior": medium}
        ms = mi.load_dict(d)
        volpath = mi.load_dict({"type": "volpath", "max_depth": 2, "rr_depth": 100})

        w, h = s.camera.width, s.camera.height
        idx = dr.arange(mi.UInt32, w * h * PATHS)
        pixel = idx // PATHS
        pos = mi.Point2f((mi.Float(pixel % w) + 0.5) / w, (mi.Float(pixel // w) + 0.5) / h)
        ray, _ = convert.sensor(s.camera).sample_ray(0.0, 0.5, pos, mi.Point2f(0.5, 0.5))
        ray = mi.RayDifferential3f(mi.Ray3f(mi.Point3f(*map(float, s.camera.position)), dr.normalize(ray.d)))
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(3, w * h * PATHS)
        value, _, _ = volpath.sample(ms, sampler, ray, medium)
        paths = np.array(value[0]).reshape(w * h, PATHS)
        mean, error = paths.mean(axis=1), paths.std(axis=1) / math.sqrt(PATHS)
        z = (ours - mean) / error
        for k in range(w * h):
            print(f"pixel {k}: ours {ours[k]:.6f}, volpath {mean[k]:.6f} ± {error[k]:.6f} (z {z[k]:+.1f})", file=sys.stderr)
        self.assertTrue(np.all(np.abs(z) < 4.5), f"z = {np.round(z, 1)}")
        # All together: the pixels' z are as a standard normal's (chi-square of 12 degrees of
        # freedom below its 99.9 % point, 32.9).
        self.assertLess(float(np.sum(z * z)), 32.9)


if __name__ == "__main__":
    unittest.main()
