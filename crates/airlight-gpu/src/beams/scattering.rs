//! The frame of one method at one group of settings, over a scene's [`SceneResources`]: the
//! camera pass (its uniform carries the surface knobs), the scattering uniform, dobashi2002's
//! lattice of smooth terms and per-slab rule, the method's own pass (`methods/`, one module per
//! method behind `methods::Scattering`), the image buffer and the frame's timestamps.
//!
//! What the settings change is split in two (issue 11, "state by update frequency"): the knobs
//! that live in uniforms — the planes or steps, ε, the lit-interval knobs but the lattice
//! spacing, `edge_rays`, `show_sub_planes` — are rewritten in place ([`Passes::set_knobs`]); the
//! rest (the kernel's source and constants, the passes that exist, the buffers sized by them)
//! make new [`Passes`], which the renderer keeps so that coming back builds nothing.
//!
//! Uses: `beams`, `beams::camera_pass`, `beams::methods`, `beams::methods::dobashi2002::quality`,
//! `beams::resources`, `passes`, `stats`, `view`; used by: `beams`, `beams::fragment`.

use super::camera_pass::{shader_library, CameraPass, CameraUniform};
use super::methods::{self, Scattering};
use super::resources::SceneResources;
use super::{Kernel, Settings};
use crate::view::ViewFields;
use crate::Gpu;
use airlight_core::image::HdrImage;
use airlight_core::tables::q_table::{U_STRETCH, V_FLOOR};
use wgpu::util::DeviceExt;

/// `beams.wgsl`: the frame's bindings and the pieces every scattering kernel shares, compiled
/// after the shader library and before the method's own WGSL.
pub(crate) const KERNEL_LIBRARY: &str = include_str!("beams.wgsl");

/// The scattering kernels' uniform (`beams.wgsl`'s `Params`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    /// The camera's position (m) and the rays' frame (right and up scaled to the image plane).
    pub(crate) cam_position: [f32; 4],
    pub(crate) cam_forward: [f32; 4],
    pub(crate) cam_right: [f32; 4],
    pub(crate) cam_up: [f32; 4],
    /// What rays that leave the scene see (W/(m² sr)) without a sky.
    pub(crate) background: [f32; 4],
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Sampling planes, or raymarch's steps.
    pub(crate) n_planes: u32,
    /// dobashi2002: most sub-planes a slab; raymarch: jitter (0/1); the 2000-style baselines: the
    /// lattice, the interleaving pattern and the 8-bit flag, packed.
    pub(crate) cap: u32,
    /// The planes' view-depth range (m).
    pub(crate) z_near: f32,
    pub(crate) z_far: f32,
    /// dobashi2002: ε; dobashi2000 in 8 bits: the radiance mapped to 255.
    pub(crate) epsilon: f32,
    pub(crate) n_lights: u32,
    /// The scattering table's domain and size (`q_table.rs`).
    pub(crate) u_max: f32,
    pub(crate) v_max: f32,
    pub(crate) nu: u32,
    pub(crate) nv: u32,
    pub(crate) stretch: f32,
    pub(crate) v_floor: f32,
    /// Where unbounded rays end (m).
    pub(crate) t_far: f32,
    pub(crate) per_slab: u32,
    pub(crate) lattice_m: u32,
    pub(crate) lattice_n: u32,
    pub(crate) show_sub_planes: u32,
    /// 1 where a sky image stands behind the scene (binding 15).
    pub(crate) sky_background: u32,
    pub(crate) edge_rays: u32,
    pub(crate) _pad_edge: [u32; 3],
}

impl CameraUniform {
    pub(crate) fn set_view(&mut self, f: &ViewFields) {
        (self.view_proj, self.position, self.forward, self.right, self.up) =
            (f.view_proj, f.position, f.forward, f.right, f.up);
    }
}

impl Params {
    pub(crate) fn set_view(&mut self, f: &ViewFields) {
        (self.cam_position, self.cam_forward, self.cam_right, self.cam_up) = (f.position, f.forward, f.right, f.up);
        (self.z_near, self.z_far, self.t_far) = (f.z_near, f.z_far, f.t_far);
    }
}

/// The bindings dobashi2002's lattice pass reads and writes (12: f_l at the lattice vertices).
pub(super) const LATTICE_BINDINGS: [u32; 5] = [0, 1, 2, 5, 12];
/// The bindings the per-slab rule reads and writes (11: m_k per slab).
pub(super) const SLAB_RULE_BINDINGS: [u32; 9] = [0, 1, 2, 5, 7, 8, 11, 15, 16];

/// The per-plane buffers (m_k per slab, the planes pipeline's largest m_k) are sized for at
/// least this many planes, so that the planes knob moves within it without new buffers.
const PLANE_CAPACITY: u32 = 1024;

