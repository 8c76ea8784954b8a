//! POV-Ray 3.7's built-in ("internal") functions: the 79 numbered functions
//! that `functions.inc` names (`#declare f_sphere = function { internal(61) }`).
//!
//! [`internal`] evaluates function number `id` at `[x, y, z, P0, P1, ...]`. Each
//! function keeps POV-Ray 3.7's arithmetic: the same formulas in the same
//! order of operations, the same constants (including the ones that are
//! accidents, such as the integer divisions of `f_enneper` that come out 0)
//! and the same clamps, so that values agree with POV-Ray to rounding (on
//! x86-64 Linux the tests below find every value bit for bit equal to what
//! POV-Ray 3.7.0.10 prints).
//!
//! Most of the algebraic surfaces return their polynomial times the "field
//! strength" P0, clamped to [-10, 10]; the `_2d` variants are plane curves
//! that can be swept around the y axis ("SOR switch", offset, angle).
//!
//! Noise: the noise based functions (`f_hetero_mf`, `f_ridge`, `f_ridged_mf`,
//! `f_noise_generator`) take a generator number `(int)P & 3` as POV-Ray does:
//! 0 and 1 are the original lattice noise, 2 the range corrected one (both from
//! [`crate::noise`]) and 3 Perlin's gradient noise, which `crate::noise` does
//! not have and which is therefore built here (`perlin`). `f_noise3d` uses
//! the scene's `noise_generator`, which is 2 unless `global_settings` says
//! otherwise; this module has no scene, so it always uses 2.
//!
//! `f_pattern` (77) is the trap behind `function { pattern { ... } }`: it
//! evaluates the pattern attached to the function. A bare `internal(77)` has
//! no pattern, and POV-Ray then returns 0, as [`internal`] does.

use std::f64::consts::{PI, SQRT_2, TAU};

use luz_math::Vec3;
use luz_scene::func::INTERNAL;

use crate::noise::noise;

/// POV-Ray's `M_PI_180` (degrees to radians), its literal `0.01745329251994329576`.
const DEG: f64 = 0.017_453_292_519_943_295;

/// POV-Ray 3.7's internal function number `id` (functions.inc's `internal(id)`) at
/// `a` = [x, y, z, P0, P1, ...] (exactly 3 + its parameter count values).
/// Unknown ids give 0.
pub fn internal(id: usize, a: &[f64]) -> f64 {
    // Too few values (which the caller should never pass) also give 0.
    match INTERNAL.get(id) {
        Some(&(_, n)) if a.len() >= 3 + n => {}
        _ => return 0.0,
    }
    let (x, y, z, p) = (a[0], a[1], a[2], &a[3..]);
    match id {
        0 => algbr_cyl1(x, y, z, p),
        1 => algbr_cyl2(x, y, z, p),
        2 => algbr_cyl3(x, y, z, p),
        3 => algbr_cyl4(x, y, z, p),
        4 => bicorn(x, y, z, p),
        5 => bifolia(x, y, z, p),
        6 => blob(x, y, z, p),
        7 => blob2(x, y, z, p),
        8 => boy_surface(x, y, z, p),
        9 => comma(x, y, z, p),
        10 => cross_ellipsoids(x, y, z, p),
        11 => crossed_trough(x, y, z, p),
        12 => cubic_saddle(x, y, z, p),
        13 => cushion(x, y, z, p),
        14 => devils_curve(x, y, z, p),
        15 => devils_curve_2d(x, y, z, p),
        16 => dupin_cyclid(x, y, z, p),
        17 => ellipsoid(x, y, z, p),
        18 => enneper(x, y, z, p),
        19 => flange_cover(x, y, z, p),
        20 => folium_surface(x, y, z, p),
        21 => folium_surface_2d(x, y, z, p),
        22 => glob(x, y, z, p),
        23 => heart(x, y, z, p),
        24 => helical_torus(x, y, z, p),
        25 => helix1(x, y, z, p),
        26 => helix2(x, y, z, p),
        27 => hex(x, y, false),
        28 => hex(x, y, true),
        29 => hetero_mf(x, y, z, p),
        30 => hunt_surface(x, y, z, p),
        31 => hyperbolic_torus(x, y, z, p),
        32 => isect_ellipsoids(x, y, z, p),
        33 => kampyle_of_eudoxus(x, y, z, p),
        34 => kampyle_of_eudoxus_2d(x, y, z, p),
        35 => klein_bottle(x, y, z, p),
        36 => kummer_surface_v1(x, y, z, p),
        37 => kummer_surface_v2(x, y, z, p),
        38 => lemniscate_of_gerono(x, y, z, p),
        39 => lemniscate_of_gerono_2d(x, y, z, p),
        40 => mesh1(x, y, z, p),
        41 => mitre(x, y, z, p),
        42 => nodal_cubic(y, z, p),
        43 => odd(x, y, z, p),
        44 => ovals_of_cassini(x, y, z, p),
        45 => paraboloid(x, y, z, p),
        46 => parabolic_torus(x, y, z, p),
        // f_ph: the angle from the +y axis.
        47 => (x * x + z * z).sqrt().atan2(y),
        48 => pillow(x, y, z, p),
        49 => piriform(x, y, z, p),
        50 => piriform_2d(x, y, z, p),
        51 => poly4(x, y, z, p),
        52 => polytubes(x, y, z, p),
        53 => quantum(x, y, z),
        54 => quartic_paraboloid(x, y, z, p),
        55 => quartic_saddle(x, y, z, p),
        56 => quartic_cylinder(x, y, z, p),
        // f_r: the distance from the origin.
        57 => (x * x + y * y + z * z).sqrt(),
        58 => ridge(x, y, z, p),
        59 => ridged_mf(x, y, z, p),
        60 => rounded_box(x, y, z, p),
        // f_sphere: a sphere of radius P0.
        61 => -p[0] + (x * x + y * y + z * z).sqrt(),
        62 => spikes(x, y, z, p),
        63 => spikes_2d(x, y, z, p),
        64 => spiral(x, y, z, p),
        65 => steiners_roman(x, y, z, p),
        66 => strophoid(x, y, z, p),
        67 => strophoid_2d(x, y, z, p),
        68 => superellipsoid(x, y, z, p),
        // f_th: the angle about the y axis, from +z towards +x.
        69 => x.atan2(z),
        70 => torus(x, y, z, p),
        71 => torus2(x, y, z, p),
        72 => torus_gumdrop(x, y, z, p),
        73 => umbrella(x, y, z, p),
        74 => witch_of_agnesi(x, y, z, p),
        75 => witch_of_agnesi_2d(x, y, z, p),
        // f_noise3d: solid noise with the scene's generator (the default, 2).
        76 => noise(Vec3::new(x, y, z), 2),
        // f_pattern: no pattern is attached to a bare internal(77), and POV-Ray
        // gives 0 then. (With `function { pattern { ... } }` the caller has to
        // evaluate the pattern itself; this module cannot.)
        77 => 0.0,
        // f_noise_generator: solid noise with generator P0.
        78 => noise_any(Vec3::new(x, y, z), generator(p[0])),
        _ => 0.0,
    }
}

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// C++'s `std::min`: `b` only when it is strictly smaller (NaNs keep `a`).
#[inline]
fn min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// C++'s `std::max`: `b` only when it is strictly larger (NaNs keep `a`).
#[inline]
fn max(a: f64, b: f64) -> f64 {
    if a < b {
        b
    } else {
        a
    }
}

/// The usual field: `strength · r`, limited to [-10, 10].
#[inline]
fn field(strength: f64, r: f64) -> f64 {
    min(10.0, max(strength * r, -10.0))
}

/// The sweep of the `_2d` curves: when `on > 0`, the curve's x becomes the
/// distance from the y axis less `offset`, and (x, y) is turned by `angle`
/// degrees. Returns the new x and y and their squares (the unchanged ones when
/// `on <= 0`).
#[inline]
fn sweep(x: f64, y: f64, z: f64, on: f64, offset: f64, angle: f64) -> (f64, f64, f64, f64) {
    if on > 0.0 {
        let r = (x * x + z * z).sqrt() - offset;
        let th = angle * DEG;
        let (nx, ny) = if th != 0.0 {
            (r * th.cos() - y * th.sin(), r * th.sin() + y * th.cos())
        } else {
            (r, y)
        };
        (nx, ny, nx * nx, ny * ny)
    } else {
        (x, y, x * x, y * y)
    }
}

/// POV-Ray's generator number from a parameter: the integer part's low two bits.
#[inline]
fn generator(v: f64) -> u8 {
    ((v as i32) & 3) as u8
}

/// POV-Ray's `Noise` for generator 0-3: 0 and 1 original, 2 range corrected,
/// 3 Perlin's.
#[inline]
fn noise_any(p: Vec3, g: u8) -> f64 {
    match g {
        2 | 3 => noise(p, g),
        _ => noise(p, 1),
    }
}

/// The cross section of the helices and the spiral: a circle for `shape` 1,
/// a superellipse of exponent `2 / shape` otherwise, a square for 0.
#[inline]
fn section(u: f64, v: f64, shape: f64, outer: f64) -> f64 {
    if shape != 0.0 {
        let e = 2.0 / shape;
        (u.abs().powf(e) + v.abs().powf(e)).powf(outer)
    } else {
        max(u.abs(), v.abs())
    }
}

// ---------------------------------------------------------------------------
// The functions, in POV-Ray's order. `p` holds P0, P1, ...
// ---------------------------------------------------------------------------

/// 0, f_algbr_cyl1: algebraic cylinder 1 (P0 strength, P1 field limit, P2-P4
/// sweep). Its field is negated.
fn algbr_cyl1(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x, _, x2, y2) = sweep(x, y, z, p[2], p[3], p[4]);
    let x = x.abs();
    let r = -(x2 * x - x2 + y2);
    -min(p[1], max(p[0] * r, -p[1]))
}

/// 1, f_algbr_cyl2: algebraic cylinder 2 (as f_algbr_cyl1, field not negated).
fn algbr_cyl2(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, y, x2, y2) = sweep(x, y, z, p[2], p[3], p[4]);
    let r = -(2.0 * x2 * x2 - 3.0 * x2 * y + y2 - 2.0 * y2 * y + y2 * y2);
    min(p[1], max(p[0] * r, -p[1]))
}

/// 2, f_algbr_cyl3: algebraic cylinder 3.
fn algbr_cyl3(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x, y, x2, y2) = sweep(x, y, z, p[2], p[3], p[4]);
    let r = -(x2 * x2 + x2 * y2 - 2.0 * x2 * y - x * y2 + y2);
    min(p[1], max(p[0] * r, -p[1]))
}

