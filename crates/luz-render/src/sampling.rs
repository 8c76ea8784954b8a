//! Random numbers for the stochastic parts of luz, deterministic per camera
//! sample: a ray's generator is seeded from its film position (and sample index),
//! so that the same pixel gets the same numbers on any thread count and in any
//! tile order. The generator is counter-based (SplitMix64 over `seed + n`), so it
//! has no state beyond the seed and how many numbers were drawn.

/// SplitMix64's finaliser: a bijective 64-bit mix.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed for a film position (pixels, to 1/4096) and a stream number.
#[inline]
pub fn film_seed(fx: f64, fy: f64, stream: u32) -> u64 {
    let xi = (fx * 4096.0).round() as i64 as u64;
    let yi = (fy * 4096.0).round() as i64 as u64;
    mix64(xi ^ mix64(yi ^ mix64(u64::from(stream) ^ 0x5EED)))
}

/// A stream of uniform numbers in [0, 1) for one camera sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SampleRng {
    seed: u64,
    drawn: u64,
}

impl SampleRng {
    /// The stream for a film position (pixels) and a sample index.
    pub fn for_film(fx: f64, fy: f64, sample: u32) -> SampleRng {
        SampleRng {
            seed: film_seed(fx, fy, sample),
            drawn: 0,
        }
    }

    /// A stream from an explicit seed (tests, other consumers).
    pub fn from_seed(seed: u64) -> SampleRng {
        SampleRng {
            seed: mix64(seed),
            drawn: 0,
        }
    }

    /// The next number, uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        self.drawn += 1;
        let z = mix64(
            self.seed
                .wrapping_add(self.drawn.wrapping_mul(0xD1B5_4A32_D192_ED03)),
        );
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A reconstruction filter over a pixel's neighbourhood (separable).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PixelFilter {
    /// 1 over the pixel (radius 0.5).
    #[default]
    Box,
    /// `1 - |x|` (radius 1).
    Tent,
    /// `exp(-x²/(2σ²)) - exp(-r²/(2σ²))` with σ = 0.5, radius 1.5.
    Gaussian,
    /// Mitchell–Netravali with B = C = 1/3 (radius 2; small negative lobes).
    Mitchell,
}

impl PixelFilter {
    /// By name (`box`, `tent`, `gaussian`, `mitchell`).
    pub fn from_name(name: &str) -> Option<PixelFilter> {
        Some(match name {
            "box" => PixelFilter::Box,
            "tent" | "triangle" => PixelFilter::Tent,
            "gaussian" => PixelFilter::Gaussian,
            "mitchell" => PixelFilter::Mitchell,
            _ => return None,
        })
    }

    /// Half-width of the support, in pixels.
    pub fn radius(self) -> f64 {
        match self {
            PixelFilter::Box => 0.5,
            PixelFilter::Tent => 1.0,
            PixelFilter::Gaussian => 2.0,
            PixelFilter::Mitchell => 2.0,
        }
    }

    /// The 1D filter at offset `x` (pixels) from the pixel centre.
    pub fn eval(self, x: f64) -> f64 {
        let a = x.abs();
        match self {
            PixelFilter::Box => f64::from(u8::from(a <= 0.5)),
            PixelFilter::Tent => (1.0 - a).max(0.0),
            PixelFilter::Gaussian => {
                // Mitsuba 3's default: standard deviation 0.5 px, cut at 4σ
                // (exp(−2²/(2·0.5²)) = e⁻⁸ at the cut).
                const AT_RADIUS: f64 = 3.354_626_279_025_119e-4;
                ((-a * a * 2.0).exp() - AT_RADIUS).max(0.0)
            }
            PixelFilter::Mitchell => {
                // Mitchell and Netravali (1988) on [-2, 2], B = C = 1/3.
                let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
                if a < 1.0 {
                    ((12.0 - 9.0 * b - 6.0 * c) * a * a * a
                        + (-18.0 + 12.0 * b + 6.0 * c) * a * a
                        + (6.0 - 2.0 * b))
                        / 6.0
                } else if a < 2.0 {
                    ((-b - 6.0 * c) * a * a * a
                        + (6.0 * b + 30.0 * c) * a * a
                        + (-12.0 * b - 48.0 * c) * a
                        + (8.0 * b + 24.0 * c))
                        / 6.0
                } else {
                    0.0
                }
            }
        }
    }
}

