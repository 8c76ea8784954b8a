//! Photon tracing (issue 13's first steps) through `luz bench photons`: the
//! flux a closed room stores against its closed form, caustic photons only where
//! light went through glass, and the same maps on any thread count.

use crate::common::{run, scratch, stderr};

/// `luz bench photons SCENE ARGS`: the one JSON line, as text.
fn bench(scene: &std::path::Path, args: &[&str]) -> String {
    let mut a = vec!["bench", "photons", scene.to_str().unwrap()];
    a.extend_from_slice(args);
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8(o.stdout).unwrap()
}

/// The numbers of field `name` (a number or a list of them).
fn field(json: &str, name: &str) -> Vec<f64> {
    let rest = json
        .split(&format!("\"{name}\": "))
        .nth(1)
        .unwrap_or_else(|| panic!("no {name} in {json}"));
    let list = match rest.strip_prefix('[') {
        Some(r) => &r[..r.find(']').unwrap()],
        None => &rest[..rest.find([',', '}']).unwrap()],
    };
    list.split(',').map(|x| x.trim().parse().unwrap()).collect()
}

/// The maps' hash.
fn hash(json: &str) -> &str {
    let rest = json.split("\"hash\": \"").nth(1).expect("a hash");
    &rest[..rest.find('"').unwrap()]
}

/// Inside a closed diffuse sphere of albedo ρ = 0.5 around a point light,
/// photons are stored after each bounce but the first: the flux stored is the
/// emitted flux times ρ + ρ² + … = ρ / (1 − ρ) = 1, within 2 % (Russian
/// roulette keeps it unbiased; measured −0.6 % with 200,000 photons). No photon
/// went through glass, so the caustic map is empty.
#[test]
fn a_closed_room_stores_the_flux_of_every_bounce() {
    let dir = scratch("photons-enclosure");
    let scene = dir.join("room.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\nlight_source { <0, 0, 0> rgb <1, 0.5, 0.25> }\n\
         sphere { 0, 2 inverse pigment { rgb 1 } finish { ambient 0 diffuse 0.5 } }\n",
    )
    .unwrap();
    let j = bench(&scene, &["--photons", "200000"]);
    let (emitted, stored) = (field(&j, "emitted_flux"), field(&j, "global_flux"));
    for c in 0..3 {
        let err = (stored[c] - emitted[c]).abs() / emitted[c];
        assert!(
            err < 0.02,
            "channel {c}: stored {} against {}: {j}",
            stored[c],
            emitted[c]
        );
    }
    assert_eq!(field(&j, "caustic"), vec![0.0], "{j}");
}

/// A glass sphere over a floor under a point light: photons that went through
/// it (or off it) and then met the floor are caustic photons, centred under the
/// sphere; the maps are the same on 1 and 2 threads.
#[test]
fn glass_makes_caustic_photons_the_same_on_any_thread_count() {
    let dir = scratch("photons-glass");
    let scene = dir.join("glass.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\nlight_source { <0, 10, 0> rgb 1 }\n\
         plane { y, 0 pigment { rgb 1 } finish { diffuse 0.8 } }\n\
         sphere { <0, 2, 0>, 1 pigment { rgbf 1 } finish { ambient 0 diffuse 0 } interior { ior 1.5 } }\n",
    )
    .unwrap();
    let one = bench(&scene, &["--photons", "200000", "--threads", "1"]);
    let two = bench(&scene, &["--photons", "200000", "--threads", "2"]);
    assert_eq!(hash(&one), hash(&two), "{one}\n{two}");
    assert!(field(&one, "caustic")[0] > 100.0, "{one}");
    let mean = field(&one, "caustic_mean");
    assert!(
        mean[0].abs() < 0.5 && mean[2].abs() < 0.5 && mean[1].abs() < 1e-6,
        "{one}"
    );
}

/// `--view photons` draws the photons the camera sees as dots (the caustic
/// map's orange, the global map's blue) over the scene in grey, and
/// `--view photon-density` a heat map; both the same bytes on 1 and 2 threads.
#[test]
fn the_photon_views_show_the_caustic_under_the_glass() {
    let dir = scratch("photons-views");
    let scene = dir.join("glass.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\ncamera { location <0, 6, -6> look_at <0, 0.5, 0> }\n\
         light_source { <0, 10, 0> rgb 1 }\n\
         plane { y, 0 pigment { rgb 1 } finish { diffuse 0.8 } }\n\
         sphere { <0, 2, 0>, 1 pigment { rgbf 1 } finish { ambient 0 diffuse 0 } interior { ior 1.5 } }\n",
    )
    .unwrap();
    let render = |view: &str, threads: &str| {
        let out = dir.join(format!("{view}-{threads}.png"));
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--view",
            view,
            "--photons",
            "100000",
            "--threads",
            threads,
            "--width",
            "80",
            "--height",
            "60",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains("in the caustic map"), "{}", stderr(&o));
        std::fs::read(&out).unwrap()
    };
    for view in ["photons", "photon-density"] {
        assert_eq!(render(view, "1"), render(view, "2"), "{view}");
    }
    let img = luz_image::read_png(dir.join("photons-1.png")).unwrap();
    // Orange dots (the caustic map) gather under the sphere, in the middle.
    let w = img.width;
    let orange: Vec<usize> = (0..img.pixels.len())
        .filter(|&i| {
            let p = img.pixels[i];
            p[0] > 200 && p[1] > 100 && p[1] < 220 && p[2] < 120
        })
        .collect();
    assert!(orange.len() > 20, "{} orange pixels", orange.len());
    let mean_x = orange.iter().map(|&i| (i % w) as f64).sum::<f64>() / orange.len() as f64;
    assert!(
        (mean_x - 40.0).abs() < 8.0,
        "caustic centred at x = {mean_x}"
    );
}

