//! The runtime lights of the physically based methods, built once from the
//! scene description: POV-Ray's point, spot, parallel and area lights, every
//! emissive surface, and the environment (background and `sky_sphere`). Each
//! offers `sample_li` (a direction towards the light from a shading point with
//! the radiance arriving along it and its density), `pdf_li`, `sample_le` (a
//! point and direction of emission, for photon tracing) and `power`; a
//! [`Lights`] set picks one light in proportion to its power.
//!
//! Units. Emissive surfaces and the environment carry radiance
//! (W·m⁻²·sr⁻¹). POV-Ray's light sources have no inverse-square law: a
//! `light_source` of colour C lights a surface facing it with `diffuse·C` at
//! any distance (less by `fade_distance`/`fade_power`, the spotlight's cone).
//! So that the path tracer's direct light equals the classic tracer's, a POV-Ray
//! light delivers irradiance `π·C·fade(d)·cos θ` at distance d: `sample_li`
//! returns `π·C·fade(d)` as its "radiance" with a delta density of 1.
//! `sample_le` gives such a light's photons `π·C` per steradian (in the
//! spotlight's cone); photon tracing multiplies a photon's flux by `d²·fade(d)`
//! where it first lands, d away, so that photons light surfaces as
//! `sample_li` does.
//! `area_light` becomes a true extended source: a point uniform on its
//! rectangle (or disc, with `circular`), each point such a light of the same
//! colour. POV-Ray's area lights are invisible (as in POV-Ray), so only light
//! sampling finds them.
//!
//! Emission is one-sided, as in Mitsuba and pbrt: closed shapes emit outwards;
//! polygons, triangles and meshes without `inside_vector` emit from their front,
//! the side from which their vertices turn clockwise in POV-Ray's left-handed
//! space (the side a right-handed renderer calls the front once z is negated,
//! which is how scenes are carried between them); a disc emits along its normal.

pub mod pov;

use std::f64::consts::PI;

use luz_math::{Ray, Transform, Vec3};
use luz_scene::{LightKind, Scene};

use crate::color::Rgb;
use crate::shapes::{triangle_area, Geometry, ShapeHit};
use crate::texture::eval_pigment;
use crate::warp::{
    concentric_disc, cosine_hemisphere, uniform_sphere, uniform_triangle, Frame, UNIFORM_SPHERE_PDF,
};
use crate::world::{Hit, Node, World};

/// What a ray that hits nothing sees: the sky sphere's layers (top first, each
/// letting through `rgb·filter + transmit` of what lies below) over the background;
/// for scenes before `#version 3.7`, POV-Ray's older mixing of the layers.
pub fn sky_color(scene: &Scene, d: Vec3) -> Vec3 {
    let bg = &scene.background;
    let background = bg.rgb * (1.0 - bg.transmit);
    let Some(sky) = &scene.sky else {
        return background;
    };
    let p = sky.transform.inverse_vector(d).normalize();
    if scene.settings.language_version < 3.7 - 1e-9 {
        // POV-Ray before 3.7: each layer is let through by the product of the
        // filters above plus the product of their transmits (a grey, not a
        // tint), and the background by the products' colour.
        let (mut out, mut rgb, mut filter, mut transmit) = (Vec3::ZERO, Vec3::ONE, 1.0, 1.0);
        let mut trans = 1.0f64;
        for pigment in sky.pigments.iter().rev() {
            let c = eval_pigment(pigment, p);
            out += c.rgb * (trans * (1.0 - c.filter - c.transmit));
            rgb = rgb.mul_elem(c.rgb);
            filter *= c.filter;
            transmit *= c.transmit;
            trans = filter.abs() + transmit.abs();
        }
        return out + bg.rgb.mul_elem(rgb * filter + Vec3::splat(transmit));
    }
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

/// A direction towards a light from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point towards the light (world space).
    pub wi: Vec3,
    /// Radiance arriving along `wi` (W·m⁻²·sr⁻¹; for POV-Ray's lights see the
    /// module's note on units).
    pub li: Rgb,
    /// Density of `wi` per steradian (1 for delta lights).
    pub pdf: f64,
    /// Distance to the sampled point (infinite for parallel lights and the environment).
    pub distance: f64,
    /// A delta light (no other strategy can find it: no MIS).
    pub delta: bool,
}

