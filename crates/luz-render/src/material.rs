//! POV-Ray's textures read as physical materials: evaluating a hit's
//! pigment, normal and finish yields a [`Closure`] (emitted radiance and a
//! [`Bsdf`]) that the physically based methods consume. The mapping, also in
//! the user guide:
//!
//! | POV-Ray | physical |
//! |---|---|
//! | `pigment × diffuse × (1 − filter − transmit)` | Lambertian albedo |
//! | `specular` with `roughness r` (or `phong` with `phong_size p`) | GGX glossy reflection of colour `specular` (tinted by `metallic`), α = √(2/(e+2)), e = 1/r (or 4p) |
//! | `reflection { min max fresnel falloff metallic }` | perfect mirror with POV-Ray's angular variation (Fresnel of the interior's `ior`), tinted by the pigment as `metallic` says |
//! | `filter`/`transmit` with `interior { ior η }`, η ≠ 1 | smooth dielectric, transmittance `rgb·filter + transmit`, Fresnel and total internal reflection (replaces `reflection`); with a highlight (`specular`/`phong`) a rough GGX dielectric of the highlight's α instead of the glossy lobe |
//! | `filter`/`transmit` with index 1 | pass-through with that transmittance |
//! | `emission × pigment × (1 − filter − transmit)` | emitted radiance (W·m⁻²·sr⁻¹) |
//! | `ambient`, `brilliance`, `crand` | not used (ambient is the classic method's stand-in for indirect light) |
//!
//! Layered textures are read top first, each layer weighted by what the layers
//! above let through, as the classic tracer composites them. POV-Ray adds its
//! highlight on top of everything; here the glossy lobe gets what the diffuse,
//! mirror and transmitted parts leave of all the light (a `reflection 0.9`
//! mirror with `specular 0.8` keeps its 0.9). When the rest still reflects more
//! than all the light, every lobe is scaled down together.

use luz_math::Vec3;
use luz_scene::Texture;

use crate::bsdf::{alpha_from_exponent, Bsdf, Lobe};
use crate::color::Rgb;
use crate::texture::{eval_pigment, eval_pigment_at, perturb_normal, SurfaceHit};
use crate::world::{Hit, World};

/// What a hit's material does: emits and scatters.
#[derive(Clone, Copy, Debug)]
pub struct Closure {
    /// Emitted radiance (W·m⁻²·sr⁻¹) towards the outgoing direction.
    pub emission: Rgb,
    /// Scattering.
    pub bsdf: Bsdf,
}

impl Closure {
    /// A closure that neither emits nor scatters, to be filled by [`closure_into`].
    pub fn black() -> Closure {
        Closure {
            emission: Rgb::BLACK,
            bsdf: Bsdf::new(Vec3::Z, Vec3::Z),
        }
    }
}

/// The layers of a texture, top first.
fn layers_top_first(t: &Texture) -> impl Iterator<Item = &Texture> {
    std::iter::once(t).chain(t.layers.iter()).rev()
}

/// The closure at `hit` (world point `p`, outward unit normal `n_out` as
/// [`World::normal`] gives it) for light leaving towards `wo` (unit, pointing
/// away from the surface). `emits` says whether this side of the surface emits
/// (emission leaves emissive surfaces on one side only, see [`crate::lights`]).
pub fn closure(world: &World, hit: &Hit, p: Vec3, n_out: Vec3, wo: Vec3, emits: bool) -> Closure {
    let mut c = Closure::black();
    let n_geo = world.face_normal(hit).unwrap_or(n_out);
    closure_into(&mut c, world, hit, p, n_geo, n_out, wo, emits);
    c
}

