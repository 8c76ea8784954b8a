//! Hostile and broken input, as a careful user or a render service would give
//! it: every case ends in a located error or an image, within bounded time and
//! memory, never a panic, a signal or a run for ever.

use std::path::Path;
use std::process::Output;

use crate::common::{run, scratch, stderr};

/// `luz render SCENE` at 8 × 6 into `out`, with `more` flags.
fn tiny(scene: &Path, out: &Path, more: &[&str]) -> Output {
    let mut a = vec![
        "render",
        scene.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--output",
        out.to_str().unwrap(),
    ];
    a.extend_from_slice(more);
    run(&a)
}

/// `max_trace_level 256` with `adc_bailout 0` among glass and mirrors branches
/// without end; the classic method cuts each camera sample's tree at its limit
/// and says how many it cut.
#[test]
fn an_exploding_ray_tree_is_cut_with_a_warning() {
    let dir = scratch("rel-explode");
    let s = dir.join("explode.pov");
    std::fs::write(
        &s,
        "global_settings { max_trace_level 256 adc_bailout 0 }\n\
         camera { location <0,0,-5> look_at 0 }\n\
         light_source { <5,5,-5> rgb 1 }\n\
         #declare Glass = material { texture { pigment { rgbf <1,1,1,0.9> } finish { reflection 0.5 } } interior { ior 1.5 } }\n\
         sphere { <-0.6,0,0>, 0.8 material { Glass } }\n\
         sphere { <0.6,0,0>, 0.8 material { Glass } }\n\
         box { -6, 6 inverse texture { pigment { rgb 1 } finish { reflection 0.9 } } }\n",
    )
    .unwrap();
    let out = dir.join("e.png");
    let o = tiny(&s, &out, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("camera sample(s) grew past 65536 rays and were cut"),
        "{err}"
    );
    assert!(out.is_file());
}

/// Reading outside the scene's folder, the include and library paths is
/// refused with a located error that names the rule, and nothing of the file
/// appears; `--allow-read` opens a folder.
#[test]
fn reads_outside_the_allowed_folders_are_refused() {
    let dir = scratch("rel-confine");
    let scene_dir = dir.join("scene");
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&scene_dir).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    let secret = elsewhere.join("secret.inc");
    std::fs::write(
        &secret,
        "#declare SECRET_TOKEN_42 = 1;\nsyntax error here\n",
    )
    .unwrap();
    let environ = "../".repeat(24) + "proc/self/environ";
    let relative_secret = "../elsewhere/secret.inc";
    let cases = [
        ("#include \"/etc/passwd\"\n".to_string(), "/etc/passwd"),
        (format!("#include \"{environ}\"\n"), "environ"),
        (format!("#include \"{}\"\n", secret.display()), "secret.inc"),
        (format!("#include \"{relative_secret}\"\n"), "secret.inc"),
        (
            "sphere { 0, 1 pigment { image_map { png \"/etc/hostname\" } } }\n".to_string(),
            "/etc/hostname",
        ),
        (
            "mesh { obj_file \"/etc/passwd\" }\n".to_string(),
            "/etc/passwd",
        ),
    ];
    for (i, (text, name)) in cases.iter().enumerate() {
        let s = scene_dir.join(format!("s{i}.pov"));
        std::fs::write(&s, text).unwrap();
        let o = tiny(&s, &scene_dir.join("o.png"), &[]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{text}: {err}");
        assert!(
            err.contains("refusing to read") && err.contains(name),
            "{text}: {err}"
        );
        assert!(err.contains("--allow-read"), "names the rule: {err}");
        assert!(err.contains(&format!("s{i}.pov:1:")), "located: {err}");
        for leak in ["root:", "PATH=", "SECRET_TOKEN_42", "HOME="] {
            assert!(!err.contains(leak), "{text}: leaks {leak}: {err}");
        }
    }
    // Allowed with --allow-read: the file is read (and its own error shown).
    let s = scene_dir.join("s2.pov");
    let o = tiny(
        &s,
        &scene_dir.join("o.png"),
        &["--allow-read", elsewhere.to_str().unwrap()],
    );
    assert!(stderr(&o).contains("secret.inc:2:"), "{}", stderr(&o));
}

/// Message files go only under the scene's folder, the output's and
/// `--allow-write` folders.
#[test]
fn message_files_outside_the_allowed_folders_are_refused() {
    let dir = scratch("rel-write");
    let s = dir.join("s.pov");
    std::fs::write(&s, "sphere { 0, 1 pigment { rgb 1 } }\n").unwrap();
    let out = dir.join("o.png");
    let other = scratch("rel-write-other");
    let log = other.join("all.log");
    let flag = format!("+GA{}", log.display());
    let args = |more: &[&str]| tiny(&s, &out, more);
    let o = args(&[&flag]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("refusing to write"), "{}", stderr(&o));
    assert!(!log.exists());
    let o = args(&[&flag, "--allow-write", other.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(log.is_file());
    let inside = format!("+GA{}", dir.join("all.log").display());
    assert!(args(&[&inside]).status.success());
}
