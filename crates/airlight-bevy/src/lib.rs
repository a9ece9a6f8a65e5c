//! # airlight-bevy: airlight's light beams inside a Bevy app
//!
//! A plugin that draws the beams of a Bevy world's point, spot and directional lights through a
//! participating medium, with the volumetric shadows of the world's meshes, into a Bevy camera's
//! HDR target, on Bevy's own wgpu device (Bevy 0.20 and airlight share wgpu 30):
//!
//! ```no_run
//! use bevy::prelude::*;
//! use airlight_bevy::{Airlight, AirlightPlugin};
//! App::new()
//!     .add_plugins((DefaultPlugins, AirlightPlugin))
//!     .add_systems(Startup, |mut commands: Commands| {
//!         commands.spawn((Camera3d::default(), Airlight::default()));
//!     });
//! ```
//!
//! The algorithm is airlight's embedding ([`airlight_gpu::embed`]): after Bevy's main pass the
//! view's depth (reversed, infinite Z) gives each pixel's distance, its colour what leaves the
//! surface there; the beams' kernel (Dobashi, Yamamoto and Nishita 2002 as airlight builds it:
//! lit intervals from the lights' shadow maps integrated with a precomputed table) attenuates
//! that colour through the medium and adds the light scattered towards the eye; the result is
//! written back before Bevy's post-processing and tone mapping.
//!
//! - **Lights**: Bevy's `PointLight`, `SpotLight` and `DirectionalLight`, converted from lumens
//!   and lux to W/sr and W/m² at 683 lm/W ([`units`]; what maps and what does not: `lights.rs`).
//!   A light's `shadow_maps_enabled` says whether the meshes shadow it in the medium (off, Bevy's
//!   default, it lights the haze without shafts, as Bevy's `VolumetricFog` does).
//! - **Medium**: the resource [`AirlightMedium`] (extinction, albedo, phase; optional box).
//! - **Occluders**: every visible `Mesh3d` without `NotShadowCaster`, in world space; a moved mesh
//!   updates its triangles and renders again only the shadow faces that see where it was and is.
//! - **Camera**: [`Airlight`] on a `Camera3d` (preset and method); the plugin turns its MSAA off
//!   and its target to HDR.
//! - **Sky**: the resource [`AirlightSky`] adds the Earth's sky behind the geometry, the first
//!   `DirectionalLight` its sun, and the sun's light on the haze attenuated by the air; with a
//!   clear medium (extinction 0) the sky alone is drawn (the beams would add nothing).
//!
//! Limits: perspective cameras only (Bevy's reversed infinite projection) covering their whole
//! target; the beams' shadows come from the meshes' triangles, not Bevy's shadow maps (airlight
//! renders its own faces at the preset's resolution, for the lights whose `shadow_maps_enabled`
//! is on); lights have no range cut-off; alpha-masked
//! and transparent meshes occlude as opaque ones. With the sky, a moved sun builds nothing: the
//! sky's parameters are rewritten, its table of view directions integrated again and the sun's
//! shadow face rendered again.
//!
//! Uses: `camera`, `lights`, `occluders`, `render`, `settings`, `units`; used by: nothing.

mod camera;
pub mod lights;
pub mod occluders;
mod render;
pub mod scene;
pub mod headless;
mod settings;
pub mod units;

pub use airlight_gpu::beams::quality::Quality;
pub use camera::host_camera;
pub use settings::{Airlight, AirlightMedium, AirlightSky, Method, Phase};

use bevy::core_pipeline::core_3d::prepare_core_3d_depth_textures;
use bevy::core_pipeline::schedule::{Core3d, Core3dSystems};
use bevy::prelude::*;
use bevy::render::{ExtractSchedule, Render, RenderApp, RenderSystems};

/// Adds airlight to an app: cameras with [`Airlight`] get the beams of the world's lights.
pub struct AirlightPlugin;

impl Plugin for AirlightPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<occluders::Occluders>()
            .init_resource::<AirlightMedium>()
            .add_systems(PostUpdate, (render::configure_cameras, occluders::track.after(TransformSystems::Propagate)));
        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            return;
        };
        render_app
            .init_resource::<render::ExtractedWorld>()
            .init_resource::<render::AirlightViews>()
            .add_systems(ExtractSchedule, render::extract)
            .add_systems(
                Render,
                (
                    render::readable_depth.in_set(RenderSystems::Prepare).before(prepare_core_3d_depth_textures),
                    render::prepare.in_set(RenderSystems::Prepare),
                ),
            )
            .add_systems(Core3d, render::draw.after(Core3dSystems::MainPass).before(Core3dSystems::EarlyPostProcess));
    }
}
