//! The per-scene state of the light beams: what every method's passes read and nothing a camera
//! or a knob changes. Built once per scene ([`SceneResources::new`]): the raster vertices, the
//! lights and their light-map texels (with min/max pyramids), the shadow faces, the medium, the
//! BVH of occluders, the cumulative scattering table (sized for the scene, so that every camera
//! inside it reuses the table; `view.rs`) and the air of aerial perspective.
//!
//! The lights change in place: their power (intensity or irradiance) by rewriting their records
//! ([`SceneResources::set_light_power`]: nothing built from the scene depends on it), their
//! place, direction or cone by rendering that light's shadow faces again and, where the lights'
//! reach changed, the table over its new domain ([`SceneResources::set_lights`]). The objects
//! move in place too, while their triangles stay as many and inside the scene's extent: their
//! vertices and BVH records are rewritten and only the shadow faces that see where they moved
//! are rendered again ([`SceneResources::set_objects`]). Any other change of the scene needs
//! new resources.
//!
//! Uses: `gpu_scene`, `gpu_scene::light_faces`, `gpu_scene::occluders`, `q_table`, `shader`,
//! `shadow_maps`, `view`; used by: `beams`, `beams::camera_pass`, `beams::fragment`,
//! `beams::scattering`.

use crate::gpu_scene::occluders::Occluders;
use crate::gpu_scene::{GpuLight, GpuScene};
use crate::q_table::{phase_model, GpuQTable};
use crate::shader::v4;
use crate::shadow_maps::ShadowMaps;
use crate::view::ViewInputs;
use crate::Gpu;
use airlight_core::light::Light;
use airlight_core::scene::Scene;
use airlight_core::tables::q_table::{QDomain, QMedium};
use airlight_core::Rgb;
use glam::DVec3;
use wgpu::util::DeviceExt;

/// The medium as the kernels read it (`beams.wgsl`'s `MediumParams`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MediumParams {
    /// Extinction coefficient σ_t (1/m), RGB.
    pub(crate) sigma_t: [f32; 4],
    /// Scattering coefficient σ_s (1/m), RGB.
    pub(crate) sigma_s: [f32; 4],
    /// The medium's box (m); w of `bounds_min`: 1 where bounded, 0 for an unbounded medium.
    pub(crate) bounds_min: [f32; 4],
    pub(crate) bounds_max: [f32; 4],
    /// Phase model (`q_table::phase_model`) and its asymmetry g.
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
/// The medium's uniform (`physics.wgsl`'s `MediumParams`).
pub(crate) fn medium_params(scene: &Scene) -> MediumParams {
    let m = &scene.medium;
    let (bmin, bmax, bounded) = match &m.bounds {
        Some(b) => (b.min, b.max, 1.0),
        None => (DVec3::ZERO, DVec3::ZERO, 0.0),
    };
    let mut bounds_min = v4(bmin);
    bounds_min[3] = bounded;
    MediumParams {
        sigma_t: v4(m.sigma_t),
        sigma_s: v4(m.sigma_s()),
        bounds_min,
        bounds_max: v4(bmax),
        model: phase_model(&m.phase),
        g: m.phase.g() as f32,
        _pad: [0.0; 2],
    }
}

pub(crate) fn air_params(scene: &Scene) -> AirParams {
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

/// One scene on the GPU, shared by every method's passes of a [`crate::beams::Renderer`].
pub(crate) struct SceneResources {
    /// What a camera needs of the scene (`view.rs`).
    pub(crate) view_inputs: ViewInputs,
    /// The farthest a view may reach from a light, and the largest v, that the table was built
    /// for (m).
    pub(crate) table_reach: f64,
    pub(crate) table_v: f64,
    pub(crate) domain: QDomain,
    /// The scene's lights as given, and as uploaded (for [`SceneResources::set_light_power`]
    /// and [`SceneResources::set_lights`]), with their light maps' texels.
    lights_given: Vec<Light>,
    gpu_lights: Vec<GpuLight>,
    map_texels: Vec<[f32; 4]>,
    /// The box (m) of the objects and the medium's bounds, and with the lights (the extent).
    geometry_extent: (DVec3, DVec3),
    /// What the table integrates.
    q_medium: QMedium,
    pub(crate) n_lights: u32,
    pub(crate) n_vertices: u32,
    /// Texels along a side of each shadow face.
    pub(crate) shadow_resolution: u32,
    /// What rays that leave the scene see without a sky (W/(m² sr)), and the scene's exposure
    /// (stops; dobashi2000's 8-bit white).
    pub(crate) background: [f32; 4],
    pub(crate) exposure: f64,
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) lights: wgpu::Buffer,
    pub(crate) maps: wgpu::Buffer,
    pub(crate) faces: wgpu::Buffer,
    pub(crate) medium: wgpu::Buffer,
    pub(crate) air: wgpu::Buffer,
    /// Bound where a kernel reads a sky image and there is none.
    pub(crate) no_sky: wgpu::Buffer,
    pub(crate) shadows: ShadowMaps,
    pub(crate) occluders: Occluders,
    pub(crate) table: GpuQTable,
}