/// A point and direction of emission (for photon tracing).
#[derive(Clone, Copy, Debug)]
pub struct EmissionSample {
    /// The ray leaving the light (unit direction).
    pub ray: Ray,
    /// Radiance (or, for POV-Ray's lights, `π·C`) carried by the ray.
    pub le: Rgb,
    /// Density of the origin per unit area (1 for point lights).
    pub pdf_position: f64,
    /// Density of the direction per steradian.
    pub pdf_direction: f64,
    /// The cosine between the direction and the emitting surface's normal (1 where
    /// there is none).
    pub cos: f64,
}

/// One light.
#[derive(Clone, Debug)]
pub enum Light {
    /// A POV-Ray `light_source`: point, spot, parallel, with or without `area_light`.
    Pov(luz_scene::Light),
    /// An emissive surface.
    Emitter(Emitter),
    /// The background and sky sphere (or, in the furnace, uniform white).
    Environment(Environment),
}

/// Where an emissive surface's points are drawn from.
#[derive(Clone, Debug)]
enum EmitterShape {
    /// Flat faces, in world space, picked by area; with each face's front normal.
    /// A face is a triangle, or with `quad` the parallelogram `t0 + u·(t1 − t0) +
    /// v·(t2 − t0)` that two triangles of a polygon or box face make: sampled
    /// as the unit square, which keeps a low-discrepancy point set's strata.
    Triangles {
        triangles: Vec<[Vec3; 3]>,
        quad: Vec<bool>,
        fronts: Vec<Vec3>,
        /// Mesh triangle index of each (for per-triangle textures).
        index: Vec<u32>,
        cdf: Vec<f64>,
    },
    /// A sphere under a similarity transform: from outside, directions uniform in
    /// the cone it subtends (pbrt's way, far less noisy than points by area);
    /// from inside, points by area.
    Ball { center: Vec3, radius: f64 },
    /// A sphere or disc: points uniform by object area, carried to world space.
    Curved {
        world_from_object: Transform,
        /// |det| of the linear part.
        det: f64,
        /// Object-space area.
        object_area: f64,
    },
}

/// An emissive surface: a leaf of the world with `emission` in its texture.
#[derive(Clone, Debug)]
pub struct Emitter {
    /// The leaf.
    pub leaf: u32,
    shape: EmitterShape,
    /// World-space area (m²), exact for flat faces, estimated for curved shapes
    /// under shearing transforms.
    pub area: f64,
    /// Emitted radiance at a typical point (for the power estimate).
    typical: Rgb,
    /// The radiance everywhere, when the texture is one solid layer.
    constant: Option<Rgb>,
}

/// The environment: radiance from every direction at infinity.
#[derive(Clone, Debug)]
pub struct Environment {
    /// Uniform white instead of the scene's sky (the furnace).
    pub furnace: bool,
    /// The sky's sampling table; `None` for a constant background (sampled
    /// uniformly, which is exact for it).
    pub map: Option<std::sync::Arc<EnvMap>>,
}

impl Environment {
    /// A direction towards the environment and its density per steradian.
    pub fn sample_direction(&self, u: [f64; 2]) -> Option<(Vec3, f64)> {
        match &self.map {
            Some(m) => m.sample(u),
            None => Some((uniform_sphere(u), UNIFORM_SPHERE_PDF)),
        }
    }

    /// The density per steradian of [`Environment::sample_direction`] for `wi`.
    pub fn pdf(&self, wi: Vec3) -> f64 {
        self.map.as_ref().map_or(UNIFORM_SPHERE_PDF, |m| m.pdf(wi))
    }
}

