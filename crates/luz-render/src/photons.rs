//! Photon tracing (Jensen 2001; issue 13's first steps): photons leave the
//! scene's lights by their power, bounce by the surfaces' BSDFs with Russian
//! roulette, and are stored where they meet a diffuse (non-delta) surface after
//! at least one bounce, in two maps: the **caustic map** (every bounce before
//! the store was specular: light through glass or off a mirror) and the
//! **global map** (all of them). Direct light (a photon's first hit) is not
//! stored: it is computed by rays where the maps are used.
//!
//! Units: a photon carries flux, W per channel; the light's emitted power is
//! shared among the photons emitted, `Φ = Le cos / (p_light p_position
//! p_direction N)`. A refraction's radiance compression (1/η², which the BSDF's
//! weight carries for radiance) does not apply to flux and is taken back out.
//!
//! **Russian roulette**: after each bounce a photon survives with probability
//! `q = min(1, max(Φ') / max(Φ))` (Φ' its flux after the BSDF's weight) and goes
//! on with `Φ' / q`, so a surviving photon keeps about its flux, as Jensen's
//! roulette over Kd, Ks and Kt does, and the estimate stays unbiased.
//!
//! **Media** (POV-Ray's `media`, see [`crate::integrator::volume`]): photons
//! fly through them by delta tracking; where one scatters after at least one
//! bounce it is stored in the **volume map** (and, when every bounce before
//! was specular, in the **volume caustic map**) with its flux (times the
//! tracking's weight, so the stored flux per volume estimates `σs` times the
//! flux passing) and goes on in a direction drawn from the phase functions. A
//! photon scattered straight from a POV-Ray `light_source` takes that light's
//! factor for media (`k(μ)/π` against the phase function's density), as the
//! path tracer's next-event estimation does. Before its first scattering, a
//! photon of a `shadowless` light passes media by, and one of a light with
//! `media_interaction off` ends where a medium would scatter it, as the path
//! tracer's shadow rays and medium points see those lights.
//!
//! Deterministic on any thread count: photons are traced in chunks, each with
//! its own random numbers, and the chunks' photons joined in order.

use std::sync::atomic::{AtomicBool, Ordering};

use luz_math::Ray;
use luz_scene::Scene;
use rayon::prelude::*;

use crate::color::Rgb;
use crate::integrator::media::{MediaList, MediaTable};
use crate::integrator::volume::{self, Flight, PhaseMix};
use crate::integrator::whitted::Interiors;
use crate::lights::{Light, Lights};
use crate::material::closure;
use crate::photon_map::{Photon, PhotonMap};
use crate::sampling::{mix64, SampleRng};
use crate::world::{RayKind, World};

/// Settings of a photon pass.
#[derive(Clone, Copy, Debug)]
pub struct PhotonOptions {
    /// Photons emitted.
    pub count: usize,
    /// Most bounces a photon makes.
    pub max_depth: u32,
    /// Which photons: each seed traces another set (0: the default set).
    pub seed: u64,
    /// Photons meet the scene's media (`--method sppm`, which renders no
    /// media yet, traces them as if there were none).
    pub media: bool,
}

impl Default for PhotonOptions {
    fn default() -> Self {
        PhotonOptions {
            count: 200_000,
            max_depth: 8,
            seed: 0,
            media: true,
        }
    }
}

/// The photon maps of a scene.
#[derive(Clone, Debug, Default)]
pub struct PhotonMaps {
    /// Photons whose every bounce was specular (caustics).
    pub caustic: PhotonMap,
    /// Every stored photon.
    pub global: PhotonMap,
    /// Photons scattered by media after a bounce.
    pub volume: PhotonMap,
    /// Those of them whose every bounce before was specular (light focused
    /// into a medium by glass or mirrors).
    pub volume_caustic: PhotonMap,
    /// Photons emitted.
    pub emitted: usize,
    /// The flux the photons carried out of the lights, W per channel (an
    /// estimate of the lights' power).
    pub emitted_flux: Rgb,
}

/// Photons a chunk traces (its own random sequence).
const CHUNK: usize = 4096;

/// What one chunk traced.
#[derive(Default)]
struct Stored {
    caustic: Vec<Photon>,
    global: Vec<Photon>,
    volume: Vec<Photon>,
    volume_caustic: Vec<Photon>,
    /// The flux emitted.
    flux: Rgb,
}

