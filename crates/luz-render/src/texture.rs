//! Pigment evaluation: POV-Ray's pattern pipeline (turbulence warp, pattern value,
//! frequency, phase, wave form, then a colour map, pigment map or list entry),
//! with POV-Ray 3.7's definitions of checker, hexagon, brick, gradient and the
//! noise and distance patterns (bozo/spotted/bumps, dents, granite, marble, wood,
//! agate, wrinkles, leopard, onion, radial, spherical, cylindrical, planar, boxed;
//! noise in [`crate::noise`]), and the patterns that read more than the point:
//! `slope` and `aoi` (the hit's unperturbed normal and the ray, passed as a
//! [`SurfaceHit`] where a surface is known; 0 elsewhere) and `object` (an inside
//! test of the object, prepared as a one-object [`crate::world::World`]).

use luz_math::{Transform, Vec3};

use crate::noise::{cycloidal, dnoise, dturbulence, noise, turbulence, wave_sources_n, Turb};
use luz_scene::{
    Blend, Color, Normal, NormalKind, NormalMap, Pattern, PatternPigment, Pigment, Warp, WaveForm,
};

/// What the patterns that read the surface (`slope`, `aoi`) need of a hit
/// beyond its texture-space point: all in world space, as POV-Ray takes them.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// The hit point.
    pub point: Vec3,
    /// The unit normal before any `normal { }` perturbation, turned to face
    /// where the ray came from.
    pub normal: Vec3,
    /// The ray's direction.
    pub direction: Vec3,
    /// The surface's `(u, v)` there, for uv-mapped patterns (`None` where the
    /// material has none: they then take the texture-space point).
    pub uv: Option<(f64, f64)>,
}

impl SurfaceHit {
    /// The hit at `point` of a ray along `direction` on a surface of unit
    /// normal `normal` (either side: it is turned to face the ray).
    pub fn new(point: Vec3, normal: Vec3, direction: Vec3) -> SurfaceHit {
        let normal = if normal.dot(direction) > 0.0 {
            -normal
        } else {
            normal
        };
        SurfaceHit {
            point,
            normal,
            direction,
            uv: None,
        }
    }

    /// The same hit with the surface's `(u, v)`.
    pub fn with_uv(self, uv: Option<(f64, f64)>) -> SurfaceHit {
        SurfaceHit { uv, ..self }
    }
}

/// The pigment's colour at `p` (texture space), where no surface is known
/// (`slope` and `aoi` give 0).
pub fn eval_pigment(pigment: &Pigment, p: Vec3) -> Color {
    eval_pigment_at(pigment, p, None)
}

/// The pigment's colour at `p` (texture space) of the surface hit `hit`.
pub fn eval_pigment_at(pigment: &Pigment, p: Vec3, hit: Option<&SurfaceHit>) -> Color {
    match pigment {
        Pigment::Solid(c) => *c,
        Pigment::Pattern(pp) => eval_pattern_pigment(pp, p, hit),
    }
}

/// The unit world normal `n` turned by `normal` at texture-space point `p`, where
/// `world_from_texture` places the texture: as POV-Ray does it, `n` is taken to the
/// pattern's space as a normal, the perturbation is added there, and the sum is
/// taken back and normalised (so the pattern's rotation turns the bumps, its scale
/// does not change their strength).
///
/// `hit` is the surface hit, for the patterns that read it.
pub fn perturb_normal(
    normal: &Normal,
    p: Vec3,
    n: Vec3,
    world_from_texture: &Transform,
    hit: Option<&SurfaceHit>,
) -> Vec3 {
    if normal.kind == NormalKind::None {
        return n;
    }
    // A uv-mapped normal perturbs in its own space of (u, v, 0), which the
    // texture's placement does not reach (as POV-Ray's UV_MAP_PATTERN).
    let uv_mapped = normal.pattern.uv_mapping && hit.is_some_and(|h| h.uv.is_some());
    let outer = if uv_mapped {
        &Transform::IDENTITY
    } else {
        world_from_texture
    };
    let w = perturb_in(normal, p, n, outer, hit);
    if w.is_finite() {
        w
    } else {
        n
    }
}

/// [`perturb_normal`] of a normal whose point `p` and unit normal `n` are
/// given in the space `outer` places (texture space and world space at the
/// top; the pattern space of the normal whose map holds it below).
///
/// As POV-Ray 3.7's Perturb_Normal: the normal is taken to the pattern's
/// space; a `normal_map` (or a list pattern's normals) perturbs it there by
/// the one or two entries around the pattern's value, at the pattern's
/// (warped) point, and blends the two unit results by the value's position
/// between them; an `average` takes the weighted mean of all its entries'; a
/// slope pattern follows the slope of its value (through its `slope_map`
/// where it has one). The result is taken back and normalised.
fn perturb_in(
    normal: &Normal,
    p: Vec3,
    n: Vec3,
    outer: &Transform,
    hit: Option<&SurfaceHit>,
) -> Vec3 {
    // The transforms among the warps turn normals too (POV-Ray's Warp_Normal).
    let mut m = Transform::IDENTITY;
    for w in normal.pattern.warps.iter().rev() {
        if let Warp::Transform(t) = w {
            m = m.then(t);
        }
    }
    let m = m.then(&normal.pattern.transform).then(outer);
    let np = m.transpose_vector(n).normalize();
    let inner = match (&normal.map, normal.kind) {
        (_, NormalKind::None) => np,
        (_, NormalKind::Facets) => match normal.pattern.pattern {
            Pattern::Facets {
                size,
                coords,
                metric,
            } => {
                let (q, _) = pattern_point(&normal.pattern, p, hit);
                crate::noise::facets(q, np, size, coords, metric)
            }
            _ => np,
        },
        (_, NormalKind::BumpMap) => match &normal.pattern.pattern {
            Pattern::ImagePattern(m) => {
                let (q, _) = pattern_point(&normal.pattern, p, hit);
                crate::image_map::bump_normal(m, q, np, normal.amount)
            }
            _ => np,
        },
        (NormalMap::Normals(entries), NormalKind::Average) => {
            average_normals(entries, normal, p, np, hit)
        }
        (NormalMap::Normals(entries), _) if !entries.is_empty() => {
            mapped_normal(entries, normal, p, np, hit)
        }
        _ => np + normal_perturbation(normal, p, hit),
    };
    m.normal(inner).normalize()
}

