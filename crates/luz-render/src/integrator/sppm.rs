//! Stochastic progressive photon mapping (Hachisuka and Jensen 2009):
//! `--method sppm`, the consistent form of photon mapping. Each pass traces a
//! jittered camera path per pixel to its first diffuse or glossy point (the
//! *visible point*; emission and direct light are gathered on the way, mirrors
//! and glass followed), then a fresh set of photons (`--photons N`, other
//! random numbers each pass), and each pixel takes the photons within its
//! radius at its visible point. Each pixel keeps its own photon count `N`,
//! radius `R` and flux `τ`; after a pass that found `M` photons of flux `Φ`:
//!
//! `N' = N + γ M`, `R'² = R² N' / (N + M)`, `τ' = (τ + Φ) R'² / R²` (γ = 2/3),
//!
//! so the radius shrinks as photons come, and the estimate `τ / (π R² ·
//! passes)` (W·m⁻²·sr⁻¹, the photons' flux being per pass) converges to the
//! rendering equation's answer as the passes grow (`--passes P`). The start
//! radius is `--photon-radius` (default as `--method photon`'s).
//!
//! **Media**: the camera path flies through them by delta tracking (as the
//! path tracer's does, [`crate::integrator::volume`]); where it scatters,
//! the lights' single scattering is taken by next-event estimation and the
//! point becomes a *volume visible point*. The photons fly through the media
//! too, and those scattered there after a bounce are kept; a volume visible
//! point takes `Σ p(μ) Φ / σs` over them within a ball of its pixel's volume
//! radius, whose statistics are kept apart from the surface ones and shrink by
//! the same rule in three dimensions: `R'³ = R³ N' / (N + M)`, `τ' = (τ + Φ)
//! R'³ / R³`, the estimate `τ / (4/3 π R³ · passes)` (Knaus and Zwicker 2011
//! give the volume form). The media's own emission counts where the camera
//! path sees it.
//!
//! All of it is done in `prepare` at the film's own resolution; the render
//! then looks each camera ray's pixel up. Deterministic on any thread count.

use std::sync::atomic::{AtomicBool, Ordering};

use luz_math::{Ray, Vec3};
use luz_scene::Scene;
use rayon::prelude::*;

use crate::bsdf::Bsdf;
use crate::color::Rgb;
use crate::integrator::path::PathTracer;
use crate::integrator::photon::direct_light;
use crate::integrator::volume::{self, Flight, PhaseMix};
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats, SurfaceAux};
use crate::lights::Light;
use crate::material::Closure;
use crate::photons::PhotonOptions;
use crate::sampling::{mix64, SampleRng};
use crate::world::{RayKind, World};

/// γ of the radius reduction: the fraction of new photons kept.
const ALPHA: f64 = 2.0 / 3.0;
/// Most vertices of one camera path.
const MAX_VERTICES: u32 = 1024;

/// One pixel's progressive statistics.
#[derive(Clone, Copy, Debug)]
struct PixelState {
    /// Emission and direct light gathered by the camera paths (summed over passes).
    direct: Rgb,
    /// Its surface visible points' statistics.
    surface: Progress,
    /// Its volume visible points' statistics (the radius is a ball's).
    volume: Progress,
}

/// The progressive statistics of one kind of visible point.
#[derive(Clone, Copy, Debug)]
struct Progress {
    /// Photons counted so far (`N`).
    n: f64,
    /// Radius² (`R²`).
    r2: f64,
    /// Flux within the radius so far (`τ`).
    tau: Rgb,
}

impl Progress {
    /// A pass found `m` photons of flux `phi` within the radius: the radius
    /// shrinks so as to keep `γ` of them, over an area (`dims` 2) or a volume
    /// (`dims` 3).
    fn update(&mut self, m: u64, phi: Rgb, dims: i32) {
        if m == 0 {
            return;
        }
        let m = m as f64;
        let n_new = self.n + ALPHA * m;
        // R'^dims = R^dims N' / (N + M).
        let shrink = n_new / (self.n + m);
        let r2_new = self.r2 * shrink.powf(2.0 / f64::from(dims));
        self.tau = (self.tau + phi) * shrink;
        self.n = n_new;
        self.r2 = r2_new;
    }
}

