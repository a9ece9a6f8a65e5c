//! The render world: what is extracted from the main world each frame, the airlight embedding
//! kept per view ([`airlight_gpu::embed::Embedded`]), updated by how often each part changes,
//! and the pass that draws it into the view's HDR target.
//!
//! Per frame, in order:
//! 1. extract (`ExtractSchedule`): the cameras' [`Airlight`] and exposure, the lights (cheap, every
//!    frame), the medium, and the occluders only when their generation moved;
//! 2. prepare (`Render`, `RenderSystems::Prepare`): the depth textures of airlight's views made
//!    readable (before Bevy creates them); then per view, the embedding built on first sight or
//!    when the size, format, method or medium changes, otherwise only the camera's uniforms
//!    rewritten, the lights rewritten where they changed (a moved light renders only its shadow
//!    faces again), the objects rewritten where a mesh moved (only the faces that see it), the
//!    preset switched in place;
//! 3. draw (`Core3d`, after the main pass, before the early post-processing and tone mapping):
//!    the view's colour and depth handed to [`Embedded::encode`], which attenuates the colour
//!    through the medium, adds the beams and writes the result back.
//!
//! Uses: `camera`, `lights`, `occluders`, `settings`, `units`; used by: `crate`.

use crate::occluders::Occluders;
use crate::settings::{Airlight, AirlightMedium, AirlightSky, Method};
use airlight_core::light::Light;
use airlight_core::scene::{Object, Scene};
use airlight_gpu::beams::Kernel;
use airlight_gpu::embed::{Embedded, HostCamera, HostImage, Options};
use airlight_gpu::Gpu;
use bevy::camera::Exposure;
use bevy::platform::collections::{HashMap, HashSet};
use bevy::log::{error, warn_once};
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_resource::TextureUsages;
use bevy::render::renderer::{RenderAdapter, RenderContext, RenderDevice, RenderQueue, ViewQuery};
use bevy::render::sync_world::RenderEntity;
use bevy::render::view::{ExtractedView, ViewDepthStencilTexture, ViewTarget};
use bevy::render::Extract;
use std::sync::Arc;

/// A camera's settings in the render world.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct ExtractedAirlight {
    pub settings: Airlight,
    /// Bevy's exposure of the camera (`Exposure::exposure()`).
    pub exposure: f32,
}

/// The world as airlight needs it this frame.
#[derive(Resource, Default)]
pub struct ExtractedWorld {
    /// In airlight's units (before the exposure).
    pub lights: Vec<Light>,
    pub medium: Option<AirlightMedium>,
    pub sky: Option<AirlightSky>,
    pub objects: Arc<Vec<Object>>,
    /// The occluders' generation these objects are of.
    pub generation: u64,
}

/// What a view's embedding was built for; a change of any of these builds it again.
#[derive(Clone, Copy, PartialEq)]
struct BuiltFor {
    size: (u32, u32),
    format: bevy::render::render_resource::TextureFormat,
    method: Method,
    medium: AirlightMedium,
    /// The view's sky, if any (a moved sun is changed in place).
    sky: Option<AirlightSky>,
}

struct ViewState {
    embedded: Embedded,
    built_for: BuiltFor,
    quality: airlight_gpu::beams::quality::Quality,
    /// The lights as last handed over (after the exposure).
    lights: Vec<Light>,
    generation: u64,
}

/// airlight's state per view, and the GPU it runs on (Bevy's device).
#[derive(Resource, Default)]
pub struct AirlightViews {
    gpu: Option<Gpu>,
    views: HashMap<Entity, ViewState>,
    /// Errors already reported (each said once).
    said: HashSet<String>,
}

impl AirlightViews {
    fn say(&mut self, what: String) {
        if self.said.insert(what.clone()) {
            error!("airlight: {what}");
        }
    }
}

/// Main world: a camera that gets [`Airlight`] renders to HDR without MSAA.
pub fn configure_cameras(mut commands: Commands, added: Query<Entity, Added<Airlight>>) {
    for e in &added {
        commands.entity(e).insert((Msaa::Off, bevy::camera::Hdr));
    }
}

