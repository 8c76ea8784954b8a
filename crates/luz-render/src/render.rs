//! The render driver: camera rays through the film, antialiasing (none, and
//! POV-Ray's adaptive methods 1 and 2), 32×32 tiles rendered in parallel by
//! rayon, progress and cancellation. Every sample is a pure function of the
//! scene, the settings and its film position, so the image is the same on any
//! number of threads.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use luz_math::{Ray, Vec3};
use luz_scene::{Projection, Scene};
use rayon::prelude::*;

use crate::focal::Lens;
use crate::integrator::{Integrator, PathInfo, RayStats, StopReason, TracerOptions};
use crate::sampling::{film_seed, mix64, PixelFilter, SampleRng};
use crate::sobol::SobolSampler;
use crate::texture::eval_pigment;
pub use crate::tiles::TileStore;
use crate::world::{RayKind, World};

/// Antialiasing as POV-Ray does it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Antialias {
    /// `+A` threshold on the colour distance.
    pub threshold: f64,
    /// `+AM`: 1 (supersample pixels that differ from neighbours) or 2 (adaptive recursive).
    pub method: u8,
    /// `+R` depth.
    pub depth: u32,
    /// Jitter amount (0 with `-J`).
    pub jitter: f64,
}

impl Default for Antialias {
    fn default() -> Self {
        Antialias {
            threshold: 0.3,
            method: 1,
            depth: 3,
            jitter: 1.0,
        }
    }
}

/// What to write into the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum View {
    /// The rendered image.
    #[default]
    Beauty,
    /// Surface normals as colours (`(n + 1) / 2`).
    Normal,
    /// Distance to the first hit, near white to far black.
    Depth,
    /// The pigment colour at the first hit, unlit.
    Albedo,
    /// How deep the recursion went (the stop rules made visible).
    RayDepth,
    /// Traversal cost of the camera ray (nodes visited plus primitives tested) as a heat map.
    Cost,
    /// Rays each pixel took (camera rays of antialiasing and focal blur, and shadow
    /// rays, which adaptive area lights multiply) as a heat map.
    Samples,
}

/// Settings of one render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Antialiasing; `None`: one ray through each pixel centre.
    pub antialias: Option<Antialias>,
    /// Tracer options.
    pub tracer: TracerOptions,
    /// What to render.
    pub view: View,
    /// Camera samples per pixel without POV-Ray's antialiasing (`--spp`), placed in
    /// a Latin hypercube over the filter's support.
    pub spp: u32,
    /// Reconstruction filter for those samples.
    pub filter: PixelFilter,
}

/// A finished (or interrupted) render.
#[derive(Debug)]
pub struct Film {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Linear RGB, row-major, top row first.
    pub pixels: Vec<[f32; 3]>,
    /// False when the render was interrupted (unfinished tiles are black).
    pub complete: bool,
    /// Ray counts.
    pub stats: RayStats,
}

const TILE: u32 = 32;

