//! The sky drawn by fragment shaders, for devices without compute shaders or storage buffers
//! (WebGL2, where the web page falls back to it): the fused pipeline's mathematics
//! (`sky/sky.wgsl`, `sky/view_table.wgsl`: the same slabs, planes, spheres and table of view
//! directions) with every texel or pixel a fragment of a full-screen triangle
//! (`sky/textures.wgsl`).
//!
//! Passes:
//! - the column-density table, once per renderer: `nx_mu x nx_r` fragments into an rgba32float
//!   texture, read back by the other passes with `textureLoad` (exact texels, bilinear in the
//!   shader as on the compute path); on a device that cannot draw into rgba32float, the CPU's
//!   build of the same table, uploaded;
//! - multiple scattering's table (built on the CPU, as for the compute path) uploaded once into
//!   a 32 x 32 rgba32float texture;
//! - inside the atmosphere, the table of view directions, whenever the camera moved (not when
//!   it only turned): two draws, one per half (sky, ground), each into three layers of a
//!   rgba16float array texture at once (A_R, A_M, A_S with τ in w). Always f16 here: three
//!   rgba32float targets would be 48 bytes a sample, past the 32 that WebGL2 and wgpu's default
//!   limits allow, and the compute path's f16 fallback already holds the issue-13 bounds;
//! - the pixels: one draw into an HDR image texture (rgba32float where the device can draw into
//!   it, else rgba16float), which [`crate::display::DisplayPass::draw_texture`] tone maps onto a
//!   canvas or window, or [`FragmentSky::image`] reads back.
//!
//! - from space, the table of rays (`sky/space.wgsl`), whenever the camera moved: its nodes, one
//!   draw into two rgba32float targets of `azimuths x 2 rows` texels ((ln S, kind) and (τ, 0)),
//!   and its cells, one draw into an rgba8unorm texture; the pixels in three draws: those that
//!   interpolate bilinearly (or miss the air), marking the others in a depth buffer; then, at
//!   their marks' depths with an equal test, the bicubic cells' pixels and the integrating ones
//!   (a block of fragments with none is not shaded: lavapipe runs a branch for every fragment of a
//!   block where one takes it, and one shader doing all three cost 2.6x as much). On a device that
//!   cannot draw into rgba32float every pixel integrates, as before the table.
//!
//! Limits:
//! no planes pipeline (dual-source blending), no light beams (their passes need storage
//! buffers); the device must draw into rgba16float textures (WebGL2's `EXT_color_buffer_float`
//! or `EXT_color_buffer_half_float`, which the browsers offer).
//!
//! Tested against the compute path and the CPU reference (`tests/sky.rs`,
//! `fragment_sky_against_the_compute_path_and_the_reference`).
//!
//! Uses: `passes`, `sky`, `sky::params`, `sky::stages`, `stats`, `view`; used by: `sky`.

use super::params::{sky_params, SkyParams};
use super::stages::sky_fragment_source;
use super::{SkyPipeline, SkySettings};
use crate::passes::{fragment_entry, texture_entry, uniform_entry};
use crate::Gpu;
use airlight_core::atmosphere::{Atmosphere, Sun};
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use wgpu::util::DeviceExt;

/// The texel format of the table of view directions on this path (see the module's doc).
const VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The column table's texels, and the multiple-scattering table's.
const TABLE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// The table of view directions: its two draws (sky half, ground half), its six layers.
struct ViewTable {
    pipelines: [wgpu::RenderPipeline; 2],
    bind: wgpu::BindGroup,
    layers: Vec<wgpu::TextureView>,
    size: [u32; 2],
    built: AtomicBool,
    /// Times the table was drawn.
    draws: AtomicU32,
}