#[cfg(test)]
pub(crate) mod chi_square {
    /// Pearson's statistic of `counts` against equal expected counts.
    pub fn statistic(counts: &[u64]) -> f64 {
        let n: u64 = counts.iter().sum();
        let e = n as f64 / counts.len() as f64;
        counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum()
    }

    /// Pearson's statistic of `counts` against expected counts (bins expecting
    /// less than 5 are pooled into one, as the test requires).
    pub fn statistic_against(counts: &[u64], expected: &[f64]) -> f64 {
        let (mut s, mut pool_c, mut pool_e) = (0.0, 0.0, 0.0);
        for (&c, &e) in counts.iter().zip(expected) {
            if e < 5.0 {
                pool_c += c as f64;
                pool_e += e;
            } else {
                s += (c as f64 - e).powi(2) / e;
            }
        }
        if pool_e > 0.0 {
            s += (pool_c - pool_e).powi(2) / pool_e.max(1e-9);
        }
        s
    }

    /// An upper critical value of chi-square with `dof` degrees of freedom at
    /// significance about 1e-4 (Wilson–Hilferty approximation, z = 3.72).
    pub fn critical(dof: usize) -> f64 {
        let k = dof as f64;
        let z = 3.72;
        k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_by_chi_square() {
        let mut r = SampleRng::from_seed(7);
        let mut bins = [0u64; 64];
        for _ in 0..200_000 {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x));
            bins[(x * 64.0) as usize] += 1;
        }
        let s = chi_square::statistic(&bins);
        assert!(s < chi_square::critical(63), "chi2 {s}");
        // Pairs are independent too: a 16x16 grid of consecutive draws.
        let mut grid = [0u64; 256];
        for _ in 0..200_000 {
            let (a, b) = (r.next_f64(), r.next_f64());
            grid[(a * 16.0) as usize * 16 + (b * 16.0) as usize] += 1;
        }
        let s = chi_square::statistic(&grid);
        assert!(s < chi_square::critical(255), "chi2 pairs {s}");
    }

    #[test]
    fn the_test_rejects_a_biased_generator() {
        // x^2 is not uniform: the statistic must flag it (so the test above can fail).
        let mut r = SampleRng::from_seed(8);
        let mut bins = [0u64; 64];
        for _ in 0..200_000 {
            let x = r.next_f64();
            bins[(x * x * 64.0) as usize] += 1;
        }
        assert!(chi_square::statistic(&bins) > chi_square::critical(63));
    }

    #[test]
    fn filters_are_normalisable_and_vanish_at_their_radius() {
        for f in [
            PixelFilter::Box,
            PixelFilter::Tent,
            PixelFilter::Gaussian,
            PixelFilter::Mitchell,
        ] {
            let r = f.radius();
            assert!(f.eval(r + 1e-9).abs() < 1e-12, "{f:?}");
            let n = 20_000;
            let area: f64 = (0..n)
                .map(|i| f.eval(-r + 2.0 * r * (i as f64 + 0.5) / n as f64) * 2.0 * r / n as f64)
                .sum();
            assert!(area > 0.1, "{f:?} integrates to {area}");
            assert!((f.eval(0.0) - f.eval(-0.0)).abs() < 1e-15);
        }
        // Mitchell with B = C = 1/3 integrates to 1 and has negative lobes.
        let m = PixelFilter::Mitchell;
        let area: f64 = (0..40_000)
            .map(|i| m.eval(-2.0 + 4.0 * (i as f64 + 0.5) / 40_000.0) * 1e-4)
            .sum();
        assert!((area - 1.0).abs() < 1e-6, "{area}");
        assert!(m.eval(1.5) < 0.0);
    }

    #[test]
    fn streams_depend_on_film_position_only() {
        let a: Vec<f64> = {
            let mut r = SampleRng::for_film(10.5, 20.5, 0);
            (0..5).map(|_| r.next_f64()).collect()
        };
        let b: Vec<f64> = {
            let mut r = SampleRng::for_film(10.5, 20.5, 0);
            (0..5).map(|_| r.next_f64()).collect()
        };
        assert_eq!(a, b);
        let mut c = SampleRng::for_film(11.5, 20.5, 0);
        assert_ne!(a[0], c.next_f64());
        let mut d = SampleRng::for_film(10.5, 20.5, 1);
        assert_ne!(a[0], d.next_f64());
    }
}
