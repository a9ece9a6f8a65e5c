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
//! pipelines once, never the table or the shadow faces). Other changes (the medium, a light's
//! place or cone, the sun, the resolution) rebuild the renderer.
//!
//! Progressive refinement: while the view is still (300 ms), dobashi2002's interactive picture
//! is refined to the high preset and then to the check (`--refine`; on a software adapter to
//! high only, as the check takes seconds a frame there), the panel saying which is on screen;
//! a move draws the interactive preset again from the passes kept, building nothing.
//! Limits: on a software rasteriser a frame takes seconds (the window does not answer while it
//! draws), so the render resolution defaults to half the scene's.

use crate::gpu_args::{gpu_frame, gpu_method, parse_method, GpuArgs};
use crate::Failure;
use airlight_core::camera::Camera;
use airlight_core::image::{HdrImage, ToneMap};
use airlight_core::light::Light;
use airlight_core::method::Method;
use airlight_core::Rgb;
use airlight_gpu::controls::{Controls, Knobs};
use airlight_gpu::display::{DisplayPass, DisplayUniform};
use airlight_gpu::quality::Quality;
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

impl App {
    fn panel_width(&self) -> f32 {
        if self.args.no_panel {
            0.0
        } else {
            PANEL
        }
    }

    /// The scene of the current controls.
    fn current_scene(&self) -> Result<(airlight_core::scene::Scene, String), Failure> {
        let table = self.controls.apply(&self.base, &self.dir, self.scene_size);
        let text = toml::to_string(&table).map_err(|e| Failure::Other(e.to_string()))?;
        let scene = crate::parse_scene(&self.args.scene, &text)?;
        Ok((scene, text))
    }

    /// The command-line knobs of the current controls at dobashi2002's preset `quality`.
    fn gpu_args(&self, quality: Quality) -> GpuArgs {
        let k = self.controls.knobs();
        GpuArgs {
            quality: Some(quality),
            planes: k.planes,
            epsilon: (quality == Quality::Exact).then_some(k.epsilon),
            steps: k.steps,
            per_slab: k.per_slab && quality == Quality::Exact,
            // The lit-interval knobs do not reach the check.
            visibility: if quality == Quality::Exact { "maps".into() } else { self.args.gpu.visibility.clone() },
            boundary_samples: self.args.gpu.boundary_samples.filter(|_| quality != Quality::Exact),
            ..self.args.gpu.clone()
        }
    }

    /// The preset a still view refines to (None: off).
    fn refine_target(&self) -> Option<Quality> {
        let software = self.gfx.as_ref().is_some_and(|g| g.gpu.info.device_type == wgpu::DeviceType::Cpu);
        match self.args.refine.as_deref() {
            Some("off") => None,
            Some("high") => Some(Quality::High),
            Some(_) => Some(Quality::Exact),
            None if self.args.screenshot.is_some() => None,
            None if software => Some(Quality::High),
            None => Some(Quality::Exact),
        }
    }

    /// How long the view must be still before it refines (none in a scripted run, so that its
    /// frames are deterministic).
    fn still_delay(&self) -> Duration {
        if self.args.screenshot.is_some() {
            Duration::ZERO
        } else {
            Duration::from_millis(300)
        }
    }

    /// The next preset a still view refines to, if any.
    fn next_refinement(&self) -> Option<Quality> {
        let target = self.refine_target()?;
        let next = self.shown?.finer()?;
        let rank = |q: Quality| Quality::ALL.iter().position(|p| *p == q);
        (self.renderer.is_some() && rank(next) <= rank(target)).then_some(next)
    }

    /// Re-renders when the controls changed since the last render, and refines a still view.
    fn render_if_needed(&mut self) {
        if self.rendered.as_ref() == Some(&self.controls) {
            self.refine_if_still();
            return;
        }
        if self.gfx.is_none() {
            return;
        }
        let change = self.rendered.as_ref().map(|r| self.controls.change_from(r));
        if change.is_some_and(|c| !c.redraws()) {
            // The exposure: the display pass applies it when it paints.
            self.rendered = Some(self.controls.clone());
            return;
        }
        // A camera move, a knob, the lights' power: uniforms rewritten (a method's passes built
        // at most) and one frame drawn; anything else, or what the renderer refuses (a view the
        // scene's table does not reach), builds the renderer anew.
        if let Some(c) = change.filter(|c| !c.scene) {
            if self.renderer.is_some() && self.update_in_place(c) {
                return;
            }
        }
        self.build();
    }

