//! Warps from the unit square to the domains Monte Carlo integration samples
//! (sphere, hemisphere, disc, triangle), each with the density it produces, and
//! the orthonormal frame they are expressed in. Densities say their measure:
//! solid angle (sr⁻¹) or area (m⁻²). Shirley & Chiu's concentric disc map,
//! Malley's method for the cosine hemisphere (Pharr, Jakob & Humphreys, *PBR*
//! 4th ed., §A.5).

use std::f64::consts::{FRAC_1_PI, PI};

use luz_math::Vec3;

/// A uniformly distributed unit vector; density `1 / 4π` per steradian.
pub fn uniform_sphere(u: [f64; 2]) -> Vec3 {
    let z = 1.0 - 2.0 * u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u[1];
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Density of [`uniform_sphere`] per steradian.
pub const UNIFORM_SPHERE_PDF: f64 = 1.0 / (4.0 * PI);

/// A point on the unit disc, uniform by area (concentric map: strata stay
/// compact). Density `1 / π` per unit area.
pub fn concentric_disc(u: [f64; 2]) -> (f64, f64) {
    let (a, b) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    // θ = π/4·(b/a), or π/2 − π/4·(a/b): both from sine and cosine of an angle
    // within ±π/4, where short series are exact to 1e-13.
    if a.abs() > b.abs() {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (b / a));
        (a * c, a * s)
    } else {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (a / b));
        (b * s, b * c)
    }
}

/// `(sin t, cos t)` for `|t| ≤ π/4` by their Taylor series to t¹³ and t¹⁴
/// (truncation below 1e-13 there), without a call into the maths library.
#[inline]
pub fn sin_cos_quarter(t: f64) -> (f64, f64) {
    let t2 = t * t;
    let s = t
        * (1.0
            + t2 * (-1.0 / 6.0
                + t2 * (1.0 / 120.0
                    + t2 * (-1.0 / 5040.0
                        + t2 * (1.0 / 362_880.0
                            + t2 * (-1.0 / 39_916_800.0 + t2 * (1.0 / 6_227_020_800.0)))))));
    let c = 1.0
        + t2 * (-0.5
            + t2 * (1.0 / 24.0
                + t2 * (-1.0 / 720.0
                    + t2 * (1.0 / 40320.0
                        + t2 * (-1.0 / 3_628_800.0
                            + t2 * (1.0 / 479_001_600.0 + t2 * (-1.0 / 87_178_291_200.0)))))));
    (s, c)
}

/// A direction in the local hemisphere z > 0 with density `cos θ / π` per
/// steradian (Malley's method).
pub fn cosine_hemisphere(u: [f64; 2]) -> Vec3 {
    let (x, y) = concentric_disc(u);
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    Vec3::new(x, y, z)
}

/// Density of [`cosine_hemisphere`] per steradian for a local direction `w`.
pub fn cosine_hemisphere_pdf(w: Vec3) -> f64 {
    w.z.max(0.0) * FRAC_1_PI
}

/// Barycentric coordinates `(b1, b2)` uniform over a triangle (Heitz's
/// low-distortion map would keep strata; the square-root map is enough here).
pub fn uniform_triangle(u: [f64; 2]) -> (f64, f64) {
    let s = u[0].sqrt();
    (1.0 - s, u[1] * s)
}

/// Two unit vectors that make a right-handed orthonormal frame `(a, b, n)` with
/// the unit vector `n` (Duff et al. 2017, "Building an orthonormal basis,
/// revisited").
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// A local shading frame: `n` is the local z axis.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Local x axis (world space).
    pub s: Vec3,
    /// Local y axis (world space).
    pub t: Vec3,
    /// Local z axis: the shading normal (world space).
    pub n: Vec3,
}

