//! The cone and the cylinder, POV-Ray's `cone { <base>, base_radius, <cap>,
//! cap_radius [open] }` and `cylinder { <base>, <cap>, radius [open] }` (a cone
//! with equal radii): the lateral surface between the two end circles, closed
//! by flat caps unless `open`. Object space, with a unit `axis` from the base
//! centre and the axis `length`. Faces: 0 the lateral surface, 1 the base cap,
//! 2 the top cap.
//!
//! Angles about the axis are measured in the frame
//! [`crate::warp::orthonormal_basis`] gives for `axis`. The lateral surface's
//! uv is (angle in turns, height along the axis / `length`), a cap's is
//! (angle in turns, distance from the axis / the cap's radius). It is
//! tessellated by rings along the axis and, unless open, by rings on the caps
//! that share the rims' points. The radii are taken as their absolute values
//! for the area, the sampler and the tessellation, as POV-Ray's cones have
//! radii ≥ 0.
//!
//! The sampler picks the lateral surface or a cap by area. On the lateral
//! surface of a frustum the density along the axis grows with the radius
//! `r(t) = r₁ + (r₂ − r₁) t`, so its distribution is `(r(t)² − r₁²) / (r₂² −
//! r₁²)`: a uniform `s` gives `r = √(r₁² + s (r₂² − r₁²))` and `t = s (r₁ +
//! r₂) / (r + r₁)` (the same `t` without the cancellation, and `t = s` for a
//! cylinder). A cap's radius is `r √s`.

use luz_math::{solve_quadratic, Bounds3, Ray, Vec3};

use super::{fraction, grid, lerp, push_if, segments, turns, HitSink, ShapeHit, Surface};

/// A cone's fields, borrowed from [`super::Geometry::Cone`].
#[derive(Clone, Copy)]
pub(super) struct Cone<'a> {
    /// Base centre (object space).
    pub(super) base: &'a Vec3,
    /// Unit axis, base to cap.
    pub(super) axis: &'a Vec3,
    /// Axis length (object units).
    pub(super) length: &'a f64,
    /// Radius at the base (object units).
    pub(super) base_radius: &'a f64,
    /// Radius at the cap (object units).
    pub(super) cap_radius: &'a f64,
    /// No caps.
    pub(super) open: &'a bool,
}

