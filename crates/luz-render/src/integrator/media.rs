//! POV-Ray 3.7's participating media (`media { }` in interiors and in the
//! atmosphere) for the classic method, as POV-Ray's `media.cpp` computes them:
//!
//! - **Coefficients** per unit length, per colour channel, times the density:
//!   extinction `σt = absorption + extinction · scattering`, emission, and
//!   scattering `σs`; several `density { }` blocks multiply, several media add.
//! - **Intervals.** A ray's segment is cut where each light's cone of
//!   influence starts and ends (a spotlight's falloff cone; a point light
//!   lights all of it), and each piece into intervals (`intervals`, shared by
//!   the pieces by `ratio`); light is scattered only in lit intervals.
//! - **Method 3** (the default): `N = ⌈samples/2⌉` sub-intervals between
//!   `N + 1` points across an interval, each pair refined by adaptive
//!   midpoints where the two differ by more than `aa_threshold`, down to
//!   `aa_level`; each sample is `(emission + Σ k · σs · light) · ds` and its
//!   optical depth `σt · ds`; a sub-interval's light is its samples' mean,
//!   attenuated by the optical depth before it and averaged over its own. This
//!   is POV-Ray 3.8's form, exact for homogeneous media, used for scenes of
//!   `#version 3.8` on. Scenes before it get POV-Ray 3.7's form
//!   ([`Method3::Pov37`]): `⌊samples/2⌋ + 1` sub-intervals of `1/(N+1)` from
//!   the interval's start (stopping `1/(N+1)` short of its end), each weighted
//!   `1/N` and attenuated by the depth before it, which gives POV-Ray 3.7's
//!   images exactly (FLIP 0.0000 on godrays.pov and interior/media's media3,
//!   media4, media5, micro). Methods 1 and 2 take `samples` random or
//!   stratified points, each attenuated to its own place.
//! - **Scattering** `k` is the phase function times 4π (1 for type 1),
//!   averaged over the media: isotropic, Mie hazy, Mie murky, Rayleigh
//!   (POV-Ray's constants) and Henyey-Greenstein (`eccentricity`). The light
//!   arriving at a sample is what the light's shadow rays bring (filtering
//!   surfaces, area lights, the media they cross before their last surface).
//! - **The result**: the colour behind, times `exp(−optical depth)`, plus the
//!   light gathered.
//!
//! The random numbers (only with `jitter`) come from the sample's stream, so
//! images are the same on any thread count.

use luz_math::{Ray, Vec3};
use luz_scene::{Blend, LightKind, Media, Pigment, Scene, TimedTransform};

use crate::integrator::pov_photons::PovPhotonMap;
use crate::integrator::whitted::Interiors;
use crate::integrator::PathInfo;
use crate::texture::eval_pigment;
use crate::world::World;

/// How method 3 weights its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Method3 {
    /// POV-Ray 3.7's (scenes before `#version 3.8`): its images, exactly.
    Pov37,
    /// POV-Ray 3.8's, exact for homogeneous media (`#version 3.8` on).
    Exact,
}

impl Method3 {
    /// The form for a scene of language version `version`.
    pub fn for_version(version: f64) -> Method3 {
        if version < 3.8 - 1e-9 {
            Method3::Pov37
        } else {
            Method3::Exact
        }
    }
}

/// One medium the ray is in, with where its densities sit.
#[derive(Clone, Copy)]
pub(crate) struct MediaRef<'a> {
    pub media: &'a Media,
    /// world_from_object of the object whose interior holds it (`None`: the
    /// identity, for the atmosphere).
    pub space: Option<&'a TimedTransform>,
    /// The most its density reaches, per channel (1 without `density`).
    pub bound: Vec3,
}

impl<'a> MediaRef<'a> {
    pub fn new(media: &'a Media, space: Option<&'a TimedTransform>) -> MediaRef<'a> {
        let bound = media
            .density
            .iter()
            .fold(Vec3::ONE, |b, d| b.mul_elem(pigment_bound(d)));
        MediaRef {
            media,
            space,
            bound,
        }
    }
}

