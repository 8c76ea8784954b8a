//! POV-Ray 3.7's radiosity (`global_settings { radiosity { } }`) for the classic
//! method: Ward's irradiance cache as POV-Ray computes it (its
//! `backend/lighting/radiosity.cpp`, read for this).
//!
//! - **A sample** at a point P with normal N averages the light `L` that
//!   `count · 0.5^d` rays bring back (at bounce depth `d`), their directions
//!   taken from a pool of cosine-weighted directions (a Halton sequence in bases
//!   2 and 3, Y along N) — so `L` is the cosine-weighted mean radiance over the
//!   hemisphere, in POV-Ray's colour units. A sample ray is shaded as POV-Ray
//!   shades one: emission, diffuse light from the light sources (area lights
//!   as points), radiosity again one bounce deeper while below
//!   `recursion_limit`, reflection and refraction; no highlights, no fog. The
//!   sample keeps the harmonic mean distance of what its rays met (clamped to
//!   `minimum_reuse`..`maximum_reuse` × the distance to the camera × 2^d), and
//!   the nearest distance and its direction.
//! - **Reuse.** A cached sample `i` serves a point P, N of the same depth when
//!   `D < r E` and `e = D / r + 2 √|1 − N·Nᵢ| < E` (D the distance, r its radius
//!   shortened towards the nearest hit when P lies that way, E the error bound:
//!   `(error_bound + max(0, 0.25 − w)) · 2^d`, w the weight of the ray that asks)
//!   and P is not behind it; its weight is `1 − e/E` (in the final render at
//!   depth 0, POV-Ray's smoother `1 − 2t²` / `2(1 − t)²`). The cached value is
//!   reused when `4 ΣW ≥ nearest_count` (2 and then 1 at deeper bounces); in the
//!   final render with `always_sample off`, whenever any sample is near.
//!   Otherwise a new sample is taken.
//! - **Pretrace.** Passes over the image at cell sizes from `pretrace_start` to
//!   `pretrace_end` of its larger side, halving, one camera ray per cell, with
//!   the error bound × `low_error_factor`, fill the cache. Then one pass over
//!   every pixel's centre with the final error bound takes the samples the final
//!   render would (POV-Ray's final render keeps those it takes); its colours are
//!   the picture where the render's own rays are those pixel-centre rays (the
//!   beauty view, up to 2 million pixels: `Whitted` keeps them by ray). The final
//!   render reads the cache, and a sample it must still take (between pixel
//!   centres, with antialiasing) is used there and not kept.
//! - **Shading.** At a hit, the gathered `A = brightness · ((1 − g) L + g grey(L))`
//!   (g = `gray_threshold`) adds `pigment · A · (1 − filter − transmit) · diffuse`
//!   per texture layer; `ambient` is left out in scenes of `#version 3.7` (POV-Ray
//!   3.7 drops it with radiosity on), kept in older ones.
//!
//! Deterministic on any thread count (POV-Ray's own cache is not): a pretrace pass
//! renders a fixed grid of image blocks (4 × 2; the first pass one block) in
//! parallel against the cache of the passes before, each block seeing the samples
//! it takes itself at once; after the pass they join the cache in block order. Directions start at a place in the pool picked from
//! the sample's position.

use std::cell::RefCell;

use luz_math::Vec3;
use luz_scene::PovRadiosity;

use crate::color::Rgb;

/// One cached sample.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Where it was taken.
    pub p: Vec3,
    /// The normal there.
    pub n: Vec3,
    /// Its reuse radius (the clamped harmonic mean distance).
    pub radius: f64,
    /// The nearest hit's distance.
    pub nearest: f64,
    /// The nearest hit's direction.
    pub nearest_dir: Vec3,
    /// The mean light its rays brought (POV-Ray's colour units).
    pub value: Rgb,
}

