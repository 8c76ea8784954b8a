//! POV-Ray's `ovus`: a bottom sphere of radius `b` at the origin and a top
//! sphere of radius `t` at height `v` (`b` unless POV-Ray 3.8's `distance`
//! says otherwise), joined by the inner part of a spindle torus: the circle of
//! radius `r` (twice the larger radius unless `radius` says otherwise) that
//! touches both spheres' circles from outside their axis side, turned about
//! y. The bottom sphere shows below its point of contact, the top sphere
//! above its, the joining piece between. Inside is POV-Ray's: in either ball,
//! or in the turned circle between the two heights of contact.
//!
//! Each of the three pieces is a [`Zone`]: a circle of the (radius, height)
//! plane turned about y, kept between two heights (a sphere's zone when the
//! circle is centred on the axis). A ray meets a zone's torus where the
//! quartic `(|q|² + R² - r²)² = 4 R² ρ²` vanishes (`q` from the circle's height,
//! `R` its centre's distance from the axis), the product of the two circles
//! through ±R; a root is kept on the circle the zone is made of.
//!
//! The uv is POV-Ray's: the sphere map about the point at height `t / 2`.
//! The areas of zones are exact (`2π r (c Δθ + Δy)`, `c` the signed distance
//! of the circle's centre from the axis); the tessellation follows the angle
//! about y and the circle's angle.

use luz_math::{poly::roots_in, solve_quadratic, Bounds3, Ray, Vec3};

use super::{
    box_shape::slab_span, fraction, grid, lerp, segments, turns, HitSink, ShapeHit, Surface,
};

/// A circle of the (ρ, y) plane, centred at `(c, cy)` with radius `r`
/// (`c ≤ 0`: the centre across the axis, or on it), turned about y and kept
/// between the heights `y0` and `y1`, on the side `ρ - c ≥ 0`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Zone {
    pub(super) c: f64,
    pub(super) cy: f64,
    pub(super) r: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
}

impl Zone {
    /// `(ρ - c)² + (y - cy)² - r²` at `p`: negative inside the turned circle.
    fn residual(&self, p: Vec3) -> f64 {
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        (rho - self.c).powi(2) + (p.y - self.cy).powi(2) - self.r * self.r
    }

    /// True when the circle is centred on the axis (a sphere's zone).
    fn is_sphere(&self) -> bool {
        self.c.abs() <= 1e-10 * self.r
    }

