//! The shaders' small pure functions against their CPU twins in airlight-core, as Bruneton
//! tests his shaders: each WGSL function runs in a one-dispatch kernel over a grid of inputs
//! (one invocation each), and its f32 result is held to the core's f64 function. A WGSL
//! function names its twin in the comment above it (`physics.wgsl`, `fused.wgsl`).
//!
//! Covered: the phase functions (every model, g over [-0.9, 0.9], cos θ over [-1, 1]), the spot
//! profile, the ray-sphere hit, the box interval, the path length inside a bounded medium, the
//! directional slab's closed form, the table's slab lookup `q` (the GPU reading the CPU's table,
//! so that only the lookup is compared) and the sub-plane count.
//! Needs a GPU (lavapipe in CI): without one the tests skip, or fail with
//! `AIRLIGHT_REQUIRE_GPU=1`.

use crate::beams::{MediumParams, Params};
use crate::Gpu;
use airlight_core::geometry::{Aabb, Shape};
use airlight_core::phase::Phase;
use airlight_core::tables::q_table::{QDomain, QMedium, QTable, U_STRETCH, V_FLOOR};
use airlight_core::Rgb;
use glam::DVec3;
use wgpu::util::DeviceExt;

/// The kernels: each reads its inputs from `twin_in` (a fixed number of vec4 per case) and
/// writes one vec4 per case. Bindings 40 and 41 stay clear of the beams' own.
const KERNELS: &str = r#"
@group(0) @binding(40) var<storage, read> twin_in: array<vec4<f32>>;
@group(0) @binding(41) var<storage, read_write> twin_out: array<vec4<f32>>;

fn case_index(id: vec3<u32>) -> i32 {
    if id.x >= arrayLength(&twin_out) { return -1; }
    return i32(id.x);
}

@compute @workgroup_size(64)
fn phase_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let a = twin_in[i];
    twin_out[i] = vec4<f32>(phase_eval(u32(a.x), a.y, a.z), 0.0, 0.0, 0.0);
}

@compute @workgroup_size(64)
fn spot_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let a = twin_in[i];
    twin_out[i] = vec4<f32>(spot_profile(a.x, a.y, a.z), 0.0, 0.0, 0.0);
}

@compute @workgroup_size(64)
fn sphere_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let t = sphere_hit(twin_in[3 * i].xyz, twin_in[3 * i + 1].xyz, twin_in[3 * i + 2]);
    twin_out[i] = vec4<f32>(t, 0.0, 0.0, 0.0);
}

@compute @workgroup_size(64)
fn box_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let o = twin_in[4 * i].xyz;
    let d = twin_in[4 * i + 1].xyz;
    let iv = box_interval(o, d, twin_in[4 * i + 2].xyz, twin_in[4 * i + 3].xyz);
    var m: MediumParams;
    m.bounds_min = vec4<f32>(twin_in[4 * i + 2].xyz, 1.0);
    m.bounds_max = twin_in[4 * i + 3];
    // The segment from o to o + 10 d, inside the box.
    twin_out[i] = vec4<f32>(iv, length_inside(m, o, o + 10.0 * d), 0.0);
}

@compute @workgroup_size(64)
fn directional_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let a = twin_in[2 * i];
    let b = twin_in[2 * i + 1];
    twin_out[i] = vec4<f32>(directional_slab(a.x, a.y, a.z, a.w, b.x), 0.0);
}

@compute @workgroup_size(64)
fn q_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let a = twin_in[i];
    twin_out[i] = vec4<f32>(q_slab(a.x, a.y, a.z), 0.0);
}

@compute @workgroup_size(64)
fn sub_plane_twin(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = case_index(id);
    if i < 0 { return; }
    let a = twin_in[i];
    twin_out[i] = vec4<f32>(f32(sub_plane_count(a.x, a.y, 0u)), 0.0, 0.0, 0.0);
}
"#;

/// The beams' shader library and the fused kernel's functions, then [`KERNELS`].
fn source() -> String {
    format!(
        "{}\n{}\n{}\n{}\n{}\n{KERNELS}",
        crate::shader::physics(),
        crate::shader::LOOKUPS,
        include_str!("beams/beams.wgsl"),
        crate::shader::OCCLUDERS,
        include_str!("beams/methods/dobashi2002/fused.wgsl"),
    )
}