/// The side of a leaf's surface that emits, as a sign on [`World::normal`]:
/// +1 outwards (closed shapes, discs along their normal), −1 for polygons and
/// open meshes (their front is opposite the right-handed normal).
pub fn emission_sign(world: &World, leaf: u32) -> f64 {
    let l = &world.leaves[leaf as usize];
    match &l.geometry {
        Geometry::Polygon(_) => -1.0,
        Geometry::Mesh(m) if m.inside_vector.is_none() => -1.0,
        _ => 1.0,
    }
}

impl Emitter {
    fn build(world: &World, leaf: u32) -> Option<Emitter> {
        let l = &world.leaves[leaf as usize];
        if !l.clip.is_empty() {
            return None;
        }
        let tf = l.still_transform()?;
        let sign = emission_sign(world, leaf) * if l.inverse { -1.0 } else { 1.0 };
        let (shape, area) = if let Some(tris) = l.geometry.flat_triangles() {
            let mut triangles = Vec::with_capacity(tris.len());
            let mut fronts = Vec::with_capacity(tris.len());
            let mut index = Vec::with_capacity(tris.len());
            let mut cdf = Vec::with_capacity(tris.len());
            let mut quad = Vec::with_capacity(tris.len());
            let mut total = 0.0;
            let mesh = matches!(l.geometry, Geometry::Mesh(_));
            let mut skip_next = false;
            for (i, t) in tris.iter().enumerate() {
                if std::mem::take(&mut skip_next) {
                    continue;
                }
                let mut w = t.map(|v| tf.point(v));
                let mut a = triangle_area(&w);
                if a <= 0.0 {
                    continue;
                }
                // (a, b, c) and (a, c, d) with d = a + c − b: the parallelogram at b.
                let pair = tris.get(i + 1).filter(|n| {
                    let scale = t.iter().fold(1.0f64, |m, v| m.max(v.abs().max_component()));
                    !mesh
                        && n[0] == t[0]
                        && n[1] == t[2]
                        && (t[0] + t[2] - t[1] - n[2]).abs().max_component() <= 1e-12 * scale
                });
                let is_quad = pair.is_some();
                if is_quad {
                    skip_next = true;
                    w = [w[1], w[0], w[2]];
                    a *= 2.0;
                }
                quad.push(is_quad);
                let n_obj = (t[1] - t[0]).cross(t[2] - t[0]);
                fronts.push((tf.normal(n_obj) * sign).normalize());
                triangles.push(w);
                index.push(if matches!(l.geometry, Geometry::Mesh(_)) {
                    i as u32
                } else {
                    0
                });
                total += a;
                cdf.push(total);
            }
            if total <= 0.0 {
                return None;
            }
            (
                EmitterShape::Triangles {
                    triangles,
                    quad,
                    fronts,
                    index,
                    cdf,
                },
                total,
            )
        } else if let (Geometry::Sphere { center, radius }, Some(scale), false) =
            (&l.geometry, similarity_scale(&tf), l.inverse)
        {
            let r = radius * scale;
            (
                EmitterShape::Ball {
                    center: tf.point(*center),
                    radius: r,
                },
                4.0 * PI * r * r,
            )
        } else {
            l.geometry.sample_curved([0.5, 0.5])?;
            let object_area = l.geometry.area()?;
            let lin = |v: Vec3| tf.vector(v);
            let det = lin(Vec3::X).dot(lin(Vec3::Y).cross(lin(Vec3::Z))).abs();
            // World area by averaging the area scale over a few points.
            let mut scale = 0.0;
            let k = 64;
            for i in 0..k {
                let u = [
                    (i as f64 + 0.5) / k as f64,
                    ((i * 37) % k) as f64 / k as f64 + 0.5 / k as f64,
                ];
                let (_, n) = l.geometry.sample_curved(u)?;
                scale += det * tf.normal(n).length();
            }
            (
                EmitterShape::Curved {
                    world_from_object: tf,
                    det,
                    object_area,
                },
                object_area * scale / k as f64,
            )
        };
        let mut e = Emitter {
            leaf,
            shape,
            area,
            typical: Rgb::BLACK,
            constant: None,
        };
        // The mean radiance over 16 stratified points (a textured emitter's centre
        // may be black).
        let mut sum = Rgb::BLACK;
        for k in 0..16 {
            let u = [
                (f64::from(k % 4) + 0.5) / 4.0,
                (f64::from(k / 4) + 0.5) / 4.0,
            ];
            let (p, _, idx, _) = e.sample_point(world, u)?;
            sum += crate::material::emission_at(world, &e.hit_at(idx), p);
        }
        e.typical = sum / 16.0;
        let m = &world.materials[l.material as usize];
        let solid = |t: &luz_scene::Texture| {
            t.pattern.is_none() && matches!(t.pigment, luz_scene::Pigment::Solid(_))
        };
        if l.triangle_materials.is_empty() && m.texture.layers.is_empty() && solid(&m.texture) {
            e.constant = Some(e.typical);
        }
        Some(e)
    }