/// [`closure`] written into `out` (the integrators keep one per path and
/// overwrite it at each vertex, instead of moving a closure about). `n_geo` is
/// the surface's geometric normal ([`World::face_normal`] for smooth
/// triangles), `n_out` the one [`World::normal`] gives (interpolated there).
#[allow(clippy::too_many_arguments)]
pub fn closure_into(
    out: &mut Closure,
    world: &World,
    hit: &Hit,
    p: Vec3,
    n_geo: Vec3,
    n_out: Vec3,
    wo: Vec3,
    emits: bool,
) {
    let from_inside = n_geo.dot(wo) < 0.0;
    let ng = if from_inside { -n_geo } else { n_geo };
    // The interpolated normal on the side of wo, unless it faces away from wo.
    let n_smooth = if from_inside { -n_out } else { n_out };
    let n_smooth = if n_smooth.dot(wo) > 0.0 { n_smooth } else { ng };
    let material = world.material(hit);
    let surface = SurfaceHit::new(p, n_out, -wo).with_uv(world.uv_for(material, hit, p));
    let surface = Some(&surface);
    let (texture, tp) = material.texture_at_hit(p, hit.time, from_inside, surface);
    let mut emission = Rgb::BLACK;
    let mut through = Rgb::WHITE;
    // The share of light going through, whatever its colour.
    let mut glass = 1.0;
    let mut diffuse = Rgb::BLACK;
    let mut glossy: Option<Lobe> = None;
    let mut mirror: Option<Lobe> = None;
    let mut ns = n_smooth;
    for (i, layer) in layers_top_first(texture).enumerate() {
        if through.max_channel() <= 0.0 {
            break;
        }
        let c = eval_pigment_at(&layer.pigment, tp, surface);
        let rgb = Rgb::from(c.rgb);
        let f = &layer.finish;
        let opaque = (1.0 - c.filter - c.transmit).max(0.0);
        diffuse += through * rgb * (f.diffuse.max(0.0) * opaque);
        emission += through * rgb * Rgb::from(f.emission) * opaque;
        if i == 0 {
            if let Some(nm) = layer.normal.as_deref() {
                let space = material.texture_space(from_inside).at(hit.time);
                let p = perturb_normal(nm, tp, n_smooth, &space, surface);
                if p.dot(wo) > 0.0 {
                    ns = p;
                }
            }
            let tint = Rgb::WHITE * (1.0 - f.metallic) + rgb * f.metallic;
            let (amount, exponent) = if f.specular > 0.0 {
                (f.specular, 1.0 / f.roughness.max(1e-6))
            } else {
                (f.phong, 4.0 * f.phong_size)
            };
            if amount > 0.0 {
                glossy = Some(Lobe::Glossy {
                    color: through * tint * amount.min(1.0),
                    alpha: alpha_from_exponent(exponent),
                });
            }
            let r = &f.reflection;
            if !r.is_zero() {
                let ior = material.interior.ior;
                let eta = if from_inside { 1.0 / ior } else { ior };
                let tint = through * (Rgb::WHITE * (1.0 - r.metallic) + rgb * r.metallic);
                mirror = Some(Lobe::Mirror {
                    min: Rgb::from(r.min) * tint,
                    max: Rgb::from(r.max) * tint,
                    falloff: r.falloff,
                    fresnel_eta: if r.fresnel && ior != 1.0 { eta } else { 0.0 },
                });
            }
        }
        through *= rgb * c.filter + Rgb::splat(c.transmit);
        glass *= (c.filter + c.transmit).clamp(0.0, 1.0);
    }
    let bsdf = &mut out.bsdf;
    bsdf.reset(ns, ng);
    bsdf.add(Lobe::Diffuse { albedo: diffuse });
    let ior = material.interior.ior;
    let transmits = through.max_channel() > 0.0;
    if transmits && ior != 1.0 {
        // The glass's own Fresnel reflection replaces `reflection`; a highlight
        // (`specular`, `phong`) makes it a rough dielectric of that roughness.
        let eta = if from_inside { 1.0 / ior } else { ior };
        let reflect = Rgb::splat(glass);
        bsdf.add(match glossy {
            Some(Lobe::Glossy { alpha, .. }) => Lobe::RoughDielectric {
                eta,
                alpha,
                reflect,
                tint: through,
            },
            _ => Lobe::Dielectric {
                eta,
                reflect,
                tint: through,
            },
        });
    } else {
        if let Some(Lobe::Glossy { color, alpha }) = glossy {
            // POV-Ray adds its highlight on top of everything else; here it gets
            // what the other lobes leave of all the light, so that a mirror keeps
            // its `reflection` and a matte surface its `diffuse`.
            let others = diffuse
                + mirror.map_or(Rgb::BLACK, |m| m.albedo())
                + if transmits { through } else { Rgb::BLACK };
            let room = (1.0 - others.max_channel()).max(0.0);
            let color = if color.max_channel() > room {
                color * (room / color.max_channel())
            } else {
                color
            };
            bsdf.add(Lobe::Glossy { color, alpha });
        }
        if let Some(m) = mirror {
            bsdf.add(m);
        }
        if transmits {
            bsdf.add(Lobe::Passthrough { tint: through });
        }
    }
    // Reflect at most all the light.
    let total = bsdf.albedo().max_channel();
    if total > 1.0 {
        bsdf.scale(1.0 / total);
    }
    bsdf.finish();
    out.emission = if emits { emission } else { Rgb::BLACK };
}

/// Emitted radiance (W·m⁻²·sr⁻¹) of the material at `hit` (world point `p`),
/// before the one-sidedness test: `emission × pigment` summed over the layers.
pub fn emission_at(world: &World, hit: &Hit, p: Vec3) -> Rgb {
    let material = world.material(hit);
    let (texture, tp) = material.texture_at(p, hit.time, false);
    let mut emission = Rgb::BLACK;
    let mut through = Rgb::WHITE;
    for layer in layers_top_first(texture) {
        let c = eval_pigment(&layer.pigment, tp);
        let rgb = Rgb::from(c.rgb);
        let opaque = (1.0 - c.filter - c.transmit).max(0.0);
        emission += through * rgb * Rgb::from(layer.finish.emission) * opaque;
        through *= rgb * c.filter + Rgb::splat(c.transmit);
    }
    emission
}

/// True when some layer of the texture has `emission`.
pub fn texture_emits(t: &Texture) -> bool {
    layers_top_first(t).any(|l| l.finish.emission.max_component() > 0.0)
}

/// Closures that do not depend on the point: for each leaf whose texture is one
/// solid layer without a normal perturbation (the common case), the closure seen
/// from outside and from inside, computed once; `None` for the others. The
/// integrator copies the lobes and sets the frame at each hit instead of
/// evaluating the texture again.
pub fn constant_closures(world: &World) -> Vec<Option<[Closure; 2]>> {
    use luz_scene::Pigment;
    (0..world.leaves.len() as u32)
        .map(|i| {
            let leaf = &world.leaves[i as usize];
            let m = &world.materials[leaf.material as usize];
            let t = &m.texture;
            let constant = leaf.triangle_materials.is_empty()
                && m.interior_texture.is_none()
                && t.layers.is_empty()
                && t.normal
                    .as_deref()
                    .is_none_or(|n| n.kind == luz_scene::NormalKind::None)
                && t.pattern.is_none()
                && matches!(t.pigment, Pigment::Solid(_));
            constant.then(|| {
                let hit = Hit {
                    t: 0.0,
                    leaf: i,
                    shape_hit: crate::shapes::ShapeHit::default(),
                    time: 0.0,
                };
                [Vec3::Z, -Vec3::Z].map(|wo| {
                    let mut c = Closure::black();
                    closure_into(&mut c, world, &hit, Vec3::ZERO, Vec3::Z, Vec3::Z, wo, true);
                    c
                })
            })
        })
        .collect()
}