/// The sampling planes (or raymarch's steps) of a kernel at settings `s`.
fn n_planes(kernel: Kernel, s: &Settings) -> u32 {
    match kernel {
        Kernel::Dobashi2002 | Kernel::Dobashi2002Planes => s.planes.max(1),
        Kernel::Raymarch { steps, .. } => steps.max(1),
        Kernel::Dobashi2000 { planes, .. } | Kernel::Interleaved { planes, .. } => planes.max(1),
        Kernel::Trivial => 1,
    }
}

/// `Params::epsilon`: dobashi2000's 8-bit frame buffer maps this radiance to 255 (the display
/// white); the others read ε.
fn epsilon(kernel: Kernel, s: &Settings, res: &SceneResources) -> f32 {
    match kernel {
        Kernel::Dobashi2000 { .. } => 2f32.powf(-res.exposure as f32),
        _ => s.epsilon,
    }
}

/// The settings and kernel with the knobs that live in uniforms cleared: two pairs equal here
/// differ only in what [`Passes::set_knobs`] rewrites.
fn without_uniform_knobs(s: &Settings, kernel: Kernel) -> (Settings, Kernel) {
    use crate::beams::methods::dobashi2002::quality::Boundaries;
    let intervals = s.intervals.map(|i| crate::beams::methods::dobashi2002::quality::IntervalSettings {
        samples_per_texel: 0.0,
        edge_samples: 0.0,
        outside_samples: 0.0,
        cap: 0,
        epsilon: 0.0,
        tolerance: 0.0,
        depth_tolerance: 0.0,
        boundary_samples: 0.0,
        // The lattice spacing decides which passes exist, the visibility which shader, the
        // boundaries whether the clip is compiled in.
        boundaries: match i.boundaries {
            Boundaries::Clipped => Boundaries::Clipped,
            Boundaries::Lookups | Boundaries::Rays => Boundaries::Lookups,
        },
        coarse: i.coarse.max(1),
        visibility: i.visibility,
    });
    let s = Settings { planes: 0, epsilon: 0.0, edge_rays: false, show_sub_planes: false, intervals, ..*s };
    let kernel = match kernel {
        Kernel::Raymarch { jitter, equiangular, .. } => Kernel::Raymarch { steps: 0, jitter, equiangular },
        Kernel::Dobashi2000 { lattice, eight_bit, .. } => Kernel::Dobashi2000 { planes: 0, lattice, eight_bit },
        Kernel::Interleaved { k, lattice, .. } => Kernel::Interleaved { planes: 0, k, lattice },
        other => other,
    };
    (s, kernel)
}

/// One method's passes at one group of settings.
pub(crate) struct Passes {
    /// What they were built for, with the uniform knobs as last set.
    settings: Settings,
    kernel: Kernel,
    size: (u32, u32),
    plane_capacity: u32,
    camera: CameraPass,
    /// The method's pass (`methods/`).
    scatter: Box<dyn Scattering>,
    /// The image, as the last frame left it (rows padded to `padded_row` bytes).
    out: wgpu::Buffer,
    padded_row: u64,
    timing: Option<crate::passes::Timer>,
    /// dobashi2002's lattice pass (pipeline, bindings, workgroups per plane), run first.
    lattice_pass: Option<(wgpu::ComputePipeline, wgpu::BindGroup, u32)>,
    /// dobashi2002's per-slab rule, run before the scattering pass.
    slab_rule: Option<(wgpu::ComputePipeline, wgpu::BindGroup)>,
    params: Params,
    params_buffer: wgpu::Buffer,
    /// The lit-interval knobs, where that path runs.
    interval_params: Option<wgpu::Buffer>,
    // Kept alive for the bind groups.
    _keep: Vec<wgpu::Buffer>,
}