/// The most each channel of `pigment` reaches anywhere: a colour map's
/// largest entry (the pattern's value selects between entries), an image's
/// brightest pixel (taken as 1 for the images luz stores as 8-bit).
fn pigment_bound(pigment: &Pigment) -> Vec3 {
    let max = |a: Vec3, b: Vec3| Vec3::new(a.x.max(b.x), a.y.max(b.y), a.z.max(b.z));
    match pigment {
        Pigment::Solid(c) => c.rgb.map(|v| v.max(0.0)),
        Pigment::Pattern(pp) => match &pp.blend {
            Blend::ColorMap(entries) if !entries.is_empty() => entries
                .iter()
                .fold(Vec3::ZERO, |m, (_, c)| max(m, c.rgb.map(|v| v.max(0.0)))),
            Blend::PigmentMap(entries) if !entries.is_empty() => entries
                .iter()
                .fold(Vec3::ZERO, |m, (_, p)| max(m, pigment_bound(p))),
            Blend::List(list) if !list.is_empty() => list
                .iter()
                .fold(Vec3::ZERO, |m, p| max(m, pigment_bound(p))),
            _ => Vec3::ONE,
        },
    }
}

/// The media at a place, kept inline for up to four.
pub(crate) type MediaList<'a> = smallvec::SmallVec<[MediaRef<'a>; 4]>;

/// Every interior's media and the atmosphere's, built once per render.
pub(crate) struct MediaTable<'a> {
    /// Each interior (by interior id): whether it is hollow, and its media.
    interior: rustc_hash::FxHashMap<u32, (bool, Vec<MediaRef<'a>>)>,
    /// The atmosphere's media.
    pub atmosphere: Vec<MediaRef<'a>>,
    /// Some interior holds media, or the atmosphere does.
    pub any: bool,
}

impl<'a> MediaTable<'a> {
    /// The table of `world`'s interiors and `scene`'s atmosphere.
    pub fn new(world: &'a World, scene: &'a Scene) -> MediaTable<'a> {
        let mut interior = rustc_hash::FxHashMap::default();
        for m in &world.materials {
            interior.entry(m.interior_id).or_insert_with(|| {
                let media = m
                    .interior
                    .media
                    .iter()
                    .map(|md| MediaRef::new(md, Some(&m.media_space)))
                    .collect();
                (m.hollow, media)
            });
        }
        MediaTable {
            interior,
            atmosphere: scene.media.iter().map(|m| MediaRef::new(m, None)).collect(),
            any: !scene.media.is_empty()
                || world.materials.iter().any(|m| !m.interior.media.is_empty()),
        }
    }

    /// The media of the interiors a ray is in, and whether the ray is *hollow*
    /// (every interior it is in is `hollow`: POV-Ray renders no media, not even
    /// the atmosphere's, inside a solid object).
    pub fn media_of(&self, interiors: &Interiors) -> (bool, std::borrow::Cow<'_, [MediaRef<'a>]>) {
        use std::borrow::Cow;
        let mut list: Cow<[MediaRef<'a>]> = Cow::Borrowed(&[]);
        for id in interiors.ids() {
            let Some((hollow, media)) = self.interior.get(id) else {
                continue;
            };
            if !hollow {
                return (false, Cow::Borrowed(&[]));
            }
            if media.is_empty() {
                continue;
            }
            // One interior's media are borrowed; several are joined.
            list = if list.is_empty() {
                Cow::Borrowed(&media[..])
            } else {
                let mut v = list.into_owned();
                v.extend_from_slice(media);
                Cow::Owned(v)
            };
        }
        (true, list)
    }

    /// A path in `inside` with the media `list` crosses a surface of
    /// material `m`: both updated.
    pub fn cross(
        &self,
        m: &crate::world::Material,
        inside: &mut Interiors,
        list: &mut MediaList<'a>,
    ) {
        inside.cross(m);
        self.all_of(inside, list);
    }

    /// Every medium a ray in `interiors` passes through, the atmosphere's
    /// included, into `out` (emptied first; none inside a solid object).
    pub fn all_of(&self, interiors: &Interiors, out: &mut MediaList<'a>) {
        out.clear();
        let (hollow, list) = self.media_of(interiors);
        if hollow {
            out.extend_from_slice(&list);
            out.extend_from_slice(&self.atmosphere);
        }
    }
}

/// The media's coefficients at a point (per unit length).
#[derive(Clone, Copy, Default)]
pub(crate) struct Coefficients {
    pub extinction: Vec3,
    pub emission: Vec3,
    pub scattering: Vec3,
}

/// The density of `m` at world point `p`: the product of its density blocks'
/// colours (1 without any).
fn density(m: &MediaRef, p: Vec3, time: f64) -> Vec3 {
    if m.media.density.is_empty() {
        return Vec3::ONE;
    }
    let world = match m.space {
        Some(s) => s.at(time).inverse_point(p),
        None => p,
    };
    let local = m.media.transform.inverse_point(world);
    let mut d = Vec3::ONE;
    for pig in &m.media.density {
        d = d.mul_elem(eval_pigment(pig, local).rgb);
    }
    d
}

