//! # embed-host: a program of its own that adds airlight's beams and sky
//!
//! The example of `airlight_gpu::embed`. The host owns its device, draws its own geometry (flat
//! coloured boxes: a floor and a pillar, each face emitting a fixed radiance) with its own
//! pipeline into its own colour (`Rgba32Float`, linear) and depth (`Depth32Float`) targets, and
//! then lets airlight add, in the same command encoder:
//!
//! 1. the sky of the Earth's atmosphere behind its geometry (an [`Embedded`] of [`sky_scene`]),
//! 2. the beams of one spot light in a box of haze, with the pillar's shadow in the haze (an
//!    [`Embedded`] of [`beams_scene`], which holds the host's boxes as its occluders).
//!
//! The host's boxes are handed to airlight as scene objects of albedo 0 and the host's colour as
//! their emission, so that `airlight render` of [`beams_scene`] is the same picture as the host's
//! frame without the sky: the test (`tests/headless.rs`) compares the two.
//!
//! `cargo run -p embed-host` opens a window (the camera circles the pillar; every move rewrites
//! uniforms only); `cargo run -p embed-host -- --headless out.exr` renders one frame to
//! `out.exr` and `out.png`.

use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use airlight_gpu::embed::{EmbedError, Embedded, HostCamera, HostDepth, HostImage};
use airlight_gpu::{wgpu, Gpu};
use glam::DVec3;

/// The format of the host's colour target (linear radiance).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// The format of the host's depth target.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A box the host draws: corners (m) and the radiance each face emits (W sr⁻¹ m⁻²).
#[derive(Debug, Clone, Copy)]
pub struct HostBox {
    pub min: [f32; 3],
    pub max: [f32; 3],
    pub color: [f32; 3],
}

/// The host's geometry: a floor and a pillar under the spot.
pub fn demo_boxes() -> Vec<HostBox> {
    vec![
        HostBox { min: [-30.0, -0.1, -30.0], max: [30.0, 0.0, 30.0], color: [0.020, 0.020, 0.022] },
        HostBox { min: [-0.4, 0.0, -0.4], max: [0.4, 2.4, 0.4], color: [0.060, 0.015, 0.010] },
        HostBox { min: [-3.5, 0.0, -3.0], max: [-2.5, 1.0, -2.0], color: [0.010, 0.030, 0.060] },
    ]
}

/// The radiance the host clears to, where it draws nothing (W sr⁻¹ m⁻²).
pub const CLEAR: [f32; 3] = [0.004, 0.005, 0.008];

/// The camera: `width` x `height` pixels, looking at the pillar from `angle` (radians) around it.
pub fn demo_camera(width: u32, height: u32, angle: f64) -> HostCamera {
    let (s, c) = angle.sin_cos();
    HostCamera {
        camera: Camera {
            position: DVec3::new(8.5 * s, 1.6, 8.5 * c),
            look_at: DVec3::new(0.0, 2.2, 0.0),
            up: DVec3::Y,
            fov_y_deg: 55.0,
            width,
            height,
        },
        near: 0.05,
        far: 500.0,
        depth: HostDepth::Standard,
    }
}

fn camera_toml(cam: &HostCamera) -> String {
    let c = &cam.camera;
    let v = |v: DVec3| format!("[{}, {}, {}]", v.x, v.y, v.z);
    format!(
        "[camera]\nposition = {}\nlook_at = {}\nup = {}\nfov_y_deg = {}\nwidth = {}\nheight = {}\n",
        v(c.position),
        v(c.look_at),
        v(c.up),
        c.fov_y_deg,
        c.width,
        c.height
    )
}

/// The beams' scene as TOML: one spot light over the pillar in a box of haze, and the host's
/// boxes as objects of albedo 0 emitting the host's colours (so that airlight's own render of it
/// is the host's frame), the background the host's clear colour.
pub fn beams_toml(boxes: &[HostBox], cam: &HostCamera) -> String {
    let v = |a: [f32; 3]| format!("[{}, {}, {}]", a[0], a[1], a[2]);
    let mut s = camera_toml(cam);
    s += &format!("\n[background]\nradiance = {}\n", v(CLEAR));
    s += "\n[medium]\nsigma_t = [0.06, 0.06, 0.06]\nalbedo = [0.9, 0.9, 0.9]\n\
          phase = { model = \"henyey-greenstein\", g = 0.3 }\n\
          bounds = { min = [-8.0, 0.0, -8.0], max = [8.0, 6.0, 8.0] }\n";
    s += "\n[[lights]]\ntype = \"spot\"\nposition = [2.6, 4.8, 1.2]\ndirection = [-0.66, -0.70, -0.28]\n\
          intensity = [220.0, 210.0, 190.0]\ncone_deg = 24.0\nedge_deg = 3.0\n";
    for b in boxes {
        s += &format!(
            "\n[[objects]]\nshape = \"box\"\nmin = {}\nmax = {}\nalbedo = [0.0, 0.0, 0.0]\nemission = {}\n",
            v(b.min),
            v(b.max),
            v(b.color)
        );
    }
    s
}

