//! Light beams on the GPU: the frame shared by the per-pixel methods (shadow maps, the camera
//! pass that shades surfaces like the reference, the scattering table), and the scattering pass
//! each method brings as a compute kernel:
//!
//! - [`Kernel::Dobashi2002`] (`dobashi2002/fused.wgsl`): the light-beam method of Dobashi,
//!   Yamamoto and Nishita (2002), the `fused` pipeline (one compute pass over the sampling planes
//!   of each pixel);
//! - [`Kernel::Raymarch`] (`raymarch/raymarch.wgsl`): the modern peer, per-pixel ray marching
//!   with N steps through the shadow maps, optionally jittered per pixel.
//!
//! dobashi2002:
//! Algorithm (method.md §2): view-aligned sampling planes at depths `z_k` cut each view ray,
//! clipped to the medium and to the scene's depth (from the camera pass), into slabs. Each slab's
//! integral is split into the smooth *scattering* part `f_l`, read from the cumulative q table
//! (point and spot lights) or the closed form (directional lights), and the sharp *illumination*
//! part `f_h`, the light's emission (cone, light map) times its visibility (the shadow maps),
//! averaged over `m_k` sub-planes chosen by the paper's rule `I_k / m_k <= ε` (here per pixel,
//! with ε relative to the pixel's unshadowed estimate). Surfaces come from a raster pass shaded
//! like the reference.
//!
//! With [`Settings::intervals`] (the `interactive` and `high` presets, `quality.rs`),
//! dobashi2002 runs its lit-interval path instead (`dobashi2002/intervals.wgsl`, ours): exact
//! shadowed runs from the primitives' shadow volumes through the BVH, each lit run integrated
//! by the cumulative table with one lookup per boundary, sub-pieces only where the light map,
//! a soft edge or an outside path varies; no shadow map is read in the medium.
//! [`Kernel::Trivial`] runs the frame alone, the benchmarks' yardstick.

use crate::gpu_scene::GpuScene;
use crate::occluders::Occluders;
use crate::q_table::{phase_model, GpuQTable};
use crate::readback::read_buffer;
use crate::shadow_maps::ShadowMaps;
use crate::view::ViewInputs;
use crate::Gpu;
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::method::Method;
use airlight_core::scene::Scene;
use airlight_core::tables::q_table::{QDomain, QMedium, U_STRETCH, V_FLOOR};
use airlight_core::Rgb;
use glam::{DVec3, Mat4};
use wgpu::util::DeviceExt;

/// The scattering pass of a method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel {
    /// Sampling planes, the q table and adaptive sub-planes (uses `planes`, `epsilon`, `cap`):
    /// the `fused` pipeline, one compute pass.
    Dobashi2002,
    /// The same mathematics as the paper's hardware pipeline, `planes`: one additively blended
    /// full-screen draw per plane and sub-plane (needs float32 blending).
    Dobashi2002Planes,
    /// Ray marching with `steps` steps over each ray's extent in the medium, sampled at the
    /// steps' middles or, with `jitter`, at a per-pixel offset; equal in length, or with
    /// `equiangular` equal in the angle seen from each point or spot light (Kulla and Fajardo
    /// 2012; `steps` per such light).
    Raymarch { steps: u32, jitter: bool, equiangular: bool },
    /// The previous method (Dobashi et al. 2000): `planes` uniform planes, the smooth part on an
    /// M x N `lattice` (`[0, 0]`: per fragment), optionally accumulated in 8 bits.
    Dobashi2000 { planes: u32, lattice: [u32; 2], eight_bit: bool },
    /// Interleaved sampling (Keller and Heidrich 2001): the same planes with offsets interleaved
    /// over a `k` x `k` pixel pattern, removed by a `k` x `k` filter.
    Interleaved { planes: u32, k: u32, lattice: [u32; 2] },
    /// No scattering: the same camera pass, bindings and dispatch, writing each pixel's
    /// attenuated surface radiance (`trivial.wgsl`). The yardstick the benchmarks divide by.
    Trivial,
}

impl Kernel {
    /// The method the kernel draws (None for the trivial yardstick).
    pub fn method(&self) -> Option<Method> {
        Some(match self {
            Kernel::Dobashi2002 => Method::Dobashi2002,
            Kernel::Dobashi2002Planes => Method::Dobashi2002Planes,
            Kernel::Raymarch { .. } => Method::Raymarch,
            Kernel::Dobashi2000 { .. } => Method::Dobashi2000,
            Kernel::Interleaved { .. } => Method::Interleaved,
            Kernel::Trivial => return None,
        })
    }

    /// The method's name, or "trivial".
    pub fn name(&self) -> &'static str {
        self.method().map_or("trivial", Method::name)
    }

    /// The kernel of a GPU method, at the settings of the paper's comparison (dobashi2000: 40
    /// planes, 60 x 90 lattice; interleaved: 160 planes, 10 x 15 lattice, 4 x 4 pattern), raymarch
    /// with `steps` unjittered steps. None for the CPU reference.
    pub fn of(method: Method, steps: u32) -> Option<Kernel> {
        Some(match method {
            Method::Dobashi2002 => Kernel::Dobashi2002,
            Method::Dobashi2002Planes => Kernel::Dobashi2002Planes,
            Method::Dobashi2000 => Kernel::Dobashi2000 { planes: 40, lattice: [60, 90], eight_bit: false },
            Method::Interleaved => Kernel::Interleaved { planes: 160, k: 4, lattice: [10, 15] },
            Method::Raymarch => Kernel::Raymarch { steps, jitter: false, equiangular: false },
            Method::Reference => return None,
        })
    }

    /// Whether `gpu` can run the kernel (the planes pipeline blends float32 targets).
    pub fn check(&self, gpu: &Gpu) -> Result<(), String> {
        if *self == Kernel::Dobashi2002Planes && !gpu.features.contains(wgpu::Features::FLOAT32_BLENDABLE) {
            return Err(format!(
                "{} cannot blend float32 targets, which the planes pipeline needs; use dobashi2002 (fused)",
                gpu.adapter_name()
            ));
        }
        Ok(())
    }
}

