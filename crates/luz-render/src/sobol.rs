//! Low-discrepancy samples: the first two dimensions of Sobol's sequence with
//! Owen scrambling, padded to any number of dimensions by shuffling the sample
//! index per dimension (the way pbrt-v4's padded Sobol sampler does).
//!
//! - Dimension 0 of Sobol's sequence is van der Corput's radical inverse in base 2
//!   (the index's bits reversed); dimension 1 uses the generator matrix of the
//!   primitive polynomial `x + 1` (Pascal's triangle mod 2). Their first `2^m`
//!   points form a (0, m, 2)-net: every box `[i/2^a, (i+1)/2^a) × [j/2^b, (j+1)/2^b)`
//!   with `a + b = m` holds exactly one point.
//! - Owen's nested scrambling flips each bit of a coordinate by a random choice
//!   that depends only on the bits above it, which keeps every net property and
//!   makes each point uniformly distributed. Here the choice is made by a hash in
//!   the bit-reversed domain (where "bits above" become "bits below", and
//!   `x ^= x * even` or `x += c` only carry upwards): a few rounds seeded per
//!   pixel and dimension.
//! - Padding: each dimension (or pair) permutes the sample indices `0..n` with its
//!   own seed, so dimensions are decorrelated while each keeps its stratification.
//!
//! Everything is a pure function of (pixel, stream, sample index, dimension): the
//! same sample on any thread count.

use crate::sampling::mix64;

/// Point `index` of Sobol's dimensions 0 and 1, as 32-bit fractions.
///
/// Dimension 1 is linear over GF(2) in the index's bits (the XOR of the
/// generator columns of the bits set), so it is the XOR of four table
/// entries, one per byte of the index.
#[inline]
pub fn sobol_2d(index: u32) -> [u32; 2] {
    [index.reverse_bits(), dimension_1(&SOBOL_1_BYTES, index)]
}

/// [`sobol_2d`]'s point with each coordinate's bits reversed (what an Owen
/// scramble works on): dimension 0 is then the index itself, and dimension 1
/// comes from tables of reversed entries (reversal is linear too).
#[inline]
fn sobol_2d_reversed(index: u32) -> [u32; 2] {
    [index, dimension_1(&SOBOL_1_BYTES_REVERSED, index)]
}

#[inline(always)]
fn dimension_1(t: &[[u32; 256]; 4], index: u32) -> u32 {
    let b = index.to_le_bytes();
    t[0][b[0] as usize] ^ t[1][b[1] as usize] ^ t[2][b[2] as usize] ^ t[3][b[3] as usize]
}

/// Sobol dimension 1 of the index bits `8 j .. 8 j + 8` alone, for every
/// byte value: `SOBOL_1_BYTES[j][byte]`.
static SOBOL_1_BYTES: [[u32; 256]; 4] = sobol_1_bytes(false);
/// The same with each entry's bits reversed.
static SOBOL_1_BYTES_REVERSED: [[u32; 256]; 4] = sobol_1_bytes(true);

const fn sobol_1_bytes(reversed: bool) -> [[u32; 256]; 4] {
    // The generator's columns: v_0 = 2^31, v_(k+1) = v_k ^ (v_k >> 1).
    let mut columns = [0u32; 32];
    let mut v = 1u32 << 31;
    let mut k = 0;
    while k < 32 {
        columns[k] = v;
        v ^= v >> 1;
        k += 1;
    }
    let mut t = [[0u32; 256]; 4];
    let mut j = 0;
    while j < 4 {
        let mut byte = 0;
        while byte < 256 {
            let mut y = 0u32;
            let mut bit = 0;
            while bit < 8 {
                if byte & (1 << bit) != 0 {
                    y ^= columns[8 * j + bit];
                }
                bit += 1;
            }
            t[j][byte] = if reversed { y.reverse_bits() } else { y };
            byte += 1;
        }
        j += 1;
    }
    t
}

/// Owen-scramble a 32-bit fraction with `seed`: bit `k` (from the top) is flipped
/// by a choice that depends on the seed and the bits above `k` only.
#[inline]
pub fn owen_scramble(v: u32, seed: u64) -> u32 {
    Scramble::new(seed).apply(v)
}

/// The constants of one Owen scramble, drawn once from its seed.
#[derive(Clone, Copy, Debug)]
struct Scramble {
    m: [u32; 3],
    add: [u32; 2],
}

