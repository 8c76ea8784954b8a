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
use luz_scene::{Color, Finish, LightKind, Scene, Texture};

use crate::texture::eval_pigment;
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
}

impl Default for TracerOptions {
    fn default() -> Self {
        TracerOptions {
            refraction: true,
            legacy_filter: false,
        }
    }
}

/// Why a ray path stopped, for the ray-depth view and statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StopReason {
    /// Nothing was hit: the background.
    #[default]
    Miss,
    /// A matte surface: no secondary rays.
    Matte,
    /// `max_trace_level` reached.
    DepthLimit,
    /// The ray's contribution fell below `adc_bailout`.
    Negligible,
}

/// Counters per thread, summed at the end.
#[derive(Clone, Copy, Debug, Default)]
pub struct RayStats {
    /// Camera rays.
    pub camera: u64,
    /// Reflected rays.
    pub reflected: u64,
    /// Refracted or continued rays.
    pub transmitted: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Paths stopped by each rule: miss, matte, depth limit, negligible.
    pub stops: [u64; 4],
    /// Acceleration-structure nodes visited (scene BVH and mesh accelerators).
    pub nodes: u64,
    /// Objects and triangles tested.
    pub primitives: u64,
}

impl RayStats {
    /// Add another thread's counts.
    pub fn add(&mut self, o: &RayStats) {
        self.camera += o.camera;
        self.reflected += o.reflected;
        self.transmitted += o.transmitted;
        self.shadow += o.shadow;
        for i in 0..4 {
            self.stops[i] += o.stops[i];
        }
        self.nodes += o.nodes;
        self.primitives += o.primitives;
    }
    /// All rays.
    pub fn total(&self) -> u64 {
        self.camera + self.reflected + self.transmitted + self.shadow
    }
}

/// The interiors a ray is inside, innermost last.
#[derive(Clone, Copy, Debug, Default)]
pub struct Interiors {
    ids: [u32; MAX_INTERIORS],
    iors: [f64; MAX_INTERIORS],
    n: usize,
}

impl Interiors {
    fn last_ior(&self) -> f64 {
        if self.n == 0 {
            1.0
        } else {
            self.iors[self.n - 1]
        }
    }
    fn position(&self, id: u32) -> Option<usize> {
        self.ids[..self.n].iter().position(|&i| i == id)
    }
    fn remove(&mut self, at: usize) {
        for i in at..self.n - 1 {
            self.ids[i] = self.ids[i + 1];
            self.iors[i] = self.iors[i + 1];
        }
        self.n -= 1;
    }
    fn push(&mut self, id: u32, ior: f64) {
        if self.n < MAX_INTERIORS {
            self.ids[self.n] = id;
            self.iors[self.n] = ior;
            self.n += 1;
        }
    }
    /// True when the ray is inside interior `id`.
    pub fn contains(&self, id: u32) -> bool {
        self.position(id).is_some()
    }
}

/// What one traced path reports besides its colour.
#[derive(Clone, Copy, Debug, Default)]
pub struct PathInfo {
    /// Deepest trace level reached (1 for a primary ray that hit something).
    pub max_level: u32,
    /// How the primary ray's own recursion ended.
    pub stop: StopReason,
}