/// The knobs of the methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Sampling planes across the medium's depth range.
    pub planes: u32,
    /// Sub-plane threshold: a sub-plane carries at most this fraction of the pixel's
    /// unshadowed in-scattering.
    pub epsilon: f32,
    /// Most sub-planes in one slab.
    pub cap: u32,
    /// The paper's form of the sub-plane rule: one `m_k` per slab for the whole image, from
    /// rays shot on a 16 x 16 grid through the table (`ε` relative to the brightest grid ray).
    /// Off: ours, `m_k` per pixel (`ε` relative to the pixel).
    pub per_slab: bool,
    /// dobashi2002: the M x N lattice (the paper's mesh: columns, rows) on which the smooth
    /// terms f_l of every plane are evaluated once per frame and interpolated; `[0, 0]`
    /// (default): every fragment evaluates its own.
    pub lattice: [u32; 2],
    /// dobashi2002, a diagnostic: each pixel holds, instead of radiance, the sub-planes it
    /// used (R: Σ m_k over slabs, lights and pieces; G: the number of those terms; B: how many
    /// hit the cap).
    pub show_sub_planes: bool,
    /// Texels along a side of each shadow face.
    pub shadow_resolution: u32,
    /// Surfaces: exact shadow rays through a BVH, as the CPU reference (default), or the
    /// shadow maps the medium uses (`surface_bias`, `normal_offset`).
    pub traced_surface_shadows: bool,
    /// The camera pass: each pixel's ray traced through the same BVH to the nearest surface, as
    /// the CPU reference finds it (default), or the scene's triangles rasterised (the paper's
    /// way; pixels within the rasteriser's sub-pixel step of an edge may see the other face).
    pub traced_camera_rays: bool,
    /// dobashi2002, the medium: where the filtered shadow-map test is neither 0 nor 1 (the
    /// point lies within a texel of a shadow edge) the sample asks an exact shadow ray through
    /// the BVH instead (ours; default on). The maps stay the paper's test everywhere else.
    pub edge_rays: bool,
    /// dobashi2002: the lit-interval path (ours, `quality.rs`) with these knobs, in place of the
    /// paper's sub-planes over shadow maps (None, the default: `planes`, `epsilon`, `cap`,
    /// `per_slab`, `lattice`, `edge_rays` and `show_sub_planes` apply).
    pub intervals: Option<crate::quality::IntervalSettings>,
    /// dobashi2002 with `intervals`, a diagnostic: compile the kernel with its `COUNTERS`
    /// constant on, so that each pixel holds its work instead of radiance (R: illumination
    /// samples, G: table lookups, B: hierarchy records read, nodes visited plus primitives
    /// clipped).
    pub counters: bool,
    /// Surfaces (shadow maps): the shadow test accepts a stored distance this many texel footprints short of
    /// the point's own (against self-shadowing).
    pub surface_bias: f32,
    /// Surfaces (shadow maps): shadow lookups start this many texel footprints off the surface along its
    /// normal. Larger values leak light past shadow edges at grazing light; the default was
    /// chosen on the bundled scenes (docs/results.md).
    pub normal_offset: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            planes: 32,
            epsilon: 0.001,
            cap: 256,
            per_slab: false,
            lattice: [0, 0],
            show_sub_planes: false,
            shadow_resolution: 1024,
            traced_surface_shadows: true,
            traced_camera_rays: true,
            edge_rays: true,
            intervals: None,
            counters: false,
            surface_bias: 1.0,
            normal_offset: 0.25,
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MediumParams {
    pub(crate) sigma_t: [f32; 4],
    pub(crate) sigma_s: [f32; 4],
    pub(crate) bounds_min: [f32; 4],
    pub(crate) bounds_max: [f32; 4],
    pub(crate) model: u32,
    pub(crate) g: f32,
    pub(crate) _pad: [f32; 2],
}

/// The air for aerial perspective (see `beams.wgsl`'s `Air`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct AirParams {
    pub(crate) sigma_t: [f32; 4],
    pub(crate) rayleigh: [f32; 4],
    pub(crate) mie: [f32; 4],
    pub(crate) sun_dir: [f32; 4],
    pub(crate) sun_e: [f32; 4],
    pub(crate) ms: [f32; 4],
}

/// The air at the camera of an atmosphere scene with `aerial_perspective`, else all zero (off).
fn air_params(scene: &Scene) -> AirParams {
    let zero = AirParams {
        sigma_t: [0.0; 4],
        rayleigh: [0.0; 4],
        mie: [0.0; 4],
        sun_dir: [0.0; 4],
        sun_e: [0.0; 4],
        ms: [0.0; 4],
    };
    let (Some(atm), Some(sun)) = (&scene.atmosphere, &scene.sun) else { return zero };
    if !atm.aerial_perspective {
        return zero;
    }
    let x = scene.camera.position;
    let h = atm.altitude(x);
    let rayleigh = atm.rayleigh.scattering * atm.rayleigh_density(h);
    let mie = atm.mie.scattering * atm.mie_density(h);
    let ms = if atm.multiple_scattering {
        let table = airlight_core::atmosphere::multiple::MultipleScattering::build(atm);
        (rayleigh + mie) * table.psi(h, (x - atm.center()).normalize().dot(sun.direction)) * sun.irradiance
    } else {
        Rgb::ZERO
    };
    let c = |v: Rgb, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    AirParams {
        sigma_t: c(atm.extinction(h), 1.0),
        rayleigh: c(rayleigh, atm.mie.phase.g()),
        mie: c(mie, phase_model(&atm.mie.phase) as f64),
        sun_dir: c(sun.direction, 0.0),
        sun_e: c(sun.irradiance * atm.transmittance_to_sun(x, sun.direction), 0.0),
        ms: c(ms, 0.0),
    }
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct CameraUniform {
    pub(crate) view_proj: [[f32; 4]; 4],
    pub(crate) position: [f32; 4],
    pub(crate) n_lights: u32,
    pub(crate) surface_bias: f32,
    pub(crate) normal_offset: f32,
    pub(crate) ray_offset: f32,
    pub(crate) forward: [f32; 4],
    pub(crate) right: [f32; 4],
    pub(crate) up: [f32; 4],
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) _pad: [u32; 2],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    pub(crate) cam_position: [f32; 4],
    pub(crate) cam_forward: [f32; 4],
    pub(crate) cam_right: [f32; 4],
    pub(crate) cam_up: [f32; 4],
    pub(crate) background: [f32; 4],
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) n_planes: u32,
    pub(crate) cap: u32,
    pub(crate) z_near: f32,
    pub(crate) z_far: f32,
    pub(crate) epsilon: f32,
    pub(crate) n_lights: u32,
    pub(crate) u_max: f32,
    pub(crate) v_max: f32,
    pub(crate) nu: u32,
    pub(crate) nv: u32,
    pub(crate) stretch: f32,
    pub(crate) v_floor: f32,
    pub(crate) t_far: f32,
    pub(crate) per_slab: u32,
    pub(crate) lattice_m: u32,
    pub(crate) lattice_n: u32,
    pub(crate) show_sub_planes: u32,
    pub(crate) sky_background: u32,
    pub(crate) edge_rays: u32,
    pub(crate) _pad_edge: [u32; 3],
}