/// The samples of one bounce depth, found through a loose grid per size: a
/// sample whose box (`radius × reach` about it) has half-size in
/// (2^(k−1), 2^k] is listed in every cell of side 2^k its box touches (at most
/// 2 × 2 × 2), so a query looks in one cell per size class present.
#[derive(Default)]
struct Level {
    samples: Vec<Sample>,
    /// A sample is found within `radius × reach` of it (the box POV-Ray's octree
    /// files it in).
    reach: f64,
    cells: rustc_hash::FxHashMap<(i32, i64, i64, i64), Vec<Entry>>,
    /// The size classes that hold samples.
    classes: Vec<i32>,
}

impl Level {
    fn with_reach(reach: f64) -> Level {
        Level {
            reach,
            ..Level::default()
        }
    }

    fn class_of(r: f64) -> i32 {
        r.max(1e-12).log2().ceil() as i32
    }

    fn cell(v: f64, size: f64) -> i64 {
        (v / size).floor() as i64
    }

    fn push(&mut self, s: Sample) {
        let i = self.samples.len() as u32;
        let r = s.radius * self.reach;
        let k = Self::class_of(r);
        let size = 2f64.powi(k);
        let lo = s.p - Vec3::splat(r);
        let hi = s.p + Vec3::splat(r);
        for x in Self::cell(lo.x, size)..=Self::cell(hi.x, size) {
            for y in Self::cell(lo.y, size)..=Self::cell(hi.y, size) {
                for z in Self::cell(lo.z, size)..=Self::cell(hi.z, size) {
                    self.cells.entry((k, x, y, z)).or_default().push(Entry {
                        i,
                        v: [s.p.x as f32, s.p.y as f32, s.p.z as f32, s.radius as f32],
                    });
                }
            }
        }
        if let Err(at) = self.classes.binary_search(&k) {
            self.classes.insert(at, k);
        }
        self.samples.push(s);
    }

    /// Every sample whose box holds `p` (the box no larger than `limit` × its
    /// radius: the lookup's error bound, beyond which nothing is accepted).
    fn near(&self, p: Vec3, limit: f64, mut visit: impl FnMut(&Sample)) {
        let reach = self.reach.min(limit);
        let Some(&k0) = self.classes.first() else {
            return;
        };
        // The cells of the finest class; a coarser class's are these halved
        // (scaling by a power of two is exact, so this is the same floor).
        let size0 = 2f64.powi(k0);
        let base = [
            Self::cell(p.x, size0),
            Self::cell(p.y, size0),
            Self::cell(p.z, size0),
        ];
        let p32 = [p.x as f32, p.y as f32, p.z as f32];
        let reach32 = reach as f32;
        let limit32 = limit as f32;
        let slack = 1e-4 * (p.x.abs().max(p.y.abs()).max(p.z.abs()) as f32) + 1e-6;
        for &k in &self.classes {
            let shift = (k - k0) as u32;
            let key = (k, base[0] >> shift, base[1] >> shift, base[2] >> shift);
            if let Some(list) = self.cells.get(&key) {
                for e in list {
                    // In single precision with a margin well above its rounding:
                    // only a first test, the exact one follows.
                    let r = e.v[3] * reach32 * (1.0 + 1e-4) + slack;
                    // The lookup takes nothing past `radius × limit` either.
                    let round = e.v[3] * limit32 * (1.0 + 1e-4) + slack;
                    if !within(p32, &e.v, r, round) {
                        continue;
                    }
                    let c = &self.samples[e.i as usize];
                    let r = c.radius * reach;
                    let q = p - c.p;
                    if q.x.abs() <= r && q.y.abs() <= r && q.z.abs() <= r {
                        visit(c);
                    }
                }
            }
        }
    }
}

/// A sample as a cell lists it: its centre and radius in single precision
/// (`[x, y, z, r]`), for a first test that does not touch the sample itself,
/// and its index.
#[derive(Clone, Copy)]
#[repr(C)]
struct Entry {
    v: [f32; 4],
    i: u32,
}

