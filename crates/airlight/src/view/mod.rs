//! `airlight view SCENE`: an interactive window (winit + wgpu) with an egui panel.
//!
//! The scene is rendered by the GPU method chosen (the beams, the sky, or sun shafts, as
//! `airlight render` does) into an HDR buffer that the display pass tone maps into the window;
//! the panel changes the method and its knobs, the medium, the lights, the sun and the
//! exposure; the mouse orbits (left drag), looks around (right drag) and drags the sun or the
//! first point or spot light (middle drag), the wheel dollies,
//! WASD/QE fly. Every change re-renders once; when nothing changes the viewer sleeps (it only
//! wakes twice a second to see whether the scene file changed, and reloads it when it has).
//! "Save view" writes the image (EXR and PNG) and the scene file that renders it again;
//! "CPU reference" renders the current view with the reference in the background (with a
//! progress bar) and shows it beside the GPU image (A/B split) or as an error heat map.
//!
//! Text is drawn with DejaVu Sans, shipped in `assets/fonts` (egui's own fonts are not used).
//! A camera move (orbit, look, dolly, fly) rewrites the view's uniforms and draws one frame:
//! no table, shadow face or pipeline is built (the sky and sun-shaft scenes excepted, whose
//! sky follows the view). The exposure is the display's alone (no frame); the method's knobs
//! and the lights' power are rewritten in uniforms (another preset or method builds its
//! pipelines once, never the table or the shadow faces). A light moved or its cone changed, and
//! the sun, are taken in place too (the moved light's shadow faces rendered again; the sky's
//! table of its light integrated again, smaller while the sun is dragged). Other changes (the
//! medium, the resolution) rebuild the renderer.
//!
//! Progressive refinement: while the view is still (300 ms), dobashi2002's interactive picture
//! is refined to the high preset and then to the check (`--refine`; on a software adapter to
//! high only, as the check takes seconds a frame there), the panel saying which is on screen;
//! a move draws the interactive preset again from the passes kept, building nothing. A sky
//! drawn with a dragged sun's smaller table is drawn once more, in full, when still.
//! Limits: on a software rasteriser a frame takes seconds (the window does not answer while it
//! draws), so the render resolution defaults to half the scene's.
//!
//! Uses: `gpu_args`; used by: `crate`, `view::panel`, `view::state`, `view::window`.

use crate::gpu_args::{gpu_frame, gpu_method, parse_method, GpuArgs};
use crate::Failure;
use airlight_core::camera::Camera;
use airlight_core::image::{HdrImage, ToneMap};
use airlight_core::light::Light;
use airlight_core::method::Method;
use airlight_core::Rgb;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::controls::{Controls, Knobs};
use airlight_gpu::display::{DisplayPass, DisplayUniform};
use airlight_gpu::wgpu;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

mod panel;
mod state;
mod window;

