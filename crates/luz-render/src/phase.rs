//! Phase functions of POV-Ray's five scattering types, for the physically
//! based methods: POV-Ray's own factor `k(μ)` (what the classic method scales
//! scattered light by), the normalised density `p(μ) = k(μ) / (4π·k̄)` per
//! steradian (k̄ is `k`'s mean over the sphere, so `∫ p dω = 1`), and sampling
//! by `p` exactly.
//!
//! `μ` is the cosine of the scattering angle between the directions light
//! travels before and after scattering: 1 is straight on (forward), −1 back
//! where it came from.
//!
//! | type | POV-Ray's name | `k(μ)` | `k̄` |
//! |---|---|---|---|
//! | 1 | isotropic | 1 | 1 |
//! | 2 | Mie hazy | 0.576655375 (1 + 9 ((1+μ)/2)⁸) | 1.1533 |
//! | 3 | Mie murky | 0.495714547 (1 + 50 ((1+μ)/2)³²) | 1.2468 |
//! | 4 | Rayleigh | 0.799372013 (1 + μ²) | 1.0658 |
//! | 5 | Henyey-Greenstein, `eccentricity` g | (1 − g²) / (1 + g² − 2gμ)^1.5 | 1 |
//!
//! POV-Ray's constants do not make the Mie and Rayleigh factors average 1, so
//! its media scatter 15 %, 25 % and 7 % more light of those types than they
//! take out of the beam; the densities here are normalised, and
//! [`Phase::pov_factor`] keeps the classic method's brightness where it is
//! wanted.

use std::f64::consts::PI;

const HAZY: f64 = 0.576_655_375;
const MURKY: f64 = 0.495_714_547;
const RAYLEIGH: f64 = 0.799_372_013;

/// One medium's phase function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phase {
    /// POV-Ray's scattering type (1–5; others are isotropic).
    pub kind: u32,
    /// Henyey-Greenstein's `g` (type 5 only), in (−1, 1).
    pub g: f64,
}

impl Phase {
    /// The phase function of `scattering { type … eccentricity g }`.
    pub fn new(kind: u32, g: f64) -> Phase {
        let kind = if (1..=5).contains(&kind) { kind } else { 1 };
        Phase {
            kind,
            g: g.clamp(-0.999, 0.999),
        }
    }

    /// POV-Ray's factor `k(μ)`.
    pub fn pov_factor(&self, mu: f64) -> f64 {
        let mu = mu.clamp(-1.0, 1.0);
        match self.kind {
            2 => HAZY * (1.0 + 9.0 * ((1.0 + mu) * 0.5).powi(8)),
            3 => MURKY * (1.0 + 50.0 * ((1.0 + mu) * 0.5).powi(32)),
            4 => RAYLEIGH * (1.0 + mu * mu),
            5 => {
                let g = self.g;
                (1.0 - g * g) / (1.0 + g * g - 2.0 * g * mu).max(1e-12).powf(1.5)
            }
            _ => 1.0,
        }
    }

    /// `k̄`, the mean of `k` over the sphere.
    pub fn pov_mean(&self) -> f64 {
        match self.kind {
            // ∫₋₁¹ ((1+μ)/2)ⁿ dμ = 2/(n+1); the mean is half the integral.
            2 => HAZY * 2.0,
            3 => MURKY * (1.0 + 50.0 / 33.0),
            4 => RAYLEIGH * (1.0 + 1.0 / 3.0),
            _ => 1.0,
        }
    }

    /// The density per steradian of scattering by cosine `mu`.
    pub fn pdf(&self, mu: f64) -> f64 {
        self.pov_factor(mu) / (4.0 * PI * self.pov_mean())
    }

    /// The fraction of scattered light with cosine at most `mu` (the
    /// distribution of `μ`).
    fn cdf(&self, mu: f64) -> f64 {
        let mu = mu.clamp(-1.0, 1.0);
        let h = (1.0 + mu) * 0.5;
        match self.kind {
            2 => ((1.0 + mu) + 2.0 * h.powi(9)) / 4.0,
            3 => ((1.0 + mu) + 100.0 / 33.0 * h.powi(33)) / (2.0 + 100.0 / 33.0),
            4 => ((1.0 + mu) + (mu * mu * mu + 1.0) / 3.0) / (8.0 / 3.0),
            _ => h,
        }
    }

