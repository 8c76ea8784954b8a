//! A fast path for scenes built of flat faces: every polygon and box that is a
//! top-level object of its own (not in CSG, not clipped, not moving, opaque,
//! without visibility flags) is cut into world-space triangles
//! ([`crate::shapes::Geometry::flat_triangles`]) and traced through the 8-wide
//! triangle BVH in `f32` ([`crate::accel::bvh`]), while the world answers for the
//! rest. The hits are the world's own (same leaves, face numbers for boxes), so
//! normals, materials and lights need nothing else. The physically based
//! methods use it; the classic tracer keeps the world's `f64` path alone, so its
//! images stay as they were.

use luz_math::Ray;

use crate::accel::bvh::TriangleBvh;
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};
use crate::object_accel::SceneAccel;
use crate::shapes::{Geometry, ShapeHit};
use crate::world::{Hit, Node, RayKind, World};

/// Fewest triangles for which the fast path is worth building.
const MIN_TRIANGLES: usize = 2;

/// Flat top-level objects as one triangle BVH.
pub struct FlatSet {
    mesh: TriangleMesh,
    bvh: TriangleBvh,
    /// Leaf and shape index (box face) of each triangle.
    owners: Vec<(u32, u32)>,
    /// Bounded top-level entries the set answers for.
    skip: Vec<bool>,
}

impl FlatSet {
    /// The set for `world`; `None` when it has (almost) no flat objects.
    pub fn build(world: &World) -> Option<FlatSet> {
        let mut mesh = TriangleMesh::default();
        let mut owners = Vec::new();
        let mut skip = vec![false; world.bounded.len()];
        for (k, top) in world.bounded.iter().enumerate() {
            let Node::Leaf(i) = top.node else { continue };
            let f = &top.flags;
            if f.no_image || f.no_reflection || f.no_shadow {
                continue;
            }
            let leaf = &world.leaves[i as usize];
            let material = &world.materials[leaf.material as usize];
            if !leaf.clip.is_empty() || !material.opaque || !leaf.triangle_materials.is_empty() {
                continue;
            }
            if !matches!(leaf.geometry, Geometry::Polygon(_) | Geometry::Box { .. }) {
                continue;
            }
            let tf = match &leaf.transform {
                None => luz_math::Transform::IDENTITY,
                Some(t) if !t.is_moving() => *t.at(0.0),
                Some(_) => continue,
            };
            let Some(tris) = leaf.geometry.flat_triangles() else {
                continue;
            };
            let boxed = matches!(leaf.geometry, Geometry::Box { .. });
            for (j, t) in tris.iter().enumerate() {
                let base = mesh.positions.len() as u32;
                for v in t {
                    let w = tf.point(*v);
                    mesh.positions.push([w.x as f32, w.y as f32, w.z as f32]);
                }
                mesh.indices.push([base, base + 1, base + 2]);
                // Boxes: two triangles per face, faces in the box's face order.
                owners.push((i, if boxed { (j / 2) as u32 } else { 0 }));
            }
            skip[k] = true;
        }
        if owners.len() < MIN_TRIANGLES {
            return None;
        }
        let bvh = TriangleBvh::build(&mesh);
        Some(FlatSet {
            mesh,
            bvh,
            owners,
            skip,
        })
    }

    fn tri_ray(ray: &Ray, t_min: f64, t_max: f64) -> TriRay {
        TriRay {
            origin: [
                ray.origin.x as f32,
                ray.origin.y as f32,
                ray.origin.z as f32,
            ],
            direction: [
                ray.direction.x as f32,
                ray.direction.y as f32,
                ray.direction.z as f32,
            ],
            t_min: t_min as f32,
            t_max: if t_max.is_finite() {
                t_max as f32
            } else {
                f32::INFINITY
            },
        }
    }

    /// The nearest flat face in `(t_min, t_max)`.
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<Hit> {
        let mut st = TraversalStats::default();
        let h = self
            .bvh
            .intersect(&self.mesh, &Self::tri_ray(ray, t_min, t_max), &mut st)?;
        let (leaf, index) = self.owners[h.triangle as usize];
        let t = f64::from(h.t);
        Some(Hit {
            t,
            leaf,
            shape_hit: ShapeHit {
                t,
                index,
                uv: (f64::from(h.u), f64::from(h.v)),
            },
            time: ray.time,
        })
    }

    /// True when a flat face lies in `(t_min, t_max)`.
    pub fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        let mut st = TraversalStats::default();
        self.bvh
            .occluded(&self.mesh, &Self::tri_ray(ray, t_min, t_max), &mut st)
    }

    /// Triangles in the set.
    pub fn triangle_count(&self) -> usize {
        self.owners.len()
    }
}

/// The world with the flat fast path in front of it: what the physically based
/// methods trace against.
pub struct Surfaces<'a> {
    /// The world.
    pub world: &'a World,
    flat: Option<FlatSet>,
    /// The world's other bounded entries and an accelerator over them.
    rest: Vec<u32>,
    rest_accel: SceneAccel,
}

impl<'a> Surfaces<'a> {
    /// The world and its flat set.
    pub fn new(world: &'a World) -> Surfaces<'a> {
        let flat = FlatSet::build(world);
        let rest: Vec<u32> = (0..world.bounded.len() as u32)
            .filter(|&i| flat.as_ref().is_none_or(|f| !f.skip[i as usize]))
            .collect();
        let boxes: Vec<_> = rest.iter().map(|&i| world.bounds[i as usize]).collect();
        let rest_accel = SceneAccel::build("bvh", &boxes);
        Surfaces {
            world,
            flat,
            rest,
            rest_accel,
        }
    }

    /// The nearest hit in `(t_min, t_max)` (see [`World::intersect`]).
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64, kind: RayKind) -> Option<Hit> {
        match &self.flat {
            None => self.world.intersect(ray, t_min, t_max, kind),
            Some(f) => {
                let near = f.intersect(ray, t_min, t_max);
                let limit = near.map_or(t_max, |h| h.t);
                self.world
                    .intersect_subset(ray, t_min, limit, kind, &self.rest_accel, &self.rest)
                    .or(near)
            }
        }
    }

    /// `Some(true)` when an opaque surface blocks `(t_min, t_max)`, `Some(false)`
    /// when nothing does, `None` when only surfaces that let light through are there.
    pub fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<bool> {
        match &self.flat {
            None => {
                let mut hint = crate::world::NO_HINT;
                self.world.occluded_by(ray, t_min, t_max, &mut hint)
            }
            Some(f) => {
                if f.occluded(ray, t_min, t_max) {
                    return Some(true);
                }
                self.world
                    .occluded_subset(ray, t_min, t_max, &self.rest_accel, &self.rest)
            }
        }
    }

    /// Triangles on the fast path.
    pub fn flat_triangles(&self) -> usize {
        self.flat.as_ref().map_or(0, FlatSet::triangle_count)
    }
}
