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
//! - from space, the table of rays and the pixels in three draws (`sky::fragment_space`,
//!   `sky/textures.wgsl`).
//!
//! Limits:
//! no planes pipeline (dual-source blending), no light beams (their passes need storage
//! buffers); the device must draw into rgba16float textures (WebGL2's `EXT_color_buffer_float`
//! or `EXT_color_buffer_half_float`, which the browsers offer).
//!
//! Tested against the compute path and the CPU reference (`tests/sky.rs`,
//! `fragment_sky_against_the_compute_path_and_the_reference`).
//!
//! Uses: `passes`, `sky`, `sky::fragment_draw`, `sky::fragment_space`, `sky::params`,
//! `sky::stages`, `stats`, `view`; used by: `sky`.

use super::fragment_draw::{draw, pipeline, renderable, target};
use super::fragment_space::{self, SpaceTable};
use super::params::{sky_params, SkyParams};
use super::stages::{check_sun_direction, drag_size, dragged_params, sky_fragment_source, turned_about_zenith};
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
    /// Whether it holds a dragged sun's table (`stages::drag_size`'s texels): the next frame
    /// without a move draws it in full.
    dragged: AtomicBool,
    /// Times the table was drawn.
    draws: AtomicU32,
}

/// A prepared sky drawn by fragment shaders; [`FragmentSky::encode`] records a frame.
pub struct FragmentSky {
    gpu: Gpu,
    width: u32,
    height: u32,
    params: SkyParams,
    params_buffer: wgpu::Buffer,
    /// The camera as last set (its position decides what a moved sun keeps).
    camera: Camera,
    inputs: (Atmosphere, Sun, SkySettings),
    pixels: wgpu::RenderPipeline,
    pixels_bind: wgpu::BindGroup,
    view_table: Option<ViewTable>,
    space_table: Option<SpaceTable>,
    image: wgpu::Texture,
    image_view: wgpu::TextureView,
}

