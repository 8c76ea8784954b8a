//! Monte Carlo path tracing of the rendering equation
//! `L(x, ωo) = Le(x, ωo) + ∫ f(x, ωo, ωi) L(x', −ωi) |cos θi| dωi`
//! (Kajiya 1986), as in pbrt-v4's `PathIntegrator` and Mitsuba 3's `path`:
//! at every vertex, next-event estimation towards one light picked by power and
//! a BSDF-sampled continuation, the two combined by multiple importance
//! sampling with the power heuristic (Veach 1997, §9.2); Russian roulette once
//! `rr_depth` bounces are done; radiance clamping only when asked.
//!
//! Depth follows Mitsuba's convention: `max_depth` 1 sees emitters only, 2 adds
//! direct light, 8 allows at most 7 bounces between camera and light. Pass-through
//! surfaces (filtering surfaces of index 1) do not count as bounces.
//!
//! `furnace` is the same integrator with every material white and
//! non-emitting under a uniform white environment of radiance 1: a closed
//! scene of energy-conserving materials renders 1 everywhere.

use luz_math::{Ray, Vec3};
use luz_scene::Scene;

use crate::color::Rgb;
use crate::flat::Surfaces;
use crate::integrator::media::{MediaList, MediaTable};
use crate::integrator::volume::{self, Flight, PhaseMix};
use crate::integrator::whitted::Interiors;
use crate::integrator::{Integrator, MethodOptions, PathInfo, RayStats, SurfaceAux};
use crate::lights::{emission_sign, Light, Lights};
use crate::material::{closure, closure_into, Closure};
use crate::sampling::SampleRng;
use crate::warp::power_heuristic;
use crate::world::{Hit, RayKind, World};

/// Smallest distance of a hit after leaving a surface (POV-Ray's `MIN_ISECT_DEPTH`).
const MIN_DEPTH: f64 = 1e-4;
/// Most surface crossings a shadow ray may pass through.
const MAX_CROSSINGS: usize = 64;
/// Most vertices of one path, pass-through crossings included.
const MAX_VERTICES: u32 = 1024;

/// The vertex a path segment left from.
struct Vertex {
    point: Vec3,
    /// Density per steradian of the direction it left in (∞ for a delta lobe).
    pdf: f64,
    /// It scattered by a delta lobe (or it is the camera).
    delta: bool,
}

/// What a path did in the media before the next surface.
enum MediumStep {
    /// It reached the surface.
    Through,
    /// It ended there (absorbed, or at the depth limit).
    Stop,
    /// It scattered at `x` into `wi` (density `pdf` per steradian).
    Scattered { x: Vec3, wi: Vec3, pdf: f64 },
}

/// The path tracer.
pub struct PathTracer<'a> {
    world: &'a World,
    pub(crate) surfaces: Surfaces<'a>,
    scene: &'a Scene,
    lights: Lights,
    options: MethodOptions,
    furnace: bool,
    /// Per leaf, its closures when they do not depend on the point.
    constant: Vec<Option<[Closure; 2]>>,
    /// The scene's media and the interiors the camera is in, when it has any
    /// (see [`crate::integrator::volume`]).
    pub(crate) media: Option<(MediaTable<'a>, Interiors)>,
}

/// The registry's constructor for `path`.
pub fn build<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(PathTracer::new(world, scene, *options, false))
}

/// The registry's constructor for `furnace`.
pub fn build_furnace<'a>(
    world: &'a World,
    scene: &'a Scene,
    options: &MethodOptions,
) -> Box<dyn Integrator + 'a> {
    Box::new(PathTracer::new(world, scene, *options, true))
}