/// Extract: the cameras, the lights, the medium and (when they changed) the occluders.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn extract(
    mut commands: Commands,
    cameras: Extract<Query<(RenderEntity, &Airlight, Option<&Exposure>)>>,
    others: Extract<Query<RenderEntity, (With<Camera3d>, Without<Airlight>)>>,
    points: Extract<Query<(Entity, &PointLight, &GlobalTransform, &InheritedVisibility)>>,
    spots: Extract<Query<(Entity, &SpotLight, &GlobalTransform, &InheritedVisibility)>>,
    suns: Extract<Query<(Entity, &DirectionalLight, &GlobalTransform, &InheritedVisibility)>>,
    medium: Extract<Option<Res<AirlightMedium>>>,
    sky: Extract<Option<Res<AirlightSky>>>,
    occluders: Extract<Res<Occluders>>,
    mut world: ResMut<ExtractedWorld>,
) {
    for (e, settings, exposure) in &cameras {
        let exposure = exposure.copied().unwrap_or_default().exposure();
        commands.entity(e).insert(ExtractedAirlight { settings: *settings, exposure });
    }
    for e in &others {
        commands.entity(e).remove::<ExtractedAirlight>();
    }
    world.lights = crate::lights::gather(&points, &spots, &suns);
    world.medium = medium.as_deref().copied();
    world.sky = sky.as_deref().copied();
    if world.generation != occluders.generation || world.objects.is_empty() != (occluders.count().0 == 0) {
        world.objects = Arc::new(occluders.objects());
        world.generation = occluders.generation;
    }
}

/// Prepare, before Bevy creates the views' depth textures: airlight reads them in a shader.
pub fn readable_depth(mut cameras: Query<&mut Camera3d, With<ExtractedAirlight>>) {
    for mut c in &mut cameras {
        c.depth_texture_usages.0 |= TextureUsages::TEXTURE_BINDING.bits();
    }
}

/// The scene airlight is given: the world's medium, lights (scaled to the target's units) and
/// occluders, seen by `camera`; with the sky, the Earth's atmosphere with the first directional
/// light as its sun (`AirlightSky`), that light attenuated by the air down to the medium.
fn scene(
    camera: &HostCamera,
    medium: &AirlightMedium,
    mut lights: Vec<Light>,
    objects: &[Object],
    sky: Option<AirlightSky>,
) -> Result<Scene, String> {
    let medium = medium.to_core()?;
    let (mut atmosphere, mut sun) = (None, None);
    if let Some(sky) = sky {
        let s = sun_of(&mut lights, camera, &medium)?;
        let atm = airlight_core::atmosphere::Atmosphere {
            multiple_scattering: sky.multiple_scattering,
            ..airlight_core::atmosphere::Atmosphere::earth()
        };
        (atmosphere, sun) = (Some(atm), Some(s));
    }
    Ok(Scene {
        path: "bevy world".into(),
        camera: camera.camera,
        medium,
        background: glam::DVec3::ZERO,
        lights,
        objects: objects.to_vec(),
        render: Default::default(),
        atmosphere,
        sun,
        warnings: Vec::new(),
    })
}

/// Under the sky: the sun of the first directional light in `lights` (its direction and its
/// irradiance at the top of the atmosphere), and that light's power attenuated by the air down
/// to the medium (its box's centre, or the camera for a medium everywhere). In clear air
/// (extinction 0) the lights are dropped: the beams would add nothing, and the sky alone draws.
fn sun_of(
    lights: &mut Vec<Light>,
    camera: &HostCamera,
    medium: &airlight_core::medium::Medium,
) -> Result<airlight_core::atmosphere::Sun, String> {
    let atm = airlight_core::atmosphere::Atmosphere::earth();
    let Some(i) = lights.iter().position(|l| matches!(l, Light::Directional { .. })) else {
        return Err("AirlightSky needs a DirectionalLight as its sun".into());
    };
    let Light::Directional { frame, irradiance, .. } = lights[i].clone() else { unreachable!() };
    let towards = -frame.forward;
    let at = medium.bounds.map_or(camera.camera.position, |b| b.center());
    lights[i] = lights[i].clone().with_power(irradiance * atm.transmittance_to_sun(at, towards));
    if medium.sigma_t == glam::DVec3::ZERO {
        lights.clear();
    }
    Ok(airlight_core::atmosphere::Sun {
        direction: towards,
        irradiance,
        ..airlight_core::atmosphere::Atmosphere::earth_sun(towards)
    })
}

