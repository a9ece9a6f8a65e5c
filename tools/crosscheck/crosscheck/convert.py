"""An airlight scene (`scene.Scene`) as Mitsuba 3 objects: the sensor, the surfaces and the
lights, each mapped to the Mitsuba plugin with the same meaning.

- Camera: `perspective` with `fov_axis = "y"`, looking from `position` at `look_at`; the
  integrator shoots its rays through pixel centres with `sensor.sample_ray` (no pixel filter,
  as airlight's images have none). Tested against method.md's formula.
- Point light: `point`, `intensity` in W/sr.
- Spot light: `spot`, `cutoff_angle = cone_deg`, `beam_width = cone_deg - edge_deg`: Mitsuba's
  fall-off is linear in angle between them, as airlight's is. The light map becomes its
  `texture` (decoded from sRGB to linear, clamped at the edges, bilinear); Mitsuba spans the
  texture over the square of side 2 tan(cutoff) as airlight does, and the spot's frame is
  built with `up` reversed so that the image is the right way round (Mitsuba's `look_at`
  makes local x point to the left). Tested against scene-format.md's projection.
- Directional light: `directional`, `irradiance` in W/m². Mitsuba's has no projected texture:
  its light map is a `bitmap` texture (`light_map_texture`) that the integrator reads at the
  point's orthographic coordinates (`directional_map_uv`, scene-format.md's formula), zero
  outside the rectangle.
- Surfaces: `diffuse` (Lambertian, `reflectance = albedo`), inside `twosided` for spheres,
  boxes and meshes (each side lit by the lights on its side) and alone for quads (one-sided:
  the back is black). Emission is kept beside its shape, not as a Mitsuba area emitter, which
  would be one-sided where airlight's emission is seen from both sides.
- Shapes: `sphere`; a box is a `cube` scaled into place; a quad a `rectangle` whose local x
  and y are half its edges and z their cross product; a mesh an `obj` (Mitsuba's reader) or,
  for glTF, a `mesh` built from the triangles `gltf_mesh` reads, placed as
  `translate + Rz Ry Rx (scale p)` with face normals.

The medium is not a Mitsuba object: the integrator (`single.py`) integrates the homogeneous
medium itself, with Mitsuba's phase function (`hg`, `isotropic`, `rayleigh`: `phase`).
"""

from __future__ import annotations

import math

import numpy as np

from . import mitsuba_env
from .gltf_mesh import triangles
from .scene import Camera, Light, Object, Phase, Scene, SceneError

mi = mitsuba_env.mi
Transform = mi.ScalarTransform4f


def _rgb(v) -> dict:
    return {"type": "rgb", "value": [float(x) for x in v]}


def sensor(camera: Camera):
    """Mitsuba's pinhole with airlight's camera."""
    return mi.load_dict(
        {
            "type": "perspective",
            "fov_axis": "y",
            "fov": float(camera.fov_y_deg),
            "near_clip": 1e-4,
            "far_clip": 1e9,
            "to_world": Transform().look_at(
                origin=camera.position.tolist(), target=camera.look_at.tolist(), up=camera.up.tolist()
            ),
            "film": {"type": "hdrfilm", "width": camera.width, "height": camera.height, "rfilter": {"type": "box"}},
        }
    )


def phase(p: Phase):
    """Mitsuba's phase function with airlight's sign convention (both measure cos between the
    light's direction of travel and the direction to the viewer; Mitsuba's `hg` evaluates
    `1 + g² + 2 g (wo · wi)` with `wi` towards the viewer and `wo` towards the light)."""
    if p.model == "isotropic":
        return mi.load_dict({"type": "isotropic"})
    if p.model == "rayleigh":
        return mi.load_dict({"type": "rayleigh"})
    return mi.load_dict({"type": "hg", "g": float(p.g)})


def light_map_bitmap(path):
    """A light map as Mitsuba's linear RGB bitmap (airlight reads PNGs as sRGB)."""
    try:
        b = mi.Bitmap(str(path))
    except Exception as e:  # Mitsuba raises RuntimeError with its own message
        raise SceneError(f"{path}: cannot read the light map ({e})") from e
    return b.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False)


def light_dict(l: Light) -> dict:
    """Mitsuba's emitter for one of airlight's lights, as a dictionary (`light` loads it)."""
    if l.kind == "point":
        return {"type": "point", "position": l.position.tolist(), "intensity": _rgb(l.intensity)}
    if l.kind == "directional":
        return {"type": "directional", "direction": l.direction.tolist(), "irradiance": _rgb(l.irradiance)}
    assert l.kind == "spot", l.kind
    d = {
        "type": "spot",
        "cutoff_angle": float(l.cone_deg),
        "beam_width": float(l.cone_deg - l.edge_deg),
        "intensity": _rgb(l.intensity),
        # Mitsuba's look_at puts local x at up x direction (airlight's -right) and local y at
        # airlight's up'; its texture's u follows local x and its rows local y. With `up`
        # reversed, local x is airlight's right and local y is -up': rows from the top.
        "to_world": Transform().look_at(
            origin=l.position.tolist(), target=(l.position + l.direction).tolist(), up=(-l.up).tolist()
        ),
    }
    if l.light_map is not None:
        d["texture"] = _texture(l.light_map)
    return d