/// Where a pass's camera path met its first diffuse or glossy surface, or
/// scattered in a medium.
struct VisiblePoint {
    p: Vec3,
    wo: Vec3,
    /// What scatters there.
    scatter: Scatterer,
    /// Path throughput to it (over the choice of its smooth lobes).
    beta: Rgb,
    /// Most bounces a photon may have made to keep the path within
    /// `--max-depth`.
    bounces: u32,
}

/// A visible point's surface or medium.
enum Scatterer {
    Surface(Bsdf),
    /// The phase functions there and `1 / σs` per channel (the tracking's
    /// weight has already taken `σs`).
    Medium {
        mix: PhaseMix,
        inv_sigma_s: Rgb,
    },
}

/// The SPPM integrator.
pub struct Sppm<'a> {
    path: PathTracer<'a>,
    world: &'a World,
    scene: &'a Scene,
    options: MethodOptions,
    width: u32,
    height: u32,
    image: Vec<Rgb>,
    summary: Option<String>,
}

/// The registry's constructor for `sppm`.
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(Sppm {
        path: PathTracer::new(world, scene, *options, false),
        world,
        scene,
        options: *options,
        width: options.tracer.width.max(1),
        height: options.tracer.height.max(1),
        image: Vec::new(),
        summary: None,
    })
}