impl Frame {
    /// The frame around the unit normal `n`.
    pub fn new(n: Vec3) -> Frame {
        let (s, t) = orthonormal_basis(n);
        Frame { s, t, n }
    }
    /// A world-space vector in local coordinates.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.s), v.dot(self.t), v.dot(self.n))
    }
    /// A local vector in world space.
    #[inline]
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// Veach's power heuristic (β = 2) for a sample from a strategy of density `a`
/// against one of density `b` (one sample each).
pub fn power_heuristic(a: f64, b: f64) -> f64 {
    if a.is_infinite() {
        return 1.0;
    }
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 {
        0.0
    } else {
        a2 / (a2 + b2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::chi_square;
    use crate::sampling::SampleRng;

    /// Bins over (cos θ, φ) of the sphere, each of equal solid angle.
    fn sphere_bins(w: Vec3, nz: usize, nphi: usize) -> usize {
        let zi = (((w.z + 1.0) / 2.0 * nz as f64) as usize).min(nz - 1);
        let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
        let pi = ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1);
        zi * nphi + pi
    }

    #[test]
    fn the_quarter_turn_series_are_sine_and_cosine() {
        for i in 0..=10_000 {
            let t = (i as f64 / 10_000.0 * 2.0 - 1.0) * PI / 4.0;
            let (s, c) = sin_cos_quarter(t);
            assert!(
                (s - t.sin()).abs() < 1e-12 && (c - t.cos()).abs() < 1e-12,
                "t {t}"
            );
        }
        // The disc map is Shirley and Chiu's, to rounding.
        let mut r = SampleRng::from_seed(3);
        for _ in 0..10_000 {
            let u = [r.next_f64(), r.next_f64()];
            let (a, b) = (2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
            let (rr, th) = if a.abs() > b.abs() {
                (a, PI / 4.0 * (b / a))
            } else {
                (b, PI / 2.0 - PI / 4.0 * (a / b))
            };
            let (x, y) = concentric_disc(u);
            assert!((x - rr * th.cos()).abs() < 1e-12 && (y - rr * th.sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn uniform_sphere_is_uniform_by_chi_square() {
        let mut rng = SampleRng::from_seed(11);
        let mut bins = vec![0u64; 16 * 32];
        for _ in 0..400_000 {
            let w = uniform_sphere([rng.next_f64(), rng.next_f64()]);
            assert!((w.length() - 1.0).abs() < 1e-12);
            bins[sphere_bins(w, 16, 32)] += 1;
        }
        let s = chi_square::statistic(&bins);
        assert!(s < chi_square::critical(bins.len() - 1), "chi2 {s}");
    }

    #[test]
    fn cosine_hemisphere_matches_its_density_by_chi_square() {
        // Expected counts per bin from the density integrated over the bin
        // (cos θ bins: ∫ cos θ / π dω over a band = (z1² − z0²) / 2 per full turn).
        let mut rng = SampleRng::from_seed(12);
        let (nz, nphi) = (16, 16);
        let n = 400_000;
        let mut counts = vec![0u64; nz * nphi];
        for _ in 0..n {
            let w = cosine_hemisphere([rng.next_f64(), rng.next_f64()]);
            assert!(w.z >= 0.0 && (w.length() - 1.0).abs() < 1e-9);
            let zi = ((w.z * nz as f64) as usize).min(nz - 1);
            let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
            let pi = ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1);
            counts[zi * nphi + pi] += 1;
        }
        let expected: Vec<f64> = (0..nz * nphi)
            .map(|i| {
                let zi = i / nphi;
                let (z0, z1) = (zi as f64 / nz as f64, (zi + 1) as f64 / nz as f64);
                n as f64 * (z1 * z1 - z0 * z0) / nphi as f64
            })
            .collect();
        let s = chi_square::statistic_against(&counts, &expected);
        assert!(s < chi_square::critical(counts.len() - 1), "chi2 {s}");
        // Negative control: uniform hemisphere directions fail the same test.
        let mut wrong = vec![0u64; nz * nphi];
        for _ in 0..n {
            let mut w = uniform_sphere([rng.next_f64(), rng.next_f64()]);
            w.z = w.z.abs();
            let zi = ((w.z * nz as f64) as usize).min(nz - 1);
            let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
            let pi = ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1);
            wrong[zi * nphi + pi] += 1;
        }
        let s = chi_square::statistic_against(&wrong, &expected);
        assert!(
            s > chi_square::critical(counts.len() - 1),
            "control chi2 {s}"
        );
    }

    #[test]
    fn frames_are_orthonormal() {
        let mut rng = SampleRng::from_seed(13);
        for _ in 0..1000 {
            let n = uniform_sphere([rng.next_f64(), rng.next_f64()]);
            let f = Frame::new(n);
            assert!(f.s.dot(f.t).abs() < 1e-12 && f.s.dot(n).abs() < 1e-12);
            assert!((f.s.cross(f.t) - n).length() < 1e-9, "right-handed");
            let v = Vec3::new(0.3, -0.2, 0.9);
            assert!((f.to_local(f.to_world(v)) - v).length() < 1e-12);
        }
    }

    #[test]
    fn power_heuristic_weights_sum_to_one() {
        for (a, b) in [(1.0, 2.0), (0.5, 0.0), (3.0, 3.0)] {
            assert!((power_heuristic(a, b) + power_heuristic(b, a) - 1.0).abs() < 1e-12);
        }
        assert_eq!(power_heuristic(f64::INFINITY, 1.0), 1.0);
    }
}