/// What a kernel binds beside its inputs and outputs: the beams' `params` (binding 0), `medium`
/// (1) and `q_table` (5) (and an empty `slab_m`, 11).
struct Bound<'a> {
    params: &'a Params,
    medium: &'a MediumParams,
    table: &'a [[f32; 4]],
}

/// Runs `entry` over `cases` cases with `inputs` (row-major, a fixed number per case) and
/// returns one vec4 per case.
fn run(gpu: &Gpu, entry: &str, inputs: &[[f32; 4]], cases: usize, bound: &Bound) -> Vec<[f32; 4]> {
    let d = &gpu.device;
    let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("twins"),
        source: wgpu::ShaderSource::Wgsl(source().into()),
    });
    let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    let init = |label, contents: &[u8], usage| {
        d.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    };
    let input = init("twin inputs", bytemuck::cast_slice(inputs), wgpu::BufferUsages::STORAGE);
    let output = d.create_buffer(&wgpu::BufferDescriptor {
        label: Some("twin outputs"),
        size: 16 * cases as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let params = init("params", bytemuck::bytes_of(bound.params), wgpu::BufferUsages::UNIFORM);
    let medium = init("medium", bytemuck::bytes_of(bound.medium), wgpu::BufferUsages::UNIFORM);
    let table = init("q table", bytemuck::cast_slice(bound.table), wgpu::BufferUsages::STORAGE);
    // Only the bindings the entry point uses are in its layout.
    let uses = |name: &str| match entry {
        "directional_twin" => name == "medium",
        "q_twin" => ["params", "medium", "table"].contains(&name),
        // Its per-slab branch reads `slab_m`.
        "sub_plane_twin" => ["params", "slab_m"].contains(&name),
        _ => false,
    };
    let mut entries = vec![
        wgpu::BindGroupEntry { binding: 40, resource: input.as_entire_binding() },
        wgpu::BindGroupEntry { binding: 41, resource: output.as_entire_binding() },
    ];
    let slab_m = init("m_k per slab", &[0u8; 16], wgpu::BufferUsages::STORAGE);
    for (name, binding, buffer) in
        [("params", 0, &params), ("medium", 1, &medium), ("table", 5, &table), ("slab_m", 11, &slab_m)]
    {
        if uses(name) {
            entries.push(wgpu::BindGroupEntry { binding, resource: buffer.as_entire_binding() });
        }
    }
    let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(entry),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &entries,
    });
    let mut enc = d.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups((cases as u32).div_ceil(64), 1, 1);
    }
    gpu.queue.submit([enc.finish()]);
    bytemuck::cast_slice::<u8, [f32; 4]>(&crate::readback::read_buffer(gpu, &output)).to_vec()
}

/// A medium record with extinction `sigma_t` (1/m), unbounded.
fn medium(sigma_t: [f32; 3]) -> MediumParams {
    MediumParams {
        sigma_t: [sigma_t[0], sigma_t[1], sigma_t[2], 0.0],
        sigma_s: [0.0; 4],
        bounds_min: [0.0; 4],
        bounds_max: [0.0; 4],
        model: 0,
        g: 0.0,
        _pad: [0.0; 2],
    }
}

/// The largest error of `gpu` against `cpu` over the cases, relative to `scale` (or, where it
/// is larger, the CPU value itself), with the worst case's index.
fn worst(gpu: impl Iterator<Item = f64>, cpu: impl Iterator<Item = f64>, scale: f64) -> (f64, usize) {
    gpu.zip(cpu).map(|(g, c)| (g - c).abs() / c.abs().max(scale)).enumerate().fold((0.0, 0), |(e, k), (i, x)| {
        if x > e || x.is_nan() {
            (x, i)
        } else {
            (e, k)
        }
    })
}

/// A deterministic sequence in [0, 1) (a Weyl sequence of the golden ratio).
fn uniform(i: usize, dim: usize) -> f64 {
    let alpha = [0.618_033_988_749_895, 0.754_877_666_246_693, 0.569_840_290_998_053, 0.438_289_0][dim % 4];
    (0.5 + alpha * (i as f64 + 1.0) * (dim as f64 + 1.0)).fract()
}

