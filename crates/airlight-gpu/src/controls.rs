//! What an interactive view changes (the viewer's panel and mouse, the web page's controls):
//! the camera, the method and its knobs, the medium, the lights and the sun.
//!
//! The frequent edits are typed: a camera move ([`Controls::camera`]) and the lights' power
//! ([`Controls::light_power`]) edit the renderer's `Camera` and `Light`s directly, and the
//! knobs are the method's settings ([`Controls::knobs`]). The rest (the medium, a light's place
//! or cone, the sun, the resolution), which build a renderer anew anyway, are applied to the
//! scene file's TOML and the scene is validated again (so a derived value, such as the sun's
//! light in a sun-shaft scene, follows); "save" writes exactly that text.
//!
//! Uses: `beams`, `beams::methods::dobashi2002::quality`, `sky`; used by: `crate`.

use airlight_core::camera::Camera;
use airlight_core::light::Light;
use airlight_core::method::Method;
use airlight_core::Rgb;
use glam::DVec3;
use std::path::Path;
use toml::{Table, Value};

/// The editable state.
#[derive(Clone, PartialEq)]
pub struct Controls {
    pub method: Method,
    /// dobashi2002's preset (the viewer's and the page's default: interactive).
    pub quality: crate::beams::methods::dobashi2002::quality::Quality,
    pub planes: u32,
    pub epsilon: f32,
    pub steps: u32,
    pub per_slab: bool,
    pub exposure: f64,
    /// Multiplies the medium's extinction.
    pub sigma_scale: f64,
    /// Scattering albedo (grey), when the scene has a medium.
    pub albedo: Option<f64>,
    /// Phase asymmetry, when the medium's phase function has one.
    pub g: Option<f64>,
    /// Multiplies every light's intensity or irradiance.
    pub light_scale: f64,
    /// The first spot light's cone and edge (degrees).
    pub cone: Option<(f64, f64)>,
    /// The sun's elevation and azimuth (degrees), with an atmosphere.
    pub sun: Option<(f64, f64)>,
    /// Added to the first point or spot light's position (m): the light the mouse drags.
    pub light_offset: DVec3,
    /// Whether the objects shadow the lights, in the medium and on surfaces: off writes
    /// `shadows = false` into every `[[lights]]` table and the `[sun]` (the sun shafts' light);
    /// on keeps each one's own `shadows` (default true). Lights read from a glTF file keep
    /// theirs. Turning it renders the lights' shadow faces again and builds nothing.
    pub shadows: bool,
    /// The camera: position, yaw and pitch of its forward axis (rad), distance to the point
    /// it orbits.
    pub position: DVec3,
    pub yaw: f64,
    pub pitch: f64,
    pub distance: f64,
    /// Render resolution as a fraction of the scene's.
    pub scale: f64,
}

