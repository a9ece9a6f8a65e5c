//! The frame of any kind of scene: which renderers draw it, in which order.
//!
//! A scene with lights is drawn by the light beams ([`beams::Renderer`]); an atmosphere with no
//! lights by the sky alone ([`sky::SkyRenderer`]); an atmosphere with lights (sun shafts) by
//! the fused sky first, whose image the beams then show where rays leave the scene. This is the
//! one dispatcher the command line, the benchmarks, the viewer and the page share.
//!
//! Uses: `beams`, `budget`, `sky`; used by: `crate`.

use crate::beams::{self, Kernel};
use crate::sky::{self, SkyPipeline, SkySettings};
use crate::Gpu;
use airlight_core::camera::Camera;
use airlight_core::image::HdrImage;
use airlight_core::scene::Scene;

/// An edit a frame takes in place (the parts `controls::Controls::change_from` sorts out),
/// applied in this order: the method's settings, the lights (moved, turned or re-coned: the
/// scene with its new lights; otherwise their power alone), the camera.
#[derive(Default)]
pub struct Edit<'a> {
    pub settings: Option<(beams::Settings, Kernel)>,
    pub lights: Option<&'a Scene>,
    pub power: Option<&'a [airlight_core::light::Light]>,
    pub camera: Option<&'a Camera>,
}

/// A prepared GPU render of a scene.
// One per view, moved rarely: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
pub enum Frame {
    /// Light beams.
    Beams(beams::Renderer),
    /// The sky of an atmosphere without lights.
    Sky(sky::SkyRenderer),
    /// Sun shafts: the fused sky, then the beams of the sun under it.
    Shafts(sky::SkyRenderer, beams::Renderer),
}

