//! Renders of the shared test scenes against POV-Ray 3.7's reference images,
//! by NVIDIA's FLIP (LDR, default viewing conditions): mean FLIP ≤ 0.05, the
//! bound the issue sets (POV-Ray against itself with AA on and off: 0.005 to
//! 0.077). A heat map of the difference is written next to the render on failure.

use std::path::Path;

use crate::common::{
    povray_binary, povray_includes, povray_scenes, run, scratch, shared_or_skip, stderr,
};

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

/// Render `scene` (run in `folder`) by POV-Ray and by luz at 320 × 240 into
/// `dir` as NAME.pov.png and NAME.luz.png; the mean FLIP between them.
fn flip_povray_and_luz_320(
    povray: &Path,
    includes: &Path,
    folder: &Path,
    scene: &Path,
    dir: &Path,
    name: &str,
    povray_extra: &[&str],
) -> f32 {
    let pov_out = dir.join(format!("{name}.pov.png"));
    let mut args = vec![
        format!("+I{}", scene.display()),
        format!("+O{}", pov_out.display()),
        format!("+L{}", includes.display()),
        "+W320".into(),
        "+H240".into(),
        "-D".into(),
        "-V".into(),
    ];
    args.extend(povray_extra.iter().map(|a| a.to_string()));
    let o = std::process::Command::new(povray)
        .current_dir(folder)
        .args(&args)
        .output()
        .expect("povray runs");
    assert!(
        pov_out.is_file(),
        "povray failed on {}: {}",
        scene.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let luz_out = dir.join(format!("{name}.luz.png"));
    let o = crate::common::luz()
        .current_dir(folder)
        .args([
            "render",
            scene.to_str().unwrap(),
            "--width",
            "320",
            "--height",
            "240",
            "--include-path",
            includes.to_str().unwrap(),
            "--output",
            luz_out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "luz failed on {}: {}",
        scene.display(),
        stderr(&o)
    );
    flip_pngs(&pov_out, &luz_out).mean
}

/// POV-Ray's sample scenes `rels` (under its scenes folder, each rendered in
/// its own folder) by POV-Ray and by luz in the same run, 320 × 240 without
/// antialiasing: every mean FLIP at most `bound`.
fn povray_samples_match(
    povray: &Path,
    scenes: &Path,
    includes: &Path,
    scratch_name: &str,
    rels: &[&str],
    bound: f32,
) {
    let dir = scratch(scratch_name);
    let mut worst = Vec::new();
    for rel in rels {
        let file = scenes.join(rel);
        let name = file.file_stem().unwrap().to_str().unwrap();
        let flip = flip_povray_and_luz_320(
            povray,
            includes,
            file.parent().unwrap(),
            &file,
            &dir,
            name,
            &["-A"],
        );
        eprintln!("{name}: mean FLIP {flip:.4}");
        if flip > bound {
            worst.push(format!("{name}: {flip:.4}"));
        }
    }
    assert!(worst.is_empty(), "mean FLIP over {bound}: {worst:?}");
}

/// POV-Ray's `photons { }` in the classic method: a glass sphere's refracted
/// caustic and a gold ring's reflected one, with the full shadow POV-Ray gives
/// a photon target (measured 0.031; 0.105 without photons).
#[test]
fn caustics_match_povray() {
    check("caustics", "caustics.povray", &[], 0.05);
}

#[test]
fn caustics_antialiased_match_povray() {
    check(
        "caustics",
        "caustics.povray.aa",
        &["--antialias", "0.3", "--aa-method", "2", "--aa-depth", "3"],
        0.05,
    );
}

/// POV-Ray's `media { }`: a spotlight's shafts through a slatted window in a
/// hollow box of scattering medium (measured 0.000 with POV-Ray 3.7's method-3
/// weighting, 0.002 with 3.8's; 0.147 without media).
#[test]
fn godrays_match_povray() {
    check("godrays", "godrays.povray", &[], 0.05);
}

#[test]
fn godrays_antialiased_match_povray() {
    check(
        "godrays",
        "godrays.povray.aa",
        &["--antialias", "0.3", "--aa-method", "2", "--aa-depth", "3"],
        0.05,
    );
}

/// POV-Ray's media sample scenes whose other features luz has, rendered by
/// POV-Ray in the same run (320 × 240, no antialiasing): mean FLIP ≤ 0.06
/// (measured with POV-Ray 3.7's method-3 weighting: galaxy, media3, media4,
/// media5 and micro 0.000, hollow2 and hollow3 0.004, media1 0.029; hollow1,
/// fog on a 40,000-bright light's rays, 0.034). media2 waits for `prism`.
#[test]
fn povrays_media_scenes_match_povray() {
    let (Some(povray), Some(scenes), Some(includes)) =
        (povray_binary(), povray_scenes(), povray_includes())
    else {
        return;
    };
    povray_samples_match(
        &povray,
        &scenes,
        &includes,
        "povray-media-scenes",
        &[
            "interior/media/galaxy.pov",
            "interior/media/hollow1.pov",
            "interior/media/hollow2.pov",
            "interior/media/hollow3.pov",
            "interior/media/media1.pov",
            "interior/media/media3.pov",
            "interior/media/media4.pov",
            "interior/media/media5.pov",
            "interior/media/micro.pov",
        ],
        0.06,
    );
}

/// POV-Ray's sample scenes of blended and mapped normals: `normal_map`
/// (normmap 0.007, var_refl's declared water normal 0.012), `slope_map`
/// (slopemap 0.000; fractals1 0.043 and fractals2 0.030, fractal normals
/// through slope maps, their differences single pixels of the fractals'
/// detail), `average` of normals with `number_of_waves 1` (normavg 0.000).
#[test]
fn povrays_mapped_normal_scenes_match_povray() {
    let (Some(povray), Some(scenes), Some(includes)) =
        (povray_binary(), povray_scenes(), povray_includes())
    else {
        return;
    };
    povray_samples_match(
        &povray,
        &scenes,
        &includes,
        "povray-mapped-normal-scenes",
        &[
            "textures/normals/normmap.pov",
            "textures/normals/slopemap.pov",
            "textures/normals/normavg.pov",
            "textures/finishes/var_refl.pov",
            "textures/patterns/fractals1.pov",
            "textures/patterns/fractals2.pov",
        ],
        0.05,
    );
}

/// Mapped and blended normals against POV-Ray in the same run (each
/// measured 0.0000 at 320 × 240): a checker, a hexagon and an object pattern
/// of normals, a declared normal_map of a declared normal, a normal given to
/// an object after its texture (its top layer's normal changed); an average
/// of a declared slope-mapped normal, bumps and a nested normal_map, entries'
/// bump_size, `#default` normal read by `normal { }`, slope_map with a wave
/// form, turbulence around a normal_map; the scene's noise_generator in a
/// normal_map's entries and a pigment_pattern normal's pigment (0.076 before).
#[test]
fn mapped_normals_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("mapped-normals-povray");
    let cases = [
        (
            "lists_and_maps",
            "camera { location <0, 6, -9> look_at <0, 0, 0> angle 50 }\n\
             light_source { <-5, 10, -10> rgb 1 }\n\
             #declare N1 = normal { bumps 0.8 scale 0.15 }\n\
             #declare M = normal_map { [0.2 N1] [0.8 gradient x, 3 scale 0.3] }\n\
             plane { y, 0 pigment { rgb 0.8 } finish { phong 0.6 }\n\
               normal { checker normal { N1 } normal { ripples 1 scale 0.4 } scale 1.5 } }\n\
             sphere { <-2.5, 1, 0>, 1 pigment { rgb <1, 0.8, 0.6> } finish { phong 0.8 }\n\
               normal { object { box { <-1, -0.2, -1>, <1, 0.2, 1> } normal { wrinkles 1 scale 0.2 } normal { granite 0.5 scale 0.5 } } translate <-2.5, 1, 0> } }\n\
             sphere { <0, 1, 0>, 1 pigment { rgb <0.6, 0.8, 1> } finish { phong 0.8 }\n\
               texture { pigment { rgb <0.6, 0.8, 1> } normal { bumps 0.8 scale 0.2 } finish { phong 0.8 } } scale <1, 1, 1> normal { bump_size 3 } }\n\
             sphere { <2.5, 1, 0>, 1 pigment { rgb 1 } finish { phong 0.8 }\n\
               normal { hexagon normal { bumps 1 scale 0.1 } normal { dents 1 scale 0.2 } normal { gradient y, 2 scale 0.2 } scale 0.3 rotate x*90 } }\n\
             box { <-3.5, 0, -3>, <3.5, 0.3, -2> pigment { rgb 0.9 } finish { phong 0.5 }\n\
               normal { spotted normal_map { M } scale 0.5 } }\n",
        ),
        (
            "averages_and_slopes",
            "camera { location <0, 6, -9> look_at <0, 0.5, 0> angle 50 }\n\
             light_source { <-5, 10, -10> rgb 1 }\n\
             #default { normal { granite 0.3 scale 2 } finish { phong 0.5 } }\n\
             #declare W = normal { wood slope_map { [0 <0, 1>] [0.4 <1, 0>] [0.4 <0.5, 0>] [1 <0, -1>] } turbulence 0.2 scale 0.3 accuracy 0.01 }\n\
             plane { y, 0 pigment { rgb 0.8 } normal { W bump_size 2 rotate y*30 } }\n\
             sphere { <-2.5, 1, 0>, 1 pigment { rgb <1, 0.8, 0.6> }\n\
               normal { average normal_map { [2 W] [1 bumps bump_size 1 scale 0.1] [gradient y sine_wave frequency 4 bump_size 1.5 normal_map { [0 dents 2 scale 0.2] [1 quilted 1 scale 0.2] }] } rotate z*20 scale 1.2 } }\n\
             sphere { <0, 1, 0>, 1 pigment { rgb <0.6, 0.8, 1> } normal { } scale 1.1 translate y*0.1 }\n\
             sphere { <2.5, 1, 0>, 1 pigment { rgb 1 }\n\
               normal { leopard scale 0.2 slope_map { [0 <0, 0>] [0.5 <1, 2>] [1 <0, 0>] } triangle_wave frequency 2 } translate x*0.2 }\n\
             box { <-3.5, 0, -3>, <3.5, 0.3, -2> pigment { rgb 0.9 }\n\
               texture { pigment { rgb 0.9 } normal { marble normal_map { [0.3 crackle 1 scale 0.2] [0.9 waves 1 frequency 3 scale 0.5] } turbulence 0.5 scale 0.8 } } rotate y*5 }\n",
        ),
        (
            "scene_noise_generator",
            "global_settings { noise_generator 1 }\n\
             camera { location <0, 2, -5> look_at <0, 0.5, 0> angle 50 }\n\
             light_source { <-5, 10, -10> rgb 1 }\n\
             sphere { <-1.2, 1, 0>, 1 pigment { rgb 1 } normal { pigment_pattern { bozo scale 0.2 } 1 } }\n\
             sphere { <1.2, 1, 0>, 1 pigment { rgb 1 } normal { bozo normal_map { [0.3 granite 1 scale 0.5] [0.7 bozo 1 scale 0.1] } scale 0.3 } }\n",
        ),
    ];
    for (name, body) in cases {
        let f = flip_against_povray(&povray, &dir, name, body);
        eprintln!("{name}: mean FLIP {f:.4}");
        assert!(f < 0.02, "{name}: mean FLIP {f}");
    }
}

/// Patterned media as POV-Ray 3.7 samples them, against POV-Ray in the same
/// run: a scattering cloud layer whose light is dimmed by the cloud on its way
/// in (a shadow ray's media sampled at method 3's points, POV-Ray's
/// `mediasky.pov` in small; measured 0.0000, 0.273 with the shadow ray's depth
/// taken at midpoints), and an emitting medium given after its object's
/// transforms, which do not move its density (0.0000; 0.027 when they did).
#[test]
fn patterned_media_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterned-media-povray");
    let cases = [
        (
            "cloud_layer",
            "camera { location <-5, 1, -25> look_at <0, 1000, 0> angle 90 }\n\
             light_source { vrotate(z, <-12, 8, 0>) * 1000000, rgb 2 }\n\
             box { <-50000, 1000, -50000>, <50000, 1300, 50000> hollow pigment { rgbf 1 }\n\
               interior { media { method 3 aa_threshold 0.1 aa_level 3 samples 4 intervals 1\n\
                 scattering { 2, rgb 0.0075 extinction 1 }\n\
                 density { wrinkles scale <5, 2, 2> * 200 warp { turbulence 2 }\n\
                   color_map { [0 rgb 1] [0.5 rgb 0.85] [0.55 rgb 0.035] [1 rgb 0.035] } } } } }\n",
        ),
        (
            "interior_after_transforms",
            "camera { location <0, 1, -6> look_at <0, 1, 0> }\n\
             light_source { <4, 12, -3> rgb 2 }\n\
             plane { y, 0 pigment { rgb 0.6 } }\n\
             sphere { 0, 1.2 hollow pigment { rgbt 1 } scale <1.5, 1, 1> translate <0.4, 1.1, 0>\n\
               interior { media { samples 6 emission rgb <1, 0.6, 0.3>\n\
                 density { granite scale 0.5 color_map { [0 rgb 0] [0.6 rgb 0] [0.7 rgb 1] [1 rgb 1] } } } } }\n",
        ),
    ];
    for (name, body) in cases {
        let f = flip_against_povray(&povray, &dir, name, body);
        assert!(f <= 0.01, "{name}: mean FLIP {f:.4}");
    }
}

