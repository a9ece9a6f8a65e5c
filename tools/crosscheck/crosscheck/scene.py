"""An airlight scene file, read here on its own (not through airlight's parser).

The point of the cross-check is that nothing of airlight's own code stands between the scene
file and Mitsuba: this module reads the TOML with the standard library and fills in the
defaults of docs/scene-format.md itself. It keeps only what a single-scattering render needs
and refuses, naming the file and the field, what this converter does not map (a planet's
atmosphere, glTF scenes, the phase models Mitsuba has no twin of).
Validation of ranges is airlight's job; what is checked here is what the conversion relies on.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


class SceneError(Exception):
    """A scene this converter cannot read: the message names the file and the field."""


class Refused(SceneError):
    """A feature of the scene that Mitsuba (or this converter) cannot express."""


@dataclass
class Camera:
    position: np.ndarray  # m
    look_at: np.ndarray  # m
    up: np.ndarray
    fov_y_deg: float  # vertical field of view, degrees
    width: int  # pixels
    height: int


@dataclass
class Phase:
    model: str  # "isotropic", "henyey-greenstein" or "rayleigh"
    g: float = 0.0


@dataclass
class Medium:
    sigma_t: np.ndarray  # 1/m, per channel
    albedo: np.ndarray  # sigma_s = albedo * sigma_t
    phase: Phase
    bounds: tuple[np.ndarray, np.ndarray] | None  # m; None: unbounded

    @property
    def sigma_s(self) -> np.ndarray:
        return self.albedo * self.sigma_t


@dataclass
class Light:
    kind: str  # "point", "spot" or "directional"
    position: np.ndarray | None = None  # m (point, spot)
    direction: np.ndarray | None = None  # unit, the direction of travel (spot axis, sun)
    up: np.ndarray | None = None  # orients a spot's light map
    intensity: np.ndarray | None = None  # W/sr (point, spot on the axis)
    irradiance: np.ndarray | None = None  # W/m^2 (directional)
    cone_deg: float = 0.0  # spot half angle
    edge_deg: float = 0.0  # spot: linear fall-off in angle over [cone - edge, cone]
    light_map: Path | None = None  # spot: PNG projected over the cone; directional: along the light
    map_size: tuple[float, float] = (0.0, 0.0)  # directional: the map's rectangle, m
    map_center: np.ndarray | None = None  # directional: a point on the rectangle's axis, m


@dataclass
class Object:
    shape: str  # "sphere", "box", "quad" or "mesh"
    albedo: np.ndarray
    emission: np.ndarray
    params: dict = field(default_factory=dict)  # the shape's own fields, lengths in m


@dataclass
class Scene:
    path: Path
    camera: Camera
    medium: Medium | None
    background: np.ndarray  # W/(m^2 sr)
    lights: list[Light]
    objects: list[Object]


def _vec(table: dict, key: str, where: str, default=None) -> np.ndarray:
    if key not in table:
        if default is None:
            raise SceneError(f"{where}.{key}: required")
        return np.asarray(default, dtype=np.float64)
    value = table[key]
    if not (isinstance(value, list) and len(value) == 3 and all(isinstance(x, (int, float)) for x in value)):
        raise SceneError(f"{where}.{key}: expected [x, y, z], got {value!r}")
    return np.asarray(value, dtype=np.float64)


def _num(table: dict, key: str, where: str, default=None) -> float:
    if key not in table:
        if default is None:
            raise SceneError(f"{where}.{key}: required")
        return float(default)
    value = table[key]
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise SceneError(f"{where}.{key}: expected a number, got {value!r}")
    return float(value)


def _only(table: dict, keys: set[str], where: str) -> None:
    extra = sorted(set(table) - keys)
    if extra:
        raise SceneError(f"{where}.{extra[0]}: unknown field (known: {', '.join(sorted(keys))})")


def _unit(v: np.ndarray, where: str) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if n == 0.0:
        raise SceneError(f"{where}: must not be zero")
    return v / n


def default_up(direction: np.ndarray) -> np.ndarray:
    """A light's default `up`: +y, or -z where the direction is vertical (scene-format.md)."""
    y = np.array([0.0, 1.0, 0.0])
    if np.linalg.norm(np.cross(direction, y)) < 1e-6:
        return np.array([0.0, 0.0, -1.0])
    return y


