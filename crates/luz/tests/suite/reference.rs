//! Renders of the shared test scenes against POV-Ray 3.7's reference images,
//! by NVIDIA's FLIP (LDR, default viewing conditions): mean FLIP ≤ 0.05, the
//! bound the issue sets (POV-Ray against itself with AA on and off: 0.005 to
//! 0.077). A heat map of the difference is written next to the render on failure.

use std::path::Path;

use crate::common::{povray_binary, povray_includes, run, scratch, shared_or_skip, stderr};

fn check(scene: &str, reference: &str, extra: &[&str], bound: f32) {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    if scene == "letters" && povray_includes().is_none() {
        return; // letters.pov includes shapes.inc
    }
    let dir = scratch(&format!("reference-{reference}"));
    let out = dir.join(format!("{reference}.luz.png"));
    let scene_path = shared.join("scenes").join(format!("{scene}.pov"));
    let mut args = vec![
        "render",
        scene_path.to_str().unwrap(),
        "--width",
        "320",
        "--height",
        "240",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "luz failed on {scene}: {}", stderr(&o));
    let reference_img =
        luz_image::read_png(shared.join("reference").join(format!("{reference}.png"))).unwrap();
    let test_img = luz_image::read_png(&out).unwrap();
    let flip = luz_image::compute_flip(
        &reference_img,
        &test_img,
        luz_image::DEFAULT_PIXELS_PER_DEGREE,
    )
    .unwrap();
    if flip.mean > bound {
        let heat = luz_image::flip_to_heatmap(&flip.error_map);
        let p = dir.join(format!("{reference}.flip.png"));
        luz_image::write_png_rgb8(&p, heat.width, heat.height, heat.as_bytes()).unwrap();
        panic!(
            "{scene}: mean FLIP {:.4} > {bound} against {reference}.png (heat map: {})",
            flip.mean,
            p.display()
        );
    }
    eprintln!("{scene} vs {reference}: mean FLIP {:.4}", flip.mean);
}

#[test]
fn letters_matches_povray() {
    check("letters", "letters.povray", &[], 0.05);
}

#[test]
fn whitted_matches_povray() {
    check("whitted", "whitted.povray", &[], 0.05);
}

#[test]
fn soft_shadows_match_povray() {
    check("soft_shadows", "soft_shadows.povray", &[], 0.05);
}

#[test]
fn soft_shadows_antialiased_match_povray() {
    check(
        "soft_shadows",
        "soft_shadows.povray.aa",
        &["--antialias", "0.3", "--aa-method", "2", "--aa-depth", "3"],
        0.05,
    );
}

#[test]
fn letters_antialiased_matches_povray() {
    check(
        "letters",
        "letters.povray.aa",
        &["--antialias", "0.3", "--aa-method", "2", "--aa-depth", "3"],
        0.05,
    );
}

#[test]
fn whitted_antialiased_matches_povray() {
    check(
        "whitted",
        "whitted.povray.aa",
        &["--antialias", "0.3", "--aa-method", "2", "--aa-depth", "3"],
        0.05,
    );
}

#[test]
fn same_image_on_one_and_two_threads() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("threads");
    // whitted.pov, and soft_shadows.pov for the jittered area light's random numbers.
    for (name, aa) in [
        ("whitted", None),
        ("whitted", Some("1")),
        ("whitted", Some("2")),
        ("soft_shadows", None),
        ("soft_shadows", Some("2")),
    ] {
        let scene = shared.join(format!("scenes/{name}.pov"));
        let mut files = Vec::new();
        for threads in ["1", "2", "3"] {
            let out = dir.join(format!("{name}-t{threads}-{}.png", aa.unwrap_or("none")));
            let mut args = vec![
                "render",
                scene.to_str().unwrap(),
                "--width",
                "160",
                "--height",
                "120",
                "--threads",
                threads,
                "--output",
                out.to_str().unwrap(),
                "--quiet",
            ];
            if let Some(m) = aa {
                args.extend_from_slice(&["--antialias", "0.3", "--aa-method", m]);
            }
            let o = run(&args);
            assert!(o.status.success(), "{}", stderr(&o));
            files.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(
            files[0], files[1],
            "{name}: 1 and 2 threads differ (aa {aa:?})"
        );
        assert_eq!(
            files[0], files[2],
            "{name}: 1 and 3 threads differ (aa {aa:?})"
        );
    }
}

