//! Statistical tests of the lights' sampling routines.

use std::f64::consts::PI;
use std::sync::Arc;

use luz_math::{Transform, Vec3};
use luz_scene::{Color, Finish, Object, Pigment, Scene, Shape, Texture};

use super::*;
use crate::sampling::{chi_square, SampleRng};

fn emissive(shape: Shape, transform: Transform) -> Object {
    let mut o = Object::new(shape);
    o.transform = transform;
    o.texture = Some(Arc::new(Texture {
        pigment: Pigment::Solid(Color::rgb(Vec3::ONE)),
        finish: Finish {
            emission: Vec3::splat(2.0),
            ..Finish::default()
        },
        ..Texture::default()
    }));
    o
}

fn scene_of(objects: Vec<Object>) -> Scene {
    Scene {
        objects,
        ..Scene::default()
    }
}

/// Directions from `p` binned in (cos θ, φ) about the z axis, against the light's
/// `pdf_li` integrated over each bin (found by tracing the bin's directions to
/// the light): the density is per attempt, so samples that find the light's far
/// side (and return nothing) are missing from both. Returns chi².
fn chi_square_light(world: &World, scene: &Scene, light: &Light, p: Vec3, seed: u64) -> f64 {
    let (nz, nphi) = (24, 24);
    let n = 200_000;
    let mut rng = SampleRng::from_seed(seed);
    let bin = |w: Vec3| {
        let zi = (((w.z + 1.0) / 2.0 * nz as f64) as usize).min(nz - 1);
        let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
        zi * nphi + ((phi / (2.0 * PI) * nphi as f64) as usize).min(nphi - 1)
    };
    let mut counts = vec![0u64; nz * nphi];
    for _ in 0..n {
        if let Some(s) = light.sample_li(world, scene, p, [rng.next_f64(), rng.next_f64()]) {
            counts[bin(s.wi)] += 1;
            // The density returned is the one pdf_li gives for the same point.
            let hit = world
                .intersect(
                    &Ray::new(p, s.wi),
                    1e-9,
                    f64::INFINITY,
                    crate::world::RayKind::Camera,
                )
                .expect("the sampled point is on the light");
            let y = p + s.wi * hit.t;
            let nn = world.normal(&hit, y) * emission_sign(world, hit.leaf);
            let pdf = light.pdf_li(world, p, y, nn, s.wi);
            // Near a silhouette d²/cos magnifies the re-found point's rounding.
            assert!(
                (pdf - s.pdf).abs() <= 1e-4 * pdf,
                "pdf_li {pdf} vs sample {} at {y:?} (sampled {:?}, t {})",
                s.pdf,
                p + s.wi * s.distance,
                hit.t
            );
        }
    }
    // Fine sub-bins: the density of points by area grows without bound at a
    // curved light's silhouette (integrably).
    let (sz, sp) = (32, 32);
    let mut expected = vec![0.0; nz * nphi];
    for zi in 0..nz {
        for pi in 0..nphi {
            let mut acc = 0.0;
            for a in 0..sz {
                for c in 0..sp {
                    let z = -1.0 + 2.0 * (zi as f64 + (a as f64 + 0.5) / sz as f64) / nz as f64;
                    let phi = 2.0 * PI * (pi as f64 + (c as f64 + 0.5) / sp as f64) / nphi as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let w = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                    if let Some(hit) = world.intersect(
                        &Ray::new(p, w),
                        1e-9,
                        f64::INFINITY,
                        crate::world::RayKind::Camera,
                    ) {
                        let y = p + w * hit.t;
                        let nn = world.normal(&hit, y) * emission_sign(world, hit.leaf);
                        acc += light.pdf_li(world, p, y, nn, w);
                    }
                }
            }
            expected[zi * nphi + pi] =
                acc / (sz * sp) as f64 * (2.0 / nz as f64) * (2.0 * PI / nphi as f64) * n as f64;
        }
    }
    chi_square::statistic_against(&counts, &expected)
}

