//! The torus, POV-Ray's `torus { major, minor }`: the points at distance
//! `minor` from the circle of radius `major` about the y axis in the xz plane
//! (object space). Intersections solve the quartic.
//!
//! Its uv is its two angles in turns: `u` about the y axis from +x towards +z,
//! `v` about the tube from the outer equator towards +y. It is tessellated
//! by both angles. Area and sampling assume a ring torus (`major > minor`).
//!
//! The sampler inverts the area element `r (R + r cos φ) dθ dφ` exactly: `θ`
//! is uniform, and `φ` solves `φ + (r / R) sin φ = 2π s` (monotone for a ring
//! torus), by Newton's method kept inside a bracket.

use luz_math::{solve_quartic, Bounds3, Ray, Vec3};

use super::{fraction, grid, push_if, segments, turns, HitSink, ShapeHit, Surface};

/// A torus's fields, borrowed from [`super::Geometry::Torus`].
#[derive(Clone, Copy)]
pub(super) struct Torus<'a> {
    /// Major radius: of the centre circle (object units).
    pub(super) major: &'a f64,
    /// Minor radius: of the tube (object units).
    pub(super) minor: &'a f64,
}

impl Surface for Torus<'_> {
    fn bounds(&self) -> Bounds3 {
        let Torus { major, minor } = *self;
        let r = major + minor;
        Bounds3::new(Vec3::new(-r, -minor, -r), Vec3::new(r, *minor, r))
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Torus { major, minor } = *self;
        torus_hits(*major, *minor, ray, t_min, t_max, hits)
    }

    fn inside(&self, p: Vec3) -> bool {
        let Torus { major, minor } = *self;
        let q = (p.x * p.x + p.z * p.z).sqrt() - major;
        q * q + p.y * p.y < minor * minor
    }

    fn normal(&self, p: Vec3, _hit: &ShapeHit) -> Vec3 {
        let Torus { major, .. } = *self;
        let rxz = (p.x * p.x + p.z * p.z).sqrt();
        if rxz == 0.0 {
            return Vec3::Y;
        }
        let c = Vec3::new(p.x / rxz * major, 0.0, p.z / rxz * major);
        p - c
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let Torus { major, minor } = *self;
        Some(4.0 * PI * PI * major * minor)
    }

    fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        use std::f64::consts::TAU;
        let Torus { major, minor } = *self;
        if !(*minor > 0.0 && major > minor && major.is_finite()) {
            return None;
        }
        let phi = tube_angle(minor / major, TAU * u[0]);
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = (TAU * u[1]).sin_cos();
        let n = Vec3::new(cp * ct, sp, cp * st);
        let ring = major + minor * cp;
        Some((Vec3::new(ring * ct, minor * sp, ring * st), n))
    }

    fn sampled_normal(&self, p: Vec3) -> Option<Vec3> {
        let n = self.normal(p, &ShapeHit::default());
        (n.length_squared() > 0.0).then(|| n.normalize())
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let rxz = (p.x * p.x + p.z * p.z).sqrt();
        (turns(p.z, p.x), turns(p.y, rxz - self.major))
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let Torus { major, minor } = *self;
        let nu = segments(TAU * (major + minor), size, 3);
        let nv = segments(TAU * minor, size, 3);
        let at = |i: usize, j: usize| {
            let (st, ct) = (TAU * fraction(i % nu, nu)).sin_cos();
            let (sp, cp) = (TAU * fraction(j % nv, nv)).sin_cos();
            let ring = major + minor * cp;
            Vec3::new(ring * ct, minor * sp, ring * st)
        };
        let mut out = Vec::with_capacity(2 * nu * nv);
        // ∂θ × ∂φ points into the tube: flip.
        grid(nu, nv, true, at, &mut out);
        out
    }
}

/// The `φ` in [0, 2π] with `φ + k sin φ = target` (`0 ≤ k < 1`, `target` in
/// [0, 2π]): Newton's steps, bisection where one would leave the bracket.
fn tube_angle(k: f64, target: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, std::f64::consts::TAU);
    let mut phi = target;
    for _ in 0..100 {
        let (s, c) = phi.sin_cos();
        let f = phi + k * s - target;
        if f == 0.0 {
            return phi;
        }
        if f > 0.0 {
            hi = phi;
        } else {
            lo = phi;
        }
        let d = 1.0 + k * c;
        let mut next = phi - f / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - phi).abs() <= 1e-15 * (1.0 + phi) {
            return next;
        }
        phi = next;
    }
    phi
}

fn torus_hits(major: f64, minor: f64, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
    // Normalise the direction and start near the torus for accuracy.
    let len = ray.direction.length();
    if len == 0.0 {
        return;
    }
    let d = ray.direction / len;
    let bound = major + minor;
    // Distance along d to the bounding sphere.
    let b = ray.origin.dot(d);
    let c = ray.origin.length_squared() - bound * bound;
    let disc = b * b - c;
    if disc < 0.0 {
        return;
    }
    let shift = (-b - disc.sqrt()).max(0.0);
    let o = ray.origin + d * shift;
    let (r2, a2) = (major * major, minor * minor);
    let od = o.dot(d);
    let oo = o.length_squared();
    let k = oo - a2 - r2;
    // (t^2 + 2 od t + oo - a2 - r2)^2 = -4 r2 (... ) form:
    let c3 = 4.0 * od;
    let c2 = 2.0 * k + 4.0 * od * od + 4.0 * r2 * d.y * d.y;
    let c1 = 4.0 * k * od + 8.0 * r2 * o.y * d.y;
    let c0 = k * k - 4.0 * r2 * (a2 - o.y * o.y);
    let mut roots = [0.0; 4];
    let n = solve_quartic(c3, c2, c1, c0, &mut roots);
    for &s in roots.iter().take(n) {
        let t = (s + shift) / len;
        // Reject spurious roots.
        let p = ray.at(t);
        let q = (p.x * p.x + p.z * p.z).sqrt() - major;
        if (q * q + p.y * p.y - a2).abs() <= 1e-4 * (a2 + 1.0) {
            push_if(hits, t, t_min, t_max, 0);
        }
    }
}

impl Torus<'_> {
    /// POV-Ray's uv of a torus for `uv_mapping`: u the angle about y from
    /// −x, turning clockwise seen from +y; v the angle about the tube from its
    /// inside.
    pub fn pov_uv(&self, p: Vec3) -> (f64, f64) {
        use std::f64::consts::{PI, TAU};
        let u = 1.0 - (p.z.atan2(p.x) + PI) / TAU;
        let len = (p.x * p.x + p.z * p.z).sqrt();
        let v = (p.y.atan2(len - *self.major) + PI) / TAU;
        (u, v)
    }
}