fn num(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn vec3(v: Option<&Value>) -> Option<DVec3> {
    let a = v?.as_array()?;
    Some(DVec3::new(num(a.first())?, num(a.get(1))?, num(a.get(2))?))
}

fn arr(v: DVec3) -> Value {
    Value::Array(vec![Value::Float(v.x), Value::Float(v.y), Value::Float(v.z)])
}

impl Controls {
    /// Orbits the camera about the point it looks at, `dx` radians in yaw and `dy` in pitch
    /// (pitch held within ±1.5 rad).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        let target = self.position + self.forward() * self.distance;
        self.yaw += dx;
        self.pitch = (self.pitch - dy).clamp(-1.5, 1.5);
        self.position = target - self.forward() * self.distance;
    }

    /// Dollies the camera towards (`factor` < 1) or away from the point it looks at, which
    /// stays; the distance is kept above 1 mm.
    pub fn dolly(&mut self, factor: f64) {
        let target = self.position + self.forward() * self.distance;
        self.distance = (self.distance * factor).max(1e-3);
        self.position = target - self.forward() * self.distance;
    }

    /// Flies the camera (and the point it looks at) by `forward`, `right` and `up` times the
    /// distance to that point, along the view's axes (right and up level with the ground).
    pub fn fly(&mut self, forward: f64, right: f64, up: f64) {
        let f = self.forward();
        let r = f.cross(DVec3::Y).normalize_or(DVec3::X);
        self.position += (f * forward + r * right + DVec3::Y * up) * self.distance;
    }

    /// What changed from `before` to these controls, sorted by what it costs a renderer.
    pub fn change_from(&self, before: &Controls) -> Change {
        let mut b = before.clone();
        let camera = (b.position, b.yaw, b.pitch, b.distance) != (self.position, self.yaw, self.pitch, self.distance);
        (b.position, b.yaw, b.pitch, b.distance) = (self.position, self.yaw, self.pitch, self.distance);
        let knobs = b.method != self.method || b.knobs() != self.knobs();
        (b.method, b.quality, b.planes, b.epsilon, b.steps, b.per_slab) =
            (self.method, self.quality, self.planes, self.epsilon, self.steps, self.per_slab);
        let light_power = b.light_scale != self.light_scale;
        b.light_scale = self.light_scale;
        let lights = (b.light_offset, b.cone, b.sun, b.shadows) != (self.light_offset, self.cone, self.sun, self.shadows);
        (b.light_offset, b.cone, b.sun, b.shadows) = (self.light_offset, self.cone, self.sun, self.shadows);
        let display = b.exposure != self.exposure;
        b.exposure = self.exposure;
        Change { scene: b != *self, knobs, light_power, lights, camera, display }
    }

    /// The controls of a scene file's table, with the method's knobs as given (`planes`: None
    /// for the method's default).
    pub fn new(table: &Table, method: Method, knobs: Knobs, scale: f64) -> Controls {
        let cam = table.get("camera").and_then(Value::as_table);
        let position = cam.and_then(|c| vec3(c.get("position"))).unwrap_or(DVec3::ZERO);
        let look_at = cam.and_then(|c| vec3(c.get("look_at"))).unwrap_or(DVec3::NEG_Z);
        let forward = (look_at - position).normalize_or(DVec3::NEG_Z);
        let medium = table.get("medium").and_then(Value::as_table);
        let phase = medium.and_then(|m| m.get("phase")).and_then(Value::as_table);
        let first_spot = table
            .get("lights")
            .and_then(Value::as_array)
            .and_then(|l| l.iter().find(|l| l.get("type").and_then(Value::as_str) == Some("spot")));
        let sun = table.get("sun").and_then(Value::as_table);
        // A sky alone has its own default layers: 100 planes, or 24 spheres from space.
        let sky_only =
            table.contains_key("atmosphere") && !table.contains_key("medium") && !table.contains_key("objects");
        let top = table.get("atmosphere").and_then(|a| num(a.get("top_radius"))).unwrap_or(6_420_000.0)
            - table.get("atmosphere").and_then(|a| num(a.get("bottom_radius"))).unwrap_or(6_360_000.0);
        let sky = crate::sky::SkySettings::default();
        let default_planes = match (sky_only, position.y > top) {
            (true, true) => sky.spheres,
            (true, false) => sky.planes,
            _ => crate::beams::Settings::default().planes,
        };
        Controls {
            method,
            quality: knobs.quality,
            planes: knobs.planes.unwrap_or(default_planes),
            epsilon: knobs.epsilon,
            steps: knobs.steps,
            per_slab: knobs.per_slab,
            exposure: table.get("render").and_then(|r| num(r.get("exposure"))).unwrap_or(0.0),
            sigma_scale: 1.0,
            albedo: medium.map(|m| vec3(m.get("albedo")).map_or(1.0, |a| a.x)),
            g: phase.and_then(|p| num(p.get("g"))),
            light_scale: 1.0,
            cone: first_spot.map(|s| (num(s.get("cone_deg")).unwrap_or(30.0), num(s.get("edge_deg")).unwrap_or(0.0))),
            sun: sun.map(|s| (num(s.get("elevation_deg")).unwrap_or(0.0), num(s.get("azimuth_deg")).unwrap_or(0.0))),
            light_offset: DVec3::ZERO,
            shadows: true,
            position,
            yaw: forward.x.atan2(-forward.z),
            pitch: forward.y.clamp(-1.0, 1.0).asin(),
            distance: (look_at - position).length().max(1e-3),
            scale,
        }
    }

    pub fn forward(&self) -> DVec3 {
        DVec3::new(self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), -self.yaw.cos() * self.pitch.cos())
    }

    /// The scene file with the controls applied; asset paths made absolute (from `dir`) so that
    /// the text can be saved anywhere.
    pub fn apply(&self, base: &Table, dir: &Path, size: (u32, u32)) -> Table {
        let mut t = base.clone();
        let w = ((size.0 as f64 * self.scale).round() as i64).max(8);
        let h = ((size.1 as f64 * self.scale).round() as i64).max(8);
        if let Some(cam) = t.get_mut("camera").and_then(Value::as_table_mut) {
            cam.insert("position".into(), arr(self.position));
            cam.insert("look_at".into(), arr(self.position + self.forward() * self.distance));
            cam.insert("width".into(), Value::Integer(w));
            cam.insert("height".into(), Value::Integer(h));
        }
        let render = t.entry("render").or_insert(Value::Table(Table::new()));
        if let Some(r) = render.as_table_mut() {
            r.insert("exposure".into(), Value::Float(self.exposure));
            r.insert("method".into(), Value::String(self.method.name().into()));
        }
        if let Some(m) = t.get_mut("medium").and_then(Value::as_table_mut) {
            if let Some(s) = vec3(m.get("sigma_t")) {
                m.insert("sigma_t".into(), arr(s * self.sigma_scale));
            }
            if let Some(a) = self.albedo {
                m.insert("albedo".into(), arr(DVec3::splat(a)));
            }
            if let (Some(g), Some(p)) = (self.g, m.get_mut("phase").and_then(Value::as_table_mut)) {
                p.insert("g".into(), Value::Float(g));
            }
        }
        let mut spot_done = false;
        let mut moved = false;
        if let Some(lights) = t.get_mut("lights").and_then(Value::as_array_mut) {
            for l in lights.iter_mut().filter_map(Value::as_table_mut) {
                if let (false, Some(p)) = (moved, vec3(l.get("position"))) {
                    l.insert("position".into(), arr(p + self.light_offset));
                    moved = true;
                }
                for key in ["intensity", "irradiance"] {
                    if let Some(v) = vec3(l.get(key)) {
                        l.insert(key.into(), arr(v * self.light_scale));
                    }
                }
                if let (false, Some((cone, edge)), Some("spot")) =
                    (spot_done, self.cone, l.get("type").and_then(Value::as_str))
                {
                    l.insert("cone_deg".into(), Value::Float(cone));
                    l.insert("edge_deg".into(), Value::Float(edge.min(cone)));
                    spot_done = true;
                }
                if let Some(Value::String(p)) = l.get("light_map") {
                    let abs = dir.join(p).to_string_lossy().into_owned();
                    l.insert("light_map".into(), Value::String(abs));
                }
                if !self.shadows {
                    l.insert("shadows".into(), Value::Boolean(false));
                }
            }
        }
        if let Some(objects) = t.get_mut("objects").and_then(Value::as_array_mut) {
            for o in objects.iter_mut().filter_map(Value::as_table_mut) {
                if let Some(Value::String(p)) = o.get("file") {
                    let abs = dir.join(p).to_string_lossy().into_owned();
                    o.insert("file".into(), Value::String(abs));
                }
            }
        }
        if let Some(s) = t.get_mut("sun").and_then(Value::as_table_mut) {
            if let Some((e, a)) = self.sun {
                s.insert("elevation_deg".into(), Value::Float(e));
                s.insert("azimuth_deg".into(), Value::Float(a));
            }
            if !self.shadows {
                s.insert("shadows".into(), Value::Boolean(false));
            }
        }
        t
    }

    /// The camera of these controls as a typed edit of `built` (the camera of a scene these
    /// controls' [`Controls::apply`] gave, whose size, up and lens it keeps): what `apply` writes
    /// into the scene file, without writing and parsing it.
    pub fn camera(&self, built: &Camera) -> Camera {
        Camera { position: self.position, look_at: self.position + self.forward() * self.distance, ..*built }
    }

    /// The lights of `built` (a scene these controls' [`Controls::apply`] gave) with the power
    /// the controls give them: `file_power[i]` (the scene file's, before any control) times the
    /// lights' scale. None where the counts differ.
    pub fn light_power(&self, built: &[Light], file_power: &[Rgb]) -> Option<Vec<Light>> {
        (built.len() == file_power.len())
            .then(|| built.iter().zip(file_power).map(|(l, p)| l.clone().with_power(*p * self.light_scale)).collect())
    }

    /// Drags what lights the scene by (dx, dy) (radians of the view, right and up): the sun
    /// (azimuth and elevation) where there is one, else the first point or spot light across
    /// the view, at its distance from the camera's look-at point.
    pub fn drag_light(&mut self, dx: f64, dy: f64) {
        if let Some((e, a)) = self.sun {
            self.sun = Some(((e + dy.to_degrees() * 0.3).clamp(-90.0, 90.0), a + dx.to_degrees()));
            return;
        }
        let f = self.forward();
        let right = f.cross(DVec3::Y).normalize_or(DVec3::X);
        let up = right.cross(f);
        self.light_offset += (right * dx + up * dy) * self.distance;
    }

    /// The method's knobs.
    pub fn knobs(&self) -> Knobs {
        Knobs {
            quality: self.quality,
            planes: Some(self.planes),
            epsilon: self.epsilon,
            steps: self.steps,
            per_slab: self.per_slab,
        }
    }
}

