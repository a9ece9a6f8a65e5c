//! The sky on the GPU: the Earth's atmosphere seen from inside it with view-aligned sampling
//! planes (Dobashi et al. 2002, method.md §3).
//!
//! Algorithm (`sky/sky.wgsl`): the cumulative column-density table of
//! `airlight_core::atmosphere::column_table` is built on the GPU (the same quadrature; tested
//! against the CPU build); each view ray is cut by `planes` view-aligned planes, exponentially
//! spaced in depth (`z_k = z_max (e^{c k/n} - 1) / (e^c - 1)`: metres apart near the camera where
//! the air is dense, kilometres at the far end); slab k scatters `S_k = E Σ_i β_i p_i R_i ḡ_i (1 -
//! dg_v) / Δτ` (ḡ_i: the sun's transmittance averaged over the slab at two Gauss-Legendre
//! nodes, where the paper takes it at the middle) and passes `dg_v` of what lies behind. Two pipelines of the same mathematics:
//! [`SkyPipeline::Planes`], one draw per plane composited with dual-source blending
//! `FB = S + dg_v · FB` (the paper's hardware form; needs `DUAL_SOURCE_BLENDING`), and
//! [`SkyPipeline::Fused`], one compute pass summing the slabs front to back (the fallback where
//! dual-source blending is missing, as in browsers). By default each slab's densities come
//! from a 3-point rule on the slab and the table serves g_l; `table_slabs` takes R and dg_v
//! from the table too, as the paper does (measured against each other in docs/results.md).
//!
//! From above the atmosphere the layers are those between `spheres` concentric *sampling
//! spheres* (the paper's view of the Earth from space), spaced by altitude, dense near the
//! ground; the same slab and the same compositing serve both.
//!
//! Multiple scattering (beyond the paper, off unless the scene's `multiple_scattering` is set)
//! adds `σ_s Ψ_ms` per slab from Hillaire (2020)'s table, the same one the CPU reference uses.
//!
//! Limits: the switch from planes to spheres happens at the top of the
//! atmosphere (both are within 1 % of the reference there, so a rising camera sees at most that
//! step); no objects or sun shafts.

use crate::readback::read_buffer;
use crate::Gpu;
use airlight_core::atmosphere::{Atmosphere, Sun};
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use airlight_core::Rgb;
use glam::DVec3;
use wgpu::util::DeviceExt;

pub mod fragment;

/// The knobs of the sky.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkySettings {
    /// Sampling planes (the paper's sky used 100).
    pub planes: u32,
    /// Texels of the column-density table, (x_μ, x_r).
    pub table: [u32; 2],
    /// Growth `c` of the planes' exponential spacing.
    pub spacing: f32,
    /// The paper's form: each slab's density R and attenuation dg_v from the table (here as
    /// differences of the cumulative columns). Off (default, ours): R from a 3-point
    /// Gauss-Legendre rule on the slab, the table serving g_l; differences of long columns
    /// lose their precision on short slabs (rays grazing the ground).
    pub table_slabs: bool,
    /// Sampling spheres, used when the camera is above the atmosphere.
    pub spheres: u32,
    /// Planes or spheres; `Auto` (default): planes inside the atmosphere, spheres above it.
    pub layers: Layers,
    /// Growth `c` of the spheres' altitudes, `h_k = (top - bottom) (e^{c k/n} - 1) / (e^c - 1)`.
    pub sphere_spacing: f32,
    /// The fused pipeline inside the atmosphere: integrate the slabs for a table of view
    /// directions, `[azimuths, rows per half]`, and have each pixel read it
    /// (`sky/view_table.wgsl`); `None`: every pixel integrates its own planes (the check), and
    /// from space its own spheres (no nodes, [`SkySettings::space_cell`]).
    pub view_table: Option<[u32; 2]>,
    /// How many slabs each direction of the table of view directions integrates (default
    /// [`ViewSlabs::ByLength`]).
    pub view_slabs: ViewSlabs,
    /// From space (sampling spheres, the fused pipeline, `view_table` set): the spheres are
    /// integrated at every `space_cell`-th pixel in each direction and a pixel is interpolated
    /// between its cell's four where they agree, else integrated itself (`sky/storage.wgsl`,
    /// "From space"); default 4. 0 or 1, or `view_table` `None`: every pixel integrates its
    /// spheres (the check).
    pub space_cell: u32,
}