/// The entries of a `normal_map` around the pattern's value at `p`, each
/// perturbing `np` at the pattern's point, blended (pattern space).
fn mapped_normal(
    entries: &[(f64, Normal)],
    normal: &Normal,
    p: Vec3,
    np: Vec3,
    hit: Option<&SurfaceHit>,
) -> Vec3 {
    let pp = &normal.pattern;
    let (q, turb) = pattern_point(pp, p, hit);
    let id = Transform::IDENTITY;
    if pp.pattern.is_list() {
        // A list pattern's normals by index (none past the end: unperturbed).
        return entries
            .get(list_index(&pp.pattern, q))
            .map_or(np, |e| perturb_in(&e.1, q, np, &id, hit));
    }
    let v = apply_wave(
        raw_value(pp, q, &turb, hit),
        pp.frequency,
        pp.phase,
        pp.wave,
    );
    let (i0, i1, f) = map_position(entries.iter().map(|e| e.0), v);
    let b = perturb_in(&entries[i1].1, q, np, &id, hit);
    if i0 == i1 {
        return b;
    }
    let a = perturb_in(&entries[i0].1, q, np, &id, hit);
    a * (1.0 - f) + b * f
}

/// `average`: the entries' perturbations of `np` at the pattern's point,
/// weighted by their weights (single precision, as POV-Ray sums them).
fn average_normals(
    entries: &[(f64, Normal)],
    normal: &Normal,
    p: Vec3,
    np: Vec3,
    hit: Option<&SurfaceHit>,
) -> Vec3 {
    let (q, _) = pattern_point(&normal.pattern, p, hit);
    let id = Transform::IDENTITY;
    let mut sum = Vec3::ZERO;
    let mut total = 0.0f32;
    for (w, e) in entries {
        let w = *w as f32;
        sum += perturb_in(e, q, np, &id, hit) * f64::from(w);
        total += w;
    }
    if total == 0.0 {
        return np;
    }
    sum / f64::from(total)
}

/// A `slope_map`'s height at `v`: the Hermite cubic between the two entries
/// around it, through their heights with their slopes (per unit of the
/// interval), as POV-Ray 3.7's Do_Slope_Map.
pub fn slope_map_height(map: &[(f64, [f64; 2])], v: f64) -> f64 {
    if map.is_empty() {
        return v;
    }
    let (i0, i1, t) = map_position(map.iter().map(|e| e.0), v);
    let [h1, s1] = map[i0].1;
    if i0 == i1 {
        return map[i1].1[0];
    }
    let [h2, s2] = map[i1].1;
    let (tt, ttt) = (t * t, t * t * t);
    ttt * (s1 + s2 + 2.0 * (h1 - h2)) - tt * (2.0 * s1 + s2 + 3.0 * (h1 - h2)) + t * s1 + h1
}

/// Pattern space of `pp` at texture-space point `p`, after the turbulence warp (marble
/// and wood use turbulence their own way).
///
/// A uv-mapped pattern starts from the surface's `(u, v, 0)` instead of `p`
/// where the hit gives it.
fn pattern_point(pp: &PatternPigment, p: Vec3, hit: Option<&SurfaceHit>) -> (Vec3, Turb) {
    let p = match hit.and_then(|h| h.uv) {
        Some((u, v)) if pp.uv_mapping => Vec3::new(u, v, 0.0),
        _ => p,
    };
    // POV-Ray's coordinate limit keeps the noise lattice arithmetic finite.
    let mut q = pp.transform.inverse_point(p);
    for w in &pp.warps {
        q = apply_warp(w, q);
    }
    let mut q = q.map(|c| c.clamp(-1e17, 1e17));
    let turb = Turb {
        octaves: pp.octaves,
        omega: pp.omega,
        lambda: pp.lambda,
    };
    if pp.turbulence != Vec3::ZERO && !matches!(pp.pattern, Pattern::Marble | Pattern::Wood) {
        q += dturbulence(q, &turb).mul_elem(pp.turbulence);
    }
    (q, turb)
}

/// `q` moved by one step of a warp list, as POV-Ray 3.7's warps move it.
fn apply_warp(w: &Warp, q: Vec3) -> Vec3 {
    match w {
        Warp::Transform(t) => t.inverse_point(q),
        Warp::Turbulence {
            amount,
            octaves,
            omega,
            lambda,
        } => {
            let t = Turb {
                octaves: *octaves,
                omega: *omega,
                lambda: *lambda,
            };
            q + dturbulence(q, &t).mul_elem(*amount)
        }
        Warp::Repeat {
            axis,
            width,
            offset,
            flip,
        } => {
            // The slab number in single precision, as POV-Ray keeps it.
            let block = (q[*axis] / width).floor() as f32 as f64;
            let mut r = q;
            r[*axis] = q[*axis] - block * width;
            if (block as i64) & 1 != 0 {
                r = r.mul_elem(*flip);
                if flip[*axis] < 0.0 {
                    r[*axis] += width;
                }
            }
            r + *offset * block
        }
        Warp::BlackHole {
            center,
            radius,
            strength,
            falloff,
            inverse,
            kind,
            repeat,
            uncertainty,
        } => {
            let mut c = *center;
            if let Some(rv) = repeat {
                let block = |a: usize| {
                    if rv[a] >= 1e-10 {
                        (q[a] / rv[a]).floor() as i64
                    } else {
                        0
                    }
                };
                let (bx, by, bz) = (block(0), block(1), block(2));
                if let Some(u) = uncertainty {
                    let seed = crate::noise::hash3d(bx, by, bz);
                    let r = crate::noise::pattern_rands();
                    c += Vec3::new(
                        r[seed % r.len()] * u.x,
                        r[(seed + 1) % r.len()] * u.y,
                        r[(seed + 2) % r.len()] * u.z,
                    );
                }
                c += Vec3::new(rv.x * bx as f64, rv.y * by as f64, rv.z * bz as f64);
            }
            let delta = q - c;
            let len = delta.length();
            if len >= *radius || *kind != 0 {
                return q;
            }
            let k = (((radius - len) / radius).powf(*falloff) * strength).min(1.0);
            q + delta * if *inverse { -k } else { k }
        }
        Warp::Cylindrical {
            orientation,
            dist_exp,
        } => {
            let len = (q.x * q.x + q.z * q.z).sqrt();
            if len == 0.0 {
                return q;
            }
            let theta = angle_turns(q.x, q.z, len) * dist_scale(len, *dist_exp);
            orient(Vec3::new(theta, q.y, len), *orientation)
        }
        Warp::Spherical {
            orientation,
            dist_exp,
        } => {
            let dist = q.length();
            if dist == 0.0 {
                return q;
            }
            let u = q / dist;
            let phi = 0.5 + u.y.asin() / std::f64::consts::PI;
            let len = (u.x * u.x + u.z * u.z).sqrt();
            let theta = if len == 0.0 {
                0.0
            } else {
                angle_turns(u.x, u.z, len)
            };
            let k = dist_scale(dist, *dist_exp);
            orient(Vec3::new(theta * k, phi * k, dist), *orientation)
        }
        Warp::Toroidal {
            orientation,
            dist_exp,
            major_radius,
        } => {
            let len = (q.x * q.x + q.z * q.z).sqrt();
            if len == 0.0 {
                return q;
            }
            let theta = angle_turns(q.x, q.z, len);
            let x = len - major_radius;
            let len = (x * x + q.y * q.y).sqrt();
            let mut phi = (-x / len).acos();
            if q.y > 0.0 {
                phi = std::f64::consts::TAU - phi;
            }
            let phi = phi / std::f64::consts::TAU;
            let k = dist_scale(len, *dist_exp);
            orient(Vec3::new(theta * k, phi * k, len), *orientation)
        }
        Warp::Planar {
            orientation,
            offset,
        } => orient(Vec3::new(q.x, q.y, *offset), *orientation),
        Warp::Cubic => cubic_warp(q),
    }
}