/// Whether `p` lies within `r` of the centre `v[..3]` on every axis and within
/// `round` of it: the lookups' first test, four lanes at once where SSE is
/// there (always, on x86-64).
#[inline(always)]
fn within(p: [f32; 3], v: &[f32; 4], r: f32, round: f32) -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm_add_ps, _mm_add_ss, _mm_and_ps, _mm_castsi128_ps, _mm_cmpgt_ps, _mm_cvtss_f32,
            _mm_loadu_ps, _mm_movehl_ps, _mm_movemask_ps, _mm_mul_ps, _mm_set1_epi32, _mm_set1_ps,
            _mm_setr_ps, _mm_shuffle_ps, _mm_sub_ps,
        };
        // SAFETY: SSE and SSE2 are part of every x86-64 target; `v` is four
        // f32s, read unaligned.
        unsafe {
            let c = _mm_loadu_ps(v.as_ptr());
            let q = _mm_setr_ps(p[0], p[1], p[2], v[3]);
            let d = _mm_sub_ps(q, c);
            let abs = _mm_and_ps(d, _mm_castsi128_ps(_mm_set1_epi32(0x7fff_ffff)));
            // The fourth lane is |r − r| = 0: never past.
            if _mm_movemask_ps(_mm_cmpgt_ps(abs, _mm_set1_ps(r))) != 0 {
                return false;
            }
            // The squared distance: the lanes' sum (the fourth is 0).
            let sq = _mm_mul_ps(d, d);
            let pair = _mm_add_ps(sq, _mm_movehl_ps(sq, sq));
            let sum = _mm_add_ss(pair, _mm_shuffle_ps::<0b01>(pair, pair));
            _mm_cvtss_f32(sum) <= round * round
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let d = [p[0] - v[0], p[1] - v[1], p[2] - v[2]];
        d.iter().all(|x| x.abs() <= r) && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= round * round
    }
}

/// A pretrace block's own samples of one depth.
type Local = Level;

thread_local! {
    /// During a pretrace block: the samples it has taken so far, per depth.
    static LOCAL: RefCell<Option<Vec<Local>>> = const { RefCell::new(None) };
}

/// The irradiance cache of a render.
pub struct Cache {
    /// The scene's settings.
    pub settings: PovRadiosity,
    /// The camera's location (reuse radii scale with the distance to it).
    pub eye: Vec3,
    /// The pool of cosine-weighted directions, Y up.
    pub directions: Vec<Vec3>,
    levels: Vec<Level>,
    /// True while the pretrace runs (lower error bound, samples kept).
    pub pretrace: bool,
    reuse: (f64, f64),
}

/// What a lookup found, or the new sample it needs.
pub enum Lookup {
    /// Reuse this light.
    Reuse(Rgb),
    /// Take a new sample; blend it with what was found.
    Gather {
        /// The weighted mean of the samples found.
        partial: Rgb,
        /// Their summed weight.
        weight: f64,
    },
}

impl Cache {
    /// An empty cache for `settings`, seen from `eye`.
    pub fn new(settings: PovRadiosity, eye: Vec3) -> Cache {
        let pool = settings.pool.max(settings.count).max(1) as usize;
        let directions = (1..=pool as u64)
            .map(|n| {
                let r = radical_inverse(n, 2).sqrt();
                let phi = std::f64::consts::TAU * radical_inverse(n, 3);
                Vec3::new(r * phi.cos(), (1.0 - r * r).max(0.0).sqrt(), r * phi.sin())
            })
            .collect();
        let mut c = Cache {
            reuse: settings.reuse(),
            settings,
            eye,
            directions,
            levels: Vec::new(),
            pretrace: false,
        };
        c.levels = (0..c.settings.recursion_limit as usize)
            .map(|d| Level::with_reach(c.reach(d)))
            .collect();
        c
    }

    /// Samples cached, over every depth.
    pub fn len(&self) -> usize {
        self.levels.iter().map(|l| l.samples.len()).sum()
    }

