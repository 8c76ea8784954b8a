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