/// The angle of `(x, z)` about y from +x, in turns (POV-Ray's acos form);
/// `len` is its length, not 0.
fn angle_turns(x: f64, z: f64, len: f64) -> f64 {
    let theta = if z == 0.0 {
        if x > 0.0 {
            0.0
        } else {
            std::f64::consts::PI
        }
    } else {
        let t = (x / len).acos();
        if z < 0.0 {
            std::f64::consts::TAU - t
        } else {
            t
        }
    };
    theta / std::f64::consts::TAU
}

/// The mapping warps' `dist_exp` factor.
fn dist_scale(len: f64, e: f64) -> f64 {
    if e == 1.0 {
        len
    } else if e != 0.0 {
        len.powf(e)
    } else {
        1.0
    }
}

/// A mapping warp's coordinates (u, v, distance) turned to its orientation as
/// POV-Ray does (z as given; other orientations mix the axes by its components).
fn orient(m: Vec3, o: Vec3) -> Vec3 {
    if o == Vec3::Z {
        return m;
    }
    let (x, y, z) = (m.x, m.y, m.z);
    Vec3::new(
        o.x * z + o.y * x + o.z * x,
        o.x * y + o.y * -z + o.z * y,
        o.x * -x + o.y * y + o.z * z,
    )
}

/// POV-Ray's cubic warp: each face of the cube around the origin mapped to its
/// square of a cross-shaped net in the unit square.
fn cubic_warp(q: Vec3) -> Vec3 {
    let (x, y, z) = (q.x, q.y, q.z);
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let third = 1.0 / 3.0;
    if x >= 0.0 && x >= ay && x >= az {
        Vec3::new(
            0.75 - 0.25 * (z / x + 1.0) / 2.0,
            third + third * (y / x + 1.0) / 2.0,
            x,
        )
    } else if y >= 0.0 && y >= ax && y >= az {
        Vec3::new(
            0.25 + 0.25 * (x / y + 1.0) / 2.0,
            1.0 - third * (z / y + 1.0) / 2.0,
            y,
        )
    } else if z >= 0.0 && z >= ax && z >= ay {
        Vec3::new(
            0.25 + 0.25 * (x / z + 1.0) / 2.0,
            third + third * (y / z + 1.0) / 2.0,
            z,
        )
    } else if x < 0.0 && x <= -ay && x <= -az {
        let x = -x;
        Vec3::new(
            0.25 * (z / x + 1.0) / 2.0,
            third + third * (y / x + 1.0) / 2.0,
            x,
        )
    } else if y < 0.0 && y <= -ax && y <= -az {
        let y = -y;
        Vec3::new(
            0.25 + 0.25 * (x / y + 1.0) / 2.0,
            third * (z / y + 1.0) / 2.0,
            y,
        )
    } else {
        let z = -z;
        Vec3::new(
            1.0 - 0.25 * (x / z + 1.0) / 2.0,
            third + third * (y / z + 1.0) / 2.0,
            z,
        )
    }
}

/// The plain textures of a blend with their weights (few, so kept inline).
pub type Blended<'a> = smallvec::SmallVec<[(f64, &'a luz_scene::Texture); 4]>;

/// The plain textures `t` shows at texture-space point `p`, each with its
/// weight times `w`, pushed to `out`: `t` itself when plain; for a patterned
/// texture, the entry its pattern picks (list patterns) or the two entries of
/// its `texture_map` around the pattern's value, weighted as POV-Ray blends
/// them, and so on down nested patterned textures. The entries are evaluated
/// at `p` (a texture's transforms reach its entries once, as in POV-Ray).
/// `hit` is the surface hit, for the patterns that read it.
pub fn blend_textures<'a>(
    t: &'a luz_scene::Texture,
    p: Vec3,
    hit: Option<&SurfaceHit>,
    w: f64,
    out: &mut Blended<'a>,
) {
    let Some(tp) = &t.pattern else {
        out.push((w, t));
        return;
    };
    let pp = &tp.pattern;
    if tp.entries.is_empty() {
        return;
    }
    if let Some(b) = &tp.blob {
        // Each component's texture by the magnitude of its field here, over
        // their sum (POV-Ray's Blob::Determine_Textures), summed per texture.
        let q = pp.transform.inverse_point(p);
        let mut weights: smallvec::SmallVec<[f64; 8]> = smallvec::smallvec![0.0; tp.entries.len()];
        for e in &b.elements {
            let f = e.field(q).abs();
            if f > 0.0 {
                let i = e.texture.map_or(0, |i| i as usize + 1);
                if let Some(w) = weights.get_mut(i) {
                    *w += f;
                }
            }
        }
        let total: f64 = weights.iter().sum();
        if total <= 0.0 {
            return blend_textures(&tp.entries[0].1, p, hit, w, out);
        }
        for (wi, (_, e)) in weights.iter().zip(&tp.entries) {
            if *wi > 0.0 {
                blend_textures(e, p, hit, w * wi / total, out);
            }
        }
        return;
    }
    if pp.pattern.is_list() {
        let (q, _) = pattern_point(pp, p, hit);
        let n = tp.entries.len();
        let i = match &pp.pattern {
            // POV-Ray's material_map: past the last entry wraps round (the
            // count itself gives the last).
            Pattern::MaterialMap(m) => match crate::image_map::material_index(m, q) {
                i if i > n => i % n,
                i => i.min(n - 1),
            },
            _ => list_index(&pp.pattern, q).min(n - 1),
        };
        return blend_textures(&tp.entries[i].1, p, hit, w, out);
    }
    if pp.pattern == Pattern::Average {
        // Each texture by its weight over their sum (single precision, as POV-Ray).
        let total: f32 = tp.entries.iter().map(|e| e.0 as f32).sum();
        if total == 0.0 {
            return;
        }
        for (v, e) in &tp.entries {
            blend_textures(e, p, hit, w * f64::from(*v as f32) / f64::from(total), out);
        }
        return;
    }
    let v = pattern_value_at(pp, p, hit);
    let (i0, i1, f) = map_position(tp.entries.iter().map(|e| e.0), v);
    if i0 == i1 || f == 0.0 {
        blend_textures(&tp.entries[i0].1, p, hit, w, out);
    } else if f == 1.0 {
        blend_textures(&tp.entries[i1].1, p, hit, w, out);
    } else {
        blend_textures(&tp.entries[i1].1, p, hit, w * f, out);
        blend_textures(&tp.entries[i0].1, p, hit, w * (1.0 - f), out);
    }
}