    /// Applies `c` to the renderer without building it again and draws; false (the renderer
    /// possibly half changed, to be built anew) where it refuses.
    fn update_in_place(&mut self, c: airlight_gpu::controls::Change) -> bool {
        // Typed edits of what the renderer was built from: no scene file written or parsed, but
        // for a light dragged or its cone changed (whose frame the scene's validation derives).
        let Some((built_camera, built_lights)) = &self.built else { return false };
        let camera = self.controls.camera(built_camera);
        let lights = match c.light_power && !c.lights {
            true => match self.controls.light_power(built_lights, &self.file_power) {
                Some(l) => Some(l),
                None => return false,
            },
            false => None,
        };
        let moved_lights = match c.lights {
            true => match self.current_scene() {
                Ok((scene, _)) => Some(scene),
                Err(_) => return false,
            },
            false => None,
        };
        let base = self.controls.quality;
        // A move after a refinement draws the interactive preset again (its passes are kept).
        let settings = if c.knobs || self.shown.is_some_and(|q| q != base) {
            match gpu_method(self.controls.method, &self.gpu_args(base)) {
                Ok(sk) => Some(sk),
                Err(_) => return false,
            }
        } else {
            None
        };
        let Some(gfx) = &self.gfx else { return false };
        let r = self.renderer.as_mut().expect("checked by the caller");
        let start = Instant::now();
        let edit = airlight_gpu::frame::Edit {
            settings,
            lights: moved_lights.as_ref(),
            power: lights.as_deref(),
            camera: c.camera.then_some(&camera),
        };
        if r.apply(&edit).is_err() {
            return false;
        }
        let wait = || gfx.gpu.device.poll(wgpu::PollType::wait_indefinitely()).map(|_| ());
        self.gpu_ms = r.frame();
        let _ = wait();
        if c.camera {
            self.move_ms.push(start.elapsed().as_secs_f64() * 1e3);
            if self.args.orbit != 0.0 {
                let again = Instant::now();
                r.frame();
                let _ = wait();
                self.steady_ms.push(again.elapsed().as_secs_f64() * 1e3);
            }
            self.moves += 1;
        }
        self.shown = (self.controls.method == Method::Dobashi2002).then_some(base);
        // The lights as the renderer now has them (typed power edits start there).
        if let (Some(built), Some(scene)) = (&mut self.built, moved_lights) {
            built.1 = scene.lights;
        } else if let (Some(built), Some(l)) = (&mut self.built, lights) {
            built.1 = l;
        }
        self.drawn();
        true
    }

    /// Draws the next preset where the view has been still long enough.
    fn refine_if_still(&mut self) {
        let Some(next) = self.next_refinement() else { return };
        if self.changed_at.elapsed() < self.still_delay() {
            return;
        }
        let Ok((s, k)) = gpu_method(self.controls.method, &self.gpu_args(next)) else {
            self.shown = None;
            return;
        };
        let r = self.renderer.as_mut().expect("checked by next_refinement");
        let before = airlight_gpu::stats::builds();
        if r.set_settings(&s, k).is_err() {
            // A sky without lights: its settings are built in; nothing to refine.
            self.shown = None;
            return;
        }
        self.gpu_ms = r.frame();
        let from = self.shown.unwrap_or(next);
        self.refined.push((from, next, airlight_gpu::stats::builds().since(&before)));
        self.shown = Some(next);
        self.frame_times.push(Instant::now());
        self.changed_at = Instant::now();
    }

    /// Bookkeeping after the picture changed: a new view (a stale reference is dropped).
    fn drawn(&mut self) {
        self.frame_times.push(Instant::now());
        self.changed_at = Instant::now();
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
        self.reference = None;
        self.rendered = Some(self.controls.clone());
    }