/// Render `scene` (prepared as `world`). `progress(done, total)` is called as
/// pixels finish; setting `cancel` stops the render after the tiles in flight.
pub fn render(
    scene: &Scene,
    world: &World,
    integrator: &dyn Integrator,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Film {
    let mut store = TileStore::default();
    render_resumable(
        scene, world, integrator, settings, cancel, progress, &mut store,
    )
}

/// [`render`], taking the tiles `store` holds as done and leaving in it every
/// tile finished (the checkpoint of an interrupted render). A tile in flight
/// when `cancel` is set is dropped: the stop may have cut its rays short.
pub fn render_resumable(
    scene: &Scene,
    world: &World,
    integrator: &dyn Integrator,
    settings: &RenderSettings,
    cancel: &AtomicBool,
    progress: &(dyn Fn(usize, usize) + Sync),
    store: &mut TileStore,
) -> Film {
    store.next = 0;
    let store = std::cell::RefCell::new(store);
    let run_tiles = |tiles_x: u32,
                     tiles_y: u32,
                     w: u32,
                     h: u32,
                     cancel: &AtomicBool,
                     f: &(dyn Fn(u32, u32, &mut RayStats) -> Vec3 + Sync)| {
        let saved = store.borrow_mut().take_next();
        let (out, stats, all, tiles) = run_tiles(tiles_x, tiles_y, w, h, cancel, saved, f);
        store.borrow_mut().put_back(tiles);
        (out, stats, all)
    };
    let (w, h) = (settings.width, settings.height);
    let ctx = Context {
        scene,
        world,
        tracer: integrator,
        settings,
        lens: Lens::new(&scene.camera),
        still_time: scene.camera.shutter.map_or(0.0, |s| s.0),
        shutter: scene
            .camera
            .shutter
            .filter(|s| s.1 > s.0)
            .map(|s| (s.0, s.1, scene.camera.shutter_samples.max(1))),
    };
    let total = (w as usize) * (h as usize);
    let done = AtomicUsize::new(0);
    let tiles_x = w.div_ceil(TILE);
    let tiles_y = h.div_ceil(TILE);
    let mut pixels = vec![[0.0f32; 3]; total];
    let mut stats = RayStats::default();
    let mut complete = true;

    // The samples view renders the image and keeps, per pixel, the rays it took.
    let beauty = matches!(settings.view, View::Beauty | View::Samples);
    let counting = settings.view == View::Samples;
    let counted = |st: &mut RayStats, f: &dyn Fn(&mut RayStats) -> Vec3| -> Vec3 {
        if counting {
            let before = st.camera + st.shadow;
            f(st);
            Vec3::splat((st.camera + st.shadow - before) as f64)
        } else {
            f(st)
        }
    };
    match settings.antialias {
        Some(aa) if aa.method == 1 && beauty => {
            // Pass 1: every pixel centre. Pass 2: which pixels differ from a neighbour.
            // Pass 3: supersample those.
            let (centres, s1, ok1) = run_tiles(tiles_x, tiles_y, w, h, cancel, &|x, y, st| {
                let c = counted(st, &|st| ctx.sample(x as f64 + 0.5, y as f64 + 0.5, st));
                done.fetch_add(1, Ordering::Relaxed);
                progress(done.load(Ordering::Relaxed) / 2, total);
                c
            });
            stats.add(&s1);
            complete &= ok1;
            let mut flag = vec![false; if complete { total } else { 0 }];
            let enc: Vec<Vec3> = if !complete {
                // Interrupted: no supersampling pass follows.
                Vec::new()
            } else if counting {
                // Flag the pixels the image would flag: trace the centres' colours again.
                let (colours, _, _) = run_tiles(tiles_x, tiles_y, w, h, cancel, &|x, y, st| {
                    ctx.sample(x as f64 + 0.5, y as f64 + 0.5, st)
                });
                colours.par_iter().map(|c| aa_encode(*c)).collect()
            } else {
                centres.par_iter().map(|c| aa_encode(*c)).collect()
            };
            for y in 0..if complete { h as usize } else { 0 } {
                for x in 0..w as usize {
                    let i = y * w as usize + x;
                    if x > 0 && distance(enc[i], enc[i - 1]) >= aa.threshold {
                        flag[i] = true;
                        flag[i - 1] = true;
                    }
                    if y > 0 && distance(enc[i], enc[i - w as usize]) >= aa.threshold {
                        flag[i] = true;
                        flag[i - w as usize] = true;
                    }
                }
            }
            let (out, s2, ok2) = if complete {
                run_tiles(tiles_x, tiles_y, w, h, cancel, &|x, y, st| {
                    let i = (y * w + x) as usize;
                    let c = centres[i];
                    let r = if flag[i] {
                        let r = counted(st, &|st| ctx.supersample(x, y, c, &aa, st));
                        if counting {
                            c + r
                        } else {
                            r
                        }
                    } else {
                        c
                    };
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(n / 2, total);
                    r
                })
            } else {
                (centres.clone(), RayStats::default(), false)
            };
            stats.add(&s2);
            complete &= ok2;
            for (p, c) in pixels.iter_mut().zip(out) {
                *p = to_f32(c);
            }
        }
        Some(aa) if aa.method == 2 && beauty => {
            // Corners of all pixels, then adaptive subdivision per pixel.
            let cw = w + 1;
            let ch = h + 1;
            let corner_pass = |f: &(dyn Fn(u32, u32, &mut RayStats) -> Vec3 + Sync)| {
                run_tiles(cw.div_ceil(TILE), ch.div_ceil(TILE), cw, ch, cancel, f)
            };
            let (corners, s1, ok1) = corner_pass(&|x, y, st| ctx.sample(x as f64, y as f64, st));
            stats.add(&s1);
            complete &= ok1;
            // The samples view also needs the rays each corner took (a second pass: the
            // subdivision below needs the corners' colours).
            let corner_rays = if counting {
                corner_pass(&|x, y, st| counted(st, &|st| ctx.sample(x as f64, y as f64, st))).0
            } else {
                Vec::new()
            };
            // What the image shows of the four corners of pixel (x, y): colours, or in
            // the samples view their rays, each corner shared by four pixels.
            let corner_mean = |x: u32, y: u32| {
                let from = if counting { &corner_rays } else { &corners };
                let g = |dx: u32, dy: u32| from[((y + dy) * cw + x + dx) as usize];
                (g(0, 0) + g(1, 0) + g(0, 1) + g(1, 1)) / 4.0
            };
            let (out, s2, ok2) = if complete {
                run_tiles(tiles_x, tiles_y, w, h, cancel, &|x, y, st| {
                    let g = |dx: u32, dy: u32| corners[((y + dy) * cw + x + dx) as usize];
                    let cell = [g(0, 0), g(1, 0), g(0, 1), g(1, 1)];
                    let inner = counted(st, &|st| {
                        ctx.subdivide(
                            x as f64 + 0.5,
                            y as f64 + 0.5,
                            0.5,
                            cell,
                            aa.depth.saturating_sub(1),
                            &aa,
                            st,
                        )
                    });
                    let r = if counting {
                        inner + corner_mean(x, y)
                    } else {
                        inner
                    };
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(n, total);
                    r
                })
            } else {
                // Interrupted while tracing corners: keep what was traced (corner means).
                let mut v = Vec::with_capacity(total);
                for y in 0..h {
                    for x in 0..w {
                        v.push(corner_mean(x, y));
                    }
                }
                (v, RayStats::default(), false)
            };
            stats.add(&s2);
            complete &= ok2;
            for (p, c) in pixels.iter_mut().zip(out) {
                *p = to_f32(c);
            }
        }
        _ => {
            let (out, s, ok) = run_tiles(tiles_x, tiles_y, w, h, cancel, &|x, y, st| {
                let c = match settings.view {
                    View::Beauty | View::Samples => counted(st, &|st| {
                        if settings.spp > 1 || settings.filter != PixelFilter::Box {
                            ctx.filtered_pixel(x, y, st)
                        } else {
                            ctx.sample(x as f64 + 0.5, y as f64 + 0.5, st)
                        }
                    }),
                    v => ctx.debug_view(v, x as f64 + 0.5, y as f64 + 0.5, st),
                };
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(n, total);
                c
            });
            stats.add(&s);
            complete &= ok;
            if settings.view == View::Cost {
                // Normalise to the most expensive pixel; black (cheap) to yellow-white (costly).
                let most = out.iter().map(|c| c.x).fold(0.0f64, f64::max).max(1.0);
                for (p, c) in pixels.iter_mut().zip(out) {
                    *p = to_f32(heat(c.x / most));
                }
            } else if settings.view == View::Depth {
                // Normalise distances to the farthest hit.
                let far = out
                    .iter()
                    .map(|c| c.x)
                    .filter(|d| d.is_finite())
                    .fold(0.0f64, f64::max);
                for (p, c) in pixels.iter_mut().zip(out) {
                    let v = if c.x.is_finite() && far > 0.0 {
                        1.0 - 0.9 * c.x / far
                    } else {
                        0.0
                    };
                    *p = [v as f32; 3];
                }
            } else {
                for (p, c) in pixels.iter_mut().zip(out) {
                    *p = to_f32(c);
                }
            }
        }
    }
    if counting {
        // Normalise to the pixel that took most rays; black (few) to yellow-white (many).
        let most = pixels.iter().map(|c| c[0]).fold(0.0f32, f32::max).max(1.0);
        for p in &mut pixels {
            *p = to_f32(heat(f64::from(p[0] / most)));
        }
    }
    Film {
        width: w,
        height: h,
        pixels,
        complete,
        stats,
    }
}

/// A camera sample's radiance, or black (and counted) when it is not a finite
/// number: one NaN would spoil its pixel's average, and no output can hold it.
fn finite_or_dropped(c: Vec3, st: &mut RayStats) -> Vec3 {
    if c.x.is_finite() && c.y.is_finite() && c.z.is_finite() {
        c
    } else {
        st.dropped += 1;
        Vec3::ZERO
    }
}

/// A pixel in `f32`: values beyond its range clamp to its largest finite value
/// (a light of 1e300 makes them), so outputs hold only finite numbers.
pub(crate) fn to_f32(c: Vec3) -> [f32; 3] {
    let f = |v: f64| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32
        }
    };
    [f(c.x), f(c.y), f(c.z)]
}