/// `examples/cornell_glass.pov` rendered at 48 × 48 into `dir` as NAME.exr with
/// `args`: the means of its 6 × 6 blocks of 8 × 8 pixels (summed channels).
fn cornell_glass_blocks(dir: &std::path::Path, name: &str, args: &[&str]) -> Vec<f64> {
    let scene = crate::common::repo().join("examples/cornell_glass.pov");
    let out = dir.join(format!("{name}.exr"));
    let mut a = vec![
        "render",
        scene.to_str().unwrap(),
        "--width",
        "48",
        "--height",
        "48",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ];
    a.extend_from_slice(args);
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_exr_rgb32(&out).expect("an EXR");
    let mut b = vec![0.0; 36];
    for (i, p) in img.pixels.iter().enumerate() {
        let (x, y) = (i % 48, i / 48);
        b[(y / 8) * 6 + x / 8] += p.iter().map(|&v| f64::from(v)).sum::<f64>() / 192.0;
    }
    b
}

/// `examples/cornell_glass.pov` at 48 × 48: the photon method's error against
/// the path tracer (2048 spp), measured on 8 × 8-pixel block means relative to
/// the image mean, falls as the photons grow (measured 3.5 %, 1.4 % and 1.1 %
/// for 2,000, 32,000 and 512,000 photons, the radius left to the 64 nearest;
/// the last is near the floor of the reference's own noise), and the image's
/// mean stays within 2 % of the path tracer's (the estimate's bias is a blur,
/// not a loss).
#[test]
fn photon_method_converges_to_the_path_tracer_as_photons_grow() {
    let dir = scratch("photon-converge");
    let block_mean = |b: &[f64]| b.iter().sum::<f64>() / b.len() as f64;
    let reference = cornell_glass_blocks(&dir, "path", &["--method", "path", "--spp", "2048"]);
    let ref_mean = block_mean(&reference);
    let mut errors = Vec::new();
    for n in ["2000", "32000", "512000"] {
        let b = cornell_glass_blocks(
            &dir,
            &format!("photon{n}"),
            &[
                "--method",
                "photon",
                "--photons",
                n,
                "--photon-radius",
                "0.5",
                "--spp",
                "128",
            ],
        );
        let mean = block_mean(&b);
        let rmse = (b
            .iter()
            .zip(&reference)
            .map(|(a, r)| (a - r) * (a - r))
            .sum::<f64>()
            / b.len() as f64)
            .sqrt()
            / ref_mean;
        assert!(
            ((mean - ref_mean) / ref_mean).abs() < 0.02,
            "{n} photons: mean {mean} against the path tracer's {ref_mean}"
        );
        errors.push(rmse);
    }
    assert!(
        errors[1] < 0.6 * errors[0] && errors[2] < 0.95 * errors[1],
        "the error should fall as photons grow: {errors:?}"
    );
}

