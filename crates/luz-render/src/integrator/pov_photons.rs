//! POV-Ray 3.7's photons in the classic method (`global_settings { photons {
//! ... } }` with `photons { }` on objects and lights): photons shot from each
//! light at each *target* object, bounced by the targets' reflection and
//! refraction, stored where they land, and gathered at render time as extra
//! light sources in the finish's diffuse and highlights. This reproduces
//! POV-Ray's own algorithm (its `photons.cpp`, `photonshootingstrategy.cpp`,
//! `photonestimationtask.cpp` and `Trace::ComputePhotonDiffuseLight`), so
//! that POV-Ray's photon scenes look as POV-Ray renders them: POV-Ray keeps
//! caustic photons only (light that met a mirror or glass on the way), and so
//! does this module; the Monte Carlo global map is `--method photon`'s.
//!
//! **Shooting.** Each (light, target) pair whose flags allow reflection or
//! refraction shoots a grid of directions over the target's bounding sphere
//! as seen from the light: rings of polar angle `θ = 0, dθ, 2dθ, …` up to the
//! sphere's half-angle, `dθ = atan(spread)`, `spread = multiplier · spacing /
//! distance`, each ring stepped in azimuth by `dθ / sin θ`, every direction
//! jittered by `jitter` of a step. `count N` sets the spacing so that about N
//! photons are stored (POV-Ray's estimate: the target's area over the spacing,
//! times 1.5 where both reflection and refraction are on, 3 or 2 where it
//! collects, halved). A photon carries the light's colour (times a
//! spotlight's cone), and where it is stored its colour times
//! `spread² · D²` (`D` the path length from the light, with the light's
//! fade): the area it stands for, so that the sum of the colours in a disc
//! over its area is the light's colour as direct light would give it.
//!
//! **Tracing.** A photon's first segment must hit the target (other objects
//! stop it, `pass_through` ones let it by); afterwards it is stored at every
//! surface it meets (except `collect off` ones), and split into a reflected
//! photon (colour × the finish's reflection, metallic tint included) and a
//! refracted one (colour × the pigment's filter and transmit, Snell's law,
//! total internal reflection), each only where the light's and the object's
//! flags allow, until `max_trace_level` or `adc_bailout`.
//!
//! **Gathering.** Within a radius worked out from the photons' density (or
//! `radius`), the `gather max` nearest; where fewer than `gather min` are
//! found, a search three times as wide is tried and kept when the density
//! does not change much (`expand_thresholds`). Photons off the tangent plane
//! count as farther (`d² (1 + 16 |N·v|)`). Each photon lights the point as a
//! light of its colour divided by `max(N·L, 0.1)` from its direction, through
//! the finish's diffuse, phong and specular; the sum is divided by `π r²`.
//!
//! **Shadows.** A target that refracts a light's photons casts a full shadow
//! from that light on surfaces that collect photons: the light coming through
//! it is the photons'.
//!
//! Deterministic on any thread count: every unit's directions and jitter are
//! drawn in order, the photons traced in parallel chunks and joined in order.

use std::sync::atomic::{AtomicBool, Ordering};

use luz_math::{Ray, Vec3};
use luz_scene::{LightKind, PovPhotons, Scene};
use rayon::prelude::*;

use super::media::{MediaRef, MediaTable, Method3};
use super::whitted::{fade, metallic_fresnel, reflectivity, texture_layers, Interiors};
use crate::lights::pov::attenuate;
use crate::photon_map::{Nearest, Photon, PhotonMap};
use crate::sampling::{mix64, SampleRng};
use crate::texture::eval_pigment;
use crate::world::{Node, RayKind, World};

/// Smallest distance of a photon's next hit (POV-Ray's `MIN_ISECT_DEPTH`).
const MIN_DEPTH: f64 = 1e-4;
/// Photons a parallel chunk traces.
const CHUNK: usize = 2048;
/// Most photons one render shoots, whatever the spacing asks.
const MAX_SHOT: usize = 10_000_000;

/// The photon map of a scene, ready for gathering.
#[derive(Clone, Debug)]
pub struct PovPhotonMap {
    /// The stored photons; each photon's power is the colour it carries times
    /// the area it stands for.
    pub map: PhotonMap,
    /// The gather radius (world units).
    pub radius: f64,
    /// `gather min`.
    pub gather_min: usize,
    /// `gather max`.
    pub gather_max: usize,
    /// `expand_thresholds`.
    pub expand_tolerance: f64,
    /// See `expand_tolerance`.
    pub expand_min: usize,
    /// Photons shot.
    pub shot: usize,
    /// The spacing used (after `count`).
    pub spacing: f64,
    /// Photons left in media along their way (`photons { media … }`); each's
    /// power is its colour times the volume it stands for.
    pub media_map: PhotonMap,
    /// The media photons' gather radius (world units).
    pub media_radius: f64,
}

/// One light shooting at one target.
struct Unit {
    light: usize,
    /// Index into `World::bounded`.
    target: usize,
    /// Spacing multiplier.
    multiplier: f64,
    /// Reflection and refraction allowed by the light's and target's flags.
    reflect: bool,
    refract: bool,
}

