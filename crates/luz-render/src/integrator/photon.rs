//! Photon mapping (Jensen 1996, 2001): `--method photon`.
//!
//! `prepare` traces photons from the lights into a caustic map and a global
//! map ([`crate::photons`]). The render splits the radiance leaving a surface
//! as Jensen does:
//! - **emission**, seen from the camera or through mirrors and glass only;
//! - **direct light**, by ray tracing at every diffuse or glossy point: one
//!   light picked by power, its sample and a shadow ray (no photons);
//! - **specular reflection and refraction**, by tracing on through delta lobes;
//! - **caustics** (light that reached the point through mirrors and glass), by
//!   the caustic map's radiance estimate where the camera's path first meets a
//!   diffuse or glossy surface;
//! - **the rest of the indirect light**, by *final gathering*: the BSDF picks
//!   a direction, and the radiance coming back from the surface found there is
//!   its direct light plus the global map's estimate. Without final gathering
//!   (`--final-gather off`) the global map's estimate at the first surface is
//!   used instead (fast, blotchy).
//!
//! The radiance estimate (W·m⁻²·sr⁻¹) at `x` towards `ωo` from the `k` photons
//! nearest to `x` (`--gather K`), within the largest radius `r_max`:
//! `L ≈ Σ f(x, ωo, ωp) Φp w(dp) / (c π r²)`, `r` the distance of the farthest
//! photon used (or `r_max` when fewer than `k` lie within it), `Φp` a photon's
//! flux (W), and the filter `w` with its normalisation `c`: box (`w = 1`),
//! cone (`w = 1 − d/r`, `c = 1/3`) or Gaussian (Jensen's `α`, `β`, with `c`
//! the 0.531 its weights integrate to over the disc). Photons
//! farther from the tangent plane than a quarter of `r` are left out (they lie
//! on another surface, in a corner).
//!
//! **Media**: the camera's path (and a gather ray) flies through them by delta
//! tracking ([`crate::integrator::volume`]); where it scatters, the light
//! there is split as on surfaces: the lights' by next-event estimation
//! (single scattering), the volume caustic map's estimate, and a gather ray
//! drawn from the phase functions for the rest, which where it scatters again
//! takes that point's direct light and the volume map's estimate (or, where it
//! meets a surface, its direct light and the global map's). A volume
//! estimate is `Σ p(μp) Φp / (4/3 π r³ σs)` over the nearest photons scattered
//! there after a bounce (Jensen and Christensen 1998), `σs` the medium's
//! scattering coefficient at the point, by which the tracking's weight has
//! already multiplied. Without final gathering the volume map's estimate is
//! taken at the first scattering.
//!
//! The method is consistent in the limit of many photons and a shrinking
//! radius; at a fixed count it is biased (blurred), and the bias falls as the
//! photons grow (a test holds it against the path tracer).

use std::cell::RefCell;
use std::sync::atomic::AtomicBool;

use luz_math::{Ray, Vec3};
use luz_scene::Scene;

use crate::bsdf::Bsdf;
use crate::color::Rgb;
use crate::integrator::path::PathTracer;
use crate::integrator::volume::{self, Flight, PhaseMix};
use crate::integrator::whitted::Interiors;
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats, SurfaceAux};
use crate::lights::Light;
use crate::material::Closure;
use crate::photon_map::{Nearest, PhotonMap};
use crate::photons::{PhotonMaps, PhotonOptions};
use crate::world::{RayKind, World};

/// Smallest distance of a hit after leaving a surface (as the path tracer).
const MIN_DEPTH: f64 = 1e-4;
/// Most vertices of one camera path.
const MAX_VERTICES: u32 = 1024;

/// The radiance estimate's filter (Jensen 2001, §7.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PhotonFilter {
    /// Every photon within the radius counts the same.
    Box,
    /// Weight `1 − d/r`.
    #[default]
    Cone,
    /// Jensen's Gaussian, normalised over the disc.
    Gaussian,
}