    fn hit_at(&self, index: u32) -> Hit {
        Hit {
            t: 0.0,
            leaf: self.leaf,
            shape_hit: ShapeHit {
                t: 0.0,
                index,
                uv: (0.0, 0.0),
            },
            time: 0.0,
        }
    }

    /// A point by area: (point, front normal, triangle index, density per m²).
    fn sample_point(&self, world: &World, u: [f64; 2]) -> Option<(Vec3, Vec3, u32, f64)> {
        match &self.shape {
            EmitterShape::Triangles {
                triangles,
                quad,
                fronts,
                index,
                cdf,
            } => {
                let total = *cdf.last()?;
                let (i, u0) = if cdf.len() == 1 {
                    (0, u[0])
                } else {
                    let x = u[0] * total;
                    let i = cdf.partition_point(|&c| c <= x).min(cdf.len() - 1);
                    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
                    (i, ((x - lo) / (cdf[i] - lo)).clamp(0.0, 1.0 - f64::EPSILON))
                };
                let t = &triangles[i];
                let p = if quad[i] {
                    t[0] + (t[1] - t[0]) * u0 + (t[2] - t[0]) * u[1]
                } else {
                    let (b1, b2) = uniform_triangle([u0, u[1]]);
                    t[0] * (1.0 - b1 - b2) + t[1] * b1 + t[2] * b2
                };
                Some((p, fronts[i], index[i], 1.0 / total))
            }
            EmitterShape::Ball { center, radius } => {
                let n = uniform_sphere(u);
                Some((
                    *center + n * *radius,
                    n,
                    0,
                    1.0 / (4.0 * PI * radius * radius),
                ))
            }
            EmitterShape::Curved {
                world_from_object,
                det,
                object_area,
            } => {
                let leaf = &world.leaves[self.leaf as usize];
                let (x, n) = leaf.geometry.sample_curved(u)?;
                let nw = world_from_object.normal(n);
                let jac = det * nw.length();
                let sign = if leaf.inverse { -1.0 } else { 1.0 };
                Some((
                    world_from_object.point(x),
                    nw.normalize() * sign,
                    0,
                    1.0 / (object_area * jac),
                ))
            }
        }
    }

    /// For a ball seen from outside: a direction uniform in the cone it subtends
    /// from `p`, the point it meets on the near side, and the density per steradian.
    fn sample_cone(&self, p: Vec3, u: [f64; 2]) -> Option<(Vec3, Vec3, f64)> {
        let EmitterShape::Ball { center, radius } = self.shape else {
            return None;
        };
        let to = center - p;
        let d2 = to.length_squared();
        let r2 = radius * radius;
        if d2 <= r2 * (1.0 + 1e-9) {
            return None;
        }
        let d = d2.sqrt();
        let sin2_max = r2 / d2;
        let cos_max = (1.0 - sin2_max).max(0.0).sqrt();
        let mut one_minus_cos_max = 1.0 - cos_max;
        let (cos_t, sin2_t) = if sin2_max < 0.000_685_23 {
            // Far away: 1 − cos θ by its series, for precision.
            one_minus_cos_max = sin2_max / 2.0;
            let s2 = sin2_max * u[0];
            ((1.0 - s2).sqrt(), s2)
        } else {
            let c = (1.0 - u[0]) + u[0] * cos_max;
            (c, (1.0 - c * c).max(0.0))
        };
        // Where the direction meets the sphere, as the angle at the centre.
        let ds = d * cos_t - (r2 - d2 * sin2_t).max(0.0).sqrt();
        let cos_a = ((d2 + r2 - ds * ds) / (2.0 * d * radius)).clamp(-1.0, 1.0);
        let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
        let phi = 2.0 * PI * u[1];
        let f = Frame::new(to / d);
        let n = -(f.s * (sin_a * phi.cos()) + f.t * (sin_a * phi.sin()) + f.n * cos_a);
        let y = center + n * radius;
        let wi = (y - p).normalize();
        Some((wi, y, 1.0 / (2.0 * PI * one_minus_cos_max)))
    }

