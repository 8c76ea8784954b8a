//! The disc, POV-Ray's `disc { <center>, <normal>, radius [, hole_radius] }`:
//! the flat annulus `hole_radius ≤ |p - center| ≤ radius` in the plane through
//! `center` with unit `normal` (object space). Its inside is the half-space
//! behind the normal, as POV-Ray's.
//!
//! Angles are measured in the frame [`crate::warp::orthonormal_basis`] gives
//! for `normal` (as the sampler does); the uv is (angle in turns, (distance −
//! hole radius) / (radius − hole radius)). It is tessellated as an annulus
//! of rings, a fan at the centre when it has no hole.

use luz_math::{Bounds3, Ray, Vec3};

use super::{fraction, grid, lerp, push_if, segments, turns, HitSink, ShapeHit, Surface};

/// A disc's fields, borrowed from [`super::Geometry::Disc`].
#[derive(Clone, Copy)]
pub(super) struct Disc<'a> {
    /// Centre (object space).
    pub(super) center: &'a Vec3,
    /// Unit normal.
    pub(super) normal: &'a Vec3,
    /// Outer radius squared (object units²).
    pub(super) radius2: &'a f64,
    /// Hole radius squared (object units²).
    pub(super) hole2: &'a f64,
}

impl Surface for Disc<'_> {
    fn bounds(&self) -> Bounds3 {
        let Disc {
            center, radius2, ..
        } = *self;
        let r = radius2.sqrt();
        Bounds3::new(*center - Vec3::splat(r), *center + Vec3::splat(r))
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Disc {
            center,
            normal,
            radius2,
            hole2,
        } = *self;
        let dn = normal.dot(ray.direction);
        if dn != 0.0 {
            let t = normal.dot(*center - ray.origin) / dn;
            let p = ray.at(t) - *center;
            let r2 = p.length_squared();
            if r2 <= *radius2 && r2 >= *hole2 {
                push_if(hits, t, t_min, t_max, 0);
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let Disc { center, normal, .. } = *self;
        normal.dot(p - *center) < 0.0
    }

    fn normal(&self, _p: Vec3, _hit: &ShapeHit) -> Vec3 {
        *self.normal
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let Disc { radius2, hole2, .. } = *self;
        Some(PI * (radius2 - hole2))
    }

    fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        let Disc {
            center,
            normal,
            radius2,
            hole2,
        } = *self;
        // Uniform in the annulus: r² uniform between hole² and radius².
        let r = (hole2 + u[0] * (radius2 - hole2)).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u[1];
        let (a, b) = crate::warp::orthonormal_basis(*normal);
        Some((*center + (a * phi.cos() + b * phi.sin()) * r, *normal))
    }

    fn sampled_normal(&self, _p: Vec3) -> Option<Vec3> {
        Some(*self.normal)
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let Disc {
            center,
            normal,
            radius2,
            hole2,
        } = *self;
        let q = p - *center;
        let q = q - *normal * normal.dot(q);
        let (a, b) = crate::warp::orthonormal_basis(*normal);
        let (outer, hole) = (radius2.sqrt(), hole2.sqrt());
        let width = outer - hole;
        let v = if width > 0.0 {
            ((q.length() - hole) / width).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (turns(q.dot(b), q.dot(a)), v)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let Disc {
            center,
            normal,
            radius2,
            hole2,
        } = *self;
        let (outer, hole) = (radius2.sqrt(), hole2.sqrt());
        let (a, b) = crate::warp::orthonormal_basis(*normal);
        let nu = segments(TAU * outer, size, 3);
        let nv = segments(outer - hole, size, 1);
        let at = |i: usize, j: usize| {
            let (s, c) = (TAU * fraction(i % nu, nu)).sin_cos();
            *center + (a * c + b * s) * lerp(hole, outer, fraction(j, nv))
        };
        let mut out = Vec::new();
        // (angle, radius): ∂φ × ∂ρ is −normal, so flip.
        grid(nu, nv, true, at, &mut out);
        out
    }
}