/// Whether a flag pair allows it: on at one end and off at neither.
pub(crate) fn allowed(light: Option<bool>, object: Option<bool>) -> bool {
    (light == Some(true) || object == Some(true)) && light != Some(false) && object != Some(false)
}

/// Every leaf under `node`.
fn leaves_of(node: &Node, out: &mut Vec<u32>) {
    match node {
        Node::Leaf(i) => out.push(*i),
        Node::Csg { children, clip, .. } => {
            for c in children.iter().chain(clip) {
                leaves_of(c, out);
            }
        }
    }
}

/// A photon about to be traced: ray, colour, and the ring it came from.
#[derive(Clone, Copy)]
struct Shot {
    ray: Ray,
    color: Vec3,
    ring: u32,
}

/// The bounding sphere of the target and the light's frame towards it.
struct Aim {
    centre: Vec3,
    radius: f64,
    distance: f64,
    to_centre: Vec3,
    left: Vec3,
    parallel: bool,
}

impl Aim {
    fn new(world: &World, light: &luz_scene::Light, target: usize) -> Aim {
        let b = world.bounds[target];
        let centre = (b.min + b.max) * 0.5;
        let radius = (b.max - b.min).length() * 0.5;
        let (to_centre, distance, parallel) = match light.kind {
            LightKind::Parallel { point_at } => {
                ((point_at - light.position).normalize(), radius, true)
            }
            _ => {
                let v = centre - light.position;
                let d = v.length();
                (if d > 0.0 { v / d } else { Vec3::Y }, d, false)
            }
        };
        let up = if (to_centre.z.abs() - 1.0).abs() < 0.1 {
            Vec3::Y
        } else {
            Vec3::Z
        };
        let left = to_centre.cross(up).normalize();
        Aim {
            centre,
            radius,
            distance,
            to_centre,
            left,
            parallel,
        }
    }
}

/// `v` turned by `angle` about the unit axis `a` (Rodrigues).
fn rotate(v: Vec3, a: Vec3, angle: f64) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + a.cross(v) * s + a * (a.dot(v) * (1.0 - c))
}

