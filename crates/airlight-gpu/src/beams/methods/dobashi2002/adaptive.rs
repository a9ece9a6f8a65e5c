//! Fewer rays: the lit-interval path on an adaptive subset of the pixels
//! (`dobashi2002/adaptive.wgsl`, ours).
//!
//! Every `coarse`-th pixel in x and y is computed exactly; each other pixel is interpolated
//! bilinearly from the four around it where their in-scattered radiance and ray ends agree
//! (within [`IntervalSettings::tolerance`](crate::beams::methods::dobashi2002::quality::IntervalSettings::tolerance) and
//! `depth_tolerance`), and listed otherwise, in its 8x8 tile's block in scan order; the listed
//! pixels are then computed exactly by an indirect dispatch, a workgroup a tile, so that each
//! SIMD group holds the same pixels every frame (a frame's image does not depend on the order
//! the GPU ran the tiles in). Four dispatches a frame, one buffer of state (the lattice, the
//! tiles' blocks and the tiles' list), and a 12-byte indirect buffer the tiles' count is copied
//! into.
//!
//! In the spirit of epipolar sampling with refinement at depth and radiance breaks (Engelhardt
//! and Dachsbacher 2010; Yusov 2013) and of reduced-resolution volumetrics with exact
//! recomputation of flagged pixels, but on the screen's own lattice, so nothing is resampled.
//!
//! Uses: `readback`, `stats`; used by: `beams::methods::dobashi2002`,
//! `beams::methods::dobashi2002::intervals`.

/// The four pipelines, their bind group and buffers.
pub(crate) struct AdaptivePasses {
    coarse: (wgpu::ComputePipeline, wgpu::BindGroup),
    fill: (wgpu::ComputePipeline, wgpu::BindGroup),
    args: (wgpu::ComputePipeline, wgpu::BindGroup),
    exact: (wgpu::ComputePipeline, wgpu::BindGroup),
    /// `Adaptive` in the shader: the pixels and tiles listed and the exact pass's dispatch
    /// (32 bytes), then the lattice's (L_s, t_1), the tiles' blocks and the tiles' list.
    state: wgpu::Buffer,
    /// The exact pass's workgroups (x, y, z), copied from `state` each frame.
    indirect: wgpu::Buffer,
    size: (u32, u32),
    lattice: (u32, u32),
}

/// The binding of the state buffer (`adaptive.wgsl`).
pub(crate) const STATE_BINDING: u32 = 20;

/// The state's header: pixels listed, the exact dispatch (x, y, z), tiles listed, padding.
const HEADER_BYTES: u64 = 32;

/// Cells (16 bytes) of a tile's block: its count and 64 pixel indices (`adaptive.wgsl`).
const TILE_CELLS: u64 = 17;

/// Bytes of the state for an image of `size` pixels and a lattice of `lattice` points: the
/// header, a cell per lattice point, a block per 8x8 tile and a cell per tile in the tiles'
/// list.
pub(crate) fn state_bytes(size: (u32, u32), lattice: (u32, u32)) -> u64 {
    let tiles = size.0.div_ceil(8) as u64 * size.1.div_ceil(8) as u64;
    HEADER_BYTES + 16 * lattice.0 as u64 * lattice.1 as u64 + 16 * (TILE_CELLS + 1) * tiles
}

/// Lattice points along an axis of `size` pixels at spacing `f`: ceil((size - 1) / f) + 1.
pub(crate) fn lattice_points(size: u32, f: u32) -> u32 {
    (size.max(1) - 1).div_ceil(f) + 1
}