    /// How far from a depth-`d` sample, in units of its radius, lookups find it:
    /// the box POV-Ray's octree files it in, `error_bound · 2^d / k` (k = 1 at
    /// the first bounce, 8 deeper), and half as much again for the octree node
    /// being up to twice the box.
    fn reach(&self, d: usize) -> f64 {
        let k = if d == 0 { 1.0 } else { 8.0 };
        2.0 * self.settings.error_bound * 2f64.powi(d as i32) / k
    }

    /// The cache as bytes (luz's own format, not POV-Ray's `.rca`): a header
    /// with the settings it was made with, then each depth's samples.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = b"LUZRCA1\n".to_vec();
        b.extend_from_slice(&settings_key(&self.settings).to_le_bytes());
        b.extend_from_slice(&(self.levels.len() as u32).to_le_bytes());
        for level in &self.levels {
            b.extend_from_slice(&(level.samples.len() as u64).to_le_bytes());
            for s in &level.samples {
                for v in [
                    s.p.x,
                    s.p.y,
                    s.p.z,
                    s.n.x,
                    s.n.y,
                    s.n.z,
                    s.radius,
                    s.nearest,
                    s.nearest_dir.x,
                    s.nearest_dir.y,
                    s.nearest_dir.z,
                    s.value.r,
                    s.value.g,
                    s.value.b,
                ] {
                    b.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        b
    }

    /// Add the samples of a cache file made by [`Cache::to_bytes`] with the same
    /// radiosity settings; an error says why a file does not fit.
    pub fn load(&mut self, bytes: &[u8]) -> Result<usize, String> {
        let mut at = 0usize;
        let mut take = |n: usize| -> Result<&[u8], String> {
            let s = bytes
                .get(at..at + n)
                .ok_or_else(|| "the file ends early".to_string())?;
            at += n;
            Ok(s)
        };
        if take(8)? != b"LUZRCA1\n" {
            return Err("not a luz radiosity cache".into());
        }
        let key = u64::from_le_bytes(take(8)?.try_into().expect("8"));
        if key != settings_key(&self.settings) {
            return Err("it was made with other radiosity settings".into());
        }
        let depths = u32::from_le_bytes(take(4)?.try_into().expect("4")) as usize;
        if depths != self.levels.len() {
            return Err("it was made with another recursion_limit".into());
        }
        let mut loaded = Vec::new();
        for _ in 0..depths {
            let n = u64::from_le_bytes(take(8)?.try_into().expect("8")) as usize;
            if n > bytes.len() / 112 {
                return Err("its sample count is larger than the file".into());
            }
            let mut samples = Vec::with_capacity(n);
            for _ in 0..n {
                let raw = take(14 * 8)?;
                let v: Vec<f64> = raw
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().expect("8")))
                    .collect();
                if !v.iter().all(|x| x.is_finite()) || v[6] <= 0.0 {
                    return Err("it holds a sample that is not finite".into());
                }
                samples.push(Sample {
                    p: Vec3::new(v[0], v[1], v[2]),
                    n: Vec3::new(v[3], v[4], v[5]),
                    radius: v[6],
                    nearest: v[7],
                    nearest_dir: Vec3::new(v[8], v[9], v[10]),
                    value: Rgb::new(v[11], v[12], v[13]),
                });
            }
            loaded.push(samples);
        }
        let total = loaded.iter().map(Vec::len).sum();
        self.merge(vec![loaded]);
        Ok(total)
    }

    /// Samples cached at each depth.
    pub fn per_depth(&self) -> Vec<usize> {
        self.levels.iter().map(|l| l.samples.len()).collect()
    }

    /// True when nothing is cached.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rays a new sample at depth `d` takes.
    pub fn rays(&self, d: u32) -> usize {
        let n = (f64::from(self.settings.count) * 0.5f64.powi(d as i32)) as usize;
        n.max(5).min(self.directions.len())
    }