/// `--method photon` and `--method sppm` give the same bytes on 1, 2 and 3
/// threads (photons are traced in fixed chunks, each with its own random
/// numbers; SPPM's pixels keep their own statistics).
#[test]
fn photon_method_gives_the_same_bytes_on_any_thread_count() {
    let dir = scratch("photon-threads");
    let scene = crate::common::repo().join("examples/cornell_glass.pov");
    for method in ["photon", "sppm"] {
        let mut files = Vec::new();
        for threads in ["1", "2", "3"] {
            let out = dir.join(format!("{method}-t{threads}.exr"));
            let o = run(&[
                "render",
                scene.to_str().unwrap(),
                "--method",
                method,
                "--photons",
                "30000",
                "--spp",
                "4",
                "--passes",
                "3",
                "--width",
                "40",
                "--height",
                "30",
                "--threads",
                threads,
                "--output",
                out.to_str().unwrap(),
                "--quiet",
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
            files.push(std::fs::read(&out).unwrap());
        }
        assert_eq!(files[0], files[1], "{method}: 1 and 2 threads differ");
        assert_eq!(files[0], files[2], "{method}: 1 and 3 threads differ");
    }
}

/// POV-Ray's `photons { save_file }` writes the photon map and `load_file`
/// renders from it instead of shooting: the same bytes as shooting again; a
/// damaged file is a warning, and the photons are shot.
#[test]
fn povray_photon_map_saved_and_loaded_gives_the_same_image() {
    let dir = scratch("photon-files");
    let base = "#version 3.7;\nglobal_settings { assumed_gamma 1 photons { count 20000 FILE } }\n\
        camera { location <0, 3, -5> look_at 0 }\n\
        light_source { <2, 5, -1> rgb 1 photons { refraction on } }\n\
        sphere { <0, 1, 0>, 0.8 pigment { rgbf 1 } interior { ior 1.5 } photons { target collect off } }\n\
        plane { y, 0 pigment { rgb 0.8 } }\n";
    let render = |name: &str, file: &str| -> (Vec<u8>, String) {
        let scene = dir.join(format!("{name}.pov"));
        std::fs::write(&scene, base.replace("FILE", file)).unwrap();
        let out = dir.join(format!("{name}.png"));
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "80",
            "--height",
            "60",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        (std::fs::read(&out).unwrap(), stderr(&o))
    };
    let (shot, _) = render("shot", "");
    let (saved, msg) = render("save", "save_file \"map.ph\"");
    assert!(msg.contains("wrote the photon map"), "{msg}");
    assert!(dir.join("map.ph").is_file());
    let (loaded, _) = render("load", "load_file \"map.ph\"");
    assert_eq!(shot, saved, "saving changed the image");
    assert_eq!(shot, loaded, "the loaded map renders differently");
    std::fs::write(dir.join("bad.ph"), b"LUZPHOT1 but not much more").unwrap();
    let (bad, msg) = render("bad", "load_file \"bad.ph\"");
    assert!(msg.contains("is not used"), "{msg}");
    assert_eq!(
        shot, bad,
        "a damaged file should leave the shooting as it was"
    );
}

/// `--method sppm` on `examples/cornell_glass.pov` at 48 × 48: its error
/// against the path tracer (2048 spp, box filter, as SPPM's pixels are),
/// measured as the mean absolute difference of 8 × 8-pixel block means
/// relative to the image mean, keeps falling with the passes (measured 5.0 %,
/// 4.1 % and 2.3 % after 2, 8 and 32 passes; the radii shrink
/// as photons come: the method is consistent), and the mean ends within 3 %
/// (measured −2.0 % after 32 passes of 20,000 photons; 5 % allowed after
/// fewer passes).
#[test]
fn sppm_error_keeps_falling_with_passes() {
    let dir = scratch("sppm-converge");
    let reference = cornell_glass_blocks(
        &dir,
        "path",
        &["--method", "path", "--spp", "2048", "--filter", "box"],
    );
    let ref_mean = reference.iter().sum::<f64>() / 36.0;
    let mut errors = Vec::new();
    for passes in ["2", "8", "32"] {
        let b = cornell_glass_blocks(
            &dir,
            &format!("sppm{passes}"),
            &["--method", "sppm", "--photons", "20000", "--passes", passes],
        );
        let mean = b.iter().sum::<f64>() / 36.0;
        let bound = if passes == "32" { 0.03 } else { 0.05 };
        assert!(
            ((mean - ref_mean) / ref_mean).abs() < bound,
            "{passes} passes: mean {mean} against {ref_mean}"
        );
        let err = b
            .iter()
            .zip(&reference)
            .map(|(a, r)| (a - r).abs())
            .sum::<f64>()
            / 36.0
            / ref_mean;
        errors.push(err);
    }
    assert!(
        errors[1] < errors[0] && errors[2] < errors[1] && errors[2] < 0.5 * errors[0],
        "the error should keep falling with the passes: {errors:?}"
    );
}

/// A scattering medium around a point light, inside a grey room: photons
/// scattered by the medium after a bounce fill the volume map, the same on 1
/// and 2 threads.
#[test]
fn media_fill_the_volume_map_the_same_on_any_thread_count() {
    let dir = scratch("photons-volume");
    let scene = dir.join("fog.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\nlight_source { <0, 0, 0> rgb 1 }\n\
         sphere { 0, 3 inverse pigment { rgb 1 } finish { ambient 0 diffuse 0.5 } }\n\
         sphere { 0, 2.9 pigment { rgbt 1 } hollow interior { media { scattering { 1, 0.2 } } } }\n",
    )
    .unwrap();
    let one = bench(&scene, &["--photons", "100000", "--threads", "1"]);
    let two = bench(&scene, &["--photons", "100000", "--threads", "2"]);
    assert_eq!(hash(&one), hash(&two), "{one}\n{two}");
    let volume = field(&one, "volume")[0];
    assert!(volume > 10_000.0, "{one}");
}