impl<'a> PathTracer<'a> {
    /// A path tracer; `furnace` makes every material white and every light a
    /// uniform white environment.
    pub fn new(
        world: &'a World,
        scene: &'a Scene,
        options: MethodOptions,
        furnace: bool,
    ) -> PathTracer<'a> {
        PathTracer {
            world,
            surfaces: Surfaces::new(world),
            scene,
            lights: Lights::build(world, scene, furnace),
            options,
            furnace,
            constant: crate::material::constant_closures(world),
            media: {
                let table = MediaTable::new(world, scene);
                table
                    .any
                    .then(|| (table, Interiors::of(world, &world.camera_interiors)))
            },
        }
    }

    /// The lights it samples.
    pub fn lights(&self) -> &Lights {
        &self.lights
    }

    /// The interiors a camera path starts in and their media (only for
    /// scenes with media).
    pub(crate) fn camera_media(&self) -> Option<(Interiors, MediaList<'a>)> {
        self.media.as_ref().map(|(table, camera)| {
            let mut list = MediaList::new();
            table.all_of(camera, &mut list);
            (*camera, list)
        })
    }

    /// A path's interiors and media after it crosses the surface of `hit`:
    /// into its interior, or out of it.
    pub(crate) fn cross_media(&self, hit: &Hit, med: &mut Option<(Interiors, MediaList<'a>)>) {
        if let (Some((table, _)), Some((inside, list))) = (&self.media, med.as_mut()) {
            table.cross(self.world.material(hit), inside, list);
        }
    }

    /// The closure at a hit with outward normal `n_out` (as [`World::normal`]
    /// gives it); returns the emitting side's geometric normal.
    pub(crate) fn closure_at(
        &self,
        c: &mut Closure,
        hit: &Hit,
        p: Vec3,
        wo: Vec3,
        n_out: Vec3,
    ) -> Vec3 {
        let n_geo = self.world.face_normal(hit).unwrap_or(n_out);
        let n_front = n_geo * emission_sign(self.world, hit.leaf);
        let emits = !self.furnace && n_front.dot(wo) > 0.0;
        if let Some(t) = &self.constant[hit.leaf as usize] {
            let inside = n_geo.dot(wo) < 0.0;
            let t = &t[usize::from(inside)];
            let ng = if inside { -n_geo } else { n_geo };
            let ns = if inside { -n_out } else { n_out };
            c.bsdf
                .set_from(&t.bsdf, if ns.dot(wo) > 0.0 { ns } else { ng }, ng);
            c.emission = if emits { t.emission } else { Rgb::BLACK };
        } else {
            closure_into(c, self.world, hit, p, n_geo, n_out, wo, emits);
        }
        if self.furnace {
            c.bsdf.whiten();
        }
        n_front
    }

    /// How much of the light leaving `p` along `wi` arrives `distance` away:
    /// 0 behind an opaque surface, the product of pass-through tints otherwise,
    /// and with media, their transmittance over each stretch between surfaces
    /// (`inside`: the interiors `p` is in).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn transmittance(
        &self,
        p: Vec3,
        wi: Vec3,
        distance: f64,
        time: f64,
        stats: &mut RayStats,
        inside: Option<&Interiors>,
        rng: &mut SampleRng,
    ) -> Rgb {
        stats.shadow += 1;
        let far = if distance.is_finite() {
            distance * (1.0 - 1e-7) - MIN_DEPTH
        } else {
            f64::INFINITY
        };
        let ray = Ray::at_time(p, wi, time);
        let media = self.media.as_ref().zip(inside);
        if media.is_none() {
            match self.surfaces.occluded(&ray, MIN_DEPTH, far) {
                Some(true) => return Rgb::BLACK,
                Some(false) => return Rgb::WHITE,
                None => {}
            }
        }
        self.transmittance_crossing(p, wi, far, time, media.map(|m| (&m.0 .0, *m.1)), rng)
    }

    /// [`PathTracer::transmittance`] surface by surface, up to `far`, through
    /// the media of `media`'s table from the interiors given.
    #[inline(never)]
    fn transmittance_crossing(
        &self,
        p: Vec3,
        wi: Vec3,
        far: f64,
        time: f64,
        media: Option<(&MediaTable, Interiors)>,
        rng: &mut SampleRng,
    ) -> Rgb {
        let mut interiors = media.map(|m| m.1).unwrap_or_default();
        let mut list = MediaList::new();
        let mut tint = Rgb::WHITE;
        let mut origin = p;
        let mut remaining = far;
        for _ in 0..MAX_CROSSINGS {
            let ray = Ray::at_time(origin, wi, time);
            let found = self
                .surfaces
                .intersect(&ray, MIN_DEPTH, remaining, RayKind::Shadow);
            if let Some((table, _)) = media {
                table.all_of(&interiors, &mut list);
                if !list.is_empty() {
                    let length = found.as_ref().map_or(remaining, |(h, _)| h.t);
                    tint *= volume::transmittance(&list, &ray, length, rng);
                    if tint.is_black() {
                        return tint;
                    }
                }
            }
            let Some((hit, n_out)) = found else {
                return tint;
            };
            let q = ray.at(hit.t);
            let mut c = Closure::black();
            self.closure_at(&mut c, &hit, q, -wi, n_out);
            let mut through = Rgb::BLACK;
            // Only the pass-through part lets light along the straight line; the
            // other lobes send none of it on.
            for l in c.bsdf.lobes() {
                if let crate::bsdf::Lobe::Passthrough { tint } = l {
                    through += *tint;
                }
            }
            tint *= through;
            if tint.is_black() {
                return tint;
            }
            if media.is_some() {
                interiors.cross(self.world.material(&hit));
            }
            origin = q;
            remaining -= hit.t;
        }
        Rgb::BLACK
    }

    /// The media along `ray` up to the next surface at `t_end`: what they emit
    /// (added to `radiance`), their weight on `beta`, and at a scattering, the
    /// light from there and the direction the path goes on in.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn medium_step(
        &self,
        list: &[crate::integrator::media::MediaRef],
        inside: &Interiors,
        ray: &Ray,
        t_end: f64,
        depth: u32,
        beta: &mut Rgb,
        radiance: &mut Rgb,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> MediumStep {
        let mut emitted = Rgb::BLACK;
        let flight = volume::fly(list, ray, t_end, &mut info.rng, beta, &mut emitted);
        *radiance += emitted;
        match flight {
            Flight::Through => MediumStep::Through,
            Flight::Absorbed => {
                stats.stops[1] += 1;
                MediumStep::Stop
            }
            Flight::Scatter { t } => {
                info.max_level = info.max_level.max(depth + 1);
                if depth + 1 >= self.options.max_depth {
                    stats.stops[2] += 1;
                    return MediumStep::Stop;
                }
                let x = ray.at(t);
                let d = ray.direction;
                let mix = PhaseMix::at(list, x, ray.time);
                *radiance += *beta * self.medium_light(&mix, x, d, inside, true, stats, info);
                let u_pick = info.rng.next_f64();
                let u = info.next_2d();
                let (wi, pdf) = mix.sample(d, u_pick, u);
                stats.reflected += 1;
                MediumStep::Scattered { x, wi, pdf }
            }
        }
    }

    /// Next-event estimation at a medium point `x` reached along `d`: one
    /// light picked by power, its light scattered by the phase functions
    /// there (a POV-Ray light's by POV-Ray's own factor, see
    /// [`crate::integrator::volume`]), weighted against phase sampling when
    /// `mis` (the path tracer; the photon method counts no emission that
    /// phase sampling finds, so it takes the whole sample).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn medium_light(
        &self,
        mix: &PhaseMix,
        x: Vec3,
        d: Vec3,
        interiors: &Interiors,
        mis: bool,
        stats: &mut RayStats,
        info: &mut PathInfo,
    ) -> Rgb {
        let lights = &self.lights;
        let Some((i, pick)) = lights.pick(info.rng.next_f64()) else {
            return Rgb::BLACK;
        };
        let u = info.next_2d();
        let light = &lights.lights[i];
        let pov = match light {
            Light::Pov(l) if l.shadowless || l.photons.media_interaction_off => return Rgb::BLACK,
            Light::Pov(_) => true,
            _ => false,
        };
        let Some(s) = light.sample_li(self.world, self.scene, x, u) else {
            return Rgb::BLACK;
        };
        if s.li.is_black() || s.pdf <= 0.0 {
            return Rgb::BLACK;
        }
        let mu = s.wi.dot(d);
        let pdf_phase = mix.pdf(mu);
        let f = if pov { mix.pov_light(mu) } else { pdf_phase };
        let vis = self.transmittance(
            x,
            s.wi,
            s.distance,
            info.time,
            stats,
            Some(interiors),
            &mut info.rng,
        );
        if vis.is_black() {
            return Rgb::BLACK;
        }
        let w = if s.delta || !mis {
            1.0
        } else {
            power_heuristic(pick * s.pdf, pdf_phase)
        };
        s.li * vis * (f * w / (pick * s.pdf))
    }

    /// MIS weight of emission found at point `y` (front normal `n_front`) of
    /// light `light` by the BSDF-sampled ray `wi` leaving vertex `prev`.
    fn emission_weight(
        &self,
        light: Option<usize>,
        prev: &Vertex,
        y: Vec3,
        n_front: Vec3,
        wi: Vec3,
    ) -> f64 {
        let Some(i) = light else { return 1.0 };
        if prev.delta {
            return 1.0;
        }
        let pdf_light = self.lights.pick_pdf(i)
            * self.lights.lights[i].pdf_li(self.world, prev.point, y, n_front, wi);
        power_heuristic(prev.pdf, pdf_light)
    }
}