/// POV-Ray's media photons (`photons { media 100, 2 }`): a spotlight's beam
/// enters a scattering box (the photon target, which then shadows the
/// direct light in it) and is turned by a mirror inside, so that the beam
/// beyond the mirror is lit by media photons alone; against POV-Ray in the
/// same run (measured 0.034; 0.183 without media photons). Both store the
/// same photons: 548 and 14,237 in media by POV-Ray, 544 and 14,185 by luz.
#[test]
fn media_photons_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("media-photons-povray");
    let body = "global_settings { photons { count 20000 media 100, 2 } }\n\
        camera { location <0, 9, -6> look_at <0, 0, 0> angle 45 }\n\
        light_source { <0, 12, -8> rgb 0.3 photons { refraction off reflection off } media_interaction off }\n\
        light_source { <-40, 0.5, 0> rgb <1.5, 1.2, 1> spotlight radius 1 falloff 1.5 point_at <0, 0.5, 0>\n\
          photons { reflection on refraction on } }\n\
        plane { y, 0 pigment { checker rgb 0.8 rgb 0.3 } }\n\
        box { <-4, -0.1, -3>, <4, 1.5, 3> hollow pigment { rgbf 1 }\n\
          interior { media { scattering { 1, rgb 0.5 extinction 0 } method 3 intervals 1 samples 4 } }\n\
          photons { target } }\n\
        box { <-0.1, 0, -1>, <0, 1.2, 1> texture { pigment { rgb 1 } finish { ambient 0 diffuse 0 reflection 1 } }\n\
          rotate y * 60 translate <2, 0, 0> }\n";
    let f = flip_against_povray(&povray, &dir, "mirror_in_a_medium", body);
    assert!(f <= 0.05, "mean FLIP {f:.4}");
}

/// POV-Ray's photon sample scenes whose objects luz has, rendered by POV-Ray
/// in the same run (320 × 240, no antialiasing): mean FLIP ≤ 0.06 (measured
/// phot_met_glass 0.008, glasses/glass 0.040).
#[test]
fn povrays_photon_scenes_match_povray() {
    let (Some(povray), Some(scenes), Some(includes)) =
        (povray_binary(), povray_scenes(), povray_includes())
    else {
        return;
    };
    povray_samples_match(
        &povray,
        &scenes,
        &includes,
        "povray-photon-scenes",
        &["lights/phot_met_glass.pov", "incdemo/glasses/glass.pov"],
        0.06,
    );
}

/// POV-Ray's `radiosity { }` (the irradiance cache) in the classic method: the
/// room whose ceiling is lit only by interreflection, as POV-Ray renders it
/// (measured 0.017; POV-Ray's own renders differ by its random jitter).
#[test]
fn radiosity_room_matches_povray() {
    check("radiosity_room", "radiosity_room.povray", &[], 0.05);
}

#[test]
fn radiosity_room_antialiased_matches_povray() {
    check(
        "radiosity_room",
        "radiosity_room.povray.aa",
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
        // The radiosity cache: its pretrace blocks do not follow the threads.
        ("radiosity_room", None),
        // POV-Ray's photons: shot in fixed chunks, joined in order.
        ("caustics", None),
        // Media: method 3 without jitter; jittered samples follow the pixel's stream.
        ("godrays", None),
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
/// at a few cell edges (0.03). `cells` and `crackle` use POV-Ray's table of
/// pattern random numbers (MT19937's) placed by its hash.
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
        // Perlin's noise (generator 3) on POV-Ray's own generated tables.
        ("bozo noise_generator 3", 0.01),
        ("wrinkles noise_generator 3", 0.01),
        ("agate noise_generator 3", 0.01),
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
        ("cells", 0.01),
        ("crackle", 0.01),
        ("crackle form <1, 0, 0> metric 1 offset 0.1", 0.01),
        ("crackle solid turbulence 0.3", 0.01),
        ("quilted control0 0.2 control1 0.7", 0.01),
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
        "crackle 0.7 scale 0.3",
        "crackle 0.6 form <1, -1, 0> metric 1 scale 0.4",
        "cells 0.5 scale 0.2",
        "quilted 0.8 control0 0.3 control1 0.9 scale 0.25",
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
        let mean = flip_against_povray(&povray, &dir, &format!("p{i}"), &body);
        eprintln!("{pattern}: mean FLIP {mean:.4}");
        assert!(mean <= bound, "{pattern}: mean FLIP {mean:.4} > {bound}");
    }
}

