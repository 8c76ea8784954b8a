//! The progressive driver of the physically based methods: passes of samples
//! over the whole film (1, 1, 2, 4, … up to 32 per pixel at a time), each
//! sample splatted into the pixels around it through the reconstruction filter
//! (Mitsuba's film: `Σ w·L / Σ w`). Tiles splat into buffers of their own,
//! merged in tile order after each pass, so the image is the same bytes on any
//! number of threads; an [`Accumulation`] after a whole pass is a checkpoint, and
//! rendering on from it gives the same bytes as never stopping.
//!
//! Film positions are the pixel's Owen-scrambled Sobol points (2D dimension 0),
//! moments in the shutter 1D dimension 1, points on the lens (focal blur, a thin
//! lens of the camera's `aperture` and `focal_point`) 2D dimension 2.
//!
//! `--noise T` stops sampling a pixel once the estimated relative standard error
//! of its mean luminance, `√(s²/n) / max(mean, 10⁻³)`, falls below T (after at
//! least 16 samples); other pixels go on to `--spp`.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use luz_math::Ray;
use luz_scene::Scene;
use rayon::prelude::*;

use crate::color::Rgb;
use crate::focal::Lens;
use crate::integrator::{Integrator, PathInfo, RayStats, SOBOL_PATH_DIMENSIONS, SOBOL_PATH_START};
use crate::render::{camera_direction, Film};
use crate::sampling::{mix64, PixelFilter, SampleRng};
use crate::sobol::SobolSampler;

const TILE: u32 = 32;
/// Largest pass, in samples per pixel.
const MAX_PASS: u32 = 32;
/// Samples a pixel takes before `--noise` may stop it.
const MIN_ADAPTIVE: u32 = 16;
const MAGIC: &[u8; 8] = b"LUZCKPT1";

/// Settings of a progressive render.
#[derive(Clone, Copy, Debug)]
pub struct ProgressiveSettings {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Reconstruction filter.
    pub filter: PixelFilter,
    /// `--noise`: relative error at which a pixel stops.
    pub noise: Option<f64>,
    /// Keep auxiliary channels (albedo, normal, depth).
    pub aux: bool,
    /// Identifies scene and settings: a checkpoint only resumes the render it came from.
    pub fingerprint: u64,
    /// Stop, as an interrupt would, once this many passes are done in this run
    /// (`--stop-after-passes`: batch queues that give a render a budget, and tests).
    pub stop_after_passes: Option<u32>,
}

/// The state of a progressive render after whole passes: sums per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Accumulation {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Samples per pixel asked for.
    pub spp: u32,
    /// Samples of every still active pixel done so far.
    pub samples_done: u32,
    /// The render it belongs to.
    pub fingerprint: u64,
    /// Splatted `Σ w·L` (rgb) and `Σ w`, per pixel.
    sum: Vec<[f64; 4]>,
    /// The pixel's own samples: count, `Σ Y`, `Σ Y²` (luminance).
    moments: Vec<[f64; 3]>,
    /// Σ albedo (rgb), Σ normal (xyz), Σ depth, and hits, per pixel (when asked for).
    aux: Vec<[f64; 8]>,
    /// Pixels still sampled.
    active: Vec<bool>,
}

/// Auxiliary channels of a progressive render, for a denoiser (box-filtered
/// means of each pixel's own samples).
#[derive(Clone, Debug, Default)]
pub struct AuxImages {
    /// Reflectance at the first hit.
    pub albedo: Vec<[f32; 3]>,
    /// Shading normal at the first hit (world space, components in [−1, 1]).
    pub normal: Vec<[f32; 3]>,
    /// Distance to the first hit (world units; 0 where nothing was hit).
    pub depth: Vec<[f32; 3]>,
}

impl Accumulation {
    /// Nothing rendered yet.
    pub fn new(s: &ProgressiveSettings) -> Accumulation {
        let n = (s.width as usize) * (s.height as usize);
        Accumulation {
            width: s.width,
            height: s.height,
            spp: s.spp,
            samples_done: 0,
            fingerprint: s.fingerprint,
            sum: vec![[0.0; 4]; n],
            moments: vec![[0.0; 3]; n],
            aux: if s.aux { vec![[0.0; 8]; n] } else { Vec::new() },
            active: vec![true; n],
        }
    }

