//! POV-Ray's `isosurface`: the points where a function `f(x, y, z)` crosses its
//! threshold, inside a container (a box or a sphere); the inside is where
//! `f < threshold`. Unless `open`, the container's own surface closes the
//! object where it cuts through the inside.
//!
//! The roots along a ray are found by POV-Ray 3.7's method (R. Suzuki's): the
//! container's interval is halved as long as the values at its ends, less the
//! most the function can fall between them (`max_gradient` times the length),
//! leave room for a crossing, down to `accuracy`; the first interval whose far
//! end is inside gives the root. `evaluate` adapts the gradient bound along
//! the ray from the differences it meets (here per ray, so images do not
//! depend on the order pixels are rendered in). The normal is the function's
//! forward difference over `accuracy`, or the container's face where the
//! container closes the object. The uv is the direction from the container's
//! centre by its angles; the area is not known in closed form and the surface
//! is not tessellated (an empty list).

use luz_math::{Bounds3, Ray, Vec3};
use luz_scene::func::Program;
use luz_scene::{Container, IsosurfaceData};

use super::{direction_uv, HitSink, ShapeHit, Surface};
use crate::Functions;

/// `ShapeHit::index` of a hit on the function's surface (0–5 are the box
/// container's faces -x, +x, -y, +y, -z, +z; 6 the sphere container).
const SURFACE: u32 = 7;
const SPHERE_SIDE: u32 = 6;

/// An isosurface prepared for intersection.
#[derive(Debug)]
pub struct IsosurfaceGeometry {
    data: IsosurfaceData,
}

/// The state of one ray's root search: its object-space line, the sign the
/// function is read with (flipped to look for the way out once inside), and
/// the gradient bound (changing along the ray under `evaluate`).
struct Search<'a> {
    f: &'a Program,
    threshold: f64,
    o: Vec3,
    d: Vec3,
    dlen: f64,
    sign: f64,
    max_gradient: f64,
    accuracy: f64,
    evaluate: Option<[f64; 3]>,
}

impl Search<'_> {
    #[inline]
    fn value(&self, t: f64) -> f64 {
        self.sign * (self.f.eval3(self.o + self.d * t, &Functions) - self.threshold)
    }

    #[inline]
    fn unsigned(&self, t: f64) -> f64 {
        self.f.eval3(self.o + self.d * t, &Functions) - self.threshold
    }

    /// The first root in `[t0, t1]`, if the bound finds one.
    fn find_root(&mut self, t0: f64, t1: f64, open: bool) -> Option<f64> {
        let mut f0 = self.value(t0);
        if open && f0 < 0.0 {
            self.sign = -self.sign;
            f0 = -f0;
        }
        let f1 = self.value(t1);
        let span = t1 - t0;
        if let Some([p0, _, p2]) = self.evaluate {
            if self.max_gradient > p0 {
                self.max_gradient *= p2;
            }
        }
        let drop = self.max_gradient * self.dlen * span;
        self.subdivide((t0, f0), (t1, f1), drop, span, 1.0 / (self.dlen * span))
    }

    fn subdivide(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        mut drop: f64,
        span: f64,
        inv_len: f64,
    ) -> Option<f64> {
        if let Some([_, p1, _]) = self.evaluate {
            let slope = ((b.1 - a.1) * inv_len).abs();
            if self.max_gradient < slope * p1 {
                self.max_gradient = slope * p1 * p1;
                drop = self.max_gradient * self.dlen * span;
            }
        }
        if span < self.accuracy {
            return (b.1 < 0.0).then_some(b.0);
        }
        if a.1 + b.1 - drop >= 0.0 {
            return None;
        }
        let half = span * 0.5;
        let mt = a.0 + half;
        let m = (mt, self.value(mt));
        self.subdivide(a, m, drop * 0.5, half, inv_len * 2.0)
            .or_else(|| self.subdivide(m, b, drop * 0.5, half, inv_len * 2.0))
    }
}

impl IsosurfaceGeometry {
    /// The isosurface of `data`.
    pub fn new(data: &IsosurfaceData) -> Option<IsosurfaceGeometry> {
        Some(IsosurfaceGeometry { data: data.clone() })
    }

    /// `f(p) - threshold`.
    #[inline]
    fn field(&self, p: Vec3) -> f64 {
        self.data.function.eval3(p, &Functions) - self.data.threshold
    }

    /// The container's interval along the ray and the faces it enters and
    /// leaves by.
    fn container_span(&self, ray: &Ray) -> Option<(f64, f64, u32, u32)> {
        container_span(&self.data.container, ray)
    }
}