/// FLIP between two PNG files.
fn flip_pngs(a: impl AsRef<Path>, b: impl AsRef<Path>) -> luz_image::FlipResult {
    let a = luz_image::read_png(a.as_ref()).unwrap();
    let b = luz_image::read_png(b.as_ref()).unwrap();
    luz_image::compute_flip(&a, &b, luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap()
}

/// Mean FLIP between POV-Ray's and luz's renders of `body` (a 3.7 scene with
/// `assumed_gamma 1`) at 96 × 72, both made now in `dir`.
pub(crate) fn flip_against_povray(povray: &Path, dir: &Path, name: &str, body: &str) -> f32 {
    flip_against_povray_of(povray, dir, name, body, body)
}

/// [`flip_against_povray`] where POV-Ray renders `pov_body`, its own way of
/// making what luz renders from `body` (for objects POV-Ray 3.7 lacks).
pub(crate) fn flip_against_povray_of(
    povray: &Path,
    dir: &Path,
    name: &str,
    body: &str,
    pov_body: &str,
) -> f32 {
    let head = "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n";
    let scene = dir.join(format!("{name}.pov"));
    std::fs::write(&scene, format!("{head}{body}")).unwrap();
    let pov_scene = if pov_body == body {
        format!("{name}.pov")
    } else {
        std::fs::write(
            dir.join(format!("{name}.povray.pov")),
            format!("{head}{pov_body}"),
        )
        .unwrap();
        format!("{name}.povray.pov")
    };
    let pov_out = dir.join(format!("{name}.pov.png"));
    let o = std::process::Command::new(povray)
        .current_dir(dir)
        .args([
            &format!("+I{pov_scene}"),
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
    let flip = flip_pngs(&pov_out, &luz_out);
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

/// Ground fog (`fog_type 2`: dense below `fog_offset`, thinning as
/// `1 / (1 + y²)` above it, `y` in units of `fog_alt`), with transmit, with a
/// constant filtering fog, and seen from inside a solid and a hollow one,
/// against POV-Ray 3.7 in the same run (measured 0.0000 each; before, ground
/// fog was left out, a fog's transmit and filter were mixed by another rule
/// and a camera inside a solid saw fog: 0.23 on the second case).
#[test]
fn ground_fog_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("ground-fog-povray");
    let scene = "camera { location <0, 1.5, -8> look_at <0, 1, 0> }\n\
        light_source { <3, 8, -4> rgb 1 }\n\
        background { rgb <0.2, 0.3, 0.8> }\n\
        plane { y, 0 pigment { checker rgb 0.9, rgb 0.2 } }\n\
        sphere { <0, 1, 2>, 1 pigment { rgb <1, 0.3, 0.2> } }\n";
    let cases = [
        (
            "ground",
            "fog { fog_type 2 distance 6 fog_offset 0.5 fog_alt 0.4 color rgb <0.8, 0.8, 0.9> }",
        ),
        (
            "ground_up",
            "fog { fog_type 2 distance 3 fog_offset 0.2 fog_alt 1 up <0.3, 1, 0> color rgbt <0.9, 0.7, 0.6, 0.3> }",
        ),
        (
            "ground_and_constant",
            "fog { distance 30 rgbf <0.5, 0.6, 0.7, 0.5> } fog { fog_type 2 distance 4 fog_alt 0.5 color rgb 1 }",
        ),
        // A camera inside a solid (the half-space below a plane) sees no fog
        // unless the solid is hollow.
        (
            "in_a_solid",
            "plane { z, 10 pigment { rgb 0.5 } } fog { distance 6 rgb 0.8 }",
        ),
        (
            "in_a_hollow_solid",
            "plane { z, 10 pigment { rgb 0.5 } hollow } fog { distance 6 rgb 0.8 }",
        ),
    ];
    for (name, fog) in cases {
        let f = flip_against_povray(&povray, &dir, name, &format!("{scene}{fog}\n"));
        assert!(f <= 0.01, "{name}: mean FLIP {f:.4}");
    }
}

/// POV-Ray's own radiosity sample scenes (its `radiosity/` folder), rendered by
/// the classic method with their `radiosity {}` blocks at 320 × 240, against
/// POV-Ray 3.7 rendering them in the same run: mean FLIP at most 0.10 each, the
/// issue's bound (POV-Ray's own renders of these differ from each other by up
/// to 0.06). Measured 0.024 (cornell, rad_def_test) to 0.094 (radiosity3).
#[test]
fn povrays_radiosity_scenes_match_povray() {
    let (Some(povray), Some(scenes), Some(includes)) =
        (povray_binary(), povray_scenes(), povray_includes())
    else {
        return;
    };
    let dir = scratch("povray-radiosity-scenes");
    let mut names: Vec<String> = std::fs::read_dir(scenes.join("radiosity"))
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".pov"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    let mut worst = Vec::new();
    for file in &names {
        let name = file.trim_end_matches(".pov");
        std::fs::copy(scenes.join("radiosity").join(file), dir.join(file)).unwrap();
        let flip =
            flip_povray_and_luz_320(&povray, &includes, &dir, &dir.join(file), &dir, name, &[]);
        eprintln!("{name}: mean FLIP {flip:.4}");
        if flip > 0.10 {
            worst.push(format!("{name}: {flip:.4}"));
        }
    }
    assert!(worst.is_empty(), "mean FLIP over 0.10: {worst:?}");
}

/// Files POV-Ray writes in `dir` for `args` (run there), sorted.
fn povray_in(povray: &Path, dir: &Path, args: &[&str]) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    let o = std::process::Command::new(povray)
        .current_dir(dir)
        .args(args)
        .output()
        .expect("povray runs");
    assert!(
        o.status.success(),
        "povray {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    pngs(dir)
}

fn pngs(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    v.sort();
    v
}

/// luz run in `dir`: the files it writes there.
fn luz_in(dir: &Path, args: &[&str]) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    let o = crate::common::luz()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("luz runs");
    assert!(o.status.success(), "luz {args:?}: {}", stderr(&o));
    pngs(dir)
}

const SPIN: &str = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
    camera { location <0, 2, -5> look_at 0 angle 40 }\n\
    light_source { <-5, 8, -6> rgb 1 }\n\
    box { -1, 1 rotate <0, clock * 90, 20 * frame_number> translate x * clock_delta\n\
      pigment { rgb <1, 0.5, 0.2> } }\n\
    plane { y, -1.5 pigment { checker rgb 1 rgb 0.3 } }\n\
    #if (frame_number > 0 & final_frame < 10) #error \"final_frame\" #end\n";

/// An animation as POV-Ray renders it: `+KFI1 +KFF10` on a scene that uses
/// `clock`, `clock_delta`, `frame_number`, `clock_on` and `final_frame` writes the
/// same ten numbered files as POV-Ray 3.7 (spin01.png ... spin10.png), each frame
/// matching POV-Ray's (FLIP ≤ 0.05; measured 0.0000); the same from an .ini file, and
/// a cyclic subset (`+KC +SF +EF`) gives POV-Ray's frames and clocks.
#[test]
fn animations_write_povrays_frames() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-animation");
    for sub in ["pov", "luz", "ini", "pov-sub", "luz-sub"] {
        let d = dir.join(sub);
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("spin.pov"), SPIN).unwrap();
    }
    let sw = [
        "+Ispin.pov",
        "+W64",
        "+H48",
        "+KFI1",
        "+KFF10",
        "-A",
        "-D",
        "-V",
        "+WT1",
    ];
    let pov = povray_in(&povray, &dir.join("pov"), &sw);
    let expected: Vec<String> = (1..=10).map(|i| format!("spin{i:02}.png")).collect();
    assert_eq!(pov, expected, "POV-Ray's own names");
    let mut luz_args = vec!["render"];
    luz_args.extend_from_slice(&sw);
    luz_args.push("--quiet");
    assert_eq!(luz_in(&dir.join("luz"), &luz_args), pov);
    std::fs::write(
        dir.join("ini/anim.ini"),
        "Input_File_Name=spin.pov\nWidth=64\nHeight=48\nInitial_Frame=1\nFinal_Frame=10\nAntialias=off\n",
    )
    .unwrap();
    assert_eq!(
        luz_in(&dir.join("ini"), &["render", "anim.ini", "--quiet"]),
        pov
    );
    for name in &pov {
        for other in ["luz", "ini"] {
            let f = flip_pngs(dir.join("pov").join(name), dir.join(other).join(name));
            assert!(f.mean <= 0.05, "{other}/{name}: FLIP {:.4}", f.mean);
        }
    }
    // A cyclic animation's subset, and a frame step.
    let sub = [
        "+Ispin.pov",
        "+Oq.png",
        "+W64",
        "+H48",
        "+KFI1",
        "+KFF12",
        "+KC",
        "+SF5",
        "+EF9",
        "-A",
        "-D",
        "-V",
    ];
    let pov = povray_in(&povray, &dir.join("pov-sub"), &sub);
    let mut args = vec!["render"];
    args.extend_from_slice(&sub);
    args.extend_from_slice(&["+STP1", "--quiet"]);
    assert_eq!(luz_in(&dir.join("luz-sub"), &args), pov);
    assert_eq!(pov, ["q05.png", "q06.png", "q07.png", "q08.png", "q09.png"]);
    for name in &pov {
        let f = flip_pngs(
            dir.join("pov-sub").join(name),
            dir.join("luz-sub").join(name),
        );
        assert!(f.mean <= 0.05, "{name}: FLIP {:.4}", f.mean);
    }
}

