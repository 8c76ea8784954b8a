//! Plane regions swept straight along an axis: POV-Ray's `text` (glyph
//! outlines in the xy plane swept along z from 0 to the thickness) and linear
//! `prism`s (outlines in the xz plane swept along y). Each region is filled by
//! the even-odd rule, as POV-Ray counts crossings; the shape is their union.
//!
//! The sides are met where the ray's shadow on the plane crosses a curve:
//! the line `a x + b y + c = 0` through the shadow, with the curve's
//! polynomials put in, is a cubic in the curve's parameter (POV-Ray's method
//! for glyphs), solved on [0, 1) by Sturm sequences. The caps are met where
//! the ray crosses the end heights inside the region. Curves are kept split
//! into pieces monotone in y, so that the inside test counts each crossing
//! of a horizontal ray once and a root there is found by bisection.
//!
//! The side normal is the curve's tangent turned a quarter, towards the
//! outside: each contour's turn (its signed area) and its depth in the others
//! say which way that is. The uv is the plane coordinates over the region's
//! bounds and the height. Area, sampling and tessellation are not provided
//! (the shape does not emit as an area light, nor become radiosity patches).

use luz_math::{poly::roots_in, Bounds3, Ray, Vec3};
use luz_scene::{Curve2, SweepData};

use super::{cubic as eval, cubic_slope as deriv, HitSink, ShapeHit, Surface};

/// A piece of a curve on which y is monotone.
#[derive(Clone, Copy, Debug)]
struct Piece {
    curve: u32,
    s0: f64,
    s1: f64,
    y0: f64,
    y1: f64,
    xmin: f64,
    xmax: f64,
}

/// One region: its curves, pieces and plane bounds.
#[derive(Debug)]
struct Region {
    /// Range in the geometry's curves.
    curves: std::ops::Range<usize>,
    /// Range in the geometry's pieces.
    pieces: std::ops::Range<usize>,
    lo: (f64, f64),
    hi: (f64, f64),
}

/// A sweep prepared for intersection.
#[derive(Debug)]
pub struct SweepGeometry {
    curves: Vec<Curve2>,
    /// Each curve's plane bounds (lower, upper corner): a ray whose shadow
    /// line passes by them misses the curve's side.
    curve_bounds: Vec<((f64, f64), (f64, f64))>,
    /// +1 or -1 per curve: the side of the tangent's left normal that is outside.
    outward: Vec<f64>,
    pieces: Vec<Piece>,
    regions: Vec<Region>,
    axis: u8,
    heights: (f64, f64),
    conic: bool,
    open: bool,
    bounds: Bounds3,
}

/// The parameters in (0, 1) where the cubic `c` turns, ascending.
fn turns_of(c: &[f64; 4]) -> ([f64; 2], usize) {
    let mut out = [0.0; 2];
    let mut n = 0;
    if let Some((a, b)) = luz_math::solve_quadratic(3.0 * c[3], 2.0 * c[2], c[1]) {
        for s in [a, b] {
            if s > 1e-12 && s < 1.0 - 1e-12 && (n == 0 || s > out[0]) {
                out[n] = s;
                n += 1;
            }
        }
    }
    (out, n)
}

/// Even-odd: does the horizontal ray from `(x, y)` towards +x cross `pieces` an odd number of times?
fn inside_pieces(curves: &[Curve2], pieces: &[Piece], x: f64, y: f64) -> bool {
    let mut odd = false;
    for p in pieces {
        if (p.y0 < y) == (p.y1 < y) || p.xmax <= x {
            continue;
        }
        if p.xmin > x {
            odd = !odd;
            continue;
        }
        // Bisect y(s) = y on the monotone piece.
        let c = &curves[p.curve as usize];
        let (mut a, mut b) = (p.s0, p.s1);
        let rising = p.y1 > p.y0;
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if (eval(&c.y, m) < y) == rising {
                a = m;
            } else {
                b = m;
            }
        }
        if eval(&c.x, 0.5 * (a + b)) > x {
            odd = !odd;
        }
    }
    odd
}