/// The plain texture with the largest share of `t` at `p` (`t` itself when
/// plain) on the surface hit `hit`.
pub fn main_texture<'a>(
    t: &'a luz_scene::Texture,
    p: Vec3,
    hit: Option<&SurfaceHit>,
) -> &'a luz_scene::Texture {
    if t.pattern.is_none() {
        return t;
    }
    let mut b = Blended::new();
    blend_textures(t, p, hit, 1.0, &mut b);
    b.iter()
        .fold(
            None,
            |best: Option<(f64, &luz_scene::Texture)>, &(w, x)| match best {
                Some((bw, _)) if bw >= w => best,
                _ => Some((w, x)),
            },
        )
        .map_or(t, |(_, x)| x)
}

/// A pattern's value at texture-space point `p` as POV-Ray's pattern functions
/// and texture maps see it (`function { pattern { } }`): its transforms, warps
/// and turbulence applied, then its frequency, phase and wave; a list pattern
/// gives its entry's index. No surface is known: `slope` and `aoi` give 0.
pub fn pattern_value(pp: &PatternPigment, p: Vec3) -> f64 {
    pattern_value_at(pp, p, None)
}

/// [`pattern_value`] on the surface hit `hit`.
pub fn pattern_value_at(pp: &PatternPigment, p: Vec3, hit: Option<&SurfaceHit>) -> f64 {
    let (q, turb) = pattern_point(pp, p, hit);
    if pp.pattern.is_list() {
        return list_index(&pp.pattern, q) as f64;
    }
    apply_wave(
        raw_value(pp, q, &turb, hit),
        pp.frequency,
        pp.phase,
        pp.wave,
    )
}

/// A value pattern at pattern-space point `q`, before frequency, phase and wave.
fn raw_value(pp: &PatternPigment, q: Vec3, turb: &Turb, hit: Option<&SurfaceHit>) -> f64 {
    match &pp.pattern {
        Pattern::Slope(s) => hit.map_or(0.0, |h| slope_value(s, q, h)),
        Pattern::Aoi => hit.map_or(0.0, aoi_value),
        Pattern::Gradient(v) => {
            let g = q.dot(*v);
            if g > 1.0 {
                g % 1.0
            } else {
                g
            }
        }
        Pattern::DensityFile(df) => df.value(q),
        Pattern::ImagePattern(m) => crate::image_map::pattern_value(m, q),
        Pattern::Fractal(f) => crate::fractal::value(f, q),
        Pattern::Tiling(n) => crate::tiling::value(*n, q),
        Pattern::PigmentPattern(pig) => {
            let c = eval_pigment_at(&pig.0, q, hit).rgb;
            0.297 * c.x + 0.589 * c.y + 0.114 * c.z
        }
        Pattern::Function(f) => {
            let v = f.eval3(q, &crate::Functions);
            if v > 1.0 {
                v % 1.0
            } else {
                v
            }
        }
        pattern => noise_pattern(pattern, q, pp, turb, pp.turbulence != Vec3::ZERO),
    }
}

/// POV-Ray's `EPSILON`, which keeps a slope value of exactly 1 off the wrap.
const SLOPE_EPSILON: f64 = 1e-10;

/// `slope` at pattern-space point `q` of hit `h`, as POV-Ray 3.7 computes it:
/// the angle of the normal to the plane across the direction, taken from
/// [-90°, 90°] to [0, 1] and through its range, mixed by the shares with the
/// altitude of `q` through its range, and wrapped into [0, 1) (an exact 1
/// stays just below 1).
#[cold]
#[inline(never)]
fn slope_value(s: &luz_scene::Slope, q: Vec3, h: &SurfaceHit) -> f64 {
    let towards = if s.point_at {
        (s.direction - h.point).normalize()
    } else {
        s.direction
    };
    let along = h.normal.dot(towards).clamp(-1.0, 1.0);
    let mut v = (along.asin() / std::f64::consts::PI * 2.0 + 1.0) * 0.5;
    if s.slope_range.1 != 0.0 {
        v = (v - s.slope_range.0) / s.slope_range.1;
    }
    let wrap = |v: f64| if v < 0.0 { 1.0 + v % 1.0 } else { v % 1.0 };
    if s.altitude_share == 0.0 {
        return if v == 1.0 { v - SLOPE_EPSILON } else { wrap(v) };
    }
    let mut a = q.dot(s.altitude);
    if s.altitude_range.1 != 0.0 {
        a = (a - s.altitude_range.0) / s.altitude_range.1;
    }
    let v = s.slope_share * v + s.altitude_share * a;
    if v >= 1.0 && v - 1.0 < SLOPE_EPSILON {
        v - SLOPE_EPSILON
    } else {
        wrap(v)
    }
}

/// `aoi` of hit `h`: the angle between its normal and the ray, over π.
#[cold]
#[inline(never)]
fn aoi_value(h: &SurfaceHit) -> f64 {
    let c = h.normal.dot(h.direction.normalize()).clamp(-1.0, 1.0);
    c.acos() / std::f64::consts::PI
}

/// True when pattern-space point `q` is inside the object of an `object`
/// pattern (the object is prepared for inside tests on first use).
#[inline(never)]
fn inside_object(o: &luz_scene::ObjectPattern, q: Vec3) -> bool {
    let prepared = o
        .prepared
        .get_or_init(|| std::sync::Arc::new(crate::world::World::single(&o.object)));
    prepared
        .downcast_ref::<crate::world::World>()
        .is_some_and(|w| w.inside(q))
}

/// POV-Ray's quilted offset: from the unit cube's centre, scaled by the cubic
/// `(t³ + 3 t (1-t)² c0 + 3 t² (1-t) c1) / sqrt(3/4)` of its length `t`.
fn quilted(q: Vec3, c0: f64, c1: f64) -> Vec3 {
    let v = Vec3::new(
        q.x - q.x.floor() - 0.5,
        q.y - q.y.floor() - 0.5,
        q.z - q.z.floor() - 0.5,
    );
    let t = v.length();
    let it = 1.0 - t;
    let k = (t * t * t + 3.0 * t * it * it * c0 + 3.0 * t * t * it * c1) * 1.154_700_538;
    v * k
}

