//! # airlight-web
//!
//! The web page's renderer: airlight's GPU crate built for `wasm32-unknown-unknown`, drawing
//! into a canvas through WebGPU. `web/index.html` loads it (through the JavaScript glue that
//! `wasm-bindgen` writes into `web/pkg/`) and drives it with the same controls as the native
//! viewer (`airlight_gpu::controls::Controls`): method and knobs, medium, light intensity,
//! spot cone, sun, exposure and an orbiting camera.
//!
//! What runs in a browser with WebGPU: the `fused` pipelines (one compute pass each) of
//! `dobashi2002` for light beams, sun shafts and the sky, and `raymarch`. The `planes`
//! pipelines are left out: the sky's needs dual-source blending, which no browser exposes yet,
//! and the beams' reads its per-slab counts back, which a page cannot wait for.
//!
//! Where the browser has no WebGPU (or the page is asked for it, `?backend=webgl2`), wgpu's
//! WebGL2 back end draws through fragment shaders: the skies (`sky-noon`, `sunset`,
//! `twilight`, `earth-from-space`) with `airlight_gpu::sky::fragment`, the same mathematics as
//! the fused compute pass with the tables in textures, and the light beams by raymarch with
//! `airlight_gpu::beams::fragment`, the compute raymarch's WGSL with its storage buffers read
//! from uniform arrays and textures and the camera pass rasterised. dobashi2002's passes and a
//! sky with beams (sun shafts) need WebGPU, and such a scene says so on the page.
//! [`App::backend`] says which back end draws.
//!
//! The bundled scenes and their assets (light maps, meshes) are compiled in: a page has no
//! file system, so scenes are parsed with `airlight_core::scene::parse_with` and an
//! `AssetSource` that serves the bundled bytes.
//!
//! Build: `web/build.sh` (see the README).

#![cfg(target_arch = "wasm32")]

use airlight_core::camera::Camera;
use airlight_core::light::Light;
use airlight_core::method::Method;
use airlight_core::Rgb;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::controls::{Controls, Knobs};
use airlight_gpu::display::{DisplayPass, DisplayUniform};
use airlight_gpu::Gpu;
use std::path::Path;
use wasm_bindgen::prelude::*;

mod prepare;
mod scenes;

use prepare::*;
use scenes::*;

/// The page's renderer: a GPU, the canvas's surface, the scene and its controls.
#[wasm_bindgen]
pub struct App {
    gpu: &'static Gpu,
    surface: wgpu::Surface<'static>,
    format: wgpu::TextureFormat,
    display: DisplayPass,
    scene: String,
    base: toml::Table,
    scene_size: (u32, u32),
    controls: Controls,
    prepared: Option<(Controls, Renderer, (u32, u32))>,
    /// The size the canvas's surface is configured for ((0, 0) before the first frame).
    configured: (u32, u32),
    status: String,
    /// Camera moves drawn without preparing the renderer again.
    moves: u32,
    /// Knob and light-power changes taken without preparing the renderer again.
    updates: u32,
    /// dobashi2002's preset on screen (a still view refines past the chosen one; [`App::refine`]).
    shown: Option<Quality>,
    /// The scene file's lights' power before any control, and the camera and lights of the
    /// scene the renderer was prepared from (typed edits start there).
    file_power: Vec<Rgb>,
    built: Option<(Camera, Vec<Light>)>,
}

