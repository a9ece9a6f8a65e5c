//! Counts of the expensive things this crate builds: pipelines, scattering tables, shadow faces,
//! the sky's column tables (process-wide, monotonic). A frame builds none of them; the tests
//! read them to show that a camera move does not either
//! ([`crate::beams::Renderer::set_camera`]). Beside them, the sky's tables of view directions
//! integrated ([`sky_view_tables`]) and its tables of rays from space ([`sky_space_tables`]), a
//! frame's work, which a moved sun or camera asks for.
//!
//! Uses: nothing; used by: `crate`, `beams::camera_pass`, `beams::fragment`, `beams::methods`,
//! `beams::methods::dobashi2002::adaptive`, `beams::scattering`, `embed::embedded`, `passes`,
//! `q_table`, `shadow_maps`, `shadow_maps::pyramid`, `sky::fragment`, `sky::renderer`,
//! `sky::stages`.

use std::sync::atomic::{AtomicU64, Ordering};

static PIPELINES: AtomicU64 = AtomicU64::new(0);
static TABLES: AtomicU64 = AtomicU64::new(0);
static SHADOW_FACES: AtomicU64 = AtomicU64::new(0);
static SKY_COLUMNS: AtomicU64 = AtomicU64::new(0);
static SKY_VIEW_TABLES: AtomicU64 = AtomicU64::new(0);
static SKY_SPACE_TABLES: AtomicU64 = AtomicU64::new(0);
/// Wall time spent in pipeline creation (ns): where a driver compiles its shaders.
static PIPELINE_NANOS: AtomicU64 = AtomicU64::new(0);
/// Wall time spent in shader-module creation (ns): parsing and validating WGSL.
static SHADER_NANOS: AtomicU64 = AtomicU64::new(0);

/// A snapshot of the counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Builds {
    /// Compute and render pipelines created.
    pub pipelines: u64,
    /// Scattering tables (`q` tables) built.
    pub tables: u64,
    /// Shadow faces rendered (six per point light, one or six per spot, one per directional).
    pub shadow_faces: u64,
    /// The sky's column-density tables built (one per sky renderer).
    pub sky_columns: u64,
}

impl Builds {
    /// What was built since `before` (a snapshot taken earlier).
    pub fn since(&self, before: &Builds) -> Builds {
        Builds {
            pipelines: self.pipelines - before.pipelines,
            tables: self.tables - before.tables,
            shadow_faces: self.shadow_faces - before.shadow_faces,
            sky_columns: self.sky_columns - before.sky_columns,
        }
    }
}

/// The counts so far.
pub fn builds() -> Builds {
    Builds {
        pipelines: PIPELINES.load(Ordering::Relaxed),
        tables: TABLES.load(Ordering::Relaxed),
        shadow_faces: SHADOW_FACES.load(Ordering::Relaxed),
        sky_columns: SKY_COLUMNS.load(Ordering::Relaxed),
    }
}

/// The sky's tables of view directions integrated so far, process-wide: each recorded into a
/// frame (the first frame's, and again after the camera climbed or the sun moved). A frame's
/// work rather than a build, so not among [`Builds`]: what a moved sun costs.
pub fn sky_view_tables() -> u64 {
    SKY_VIEW_TABLES.load(Ordering::Relaxed)
}

/// The sky's tables of rays from space integrated so far, process-wide (the first frame's, and
/// again after the camera moved or the sun moved other than about the camera's zenith).
pub fn sky_space_tables() -> u64 {
    SKY_SPACE_TABLES.load(Ordering::Relaxed)
}

/// The wall time (s) spent creating pipelines so far, process-wide: the part of a renderer's
/// set-up that is the driver compiling shaders (`airlight render` reports it; 0 on the web).
pub fn pipeline_seconds() -> f64 {
    PIPELINE_NANOS.load(Ordering::Relaxed) as f64 * 1e-9
}

/// The wall time (s) spent creating shader modules so far, process-wide (naga parsing and
/// validating the WGSL; its translation for the driver happens with the pipeline).
pub fn shader_seconds() -> f64 {
    SHADER_NANOS.load(Ordering::Relaxed) as f64 * 1e-9
}

/// `device.create_shader_module`, timed, with every runtime check wgpu adds but the forced loop
/// bounds: wgpu by default gives every loop a 64-bit iteration counter so that a driver may
/// not assume a loop ends, and on lavapipe that counter costs the beams' two large kernels
/// 40 % of their compile time (stage at the interactive preset: 1.9-2.9 s against 0.9-1.6 s a
/// pipeline, alternated three times; docs/results.md, issue 26). Without it a shader's loops
/// must end, which airlight's do: each is bounded by a count (the map walk by `MAX_WALK` steps
/// a face, the BVH walks by twice the nodes, the rest by their arrays' or tables' sizes). The
/// bounds checks on buffers and the integer division checks stay.
pub(crate) fn shader_module(d: &wgpu::Device, desc: wgpu::ShaderModuleDescriptor) -> wgpu::ShaderModule {
    let mut checks = wgpu::ShaderRuntimeChecks::checked();
    checks.force_loop_bounding = false;
    // SAFETY: every loop of airlight's shaders ends (above); the other checks are kept.
    timed(&SHADER_NANOS, || unsafe { d.create_shader_module_trusted(desc, checks) })
}

/// Runs `f` (a pipeline's creation), counted and timed.
fn timed_build<T>(f: impl FnOnce() -> T) -> T {
    PIPELINES.fetch_add(1, Ordering::Relaxed);
    timed(&PIPELINE_NANOS, f)
}

/// Runs `f`, adding its wall time (ns) to `total`.
#[cfg(not(target_arch = "wasm32"))]
fn timed<T>(total: &AtomicU64, f: impl FnOnce() -> T) -> T {
    let start = std::time::Instant::now();
    let r = f();
    total.fetch_add(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
    r
}

/// Runs `f` untimed: on the web's wasm32 `std::time::Instant::now` panics (no clock), which
/// stopped the page before its first frame.
#[cfg(target_arch = "wasm32")]
fn timed<T>(_total: &AtomicU64, f: impl FnOnce() -> T) -> T {
    f()
}

/// `device.create_compute_pipeline`, counted and timed.
pub(crate) fn compute_pipeline(d: &wgpu::Device, desc: &wgpu::ComputePipelineDescriptor) -> wgpu::ComputePipeline {
    timed_build(|| d.create_compute_pipeline(desc))
}

/// `device.create_render_pipeline`, counted and timed.
pub(crate) fn render_pipeline(d: &wgpu::Device, desc: &wgpu::RenderPipelineDescriptor) -> wgpu::RenderPipeline {
    timed_build(|| d.create_render_pipeline(desc))
}

pub(crate) fn count_table() {
    TABLES.fetch_add(1, Ordering::Relaxed);
}

pub(crate) fn count_shadow_faces(n: usize) {
    SHADOW_FACES.fetch_add(n as u64, Ordering::Relaxed);
}

pub(crate) fn count_sky_columns() {
    SKY_COLUMNS.fetch_add(1, Ordering::Relaxed);
}

pub(crate) fn count_sky_view_table() {
    SKY_VIEW_TABLES.fetch_add(1, Ordering::Relaxed);
}

pub(crate) fn count_sky_space_table() {
    SKY_SPACE_TABLES.fetch_add(1, Ordering::Relaxed);
}
