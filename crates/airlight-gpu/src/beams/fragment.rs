//! The light beams drawn by fragment shaders, for devices without compute shaders or storage
//! buffers (WebGL2, where the web page falls back to it): `raymarch`'s mathematics (the same
//! WGSL: `raymarch/raymarch.wgsl` over `beams.wgsl`, `lookups.wgsl`, `surfaces.wgsl`,
//! `occluders.wgsl`) with what the compute passes read from storage buffers read from uniform
//! arrays and textures instead.
//!
//! How the WGSL is turned (`fragment_source`): the lights and shadow faces become uniform
//! arrays of at most [`MAX_LIGHTS`] and [`MAX_FACES`] records, indexed as before; the light
//! maps' texels, the BVH's nodes and its primitives become `u32` textures read through
//! accessors (`beams/fragment_data.wgsl`, `beams/fragment_occluders.wgsl`: the records' bytes
//! as uploaded, so nothing is converted); the compute entry points and what only they bind
//! are cut. The passes: the shadow faces (raster, as on every device), the camera pass
//! rasterised (`surfaces.wgsl`'s `vs`/`fs`, the paper's way; surface shadows by exact rays
//! through the BVH, as the reference), then the march as a full-screen fragment shader
//! (`beams/fragment_kernel.wgsl`) into an HDR image texture, which
//! [`crate::display::DisplayPass::draw_texture`] shows or [`FragmentBeams::image`] reads back.
//!
//! Limits: raymarch only (dobashi2002's passes need its q table, built by a compute pass, and
//! per-slab buffers), no sky behind the scene (sun shafts), no light beams from more than
//! [`MAX_LIGHTS`] lights or [`MAX_FACES`] shadow faces; the device must draw into rgba32float
//! and r32float (WebGL2's `EXT_color_buffer_float`).
//!
//! Tested against the compute path (`tests/beams.rs`, `fragment_beams_match_the_compute_raymarch`).
//!
//! Uses: `beams`, `beams::camera_pass`, `beams::methods::raymarch`, `beams::resources`,
//! `beams::scattering`, `gpu_scene`, `gpu_scene::occluders`, `passes`, `shader`, `shadow_maps`,
//! `stats`, `view`; used by: `beams`.

use super::camera_pass::{shader_library, CameraUniform};
use super::resources::{air_params, medium_params, padded};
use super::scattering::Params;
use super::Settings;
use crate::gpu_scene::GpuScene;
use crate::shader::v4;
use crate::shadow_maps::ShadowMaps;
use crate::view::{view_fields, ViewInputs};
use crate::Gpu;
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;
use wgpu::util::DeviceExt;

/// Most lights a scene may have here (the lights' uniform array).
pub const MAX_LIGHTS: usize = 16;
/// Most shadow faces (six per point light, one or six per spot, one per directional).
pub const MAX_FACES: usize = 96;
/// Texels per row of the data textures (`DATA_WIDTH` in `beams/fragment_data.wgsl`).
const DATA_WIDTH: usize = 1024;

/// `name[expr]` written `func(expr)` throughout `src`, the brackets matched (`name` whole).
fn index_to_call(src: &str, name: &str, func: &str) -> String {
    let pattern = format!("{name}[");
    let mut out = String::with_capacity(src.len());
    let mut rest = src;
    while let Some(i) = rest.find(&pattern) {
        let whole = rest[..i].chars().last().is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        if !whole {
            out.push_str(&rest[..i + pattern.len()]);
            rest = &rest[i + pattern.len()..];
            continue;
        }
        out.push_str(&rest[..i]);
        out.push_str(func);
        out.push('(');
        let body = &rest[i + pattern.len()..];
        let mut depth = 1;
        let end = body
            .char_indices()
            .find(|&(_, c)| {
                match c {
                    '[' => depth += 1,
                    ']' => depth -= 1,
                    _ => {}
                }
                depth == 0
            })
            .map(|(k, _)| k)
            .expect("an index's brackets close");
        out.push_str(&body[..end]);
        out.push(')');
        rest = &body[end + 1..];
    }
    out.push_str(rest);
    out
}