/// Shoot, trace and store the scene's photons; `None` when the scene has no
/// `photons { }` or nothing to shoot at.
pub fn shoot(
    world: &World,
    scene: &Scene,
    quality: u32,
    cancel: &AtomicBool,
) -> Result<Option<PovPhotonMap>, String> {
    let Some(settings) = scene.settings.photons.as_ref() else {
        return Ok(None);
    };
    if settings.gather_max == 0 || quality < 9 {
        return Ok(None);
    }
    // The units: every light that casts shadows against every target.
    let mut units = Vec::new();
    for (li, light) in scene.lights.iter().enumerate() {
        if light.shadowless {
            continue;
        }
        for (ti, t) in world.bounded.iter().enumerate() {
            let Some(m) = t.flags.photons.target else {
                continue;
            };
            let (lp, op) = (light.photons, t.flags.photons);
            let reflect = allowed(lp.reflection, op.reflection);
            let refract = allowed(lp.refraction, op.refraction);
            if reflect || refract {
                units.push(Unit {
                    light: li,
                    target: ti,
                    multiplier: m,
                    reflect,
                    refract,
                });
            }
        }
    }
    if units.is_empty() {
        return Ok(None);
    }
    let spacing = spacing_for(world, scene, settings, &units);
    let mut leaf_top = vec![u32::MAX; world.leaves.len()];
    let mut leaves = Vec::new();
    for (ti, t) in world.bounded.iter().enumerate() {
        leaves.clear();
        leaves_of(&t.node, &mut leaves);
        for &l in &leaves {
            leaf_top[l as usize] = ti as u32;
        }
    }
    let max_level = settings
        .max_trace_level
        .unwrap_or(scene.settings.max_trace_level)
        .max(1);
    let adc = settings.adc_bailout.unwrap_or(scene.settings.adc_bailout);
    let tracer = PhotonTracer {
        world,
        leaf_top: &leaf_top,
        max_level,
        adc,
        media: MediaTable::new(world, scene),
        form: Method3::for_version(scene.settings.language_version),
        media_steps: settings.media_max_steps,
        media_factor: settings.media_factor,
        jitter: settings.jitter,
    };
    let mut stored = Vec::new();
    let mut in_media = Vec::new();
    let mut shot_total = 0usize;
    for (ui, unit) in units.iter().enumerate() {
        if cancel.load(Ordering::Relaxed) {
            return Err(format!(
                "{} while shooting photons",
                luz_scene::interrupt::what_stopped()
            ));
        }
        let light = &scene.lights[unit.light];
        let aim = Aim::new(world, light, unit.target);
        let shots = directions(
            light,
            &aim,
            unit,
            spacing,
            settings,
            ui as u64,
            MAX_SHOT.saturating_sub(shot_total),
        );
        let spread = if aim.parallel {
            unit.multiplier * spacing
        } else {
            unit.multiplier * spacing / aim.distance.max(1e-12)
        };
        let area_factor = match (light.area, light.photons.area_light, aim.parallel) {
            (Some(a), true, false) => f64::from(a.size1 * a.size2),
            _ => 1.0,
        };
        let spread2 = spread * spread * area_factor;
        let beam = Beam {
            spread,
            spread2,
            parallel: aim.parallel,
        };
        let parts: Vec<(Stored, Vec<u32>)> = shots
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut out = Stored::default();
                let mut rings = Vec::new();
                if cancel.load(Ordering::Relaxed) {
                    return (out, rings);
                }
                for s in chunk {
                    if tracer.trace(unit, light, s, &beam, &mut out) {
                        rings.push(s.ring);
                    }
                }
                (out, rings)
            })
            .collect();
        // POV-Ray's autostop: once some ring has met the target, the first ring
        // past `autostop` of the cone that meets nothing ends the shooting.
        let mut hit_rings = std::collections::BTreeSet::new();
        for (_, r) in &parts {
            hit_rings.extend(r.iter().copied());
        }
        let last_ring = shots.last().map_or(0, |s| s.ring);
        let theta_max = cone_half_angle(&aim);
        let d_theta = if aim.parallel { spread } else { spread.atan() };
        let mut stop_ring = u32::MAX;
        if settings.autostop < 1.0 && d_theta > 0.0 {
            let mut seen = false;
            for ring in 0..=last_ring {
                let theta = f64::from(ring) * d_theta;
                let hit = hit_rings.contains(&ring);
                if seen && !hit && theta > settings.autostop * theta_max {
                    stop_ring = ring;
                    break;
                }
                seen |= hit;
            }
        }
        // Shot: the directions before the stop (the budget counts them all).
        shot_total += shots.iter().filter(|s| s.ring < stop_ring).count();
        for ((photons, _), chunk) in parts.into_iter().zip(shots.chunks(CHUNK)) {
            if chunk.first().is_some_and(|s| s.ring >= stop_ring) {
                break;
            }
            if chunk.last().is_some_and(|s| s.ring < stop_ring) {
                stored.extend(photons.surface);
                in_media.extend(photons.media);
            } else {
                // The chunk straddles the stop: keep the photons of earlier rings.
                let mut keep = Stored::default();
                for s in chunk.iter().filter(|s| s.ring < stop_ring) {
                    tracer.trace(unit, light, s, &beam, &mut keep);
                }
                stored.extend(keep.surface);
                in_media.extend(keep.media);
                break;
            }
        }
    }
    if cancel.load(Ordering::Relaxed) {
        return Err(format!(
            "{} while shooting photons",
            luz_scene::interrupt::what_stopped()
        ));
    }
    let map = PhotonMap::build(stored);
    let gather_max = settings.gather_max as usize;
    let radius = match settings.radius {
        Some(r) => r,
        None => auto_radius(&map, gather_max, false),
    } * settings.radius_multiplier;
    let media_map = PhotonMap::build(in_media);
    let media_radius = media_radius(&media_map, settings, None);
    Ok(Some(PovPhotonMap {
        map,
        radius,
        gather_min: settings.gather_min as usize,
        gather_max,
        expand_tolerance: settings.expand_tolerance,
        expand_min: settings.expand_min as usize,
        shot: shot_total,
        spacing,
        media_map,
        media_radius,
    }))
}

/// The media photons' gather radius: the scene's, or worked out from their
/// density in space (`saved`: the one a photon file holds), times its
/// multiplier, doubled as POV-Ray doubles it.
fn media_radius(map: &PhotonMap, settings: &PovPhotons, saved: Option<f64>) -> f64 {
    let r = match (settings.media_radius, saved) {
        (Some(r), _) => r * settings.media_radius_multiplier,
        (None, Some(r)) => return r,
        (None, None) => {
            auto_radius(map, settings.gather_max as usize, true) * settings.media_radius_multiplier
        }
    };
    2.0 * r
}

/// How a unit's photons spread: the angle (or, for a parallel light, the
/// distance) between neighbours, its square times the area light's size, and
/// whether the light is parallel.
struct Beam {
    spread: f64,
    spread2: f64,
    parallel: bool,
}

/// What a run of photons leaves: on surfaces and in media.
#[derive(Default)]
struct Stored {
    surface: Vec<Photon>,
    media: Vec<Photon>,
}

/// The half-angle of the target's sphere seen from the light (for a parallel
/// light: its radius).
fn cone_half_angle(aim: &Aim) -> f64 {
    if aim.parallel {
        aim.radius
    } else if aim.distance <= aim.radius {
        std::f64::consts::PI
    } else {
        (aim.radius / aim.distance).asin()
    }
}

/// The spacing: the scene's, or the one that makes `count` photons
/// (POV-Ray's estimate per unit: the target's disc over the spacing's square).
fn spacing_for(world: &World, scene: &Scene, s: &PovPhotons, units: &[Unit]) -> f64 {
    let Some(count) = s.count else {
        return s.spacing;
    };
    let mut total = 0.0;
    for u in units {
        let aim = Aim::new(world, &scene.lights[u.light], u.target);
        let mut x = std::f64::consts::PI * (aim.radius / (u.multiplier * s.spacing)).powi(2);
        if u.reflect && u.refract {
            x *= 1.5;
        }
        if !world.bounded[u.target].flags.photons.no_collect {
            if u.reflect && u.refract {
                x *= 3.0;
            } else if u.refract {
                x *= 2.0;
            }
        }
        total += 0.5 * x;
    }
    if total > 0.0 {
        s.spacing * (total / count).sqrt()
    } else {
        s.spacing
    }
}