impl PhotonFilter {
    /// The filter called `name`.
    pub fn parse(name: &str) -> Result<PhotonFilter, String> {
        match name {
            "box" => Ok(PhotonFilter::Box),
            "cone" => Ok(PhotonFilter::Cone),
            "gaussian" | "gauss" => Ok(PhotonFilter::Gaussian),
            _ => Err(format!(
                "unknown photon filter `{name}`: box, cone or gaussian"
            )),
        }
    }

    /// Weight of a photon at squared distance `d2` in a radius² `r2`, and the
    /// normalisation it is divided by.
    #[inline]
    fn weight(self, d2: f64, r2: f64) -> f64 {
        match self {
            PhotonFilter::Box => 1.0,
            PhotonFilter::Cone => 3.0 * (1.0 - (d2 / r2).sqrt()).max(0.0),
            PhotonFilter::Gaussian => {
                const ALPHA: f64 = 0.918;
                const BETA: f64 = 1.953;
                // Over the disc Jensen's α and β integrate to
                // α (1 − (1 − 2/β (1 − e^(−β/2))) / (1 − e^(−β))) = 0.531155, not 1.
                const AREA: f64 = 0.531_154_927;
                ALPHA * (1.0 - (1.0 - (-BETA * d2 / (2.0 * r2)).exp()) / (1.0 - (-BETA).exp()))
                    / AREA
            }
        }
    }
}

/// The photon method's settings.
#[derive(Clone, Copy, Debug)]
pub struct PhotonSettings {
    /// Photons emitted from the lights (`--photons N`).
    pub photons: usize,
    /// Photons in each radiance estimate (`--gather K`).
    pub gather: usize,
    /// Largest search radius (world units; `None`: a fiftieth of the scene's
    /// bounding sphere's diameter).
    pub radius: Option<f64>,
    /// Final gathering for the global map (`--final-gather on|off`).
    pub final_gather: bool,
    /// The estimate's filter (`--photon-filter`).
    pub filter: PhotonFilter,
    /// `--method sppm`'s passes (`--passes P`).
    pub passes: u32,
}

impl Default for PhotonSettings {
    fn default() -> Self {
        PhotonSettings {
            photons: 200_000,
            gather: 64,
            radius: None,
            final_gather: true,
            filter: PhotonFilter::Cone,
            passes: 16,
        }
    }
}

thread_local! {
    /// Each thread's search result, reused (no allocation per estimate).
    static NEAREST: RefCell<Nearest> = RefCell::new(Nearest::with_capacity(256));
}

/// The photon mapper.
pub struct PhotonMapper<'a> {
    path: PathTracer<'a>,
    world: &'a World,
    scene: &'a Scene,
    options: MethodOptions,
    maps: PhotonMaps,
    /// Largest search radius, squared.
    max_r2: f64,
    summary: Option<String>,
}

/// The registry's constructor for `photon`.
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(PhotonMapper::new(world, scene, *options))
}

