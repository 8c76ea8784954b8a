//! Tests of the shapes: examples of each shape's intersections, and property
//! tests of the whole contract over every shape kind.

use super::*;

fn first(g: &Geometry, o: Vec3, d: Vec3) -> Option<f64> {
    g.first_hit(&Ray::new(o, d), 1e-9, f64::INFINITY)
        .map(|h| h.t)
}

#[test]
fn sphere_hits_from_outside_and_inside() {
    let s = Geometry::Sphere {
        center: Vec3::ZERO,
        radius: 1.0,
    };
    assert!((first(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::Z).unwrap() - 4.0).abs() < 1e-12);
    assert!((first(&s, Vec3::ZERO, Vec3::Z).unwrap() - 1.0).abs() < 1e-12);
    // Unnormalised direction: t scales.
    assert!((first(&s, Vec3::new(0.0, 0.0, -5.0), Vec3::Z * 2.0).unwrap() - 2.0).abs() < 1e-12);
    // Grazing: tangent ray touches at one point; a ray just outside misses.
    assert!(first(&s, Vec3::new(0.0, 1.0 + 1e-9, -5.0), Vec3::Z).is_none());
    assert!(first(&s, Vec3::new(0.0, 1.0 - 1e-6, -5.0), Vec3::Z).is_some());
    assert!(s.inside(Vec3::new(0.5, 0.0, 0.0)) && !s.inside(Vec3::new(1.5, 0.0, 0.0)));
}

#[test]
fn box_faces_and_normals() {
    let b = Geometry::Box {
        min: Vec3::splat(-1.0),
        max: Vec3::splat(1.0),
    };
    let r = Ray::new(Vec3::new(0.2, 0.3, -3.0), Vec3::Z);
    let h = b.first_hit(&r, 1e-9, f64::INFINITY).unwrap();
    assert!((h.t - 2.0).abs() < 1e-12);
    assert_eq!(b.normal(r.at(h.t), &h), Vec3::new(0.0, 0.0, -1.0));
    // From inside: exits through +z.
    let r = Ray::new(Vec3::ZERO, Vec3::Z);
    let h = b.first_hit(&r, 1e-9, f64::INFINITY).unwrap();
    assert!((h.t - 1.0).abs() < 1e-12);
    assert_eq!(b.normal(r.at(h.t), &h), Vec3::Z);
    // Ray along a face plane outside the slab misses.
    assert!(first(&b, Vec3::new(0.0, 2.0, -3.0), Vec3::Z).is_none());
}

#[test]
fn cylinder_and_cone() {
    let c = Geometry::Cone {
        base: Vec3::ZERO,
        axis: Vec3::Y,
        length: 2.0,
        base_radius: 1.0,
        cap_radius: 1.0,
        open: false,
    };
    assert!((first(&c, Vec3::new(-3.0, 1.0, 0.0), Vec3::X).unwrap() - 2.0).abs() < 1e-12);
    // Cap from above.
    assert!((first(&c, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).unwrap() - 3.0).abs() < 1e-12);
    // Open: passes through the top into the inside wall... from above, hits nothing in the axis.
    let o = Geometry::Cone {
        base: Vec3::ZERO,
        axis: Vec3::Y,
        length: 2.0,
        base_radius: 1.0,
        cap_radius: 1.0,
        open: true,
    };
    assert!(first(&o, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).is_none());
    // A cone to a point: radius 0.5 at half height.
    let k = Geometry::Cone {
        base: Vec3::ZERO,
        axis: Vec3::Y,
        length: 2.0,
        base_radius: 1.0,
        cap_radius: 0.0,
        open: false,
    };
    assert!((first(&k, Vec3::new(-3.0, 1.0, 0.0), Vec3::X).unwrap() - 2.5).abs() < 1e-9);
    assert!(k.inside(Vec3::new(0.0, 1.0, 0.4)) && !k.inside(Vec3::new(0.0, 1.0, 0.6)));
}

#[test]
fn torus_hits_both_tubes() {
    let t = Geometry::Torus {
        major: 2.0,
        minor: 0.5,
    };
    let mut hits: Vec<ShapeHit> = Vec::new();
    t.all_hits(
        &Ray::new(Vec3::new(-5.0, 0.0, 0.0), Vec3::X),
        0.0,
        f64::INFINITY,
        &mut hits,
    );
    let mut ts: Vec<f64> = hits.iter().map(|h| h.t).collect();
    ts.sort_by(f64::total_cmp);
    assert_eq!(ts.len(), 4, "{ts:?}");
    for (got, want) in ts.iter().zip([2.5, 3.5, 6.5, 7.5]) {
        assert!((got - want).abs() < 1e-7, "{ts:?}");
    }
    // Through the hole along y: no hit.
    assert!(first(&t, Vec3::new(0.0, 5.0, 0.0), -Vec3::Y).is_none());
    assert!(t.inside(Vec3::new(2.0, 0.1, 0.0)) && !t.inside(Vec3::ZERO));
}

#[test]
fn polygon_with_hole_even_odd() {
    // The notes' letter O: an outer square with a square hole.
    let outer = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(0.0, 6.0, 0.0),
        Vec3::new(4.0, 6.0, 0.0),
        Vec3::new(4.0, 0.0, 0.0),
    ];
    let hole = vec![
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, 5.0, 0.0),
        Vec3::new(3.0, 5.0, 0.0),
        Vec3::new(3.0, 1.0, 0.0),
    ];
    let g = Geometry::Polygon(Box::new(PolygonGeometry::new(&[outer, hole]).unwrap()));
    assert!(first(&g, Vec3::new(0.5, 3.0, -1.0), Vec3::Z).is_some());
    assert!(
        first(&g, Vec3::new(2.0, 3.0, -1.0), Vec3::Z).is_none(),
        "the hole"
    );
    assert!(first(&g, Vec3::new(5.0, 3.0, -1.0), Vec3::Z).is_none());
}

#[test]
fn plane_and_disc() {
    let p = Geometry::Plane {
        normal: Vec3::Y,
        d: 1.0,
    };
    assert!((first(&p, Vec3::new(0.0, 3.0, 0.0), -Vec3::Y).unwrap() - 2.0).abs() < 1e-12);
    assert!(
        first(&p, Vec3::new(0.0, 3.0, 0.0), Vec3::X).is_none(),
        "parallel"
    );
    assert!(p.inside(Vec3::ZERO) && !p.inside(Vec3::new(0.0, 2.0, 0.0)));
    let d = Geometry::Disc {
        center: Vec3::ZERO,
        normal: Vec3::Y,
        radius2: 1.0,
        hole2: 0.25,
    };
    assert!(first(&d, Vec3::new(0.7, 1.0, 0.0), -Vec3::Y).is_some());
    assert!(
        first(&d, Vec3::new(0.2, 1.0, 0.0), -Vec3::Y).is_none(),
        "hole"
    );
    assert!(first(&d, Vec3::new(1.2, 1.0, 0.0), -Vec3::Y).is_none());
}

// ---------------------------------------------------------------------------
// Property tests of the whole contract, over every shape kind. Fixed seeds:
// each run draws the same numbers.

use std::f64::consts::{PI, TAU};

use luz_math::Bounds3;

use crate::sampling::{chi_square, SampleRng};

/// Uniform numbers, points and directions from a fixed seed.
struct Draw(SampleRng);

impl Draw {
    fn new(seed: u64) -> Draw {
        Draw(SampleRng::from_seed(seed))
    }
    fn f(&mut self) -> f64 {
        self.0.next_f64()
    }
    fn u2(&mut self) -> [f64; 2] {
        [self.f(), self.f()]
    }
    fn direction(&mut self) -> Vec3 {
        crate::warp::uniform_sphere(self.u2())
    }
    fn in_box(&mut self, b: &Bounds3) -> Vec3 {
        let d = b.max - b.min;
        b.min + Vec3::new(self.f() * d.x, self.f() * d.y, self.f() * d.z)
    }
}

/// A mesh traced through a BVH, as the world builds one.
fn mesh_geometry(
    vertices: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    uvs: Vec<[f64; 2]>,
    uv_indices: Vec<Option<[u32; 3]>>,
    inside_vector: Option<Vec3>,
) -> Geometry {
    let tri_mesh = crate::accel::TriangleMesh {
        positions: vertices
            .iter()
            .map(|v| [v.x as f32, v.y as f32, v.z as f32])
            .collect(),
        indices: triangles.clone(),
    };
    let accel = Box::new(crate::accel::bvh::TriangleBvh::build(&tri_mesh));
    let bounds = triangles
        .iter()
        .flatten()
        .fold(Bounds3::EMPTY, |b, &i| b.include(vertices[i as usize]));
    Geometry::Mesh(Arc::new(MeshGeometry {
        vertices,
        normals: Vec::new(),
        normal_indices: vec![None; triangles.len()],
        triangles,
        uvs,
        uv_indices,
        tri_mesh,
        accel,
        bounds,
        inside_vector,
    }))
}

/// A closed mesh: a coarse sphere's tessellation with its vertices shared.
fn closed_mesh() -> Geometry {
    let s = Geometry::Sphere {
        center: Vec3::new(0.2, 0.1, -0.3),
        radius: 1.1,
    };
    let mut vertices: Vec<Vec3> = Vec::new();
    let mut index = |v: Vec3| match vertices.iter().position(|w| *w == v) {
        Some(i) => i as u32,
        None => {
            vertices.push(v);
            (vertices.len() - 1) as u32
        }
    };
    let triangles: Vec<[u32; 3]> = s
        .tessellate(0.45)
        .into_iter()
        .map(|t| t.map(&mut index))
        .collect();
    mesh_geometry(
        vertices,
        triangles,
        Vec::new(),
        Vec::new(),
        Some(Vec3::new(0.31, 0.83, 0.47)),
    )
}

/// An open mesh: a tilted 1.5 × 1 rectangle with uv vectors at its corners.
fn uv_square() -> Geometry {
    let (o, a, b) = (
        Vec3::new(0.1, 0.2, 0.3),
        Vec3::new(1.2, 0.0, 0.9),
        Vec3::new(-0.36, 0.8, 0.48),
    );
    mesh_geometry(
        vec![o, o + a, o + a + b, o + b],
        vec![[0, 1, 2], [0, 2, 3]],
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![Some([0, 1, 2]), Some([0, 2, 3])],
        None,
    )
}

/// The letter O: a 4 × 6 square with a 2 × 4 hole, in the plane z = 0.
fn letter_o() -> Geometry {
    let v = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let outer = vec![v(0.0, 0.0), v(0.0, 6.0), v(4.0, 6.0), v(4.0, 0.0)];
    let hole = vec![v(1.0, 1.0), v(1.0, 5.0), v(3.0, 5.0), v(3.0, 1.0)];
    Geometry::Polygon(Box::new(PolygonGeometry::new(&[outer, hole]).unwrap()))
}

/// A concave star in a tilted plane.
fn star() -> Geometry {
    let (a, b) = crate::warp::orthonormal_basis(Vec3::new(0.3, 0.8, 0.52).normalize());
    let pts: Vec<Vec3> = (0..10)
        .map(|i| {
            let t = i as f64 * PI / 5.0;
            let r = if i % 2 == 0 { 1.3 } else { 0.5 };
            Vec3::new(0.2, -0.1, 0.4) + a * (r * t.cos()) + b * (r * t.sin())
        })
        .collect();
    Geometry::Polygon(Box::new(PolygonGeometry::new(&[pts]).unwrap()))
}

fn cone(base_radius: f64, cap_radius: f64, open: bool) -> Geometry {
    Geometry::Cone {
        base: Vec3::new(0.1, -0.4, 0.2),
        axis: Vec3::new(0.3, 1.0, -0.2).normalize(),
        length: 1.5,
        base_radius,
        cap_radius,
        open,
    }
}

fn disc(radius: f64, hole: f64) -> Geometry {
    Geometry::Disc {
        center: Vec3::new(-0.2, 0.3, 0.1),
        normal: Vec3::new(0.4, 0.2, -0.9).normalize(),
        radius2: radius * radius,
        hole2: hole * hole,
    }
}

fn torus() -> Geometry {
    Geometry::Torus {
        major: 1.5,
        minor: 0.4,
    }
}

/// Every shape kind, by name, and whether it is closed (has an inside that
/// crossings count).
fn cases() -> Vec<(&'static str, Geometry, bool)> {
    vec![
        (
            "sphere",
            Geometry::Sphere {
                center: Vec3::new(0.3, -0.2, 0.1),
                radius: 1.2,
            },
            true,
        ),
        (
            "plane",
            Geometry::Plane {
                normal: Vec3::new(0.3, 1.0, 0.2).normalize(),
                d: 0.5,
            },
            false,
        ),
        (
            "box",
            Geometry::Box {
                min: Vec3::new(-1.0, -0.5, -0.25),
                max: Vec3::new(0.75, 1.0, 1.5),
            },
            true,
        ),
        ("cylinder", cone(0.7, 0.7, false), true),
        ("open cylinder", cone(0.7, 0.7, true), false),
        ("frustum", cone(1.0, 0.3, false), true),
        ("cone", cone(0.8, 0.0, false), true),
        ("open frustum", cone(0.4, 1.1, true), false),
        ("disc", disc(1.1, 0.0), false),
        ("annulus", disc(1.1, 0.4), false),
        ("torus", torus(), true),
        ("letter O", letter_o(), false),
        ("star", star(), false),
        ("closed mesh", closed_mesh(), true),
        ("uv square", uv_square(), false),
    ]
}

/// A length that sets each shape's tolerances: its bounds' diagonal (1 for
/// the plane).
fn scale(g: &Geometry) -> f64 {
    let b = g.bounds();
    if b.is_finite() {
        b.diagonal().length()
    } else {
        1.0
    }
}

/// Relative tolerance on positions: the mesh is traced in `f32`.
fn position_tolerance(g: &Geometry) -> f64 {
    if matches!(g, Geometry::Mesh(_)) {
        1e-5
    } else {
        1e-7
    }
}

/// Distance from `p` to the segment `a`–`b` in a 2D plane.
fn segment_distance_2d(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.0 - a.0 - t * dx).powi(2) + (p.1 - a.1 - t * dy).powi(2)).sqrt()
}