/// The sky's parameters on this path: from space the nodes are the table of rays or nothing
/// (no storage for a list of the pixels' grid), and the table only where `space_table` (its
/// targets are rgba32float, which the device must draw into).
fn fragment_params(cam: &Camera, (atm, sun, s): (&Atmosphere, &Sun, &SkySettings), space_table: bool) -> SkyParams {
    let mut params = sky_params(cam, atm, sun, s, SkyPipeline::Fused);
    params.space_cell = 0;
    if !space_table {
        (params.space_azimuths, params.space_rows) = (0, 0);
    }
    params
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
        let params = fragment_params(cam, (atm, sun, s), renderable(gpu, fragment_space::SPACE_FORMAT));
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
            draw(&mut enc, "fragment sky: column densities", &[&columns_view], &p, &bind, None);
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
                dragged: AtomicBool::new(false),
                draws: AtomicU32::new(0),
            }
        });

        let image_format = if renderable(gpu, wgpu::TextureFormat::Rgba32Float) {
            wgpu::TextureFormat::Rgba32Float
        } else {
            VIEW_FORMAT
        };
        let space_layouts = fragment_space::layouts(d);
        let space_table = (params.space_azimuths > 0).then(|| {
            let tables = (&with_tables, &space_layouts);
            SpaceTable::new(gpu, &module, tables, &params, &table_entries, (image_format, (w, h)))
        });
        let image = target(gpu, "fragment sky: image", [w, h, 1], image_format);
        let image_view = image.create_view(&Default::default());
        let mut entries = table_entries.to_vec();
        let (pixels, layout) = if let Some(space) = &space_table {
            entries.extend(space.bind_entries());
            (fragment_space::first_draw(d, &module, &space_layouts, image_format), &space_layouts.pixels)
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
            camera: *cam,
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
        let params = fragment_params(cam, (atm, sun, s), self.space_table.is_some());
        if params.spheres != self.params.spheres || (params.view_azimuths > 0) != self.view_table.is_some() {
            return Err(
                "the camera crossed the top of the atmosphere (planes and spheres): build a new renderer".into()
            );
        }
        // A dragged sun's smaller table is drawn again in full, as after a move.
        let dragged = self.view_table.as_ref().is_some_and(|v| v.dragged.swap(false, Ordering::Relaxed))
            | self.space_table.as_ref().is_some_and(|t| t.dragged.swap(false, Ordering::Relaxed));
        if params.cam_p != self.params.cam_p || dragged {
            if let Some(v) = &self.view_table {
                v.built.store(false, Ordering::Relaxed);
            }
            if let Some(t) = &self.space_table {
                t.invalidate();
            }
        }
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&params));
        self.params = params;
        self.camera = *cam;
        Ok(())
    }

    /// Moves the sun, as [`super::SkyRenderer::set_sun`] does for the compute path: the
    /// parameters rewritten and nothing built. What depends on the sun, the table of view
    /// directions or from space the table of rays, is drawn again with the next frame as a
    /// dragged sun's, the compute path's smaller table (`stages::drag_size` and `drag_slabs`;
    /// from space `space_drag_size`, `space_drag_spheres` and the looser tests of
    /// `space_dragged`) in a corner of its textures, and in full with the first frame after
    /// it without a move; the column densities and multiple scattering's table (over the sun's
    /// zenith angle) are kept. A sun that only turned about the camera's zenith keeps the
    /// tables: both count their azimuths from the sun's side. An error, nothing changed, for a
    /// direction that is not a unit vector.
    pub fn set_sun(&mut self, sun: &Sun) -> Result<(), String> {
        check_sun_direction(sun)?;
        let (atm, old, s) = &mut self.inputs;
        if *sun == *old {
            return Ok(());
        }
        let turned_only = turned_about_zenith(old, sun, (self.camera.position - atm.center()).normalize());
        *old = *sun;
        let params = fragment_params(&self.camera, (atm, sun, s), self.space_table.is_some());
        let (mut view, mut space) = (false, false);
        if let Some(v) = &self.view_table {
            if !turned_only {
                v.built.store(false, Ordering::Relaxed);
                v.dragged.store(true, Ordering::Relaxed);
            }
            view = v.dragged.load(Ordering::Relaxed);
        }
        if let Some(t) = &self.space_table {
            if !turned_only {
                t.invalidate();
                t.dragged.store(true, Ordering::Relaxed);
            }
            space = t.dragged.load(Ordering::Relaxed);
        }
        // What the buffer holds: the full table's sizes, or a dragged sun's.
        let written = dragged_params(&params, view, space);
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&written));
        self.params = params;
        Ok(())
    }

    /// Whether the sky holds a dragged sun's smaller table ([`FragmentSky::set_sun`]): the next
    /// frame without a move draws the full one, as [`super::SkyRenderer::is_dragged`].
    pub fn is_dragged(&self) -> bool {
        self.view_table.as_ref().is_some_and(|v| v.dragged.load(Ordering::Relaxed))
            || self.space_table.as_ref().is_some_and(|t| t.dragged.load(Ordering::Relaxed))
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
        self.space_table.as_ref().map_or(0, |t| t.draws())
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
            Some(t) => t.draw_pixels(enc, &self.image_view, &self.pixels, &self.pixels_bind),
            None => draw(enc, "fragment sky: pixels", &[&self.image_view], &self.pixels, &self.pixels_bind, None),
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
            t.invalidate();
        } else {
            self.view_table.as_ref()?.built.store(false, Ordering::Relaxed);
        }
        crate::passes::timed(&self.gpu, "fragment sky: view table", |enc| self.encode_view_table(enc))
    }

    /// Records the table's draws if the camera or the sun moved since they were last drawn (a
    /// dragged sun's smaller table where the sun moved, then the full one).
    fn encode_view_table(&self, enc: &mut wgpu::CommandEncoder) {
        // The first frame after a dragged sun's without a move: the full table.
        let view_dragged = |v: &ViewTable| v.built.load(Ordering::Relaxed) && v.dragged.load(Ordering::Relaxed);
        let built_dragged = self.view_table.as_ref().is_some_and(view_dragged)
            || self.space_table.as_ref().is_some_and(|t| t.is_built() && t.dragged.load(Ordering::Relaxed));
        if built_dragged {
            self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
            if let Some(v) = &self.view_table {
                v.dragged.store(false, Ordering::Relaxed);
                v.built.store(false, Ordering::Relaxed);
            }
            if let Some(t) = &self.space_table {
                t.dragged.store(false, Ordering::Relaxed);
                t.invalidate();
            }
        }
        if let Some(t) = &self.space_table {
            t.encode_table(enc);
        }
        if let Some(v) = self.view_table.as_ref().filter(|v| !v.built.load(Ordering::Relaxed)) {
            let l = &v.layers;
            let within = v.dragged.load(Ordering::Relaxed).then(|| drag_size(v.size));
            let halves = [("fragment sky: view table, sky half", 0), ("fragment sky: view table, ground half", 1)];
            for (label, k) in halves {
                let layers = [&l[3 * k], &l[3 * k + 1], &l[3 * k + 2]];
                draw(enc, label, &layers, &v.pipelines[k], &v.bind, within);
            }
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