/// The slabs of each direction of the table of view directions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViewSlabs {
    /// Every direction `planes` slabs (session 9's table).
    Full,
    /// As many as the ray's length through the air asks: `planes` on the longest ray the
    /// camera sees, `planes sqrt(L / L_h)` on a shorter one (at least half of them on rays to
    /// the sky, at least 8 on rays to the ground; `view_slabs` in `sky/view_table.wgsl`).
    #[default]
    ByLength,
}

impl Default for SkySettings {
    fn default() -> Self {
        SkySettings {
            planes: 100,
            table: [256, 64],
            spacing: 10.0,
            table_slabs: false,
            spheres: 64,
            sphere_spacing: 6.0,
            layers: Layers::Auto,
            view_table: Some(VIEW_TABLE),
            view_slabs: ViewSlabs::ByLength,
            space_cell: SPACE_CELL,
        }
    }
}

/// The default table of view directions: azimuths over [0, π] from the sun's vertical plane,
/// and rows on each side of the horizon.
pub const VIEW_TABLE: [u32; 2] = [32, 256];

/// The default cell of the nodes from space, in pixels a side.
pub const SPACE_CELL: u32 = 4;

/// What cuts the view rays into slabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layers {
    Auto,
    Planes,
    Spheres,
}

/// Which pipeline draws the planes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SkyPipeline {
    Fused,
    Planes,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct SkyParams {
    pub(crate) cam_forward: [f32; 4],
    pub(crate) cam_right: [f32; 4],
    pub(crate) cam_up: [f32; 4],
    pub(crate) cam_p: [f32; 4],
    pub(crate) sun: [f32; 4],
    pub(crate) sun_irradiance: [f32; 4],
    pub(crate) rayleigh: [f32; 4],
    pub(crate) mie_s: [f32; 4],
    pub(crate) mie_t: [f32; 4],
    pub(crate) ozone: [f32; 4],
    pub(crate) albedo: [f32; 4],
    pub(crate) bottom: f32,
    pub(crate) top: f32,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) n_planes: u32,
    pub(crate) nx_mu: u32,
    pub(crate) nx_r: u32,
    pub(crate) mie_model: u32,
    pub(crate) z_max: f32,
    pub(crate) spacing: f32,
    pub(crate) z_min: f32,
    pub(crate) table_slabs: u32,
    pub(crate) spheres: u32,
    pub(crate) multiple: u32,
    pub(crate) view_azimuths: u32,
    pub(crate) view_rows: u32,
    pub(crate) view_by_length: u32,
    pub(crate) space_cell: u32,
    pub(crate) _pad: [u32; 2],
}

fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

fn c4(v: Rgb, w: f64) -> [f32; 4] {
    v4(v, w)
}

/// One compute entry point of the sky's module, with its bind group (labelled by the entry).
struct Stage {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    entry: &'static str,
}

impl Stage {
    fn new(
        d: &wgpu::Device,
        module: &wgpu::ShaderModule,
        entry: &'static str,
        entries: &[wgpu::BindGroupEntry],
    ) -> Stage {
        let pipeline = crate::stats::compute_pipeline(
            d,
            &wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: None,
                module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            },
        );
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(entry),
            layout: &pipeline.get_bind_group_layout(0),
            entries,
        });
        Stage { pipeline, bind, entry }
    }

    /// A compute pass of its own dispatching `groups` workgroups.
    fn dispatch(&self, enc: &mut wgpu::CommandEncoder, groups: [u32; 3]) {
        let mut pass = self.pass(enc);
        pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
    }

    fn pass<'e>(&self, enc: &'e mut wgpu::CommandEncoder) -> wgpu::ComputePass<'e> {
        let mut pass =
            enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(self.entry), timestamp_writes: None });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass
    }
}

fn entry(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() }
}

/// The build of the table of view directions, and whether this view's table is built.
struct ViewTablePass {
    stage: Stage,
    /// Texels per layer: azimuths, rows per half.
    size: [u32; 2],
    built: std::cell::Cell<bool>,
    _texture: wgpu::Texture,
}