def _phase(table: dict | None, where: str) -> Phase:
    if table is None:
        return Phase("isotropic")
    model = table.get("model")
    if model == "isotropic":
        _only(table, {"model"}, where)
        return Phase("isotropic")
    if model == "rayleigh":
        _only(table, {"model"}, where)
        return Phase("rayleigh")
    if model == "henyey-greenstein":
        _only(table, {"model", "g"}, where)
        return Phase("henyey-greenstein", _num(table, "g", where))
    if model in ("schlick", "cornette-shanks"):
        raise Refused(f"{where}.model: {model!r} has no Mitsuba phase function (isotropic, rayleigh and henyey-greenstein map)")
    raise SceneError(f"{where}.model: unknown phase model {model!r}")


def _light(table: dict, where: str, folder: Path) -> Light:
    kind = table.get("type")
    if kind == "point":
        _only(table, {"type", "position", "intensity"}, where)
        return Light("point", position=_vec(table, "position", where), intensity=_vec(table, "intensity", where))
    if kind == "spot":
        _only(table, {"type", "position", "direction", "up", "intensity", "cone_deg", "edge_deg", "light_map"}, where)
        d = _unit(_vec(table, "direction", where), f"{where}.direction")
        up = _vec(table, "up", where, default_up(d))
        light_map = folder / table["light_map"] if "light_map" in table else None
        return Light(
            "spot",
            position=_vec(table, "position", where),
            direction=d,
            up=up,
            intensity=_vec(table, "intensity", where),
            cone_deg=_num(table, "cone_deg", where),
            edge_deg=_num(table, "edge_deg", where, 0.0),
            light_map=light_map,
        )
    if kind == "directional":
        _only(table, {"type", "direction", "irradiance", "up", "light_map", "light_map_size", "light_map_center"}, where)
        d = _unit(_vec(table, "direction", where), f"{where}.direction")
        light = Light("directional", direction=d, up=_vec(table, "up", where, default_up(d)), irradiance=_vec(table, "irradiance", where))
        if "light_map" in table:
            size = table.get("light_map_size")
            if not (isinstance(size, list) and len(size) == 2 and all(isinstance(x, (int, float)) and x > 0 for x in size)):
                raise SceneError(f"{where}.light_map_size: required with light_map, [w, h] in metres, both > 0")
            light.light_map = folder / table["light_map"]
            light.map_size = (float(size[0]), float(size[1]))
            light.map_center = _vec(table, "light_map_center", where, [0.0, 0.0, 0.0])
        return light
    raise SceneError(f"{where}.type: unknown light type {kind!r}")


_SHAPE_FIELDS = {
    "sphere": {"center", "radius"},
    "box": {"min", "max"},
    "quad": {"corner", "edge_u", "edge_v"},
    "mesh": {"file", "translate", "rotate_deg", "scale"},
}


def _object(table: dict, where: str, folder: Path) -> Object:
    shape = table.get("shape")
    if shape not in _SHAPE_FIELDS:
        raise SceneError(f"{where}.shape: unknown shape {shape!r}")
    _only(table, {"shape", "albedo", "emission"} | _SHAPE_FIELDS[shape], where)
    p: dict = {}
    if shape == "sphere":
        p = {"center": _vec(table, "center", where), "radius": _num(table, "radius", where)}
    elif shape == "box":
        p = {"min": _vec(table, "min", where), "max": _vec(table, "max", where)}
    elif shape == "quad":
        p = {k: _vec(table, k, where) for k in ("corner", "edge_u", "edge_v")}
    else:
        scale = table.get("scale", 1.0)
        scale = np.full(3, float(scale)) if isinstance(scale, (int, float)) else _vec(table, "scale", where)
        p = {
            "file": folder / table["file"] if "file" in table else None,
            "translate": _vec(table, "translate", where, [0.0, 0.0, 0.0]),
            "rotate_deg": _vec(table, "rotate_deg", where, [0.0, 0.0, 0.0]),
            "scale": scale,
        }
        if p["file"] is None:
            raise SceneError(f"{where}.file: required")
    return Object(shape, _vec(table, "albedo", where, [0.5, 0.5, 0.5]), _vec(table, "emission", where, [0.0, 0.0, 0.0]), p)