impl Frame {
    /// Prepares `scene` for `kernel` with the beams' `settings`, or, for a sky without lights,
    /// the sky at `sky` (dobashi2002 is the fused sky, dobashi2002-planes the blended layers;
    /// the other kernels draw no skies and are refused with a message that names those that do).
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        settings: &beams::Settings,
        kernel: Kernel,
        sky: &SkySettings,
    ) -> Result<Frame, String> {
        crate::budget::check(gpu, scene, settings.shadow_resolution)?;
        if scene.atmosphere.is_some() && scene.lights.is_empty() {
            let pipeline = match kernel {
                Kernel::Dobashi2002 => SkyPipeline::Fused,
                Kernel::Dobashi2002Planes => SkyPipeline::Planes,
                other => {
                    return Err(format!(
                    "method {} does not render atmospheres; dobashi2002 (fused), dobashi2002-planes and reference do",
                    other.name()
                ))
                }
            };
            return sky::SkyRenderer::new(gpu, scene, sky, pipeline).map(Frame::Sky);
        }
        kernel.check(gpu)?;
        Ok(match beams::Renderer::under_sky(gpu, scene, settings, kernel) {
            (Some(sky), beams) => Frame::Shafts(sky, beams),
            (None, beams) => Frame::Beams(beams),
        })
    }

    /// Draws a frame and waits for it; its time (ms): the beams' GPU timestamps where the
    /// adapter has them, the sky's by the wall clock ([`Frame::timer`] says which).
    pub fn frame(&self) -> Option<f64> {
        match self {
            Frame::Beams(r) => r.frame(),
            Frame::Sky(r) => r.frame(),
            Frame::Shafts(sky, beams) => Some(sky.frame()? + beams.frame()?),
        }
    }

    /// Encodes and submits a frame without waiting for the sky (what a browser must do; the
    /// beams wait only where they read timestamps back).
    pub fn submit(&self) {
        match self {
            Frame::Beams(r) => {
                r.frame();
            }
            Frame::Sky(r) => r.submit(),
            Frame::Shafts(sky, beams) => {
                sky.submit();
                beams.frame();
            }
        }
    }

    /// Whether its sky holds a dragged sun's smaller table ([`crate::sky::SkyRenderer::is_dragged`]):
    /// the next frame without a change draws the full one.
    pub fn is_dragged(&self) -> bool {
        match self {
            Frame::Beams(_) => false,
            Frame::Sky(sky) | Frame::Shafts(sky, _) => sky.is_dragged(),
        }
    }

    /// How [`Frame::frame`] is timed.
    pub fn timer(&self) -> &'static str {
        match self {
            Frame::Beams(_) => "GPU timestamps",
            Frame::Sky(_) => "wall, submit to done",
            Frame::Shafts(..) => "wall (sky) + GPU timestamps (beams)",
        }
    }

    /// Moves the camera without rebuilding anything (see [`beams::Renderer::set_camera`] and
    /// [`sky::SkyRenderer::set_camera`]); an error, nothing changed, where a new frame is
    /// needed.
    pub fn set_camera(&mut self, cam: &Camera) -> Result<(), String> {
        match self {
            Frame::Beams(r) => r.set_camera(cam),
            Frame::Sky(r) => r.set_camera(cam),
            Frame::Shafts(sky, beams) => {
                // Both or neither: the beams first (they refuse more: a camera past the
                // table's reach), put back if the sky refuses.
                let before = *beams.camera();
                beams.set_camera(cam)?;
                sky.set_camera(cam).inspect_err(|_| {
                    let _ = beams.set_camera(&before);
                })
            }
        }
    }

    /// Changes the beams' method or settings without touching the scene's resources (see
    /// [`beams::Renderer::set_settings`]): no table or shadow face is built, and pipelines only
    /// for settings not drawn before. An error, nothing changed, for a sky without lights,
    /// whose settings are built in: build a new frame.
    pub fn set_settings(&mut self, settings: &beams::Settings, kernel: Kernel) -> Result<(), String> {
        match self {
            Frame::Beams(r) | Frame::Shafts(_, r) => r.set_settings(settings, kernel),
            Frame::Sky(_) => Err("a sky's settings are built in: build a new frame".into()),
        }
    }

    /// Changes the lights' power to `lights`'s without building anything (see
    /// [`beams::Renderer::set_light_power`]). An error, nothing changed, where more than the
    /// power changed, and under an atmosphere, whose sky the sun's light also sets.
    pub fn set_light_power(&mut self, lights: &[airlight_core::light::Light]) -> Result<(), String> {
        match self {
            Frame::Beams(r) => r.set_light_power(lights),
            Frame::Sky(_) | Frame::Shafts(..) => Err("the sky follows the sun's light: build a new frame".into()),
        }
    }

    /// Changes the lights, and under an atmosphere the sun, to `scene`'s (the scene as built in
    /// all but those: a sun-shaft scene's sun and the directional light the validation derives
    /// from it), rendering again only the shadow faces of the lights that changed (see
    /// [`beams::Renderer::set_lights`]); a moved sun rewrites the sky's parameters and its table
    /// of view directions is integrated again with the next frame
    /// ([`sky::SkyRenderer::set_sun`]): no pipeline, no column table. Returns the shadow faces
    /// rendered and whether the beams' table was built again. An error, nothing changed, where
    /// a new frame is needed.
    pub fn set_lights(&mut self, scene: &Scene) -> Result<(usize, bool), String> {
        let sun = |scene: &Scene| scene.sun.ok_or_else(|| "the scene has no [sun]: build a new frame".to_string());
        match self {
            Frame::Beams(r) => r.set_lights(scene),
            Frame::Sky(sky) => {
                if !scene.lights.is_empty() {
                    return Err("lights added to a sky: build a new frame".into());
                }
                sky.set_sun(&sun(scene)?).map(|_| (0, false))
            }
            Frame::Shafts(sky, beams) => {
                let sun = sun(scene)?;
                let changed = beams.set_lights(scene)?;
                sky.set_sun(&sun)?;
                Ok(changed)
            }
        }
    }

    /// Applies `edit` without building the frame again (see [`Frame::set_settings`],
    /// [`Frame::set_lights`], [`Frame::set_light_power`], [`Frame::set_camera`]). An error where a
    /// part is refused; the frame may then be partly changed, and a new one is needed.
    pub fn apply(&mut self, edit: &Edit) -> Result<(), String> {
        if let Some((s, k)) = &edit.settings {
            self.set_settings(s, *k)?;
        }
        if let Some(scene) = edit.lights {
            self.set_lights(scene)?;
        } else if let Some(power) = edit.power {
            self.set_light_power(power)?;
        }
        if let Some(camera) = edit.camera {
            self.set_camera(camera)?;
        }
        Ok(())
    }

    /// The fraction of the pixels the last frame computed by lit intervals (1 for the others).
    pub fn computed_fraction(&self) -> f64 {
        match self {
            Frame::Beams(r) | Frame::Shafts(_, r) => r.computed_fraction(),
            Frame::Sky(_) => 1.0,
        }
    }

    /// The image on the GPU (`vec4<f32>` per pixel) and its row stride (pixels), for display.
    pub fn image_buffer(&self) -> (&wgpu::Buffer, u32) {
        match self {
            Frame::Beams(r) | Frame::Shafts(_, r) => (r.image_buffer(), r.row_stride()),
            Frame::Sky(r) => (r.image_buffer(), r.row_stride()),
        }
    }

    /// The last frame's image, read back.
    pub fn image(&self) -> HdrImage {
        match self {
            Frame::Beams(r) | Frame::Shafts(_, r) => r.image(),
            Frame::Sky(r) => r.image(),
        }
    }
}