/// POV-Ray compares colours after encoding with its antialiasing gamma 2.5.
fn aa_encode(c: Vec3) -> Vec3 {
    c.map(|v| v.clamp(0.0, 1.0).powf(1.0 / 2.5))
}

fn distance(a: Vec3, b: Vec3) -> f64 {
    (a - b).abs().x + (a - b).abs().y + (a - b).abs().z
}

/// Run `f` on every pixel of a `w`×`h` grid in tiles, in parallel, but for the
/// tiles `saved` already holds; returns the values in row-major order, the
/// summed statistics of the tiles computed, whether all tiles are there, and
/// the tiles (to keep for a continuation).
#[allow(clippy::type_complexity)]
fn run_tiles(
    tiles_x: u32,
    tiles_y: u32,
    w: u32,
    h: u32,
    cancel: &AtomicBool,
    saved: Vec<Option<Vec<Vec3>>>,
    f: &(dyn Fn(u32, u32, &mut RayStats) -> Vec3 + Sync),
) -> (Vec<Vec3>, RayStats, bool, Vec<Option<Vec<Vec3>>>) {
    let count = (tiles_x * tiles_y) as usize;
    let mut saved = saved;
    saved.resize(count, None);
    let results: Vec<Option<(Vec<Vec3>, RayStats)>> = saved
        .into_par_iter()
        .enumerate()
        .map(|(t, old)| {
            if let Some(v) = old {
                return Some((v, RayStats::default()));
            }
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let t = t as u32;
            let (tx, ty) = (t % tiles_x, t / tiles_x);
            let (x0, y0) = (tx * TILE, ty * TILE);
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut st = RayStats::default();
            let mut v = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            crate::accel::take_work();
            for y in y0..y1 {
                for x in x0..x1 {
                    v.push(f(x, y, &mut st));
                }
            }
            let (nodes, primitives) = crate::accel::take_work();
            st.nodes += nodes;
            st.primitives += primitives;
            // Stopped while it ran: its rays may have been cut short.
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            Some((v, st))
        })
        .collect();
    let mut out = vec![Vec3::ZERO; (w * h) as usize];
    let mut stats = RayStats::default();
    let mut all = true;
    let mut tiles = Vec::with_capacity(count);
    for (t, r) in results.into_iter().enumerate() {
        let Some((v, st)) = r else {
            all = false;
            tiles.push(None);
            continue;
        };
        stats.add(&st);
        let t = t as u32;
        let (tx, ty) = (t % tiles_x, t / tiles_x);
        let (x0, y0) = (tx * TILE, ty * TILE);
        let x1 = (x0 + TILE).min(w);
        let mut k = 0;
        for y in y0..(y0 + TILE).min(h) {
            for x in x0..x1 {
                out[(y * w + x) as usize] = v[k];
                k += 1;
            }
        }
        tiles.push(Some(v));
    }
    (out, stats, all, tiles)
}

struct Context<'a> {
    scene: &'a Scene,
    world: &'a World,
    tracer: &'a dyn Integrator,
    settings: &'a RenderSettings,
    lens: Option<Lens>,
    /// The moment of every ray when the shutter is not open for a while.
    still_time: f64,
    /// Shutter opening and closing times and moments per camera sample.
    shutter: Option<(f64, f64, u32)>,
}

