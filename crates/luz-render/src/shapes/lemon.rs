//! POV-Ray's `lemon` (3.8): between a base disc and an apex disc, the inner
//! part of a spindle torus whose circle passes through both discs' rims. In
//! its own frame (the base at the origin, the apex at height 1 on the y
//! axis, every length over the distance between them) the surface is one
//! [`Zone`] of the heights [0, 1] and, unless `open`, the two discs. Inside is
//! POV-Ray's: between the discs' heights and inside the turned circle.
//!
//! The uv is POV-Ray's (behind its `POV_ENABLE_LEMON_UV`): `u` the angle
//! about the axis in turns; `v` from 0.25 at the apex to 0.75 at the base on
//! the side, from 0 at the apex disc's centre to 0.25 at its rim, and from
//! 0.75 at the base disc's rim to 1 at its centre. The area is exact and the
//! tessellation follows the angle and the circle's angle.

use luz_math::{Bounds3, Ray, Vec3};
use luz_scene::{cylinder_bounds, lemon_circle, lemon_widest};

use super::{fraction, grid, ovus::Zone, segments, turns, HitSink, ShapeHit, Surface};

/// The hit index of the side; the base disc is 1, the apex disc 2.
const SIDE: u32 = 0;
const BASE: u32 = 1;
const APEX: u32 = 2;

/// A lemon prepared for intersection.
#[derive(Debug)]
pub struct LemonGeometry {
    /// The frame: the base, and unit vectors across, along and across.
    base: Vec3,
    frame: [Vec3; 3],
    /// The distance from base to apex: the frame's unit of length.
    length: f64,
    zone: Zone,
    /// Disc radii in the frame's units.
    base_radius: f64,
    apex_radius: f64,
    open: bool,
    bounds: Bounds3,
}

impl LemonGeometry {
    /// The lemon from `base` (radius `base_radius`) to `apex` (radius
    /// `apex_radius`) of the given inner radius (raised to the least one);
    /// `None` when base and apex coincide or a radius is negative.
    pub fn new(
        apex: Vec3,
        apex_radius: f64,
        base: Vec3,
        base_radius: f64,
        inner_radius: f64,
        open: bool,
    ) -> Option<LemonGeometry> {
        let axis = apex - base;
        let length = axis.length();
        let valid = length > 1e-10
            && length.is_finite()
            && apex_radius >= 0.0
            && base_radius >= 0.0
            && inner_radius >= 0.0;
        if !valid {
            return None;
        }
        let w = axis / length;
        // Any unit vector across the axis, then the third to make a right-handed frame.
        let seed = if w.x.abs() < 0.9 { Vec3::X } else { Vec3::Z };
        let e1 = (seed - w * seed.dot(w)).normalize();
        let e2 = e1.cross(w);
        let (a, b) = (apex_radius / length, base_radius / length);
        let (c, cy, r) = lemon_circle(a, b, inner_radius / length);
        let zone = Zone {
            c,
            cy,
            r,
            y0: 0.0,
            y1: 1.0,
        };
        let bounds = cylinder_bounds(base, apex, lemon_widest(a, b, r) * length);
        Some(LemonGeometry {
            base,
            frame: [e1, w, e2],
            length,
            zone,
            base_radius: b,
            apex_radius: a,
            open,
            bounds,
        })
    }

    /// A point in the lemon's frame.
    fn local(&self, p: Vec3) -> Vec3 {
        let q = (p - self.base) / self.length;
        Vec3::new(
            q.dot(self.frame[0]),
            q.dot(self.frame[1]),
            q.dot(self.frame[2]),
        )
    }

    /// A vector of the lemon's frame in object space (not scaled).
    fn turn_out(&self, v: Vec3) -> Vec3 {
        self.frame[0] * v.x + self.frame[1] * v.y + self.frame[2] * v.z
    }

    /// A point of the lemon's frame in object space.
    fn place(&self, p: Vec3) -> Vec3 {
        self.base + self.turn_out(p) * self.length
    }
}

impl Surface for LemonGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let o = self.local(ray.origin);
        let dv = ray.direction / self.length;
        let d = Vec3::new(
            dv.dot(self.frame[0]),
            dv.dot(self.frame[1]),
            dv.dot(self.frame[2]),
        );
        let local = Ray::at_time(o, d, ray.time);
        self.zone.hits(&local, t_min, t_max, SIDE, hits);
        if self.open || d.y == 0.0 {
            return;
        }
        for (index, y, r) in [(BASE, 0.0, self.base_radius), (APEX, 1.0, self.apex_radius)] {
            let t = (y - o.y) / d.y;
            let (x, z) = (o.x + t * d.x, o.z + t * d.z);
            if r > 0.0 && x * x + z * z <= r * r && t > t_min && t < t_max {
                hits.push(ShapeHit {
                    t,
                    index,
                    uv: (0.0, 0.0),
                });
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        self.zone.inside(self.local(p))
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match hit.index {
            BASE => -self.frame[1],
            APEX => self.frame[1],
            _ => self.turn_out(self.zone.normal(self.local(p))),
        }
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let discs = if self.open {
            0.0
        } else {
            PI * (self.base_radius.powi(2) + self.apex_radius.powi(2))
        };
        Some((self.zone.area() + discs) * self.length * self.length)
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let q = self.local(p);
        let rho = (q.x * q.x + q.z * q.z).sqrt();
        let v = match hit.index {
            APEX if self.apex_radius > 0.0 => rho / (4.0 * self.apex_radius),
            BASE if self.base_radius > 0.0 => 1.0 - rho / (4.0 * self.base_radius),
            APEX => 0.0,
            BASE => 1.0,
            _ => 0.75 - 0.5 * q.y.clamp(0.0, 1.0),
        };
        (turns(q.z, q.x), v)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let size = size / self.length;
        let nu = segments(
            TAU * lemon_widest(self.apex_radius, self.base_radius, self.zone.r),
            size,
            3,
        );
        let mut out = Vec::new();
        let rims = (self.base_radius, self.apex_radius);
        self.zone
            .tessellate(size, nu, rims, |p| self.place(p), &mut out);
        if !self.open {
            for (y, r, up) in [
                (0.0, self.base_radius, false),
                (1.0, self.apex_radius, true),
            ] {
                if r == 0.0 {
                    continue;
                }
                let nv = segments(r, size, 1);
                let at = |i: usize, j: usize| {
                    let (st, ct) = (TAU * fraction(i % nu, nu)).sin_cos();
                    let rho = r * fraction(j, nv);
                    self.place(Vec3::new(rho * ct, y, rho * st))
                };
                // ∂θ × ∂ρ points along the axis.
                grid(nu, nv, !up, at, &mut out);
            }
        }
        out
    }
}