def load(path: str | Path, width: int | None = None, height: int | None = None) -> Scene:
    """Reads `path`; `width` and `height` override the camera's (as `airlight render` does)."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise SceneError(f"{path}: {e}") from e
    try:
        return _scene(doc, path, width, height)
    except SceneError as e:
        raise type(e)(f"{path}: {e}") from None


def _scene(doc: dict, path: Path, width, height) -> Scene:
    folder = path.parent
    for key in ("atmosphere", "sun", "gltf"):
        if key in doc:
            raise Refused(f"{key}: the cross-check converts beams scenes only (no planet's sky, no [gltf])")
    _only(doc, {"camera", "medium", "background", "lights", "objects", "render"}, "scene")
    if "camera" not in doc:
        raise SceneError("camera: required")
    c = doc["camera"]
    _only(c, {"position", "look_at", "up", "fov_y_deg", "width", "height"}, "camera")
    camera = Camera(
        _vec(c, "position", "camera"),
        _vec(c, "look_at", "camera"),
        _vec(c, "up", "camera", [0.0, 1.0, 0.0]),
        _num(c, "fov_y_deg", "camera"),
        int(width or c.get("width", 0)),
        int(height or c.get("height", 0)),
    )
    if camera.width < 1 or camera.height < 1:
        raise SceneError("camera.width: the image needs a width and a height of at least 1")
    medium = None
    if "medium" in doc:
        m = doc["medium"]
        _only(m, {"sigma_t", "albedo", "phase", "bounds"}, "medium")
        bounds = None
        if "bounds" in m:
            b = m["bounds"]
            _only(b, {"min", "max"}, "medium.bounds")
            bounds = (_vec(b, "min", "medium.bounds"), _vec(b, "max", "medium.bounds"))
        medium = Medium(
            _vec(m, "sigma_t", "medium"), _vec(m, "albedo", "medium", [1.0, 1.0, 1.0]), _phase(m.get("phase"), "medium.phase"), bounds
        )
    bg = doc.get("background", {})
    _only(bg, {"radiance"}, "background")
    lights = [_light(t, f"lights[{i}]", folder) for i, t in enumerate(doc.get("lights", []))]
    objects = [_object(t, f"objects[{i}]", folder) for i, t in enumerate(doc.get("objects", []))]
    if medium is not None and medium.bounds is None and np.any(medium.sigma_t <= 0) and any(l.kind == "directional" for l in lights):
        raise SceneError("medium.sigma_t: an unbounded medium lit by a directional light needs sigma_t > 0")
    return Scene(path, camera, medium, _vec(bg, "radiance", "background", [0.0, 0.0, 0.0]), lights, objects)


def pixel_rays(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """The method's pinhole (method.md §1): the unit direction through each pixel's centre,
    shape (height, width, 3), row 0 at the top, and the origin. Used by the tests to check that
    Mitsuba's sensor, as converted, shoots the same rays."""
    f = _unit(camera.look_at - camera.position, "camera.look_at")
    r = _unit(np.cross(f, camera.up), "camera.up")
    u = np.cross(r, f)
    w, h = camera.width, camera.height
    i = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    j = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    tan = math.tan(math.radians(camera.fov_y_deg) / 2.0)
    d = f + (i[None, :, None] * tan * w / h) * r + (j[:, None, None] * tan) * u
    return camera.position, d / np.linalg.norm(d, axis=-1, keepdims=True)