    /// Builds the renderer of the current controls and draws.
    fn build(&mut self) {
        let Some(gfx) = &self.gfx else { return };
        self.renderer = None;
        self.refined.clear();
        let base = self.controls.quality;
        self.built = None;
        match self.current_scene().and_then(|(scene, _)| {
            let r = gpu_frame(gfx.gpu, &scene, self.controls.method, &self.gpu_args(base))?;
            Ok((r, scene))
        }) {
            Ok((r, scene)) => {
                let size = (scene.camera.width, scene.camera.height);
                self.built = Some((scene.camera, scene.lights));
                self.builds_at_build = Some(airlight_gpu::stats::builds());
                self.gpu_ms = r.frame();
                self.image_size = size;
                self.renderer = Some(r);
                self.shown = (self.controls.method == Method::Dobashi2002).then_some(base);
                self.status.clear();
            }
            Err(Failure::Input(e)) => self.status = e.to_string(),
            Err(Failure::Other(e) | Failure::Usage(e)) => self.status = e,
            Err(Failure::Cancelled) => {}
        }
        self.drawn();
    }

    fn start_reference(&mut self) {
        let Ok((scene, _)) = self.current_scene() else { return };
        let rows = Arc::new(AtomicUsize::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = std::sync::mpsc::channel();
        let (r2, c2) = (rows.clone(), cancel.clone());
        let total = scene.camera.height as usize;
        std::thread::spawn(move || {
            let reference = airlight_core::reference::Reference::new(&scene, scene.render.tolerance);
            let out = reference.render(&c2, &|done| r2.store(done, Ordering::Relaxed)).ok().map(|o| o.image);
            let _ = tx.send(out);
        });
        self.job = Some(ReferenceJob { rows, total, cancel, result: rx });
    }

    fn save_view(&mut self) {
        let (Some(r), Ok((_, text))) = (&self.renderer, self.current_scene()) else { return };
        self.saved += 1;
        let stem = self.args.scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let base = self.args.out.join(format!("{stem}-view-{}", self.saved));
        let image = r.image();
        let result =
            crate::output::write_both(&image, &base.with_extension("png"), self.controls.exposure, ToneMap::Aces)
                .and_then(|_| {
                    let toml_path = base.with_extension("toml");
                    airlight_core::image::atomic_write(&toml_path, |tmp| std::fs::write(tmp, &text))
                        .map_err(|e| Failure::Other(format!("{}: {e}", toml_path.display())))
                });
        self.status = match result {
            Ok(()) => format!("saved {}.exr, .png and .toml", base.display()),
            Err(Failure::Other(e) | Failure::Usage(e)) => e,
            Err(_) => "could not save".into(),
        };
    }

    /// The panel.
    fn panel(&mut self, root: &mut egui::Ui) {
        if self.args.no_panel {
            return;
        }
        let adapter = self.adapter.clone();
        let mut save = false;
        let mut reference = false;
        egui::Panel::left("controls").exact_size(PANEL - 12.0).resizable(false).show(root, |ui| {
            ui.heading("airlight");
            ui.label(adapter);
            // The viewer sleeps while nothing changes: a rate over the frames of the last five
            // seconds while it draws, "idle" once it has stopped.
            let pace = {
                let now = Instant::now();
                let recent: Vec<&Instant> =
                    self.frame_times.iter().filter(|t| now.duration_since(**t) < Duration::from_secs(5)).collect();
                match (recent.first(), recent.last()) {
                    (Some(a), Some(b)) if recent.len() >= 2 && now.duration_since(**b) < Duration::from_secs(1) => {
                        format!(
                            "{:.1} frames/s",
                            (recent.len() - 1) as f64 / b.duration_since(**a).as_secs_f64().max(1e-6)
                        )
                    }
                    _ => "idle (draws when something changes)".to_string(),
                }
            };
            ui.label(match self.gpu_ms {
                Some(ms) => format!("GPU {ms:.1} ms per frame; {pace}"),
                None => format!("{pace} (no GPU timestamps)"),
            });
            if let Some(q) = self.shown {
                ui.label(match (self.next_refinement(), self.refine_target()) {
                    (Some(_), Some(t)) => format!("on screen: {q} (refines to {t} while still)"),
                    _ => format!("on screen: {q}"),
                });
            }
            ui.separator();
            let c = &mut self.controls;
            // Only the methods that draw this scene (a sky without lights: the paper's).
            let sky_only = self.sky_only;
            egui::ComboBox::from_label("method").selected_text(c.method.name()).show_ui(ui, |ui| {
                for m in Method::GPU.into_iter().filter(|m| !sky_only || m.draws_skies()) {
                    ui.selectable_value(&mut c.method, m, m.name());
                }
            });
            if c.method == Method::Dobashi2002 {
                egui::ComboBox::from_label("quality").selected_text(c.quality.name()).show_ui(ui, |ui| {
                    for q in airlight_gpu::quality::Quality::ALL {
                        ui.selectable_value(&mut c.quality, q, q.name());
                    }
                });
            }
            // The planes and the sub-plane rule belong to the paper's path.
            let sub_planes = c.method != Method::Dobashi2002 || c.quality == airlight_gpu::quality::Quality::Exact;
            if sub_planes {
                ui.add(egui::Slider::new(&mut c.planes, 1..=256).text("planes"));
                ui.add(egui::Slider::new(&mut c.epsilon, 0.0001..=0.05).logarithmic(true).text("ε"));
                ui.checkbox(&mut c.per_slab, "per-slab sub-plane rule");
            }
            if c.method == Method::Raymarch {
                ui.add(egui::Slider::new(&mut c.steps, 4..=1024).logarithmic(true).text("steps"));
            }
            ui.add(egui::Slider::new(&mut c.scale, 0.1..=4.0).text("scale"));
            ui.separator();
            ui.add(egui::Slider::new(&mut c.exposure, -6.0..=12.0).text("exposure"));
            ui.add(egui::Slider::new(&mut c.sigma_scale, 0.0..=4.0).text("σ_t ×"));
            if let Some(a) = &mut c.albedo {
                ui.add(egui::Slider::new(a, 0.0..=1.0).text("albedo"));
            }
            if let Some(g) = &mut c.g {
                ui.add(egui::Slider::new(g, -0.95..=0.95).text("phase g"));
            }
            ui.add(egui::Slider::new(&mut c.light_scale, 0.0..=8.0).text("lights ×"));
            if let Some((cone, edge)) = &mut c.cone {
                ui.add(egui::Slider::new(cone, 1.0..=89.0).text("spot cone (°)"));
                ui.add(egui::Slider::new(edge, 0.0..=30.0).text("spot edge (°)"));
            }
            if let Some((e, a)) = &mut c.sun {
                ui.add(egui::Slider::new(e, -10.0..=90.0).text("sun elevation (°)"));
                ui.add(egui::Slider::new(a, -180.0..=180.0).text("sun azimuth (°)"));
            }
            ui.separator();
            if ui.button("Save view (EXR, PNG, scene)").clicked() {
                save = true;
            }
            if ui.button("CPU reference of this view").clicked() {
                reference = true;
            }
            if let Some(job) = &self.job {
                let f = job.rows.load(Ordering::Relaxed) as f32 / job.total.max(1) as f32;
                ui.add(egui::ProgressBar::new(f).text("reference"));
            }
            if self.reference.is_some() {
                let mut on = self.split >= 0.0;
                ui.checkbox(&mut on, "A/B split (drag with shift)");
                if on && self.split < 0.0 {
                    self.split = 0.5;
                }
                if !on {
                    self.split = -1.0;
                }
                if on {
                    ui.add(egui::Slider::new(&mut self.split, 0.0..=1.0).text("split"));
                }
                ui.checkbox(&mut self.difference, "difference (heat map)");
            }
            if !self.status.is_empty() {
                ui.separator();
                ui.label(&self.status);
            }
        });
        if save {
            self.save_view();
        }
        if reference {
            self.start_reference();
        }
    }

    /// A device, the window's surface and the panel's painter for `window`.
    fn open_gfx(&mut self, window: Arc<Window>) -> Result<Gfx, String> {
        let (gpu, surface) = airlight_gpu::Gpu::with_surface(window.clone()).map_err(|e| e.to_string())?;
        // One device a window (another only after a device loss): it lives as long as the program.
        let gpu: &'static airlight_gpu::Gpu = Box::leak(Box::new(gpu));
        self.adapter = gpu.adapter_name();
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui paints in gamma space: a non-sRGB target; the display pass encodes sRGB.
        let format = caps.formats.iter().copied().find(|f| !f.is_srgb()).unwrap_or(caps.formats[0]);
        let px = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: px.width.max(1),
            height: px.height.max(1),
            present_mode: wgpu::PresentMode::Fifo,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: vec![],
            color_space: Default::default(),
        };
        surface.configure(&gpu.device, &config);
        let egui_ctx = egui::Context::default();
        let mut fonts = egui::FontDefinitions::empty();
        fonts.font_data.insert("dejavu".into(), Arc::new(egui::FontData::from_static(FONT)));
        for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
            fonts.families.entry(family).or_default().push("dejavu".into());
        }
        egui_ctx.set_fonts(fonts);
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        let egui_renderer = egui_wgpu::Renderer::new(&gpu.device, format, Default::default());
        let display = DisplayPass::new(&gpu.device, format);
        Ok(Gfx { window, gpu, surface, config, egui_ctx, egui_state, egui_renderer, display })
    }

    /// After the device was lost (a driver reset, the GPU removed): everything built on it is
    /// dropped, and a new device, surface and renderer are made for the same window and view.
    fn recover_lost_device(&mut self, why: &str) {
        let Some(old) = self.gfx.take() else { return };
        let window = old.window.clone();
        drop(old);
        self.renderer = None;
        self.rendered = None;
        self.reference = None;
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
        match self.open_gfx(window) {
            Ok(gfx) => {
                println!("the GPU device was lost ({why}): drawing again on a new device");
                gfx.window.request_redraw();
                self.gfx = Some(gfx);
                self.render_if_needed();
                self.status = format!("the GPU device was lost ({why}); drawing on a new device");
            }
            Err(e) => {
                self.error =
                    Some(Failure::Other(format!("the GPU device was lost ({why}) and no new one could be made: {e}")))
            }
        }
    }

    fn draw(&mut self) {
        // A poll runs the device's callbacks, the loss's among them.
        if let Some(g) = &self.gfx {
            let _ = g.gpu.device.poll(wgpu::PollType::Poll);
        }
        if let Some(why) = self.gfx.as_ref().and_then(|g| g.gpu.lost()) {
            self.recover_lost_device(&why);
        }
        self.render_if_needed();
        let Some(gfx) = &mut self.gfx else { return };
        let input = gfx.egui_state.take_egui_input(&gfx.window);
        let ctx = gfx.egui_ctx.clone();
        let mut me = self.gfx.take().expect("gfx");
        let output = ctx.run_ui(input, |ui| self.panel(ui));
        me.egui_state.handle_platform_output(&me.window, output.platform_output.clone());
        let frame = match me.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            _ => {
                me.surface.configure(&me.gpu.device, &me.config);
                self.gfx = Some(me);
                return;
            }
        };
        let view = frame.texture.create_view(&Default::default());
        let format = me.config.format;
        self.paint(&mut me, &ctx, output, &view, format);
        me.gpu.queue.present(frame);
        self.frames += 1;
        if self.args.lose_device_after == Some(self.frames) {
            me.gpu.device.destroy();
            me.window.request_redraw();
        }
        if let Some(path) = self.args.screenshot.clone() {
            // Orbits once any refinement of the view is drawn (so that a move after one is seen).
            let refining = self.next_refinement().is_some();
            if self.args.orbit != 0.0 && self.frames < self.args.frames && self.renderer.is_some() && !refining {
                self.controls.orbit(self.args.orbit.to_radians(), 0.0);
            }
            if self.frames >= self.args.frames && self.renderer.is_some() {
                self.report_moves();
                self.report_refinements();
                if let Err(e) = self.screenshot(&mut me, &path) {
                    self.error = Some(e);
                }
                self.gfx = Some(me);
                return;
            }
            me.window.request_redraw();
        }
        self.gfx = Some(me);
    }

    fn paint(
        &self,
        me: &mut Gfx,
        ctx: &egui::Context,
        output: egui::FullOutput,
        target: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) {
        let d = &me.gpu.device;
        let q = &me.gpu.queue;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("view frame") });
        let ppp = ctx.pixels_per_point();
        let (w, h) = (me.config.width as f32, me.config.height as f32);
        if let Some(r) = &self.renderer {
            let (buffer, stride) = r.image_buffer();
            let x0 = self.panel_width() * ppp;
            // Fit the image into the area right of the panel, keeping its aspect.
            let (iw, ih) = (self.image_size.0 as f32, self.image_size.1 as f32);
            let k = ((w - x0) / iw).min(h / ih).max(1e-3);
            let view = [x0, 0.0, iw * k, ih * k];
            let u = DisplayUniform {
                size: [self.image_size.0, self.image_size.1],
                stride,
                srgb_target: u32::from(format.is_srgb()),
                view,
                exposure: 2f32.powf(self.controls.exposure as f32),
                split: if self.split >= 0.0 { view[0] + self.split * view[2] } else { -1.0 },
                has_reference: u32::from(self.reference.is_some()),
                difference: u32::from(self.difference),
            };
            me.display.draw(d, q, &mut enc, target, buffer, self.reference.as_ref(), &u);
        }
        let mut textures = output.textures_delta;
        let jobs = ctx.tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [me.config.width, me.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        for (id, deltas) in &textures.set {
            for delta in deltas {
                me.egui_renderer.update_texture(d, q, *id, delta);
            }
        }
        me.egui_renderer.update_buffers(d, q, &mut enc, &jobs, &screen);
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: if self.renderer.is_some() {
                            wgpu::LoadOp::Load
                        } else {
                            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            me.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        for id in &textures.free {
            me.egui_renderer.free_texture(id);
        }
        // Applied: epaint asks for the deltas to be cleared before they are dropped.
        textures.clear();
        q.submit([enc.finish()]);
    }

    /// Draws the frame once more into an offscreen texture and writes it as a PNG.
    /// Prints what the camera moves since the last build cost (--orbit).
    fn report_moves(&self) {
        if self.args.orbit == 0.0 {
            return;
        }
        let (Some(at), now) = (self.builds_at_build, airlight_gpu::stats::builds()) else { return };
        let median = |v: &[f64]| if v.is_empty() { f64::NAN } else { crate::median(v.to_vec()) };
        let (moved, steady) = (median(&self.move_ms), median(&self.steady_ms));
        // What the refinements between the moves built is theirs (report_refinements).
        let during = self.refined.iter().fold(now.since(&at), |left, (_, _, b)| left.since(b));
        println!(
            "camera moves: {} without a rebuild; built during them: {} pipelines, {} tables, {} shadow faces; \
             move to frame {moved:.1} ms, steady frame {steady:.1} ms (median, wall clock), ratio {:.2}",
            self.moves,
            during.pipelines,
            during.tables,
            during.shadow_faces,
            moved / steady
        );
    }

    /// Prints the presets a still view refined to and what each built.
    fn report_refinements(&self) {
        for (from, q, b) in &self.refined {
            println!(
                "refined while still: {from} -> {q}; built {} pipelines, {} tables, {} shadow faces",
                b.pipelines, b.tables, b.shadow_faces
            );
        }
    }

    fn screenshot(&mut self, me: &mut Gfx, path: &std::path::Path) -> Result<(), Failure> {
        let d = &me.gpu.device;
        let (w, h) = (me.config.width, me.config.height);
        let texture = airlight_gpu::passes::render_target(d, "screenshot", (w, h), me.config.format);
        let ctx = me.egui_ctx.clone();
        let input = me.egui_state.take_egui_input(&me.window);
        let output = ctx.run_ui(input, |ui| self.panel(ui));
        let format = me.config.format;
        self.paint(me, &ctx, output, &texture.create_view(&Default::default()), format);
        let (bytes, row) = airlight_gpu::passes::read_texture(me.gpu, &texture);
        let row = row as u32;
        let bgra = matches!(me.config.format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
        let mut img = image::RgbImage::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let p = &bytes[(y * row + x * 4) as usize..][..4];
                let rgb = if bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] };
                img.put_pixel(x, y, image::Rgb(rgb));
            }
        }
        airlight_core::image::atomic_write(path, |tmp| {
            img.save_with_format(tmp, image::ImageFormat::Png).map_err(std::io::Error::other)
        })
        .map_err(|e| Failure::Other(format!("{}: {e}", path.display())))?;
        eprintln!("wrote {} ({w}x{h}) after {} frames", path.display(), self.frames);
        Ok(())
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
        if self.rendered.as_ref() == Some(&self.controls) && self.next_refinement().is_some() {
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