impl Context<'_> {
    /// The camera ray through film position `(fx, fy)` in pixels (0,0 = top left corner).
    fn camera_ray(&self, fx: f64, fy: f64, time: f64) -> Ray {
        let (origin, d) = self.camera_direction(fx, fy);
        Ray::at_time(origin, d.normalize(), time)
    }

    /// The moment of focal-blur ray `k` of a camera sample at `(fx, fy)` while the
    /// shutter is open (Owen-scrambled van der Corput: however many rays the
    /// variance test lets through, the first 2^j are stratified over the shutter).
    fn moment(&self, fx: f64, fy: f64, k: u32) -> f64 {
        match self.shutter {
            Some((open, close, _)) => {
                let u = SobolSampler::new(film_seed(fx, fy, 0x71AE), 1).progressive_1d(k, 0);
                open + (close - open) * u
            }
            None => self.still_time,
        }
    }

    /// The unnormalised direction through film position `(fx, fy)` and the ray's
    /// origin (the eye, or the film point for an orthographic camera).
    fn camera_direction(&self, fx: f64, fy: f64) -> (Vec3, Vec3) {
        camera_direction(
            self.scene,
            self.settings.width,
            self.settings.height,
            fx,
            fy,
        )
    }

    /// A camera sample at film position `(fx, fy)`: one ray, or with focal blur
    /// many; while the shutter is open, the mean over `shutter_samples` moments
    /// stratified over it (focal blur gives each of its rays a moment instead).
    fn sample(&self, fx: f64, fy: f64, st: &mut RayStats) -> Vec3 {
        if let Some(lens) = &self.lens {
            return self.focal_sample(lens, fx, fy, None, st);
        }
        match self.shutter {
            None => self.ray_sample(fx, fy, self.still_time, 0, st),
            Some((open, close, n)) => {
                // One moment in each n-th of the shutter.
                let moments = SobolSampler::new(film_seed(fx, fy, 0x71AF), n);
                let mut sum = Vec3::ZERO;
                for k in 0..n {
                    let time = open + (close - open) * moments.stratified_1d(k, 0);
                    sum += self.ray_sample(fx, fy, time, k, st);
                }
                sum / n as f64
            }
        }
    }

    /// One camera ray at `time`; `k` picks the random stream of its area lights.
    /// A mesh camera's pixel is the mean of its rays (those it casts; none: black).
    fn ray_sample(&self, fx: f64, fy: f64, time: f64, k: u32, st: &mut RayStats) -> Vec3 {
        if self.scene.camera.mesh.is_some() {
            return self.mesh_sample(fx, fy, time, k, st);
        }
        if !camera_ray_exists(
            self.scene,
            self.settings.width,
            self.settings.height,
            fx,
            fy,
        ) {
            return Vec3::ZERO;
        }
        let ray = self.camera_ray(fx, fy, time);
        let mut info = PathInfo {
            rng: SampleRng::for_film(fx, fy, k),
            ..PathInfo::default()
        };
        finite_or_dropped(Vec3::from(self.tracer.li(&ray, st, &mut info)), st)
    }

    /// [`Context::ray_sample`] for a mesh camera: the mean of the rays it casts
    /// from the pixel's faces (POV-Ray's `rays_per_pixel`), black without any.
    fn mesh_sample(&self, fx: f64, fy: f64, time: f64, k: u32, st: &mut RayStats) -> Vec3 {
        let rays = self
            .scene
            .camera
            .mesh
            .as_ref()
            .map_or(1, |m| m.traced_rays());
        let (w, h) = (self.settings.width, self.settings.height);
        let (mut sum, mut n) = (Vec3::ZERO, 0u32);
        for r in 0..rays {
            let Some((origin, d)) = camera_ray_number(self.scene, w, h, fx, fy, r) else {
                continue;
            };
            let ray = Ray::at_time(origin, d.normalize(), time);
            let mut info = PathInfo {
                rng: SampleRng::for_film(fx, fy, k.wrapping_add(r.wrapping_mul(0x9E37_79B9))),
                ..PathInfo::default()
            };
            sum += finite_or_dropped(Vec3::from(self.tracer.li(&ray, st, &mut info)), st);
            n += 1;
        }
        if n == 0 {
            Vec3::ZERO
        } else {
            sum / f64::from(n)
        }
    }

    /// `spp` camera samples over the filter's support around pixel `(x, y)`, placed
    /// by Owen-scrambled Sobol points (film position as one 2D dimension), each with
    /// a moment of its own in the shutter (one per n-th of it), weighted by the filter: `Σ w L / Σ w` (each
    /// pixel samples its own support, so tiles stay independent and the image
    /// deterministic).
    fn filtered_pixel(&self, x: u32, y: u32, st: &mut RayStats) -> Vec3 {
        let f = self.settings.filter;
        let r = f.radius();
        let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
        let n = self.settings.spp.max(1);
        let sampler = SobolSampler::for_pixel(x, y, 0xF117E5, n);
        let (mut sum, mut wsum) = (Vec3::ZERO, 0.0);
        for k in 0..n {
            let q = sampler.get_2d(k, 0);
            let (dx, dy) = ((q[0] * 2.0 - 1.0) * r, (q[1] * 2.0 - 1.0) * r);
            let w = f.eval(dx) * f.eval(dy);
            if w == 0.0 {
                continue;
            }
            let (sx, sy) = (cx + dx, cy + dy);
            let c = match (self.shutter, &self.lens) {
                (None, _) => self.sample(sx, sy, st),
                (Some((open, close, _)), lens) => {
                    let time = open + (close - open) * sampler.stratified_1d(k, 1);
                    match lens {
                        Some(lens) => self.focal_sample(lens, sx, sy, Some(time), st),
                        None => self.ray_sample(sx, sy, time, 0, st),
                    }
                }
            };
            sum += c * w;
            wsum += w;
        }
        if wsum.abs() > 1e-12 {
            sum / wsum
        } else {
            self.sample(cx, cy, st)
        }
    }

    /// A pixel sample with focal blur (see [`crate::focal`]): camera rays from points
    /// of the aperture, each at a random place in the pixel, in batches until the
    /// variance of their mean passes the confidence test. While the shutter is open
    /// each ray has its own moment, unless `time` fixes one.
    fn focal_sample(
        &self,
        lens: &Lens,
        fx: f64,
        fy: f64,
        time: Option<f64>,
        st: &mut RayStats,
    ) -> Vec3 {
        let mut rng = SampleRng::for_film(fx, fy, 0xF0CA1);
        let (mut s1, mut s2) = (Vec3::ZERO, Vec3::ZERO);
        let mut n = 0usize;
        let mut level = 0usize;
        let most = lens.grid.len();
        loop {
            let batch = lens.batch(level);
            level += 1;
            for _ in 0..batch {
                if n >= most {
                    break;
                }
                let (sx, sy) = (fx + rng.next_f64() - 0.5, fy + rng.next_f64() - 0.5);
                let jitter = (rng.next_f64() - 0.5, rng.next_f64() - 0.5);
                let (origin, d) = self.camera_direction(sx, sy);
                let (offset, dir) = lens.deflect(d, n, jitter);
                let at = time.unwrap_or_else(|| self.moment(fx, fy, n as u32));
                let ray = Ray::at_time(origin + offset, dir, at);
                let mut info = PathInfo {
                    rng: SampleRng::for_film(fx, fy, n as u32 + 1),
                    ..PathInfo::default()
                };
                let exists = camera_ray_exists(
                    self.scene,
                    self.settings.width,
                    self.settings.height,
                    sx,
                    sy,
                );
                let c = if exists {
                    finite_or_dropped(Vec3::from(self.tracer.li(&ray, st, &mut info)), st)
                } else {
                    Vec3::ZERO
                };
                s1 += c;
                s2 += c.mul_elem(c);
                n += 1;
            }
            let k = n as f64;
            let mean = s1 / k;
            let var = (s2 / k - mean.mul_elem(mean)) / k;
            if n >= most
                || (n >= lens.min_samples && var.abs().max_component() < lens.thresholds[n - 1])
            {
                return mean;
            }
        }
    }

    /// Method 1: a jittered `depth × depth` grid plus the centre sample.
    fn supersample(&self, x: u32, y: u32, centre: Vec3, aa: &Antialias, st: &mut RayStats) -> Vec3 {
        let n = aa.depth.max(1);
        let step = 1.0 / n as f64;
        let r = 0.5 - step / 2.0;
        let mut sum = centre;
        for j in 0..n {
            for i in 0..n {
                let sx = x as f64 + 0.5 - r + i as f64 * step;
                let sy = y as f64 + 0.5 - r + j as f64 * step;
                let (jx, jy) = jitter2(sx, sy);
                let s = aa.jitter / n as f64;
                sum += self.sample(sx + jx * s, sy + jy * s, st);
            }
        }
        sum / (n * n + 1) as f64
    }

    /// Method 2: subdivide a cell while its corners differ; the result is the mean of
    /// the (sub)cells' corners.
    #[allow(clippy::too_many_arguments)]
    fn subdivide(
        &self,
        cx: f64,
        cy: f64,
        d: f64,
        cell: [Vec3; 4],
        level: u32,
        aa: &Antialias,
        st: &mut RayStats,
    ) -> Vec3 {
        let enc = cell.map(aa_encode);
        let differs = level > 0
            && (0..4).any(|i| (i + 1..4).any(|j| distance(enc[i], enc[j]) >= aa.threshold));
        if !differs {
            return (cell[0] + cell[1] + cell[2] + cell[3]) / 4.0;
        }
        let jit = aa.jitter / ((1u32 << aa.depth) + 1) as f64;
        let at = |x: f64, y: f64, st: &mut RayStats| {
            let (jx, jy) = jitter2(x, y);
            self.sample(x + jx * jit, y + jy * jit, st)
        };
        let top = at(cx, cy - d, st);
        let left = at(cx - d, cy, st);
        let right = at(cx + d, cy, st);
        let bottom = at(cx, cy + d, st);
        let centre = at(cx, cy, st);
        let h = d / 2.0;
        let q0 = self.subdivide(
            cx - h,
            cy - h,
            h,
            [cell[0], top, left, centre],
            level - 1,
            aa,
            st,
        );
        let q1 = self.subdivide(
            cx + h,
            cy - h,
            h,
            [top, cell[1], centre, right],
            level - 1,
            aa,
            st,
        );
        let q2 = self.subdivide(
            cx - h,
            cy + h,
            h,
            [left, centre, cell[2], bottom],
            level - 1,
            aa,
            st,
        );
        let q3 = self.subdivide(
            cx + h,
            cy + h,
            h,
            [centre, right, bottom, cell[3]],
            level - 1,
            aa,
            st,
        );
        (q0 + q1 + q2 + q3) / 4.0
    }

    fn debug_view(&self, view: View, fx: f64, fy: f64, st: &mut RayStats) -> Vec3 {
        let ray = self.camera_ray(fx, fy, self.still_time);
        match view {
            View::Cost => {
                crate::accel::take_work();
                st.camera += 1;
                let _ = self
                    .world
                    .intersect(&ray, 1e-6, f64::INFINITY, RayKind::Camera);
                let (n, p) = crate::accel::take_work();
                Vec3::splat((n + p) as f64)
            }
            View::RayDepth => {
                let mut info = PathInfo::default();
                let _ = self.tracer.li(&ray, st, &mut info);
                ray_depth_color(
                    info.max_level,
                    info.stop,
                    self.scene.settings.max_trace_level,
                )
            }
            _ => {
                st.camera += 1;
                let Some(hit) = self
                    .world
                    .intersect(&ray, 1e-6, f64::INFINITY, RayKind::Camera)
                else {
                    return if view == View::Depth {
                        Vec3::splat(f64::INFINITY)
                    } else {
                        Vec3::ZERO
                    };
                };
                let p = ray.at(hit.t);
                match view {
                    View::Normal => {
                        let n = self.world.normal(&hit, p);
                        let n = if n.dot(ray.direction) > 0.0 { -n } else { n };
                        (n + Vec3::ONE) * 0.5
                    }
                    View::Depth => Vec3::splat(hit.t),
                    _ => {
                        let m = self.world.material(&hit);
                        let tex = m.texture.layers.last().unwrap_or(&m.texture);
                        let tp = m.texture_space.at(ray.time).inverse_point(p);
                        eval_pigment(&tex.pigment, tp).rgb
                    }
                }
            }
        }
    }
}

