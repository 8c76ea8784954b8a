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
use crate::accel::simd::F4;
use crate::accel::{Accelerator, TraversalStats, TriRay, TriangleMesh};
use crate::object_accel::SceneAccel;
use crate::shapes::{Geometry, ShapeHit};
use crate::world::{Hit, Node, RayKind, World};

/// Fewest triangles for which the fast path is worth building.
const MIN_TRIANGLES: usize = 2;
/// Up to this many triangles are tested all at once, four lanes at a time,
/// instead of through the BVH (whose per-ray setup costs more for so few).
const SMALL_SET: usize = 64;

/// A few triangles and parallelograms in lanes for Möller and Trumbore's test
/// (1997), each lane its own primitive: corner 0, the two edges from it, and
/// the limit of `u + v` (1 for a triangle, 2 for a parallelogram, whose `u` and
/// `v` are each at most 1). Two triangles of one face that make a
/// parallelogram (every quad of a box, most polygons of four corners) share a
/// lane, which halves the work for scenes of rectangles.
struct SmallSet {
    /// Per group of four: v0 (x, y, z), e1 (x, y, z), e2 (x, y, z), limit.
    groups: Vec<[[f32; 4]; 10]>,
    /// The same in groups of eight, for AVX.
    wide: Vec<[[f32; 8]; 10]>,
    /// Per lane, the (first) triangle it stands for.
    triangle: Vec<u32>,
    /// Test eight at a time (the CPU has AVX).
    avx: bool,
}