/// How `normal` turns the surface normal at texture-space point `p`: a vector in the
/// pattern's space, added there to the unit normal (see [`perturb_normal`]).
/// `hit` is the surface hit, for the patterns that read it.
pub fn normal_perturbation(normal: &Normal, p: Vec3, hit: Option<&SurfaceHit>) -> Vec3 {
    let pp = &normal.pattern;
    let (q, turb) = pattern_point(pp, p, hit);
    let g = generator(pp);
    match normal.kind {
        // Their maps perturb (`perturb_in`); alone they leave the normal.
        // A bump map's normal replaces the normal there.
        NormalKind::Average | NormalKind::None | NormalKind::BumpMap | NormalKind::Facets => {
            Vec3::ZERO
        }
        NormalKind::Bumps => dnoise(q) * normal.amount,
        NormalKind::Quilted => match pp.pattern {
            Pattern::Quilted(c0, c1) => quilted(q, c0, c1) * normal.amount,
            _ => Vec3::ZERO,
        },
        NormalKind::Dents => dnoise(q) * (noise(q, g).powi(3) * normal.amount),
        NormalKind::Wrinkles => {
            let mut v = Vec3::ZERO;
            let mut s = 1.0;
            for _ in 0..10 {
                v += dnoise(q * s).abs() / s;
                s *= 2.0;
            }
            v * normal.amount
        }
        NormalKind::Ripples | NormalKind::Waves => {
            let waves = normal.kind == NormalKind::Waves;
            let n = wave_sources_n(pp.number_of_waves).len() as f64;
            let mut v = Vec3::ZERO;
            wave_rings(q, pp, waves, |d, l, c, fi| {
                let sc = if waves {
                    c * normal.amount / fi
                } else {
                    c * normal.amount
                };
                v += d * (sc / (l * n));
            });
            v
        }
        NormalKind::Slope => {
            // The pattern's slope from four samples at the corners of a regular
            // tetrahedron around the (warped) point.
            const K: f64 = 0.471_404_520_791_031_7; // sqrt(2) / 3
            const Z: f64 = 0.816_496_580_927_726; // sqrt(6) / 3
            let dirs = [
                Vec3::new(2.0 * K, -1.0 / 3.0, 0.0),
                Vec3::new(-K, -1.0 / 3.0, Z),
                Vec3::new(-K, -1.0 / 3.0, -Z),
                Vec3::new(0.0, 1.0, 0.0),
            ];
            let mut v = Vec3::ZERO;
            for d in dirs {
                let s = raw_value(pp, q + d * normal.accuracy, &turb, hit);
                let s = apply_wave(s, pp.frequency, pp.phase, pp.wave);
                v += d * match &normal.map {
                    NormalMap::Slope(m) => slope_map_height(m, s),
                    _ => s,
                };
            }
            // POV-Ray's scale: -0.1 / accuracy (matched against its renders).
            v * (-0.1 * normal.amount / normal.accuracy)
        }
    }
}

fn eval_pattern_pigment(pp: &PatternPigment, p: Vec3, hit: Option<&SurfaceHit>) -> Color {
    let (q, turb) = pattern_point(pp, p, hit);
    if let Pattern::ImageMap(m) = &pp.pattern {
        return crate::image_map::image_map_color(m, q);
    }
    if pp.pattern == Pattern::Average {
        // POV-Ray's weights and their sum in single precision. The average's
        // transforms reach its pigments once, as in POV-Ray: they carry them
        // already (the parser passes a pigment's transforms on to its map).
        let Blend::PigmentMap(m) = &pp.blend else {
            return Color::BLACK;
        };
        let mut sum = Color::BLACK;
        let mut total = 0.0f32;
        for (w, pig) in m {
            let w = *w as f32;
            let c = eval_pigment_at(pig, p, hit);
            let w = w as f64;
            sum.rgb += c.rgb * w;
            sum.filter += c.filter * w;
            sum.transmit += c.transmit * w;
            total += w as f32;
        }
        let t = total as f64;
        if t == 0.0 {
            return Color::BLACK;
        }
        return Color {
            rgb: sum.rgb / t,
            filter: sum.filter / t,
            transmit: sum.transmit / t,
        };
    }
    if pp.pattern.is_list() {
        let i = list_index(&pp.pattern, q);
        return match &pp.blend {
            Blend::List(l) => l
                .get(i)
                .map_or(Color::BLACK, |e| eval_pigment_at(e, p, hit)),
            Blend::ColorMap(m) => m.get(i).map_or(Color::BLACK, |e| e.1),
            Blend::PigmentMap(m) => m
                .get(i)
                .map_or(Color::BLACK, |e| eval_pigment_at(&e.1, p, hit)),
        };
    }
    let v = apply_wave(
        raw_value(pp, q, &turb, hit),
        pp.frequency,
        pp.phase,
        pp.wave,
    );
    match &pp.blend {
        Blend::ColorMap(m) => lookup_map(m, v, |c| *c),
        Blend::PigmentMap(m) => {
            // Evaluate the two neighbouring pigments and blend.
            if m.is_empty() {
                return Color::BLACK;
            }
            let (i0, i1, f) = map_position(m.iter().map(|e| e.0), v);
            let a = eval_pigment_at(&m[i0].1, p, hit);
            if i0 == i1 {
                return a;
            }
            a.lerp(&eval_pigment_at(&m[i1].1, p, hit), f)
        }
        Blend::List(l) => l
            .first()
            .map_or(Color::BLACK, |e| eval_pigment_at(e, p, hit)),
    }
}