pub(crate) fn coefficients(list: &[MediaRef], p: Vec3, time: f64) -> Coefficients {
    let mut c = Coefficients::default();
    for m in list {
        let d = density(m, p, time);
        let md = m.media;
        c.extinction += d.mul_elem(md.absorption + md.scattering * md.extinction);
        c.emission += d.mul_elem(md.emission);
        c.scattering += d.mul_elem(md.scattering);
    }
    c
}

/// POV-Ray's scattering factor for the cosine `alpha` between the direction
/// to the light and the ray's direction, averaged over every medium.
pub(crate) fn phase(list: &[MediaRef], alpha: f64) -> f64 {
    let mut k = 0.0;
    for m in list {
        k += crate::phase::Phase::new(m.media.scattering_type, m.media.eccentricity)
            .pov_factor(alpha);
    }
    k / list.len().max(1) as f64
}

/// A light as media see it: its index, and the part of the ray it lights.
pub(crate) struct LitSpan {
    pub light: usize,
    pub s0: f64,
    pub s1: f64,
}

/// Where along `ray` (up to `depth`) each light that interacts with media
/// shines: a point (or parallel) light the whole segment, a spotlight the
/// part inside its falloff cone.
pub(crate) fn lit_spans(scene: &Scene, ray: &Ray, depth: f64) -> Vec<LitSpan> {
    let mut out = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        if l.shadowless || l.photons.media_interaction_off {
            continue;
        }
        let span = match l.kind {
            LightKind::Spot {
                point_at, falloff, ..
            } => cone_span(
                ray,
                l.position,
                (point_at - l.position).normalize(),
                falloff,
                depth,
            ),
            _ => Some((0.0, depth)),
        };
        if let Some((s0, s1)) = span {
            if s1 > s0 {
                out.push(LitSpan { light: i, s0, s1 });
            }
        }
    }
    out
}

/// The part of `ray` within `[0, depth]` inside the cone from `apex` along the
/// unit `axis` with half-angle `angle` degrees (the forward nappe only).
fn cone_span(ray: &Ray, apex: Vec3, axis: Vec3, angle: f64, depth: f64) -> Option<(f64, f64)> {
    let depth = depth.min(1e7);
    let cos2 = angle.to_radians().cos().powi(2);
    let d = ray.direction;
    let co = ray.origin - apex;
    let (dv, cv) = (d.dot(axis), co.dot(axis));
    // (d·v t + co·v)² − cos² |d t + co|² = 0, on the side where (p − apex)·v > 0.
    let a = dv * dv - cos2 * d.dot(d);
    let b = 2.0 * (dv * cv - cos2 * d.dot(co));
    let c = cv * cv - cos2 * co.dot(co);
    let inside = |t: f64| {
        let q = co + d * t;
        let along = q.dot(axis);
        along > 0.0 && along * along >= cos2 * q.dot(q)
    };
    let mut roots = Vec::with_capacity(4);
    roots.push(0.0);
    if a.abs() < 1e-12 {
        if b.abs() > 1e-12 {
            roots.push(-c / b);
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            roots.push((-b - s) / (2.0 * a));
            roots.push((-b + s) / (2.0 * a));
        }
    }
    roots.push(depth);
    roots.retain(|t| (0.0..=depth).contains(t));
    roots.sort_by(f64::total_cmp);
    // The lit stretch: from the first piece inside to the last.
    let (mut s0, mut s1) = (f64::INFINITY, f64::NEG_INFINITY);
    for w in roots.windows(2) {
        if w[1] - w[0] > 0.0 && inside(0.5 * (w[0] + w[1])) {
            s0 = s0.min(w[0]);
            s1 = s1.max(w[1]);
        }
    }
    (s1 > s0).then_some((s0, s1))
}

/// The light `i` brings to a point (after its shadow rays), and the unit
/// direction towards it.
pub(crate) type LightAt<'l> = dyn FnMut(usize, Vec3, &mut PathInfo) -> Option<(Vec3, Vec3)> + 'l;

/// The medium whose sampling settings a ray through `list` (not empty)
/// follows: the first with the most `intervals`, as POV-Ray picks it.
pub(crate) fn lead_media<'a>(list: &[MediaRef<'a>]) -> &'a Media {
    list.iter().fold(list[0].media, |a, m| {
        if m.media.intervals > a.intervals {
            m.media
        } else {
            a
        }
    })
}