impl Scramble {
    #[inline]
    fn new(seed: u64) -> Scramble {
        let s = mix64(seed);
        Scramble {
            m: [
                (s as u32) & !1,
                ((s >> 32) as u32) & !1,
                (mix64(s) as u32) & !1,
            ],
            add: [(mix64(s ^ 0xA5A5) >> 32) as u32, (s >> 16) as u32],
        }
    }

    #[inline]
    fn apply(&self, v: u32) -> u32 {
        self.apply_reversed(v.reverse_bits())
    }

    /// [`Scramble::apply`] of the value whose bits reversed are `x`.
    #[inline]
    fn apply_reversed(&self, mut x: u32) -> u32 {
        // Work bit-reversed: every step below changes a bit only as a function of
        // the bits beneath it.
        let m = &self.m;
        x = x.wrapping_add(self.add[0]);
        x ^= x.wrapping_mul(m[0]);
        x ^= x.wrapping_mul(m[1]);
        x = x.wrapping_add(self.add[1]);
        x ^= x.wrapping_mul(m[2]);
        x ^= x.wrapping_mul(m[0] ^ m[1] ^ 0x2C9E_3F56);
        x.reverse_bits()
    }
}

/// A random permutation of `0..n` (`n > 0`) chosen by `seed`, applied to `i < n`:
/// a bijection of the smallest power-of-two range holding `n`, walked until it
/// lands below `n`.
#[inline]
pub fn permute_index(i: u32, n: u32, seed: u64) -> u32 {
    Permutation::new(n, seed).apply(i)
}

/// The constants of one index permutation, drawn once from its seed.
#[derive(Clone, Copy, Debug)]
struct Permutation {
    n: u32,
    mask: u32,
    a: u32,
    b: u32,
    c: u32,
    half: u32,
}

impl Permutation {
    #[inline]
    fn new(n: u32, seed: u64) -> Permutation {
        let bits = if n <= 1 {
            1
        } else {
            32 - (n - 1).leading_zeros()
        };
        let mask = if bits == 32 {
            u32::MAX
        } else {
            (1u32 << bits) - 1
        };
        let s = mix64(seed);
        Permutation {
            n,
            mask,
            a: (s as u32) | 1,
            b: ((s >> 32) as u32) | 1,
            c: mix64(s) as u32,
            half: (bits / 2).max(1),
        }
    }

    #[inline]
    fn apply(&self, i: u32) -> u32 {
        if self.n <= 1 {
            return 0;
        }
        let mask = self.mask;
        let mut x = i;
        loop {
            x ^= self.c & mask;
            x = x.wrapping_mul(self.a) & mask;
            x ^= x >> self.half;
            x = x.wrapping_mul(self.b) & mask;
            x ^= x >> self.half.div_ceil(2).max(1);
            if x < self.n {
                return x;
            }
        }
    }
}

/// One 2D dimension of a [`SobolSampler`] with its shuffle and scrambles drawn
/// once: [`Dimension2::get`] gives exactly [`SobolSampler::get_2d`]'s points,
/// cheaply, for the many samples of a pixel.
#[derive(Clone, Copy, Debug)]
pub struct Dimension2 {
    permutation: Permutation,
    x: Scramble,
    y: Scramble,
}

impl Dimension2 {
    /// Sample `i` (< n), in [0, 1)².
    #[inline]
    pub fn get(&self, i: u32) -> [f64; 2] {
        let n = self.permutation.n;
        // The remainder's division only where it is needed (never, for i < n).
        let j = self.permutation.apply(if i < n { i } else { i % n });
        let [a, b] = sobol_2d_reversed(j);
        [
            f64::from(self.x.apply_reversed(a)) * TO_UNIT,
            f64::from(self.y.apply_reversed(b)) * TO_UNIT,
        ]
    }
}

/// 2^-32.
const TO_UNIT: f64 = 1.0 / 4_294_967_296.0;

/// The samples of one pixel (or one camera sample's stream): `n` samples, each
/// with as many 1D and 2D dimensions as it asks for.
#[derive(Clone, Copy, Debug)]
pub struct SobolSampler {
    seed: u64,
    n: u32,
}

impl SobolSampler {
    /// `n` samples for the stream `seed` (a hash of the pixel and a purpose).
    pub fn new(seed: u64, n: u32) -> SobolSampler {
        SobolSampler {
            seed: mix64(seed),
            n: n.max(1),
        }
    }

    /// The sampler for pixel `(x, y)` and stream `stream`.
    pub fn for_pixel(x: u32, y: u32, stream: u64, n: u32) -> SobolSampler {
        SobolSampler::new(
            mix64(u64::from(x) ^ mix64(u64::from(y) ^ mix64(stream ^ 0x0005_0B01))),
            n,
        )
    }

