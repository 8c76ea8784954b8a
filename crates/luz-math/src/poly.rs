//! Real roots of univariate polynomials by Sturm sequences, as POV-Ray finds
//! the intersections of `poly`, `quartic` and `sturm` shapes: the sequence
//! counts the distinct roots in an interval, bisection isolates each one, and
//! a bracketed Newton iteration (falling back to bisection) polishes it.
//!
//! Coefficients run from the highest power down: `c[0] x^n + … + c[n]`.

/// The highest degree [`roots_in`] accepts (POV-Ray's `poly` goes to 35).
pub const MAX_DEGREE: usize = 35;

/// `p(x)` by Horner's rule, coefficients highest power first.
#[inline]
pub fn eval(c: &[f64], x: f64) -> f64 {
    c.iter().fold(0.0, |acc, &a| acc * x + a)
}

/// Real roots found by [`roots_in`], ascending.
#[derive(Clone, Copy, Debug)]
pub struct Roots {
    v: [f64; MAX_DEGREE],
    n: usize,
}

impl Roots {
    fn push(&mut self, x: f64) {
        if self.n < MAX_DEGREE {
            self.v[self.n] = x;
            self.n += 1;
        }
    }
}

impl std::ops::Deref for Roots {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.v[..self.n]
    }
}

/// A Sturm sequence: `p`, `p'`, then the negated remainders, one after the
/// other in a buffer of `N` coefficients (`(n + 1)(n + 2) / 2` for degree n).
struct Sturm<const N: usize> {
    coeffs: [f64; N],
    /// Where each polynomial starts in `coeffs`.
    start: [usize; MAX_DEGREE + 1],
    /// Each polynomial's degree.
    degree: [usize; MAX_DEGREE + 1],
    /// How many polynomials.
    len: usize,
}

impl<const N: usize> Sturm<N> {
    fn poly(&self, i: usize) -> &[f64] {
        &self.coeffs[self.start[i]..=self.start[i] + self.degree[i]]
    }

    fn new(p: &[f64]) -> Sturm<N> {
        let n = p.len() - 1;
        let mut s = Sturm {
            coeffs: [0.0; N],
            start: [0; MAX_DEGREE + 1],
            degree: [0; MAX_DEGREE + 1],
            len: 1,
        };
        s.coeffs[..=n].copy_from_slice(p);
        s.degree[0] = n;
        s.start[1] = n + 1;
        for (i, &a) in p[..n].iter().enumerate() {
            s.coeffs[n + 1 + i] = a * (n - i) as f64;
        }
        s.degree[1] = n - 1;
        s.len = 2;
        // Scale for the tolerance of a vanishing remainder.
        let scale = p.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        let mut r = [0.0; MAX_DEGREE + 1];
        while s.degree[s.len - 1] > 0 {
            let (a, b) = (s.len - 2, s.len - 1);
            let (da, db) = (s.degree[a], s.degree[b]);
            // Remainder of a / b.
            r[..=da].copy_from_slice(s.poly(a));
            let pb = s.poly(b);
            let lead = pb[0];
            for k in 0..=(da - db) {
                let q = r[k] / lead;
                for j in 0..=db {
                    r[k + j] -= q * pb[j];
                }
            }
            // The remainder's coefficients are r[da-db+1 ..= da].
            let rem = &r[da - db + 1..=da];
            let Some(first) = rem.iter().position(|v| v.abs() > 1e-12 * scale.max(1e-300)) else {
                // b divides a: repeated roots; the sequence ends here.
                break;
            };
            let rem = &rem[first..];
            let c = s.len;
            let at = s.start[b] + db + 1;
            s.start[c] = at;
            for (j, v) in rem.iter().enumerate() {
                s.coeffs[at + j] = -v;
            }
            s.degree[c] = rem.len() - 1;
            s.len += 1;
        }
        s
    }

    /// Sign changes of the sequence at `x`.
    fn changes(&self, x: f64) -> usize {
        let mut n = 0;
        let mut last = 0.0f64;
        for i in 0..self.len {
            let v = eval(self.poly(i), x);
            if v != 0.0 {
                if last != 0.0 && (v < 0.0) != (last < 0.0) {
                    n += 1;
                }
                last = v;
            }
        }
        n
    }
}