/// Finds a GPU that draws into `canvas` and returns the page's renderer with the first bundled
/// scene loaded: WebGPU where the browser has it, else WebGL2 (`backend`: "" to choose so,
/// "webgl2" or "webgpu" to insist).
#[wasm_bindgen]
pub async fn start(canvas: web_sys::HtmlCanvasElement, backend: String) -> Result<App, JsValue> {
    let backends = match backend.as_str() {
        "webgl2" => wgpu::Backends::GL,
        "webgpu" => wgpu::Backends::BROWSER_WEBGPU,
        "" if wgpu::util::is_browser_webgpu_supported().await => wgpu::Backends::BROWSER_WEBGPU,
        "" => wgpu::Backends::GL,
        other => {
            return Err(JsValue::from_str(&format!("unknown back end \"{other}\"; the page offers webgpu, webgl2")))
        }
    };
    let (gpu, surface) = Gpu::with_surface_target_on(wgpu::SurfaceTarget::Canvas(canvas), backends)
        .await
        .map_err(|e| JsValue::from_str(&e.0))?;
    // One GPU for the page's lifetime; the renderers borrow it.
    let gpu: &'static Gpu = Box::leak(Box::new(gpu));
    let caps = surface.get_capabilities(&gpu.adapter);
    let format = *caps.formats.first().ok_or_else(|| JsValue::from_str("the canvas offers no format"))?;
    // Without compute shaders the sky's fragment passes draw an image texture.
    let display = if gpu.has_compute() {
        DisplayPass::new(&gpu.device, format)
    } else {
        DisplayPass::for_textures(&gpu.device, format)
    };
    let mut app = App {
        gpu,
        surface,
        format,
        display,
        scene: String::new(),
        base: toml::Table::new(),
        scene_size: (0, 0),
        controls: Controls::new(&toml::Table::new(), Method::Dobashi2002, Knobs::default(), 1.0),
        prepared: None,
        configured: (0, 0),
        status: String::new(),
        moves: 0,
        updates: 0,
        shown: None,
        file_power: Vec::new(),
        built: None,
    };
    app.load(SCENES[0].0)?;
    Ok(app)
}

#[wasm_bindgen]
impl App {
    /// The adapter, as "NAME (BACKEND)".
    pub fn adapter(&self) -> String {
        self.gpu.adapter_name()
    }

    /// The back end drawing: "WebGPU (compute passes)" or "WebGL2 (fragment shaders)".
    pub fn backend(&self) -> String {
        if self.gpu.has_compute() { "WebGPU (compute passes)" } else { "WebGL2 (fragment shaders)" }.into()
    }

    /// Whether the adapter is a CPU emulating a GPU (SwiftShader, llvmpipe), where the page
    /// refines a still view to the high preset only: the check takes minutes a frame there.
    pub fn software(&self) -> bool {
        let name = self.gpu.adapter_name().to_lowercase();
        self.gpu.info.device_type == wgpu::DeviceType::Cpu
            || ["swiftshader", "llvmpipe"].iter().any(|n| name.contains(n))
    }

    /// The last error (an invalid edit, a method that cannot run), or "".
    pub fn status(&self) -> String {
        self.status.clone()
    }