    /// The density per steradian of [`Emitter::sample_cone`] from `p`, when it applies.
    fn cone_pdf(&self, p: Vec3) -> Option<f64> {
        let EmitterShape::Ball { center, radius } = self.shape else {
            return None;
        };
        let d2 = (center - p).length_squared();
        let r2 = radius * radius;
        if d2 <= r2 * (1.0 + 1e-9) {
            return None;
        }
        let sin2_max = r2 / d2;
        let one_minus_cos_max = if sin2_max < 0.000_685_23 {
            sin2_max / 2.0
        } else {
            1.0 - (1.0 - sin2_max).max(0.0).sqrt()
        };
        Some(1.0 / (2.0 * PI * one_minus_cos_max))
    }

    /// Density per m² of a point `p` of this emitter found by a ray.
    fn pdf_area(&self, world: &World, p: Vec3) -> f64 {
        match &self.shape {
            EmitterShape::Triangles { cdf, .. } => 1.0 / cdf.last().copied().unwrap_or(1.0),
            EmitterShape::Ball { radius, .. } => 1.0 / (4.0 * PI * radius * radius),
            EmitterShape::Curved {
                world_from_object,
                det,
                object_area,
            } => {
                let leaf = &world.leaves[self.leaf as usize];
                let x = world_from_object.inverse_point(p);
                let n = match &leaf.geometry {
                    Geometry::Sphere { center, .. } => (x - *center).normalize(),
                    Geometry::Disc { normal, .. } => *normal,
                    g => match g.sampled_normal(x) {
                        Some(n) => n,
                        None => return 0.0,
                    },
                };
                1.0 / (object_area * det * world_from_object.normal(n).length())
            }
        }
    }
}

impl Light {
    /// Radiance arriving at `p` from this light along a sampled direction.
    pub fn sample_li(
        &self,
        world: &World,
        scene: &Scene,
        p: Vec3,
        u: [f64; 2],
    ) -> Option<LightSample> {
        match self {
            Light::Pov(l) => {
                let mut at = l.position;
                if let Some(a) = l.area.filter(|a| a.size1 * a.size2 > 1) {
                    let (mut ax1, mut ax2) = (a.axis1, a.axis2);
                    if a.orient {
                        let to = (l.position - p).normalize();
                        (ax1, ax2) = pov::orient_axes(&a, to);
                    }
                    let (x, y) = if a.circular {
                        let (x, y) = concentric_disc(u);
                        (0.5 * x, 0.5 * y)
                    } else {
                        (u[0] - 0.5, u[1] - 0.5)
                    };
                    at += ax1 * x + ax2 * y;
                }
                // Parallel lights: the distance to the light's plane, as the classic
                // tracer takes it, for the shadow ray and for `fade_distance`.
                let (wi, distance) = pov::light_ray(l, at, p)?;
                let k = pov::attenuate(l, wi, distance);
                (k > 0.0).then(|| LightSample {
                    wi,
                    li: Rgb::from(l.color) * (PI * k),
                    pdf: 1.0,
                    distance,
                    delta: true,
                })
            }
            Light::Emitter(e) => {
                if let Some((wi, y, pdf)) = e.sample_cone(p, u) {
                    let li = match e.constant {
                        Some(c) => c,
                        None => crate::material::emission_at(world, &e.hit_at(0), y),
                    };
                    return Some(LightSample {
                        wi,
                        li,
                        pdf,
                        distance: (y - p).length(),
                        delta: false,
                    });
                }
                let (y, front, idx, pdf_a) = e.sample_point(world, u)?;
                let d = y - p;
                let dist2 = d.length_squared();
                if dist2 <= 0.0 {
                    return None;
                }
                let distance = dist2.sqrt();
                let wi = d / distance;
                let cos_l = -wi.dot(front);
                if cos_l <= 0.0 {
                    return None;
                }
                let li = match e.constant {
                    Some(c) => c,
                    None => crate::material::emission_at(world, &e.hit_at(idx), y),
                };
                Some(LightSample {
                    wi,
                    li,
                    pdf: pdf_a * dist2 / cos_l,
                    distance,
                    delta: false,
                })
            }
            Light::Environment(env) => {
                let (wi, pdf) = env.sample_direction(u)?;
                Some(LightSample {
                    wi,
                    li: env.le(scene, wi),
                    pdf,
                    distance: f64::INFINITY,
                    delta: false,
                })
            }
        }
    }

