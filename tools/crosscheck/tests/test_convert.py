"""The converter's unit tests: each camera, phase, light and shape maps to what Mitsuba
expects, checked against scene-format.md's formulas written out here in numpy.

Run: tools/crosscheck/run -m unittest discover -s tools/crosscheck/tests
"""

from __future__ import annotations

import math
import unittest

import numpy as np
from support import REPO, hg, parse

from crosscheck import convert, scene
from crosscheck.mitsuba_env import dr, mi


CAMERA = """
[camera]
position = [0.3, 1.2, 4.0]
look_at = [0.1, 1.0, 0.0]
up = [0.0, 1.0, 0.2]
fov_y_deg = 40.0
width = 7
height = 5
"""


def emitted(emitter, points):
    """Mitsuba's (direction to the light, I/s² or E) at each point."""
    it = dr.zeros(mi.Interaction3f, len(points))
    it.p = mi.Point3f(*[mi.Float(points[:, k].astype(np.float32)) for k in range(3)])
    ds, spec = emitter.sample_direction(it, mi.Point2f(0.5, 0.5))
    # A constant (a directional light's) comes back one wide: broadcast it to the points.
    d = np.broadcast_to(np.array(ds.d).reshape(3, -1).T, points.shape)
    return d, np.broadcast_to(np.array(spec).reshape(3, -1).T, points.shape)


class Camera(unittest.TestCase):
    def test_mitsuba_shoots_the_rays_of_method_md(self):
        s = parse(CAMERA)
        origin, want = scene.pixel_rays(s.camera)
        w, h = s.camera.width, s.camera.height
        j, i = np.mgrid[0:h, 0:w]
        pos = mi.Point2f(mi.Float(((i.ravel() + 0.5) / w).astype(np.float32)), mi.Float(((j.ravel() + 0.5) / h).astype(np.float32)))
        ray, _ = convert.sensor(s.camera).sample_ray(0.0, 0.5, pos, mi.Point2f(0.5, 0.5))
        got = np.array(dr.normalize(ray.d)).reshape(3, -1).T.reshape(h, w, 3)
        np.testing.assert_allclose(got, want, atol=2e-6)
        # The corners, to be sure of the orientation: top-left looks up and to the left.
        self.assertGreater(got[0, 0] @ np.cross(want[2, 3], s.camera.up), -1.0)


class Phase(unittest.TestCase):
    def eval(self, p, view_dir, to_light):
        mei = dr.zeros(mi.MediumInteraction3f)
        mei.wi = mi.Vector3f(*map(float, -view_dir))
        mei.sh_frame = mi.Frame3f(mei.wi)
        v, _ = convert.phase(p).eval_pdf(mi.PhaseFunctionContext(), mei, mi.Vector3f(*map(float, to_light)))
        return float(np.array(v).ravel()[0])

    def test_henyey_greenstein_has_airlight_s_sign(self):
        rng = np.random.default_rng(3)
        for g in (-0.7, 0.3, 0.85):
            for _ in range(10):
                d = rng.normal(size=3)
                d /= np.linalg.norm(d)
                w = rng.normal(size=3)
                w /= np.linalg.norm(w)
                # cos between the light's direction of travel (-w: from the light towards x)
                # and the direction towards the viewer (-d).
                cos = float((-w) @ (-d))
                self.assertAlmostEqual(self.eval(scene.Phase("henyey-greenstein", g), d, w), hg(g, cos), delta=1e-5 * hg(g, cos))

    def test_isotropic_and_rayleigh(self):
        d, w = np.array([0.0, 0.0, 1.0]), np.array([0.6, 0.0, 0.8])
        self.assertAlmostEqual(self.eval(scene.Phase("isotropic"), d, w), 1 / (4 * math.pi), places=6)
        self.assertAlmostEqual(self.eval(scene.Phase("rayleigh"), d, w), 3 / (16 * math.pi) * (1 + 0.8**2), places=6)