/// The unnormalised direction through film position `(fx, fy)` of a `w`×`h`
/// film and the ray's origin (the eye, or the film point for an orthographic
/// camera).
pub(crate) fn camera_direction(scene: &Scene, w: u32, h: u32, fx: f64, fy: f64) -> (Vec3, Vec3) {
    camera_ray_number(scene, w, h, fx, fy, 0).unwrap_or_else(|| {
        // A mesh camera's pixel without a face: a ray along the camera (to keep
        // the callers that want one ray per film point whole; the image is black there).
        let c = &scene.camera;
        (c.location, c.direction)
    })
}

/// Camera ray `k` (the origin and the unnormalised direction) through film
/// position `(fx, fy)` of a `w`×`h` film: `None` where the camera casts no such
/// ray (a mesh camera's pixel past its faces, or its ray past `rays_per_pixel`;
/// other cameras cast ray 0 only). The camera's `normal { }` perturbs the
/// direction (by its pattern at POV-Ray's film coordinates).
pub(crate) fn camera_ray_number(
    scene: &Scene,
    w: u32,
    h: u32,
    fx: f64,
    fy: f64,
    k: u32,
) -> Option<(Vec3, Vec3)> {
    let c = &scene.camera;
    let (origin, d, film) = match (&c.mesh, c.projection) {
        (Some(m), Projection::Mesh) => {
            let (o, d) = m.ray((w, h), (fx, fy), k, c.location.z, c.direction.z < -1e-10)?;
            (o, d, Vec3::ZERO)
        }
        _ => {
            if k > 0 {
                return None;
            }
            let (o, d) = projection_direction(scene, w, h, fx, fy);
            let film = match &c.normal {
                Some(_) => film_point(c, fx / w as f64 - 0.5, 0.5 - fy / h as f64),
                None => Vec3::ZERO,
            };
            (o, d, film)
        }
    };
    match &c.normal {
        Some(n) if d.length_squared() > 0.0 => {
            let d = crate::texture::perturb_normal(
                n,
                film,
                d.normalize(),
                &luz_math::Transform::IDENTITY,
                None,
            );
            Some((origin, d))
        }
        _ => Some((origin, d)),
    }
}

