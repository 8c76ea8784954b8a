//! Algebraic surfaces `P(x, y, z) = Σ c x^i y^j z^k = 0`: POV-Ray's
//! `quadric`, `cubic`, `quartic`, `poly` (orders 2 to 35) and `polynomial`.
//! The inside is where `P < 0`; the normal is `∇P`.
//!
//! A ray `o + t d` gives a polynomial in `t` of the surface's order: each
//! term's powers of `(o + t d)` are multiplied out (no sampling, no
//! interpolation), after moving `o` along the unit direction to the point
//! nearest the origin so that the coefficients stay well scaled. Quadrics are
//! solved in closed form; higher orders by Sturm sequences
//! ([`luz_math::poly`]), as POV-Ray does with `sturm` (and always above order 4).
//!
//! Bounds are finite for ellipsoids and infinite otherwise (clip or bound such
//! shapes, as POV-Ray's scenes do). The uv is the direction from the origin by
//! its angles (as a sphere's); the area is not known in closed form, so the
//! shape does not emit light as an area, and implicit surfaces are not
//! tessellated for patches (an empty list).

use luz_math::{poly::roots_in, solve_quadratic, Bounds3, Ray, Vec3};
use luz_scene::PolyData;

use super::{direction_uv, push_if, HitSink, ShapeHit, Surface};

/// An algebraic surface prepared for intersection.
#[derive(Debug)]
pub struct PolyGeometry {
    /// Order (highest total degree).
    order: usize,
    /// Terms: powers and coefficient.
    terms: Vec<([u8; 3], f64)>,
    /// Bounds (finite for ellipsoids).
    bounds: Bounds3,
}

impl PolyGeometry {
    /// The surface of `data`; `None` when it has no terms.
    pub fn new(data: &PolyData) -> Option<PolyGeometry> {
        if data.terms.is_empty() {
            return None;
        }
        let order = data
            .terms
            .iter()
            .map(|t| t.powers.iter().map(|&p| p as usize).sum::<usize>())
            .max()
            .unwrap_or(0)
            .max(1);
        Some(PolyGeometry {
            order,
            terms: data.terms.iter().map(|t| (t.powers, t.c)).collect(),
            bounds: data.bounds(),
        })
    }

    /// A surface of order 2 as the symmetric matrix `Q` of
    /// `P(p) = [p 1] Q [p 1]ᵀ`; `None` for higher orders.
    pub fn quadric_matrix(&self) -> Option<[[f64; 4]; 4]> {
        if self.order > 2 {
            return None;
        }
        let mut q = [[0.0f64; 4]; 4];
        for &(pw, c) in &self.terms {
            // The axes of the term's powers, 3 standing for the constant 1.
            let mut axes = [3usize; 2];
            let mut n = 0;
            for (a, &k) in pw.iter().enumerate() {
                for _ in 0..k {
                    axes[n] = a;
                    n += 1;
                }
            }
            let (i, j) = (axes[0], axes[1]);
            if i == j {
                q[i][i] += c;
            } else {
                q[i][j] += 0.5 * c;
                q[j][i] += 0.5 * c;
            }
        }
        Some(q)
    }

    /// `P(p)`.
    pub fn value(&self, p: Vec3) -> f64 {
        // Power tables only as long as the order needs (no large zeroing per call).
        match self.order {
            0..=2 => self.value_n::<3>(p),
            3..=4 => self.value_n::<5>(p),
            5..=8 => self.value_n::<9>(p),
            _ => self.value_n::<36>(p),
        }
    }

    #[inline]
    fn value_n<const N: usize>(&self, p: Vec3) -> f64 {
        let pw = self.powers::<N>(p);
        self.terms
            .iter()
            .map(|&(e, c)| c * pw[0][e[0] as usize] * pw[1][e[1] as usize] * pw[2][e[2] as usize])
            .sum()
    }

    /// `p`'s coordinates to the powers `0..=order`.
    #[inline]
    fn powers<const N: usize>(&self, p: Vec3) -> [[f64; N]; 3] {
        let mut pw = [[1.0f64; N]; 3];
        for (a, v) in [p.x, p.y, p.z].into_iter().enumerate() {
            for i in 1..=self.order {
                pw[a][i] = pw[a][i - 1] * v;
            }
        }
        pw
    }

