//! The prepared sky ([`SkyRenderer`]): its tables, pipeline and image, a frame, and what a camera
//! move rewrites.
//!
//! Uses the stages and sources (`stages.rs`), the uniform record (`params.rs`) and the frame's
//! pass helpers (`crate::passes`); used by the front ends through `crate::frame` and by the
//! beams under an atmosphere (`crate::beams::Renderer::under_sky`).
//!
//! Uses: `passes`, `readback`, `sky`, `sky::params`, `sky::stages`, `stats`, `view`; used by:
//! `sky`.

use super::params::{sky_params, SkyParams};
use super::stages::{
    check_sun_direction, dragged_params, entry, sky_source, turned_about_zenith, view_table_format, Pass, SpaceNodesPass,
    Stage, ViewTablePass,
};
use super::{SkyPipeline, SkySettings};
use crate::readback::read_buffer;
use crate::Gpu;
use airlight_core::atmosphere::{Atmosphere, Sun};
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use std::sync::atomic::Ordering::Relaxed;
use wgpu::util::DeviceExt;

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
    /// The camera the parameters were written for.
    camera: Camera,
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
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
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
            crate::stats::count_sky_columns();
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
                let nodes = params.space_cell > 0 || params.space_azimuths > 0;
                let entry_point = match (table, nodes) {
                    (true, _) => "sky_from_view_table",
                    (false, true) => "sky_from_space_nodes",
                    (false, false) => "sky_fused",
                };
                // From space: the nodes' buffer, three vec4 a node, and a u32 a cell (sky/storage.wgsl).
                // (Over the rays, `space_table`: azimuths, and the rows of both halves.)
                let node_size = if params.space_azimuths > 0 {
                    [params.space_azimuths, 2 * params.space_rows]
                } else {
                    [(w - 1) / params.space_cell.max(1) + 2, (h - 1) / params.space_cell.max(1) + 2]
                };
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
                        storage("sky space list", 32, wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_SRC),
                        // Every pixel, and room to pad both lists' last workgroups.
                        storage("sky space pixels", 4 * (w as u64 * h as u64 + 128), none),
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
                    ViewTablePass {
                        stage,
                        size,
                        built: std::sync::atomic::AtomicBool::new(false),
                        dragged: std::sync::atomic::AtomicBool::new(false),
                        _texture: texture,
                    }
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
                        cubic: stage(
                            "sky_space_cubic",
                            &[
                                entry(0, &params_buffer),
                                entry(1, &columns),
                                entry(2, &out),
                                entry(7, &nodes),
                                entry(10, &listed),
                            ],
                        ),
                        size: node_size,
                        tabled: params.space_azimuths > 0,
                        built: std::sync::atomic::AtomicBool::new(false),
                        dragged: std::sync::atomic::AtomicBool::new(false),
                        buffers: [nodes, cells, list, listed],
                    })
                });
                Pass::Fused { pixels, view_table, space_nodes }
            }
            SkyPipeline::Planes => {
                let planes_module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
                    label: Some("sky/planes.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(
                        format!("enable dual_source_blending;\n{source}\n{}", include_str!("planes.wgsl")).into(),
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
            camera: scene.camera,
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

    /// Builds the table of view directions (from space, the table of rays and its cells) again
    /// and waits; its wall-clock time (ms). None where the sky has no table (the per-pixel path,
    /// or from space the nodes on the pixels, integrated with every frame). The first frame
    /// builds it, and the next after a move that needs it.
    pub fn build_view_table(&self) -> Option<f64> {
        match &self.pass {
            Pass::Fused { view_table: Some(v), .. } => {
                crate::passes::timed(&self.gpu, "sky view table", |enc| v.encode(enc))
            }
            Pass::Fused { space_nodes: Some(space), .. } if space.tabled => {
                crate::passes::timed(&self.gpu, "sky space table", |enc| space.encode_nodes(enc))
            }
            _ => None,
        }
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
        if let Pass::Fused { view_table: Some(v), .. } = &self.pass {
            // A dragged sun's small table is read with its own size: integrated again in full.
            if params.cam_p != self.params.cam_p || v.dragged.swap(false, Relaxed) {
                v.built.store(false, Relaxed);
            }
        }
        // The table of rays from space hangs on the camera's position, not on its turn (and a
        // dragged sun's small table is integrated again in full).
        if let Pass::Fused { space_nodes: Some(space), .. } = &self.pass {
            if params.cam_p != self.params.cam_p || space.dragged.swap(false, Relaxed) {
                space.built.store(false, Relaxed);
            }
        }
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&params));
        self.params = params;
        self.camera = *cam;
        Ok(())
    }

    /// Moves the sun: rewrites the sky's parameters and nothing is built. What depends on the
    /// sun is the table of view directions (its light along each direction), integrated again
    /// with the next frame, and the pixels; the column densities (the air's, along rays) and
    /// multiple scattering's table (over the sun's zenith angle, Hillaire 2020) do not. A sun
    /// that only turned about the camera's zenith keeps the table: the air and the ground are
    /// symmetric about that axis, and the table's azimuths are counted from the sun's vertical
    /// plane (`sky/view_table.wgsl`), so its texels are the same.
    ///
    /// A sun that moves otherwise is being dragged, as far as the renderer knows: the next frame
    /// integrates a table of half the azimuths and a quarter of the rows at half the slabs
    /// (`stages::drag_size`, `stages::drag_slabs`; 5.0e-4 against 1.2e-4 energy-weighted at
    /// sunset, docs/results.md), and the first frame
    /// after it without a move integrates the full table again, so that a still sun is drawn as
    /// a new renderer draws it. From space the same holds of the table of rays
    /// (`sky/space.wgsl`, its azimuths counted from the sun's side of the nadir), whose dragged
    /// table has half the azimuths and half the rows (`stages::space_drag_size`), and whose dragged
    /// frame integrates three quarters of the sampling spheres (`stages::space_drag_spheres`)
    /// and tests its cells with a looser tolerance (`space_tolerance`), so that few of its pixels
    /// integrate.
    pub fn set_sun(&mut self, sun: &Sun) -> Result<(), String> {
        check_sun_direction(sun)?;
        let (atm, old, s, pipeline) = &mut self.inputs;
        if *sun == *old {
            return Ok(());
        }
        let cam = self.camera;
        let turned_only = turned_about_zenith(old, sun, (cam.position - atm.center()).normalize());
        let params = sky_params(&cam, atm, sun, s, *pipeline);
        *old = *sun;
        // Which table holds a dragged sun's. The table of rays from space: its azimuths, too,
        // are counted from the sun's side of the nadir, so a sun turned about the camera's
        // zenith keeps it (sky/storage.wgsl).
        let (mut view, mut space) = (false, false);
        if let Pass::Fused { space_nodes: Some(nodes), .. } = &self.pass {
            if nodes.tabled && !turned_only {
                nodes.built.store(false, Relaxed);
                nodes.dragged.store(true, Relaxed);
            }
            space = nodes.dragged.load(Relaxed);
        }
        if let Pass::Fused { view_table: Some(v), .. } = &self.pass {
            if !turned_only {
                v.built.store(false, Relaxed);
                v.dragged.store(true, Relaxed);
            }
            view = v.dragged.load(Relaxed);
        }
        // What the buffer holds: the full table's sizes, or a dragged sun's.
        let written = dragged_params(&params, view, space);
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&written));
        self.params = params;
        Ok(())
    }

    /// Whether the pixels interpolate between the nodes integrated from space
    /// ([`SkySettings::space_cell`]): a pass every frame, nothing kept between frames.
    pub fn has_space_nodes(&self) -> bool {
        matches!(&self.pass, Pass::Fused { space_nodes: Some(_), .. })
    }

    /// From space at nodes: how many pixels of the last frame integrated their own spheres (the
    /// rest interpolated, or missed the air); None without nodes. A work counter, deterministic
    /// for a scene (it reads the GPU's list, so it waits for the frame).
    pub fn space_exact_pixels(&self) -> Option<u32> {
        self.space_list_count(12)
    }

    /// From space at nodes: how many pixels of the last frame read a bicubic cell (the table of
    /// rays' second tier; 0 on the pixels' grid); None without nodes. A work counter, as
    /// [`SkyRenderer::space_exact_pixels`].
    pub fn space_cubic_pixels(&self) -> Option<u32> {
        self.space_list_count(28)
    }

    /// The u32 at byte `offset` of the lists' header (`SpaceList`, `sky/storage.wgsl`): a count.
    fn space_list_count(&self, offset: u64) -> Option<u32> {
        let Pass::Fused { space_nodes: Some(space), .. } = &self.pass else { return None };
        let header = crate::readback::read_range(&self.gpu, &space.buffers[2], offset, 4);
        Some(u32::from_le_bytes(header[..4].try_into().expect("four bytes")))
    }

    /// Whether the nodes from space are a table of rays (`SkySettings::space_table`), not a
    /// grid on the pixels.
    pub fn has_space_table(&self) -> bool {
        self.has_space_nodes() && self.params.space_azimuths > 0
    }

    /// Whether the sky holds a dragged sun's smaller table ([`SkyRenderer::set_sun`]): the next
    /// frame without a move draws the full one. A host that draws only on input should draw
    /// once more when the sun stops, or the last dragged frame stays on screen.
    pub fn is_dragged(&self) -> bool {
        match &self.pass {
            Pass::Fused { view_table, space_nodes, .. } => {
                view_table.as_ref().is_some_and(|v| v.dragged.load(Relaxed))
                    || space_nodes.as_ref().is_some_and(|s| s.dragged.load(Relaxed))
            }
            Pass::Planes { .. } => false,
        }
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
                if let Some(v) = view_table {
                    // The first frame after a dragged sun's without a move: the full table.
                    if v.built.load(Relaxed) && v.dragged.swap(false, Relaxed) {
                        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
                        v.built.store(false, Relaxed);
                    }
                    if !v.built.load(Relaxed) {
                        v.encode(enc);
                    }
                }
                if let Some(space) = space_nodes {
                    // The first frame after a dragged sun's without a move: the full table.
                    if space.built.load(Relaxed) && space.dragged.swap(false, Relaxed) {
                        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
                        space.built.store(false, Relaxed);
                    }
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