def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def bilinear_clamped(img, s, t):
    """scene-format.md: bilinear between texel centres, clamp to edge; s from the left, t from the top."""
    h, w, _ = img.shape
    x, y = s * w - 0.5, t * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]

    def at(xx, yy):
        return img[np.clip(yy, 0, h - 1), np.clip(xx, 0, w - 1)]

    return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) + (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy


class Lights(unittest.TestCase):
    def test_point_light_is_intensity_over_distance_squared(self):
        s = parse(CAMERA + '[[lights]]\ntype = "point"\nposition = [1.0, 2.0, 3.0]\nintensity = [4.0, 5.0, 6.0]\n')
        p = np.array([[1.0, 2.0, 1.0], [3.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
        d, spec = emitted(convert.light(s.lights[0]), p)
        s2 = np.sum((p - [1.0, 2.0, 3.0]) ** 2, axis=1)
        np.testing.assert_allclose(spec, np.array([4.0, 5.0, 6.0])[None, :] / s2[:, None], rtol=1e-5)

    def test_directional_light_is_its_irradiance_towards_the_light(self):
        s = parse(CAMERA + '[[lights]]\ntype = "directional"\ndirection = [0.0, -2.0, 1.0]\nirradiance = [1.0, 2.0, 3.0]\n')
        d, spec = emitted(convert.light(s.lights[0]), np.array([[0.0, 0.0, 0.0], [5.0, 1.0, -2.0]]))
        np.testing.assert_allclose(spec, [[1.0, 2.0, 3.0]] * 2, rtol=1e-6)
        np.testing.assert_allclose(d, [np.array([0.0, 2.0, -1.0]) / math.sqrt(5)] * 2, atol=1e-6)

    def spot_profile(self, cone, edge, angle):
        return np.clip((cone - angle) / edge, 0.0, 1.0) if edge > 0 else (angle < cone).astype(float)

    def test_spot_falls_off_linearly_in_angle_over_its_edge(self):
        s = parse(CAMERA + '[[lights]]\ntype = "spot"\nposition = [0.0, 3.0, 0.0]\ndirection = [0.2, -1.0, 0.1]\n'
                  'intensity = [10.0, 10.0, 10.0]\ncone_deg = 30.0\nedge_deg = 8.0\n')
        axis = s.lights[0].direction
        rng = np.random.default_rng(5)
        # Directions at angles 0..35 degrees from the axis, around it at random, at distance 2.
        perp = np.cross(axis, [1.0, 0.0, 0.0])
        perp /= np.linalg.norm(perp)
        angles = np.radians(np.linspace(0.0, 35.0, 71))
        pts = []
        for a in angles:
            phi = rng.uniform(0, 2 * math.pi)
            q = perp * math.cos(phi) + np.cross(axis, perp) * math.sin(phi)
            pts.append(np.array([0.0, 3.0, 0.0]) + 2.0 * (axis * math.cos(a) + q * math.sin(a)))
        _, spec = emitted(convert.light(s.lights[0]), np.array(pts))
        want = 10.0 / 4.0 * self.spot_profile(30.0, 8.0, np.degrees(angles))
        np.testing.assert_allclose(spec[:, 0], want, atol=2e-4)

    def test_spot_light_map_is_projected_as_scene_format_says(self):
        for texture in ("orientation.png", "gobo.png"):
            s = parse(
                CAMERA + '[[lights]]\ntype = "spot"\nposition = [0.5, 3.0, -1.0]\ndirection = [0.3, -1.0, 0.2]\n'
                f'intensity = [7.0, 7.0, 7.0]\ncone_deg = 28.0\nlight_map = "{REPO}/scenes/textures/{texture}"\n'
            )
            l = s.lights[0]
            raw = np.array(mi.Bitmap(str(l.light_map)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True))
            linear = srgb_to_linear(raw)
            right = np.cross(l.direction, l.up)
            right /= np.linalg.norm(right)
            up2 = np.cross(right, l.direction)
            rng = np.random.default_rng(11)
            tan = math.tan(math.radians(28.0))
            # Points whose (x, y) = (w.right, w.up') / w.direction fill the cone's square.
            xy = rng.uniform(-0.6, 0.6, size=(400, 2)) * tan
            xy = xy[np.hypot(xy[:, 0], xy[:, 1]) < 0.95 * tan]
            w = l.direction[None, :] + xy[:, :1] * right + xy[:, 1:] * up2
            pts = l.position + 1.5 * w / np.linalg.norm(w, axis=1, keepdims=True)
            _, spec = emitted(convert.light(l), pts)
            want = 7.0 / 1.5**2 * bilinear_clamped(linear, (1 + xy[:, 0] / tan) / 2, (1 - xy[:, 1] / tan) / 2)
            np.testing.assert_allclose(spec, want, atol=2e-3 * 7.0 / 1.5**2, err_msg=texture)

    def test_a_directional_light_map_is_projected_along_the_light(self):
        from crosscheck import single

        s = parse(
            CAMERA + '[[lights]]\ntype = "directional"\ndirection = [0.4, -1.0, 0.3]\nirradiance = [3.0, 3.0, 3.0]\n'
            f'light_map = "{REPO}/scenes/textures/stained_glass.png"\nlight_map_size = [2.4, 2.6]\nlight_map_center = [0.5, 1.0, -1.0]\n'
        )
        l = s.lights[0]
        raw = np.array(mi.Bitmap(str(l.light_map)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True))
        right, up2 = convert.directional_map_frame(l)
        self.assertAlmostEqual(float(right @ l.direction), 0.0)
        rng = np.random.default_rng(4)
        # Points anywhere along the light (the map does not change along it), some outside.
        st = rng.uniform(-0.1, 1.1, size=(500, 2))
        along = rng.uniform(-3, 3, size=(500, 1))
        pts = l.map_center + (st[:, :1] - 0.5) * 2.4 * right - (st[:, 1:] - 0.5) * 2.6 * up2 + along * l.direction
        r = single.SingleScattering(s)
        _, _, spec = r._light_at(0, mi.Point3f(*pts.T.astype(np.float32)), mi.Bool(True))
        got = np.broadcast_to(np.array(spec).reshape(3, -1).T, pts.shape)
        inside = np.all((st >= 0) & (st <= 1), axis=1)
        want = 3.0 * bilinear_clamped(srgb_to_linear(raw), st[:, 0], st[:, 1]) * inside[:, None]
        edge = np.any(np.abs(st - np.round(st)) < 1e-3, axis=1)  # f32 positions at the border
        np.testing.assert_allclose(got[~edge], want[~edge], atol=3e-3 * 3.0)
        self.assertGreater(inside.sum(), 300)
        self.assertLess(inside.sum(), 480)

    def test_the_light_map_is_decoded_from_srgb(self):
        path = REPO / "scenes/textures/lamp_pattern.png"
        raw = np.array(mi.Bitmap(str(path)).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.UInt8, srgb_gamma=True))
        np.testing.assert_allclose(np.array(convert.light_map_bitmap(path)), srgb_to_linear(raw), atol=1e-5)


def first_hits(ms, origins, dirs):
    ray = mi.Ray3f(mi.Point3f(*origins.T.astype(np.float32)), mi.Vector3f(*dirs.T.astype(np.float32)))
    si = ms.ray_intersect(ray)
    t = np.array(si.t)
    return np.where(np.array(si.is_valid()), t, np.inf), si


class Shapes(unittest.TestCase):
    def test_box_sphere_and_quad_are_where_the_scene_puts_them(self):
        s = parse(
            CAMERA
            + '[[objects]]\nshape = "box"\nmin = [-1.0, 0.0, -2.0]\nmax = [1.0, 0.5, -1.0]\n'
            + '[[objects]]\nshape = "sphere"\ncenter = [5.0, 0.0, 0.0]\nradius = 0.5\n'
            + '[[objects]]\nshape = "quad"\ncorner = [-1.0, 3.0, -1.0]\nedge_u = [2.0, 0.0, 0.0]\nedge_v = [0.5, 0.0, 2.0]\n'
        )
        ms, _ = convert.mitsuba_scene(s)
        o = np.array([[0.0, 0.25, 3.0], [0.9, 0.1, 3.0], [5.0, 0.0, 3.0], [0.0, 0.0, 0.0], [1.3, 0.0, 0.0], [-1.05, 0.0, 0.0], [1.4, 0.0, 0.9]])
        d = np.array([[0, 0, -1.0], [0, 0, -1.0], [0, 0, -1.0], [0, 1.0, 0], [0, 1.0, 0], [0, 1.0, 0], [0, 1.0, 0]])
        t, _ = first_hits(ms, o, d)
        # box front at z = -1; sphere front at z = 0.5; the quad (a parallelogram at y = 3)
        # spans x in [-1 + 0.25 z', 1 + 0.25 z'] for z' = z + 1 in [0, 2].
        np.testing.assert_allclose(t, [4.0, 4.0, 2.5, 3.0, np.inf, np.inf, 3.0], rtol=1e-5)

    def test_a_quad_is_lit_on_the_side_of_edge_u_cross_edge_v_only(self):
        s = parse(CAMERA + '[[objects]]\nshape = "quad"\ncorner = [-1.0, 0.0, -1.0]\nedge_u = [2.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 2.0]\nalbedo = [0.8, 0.8, 0.8]\n')
        # edge_u x edge_v = (2,0,0) x (0,0,2) = (0,-4,0): the lit side faces -y.
        ms, _ = convert.mitsuba_scene(s)
        for y, lit in ((-2.0, True), (2.0, False)):
            _, si = first_hits(ms, np.array([[0.0, y, 0.0]]), np.array([[0.0, -np.sign(y), 0.0]]))
            f = si.bsdf().eval(mi.BSDFContext(), si, si.to_local(mi.Vector3f(0.0, float(np.sign(y)), 0.0)))
            value = float(np.array(f).ravel()[0])
            self.assertAlmostEqual(value, 0.8 / math.pi if lit else 0.0, places=5, msg=f"seen from y = {y}")

    def test_mesh_placement_rotates_x_then_y_then_z(self):
        r = convert.rotation(np.array([90.0, 90.0, 0.0]))
        # Rx(90) takes +y to +z; Ry(90) takes +z to +x.
        np.testing.assert_allclose(r @ [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], atol=1e-12)

    def test_the_gltf_and_obj_columns_are_the_same_surface(self):
        # tools/make_assets.py writes the same column as .glb and .obj; the glTF reader here
        # and Mitsuba's OBJ reader, each placed by the converter, must agree.
        place = 'translate = [0.4, -0.1, 0.2]\nrotate_deg = [10.0, 30.0, -5.0]\nscale = [1.2, 0.9, 1.1]\n'
        hits = []
        for f in ("column.glb", "column.obj"):
            s = parse(CAMERA + f'[[objects]]\nshape = "mesh"\nfile = "{REPO}/scenes/models/{f}"\n' + place)
            ms, _ = convert.mitsuba_scene(s)
            rng = np.random.default_rng(2)
            o = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(0, 3, 200), np.full(200, 5.0)])
            d = np.tile([0.0, 0.0, -1.0], (200, 1))
            hits.append(first_hits(ms, o, d)[0])
        self.assertGreater(np.isfinite(hits[0]).sum(), 30)
        np.testing.assert_allclose(hits[0], hits[1], rtol=1e-5)


class Refusals(unittest.TestCase):
    def test_what_mitsuba_cannot_express_is_refused_naming_the_field(self):
        cases = {
            '[medium]\nsigma_t = [0.1, 0.1, 0.1]\nphase = { model = "schlick", g = 0.3 }\n': "medium.phase.model",
            '[medium]\nsigma_t = [0.1, 0.1, 0.1]\nphase = { model = "cornette-shanks", g = 0.3 }\n': "medium.phase.model",
            '[atmosphere]\npreset = "earth"\n': "atmosphere",
        }
        for text, field in cases.items():
            with self.assertRaises(scene.Refused) as e:
                parse(CAMERA + text)
            self.assertIn(field, str(e.exception))
            self.assertIn("test.toml", str(e.exception))

    def test_an_unknown_field_is_an_error(self):
        with self.assertRaises(scene.SceneError) as e:
            parse(CAMERA + '[[lights]]\ntype = "point"\nposition = [0.0, 0.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\ncolour = 3\n')
        self.assertIn("lights[0].colour", str(e.exception))


if __name__ == "__main__":
    unittest.main()
