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
//! dobashi2002 runs its lit-interval path instead (`dobashi2002/intervals.wgsl`, ours): lit runs
//! from a walk of the shadow maps' min/max pyramid along each ray (`map_walk.wgsl`, a cost that
//! does not grow with the triangles; or, as a check, the primitives' exact shadow volumes
//! through the BVH), each lit run integrated by the cumulative table with one lookup per
//! boundary, sub-pieces only where the light map, a soft edge or an outside path varies.
//! [`Kernel::Trivial`] runs the frame alone, the benchmarks' yardstick.
//!
//! The renderer keeps its state by how often it changes, one file each: `resources.rs`, the
//! scene (geometry, lights, shadow faces, BVH, scattering table), built once; `crate::view`,
//! what a camera sets (two uniforms); `scattering.rs`, one method's frame at one group of
//! settings, whose uniform knobs are rewritten in place and which is kept when the settings
//! change, so that switching back builds nothing; `methods/`, each method's scattering pass
//! behind one trait; `camera_pass.rs`, the surfaces.
//!
//! Uses: `sky`, `view`; used by: `crate`, `beams::camera_pass`, `beams::fragment`,
//! `beams::methods`, `beams::methods::dobashi2002::intervals`,
//! `beams::methods::dobashi2002::quality`, `beams::scattering`, `controls`, `embed`,
//! `embed::embedded`, `frame`.

use crate::Gpu;
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::method::Method;
use airlight_core::scene::Scene;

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

/// What a counters render of dobashi2002's lit-interval path ([`Settings::counters`]) writes in
/// each pixel instead of radiance: counts of work, whole numbers held exactly in f32.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Counters {
    /// Radiance (the timed pipeline: no counting code).
    #[default]
    Off,
    /// R: illumination samples; G: table lookups; B: hierarchy records read (shadow-pyramid
    /// blocks visited, or with the shadow volumes BVH nodes visited plus primitives clipped);
    /// A: boundary blocks decided (clipped or sampled), or with the volumes shadow runs joined
    /// for want of room.
    Work,
    /// The shadow maps' boundary blocks: R: blocks clipped against their texels' primitives;
    /// G: primitives clipped against; B: blocks sampled instead because the scene has too many
    /// primitives (past 2^24) for the ID maps to name; A: shadow runs joined for want of room (light
    /// lost). Zero with the shadow volumes, which have no boundary blocks.
    Edges,
}

impl Counters {
    /// The kernels' `COUNTERS` constant (intervals.wgsl).
    pub fn code(self) -> f64 {
        match self {
            Counters::Off => 0.0,
            Counters::Work => 1.0,
            Counters::Edges => 2.0,
        }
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
    pub intervals: Option<crate::beams::methods::dobashi2002::quality::IntervalSettings>,
    /// dobashi2002 with `intervals`, a diagnostic: compile the kernel with its `COUNTERS`
    /// constant on, so that each pixel holds counts of its work instead of radiance (see
    /// [`Counters`]; default off).
    pub counters: Counters,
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
            counters: Counters::Off,
            surface_bias: 1.0,
            normal_offset: 0.25,
        }
    }
}

mod camera_pass;
pub mod fragment;
pub(crate) mod methods;
mod resources;
mod scattering;

#[cfg(test)]
pub(crate) use camera_pass::CameraUniform;
use resources::SceneResources;
#[cfg(test)]
pub(crate) use resources::{AirParams, MediumParams};
#[cfg(test)]
pub(crate) use scattering::Params;
use scattering::Passes;

/// dobashi2002's presets, where every front end reaches them.
pub use methods::dobashi2002::quality;