/// The unit's photons in shooting order: rings of polar angle about the
/// direction to the target's centre, each stepped in azimuth, jittered.
fn directions(
    light: &luz_scene::Light,
    aim: &Aim,
    unit: &Unit,
    spacing: f64,
    s: &PovPhotons,
    seed: u64,
    budget: usize,
) -> Vec<Shot> {
    use std::f64::consts::{PI, TAU};
    let mut rng = SampleRng::from_seed(mix64(seed ^ 0x5057_5048_4f54));
    let mut spread = unit.multiplier * spacing;
    if !aim.parallel {
        spread /= aim.distance.max(1e-12);
    }
    let area = match (light.area, light.photons.area_light, aim.parallel) {
        (Some(a), true, false) if a.size1 * a.size2 > 1 => Some(a),
        _ => None,
    };
    if let Some(a) = area {
        spread *= f64::from(a.size1 * a.size2).sqrt();
    }
    let d_theta = if aim.parallel { spread } else { spread.atan() };
    let theta_max = cone_half_angle(aim);
    let mut out = Vec::new();
    if d_theta.is_nan() || d_theta <= 0.0 || !theta_max.is_finite() {
        return out;
    }
    // A light without its fade: the fade goes with the path length at the store.
    let cone = luz_scene::Light {
        fade_power: 0.0,
        ..light.clone()
    };
    let jitter = s.jitter;
    let mut ring = 0u32;
    loop {
        let theta = f64::from(ring) * d_theta;
        if theta >= theta_max {
            break;
        }
        let d_phi = if ring == 0 {
            TAU
        } else if aim.parallel {
            d_theta / theta
        } else {
            d_theta / theta.sin()
        };
        let mut phi = -PI + d_phi * rng.next_f64() * 0.5;
        while phi < PI {
            let th = theta + d_theta * (rng.next_f64() - 0.5) * jitter;
            let ph = phi + d_phi * (rng.next_f64() - 0.5) * jitter;
            phi += d_phi;
            let (origin, dir) = if aim.parallel {
                // From the plane through the light, across a disc about the
                // target's centre.
                let back =
                    aim.centre - aim.to_centre * (aim.centre - light.position).dot(aim.to_centre);
                let off = rotate(aim.left * th, aim.to_centre, ph);
                (back + off, aim.to_centre)
            } else {
                let d = aim.left * (-th.sin()) + aim.to_centre * th.cos();
                (light.position, rotate(d, aim.to_centre, ph).normalize())
            };
            // The light's points: its centre, or with `photons { area_light }`
            // its grid.
            let (n1, n2) = area.map_or((1, 1), |a| (a.size1, a.size2));
            let grid = |k: u32| -> Vec3 {
                let Some(a) = area else { return origin };
                let (i, j) = (k / n2, k % n2);
                let fu = if n1 > 1 {
                    f64::from(i) / f64::from(n1 - 1) - 0.5
                } else {
                    0.0
                };
                let fv = if n2 > 1 {
                    f64::from(j) / f64::from(n2 - 1) - 0.5
                } else {
                    0.0
                };
                origin + a.axis1 * fu + a.axis2 * fv
            };
            let n_points = f64::from(n1 * n2);
            for o in (0..n1 * n2).map(grid) {
                // A point of an area light aims its own direction at the target.
                let dir = if area.is_some() {
                    let v = aim.centre - o;
                    let l = v.length();
                    if l <= 0.0 {
                        continue;
                    }
                    let to = v / l;
                    let up = if (to.z.abs() - 1.0).abs() < 0.1 {
                        Vec3::Y
                    } else {
                        Vec3::Z
                    };
                    let left = to.cross(up).normalize();
                    let d = left * (-th.sin()) + to * th.cos();
                    rotate(d, to, ph).normalize()
                } else {
                    dir
                };
                let a = if aim.parallel {
                    1.0
                } else {
                    attenuate(&cone, -dir, 1.0)
                };
                if a < 1e-5 {
                    continue;
                }
                if out.len() >= budget {
                    return out;
                }
                out.push(Shot {
                    ray: Ray::new(o, dir),
                    color: light.color * (a / n_points),
                    ring,
                });
            }
        }
        ring += 1;
    }
    out
}

/// What a photon's tracing needs.
struct PhotonTracer<'a> {
    world: &'a World,
    /// The top-level object (index into `World::bounded`) of each leaf.
    leaf_top: &'a [u32],
    max_level: u32,
    adc: f64,
    /// The interiors' media, which dim photons and take media photons.
    media: MediaTable<'a>,
    form: Method3,
    /// `photons { media max_steps, factor }` (0 steps: no media photons).
    media_steps: u32,
    media_factor: f64,
    /// `photons { jitter }`, also of the media photons' steps.
    jitter: f64,
}

