//! The world's meshes as the beams' occluders: each [`Mesh3d`]'s triangles carried to world
//! space by its [`GlobalTransform`], kept per entity and recomputed only for the entities whose
//! transform, mesh or visibility changed (Bevy marks a `Mesh3d` changed when its asset is), so a
//! frame in which nothing moved does no work and hands the render world nothing.
//!
//! Meshes with Bevy's `NotShadowCaster` cast no shadow in the medium either; hidden meshes
//! cast none. A mesh must keep its data in the main world (`RenderAssetUsages::MAIN_WORLD`, the
//! default) for its triangles to be read; one that does not is skipped with a warning. Only
//! triangle lists are read.
//!
//! Uses: nothing; used by: `crate`, `render`.

use airlight_core::scene::{Object, ObjectShape};
use bevy::light::NotShadowCaster;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::platform::collections::HashSet;
use bevy::log::warn;
use bevy::prelude::*;
use glam::DVec3;
use std::collections::BTreeMap;

/// The occluders of the world, by entity, with a count of the changes so far.
#[derive(Resource, Default)]
pub struct Occluders {
    by_entity: BTreeMap<Entity, Object>,
    /// Entities whose mesh asset was not loaded yet: tried again each frame.
    pending: HashSet<Entity>,
    /// Entities already warned about (a mesh without main-world data, another topology).
    warned: HashSet<Entity>,
    /// Bumped by every frame that changed an occluder; the render world updates only then.
    pub generation: u64,
}

impl Occluders {
    /// The occluders as airlight's objects, in the order of their entities.
    pub fn objects(&self) -> Vec<Object> {
        self.by_entity.values().cloned().collect()
    }

    /// How many meshes cast shadows, and their triangles in all.
    pub fn count(&self) -> (usize, usize) {
        let tris = self
            .by_entity
            .values()
            .map(|o| match &o.shape {
                ObjectShape::Mesh { triangles, .. } => triangles.len(),
                _ => 0,
            })
            .sum();
        (self.by_entity.len(), tris)
    }
}

/// The triangles of `mesh` taken to world space by `to_world`, or why they cannot be read.
pub fn world_triangles(mesh: &Mesh, to_world: &GlobalTransform) -> Result<Vec<[DVec3; 3]>, String> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(format!("its topology is {:?}, not a triangle list", mesh.primitive_topology()));
    }
    let positions = match mesh.try_attribute_option(Mesh::ATTRIBUTE_POSITION) {
        Ok(Some(VertexAttributeValues::Float32x3(p))) => p,
        Ok(_) => return Err("it has no Float32x3 positions".into()),
        Err(_) => return Err("its data is not kept in the main world (RenderAssetUsages::RENDER_WORLD only)".into()),
    };
    let m = to_world.affine();
    let world: Vec<DVec3> = positions
        .iter()
        .map(|p| {
            let w = m.transform_point3(Vec3::from_array(*p));
            DVec3::new(w.x as f64, w.y as f64, w.z as f64)
        })
        .collect();
    let index: Vec<usize> = match mesh.try_indices_option() {
        Ok(Some(Indices::U16(i))) => i.iter().map(|&i| i as usize).collect(),
        Ok(Some(Indices::U32(i))) => i.iter().map(|&i| i as usize).collect(),
        Ok(None) => (0..world.len()).collect(),
        Err(_) => return Err("its indices are not kept in the main world".into()),
    };
    if let Some(&bad) = index.iter().find(|&&i| i >= world.len()) {
        return Err(format!("index {bad} is past its {} vertices", world.len()));
    }
    Ok(index
        .chunks_exact(3)
        .map(|t| [world[t[0]], world[t[1]], world[t[2]]])
        // Degenerate triangles occlude nothing; airlight's BVH needs none of them.
        .filter(|t| (t[1] - t[0]).cross(t[2] - t[0]).length_squared() > 0.0)
        .collect())
}

type Casters<'w, 's> = Query<
    'w,
    's,
    (Entity, &'static Mesh3d, &'static GlobalTransform, &'static InheritedVisibility),
    Without<NotShadowCaster>,
>;

/// Updates the occluders of the entities that changed this frame (after transforms propagate).
#[allow(clippy::type_complexity)]
pub fn track(
    mut occ: ResMut<Occluders>,
    meshes: Res<Assets<Mesh>>,
    casters: Casters,
    changed: Query<
        Entity,
        (
            With<Mesh3d>,
            Or<(Changed<GlobalTransform>, Changed<Mesh3d>, Changed<InheritedVisibility>, Added<Mesh3d>)>,
        ),
    >,
    no_longer: Query<Entity, Added<NotShadowCaster>>,
    mut removed_meshes: RemovedComponents<Mesh3d>,
    mut removed_markers: RemovedComponents<NotShadowCaster>,
) {
    let mut todo: HashSet<Entity> = changed.iter().collect();
    todo.extend(occ.pending.drain());
    todo.extend(removed_markers.read());
    let mut dirty = false;
    for e in removed_meshes.read().chain(no_longer.iter()) {
        dirty |= occ.by_entity.remove(&e).is_some();
    }
    for e in todo {
        let Ok((_, mesh3d, transform, visible)) = casters.get(e) else {
            dirty |= occ.by_entity.remove(&e).is_some();
            continue;
        };
        if !visible.get() {
            dirty |= occ.by_entity.remove(&e).is_some();
            continue;
        }
        let Some(mesh) = meshes.get(&mesh3d.0) else {
            occ.pending.insert(e);
            continue;
        };
        match world_triangles(mesh, transform) {
            Ok(triangles) if !triangles.is_empty() => {
                let object = Object {
                    shape: ObjectShape::Mesh { file: format!("bevy entity {e}").into(), triangles },
                    albedo: DVec3::ZERO,
                    emission: DVec3::ZERO,
                };
                if occ.by_entity.get(&e) != Some(&object) {
                    occ.by_entity.insert(e, object);
                    dirty = true;
                }
            }
            Ok(_) => dirty |= occ.by_entity.remove(&e).is_some(),
            Err(why) => {
                if occ.warned.insert(e) {
                    warn!("airlight: the mesh of {e} casts no shadow in the medium: {why}");
                }
                dirty |= occ.by_entity.remove(&e).is_some();
            }
        }
    }
    if dirty {
        occ.generation += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bevy::asset::RenderAssetUsages;

    /// A unit cube's 12 triangles, moved and scaled by the transform: every vertex where the
    /// affine map puts it, and the cube's area conserved times the scale squared.
    #[test]
    fn cuboid_triangles_in_world_space() {
        let mesh = Mesh::from(Cuboid::new(1.0, 1.0, 1.0));
        let t = GlobalTransform::from(Transform::from_xyz(2.0, 0.5, -1.0).with_scale(Vec3::splat(2.0)));
        let tris = world_triangles(&mesh, &t).unwrap();
        assert_eq!(tris.len(), 12);
        let area: f64 = tris.iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()).sum();
        assert!((area - 6.0 * 4.0).abs() < 1e-9, "{area}");
        for v in tris.iter().flatten() {
            assert!(((*v - DVec3::new(2.0, 0.5, -1.0)).abs() - DVec3::ONE).abs().max_element() < 1e-6, "{v}");
        }
        let gone = {
            let mut m = Mesh::new(PrimitiveTopology::LineList, RenderAssetUsages::default());
            m.insert_attribute(Mesh::ATTRIBUTE_POSITION, vec![[0.0f32; 3]; 2]);
            m
        };
        assert!(world_triangles(&gone, &t).unwrap_err().contains("topology"));
    }
}