/// From space, every frame: before the pixels, the list emptied, the spheres integrated at the
/// nodes and which cells interpolate; after them, the listed pixels integrated by an indirect
/// dispatch (`sky/storage.wgsl`, "From space").
struct SpaceNodesPass {
    reset: Stage,
    nodes: Stage,
    cells: Stage,
    groups: Stage,
    exact: Stage,
    /// Nodes: columns, rows.
    size: [u32; 2],
    /// The nodes, the cells, the list's header (the exact pass's workgroups, then the count)
    /// and the listed pixels.
    buffers: [wgpu::Buffer; 4],
}

impl SpaceNodesPass {
    fn before(&self, enc: &mut wgpu::CommandEncoder) {
        let groups = [self.size[0].div_ceil(8), self.size[1].div_ceil(8), 1];
        self.reset.dispatch(enc, [1, 1, 1]);
        self.nodes.dispatch(enc, groups);
        self.cells.dispatch(enc, groups);
    }

    fn after(&self, enc: &mut wgpu::CommandEncoder) {
        self.groups.dispatch(enc, [1, 1, 1]);
        self.exact.pass(enc).dispatch_workgroups_indirect(&self.buffers[2], 0);
    }
}

enum Pass {
    Fused { pixels: Stage, view_table: Option<ViewTablePass>, space_nodes: Option<Box<SpaceNodesPass>> },
    Planes { pipeline: wgpu::RenderPipeline, bind: wgpu::BindGroup, target: wgpu::Texture },
}

/// A prepared sky: the table, the pipeline and the image; [`SkyRenderer::frame`] draws a frame.
pub struct SkyRenderer {
    gpu: Gpu,
    width: u32,
    height: u32,
    /// Layers drawn: planes, or twice the spheres.
    layers: u32,
    pass: Pass,
    columns: wgpu::Buffer,
    out: wgpu::Buffer,
    padded_row: u64,
    /// What a camera move rewrites: the parameters, from the atmosphere, the sun and the knobs.
    params: SkyParams,
    params_buffer: wgpu::Buffer,
    inputs: (Atmosphere, Sun, SkySettings, SkyPipeline),
    _ms: wgpu::Buffer,
}

