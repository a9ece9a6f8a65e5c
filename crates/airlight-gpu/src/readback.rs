//! Reading a buffer back to the CPU.
//!
//! Uses: nothing; used by: `crate`, `beams::methods::dobashi2002::adaptive`,
//! `beams::methods::dobashi2002::planes`, `passes`, `q_table`, `sky::renderer`.

use crate::Gpu;

/// Copies `source` (which must have `COPY_SRC` usage) into a mappable buffer and returns its
/// bytes.
pub fn read_buffer(gpu: &Gpu, source: &wgpu::Buffer) -> Vec<u8> {
    read_range(gpu, source, 0, source.size())
}

/// `size` bytes of `source` from `offset` (both multiples of 4), as [`read_buffer`].
pub fn read_range(gpu: &Gpu, source: &wgpu::Buffer, offset: u64, size: u64) -> Vec<u8> {
    if gpu.lost().is_some() {
        panic!("{}", gpu.failure("a read-back", "the device was lost"));
    }
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback staging"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    enc.copy_buffer_to_buffer(source, offset, &staging, 0, size);
    gpu.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    staging.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    // A lost device fails here: the panic says so (the command line reports it, Gpu::lost).
    if let Err(e) = gpu.device.poll(wgpu::PollType::wait_indefinitely()) {
        panic!("{}", gpu.failure("a read-back", e));
    }
    if let Err(e) = rx.recv().map_err(|e| e.to_string()).and_then(|r| r.map_err(|e| e.to_string())) {
        panic!("{}", gpu.failure("a read-back", e));
    }
    let bytes = staging.get_mapped_range(..).expect("mapped").to_vec();
    staging.unmap();
    bytes
}
