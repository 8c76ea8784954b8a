//! POV-Ray's media for the physically based methods (`path`, `photon`):
//! free-flight sampling by delta tracking and transmittance by ratio tracking
//! (Woodcock 1965; Novák et al. 2014), against a majorant `σ̄` that bounds the
//! extinction of every channel: the media's coefficients times the largest
//! value their `density { }` maps reach (constant media: their own extinction).
//!
//! Units: every coefficient is per unit of scene length; `emission` is radiance
//! added per unit length. A tentative collision is drawn at rate `σ̄`; there the
//! medium scatters with probability ∝ mean σs, lets the path through (a null
//! collision) ∝ mean (σ̄ − σt), or absorbs ∝ mean (σt − σs), and the path's
//! throughput takes the RGB ratio of the chosen event's coefficient to its
//! probability times `σ̄`, so every channel stays unbiased whatever the event
//! probabilities (the "weighted" form of delta tracking, pbrt-v4 §14.1).
//!
//! **POV-Ray's lights in media.** The classic method scatters
//! `σs · k(μ) · C` from a light of colour `C` (k is POV-Ray's phase factor,
//! 1 for isotropic), while the same light lights a white surface with
//! irradiance `π·C` in the physical methods. So that the methods agree, light
//! from a POV-Ray `light_source` reaching a medium point is scattered by
//! `k(μ)/π` (POV-Ray's average over the media there) instead of the normalised
//! phase function `p(μ) = k(μ)/(4π·k̄)`: four times the light (more for the
//! Mie and Rayleigh types), as POV-Ray's media show it. Light from surfaces,
//! emitters and the environment, and light scattered again, is scattered by
//! `p`: multiple scattering conserves energy. Lights with `shadowless` or
//! `media_interaction off` do not light media, as in POV-Ray.

use luz_math::{Ray, Vec3};

use super::media::{coefficients, MediaRef};
use crate::color::Rgb;
use crate::phase::Phase;
use crate::sampling::SampleRng;

/// Where POV-Ray stops an atmosphere's ray that meets nothing.
pub(crate) const ATMOSPHERE_END: f64 = 2e10;
/// Most tentative collisions along one segment (a guard against a majorant
/// far above the media's extinction, such as a patterned atmosphere along a
/// ray that leaves the scene): past it the path goes on as it is.
const MAX_COLLISIONS: u32 = 1 << 20;

fn rgb(v: Vec3) -> Rgb {
    Rgb::new(v.x, v.y, v.z)
}

/// The majorant of `list`: the largest channel of each medium's extinction
/// (or of its scattering, where POV-Ray's `extinction` below 1 makes that the
/// larger) times its density's bound, summed over the media. The tracking is
/// unbiased for any majorant at least the extinction; one at least the
/// scattering keeps the scattering weight at most 1 (and lets media of
/// `extinction 0` scatter at all).
pub(crate) fn majorant(list: &[MediaRef]) -> f64 {
    list.iter()
        .map(|m| {
            let md = m.media;
            let st = md.absorption + md.scattering * md.extinction;
            let top = Vec3::new(
                st.x.max(md.scattering.x),
                st.y.max(md.scattering.y),
                st.z.max(md.scattering.z),
            );
            top.mul_elem(m.bound).max_component().max(0.0)
        })
        .sum()
}

/// The media emit somewhere (their emission times the density's bound).
fn emits(list: &[MediaRef]) -> bool {
    list.iter()
        .any(|m| m.media.emission.mul_elem(m.bound).max_component() > 0.0)
}

/// Every medium's density is constant.
fn constant(list: &[MediaRef]) -> bool {
    list.iter().all(|m| m.media.density.is_empty())
}

/// What happened along a segment.
pub(crate) enum Flight {
    /// The path reached the segment's end.
    Through,
    /// It scattered at distance `t`.
    Scatter { t: f64 },
    /// It was absorbed.
    Absorbed,
}

