//! POV-Ray's `sor`, the surface of revolution: points `(r_k, y_k)` and,
//! between each inner pair, a squared radius `f(y) = r(y)²` that is a cubic in
//! the height. Segment `i` runs from point `i + 1` to point `i + 2`: `f` takes
//! their squared radii there, and its slopes are those of `r²` along the
//! chords from point `i` to `i + 2` and from `i + 1` to `i + 3` (POV-Ray's
//! rule, so the first and last points only steer the ends). Unless `open`,
//! discs close the bottom and the top.
//!
//! A ray `o + t d` meets segment `i` where `f(o_y + t d_y) = |o_xz + t d_xz|²`,
//! a cubic in `t`, solved in the span of the segment's heights by Sturm
//! sequences (whatever `sturm` says: POV-Ray's closed-form cubic finds the
//! same roots less surely). Inside is POV-Ray's: between the lowest and
//! highest height, no farther from the axis than `√f` of the first segment
//! that holds the height (whether or not the discs are there).
//!
//! The normal of the curved part is the gradient of `x² + z² - f(y)`; the
//! discs face down and up. The uv is POV-Ray's: `u` the angle about y from +x
//! towards +z in turns; on the curve `v` goes from 0 at the bottom to 1 at the
//! top, each segment an equal share; on the bottom disc `v = ρ / r - 1`, on
//! the top disc `2 - ρ / r` (so below 0 and above 1, as POV-Ray gives them).
//! The area integrates `2π √(f + f'²/4)` over the height by Gauss-Legendre
//! rules; the tessellation follows the angle and the height.

use luz_math::{poly::roots_in, Bounds3, Ray, Vec3};
use luz_scene::{SorData, SorSegment};

use super::{
    box_shape::slab_span, fraction, grid, lerp, segments, turns, HitSink, ShapeHit, Surface,
};

/// The hit index of the bottom disc; the top disc is 1, segment `i` is `2 + i`.
const BASE: u32 = 0;
/// The hit index of the top disc.
const CAP: u32 = 1;

/// `√(f + f'²/4)`: the radius times the arc length per unit height.
fn band(s: &SorSegment, y: f64) -> f64 {
    let (f, d) = (s.f(y).max(0.0), s.slope(y));
    (f + 0.25 * d * d).sqrt()
}

/// A surface of revolution prepared for intersection.
#[derive(Debug)]
pub struct SorGeometry {
    segments: Vec<SorSegment>,
    /// Squared radius of the bottom disc at the lowest height (0: none).
    base2: f64,
    /// Squared radius of the top disc at the highest height (0: none).
    cap2: f64,
    open: bool,
    bounds: Bounds3,
}

/// Gauss-Legendre nodes on [-1, 1] (the positive half) and weights, 8 points.
const GAUSS8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

impl SorGeometry {
    /// The surface of `data`: `None` where [`SorData::segments`] is.
    pub fn new(data: &SorData) -> Option<SorGeometry> {
        let segments = data.segments()?;
        let first = segments[0];
        let last = segments[segments.len() - 1];
        let rmax = segments.iter().map(|s| s.rmax).fold(0.0, f64::max);
        Some(SorGeometry {
            base2: first.f(first.y0).max(0.0),
            cap2: last.f(last.y1).max(0.0),
            open: data.open,
            bounds: Bounds3::new(
                Vec3::new(-rmax, first.y0, -rmax),
                Vec3::new(rmax, last.y1, rmax),
            ),
            segments,
        })
    }

    /// The segment that holds the height `y`: the first whose span has it.
    fn segment_at(&self, y: f64) -> Option<(usize, &SorSegment)> {
        self.segments
            .iter()
            .enumerate()
            .find(|(_, s)| y >= s.y0 && y <= s.y1)
    }

    /// The profile's radius at the height `y` of segment `s`.
    fn radius_at(s: &SorSegment, y: f64) -> f64 {
        s.f(y).max(0.0).sqrt()
    }
}