impl SceneResources {
    /// Uploads `scene`, renders its shadow faces at `shadow_resolution` texels a side and
    /// builds its scattering table.
    pub(crate) fn new(gpu: &Gpu, scene: &Scene, shadow_resolution: u32) -> SceneResources {
        let d = &gpu.device;
        let cam = &scene.camera;
        // The objects' box is kept apart for set_lights.
        let (gs, geometry_extent) = GpuScene::with_geometry_extent(scene);
        let view_inputs = ViewInputs::of(scene, (gs.extent_min, gs.extent_max));
        let init = |label, contents: &[u8], usage| {
            d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let vertices = init(
            "scene vertices",
            &bytes_or_zero(&gs.vertices),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        let lights =
            init("lights", &bytes_or_zero(&gs.lights), wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST);
        let maps = init("light map texels", bytemuck::cast_slice(&gs.map_texels), wgpu::BufferUsages::STORAGE);
        let shadows = ShadowMaps::render(gpu, &gs, &vertices, shadow_resolution);
        let faces = init(
            "shadow faces",
            &bytes_or_zero(&shadows.faces),
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        );
        let m = &scene.medium;
        let medium = init("medium", bytemuck::bytes_of(&medium_params(scene)), wgpu::BufferUsages::UNIFORM);
        let air = init("air", bytemuck::bytes_of(&air_params(scene)), wgpu::BufferUsages::UNIFORM);
        let no_sky = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("no sky"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let occluders = Occluders::new(d, scene, gs.diagonal());
        let (table_reach, table_v, domain) = table_domain(cam, &view_inputs);
        let q_medium = QMedium { sigma_t: m.sigma_t, sigma_s: m.sigma_s(), phase: m.phase };
        let table = GpuQTable::build(gpu, domain, &q_medium);
        SceneResources {
            view_inputs,
            table_reach,
            table_v,
            domain,
            lights_given: scene.lights.clone(),
            map_texels: gs.map_texels,
            geometry_extent,
            q_medium,
            n_lights: gs.lights.len() as u32,
            gpu_lights: gs.lights,
            n_vertices: gs.vertices.len() as u32,
            shadow_resolution,
            background: v4(scene.background),
            exposure: scene.render.exposure,
            vertices,
            lights,
            maps,
            faces,
            medium,
            air,
            no_sky,
            shadows,
            occluders,
            table,
        }
    }

    /// Rewrites the lights' power (intensity, W/sr, or irradiance, W/m²) from `lights`, which
    /// must be the scene's lights with nothing but their power changed (nothing built from the
    /// scene depends on it). Otherwise an error says which light changed, and nothing is written.
    pub(crate) fn set_light_power(&mut self, gpu: &Gpu, lights: &[Light]) -> Result<(), String> {
        if lights.len() != self.lights_given.len() {
            return Err(format!(
                "the scene has {} lights, not {}: build a new renderer",
                lights.len(),
                self.lights_given.len()
            ));
        }
        for (i, (old, new)) in self.lights_given.iter().zip(lights).enumerate() {
            if old.clone().with_power(new.power()) != *new {
                return Err(format!("lights[{i}] changed in more than its power: build a new renderer"));
            }
        }
        for (g, l) in self.gpu_lights.iter_mut().zip(lights) {
            g.power = v4(l.power());
        }
        self.lights_given = lights.to_vec();
        gpu.queue.write_buffer(&self.lights, 0, &bytes_or_zero(&self.gpu_lights));
        Ok(())
    }

    /// Changes the lights to `scene`'s (the scene as built in all but its lights: moved, turned,
    /// another cone or power), seen from `camera`: rewrites their records, renders again the
    /// shadow faces of the lights that changed (no other), and builds the scattering table again
    /// over the domain a new renderer would have (where the lights' reach changed). Refused,
    /// nothing changed, where a light changed its kind or light map, or a point or spot light
    /// left the scene's extent (which sizes the directional faces and ray offsets): build anew.
    /// Returns the number of shadow faces rendered and whether the table was built.
    pub(crate) fn set_lights(
        &mut self,
        gpu: &Gpu,
        scene: &Scene,
        camera: &airlight_core::camera::Camera,
    ) -> Result<(usize, bool), String> {
        let (lights, texels) = GpuScene::lights_of(scene);
        if lights.len() != self.gpu_lights.len()
            || lights.iter().zip(&self.gpu_lights).any(|(a, b)| {
                let faces = |l: &GpuLight| crate::gpu_scene::light_faces::face_count(l.kind, l.cone, l.edge);
                (a.kind, a.first_face, faces(a)) != (b.kind, b.first_face, faces(b))
            })
        {
            return Err("the lights changed in number, kind or shadow faces: build a new renderer".into());
        }
        if texels != self.map_texels {
            return Err("a light map changed: build a new renderer".into());
        }
        let extent = GpuScene::extent_with_lights(self.geometry_extent, scene);
        if extent != self.view_inputs.extent {
            return Err("a light left the scene's extent: build a new renderer".into());
        }
        let view_inputs = ViewInputs::of(scene, extent);
        let (table_reach, table_v, domain) = table_domain(camera, &view_inputs);
        let rebuilt = domain != self.domain;
        if rebuilt {
            self.table.rebuild(gpu, domain, &self.q_medium);
        }
        let probe = GpuScene {
            vertices: Vec::new(),
            lights,
            map_texels: Vec::new(),
            extent_min: extent.0,
            extent_max: extent.1,
        };
        let faces = crate::shadow_maps::faces(&probe, self.shadow_resolution);
        let drawn = self.shadows.redraw(gpu, faces, &self.vertices, self.n_vertices);
        if drawn > 0 {
            gpu.queue.write_buffer(&self.faces, 0, bytemuck::cast_slice(&self.shadows.faces));
        }
        gpu.queue.write_buffer(&self.lights, 0, &bytes_or_zero(&probe.lights));
        (self.gpu_lights, self.lights_given, self.view_inputs) = (probe.lights, scene.lights.clone(), view_inputs);
        (self.domain, self.table_reach, self.table_v) = (domain, table_reach, table_v);
        Ok((drawn, rebuilt))
    }
}

impl SceneResources {
    /// Changes the objects to `scene`'s (the scene as built in all but its objects: the host's
    /// meshes moved, turned or deformed, with as many triangles as before), in place: rewrites
    /// the raster vertices and the BVH's records, and renders again the shadow faces that see
    /// the box `moved` (m: where the changed objects were and where they are now); no pipeline,
    /// table or other face is touched. Refused, nothing changed, where the vertices or the BVH's
    /// records changed in number, or the objects left the scene's extent (which sizes the
    /// directional faces, the table and the rays' offsets): build anew. Returns the number of
    /// faces rendered.
    pub(crate) fn set_objects(&mut self, gpu: &Gpu, scene: &Scene, moved: (DVec3, DVec3)) -> Result<usize, String> {
        let (gs, geometry_extent) = GpuScene::with_geometry_extent(scene);
        if gs.vertices.len() as u32 != self.n_vertices {
            return Err(format!(
                "the objects have {} raster vertices, not {}: build a new renderer",
                gs.vertices.len(),
                self.n_vertices
            ));
        }
        if (gs.extent_min, gs.extent_max) != self.view_inputs.extent {
            return Err("the objects left the scene's extent: build a new renderer".into());
        }
        let geometry = scene.geometry();
        let (nodes, prims) = crate::gpu_scene::occluders::records(&geometry);
        let mats = crate::gpu_scene::occluders::materials(scene, &geometry);
        let (nodes, prims, mats): (&[u8], &[u8], &[u8]) =
            (bytemuck::cast_slice(&nodes), bytemuck::cast_slice(&prims), bytemuck::cast_slice(&mats));
        let o = &self.occluders;
        if (nodes.len() as u64, prims.len() as u64, mats.len() as u64)
            != (o.nodes.size(), o.primitives.size(), o.materials.size())
        {
            return Err("the objects' hierarchy changed in size: build a new renderer".into());
        }
        let q = &gpu.queue;
        q.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&gs.vertices));
        q.write_buffer(&o.nodes, 0, nodes);
        q.write_buffer(&o.primitives, 0, prims);
        q.write_buffer(&o.materials, 0, mats);
        self.geometry_extent = geometry_extent;
        Ok(self.shadows.redraw_seeing(gpu, moved, &self.vertices, self.n_vertices))
    }
}

/// The records as bytes, padded with zero records to at least `at_least` of them: a binding may
/// not be empty (a scene without objects, lights or shadow faces: `at_least` 1), and a uniform
/// array has a fixed length (the fragment path's lights and faces).
pub(super) fn padded<T: bytemuck::Pod>(records: &[T], at_least: usize) -> Vec<u8> {
    let mut bytes = bytemuck::cast_slice(records).to_vec();
    bytes.resize(records.len().max(at_least) * std::mem::size_of::<T>(), 0);
    bytes
}

/// The records as bytes, or one zero record where there are none.
fn bytes_or_zero<T: bytemuck::Pod>(records: &[T]) -> Vec<u8> {
    padded(records, 1)
}

/// The scattering table a renderer builds for `camera`: the farthest a view reaches from a
/// light and the largest v it covers (m), and the domain (`u_max` with room for the scene's
/// diagonal). Sized for the scene, so that cameras inside it reuse it (view.rs).
fn table_domain(camera: &airlight_core::camera::Camera, v: &ViewInputs) -> (f64, f64, QDomain) {
    let reach = crate::view::table_reach(camera, v);
    let v_max = crate::view::table_v_max(camera, v);
    (reach, v_max, QDomain::recommended(1.5 * (reach + v.diagonal()), v_max))
}