/// What a render produced.
pub struct Output {
    pub image: HdrImage,
    /// The view-depth range the planes span (m).
    pub z_range: (f64, f64),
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

/// Passes built for other settings that a renderer keeps, so that switching back (a viewer's
/// refinement returning to its interactive preset on a move) builds nothing.
const SPARE_PASSES: usize = 2;

/// A prepared render of one scene, kept by how often its parts change: the scene's resources
/// (geometry, lights, shadow faces, BVH, scattering table; `resources.rs`) built once; the view
/// rewritten by [`Renderer::set_camera`]; the uniform knobs by [`Renderer::set_settings`], which
/// builds a method's passes (`scattering.rs`) only for settings it has not drawn before; the
/// lights' power by [`Renderer::set_light_power`]. [`Renderer::frame`] draws a frame and can be
/// called again to time it.
pub struct Renderer {
    gpu: Gpu,
    res: SceneResources,
    camera: Camera,
    /// The view-depth range the planes span (m).
    z_range: (f64, f64),
    /// What rays that leave the scene see per pixel, if not the background.
    sky: Option<wgpu::Buffer>,
    /// The passes that draw, and those built before for other settings (newest last).
    active: Passes,
    spare: Vec<Passes>,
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
        let cam = scene.camera;
        let res = SceneResources::new(gpu, scene, s.shadow_resolution);
        let view = crate::view::view_fields(&cam, &res.view_inputs);
        let active = Passes::new(gpu, &res, s, kernel, (cam.width, cam.height), sky, &view);
        Renderer {
            gpu: gpu.clone(),
            z_range: (view.z_near as f64, view.z_far as f64),
            res,
            camera: cam,
            sky: sky.cloned(),
            active,
            spare: Vec::new(),
        }
    }

    /// Draws a frame: the camera pass, then the scattering pass. Returns the GPU time of both
    /// (ms, from timestamp queries) where the adapter has them.
    pub fn frame(&self) -> Option<f64> {
        self.active.frame(&self.gpu, &self.res)
    }

    /// Records the scattering passes of the compute kernels (false for the planes pipeline,
    /// nothing recorded), after whatever wrote [`Renderer::camera_targets`]. `timed`: with the
    /// frame's closing timestamp.
    pub(crate) fn encode_scattering(&self, enc: &mut wgpu::CommandEncoder, timed: bool) -> bool {
        self.active.encode_scattering(enc, timed)
    }