impl<'a> PhotonMapper<'a> {
    /// A photon mapper; its maps are traced by `prepare`.
    pub fn new(world: &'a World, scene: &'a Scene, options: MethodOptions) -> PhotonMapper<'a> {
        let path = PathTracer::new(world, scene, options, false);
        let r = options
            .photon
            .radius
            .unwrap_or(path.lights().bounds.1 / 25.0)
            .max(1e-9);
        PhotonMapper {
            path,
            world,
            scene,
            options,
            maps: PhotonMaps::default(),
            max_r2: r * r,
            summary: None,
        }
    }

    /// The traced maps.
    pub fn maps(&self) -> &PhotonMaps {
        &self.maps
    }

    /// A volume map's estimate of the light scattered at medium point `x`
    /// towards `−d` per unit of scattering coefficient (W·m⁻²·sr⁻¹), from
    /// photons of at most `bounces` bounces.
    #[allow(clippy::too_many_arguments)]
    fn volume_estimate(
        &self,
        map: &PhotonMap,
        list: &[crate::integrator::media::MediaRef],
        mix: &PhaseMix,
        x: Vec3,
        d: Vec3,
        time: f64,
        bounces: u32,
    ) -> Rgb {
        if map.is_empty() || bounces == 0 {
            return Rgb::BLACK;
        }
        let o = &self.options.photon;
        let sum = with_nearest(map, x, o.gather, self.max_r2, |found, r2| {
            let mut sum = Rgb::BLACK;
            for &(_, i) in found {
                let ph = &map.photons()[i as usize];
                if u32::from(ph.bounces) > bounces {
                    continue;
                }
                sum += ph.flux() * mix.pdf(ph.incoming_dir().dot(d));
            }
            sum / (4.0 / 3.0 * std::f64::consts::PI * r2 * r2.sqrt())
        });
        let ss = crate::integrator::media::coefficients(list, x, time).scattering;
        let per = |v: f64, s: f64| if s > 0.0 { v / s } else { 0.0 };
        Rgb::new(per(sum.r, ss.x), per(sum.g, ss.y), per(sum.b, ss.z))
    }

    /// The radiance estimate of `map` with this method's settings.
    fn estimate(&self, map: &PhotonMap, p: Vec3, wo: Vec3, bsdf: &Bsdf, bounces: u32) -> Rgb {
        let o = &self.options.photon;
        radiance_estimate(map, p, wo, bsdf, o.gather, self.max_r2, o.filter, bounces)
    }
}