/// The point at which POV-Ray takes a camera `normal`'s pattern: its film
/// coordinates for the projection (`x0`, `y0` in [-0.5, 0.5], y up) as the
/// projection last scales them, and z = 0.
fn film_point(c: &luz_scene::Camera, x0: f64, y0: f64) -> Vec3 {
    let (lr, lu) = (c.right.length(), c.up.length());
    let (x, y) = match c.projection {
        Projection::Perspective | Projection::Orthographic | Projection::Mesh => (x0, y0),
        Projection::Fisheye(angle) => {
            let (x, y) = (2.0 * x0 * lr, 2.0 * y0 * lu);
            let rad = (x * x + y * y).sqrt();
            (dome_phi(x, y, rad), rad * angle.to_radians() * 0.5)
        }
        Projection::Omnimax => {
            let (x, y) = omnimax_xy(x0, y0, lr / lu);
            let rad = (x * x + y * y).sqrt();
            (dome_phi(x, y, rad), omnimax_theta(rad))
        }
        Projection::Panoramic => ((1.0 - (x0 + 0.5)) * PI, PI * y0),
        Projection::UltraWideAngle(angle) => {
            (x0 * angle.to_radians(), y0 * angle.to_radians() * (lu / lr))
        }
        Projection::Cylinder(kind, angle) => match kind {
            1 | 3 => (x0 * angle.to_radians(), y0 * lu),
            _ => (x0 * lr, y0 * angle.to_radians()),
        },
        Projection::Spherical(h, v) => (x0 * h.to_radians(), y0 * v.to_radians()),
    };
    Vec3::new(x, y, 0.0)
}

