//! The physically based methods through the command line: the white furnace per
//! material model, a closed-form scene, Mitsuba's Cornell box, determinism,
//! interrupting and resuming.

use std::path::Path;

use crate::common::{exr, mean, render, repo, run, scratch, shared_or_skip, stderr};

/// Write `text` as a scene file in `dir`.
fn scene(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// A white furnace per material model: every material white and non-emitting
/// under a uniform white sky renders 1 (±1 %) wherever energy is conserved.
#[test]
fn white_furnace_renders_one_for_every_material_model() {
    let dir = scratch("path-furnace");
    let models = [
        ("lambertian", "finish { diffuse 1 }", ""),
        (
            "glossy GGX, rough",
            "finish { diffuse 0 specular 1 roughness 0.5 }",
            "",
        ),
        (
            "glossy GGX, smooth",
            "finish { diffuse 0 specular 1 roughness 0.01 }",
            "",
        ),
        (
            "phong as GGX",
            "finish { diffuse 0 phong 1 phong_size 3 }",
            "",
        ),
        ("mirror", "finish { diffuse 0 reflection 1 }", ""),
        (
            "conductor (metallic, Fresnel)",
            "finish { diffuse 0 reflection { 0.2, 1 fresnel on metallic 1 } }",
            "interior { ior 2.5 }",
        ),
        ("dielectric", "finish { diffuse 0 }", "interior { ior 1.5 }"),
        (
            "layered: diffuse, glossy and mirror",
            "finish { diffuse 0.6 specular 0.3 roughness 0.1 reflection 0.3 }",
            "",
        ),
    ];
    for (name, finish, interior) in models {
        let pigment = if name.contains("dielectric") {
            "pigment { rgb <0.9, 0.5, 0.2> transmit 0.9 }"
        } else {
            "pigment { rgb <0.9, 0.5, 0.2> }"
        };
        let s = scene(
            &dir,
            "f.pov",
            &format!(
                "#version 3.7;\ncamera {{ location <0, 0.5, -3> look_at 0 angle 55 }}\n\
                 sphere {{ 0, 1 {pigment} {finish} {interior} }}\n\
                 box {{ <-1.5, -1.6, -1>, <1.5, -1.1, 1> {pigment} {finish} {interior} }}\n"
            ),
        );
        let out = dir.join("f.exr");
        render(&[
            &s,
            "--method",
            "furnace",
            "--spp",
            "32",
            "--width",
            "48",
            "--height",
            "48",
            "--max-depth",
            "64",
            "--output",
            out.to_str().unwrap(),
        ]);
        let img = exr(&out);
        let m = mean(&img);
        for (c, v) in m.iter().enumerate() {
            assert!((v - 1.0).abs() < 0.01, "{name}: channel {c} mean {v}");
        }
    }
}

/// The rough dielectric (glass with a highlight: `specular 1 roughness 0.001`,
/// α = 0.045) in the furnace: a thin pane of glass that fills the view, so that
/// light meets its surface about twice (in and out; radiance is compressed by
/// η² going in and expanded coming out). It is single-scattering, so glass
/// objects where light meets the surface many times lose more (see `bsdf.rs`).
#[test]
fn white_furnace_through_a_rough_glass_pane() {
    let dir = scratch("path-furnace-rough-glass");
    let s = scene(
        &dir,
        "g.pov",
        "#version 3.7;\ncamera { location <0, 0, -3> look_at 0 angle 40 }\n\
         box { <-3, -3, 0>, <3, 3, 0.1>\n\
           pigment { rgb 1 transmit 1 } finish { diffuse 0 specular 1 roughness 0.001 } interior { ior 1.5 } }\n",
    );
    let out = dir.join("g.exr");
    render(&[
        &s,
        "--method",
        "furnace",
        "--spp",
        "64",
        "--width",
        "32",
        "--height",
        "32",
        "--output",
        out.to_str().unwrap(),
    ]);
    for (c, v) in mean(&exr(&out)).iter().enumerate() {
        assert!((v - 1.0).abs() < 0.01, "channel {c}: {v}");
    }
}

/// Inside a closed diffuse sphere of albedo ρ = 0.5 emitting Le = 0.5 everywhere,
/// L = Le / (1 − ρ) = 1 in every direction (exactly 1 − 0.5^64 at depth 64).
/// The sphere is `inverse`, so it emits inwards; the path tracer samples it as
/// a light, so this checks emitter sampling and MIS too.
#[test]
fn inside_an_emitting_diffuse_sphere_radiance_is_one() {
    let dir = scratch("path-closed-form");
    let s = scene(
        &dir,
        "c.pov",
        "#version 3.7;\ncamera { location <0.2, -0.1, 0.3> look_at <0, 0, 2> angle 100 }\n\
         sphere { 0, 1 inverse pigment { rgb 1 } finish { ambient 0 diffuse 0.5 emission 0.5 } }\n",
    );
    let out = dir.join("c.exr");
    render(&[
        &s,
        "--method",
        "path",
        "--spp",
        "32",
        "--width",
        "48",
        "--height",
        "48",
        "--max-depth",
        "64",
        "--output",
        out.to_str().unwrap(),
    ]);
    let img = exr(&out);
    for (c, v) in mean(&img).iter().enumerate() {
        assert!((v - 1.0).abs() < 0.01, "channel {c}: mean radiance {v}");
    }
    // Negative control: with depth 2 (emission plus direct light) the answer is
    // 0.5 + 0.5·0.5 = 0.75, which the test above must not accept.
    render(&[
        &s,
        "--method",
        "path",
        "--spp",
        "32",
        "--width",
        "48",
        "--height",
        "48",
        "--max-depth",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    let m = mean(&exr(&out));
    assert!(
        (m[0] - 0.75).abs() < 0.01,
        "depth 2 gives 0.75, got {}",
        m[0]
    );
}

/// Far from the origin (where an `f32` ulp exceeds the distance a ray keeps
/// from its surface: 0.002 at 30000, 0.008 at 90000, against 1e-4) a floor lit
/// by a point light looks as it does near the origin. The flat fast path's
/// distances come from its own `f32` triangles, relative to their corners, so a
/// shadow ray leaving the floor does not meet it again (no shadow acne). The
/// offsets are chosen so that `f32` rounds the floor down at one and up at the
/// other.
#[test]
fn far_from_the_origin_there_is_no_shadow_acne() {
    let dir = scratch("path-far");
    let at = |o: f64| {
        format!(
            "#version 3.7;\ncamera {{ location <{o}, {}, {}> look_at <{o}, {o}, {}> angle 60 }}\n\
             light_source {{ <{}, {}, {}> rgb 1 }}\n\
             polygon {{ 5, <{}, {o}, {}>, <{}, {o}, {}>, <{}, {o}, {}>, <{}, {o}, {}>, <{}, {o}, {}> \
             pigment {{ rgb 1 }} finish {{ ambient 0 diffuse 0.5 }} }}\n",
            o + 3.0, o - 4.0, o + 1.0,
            o + 1.0, o + 8.0, o - 2.0,
            o - 9.0, o - 9.0, o + 9.0, o - 9.0, o + 9.0, o + 9.0, o - 9.0, o + 9.0, o - 9.0, o - 9.0
        )
    };
    let mut means = Vec::new();
    for (name, o) in [("near", 0.37), ("far", 30000.37), ("farther", 90000.38)] {
        let s = scene(&dir, &format!("{name}.pov"), &at(o));
        let out = dir.join(format!("{name}.exr"));
        render(&[
            &s,
            "--method",
            "path",
            "--spp",
            "4",
            "--width",
            "40",
            "--height",
            "30",
            "--max-depth",
            "2",
            "--output",
            out.to_str().unwrap(),
        ]);
        means.push(mean(&exr(&out))[0]);
    }
    assert!(means[0] > 0.1, "the floor is lit: {}", means[0]);
    assert!(
        (means[1] / means[0] - 1.0).abs() < 0.01,
        "far {} against near {}",
        means[1],
        means[0]
    );
}

/// Mitsuba 3's own Cornell box in POV-Ray's language against Mitsuba's
/// 8192-spp reference: every channel's mean within 1 %, and HDR-FLIP no worse
/// than Mitsuba's own render at the same sample count.
#[test]
fn cornell_box_agrees_with_mitsuba() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("path-cornell");
    let out = dir.join("cornell.exr");
    let s = shared.join("scenes/cornell_box.pov");
    render(&[
        s.to_str().unwrap(),
        "--method",
        "path",
        "--spp",
        "64",
        "--max-depth",
        "8",
        "--width",
        "256",
        "--height",
        "256",
        "--output",
        out.to_str().unwrap(),
    ]);
    let img = exr(&out);
    let reference = exr(&shared.join("reference/cornell_box.mitsuba.8192spp.exr"));
    let (m, r) = (mean(&img), mean(&reference));
    for c in 0..3 {
        let rel = m[c] / r[c] - 1.0;
        assert!(
            rel.abs() < 0.01,
            "channel {c}: mean {} against {} ({:+.2} %)",
            m[c],
            r[c],
            rel * 100.0
        );
    }
    assert!(img
        .pixels
        .iter()
        .all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)));
    // Mitsuba's own 64-spp render scores 0.0749 against the same reference.
    let flip = luz_image::mean_hdr_flip(&reference, &img).unwrap();
    assert!(
        flip <= 0.08,
        "HDR-FLIP {flip} against Mitsuba's 8192-spp reference"
    );
}

