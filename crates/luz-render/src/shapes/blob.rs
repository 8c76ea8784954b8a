//! POV-Ray's `blob`: the points where the components' summed field exceeds
//! the threshold. A sphere component about `c` of radius `r` and strength
//! `S` adds `S (1 - d²/r²)²` within `r` of `c`; a cylinder adds the same of
//! the distance from its axis between its ends, and of the distance from
//! each end beyond it (hemispherical caps). Each component may be
//! transformed (an ellipsoidal sphere, a slanted cylinder).
//!
//! Along a ray each part's `d²/r²` is a quadratic in `t` (affine transforms
//! keep `t`), so the summed field is a quartic in `t` between the places
//! where parts begin and end: the ray is cut there, and each piece's quartic
//! is solved by Sturm sequences (POV-Ray's method). The normal is the field's
//! gradient, turned outward. The uv is the direction from the bounds' centre
//! by its angles; area, sampling and tessellation are not provided.

use std::cell::RefCell;

use luz_math::{poly::roots_in, solve_quadratic, Bounds3, Ray, Transform, Vec3};
use luz_scene::BlobData;

use super::{direction_uv, HitSink, ShapeHit, Surface};

/// A blob prepared for intersection.
#[derive(Debug)]
pub struct BlobGeometry {
    threshold: f64,
    elements: Vec<Element>,
    bounds: Bounds3,
    /// Over the components' boxes, for blobs of many: a ray (a point) then
    /// meets (lies in) only the few whose boxes it crosses (that hold it).
    bvh: Option<crate::bvh::Bvh>,
}

/// Fewest components for which the blob builds its hierarchy.
const BVH_ELEMENTS: usize = 12;

thread_local! {
    /// Per-thread list of the components a ray or point may meet.
    static CANDIDATES: RefCell<Vec<u32>> = const { RefCell::new(Vec::new()) };
}

#[derive(Debug)]
struct Element {
    cylinder: Option<f64>,
    inv_r2: f64,
    strength: f64,
    transform: Transform,
}

/// A part's span along the ray and its `q(t) = a t² + b t + c`.
#[derive(Clone, Copy, Debug)]
struct Part {
    t0: f64,
    t1: f64,
    q: [f64; 3],
    strength: f64,
}