    /// True when every pixel has all its samples (or met `--noise`).
    pub fn finished(&self) -> bool {
        self.samples_done >= self.spp || !self.active.iter().any(|&a| a)
    }

    /// The image so far: linear RGB, top row first.
    pub fn image(&self) -> Vec<[f32; 3]> {
        self.sum
            .iter()
            .map(|s| {
                // Filters with negative lobes can leave the weight near zero.
                if s[3] > 1e-9 {
                    crate::render::to_f32(luz_math::Vec3::new(
                        s[0] / s[3],
                        s[1] / s[3],
                        s[2] / s[3],
                    ))
                } else {
                    [0.0; 3]
                }
            })
            .collect()
    }

    /// Samples each pixel took.
    pub fn sample_counts(&self) -> Vec<u32> {
        self.moments.iter().map(|m| m[0] as u32).collect()
    }

    /// The auxiliary channels, when they were kept.
    pub fn aux_images(&self) -> Option<AuxImages> {
        if self.aux.is_empty() {
            return None;
        }
        let mut out = AuxImages::default();
        for (a, m) in self.aux.iter().zip(&self.moments) {
            let n = m[0].max(1.0);
            let h = a[7].max(1.0);
            out.albedo
                .push([(a[0] / n) as f32, (a[1] / n) as f32, (a[2] / n) as f32]);
            out.normal
                .push([(a[3] / h) as f32, (a[4] / h) as f32, (a[5] / h) as f32]);
            out.depth.push([(a[6] / h) as f32; 3]);
        }
        Some(out)
    }