/// Distance from `p` to the triangle `t`.
fn triangle_distance(p: Vec3, t: &[Vec3; 3]) -> f64 {
    let [a, b, c] = *t;
    let n = (b - a).cross(c - a);
    let nn = n.length_squared();
    // Inside the prism over the triangle: the distance to its plane.
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(x, y)| (y - x).cross(p - x).dot(n) >= 0.0);
    if inside && nn > 0.0 {
        return (p - a).dot(n).abs() / nn.sqrt();
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(x, y)| {
            let d = y - x;
            let s = ((p - x).dot(d) / d.length_squared()).clamp(0.0, 1.0);
            (p - (x + d * s)).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the shape's surface, computed here independently of
/// the shape's code (polygons: to the plane, for points over the region).
fn surface_distance(g: &Geometry, p: Vec3) -> f64 {
    match g {
        Geometry::Sphere { center, radius } => ((p - *center).length() - radius).abs(),
        Geometry::Plane { normal, d } => (normal.dot(p) - d).abs(),
        Geometry::Box { min, max } => {
            let b = Bounds3::new(*min, *max);
            if b.contains(p) {
                (0..3)
                    .map(|a| (p[a] - min[a]).min(max[a] - p[a]))
                    .fold(f64::INFINITY, f64::min)
            } else {
                (*min - p).max(p - *max).max(Vec3::ZERO).length()
            }
        }
        Geometry::Cone {
            base,
            axis,
            length,
            base_radius,
            cap_radius,
            open,
        } => {
            let o = p - *base;
            let h = o.dot(*axis);
            let q = (h, (o - *axis * h).length());
            let (r1, r2) = (base_radius.abs(), cap_radius.abs());
            let mut d = segment_distance_2d(q, (0.0, r1), (*length, r2));
            if !open {
                d = d
                    .min(segment_distance_2d(q, (0.0, 0.0), (0.0, r1)))
                    .min(segment_distance_2d(q, (*length, 0.0), (*length, r2)));
            }
            d
        }
        Geometry::Disc {
            center,
            normal,
            radius2,
            hole2,
        } => {
            let o = p - *center;
            let z = normal.dot(o);
            let rho = (o - *normal * z).length();
            segment_distance_2d((rho, z), (hole2.sqrt(), 0.0), (radius2.sqrt(), 0.0))
        }
        Geometry::Torus { major, minor } => {
            let q = (p.x * p.x + p.z * p.z).sqrt() - major;
            ((q * q + p.y * p.y).sqrt() - minor).abs()
        }
        Geometry::Polygon(pg) => (pg.normal.dot(p) - pg.d).abs(),
        Geometry::Mesh(_) => g
            .flat_triangles()
            .unwrap()
            .iter()
            .map(|t| triangle_distance(p, t))
            .fold(f64::INFINITY, f64::min),
        Geometry::Poly(_)
        | Geometry::Superellipsoid { .. }
        | Geometry::Sweep(_)
        | Geometry::Lathe(_)
        | Geometry::Sor(_)
        | Geometry::Ovus(_)
        | Geometry::Lemon(_)
        | Geometry::Blob(_)
        | Geometry::Isosurface(_)
        | Geometry::Parametric(_)
        | Geometry::HeightField(_)
        | Geometry::BicubicPatch(_)
        | Geometry::SphereSweep(_)
        | Geometry::Julia(_) => {
            unreachable!("these surfaces have their own tests")
        }
    }
}

/// Every hit of a ray, nearest first.
fn hits_along(g: &Geometry, ray: &Ray, t_min: f64) -> Vec<ShapeHit> {
    let mut hits: Vec<ShapeHit> = Vec::new();
    g.all_hits(ray, t_min, f64::INFINITY, &mut hits);
    hits.sort_by(|a, b| a.t.total_cmp(&b.t));
    hits
}

/// `g` meets `ray` where `reference` does: as many hits, each within
/// `tol(t)` of the reference's `t`, and (given `normals`) unit normals within
/// that distance of the reference's.
fn assert_same_hits(
    g: &Geometry,
    reference: &Geometry,
    ray: &Ray,
    tol: impl Fn(f64) -> f64,
    normals: Option<f64>,
) {
    let (a, b) = (hits_along(g, ray, 0.0), hits_along(reference, ray, 0.0));
    assert_eq!(a.len(), b.len(), "along {ray:?}");
    for (x, y) in a.iter().zip(&b) {
        assert!((x.t - y.t).abs() < tol(y.t), "{} vs {}", x.t, y.t);
        if let Some(n) = normals {
            let p = ray.at(x.t);
            let (m, k) = (
                g.normal(p, x).normalize(),
                reference.normal(p, y).normalize(),
            );
            assert!((m - k).length() < n, "normal {m:?} vs {k:?} at {p:?}");
        }
    }
}

/// A point of the surface by area, its unit outward normal and its triangle
/// (0 for curved shapes): `sample_curved`, or the flat triangles by area.
fn sample_surface(g: &Geometry, draw: &mut Draw) -> Option<(Vec3, Vec3, u32)> {
    if let Some(tris) = g.flat_triangles() {
        let areas: Vec<f64> = tris.iter().map(triangle_area).collect();
        let total: f64 = areas.iter().sum();
        let mut x = draw.f() * total;
        let mut i = 0;
        while i + 1 < tris.len() && x >= areas[i] {
            x -= areas[i];
            i += 1;
        }
        let (b1, b2) = crate::warp::uniform_triangle(draw.u2());
        let t = &tris[i];
        let p = t[0] * (1.0 - b1 - b2) + t[1] * b1 + t[2] * b2;
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        return Some((p, n, i as u32));
    }
    let (p, n) = g.sample_curved(draw.u2())?;
    Some((p, n, 0))
}

#[test]
fn inside_agrees_with_the_parity_of_crossings() {
    for (name, g, closed) in cases() {
        if !closed {
            continue;
        }
        let mut draw = Draw::new(11);
        let b = g.bounds();
        let grow = b.diagonal() * 0.2;
        let region = Bounds3::new(b.min - grow, b.max + grow);
        let skip = if matches!(g, Geometry::Mesh(_)) {
            1e-4
        } else {
            1e-6
        } * scale(&g);
        let (mut tested, mut inside) = (0, 0);
        for _ in 0..4000 {
            let p = draw.in_box(&region);
            let d = draw.direction();
            if surface_distance(&g, p) < skip {
                continue;
            }
            let crossings = hits_along(&g, &Ray::new(p, d), 0.0).len();
            assert_eq!(
                g.inside(p),
                crossings % 2 == 1,
                "{name}: at {p:?} towards {d:?}, {crossings} crossings"
            );
            tested += 1;
            inside += usize::from(g.inside(p));
        }
        assert!(tested > 3900 && inside > 200, "{name}: {tested} {inside}");
    }
}

#[test]
fn bounds_contain_every_hit() {
    for (name, g, _) in cases() {
        let mut draw = Draw::new(12);
        let b = g.bounds();
        let region = if b.is_finite() {
            b
        } else {
            Bounds3::new(Vec3::splat(-3.0), Vec3::splat(3.0))
        };
        let s = scale(&g);
        let tol = s * if matches!(g, Geometry::Mesh(_)) {
            1e-5
        } else {
            1e-9
        };
        let grown = Bounds3::new(b.min - Vec3::splat(tol), b.max + Vec3::splat(tol));
        let mut count = 0;
        for _ in 0..3000 {
            let through = draw.in_box(&region);
            let d = draw.direction() * (0.5 + draw.f());
            let ray = Ray::new(through - d * (4.0 * s), d);
            for h in hits_along(&g, &ray, 0.0) {
                let p = ray.at(h.t);
                assert!(grown.contains(p), "{name}: hit {p:?} outside {b:?}");
                count += 1;
            }
        }
        assert!(count > 500, "{name}: only {count} hits");
    }
}

#[test]
fn sampled_points_lie_on_the_surface_with_its_normal() {
    for (name, g, _) in cases() {
        let mut draw = Draw::new(13);
        let s = scale(&g);
        let tol = position_tolerance(&g) * s;
        let mut n_samples = 0;
        for _ in 0..3000 {
            let Some((p, n, _)) = sample_surface(&g, &mut draw) else {
                break;
            };
            n_samples += 1;
            assert!(
                (n.length() - 1.0).abs() < 1e-12,
                "{name}: |n| {}",
                n.length()
            );
            assert!(
                surface_distance(&g, p) <= tol,
                "{name}: {p:?} off the surface"
            );
            // From outside, back along the normal: one of the hits is the point.
            let ray = Ray::new(p + n * (0.25 * s), -n);
            let hits = hits_along(&g, &ray, 0.0);
            let (err, h) = hits
                .iter()
                .map(|h| ((ray.at(h.t) - p).length(), h))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or_else(|| panic!("{name}: no hit back at {p:?}"));
            assert!(err <= tol, "{name}: re-intersection {err} from {p:?}");
            let m = g.normal(ray.at(h.t), h).normalize();
            assert!(
                m.cross(n).length() < 1e-6 && m.dot(n) > 0.0,
                "{name}: normal {m:?} vs sampled {n:?} at {p:?}"
            );
            // sampled_normal agrees for the curved samplers.
            if g.flat_triangles().is_none() {
                let k = g.sampled_normal(p).unwrap();
                assert!(
                    (k - n).length() < 1e-6,
                    "{name}: sampled_normal {k:?} vs {n:?}"
                );
            }
            let (u, v) = g.uv(ray.at(h.t), h);
            assert!(
                (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v),
                "{name}: uv {u} {v}"
            );
        }
        let samples_expected = !matches!(g, Geometry::Plane { .. });
        assert_eq!(n_samples > 0, samples_expected, "{name}: sampler");
    }
}

/// Bins over a surface with the analytic area of each, and which bin a
/// sampled point (position, normal, triangle) falls in.
struct Binning<'a> {
    areas: Vec<f64>,
    bin: Box<dyn Fn(Vec3, Vec3, u32) -> usize + 'a>,
}

/// Bins of a shape: by its uv, or equal-area bins (the sphere's in
/// (cos θ, φ), the closed mesh's by triangle).
fn binning(g: &Geometry) -> Binning<'_> {
    let hit = |index: u32| ShapeHit {
        t: 0.0,
        index,
        uv: (0.0, 0.0),
    };
    let cell = |x: f64, n: usize| ((x * n as f64) as usize).min(n - 1);
    match g {
        Geometry::Sphere { center, radius } => {
            let (nz, nu) = (20, 20);
            Binning {
                areas: vec![4.0 * PI * radius * radius / (nz * nu) as f64; nz * nu],
                bin: Box::new(move |p, _, _| {
                    let z = (p - *center).y / radius;
                    cell((z + 1.0) / 2.0, nz) * nu + cell(g.uv(p, &hit(0)).0, nu)
                }),
            }
        }
        Geometry::Cone {
            axis,
            length,
            base_radius,
            cap_radius,
            open,
            ..
        } => {
            let (nu, nt, nr) = (16, 16, 4);
            let (r1, r2) = (*base_radius, *cap_radius);
            let slant = (length * length + (r1 - r2) * (r1 - r2)).sqrt();
            let r = |t: f64| r1 + (r2 - r1) * t;
            let mut areas = Vec::new();
            for j in 0..nt {
                let (ta, tb) = (j as f64 / nt as f64, (j + 1) as f64 / nt as f64);
                let a = PI * (r(ta) + r(tb)) * slant * (tb - ta) / nu as f64;
                areas.extend(std::iter::repeat_n(a, nu));
            }
            for rc in [r1, r2] {
                for k in 0..nr {
                    let f = ((k + 1) * (k + 1) - k * k) as f64 / (nr * nr) as f64;
                    let a = if *open {
                        0.0
                    } else {
                        PI * rc * rc * f / nu as f64
                    };
                    areas.extend(std::iter::repeat_n(a, nu));
                }
            }
            let axis = *axis;
            Binning {
                areas,
                bin: Box::new(move |p, n, _| {
                    let c = n.dot(axis);
                    let face = if c > 1.0 - 1e-12 {
                        2
                    } else if c < -1.0 + 1e-12 {
                        1
                    } else {
                        0
                    };
                    let (u, v) = g.uv(p, &hit(face));
                    match face {
                        0 => cell(v, nt) * nu + cell(u, nu),
                        f => nt * nu + ((f - 1) as usize * nr + cell(v, nr)) * nu + cell(u, nu),
                    }
                }),
            }
        }
        Geometry::Disc { radius2, hole2, .. } => {
            let (nu, nv) = (16, 8);
            let (outer, hole) = (radius2.sqrt(), hole2.sqrt());
            let rho = |v: f64| hole + (outer - hole) * v;
            let mut areas = Vec::new();
            for j in 0..nv {
                let (a, b) = (rho(j as f64 / nv as f64), rho((j + 1) as f64 / nv as f64));
                areas.extend(std::iter::repeat_n(PI * (b * b - a * a) / nu as f64, nu));
            }
            Binning {
                areas,
                bin: Box::new(move |p, _, _| {
                    let (u, v) = g.uv(p, &hit(0));
                    cell(v, nv) * nu + cell(u, nu)
                }),
            }
        }
        Geometry::Torus { major, minor } => {
            let (nu, nv) = (16, 16);
            let (big, small) = (*major, *minor);
            let primitive = |v: f64| big * TAU * v + small * (TAU * v).sin();
            let mut areas = Vec::new();
            for j in 0..nv {
                let (a, b) = (j as f64 / nv as f64, (j + 1) as f64 / nv as f64);
                let area = small * (TAU / nu as f64) * (primitive(b) - primitive(a));
                areas.extend(std::iter::repeat_n(area, nu));
            }
            Binning {
                areas,
                bin: Box::new(move |p, _, _| {
                    let (u, v) = g.uv(p, &hit(0));
                    cell(v, nv) * nu + cell(u, nu)
                }),
            }
        }
        Geometry::Box { min, max } => {
            let n = 8;
            let d = *max - *min;
            let mut areas = Vec::new();
            for face in 0..6 {
                let a = face / 2;
                let area = d[(a + 1) % 3] * d[(a + 2) % 3];
                areas.extend(std::iter::repeat_n(area / (n * n) as f64, n * n));
            }
            Binning {
                areas,
                // flat_triangles lists two triangles per face, in face order.
                bin: Box::new(move |p, _, tri| {
                    let face = tri / 2;
                    let (u, v) = g.uv(p, &hit(face));
                    face as usize * n * n + cell(v, n) * n + cell(u, n)
                }),
            }
        }
        Geometry::Polygon(pg) if whole_units(pg) => {
            // The letter O: its frame's bounds are whole units, and each unit
            // cell is wholly in or out of the region.
            let (mut lo, mut hi) = (
                (f64::INFINITY, f64::INFINITY),
                (f64::NEG_INFINITY, f64::NEG_INFINITY),
            );
            for &(x, y) in pg.edges.iter().flatten() {
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
            let (w, h) = (hi.0 - lo.0, hi.1 - lo.1);
            let (nx, ny) = (w.round() as usize, h.round() as usize);
            let mut areas = Vec::new();
            for j in 0..ny {
                for i in 0..nx {
                    let (x, y) = (lo.0 + i as f64 + 0.5, lo.1 + j as f64 + 0.5);
                    areas.push(if polygon_contains(pg, x, y) { 1.0 } else { 0.0 });
                }
            }
            Binning {
                areas,
                bin: Box::new(move |p, _, _| {
                    let (u, v) = g.uv(p, &hit(0));
                    cell(v, ny) * nx + cell(u, nx)
                }),
            }
        }
        Geometry::Mesh(m) if !m.uvs.is_empty() => {
            // The uv square: uv is affine over the rectangle.
            let n = 16;
            let total = g.area().unwrap();
            Binning {
                areas: vec![total / (n * n) as f64; n * n],
                bin: Box::new(move |p, _, tri| {
                    let t = g.flat_triangles().unwrap()[tri as usize];
                    let (b1, b2) = barycentric(p, &t);
                    let (u, v) = g.uv(
                        p,
                        &ShapeHit {
                            t: 0.0,
                            index: tri,
                            uv: (b1, b2),
                        },
                    );
                    cell(v, n) * n + cell(u, n)
                }),
            }
        }
        // Other polygons and meshes: by their flat triangles.
        Geometry::Polygon(_) | Geometry::Mesh(_) => Binning {
            areas: g
                .flat_triangles()
                .unwrap()
                .iter()
                .map(triangle_area)
                .collect(),
            bin: Box::new(|_, _, tri| tri as usize),
        },
        Geometry::Plane { .. }
        | Geometry::Poly(_)
        | Geometry::Superellipsoid { .. }
        | Geometry::Sweep(_)
        | Geometry::Lathe(_)
        | Geometry::Sor(_)
        | Geometry::Ovus(_)
        | Geometry::Lemon(_)
        | Geometry::Blob(_)
        | Geometry::Isosurface(_)
        | Geometry::Parametric(_)
        | Geometry::HeightField(_)
        | Geometry::BicubicPatch(_)
        | Geometry::SphereSweep(_)
        | Geometry::Julia(_) => {
            unreachable!("no sampler")
        }
    }
}

/// True when the polygon's edges run along whole units of its frame.
fn whole_units(pg: &PolygonGeometry) -> bool {
    let whole = |x: f64| (x - x.round()).abs() < 1e-9;
    pg.edges
        .iter()
        .flatten()
        .all(|&(x, y)| whole(x) && whole(y))
}

/// Barycentric coordinates `(b1, b2)` of `p` in the triangle `t`.
fn barycentric(p: Vec3, t: &[Vec3; 3]) -> (f64, f64) {
    let (e1, e2, q) = (t[1] - t[0], t[2] - t[0], p - t[0]);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (q1, q2) = (q.dot(e1), q.dot(e2));
    let det = d11 * d22 - d12 * d12;
    ((q1 * d22 - q2 * d12) / det, (q2 * d11 - q1 * d12) / det)
}

/// Pearson's chi-square of `points` in `b`'s bins against the counts their
/// areas give, and its degrees of freedom (bins expecting under 5 pooled).
fn chi_square_by_area(b: &Binning<'_>, points: &[(Vec3, Vec3, u32)]) -> (f64, usize) {
    let mut counts = vec![0u64; b.areas.len()];
    for &(p, n, t) in points {
        counts[(b.bin)(p, n, t)] += 1;
    }
    let total: f64 = b.areas.iter().sum();
    let expected: Vec<f64> = b
        .areas
        .iter()
        .map(|a| a / total * points.len() as f64)
        .collect();
    let big = expected.iter().filter(|&&e| e >= 5.0).count();
    let pooled = expected.iter().any(|&e| e > 0.0 && e < 5.0);
    let dof = big + usize::from(pooled) - 1;
    (chi_square::statistic_against(&counts, &expected), dof)
}

#[test]
fn samples_are_uniform_by_area_by_chi_square() {
    let n = 100_000;
    for (k, (name, g, _)) in cases().into_iter().enumerate() {
        if matches!(g, Geometry::Plane { .. }) {
            continue;
        }
        let b = binning(&g);
        // The bins tile the surface: their areas add up to area().
        let sum: f64 = b.areas.iter().sum();
        let area = g.area().unwrap();
        assert!(
            (sum - area).abs() <= 1e-9 * area,
            "{name}: bins {sum} vs area {area}"
        );
        let mut draw = Draw::new(100 + k as u64);
        let points: Vec<_> = (0..n)
            .map(|_| sample_surface(&g, &mut draw).unwrap())
            .collect();
        let (s, dof) = chi_square_by_area(&b, &points);
        let crit = chi_square::critical(dof);
        println!("chi-square {name}: {s:.1} (dof {dof}, critical {crit:.1})");
        assert!(s < crit, "{name}: chi2 {s} >= {crit} (dof {dof})");
    }
}

#[test]
fn the_chi_square_test_rejects_biased_samplers() {
    let n = 100_000;
    // A frustum sampled with a uniform height (ignoring that the density grows
    // with the radius), and a torus with a uniform tube angle (ignoring
    // R + r cos φ): the same bins must reject both.
    let frustum = &cone(0.4, 1.1, true);
    let Geometry::Cone {
        base,
        axis,
        length,
        base_radius: r1,
        cap_radius: r2,
        ..
    } = frustum
    else {
        unreachable!()
    };
    let (a, b) = crate::warp::orthonormal_basis(*axis);
    let k = (r2 - r1) / length;
    let mut draw = Draw::new(200);
    let points: Vec<_> = (0..n)
        .map(|_| {
            let (t, phi) = (draw.f(), TAU * draw.f());
            let dir = a * phi.cos() + b * phi.sin();
            let p = *base + *axis * (length * t) + dir * (r1 + (r2 - r1) * t);
            (p, (dir - *axis * k).normalize(), 0)
        })
        .collect();
    let (s, dof) = chi_square_by_area(&binning(frustum), &points);
    let crit = chi_square::critical(dof);
    println!("biased frustum: chi-square {s:.1} (dof {dof}, critical {crit:.1})");
    assert!(s > crit, "uniform height passed: {s} < {crit}");

    let ring = &torus();
    let Geometry::Torus { major, minor } = ring else {
        unreachable!()
    };
    let points: Vec<_> = (0..n)
        .map(|_| {
            let (phi, theta) = (TAU * draw.f(), TAU * draw.f());
            let n = Vec3::new(phi.cos() * theta.cos(), phi.sin(), phi.cos() * theta.sin());
            let c = Vec3::new(major * theta.cos(), 0.0, major * theta.sin());
            (c + n * *minor, n, 0)
        })
        .collect();
    let (s, dof) = chi_square_by_area(&binning(ring), &points);
    let crit = chi_square::critical(dof);
    println!("biased torus: chi-square {s:.1} (dof {dof}, critical {crit:.1})");
    assert!(s > crit, "uniform tube angle passed: {s} < {crit}");
}

/// Analytic volumes of the closed shapes of [`cases`].
fn volume(g: &Geometry) -> f64 {
    match g {
        Geometry::Sphere { radius, .. } => 4.0 / 3.0 * PI * radius.powi(3),
        Geometry::Box { min, max } => {
            let d = *max - *min;
            d.x * d.y * d.z
        }
        Geometry::Cone {
            length,
            base_radius: a,
            cap_radius: b,
            ..
        } => PI * length * (a * a + a * b + b * b) / 3.0,
        Geometry::Torus { major, minor } => 2.0 * PI * PI * major * minor * minor,
        Geometry::Mesh(_) => signed_volume(&g.flat_triangles().unwrap()),
        _ => unreachable!(),
    }
}

/// Volume enclosed by outward triangles (divergence theorem).
fn signed_volume(tris: &[[Vec3; 3]]) -> f64 {
    tris.iter().map(|t| t[0].dot(t[1].cross(t[2])) / 6.0).sum()
}

#[test]
fn tessellations_lie_on_the_surface_and_cover_its_area() {
    for (name, g, closed) in cases() {
        let s = scale(&g);
        let tris = g.tessellate(s / 20.0);
        if matches!(g, Geometry::Plane { .. }) {
            assert!(tris.is_empty());
            continue;
        }
        let area = g.area().unwrap();
        for size in [s / 40.0, s / 20.0, s / 3.0] {
            let tris = g.tessellate(size);
            let mut total = 0.0;
            for t in &tris {
                for v in t {
                    let d = surface_distance(&g, *v);
                    assert!(d <= 1e-12 * s, "{name}: vertex {v:?} at {d}");
                }
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    let e = (b - a).length();
                    assert!(e <= 1.5 * size, "{name}: edge {e} for size {size}");
                }
                total += triangle_area(t);
                // Orientation: outwards (closed shapes), along the normal (the rest).
                let c = (t[0] + t[1] + t[2]) * (1.0 / 3.0);
                let n = (t[1] - t[0]).cross(t[2] - t[0]);
                let want = match &g {
                    Geometry::Polygon(pg) => pg.normal,
                    Geometry::Mesh(_) => {
                        let f = g.flat_triangles().unwrap();
                        let parent = f
                            .iter()
                            .min_by(|a, b| {
                                triangle_distance(c, a).total_cmp(&triangle_distance(c, b))
                            })
                            .unwrap();
                        (parent[1] - parent[0]).cross(parent[2] - parent[0])
                    }
                    Geometry::Box { min, max } => {
                        let (mut best, mut axis) = (f64::INFINITY, Vec3::ZERO);
                        for a in 0..3 {
                            for (d, sign) in [(c[a] - min[a], -1.0), (max[a] - c[a], 1.0)] {
                                if d < best {
                                    best = d;
                                    axis = Vec3::ZERO;
                                    axis[a] = sign;
                                }
                            }
                        }
                        axis
                    }
                    _ => g.sampled_normal(c).unwrap(),
                };
                assert!(n.dot(want) > 0.0, "{name}: triangle {t:?} faces in");
            }
            let fine = size < s / 30.0;
            if fine {
                assert!(
                    (total - area).abs() <= 0.02 * area,
                    "{name}: tessellated area {total} vs {area}"
                );
                println!(
                    "tessellation {name}: {} triangles, area {total:.5} vs {area:.5}",
                    tris.len()
                );
            }
            if closed && fine {
                let (v, want) = (signed_volume(&tris), volume(&g));
                assert!(
                    (v - want).abs() <= 0.02 * want,
                    "{name}: volume {v} vs {want}"
                );
            }
            // The parametric and grid tessellations are watertight: every
            // edge is met by one going the other way, on the same points.
            if closed && !matches!(g, Geometry::Mesh(_)) {
                let key = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
                let mut edges = std::collections::HashMap::new();
                for t in &tris {
                    for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                        *edges.entry((key(a), key(b))).or_insert(0i32) += 1;
                    }
                }
                for (&(a, b), &c) in &edges {
                    let back = edges.get(&(b, a)).copied().unwrap_or(0);
                    assert_eq!(c, back, "{name}: an open edge at size {size}");
                }
            }
        }
        // Polygons: every small triangle lies in the region.
        if let Geometry::Polygon(pg) = &g {
            for t in &tris {
                let c = (t[0] + t[1] + t[2]) * (1.0 / 3.0);
                assert!(
                    polygon_contains(pg, c.dot(pg.u), c.dot(pg.v)),
                    "{name}: {t:?} area {}",
                    triangle_area(t)
                );
            }
        }
    }
}