/// Lanes for `mesh`: a triangle pair `(a, b, c)`, `(a, c, d)` of one owner
/// whose `d` is `a + c − b` becomes the parallelogram at `b` with edges
/// `a − b` and `c − b`; other triangles stay triangles.
fn lanes(mesh: &TriangleMesh, owners: &[(u32, u32)]) -> Vec<(u32, [[f32; 3]; 3], f32)> {
    let count = mesh.indices.len();
    let sub = |p: [f32; 3], q: [f32; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let mut out = Vec::with_capacity(count);
    let mut i = 0;
    while i < count {
        let [a, b, c] = mesh.corners(i);
        if i + 1 < count && owners.get(i) == owners.get(i + 1) {
            let [a2, c2, d] = mesh.corners(i + 1);
            let scale = [a, b, c, d]
                .iter()
                .flatten()
                .fold(0.0f32, |m, x| m.max(x.abs()))
                .max(1.0);
            let fourth = [a[0] + c[0] - b[0], a[1] + c[1] - b[1], a[2] + c[2] - b[2]];
            let close = (0..3).all(|k| (fourth[k] - d[k]).abs() <= 1e-6 * scale);
            if a2 == a && c2 == c && close {
                out.push((i as u32, [b, sub(a, b), sub(c, b)], 2.0));
                i += 2;
                continue;
            }
        }
        out.push((i as u32, [a, sub(b, a), sub(c, a)], 1.0));
        i += 1;
    }
    out
}

impl SmallSet {
    fn new(mesh: &TriangleMesh, owners: &[(u32, u32)]) -> SmallSet {
        let lanes = lanes(mesh, owners);
        let count = lanes.len();
        let mut groups = vec![[[0.0f32; 4]; 10]; count.div_ceil(4)];
        for (i, (_, [v0, e1, e2], limit)) in lanes.iter().enumerate() {
            let g = &mut groups[i / 4];
            for k in 0..3 {
                g[k][i % 4] = v0[k];
                g[3 + k][i % 4] = e1[k];
                g[6 + k][i % 4] = e2[k];
            }
            g[9][i % 4] = *limit;
        }
        let mut wide = vec![[[0.0f32; 8]; 10]; count.div_ceil(8)];
        for i in 0..count {
            for k in 0..10 {
                wide[i / 8][k][i % 8] = groups[i / 4][k][i % 4];
            }
        }
        // Padding lanes keep zero edges: their determinant is 0 and they never hit.
        #[cfg(target_arch = "x86_64")]
        let avx = std::arch::is_x86_feature_detected!("avx");
        #[cfg(not(target_arch = "x86_64"))]
        let avx = false;
        SmallSet {
            groups,
            wide,
            triangle: lanes.iter().map(|l| l.0).collect(),
            avx,
        }
    }

    /// [`SmallSet::intersect`], eight lanes at a time with AVX.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn intersect_avx(&self, ray: &TriRay, any: bool) -> Option<(f32, u32, f32, f32)> {
        use std::arch::x86_64::*;
        let load = |a: &[f32; 8]| _mm256_loadu_ps(a.as_ptr());
        let o = [
            _mm256_set1_ps(ray.origin[0]),
            _mm256_set1_ps(ray.origin[1]),
            _mm256_set1_ps(ray.origin[2]),
        ];
        let d = [
            _mm256_set1_ps(ray.direction[0]),
            _mm256_set1_ps(ray.direction[1]),
            _mm256_set1_ps(ray.direction[2]),
        ];
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let tiny = _mm256_set1_ps(1e-24);
        let t_min = _mm256_set1_ps(ray.t_min);
        let mut best: Option<(f32, u32, f32, f32)> = None;
        let mut t_max = ray.t_max;
        let (mul, sub, add) = (_mm256_mul_ps, _mm256_sub_ps, _mm256_add_ps);
        for (gi, g) in self.wide.iter().enumerate() {
            let (e1, e2) = (
                [load(&g[3]), load(&g[4]), load(&g[5])],
                [load(&g[6]), load(&g[7]), load(&g[8])],
            );
            let p = [
                sub(mul(d[1], e2[2]), mul(d[2], e2[1])),
                sub(mul(d[2], e2[0]), mul(d[0], e2[2])),
                sub(mul(d[0], e2[1]), mul(d[1], e2[0])),
            ];
            let det = add(add(mul(e1[0], p[0]), mul(e1[1], p[1])), mul(e1[2], p[2]));
            let inv = _mm256_div_ps(one, det);
            let s = [
                sub(o[0], load(&g[0])),
                sub(o[1], load(&g[1])),
                sub(o[2], load(&g[2])),
            ];
            let u = mul(
                add(add(mul(s[0], p[0]), mul(s[1], p[1])), mul(s[2], p[2])),
                inv,
            );
            let q = [
                sub(mul(s[1], e1[2]), mul(s[2], e1[1])),
                sub(mul(s[2], e1[0]), mul(s[0], e1[2])),
                sub(mul(s[0], e1[1]), mul(s[1], e1[0])),
            ];
            let v = mul(
                add(add(mul(d[0], q[0]), mul(d[1], q[1])), mul(d[2], q[2])),
                inv,
            );
            let t = mul(
                add(add(mul(e2[0], q[0]), mul(e2[1], q[1])), mul(e2[2], q[2])),
                inv,
            );
            let outside = _mm256_or_ps(
                _mm256_or_ps(
                    _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_min_ps(u, v), zero),
                    _mm256_cmp_ps::<_CMP_GT_OQ>(_mm256_max_ps(u, v), one),
                ),
                _mm256_cmp_ps::<_CMP_GT_OQ>(add(u, v), load(&g[9])),
            );
            let ok = _mm256_andnot_ps(
                outside,
                _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GT_OQ>(mul(det, det), tiny),
                        _mm256_cmp_ps::<_CMP_GT_OQ>(t, t_min),
                    ),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(t, _mm256_set1_ps(t_max)),
                ),
            );
            let mut bits = _mm256_movemask_ps(ok) as u32;
            if bits == 0 {
                continue;
            }
            let mut ta = [0.0f32; 8];
            let mut ua = [0.0f32; 8];
            let mut va = [0.0f32; 8];
            _mm256_storeu_ps(ta.as_mut_ptr(), t);
            _mm256_storeu_ps(ua.as_mut_ptr(), u);
            _mm256_storeu_ps(va.as_mut_ptr(), v);
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let k = gi * 8 + lane;
                if k < self.triangle.len() && ta[lane] < t_max {
                    t_max = ta[lane];
                    best = Some((ta[lane], self.triangle[k], ua[lane], va[lane]));
                    if any {
                        return best;
                    }
                }
            }
        }
        best
    }

    /// The nearest triangle in `(t_min, t_max)` (or with `any`, the first found):
    /// (t, triangle, u, v), where `u` and `v` are the lane's own coordinates
    /// (a parallelogram's stand for both its triangles).
    fn intersect(&self, ray: &TriRay, any: bool) -> Option<(f32, u32, f32, f32)> {
        self.intersect_with(self.avx, ray, any)
    }

    /// [`SmallSet::intersect`], with AVX when `avx` (only where the CPU has it).
    fn intersect_with(&self, avx: bool, ray: &TriRay, any: bool) -> Option<(f32, u32, f32, f32)> {
        #[cfg(target_arch = "x86_64")]
        if avx && self.avx {
            // SAFETY: `avx` is only set where the CPU has AVX.
            return unsafe { self.intersect_avx(ray, any) };
        }
        let o = [
            F4::splat(ray.origin[0]),
            F4::splat(ray.origin[1]),
            F4::splat(ray.origin[2]),
        ];
        let d = [
            F4::splat(ray.direction[0]),
            F4::splat(ray.direction[1]),
            F4::splat(ray.direction[2]),
        ];
        let (zero, one) = (F4::splat(0.0), F4::splat(1.0));
        let tiny = F4::splat(1e-24);
        let mut best: Option<(f32, u32, f32, f32)> = None;
        let mut t_max = ray.t_max;
        for (gi, g) in self.groups.iter().enumerate() {
            let l = |k: usize| F4::load(&g[k]);
            let (e1, e2) = ([l(3), l(4), l(5)], [l(6), l(7), l(8)]);
            // p = d × e2, det = e1 · p.
            let p = [
                d[1].mul(e2[2]).sub(d[2].mul(e2[1])),
                d[2].mul(e2[0]).sub(d[0].mul(e2[2])),
                d[0].mul(e2[1]).sub(d[1].mul(e2[0])),
            ];
            let det = e1[0].mul(p[0]).add(e1[1].mul(p[1])).add(e1[2].mul(p[2]));
            let inv = one.div(det);
            let s = [o[0].sub(l(0)), o[1].sub(l(1)), o[2].sub(l(2))];
            let u = s[0]
                .mul(p[0])
                .add(s[1].mul(p[1]))
                .add(s[2].mul(p[2]))
                .mul(inv);
            // q = s × e1.
            let q = [
                s[1].mul(e1[2]).sub(s[2].mul(e1[1])),
                s[2].mul(e1[0]).sub(s[0].mul(e1[2])),
                s[0].mul(e1[1]).sub(s[1].mul(e1[0])),
            ];
            let v = d[0]
                .mul(q[0])
                .add(d[1].mul(q[1]))
                .add(d[2].mul(q[2]))
                .mul(inv);
            let t = e2[0]
                .mul(q[0])
                .add(e2[1].mul(q[1]))
                .add(e2[2].mul(q[2]))
                .mul(inv);
            let ok = det
                .mul(det)
                .gt(tiny)
                .and_not(
                    u.lt(zero)
                        .or(v.lt(zero))
                        .or(u.gt(one))
                        .or(v.gt(one))
                        .or(u.add(v).gt(l(9))),
                )
                .and(t.gt(F4::splat(ray.t_min)))
                .and(t.lt(F4::splat(t_max)));
            let mut bits = ok.bits();
            if bits == 0 {
                continue;
            }
            let (ta, ua, va) = (t.to_array(), u.to_array(), v.to_array());
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let k = gi * 4 + lane;
                if k < self.triangle.len() && ta[lane] < t_max {
                    t_max = ta[lane];
                    best = Some((ta[lane], self.triangle[k], ua[lane], va[lane]));
                    if any {
                        return best;
                    }
                }
            }
        }
        best
    }
}

