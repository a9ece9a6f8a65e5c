//! [`Embedded`]: the renderers of a scene over a host's frame, the host pass
//! (`host_input.wgsl`) and the composite (`composite.wgsl`); see the [module documentation](super).
//!
//! Uses the beams and the sky (`crate::beams`, `crate::sky`), the budget and the frame's pass
//! helpers; used by hosts through `crate::embed`.
//!
//! Uses: `beams`, `beams::methods::dobashi2002::quality`, `budget`, `embed`, `passes`, `shader`,
//! `sky`, `stats`; used by: `embed`.

use super::{check_camera, EmbedError, HostCamera, HostImage, Options};
use crate::beams::{Kernel, Renderer};
use crate::sky::{SkyPipeline, SkyRenderer};
use crate::Gpu;
use airlight_core::scene::Scene;

/// The renderers of a scene over the host's frame.
// One per view, moved rarely: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
enum Layers {
    /// Beams, whose background is the host's colour where it drew nothing.
    Beams(Renderer),
    /// The sky alone, behind the host's geometry.
    Sky(SkyRenderer),
    /// The sky, then the beams of the sun under it (the host's geometry under the air).
    Shafts(SkyRenderer, Renderer),
}

/// The host pass's uniform (`host_input.wgsl`'s `Host`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct HostUniform {
    world_from_clip: [[f32; 4]; 4],
    position: [f32; 4],
    width: u32,
    height: u32,
    far_depth: f32,
    _p: u32,
}

/// The composite's uniform (`composite.wgsl`'s `Composite`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CompositeUniform {
    stride: u32,
    sky_only: u32,
    far_depth: f32,
    _p: u32,
}

/// airlight drawn into a host's frame: see the [module documentation](crate::embed).
pub struct Embedded {
    gpu: Gpu,
    /// The scene as given, with the host's camera, for the rebuilds a camera may need.
    scene: Scene,
    options: Options,
    camera: HostCamera,
    layers: Layers,
    /// The host's colour where it drew nothing, per pixel (the beams' background).
    background: wgpu::Buffer,
    host_pipeline: wgpu::ComputePipeline,
    host_layout: wgpu::BindGroupLayout,
    host_uniform: wgpu::Buffer,
    composite_pipeline: wgpu::RenderPipeline,
    composite_layout: wgpu::BindGroupLayout,
    composite_uniform: wgpu::Buffer,
}

impl Embedded {
    /// Builds the tables, shadow faces and pipelines of `scene` seen by `camera` (its own
    /// `[camera]` is ignored). An error where the scene has neither lights nor an atmosphere,
    /// where the camera is not a valid perspective, or where the host's device refuses what
    /// airlight needs (nothing is left half-built).
    pub fn new(gpu: &Gpu, scene: &Scene, camera: &HostCamera, options: &Options) -> Result<Embedded, EmbedError> {
        check_camera(camera)?;
        if scene.lights.is_empty() && scene.atmosphere.is_none() {
            return Err(EmbedError::Scene(
                "it has no lights and no atmosphere: nothing to add to the host's frame".into(),
            ));
        }
        gpu.check_limits().map_err(EmbedError::Device)?;
        let mut scene = scene.clone();
        scene.camera = camera.camera;
        crate::budget::check(gpu, &scene, options.quality.settings().shadow_resolution).map_err(EmbedError::Device)?;
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let built = Self::build(gpu, scene, camera, options);
        match pop(scope) {
            Some(e) => Err(EmbedError::Device(e)),
            None => built,
        }
    }

