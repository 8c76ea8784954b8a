//! The polygon, POV-Ray's `polygon { n, <p1>, <p2>, ... }`: one or more closed
//! loops of points in one plane (a loop closes where a point repeats its first),
//! filled by the even-odd rule, so inner loops are holes. It is flat and has no
//! inside. Stored in its plane's 2D frame (object space).
//!
//! Its uv is the point's position in that frame, normalised to the bounds of
//! the loops there. It is tessellated by splitting [`polygon_triangles`].

use luz_math::{Bounds3, Ray, Vec3};

use super::{push_if, subdivide, triangle_area, HitSink, ShapeHit, Surface};

/// Polygon data in its plane's 2D frame.
#[derive(Debug, Clone)]
pub struct PolygonGeometry {
    /// Unit normal of the plane.
    pub normal: Vec3,
    /// Plane offset: `normal . p = d`.
    pub d: f64,
    /// In-plane axes.
    pub u: Vec3,
    /// Second in-plane axis.
    pub v: Vec3,
    /// Edges as 2D segments (all loops).
    pub edges: Vec<[(f64, f64); 2]>,
}

impl Surface for PolygonGeometry {
    fn bounds(&self) -> Bounds3 {
        let p = self;
        let mut b = Bounds3::EMPTY;
        for e in &p.edges {
            let q = p.u * e[0].0 + p.v * e[0].1 + p.normal * p.d;
            b = b.include(q);
        }
        b
    }

    fn all_hits(&self, ray: &Ray, t_min: f64, t_max: f64, hits: &mut impl HitSink) {
        let p = self;
        let dn = p.normal.dot(ray.direction);
        if dn != 0.0 {
            let t = (p.d - p.normal.dot(ray.origin)) / dn;
            if t > t_min && t < t_max {
                let q = ray.at(t);
                if polygon_contains(p, q.dot(p.u), q.dot(p.v)) {
                    push_if(hits, t, t_min, t_max, 0);
                }
            }
        }
    }

    fn inside(&self, _p: Vec3) -> bool {
        false
    }

    fn normal(&self, _p: Vec3, _hit: &ShapeHit) -> Vec3 {
        self.normal
    }

    fn area(&self) -> Option<f64> {
        Some(self.flat_triangles()?.iter().map(triangle_area).sum())
    }

    fn flat_triangles(&self) -> Option<Vec<[Vec3; 3]>> {
        Some(polygon_triangles(self))
    }

    fn uv(&self, p: Vec3, _hit: &ShapeHit) -> (f64, f64) {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for &(x, y) in self.edges.iter().flatten() {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        let unit = |x: f64, lo: f64, hi: f64| {
            if hi > lo {
                ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        (
            unit(p.dot(self.u), lo.0, hi.0),
            unit(p.dot(self.v), lo.1, hi.1),
        )
    }

    fn tessellate(&self, size: f64) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        for t in polygon_triangles(self) {
            subdivide(t, size, &mut out);
        }
        out
    }
}

/// Even-odd point-in-polygon test over all edges.
pub fn polygon_contains(p: &PolygonGeometry, x: f64, y: f64) -> bool {
    let mut inside = false;
    for e in &p.edges {
        let (x0, y0) = e[0];
        let (x1, y1) = e[1];
        if (y0 > y) != (y1 > y) {
            let xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0);
            if x < xc {
                inside = !inside;
            }
        }
    }
    inside
}

impl PolygonGeometry {
    /// Build from closed loops of 3D points lying in one plane; `None` when degenerate.
    pub fn new(loops: &[Vec<Vec3>]) -> Option<PolygonGeometry> {
        // Newell's method over the outer loop gives a robust normal.
        let mut n = Vec3::ZERO;
        for l in loops {
            for i in 0..l.len() {
                let a = l[i];
                let b = l[(i + 1) % l.len()];
                n.x += (a.y - b.y) * (a.z + b.z);
                n.y += (a.z - b.z) * (a.x + b.x);
                n.z += (a.x - b.x) * (a.y + b.y);
            }
            if n.length() > 1e-12 {
                break;
            }
        }
        if n.length() < 1e-12 {
            return None;
        }
        let n = n.normalize();
        let first = loops[0][0];
        let d = n.dot(first);
        let helper = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = n.cross(helper).normalize();
        let v = n.cross(u);
        let mut edges = Vec::new();
        for l in loops {
            for i in 0..l.len() {
                let a = l[i];
                let b = l[(i + 1) % l.len()];
                edges.push([(a.dot(u), a.dot(v)), (b.dot(u), b.dot(v))]);
            }
        }
        Some(PolygonGeometry {
            normal: n,
            d,
            u,
            v,
            edges,
        })
    }
}

/// A polygon's region (even-odd rule over all its loops, so holes are left
/// out) as triangles: a trapezoidal decomposition between the distinct heights
/// of its vertices, in the polygon's plane frame. Each triangle is wound so
/// that its normal agrees with the polygon's (Newell's) normal.
pub fn polygon_triangles(p: &PolygonGeometry) -> Vec<[Vec3; 3]> {
    let mut ys: Vec<f64> = p.edges.iter().flat_map(|e| [e[0].1, e[1].1]).collect();
    ys.sort_by(|a, b| a.total_cmp(b));
    ys.dedup();
    let to3 = |x: f64, y: f64| p.u * x + p.v * y + p.normal * p.d;
    // The frame (u, v, normal) is right-handed: v = normal × u.
    let mut out = Vec::new();
    let mut xs: Vec<(f64, f64, f64)> = Vec::new();
    for w in ys.windows(2) {
        let (y0, y1) = (w[0], w[1]);
        let ym = 0.5 * (y0 + y1);
        xs.clear();
        for e in &p.edges {
            let ((ax, ay), (bx, by)) = (e[0], e[1]);
            if (ay > ym) == (by > ym) {
                continue;
            }
            let at = |y: f64| ax + (y - ay) * (bx - ax) / (by - ay);
            xs.push((at(ym), at(y0), at(y1)));
        }
        xs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in xs.chunks_exact(2) {
            let (l, r) = (pair[0], pair[1]);
            let (a, b, c, d) = (to3(l.1, y0), to3(r.1, y0), to3(r.2, y1), to3(l.2, y1));
            // Counter-clockwise in the (u, v) plane: the normal is `normal`.
            for t in [[a, b, c], [a, c, d]] {
                if triangle_area(&t) > 1e-300 {
                    out.push(t);
                }
            }
        }
    }
    out
}
