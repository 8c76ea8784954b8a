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

// The angles of the Penrose tilings, as POV-Ray's constants give them.
const SIN18: f64 = 0.309_016_994_374_947_4;
const SIN36: f64 = 0.587_785_252_292_473_1;
const SIN54: f64 = 0.809_016_994_374_947_4;
const SIN72: f64 = 0.951_056_516_295_153_6;
const SIN108: f64 = SIN72;
const SIN144: f64 = SIN36;
const COS18: f64 = SIN72;
const COS36: f64 = SIN54;
const COS72: f64 = SIN18;
const COS108: f64 = -COS72;
const COS144: f64 = -COS36;
const SIN162: f64 = SIN18;
const COS162: f64 = -COS18;
const TAN18: f64 = 0.324_919_696_232_906_3;
const TAN36: f64 = 0.726_542_528_005_360_9;
const TAN54: f64 = 1.376_381_920_471_173_5;
const TAN126: f64 = -TAN54;
const TAN162: f64 = -TAN18;
const TAN72: f64 = 3.077_683_537_175_253_4;
const TAN108: f64 = -TAN72;
const TAN144: f64 = -TAN36;
const PHI: f64 = 1.618_033_988_749_895;
const INVPHI: f64 = 0.618_033_988_749_894_8;
const SQRPHI: f64 = 2.618_033_988_749_895;
const INVSQRPHI: f64 = 0.381_966_011_250_105_1;
/// How far the Penrose values keep off one half, on either side.
const TILING_EPSILON: f64 = 1e-6;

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
        18 => rectangle_pair(x, z),
        19 => hexa_tri(x, z, true),
        20 => hexa_tri(x, z, false),
        21 => square_tri(x, z),
        22 => dodeca_tri(x, z),
        23 => dodeca_hex(x, z, false),
        24 => dodeca_hex(x, z, true),
        25 => penrose_pentagons(x, z),
        26 => penrose(x, z, false),
        27 => penrose(x, z, true),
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