/// The ray of `scene`'s projection through film position `(fx, fy)` (not a mesh
/// camera's, and before a camera `normal`).
fn projection_direction(scene: &Scene, w: u32, h: u32, fx: f64, fy: f64) -> (Vec3, Vec3) {
    let c = &scene.camera;
    let x0 = fx / w as f64 - 0.5;
    let y0 = 0.5 - fy / h as f64;
    let unit = |v: Vec3| {
        if v.length_squared() > 0.0 {
            v.normalize()
        } else {
            v
        }
    };
    let (r, u, d) = (unit(c.right), unit(c.up), unit(c.direction));
    let (lr, lu) = (c.right.length(), c.up.length());
    let dome = |x: f64, y: f64, theta_of: &dyn Fn(f64) -> f64| {
        // POV-Ray's fisheye and omnimax: the angle around the centre and one
        // from the axis that grows with the radius.
        let rad = (x * x + y * y).sqrt().min(1.0);
        let phi = dome_phi(x, y, rad);
        let theta = theta_of(rad);
        let (sp, cp) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        r * (cp * st) + u * (sp * st) + d * ct
    };
    match c.projection {
        Projection::Perspective | Projection::Mesh => {
            (c.location, c.direction + c.right * x0 + c.up * y0)
        }
        Projection::Orthographic => (c.location + c.right * x0 + c.up * y0, c.direction),
        Projection::Fisheye(angle) => (
            c.location,
            dome(2.0 * x0 * lr, 2.0 * y0 * lu, &|rad| {
                rad * angle.to_radians() * 0.5
            }),
        ),
        Projection::Omnimax => {
            let (x, y) = omnimax_xy(x0, y0, lr / lu);
            (c.location, dome(x, y, &omnimax_theta))
        }
        Projection::UltraWideAngle(angle) => {
            let (sx, cx) = (x0 * angle.to_radians()).sin_cos();
            let (sy, cy) = (y0 * angle.to_radians() * (lu / lr)).sin_cos();
            (c.location, r * sx + u * sy + d * (cx * cy))
        }
        Projection::Panoramic => {
            let x = (1.0 - (x0 + 0.5)) * PI;
            let y = PI * y0;
            let (sx, cx) = x.sin_cos();
            let ty = if (FRAC_PI_2 - y.abs()).abs() < 1e-10 {
                1e10_f64.copysign(y)
            } else {
                y.tan()
            };
            (c.location, c.right * cx + c.up * ty + c.direction * sx)
        }
        Projection::Cylinder(kind, angle) => {
            let a = angle.to_radians();
            match kind {
                1 => {
                    let (s, co) = (x0 * a).sin_cos();
                    (c.location, r * s + u * (y0 * lu) + d * co)
                }
                2 => {
                    let (s, co) = (y0 * a).sin_cos();
                    (c.location, r * (x0 * lr) + u * s + d * co)
                }
                3 => {
                    let (s, co) = (x0 * a).sin_cos();
                    (c.location + u * (y0 * lu), r * s + d * co)
                }
                _ => {
                    let (s, co) = (y0 * a).sin_cos();
                    (c.location + r * (x0 * lr), u * s + d * co)
                }
            }
        }
        Projection::Spherical(h, v) => {
            // Turn the direction about right by the latitude, then about up by the longitude.
            let lat = -y0 * v.to_radians();
            let lon = x0 * h.to_radians();
            let v1 = luz_math::Transform::rotate_axis(r, lat).vector(c.direction);
            (
                c.location,
                luz_math::Transform::rotate_axis(u, lon).vector(v1),
            )
        }
    }
}

/// The angle about a fisheye's or omnimax's centre of the film point `(x, y)` at
/// radius `rad`, as POV-Ray takes it (from the arcsine, mirrored for x < 0).
fn dome_phi(x: f64, y: f64, rad: f64) -> f64 {
    if rad == 0.0 {
        0.0
    } else if x < 0.0 {
        PI - (y / rad).clamp(-1.0, 1.0).asin()
    } else {
        (y / rad).clamp(-1.0, 1.0).asin()
    }
}

/// Omnimax's angle from the axis at film radius `rad` (POV-Ray's polynomial).
fn omnimax_theta(rad: f64) -> f64 {
    1.411269 * rad - 0.09439 * rad.powi(3) + 0.25674 * rad.powi(5)
}

/// Omnimax's film point scaled as POV-Ray scales it for the film's aspect.
fn omnimax_xy(x0: f64, y0: f64, aspect: f64) -> (f64, f64) {
    let (mut x, mut y) = (2.0 * x0, 2.0 * y0);
    if aspect > 1.0 {
        if aspect > 1.283458 {
            x *= aspect / 1.283458;
            y = (y - 1.0) / 1.283458 + 1.0;
        } else {
            y = (y - 1.0) / aspect + 1.0;
        }
    } else {
        y /= aspect;
    }
    (x, y)
}

/// False where POV-Ray's camera casts no ray (outside a fisheye's disc, and
/// outside omnimax's dome): those pixels are black.
pub(crate) fn camera_ray_exists(scene: &Scene, w: u32, h: u32, fx: f64, fy: f64) -> bool {
    let c = &scene.camera;
    let x0 = fx / w as f64 - 0.5;
    let y0 = 0.5 - fy / h as f64;
    match c.projection {
        Projection::Fisheye(_) => {
            let (x, y) = (2.0 * x0 * c.right.length(), 2.0 * y0 * c.up.length());
            x * x + y * y <= 1.0
        }
        Projection::Omnimax => {
            let (x, y) = omnimax_xy(x0, y0, c.right.length() / c.up.length());
            let rad = (x * x + y * y).sqrt();
            if rad > 1.0 {
                return false;
            }
            let (phi, theta) = (dome_phi(x, y, rad), omnimax_theta(rad));
            phi.sin() * theta.sin() >= (135f64).to_radians().tan() * theta.cos()
        }
        Projection::Mesh => camera_ray_number(scene, w, h, fx, fy, 0).is_some(),
        _ => true,
    }
}

/// A colour per recursion depth: black for misses, then blue (1) through green,
/// yellow and red; white where `max_trace_level` cut the recursion.
fn ray_depth_color(level: u32, stop: StopReason, max: u32) -> Vec3 {
    if level == 0 {
        return Vec3::ZERO;
    }
    if stop == StopReason::DepthLimit || level > max {
        return Vec3::ONE;
    }
    const RAMP: [Vec3; 6] = [
        Vec3::new(0.1, 0.2, 0.8),
        Vec3::new(0.1, 0.7, 0.9),
        Vec3::new(0.2, 0.8, 0.2),
        Vec3::new(0.95, 0.85, 0.1),
        Vec3::new(0.95, 0.45, 0.1),
        Vec3::new(0.85, 0.1, 0.1),
    ];
    RAMP[(level as usize - 1).min(RAMP.len() - 1)]
}

