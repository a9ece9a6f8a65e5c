//! # airlight-core
//!
//! The GPU-free heart of airlight: the scene format and its validation, the physics of single
//! scattering in a uniform participating medium (phase functions, lights, the medium), the
//! geometry and its ray casting, the converged CPU reference renderer, image I/O and the error
//! metrics that every GPU method is judged by.
//!
//! Data flows one way: a scene file is parsed and validated into a [`scene::Scene`]; the
//! [`reference`](mod@reference) renderer turns it into an [`image::HdrImage`] of linear radiance; the image is
//! written as float32 OpenEXR (the reference format) and as a tone-mapped PNG display copy.
//!
//! Units: lengths in scene units (metres), extinction and scattering coefficients per metre,
//! point and spot intensities in W/sr, directional irradiance in W/m^2, radiance in W/(m^2 sr).
//! RGB channels are three independent wavelengths. See `docs/method.md` for the integral.

pub mod assets;
pub mod atmosphere;
pub mod camera;
pub mod error;
pub mod geometry;
pub mod image;
pub mod light;
pub mod limits;
pub mod medium;
pub mod method;
pub mod metrics;
pub mod phase;
pub mod quadrature;
pub mod ray_selection;
pub mod reference;
pub mod scene;
pub mod tables;
pub mod texture;

/// Linear RGB triple; each channel is one wavelength. Units depend on use (radiance, albedo...).
pub type Rgb = glam::DVec3;