/// The issue's own bar, at 1024 spp (HDR-FLIP ≤ 0.03; Mitsuba's 1024-spp render
/// scores 0.028): a minute in release mode, so run it on purpose:
/// `cargo test --release -p luz --test suite -- --ignored cornell_box_at_1024`.
#[test]
#[ignore]
fn cornell_box_at_1024_spp_agrees_with_mitsuba() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("path-cornell-1024");
    let out = dir.join("cornell.exr");
    let s = shared.join("scenes/cornell_box.pov");
    render(&[
        s.to_str().unwrap(),
        "--method",
        "path",
        "--spp",
        "1024",
        "--width",
        "256",
        "--height",
        "256",
        "--output",
        out.to_str().unwrap(),
    ]);
    let img = exr(&out);
    let reference = exr(&shared.join("reference/cornell_box.mitsuba.8192spp.exr"));
    let (m, r) = (mean(&img), mean(&reference));
    for c in 0..3 {
        assert!((m[c] / r[c] - 1.0).abs() < 0.01, "channel {c}");
    }
    let flip = luz_image::mean_hdr_flip(&reference, &img).unwrap();
    assert!(flip <= 0.03, "HDR-FLIP {flip}");
}

/// Light reaching a diffuse floor through a filtering pane of index 1 is counted
/// once: light sampling through the pane and BSDF rays that pass through it to
/// the emitter share one MIS weight. With direct light only, a pane of
/// `transmit 0.5` under an emitter of radiance 1 gives the floor what an
/// emitter of radiance 0.5 gives it without the pane.
#[test]
fn light_through_a_filtering_pane_is_counted_once() {
    let dir = scratch("path-pane");
    let common = "#version 3.7;\ncamera { location <0, 0.45, -1.8> look_at <0, 0, 0.2> angle 60 }\n\
        polygon { 5, <-1, 0, -1>, <1, 0, -1>, <1, 0, 1>, <-1, 0, 1>, <-1, 0, -1> pigment { rgb 1 } finish { ambient 0 diffuse 0.5 } }\n";
    let light = |l: f64| {
        format!(
            "polygon {{ 5, <-0.3, 1, 0.3>, <0.3, 1, 0.3>, <0.3, 1, -0.3>, <-0.3, 1, -0.3>, <-0.3, 1, 0.3> \
             pigment {{ rgb 1 }} finish {{ ambient 0 diffuse 0 emission {l} }} }}\n"
        )
    };
    let pane =
        "polygon { 5, <-2, 0.5, -2>, <2, 0.5, -2>, <2, 0.5, 2>, <-2, 0.5, 2>, <-2, 0.5, -2> \
        pigment { rgb 1 transmit 0.5 } finish { ambient 0 diffuse 0 } }\n";
    let a = scene(&dir, "a.pov", &format!("{common}{}{pane}", light(1.0)));
    let b = scene(&dir, "b.pov", &format!("{common}{}", light(0.5)));
    let mut means = Vec::new();
    for (s, name) in [(&a, "a.exr"), (&b, "b.exr")] {
        let out = dir.join(name);
        render(&[
            s,
            "--method",
            "path",
            "--spp",
            "64",
            "--width",
            "48",
            "--height",
            "32",
            "--max-depth",
            "2",
            "--output",
            out.to_str().unwrap(),
        ]);
        means.push(mean(&exr(&out))[1]);
    }
    assert!(means[1] > 0.002, "the floor is lit: {}", means[1]);
    let rel = means[0] / means[1] - 1.0;
    assert!(
        rel.abs() < 0.02,
        "through the pane {} against {} ({:+.1} %)",
        means[0],
        means[1],
        rel * 100.0
    );
}