thread_local! {
    /// Per-thread scratch for the parts and cuts of one ray (no allocation per ray).
    static SCRATCH: RefCell<(Vec<Part>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl BlobGeometry {
    /// The blob of `data`; `None` without components.
    pub fn new(data: &BlobData) -> Option<BlobGeometry> {
        let elements: Vec<Element> = data
            .elements
            .iter()
            .filter(|e| e.radius > 0.0 && e.strength != 0.0)
            .map(|e| Element {
                cylinder: e.cylinder,
                inv_r2: 1.0 / (e.radius * e.radius),
                strength: e.strength,
                transform: e.transform,
            })
            .collect();
        if elements.is_empty() {
            return None;
        }
        let bvh = (elements.len() >= BVH_ELEMENTS).then(|| {
            let boxes: Vec<Bounds3> = data
                .elements
                .iter()
                .filter(|e| e.radius > 0.0 && e.strength != 0.0)
                .map(|e| {
                    // A little wider than the component, so that a ray
                    // grazing it is never passed over by rounding.
                    let r = e.radius * (1.0 + 1e-6);
                    let l = e.cylinder.unwrap_or(0.0);
                    let local = Bounds3::new(Vec3::new(-r, -r, -r), Vec3::new(r, r, l + r));
                    let b = local.transformed(&e.transform);
                    let pad = (b.max - b.min).max_component() * 1e-9;
                    Bounds3::new(b.min - Vec3::splat(pad), b.max + Vec3::splat(pad))
                })
                .collect();
            crate::bvh::Bvh::build(&boxes)
        });
        let bvh = bvh.filter(|b| b.node_count() > 0);
        Some(BlobGeometry {
            threshold: data.threshold,
            elements,
            bounds: data.bounds(),
            bvh,
        })
    }

    /// Call `f` with each component that may meet the line of `ray` (all of
    /// them without a hierarchy), in the components' order: sums over them
    /// then add in the same order whichever are passed over.
    fn for_each_on_line(&self, ray: &Ray, f: impl FnMut(&Element)) {
        let inv = Vec3::ONE.div_elem(ray.direction);
        self.for_each_candidate(f, |bvh, c| {
            bvh.for_each_candidate(ray, inv, f64::NEG_INFINITY, f64::INFINITY, |i| {
                c.push(i);
                f64::INFINITY
            });
        });
    }

    /// [`BlobGeometry::for_each_on_line`] for the components that may hold `p`.
    fn for_each_at(&self, p: Vec3, f: impl FnMut(&Element)) {
        self.for_each_candidate(f, |bvh, c| bvh.for_each_containing(p, |i| c.push(i)));
    }

    /// Call `f` with the components `gather` lists from the hierarchy (all
    /// of them without one), in their order.
    fn for_each_candidate(
        &self,
        mut f: impl FnMut(&Element),
        gather: impl FnOnce(&crate::bvh::Bvh, &mut Vec<u32>),
    ) {
        let Some(bvh) = &self.bvh else {
            self.elements.iter().for_each(f);
            return;
        };
        CANDIDATES.with(|c| {
            let Ok(mut c) = c.try_borrow_mut() else {
                self.elements.iter().for_each(&mut f);
                return;
            };
            c.clear();
            gather(bvh, &mut c);
            c.sort_unstable();
            for &i in c.iter() {
                f(&self.elements[i as usize]);
            }
        });
    }

    /// The summed field at `p` (blob space).
    pub fn field(&self, p: Vec3) -> f64 {
        // Components that do not hold `p` add nothing (the sum skips them,
        // as it skips every one beyond its radius).
        let mut sum = 0.0;
        self.for_each_at(p, |e| {
            let q = e.q_at(e.transform.inverse_point(p));
            if q < 1.0 {
                sum += e.strength * (1.0 - q) * (1.0 - q);
            }
        });
        sum
    }

    fn parts(&self, ray: &Ray, parts: &mut Vec<Part>) {
        self.for_each_on_line(ray, |e| {
            let o = e.transform.inverse_point(ray.origin);
            let d = e.transform.inverse_vector(ray.direction);
            let k = e.inv_r2;
            // |o + t d - c|²/r² as a quadratic in t.
            let sphere = |c: Vec3| {
                let oc = o - c;
                [d.dot(d) * k, 2.0 * oc.dot(d) * k, oc.dot(oc) * k]
            };
            let chord = |q: [f64; 3]| solve_quadratic(q[0], q[1], q[2] - 1.0);
            match e.cylinder {
                None => {
                    let q = sphere(Vec3::ZERO);
                    if let Some(span) = chord(q) {
                        add(parts, span, ALL, q, e.strength);
                    }
                }
                Some(len) => {
                    // The body: x² + y² within the slab 0 ≤ z ≤ len.
                    let q = [
                        (d.x * d.x + d.y * d.y) * k,
                        2.0 * (o.x * d.x + o.y * d.y) * k,
                        (o.x * o.x + o.y * o.y) * k,
                    ];
                    let slab = if d.z == 0.0 {
                        (0.0..=len).contains(&o.z).then_some(ALL)
                    } else {
                        let (a, b) = (-o.z / d.z, (len - o.z) / d.z);
                        Some((a.min(b), a.max(b)))
                    };
                    let body = if q[0] == 0.0 {
                        // Parallel to the axis: inside the tube all along, or not at all.
                        (q[2] < 1.0).then_some(ALL)
                    } else {
                        chord(q)
                    };
                    if let (Some(span), Some(slab)) = (body, slab) {
                        add(parts, span, slab, q, e.strength);
                    }
                    // The caps: spheres at the ends, beyond them.
                    for (c, beyond) in [(0.0, -1.0), (len, 1.0)] {
                        let q = sphere(Vec3::new(0.0, 0.0, c));
                        let Some(span) = chord(q) else { continue };
                        // Beyond the end plane: (z - c) · beyond ≥ 0.
                        let (lo, hi) = if d.z == 0.0 {
                            if (o.z - c) * beyond >= 0.0 {
                                ALL
                            } else {
                                continue;
                            }
                        } else {
                            let tc = (c - o.z) / d.z;
                            if d.z * beyond > 0.0 {
                                (tc, f64::INFINITY)
                            } else {
                                (f64::NEG_INFINITY, tc)
                            }
                        };
                        add(parts, span, (lo, hi), q, e.strength);
                    }
                }
            }
        });
    }
}

/// The whole ray.
const ALL: (f64, f64) = (f64::NEG_INFINITY, f64::INFINITY);

/// A part over the chord `span` where it lies within `clip`, if any of it does.
fn add(parts: &mut Vec<Part>, span: (f64, f64), clip: (f64, f64), q: [f64; 3], strength: f64) {
    let (t0, t1) = (span.0.max(clip.0), span.1.min(clip.1));
    if t0 < t1 {
        parts.push(Part {
            t0,
            t1,
            q,
            strength,
        });
    }
}

impl Element {
    /// `d²/r²` of the part that holds the component-space point `p`.
    fn q_at(&self, p: Vec3) -> f64 {
        match self.cylinder {
            None => p.dot(p) * self.inv_r2,
            Some(len) => {
                let z = if p.z < 0.0 {
                    p.z
                } else if p.z > len {
                    p.z - len
                } else {
                    0.0
                };
                (p.x * p.x + p.y * p.y + z * z) * self.inv_r2
            }
        }
    }

    /// The gradient of `q` at the component-space point `p`.
    fn q_gradient(&self, p: Vec3) -> Vec3 {
        let z = match self.cylinder {
            None => p.z,
            Some(_) if p.z < 0.0 => p.z,
            Some(len) if p.z > len => p.z - len,
            Some(_) => 0.0,
        };
        Vec3::new(p.x, p.y, z) * (2.0 * self.inv_r2)
    }
}

impl Surface for BlobGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        SCRATCH.with(|s| {
            let Ok(mut s) = s.try_borrow_mut() else {
                return;
            };
            let (parts, cuts) = &mut *s;
            parts.clear();
            cuts.clear();
            self.parts(ray, parts);
            if parts.is_empty() {
                return;
            }
            for p in parts.iter() {
                cuts.push(p.t0);
                cuts.push(p.t1);
            }
            cuts.sort_unstable_by(f64::total_cmp);
            for w in cuts.windows(2) {
                let (a, b) = (w[0].max(t_min), w[1].min(t_max));
                if a >= b {
                    continue;
                }
                let mid = 0.5 * (w[0] + w[1]);
                // The quartic of the parts active here, less the threshold, in
                // τ = t - mid (well scaled however far the ray comes from).
                let mut c = [0.0f64; 5];
                c[4] = -self.threshold;
                for p in parts.iter().filter(|p| p.t0 <= mid && mid <= p.t1) {
                    let [qa, qb, qc] = p.q;
                    // q(mid + τ) = qa τ² + (2 qa mid + qb) τ + q(mid).
                    let (qb, qc) = (2.0 * qa * mid + qb, (qa * mid + qb) * mid + qc);
                    let s = p.strength;
                    // s (1 - 2q + q²), highest power first.
                    c[0] += s * qa * qa;
                    c[1] += s * 2.0 * qa * qb;
                    c[2] += s * (qb * qb + 2.0 * qa * qc - 2.0 * qa);
                    c[3] += s * (2.0 * qb * qc - 2.0 * qb);
                    c[4] += s * (qc * qc - 2.0 * qc + 1.0);
                }
                for &tau in roots_in(&c, a - mid, b - mid).iter() {
                    hits.push(ShapeHit {
                        t: mid + tau,
                        index: 0,
                        uv: (0.0, 0.0),
                    });
                }
            }
        });
    }

    fn inside(&self, p: Vec3) -> bool {
        self.field(p) > self.threshold
    }

    fn normal(&self, p: Vec3, _hit: &ShapeHit) -> Vec3 {
        // Outward: minus the field's gradient, Σ 2 S (1 - q) ∇q.
        let mut n = Vec3::ZERO;
        self.for_each_at(p, |e| {
            let l = e.transform.inverse_point(p);
            let q = e.q_at(l);
            if q < 1.0 {
                let g = e.transform.normal(e.q_gradient(l));
                n += g * (2.0 * e.strength * (1.0 - q));
            }
        });
        if n.length_squared() > 0.0 {
            n
        } else {
            Vec3::Y
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let c = if self.bounds.is_finite() {
            self.bounds.centroid()
        } else {
            Vec3::ZERO
        };
        direction_uv(p - c)
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hierarchy over a blob's components changes no hit, field or
    /// normal: the same bits as the blob without it, on random rays and
    /// points through a blob of 300 spheres and cylinders (some negative).
    #[test]
    fn the_component_hierarchy_changes_nothing() {
        let mut state = 5u64;
        let mut r = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let elements: Vec<luz_scene::BlobElement> = (0..300)
            .map(|i| luz_scene::BlobElement {
                cylinder: (i % 3 == 0).then(|| 0.5 + r()),
                radius: 0.3 + 0.5 * r(),
                strength: if i % 7 == 0 { -0.5 } else { 1.0 + r() },
                transform: Transform::rotate_degrees(Vec3::new(r() * 90.0, r() * 90.0, 0.0)).then(
                    &Transform::translate(Vec3::new(
                        r() * 10.0 - 5.0,
                        r() * 10.0 - 5.0,
                        r() * 2.0 - 1.0,
                    )),
                ),
                texture: None,
            })
            .collect();
        let data = BlobData {
            threshold: 0.6,
            elements,
            textures: Vec::new(),
        };
        let with = BlobGeometry::new(&data).unwrap();
        let mut without = BlobGeometry::new(&data).unwrap();
        assert!(with.bvh.is_some());
        without.bvh = None;
        let mut tested = 0;
        for _ in 0..2000 {
            let o = Vec3::new(r() * 16.0 - 8.0, r() * 16.0 - 8.0, -6.0);
            let target = Vec3::new(r() * 12.0 - 6.0, r() * 12.0 - 6.0, r() * 2.0 - 1.0);
            let ray = Ray::new(o, (target - o).normalize());
            let (mut a, mut b) = (Vec::new(), Vec::new());
            with.all_hits(&ray, 1e-9, f64::INFINITY, &mut a);
            without.all_hits(&ray, 1e-9, f64::INFINITY, &mut b);
            let bits = |h: &[ShapeHit]| h.iter().map(|h| h.t.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b));
            for h in &a {
                let p = ray.at(h.t);
                assert_eq!(
                    [with.normal(p, h)].map(|n| [n.x, n.y, n.z].map(f64::to_bits)),
                    [without.normal(p, h)].map(|n| [n.x, n.y, n.z].map(f64::to_bits))
                );
                tested += 1;
            }
            assert_eq!(
                with.field(target).to_bits(),
                without.field(target).to_bits()
            );
        }
        assert!(tested > 500, "{tested} hits");
    }
}