/// The classic tracer over a prepared world.
pub struct Whitted<'a> {
    world: &'a World,
    scene: &'a Scene,
    options: TracerOptions,
    camera_interiors: Interiors,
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
        let mut camera_interiors = Interiors::default();
        for &id in &world.camera_interiors {
            if let Some(m) = world.materials.iter().find(|m| m.interior_id == id) {
                camera_interiors.push(id, m.interior.ior);
            }
        }
        Whitted {
            world,
            scene,
            options,
            camera_interiors,
        }
    }

    /// Radiance along a camera ray (direction normalised).
    pub fn trace_camera(&self, ray: &Ray, stats: &mut RayStats, info: &mut PathInfo) -> Vec3 {
        stats.camera += 1;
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
        if level > settings.max_trace_level {
            stats.stops[2] += 1;
            if info.stop != StopReason::Miss || level == 1 {
                info.stop = StopReason::DepthLimit;
            }
            return Vec3::ZERO;
        }
        if weight < settings.adc_bailout {
            stats.stops[3] += 1;
            return Vec3::ZERO;
        }
        let t_min = if kind == RayKind::Camera {
            1e-6
        } else {
            MIN_DEPTH
        };
        let Some(hit) = self.world.intersect(ray, t_min, f64::INFINITY, kind) else {
            stats.stops[0] += 1;
            return self.fog(self.sky(ray.direction), f64::INFINITY);
        };
        info.max_level = info.max_level.max(level);
        let c = self.shade(ray, &hit, level, weight, interiors, stats, info);
        self.fog(c, hit.t)
    }

    /// Constant fog over a ray of length `t` (POV-Ray's fog_type 1): the light keeps
    /// `k = exp(-t / distance)` plus the fog's transmitted share of the rest.
    fn fog(&self, mut c: Vec3, t: f64) -> Vec3 {
        for f in &self.scene.fogs {
            let k = (-t / f.distance).exp();
            let tr = f.color.transmit;
            c = c * (k + (1.0 - k) * tr) + f.color.rgb * ((1.0 - k) * (1.0 - tr));
        }
        c
    }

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
        let settings = &self.scene.settings;
        let d = ray.direction;
        let p = ray.at(hit.t);
        let mut n = self.world.normal(hit, p);
        let from_inside = n.dot(d) > 0.0;
        if from_inside {
            n = -n;
        }
        let material = self.world.material(hit);
        let (texture, texture_transform) = match &material.interior_texture {
            Some((t, tf)) if from_inside => (t, tf),
            _ => (&material.texture, &material.texture_transform),
        };
        let tp = texture_transform.point(p);
        let layers = texture_layers(texture);

        let mut result = Vec3::ZERO;
        let mut fil_col = Vec3::ONE;
        let mut trans = 1.0f64;
        let mut reflections: [Option<PendingReflection>; 8] = [None; 8];
        let mut top_finish: Option<&Finish> = None;
        let cos_i = -d.dot(n);
        let interior = &material.interior;
        let entering = !interiors.contains(material.interior_id);
        for (li, layer) in layers.rev().enumerate() {
            if trans <= settings.adc_bailout {
                break;
            }
            let c = eval_pigment(&layer.pigment, tp);
            let f = &layer.finish;
            if top_finish.is_none() {
                top_finish = Some(f);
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
            let mut local = c.rgb.mul_elem(f.ambient.mul_elem(settings.ambient_light)) * att;
            local += c.rgb.mul_elem(f.emission) * att;
            local += self.direct_light(p, d, n, &c, f, att, stats);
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

        let mut total_internal = false;
        let mut secondary = false;
        if trans > settings.adc_bailout {
            let w = weight * fil_col.abs().max_component();
            if w >= settings.adc_bailout {
                secondary = true;
                let (col, tir) = self.transmit(ray, p, n, hit, level, w, interiors, stats, info);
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
        for (li, r) in reflections.iter().enumerate() {
            let Some(r) = r else { continue };
            if li == 0 && total_internal {
                continue;
            }
            if r.weight < settings.adc_bailout {
                continue;
            }
            secondary = true;
            let rdir = reflect_direction(d, n).normalize();
            stats.reflected += 1;
            let rr = Ray::new(p, rdir);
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

    /// What a ray that hits nothing sees: the sky sphere's layers (top first, each
    /// letting through `rgb·filter + transmit` of what lies below) over the background.
    fn sky(&self, d: Vec3) -> Vec3 {
        let bg = &self.scene.background;
        let background = bg.rgb * (1.0 - bg.transmit);
        let Some(sky) = &self.scene.sky else {
            return background;
        };
        let p = sky.transform.inverse_vector(d).normalize();
        let mut out = Vec3::ZERO;
        let mut through = Vec3::ONE;
        for pigment in sky.pigments.iter().rev() {
            let c = eval_pigment(pigment, p);
            out += c.rgb.mul_elem(through) * (1.0 - c.filter - c.transmit).max(0.0);
            through = through.mul_elem(c.rgb * c.filter + Vec3::splat(c.transmit));
            if through.max_component() <= 0.0 {
                return out;
            }
        }
        out + background.mul_elem(through)
    }

    /// Refraction or straight continuation through the surface; returns the colour and
    /// whether total internal reflection happened.
    #[allow(clippy::too_many_arguments)]
    fn transmit(
        &self,
        ray: &Ray,
        p: Vec3,
        n: Vec3,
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
            let r = Ray::new(p, d);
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
        // Heckbert's formulation of Snell's law; n faces the incoming ray.
        let c = -d.dot(n);
        let k = 1.0 + eta * eta * (c * c - 1.0);
        if k < 0.0 {
            // Total internal reflection: the transmitted weight goes to a reflected ray.
            let rdir = reflect_direction(d, n).normalize();
            let r = Ray::new(p, rdir);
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
        let r = Ray::new(p, t);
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
        stats: &mut RayStats,
    ) -> Vec3 {
        let mut out = Vec3::ZERO;
        if f.diffuse == 0.0 && f.phong == 0.0 && f.specular == 0.0 {
            return out;
        }
        for light in &self.scene.lights {
            let (ldir, ldist) = match light.kind {
                LightKind::Parallel { point_at } => {
                    let axis = (point_at - light.position).normalize();
                    let ldir = -axis;
                    (ldir, (light.position - p).dot(ldir).max(0.0))
                }
                _ => {
                    let v = light.position - p;
                    let l = v.length();
                    if l == 0.0 {
                        continue;
                    }
                    (v / l, l)
                }
            };
            let mut lc = light.color * attenuate(light, ldir, ldist);
            if lc == Vec3::ZERO {
                continue;
            }
            let cos_l = n.dot(ldir);
            if cos_l < 1e-10 {
                continue;
            }
            if !light.shadowless {
                lc = self.shadow(p, ldir, ldist, lc, stats);
                if lc == Vec3::ZERO {
                    continue;
                }
            }
            if f.diffuse != 0.0 {
                let shaped = if f.brilliance == 1.0 {
                    cos_l
                } else {
                    cos_l.powf(f.brilliance)
                };
                let k = shaped * f.diffuse * att;
                out += c.rgb.mul_elem(lc) * k;
            }
            if light.shadowless {
                continue;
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
                if cr > 0.0
                    && (f.phong_size < 60.0 || cr > 0.0008)
                    && f.phong_size * (1.0 - cr) < 24.0
                {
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
        }
        out
    }

    /// Light arriving at `p` from a light `ldist` away along `ldir`, through filtering surfaces.
    fn shadow(&self, p: Vec3, ldir: Vec3, ldist: f64, mut lc: Vec3, stats: &mut RayStats) -> Vec3 {
        stats.shadow += 1;
        match self.world.occluded(
            &Ray::new(p, ldir),
            SHADOW_TOLERANCE,
            ldist - SHADOW_TOLERANCE,
        ) {
            Some(true) => return Vec3::ZERO,
            Some(false) => return lc,
            None => {}
        }
        let mut origin = p;
        let mut remaining = ldist;
        for _ in 0..64 {
            stats.shadow += 1;
            let ray = Ray::new(origin, ldir);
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
            let tp = material.texture_transform.point(q);
            let mut f = Vec3::ONE;
            for layer in texture_layers(&material.texture) {
                let c = eval_pigment(&layer.pigment, tp);
                f = f.mul_elem(c.rgb * c.filter + Vec3::splat(c.transmit));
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

/// The layers of a texture, bottom first.
fn texture_layers(t: &Texture) -> impl DoubleEndedIterator<Item = &Texture> {
    std::iter::once(t).chain(t.layers.iter())
}

/// `d - 2 (d.n) n`.
#[inline]
fn reflect_direction(d: Vec3, n: Vec3) -> Vec3 {
    d.reflect(n)
}

/// POV-Ray's light attenuation: spotlight cone and `fade_distance`/`fade_power`.
fn attenuate(light: &luz_scene::Light, ldir: Vec3, dist: f64) -> f64 {
    let mut a = 1.0;
    if let LightKind::Spot {
        point_at,
        radius,
        falloff,
        tightness,
    } = light.kind
    {
        let axis = (point_at - light.position).normalize();
        let c = (-ldir).dot(axis);
        if c <= 0.0 {
            return 0.0;
        }
        a = if tightness != 0.0 {
            c.powf(tightness)
        } else {
            1.0
        };
        let (cr, cf) = (radius.to_radians().cos(), falloff.to_radians().cos());
        if c < cr {
            a *= smoothstep(cf, cr, c);
        }
    }
    if a > 0.0 && light.fade_power > 0.0 && light.fade_distance.abs() > 1e-10 {
        a *= 2.0 / (1.0 + (dist / light.fade_distance).powf(light.fade_power));
    }
    a
}

fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    if x < lo {
        0.0
    } else if x >= hi {
        1.0
    } else {
        let t = (x - lo) / (hi - lo);
        t * t * (3.0 - 2.0 * t)
    }
}

/// Interior fading over a distance.
fn fade(distance: f64, power: f64, color: Vec3, dist: f64) -> Vec3 {
    if power >= 1000.0 {
        (Vec3::ONE - color).map(|c| (-c * dist / distance).exp())
    } else {
        color + (Vec3::ONE - color) / (1.0 + (dist / distance).powf(power))
    }
}

/// The approximate Fresnel term POV-Ray uses to tint metallic highlights.
fn metallic_fresnel(cos: f64) -> f64 {
    let x = cos.clamp(-1.0, 1.0).acos() / std::f64::consts::FRAC_PI_2;
    (0.014567225 / ((x - 1.12) * (x - 1.12)) - 0.011612903).clamp(0.0, 1.0)
}

/// The reflection colour of a finish at incidence `cos_i`, or `None` when it does not reflect.
fn reflectivity(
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