fn empty_params() -> Params {
    bytemuck::Zeroable::zeroed()
}

/// What every test but the table's binds.
fn nothing_bound<'a>(params: &'a Params, medium: &'a MediumParams) -> Bound<'a> {
    Bound { params, medium, table: &[[0.0; 4]] }
}

#[test]
fn phase_functions_and_the_spot_profile_against_the_core() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let (params, m) = (empty_params(), medium([0.1; 3]));
    let bound = nothing_bound(&params, &m);
    let mut inputs = Vec::new();
    let mut phases = Vec::new();
    for g in [-0.9, -0.5, 0.0, 0.3, 0.7, 0.9] {
        for p in [
            Phase::Isotropic,
            Phase::Rayleigh,
            Phase::HenyeyGreenstein { g },
            Phase::Schlick { g },
            Phase::CornetteShanks { g },
        ] {
            for k in 0..=64 {
                let c = -1.0 + 2.0 * k as f64 / 64.0;
                inputs.push([crate::q_table::phase_model(&p) as f32, g as f32, c as f32, 0.0]);
                // The twin at the cosine the GPU sees.
                phases.push(p.eval(c as f32 as f64));
            }
        }
    }
    let out = run(&gpu, "phase_twin", &inputs, inputs.len(), &bound);
    let (e, i) = worst(out.iter().map(|o| o[0] as f64), phases.iter().copied(), 0.0);
    eprintln!("phase functions: {} cases, largest relative error {e:.1e} (case {i}: {:?})", inputs.len(), inputs[i]);
    assert!(e < 2e-5, "phase: {e:e} at {:?}: gpu {} cpu {}", inputs[i], out[i][0], phases[i]);

    let mut inputs = Vec::new();
    let mut profile = Vec::new();
    for (cone, edge) in [(0.5f64, 0.0f64), (0.5, 0.1), (0.3, 0.3), (1.2, 0.05)] {
        for k in 0..=200 {
            let theta = 1.5 * k as f64 / 200.0;
            let (theta, cone, edge) = (theta as f32, cone as f32, edge as f32);
            inputs.push([theta, cone, edge, 0.0]);
            profile.push(airlight_core::light::spot_profile(theta as f64, cone as f64, edge as f64));
        }
    }
    let out = run(&gpu, "spot_twin", &inputs, inputs.len(), &bound);
    let (e, i) = worst(out.iter().map(|o| o[0] as f64), profile.iter().copied(), 1.0);
    eprintln!("spot profile: {} cases, largest error {e:.1e}", inputs.len());
    assert!(e < 1e-5, "spot profile: {e:e} at {:?}", inputs[i]);
}

