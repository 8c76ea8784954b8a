//! The classic recursive ray tracer of the course notes (Whitted 1980), with
//! POV-Ray 3.7's definitions of each term so that images agree with POV-Ray:
//!
//! `I = ambient + Σᵢ Sᵢ·f_at(dᵢ)·I_Lᵢ·(Kd (N·Lᵢ)^brilliance + Ks (N·Hᵢ)^(1/roughness) + phong) + Kr·I_r + Kt·I_t`
//!
//! - shadows: `Sᵢ ∈ [0,1]` per colour channel, light through filtering and
//!   transmitting surfaces is multiplied by `rgb·filter + transmit` at each crossing;
//! - reflection `R = I − 2(N·I)N`;
//! - refraction by Snell's law (Heckbert's form), total internal reflection when
//!   `1 + η²((N·I)² − 1) < 0`, i.e. past `arcsin(n₂/n₁)`; or, as the notes'
//!   other choice, `T = I` (refraction ignored) with [`TracerOptions::refraction`] off;
//! - recursion stops at `max_trace_level`, on a miss (background), when the
//!   ray's weight falls below `adc_bailout`, and at matte surfaces (no
//!   reflection, no transmission: no secondary rays).

use luz_math::{Ray, Vec3};
use luz_scene::{AreaLight, Color, Finish, Light, LightKind, Scene, Texture};

use crate::color::Rgb;
use crate::integrator::{Integrator, MethodOptions};
pub use crate::integrator::{PathInfo, RayStats, StopReason, AREA_RAY_LIMIT, RAY_TREE_LIMIT};
use crate::lights::pov::{area_offset, attenuate, light_ray, orient_axes};
use crate::lights::sky_color;
use crate::texture::{eval_pigment_at, perturb_normal, SurfaceHit};
use crate::world::{Hit, RayKind, World};

/// Smallest distance for secondary-ray hits (POV-Ray's `MIN_ISECT_DEPTH`).
const MIN_DEPTH: f64 = 1e-4;
/// Tolerance at both ends of a shadow ray (POV-Ray's `SHADOW_TOLERANCE`).
const SHADOW_TOLERANCE: f64 = 1e-3;
/// Most interiors a ray can be inside at once.
const MAX_INTERIORS: usize = 16;

/// Options of the classic tracer.
#[derive(Clone, Copy, Debug)]
pub struct TracerOptions {
    /// Bend transmitted rays by Snell's law (off: `T = I`).
    pub refraction: bool,
    /// POV-Ray 3.6's filter formula (scenes without a 3.7 `#version`).
    pub legacy_filter: bool,
    /// POV-Ray's `+Q` (9, all of it, by default): below 2 pigment colours only, below
    /// 4 no shadows, below 5 area lights as point lights, below 6 no transmitted
    /// rays, below 8 no reflected rays and no normal perturbation.
    pub quality: u8,
    /// The image's width in pixels (the radiosity pretrace's grid).
    pub width: u32,
    /// The image's height in pixels.
    pub height: u32,
    /// The picture is the beauty pass: the radiosity pretrace's last pass over
    /// the pixel centres may hand its colours to the render (off for the
    /// views that show how each ray went).
    pub reuse_centres: bool,
}

impl Default for TracerOptions {
    fn default() -> Self {
        TracerOptions {
            refraction: true,
            legacy_filter: false,
            quality: 9,
            width: 320,
            height: 240,
            reuse_centres: false,
        }
    }
}

/// The radiosity pretrace's blocks across and down the image (fixed, so that
/// the cache does not depend on the number of threads).
const BLOCKS: (u32, u32) = (4, 2);

/// The interiors a ray is inside, innermost last.
#[derive(Clone, Copy, Debug, Default)]
pub struct Interiors {
    ids: [u32; MAX_INTERIORS],
    iors: [f64; MAX_INTERIORS],
    n: usize,
}

impl Interiors {
    pub(crate) fn last_ior(&self) -> f64 {
        if self.n == 0 {
            1.0
        } else {
            self.iors[self.n - 1]
        }
    }
    pub(crate) fn position(&self, id: u32) -> Option<usize> {
        self.ids[..self.n].iter().position(|&i| i == id)
    }
    pub(crate) fn remove(&mut self, at: usize) {
        for i in at..self.n - 1 {
            self.ids[i] = self.ids[i + 1];
            self.iors[i] = self.iors[i + 1];
        }
        self.n -= 1;
    }
    pub(crate) fn push(&mut self, id: u32, ior: f64) {
        if self.n < MAX_INTERIORS {
            self.ids[self.n] = id;
            self.iors[self.n] = ior;
            self.n += 1;
        }
    }
    /// The interiors of the ids `ids` (outermost first), with their indices.
    pub(crate) fn of(world: &World, ids: &[u32]) -> Interiors {
        let mut inside = Interiors::default();
        for &id in ids {
            if let Some(m) = world.materials.iter().find(|m| m.interior_id == id) {
                inside.push(id, m.interior.ior);
            }
        }
        inside
    }

    /// Cross a surface of material `m`: into its interior, or out of it.
    pub(crate) fn cross(&mut self, m: &crate::world::Material) {
        self.toggle(m.interior_id, m.interior.ior);
    }

    /// Enter interior `id` (of index `ior`), or leave it if inside.
    pub(crate) fn toggle(&mut self, id: u32, ior: f64) {
        match self.position(id) {
            Some(i) => self.remove(i),
            None => self.push(id, ior),
        }
    }

    /// The interiors, outermost first.
    pub(crate) fn ids(&self) -> &[u32] {
        &self.ids[..self.n]
    }

    /// True when the ray is inside interior `id`.
    pub fn contains(&self, id: u32) -> bool {
        self.position(id).is_some()
    }
}

/// The registry's constructor (see [`crate::integrator::METHODS`]).
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(Whitted::new(world, scene, options.tracer))
}

impl Integrator for Whitted<'_> {
    fn prepare(&mut self, cancel: &std::sync::atomic::AtomicBool) -> Result<(), String> {
        // POV-Ray shoots its photons before the radiosity pretrace (which sees them).
        self.photons = match self.photons.take() {
            // Read from `load_file`.
            Some(m) => Some(m),
            None => super::pov_photons::shoot(
                self.world,
                self.scene,
                u32::from(self.options.quality),
                cancel,
            )?,
        };
        self.photon_summary = self.photons.as_ref().map(|m| {
            let mut s = format!(
                "photons: {} shot, {} stored (spacing {:.4}), gather radius {:.4}",
                m.shot,
                m.map.len(),
                m.spacing,
                m.radius
            );
            if !m.media_map.is_empty() {
                s += &format!(
                    "; {} in media, gather radius {:.4}",
                    m.media_map.len(),
                    m.media_radius
                );
            }
            s
        });
        self.radiosity_pretrace(cancel)
    }

    fn li(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb {
        if !self.centres.is_empty() {
            if let Some(c) = self.centres.get(&ray_key(ray)) {
                stats.camera += 1;
                return (*c).into();
            }
        }
        self.trace_camera(ray, stats, info).into()
    }

    fn saved_state(&self) -> Option<Vec<u8>> {
        self.irradiance.as_ref().map(|c| c.to_bytes())
    }

    fn saved_photons(&self) -> Option<Vec<u8>> {
        self.photons.as_ref().map(|m| m.to_bytes())
    }

    fn load_photons(&mut self, bytes: &[u8]) -> Result<(), String> {
        let Some(settings) = self.scene.settings.photons.as_ref() else {
            return Err("the scene has no photons { }".into());
        };
        self.photons = Some(super::pov_photons::PovPhotonMap::from_bytes(
            bytes, settings,
        )?);
        Ok(())
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<(), String> {
        let Some(settings) = self.scene.settings.radiosity.clone() else {
            return Err("the scene has no radiosity { }".into());
        };
        let mut cache = crate::irradiance::Cache::new(settings, self.scene.camera.location);
        cache.load(bytes)?;
        self.preloaded = Some(cache);
        Ok(())
    }

    fn prepare_summary(&self) -> Option<String> {
        let radiosity = self.irradiance.as_ref().map(|c| {
            format!(
                "radiosity: {} samples cached by the pretrace ({:?} by depth; {} passes, count {}, error_bound {}, recursion_limit {})",
                c.len(),
                c.per_depth(),
                c.pretrace_cells(self.options.width, self.options.height).len() + 1,
                c.settings.count,
                c.settings.error_bound,
                c.settings.recursion_limit
            )
        });
        match (self.photon_summary.clone(), radiosity) {
            (Some(a), Some(b)) => Some(format!("{a}; {b}")),
            (a, b) => a.or(b),
        }
    }
}

/// The classic tracer over a prepared world.
pub struct Whitted<'a> {
    world: &'a World,
    scene: &'a Scene,
    options: TracerOptions,
    camera_interiors: Interiors,
    /// The hybrid method's radiosity solution: where it covers a hit, its
    /// diffuse radiance replaces the top layer's ambient, emission and diffuse
    /// terms (the specular terms and the recursive rays stay).
    radiosity: Option<std::sync::Arc<crate::integrator::radiosity::Solution>>,
    /// POV-Ray's `radiosity { }`: the irradiance cache, filled by the pretrace.
    irradiance: Option<crate::irradiance::Cache>,
    /// A cache read from a file (`+RFI`), which the pretrace goes on from.
    preloaded: Option<crate::irradiance::Cache>,
    /// The colours the radiosity pretrace's last pass found at the pixel
    /// centres, by camera ray (origin and direction bits): the render's own
    /// rays there take them instead of tracing again.
    centres: rustc_hash::FxHashMap<[u64; 7], Vec3>,
    /// POV-Ray's `photons { }`: the photon map, shot by `prepare`.
    photons: Option<super::pov_photons::PovPhotonMap>,
    /// What the photon pass did, for the summary line.
    photon_summary: Option<String>,
    /// The interiors' and the atmosphere's media.
    media: super::media::MediaTable<'a>,
    /// Per light: its `projected_through` object, as a world of its own.
    projected: Vec<Option<World>>,
}