    /// Density per steradian with which [`Light::sample_li`] from `p` picks the
    /// point `y` (with front normal `n`) or, for the environment, the direction `wi`.
    pub fn pdf_li(&self, world: &World, p: Vec3, y: Vec3, n: Vec3, wi: Vec3) -> f64 {
        match self {
            Light::Pov(_) => 0.0,
            Light::Emitter(e) => {
                if let Some(pdf) = e.cone_pdf(p) {
                    return pdf;
                }
                let d = y - p;
                let cos_l = -wi.dot(n);
                if cos_l <= 0.0 {
                    return 0.0;
                }
                e.pdf_area(world, y) * d.length_squared() / cos_l
            }
            Light::Environment(env) => env.pdf(wi),
        }
    }

    /// A ray of emission, from `u` (position) and `v` (direction), for photon tracing.
    pub fn sample_le(
        &self,
        world: &World,
        scene: &Scene,
        bounds: (Vec3, f64),
        u: [f64; 2],
        v: [f64; 2],
    ) -> Option<EmissionSample> {
        match self {
            Light::Pov(l) => {
                let (center, radius) = bounds;
                if let LightKind::Parallel { point_at } = l.kind {
                    // From a disc covering the scene, facing along the light.
                    let dir = (point_at - l.position).normalize();
                    let f = Frame::new(dir);
                    let (x, y) = concentric_disc(u);
                    let origin = center + f.s * (x * radius) + f.t * (y * radius) - dir * radius;
                    return Some(EmissionSample {
                        ray: Ray::new(origin, dir),
                        le: Rgb::from(l.color) * PI,
                        pdf_position: 1.0 / (PI * radius * radius),
                        pdf_direction: 1.0,
                        cos: 1.0,
                    });
                }
                let mut origin = l.position;
                let mut pdf_position = 1.0;
                if let Some(a) = l.area.filter(|a| a.size1 * a.size2 > 1) {
                    origin += a.axis1 * (u[0] - 0.5) + a.axis2 * (u[1] - 0.5);
                    pdf_position = 1.0 / a.axis1.cross(a.axis2).length().max(1e-300);
                }
                let (dir, pdf_direction) = match l.kind {
                    LightKind::Spot {
                        point_at, falloff, ..
                    } => {
                        // Uniform within the cone of `falloff`.
                        let axis = (point_at - l.position).normalize();
                        let cos_max = falloff.to_radians().cos();
                        let z = 1.0 - v[0] * (1.0 - cos_max);
                        let r = (1.0 - z * z).max(0.0).sqrt();
                        let phi = 2.0 * PI * v[1];
                        let f = Frame::new(axis);
                        (
                            f.to_world(Vec3::new(r * phi.cos(), r * phi.sin(), z)),
                            1.0 / (2.0 * PI * (1.0 - cos_max)).max(1e-300),
                        )
                    }
                    _ => (uniform_sphere(v), UNIFORM_SPHERE_PDF),
                };
                // The spotlight's cone; the fading with distance, and the
                // distance's square that POV-Ray's lights make up for, come
                // where the photon first lands (see [`crate::photons`]).
                let k = pov::attenuate(l, -dir, 0.0) / pov::fade(l, 0.0);
                Some(EmissionSample {
                    ray: Ray::new(origin, dir),
                    le: Rgb::from(l.color) * (PI * k),
                    pdf_position,
                    pdf_direction,
                    cos: 1.0,
                })
            }
            Light::Emitter(e) => {
                let (y, front, idx, pdf_a) = e.sample_point(world, u)?;
                let local = cosine_hemisphere(v);
                let dir = Frame::new(front).to_world(local);
                Some(EmissionSample {
                    ray: Ray::new(y, dir),
                    le: crate::material::emission_at(world, &e.hit_at(idx), y),
                    pdf_position: pdf_a,
                    pdf_direction: crate::warp::cosine_hemisphere_pdf(local),
                    cos: local.z,
                })
            }
            Light::Environment(env) => {
                let (center, radius) = bounds;
                let (towards, pdf_direction) = env.sample_direction(v)?;
                let dir = -towards;
                let f = Frame::new(dir);
                let (x, y) = concentric_disc(u);
                let origin = center + f.s * (x * radius) + f.t * (y * radius) - dir * radius;
                Some(EmissionSample {
                    ray: Ray::new(origin, dir),
                    le: env.le(scene, -dir),
                    pdf_position: 1.0 / (PI * radius * radius),
                    pdf_direction,
                    cos: 1.0,
                })
            }
        }
    }

