//! The host–shader interface, checked: every `#[repr(C)]` record this crate uploads has the
//! byte layout of the WGSL struct it mirrors. naga (the shader compiler wgpu runs) lays out each
//! WGSL module as the pipelines compile it; each named member (not `_` padding) must sit at
//! the offset of the Rust field of the same name, every named field of either side must exist
//! on the other, and the sizes must agree.

use std::collections::HashMap;

/// A record's size (bytes) and its members' names and offsets.
type Layout = (u32, Vec<(String, u32)>);

/// The layouts of the structs of a WGSL module, by name.
fn wgsl_layouts(source: &str) -> HashMap<String, Layout> {
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    module
        .types
        .iter()
        .filter_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, span } => Some((
                t.name.clone()?,
                (*span, members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect()),
            )),
            _ => None,
        })
        .collect()
}

/// A Rust record's layout, from its fields' offsets.
macro_rules! host_layout {
    ($t:ty; $($f:ident),* $(,)?) => {
        (std::mem::size_of::<$t>() as u32, vec![$((stringify!($f).to_string(), std::mem::offset_of!($t, $f) as u32)),*])
    };
}

/// The differences between a Rust record and its WGSL struct (empty when they agree).
fn differences(name: &str, host: &Layout, shader: &Layout) -> Vec<String> {
    let mut out = Vec::new();
    if host.0 != shader.0 {
        out.push(format!("{name}: {} bytes in Rust, {} in WGSL", host.0, shader.0));
    }
    let named =
        |l: &Layout| -> HashMap<String, u32> { l.1.iter().filter(|(n, _)| !n.starts_with('_')).cloned().collect() };
    let (h, s) = (named(host), named(shader));
    for (field, offset) in &h {
        match s.get(field) {
            Some(o) if o == offset => {}
            Some(o) => out.push(format!("{name}.{field}: offset {offset} in Rust, {o} in WGSL")),
            None => out.push(format!("{name}.{field}: in Rust, not in WGSL")),
        }
    }
    for field in s.keys().filter(|f| !h.contains_key(*f)) {
        out.push(format!("{name}.{field}: in WGSL, not in Rust"));
    }
    out
}