/// Samples the first event along `ray` over `(0, t_end)` in the media `list`
/// by delta tracking: the throughput `beta` takes each event's weight, and
/// `emitted` gathers the media's emission seen on the way (times `beta`).
pub(crate) fn fly(
    list: &[MediaRef],
    ray: &Ray,
    t_end: f64,
    rng: &mut SampleRng,
    beta: &mut Rgb,
    emitted: &mut Rgb,
) -> Flight {
    let t_end = t_end.min(ATMOSPHERE_END);
    let sigma = majorant(list);
    if sigma <= 0.0 {
        // Only emission: its integral, by eight stratified points.
        if emits(list) && t_end.is_finite() {
            let n = 8;
            let mut e = Rgb::BLACK;
            for k in 0..n {
                let t = (k as f64 + rng.next_f64()) / n as f64 * t_end;
                e += rgb(coefficients(list, ray.at(t), ray.time).emission);
            }
            *emitted += *beta * e * (t_end / n as f64);
        }
        return Flight::Through;
    }
    let mut t = 0.0;
    for _ in 0..MAX_COLLISIONS {
        t -= (1.0 - rng.next_f64()).ln() / sigma;
        if t >= t_end {
            return Flight::Through;
        }
        let c = coefficients(list, ray.at(t), ray.time);
        let (st, ss) = (rgb(c.extinction), rgb(c.scattering));
        if c.emission != Vec3::ZERO {
            *emitted += *beta * rgb(c.emission) * (1.0 / sigma);
        }
        let null = (Rgb::new(sigma, sigma, sigma) - st).max_zero();
        let absorb = (st - ss).max_zero();
        let (ws, wn, wa) = (ss.average(), null.average(), absorb.average());
        let total = ws + wn + wa;
        if total <= 0.0 {
            continue;
        }
        let u = rng.next_f64() * total;
        if u < ws {
            *beta *= ss * (total / (sigma * ws));
            return Flight::Scatter { t };
        } else if u < ws + wn {
            *beta *= null * (total / (sigma * wn));
            if beta.is_black() {
                return Flight::Absorbed;
            }
        } else {
            return Flight::Absorbed;
        }
    }
    Flight::Through
}

/// The transmittance of `list` over `(0, length)` of `ray`: `exp(−σt·length)`
/// for constant media, ratio tracking otherwise.
pub(crate) fn transmittance(list: &[MediaRef], ray: &Ray, length: f64, rng: &mut SampleRng) -> Rgb {
    if list.is_empty() || length.is_nan() || length <= 0.0 {
        return Rgb::WHITE;
    }
    let length = length.min(ATMOSPHERE_END);
    if constant(list) {
        let st = coefficients(list, ray.origin, ray.time).extinction * length;
        return rgb(st.map(|v| (-v).exp()));
    }
    let sigma = majorant(list);
    if sigma <= 0.0 {
        return Rgb::WHITE;
    }
    let mut tr = Rgb::WHITE;
    let mut t = 0.0;
    for _ in 0..MAX_COLLISIONS {
        t -= (1.0 - rng.next_f64()).ln() / sigma;
        if t >= length {
            return tr;
        }
        let st = rgb(coefficients(list, ray.at(t), ray.time).extinction);
        tr *= (Rgb::new(sigma, sigma, sigma) - st).max_zero() * (1.0 / sigma);
        // Russian roulette once little is left, to keep long rays short.
        let m = tr.max_channel();
        if m < 0.1 {
            let q = m.max(0.05);
            if rng.next_f64() >= q / 0.1 {
                return Rgb::BLACK;
            }
            tr *= 0.1 / q;
        }
    }
    tr
}

/// The phase functions at a medium point: each medium's scattering
/// coefficient (mean over channels) with its phase function.
#[derive(Clone, Copy)]
pub(crate) struct PhaseMix {
    parts: [(f64, Phase); 8],
    n: usize,
    /// POV-Ray's media count every medium in its average of `k`.
    pov_count: usize,
    pov_sum_factor: [Phase; 8],
}