/// Trace `options.count` photons from the lights of `scene` and build the maps.
pub fn trace(
    world: &World,
    scene: &Scene,
    options: PhotonOptions,
    cancel: &AtomicBool,
) -> Result<PhotonMaps, String> {
    let lights = Lights::build(world, scene, false);
    let n = options.count;
    if lights.lights.is_empty() || n == 0 {
        return Ok(PhotonMaps {
            emitted: n,
            ..PhotonMaps::default()
        });
    }
    let table = MediaTable::new(world, scene);
    let media = (table.any && options.media).then_some(&table);
    let chunks = n.div_ceil(CHUNK);
    let parts: Vec<Stored> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut out = Stored::default();
            if cancel.load(Ordering::Relaxed) {
                return out;
            }
            let base = mix64(c as u64 ^ 0x9807_0105);
            let seed = if options.seed == 0 {
                base
            } else {
                base ^ mix64(options.seed)
            };
            let mut rng = SampleRng::from_seed(seed);
            let count = CHUNK.min(n - c * CHUNK);
            for _ in 0..count {
                trace_one(
                    world,
                    scene,
                    &lights,
                    media,
                    n,
                    options.max_depth,
                    &mut rng,
                    &mut out,
                );
            }
            out
        })
        .collect();
    if cancel.load(Ordering::Relaxed) {
        return Err(format!(
            "{} while tracing photons",
            luz_scene::interrupt::what_stopped()
        ));
    }
    let mut all = Stored::default();
    for part in parts {
        all.caustic.extend(part.caustic);
        all.global.extend(part.global);
        all.volume.extend(part.volume);
        all.volume_caustic.extend(part.volume_caustic);
        all.flux += part.flux;
    }
    Ok(PhotonMaps {
        caustic: PhotonMap::build(all.caustic),
        global: PhotonMap::build(all.global),
        volume: PhotonMap::build(all.volume),
        volume_caustic: PhotonMap::build(all.volume_caustic),
        emitted: n,
        emitted_flux: all.flux,
    })
}

impl Stored {
    /// A photon of `flux` arriving from `wo` at `p` after `bounces` bounces,
    /// into the volume maps (`volume`) or the surface maps; into the caustic
    /// one of the two too when every bounce before was `specular`.
    fn store(
        &mut self,
        volume: bool,
        p: luz_math::Vec3,
        flux: Rgb,
        wo: luz_math::Vec3,
        bounces: u32,
        specular: bool,
    ) {
        let ph = Photon::new(
            [p.x as f32, p.y as f32, p.z as f32],
            [flux.r as f32, flux.g as f32, flux.b as f32],
            [wo.x as f32, wo.y as f32, wo.z as f32],
        )
        .with_bounces(bounces);
        let (all, caustic) = if volume {
            (&mut self.volume, &mut self.volume_caustic)
        } else {
            (&mut self.global, &mut self.caustic)
        };
        if specular {
            caustic.push(ph);
        }
        all.push(ph);
    }
}

/// Russian roulette on a photon whose flux went from `before` to `after`: it
/// survives with probability `min(1, max(after) / max(before))` and goes on
/// with `after` over that (`None`: it ends).
fn roulette(before: Rgb, after: Rgb, rng: &mut SampleRng) -> Option<Rgb> {
    let q = (after.max_channel() / before.max_channel().max(1e-300)).min(1.0);
    if q.is_nan() || q <= 0.0 || rng.next_f64() >= q {
        return None;
    }
    Some(after / q)
}