    /// A scattering cosine drawn from the phase function by `u` in [0, 1).
    pub fn sample_mu(&self, u: f64) -> f64 {
        match self.kind {
            5 if self.g.abs() > 1e-3 => {
                // The inverse of Henyey-Greenstein's distribution (pbrt-v4's form).
                let g = self.g;
                let s = (1.0 - g * g) / (1.0 + g - 2.0 * g * u);
                ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
            }
            2..=4 => {
                // The distribution is a polynomial rising from 0 to 1: bisection
                // to below 1e-12.
                let (mut lo, mut hi) = (-1.0f64, 1.0f64);
                for _ in 0..42 {
                    let mid = 0.5 * (lo + hi);
                    if self.cdf(mid) < u {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            }
            _ => 1.0 - 2.0 * u,
        }
    }

    /// A direction scattered from light travelling along unit `d`, by `u`, and
    /// its density per steradian.
    pub fn sample(&self, d: luz_math::Vec3, u: [f64; 2]) -> (luz_math::Vec3, f64) {
        let mu = self.sample_mu(u[0]);
        let sin = (1.0 - mu * mu).max(0.0).sqrt();
        let phi = 2.0 * PI * u[1];
        let (t, b) = crate::warp::orthonormal_basis(d);
        let w = d * mu + (t * phi.cos() + b * phi.sin()) * sin;
        (w.normalize(), self.pdf(mu))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::SampleRng;

    fn all() -> Vec<Phase> {
        vec![
            Phase::new(1, 0.0),
            Phase::new(2, 0.0),
            Phase::new(3, 0.0),
            Phase::new(4, 0.0),
            Phase::new(5, 0.6),
            Phase::new(5, -0.3),
            Phase::new(5, 0.0),
        ]
    }

    /// Each density integrates to 1 over the sphere, and its distribution is
    /// the integral of its density.
    #[test]
    fn every_phase_function_integrates_to_one() {
        for ph in all() {
            let n = 200_000;
            let mut sum = 0.0;
            for i in 0..n {
                let mu = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                sum += ph.pdf(mu) * 2.0 * PI * (2.0 / n as f64);
                if i % 20_000 == 0 && ph.kind != 5 {
                    let c = ph.cdf(mu);
                    assert!((c - sum).abs() < 1e-4, "{ph:?} cdf {c} against {sum}");
                }
            }
            assert!((sum - 1.0).abs() < 1e-6, "{ph:?}: {sum}");
        }
    }

    /// Pearson's chi-square of 10⁶ sampled cosines in 40 bins against each
    /// density's own integral over the bin: below the 99.9 % point of χ²(39).
    #[test]
    fn phase_sampling_follows_the_density_chi_square() {
        let bins = 40;
        let n = 1_000_000;
        for ph in all() {
            let mut rng = SampleRng::from_seed(11 + ph.kind as u64);
            let mut count = vec![0usize; bins];
            for _ in 0..n {
                let (w, pdf) = ph.sample(
                    luz_math::Vec3::new(0.0, 0.0, 1.0),
                    [rng.next_f64(), rng.next_f64()],
                );
                assert!((w.length() - 1.0).abs() < 1e-9);
                assert!((pdf - ph.pdf(w.z)).abs() <= 1e-9 * pdf.max(1.0), "{ph:?}");
                let b = (((w.z + 1.0) * 0.5 * bins as f64) as usize).min(bins - 1);
                count[b] += 1;
            }
            let mut chi = 0.0;
            for (b, &c) in count.iter().enumerate() {
                // Expected mass of the bin by the midpoint rule on 64 steps.
                let (lo, hi) = (
                    -1.0 + 2.0 * b as f64 / bins as f64,
                    -1.0 + 2.0 * (b + 1) as f64 / bins as f64,
                );
                let mut mass = 0.0;
                for k in 0..64 {
                    let mu = lo + (hi - lo) * (k as f64 + 0.5) / 64.0;
                    mass += ph.pdf(mu) * 2.0 * PI * (hi - lo) / 64.0;
                }
                let e = mass * n as f64;
                chi += (c as f64 - e).powi(2) / e;
            }
            // χ²(39) at 99.9 %: 72.1.
            assert!(chi < 72.1, "{ph:?}: chi-square {chi}");
        }
    }

    /// Henyey-Greenstein's mean cosine is `g`; the Mie types lean forward,
    /// Rayleigh's is symmetric.
    #[test]
    fn mean_cosines_are_the_known_ones() {
        let mean = |ph: Phase| {
            let n = 100_000;
            (0..n)
                .map(|i| {
                    let mu = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                    mu * ph.pdf(mu) * 2.0 * PI * 2.0 / n as f64
                })
                .sum::<f64>()
        };
        assert!((mean(Phase::new(5, 0.6)) - 0.6).abs() < 1e-4);
        assert!(mean(Phase::new(4, 0.0)).abs() < 1e-6);
        assert!(mean(Phase::new(2, 0.0)) > 0.2);
        assert!(mean(Phase::new(3, 0.0)) > mean(Phase::new(2, 0.0)));
    }
}