/// A photon in flight.
#[derive(Clone, Copy)]
struct Flight {
    ray: Ray,
    color: Vec3,
    /// Segments so far (POV-Ray's trace level).
    level: u32,
    weight: f64,
    /// Path length from the light.
    travelled: f64,
    interiors: Interiors,
    /// The last surface let it through unbent (`pass_through`): not stored.
    pass_prev: bool,
    /// Still on its way to the target.
    first: bool,
}

impl PhotonTracer<'_> {
    /// Trace one photon; returns whether it met the target.
    fn trace(
        &self,
        unit: &Unit,
        light: &luz_scene::Light,
        shot: &Shot,
        beam: &Beam,
        out: &mut Stored,
    ) -> bool {
        let world = self.world;
        let (spread2, parallel) = (beam.spread2, beam.parallel);
        let mut met = false;
        let mut stack = FLIGHTS.with(|c| std::mem::take(&mut *c.borrow_mut()));
        stack.clear();
        stack.push(Flight {
            ray: shot.ray,
            color: shot.color,
            level: 1,
            weight: 1.0,
            travelled: 0.0,
            interiors: Interiors::default(),
            pass_prev: false,
            first: true,
        });
        while let Some(f) = stack.pop() {
            let t_min = if f.level == 1 && f.travelled == 0.0 {
                1e-6
            } else {
                MIN_DEPTH
            };
            let Some(hit) = world.intersect(&f.ray, t_min, f64::INFINITY, RayKind::Photon) else {
                continue;
            };
            let p = f.ray.at(hit.t);
            let d = f.ray.direction;
            let travelled = f.travelled + hit.t;
            let material = world.material(&hit);
            let op = material.photons;
            let mut color = f.color;
            // Fading inside the interior it leaves.
            let mut n = world.normal(&hit, p);
            let from_inside = n.dot(d) > 0.0;
            if from_inside {
                n = -n;
                let it = &material.interior;
                if it.fade_power > 0.0 && it.fade_distance.abs() > 1e-10 {
                    color =
                        color.mul_elem(fade(it.fade_distance, it.fade_power, it.fade_color, hit.t));
                }
            }
            // The media of the interiors it crossed: media photons left along
            // the way (once it has met a surface, as POV-Ray leaves them), and
            // the photon dimmed by them.
            if self.media.any && !f.interiors.ids().is_empty() {
                let (hollow, list) = self.media.media_of(&f.interiors);
                if hollow && !list.is_empty() {
                    if f.level > 1 && !f.pass_prev && self.media_steps > 0 {
                        self.deposit(&list, &f, hit.t, color, light, beam, &mut out.media);
                    }
                    let through = super::media::transmittance(
                        self.form,
                        &list,
                        f.ray.origin,
                        d,
                        hit.t,
                        f.ray.time,
                    );
                    color = color.mul_elem(through);
                }
            }
            // `pass_through` objects let photons by unbent (filtered by their
            // pigment); on its way to the target nothing else may stop it.
            let pass_this = op.pass_through;
            let on_target =
                f.first && self.leaf_top.get(hit.leaf as usize) == Some(&(unit.target as u32));
            if f.first {
                if on_target {
                    met = true;
                } else if !pass_this {
                    continue;
                }
            }
            // Stored wherever it lands after its first segment.
            if f.level > 1 && !f.pass_prev && !op.no_collect {
                let mut power = color * spread2;
                if !parallel {
                    power *= travelled * travelled;
                }
                if light.fade_power > 0.0 && light.fade_distance.abs() > 1e-10 {
                    power *= 2.0 / (1.0 + (travelled / light.fade_distance).powf(light.fade_power));
                }
                out.surface.push(Photon::new(
                    [p.x as f32, p.y as f32, p.z as f32],
                    [power.x as f32, power.y as f32, power.z as f32],
                    [-d.x as f32, -d.y as f32, -d.z as f32],
                ));
            }
            if f.level >= self.max_level {
                continue;
            }
            let still_first = f.first && !on_target;
            // The layers: what they let through and what they reflect.
            let (texture, tp) = material.texture_at(p, hit.time, from_inside);
            let cos_i = -d.dot(n);
            let entering = !f.interiors.contains(material.interior_id);
            let mut fil_col = Vec3::ONE;
            let lp = light.photons;
            let reflect = !pass_this && allowed(lp.reflection, op.reflection);
            let refract = pass_this || allowed(lp.refraction, op.refraction);
            for layer in texture_layers(texture).rev() {
                let c = eval_pigment(&layer.pigment, tp);
                let fin = &layer.finish;
                let refl = reflectivity(
                    fin,
                    cos_i,
                    entering,
                    f.interiors.last_ior(),
                    material.interior.ior,
                );
                if let (Some(r), true) = (refl, reflect) {
                    let mut rc = r;
                    if fin.reflection.metallic > 0.0 {
                        let fr = metallic_fresnel(cos_i);
                        rc = rc.mul_elem(
                            Vec3::ONE
                                + (c.rgb - Vec3::ONE) * (fin.reflection.metallic * (1.0 - fr)),
                        );
                    }
                    rc = rc.mul_elem(fil_col);
                    let w = f.weight * rc.max_component();
                    if w >= self.adc && f.level < self.max_level {
                        let rd = d.reflect(n).normalize();
                        stack.push(Flight {
                            ray: Ray::new(p, rd),
                            color: color.mul_elem(rc),
                            level: f.level + 1,
                            weight: w,
                            travelled,
                            interiors: f.interiors,
                            pass_prev: false,
                            first: false,
                        });
                    }
                }
                fil_col = fil_col.mul_elem(c.rgb * c.filter + Vec3::splat(c.transmit));
                if fin.conserve_energy {
                    if let Some(r) = refl {
                        fil_col = fil_col.mul_elem(Vec3::ONE - r).max(Vec3::ZERO);
                    }
                }
            }
            if !refract || fil_col.max_component() <= self.adc {
                continue;
            }
            let w = f.weight * fil_col.max_component();
            if w < self.adc {
                continue;
            }
            let color = color.mul_elem(fil_col);
            let next_level = f.level + 1;
            let (dir, interiors) = if pass_this {
                (d, f.interiors)
            } else {
                match refract_photon(
                    d,
                    n,
                    material.interior_id,
                    material.interior.ior,
                    &f.interiors,
                ) {
                    Some(x) => x,
                    None => continue,
                }
            };
            stack.push(Flight {
                ray: Ray::new(p, dir),
                color,
                level: next_level,
                weight: w,
                travelled,
                interiors,
                pass_prev: pass_this,
                first: still_first,
            });
        }
        FLIGHTS.with(|c| *c.borrow_mut() = stack);
        met
    }
}