    /// Emitted power (W) into a scene of bounding radius `radius`: exact for
    /// emitters of constant radiance (π·A·L); for POV-Ray's lights, which have no
    /// falloff, the power that reaches a sphere of the scene's size.
    pub fn power(&self, scene: &Scene, radius: f64) -> Rgb {
        let sphere = 4.0 * PI * radius * radius;
        match self {
            Light::Pov(l) => {
                let c = Rgb::from(l.color) * PI;
                match l.kind {
                    LightKind::Parallel { .. } => c * (PI * radius * radius),
                    LightKind::Spot { falloff, .. } => {
                        c * (sphere * 0.5 * (1.0 - falloff.to_radians().cos()))
                    }
                    LightKind::Point => c * sphere,
                }
            }
            Light::Emitter(e) => e.typical * (PI * e.area),
            Light::Environment(Environment { map: Some(m), .. }) => m.mean * (PI * sphere),
            Light::Environment(env) => {
                let mut sum = Rgb::BLACK;
                let n = 64;
                for i in 0..n {
                    let d = uniform_sphere([
                        (i as f64 + 0.5) / n as f64,
                        ((i * 23) % n) as f64 / n as f64,
                    ]);
                    sum += env.le(scene, d);
                }
                sum / n as f64 * (PI * sphere)
            }
        }
    }
}

impl Environment {
    /// Radiance (W·m⁻²·sr⁻¹) arriving from direction `d` (unit, world space).
    pub fn le(&self, scene: &Scene, d: Vec3) -> Rgb {
        if self.furnace {
            Rgb::WHITE
        } else {
            Rgb::from(sky_color(scene, d))
        }
    }
}

/// Every light of a scene, with power-proportional selection.
#[derive(Clone, Debug)]
pub struct Lights {
    /// The lights.
    pub lights: Vec<Light>,
    /// Probability of picking each.
    pmf: Vec<f64>,
    cdf: Vec<f64>,
    /// Light index of each leaf that is a sampled emitter (`u32::MAX`: none).
    leaf_light: Vec<u32>,
    /// Index of the environment light.
    pub environment: Option<u32>,
    /// The scene's bounding sphere (centre, radius) over its bounded objects.
    pub bounds: (Vec3, f64),
}