impl Passes {
    /// The kernel the passes draw.
    pub(crate) fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The passes of `kernel` at settings `s` for images of `size` pixels, the view set from
    /// `view`; `sky`: what rays that leave the scene see, per pixel, if not the background.
    pub(crate) fn new(
        gpu: &Gpu,
        res: &SceneResources,
        s: &Settings,
        kernel: Kernel,
        size: (u32, u32),
        sky: Option<&wgpu::Buffer>,
        view: &ViewFields,
    ) -> Passes {
        let d = &gpu.device;
        let (w, h) = size;
        let mut camera = CameraPass::new(gpu, res, s, size);
        camera.uniform.set_view(view);
        camera.write(gpu);
        let plane_capacity = n_planes(kernel, s).max(PLANE_CAPACITY);
        // The fused scattering pass.
        let mut params = Params {
            cam_position: [0.0; 4],
            cam_forward: [0.0; 4],
            cam_right: [0.0; 4],
            cam_up: [0.0; 4],
            background: res.background,
            width: w,
            height: h,
            n_planes: n_planes(kernel, s),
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
            epsilon: epsilon(kernel, s, res),
            n_lights: res.n_lights,
            u_max: res.domain.u_max as f32,
            v_max: res.domain.v_max as f32,
            nu: res.domain.nu as u32,
            nv: res.domain.nv as u32,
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
        params.set_view(view);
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
        let (kernel_label, kernel_source) = methods::source(kernel, s);
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some(kernel_label),
            source: wgpu::ShaderSource::Wgsl(
                format!("{}\n{}\n{kernel_source}", shader_library(), KERNEL_LIBRARY).into(),
            ),
        });
        let shared = [
            wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: res.medium.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: res.lights.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: res.faces.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: res.maps.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 5, resource: res.table.buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::TextureView(&res.shadows.view) },
            wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&camera.surface) },
            wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::TextureView(&camera.hit) },
            wgpu::BindGroupEntry { binding: 15, resource: sky.unwrap_or(&res.no_sky).as_entire_binding() },
            wgpu::BindGroupEntry { binding: 16, resource: res.air.as_entire_binding() },
        ];
        // dobashi2002's kernels also bind the per-slab m_k (written by `slab_rule`).
        let is_2002 = matches!(kernel, Kernel::Dobashi2002 | Kernel::Dobashi2002Planes);
        let slab_m = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("m_k per slab"),
            size: 4 * plane_capacity as u64,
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
                contents: bytemuck::bytes_of(&i.params(res.occluders.count)),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            })
        });
        let mut shared = shared.to_vec();
        if is_2002 {
            shared.push(wgpu::BindGroupEntry { binding: 11, resource: slab_m.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 12, resource: lattice_fl.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 17, resource: res.occluders.nodes.as_entire_binding() });
            shared.push(wgpu::BindGroupEntry { binding: 18, resource: res.occluders.primitives.as_entire_binding() });
            if let Some(p) = &res.shadows.pyramid {
                // (the lit-interval path's, with visibility from the maps)
                shared.push(wgpu::BindGroupEntry { binding: 21, resource: p.buffer.as_entire_binding() });
            }
        }
        // What the method's pass may bind: the shared entries, the image, the lit-interval knobs.
        let mut offered = shared;
        offered.push(wgpu::BindGroupEntry { binding: 9, resource: out.as_entire_binding() });
        if let Some(b) = &interval_params {
            offered.push(wgpu::BindGroupEntry { binding: 19, resource: b.as_entire_binding() });
        }
        let ctx = methods::Ctx {
            gpu,
            module: &module,
            offered,
            settings: s,
            kernel,
            size,
            plane_capacity,
            params: &params_buffer,
            out: &out,
        };
        // dobashi2002's passes before the scattering, from the same module and bindings.
        let before = |label: &str, entry: &str, used: &[u32]| {
            let p = ctx.compute(label, entry, &[]);
            let bg = ctx.bind(label, &p.get_bind_group_layout(0), &ctx.entries(used, &[]));
            (p, bg)
        };
        let lattice_pass = lattice_on.then(|| {
            let (p, bg) = before("dobashi2002 lattice", "lattice_pass", &LATTICE_BINDINGS);
            (p, bg, (lattice_vertices as u32).div_ceil(64))
        });
        let slab_rule =
            (is_2002 && s.per_slab).then(|| before("per-slab sub-plane rule", "slab_rule", &SLAB_RULE_BINDINGS));
        let scatter = methods::build(&ctx);
        drop(ctx);
        let timing = crate::passes::Timer::new(gpu, "dobashi2002 timestamps");
        Passes {
            settings: *s,
            kernel,
            size,
            plane_capacity,
            camera,
            scatter,
            out,
            padded_row,
            timing,
            lattice_pass,
            slab_rule,
            params,
            params_buffer,
            interval_params,
            _keep: vec![slab_m, lattice_fl],
        }
    }

    /// Whether settings `s` for `kernel` differ from these passes' only in knobs that live in
    /// uniforms (and, for the planes, within the buffers' capacity), so that
    /// [`Passes::set_knobs`] takes them.
    pub(crate) fn takes(&self, s: &Settings, kernel: Kernel) -> bool {
        let n = n_planes(kernel, s);
        without_uniform_knobs(s, kernel) == without_uniform_knobs(&self.settings, self.kernel)
            && n <= self.plane_capacity
            // The lattice of smooth terms holds a row per plane.
            && (self.lattice_pass.is_none() || n == self.params.n_planes)
    }

    /// Rewrites the uniform knobs (see [`Passes::takes`], which must hold).
    pub(crate) fn set_knobs(&mut self, gpu: &Gpu, res: &SceneResources, s: &Settings, kernel: Kernel) {
        debug_assert!(self.takes(s, kernel));
        self.params.n_planes = n_planes(kernel, s);
        self.params.epsilon = epsilon(kernel, s, res);
        self.params.edge_rays = u32::from(s.edge_rays);
        self.params.show_sub_planes = u32::from(s.show_sub_planes);
        gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
        if let (Some(b), Some(i)) = (&self.interval_params, s.intervals) {
            gpu.queue.write_buffer(b, 0, bytemuck::bytes_of(&i.params(res.occluders.count)));
        }
        (self.settings, self.kernel) = (*s, kernel);
    }

    /// Rewrites the scattering uniform's table domain (after the table was built again).
    pub(crate) fn set_table(&mut self, gpu: &Gpu, domain: &airlight_core::tables::q_table::QDomain) {
        (self.params.u_max, self.params.v_max) = (domain.u_max as f32, domain.v_max as f32);
        (self.params.nu, self.params.nv) = (domain.nu as u32, domain.nv as u32);
        gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
    }

    /// Rewrites the camera pass's and the scattering pass's view uniforms.
    pub(crate) fn set_view(&mut self, gpu: &Gpu, view: &ViewFields) {
        self.camera.uniform.set_view(view);
        self.params.set_view(view);
        self.camera.write(gpu);
        gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
    }

    /// Draws a frame: the camera pass, then the scattering. Returns the GPU time of both (ms,
    /// from timestamp queries) where the adapter has them.
    pub(crate) fn frame(&self, gpu: &Gpu, res: &SceneResources) -> Option<f64> {
        let d = &gpu.device;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dobashi2002 frame") });
        self.camera.encode(&mut enc, res, self.timing.as_ref().map(|t| &t.set));
        if let Some(planes) = self.scatter.planes() {
            self.encode_before_scattering(&mut enc);
            let stamp = self.timing.as_ref().map(|t| &t.set);
            enc = planes.record(gpu, enc, (self.params.n_planes, self.params.cap), stamp, (&self.out, self.padded_row));
        } else {
            self.encode_scattering(&mut enc, true);
        }
        if let Some(t) = &self.timing {
            t.resolve(&mut enc);
        }
        gpu.queue.submit([enc.finish()]);
        Some(self.timing.as_ref()?.ms(gpu))
    }

    /// dobashi2002's passes before the scattering: the lattice of smooth terms and the per-slab
    /// rule, where the settings ask for them.
    fn encode_before_scattering(&self, enc: &mut wgpu::CommandEncoder) {
        if let Some((p, bg, groups)) = &self.lattice_pass {
            let mut pass =
                enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("lattice"), timestamp_writes: None });
            pass.set_pipeline(p);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(*groups, self.params.n_planes, 1);
        }
        if let Some((p, bg)) = &self.slab_rule {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("per-slab rule"),
                timestamp_writes: None,
            });
            pass.set_pipeline(p);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(self.params.n_planes.div_ceil(64), 1, 1);
        }
    }

    /// Records the scattering passes of the compute kernels (everything but the planes
    /// pipeline, whose draws hang on a read-back: false there, nothing recorded), after the
    /// camera pass or whatever wrote the camera targets. `timed`: with the frame's closing
    /// timestamp.
    pub(crate) fn encode_scattering(&self, enc: &mut wgpu::CommandEncoder, timed: bool) -> bool {
        self.encode_before_scattering(enc);
        let stamp = self.timing.as_ref().filter(|_| timed).map(|t| wgpu::ComputePassTimestampWrites {
            query_set: &t.set,
            beginning_of_pass_write_index: None,
            end_of_pass_write_index: Some(1),
        });
        self.scatter.encode(enc, stamp)
    }

    /// The camera pass's two targets (surface radiance, hit distance), for a pass that writes
    /// them in its place; None unless they take storage writes (traced camera rays).
    pub(crate) fn camera_targets(&self) -> Option<(&wgpu::TextureView, &wgpu::TextureView)> {
        self.camera.takes_storage_writes().then_some((&self.camera.surface, &self.camera.hit))
    }

    /// The fraction of the pixels the last frame computed by lit intervals (read back).
    pub(crate) fn computed_fraction(&self, gpu: &Gpu) -> f64 {
        self.scatter.computed(gpu).map_or(1.0, |n| n as f64 / (self.size.0 as f64 * self.size.1 as f64))
    }

    /// The image buffer (`vec4<f32>` per pixel) and the bytes from one row to the next.
    pub(crate) fn image_buffer(&self) -> (&wgpu::Buffer, u64) {
        (&self.out, self.padded_row)
    }

    /// The last frame's image, read back.
    pub(crate) fn image(&self, gpu: &Gpu) -> HdrImage {
        crate::passes::read_image(gpu, &self.out, self.size.0, self.size.1, self.padded_row)
    }
}