#[test]
fn areas_are_the_analytic_ones() {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    let by_name: std::collections::HashMap<_, _> =
        cases().into_iter().map(|(n, g, _)| (n, g)).collect();
    let area = |n: &str| by_name[n].area();
    let slant = |a: f64, b: f64| (1.5f64 * 1.5 + (a - b) * (a - b)).sqrt();
    assert!(close(area("sphere").unwrap(), 4.0 * PI * 1.44));
    assert_eq!(area("plane"), None);
    assert!(close(
        area("box").unwrap(),
        2.0 * (1.75 * 1.5 + 1.5 * 1.75 + 1.75 * 1.75)
    ));
    assert!(close(
        area("cylinder").unwrap(),
        TAU * 0.7 * 1.5 + 2.0 * PI * 0.49
    ));
    assert!(close(area("open cylinder").unwrap(), TAU * 0.7 * 1.5));
    assert!(close(
        area("frustum").unwrap(),
        PI * 1.3 * slant(1.0, 0.3) + PI * (1.0 + 0.09)
    ));
    assert!(close(
        area("cone").unwrap(),
        PI * 0.8 * slant(0.8, 0.0) + PI * 0.64
    ));
    assert!(close(
        area("open frustum").unwrap(),
        PI * 1.5 * slant(0.4, 1.1)
    ));
    assert!(close(area("disc").unwrap(), PI * 1.21));
    assert!(close(area("annulus").unwrap(), PI * (1.21 - 0.16)));
    assert!(close(area("torus").unwrap(), 4.0 * PI * PI * 1.5 * 0.4));
    assert!(close(area("letter O").unwrap(), 24.0 - 8.0));
    // The star: ten triangles from its centre, each ½ r₁ r₂ sin 36°.
    assert!(close(
        area("star").unwrap(),
        10.0 * 0.5 * 1.3 * 0.5 * (PI / 5.0).sin()
    ));
    assert!(close(area("uv square").unwrap(), 1.5 * 1.0));
    // The closed mesh: its triangles' areas.
    let m = &by_name["closed mesh"];
    let sum: f64 = m.flat_triangles().unwrap().iter().map(triangle_area).sum();
    assert!(close(m.area().unwrap(), sum));
}

#[test]
fn uv_follows_each_shapes_parameterisation() {
    let h = |index: u32| ShapeHit {
        t: 0.0,
        index,
        uv: (0.0, 0.0),
    };
    let near =
        |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
    let s = Geometry::Sphere {
        center: Vec3::new(1.0, 2.0, 3.0),
        radius: 2.0,
    };
    // POV-Ray's spherical map: +x at u = 0, +z at u = 1/4, the poles at v = 0, 1.
    assert!(near(s.uv(Vec3::new(3.0, 2.0, 3.0), &h(0)), (0.0, 0.5)));
    assert!(near(s.uv(Vec3::new(1.0, 2.0, 5.0), &h(0)), (0.25, 0.5)));
    assert!(near(s.uv(Vec3::new(1.0, 4.0, 3.0), &h(0)), (0.0, 1.0)));
    assert!((s.uv(Vec3::new(1.0, 0.0, 3.0), &h(0)).1).abs() < 1e-12);
    let b = Geometry::Box {
        min: Vec3::ZERO,
        max: Vec3::new(2.0, 4.0, 8.0),
    };
    // Face +x (index 1): (y, z) normalised.
    assert!(near(b.uv(Vec3::new(2.0, 1.0, 6.0), &h(1)), (0.25, 0.75)));
    // Face -z (index 4): (x, y).
    assert!(near(b.uv(Vec3::new(1.0, 1.0, 0.0), &h(4)), (0.5, 0.25)));
    let c = cone(1.0, 0.5, false);
    let Geometry::Cone { base, axis, .. } = &c else {
        unreachable!()
    };
    let (a, _) = crate::warp::orthonormal_basis(*axis);
    let p = *base + *axis * 0.75 + a * 0.75;
    assert!(near(c.uv(p, &h(0)), (0.0, 0.5)));
    assert!(near(c.uv(*base + a * 0.5, &h(1)), (0.0, 0.5)));
    let t = torus();
    assert!(near(t.uv(Vec3::new(1.9, 0.0, 0.0), &h(0)), (0.0, 0.0)));
    assert!(near(t.uv(Vec3::new(0.0, 0.4, 1.5), &h(0)), (0.25, 0.25)));
    let pl = Geometry::Plane {
        normal: Vec3::Y,
        d: 0.0,
    };
    let (u, v) = pl.uv(Vec3::new(2.25, 0.0, -3.5), &h(0));
    assert!((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v));
    // Meshes: interpolated uv vectors, else the barycentrics.
    let m = uv_square();
    let hit = ShapeHit {
        t: 0.0,
        index: 0,
        uv: (0.25, 0.5),
    };
    // Triangle 0 is (0,0), (1,0), (1,1): 0.25 (1,0) + 0.5 (1,1).
    assert!(near(m.uv(Vec3::ZERO, &hit), (0.75, 0.5)));
    let bare = closed_mesh();
    assert!(near(bare.uv(Vec3::ZERO, &hit), (0.25, 0.5)));
}

/// Algebraic surfaces (`quadric`, `quartic`, `poly`): their own data, the
/// surface `PolyData::eval`, computed apart from the shape's intersection code.
mod algebraic {
    use super::*;
    use luz_scene::{PolyData, PolyTerm};

    fn data(order: u32, terms: &[([u8; 3], f64)]) -> PolyData {
        PolyData {
            order,
            terms: terms
                .iter()
                .map(|&(powers, c)| PolyTerm { powers, c })
                .collect(),
            sturm: false,
        }
    }

    /// An ellipsoid `(x-0.2)²/1.5² + y²/0.8² + (z+0.1)² = 1`, expanded.
    fn ellipsoid() -> PolyData {
        let (a, b) = (1.0 / 2.25, 1.0 / 0.64);
        data(
            2,
            &[
                ([2, 0, 0], a),
                ([0, 2, 0], b),
                ([0, 0, 2], 1.0),
                ([1, 0, 0], -0.4 * a),
                ([0, 0, 1], 0.2),
                ([0, 0, 0], 0.04 * a + 0.01 - 1.0),
            ],
        )
    }

    /// The torus R = 1.5, r = 0.4 about y as a quartic:
    /// `(x²+y²+z²+R²-r²)² - 4R²(x²+z²)`.
    fn torus_quartic() -> PolyData {
        let (r2, a2) = (2.25, 0.16);
        let k = r2 - a2;
        // (s + k)² - 4 R² (x² + z²), s = x² + y² + z².
        let mut t: Vec<([u8; 3], f64)> = Vec::new();
        for (p, c) in [
            ([4, 0, 0], 1.0),
            ([0, 4, 0], 1.0),
            ([0, 0, 4], 1.0),
            ([2, 2, 0], 2.0),
            ([2, 0, 2], 2.0),
            ([0, 2, 2], 2.0),
            ([2, 0, 0], 2.0 * k - 4.0 * r2),
            ([0, 2, 0], 2.0 * k),
            ([0, 0, 2], 2.0 * k - 4.0 * r2),
            ([0, 0, 0], k * k),
        ] {
            t.push((p, c));
        }
        data(4, &t)
    }