    /// The cached light at `p` (normal `n`, depth `d`) asked by a ray of weight `w`.
    pub fn lookup(&self, p: Vec3, n: Vec3, d: u32, w: f64) -> Lookup {
        let s = &self.settings;
        let scale = 2f64.powi(d as i32);
        let eb = if self.pretrace {
            s.error_bound * s.low_error_factor
        } else {
            s.error_bound
        };
        let e_max = (eb + (0.25 - w).max(0.0)) * scale;
        let smooth = !self.pretrace && d == 0;
        let (mut sum, mut total) = (Rgb::BLACK, 0.0);
        let mut visit = |c: &Sample| {
            let delta = p - c.p;
            let d2 = delta.dot(delta);
            let reach = c.radius * e_max;
            if d2 >= reach * reach {
                return;
            }
            let dist = d2.sqrt();
            let mut r = c.radius;
            let mut front = 1.0;
            if dist > 1e-6 {
                let u = delta / dist;
                let cos = c.nearest_dir.dot(u);
                if cos > 0.0 {
                    r = cos * c.nearest + (1.0 - cos) * c.radius;
                }
                let m = n + c.n;
                let ml = m.length();
                front = if ml > 0.0 { u.dot(m) / ml } else { 0.0 };
            }
            if dist >= r * e_max {
                return;
            }
            let err = dist / r + 2.0 * (1.0 - n.dot(c.n)).abs().sqrt();
            if err >= e_max || front <= -0.05 {
                return;
            }
            let t = err / e_max;
            let mut wt = if smooth {
                if t < 0.5 {
                    1.0 - 2.0 * t * t
                } else {
                    2.0 * (1.0 - t) * (1.0 - t)
                }
            } else {
                1.0 - t
            };
            if front <= 0.0 {
                wt *= 1.0 + 20.0 * front;
            }
            if wt > 0.001 {
                sum += c.value * wt;
                total += wt;
            }
        };
        if let Some(level) = self.levels.get(d as usize) {
            level.near(p, e_max, &mut visit);
        }
        LOCAL.with(|l| {
            if let Some(layers) = l.borrow().as_ref() {
                if let Some(layer) = layers.get(d as usize) {
                    layer.near(p, e_max, &mut visit);
                }
            }
        });
        let partial = if total > 0.0 { sum / total } else { Rgb::BLACK };
        let need = match d {
            0 => f64::from(s.nearest_count),
            1 => f64::from(s.nearest_count.min(2)),
            _ => 1.0,
        };
        if 4.0 * total >= need || (!self.pretrace && !s.always_sample && total > 0.0) {
            Lookup::Reuse(partial)
        } else {
            Lookup::Gather {
                partial,
                weight: total,
            }
        }
    }

    /// The sample's reuse radius from its rays' harmonic mean distance.
    pub fn radius(&self, p: Vec3, d: u32, harmonic: f64) -> f64 {
        let scale = 2f64.powi(d as i32) * (p - self.eye).length();
        harmonic.clamp(self.reuse.0 * scale, self.reuse.1 * scale)
    }

    /// Keep a new sample in the block's own samples (inside [`Cache::block`];
    /// elsewhere it is not kept).
    pub fn keep(&self, d: u32, sample: Sample) {
        LOCAL.with(|l| {
            if let Some(layers) = l.borrow_mut().as_mut() {
                if let Some(layer) = layers.get_mut(d as usize) {
                    layer.push(sample);
                }
            }
        });
    }

    /// Run `f` as one pretrace block: the samples it keeps are returned, per depth.
    pub fn block(&self, f: impl FnOnce()) -> Vec<Vec<Sample>> {
        let layers = (0..self.levels.len())
            .map(|d| Local::with_reach(self.reach(d)))
            .collect();
        LOCAL.with(|l| *l.borrow_mut() = Some(layers));
        f();
        LOCAL
            .with(|l| l.borrow_mut().take())
            .unwrap_or_default()
            .into_iter()
            .map(|l| l.samples)
            .collect()
    }

