//! The sphere, POV-Ray's `sphere { <center>, radius }`: the points at distance
//! `radius` from `center` (object space), inside where nearer.

use luz_math::{solve_quadratic, Bounds3, Ray, Vec3};

use super::{push_if, HitSink, ShapeHit, Surface};

/// A sphere's fields, borrowed from [`super::Geometry::Sphere`].
#[derive(Clone, Copy)]
pub(super) struct Sphere<'a> {
    /// Centre (object space).
    pub(super) center: &'a Vec3,
    /// Radius (object units).
    pub(super) radius: &'a f64,
}

impl Surface for Sphere<'_> {
    fn bounds(&self) -> Bounds3 {
        let Sphere { center, radius } = *self;
        Bounds3::new(
            *center - Vec3::splat(*radius),
            *center + Vec3::splat(*radius),
        )
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Sphere { center, radius } = *self;
        let oc = ray.origin - *center;
        let a = ray.direction.length_squared();
        let b = 2.0 * oc.dot(ray.direction);
        let c = oc.length_squared() - radius * radius;
        if let Some((t0, t1)) = solve_quadratic(a, b, c) {
            push_if(hits, t0, t_min, t_max, 0);
            push_if(hits, t1, t_min, t_max, 0);
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let Sphere { center, radius } = *self;
        (p - *center).length_squared() < radius * radius
    }

    fn normal(&self, p: Vec3, _hit: &ShapeHit) -> Vec3 {
        p - *self.center
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let radius = self.radius;
        Some(4.0 * PI * radius * radius)
    }

    fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        let Sphere { center, radius } = *self;
        let n = crate::warp::uniform_sphere(u);
        Some((*center + n * *radius, n))
    }
}