    fn dim_seed(&self, dim: u32) -> u64 {
        mix64(self.seed ^ mix64(u64::from(dim) ^ 0xD1A5))
    }

    /// Sample `i` (< n) of 1D dimension `dim`, stratified for any `n`: exactly one
    /// of the `n` samples in each `[k/n, (k+1)/n)`, in a shuffled order, jittered.
    #[inline]
    pub fn stratified_1d(&self, i: u32, dim: u32) -> f64 {
        let h = self.dim_seed(dim ^ 0x4000_0000);
        let i = i % self.n;
        let k = permute_index(i, self.n, h);
        let u = (mix64(h ^ mix64(u64::from(i))) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        (f64::from(k) + u) / f64::from(self.n)
    }

    /// Sample `i` of 1D dimension `dim` without shuffling the index: the first
    /// `2^k` samples are stratified for every `k` (for sample counts decided on
    /// the way, as focal blur's are).
    #[inline]
    pub fn progressive_1d(&self, i: u32, dim: u32) -> f64 {
        f64::from(owen_scramble(i.reverse_bits(), self.dim_seed(dim) ^ 0x3C)) * TO_UNIT
    }

    /// Sample `i` (< n) of 2D dimension `dim`, in [0, 1)².
    #[inline]
    pub fn get_2d(&self, i: u32, dim: u32) -> [f64; 2] {
        self.dimension_2d(dim).get(i)
    }

    /// 2D dimension `dim`, its constants drawn once (for many samples).
    #[inline]
    pub fn dimension_2d(&self, dim: u32) -> Dimension2 {
        let h = self.dim_seed(dim | 0x8000_0000);
        Dimension2 {
            permutation: Permutation::new(self.n, h),
            x: Scramble::new(h ^ 0x2A),
            y: Scramble::new(h ^ 0x2B),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{chi_square, SampleRng};

    /// The tables give the generator matrix's product, bit by bit, on indices
    /// spread over all 32 bits.
    #[test]
    fn the_byte_tables_are_the_generator_matrix() {
        let by_bits = |index: u32| {
            let (mut y, mut v, mut i) = (0u32, 1u32 << 31, index);
            while i != 0 {
                if i & 1 != 0 {
                    y ^= v;
                }
                i >>= 1;
                v ^= v >> 1;
            }
            y
        };
        let mut rng = SampleRng::from_seed(3);
        for k in 0..100_000u32 {
            let i = if k < 70_000 {
                k
            } else {
                (rng.next_f64() * 4_294_967_296.0) as u32
            };
            assert_eq!(sobol_2d(i)[1], by_bits(i), "index {i}");
        }
    }

    /// True when the `2^m` points form a (0, m, 2)-net.
    fn is_net(points: &[[u32; 2]], m: u32) -> bool {
        (0..=m).all(|a| {
            let b = m - a;
            let mut seen = vec![false; 1 << m];
            points.iter().all(|p| {
                let i = if a == 0 {
                    0
                } else {
                    (p[0] >> (32 - a)) as usize
                };
                let j = if b == 0 {
                    0
                } else {
                    (p[1] >> (32 - b)) as usize
                };
                let cell = (i << b) | j;
                !std::mem::replace(&mut seen[cell], true)
            })
        })
    }

    #[test]
    fn sobol_points_form_nets_scrambled_or_not() {
        for m in 0..=10 {
            let pts: Vec<[u32; 2]> = (0..1u32 << m).map(sobol_2d).collect();
            assert!(is_net(&pts, m), "plain m={m}");
            for seed in 0..20u64 {
                let sc: Vec<[u32; 2]> = pts
                    .iter()
                    .map(|p| [owen_scramble(p[0], seed), owen_scramble(p[1], seed + 99)])
                    .collect();
                assert!(is_net(&sc, m), "scrambled m={m} seed={seed}");
            }
        }
        // Sobol's second dimension starts 0, 1/2, 3/4, 1/4.
        let second: Vec<u32> = (0..4).map(|i| sobol_2d(i)[1] >> 30).collect();
        assert_eq!(second, vec![0, 2, 3, 1]);
        // Not every set of points is a net: the test can fail.
        let bad: Vec<[u32; 2]> = (0..16u32).map(|i| [i << 28, i << 28]).collect();
        assert!(!is_net(&bad, 4));
    }

    #[test]
    fn scrambled_points_are_uniform() {
        // Owen scrambling makes every point uniform over random seeds.
        for index in [0u32, 1, 5, 100] {
            let mut bins = [0u64; 64];
            for seed in 0..64_000u64 {
                let v = owen_scramble(sobol_2d(index)[1], seed);
                bins[(v >> 26) as usize] += 1;
            }
            let s = chi_square::statistic(&bins);
            assert!(s < chi_square::critical(63), "index {index}: chi2 {s}");
        }
    }

    #[test]
    fn index_permutations_are_permutations_and_uniform() {
        for n in 1..300u32 {
            for seed in 0..4u64 {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute_index(i, n, seed);
                    assert!(j < n && !std::mem::replace(&mut seen[j as usize], true));
                }
            }
        }
        let mut bins = [0u64; 16];
        for seed in 0..32_000u64 {
            bins[permute_index(3, 16, seed) as usize] += 1;
        }
        let s = chi_square::statistic(&bins);
        assert!(s < chi_square::critical(15), "chi2 {s}");
    }

    #[test]
    fn padded_dimensions_are_stratified_and_independent() {
        let n = 16u32;
        let mut pair = [0u64; 64];
        let mut plane = [0u64; 256];
        for px in 0..2000u32 {
            let s = SobolSampler::for_pixel(px % 50, px / 50, 7, n);
            let mut strata = [0u32; 16];
            let mut cells = [0u32; 16];
            for i in 0..n {
                let t = s.stratified_1d(i, 1);
                let u = s.stratified_1d(i, 2);
                let p = s.get_2d(i, 0);
                assert!((0.0..1.0).contains(&t) && (0.0..1.0).contains(&p[0]));
                strata[(t * 16.0) as usize] += 1;
                cells[(p[0] * 4.0) as usize * 4 + (p[1] * 4.0) as usize] += 1;
                pair[(t * 8.0) as usize * 8 + (u * 8.0) as usize] += 1;
                plane[(p[0] * 16.0) as usize * 16 + (p[1] * 16.0) as usize] += 1;
            }
            // One moment per sixteenth of the shutter, one point per 4x4 cell.
            assert!(strata.iter().all(|&c| c == 1), "{strata:?}");
            assert!(cells.iter().all(|&c| c == 1), "{cells:?}");
        }
        // Two 1D dimensions together, and the 2D dimension, uniform over pixels.
        let s = chi_square::statistic(&pair);
        assert!(s < chi_square::critical(63), "pairs chi2 {s}");
        let s = chi_square::statistic(&plane);
        assert!(s < chi_square::critical(255), "plane chi2 {s}");
    }

    #[test]
    fn stratified_moments_for_any_count() {
        for n in [1u32, 2, 3, 5, 7, 12, 16, 31] {
            let mut bins = [0u64; 10];
            for px in 0..3000u32 {
                let s = SobolSampler::for_pixel(px % 60, px / 60, 3, n);
                let mut strata = vec![0u32; n as usize];
                for i in 0..n {
                    let t = s.stratified_1d(i, 0);
                    assert!((0.0..1.0).contains(&t));
                    strata[(t * f64::from(n)) as usize] += 1;
                    bins[(t * 10.0) as usize] += 1;
                }
                assert!(strata.iter().all(|&c| c == 1), "n={n}: {strata:?}");
            }
            let s = chi_square::statistic(&bins);
            assert!(s < chi_square::critical(9), "n={n}: chi2 {s}");
        }
    }

    #[test]
    fn sobol_integrates_better_than_random() {
        // A smooth integrand over the square: ∫∫ x y e^(x+y) = 1.
        let f = |p: [f64; 2]| p[0] * p[1] * (p[0] + p[1]).exp();
        let n = 64u32;
        let (mut e_sobol, mut e_random) = (0.0, 0.0);
        let mut rng = SampleRng::from_seed(5);
        for trial in 0..500u64 {
            let s = SobolSampler::new(trial, n);
            let a: f64 = (0..n).map(|i| f(s.get_2d(i, 0))).sum::<f64>() / n as f64;
            let b: f64 = (0..n)
                .map(|_| f([rng.next_f64(), rng.next_f64()]))
                .sum::<f64>()
                / n as f64;
            e_sobol += (a - 1.0).powi(2);
            e_random += (b - 1.0).powi(2);
        }
        let (rs, rr) = ((e_sobol / 500.0).sqrt(), (e_random / 500.0).sqrt());
        assert!(rs < 0.2 * rr, "rmse sobol {rs}, random {rr}");
    }
}