/// POV-Ray's quickres.ini, found on the library path, with its sections: each picks
/// the size POV-Ray picks. (POV-Ray's own command line cannot name a section with
/// spaces, as all of quickres.ini's have, so POV-Ray reads a copy whose section
/// names have none; luz reads the installed file by its real names.) A partial
/// render (`+SR +ER +SC +EC`) blackens what POV-Ray leaves black; `Declare=`
/// reaches the scene.
#[test]
fn ini_sections_partial_renders_and_declares_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-ini");
    let quickres = std::fs::read_to_string("/usr/share/povray-3.7/ini/quickres.ini")
        .expect("POV-Ray's quickres.ini (Debian povray)");
    let plain = |s: &str| s.replace([' ', ','], "_").replace(':', "x");
    let mut copy = String::new();
    for line in quickres.lines() {
        copy.push_str(&if line.starts_with('[') {
            plain(line)
        } else {
            line.to_string()
        });
        copy.push('\n');
    }
    for (k, section) in ["160x120, No AA", "320x240, AA 0.3", "256x144, 16:9 No AA"]
        .iter()
        .enumerate()
    {
        let d = dir.join(format!("s{k}"));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("pov")).unwrap();
        std::fs::write(d.join("spin.pov"), SPIN).unwrap();
        std::fs::write(d.join("pov/quick.ini"), &copy).unwrap();
        let pov_spec = format!("quick.ini[{}]", plain(section));
        let pov = povray_in(
            &povray,
            &d.join("pov"),
            &["../spin.pov", "+Op.png", &pov_spec, "-D", "-V"],
        );
        let spec = format!("quickres.ini[{section}]");
        let luz = luz_in(
            &d.join("luz"),
            &["render", "../spin.pov", "+Ol.png", &spec, "--quiet"],
        );
        assert_eq!((pov.len(), luz.len()), (1, 1));
        let a = luz_image::read_png(d.join("pov/p.png")).unwrap();
        let b = luz_image::read_png(d.join("luz/l.png")).unwrap();
        assert_eq!((a.width, a.height), (b.width, b.height), "[{section}]");
    }
    assert!(
        crate::common::run(&["render", "x.pov", "quickres.ini[No Such Section]"])
            .status
            .code()
            .is_some_and(|c| c != 0)
    );
    let d = dir.join("part");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(
        d.join("part.pov"),
        SPIN.replace(
            "pigment { rgb <1, 0.5, 0.2> }",
            "pigment { rgb <1, 0.5, 0.2> * Bright }",
        ),
    )
    .unwrap();
    let region = ["+SR0.25", "+ER0.6", "+SC10", "+EC40"];
    let mut pa = vec![
        "+Ipart.pov",
        "+Opart.pov.png",
        "+W64",
        "+H48",
        "-D",
        "-V",
        "Declare=Bright=0.5",
    ];
    pa.extend_from_slice(&region);
    povray_in(&povray, &d, &pa);
    let mut la = vec![
        "render",
        "part.pov",
        "--output",
        "part.luz.png",
        "--width",
        "64",
        "--height",
        "48",
        "--quiet",
        "Declare=Bright=0.5",
    ];
    la.extend_from_slice(&region);
    luz_in(&d, &la);
    let f = flip_pngs(d.join("part.pov.png"), d.join("part.luz.png"));
    assert!(f.mean <= 0.01, "partial render: FLIP {:.4}", f.mean);
}

/// `+FN16` writes a 16-bit PNG, as POV-Ray does, and the two agree (FLIP ≤ 0.05,
/// read at 8 bits; measured 0.0000).
#[test]
fn sixteen_bit_png_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-png16");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("spin.pov"), SPIN).unwrap();
    povray_in(
        &povray,
        &dir,
        &[
            "+Ispin.pov",
            "+Op.png",
            "+W64",
            "+H48",
            "+FN16",
            "-D",
            "-V",
            "+K0.3",
        ],
    );
    luz_in(
        &dir,
        &[
            "render", "spin.pov", "+Ol.png", "+W64", "+H48", "+FN16", "+K0.3", "--quiet",
        ],
    );
    for f in ["p.png", "l.png"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        // IHDR's bit depth: byte 24 of the file.
        assert_eq!(bytes[24], 16, "{f} is not a 16-bit PNG");
    }
    let f = flip_pngs(dir.join("p.png"), dir.join("l.png"));
    assert!(f.mean <= 0.05, "FLIP {:.4}", f.mean);
}

/// `+FN16 +UA`: a 16-bit RGBA PNG as POV-Ray writes it: transparent where camera
/// rays reach the default (transparent) background, partly so through a
/// transmitting sphere, the colour not premultiplied. Against POV-Ray in the same
/// run: FLIP ≤ 0.05 and the alpha equal wherever POV-Ray's is 0 or 1, and within one
/// 8-bit step elsewhere without antialiasing (measured: equal everywhere).
#[test]
fn alpha_png_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-alpha");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("al.pov"),
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
         camera { location <0, 0, -4> look_at 0 angle 40 }\n\
         light_source { <-5, 8, -6> rgb 1 }\n\
         sphere { <-0.7, 0, 0>, 0.6 pigment { rgb <1, 0.5, 0.2> } }\n\
         sphere { <0.7, 0, 0>, 0.6 pigment { rgbt <0.2, 1, 0.2, 0.6> } }\n\
         box { <-2, -1.2, 1>, <2, -0.9, 3> pigment { rgbf <1, 0.8, 0.8, 0.5> } }\n",
    )
    .unwrap();
    povray_in(
        &povray,
        &dir,
        &[
            "+Ial.pov", "+Op.png", "+W64", "+H48", "+FN16", "+UA", "-A", "-D", "-V",
        ],
    );
    luz_in(
        &dir,
        &[
            "render", "al.pov", "+Ol.png", "+W64", "+H48", "+FN16", "+UA", "--quiet",
        ],
    );
    for f in ["p.png", "l.png"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        // IHDR: bit depth 16, colour type 6 (RGBA).
        assert_eq!((bytes[24], bytes[25]), (16, 6), "{f} is not 16-bit RGBA");
    }
    let a = luz_image::read_png_rgba8(dir.join("p.png")).unwrap();
    let b = luz_image::read_png_rgba8(dir.join("l.png")).unwrap();
    let (mut zero_or_one, mut worst) = (0, 0);
    for (pa, pb) in a.pixels.iter().zip(&b.pixels) {
        let d = (i32::from(pa[3]) - i32::from(pb[3])).abs();
        if pa[3] == 0 || pa[3] == 255 {
            zero_or_one += 1;
            assert_eq!(pa[3], pb[3], "alpha differs where POV-Ray's is 0 or 1");
        }
        worst = worst.max(d);
    }
    assert!(zero_or_one > a.pixels.len() / 2);
    assert!(worst <= 1, "alpha differs by {worst} steps");
    let rgb = |i: &luz_image::Rgba8Image| {
        let mut o = luz_image::Rgb8Image::new(i.width, i.height);
        for (d, s) in o.pixels.iter_mut().zip(&i.pixels) {
            *d = [s[0], s[1], s[2]];
        }
        o
    };
    let f =
        luz_image::compute_flip(&rgb(&a), &rgb(&b), luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap();
    assert!(f.mean <= 0.05, "FLIP {:.4}", f.mean);
}

/// POV-Ray's own sample scenes that luz rendered wrongly without a word, against
/// POV-Ray 3.7 in the same run at 160 × 120: incdemo/woods/woods1.pov (no_shadow on
/// a union's children; measured 0.000) and interior/crystal.pov (shadows through
/// fading glass with faked caustics; measured 0.031). Needs Debian's povray-examples.
#[test]
fn woods1_and_crystal_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let Some(inc) = povray_includes() else {
        return;
    };
    let scenes = std::path::PathBuf::from("/usr/share/povray-3.7/scenes");
    if !scenes.is_dir() {
        assert!(
            std::env::var_os("CI").is_none(),
            "povray-examples is missing: .ci/run must install it"
        );
        eprintln!(
            "skipped: POV-Ray's sample scenes are not installed (apt-get install povray-examples)"
        );
        return;
    }
    let dir = scratch("reference-samples");
    for (scene, bound) in [
        ("incdemo/woods/woods1.pov", 0.05f32),
        ("interior/crystal.pov", 0.05),
    ] {
        let path = scenes.join(scene);
        let folder = path.parent().unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let pov_out = dir.join(format!("{name}.pov.png"));
        let o = std::process::Command::new(&povray)
            .current_dir(folder)
            .args([
                &format!("+I{}", path.display()),
                &format!("+O{}", pov_out.display()),
                "+W160",
                "+H120",
                "-A",
                "-D",
                "-V",
                &format!("+L{}", inc.display()),
            ])
            .output()
            .expect("povray runs");
        assert!(
            pov_out.is_file(),
            "povray on {scene}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let luz_out = dir.join(format!("{name}.luz.png"));
        let o = crate::common::luz()
            .current_dir(folder)
            .args([
                "render",
                path.to_str().unwrap(),
                "--width",
                "160",
                "--height",
                "120",
                "--include-path",
                inc.to_str().unwrap(),
                "--output",
                luz_out.to_str().unwrap(),
                "--quiet",
            ])
            .output()
            .expect("luz runs");
        assert!(o.status.success(), "luz on {scene}: {}", stderr(&o));
        let f = flip_pngs(&pov_out, &luz_out);
        eprintln!("{scene}: mean FLIP {:.4}", f.mean);
        assert!(f.mean <= bound, "{scene}: mean FLIP {:.4}", f.mean);
    }
}