#[test]
fn emitters_sample_their_solid_angle_density_by_chi_square() {
    let quad = Shape::Polygon {
        loops: vec![vec![
            Vec3::new(-1.0, 1.0, -0.5),
            Vec3::new(-1.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, 1.0, -0.5),
        ]],
    };
    // An affine shear and uneven scale (column vectors, translation in the last column).
    let sheared = Transform::from_matrix(luz_math::Matrix4 {
        m: [
            [1.0, 0.3, 0.0, 0.2],
            [0.0, 1.0, 0.2, 0.5],
            [0.0, 0.0, 0.5, 1.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    })
    .unwrap();
    let cases = vec![
        ("polygon", emissive(quad, Transform::IDENTITY)),
        (
            "sphere",
            emissive(
                Shape::Sphere {
                    center: Vec3::new(0.0, 1.5, 0.5),
                    radius: 0.7,
                },
                Transform::IDENTITY,
            ),
        ),
        (
            "sheared sphere",
            emissive(
                Shape::Sphere {
                    center: Vec3::new(0.0, 1.5, 0.5),
                    radius: 0.7,
                },
                sheared,
            ),
        ),
        (
            "box",
            emissive(
                Shape::Box {
                    min: Vec3::new(-0.5, 0.8, -0.5),
                    max: Vec3::new(0.5, 1.6, 0.3),
                },
                sheared,
            ),
        ),
    ];
    for (k, (name, o)) in cases.into_iter().enumerate() {
        let scene = scene_of(vec![o]);
        let world = World::build(&scene);
        let lights = Lights::build(&world, &scene, false);
        assert_eq!(lights.lights.len(), 1, "{name}: one emitter");
        let s = chi_square_light(
            &world,
            &scene,
            &lights.lights[0],
            Vec3::new(0.1, -0.3, 0.2),
            40 + k as u64,
        );
        assert!(s < chi_square::critical(24 * 24 - 1), "{name}: chi2 {s}");
    }
}

#[test]
fn emitter_area_and_power_are_exact_for_flat_faces() {
    let o = emissive(
        Shape::Box {
            min: Vec3::ZERO,
            max: Vec3::new(1.0, 2.0, 3.0),
        },
        Transform::IDENTITY,
    );
    let scene = scene_of(vec![o]);
    let world = World::build(&scene);
    let lights = Lights::build(&world, &scene, false);
    let Light::Emitter(e) = &lights.lights[0] else {
        panic!("an emitter")
    };
    assert!((e.area - 22.0).abs() < 1e-12);
    let p = lights.lights[0].power(&scene, 1.0);
    assert!((p.r - PI * 22.0 * 2.0).abs() < 1e-9, "power {p:?}");
}

#[test]
fn cone_and_torus_emitters_sample_by_area_and_find_their_density() {
    // Emitters whose shapes sample_curved learnt: their area is the shape's,
    // and the density a sample reports is the one pdf_li finds for the point a
    // ray along it reaches (where that point is the sampled one: a torus
    // hides parts of itself).
    let shapes = [
        (
            "frustum",
            Shape::Cone {
                base: Vec3::new(0.0, 1.0, 0.0),
                base_radius: 0.6,
                cap: Vec3::new(0.3, 2.2, 0.4),
                cap_radius: 0.25,
                open: false,
            },
            PI * 0.85 * (1.3f64 * 1.3 + 0.35 * 0.35).sqrt() + PI * (0.36 + 0.0625),
        ),
        (
            "open cylinder",
            Shape::Cone {
                base: Vec3::new(0.0, 1.0, 0.0),
                base_radius: 0.5,
                cap: Vec3::new(0.0, 2.0, 0.0),
                cap_radius: 0.5,
                open: true,
            },
            2.0 * PI * 0.5,
        ),
        (
            "torus",
            Shape::Torus {
                major: 1.0,
                minor: 0.3,
            },
            4.0 * PI * PI * 0.3,
        ),
    ];
    for (name, shape, area) in shapes {
        let t = if name == "torus" {
            Transform::translate(Vec3::new(0.0, 1.5, 0.0))
        } else {
            Transform::IDENTITY
        };
        let scene = scene_of(vec![emissive(shape, t)]);
        let world = World::build(&scene);
        let lights = Lights::build(&world, &scene, false);
        assert_eq!(lights.lights.len(), 1, "{name}: one emitter");
        let Light::Emitter(e) = &lights.lights[0] else {
            panic!("{name}: an emitter")
        };
        assert!(
            (e.area - area).abs() < 1e-9 * area,
            "{name}: area {} vs {area}",
            e.area
        );
        // Beside the open cylinder: from below it only its inside shows.
        let p = if name == "open cylinder" {
            Vec3::new(1.8, 1.3, 0.4)
        } else {
            Vec3::new(0.1, -0.3, 0.2)
        };
        let mut rng = SampleRng::from_seed(77);
        let mut checked = 0;
        for _ in 0..4000 {
            let Some(s) =
                lights.lights[0].sample_li(&world, &scene, p, [rng.next_f64(), rng.next_f64()])
            else {
                continue;
            };
            let ray = Ray::new(p, s.wi);
            let hit = world
                .intersect(&ray, 1e-9, f64::INFINITY, crate::world::RayKind::Camera)
                .expect("a sampled direction reaches the emitter");
            if (hit.t - s.distance).abs() > 1e-7 * s.distance {
                continue;
            }
            let y = ray.at(hit.t);
            let nn = world.normal(&hit, y) * emission_sign(&world, hit.leaf);
            let pdf = lights.lights[0].pdf_li(&world, p, y, nn, s.wi);
            assert!(
                (pdf - s.pdf).abs() <= 1e-6 * pdf,
                "{name}: pdf_li {pdf} vs sample {}",
                s.pdf
            );
            checked += 1;
        }
        assert!(checked > 500, "{name}: {checked} checked");
    }
}

#[test]
fn point_and_spot_emission_directions_are_uniform_by_chi_square() {
    let scene = Scene::default();
    let world = World::build(&scene);
    let mut light = luz_scene::Light::point(Vec3::ZERO, Vec3::ONE);
    let mut rng = SampleRng::from_seed(77);
    let mut counts = vec![0u64; 256];
    for _ in 0..200_000 {
        let s = Light::Pov(light.clone())
            .sample_le(
                &world,
                &scene,
                (Vec3::ZERO, 1.0),
                [rng.next_f64(), rng.next_f64()],
                [rng.next_f64(), rng.next_f64()],
            )
            .unwrap();
        let w = s.ray.direction;
        let zi = (((w.z + 1.0) / 2.0 * 16.0) as usize).min(15);
        let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
        counts[zi * 16 + ((phi / (2.0 * PI) * 16.0) as usize).min(15)] += 1;
        assert!((s.pdf_direction - 1.0 / (4.0 * PI)).abs() < 1e-12);
    }
    assert!(chi_square::statistic(&counts) < chi_square::critical(255));
    // A spotlight emits uniformly within its falloff cone, and nowhere else.
    light.kind = luz_scene::LightKind::Spot {
        point_at: Vec3::Z,
        radius: 20.0,
        falloff: 30.0,
        tightness: 0.0,
    };
    let cos_max = 30f64.to_radians().cos();
    let mut counts = vec![0u64; 128];
    for _ in 0..200_000 {
        let s = Light::Pov(light.clone())
            .sample_le(
                &world,
                &scene,
                (Vec3::ZERO, 1.0),
                [rng.next_f64(), rng.next_f64()],
                [rng.next_f64(), rng.next_f64()],
            )
            .unwrap();
        let w = s.ray.direction;
        assert!(w.z >= cos_max - 1e-12);
        let zi = (((w.z - cos_max) / (1.0 - cos_max) * 8.0) as usize).min(7);
        let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
        counts[zi * 16 + ((phi / (2.0 * PI) * 16.0) as usize).min(15)] += 1;
    }
    assert!(chi_square::statistic(&counts) < chi_square::critical(127));
}

#[test]
fn a_pov_light_gives_the_classic_tracers_direct_light() {
    // POV-Ray: a white diffuse 1 surface facing a light of colour C shows C at any
    // distance. Here: f·Li·cos = (1/π)·(π·C)·1 = C.
    let light = luz_scene::Light::point(Vec3::new(0.0, 100.0, 0.0), Vec3::new(0.5, 1.0, 2.0));
    let scene = Scene::default();
    let world = World::build(&scene);
    let s = Light::Pov(light)
        .sample_li(&world, &scene, Vec3::ZERO, [0.5, 0.5])
        .unwrap();
    let lo = s.li * (1.0 / PI) * s.wi.dot(Vec3::Y);
    assert!((lo - Rgb::new(0.5, 1.0, 2.0)).max_channel().abs() < 1e-12);
    assert!(s.delta && (s.distance - 100.0).abs() < 1e-12);
}

/// A POV-Ray `area_light` as the path tracer samples it: points uniform over its
/// rectangle (or, `circular`, its disc), seen through the direction `sample_li`
/// returns; and an emitter's `sample_le`: points uniform on its surface,
/// directions cosine-distributed about its front.
#[test]
fn area_light_points_and_emission_rays_are_uniform_by_chi_square() {
    let scene = Scene::default();
    let world = World::build(&scene);
    for circular in [false, true] {
        let light = luz_scene::Light {
            area: Some(luz_scene::AreaLight {
                axis1: Vec3::new(4.0, 0.0, 0.0),
                axis2: Vec3::new(0.0, 0.0, 4.0),
                size1: 5,
                size2: 5,
                adaptive: None,
                jitter: true,
                circular,
                orient: false,
            }),
            ..luz_scene::Light::point(Vec3::new(0.0, 10.0, 0.0), Vec3::ONE)
        };
        let l = Light::Pov(light);
        let mut rng = SampleRng::from_seed(90 + u64::from(circular));
        // Bin the point on the light's plane (y = 10) where the direction meets it.
        let (nb, n) = (16usize, 200_000);
        let mut counts = vec![0u64; nb * nb];
        let mut expected = vec![0.0; nb * nb];
        for _ in 0..n {
            let s = l
                .sample_li(&world, &scene, Vec3::ZERO, [rng.next_f64(), rng.next_f64()])
                .unwrap();
            let q = s.wi * (10.0 / s.wi.y);
            let (x, z) = ((q.x + 2.0) / 4.0, (q.z + 2.0) / 4.0);
            assert!((-1e-9..=1.0 + 1e-9).contains(&x) && (-1e-9..=1.0 + 1e-9).contains(&z));
            let bx = ((x * nb as f64) as usize).min(nb - 1);
            let bz = ((z * nb as f64) as usize).min(nb - 1);
            counts[bx * nb + bz] += 1;
        }
        // Expected: the bin's share of the rectangle, or of the disc (estimated finely).
        let m = 16;
        for bx in 0..nb {
            for bz in 0..nb {
                let mut inside = 0;
                for i in 0..m {
                    for j in 0..m {
                        let x = (bx as f64 + (i as f64 + 0.5) / m as f64) / nb as f64 - 0.5;
                        let z = (bz as f64 + (j as f64 + 0.5) / m as f64) / nb as f64 - 0.5;
                        if !circular || x * x + z * z <= 0.25 {
                            inside += 1;
                        }
                    }
                }
                expected[bx * nb + bz] = f64::from(inside) / (m * m) as f64;
            }
        }
        let total: f64 = expected.iter().sum();
        for e in &mut expected {
            *e *= n as f64 / total;
        }
        let s = chi_square::statistic_against(&counts, &expected);
        assert!(
            s < chi_square::critical(nb * nb - 1),
            "circular {circular}: chi2 {s}"
        );
    }

    // An emitting quad's rays: origins uniform on it, directions cos-distributed.
    let quad = Shape::Polygon {
        loops: vec![vec![
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(-1.0, 0.0, -1.0),
        ]],
    };
    let scene = scene_of(vec![emissive(quad, Transform::IDENTITY)]);
    let world = World::build(&scene);
    let lights = Lights::build(&world, &scene, false);
    let mut rng = SampleRng::from_seed(95);
    let (nb, n) = (8usize, 200_000);
    let mut positions = vec![0u64; nb * nb];
    let mut directions = vec![0u64; nb * nb];
    for _ in 0..n {
        let e = lights.lights[0]
            .sample_le(
                &world,
                &scene,
                lights.bounds,
                [rng.next_f64(), rng.next_f64()],
                [rng.next_f64(), rng.next_f64()],
            )
            .unwrap();
        let o = e.ray.origin;
        let (bx, bz) = (
            ((o.x + 1.0) / 2.0 * nb as f64) as usize,
            ((o.z + 1.0) / 2.0 * nb as f64) as usize,
        );
        positions[bx.min(nb - 1) * nb + bz.min(nb - 1)] += 1;
        assert!((e.pdf_position - 0.25).abs() < 1e-12, "1 / area");
        // Cosine-weighted about the front: bins equal in (cos²θ, φ) are equally likely.
        let d = e.ray.direction;
        let c = d.dot(-Vec3::Y).max(0.0);
        assert!(c > 0.0, "emitted from the front (facing down)");
        assert!((e.pdf_direction - c / PI).abs() < 1e-9);
        let phi = d.z.atan2(d.x).rem_euclid(2.0 * PI);
        let (bi, bj) = (
            ((c * c) * nb as f64) as usize,
            (phi / (2.0 * PI) * nb as f64) as usize,
        );
        directions[bi.min(nb - 1) * nb + bj.min(nb - 1)] += 1;
    }
    assert!(chi_square::statistic(&positions) < chi_square::critical(nb * nb - 1));
    assert!(chi_square::statistic(&directions) < chi_square::critical(nb * nb - 1));
}

/// A sky of one `image_map { map_type 1 }`: a dim gradient with a small, very
/// bright sun, turned by the sky's transform (the table is of world directions).
fn hdr_sky_scene() -> Scene {
    let (w, h) = (128u32, 64u32);
    let mut pixels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let sun = (x as i32 - 40).abs() < 3 && (y as i32 - 20).abs() < 2;
            let g = 0.1 + 0.4 * (1.0 - y as f32 / h as f32);
            pixels.push(if sun {
                [500.0, 450.0, 400.0, 0.0]
            } else {
                [g * 0.6, g * 0.8, g, 0.0]
            });
        }
    }
    let image = luz_scene::ImageMap {
        image: Arc::new(luz_scene::Image {
            path: "sky".into(),
            width: w,
            height: h,
            pixels,
            high_dynamic_range: true,
        }),
        map_type: luz_scene::MapType::Spherical,
        interpolate: 0,
        once: false,
        filter_all: 0.0,
        transmit_all: 0.0,
        indices: None,
        usage: luz_scene::ImageUse::Index,
    };
    let pigment = Pigment::Pattern(Arc::new(luz_scene::PatternPigment::new(
        luz_scene::Pattern::ImageMap(Arc::new(image)),
        luz_scene::Blend::ColorMap(Vec::new()),
    )));
    Scene {
        sky: Some(luz_scene::SkySphere {
            pigments: vec![pigment],
            transform: Transform::rotate_degrees(Vec3::new(20.0, 35.0, 0.0)),
        }),
        ..Scene::default()
    }
}