/// What a camera sets in the uniforms (view.rs): the camera pass's projection and the rays'
/// frame (right and up scaled to the image plane at unit distance), the planes' depth range
/// and the end of unbounded rays (m).
struct ViewFields {
    view_proj: [[f32; 4]; 4],
    position: [f32; 4],
    forward: [f32; 4],
    right: [f32; 4],
    up: [f32; 4],
    z_near: f32,
    z_far: f32,
    t_far: f32,
}

fn view_fields(cam: &Camera, v: &ViewInputs) -> ViewFields {
    let (z_near, z_far, t_far) = crate::view::depth_range(cam, v);
    let frame = cam.frame();
    let aspect = cam.width as f64 / cam.height as f64;
    let tan = cam.tan_half_fov();
    let diagonal = v.diagonal();
    let near = 1e-4 * diagonal.max(1e-3);
    let proj = Mat4::perspective_rh(
        cam.fov_y_deg.to_radians() as f32,
        aspect as f32,
        near as f32,
        (t_far * 2.0 + diagonal) as f32,
    );
    let view = Mat4::look_at_rh(cam.position.as_vec3(), cam.look_at.as_vec3(), cam.up.as_vec3());
    ViewFields {
        view_proj: (proj * view).to_cols_array_2d(),
        position: v4(cam.position),
        forward: v4(frame.forward),
        right: v4(frame.right * (tan * aspect)),
        up: v4(frame.up * tan),
        z_near: z_near as f32,
        z_far: z_far as f32,
        t_far: t_far as f32,
    }
}

impl CameraUniform {
    fn set_view(&mut self, f: &ViewFields) {
        (self.view_proj, self.position, self.forward, self.right, self.up) =
            (f.view_proj, f.position, f.forward, f.right, f.up);
    }
}

impl Params {
    fn set_view(&mut self, f: &ViewFields) {
        (self.cam_position, self.cam_forward, self.cam_right, self.cam_up) = (f.position, f.forward, f.right, f.up);
        (self.z_near, self.z_far, self.t_far) = (f.z_near, f.z_far, f.t_far);
    }
}

fn v4(v: DVec3) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, 0.0]
}

/// What a render produced.
pub struct Output {
    pub image: HdrImage,
    /// The view-depth range the planes span (m).
    pub z_range: (f64, f64),
}

/// The scattering pass of a frame.
/// The bindings the lit-interval kernel reads (its layout is derived from them).
const INTERVAL_BINDINGS: [u32; 13] = [0, 1, 2, 4, 5, 7, 8, 9, 15, 16, 17, 18, 19];

enum Scatter {
    /// A compute kernel writing the image buffer, and for the 2000-style baselines a second
    /// one (the interleaving filter) that adds their in-scattered light from a side buffer.
    Compute {
        pipeline: wgpu::ComputePipeline,
        bind: wgpu::BindGroup,
        resolve: Option<(wgpu::ComputePipeline, wgpu::BindGroup, wgpu::Buffer)>,
    },
    /// Blended full-screen draws into a float target, copied to the image buffer, after a
    /// pre-pass whose per-slab draw counts are read back to issue only the draws needed.
    Planes {
        pipeline: wgpu::RenderPipeline,
        bind: wgpu::BindGroup,
        target: wgpu::Texture,
        prepass: wgpu::ComputePipeline,
        prepass_bind: wgpu::BindGroup,
        /// Largest m_k per slab (atomic, cleared each frame; read back).
        slab_draws: wgpu::Buffer,
        _budgets: wgpu::Buffer,
    },
    /// The lit-interval path on an adaptive subset of the pixels (`adaptive.rs`).
    Adaptive(crate::adaptive::AdaptivePasses),
}

/// A prepared render: tables, shadow maps, pipelines and targets for one scene and settings;
/// [`Renderer::frame`] draws a frame (the camera pass and the scattering pass) and can be
/// called again to time it.
pub struct Renderer {
    gpu: Gpu,
    width: u32,
    height: u32,
    n_planes: u32,
    /// Most sub-planes per slab (the planes pipeline's draw index stride).
    cap: u32,
    z_range: (f64, f64),
    vertices: wgpu::Buffer,
    n_vertices: u32,
    surf_pipeline: wgpu::RenderPipeline,
    surf_bind: wgpu::BindGroup,
    /// The traced camera pass (`Settings::traced_camera_rays`), in place of the rasterised one.
    trace_pass: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    surface_view: wgpu::TextureView,
    hit_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    scatter: Scatter,
    /// The image, as the last frame left it (rows padded to `padded_row` bytes).
    out: wgpu::Buffer,
    padded_row: u64,
    timing: Option<crate::passes::Timer>,
    /// dobashi2002's lattice pass (pipeline, bindings, workgroups per plane), run first.
    lattice_pass: Option<(wgpu::ComputePipeline, wgpu::BindGroup, u32)>,
    /// dobashi2002's per-slab rule, run before the scattering pass.
    slab_rule: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    /// Per view: what a camera needs of the scene, the reach the table was built for (m), the
    /// camera, and the two uniforms it sets (view.rs).
    view_inputs: ViewInputs,
    table_reach: f64,
    table_v: f64,
    camera: Camera,
    cam_uniform: CameraUniform,
    params: Params,
    cam_buffer: wgpu::Buffer,
    params_buffer: wgpu::Buffer,
    // Kept alive for the bind groups.
    _keep: Vec<wgpu::Buffer>,
    _shadows: ShadowMaps,
    _table: GpuQTable,
}