impl Integrator for PhotonMapper<'_> {
    fn prepare(&mut self, cancel: &AtomicBool) -> Result<(), String> {
        let opts = PhotonOptions {
            count: self.options.photon.photons,
            max_depth: self.options.max_depth,
            seed: 0,
            media: true,
        };
        self.maps = crate::photons::trace(self.world, self.scene, opts, cancel)?;
        self.summary = Some(format!(
            "photons: {} traced, {} in the caustic map, {} in the global map, {} in the volume map ({} caustic); estimates of {} photons within {:.4}",
            self.maps.emitted,
            self.maps.caustic.len(),
            self.maps.global.len(),
            self.maps.volume.len(),
            self.maps.volume_caustic.len(),
            self.options.photon.gather,
            self.max_r2.sqrt()
        ));
        Ok(())
    }

    fn prepare_summary(&self) -> Option<String> {
        self.summary.clone()
    }

    fn li(&self, camera_ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb {
        stats.camera += 1;
        let time = camera_ray.time;
        info.time = time;
        let lights = self.path.lights();
        let final_gather = self.options.photon.final_gather;
        let mut radiance = Rgb::BLACK;
        let mut beta = Rgb::WHITE;
        let mut ray = *camera_ray;
        let mut kind = RayKind::Camera;
        let mut t_min = 1e-6;
        let mut depth = 0u32;
        let mut eta_scale = 1.0f64;
        // Non-delta bounces taken: 0 on the camera's specular chain, 1 on a
        // final-gather ray's.
        let mut diffuse = 0u32;
        // The last scattering was by a delta lobe (or the camera).
        let mut delta = true;
        let mut c = Closure::black();
        // The interiors the path is in and their media (only for scenes with media).
        let mut med = self.path.camera_media();
        for _ in 0..MAX_VERTICES {
            let found = self
                .path
                .surfaces
                .intersect(&ray, t_min, f64::INFINITY, kind);
            if let Some((inside, list)) = med.as_ref().filter(|m| !m.1.is_empty()) {
                let t_end = found.as_ref().map_or(f64::INFINITY, |(h, _)| h.t);
                let mut emitted = Rgb::BLACK;
                let flight = volume::fly(list, &ray, t_end, &mut info.rng, &mut beta, &mut emitted);
                // The media's own light is no photon: it counts wherever a
                // camera or gather ray sees it.
                radiance += emitted;
                match flight {
                    Flight::Through => {}
                    Flight::Absorbed => break,
                    Flight::Scatter { t } => {
                        info.max_level = info.max_level.max(depth + 1);
                        if depth + 1 >= self.options.max_depth {
                            stats.stops[2] += 1;
                            break;
                        }
                        let x = ray.at(t);
                        let d = ray.direction;
                        let mix = PhaseMix::at(list, x, time);
                        radiance += beta
                            * self
                                .path
                                .medium_light(&mix, x, d, inside, false, stats, info);
                        let bounces = self.options.max_depth.saturating_sub(depth + 2);
                        if diffuse == 0 && final_gather {
                            // Light focused into the medium by mirrors and glass,
                            // then a gather ray for the rest, as on surfaces.
                            let vc = &self.maps.volume_caustic;
                            radiance +=
                                beta * self.volume_estimate(vc, list, &mix, x, d, time, bounces);
                            let u_pick = info.rng.next_f64();
                            let u = info.next_2d();
                            let (wi, _) = mix.sample(d, u_pick, u);
                            stats.reflected += 1;
                            ray = Ray::at_time(x, wi, time);
                            kind = RayKind::Reflected;
                            t_min = 1e-9;
                            diffuse = 1;
                            delta = false;
                            depth += 1;
                            continue;
                        }
                        let vm = &self.maps.volume;
                        radiance +=
                            beta * self.volume_estimate(vm, list, &mix, x, d, time, bounces);
                        break;
                    }
                }
            }
            let Some((hit, n_out)) = found else {
                stats.stops[0] += 1;
                // The environment seen directly or through mirrors and glass; found
                // otherwise it is direct light (or, after a gather, a caustic).
                if delta && diffuse == 0 {
                    if let Some(e) = lights.environment {
                        if let Light::Environment(env) = &lights.lights[e as usize] {
                            radiance += beta * env.le(self.scene, ray.direction);
                        }
                    }
                }
                break;
            };
            info.max_level = info.max_level.max(depth + 1);
            let p = ray.at(hit.t);
            let wo = -ray.direction;
            self.path.closure_at(&mut c, &hit, p, wo, n_out);
            if delta && diffuse == 0 && !c.emission.is_black() {
                radiance += beta * c.emission;
            }
            let crossing = c.bsdf.only_passthrough();
            if depth + 1 >= self.options.max_depth && !crossing {
                stats.stops[2] += 1;
                break;
            }
            let bsdf = &c.bsdf;
            if bsdf.has_smooth() {
                // Segments so far: depth + 1; a photon of b bounces adds b + 1.
                let bounces = self.options.max_depth.saturating_sub(depth + 2);
                let side = med.as_ref().map(|m| (m.0, self.world.material(&hit)));
                radiance += beta
                    * direct_light(
                        &self.path, self.world, self.scene, bsdf, p, wo, time, stats, info, side,
                    );
                if diffuse == 0 && final_gather {
                    radiance += beta * self.estimate(&self.maps.caustic, p, wo, bsdf, bounces);
                }
                if diffuse == 1 || !final_gather {
                    // What came back along the gather ray (or, without final
                    // gathering, from the first surface): the global map, every
                    // photon after a bounce, caustics among them. That is all of
                    // the smooth lobes' light; the delta lobes' (a mirror coat)
                    // is followed on, chosen with their share.
                    radiance += beta * self.estimate(&self.maps.global, p, wo, bsdf, bounces);
                    let smooth = bsdf.smooth_share();
                    if info.rng.next_f64() < smooth {
                        break;
                    }
                    let (ul, u) = (info.rng.next_f64(), info.rng.next_f64());
                    let Some(bs) = bsdf.sample_delta_lobe(wo, ul, u) else {
                        break;
                    };
                    beta *= bs.weight / (1.0 - smooth);
                    if beta.is_black() || !beta.is_finite() {
                        break;
                    }
                    kind = if bs.wi.dot(bsdf.ng) < 0.0 {
                        self.path.cross_media(&hit, &mut med);
                        RayKind::Transmitted
                    } else {
                        RayKind::Reflected
                    };
                    ray = Ray::at_time(p, bs.wi, time);
                    t_min = MIN_DEPTH;
                    if !bs.passthrough {
                        depth += 1;
                    }
                    continue;
                }
            }
            let u_lobe = info.rng.next_f64();
            let u = info.next_2d();
            let Some(bs) = bsdf.sample(wo, u_lobe, u) else {
                stats.stops[1] += 1;
                break;
            };
            beta *= bs.weight;
            if beta.is_black() || !beta.is_finite() {
                stats.stops[1] += 1;
                break;
            }
            kind = if bs.wi.dot(bsdf.ng) < 0.0 {
                stats.transmitted += 1;
                self.path.cross_media(&hit, &mut med);
                RayKind::Transmitted
            } else {
                stats.reflected += 1;
                RayKind::Reflected
            };
            ray = Ray::at_time(p, bs.wi, time);
            t_min = MIN_DEPTH;
            if bs.passthrough {
                continue;
            }
            if !bs.delta {
                diffuse += 1;
            }
            delta = bs.delta;
            depth += 1;
            eta_scale *= bs.eta * bs.eta;
            if depth >= self.options.rr_depth && !super::roulette(&mut beta, eta_scale, info) {
                stats.stops[3] += 1;
                break;
            }
        }
        if radiance.is_finite() {
            radiance
        } else {
            stats.dropped += 1;
            Rgb::BLACK
        }
    }

    fn first_surface(&self, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
        self.path.first_surface(ray, stats)
    }
}