    /// A sextic: the union-like blob `(x²+y²+z²-1)(x²+y²+z²-4)((x-3)²+y²+z²-0.25)`
    /// has spheres of radius 1 and 2 about the origin and 0.5 about (3,0,0).
    fn shells() -> PolyData {
        // Expand numerically through a small polynomial algebra on terms.
        type P = Vec<([u8; 3], f64)>;
        fn mul(a: &P, b: &P) -> P {
            let mut out: P = Vec::new();
            for (pa, ca) in a {
                for (pb, cb) in b {
                    let p = [pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]];
                    match out.iter_mut().find(|(q, _)| *q == p) {
                        Some((_, c)) => *c += ca * cb,
                        None => out.push((p, ca * cb)),
                    }
                }
            }
            out
        }
        let s = |cx: f64, r: f64| -> P {
            vec![
                ([2, 0, 0], 1.0),
                ([0, 2, 0], 1.0),
                ([0, 0, 2], 1.0),
                ([1, 0, 0], -2.0 * cx),
                ([0, 0, 0], cx * cx - r * r),
            ]
        };
        // The sign of the product: inside where an odd number of factors is negative.
        let p = mul(&mul(&s(0.0, 1.0), &s(0.0, 2.0)), &s(3.0, 0.5));
        data(6, &p)
    }

    fn geometry(d: &PolyData) -> Geometry {
        Geometry::Poly(Box::new(PolyGeometry::new(d).unwrap()))
    }

    /// Distance to the surface to first order, `|P| / |∇P|`, by central differences.
    fn distance(d: &PolyData, p: Vec3) -> f64 {
        let h = 1e-6;
        let g = Vec3::new(
            d.eval(p + Vec3::X * h) - d.eval(p - Vec3::X * h),
            d.eval(p + Vec3::Y * h) - d.eval(p - Vec3::Y * h),
            d.eval(p + Vec3::Z * h) - d.eval(p - Vec3::Z * h),
        ) / (2.0 * h);
        d.eval(p).abs() / g.length().max(1e-300)
    }

    #[test]
    fn a_quadric_sphere_has_the_spheres_hits() {
        let q = geometry(&data(
            2,
            &[
                ([2, 0, 0], 1.0),
                ([0, 2, 0], 1.0),
                ([0, 0, 2], 1.0),
                ([0, 0, 0], -4.0),
            ],
        ));
        let s = Geometry::Sphere {
            center: Vec3::ZERO,
            radius: 2.0,
        };
        let mut draw = Draw::new(31);
        for _ in 0..500 {
            let o = draw.direction() * 5.0;
            let d = (draw.direction() * 1.5 - o) * (0.3 + draw.f());
            assert_same_hits(&q, &s, &Ray::new(o, d), |t| 1e-9 * t.max(1.0), None);
        }
        assert_eq!(
            q.bounds(),
            Bounds3::new(Vec3::splat(-2.0), Vec3::splat(2.0)).union(&q.bounds())
        );
    }

    #[test]
    fn a_quartic_torus_has_the_torus_hits() {
        let q = geometry(&torus_quartic());
        let t = torus();
        let mut draw = Draw::new(32);
        let mut n = 0;
        for _ in 0..2000 {
            let o = draw.direction() * 4.0;
            let d = draw.in_box(&Bounds3::new(Vec3::splat(-1.9), Vec3::splat(1.9))) - o;
            let (a, b) = (
                hits_along(&q, &Ray::new(o, d), 0.0),
                hits_along(&t, &Ray::new(o, d), 0.0),
            );
            // Grazing rays may differ by a double root; count only clear cases.
            if a.len() != b.len() {
                let graze = b.iter().chain(&a).any(|h| {
                    let p = o + d * h.t;
                    t.normal(p, h).normalize().dot(d.normalize()).abs() < 1e-3
                });
                assert!(
                    graze,
                    "{} vs {} hits from {o:?} along {d:?}",
                    a.len(),
                    b.len()
                );
                continue;
            }
            for (x, y) in a.iter().zip(&b) {
                assert!((x.t - y.t).abs() < 1e-7, "{} vs {}", x.t, y.t);
                let p = o + d * x.t;
                let (m, k) = (q.normal(p, x).normalize(), t.normal(p, y).normalize());
                assert!((m - k).length() < 1e-6, "normal {m:?} vs {k:?}");
            }
            n += a.len();
        }
        assert!(n > 1000, "{n} hits");
    }

    #[test]
    fn hits_lie_on_the_surface_and_inside_is_the_parity_of_crossings() {
        for (name, d) in [
            ("ellipsoid", ellipsoid()),
            ("torus", torus_quartic()),
            ("shells", shells()),
        ] {
            let g = geometry(&d);
            let region = Bounds3::new(Vec3::splat(-3.0), Vec3::new(4.0, 3.0, 3.0));
            let mut draw = Draw::new(33);
            let (mut tested, mut inside, mut hits) = (0, 0, 0);
            for _ in 0..3000 {
                let p = draw.in_box(&region);
                let dir = draw.direction();
                let along = hits_along(&g, &Ray::new(p, dir), 0.0);
                for h in &along {
                    let q = p + dir * h.t;
                    assert!(distance(&d, q) < 1e-7, "{name}: hit {q:?} off the surface");
                    assert!(g.bounds().contains(q), "{name}: hit outside the bounds");
                }
                hits += along.len();
                if distance(&d, p) < 1e-6 {
                    continue;
                }
                assert_eq!(
                    g.inside(p),
                    along.len() % 2 == 1,
                    "{name}: at {p:?} towards {dir:?}, {} crossings",
                    along.len()
                );
                assert_eq!(g.inside(p), d.eval(p) < 0.0, "{name}");
                tested += 1;
                inside += usize::from(g.inside(p));
            }
            assert!(
                tested > 2900 && inside > 30 && hits > 200,
                "{name}: {tested} {inside} {hits}"
            );
        }
    }

    #[test]
    fn the_normal_is_the_gradient_and_points_out() {
        let d = shells();
        let g = geometry(&d);
        let mut draw = Draw::new(34);
        for _ in 0..500 {
            let o = Vec3::new(1.0, 0.0, 0.0) + draw.direction() * 6.0;
            let dir = draw.in_box(&Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0))) - o;
            for h in hits_along(&g, &Ray::new(o, dir), 0.0) {
                let p = o + dir * h.t;
                let n = g.normal(p, &h).normalize();
                assert!(
                    !g.inside(p + n * 1e-5) && g.inside(p - n * 1e-5),
                    "at {p:?}"
                );
            }
        }
    }

    #[test]
    fn bounds_are_finite_only_for_ellipsoids() {
        let e = ellipsoid().bounds();
        let want = Bounds3::new(Vec3::new(-1.3, -0.8, -1.1), Vec3::new(1.7, 0.8, 0.9));
        assert!(
            (e.min - want.min).length() < 1e-6 && (e.max - want.max).length() < 1e-6,
            "{e:?}"
        );
        assert!(!torus_quartic().bounds().is_finite());
        // A hyperboloid and an ellipsoid's outside have no finite bounds.
        let h = data(
            2,
            &[
                ([2, 0, 0], 1.0),
                ([0, 2, 0], -1.0),
                ([0, 0, 2], 1.0),
                ([0, 0, 0], -1.0),
            ],
        );
        assert!(!h.bounds().is_finite());
        let mut outside = ellipsoid();
        outside.terms.iter_mut().for_each(|t| t.c = -t.c);
        assert!(!outside.bounds().is_finite());
    }
}

/// Superellipsoids: rounded boxes, cylinders, octahedra and stars.
mod superellipsoids {
    use super::*;

    const SHAPES: [(f64, f64); 5] = [(0.25, 0.25), (1.0, 0.2), (2.5, 2.5), (0.5, 1.0), (1.0, 1.0)];

    /// The classic implicit form, computed here apart from the shape's code.
    fn classic(e: f64, n: f64, p: Vec3) -> f64 {
        (p.x.abs().powf(2.0 / e) + p.y.abs().powf(2.0 / e)).powf(e / n) + p.z.abs().powf(2.0 / n)
            - 1.0
    }

    #[test]
    fn the_unit_sphere_case_has_the_spheres_hits() {
        let g = Geometry::Superellipsoid { e: 1.0, n: 1.0 };
        let s = Geometry::Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
        };
        let mut draw = Draw::new(41);
        for _ in 0..500 {
            let o = draw.direction() * 3.0;
            let d = draw.in_box(&Bounds3::new(Vec3::splat(-0.9), Vec3::splat(0.9))) - o;
            assert_same_hits(&g, &s, &Ray::new(o, d), |_| 1e-9, Some(1e-6));
        }
    }

    #[test]
    fn hits_normals_and_inside_agree_with_the_implicit_form() {
        for (e, n) in SHAPES {
            let g = Geometry::Superellipsoid { e, n };
            let mut draw = Draw::new(42);
            let region = Bounds3::new(Vec3::splat(-1.3), Vec3::splat(1.3));
            let (mut tested, mut inside, mut hits) = (0, 0, 0);
            for _ in 0..3000 {
                let p = draw.in_box(&region);
                let dir = draw.direction();
                let along = hits_along(&g, &Ray::new(p, dir), 0.0);
                for h in &along {
                    let q = p + dir * h.t;
                    // On the surface: the function changes sign across it.
                    let m = g.normal(q, h).normalize();
                    assert!(
                        classic(e, n, q - m * 1e-6) < 0.0 && classic(e, n, q + m * 1e-6) > 0.0,
                        "<{e}, {n}>: hit {q:?} with normal {m:?} is not on the surface, or the normal points in"
                    );
                    assert!(g.bounds().contains(q * (1.0 - 1e-12)));
                }
                hits += along.len();
                if classic(e, n, p).abs() < 1e-6 {
                    continue;
                }
                assert_eq!(g.inside(p), classic(e, n, p) < 0.0, "<{e}, {n}> at {p:?}");
                // A ray can graze an edge and miss a crossing pair; parity holds elsewhere.
                if g.inside(p) != (along.len() % 2 == 1) {
                    continue;
                }
                tested += 1;
                inside += usize::from(g.inside(p));
            }
            assert!(
                tested > 2950 && inside > 100 && hits > 500,
                "<{e}, {n}>: {tested} {inside} {hits}"
            );
        }
    }

    #[test]
    fn tessellations_and_uv_lie_on_the_surface() {
        for (e, n) in SHAPES {
            let g = Geometry::Superellipsoid { e, n };
            let tris = g.tessellate(0.1);
            assert!(tris.len() > 500, "<{e}, {n}>: {} triangles", tris.len());
            for t in &tris {
                for p in t {
                    assert!(classic(e, n, *p).abs() < 1e-9, "<{e}, {n}>: vertex {p:?}");
                }
            }
            // Closed and outward: the signed volume is positive and near the shape's.
            let v = signed_volume(&tris);
            assert!(v > 0.0 && v <= 8.0, "<{e}, {n}>: volume {v}");
            let mut draw = Draw::new(43);
            for _ in 0..200 {
                let o = draw.direction() * 3.0;
                let d = -o + draw.direction() * 0.3;
                for h in hits_along(&g, &Ray::new(o, d), 0.0) {
                    let (u, v) = g.uv(o + d * h.t, &h);
                    assert!(
                        (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v),
                        "uv {u} {v}"
                    );
                }
            }
        }
    }
}

/// Sweeps (`text`, linear `prism`): a square with a square hole, and a disc
/// of quadratic and cubic Bézier arcs, swept along z and along y.
mod sweeps {
    use super::*;
    use luz_scene::{Curve2, Region2, SweepData};

    fn square(c: (f64, f64), h: f64, ccw: bool) -> Vec<Curve2> {
        let mut p = [
            (c.0 - h, c.1 - h),
            (c.0 + h, c.1 - h),
            (c.0 + h, c.1 + h),
            (c.0 - h, c.1 + h),
        ];
        if !ccw {
            p.reverse();
        }
        (0..4).map(|i| Curve2::line(p[i], p[(i + 1) % 4])).collect()
    }

    /// A circle about `c` from four cubic arcs (clockwise when `cw`).
    fn circle(c: (f64, f64), r: f64, cw: bool) -> Vec<Curve2> {
        let k = 0.552_284_749_8 * r;
        let turn = if cw { -1.0 } else { 1.0 };
        let at = |i: usize| {
            let a = turn * std::f64::consts::FRAC_PI_2 * i as f64;
            let (s, co) = a.sin_cos();
            ((r * co, r * s), (-s * k * turn, co * k * turn))
        };
        (0..4)
            .map(|i| {
                let ((ax, ay), (tax, tay)) = at(i);
                let ((bx, by), (tbx, tby)) = at(i + 1);
                Curve2::cubic(
                    (c.0 + ax, c.1 + ay),
                    (c.0 + ax + tax, c.1 + ay + tay),
                    (c.0 + bx - tbx, c.1 + by - tby),
                    (c.0 + bx, c.1 + by),
                )
            })
            .collect()
    }

    fn cases() -> Vec<(&'static str, Geometry)> {
        let frame = Region2 {
            contours: vec![square((0.0, 0.0), 1.0, true), square((0.2, 0.1), 0.4, true)],
        };
        let rings = Region2 {
            contours: vec![
                circle((3.0, 0.0), 1.0, true),
                circle((3.0, 0.0), 0.5, false),
            ],
        };
        let g = |axis, regions: Vec<Region2>| {
            Geometry::Sweep(Box::new(
                SweepGeometry::new(&SweepData {
                    regions,
                    axis,
                    heights: (-0.3, 0.4),
                    conic: false,
                    open: false,
                })
                .unwrap(),
            ))
        };
        vec![
            ("frame along z", g(2, vec![frame.clone()])),
            ("rings along z", g(2, vec![rings.clone()])),
            ("both along y", g(1, vec![frame, rings])),
        ]
    }

    /// Inside by a test of its own: even-odd over polylines of the curves.
    fn inside_ref(name: &str, p: Vec3) -> bool {
        let (x, y, w) = if name.ends_with('y') {
            (p.x, p.z, p.y)
        } else {
            (p.x, p.y, p.z)
        };
        if !(-0.3..=0.4).contains(&w) {
            return false;
        }
        let in_sq = |c: (f64, f64), h: f64| (x - c.0).abs() < h && (y - c.1).abs() < h;
        let r = ((x - 3.0).powi(2) + y * y).sqrt();
        let frame = in_sq((0.0, 0.0), 1.0) != in_sq((0.2, 0.1), 0.4);
        let rings = r < 1.0 && r > 0.5;
        match name {
            "frame along z" => frame,
            "rings along z" => rings,
            _ => frame || rings,
        }
    }

    #[test]
    fn inside_hits_and_normals_agree_with_the_outline() {
        for (name, g) in cases() {
            let b = g.bounds();
            assert!(b.is_finite());
            let mut draw = Draw::new(51);
            let region = Bounds3::new(b.min - Vec3::splat(0.3), b.max + Vec3::splat(0.3));
            let (mut tested, mut inside, mut hits) = (0, 0, 0);
            for _ in 0..4000 {
                let p = draw.in_box(&region);
                let d = draw.direction();
                let along = hits_along(&g, &Ray::new(p, d), 0.0);
                for h in &along {
                    let q = p + d * h.t;
                    let n = g.normal(q, h).normalize();
                    let (a, c) = (q - n * 1e-5, q + n * 1e-5);
                    // Off edges and corners, the point just behind is inside, just ahead outside.
                    let (x, y) = if name.ends_with('y') {
                        (q.x, q.z)
                    } else {
                        (q.x, q.y)
                    };
                    let near_edge = [(-1.0f64, 1.0f64), (-0.2, 0.6)].iter().any(|&(lo, hi)| {
                        ((x - lo).abs() < 1e-3 || (x - hi).abs() < 1e-3)
                            && ((y - lo).abs() < 1e-3 || (y - hi).abs() < 1e-3)
                    });
                    let (w, lo, hi) = if name.ends_with('y') {
                        (q.y, -0.3, 0.4)
                    } else {
                        (q.z, -0.3, 0.4)
                    };
                    let on_cap_edge = (w - lo).abs() < 1e-4 || (w - hi).abs() < 1e-4;
                    if !near_edge && !on_cap_edge {
                        assert!(
                            g.inside(a) && !g.inside(c),
                            "{name}: at {q:?} the normal {n:?} does not point out"
                        );
                    }
                    assert!(b.contains(q) || (q - q.max(b.min).min(b.max)).length() < 1e-9);
                }
                hits += along.len();
                // The reference circle is exact; the cubic arcs are within 3e-4 of it.
                let (x, y) = if name.ends_with('y') {
                    (p.x, p.z)
                } else {
                    (p.x, p.y)
                };
                let r = ((x - 3.0).powi(2) + y * y).sqrt();
                if (r - 1.0).abs() < 1e-3 || (r - 0.5).abs() < 1e-3 {
                    continue;
                }
                assert_eq!(g.inside(p), inside_ref(name, p), "{name}: inside at {p:?}");
                assert_eq!(g.inside(p), along.len() % 2 == 1, "{name}: parity at {p:?}");
                tested += 1;
                inside += usize::from(g.inside(p));
            }
            assert!(
                tested > 3900 && inside > 100 && hits > 2000,
                "{name}: {tested} {inside} {hits}"
            );
        }
    }

    #[test]
    fn caps_and_sides_are_where_they_should_be() {
        let (_, g) = cases().remove(0);
        // Down through the frame's solid part: caps at z = 0.4 and -0.3.
        let h = hits_along(
            &g,
            &Ray::new(Vec3::new(-0.8, 0.0, 2.0), Vec3::new(0.0, 0.0, -1.0)),
            0.0,
        );
        assert_eq!(h.len(), 2);
        assert!((h[0].t - 1.6).abs() < 1e-12 && (h[1].t - 2.3).abs() < 1e-12);
        // Through the hole: nothing.
        assert!(hits_along(
            &g,
            &Ray::new(Vec3::new(0.2, 0.1, 2.0), Vec3::new(0.0, 0.0, -1.0)),
            0.0
        )
        .is_empty());
        // Sideways along x at y = 0.1: the outer sides and the hole's.
        let h = hits_along(&g, &Ray::new(Vec3::new(-3.0, 0.1, 0.0), Vec3::X), 0.0);
        let ts: Vec<f64> = h.iter().map(|h| h.t).collect();
        let want = [2.0, 2.8, 3.6, 4.0];
        assert_eq!(ts.len(), 4, "{ts:?}");
        for (a, b) in ts.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{ts:?}");
        }
        let n: Vec<Vec3> = h
            .iter()
            .map(|x| g.normal(Vec3::ZERO, x).normalize())
            .collect();
        assert_eq!(n, vec![-Vec3::X, Vec3::X, -Vec3::X, Vec3::X]);
    }

    #[test]
    fn a_conic_sweep_is_a_pyramid() {
        // The unit square at height 1, swept from height 0.2 to 1 towards the apex.
        let g = Geometry::Sweep(Box::new(
            SweepGeometry::new(&SweepData {
                regions: vec![Region2 {
                    contours: vec![square((0.0, 0.0), 1.0, false)],
                }],
                axis: 1,
                heights: (0.2, 1.0),
                conic: true,
                open: false,
            })
            .unwrap(),
        ));
        let pyramid = |p: Vec3| (0.2..=1.0).contains(&p.y) && p.x.abs() < p.y && p.z.abs() < p.y;
        let mut draw = Draw::new(52);
        let region = Bounds3::new(Vec3::new(-1.3, -0.1, -1.3), Vec3::new(1.3, 1.3, 1.3));
        let (mut tested, mut hits) = (0, 0);
        for _ in 0..4000 {
            let p = draw.in_box(&region);
            let d = draw.direction();
            let along = hits_along(&g, &Ray::new(p, d), 0.0);
            for h in &along {
                let q = p + d * h.t;
                let n = g.normal(q, h).normalize();
                let edge = (q.x.abs() - q.z.abs()).abs() < 1e-3
                    || (q.y - 0.2).abs() < 1e-4
                    || (q.y - 1.0).abs() < 1e-4;
                if !edge {
                    assert!(
                        pyramid(q - n * 1e-6) && !pyramid(q + n * 1e-6),
                        "at {q:?}: normal {n:?}"
                    );
                }
            }
            hits += along.len();
            if (p.x.abs() - p.y).abs() < 1e-6 || (p.z.abs() - p.y).abs() < 1e-6 {
                continue;
            }
            assert_eq!(g.inside(p), pyramid(p), "inside at {p:?}");
            assert_eq!(g.inside(p), along.len() % 2 == 1, "parity at {p:?}");
            tested += 1;
        }
        assert!(tested > 3900 && hits > 1000, "{tested} {hits}");
        let b = g.bounds();
        assert!(
            b.contains(Vec3::new(0.99, 0.99, -0.99)) && b.contains(Vec3::new(-0.99, 0.21, 0.99))
        );
    }
}

