//! Counts of the expensive things this crate builds: pipelines, scattering tables, shadow faces
//! (process-wide, monotonic). A frame builds none of them; the tests read them to show that a
//! camera move does not either ([`crate::beams::Renderer::set_camera`]).
//!
//! Uses: nothing; used by: `crate`, `beams::camera_pass`, `beams::methods`,
//! `beams::methods::dobashi2002::adaptive`, `embed::embedded`, `passes`, `q_table`, `shadow_maps`,
//! `shadow_maps::pyramid`, `sky::stages`.

use std::sync::atomic::{AtomicU64, Ordering};

static PIPELINES: AtomicU64 = AtomicU64::new(0);
static TABLES: AtomicU64 = AtomicU64::new(0);
static SHADOW_FACES: AtomicU64 = AtomicU64::new(0);

/// A snapshot of the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Builds {
    /// Compute and render pipelines created.
    pub pipelines: u64,
    /// Scattering tables (`q` tables) built.
    pub tables: u64,
    /// Shadow faces rendered (six per point light, one or six per spot, one per directional).
    pub shadow_faces: u64,
}

impl Builds {
    /// What was built since `before` (a snapshot taken earlier).
    pub fn since(&self, before: &Builds) -> Builds {
        Builds {
            pipelines: self.pipelines - before.pipelines,
            tables: self.tables - before.tables,
            shadow_faces: self.shadow_faces - before.shadow_faces,
        }
    }
}

/// The counts so far.
pub fn builds() -> Builds {
    Builds {
        pipelines: PIPELINES.load(Ordering::Relaxed),
        tables: TABLES.load(Ordering::Relaxed),
        shadow_faces: SHADOW_FACES.load(Ordering::Relaxed),
    }
}

/// `device.create_compute_pipeline`, counted.
pub(crate) fn compute_pipeline(d: &wgpu::Device, desc: &wgpu::ComputePipelineDescriptor) -> wgpu::ComputePipeline {
    PIPELINES.fetch_add(1, Ordering::Relaxed);
    d.create_compute_pipeline(desc)
}

/// `device.create_render_pipeline`, counted.
pub(crate) fn render_pipeline(d: &wgpu::Device, desc: &wgpu::RenderPipelineDescriptor) -> wgpu::RenderPipeline {
    PIPELINES.fetch_add(1, Ordering::Relaxed);
    d.create_render_pipeline(desc)
}

pub(crate) fn count_table() {
    TABLES.fetch_add(1, Ordering::Relaxed);
}

pub(crate) fn count_shadow_faces(n: usize) {
    SHADOW_FACES.fetch_add(n as u64, Ordering::Relaxed);
}