/// [`beams_toml`], parsed and validated.
pub fn beams_scene(boxes: &[HostBox], cam: &HostCamera) -> Scene {
    parse("embed-host beams", &beams_toml(boxes, cam))
}

/// The sky's scene: the Earth's atmosphere with the sun 14° up, seen from the host's camera
/// (1.6 m above the ground).
pub fn sky_scene(cam: &HostCamera) -> Scene {
    let s =
        camera_toml(cam) + "\n[atmosphere]\npreset = \"earth\"\n\n[sun]\nelevation_deg = 14.0\nazimuth_deg = 35.0\n";
    parse("embed-host sky", &s)
}

fn parse(name: &str, text: &str) -> Scene {
    airlight_core::scene::parse(std::path::Path::new(name), text).unwrap_or_else(|e| panic!("{e}"))
}

/// A device for the host: the first adapter, with airlight's least limits and the optional
/// features it uses where the adapter has them (what a host asks for to embed airlight).
pub fn host_device(surface: Option<&wgpu::Surface>) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    host_device_of(&instance, surface)
}

/// [`host_device`] on `instance` (the one a window's surface was made from).
pub fn host_device_of(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface>,
) -> Result<(wgpu::Adapter, wgpu::Device, wgpu::Queue), String> {
    pollster::block_on(async {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions { compatible_surface: surface, ..Default::default() })
            .await
            .map_err(|e| format!("no GPU adapter: {e}"))?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("embed-host device"),
                required_features: adapter.features() & Gpu::wanted_features(),
                required_limits: Gpu::required_limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("the adapter refused a device: {e}"))?;
        Ok((adapter, device, queue))
    })
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    color: [f32; 3],
}

/// The host's own drawing: its pipeline, its boxes and its two targets.
pub struct Host {
    device: wgpu::Device,
    pipeline: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    n_vertices: u32,
    uniform: wgpu::Buffer,
    bind: wgpu::BindGroup,
    pub color: wgpu::Texture,
    pub depth: wgpu::Texture,
    pub color_view: wgpu::TextureView,
    pub depth_view: wgpu::TextureView,
    /// The depth convention the host draws in (its depth test and clear value).
    pub depth_convention: HostDepth,
}

const HOST_WGSL: &str = r#"
@group(0) @binding(0) var<uniform> clip_from_world: mat4x4<f32>;
struct V {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) color: vec3<f32>,
}
@vertex
fn vs(@location(0) p: vec3<f32>, @location(1) c: vec3<f32>) -> V {
    return V(clip_from_world * vec4<f32>(p, 1.0), c);
}
@fragment
fn fs(v: V) -> @location(0) vec4<f32> {
    return vec4<f32>(v.color, 1.0);
}
"#;

impl Host {
    /// The host's pipeline and targets of `width` x `height` for `boxes`, in wgpu's standard
    /// 0..1 depth.
    pub fn new(device: &wgpu::Device, boxes: &[HostBox], width: u32, height: u32) -> Host {
        Host::with_depth(device, boxes, width, height, HostDepth::Standard)
    }