/// What the media along `ray` over `[0, depth]` do: (light gathered,
/// transmittance). `light_at(i, p)` is the light `i` brings to point `p`
/// (after its shadow rays) and the unit direction towards it; `photons`, the
/// media photons that light every sample too.
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate(
    form: Method3,
    list: &[MediaRef],
    ray: &Ray,
    depth: f64,
    spans: &[LitSpan],
    photons: Option<&PovPhotonMap>,
    info: &mut PathInfo,
    light_at: &mut LightAt,
) -> (Vec3, Vec3) {
    if list.is_empty() || depth.is_nan() || depth <= 0.0 {
        return (Vec3::ZERO, Vec3::ONE);
    }
    let time = ray.time;
    // The sampling settings of the medium with the most intervals.
    let lead = lead_media(list);
    let threshold = list
        .iter()
        .map(|m| m.media.aa_threshold)
        .fold(f64::INFINITY, f64::min)
        .max(1e-12);
    let constant = list.iter().all(|m| m.media.density.is_empty());
    let scatters = list
        .iter()
        .any(|m| m.media.scattering.max_component() > 0.0);
    // Pieces along the ray: alternately unlit and lit.
    let mut starts: Vec<f64> = spans.iter().map(|s| s.s0.max(0.0)).collect();
    let mut ends: Vec<f64> = spans.iter().map(|s| s.s1.min(depth)).collect();
    starts.sort_by(f64::total_cmp);
    ends.sort_by(f64::total_cmp);
    let mut pieces: Vec<(f64, f64, bool)> = Vec::new();
    let mut at = 0.0;
    if scatters {
        for (s0, s1) in starts.iter().zip(&ends) {
            let s0 = s0.max(at);
            let s1 = s1.max(s0);
            if s0 > at {
                pieces.push((at, s0, false));
            }
            if s1 > s0 {
                pieces.push((s0, s1, true));
            }
            at = s1;
        }
    }
    if at < depth {
        pieces.push((at, depth, false));
    }
    let n = (lead.intervals as usize).max(pieces.iter().filter(|p| p.2).count());
    let ratio = lead.ratio.clamp(0.0, 1.0);
    let weights: f64 = pieces
        .iter()
        .map(|p| if p.2 { ratio } else { 1.0 - ratio })
        .sum();
    let mut intervals: Vec<(f64, f64, bool)> = Vec::new();
    for &(a, b, lit) in &pieces {
        let count = if pieces.len() == 1 {
            if !lit && constant {
                1
            } else {
                n
            }
        } else {
            let w = if lit { ratio } else { 1.0 - ratio };
            ((w / weights.max(1e-12)) * n as f64).floor() as usize + 1
        };
        let count = count.clamp(1, 10_000);
        for i in 0..count {
            let (u0, u1) = (i as f64 / count as f64, (i + 1) as f64 / count as f64);
            intervals.push((a + (b - a) * u0, a + (b - a) * u1, lit));
        }
    }
    let mut gathered = Vec3::ZERO;
    let mut od_total = Vec3::ZERO;
    for &(a, b, lit) in &intervals {
        let ds = b - a;
        if ds <= 0.0 {
            continue;
        }
        let mut sample = |f: f64, info: &mut PathInfo| -> (Vec3, Vec3) {
            let t = a + f.clamp(0.0, 1.0) * ds;
            let p = ray.at(t);
            let c = coefficients(list, p, time);
            let mut e = c.emission;
            if let Some(pm) = photons {
                if c.scattering.max_component() > 0.0 {
                    e += c
                        .scattering
                        .mul_elem(photon_light(pm, list, p, ray.direction));
                }
            }
            if lit && c.scattering.max_component() > 0.0 {
                for s in spans {
                    if t < s.s0 || t > s.s1 {
                        continue;
                    }
                    if let Some((dir, col)) = light_at(s.light, p, info) {
                        let k = phase(list, dir.dot(ray.direction));
                        e += c.scattering.mul_elem(col) * k;
                    }
                }
            }
            (e * ds, c.extinction * ds)
        };
        let (te, od, count) = match lead.method {
            1 | 2 => {
                // `samples` points (random, or stratified and shifted by up to
                // `jitter` of a stratum as POV-Ray shifts them), then, while
                // the variance of their mean is above the confidence test's
                // threshold for that many, one random point more, up to the
                // second `samples` value.
                let count = lead.samples_min.max(1) as usize;
                // The sums of the samples' light, its square and optical depth.
                let mut acc = [Vec3::ZERO; 3];
                let mut take = |f: f64, info: &mut PathInfo, acc: &mut [Vec3; 3]| {
                    let (c, o) = sample(f, info);
                    let e = c.mul_elem((o * (-f)).map(f64::exp));
                    acc[0] += e;
                    acc[1] += e.mul_elem(e);
                    acc[2] += o;
                };
                for j in 0..count {
                    let f = if lead.method == 1 {
                        info.rng.next_f64()
                    } else {
                        (j as f64 + 0.5) / count as f64
                            + info.rng.next_f64() * lead.jitter / count as f64
                    };
                    take(f, info, &mut acc);
                }
                let mut n = count;
                let max = (lead.samples_max as usize).min(100_000);
                if max > count {
                    let limits = variance_thresholds(max, lead.confidence, lead.variance);
                    while n <= max {
                        let k = 1.0 / n as f64;
                        let mean = acc[0] * k;
                        let va = (acc[1] * k - mean.mul_elem(mean)) * k;
                        let t = limits[n - 1];
                        if va.x < t && va.y < t && va.z < t {
                            break;
                        }
                        take(info.rng.next_f64(), info, &mut acc);
                        n += 1;
                    }
                }
                (acc[0], acc[2], n)
            }
            _ => {
                // N sub-intervals between N + 1 points, each pair refined, each
                // sub-interval's light attenuated by the depth before it.
                // POV-Ray 3.7's form: N = ⌊samples/2⌋ + 1 sub-intervals of
                // 1/(N+1) from the interval's start (so they stop 1/(N+1)
                // short of its end), each weighted 1/N. POV-Ray 3.8's: N =
                // ⌈samples/2⌉ sub-intervals across the whole interval, each
                // weighted by its width and averaged over its own depth.
                let pov37 = form == Method3::Pov37;
                let (count, dd) = if pov37 {
                    let n = ((lead.samples_min as usize) / 2 + 1).max(2);
                    (n, 1.0 / (n as f64 + 1.0))
                } else {
                    let n = (lead.samples_min as usize).div_ceil(2).max(1);
                    (n, 1.0 / n as f64)
                };
                let weight = 1.0 / count as f64;
                let jitter = lead.jitter;
                let jit = |info: &mut PathInfo| {
                    if jitter > 0.0 {
                        dd * jitter * (info.rng.next_f64() - 0.5)
                    } else {
                        0.0
                    }
                };
                let j0 = jit(info);
                let (mut c0, mut o0) = sample(j0, info);
                let (mut te, mut od) = (Vec3::ZERO, Vec3::ZERO);
                for j in 1..=count {
                    let f = j as f64 * dd;
                    // 3.8 ends exactly on the interval's end.
                    let jj = if j == count && !pov37 { 0.0 } else { jit(info) };
                    let (c1, o1) = sample(f + jj, info);
                    let (r, odr) = refine(
                        &mut sample,
                        info,
                        f - dd,
                        f,
                        (c0, o0),
                        (c1, o1),
                        lead.aa_level.max(1) - 1,
                        threshold,
                        jitter,
                    );
                    let x = odr * weight;
                    let mut light = (r * weight).mul_elem(od.map(|v| (-v).exp()));
                    if !pov37 {
                        light = light.mul_elem(x.map(|v| {
                            if v > 1e-9 {
                                (1.0 - (-v).exp()) / v
                            } else {
                                1.0 - 0.5 * v
                            }
                        }));
                    }
                    te += light;
                    od += x;
                    c0 = c1;
                    o0 = o1;
                }
                (te, od, 1)
            }
        };
        let s = count as f64;
        gathered += (te / s).mul_elem(od_total.map(|v| (-v).exp()));
        od_total += od / s;
    }
    (gathered, od_total.map(|v| (-v).exp()))
}