    fn build(gpu: &Gpu, scene: Scene, camera: &HostCamera, options: &Options) -> Result<Embedded, EmbedError> {
        let d = &gpu.device;
        let (w, h) = (camera.camera.width, camera.camera.height);
        let background = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("embed: host background"),
            size: w as u64 * h as u64 * 16,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let layers = layers(gpu, &scene, options, &background)?;
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("embed/host_input.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("host_input.wgsl").into()),
        });
        let host_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("embed: host pass"),
            entries: &[
                buffer_entry(0, wgpu::ShaderStages::COMPUTE, wgpu::BufferBindingType::Uniform),
                texture_entry(1, wgpu::ShaderStages::COMPUTE, wgpu::TextureSampleType::Float { filterable: false }),
                texture_entry(2, wgpu::ShaderStages::COMPUTE, wgpu::TextureSampleType::Depth),
                storage_texture_entry(3, wgpu::TextureFormat::Rgba32Float),
                storage_texture_entry(4, wgpu::TextureFormat::R32Float),
                buffer_entry(5, wgpu::ShaderStages::COMPUTE, wgpu::BufferBindingType::Storage { read_only: false }),
            ],
        });
        let host_pipeline = crate::stats::compute_pipeline(
            d,
            &wgpu::ComputePipelineDescriptor {
                label: Some("embed: host pass"),
                layout: Some(&d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("embed: host pass"),
                    bind_group_layouts: &[Some(&host_layout)],
                    immediate_size: 0,
                })),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            },
        );
        let composite_module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("embed/composite.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                format!("{}\n{}", crate::shader::FULL_SCREEN, include_str!("composite.wgsl")).into(),
            ),
        });
        let composite_pipeline = crate::passes::fullscreen_pipeline(
            d,
            &composite_module,
            "embed: composite",
            ("full_screen_vs", "fs"),
            options.target_format,
            None,
        );
        let composite_layout = composite_pipeline.get_bind_group_layout(0);
        let uniform = |label, size| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let host_uniform = uniform("embed: host", std::mem::size_of::<HostUniform>() as u64);
        let composite_uniform = uniform("embed: composite", std::mem::size_of::<CompositeUniform>() as u64);
        Ok(Embedded {
            gpu: gpu.clone(),
            scene,
            options: *options,
            camera: *camera,
            layers,
            background,
            host_pipeline,
            host_layout,
            host_uniform,
            composite_pipeline,
            composite_layout,
            composite_uniform,
        })
    }

    /// Moves the camera. Rewrites uniforms only while the size stays and the camera stays
    /// where the scene's tables reach; otherwise builds the renderers again for the new view
    /// (the cost of [`Embedded::new`]). An error, nothing changed, for an invalid camera.
    pub fn set_camera(&mut self, camera: &HostCamera) -> Result<(), EmbedError> {
        check_camera(camera)?;
        if *camera == self.camera {
            return Ok(());
        }
        let moved = match &mut self.layers {
            Layers::Beams(b) => b.set_camera(&camera.camera),
            Layers::Sky(s) => s.set_camera(&camera.camera),
            Layers::Shafts(s, b) => {
                let before = *b.camera();
                b.set_camera(&camera.camera).and_then(|_| {
                    s.set_camera(&camera.camera).inspect_err(|_| {
                        let _ = b.set_camera(&before);
                    })
                })
            }
        };
        if moved.is_err() {
            let mut scene = self.scene.clone();
            scene.camera = camera.camera;
            let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let rebuilt = Self::build(&self.gpu, scene, camera, &self.options);
            if let Some(e) = pop(scope) {
                return Err(EmbedError::Device(e));
            }
            *self = rebuilt?;
        }
        self.camera = *camera;
        self.scene.camera = camera.camera;
        Ok(())
    }

    /// Changes the beams' preset without touching the scene's table, shadow faces or hierarchy
    /// (pipelines are built once per preset and kept, so switching back builds nothing): what a
    /// host refining a still view does. A sky without lights has no preset; nothing changes.
    pub fn set_quality(
        &mut self,
        quality: crate::beams::methods::dobashi2002::quality::Quality,
    ) -> Result<(), EmbedError> {
        let mut settings = quality.settings();
        settings.traced_camera_rays = true;
        let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let changed = match &mut self.layers {
            Layers::Beams(b) | Layers::Shafts(_, b) => b.set_settings(&settings, self.options.kernel),
            Layers::Sky(_) => Ok(()),
        };
        if let Some(e) = pop(scope) {
            return Err(EmbedError::Device(e));
        }
        changed.map_err(EmbedError::Device)?;
        self.options.quality = quality;
        Ok(())
    }

    /// Changes the scene's lights (moved, turned, another cone or power): a light's power is
    /// rewritten in place, a moved light's shadow faces rendered again (no other's) and the
    /// table built again where the lights' reach changed. Where that cannot be done (another
    /// number or kind of lights, a light map, a light outside the scene's extent, a sky) the
    /// renderers are built again (the cost of [`Embedded::new`]). An error, nothing changed,
    /// where no light and no atmosphere would be left, or the device refuses.
    pub fn set_lights(&mut self, lights: &[airlight_core::light::Light]) -> Result<(), EmbedError> {
        if lights.is_empty() && self.scene.atmosphere.is_none() {
            return Err(EmbedError::Scene("no lights and no atmosphere: nothing to add to the host's frame".into()));
        }
        let mut scene = self.scene.clone();
        scene.lights = lights.to_vec();
        let in_place = match &mut self.layers {
            Layers::Beams(b) => b.set_lights(&scene).map(|_| ()),
            _ => Err(String::new()),
        };
        if in_place.is_err() {
            self.rebuild(scene.clone())?;
        }
        self.scene = scene;
        Ok(())
    }

    /// The renderers built again for `scene` (the cost of [`Embedded::new`]); an error, nothing
    /// changed, where the device refuses.
    fn rebuild(&mut self, scene: Scene) -> Result<(), EmbedError> {
        let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let rebuilt = Self::build(&self.gpu, scene, &self.camera, &self.options);
        if let Some(e) = pop(scope) {
            return Err(EmbedError::Device(e));
        }
        *self = rebuilt?;
        Ok(())
    }

    /// Moves the sky's sun to `sun` and sets the lights to `lights` (under the sky, the sun's
    /// directional light as the host attenuates it): the sky's parameters rewritten and its table
    /// of view directions integrated again with the next frame, the moved light's shadow faces
    /// rendered again ([`crate::sky::SkyRenderer::set_sun`], [`Embedded::set_lights`]); nothing
    /// built. Where that cannot be done in place (another number or kind of lights), the
    /// renderers are built again. An error, nothing changed, for a scene without a sky or where
    /// the device refuses.
    pub fn set_sun(
        &mut self,
        sun: &airlight_core::atmosphere::Sun,
        lights: &[airlight_core::light::Light],
    ) -> Result<(), EmbedError> {
        if self.scene.atmosphere.is_none() {
            return Err(EmbedError::Scene("no atmosphere: the scene has no sun to move".into()));
        }
        let mut scene = self.scene.clone();
        (scene.sun, scene.lights) = (Some(*sun), lights.to_vec());
        let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let in_place = match &mut self.layers {
            Layers::Sky(s) if lights.is_empty() => s.set_sun(sun),
            Layers::Shafts(s, b) => b.set_lights(&scene).and_then(|_| s.set_sun(sun)),
            _ => Err(String::new()),
        };
        if let Some(e) = pop(scope) {
            return Err(EmbedError::Device(e));
        }
        if in_place.is_err() {
            self.rebuild(scene.clone())?;
        }
        self.scene = scene;
        Ok(())
    }

    /// Replaces the scene's objects, the geometry that casts the beams' shadows, with `objects`
    /// (the host's geometry handed in: its meshes as [`ObjectShape::Mesh`] triangles in world
    /// space, metres, or spheres, boxes and quads). Their surfaces are not drawn: what the camera
    /// sees is the host's depth and colour; the objects only occlude the lights.
    ///
    /// Objects that moved (as many as before, each with as many triangles, inside the scene's
    /// extent: a host's meshes carried by their transforms) are updated in place: their vertices
    /// and the BVH's records rewritten, and only the shadow faces that see where a changed object
    /// was or is rendered again; nothing is built. Otherwise the renderers are built again (the
    /// shadow faces of every light, the tables where the scene's extent changed: the cost of
    /// [`Embedded::new`]). Returns the number of shadow faces rendered in place (0 where nothing
    /// changed), or None where the renderers were built again.
    /// A sky alone has no shadows of objects: there the objects are kept for a later
    /// [`Embedded::set_lights`] and nothing is built. An error, nothing changed, where an object
    /// is invalid (it names the object and the field) or the device refuses.
    ///
    /// [`ObjectShape::Mesh`]: airlight_core::scene::ObjectShape::Mesh
    pub fn set_objects(&mut self, objects: &[airlight_core::scene::Object]) -> Result<Option<usize>, EmbedError> {
        for (i, o) in objects.iter().enumerate() {
            o.check().map_err(|e| EmbedError::Scene(format!("objects[{i}]: {e}")))?;
        }
        if let Layers::Sky(_) = self.layers {
            self.scene.objects = objects.to_vec();
            return Ok(Some(0));
        }
        if self.scene.objects == objects {
            return Ok(Some(0));
        }
        let mut scene = self.scene.clone();
        scene.objects = objects.to_vec();
        if let Some(moved) = changed_box(&self.scene.objects, objects) {
            let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let in_place = match &mut self.layers {
                Layers::Beams(b) | Layers::Shafts(_, b) => b.set_objects(&scene, moved),
                Layers::Sky(_) => unreachable!("handled above"),
            };
            if let Some(e) = pop(scope) {
                return Err(EmbedError::Device(e));
            }
            if let Ok(drawn) = in_place {
                self.scene = scene;
                return Ok(Some(drawn));
            }
        }
        *self = Embedded::new(&self.gpu, &scene, &self.camera, &self.options)?;
        Ok(None)
    }

    /// Whether the sky holds a dragged sun's smaller table ([`Embedded::set_sun`],
    /// [`crate::sky::SkyRenderer::is_dragged`]): the next frame without a change draws the full
    /// one. A host that draws only on input should draw once more when the sun stops.
    pub fn is_dragged(&self) -> bool {
        match &self.layers {
            Layers::Beams(_) => false,
            Layers::Sky(sky) | Layers::Shafts(sky, _) => sky.is_dragged(),
        }
    }

    /// The camera the next frame is drawn from.
    pub fn camera(&self) -> &HostCamera {
        &self.camera
    }

    /// Records a frame into the host's encoder: the sky and beams of the scene over the host's
    /// colour, written back into it. The host submits. An error, nothing recorded, where the
    /// images are not of the camera's size or one sample per pixel.
    pub fn encode(&self, enc: &mut wgpu::CommandEncoder, host: &HostImage) -> Result<(), EmbedError> {
        self.check_images(host)?;
        let d = &self.gpu.device;
        let (w, h) = (self.camera.camera.width, self.camera.camera.height);
        let (image, stride, sky_only) = match &self.layers {
            Layers::Sky(s) => {
                s.encode(enc);
                (s.image_buffer(), s.row_stride(), 1)
            }
            Layers::Beams(b) | Layers::Shafts(_, b) => {
                if let Layers::Shafts(s, _) = &self.layers {
                    s.encode(enc);
                }
                self.encode_host_pass(enc, host, b)?;
                if !b.encode_scattering(enc, false) {
                    return Err(EmbedError::Scene("the planes pipeline cannot be embedded".into()));
                }
                (b.image_buffer(), b.row_stride(), 0)
            }
        };
        let u = CompositeUniform { stride, sky_only, far_depth: self.camera.depth.clear_value(), _p: 0 };
        self.gpu.queue.write_buffer(&self.composite_uniform, 0, bytemuck::bytes_of(&u));
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("embed: composite"),
            layout: &self.composite_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.composite_uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: image.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(host.depth) },
            ],
        });
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("embed: composite"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: host.color,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_viewport(0.0, 0.0, w as f32, h as f32, 0.0, 1.0);
        pass.set_pipeline(&self.composite_pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }

    /// The host pass: the beams' camera targets and background from the host's images.
    fn encode_host_pass(
        &self,
        enc: &mut wgpu::CommandEncoder,
        host: &HostImage,
        beams: &Renderer,
    ) -> Result<(), EmbedError> {
        let (surface, hit) = beams
            .camera_targets()
            .ok_or_else(|| EmbedError::Scene("the beams were built without storage camera targets".into()))?;
        let c = &self.camera.camera;
        let u = HostUniform {
            world_from_clip: self.camera.clip_from_world().inverse().to_cols_array_2d(),
            position: [c.position.x as f32, c.position.y as f32, c.position.z as f32, 0.0],
            width: c.width,
            height: c.height,
            far_depth: self.camera.depth.clear_value(),
            _p: 0,
        };
        self.gpu.queue.write_buffer(&self.host_uniform, 0, bytemuck::bytes_of(&u));
        let bind = self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("embed: host pass"),
            layout: &self.host_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: self.host_uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(host.color) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::TextureView(host.depth) },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(surface) },
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(hit) },
                wgpu::BindGroupEntry { binding: 5, resource: self.background.as_entire_binding() },
            ],
        });
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("embed: host pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.host_pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(c.width.div_ceil(8), c.height.div_ceil(8), 1);
        Ok(())
    }

    fn check_images(&self, host: &HostImage) -> Result<(), EmbedError> {
        let size = (self.camera.camera.width, self.camera.camera.height);
        for (name, view, usage) in [
            ("colour", host.color, wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::RENDER_ATTACHMENT),
            ("depth", host.depth, wgpu::TextureUsages::TEXTURE_BINDING),
        ] {
            let t = view.texture();
            if (t.width(), t.height()) != size {
                return Err(EmbedError::Image(format!(
                    "the {name} texture is {}x{}, the camera {}x{}",
                    t.width(),
                    t.height(),
                    size.0,
                    size.1
                )));
            }
            if t.sample_count() != 1 {
                return Err(EmbedError::Image(format!(
                    "the {name} texture has {} samples per pixel (resolve it first)",
                    t.sample_count()
                )));
            }
            if !t.usage().contains(usage) {
                return Err(EmbedError::Image(format!(
                    "the {name} texture needs {usage:?} usage, it has {:?}",
                    t.usage()
                )));
            }
        }
        if host.color.texture().format().remove_srgb_suffix() != self.options.target_format.remove_srgb_suffix() {
            return Err(EmbedError::Image(format!(
                "the colour texture is {:?}, the embedding was built for {:?}",
                host.color.texture().format(),
                self.options.target_format
            )));
        }
        if !host.depth.texture().format().has_depth_aspect() {
            return Err(EmbedError::Image(format!(
                "the depth texture is {:?}, not a depth format",
                host.depth.texture().format()
            )));
        }
        Ok(())
    }
}

