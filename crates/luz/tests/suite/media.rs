//! Participating media in the physically based methods, through the command
//! line: a slab's transmittance, single scattering against its closed form,
//! the classic and path methods agreeing on godrays.pov's medium, and the
//! photon and path methods on the whole scene.

use crate::common::{exr, mean, mean_of, render, scratch, shared_or_skip};

/// Renders `scene` into the EXR file `out` with the groups of flags
/// `args`; the image's mean.
fn rendered_mean(scene: &str, out: &std::path::Path, args: &[&[&str]]) -> [f64; 3] {
    let mut all = vec![scene, "--output", out.to_str().unwrap()];
    for a in args {
        all.extend_from_slice(a);
    }
    render(&all);
    mean(&exr(out))
}

/// An emitter of radiance 1 seen through a slab of absorbing medium 2 deep
/// renders `exp(−σa · 2)` per channel, to 0.5 % (the path tracer's delta
/// tracking; depth 1 sees emitters only, and the slab's clear faces are no
/// bounce). The camera's angle is 2° so that every ray crosses the slab
/// within 0.02 % of its depth.
#[test]
fn the_path_tracer_sees_exp_of_minus_sigma_d_through_a_slab() {
    let dir = scratch("media-slab");
    let scene = dir.join("slab.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\ncamera { location <0, 0, -5> look_at <0, 0, 0> angle 2 }\n\
         box { <-10, -10, -1>, <10, 10, 1> pigment { rgbt 1 } hollow\n\
           interior { media { absorption <0.5, 1, 0.25> } } }\n\
         plane { -z, -3 pigment { rgb 1 } finish { ambient 0 diffuse 0 emission 1 } }\n",
    )
    .unwrap();
    let out = dir.join("slab.exr");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    render(&[
        s,
        "--method",
        "path",
        "--spp",
        "1024",
        "--max-depth",
        "1",
        "--width",
        "64",
        "--height",
        "48",
        "--output",
        o,
    ]);
    // 3.1·10⁶ paths: the green channel (σ = the majorant) passes only paths
    // with no collision at all, a standard error of 0.14 %.
    let m = mean(&exr(&out));
    for (c, sigma) in [0.5f64, 1.0, 0.25].iter().enumerate() {
        let want = (-sigma * 2.0).exp();
        let err = (m[c] - want).abs() / want;
        eprintln!("slab, channel {c}: {} against {want}", m[c]);
        assert!(err < 0.005, "channel {c}: {} against {want}", m[c]);
    }
}

/// Single scattering of an isotropic medium (a cube of side 4, σs = 0.3)
/// lit by a point light above it: the centre pixel's radiance is
/// `∫ σs · C · exp(−σt·(s_in + s_light)) dz` along the camera ray, to 1.5 %
/// (the path tracer at depth 2: camera, one scattering, the light; POV-Ray's
/// light colour C scatters as C, see `volume.rs`).
#[test]
fn the_path_tracer_scatters_once_as_the_closed_form_says() {
    let dir = scratch("media-single");
    let scene = dir.join("single.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\ncamera { location <0, 0, -3> look_at <0, 0, 0> angle 60 }\n\
         light_source { <0, 3, 0> color rgb 1 }\n\
         box { <-2, -2, -2>, <2, 2, 2> pigment { rgbt 1 } hollow\n\
           interior { media { scattering { 1, rgb 0.3 } } } }\n",
    )
    .unwrap();
    let out = dir.join("single.exr");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    render(&[
        s,
        "--method",
        "path",
        "--spp",
        "1024",
        "--max-depth",
        "2",
        "--width",
        "80",
        "--height",
        "60",
        "--output",
        o,
    ]);
    let got = mean_of(&exr(&out), 38, 42, 28, 32)[0];
    // Along z from −2 to 2 (x = y = 0): in the cube for z + 2 before, and for
    // 2/3 of the way to the light (it leaves the cube's top at y = 2).
    let n = 100_000;
    let want: f64 = (0..n)
        .map(|i| {
            let z = -2.0 + 4.0 * (i as f64 + 0.5) / n as f64;
            let to_light = (2.0 / 3.0) * (9.0 + z * z).sqrt();
            0.3 * (-0.3 * ((z + 2.0) + to_light)).exp() * 4.0 / n as f64
        })
        .sum();
    eprintln!("single scattering: {got} against {want}");
    assert!((got - want).abs() / want < 0.015, "{got} against {want}");
}

