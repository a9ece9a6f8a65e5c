//! embed-host: `cargo run -p embed-host` (a window; the camera circles the pillar) or
//! `cargo run -p embed-host -- --headless out.exr [--size WxH] [--no-sky]` (one frame to
//! `out.exr` and `out.png`). See the library's documentation for what it shows.

use airlight_core::image::ToneMap;
use airlight_gpu::beams::quality::Quality;
use airlight_gpu::embed::{Embedded, Options};
use airlight_gpu::{wgpu, Gpu};
use embed_host::{beams_scene, demo_boxes, demo_camera, sky_scene, Host, COLOR_FORMAT};
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::window::{Window, WindowId};

/// The exposure of the PNG and the window (stops).
const EXPOSURE: f64 = 1.5;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.iter().position(|a| a == "--headless") {
        Some(i) => headless(&args, i),
        None => windowed(),
    };
    if let Err(e) = result {
        eprintln!("embed-host: {e}");
        std::process::exit(1);
    }
}

fn headless(args: &[String], i: usize) -> Result<(), String> {
    let out = args.get(i + 1).ok_or("--headless needs an output path (out.exr)")?;
    let (mut w, mut h) = (640, 400);
    if let Some(k) = args.iter().position(|a| a == "--size") {
        let s = args.get(k + 1).ok_or("--size needs WxH")?;
        let (a, b) = s.split_once('x').ok_or("--size needs WxH")?;
        (w, h) = (a.parse().map_err(|_| "bad --size")?, b.parse().map_err(|_| "bad --size")?);
    }
    let sky = !args.iter().any(|a| a == "--no-sky");
    let img = embed_host::render_headless(w, h, 0.35, sky, Quality::Interactive)?;
    let exr = std::path::PathBuf::from(out);
    img.write_pair(&exr, &exr.with_extension("png"), EXPOSURE, ToneMap::Aces).map_err(|e| e.to_string())?;
    println!("wrote {} and {}", exr.display(), exr.with_extension("png").display());
    Ok(())
}

/// The host's own tone mapping of its linear colour into the window (exposure, Narkowicz's
/// ACES fit; the sRGB surface encodes).
const BLIT_WGSL: &str = r#"
@group(0) @binding(0) var color: texture_2d<f32>;
@vertex
fn vs(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    let xy = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u)) * 2.0 - 1.0;
    return vec4<f32>(xy, 0.0, 1.0);
}
@fragment
fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let v = max(textureLoad(color, vec2<i32>(p.xy), 0).rgb * EXPOSURE, vec3<f32>(0.0));
    return vec4<f32>(clamp(v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14), vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
"#;

struct Window1 {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    blit: wgpu::RenderPipeline,
    start: std::time::Instant,
    /// The host's targets and airlight's sky and beams, for the window's size.
    layers: Option<(Host, Embedded, Embedded)>,
}

#[derive(Default)]
struct App {
    state: Option<Window1>,
    error: Option<String>,
}

fn windowed() -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| format!("cannot open a window: {e}"))?;
    let mut app = App::default();
    event_loop.run_app(&mut app).map_err(|e| e.to_string())?;
    app.error.map_or(Ok(()), Err)
}

impl App {
    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let attrs = Window::default_attributes()
            .with_title("embed-host: airlight over a host's frame")
            .with_inner_size(winit::dpi::PhysicalSize::new(800, 500));
        let window = Arc::new(event_loop.create_window(attrs).map_err(|e| e.to_string())?);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance.create_surface(window.clone()).map_err(|e| e.to_string())?;
        let (adapter, device, queue) = embed_host::host_device_of(&instance, Some(&surface))?;
        let size = window.inner_size();
        let config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or("the window's surface is not supported by the adapter")?;
        surface.configure(&device, &config);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit"),
            source: wgpu::ShaderSource::Wgsl(
                BLIT_WGSL.replace("EXPOSURE", &format!("{:.4}", 2f64.powf(EXPOSURE))).into(),
            ),
        });
        let blit = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blit"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(config.format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        window.request_redraw();
        let gpu = Gpu::from_host(&adapter, &device, &queue);
        self.state =
            Some(Window1 { window, surface, config, gpu, blit, start: std::time::Instant::now(), layers: None });
        Ok(())
    }
}

impl Window1 {
    /// One frame: the host's boxes, airlight's sky and beams, the host's tone mapping. The host's
    /// targets and airlight's renderers are built for the window's size and kept while the
    /// camera circles (each move rewrites uniforms).
    fn draw(&mut self) -> Result<(), String> {
        let (w, h) = (self.config.width, self.config.height);
        let camera = demo_camera(w, h, self.start.elapsed().as_secs_f64() * 0.2);
        if self.layers.as_ref().is_none_or(|(host, ..)| (host.color.width(), host.color.height()) != (w, h)) {
            let boxes = demo_boxes();
            let options = Options::new(COLOR_FORMAT);
            let sky = Embedded::new(&self.gpu, &sky_scene(&camera), &camera, &options).map_err(|e| e.to_string())?;
            let beams = Embedded::new(&self.gpu, &beams_scene(&boxes, &camera), &camera, &options)
                .map_err(|e| e.to_string())?;
            self.layers = Some((Host::new(&self.gpu.device, &boxes, w, h), sky, beams));
        }
        let (host, sky, beams) = self.layers.as_mut().expect("built above");
        sky.set_camera(&camera).map_err(|e| e.to_string())?;
        beams.set_camera(&camera).map_err(|e| e.to_string())?;
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            _ => {
                self.surface.configure(&self.gpu.device, &self.config);
                return Ok(());
            }
        };
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let mut enc = device.create_command_encoder(&Default::default());
        host.draw(queue, &mut enc, &camera);
        sky.encode(&mut enc, &host.images()).map_err(|e| e.to_string())?;
        beams.encode(&mut enc, &host.images()).map_err(|e| e.to_string())?;
        let target = frame.texture.create_view(&Default::default());
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.blit.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&host.color_view),
            }],
        });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("blit"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.blit);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        queue.submit([enc.finish()]);
        self.window.pre_present_notify();
        queue.present(frame);
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_none() {
            if let Err(e) = self.open(event_loop) {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(state) = &mut self.state else { return };
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                state.config.width = size.width.max(1);
                state.config.height = size.height.max(1);
                state.surface.configure(&state.gpu.device, &state.config);
                state.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = state.draw() {
                    self.error = Some(e);
                    event_loop.exit();
                }
                state.window.request_redraw();
            }
            _ => {}
        }
    }
}