impl Surface for SorGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let len = ray.direction.length();
        if len == 0.0 {
            return;
        }
        let b = self.bounds;
        let margin = Vec3::splat(1e-9 * (1.0 + b.diagonal().length()));
        let Some((ta, tb, _, _)) = slab_span(ray, b.min - margin, b.max + margin) else {
            return;
        };
        let (ta, tb) = (ta.max(t_min), tb.min(t_max));
        if ta >= tb {
            return;
        }
        // The ray from where it enters the bounds, by unit length.
        let d = ray.direction / len;
        let o = ray.at(ta);
        let span = (tb - ta) * len;
        let at = |s: f64| ta + s / len;
        let mut push = |s: f64, index: u32| {
            let t = at(s);
            if t > t_min && t < t_max {
                hits.push(ShapeHit {
                    t,
                    index,
                    uv: (0.0, 0.0),
                });
            }
        };
        // The discs.
        if !self.open && d.y.abs() > 1e-12 {
            for (index, y, r2) in [(BASE, b.min.y, self.base2), (CAP, b.max.y, self.cap2)] {
                if r2 <= 0.0 {
                    continue;
                }
                let s = (y - o.y) / d.y;
                let (x, z) = (o.x + s * d.x, o.z + s * d.z);
                if x * x + z * z <= r2 {
                    push(s, index);
                }
            }
        }
        // |o_xz + s d_xz|² = a s² + b s + c.
        let qa = d.x * d.x + d.z * d.z;
        let qb = 2.0 * (o.x * d.x + o.z * d.z);
        let qc = o.x * o.x + o.z * o.z;
        let last = self.segments.len() - 1;
        for (i, seg) in self.segments.iter().enumerate() {
            // Where the ray is within the segment's heights.
            let (mut s0, mut s1) = (0.0, span);
            if d.y.abs() > 1e-12 {
                let (a, c) = ((seg.y0 - o.y) / d.y, (seg.y1 - o.y) / d.y);
                let eps = 1e-9 * (1.0 + span);
                s0 = f64::max(s0, a.min(c) - eps);
                s1 = f64::min(s1, a.max(c) + eps);
            } else if o.y < seg.y0 || o.y > seg.y1 {
                continue;
            }
            if s0 >= s1 {
                continue;
            }
            // A ray that stays farther from the axis than the segment reaches.
            let closest = if qa > 0.0 {
                (qc - 0.25 * qb * qb / qa).max(0.0)
            } else {
                qc
            };
            if closest > seg.rmax * seg.rmax * (1.0 + 1e-9) + 1e-18 {
                continue;
            }
            // f(y(s)) by its Taylor series at the height where s = 0.
            let (e, dy) = (o.y, d.y);
            let u = e - seg.y0;
            let c = seg.c;
            let f0 = ((c[3] * u + c[2]) * u + c[1]) * u + c[0];
            let f1 = (3.0 * c[3] * u + 2.0 * c[2]) * u + c[1];
            let f2 = 3.0 * c[3] * u + c[2];
            let poly = [
                c[3] * dy * dy * dy,
                f2 * dy * dy - qa,
                f1 * dy - qb,
                f0 - qc,
            ];
            for &s in roots_in(&poly, s0, s1).iter() {
                let y = o.y + s * d.y;
                // Half-open spans, so a joint is met once.
                let within = y >= seg.y0 && (y < seg.y1 || (i == last && y <= seg.y1));
                if within {
                    push(s, 2 + i as u32);
                }
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let b = &self.bounds;
        if p.y < b.min.y || p.y > b.max.y {
            return false;
        }
        let r2 = p.x * p.x + p.z * p.z;
        if r2 > b.max.x * b.max.x {
            return false;
        }
        self.segment_at(p.y).is_some_and(|(_, s)| r2 <= s.f(p.y))
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match hit.index {
            BASE => -Vec3::Y,
            CAP => Vec3::Y,
            i => {
                let Some(s) = self.segments.get(i as usize - 2) else {
                    return Vec3::Y;
                };
                let y = p.y.clamp(s.y0, s.y1);
                Vec3::new(p.x, -0.5 * s.slope(y), p.z)
            }
        }
    }

    fn area(&self) -> Option<f64> {
        use std::f64::consts::{PI, TAU};
        let mut total = 0.0;
        for s in &self.segments {
            // Eight pieces of eight points each.
            let pieces = 8;
            let h = (s.y1 - s.y0) / pieces as f64;
            for k in 0..pieces {
                let mid = s.y0 + (k as f64 + 0.5) * h;
                for &(x, w) in &GAUSS8 {
                    let dx = 0.5 * h * x;
                    total += 0.5 * h * w * (band(s, mid - dx) + band(s, mid + dx));
                }
            }
        }
        total *= TAU;
        if !self.open {
            total += PI * (self.base2 + self.cap2);
        }
        Some(total)
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let u = turns(p.z, p.x);
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        let v = match hit.index {
            BASE => rho / self.base2.sqrt() - 1.0,
            CAP => 2.0 - rho / self.cap2.sqrt(),
            i => {
                let i = i as usize - 2;
                let Some(s) = self.segments.get(i) else {
                    return (u, 0.0);
                };
                let within = ((p.y - s.y0) / (s.y1 - s.y0)).clamp(0.0, 1.0);
                (i as f64 + within) / self.segments.len() as f64
            }
        };
        (u, v)
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        use std::f64::consts::TAU;
        let rmax = self.bounds.max.x;
        let nu = segments(TAU * rmax, size, 3);
        let around = |i: usize, rho: f64, y: f64| {
            let (st, ct) = (TAU * fraction(i % nu, nu)).sin_cos();
            Vec3::new(rho * ct, y, rho * st)
        };
        let mut out = Vec::new();
        for (k, s) in self.segments.iter().enumerate() {
            // The joint's radius from the next segment (its own squared radius
            // exactly), so that the rows meet.
            let end = self
                .segments
                .get(k + 1)
                .map_or(Self::radius_at(s, s.y1), |n| n.c[0].max(0.0).sqrt());
            // The profile's length, from a few chords.
            let mut length = 0.0;
            let mut prev = (Self::radius_at(s, s.y0), s.y0);
            for k in 1..=16 {
                let y = lerp(s.y0, s.y1, fraction(k, 16));
                let next = (Self::radius_at(s, y), y);
                length += (next.0 - prev.0).hypot(next.1 - prev.1);
                prev = next;
            }
            let nv = segments(length, size, 1);
            let at = |i: usize, j: usize| {
                let y = lerp(s.y0, s.y1, fraction(j, nv));
                let rho = if j == nv { end } else { Self::radius_at(s, y) };
                around(i, rho, y)
            };
            // ∂θ × ∂y points towards the axis: flip.
            grid(nu, nv, true, at, &mut out);
        }
        if !self.open {
            let b = &self.bounds;
            for (y, r2, up) in [(b.min.y, self.base2, false), (b.max.y, self.cap2, true)] {
                let r = r2.sqrt();
                if r == 0.0 {
                    continue;
                }
                let nv = segments(r, size, 1);
                let at = |i: usize, j: usize| around(i, r * fraction(j, nv), y);
                // ∂θ × ∂ρ points up.
                grid(nu, nv, !up, at, &mut out);
            }
        }
        out
    }
}