/// 3, f_algbr_cyl4: algebraic cylinder 4.
fn algbr_cyl4(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, y, x2, y2) = sweep(x, y, z, p[2], p[3], p[4]);
    let r = -(x2 * x2 + y2 * y2 + 2.0 * x2 * y2 + 3.0 * x2 * y - y2 * y);
    min(p[1], max(p[0] * r, -p[1]))
}

/// 4, f_bicorn: the bicorn swept around y (P0 strength, P1 scale).
fn bicorn(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let s = p[1] * p[1];
    let t = x2 + z2 + 2.0 * p[1] * y - s;
    field(p[0], y2 * (s - (x2 + z2)) - t * t)
}

/// 5, f_bifolia: the bifolium swept around y (P0 strength, P1 scale).
fn bifolia(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, z2) = (x * x, z * z);
    let s = x2 + y * y + z2;
    field(p[0], -(s * s - p[1] * (x2 + z2) * y))
}

/// 6, f_blob: two blob components on the x axis (P0 distance, P1/P3
/// strengths, P2/P4 inverse radii).
fn blob(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (y2, z2) = (y * y, z * z);
    let h = p[0] * 0.5;
    let a = min_one(((x + h) * (x + h) + y2 + z2) * p[2] * p[2]);
    let b = min_one(((x - h) * (x - h) + y2 + z2) * p[4] * p[4]);
    -(p[1] * (1.0 - a) * (1.0 - a) + p[3] * (1.0 - b) * (1.0 - b))
}

/// `v`, but no more than 1.
#[inline]
fn min_one(v: f64) -> f64 {
    if v > 1.0 {
        1.0
    } else {
        v
    }
}

/// 7, f_blob2: two Gaussian blobs (P0 separation, P1 inverse size, P2
/// strength, P3 threshold).
fn blob2(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = (-(x2 + y2 + z2) * p[1]).exp() + (-((x - p[0]) * (x - p[0]) + y2 + z2) * p[1]).exp();
    p[3] - r * p[2]
}

/// 8, f_boy_surface: Boy's surface (P0 strength, P1 scale of the polynomial).
fn boy_surface(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let w = 1.0 - z;
    let q = x2 + y2;
    let r = p[1]
        * (64.0 * w * w * w * z2 * z - 48.0 * w * w * z2 * (3.0 * x2 + 3.0 * y2 + 2.0 * z2)
            + 12.0
                * w
                * z
                * (27.0 * q * q - 24.0 * z2 * q
                    + 36.0 * SQRT_2 * y * z * (y2 - 3.0 * x2)
                    + 4.0 * z2 * z2)
            + (9.0 * x2 + 9.0 * y2 - 2.0 * z2)
                * (-81.0 * q * q - 72.0 * z2 * q
                    + 108.0 * SQRT_2 * x * z * (x2 - 3.0 * y2)
                    + 4.0 * z2 * z2));
    field(p[0], r)
}

/// 9, f_comma: a comma shape (P0 size).
fn comma(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let x = if x == 0.0 && z == 0.0 { 0.0001 } else { x };
    let th = z.atan2(x);
    let q = x + p[0] * 0.25;
    let r = (q * q + z * z).sqrt();
    let d = r - p[0] * 0.75;
    let tail = min(z, (th * 0.5).cos() * p[0] * 0.5 - (d * d + y * y).sqrt());
    let c = x - p[0] * 0.5;
    let head = p[0] * 0.5 - (c * c + z * z + y * y).sqrt();
    -max(tail, head)
}

/// 10, f_cross_ellipsoids: the union (maximum) of three Gaussian ellipsoids
/// along the axes (P0 eccentricity, P1 inverse size, P2 strength, P3
/// threshold).
fn cross_ellipsoids(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = max(
        (-(x2 * p[0] + y2 * p[0] + z2) * p[1]).exp(),
        (-(x2 * p[0] + y2 + z2 * p[0]) * p[1]).exp(),
    );
    let r = max(r, (-(x2 + y2 * p[0] + z2 * p[0]) * p[1]).exp());
    p[3] - r * p[2]
}

/// 11, f_crossed_trough: `x²z² - y` (P0 strength).
fn crossed_trough(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], x * x * z * z - y)
}

/// 12, f_cubic_saddle: `-(x³ - y³ - z)` (P0 strength).
fn cubic_saddle(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], -(x * x * x - y * y * y - z))
}

/// 13, f_cushion: a cushion shaped quartic (P0 strength).
fn cushion(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = z2 * x2 - z2 * z2 - 2.0 * z * x2 + 2.0 * z2 * z + x2
        - z2
        - (x2 - z) * (x2 - z)
        - y2 * y2
        - 2.0 * x2 * y2
        - y2 * z2
        + 2.0 * y2 * z
        + y2;
    field(p[0], r)
}

/// 14, f_devils_curve: the devil's curve surface (P0 strength).
fn devils_curve(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = -(x2 * x2 + 2.0 * x2 * z2 - 0.36 * x2 - y2 * y2 + 0.25 * y2 + z2 * z2);
    field(p[0], r)
}

/// 15, f_devils_curve_2d: the devil's curve in (x, y) (P0 strength, P1/P2
/// x/y factors, P3-P5 sweep).
fn devils_curve_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, _, x2, y2) = sweep(x, y, z, p[3], p[4], p[5]);
    field(p[0], -(x2 * (x2 - p[1] * p[1]) - y2 * (y2 - p[2] * p[2])))
}

/// 16, f_dupin_cyclid: Dupin's cyclid (P0 strength, P1-P5 its constants).
fn dupin_cyclid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r2 = p[5] * p[5];
    let (ph, th) = (p[2] * p[2], p[4] * p[4]);
    let q1 = ph - th - (p[3] + p[1]) * (p[3] + p[1]);
    let q2 = ph - th - (p[3] - p[1]) * (p[3] - p[1]);
    let (q3, q4) = (p[3] * p[3], p[1] * p[1]);
    let r = -(q1 * q2 * (x2 * x2 + y2 * y2 + z2 * z2)
        + 2.0 * (q1 * q2 * (x2 * y2 + x2 * z2 + y2 * z2))
        + 2.0
            * r2
            * ((-th - q3 + ph + q4) * (2.0 * x * p[3] + 2.0 * y * p[4] - r2)
                - 4.0 * p[4] * ph * y)
            * (x2 + y2 + z2)
        + 4.0 * r2 * r2 * (p[3] * x + p[4] * y) * (-r2 + p[4] * y + p[3] * x)
        + 4.0 * r2 * r2 * q4 * y2
        + r2 * r2 * r2 * r2);
    field(p[0], r)
}

/// 17, f_ellipsoid: `sqrt((x·P0)² + (y·P1)² + (z·P2)²)`.
fn ellipsoid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    (x * x * p[0] * p[0] + y * y * p[1] * p[1] + z * z * p[2] * p[2]).sqrt()
}

/// 18, f_enneper: Enneper's surface (P0 strength). |z| below 0.2 is taken as
/// +0.2 in the divisions. In POV-Ray the constants `2/3`, `1/4`, `8/9` and
/// `2/9` of the formula are integer divisions, so those terms vanish; so they
/// do here.
fn enneper(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let zd = if z.abs() < 0.2 { 0.2 } else { z };
    let a = (y2 - x2) / (2.0 * zd) + 2.0 * z2 / 9.0;
    let b = (y2 - x2) / (4.0 * zd);
    field(p[0], -(a * a * a - 6.0 * b * b))
}

/// 19, f_flange_cover: the sum of three Gaussian ellipsoids along the axes
/// (parameters as f_cross_ellipsoids).
fn flange_cover(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = (-(x2 * p[0] + y2 * p[0] + z2) * p[1]).exp()
        + (-(x2 * p[0] + y2 + z2 * p[0]) * p[1]).exp()
        + (-(x2 + y2 * p[0] + z2 * p[0]) * p[1]).exp();
    p[3] - r * p[2]
}

/// 20, f_folium_surface: the folium of Descartes swept around x (P0
/// strength, P1 neck width, P2 divergence).
fn folium_surface(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    field(
        p[0],
        (y2 + z2) * (1.0 + (p[2] - 4.0 * p[1]) * x) + x2 * (1.0 + p[2]),
    )
}

/// 21, f_folium_surface_2d: the folium curve in (x, y) (P0-P2 as
/// f_folium_surface, P3-P5 sweep).
fn folium_surface_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x, _, x2, y2) = sweep(x, y, z, p[3], p[4], p[5]);
    field(
        p[0],
        -(y2 * (1.0 + (p[2] - 4.0 * p[1]) * x) + x2 * (1.0 + p[2])),
    )
}

/// 22, f_glob: a glob shape (P0 strength).
fn glob(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let x2 = x * x;
    field(p[0], 0.5 * x2 * x2 * x + 0.5 * x2 * x2 - (y * y + z * z))
}

/// 23, f_heart: a heart (P0 strength).
fn heart(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let s = 2.0 * x2 + y2 + z2 - 1.0;
    field(p[0], -(s * s * s - 0.1 * x2 * z2 * z - y2 * z2 * z))
}

/// 24, f_helical_torus: a torus wound with helical ridges (P0 major radius,
/// P1 number of winding loops, P2 twistiness, P3 fatness, P4 threshold, P5
/// negative minor radius, P6 inverse bumpiness, P7 perpendicular bumpiness, P8
/// bump dimension, P9 spin of the bumps).
fn helical_torus(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let rad = (x * x + z * z).sqrt();
    let x = if x == 0.0 && z == 0.0 { 0.000001 } else { x };
    let ph = x.atan2(z);
    let tilt = (rad - p[0]).atan2(y);
    let r = ((rad - p[0]) * (rad - p[0]) + y * y).sqrt();
    let mut th = (ph * p[1] + tilt * p[2]) % TAU;
    if th < 0.0 {
        th += TAU;
    }
    let bump = ((th - PI) * p[8]).atan2(r - p[5]);
    let bump = (bump * p[7] + ph * p[9]).cos() * p[3] + p[4];
    let inner = p[4] + p[5] - p[0] - rad;
    let th = th - PI;
    let outer = bump - min(((r - p[5]) * (r - p[5]) + th * th * p[6]).sqrt(), r + p[5]);
    -max(inner, outer)
}

/// 25, f_helix1: a helix of P0 strands about y (P1 frequency, P2 minor
/// radius, P3 major radius, P4 shape, P5 cross section, P6 its rotation in
/// degrees).
fn helix1(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let r = (x * x + z * z).sqrt();
    let x = if x == 0.0 && z == 0.0 { 0.000001 } else { x };
    let mut th = (z.atan2(x) * p[0] + y * p[1] * p[0]) % TAU;
    if th < 0.0 {
        th += TAU;
    }
    let mut v = (th - PI) / p[4] / (p[1] * p[0]);
    let mut u = r - p[3];
    let r2 = if p[5] == 1.0 {
        (u * u + v * v).sqrt()
    } else {
        if p[6] != 0.0 {
            let (c, s) = ((p[6] * DEG).cos(), (p[6] * DEG).sin());
            let nu = u * c - v * s;
            v = u * s + v * c;
            u = nu;
        }
        section(u, v, p[5], p[5] * 0.5)
    };
    -p[2] + min(p[3] + r, r2)
}