/// `+Q` as POV-Ray 3.7 defines its levels, against POV-Ray in the same run on a
/// scene with an area light, reflection, refraction and a normal: each level
/// matches (FLIP ≤ 0.02; measured 0.001–0.004), and the levels differ from each
/// other (so the comparison can tell).
#[test]
fn quality_levels_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-quality");
    let body = "camera { location <0, 2, -6> look_at <0, 0.6, 0> angle 45 }\n\
        light_source { <-4, 6, -4> rgb 1 area_light <1.5, 0, 0>, <0, 0, 1.5>, 4, 4 }\n\
        plane { y, 0 pigment { checker rgb 1 rgb 0.3 } normal { bumps 0.5 scale 0.3 } finish { reflection 0.2 } }\n\
        sphere { <-1.2, 0.8, 0>, 0.8 pigment { rgb <1, 0.4, 0.2> } finish { phong 0.6 reflection 0.3 } }\n\
        sphere { <1, 0.8, 0.3>, 0.8 pigment { rgbf <0.9, 1, 0.9, 0.9> } interior { ior 1.5 } finish { specular 0.5 } }\n";
    let scene = dir.join("q.pov");
    std::fs::write(
        &scene,
        format!("#version 3.7;\nglobal_settings {{ assumed_gamma 1 }}\n{body}"),
    )
    .unwrap();
    let mut images = Vec::new();
    for q in [0, 3, 4, 5, 7, 9] {
        let qs = format!("+Q{q}");
        let pov_out = dir.join(format!("q{q}.pov.png"));
        let luz_out = dir.join(format!("q{q}.luz.png"));
        let o = std::process::Command::new(&povray)
            .current_dir(&dir)
            .args([
                "+Iq.pov",
                &format!("+O{}", pov_out.display()),
                "+W96",
                "+H72",
                "-A",
                "-D",
                "-V",
                &qs,
            ])
            .output()
            .expect("povray runs");
        assert!(
            pov_out.is_file(),
            "povray {qs}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "+W96",
            "+H72",
            &qs,
            "--output",
            luz_out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let a = luz_image::read_png(&pov_out).unwrap();
        let b = luz_image::read_png(&luz_out).unwrap();
        let f = luz_image::compute_flip(&a, &b, luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap();
        eprintln!("{qs}: mean FLIP {:.4}", f.mean);
        assert!(f.mean <= 0.02, "{qs}: mean FLIP {:.4}", f.mean);
        images.push(b);
    }
    for w in images.windows(2) {
        let f =
            luz_image::compute_flip(&w[0], &w[1], luz_image::DEFAULT_PIXELS_PER_DEGREE).unwrap();
        assert!(f.mean > 0.005, "two quality levels look the same");
    }
}

/// A turbulent fog as POV-Ray thins it (the noise at the middle of each ray's
/// span in the fog, its octaves, omega, lambda and turb_depth), constant and
/// ground fogs, against POV-Ray 3.7 in the same run. Measured 0.0000; before,
/// the fog was even (0.06-0.08 on POV-Ray's cloudy-sky templates).
#[test]
fn turbulent_fog_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-fog-turbulence");
    let stage = "camera { location <0, 1, -6> look_at <0, 0.5, 0> }\n\
                 light_source { <-4, 8, -6> rgb 1 }\n\
                 plane { y, 0 pigment { checker rgb 0.9 rgb 0.3 } }\n\
                 sphere { <0, 1, 2>, 1 pigment { rgb <1, 0.4, 0.2> } }\n";
    let cases = [
        (
            "constant",
            "fog { distance 6 color rgb <0.7, 0.8, 1> turbulence <0.4, 0.6, 0.3> octaves 5 omega 0.6 lambda 2.2 turb_depth 0.8 }\n",
        ),
        (
            "ground",
            "fog { fog_type 2 distance 4 color rgb 0.9 fog_offset 0.3 fog_alt 0.6 turbulence 1.5 }\n",
        ),
    ];
    for (name, fog) in cases {
        let f = flip_against_povray(&povray, &dir, name, &format!("{stage}{fog}"));
        assert!(f <= 0.01, "{name}: mean FLIP {f:.4}");
    }
}

/// POV-Ray's other cameras, each against POV-Ray 3.7 in the same run: fisheye
/// (black outside its disc), ultra_wide_angle, omnimax, panoramic, cylinder 1
/// to 4 and spherical, with and without `angle`. Measured 0.0000 each (and
/// 0.0000 on POV-Ray's camera sample scenes); before, all were perspective.
#[test]
fn camera_projections_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-cameras");
    let world = "light_source { <-5, 8, -6> rgb 1 }\n\
                 plane { y, -1 pigment { checker rgb 0.9 rgb 0.3 } }\n\
                 sphere { <0, 0, 3>, 1 pigment { rgb <1, 0.4, 0.2> } }\n\
                 box { <-4, -1, -1>, <-2, 1, 1> pigment { rgb <0.2, 0.5, 1> } }\n\
                 cylinder { <3, -1, 0>, <3, 2, 0>, 0.5 pigment { rgb <0.3, 1, 0.3> } }\n\
                 sky_sphere { pigment { gradient y color_map { [0 rgb 1] [1 rgb <0.3, 0.5, 1>] } } }\n";
    let cameras = [
        ("fisheye", "fisheye angle 160"),
        ("fisheye_default", "fisheye"),
        ("ultra_wide_angle", "ultra_wide_angle angle 150"),
        ("omnimax", "omnimax"),
        ("panoramic", "panoramic"),
        ("cylinder1", "cylinder 1 angle 120"),
        ("cylinder2", "cylinder 2 angle 100"),
        ("cylinder3", "cylinder 3 angle 140"),
        ("cylinder4", "cylinder 4"),
        ("spherical", "spherical angle 300, 150"),
        ("spherical_default", "spherical"),
    ];
    let mut worst = Vec::new();
    for (name, cam) in cameras {
        let body = format!("camera {{ {cam} location <0, 1, -4> look_at <0, 0, 1> }}\n{world}");
        let f = flip_against_povray(&povray, &dir, name, &body);
        if f > 0.01 {
            worst.push(format!("{name}: {f:.4}"));
        }
    }
    assert!(worst.is_empty(), "mean FLIP over 0.01: {worst:?}");
}