/// A heat colour for `t` in [0, 1]: black, red, orange, yellow, white (linear RGB).
fn heat(t: f64) -> Vec3 {
    let t = t.clamp(0.0, 1.0);
    Vec3::new(
        (3.0 * t).min(1.0),
        (3.0 * t - 1.0).clamp(0.0, 1.0),
        (3.0 * t - 2.0).clamp(0.0, 1.0),
    )
}

/// A deterministic jitter in [-0.5, 0.5)² for a film position.
fn jitter2(x: f64, y: f64) -> (f64, f64) {
    let xi = (x * 4096.0).round() as i64 as u64;
    let yi = (y * 4096.0).round() as i64 as u64;
    let h = mix64(xi.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ mix64(yi));
    let a = (h >> 40) as f64 / (1u64 << 24) as f64 - 0.5;
    let b = ((h >> 16) & 0xFF_FFFF) as f64 / (1u64 << 24) as f64 - 0.5;
    (a, b)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use luz_scene::{
        Blend, Camera, CameraMesh, FaceDistribution, MeshCamera, MeshData, Normal, NormalKind,
        Pattern, PatternPigment,
    };

    use super::*;

    fn scene_with(camera: Camera) -> Scene {
        Scene {
            camera,
            ..Scene::default()
        }
    }

    fn normal(kind: NormalKind, pattern: Pattern, amount: f64) -> Arc<Normal> {
        Arc::new(Normal {
            kind,
            pattern: PatternPigment::new(pattern, Blend::ColorMap(Vec::new())),
            amount,
            accuracy: 0.02,
            map: Default::default(),
        })
    }

    #[test]
    fn a_mesh_camera_shoots_from_face_centroids_along_the_normals() {
        let data = Arc::new(MeshData {
            vertices: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(3.0, 0.0, 0.0),
                Vec3::new(0.0, 3.0, 0.0),
                Vec3::new(3.0, 3.0, 0.0),
            ],
            triangles: vec![[0, 2, 1], [1, 2, 3]],
            ..MeshData::default()
        });
        let mesh = MeshCamera::new(
            1,
            FaceDistribution::PerMesh,
            0.0,
            vec![CameraMesh::new(data, luz_math::Transform::IDENTITY)],
            false,
        );
        let scene = scene_with(Camera {
            projection: Projection::Mesh,
            // The location's z: the origins 0.25 back along the normals.
            location: Vec3::new(9.0, 9.0, -0.25),
            mesh: Some(Arc::new(mesh)),
            ..Camera::default()
        });
        // Two pixels, the two faces: (p3 - p1) × (p2 - p1) is +z for both.
        let (o, d) = camera_ray_number(&scene, 2, 1, 0.5, 0.5, 0).unwrap();
        assert!((o - Vec3::new(1.0, 1.0, -0.25)).length() < 1e-12, "{o:?}");
        assert!((d - Vec3::Z).length() < 1e-12, "{d:?}");
        let (o, d) = camera_ray_number(&scene, 2, 1, 1.5, 0.5, 0).unwrap();
        assert!((o - Vec3::new(2.0, 2.0, -0.25)).length() < 1e-12, "{o:?}");
        assert!((d - Vec3::Z).length() < 1e-12, "{d:?}");
        // A third pixel has no face: no ray, and the image is black there.
        assert!(camera_ray_number(&scene, 3, 1, 2.5, 0.5, 0).is_none());
        assert!(!camera_ray_exists(&scene, 3, 1, 2.5, 0.5));
        assert!(camera_ray_exists(&scene, 3, 1, 1.5, 0.5));
    }

    #[test]
    fn a_camera_normal_bends_the_rays_by_its_pattern_at_the_film_point() {
        let plain = scene_with(Camera::default());
        let bent = scene_with(Camera {
            normal: Some(normal(NormalKind::Slope, Pattern::Gradient(Vec3::X), 0.5)),
            ..Camera::default()
        });
        let bumpy = scene_with(Camera {
            normal: Some(normal(NormalKind::Bumps, Pattern::Bozo, 1.0)),
            ..Camera::default()
        });
        let (w, h) = (40, 30);
        let mut moved = 0;
        for (fx, fy) in [(3.5, 4.5), (20.5, 15.5), (31.5, 22.5), (10.5, 27.5)] {
            let (o0, d0) = camera_ray_number(&plain, w, h, fx, fy, 0).unwrap();
            let d0 = d0.normalize();
            // A gradient along x bends every ray towards x: within the plane of
            // the ray and x.
            let (o1, d1) = camera_ray_number(&bent, w, h, fx, fy, 0).unwrap();
            assert_eq!(o0, o1);
            assert!((d1.length() - 1.0).abs() < 1e-9);
            let turn = d0.cross(d1);
            assert!(turn.length() > 1e-3, "{d0:?} {d1:?}");
            assert!(turn.x.abs() < 1e-9, "{turn:?}");
            assert!(d1.dot(d0.cross(Vec3::X)).abs() < 1e-9, "{d0:?} {d1:?}");
            // Bumps: a different bend at each film point.
            let (_, d2) = camera_ray_number(&bumpy, w, h, fx, fy, 0).unwrap();
            moved += usize::from((d2 - d0).length() > 1e-4);
            // The pattern is taken at POV-Ray's film coordinates (x0, y0, 0).
            let film = Vec3::new(fx / w as f64 - 0.5, 0.5 - fy / h as f64, 0.0);
            let want = crate::texture::perturb_normal(
                bumpy.camera.normal.as_ref().unwrap(),
                film,
                d0,
                &luz_math::Transform::IDENTITY,
                None,
            );
            assert!((d2 - want).length() < 1e-12);
        }
        assert!(moved >= 3);
    }
}