/// godrays.pov's medium alone (every surface black, so only the medium's light
/// is seen): the classic method (POV-Ray's method 3 in 3.8's exact form, by
/// `#version 3.8`, its samples raised from 40 to 200 so that the thin shafts
/// between the slats are resolved; measured −1.4 %, −2.4 % in 3.7's form) and the
/// path tracer at depth 2 (single scattering, as the classic method computes
/// it) agree within 3 % in the image's mean.
#[test]
fn classic_and_path_agree_on_the_godrays_medium() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let text = std::fs::read_to_string(shared.join("scenes/godrays.pov")).unwrap();
    let black = "finish { ambient 0 diffuse 0 }";
    let text = text
        .replace("finish { ambient 0.02 diffuse 0.7 }", black)
        .replace("finish { ambient 0.02 diffuse 0.8 }", black)
        .replace(
            "pigment { color rgb 0.3 }",
            &format!("pigment {{ color rgb 0.3 }} {black}"),
        )
        .replace("samples 40", "samples 200")
        .replace("#version 3.7;", "#version 3.8;");
    assert_eq!(text.matches(black).count(), 3, "godrays.pov has changed");
    assert!(text.contains("#version 3.8;"), "godrays.pov has changed");
    let dir = scratch("media-godrays");
    let scene = dir.join("medium.pov");
    std::fs::write(&scene, text).unwrap();
    let s = scene.to_str().unwrap();
    let size = ["--width", "160", "--height", "120"];
    let c = rendered_mean(
        s,
        &dir.join("classic.exr"),
        &[&size[..], &["--antialias", "0"]],
    )[0];
    let path = ["--method", "path", "--spp", "512", "--max-depth", "2"];
    let p = rendered_mean(s, &dir.join("path.exr"), &[&size[..], &path])[0];
    eprintln!(
        "godrays medium: classic {c}, path {p} ({:+.2} %)",
        (c / p - 1.0) * 100.0
    );
    assert!(c > 1e-4, "the shafts are lit: {c}");
    assert!((c - p).abs() / p < 0.03, "classic {c} against path {p}");
}

/// godrays.pov whole (its medium, the room's light bounced around, the
/// spotlight through the slats): the photon method (a million photons, the
/// volume map and final gathering) and the path tracer agree within 3 % in the
/// image's mean (measured −0.8 %).
#[test]
fn photon_and_path_agree_on_godrays() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let scene = shared.join("scenes/godrays.pov");
    let s = scene.to_str().unwrap();
    let dir = scratch("media-godrays-photon");
    let size = ["--width", "80", "--height", "60"];
    let photon = ["--method", "photon", "--photons", "1000000", "--spp", "128"];
    let f = rendered_mean(s, &dir.join("photon.exr"), &[&size[..], &photon]);
    let path = ["--method", "path", "--spp", "512"];
    let p = rendered_mean(s, &dir.join("path.exr"), &[&size[..], &path]);
    for c in 0..3 {
        eprintln!(
            "godrays, channel {c}: photon {} against path {}",
            f[c], p[c]
        );
        assert!(
            (f[c] - p[c]).abs() / p[c] < 0.03,
            "channel {c}: photon {} against path {}",
            f[c],
            p[c]
        );
    }
}

/// A ball of scattering medium over a white floor and a wall, lit by a point
/// light: `--method sppm` (camera paths and photons flying through the
/// medium, volume visible points with their own shrinking radius) against the
/// path tracer, each channel's mean within 3 % (measured −0.4 %, −1.0 %,
/// −1.0 % against 8192 spp; SPPM without media came out 7–12 % dark).
#[test]
fn sppm_and_path_agree_on_a_scattering_ball() {
    let dir = scratch("media-sppm-ball");
    let scene = dir.join("ball.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n\
         camera { location <0, 1.5, -5> look_at <0, 0.9, 0> angle 45 }\n\
         light_source { <2, 4, -3> color rgb 0.3 }\n\
         plane { y, 0 pigment { color rgb 0.8 } finish { ambient 0 diffuse 1 } }\n\
         plane { z, 2 pigment { color rgb 0.8 } finish { ambient 0 diffuse 1 } }\n\
         sphere { <0, 1, 0>, 1 hollow pigment { color rgbt 1 } finish { ambient 0 diffuse 0 }\n\
           interior { media { scattering { 1, rgb <0.9, 0.6, 0.3> } } } }\n",
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    let size = ["--width", "48", "--height", "36"];
    let path = ["--method", "path", "--spp", "512"];
    let p = rendered_mean(s, &dir.join("path.exr"), &[&size[..], &path]);
    let sppm = ["--method", "sppm", "--photons", "50000", "--passes", "128"];
    let q = rendered_mean(s, &dir.join("sppm.exr"), &[&size[..], &sppm]);
    for c in 0..3 {
        eprintln!("ball, channel {c}: sppm {} against path {}", q[c], p[c]);
        assert!(
            (q[c] - p[c]).abs() / p[c] < 0.03,
            "channel {c}: sppm {} against path {}",
            q[c],
            p[c]
        );
    }
}