impl Surface for Cone<'_> {
    fn bounds(&self) -> Bounds3 {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            ..
        } = *self;
        let cap = *base + *axis * *length;
        let ext = |r: f64| {
            // Extent of a disc of radius r with normal `axis`.
            Vec3::new(
                r * (1.0 - axis.x * axis.x).max(0.0).sqrt(),
                r * (1.0 - axis.y * axis.y).max(0.0).sqrt(),
                r * (1.0 - axis.z * axis.z).max(0.0).sqrt(),
            )
        };
        let (eb, ec) = (ext(base_radius.abs()), ext(cap_radius.abs()));
        Bounds3::new(*base - eb, *base + eb).union(&Bounds3::new(cap - ec, cap + ec))
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            open,
        } = *self;
        let o = ray.origin - *base;
        let d = ray.direction;
        let k = (cap_radius - base_radius) / length;
        let oh = o.dot(*axis);
        let dh = d.dot(*axis);
        let op = o - *axis * oh;
        let dp = d - *axis * dh;
        let r0 = base_radius + k * oh;
        let a = dp.length_squared() - k * k * dh * dh;
        let b = 2.0 * (op.dot(dp) - k * r0 * dh);
        let c = op.length_squared() - r0 * r0;
        if let Some((t0, t1)) = solve_quadratic(a, b, c) {
            for t in [t0, t1] {
                let h = oh + t * dh;
                if h >= 0.0 && h <= *length && base_radius + k * h >= 0.0 {
                    push_if(hits, t, t_min, t_max, 0);
                }
            }
        }
        if !open && dh != 0.0 {
            for (face, h, r) in [(1u32, 0.0, *base_radius), (2u32, *length, *cap_radius)] {
                let t = (h - oh) / dh;
                let p = op + dp * t;
                if p.length_squared() <= r * r {
                    push_if(hits, t, t_min, t_max, face);
                }
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            ..
        } = *self;
        let o = p - *base;
        let h = o.dot(*axis);
        if h <= 0.0 || h >= *length {
            return false;
        }
        let r = base_radius + (cap_radius - base_radius) * h / length;
        (o - *axis * h).length_squared() < r * r
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            ..
        } = *self;
        match hit.index {
            1 => -*axis,
            2 => *axis,
            _ => {
                let o = p - *base;
                let h = o.dot(*axis);
                let k = (cap_radius - base_radius) / length;
                let radial = o - *axis * h;
                let r = base_radius + k * h;
                radial - *axis * (r * k)
            }
        }
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::PI;
        let Cone {
            length,
            base_radius,
            cap_radius,
            open,
            ..
        } = *self;
        let (r1, r2) = (base_radius.abs(), cap_radius.abs());
        let slant = (length * length + (r1 - r2) * (r1 - r2)).sqrt();
        let caps = if *open { 0.0 } else { PI * (r1 * r1 + r2 * r2) };
        Some(PI * (r1 + r2) * slant + caps)
    }

    fn sample_curved(&self, u: [f64; 2]) -> Option<(Vec3, Vec3)> {
        use std::f64::consts::{PI, TAU};
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            open,
        } = *self;
        let (r1, r2) = (base_radius.abs(), cap_radius.abs());
        let slant = (length * length + (r1 - r2) * (r1 - r2)).sqrt();
        let lateral = PI * (r1 + r2) * slant;
        let (bottom, top) = if *open {
            (0.0, 0.0)
        } else {
            (PI * r1 * r1, PI * r2 * r2)
        };
        let total = lateral + bottom + top;
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        let (a, b) = crate::warp::orthonormal_basis(*axis);
        let (s, c) = (TAU * u[1]).sin_cos();
        let dir = a * c + b * s;
        let x = u[0] * total;
        if x < lateral {
            let s = (x / lateral).min(1.0);
            let r = (r1 * r1 + s * (r2 * r2 - r1 * r1)).max(0.0).sqrt();
            let t = if r + r1 > 0.0 {
                s * (r1 + r2) / (r + r1)
            } else {
                s
            };
            let k = (r2 - r1) / length;
            let n = (dir - *axis * k).normalize();
            Some((*base + *axis * (length * t) + dir * r, n))
        } else if x < lateral + bottom || top <= 0.0 {
            let s = ((x - lateral) / bottom).clamp(0.0, 1.0);
            Some((*base + dir * (r1 * s.sqrt()), -*axis))
        } else {
            let s = ((x - lateral - bottom) / top).clamp(0.0, 1.0);
            Some((*base + *axis * *length + dir * (r2 * s.sqrt()), *axis))
        }
    }

    fn sampled_normal(&self, p: Vec3) -> Option<Vec3> {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            open,
        } = *self;
        let (r1, r2) = (base_radius.abs(), cap_radius.abs());
        let o = p - *base;
        let h = o.dot(*axis);
        let rho = (o - *axis * h).length();
        let k = (r2 - r1) / length;
        // The nearest of the lateral surface and the caps.
        let lateral = (rho - (r1 + k * h)).abs() / (1.0 + k * k).sqrt();
        let mut face = (lateral, 0u32);
        if !open {
            for (d, f) in [(h.abs(), 1u32), ((h - length).abs(), 2u32)] {
                if d < face.0 {
                    face = (d, f);
                }
            }
        }
        let hit = ShapeHit {
            t: 0.0,
            index: face.1,
            uv: (0.0, 0.0),
        };
        let n = self.normal(p, &hit);
        (n.length_squared() > 0.0).then(|| n.normalize())
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            ..
        } = *self;
        let o = p - *base;
        let h = o.dot(*axis);
        let radial = o - *axis * h;
        let (a, b) = crate::warp::orthonormal_basis(*axis);
        let u = turns(radial.dot(b), radial.dot(a));
        let ratio = |x: f64, r: f64| {
            if r > 0.0 {
                (x / r).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        match hit.index {
            1 => (u, ratio(radial.length(), base_radius.abs())),
            2 => (u, ratio(radial.length(), cap_radius.abs())),
            _ => (u, ratio(h, *length)),
        }
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            open,
        } = *self;
        let (r1, r2) = (base_radius.abs(), cap_radius.abs());
        let slant = (length * length + (r1 - r2) * (r1 - r2)).sqrt();
        let (a, b) = crate::warp::orthonormal_basis(*axis);
        let nu = segments(TAU * r1.max(r2), size, 3);
        // The same expression for every point, so that rims are shared.
        let point = |i: usize, h: f64, rho: f64| {
            let (s, c) = (TAU * fraction(i % nu, nu)).sin_cos();
            *base + *axis * h + (a * c + b * s) * rho
        };
        let mut out = Vec::new();
        let nv = segments(slant, size, 1);
        // (angle, height): ∂φ × ∂h points away from the axis.
        grid(
            nu,
            nv,
            false,
            |i, j| {
                let t = fraction(j, nv);
                point(i, lerp(0.0, *length, t), lerp(r1, r2, t))
            },
            &mut out,
        );
        if !open {
            for (h, r, flip) in [(0.0, r1, false), (*length, r2, true)] {
                let nr = segments(r, size, 1);
                // (angle, radius): ∂φ × ∂ρ is −axis, out of the base cap.
                grid(
                    nu,
                    nr,
                    flip,
                    |i, k| point(i, h, r * fraction(k, nr)),
                    &mut out,
                );
            }
        }
        out
    }
}
