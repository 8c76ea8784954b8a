//! The fractal patterns `mandel`, `julia` and `magnet`, as POV-Ray 3.7
//! evaluates them: escape-time iterations over the pattern point's x and y,
//! the value of an escaping point given by the `exterior` rule, of a point
//! that never escapes by the `interior` rule.

use luz_math::Vec3;
use luz_scene::{Fractal, FractalKind};

/// The value of fractal `f` at pattern-space point `q` (only x and y count).
pub fn value(f: &Fractal, q: Vec3) -> f64 {
    match f.kind {
        FractalKind::Mandel => power(f, q.x, q.y, q.x, q.y),
        FractalKind::Julia(cr, ci) => power(f, q.x, q.y, cr, ci),
        FractalKind::Magnet1Mandel => magnet(f, false, 0.0, 0.0, q.x, q.y, 10000.0),
        FractalKind::Magnet1Julia(cr, ci) => {
            magnet(f, false, q.x, q.y, cr, ci, q.x * q.x + q.y * q.y)
        }
        FractalKind::Magnet2Mandel => magnet(f, true, 0.0, 0.0, q.x, q.y, 10000.0),
        FractalKind::Magnet2Julia(cr, ci) => {
            magnet(f, true, q.x, q.y, cr, ci, q.x * q.x + q.y * q.y)
        }
    }
}

/// z ← zⁿ + c from z = (a, b), escaping beyond |z| = 2. Exponents 2 to 4 use
/// POV-Ray's expanded products, higher ones its binomial sums of `pow` terms,
/// so that values agree with its renders to the last bit.
fn power(f: &Fractal, mut a: f64, mut b: f64, cr: f64, ci: f64) -> f64 {
    let mut mindist2 = a * a + b * b;
    let n = f.exponent;
    let coeffs = if n > 4 {
        signed_binomials(n)
    } else {
        Vec::new()
    };
    for it in 0..f.iterations {
        let (a2, b2) = (a * a, b * b);
        (a, b) = match n {
            3 => (a2 * a - 3.0 * a * b2 + cr, 3.0 * a2 * b - b2 * b + ci),
            4 => (
                a2 * a2 - 6.0 * a2 * b2 + b2 * b2 + cr,
                4.0 * (a2 * a * b - a * b2 * b) + ci,
            ),
            n if n > 4 => {
                let (re, im) = binomial_power(a, b, &coeffs);
                (re + cr, im + ci)
            }
            _ => (a2 - b2 + cr, 2.0 * a * b + ci),
        };
        let dist2 = a * a + b * b;
        mindist2 = mindist2.min(dist2);
        if dist2 > 4.0 {
            return exterior(f, it, a, b);
        }
    }
    interior(f, a, b, mindist2)
}

/// (a + bi)ⁿ as the sums of `pow` terms over `coeffs`, row n of
/// [`signed_binomials`].
fn binomial_power(a: f64, b: f64, coeffs: &[f64]) -> (f64, f64) {
    let n = (coeffs.len() - 1) as f64;
    let mut re = a.powf(n);
    let mut im = 0.0;
    for (k, &c) in coeffs.iter().enumerate().skip(1) {
        let t = c * a.powf(n - k as f64) * b.powf(k as f64);
        if k % 2 == 0 {
            re += t;
        } else {
            im += t;
        }
    }
    (re, im)
}

/// The binomial coefficients of row `n` with the signs of the powers of i
/// they multiply: C(n, k) · (−1 when k mod 4 is 2 or 3).
fn signed_binomials(n: u32) -> Vec<f64> {
    let mut row = vec![1.0f64];
    for _ in 0..n {
        let mut next = vec![1.0; row.len() + 1];
        for k in 1..row.len() {
            next[k] = row[k - 1] + row[k];
        }
        row = next;
    }
    for (k, c) in row.iter_mut().enumerate() {
        if k & 2 != 0 {
            *c = -*c;
        }
    }
    row
}

