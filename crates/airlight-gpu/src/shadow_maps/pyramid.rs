//! The min/max pyramid of the shadow faces' distance maps: what lets the lit-interval path read
//! visibility in the medium from the shadow maps at a cost that does not depend on the scene's
//! geometry (`dobashi2002/map_walk.wgsl`).
//!
//! One storage buffer (a storage buffer load is one plain load where a texel fetch of a texture
//! array's mip is many on lavapipe): per face, level 0 holds for each 2 x 2 block of its texels
//! the least and the largest distance that the medium's filtered shadow lookup
//! (`lookups.wgsl`'s `visible`) may read anywhere in the block (its 4 x 4 texel window), and each
//! further level the min and max of four blocks ([`offset`] places them): the maximum mipmaps of height fields
//! (Tevs, Ihrke and Seidel 2008) and the min/max trees of epipolar shadow walks (Chen et al.
//! 2011; Yusov 2013), here over the face itself. The side of level 0 is the face's resolution
//! rounded up to a power of two, halved, so each level halves exactly down to one block.
//!
//! After every face's levels, the same buffer holds the faces' primitive-ID maps ([`id_entry`]),
//! texel by texel as f32 (the index of the primitive nearest the light, -1 where none), which
//! the walk's boundary blocks clip against: the kernel reads them here rather than from their
//! texture (one texture binding more in the lit-interval kernel crashes lavapipe of Mesa 22.3
//! when it runs).
//!
//! Built on the GPU right after the faces are drawn, for the faces drawn only (a moved light
//! rebuilds its own faces): `shadow_maps/pyramid.wgsl`, one dispatch a level. Devices without compute
//! shaders (WebGL2) have no pyramid; the fragment path does not read it.
//!
//! Uses: `stats`; used by: `budget`, `shadow_maps`.

/// The pyramid's buffer and the two pipelines that build it.
pub(crate) struct ShadowPyramid {
    /// Every level of every face, as the beams' kernels read it (binding 21): `[min, max]`
    /// (m) per block, at [`offset`].
    pub(crate) buffer: wgpu::Buffer,
    from_map: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    resolution: u32,
    faces: u32,
}

/// The side of the pyramid's level 0 (blocks of 2 x 2 texels) for faces of `resolution`
/// texels: `resolution` rounded up to a power of two, halved, at least 1.
pub(crate) fn base_side(resolution: u32) -> u32 {
    (resolution.max(1).next_power_of_two() / 2).max(1)
}

/// The pyramid's levels for faces of `resolution` texels (level `levels - 1` is one block).
pub(crate) fn levels(resolution: u32) -> u32 {
    base_side(resolution).trailing_zeros() + 1
}

/// Blocks per face: Σ_k (side >> k)² = (4 side² - 1) / 3.
pub(crate) fn blocks_per_face(resolution: u32) -> u64 {
    let side = base_side(resolution) as u64;
    (4 * side * side - 1) / 3
}

/// The index of the first block of `level` of `face` (`map_walk.wgsl`'s `pyramid_offset`,
/// `shadow_maps/pyramid.wgsl`'s `level_offset`): the levels below it hold 4 (side² - (side >> k)²) / 3.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn offset(resolution: u32, face: u32, level: u32) -> u64 {
    let side = base_side(resolution) as u64;
    let s = side >> level;
    face as u64 * blocks_per_face(resolution) + 4 * (side * side - s * s) / 3
}

/// The entry (a vec2 of the buffer) and its component that hold the primitive ID of texel
/// (x, y) of `face`, of `faces` faces of `resolution` texels (`boundary_blocks.wgsl`'s `texel_id`,
/// `pyramid.wgsl`'s `from_map`): after every face's levels, per face the 2 x 2 texels of each
/// level-0 block in two entries (a row of the block each, x within it the component), the
/// blocks row by row.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn id_entry(resolution: u32, faces: u32, face: u32, x: u32, y: u32) -> (u64, usize) {
    let side = base_side(resolution) as u64;
    let block = (y as u64 / 2) * side + x as u64 / 2;
    let base = faces.max(1) as u64 * blocks_per_face(resolution) + face as u64 * 2 * side * side;
    (base + 2 * block + (y as u64 & 1), (x & 1) as usize)
}

/// The bytes of the pyramid of `faces` faces of `resolution` texels (8 a block) with their
/// primitive-ID maps (4 a texel of the 2 side x 2 side the blocks cover).
pub(crate) fn bytes(faces: u32, resolution: u32) -> u64 {
    let side = base_side(resolution) as u64;
    8 * faces.max(1) as u64 * (blocks_per_face(resolution) + 2 * side * side)
}

impl ShadowPyramid {
    /// An empty pyramid for `faces` faces of `resolution` texels (built by [`Self::build`]).
    pub(crate) fn new(gpu: &crate::Gpu, faces: u32, resolution: u32) -> ShadowPyramid {
        let d = &gpu.device;
        let buffer = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow min/max pyramid"),
            size: bytes(faces, resolution),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let module = crate::stats::shader_module(d, wgpu::ShaderModuleDescriptor {
            label: Some("shadow_maps/pyramid.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("pyramid.wgsl").into()),
        });
        let pipeline = |entry: &str| {
            crate::stats::compute_pipeline(
                d,
                &wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                },
            )
        };
        ShadowPyramid { buffer, from_map: pipeline("from_map"), reduce: pipeline("reduce"), resolution, faces }
    }