/// From space, the table of rays (`sky/space.wgsl`): its nodes' draw (two targets) and its
/// cells' draw, the textures they fill, and whether they hold this view's.
struct SpaceTable {
    nodes: wgpu::RenderPipeline,
    cells: wgpu::RenderPipeline,
    nodes_bind: wgpu::BindGroup,
    cells_bind: wgpu::BindGroup,
    /// (ln S, kind) and (τ, 0) of each node; the cells.
    views: [wgpu::TextureView; 3],
    /// The pixels' second and third draws (`sky/textures.wgsl`, "in three draws"): the
    /// bicubic cells' pixels and the integrating ones, each at its depth; and the depth buffer
    /// the first draw marks them in.
    cubic: wgpu::RenderPipeline,
    exact: wgpu::RenderPipeline,
    depth: wgpu::TextureView,
    built: AtomicBool,
    /// Times the table was drawn.
    draws: AtomicU32,
}

/// The texel format of the table of rays' nodes (ln S to f32's precision: f16's 2^-11 of a
/// logarithm some tens large is a few % of S).
const SPACE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// A prepared sky drawn by fragment shaders; [`FragmentSky::encode`] records a frame.
pub struct FragmentSky {
    gpu: Gpu,
    width: u32,
    height: u32,
    params: SkyParams,
    params_buffer: wgpu::Buffer,
    inputs: (Atmosphere, Sun, SkySettings),
    pixels: wgpu::RenderPipeline,
    pixels_bind: wgpu::BindGroup,
    view_table: Option<ViewTable>,
    space_table: Option<SpaceTable>,
    image: wgpu::Texture,
    image_view: wgpu::TextureView,
}

/// Whether `gpu` can draw into `format` textures.
fn renderable(gpu: &Gpu, format: wgpu::TextureFormat) -> bool {
    gpu.adapter.get_texture_format_features(format).allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
}

/// A 2D texture of `size` that passes draw into (where the device can) and read.
fn target(gpu: &Gpu, label: &str, size: [u32; 3], format: wgpu::TextureFormat) -> wgpu::Texture {
    let drawn =
        if renderable(gpu, format) { wgpu::TextureUsages::RENDER_ATTACHMENT } else { wgpu::TextureUsages::COPY_DST };
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: size[2] },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: drawn | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// A pipeline of full-screen triangles drawing `fs` of `module` into `formats`.
fn pipeline(
    d: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    fs: &str,
    formats: &[wgpu::TextureFormat],
) -> wgpu::RenderPipeline {
    let targets: Vec<Option<wgpu::ColorTargetState>> = formats
        .iter()
        .map(|&format| Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL }))
        .collect();
    crate::passes::fullscreen_pipeline_into(d, module, fs, ("full_screen_vs", fs), Some(layout), &targets)
}

/// The depth buffer's format for the pixels from space (its values are the marks 0, 1/4, 3/4).
const SPACE_DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A pipeline of full-screen triangles as [`pipeline`], with a depth test `compare` against
/// [`SPACE_DEPTH`] and depth writes where `write`.
fn depth_pipeline(
    d: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    (vs, fs): (&str, &str),
    format: wgpu::TextureFormat,
    (compare, write): (wgpu::CompareFunction, bool),
) -> wgpu::RenderPipeline {
    let pipeline_layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(fs),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    crate::stats::render_pipeline(
        d,
        &wgpu::RenderPipelineDescriptor {
            label: Some(fs),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState { module, entry_point: Some(vs), compilation_options: Default::default(), buffers: &[] },
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: SPACE_DEPTH,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fs),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}

/// The pixels from space: the first draw clears the image and the depth buffer, the next two
/// load them.
fn draw_space_pixels(
    enc: &mut wgpu::CommandEncoder,
    image: &wgpu::TextureView,
    t: &SpaceTable,
    first: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
) {
    for (k, (label, p)) in
        [("fragment sky: pixels from space", first), ("fragment sky: bicubic pixels", &t.cubic), ("fragment sky: integrating pixels", &t.exact)]
            .into_iter()
            .enumerate()
    {
        let (color, depth) = if k == 0 {
            (wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), wgpu::LoadOp::Clear(0.0))
        } else {
            (wgpu::LoadOp::Load, wgpu::LoadOp::Load)
        };
        let color = [Some(wgpu::RenderPassColorAttachment {
            view: image,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: color, store: wgpu::StoreOp::Store },
        })];
        let depth = wgpu::RenderPassDepthStencilAttachment {
            view: &t.depth,
            depth_ops: Some(wgpu::Operations { load: depth, store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        };
        draw_into(enc, label, &color, Some(depth), p, bind);
    }
}

/// One full-screen draw of `p` into `color` (and `depth`).
fn draw_into(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    color: &[Option<wgpu::RenderPassColorAttachment>],
    depth: Option<wgpu::RenderPassDepthStencilAttachment>,
    p: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
) {
    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: color,
        depth_stencil_attachment: depth,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(p);
    pass.set_bind_group(0, bind, &[]);
    pass.draw(0..3, 0..1);
}

/// One full-screen draw of `pipeline` into `views`.
fn draw(
    enc: &mut wgpu::CommandEncoder,
    label: &str,
    views: &[&wgpu::TextureView],
    p: &wgpu::RenderPipeline,
    bind: &wgpu::BindGroup,
) {
    let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = views
        .iter()
        .map(|view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        })
        .collect();
    draw_into(enc, label, &attachments, None, p, bind);
}