/// The distinct real roots of `p` (highest power first, degree at most
/// [`MAX_DEGREE`]) in the open interval `(lo, hi)`, ascending. Leading zero
/// coefficients lower the degree. Roots closer together than about
/// `1e-12 (hi - lo)` count as one. No allocation.
pub fn roots_in(p: &[f64], lo: f64, hi: f64) -> Roots {
    let mut out = Roots {
        v: [0.0; MAX_DEGREE],
        n: 0,
    };
    let Some(start) = p.iter().position(|&a| a != 0.0) else {
        return out;
    };
    let p = &p[start..];
    if p.len() < 2
        || p.len() > MAX_DEGREE + 1
        || lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less)
        || p.iter().any(|a| !a.is_finite())
    {
        return out;
    }
    if p.len() == 2 {
        let r = -p[1] / p[0];
        if r > lo && r < hi {
            out.push(r);
        }
        return out;
    }
    if p.len() == 3 {
        // A quadratic in closed form (the stable pair of formulas), each root
        // given one Newton step: the Sturm sequence would find the same two.
        let (a, b, c) = (p[0], p[1], p[2]);
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return out;
        }
        let q = -0.5 * (b + disc.sqrt().copysign(b));
        let (r1, r2) = if q == 0.0 {
            (0.0, 0.0)
        } else {
            let (u, v) = (q / a, c / q);
            (u.min(v), u.max(v))
        };
        let f = |x: f64| (a * x + b) * x + c;
        let newton = |x: f64| {
            let d = 2.0 * a * x + b;
            let y = x - f(x) / d;
            // Kept only where it comes closer (not across a near-double root).
            if d != 0.0 && f(y).abs() <= f(x).abs() {
                y
            } else {
                x
            }
        };
        for (i, r) in [r1, r2].into_iter().enumerate() {
            if i == 1 && (disc == 0.0 || r2 == r1) {
                break;
            }
            let r = newton(r);
            if r > lo && r < hi {
                out.push(r);
            }
        }
        return out;
    }
    // Clip the interval to Cauchy's bound on the roots' magnitude.
    let bound = 1.0 + p[1..].iter().fold(0.0f64, |m, a| m.max((a / p[0]).abs()));
    let (lo, hi) = (lo.max(-bound), hi.min(bound));
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return out;
    }
    if p.len() <= 9 {
        solve(&Sturm::<45>::new(p), p, lo, hi, &mut out);
    } else {
        solve(&Sturm::<703>::new(p), p, lo, hi, &mut out);
    }
    out
}

fn solve<const N: usize>(s: &Sturm<N>, p: &[f64], lo: f64, hi: f64, out: &mut Roots) {
    let (clo, chi) = (s.changes(lo), s.changes(hi));
    if clo > chi {
        let tol = 1e-12 * (hi - lo).max(1e-300);
        isolate(s, p, (lo, clo), (hi, chi), tol, 0, out);
    }
}

/// Bisect `(lo, hi)`, holding `clo - chi` roots, until each piece holds one.
fn isolate<const N: usize>(
    s: &Sturm<N>,
    p: &[f64],
    (lo, clo): (f64, usize),
    (hi, chi): (f64, usize),
    tol: f64,
    depth: u32,
    out: &mut Roots,
) {
    let n = clo.saturating_sub(chi);
    if n == 0 {
        return;
    }
    if n == 1 {
        if let Some(r) = polish(p, lo, hi) {
            out.push(r);
        }
        return;
    }
    if hi - lo <= tol || depth > 200 {
        // A cluster narrower than the tolerance: one root.
        out.push(0.5 * (lo + hi));
        return;
    }
    let mid = 0.5 * (lo + hi);
    let cm = s.changes(mid).clamp(chi, clo);
    isolate(s, p, (lo, clo), (mid, cm), tol, depth + 1, out);
    isolate(s, p, (mid, cm), (hi, chi), tol, depth + 1, out);
}

/// `p'(x)`, coefficients highest power first.
fn eval_derivative(p: &[f64], x: f64) -> f64 {
    let n = p.len() - 1;
    p[..n]
        .iter()
        .enumerate()
        .fold(0.0, |acc, (i, &a)| acc * x + a * (n - i) as f64)
}