/// What the media photons around `p` scatter towards a viewer looking along
/// `dir`, per unit of scattering coefficient: each photon's power times the
/// phase factor between its direction and the view, over the gather ball's
/// volume `4/3 π r³` (POV-Ray's `ComputeMediaPhotons`).
fn photon_light(pm: &PovPhotonMap, list: &[MediaRef], p: Vec3, dir: Vec3) -> Vec3 {
    MEDIA_NEAR.with(|cell| {
        let mut near = cell.borrow_mut();
        let Some(r2) = pm.gather_media(p, &mut near) else {
            return Vec3::ZERO;
        };
        let photons = pm.media_map.photons();
        let mut sum = Vec3::ZERO;
        for &(_, i) in &near.found {
            let ph = &photons[i as usize];
            let k = phase(list, ph.incoming_dir().dot(dir));
            sum += Vec3::from(ph.flux()) * k;
        }
        sum * (3.0 / (4.0 * std::f64::consts::PI * r2 * r2.sqrt()))
    })
}

thread_local! {
    /// Each thread's buffer for gathering media photons.
    static MEDIA_NEAR: std::cell::RefCell<crate::photon_map::Nearest> =
        std::cell::RefCell::new(crate::photon_map::Nearest::default());
}

/// Methods 1 and 2's thresholds on the variance of a mean of `i + 1`
/// samples, for `max` samples at most (POV-Ray's confidence test: `variance`
/// scaled by the chi-square quantiles of `confidence`), cached per thread.
fn variance_thresholds(max: usize, confidence: f64, variance: f64) -> std::rc::Rc<[f64]> {
    type Key = (usize, u64, u64);
    thread_local! {
        static CACHE: std::cell::RefCell<rustc_hash::FxHashMap<Key, std::rc::Rc<[f64]>>> =
            std::cell::RefCell::new(rustc_hash::FxHashMap::default());
    }
    let key = (max, confidence.to_bits(), variance.to_bits());
    CACHE.with(|c| {
        c.borrow_mut()
            .entry(key)
            .or_insert_with(|| {
                let q = |dof: f64| crate::focal::chi2_upper_quantile(dof, confidence);
                let top = q((max - 1) as f64);
                let t = if top > 0.0 {
                    variance / top
                } else {
                    variance * 1e-10
                };
                (0..max).map(|i| t * q((i + 1) as f64)).collect()
            })
            .clone()
    })
}