impl PhotonTracer<'_> {
    /// POV-Ray's media photons along `f`'s segment of length `length` through
    /// the media `list`: steps of `factor` times the photons' spacing where the
    /// photon is (`spread · D`, `D` its distance from the light), at most
    /// `max_steps` (then longer), each a photon of the colour it entered with
    /// times the volume it stands for: `spread² · D²` across by its step along.
    #[allow(clippy::too_many_arguments)]
    fn deposit(
        &self,
        list: &[MediaRef],
        f: &Flight,
        length: f64,
        color: Vec3,
        light: &luz_scene::Light,
        beam: &Beam,
        out: &mut Vec<Photon>,
    ) {
        if !list
            .iter()
            .any(|m| m.media.scattering.max_component() > 0.0)
        {
            return;
        }
        let lead = super::media::lead_media(list);
        let pieces = (lead.intervals.max(1) as usize).min(1000);
        let ds = length / pieces as f64;
        // The photons' spacing per unit step at the segment's start.
        let unit = if beam.parallel {
            beam.spread
        } else {
            beam.spread * f.travelled
        };
        if unit.is_nan() || ds.is_nan() || unit <= 0.0 || ds <= 0.0 {
            return;
        }
        let d = f.ray.direction;
        let mut rng = SampleRng::from_seed(mix64(
            d.x.to_bits()
                ^ d.y.to_bits().rotate_left(21)
                ^ d.z.to_bits().rotate_left(42)
                ^ u64::from(f.level),
        ));
        for k in 0..pieces {
            let s0 = k as f64 * ds;
            let want = ds / (unit * self.media_factor);
            let (steps, factor) = if want <= f64::from(self.media_steps) {
                (want as usize, self.media_factor)
            } else {
                let n = self.media_steps as usize;
                (n, ds / (unit * n as f64))
            };
            for j in 0..steps {
                let d0 = (j as f64 + 0.5 + self.jitter * (rng.next_f64() - 0.5)) / steps as f64;
                let t = s0 + d0 * ds;
                let depth = f.travelled + t;
                let mut power = color * (factor * beam.spread * beam.spread2);
                if !beam.parallel {
                    power *= depth * depth * depth;
                }
                if light.fade_power > 0.0 && light.fade_distance.abs() > 1e-10 {
                    power *= 2.0 / (1.0 + (depth / light.fade_distance).powf(light.fade_power));
                }
                let p = f.ray.at(t);
                out.push(Photon::new(
                    [p.x as f32, p.y as f32, p.z as f32],
                    [power.x as f32, power.y as f32, power.z as f32],
                    [-d.x as f32, -d.y as f32, -d.z as f32],
                ));
            }
        }
    }
}

/// The refracted direction through a surface of interior `id` (index `ior`)
/// with normal `n` facing the ray, and the interiors beyond; total internal
/// reflection reflects it (staying inside).
fn refract_photon(
    d: Vec3,
    n: Vec3,
    id: u32,
    ior: f64,
    interiors: &Interiors,
) -> Option<(Vec3, Interiors)> {
    let mut next = *interiors;
    let eta = match interiors.position(id) {
        None => {
            let e = interiors.last_ior() / ior;
            next.push(id, ior);
            e
        }
        Some(i) => {
            next.remove(i);
            ior / next.last_ior()
        }
    };
    if (eta - 1.0).abs() < 1e-10 {
        return Some((d, next));
    }
    let c = -d.dot(n);
    let k = 1.0 + eta * eta * (c * c - 1.0);
    if k < 0.0 {
        return Some((d.reflect(n).normalize(), *interiors));
    }
    Some(((d * eta + n * (eta * c - k.sqrt())).normalize(), next))
}