/// 18: pairs of 2 × 1 rectangles, lying pairs beside standing ones, over a
/// 4 × 4 block; standing ones in [0, ½], lying ones in [½, 1].
fn rectangle_pair(x: f64, z: f64) -> f64 {
    let mut x = wrap(x, 4.0);
    let mut z = wrap(z, 4.0);
    let (dx, dz, lying) = match x as i32 + 4 * z as i32 {
        0 | 4 => (0.0, 1.0, true),
        1 | 5 => (1.0, 1.0, true),
        2 | 3 => (3.0, 0.0, false),
        6 | 7 => (3.0, 1.0, false),
        8 | 9 => (1.0, 2.0, false),
        12 | 13 => (1.0, 3.0, false),
        10 | 14 => (2.0, 3.0, true),
        11 | 15 => (3.0, 3.0, true),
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
    ((fx.max(fz) + delta) / 2.0).abs()
}

/// A point of the triangle grid of unit side folded into one half triangle:
/// the larger of its two edge distances, and `delta` flipped for each
/// mirror that changes the triangle's direction.
fn triangle_fold(x: f64, z: f64, mut delta: u32) -> (f64, u32) {
    let mut x = x - x.floor();
    let mut z = wrap(z, SQRT3);
    if z > SQRT3_2 {
        z = SQRT3 - z;
        delta = 1 - delta;
    }
    if x > 0.5 {
        x = 1.0 - x;
    }
    if x != 0.0 {
        if z / x > SQRT3 {
            z = SQRT3_2 - z;
            x = 0.5 - x;
            delta = 1 - delta;
        }
    } else {
        z = SQRT3_2 - z;
        x = 0.5;
        delta = 1 - delta;
    }
    let d1 = 1.0 - z * 2.0 * SQRT3;
    let d2 = 1.0 - (SQRT3 * x - z) * SQRT3;
    (d1.max(d2), delta)
}

/// 19 and 20: hexagons each ringed by triangles, the rows sheared to the
/// right (19) or the left (20); triangles in [0, ⅔], hexagons in [⅔, 1].
fn hexa_tri(x: f64, z: f64, right: bool) -> f64 {
    // POV-Ray's integer row counts: truncated, then one less below zero.
    let mut rows = (z / SQRT3_2) as i32 / 3;
    if z < 0.0 {
        rows -= 1;
    }
    let shear = f64::from(rows) / 2.0;
    let mut x = if right { x + shear } else { x - shear };
    let mut z = wrap(z, 3.0 * SQRT3_2);
    x = wrap(x + 7.0, 7.0);
    if right {
        if x > 4.5 && z > SQRT3 {
            x -= 4.5;
            z -= SQRT3_2;
        }
        if x > 5.0 && z < SQRT3_2 {
            x -= 5.0;
            z += SQRT3;
        }
        if x > 2.5 && z < SQRT3 {
            x -= 2.5;
            z += SQRT3_2;
        }
    } else {
        if x > 2.0 && z < SQRT3_2 {
            x -= 2.0;
            z += SQRT3;
        }
        if x > 4.5 && z < SQRT3 {
            x -= 4.5;
            z += SQRT3_2;
        }
        if x > 2.5 && z > SQRT3 {
            x -= 2.5;
            z -= SQRT3_2;
        }
    }
    let mut delta = 0;
    let mut row = (z / SQRT3_2) as i32;
    if row == 2 {
        row = 1;
        z = 2.0 * SQRT3 - z;
        delta = 1 - delta;
    }
    if row == 0 || x > 2.0 || z + SQRT3 * x < SQRT3 || SQRT3 * x - z > SQRT3 {
        let (d, delta) = triangle_fold(x, z, delta);
        return (f64::from(delta) + d) / 3.0;
    }
    let z = z - SQRT3_2;
    let x = if x > 1.0 { 2.0 - x } else { x };
    let d1 = 2.0 + 2.0 * (z * SQRT3);
    let d2 = 2.0 + 2.0 * (SQRT3 * x + z - SQRT3_2) * SQRT3_2;
    (5.0 - d1.min(d2)).max(2.000_001) / 3.0
}

/// 21: squares and triangles (3.3.4.3.4): each of the four triangle
/// directions in its sixth from 0, the squares of the two directions in
/// [⅔, ⅚] and [⅚, 1].
fn square_tri(x: f64, z: f64) -> f64 {
    let p = 1.0 + SQRT3;
    let mut x = wrap(x, p);
    let mut z = wrap(z, p);
    let (mut delta, mut beta) = (0, 0);
    if z > 0.5 + SQRT3_2 {
        z = p - z;
        delta = 1 - delta;
    }
    if x > 0.5 + SQRT3_2 {
        x = p - x;
        delta = 1 - delta;
        beta = 1;
    }
    let x_flop = 2.0 * x + (SQRT3 - 1.0) * 2.0 * z / (SQRT3 + 1.0) > SQRT3;
    let z_flop = 2.0 * z * SQRT3 + (SQRT3 - 3.0) * 2.0 * x / (SQRT3 + 1.0) > SQRT3;
    let h = SQRT3_2 + 0.5;
    let gamma = match (x_flop, z_flop) {
        (false, false) => 2 * beta,
        (true, false) => {
            (x, z) = (z, h - x);
            if beta == 1 {
                1 + 2 * delta
            } else {
                3 - 2 * delta
            }
        }
        (false, true) => {
            (x, z) = (h - z, x);
            if beta == 1 {
                3 - 2 * delta
            } else {
                1 + 2 * delta
            }
        }
        (true, true) => {
            (x, z) = (h - x, h - z);
            if beta == 1 {
                0
            } else {
                2
            }
        }
    };
    if x == 0.0 {
        x = 0.0;
        z = 0.0;
    }
    let slope = z * 2.0 * SQRT3 - SQRT3 + x * 2.0;
    if slope < 0.0 {
        let d1 = -1.5 / SQRT3 * slope;
        let d2 = 2.0 * x * SQRT3;
        return (f64::from(gamma) + 1.0 - d1.min(d2)) / 6.0;
    }
    let s = (slope * (1.5 / SQRT3)).min(1.0);
    if delta == 1 {
        ((6.0 - s) / 6.0).clamp(5.000_001 / 6.0, 1.0)
    } else {
        ((5.0 - s) / 6.0).clamp(4.000_001 / 6.0, 5.0 / 6.0)
    }
}

/// 22: dodecagons with triangles between them (3.12.12); the triangles of
/// the two directions in [0, ⅓] and [⅓, ⅔], the dodecagons in [⅔, 1].
fn dodeca_tri(x: f64, z: f64) -> f64 {
    let mut x = wrap(x, 2.0 + SQRT3);
    let mut z = wrap(z, 3.0 + 2.0 * SQRT3);
    let mut toggle = 0.0;
    if z > SQRT3 + 1.5 {
        z -= SQRT3 + 1.5;
        x += if x < 1.0 + SQRT3_2 { 1.0 } else { -1.0 } * (1.0 + SQRT3_2);
    }
    if x > 1.0 + SQRT3_2 {
        x = 2.0 + SQRT3 - x;
    }
    if z > 1.0 + SQRT3_2 {
        z = 2.0 + SQRT3 - z;
        toggle = 1.0 - toggle;
    }
    let mut d2 = x - SQRT3_2 - 0.5 + z * SQRT3;
    if d2 < 0.0 {
        let (tx, tz) = (x, z);
        x = (1.0 + SQRT3) / 4.0 + 0.5 * tx - SQRT3_2 * tz;
        z = (3.0 + SQRT3) / 4.0 - SQRT3_2 * tx - 0.5 * tz;
        d2 = -d2;
    }
    let d1 = z * 3.0;
    let d3 = (z - SQRT3_2 - 0.5 + x * SQRT3) * SQRT3;
    let d2 = d2 * SQRT3;
    let d4 = x * 3.0;
    if d3 < 0.0 {
        (d3.max(-1.0) + 1.0 + toggle) / 3.0
    } else {
        let m = d1.min(d2).min(d3).min(d4).min(1.0);
        (3.000_000_1 - m) / 3.0
    }
}

/// 23 and 24: dodecagons, hexagons and squares (4.6.12); 23 gives hexagons
/// [0, ⅓], squares [⅓, ⅔] and dodecagons [⅔, 1]; 24 (`five`) tells the
/// squares of the two slants apart, in fifths.
fn dodeca_hex(x: f64, z: f64, five: bool) -> f64 {
    let mut x = wrap(x, 3.0 + SQRT3);
    let mut z = wrap(z, 3.0 + 3.0 * SQRT3);
    let (mut mir_x, mut mir_z) = (0u32, 0u32);
    if z > 1.5 * SQRT3 + 1.5 {
        z -= 1.5 * SQRT3 + 1.5;
        x += if x < 1.5 + SQRT3_2 { 1.0 } else { -1.0 } * (1.5 + SQRT3_2);
    }
    if x > 1.5 + SQRT3_2 {
        x = 3.0 + SQRT3 - x;
        mir_x = 1 - mir_x;
    }
    if z > 1.0 + SQRT3 {
        z = 2.0 + 2.0 * SQRT3 - z;
        mir_z = 1 - mir_z;
    }
    if x - SQRT3_2 - 1.5 + z * SQRT3 < 0.0 {
        let (tx, tz) = (x, z);
        x = (3.0 + SQRT3) / 4.0 + 0.5 * tx - SQRT3_2 * tz;
        z = (3.0 + 3.0 * SQRT3) / 4.0 - SQRT3_2 * tx - 0.5 * tz;
    }
    let d2 = x - SQRT3_2 - 2.5 + z * SQRT3;
    let d1 = z * 2.0 - SQRT3;
    let d3 = z - 1.5 * SQRT3 - 0.5 + x * SQRT3;
    let d4 = (x - 0.5) * 2.0;
    let v = if d2 >= 0.0 && d1 >= 0.0 && d3 >= 0.0 && d4 >= 0.0 {
        // A dodecagon.
        let m = d1.min(d2).min(d3).min(d4).min(1.0);
        if five {
            5.000_001 - m
        } else {
            3.000_001 - m
        }
    } else {
        let d5 = 2.0 * z - 2.0 * SQRT3 - 1.0;
        if d5 >= 0.0 {
            2.0 - d5.min(-d4)
        } else {
            let d6 = SQRT3 * x - z - SQRT3_2 + 0.5;
            let d7 = d6 - 2.0;
            match (d6 >= 0.0, d7 >= 0.0) {
                // The hexagon on the left.
                (false, false) => 1.0 - (-d6).min(-d3).min(-d5).min(1.0),
                // The hexagon below.
                (true, true) => 1.0 - d7.min(-d1).min(1.0),
                // A slanted square.
                _ => {
                    let m = d6.min(-d2).min(-d7);
                    if five {
                        f64::from((mir_z + mir_x) % 2) + 3.0 - m
                    } else {
                        2.0 - m
                    }
                }
            }
        }
    };
    v / if five { 5.0 } else { 3.0 }
}

/// 26 and 27: Penrose's kites and darts (26) or rhombs (27), a sun at the
/// origin: the point folded into one of the ten half-tiles around it, then
/// into the half-tile it lies in, level by level of the deflation. Kites
/// (fat rhombs) in [½, 1], darts (thin rhombs) in [0, ½].
fn penrose(x: f64, z: f64, rhombs: bool) -> f64 {
    let r = (x * x + z * z).sqrt();
    if r <= 1e-10 {
        return 1.0;
    }
    let mut x = x;
    let mut z = z.abs();
    if x < r * COS36 {
        let (sin, cos) = if x < r * COS108 {
            (SIN144, COS144)
        } else {
            (SIN72, COS72)
        };
        let rx = x * cos + z * sin;
        let rz = z * cos - x * sin;
        x = rx;
        z = rz.abs();
    }
    if rhombs {
        x *= INVPHI;
        z *= INVPHI;
    }
    let dist = (SIN108 * x - COS108 * z).abs() / COS18;
    let mut depth = 0.0f64.max((dist.ln() / SQRPHI.ln()).ceil()) as i32;
    let k = INVSQRPHI.powf(f64::from(depth));
    x *= k;
    z *= k;
    if depth % 2 == 1 {
        let rx = x * COS36 + z * SIN36;
        let rz = z * COS36 - x * SIN36;
        x = rx;
        z = rz.abs();
    }
    depth *= 2;
    half_kite(x, z, depth, rhombs)
}

/// The larger of three.
fn max3(a: f64, b: f64, c: f64) -> f64 {
    a.max(b).max(c)
}

/// A point in a half kite (or half fat rhomb) `depth` deflations above the
/// tiles it is made of.
fn half_kite(x: f64, z: f64, depth: i32, rhombs: bool) -> f64 {
    let mut x = x;
    let mut z = z.abs();
    if depth > 0 {
        if z < (x - INVPHI) * TAN144 {
            return half_dart(x * PHI, z * PHI, depth - 1, rhombs);
        }
        x -= COS36;
        z -= SIN36;
        let rx = x * COS108 - z * SIN108;
        let rz = z * COS108 + x * SIN108;
        return half_kite(rx * PHI, rz * PHI, depth - 1, rhombs);
    }
    // POV-Ray's empirical scales of the edge distances.
    if rhombs {
        if z < (x - INVPHI) * TAN72 {
            let d1 = (SIN72 * (x - INVPHI) - COS72 * z).abs() * 5.55;
            let d2 = (SIN108 * (x - 1.0) - COS108 * z).abs() * 5.55;
            max3(1.0 - d1 / 2.0, 1.0 - d2 / 2.0, 0.5 + TILING_EPSILON)
        } else {
            let d1 = z.abs() * 5.55;
            let d2 = (SIN72 * (x - INVPHI) - COS72 * z).abs() * 5.55;
            max3(0.5 - d1 / 2.0, 0.5 - d2 / 2.0, 0.0).min(0.5 - TILING_EPSILON)
        }
    } else {
        let d1 = (SIN36 * x - COS36 * z).abs() * 4.46;
        let d2 = (SIN108 * (x - 1.0) - COS108 * z).abs() * 4.46;
        max3(0.5 - d1 / 2.0, 0.5 - d2 / 2.0, 0.0).min(0.5 - TILING_EPSILON)
    }
}

/// A point in a half dart (or half thin rhomb); see [`half_kite`].
fn half_dart(x: f64, z: f64, depth: i32, rhombs: bool) -> f64 {
    let mut x = x;
    let z = z.abs();
    if depth > 0 {
        if z < (x - INVPHI) * TAN108 {
            let rx = x * COS36 + z * SIN36;
            let rz = z * COS36 - x * SIN36;
            return half_kite(rx * PHI, rz * PHI, depth - 1, rhombs);
        }
        x -= 1.0;
        let rx = x * COS144 + z * SIN144;
        let rz = z * COS144 - x * SIN144;
        return half_dart(rx * PHI, rz * PHI, depth - 1, rhombs);
    }
    if rhombs {
        let d1 = (SIN36 * x - COS36 * z).abs() * 5.55;
        let d2 = (SIN144 * (x - 1.0) - COS144 * z).abs() * 5.55;
        max3(0.5 - d1 / 2.0, 0.5 - d2 / 2.0, 0.0).min(0.5 - TILING_EPSILON)
    } else {
        let d1 = z.abs() * 4.46;
        let d2 = (SIN144 * (x - 1.0) - COS144 * z).abs() * 4.46;
        max3(1.0 - d1 / 2.0, 1.0 - d2 / 2.0, 0.5 + TILING_EPSILON)
    }
}

/// 25: Penrose's first tiling, of pentagons (three kinds, by how they sit),
/// pentagrams, boats and diamonds, each kind in its sixth of the values:
/// the point folded by the five-fold symmetry about the origin, then down
/// the deflation levels, four per step of √φ⁴.
fn penrose_pentagons(x: f64, z: f64) -> f64 {
    let r = (x * x + z * z).sqrt();
    if r <= 1e-10 {
        return 1.0;
    }
    let (mut x, mut z) = (x, z);
    pentagon_symmetry(&mut x, &mut z, r);
    let dist = x * 2.0 * TAN36;
    let depth = 0.0f64.max((dist.ln() / (SQRPHI * SQRPHI).ln()).ceil()) as i32;
    let k = (INVSQRPHI * INVSQRPHI).powf(f64::from(depth));
    pentagon1(x * k, z * k, depth * 4)
}

/// Folds (x, z), at distance `r` from the origin, into the wedge of ±36°
/// about +x by the pentagon's mirrors.
fn pentagon_symmetry(x: &mut f64, z: &mut f64, r: f64) {
    *z = z.abs();
    if *x < r * COS36 {
        let (sin, cos) = if *x < r * COS108 {
            (SIN144, COS144)
        } else {
            (SIN72, COS72)
        };
        let rx = *x * cos + *z * sin;
        let rz = *z * cos - *x * sin;
        *x = rx;
        *z = rz.abs();
    }
}

/// [`pentagon_symmetry`] about the point's own distance.
fn pentagon_fold(x: &mut f64, z: &mut f64) {
    let r = (*x * *x + *z * *z).sqrt();
    pentagon_symmetry(x, z, r);
}

/// Distance from a folded pentagon's edge, on POV-Ray's empirical scale.
fn pentagon_dist(x: f64) -> f64 {
    (x - 0.5 / TAN36).abs() * 5.55 * INVPHI
}

/// `v` kept inside band `k` of six, a hair off its ends.
fn band(v: f64, k: f64) -> f64 {
    v.max((k - 1.0) / 6.0 + if k > 1.0 { TILING_EPSILON } else { 0.0 })
        .min(k / 6.0 - TILING_EPSILON)
}

fn pentagon1(x: f64, z: f64, depth: i32) -> f64 {
    let (mut x, mut z) = (x, z.abs());
    pentagon_fold(&mut x, &mut z);
    if depth > 0 {
        if z < (x - 0.5 / TAN36) * TAN54 + 0.5 {
            let rx = x - 0.5 / TAN36 - INVPHI * 0.5 * COS72 / SIN36;
            return pentagon2(rx * PHI, z * PHI, depth - 1, false);
        }
        let rx = x * COS36 + z * SIN36;
        let rz = z * COS36 - x * SIN36;
        return star(rx * PHI, rz * PHI, depth - 1);
    }
    band(1.0 / 6.0 - pentagon_dist(x) / 6.0, 1.0)
}

fn pentagon2(x: f64, z: f64, depth: i32, inside_quad: bool) -> f64 {
    let (mut x, mut z) = (x, z.abs());
    if depth > 0 {
        if inside_quad {
            if z < (x - INVSQRPHI * 0.5 / SIN36) * TAN54 {
                return pentagon1((x - 0.5 / SIN36) * PHI, z * PHI, depth - 1);
            }
            if z < (x - INVSQRPHI * 0.5 / SIN36) * TAN162 {
                return diamond(-x * PHI, z * PHI, depth - 1, true);
            }
            let rx = x * COS108 - z * SIN108 + INVPHI * 0.5 / SIN36;
            let rz = z * COS108 + x * SIN108;
            return pentagon2(rx * PHI, rz * PHI, depth - 1, true);
        }
        if z < (x + 0.5 / SIN36) * TAN18 {
            let rx = x + 0.5 / SIN36 - INVSQRPHI * 0.5 / SIN36;
            return diamond(rx * PHI, z * PHI, depth - 1, false);
        }
        let rx = -(x * COS36 + z * SIN36) - COS72 * 0.5 / SIN36;
        let rz = (z * COS36 - x * SIN36) - SIN72 * 0.5 / SIN36;
        return pentagon3(rx * PHI, rz * PHI, depth - 1, false);
    }
    pentagon_fold(&mut x, &mut z);
    band(2.0 / 6.0 - pentagon_dist(x) / 6.0, 2.0)
}

fn pentagon3(x: f64, z: f64, depth: i32, inside_wedge: bool) -> f64 {
    let (mut x, mut z) = (x, z.abs());
    if depth > 0 {
        if inside_wedge && x > INVSQRPHI * 0.5 * COS72 / SIN36 {
            let rx = -(x - INVSQRPHI * 0.5 * COS72 / SIN36 - INVPHI * 0.5 / TAN36);
            return pentagon2(rx * PHI, z * PHI, depth - 1, true);
        }
        if !inside_wedge && x < 0.5 * COS108 / SIN36 {
            let rx = x * COS144 + z * SIN144 - 0.5 / SIN36;
            let rz = z * COS144 - x * SIN144;
            return pentagon2(rx * PHI, rz * PHI, depth - 1, false);
        }
        if !inside_wedge && z > (x - INVSQRPHI * 0.5 / SIN36) * TAN126 {
            let rx = -(x * COS36 - z * SIN36) - COS72 * 0.5 / SIN36;
            let rz = (z * COS36 + x * SIN36) - SIN72 * 0.5 / SIN36;
            return pentagon3(rx * PHI, rz * PHI, depth - 1, false);
        }
        return boat(x * PHI, z * PHI, depth - 1, inside_wedge);
    }
    pentagon_fold(&mut x, &mut z);
    band(3.0 / 6.0 - pentagon_dist(x) / 6.0, 3.0)
}

fn star(x: f64, z: f64, depth: i32) -> f64 {
    let z = z.abs();
    if depth > 0 {
        if x < INVPHI * 0.5 / TAN36 {
            return pentagon1(x * PHI, z * PHI, depth - 1);
        }
        let rx = -(x - INVPHI / TAN36);
        return pentagon3(rx * PHI, z * PHI, depth - 1, true);
    }
    let d = (SIN162 * (x - PHI * 0.5 / SIN36) - COS162 * z).abs() * 5.55 * INVPHI;
    band(4.0 / 6.0 - d / 6.0, 4.0)
}

fn boat(x: f64, z: f64, depth: i32, inside_wedge: bool) -> f64 {
    let z = z.abs();
    if depth > 0 {
        if inside_wedge && x > PHI * 0.5 * COS108 / SIN36 {
            return pentagon1(-x * PHI, z * PHI, depth - 1);
        }
        let (mut rx, rz) = if inside_wedge {
            (x, z)
        } else {
            (x * COS72 - z * SIN72, z * COS72 + x * SIN72)
        };
        rx += 0.5 / SIN36;
        return pentagon3(rx * PHI, rz * PHI, depth - 1, true);
    }
    let d1 = (x - INVPHI * 0.5 * COS72 / SIN36).abs() * 5.55 * INVPHI;
    let (mut x, mut z) = (-x, z);
    pentagon_fold(&mut x, &mut z);
    let d2 = (SIN162 * (x - PHI * 0.5 / SIN36) - COS162 * z).abs() * 5.55 * INVPHI;
    band(max3(5.0 / 6.0 - d1 / 6.0, 5.0 / 6.0 - d2 / 6.0, 0.0), 5.0)
}

fn diamond(x: f64, z: f64, depth: i32, side_a: bool) -> f64 {
    let z = z.abs();
    if depth > 0 {
        return if side_a {
            pentagon1(x * PHI, z * PHI, depth - 1)
        } else {
            pentagon3(x * PHI, z * PHI, depth - 1, true)
        };
    }
    let d = (SIN18 * (x + INVPHI * 0.5 / SIN36) - COS18 * z).abs() * 5.55 * INVPHI;
    band(1.0 - d / 6.0, 6.0)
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