/// Lathes: a thick tube from a closed square profile, and a Bézier vase.
mod lathes {
    use super::*;
    use luz_scene::Curve2;

    fn tube() -> Geometry {
        let p = [
            (0.5, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (0.5, 1.0),
            (0.5, -1.0),
        ];
        let pieces: Vec<Curve2> = p.windows(2).map(|w| Curve2::line(w[0], w[1])).collect();
        Geometry::Lathe(Box::new(LatheGeometry::new(&pieces).unwrap()))
    }

    #[test]
    fn a_square_profile_is_a_thick_tube() {
        let g = tube();
        let solid = |p: Vec3| {
            let r = (p.x * p.x + p.z * p.z).sqrt();
            r > 0.5 && r < 1.0 && p.y.abs() < 1.0
        };
        let mut draw = Draw::new(61);
        let region = Bounds3::new(Vec3::splat(-1.3), Vec3::splat(1.3));
        let (mut tested, mut hits) = (0, 0);
        for _ in 0..4000 {
            let p = draw.in_box(&region);
            let d = draw.direction();
            let along = hits_along(&g, &Ray::new(p, d), 0.0);
            for h in &along {
                let q = p + d * h.t;
                let r = (q.x * q.x + q.z * q.z).sqrt();
                let on = (r - 0.5).abs() < 1e-9
                    || (r - 1.0).abs() < 1e-9
                    || (q.y.abs() - 1.0).abs() < 1e-9;
                assert!(on, "hit {q:?} off the tube");
                let n = g.normal(q, h).normalize();
                let edge = ((r - 0.5).abs() < 1e-4 || (r - 1.0).abs() < 1e-4)
                    && (q.y.abs() - 1.0).abs() < 1e-4;
                if !edge {
                    assert!(
                        solid(q - n * 1e-6) && !solid(q + n * 1e-6),
                        "normal {n:?} at {q:?}"
                    );
                }
            }
            hits += along.len();
            let r = (p.x * p.x + p.z * p.z).sqrt();
            if (r - 0.5).abs() < 1e-7 || (r - 1.0).abs() < 1e-7 {
                continue;
            }
            assert_eq!(g.inside(p), solid(p), "inside at {p:?}");
            assert_eq!(g.inside(p), along.len() % 2 == 1, "parity at {p:?}");
            tested += 1;
        }
        assert!(tested > 3900 && hits > 3000, "{tested} {hits}");
        let b = g.bounds();
        assert_eq!(
            (b.min, b.max),
            (Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0))
        );
    }

    #[test]
    fn level_and_steep_rays_find_a_bezier_vase() {
        let pieces = [
            Curve2::cubic((0.0, -1.0), (1.2, -1.0), (0.2, 0.0), (0.6, 0.0)),
            Curve2::cubic((0.6, 0.0), (1.0, 0.3), (0.5, 1.0), (0.0, 1.0)),
        ];
        let g = Geometry::Lathe(Box::new(LatheGeometry::new(&pieces).unwrap()));
        // A level ray at the height where the lower piece has radius r: hits at ±r.
        let s: f64 = 0.37;
        let (r, y) = pieces[0].at(s);
        let h = hits_along(&g, &Ray::new(Vec3::new(-3.0, y, 0.0), Vec3::X), 0.0);
        let near: Vec<f64> = h
            .iter()
            .map(|h| h.t - 3.0)
            .filter(|x| (x.abs() - r).abs() < 1e-9)
            .collect();
        assert_eq!(
            near.len(),
            2,
            "{:?} for r {r}",
            h.iter().map(|h| h.t - 3.0).collect::<Vec<_>>()
        );
        // Steep rays: every hit lies on the turned curve, and parity holds.
        let mut draw = Draw::new(62);
        let mut n = 0;
        for _ in 0..2000 {
            let p = draw.in_box(&Bounds3::new(Vec3::splat(-1.5), Vec3::splat(1.5)));
            let d = draw.direction();
            let along = hits_along(&g, &Ray::new(p, d), 0.0);
            for h in &along {
                let q = p + d * h.t;
                let (pr, py) = pieces[h.index as usize].at(h.uv.0);
                let rho = (q.x * q.x + q.z * q.z).sqrt();
                assert!((rho - pr).abs() < 1e-7 && (q.y - py).abs() < 1e-7, "{q:?}");
            }
            n += along.len();
            assert_eq!(g.inside(p), along.len() % 2 == 1, "parity at {p:?}");
        }
        assert!(n > 300, "{n}");
    }
}

/// Bicubic patches: a flat patch is its plane; a curved one is the
/// triangles of its subdivision, with the patch's normals.
mod bicubic_patches {
    use super::*;
    use luz_scene::BicubicPatchData;

    fn patch(
        points: [[Vec3; 4]; 4],
        u_steps: u32,
        v_steps: u32,
        flatness: f64,
    ) -> BicubicPatchData {
        BicubicPatchData {
            points,
            patch_type: 1,
            u_steps,
            v_steps,
            flatness,
            uv_vectors: [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)],
        }
    }

    fn geometry(d: &BicubicPatchData) -> Geometry {
        Geometry::BicubicPatch(Box::new(BicubicGeometry::new(d, None).unwrap()))
    }

    /// POV-Ray's bezier.pov patch: a saddle-like sheet over [0, 3]².
    fn sheet() -> [[Vec3; 4]; 4] {
        let z = [
            [2.0, 0.0, 0.0, -2.0],
            [0.0; 4],
            [0.0; 4],
            [2.0, 0.0, 0.0, -2.0],
        ];
        std::array::from_fn(|i| std::array::from_fn(|j| Vec3::new(j as f64, i as f64, z[i][j])))
    }

    #[test]
    fn a_flat_patch_is_its_plane() {
        // Evenly spaced points of a tilted parallelogram: the patch is the
        // parallelogram itself, (u, v) its affine coordinates.
        let (o, a, b) = (
            Vec3::new(0.2, -0.3, 0.1),
            Vec3::new(1.5, 0.3, -0.6),
            Vec3::new(-0.2, 1.1, 0.7),
        );
        let points = std::array::from_fn(|i| {
            std::array::from_fn(|j| o + a * (i as f64 / 3.0) + b * (j as f64 / 3.0))
        });
        let n = a.cross(b).normalize();
        for steps in [0, 3] {
            let g = geometry(&patch(points, steps, steps, 0.0));
            assert!((g.area().unwrap() - a.cross(b).length()).abs() < 1e-12);
            let mut draw = Draw::new(81);
            let mut met = 0;
            for _ in 0..2000 {
                let from = o
                    + n * (2.0 + draw.f())
                    + a * (draw.f() * 1.4 - 0.2)
                    + b * (draw.f() * 1.4 - 0.2);
                let to = o + a * (draw.f() * 1.4 - 0.2) + b * (draw.f() * 1.4 - 0.2);
                let ray = Ray::new(from, to - from);
                let hits = hits_along(&g, &ray, 0.0);
                // Where the ray meets the plane, in the parallelogram's coordinates.
                let t = (o - from).dot(n) / ray.direction.dot(n);
                let q = ray.at(t) - o;
                let (d11, d12, d22) = (a.dot(a), a.dot(b), b.dot(b));
                let det = d11 * d22 - d12 * d12;
                let u = (q.dot(a) * d22 - q.dot(b) * d12) / det;
                let v = (q.dot(b) * d11 - q.dot(a) * d12) / det;
                let within = |x: f64| x > 1e-9 && x < 1.0 - 1e-9;
                let edge = |x: f64| x.abs() < 1e-9 || (x - 1.0).abs() < 1e-9;
                if edge(u) || edge(v) {
                    continue;
                }
                if !(within(u) && within(v)) {
                    assert!(hits.is_empty(), "a hit outside at {u} {v}");
                    continue;
                }
                assert!(!hits.is_empty(), "no hit at {u} {v}");
                met += 1;
                for h in &hits {
                    assert!((h.t - t).abs() < 1e-9 * (1.0 + t), "{} vs {t}", h.t);
                    let p = ray.at(h.t);
                    assert!(g.bounds().contains(p) || (g.bounds().centroid() - p).length() < 1e-9);
                    let m = g.normal(p, h);
                    assert!((m.length() - 1.0).abs() < 1e-12, "{m:?}");
                    assert!(m.cross(n).length() < 1e-9, "{m:?} vs {n:?}");
                    let (tu, tv) = g.uv(p, h);
                    // The uv square maps v along u_vectors' first edge: (v, u).
                    assert!(
                        (tu - v).abs() < 1e-9 && (tv - u).abs() < 1e-9,
                        "{tu} {tv} vs {v} {u}"
                    );
                    assert!(!g.inside(p) && !g.inside(p + n * 0.1) && !g.inside(p - n * 0.1));
                }
            }
            assert!(met > 500, "{met}");
        }
    }

    #[test]
    fn a_curved_patch_is_its_subdivision() {
        for (steps, flatness) in [((0, 0), 0.0), ((2, 3), 0.0), ((5, 5), 0.0), ((8, 8), 0.1)] {
            let d = patch(sheet(), steps.0, steps.1, flatness);
            let g = geometry(&d);
            let pieces = g.tessellate(f64::INFINITY);
            if flatness == 0.0 {
                assert_eq!(pieces.len(), 2 << (steps.0 + steps.1), "{steps:?}");
            } else {
                assert!(
                    pieces.len() < 2 << 16,
                    "flatness stops early: {}",
                    pieces.len()
                );
            }
            let area: f64 = pieces.iter().map(triangle_area).sum();
            assert!((g.area().unwrap() - area).abs() < 1e-9);
            // Type 0 is the same surface.
            let mut d0 = d.clone();
            d0.patch_type = 0;
            let g0 = geometry(&d0);
            let b = g.bounds();
            let mut draw = Draw::new(82);
            let mut n = 0;
            for _ in 0..1500 {
                let p = draw.in_box(&Bounds3::new(
                    b.min - Vec3::splat(1.0),
                    b.max + Vec3::splat(1.0),
                ));
                let ray = Ray::new(p, draw.in_box(&b) - p);
                let hits = hits_along(&g, &ray, 0.0);
                assert_eq!(hits.len(), hits_along(&g0, &ray, 0.0).len());
                for h in &hits {
                    let q = ray.at(h.t);
                    assert!(b.contains(q), "{q:?} outside {b:?}");
                    let off = pieces
                        .iter()
                        .map(|t| triangle_distance(q, t))
                        .fold(f64::INFINITY, f64::min);
                    assert!(off < 1e-9, "{q:?} is {off} off the pieces");
                    let m = g.normal(q, h);
                    assert!((m.length() - 1.0).abs() < 1e-12, "{m:?}");
                    // The patch's normal leans the way its piece faces.
                    let t = &pieces[h.index as usize];
                    let facing = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
                    assert!(m.dot(facing) > 0.0, "{m:?} vs {facing:?} ({steps:?})");
                    let (u, v) = g.uv(q, h);
                    assert!((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v));
                    assert!(!g.inside(q));
                }
                n += hits.len();
            }
            assert!(n > 300, "{n}");
        }
    }

    #[test]
    fn tessellation_keeps_to_the_size_asked() {
        let g = geometry(&patch(sheet(), 3, 3, 0.0));
        let tris = g.tessellate(0.1);
        let longest = tris
            .iter()
            .flat_map(|t| {
                [
                    (t[1] - t[0]).length(),
                    (t[2] - t[1]).length(),
                    (t[0] - t[2]).length(),
                ]
            })
            .fold(0.0, f64::max);
        assert!(longest <= 0.1 + 1e-12, "{longest}");
        let area: f64 = tris.iter().map(triangle_area).sum();
        assert!((area - g.area().unwrap()).abs() < 1e-9 * area, "{area}");
    }
}

/// Sphere sweeps: two equal spheres make a capsule; the splines' sweeps
/// keep their hits on the spheres' envelope, and parity holds.
mod sphere_sweeps {
    use super::*;
    use luz_scene::{SphereSweepData, SweepSpline};

    fn sweep(spline: SweepSpline, spheres: Vec<(Vec3, f64)>) -> Geometry {
        Geometry::SphereSweep(Box::new(
            SphereSweepGeometry::new(&SphereSweepData {
                spline,
                spheres,
                tolerance: 1e-6,
            })
            .unwrap(),
        ))
    }

    /// The distance from `p` to the segment `a`–`b`, and the nearest point.
    fn to_segment(p: Vec3, a: Vec3, b: Vec3) -> (f64, Vec3) {
        let d = b - a;
        let s = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        let q = a + d * s;
        ((p - q).length(), q)
    }

    #[test]
    fn two_equal_spheres_make_a_capsule() {
        let (a, b, r) = (Vec3::new(-1.0, -0.2, 0.3), Vec3::new(1.2, 0.5, -0.4), 0.6);
        let g = sweep(SweepSpline::Linear, vec![(a, r), (b, r)]);
        let bounds = g.bounds();
        assert!((bounds.min - (a.min(b) - Vec3::splat(r))).length() < 1e-12);
        assert!((bounds.max - (a.max(b) + Vec3::splat(r))).length() < 1e-12);
        let mut draw = Draw::new(91);
        let region = Bounds3::new(bounds.min - Vec3::splat(0.5), bounds.max + Vec3::splat(0.5));
        let (mut tested, mut hits) = (0, 0);
        for _ in 0..4000 {
            let p = draw.in_box(&region);
            let d = draw.direction();
            let along = hits_along(&g, &Ray::new(p, d), 0.0);
            for h in &along {
                let q = p + d * h.t;
                let (dist, near) = to_segment(q, a, b);
                assert!((dist - r).abs() < 1e-7, "{q:?} is {dist} from the axis");
                assert!(bounds.contains(q));
                let n = g.normal(q, h).normalize();
                // (At the seams the sphere's normal and the tube's differ a little.)
                assert!(
                    (n - (q - near) / dist).length() < 1e-3,
                    "normal {n:?} at {q:?}: {h:?}"
                );
            }
            hits += along.len();
            let (dist, _) = to_segment(p, a, b);
            if (dist - r).abs() < 1e-6 {
                continue;
            }
            assert_eq!(g.inside(p), dist < r, "inside at {p:?}");
            assert_eq!(
                g.inside(p),
                along.len() % 2 == 1,
                "parity at {p:?}: {along:?}"
            );
            // A capsule is convex: at most two crossings.
            assert!(along.len() <= 2);
            tested += 1;
        }
        assert!(tested > 3900 && hits > 1000, "{tested} {hits}");
        // A point deep inside a short, thick capsule (POV-Ray's own test says
        // outside there: every sphere of the segment holds it).
        let g = sweep(SweepSpline::Linear, vec![(Vec3::ZERO, 1.0), (Vec3::X, 1.0)]);
        assert!(g.inside(Vec3::new(0.5, 0.0, 0.0)));
        assert!(!g.inside(Vec3::new(0.5, 1.1, 0.0)));
    }

    #[test]
    fn a_root_the_sturm_sequence_misses_is_found() {
        // allobjects.pov's cubic sweep: this ray's entry, at POV-Ray's
        // trace() distance, is a root of a degree-10 polynomial that the
        // Sturm sequence loses to rounding (the grid of sign changes finds it).
        let g = sweep(
            SweepSpline::CatmullRom,
            vec![
                (Vec3::new(-5.0, -5.0, 0.0), 0.1),
                (Vec3::new(-5.0, -5.0, 0.0), 0.1),
                (Vec3::new(-5.0, 5.0, 0.0), 1.0),
                (Vec3::new(5.0, -5.0, 0.0), 1.0),
                (Vec3::new(5.0, 5.0, 0.0), 0.1),
                (Vec3::new(5.0, 5.0, 0.0), 0.1),
            ],
        );
        let o = Vec3::new(-2.4031572304687234, 14.916943708962005, -20.0);
        let d = Vec3::new(0.303433735434283, -0.6011703500117709, 0.7392713835034618);
        let h = hits_along(&g, &Ray::new(o, d), 0.0);
        assert!((h[0].t * d.length() - 26.285506).abs() < 1e-5, "{h:?}");
        assert_eq!(h.len() % 2, 0);
    }