/// POV-Ray's noise patterns, turbulence and wave forms (flat, unlit planes: the
/// pattern and colour map alone) and normal perturbations (on a lit, transformed
/// sphere), rendered by POV-Ray 3.7 in the same run. luz generates
/// POV-Ray's noise tables, so most are identical (FLIP 0.0000); wood with turbulence
/// and agate differ in a few pixels (0.003 and 0.001 measured), a turbulent checker
/// at a few cell edges (0.03).
#[test]
fn noise_patterns_and_normals_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-patterns");
    let map = "color_map { [0 rgb <0,0,0>] [0.5 rgb <1,0.5,0>] [1 rgb <1,1,1>] }";
    let cases: &[(&str, f32)] = &[
        ("bozo", 0.01),
        ("spotted turbulence 0.5", 0.01),
        ("dents", 0.01),
        ("granite", 0.01),
        ("granite noise_generator 1", 0.01),
        ("marble turbulence 0.8", 0.01),
        (
            "wood turbulence <0.2, 0.05, 0> octaves 3 lambda 2.5 omega 0.7",
            0.01,
        ),
        ("agate agate_turb 0.3", 0.01),
        ("wrinkles", 0.01),
        ("leopard", 0.01),
        ("onion poly_wave 2", 0.01),
        ("radial frequency 3", 0.01),
        ("spherical", 0.01),
        ("cylindrical sine_wave", 0.01),
        ("planar scallop_wave", 0.01),
        ("boxed cubic_wave", 0.01),
        ("gradient x triangle_wave frequency 3", 0.01),
        ("ripples frequency 3 phase 0.2", 0.01),
        ("waves frequency 2", 0.01),
        ("spiral1 4 turbulence 0.2", 0.01),
        ("spiral2 5", 0.01),
        ("bozo frequency 1.3 phase 0.1", 0.01),
    ];
    let pigments = cases.iter().map(|(pattern, bound)| {
        (
            format!(
                "camera {{ orthographic location <0,0,-5> look_at 0 right 4*x up 3*y }}\n\
                 plane {{ z, 0 pigment {{ {pattern} {map} scale 0.7 rotate <10, 20, 5> translate <0.3, 0.2, 0> }} \
                 finish {{ ambient 1 diffuse 0 }} }}\n"
            ),
            pattern.to_string(),
            *bound,
        )
    });
    // Normals on a lit, transformed sphere.
    let normals = [
        "bumps 0.5 scale 0.3",
        "bumps 1.0 scale 0.2 turbulence 0.3 rotate <30, 40, 10>",
        "dents 0.8 scale 0.3",
        "wrinkles 0.7 scale 0.4",
        "granite 0.4 scale 0.8 accuracy 0.05",
        "marble 0.6 turbulence 0.5 scale 0.5",
        "gradient x 0.5 scale 0.3",
        "leopard 0.5 scale 0.1",
        "ripples 0.5 scale 0.3",
        "waves 0.6 frequency 2 scale 0.4",
        "spiral1 3 0.5",
    ]
    .map(|n| {
        (
            format!(
                "camera {{ location <0,0,-4> look_at 0 angle 40 }}\n\
                 light_source {{ <-5, 6, -8> color rgb 1 }}\n\
                 sphere {{ 0, 1 pigment {{ rgb <0.8, 0.7, 0.5> }} normal {{ {n} }} \
                 finish {{ ambient 0.1 diffuse 0.8 phong 0.5 }} scale <1.2, 0.8, 1> rotate 30*y }}\n"
            ),
            format!("normal {{ {n} }}"),
            0.01f32,
        )
    });
    // Whole little scenes: a transformed box with a pigment and a normal given on the
    // object, a bumpy plane seen from below, a rippled mirror (measured 0.004, 0.0000
    // and 0.045: the mirror's ripples alias near the horizon).
    let scenes = [
        (
            "camera { location <0,2,-5> look_at <0,0.5,0> angle 45 }\n\
             light_source { <-5, 8, -6> color rgb 1 }\n\
             box { -1,1 rotate y*30 translate y pigment { checker rgb 1 rgb <1,0,0> scale 0.5 } \
             normal { bumps 0.6 scale .2 } finish { phong 0.5 } }\n",
            "transformed box, pigment and normal on the object",
            0.01f32,
        ),
        (
            "camera { location <0,-2,-5> look_at <0,0,0> angle 50 }\n\
             light_source { <-3, -6, -4> color rgb 1 }\n\
             plane { y,0 pigment { rgb 0.8 } normal { gradient x, 2 scale 0.5 } finish { phong 0.6 } }\n",
            "bumpy plane seen from below",
            0.01,
        ),
        (
            "camera { location <0,0.5,-5> look_at <0,0.3,0> angle 50 }\n\
             light_source { <-3, 6, -4> color rgb 1 }\n\
             sky_sphere { pigment { gradient y color_map { [0 rgb <0.2,0.3,0.8>] [1 rgb 1] } } }\n\
             plane { y,0 pigment { rgb 0.1 } finish { reflection 1 } normal { ripples 1 scale .3 } }\n\
             sphere { <0,1,3>, 1 pigment { rgb <1,0.3,0.2> } }\n",
            "rippled mirror",
            0.07,
        ),
    ]
    .map(|(body, name, bound)| (body.to_string(), name.to_string(), bound));
    for (i, (body, pattern, bound)) in pigments.chain(normals).chain(scenes).enumerate() {
        let (pattern, bound) = (&pattern, &bound);
        let scene = dir.join(format!("p{i}.pov"));
        std::fs::write(
            &scene,
            format!("#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\n{body}"),
        )
        .unwrap();
        let pov_out = dir.join(format!("p{i}.pov.png"));
        let o = std::process::Command::new(&povray)
            .current_dir(&dir)
            .args([
                &format!("+Ip{i}.pov"),
                &format!("+O{}", pov_out.display()),
                "+W96",
                "+H72",
                "-A",
                "-D",
                "-V",
                "+WT1",
            ])
            .output()
            .expect("povray runs");
        assert!(
            pov_out.is_file(),
            "povray failed on {pattern}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let luz_out = dir.join(format!("p{i}.luz.png"));
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "96",
            "--height",
            "72",
            "--output",
            luz_out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(
            o.status.success(),
            "luz failed on {pattern}: {}",
            stderr(&o)
        );
        let a = luz_image::read_png(&pov_out).unwrap();
        let b = luz_image::read_png(&luz_out).unwrap();
        let flip = luz_image::compute_flip(&a, &b, luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap();
        eprintln!("{pattern}: mean FLIP {:.4}", flip.mean);
        assert!(
            flip.mean <= *bound,
            "{pattern}: mean FLIP {:.4} > {bound}",
            flip.mean
        );
    }
}

/// Mean FLIP between POV-Ray's and luz's renders of `body` (a 3.7 scene with
/// `assumed_gamma 1`) at 96 × 72, both made now in `dir`.
fn flip_against_povray(povray: &Path, dir: &Path, name: &str, body: &str) -> f32 {
    let scene = dir.join(format!("{name}.pov"));
    std::fs::write(
        &scene,
        format!("#version 3.7;\nglobal_settings {{ assumed_gamma 1.0 }}\n{body}"),
    )
    .unwrap();
    let pov_out = dir.join(format!("{name}.pov.png"));
    let o = std::process::Command::new(povray)
        .current_dir(dir)
        .args([
            &format!("+I{name}.pov"),
            &format!("+O{}", pov_out.display()),
            "+W96",
            "+H72",
            "-A",
            "-D",
            "-V",
            "+WT1",
        ])
        .output()
        .expect("povray runs");
    assert!(
        pov_out.is_file(),
        "povray failed on {name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let luz_out = dir.join(format!("{name}.luz.png"));
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "96",
        "--height",
        "72",
        "--output",
        luz_out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "luz failed on {name}: {}", stderr(&o));
    let a = luz_image::read_png(&pov_out).unwrap();
    let b = luz_image::read_png(&luz_out).unwrap();
    let flip = luz_image::compute_flip(&a, &b, luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap();
    eprintln!("{name}: mean FLIP {:.4}", flip.mean);
    flip.mean
}

/// Light through glass and unions as POV-Ray computes it, against POV-Ray 3.7 in
/// the same run: an interior's `fade_distance`/`fade_power` darkens the shadow by
/// the chord the light travels inside, `caustics` (kept by POV-Ray's parser as
/// the exponent 45·C) brightens its centre, and `no_shadow` on an object inside a
/// union is its own. Measured 0.0000 for each; before, the shadow through the
/// fading sphere was missing and the union's child cast its shadow.
#[test]
fn shadows_through_fading_glass_and_union_children_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-shadows");
    let glass = |caustics: f64, fade: f64| {
        format!(
            "camera {{ location <0, 10, 0> look_at 0 angle 30 }}\n\
             light_source {{ <0, 50, 0> rgb 1 }}\n\
             plane {{ y, 0 pigment {{ rgb 1 }} finish {{ ambient 0 diffuse 1 }} }}\n\
             sphere {{ <1, 2.2, 0>, 2 pigment {{ rgbf <1, 0.9, 0.8, 0.95> }} finish {{ ambient 0 diffuse 0 }}\n\
               interior {{ ior 1.0 fade_distance {fade} fade_power 2 caustics {caustics} }} no_image }}\n"
        )
    };
    let cases = [
        ("fade", glass(0.0, 2.0)),
        ("caustics", glass(2.0, 0.0)),
        ("fade_and_caustics", glass(1.0, 1.5)),
        (
            "union_no_shadow",
            "camera { location <0, 3, -6> look_at <0, 0.5, 0> angle 45 }\n\
             light_source { <-4, 8, -3> rgb 1 }\n\
             union {\n\
               sphere { <0, 1.2, 0>, 0.8 pigment { rgb <1, 0.2, 0.1> } no_shadow }\n\
               box { <-2, 0, -2>, <2, 0.2, 2> pigment { rgb 0.8 } }\n\
             }\n"
            .to_string(),
        ),
    ];
    for (name, body) in &cases {
        let f = flip_against_povray(&povray, &dir, name, body);
        assert!(f <= 0.01, "{name}: mean FLIP {f:.4}");
    }
}

/// `image_map` as POV-Ray maps it, against POV-Ray 3.7 in the same run: a PNG
/// (written here) on a plane (planar, repeated, bilinear) and as a sky sphere
/// (spherical), sRGB-decoded for the linear working space.
#[test]
fn image_maps_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-image-map");
    let (w, h) = (16usize, 8usize);
    let mut px = Vec::new();
    for y in 0..h {
        for x in 0..w {
            px.extend_from_slice(&[
                (x * 16) as u8,
                (y * 32) as u8,
                if (x + y) % 2 == 0 { 200 } else { 40 },
                255,
            ]);
        }
    }
    luz_image::write_png_rgba8(dir.join("map.png"), w, h, &px).unwrap();
    let cases = [
        (
            "planar",
            "camera { location <0, 0, -3> look_at 0 angle 50 }\n\
             plane { z, 0 pigment { image_map { png \"map.png\" interpolate 2 } scale 0.8 translate <-0.3, -0.2, 0> }\n\
               finish { ambient 1 diffuse 0 } }\n",
        ),
        (
            "planar_once_nearest",
            "camera { location <0, 0, -3> look_at 0 angle 50 }\n\
             plane { z, 0 pigment { image_map { png \"map.png\" once } scale 1.5 translate <-0.7, -0.7, 0> }\n\
               finish { ambient 1 diffuse 0 } }\n",
        ),
        (
            "spherical_sky",
            "camera { location 0 look_at <1, 0.3, 0.4> angle 90 }\n\
             sky_sphere { pigment { image_map { png \"map.png\" map_type 1 } } }\n",
        ),
    ];
    for (name, body) in cases {
        let f = flip_against_povray(&povray, &dir, name, body);
        assert!(f <= 0.02, "{name}: mean FLIP {f:.4}");
    }
}