/// POV-Ray 3.7's mesh camera and camera `normal`, against POV-Ray in the same
/// run: distribution 0 (one face per pixel, and four meshes averaged), 1 (two
/// meshes' faces in one list), 2 (two meshes side by side), 3 (by uv, flat and
/// `smooth`), `max_distance`, and the camera normal on perspective,
/// orthographic and mesh cameras. Before, the mesh cameras were perspective
/// ones and the camera normal was dropped.
#[test]
fn mesh_cameras_and_camera_normals_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-mesh-cameras");
    let world = "light_source { <-5, 8, -6> rgb 1 }\n\
                 plane { y, -1 pigment { checker rgb 0.9 rgb 0.3 } }\n\
                 sphere { <0, 0, 3>, 1 pigment { rgb <1, 0.4, 0.2> } }\n\
                 box { <-4, -1, -1>, <-2, 1, 1> pigment { rgb <0.2, 0.5, 1> } }\n\
                 cylinder { <3, -1, 0>, <3, 2, 0>, 0.5 pigment { rgb <0.3, 1, 0.3> } }\n\
                 sky_sphere { pigment { gradient y color_map { [0 rgb 1] [1 rgb <0.3, 0.5, 1>] } } }\n";
    // One small triangle per pixel, row by row, facing +z (POV-Ray's winding).
    let grid = "#macro Grid(X0, Y0, NX, NY, P)\n\
                mesh {\n\
                  #local j = 0;\n\
                  #while (j < NY)\n\
                    #local i = 0;\n\
                    #while (i < NX)\n\
                      #local c = <X0 + (i + 0.5) * P, Y0 - (j + 0.5) * P, 0>;\n\
                      triangle { c + <0, P/3, 0>, c + <P/3, -P/4, 0>, c + <-P/3, -P/4, 0> }\n\
                      #local i = i + 1;\n\
                    #end\n\
                    #local j = j + 1;\n\
                  #end\n\
                }\n\
                #end\n\
                #declare W = image_width;\n\
                #declare H = image_height;\n\
                #declare P = 4 / W;\n\
                #declare G = Grid(-2, 1.5, W, H, P)\n";
    // A uv grid whose vertex normals fan out as a pinhole camera's rays.
    let fan = "#declare U = mesh {\n\
                 #local NX = 12; #local NY = 9;\n\
                 #local j = 0;\n\
                 #while (j < NY)\n\
                   #local i = 0;\n\
                   #while (i < NX)\n\
                     #local u0 = i / NX; #local u1 = (i + 1) / NX;\n\
                     #local v0 = j / NY; #local v1 = (j + 1) / NY;\n\
                     #local A = <u0 - 0.5, (v0 - 0.5) * 0.75, 0>;\n\
                     #local B = <u1 - 0.5, (v0 - 0.5) * 0.75, 0>;\n\
                     #local C = <u1 - 0.5, (v1 - 0.5) * 0.75, 0>;\n\
                     #local D = <u0 - 0.5, (v1 - 0.5) * 0.75, 0>;\n\
                     smooth_triangle { A, A + 1.1*z, B, B + 1.1*z, C, C + 1.1*z uv_vectors <u0, v0>, <u1, v0>, <u1, v1> }\n\
                     smooth_triangle { A, A + 1.1*z, C, C + 1.1*z, D, D + 1.1*z uv_vectors <u0, v0>, <u1, v1>, <u0, v1> }\n\
                     #local i = i + 1;\n\
                   #end\n\
                   #local j = j + 1;\n\
                 #end\n\
               }\n";
    let place = "rotate 12*x translate <0.13, 1.2, -4.7>";
    let cases = [
        (
            "mesh0",
            format!("{grid}camera {{ mesh_camera {{ 1 0 mesh {{ G {place} }} }} location <0, 0, -0.01> }}\n"),
        ),
        (
            "mesh0_four_rays",
            format!(
                "{grid}camera {{ mesh_camera {{ 4 0\n\
                   mesh {{ G translate <-P/4, -P/4, 0> {place} }} mesh {{ G translate <P/4, -P/4, 0> {place} }}\n\
                   mesh {{ G translate <-P/4, P/4, 0> {place} }} mesh {{ G translate <P/4, P/4, 0> {place} }} }} }}\n"
            ),
        ),
        (
            "mesh0_max_distance",
            format!("{grid}camera {{ mesh_camera {{ 1 0 7.2 mesh {{ G {place} }} }} }}\n"),
        ),
        (
            "mesh1_two_meshes",
            format!(
                "{grid}#declare T = Grid(-2, 1.5, W, H/2, P)\n\
                 #declare B = Grid(-2, 1.5 - H/2*P, W, H/2, P)\n\
                 camera {{ mesh_camera {{ 1 1 mesh {{ T {place} }} mesh {{ B rotate 10*y {place} }} }} }}\n"
            ),
        ),
        (
            "mesh2_side_by_side",
            format!(
                "{grid}#declare S = Grid(-1, 1.5, W/2, H, P)\n\
                 camera {{ mesh_camera {{ 2 2 mesh {{ S translate -0.4*x {place} }} mesh {{ S translate 0.4*x {place} }} }} }}\n"
            )
            .replace("{ 2 2", "{ 1 2"),
        ),
        (
            "mesh3_flat",
            format!("{fan}camera {{ mesh_camera {{ 1 3 mesh {{ U scale 4 {place} }} }} location <0, 0, 0.01> direction -z }}\n"),
        ),
        (
            "mesh3_smooth",
            format!("{fan}camera {{ mesh_camera {{ 1 3 mesh {{ U {place} }} smooth }} }}\n"),
        ),
        (
            "normal_perspective",
            "camera { location <0, 1, -4> look_at <0, 0, 1> normal { bumps 0.3 scale 0.05 } }\n".to_string(),
        ),
        (
            "normal_orthographic",
            "camera { orthographic location <0, 1, -4> look_at <0, 0, 1> normal { waves 0.4 frequency 3 } }\n".to_string(),
        ),
        (
            "normal_mesh",
            format!("{grid}camera {{ mesh_camera {{ 1 0 mesh {{ G {place} }} }} normal {{ bumps 0.4 scale 3 }} }}\n"),
        ),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases
            .iter()
            .map(|(name, cam)| (*name, format!("{cam}{world}"))),
    );
}

/// `uv_mapping` in a pigment, a normal, a texture and on an object, on every
/// shape with POV-Ray's own uv coordinates (sphere, box, torus, lathe, sor,
/// ovus, bicubic patch, mesh with uv vectors) and on one with its default
/// (the world point's x and y: a cylinder): the same pictures as POV-Ray's,
/// with the object's transforms before and after the texture (which do not
/// reach a uv-mapped texture).
#[test]
fn uv_mapping_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-uv-mapping");
    let world = "camera { location <0, 2, -6> look_at <0, 0, 0> angle 40 }\n\
                 light_source { <-5, 8, -6> rgb 1 }\n\
                 background { rgb <0.2, 0.3, 0.4> }\n";
    let check = |c: &str, scale: &str| {
        format!("pigment {{ uv_mapping checker rgb 1 rgb {c} scale {scale} }}")
    };
    let quad = "mesh2 { vertex_vectors { 4, <-1,-1,0>, <1,-1,0>, <1,1,0>, <-1,1,0> }\n\
                uv_vectors { 4, <0,0>, <1,0>, <1,1>, <0,1> }\n\
                face_indices { 2, <0,1,2>, <0,2,3> } uv_indices { 2, <0,1,2>, <0,2,3> } }";
    let cases = [
        (
            "sphere",
            format!("sphere {{ 0, 1.5 {} rotate 30*y }}", check("<1,0,0>", "<0.125, 0.25, 1>")),
        ),
        (
            "box",
            "box { -1, 1 texture { uv_mapping pigment { checker rgb 1 rgb <0,0,1> scale 0.1 } } rotate <20, 30, 0> }"
                .to_string(),
        ),
        (
            "torus",
            format!("torus {{ 1.5, 0.5 {} rotate -60*x }}", check("<0,0.6,0>", "<0.05, 0.125, 1>")),
        ),
        (
            "cylinder",
            format!("cylinder {{ -y, y, 1 {} rotate 20*x }}", check("<1,0,1>", "<0.0625, 0.25, 1>")),
        ),
        (
            "lathe",
            format!(
                "lathe {{ linear_spline 4, <0.5,-1>, <1.5,0>, <1,1>, <0.2,1.2> {} }}",
                check("<0,1,1>", "<0.0625, 0.2, 1>")
            ),
        ),
        (
            "sor",
            format!(
                "sor {{ 4, <0.5,-1.2>, <1.2,-1>, <0.8,0.8>, <0.3,1.2> {} }}",
                check("<0,0.5,1>", "<0.0625, 0.125, 1>")
            ),
        ),
        ("ovus", format!("ovus {{ 1, 0.6 {} }}", check("<0,0.5,1>", "<0.0625, 0.125, 1>"))),
        (
            "bicubic",
            format!(
                "bicubic_patch {{ type 1 flatness 0.01 u_steps 4 v_steps 4\n\
                 <-2,-1,0>,<-1,-1,1>,<1,-1,1>,<2,-1,0>, <-2,0,1>,<-1,0,2>,<1,0,2>,<2,0,1>,\n\
                 <-2,1,1>,<-1,1,2>,<1,1,2>,<2,1,1>, <-2,2,0>,<-1,2,1>,<1,2,1>,<2,2,0>\n\
                 {} translate -0.5*y rotate -30*x }}",
                check("<0,0.5,1>", "<0.0625, 0.125, 1>")
            ),
        ),
        (
            "mesh_normal",
            format!("object {{ {quad} texture {{ pigment {{ rgb 1 }} normal {{ uv_mapping bumps 0.5 scale 0.05 }} }} scale 1.5 rotate 20*y }}"),
        ),
        (
            "object_transforms_after",
            format!("object {{ {quad} uv_mapping texture {{ pigment {{ checker rgb 1 rgb 0 scale 0.1 }} }} rotate 10*x scale <1.5, 1.5, 1> translate 0.2*x }}"),
        ),
        (
            "object_transforms_before",
            "sphere { 0, 1 uv_mapping scale 1.5 texture { pigment { checker rgb 1 rgb 0 scale 0.1 } } }".to_string(),
        ),
        (
            "mesh_without_uv_vectors",
            "mesh { triangle { <-1,-1,0>, <1,-1,0>, <1,1,0> }\n\
             triangle { <-1,-1,0>, <1,1,0>, <-1,1,0> uv_vectors <0,0>, <1,1>, <0,1> }\n\
             texture { uv_mapping pigment { gradient x color_map { [0 rgb <1,0,0>] [1 rgb <0,0,1>] } } } }"
                .to_string(),
        ),
        (
            "texture_transforms_after",
            "sphere { 0, 1 texture { uv_mapping pigment { checker rgb 1 rgb 0 scale 0.1 } } scale 1.5 }"
                .to_string(),
        ),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases
            .iter()
            .map(|(name, object)| (*name, format!("{world}{object}\n"))),
    );
}