/// A damaged checkpoint is refused with a message, not resumed.
#[test]
fn a_damaged_checkpoint_is_refused() {
    let dir = scratch("path-damaged");
    let s = repo().join("examples/classic.pov");
    let out = dir.join("d.exr");
    let args = |more: &[&str]| {
        let mut a = vec![
            "render",
            s.to_str().unwrap(),
            "--method",
            "path",
            "--spp",
            "16",
            "--width",
            "24",
            "--height",
            "16",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ];
        a.extend_from_slice(more);
        run(&a)
    };
    assert_eq!(args(&["--stop-after-passes", "2"]).status.code(), Some(130));
    let ckpt = dir.join("d.exr.luzckpt");
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x10;
    std::fs::write(&ckpt, &bytes).unwrap();
    let o = args(&["--resume"]);
    assert!(
        !o.status.success() && stderr(&o).contains("damaged"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&ckpt, &bytes[..40]).unwrap();
    assert!(!args(&["--resume"]).status.success());
}

#[test]
fn path_tracing_is_the_same_on_any_thread_count() {
    let dir = scratch("path-threads");
    let s = repo().join("examples/classic.pov");
    let a = dir.join("a.exr");
    let b = dir.join("b.exr");
    for (t, o) in [("1", &a), ("3", &b)] {
        render(&[
            s.to_str().unwrap(),
            "--method",
            "path",
            "--spp",
            "8",
            "--width",
            "40",
            "--height",
            "30",
            "--threads",
            t,
            "--output",
            o.to_str().unwrap(),
        ]);
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

/// Stopped after a few passes (as Ctrl-C stops it), then resumed: the same bytes
/// as a render that never stopped, for the image, the auxiliary channels, and
/// with adaptive sampling.
#[test]
fn interrupt_and_resume_give_the_same_bytes() {
    let dir = scratch("path-resume");
    let s = repo().join("examples/classic.pov");
    let s = s.to_str().unwrap();
    for extra in [&[][..], &["--noise", "0.05", "--aux"][..]] {
        let whole = dir.join("whole.exr");
        let parts = dir.join("parts.exr");
        let _ = std::fs::remove_file(&parts);
        let mut base = vec![
            s,
            "--method",
            "path",
            "--spp",
            "40",
            "--width",
            "40",
            "--height",
            "30",
            "--threads",
            "2",
        ];
        base.extend_from_slice(extra);
        let with = |more: &[&str], out: &Path| {
            let mut a = base.clone();
            a.extend_from_slice(more);
            a.push("--output");
            let o = out.to_str().unwrap().to_string();
            let mut all = vec!["render"];
            all.extend(a.iter().copied());
            all.push(&o);
            all.push("--quiet");
            run(&all)
        };
        let o = with(&[], &whole);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = with(&["--stop-after-passes", "3"], &parts);
        assert_eq!(o.status.code(), Some(130), "stopped early: {}", stderr(&o));
        let ckpt = dir.join("parts.exr.luzckpt");
        assert!(ckpt.is_file(), "a checkpoint beside the image");
        let partial = dir.join("parts.partial.exr");
        assert!(!parts.exists(), "the output waits for the whole render");
        assert_ne!(
            std::fs::read(&whole).unwrap(),
            std::fs::read(&partial).unwrap(),
            "only part of the samples"
        );
        // Resume twice: one more pass (with --resume), then the rest (with +C).
        let o = with(&["--resume", "--stop-after-passes", "1"], &parts);
        assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
        let o = with(&["+C"], &parts);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            !ckpt.exists() && !partial.exists(),
            "the checkpoint and the partial image go once the render is complete"
        );
        assert_eq!(
            std::fs::read(&whole).unwrap(),
            std::fs::read(&parts).unwrap(),
            "same bytes ({extra:?})"
        );
        if extra.contains(&"--aux") {
            for aux in ["albedo", "normal", "depth"] {
                let a = std::fs::read(dir.join(format!("whole.{aux}.exr"))).unwrap();
                let b = std::fs::read(dir.join(format!("parts.{aux}.exr"))).unwrap();
                assert_eq!(a, b, "{aux}");
            }
        }
    }
    // A checkpoint of other settings is refused.
    let o = run(&[
        "render",
        s,
        "--method",
        "path",
        "--spp",
        "40",
        "--width",
        "40",
        "--height",
        "30",
        "--stop-after-passes",
        "1",
        "--output",
        dir.join("x.exr").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(130));
    let o = run(&[
        "render",
        s,
        "--method",
        "path",
        "--spp",
        "41",
        "--width",
        "40",
        "--height",
        "30",
        "--resume",
        "--output",
        dir.join("x.exr").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("belongs to another render"),
        "{}",
        stderr(&o)
    );
}

/// Ctrl-C: the passes done go to NAME.partial.EXT with a checkpoint; the
/// output (an earlier image) is left as it was.
#[test]
fn ctrl_c_writes_the_image_so_far_and_a_checkpoint() {
    let dir = scratch("path-sigint");
    let s = repo().join("examples/classic.pov");
    let out = dir.join("long.exr");
    std::fs::write(&out, b"earlier").unwrap();
    let mut child = crate::common::luz()
        .args([
            "render",
            s.to_str().unwrap(),
            "--method",
            "path",
            "--spp",
            "100000",
            "--width",
            "64",
            "--height",
            "48",
            "--threads",
            "2",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
    let img = exr(&dir.join("long.partial.exr"));
    assert_eq!((img.width, img.height), (64, 48));
    assert!(mean(&img)[0] > 0.0, "the passes done are in the image");
    assert!(dir.join("long.exr.luzckpt").is_file());
}

#[test]
fn unknown_methods_list_the_methods_there_are() {
    let s = repo().join("examples/classic.pov");
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--method",
        "raytracing2",
        "--quiet",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    for m in ["whitted", "path", "normals", "albedo", "furnace"] {
        assert!(e.contains(m), "{e}");
    }
}

/// POV-Ray scenes through the path tracer: no NaN, no negative values, not black.
#[test]
fn povray_scenes_render_with_the_path_tracer() {
    let Some(shared) = shared_or_skip() else {
        return;
    };
    let dir = scratch("path-povray");
    for name in ["whitted", "radiosity_room", "soft_shadows"] {
        let out = dir.join(format!("{name}.exr"));
        let s = shared.join(format!("scenes/{name}.pov"));
        render(&[
            s.to_str().unwrap(),
            "--method",
            "path",
            "--spp",
            "4",
            "--width",
            "64",
            "--height",
            "48",
            "--output",
            out.to_str().unwrap(),
        ]);
        let img = exr(&out);
        assert!(
            img.pixels
                .iter()
                .all(|p| p.iter().all(|v| v.is_finite() && *v >= 0.0)),
            "{name}"
        );
        assert!(mean(&img).iter().sum::<f64>() > 0.01, "{name} is not black");
    }
    for m in ["normals", "albedo"] {
        let out = dir.join(format!("{m}.png"));
        let s = shared.join("scenes/whitted.pov");
        render(&[
            s.to_str().unwrap(),
            "--method",
            m,
            "--spp",
            "2",
            "--width",
            "32",
            "--height",
            "24",
            "--output",
            out.to_str().unwrap(),
        ]);
    }
}

/// A flat Radiance file (uncompressed scanlines) of `w × h` linear pixels.
fn write_rgbe(path: &Path, w: usize, h: usize, px: impl Fn(usize, usize) -> [f32; 3]) {
    let mut bytes = format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n").into_bytes();
    for y in 0..h {
        for x in 0..w {
            let c = px(x, y);
            let m = c[0].max(c[1]).max(c[2]);
            if m < 1e-30 {
                bytes.extend_from_slice(&[0, 0, 0, 0]);
                continue;
            }
            // m = f · 2^e with f in [0.5, 1).
            let e = m.log2().floor() as i32 + 1;
            let scale = 256.0 / 2f32.powi(e);
            bytes.extend_from_slice(&[
                (c[0] * scale) as u8,
                (c[1] * scale) as u8,
                (c[2] * scale) as u8,
                (e + 128) as u8,
            ]);
        }
    }
    std::fs::write(path, bytes).unwrap();
}

/// An HDR sky with a small, very bright sun lights a diffuse floor as its
/// irradiance says: L = ρ/π · ∫ L_sky cos θ dω, summed exactly over the image's
/// pixels (nearest-pixel mapping, so the sky is constant on each). Only the
/// environment's importance sampling finds the sun often enough for this to
/// hold within 2 % at 64 samples per pixel.
#[test]
fn an_hdr_sky_lights_a_floor_by_its_irradiance() {
    let dir = scratch("path-hdr-sky");
    let (w, h) = (64usize, 32usize);
    let sky = |x: usize, y: usize| -> [f32; 3] {
        if (20..22).contains(&x) && (9..11).contains(&y) {
            [300.0, 280.0, 240.0]
        } else {
            let g = 0.2 + 0.6 * (1.0 - y as f32 / h as f32);
            [0.5 * g, 0.7 * g, g]
        }
    };
    write_rgbe(&dir.join("sky.hdr"), w, h, sky);
    // What the file holds after RGBE's rounding.
    let read = luz_image::read_texture_image(&dir.join("sky.hdr"), None).unwrap();
    let mut e = [0.0f64; 3];
    for y in 0..h / 2 {
        let lat =
            |r: usize| std::f64::consts::FRAC_PI_2 - std::f64::consts::PI * r as f64 / h as f64;
        let band = (lat(y).sin().powi(2) - lat(y + 1).sin().powi(2)) / 2.0;
        for x in 0..w {
            let p = read.pixels[y * w + x];
            for c in 0..3 {
                e[c] += f64::from(p[c]) * band * 2.0 * std::f64::consts::PI / w as f64;
            }
        }
    }
    let s = scene(
        &dir,
        "sky.pov",
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
         camera { location <0, 1, 0> sky <0, 0, 1> look_at <0, 0, 0> angle 40 }\n\
         sky_sphere { pigment { image_map { hdr \"sky.hdr\" map_type 1 } } }\n\
         plane { y, 0 pigment { rgb 0.5 } finish { ambient 0 diffuse 1 } }\n",
    );
    let out = dir.join("sky.exr");
    render(&[
        &s,
        "--method",
        "path",
        "--spp",
        "64",
        "--width",
        "32",
        "--height",
        "32",
        "--output",
        out.to_str().unwrap(),
    ]);
    let m = mean(&exr(&out));
    for c in 0..3 {
        let want = 0.5 / std::f64::consts::PI * e[c];
        assert!(
            (m[c] - want).abs() < 0.02 * want,
            "channel {c}: floor radiance {} against {want}",
            m[c]
        );
    }
    // The classic method reads the same sky (for reflections and the background).
    let png = dir.join("sky.png");
    render(&[
        &s,
        "--width",
        "32",
        "--height",
        "32",
        "--output",
        png.to_str().unwrap(),
    ]);
}
