//! What the page draws with: the methods and knobs it offers, the renderer a scene and its knobs
//! prepare (compute on WebGPU, fragment passes on WebGL2), edits taken into it in place, and the
//! device polled on WebGL2. Used by the page's [`App`](crate::App).
//!
//! Uses: `scenes`; used by: `crate`.

use crate::scenes::Bundled;
use crate::App;
use airlight_core::method::Method;
use airlight_core::scene::{parse_with, Scene};
use airlight_gpu::beams::fragment::FragmentBeams;
use airlight_gpu::beams::{Kernel, Settings};
use airlight_gpu::controls::Knobs;
use airlight_gpu::frame::Frame;
use airlight_gpu::sky::fragment::FragmentSky;
use airlight_gpu::sky::SkySettings;
use airlight_gpu::Gpu;
use std::path::Path;

/// The methods the page offers.
pub(crate) const PAGE_METHODS: [Method; 2] = [Method::Dobashi2002, Method::Raymarch];

/// Prepares `method` for `scene` at the page's knobs: the frame of the command line, with the
/// preset's settings (the sub-plane knobs are those of the exact path).
/// The controls a permalink carries (named as in [`App::set`]).
pub(crate) const PERMALINK_CONTROLS: [&str; 24] = [
    "planes",
    "epsilon",
    "steps",
    "per_slab",
    "shadows",
    "exposure",
    "sigma_scale",
    "albedo",
    "g",
    "light_scale",
    "cone",
    "edge",
    "sun_elevation",
    "sun_azimuth",
    "x",
    "y",
    "z",
    "yaw",
    "pitch",
    "distance",
    "scale",
    "light_x",
    "light_y",
    "light_z",
];

/// The axis a control's name ends with (x, y, z).
pub(crate) fn axis(name: &str) -> usize {
    match name.as_bytes().last() {
        Some(b'y') => 1,
        Some(b'z') => 2,
        _ => 0,
    }
}

pub(crate) fn prepare(gpu: &'static Gpu, scene: &Scene, method: Method, k: Knobs) -> Result<Frame, String> {
    let (s, kernel, sky) = page_settings(method, k)?;
    Frame::new(gpu, scene, &s, kernel, &sky)
}

/// Prepares the fragment passes for `scene` (WebGL2): a sky at the page's planes and spheres,
/// or light beams by raymarch at the page's steps; an error naming what needs WebGPU for a sky
/// with light beams (sun shafts).
pub(crate) fn prepare_fragment(gpu: &Gpu, scene: &Scene, k: Knobs) -> Result<Renderer, String> {
    if scene.atmosphere.is_some() && !scene.lights.is_empty() {
        return Err("this browser draws with WebGL2, which has no compute shaders: the page draws the skies \
             and the light beams (raymarch) there, and a sky with beams (sun shafts) needs WebGPU"
            .into());
    }
    if scene.atmosphere.is_some() {
        let (_, _, sky) = page_settings(Method::Dobashi2002, k)?;
        return Ok(Renderer::Fragment(FragmentSky::new(gpu, scene, &sky)?));
    }
    // The camera pass rasterised (the fragment path has no traced one), surfaces' shadows by
    // exact rays as in the reference.
    let (s, _, _) = page_settings(Method::Raymarch, k)?;
    let s = Settings { traced_camera_rays: false, ..s };
    Ok(Renderer::FragmentBeams(FragmentBeams::new(gpu, scene, &s, k.steps)?))
}

/// The beams' settings and kernel and the sky's settings of `method` at the page's knobs.
pub(crate) fn page_settings(method: Method, k: Knobs) -> Result<(Settings, Kernel, SkySettings), String> {
    if !PAGE_METHODS.contains(&method) {
        return Err(format!("{method} is not offered on the web page (dobashi2002, raymarch)"));
    }
    let kernel = Kernel::of(method, k.steps).expect("a GPU method");
    let d = k.quality.settings();
    let s = Settings { planes: k.planes.unwrap_or(d.planes), epsilon: k.epsilon, per_slab: k.per_slab, ..d };
    let sky = SkySettings::default();
    let sky = SkySettings { planes: k.planes.unwrap_or(sky.planes), spheres: k.planes.unwrap_or(sky.spheres), ..sky };
    Ok((s, kernel, sky))
}

/// What draws the page's scene: the compute passes (WebGPU), or the sky's fragment passes
/// (WebGL2).
pub(crate) enum Renderer {
    Compute(Frame),
    Fragment(FragmentSky),
    FragmentBeams(FragmentBeams),
}