    /// Add blocks' samples (in block order) to the cache.
    pub fn merge(&mut self, blocks: Vec<Vec<Vec<Sample>>>) {
        for b in blocks {
            for (level, samples) in self.levels.iter_mut().zip(b) {
                for s in samples {
                    level.push(s);
                }
            }
        }
    }

    /// POV-Ray's grey (`0.297 R + 0.589 G + 0.114 B`) of `c`.
    pub fn grey(c: Rgb) -> f64 {
        0.297 * c.r + 0.589 * c.g + 0.114 * c.b
    }

    /// The light a hit adds per unit of `pigment × diffuse`: brightness and
    /// `gray_threshold` applied to the gathered `l`.
    pub fn ambient(&self, l: Rgb) -> Rgb {
        let g = self.settings.gray_threshold;
        let grey = Self::grey(l);
        (l * (1.0 - g) + Rgb::new(grey, grey, grey) * g) * self.settings.brightness
    }

    /// The pretrace's passes: cell sizes in pixels, from the first to the last.
    pub fn pretrace_cells(&self, width: u32, height: u32) -> Vec<f64> {
        let m = f64::from(width.max(height));
        let start = m * self.settings.pretrace_start;
        let end = (m * self.settings.pretrace_end).max(1.0);
        let steps = if start > end {
            ((start / end).log2() + 1.0 - 1e-10).floor() as usize + 1
        } else {
            1
        };
        (0..steps.min(251))
            .map(|p| (start * 0.5f64.powi(p as i32)).max(end))
            .collect()
    }
}

/// A fingerprint of the settings a cache depends on.
fn settings_key(s: &PovRadiosity) -> u64 {
    let mut h = 0x5EED_u64;
    for v in [
        f64::from(s.count),
        f64::from(s.pool),
        s.error_bound,
        f64::from(s.recursion_limit),
        s.minimum_reuse.unwrap_or(-1.0),
        s.maximum_reuse.unwrap_or(-1.0),
        s.adc_bailout,
        s.brightness,
        s.max_sample.unwrap_or(-1.0),
        f64::from(u8::from(s.normal)),
    ] {
        h = crate::sampling::mix64(h ^ v.to_bits());
    }
    h
}

/// The radical inverse of `n` in base `b` (Halton's sequence).
fn radical_inverse(mut n: u64, b: u64) -> f64 {
    let (mut inv, mut f) = (0.0, 1.0 / b as f64);
    while n > 0 {
        inv += (n % b) as f64 * f;
        n /= b;
        f /= b as f64;
    }
    inv
}