/// Trace one photon of `n`, storing it where it lands into `out`.
#[allow(clippy::too_many_arguments)]
fn trace_one(
    world: &World,
    scene: &Scene,
    lights: &Lights,
    media: Option<&MediaTable>,
    n: usize,
    max_depth: u32,
    rng: &mut SampleRng,
    out: &mut Stored,
) {
    let Some((i, pick)) = lights.pick(rng.next_f64()) else {
        return;
    };
    let u = [rng.next_f64(), rng.next_f64()];
    let v = [rng.next_f64(), rng.next_f64()];
    let Some(e) = lights.lights[i].sample_le(world, scene, lights.bounds, u, v) else {
        return;
    };
    let pdf = pick * e.pdf_position * e.pdf_direction;
    if pdf.is_nan() || pdf <= 0.0 || !pdf.is_finite() {
        return;
    }
    let mut flux = e.le * (e.cos.abs() / (pdf * n as f64));
    let mut ray = e.ray;
    // POV-Ray's point, spot and area lights do not fall off with distance: a
    // photon's flux takes `d²·fade(d)` where it first lands, d from the light
    // (updated while it only passes through clear surfaces).
    let mut unscaled = match &lights.lights[i] {
        Light::Pov(l) if !matches!(l.kind, luz_scene::LightKind::Parallel { .. }) => {
            Some((l, ray.origin, 1.0))
        }
        _ => None,
    };
    // The flux the light gave this photon is counted once, where it lands.
    let mut counted = unscaled.is_none();
    if counted {
        out.flux += flux;
    }
    // The flux at `p` of a photon still on its way from a POV-Ray light.
    let land = |unscaled: &mut Option<(&luz_scene::Light, luz_math::Vec3, f64)>,
                flux: &mut Rgb,
                p: luz_math::Vec3| {
        if let Some((l, from, done)) = unscaled.as_mut() {
            let d = (p - *from).length();
            let k = d * d * crate::lights::pov::fade(l, d);
            *flux *= k / *done;
            *done = k;
        }
    };
    // How media meet the photon before its first scattering, as the path
    // tracer's next-event estimation sees its light: a shadowless light's light
    // passes them by, a light without `media_interaction` is not scattered by
    // them (the photon ends there), and any other light's is.
    let (pov_light, shadowless, unscattered) = match &lights.lights[i] {
        Light::Pov(l) => (true, l.shadowless, l.photons.media_interaction_off),
        _ => (false, false, false),
    };
    let mut med = media.map(|table| {
        let inside = Interiors::of(world, &world.interiors_at(ray.origin, ray.time));
        let mut list = MediaList::new();
        table.all_of(&inside, &mut list);
        (table, inside, list)
    });
    let mut kind = RayKind::Camera;
    let mut t_min = 1e-6;
    let mut specular = true;
    // Scatterings so far (pass-through crossings are none: light behind a
    // see-through surface is still direct light).
    let mut bounces = 0u32;
    for _ in 0..max_depth {
        let found = world.intersect(&ray, t_min, f64::INFINITY, kind);
        let passes = shadowless && bounces == 0;
        if let Some((_, _, list)) = med.as_ref().filter(|m| !m.2.is_empty() && !passes) {
            let t_end = found.as_ref().map_or(f64::INFINITY, |h| h.t);
            let (mut beta, mut emitted) = (Rgb::WHITE, Rgb::BLACK);
            match volume::fly(list, &ray, t_end, rng, &mut beta, &mut emitted) {
                Flight::Through => flux *= beta,
                Flight::Absorbed => return,
                Flight::Scatter { .. } if unscattered && bounces == 0 => return,
                Flight::Scatter { t } => {
                    let x = ray.at(t);
                    land(&mut unscaled, &mut flux, x);
                    unscaled = None;
                    if !counted {
                        out.flux += flux;
                        counted = true;
                    }
                    let before = flux;
                    flux *= beta;
                    if bounces > 0 {
                        out.store(true, x, flux, -ray.direction, bounces, specular);
                    }
                    let mix = PhaseMix::at(list, x, ray.time);
                    let (wi, pdf) = mix.sample(
                        ray.direction,
                        rng.next_f64(),
                        [rng.next_f64(), rng.next_f64()],
                    );
                    if bounces == 0 && pov_light {
                        flux *= mix.pov_light(wi.dot(ray.direction)) / pdf;
                    }
                    let Some(kept) = roulette(before, flux, rng) else {
                        return;
                    };
                    flux = kept;
                    bounces += 1;
                    specular = false;
                    ray = Ray::at_time(x, wi, ray.time);
                    kind = RayKind::Reflected;
                    t_min = 1e-9;
                    continue;
                }
            }
        }
        let Some(hit) = found else {
            return;
        };
        let p = ray.at(hit.t);
        let wo = -ray.direction;
        let c = closure(world, &hit, p, world.normal(&hit, p), wo, false);
        let bsdf = &c.bsdf;
        land(&mut unscaled, &mut flux, p);
        if !counted && !bsdf.only_passthrough() {
            out.flux += flux;
            counted = true;
        }
        if bsdf.has_smooth() && bounces > 0 {
            out.store(false, p, flux, wo, bounces, specular);
        }
        let Some(s) = bsdf.sample(wo, rng.next_f64(), [rng.next_f64(), rng.next_f64()]) else {
            return;
        };
        // Flux is not compressed by refraction as radiance is.
        let next = flux * s.weight * (s.eta * s.eta);
        let Some(kept) = roulette(flux, next, rng) else {
            return;
        };
        flux = kept;
        if !s.passthrough {
            unscaled = None;
            bounces += 1;
            if !s.delta {
                specular = false;
            }
        }
        kind = if s.wi.dot(bsdf.ng) < 0.0 {
            // Into the surface's interior, or out of it.
            if let Some((table, inside, list)) = med.as_mut() {
                table.cross(world.material(&hit), inside, list);
            }
            RayKind::Transmitted
        } else {
            RayKind::Reflected
        };
        ray = Ray::at_time(p, s.wi, ray.time);
        t_min = 1e-6 * (1.0 + p.abs().max_component());
    }
}