/// What a shadow ray needs besides its geometry.
#[derive(Clone, Copy, Default)]
struct ShadowContext<'i> {
    /// POV-Ray's photons: `Some(light's refraction flag)` where photon targets
    /// that refract the light's photons block it outright.
    photon_block: Option<Option<bool>>,
    /// The interiors the ray starts in, where media are about: each stretch
    /// that ends at a surface is dimmed by their media.
    interiors: Option<&'i Interiors>,
    /// The light's `projected_through` object: the light passes only where
    /// the shadow ray meets it, and only what lies before it shadows.
    through: Option<&'i World>,
}

/// How far the shadow ray from `p` towards a light `ldist` away goes before
/// it meets the light's `projected_through` object `w` (`None`: it does not
/// meet it before the light, and the light does not reach `p`).
fn projection_distance(w: &World, p: Vec3, ldir: Vec3, ldist: f64, time: f64) -> Option<f64> {
    let ray = Ray::at_time(p, ldir, time);
    w.intersect(&ray, SHADOW_TOLERANCE, ldist, RayKind::Shadow)
        .map(|h| h.t)
}

/// Per-layer data kept for the reflection rays.
#[derive(Clone, Copy)]
struct PendingReflection {
    weight: f64,
    color: Vec3,
    exponent: f64,
}

