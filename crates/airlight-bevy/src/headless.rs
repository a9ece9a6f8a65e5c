//! A headless Bevy app that draws an airlight scene file's world into an HDR image and reads it
//! back: what the plugin's tests compare with airlight's own render and what the side-by-side
//! benchmark times (`examples/side_by_side.rs`). The scene's surfaces are drawn unlit in the
//! colour of their emission (`scene::Surfaces::Emission`), so that a frame is comparable with
//! airlight's renders of the same file; the camera's target is `Rgba16Float` without tone
//! mapping, and [`Headless::steady`] returns it in airlight's units (the target over
//! `683 · exposure`, `units.rs`). Beside it, what those comparisons share: airlight's CPU
//! reference of a scene ([`reference()`]) and a table's rows written as JSON ([`write_json`]).
//!
//! Uses: `scene`, `units`; used by: `crate`.

use crate::scene::{spawn, Surfaces};
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use bevy::app::PluginsState;
use bevy::asset::RenderAssetUsages;
use bevy::camera::{Exposure, RenderTarget};
use bevy::core_pipeline::tonemapping::{DebandDither, Tonemapping};
use bevy::ecs::system::EntityCommands;
use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages};
use bevy::render::renderer::RenderDevice;
use bevy::window::ExitCondition;
use std::sync::{Arc, Mutex};

/// The camera's exposure (Bevy's default, `Exposure::BLENDER`).
const EV100: f32 = 9.7;

/// A row of a side-by-side benchmark: what was drawn, its frame times (ms, wall clock, GPU
/// finished) and its last frame in airlight's units.
pub struct Measured {
    pub name: String,
    pub min_ms: f64,
    pub median_ms: f64,
    pub image: HdrImage,
}

/// A headless app drawing one scene (see the module documentation).
pub struct Headless {
    pub app: App,
    frames: Arc<Mutex<Vec<Vec<u8>>>>,
    size: (u32, u32),
    /// What one W sr⁻¹ m⁻² is in the target (`683 · exposure`).
    k: f64,
}

impl Headless {
    /// An app drawing `scene` at its camera's size; `camera` adds to (or takes from) the
    /// camera entity, which carries [`crate::Airlight`] unless removed. Rendering is not
    /// pipelined, so that [`Headless::frame`] times one frame from start to end.
    pub fn new(scene: &Scene, camera: impl FnOnce(&mut EntityCommands) + Send + Sync + 'static) -> Headless {
        let k = crate::units::target_per_radiance(Exposure { ev100: EV100 }.exposure() as f64);
        let size = (scene.camera.width, scene.camera.height);
        let mut app = App::new();
        let plugins = DefaultPlugins
            .set(WindowPlugin { primary_window: None, exit_condition: ExitCondition::DontExit, ..default() })
            .disable::<bevy::winit::WinitPlugin>()
            .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>()
            // Pipelines compiled on the frame that asks for them: a steady frame is a drawn one.
            .set(bevy::render::RenderPlugin { synchronous_pipeline_compilation: true, ..default() });
        // One global logger a process: the first app's.
        static LOGGING: std::sync::Once = std::sync::Once::new();
        let mut first = false;
        LOGGING.call_once(|| first = true);
        if first {
            app.add_plugins(plugins);
        } else {
            app.add_plugins(plugins.disable::<bevy::log::LogPlugin>());
        }
        app.add_plugins(crate::AirlightPlugin);
        let frames: Arc<Mutex<Vec<Vec<u8>>>> = Arc::default();
        let sink = frames.clone();
        let scene = scene.clone();
        let camera = Mutex::new(Some(camera));
        app.add_systems(
            Startup,
            move |mut commands: Commands,
                  mut meshes: ResMut<Assets<Mesh>>,
                  mut materials: ResMut<Assets<StandardMaterial>>,
                  mut images: ResMut<Assets<Image>>| {
                let mut image = Image::new_fill(
                    Extent3d { width: size.0, height: size.1, depth_or_array_layers: 1 },
                    TextureDimension::D2,
                    &[0; 8],
                    TextureFormat::Rgba16Float,
                    RenderAssetUsages::default(),
                );
                image.texture_descriptor.usage =
                    TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC | TextureUsages::TEXTURE_BINDING;
                let target = images.add(image);
                let surfaces = Surfaces::Emission { target_per_radiance: k as f32 };
                let entity = spawn(&mut commands, &mut meshes, &mut materials, &scene, surfaces)
                    .unwrap_or_else(|e| panic!("{}: {e}", scene.path.display()));
                let mut c = commands.entity(entity);
                c.insert((
                    RenderTarget::Image(target.clone().into()),
                    Tonemapping::None,
                    DebandDither::Disabled,
                    Exposure { ev100: EV100 },
                    Camera { clear_color: ClearColorConfig::Custom(Color::BLACK), ..default() },
                ));
                if let Some(f) = camera.lock().unwrap().take() {
                    f(&mut c);
                }
                let sink = sink.clone();
                commands.spawn(Readback::texture(target)).observe(move |event: On<ReadbackComplete>| {
                    sink.lock().unwrap().push(event.data.clone());
                });
            },
        );
        while app.plugins_state() == PluginsState::Adding {
            bevy::tasks::tick_global_task_pools_on_main_thread();
        }
        app.finish();
        app.cleanup();
        Headless { app, frames, size, k }
    }