impl Sppm<'_> {
    /// The camera path of pass `pass` through pixel `i`: the light it gathered
    /// on the way (emission, direct light) and its visible point.
    fn camera_path(
        &self,
        i: usize,
        pass: u32,
        stats: &mut RayStats,
    ) -> (Rgb, Option<VisiblePoint>) {
        let (w, h) = (self.width, self.height);
        let (x, y) = ((i % w as usize) as u32, (i / w as usize) as u32);
        let mut info = PathInfo {
            rng: SampleRng::from_seed(mix64(
                (u64::from(y) << 32 | u64::from(x)) ^ mix64(u64::from(pass) ^ 0x5350_504d),
            )),
            ..PathInfo::default()
        };
        let (fx, fy) = (
            f64::from(x) + info.rng.next_f64(),
            f64::from(y) + info.rng.next_f64(),
        );
        let (origin, d) = crate::render::camera_direction(self.scene, w, h, fx, fy);
        let time = self.scene.camera.shutter.map_or(0.0, |s| s.0);
        let mut ray = Ray::at_time(origin, d.normalize(), time);
        let lights = self.path.lights();
        let mut radiance = Rgb::BLACK;
        let mut beta = Rgb::WHITE;
        let mut kind = RayKind::Camera;
        let mut t_min = 1e-6;
        let mut depth = 0u32;
        let mut c = Closure::black();
        // The interiors the path is in and their media (only for scenes with media).
        let mut med = self.path.camera_media();
        for _ in 0..MAX_VERTICES {
            stats.camera += u64::from(depth == 0);
            let found = self
                .path
                .surfaces
                .intersect(&ray, t_min, f64::INFINITY, kind);
            if let Some((inside, list)) = med.as_ref().filter(|m| !m.1.is_empty()) {
                let t_end = found.as_ref().map_or(f64::INFINITY, |(h, _)| h.t);
                let mut emitted = Rgb::BLACK;
                let flight = volume::fly(list, &ray, t_end, &mut info.rng, &mut beta, &mut emitted);
                radiance += emitted;
                match flight {
                    Flight::Through => {}
                    Flight::Absorbed => return (radiance, None),
                    Flight::Scatter { t } => {
                        if depth + 1 >= self.options.max_depth {
                            return (radiance, None);
                        }
                        let x = ray.at(t);
                        let d = ray.direction;
                        let mix = PhaseMix::at(list, x, time);
                        radiance += beta
                            * self
                                .path
                                .medium_light(&mix, x, d, inside, false, stats, &mut info);
                        let ss = crate::integrator::media::coefficients(list, x, time).scattering;
                        let inv = |s: f64| if s > 0.0 { 1.0 / s } else { 0.0 };
                        let vp = VisiblePoint {
                            p: x,
                            wo: -d,
                            scatter: Scatterer::Medium {
                                mix,
                                inv_sigma_s: Rgb::new(inv(ss.x), inv(ss.y), inv(ss.z)),
                            },
                            beta,
                            bounces: self.options.max_depth.saturating_sub(depth + 2),
                        };
                        return (radiance, Some(vp));
                    }
                }
            }
            let Some((hit, n_out)) = found else {
                if let Some(e) = lights.environment {
                    if let Light::Environment(env) = &lights.lights[e as usize] {
                        radiance += beta * env.le(self.scene, ray.direction);
                    }
                }
                return (radiance, None);
            };
            let p = ray.at(hit.t);
            let wo = -ray.direction;
            self.path.closure_at(&mut c, &hit, p, wo, n_out);
            radiance += beta * c.emission;
            if depth + 1 >= self.options.max_depth {
                return (radiance, None);
            }
            let bsdf = &c.bsdf;
            let smooth = bsdf.smooth_share();
            if smooth > 0.0 {
                let side = med.as_ref().map(|m| (m.0, self.world.material(&hit)));
                radiance += beta
                    * direct_light(
                        &self.path, self.world, self.scene, bsdf, p, wo, time, stats, &mut info,
                        side,
                    );
            }
            // The smooth lobes end the path at a visible point, the delta ones go
            // on; which, chosen as the BSDF's sampling would.
            let u = info.rng.next_f64();
            if u < smooth {
                let vp = VisiblePoint {
                    p,
                    wo,
                    scatter: Scatterer::Surface(*bsdf),
                    beta: beta / smooth,
                    bounces: self.options.max_depth.saturating_sub(depth + 2),
                };
                return (radiance, Some(vp));
            }
            // A delta lobe, picked among them by its share: taken with 1 − smooth
            // in all.
            let (ul, uv) = (info.rng.next_f64(), info.rng.next_f64());
            let Some(bs) = bsdf.sample_delta_lobe(wo, ul, uv) else {
                return (radiance, None);
            };
            beta *= bs.weight / (1.0 - smooth);
            if beta.is_black() || !beta.is_finite() {
                return (radiance, None);
            }
            kind = if bs.wi.dot(bsdf.ng) < 0.0 {
                self.path.cross_media(&hit, &mut med);
                RayKind::Transmitted
            } else {
                RayKind::Reflected
            };
            ray = Ray::at_time(p, bs.wi, time);
            t_min = 1e-4;
            if !bs.passthrough {
                depth += 1;
            }
        }
        (radiance, None)
    }
}