def light(l: Light):
    """Mitsuba's emitter for one of airlight's lights."""
    return mi.load_dict(light_dict(l))


def _texture(path) -> dict:
    """Bilinear between texel centres, clamped at the edges (scene-format.md), linear values."""
    return {"type": "bitmap", "bitmap": light_map_bitmap(path), "raw": True, "filter_type": "bilinear", "wrap_mode": "clamp"}


def light_map_texture(l: Light):
    """A directional light's map as a Mitsuba texture (None without one)."""
    if l.kind != "directional" or l.light_map is None:
        return None
    return mi.load_dict(_texture(l.light_map))


def directional_map_frame(l: Light):
    """(right, up') of a directional light's map: right = normalize(direction x up),
    up' = right x direction (scene-format.md)."""
    right = np.cross(l.direction, l.up)
    right /= np.linalg.norm(right)
    return right, np.cross(right, l.direction)


def rotation(deg: np.ndarray) -> np.ndarray:
    """Rz Ry Rx of the angles in degrees (x applied first), right-handed."""
    x, y, z = np.radians(deg)
    rx = np.array([[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    rz = np.array([[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def mesh_placement(p: dict) -> np.ndarray:
    """The 4x4 matrix of `world = translate + Rz Ry Rx (scale * p)`."""
    m = np.eye(4)
    m[:3, :3] = rotation(p["rotate_deg"]) * p["scale"][None, :]
    m[:3, 3] = p["translate"]
    return m


def _bsdf(o: Object) -> dict:
    diffuse = {"type": "diffuse", "reflectance": _rgb(o.albedo)}
    return diffuse if o.shape == "quad" else {"type": "twosided", "bsdf": diffuse}


def shape(o: Object, name: str) -> dict:
    """The Mitsuba dictionary of one object (mesh files are read here)."""
    p = o.params
    bsdf = _bsdf(o)
    if o.shape == "sphere":
        return {"type": "sphere", "center": p["center"].tolist(), "radius": float(p["radius"]), "bsdf": bsdf}
    if o.shape == "box":
        lo, hi = p["min"], p["max"]
        m = np.diag([*((hi - lo) / 2.0), 1.0])
        m[:3, 3] = (hi + lo) / 2.0
        return {"type": "cube", "to_world": Transform(m.tolist()), "bsdf": bsdf}
    if o.shape == "quad":
        u, v = p["edge_u"], p["edge_v"]
        n = np.cross(u, v)
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2] = u / 2.0, v / 2.0, n / np.linalg.norm(n)
        m[:3, 3] = p["corner"] + (u + v) / 2.0
        return {"type": "rectangle", "to_world": Transform(m.tolist()), "bsdf": bsdf}
    placement = mesh_placement(p)
    path = p["file"]
    if not path.is_file():
        raise SceneError(f"{path}: no such mesh file")
    if path.suffix.lower() == ".obj":
        return {"type": "obj", "filename": str(path), "face_normals": True, "to_world": Transform(placement.tolist()), "bsdf": bsdf}
    if path.suffix.lower() not in (".glb", ".gltf"):
        raise SceneError(f"{path}: a mesh is .obj, .glb or .gltf")
    tri = triangles(path).reshape(-1, 3)
    tri = tri @ placement[:3, :3].T + placement[:3, 3]
    mesh = mi.Mesh(name, vertex_count=len(tri), face_count=len(tri) // 3, has_vertex_normals=False, has_vertex_texcoords=False)
    params = mi.traverse(mesh)
    params["vertex_positions"] = mi.Float(tri.astype(np.float32).reshape(-1))
    params["faces"] = mi.UInt32(np.arange(len(tri), dtype=np.uint32))
    params.update()
    mesh.set_bsdf(mi.load_dict(bsdf))
    return mesh


def mitsuba_scene(scene: Scene):
    """The surfaces as a Mitsuba scene (no emitters: the integrator evaluates the lights
    itself, `light`), and the emissive shapes with their emission (W/(m² sr)), both sides."""
    d: dict = {"type": "scene"}
    for k, o in enumerate(scene.objects):
        d[f"object_{k:05d}"] = shape(o, f"object_{k:05d}")
    ms = mi.load_dict(d, optimize=False)  # keep one shape an object (merged ones lose their id)
    emissive = []
    for s in ms.shapes():
        o = scene.objects[int(s.id().removeprefix("object_"))]
        if np.any(o.emission > 0):
            emissive.append((s, o.emission))
    return ms, emissive