    /// Records the pyramid's levels of the faces `which` from the distance maps `maps` and the
    /// copy of their primitive-ID maps `ids` (a face a layer each), after the faces' draws in
    /// `enc`.
    pub(crate) fn build(
        &self,
        d: &wgpu::Device,
        enc: &mut wgpu::CommandEncoder,
        maps: &wgpu::Texture,
        ids: &wgpu::Texture,
        which: &[usize],
    ) {
        let side = base_side(self.resolution);
        for &face in which {
            let layer_of = |t: &wgpu::Texture| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("shadow pyramid source"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: face as u32,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            };
            let (layer, id_layer) = (layer_of(maps), layer_of(ids));
            for level in 0..levels(self.resolution) {
                let step = wgpu::util::DeviceExt::create_buffer_init(
                    d,
                    &wgpu::util::BufferInitDescriptor {
                        label: Some("shadow pyramid step"),
                        contents: bytemuck::cast_slice(&[self.resolution, side, level, face as u32, self.faces.max(1), 0, 0, 0]),
                        usage: wgpu::BufferUsages::UNIFORM,
                    },
                );
                let pipeline = if level == 0 { &self.from_map } else { &self.reduce };
                let mut entries = vec![
                    wgpu::BindGroupEntry { binding: 0, resource: step.as_entire_binding() },
                    wgpu::BindGroupEntry { binding: 2, resource: self.buffer.as_entire_binding() },
                ];
                if level == 0 {
                    entries.push(wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&layer),
                    });
                    entries.push(wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&id_layer),
                    });
                }
                let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("shadow pyramid level"),
                    layout: &pipeline.get_bind_group_layout(0),
                    entries: &entries,
                });
                let n = (side >> level).max(1);
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("shadow pyramid level"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(n.div_ceil(8), n.div_ceil(8), 1);
            }
        }
    }
}