impl Integrator for Sppm<'_> {
    fn prepare(&mut self, cancel: &AtomicBool) -> Result<(), String> {
        let (w, h) = (self.width, self.height);
        let n_pixels = (w as usize) * (h as usize);
        let passes = self.options.photon.passes.max(1);
        let r0 = self
            .options
            .photon
            .radius
            .unwrap_or(self.path.lights().bounds.1 / 25.0)
            .max(1e-9);
        let start = Progress {
            n: 0.0,
            r2: r0 * r0,
            tau: Rgb::BLACK,
        };
        let mut pixels = vec![
            PixelState {
                direct: Rgb::BLACK,
                surface: start,
                volume: start,
            };
            n_pixels
        ];
        let mut photons_stored = 0usize;
        for pass in 0..passes {
            if cancel.load(Ordering::Relaxed) {
                return Err(format!(
                    "{} during SPPM pass {pass}",
                    luz_scene::interrupt::what_stopped()
                ));
            }
            let points: Vec<(Rgb, Option<VisiblePoint>)> = (0..n_pixels)
                .into_par_iter()
                .map(|i| {
                    let mut stats = RayStats::default();
                    self.camera_path(i, pass, &mut stats)
                })
                .collect();
            let maps = crate::photons::trace(
                self.world,
                self.scene,
                PhotonOptions {
                    count: self.options.photon.photons,
                    max_depth: self.options.max_depth,
                    seed: u64::from(pass) + 1,
                    media: true,
                },
                cancel,
            )?;
            photons_stored += maps.global.len() + maps.volume.len();
            let (map, volume_map) = (&maps.global, &maps.volume);
            pixels
                .par_iter_mut()
                .zip(points.into_par_iter())
                .for_each(|(px, (direct, vp))| {
                    px.direct += direct;
                    let Some(vp) = vp else { return };
                    let (mut phi, mut m) = (Rgb::BLACK, 0u64);
                    let q = [vp.p.x as f32, vp.p.y as f32, vp.p.z as f32];
                    match &vp.scatter {
                        Scatterer::Surface(bsdf) => {
                            let plane = 0.0625 * px.surface.r2;
                            map.within(q, px.surface.r2 as f32, |ph, _| {
                                if u32::from(ph.bounces) > vp.bounces {
                                    return;
                                }
                                let off = (ph.point() - vp.p).dot(bsdf.ng);
                                if off * off > plane {
                                    return;
                                }
                                let f = bsdf.eval(vp.wo, ph.incoming_dir());
                                if f.is_black() {
                                    return;
                                }
                                phi += f * ph.flux();
                                m += 1;
                            });
                            px.surface.update(m, vp.beta * phi, 2);
                        }
                        Scatterer::Medium { mix, inv_sigma_s } => {
                            if vp.bounces == 0 {
                                return;
                            }
                            // The light arriving along ωi scatters towards wo = −d
                            // by the phase function of the cosine between −ωi and d.
                            let d = -vp.wo;
                            volume_map.within(q, px.volume.r2 as f32, |ph, _| {
                                if u32::from(ph.bounces) > vp.bounces {
                                    return;
                                }
                                phi += ph.flux() * mix.pdf(ph.incoming_dir().dot(d));
                                m += 1;
                            });
                            px.volume.update(m, vp.beta * phi * *inv_sigma_s, 3);
                        }
                    }
                });
        }
        let k = f64::from(passes);
        let pi = std::f64::consts::PI;
        self.image = pixels
            .iter()
            .map(|px| {
                let (s, v) = (&px.surface, &px.volume);
                px.direct / k
                    + s.tau / (k * pi * s.r2)
                    + v.tau / (k * 4.0 / 3.0 * pi * v.r2 * v.r2.sqrt())
            })
            .collect();
        let mean_r =
            pixels.iter().map(|p| p.surface.r2.sqrt()).sum::<f64>() / n_pixels.max(1) as f64;
        self.summary = Some(format!(
            "SPPM: {passes} passes of {} photons ({photons_stored} stored in all), radius {r0:.4} -> {mean_r:.4} on average",
            self.options.photon.photons
        ));
        Ok(())
    }

    fn prepare_summary(&self) -> Option<String> {
        self.summary.clone()
    }

    fn li(&self, ray: &Ray, stats: &mut RayStats, _info: &mut PathInfo) -> Rgb {
        stats.camera += 1;
        // The pixel this camera ray goes through.
        let far = ray.origin + ray.direction;
        let Some((fx, fy)) = crate::photons::project(self.scene, self.width, self.height, far)
        else {
            return Rgb::BLACK;
        };
        let (x, y) = (fx.floor(), fy.floor());
        if x < 0.0 || y < 0.0 || x >= f64::from(self.width) || y >= f64::from(self.height) {
            return Rgb::BLACK;
        }
        self.image
            .get(y as usize * self.width as usize + x as usize)
            .copied()
            .unwrap_or(Rgb::BLACK)
    }

    fn first_surface(&self, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
        self.path.first_surface(ray, stats)
    }
}