    /// The least of `|p - C(u)| - r(u)` over a fine sampling of every segment:
    /// a signed distance, near enough to skip points close to the surface.
    fn sampled_distance(
        g: &Geometry,
        spline: SweepSpline,
        spheres: &[(Vec3, f64)],
        p: Vec3,
    ) -> f64 {
        let _ = g;
        let mut best = f64::INFINITY;
        let (basis, span): (fn(f64) -> [f64; 4], usize) = match spline {
            SweepSpline::Linear => (|u| [1.0 - u, u, 0.0, 0.0], 2),
            SweepSpline::CatmullRom => (
                |u| {
                    let (u2, u3) = (u * u, u * u * u);
                    [
                        0.5 * (-u3 + 2.0 * u2 - u),
                        0.5 * (3.0 * u3 - 5.0 * u2 + 2.0),
                        0.5 * (-3.0 * u3 + 4.0 * u2 + u),
                        0.5 * (u3 - u2),
                    ]
                },
                4,
            ),
            SweepSpline::BSpline => (
                |u| {
                    let r = 1.0 - u;
                    [
                        r * r * r / 6.0,
                        (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
                        (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
                        u * u * u / 6.0,
                    ]
                },
                4,
            ),
        };
        for w in spheres.windows(span) {
            for k in 0..=2000 {
                let b = basis(k as f64 / 2000.0);
                let (mut c, mut r) = (Vec3::ZERO, 0.0);
                for (i, s) in w.iter().enumerate() {
                    c += s.0 * b[i];
                    r += s.1 * b[i];
                }
                best = best.min((p - c).length() - r);
            }
        }
        best
    }

    #[test]
    fn every_spline_keeps_to_its_envelope() {
        let spheres = vec![
            (Vec3::new(-2.0, -0.5, 0.0), 0.3),
            (Vec3::new(-1.0, 0.6, 0.2), 0.4),
            (Vec3::new(0.0, -0.2, -0.3), 0.3),
            (Vec3::new(1.0, 0.7, 0.1), 0.45),
            (Vec3::new(2.0, 0.0, 0.4), 0.3),
        ];
        for spline in [
            SweepSpline::Linear,
            SweepSpline::CatmullRom,
            SweepSpline::BSpline,
        ] {
            let g = sweep(spline, spheres.clone());
            let b = g.bounds();
            let region = Bounds3::new(b.min - Vec3::splat(0.3), b.max + Vec3::splat(0.3));
            let mut draw = Draw::new(92);
            let (mut tested, mut hits) = (0, 0);
            for _ in 0..1500 {
                let p = draw.in_box(&region);
                let d = draw.direction();
                let along = hits_along(&g, &Ray::new(p, d), 0.0);
                for h in &along {
                    let q = p + d * h.t;
                    assert!(b.contains(q), "{spline:?}: {q:?} outside {b:?}");
                    let off = sampled_distance(&g, spline, &spheres, q);
                    assert!(off.abs() < 1e-3, "{spline:?}: {q:?} is {off} off");
                    let n = g.normal(q, h);
                    assert!(n.is_finite() && n.length() > 0.0);
                    let n = n.normalize();
                    // Outward: just outside along it, just inside against it
                    // (near the ends, POV-Ray's count keeps a hit on the last
                    // sphere a little inside where the envelope meets it).
                    assert!(
                        !g.inside(q + n * 2e-3) && g.inside(q - n * 2e-3),
                        "{spline:?}: normal {n:?} at {q:?} ({h:?})"
                    );
                }
                hits += along.len();
                if sampled_distance(&g, spline, &spheres, p).abs() < 1e-3 {
                    continue;
                }
                assert_eq!(
                    g.inside(p),
                    along.len() % 2 == 1,
                    "{spline:?}: parity at {p:?}"
                );
                tested += 1;
            }
            assert!(tested > 1400 && hits > 300, "{spline:?}: {tested} {hits}");
            // The tessellation: triangles facing out, vertices on the surface.
            let tris = g.tessellate(0.1);
            assert!(!tris.is_empty());
            for t in tris.iter().step_by(7) {
                for v in t {
                    assert!(
                        sampled_distance(&g, spline, &spheres, *v) < 1e-3,
                        "{spline:?}: {v:?}"
                    );
                }
            }
            let area = g.area().unwrap();
            assert!(area > 0.0 && area.is_finite());
        }
    }
}

/// Blobs: one sphere component is a sphere; several, with cylinders,
/// negative strength and transforms, keep the field at the threshold.
mod blobs {
    use super::*;
    use luz_math::Transform;
    use luz_scene::{BlobData, BlobElement};

    fn blob(threshold: f64, elements: Vec<BlobElement>) -> (BlobData, Geometry) {
        let d = BlobData {
            threshold,
            elements,
            textures: Vec::new(),
        };
        let g = Geometry::Blob(Box::new(BlobGeometry::new(&d).unwrap()));
        (d, g)
    }

    fn sphere(c: Vec3, radius: f64, strength: f64) -> BlobElement {
        BlobElement {
            cylinder: None,
            radius,
            strength,
            transform: Transform::translate(c),
            texture: None,
        }
    }

    #[test]
    fn one_component_is_a_sphere() {
        // S (1 - d²/r²)² = T at d = r sqrt(1 - sqrt(T / S)).
        let (_, g) = blob(0.5, vec![sphere(Vec3::new(0.2, 0.1, 0.0), 1.5, 2.0)]);
        let radius = 1.5 * (1.0 - (0.25f64).sqrt()).sqrt();
        let s = Geometry::Sphere {
            center: Vec3::new(0.2, 0.1, 0.0),
            radius,
        };
        let mut draw = Draw::new(71);
        for _ in 0..500 {
            let o = draw.direction() * 4.0;
            let d = draw.in_box(&Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0))) - o;
            assert_same_hits(&g, &s, &Ray::new(o, d), |_| 1e-9, Some(1e-9));
        }
    }

    #[test]
    fn a_small_blob_far_away_is_still_met() {
        // Radius 0.1 seen from 1000 and 10000 units: the quartic is built about
        // each window's middle, so its coefficients stay well scaled.
        let (_, g) = blob(0.5, vec![sphere(Vec3::ZERO, 0.1, 1.0)]);
        let radius = 0.1 * (1.0 - 0.5f64.sqrt()).sqrt();
        for far in [1e3, 1e4] {
            let h = hits_along(&g, &Ray::new(Vec3::new(0.0, 0.0, -far), Vec3::Z), 0.0);
            assert_eq!(h.len(), 2, "from {far}");
            assert!((h[0].t - (far - radius)).abs() < 1e-6 * far, "{}", h[0].t);
            assert!((h[1].t - (far + radius)).abs() < 1e-6 * far, "{}", h[1].t);
        }
    }

    #[test]
    fn hits_keep_the_field_at_the_threshold_and_parity_holds() {
        let cyl = |a: Vec3, b: Vec3, r: f64, s: f64| {
            let w = (b - a).normalize();
            let u = (Vec3::X - w * w.x).normalize();
            let v = w.cross(u);
            let m = luz_math::Matrix4 {
                m: [
                    [u.x, v.x, w.x, a.x],
                    [u.y, v.y, w.y, a.y],
                    [u.z, v.z, w.z, a.z],
                    [0.0, 0.0, 0.0, 1.0],
                ],
            };
            BlobElement {
                cylinder: Some((b - a).length()),
                radius: r,
                strength: s,
                transform: Transform::from_matrix(m).unwrap(),
                texture: None,
            }
        };
        let mut squashed = sphere(Vec3::ZERO, 0.7, 1.0);
        squashed.transform = Transform::scale(Vec3::new(1.0, 2.0, 1.0)).unwrap();
        let (d, g) = blob(
            0.5,
            vec![
                cyl(
                    Vec3::new(-0.8, -0.8, 0.0),
                    Vec3::new(0.8, 0.8, 0.1),
                    0.5,
                    1.0,
                ),
                cyl(
                    Vec3::new(0.8, -0.8, 0.0),
                    Vec3::new(-0.8, 0.8, 0.0),
                    0.5,
                    1.0,
                ),
                squashed,
                sphere(Vec3::new(0.0, 0.9, -0.3), 0.5, -1.0),
            ],
        );
        // The components' own fields (what blob textures are weighted by)
        // sum to the threshold on the surface.
        let field = |p: Vec3| d.elements.iter().map(|e| e.field(p)).sum::<f64>();
        let b = g.bounds();
        assert!(b.is_finite());
        let mut draw = Draw::new(72);
        let (mut tested, mut inside, mut hits) = (0, 0, 0);
        for _ in 0..3000 {
            let p = draw.in_box(&b);
            let dir = draw.direction();
            let along = hits_along(&g, &Ray::new(p, dir), 0.0);
            for h in &along {
                let q = p + dir * h.t;
                assert!((field(q) - 0.5).abs() < 1e-7, "field {} at {q:?}", field(q));
                let n = g.normal(q, h).normalize();
                assert!(
                    field(q - n * 1e-5) > 0.5 && field(q + n * 1e-5) < 0.5,
                    "normal at {q:?}"
                );
                assert!(b.contains(q));
            }
            hits += along.len();
            if (field(p) - 0.5).abs() < 1e-6 {
                continue;
            }
            assert_eq!(g.inside(p), field(p) > 0.5);
            assert_eq!(g.inside(p), along.len() % 2 == 1, "parity at {p:?}");
            tested += 1;
            inside += usize::from(g.inside(p));
        }
        assert!(
            tested > 2900 && inside > 100 && hits > 1000,
            "{tested} {inside} {hits}"
        );
    }
}

mod isosurfaces {
    use super::*;
    use crate::shapes::IsosurfaceGeometry;
    use luz_scene::func::{compile, Binary, Def, Expr, Unary};
    use luz_scene::{Container, IsosurfaceData};
    use std::sync::Arc;

    fn p(i: usize) -> Box<Expr> {
        Box::new(Expr::Param(i))
    }
    fn add(a: Expr, b: Expr) -> Expr {
        Expr::Binary(Binary::Add, Box::new(a), Box::new(b))
    }
    fn sq(i: usize) -> Expr {
        Expr::Binary(Binary::Mul, p(i), p(i))
    }
    /// `sqrt(x² + y² + z²) - r`: a sphere of radius r, gradient 1.
    fn sphere_function(r: f64) -> Expr {
        Expr::Binary(
            Binary::Sub,
            Box::new(Expr::Unary(
                Unary::Sqrt,
                Box::new(add(add(sq(0), sq(1)), sq(2))),
            )),
            Box::new(Expr::Const(r)),
        )
    }
    fn iso(
        body: Expr,
        container: Container,
        open: bool,
        max_trace: u32,
    ) -> (IsosurfaceData, Geometry) {
        let d = IsosurfaceData {
            function: Arc::new(compile(&Def { params: 3, body }).unwrap()),
            container,
            threshold: 0.0,
            accuracy: 1e-6,
            max_gradient: 1.1,
            max_trace,
            evaluate: None,
            open,
        };
        let g = Geometry::Isosurface(Box::new(IsosurfaceGeometry::new(&d).unwrap()));
        (d, g)
    }
    const BOX: Container = Container::Box {
        min: Vec3 {
            x: -1.0,
            y: -1.0,
            z: -1.0,
        },
        max: Vec3 {
            x: 1.0,
            y: 1.0,
            z: 1.0,
        },
    };

    #[test]
    fn a_sphere_function_has_the_spheres_hits() {
        // All intersections: the way in and the way out, to the accuracy.
        let (_, g) = iso(sphere_function(0.7), BOX, false, 10);
        let s = Geometry::Sphere {
            center: Vec3::ZERO,
            radius: 0.7,
        };
        let mut draw = Draw::new(5);
        for _ in 0..300 {
            let o = draw.direction() * 4.0;
            let d = draw.in_box(&Bounds3::new(Vec3::splat(-0.6), Vec3::splat(0.6))) - o;
            assert_same_hits(&g, &s, &Ray::new(o, d), |_| 1e-5, Some(1e-4));
        }
        // One trace keeps only the first.
        let (_, one) = iso(sphere_function(0.7), BOX, false, 1);
        let h = hits_along(&one, &Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::Z), 0.0);
        assert_eq!(h.len(), 1);
        assert!((h[0].t - 2.3).abs() < 1e-5, "{}", h[0].t);
    }

    #[test]
    fn the_container_closes_the_object_unless_open() {
        // A sphere of radius 1.5 in the unit box: closed, the box's faces are
        // the surface (with their normals); open, nothing is left to hit.
        let (d, closed) = iso(sphere_function(1.5), BOX, false, 1);
        let ray = Ray::new(Vec3::new(0.2, 0.1, -3.0), Vec3::Z);
        // From outside, POV-Ray reports the face the ray enters by (and, the
        // function being below its threshold all the way, nothing after it).
        let h = hits_along(&closed, &ray, 0.0);
        assert_eq!(h.len(), 1, "{h:?}");
        assert!((h[0].t - 2.0).abs() < 1e-12);
        assert_eq!(closed.normal(ray.at(h[0].t), &h[0]), -Vec3::Z);
        assert!(closed.inside(Vec3::new(0.8, 0.8, 0.8)));
        assert!(!closed.inside(Vec3::new(0.9, 0.9, 0.9)));
        assert!(!closed.inside(Vec3::new(1.1, 0.0, 0.0)));
        assert_eq!(closed.bounds(), d.container.bounds());
        let (_, open) = iso(sphere_function(1.5), BOX, true, 1);
        assert!(hits_along(&open, &ray, 0.0).is_empty());
        // From inside the object, a closed isosurface is left through the box.
        let from_inside = Ray::new(Vec3::ZERO, Vec3::X);
        let h = hits_along(&closed, &from_inside, 1e-9);
        assert_eq!(h.len(), 1);
        assert!((h[0].t - 1.0).abs() < 1e-12);
        assert_eq!(closed.normal(from_inside.at(h[0].t), &h[0]), Vec3::X);
    }

    #[test]
    fn a_sphere_container_and_a_ray_from_the_surface() {
        // sqrt(...) - 0.5 in a sphere container of radius 0.9: a secondary ray
        // leaving the surface inwards finds the far side, not its own start.
        let (_, g) = iso(
            sphere_function(0.5),
            Container::Sphere {
                center: Vec3::ZERO,
                radius: 0.9,
            },
            false,
            1,
        );
        let start = Vec3::new(-0.5, 0.0, 0.0);
        let h = hits_along(&g, &Ray::new(start, Vec3::X), 1e-9);
        assert_eq!(h.len(), 1, "{h:?}");
        assert!((h[0].t - 1.0).abs() < 1e-5, "{}", h[0].t);
        let n = g.normal(start + Vec3::X * h[0].t, &h[0]).normalize();
        assert!((n - Vec3::X).length() < 1e-4, "{n:?}");
        // A ray missing the container misses.
        assert!(hits_along(&g, &Ray::new(Vec3::new(0.0, 2.0, -3.0), Vec3::Z), 0.0).is_empty());
    }
}

mod height_fields {
    use super::*;
    use crate::shapes::HeightFieldGeometry;
    use luz_scene::HeightFieldData;

    fn field(
        columns: usize,
        rows: usize,
        f: impl Fn(usize, usize) -> u16,
        smooth: bool,
    ) -> Geometry {
        let heights = (0..rows)
            .flat_map(|z| (0..columns).map(move |x| (x, z)))
            .map(|(x, z)| f(x, z))
            .collect();
        let d = HeightFieldData {
            columns,
            rows,
            heights,
            water_level: 0.0,
            smooth,
            prepared: Default::default(),
        };
        Geometry::HeightField(std::sync::Arc::new(HeightFieldGeometry::new(&d).unwrap()))
    }

    #[test]
    fn a_sloping_grid_is_its_plane() {
        // Heights 1000 + 2000 x on 11 × 6 points: the plane y = (1000 + 20000 u) / 65536
        // over the unit square (u = x / 10), flat or smooth alike.
        for smooth in [false, true] {
            let g = field(11, 6, |x, _| (1000 + 2000 * x) as u16, smooth);
            let plane_y = |u: f64| (1000.0 + 20000.0 * u) / 65536.0;
            let n = Vec3::new(-20000.0 / 65536.0, 1.0, 0.0).normalize();
            let mut draw = Draw::new(9);
            for _ in 0..300 {
                let (u, w) = (0.05 + 0.9 * draw.f(), 0.05 + 0.9 * draw.f());
                let target = Vec3::new(u, plane_y(u), w);
                let o = target + draw.direction().abs().map(|c| c.max(0.2)) * 2.0;
                let d = target - o;
                let h = hits_along(&g, &Ray::new(o, d), 0.0);
                assert_eq!(h.len(), 1, "towards {target:?}");
                let p = o + d * h[0].t;
                assert!((p - target).length() < 1e-9, "{p:?} vs {target:?}");
                let m = g.normal(p, &h[0]).normalize();
                // Smooth normals are kept as POV-Ray keeps them, in grid units
                // and 16-bit steps: steep there (2000 height units a cell), so
                // their small y component loses up to a step (here 0.7 %).
                let tol = if smooth { 0.01 } else { 1e-9 };
                assert!((m - n).length() < tol, "{m:?} vs {n:?} (smooth {smooth})");
            }
        }
    }