/// `f(photons, r²)` over the `gather` photons of `map` nearest to `p` within
/// `sqrt(max_r2)` (as (squared distance, index), farthest first), `r²` the
/// farthest one's squared distance, or `max_r2` when fewer were found; black
/// when none were.
fn with_nearest(
    map: &PhotonMap,
    p: Vec3,
    gather: usize,
    max_r2: f64,
    f: impl FnOnce(&[(f32, u32)], f64) -> Rgb,
) -> Rgb {
    let k = gather.max(1);
    NEAREST.with(|cell| {
        let mut near = cell.borrow_mut();
        map.nearest(
            [p.x as f32, p.y as f32, p.z as f32],
            k,
            max_r2 as f32,
            &mut near,
        );
        if near.found.is_empty() {
            return Rgb::BLACK;
        }
        let r2 = if near.found.len() == k {
            f64::from(near.found[0].0).max(1e-30)
        } else {
            max_r2
        };
        f(&near.found, r2)
    })
}

/// The radiance estimate of `map` at `p` towards `wo` through `bsdf`
/// (W·m⁻²·sr⁻¹) from its `gather` nearest photons within `sqrt(max_r2)` through
/// `filter`, counting photons that made at most `bounces` bounces (so that
/// no light path is longer than `--max-depth` allows).
#[allow(clippy::too_many_arguments)]
pub fn radiance_estimate(
    map: &PhotonMap,
    p: Vec3,
    wo: Vec3,
    bsdf: &Bsdf,
    gather: usize,
    max_r2: f64,
    filter: PhotonFilter,
    bounces: u32,
) -> Rgb {
    if map.is_empty() || bounces == 0 {
        return Rgb::BLACK;
    }
    with_nearest(map, p, gather, max_r2, |found, r2| {
        let n = bsdf.ng;
        let plane = 0.0625 * r2;
        let mut sum = Rgb::BLACK;
        for &(d2, i) in found {
            let ph = &map.photons()[i as usize];
            if u32::from(ph.bounces) > bounces {
                continue;
            }
            let off = (ph.point() - p).dot(n);
            if off * off > plane {
                continue;
            }
            let f = bsdf.eval(wo, ph.incoming_dir());
            if f.is_black() {
                continue;
            }
            sum += f * ph.flux() * filter.weight(f64::from(d2), r2);
        }
        sum / (std::f64::consts::PI * r2)
    })
}