/// What an edit of the [`Controls`] changed, by what it costs a renderer
/// (`crate::frame::Frame`): the exposure is the display's alone; the camera
/// (`Frame::set_camera`), the method and its knobs (`Frame::set_settings`) and the lights'
/// power (`Frame::set_light_power`) change uniforms or a method's passes; the dragged light's
/// place, the spot's cone or the sun (`lights`, `Frame::set_lights`) render that light's shadow
/// faces again (and for the sun integrate the sky's table of view directions again); anything
/// else (`scene`: the medium, the resolution) builds anew.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Change {
    pub scene: bool,
    pub knobs: bool,
    pub light_power: bool,
    pub lights: bool,
    pub camera: bool,
    pub display: bool,
}

impl Change {
    /// Whether a renderer must draw again (anything but the display changed).
    pub fn redraws(&self) -> bool {
        self.scene || self.knobs || self.light_power || self.lights || self.camera
    }
}

/// A method's main knobs: sampling planes (or spheres), dobashi2002's ε and per-slab rule,
/// raymarch's steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Knobs {
    /// dobashi2002's preset; `epsilon` and `per_slab` apply to `Quality::Exact` only.
    pub quality: crate::beams::methods::dobashi2002::quality::Quality,
    pub planes: Option<u32>,
    pub epsilon: f32,
    pub steps: u32,
    pub per_slab: bool,
}