impl FragmentSky {
    /// Builds the tables and prepares the passes; an error for a scene without an atmosphere,
    /// or a device that cannot draw into rgba32float textures.
    pub fn new(gpu: &Gpu, scene: &Scene, s: &SkySettings) -> Result<FragmentSky, String> {
        let (Some(atm), Some(sun)) = (&scene.atmosphere, &scene.sun) else {
            return Err("the scene has no [atmosphere] and [sun]".into());
        };
        if !renderable(gpu, VIEW_FORMAT) {
            return Err(format!(
                "{} cannot draw into {VIEW_FORMAT:?} textures, which the sky's fragment passes need \
                 (on WebGL2: EXT_color_buffer_float or EXT_color_buffer_half_float)",
                gpu.adapter_name()
            ));
        }
        let d = &gpu.device;
        let cam = &scene.camera;
        let (w, h) = (cam.width, cam.height);
        let mut params = sky_params(cam, atm, sun, s, SkyPipeline::Fused);
        // Here the nodes from space are the table of rays or nothing (no storage for a list of
        // the pixels' grid), and the table needs rgba32float targets.
        params.space_cell = 0;
        if !renderable(gpu, SPACE_FORMAT) {
            (params.space_azimuths, params.space_rows) = (0, 0);
        }
        let params_buffer = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fragment sky params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("sky/textures.wgsl"),
            source: wgpu::ShaderSource::Wgsl(sky_fragment_source().into()),
        });
        let uniform = uniform_entry(0);
        let d2 = wgpu::TextureViewDimension::D2;
        // What each pass binds: the parameters; and the tables; and the table of view directions.
        let params_only = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fragment sky: parameters"),
            entries: &[uniform],
        });
        let with_tables = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fragment sky: tables"),
            entries: &[uniform, texture_entry(1, d2, false), texture_entry(3, d2, false)],
        });
        let with_view_table = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("fragment sky: pixels"),
            entries: &[
                uniform,
                texture_entry(1, d2, false),
                texture_entry(3, d2, false),
                texture_entry(5, wgpu::TextureViewDimension::D2Array, true),
                fragment_entry(6, wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)),
            ],
        });

        // The column table, drawn once; built on the CPU (airlight_core's ColumnTable, the same
        // quadrature, which the GPU's build is tested against) where the device cannot draw
        // into rgba32float (a GLES 3 device without EXT_color_buffer_float).
        let columns = target(gpu, "fragment sky: column densities", [params.nx_mu, params.nx_r, 1], TABLE_FORMAT);
        let columns_view = columns.create_view(&Default::default());
        if !renderable(gpu, TABLE_FORMAT) {
            let cpu = airlight_core::atmosphere::column_table::ColumnTable::build(
                atm,
                params.nx_mu as usize,
                params.nx_r as usize,
            );
            let texels: Vec<[f32; 4]> =
                cpu.texels.iter().map(|t| [t[0] as f32, t[1] as f32, t[2] as f32, 0.0]).collect();
            gpu.queue.write_texture(
                columns.as_image_copy(),
                bytemuck::cast_slice(&texels),
                wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(params.nx_mu * 16), rows_per_image: None },
                columns.size(),
            );
        } else {
            let p = pipeline(d, &module, &params_only, "build_columns_fs", &[TABLE_FORMAT]);
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("fragment sky: column densities"),
                layout: &params_only,
                entries: &[wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() }],
            });
            let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("column table") });
            draw(&mut enc, "fragment sky: column densities", &[&columns_view], &p, &bind);
            gpu.queue.submit([enc.finish()]);
        }
        // Multiple scattering's table (one zero texel when off).
        let ms: Vec<[f32; 4]> = if atm.multiple_scattering {
            airlight_core::atmosphere::multiple::MultipleScattering::build(atm)
                .psi
                .iter()
                .map(|p| [p.x as f32, p.y as f32, p.z as f32, 0.0])
                .collect()
        } else {
            vec![[0.0; 4]]
        };
        let ms_side = if ms.len() > 1 { 32 } else { 1 };
        assert_eq!(ms.len(), ms_side * ms_side, "multiple scattering's table is 32 x 32");
        let ms_texture = d.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some("fragment sky: multiple scattering"),
                size: wgpu::Extent3d { width: ms_side as u32, height: ms_side as u32, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: TABLE_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&ms),
        );
        let ms_view = ms_texture.create_view(&Default::default());
        let table_entries = [
            wgpu::BindGroupEntry { binding: 0, resource: params_buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&columns_view) },
            wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&ms_view) },
        ];

        let table = params.view_azimuths > 0;
        // The table of view directions (a 2 x 2 stand-in the pixels never read where the sky
        // has none: the pixels' layout binds one either way).
        let size = if table { [params.view_azimuths, params.view_rows] } else { [2, 2] };
        let view_texture = target(gpu, "fragment sky: view table", [size[0], size[1], 6], VIEW_FORMAT);
        let view_array = view_texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let sampler = d.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("fragment sky: view table"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let view_table = table.then(|| {
            let layers = (0..6)
                .map(|k| {
                    view_texture.create_view(&wgpu::TextureViewDescriptor {
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: k,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect();
            let three = [VIEW_FORMAT; 3];
            ViewTable {
                pipelines: [
                    pipeline(d, &module, &with_tables, "build_view_sky_fs", &three),
                    pipeline(d, &module, &with_tables, "build_view_ground_fs", &three),
                ],
                bind: d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("fragment sky: view table"),
                    layout: &with_tables,
                    entries: &table_entries,
                }),
                layers,
                size,
                built: AtomicBool::new(false),
                draws: AtomicU32::new(0),
            }
        });

        let image_format = if renderable(gpu, wgpu::TextureFormat::Rgba32Float) {
            wgpu::TextureFormat::Rgba32Float
        } else {
            VIEW_FORMAT
        };
        let equal = (wgpu::CompareFunction::Equal, false);
        // From space, the table of rays: its nodes, its cells, and the pixels' layout reading them.
        let with_space = |label, cells: bool| {
            let float = |b| texture_entry(b, d2, false);
            let mut entries = vec![uniform, float(1), float(3), float(7), float(8)];
            if cells {
                entries.push(float(9));
            }
            d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
        };
        let space_pixels_layout = with_space("fragment sky: pixels from space", true);
        let space_table = (params.space_azimuths > 0).then(|| {
            let n = [params.space_azimuths, 2 * params.space_rows];
            let textures = [
                target(gpu, "fragment sky: space nodes, ln S", [n[0], n[1], 1], SPACE_FORMAT),
                target(gpu, "fragment sky: space nodes, tau", [n[0], n[1], 1], SPACE_FORMAT),
                target(gpu, "fragment sky: space cells", [n[0] - 1, n[1] - 1, 1], wgpu::TextureFormat::Rgba8Unorm),
            ];
            let views = textures.each_ref().map(|t| t.create_view(&Default::default()));
            let cells_layout = with_space("fragment sky: space cells", false);
            let mut cells_entries = table_entries.to_vec();
            cells_entries.extend([
                wgpu::BindGroupEntry { binding: 7, resource: wgpu::BindingResource::TextureView(&views[0]) },
                wgpu::BindGroupEntry { binding: 8, resource: wgpu::BindingResource::TextureView(&views[1]) },
            ]);
            SpaceTable {
                nodes: pipeline(d, &module, &with_tables, "sky_space_nodes_fs", &[SPACE_FORMAT; 2]),
                cells: pipeline(d, &module, &cells_layout, "sky_space_cells_fs", &[wgpu::TextureFormat::Rgba8Unorm]),
                nodes_bind: d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("fragment sky: space nodes"),
                    layout: &with_tables,
                    entries: &table_entries,
                }),
                cells_bind: d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("fragment sky: space cells"),
                    layout: &cells_layout,
                    entries: &cells_entries,
                }),
                views,
                cubic: depth_pipeline(d, &module, &space_pixels_layout, ("full_screen_cubic_vs", "sky_space_cubic_fs"), image_format, equal),
                exact: depth_pipeline(d, &module, &space_pixels_layout, ("full_screen_exact_vs", "sky_space_exact_fs"), image_format, equal),
                depth: gpu
                    .device
                    .create_texture(&wgpu::TextureDescriptor {
                        label: Some("fragment sky: marks of the pixels from space"),
                        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: SPACE_DEPTH,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                        view_formats: &[],
                    })
                    .create_view(&Default::default()),
                built: AtomicBool::new(false),
                draws: AtomicU32::new(0),
            }
        });
        let image = target(gpu, "fragment sky: image", [w, h, 1], image_format);
        let image_view = image.create_view(&Default::default());
        let mut entries = table_entries.to_vec();
        let (pixels, layout) = if let Some(space) = &space_table {
            entries.extend(
                [7, 8, 9]
                    .into_iter()
                    .zip(&space.views)
                    .map(|(binding, v)| wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(v) }),
            );
            let p = depth_pipeline(
                d,
                &module,
                &space_pixels_layout,
                ("full_screen_vs", "sky_from_space_table_fs"),
                image_format,
                (wgpu::CompareFunction::Always, true),
            );
            (p, &space_pixels_layout)
        } else {
            let fs = if table { "sky_from_view_table_fs" } else { "sky_fused_fs" };
            entries.push(wgpu::BindGroupEntry { binding: 5, resource: wgpu::BindingResource::TextureView(&view_array) });
            entries.push(wgpu::BindGroupEntry { binding: 6, resource: wgpu::BindingResource::Sampler(&sampler) });
            (pipeline(d, &module, &with_view_table, fs, &[image_format]), &with_view_table)
        };
        let pixels_bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment sky: pixels"),
            layout,
            entries: &entries,
        });
        Ok(FragmentSky {
            gpu: gpu.clone(),
            width: w,
            height: h,
            params,
            params_buffer,
            inputs: (*atm, *sun, *s),
            pixels,
            pixels_bind,
            view_table,
            space_table,
            image,
            image_view,
        })
    }

    /// Moves the camera, as [`super::SkyRenderer::set_camera`]: the parameters rewritten, the
    /// table of view directions drawn again with the next frame if the camera moved (not if it
    /// only turned); an error where the image size changed or the camera crossed the top of
    /// the atmosphere, the renderer unchanged.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        crate::view::same_size(cam, (self.width, self.height))?;
        let (atm, sun, s) = &self.inputs;
        let mut params = sky_params(cam, atm, sun, s, SkyPipeline::Fused);
        params.space_cell = 0;
        [params.space_azimuths, params.space_rows] = [self.params.space_azimuths, self.params.space_rows];
        if params.spheres != self.params.spheres || (params.view_azimuths > 0) != self.view_table.is_some() {
            return Err(
                "the camera crossed the top of the atmosphere (planes and spheres): build a new renderer".into()
            );
        }
        if params.cam_p != self.params.cam_p {
            if let Some(v) = &self.view_table {
                v.built.store(false, Ordering::Relaxed);
            }
            if let Some(t) = &self.space_table {
                t.built.store(false, Ordering::Relaxed);
            }
        }
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&params));
        self.params = params;
        Ok(())
    }

    /// Whether the pixels read a table of view directions (else each integrates its own).
    pub fn has_view_table(&self) -> bool {
        self.view_table.is_some()
    }

    /// Whether the pixels from space read the table of rays (else each integrates its own).
    pub fn has_space_table(&self) -> bool {
        self.space_table.is_some()
    }

    /// How many times the table of rays from space has been drawn (0 without one).
    pub fn space_table_draws(&self) -> u32 {
        self.space_table.as_ref().map_or(0, |t| t.draws.load(Ordering::Relaxed))
    }

    /// The image's size (pixels).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Records a frame into `enc`: the table of view directions where the camera moved, then
    /// the pixels into [`FragmentSky::image_view`].
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        self.encode_view_table(enc);
        match &self.space_table {
            Some(t) => draw_space_pixels(enc, &self.image_view, t, &self.pixels, &self.pixels_bind),
            None => draw(enc, "fragment sky: pixels", &[&self.image_view], &self.pixels, &self.pixels_bind),
        }
    }

    /// Draws a frame and waits; its wall-clock time (ms) from submission to completion (the
    /// table of view directions included where the camera moved). Native only: a page must
    /// not block.
    pub fn frame(&self) -> Option<f64> {
        crate::passes::timed(&self.gpu, "fragment sky", |enc| self.encode(enc))
    }

    /// Draws the table of view directions (from space, the table of rays) again and waits; its
    /// wall-clock time (ms). None without a table (from space on a device that cannot draw
    /// into rgba32float: every pixel integrates).
    pub fn build_view_table(&self) -> Option<f64> {
        if let Some(t) = &self.space_table {
            t.built.store(false, Ordering::Relaxed);
        } else {
            self.view_table.as_ref()?.built.store(false, Ordering::Relaxed);
        }
        crate::passes::timed(&self.gpu, "fragment sky: view table", |enc| self.encode_view_table(enc))
    }

    /// Records the table's draws if the camera moved since they were last drawn.
    fn encode_view_table(&self, enc: &mut wgpu::CommandEncoder) {
        if let Some(t) = self.space_table.as_ref().filter(|t| !t.built.load(Ordering::Relaxed)) {
            let v = &t.views;
            draw(enc, "fragment sky: space nodes", &[&v[0], &v[1]], &t.nodes, &t.nodes_bind);
            draw(enc, "fragment sky: space cells", &[&v[2]], &t.cells, &t.cells_bind);
            t.built.store(true, Ordering::Relaxed);
            t.draws.fetch_add(1, Ordering::Relaxed);
        }
        if let Some(v) = self.view_table.as_ref().filter(|v| !v.built.load(Ordering::Relaxed)) {
            let l = &v.layers;
            draw(enc, "fragment sky: view table, sky half", &[&l[0], &l[1], &l[2]], &v.pipelines[0], &v.bind);
            draw(enc, "fragment sky: view table, ground half", &[&l[3], &l[4], &l[5]], &v.pipelines[1], &v.bind);
            v.built.store(true, Ordering::Relaxed);
            v.draws.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Encodes and submits a frame without waiting for it.
    pub fn submit(&self) {
        let mut enc =
            self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fragment sky") });
        self.encode(&mut enc);
        self.gpu.queue.submit([enc.finish()]);
    }

    /// The HDR image the last frame drew (radiance in W m⁻² sr⁻¹ per channel, as the other
    /// renderers'), for [`crate::display::DisplayPass::draw_texture`].
    pub fn image_view(&self) -> &wgpu::TextureView {
        &self.image_view
    }

    /// The image texture's format: rgba32float where the device draws into it, else
    /// rgba16float (relative rounding up to 2^-11).
    pub fn image_format(&self) -> wgpu::TextureFormat {
        self.image.format()
    }

    /// How many times the table of view directions has been drawn (0 without one).
    pub fn view_table_draws(&self) -> u32 {
        self.view_table.as_ref().map_or(0, |v| v.draws.load(Ordering::Relaxed))
    }

    /// Texels of the table of view directions (azimuths, rows per half); None without one.
    pub fn view_table_size(&self) -> Option<[u32; 2]> {
        self.view_table.as_ref().map(|v| v.size)
    }

    /// The last frame's image, read back (blocks; not on the web).
    pub fn image(&self) -> HdrImage {
        crate::passes::texture_image(&self.gpu, &self.image)
    }
}