    #[test]
    fn inside_is_below_the_surface_and_hits_are_on_it() {
        let g = field(
            17,
            13,
            |x, z| (30000.0 + 20000.0 * (x as f64 * 0.7).sin() * (z as f64 * 0.5).cos()) as u16,
            false,
        );
        let b = g.bounds();
        let mut draw = Draw::new(3);
        for _ in 0..2000 {
            let p = draw.in_box(&Bounds3::new(
                Vec3::new(0.01, b.min.y + 1e-6, 0.01),
                Vec3::new(0.99, b.max.y - 1e-6, 0.99),
            ));
            // The surface is a graph over x and z: straight up from a point
            // below it there is one crossing, from above none.
            let up = hits_along(&g, &Ray::new(p, Vec3::Y), 0.0);
            assert_eq!(g.inside(p), up.len() == 1, "at {p:?}: {up:?}");
            assert!(up.len() <= 1);
            for h in &up {
                assert!(b.contains(p + Vec3::Y * h.t));
            }
        }
        // Outside the square nothing is inside.
        assert!(!g.inside(Vec3::new(1.2, 0.3, 0.5)));
        assert!(!g.inside(Vec3::new(0.5, 0.3, -0.1)));
    }
}

mod julias {
    use super::*;
    use crate::shapes::JuliaGeometry;
    use luz_scene::julia::{Algebra, JuliaFunction};
    use luz_scene::JuliaData;

    fn julia(
        c: [f64; 4],
        algebra: Algebra,
        function: JuliaFunction,
        max_iteration: u32,
        precision: f64,
        slice: [f64; 4],
        slice_distance: f64,
    ) -> JuliaData {
        JuliaData {
            parameter: c,
            algebra,
            function,
            max_iteration,
            precision,
            slice,
            slice_distance,
        }
    }

    fn geometry(d: &JuliaData) -> Geometry {
        Geometry::Julia(Box::new(JuliaGeometry::new(d).expect("a valid julia")))
    }

    const W: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

    /// Fractals whose march and inside test iterate the same map (all but
    /// the hypercomplex functions, whose inside test POV-Ray reads with y
    /// for z).
    fn consistent() -> Vec<(&'static str, JuliaData)> {
        use Algebra::*;
        use JuliaFunction::*;
        vec![
            (
                "quaternion sqr",
                julia(
                    [-0.083, 0.0, -0.83, -0.025],
                    Quaternion,
                    Sqr,
                    8,
                    15.0,
                    W,
                    0.0,
                ),
            ),
            (
                "quaternion cube",
                julia([-0.03, 0.5, -0.2, -0.5], Quaternion, Cube, 8, 15.0, W, 0.0),
            ),
            (
                "quaternion sliced",
                julia(
                    [-0.2, 0.6, 0.2, 0.0],
                    Quaternion,
                    Sqr,
                    12,
                    50.0,
                    [0.3, 0.0, 0.2, 1.0],
                    0.2,
                ),
            ),
            (
                "hypercomplex sqr",
                julia([0.2, 0.1, 0.59, -0.2], Hypercomplex, Sqr, 7, 20.0, W, 0.0),
            ),
            (
                "hypercomplex cube",
                julia(
                    [-0.745, 0.0, 0.113, 0.05],
                    Hypercomplex,
                    Cube,
                    9,
                    20.0,
                    W,
                    0.0,
                ),
            ),
            (
                "hypercomplex reciprocal",
                julia(
                    [0.3, 0.2, 0.1, 0.0],
                    Hypercomplex,
                    Reciprocal,
                    6,
                    20.0,
                    W,
                    0.0,
                ),
            ),
        ]
    }

    /// Every fractal kind, the hypercomplex functions too.
    fn every_kind() -> Vec<(&'static str, JuliaData)> {
        use Algebra::*;
        use JuliaFunction::*;
        let mut v = consistent();
        for f in [Exp, Sin, Cosh, Atan, Pwr(2.5, 0.2)] {
            v.push((
                f.keyword(),
                julia([0.4, 0.3, 0.1, 0.0], Hypercomplex, f, 6, 30.0, W, 0.0),
            ));
        }
        v
    }

    /// Random rays from outside the bounds through the middle (where the
    /// sets are), of all lengths (the direction's length sets t).
    fn rays(g: &Geometry, n: usize, seed: u64) -> Vec<Ray> {
        let b = g.bounds();
        let r = (b.max - b.min).length();
        let mut draw = Draw::new(seed);
        let middle = Bounds3::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        (0..n)
            .map(|_| {
                let o = draw.direction() * r * 1.5;
                let target = draw.in_box(&middle);
                Ray::new(o, (target - o) * (0.5 + draw.f()))
            })
            .collect()
    }

    #[test]
    fn a_zero_parameter_gives_the_unit_ball() {
        // z ← z² and z ← z³ from a point of the slice w = 0: bounded exactly
        // within |p| ≤ 1, the normal along p.
        for f in [JuliaFunction::Sqr, JuliaFunction::Cube] {
            let d = julia([0.0; 4], Algebra::Quaternion, f, 20, 20.0, W, 0.0);
            let g = geometry(&d);
            let ball = Geometry::Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
            };
            for ray in rays(&g, 300, 3) {
                let h = hits_along(&g, &ray, 0.0);
                let s = hits_along(&ball, &ray, 0.0);
                assert_eq!(h.len(), s.len(), "{f:?}: {h:?} {s:?}");
                for (a, b) in h.iter().zip(&s) {
                    let p = ray.at(a.t);
                    assert!(
                        (a.t - b.t).abs() * ray.direction.length() < 1e-6,
                        "{f:?} {p:?}"
                    );
                    let n = g.normal(p, a).normalize();
                    assert!((n - p.normalize()).length() < 1e-6, "{f:?} {n:?} at {p:?}");
                }
            }
            assert!(g.inside(Vec3::new(0.5, 0.5, 0.5)));
            assert!(!g.inside(Vec3::new(0.6, 0.6, 0.6)));
        }
    }

    #[test]
    fn hits_lie_on_the_boundary_within_the_bisection() {
        for (name, d) in consistent() {
            let g = geometry(&d);
            let (mut hits, mut straddle) = (0, 0);
            for ray in rays(&g, 400, 11) {
                let unit = ray.direction.normalize();
                for h in hits_along(&g, &ray, 0.0) {
                    let p = ray.at(h.t);
                    hits += 1;
                    // The bisection stops within 1e-7 of the change.
                    let (a, b) = (g.inside(p - unit * 1e-6), g.inside(p + unit * 1e-6));
                    straddle += usize::from(a != b);
                }
            }
            assert!(hits > 200, "{name}: {hits} hits");
            assert!(
                straddle * 1000 >= hits * 995,
                "{name}: {straddle} of {hits} straddle the boundary"
            );
        }
    }

    #[test]
    fn inside_agrees_with_the_parity_of_crossings() {
        // The march steps over features thinner than its step, so a point
        // inside one of them may disagree; all but a few agree. Not
        // the reciprocal's: its set fills the bounding sphere, which rays
        // enter inside it.
        for (name, d) in consistent()
            .into_iter()
            .filter(|(n, _)| !n.ends_with("reciprocal"))
        {
            let g = geometry(&d);
            let mut draw = Draw::new(5);
            let (mut tested, mut inside, mut agree) = (0, 0, 0);
            let sphere = Geometry::Sphere {
                center: Vec3::ZERO,
                radius: g.bounds().max.x,
            };
            for ray in rays(&g, 600, 7) {
                // Only rays that meet the set well within the bounding
                // sphere (where the march starts, a set reaching the sphere
                // may be entered without a crossing).
                let ends = hits_along(&sphere, &ray, 0.0);
                let [a, b] = ends[..] else { continue };
                let dt = 1e-3 / ray.direction.length();
                if g.inside(ray.at(a.t + dt)) || g.inside(ray.at(b.t - dt)) {
                    continue;
                }
                let h = hits_along(&g, &ray, 0.0);
                let (Some(first), Some(last)) = (h.first(), h.last()) else {
                    continue;
                };
                for _ in 0..4 {
                    let t = first.t + (last.t - first.t) * (draw.f() * 1.2 - 0.1);
                    let crossings = h.iter().filter(|x| x.t < t).count();
                    let is_in = g.inside(ray.at(t));
                    tested += 1;
                    inside += usize::from(is_in);
                    agree += usize::from(is_in == (crossings % 2 == 1));
                }
            }
            assert!(tested > 600 && inside > 100, "{name}: {tested} {inside}");
            assert!(
                agree * 100 >= tested * 99,
                "{name}: {agree} of {tested} agree"
            );
        }
    }

    #[test]
    fn bounds_contain_every_hit_and_the_nearest_is_the_first_crossing() {
        for (name, d) in every_kind() {
            let g = geometry(&d);
            let b = g.bounds();
            assert_eq!(b, d.bounds(), "{name}");
            let loose = Bounds3::new(b.min - Vec3::splat(1e-9), b.max + Vec3::splat(1e-9));
            let mut n = 0;
            for ray in rays(&g, 300, 13) {
                let h = hits_along(&g, &ray, 0.0);
                for x in &h {
                    let p = ray.at(x.t);
                    assert!(loose.contains(p), "{name}: {p:?} outside {b:?}");
                }
                n += h.len();
                // Outside CSG only the first crossing is reported, and it is
                // the nearest of all.
                // (Reported in order along the ray; the hypercomplex
                // functions may report two crossings a rounding apart.)
                let f = g.first_hit(&ray, 0.0, f64::INFINITY);
                let mut listed: Vec<ShapeHit> = Vec::new();
                g.all_hits(&ray, 0.0, f64::INFINITY, &mut listed);
                assert_eq!(f.map(|x| x.t), listed.first().map(|x| x.t), "{name}");
            }
            assert!(n > 50, "{name}: {n} hits");
        }
    }

    #[test]
    fn the_normal_points_out() {
        // Not the reciprocal's: POV-Ray starts its chain rule from z rather
        // than from -1/z², which turns the normal at random.
        for (name, d) in consistent()
            .into_iter()
            .filter(|(n, _)| !n.ends_with("reciprocal"))
        {
            let g = geometry(&d);
            let (mut hits, mut out) = (0, 0);
            for ray in rays(&g, 400, 17) {
                for h in hits_along(&g, &ray, 0.0) {
                    let p = ray.at(h.t);
                    let n = g.normal(p, &h).normalize();
                    assert!(n.length_squared() > 0.5, "{name}: {n:?}");
                    hits += 1;
                    out += usize::from(!g.inside(p + n * 1e-5) && g.inside(p - n * 1e-5));
                }
            }
            assert!(out * 100 >= hits * 99, "{name}: {out} of {hits} point out");
        }
    }
}

/// POV-Ray's surfaces of revolution `sor`, `ovus` and `lemon`: analytic cases
/// (a sor of equal radii is a cylinder, a lemon of the least inner radius
/// between points is a sphere), and the whole contract against surfaces
/// described here independently of the shapes' code.
mod revolutions {
    use super::*;
    use luz_scene::SorData;

    fn sor(points: &[(f64, f64)], open: bool) -> Geometry {
        let d = SorData {
            points: points.to_vec(),
            open,
        };
        Geometry::Sor(Box::new(SorGeometry::new(&d).unwrap()))
    }

    fn lemon(apex: Vec3, a: f64, base: Vec3, b: f64, inner: f64, open: bool) -> Geometry {
        Geometry::Lemon(Box::new(
            LemonGeometry::new(apex, a, base, b, inner, open).unwrap(),
        ))
    }

    /// Random rays through the region around `g`'s bounds.
    fn rays(g: &Geometry, n: usize, seed: u64) -> Vec<Ray> {
        let b = g.bounds();
        let grow = b.diagonal() * 0.2;
        let region = Bounds3::new(b.min - grow, b.max + grow);
        let mut draw = Draw::new(seed);
        (0..n)
            .map(|_| Ray::new(draw.in_box(&region), draw.direction() * (0.5 + draw.f())))
            .collect()
    }

    #[test]
    fn a_sor_of_equal_radii_is_a_cylinder() {
        let pts = [(1.0, -2.0), (1.0, -1.0), (1.0, 1.0), (1.0, 2.0)];
        for open in [false, true] {
            let g = sor(&pts, open);
            let c = Geometry::Cone {
                base: Vec3::new(0.0, -1.0, 0.0),
                axis: Vec3::Y,
                length: 2.0,
                base_radius: 1.0,
                cap_radius: 1.0,
                open,
            };
            for ray in rays(&g, 2000, 71) {
                assert_same_hits(&g, &c, &ray, |t| 1e-9 * (1.0 + t.abs()), Some(1e-9));
            }
            let want = TAU * 2.0 + if open { 0.0 } else { TAU };
            assert!((g.area().unwrap() - want).abs() < 1e-9 * want, "{open}");
            let b = g.bounds();
            assert_eq!(
                (b.min, b.max),
                (Vec3::new(-1.0, -1.0, -1.0), Vec3::splat(1.0))
            );
        }
        // POV-Ray's v: the discs below 0 and above 1, the side in between.
        let g = sor(&pts, false);
        let down = Ray::new(Vec3::new(0.5, 5.0, 0.0), -Vec3::Y);
        let h = hits_along(&g, &down, 0.0);
        let uv: Vec<_> = h.iter().map(|h| g.uv(down.at(h.t), h)).collect();
        assert_eq!(uv, vec![(0.0, 1.5), (0.0, -0.5)]);
        let side = Ray::new(Vec3::new(0.0, 0.5, -5.0), Vec3::Z);
        let h = hits_along(&g, &side, 0.0)[0];
        let (u, v) = g.uv(side.at(h.t), &h);
        assert!(
            (u - 0.75).abs() < 1e-12 && (v - 0.75).abs() < 1e-12,
            "{u} {v}"
        );
    }

    #[test]
    fn a_lemon_of_the_least_inner_radius_between_points_is_a_sphere() {
        let (base, apex) = (Vec3::new(0.3, -0.4, 0.2), Vec3::new(1.1, 0.8, -0.5));
        let len = (apex - base).length();
        let g = lemon(apex, 0.0, base, 0.0, 0.1, false);
        let s = Geometry::Sphere {
            center: (base + apex) * 0.5,
            radius: 0.5 * len,
        };
        for ray in rays(&g, 2000, 72) {
            assert_same_hits(&g, &s, &ray, |t| 1e-7 * (1.0 + t.abs()), Some(1e-6));
        }
        assert!((g.area().unwrap() - PI * len * len).abs() < 1e-9);
    }

    /// Distances from a point to each smooth piece of a shape (and to its
    /// edges and cusps, so that tests can keep away from them), computed
    /// from the shape's definition.
    type Pieces = Box<dyn Fn(Vec3) -> Vec<f64>>;

    /// The squared radius of a sor at `y` by the Hermite form of POV-Ray's
    /// rule, and its segment.
    fn sor_f(p: &[(f64, f64)], y: f64) -> Option<(f64, usize)> {
        (0..p.len() - 3).find_map(|i| {
            let (a, b, c, d) = (p[i], p[i + 1], p[i + 2], p[i + 3]);
            if y < b.1 || y > c.1 {
                return None;
            }
            let h = c.1 - b.1;
            let s = (y - b.1) / h;
            let m0 = 2.0 * b.0 * (c.0 - a.0) / (c.1 - a.1);
            let m1 = 2.0 * c.0 * (d.0 - b.0) / (d.1 - b.1);
            let (h00, h10) = (
                2.0 * s.powi(3) - 3.0 * s * s + 1.0,
                s.powi(3) - 2.0 * s * s + s,
            );
            let (h01, h11) = (-2.0 * s.powi(3) + 3.0 * s * s, s.powi(3) - s * s);
            Some((
                h00 * b.0 * b.0 + h10 * h * m0 + h01 * c.0 * c.0 + h11 * h * m1,
                i,
            ))
        })
    }

    fn sor_pieces(p: Vec<(f64, f64)>, open: bool) -> Pieces {
        Box::new(move |q: Vec3| {
            let rho = (q.x * q.x + q.z * q.z).sqrt();
            let (lo, hi) = (p[1].1, p[p.len() - 2].1);
            let mut out = vec![f64::INFINITY; 4];
            // The side: the radius's error over the slope of the profile.
            if let Some((f, _)) = sor_f(&p, q.y) {
                let e = 1e-6;
                let slope = |y: f64| sor_f(&p, y).map(|(f, _)| f.max(0.0).sqrt());
                let r = f.max(0.0).sqrt();
                let dr = match (slope(q.y - e), slope(q.y + e)) {
                    (Some(a), Some(b)) => (b - a) / (2.0 * e),
                    (None, Some(b)) => (b - r) / e,
                    (Some(a), None) => (r - a) / e,
                    _ => 0.0,
                };
                out[0] = (rho - r).abs() / (1.0 + dr * dr).sqrt();
            }
            if !open {
                let (rb, rt) = (sor_f(&p, lo).unwrap().0, sor_f(&p, hi).unwrap().0);
                if rho * rho <= rb {
                    out[1] = (q.y - lo).abs();
                }
                if rho * rho <= rt {
                    out[2] = (q.y - hi).abs();
                }
            }
            // The rims.
            let rim = |y: f64| {
                let r = sor_f(&p, y).unwrap().0.max(0.0).sqrt();
                (rho - r).hypot(q.y - y)
            };
            out[3] = rim(lo).min(rim(hi));
            out
        })
    }