    /// Moves the camera: rewrites the camera pass's and the scattering pass's view uniforms and
    /// nothing else (no table, shadow face, buffer or pipeline is built), so the next
    /// [`Renderer::frame`] draws the new view. The image size must stay; and for an unbounded
    /// medium the camera must stay where the scene's table reaches (inside the scene's extent,
    /// or no farther from the lights than the table was built for). Otherwise an error says
    /// why, the renderer is unchanged, and a new one is needed.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        crate::view::same_size(cam, (self.camera.width, self.camera.height))?;
        let v = &self.res.view_inputs;
        let reach = crate::view::view_reach(cam, v);
        if reach > self.res.table_reach || crate::view::view_v_max(cam, v) > self.res.table_v {
            return Err(format!(
                "the view reaches {reach:.3} m from a light, past the {:.3} m the table was built for: build a new renderer",
                self.res.table_reach
            ));
        }
        let view = crate::view::view_fields(cam, v);
        self.active.set_view(&self.gpu, &view);
        self.z_range = (view.z_near as f64, view.z_far as f64);
        self.camera = *cam;
        Ok(())
    }

    /// Changes the method or its settings without touching the scene's resources: where only
    /// knobs that live in uniforms change (planes or steps, ε, the lit-interval knobs but the
    /// lattice spacing, edge rays, the sub-plane diagnostic) they are rewritten; otherwise the
    /// passes drawn before for such settings are taken back, or new ones are built (pipelines,
    /// but no table and no shadow face). The shadow resolution is the scene's: changing it is
    /// an error (build a new renderer), as is a kernel the adapter cannot run.
    pub fn set_settings(&mut self, s: &Settings, kernel: Kernel) -> Result<(), String> {
        if s.shadow_resolution != self.res.shadow_resolution {
            return Err(format!(
                "the shadow resolution changed ({} to {}): build a new renderer",
                self.res.shadow_resolution, s.shadow_resolution
            ));
        }
        kernel.check(&self.gpu)?;
        if self.active.takes(s, kernel) {
            self.active.set_knobs(&self.gpu, &self.res, s, kernel);
            return Ok(());
        }
        let view = crate::view::view_fields(&self.camera, &self.res.view_inputs);
        let next = match self.spare.iter().position(|p| p.takes(s, kernel)) {
            Some(i) => {
                let mut p = self.spare.remove(i);
                p.set_knobs(&self.gpu, &self.res, s, kernel);
                p.set_view(&self.gpu, &view);
                p
            }
            None => Passes::new(
                &self.gpu,
                &self.res,
                s,
                kernel,
                (self.camera.width, self.camera.height),
                self.sky.as_ref(),
                &view,
            ),
        };
        self.spare.push(std::mem::replace(&mut self.active, next));
        if self.spare.len() > SPARE_PASSES {
            self.spare.remove(0);
        }
        Ok(())
    }

    /// Changes the lights' power (intensity or irradiance) to `lights`'s, which must be the
    /// scene's lights with nothing else changed (an error otherwise: build a new renderer).
    /// Nothing is built.
    pub fn set_light_power(&mut self, lights: &[airlight_core::light::Light]) -> Result<(), String> {
        self.res.set_light_power(&self.gpu, lights)
    }

    /// Changes the lights to `scene`'s: the scene this renderer was built for in all but its
    /// lights (moved, turned, another cone or power; the camera is the renderer's). Their
    /// records are rewritten, the shadow faces of the lights that changed rendered again (no
    /// other), and where the lights' reach changed the table is built again over the domain a new
    /// renderer would have; no pipeline is built. Refused (nothing changed; build a new renderer)
    /// where a light changed its kind or light map, or a point or spot light left the scene's
    /// extent. Returns the shadow faces rendered and whether the table was built.
    pub fn set_lights(&mut self, scene: &Scene) -> Result<(usize, bool), String> {
        let (drawn, rebuilt) = self.res.set_lights(&self.gpu, scene, &self.camera)?;
        let view = crate::view::view_fields(&self.camera, &self.res.view_inputs);
        if rebuilt {
            for p in std::iter::once(&mut self.active).chain(self.spare.iter_mut()) {
                p.set_table(&self.gpu, &self.res.domain);
            }
        }
        self.active.set_view(&self.gpu, &view);
        self.z_range = (view.z_near as f64, view.z_far as f64);
        Ok((drawn, rebuilt))
    }

    /// Changes the objects to `scene`'s (the scene as built in all but its objects; `moved`, the
    /// box in m holding every changed object where it was and where it is now) without building
    /// anything: the raster vertices and the BVH's records are rewritten and only the shadow
    /// faces that see `moved` are rendered again (`SceneResources::set_objects`). Refused,
    /// nothing changed, where the triangles changed in number, the objects left the scene's
    /// extent, or a kept pass holds its own copy of the objects (the fragment pipelines of
    /// dobashi2002's planes, dobashi2000 and interleaved sampling): build a new renderer.
    /// Returns the number of shadow faces rendered.
    pub fn set_objects(&mut self, scene: &Scene, moved: (glam::DVec3, glam::DVec3)) -> Result<usize, String> {
        let reads_buffers = |k: Kernel| matches!(k, Kernel::Dobashi2002 | Kernel::Raymarch { .. } | Kernel::Trivial);
        if let Some(p) = std::iter::once(&self.active).chain(&self.spare).find(|p| !reads_buffers(p.kernel())) {
            return Err(format!("{:?} keeps its own copy of the objects: build a new renderer", p.kernel()));
        }
        self.res.set_objects(&self.gpu, scene, moved)
    }

    /// The camera pass's two targets, surface radiance (rgba32float) and hit distance (r32float,
    /// m; negative where the ray leaves the scene), for a pass that writes them in its place
    /// (the embedding's host pass); None unless they take storage writes (traced camera rays).
    pub(crate) fn camera_targets(&self) -> Option<(&wgpu::TextureView, &wgpu::TextureView)> {
        self.active.camera_targets()
    }

    /// The image's size (pixels).
    pub fn size(&self) -> (u32, u32) {
        (self.camera.width, self.camera.height)
    }

    /// The camera of the view the renderer draws.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The fraction of the pixels the last frame computed by lit intervals: 1 where every pixel
    /// is, less where the preset interpolates (`coarse` > 1; read back from the GPU).
    pub fn computed_fraction(&self) -> f64 {
        self.active.computed_fraction(&self.gpu)
    }

    /// The image buffer on the GPU (`vec4<f32>` per pixel, rows [`Renderer::row_stride`] pixels
    /// apart), e.g. to display it without reading it back. It changes with
    /// [`Renderer::set_settings`] where new passes draw.
    pub fn image_buffer(&self) -> &wgpu::Buffer {
        self.active.image_buffer().0
    }

    /// Pixels from one row of [`Renderer::image_buffer`] to the next.
    pub fn row_stride(&self) -> u32 {
        (self.active.image_buffer().1 / 16) as u32
    }

    /// The last frame's image, read back.
    pub fn image(&self) -> HdrImage {
        self.active.image(&self.gpu)
    }
}