impl PhaseMix {
    /// The mix of `list` at point `p`.
    pub fn at(list: &[MediaRef], p: Vec3, time: f64) -> PhaseMix {
        let iso = Phase::new(1, 0.0);
        let mut mix = PhaseMix {
            parts: [(0.0, iso); 8],
            n: 0,
            pov_count: 0,
            pov_sum_factor: [iso; 8],
        };
        for m in list.iter().take(8) {
            let md = m.media;
            let phase = Phase::new(md.scattering_type, md.eccentricity);
            mix.pov_sum_factor[mix.pov_count] = phase;
            mix.pov_count += 1;
            if md.scattering.max_component() <= 0.0 {
                continue;
            }
            let s = coefficients(std::slice::from_ref(m), p, time).scattering;
            let w = (s.x + s.y + s.z) / 3.0;
            if w > 0.0 {
                mix.parts[mix.n] = (w, phase);
                mix.n += 1;
            }
        }
        mix
    }

    fn total(&self) -> f64 {
        self.parts[..self.n].iter().map(|p| p.0).sum()
    }

    /// The normalised density per steradian of scattering by cosine `mu`.
    pub fn pdf(&self, mu: f64) -> f64 {
        let total = self.total();
        if total <= 0.0 {
            return Phase::new(1, 0.0).pdf(mu);
        }
        self.parts[..self.n]
            .iter()
            .map(|(w, ph)| w * ph.pdf(mu))
            .sum::<f64>()
            / total
    }

    /// How light from a POV-Ray `light_source` scatters (per steradian):
    /// POV-Ray's mean factor over the media, over π.
    pub fn pov_light(&self, mu: f64) -> f64 {
        if self.pov_count == 0 {
            return 1.0 / std::f64::consts::PI;
        }
        let k: f64 = self.pov_sum_factor[..self.pov_count]
            .iter()
            .map(|ph| ph.pov_factor(mu))
            .sum();
        k / self.pov_count as f64 / std::f64::consts::PI
    }