/// The interval of `ray` within the container `c` (ending ahead of the
/// origin) and the faces it enters and leaves by (0–5 a box's, 6 the sphere).
pub(super) fn container_span(c: &Container, ray: &Ray) -> Option<(f64, f64, u32, u32)> {
    match *c {
        Container::Box { min, max } => {
            super::box_shape::slab_span(ray, min, max).filter(|s| s.1 > 0.0)
        }
        Container::Sphere { center, radius } => {
            let oc = ray.origin - center;
            let a = ray.direction.length_squared();
            let b = oc.dot(ray.direction);
            let c = oc.length_squared() - radius * radius;
            let disc = b * b - a * c;
            if disc <= 0.0 {
                return None;
            }
            let s = disc.sqrt();
            let (t0, t1) = ((-b - s) / a, (-b + s) / a);
            (t1 > 0.0).then_some((t0, t1, SPHERE_SIDE, SPHERE_SIDE))
        }
    }
}

impl Surface for IsosurfaceGeometry {
    fn bounds(&self) -> Bounds3 {
        self.data.container.bounds()
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Some((d1, d2, side1, side2)) = self.container_span(ray) else {
            return;
        };
        let iso = &self.data;
        let acc = iso.accuracy;
        let mut s = Search {
            f: &iso.function,
            threshold: iso.threshold,
            o: ray.origin,
            d: ray.direction,
            dlen: ray.direction.length(),
            sign: 1.0,
            max_gradient: iso.max_gradient,
            accuracy: acc,
            evaluate: iso.evaluate,
        };
        let near = acc * iso.max_gradient * 4.0;
        let mut found: [Option<(f64, u32)>; 12] = [None; 12];
        let mut n = 0usize;
        let mut traced = 0u32;
        let mut d1 = d1.max(0.0);
        if !iso.open {
            let f = s.unsigned(d1);
            if d1 > acc {
                if f < 0.0 {
                    // The container cuts through the inside: its face is the surface.
                    found[n] = Some((d1, side1));
                    n += 1;
                    traced += 1;
                    s.sign = -1.0;
                }
            } else {
                if f < near {
                    d1 = acc * 5.0;
                    if s.unsigned(d1) < 0.0 {
                        s.sign = -1.0;
                    }
                }
                if s.unsigned(d2) < 0.0 {
                    found[n] = Some((d2, side2));
                    n += 1;
                }
            }
        }
        let tmax = d2.min(1e10);
        let mut tmin = d1.min(tmax);
        if tmax - tmin < acc {
            // Too short to search; a container hit made on the way is undone.
            n = n.saturating_sub(1);
            return push_found(&found[..n], t_min, t_max, hits);
        }
        if tmin < acc && s.sign == 1.0 && s.unsigned(tmin).abs() < near {
            // Starting on the surface: step off it, into it if that is the way.
            tmin = acc * 5.0;
            if s.unsigned(tmin) < 0.0 {
                s.sign = -1.0;
            }
        }
        while traced < iso.max_trace {
            let Some(t) = s.find_root(tmin, tmax, iso.open) else {
                break;
            };
            if n < found.len() {
                found[n] = Some((t, SURFACE));
                n += 1;
            }
            tmin = t + acc * 5.0;
            if tmax - tmin < acc {
                break;
            }
            s.sign = -s.sign;
            traced += 1;
        }
        push_found(&found[..n], t_min, t_max, hits);
    }

    fn inside(&self, p: Vec3) -> bool {
        let in_container = match self.data.container {
            Container::Box { min, max } => {
                p.x >= min.x
                    && p.x <= max.x
                    && p.y >= min.y
                    && p.y <= max.y
                    && p.z >= min.z
                    && p.z <= max.z
            }
            Container::Sphere { center, radius } => {
                (p - center).length_squared() <= radius * radius
            }
        };
        in_container && self.field(p) <= 0.0
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match hit.index {
            i @ 0..=5 => {
                let mut n = Vec3::ZERO;
                n[(i / 2) as usize] = if i % 2 == 0 { -1.0 } else { 1.0 };
                n
            }
            _ => {
                if let Container::Sphere { center, radius } = self.data.container {
                    let r = p - center;
                    if (r.length() - radius).abs() < 1e-10 {
                        return r / radius;
                    }
                }
                let acc = self.data.accuracy;
                let f = self.field(p);
                let n = Vec3::new(
                    self.field(p + Vec3::new(acc, 0.0, 0.0)) - f,
                    self.field(p + Vec3::new(0.0, acc, 0.0)) - f,
                    self.field(p + Vec3::new(0.0, 0.0, acc)) - f,
                );
                if n == Vec3::ZERO {
                    Vec3::X
                } else {
                    n
                }
            }
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        direction_uv(p - self.data.container.bounds().centroid())
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}

fn push_found(found: &[Option<(f64, u32)>], t_min: f64, t_max: f64, hits: &mut impl HitSink) {
    for &(t, index) in found.iter().flatten() {
        if t > t_min && t < t_max {
            hits.push(ShapeHit {
                t,
                index,
                uv: (0.0, 0.0),
            });
        }
    }
}