/// The value of a noise-based (or distance) pattern at pattern-space point `q`.
fn noise_pattern(
    pattern: &Pattern,
    q: Vec3,
    pp: &PatternPigment,
    turb: &Turb,
    turbulent: bool,
) -> f64 {
    let g = generator(pp);
    match pattern {
        Pattern::Bozo => noise(q, g),
        Pattern::Crackle(c) => crate::noise::crackle(q, c, g),
        Pattern::Cells => crate::noise::cells(q),
        Pattern::Quilted(c0, c1) => {
            let v = quilted(q, *c0, *c1);
            (v.x.abs() + v.y.abs() + v.z.abs()) / 3.0
        }
        Pattern::Dents => noise(q, g).powi(3),
        Pattern::Granite => {
            let mut sum = 0.0;
            let mut f = 1.0;
            for _ in 0..6 {
                let n = noise(q * (4.0 * f), g);
                let t = if g == 1 {
                    (0.5 - n).abs()
                } else {
                    (1.0 - 2.0 * n).abs().min(0.5)
                };
                sum += t / f;
                f *= 2.0;
            }
            sum
        }
        Pattern::Marble => {
            if turbulent {
                q.x + pp.turbulence.x * turbulence(q, turb, g)
            } else {
                q.x
            }
        }
        Pattern::Wood => {
            let (x, y) = if turbulent {
                let d = dturbulence(q, turb);
                (
                    q.x + cycloidal((q.x + d.x) * pp.turbulence.x),
                    q.y + cycloidal((q.y + d.y) * pp.turbulence.y),
                )
            } else {
                (q.x, q.y)
            };
            (x * x + y * y).sqrt()
        }
        Pattern::Agate(scale) => {
            let t = scale * turbulence(q, turb, g);
            let n = 0.5 * (cycloidal(1.3 * t + 1.1 * q.z) + 1.0);
            if n < 0.0 {
                0.0
            } else {
                n.min(1.0).powf(0.77)
            }
        }
        Pattern::Wrinkles => {
            let term = |p: Vec3| {
                let n = noise(p, g);
                if g == 1 {
                    n
                } else {
                    (2.0 * n - 0.5).clamp(0.0, 1.0)
                }
            };
            let mut v = term(q);
            let (mut scale, mut amp) = (2.0, 0.5);
            for _ in 1..10 {
                v += amp * term(q * scale);
                scale *= 2.0;
                amp *= 0.5;
            }
            v / 2.0
        }
        Pattern::Leopard => {
            let v = (q.x.sin() + q.y.sin() + q.z.sin()) / 3.0;
            v * v
        }
        Pattern::Onion => q.length() % 1.0,
        Pattern::Radial if q.x.abs() < 0.001 && q.z.abs() < 0.001 => 0.25,
        Pattern::Radial => {
            let v = (q.x.atan2(q.z) + std::f64::consts::PI) / std::f64::consts::TAU + 0.25;
            if v > 1.0 {
                v - 1.0
            } else {
                v
            }
        }
        Pattern::Spherical => 1.0 - q.length().min(1.0),
        Pattern::Cylindrical => 1.0 - (q.x * q.x + q.z * q.z).sqrt().min(1.0),
        Pattern::Planar => 1.0 - q.y.abs().min(1.0),
        Pattern::Boxed => 1.0 - q.x.abs().max(q.y.abs()).max(q.z.abs()).min(1.0),
        Pattern::Ripples | Pattern::Waves => {
            let waves = matches!(pattern, Pattern::Waves);
            let n = wave_sources_n(pp.number_of_waves).len() as f64;
            let mut sum = 0.0;
            wave_rings(q, pp, waves, |_, _, c, fi| {
                sum += if waves { c / fi } else { c };
            });
            if waves {
                0.2 * (2.5 + sum / n)
            } else {
                0.5 * (1.0 + sum / n)
            }
        }
        Pattern::Spiral1(arms) | Pattern::Spiral2(arms) => {
            let t = if turbulent {
                pp.turbulence.x * turbulence(q, turb, g)
            } else {
                0.0
            };
            let rad = (q.x * q.x + q.y * q.y).sqrt();
            let phi = if rad == 0.0 {
                0.0
            } else if q.x < 0.0 {
                3.0 * std::f64::consts::FRAC_PI_2 - (q.y / rad).asin()
            } else {
                std::f64::consts::FRAC_PI_2 + (q.y / rad).asin()
            };
            let along = q.z + rad + arms * phi / std::f64::consts::TAU + t;
            if matches!(pattern, Pattern::Spiral1(_)) {
                along
            } else {
                triangle(rad) + triangle(along)
            }
        }
        _ => 0.0,
    }
}

/// The pattern's noise generator (0, "the scene's", is 3.7's default when the
/// parser left it unresolved).
fn generator(pp: &PatternPigment) -> u8 {
    match pp.noise_generator {
        0 => 2,
        g => g,
    }
}

/// The rings of `ripples` (or `waves`) at pattern-space point `q`: for each of
/// POV-Ray's wave sources, `ring(offset from the source, its distance (1 when 0),
/// cycloidal(distance · frequency [· source frequency] + phase), source frequency)`.
fn wave_rings(
    q: Vec3,
    pp: &PatternPigment,
    waves: bool,
    mut ring: impl FnMut(Vec3, f64, f64, f64),
) {
    let (f, ph) = (pp.frequency, pp.phase);
    for &(src, fi) in wave_sources_n(pp.number_of_waves) {
        let d = q - src;
        let mut l = d.length();
        if l == 0.0 {
            l = 1.0;
        }
        let c = if waves {
            cycloidal(l * f * fi + ph)
        } else {
            cycloidal(l * f + ph)
        };
        ring(d, l, c, fi);
    }
}

/// POV-Ray's triangle wave: up over the first half of each unit, down over the second.
fn triangle(v: f64) -> f64 {
    let f = v - v.floor();
    if f >= 0.5 {
        2.0 * (1.0 - f)
    } else {
        2.0 * f
    }
}

/// POV-Ray's frequency/phase/wave step (`Evaluate_TPat`).
pub fn apply_wave(v: f64, frequency: f64, phase: f64, wave: WaveForm) -> f64 {
    let mut v = v;
    if frequency != 0.0 {
        v = (v * frequency + phase) % 1.00001;
        if v < 0.0 {
            v -= v.floor();
        }
    }
    match wave {
        WaveForm::Ramp => v,
        WaveForm::Triangle => triangle(v),
        WaveForm::Sine => (1.0 + cycloidal(v)) * 0.5,
        WaveForm::Scallop => cycloidal(v * 0.5).abs(),
        WaveForm::Cubic => v * v * (3.0 - 2.0 * v),
        WaveForm::Poly(e) => v.max(0.0).powf(e),
    }
}