    /// `∇P(p)`.
    pub fn gradient(&self, p: Vec3) -> Vec3 {
        match self.order {
            0..=2 => self.gradient_n::<3>(p),
            3..=4 => self.gradient_n::<5>(p),
            5..=8 => self.gradient_n::<9>(p),
            _ => self.gradient_n::<36>(p),
        }
    }

    fn gradient_n<const N: usize>(&self, p: Vec3) -> Vec3 {
        let pw = self.powers::<N>(p);
        let mut g = [0.0f64; 3];
        for &(e, c) in &self.terms {
            for a in 0..3 {
                if e[a] == 0 {
                    continue;
                }
                let mut v = c * e[a] as f64;
                for b in 0..3 {
                    let k = e[b] as usize - usize::from(a == b);
                    v *= pw[b][k];
                }
                g[a] += v;
            }
        }
        Vec3::new(g[0], g[1], g[2])
    }

    /// The coefficients, highest power first, of `P(o + s u)` (`u` a unit
    /// vector), into `out[..=order]`.
    fn along<const N: usize>(&self, o: Vec3, u: Vec3, out: &mut [f64; N]) {
        let n = self.order;
        // pw[a][i][m]: coefficient of s^m in (o_a + s u_a)^i.
        let mut pw = [[[0.0f64; N]; N]; 3];
        for (a, (oa, ua)) in [(o.x, u.x), (o.y, u.y), (o.z, u.z)].into_iter().enumerate() {
            pw[a][0][0] = 1.0;
            for i in 1..=n {
                for m in 0..=i {
                    let keep = if m < i { pw[a][i - 1][m] * oa } else { 0.0 };
                    let grow = if m > 0 { pw[a][i - 1][m - 1] * ua } else { 0.0 };
                    pw[a][i][m] = keep + grow;
                }
            }
        }
        let mut low = [0.0f64; N];
        let mut xy = [0.0f64; N];
        for &(e, c) in &self.terms {
            let (i, j, k) = (e[0] as usize, e[1] as usize, e[2] as usize);
            xy[..=i + j].fill(0.0);
            for (p, &x) in pw[0][i][..=i].iter().enumerate() {
                for (q, &y) in pw[1][j][..=j].iter().enumerate() {
                    xy[p + q] += x * y;
                }
            }
            for (p, &v) in xy[..=i + j].iter().enumerate() {
                for (q, &z) in pw[2][k][..=k].iter().enumerate() {
                    low[p + q] += c * v * z;
                }
            }
        }
        for m in 0..=n {
            out[m] = low[n - m];
        }
    }

    fn hits_n<const N: usize>(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let len = ray.direction.length();
        if len.is_nan() || len <= 0.0 {
            return;
        }
        let u = ray.direction / len;
        // Start at the point of the ray nearest the origin.
        let shift = -ray.origin.dot(u);
        let o = ray.origin + u * shift;
        let mut c = [0.0f64; N];
        self.along(o, u, &mut c);
        let n = self.order;
        let (lo, hi) = (t_min * len - shift, t_max * len - shift);
        let to_t = |s: f64| (s + shift) / len;
        if n == 2 {
            if let Some((a, b)) = solve_quadratic(c[0], c[1], c[2]) {
                push_if(hits, to_t(a), t_min, t_max, 0);
                if b != a {
                    push_if(hits, to_t(b), t_min, t_max, 0);
                }
            }
            return;
        }
        let hi = if hi.is_finite() { hi } else { f64::MAX };
        for &s in roots_in(&c[..=n], lo, hi).iter() {
            push_if(hits, to_t(s), t_min, t_max, 0);
        }
    }
}

impl Surface for PolyGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        // Tables as long as the order needs: zeroing them is much of the work.
        match self.order {
            0..=2 => self.hits_n::<3>(ray, t_min, t_max, hits),
            3..=4 => self.hits_n::<5>(ray, t_min, t_max, hits),
            5..=8 => self.hits_n::<9>(ray, t_min, t_max, hits),
            _ => self.hits_n::<36>(ray, t_min, t_max, hits),
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        self.value(p) < 0.0
    }

    fn normal(&self, p: Vec3, _hit: &ShapeHit) -> Vec3 {
        let g = self.gradient(p);
        if g.length_squared() > 0.0 {
            g
        } else {
            Vec3::Y
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        direction_uv(p)
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}