/// Method 3's adaptive midpoint between samples `a` and `b` (fractions of the
/// interval) of values `ca` and `cb`: (light, optical depth) over the pair.
#[allow(clippy::too_many_arguments)]
fn refine(
    sample: &mut dyn FnMut(f64, &mut PathInfo) -> (Vec3, Vec3),
    info: &mut PathInfo,
    a: f64,
    b: f64,
    ca: (Vec3, Vec3),
    cb: (Vec3, Vec3),
    depth: u32,
    threshold: f64,
    jitter: f64,
) -> (Vec3, Vec3) {
    let mut m = 0.5 * (a + b);
    if jitter > 0.0 {
        m += jitter * (b - a) * (info.rng.next_f64() - 0.5);
    }
    let cm = sample(m, info);
    if depth == 0 {
        return ((ca.0 + cm.0 + cb.0) / 3.0, (ca.1 + cm.1 + cb.1) / 3.0);
    }
    let differ = |x: Vec3, y: Vec3| {
        let d = x - y;
        d.x.abs() + d.y.abs() + d.z.abs() > threshold
    };
    let left = if differ(ca.0, cm.0) {
        let (r, o) = refine(sample, info, a, m, ca, cm, depth - 1, threshold, jitter);
        (r * 0.5, o * 0.5)
    } else {
        (ca.0 / 3.0 + cm.0 / 6.0, ca.1 / 3.0 + cm.1 / 6.0)
    };
    let right = if differ(cm.0, cb.0) {
        let (r, o) = refine(sample, info, m, b, cm, cb, depth - 1, threshold, jitter);
        (r * 0.5, o * 0.5)
    } else {
        (cm.0 / 6.0 + cb.0 / 3.0, cm.1 / 6.0 + cb.1 / 3.0)
    };
    (left.0 + right.0, left.1 + right.1)
}

