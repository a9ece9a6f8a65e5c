//! The pre-integrated scattering table built on the GPU: the same cumulative rule, axes and
//! quadrature as [`airlight_core::tables::q_table`], in f32, one compute invocation per row.
//!
//! Uses: `readback`, `shader`, `stats`; used by: `crate`, `beams::resources`, `sky::params`.

use crate::readback::read_buffer;
use crate::Gpu;
use airlight_core::phase::Phase;
use airlight_core::tables::q_table::{QDomain, QMedium, U_STRETCH, V_FLOOR};
use wgpu::util::DeviceExt;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    pub(crate) sigma_t: [f32; 4],
    pub(crate) sigma_s: [f32; 4],
    pub(crate) u_max: f32,
    pub(crate) v_max: f32,
    pub(crate) nu: u32,
    pub(crate) nv: u32,
    pub(crate) model: u32,
    pub(crate) g: f32,
    pub(crate) stretch: f32,
    pub(crate) v_floor: f32,
}

/// The WGSL model number of a phase function (see `q_table.wgsl`).
pub fn phase_model(p: &Phase) -> u32 {
    use crate::shader::*;
    match p {
        Phase::Isotropic => PHASE_ISOTROPIC,
        Phase::Rayleigh => PHASE_RAYLEIGH,
        Phase::HenyeyGreenstein { .. } => PHASE_HENYEY_GREENSTEIN,
        Phase::Schlick { .. } => PHASE_SCHLICK,
        Phase::CornetteShanks { .. } => PHASE_CORNETTE_SHANKS,
    }
}

/// A table in a GPU storage buffer: `nu * nv` texels of `vec4<f32>` (rgb = H, a unused),
/// `u` fastest.
pub struct GpuQTable {
    pub domain: QDomain,
    pub buffer: wgpu::Buffer,
    /// What builds it again over another domain ([`GpuQTable::rebuild`]): the build pass, its
    /// bindings and uniform.
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    uniform: wgpu::Buffer,
}

/// The build pass's uniform for `domain` and `medium`.
fn params(domain: QDomain, medium: &QMedium) -> Params {
    Params {
        sigma_t: [medium.sigma_t.x as f32, medium.sigma_t.y as f32, medium.sigma_t.z as f32, 0.0],
        sigma_s: [medium.sigma_s.x as f32, medium.sigma_s.y as f32, medium.sigma_s.z as f32, 0.0],
        u_max: domain.u_max as f32,
        v_max: domain.v_max as f32,
        nu: domain.nu as u32,
        nv: domain.nv as u32,
        model: phase_model(&medium.phase),
        g: medium.phase.g() as f32,
        stretch: U_STRETCH as f32,
        v_floor: V_FLOOR as f32,
    }
}

impl GpuQTable {
    /// Builds the table on the GPU.
    pub fn build(gpu: &Gpu, domain: QDomain, medium: &QMedium) -> GpuQTable {
        assert!(domain.nu >= 2 && domain.nv >= 2, "a table needs at least 2 x 2 texels");
        crate::stats::count_table();
        let d = &gpu.device;
        let params = params(domain, medium);
        let uniform = d.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("q table params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let buffer = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("q table"),
            size: (domain.nu * domain.nv * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let source = format!("{}\n{}", crate::shader::physics(), include_str!("q_table.wgsl"));
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("q_table.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = crate::stats::compute_pipeline(
            d,
            &wgpu::ComputePipelineDescriptor {
                label: Some("q table build"),
                layout: None,
                module: &module,
                entry_point: Some("build"),
                compilation_options: Default::default(),
                cache: None,
            },
        );
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("q table bindings"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: buffer.as_entire_binding() },
            ],
        });
        let table = GpuQTable { domain, buffer, pipeline, bind, uniform };
        table.dispatch(gpu);
        table
    }

    /// Builds the table again over `domain` (of the same size) into the same buffer, with the
    /// same pass: for a light that moved, whose reach the table must now cover.
    pub(crate) fn rebuild(&mut self, gpu: &Gpu, domain: QDomain, medium: &QMedium) {
        assert_eq!((domain.nu, domain.nv), (self.domain.nu, self.domain.nv), "a table of the same size");
        crate::stats::count_table();
        gpu.queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&params(domain, medium)));
        self.domain = domain;
        self.dispatch(gpu);
    }

    /// Runs the build pass over the table's rows.
    fn dispatch(&self, gpu: &Gpu) {
        let d = &gpu.device;
        let (pipeline, bind, domain) = (&self.pipeline, &self.bind, self.domain);
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("q table build") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("q table build"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind, &[]);
            pass.dispatch_workgroups((domain.nv as u32).div_ceil(64), 1, 1);
        }
        gpu.queue.submit([enc.finish()]);
    }

    /// The texels, read back: `[r, g, b]` of `H` per texel, `u` fastest.
    pub fn read(&self, gpu: &Gpu) -> Vec<[f32; 3]> {
        let bytes = read_buffer(gpu, &self.buffer);
        let texels: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
        texels.iter().map(|t| [t[0], t[1], t[2]]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use airlight_core::tables::q_table::QTable;
    use airlight_core::Rgb;

    /// The GPU table equals the CPU table, texel by texel, to f32 accuracy.
    #[test]
    fn gpu_table_equals_cpu_table() {
        let Some(gpu) = Gpu::for_tests() else { return };
        let domain = QDomain { u_max: 20.0, v_max: 10.0, nu: 96, nv: 48 };
        for phase in [
            Phase::Isotropic,
            Phase::HenyeyGreenstein { g: 0.6 },
            Phase::CornetteShanks { g: 0.8 },
            Phase::Rayleigh,
            Phase::Schlick { g: -0.3 },
        ] {
            let medium = QMedium { sigma_t: Rgb::new(0.05, 0.1, 0.3), sigma_s: Rgb::new(0.04, 0.09, 0.2), phase };
            let cpu = QTable::build(domain, medium);
            let gpu_texels = GpuQTable::build(&gpu, domain, &medium).read(&gpu);
            assert_eq!(gpu_texels.len(), cpu.data.len());
            let scale = cpu.data.iter().map(|t| t.max_element()).fold(0.0, f64::max);
            let mut worst: f64 = 0.0;
            let mut at = 0;
            for (n, (g, c)) in gpu_texels.iter().zip(&cpu.data).enumerate() {
                for k in 0..3 {
                    let err = (g[k] as f64 - c[k]).abs() / (c[k].abs() + 1e-4 * scale);
                    if err > worst {
                        worst = err;
                        at = n;
                    }
                }
            }
            eprintln!(
                "worst at texel ({}, {}): {:?} vs {:?}",
                at % domain.nu,
                at / domain.nu,
                gpu_texels[at],
                cpu.data[at]
            );
            eprintln!("{phase:?}: GPU vs CPU table, worst relative difference {worst:.2e} on {}", gpu.adapter_name());
            assert!(worst < 2e-5, "{phase:?}: worst {worst}");
        }
    }
}