    /// The zone's hits in `(t_min, t_max)`, as `index`.
    pub(super) fn hits(
        &self,
        ray: &Ray,
        t_min: f64,
        t_max: f64,
        index: u32,
        hits: &mut impl HitSink,
    ) {
        let len = ray.direction.length();
        if len == 0.0 || self.y1 < self.y0 {
            return;
        }
        // The zone's box first: the torus's sphere is far larger than the zone.
        let (_, _, w) = self.extent();
        let m = 1e-9 * (1.0 + self.r + self.c.abs());
        let Some((ba, bb, _, _)) = slab_span(
            ray,
            Vec3::new(-w - m, self.y0 - m, -w - m),
            Vec3::new(w + m, self.y1 + m, w + m),
        ) else {
            return;
        };
        if bb <= t_min || ba >= t_max {
            return;
        }
        let d = ray.direction / len;
        let centre = Vec3::new(0.0, self.cy, 0.0);
        // The chord of the sphere about the centre that holds the whole torus.
        let big = self.c.abs() + self.r;
        let oc = ray.origin - centre;
        let b = oc.dot(d);
        let disc = b * b - (oc.length_squared() - big * big);
        if disc < 0.0 {
            return;
        }
        let (e0, e1) = (-b - disc.sqrt(), -b + disc.sqrt());
        let keep = |s: f64, hits: &mut dyn FnMut(ShapeHit)| {
            let t = s / len;
            let y = ray.origin.y + s * d.y;
            if t > t_min && t < t_max && y >= self.y0 && y <= self.y1 {
                hits(ShapeHit {
                    t,
                    index,
                    uv: (0.0, 0.0),
                });
            }
        };
        let mut sink = |h: ShapeHit| hits.push(h);
        if self.is_sphere() {
            if let Some((s0, s1)) =
                solve_quadratic(1.0, 2.0 * b, oc.length_squared() - self.r * self.r)
            {
                keep(s0, &mut sink);
                keep(s1, &mut sink);
            }
            return;
        }
        // From the chord's start, for accuracy.
        let start = e0.max(t_min * len).max(ba * len);
        let end = e1.min(t_max * len).min(bb * len);
        if start >= end {
            return;
        }
        let q = oc + d * start;
        let (r2, k2) = (self.c * self.c, self.r * self.r);
        let qq = q.length_squared();
        let qd = q.dot(d);
        let k = qq + r2 - k2;
        let (qxz, qdxz, dxz) = (
            q.x * q.x + q.z * q.z,
            q.x * d.x + q.z * d.z,
            d.x * d.x + d.z * d.z,
        );
        // (s² + 2 qd s + k)² - 4 R² (dxz s² + 2 qdxz s + qxz).
        let poly = [
            1.0,
            4.0 * qd,
            4.0 * qd * qd + 2.0 * k - 4.0 * r2 * dxz,
            4.0 * qd * k - 8.0 * r2 * qdxz,
            k * k - 4.0 * r2 * qxz,
        ];
        let margin = 1e-9 * big;
        for &s in roots_in(&poly, -margin, end - start + margin).iter() {
            let mut s = s;
            // Newton's steps on this circle's own residual.
            for _ in 0..2 {
                let p = q + d * s;
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                if rho == 0.0 {
                    break;
                }
                let g = (rho - self.c).powi(2) + p.y * p.y - k2;
                let dg = 2.0 * (rho - self.c) * (p.x * d.x + p.z * d.z) / rho + 2.0 * p.y * d.y;
                if dg.abs() < 1e-6 * self.r {
                    break;
                }
                let step = g / dg;
                if step.is_nan() || step.abs() >= 1e-3 * self.r {
                    break;
                }
                s -= step;
            }
            let p = q + d * s;
            let rho = (p.x * p.x + p.z * p.z).sqrt();
            let ours = (rho - self.c).powi(2) + p.y * p.y - k2;
            let other = (rho + self.c).powi(2) + p.y * p.y - k2;
            if ours.abs() <= other.abs() {
                keep(start + s, &mut sink);
            }
        }
    }

    /// Inside the turned circle and between the heights.
    pub(super) fn inside(&self, p: Vec3) -> bool {
        p.y >= self.y0 && p.y <= self.y1 && self.residual(p) < 0.0
    }

    /// The outward normal at `p` (not normalised).
    pub(super) fn normal(&self, p: Vec3) -> Vec3 {
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        let radial = if rho > 0.0 {
            Vec3::new(p.x / rho, 0.0, p.z / rho)
        } else {
            Vec3::X
        };
        radial * (rho - self.c) + Vec3::Y * (p.y - self.cy)
    }

    /// The circle's angles (from the outward horizontal, towards +y) at the
    /// zone's ends.
    fn angles(&self) -> (f64, f64) {
        let a = |y: f64| ((y - self.cy) / self.r).clamp(-1.0, 1.0).asin();
        (a(self.y0), a(self.y1))
    }

    /// The zone's area.
    pub(super) fn area(&self) -> f64 {
        if self.y1 <= self.y0 {
            return 0.0;
        }
        let (a0, a1) = self.angles();
        std::f64::consts::TAU * self.r * (self.c * (a1 - a0) + (a1.sin() - a0.sin()) * self.r)
    }

    /// The zone's height extent and largest radius.
    pub(super) fn extent(&self) -> (f64, f64, f64) {
        let (a0, a1) = self.angles();
        let widest = if a0 <= 0.0 && a1 >= 0.0 {
            1.0
        } else {
            a0.cos().max(a1.cos())
        };
        (self.y0, self.y1, (self.c + self.r * widest).max(0.0))
    }

    /// The radius of the zone's edge at its bottom and top.
    pub(super) fn rims(&self) -> (f64, f64) {
        let (a0, a1) = self.angles();
        (
            (self.c + self.r * a0.cos()).max(0.0),
            (self.c + self.r * a1.cos()).max(0.0),
        )
    }

