//! Focal blur as POV-Ray 3.7 does it: the eye moves over the aperture, the ray
//! is turned so that points on the focal plane stay put, and each pixel takes
//! camera rays in batches until the variance of their mean is small enough.
//!
//! - Aperture positions: the first `N` points of a fixed pattern in the unit
//!   lens square `[-0.5, 0.5]²` scaled by the aperture's radius — a hexagonal
//!   lattice of 7, 19 or 37 points when `blur_samples` reaches that many, a 2×2
//!   grid below 7; the rest spread over the lens disc by a Halton sequence that
//!   skips cells already used — each point jittered by up to half the lattice
//!   spacing.
//! - Each sample also lands at a random place inside the pixel (the blur
//!   antialiases).
//! - Stopping rule: after each batch, with `n` samples of mean variance
//!   `V = (S2/n − (S1/n)²)/n` per channel, stop once `n ≥ min` and every
//!   channel's `V` is below `variance · χ²⁻¹(n; confidence) / χ²⁻¹(N−1;
//!   confidence)` (upper quantiles of chi-square), up to `N = blur_samples`.

use luz_math::Vec3;
use luz_scene::{Camera, FocalBlur};

/// Precomputed focal-blur data for a camera.
#[derive(Clone, Debug)]
pub struct Lens {
    /// Lens positions in the unit lens square, in the order they are used.
    pub grid: Vec<[f64; 2]>,
    /// Samples per batch before each stopping test (4 once the list is used up).
    pub batches: Vec<usize>,
    /// Threshold on the variance of the mean after `i + 1` samples.
    pub thresholds: Vec<f64>,
    /// Largest jitter of a lens position (unit lens square).
    pub max_jitter: f64,
    /// Aperture radius (world units).
    pub radius: f64,
    /// Unit vectors spanning the lens: across and up the film.
    pub x_perp: Vec3,
    /// See `x_perp`.
    pub y_perp: Vec3,
    /// Focal distance divided by the length of the camera direction (the camera ray
    /// direction is scaled by this before the lens offset is taken off).
    pub focal_scale: f64,
    /// Fewest samples per pixel.
    pub min_samples: usize,
}

impl Lens {
    /// The lens of a camera with focal blur (`None` without: aperture 0 or no samples).
    pub fn new(camera: &Camera) -> Option<Lens> {
        let fb: &FocalBlur = camera.focal_blur.as_ref()?;
        if camera.mesh.is_some() {
            // A mesh camera's rays leave its faces: no lens moves them.
            return None;
        }
        let n = fb.max_samples as usize;
        if fb.aperture == 0.0 || n == 0 {
            return None;
        }
        let thresholds = if n > 1 {
            let t1 = fb.variance / chi2_upper_quantile((n - 1) as f64, fb.confidence);
            (0..n)
                .map(|i| t1 * chi2_upper_quantile((i + 1) as f64, fb.confidence))
                .collect()
        } else {
            vec![0.0]
        };
        let (mut grid, batches, spacing) = match n {
            37.. => hex_lattice(3),
            19.. => hex_lattice(2),
            7.. => hex_lattice(1),
            _ => (
                vec![[-0.25, 0.25], [0.25, 0.25], [-0.25, -0.25], [0.25, -0.25]],
                Vec::new(),
                0.0,
            ),
        };
        grid.truncate(n);
        let max_jitter = if spacing > 0.0 && grid.len() == n {
            spacing / 2.0
        } else {
            0.5 / (n as f64).sqrt()
        };
        fill_disc(&mut grid, n);
        let x_perp = camera.up.cross(camera.direction).normalize();
        let y_perp = camera.direction.cross(x_perp).normalize();
        Some(Lens {
            grid,
            batches,
            thresholds,
            max_jitter,
            radius: fb.aperture * 0.5,
            x_perp,
            y_perp,
            focal_scale: fb.focal_distance / camera.direction.length(),
            min_samples: fb.min_samples as usize,
        })
    }

    /// The eye offset and the ray direction for lens sample `i` (jitter `j` in
    /// [-0.5, 0.5)²) of a camera ray whose unnormalised direction is `d`.
    pub fn deflect(&self, d: Vec3, i: usize, j: (f64, f64)) -> (Vec3, Vec3) {
        let g = self.grid[i];
        let xl = self.radius * (g[0] + j.0 * 2.0 * self.max_jitter);
        let yl = self.radius * (g[1] + j.1 * 2.0 * self.max_jitter);
        let offset = self.x_perp * xl - self.y_perp * yl;
        (offset, (d * self.focal_scale - offset).normalize())
    }

