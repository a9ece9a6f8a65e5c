//! Geometry: boxes, the surface primitives the scene is made of, ray casting through a BVH,
//! mesh loading, and the exact shadow volumes the reference uses to find where a view ray is
//! lit.
//!
//! Uses: nothing; used by: `crate`, `geometry::accel`, `geometry::primitive`, `geometry::shadow`,
//! `medium`, `reference`, `scene`, `scene::validate::air`.

mod aabb;
mod accel;
pub mod mesh;
mod primitive;
pub mod shadow;

pub use aabb::Aabb;
pub use accel::{FlatNode, Geometry, Hit};
pub use primitive::{Primitive, Shape};
