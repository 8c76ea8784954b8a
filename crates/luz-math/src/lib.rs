//! Small, dependency-free geometry for luz: 3-vectors, affine transforms,
//! rays and axis-aligned bounding boxes, all in `f64`.
//!
//! POV-Ray's space is left-handed (x right, y up, z into the screen); nothing
//! here depends on handedness except `Vec3::cross`, which is the usual
//! right-hand-rule formula, exactly as POV-Ray computes it.
#![deny(missing_docs)]

mod bounds;
mod motion;
pub mod poly;
mod transform;
mod vector;

pub use bounds::Bounds3;
pub use motion::{Motion, Step, TimedTransform};
pub use transform::{Matrix4, Transform};
pub use vector::Vec3;

/// A ray `origin + t * direction`; `direction` need not be normalised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point, world or object space depending on context.
    pub origin: Vec3,
    /// Direction; its length sets the unit of `t`.
    pub direction: Vec3,
    /// The moment the ray samples (motion blur); 0 for still images.
    pub time: f64,
}

impl Ray {
    /// A ray from `origin` along `direction`.
    pub fn new(origin: Vec3, direction: Vec3) -> Ray {
        Ray {
            origin,
            direction,
            time: 0.0,
        }
    }
    /// A ray from `origin` along `direction` at `time`.
    pub fn at_time(origin: Vec3, direction: Vec3, time: f64) -> Ray {
        Ray {
            origin,
            direction,
            time,
        }
    }
    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f64) -> Vec3 {
        self.origin + self.direction * t
    }
}

/// Solve `a x^2 + b x + c = 0`; returns the real roots in ascending order.
pub fn solve_quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let r = -c / b;
        return Some((r, r));
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // Numerically stable form (Press et al., Numerical Recipes 5.6).
    let q = if b < 0.0 {
        -0.5 * (b - sq)
    } else {
        -0.5 * (b + sq)
    };
    let (r0, r1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if r0 < r1 { (r0, r1) } else { (r1, r0) })
}

/// Real roots of the quartic `x^4 + b x^3 + c x^2 + d x + e = 0` (monic), unsorted,
/// found by Ferrari's method and polished with Newton steps.
pub fn solve_quartic(b: f64, c: f64, d: f64, e: f64, roots: &mut [f64; 4]) -> usize {
    // Depress: x = y - b/4  ->  y^4 + p y^2 + q y + r = 0
    let b2 = b * b;
    let p = c - 3.0 * b2 / 8.0;
    let q = d - b * c / 2.0 + b2 * b / 8.0;
    let r = e - b * d / 4.0 + b2 * c / 16.0 - 3.0 * b2 * b2 / 256.0;
    let shift = -b / 4.0;
    let mut n = 0;
    let mut push = |y: f64, n: &mut usize| {
        if *n < 4 {
            roots[*n] = y + shift;
            *n += 1;
        }
    };
    if q.abs() < 1e-12 {
        // Biquadratic.
        if let Some((z0, z1)) = solve_quadratic(1.0, p, r) {
            for z in [z0, z1] {
                if z >= 0.0 {
                    let s = z.sqrt();
                    push(s, &mut n);
                    push(-s, &mut n);
                }
            }
        }
    } else {
        // Resolvent cubic: m^3 + p m^2 + (p^2/4 - r) m - q^2/8 = 0, need m > 0.
        let m = largest_cubic_root(p, p * p / 4.0 - r, -q * q / 8.0);
        if m > 0.0 {
            let s = (2.0 * m).sqrt();
            for (sign, sq) in [(1.0, s), (-1.0, -s)] {
                let _ = sign;
                // y^2 - sq y + (p/2 + m + q/(2 sq))... for both signs of sq
                let c0 = p / 2.0 + m - q / (2.0 * sq);
                if let Some((y0, y1)) = solve_quadratic(1.0, sq, c0) {
                    push(y0, &mut n);
                    push(y1, &mut n);
                }
            }
        }
    }
    // Newton polish on the original polynomial.
    for root in roots.iter_mut().take(n) {
        let mut x = *root;
        for _ in 0..3 {
            let f = (((x + b) * x + c) * x + d) * x + e;
            let df = ((4.0 * x + 3.0 * b) * x + 2.0 * c) * x + d;
            if df.abs() < 1e-300 {
                break;
            }
            let nx = x - f / df;
            if !nx.is_finite() {
                break;
            }
            x = nx;
        }
        *root = x;
    }
    n
}

/// The largest real root of `x^3 + a x^2 + b x + c = 0`.
fn largest_cubic_root(a: f64, b: f64, c: f64) -> f64 {
    let q = (a * a - 3.0 * b) / 9.0;
    let r = (2.0 * a * a * a - 9.0 * a * b + 27.0 * c) / 54.0;
    let q3 = q * q * q;
    let mut x = if r * r < q3 {
        let theta = (r / q3.sqrt()).clamp(-1.0, 1.0).acos();
        let sq = -2.0 * q.sqrt();
        // The three roots; the largest is with cos(theta/3).
        let r0 = sq * (theta / 3.0).cos() - a / 3.0;
        let r1 = sq * ((theta + 2.0 * std::f64::consts::PI) / 3.0).cos() - a / 3.0;
        let r2 = sq * ((theta - 2.0 * std::f64::consts::PI) / 3.0).cos() - a / 3.0;
        r0.max(r1).max(r2)
    } else {
        let big_a = -r.signum() * (r.abs() + (r * r - q3).sqrt()).cbrt();
        let big_b = if big_a != 0.0 { q / big_a } else { 0.0 };
        big_a + big_b - a / 3.0
    };
    for _ in 0..2 {
        let f = ((x + a) * x + b) * x + c;
        let df = (3.0 * x + 2.0 * a) * x + b;
        if df.abs() < 1e-300 {
            break;
        }
        x -= f / df;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots() {
        let (a, b) = solve_quadratic(1.0, -3.0, 2.0).unwrap();
        assert!((a - 1.0).abs() < 1e-12 && (b - 2.0).abs() < 1e-12);
        assert!(solve_quadratic(1.0, 0.0, 1.0).is_none());
    }

    #[test]
    fn quartic_roots() {
        // (x-1)(x-2)(x+3)(x-0.5)
        let coeffs = poly_from_roots(&[1.0, 2.0, -3.0, 0.5]);
        let mut r = [0.0; 4];
        let n = solve_quartic(coeffs[0], coeffs[1], coeffs[2], coeffs[3], &mut r);
        assert_eq!(n, 4);
        let mut got = r.to_vec();
        got.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (g, w) in got.iter().zip([-3.0, 0.5, 1.0, 2.0]) {
            assert!((g - w).abs() < 1e-9, "{got:?}");
        }
        // x^4 + 1 has no real roots
        assert_eq!(solve_quartic(0.0, 0.0, 0.0, 1.0, &mut r), 0);
    }

    fn poly_from_roots(rs: &[f64; 4]) -> [f64; 4] {
        // monic coefficients b, c, d, e
        let mut p = vec![1.0];
        for &root in rs {
            let mut np = vec![0.0; p.len() + 1];
            for (i, &c) in p.iter().enumerate() {
                np[i] += c;
                np[i + 1] -= c * root;
            }
            p = np;
        }
        [p[1], p[2], p[3], p[4]]
    }
}