    /// A thin-lens ray for the physically based methods: a point uniform on the lens
    /// disc from `u` (concentric map), for the camera direction `d` through the film.
    /// Returns the eye's offset and the unit direction, as [`Lens::deflect`] does.
    pub fn thin_lens(&self, d: Vec3, u: [f64; 2]) -> (Vec3, Vec3) {
        let (x, y) = crate::warp::concentric_disc(u);
        let offset = self.x_perp * (self.radius * x) - self.y_perp * (self.radius * y);
        (offset, (d * self.focal_scale - offset).normalize())
    }

    /// Samples to take in batch `level` (after `level` stopping tests).
    pub fn batch(&self, level: usize) -> usize {
        self.batches.get(level).copied().unwrap_or(4)
    }
}

/// Hexagonal lattice points within `rings` rings of the centre, in the unit lens
/// square, with the batch sizes and the spacing. The first batch is the centre and
/// the six corners of the outer ring, so that an early stop has seen the whole lens.
fn hex_lattice(rings: i32) -> (Vec<[f64; 2]>, Vec<usize>, f64) {
    let s = 1.0 / ((rings + 1) as f64 * 3f64.sqrt());
    let e1 = [s, 0.0];
    let e2 = [s * 0.5, s * 3f64.sqrt() * 0.5];
    let mut by_ring: Vec<Vec<[f64; 2]>> = vec![Vec::new(); rings as usize + 1];
    for i in -rings..=rings {
        for j in -rings..=rings {
            let k = -i - j;
            let ring = i.abs().max(j.abs()).max(k.abs());
            if ring <= rings {
                let p = [
                    i as f64 * e1[0] + j as f64 * e2[0],
                    i as f64 * e1[1] + j as f64 * e2[1],
                ];
                by_ring[ring as usize].push(p);
            }
        }
    }
    // Within a ring, go round by angle so that consecutive points are spread out.
    for r in &mut by_ring {
        r.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
    }
    let outer = rings as usize;
    let corners: Vec<[f64; 2]> = (0..6).map(|c| by_ring[outer][c * outer]).collect();
    let mut order = vec![[0.0, 0.0]];
    order.extend(&corners);
    let mut rest: Vec<[f64; 2]> = Vec::new();
    for (ri, ring) in by_ring.iter().enumerate().skip(1).rev() {
        // Take the ring in six interleaved passes (every sixth point), corners done.
        let len = ring.len();
        let step = len / 6;
        for phase in 0..step {
            for sector in 0..6 {
                let p = ring[(sector * step + phase) % len];
                if ri == outer && phase == 0 {
                    continue;
                }
                rest.push(p);
            }
        }
    }
    order.extend(rest);
    let batches = match rings {
        1 => vec![7],
        2 => vec![7, 6, 6],
        _ => vec![7, 6, 6, 4, 4, 4, 4, 2],
    };
    (order, batches, s)
}

/// Extend `grid` to `n` lens positions inside the disc of radius 0.5, from a
/// Halton sequence, skipping cells of a `(2⌈√(n/π)⌉+1)²` grid already used.
fn fill_disc(grid: &mut Vec<[f64; 2]>, n: usize) {
    if grid.len() >= n {
        return;
    }
    let size = 2 * ((n as f64 / std::f64::consts::PI).sqrt().ceil() as usize) + 1;
    let cell = |p: [f64; 2]| {
        let c = |x: f64| (((x + 0.5) * size as f64) as usize).min(size - 1);
        c(p[1]) * size + c(p[0])
    };
    let mut used = vec![false; size * size];
    for &p in grid.iter() {
        used[cell(p)] = true;
    }
    let mut index = 1u64;
    let mut budget = n * 10;
    while grid.len() < n {
        let p = [halton(index, 2) - 0.5, halton(index, 3) - 0.5];
        index += 1;
        budget = budget.saturating_sub(1);
        let inside = p[0] * p[0] + p[1] * p[1] <= 0.25;
        // Once the budget runs low, take any point in the disc.
        if inside && (!used[cell(p)] || budget <= n - grid.len()) {
            used[cell(p)] = true;
            grid.push(p);
        }
    }
}