/// The renderers of `scene` (its camera the host's): beams over the host's background, the sky
/// alone, or the sun shafts under the sky.
fn layers(gpu: &Gpu, scene: &Scene, options: &Options, background: &wgpu::Buffer) -> Result<Layers, EmbedError> {
    let mut settings = options.quality.settings();
    // The host pass writes the camera targets by storage, as the traced camera pass does.
    settings.traced_camera_rays = true;
    let kernel = options.kernel;
    if !matches!(kernel, Kernel::Dobashi2002 | Kernel::Raymarch { .. } | Kernel::Trivial) {
        return Err(EmbedError::Scene(format!(
            "{kernel:?} draws with fragment pipelines of its own, which are not embedded: use dobashi2002 or raymarch"
        )));
    }
    kernel.check(gpu).map_err(EmbedError::Device)?;
    if scene.atmosphere.is_some() {
        let sky = SkyRenderer::new(gpu, scene, &options.sky, SkyPipeline::Fused).map_err(EmbedError::Scene)?;
        if scene.lights.is_empty() {
            return Ok(Layers::Sky(sky));
        }
        let beams = Renderer::with_sky(gpu, scene, &settings, kernel, Some(sky.image_buffer()));
        return Ok(Layers::Shafts(sky, beams));
    }
    Ok(Layers::Beams(Renderer::with_sky(gpu, scene, &settings, kernel, Some(background))))
}