/// `material_map`: the texture of each pixel's palette index of POV-Ray's
/// own `povmap.png` (16 colours, 4 textures: past the last it wraps round),
/// planar and `once`, and on a sphere with `map_type 1`, and of a GIF's
/// palette index, as POV-Ray renders them.
#[test]
fn material_maps_match_povray() {
    let (Some(povray), Some(inc)) = (povray_binary(), povray_includes()) else {
        return;
    };
    let dir = scratch("reference-material-map");
    std::fs::copy(inc.join("povmap.png"), dir.join("povmap.png")).unwrap();
    let world = "camera { location <0, 0, -4> look_at 0 }\n\
                 light_source { <-5, 8, -6> rgb 1 }\n\
                 background { rgb <0.2, 0.3, 0.4> }\n";
    let textures = "texture { pigment { rgb <1, 0.2, 0.1> } }\n\
                    texture { pigment { checker rgb 1 rgb 0 scale 0.05 } }\n\
                    texture { pigment { rgb <0.1, 0.9, 0.2> } finish { phong 1 } }\n\
                    texture { pigment { gradient y color_map { [0 rgb 0] [1 rgb 1] } } }\n";
    let cases = [
        (
            "planar",
            format!("plane {{ z, 0 texture {{ material_map {{ png \"povmap.png\" {textures} }} scale 2 translate -1 }} }}"),
        ),
        (
            "planar_once",
            format!("plane {{ z, 0 texture {{ material_map {{ png \"povmap.png\" once {textures} }} scale <2, 1.5, 1> translate <-1.3, -0.6, 0> }} }}"),
        ),
        (
            "spherical",
            format!("sphere {{ 0, 1.4 texture {{ material_map {{ png \"povmap.png\" map_type 1 {textures} }} }} rotate 30*y }}"),
        ),
        (
            "gif_palette",
            format!("plane {{ z, 0 texture {{ material_map {{ gif \"stripes.gif\" {textures} }} scale 2 translate -1 }} }}"),
        ),
    ];
    // A palette GIF whose colours do not give its indices (so only the
    // indices can pick the textures POV-Ray picks): 16 × 12, 8 entries.
    {
        let file = std::fs::File::create(dir.join("stripes.gif")).unwrap();
        let palette: Vec<u8> = (0..8u8)
            .flat_map(|i| [200 - 20 * i, 30 * i, 7 * i])
            .collect();
        let mut e = gif::Encoder::new(file, 16, 12, &palette).unwrap();
        let indices: Vec<u8> = (0..12u8)
            .flat_map(|y| (0..16u8).map(move |x| (x / 3 + 2 * (y / 4)) % 8))
            .collect();
        let frame = gif::Frame {
            width: 16,
            height: 12,
            buffer: std::borrow::Cow::Owned(indices),
            ..gif::Frame::default()
        };
        e.write_frame(&frame).unwrap();
    }
    all_within(
        &povray,
        &dir,
        0.01,
        cases
            .iter()
            .map(|(name, object)| (*name, format!("{world}{object}\n"))),
    );
}

/// A 3.7 scene's camera at −4 z, one light and a background (the image
/// pattern and facets cases).
const LIT_FRONT: &str = "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n\
    camera { location <0, 0, -4> look_at 0 }\n\
    light_source { <-5, 8, -6> rgb 1 }\n\
    background { rgb <0.2, 0.3, 0.4> }\n";

/// `image_pattern` and `bump_map`: POV-Ray's `plasma3.png` (grey) and
/// `test.png` (a palette image) as a pattern's value in a pigment's colour
/// map (planar, interpolated, spherical), as a normal's slope, and as bump
/// maps by their grey and by their palette index (`use_index`), with
/// `bump_size` in the block and after it, as POV-Ray renders them (read as
/// data: no gamma).
#[test]
fn image_patterns_and_bump_maps_match_povray() {
    let (Some(povray), Some(inc)) = (povray_binary(), povray_includes()) else {
        return;
    };
    let dir = scratch("reference-image-pattern");
    for f in ["plasma3.png", "test.png"] {
        std::fs::copy(inc.join(f), dir.join(f)).unwrap();
    }
    let world = LIT_FRONT;
    let map = "color_map { [0 rgb <0, 0, 0.4>] [0.5 rgb <1, 0.3, 0>] [1 rgb 1] }";
    let cases = [
        (
            "pigment",
            format!("plane {{ z, 0 pigment {{ image_pattern {{ png \"plasma3.png\" }} {map} scale 2 translate -1 }} }}"),
        ),
        (
            "interpolated_once",
            format!("plane {{ z, 0 pigment {{ image_pattern {{ png \"plasma3.png\" interpolate 2 once }} {map} scale 1.5 translate <-1, -0.7, 0> }} }}"),
        ),
        (
            "spherical",
            format!("sphere {{ 0, 1.4 pigment {{ image_pattern {{ png \"test.png\" map_type 1 }} {map} }} rotate 30*y }}"),
        ),
        (
            "slope_normal",
            "plane { z, 0 pigment { rgb 0.8 } normal { image_pattern { png \"plasma3.png\" } 2 scale 2 translate -1 } }".to_string(),
        ),
        (
            "bump_map",
            "plane { z, 0 pigment { rgb 0.8 } normal { bump_map { png \"plasma3.png\" bump_size 3 interpolate 2 } scale 2 translate -1 } }".to_string(),
        ),
        (
            "bump_map_index",
            "sphere { 0, 1.4 pigment { rgb 0.8 } normal { bump_map { png \"test.png\" use_index map_type 1 } bump_size 0.05 } rotate 20*y }".to_string(),
        ),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases
            .iter()
            .map(|(name, object)| (*name, format!("{world}{object}\n"))),
    );
}

/// `facets`: by the normal's direction (default and `size`), by position
/// (`coords`), and with metrics 1 and 3, as POV-Ray renders them.
#[test]
fn facets_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-facets");
    let world = LIT_FRONT;
    let cases = [
        ("default", "facets"),
        ("size", "facets size 0.3"),
        ("coords", "facets coords 0.7 scale 0.3"),
        ("metric_1", "facets metric 1 size 0.2"),
        ("metric_3_coords", "facets metric 3 coords 0.4 scale 0.2"),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases.iter().map(|(name, n)| {
            (
                *name,
                format!("{world}sphere {{ 0, 1.4 pigment {{ rgb 0.8 }} finish {{ phong 0.5 }} normal {{ {n} }} rotate 20*y }}\n"),
            )
        }),
    );
}

/// `rainbow`: two rings over a sky and a plane (the depth fades them where
/// the plane is near), and an arc with its falloff, as POV-Ray renders them.
#[test]
fn rainbows_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-rainbow");
    let world = "camera { location <0, 20, -100> angle 85 look_at <0, 15, 0> }\n\
                 background { rgb <0.5, 0.7, 0.9> }\n\
                 light_source { <100, 200, -100> rgb 1 }\n\
                 plane { y, -10 pigment { rgb <0.4, 0.6, 0.3> } }\n";
    let map = "colour_map { [0 rgbf <1, 0.5, 1, 1>] [0.2 rgbf <0.2, 0.2, 1, 0.8>]\n\
               [0.5 rgbf <0.2, 1, 0.2, 0.8>] [0.8 rgbf <1, 1, 0.2, 0.6>] [0.95 rgbt <1, 0.2, 0.2, 0.3>] }";
    let cases = [
        (
            "two_rings",
            format!(
                "rainbow {{ angle 42.5 width 5 distance 300 direction <-0.2, -0.2, 1> {map} }}\n\
                 rainbow {{ angle 30 width 8 distance 1e7 direction <-0.2, -0.2, 1> {map} }}"
            ),
        ),
        (
            "arc_and_falloff",
            format!(
                "rainbow {{ angle 40 width 10 distance 1e7 direction <0, -0.3, 1> up <0.3, 1, 0>\n\
                 arc_angle 120 falloff_angle 60 {map} }}"
            ),
        ),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases
            .iter()
            .map(|(name, rainbow)| (*name, format!("{world}{rainbow}\n"))),
    );
}

/// Each `(name, scene)` rendered by luz and by POV-Ray ([`flip_against_povray`])
/// within mean FLIP `bound`; the ones beyond it are listed in the failure.
fn all_within<'a>(
    povray: &Path,
    dir: &Path,
    bound: f32,
    cases: impl Iterator<Item = (&'a str, String)>,
) {
    let mut worst = Vec::new();
    for (name, scene) in cases {
        let f = flip_against_povray(povray, dir, name, &scene);
        if f > bound {
            worst.push(format!("{name}: {f:.4}"));
        }
    }
    assert!(worst.is_empty(), "mean FLIP over {bound}: {worst:?}");
}