/// Flat top-level objects as one triangle BVH.
pub struct FlatSet {
    mesh: TriangleMesh,
    /// The BVH, or `None` when the set is small enough to test whole.
    bvh: Option<TriangleBvh>,
    small: Option<SmallSet>,
    /// World-space unit normal of each triangle's surface as [`World::normal`]
    /// gives it (outward, flipped for `inverse`).
    normals: Vec<luz_math::Vec3>,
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
        let mut normals = Vec::new();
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
            let Some(tf) = leaf.still_transform() else {
                continue;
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
                let probe = Hit {
                    t: 0.0,
                    leaf: i,
                    shape_hit: ShapeHit {
                        t: 0.0,
                        index: if boxed { (j / 2) as u32 } else { 0 },
                        uv: (0.0, 0.0),
                    },
                    time: 0.0,
                };
                normals.push(world.normal(&probe, tf.point((t[0] + t[1] + t[2]) / 3.0)));
                // Boxes: two triangles per face, faces in the box's face order.
                owners.push((i, if boxed { (j / 2) as u32 } else { 0 }));
            }
            skip[k] = true;
        }
        if owners.len() < MIN_TRIANGLES {
            return None;
        }
        let (bvh, small) = if owners.len() <= SMALL_SET {
            (None, Some(SmallSet::new(&mesh, &owners)))
        } else {
            (Some(TriangleBvh::build(&mesh)), None)
        };
        Some(FlatSet {
            mesh,
            bvh,
            small,
            normals,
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

    /// The nearest flat face in `(t_min, t_max)`, and the surface's world-space
    /// unit normal there (as [`World::normal`] gives it).
    pub fn intersect(&self, ray: &Ray, t_min: f64, t_max: f64) -> Option<(Hit, luz_math::Vec3)> {
        let r = Self::tri_ray(ray, t_min, t_max);
        let (t, tri, u, v) = match (&self.small, &self.bvh) {
            (Some(small), _) => small.intersect(&r, false)?,
            (None, Some(bvh)) => {
                let mut st = TraversalStats::default();
                let h = bvh.intersect(&self.mesh, &r, &mut st)?;
                (h.t, h.triangle, h.u, h.v)
            }
            (None, None) => return None,
        };
        let (leaf, index) = self.owners[tri as usize];
        let t = f64::from(t);
        let hit = Hit {
            t,
            leaf,
            shape_hit: ShapeHit {
                t,
                index,
                uv: (f64::from(u), f64::from(v)),
            },
            time: ray.time,
        };
        Some((hit, self.normals[tri as usize]))
    }

    /// True when a flat face lies in `(t_min, t_max)`.
    pub fn occluded(&self, ray: &Ray, t_min: f64, t_max: f64) -> bool {
        let r = Self::tri_ray(ray, t_min, t_max);
        match (&self.small, &self.bvh) {
            (Some(small), _) => small.intersect(&r, true).is_some(),
            (None, Some(bvh)) => {
                let mut st = TraversalStats::default();
                bvh.occluded(&self.mesh, &r, &mut st)
            }
            (None, None) => false,
        }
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

    /// The nearest hit in `(t_min, t_max)` (see [`World::intersect`]) and the
    /// surface's unit normal there (as [`World::normal`] gives it).
    pub fn intersect(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        kind: RayKind,
    ) -> Option<(Hit, luz_math::Vec3)> {
        let with_normal = |h: Hit| {
            let n = self.world.normal(&h, ray.at(h.t));
            (h, n)
        };
        match &self.flat {
            None => self
                .world
                .intersect(ray, t_min, t_max, kind)
                .map(with_normal),
            Some(f) => {
                let near = f.intersect(ray, t_min, t_max);
                let limit = near.map_or(t_max, |h| h.0.t);
                if self.rest.is_empty() && self.world.unbounded.is_empty() {
                    return near;
                }
                match self.world.intersect_subset(
                    ray,
                    t_min,
                    limit,
                    kind,
                    &self.rest_accel,
                    &self.rest,
                ) {
                    Some(h) => Some(with_normal(h)),
                    None => near,
                }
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
                if self.rest.is_empty() && self.world.unbounded.is_empty() {
                    return Some(false);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::SampleRng;

    /// Möller–Trumbore in `f64`, one triangle at a time: (t, u, v).
    fn reference(tri: [[f32; 3]; 3], r: &TriRay) -> Option<(f64, f64, f64)> {
        let f = |a: [f32; 3]| luz_math::Vec3::new(a[0].into(), a[1].into(), a[2].into());
        let (a, b, c) = (f(tri[0]), f(tri[1]), f(tri[2]));
        let (o, d) = (f(r.origin), f(r.direction));
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-9 {
            return None;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > f64::from(r.t_min) && t < f64::from(r.t_max))
            .then_some((t, u, v))
    }

    #[test]
    fn quads_share_a_lane_and_are_hit_as_their_two_triangles() {
        let mut rng = SampleRng::from_seed(11);
        let mut x = move || rng.next_f64() as f32 * 2.0 - 1.0;
        // Random parallelograms (two triangles of one owner each), one quad that
        // is not a parallelogram, and a lone triangle.
        let mut mesh = TriangleMesh::default();
        let mut owners = Vec::new();
        let mut push = |mesh: &mut TriangleMesh, t: [[f32; 3]; 3], owner: u32| {
            let b = mesh.positions.len() as u32;
            mesh.positions.extend(t);
            mesh.indices.push([b, b + 1, b + 2]);
            owners.push((owner, 0));
        };
        for q in 0..9u32 {
            let a = [x(), x(), x() + 3.0];
            let (e1, e2) = ([x(), x(), x() * 0.3], [x(), x(), x() * 0.3]);
            let b = [a[0] + e1[0], a[1] + e1[1], a[2] + e1[2]];
            let c = [b[0] + e2[0], b[1] + e2[1], b[2] + e2[2]];
            let d = [a[0] + e2[0], a[1] + e2[1], a[2] + e2[2]];
            let d = if q == 8 { [d[0] + 0.3, d[1], d[2]] } else { d };
            push(&mut mesh, [a, b, c], q);
            push(&mut mesh, [a, c, d], q);
        }
        push(
            &mut mesh,
            [[x(), x(), 3.0], [x(), x(), 3.5], [x(), x(), 2.5]],
            99,
        );
        let count = mesh.indices.len();
        let set = SmallSet::new(&mesh, &owners);
        assert_eq!(set.triangle.len(), 8 + 2 + 1, "eight quads share lanes");
        let widths: Vec<bool> = [false, true]
            .into_iter()
            .filter(|&avx| !avx || set.avx)
            .collect();
        let mut hits = 0;
        for _ in 0..4000 {
            let r = TriRay {
                origin: [x() * 0.2, x() * 0.2, 0.0],
                direction: [x() * 0.5, x() * 0.5, 1.0],
                t_min: 1e-4,
                t_max: f32::INFINITY,
            };
            let want = (0..count)
                .filter_map(|i| reference(mesh.corners(i), &r).map(|h| (h, i)))
                .min_by(|a, b| a.0 .0.total_cmp(&b.0 .0));
            for &l in &widths {
                let got = set.intersect_with(l, &r, false);
                match (want, got) {
                    (Some(((t, u, v), i)), Some((gt, gi, _, _))) => {
                        hits += 1;
                        assert!((f64::from(gt) - t).abs() < 1e-4 * t.max(1.0), "{l:?}");
                        // The lane names the pair's first triangle.
                        let same = gi as usize == i || (gi as usize + 1 == i && i < 16);
                        let edge = u.min(v).min(1.0 - u - v) < 1e-4;
                        assert!(same || edge, "{l:?}: triangle {gi} for {i}");
                    }
                    (None, None) => {}
                    (w, g) => {
                        let edge = w.is_some_and(|((_, u, v), _)| u.min(v).min(1.0 - u - v) < 1e-4);
                        assert!(edge || g.is_some(), "{l:?}: {w:?} vs {g:?}");
                        assert!(edge, "{l:?}: {w:?} vs {g:?}");
                    }
                }
            }
        }
        assert!(hits > 500 * widths.len(), "only {hits} hits");
    }

    #[test]
    fn portable_and_avx_tests_find_the_nearest_triangle_as_the_reference_does() {
        let mut rng = SampleRng::from_seed(7);
        let mut x = move || rng.next_f64() as f32 * 2.0 - 1.0;
        for count in [1usize, 3, 8, 9, 17, 36, 64] {
            let mut mesh = TriangleMesh::default();
            for i in 0..count {
                for _ in 0..3 {
                    mesh.positions.push([x(), x(), x() + 3.0]);
                }
                let b = 3 * i as u32;
                mesh.indices.push([b, b + 1, b + 2]);
            }
            let owners: Vec<(u32, u32)> = (0..count as u32).map(|i| (i, 0)).collect();
            let set = SmallSet::new(&mesh, &owners);
            assert_eq!(set.triangle.len(), count, "no pairs of one owner here");
            // The portable test, and the AVX one where the CPU has it.
            let widths: Vec<bool> = [false, true]
                .into_iter()
                .filter(|&avx| !avx || set.avx)
                .collect();
            let (mut hits, mut agreed) = (0, 0);
            for _ in 0..4000 {
                let d = [x() * 0.5, x() * 0.5, 1.0];
                let r = TriRay {
                    origin: [x() * 0.2, x() * 0.2, 0.0],
                    direction: d,
                    t_min: 1e-4,
                    t_max: if x() > 0.5 { 3.0 } else { f32::INFINITY },
                };
                let want = (0..count)
                    .filter_map(|i| reference(mesh.corners(i), &r).map(|h| (h, i)))
                    .min_by(|a, b| a.0 .0.total_cmp(&b.0 .0));
                for &l in &widths {
                    let got = set.intersect_with(l, &r, false);
                    let any = set.intersect_with(l, &r, true);
                    assert_eq!(got.is_some(), any.is_some(), "{l:?}: any-hit disagrees");
                    match (want, got) {
                        (Some(((t, u, v), i)), Some((gt, gi, gu, gv))) => {
                            hits += 1;
                            // Near-ties may pick the other triangle; the distance agrees.
                            assert!((f64::from(gt) - t).abs() < 1e-4 * t.max(1.0), "{l:?}");
                            if gi as usize == i {
                                agreed += 1;
                                assert!((f64::from(gu) - u).abs() < 1e-3, "{l:?} u");
                                assert!((f64::from(gv) - v).abs() < 1e-3, "{l:?} v");
                            }
                        }
                        (None, None) => {}
                        // Grazing the edge of a triangle: f32 and f64 may part.
                        (w, g) => {
                            let edge = w
                                .is_some_and(|((_, u, v), _)| u.min(v).min(1.0 - u - v) < 1e-4)
                                || g.is_some_and(|(_, _, u, v)| u.min(v).min(1.0 - u - v) < 1e-4);
                            assert!(edge, "{l:?} count {count}: {w:?} vs {g:?}");
                        }
                    }
                }
            }
            assert!(hits > 100 * widths.len(), "count {count}: only {hits} hits");
            assert!(agreed * 100 >= hits * 99, "count {count}");
        }
    }
}