/// Renders `scene` with a method: prepares it and draws one frame (under the sky, first
/// drawn by the fused sky, when the scene has an atmosphere).
pub fn render(gpu: &Gpu, scene: &Scene, s: &Settings, kernel: Kernel) -> Output {
    let (sky, r) = Renderer::under_sky(gpu, scene, s, kernel);
    if let Some(sky) = &sky {
        sky.frame();
    }
    r.frame();
    Output { image: r.image(), z_range: r.z_range }
}

impl Renderer {
    /// Builds the q table and the shadow maps, and prepares the passes.
    pub fn new(gpu: &Gpu, scene: &Scene, s: &Settings, kernel: Kernel) -> Renderer {
        Self::with_sky(gpu, scene, s, kernel, None)
    }

    /// The renderer of a scene, and for a scene under an atmosphere (sun shafts) the fused sky
    /// whose image it shows behind the scene: draw the sky's frame before this one's.
    pub fn under_sky(
        gpu: &Gpu,
        scene: &Scene,
        s: &Settings,
        kernel: Kernel,
    ) -> (Option<crate::sky::SkyRenderer>, Renderer) {
        let sky = scene.atmosphere.is_some().then(|| {
            crate::sky::SkyRenderer::new(gpu, scene, &Default::default(), crate::sky::SkyPipeline::Fused)
                .expect("a validated scene with an atmosphere has a sun")
        });
        let r = Self::with_sky(gpu, scene, s, kernel, sky.as_ref().map(|k| k.image_buffer()));
        (sky, r)
    }