impl SkyRenderer {
    /// Builds the table and prepares the pipeline; an error for a scene without an atmosphere,
    /// or the planes pipeline on an adapter without dual-source blending.
    pub fn new(gpu: &Gpu, scene: &Scene, s: &SkySettings, pipeline: SkyPipeline) -> Result<SkyRenderer, String> {
        let (Some(atm), Some(sun)) = (&scene.atmosphere, &scene.sun) else {
            return Err("the scene has no [atmosphere] and [sun]".into());
        };
        if pipeline == SkyPipeline::Planes && !gpu.features.contains(wgpu::Features::DUAL_SOURCE_BLENDING) {
            return Err(format!(
                "{} has no dual-source blending, which the sky's planes pipeline needs; use the fused pipeline",
                gpu.adapter_name()
            ));
        }
        let d = &gpu.device;
        let cam = &scene.camera;
        let (w, h) = (cam.width, cam.height);
        let params = sky_params(&scene.camera, atm, sun, s, pipeline);
        let params_buffer = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sky params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let texels = (s.table[0].max(2) * s.table[1].max(2)) as u64;
        let columns = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("column densities"),
            size: 16 * texels,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        // Multiple scattering's table (built on the CPU; one zero texel when off).
        let ms: Vec<[f32; 4]> = if atm.multiple_scattering {
            airlight_core::atmosphere::multiple::MultipleScattering::build(atm)
                .psi
                .iter()
                .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0])
                .collect()
        } else {
            vec![[0.0; 4]]
        };
        let ms_table = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("multiple scattering"),
            contents: bytemuck::cast_slice(&ms),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let view_format = view_table_format(gpu);
        let source = sky_source(view_format);
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sky/sky.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.clone().into()),
        });
        let padded_row =
            if pipeline == SkyPipeline::Planes { crate::passes::padded_row(w as u64 * 16) } else { w as u64 * 16 };
        let out = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("sky image"),
            size: padded_row * h as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // The table, once.
        {
            let build = Stage::new(d, &module, "build_columns", &[entry(0, &params_buffer), entry(1, &columns)]);
            let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("column table") });
            build.dispatch(&mut enc, [(texels as u32).div_ceil(64), 1, 1]);
            gpu.queue.submit([enc.finish()]);
        }
        let pass = match pipeline {
            SkyPipeline::Fused => {
                let table = params.view_azimuths > 0;
                let view_texture = table.then(|| {
                    d.create_texture(&wgpu::TextureDescriptor {
                        label: Some("sky view table"),
                        size: wgpu::Extent3d {
                            width: params.view_azimuths,
                            height: params.view_rows,
                            // A_R, A_M and A_S of each half, τ in their w (sky/view_table.wgsl).
                            depth_or_array_layers: 6,
                        },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: view_format,
                        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING,
                        view_formats: &[],
                    })
                });
                let array_view = |t: &wgpu::Texture| {
                    t.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2Array),
                        ..Default::default()
                    })
                };
                let sampler = d.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("sky view table"),
                    mag_filter: wgpu::FilterMode::Linear,
                    min_filter: wgpu::FilterMode::Linear,
                    ..Default::default()
                });
                let nodes = params.space_cell > 0;
                let entry_point = match (table, nodes) {
                    (true, _) => "sky_from_view_table",
                    (false, true) => "sky_from_space_nodes",
                    (false, false) => "sky_fused",
                };
                // From space: the nodes' buffer, three vec4 a node, and a u32 a cell (sky/storage.wgsl).
                let node_size = [(w - 1) / params.space_cell.max(1) + 2, (h - 1) / params.space_cell.max(1) + 2];
                let node_buffer = nodes.then(|| {
                    let storage = |label, size, extra| {
                        d.create_buffer(&wgpu::BufferDescriptor {
                            label: Some(label),
                            size,
                            usage: wgpu::BufferUsages::STORAGE | extra,
                            mapped_at_creation: false,
                        })
                    };
                    let [nx, ny] = node_size.map(u64::from);
                    let none = wgpu::BufferUsages::empty();
                    [
                        storage("sky space nodes", 48 * nx * ny, none),
                        storage("sky space cells", 4 * (nx - 1) * (ny - 1), none),
                        storage("sky space list", 16, wgpu::BufferUsages::INDIRECT),
                        // Every pixel, and room to pad the last workgroup.
                        storage("sky space pixels", 4 * (w as u64 * h as u64 + 64), none),
                    ]
                });
                let mut entries_of = vec![entry(0, &params_buffer), entry(1, &columns), entry(2, &out)];
                // The per-pixel kernel reads multiple scattering's table; the table's pixels
                // read the table of view directions instead.
                let read_view = view_texture.as_ref().map(array_view);
                match &read_view {
                    Some(v) => {
                        entries_of
                            .push(wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(v) });
                        entries_of.push(wgpu::BindGroupEntry {
                            binding: 6,
                            resource: wgpu::BindingResource::Sampler(&sampler),
                        });
                    }
                    // The pixels from space integrate in a pass of their own (no Ψ_ms here).
                    None if nodes => {}
                    None => entries_of.push(entry(3, &ms_table)),
                }
                if let Some(buffers) = &node_buffer {
                    entries_of.extend([7, 8, 9, 10].into_iter().zip(buffers).map(|(binding, b)| entry(binding, b)));
                }
                let pixels = Stage::new(d, &module, entry_point, &entries_of);
                let view_table = view_texture.map(|texture| {
                    let write_view = array_view(&texture);
                    let stage = Stage::new(
                        d,
                        &module,
                        "build_view_table",
                        &[
                            entry(0, &params_buffer),
                            entry(1, &columns),
                            entry(3, &ms_table),
                            wgpu::BindGroupEntry {
                                binding: 4,
                                resource: wgpu::BindingResource::TextureView(&write_view),
                            },
                        ],
                    );
                    let size = [params.view_azimuths, params.view_rows];
                    ViewTablePass { stage, size, built: std::cell::Cell::new(false), _texture: texture }
                });
                let space_nodes = node_buffer.map(|[nodes, cells, list, listed]| {
                    let stage =
                        |entry_point, entries: &[wgpu::BindGroupEntry]| Stage::new(d, &module, entry_point, entries);
                    Box::new(SpaceNodesPass {
                        reset: stage("sky_space_reset", &[entry(9, &list)]),
                        nodes: stage(
                            "sky_space_nodes",
                            &[entry(0, &params_buffer), entry(1, &columns), entry(3, &ms_table), entry(7, &nodes)],
                        ),
                        cells: stage(
                            "sky_space_cells",
                            &[entry(0, &params_buffer), entry(7, &nodes), entry(8, &cells)],
                        ),
                        groups: stage("sky_space_groups", &[entry(9, &list), entry(10, &listed)]),
                        exact: stage(
                            "sky_space_exact",
                            &[
                                entry(0, &params_buffer),
                                entry(1, &columns),
                                entry(2, &out),
                                entry(3, &ms_table),
                                entry(10, &listed),
                            ],
                        ),
                        size: node_size,
                        buffers: [nodes, cells, list, listed],
                    })
                });
                Pass::Fused { pixels, view_table, space_nodes }
            }
            SkyPipeline::Planes => {
                let planes_module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("sky/planes.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(
                        format!("enable dual_source_blending;\n{source}\n{}", include_str!("sky/planes.wgsl")).into(),
                    ),
                });
                let target = crate::passes::render_target(d, "sky planes", (w, h), wgpu::TextureFormat::Rgba32Float);
                // FB = 1 · S + dg_v · FB, per channel.
                let blend = wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::One,
                    dst_factor: wgpu::BlendFactor::Src1,
                    operation: wgpu::BlendOperation::Add,
                };
                let p = crate::passes::fullscreen_pipeline(
                    d,
                    &planes_module,
                    "sky planes",
                    ("sky_plane_vs", "sky_plane_fs"),
                    wgpu::TextureFormat::Rgba32Float,
                    Some(wgpu::BlendState { color: blend, alpha: blend }),
                );
                let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("sky planes"),
                    layout: &p.get_bind_group_layout(0),
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: columns.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 3, resource: ms_table.as_entire_binding() },
                    ],
                });
                Pass::Planes { pipeline: p, bind, target }
            }
        };
        Ok(SkyRenderer {
            gpu: gpu.clone(),
            width: w,
            height: h,
            layers: if params.spheres != 0 { 2 * params.n_planes } else { params.n_planes },
            pass,
            columns,
            out,
            padded_row,
            params,
            params_buffer,
            inputs: (*atm, *sun, *s, pipeline),
            _ms: ms_table,
        })
    }

    /// Draws a frame; its time (ms) from submission to completion, by the wall clock.
    /// (Timestamp queries around the sky's pass read ~0.05 ms for 13 ms of work on lavapipe once
    /// another renderer had run on the device, so the sky is timed by the clock; on lavapipe
    /// the wall time of a submitted frame is its GPU time.)
    pub fn frame(&self) -> Option<f64> {
        crate::passes::timed(&self.gpu, "sky frame", |enc| self.encode(enc))
    }

    /// Builds the table of view directions again and waits; its wall-clock time (ms). None
    /// where the sky has no table (the per-pixel path, or sampling spheres from space). The
    /// first frame builds it; a new sun, camera altitude or atmosphere is a new renderer.
    pub fn build_view_table(&self) -> Option<f64> {
        let Pass::Fused { view_table: Some(v), .. } = &self.pass else { return None };
        crate::passes::timed(&self.gpu, "sky view table", |enc| v.encode(enc))
    }

    /// Moves the camera: rewrites the sky's parameters and nothing else is built. The table of
    /// view directions is kept while the camera only turns, and integrated again with the next
    /// frame when it moved (its directions hang on the camera's zenith and altitude). The image
    /// size must stay, and the camera must stay on its side of the top of the atmosphere (planes
    /// inside, spheres above); otherwise an error, the renderer unchanged.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        crate::view::same_size(cam, (self.width, self.height))?;
        let (atm, sun, s, pipeline) = &self.inputs;
        let params = sky_params(cam, atm, sun, s, *pipeline);
        if params.spheres != self.params.spheres {
            return Err(
                "the camera crossed the top of the atmosphere (planes and spheres): build a new renderer".into()
            );
        }
        if params.cam_p != self.params.cam_p {
            if let Pass::Fused { view_table: Some(v), .. } = &self.pass {
                v.built.set(false);
            }
        }
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&params));
        self.params = params;
        Ok(())
    }

    /// Whether the pixels interpolate between the nodes integrated from space
    /// ([`SkySettings::space_cell`]): a pass every frame, nothing kept between frames.
    pub fn has_space_nodes(&self) -> bool {
        matches!(&self.pass, Pass::Fused { space_nodes: Some(_), .. })
    }

    /// Whether the frames read a table of view directions (else every pixel integrates).
    pub fn has_view_table(&self) -> bool {
        matches!(&self.pass, Pass::Fused { view_table: Some(_), .. })
    }

    /// Encodes and submits a frame without waiting for it (what a browser must do).
    pub fn submit(&self) {
        let d = &self.gpu.device;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("sky frame") });
        self.encode(&mut enc);
        self.gpu.queue.submit([enc.finish()]);
    }

    /// Records a frame into `enc` (the table of view directions first where the view needs it).
    pub(crate) fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        match &self.pass {
            Pass::Fused { pixels, view_table, space_nodes } => {
                if let Some(v) = view_table.as_ref().filter(|v| !v.built.get()) {
                    v.encode(enc);
                }
                if let Some(space) = space_nodes {
                    space.before(enc);
                }
                pixels.dispatch(enc, [self.width.div_ceil(8), self.height.div_ceil(8), 1]);
                if let Some(space) = space_nodes {
                    space.after(enc);
                }
            }
            Pass::Planes { pipeline, bind, target } => {
                let view = target.create_view(&Default::default());
                {
                    let mut pass = crate::passes::clear_pass(enc, &view, "sky planes", None);
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, bind, &[]);
                    // The background, then the planes back to front.
                    pass.draw(0..3, self.layers..self.layers + 1);
                    for k in (0..self.layers).rev() {
                        pass.draw(0..3, k..k + 1);
                    }
                }
                crate::passes::copy_to_buffer(enc, target, &self.out, self.padded_row);
            }
        }
    }

    /// The last frame's image.
    pub fn image(&self) -> HdrImage {
        crate::passes::read_image(&self.gpu, &self.out, self.width, self.height, self.padded_row)
    }

    /// The image buffer (`vec4<f32>` per pixel, row-major, rows padded to 256 bytes for the
    /// planes pipeline), e.g. as the background of the light beams under this sky.
    pub fn image_buffer(&self) -> &wgpu::Buffer {
        &self.out
    }

    /// Pixels from one row of [`SkyRenderer::image_buffer`] to the next.
    pub fn row_stride(&self) -> u32 {
        (self.padded_row / 16) as u32
    }

    /// The column-density table as built on the GPU (row-major in x_r; xyz = N_R, N_M, N_O).
    pub fn columns(&self) -> Vec<[f32; 4]> {
        bytemuck::cast_slice(&read_buffer(&self.gpu, &self.columns)).to_vec()
    }
}