#[test]
fn the_environment_map_samples_its_density_by_chi_square() {
    let scene = hdr_sky_scene();
    let world = World::build(&scene);
    let lights = Lights::build(&world, &scene, false);
    let e = lights.environment.expect("the sky is a light") as usize;
    let light = &lights.lights[e];
    let Light::Environment(env) = light else {
        panic!("not the environment")
    };
    let map = env.map.as_ref().expect("an image sky is tabulated");
    // Bins of 8 × 8 table cells (the table is 128 × 64 for a 128-wide image).
    let (bu, bv) = (16usize, 8usize);
    let n = 400_000;
    let mut rng = SampleRng::from_seed(11);
    let mut counts = vec![0u64; bu * bv];
    let (mut estimate, mut sun_hits) = (Rgb::BLACK, 0u64);
    for _ in 0..n {
        let s = light
            .sample_li(&world, &scene, Vec3::ZERO, [rng.next_f64(), rng.next_f64()])
            .expect("every sample finds the sky");
        let (u, v) = envmap::coordinates(s.wi);
        counts[((v * bv as f64) as usize).min(bv - 1) * bu
            + ((u * bu as f64) as usize).min(bu - 1)] += 1;
        // The density is the one pdf_li gives, and never 0 where there is light.
        let pdf = light.pdf_li(&world, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, s.wi);
        assert!(
            (pdf - s.pdf).abs() <= 1e-9 * pdf,
            "pdf_li {pdf} vs {}",
            s.pdf
        );
        assert!(s.pdf > 0.0 && s.li.is_finite());
        estimate += s.li / s.pdf;
        if s.li.r > 100.0 {
            sun_hits += 1;
        }
    }
    // Expected counts: the density integrated over each bin on a grid finer than
    // the table's cells (dΩ = sin θ dθ dφ).
    let sub = 32;
    let mut expected = vec![0.0; bu * bv];
    for (k, e) in expected.iter_mut().enumerate() {
        let (bj, bi) = (k / bu, k % bu);
        let mut acc = 0.0;
        for a in 0..sub {
            for b in 0..sub {
                let u = (bi as f64 + (a as f64 + 0.5) / sub as f64) / bu as f64;
                let v = (bj as f64 + (b as f64 + 0.5) / sub as f64) / bv as f64;
                let d = envmap::direction(u, v);
                acc += map.pdf(d) * (PI * v).sin();
            }
        }
        *e = acc / (sub * sub) as f64 * (2.0 * PI / bu as f64) * (PI / bv as f64) * n as f64;
    }
    let total: f64 = expected.iter().sum();
    assert!(
        (total / n as f64 - 1.0).abs() < 1e-3,
        "the density integrates to {}",
        total / n as f64
    );
    let chi2 = chi_square::statistic_against(&counts, &expected);
    assert!(chi2 < chi_square::critical(bu * bv - 1), "chi2 {chi2}");
    // The sun is about 1 % of the sphere by area but most of its light: importance
    // sampling sends most samples there, and ∫ L dω comes out right.
    assert!(
        sun_hits * 2 > n as u64,
        "only {sun_hits} of {n} samples found the sun"
    );
    let mean = estimate / (n as f64 * 4.0 * PI);
    for (a, b) in [
        (mean.r, map.mean.r),
        (mean.g, map.mean.g),
        (mean.b, map.mean.b),
    ] {
        assert!(
            (a - b).abs() < 0.01 * b,
            "estimated mean radiance {a} vs table {b}"
        );
    }
    // The density is not the uniform one: this test can tell them apart.
    let uniform: Vec<f64> = expected
        .iter()
        .map(|_| n as f64 / (bu * bv) as f64)
        .collect();
    assert!(
        chi_square::statistic_against(&counts, &uniform) > 10.0 * chi_square::critical(bu * bv - 1)
    );
}