    /// As [`Renderer::new`], with what rays that leave the scene see given per pixel (a sky
    /// image of the same size, `vec4<f32>` per pixel, row-major) instead of the background.
    pub fn with_sky(gpu: &Gpu, scene: &Scene, s: &Settings, kernel: Kernel, sky: Option<&wgpu::Buffer>) -> Renderer {
        let d = &gpu.device;
        let cam = &scene.camera;
        let (w, h) = (cam.width, cam.height);
        let gs = GpuScene::new(scene);
        let view_inputs = ViewInputs::of(scene, (gs.extent_min, gs.extent_max));
        let view = view_fields(cam, &view_inputs);
        let (z_near, z_far) = (view.z_near as f64, view.z_far as f64);

        // Buffers shared by the passes.
        let vertex_bytes: &[u8] = if gs.vertices.is_empty() { &[0u8; 80] } else { bytemuck::cast_slice(&gs.vertices) };
        let vertices = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene vertices"),
            contents: vertex_bytes,
            usage: wgpu::BufferUsages::VERTEX,
        });
        let dummy_light = [0u8; 144];
        let light_bytes: &[u8] = if gs.lights.is_empty() { &dummy_light } else { bytemuck::cast_slice(&gs.lights) };
        let lights = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("lights"),
            contents: light_bytes,
            usage: wgpu::BufferUsages::STORAGE,
        });
        let maps = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("light map texels"),
            contents: bytemuck::cast_slice(&gs.map_texels),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let shadows = ShadowMaps::render(gpu, &gs, &vertices, s.shadow_resolution);
        let dummy_face = [0u8; 112];
        let face_bytes: &[u8] =
            if shadows.faces.is_empty() { &dummy_face } else { bytemuck::cast_slice(&shadows.faces) };
        let faces = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shadow faces"),
            contents: face_bytes,
            usage: wgpu::BufferUsages::STORAGE,
        });
        let m = &scene.medium;
        let (bmin, bmax, bounded) = match &m.bounds {
            Some(b) => (b.min, b.max, 1.0),
            None => (DVec3::ZERO, DVec3::ZERO, 0.0),
        };
        let mut bounds_min = v4(bmin);
        bounds_min[3] = bounded;
        let medium_params = MediumParams {
            sigma_t: v4(m.sigma_t),
            sigma_s: v4(m.sigma_s()),
            bounds_min,
            bounds_max: v4(bmax),
            model: phase_model(&m.phase),
            g: m.phase.g() as f32,
            _pad: [0.0; 2],
        };
        let medium = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("medium"),
            contents: bytemuck::bytes_of(&medium_params),
            usage: wgpu::BufferUsages::UNIFORM,
        });

        // The camera pass: surface radiance and hit distance.
        let occluders = Occluders::new(d, scene, gs.diagonal());
        let mut cam_uniform = CameraUniform {
            n_lights: gs.lights.len() as u32,
            surface_bias: s.surface_bias,
            normal_offset: s.normal_offset,
            ray_offset: if s.traced_surface_shadows { occluders.ray_offset } else { 0.0 },
            width: w,
            height: h,
            ..bytemuck::Zeroable::zeroed()
        };
        cam_uniform.set_view(&view);
        let cam_buffer = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("camera"),
            contents: bytemuck::bytes_of(&cam_uniform),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let traced = s.traced_camera_rays;
        let target = |label, format| {
            let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
            if traced && format != wgpu::TextureFormat::Depth32Float {
                usage |= wgpu::TextureUsages::STORAGE_BINDING;
            }
            d.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let surface = target("surface radiance", wgpu::TextureFormat::Rgba32Float);
        let hit = target("hit distance", wgpu::TextureFormat::R32Float);
        let depth = target("camera depth", wgpu::TextureFormat::Depth32Float);
        let (surface_view, hit_view, depth_view) = (
            surface.create_view(&Default::default()),
            hit.create_view(&Default::default()),
            depth.create_view(&Default::default()),
        );
        let lib = format!("{}\n{}", include_str!("physics.wgsl"), include_str!("lookups.wgsl"));
        let surf_module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("surfaces.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                format!("{lib}\n{}\n{}", include_str!("occluders.wgsl"), include_str!("surfaces.wgsl")).into(),
            ),
        });
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x3, 4 => Float32x3, 5 => Float32x4, 6 => Uint32];
        let attributes = [
            wgpu::VertexAttribute { offset: 0, ..attrs[0] },
            wgpu::VertexAttribute { offset: 12, ..attrs[1] },
            wgpu::VertexAttribute { offset: 16, ..attrs[2] },
            wgpu::VertexAttribute { offset: 32, ..attrs[3] },
            wgpu::VertexAttribute { offset: 48, ..attrs[4] },
            wgpu::VertexAttribute { offset: 64, ..attrs[5] },
            wgpu::VertexAttribute { offset: 28, ..attrs[6] },
        ];
        let surf_pipeline = crate::stats::render_pipeline(
            d,
            &wgpu::RenderPipelineDescriptor {
                label: Some("camera pass"),
                layout: None,
                vertex: wgpu::VertexState {
                    module: &surf_module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<crate::gpu_scene::Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
                depth_stencil: Some(crate::shadow_maps::nearest_first()),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &surf_module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[
                        Some(wgpu::ColorTargetState {
                            format: wgpu::TextureFormat::Rgba32Float,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        }),
                        Some(wgpu::ColorTargetState {
                            format: wgpu::TextureFormat::R32Float,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        }),
                    ],
                }),
                multiview_mask: None,
                cache: None,
            },
        );
        // What both camera passes bind; the traced one adds the materials and its two targets.
        let camera_entries = [
            wgpu::BindGroupEntry { binding: 0, resource: cam_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: lights.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: faces.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: maps.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&shadows.view) },
            wgpu::BindGroupEntry { binding: 5, resource: medium.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 6, resource: occluders.nodes.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 7, resource: occluders.primitives.as_entire_binding() },
        ];
        let surf_bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera pass"),
            layout: &surf_pipeline.get_bind_group_layout(0),
            entries: &camera_entries,
        });
        let trace_pass = traced.then(|| {
            let pipeline = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("camera rays"),
                    layout: None,
                    module: &surf_module,
                    entry_point: Some("trace"),
                    compilation_options: Default::default(),
                    cache: None,
                },
            );
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("camera rays"),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &[
                    camera_entries.as_slice(),
                    &[
                        wgpu::BindGroupEntry { binding: 8, resource: occluders.materials.as_entire_binding() },
                        wgpu::BindGroupEntry {
                            binding: 9,
                            resource: wgpu::BindingResource::TextureView(&surface_view),
                        },
                        wgpu::BindGroupEntry { binding: 10, resource: wgpu::BindingResource::TextureView(&hit_view) },
                    ],
                ]
                .concat(),
            });
            (pipeline, bind)
        });
        // The scattering table.
        // Sized for the scene, so that cameras inside it reuse it (view.rs).
        let reach = crate::view::table_reach(cam, &view_inputs);
        let u_max = 1.5 * (reach + gs.diagonal());
        let table_v = crate::view::table_v_max(cam, &view_inputs);
        let domain = QDomain::recommended(u_max, table_v);
        let table =
            GpuQTable::build(gpu, domain, &QMedium { sigma_t: m.sigma_t, sigma_s: m.sigma_s(), phase: m.phase });

        // The fused scattering pass.
        let mut params = Params {
            cam_position: [0.0; 4],
            cam_forward: [0.0; 4],
            cam_right: [0.0; 4],
            cam_up: [0.0; 4],
            background: v4(scene.background),
            width: w,
            height: h,
            n_planes: match kernel {
                Kernel::Dobashi2002 | Kernel::Dobashi2002Planes => s.planes.max(1),
                Kernel::Raymarch { steps, .. } => steps.max(1),
                Kernel::Dobashi2000 { planes, .. } | Kernel::Interleaved { planes, .. } => planes.max(1),
                Kernel::Trivial => 1,
            },
            cap: match kernel {
                Kernel::Dobashi2002 | Kernel::Dobashi2002Planes => s.cap.max(1),
                Kernel::Raymarch { jitter, .. } => u32::from(jitter),
                Kernel::Dobashi2000 { lattice, eight_bit, .. } => {
                    lattice[0].min(255) | (lattice[1].min(255) << 8) | (1 << 16) | (u32::from(eight_bit) << 20)
                }
                Kernel::Interleaved { k, lattice, .. } => {
                    lattice[0].min(255) | (lattice[1].min(255) << 8) | (k.clamp(1, 15) << 16)
                }
                Kernel::Trivial => 1,
            },
            z_near: 0.0,
            z_far: 0.0,
            // dobashi2000's 8-bit frame buffer maps this radiance to 255 (the display white).
            epsilon: match kernel {
                Kernel::Dobashi2000 { .. } => 2f32.powf(-scene.render.exposure as f32),
                _ => s.epsilon,
            },
            n_lights: gs.lights.len() as u32,
            u_max: domain.u_max as f32,
            v_max: domain.v_max as f32,
            nu: domain.nu as u32,
            nv: domain.nv as u32,
            stretch: U_STRETCH as f32,
            v_floor: V_FLOOR as f32,
            t_far: 0.0,
            per_slab: u32::from(s.per_slab),
            lattice_m: if s.lattice.contains(&0) { 0 } else { s.lattice[0] },
            lattice_n: if s.lattice.contains(&0) { 0 } else { s.lattice[1] },
            show_sub_planes: u32::from(s.show_sub_planes),
            sky_background: u32::from(sky.is_some()),
            edge_rays: u32::from(s.edge_rays),
            _pad_edge: [0; 3],
        };
        params.set_view(&view);
        let air = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("air"),
            contents: bytemuck::bytes_of(&air_params(scene)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let no_sky = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("no sky"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let params_buffer = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fused params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let planes = matches!(kernel, Kernel::Dobashi2002Planes);
        // Rows of a texture copy must be multiples of 256 bytes.
        let padded_row = if planes { crate::passes::padded_row(w as u64 * 16) } else { w as u64 * 16 };
        let out = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("image"),
            size: padded_row * h as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let intervals = s.intervals.filter(|_| kernel == Kernel::Dobashi2002);
        let (kernel_label, kernel_source) = match kernel {
            Kernel::Dobashi2002 if intervals.is_some() => (
                "dobashi2002/intervals.wgsl",
                format!(
                    "{}\n{}\n{}\n{}",
                    include_str!("occluders.wgsl"),
                    include_str!("dobashi2002/fused.wgsl"),
                    include_str!("dobashi2002/intervals.wgsl"),
                    include_str!("dobashi2002/adaptive.wgsl")
                ),
            ),
            Kernel::Trivial => ("trivial.wgsl", include_str!("trivial.wgsl").to_string()),
            Kernel::Dobashi2002 => (
                "dobashi2002/fused.wgsl",
                format!("{}\n{}", include_str!("occluders.wgsl"), include_str!("dobashi2002/fused.wgsl")),
            ),
            Kernel::Dobashi2002Planes => (
                "dobashi2002/planes.wgsl",
                format!(
                    "{}\n{}\n{}",
                    include_str!("occluders.wgsl"),
                    include_str!("dobashi2002/fused.wgsl"),
                    include_str!("dobashi2002/planes.wgsl")
                ),
            ),
            Kernel::Raymarch { .. } => ("raymarch/raymarch.wgsl", include_str!("raymarch/raymarch.wgsl").to_string()),
            Kernel::Dobashi2000 { .. } | Kernel::Interleaved { .. } => {
                ("planes2000/planes2000.wgsl", include_str!("planes2000/planes2000.wgsl").to_string())
            }
        };
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(kernel_label),
            source: wgpu::ShaderSource::Wgsl(format!("{lib}\n{}\n{kernel_source}", include_str!("beams.wgsl")).into()),
        });
        let shared = [
            wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: medium.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: lights.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: faces.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: maps.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 5, resource: table.buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&shadows.view) },
            wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&surface_view) },
            wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::TextureView(&hit_view) },
            wgpu::BindGroupEntry { binding: 15, resource: sky.unwrap_or(&no_sky).as_entire_binding() },
            wgpu::BindGroupEntry { binding: 16, resource: air.as_entire_binding() },
        ];
        // dobashi2002's kernels also bind the per-slab m_k (written by `slab_rule`).
        let is_2002 = matches!(kernel, Kernel::Dobashi2002 | Kernel::Dobashi2002Planes);
        let slab_m = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("m_k per slab"),
            size: 4 * params.n_planes.max(1) as u64,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let lattice_on = is_2002 && params.lattice_m > 0;
        let lattice_vertices = (params.lattice_m as u64 + 1) * (params.lattice_n as u64 + 1);
        let lattice_fl = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("f_l at the lattice vertices"),
            size: if lattice_on {
                16 * lattice_vertices * params.n_planes as u64 * params.n_lights.max(1) as u64
            } else {
                16
            },
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        // The lit-interval kernel's knobs, only where it runs.
        let interval_params = intervals.map(|i| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("lit-interval knobs"),
                contents: bytemuck::bytes_of(&i.params()),
                usage: wgpu::BufferUsages::UNIFORM,
            })
        });
        let mut shared = shared.to_vec();
        if is_2002 {
            shared.push(wgpu::BindGroupEntry { binding: 11, resource: slab_m.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 12, resource: lattice_fl.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 17, resource: occluders.nodes.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 18, resource: occluders.primitives.as_entire_binding() });
        }
        let lattice_pass = lattice_on.then(|| {
            let p = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("dobashi2002 lattice"),
                    layout: None,
                    module: &module,
                    entry_point: Some("lattice_pass"),
                    compilation_options: Default::default(),
                    cache: None,
                },
            );
            let entries: Vec<wgpu::BindGroupEntry> =
                shared.iter().filter(|e| [0, 1, 2, 5, 12].contains(&e.binding)).cloned().collect();
            let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("dobashi2002 lattice"),
                layout: &p.get_bind_group_layout(0),
                entries: &entries,
            });
            (p, bg, (lattice_vertices as u32).div_ceil(64))
        });
        let slab_rule = (is_2002 && s.per_slab).then(|| {
            let p = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("per-slab sub-plane rule"),
                    layout: None,
                    module: &module,
                    entry_point: Some("slab_rule"),
                    compilation_options: Default::default(),
                    cache: None,
                },
            );
            let entries: Vec<wgpu::BindGroupEntry> =
                shared.iter().filter(|e| [0, 1, 2, 5, 7, 8, 11, 15, 16].contains(&e.binding)).cloned().collect();
            let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("per-slab sub-plane rule"),
                layout: &p.get_bind_group_layout(0),
                entries: &entries,
            });
            (p, bg)
        });
        let scatter = if planes {
            let target =
                crate::passes::render_target(d, "planes accumulation", (w, h), wgpu::TextureFormat::Rgba32Float);
            let add = wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::One,
                operation: wgpu::BlendOperation::Add,
            };
            let pipeline = crate::passes::fullscreen_pipeline(
                d,
                &module,
                "dobashi2002 planes",
                ("plane_vs", "plane_fs"),
                wgpu::TextureFormat::Rgba32Float,
                Some(wgpu::BlendState { color: add, alpha: add }),
            );
            let budgets = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("sub-plane budget per pixel"),
                size: 4 * w as u64 * h as u64,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            });
            let slab_draws = d.create_buffer(&wgpu::BufferDescriptor {
                label: Some("largest m_k per slab"),
                size: 4 * params.n_planes as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut entries = shared.clone();
            entries.push(wgpu::BindGroupEntry { binding: 13, resource: budgets.as_entire_binding() });
            entries.push(wgpu::BindGroupEntry { binding: 14, resource: slab_draws.as_entire_binding() });
            let layout = pipeline.get_bind_group_layout(0);
            // The draws do not touch slab_draws: bind the entries their layout has.
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("dobashi2002 planes"),
                layout: &layout,
                entries: &entries.iter().filter(|e| e.binding != 14).cloned().collect::<Vec<_>>(),
            });
            let prepass = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some("dobashi2002 planes pre-pass"),
                    layout: None,
                    module: &module,
                    entry_point: Some("plane_prepass"),
                    compilation_options: Default::default(),
                    cache: None,
                },
            );
            let prepass_bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("dobashi2002 planes pre-pass"),
                layout: &prepass.get_bind_group_layout(0),
                entries: &entries,
            });
            Scatter::Planes { pipeline, bind, target, prepass, prepass_bind, slab_draws, _budgets: budgets }
        } else {
            // The lit-interval kernel's counters are a pipeline-overridable constant, so the
            // timed pipeline carries no counting code.
            let constants = [("COUNTERS", if s.counters { 1.0 } else { 0.0 })];
            let coarse = intervals.map_or(1, |i| i.coarse.max(1));
            if coarse > 1 {
                let mut entries = shared.clone();
                entries.push(wgpu::BindGroupEntry { binding: 9, resource: out.as_entire_binding() });
                entries.push(wgpu::BindGroupEntry {
                    binding: 19,
                    resource: interval_params.as_ref().expect("the lit-interval knobs").as_entire_binding(),
                });
                entries.retain(|e| INTERVAL_BINDINGS.contains(&e.binding));
                Scatter::Adaptive(crate::adaptive::AdaptivePasses::new(
                    d,
                    &module,
                    &entries,
                    &constants,
                    (w, h),
                    coarse,
                ))
            } else {
                let marched = [(
                    "EQUIANGULAR",
                    if matches!(kernel, Kernel::Raymarch { equiangular: true, .. }) { 1.0 } else { 0.0 },
                )];
                let pipeline = crate::stats::compute_pipeline(
                    d,
                    &wgpu::ComputePipelineDescriptor {
                        label: Some(kernel.name()),
                        layout: None,
                        module: &module,
                        entry_point: Some(if intervals.is_some() { "render_intervals" } else { "render" }),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: match kernel {
                                _ if intervals.is_some() => &constants,
                                Kernel::Raymarch { .. } => &marched,
                                _ => &[],
                            },
                            ..Default::default()
                        },
                        cache: None,
                    },
                );
                let side = matches!(kernel, Kernel::Dobashi2000 { .. } | Kernel::Interleaved { .. }).then(|| {
                    d.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("in-scattered light"),
                        size: (w as u64) * (h as u64) * 16,
                        usage: wgpu::BufferUsages::STORAGE,
                        mapped_at_creation: false,
                    })
                });
                let mut entries = shared.clone();
                entries.push(wgpu::BindGroupEntry { binding: 9, resource: out.as_entire_binding() });
                if let Some(b) = &side {
                    entries.push(wgpu::BindGroupEntry { binding: 10, resource: b.as_entire_binding() });
                }
                if let Some(b) = &interval_params {
                    entries.push(wgpu::BindGroupEntry { binding: 19, resource: b.as_entire_binding() });
                }
                // The bindings each entry point reads (its layout is derived from them).
                let used: &[u32] = if intervals.is_some() {
                    &INTERVAL_BINDINGS
                } else if kernel == Kernel::Trivial {
                    &[0, 1, 7, 8, 9, 15, 16]
                } else {
                    &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 15, 16, 17, 18]
                };
                entries.retain(|e| used.contains(&e.binding));
                let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(kernel.name()),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &entries,
                });
                let resolve = side.map(|b| {
                    let p = crate::stats::compute_pipeline(
                        d,
                        &wgpu::ComputePipelineDescriptor {
                            label: Some("interleaving filter"),
                            layout: None,
                            module: &module,
                            entry_point: Some("resolve"),
                            compilation_options: Default::default(),
                            cache: None,
                        },
                    );
                    let bg = d.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("interleaving filter"),
                        layout: &p.get_bind_group_layout(0),
                        entries: &[
                            wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() },
                            wgpu::BindGroupEntry { binding: 9, resource: out.as_entire_binding() },
                            wgpu::BindGroupEntry { binding: 10, resource: b.as_entire_binding() },
                        ],
                    });
                    (p, bg, b)
                });
                Scatter::Compute { pipeline, bind, resolve }
            }
        };
        let timing = crate::passes::Timer::new(gpu, "dobashi2002 timestamps");
        Renderer {
            gpu: gpu.clone(),
            width: w,
            height: h,
            n_planes: params.n_planes,
            cap: params.cap,
            z_range: (z_near, z_far),
            vertices,
            n_vertices: gs.vertices.len() as u32,
            surf_pipeline,
            surf_bind,
            trace_pass,
            surface_view,
            hit_view,
            depth_view,
            scatter,
            out,
            padded_row,
            timing,
            slab_rule,
            lattice_pass,
            view_inputs,
            table_reach: reach,
            table_v,
            camera: *cam,
            cam_uniform,
            params,
            cam_buffer,
            params_buffer,
            _keep: vec![
                lights,
                maps,
                faces,
                medium,
                slab_m,
                lattice_fl,
                no_sky,
                air,
                occluders.nodes,
                occluders.primitives,
            ]
            .into_iter()
            .chain(interval_params)
            .collect(),
            _shadows: shadows,
            _table: table,
        }
    }

    /// Draws a frame: the camera pass, then the fused scattering pass. Returns the GPU time of
    /// both (ms, from timestamp queries) where the adapter has them.
    pub fn frame(&self) -> Option<f64> {
        let d = &self.gpu.device;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dobashi2002 frame") });
        self.encode_camera_pass(&mut enc);
        if let Scatter::Planes { .. } = &self.scatter {
            enc = self.encode_planes(enc);
        } else {
            self.encode_scattering(&mut enc, true);
        }
        if let Some(t) = &self.timing {
            t.resolve(&mut enc);
        }
        self.gpu.queue.submit([enc.finish()]);
        Some(self.timing.as_ref()?.ms(&self.gpu))
    }

    /// The first timestamp of a frame (the camera pass's start), where the adapter has them.
    fn first_stamp(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.timing.as_ref().map(|t| wgpu::ComputePassTimestampWrites {
            query_set: &t.set,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: None,
        })
    }

    /// The last timestamp of a frame (the scattering pass's end).
    fn last_stamp(&self) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.timing.as_ref().map(|t| wgpu::ComputePassTimestampWrites {
            query_set: &t.set,
            beginning_of_pass_write_index: None,
            end_of_pass_write_index: Some(1),
        })
    }

    /// Records the camera pass: each pixel's surface radiance and hit distance.
    fn encode_camera_pass(&self, enc: &mut wgpu::CommandEncoder) {
        if let Some((pipeline, bind)) = &self.trace_pass {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("camera rays"),
                timestamp_writes: self.first_stamp(),
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
            return;
        }
        let clear = |c: f64| wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color { r: c, g: 0.0, b: 0.0, a: 0.0 }),
            store: wgpu::StoreOp::Store,
        };
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("camera pass"),
            color_attachments: &[
                Some(wgpu::RenderPassColorAttachment {
                    view: &self.surface_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: clear(0.0),
                }),
                Some(wgpu::RenderPassColorAttachment {
                    view: &self.hit_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: clear(-1.0),
                }),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth_view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                stencil_ops: None,
            }),
            timestamp_writes: self.timing.as_ref().map(|t| wgpu::RenderPassTimestampWrites {
                query_set: &t.set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: None,
            }),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if self.n_vertices > 0 {
            pass.set_pipeline(&self.surf_pipeline);
            pass.set_bind_group(0, &self.surf_bind, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            pass.draw(0..self.n_vertices, 0..1);
        }
    }

    /// dobashi2002's passes before the scattering: the lattice of smooth terms and the per-slab
    /// rule, where the settings ask for them.
    fn encode_before_scattering(&self, enc: &mut wgpu::CommandEncoder) {
        if let Some((p, bg, groups)) = &self.lattice_pass {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lattice"), timestamp_writes: None });
            pass.set_pipeline(p);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(*groups, self.n_planes, 1);
        }
        if let Some((p, bg)) = &self.slab_rule {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("per-slab rule"),
                timestamp_writes: None,
            });
            pass.set_pipeline(p);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(self.n_planes.div_ceil(64), 1, 1);
        }
    }

    /// Records the scattering passes of the compute kernels (everything but the planes
    /// pipeline, whose draws hang on a read-back: false there, nothing recorded), after the
    /// camera pass or whatever wrote [`Renderer::camera_targets`]. `timed`: with the frame's
    /// closing timestamp.
    pub(crate) fn encode_scattering(&self, enc: &mut wgpu::CommandEncoder, timed: bool) -> bool {
        self.encode_before_scattering(enc);
        let stamp = if timed { self.last_stamp() } else { None };
        match &self.scatter {
            Scatter::Compute { pipeline, bind, resolve } => {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("scattering"),
                    timestamp_writes: stamp,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
                if let Some((p, bg, _)) = resolve {
                    pass.set_pipeline(p);
                    pass.set_bind_group(0, bg, &[]);
                    pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
                }
                true
            }
            Scatter::Adaptive(passes) => {
                passes.encode(enc, stamp);
                true
            }
            Scatter::Planes { .. } => false,
        }
    }

    /// The planes pipeline's scattering: the pre-pass, submitted with what `enc` holds, its
    /// per-slab draw counts read back, then the draws in a new encoder (returned).
    fn encode_planes(&self, mut enc: wgpu::CommandEncoder) -> wgpu::CommandEncoder {
        let Scatter::Planes { pipeline, bind, target, prepass, prepass_bind, slab_draws, .. } = &self.scatter else {
            return enc;
        };
        self.encode_before_scattering(&mut enc);
        let d = &self.gpu.device;
        // The pre-pass, then read back how many sub-planes each slab needs.
        enc.clear_buffer(slab_draws, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("planes pre-pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(prepass);
            pass.set_bind_group(0, prepass_bind, &[]);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        }
        self.gpu.queue.submit([enc.finish()]);
        let bytes = read_buffer(&self.gpu, slab_draws);
        let m_k: Vec<u32> = bytemuck::cast_slice::<u8, u32>(&bytes).to_vec();
        enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dobashi2002 planes") });
        let cap = self.cap;
        let view = target.create_view(&Default::default());
        {
            let timestamps = self.timing.as_ref().map(|t| wgpu::RenderPassTimestampWrites {
                query_set: &t.set,
                beginning_of_pass_write_index: None,
                end_of_pass_write_index: Some(1),
            });
            let mut pass = crate::passes::clear_pass(&mut enc, &view, "sampling planes", timestamps);
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            // The surface first, then the planes back to front, each sub-plane a draw;
            // only the sub-planes some pixel of the slab uses.
            let surface = self.n_planes * cap;
            pass.draw(0..3, surface..surface + 1);
            for k in (0..self.n_planes).rev() {
                for j in (0..m_k[k as usize].min(cap)).rev() {
                    pass.draw(0..3, k * cap + j..k * cap + j + 1);
                }
            }
        }
        crate::passes::copy_to_buffer(&mut enc, target, &self.out, self.padded_row);
        enc
    }

    /// Moves the camera: rewrites the camera pass's and the scattering pass's view uniforms and
    /// nothing else (no table, shadow face, buffer or pipeline is built), so the next
    /// [`Renderer::frame`] draws the new view. The image size must stay; and for an unbounded
    /// medium the camera must stay where the scene's table reaches (inside the scene's extent,
    /// or no farther from the lights than the table was built for). Otherwise an error says
    /// why, the renderer is unchanged, and a new one is needed.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        if (cam.width, cam.height) != (self.width, self.height) {
            return Err(format!(
                "the image size changed ({}x{} to {}x{}): build a new renderer",
                self.width, self.height, cam.width, cam.height
            ));
        }
        let reach = crate::view::view_reach(cam, &self.view_inputs);
        if reach > self.table_reach || crate::view::view_v_max(cam, &self.view_inputs) > self.table_v {
            return Err(format!(
                "the view reaches {reach:.3} m from a light, past the {:.3} m the table was built for: build a new renderer",
                self.table_reach
            ));
        }
        let view = view_fields(cam, &self.view_inputs);
        self.cam_uniform.set_view(&view);
        self.params.set_view(&view);
        self.gpu.queue.write_buffer(&self.cam_buffer, 0, bytemuck::bytes_of(&self.cam_uniform));
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
        self.z_range = (view.z_near as f64, view.z_far as f64);
        self.camera = *cam;
        Ok(())
    }

    /// The camera pass's two targets, surface radiance (rgba32float) and hit distance (r32float,
    /// m; negative where the ray leaves the scene), for a pass that writes them in its place
    /// (the embedding's host pass); None unless they take storage writes (traced camera rays).
    pub(crate) fn camera_targets(&self) -> Option<(&wgpu::TextureView, &wgpu::TextureView)> {
        self.trace_pass.as_ref().map(|_| (&self.surface_view, &self.hit_view))
    }

    /// The image's size (pixels).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The camera of the view the renderer draws.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The fraction of the pixels the last frame computed by lit intervals: 1 where every pixel
    /// is, less where the preset interpolates (`coarse` > 1; read back from the GPU).
    pub fn computed_fraction(&self) -> f64 {
        match &self.scatter {
            Scatter::Adaptive(p) => p.computed(&self.gpu) as f64 / (self.width as f64 * self.height as f64),
            _ => 1.0,
        }
    }

    /// The image buffer on the GPU (`vec4<f32>` per pixel, rows [`Renderer::row_stride`] pixels
    /// apart), e.g. to display it without reading it back.
    pub fn image_buffer(&self) -> &wgpu::Buffer {
        &self.out
    }

    /// Pixels from one row of [`Renderer::image_buffer`] to the next.
    pub fn row_stride(&self) -> u32 {
        (self.padded_row / 16) as u32
    }

    /// The last frame's image, read back.
    pub fn image(&self) -> HdrImage {
        crate::passes::read_image(&self.gpu, &self.out, self.width, self.height, self.padded_row)
    }
}