impl Lights {
    /// The lights of `scene`. With `furnace`, only a uniform white environment.
    pub fn build(world: &World, scene: &Scene, furnace: bool) -> Lights {
        let mut b = luz_math::Bounds3::EMPTY;
        for bb in &world.bounds {
            b = b.union(bb);
        }
        let bounds = if b.is_empty() || !b.is_finite() {
            (Vec3::ZERO, 1.0)
        } else {
            let c = (b.min + b.max) * 0.5;
            (c, ((b.max - b.min).length() * 0.5).max(1e-6))
        };
        let mut lights = Vec::new();
        let mut leaf_light = vec![u32::MAX; world.leaves.len()];
        if !furnace {
            for l in &scene.lights {
                if l.color.max_component() > 0.0 {
                    lights.push(Light::Pov(l.clone()));
                }
            }
            // Emissive leaves, each sampled on its own surface; those inside CSG are
            // left to BSDF sampling (their sampled points could be cut away).
            for top in world.bounded.iter().chain(&world.unbounded) {
                if let Node::Leaf(i) = top.node {
                    let m = &world.materials[world.leaves[i as usize].material as usize];
                    if crate::material::texture_emits(&m.texture) {
                        if let Some(e) = Emitter::build(world, i) {
                            leaf_light[i as usize] = lights.len() as u32;
                            lights.push(Light::Emitter(e));
                        }
                    }
                }
            }
        }
        let map = if furnace {
            None
        } else {
            EnvMap::build(scene, &|d| Rgb::from(sky_color(scene, d))).map(std::sync::Arc::new)
        };
        let env = Environment { furnace, map };
        let environment = if furnace || sky_has_light(scene) {
            lights.push(Light::Environment(env));
            Some(lights.len() as u32 - 1)
        } else {
            None
        };
        let powers: Vec<f64> = lights
            .iter()
            .map(|l| l.power(scene, bounds.1).average().max(0.0))
            .collect();
        let total: f64 = powers.iter().sum();
        let pmf: Vec<f64> = if total > 0.0 {
            powers.iter().map(|p| p / total).collect()
        } else {
            vec![1.0 / lights.len().max(1) as f64; lights.len()]
        };
        let mut acc = 0.0;
        let cdf = pmf
            .iter()
            .map(|p| {
                acc += p;
                acc
            })
            .collect();
        Lights {
            lights,
            pmf,
            cdf,
            leaf_light,
            environment,
            bounds,
        }
    }

    /// Pick a light for `u` in [0,1): (index, probability).
    pub fn pick(&self, u: f64) -> Option<(usize, f64)> {
        if self.lights.is_empty() {
            return None;
        }
        let x = u * self.cdf.last().copied().unwrap_or(1.0);
        let i = self
            .cdf
            .partition_point(|&c| c <= x)
            .min(self.lights.len() - 1);
        Some((i, self.pmf[i]))
    }

    /// Probability that [`Lights::pick`] picks light `i`.
    pub fn pick_pdf(&self, i: usize) -> f64 {
        self.pmf.get(i).copied().unwrap_or(0.0)
    }

    /// The light index of a leaf sampled as an emitter.
    pub fn light_of_leaf(&self, leaf: u32) -> Option<usize> {
        match self.leaf_light.get(leaf as usize) {
            Some(&i) if i != u32::MAX => Some(i as usize),
            _ => None,
        }
    }
}

/// The scale factor of a transform that only rotates, translates and scales
/// evenly (a similarity); `None` otherwise.
fn similarity_scale(tf: &Transform) -> Option<f64> {
    let (a, b, c) = (tf.vector(Vec3::X), tf.vector(Vec3::Y), tf.vector(Vec3::Z));
    let s = a.length();
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * s.max(1e-300);
    (close(b.length(), s)
        && close(c.length(), s)
        && a.dot(b).abs() <= 1e-9 * s * s
        && a.dot(c).abs() <= 1e-9 * s * s
        && b.dot(c).abs() <= 1e-9 * s * s)
        .then_some(s)
}

/// True when the background or sky sphere sends any light.
fn sky_has_light(scene: &Scene) -> bool {
    let bg = &scene.background;
    scene.sky.is_some() || (bg.rgb * (1.0 - bg.transmit)).max_component() > 0.0
}

mod envmap;
pub use envmap::EnvMap;

#[cfg(test)]
mod tests;