/// POV-Ray's automatic gather radius: the mean density over a sample of the
/// photons (each's `gather` nearest), the radius that holds `gather` photons
/// at that density, widened by how many samples are much thinner than it.
/// `volume`: densities per volume (media photons), else per area.
fn auto_radius(map: &PhotonMap, gather: usize, volume: bool) -> f64 {
    use std::f64::consts::PI;
    let n = map.len();
    if n == 0 {
        return 1.0;
    }
    let density_in = |found: usize, r2: f64| {
        if volume {
            3.0 * found as f64 / (4.0 * PI * r2 * r2.sqrt())
        } else {
            found as f64 / (PI * r2)
        }
    };
    let k = (n / 20).clamp(100, 1000).min(n);
    let mut near = Nearest::with_capacity(gather);
    let photons = map.photons();
    let at = |i: usize| photons[i].position;
    let mut sum = 0.0;
    let mut used = 0usize;
    for s in 0..k {
        let i = (s * n) / k;
        map.nearest(at(i), gather.max(1), f32::INFINITY, &mut near);
        if let Some(r2) = near.farthest() {
            let r2 = f64::from(r2);
            if r2 > 0.0 {
                sum += density_in(near.found.len(), r2);
                used += 1;
            }
        }
    }
    if used == 0 || sum <= 0.0 {
        return 1.0;
    }
    let density = sum / used as f64;
    let r0 = if volume {
        (3.0 * gather as f64 / (4.0 * PI * density)).powf(0.3333)
    } else {
        (gather as f64 / (PI * density)).sqrt()
    };
    let mut thin = 0usize;
    for s in 0..k {
        let i = ((2 * s + 1) * n) / (2 * k);
        map.nearest(at(i.min(n - 1)), gather.max(1), (r0 * r0) as f32, &mut near);
        let rho = density_in(near.found.len(), r0 * r0);
        if rho > 0.05 * density && rho < 0.7 * density {
            thin += 1;
        }
    }
    r0 * (1.0 + 20.0 * thin as f64 / k as f64)
}

impl PovPhotonMap {
    /// The photons lighting `p` (raw normal `n`, facing the viewer), into
    /// `out`, and the squared radius they stand in; `None` when there are none.
    pub fn gather(&self, p: Vec3, n: Vec3, out: &mut Nearest) -> Option<f64> {
        self.gather_adaptive(&self.map, self.radius, p, Some(n), out)
    }

    /// The media photons around `p` (a ball), into `out`, and the squared
    /// radius they stand in; `None` when there are none.
    pub fn gather_media(&self, p: Vec3, out: &mut Nearest) -> Option<f64> {
        self.gather_adaptive(&self.media_map, self.media_radius, p, None, out)
    }

    /// POV-Ray's adaptive gather in `map` within radius `r` of `p`.
    fn gather_adaptive(
        &self,
        map: &PhotonMap,
        r: f64,
        p: Vec3,
        n: Option<Vec3>,
        out: &mut Nearest,
    ) -> Option<f64> {
        if map.is_empty() {
            return None;
        }
        let (found, r2) = self.gather_within(map, p, n, r * r, out);
        if found >= self.gather_min || self.gather_min == 0 {
            return (found > 0).then_some(r2);
        }
        // Too few: try three times as wide, and keep it if the density holds.
        let mut wide = WIDE.with(|c| std::mem::take(&mut *c.borrow_mut()));
        let (found2, r2b) = self.gather_within(map, p, n, 9.0 * r * r, &mut wide);
        let old = found as f64 / r2;
        let new = found2 as f64 / r2b;
        let accept = (old > 0.0 && (new - old) / old < self.expand_tolerance)
            || (found2 > 0 && found2 < self.expand_min);
        let result = if accept && found2 > 0 {
            std::mem::swap(out, &mut wide);
            Some(r2b)
        } else {
            (found > 0).then_some(r2)
        };
        WIDE.with(|c| *c.borrow_mut() = wide);
        result
    }

    /// The `gather max` nearest within `sqrt(r2)`, photons off the tangent
    /// plane of normal `n` (if any) counted farther; their number and the
    /// radius² used.
    fn gather_within(
        &self,
        map: &PhotonMap,
        p: Vec3,
        n: Option<Vec3>,
        r2: f64,
        out: &mut Nearest,
    ) -> (usize, f64) {
        let k = self.gather_max.max(1);
        map.nearest([p.x as f32, p.y as f32, p.z as f32], k, r2 as f32, out);
        let full = out.found.len() == k;
        if let Some(n) = n {
            let photons = map.photons();
            out.found.retain(|&(d2, i)| {
                let v = photons[i as usize].point() - p;
                f64::from(d2) * (1.0 + 16.0 * n.dot(v).abs()) <= r2
            });
        }
        let used = if full {
            out.found
                .iter()
                .map(|e| f64::from(e.0))
                .fold(0.0, f64::max)
                .max(1e-30)
        } else {
            r2
        };
        (out.found.len(), used)
    }
}