/// The one root of `p` in `(lo, hi)` (isolated by the Sturm sequence), by
/// Newton's steps kept inside a shrinking sign bracket.
fn polish(p: &[f64], lo: f64, hi: f64) -> Option<f64> {
    let (mut a, mut b) = (lo, hi);
    let fb = eval(p, b);
    if fb == 0.0 {
        return Some(b);
    }
    // The Sturm count holds (lo, hi]: a root at `lo` itself belongs to the
    // piece on the left; step off it to find this piece's own.
    let mut fa = eval(p, a);
    let mut step = (hi - lo) * 1e-9;
    while fa == 0.0 && a < b {
        a = (lo + step).min(b);
        fa = eval(p, a);
        step *= 16.0;
    }
    if fa == 0.0 {
        return None;
    }
    if (fa < 0.0) == (fb < 0.0) {
        // An even-multiplicity root (a touch): no sign change to bracket.
        return touch(p, a, b);
    }
    let mut x = 0.5 * (a + b);
    for _ in 0..100 {
        let f = eval(p, x);
        if f == 0.0 {
            return Some(x);
        }
        if (f < 0.0) == (fa < 0.0) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        let mut next = x - f / eval_derivative(p, x);
        if !(next > a && next < b) {
            next = 0.5 * (a + b);
        }
        if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) || b - a <= 1e-15 * (1.0 + x.abs()) {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

/// A double root the sign test cannot bracket: where `|p|` is least in
/// `(a, b)`, if it is a root to rounding.
fn touch(p: &[f64], mut a: f64, mut b: f64) -> Option<f64> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..120 {
        let (x1, x2) = (b - g * (b - a), a + g * (b - a));
        if eval(p, x1).abs() < eval(p, x2).abs() {
            b = x2;
        } else {
            a = x1;
        }
    }
    let x = 0.5 * (a + b);
    let scale = p.iter().fold(0.0f64, |m, c| m.max(c.abs())) * (1.0 + x.abs()).powi(p.len() as i32);
    (eval(p, x).abs() <= 1e-9 * scale).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coefficients of `∏ (x - r)`, highest first.
    fn from_roots(roots: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in roots {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &a) in c.iter().enumerate() {
                n[i] += a;
                n[i + 1] -= a * r;
            }
            c = n;
        }
        c
    }

    #[test]
    fn finds_known_roots_of_every_degree() {
        let all = [-3.5, -1.25, -0.5, 0.1, 0.7, 1.9, 2.5, 4.0, 6.25, 9.0];
        for n in 1..=all.len() {
            let roots = &all[..n];
            let out = roots_in(&from_roots(roots), -100.0, 100.0);
            assert_eq!(out.len(), n, "degree {n}: {out:?}");
            for (a, b) in out.iter().zip(roots) {
                assert!((a - b).abs() < 1e-9, "degree {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn counts_only_the_interval_and_no_complex_roots() {
        // (x² + 1)(x - 2)(x + 3): real roots -3 and 2.
        let p = [1.0, 1.0, -5.0, 1.0, -6.0];
        let out = roots_in(&p, -10.0, 10.0);
        assert_eq!(out.len(), 2);
        assert!((out[0] + 3.0).abs() < 1e-12 && (out[1] - 2.0).abs() < 1e-12);
        assert_eq!(roots_in(&p, 0.0, 10.0).len(), 1);
        assert_eq!(roots_in(&[1.0, 0.0, 1.0], -10.0, 10.0).len(), 0);
    }

    #[test]
    fn quadratics_in_closed_form_agree_with_the_sturm_sequence() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 2.0
        };
        let mut compared = 0;
        for _ in 0..20000 {
            let p = [next(), next(), next()];
            let (lo, hi) = (-1.0, 1.5);
            let fast = roots_in(&p, lo, hi);
            let mut slow = Roots {
                v: [0.0; MAX_DEGREE],
                n: 0,
            };
            solve(&Sturm::<45>::new(&p), &p, lo, hi, &mut slow);
            // Roots this close to the ends may fall either side of them.
            let near_end = slow
                .iter()
                .chain(fast.iter())
                .any(|r| (r - lo).abs() < 1e-9 || (r - hi).abs() < 1e-9);
            let disc = p[1] * p[1] - 4.0 * p[0] * p[2];
            if near_end || disc.abs() < 1e-9 {
                continue;
            }
            assert_eq!(fast.len(), slow.len(), "{p:?}: {:?} {:?}", &*fast, &*slow);
            for (a, b) in fast.iter().zip(slow.iter()) {
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{p:?}: {a} {b}");
            }
            compared += 1;
        }
        assert!(compared > 19000);
    }

    #[test]
    fn a_double_root_is_one_root() {
        // (x - 1)² (x + 2)
        let p = from_roots(&[1.0, 1.0, -2.0]);
        let out = roots_in(&p, -5.0, 5.0);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!((out[0] + 2.0).abs() < 1e-9);
        assert!((out[1] - 1.0).abs() < 1e-6, "{out:?}");
    }

    #[test]
    fn close_roots_are_told_apart() {
        let p = from_roots(&[1.0, 1.0 + 1e-4, 3.0]);
        let out = roots_in(&p, 0.0, 5.0);
        assert_eq!(out.len(), 3, "{out:?}");
        assert!((out[1] - out[0] - 1e-4).abs() < 1e-9);
    }

    #[test]
    fn roots_at_the_ends_of_pieces_are_found_once() {
        // x³ - x: bisection of (-10, 10) meets the root 0 exactly.
        let out = roots_in(&[1.0, 0.0, -1.0, 0.0], -10.0, 10.0);
        assert_eq!(out.len(), 3, "{out:?}");
        for (a, b) in out.iter().zip([-1.0, 0.0, 1.0]) {
            assert!((a - b).abs() < 1e-12, "{out:?}");
        }
        // x² - x on (0, 2): the root at the open end 0 is not in it, 1 is.
        let out = roots_in(&[1.0, -1.0, 0.0], 0.0, 2.0);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0] - 1.0).abs() < 1e-12, "{out:?}");
    }

    #[test]
    fn degenerate_input_gives_no_roots() {
        assert_eq!(roots_in(&[0.0, 0.0, 0.0], -1.0, 1.0).len(), 0);
        assert_eq!(roots_in(&[f64::NAN, 1.0, 0.0], -1.0, 1.0).len(), 0);
        assert_eq!(roots_in(&[1.0, 0.0, -1.0], 1.0, -1.0).len(), 0);
        let out = roots_in(&[0.0, 2.0, -1.0], 0.0, 1.0);
        assert_eq!(out.len(), 1);
        assert!((out[0] - 0.5).abs() < 1e-15);
    }
}
