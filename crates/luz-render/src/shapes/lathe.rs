//! POV-Ray's `lathe`: a plane curve `(r(s), y(s))` (pieces of polynomials of
//! degree at most 3, from linear, quadratic, cubic or Bézier splines) turned
//! about the y axis. Inside is POV-Ray's crossing count: a point at radius
//! `ρ` and height `h` is inside when an odd number of pieces pass through
//! height `h` at a radius of at least `ρ`.
//!
//! A ray meets a piece where its height gives `t = (y(s) - o_y) / d_y` and its
//! distance from the axis is `r(s)`: `(o_x + t d_x)² + (o_z + t d_z)² = r(s)²`,
//! a polynomial of degree 6 in `s`, solved on [0, 1] by Sturm sequences (as
//! POV-Ray solves it). A level ray instead solves `y(s) = o_y` and meets the
//! circles of radius `r(s)` there.
//!
//! The normal turns the curve's tangent a quarter in the plane through the
//! axis, towards the outside (by the crossing count just beside the point).
//! The uv is the angle about y from +x and the curve's parameter over its
//! pieces. Area, sampling and tessellation are not provided.

use luz_math::{poly::roots_in, solve_quadratic, Bounds3, Ray, Vec3};
use luz_scene::Curve2;

use super::{cubic as eval, cubic_slope as deriv, turns, HitSink, ShapeHit, Surface};

/// A lathe prepared for intersection.
#[derive(Debug)]
pub struct LatheGeometry {
    /// Pieces: x is the radius, y the height.
    pieces: Vec<Curve2>,
    /// Per piece: its height range and largest radius.
    extents: Vec<(f64, f64, f64)>,
    /// The least radius of the curve: POV-Ray counts nearer the axis as outside.
    rmin: f64,
    bounds: Bounds3,
}

/// Product of two polynomials (lowest power first) into `out`.
fn mul(a: &[f64], b: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
}

/// Newton's steps on the pair `y(s) = o_y + t d_y`, `r(s)² = |o + t d|²_xz`
/// from a root `(s, t)`: the height alone fixes `t` poorly for rays that
/// run nearly level.
fn polish(c: &Curve2, ray: &Ray, mut s: f64, mut t: f64) -> (f64, f64) {
    let (o, d) = (ray.origin, ray.direction);
    for _ in 0..4 {
        let (r, y) = (eval(&c.x, s), eval(&c.y, s));
        let (px, pz) = (o.x + t * d.x, o.z + t * d.z);
        let f1 = y - (o.y + t * d.y);
        let f2 = r * r - (px * px + pz * pz);
        let (a, b) = (deriv(&c.y, s), -d.y);
        let (cc, dd) = (2.0 * r * deriv(&c.x, s), -2.0 * (px * d.x + pz * d.z));
        let det = a * dd - b * cc;
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let ds = (f1 * dd - b * f2) / det;
        let dt = (a * f2 - cc * f1) / det;
        if !(ds.is_finite() && dt.is_finite()) || ds.abs() > 0.1 {
            break;
        }
        s -= ds;
        t -= dt;
    }
    (s, t)
}

impl LatheGeometry {
    /// The lathe of `pieces`; `None` when there are none.
    pub fn new(pieces: &[Curve2]) -> Option<LatheGeometry> {
        if pieces.is_empty() {
            return None;
        }
        let mut rmax = 0.0f64;
        let mut rmin = f64::INFINITY;
        let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
        let extents = pieces
            .iter()
            .map(|c| {
                let (r0, r1) = luz_scene::extent(&c.x);
                let (y0, y1) = luz_scene::extent(&c.y);
                let r = r0.abs().max(r1.abs());
                rmax = rmax.max(r);
                rmin = rmin.min(r0);
                ylo = ylo.min(y0);
                yhi = yhi.max(y1);
                (y0, y1, r)
            })
            .collect();
        Some(LatheGeometry {
            pieces: pieces.to_vec(),
            extents,
            rmin,
            bounds: Bounds3::new(Vec3::new(-rmax, ylo, -rmax), Vec3::new(rmax, yhi, rmax)),
        })
    }

    /// POV-Ray's crossing count at radius `rho` and height `h`.
    fn inside_profile(&self, rho: f64, h: f64) -> bool {
        let mut odd = false;
        for (c, &(y0, y1, r)) in self.pieces.iter().zip(&self.extents) {
            if h < y0 || h > y1 || r < rho {
                continue;
            }
            let p = [c.y[3], c.y[2], c.y[1], c.y[0] - h];
            for &s in roots_in(&p, -1e-12, 1.0 + 1e-12).iter() {
                if eval(&c.x, s) >= rho {
                    odd = !odd;
                }
            }
        }
        odd
    }
}