    /// The same, drawing in the depth convention `depth` (a reversed-Z host).
    pub fn with_depth(
        device: &wgpu::Device,
        boxes: &[HostBox],
        width: u32,
        height: u32,
        convention: HostDepth,
    ) -> Host {
        use wgpu::util::DeviceExt;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("host.wgsl"),
            source: wgpu::ShaderSource::Wgsl(HOST_WGSL.into()),
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("host boxes"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(convention.compare()),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let vertex_data: Vec<Vertex> = boxes.iter().flat_map(box_triangles).collect();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("host vertices"),
            contents: bytemuck::cast_slice(&vertex_data),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("host camera"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("host camera"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
        });
        let target = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        // Both targets are read by airlight (TEXTURE_BINDING); the colour is written back.
        let color = target(
            "host colour",
            COLOR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = target(
            "host depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let (color_view, depth_view) = (color.create_view(&Default::default()), depth.create_view(&Default::default()));
        Host {
            device: device.clone(),
            pipeline,
            vertices,
            n_vertices: vertex_data.len() as u32,
            uniform,
            bind,
            color,
            depth,
            color_view,
            depth_view,
            depth_convention: convention,
        }
    }

    /// Records the host's own pass: clear, then the boxes seen by `camera`.
    pub fn draw(&self, queue: &wgpu::Queue, enc: &mut wgpu::CommandEncoder, camera: &HostCamera) {
        assert_eq!(camera.depth, self.depth_convention, "the camera's depth convention is the host's");
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&camera.clip_from_world().to_cols_array()));
        let c = CLEAR.map(|v| v as f64);
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host boxes"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r: c[0], g: c[1], b: c[2], a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.depth_convention.clear_value()),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.n_vertices, 0..1);
    }

    /// The host's images, for airlight.
    pub fn images(&self) -> HostImage<'_> {
        HostImage { color: &self.color_view, depth: &self.depth_view }
    }

    /// A whole frame: the host's pass, then each of `layers` over it (the sky first, then the
    /// beams), submitted and waited for.
    pub fn frame(&self, queue: &wgpu::Queue, camera: &HostCamera, layers: &[&Embedded]) -> Result<(), EmbedError> {
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("host frame") });
        self.draw(queue, &mut enc, camera);
        for layer in layers {
            layer.encode(&mut enc, &self.images())?;
        }
        queue.submit([enc.finish()]);
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
        Ok(())
    }

    /// The colour target, read back (linear radiance).
    pub fn read_color(&self, gpu: &Gpu) -> HdrImage {
        let (bytes, padded_row) = airlight_gpu::passes::read_texture(gpu, &self.color);
        let (w, h) = (self.color.width() as usize, self.color.height() as usize);
        let mut img = HdrImage::new(w, h);
        for y in 0..h {
            let row: &[f32] = bytemuck::cast_slice(&bytes[y * padded_row as usize..][..w * 16]);
            for x in 0..w {
                let p = &row[x * 4..x * 4 + 3];
                img.set(x, y, DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
            }
        }
        img
    }
}

/// A box's twelve triangles, each vertex with the box's colour.
fn box_triangles(b: &HostBox) -> Vec<Vertex> {
    let corner = |i: usize| {
        [
            if i & 1 == 0 { b.min[0] } else { b.max[0] },
            if i & 2 == 0 { b.min[1] } else { b.max[1] },
            if i & 4 == 0 { b.min[2] } else { b.max[2] },
        ]
    };
    // The six faces as corner indices (bits: x, y, z), each split into two triangles.
    const FACES: [[usize; 4]; 6] = [[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]];
    FACES
        .iter()
        .flat_map(|f| [f[0], f[1], f[2], f[0], f[2], f[3]])
        .map(|i| Vertex { position: corner(i), color: b.color })
        .collect()
}

/// One headless frame of `width` x `height` at `angle`: the host's boxes, then airlight's sky
/// (when `sky`) and beams at `quality`; the colour target read back.
pub fn render_headless(
    width: u32,
    height: u32,
    angle: f64,
    sky: bool,
    quality: airlight_gpu::beams::quality::Quality,
) -> Result<HdrImage, String> {
    let (adapter, device, queue) = host_device(None)?;
    let gpu = Gpu::from_host(&adapter, &device, &queue);
    let boxes = demo_boxes();
    let camera = demo_camera(width, height, angle);
    let host = Host::new(&device, &boxes, width, height);
    let options = airlight_gpu::embed::Options { quality, ..airlight_gpu::embed::Options::new(COLOR_FORMAT) };
    let beams = Embedded::new(&gpu, &beams_scene(&boxes, &camera), &camera, &options).map_err(|e| e.to_string())?;
    let sky_layer = if sky {
        Some(Embedded::new(&gpu, &sky_scene(&camera), &camera, &options).map_err(|e| e.to_string())?)
    } else {
        None
    };
    let mut layers: Vec<&Embedded> = sky_layer.iter().collect();
    layers.push(&beams);
    host.frame(&queue, &camera, &layers).map_err(|e| e.to_string())?;
    Ok(host.read_color(&gpu))
}