#[derive(Args)]
pub struct ViewArgs {
    /// Scene file (TOML, or a glTF file with its lights and camera).
    pub scene: PathBuf,
    /// GPU method (default: the scene's, else dobashi2002).
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// Render resolution as a fraction of the scene's camera size.
    #[arg(long, default_value_t = 0.5)]
    pub scale: f64,
    /// Hide the panel.
    #[arg(long)]
    pub no_panel: bool,
    /// Save what the window shows (PNG) after `--frames` frames and exit (for tests and
    /// documentation).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Frames drawn before the screenshot.
    #[arg(long, default_value_t = 2)]
    pub frames: u32,
    /// For tests: destroy the GPU device after this many frames, as a driver reset would lose
    /// it; the viewer makes a new one and draws on.
    #[arg(long, hide = true)]
    pub lose_device_after: Option<u32>,
    /// With --screenshot: orbit the camera by this many degrees every frame after the first,
    /// and report at exit what the moves built (nothing, where the view can move without a
    /// rebuild) and the time from a move to its frame against a steady frame.
    #[arg(long, default_value_t = 0.0)]
    pub orbit: f64,
    /// While the view is still, refine dobashi2002's interactive picture to this preset, one step
    /// at a time (`off`, `high`, `exact`; default: `exact` on a hardware GPU, `high` on a software
    /// one, `off` with --screenshot). A move draws the interactive preset again, building
    /// nothing.
    #[arg(long, value_parser = ["off", "high", "exact"])]
    pub refine: Option<String>,
    /// Folder for saved views.
    #[arg(long, default_value = "out/views")]
    pub out: PathBuf,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Width of the panel (logical pixels).
const PANEL: f32 = 320.0;

static FONT: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// A reference render of the current view, running in the background.
struct ReferenceJob {
    rows: Arc<AtomicUsize>,
    total: usize,
    cancel: Arc<AtomicBool>,
    result: std::sync::mpsc::Receiver<Option<HdrImage>>,
}

struct Gfx {
    window: Arc<Window>,
    gpu: &'static airlight_gpu::Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    display: DisplayPass,
}

struct App {
    args: ViewArgs,
    base: toml::Table,
    /// The scene file's lights' power, before any control.
    file_power: Vec<Rgb>,
    /// The camera and lights of the scene the renderer was built from (typed edits start here).
    built: Option<(Camera, Vec<Light>)>,
    dir: PathBuf,
    scene_size: (u32, u32),
    /// An atmosphere without lights: only the methods that draw skies are offered.
    sky_only: bool,
    mtime: Option<SystemTime>,
    controls: Controls,
    rendered: Option<Controls>,
    renderer: Option<airlight_gpu::frame::Frame>,
    image_size: (u32, u32),
    gpu_ms: Option<f64>,
    frame_times: Vec<Instant>,
    /// Camera moves drawn without rebuilding the renderer.
    moves: usize,
    /// The builds counted when the renderer was last built, and per move the wall-clock ms
    /// from the move to its frame done and (with --orbit) of the same view drawn again.
    builds_at_build: Option<airlight_gpu::stats::Builds>,
    move_ms: Vec<f64>,
    steady_ms: Vec<f64>,
    /// dobashi2002's preset on screen (None for the other methods), when the picture last
    /// changed, and the refinements drawn since the renderer was built, with their builds.
    shown: Option<Quality>,
    changed_at: Instant,
    refined: Vec<(Quality, Quality, airlight_gpu::stats::Builds)>,
    status: String,
    reference: Option<wgpu::Buffer>,
    job: Option<ReferenceJob>,
    split: f32,
    difference: bool,
    drag: Option<(MouseButton, (f64, f64))>,
    cursor: (f64, f64),
    frames: u32,
    saved: u32,
    gfx: Option<Gfx>,
    adapter: String,
    error: Option<Failure>,
}

/// The scene file's table, and its lights' power (W/sr or W/m²) before any control.
fn read_table(path: &std::path::Path) -> Result<(toml::Table, Vec<Rgb>), Failure> {
    // Validate first, so that a bad file gives the usual FILE:LINE: FIELD: message.
    let scene = crate::load_scene(path)?;
    let text = std::fs::read_to_string(path).map_err(|e| Failure::Other(format!("{}: {e}", path.display())))?;
    let table = toml::from_str(&text).map_err(|e| Failure::Other(format!("{}: {e}", path.display())))?;
    Ok((table, scene.lights.iter().map(Light::power).collect()))
}

pub fn run(args: ViewArgs) -> Result<(), Failure> {
    let scene = crate::load_scene(&args.scene)?;
    let (base, file_power) = read_table(&args.scene)?;
    let method = args.method.unwrap_or(scene.render.method.on_gpu_or_default());
    if !method.on_gpu() {
        return Err(Failure::Other(format!(
            "--method: {method} is not a GPU method ({})",
            crate::gpu_args::gpu_method_names()
        )));
    }
    let dir = args.scene.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    let knobs = Knobs {
        planes: args.gpu.planes,
        quality: args.gpu.quality.unwrap_or(Quality::Interactive),
        epsilon: args.gpu.epsilon.unwrap_or(airlight_gpu::beams::Settings::default().epsilon),
        steps: args.gpu.steps,
        per_slab: args.gpu.per_slab,
    };
    let controls = Controls::new(&base, method, knobs, args.scale.clamp(0.05, 4.0));
    let mut app = App {
        mtime: std::fs::metadata(&args.scene).and_then(|m| m.modified()).ok(),
        args,
        base,
        file_power,
        built: None,
        dir,
        scene_size: (scene.camera.width, scene.camera.height),
        sky_only: scene.atmosphere.is_some() && scene.lights.is_empty(),
        controls,
        rendered: None,
        renderer: None,
        image_size: (1, 1),
        gpu_ms: None,
        frame_times: Vec::new(),
        moves: 0,
        builds_at_build: None,
        move_ms: Vec::new(),
        steady_ms: Vec::new(),
        shown: None,
        changed_at: Instant::now(),
        refined: Vec::new(),
        status: String::new(),
        reference: None,
        job: None,
        split: -1.0,
        difference: false,
        drag: None,
        cursor: (0.0, 0.0),
        frames: 0,
        saved: 0,
        gfx: None,
        adapter: String::new(),
        error: None,
    };
    let event_loop = EventLoop::new().map_err(|e| Failure::Other(format!("cannot open a window: {e}")))?;
    event_loop.set_control_flow(ControlFlow::Wait);
    event_loop.run_app(&mut app).map_err(|e| Failure::Other(format!("the window failed: {e}")))?;
    match app.error.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let (iw, ih) = self.scene_size;
        let scale = self.controls.scale;
        let size = winit::dpi::LogicalSize::new(
            (iw as f64 * scale).max(200.0) + self.panel_width() as f64,
            (ih as f64 * scale).max(if self.args.no_panel { 100.0 } else { 560.0 }),
        );
        let attrs = Window::default_attributes()
            .with_title(format!("airlight — {}", self.args.scene.display()))
            .with_inner_size(size);
        let window = match event_loop.create_window(attrs) {
            Ok(w) => Arc::new(w),
            Err(e) => {
                self.error = Some(Failure::Other(format!("cannot open a window: {e}")));
                event_loop.exit();
                return;
            }
        };
        match self.open_gfx(window.clone()) {
            Ok(gfx) => {
                self.gfx = Some(gfx);
                window.request_redraw();
            }
            Err(e) => {
                self.error = Some(Failure::Other(e));
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(gfx) = &mut self.gfx else { return };
        let response = gfx.egui_state.on_window_event(&gfx.window, &event);
        if response.repaint {
            gfx.window.request_redraw();
        }
        let window = gfx.window.clone();
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                gfx.config.width = size.width.max(1);
                gfx.config.height = size.height.max(1);
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                self.draw();
                if self.error.is_some()
                    || (self.args.screenshot.is_some() && self.frames >= self.args.frames && self.renderer.is_some())
                {
                    event_loop.exit();
                }
            }
            _ if response.consumed => {}
            WindowEvent::MouseInput { state, button, .. } => {
                self.drag = (state == ElementState::Pressed).then_some((button, self.cursor));
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = (position.x, position.y);
                if let Some((button, from)) = self.drag {
                    let (dx, dy) = ((position.x - from.0) * 0.005, (position.y - from.1) * 0.005);
                    let c = &mut self.controls;
                    match button {
                        MouseButton::Middle => c.drag_light(dx, -dy),
                        MouseButton::Left => c.orbit(dx, dy),
                        _ => {
                            c.yaw += dx;
                            c.pitch = (c.pitch - dy).clamp(-1.5, 1.5);
                        }
                    }
                    self.drag = Some((button, self.cursor));
                    window.request_redraw();
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                self.controls.dolly((1.0 - 0.1 * lines).max(0.05));
                window.request_redraw();
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                // A twentieth of the distance to the point looked at, per key press.
                let step = 0.05;
                let flight = match event.physical_key {
                    PhysicalKey::Code(KeyCode::KeyW) => Some((step, 0.0, 0.0)),
                    PhysicalKey::Code(KeyCode::KeyS) => Some((-step, 0.0, 0.0)),
                    PhysicalKey::Code(KeyCode::KeyD) => Some((0.0, step, 0.0)),
                    PhysicalKey::Code(KeyCode::KeyA) => Some((0.0, -step, 0.0)),
                    PhysicalKey::Code(KeyCode::KeyE) => Some((0.0, 0.0, step)),
                    PhysicalKey::Code(KeyCode::KeyQ) => Some((0.0, 0.0, -step)),
                    _ => None,
                };
                if let Some((f, r, u)) = flight {
                    self.controls.fly(f, r, u);
                    window.request_redraw();
                }
                if event.physical_key == PhysicalKey::Code(KeyCode::F12) {
                    self.save_view();
                    window.request_redraw();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = &self.gfx else { return };
        let window = gfx.window.clone();
        // Hot reload.
        let mtime = std::fs::metadata(&self.args.scene).and_then(|m| m.modified()).ok();
        if mtime != self.mtime {
            self.mtime = mtime;
            match read_table(&self.args.scene) {
                Ok((t, power)) => {
                    self.base = t;
                    self.file_power = power;
                    self.rendered = None;
                    self.status = "reloaded the scene file".into();
                }
                Err(Failure::Input(e)) => self.status = e.to_string(),
                Err(Failure::Other(e) | Failure::Usage(e)) => self.status = e,
                Err(Failure::Cancelled) => {}
            }
            window.request_redraw();
        }
        // The background reference.
        let mut wake = Instant::now() + Duration::from_millis(500);
        if let Some(job) = &self.job {
            match job.result.try_recv() {
                Ok(Some(img)) => {
                    let data: Vec<[f32; 4]> =
                        img.pixels.iter().map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0]).collect();
                    use wgpu::util::DeviceExt;
                    self.reference = Some(gfx.gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("reference"),
                        contents: bytemuck::cast_slice(&data),
                        usage: wgpu::BufferUsages::STORAGE,
                    }));
                    self.split = 0.5;
                    self.job = None;
                }
                Ok(None) | Err(std::sync::mpsc::TryRecvError::Disconnected) => self.job = None,
                Err(std::sync::mpsc::TryRecvError::Empty) => wake = Instant::now() + Duration::from_millis(200),
            }
            window.request_redraw();
        }
        // A still view refines once it has been still long enough.
        if self.rendered.as_ref() == Some(&self.controls) && (self.settling() || self.next_refinement().is_some()) {
            let due = self.changed_at + self.still_delay();
            if Instant::now() >= due {
                window.request_redraw();
            } else {
                wake = wake.min(due);
            }
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(wake));
    }
}