impl Surface for LatheGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let (o, d) = (ray.origin, ray.direction);
        let dl = d.length();
        if dl == 0.0 {
            return;
        }
        // The ray's least distance from the axis, to skip pieces it cannot reach.
        let dxz = d.x * d.x + d.z * d.z;
        let closest = if dxz > 0.0 {
            let t = -(o.x * d.x + o.z * d.z) / dxz;
            ((o.x + t * d.x).powi(2) + (o.z + t * d.z).powi(2)).sqrt()
        } else {
            (o.x * o.x + o.z * o.z).sqrt()
        };
        let level = d.y.abs() <= 1e-9 * dl;
        for (i, (c, &(y0, y1, r))) in self.pieces.iter().zip(&self.extents).enumerate() {
            if closest > r {
                continue;
            }
            if level {
                if o.y < y0 || o.y > y1 {
                    continue;
                }
                let p = [c.y[3], c.y[2], c.y[1], c.y[0] - o.y];
                for &s in roots_in(&p, -1e-12, 1.0 - 1e-12).iter() {
                    let rr = eval(&c.x, s);
                    if let Some((a, b)) = solve_quadratic(
                        dxz,
                        2.0 * (o.x * d.x + o.z * d.z),
                        o.x * o.x + o.z * o.z - rr * rr,
                    ) {
                        for t in [a, b] {
                            if t > t_min && t < t_max {
                                hits.push(ShapeHit {
                                    t,
                                    index: i as u32,
                                    uv: (s, 0.0),
                                });
                            }
                        }
                    }
                }
                continue;
            }
            // The height range of the ray's span; skip pieces outside it.
            let (ta, tb) = ((y0 - o.y) / d.y, (y1 - o.y) / d.y);
            if ta.max(tb) <= t_min || ta.min(tb) >= t_max {
                continue;
            }
            // X(s) = o_x + d_x (y(s) - o_y) / d_y, and Z(s) likewise.
            let k = 1.0 / d.y;
            let xs = [
                o.x + d.x * (c.y[0] - o.y) * k,
                d.x * c.y[1] * k,
                d.x * c.y[2] * k,
                d.x * c.y[3] * k,
            ];
            let zs = [
                o.z + d.z * (c.y[0] - o.y) * k,
                d.z * c.y[1] * k,
                d.z * c.y[2] * k,
                d.z * c.y[3] * k,
            ];
            let (mut x2, mut z2, mut r2) = ([0.0; 7], [0.0; 7], [0.0; 7]);
            mul(&xs, &xs, &mut x2);
            mul(&zs, &zs, &mut z2);
            mul(&c.x, &c.x, &mut r2);
            let mut f = [0.0; 7];
            for m in 0..7 {
                f[6 - m] = x2[m] + z2[m] - r2[m];
            }
            for &s in roots_in(&f, -1e-12, 1.0 - 1e-12).iter() {
                let (s, t) = polish(c, ray, s, (eval(&c.y, s) - o.y) * k);
                if t > t_min && t < t_max {
                    hits.push(ShapeHit {
                        t,
                        index: i as u32,
                        uv: (s, 0.0),
                    });
                }
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let (rho, h) = ((p.x * p.x + p.z * p.z).sqrt(), p.y);
        h >= self.bounds.min.y
            && h <= self.bounds.max.y
            && rho >= self.rmin
            && self.inside_profile(rho, h)
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        let Some(c) = self.pieces.get(hit.index as usize) else {
            return Vec3::Y;
        };
        let s = hit.uv.0.clamp(0.0, 1.0);
        let (dr, dy) = (deriv(&c.x, s), deriv(&c.y, s));
        let rho = (p.x * p.x + p.z * p.z).sqrt();
        let radial = if rho > 0.0 {
            Vec3::new(p.x / rho, 0.0, p.z / rho)
        } else {
            Vec3::X
        };
        // The tangent's right normal in the (radius, height) plane, then outward.
        let (mut nr, mut ny) = (dy, -dr);
        let len = (nr * nr + ny * ny).sqrt();
        if len == 0.0 {
            return Vec3::Y;
        }
        let eps = 1e-7 * (1.0 + self.bounds.diagonal().length());
        let (r0, h0) = (eval(&c.x, s), eval(&c.y, s));
        if self.inside_profile(r0 + eps * nr / len, h0 + eps * ny / len) {
            nr = -nr;
            ny = -ny;
        }
        radial * nr + Vec3::Y * ny
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, hit: &ShapeHit) -> (f64, f64) {
        let n = self.pieces.len() as f64;
        (
            turns(p.z, p.x),
            ((hit.index as f64 + hit.uv.0.clamp(0.0, 1.0)) / n).clamp(0.0, 1.0),
        )
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}