    /// The checkpoint file's bytes (little-endian, every sum kept bit for bit).
    pub fn to_bytes(&self) -> Vec<u8> {
        let n = self.sum.len();
        let mut b = Vec::with_capacity(48 + n * (32 + 24 + 1) + self.aux.len() * 64);
        b.extend_from_slice(MAGIC);
        for v in [self.width, self.height, self.spp, self.samples_done] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        b.push(u8::from(!self.aux.is_empty()));
        for s in &self.sum {
            for v in s {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        for m in &self.moments {
            for v in m {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        for a in &self.aux {
            for v in a {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b.extend(self.active.iter().map(|&a| u8::from(a)));
        let sum = crate::tiles::checksum(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Read a checkpoint written by [`Accumulation::to_bytes`] for the render
    /// `expected` describes; a damaged file, or one of another render (scene,
    /// size, samples, auxiliary channels), is an error.
    pub fn from_bytes(b: &[u8], expected: &ProgressiveSettings) -> Result<Accumulation, String> {
        let bad = || "not a luz checkpoint, or a damaged one".to_string();
        if b.len() < 41 || &b[..8] != MAGIC {
            return Err(bad());
        }
        let (body, tail) = b.split_at(b.len() - 8);
        if u64::from_le_bytes(tail.try_into().map_err(|_| bad())?) != crate::tiles::checksum(body) {
            return Err(bad());
        }
        let b = body;
        let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap());
        let (width, height, spp, samples_done) = (u32_at(8), u32_at(12), u32_at(16), u32_at(20));
        let fingerprint = u64::from_le_bytes(b[24..32].try_into().unwrap());
        let has_aux = b[32] == 1;
        if fingerprint != expected.fingerprint
            || (width, height, spp) != (expected.width, expected.height, expected.spp)
            || has_aux != expected.aux
            || samples_done > spp
        {
            return Err(
                "it belongs to another render (the scene file or the settings differ)".into(),
            );
        }
        let n = (width as usize)
            .checked_mul(height as usize)
            .ok_or_else(bad)?;
        let per_pixel = 32 + 24 + if has_aux { 64 } else { 0 } + 1;
        let need = n
            .checked_mul(per_pixel)
            .and_then(|v| v.checked_add(33))
            .ok_or_else(bad)?;
        if b.len() != need {
            return Err(bad());
        }
        let mut at = 33;
        let mut f = || {
            let v = f64::from_le_bytes(b[at..at + 8].try_into().unwrap());
            at += 8;
            v
        };
        let sum = (0..n).map(|_| [f(), f(), f(), f()]).collect();
        let moments = (0..n).map(|_| [f(), f(), f()]).collect();
        let aux = if has_aux {
            (0..n)
                .map(|_| [f(), f(), f(), f(), f(), f(), f(), f()])
                .collect()
        } else {
            Vec::new()
        };
        let start = need - n;
        let active = b[start..].iter().map(|&v| v == 1).collect();
        Ok(Accumulation {
            width,
            height,
            spp,
            samples_done,
            fingerprint,
            sum,
            moments,
            aux,
            active,
        })
    }
}

/// A reconstruction filter tabulated over its radius (Mitsuba precomputes its
/// filters the same way): linear interpolation between 1024 values, within
/// 10⁻⁶ of the filter for the smooth ones.
struct FilterTable {
    values: Vec<f64>,
    scale: f64,
    boxed: bool,
}

impl FilterTable {
    const SIZE: usize = 1024;

    fn new(f: PixelFilter) -> FilterTable {
        let r = f.radius();
        let values = (0..=Self::SIZE + 1)
            .map(|i| f.eval((i as f64 / Self::SIZE as f64 * r).min(r)))
            .collect();
        FilterTable {
            values,
            scale: Self::SIZE as f64 / r,
            boxed: f == PixelFilter::Box,
        }
    }

    #[inline]
    fn eval(&self, x: f64) -> f64 {
        let a = x.abs() * self.scale;
        if self.boxed {
            // The box's step stays a step.
            return f64::from(u8::from(a <= Self::SIZE as f64));
        }
        let i = a as usize;
        if i >= Self::SIZE {
            return 0.0;
        }
        let t = a - i as f64;
        self.values[i] * (1.0 - t) + self.values[i + 1] * t
    }
}

/// One tile's splats during a pass.
struct TileResult {
    /// Region covered (with the filter's apron), clipped to the film.
    x0: u32,
    y0: u32,
    w: u32,
    sum: Vec<[f64; 4]>,
    /// Per own pixel (tile order): samples, Σ Y, Σ Y², aux sums.
    own: Vec<([f64; 3], [f64; 8])>,
    stats: RayStats,
}

/// Render passes until `spp` samples per pixel (or `--noise`), starting from
/// `state` (a checkpoint, or [`Accumulation::new`]). `progress(done, total)`
/// counts samples; `after_pass` sees the state after each whole pass (where the
/// CLI saves a checkpoint now and then, so that even a killed render keeps its
/// work); `cancel` stops after the pass in flight is abandoned (the state
/// returned is the last whole pass). Returns the film and the state.
pub fn render_progressive(
    scene: &Scene,
    integrator: &dyn Integrator,
    s: &ProgressiveSettings,
    mut state: Accumulation,
    cancel: &AtomicBool,
    progress: &(dyn Fn(u64, u64) + Sync),
    after_pass: &mut dyn FnMut(&Accumulation),
) -> (Film, Accumulation) {
    let (w, h) = (s.width, s.height);
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let radius = s.filter.radius();
    let filter = FilterTable::new(s.filter);
    let apron = radius.ceil() as u32;
    let total = u64::from(w) * u64::from(h) * u64::from(s.spp);
    let done = AtomicU64::new(state.moments.iter().map(|m| m[0] as u64).sum());
    let shutter = scene.camera.shutter.filter(|t| t.1 > t.0);
    let still = scene.camera.shutter.map_or(0.0, |t| t.0);
    // Focal blur: a thin lens of the camera's aperture and focal distance.
    let lens = Lens::new(&scene.camera);
    let mut stats = RayStats::default();
    let mut complete = true;
    let mut passes = 0u32;
    while !state.finished() {
        if s.stop_after_passes.is_some_and(|n| passes >= n) {
            complete = false;
            break;
        }
        passes += 1;
        let start = state.samples_done;
        let end = (start + start.clamp(1, MAX_PASS)).min(s.spp);
        let st = &state;
        let results: Vec<Option<TileResult>> = (0..tiles_x * tiles_y)
            .into_par_iter()
            .map(|t| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let (tx, ty) = (t % tiles_x, t / tiles_x);
                let (px0, py0) = (tx * TILE, ty * TILE);
                let (px1, py1) = ((px0 + TILE).min(w), (py0 + TILE).min(h));
                let x0 = px0.saturating_sub(apron);
                let y0 = py0.saturating_sub(apron);
                let x1 = (px1 + apron).min(w);
                let y1 = (py1 + apron).min(h);
                let bw = x1 - x0;
                let mut r = TileResult {
                    x0,
                    y0,
                    w: bw,
                    sum: vec![[0.0; 4]; (bw * (y1 - y0)) as usize],
                    own: Vec::with_capacity(((px1 - px0) * (py1 - py0)) as usize),
                    stats: RayStats::default(),
                };
                for y in py0..py1 {
                    for x in px0..px1 {
                        // A stop abandons the pass at once (its samples would be uneven).
                        if cancel.load(Ordering::Relaxed) {
                            return None;
                        }
                        let i = (y * w + x) as usize;
                        let mut own = ([0.0; 3], [0.0; 8]);
                        if st.active[i] {
                            let sampler = SobolSampler::for_pixel(x, y, 0xF117E5, s.spp);
                            let film_dim = sampler.dimension_2d(0);
                            let lens_dim = sampler.dimension_2d(2);
                            let path_dims: [_; SOBOL_PATH_DIMENSIONS as usize] =
                                std::array::from_fn(|d| {
                                    sampler.dimension_2d(SOBOL_PATH_START + d as u32)
                                });
                            for k in start..end {
                                let q = film_dim.get(k);
                                let (fx, fy) = (x as f64 + q[0], y as f64 + q[1]);
                                let time = match shutter {
                                    Some((open, close)) => {
                                        open + (close - open) * sampler.stratified_1d(k, 1)
                                    }
                                    None => still,
                                };
                                // A mesh camera: sample k takes the pixel's ray k (of
                                // those it casts, in turn); none, and the sample is black.
                                let cast = match &scene.camera.mesh {
                                    Some(m) => crate::render::camera_ray_number(
                                        scene,
                                        w,
                                        h,
                                        fx,
                                        fy,
                                        k % m.traced_rays().max(1),
                                    ),
                                    None => Some(camera_direction(scene, w, h, fx, fy)),
                                };
                                let (origin, d) =
                                    cast.unwrap_or((luz_math::Vec3::ZERO, luz_math::Vec3::Z));
                                let ray = match &lens {
                                    None => Ray::at_time(origin, d.normalize(), time),
                                    Some(lens) => {
                                        let (offset, dir) = lens.thin_lens(d, lens_dim.get(k));
                                        Ray::at_time(origin + offset, dir, time)
                                    }
                                };
                                let mut info = PathInfo {
                                    sobol: Some((path_dims, k)),
                                    dimension: 0,
                                    rng: SampleRng::from_seed(mix64(
                                        (u64::from(y) << 32 | u64::from(x))
                                            ^ mix64(u64::from(k) ^ 0x9A7B),
                                    )),
                                    ..PathInfo::default()
                                };
                                let mut l = if cast.is_some() {
                                    integrator.li(&ray, &mut r.stats, &mut info)
                                } else {
                                    Rgb::BLACK
                                };
                                if !l.is_finite() {
                                    r.stats.dropped += 1;
                                    l = Rgb::BLACK;
                                }
                                let yl = l.luminance();
                                own.0[0] += 1.0;
                                own.0[1] += yl;
                                own.0[2] += yl * yl;
                                if s.aux && cast.is_some() {
                                    let mut aux_stats = RayStats::default();
                                    if let Some(a) = integrator.first_surface(&ray, &mut aux_stats)
                                    {
                                        own.1[0] += a.albedo.r;
                                        own.1[1] += a.albedo.g;
                                        own.1[2] += a.albedo.b;
                                        own.1[3] += a.normal.x;
                                        own.1[4] += a.normal.y;
                                        own.1[5] += a.normal.z;
                                        own.1[6] += a.depth;
                                        own.1[7] += 1.0;
                                    }
                                }
                                // Splat into every pixel whose centre is within the filter's radius.
                                let lo_x = ((fx - 0.5 - radius).ceil().max(x0 as f64)) as u32;
                                let hi_x =
                                    ((fx - 0.5 + radius).floor().min((x1 - 1) as f64)) as u32;
                                let lo_y = ((fy - 0.5 - radius).ceil().max(y0 as f64)) as u32;
                                let hi_y =
                                    ((fy - 0.5 + radius).floor().min((y1 - 1) as f64)) as u32;
                                // The filter is separable: its weights along each axis, once.
                                let mut wx = [0.0f64; 8];
                                for (j, px) in (lo_x..=hi_x).enumerate().take(8) {
                                    wx[j] = filter.eval(px as f64 + 0.5 - fx);
                                }
                                for py in lo_y..=hi_y {
                                    let wy = filter.eval(py as f64 + 0.5 - fy);
                                    if wy == 0.0 {
                                        continue;
                                    }
                                    let row = ((py - y0) * bw) as usize;
                                    for (j, px) in (lo_x..=hi_x).enumerate().take(8) {
                                        let wgt = wy * wx[j];
                                        if wgt == 0.0 {
                                            continue;
                                        }
                                        let c = &mut r.sum[row + (px - x0) as usize];
                                        c[0] += wgt * l.r;
                                        c[1] += wgt * l.g;
                                        c[2] += wgt * l.b;
                                        c[3] += wgt;
                                    }
                                }
                            }
                            let n = done.fetch_add(u64::from(end - start), Ordering::Relaxed);
                            if x == px1 - 1 {
                                progress(n + u64::from(end - start), total);
                            }
                        }
                        r.own.push(own);
                    }
                }
                Some(r)
            })
            .collect();
        if results.iter().any(Option::is_none) {
            complete = false;
            break;
        }
        // Merge in tile order: the same sums in the same order on any thread count.
        for (t, r) in results.into_iter().enumerate() {
            let r = r.expect("checked above");
            stats.add(&r.stats);
            let rows = r.sum.len() as u32 / r.w.max(1);
            for row in 0..rows {
                for col in 0..r.w {
                    let src = r.sum[(row * r.w + col) as usize];
                    let dst = &mut state.sum[((r.y0 + row) * w + r.x0 + col) as usize];
                    for c in 0..4 {
                        dst[c] += src[c];
                    }
                }
            }
            let t = t as u32;
            let (px0, py0) = ((t % tiles_x) * TILE, (t / tiles_x) * TILE);
            let pw = (px0 + TILE).min(w) - px0;
            for (k, (m, a)) in r.own.iter().enumerate() {
                let (x, y) = (px0 + k as u32 % pw, py0 + k as u32 / pw);
                let i = (y * w + x) as usize;
                for (dst, src) in state.moments[i].iter_mut().zip(m) {
                    *dst += src;
                }
                if s.aux {
                    for (dst, src) in state.aux[i].iter_mut().zip(a) {
                        *dst += src;
                    }
                }
            }
        }
        state.samples_done = end;
        if let Some(t) = s.noise {
            for (a, m) in state.active.iter_mut().zip(&state.moments) {
                let n = m[0];
                if *a && n >= f64::from(MIN_ADAPTIVE) {
                    let mean = m[1] / n;
                    let var = ((m[2] - n * mean * mean) / (n - 1.0)).max(0.0);
                    if (var / n).sqrt() / mean.max(1e-3) < t {
                        *a = false;
                    }
                }
            }
        }
        after_pass(&state);
    }
    let film = Film {
        width: w,
        height: h,
        pixels: state.image(),
        complete: complete && state.finished(),
        stats,
    };
    (film, state)
}