    /// Triangles of the zone, `nu` around the axis, each point mapped by
    /// `place`, appended to `out`; its bottom and top edges are the circles
    /// of radii `rims` (those of the neighbouring pieces, so that seams close).
    pub(super) fn tessellate(
        &self,
        size: f64,
        nu: usize,
        rims: (f64, f64),
        place: impl Fn(Vec3) -> Vec3,
        out: &mut Vec<[Vec3; 3]>,
    ) {
        use std::f64::consts::TAU;
        if self.y1 <= self.y0 {
            return;
        }
        let (a0, a1) = self.angles();
        let nv = segments(self.r * (a1 - a0), size, 1);
        let at = |i: usize, j: usize| {
            let (rho, y) = if j == 0 {
                (rims.0, self.y0)
            } else if j == nv {
                (rims.1, self.y1)
            } else {
                let a = lerp(a0, a1, fraction(j, nv));
                (
                    (self.c + self.r * a.cos()).max(0.0),
                    self.cy + self.r * a.sin(),
                )
            };
            let (st, ct) = (TAU * fraction(i % nu, nu)).sin_cos();
            place(Vec3::new(rho * ct, y, rho * st))
        };
        // ∂θ × ∂y points towards the axis: flip.
        grid(nu, nv, true, at, out);
    }
}

/// An ovus prepared for intersection: its bottom sphere's zone, its top
/// sphere's and the joining zone.
#[derive(Debug)]
pub struct OvusGeometry {
    zones: [Zone; 3],
    /// Bottom radius, top radius, top sphere's height.
    spheres: (f64, f64, f64),
    bounds: Bounds3,
}

impl OvusGeometry {
    /// The ovus of bottom radius `b`, top radius `t`, the top sphere's centre
    /// at height `v`, joined by a circle of radius `r`; `None` when the circle
    /// cannot touch both spheres (the parser reports those).
    pub fn new(b: f64, t: f64, v: f64, r: f64) -> Option<OvusGeometry> {
        let (h, y) = luz_scene::ovus_joint(b, t, v, r)?;
        // The points of contact, on the lines from the centre through the
        // spheres' centres.
        let bottom = y - y * r / (r - b);
        let top = y + (v - y) * r / (r - t);
        if bottom.is_nan() || top.is_nan() || bottom >= top {
            return None;
        }
        let zones = [
            Zone {
                c: 0.0,
                cy: 0.0,
                r: b,
                y0: -b,
                y1: bottom.min(b),
            },
            Zone {
                c: 0.0,
                cy: v,
                r: t,
                y0: top.max(v - t),
                y1: v + t,
            },
            Zone {
                c: -h,
                cy: y,
                r,
                y0: bottom,
                y1: top,
            },
        ];
        let widest = zones.iter().map(|z| z.extent().2).fold(0.0, f64::max);
        Some(OvusGeometry {
            zones,
            spheres: (b, t, v),
            bounds: Bounds3::new(
                Vec3::new(-widest, -b, -widest),
                Vec3::new(widest, v + t, widest),
            ),
        })
    }
}

impl Surface for OvusGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        for (i, z) in self.zones.iter().enumerate() {
            z.hits(ray, t_min, t_max, i as u32, hits);
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let (b, t, v) = self.spheres;
        p.length_squared() < b * b
            || (p - Vec3::new(0.0, v, 0.0)).length_squared() < t * t
            || (self.zones[2].inside(p) && p.y > self.zones[2].y0 && p.y < self.zones[2].y1)
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        self.zones
            .get(hit.index as usize)
            .map_or(Vec3::Y, |z| z.normal(p))
    }

    fn area(&self) -> Option<f64> {
        Some(self.zones.iter().map(Zone::area).sum())
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let q = p - Vec3::new(0.0, 0.5 * self.spheres.1, 0.0);
        let len = q.length();
        if len == 0.0 {
            return (0.0, 0.5);
        }
        let v = 0.5 + (q.y / len).clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
        (turns(q.z, q.x), v)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let nu = segments(TAU * self.bounds.max.x, size, 3);
        let [bottom, top, joint] = &self.zones;
        // The seams take the spheres' rims.
        let (b, t) = (bottom.rims().1, top.rims().0);
        let mut out = Vec::new();
        bottom.tessellate(size, nu, (0.0, b), |p| p, &mut out);
        joint.tessellate(size, nu, (b, t), |p| p, &mut out);
        top.tessellate(size, nu, (t, 0.0), |p| p, &mut out);
        out
    }
}