/// 26, f_helix2: a helix whose minor radius may exceed its major radius
/// (parameters as f_helix1; P0, P4 and P6 unused).
fn helix2(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let a = y * p[1];
    let (c, s) = (a.cos(), a.sin());
    let dx = x - p[3] * c;
    let dz = z - p[3] * s;
    let u = dx * c + dz * s;
    let v = -dx * s + dz * c;
    if p[5] == 1.0 {
        return (u * u + v * v).sqrt() - p[2];
    }
    section(u, v, p[5], p[5] * 0.5) - p[2]
}

/// 27 and 28, f_hex_x and f_hex_y: distances in a hexagonal tiling of the xy
/// plane (x: to the cell's edges; y: along them). P0 unused.
fn hex(x: f64, y: f64, want_y: bool) -> f64 {
    let s3 = 3.0f64.sqrt();
    let mut x1 = (x.abs() % s3 - s3 / 2.0).abs();
    let mut y1 = (y.abs() % 3.0 - 1.5).abs();
    let x2 = s3 / 2.0 - x1;
    let y2 = 1.5 - y1;
    if x1 * x1 + y1 * y1 > x2 * x2 + y2 * y2 {
        x1 = x2;
        y1 = y2;
    }
    let below = y1.atan2(x1) < PI / 6.0;
    match (want_y, below) {
        (false, true) => x1,
        (false, false) => (PI / 3.0).cos() * x1 + (PI / 3.0).sin() * y1,
        (true, true) => y1,
        (true, false) => (-(PI / 3.0).sin() * x1 + (PI / 3.0).cos() * y1).abs(),
    }
}

/// 29, f_hetero_mf: heterogeneous multifractal noise (P0 H, P1 lacunarity,
/// P2 octaves, P3 offset, P4 T, P5 noise generator).
fn hetero_mf(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let g = generator(p[5]);
    let mut v = Vec3::new(x, y, z);
    let mut signal = (noise_any(v, g) * 2.0 - 1.0) + p[3];
    v *= p[1];
    let step = p[1].powf(-p[0]);
    let mut amp = step;
    let mut i = 1;
    // At most 10^4 octaves (POV-Ray's i32 counter would loop for ever past 2^31).
    while f64::from(i) < p[2].min(1e4) {
        let mut inc = ((noise_any(v, g) * 2.0 - 1.0) + p[3]) * amp;
        for _ in 0..(p[4] as i32).clamp(0, 1000) {
            inc *= signal;
        }
        signal += inc;
        v *= p[1];
        amp *= step;
        i += 1;
    }
    let rem = p[2] - f64::from(p[2] as i32);
    if rem != 0.0 {
        let inc = ((noise_any(v, g) * 2.0 - 1.0) + p[3]) * amp;
        signal += rem * inc * signal;
    }
    signal
}

/// 30, f_hunt_surface: Hunt's surface (P0 strength).
fn hunt_surface(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let s = x2 + y2 + z2 - 13.0;
    let t = 3.0 * x2 + y2 - 4.0 * z2 - 12.0;
    field(p[0], -(4.0 * s * s * s + 27.0 * t * t))
}

/// 31, f_hyperbolic_torus: the hyperbolic torus (P0 strength, P1 major and P2
/// minor radius).
fn hyperbolic_torus(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let (ph, th) = (p[1] * p[1], p[2] * p[2]);
    let r = -(x2 * x2 + 2.0 * x2 * y2 - 2.0 * x2 * z2 - 2.0 * (ph + th) * x2 + y2 * y2
        - 2.0 * y2 * z2
        + 2.0 * (ph - th) * y2
        + z2 * z2
        + 2.0 * (ph + th) * z2
        + (ph - th) * (ph - th));
    field(p[0], r)
}

/// 32, f_isect_ellipsoids: the intersection (minimum) of three Gaussian
/// ellipsoids (parameters as f_cross_ellipsoids).
fn isect_ellipsoids(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = min(
        (-(x2 * p[0] + y2 * p[0] + z2) * p[1]).exp(),
        (-(x2 * p[0] + y2 + z2 * p[0]) * p[1]).exp(),
    );
    let r = min(r, (-(x2 + y2 * p[0] + z2 * p[0]) * p[1]).exp());
    p[3] - r * p[2]
}

/// 33, f_kampyle_of_eudoxus: the kampyle swept around x (P0 strength, P1 dimple,
/// P2 closeness).
fn kampyle_of_eudoxus(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let x2 = x * x;
    let r = -((y * y + z * z) - p[2] * p[2] * x2 * x2 + p[2] * p[2] * p[1] * p[1] * x2);
    field(p[0], r)
}

/// 34, f_kampyle_of_eudoxus_2d: the kampyle curve in (x, y) (P0-P2 as
/// f_kampyle_of_eudoxus, P3-P5 sweep). POV-Ray's last term has `P1·P2`
/// where the 3D version has `P1²`; kept.
fn kampyle_of_eudoxus_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, _, x2, y2) = sweep(x, y, z, p[3], p[4], p[5]);
    let r = -(y2 - p[2] * p[2] * x2 * x2 + p[2] * p[2] * p[1] * p[2] * x2);
    field(p[0], r)
}

/// 35, f_klein_bottle: the figure-8 Klein bottle (P0 strength).
fn klein_bottle(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let a = x2 + y2 + z2 + 2.0 * y - 1.0;
    let b = x2 + y2 + z2 - 2.0 * y - 1.0;
    field(p[0], -(a * (b * b - 8.0 * z2) + 16.0 * x * z * b))
}

/// 36, f_kummer_surface_v1: Kummer's surface, first version (P0 strength).
fn kummer_surface_v1(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = -(x2 * x2 + y2 * y2 + z2 * z2 - x2 - y2 - z2 - x2 * y2 - x2 * z2 - y2 * z2 + 1.0);
    field(p[0], r)
}

/// 37, f_kummer_surface_v2: Kummer's surface, second version (P0 strength,
/// P1-P3 its coefficients).
fn kummer_surface_v2(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = -(x2 * x2
        + y2 * y2
        + z2 * z2
        + p[1] * (x2 + y2 + z2)
        + p[2] * (x2 * y2 + x2 * z2 + y2 * z2)
        + p[3] * x * y * z
        - 1.0);
    field(p[0], r)
}

/// 38, f_lemniscate_of_gerono: the lemniscate swept around x (P0 strength).
fn lemniscate_of_gerono(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    field(p[0], -(x2 * x2 - x2 + y2 + z2))
}

/// 39, f_lemniscate_of_gerono_2d: the lemniscate curve in (x, y) (P0
/// strength, P1 size, P2 aspect, P3-P5 sweep).
fn lemniscate_of_gerono_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, _, x2, y2) = sweep(x, y, z, p[3], p[4], p[5]);
    field(
        p[0],
        -(y2 - p[2] * p[2] * p[1] * p[1] * x2 + p[2] * p[2] * x2 * x2),
    )
}

/// 40, f_mesh1: a woven mesh of threads along x and z (P0/P1 spacings, P2
/// relative thickness, P3 amplitude of the weave, P4 relative thickness).
fn mesh1(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let th = PI / p[0];
    let ph = PI / p[1];
    // |distance from the middle of a period| along one axis, scaled.
    let fold = |v: f64, half: f64| {
        let mut r = v % (half * 2.0);
        if r < 0.0 {
            r += half * 2.0;
        }
        (r - half).abs() * p[2]
    };
    let thread = |across: f64, up: f64| -(up * up + across * across).sqrt();
    let r = fold(x, p[0]);
    let r2 = (y - (z * ph).cos() * p[3]) * p[4];
    let mut t = thread(r, r2);
    let r = fold(x - p[0], p[0]);
    let r2 = (y + (z * ph).cos() * p[3]) * p[4];
    t = max(thread(r, r2), t);
    let r = fold(z, p[1]);
    let r2 = (y + (x * th).cos() * p[3]) * p[4];
    t = max(thread(r, r2), t);
    let r = fold(z - p[1], p[1]);
    let r2 = (y - (x * th).cos() * p[3]) * p[4];
    -max(thread(r, r2), t)
}

/// 41, f_mitre: the mitre surface (P0 strength).
fn mitre(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    field(p[0], -(4.0 * x2 * (x2 + y2 + z2) - y2 * (1.0 - y2 - z2)))
}

/// 42, f_nodal_cubic: the nodal cubic, a cylinder along x (P0 strength).
fn nodal_cubic(y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], -(y * y * y + z * z * z - 6.0 * y * z))
}

/// 43, f_odd: the "odd" quartic (P0 strength); f_cushion with one product
/// in another order.
fn odd(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = z2 * x2 - z2 * z2 - 2.0 * z * x2 + 2.0 * z2 * z + x2
        - z2
        - (x2 - z) * (x2 - z)
        - y2 * y2
        - 2.0 * y2 * x2
        - y2 * z2
        + 2.0 * y2 * z
        + y2;
    field(p[0], r)
}

/// 44, f_ovals_of_cassini: the ovals of Cassini swept around y (P0 strength,
/// P1 distance of the foci, P2 product of the distances, P3 exponent factor).
fn ovals_of_cassini(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let s = x2 + y2 + z2 + p[1] * p[1];
    field(
        p[0],
        -(s * s - p[3] * p[1] * p[1] * (x2 + z2) - p[2] * p[2]),
    )
}

/// 45, f_paraboloid: `-(x² - y + z²)` (P0 strength).
fn paraboloid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], -(x * x - y + z * z))
}

/// 46, f_parabolic_torus: the parabolic torus (P0 strength, P1 major and P2
/// minor radius).
fn parabolic_torus(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let (ph, th) = (p[1] * p[1], p[2] * p[2]);
    let r = -(x2 * x2 + 2.0 * x2 * y2 - 2.0 * x2 * z - (ph + th) * x2 + y2 * y2 - 2.0 * y2 * z
        + (ph - th) * y2
        + z2
        + (ph + th) * z
        + (ph - th) * (ph - th));
    field(p[0], r)
}

/// 48, f_pillow: a pillow (P0 strength).
fn pillow(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    field(p[0], x2 * x2 + y2 * y2 + z2 * z2 - (x2 + y2 + z2))
}

/// 49, f_piriform: the piriform (pear) swept around x (P0 strength); its
/// field is negated.
fn piriform(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let x2 = x * x;
    -field(p[0], -((x2 * x2 - x2 * x) + y * y + z * z))
}