impl Default for Knobs {
    fn default() -> Knobs {
        Knobs {
            quality: crate::beams::methods::dobashi2002::quality::Quality::Interactive,
            planes: None,
            epsilon: crate::beams::Settings::default().epsilon,
            steps: 64,
            per_slab: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_round_trip_through_the_scene_file() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
        let text = std::fs::read_to_string(dir.join("stage.toml")).unwrap();
        let table: Table = toml::from_str(&text).unwrap();
        let mut c = Controls::new(&table, Method::Dobashi2002, Knobs::default(), 0.5);
        // The camera as read gives back the same look-at point.
        let scene = airlight_core::scene::load(&dir.join("stage.toml")).unwrap();
        let look = c.position + c.forward() * c.distance;
        assert!((look - scene.camera.look_at).length() < 1e-9 && (c.position - scene.camera.position).length() < 1e-12);
        c.light_scale = 2.0;
        c.position += DVec3::X;
        c.drag_light(0.1, 0.0);
        let offset = c.light_offset;
        assert!(
            offset.length() > 0.0 && offset.y.abs() < 1e-12,
            "a horizontal drag moves the light sideways: {offset}"
        );
        let edited = c.apply(&table, &dir, (scene.camera.width, scene.camera.height));
        // Each edit sorted by what it costs.
        let start = Controls::new(&table, Method::Dobashi2002, Knobs::default(), 0.5);
        let mut orbited = start.clone();
        orbited.orbit(0.1, 0.0);
        let mut brighter = start.clone();
        (brighter.light_scale, brighter.exposure) = (2.0, 1.0);
        let mut refined = start.clone();
        refined.quality = crate::beams::methods::dobashi2002::quality::Quality::High;
        let mut hazier = orbited.clone();
        hazier.sigma_scale = 2.0;
        assert_eq!(orbited.change_from(&start), Change { camera: true, ..Default::default() });
        assert_eq!(brighter.change_from(&start), Change { light_power: true, display: true, ..Default::default() });
        assert_eq!(refined.change_from(&start), Change { knobs: true, ..Default::default() });
        assert_eq!(hazier.change_from(&start), Change { scene: true, camera: true, ..Default::default() });
        let mut sunset = start.clone();
        sunset.sun = Some((5.0, 30.0));
        assert_eq!(sunset.change_from(&start), Change { lights: true, ..Default::default() });
        let mut dragged = start.clone();
        dragged.drag_light(0.1, 0.0);
        assert_eq!(dragged.change_from(&start), Change { lights: true, ..Default::default() });
        // Shadows off: every light of the file without them, as a lights edit (faces drawn
        // again, nothing built); on again, the file's own.
        let mut unshadowed = start.clone();
        unshadowed.shadows = false;
        assert_eq!(unshadowed.change_from(&start), Change { lights: true, ..Default::default() });
        let size = (scene.camera.width, scene.camera.height);
        let off = airlight_core::scene::parse(&dir.join("stage.toml"), &toml::to_string(&unshadowed.apply(&table, &dir, size)).unwrap()).unwrap();
        let on = airlight_core::scene::parse(&dir.join("stage.toml"), &toml::to_string(&start.apply(&table, &dir, size)).unwrap()).unwrap();
        assert!(!off.lights.is_empty() && off.lights.iter().all(|l| !l.casts_shadows()));
        assert!(on.lights.iter().all(Light::casts_shadows));
        // ... and the sun shafts' light.
        let shafts_text = std::fs::read_to_string(dir.join("sky-shafts.toml")).unwrap();
        let shafts: Table = toml::from_str(&shafts_text).unwrap();
        let mut c = Controls::new(&shafts, Method::Dobashi2002, Knobs::default(), 0.5);
        c.shadows = false;
        let text = toml::to_string(&c.apply(&shafts, &dir, (64, 48))).unwrap();
        let off = airlight_core::scene::parse(&dir.join("sky-shafts.toml"), &text).unwrap();
        assert!(!off.lights.is_empty() && off.lights.iter().all(|l| !l.casts_shadows()), "{:?}", off.lights);
        assert!(!start.change_from(&start).redraws());
        // A dolly keeps the point looked at; a flight moves it with the camera.
        let mut near = start.clone();
        near.dolly(0.5);
        let look = |c: &Controls| c.position + c.forward() * c.distance;
        assert!((look(&near) - look(&start)).length() < 1e-9 && (near.distance - 0.5 * start.distance).abs() < 1e-12);
        let mut flown = start.clone();
        flown.fly(0.0, 0.1, 0.0);
        let moved = look(&flown) - look(&start);
        assert!((moved.length() - 0.1 * start.distance).abs() < 1e-9 && moved.y.abs() < 1e-12, "{moved}");
        assert!(flown.change_from(&start) == Change { camera: true, ..Default::default() });

        // The typed edits give what the scene file's edit gives.
        let size = (scene.camera.width, scene.camera.height);
        let parse = |c: &Controls| {
            let text = toml::to_string(&c.apply(&table, &dir, size)).unwrap();
            airlight_core::scene::parse(&std::env::temp_dir().join("typed.toml"), &text).unwrap()
        };
        let built = parse(&start);
        let mut typed = orbited.clone();
        typed.light_scale = 3.0;
        let by_file = parse(&typed);
        let file_power: Vec<Rgb> = scene.lights.iter().map(Light::power).collect();
        let cam = typed.camera(&built.camera);
        assert!((cam.position - by_file.camera.position).length() < 1e-12, "{cam:?}");
        assert!((cam.look_at - by_file.camera.look_at).length() < 1e-12 && cam.up == by_file.camera.up);
        assert_eq!(
            (cam.width, cam.height, cam.fov_y_deg),
            (by_file.camera.width, by_file.camera.height, by_file.camera.fov_y_deg)
        );
        assert_eq!(typed.light_power(&built.lights, &file_power), Some(by_file.lights.clone()));
        let mut exposed = start.clone();
        exposed.exposure = -2.0;
        assert!(!exposed.change_from(&start).redraws() && exposed.change_from(&start).display);
        let text = toml::to_string(&edited).unwrap();
        // The edited text is a valid scene from anywhere (asset paths made absolute).
        let s = airlight_core::scene::parse(&std::env::temp_dir().join("saved.toml"), &text)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((s.camera.width, s.camera.height), (150, 225));
        assert!((s.camera.position - scene.camera.position - DVec3::X).length() < 1e-12);
        assert_eq!(s.render.method, Method::Dobashi2002);
        match (&s.lights[0], &scene.lights[0]) {
            (
                airlight_core::light::Light::Spot { intensity: a, position: p, .. },
                airlight_core::light::Light::Spot { intensity: b, position: q, .. },
            ) => {
                assert!((*a - *b * 2.0).length() < 1e-12);
                assert!((*p - *q - offset).length() < 1e-12, "the dragged light moved by the offset");
            }
            _ => panic!("stage's first light is a spot"),
        }
    }
}