    /// Draws until no pipeline waits to be compiled and three frames in a row read back alike,
    /// and returns the last in airlight's units; panics after `limit_s` seconds.
    pub fn steady(&mut self, limit_s: u64) -> HdrImage {
        let start = std::time::Instant::now();
        self.frames.lock().unwrap().clear();
        loop {
            self.frame();
            let waiting = self
                .app
                .sub_app(bevy::render::RenderApp)
                .world()
                .get_resource::<bevy::render::render_resource::PipelineCache>()
                .map_or(0, |c| c.waiting_pipelines().count());
            let frames = self.frames.lock().unwrap();
            let n = frames.len();
            if waiting == 0 && n >= 4 && frames[n - 1] == frames[n - 2] && frames[n - 2] == frames[n - 3] {
                return self.decode(&frames[n - 1]);
            }
            assert!(start.elapsed().as_secs() < limit_s, "no steady frame after {n} read back in {limit_s} s");
        }
    }

    /// Draws one frame and waits for the GPU to finish it; returns the wall-clock time (s).
    pub fn frame(&mut self) -> f64 {
        let start = std::time::Instant::now();
        self.app.update();
        let device = self.app.world().resource::<RenderDevice>().wgpu_device().clone();
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        start.elapsed().as_secs_f64()
    }

    /// Draws until steady (see [`Headless::steady`]), then times `frames` frames: the last
    /// frame in airlight's units and the frames' minimum and median, under `name`.
    pub fn measure(&mut self, name: String, frames: usize, limit_s: u64) -> Measured {
        let image = self.steady(limit_s);
        let mut t: Vec<f64> = (0..frames.max(1)).map(|_| self.frame() * 1e3).collect();
        t.sort_by(f64::total_cmp);
        Measured { name, min_ms: t[0], median_ms: t[t.len() / 2], image: self.last().unwrap_or(image) }
    }

    /// The last frame read back, in airlight's units.
    pub fn last(&self) -> Option<HdrImage> {
        self.frames.lock().unwrap().last().map(|b| self.decode(b))
    }

    fn decode(&self, bytes: &[u8]) -> HdrImage {
        let (w, h) = (self.size.0 as usize, self.size.1 as usize);
        let row = (w * 8).next_multiple_of(256);
        let mut image = HdrImage::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let at = y * row + x * 8;
                let c = |i: usize| half::f16::from_le_bytes([bytes[at + 2 * i], bytes[at + 2 * i + 1]]).to_f32() as f64;
                image.pixels[y * w + x] = glam::DVec3::new(c(0), c(1), c(2)) / self.k;
            }
        }
        image
    }
}

/// airlight's CPU reference of `scene` (converged to 1e-4 per pixel), its time on stderr.
pub fn reference(scene: &Scene) -> HdrImage {
    eprintln!("the CPU reference of {} ...", scene.path.display());
    let start = std::time::Instant::now();
    let image = airlight_core::reference::Reference::new(scene, 1e-4)
        .render(&Default::default(), &|_| {})
        .unwrap_or_else(|_| unreachable!("not cancelled"))
        .image;
    eprintln!("  {:.1} s", start.elapsed().as_secs_f64());
    image
}

/// Writes `doc` as pretty JSON to `path`, atomically (a temporary file beside it, renamed).
pub fn write_json(path: &std::path::Path, doc: &impl serde::Serialize) -> std::io::Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(doc).map_err(std::io::Error::other)?)?;
    std::fs::rename(&tmp, path)
}