/// The box (m) that holds every object that differs between `before` and `after`, where it was
/// and where it is; None where the objects changed in number (nothing to update in place).
fn changed_box(
    before: &[airlight_core::scene::Object],
    after: &[airlight_core::scene::Object],
) -> Option<(glam::DVec3, glam::DVec3)> {
    if before.len() != after.len() {
        return None;
    }
    let (mut lo, mut hi) = (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY);
    for (a, b) in before.iter().zip(after).filter(|(a, b)| a != b) {
        for (l, h) in [a.bounds(), b.bounds()] {
            (lo, hi) = (lo.min(l), hi.max(h));
        }
    }
    Some((lo, hi))
}

/// The error an error scope caught, as text (on the web the scope's answer cannot be waited
/// for, so there validation errors reach the device's handler instead).
fn pop(scope: wgpu::ErrorScopeGuard) -> Option<String> {
    if cfg!(target_arch = "wasm32") {
        drop(scope);
        return None;
    }
    pollster::block_on(scope.pop()).map(|e| e.to_string())
}

fn buffer_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    sample_type: wgpu::TextureSampleType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn storage_texture_entry(binding: u32, format: wgpu::TextureFormat) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::StorageTexture {
            access: wgpu::StorageTextureAccess::WriteOnly,
            format,
            view_dimension: wgpu::TextureViewDimension::D2,
        },
        count: None,
    }
}