/// The radical inverse of `i` in `base`.
fn halton(mut i: u64, base: u64) -> f64 {
    let mut f = 1.0;
    let mut r = 0.0;
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// `x` with `P(X > x) = p` for chi-square with `dof` degrees of freedom.
pub fn chi2_upper_quantile(dof: f64, p: f64) -> f64 {
    let q = |x: f64| upper_gamma_regularized(dof / 2.0, x / 2.0);
    // q falls from 1 at 0 to 0 at infinity: bracket, then bisect.
    let mut hi = dof.max(1.0);
    while q(hi) > p {
        hi *= 2.0;
        if hi > 1e7 {
            break;
        }
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if q(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The regularized upper incomplete gamma function Q(a, x): a series below
/// `x < a + 1`, Lentz's continued fraction above.
fn upper_gamma_regularized(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let log_prefix = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut k = a;
        for _ in 0..10_000 {
            k += 1.0;
            term *= x / k;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        (1.0 - sum * log_prefix.exp()).clamp(0.0, 1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (log_prefix.exp() * h).clamp(0.0, 1.0)
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = G[0];
    let t = x + 7.5;
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{chi_square, SampleRng};

    #[test]
    fn chi_square_quantiles_match_tables() {
        // Upper 10% points of chi-square (standard tables).
        for (dof, want) in [
            (1.0, 2.7055),
            (2.0, 4.6052),
            (5.0, 9.2364),
            (10.0, 15.9872),
            (30.0, 40.2560),
        ] {
            let got = chi2_upper_quantile(dof, 0.1);
            assert!((got - want).abs() < 1e-3, "dof {dof}: {got} vs {want}");
        }
        // Upper 50% of 1 dof: 0.4549.
        assert!((chi2_upper_quantile(1.0, 0.5) - 0.45494).abs() < 1e-4);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn hex_lattices_fill_the_lens() {
        for (rings, count) in [(1, 7), (2, 19), (3, 37)] {
            let (pts, batches, s) = hex_lattice(rings);
            assert_eq!(pts.len(), count);
            assert_eq!(batches.iter().sum::<usize>(), count);
            // Distinct points, all within the lens disc, neighbours `s` apart.
            for (i, a) in pts.iter().enumerate() {
                assert!(a[0].hypot(a[1]) <= 0.5 + 1e-12);
                for b in &pts[i + 1..] {
                    assert!((a[0] - b[0]).hypot(a[1] - b[1]) > s * 0.99);
                }
            }
            assert_eq!(pts[0], [0.0, 0.0]);
        }
    }

    fn camera(samples: u32) -> Camera {
        Camera {
            focal_blur: Some(FocalBlur {
                aperture: 2.0,
                min_samples: 0,
                max_samples: samples,
                focal_distance: 10.0,
                confidence: 0.9,
                variance: 1.0 / 128.0,
            }),
            direction: Vec3::new(0.0, 0.0, 2.0),
            ..Camera::default()
        }
    }

    #[test]
    fn lens_positions_are_spread_over_the_disc_by_chi_square() {
        // 120 positions as focalblur.pov asks: the base pattern puts each of eight
        // equal-area parts of the lens disc (two rings, four quadrants) near its
        // share; then the jitter around one position is uniform over its square.
        let lens = Lens::new(&camera(120)).unwrap();
        assert_eq!(lens.grid.len(), 120);
        let mut bins = [0u64; 8];
        for g in &lens.grid {
            let r = g[0].hypot(g[1]);
            assert!(r <= 0.5 + 1e-12);
            let ring = usize::from(r * r > 0.125);
            let quadrant = usize::from(g[0] < 0.0) * 2 + usize::from(g[1] < 0.0);
            bins[ring * 4 + quadrant] += 1;
        }
        let s = chi_square::statistic(&bins);
        assert!(s < chi_square::critical(7), "chi2 {s} {bins:?}");
        let mut rng = SampleRng::from_seed(11);
        let mut cells = vec![0u64; 100];
        let base = lens.deflect(Vec3::Z * 2.0, 5, (0.0, 0.0)).0;
        for _ in 0..50_000 {
            let j = (rng.next_f64() - 0.5, rng.next_f64() - 0.5);
            let (o, _) = lens.deflect(Vec3::Z * 2.0, 5, j);
            let d = o - base;
            let w = 2.0 * lens.max_jitter * lens.radius;
            let (u, v) = (d.dot(lens.x_perp) / w + 0.5, -d.dot(lens.y_perp) / w + 0.5);
            assert!((-1e-9..=1.0 + 1e-9).contains(&u) && (-1e-9..=1.0 + 1e-9).contains(&v));
            let (i, k) = ((u * 10.0).min(9.0) as usize, (v * 10.0).min(9.0) as usize);
            cells[i * 10 + k] += 1;
        }
        let s = chi_square::statistic(&cells);
        assert!(s < chi_square::critical(99), "jitter chi2 {s}");
    }

    #[test]
    fn the_focal_plane_stays_sharp() {
        // Every lens sample's ray passes through the same point of the focal plane.
        let cam = camera(37);
        let lens = Lens::new(&cam).unwrap();
        let d = Vec3::new(0.3, -0.2, 2.0);
        let target = d * lens.focal_scale; // from the unmoved eye
        for i in 0..37 {
            let (o, dir) = lens.deflect(d, i, (0.3, -0.4));
            // The ray from the moved eye reaches the target.
            let to = target - o;
            let along = to.dot(dir);
            assert!((o + dir * along - target).length() < 1e-9);
            assert!(o.length() > 0.0 || i == 0);
        }
        assert!(
            (target.z - 10.0).abs() < 1e-12,
            "the focal plane is 10 away"
        );
    }
}