/// Where a world point lands on a `w` × `h` film, and how far it lies along
/// the camera ray through there: the inverse of the camera's rays (`None`
/// behind the camera).
pub(crate) fn project(scene: &Scene, w: u32, h: u32, p: luz_math::Vec3) -> Option<(f64, f64)> {
    let c = &scene.camera;
    let (r, u, d) = (c.right, c.up, c.direction);
    // Solve x0 r + y0 u + t d = q (perspective: q = p − eye, and x0, y0 are
    // divided by t; orthographic: q = p − eye and t is the depth).
    let q = p - c.location;
    let det = r.dot(u.cross(d));
    if det.abs() < 1e-300 {
        return None;
    }
    let a = q.dot(u.cross(d)) / det;
    let b = r.dot(q.cross(d)) / det;
    let t = r.dot(u.cross(q)) / det;
    if t <= 0.0 {
        return None;
    }
    let (x0, y0) = match c.projection {
        luz_scene::Projection::Perspective => (a / t, b / t),
        luz_scene::Projection::Orthographic => (a, b),
        // The other projections: placed as perspective would (a diagnostic view).
        _ => (a / t, b / t),
    };
    Some(((x0 + 0.5) * f64::from(w), (0.5 - y0) * f64::from(h)))
}

/// `--view photons` (`density` false): the scene's first surfaces in dim grey
/// (their albedo's luminance), with every stored photon the camera sees as a
/// dot, the global map's in blue and the caustic map's over them in orange.
/// `--view photon-density`: a heat map of how many photons each pixel sees
/// (black none, through red and yellow to white at the most), over the same
/// grey. Rows top first, linear RGB.
pub fn picture(
    world: &World,
    scene: &Scene,
    maps: &PhotonMaps,
    w: u32,
    h: u32,
    density: bool,
) -> Vec<[f32; 3]> {
    let ray_at = |fx: f64, fy: f64| {
        let (o, d) = crate::render::camera_direction(scene, w, h, fx, fy);
        Ray::new(o, d.normalize())
    };
    let grey: Vec<f32> = (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            (0..w).map(move |x| {
                let ray = ray_at(f64::from(x) + 0.5, f64::from(y) + 0.5);
                world
                    .intersect(&ray, 1e-6, f64::INFINITY, RayKind::Camera)
                    .map_or(0.0, |hit| {
                        let p = ray.at(hit.t);
                        let c =
                            closure(world, &hit, p, world.normal(&hit, p), -ray.direction, false);
                        (0.25 * c.bsdf.albedo().luminance()) as f32
                    })
            })
        })
        .collect();
    // Which photons the camera sees, and at which pixel: the camera ray through
    // the photon's spot meets a surface at the photon's distance.
    let seen = |ph: &Photon| -> Option<usize> {
        let p = ph.point();
        let (fx, fy) = project(scene, w, h, p)?;
        if !(fx >= 0.0 && fy >= 0.0 && fx < f64::from(w) && fy < f64::from(h)) {
            return None;
        }
        let ray = ray_at(fx, fy);
        let hit = world.intersect(&ray, 1e-6, f64::INFINITY, RayKind::Camera)?;
        let far = (p - ray.origin).dot(ray.direction);
        let close = 1e-3 * far.abs() + 1e-5 * (1.0 + p.abs().max_component());
        ((hit.t - far).abs() <= close).then(|| fy as usize * w as usize + fx as usize)
    };
    let pixels_of =
        |m: &PhotonMap| -> Vec<usize> { m.photons().par_iter().filter_map(seen).collect() };
    let (global, caustic) = (pixels_of(&maps.global), pixels_of(&maps.caustic));
    let mut out: Vec<[f32; 3]> = grey.iter().map(|&g| [g, g, g]).collect();
    if density {
        let mut count = vec![0u32; out.len()];
        for &i in global.iter() {
            count[i] += 1;
        }
        let most = count.iter().copied().max().unwrap_or(0).max(1);
        for (o, &n) in out.iter_mut().zip(&count) {
            if n > 0 {
                let t = (f64::from(n).ln_1p() / f64::from(most).ln_1p()) as f32;
                *o = [
                    (3.0 * t).min(1.0),
                    (3.0 * t - 1.0).clamp(0.0, 1.0),
                    (3.0 * t - 2.0).clamp(0.0, 1.0),
                ];
            }
        }
    } else {
        for &i in &global {
            out[i] = [0.15, 0.45, 1.0];
        }
        for &i in &caustic {
            out[i] = [1.0, 0.55, 0.1];
        }
    }
    out
}