    /// A direction scattered from light travelling along `d` (a medium picked
    /// by its share of the scattering, then its phase function), with the
    /// mix's density.
    pub fn sample(&self, d: Vec3, u_pick: f64, u: [f64; 2]) -> (Vec3, f64) {
        let total = self.total();
        let mut phase = Phase::new(1, 0.0);
        let mut x = u_pick * total;
        for (w, ph) in &self.parts[..self.n] {
            phase = *ph;
            if x < *w {
                break;
            }
            x -= w;
        }
        let (wi, _) = phase.sample(d, u);
        (wi, self.pdf(wi.dot(d)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use luz_scene::{Media, TimedTransform};

    fn medium(absorption: f64, scattering: f64) -> Media {
        Media {
            absorption: Vec3::splat(absorption),
            scattering: Vec3::splat(scattering),
            ..Media::default()
        }
    }

    /// The fraction of paths that cross a slab unscattered and unabsorbed,
    /// and ratio tracking's mean, are `exp(−σt d)` to 0.5 %, for a constant
    /// medium and for one whose density map has a majorant above its values.
    #[test]
    fn delta_and_ratio_tracking_transmit_exp_of_minus_sigma_d() {
        let space = TimedTransform::default();
        let plain = medium(0.3, 0.4);
        let mut patterned = medium(0.3, 0.4);
        // A density of 0.5 along the ray (a gradient along y, at y = 0.25),
        // from a map whose largest entry is 1.
        let gray = |v: f64| luz_scene::Color::rgb(Vec3::splat(v));
        patterned.density = vec![luz_scene::Pigment::Pattern(std::sync::Arc::new(
            luz_scene::PatternPigment::new(
                luz_scene::Pattern::Gradient(Vec3::Y),
                luz_scene::Blend::ColorMap(vec![
                    (0.0, gray(0.5)),
                    (0.5, gray(0.5)),
                    (1.0, gray(1.0)),
                ]),
            ),
        ))];
        for (m, scale) in [(&plain, 1.0), (&patterned, 0.5)] {
            let list = [MediaRef::new(m, Some(&space))];
            assert_eq!(majorant(&list), 0.7, "the bound is the map's largest entry");
            let ray = Ray::new(Vec3::new(0.0, 0.25, 0.0), Vec3::X);
            // 2·10⁶ paths: the standard error at d = 2 (T = 0.25) is 0.12 %.
            for d in [0.5, 1.0, 2.0] {
                let want = (-0.7f64 * scale * d).exp();
                let mut rng = SampleRng::from_seed(3);
                let n = 2_000_000;
                let (mut through, mut ratio) = (0usize, 0.0);
                for _ in 0..n {
                    let (mut beta, mut e) = (Rgb::WHITE, Rgb::BLACK);
                    if let Flight::Through = fly(&list, &ray, d, &mut rng, &mut beta, &mut e) {
                        // Null collisions only scale by (σ̄ − σt)/(σ̄ P_null) = 1 here.
                        through += 1;
                    }
                    ratio += transmittance(&list, &ray, d, &mut rng).r;
                }
                let f = through as f64 / n as f64;
                assert!(
                    (f - want).abs() / want < 0.005,
                    "delta, d {d}: {f} against {want}"
                );
                let r = ratio / n as f64;
                assert!(
                    (r - want).abs() / want < 0.005,
                    "ratio, d {d}: {r} against {want}"
                );
            }
        }
    }

    /// The expected weight of the first scattering over a depth d is
    /// `∫ T(t) σs dt`: `(σs/σt)(1 − e^(−σt d))` for an ordinary medium, and
    /// `σs·d` for one of `extinction 0` (which takes nothing from the beam).
    #[test]
    fn scattering_is_found_with_its_weight_even_without_extinction() {
        let space = TimedTransform::default();
        let plain = medium(0.1, 0.3);
        let mut clear = medium(0.0, 0.3);
        clear.extinction = 0.0;
        let d = 2.0f64;
        for (m, want) in [
            (&plain, 0.3 / 0.4 * (1.0 - (-0.4 * d).exp())),
            (&clear, 0.3 * d),
        ] {
            let list = [MediaRef::new(m, Some(&space))];
            let ray = Ray::new(Vec3::ZERO, Vec3::X);
            let mut rng = SampleRng::from_seed(5);
            let n = 400_000;
            let mut sum = 0.0;
            for _ in 0..n {
                let (mut beta, mut e) = (Rgb::WHITE, Rgb::BLACK);
                if let Flight::Scatter { .. } = fly(&list, &ray, d, &mut rng, &mut beta, &mut e) {
                    sum += beta.r;
                }
            }
            let got = sum / n as f64;
            assert!((got - want).abs() / want < 0.01, "{got} against {want}");
        }
    }

    /// The mix's density is its media's, weighted by their scattering, and
    /// sampling it gives directions with that density.
    #[test]
    fn a_mix_of_two_phase_functions_is_weighted_by_scattering() {
        let space = TimedTransform::default();
        let mut a = medium(0.0, 0.3);
        a.scattering_type = 5;
        a.eccentricity = 0.7;
        let b = medium(0.1, 0.1);
        let list = [
            MediaRef::new(&a, Some(&space)),
            MediaRef::new(&b, Some(&space)),
        ];
        let mix = PhaseMix::at(&list, Vec3::ZERO, 0.0);
        let mu = 0.3;
        let want = 0.75 * Phase::new(5, 0.7).pdf(mu) + 0.25 * Phase::new(1, 0.0).pdf(mu);
        assert!((mix.pdf(mu) - want).abs() < 1e-12);
        let mut rng = SampleRng::from_seed(9);
        let d = Vec3::new(0.0, 1.0, 0.0);
        let n = 200_000;
        let mut forward = 0usize;
        for _ in 0..n {
            let (w, pdf) = mix.sample(d, rng.next_f64(), [rng.next_f64(), rng.next_f64()]);
            assert!((pdf - mix.pdf(w.dot(d))).abs() < 1e-9);
            forward += usize::from(w.dot(d) > 0.0);
        }
        // P(μ > 0), by quadrature of the mix's density.
        let m = 100_000;
        let p: f64 = (0..m)
            .map(|i| {
                let mu = (i as f64 + 0.5) / m as f64;
                mix.pdf(mu) * 2.0 * std::f64::consts::PI / m as f64
            })
            .sum();
        let f = forward as f64 / n as f64;
        assert!((f - p).abs() < 0.005, "{f} against {p}");
        // POV-Ray's light scattering: the mean factor of both media, over π.
        let pov = (Phase::new(5, 0.7).pov_factor(mu) + 1.0) / 2.0 / std::f64::consts::PI;
        assert!((mix.pov_light(mu) - pov).abs() < 1e-12);
    }
}
