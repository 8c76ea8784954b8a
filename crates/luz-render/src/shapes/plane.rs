//! The plane, POV-Ray's `plane { <normal>, distance }`: the points `p` with
//! `normal · p = distance` (object space, `normal` of unit length), inside on
//! the side opposite the normal.
//!
//! Its uv is the fractional part of the point's coordinates along two unit
//! axes of the plane (those [`crate::warp::orthonormal_basis`] gives for its
//! normal), so it tiles the plane with unit squares. Being unbounded, it has
//! no area and no tessellation.

use luz_math::{Bounds3, Ray, Vec3};

use super::{push_if, HitSink, ShapeHit, Surface};

/// A plane's fields, borrowed from [`super::Geometry::Plane`].
#[derive(Clone, Copy)]
pub(super) struct Plane<'a> {
    /// Unit normal (object space).
    pub(super) normal: &'a Vec3,
    /// Offset along the normal (object units).
    pub(super) d: &'a f64,
}

impl Surface for Plane<'_> {
    fn bounds(&self) -> Bounds3 {
        Bounds3::INFINITE
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Plane { normal, d } = *self;
        let dn = normal.dot(ray.direction);
        if dn != 0.0 {
            let t = (d - normal.dot(ray.origin)) / dn;
            push_if(hits, t, t_min, t_max, 0);
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let Plane { normal, d } = *self;
        normal.dot(p) < *d
    }

    fn normal(&self, _p: Vec3, _hit: &ShapeHit) -> Vec3 {
        *self.normal
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let (a, b) = crate::warp::orthonormal_basis(*self.normal);
        let unit = |x: f64| {
            let f = x.rem_euclid(1.0);
            if f < 1.0 {
                f
            } else {
                0.0
            }
        };
        (unit(p.dot(a)), unit(p.dot(b)))
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}
