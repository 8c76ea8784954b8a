//! POV-Ray 3.7's definitions of its light sources: the direction and distance
//! to a light (parallel lights shine from wherever their position is), the
//! spotlight's cone (`radius`, `falloff`, `tightness`), `fade_distance` and
//! `fade_power`, and the points of an `area_light` (rectangle or `circular`
//! disc, `orient`). The classic tracer uses them as they are; the runtime lights
//! of [`crate::lights`] build on them.

use luz_math::Vec3;
use luz_scene::{AreaLight, Light, LightKind};

/// The direction (unit) and distance from `p` to a light whose (sample) position is
/// `at`; parallel lights shine along `point_at - at` from wherever `at` is.
pub(crate) fn light_ray(light: &Light, at: Vec3, p: Vec3) -> Option<(Vec3, f64)> {
    match light.kind {
        LightKind::Parallel { point_at } => {
            let ldir = (at - point_at).normalize();
            Some((ldir, (at - p).dot(ldir).max(0.0)))
        }
        _ => {
            let v = at - p;
            let l = v.length();
            (l > 0.0).then(|| (v / l, l))
        }
    }
}

/// The area light's axes turned to face a point seen along `to_light` (POV-Ray's
/// `orient`): perpendicular to it and to each other, lengths kept.
pub(crate) fn orient_axes(a: &AreaLight, to_light: Vec3) -> (Vec3, Vec3) {
    let helper = if (to_light.z.abs() - 1.0).abs() < 0.01 {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let u = to_light.cross(helper).normalize();
    let v = to_light.cross(u).normalize();
    (u * a.axis1.length(), v * a.axis2.length())
}

/// Offset from the light's centre of grid point `(ju, jv)` (jittered grid
/// coordinates, `0..size-1` along each axis), on the rectangle or, with
/// `circular`, on the inscribed disc.
pub(crate) fn area_offset(a: &AreaLight, axis1: Vec3, axis2: Vec3, ju: f64, jv: f64) -> Vec3 {
    let span = |j: f64, n: u32| if n > 1 { j / (n - 1) as f64 - 0.5 } else { 0.0 };
    let (mut x, mut y) = (span(ju, a.size1), span(jv, a.size2));
    if a.circular {
        // Squares of the grid become rings of the disc (POV-Ray's mapping; the
        // small offset keeps the centre off the singularity).
        let (cx, cy) = (x + 0.001, y + 0.001);
        let len = (cx * cx + cy * cy).sqrt();
        let k = cx.abs().max(cy.abs()) / len;
        x = cx * k;
        y = cy * k;
    }
    axis1 * x + axis2 * y
}

/// POV-Ray's light attenuation: spotlight cone and `fade_distance`/`fade_power`.
pub(crate) fn attenuate(light: &luz_scene::Light, ldir: Vec3, dist: f64) -> f64 {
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
    if a > 0.0 {
        a *= fade(light, dist);
    }
    a
}

/// POV-Ray's `fade_distance`/`fade_power` at distance `dist`: 2 / (1 + (d /
/// fade_distance)^fade_power), or 1 without fading.
pub(crate) fn fade(light: &luz_scene::Light, dist: f64) -> f64 {
    if light.fade_power > 0.0 && light.fade_distance.abs() > 1e-10 {
        2.0 / (1.0 + (dist / light.fade_distance).powf(light.fade_power))
    } else {
        1.0
    }
}

pub(crate) fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    if x < lo {
        0.0
    } else if x >= hi {
        1.0
    } else {
        let t = (x - lo) / (hi - lo);
        t * t * (3.0 - 2.0 * t)
    }
}