impl SweepGeometry {
    /// The sweep of `data`; `None` when it has no curves or no height.
    pub fn new(data: &SweepData) -> Option<SweepGeometry> {
        let (h0, h1) = data.heights;
        if h0 >= h1 || !(h0.is_finite() && h1.is_finite()) {
            return None;
        }
        let mut g = SweepGeometry {
            curves: Vec::new(),
            curve_bounds: Vec::new(),
            outward: Vec::new(),
            pieces: Vec::new(),
            regions: Vec::new(),
            axis: data.axis,
            heights: data.heights,
            conic: data.conic,
            open: data.open,
            bounds: data.bounds(),
        };
        for r in &data.regions {
            let (c0, p0) = (g.curves.len(), g.pieces.len());
            let (mut lo, mut hi) = (
                (f64::INFINITY, f64::INFINITY),
                (f64::NEG_INFINITY, f64::NEG_INFINITY),
            );
            let mut contour_ranges = Vec::new();
            for contour in &r.contours {
                let start = g.curves.len();
                for c in contour {
                    let i = g.curves.len() as u32;
                    g.curves.push(*c);
                    let ((x0, x1), (y0, y1)) = (luz_scene::extent(&c.x), luz_scene::extent(&c.y));
                    g.curve_bounds.push(((x0, y0), (x1, y1)));
                    lo = (lo.0.min(x0), lo.1.min(y0));
                    hi = (hi.0.max(x1), hi.1.max(y1));
                    let (ts, n) = turns_of(&c.y);
                    let mut knots = vec![0.0];
                    knots.extend_from_slice(&ts[..n]);
                    knots.push(1.0);
                    for w in knots.windows(2) {
                        let (s0, s1) = (w[0], w[1]);
                        let (y0, y1) = (eval(&c.y, s0), eval(&c.y, s1));
                        if y0 == y1 {
                            continue;
                        }
                        // x-extent of the piece: its ends and x's turns inside.
                        let (xt, xn) = turns_of(&c.x);
                        let (mut xmin, mut xmax) = (
                            eval(&c.x, s0).min(eval(&c.x, s1)),
                            eval(&c.x, s0).max(eval(&c.x, s1)),
                        );
                        for &s in &xt[..xn] {
                            if s > s0 && s < s1 {
                                xmin = xmin.min(eval(&c.x, s));
                                xmax = xmax.max(eval(&c.x, s));
                            }
                        }
                        g.pieces.push(Piece {
                            curve: i,
                            s0,
                            s1,
                            y0,
                            y1,
                            xmin,
                            xmax,
                        });
                    }
                }
                contour_ranges.push(start..g.curves.len());
            }
            if g.curves.len() == c0 {
                continue;
            }
            let (pieces_all, curves_all) = (p0..g.pieces.len(), c0..g.curves.len());
            // Each contour's orientation and depth among the region's contours.
            for range in &contour_ranges {
                // Signed area by the shoelace formula on a fine polyline.
                let mut area = 0.0;
                for c in &g.curves[range.clone()] {
                    let mut prev = c.at(0.0);
                    for k in 1..=8 {
                        let q = c.at(k as f64 / 8.0);
                        area += prev.0 * q.1 - q.0 * prev.1;
                        prev = q;
                    }
                }
                // Depth: how many of the other contours hold a point of this one.
                let probe = g.curves[range.start].at(0.5);
                let mut depth = 0;
                for other in &contour_ranges {
                    if other == range {
                        continue;
                    }
                    let ps: Vec<Piece> = g.pieces[pieces_all.clone()]
                        .iter()
                        .copied()
                        .filter(|p| other.contains(&(p.curve as usize)))
                        .collect();
                    if inside_pieces(&g.curves, &ps, probe.0, probe.1) {
                        depth += 1;
                    }
                }
                // Counter-clockwise (area > 0): the left of the tangent is the
                // contour's inside; an outer contour (even depth) has the
                // region there, so outside is to the right.
                let ccw = area > 0.0;
                let outer = depth % 2 == 0;
                let sign = if ccw == outer { -1.0 } else { 1.0 };
                for _ in range.clone() {
                    g.outward.push(sign);
                }
            }
            g.regions.push(Region {
                curves: curves_all,
                pieces: pieces_all,
                lo,
                hi,
            });
        }
        (!g.regions.is_empty()).then_some(g)
    }

    /// Plane coordinates and height of an object-space point.
    #[inline]
    fn local(&self, p: Vec3) -> (f64, f64, f64) {
        if self.axis == 1 {
            (p.x, p.z, p.y)
        } else {
            (p.x, p.y, p.z)
        }
    }

    /// An object-space vector from plane and height components.
    #[inline]
    fn world(&self, u: f64, v: f64, w: f64) -> Vec3 {
        if self.axis == 1 {
            Vec3::new(u, w, v)
        } else {
            Vec3::new(u, v, w)
        }
    }

    /// Even-odd inside any region at plane point `(x, y)`.
    fn inside_plane(&self, x: f64, y: f64) -> bool {
        self.regions.iter().any(|r| {
            x >= r.lo.0
                && x <= r.hi.0
                && y >= r.lo.1
                && y <= r.hi.1
                && inside_pieces(&self.curves, &self.pieces[r.pieces.clone()], x, y)
        })
    }
}