/// The fragment passes' form of a beams module's WGSL (see the module's doc).
pub(crate) fn fragment_source(src: &str) -> String {
    // The compute entry points and their outputs: cut where each begins.
    let mut src = src.to_string();
    for marker in ["// A primitive's surface (occluders.rs's GpuMaterial)", "// The compute entry point"] {
        if let Some(i) = src.find(marker) {
            src.truncate(i);
        }
    }
    let mut out = String::with_capacity(src.len());
    for line in src.lines() {
        if let Some(decl) = line.find("var<storage") {
            // The lights and faces as uniform arrays; every other storage binding is read
            // through an accessor (or only by the compute entry points) and dropped.
            let binding = &line[..decl];
            if line.contains(" lights: array<Light>") {
                out.push_str(&format!("{binding}var<uniform> lights: array<Light, {MAX_LIGHTS}>;\n"));
            } else if line.contains(" faces: array<Face>") {
                out.push_str(&format!("{binding}var<uniform> faces: array<Face, {MAX_FACES}>;\n"));
            }
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    let out = out
        .replace("arrayLength(&bvh_nodes)", "bvh_len()")
        .replace("arrayLength(&occluders)", "occluder_len()")
        .replace("background_image[pixel.y * params.width + pixel.x]", "params.background");
    let out = index_to_call(&out, "map_texels", "map_texels_at");
    let out = index_to_call(&out, "bvh_nodes", "bvh_node");
    index_to_call(&out, "occluders", "occluder")
}

/// `records` as a u32 texture of [`DATA_WIDTH`] texels a row (at least one texel).
fn data_texture(gpu: &Gpu, label: &str, records: &[u8]) -> wgpu::Texture {
    let texels = records.len().div_ceil(16).max(1);
    let rows = texels.div_ceil(DATA_WIDTH);
    let mut bytes = records.to_vec();
    bytes.resize(rows * DATA_WIDTH * 16, 0);
    gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: DATA_WIDTH as u32, height: rows as u32, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Uint,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &bytes,
    )
}

/// A 2D texture of `size` that a pass draws into and the next reads.
fn target(gpu: &Gpu, label: &str, (w, h): (u32, u32), format: wgpu::TextureFormat) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// A prepared scene of light beams drawn by fragment shaders; [`FragmentBeams::encode`] records
/// a frame.
pub struct FragmentBeams {
    gpu: Gpu,
    camera: Camera,
    view_inputs: ViewInputs,
    camera_uniform: CameraUniform,
    camera_buffer: wgpu::Buffer,
    params: Params,
    params_buffer: wgpu::Buffer,
    vertices: wgpu::Buffer,
    n_vertices: u32,
    camera_pass: (wgpu::RenderPipeline, wgpu::BindGroup, wgpu::BindGroup),
    kernel: (wgpu::RenderPipeline, wgpu::BindGroup, wgpu::BindGroup),
    surface: wgpu::TextureView,
    hit: wgpu::TextureView,
    depth: wgpu::TextureView,
    image: wgpu::TextureView,
    image_texture: wgpu::Texture,
    _shadows: ShadowMaps,
}

impl FragmentBeams {
    /// Uploads `scene`, renders its shadow faces and prepares the passes of raymarch with
    /// `steps` steps (at the steps' middles) at the knobs of `s` that apply (shadow resolution,
    /// the surface's shadow test). An error for a scene with a sky (sun shafts), more lights or
    /// faces than the uniform arrays hold, or a device that cannot draw into float textures.
    ///
    /// The camera pass is always rasterised: `s.traced_camera_rays` is not read (tracing the
    /// camera's rays through the BVH is a compute pass), so `Settings::default()`'s `true` draws
    /// as `false` would. Its surfaces then differ from the reference's at silhouette edges, as
    /// the compute path's rasterised pass does (`traced_camera_rays: false`).
    pub fn new(gpu: &Gpu, scene: &Scene, s: &Settings, steps: u32) -> Result<FragmentBeams, String> {
        if scene.atmosphere.is_some() {
            return Err("the fragment passes draw light beams without a sky (sun shafts need compute)".into());
        }
        for f in [wgpu::TextureFormat::Rgba32Float, wgpu::TextureFormat::R32Float] {
            let usages = gpu.adapter.get_texture_format_features(f).allowed_usages;
            if !usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
                return Err(format!(
                    "{} cannot draw into {f:?} textures, which the beams' fragment passes need \
                     (on WebGL2: EXT_color_buffer_float)",
                    gpu.adapter_name()
                ));
            }
        }
        let d = &gpu.device;
        let cam = scene.camera;
        let size = (cam.width, cam.height);
        let (gs, _) = GpuScene::with_geometry_extent(scene);
        if gs.lights.len() > MAX_LIGHTS {
            return Err(format!("{} lights; the fragment passes draw at most {MAX_LIGHTS}", gs.lights.len()));
        }
        let view_inputs = ViewInputs::of(scene, (gs.extent_min, gs.extent_max));
        let init = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let vertex_bytes: Vec<u8> =
            if gs.vertices.is_empty() { vec![0; 80] } else { bytemuck::cast_slice(&gs.vertices).to_vec() };
        let vertices = init("fragment beams: vertices", &vertex_bytes, wgpu::BufferUsages::VERTEX);
        let shadows = ShadowMaps::render(gpu, &gs, &vertices, s.shadow_resolution);
        if shadows.faces.len() > MAX_FACES {
            return Err(format!("{} shadow faces; the fragment passes hold at most {MAX_FACES}", shadows.faces.len()));
        }
        let uniform = wgpu::BufferUsages::UNIFORM;
        let lights = init("fragment beams: lights", &padded(&gs.lights, MAX_LIGHTS), uniform);
        let faces = init("fragment beams: shadow faces", &padded(&shadows.faces, MAX_FACES), uniform);
        let medium = init("fragment beams: medium", bytemuck::bytes_of(&medium_params(scene)), uniform);
        let air = init("fragment beams: air", bytemuck::bytes_of(&air_params(scene)), uniform);
        let (nodes, prims) = crate::gpu_scene::occluders::records(&scene.geometry());
        let lengths = init(
            "fragment beams: data lengths",
            bytemuck::cast_slice(&[nodes.len() as u32, prims.len() as u32, 0, 0]),
            uniform,
        );
        let maps = data_texture(gpu, "fragment beams: light maps", bytemuck::cast_slice(&gs.map_texels));
        let bvh = data_texture(gpu, "fragment beams: BVH nodes", bytemuck::cast_slice(&nodes));
        let occluders = data_texture(gpu, "fragment beams: BVH primitives", bytemuck::cast_slice(&prims));
        let [maps, bvh, occluders] = [maps, bvh, occluders].map(|t| t.create_view(&Default::default()));

        let view = view_fields(&cam, &view_inputs);
        let mut camera_uniform = CameraUniform {
            n_lights: gs.lights.len() as u32,
            surface_bias: s.surface_bias,
            normal_offset: s.normal_offset,
            ray_offset: if s.traced_surface_shadows { (1e-6 * (1.0 + gs.diagonal())) as f32 } else { 0.0 },
            width: size.0,
            height: size.1,
            ..bytemuck::Zeroable::zeroed()
        };
        camera_uniform.set_view(&view);
        let camera_buffer =
            init("fragment beams: camera", bytemuck::bytes_of(&camera_uniform), uniform | wgpu::BufferUsages::COPY_DST);
        let mut params = Params {
            background: v4(scene.background),
            width: size.0,
            height: size.1,
            n_planes: steps.max(1),
            n_lights: gs.lights.len() as u32,
            ..bytemuck::Zeroable::zeroed()
        };
        params.set_view(&view);
        let params_buffer =
            init("fragment beams: params", bytemuck::bytes_of(&params), uniform | wgpu::BufferUsages::COPY_DST);

        let view_of = |t: wgpu::Texture| t.create_view(&Default::default());
        let surface = view_of(target(gpu, "fragment beams: surface radiance", size, wgpu::TextureFormat::Rgba32Float));
        let hit = view_of(target(gpu, "fragment beams: hit distance", size, wgpu::TextureFormat::R32Float));
        let depth = view_of(target(gpu, "fragment beams: camera depth", size, wgpu::TextureFormat::Depth32Float));
        let image_texture = target(gpu, "fragment beams: image", size, wgpu::TextureFormat::Rgba32Float);
        let image = view_of(image_texture.clone());

        let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
        let tex = wgpu::BindingResource::TextureView;
        // A module of the fragment passes: `parts` after the shared library, rewritten
        // (fragment_source), then the data bindings and `tail`.
        let module = |label: &str, parts: [&str; 2], tail: &str| {
            let body = fragment_source(&format!("{}\n{}\n{}", shader_library(), parts[0], parts[1]));
            crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(
                    format!("{body}\n{}\n{tail}", include_str!("fragment_data.wgsl")).into(),
                ),
            })
        };
        // The camera pass: surfaces.wgsl's raster entry points.
        let camera_module = module(
            "surfaces.wgsl (fragment passes)",
            [crate::shader::OCCLUDERS, include_str!("surfaces.wgsl")],
            include_str!("fragment_occluders.wgsl"),
        );
        let camera_pipeline = super::camera_pass::raster_pipeline(d, &camera_module);
        let camera_bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment beams: camera pass"),
            layout: &camera_pipeline.get_bind_group_layout(0),
            entries: &[
                entry(0, camera_buffer.as_entire_binding()),
                entry(1, lights.as_entire_binding()),
                entry(2, faces.as_entire_binding()),
                entry(4, tex(&shadows.view)),
                entry(5, medium.as_entire_binding()),
            ],
        });
        let camera_data = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment beams: camera pass data"),
            layout: &camera_pipeline.get_bind_group_layout(1),
            entries: &[
                entry(0, lengths.as_entire_binding()),
                entry(1, tex(&maps)),
                entry(2, tex(&bvh)),
                entry(3, tex(&occluders)),
            ],
        });
        // The march, a full-screen fragment shader.
        let kernel_module = module(
            "raymarch.wgsl (fragment passes)",
            [super::scattering::KERNEL_LIBRARY, super::methods::raymarch::SHADER],
            &format!("{}\n{}", crate::shader::FULL_SCREEN, include_str!("fragment_kernel.wgsl")),
        );
        let kernel_pipeline = crate::passes::fullscreen_pipeline(
            d,
            &kernel_module,
            "fragment beams: raymarch",
            ("full_screen_vs", "render_fs"),
            wgpu::TextureFormat::Rgba32Float,
            None,
        );
        let kernel_bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment beams: raymarch"),
            layout: &kernel_pipeline.get_bind_group_layout(0),
            entries: &[
                entry(0, params_buffer.as_entire_binding()),
                entry(1, medium.as_entire_binding()),
                entry(2, lights.as_entire_binding()),
                entry(3, faces.as_entire_binding()),
                entry(6, tex(&shadows.view)),
                entry(7, tex(&surface)),
                entry(8, tex(&hit)),
                entry(16, air.as_entire_binding()),
            ],
        });
        let kernel_data = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fragment beams: raymarch data"),
            layout: &kernel_pipeline.get_bind_group_layout(1),
            // The march reads the light maps only (no BVH: its shadows are the maps').
            entries: &[entry(1, tex(&maps))],
        });
        Ok(FragmentBeams {
            gpu: gpu.clone(),
            camera: cam,
            view_inputs,
            camera_uniform,
            camera_buffer,
            params,
            params_buffer,
            n_vertices: gs.vertices.len() as u32,
            vertices,
            camera_pass: (camera_pipeline, camera_bind, camera_data),
            kernel: (kernel_pipeline, kernel_bind, kernel_data),
            surface,
            hit,
            depth,
            image,
            image_texture,
            _shadows: shadows,
        })
    }

    /// Moves the camera: two uniforms rewritten, nothing built. The image size must stay.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        crate::view::same_size(cam, (self.camera.width, self.camera.height))?;
        let view = view_fields(cam, &self.view_inputs);
        self.camera_uniform.set_view(&view);
        self.params.set_view(&view);
        self.gpu.queue.write_buffer(&self.camera_buffer, 0, bytemuck::bytes_of(&self.camera_uniform));
        self.gpu.queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
        self.camera = *cam;
        Ok(())
    }

    /// The image's size (pixels).
    pub fn size(&self) -> (u32, u32) {
        (self.camera.width, self.camera.height)
    }

    /// Records a frame into `enc`: the camera pass, then the march into
    /// [`FragmentBeams::image_view`].
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder) {
        {
            let targets = (&self.surface, &self.hit, &self.depth);
            let mut pass = super::camera_pass::raster_pass(enc, "fragment beams: camera pass", targets, None);
            if self.n_vertices > 0 {
                let (pipeline, bind, data) = &self.camera_pass;
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.set_bind_group(1, data, &[]);
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.draw(0..self.n_vertices, 0..1);
            }
        }
        let mut pass = crate::passes::clear_pass(enc, &self.image, "fragment beams: raymarch", None);
        let (pipeline, bind, data) = &self.kernel;
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.set_bind_group(1, data, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Encodes and submits a frame without waiting for it.
    pub fn submit(&self) {
        let mut enc =
            self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fragment beams") });
        self.encode(&mut enc);
        self.gpu.queue.submit([enc.finish()]);
    }

    /// The HDR image the last frame drew (W m⁻² sr⁻¹, rgba32float).
    pub fn image_view(&self) -> &wgpu::TextureView {
        &self.image
    }

    /// The last frame's image, read back (blocks; not on the web).
    pub fn image(&self) -> HdrImage {
        crate::passes::texture_image(&self.gpu, &self.image_texture)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_become_calls_with_their_brackets_matched() {
        let src = "let a = map_texels[u32(b[2] + c)].xyz; let q = my_map_texels[3]; map_texels[0];";
        assert_eq!(
            index_to_call(src, "map_texels", "map_texels_at"),
            "let a = map_texels_at(u32(b[2] + c)).xyz; let q = my_map_texels[3]; map_texels_at(0);"
        );
    }

    /// The rewritten modules hold no storage binding and no compute entry point, and they parse.
    #[test]
    fn the_fragment_source_has_no_storage_and_parses() {
        let camera = format!("{}\n{}\n{}", shader_library(), crate::shader::OCCLUDERS, include_str!("surfaces.wgsl"));
        let kernel = format!(
            "{}\n{}\n{}",
            shader_library(),
            crate::beams::scattering::KERNEL_LIBRARY,
            crate::beams::methods::raymarch::SHADER
        );
        let kernel_tail = format!("{}\n{}", crate::shader::FULL_SCREEN, include_str!("fragment_kernel.wgsl"));
        for (src, tail) in [(camera, include_str!("fragment_occluders.wgsl")), (kernel, kernel_tail.as_str())] {
            let out = format!("{}\n{}\n{tail}", fragment_source(&src), include_str!("fragment_data.wgsl"));
            assert!(!out.contains("var<storage") && !out.contains("@compute"), "{out}");
            let module = naga::front::wgsl::parse_str(&out).unwrap_or_else(|e| panic!("{}", e.emit_to_string(&out)));
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
                .validate(&module)
                .unwrap_or_else(|e| panic!("{e:?}"));
        }
    }
}