/// POV-Ray's magnet iterations from z = (a, b) with parameter (cr, ci):
/// formula 1, z ← ((z² + c − 1) / (2z + c − 2))², or formula 2 (`cubic`),
/// z ← ((z³ + 3(c−1)z + (c−1)(c−2)) / (3z² + 3(c−2)z + (c−1)(c−2) + 1))².
/// A point escapes beyond |z|² = 10000 or when it comes within 0.01 of 1.
fn magnet(f: &Fractal, cubic: bool, mut a: f64, mut b: f64, cr: f64, ci: f64, min0: f64) -> f64 {
    let mut mindist2 = min0;
    let (c1r, c2r) = (cr - 1.0, cr - 2.0);
    let c1c2r = c1r * c2r - ci * ci;
    let c1c2i = (c1r + c2r) * ci;
    let (mut a2, mut b2) = (a * a, b * b);
    for it in 0..f.iterations {
        let (nr, ni, dr, di) = if cubic {
            (
                a2 * a - 3.0 * a * b2 + 3.0 * (a * c1r - b * ci) + c1c2r,
                3.0 * a2 * b - b2 * b + 3.0 * (a * ci + b * c1r) + c1c2i,
                3.0 * (a2 - b2) + 3.0 * (a * c2r - b * ci) + c1c2r + 1.0,
                6.0 * a * b + 3.0 * (a * ci + b * c2r) + c1c2i,
            )
        } else {
            (
                a2 - b2 + cr - 1.0,
                2.0 * a * b + ci,
                2.0 * a + cr - 2.0,
                2.0 * b + ci,
            )
        };
        let d = dr * dr + di * di;
        let qa = (nr * dr + ni * di) / d;
        let qb = (ni * dr - nr * di) / d;
        let qb2 = qb * qb;
        b = 2.0 * qa * qb;
        a = qa * qa - qb2;
        a2 = a * a;
        b2 = b * b;
        let dist2 = a2 + b2;
        mindist2 = mindist2.min(dist2);
        let am1 = a - 1.0;
        if dist2 > 10000.0 || am1 * am1 + b2 < 1.0 / 10000.0 {
            return exterior(f, it, a, b);
        }
    }
    interior(f, a, b, mindist2)
}

/// The value of a point that escaped at iteration `it` (from 0) at (a, b).
fn exterior(f: &Fractal, it: u32, a: f64, b: f64) -> f64 {
    let (kind, k) = f.exterior;
    match kind {
        0 => k,
        1 => f64::from(it) / f64::from(f.iterations),
        2 => a * k,
        3 => b * k,
        4 => a * a * k,
        5 => b * b * k,
        6 => (a * a + b * b).sqrt() * k,
        7 | 8 => {
            // POV-Ray takes the factor as an unsigned modulus.
            let m = k as u32 + u32::from(kind == 8);
            if m == 0 || k == 0.0 {
                0.0
            } else {
                f64::from(it % m) / k
            }
        }
        _ => 0.0,
    }
}

/// The value of a point still bound after every iteration, at (a, b), the
/// least squared distance from the origin along the way `mindist2`.
fn interior(f: &Fractal, a: f64, b: f64, mindist2: f64) -> f64 {
    let (kind, k) = f.interior;
    match kind {
        0 => k,
        1 => mindist2.sqrt() * k,
        2 => a * k,
        3 => b * k,
        4 => a * a * k,
        5 => b * b * k,
        // POV-Ray scales only b² here.
        6 => a * a + b * b * k,
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binomials_carry_the_powers_of_i() {
        assert_eq!(signed_binomials(5), vec![1.0, 5.0, -10.0, -10.0, 5.0, 1.0]);
    }

    #[test]
    fn binomial_sums_are_complex_powers() {
        for &(a, b) in &[(0.1, 0.2), (-0.5, 0.4), (0.3, -0.6), (1.7, 0.9)] {
            let (a2, b2) = (a * a, b * b);
            let (re, im) = binomial_power(a, b, &signed_binomials(3));
            assert!((re - (a2 * a - 3.0 * a * b2)).abs() < 1e-12);
            assert!((im - (3.0 * a2 * b - b2 * b)).abs() < 1e-12);
            let (re, im) = binomial_power(a, b, &signed_binomials(4));
            assert!((re - (a2 * a2 - 6.0 * a2 * b2 + b2 * b2)).abs() < 1e-12);
            assert!((im - 4.0 * (a2 * a * b - a * b2 * b)).abs() < 1e-12);
        }
        let mut f = Fractal::new(FractalKind::Mandel, 30);
        // The centre of the set never escapes: the interior value.
        f.exponent = 7;
        assert_eq!(value(&f, Vec3::ZERO), 1.0);
        // Far points escape at once.
        assert_eq!(value(&f, Vec3::new(3.0, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn magnet_escapes_near_one() {
        let f = Fractal::new(FractalKind::Magnet1Mandel, 50);
        // From p = 100 the orbit reaches 1 at the second iteration.
        let v = value(&f, Vec3::new(100.0, 0.0, 0.0));
        assert!((v - 1.0 / 50.0).abs() < 1e-12, "{v}");
    }
}
