//! `tiling N`: POV-Ray 3.7's tilings of the x-z plane. Each folds the point
//! into one fundamental cell of its tiling by the tiling's symmetries, then
//! measures where it lies in its tile: the value rises from the tile's middle
//! to its edges, and where a tiling has several kinds of tile each kind has
//! its own band of values (of `k` kinds, kind `i` covers `[i/k, (i+1)/k]`).

use luz_math::Vec3;

const SQRT3: f64 = 1.732_050_807_568_877_2;
const SQRT3_2: f64 = 0.866_025_403_784_438_6;
const SQRT2: f64 = std::f64::consts::SQRT_2;
const SQRT2_2: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The value of tiling `n` (1 to 27; others are the squares of 1, as in
/// POV-Ray) at pattern-space point `q`.
pub fn value(n: u8, q: Vec3) -> f64 {
    let (x, z) = (q.x, q.z);
    match n {
        2 => hexagon(x, z),
        3 => triangle(x, z),
        4 => lozenge(x, z),
        5 => rhombus(x, z),
        6 => rectangle(x, z),
        7 => octa_square(x, z),
        8 => square_triangle(x, z),
        9 => hexa_triangle(x, z),
        10 => square_offset(x, z),
        11 => square_rectangle(wrap(x, 3.0), wrap(z, 3.0)),
        12 => square_rectangle((wrap(x, 6.0) - 3.0).abs(), (wrap(z, 6.0) - 3.0).abs()),
        13 => square_internal(x, z, false),
        14 => square_internal(x, z, true),
        15 => square_double(x, z),
        16 => hexa_square_triangle(x, z, false),
        17 => hexa_square_triangle(x, z, true),
        _ => square(x, z),
    }
}

/// `v` reduced to `[0, period)`.
fn wrap(v: f64, period: f64) -> f64 {
    v - period * (v / period).floor()
}

/// 1: unit squares, 0 at their centres to 1 on their edges.
fn square(x: f64, z: f64) -> f64 {
    let fold = |v: f64| {
        let v = v.abs();
        2.0 * (v - v.floor() - 0.5).abs()
    };
    fold(x).max(fold(z))
}

/// 2: hexagons of unit side, two sides parallel to x.
fn hexagon(x: f64, z: f64) -> f64 {
    let mut x = wrap(x + 0.5, 3.0);
    let mut z = wrap(z, SQRT3);
    if z > SQRT3_2 {
        z = SQRT3 - z;
    }
    if x > 1.5 {
        x -= 1.5;
        z = SQRT3_2 - z;
    }
    if SQRT3 * x + z < SQRT3_2 {
        x = 0.5 - x;
        z = SQRT3_2 - z;
    }
    if x > 1.0 {
        x = 2.0 - x;
    }
    let d1 = 1.0 - z / SQRT3_2;
    let d2 = 1.0 - (SQRT3 * x + z - SQRT3_2) / SQRT3;
    d1.max(d2).clamp(0.0, 1.0)
}

/// 3: equilateral triangles of unit side, pointing up (values in [0, ½])
/// and down (in [½, 1]).
fn triangle(x: f64, z: f64) -> f64 {
    let mut x = x - x.floor();
    let mut z = wrap(z, SQRT3);
    let mut delta = 0.0;
    if z > SQRT3_2 {
        z = SQRT3 - z;
        delta = 1.0 - delta;
    }
    if x > 0.5 {
        x = 1.0 - x;
    }
    if x != 0.0 {
        if z / x > SQRT3 {
            z = SQRT3_2 - z;
            x = 0.5 - x;
            delta = 1.0 - delta;
        }
    } else {
        z = SQRT3_2 - z;
        x = 0.5;
    }
    let d1 = 1.0 - z * 2.0 * SQRT3;
    let d2 = 1.0 - (SQRT3 * x - z) * SQRT3;
    delta / 2.0 + 0.5 * d1.max(d2)
}

/// The value of a point folded into the lozenge cell of [`lozenge`] and
/// [`rhombus`].
fn lozenge_cell(mut x: f64, mut z: f64) -> f64 {
    if 2.0 * z > SQRT3_2 {
        z = SQRT3_2 - z;
        x = 1.5 - x;
    }
    if x > 0.75 {
        x -= 1.0;
    }
    if x != 0.0 && z / x > SQRT3 {
        z = SQRT3_2 - z;
        x = 0.5 - x;
    }
    let d1 = 1.0 - z * 4.0 * SQRT3 / 3.0;
    let d2 = 1.0 - (SQRT3 * x - z).abs() * SQRT3 * 2.0 / 3.0;
    d1.max(d2)
}

/// 4: lozenges (pairs of triangles of unit side), all one way.
fn lozenge(x: f64, z: f64) -> f64 {
    let mut x = x - x.floor();
    let mut z = wrap(z, SQRT3);
    if z > SQRT3_2 {
        z -= SQRT3_2;
        x += 0.5;
    }
    lozenge_cell(x, z)
}

/// 5: lozenges three ways round, making cubes; each way its third of the values.
fn rhombus(x: f64, z: f64) -> f64 {
    let mut x = wrap(x + 0.5, 3.0);
    let mut z = wrap(z, SQRT3);
    let mut delta = 0.0;
    if z > SQRT3_2 {
        z = SQRT3 - z;
        delta = 2.0 - delta;
    }
    if x > 1.5 {
        x -= 1.5;
        z = SQRT3_2 - z;
        delta = 2.0 - delta;
    }
    if x < 0.5 {
        x = 1.0 - x;
        delta = 2.0 - delta;
    }
    x -= 0.5;
    if x == 0.0 || z / x > SQRT3 {
        // The upright lozenge turned onto the one on its right.
        let (nx, nz) = (x / 2.0 + z * SQRT3_2, z / 2.0 - x * SQRT3_2);
        x = nx;
        z = nz;
        delta = 1.0;
    }
    let v = lozenge_cell(x, z) / 3.0 + delta / 3.0;
    v.clamp(0.0, 1.0)
}

/// 6: 2 × 1 rectangles in a basket weave over a 4 × 4 cell; lying ones in
/// [½, 1], standing ones in [0, ½].
fn rectangle(x: f64, z: f64) -> f64 {
    let mut x = wrap(x, 4.0);
    let mut z = wrap(z, 4.0);
    let cell = x as i32 + 4 * z as i32;
    // (dx, dz, lying) per unit cell of the 4 × 4 block.
    let (dx, dz, lying) = match cell {
        0 | 4 => (0.0, 1.0, true),
        1 | 2 => (2.0, 0.0, false),
        3 => (3.0, 0.0, true),
        5 | 9 => (1.0, 2.0, true),
        6 | 7 => (3.0, 1.0, false),
        8 => (0.0, 2.0, false),
        10 | 14 => (2.0, 3.0, true),
        11 => (4.0, 2.0, false),
        12 | 13 => (1.0, 3.0, false),
        15 => (3.0, 4.0, true),
        _ => (0.0, 0.0, true),
    };
    x -= dx;
    z -= dz;
    let (fx, fz) = if lying {
        (2.0 * (x - 0.5).abs(), 2.0 * (z.abs().max(0.5) - 0.5))
    } else {
        (2.0 * (x.abs().max(0.5) - 0.5), 2.0 * (z - 0.5).abs())
    };
    let delta = if lying { 1.0 } else { 0.0 };
    (fx.max(fz) / 2.0 + delta / 2.0).abs()
}

/// 7: octagons and squares; squares in [0, ½], octagons in (½, 1].
fn octa_square(x: f64, z: f64) -> f64 {
    let p = SQRT2 + 1.0;
    let z = (wrap(z, p) - (SQRT2_2 + 0.5)).abs();
    let x = (wrap(x, p) - (SQRT2_2 + 0.5)).abs();
    let (x, z) = if z > x { (z, x) } else { (x, z) };
    if x + z < SQRT2_2 {
        return (x + z) / SQRT2;
    }
    let d1 = 1.0 - z;
    let d2 = (SQRT2 + SQRT2_2 - (x + z)) / SQRT2;
    // POV-Ray keeps octagons just above one half.
    0.500_000_000_001f64.max(d1.max(d2))
}

/// 8: rows of squares between rows of triangles; triangles in [0, ⅔],
/// squares in [⅔, 1].
fn square_triangle(x: f64, z: f64) -> f64 {
    let mut x = x - x.floor();
    let mut z = wrap(z, 2.0 + SQRT3);
    let mut delta = 0.0;
    if z > SQRT3_2 + 1.0 {
        z -= SQRT3_2 + 1.0;
        x += if x > 0.5 { -0.5 } else { 0.5 };
    }
    if x > 0.5 {
        x = 1.0 - x;
    }
    z -= 1.0;
    if z > 0.0 {
        if x != 0.0 {
            if z / x > SQRT3 {
                z = SQRT3_2 - z;
                x = 0.5 - x;
                delta = 1.0 - delta;
            }
        } else {
            z = SQRT3_2 - z;
            x = 0.5;
            delta = 1.0 - delta;
        }
        let d1 = 1.0 - 2.0 * z * SQRT3;
        let d2 = 1.0 - (SQRT3 * x - z) * SQRT3;
        (delta + d1.max(d2)) / 3.0
    } else {
        if z < -0.5 {
            z = -1.0 - z;
        }
        if x > 0.5 {
            x = 1.0 - x;
        }
        let d1 = (2.0 + 2.0 * SQRT3 * x.abs()).min(3.0);
        let d2 = (2.0 + 2.0 * SQRT3 * z.abs()).min(3.0);
        (5.000_000_1 - d1.min(d2)) / 3.0
    }
}

/// 9: hexagons with triangles between them; triangles in [0, ⅔], hexagons
/// in [⅔, 1].
fn hexa_triangle(x: f64, z: f64) -> f64 {
    let mut x = wrap(x + 0.5, 2.0);
    let mut z = wrap(z, 2.0 * SQRT3);
    let mut delta = 0.0;
    if z > SQRT3 {
        z -= SQRT3;
        x += if x < 1.0 { 1.0 } else { -1.0 };
    }
    if z > SQRT3_2 {
        z = SQRT3 - z;
        delta = 1.0 - delta;
    }
    if x > 1.0 {
        x = 2.0 - x;
    }
    if SQRT3 * x + z < SQRT3_2 {
        let d1 = 1.0 - z * 2.0 * SQRT3;
        let d2 = 1.0 + (SQRT3 * x + z - SQRT3_2) * SQRT3;
        (delta + d1.max(d2)) / 3.0
    } else {
        let d1 = 2.0 + 2.0 * (z * SQRT3);
        let d2 = 2.0 + 2.0 * (SQRT3 * x + z - SQRT3_2) * SQRT3_2;
        (5.0 - d1.min(d2)).max(2.000_000_1) / 3.0
    }
}

/// 10: unit squares, every other row shifted by a half.
fn square_offset(x: f64, z: f64) -> f64 {
    let mut z = wrap(z, 2.0);
    let mut x = x;
    if z > 1.0 {
        x += 0.5;
        z -= 1.0;
    }
    let x = 2.0 * (x - x.floor() - 0.5).abs();
    let z = 2.0 * (z - 0.5).abs();
    x.max(z)
}

/// 11 and 12: over a 3 × 3 block (x and z in [0, 3)), a unit square ringed
/// by four 2 × 1 rectangles, standing ones in [⅓, ⅔], lying ones in [⅔, 1]
/// (12 mirrors the block about the middle of a 6 × 6 one).
fn square_rectangle(mut x: f64, mut z: f64) -> f64 {
    // (dx, dz, kind: 0 square, 1 standing, 2 lying) per unit cell.
    let (dx, dz, kind) = match x as i32 + 3 * z as i32 {
        0 | 3 => (0.0, 1.0, 2),
        1 | 2 => (2.0, 0.0, 1),
        4 => (1.0, 1.0, 0),
        5 | 8 => (2.0, 2.0, 2),
        6 | 7 => (1.0, 2.0, 1),
        _ => (0.0, 0.0, 2),
    };
    x -= dx;
    z -= dz;
    let (fx, fz) = match kind {
        1 => (2.0 * (x.abs().max(0.5) - 0.5), 2.0 * (z - 0.5).abs()),
        2 => (2.0 * (x - 0.5).abs(), 2.0 * (z.abs().max(0.5) - 0.5)),
        _ => (2.0 * (x - 0.5).abs(), 2.0 * (z - 0.5).abs()),
    };
    (fx.max(fz) + f64::from(kind)) / 3.0
}

/// 13 and 14: squares, each made of a smaller square ringed by four
/// trapezoids, on a grid turned by √2; 13 gives the inner squares [0, ⅓] and
/// the trapezoids two bands, 14 (`five`) the inner squares [⅘, 1] and each
/// of the four trapezoids its own fifth.
fn square_internal(x: f64, z: f64, five: bool) -> f64 {
    let x = wrap(x * SQRT2, 4.0) - 2.0;
    let z = wrap(z * SQRT2, 4.0) - 2.0;
    let mir_x = if x < 0.0 { 1.0 } else { 0.0 };
    let mir_z = if z < 0.0 { 2.0 } else { 3.0 };
    let (x, z) = (x.abs(), z.abs());
    // The trapezoids along x (`along_x`) and along z, each with its bias.
    let trapezoid = |along_x: bool, cut: bool| -> f64 {
        let (a, b) = if along_x { (x, z) } else { (z, x) };
        let d1 = (1.5 - a).abs() * 2.0;
        let d2 = 1.0 - SQRT2 * (a - b).abs();
        let d = if cut { d1.max(d2) } else { d1 };
        if five {
            (d + if along_x { mir_x } else { mir_z }) / 5.0
        } else {
            // 13 keeps its two kinds in [⅓, ⅔] and [⅔, 1].
            (d + if along_x { 2.0 } else { 1.0 }) / 3.0
        }
    };
    match x as i32 + 2 * z as i32 {
        0 => {
            let m = (2.0 * (x - 0.5).max(0.0)).max(2.0 * (z - 0.5).max(0.0));
            if five {
                (4.000_001 + m) / 5.0
            } else {
                m / 3.0
            }
        }
        1 => trapezoid(true, z > 0.5),
        2 => trapezoid(false, x > 0.5),
        3 => trapezoid(x > z, true),
        _ => 0.0,
    }
}

/// 15: over a 5 × 5 block, unit squares (in [0, ½]) among 2 × 2 squares (in
/// [½, 1]).
fn square_double(x: f64, z: f64) -> f64 {
    let mut x = wrap(x, 5.0);
    let mut z = wrap(z, 5.0);
    // (dx, dz, small) per unit cell.
    let (dx, dz, small) = match x as i32 + 5 * z as i32 {
        0 => (0.0, 0.0, true),
        1 | 2 => (2.0, 0.0, false),
        3 | 4 | 8 | 9 => (4.0, 1.0, false),
        5 | 6 | 10 | 11 => (1.0, 2.0, false),
        7 => (2.0, 1.0, true),
        12 | 13 | 17 | 18 => (3.0, 3.0, false),
        14 => (4.0, 2.0, true),
        15 | 20 => (0.0, 4.0, false),
        16 => (1.0, 3.0, true),
        21 | 22 => (2.0, 5.0, false),
        23 => (3.0, 4.0, true),
        19 | 24 => (5.0, 4.0, false),
        _ => (0.0, 0.0, false),
    };
    x -= dx;
    z -= dz;
    let delta = if small { 0.0 } else { 0.500_000_01 };
    let (fx, fz) = if small {
        (2.0 * (x - 0.5).abs(), 2.0 * (z - 0.5).abs())
    } else {
        (
            2.0 * (x.abs().max(0.5) - 0.5),
            2.0 * (z.abs().max(0.5) - 0.5),
        )
    };
    (fx.max(fz) / 2.0 + delta).abs()
}

/// 16 and 17: hexagons, squares and triangles (3.4.6.4). 16 gives squares
/// [0, ⅓], triangles [⅓, ⅔] and hexagons [⅔, 1]; 17 (`six`) tells apart the
/// squares of each of three directions and the triangles of each of two, and
/// the hexagons, each in its sixth.
fn hexa_square_triangle(x: f64, z: f64, six: bool) -> f64 {
    let mut x = wrap(x + 0.5, 3.0 + SQRT3);
    let mut z = wrap(z, 2.0 * (1.0 + SQRT3));
    let (mut mir_x, mut mir_z, mut rota) = (0u32, 0u32, 0u32);
    if x > SQRT3_2 + 1.5 {
        x -= SQRT3_2 + 1.5;
        z += if z < SQRT3 + 1.0 {
            SQRT3_2 + 0.5
        } else {
            -(SQRT3_2 + 0.5)
        };
    }
    if z > SQRT3 + 1.0 {
        z -= SQRT3 + 1.0;
    }
    if z > 0.5 + SQRT3_2 {
        z = SQRT3 + 1.0 - z;
        mir_z = 1 - mir_z;
    }
    if x > 1.0 + SQRT3_2 {
        x = SQRT3 + 2.0 - x;
        mir_x = 1 - mir_x;
    }
    if SQRT3 * x + z < SQRT3_2 + 2.0 && x < 0.5 + SQRT3_2 {
        // A triangle or square of the lower part, turned onto the upper one.
        let (cz, cx) = (z - (0.5 + SQRT3_2), x - (1.0 + SQRT3_2));
        let (nx, nz) = (cx / 2.0 - cz * SQRT3_2, cz / 2.0 + cx * SQRT3_2);
        z = nz + 0.5 + SQRT3_2;
        x = nx + 1.0 + SQRT3_2;
        rota = 1 - rota;
        if z < 0.0 {
            z = -z;
        }
        if x > 1.0 + SQRT3_2 {
            x = SQRT3 + 2.0 - x;
            mir_x = 1 - mir_x;
            mir_z = 1 - mir_z;
        }
    }
    if SQRT3 * x + z >= SQRT3_2 + 2.0 && z >= 0.5 {
        // A hexagon.
        let z = (z - 0.5).abs();
        let x = (x - SQRT3_2).abs();
        let d1 = 2.0 * z * SQRT3;
        let d2 = (SQRT3 * x + z) * SQRT3 - 1.5;
        return if six {
            (6.0 - d1.min(d2)).max(5.000_001) / 6.0
        } else {
            (3.0 - d1.min(d2)).max(2.000_000_1) / 3.0
        };
    }
    if z >= 0.5 {
        return 0.0;
    }
    if x > SQRT3_2 + 0.5 {
        // A square.
        let x = x - (SQRT3_2 + 0.5);
        let z = z - 0.5;
        let d1 = (1.0 + z * 2.0 * SQRT3).max(0.0);
        let d2 = (1.0 - x * 2.0 * SQRT3).max(0.0);
        if six {
            let bias = f64::from(rota) * (1.000_001 + f64::from((mir_x + mir_z) % 2));
            (d1.max(d2) + bias) / 6.0
        } else {
            d1.max(d2) / 3.0
        }
    } else {
        // A triangle.
        let x = (x - (SQRT3_2 + 0.5)).abs();
        let d2 = (SQRT3 * z + x) * SQRT3 + 0.5;
        let d1 = 2.0 - x * 2.0 * SQRT3;
        let d = d1.max(d2);
        if six {
            (d + if (rota + mir_x) % 2 == 1 { 2.0 } else { 3.0 }) / 6.0
        } else {
            d / 3.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squares_rise_from_centres_to_edges() {
        assert_eq!(value(1, Vec3::new(0.5, 0.0, 0.5)), 0.0);
        assert!((value(1, Vec3::new(0.0, 0.0, 0.5)) - 1.0).abs() < 1e-12);
    }

    /// Off the lines between cells (where POV-Ray's folds can step outside,
    /// as at x = 3 in tiling 12), every value lies in [0, 1].
    #[test]
    fn every_tiling_stays_in_the_unit_interval() {
        for n in 1..=27 {
            for i in 0..400 {
                let q = Vec3::new(i as f64 * 0.173 - 30.0137, 0.0, i as f64 * 0.291 - 50.0213);
                let v = value(n, q);
                assert!((0.0..=1.0).contains(&v), "tiling {n} at {q:?}: {v}");
            }
        }
    }
}