#[test]
fn ray_sphere_box_and_inside_length_against_the_core() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let (params, m) = (empty_params(), medium([0.1; 3]));
    let bound = nothing_bound(&params, &m);
    let n = 2000;
    let v3 = |i: usize, d: usize, s: f64| {
        DVec3::new(uniform(i, d) - 0.5, uniform(i, d + 1) - 0.5, uniform(i, d + 2) - 0.5) * s
    };
    let f4 = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
    // As the GPU sees them: every input rounded to f32 first.
    let r = |v: DVec3| v.as_vec3().as_dvec3();
    let (mut spheres, mut boxes) = (Vec::new(), Vec::new());
    let (mut hits, mut intervals, mut inside) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let o = r(v3(i, 0, 8.0));
        let d = r(v3(i, 3, 2.0).normalize_or(DVec3::X));
        // Spheres near the ray's origin, so that about half are hit, some from inside.
        let c = r(o + d * (4.0 * uniform(i, 6)) + v3(i, 7, 3.0));
        let radius = (0.2 + 1.5 * uniform(i, 8)) as f32 as f64;
        spheres.extend([f4(o, 0.0), f4(d, 0.0), f4(c, radius)]);
        let shape = Shape::Sphere { center: c, radius };
        hits.push(shape.intersect(o, d, 0.0, f64::INFINITY).map_or(-1.0, |(t, _)| t));
        // Boxes about points near the ray, so that about half are met.
        let centre = o + d * (6.0 * uniform(i, 9)) + v3(i, 10, 3.0);
        let half = DVec3::new(0.1, 0.1, 0.1) + v3(i, 12, 3.0).abs();
        let (lo, hi) = (r(centre - half), r(centre + half));
        boxes.extend([f4(o, 0.0), f4(d, 0.0), f4(lo, 0.0), f4(hi, 0.0)]);
        let b = Aabb { min: lo, max: hi };
        intervals.push(b.ray_interval(o, d, 0.0, f64::INFINITY));
        let medium = airlight_core::medium::Medium {
            sigma_t: Rgb::ONE,
            albedo: Rgb::ONE,
            phase: Phase::Isotropic,
            bounds: Some(b),
        };
        inside.push(medium.length_inside(o, o + 10.0 * d));
    }
    let out = run(&gpu, "sphere_twin", &spheres, n, &bound);
    // A hit at grazing incidence may be missed in f32 (or found): compare where both agree that
    // the ray hits or misses by a margin, and count the others.
    let (e, i) = worst(out.iter().map(|o| o[0] as f64), hits.iter().copied(), 1.0);
    let hit = hits.iter().filter(|t| **t >= 0.0).count();
    eprintln!("ray-sphere: {n} rays, {hit} hits, largest error {e:.1e} (m, or relative past 1 m)");
    assert!(e < 1e-3, "sphere: {e:e} at case {i}: gpu {} cpu {}", out[i][0], hits[i]);
    assert!(hit > n / 5 && hit < n * 4 / 5, "{hit} of {n} rays hit: the grid tests both");

    let out = run(&gpu, "box_twin", &boxes, n, &bound);
    let mut met = 0;
    let mut err: f64 = 0.0;
    for (k, (o, cpu)) in out.iter().zip(&intervals).enumerate() {
        let gpu_meets = o[1] > o[0];
        match cpu {
            Some((t0, t1)) if t1 - t0 > 1e-3 => {
                met += 1;
                assert!(gpu_meets, "box {k}: the GPU misses {cpu:?}");
                err = err.max((o[0] as f64 - t0).abs().max((o[1] as f64 - t1).abs()) / t1.max(1.0));
            }
            None => assert!(
                !gpu_meets || o[1] - o[0] < 1e-3,
                "box {k}: the GPU meets ({}, {}) where the core misses",
                o[0],
                o[1]
            ),
            _ => {}
        }
        let e = (o[2] as f64 - inside[k]).abs() / inside[k].max(1.0);
        assert!(e < 1e-4, "inside length {k}: gpu {} cpu {}", o[2], inside[k]);
    }
    eprintln!("box interval: {n} rays, {met} meet their box, largest error {err:.1e}; inside lengths within 1e-4");
    assert!(err < 1e-4 && met > n / 5 && met < n * 4 / 5, "box: {err:e}, {met} of {n} meet");
}