/// 50, f_piriform_2d: the piriform curve in (x, y) (P0 strength, P1/P2 cubic
/// and quartic factors, P3 scale, P4-P6 sweep).
fn piriform_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x, y, x2, _) = sweep(x, y, z, p[4], p[5], p[6]);
    let r = -(y * y - p[1] * p[3] * p[3] * x2 * x - p[2] * p[3] * p[3] * x2 * x2);
    field(p[0], r)
}

/// 51, f_poly4: a surface of revolution about y whose radius is a quartic in
/// y (P0-P4 its coefficients, the radius no less than -5).
fn poly4(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let y2 = y * y;
    let mut radius = p[0] + p[1] * y + p[2] * y2 + p[3] * y2 * y + p[4] * y2 * y2;
    if radius < -5.0 {
        radius = -5.0;
    }
    -radius + (x * x + z * z).sqrt()
}

/// 52, f_polytubes: P0 tubes around y whose distance from the axis is a
/// quartic in y (P1-P5 its coefficients).
fn polytubes(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let y2 = y * y;
    let radius = p[1] + p[2] * y + p[3] * y2 + p[4] * y2 * y + p[5] * y2 * y2;
    let mut r = -10000.0;
    for i in 0..(p[0] as i32).clamp(0, 10_000) {
        let a = 2.0 * PI / p[0] * f64::from(i);
        let dx = x - radius * a.sin();
        let dz = z - radius * a.cos();
        r = max(r, -(dx * dx + dz * dz).sqrt());
    }
    -r
}

/// 53, f_quantum: a hydrogen-like orbital (P0 unused).
fn quantum(x: f64, y: f64, z: f64) -> f64 {
    let x = if x == 0.0 && z == 0.0 { 1e-6 } else { x };
    let r = (x * x + z * z).sqrt();
    let c = r.atan2(y).cos();
    let r = (r * r + y * y).sqrt() * 2.0;
    let t = r * r * (-r * 0.33333333).exp() * (3.0 * c * c - 1.0);
    (t * t - 12.0) * (-0.1)
}

/// 54, f_quartic_paraboloid: `-(x⁴ + z⁴ - y)` (P0 strength).
fn quartic_paraboloid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, z2) = (x * x, z * z);
    field(p[0], -(x2 * x2 + z2 * z2 - y))
}

/// 55, f_quartic_saddle: `-(x⁴ - z⁴ - y)` (P0 strength).
fn quartic_saddle(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, z2) = (x * x, z * z);
    field(p[0], -(x2 * x2 - z2 * z2 - y))
}

/// 56, f_quartic_cylinder: a cylinder along y that bulges at y = 0 (P0
/// strength, P1 diameter of the bulge, P2 its width).
fn quartic_cylinder(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, z2) = (x * x, z * z);
    let r = -((x2 + z2) * y * y + p[2] * p[2] * (x2 + z2) - p[2] * p[2] * p[1] * p[1]);
    field(p[0], r)
}

/// 58, f_ridge: ridged noise: octaves of `|noise - P4|`, normalised (P0
/// lambda, P1 octaves, P2 omega, P3 offset, P4 ridge, P5 noise generator).
fn ridge(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let g = generator(p[5]);
    let e = Vec3::new(x, y, z);
    let (lambda, omega, off, ridge) = (p[0], p[2], p[3], p[4]);
    let octaves = p[1] as i32;
    let rscale = 1.0 / max(ridge, 1.0 - ridge);
    let scale = 1.0 / max(off, 1.0 - off);
    let resid = p[1] - f64::from(octaves);
    let at = |q: Vec3| (noise_any(q, g) - ridge).abs() * rscale;
    let mut value = at(e) - off;
    let mut tot = 1.0;
    let (mut l, mut o) = (lambda, omega);
    for _ in 2..=octaves.min(10_000) {
        value += o * (at(e * l) - off);
        tot += o;
        l *= lambda;
        o *= omega;
    }
    if resid != 0.0 {
        value += o * (at(e * l) - off) * resid;
        tot += o * resid;
    }
    value * scale / tot
}

/// 59, f_ridged_mf: ridged multifractal noise (P0 H, P1 lacunarity, P2
/// octaves, P3 offset, P4 gain, P5 noise generator).
///
/// POV-Ray computes the octave weights `(P1^i)^-P0` once per declared function,
/// on its first call, and keeps them; this computes them on every call, which
/// is the same for a function always called with the same P0-P2.
fn ridged_mf(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let g = generator(p[5]);
    let mut v = Vec3::new(x, y, z);
    let ridged = |q: Vec3| {
        let s = p[3] - (noise_any(q, g) * 2.0 - 1.0).abs();
        s * s
    };
    let mut signal = ridged(v);
    let mut result = signal;
    let mut freq = 1.0;
    let mut i = 1;
    // At most 10^4 octaves (POV-Ray's i32 counter would loop for ever past 2^31).
    while f64::from(i) < p[2].min(1e4) {
        freq *= p[1];
        v *= p[1];
        let weight = (signal * p[4]).clamp(0.0, 1.0);
        signal = ridged(v) * weight;
        result += signal * freq.powf(-p[0]);
        i += 1;
    }
    result
}

/// 60, f_rounded_box: a box with rounded edges (P0 radius of the rounding,
/// P1-P3 half sizes).
fn rounded_box(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    // The distance outside the slab [-(P - P0), P - P0] along one axis.
    let out = |v: f64, half: f64| {
        let hi = half - p[0];
        let above = if v < hi { 0.0 } else { v - hi };
        let lo = p[0] - half;
        let below = if v > lo { 0.0 } else { lo - v };
        max(below, above)
    };
    let (dx, dy, dz) = (out(x, p[1]), out(y, p[2]), out(z, p[3]));
    -p[0] + (dx * dx + dy * dy + dz * dz).sqrt() - 1e-6
}

/// 62, f_spikes: spikes along the axes: a Gaussian ball less three Gaussian
/// ellipsoids (P0 spikiness, P1 hollowness, P2 size, P3 roundness, P4 fatness).
fn spikes(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = (-(x2 + y2 + z2) * p[3]).exp() * p[4]
        - (-(x2 * p[0] + y2 * p[0] + z2) * p[1]).exp()
        - (-(x2 * p[0] + y2 + z2 * p[0]) * p[1]).exp()
        - (-(x2 + y2 * p[0] + z2 * p[0]) * p[1]).exp();
    -r * p[2]
}

/// 63, f_spikes_2d: a height field of damped cosine spikes over xz (P0
/// height, P1/P2 x/z frequencies, P3 damping).
fn spikes_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    -(p[0] * (p[1] * x).cos() * (p[2] * z).cos() * (-p[3] * (x * x + z * z)).exp() - y)
}

/// 64, f_spiral: a flat spiral about y (P0 distance between turns, P1
/// thickness, P2 outer radius, P3/P4 unused, P5 cross section).
fn spiral(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let r = (x * x + z * z).sqrt();
    let x = if x == 0.0 && z == 0.0 { 0.000001 } else { x };
    let th = z.atan2(x);
    let r = r + p[0] * th / TAU;
    let d = r % p[0] - p[0] * 0.5;
    let d = if p[5] == 1.0 {
        (d * d + y * y).sqrt()
    } else if p[5] != 0.0 {
        section(d, y, p[5], 1.0 / (2.0 / p[5]))
    } else {
        max(d.abs(), y.abs())
    };
    let r = (x * x + y * y + z * z).sqrt();
    -min(p[2] - r, p[1] - min(d, r))
}

/// 65, f_steiners_roman: Steiner's Roman surface (P0 strength).
fn steiners_roman(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    field(p[0], -(x2 * y2 + x2 * z2 + y2 * z2 + x * y * z))
}

/// 66, f_strophoid: the strophoid swept around x (P0 strength, P1 size of
/// the bulb, P2 sharpness, P3 flatness).
fn strophoid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let x2 = x * x;
    let s = p[3] * p[3];
    field(
        p[0],
        -((p[2] - x) * (y * y + z * z) - s * p[1] * x2 - s * x2 * x),
    )
}

/// 67, f_strophoid_2d: the strophoid curve in (x, y) (P0-P3 as f_strophoid,
/// P4-P6 sweep).
fn strophoid_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x, _, x2, y2) = sweep(x, y, z, p[4], p[5], p[6]);
    let s = p[3] * p[3];
    field(p[0], -((p[2] - x) * y2 - s * p[1] * x2 - s * x2 * x))
}

/// 68, f_superellipsoid: 1 less the superellipsoid function (P0 east-west
/// exponent e, P1 north-south exponent n).
fn superellipsoid(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let e = 2.0 / p[0];
    let n = 1.0 / p[1];
    1.0 - ((x.abs().powf(e) + y.abs().powf(e)).powf(p[0] * n) + z.abs().powf(2.0 * n))
        .powf(p[1] * 0.5)
}

/// 70, f_torus: a torus about y (P0 major, P1 minor radius).
fn torus(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let d = (x * x + z * z).sqrt() - p[0];
    -p[1] + (d * d + y * y).sqrt()
}

/// 71, f_torus2: the torus as a quartic polynomial (P0 strength, P1 major
/// and P2 minor radius).
fn torus2(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let (ph, th) = (p[1] * p[1], p[2] * p[2]);
    let r = -(x2 * x2 + y2 * y2 + z2 * z2 + 2.0 * x2 * y2 + 2.0 * x2 * z2 + 2.0 * y2 * z2
        - 2.0 * (ph + th) * x2
        + 2.0 * (ph - th) * y2
        - 2.0 * (ph + th) * z2
        + (ph - th) * (ph - th));
    field(p[0], r)
}

/// 72, f_torus_gumdrop: the gumdrop torus (P0 strength).
fn torus_gumdrop(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (x2, y2, z2) = (x * x, y * y, z * z);
    let r = -(4.0 * (x2 * x2 + (y2 + z2) * (y2 + z2)) + 17.0 * x2 * (y2 + z2)
        - 20.0 * (x2 + y2 + z2)
        + 17.0);
    field(p[0], r)
}

/// 73, f_umbrella: Whitney's umbrella `-(x² - yz²)` (P0 strength).
fn umbrella(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], -(x * x - y * z * z))
}

/// 74, f_witch_of_agnesi: the witch of Agnesi swept around y (P0 strength,
/// P1 width).
fn witch_of_agnesi(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    field(p[0], -(p[1] * (y - 1.0) + (x * x + z * z) * y))
}

