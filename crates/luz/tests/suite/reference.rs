//! Renders of the shared test scenes against POV-Ray 3.7's reference images,
//! by NVIDIA's FLIP (LDR, default viewing conditions): mean FLIP ≤ 0.05, the
//! bound the issue sets (POV-Ray against itself with AA on and off: 0.005 to
//! 0.077). A heat map of the difference is written next to the render on failure.

use crate::common::{povray_includes, run, scratch, shared_or_skip, stderr};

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