/// A blob's components with textures of their own (a pigment, a texture with
/// a pattern and a finish, one moved by the component's transform), the rest
/// wearing the blob's or its union's, with a negative component; and POV-Ray's
/// light groups: a group's lights light only its objects (through a union
/// inside it), which the global lights light only with `global_lights on`; a
/// negative light in a group; a light in a union is global. Lights
/// `projected_through` an object: lit only through it (a shadowless one
/// too), shadowed only by what lies before it. `double_illuminate` (on a
/// union's children): lit from behind. As POV-Ray renders them.
#[test]
fn blob_textures_light_groups_and_projected_lights_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-blob-light-group");
    let world = "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n\
        camera { location <0, 1.5, -6> look_at <0, 0.3, 0> }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        plane { y, -1 pigment { checker rgb 0.8 rgb 0.4 } }\n";
    let blob = "union { blob { threshold 0.5\n\
          sphere { <-0.7, 0, 0>, 1.2, 1 pigment { rgb <1, 0.1, 0.1> } }\n\
          sphere { <0.7, 0, 0>, 1.2, 1 }\n\
          cylinder { <0, 0.3, 0>, <0, 1.4, 0>, 0.5, 1 texture { pigment { gradient y color_map { [0 rgb <0, 1, 0>] [1 rgb <1, 1, 0>] } } finish { phong 0.5 } } scale 1.2 }\n\
          scale 1.1 rotate y*20 }\n\
          pigment { rgb <0.1, 0.2, 1> } translate x*-0.3 }\n\
        blob { threshold 0.6\n\
          sphere { 0, 0.8, 1 pigment { bozo scale 0.2 } }\n\
          sphere { <0.5, 0, 0>, 0.6, -0.5 }\n\
          sphere { <0, 0.5, 0>, 0.6, 1 }\n\
          pigment { rgb 1 } finish { ambient 0.2 } translate <2.2, -0.2, -1> }\n";
    let group = |extra: &str| {
        format!(
            "light_group {{\n\
               union {{ sphere {{ <-1.2, 0, 0>, 0.9 }} box {{ <-2.4, -1, -1.5>, <-1.9, 1.5, -1> }} pigment {{ rgb 1 }} }}\n\
               light_source {{ <-6, 2, -3> rgb <1, 0.3, 0.2> }}\n\
               light_source {{ <0, 5, -5> rgb -0.4 shadowless }}\n\
               {extra}\n\
             }}\n\
             sphere {{ <1.2, 0, 0>, 0.9 pigment {{ rgb 1 }} }}\n\
             union {{ light_source {{ <6, 1, -4> rgb <0.2, 0.4, 1> }} sphere {{ <0, 2, 3>, 0.3 pigment {{ rgb 1 }} }} }}\n"
        )
    };
    let cases = [
        ("blob_component_textures", format!("{world}{blob}")),
        ("light_group", format!("{world}{}", group(""))),
        (
            "light_group_global",
            format!("{world}{}", group("global_lights on translate y*0.2")),
        ),
        (
            "projected_through",
            "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n\
             camera { location <0, 2, -7> look_at <0, 0.5, 0> }\n\
             plane { y, -1 pigment { rgb 0.8 } }\n\
             plane { z, 2 pigment { rgb <0.5, 0.6, 0.9> } }\n\
             #declare Window = union { box { <-1.5, 0, -0.05>, <-0.2, 1.5, 0.05> } torus { 0.6, 0.1 rotate x*90 translate <1, 0.8, 0> } translate z*-3 }\n\
             object { Window pigment { rgb <0.9, 0.8, 0.2> } }\n\
             sphere { <-0.5, 0, 0>, 0.6 pigment { rgb 1 } }\n\
             light_source { <0, 2, -10> rgb 1.5 projected_through { Window } }\n\
             light_source { <3, 4, -9> rgb 0.6 shadowless projected_through { box { <-2, -1, -2>, <0, 3, 0> } } }\n\
             light_source { <-4, 6, -8> rgb 0.3 }\n"
                .to_string(),
        ),
        (
            "double_illuminate",
            "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n\
             camera { location <0, 2, -7> look_at <0, 0.5, 0> }\n\
             plane { y, -1 pigment { rgb <0.3, 0.4, 0.6> } }\n\
             union { box { <-2.5, -1, 0>, <-0.2, 2, 0.1> } disc { <1.2, 0.5, 0>, -z, 1 } pigment { rgb 1 filter 0.6 } double_illuminate }\n\
             box { <-0.1, -1, 0>, <0.1, 2, 0.1> pigment { rgb 1 filter 0.6 } }\n\
             light_source { <1, 3, 8> rgb 1.5 }\n\
             light_source { <-3, 5, -6> rgb 0.4 shadowless }\n"
                .to_string(),
        ),
    ];
    all_within(&povray, &dir, 0.01, cases.into_iter());
}

/// `parametric`: a Möbius strip (POV-Ray's own example in
/// portfolio/allobjects.pov), a spiral sheet cut by its box (the templates'
/// sample) and a sphere by its angles cut by its box, as POV-Ray renders
/// them. POV-Ray's subdivision leaves its hits within `accuracy` of the
/// surface (dots along edges and shadow lines that luz's refined hits do not
/// have): the bound is 0.03.
#[test]
fn parametric_surfaces_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-parametric");
    let scene = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
        camera { location <0, 3, -7> look_at <0, 0, 0> angle 45 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        light_source { <5, 3, -8> rgb 0.4 }\n\
        background { rgb <0.2, 0.3, 0.4> }\n\
        parametric { function { cos(u) + v*cos(u/2)*cos(u) } function { sin(u) + v*cos(u/2)*sin(u) } function { v*sin(u/2) }\n\
          <0, -0.3>, <2*pi, 0.3> contained_by { box { <-2, -2, -2>, <2, 2, 2> } } accuracy 0.001 precompute 20, x, y, z\n\
          rotate <-60, 33, 0> translate <-1.4, 0, 0> pigment { rgb <1, 0.5, 0.3> } finish { specular 0.4 } }\n\
        parametric { function { u*v*sin(15*v) }, function { v }, function { u*v*cos(15*v) } <0, 0>, <1, 1>\n\
          contained_by { box { <-1, -1, -1>, <1, 1, 1> } } accuracy 0.005 precompute 15 x, y, z\n\
          rotate 180*x translate <1.5, 0.5, 0> pigment { rgb <0.4, 0.9, 0.5> } }\n\
        parametric { function { 0.8*sin(u)*cos(v) }, function { 0.8*cos(u) }, function { 0.8*sin(u)*sin(v) } <0, 0>, <pi, 2*pi>\n\
          contained_by { box { <-1, -0.5, -1>, <1, 1, 1> } } translate <0, -1.2, 1.5> pigment { rgb <0.3, 0.5, 1> } }\n";
    all_within(
        &povray,
        &dir,
        0.03,
        [("parametric", scene.to_string())].into_iter(),
    );
}

/// Bumped surfaces as POV-Ray's ComputeReflection and ComputeShadowTexture
/// take them: a reflected ray that a bump sends into the surface is turned
/// back out (also after total internal reflection, seen from inside a
/// bumped water plane), and faked caustics follow the bumped normal.
#[test]
fn bumped_reflections_and_faked_caustics_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("reference-bumped-reflection");
    let water = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
        light_source { <0, 50, 0> rgb 1 }\n\
        camera { angle 65 location <0, 6, -15> look_at <0, 2, 0> }\n\
        plane { y, 0 pigment { rgb 0.6 } finish { ambient 0.1 diffuse 0.7 } }\n\
        plane { y, 10 hollow on pigment { rgbf <0.7, 0.7, 1, 0.9> } finish { reflection 0.7 }\n\
          interior { ior 1.1 caustics 1.0 } translate <5, 0, -10> normal { bumps 0.5 } }\n";
    let mirror = "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
        light_source { <-20, 30, -10> rgb 1 }\n\
        camera { location <0, 1, -10> look_at <0, 0.5, 0> }\n\
        sky_sphere { pigment { gradient y color_map { [0 rgb <0.8, 0.8, 1>] [1 rgb <0.1, 0.2, 0.6>] } } }\n\
        plane { y, 0 pigment { rgb <0, 0.1, 0.2> } finish { reflection 0.8 } normal { ripples 0.8 scale 0.5 } }\n\
        sphere { <0, 1, 5>, 1 pigment { rgb <1, 0.4, 0.2> } }\n";
    // 0.0245 and 0.0000 measured (0.2055 and 0.0416 before these fixes).
    all_within(
        &povray,
        &dir,
        0.035,
        [("water", water.to_string()), ("mirror", mirror.to_string())].into_iter(),
    );
}

/// A layered texture's pigment, finish and normal changed after it (in the
/// texture block, or on the object) change its top layer, POV-Ray's head of
/// the layers (stones.inc's T_Stone1, as interior/ballbox1.pov changes it).
#[test]
fn changes_to_a_layered_texture_reach_its_top_layer_as_in_povray() {
    let (Some(povray), Some(inc)) = (povray_binary(), povray_includes()) else {
        return;
    };
    let dir = scratch("reference-layered-changes");
    for f in ["colors.inc", "stones.inc", "stones1.inc", "stones2.inc"] {
        std::fs::copy(inc.join(f), dir.join(f)).unwrap();
    }
    let world = "#include \"colors.inc\"\n#include \"stones.inc\"\n\
        camera { location <0, 3, -4> look_at 0 }\n\
        light_source { <-30, 11, 20> rgb 1 }\n\
        light_source { <31, 12, -20> rgb 1 }\n\
        sphere { <0, 0.5, 1>, 1 pigment { rgb <1, 0, 0> } }\n";
    let cases = [
        ("in_block", "plane { y, -1.5 texture { T_Stone1 pigment { octaves 3 rotate 90*z } finish { reflection 0.1 } } }"),
        ("on_object", "plane { y, -1.5 texture { T_Stone1 } pigment { rotate 90*z } normal { bumps 0.5 } }"),
    ];
    all_within(
        &povray,
        &dir,
        0.01,
        cases.iter().map(|(n, o)| (*n, format!("{world}{o}\n"))),
    );
}