#[test]
fn environment_emission_rays_follow_the_map_and_a_constant_sky_stays_uniform() {
    let scene = hdr_sky_scene();
    let world = World::build(&scene);
    let lights = Lights::build(&world, &scene, false);
    let light = &lights.lights[lights.environment.unwrap() as usize];
    let Light::Environment(env) = light else {
        panic!()
    };
    let mut rng = SampleRng::from_seed(5);
    for _ in 0..2000 {
        let s = light
            .sample_le(
                &world,
                &scene,
                (Vec3::ZERO, 1.0),
                [rng.next_f64(), rng.next_f64()],
                [rng.next_f64(), rng.next_f64()],
            )
            .unwrap();
        // Photons travel away from the sky direction they came from.
        let from = -s.ray.direction;
        assert!((s.pdf_direction - env.pdf(from)).abs() <= 1e-9 * s.pdf_direction);
        let le = env.le(&scene, from);
        assert!((s.le.r - le.r).abs() <= 1e-9 * le.r.max(1.0));
    }
    // A plain background: no table, uniform density.
    let plain = Scene {
        background: Color::rgb(Vec3::splat(0.5)),
        ..Scene::default()
    };
    let world = World::build(&plain);
    let lights = Lights::build(&world, &plain, false);
    let Light::Environment(env) = &lights.lights[lights.environment.unwrap() as usize] else {
        panic!()
    };
    assert!(env.map.is_none());
    assert_eq!(env.pdf(Vec3::Y), crate::warp::UNIFORM_SPHERE_PDF);
}
