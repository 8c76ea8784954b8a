//! The plane, POV-Ray's `plane { <normal>, distance }`: the points `p` with
//! `normal · p = distance` (object space, `normal` of unit length), inside on
//! the side opposite the normal.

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
}