impl ViewTablePass {
    fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        self.stage.dispatch(enc, [self.size[0].div_ceil(8), self.size[1].div_ceil(8), 2]);
        self.built.set(true);
    }
}

/// The texel format of the table of view directions: f32 where the device filters it, else f16
/// (relative precision 2^-11, against the table's own error of some 1e-4).
fn view_table_format(gpu: &Gpu) -> wgpu::TextureFormat {
    if gpu.features.contains(wgpu::Features::FLOAT32_FILTERABLE) {
        wgpu::TextureFormat::Rgba32Float
    } else {
        wgpu::TextureFormat::Rgba16Float
    }
}

/// The sky's WGSL for the compute passes: physics, the slabs, the table of view directions and
/// the passes (`sky/storage.wgsl`), whose table's texel format (`VIEW_FORMAT` there) is
/// `view_format`, rgba32float or rgba16float.
pub(crate) fn sky_source(view_format: wgpu::TextureFormat) -> String {
    let format_name = if view_format == wgpu::TextureFormat::Rgba32Float { "rgba32float" } else { "rgba16float" };
    format!(
        "{}\n{}\n{}\n{}",
        crate::shader::physics(),
        include_str!("sky/sky.wgsl"),
        include_str!("sky/view_table.wgsl"),
        include_str!("sky/storage.wgsl").replace("VIEW_FORMAT", format_name)
    )
}