impl Surface for SweepGeometry {
    fn bounds(&self) -> Bounds3 {
        self.bounds
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let (ox, oy, ow) = self.local(ray.origin);
        let (dx, dy, dw) = self.local(ray.direction);
        let (h0, h1) = self.heights;
        // The span of t over which the ray is between the heights.
        let (mut ta, mut tb) = (t_min, t_max);
        if dw == 0.0 {
            if ow < h0 || ow > h1 {
                return;
            }
        } else {
            let (u, v) = ((h0 - ow) / dw, (h1 - ow) / dw);
            ta = ta.max(u.min(v));
            tb = tb.min(u.max(v));
            if ta > tb {
                return;
            }
            // The caps.
            for (t, index, h) in [(u, 0u32, h0), (v, 1u32, h1)] {
                let (x, y) = (ox + t * dx, oy + t * dy);
                let (x, y) = if self.conic { (x / h, y / h) } else { (x, y) };
                if !self.open && t > t_min && t < t_max && self.inside_plane(x, y) {
                    hits.push(ShapeHit {
                        t,
                        index,
                        uv: (0.0, 0.0),
                    });
                }
            }
        }
        // The sides: the ray's shadow on the outline's plane is the line
        // a x + b y + c = 0 (for a conic sweep, the shadow from the apex on
        // the plane at height 1: the plane through the apex and the ray).
        let (a, b, c) = if self.conic {
            let n = Vec3::new(ox, oy, ow).cross(Vec3::new(dx, dy, dw));
            (n.x, n.y, n.z)
        } else {
            if dx == 0.0 && dy == 0.0 {
                return;
            }
            (dy, -dx, -(dy * ox - dx * oy))
        };
        if a == 0.0 && b == 0.0 {
            return;
        }
        let along_x = dx.abs() >= dy.abs();
        // The ray's t where it meets the side through the outline point (x, y).
        let t_of = |x: f64, y: f64| -> f64 {
            if self.conic {
                // o + t d = (x w, y w, w): (x ow - ox) / (dx - x dw), or by y.
                let (nx, ny) = (dx - x * dw, dy - y * dw);
                if nx.abs() >= ny.abs() {
                    (x * ow - ox) / nx
                } else {
                    (y * ow - oy) / ny
                }
            } else if along_x {
                (x - ox) / dx
            } else {
                (y - oy) / dy
            }
        };
        for r in &self.regions {
            // A box (the region's, then each curve's) wholly on one side of
            // the line: no crossing there.
            let passes_by = |(lo, hi): ((f64, f64), (f64, f64))| {
                let corners = [
                    a * lo.0 + b * lo.1 + c,
                    a * hi.0 + b * lo.1 + c,
                    a * lo.0 + b * hi.1 + c,
                    a * hi.0 + b * hi.1 + c,
                ];
                corners.iter().all(|&v| v > 0.0) || corners.iter().all(|&v| v < 0.0)
            };
            if passes_by((r.lo, r.hi)) {
                continue;
            }
            for i in r.curves.clone() {
                if passes_by(self.curve_bounds[i]) {
                    continue;
                }
                let cv = &self.curves[i];
                let k = [
                    a * cv.x[0] + b * cv.y[0] + c,
                    a * cv.x[1] + b * cv.y[1],
                    a * cv.x[2] + b * cv.y[2],
                    a * cv.x[3] + b * cv.y[3],
                ];
                for &s in roots_in(&[k[3], k[2], k[1], k[0]], -1e-12, 1.0 - 1e-12).iter() {
                    let t = t_of(eval(&cv.x, s), eval(&cv.y, s));
                    // Keep the curve parameter for the normal.
                    if t >= ta && t <= tb && t > t_min && t < t_max {
                        hits.push(ShapeHit {
                            t,
                            index: 2 + i as u32,
                            uv: (s, 0.0),
                        });
                    }
                }
            }
        }
    }

    fn inside(&self, p: Vec3) -> bool {
        let (x, y, w) = self.local(p);
        if !(w >= self.heights.0 && w <= self.heights.1) {
            return false;
        }
        if self.conic {
            w != 0.0 && self.inside_plane(x / w, y / w)
        } else {
            self.inside_plane(x, y)
        }
    }

    fn normal(&self, p: Vec3, hit: &ShapeHit) -> Vec3 {
        match hit.index {
            0 => self.world(0.0, 0.0, -1.0),
            1 => self.world(0.0, 0.0, 1.0),
            i => {
                let i = (i - 2) as usize;
                let Some(cv) = self.curves.get(i) else {
                    return self.world(0.0, 0.0, 1.0);
                };
                let s = hit.uv.0.clamp(0.0, 1.0);
                let (tx, ty) = (deriv(&cv.x, s), deriv(&cv.y, s));
                let o = self.outward[i];
                // The tangent's left normal is (-ty, tx); outward says which side.
                let n = if self.conic {
                    // The side (x(s) w, y(s) w, w): ∂s × ∂w, as w times the left normal
                    // lifted by the outline's turn about the apex.
                    let w = self.local(p).2;
                    let (x, y) = cv.at(s);
                    self.world(-ty * o * w, tx * o * w, (ty * x - tx * y) * o * w)
                } else {
                    self.world(-ty * o, tx * o, 0.0)
                };
                if n.length_squared() > 0.0 {
                    n
                } else {
                    self.world(0.0, 0.0, 1.0)
                }
            }
        }
    }

    fn area(&self) -> Option<f64> {
        None
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let (x, y, _) = self.local(p);
        let (lo, hi) = (self.local(self.bounds.min), self.local(self.bounds.max));
        let f = |v: f64, a: f64, b: f64| {
            if b > a {
                ((v - a) / (b - a)).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        (f(x, lo.0, hi.0), f(y, lo.1, hi.1))
    }

    fn tessellate(&self, _size: f64) -> Vec<[Vec3; 3]> {
        Vec::new()
    }
}