/// POV-Ray's frame about a normal: sample direction `v` (Y up) turned so that Y
/// lies along `n`.
pub fn to_normal(n: Vec3, v: Vec3) -> Vec3 {
    if n.y > 0.999 {
        return v;
    }
    if n.y < -0.999 {
        return -v;
    }
    let off = if n.z.abs() > 0.9 {
        Vec3::new(0.0, 1.0, 0.0)
    } else {
        Vec3::new(0.0, 0.0, 1.0)
    };
    let x = n.cross(off).normalize();
    let z = x.cross(n).normalize();
    x * v.x + n * v.y + z * v.z
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direction pool is cosine-distributed: the mean of cos θ over it is
    /// 2/3, and the share within θ < α is sin² α.
    #[test]
    fn the_direction_pool_is_cosine_weighted() {
        let c = Cache::new(PovRadiosity::default(), Vec3::ZERO);
        assert_eq!(c.directions.len(), 1600);
        let mean: f64 = c.directions.iter().map(|d| d.y).sum::<f64>() / 1600.0;
        assert!((mean - 2.0 / 3.0).abs() < 0.005, "{mean}");
        for deg in [30.0f64, 60.0] {
            let a = deg.to_radians();
            let share = c.directions.iter().filter(|d| d.y > a.cos()).count() as f64 / 1600.0;
            assert!((share - a.sin().powi(2)).abs() < 0.01, "{deg}: {share}");
        }
        for n in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.6, -0.8, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
        ] {
            for v in c.directions.iter().take(50) {
                let d = to_normal(n, *v);
                assert!((d.length() - 1.0).abs() < 1e-9);
                assert!((d.dot(n) - v.y).abs() < 1e-9);
            }
        }
    }

    /// POV-Ray's pretrace passes: 0.08 to 0.04 of 320 gives cells of 25.6 and
    /// 12.8 pixels; down to 0.005, five passes.
    #[test]
    fn pretrace_passes_halve_from_start_to_end() {
        let c = Cache::new(PovRadiosity::default(), Vec3::ZERO);
        assert_eq!(c.pretrace_cells(320, 240), vec![25.6, 12.8]);
        let fine = Cache::new(
            PovRadiosity {
                pretrace_end: 0.005,
                ..PovRadiosity::default()
            },
            Vec3::ZERO,
        );
        assert_eq!(fine.pretrace_cells(320, 240).len(), 5);
    }

    /// A cache written to bytes loads back into a cache of the same settings, and
    /// is refused by one of other settings.
    #[test]
    fn a_cache_file_loads_back() {
        let mut c = Cache::new(PovRadiosity::default(), Vec3::ZERO);
        let s = Sample {
            p: Vec3::new(1.0, 2.0, 3.0),
            n: Vec3::new(0.0, 1.0, 0.0),
            radius: 0.5,
            nearest: 0.25,
            nearest_dir: Vec3::new(0.0, 1.0, 0.0),
            value: Rgb::new(0.1, 0.2, 0.3),
        };
        c.merge(vec![vec![vec![s], vec![s, s]]]);
        let bytes = c.to_bytes();
        let mut d = Cache::new(PovRadiosity::default(), Vec3::ZERO);
        assert_eq!(d.load(&bytes), Ok(3));
        assert_eq!(d.per_depth(), vec![1, 2]);
        assert_eq!(d.to_bytes(), bytes);
        let mut other = Cache::new(
            PovRadiosity {
                count: 99,
                ..PovRadiosity::default()
            },
            Vec3::ZERO,
        );
        assert!(other.load(&bytes).is_err());
        assert!(d.load(&bytes[..bytes.len() - 3]).is_err());
    }

    /// A sample is reused near it, not behind it or far away, and its weight falls
    /// with distance and with the normal's turn.
    #[test]
    fn lookups_follow_the_error_bound() {
        let mut c = Cache::new(PovRadiosity::default(), Vec3::new(0.0, 0.0, -10.0));
        let s = Sample {
            p: Vec3::ZERO,
            n: Vec3::new(0.0, 1.0, 0.0),
            radius: 1.0,
            nearest: 1.0,
            nearest_dir: Vec3::new(0.0, 1.0, 0.0),
            value: Rgb::new(0.5, 0.5, 0.5),
        };
        c.merge(vec![vec![vec![s; 5]]]);
        let up = Vec3::new(0.0, 1.0, 0.0);
        assert!(
            matches!(c.lookup(Vec3::new(0.2, 0.0, 0.0), up, 0, 1.0), Lookup::Reuse(v) if (v.r - 0.5).abs() < 1e-12)
        );
        // Farther than radius × error bound: nothing near, a new sample.
        assert!(matches!(
            c.lookup(Vec3::new(2.0, 0.0, 0.0), up, 0, 1.0),
            Lookup::Gather { weight, .. } if weight == 0.0
        ));
        // A surface turned by 90 degrees: 2 √1 = 2 > 1.8.
        assert!(matches!(
            c.lookup(Vec3::new(0.2, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0, 1.0),
            Lookup::Gather { weight, .. } if weight == 0.0
        ));
    }
}