thread_local! {
    /// Each thread's stack of photons in flight (no allocation per photon).
    static FLIGHTS: std::cell::RefCell<Vec<Flight>> = const { std::cell::RefCell::new(Vec::new()) };
    /// Each thread's buffer for a widened gather (no allocation per hit).
    static WIDE: std::cell::RefCell<Nearest> = std::cell::RefCell::new(Nearest::default());
}

/// The first bytes of a photon map file (`save_file` / `load_file`).
const FILE_MAGIC: &[u8; 8] = b"LUZPHOT1";

impl PovPhotonMap {
    /// The map as bytes (`save_file`): a header, then each photon's 20 bytes;
    /// then, where there are media photons, their number, their gather radius
    /// and theirs.
    pub fn to_bytes(&self) -> Vec<u8> {
        let photons = self.map.photons();
        let media = self.media_map.photons();
        let mut b = Vec::with_capacity(56 + 20 * (photons.len() + media.len()));
        b.extend_from_slice(FILE_MAGIC);
        b.extend_from_slice(&(photons.len() as u64).to_le_bytes());
        b.extend_from_slice(&(self.shot as u64).to_le_bytes());
        b.extend_from_slice(&self.spacing.to_le_bytes());
        b.extend_from_slice(&self.radius.to_le_bytes());
        let put = |b: &mut Vec<u8>, photons: &[Photon]| {
            for p in photons {
                for c in p.position {
                    b.extend_from_slice(&c.to_le_bytes());
                }
                b.extend_from_slice(&p.power);
                b.extend_from_slice(&[p.theta, p.phi, p.bounces, 0]);
            }
        };
        put(&mut b, photons);
        if !media.is_empty() {
            b.extend_from_slice(&(media.len() as u64).to_le_bytes());
            b.extend_from_slice(&self.media_radius.to_le_bytes());
            put(&mut b, media);
        }
        b
    }

    /// A map read from [`PovPhotonMap::to_bytes`]'s bytes, gathered with the
    /// scene's `settings` (its radii are the saved ones unless the scene gives
    /// them).
    pub fn from_bytes(bytes: &[u8], settings: &PovPhotons) -> Result<PovPhotonMap, String> {
        let bad = || "not a luz photon map file".to_string();
        let damaged = || "the photon map file is cut short or damaged".to_string();
        if bytes.len() < 40 || &bytes[..8] != FILE_MAGIC {
            return Err(bad());
        }
        let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
        let f64_at = |i: usize| f64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
        let n = usize::try_from(u64_at(8)).map_err(|_| bad())?;
        let shot = usize::try_from(u64_at(16)).map_err(|_| bad())?;
        let (spacing, saved_radius) = (f64_at(24), f64_at(32));
        let end = n
            .checked_mul(20)
            .and_then(|x| x.checked_add(40))
            .filter(|&e| e <= bytes.len())
            .ok_or_else(damaged)?;
        if !(saved_radius > 0.0 && saved_radius.is_finite()) {
            return Err(damaged());
        }
        let read = |records: &[u8]| -> Result<Vec<Photon>, String> {
            let mut photons = Vec::with_capacity(records.len() / 20);
            for r in records.chunks_exact(20) {
                let f = |i: usize| f32::from_le_bytes(r[i..i + 4].try_into().unwrap());
                let position = [f(0), f(4), f(8)];
                if !position.iter().all(|c| c.is_finite()) {
                    return Err("the photon map file holds a photon at no finite place".into());
                }
                photons.push(Photon {
                    position,
                    power: [r[12], r[13], r[14], r[15]],
                    theta: r[16],
                    phi: r[17],
                    axis: 0,
                    bounces: r[18],
                });
            }
            Ok(photons)
        };
        let photons = read(&bytes[40..end])?;
        let (media, saved_media_radius) = if end == bytes.len() {
            (Vec::new(), None)
        } else {
            if bytes.len() < end + 16 {
                return Err(damaged());
            }
            let m = usize::try_from(u64_at(end)).map_err(|_| damaged())?;
            let r = f64_at(end + 8);
            if m.checked_mul(20).and_then(|x| x.checked_add(end + 16)) != Some(bytes.len())
                || !(r > 0.0 && r.is_finite())
            {
                return Err(damaged());
            }
            (read(&bytes[end + 16..])?, Some(r))
        };
        let media_map = PhotonMap::build(media);
        let media_radius = media_radius(&media_map, settings, saved_media_radius);
        let radius = match settings.radius {
            Some(r) => r * settings.radius_multiplier,
            None => saved_radius,
        };
        Ok(PovPhotonMap {
            map: PhotonMap::build(photons),
            radius,
            gather_min: settings.gather_min as usize,
            gather_max: settings.gather_max as usize,
            expand_tolerance: settings.expand_tolerance,
            expand_min: settings.expand_min as usize,
            shot,
            spacing,
            media_map,
            media_radius,
        })
    }
}