/// The same mathematics for the fragment passes of [`fragment`] (`sky/textures.wgsl`).
pub(crate) fn sky_fragment_source() -> String {
    format!(
        "{}\n{}\n{}\n{}\n{}",
        crate::shader::physics(),
        include_str!("sky/sky.wgsl"),
        include_str!("sky/view_table.wgsl"),
        include_str!("full_screen.wgsl"),
        include_str!("sky/textures.wgsl")
    )
}

/// Renders the sky of `scene` once.
pub fn render(gpu: &Gpu, scene: &Scene, s: &SkySettings, pipeline: SkyPipeline) -> Result<HdrImage, String> {
    let r = SkyRenderer::new(gpu, scene, s, pipeline)?;
    r.frame();
    Ok(r.image())
}

fn sky_params(cam: &Camera, atm: &Atmosphere, sun: &Sun, s: &SkySettings, pipeline: SkyPipeline) -> SkyParams {
    let frame = cam.frame();
    let aspect = cam.width as f64 / cam.height as f64;
    let tan = cam.tan_half_fov();
    let p = cam.position - atm.center();
    // ρ² = r² - R² = (r - R)(r + R), exact from the altitude.
    let alt = p.length() - atm.bottom_radius;
    let rho2 = alt * (p.length() + atm.bottom_radius);
    let h_span = (atm.top_radius * atm.top_radius - atm.bottom_radius * atm.bottom_radius).sqrt();
    // The planes reach the farthest point of the atmosphere a ray from the camera can see.
    let z_max = (rho2.max(0.0).sqrt() + h_span).max(1.0);
    // From above the atmosphere the planes start at the shell's nearest possible depth (its
    // distance times the cosine of the half diagonal of the view), and are spaced nearly
    // uniformly: the dense air lies at the far side of the shell, not next to the camera.
    let outside = p.length() > atm.top_radius;
    let spheres = match s.layers {
        Layers::Auto => outside,
        Layers::Planes => false,
        Layers::Spheres => true,
    };
    let half_diagonal = (tan * (1.0 + aspect * aspect).sqrt()).atan();
    let z_min = if outside { (p.length() - atm.top_radius) * half_diagonal.cos() } else { 0.0 };
    // Above the atmosphere: sampling spheres, spaced by altitude with growth `sphere_spacing`.
    let spacing = if spheres { s.sphere_spacing } else { s.spacing };
    let omega = 2.0 * std::f64::consts::PI * (1.0 - sun.angular_radius.cos());
    // The table of view directions: the fused pipeline, with planes (inside the atmosphere;
    // from above it the spheres are per pixel or at nodes, see sky/storage.wgsl).
    let view_table = s.view_table.filter(|_| pipeline == SkyPipeline::Fused && !spheres);
    SkyParams {
        cam_forward: v4(frame.forward, 0.0),
        cam_right: v4(frame.right * (tan * aspect), 0.0),
        cam_up: v4(frame.up * tan, 0.0),
        cam_p: v4(p, rho2),
        sun: v4(sun.direction, sun.angular_radius.sin().powi(2)),
        sun_irradiance: c4(sun.irradiance, omega),
        rayleigh: c4(atm.rayleigh.scattering, atm.rayleigh.scale_height),
        mie_s: c4(atm.mie.scattering, atm.mie.scale_height),
        mie_t: c4(atm.mie.extinction, atm.mie.phase.g()),
        ozone: c4(atm.ozone.absorption, atm.ozone.peak_altitude),
        albedo: c4(atm.ground_albedo, atm.ozone.half_width),
        bottom: atm.bottom_radius as f32,
        top: atm.top_radius as f32,
        width: cam.width,
        height: cam.height,
        n_planes: if spheres { s.spheres.max(1) } else { s.planes.max(1) },
        nx_mu: s.table[0].max(2),
        nx_r: s.table[1].max(2),
        mie_model: crate::q_table::phase_model(&atm.mie.phase),
        z_max: z_max as f32,
        spacing,
        z_min: z_min as f32,
        table_slabs: u32::from(s.table_slabs),
        spheres: u32::from(spheres),
        multiple: u32::from(atm.multiple_scattering),
        view_azimuths: view_table.map_or(0, |t| t[0].max(2)),
        view_rows: view_table.map_or(0, |t| t[1].max(2)),
        view_by_length: u32::from(s.view_slabs == ViewSlabs::ByLength),
        space_cell: if pipeline == SkyPipeline::Fused && spheres && s.view_table.is_some() && s.space_cell > 1 {
            s.space_cell
        } else {
            0
        },
        _pad: [0; 2],
    }
}