/// For tests: the f32 texels of layer `layer` of `texture` (R32Float), row by row, and its side.
#[cfg(test)]
pub(crate) fn read_layer(gpu: &crate::Gpu, texture: &wgpu::Texture, layer: u32) -> (Vec<f32>, u32) {
    let side = texture.width();
    let texel = texture.format().block_copy_size(None).unwrap() as u64;
    let row = (side as u64 * texel).div_ceil(256) * 256;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("pyramid readback"),
        size: row * side as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let mut enc = gpu.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row as u32), rows_per_image: None },
        },
        wgpu::Extent3d { width: side, height: side, depth_or_array_layers: 1 },
    );
    gpu.queue.submit([enc.finish()]);
    let bytes = crate::readback::read_buffer(gpu, &buffer);
    let mut out = Vec::new();
    for y in 0..side as u64 {
        let r = &bytes[(y * row) as usize..(y * row + side as u64 * texel) as usize];
        out.extend(bytemuck::cast_slice::<u8, f32>(r));
    }
    (out, side)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every level of every face against the brute-force min and max over the texels it stands
    /// for: level 0's block (x, y) the 4 x 4 texels from (2x - 1, 2y - 1), clamped, and each
    /// level above its four children; on a scene whose faces see a floor, an occluder and
    /// nothing (texels at the clear value), at a resolution that is not a power of two.
    #[test]
    fn pyramid_against_brute_force() {
        let Some(gpu) = crate::Gpu::for_tests() else { return };
        let toml = "[camera]\nposition = [0.0, 1.6, 6.0]\nlook_at = [0.0, 1.2, 0.0]\nfov_y_deg = 50.0\nwidth = 8\nheight = 8\n\
            [medium]\nsigma_t = [0.1, 0.1, 0.1]\nalbedo = [0.9, 0.9, 0.9]\n\
            [[lights]]\ntype = \"point\"\nposition = [0.0, 2.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n\
            [[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, 0.2]\nirradiance = [1.0, 1.0, 1.0]\n\
            [[objects]]\nshape = \"box\"\nmin = [-5.0, -0.1, -5.0]\nmax = [5.0, 0.0, 5.0]\nalbedo = [0.5, 0.5, 0.5]\n\
            [[objects]]\nshape = \"sphere\"\ncenter = [0.3, 1.2, 0.1]\nradius = 0.3\nalbedo = [0.5, 0.5, 0.5]\n";
        let scene = airlight_core::scene::parse(std::path::Path::new("pyramid.toml"), toml).unwrap();
        let gs = crate::gpu_scene::GpuScene::new(&scene);
        let vertices = wgpu::util::DeviceExt::create_buffer_init(
            &gpu.device,
            &wgpu::util::BufferInitDescriptor {
                label: None,
                contents: bytemuck::cast_slice(&gs.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            },
        );
        let res = 100;
        let maps = crate::shadow_maps::ShadowMaps::render(&gpu, &gs, &vertices, res);
        let pyramid = maps.pyramid.as_ref().unwrap();
        assert_eq!(maps.faces.len(), 7);
        for face in 0..maps.faces.len() as u32 {
            let (map, side) = read_layer(&gpu, &maps.texture, face);
            assert_eq!(side, res);
            let texel =
                |x: i64, y: i64| map[(y.clamp(0, res as i64 - 1) * res as i64 + x.clamp(0, res as i64 - 1)) as usize];
            let (mut finer, mut finer_side) = (Vec::new(), 0);
            let (mut lit, mut shadowing) = (0, 0);
            for level in 0..levels(res) {
                let side = base_side(res) >> level;
                let at = 8 * offset(res, face, level);
                let bytes = crate::readback::read_range(&gpu, &pyramid.buffer, at, 8 * (side * side) as u64);
                let got: Vec<f32> = bytemuck::cast_slice(&bytes).to_vec();
                let mut want = vec![0.0f32; got.len()];
                for y in 0..side as i64 {
                    for x in 0..side as i64 {
                        let (mut lo, mut hi) = (f32::MAX, f32::MIN);
                        if level == 0 {
                            for j in -1..3 {
                                for i in -1..3 {
                                    lo = lo.min(texel(2 * x + i, 2 * y + j));
                                    hi = hi.max(texel(2 * x + i, 2 * y + j));
                                }
                            }
                        } else {
                            for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                                let k = 2 * ((2 * y + j) * finer_side + 2 * x + i) as usize;
                                lo = lo.min(finer[k]);
                                hi = hi.max(finer[k + 1]);
                            }
                        }
                        let k = 2 * (y * side as i64 + x) as usize;
                        want[k] = lo;
                        want[k + 1] = hi;
                        if level == 0 && lo > 1e29 {
                            lit += 1;
                        } else if level == 0 {
                            shadowing += 1;
                        }
                    }
                }
                assert_eq!(got, want, "face {face}, level {level}");
                (finer, finer_side) = (got, side as i64);
            }
            // The primitive-ID map, copied after every face's levels: each texel's ID where
            // `id_entry` says, and the floor's and the sphere's primitives among them.
            let (ids, _) = read_layer(&gpu, &maps.ids, face);
            let n_faces = maps.faces.len() as u32;
            let (first, _) = id_entry(res, n_faces, face, 0, 0);
            let side = base_side(res) as u64;
            let bytes = crate::readback::read_range(&gpu, &pyramid.buffer, 8 * first, 8 * 2 * side * side);
            let copied: &[f32] = bytemuck::cast_slice(&bytes);
            let mut seen = std::collections::BTreeSet::new();
            for y in 0..res {
                for x in 0..res {
                    let (entry, c) = id_entry(res, n_faces, face, x, y);
                    let got = copied[(2 * (entry - first)) as usize + c];
                    let want = ids[(y * res + x) as usize];
                    assert_eq!(got, want, "face {face}, texel ({x}, {y})");
                    assert!(want == -1.0 || (want >= 0.0 && want.fract() == 0.0), "{want}");
                    seen.insert(want as i64);
                }
            }
            assert!(seen.iter().all(|&i| i == -1 || (0..scene.primitive_count() as i64).contains(&i)), "{seen:?}");
            // The directional face and the point light's lower faces see the floor.
            if face >= 3 {
                assert!(shadowing > 0, "face {face}: {lit} empty blocks, {shadowing} with surfaces");
            }
        }
    }

    #[test]
    fn offsets_pack_the_levels_and_faces() {
        for r in [1, 2, 100, 1024] {
            let mut at = 0;
            for face in 0..3 {
                for level in 0..levels(r) {
                    assert_eq!(offset(r, face, level), at, "resolution {r}, face {face}, level {level}");
                    at += ((base_side(r) >> level) as u64).pow(2);
                }
            }
            // Then each face's primitive-ID map, 2 x 2 texels a level-0 block in two entries.
            let side = base_side(r) as u64;
            assert_eq!(id_entry(r, 3, 0, 0, 0), (at, 0));
            assert_eq!(id_entry(r, 3, 0, 1, 1), (at + 1, 1));
            assert_eq!(id_entry(r, 3, 2, 2 * side as u32 - 1, 2 * side as u32 - 1), (at + 6 * side * side - 1, 1));
            assert_eq!(bytes(3, r), 8 * (at + 6 * side * side));
        }
    }

    #[test]
    fn levels_halve_down_to_one_block() {
        assert_eq!((base_side(1024), levels(1024)), (512, 10));
        assert_eq!((base_side(1000), levels(1000)), (512, 10));
        assert_eq!((base_side(2), levels(2)), (1, 1));
        assert_eq!((base_side(1), levels(1)), (1, 1));
        // Level 0's blocks cover the map: 2 x side >= resolution.
        for r in [1, 2, 3, 5, 100, 513, 1024, 4096] {
            assert!(2 * base_side(r) >= r && base_side(r) >> (levels(r) - 1) == 1, "{r}");
        }
    }
}