#[test]
fn every_uploaded_record_has_its_shader_structs_layout() {
    use crate::beams::methods::dobashi2002::quality::IntervalParams;
    use crate::beams::{AirParams, CameraUniform, MediumParams, Params};
    use crate::display::DisplayUniform;
    use crate::gpu_scene::occluders::{GpuMaterial, GpuNode, GpuOccluder};
    use crate::gpu_scene::GpuLight;
    use crate::shadow_maps::GpuFace;
    use crate::sky::params::SkyParams;
    type QParams = crate::q_table::Params;

    let lib = format!("{}\n{}", crate::shader::physics(), crate::shader::LOOKUPS);
    let beams = wgsl_layouts(&format!(
        "{lib}\n{}\n{}\n{}\n{}\n{}\n{}\n{}\n{}\n{}",
        include_str!("beams/beams.wgsl"),
        crate::shader::OCCLUDERS,
        include_str!("beams/methods/dobashi2002/fused.wgsl"),
        include_str!("beams/methods/dobashi2002/intervals.wgsl"),
        include_str!("beams/methods/dobashi2002/sub_pieces.wgsl"),
        include_str!("beams/methods/dobashi2002/shadow_clip.wgsl"),
        include_str!("beams/methods/dobashi2002/map_walk.wgsl"),
        include_str!("beams/methods/dobashi2002/boundary_blocks.wgsl"),
        include_str!("beams/methods/dobashi2002/adaptive.wgsl")
    ));
    let surfaces =
        wgsl_layouts(&format!("{lib}\n{}\n{}", crate::shader::OCCLUDERS, include_str!("beams/surfaces.wgsl")));
    let q_table = wgsl_layouts(&format!("{}\n{}", crate::shader::physics(), include_str!("q_table/q_table.wgsl")));
    let sky = wgsl_layouts(&crate::sky::stages::sky_source(wgpu::TextureFormat::Rgba32Float));
    let display = wgsl_layouts(&crate::display::display_source());

    let pairs: Vec<(&str, &HashMap<String, Layout>, &str, Layout)> = vec![
        (
            "beams",
            &beams,
            "MediumParams",
            host_layout!(MediumParams; sigma_t, sigma_s, bounds_min, bounds_max, model, g, _pad),
        ),
        ("beams", &beams, "Air", host_layout!(AirParams; sigma_t, rayleigh, mie, sun_dir, sun_e, ms)),
        (
            "beams",
            &beams,
            "Params",
            host_layout!(Params; cam_position, cam_forward, cam_right, cam_up, background, width, height, n_planes, cap,
                z_near, z_far, epsilon, n_lights, u_max, v_max, nu, nv, stretch, v_floor, t_far, per_slab, lattice_m,
                lattice_n, show_sub_planes, sky_background, edge_rays, _pad_edge),
        ),
        (
            "beams",
            &beams,
            "Light",
            host_layout!(GpuLight; kind, first_face, map_offset, map_pyramid, map_size, cone, edge, position, forward, right,
                up, power, map_center, map_extent),
        ),
        (
            "beams",
            &beams,
            "Face",
            host_layout!(GpuFace; view_proj, origin, forward, kind, resolution, texel_angle, unshadowed),
        ),
        ("beams", &beams, "BvhNode", host_layout!(GpuNode; lo, entry, hi, exit, primitive, _pad)),
        ("beams", &beams, "Occluder", host_layout!(GpuOccluder; kind, _pad, a, e1, e2)),
        (
            "beams",
            &beams,
            "IntervalParams",
            host_layout!(IntervalParams; samples_per_texel, edge_samples, outside_samples, cap, epsilon, coarse,
                tolerance, depth_tolerance, boundary_samples, boundary_mode),
        ),
        (
            "surfaces",
            &surfaces,
            "CameraUniform",
            host_layout!(CameraUniform; view_proj, position, n_lights, surface_bias, normal_offset, ray_offset, forward,
                right, up, width, height, _pad),
        ),
        ("surfaces", &surfaces, "Material", host_layout!(GpuMaterial; albedo, emission)),
        (
            "q_table",
            &q_table,
            "Params",
            host_layout!(QParams; sigma_t, sigma_s, u_max, v_max, nu, nv, model, g, stretch, v_floor),
        ),
        (
            "sky",
            &sky,
            "SkyParams",
            host_layout!(SkyParams; cam_forward, cam_right, cam_up, cam_p, sun, sun_irradiance, rayleigh, mie_s, mie_t,
                ozone, albedo, bottom, top, width, height, n_planes, nx_mu, nx_r, mie_model, z_max, spacing, z_min,
                table_slabs, spheres, multiple, view_azimuths, view_rows, view_by_length, space_cell, space_azimuths,
                space_rows, space_dragged),
        ),
        (
            "display",
            &display,
            "Display",
            host_layout!(DisplayUniform; size, stride, srgb_target, view, exposure, split, has_reference, difference),
        ),
    ];
    let mut wrong = Vec::new();
    for (module, structs, name, host) in &pairs {
        match structs.get(*name) {
            Some(shader) => wrong.extend(differences(&format!("{module}: {name}"), host, shader)),
            None => wrong.push(format!("{module}: no struct {name} in the WGSL")),
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn a_moved_member_is_found() {
    let shader = wgsl_layouts("struct S { a: f32, b: vec4<f32> }");
    #[repr(C)]
    struct S {
        a: f32,
        b: [f32; 4],
    }
    let host = host_layout!(S; a, b);
    // WGSL aligns vec4 to 16 bytes; the Rust record packs it at 4: both the offset and the
    // size differ.
    let d = differences("S", &host, &shader["S"]);
    assert_eq!(d.len(), 2, "{d:?}");
    assert!(d.iter().any(|m| m.contains("S.b: offset 4 in Rust, 16 in WGSL")), "{d:?}");
}