    /// Loads a bundled scene with its own settings.
    pub fn load(&mut self, name: &str) -> Result<(), JsValue> {
        let (_, text) = SCENES
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| JsValue::from_str(&format!("no bundled scene {name}")))?;
        let base: toml::Table = toml::from_str(text).map_err(|e| JsValue::from_str(&e.to_string()))?;
        let scene = self.parse(name, text).map_err(|e| JsValue::from_str(&e))?;
        self.scene_size = (scene.camera.width, scene.camera.height);
        self.file_power = scene.lights.iter().map(Light::power).collect();
        // Without compute shaders (WebGL2) light beams are drawn by raymarch.
        let method = match self.gpu.has_compute() || scene.atmosphere.is_some() {
            true => scene.render.method.on_gpu_or_default(),
            false => Method::Raymarch,
        };
        self.controls = Controls::new(&base, method, Knobs::default(), 1.0);
        self.base = base;
        self.scene = name.to_string();
        self.prepared = None;
        Ok(())
    }

    /// The method (`dobashi2002` or `raymarch`); an error naming them for any other. Without
    /// compute shaders (WebGL2) the beams stay on raymarch, the one method drawn there.
    pub fn set_method(&mut self, method: &str) -> Result<(), JsValue> {
        match method.parse::<Method>() {
            Ok(m) if PAGE_METHODS.contains(&m) => {
                if self.gpu.has_compute() {
                    self.controls.method = m;
                }
                Ok(())
            }
            _ => Err(JsValue::from_str(&format!("unknown method \"{method}\"; the page offers dobashi2002, raymarch"))),
        }
    }

    /// dobashi2002's preset: `interactive` (the page's default), `high` or `exact` (the paper's
    /// sub-planes, where `planes`, `epsilon` and `per_slab` apply).
    pub fn set_quality(&mut self, name: &str) -> Result<(), JsValue> {
        self.controls.quality =
            airlight_gpu::beams::quality::Quality::from_name(name).map_err(|e| JsValue::from_str(&e))?;
        Ok(())
    }

    pub fn quality(&self) -> String {
        self.controls.quality.name().to_string()
    }

    /// Sets one control: planes, epsilon, steps, per_slab (0/1), shadows (0/1: whether the objects
    /// shadow the lights), exposure (stops), sigma_scale,
    /// albedo, g, light_scale, cone, edge (degrees), sun_elevation, sun_azimuth (degrees), yaw,
    /// pitch (degrees), distance (m), scale (of the scene's resolution). Unknown names, and
    /// controls the scene lacks, are ignored.
    pub fn set(&mut self, name: &str, value: f64) {
        let c = &mut self.controls;
        match name {
            "planes" => c.planes = value.round().clamp(1.0, 4096.0) as u32,
            "epsilon" => c.epsilon = value.clamp(1e-5, 1.0) as f32,
            "steps" => c.steps = value.round().clamp(1.0, 8192.0) as u32,
            "per_slab" => c.per_slab = value != 0.0,
            "shadows" => c.shadows = value != 0.0,
            "exposure" => c.exposure = value,
            "sigma_scale" => c.sigma_scale = value.max(0.0),
            "albedo" => c.albedo = c.albedo.map(|_| value.clamp(0.0, 1.0)),
            "g" => c.g = c.g.map(|_| value.clamp(-0.99, 0.99)),
            "light_scale" => c.light_scale = value.max(0.0),
            "cone" => c.cone = c.cone.map(|(_, e)| (value.clamp(0.1, 89.0), e)),
            "edge" => c.cone = c.cone.map(|(k, _)| (k, value.clamp(0.0, k))),
            "sun_elevation" => c.sun = c.sun.map(|(_, a)| (value.clamp(-90.0, 90.0), a)),
            "sun_azimuth" => c.sun = c.sun.map(|(e, _)| (e, value)),
            "yaw" => c.yaw = value.to_radians(),
            "pitch" => c.pitch = value.clamp(-89.0, 89.0).to_radians(),
            "distance" => c.distance = value.max(1e-3),
            "scale" => c.scale = value.clamp(0.05, 4.0),
            "x" | "y" | "z" if value.is_finite() => c.position[axis(name)] = value,
            "light_x" | "light_y" | "light_z" if value.is_finite() => c.light_offset[axis(name)] = value,
            _ => {}
        }
    }

    /// The current value of a control named as in [`App::set`] (NaN where the scene lacks it).
    pub fn get(&self, name: &str) -> f64 {
        let c = &self.controls;
        match name {
            // raymarch's beams have steps, not planes (a sky's planes stay).
            "planes" if c.method == Method::Raymarch && c.sun.is_none() => f64::NAN,
            "planes" => c.planes as f64,
            "epsilon" if c.quality == airlight_gpu::beams::quality::Quality::Exact => c.epsilon as f64,
            "epsilon" => f64::NAN,
            "steps" => c.steps as f64,
            "per_slab" => f64::from(u8::from(c.per_slab)),
            "shadows" => f64::from(u8::from(c.shadows)),
            "exposure" => c.exposure,
            "sigma_scale" => c.sigma_scale,
            "albedo" => c.albedo.unwrap_or(f64::NAN),
            "g" => c.g.unwrap_or(f64::NAN),
            "light_scale" => c.light_scale,
            "cone" => c.cone.map_or(f64::NAN, |c| c.0),
            "edge" => c.cone.map_or(f64::NAN, |c| c.1),
            "sun_elevation" => c.sun.map_or(f64::NAN, |s| s.0),
            "sun_azimuth" => c.sun.map_or(f64::NAN, |s| s.1),
            "yaw" => c.yaw.to_degrees(),
            "pitch" => c.pitch.to_degrees(),
            "distance" => c.distance,
            "scale" => c.scale,
            "x" | "y" | "z" => c.position[axis(name)],
            "light_x" | "light_y" | "light_z" => c.light_offset[axis(name)],
            _ => f64::NAN,
        }
    }

    /// The query string of a link to the current view (scene, method, preset, and every
    /// control the scene has: the camera's position, yaw, pitch and distance, the light's
    /// offset, the knobs), which the page's URL parameters set again on load.
    pub fn permalink(&self) -> String {
        let mut q = vec![
            format!("scene={}", self.scene),
            format!("method={}", self.method()),
            format!("quality={}", self.quality()),
        ];
        for name in PERMALINK_CONTROLS {
            let v = self.get(name);
            if v.is_finite() {
                // Enough digits that the view comes back as it was (f64's shortest round trip).
                q.push(format!("{name}={v}"));
            }
        }
        q.join("&")
    }

    /// The method in use.
    pub fn method(&self) -> String {
        self.controls.method.name().into()
    }

    /// Orbits the camera about the point it looks at by (dx, dy) radians (a mouse drag, y up).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.controls.orbit(dx, -dy);
    }

    /// Camera moves drawn without preparing the renderer again.
    pub fn moves(&self) -> u32 {
        self.moves
    }

    /// Knob and light-power changes drawn without preparing the renderer again.
    pub fn updates(&self) -> u32 {
        self.updates
    }

    /// dobashi2002's preset on screen ("" for raymarch and skies).
    pub fn shown(&self) -> String {
        self.shown.map_or(String::new(), |q| q.name().into())
    }

    /// The preset a prepared renderer draws at the current controls: dobashi2002's on compute
    /// devices, none for raymarch, the skies' fragment passes or nothing prepared.
    fn preset_prepared(&self) -> Option<Quality> {
        let compute = matches!(self.prepared.as_ref().map(|p| &p.1), Some(Renderer::Compute(_)));
        (compute && self.controls.method == Method::Dobashi2002).then_some(self.controls.quality)
    }

    /// Refines a still view one preset further, up to `to` (`high` or `exact`), without
    /// building the table or the shadow faces: true where the next [`App::draw`] shows a finer
    /// picture; false where there is nothing to refine (another method, a sky, the view
    /// changed since it was drawn, or `to` reached).
    pub fn refine(&mut self, to: &str) -> bool {
        let Ok(target) = Quality::from_name(to) else { return false };
        let rank = |q: Quality| Quality::ALL.iter().position(|p| *p == q);
        let Some(next) = self.shown.and_then(Quality::finer).filter(|n| rank(*n) <= rank(target)) else {
            return false;
        };
        let Some((drawn, Renderer::Compute(frame), _)) = self.prepared.as_mut() else { return false };
        if *drawn != self.controls {
            return false;
        }
        let knobs = Knobs { quality: next, ..self.controls.knobs() };
        let Ok((s, kernel, _)) = page_settings(self.controls.method, knobs) else { return false };
        if frame.set_settings(&s, kernel).is_err() {
            self.shown = None;
            return false;
        }
        self.shown = Some(next);
        true
    }

    /// Whether the picture drawn is a dragged sun's (the sky's smaller table, drawn while the
    /// sun moves): true where the next [`App::draw`] of the same view draws the full table. The
    /// page draws once more when the view has been still a moment.
    pub fn settle(&self) -> bool {
        let Some((drawn, renderer, _)) = self.prepared.as_ref() else { return false };
        let dragged = match renderer {
            Renderer::Compute(frame) => frame.is_dragged(),
            Renderer::Fragment(sky) => sky.is_dragged(),
            Renderer::FragmentBeams(_) => false,
        };
        dragged && *drawn == self.controls
    }

    /// What the GPU crate has built so far: [pipelines, scattering tables, shadow faces]
    /// (airlight_gpu::stats; a camera move adds none).
    pub fn builds(&self) -> Vec<f64> {
        let b = airlight_gpu::stats::builds();
        vec![b.pipelines as f64, b.tables as f64, b.shadow_faces as f64]
    }

    /// Drags the sun, or the first point or spot light, by (dx, dy) radians of the view.
    pub fn drag_light(&mut self, dx: f64, dy: f64) {
        self.controls.drag_light(dx, dy);
    }

    /// Moves the camera towards (factor < 1) or away from the point it looks at.
    pub fn dolly(&mut self, factor: f64) {
        self.controls.dolly(factor);
    }

    /// Flies the camera and the point it looks at by (forward, right, up) times the distance
    /// between them (the page's WASD/QE keys).
    pub fn fly(&mut self, forward: f64, right: f64, up: f64) {
        self.controls.fly(forward, right, up);
    }

    /// The scene text that renders the current view (for `airlight render`).
    pub fn scene_text(&self) -> String {
        let table = self.controls.apply(&self.base, Path::new("scenes"), self.scene_size);
        toml::to_string(&table).unwrap_or_default()
    }

    /// Draws the current view into the canvas (the renderer is prepared again when a control
    /// changed) and returns its size as [width, height]; the GPU work completes after the
    /// promise of [`App::done`] resolves.
    pub fn draw(&mut self, canvas: &web_sys::HtmlCanvasElement) -> Result<Vec<u32>, JsValue> {
        // A camera move, a knob, the lights' power: uniforms rewritten (another preset's passes
        // built at most), never the table or the shadow faces; anything else prepares anew.
        self.update_in_place();
        if self.prepared.as_ref().map(|p| &p.0) != Some(&self.controls) {
            self.prepared = None;
            let text = self.scene_text();
            let prepared = self
                .parse(&self.scene, &text)
                .and_then(|scene| {
                    let size = (scene.camera.width, scene.camera.height);
                    let renderer = if self.gpu.has_compute() {
                        Renderer::Compute(prepare(self.gpu, &scene, self.controls.method, self.controls.knobs())?)
                    } else {
                        prepare_fragment(self.gpu, &scene, self.controls.knobs())?
                    };
                    Ok((renderer, size, (scene.camera, scene.lights)))
                })
                .map_err(|e| {
                    self.status = e.clone();
                    JsValue::from_str(&e)
                })?;
            self.built = Some(prepared.2);
            self.status.clear();
            self.prepared = Some((self.controls.clone(), prepared.0, prepared.1));
            self.shown = self.preset_prepared();
        }
        let (w, h) = self.prepared.as_ref().expect("prepared above").2;
        let d = &self.gpu.device;
        // The surface is configured once per size, not every frame.
        if self.configured != (w, h) {
            canvas.set_width(w);
            canvas.set_height(h);
            self.surface.configure(
                d,
                &wgpu::SurfaceConfiguration {
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    format: self.format,
                    width: w,
                    height: h,
                    present_mode: wgpu::PresentMode::Fifo,
                    desired_maximum_frame_latency: 2,
                    alpha_mode: wgpu::CompositeAlphaMode::Auto,
                    view_formats: vec![],
                    color_space: Default::default(),
                },
            );
            self.configured = (w, h);
        }
        let prepared = &self.prepared.as_ref().expect("prepared above").1;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("web frame") });
        match prepared {
            Renderer::Compute(frame) => frame.submit(),
            Renderer::Fragment(sky) => sky.encode(&mut enc),
            Renderer::FragmentBeams(beams) => beams.encode(&mut enc),
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            _ => return Err(JsValue::from_str("the canvas gave no texture to draw into")),
        };
        let view = frame.texture.create_view(&Default::default());
        let u = DisplayUniform {
            size: [w, h],
            stride: w,
            srgb_target: u32::from(self.format.is_srgb()),
            view: [0.0, 0.0, w as f32, h as f32],
            exposure: 2f32.powf(self.controls.exposure as f32),
            split: -1.0,
            has_reference: 0,
            difference: 0,
        };
        match prepared {
            Renderer::Compute(frame) => {
                let (buffer, stride) = frame.image_buffer();
                let u = DisplayUniform { stride, ..u };
                self.display.draw(d, &self.gpu.queue, &mut enc, &view, buffer, None, &u);
            }
            Renderer::Fragment(sky) => {
                self.display.draw_texture(d, &self.gpu.queue, &mut enc, &view, sky.image_view(), &u)
            }
            Renderer::FragmentBeams(beams) => {
                self.display.draw_texture(d, &self.gpu.queue, &mut enc, &view, beams.image_view(), &u)
            }
        }
        self.gpu.queue.submit([enc.finish()]);
        self.gpu.queue.present(frame);
        Ok(vec![w, h])
    }

    /// A promise that resolves when the GPU has finished the work submitted so far.
    pub fn done(&self) -> js_sys::Promise {
        let queue = self.gpu.queue.clone();
        let promise = js_sys::Promise::new(&mut |resolve, _reject| {
            queue.on_submitted_work_done(move || {
                let _ = resolve.call0(&JsValue::NULL);
            });
        });
        if !self.gpu.has_compute() {
            poll_until_idle(self.gpu.device.clone());
        }
        promise
    }
}