impl<'a> Whitted<'a> {
    /// A tracer.
    pub fn new(world: &'a World, scene: &'a Scene, options: TracerOptions) -> Whitted<'a> {
        let camera_interiors = Interiors::of(world, &world.camera_interiors);
        Whitted {
            world,
            scene,
            options,
            camera_interiors,
            radiosity: None,
            irradiance: None,
            preloaded: None,
            centres: Default::default(),
            photons: None,
            photon_summary: None,
            media: super::media::MediaTable::new(world, scene),
            projected: scene
                .lights
                .iter()
                .map(|l| l.projected_through.as_deref().map(World::single))
                .collect(),
        }
    }

    /// POV-Ray's radiosity pretrace (at `+Q9`, when the scene has `radiosity { }`):
    /// passes of camera rays over the image, coarse to fine, each in a fixed grid
    /// of blocks rendered in parallel against the cache of the passes before; a
    /// block's new samples join the cache in block order after the pass.
    fn radiosity_pretrace(&mut self, cancel: &std::sync::atomic::AtomicBool) -> Result<(), String> {
        use rayon::prelude::*;
        let Some(settings) = self.scene.settings.radiosity.clone() else {
            return Ok(());
        };
        if self.options.quality < 9 {
            return Ok(());
        }
        let (w, h) = (self.options.width.max(1), self.options.height.max(1));
        let mut cache = self
            .preloaded
            .take()
            .unwrap_or_else(|| crate::irradiance::Cache::new(settings, self.scene.camera.location));
        cache.pretrace = true;
        self.irradiance = Some(cache);
        let mut cells = self.irradiance.as_ref().expect("set").pretrace_cells(w, h);
        // Last, the pixel centres with the final error bound (cell 1, no jitter).
        cells.push(1.0);
        let last = cells.len() - 1;
        for (pass, &cell) in cells.iter().enumerate() {
            if pass == last {
                self.irradiance.as_mut().expect("set").pretrace = false;
            }
            // The cell centres with up to a pixel of jitter, grouped by block.
            let jitter = if pass == last {
                0.0
            } else {
                cell.min(2.0) * 0.5
            };
            let (nx, ny) = (
                (f64::from(w) / cell).ceil() as u32,
                (f64::from(h) / cell).ceil() as u32,
            );
            let mut blocks: std::collections::BTreeMap<(u32, u32), Vec<(f64, f64)>> =
                Default::default();
            for ky in 0..ny {
                for kx in 0..nx {
                    let hsh = crate::sampling::mix64(
                        (u64::from(ky) << 40) ^ (u64::from(kx) << 16) ^ pass as u64 ^ 0xAD10,
                    );
                    let j = |k: u32| ((hsh >> k) & 0xFFFF) as f64 / 65535.0 * 2.0 - 1.0;
                    let fx = ((f64::from(kx) + 0.5) * cell + j(0) * jitter)
                        .clamp(0.0, f64::from(w) - 1e-6);
                    let fy = ((f64::from(ky) + 0.5) * cell + j(16) * jitter)
                        .clamp(0.0, f64::from(h) - 1e-6);
                    // A fixed grid of blocks, whatever the threads: a block shares
                    // its new samples at once (the deeper bounces' large ones
                    // above all), blocks only after the pass.
                    // The first pass, where the deeper bounces' samples are all
                    // new, is one block.
                    let (bx, by) = if pass == 0 { (1, 1) } else { BLOCKS };
                    blocks
                        .entry((
                            (fy * f64::from(by) / f64::from(h)) as u32,
                            (fx * f64::from(bx) / f64::from(w)) as u32,
                        ))
                        .or_default()
                        .push((fx, fy));
                }
            }
            let this = &*self;
            let cache = this.irradiance.as_ref().expect("set");
            // (Up to 2 million pixels: about 80 bytes each.)
            let keep = pass == last
                && this.options.reuse_centres
                && u64::from(w) * u64::from(h) <= 2_000_000;
            #[allow(clippy::type_complexity)]
            let found: Vec<(
                Vec<Vec<crate::irradiance::Sample>>,
                Vec<([u64; 7], Vec3)>,
            )> = blocks
                .into_par_iter()
                .map(|(_, points)| {
                    let mut colours = Vec::new();
                    let samples = cache.block(|| {
                        let mut stats = RayStats::default();
                        for (k, (fx, fy)) in points.into_iter().enumerate() {
                            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                                return;
                            }
                            let (o, d) = crate::render::camera_direction(this.scene, w, h, fx, fy);
                            let ray = Ray::at_time(o, d.normalize(), 0.0);
                            let mut info = PathInfo {
                                rng: crate::sampling::SampleRng::for_film(fx, fy, k as u32),
                                ..PathInfo::default()
                            };
                            let c = this.trace_camera(&ray, &mut stats, &mut info);
                            // A tree cut short is traced again by the render.
                            if keep && !info.cut {
                                colours.push((ray_key(&ray), c));
                            }
                        }
                    });
                    (samples, colours)
                })
                .collect();
            if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                return Err("stopped during the radiosity pretrace".into());
            }
            let (found, colours): (Vec<_>, Vec<_>) = found.into_iter().unzip();
            for c in colours {
                self.centres.extend(c);
            }
            self.irradiance.as_mut().expect("set").merge(found);
        }
        self.irradiance.as_mut().expect("set").pretrace = false;
        Ok(())
    }

    /// The light gathered at `p` (normal `n`) for a ray of weight `w`: the
    /// cache's, or a new sample of `rays` directions traced from there.
    #[allow(clippy::too_many_arguments)]
    fn radiosity_at(
        &self,
        cache: &crate::irradiance::Cache,
        p: Vec3,
        n: Vec3,
        w: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &PathInfo,
    ) -> Rgb {
        use crate::irradiance::{Lookup, Sample};
        let d = info.rad_depth;
        let (partial, weight) = match cache.lookup(p, n, d, w) {
            Lookup::Reuse(l) => return l,
            Lookup::Gather { partial, weight } => (partial, weight),
        };
        let rays = cache.rays(d);
        let pool = cache.directions.len();
        let seed = crate::sampling::mix64(
            p.x.to_bits()
                ^ p.y.to_bits().rotate_left(21)
                ^ p.z.to_bits().rotate_left(42)
                ^ u64::from(d),
        );
        let start = (seed % pool as u64) as usize;
        let s = &cache.settings;
        let ray_weight = (0.5 * s.brightness)
            .powi(d as i32 + 1)
            .max(s.adc_bailout + 1e-10);
        let level = ((1.5 * f64::from(d + 1)) as u32 + 1).min(self.scene.settings.max_trace_level);
        let mut sum = Rgb::BLACK;
        let (mut inverse, mut nearest, mut nearest_dir) = (0.0, f64::INFINITY, n);
        let mut sub = PathInfo {
            rng: crate::sampling::SampleRng::from_seed(seed),
            time: info.time,
            rad_depth: d + 1,
            rad_ray: true,
            ..PathInfo::default()
        };
        for i in 0..rays {
            let dir = crate::irradiance::to_normal(n, cache.directions[(start + i) % pool]);
            let ray = Ray::at_time(p, dir, info.time);
            sub.tree_rays = 0;
            let (mut c, t) = self.trace_sample(&ray, level, ray_weight, interiors, stats, &mut sub);
            if let Some(m) = s.max_sample {
                let most = c.max_component();
                if most > m {
                    c *= m / most;
                }
            }
            sum += Rgb::from(c);
            if t.is_finite() && t > 0.0 {
                inverse += 1.0 / t;
                if t < nearest {
                    nearest = t;
                    nearest_dir = dir;
                }
            }
        }
        let value = sum / rays as f64;
        let harmonic = if inverse > 0.0 {
            rays as f64 / inverse
        } else {
            f64::INFINITY
        };
        let radius = cache.radius(p, d, harmonic);
        cache.keep(
            d,
            Sample {
                p,
                n,
                radius,
                nearest: if nearest.is_finite() { nearest } else { radius },
                nearest_dir,
                value,
            },
        );
        if weight > 0.0 {
            (partial * weight + value) / (weight + 1.0)
        } else {
            value
        }
    }

    /// The ray weight below which a tree stops: radiosity's `adc_bailout` in
    /// its sample rays, the scene's elsewhere.
    fn adc_bailout(&self, info: &PathInfo) -> f64 {
        match &self.irradiance {
            Some(c) if info.rad_ray => c.settings.adc_bailout,
            _ => self.scene.settings.adc_bailout,
        }
    }

    /// A radiosity sample ray: its colour and the distance to what it met.
    fn trace_sample(
        &self,
        ray: &Ray,
        level: u32,
        weight: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> (Vec3, f64) {
        info.tree_rays += 1;
        if luz_scene::interrupt::requested() {
            return (Vec3::ZERO, f64::INFINITY);
        }
        let Some(hit) = self
            .world
            .intersect(ray, MIN_DEPTH, f64::INFINITY, RayKind::Reflected)
        else {
            return (sky_color(self.scene, ray.direction), f64::INFINITY);
        };
        let c = self.shade(ray, &hit, level, weight, interiors, stats, info);
        (c, hit.t)
    }

    /// The same tracer taking its diffuse terms from a radiosity solution (the
    /// course notes' two-pass hybrid).
    pub fn with_radiosity(
        mut self,
        solution: std::sync::Arc<crate::integrator::radiosity::Solution>,
    ) -> Self {
        self.radiosity = Some(solution);
        self
    }

    /// Radiance along a camera ray (direction normalised).
    pub fn trace_camera(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Vec3 {
        stats.camera += 1;
        info.time = ray.time;
        let interiors = self.camera_interiors;
        self.trace(ray, 1, 1.0, &interiors, RayKind::Camera, stats, info)
    }

    #[allow(clippy::too_many_arguments)]
    fn trace(
        &self,
        ray: &Ray,
        level: u32,
        weight: f64,
        interiors: &Interiors,
        kind: RayKind,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Vec3 {
        let settings = &self.scene.settings;
        // A tree too large to finish, or a stop request: cut here (the driver
        // drops an interrupted tile and counts cut trees).
        info.tree_rays += 1;
        if info.tree_rays > RAY_TREE_LIMIT || luz_scene::interrupt::requested() {
            if !info.cut {
                info.cut = true;
                stats.trees_cut += u64::from(!luz_scene::interrupt::requested());
            }
            return Vec3::ZERO;
        }
        if level > settings.max_trace_level {
            stats.stops[2] += 1;
            if info.stop != StopReason::Miss || level == 1 {
                info.stop = StopReason::DepthLimit;
            }
            return Vec3::ZERO;
        }
        if weight < self.adc_bailout(info) {
            stats.stops[3] += 1;
            return Vec3::ZERO;
        }
        let t_min = if kind == RayKind::Camera {
            1e-6
        } else {
            MIN_DEPTH
        };
        // A mesh camera's `max_distance`: its rays see nothing farther.
        let reach = match &self.scene.camera.mesh {
            Some(m) if level == 1 && kind == RayKind::Camera && m.max_distance >= 1e-10 => {
                m.max_distance
            }
            _ => f64::INFINITY,
        };
        let Some(hit) = self.world.intersect(ray, t_min, reach, kind) else {
            stats.stops[0] += 1;
            let sky = sky_color(self.scene, ray.direction);
            // POV-Ray's depth of a ray that meets nothing.
            let sky = self.rainbows(sky, ray, 2e10, info);
            let sky = self.apply_media(sky, ray, f64::INFINITY, interiors, stats, info);
            if info.rad_ray {
                return sky;
            }
            return self.fog(sky, ray, f64::INFINITY, false);
        };
        info.max_level = info.max_level.max(level);
        let c = self.shade(ray, &hit, level, weight, interiors, stats, info);
        let c = self.rainbows(c, ray, hit.t, info);
        let c = self.apply_media(c, ray, hit.t, interiors, stats, info);
        if info.rad_ray && !self.irradiance.as_ref().is_some_and(|c| c.settings.media) {
            return c;
        }
        self.fog(c, ray, hit.t, false)
    }

    /// The colour `c` seen along `ray` over `depth` through the scene's
    /// rainbows, as POV-Ray 3.7's ComputeRainbow: each rainbow whose ring (and
    /// arc) holds the ray's direction mixes in its colour there as a fog of
    /// its distance would, its transmit the least share of `c` kept; several
    /// rainbows are averaged. Not in a solid object, as fog.
    fn rainbows(&self, c: Vec3, ray: &Ray, depth: f64, info: &mut PathInfo) -> Vec3 {
        let rainbows = &self.scene.rainbows;
        if rainbows.is_empty() || self.world.camera_in_solid || info.rad_ray {
            return c;
        }
        let d = ray.direction;
        let mut sum = Vec3::ZERO;
        let mut n = 0;
        for r in rainbows {
            if r.color_map.is_empty() || r.distance == 0.0 || r.width == 0.0 {
                continue;
            }
            let (x, mut y) = (d.dot(r.right), d.dot(r.up));
            let l = x * x + y * y;
            if l > 0.0 {
                y /= l.sqrt();
            }
            let angle = y.clamp(-1.0, 1.0).acos().abs();
            if angle > r.arc_angle {
                continue;
            }
            let dot = d.dot(r.antisolar);
            if dot < 0.0 {
                continue;
            }
            let mut index = (dot.min(1.0).acos() - r.angle) / r.width;
            if r.jitter > 0.0 {
                index += (2.0 * info.rng.next_f64() - 1.0) * r.jitter;
            }
            if !(0.0..=1.0 - 1e-10).contains(&index) {
                continue;
            }
            let cr = crate::texture::lookup_map(&r.color_map, index, |c| *c);
            let falloff_width = r.arc_angle - r.falloff_angle;
            let fade = if falloff_width > 0.0 && angle > r.falloff_angle {
                let f = (angle - r.falloff_angle) / falloff_width;
                (3.0 - 2.0 * f) * f * f
            } else {
                0.0
            };
            let k = (-depth / r.distance)
                .exp()
                .max(fade * (1.0 - cr.transmit) + cr.transmit);
            let ki = 1.0 - k;
            let f = cr.filter * ki;
            sum += c.mul_elem(Vec3::splat(1.0 - f) + cr.rgb * f) * k + cr.rgb * ki;
            n += 1;
        }
        if n == 0 {
            c
        } else {
            sum / n as f64
        }
    }

    /// The interior media over a ray's first `t` (not for a ray that meets
    /// nothing), then the atmosphere's (to POV-Ray's 2·10¹⁰ for such a ray):
    /// `c · transmittance + light gathered`, each in turn.
    fn apply_media(
        &self,
        c: Vec3,
        ray: &Ray,
        t: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Vec3 {
        if !self.media.any
            || (info.rad_ray && !self.irradiance.as_ref().is_some_and(|c| c.settings.media))
        {
            return c;
        }
        let (hollow, list) = self.media.media_of(interiors);
        if !hollow {
            return c;
        }
        let mut c = c;
        if t.is_finite() && !list.is_empty() {
            c = self.through_media(c, &list, ray, t, interiors, stats, info);
        }
        if !self.scene.media.is_empty() {
            let t = if t.is_finite() { t } else { 2e10 };
            c = self.through_media(c, &self.media.atmosphere, ray, t, interiors, stats, info);
        }
        c
    }

    /// How method 3 weights its samples in this scene (by its `#version`).
    fn media_form(&self) -> super::media::Method3 {
        super::media::Method3::for_version(self.scene.settings.language_version)
    }

    /// A light's colour `lc` after the atmosphere's media and the fog between
    /// `p` and the light, for lights with `media_attenuation on` (POV-Ray dims
    /// no other).
    fn atmosphere_dims(
        &self,
        lc: Vec3,
        light: &Light,
        p: Vec3,
        ldir: Vec3,
        ldist: f64,
        time: f64,
    ) -> Vec3 {
        let lp = light.photons;
        if !lp.media_attenuation || lp.media_interaction_off {
            return lc;
        }
        let mut lc = lc;
        if !self.scene.media.is_empty() {
            lc = lc.mul_elem(super::media::transmittance(
                self.media_form(),
                &self.media.atmosphere,
                p,
                ldir,
                ldist,
                time,
            ));
        }
        // POV-Ray puts such a light's rays through the fog too: dimmed (a
        // shadow ray gathers none of the fog's colour).
        if !self.scene.fogs.is_empty() {
            lc = self.fog(lc, &Ray::at_time(p, ldir, time), ldist, true);
        }
        lc
    }

    /// `c` seen through `list` over `[0, t]` of `ray`, lit by the lights that
    /// interact with media, through their shadow rays.
    #[allow(clippy::too_many_arguments)]
    fn through_media(
        &self,
        c: Vec3,
        list: &[super::media::MediaRef],
        ray: &Ray,
        t: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Vec3 {
        let spans = super::media::lit_spans(self.scene, ray, t);
        let time = ray.time;
        let photon_shadows = self.photons.as_ref().is_some_and(|m| !m.map.is_empty());
        let media_photons = self.photons.as_ref().filter(|m| !m.media_map.is_empty());
        let mut light_at = |i: usize, p: Vec3, info: &mut PathInfo| -> Option<(Vec3, Vec3)> {
            let light = &self.scene.lights[i];
            // Media are lit by the global lights (a light group's light only
            // its objects' surfaces).
            if light.group.is_some() {
                return None;
            }
            let (ldir, ldist) = light_ray(light, light.position, p)?;
            let lc = light.color * attenuate(light, ldir, ldist);
            let lc = self.atmosphere_dims(lc, light, p, ldir, ldist, time);
            if lc == Vec3::ZERO {
                return None;
            }
            // POV-Ray's full shadow behind a photon target reaches media
            // samples too (the photons bring the light through it).
            let ctx = ShadowContext {
                photon_block: photon_shadows.then_some(light.photons.refraction),
                interiors: Some(interiors),
                through: self.projected[i].as_ref(),
            };
            let area = light
                .area
                .filter(|a| a.size1 * a.size2 > 1 && self.options.quality >= 5 && !info.rad_ray);
            let col = match area {
                Some(a) if info.light_samples < AREA_RAY_LIMIT => {
                    self.area_light(p, light, &a, ldir, lc, ctx, stats, info, |_, col| col)
                }
                _ => self.shadow(p, ldir, ldist, lc, ctx, stats, time),
            };
            (col != Vec3::ZERO).then_some((ldir, col))
        };
        let form = self.media_form();
        let (light, through) = super::media::integrate(
            form,
            list,
            ray,
            t,
            &spans,
            media_photons,
            info,
            &mut light_at,
        );
        c.mul_elem(through) + light
    }

    /// The fogs over a ray's first `t`, as POV-Ray 3.7 computes them: each
    /// fog lets through `att = max(exp(-t · density / distance), transmit)`,
    /// filtered by its colour by `filter`, and adds `(1 − att)` of its colour;
    /// the attenuations of several fogs multiply and their colours add.
    /// Constant fog (`fog_type 1`) has density 1; ground fog (`fog_type 2`) the
    /// mean over the ray of POV-Ray's `1 / (1 + y²)` above the fog's offset (1
    /// below it), its integral along the height being `atan`. A ray that meets
    /// nothing goes POV-Ray's 10⁷ units. A camera inside a solid that is not
    /// `hollow` sees no fog, as in POV-Ray. A `shadow` ray (a light's, with
    /// `media_attenuation`) is only dimmed: POV-Ray adds no fog colour to
    /// shadow rays.
    fn fog(&self, c: Vec3, ray: &Ray, t: f64, shadow: bool) -> Vec3 {
        if self.scene.fogs.is_empty() || self.world.camera_in_solid {
            return c;
        }
        let t = if t.is_finite() { t } else { 1e7 };
        let (mut through, mut added) = (Vec3::ONE, Vec3::ZERO);
        let width = t * ray.direction.length();
        for f in &self.scene.fogs {
            let density = f.ground.map_or(1.0, |g| {
                let y0 = (ray.origin.dot(g.up) - g.offset) / g.alt;
                let y1 = (ray.at(t).dot(g.up) - g.offset) / g.alt;
                ground_fog_density(y0, y1)
            });
            // POV-Ray's turbulent fog: the noise at the span's middle thins it,
            // less so the longer the span.
            let width = match &f.turbulence {
                None => width,
                Some(tb) => {
                    let p = ray.at(0.5 * t).mul_elem(tb.vector);
                    let k = (-width / f.distance).exp();
                    let turb = crate::noise::Turb {
                        octaves: tb.octaves,
                        omega: tb.omega,
                        lambda: tb.lambda,
                    };
                    let v = crate::noise::turbulence(p, &turb, tb.generator);
                    width * (1.0 - k * (v * tb.depth).min(1.0))
                }
            };
            let att = (-width * density / f.distance).exp().max(f.color.transmit);
            let filter = f.color.filter;
            through *= (Vec3::ONE * (1.0 - filter) + f.color.rgb * filter) * att;
            if !shadow {
                added += f.color.rgb * (1.0 - att);
            }
        }
        added + through * c
    }

    /// The colour a ray brings back from `hit`: its texture's, or for a
    /// patterned texture the textures it blends there, each shaded in full
    /// (lights, reflection, refraction) and weighted, as POV-Ray does.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        ray: &Ray,
        hit: &Hit,
        level: u32,
        weight: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Vec3 {
        // The point and the surface's normal, once for all the textures.
        let p = ray.at(hit.t);
        let n = self.world.normal(hit, p);
        let from_inside = n.dot(ray.direction) > 0.0;
        let material = self.world.material(hit);
        let surface =
            SurfaceHit::new(p, n, ray.direction).with_uv(self.world.uv_for(material, hit, p));
        let (textures, tp) = material.textures_at(p, hit.time, from_inside, Some(&surface));
        // An average whose weights are all 0 shows nothing (black).
        let Some(&(_, first)) = textures.first() else {
            return Vec3::ZERO;
        };
        let at = Shading {
            p,
            n,
            texture: first,
            tp,
            surface,
        };
        if textures.len() == 1 {
            return self.shade_texture(ray, hit, level, weight, interiors, stats, info, at);
        }
        let mut c = Vec3::ZERO;
        for &(w, texture) in &textures {
            let at = Shading { texture, ..at };
            c += self.shade_texture(ray, hit, level, weight, interiors, stats, info, at) * w;
        }
        c
    }

    /// [`Whitted::shade`] with one plain (possibly layered) texture.
    #[allow(clippy::too_many_arguments)]
    fn shade_texture(
        &self,
        ray: &Ray,
        hit: &Hit,
        level: u32,
        weight: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
        at: Shading<'_>,
    ) -> Vec3 {
        let settings = &self.scene.settings;
        let d = ray.direction;
        let Shading {
            p,
            mut n,
            texture,
            tp,
            surface,
        } = at;
        let surface = Some(&surface);
        let from_inside = n.dot(d) > 0.0;
        if from_inside {
            n = -n;
        }
        let material = self.world.material(hit);
        let layers = texture_layers(texture);
        let q = self.options.quality;
        if q < 2 {
            // POV-Ray's Q_FULL_AMBIENT: the top layer's pigment, opaque, unlit.
            return eval_pigment_at(&texture.pigment, tp, surface).rgb;
        }
        // `normal { }` perturbations (each layer lights with its own; reflection and
        // refraction use the top layer's).
        // POV-Ray perturbs the normal that faces the ray.
        let perturbed = |nm: &luz_scene::Normal| {
            let space = material.texture_space(from_inside).at(hit.time);
            perturb_normal(nm, tp, n, &space, surface)
        };
        let facing = n;
        let mut top_n = None;

        let mut result = Vec3::ZERO;
        let mut fil_col = Vec3::ONE;
        let mut trans = 1.0f64;
        let mut reflections: [Option<PendingReflection>; 8] = [None; 8];
        let mut top_finish: Option<&Finish> = None;
        let cos_i = -d.dot(n);
        let interior = &material.interior;
        let entering = !interiors.contains(material.interior_id);
        // POV-Ray's radiosity: the light gathered here, once per hit (at the first
        // layer that would show it), while below the recursion limit.
        let cache = self
            .irradiance
            .as_ref()
            .filter(|c| info.rad_depth < c.settings.recursion_limit);
        let mut gathered: Option<Rgb> = None;
        // POV-Ray 3.7 leaves `ambient` out with radiosity on (older versions add it).
        let keep_ambient = self.irradiance.is_none()
            || !(settings.version_given && settings.language_version >= 3.7 - 1e-9);
        let adc = self.adc_bailout(info);
        // POV-Ray's photons: gathered once per hit (at the raw normal), used
        // by every layer that shows diffuse light or highlights.
        let collects = self.photons.is_some() && !material.photons.no_collect;
        let photon_shadows = std::mem::replace(&mut info.photon_shadows, collects);
        let mut photon_gather: Option<Option<f64>> = None;
        let mut near = if collects {
            PHOTON_NEAR.with(|c| std::mem::take(&mut *c.borrow_mut()))
        } else {
            crate::photon_map::Nearest::default()
        };
        for (li, layer) in layers.rev().enumerate() {
            if trans <= settings.adc_bailout {
                break;
            }
            let c = eval_pigment_at(&layer.pigment, tp, surface);
            let f = &layer.finish;
            let ln = match layer.normal.as_deref() {
                Some(nm) if q >= 8 => perturbed(nm),
                _ => n,
            };
            if top_finish.is_none() {
                top_finish = Some(f);
                top_n = Some(ln);
            }
            let w_layer = weight * trans;
            let refl = reflectivity(f, cos_i, entering, interiors.last_ior(), interior.ior);
            if let Some(r) = refl {
                if li < reflections.len() {
                    let mut color = r;
                    if f.reflection.metallic > 0.0 {
                        let fr = metallic_fresnel(cos_i);
                        color = color.mul_elem(
                            Vec3::ONE + (c.rgb - Vec3::ONE) * (f.reflection.metallic * (1.0 - fr)),
                        );
                    }
                    reflections[li] = Some(PendingReflection {
                        weight: w_layer * color.max_component(),
                        color,
                        exponent: f.reflection.exponent,
                    });
                }
            }
            let att = if self.options.legacy_filter {
                1.0 - (c.filter * c.rgb.max_component() + c.transmit)
            } else {
                1.0 - c.filter - c.transmit
            };
            // The hybrid: the solution's diffuse radiance for the top layer's
            // ambient, emission and diffuse; highlights from the lights as before.
            let from_solution = self.radiosity.as_ref().map(|s| {
                if li == 0 {
                    s.diffuse_radiance(p, n)
                } else {
                    Some(Rgb::BLACK)
                }
            });
            let mut local;
            if let Some(Some(b)) = from_solution {
                local = Vec3::from(b);
                let highlights = Finish { diffuse: 0.0, ..*f };
                local += self.direct_light(
                    p,
                    d,
                    ln,
                    &c,
                    &highlights,
                    att,
                    material,
                    interiors,
                    stats,
                    info,
                );
            } else {
                local = if keep_ambient {
                    c.rgb.mul_elem(f.ambient.mul_elem(settings.ambient_light)) * att
                } else {
                    Vec3::ZERO
                };
                if let Some(cache) = cache {
                    let seen = fil_col.mul_elem(c.rgb);
                    let k = (seen.x * 0.297 + seen.y * 0.589 + seen.z * 0.114) * att * f.diffuse;
                    if gathered.is_none() && k > adc {
                        let rn = if cache.settings.normal { ln } else { n };
                        let l = self.radiosity_at(cache, p, rn, weight * k, interiors, stats, info);
                        gathered = Some(cache.ambient(l));
                    }
                    if let Some(a) = gathered {
                        local += c.rgb.mul_elem(Vec3::from(a)) * (att * f.diffuse);
                    }
                }
                local += c.rgb.mul_elem(f.emission) * att;
                local += self.direct_light(p, d, ln, &c, f, att, material, interiors, stats, info);
                if let (true, Some(pm)) = (collects, &self.photons) {
                    if f.diffuse != 0.0 || f.specular != 0.0 || f.phong != 0.0 {
                        let r2 = *photon_gather.get_or_insert_with(|| pm.gather(p, n, &mut near));
                        if let Some(r2) = r2 {
                            local +=
                                photon_light(pm, &near, r2, d, n, ln, &c, f, att, info.rad_ray);
                        }
                    }
                }
            }
            result += local.mul_elem(fil_col);
            fil_col = fil_col.mul_elem(c.rgb * c.filter + Vec3::splat(c.transmit));
            if f.conserve_energy {
                if let Some(r) = refl {
                    fil_col = fil_col.mul_elem(Vec3::ONE - r).max(Vec3::ZERO);
                }
            }
            trans = (fil_col.x * 0.297 + fil_col.y * 0.589 + fil_col.z * 0.114)
                .abs()
                .min(1.0);
        }

        info.photon_shadows = photon_shadows;
        if collects {
            PHOTON_NEAR.with(|c| *c.borrow_mut() = near);
        }
        let n = top_n.unwrap_or(n);
        let mut total_internal = false;
        let mut secondary = false;
        if trans > settings.adc_bailout && q >= 6 {
            let w = weight * fil_col.abs().max_component();
            if w >= settings.adc_bailout {
                secondary = true;
                let (col, tir) =
                    self.transmit(ray, p, n, facing, hit, level, w, interiors, stats, info);
                let mut att_col = Vec3::ONE;
                if !entering && interior.fade_distance.abs() > 1e-10 {
                    att_col = fade(
                        interior.fade_distance,
                        interior.fade_power,
                        interior.fade_color,
                        hit.t,
                    );
                }
                total_internal = tir;
                if tir {
                    result += att_col.mul_elem(col);
                } else {
                    result += att_col.mul_elem(col).mul_elem(fil_col);
                }
            }
        }
        for (li, r) in reflections.iter().enumerate().filter(|_| q >= 8) {
            let Some(r) = r else { continue };
            if li == 0 && total_internal {
                continue;
            }
            if r.weight < settings.adc_bailout {
                continue;
            }
            secondary = true;
            let rdir = pov_reflection(d, n, facing);
            stats.reflected += 1;
            let rr = Ray::at_time(p, rdir, ray.time);
            let col = self.trace(
                &rr,
                level + 1,
                r.weight,
                interiors,
                RayKind::Reflected,
                stats,
                info,
            );
            let col = if r.exponent != 1.0 {
                col.map(|v| v.max(0.0).powf(r.exponent))
            } else {
                col
            };
            result += r.color.mul_elem(col);
        }
        if !secondary && level == 1 {
            info.stop = StopReason::Matte;
        }
        if !secondary {
            stats.stops[1] += 1;
        }
        result
    }

    /// Refraction or straight continuation through the surface; returns the colour and
    /// whether total internal reflection happened.
    #[allow(clippy::too_many_arguments)]
    fn transmit(
        &self,
        ray: &Ray,
        p: Vec3,
        n: Vec3,
        facing: Vec3,
        hit: &Hit,
        level: u32,
        weight: f64,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> (Vec3, bool) {
        let material = self.world.material(hit);
        let id = material.interior_id;
        let ior = material.interior.ior;
        let mut next = *interiors;
        let eta = match interiors.position(id) {
            None => {
                let e = interiors.last_ior() / ior;
                next.push(id, ior);
                e
            }
            Some(i) if i + 1 == interiors.n => {
                next.remove(i);
                ior / next.last_ior()
            }
            Some(i) => {
                next.remove(i);
                1.0
            }
        };
        let d = ray.direction;
        stats.transmitted += 1;
        if (eta - 1.0).abs() < 1e-10 || !self.options.refraction {
            // Straight through; same trace level (POV-Ray's continued ray).
            let r = Ray::at_time(p, d, ray.time);
            let lvl = if (eta - 1.0).abs() < 1e-10 {
                level
            } else {
                level + 1
            };
            return (
                self.trace(&r, lvl, weight, &next, RayKind::Transmitted, stats, info),
                false,
            );
        }
        // Heckbert's formulation of Snell's law; n faces the incoming ray (a bumped
        // normal may not: turn it round, as POV-Ray does).
        let n = if d.dot(n) > 0.0 { -n } else { n };
        let c = -d.dot(n);
        let k = 1.0 + eta * eta * (c * c - 1.0);
        if k < 0.0 {
            // Total internal reflection: the transmitted weight goes to a reflected ray.
            let rdir = pov_reflection(d, n, facing);
            let r = Ray::at_time(p, rdir, ray.time);
            stats.reflected += 1;
            return (
                self.trace(
                    &r,
                    level + 1,
                    weight,
                    interiors,
                    RayKind::Reflected,
                    stats,
                    info,
                ),
                true,
            );
        }
        let t = (d * eta + n * (eta * c - k.sqrt())).normalize();
        let r = Ray::at_time(p, t, ray.time);
        (
            self.trace(
                &r,
                level + 1,
                weight,
                &next,
                RayKind::Transmitted,
                stats,
                info,
            ),
            false,
        )
    }

    /// Diffuse, phong and specular from every light, with shadows.
    #[allow(clippy::too_many_arguments)]
    fn direct_light(
        &self,
        p: Vec3,
        d: Vec3,
        n: Vec3,
        c: &Color,
        f: &Finish,
        att: f64,
        material: &crate::world::Material,
        interiors: &Interiors,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Vec3 {
        let mut out = Vec3::ZERO;
        let media_interiors = self.media.any.then_some(interiors);
        let time = info.time;
        // A radiosity sample ray sees no highlights (POV-Ray's `IsRadiosityRay`).
        let plain;
        let f = if info.rad_ray {
            plain = without_highlights(f);
            &plain
        } else {
            f
        };
        if f.diffuse == 0.0 && f.phong == 0.0 && f.specular == 0.0 {
            return out;
        }
        let two_sided = material.double_illuminate;
        for (li, light) in self.scene.lights.iter().enumerate() {
            if !material.lit_by(light.group) {
                continue;
            }
            let Some((ldir, ldist)) = light_ray(light, light.position, p) else {
                continue;
            };
            // Photon targets that refract this light's photons block it outright.
            let ctx = ShadowContext {
                photon_block: info.photon_shadows.then_some(light.photons.refraction),
                interiors: media_interiors,
                through: self.projected[li].as_ref(),
            };
            let lc = light.color * attenuate(light, ldir, ldist);
            let lc = self.atmosphere_dims(lc, light, p, ldir, ldist, time);
            if lc == Vec3::ZERO {
                continue;
            }
            if n.dot(ldir) < 1e-10 && !two_sided {
                continue;
            }
            let area = light.area.filter(|a| {
                !light.shadowless
                    && a.size1 * a.size2 > 1
                    && self.options.quality >= 5
                    && !info.rad_ray
            });
            // Past its budget of area-light rays a tree treats area lights as points.
            let area = match area {
                Some(_) if info.light_samples >= AREA_RAY_LIMIT => {
                    if !info.cut {
                        info.cut = true;
                        stats.trees_cut += 1;
                    }
                    None
                }
                a => a,
            };
            if let Some(a) = area {
                if light.area_illumination {
                    // Every point of the light shades the surface on its own.
                    out += self.area_light(p, light, &a, ldir, lc, ctx, stats, info, |dir, col| {
                        light_terms(dir, col, d, n, c, f, att, false, two_sided)
                    });
                    continue;
                }
                let shadowed =
                    self.area_light(p, light, &a, ldir, lc, ctx, stats, info, |_, col| col);
                if shadowed != Vec3::ZERO {
                    out += light_terms(ldir, shadowed, d, n, c, f, att, false, two_sided);
                }
                continue;
            }
            let lc = if light.shadowless || self.options.quality < 4 {
                // A shadowless light projected through an object still
                // passes only through it.
                match ctx.through {
                    Some(w) if projection_distance(w, p, ldir, ldist, info.time).is_none() => {
                        Vec3::ZERO
                    }
                    _ => lc,
                }
            } else {
                self.shadow(p, ldir, ldist, lc, ctx, stats, info.time)
            };
            if lc != Vec3::ZERO {
                out += light_terms(ldir, lc, d, n, c, f, att, light.shadowless, two_sided);
            }
        }
        out
    }

    /// POV-Ray's adaptive area light: the light colour `lc` as it arrives at `p`
    /// from the grid of points, each point's value being `value(direction, light
    /// through the shadow ray)`. The grid's corners are tested first; a block is
    /// split in four while it is larger than one cell and either the depth is below
    /// `adaptive` or two adjacent corners differ by more than 0.1 (sum of channel
    /// differences); a block's value is the mean of its four quarters (or corners).
    /// Points are cached, so a point shared by blocks is traced once.
    #[allow(clippy::too_many_arguments)]
    fn area_light(
        &self,
        p: Vec3,
        light: &Light,
        a: &AreaLight,
        to_center: Vec3,
        lc: Vec3,
        ctx: ShadowContext,
        stats: &mut RayStats,
        info: &mut PathInfo,
        value: impl Fn(Vec3, Vec3) -> Vec3,
    ) -> Vec3 {
        let (axis1, axis2) = if a.orient {
            orient_axes(a, to_center)
        } else {
            (a.axis1, a.axis2)
        };
        let (n1, n2) = (a.size1 as usize, a.size2 as usize);
        AREA_GRID.with(|grid| {
            let mut grid = grid.borrow_mut();
            grid.clear();
            grid.resize(n1 * n2, None);
            let mut hint = crate::world::NO_HINT;
            // The objects that can block any ray from `p` to the light's points: those
            // that meet the pyramid from `p` to the (jitter-widened) light rectangle.
            let mut cands = SHADOW_CANDIDATES.with(|c| std::mem::take(&mut *c.borrow_mut()));
            let culled = !matches!(light.kind, LightKind::Parallel { .. }) && {
                let reach = |n: usize| if n > 1 { 0.5 + 0.5 / (n - 1) as f64 } else { 0.0 } + 0.002;
                let (e1, e2) = (axis1 * reach(n1), axis2 * reach(n2));
                let c = light.position;
                let base = [c - e1 - e2, c + e1 - e2, c + e1 + e2, c - e1 + e2];
                self.world
                    .shadow_candidates(p, base, SHADOW_TOLERANCE, &mut cands)
            };
            let among = culled.then_some(&cands[..]);
            // Nothing can block: every point gives `lc` (unless the direction to each
            // point shades on its own). The jitter is still drawn and the rays counted,
            // so the image and the statistics stay the same.
            let open = culled && cands.is_empty() && !light.area_illumination;
            let mut sample = |u: usize, v: usize, info: &mut PathInfo| -> Vec3 {
                if let Some(c) = grid[u * n2 + v] {
                    return c;
                }
                let (mut ju, mut jv) = (u as f64, v as f64);
                if a.jitter {
                    ju += info.rng.next_f64() - 0.5;
                    jv += info.rng.next_f64() - 0.5;
                }
                info.light_samples += 1;
                if open {
                    stats.shadow += 1;
                    grid[u * n2 + v] = Some(lc);
                    return lc;
                }
                let offset = area_offset(a, axis1, axis2, ju, jv);
                let c = match light_ray(light, light.position + offset, p) {
                    Some((dir, dist)) => {
                        let time = info.time;
                        value(
                            dir,
                            self.shadow_cached(
                                p, dir, dist, lc, ctx, stats, &mut hint, time, among,
                            ),
                        )
                    }
                    None => Vec3::ZERO,
                };
                grid[u * n2 + v] = Some(c);
                c
            };
            let level_limit = a.adaptive.unwrap_or(100);
            let out = block(&mut sample, info, 0, 0, n1 - 1, n2 - 1, 0, level_limit);
            SHADOW_CANDIDATES.with(|c| *c.borrow_mut() = cands);
            out
        })
    }

    /// Light arriving at `p` from a light `ldist` away along `ldir`, through filtering surfaces.
    #[allow(clippy::too_many_arguments)]
    fn shadow(
        &self,
        p: Vec3,
        ldir: Vec3,
        ldist: f64,
        lc: Vec3,
        ctx: ShadowContext,
        stats: &mut RayStats,
        time: f64,
    ) -> Vec3 {
        let mut hint = crate::world::NO_HINT;
        self.shadow_cached(p, ldir, ldist, lc, ctx, stats, &mut hint, time, None)
    }

    /// [`Whitted::shadow`] with a shadow cache: `hint` is the object that blocked the
    /// previous ray of a series (an area light's points), tested first; `among`, when
    /// given, lists the only objects that can block the ray ([`World::shadow_candidates`]).
    #[allow(clippy::too_many_arguments)]
    fn shadow_cached(
        &self,
        p: Vec3,
        ldir: Vec3,
        ldist: f64,
        mut lc: Vec3,
        ctx: ShadowContext,
        stats: &mut RayStats,
        hint: &mut u32,
        time: f64,
        among: Option<&[u32]>,
    ) -> Vec3 {
        stats.shadow += 1;
        // Projected through an object: blocked unless the ray meets it, and
        // shadowed only by what lies before it (POV-Ray's projectedDepth).
        let ldist = match ctx.through {
            Some(w) => match projection_distance(w, p, ldir, ldist, time) {
                Some(d) => d,
                None => return Vec3::ZERO,
            },
            None => ldist,
        };
        let ray = Ray::at_time(p, ldir, time);
        let (t0, t1) = (SHADOW_TOLERANCE, ldist - SHADOW_TOLERANCE);
        let occluded = match among {
            Some(c) => self.world.occluded_among(&ray, t0, t1, c, hint),
            None => self.world.occluded_by(&ray, t0, t1, hint),
        };
        match occluded {
            Some(true) => return Vec3::ZERO,
            Some(false) => return lc,
            None => {}
        }
        let mut origin = p;
        let mut remaining = ldist;
        // The interiors of the ray that found the point, whichever side the
        // shadow ray leaves by (POV-Ray's light ray is a copy of that ray).
        let mut inside = ctx.interiors.copied();
        for _ in 0..64 {
            stats.shadow += 1;
            let ray = Ray::at_time(origin, ldir, time);
            let Some(hit) = self.world.intersect(
                &ray,
                SHADOW_TOLERANCE,
                remaining - SHADOW_TOLERANCE,
                RayKind::Shadow,
            ) else {
                return lc;
            };
            let q = ray.at(hit.t);
            let material = self.world.material(&hit);
            // The media of the interiors it crosses, up to this surface (POV-Ray
            // leaves the last stretch, to the light, out).
            if let Some(int) = inside.as_mut() {
                let (hollow, list) = self.media.media_of(int);
                if hollow && !list.is_empty() {
                    lc = lc.mul_elem(super::media::transmittance(
                        self.media_form(),
                        &list,
                        origin,
                        ldir,
                        hit.t,
                        time,
                    ));
                }
                int.cross(material);
            }
            if let Some(light_refraction) = ctx.photon_block {
                let op = material.photons;
                if op.target.is_some()
                    && super::pov_photons::allowed(light_refraction, op.refraction)
                {
                    return Vec3::ZERO;
                }
            }
            // A patterned texture's shadow: the texture with the largest share.
            // POV-Ray's shadow hits face their normal against the ray too.
            let surface = material.reads_surface.then(|| {
                SurfaceHit::new(q, self.world.normal(&hit, q), ldir)
                    .with_uv(self.world.uv_for(material, &hit, q))
            });
            let (texture, tp) = material.texture_at_hit(q, time, false, surface.as_ref());
            let interior = &material.interior;
            // POV-Ray's `ComputeShadowTexture`: faked caustics brighten light crossing
            // a surface near its normal, and light leaving an interior is faded by the
            // distance it travelled inside.
            let n = if interior.caustics != 0.0 || interior.fade_distance.abs() > 1e-10 {
                Some(self.world.normal(&hit, q))
            } else {
                None
            };
            let mut f = Vec3::ONE;
            for layer in texture_layers(texture) {
                let c = eval_pigment_at(&layer.pigment, tp, surface.as_ref());
                f = f.mul_elem(c.rgb * c.filter + Vec3::splat(c.transmit));
                if let (Some(n), true) = (n, interior.caustics != 0.0) {
                    // At the layer's perturbed normal (the bumps make the
                    // caustics), facing the shadow ray as POV-Ray's does.
                    let n = match layer.normal.as_deref() {
                        Some(nm) if self.options.quality >= 8 => {
                            let facing = if n.dot(ldir) > 0.0 { -n } else { n };
                            let space = material.texture_space(false).at(time);
                            perturb_normal(nm, tp, facing, &space, surface.as_ref())
                        }
                        _ => n,
                    };
                    // POV-Ray's parser keeps `caustics C` as the exponent 45·C.
                    f *= 1.0 + n.dot(ldir).abs().powf(45.0 * interior.caustics);
                }
            }
            if let Some(n) = n {
                let leaving = n.dot(ldir) > 0.0;
                if leaving && interior.fade_power > 0.0 && interior.fade_distance.abs() > 1e-10 {
                    f = f.mul_elem(fade(
                        interior.fade_distance,
                        interior.fade_power,
                        interior.fade_color,
                        hit.t,
                    ));
                }
            }
            lc = lc.mul_elem(f);
            if lc.max_component() <= 0.0 {
                return Vec3::ZERO;
            }
            origin = q;
            remaining -= hit.t;
        }
        lc
    }
}

thread_local! {
    /// Per-thread buffer of the photons gathered at one hit.
    static PHOTON_NEAR: std::cell::RefCell<crate::photon_map::Nearest> = std::cell::RefCell::new(crate::photon_map::Nearest::default());
    /// Per-thread list of the objects that can shadow one shading point from an area light.
    static SHADOW_CANDIDATES: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
    /// Per-thread cache of an area light's point values at one shading point.
    static AREA_GRID: std::cell::RefCell<Vec<Option<Vec3>>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// One block `[u1, u2] x [v1, v2]` of the adaptive area-light recursion.
#[allow(clippy::too_many_arguments)]
fn block(
    sample: &mut impl FnMut(usize, usize, &mut PathInfo) -> Vec3,
    info: &mut PathInfo,
    u1: usize,
    v1: usize,
    u2: usize,
    v2: usize,
    level: u32,
    level_limit: u32,
) -> Vec3 {
    let mut c = [
        sample(u1, v1, info),
        sample(u2, v1, info),
        sample(u1, v2, info),
        sample(u2, v2, info),
    ];
    if u2 - u1 > 1 || v2 - v1 > 1 {
        let far = |a: Vec3, b: Vec3| {
            let d = (a - b).abs();
            d.x + d.y + d.z > 0.1
        };
        if level < level_limit
            || far(c[0], c[1])
            || far(c[1], c[3])
            || far(c[3], c[2])
            || far(c[2], c[0])
        {
            let (ul, uh) = ((u1 + u2) / 2, (u1 + u2).div_ceil(2));
            let (vl, vh) = ((v1 + v2) / 2, (v1 + v2).div_ceil(2));
            c[0] = block(sample, info, u1, v1, ul, vl, level + 1, level_limit);
            c[1] = block(sample, info, uh, v1, u2, vl, level + 1, level_limit);
            c[2] = block(sample, info, u1, vh, ul, v2, level + 1, level_limit);
            c[3] = block(sample, info, uh, vh, u2, v2, level + 1, level_limit);
        }
    }
    (c[0] + c[1] + c[2] + c[3]) * 0.25
}

/// Diffuse, phong and specular of one light arriving along `ldir` with colour `lc`
/// (highlights left out for shadowless lights, as POV-Ray does). `two_sided`:
/// POV-Ray's `double_illuminate`, a light behind the surface lights it too
/// (its diffuse by the cosine's magnitude).
#[allow(clippy::too_many_arguments)]
pub(crate) fn light_terms(
    ldir: Vec3,
    lc: Vec3,
    d: Vec3,
    n: Vec3,
    c: &Color,
    f: &Finish,
    att: f64,
    shadowless: bool,
    two_sided: bool,
) -> Vec3 {
    let mut out = Vec3::ZERO;
    let mut cos_l = n.dot(ldir);
    if cos_l < 1e-10 {
        if !two_sided {
            return out;
        }
        cos_l = cos_l.abs();
    }
    if f.diffuse != 0.0 {
        let k = with_brilliance(cos_l, f.brilliance) * f.diffuse * att;
        out += c.rgb.mul_elem(lc) * k;
    }
    if shadowless {
        return out;
    }
    let lc_hl = if f.metallic > 0.0 {
        let fr = metallic_fresnel(cos_l);
        lc.mul_elem(Vec3::ONE + (c.rgb - Vec3::ONE) * (f.metallic * (1.0 - fr)))
    } else {
        lc
    };
    if f.phong > 0.0 {
        let r = reflect_direction(d, n);
        let cr = r.dot(ldir);
        // cr^n <= exp(n (cr - 1)): skip the power where it is below e^-24.
        if cr > 0.0 && (f.phong_size < 60.0 || cr > 0.0008) && f.phong_size * (1.0 - cr) < 24.0 {
            out += lc_hl * (f.phong * cr.powf(f.phong_size));
        }
    }
    if f.specular > 0.0 {
        let h = (ldir - d) * 0.5;
        let hl = h.length();
        if hl > 0.0 {
            let ch = h.dot(n) / hl;
            let e = 1.0 / f.roughness;
            // ch^e <= exp(e (ch - 1)): skip the power where it is below e^-24.
            if ch > 0.0 && e * (1.0 - ch) < 24.0 {
                out += lc_hl * (f.specular * ch.powf(e));
            }
        }
    }
    out
}

/// The diffuse term's cosine of the light, shaped by `brilliance` (the power
/// taken only where it changes it).
#[inline]
fn with_brilliance(cos_l: f64, brilliance: f64) -> f64 {
    if brilliance == 1.0 {
        cos_l
    } else {
        cos_l.powf(brilliance)
    }
}

/// POV-Ray's photons at a hit: each gathered photon a light of its power
/// (divided by `max(N·L, 0.1)` at the raw normal `n`) from its direction,
/// through the layer's diffuse and highlights at normal `ln`; the sum over
/// the gather disc's area `π r²`.
#[allow(clippy::too_many_arguments)]
fn photon_light(
    pm: &super::pov_photons::PovPhotonMap,
    near: &crate::photon_map::Nearest,
    r2: f64,
    d: Vec3,
    n: Vec3,
    ln: Vec3,
    c: &Color,
    f: &Finish,
    att: f64,
    rad_ray: bool,
) -> Vec3 {
    let plain;
    let f = if rad_ray {
        plain = without_highlights(f);
        &plain
    } else {
        f
    };
    let photons = pm.map.photons();
    let area = std::f64::consts::PI * r2;
    if f.phong <= 0.0 && f.specular <= 0.0 {
        // Diffuse alone (most photon-collecting surfaces): light_terms' sum
        // with the pigment and the constant factors taken out of it.
        if f.diffuse == 0.0 {
            return Vec3::ZERO;
        }
        let mut sum = Vec3::ZERO;
        for &(_, i) in &near.found {
            let ph = &photons[i as usize];
            let l = ph.incoming_dir();
            let cos_l = ln.dot(l);
            if cos_l < 1e-10 {
                continue;
            }
            let shaped = with_brilliance(cos_l, f.brilliance);
            let k = n.dot(l).clamp(0.1, 1.0);
            sum += Vec3::from(ph.flux()) * (shaped / k);
        }
        return c.rgb.mul_elem(sum) * (f.diffuse * att / area);
    }
    let mut sum = Vec3::ZERO;
    for &(_, i) in &near.found {
        let ph = &photons[i as usize];
        let l = ph.incoming_dir();
        let pw = Vec3::from(ph.flux());
        let k = n.dot(l).clamp(0.1, 1.0);
        sum += light_terms(l, pw / k, d, ln, c, f, att, false, false);
    }
    sum / area
}

/// The finish without phong and specular (what a radiosity sample ray sees).
fn without_highlights(f: &Finish) -> Finish {
    Finish {
        phong: 0.0,
        specular: 0.0,
        ..*f
    }
}

/// The layers of a texture, bottom first.
pub(crate) fn texture_layers(t: &Texture) -> impl DoubleEndedIterator<Item = &Texture> {
    std::iter::once(t).chain(t.layers.iter())
}

/// `d - 2 (d.n) n`.
#[inline]
fn reflect_direction(d: Vec3, n: Vec3) -> Vec3 {
    d.reflect(n)
}

/// The direction of a reflected ray about the (perturbed) normal `n`, kept
/// out of the surface whose own normal, facing the ray, is `facing`, as
/// POV-Ray's ComputeReflection keeps it: a ray sent into the surface is
/// reflected about the surface's normal instead where it also goes behind
/// `n`, and otherwise mirrored back out across the surface.
fn pov_reflection(d: Vec3, n: Vec3, facing: Vec3) -> Vec3 {
    let r = reflect_direction(d, n);
    let into = r.dot(facing);
    if into >= 0.0 {
        return r.normalize();
    }
    if r.dot(n) < 0.0 {
        reflect_direction(d, facing).normalize()
    } else {
        (r - facing * (2.0 * into)).normalize()
    }
}

/// Interior fading over a distance.
pub(crate) fn fade(distance: f64, power: f64, color: Vec3, dist: f64) -> Vec3 {
    if power >= 1000.0 {
        (Vec3::ONE - color).map(|c| (-c * dist / distance).exp())
    } else {
        color + (Vec3::ONE - color) / (1.0 + (dist / distance).powf(power))
    }
}

/// The approximate Fresnel term POV-Ray uses to tint metallic highlights.
pub(crate) fn metallic_fresnel(cos: f64) -> f64 {
    let x = cos.clamp(-1.0, 1.0).acos() / std::f64::consts::FRAC_PI_2;
    (0.014567225 / ((x - 1.12) * (x - 1.12)) - 0.011612903).clamp(0.0, 1.0)
}

/// The reflection colour of a finish at incidence `cos_i`, or `None` when it does not reflect.
pub(crate) fn reflectivity(
    f: &Finish,
    cos_i: f64,
    entering: bool,
    outside_ior: f64,
    ior: f64,
) -> Option<Vec3> {
    let r = &f.reflection;
    if r.is_zero() {
        return None;
    }
    if !r.fresnel {
        let frac = (1.0 - cos_i).max(0.0).powf(r.falloff);
        return Some(if frac == 0.0 {
            r.min
        } else if frac == 1.0 {
            r.max
        } else {
            r.max * frac + r.min * (1.0 - frac)
        });
    }
    let n = if entering {
        ior / outside_ior
    } else {
        outside_ior / ior
    };
    let c = cos_i;
    let g2 = n * n + c * c - 1.0;
    let fr = if g2 > 0.0 {
        let g = g2.sqrt();
        let a = (g - c) / (g + c);
        let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
        (0.5 * a * a * (1.0 + b * b)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let out = r.max * fr + r.min * (1.0 - fr);
    (out.max_component() > 0.0).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{chi_square, SampleRng};

    fn area(size: u32, jitter: bool, circular: bool) -> AreaLight {
        AreaLight {
            axis1: Vec3::new(2.0, 0.0, 0.0),
            axis2: Vec3::new(0.0, 0.0, 2.0),
            size1: size,
            size2: size,
            adaptive: None,
            jitter,
            circular,
            orient: false,
        }
    }

    /// Jittered points of every grid cell, mapped to the light: (x, z) in axis units.
    fn jittered_points(a: &AreaLight, rounds: usize) -> Vec<(f64, f64)> {
        let mut rng = SampleRng::from_seed(3);
        let mut out = Vec::new();
        for _ in 0..rounds {
            for u in 0..a.size1 {
                for v in 0..a.size2 {
                    let ju = u as f64 + rng.next_f64() - 0.5;
                    let jv = v as f64 + rng.next_f64() - 0.5;
                    let o = area_offset(a, a.axis1, a.axis2, ju, jv);
                    out.push((o.x / 2.0, o.z / 2.0));
                }
            }
        }
        out
    }

    #[test]
    fn jittered_area_points_are_uniform_by_chi_square() {
        // POV-Ray's jitter moves each point within its cell, the cells centred on
        // the grid points: together they cover the rectangle grown by half a cell.
        let a = area(5, true, false);
        let half = 0.5 + 0.5 / 4.0;
        let pts = jittered_points(&a, 4000);
        let nb = 20;
        let mut bins = vec![0u64; nb * nb];
        for (x, z) in pts {
            assert!(x.abs() <= half && z.abs() <= half);
            let i = (((x + half) / (2.0 * half)) * nb as f64).min(nb as f64 - 1.0) as usize;
            let j = (((z + half) / (2.0 * half)) * nb as f64).min(nb as f64 - 1.0) as usize;
            bins[i * nb + j] += 1;
        }
        let s = chi_square::statistic(&bins);
        assert!(s < chi_square::critical(nb * nb - 1), "chi2 {s}");
    }

    #[test]
    fn circular_area_points_follow_povrays_disc_mapping() {
        // The square's concentric rings become circles: a point at max-norm r and
        // angle t lands at radius r, so the density in angle is 1/max(|cos|,|sin|)^2.
        // Expected share of a polar bin (r1..r2, t1..t2): the area of its preimage.
        let a = area(6, true, true);
        let pts = jittered_points(&a, 3000);
        let half = 0.5 + 0.5 / 5.0 + 0.001 * 2.0;
        let (nr, nt) = (6usize, 16usize);
        let mut bins = vec![0u64; nr * nt];
        let n = pts.len() as f64;
        for (x, z) in &pts {
            let r = (x * x + z * z).sqrt();
            assert!(r <= half + 1e-9, "outside the disc: {r}");
            let t = z.atan2(*x).rem_euclid(std::f64::consts::TAU);
            let i = ((r / half) * nr as f64).min(nr as f64 - 1.0) as usize;
            let j = ((t / std::f64::consts::TAU) * nt as f64).min(nt as f64 - 1.0) as usize;
            bins[i * nt + j] += 1;
        }
        // Square side before mapping: the jittered grid covers [-g, g]^2 shifted by 0.001.
        let g = 0.5 + 0.5 / 5.0;
        let total_area = (2.0 * g) * (2.0 * g);
        let mut stat = 0.0;
        let mut used = 0;
        for i in 0..nr {
            for j in 0..nt {
                let (r1, r2) = (
                    half * i as f64 / nr as f64,
                    half * (i + 1) as f64 / nr as f64,
                );
                let (t1, t2) = (
                    std::f64::consts::TAU * j as f64 / nt as f64,
                    std::f64::consts::TAU * (j + 1) as f64 / nt as f64,
                );
                // Preimage area, ignoring the 0.001 shift (tiny against the bins):
                // integral of s(t)^2 (r2^2 - r1^2) / 2 dt, s = 1 / max(|cos|, |sin|),
                // clipped to the square's max-norm radius g.
                let (a1, a2) = (r1.min(g), r2.min(g));
                let steps = 200;
                let mut area_part = 0.0;
                for k in 0..steps {
                    let t = t1 + (t2 - t1) * (k as f64 + 0.5) / steps as f64;
                    let sn = 1.0 / t.cos().abs().max(t.sin().abs());
                    area_part += sn * sn * (a2 * a2 - a1 * a1) / 2.0 * (t2 - t1) / steps as f64;
                }
                let e = n * area_part / total_area;
                if e >= 5.0 {
                    stat += (bins[i * nt + j] as f64 - e).powi(2) / e;
                    used += 1;
                }
            }
        }
        assert!(used > 40);
        assert!(
            stat < chi_square::critical(used - 1),
            "chi2 {stat} over {used} bins"
        );
    }

    #[test]
    fn adaptive_blocks_test_corners_first_and_subdivide_where_they_differ() {
        let run = |n: usize, limit: u32, f: &dyn Fn(usize, usize) -> Vec3| {
            let mut seen = vec![false; n * n];
            let mut calls = 0;
            let mut info = PathInfo::default();
            let mut sample = |u: usize, v: usize, _: &mut PathInfo| {
                if !seen[u * n + v] {
                    seen[u * n + v] = true;
                    calls += 1;
                }
                f(u, v)
            };
            let c = block(&mut sample, &mut info, 0, 0, n - 1, n - 1, 0, limit);
            (c, calls)
        };
        let lit = |_: usize, _: usize| Vec3::ONE;
        assert_eq!(run(8, 0, &lit), (Vec3::ONE, 4));
        // `adaptive 1` splits once regardless: the 3 x 3 corners of the quarters... as
        // POV-Ray's 8 x 8 grid has them (0, 3, 4, 7 on each axis).
        assert_eq!(run(8, 1, &lit).1, 16);
        // Without `adaptive` (level limit 100) every point is tested.
        assert_eq!(run(8, 100, &lit).1, 64);
        // A shadow edge at u = 5: blocks that straddle it subdivide.
        let edge = |u: usize, _: usize| if u < 5 { Vec3::ZERO } else { Vec3::ONE };
        let (c, calls) = run(8, 0, &edge);
        assert!(calls > 4 && calls < 64, "{calls}");
        assert!((c.x - 3.0 / 8.0).abs() < 0.2, "{c:?}");
    }

    #[test]
    fn snell_and_critical_angle() {
        // Glass to air at 30 degrees: sin(t) = 1.5 sin(30) = 0.75.
        let n = Vec3::new(0.0, 1.0, 0.0);
        let a = 30f64.to_radians();
        let d = Vec3::new(a.sin(), -a.cos(), 0.0);
        let eta: f64 = 1.5;
        let c = -d.dot(n);
        let k = 1.0 + eta * eta * (c * c - 1.0);
        assert!(k > 0.0);
        let t = (d * eta + n * (eta * c - k.sqrt())).normalize();
        assert!((t.x - 0.75).abs() < 1e-12);
        // Past the critical angle asin(1/1.5) = 41.81 degrees: total internal reflection.
        let crit = (1.0f64 / 1.5).asin();
        for (deg, tir) in [
            (crit.to_degrees() - 0.01, false),
            (crit.to_degrees() + 0.01, true),
        ] {
            let a = f64::to_radians(deg);
            let d = Vec3::new(a.sin(), -a.cos(), 0.0);
            let c = -d.dot(n);
            let k = 1.0 + eta * eta * (c * c - 1.0);
            assert_eq!(k < 0.0, tir, "at {deg} degrees");
        }
    }

    #[test]
    fn reflection_formula() {
        let d = Vec3::new(1.0, -1.0, 0.0).normalize();
        let r = reflect_direction(d, Vec3::Y);
        assert!((r - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-12);
    }

    #[test]
    fn fade_formula() {
        // Notes: d 0.5, thickness 1, p=2 -> 0.2.
        let f = fade(0.5, 2.0, Vec3::ZERO, 1.0);
        assert!((f.x - 0.2).abs() < 1e-12);
    }

    #[test]
    fn fresnel_at_normal_incidence() {
        let f = Finish {
            reflection: luz_scene::Reflection {
                min: Vec3::ZERO,
                max: Vec3::ONE,
                fresnel: true,
                ..Default::default()
            },
            ..Finish::default()
        };
        let r = reflectivity(&f, 1.0, true, 1.0, 1.5).unwrap();
        assert!((r.x - 0.04).abs() < 1e-9, "{r:?}");
    }
}

/// The mean density of POV-Ray's ground fog between heights `a` and `b` (in
/// units of `fog_alt` above `fog_offset`): 1 below 0, `1 / (1 + y²)` above, whose
/// integral is `atan(y)`; the part below 0 counts as its length.
fn ground_fog_density(a: f64, b: f64) -> f64 {
    let integral = |y: f64| if y <= 0.0 { y } else { y.atan() };
    if (a - b).abs() > 1e-10 {
        (integral(b) - integral(a)) / (b - a)
    } else if a <= 0.0 {
        1.0
    } else {
        1.0 / (1.0 + a * a)
    }
}

#[cfg(test)]
mod fog_tests {
    use super::ground_fog_density;

    /// The mean density over a height span, against a midpoint sum.
    #[test]
    fn ground_fog_density_is_the_mean_of_povrays_profile() {
        let profile = |y: f64| if y <= 0.0 { 1.0 } else { 1.0 / (1.0 + y * y) };
        for (a, b) in [
            (-2.0, -1.0),
            (-1.0, 3.0),
            (0.5, 4.0),
            (5.0, 0.2),
            (2.0, 2.0),
        ] {
            let n = 100_000;
            let sum: f64 = (0..n)
                .map(|i| profile(a + (b - a) * (i as f64 + 0.5) / n as f64))
                .sum();
            let mean = if a == b { profile(a) } else { sum / n as f64 };
            let got = ground_fog_density(a, b);
            assert!((got - mean).abs() < 1e-6, "{a}..{b}: {got} against {mean}");
        }
    }
}

/// A camera ray's key: its origin's, direction's and moment's bits.
fn ray_key(ray: &Ray) -> [u64; 7] {
    let (o, d) = (ray.origin, ray.direction);
    [o.x, o.y, o.z, d.x, d.y, d.z, ray.time].map(f64::to_bits)
}

/// What [`Whitted::shade`] hands each texture it shades: the hit point, the
/// surface's (unflipped) normal there, the plain texture and its texture-space point.
#[derive(Clone, Copy)]
struct Shading<'a> {
    p: Vec3,
    n: Vec3,
    texture: &'a luz_scene::Texture,
    tp: Vec3,
    /// The hit as `slope` and `aoi` read it.
    surface: SurfaceHit,
}