/// 75, f_witch_of_agnesi_2d: the witch curve in (x, y) (P0 strength, P1
/// width, P2 height, P3-P5 sweep).
fn witch_of_agnesi_2d(x: f64, y: f64, z: f64, p: &[f64]) -> f64 {
    let (_, y, x2, _) = sweep(x, y, z, p[3], p[4], p[5]);
    field(p[0], -(p[1] * p[1] * y + x2 * y - p[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names `functions.inc` gives the internal functions, by number
    /// (`f_pattern`, 77, is not in it: POV-Ray uses it for `function { pattern
    /// { ... } }`).
    #[rustfmt::skip]
    const NAMES: [&str; 79] = [
        "f_algbr_cyl1", "f_algbr_cyl2", "f_algbr_cyl3", "f_algbr_cyl4", "f_bicorn",
        "f_bifolia", "f_blob", "f_blob2", "f_boy_surface", "f_comma", "f_cross_ellipsoids",
        "f_crossed_trough", "f_cubic_saddle", "f_cushion", "f_devils_curve",
        "f_devils_curve_2d", "f_dupin_cyclid", "f_ellipsoid", "f_enneper", "f_flange_cover",
        "f_folium_surface", "f_folium_surface_2d", "f_glob", "f_heart", "f_helical_torus",
        "f_helix1", "f_helix2", "f_hex_x", "f_hex_y", "f_hetero_mf", "f_hunt_surface",
        "f_hyperbolic_torus", "f_isect_ellipsoids", "f_kampyle_of_eudoxus",
        "f_kampyle_of_eudoxus_2d", "f_klein_bottle", "f_kummer_surface_v1",
        "f_kummer_surface_v2", "f_lemniscate_of_gerono", "f_lemniscate_of_gerono_2d",
        "f_mesh1", "f_mitre", "f_nodal_cubic", "f_odd", "f_ovals_of_cassini", "f_paraboloid",
        "f_parabolic_torus", "f_ph", "f_pillow", "f_piriform", "f_piriform_2d", "f_poly4",
        "f_polytubes", "f_quantum", "f_quartic_paraboloid", "f_quartic_saddle",
        "f_quartic_cylinder", "f_r", "f_ridge", "f_ridged_mf", "f_rounded_box", "f_sphere",
        "f_spikes", "f_spikes_2d", "f_spiral", "f_steiners_roman", "f_strophoid",
        "f_strophoid_2d", "f_superellipsoid", "f_th", "f_torus", "f_torus2", "f_torus_gumdrop",
        "f_umbrella", "f_witch_of_agnesi", "f_witch_of_agnesi_2d", "f_noise3d", "f_pattern",
        "f_noise_generator",
    ];

    /// `(id, [x, y, z, P0, ...], value)`, the values printed by POV-Ray 3.7.0.10
    /// (Debian's build, x86-64) with `#debug` at parse time, 20 decimals each
    /// (kept here as the nearest `f64`, written shortest), from the script that [`pov_script`] writes (one line per row):
    ///
    /// ```text
    /// #version 3.7;
    /// #include "functions.inc"
    /// #debug concat("0 ", str(f_algbr_cyl1(0.3, -0.7, 1.1, 0.7, 5, 0, 0, 0), 0, 20), "\n")
    /// ...
    /// #declare F244 = function { internal(59) }
    /// #debug concat("59 ", str(F244(0.3, -0.7, 1.1, 0.5, 2, 6, 1, 2, 2), 0, 20), "\n")
    /// ...
    /// ```
    ///
    /// (f_ridged_mf keeps the octave weights of its first call in each declared
    /// function, so each of its rows declares a function of its own, as does
    /// f_pattern, which functions.inc does not name.) To regenerate: `cargo test
    /// -p luz-render --lib func_internal::tests::print_pov_script -- --ignored
    /// --nocapture`, save the lines between the markers as `x.pov`, run
    /// `povray +Ix.pov -D +W8 +H8 -O/dev/null +L/usr/share/povray-3.7/include`
    /// and read the `id value` lines from its standard error, in order.
    #[rustfmt::skip]
    const REFERENCE: &[(usize, &[f64], f64)] = &[
        (0, &[0.3, -0.7, 1.1, 0.7, 5.0, 0.0, 0.0, 0.0], 0.29889999999999994),
        (0, &[-1.25, 0.4, 0.65, 1.3, 8.0, 1.0, 0.3, 0.0], 0.3820833905581332),
        (0, &[0.8, 1.3, -0.45, 0.4, 6.0, 1.0, -0.2, 30.0], 1.1077813410591064),
        (0, &[-0.35, -0.9, -1.6, 0.3, 4.0, 1.0, 0.5, -75.0], 0.49012036050377306),
        (1, &[0.3, -0.7, 1.1, 0.7, 5.0, 0.0, 0.0, 0.0], -1.1349099999999996),
        (1, &[-1.25, 0.4, 0.65, 1.3, 8.0, 1.0, 0.3, 0.0], -2.0879752473633446),
        (1, &[0.8, 1.3, -0.45, 0.4, 6.0, 1.0, -0.2, 30.0], -0.3360001667562408),
        (1, &[-0.35, -0.9, -1.6, 0.3, 4.0, 1.0, 0.5, -75.0], -3.356238317592783),
        (2, &[0.3, -0.7, 1.1, 0.7, 5.0, 0.0, 0.0, 0.0], -0.36484),
        (2, &[-1.25, 0.4, 0.65, 1.3, 8.0, 1.0, 0.3, 0.0], -0.9199540541139295),
        (2, &[0.8, 1.3, -0.45, 0.4, 6.0, 1.0, -0.2, 30.0], -0.7568041693503134),
        (2, &[-0.35, -0.9, -1.6, 0.3, 4.0, 1.0, 0.5, -75.0], -1.3109653507854198),
        (3, &[0.3, -0.7, 1.1, 0.7, 5.0, 0.0, 0.0, 0.0], -0.34327999999999986),
        (3, &[-1.25, 0.4, 0.65, 1.3, 8.0, 1.0, 0.3, 0.0], -4.345570120077488),
        (3, &[0.8, 1.3, -0.45, 0.4, 6.0, 1.0, -0.2, 30.0], -1.7483461258193889),
        (3, &[-0.35, -0.9, -1.6, 0.3, 4.0, 1.0, 0.5, -75.0], -1.6417331959028985),
        (1, &[-0.35, -0.9, -1.6, 2.1, 4.0, 1.0, 0.5, -75.0], -4.0),
        (4, &[0.3, -0.7, 1.1, 0.5, 1.2], -1.6218999999999992),
        (4, &[-1.25, 0.4, 0.65, 0.8, 0.7], -3.569780000000001),
        (4, &[0.8, 1.3, -0.45, 1.1, 1.5], -4.217269375000004),
        (4, &[-0.35, -0.9, -1.6, 0.3, 0.9], -0.4741443750000002),
        (5, &[0.3, -0.7, 1.1, 0.5, 3.0], -2.9670500000000004),
        (5, &[-1.25, 0.4, 0.65, 0.8, 2.0], -2.4104200000000002),
        (5, &[0.8, 1.3, -0.45, 1.1, 4.5], -1.633424375),
        (5, &[-0.35, -0.9, -1.6, 0.3, 1.5], -4.745679375000001),
        (6, &[0.3, -0.7, 1.1, 1.0, 1.0, 0.4, 0.6, 0.5], -0.5829103599999998),
        (6, &[-1.25, 0.4, 0.65, 0.5, 1.5, 0.6, 1.1, 0.7], -0.27773713499999986),
        (6, &[0.8, 1.3, -0.45, 1.6, 0.9, 0.5, 1.3, 0.4], -0.6319141919999999),
        (6, &[-0.35, -0.9, -1.6, 0.8, 2.0, 0.45, 0.5, 0.55], -0.20106518445312488),
        (7, &[0.3, -0.7, 1.1, 0.5, 1.5, 1.0, 0.5], 0.3582442622406248),
        (7, &[-1.25, 0.4, 0.65, 1.0, 0.8, 2.0, 0.3], -0.08143302787191353),
        (7, &[0.8, 1.3, -0.45, -0.7, 0.6, 1.2, 0.9], 0.5374737931343769),
        (7, &[-0.35, -0.9, -1.6, 1.4, 0.4, 0.8, 0.2], -0.05891531878698436),
        (8, &[0.3, -0.7, 1.1, 0.01, 1.0], -3.8473978696135887),
        (8, &[-1.25, 0.4, 0.65, 0.002, 0.5], -6.2540133384538),
        (8, &[0.8, 1.3, -0.45, 0.0015, 0.3], -2.7054649937794704),
        (8, &[-0.35, -0.9, -1.6, 0.0002, 1.0], -2.755471729723406),
        (9, &[0.3, -0.7, 1.1, 1.0], 0.45131851700972336),
        (9, &[-1.25, 0.4, 0.65, 2.2], 0.5404568222185856),
        (9, &[0.8, 1.3, -0.45, 0.7], 1.0725300791002659),
        (9, &[-0.35, -0.9, -1.6, 1.6], 1.366217902243447),
        (10, &[0.3, -0.7, 1.1, 2.0, 1.5, 1.0, 0.5], 0.4714186250837188),
        (10, &[-1.25, 0.4, 0.65, 3.0, 0.8, 2.0, 0.2], 0.05841468623354942),
        (10, &[0.8, 1.3, -0.45, 1.5, 0.6, 1.2, 0.9], 0.6960597954807054),
        (10, &[-0.35, -0.9, -1.6, 4.0, 0.3, 0.7, 0.1], -0.006067993336447086),
        (11, &[0.3, -0.7, 1.1, 1.0], 0.8089),
        (11, &[-1.25, 0.4, 0.65, 0.7], 0.18210937499999996),
        (11, &[0.8, 1.3, -0.45, 2.5], -2.9259999999999997),
        (11, &[-0.35, -0.9, -1.6, 0.4], 0.48544000000000004),
        (12, &[0.3, -0.7, 1.1, 1.0], 0.7300000000000002),
        (12, &[-1.25, 0.4, 0.65, 0.7], 1.8669874999999998),
        (12, &[0.8, 1.3, -0.45, 2.5], 3.0875000000000012),
        (12, &[-0.35, -0.9, -1.6, 0.4], -0.9144500000000001),
        (13, &[0.3, -0.7, 1.1, 1.0], -0.3844999999999999),
        (13, &[-1.25, 0.4, 0.65, 0.7], -0.6427443749999998),
        (13, &[0.8, 1.3, -0.45, 1.2], -6.552937500000001),
        (13, &[-0.35, -0.9, -1.6, 0.4], -9.661862500000003),
        (14, &[0.3, -0.7, 1.1, 1.0], -1.5400000000000005),
        (14, &[-1.25, 0.4, 0.65, 0.7], -2.3744875),
        (14, &[0.8, 1.3, -0.45, 2.5], 4.885484375000001),
        (14, &[-0.35, -0.9, -1.6, 0.4], -2.6792425000000013),
        (15, &[0.3, -0.7, 1.1, 1.0, 0.6, 0.5, 0.0, 0.0, 0.0], 0.14189999999999997),
        (15, &[-1.25, 0.4, 0.65, 0.7, 1.2, 0.8, 1.0, 0.3, 0.0], 0.12729279910636337),
        (15, &[0.8, 1.3, -0.45, 0.5, 0.9, 1.1, 1.0, -0.4, 40.0], 3.72516027520738),
        (15, &[-0.35, -0.9, -1.6, 0.9, 0.3, 0.2, 1.0, 0.2, -120.0], -4.017156757217926),
        (16, &[0.3, -0.7, 1.1, 0.1, 0.4, 0.9, 0.5, 0.3, 0.6], -0.03529268099999998),
        (16, &[-1.25, 0.4, 0.65, 0.05, 0.5, 1.0, 0.2, 0.4, 0.7], 0.07351026987499996),
        (16, &[0.8, 1.3, -0.45, 0.08, 0.3, 0.7, 0.4, 0.2, 0.5], 0.0184407272),
        (16, &[-0.35, -0.9, -1.6, 0.02, 0.6, 1.1, 0.3, 0.5, 0.8], -0.06875867461250008),
        (17, &[0.3, -0.7, 1.1, 1.0, 1.0, 1.0], 1.3379088160259651),
        (17, &[-1.25, 0.4, 0.65, 0.5, 2.0, 1.5], 1.4075688260259247),
        (17, &[0.8, 1.3, -0.45, 2.5, 0.7, 0.3], 2.2014370306688313),
        (17, &[-0.35, -0.9, -1.6, 1.2, 0.4, 0.9], 1.5425952158618932),
        (18, &[0.3, -0.7, 1.1, 0.1], -0.004196844387967011),
        (18, &[-1.25, 0.4, 0.65, 0.05], 0.1350705389039518),
        (18, &[0.8, 1.3, -0.45, 0.2], 0.6905752009259261),
        (18, &[-0.35, -0.9, -1.6, 0.5], 0.01242895966607814),
        (18, &[0.6, 0.9, 0.1, 0.05], 0.023307759867969846),
        (19, &[0.3, -0.7, 1.1, 2.0, 1.5, 1.0, 0.5], 0.45638569356154884),
        (19, &[-1.25, 0.4, 0.65, 3.0, 0.8, 2.0, 0.2], 0.02055300871145821),
        (19, &[0.8, 1.3, -0.45, 1.5, 0.6, 1.2, 0.9], 0.4166999295248982),
        (19, &[-0.35, -0.9, -1.6, 4.0, 0.3, 0.7, 0.1], -0.03985122192007709),
        (20, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0], 1.3699999999999999),
        (20, &[-1.25, 0.4, 0.65, 0.7, 0.2, 2.0], 3.077375),
        (20, &[0.8, 1.3, -0.45, 0.5, 1.0, 0.3], -1.4386500000000002),
        (20, &[-0.35, -0.9, -1.6, 0.9, 0.4, -0.5], 5.317380000000001),
        (21, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0, 0.0, 0.0, 0.0], -0.5229999999999999),
        (21, &[-1.25, 0.4, 0.65, 0.7, 0.2, 2.0, 1.0, 0.3, 0.0], -2.843321844426179),
        (21, &[0.8, 1.3, -0.45, 0.5, 1.0, 0.3, 1.0, -0.4, 40.0], -0.6250339050516752),
        (21, &[-0.35, -0.9, -1.6, 0.9, 0.4, -0.5, 1.0, 0.2, -120.0], -3.3700813924129114),
        (22, &[0.3, -0.7, 1.1, 1.0], -1.694735),
        (22, &[-1.25, 0.4, 0.65, 0.7], -0.621373046875),
        (22, &[0.8, 1.3, -0.45, 2.5], -3.80965),
        (22, &[-0.35, -0.9, -1.6, 0.4], -1.3460491875000002),
        (23, &[0.3, -0.7, 1.1, 1.0], -0.01730300000000029),
        (23, &[-1.25, 0.4, 0.65, 0.3], -5.9281892671875),
        (23, &[0.8, 1.3, -0.45, 0.5], -5.2067518515625055),
        (23, &[-0.35, -0.9, -1.6, 0.4], -8.499957750000002),
        (24, &[0.3, -0.7, 1.1, 1.0, 8.0, 3.0, 0.5, 0.15, -0.3, 2.0, 1.5, 0.4, 2.0], 0.15448602719455395),
        (24, &[-1.25, 0.4, 0.65, 0.8, 5.0, 2.0, 0.3, 0.1, -0.2, 1.5, 2.0, 0.5, 1.0], 0.392054758227134),
        (24, &[0.8, 1.3, -0.45, 1.2, 6.0, 1.5, 0.4, 0.2, -0.25, 1.2, 1.0, 0.3, 3.0], 0.5197482321233904),
        (24, &[-0.35, -0.9, -1.6, 0.9, 10.0, 4.0, 0.6, 0.12, -0.35, 2.5, 3.0, 0.6, 0.5], 0.3246304954059955),
        (24, &[0.0, 0.5, 0.0, 1.0, 8.0, 3.0, 0.5, 0.15, -0.3, 2.0, 1.5, 0.4, 2.0], 1.15),
        (25, &[0.3, -0.7, 1.1, 2.0, 3.0, 0.2, 0.8, 1.0, 1.0, 0.0], 0.2272166938404968),
        (25, &[-1.25, 0.4, 0.65, 1.0, 2.0, 0.15, 1.0, 0.7, 0.5, 30.0], 0.26477179596988343),
        (25, &[0.8, 1.3, -0.45, 3.0, 1.5, 0.25, 0.6, 1.3, 2.0, 0.0], 0.2680897765048884),
        (25, &[-0.35, -0.9, -1.6, 2.0, 2.5, 0.3, 1.2, 0.9, 0.0, 45.0], 0.22211548768727646),
        (26, &[0.3, -0.7, 1.1, 0.0, 3.0, 0.2, 0.8, 0.0, 1.0, 0.0], 1.7239476644415122),
        (26, &[-1.25, 0.4, 0.65, 0.0, 2.0, 0.15, 1.0, 0.0, 0.5, 0.0], 1.4886116855147737),
        (26, &[0.8, 1.3, -0.45, 0.0, 1.5, 0.25, 0.6, 0.0, 2.0, 0.0], 1.6407629347277872),
        (26, &[-0.35, -0.9, -1.6, 0.0, 2.5, 0.3, 1.2, 0.0, 0.0, 0.0], 0.4327521774456103),
        (27, &[0.3, -0.7, 1.1, 0.0], 0.756217782649107),
        (27, &[-1.25, 0.4, 0.65, 0.0], 0.587435565298214),
        (27, &[0.8, 1.3, -0.45, 0.0], 0.20621778264910695),
        (27, &[-0.35, -0.9, -1.6, 0.0], 0.7776279441628825),
        (27, &[2.9, 4.1, 0.0, 0.0], 0.49737205583711785),
        (27, &[-0.1, 1.4, 0.5, 0.0], 0.7660254037844386),
        (28, &[0.3, -0.7, 1.1, 0.0], 0.09019237886466841),
        (28, &[-1.25, 0.4, 0.65, 0.0], 0.21746824526945158),
        (28, &[0.8, 1.3, -0.45, 0.0], 0.04282032302755101),
        (28, &[-0.35, -0.9, -1.6, 0.0], 0.14689110867544636),
        (28, &[2.9, 4.1, 0.0, 0.0], 0.061473670974871886),
        (28, &[-0.1, 1.4, 0.5, 0.0], 0.10000000000000009),
        (29, &[0.3, -0.7, 1.1, 0.5, 2.0, 6.0, 0.3, 1.0, 2.0], 0.28091684510420606),
        (29, &[-1.25, 0.4, 0.65, 0.8, 2.5, 4.5, 0.5, 2.0, 1.0], 0.08128497099416133),
        (29, &[0.8, 1.3, -0.45, 0.3, 1.8, 5.0, 0.2, 0.0, 3.0], 0.7323751806963705),
        (29, &[-0.35, -0.9, -1.6, 0.6, 2.2, 3.7, 0.1, 1.0, 0.0], 1.466788182943302),
        (30, &[0.3, -0.7, 1.1, 0.001], -1.346514556),
        (30, &[-1.25, 0.4, 0.65, 0.002], 6.010196673500001),
        (30, &[0.8, 1.3, -0.45, 0.002], 4.604710900374999),
        (30, &[-0.35, -0.9, -1.6, 0.001], -8.5403515545625),
        (31, &[0.3, -0.7, 1.1, 1.0, 0.8, 0.3], -2.873600000000001),
        (31, &[-1.25, 0.4, 0.65, 0.5, 1.0, 0.4], -0.009799999999999753),
        (31, &[0.8, 1.3, -0.45, 0.3, 0.6, 0.2], -1.6080768750000005),
        (31, &[-0.35, -0.9, -1.6, 0.2, 1.2, 0.5], -2.8462812500000005),
        (32, &[0.3, -0.7, 1.1, 2.0, 1.5, 1.0, 0.5], 0.4946731755161796),
        (32, &[-1.25, 0.4, 0.65, 3.0, 0.8, 2.0, 0.2], 0.18498721067427065),
        (32, &[0.8, 1.3, -0.45, 1.5, 0.6, 1.2, 0.9], 0.76947342631853),
        (32, &[-0.35, -0.9, -1.6, 4.0, 0.3, 0.7, 0.1], 0.0881736471347487),
        (33, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0], -1.7144000000000001),
        (33, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6], -0.044515625),
        (33, &[0.8, 1.3, -0.45, 0.5, 1.1, 1.4], -1.303754),
        (33, &[-0.35, -0.9, -1.6, 0.9, 0.3, 0.5], -3.0321042187500002),
        (34, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0, 0.0, 0.0, 0.0], -0.5268999999999999),
        (34, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6, 1.0, 0.3, 0.0], 0.1203002988268164),
        (34, &[0.8, 1.3, -0.45, 0.5, 1.1, 1.4, 1.0, -0.4, 40.0], -1.7430340373621316),
        (34, &[-0.35, -0.9, -1.6, 0.9, 0.3, 0.5, 1.0, 0.2, -120.0], 0.4891488430527327),
        (35, &[0.3, -0.7, 1.1, 0.1], -1.4542379),
        (35, &[-1.25, 0.4, 0.65, 0.05], 0.5413798187500001),
        (35, &[0.8, 1.3, -0.45, 0.2], -0.8326732406249999),
        (35, &[-0.35, -0.9, -1.6, 0.01], -0.37038097703125),
        (36, &[0.3, -0.7, 1.1, 0.5], -0.08820000000000006),
        (36, &[-1.25, 0.4, 0.65, 0.7], -0.3659293749999996),
        (36, &[0.8, 1.3, -0.45, 0.3], -0.06623437500000004),
        (36, &[-0.35, -0.9, -1.6, 0.1], -0.2245781250000002),
        (37, &[0.3, -0.7, 1.1, 0.5, -1.2, 0.4, 0.8], 0.6610699999999998),
        (37, &[-1.25, 0.4, 0.65, 0.7, 0.5, -0.3, 1.5], -1.3560299374999998),
        (37, &[0.8, 1.3, -0.45, 0.3, -0.4, 1.1, -2.0], -1.1815421250000002),
        (37, &[-0.35, -0.9, -1.6, 0.1, 1.0, 0.5, 0.3], -1.0809218750000005),
        (38, &[0.3, -0.7, 1.1, 1.0], -1.6181),
        (38, &[-1.25, 0.4, 0.65, 0.7], -1.022984375),
        (38, &[0.8, 1.3, -0.45, 2.5], -4.1552500000000006),
        (38, &[-0.35, -0.9, -1.6, 0.4], -1.3050025000000003),
        (39, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0, 0.0, 0.0, 0.0], -0.4755999999999999),
        (39, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6, 1.0, 0.3, 0.0], -0.2947204144092985),
        (39, &[0.8, 1.3, -0.45, 0.5, 1.1, 1.4, 1.0, -0.4, 40.0], -1.6633002741395073),
        (39, &[-0.35, -0.9, -1.6, 0.9, 0.3, 0.5, 1.0, 0.2, -120.0], -1.6576761608168866),
        (40, &[0.3, -0.7, 1.1, 0.3, 0.3, 1.0, 0.05, 1.0], 0.6576473218982952),
        (40, &[-1.25, 0.4, 0.65, 0.5, 0.4, 2.0, 0.1, 0.7], 0.4103656905736638),
        (40, &[0.8, 1.3, -0.45, 0.2, 0.6, 1.5, 0.08, 1.3], 1.616460894756599),
        (40, &[-0.35, -0.9, -1.6, 0.7, 0.25, 0.8, 0.15, 0.9], 0.8139410298049854),
        (41, &[0.3, -0.7, 1.1, 1.0], -0.9874),
        (41, &[-1.25, 0.4, 0.65, 0.7], -9.337615),
        (41, &[0.8, 1.3, -0.45, 0.5], -3.995762500000001),
        (41, &[-0.35, -0.9, -1.6, 0.1], -0.3631025000000001),
        (42, &[0.3, -0.7, 1.1, 1.0], -5.608),
        (42, &[-1.25, 0.4, 0.65, 0.7], 0.8549625000000001),
        (42, &[0.8, 1.3, -0.45, 1.2], -6.739050000000001),
        (42, &[-0.35, -0.9, -1.6, 0.4], 5.386000000000001),
        (43, &[0.3, -0.7, 1.1, 1.0], -0.3844999999999999),
        (43, &[-1.25, 0.4, 0.65, 0.7], -0.6427443749999998),
        (43, &[0.8, 1.3, -0.45, 1.2], -6.552937500000001),
        (43, &[-0.35, -0.9, -1.6, 0.4], -9.661862500000003),
        (44, &[0.3, -0.7, 1.1, 0.5, 0.8, 0.9, 4.0], -0.8834499999999996),
        (44, &[-1.25, 0.4, 0.65, 0.3, 0.6, 1.2, 3.0], -0.8073674999999999),
        (44, &[0.8, 1.3, -0.45, 0.7, 1.0, 0.5, 2.0], -7.380489375000001),
        (44, &[-0.35, -0.9, -1.6, 0.1, 0.4, 1.5, 5.0], -0.8944756250000006),
        (45, &[0.3, -0.7, 1.1, 1.0], -2.0),
        (45, &[-1.25, 0.4, 0.65, 0.7], -1.1095000000000002),
        (45, &[0.8, 1.3, -0.45, 2.5], 1.1437499999999998),
        (45, &[-0.35, -0.9, -1.6, 0.4], -1.4330000000000003),
        (46, &[0.3, -0.7, 1.1, 1.0, 0.8, 0.3], -1.5797000000000005),
        (46, &[-1.25, 0.4, 0.65, 0.5, 1.0, 0.4], -0.46587812500000003),
        (46, &[0.8, 1.3, -0.45, 0.3, 0.6, 0.2], -2.3806800000000004),
        (46, &[-0.35, -0.9, -1.6, 0.2, 1.2, 0.5], -1.1765062500000003),
        (47, &[0.3, -0.7, 1.1], 2.1214032680467056),
        (47, &[-1.25, 0.4, 0.65], 1.2941661519448826),
        (47, &[0.8, 1.3, -0.45], 0.6147815037292115),
        (47, &[-0.35, -0.9, -1.6], 2.0732603875101794),
        (48, &[0.3, -0.7, 1.1, 1.0], -0.07769999999999966),
        (48, &[-1.25, 0.4, 0.65, 0.7], 0.3503587499999998),
        (48, &[0.8, 1.3, -0.45, 2.5], 1.9355156250000016),
        (48, &[-0.35, -0.9, -1.6, 0.4], 1.4928825000000012),
        (49, &[0.3, -0.7, 1.1, 1.0], 1.6811000000000003),
        (49, &[-1.25, 0.4, 0.65, 0.7], 3.483921875),
        (49, &[0.8, 1.3, -0.45, 2.5], 4.475250000000001),
        (49, &[-0.35, -0.9, -1.6, 0.4], 1.3711525000000002),
        (50, &[0.3, -0.7, 1.1, 1.0, 0.5, 0.8, 1.2, 0.0, 0.0, 0.0], -0.46122879999999994),
        (50, &[-1.25, 0.4, 0.65, 0.7, 1.0, 0.6, 0.9, 1.0, 0.3, 0.0], 1.1755482002719266),
        (50, &[0.8, 1.3, -0.45, 0.5, 0.4, 1.3, 1.1, 1.0, -0.4, 40.0], -1.6962824402929773),
        (50, &[-0.35, -0.9, -1.6, 0.9, 0.7, 0.2, 0.8, 1.0, 0.2, -120.0], -1.3447740534230361),
        (51, &[0.3, -0.7, 1.1, 0.5, 0.2, -0.3, 0.1, 0.05], 0.949470425099138),
        (51, &[-1.25, 0.4, 0.65, 1.0, -0.4, 0.2, 0.3, -0.1], 0.5202602803605371),
        (51, &[0.8, 1.3, -0.45, 0.3, 0.1, 0.5, -0.2, 0.15], -0.34613701246570905),
        (51, &[-0.35, -0.9, -1.6, -6.0, 0.5, 0.1, 0.2, 0.1], 6.63783393541592),
        (52, &[0.3, -0.7, 1.1, 3.0, 0.5, 0.1, 0.2, -0.05, 0.02], 0.6265403437161889),
        (52, &[-1.25, 0.4, 0.65, 5.0, 0.8, -0.2, 0.1, 0.03, 0.01], 0.6915522120943829),
        (52, &[0.8, 1.3, -0.45, 4.0, 0.3, 0.2, -0.1, 0.05, 0.02], 0.5109574862784575),
        (52, &[-0.35, -0.9, -1.6, 6.0, 1.0, 0.05, 0.15, -0.02, 0.03], 0.6015420535332506),
        (53, &[0.3, -0.7, 1.1, 0.0], 1.1724772774422696),
        (53, &[-1.25, 0.4, 0.65, 0.0], 0.5706840898547515),
        (53, &[0.8, 1.3, -0.45, 0.0], -0.034317613241436895),
        (53, &[-0.35, -0.9, -1.6, 0.0], 1.0505078378089105),
        (53, &[0.0, 0.8, 0.0, 0.0], 0.29782148733845715),
        (54, &[0.3, -0.7, 1.1, 1.0], -2.1722),
        (54, &[-1.25, 0.4, 0.65, 0.7], -1.55393875),
        (54, &[0.8, 1.3, -0.45, 2.5], 2.1234843749999994),
        (54, &[-0.35, -0.9, -1.6, 0.4], -2.9874425000000016),
        (55, &[0.3, -0.7, 1.1, 1.0], 0.7560000000000004),
        (55, &[-1.25, 0.4, 0.65, 0.7], -1.30403),
        (55, &[0.8, 1.3, -0.45, 2.5], 2.3285156249999996),
        (55, &[-0.35, -0.9, -1.6, 0.4], 2.255437500000001),
        (56, &[0.3, -0.7, 1.1, 1.0, 0.8, 0.5], -0.802),
        (56, &[-1.25, 0.4, 0.65, 0.7, 1.2, 0.3], -0.256655),
        (56, &[0.8, 1.3, -0.45, 0.5, 0.6, 1.1], -1.0038250000000004),
        (56, &[-0.35, -0.9, -1.6, 0.9, 1.0, 0.7], -2.6975250000000006),
        (57, &[0.3, -0.7, 1.1], 1.3379088160259651),
        (57, &[-1.25, 0.4, 0.65], 1.464581851587681),
        (57, &[0.8, 1.3, -0.45], 1.5913830462839549),
        (57, &[-0.35, -0.9, -1.6], 1.868823159103076),
        (58, &[0.3, -0.7, 1.1, 2.0, 6.0, 0.5, 0.4, 0.3, 2.0], -0.27319429136908835),
        (58, &[-1.25, 0.4, 0.65, 2.3, 4.5, 0.6, 0.6, 0.7, 1.0], 0.06636244487009578),
        (58, &[0.8, 1.3, -0.45, 1.9, 5.0, 0.4, 0.5, 0.5, 3.0], -0.765140994351947),
        (58, &[-0.35, -0.9, -1.6, 2.1, 3.3, 0.55, 0.3, 0.45, 0.0], 0.49781156623527617),
        (59, &[0.3, -0.7, 1.1, 0.5, 2.0, 6.0, 1.0, 2.0, 2.0], 2.121765217621039),
        (59, &[-1.25, 0.4, 0.65, 0.9, 2.5, 4.0, 0.9, 1.5, 1.0], 0.2381089911545016),
        (59, &[0.8, 1.3, -0.45, 0.3, 1.8, 5.0, 1.1, 3.0, 3.0], 2.5958816442154875),
        (59, &[-0.35, -0.9, -1.6, 0.7, 2.2, 3.0, 1.0, 2.5, 0.0], 0.15365206395465114),
        (60, &[0.3, -0.7, 1.1, 0.1, 0.5, 0.4, 0.8], 0.46568442494923806),
        (60, &[-1.25, 0.4, 0.65, 0.2, 1.0, 0.3, 0.5], 0.4442039363362563),
        (60, &[0.8, 1.3, -0.45, 0.05, 0.6, 1.5, 0.3], 0.2701552118716426),
        (60, &[-0.35, -0.9, -1.6, 0.3, 0.2, 0.7, 1.8], 0.38007252543677217),
        (61, &[0.3, -0.7, 1.1, 0.5], 0.8379088160259651),
        (61, &[-1.25, 0.4, 0.65, 1.0], 0.46458185158768095),
        (61, &[0.8, 1.3, -0.45, 0.7], 0.8913830462839549),
        (61, &[-0.35, -0.9, -1.6, 2.0], -0.13117684089692405),
        (62, &[0.3, -0.7, 1.1, 0.05, 1.0, 0.5, 0.5, 1.0], 0.6472977151110682),
        (62, &[-1.25, 0.4, 0.65, 0.1, 1.5, 0.7, 0.3, 0.8], 0.46299588552187154),
        (62, &[0.8, 1.3, -0.45, 0.03, 0.8, 1.2, 0.6, 1.5], 1.5626232272324598),
        (62, &[-0.35, -0.9, -1.6, 0.2, 0.5, 0.9, 0.2, 2.0], 0.39614699583102697),
        (63, &[0.3, -0.7, 1.1, 1.0, 2.0, 3.0, 0.5], -0.27453153137531566),
        (63, &[-1.25, 0.4, 0.65, 0.5, 1.5, 2.5, 0.3], 0.3955268950732606),
        (63, &[0.8, 1.3, -0.45, 1.2, 3.0, 1.0, 0.8], 1.7060919701785418),
        (63, &[-0.35, -0.9, -1.6, 0.8, 2.2, 1.7, 0.2], -0.5935462491786448),
        (64, &[0.3, -0.7, 1.1, 0.3, 0.1, 1.5, 0.0, 0.0, 1.0], 0.6153790727011907),
        (64, &[-1.25, 0.4, 0.65, 0.4, 0.12, 2.0, 0.0, 0.0, 0.5], 0.28389705247300695),
        (64, &[0.8, 1.3, -0.45, 0.25, 0.08, 1.8, 0.0, 0.0, 2.0], 1.2424906586851305),
        (64, &[-0.35, -0.9, -1.6, 0.5, 0.15, 2.5, 0.0, 0.0, 0.0], 0.75),
        (65, &[0.3, -0.7, 1.1, 1.0], -0.5149),
        (65, &[-1.25, 0.4, 0.65, 0.7], -0.4569293750000001),
        (65, &[0.8, 1.3, -0.45, 2.5], -2.713562500000001),
        (65, &[-0.35, -0.9, -1.6, 0.4], -0.7929700000000003),
        (66, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0, 1.0], -1.118),
        (66, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6, 1.2], -1.4630875000000003),
        (66, &[0.8, 1.3, -0.45, 0.5, 1.1, 1.4, 0.5], -0.41574999999999984),
        (66, &[-0.35, -0.9, -1.6, 0.2, 0.3, 0.5, 0.8], -0.5736840000000001),
        (67, &[0.3, -0.7, 1.1, 1.0, 0.5, 1.0, 1.0, 0.0, 0.0, 0.0], -0.2709999999999999),
        (67, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6, 1.2, 1.0, 0.3, 0.0], 2.423073213021452),
        (67, &[0.8, 1.3, -0.45, 0.5, 1.1, 1.4, 0.5, 1.0, -0.4, 40.0], -2.077388720399584),
        (67, &[-0.35, -0.9, -1.6, 0.2, 0.3, 0.5, 0.8, 1.0, 0.2, -120.0], -0.5970860575715012),
        (68, &[0.3, -0.7, 1.1, 1.0, 1.0], -0.3379088160259651),
        (68, &[-1.25, 0.4, 0.65, 0.5, 2.0], -0.9032639933473772),
        (68, &[0.8, 1.3, -0.45, 2.5, 0.3], -1.4830089819247392),
        (68, &[-0.35, -0.9, -1.6, 0.2, 0.8], -0.7422533365815831),
        (69, &[0.3, -0.7, 1.1], 0.2662520491509253),
        (69, &[-1.25, 0.4, 0.65], -1.0912770348023004),
        (69, &[0.8, 1.3, -0.45], 2.0831857871056343),
        (69, &[-0.35, -0.9, -1.6], -2.926234953892055),
        (70, &[0.3, -0.7, 1.1, 1.0, 0.3], 0.4138971563199591),
        (70, &[-1.25, 0.4, 0.65, 0.8, 0.5], 0.22853246422046325),
        (70, &[0.8, 1.3, -0.45, 1.5, 0.2], 1.2243826864284497),
        (70, &[-0.35, -0.9, -1.6, 0.6, 0.7], 0.673717320812727),
        (71, &[0.3, -0.7, 1.1, 1.0, 0.8, 0.3], -2.1476),
        (71, &[-1.25, 0.4, 0.65, 0.5, 1.0, 0.4], -0.48511249999999967),
        (71, &[0.8, 1.3, -0.45, 0.3, 0.6, 0.2], -2.0770668750000003),
        (71, &[-0.35, -0.9, -1.6, 0.2, 1.2, 0.5], -1.294921250000001),
        (72, &[0.3, -0.7, 1.1, 0.1], 0.46065999999999935),
        (72, &[-1.25, 0.4, 0.65, 0.2], -0.13910125000000023),
        (72, &[0.8, 1.3, -0.45, 0.3], -0.8715075000000005),
        (72, &[-0.35, -0.9, -1.6, 0.05], 0.017217499999999577),
        (73, &[0.3, -0.7, 1.1, 1.0], -0.937),
        (73, &[-1.25, 0.4, 0.65, 0.7], -0.9754499999999999),
        (73, &[0.8, 1.3, -0.45, 2.5], -0.9418750000000002),
        (73, &[-0.35, -0.9, -1.6, 0.4], -0.9706000000000001),
        (74, &[0.3, -0.7, 1.1, 1.0, 0.5], 1.7600000000000002),
        (74, &[-1.25, 0.4, 0.65, 0.7, 0.8], -0.21980000000000002),
        (74, &[0.8, 1.3, -0.45, 0.5, 1.1], -0.7126250000000002),
        (74, &[-0.35, -0.9, -1.6, 0.2, 0.3], 0.5968500000000001),
        (75, &[0.3, -0.7, 1.1, 1.0, 0.5, 0.3, 0.0, 0.0, 0.0], 0.538),
        (75, &[-1.25, 0.4, 0.65, 0.7, 0.8, 0.6, 1.0, 0.3, 0.0], -0.10350475289942976),
        (75, &[0.8, 1.3, -0.45, 0.5, 1.1, 0.4, 1.0, -0.4, 40.0], -0.9428751551336225),
        (75, &[-0.35, -0.9, -1.6, 0.2, 0.3, 0.5, 1.0, 0.2, -120.0], 0.47136227223255567),
        (76, &[0.3, -0.7, 1.1], 0.44006991613163216),
        (76, &[-1.25, 0.4, 0.65], 0.4129391367086604),
        (76, &[0.8, 1.3, -0.45], 0.46516452865074537),
        (76, &[-0.35, -0.9, -1.6], 0.6644539603534487),
        (76, &[12.34, -5.67, 0.89], 0.6451682261269462),
        (77, &[0.3, -0.7, 1.1], 0.0),
        (77, &[-1.25, 0.4, 0.65], 0.0),
        (78, &[0.3, -0.7, 1.1, 0.0], 0.34594620932998654),
        (78, &[-1.25, 0.4, 0.65, 1.0], 0.2905609749094344),
        (78, &[0.8, 1.3, -0.45, 2.0], 0.46516452865074537),
        (78, &[-0.35, -0.9, -1.6, 3.0], 0.4963209014962588),
        (78, &[12.34, -5.67, 0.89, 3.0], 0.37848517739019827),
        (78, &[-7.25, 3.3, 101.7, 2.0], 0.49134732841351164),
        (78, &[-7.25, 3.3, 101.7, 1.0], 0.4506247906355622),
        (78, &[0.45, 0.55, 0.35, 3.0], 0.6235913005405487),
    ];

    /// The POV-Ray script that prints [`REFERENCE`]'s values.
    fn pov_script() -> String {
        let mut s = String::from("#version 3.7;\n#include \"functions.inc\"\n");
        for (k, (id, args, _)) in REFERENCE.iter().enumerate() {
            let mut name = NAMES[*id].to_string();
            if *id == 59 || *id == 77 {
                name = format!("F{k}");
                s += &format!("#declare {name} = function {{ internal({id}) }}\n");
            }
            let args: Vec<String> = args.iter().map(|v| format!("{v}")).collect();
            s += &format!(
                "#debug concat(\"{id} \", str({name}({}), 0, 20), \"\\n\")\n",
                args.join(", ")
            );
        }
        s
    }

    #[test]
    #[ignore = "prints the POV-Ray script behind REFERENCE"]
    fn print_pov_script() {
        println!("----- 8< -----\n{}----- 8< -----", pov_script());
    }

    /// How far `got` is from `want`: relative, but measured against at least
    /// 1e-3 (so values near 0 are held to 1e-12 absolute).
    fn error(got: f64, want: f64) -> f64 {
        (got - want).abs() / want.abs().max(1e-3)
    }

    #[test]
    fn agrees_with_povray() {
        let mut worst = (0.0, 0);
        let mut bad = Vec::new();
        for (k, (id, args, want)) in REFERENCE.iter().enumerate() {
            assert_eq!(args.len(), 3 + INTERNAL[*id].1, "row {k}: argument count");
            let got = internal(*id, args);
            let e = error(got, *want);
            if e > worst.0 {
                worst = (e, k);
            }
            if e.is_nan() || e > 1e-9 {
                bad.push(format!(
                    "{} {id} {args:?}: {got} (POV-Ray {want})",
                    NAMES[*id]
                ));
            }
        }
        assert!(
            bad.is_empty(),
            "{} rows differ:\n{}",
            bad.len(),
            bad.join("\n")
        );
        eprintln!("worst relative error {:e} (row {})", worst.0, worst.1);
    }

    #[test]
    fn every_id_is_covered() {
        for (id, name) in NAMES.iter().enumerate() {
            assert!(
                REFERENCE.iter().filter(|r| r.0 == id).count() >= 2,
                "{name} has too few reference values"
            );
        }
    }

    #[test]
    fn unknown_ids_and_short_arguments_give_zero() {
        assert_eq!(internal(79, &[0.3, -0.7, 1.1]), 0.0);
        assert_eq!(internal(1000, &[]), 0.0);
        assert_eq!(internal(61, &[0.3, -0.7, 1.1]), 0.0);
        assert!((internal(61, &[0.0, 3.0, 4.0, 1.0]) - 4.0).abs() < 1e-15);
    }
}