/// Direct light at `p` (towards `wo`, through `bsdf`) from one light picked
/// by power: W·m⁻²·sr⁻¹. With media, `side` is the interiors the path is in
/// and the surface's material.
#[allow(clippy::too_many_arguments)]
pub(crate) fn direct_light(
    path: &PathTracer,
    world: &World,
    scene: &Scene,
    bsdf: &Bsdf,
    p: Vec3,
    wo: Vec3,
    time: f64,
    stats: &mut RayStats,
    info: &mut PathInfo,
    side: Option<(Interiors, &crate::world::Material)>,
) -> Rgb {
    let lights = path.lights();
    let Some((i, pick)) = lights.pick(info.rng.next_f64()) else {
        return Rgb::BLACK;
    };
    let u = info.next_2d();
    let Some(s) = lights.lights[i].sample_li(world, scene, p, u) else {
        return Rgb::BLACK;
    };
    if s.pdf <= 0.0 || s.li.is_black() {
        return Rgb::BLACK;
    }
    let f = bsdf.eval(wo, s.wi) * s.wi.dot(bsdf.frame.n).abs();
    if f.is_black() {
        return Rgb::BLACK;
    }
    let shadowless = matches!(&lights.lights[i], Light::Pov(l) if l.shadowless);
    let vis = if shadowless {
        Rgb::WHITE
    } else {
        // The shadow ray's interiors: the path's, or those beyond the surface
        // (of material `m`) when it leaves by the other side.
        let inside = side.map(|(mut inside, m)| {
            if s.wi.dot(bsdf.ng) < 0.0 {
                inside.cross(m);
            }
            inside
        });
        path.transmittance(
            p,
            s.wi,
            s.distance,
            time,
            stats,
            inside.as_ref(),
            &mut info.rng,
        )
    };
    f * s.li * vis / (pick * s.pdf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::Lobe;
    use crate::photon_map::Photon;

    /// Photons of flux Φ on a square grid of spacing `h` in the plane z = 0,
    /// all arriving straight down: the irradiance is E = Φ/h², and a white
    /// Lambertian surface sends L = E/π. Every filter's estimate finds it
    /// within 3 % away from the edges, and photons of too many bounces or
    /// under the surface count for nothing.
    #[test]
    fn every_filter_estimates_a_uniform_irradiance() {
        let (h, phi) = (0.01f64, 0.002f64);
        let mut photons = Vec::new();
        for i in -100..=100 {
            for j in -100..=100 {
                let p = [(f64::from(i) * h) as f32, (f64::from(j) * h) as f32, 0.0];
                photons.push(Photon::new(p, [phi as f32; 3], [0.0, 0.0, 1.0]).with_bounces(2));
            }
        }
        let map = PhotonMap::build(photons);
        let n = Vec3::new(0.0, 0.0, 1.0);
        let mut bsdf = Bsdf::new(n, n);
        bsdf.add(Lobe::Diffuse { albedo: Rgb::WHITE });
        bsdf.finish();
        let expected = phi / (h * h) / std::f64::consts::PI;
        let wo = Vec3::new(0.3, 0.1, 0.9).normalize();
        let p = Vec3::new(0.0013, -0.0021, 0.0);
        for filter in [
            PhotonFilter::Box,
            PhotonFilter::Cone,
            PhotonFilter::Gaussian,
        ] {
            for k in [50, 200] {
                let l = radiance_estimate(&map, p, wo, &bsdf, k, 1.0, filter, 8);
                let err = (l.r - expected).abs() / expected;
                assert!(err < 0.03, "{filter:?}, k {k}: {} against {expected}", l.r);
            }
            // Photons of more bounces than allowed are left out.
            let l = radiance_estimate(&map, p, wo, &bsdf, 50, 1.0, filter, 1);
            assert!(l.is_black(), "{filter:?}: {l:?}");
        }
        // Seen from below, the surface's photons (all from above) count nothing.
        let below = Vec3::new(0.0, 0.0, -1.0);
        let mut under = Bsdf::new(below, below);
        under.add(Lobe::Diffuse { albedo: Rgb::WHITE });
        under.finish();
        let l = radiance_estimate(&map, p, -wo, &under, 50, 1.0, PhotonFilter::Cone, 8);
        assert!(l.is_black(), "{l:?}");
    }
}