impl AdaptivePasses {
    /// Builds the passes over `module` (which holds `adaptive.wgsl`'s entry points) with the
    /// lit-interval kernel's bindings `entries` (the state buffer is added here) and its
    /// pipeline-overridable `constants`, for an image of `size` pixels and lattice spacing `f`.
    pub(crate) fn new(
        d: &wgpu::Device,
        module: &wgpu::ShaderModule,
        entries: &[wgpu::BindGroupEntry],
        constants: &[(&str, f64)],
        size: (u32, u32),
        f: u32,
    ) -> AdaptivePasses {
        let lattice = (lattice_points(size.0, f), lattice_points(size.1, f));
        let state = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("adaptive lattice and exact lists"),
            size: state_bytes(size, lattice),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let indirect = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exact pass dispatch"),
            size: 12,
            usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let options = wgpu::PipelineCompilationOptions { constants, ..Default::default() };
        let mut entries = entries.to_vec();
        entries.push(wgpu::BindGroupEntry { binding: STATE_BINDING, resource: state.as_entire_binding() });
        // Each entry point binds the same resources (`same_bindings` in the shader), so the one
        // list of entries fits each pipeline's derived layout.
        let pass = |label: &str, entry: &str| {
            let pipeline = crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module,
                    entry_point: Some(entry),
                    compilation_options: options.clone(),
                    cache: None,
                },
            );
            let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            });
            (pipeline, bind)
        };
        // The lattice and exact entry points each inline the whole lit-interval kernel: the
        // driver's compile of each is most of a render's set-up on lavapipe (0.7-0.8 s each at
        // stage's settings), so where threads exist the two are built at once.
        let (coarse, exact) = both(
            || pass("adaptive: lattice", "coarse_intervals"),
            || pass("adaptive: exact pixels", "exact_intervals"),
        );
        let fill = pass("adaptive: fill", "fill_intervals");
        let args = pass("adaptive: exact dispatch", "exact_args");
        AdaptivePasses { coarse, fill, args, exact, state, indirect, size, lattice }
    }

    /// Records the frame's four dispatches; `end` writes the closing timestamp.
    pub(crate) fn encode(&self, enc: &mut wgpu::CommandEncoder, end: Option<wgpu::ComputePassTimestampWrites>) {
        enc.clear_buffer(&self.state, 0, Some(HEADER_BYTES));
        {
            let mut pass = enc
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("adaptive"), timestamp_writes: None });
            for ((pipeline, bind), groups) in [
                (&self.coarse, (self.lattice.0.div_ceil(8), self.lattice.1.div_ceil(8))),
                (&self.fill, (self.size.0.div_ceil(8), self.size.1.div_ceil(8))),
                (&self.args, (1, 1)),
            ] {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bind, &[]);
                pass.dispatch_workgroups(groups.0, groups.1, 1);
            }
        }
        enc.copy_buffer_to_buffer(&self.state, 4, &self.indirect, 0, 12);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("adaptive: exact pixels"),
            timestamp_writes: end,
        });
        pass.set_pipeline(&self.exact.0);
        pass.set_bind_group(0, &self.exact.1, &[]);
        pass.dispatch_workgroups_indirect(&self.indirect, 0);
    }

    /// The pixels the last frame computed: the lattice's and the listed ones (read back).
    pub(crate) fn computed(&self, gpu: &crate::Gpu) -> u64 {
        let bytes = crate::readback::read_range(gpu, &self.state, 0, 4);
        let listed = u32::from_le_bytes(bytes[..4].try_into().expect("4 bytes"));
        self.lattice.0 as u64 * self.lattice.1 as u64 + listed as u64
    }
}

/// `a()` and `b()`, on two threads.
#[cfg(not(target_arch = "wasm32"))]
fn both<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    std::thread::scope(|s| {
        let first = s.spawn(a);
        let second = b();
        (first.join().expect("a pipeline build does not panic"), second)
    })
}

/// `a()` then `b()`: the web's wasm32 has no threads (and its wgpu objects are not `Send`).
#[cfg(target_arch = "wasm32")]
fn both<A, B>(a: impl FnOnce() -> A, b: impl FnOnce() -> B) -> (A, B) {
    (a(), b())
}


#[cfg(test)]
mod tests {
    use super::lattice_points;

    #[test]
    fn the_lattice_covers_the_last_pixel() {
        // Pixels 0, 4, 8 and 9 (the last) of 10 at spacing 4; 0, 4, 8 of 9.
        assert_eq!(lattice_points(10, 4), 4);
        assert_eq!(lattice_points(9, 4), 3);
        assert_eq!(lattice_points(1, 4), 1);
        assert_eq!(lattice_points(300, 1), 300);
    }
}