impl Integrator for PathTracer<'_> {
    fn li(&self, camera_ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Rgb {
        stats.camera += 1;
        let time = camera_ray.time;
        info.time = time;
        let (world, scene, lights) = (self.world, self.scene, &self.lights);
        let mut radiance = Rgb::BLACK;
        let mut beta = Rgb::WHITE;
        let mut ray = *camera_ray;
        let mut kind = RayKind::Camera;
        let mut t_min = 1e-6;
        let mut depth = 0u32;
        let mut eta_scale = 1.0f64;
        let mut c = Closure::black();
        let mut prev = Vertex {
            point: camera_ray.origin,
            pdf: f64::INFINITY,
            delta: true,
        };
        // The interiors the path is in and their media (only for scenes with media).
        let mut med = self.camera_media();
        for _ in 0..MAX_VERTICES {
            let found = self.surfaces.intersect(&ray, t_min, f64::INFINITY, kind);
            if let Some((inside, list)) = med.as_ref().filter(|m| !m.1.is_empty()) {
                let t_end = found.as_ref().map_or(f64::INFINITY, |(h, _)| h.t);
                let step = self.medium_step(
                    list,
                    inside,
                    &ray,
                    t_end,
                    depth,
                    &mut beta,
                    &mut radiance,
                    stats,
                    info,
                );
                match step {
                    MediumStep::Through => {}
                    MediumStep::Stop => break,
                    MediumStep::Scattered { x, wi, pdf } => {
                        prev = Vertex {
                            point: x,
                            pdf,
                            delta: false,
                        };
                        ray = Ray::at_time(x, wi, time);
                        kind = RayKind::Reflected;
                        t_min = 1e-9;
                        depth += 1;
                        if depth >= self.options.rr_depth
                            && !super::roulette(&mut beta, eta_scale, info)
                        {
                            stats.stops[3] += 1;
                            break;
                        }
                        continue;
                    }
                }
            }
            let Some((hit, n_out)) = found else {
                stats.stops[0] += 1;
                if let Some(e) = lights.environment {
                    let Light::Environment(env) = &lights.lights[e as usize] else {
                        break;
                    };
                    let le = env.le(scene, ray.direction);
                    let w = if prev.delta {
                        1.0
                    } else {
                        let pdf_light = lights.pick_pdf(e as usize) * env.pdf(ray.direction);
                        power_heuristic(prev.pdf, pdf_light)
                    };
                    radiance += beta * le * w;
                }
                break;
            };
            info.max_level = info.max_level.max(depth + 1);
            let p = ray.at(hit.t);
            let wo = -ray.direction;
            let n_front = self.closure_at(&mut c, &hit, p, wo, n_out);
            if !c.emission.is_black() {
                let w = self.emission_weight(
                    lights.light_of_leaf(hit.leaf),
                    &prev,
                    p,
                    n_front,
                    ray.direction,
                );
                radiance += beta * c.emission * w;
            }
            // A surface that only lets light through (a filtering surface of index
            // 1) is no bounce: the depth limit waits for the next one.
            let crossing = c.bsdf.only_passthrough();
            if depth + 1 >= self.options.max_depth && !crossing {
                stats.stops[2] += 1;
                break;
            }
            let bsdf = &c.bsdf;
            // Next-event estimation: one light, picked by power.
            if bsdf.has_smooth() {
                if let Some((i, pick)) = lights.pick(info.rng.next_f64()) {
                    let u = info.next_2d();
                    // POV-Ray's light groups: a light lights only the objects it may.
                    let lit = match &lights.lights[i] {
                        Light::Pov(l) => world.material(&hit).lit_by(l.group),
                        _ => true,
                    };
                    let sample = lit.then(|| lights.lights[i].sample_li(world, scene, p, u));
                    if let Some(s) = sample.flatten() {
                        let (f, bsdf_pdf) = bsdf.eval_pdf(wo, s.wi);
                        let f = f * s.wi.dot(bsdf.frame.n).abs();
                        if !f.is_black() && !s.li.is_black() && s.pdf > 0.0 {
                            let shadowless =
                                matches!(&lights.lights[i], Light::Pov(l) if l.shadowless);
                            let vis = if shadowless {
                                Rgb::WHITE
                            } else {
                                // The shadow ray's interiors: the path's, or
                                // those beyond the surface when it leaves by
                                // the other side.
                                let side = med.as_ref().map(|m| {
                                    let mut side = m.0;
                                    if s.wi.dot(bsdf.ng) < 0.0 {
                                        let m = world.material(&hit);
                                        side.cross(m);
                                    }
                                    side
                                });
                                self.transmittance(
                                    p,
                                    s.wi,
                                    s.distance,
                                    time,
                                    stats,
                                    side.as_ref(),
                                    &mut info.rng,
                                )
                            };
                            if !vis.is_black() {
                                let w = if s.delta {
                                    1.0
                                } else {
                                    power_heuristic(pick * s.pdf, bsdf_pdf)
                                };
                                radiance += beta * f * s.li * vis * (w / (pick * s.pdf));
                            }
                        }
                    }
                }
            }
            // Continue the path.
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
            // Through a pass-through surface the direction stays the same: the MIS
            // weights of what lies beyond belong to the last vertex that scattered.
            if !bs.passthrough {
                prev = Vertex {
                    point: p,
                    pdf: bs.pdf,
                    delta: bs.delta,
                };
            }
            kind = if bs.wi.dot(bsdf.ng) < 0.0 {
                RayKind::Transmitted
            } else {
                RayKind::Reflected
            };
            if kind == RayKind::Transmitted {
                stats.transmitted += 1;
                self.cross_media(&hit, &mut med);
            } else {
                stats.reflected += 1;
            }
            ray = Ray::at_time(p, bs.wi, time);
            t_min = MIN_DEPTH;
            if bs.passthrough {
                continue;
            }
            depth += 1;
            eta_scale *= bs.eta * bs.eta;
            if depth >= self.options.rr_depth && !super::roulette(&mut beta, eta_scale, info) {
                stats.stops[3] += 1;
                break;
            }
        }
        if !radiance.is_finite() {
            stats.dropped += 1;
            return Rgb::BLACK;
        }
        match self.options.clamp {
            Some(c) if radiance.luminance() > c => radiance * (c / radiance.luminance()),
            _ => radiance,
        }
    }

    fn first_surface(&self, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
        stats.camera += 1;
        // Through the fast path, with the closure the path itself would build.
        let (hit, n_out) = self
            .surfaces
            .intersect(ray, 1e-6, f64::INFINITY, RayKind::Camera)?;
        let p = ray.at(hit.t);
        let mut c = Closure::black();
        self.closure_at(&mut c, &hit, p, -ray.direction, n_out);
        Some(SurfaceAux {
            albedo: c.bsdf.albedo(),
            normal: c.bsdf.frame.n,
            depth: hit.t,
        })
    }
}

/// Albedo, shading normal and distance of the first surface along `ray`.
pub(crate) fn first_surface(world: &World, ray: &Ray, stats: &mut RayStats) -> Option<SurfaceAux> {
    stats.camera += 1;
    let hit = world.intersect(ray, 1e-6, f64::INFINITY, RayKind::Camera)?;
    let p = ray.at(hit.t);
    let c = closure(world, &hit, p, world.normal(&hit, p), -ray.direction, false);
    Some(SurfaceAux {
        albedo: c.bsdf.albedo(),
        normal: c.bsdf.frame.n,
        depth: hit.t,
    })
}