/// Indices of the map entries around `v` and the blend fraction between them.
fn map_position(values: impl Iterator<Item = f64> + Clone, v: f64) -> (usize, usize, f64) {
    let vals: Vec<f64> = values.collect();
    let n = vals.len();
    if v >= vals[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let Some(i) = vals.iter().position(|&x| x >= v) else {
        return (n - 1, n - 1, 0.0);
    };
    if i == 0 || vals[i] == v {
        return (i, i, 0.0);
    }
    let (a, b) = (vals[i - 1], vals[i]);
    (i - 1, i, (v - a) / (b - a))
}

/// Colour map lookup with linear interpolation of all five channels.
pub fn lookup_map<T>(m: &[(f64, T)], v: f64, color: impl Fn(&T) -> Color) -> Color {
    if m.is_empty() {
        return Color::BLACK;
    }
    let n = m.len();
    if v >= m[n - 1].0 {
        return color(&m[n - 1].1);
    }
    for i in 0..n {
        if m[i].0 >= v {
            if i == 0 || m[i].0 == v {
                return color(&m[i].1);
            }
            let (a, b) = (m[i - 1].0, m[i].0);
            return color(&m[i - 1].1).lerp(&color(&m[i].1), (v - a) / (b - a));
        }
    }
    color(&m[n - 1].1)
}

fn list_index(p: &Pattern, q: Vec3) -> usize {
    match p {
        Pattern::Checker => {
            let s = (q.x + 1e-10).floor() as i64
                + (q.y + 1e-10).floor() as i64
                + (q.z + 1e-10).floor() as i64;
            (s & 1) as usize
        }
        Pattern::Hexagon => hexagon(q),
        Pattern::Brick { size, mortar } => brick(q, *size, *mortar),
        Pattern::Object(o) => usize::from(inside_object(o, q)),
        _ => 0,
    }
}

/// Hexagonal tiling of the x-z plane (values 0, 1, 2).
fn hexagon(q: Vec3) -> usize {
    let x = q.x.abs();
    let z = if q.z < 0.0 {
        5.196152424 - q.z.abs()
    } else {
        q.z
    };
    let mut xs = x / 0.5;
    let mut zs = z / 0.866025404;
    xs -= 6.0 * (xs / 6.0).floor();
    zs -= 6.0 * (zs / 6.0).floor();
    let xm = (xs.floor() as i64).rem_euclid(6);
    let zm = (zs.floor() as i64).rem_euclid(6);
    match xm {
        0 | 5 => match zm {
            0 | 5 => 0,
            1 | 2 => 1,
            _ => 2,
        },
        2 | 3 => match zm {
            0 | 1 => 2,
            2 | 3 => 0,
            _ => 1,
        },
        _ => {
            let mut xl = xs - xm as f64;
            let zl = zs - zm as f64;
            if (xm + zm) % 2 == 1 {
                xl = 1.0 - xl;
            }
            if xl == 0.0 {
                xl = 1e-4;
            }
            if zl / xl < 1.0 {
                match zm {
                    0 | 3 => 0,
                    2 | 5 => 1,
                    _ => 2,
                }
            } else {
                match zm {
                    0 | 3 => 2,
                    2 | 5 => 0,
                    _ => 1,
                }
            }
        }
    }
}

/// Bricks: 0 in the mortar, 1 in a brick.
fn brick(q: Vec3, size: Vec3, mortar: f64) -> usize {
    let f = 1e-10 + mortar;
    let (x, y, z) = (q.x + f, q.y + f, q.z + f);
    let frac = |a: f64| {
        let r = a - a.trunc();
        if r < 0.0 {
            r + 1.0
        } else {
            r
        }
    };
    let (w, h, d) = (size.x, size.y, size.z);
    if frac(y / h) <= mortar / h {
        return 0;
    }
    let by = frac(y / h / 2.0);
    if (frac(x / w) <= mortar / w && by <= 0.5)
        || (frac(x / w + 0.5) <= mortar / w && by > 0.5)
        || (frac(z / d) <= mortar / d && by > 0.5)
        || (frac(z / d + 0.5) <= mortar / d && by <= 0.5)
    {
        return 0;
    }
    1
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn list(p: Pattern, n: usize) -> Pigment {
        let colors: Vec<Pigment> = (0..n)
            .map(|i| Pigment::Solid(Color::rgb(Vec3::splat(i as f64))))
            .collect();
        Pigment::Pattern(Arc::new(PatternPigment {
            frequency: 0.0,
            ..PatternPigment::new(p, Blend::List(colors))
        }))
    }

    #[test]
    fn checker_cells() {
        let c = list(Pattern::Checker, 2);
        assert_eq!(eval_pigment(&c, Vec3::new(0.5, 0.5, 0.5)).rgb.x, 0.0);
        assert_eq!(eval_pigment(&c, Vec3::new(1.5, 0.5, 0.5)).rgb.x, 1.0);
        assert_eq!(eval_pigment(&c, Vec3::new(-0.5, 0.5, 0.5)).rgb.x, 1.0);
        assert_eq!(eval_pigment(&c, Vec3::new(1.5, 1.5, 0.5)).rgb.x, 0.0);
    }

    #[test]
    fn hexagon_centre_and_neighbours() {
        let h = list(Pattern::Hexagon, 3);
        assert_eq!(eval_pigment(&h, Vec3::ZERO).rgb.x, 0.0);
        // Three distinct values occur around the origin's hexagon.
        let mut seen = [false; 3];
        for i in 0..60 {
            let a = i as f64 * 0.1047;
            let v = eval_pigment(&h, Vec3::new(1.2 * a.cos(), 0.0, 1.2 * a.sin()))
                .rgb
                .x;
            seen[v as usize] = true;
        }
        assert!(seen[1] && seen[2]);
    }

    #[test]
    fn wave_forms_are_povrays() {
        // Triangle: up over the first half of a unit, down over the second.
        let tri = |v: f64| apply_wave(v, 0.0, 0.0, WaveForm::Triangle);
        assert!(tri(0.0) == 0.0 && tri(0.25) == 0.5 && tri(0.5) == 1.0 && tri(0.75) == 0.5);
        // Sine: (1 + sin 2πv) / 2; scallop: |sin πv|.
        assert!((apply_wave(0.25, 0.0, 0.0, WaveForm::Sine) - 1.0).abs() < 1e-9);
        assert!((apply_wave(0.0, 0.0, 0.0, WaveForm::Sine) - 0.5).abs() < 1e-9);
        assert!((apply_wave(0.5, 0.0, 0.0, WaveForm::Scallop) - 1.0).abs() < 1e-9);
        // Frequency and phase wrap into [0, 1.00001).
        assert!((apply_wave(0.7, 2.0, 0.1, WaveForm::Ramp) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn gradient_map() {
        let g = Pigment::Pattern(Arc::new(PatternPigment::new(
            Pattern::Gradient(Vec3::X),
            Blend::ColorMap(vec![
                (0.0, Color::rgb(Vec3::ZERO)),
                (1.0, Color::rgb(Vec3::ONE)),
            ]),
        )));
        assert!((eval_pigment(&g, Vec3::new(0.25, 0.0, 0.0)).rgb.x - 0.25).abs() < 1e-4);
        assert!((eval_pigment(&g, Vec3::new(-0.3, 0.0, 0.0)).rgb.x - 0.7).abs() < 1e-4);
    }

    #[test]
    fn brick_mortar() {
        let b = list(
            Pattern::Brick {
                size: Vec3::new(8.0, 3.0, 4.5),
                mortar: 0.5,
            },
            2,
        );
        assert_eq!(eval_pigment(&b, Vec3::new(4.0, 1.5, 1.0)).rgb.x, 1.0);
        assert_eq!(eval_pigment(&b, Vec3::new(4.0, -0.2, 1.0)).rgb.x, 0.0);
    }

    /// A normal of `pattern` perturbing by `kind` with `amount`.
    fn normal(pattern: Pattern, kind: NormalKind, amount: f64) -> Normal {
        Normal {
            kind,
            pattern: PatternPigment::new(pattern, Blend::ColorMap(Vec::new())),
            amount,
            accuracy: 0.02,
            map: NormalMap::None,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-12
    }

    const POINTS: [Vec3; 4] = [
        Vec3::new(0.3, 0.2, 0.1),
        Vec3::new(-1.7, 0.45, 2.2),
        Vec3::new(3.1, -0.8, 0.6),
        Vec3::new(0.05, 1.9, -2.4),
    ];

    #[test]
    fn a_normal_map_of_one_normal_twice_is_that_normal() {
        let mut bumps = normal(Pattern::Bozo, NormalKind::Bumps, 0.8);
        bumps.pattern.transform = Transform::scale(Vec3::splat(0.3)).unwrap();
        let mut map = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, 0.5);
        map.map = NormalMap::Normals(Arc::new(vec![(0.2, bumps.clone()), (0.7, bumps.clone())]));
        let n = Vec3::new(0.0, 0.6, 0.8);
        let id = Transform::IDENTITY;
        for p in POINTS {
            let want = perturb_normal(&bumps, p, n, &id, None);
            assert!(!close(want, n), "the bumps perturb at {p:?}");
            assert!(
                close(perturb_normal(&map, p, n, &id, None), want),
                "at {p:?}"
            );
        }
        // The map's transforms reach its entries (they are evaluated at its
        // point, the normal turned to its space): as the normal scaled alone.
        let s = Transform::scale(Vec3::new(2.0, 0.5, 1.0)).unwrap();
        map.pattern.transform = s;
        bumps.pattern.transform = bumps.pattern.transform.then(&s);
        for p in POINTS {
            let want = perturb_normal(&bumps, p, n, &id, None);
            assert!(
                close(perturb_normal(&map, p, n, &id, None), want),
                "at {p:?}"
            );
        }
    }

    #[test]
    fn a_normal_map_blends_its_two_entries_by_the_value() {
        // Two opposite tilts, equal weights where the gradient is half way:
        // the plane's normal is left as it is; a quarter of the way, a tilt
        // between.
        let up = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, 1.5);
        let down = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, -1.5);
        let mut map = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, 0.5);
        map.map = NormalMap::Normals(Arc::new(vec![(0.0, up.clone()), (1.0, down)]));
        let id = Transform::IDENTITY;
        let half = perturb_normal(&map, Vec3::new(0.5, 0.0, 0.0), Vec3::Y, &id, None);
        assert!(close(half, Vec3::Y), "{half:?}");
        let at = Vec3::new(0.25, 0.0, 0.0);
        let q = perturb_normal(&map, at, Vec3::Y, &id, None);
        let a = perturb_normal(&up, at, Vec3::Y, &id, None);
        assert!(q.x * a.x > 0.0 && q.x.abs() < a.x.abs(), "{q:?} {a:?}");
    }

    #[test]
    fn a_slope_map_tilts_a_plane_by_its_slope() {
        // gradient x: the value rises by 1 a unit; the four samples' slope,
        // -0.1 × amount × (4/3) / accuracy × accuracy, tilts the normal: with
        // amount 1.5 by atan 0.2. A linear slope_map of height = value
        // changes nothing; height = 2 × value doubles the slope.
        let mut g = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, 1.5);
        let id = Transform::IDENTITY;
        let tilt = |g: &Normal| {
            let w = perturb_normal(g, Vec3::new(0.3, 0.0, 0.2), Vec3::Y, &id, None);
            assert!(w.z.abs() < 1e-9, "{w:?}");
            -w.x / w.y
        };
        assert!((tilt(&g) - 0.2).abs() < 1e-9, "{}", tilt(&g));
        g.map = NormalMap::Slope(vec![(0.0, [0.0, 1.0]), (1.0, [1.0, 1.0])]);
        assert!((tilt(&g) - 0.2).abs() < 1e-9, "{}", tilt(&g));
        g.map = NormalMap::Slope(vec![(0.0, [0.0, 2.0]), (1.0, [2.0, 2.0])]);
        assert!((tilt(&g) - 0.4).abs() < 1e-9, "{}", tilt(&g));
        // A flat height: no tilt.
        g.map = NormalMap::Slope(vec![(0.0, [0.5, 0.0]), (1.0, [0.5, 0.0])]);
        assert!(tilt(&g).abs() < 1e-12, "{}", tilt(&g));
    }

    #[test]
    fn slope_map_heights_follow_povrays_hermite_cubic() {
        let m = [
            (0.0, [0.0, 1.0]),
            (0.5, [1.0, 1.0]),
            (0.5, [1.0, -1.0]),
            (1.0, [0.0, -1.0]),
        ];
        // A triangle wave the hard way: up to 1 at 0.5, down again.
        assert!((slope_map_height(&m, 0.25) - 0.5).abs() < 1e-12);
        assert!((slope_map_height(&m, 0.75) - 0.5).abs() < 1e-12);
        // At an entry's value: that entry's height (the first of two).
        assert_eq!(slope_map_height(&m, 0.5), 1.0);
        // Before the first and after the last: their heights.
        assert_eq!(slope_map_height(&m, -1.0), 0.0);
        assert_eq!(slope_map_height(&m, 2.0), 0.0);
        // Heights and slopes of a cubic: h(t) = t², h' = 2t at 1.
        let q = [(0.0, [0.0, 0.0]), (1.0, [1.0, 2.0])];
        assert!((slope_map_height(&q, 0.3) - 0.09).abs() < 1e-12);
    }

    #[test]
    fn an_average_of_a_normal_and_its_mirror_cancels() {
        let a = normal(
            Pattern::Gradient(Vec3::new(1.0, 0.0, 1.0)),
            NormalKind::Slope,
            2.0,
        );
        let b = normal(
            Pattern::Gradient(Vec3::new(1.0, 0.0, 1.0)),
            NormalKind::Slope,
            -2.0,
        );
        let mut avg = normal(Pattern::Average, NormalKind::Average, 0.5);
        avg.map = NormalMap::Normals(Arc::new(vec![(1.0, a.clone()), (1.0, b)]));
        let id = Transform::IDENTITY;
        // The two tilts, across the normal, are each other's mirror images.
        let n = Vec3::new(-1.0, 1.0, 1.0).normalize();
        for p in POINTS {
            let p = p * 0.1;
            assert!(close(perturb_normal(&avg, p, n, &id, None), n), "at {p:?}");
        }
        // One entry, whatever its weight: that entry.
        avg.map = NormalMap::Normals(Arc::new(vec![(3.0, a.clone())]));
        let p = Vec3::new(0.2, 0.1, 0.3);
        let want = perturb_normal(&a, p, n, &id, None);
        assert!(close(perturb_normal(&avg, p, n, &id, None), want));
    }

    #[test]
    fn a_checker_of_normals_takes_each_cells_normal() {
        let a = normal(Pattern::Gradient(Vec3::X), NormalKind::Slope, 2.0);
        let b = normal(Pattern::Bozo, NormalKind::Bumps, 1.0);
        let mut c = normal(Pattern::Checker, NormalKind::Slope, 0.5);
        c.pattern.frequency = 0.0;
        c.map = NormalMap::Normals(Arc::new(vec![(0.0, a.clone()), (1.0, b.clone())]));
        let id = Transform::IDENTITY;
        let (p0, p1) = (Vec3::new(0.3, 0.5, 0.5), Vec3::new(1.3, 0.5, 0.5));
        let n = Vec3::Y;
        assert!(close(
            perturb_normal(&c, p0, n, &id, None),
            perturb_normal(&a, p0, n, &id, None)
        ));
        assert!(close(
            perturb_normal(&c, p1, n, &id, None),
            perturb_normal(&b, p1, n, &id, None)
        ));
        // No pattern: the normal as it is.
        let none = normal(Pattern::Bozo, NormalKind::None, 1.0);
        assert_eq!(perturb_normal(&none, p0, n, &id, None), n);
    }
}
