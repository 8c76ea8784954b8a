//! The sphere, POV-Ray's `sphere { <center>, radius }`: the points at distance
//! `radius` from `center` (object space), inside where nearer.
//!
//! Its uv is POV-Ray's spherical map: `u` the longitude about the y axis in
//! turns from +x towards +z, `v` the latitude from the south pole (−y, v = 0)
//! to the north pole (+y, v = 1). It is tessellated by latitude and longitude.

use luz_math::{solve_quadratic, Bounds3, Ray, Vec3};

use super::{fraction, grid, push_if, segments, turns, HitSink, ShapeHit, Surface};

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

    fn sampled_normal(&self, p: Vec3) -> Option<Vec3> {
        Some((p - *self.center).normalize())
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let q = p - *self.center;
        let len = q.length();
        if len == 0.0 {
            return (0.0, 0.5);
        }
        let v = 0.5 + (q.y / len).clamp(-1.0, 1.0).asin() / std::f64::consts::PI;
        (turns(q.z, q.x), v)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::{PI, TAU};
        let Sphere { center, radius } = *self;
        let r = radius.abs();
        let (nu, nv) = (segments(TAU * r, size, 3), segments(PI * r, size, 2));
        // Rows from the north pole (j = 0) to the south pole (j = nv), the
        // poles exact so that their fans close.
        let at = |i: usize, j: usize| {
            if j == 0 {
                return *center + Vec3::new(0.0, r, 0.0);
            }
            if j == nv {
                return *center + Vec3::new(0.0, -r, 0.0);
            }
            let (st, ct) = (PI * fraction(j, nv)).sin_cos();
            let (sp, cp) = (TAU * fraction(i % nu, nu)).sin_cos();
            *center + Vec3::new(st * cp, ct, st * sp) * r
        };
        let mut out = Vec::with_capacity(2 * nu * nv);
        // ∂φ × ∂θ points out for this parameterisation.
        grid(nu, nv, false, at, &mut out);
        out
    }
}