/// Prepare: each airlight view's embedding, built or updated.
#[allow(clippy::too_many_arguments)]
pub fn prepare(
    mut state: ResMut<AirlightViews>,
    world: Res<ExtractedWorld>,
    views: Query<(Entity, &ExtractedAirlight, &ExtractedView, &ExtractedCamera)>,
    adapter: Res<RenderAdapter>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let gpu = state.gpu.get_or_insert_with(|| Gpu::from_host(&adapter, device.wgpu_device(), &queue)).clone();
    let seen: HashSet<Entity> = views.iter().map(|v| v.0).collect();
    state.views.retain(|e, _| seen.contains(e));
    let medium = world.medium.unwrap_or_default();
    for (entity, airlight, view, camera) in &views {
        let size = camera.physical_viewport_size.unwrap_or(view.viewport.zw());
        let host = match crate::camera::host_camera(&view.clip_from_view, &view.world_from_view, size) {
            Ok(h) => h,
            Err(e) => {
                state.views.remove(&entity);
                state.say(e);
                continue;
            }
        };
        let k = crate::units::target_per_radiance(airlight.exposure as f64);
        let lights: Vec<Light> = world.lights.iter().map(|l| l.clone().with_power(l.power() * k)).collect();
        if (lights.is_empty() || medium.extinction == Vec3::ZERO) && world.sky.is_none() {
            // Nothing to scatter: the view is Bevy's own.
            state.views.remove(&entity);
            continue;
        }
        let built_for = BuiltFor {
            size: (size.x, size.y),
            format: view.target_format,
            method: airlight.settings.method,
            medium,
            sky: world.sky,
        };
        let updated = match state.views.get_mut(&entity) {
            Some(v) if v.built_for == built_for => update(v, &host, airlight, lights.clone(), &world, &medium),
            _ => Err(String::new()),
        };
        match updated {
            Ok(()) => continue,
            Err(e) if !e.is_empty() => state.say(e),
            Err(_) => {}
        }
        state.views.remove(&entity);
        let options = Options {
            quality: airlight.settings.quality,
            kernel: kernel(airlight.settings.method),
            ..Options::new(view.target_format)
        };
        let built = scene(&host, &medium, lights.clone(), &world.objects, world.sky)
            .and_then(|s| Embedded::new(&gpu, &s, &host, &options).map_err(|e| e.to_string()));
        match built {
            Ok(embedded) => {
                state.views.insert(
                    entity,
                    ViewState {
                        embedded,
                        built_for,
                        quality: airlight.settings.quality,
                        lights,
                        generation: world.generation,
                    },
                );
            }
            Err(e) => state.say(e),
        }
    }
}

/// The kernel of a method.
pub fn kernel(method: Method) -> Kernel {
    match method {
        Method::Dobashi2002 => Kernel::Dobashi2002,
        Method::Raymarch { steps } => Kernel::Raymarch { steps: steps.max(1), jitter: false, equiangular: true },
    }
}

/// A view's embedding brought to this frame in place; an error (said, then built anew) where
/// that failed.
fn update(
    v: &mut ViewState,
    host: &HostCamera,
    airlight: &ExtractedAirlight,
    lights: Vec<Light>,
    world: &ExtractedWorld,
    medium: &AirlightMedium,
) -> Result<(), String> {
    let e = &mut v.embedded;
    e.set_camera(host).map_err(|e| e.to_string())?;
    if lights != v.lights {
        if world.sky.is_some() {
            // The sun's light under the sky is the sky's (its transmittance): the sky's sun and
            // that light moved together, in place.
            let mut attenuated = lights.clone();
            let sun = sun_of(&mut attenuated, host, &medium.to_core()?)?;
            e.set_sun(&sun, &attenuated).map_err(|e| e.to_string())?;
        } else {
            e.set_lights(&lights).map_err(|e| e.to_string())?;
        }
        v.lights = lights;
    }
    if world.generation != v.generation {
        e.set_objects(&world.objects).map_err(|e| e.to_string())?;
        v.generation = world.generation;
    }
    if airlight.settings.quality != v.quality {
        e.set_quality(airlight.settings.quality).map_err(|e| e.to_string())?;
        v.quality = airlight.settings.quality;
    }
    Ok(())
}

/// Core3d, after the main pass: the beams over the view's colour.
pub fn draw(
    view: ViewQuery<(&ViewTarget, &ViewDepthStencilTexture), With<ExtractedAirlight>>,
    state: Res<AirlightViews>,
    mut ctx: RenderContext,
) {
    let entity = view.entity();
    let Some(v) = state.views.get(&entity) else { return };
    let (target, depth) = view.into_inner();
    let Some(depth) = depth.attachment.depth_stencil_views().depth_only_view() else { return };
    let images = HostImage { color: target.main_texture_view(), depth };
    let enc = ctx.command_encoder();
    enc.push_debug_group("airlight");
    if let Err(e) = v.embedded.encode(enc, &images) {
        warn_once!("airlight: {e}");
    }
    ctx.command_encoder().pop_debug_group();
}