    /// POV-Ray 3.7's own closed forms for an ovus: the joining circle's
    /// radius, centre (across the axis, height) and the heights of contact.
    fn ovus_pieces(b: f64, t: f64) -> Pieces {
        let (c, v, h, yb, yt) = if b > t {
            let (c, v) = (2.0 * b, 2.0 * t - b - t * t / (2.0 * b));
            (c, v, (b * b - v * v).sqrt(), -v, (b - v) * t / (c - t) + b)
        } else {
            let (c, v) = (2.0 * t, -2.0 * t + b + 1.5 * t * t / b);
            let h = (t * t - (v - b) * (v - b)).sqrt();
            (c, v, h, -v * b / (c - b), 2.0 * b - v)
        };
        Box::new(move |q: Vec3| {
            let rho = (q.x * q.x + q.z * q.z).sqrt();
            let top = Vec3::new(0.0, b, 0.0);
            vec![
                if q.y <= yb {
                    (q.length() - b).abs()
                } else {
                    f64::INFINITY
                },
                if q.y >= yt {
                    ((q - top).length() - t).abs()
                } else {
                    f64::INFINITY
                },
                if q.y >= yb && q.y <= yt {
                    ((rho + h).hypot(q.y - v) - c).abs()
                } else {
                    f64::INFINITY
                },
            ]
        })
    }

    fn lemon_pieces(apex: Vec3, a: f64, base: Vec3, b: f64, r: f64, open: bool) -> Pieces {
        let len = (apex - base).length();
        let w = (apex - base) / len;
        // The circle through the rims (b, 0) and (a, len), its centre on
        // the far side of the chord from the axis.
        let (mx, my) = ((a + b) / 2.0, len / 2.0);
        let (dx, dy) = (a - b, len);
        let l = dx.hypot(dy);
        let k = (r * r - l * l / 4.0).max(0.0).sqrt();
        let (cx, cy) = (mx - dy / l * k, my + dx / l * k);
        Box::new(move |q: Vec3| {
            let o = q - base;
            let y = o.dot(w);
            let rho = (o - w * y).length();
            let side = if (0.0..=len).contains(&y) {
                ((rho - cx).hypot(y - cy) - r).abs()
            } else {
                f64::INFINITY
            };
            let disc = |h: f64, rr: f64| {
                if !open && rho <= rr {
                    (y - h).abs()
                } else {
                    f64::INFINITY
                }
            };
            let rims = (rho - b).hypot(y).min((rho - a).hypot(y - len));
            vec![side, disc(0.0, b), disc(len, a), rims]
        })
    }

    fn cases() -> Vec<(&'static str, Geometry, bool, Pieces)> {
        let vase = vec![
            (0.0, -1.2),
            (0.8, -1.0),
            (0.3, -0.2),
            (0.9, 0.5),
            (0.4, 1.0),
            (0.6, 1.3),
        ];
        let cup = vec![(0.2, -1.0), (0.5, -0.8), (0.9, 0.2), (0.4, 0.9), (0.0, 1.5)];
        let (apex, base) = (Vec3::new(0.2, 1.0, 0.3), Vec3::new(-0.3, -0.8, 0.1));
        let (ap, bs) = (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0));
        vec![
            (
                "sor vase",
                sor(&vase, false),
                true,
                sor_pieces(vase.clone(), false),
            ),
            (
                "open sor cup",
                sor(&cup, true),
                false,
                sor_pieces(cup.clone(), true),
            ),
            ("sor cup", sor(&cup, false), true, sor_pieces(cup, false)),
            (
                "ovus 1, 0.65",
                Geometry::Ovus(Box::new(OvusGeometry::new(1.0, 0.65, 1.0, 2.0).unwrap())),
                true,
                ovus_pieces(1.0, 0.65),
            ),
            (
                "ovus 0.6, 1",
                Geometry::Ovus(Box::new(OvusGeometry::new(0.6, 1.0, 0.6, 2.0).unwrap())),
                true,
                ovus_pieces(0.6, 1.0),
            ),
            (
                "lemon",
                lemon(apex, 0.3, base, 0.5, 1.6, false),
                true,
                lemon_pieces(apex, 0.3, base, 0.5, 1.6, false),
            ),
            (
                "open lemon",
                lemon(apex, 0.3, base, 0.5, 1.6, true),
                false,
                lemon_pieces(apex, 0.3, base, 0.5, 1.6, true),
            ),
            (
                "pointed lemon",
                lemon(ap, 0.0, bs, 0.0, 1.4, false),
                true,
                lemon_pieces(ap, 0.0, bs, 0.0, 1.4, false),
            ),
        ]
    }

    #[test]
    fn hits_normals_bounds_and_inside_agree_with_the_surfaces() {
        for (name, g, closed, pieces) in cases() {
            let s = scale(&g);
            let dist = |p: Vec3| pieces(p).into_iter().fold(f64::INFINITY, f64::min);
            // Near an edge or cusp: two pieces (the last, the edges) close by.
            let near_edge = |p: Vec3| pieces(p).iter().filter(|&&d| d < 1e-4 * s).count() > 1;
            let b = g.bounds();
            let grown = Bounds3::new(b.min - Vec3::splat(1e-9 * s), b.max + Vec3::splat(1e-9 * s));
            let mut draw = Draw::new(73);
            let (mut n_hits, mut n_inside, mut n_tangent) = (0, 0, 0);
            for ray in rays(&g, 3000, 74) {
                let along = hits_along(&g, &ray, 0.0);
                for h in &along {
                    let q = ray.at(h.t);
                    assert!(grown.contains(q), "{name}: hit {q:?} outside {b:?}");
                    assert!(
                        dist(q) < 1e-7 * s,
                        "{name}: hit {q:?} off the surface by {}",
                        dist(q)
                    );
                    let n = g.normal(q, h);
                    assert!(n.length() > 0.0 && n.is_finite(), "{name}: normal {n:?}");
                    let n = n.normalize();
                    assert!((n.length() - 1.0).abs() < 1e-12);
                    let (u, v) = g.uv(q, h);
                    let disc = matches!(g, Geometry::Sor(_)) && h.index < 2;
                    assert!((0.0..1.0).contains(&u), "{name}: u {u}");
                    assert!(disc || (0.0..=1.0).contains(&v), "{name}: v {v}");
                    if near_edge(q) {
                        continue;
                    }
                    // Perpendicular: a hit of a ray beside this one lies in the tangent plane.
                    let beside =
                        Ray::new(ray.origin + draw.direction() * (1e-5 * s), ray.direction);
                    let near = hits_along(&g, &beside, 0.0)
                        .into_iter()
                        .filter(|k| k.index == h.index)
                        .map(|k| beside.at(k.t) - q)
                        .min_by(|a, b| a.length().total_cmp(&b.length()));
                    if let Some(e) = near.filter(|e| e.length() < 1e-3 * s && e.length() > 0.0) {
                        // (Allowing for curvature up to 50 / s, as at a lemon's tip.)
                        assert!(
                            e.dot(n).abs() <= 1e-4 * e.length() + 25.0 * e.length_squared() / s,
                            "{name}: normal {n:?} at {q:?} leaves the surface along {e:?}"
                        );
                        n_tangent += 1;
                    }
                    // Outward, for closed shapes.
                    if closed {
                        let eps = 1e-6 * s;
                        assert!(
                            g.inside(q - n * eps) && !g.inside(q + n * eps),
                            "{name}: normal {n:?} at {q:?} not outward"
                        );
                    }
                }
                n_hits += along.len();
                let p = ray.origin;
                if closed && dist(p) > 1e-6 * s {
                    assert_eq!(
                        g.inside(p),
                        along.len() % 2 == 1,
                        "{name}: parity at {p:?}, {} crossings",
                        along.len()
                    );
                    n_inside += usize::from(g.inside(p));
                }
            }
            assert!(
                n_hits > 600 && n_tangent > 300,
                "{name}: {n_hits} {n_tangent}"
            );
            assert!(!closed || n_inside > 100, "{name}: {n_inside} inside");
        }
    }

    #[test]
    fn tessellations_lie_on_the_surfaces_and_match_area_and_volume() {
        for (name, g, closed, pieces) in cases() {
            let s = scale(&g);
            let area = g.area().unwrap();
            let size = s / 60.0;
            let tris = g.tessellate(size);
            let mut total = 0.0;
            for t in &tris {
                for v in t {
                    let d = pieces(*v).into_iter().fold(f64::INFINITY, f64::min);
                    assert!(d <= 1e-6 * s, "{name}: vertex {v:?} at {d}");
                }
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    let e = (b - a).length();
                    assert!(e <= 2.0 * size, "{name}: edge {e} for size {size}");
                }
                total += triangle_area(t);
            }
            assert!(
                (total - area).abs() <= 0.01 * area,
                "{name}: tessellated area {total} vs {area}"
            );
            if !closed {
                continue;
            }
            // Watertight: every edge met by one going the other way (-0 is 0).
            let key = |v: Vec3| {
                [
                    (v.x + 0.0).to_bits(),
                    (v.y + 0.0).to_bits(),
                    (v.z + 0.0).to_bits(),
                ]
            };
            let mut edges = std::collections::HashMap::new();
            for t in &tris {
                for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                    *edges.entry((key(a), key(b))).or_insert(0i32) += 1;
                }
            }
            for (&(a, b), &c) in &edges {
                let f = |k: [u64; 3]| {
                    Vec3::new(
                        f64::from_bits(k[0]),
                        f64::from_bits(k[1]),
                        f64::from_bits(k[2]),
                    )
                };
                assert_eq!(
                    c,
                    edges.get(&(b, a)).copied().unwrap_or(0),
                    "{name}: open edge {:?} {:?}",
                    f(a),
                    f(b)
                );
            }
            // Outward, enclosing the volume `inside` counts.
            let b = g.bounds();
            let d = b.diagonal();
            let mut draw = Draw::new(75);
            let n = 40_000;
            let hits = (0..n).filter(|_| g.inside(draw.in_box(&b))).count();
            let mc = hits as f64 / n as f64 * d.x * d.y * d.z;
            let v = signed_volume(&tris);
            assert!(
                (v - mc).abs() <= 0.03 * mc,
                "{name}: volume {v} vs {mc} by sampling"
            );
        }
    }

    #[test]
    fn areas_are_exact_where_they_are_known() {
        // The ovus: a bottom zone, a top zone and the joining band, as
        // POV-Ray 3.7's closed forms place them (b > t).
        let (b, t) = (1.0f64, 0.65f64);
        let (c, v) = (2.0 * b, 2.0 * t - b - t * t / (2.0 * b));
        let h = (b * b - v * v).sqrt();
        let (yb, yt) = (-v, (b - v) * t / (c - t) + b);
        let angle = |y: f64| ((y - v) / c).asin();
        let band = TAU * c * (-h * (angle(yt) - angle(yb)) + (yt - yb));
        let want = TAU * b * (yb + b) + TAU * t * (b + t - yt) + band;
        let g = OvusGeometry::new(b, t, b, c).unwrap();
        assert!((Surface::area(&g).unwrap() - want).abs() < 1e-12 * want);
        // A sor's numeric area against its fine tessellation's.
        let g = sor(
            &[
                (0.0, -1.2),
                (0.8, -1.0),
                (0.3, -0.2),
                (0.9, 0.5),
                (0.4, 1.0),
                (0.6, 1.3),
            ],
            true,
        );
        let fine: f64 = g.tessellate(0.002).iter().map(triangle_area).sum();
        let a = g.area().unwrap();
        assert!((a - fine).abs() < 2e-4 * a, "{a} vs {fine}");
    }

    #[test]
    fn bad_points_make_no_sor() {
        let bad = [
            vec![(1.0, 0.0), (1.0, 1.0), (1.0, 2.0)],
            vec![(1.0, 0.0), (-1.0, 1.0), (1.0, 2.0), (1.0, 3.0)],
            vec![(1.0, 0.0), (1.0, 1.0), (1.0, 1.0), (1.0, 3.0)],
            vec![(1.0, 1.0), (1.0, 0.0), (1.0, 1.0), (1.0, 3.0)],
        ];
        for points in bad {
            assert!(SorGeometry::new(&SorData {
                points,
                open: false
            })
            .is_none());
        }
    }
}

/// Parametric surfaces: a sphere by its angles, cut by its container,
/// against the analytic sphere.
mod parametrics {
    use super::*;
    use crate::shapes::ParametricGeometry;
    use luz_scene::func::{compile, Binary, Def, Expr, Unary};
    use luz_scene::{Container, ParametricData};
    use std::f64::consts::PI;
    use std::sync::Arc;

    fn f(body: Expr) -> Arc<luz_scene::func::Program> {
        Arc::new(compile(&Def { params: 3, body }).unwrap())
    }
    fn mul(a: Expr, b: Expr) -> Expr {
        Expr::Binary(Binary::Mul, Box::new(a), Box::new(b))
    }
    fn un(op: Unary, i: usize) -> Expr {
        Expr::Unary(op, Box::new(Expr::Param(i)))
    }

    /// `r (sin u cos v, cos u, sin u sin v)` over u in [0, π], v in [0, 2π],
    /// in a box that cuts the cap above y = 0.5 away.
    fn cut_sphere(r: f64) -> (ParametricData, Geometry) {
        let c = || Expr::Const(r);
        let d = ParametricData {
            functions: [
                f(mul(c(), mul(un(Unary::Sin, 0), un(Unary::Cos, 1)))),
                f(mul(c(), un(Unary::Cos, 0))),
                f(mul(c(), mul(un(Unary::Sin, 0), un(Unary::Sin, 1)))),
            ],
            uv_min: [0.0, 0.0],
            uv_max: [PI, 2.0 * PI],
            container: Container::Box {
                min: Vec3::splat(-1.0),
                max: Vec3::new(1.0, 0.5, 1.0),
            },
            accuracy: 0.001,
            max_gradient: 1.0,
        };
        let g = Geometry::Parametric(Box::new(ParametricGeometry::new(&d).unwrap()));
        (d, g)
    }

    #[test]
    fn a_parametric_sphere_has_the_spheres_nearest_hit_in_its_container() {
        let r = 0.8;
        let (d, g) = cut_sphere(r);
        let sphere = Geometry::Sphere {
            center: Vec3::ZERO,
            radius: r,
        };
        let b = g.bounds();
        let mut draw = Draw::new(41);
        let (mut hits, mut cut, mut other, mut missed) = (0, 0, 0, 0);
        for _ in 0..2000 {
            let o = draw.direction() * 3.0;
            let target = draw.in_box(&Bounds3::new(Vec3::splat(-0.9), Vec3::splat(0.9)));
            let ray = Ray::new(o, target - o);
            // The analytic answer: the sphere's nearest hit below the cut.
            let want = hits_along(&sphere, &ray, 0.0)
                .into_iter()
                .map(|h| h.t)
                .find(|&t| ray.at(t).y <= 0.5);
            let got = hits_along(&g, &ray, 0.0);
            assert!(got.len() <= 1, "one hit per ray, as POV-Ray");
            cut += usize::from(hits_along(&sphere, &ray, 0.0).len() > usize::from(want.is_some()));
            match (want, got.first()) {
                (None, None) => {}
                (Some(t), Some(h)) => {
                    let p = ray.at(h.t);
                    // Grazing rays may refine to the other side's point.
                    if (h.t - t).abs() > 1e-6 * t {
                        assert!(
                            (p.length() - r).abs() < 1e-7,
                            "off the sphere at {p:?} ({} vs {t})",
                            h.t
                        );
                        other += 1;
                        continue;
                    }
                    assert!(b.contains(p), "bounds");
                    let n = g.normal(p, h);
                    assert!(n.cross(p / r).length() < 5e-3, "normal {n:?} at {p:?}");
                    let (u, v) = g.uv(p, h);
                    assert!((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v));
                    assert!(!g.inside(p * 0.5), "not solid");
                    hits += 1;
                }
                // Rays grazing the silhouette may miss the grid's chords.
                (Some(t), None) => {
                    let p = ray.at(t);
                    let grazing = ray.direction.normalize().dot(p / r).abs();
                    assert!(grazing < 0.05, "missed a hit at {p:?} ({grazing})");
                    missed += 1;
                }
                (None, Some(h)) => panic!("a hit where the sphere has none: {:?}", ray.at(h.t)),
            }
        }
        assert!(
            hits > 1200 && cut > 50 && other + missed < 5,
            "{hits} {cut} {other} {missed}"
        );
        // The area of the sphere without its cap (the grid's triangles that
        // reach the container: within a few per cent).
        let want = 4.0 * PI * r * r - 2.0 * PI * r * (r - 0.5);
        let area = g.area().unwrap();
        assert!((area / want - 1.0).abs() < 0.03, "area {area} vs {want}");
        assert!(!g.tessellate(0.1).is_empty());
        let _ = d;
    }
}