/// Polls `device` every few milliseconds until its queue is empty. On WebGPU the browser
/// calls wgpu back when submitted work is done; wgpu's WebGL2 back end does so only from
/// `Device::poll`, which nothing else on the page calls (and which must not block there).
pub(crate) fn poll_until_idle(device: wgpu::Device) {
    wasm_bindgen_futures::spawn_local(async move {
        loop {
            match device.poll(wgpu::PollType::Poll) {
                Ok(status) if !status.is_queue_empty() => {}
                _ => break,
            }
            let later = js_sys::Promise::new(&mut |resolve, _| {
                if let Some(w) = web_sys::window() {
                    let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, 4);
                }
            });
            let _ = wasm_bindgen_futures::JsFuture::from(later).await;
        }
    });
}

impl App {
    /// Takes the edit since the last draw into the prepared renderer where it can (see
    /// [`App::draw`]); leaves it as drawn where it cannot.
    pub(crate) fn update_in_place(&mut self) {
        let Some((drawn, _, _)) = &self.prepared else { return };
        if *drawn == self.controls {
            return;
        }
        let c = self.controls.change_from(drawn);
        if c.scene {
            return;
        }
        // Of the lights' controls only the sun moved (what a sky alone has).
        let d = &self.controls;
        let sun_only = (drawn.light_offset, drawn.cone, drawn.shadows) == (d.light_offset, d.cone, d.shadows);
        let back = self.shown.is_some_and(|q| q != self.controls.quality);
        // Typed edits of what the renderer was prepared from: no scene text written or parsed.
        let Some((built_camera, built_lights)) = &self.built else { return };
        let camera = self.controls.camera(built_camera);
        let Some(lights) = self.controls.light_power(built_lights, &self.file_power) else { return };
        // A light dragged or its cone changed: the scene's validation derives its frame.
        let moved = match c.lights {
            true => match self.parse(&self.scene, &self.scene_text()) {
                Ok(scene) => Some(scene),
                Err(_) => return,
            },
            false => None,
        };
        let Ok((s, kernel, _)) = page_settings(self.controls.method, self.controls.knobs()) else { return };
        let applied = match &mut self.prepared.as_mut().expect("checked").1 {
            Renderer::Compute(frame) => frame.apply(&airlight_gpu::frame::Edit {
                settings: (c.knobs || back).then_some((s, kernel)),
                lights: moved.as_ref(),
                power: c.light_power.then_some(lights.as_slice()),
                camera: c.camera.then_some(&camera),
            }),
            // The fragment passes take a camera move in place, and the sky's a moved sun (its
            // table drawn again, nothing built); anything else prepares anew.
            Renderer::Fragment(sky) if !(c.knobs || c.light_power) && (!c.lights || sun_only) => {
                let sun = moved.as_ref().and_then(|m| m.sun);
                match (c.lights, sun) {
                    (true, Some(sun)) => sky.set_sun(&sun),
                    (true, None) => Err("no sun to move".into()),
                    (false, _) => Ok(()),
                }
                // (Only a camera that moved: set_camera draws a dragged sun's table in full.)
                .and_then(|()| if c.camera { sky.set_camera(&camera) } else { Ok(()) })
            }
            Renderer::FragmentBeams(beams) if !(c.knobs || c.light_power || c.lights) => beams.set_camera(&camera),
            Renderer::Fragment(_) | Renderer::FragmentBeams(_) => Err("prepared anew".into()),
        };
        match applied {
            Ok(()) => {
                if c.camera {
                    self.moves += 1;
                }
                if c.knobs || c.light_power || c.lights {
                    self.updates += 1;
                }
                if let (Some(built), Some(scene)) = (&mut self.built, moved) {
                    built.1 = scene.lights;
                } else if let (Some(built), true) = (&mut self.built, c.light_power) {
                    built.1 = lights;
                }
                self.shown = self.preset_prepared();
                self.prepared.as_mut().expect("checked").0 = self.controls.clone();
            }
            // Prepared anew by the caller.
            Err(_) => self.prepared = None,
        }
    }

    pub(crate) fn parse(&self, name: &str, text: &str) -> Result<Scene, String> {
        parse_with(&Path::new("scenes").join(format!("{name}.toml")), text, &Bundled).map_err(|e| e.to_string())
    }
}