/// The transmittance of the media over `[0, length]` of a shadow ray from
/// `origin` along `dir`: `exp(−σt · length)` for constant media; for
/// patterned ones, the optical depth sampled as POV-Ray samples a shadow
/// ray's media. Its `intervals` equal pieces each take, by method 3 in
/// POV-Ray 3.7's form, `N = ⌊samples/2⌋ + 1` sub-intervals of `1/(N+1)` from
/// the piece's start, each the mean of its two ends and its midpoint (the
/// adaptive refinement never splits on a shadow ray: it gathers no light to
/// compare); by methods 1 and 2, `samples` points; in POV-Ray 3.8's form, the
/// midpoints of `⌈samples/2⌉` equal sub-intervals.
pub(crate) fn transmittance(
    form: Method3,
    list: &[MediaRef],
    origin: Vec3,
    dir: Vec3,
    length: f64,
    time: f64,
) -> Vec3 {
    if list.is_empty() || length.is_nan() || length <= 0.0 {
        return Vec3::ONE;
    }
    let constant = list.iter().all(|m| m.media.density.is_empty());
    let od = if constant {
        coefficients(list, origin, time).extinction * length
    } else {
        let lead = lead_media(list);
        let pieces = (lead.intervals.max(1) as usize).min(10_000);
        let samples = lead.samples_min.max(1) as usize;
        let ds = length / pieces as f64;
        // σt at fraction `f` of piece `k`.
        let at = |k: usize, f: f64| {
            coefficients(list, origin + dir * ((k as f64 + f) * ds), time).extinction
        };
        let mut sum = Vec3::ZERO;
        for k in 0..pieces {
            sum += match (lead.method, form) {
                (1 | 2, _) => {
                    let mut s = Vec3::ZERO;
                    for j in 0..samples {
                        s += at(k, (j as f64 + 0.5) / samples as f64);
                    }
                    s / samples as f64
                }
                (_, Method3::Pov37) => {
                    let n = (samples / 2 + 1).max(2);
                    let dd = 1.0 / (n as f64 + 1.0);
                    let mut s = Vec3::ZERO;
                    let mut a = at(k, 0.0);
                    for j in 1..=n {
                        let b = at(k, j as f64 * dd);
                        s += (a + at(k, (j as f64 - 0.5) * dd) + b) / 3.0;
                        a = b;
                    }
                    s / n as f64
                }
                (_, Method3::Exact) => {
                    let n = samples.div_ceil(2).max(1);
                    let mut s = Vec3::ZERO;
                    for j in 0..n {
                        s += at(k, (j as f64 + 0.5) / n as f64);
                    }
                    s / n as f64
                }
            };
        }
        sum * ds
    };
    od.map(|v| (-v).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn media(absorption: f64, scattering: f64) -> Media {
        Media {
            absorption: Vec3::splat(absorption),
            scattering: Vec3::splat(scattering),
            ..Media::default()
        }
    }

    /// A constant absorbing slab lets `exp(−σt d)` through, to 0.5 %, by the
    /// render's integration and by the shadow rays'.
    #[test]
    fn a_homogeneous_slab_transmits_exp_of_minus_sigma_d() {
        let m = media(0.7, 0.0);
        let space = TimedTransform::default();
        let list = [MediaRef::new(&m, Some(&space))];
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let mut info = PathInfo::default();
        for d in [0.1, 1.0, 3.0] {
            let (light, t) = integrate(
                Method3::Exact,
                &list,
                &ray,
                d,
                &[],
                None,
                &mut info,
                &mut |_, _, _| None,
            );
            let want = (-0.7f64 * d).exp();
            assert!(
                (t.x - want).abs() / want < 0.005,
                "d {d}: {} against {want}",
                t.x
            );
            assert_eq!(light, Vec3::ZERO);
            let s = transmittance(Method3::Exact, &list, Vec3::ZERO, Vec3::X, d, 0.0);
            assert!((s.x - want).abs() / want < 0.005, "shadow, d {d}: {}", s.x);
        }
    }

    /// POV-Ray 3.7's method 3 on a constant medium is its left Riemann sum:
    /// `Σ_{j<N} (c/N) exp(−j·σt·d/N)` with `N = ⌊samples/2⌋ + 1` and `c` the
    /// light scattered over the whole depth, and its transmittance is exact.
    #[test]
    fn povray_37s_method_3_is_its_riemann_sum() {
        let mut m = media(0.2, 0.3);
        m.samples_min = 40;
        let space = TimedTransform::default();
        let list = [MediaRef::new(&m, Some(&space))];
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        let mut info = PathInfo::default();
        let d = 4.0;
        let spans = [LitSpan {
            light: 0,
            s0: 0.0,
            s1: d,
        }];
        let (light, t) = integrate(
            Method3::Pov37,
            &list,
            &ray,
            d,
            &spans,
            None,
            &mut info,
            &mut |_, _, _| Some((Vec3::Y, Vec3::ONE)),
        );
        let n = 21;
        let x = 0.5 * d / n as f64;
        let want: f64 = (0..n)
            .map(|j| 0.3 * d / n as f64 * (-(j as f64) * x).exp())
            .sum();
        assert!((light.x - want).abs() < 1e-12, "{} against {want}", light.x);
        assert!((t.x - (-0.5f64 * d).exp()).abs() < 1e-12);
    }

    /// Single scattering of an isotropic medium lit evenly (a light of colour
    /// L everywhere, no shadows): the light gathered over a depth d is
    /// `σs L (1 − exp(−σt d)) / σt`, the closed form of `∫ σs L exp(−σt t) dt`,
    /// within 2 % (method 3's POV-Ray weighting is not exact), and its
    /// transmittance `exp(−σt d)`.
    #[test]
    fn isotropic_single_scattering_matches_its_closed_form() {
        for (absorption, scattering, d) in [(0.0, 0.05, 10.0), (0.2, 0.3, 4.0), (0.0, 1.0, 2.0)] {
            let mut m = media(absorption, scattering);
            m.samples_min = 40;
            let space = TimedTransform::default();
            let list = [MediaRef::new(&m, Some(&space))];
            let mut scene = Scene::default();
            scene.lights.push(luz_scene::Light::point(
                Vec3::new(0.0, 100.0, 0.0),
                Vec3::ONE,
            ));
            let ray = Ray::new(Vec3::ZERO, Vec3::X);
            let spans = lit_spans(&scene, &ray, d);
            let mut info = PathInfo::default();
            let (light, t) = integrate(
                Method3::Exact,
                &list,
                &ray,
                d,
                &spans,
                None,
                &mut info,
                &mut |_, _, _| Some((Vec3::Y, Vec3::ONE)),
            );
            let st = absorption + scattering;
            let want = scattering * (1.0 - (-st * d).exp()) / st;
            assert!(
                (light.x - want).abs() / want < 0.02,
                "σa {absorption} σs {scattering} d {d}: {} against {want}",
                light.x
            );
            assert!(((t.x - (-st * d).exp()) / (-st * d).exp()).abs() < 0.005);
        }
    }

    /// The spotlight's lit stretch of a ray across its cone.
    #[test]
    fn a_ray_across_a_spotlights_cone_is_lit_where_it_is_inside() {
        // Cone from (0, 10, 0) pointing down, half-angle 45°: at y = 0 it is
        // the disc of radius 10.
        let ray = Ray::new(Vec3::new(-20.0, 0.0, 0.0), Vec3::X);
        let (s0, s1) = cone_span(&ray, Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 45.0, 100.0).unwrap();
        assert!(
            (s0 - 10.0).abs() < 1e-9 && (s1 - 30.0).abs() < 1e-9,
            "{s0} {s1}"
        );
        // Above the apex it sees nothing.
        let up = Ray::new(Vec3::new(-20.0, 20.0, 0.0), Vec3::X);
        assert!(cone_span(&up, Vec3::new(0.0, 10.0, 0.0), -Vec3::Y, 45.0, 100.0).is_none());
    }

    /// Methods 1 and 2 take more samples while the variance of their mean is
    /// above POV-Ray's threshold (`samples 2, 64`, `variance`): an emitting,
    /// absorbing medium (each sample's light falls with its depth, so
    /// samples differ) estimated by method 1 over 4,000 rays has less than
    /// half the error of two samples per interval; a medium whose samples agree (no
    /// absorption) takes no more and stays exact. (One first sample has no
    /// variance, so `samples 1, N` never takes more, in POV-Ray too.)
    #[test]
    fn methods_1_and_2_take_samples_until_the_variance_is_small() {
        let (sigma, d) = (2.0f64, 1.0f64);
        let exact = (1.0 - (-sigma * d).exp()) / sigma;
        let rms = |method: u32, max: u32, absorption: f64| {
            let m = Media {
                absorption: Vec3::splat(absorption),
                emission: Vec3::ONE,
                method,
                samples_min: 2,
                samples_max: max,
                variance: 1e-6,
                ..Media::default()
            };
            let space = TimedTransform::default();
            let list = [MediaRef::new(&m, Some(&space))];
            let ray = Ray::new(Vec3::ZERO, Vec3::X);
            let want = if absorption > 0.0 { exact } else { d };
            let mut info = PathInfo {
                rng: crate::sampling::SampleRng::from_seed(7),
                ..PathInfo::default()
            };
            let mut sum = 0.0;
            for _ in 0..4000 {
                let (light, _) = integrate(
                    Method3::Exact,
                    &list,
                    &ray,
                    d,
                    &[],
                    None,
                    &mut info,
                    &mut |_, _, _| None,
                );
                sum += (light.x - want).powi(2);
            }
            (sum / 4000.0).sqrt()
        };
        let (fixed, adaptive) = (rms(1, 2, sigma), rms(1, 64, sigma));
        assert!(
            adaptive < 0.5 * fixed,
            "rms {adaptive} with more samples, {fixed} without"
        );
        // Method 2's extra samples are random too, as POV-Ray's are: they
        // move its (stratified, jitter-free) estimate.
        assert!(rms(2, 64, sigma) != rms(2, 2, sigma));
        assert!(rms(1, 64, 0.0) < 1e-12);
    }
}