#[test]
fn directional_slab_table_slab_and_sub_plane_count_against_the_core() {
    let Some(gpu) = Gpu::for_tests() else { return };
    let sigma = [0.02f32, 0.3, 2.0];
    let m = medium(sigma);
    let params = empty_params();
    let bound = nothing_bound(&params, &m);
    // directional_slab(t0, t_a, dt, s_a, k) = slab(σ, s_a - k (t_a - t0), k, t_a - t0, t_a - t0 + dt).
    let (mut inputs, mut cpu) = (Vec::new(), Vec::new());
    for i in 0..600 {
        let t0 = (3.0 * uniform(i, 0)) as f32;
        let ta = t0 + (10.0 * uniform(i, 1)) as f32;
        let dt = (10f64.powf(-4.0 + 5.0 * uniform(i, 2))) as f32;
        let sa = (5.0 * uniform(i, 3)) as f32;
        let k = (-0.9 + 3.0 * uniform(i, 4)) as f32;
        inputs.extend([[t0, ta, dt, sa], [k, 0.0, 0.0, 0.0]]);
        let (t0, ta, dt, sa, k) = (t0 as f64, ta as f64, dt as f64, sa as f64, k as f64);
        cpu.push(
            sigma.map(|s| {
                airlight_core::tables::directional::slab(s as f64, sa - k * (ta - t0), k, ta - t0, ta - t0 + dt)
            }),
        );
    }
    let out = run(&gpu, "directional_twin", &inputs, cpu.len(), &bound);
    let (e, i) = worst(
        out.iter().flat_map(|o| o[..3].iter().map(|x| *x as f64)),
        cpu.iter().flat_map(|c| c.iter().copied()),
        1e-30,
    );
    eprintln!("directional slab: {} cases x 3 channels, largest relative error {e:.1e}", cpu.len());
    assert!(e < 1e-4, "directional slab: {e:e} at {:?}", inputs[2 * (i / 3)]);

    // The table's slab: the GPU reading the CPU's table through the beams' `params`.
    let domain = QDomain::recommended(30.0, 20.0);
    let qm = QMedium {
        sigma_t: Rgb::new(sigma[0] as f64, sigma[1] as f64, sigma[2] as f64),
        sigma_s: Rgb::new(0.01, 0.2, 1.5),
        phase: Phase::HenyeyGreenstein { g: 0.6 },
    };
    let table = QTable::build(domain, qm);
    let texels: Vec<[f32; 4]> = table.data.iter().map(|h| [h.x as f32, h.y as f32, h.z as f32, 0.0]).collect();
    let mut p = empty_params();
    (p.u_max, p.v_max, p.nu, p.nv) = (domain.u_max as f32, domain.v_max as f32, domain.nu as u32, domain.nv as u32);
    (p.stretch, p.v_floor) = (U_STRETCH as f32, V_FLOOR as f32);
    let (mut inputs, mut cpu) = (Vec::new(), Vec::new());
    for i in 0..800 {
        let u = (-25.0 + 50.0 * uniform(i, 0)) as f32;
        let v = (20.0 * uniform(i, 1).powi(2)) as f32;
        let dt = (0.01 + 5.0 * uniform(i, 2)) as f32;
        inputs.push([u, v, dt, 0.0]);
        cpu.push(table.q(u as f64, v as f64, dt as f64));
    }
    let out = run(&gpu, "q_twin", &inputs, cpu.len(), &Bound { params: &p, medium: &m, table: &texels });
    // Relative to the channel's largest value over the cases: a difference of two nearly equal
    // table values loses f32 digits where the slab is tiny against H.
    let peak = (0..3).map(|c| cpu.iter().map(|q| q[c]).fold(0.0, f64::max)).collect::<Vec<_>>();
    let mut e: f64 = 0.0;
    for (o, q) in out.iter().zip(&cpu) {
        for c in 0..3 {
            e = e.max((o[c] as f64 - q[c]).abs() / peak[c]);
        }
    }
    eprintln!("table slab q: {} cases, largest error {e:.1e} of the channel's peak", cpu.len());
    assert!(e < 1e-4, "q: {e:e}");

    // The sub-plane count: clamp(ceil(I / budget), 1, cap), the per-pixel rule.
    let mut p = empty_params();
    p.cap = 256;
    let (mut inputs, mut cpu) = (Vec::new(), Vec::new());
    for i in 0..500 {
        let intensity = 10f64.powf(-6.0 + 8.0 * uniform(i, 0)) as f32;
        let budget = 10f64.powf(-4.0 + 3.0 * uniform(i, 1)) as f32;
        inputs.push([intensity, budget, 0.0, 0.0]);
        cpu.push(airlight_core::tables::sub_planes::sub_plane_count(intensity as f64, budget as f64, 256));
    }
    let out = run(&gpu, "sub_plane_twin", &inputs, cpu.len(), &nothing_bound(&p, &m));
    // A quotient within an f32 rounding of a whole number may round either way.
    let off: Vec<usize> = (0..cpu.len())
        .filter(|&k| {
            let (g, c) = (out[k][0] as u32, cpu[k]);
            let q = inputs[k][0] as f64 / inputs[k][1] as f64;
            g != c && !(g.abs_diff(c) == 1 && (q - q.round()).abs() < 1e-5 * q.max(1.0))
        })
        .collect();
    eprintln!("sub-plane count: {} cases, {} differ", cpu.len(), off.len());
    assert!(off.is_empty(), "sub-plane counts differ at {:?}", &off[..off.len().min(5)]);
}
