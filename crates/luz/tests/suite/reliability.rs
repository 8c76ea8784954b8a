//! Hostile and broken input, as a careful user or a render service would give
//! it: every case ends in a located error or an image, within bounded time and
//! memory, never a panic, a signal or a run for ever.

use std::path::Path;
use std::process::Output;

use crate::common::{run, scratch, stderr};

/// The address space the cases run in (`ulimit -v`): 6 GB.
const ADDRESS_SPACE: u64 = 6 << 30;

/// `luz args` in an address space of [`ADDRESS_SPACE`].
fn limited(args: &[&str]) -> Output {
    let mut cmd = crate::common::luz();
    cmd.args(args);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: between fork and exec only setrlimit runs, on a local value.
        unsafe {
            cmd.pre_exec(|| {
                let r = libc::rlimit {
                    rlim_cur: ADDRESS_SPACE as libc::rlim_t,
                    rlim_max: ADDRESS_SPACE as libc::rlim_t,
                };
                libc::setrlimit(libc::RLIMIT_AS, &r);
                Ok(())
            });
        }
    }
    cmd.output().expect("luz runs")
}

/// `luz render SCENE` at 8 × 6 into `out`, with `more` flags, in 6 GB of
/// address space.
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
    limited(&a)
}

/// Glass between mirrors with `max_trace_level 256` and `adc_bailout 0`: a ray
/// tree that branches without end.
const EXPLODING: &str = "global_settings { max_trace_level 256 adc_bailout 0 }\n\
     camera { location <0,0,-5> look_at 0 }\n\
     light_source { <5,5,-5> rgb 1 }\n\
     #declare Glass = material { texture { pigment { rgbf <1,1,1,0.9> } finish { reflection 0.5 } } interior { ior 1.5 } }\n\
     sphere { <-0.6,0,0>, 0.8 material { Glass } }\n\
     sphere { <0.6,0,0>, 0.8 material { Glass } }\n\
     box { -6, 6 inverse texture { pigment { rgb 1 } finish { reflection 0.9 } } }\n";

/// `max_trace_level 256` with `adc_bailout 0` among glass and mirrors branches
/// without end; the classic method cuts each camera sample's tree at its limit
/// and says how many it cut.
#[test]
fn an_exploding_ray_tree_is_cut_with_a_warning() {
    let dir = scratch("rel-explode");
    let s = dir.join("explode.pov");
    std::fs::write(&s, EXPLODING).unwrap();
    let out = dir.join("e.png");
    let o = tiny(&s, &out, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("camera sample(s) grew past 65536 rays") && err.contains("were cut there"),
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

/// A write cut short by a file-size limit (`ulimit -f`) is an error, leaves the
/// earlier image byte-identical and no temporary behind.
#[cfg(unix)]
#[test]
fn a_write_that_fails_half_way_keeps_the_earlier_image() {
    let dir = scratch("rel-fsize");
    let scene = crate::common::repo().join("examples/classic.pov");
    let out = dir.join("prev.png");
    let o = tiny(&scene, &out, &["--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(&out).unwrap();
    let luz = env!("CARGO_BIN_EXE_luz");
    let o = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 16; exec '{luz}' render '{}' --width 800 --height 600 --output '{}' --quiet",
            scene.display(),
            out.display()
        ))
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "an error, not a signal: {err}");
    assert!(
        err.contains("File too large") && err.contains("is as it was"),
        "{err}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), before, "the earlier image");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(left.len(), 1, "no temporary left: {left:?}");
}

/// Extreme values reach no output as NaN or infinity: samples that are not
/// finite are dropped and counted, values beyond a format's range clamp with
/// a warning; literals beyond a double's range are located warnings.
#[test]
fn extreme_values_write_only_finite_pixels_and_say_so() {
    let dir = scratch("rel-numbers");
    let base = "camera { location <0,0,-5> look_at 0 }\n";
    let cases = [
        (
            "light_source { <5,5,-5> rgb 1 }\nsphere { 0, 1 pigment { rgb 1e400 } }\n",
            &["beyond the range of a double", "dropped to black"][..],
        ),
        (
            "#declare A = 1e400;\nlight_source { <5,5,-5> rgb 1 }\nsphere { 0, 1 pigment { rgb A - A } }\n",
            &["dropped to black", "samples dropped (not finite):"][..],
        ),
        (
            "light_source { <5,5,-5> rgb 1e300 }\nsphere { 0, 1 pigment { rgb 1 } }\n",
            &["were written as that number"][..],
        ),
        (
            "light_source { <5,5,-5> rgb 1 }\nfog { distance 2 color rgb 1e300 }\nsphere { 0, 1 pigment { rgb 1e300 } }\n",
            &["were written as that number"][..],
        ),
    ];
    for (i, (text, expect)) in cases.iter().enumerate() {
        let s = dir.join(format!("n{i}.pov"));
        std::fs::write(&s, format!("{base}{text}")).unwrap();
        for (name, more) in [("f32", &[][..]), ("half", &["+FE16"][..])] {
            let out = dir.join(format!("n{i}{name}.exr"));
            let o = tiny(&s, &out, more);
            let err = stderr(&o);
            assert!(o.status.success(), "{text}: {err}");
            for e in *expect {
                assert!(err.contains(e), "{text} ({name}): wants `{e}`: {err}");
            }
            let img = luz_image::read_exr_rgb32(&out).expect("an EXR");
            assert!(
                img.pixels.iter().flatten().all(|c| c.is_finite()),
                "{text} ({name}): only finite pixels"
            );
        }
    }
}

/// POV-Ray's warnings for degenerate cameras and an empty scene (and luz's for a
/// zero direction, where POV-Ray says nothing); none counts as a missing feature.
#[test]
fn degenerate_cameras_and_empty_scenes_are_warned_about() {
    let dir = scratch("rel-camera");
    let light = "light_source { <5,5,-5> rgb 1 }\nsphere { 0, 1 pigment { rgb 1 } }\n";
    let cases = [
        (
            format!("camera {{ location <0,0,-5> direction z up z }}\n{light}"),
            "Camera vectors are not perpendicular",
        ),
        (
            format!("camera {{ location <0,5,0> look_at 0 }}\n{light}"),
            "sky direction should be different",
        ),
        (
            format!("camera {{ location <0,0,-5> direction <0,0,0> }}\n{light}"),
            "direction vector is zero",
        ),
        (String::new(), "No objects in scene."),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let s = dir.join(format!("c{i}.pov"));
        std::fs::write(&s, text).unwrap();
        let o = tiny(&s, &dir.join("c.png"), &["--strict"]);
        let err = stderr(&o);
        assert!(o.status.success(), "--strict accepts it: {err}");
        assert!(err.contains(want), "{text}: {err}");
        assert!(!err.contains("not done by luz"), "{err}");
    }
    // A well-formed camera says nothing.
    let s = dir.join("ok.pov");
    std::fs::write(
        &s,
        format!("camera {{ location <1,2,-5> look_at 0 angle 40 }}\n{light}"),
    )
    .unwrap();
    let o = tiny(&s, &dir.join("c.png"), &[]);
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
}

/// A `union` nested 10000 deep by a `#declare` loop: each level shares the one
/// below instead of copying it, so it parses in linear time and renders as
/// POV-Ray renders it.
#[test]
fn a_union_nested_ten_thousand_deep_renders() {
    let dir = scratch("rel-deep-union");
    let s = dir.join("u.pov");
    std::fs::write(
        &s,
        "#declare U = sphere { 0, 1 }\n#declare I = 0;\n#while (I < 10000)\n\
         #declare U = union { object { U } sphere { <I*0.001, 0, 0>, 0.5 } }\n\
         #declare I = I + 1;\n#end\n\
         camera { location <0,0,-5> look_at 0 }\nlight_source { <5,5,-5> rgb 1 }\n\
         object { U pigment { rgb 1 } }\n",
    )
    .unwrap();
    let out = dir.join("u.png");
    let o = tiny(&s, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("(10001 objects)"), "{}", stderr(&o));
    let img = luz_image::read_png(&out).unwrap();
    assert!(img.pixels.iter().any(|p| p[0] > 25), "the spheres are lit");
}

/// Sample counts that would run for ever are clamped with located warnings.
#[test]
fn endless_sample_counts_are_clamped_with_warnings() {
    let dir = scratch("rel-samples");
    let s = dir.join("a.pov");
    std::fs::write(
        &s,
        "light_source { <5,5,-5>, 1 area_light x, y, 1e400, 100000 }\n\
         sphere { 0, 1 pigment { rgb 1 } }\nplane { y, -1 pigment { rgb 1 } }\n\
         camera { location -5*z look_at 0 aperture 0.1 blur_samples 1e9 }\n",
    )
    .unwrap();
    let o = tiny(&s, &dir.join("a.png"), &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("a.pov:1:") && err.contains("taken as at most 256"),
        "{err}"
    );
    assert!(
        err.contains("a.pov:4:") && err.contains("taken as at most 4096"),
        "{err}"
    );
}

/// Every mutated scene the harness once found failing (kept in
/// `tests/fuzz-cases`) now ends by itself: an image, a located error, or a
/// located stop at `--max-time`.
#[test]
fn the_mutated_scenes_that_once_failed_now_end_by_themselves() {
    let (Some(scenes), Some(inc)) = (
        crate::common::povray_scenes(),
        crate::common::povray_includes(),
    ) else {
        return;
    };
    let cases = crate::common::repo().join("crates/luz/tests/fuzz-cases");
    let dir = scratch("rel-fuzz-cases");
    let mut files: Vec<_> = std::fs::read_dir(&cases)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "pov"))
        .collect();
    files.sort();
    assert!(files.len() >= 3);
    for f in files {
        // FOLDER--SUB--SCENE--seedS-caseK.pov: the original's folder.
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let parts: Vec<&str> = name.split("--").collect();
        let folder = scenes.join(parts[..parts.len() - 2].join("/"));
        assert!(folder.is_dir(), "{}", folder.display());
        let o = run(&[
            "render",
            f.to_str().unwrap(),
            "--width",
            "32",
            "--height",
            "24",
            "--threads",
            "1",
            "--include-path",
            folder.to_str().unwrap(),
            "--include-path",
            inc.to_str().unwrap(),
            "--max-time",
            "5",
            "--output",
            dir.join("out.png").to_str().unwrap(),
        ]);
        assert!(
            matches!(o.status.code(), Some(0 | 1 | 124)),
            "{name}: {:?} {}",
            o.status,
            stderr(&o)
        );
    }
}

/// A short run of the mutation harness over POV-Ray's sample scenes: no panic,
/// no signal, no run past the limits (`luz fuzz`, as CI runs it).
#[test]
fn a_short_mutation_run_finds_no_failure() {
    let Some(scenes) = crate::common::povray_scenes() else {
        return;
    };
    let keep = scratch("rel-fuzz-run");
    let o = run(&[
        "fuzz",
        "--corpus",
        scenes.to_str().unwrap(),
        "--count",
        "40",
        "--seed",
        "11",
        "--timeout",
        "60",
        "--max-time",
        "20",
        "--jobs",
        "2",
        "--keep",
        keep.to_str().unwrap(),
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    assert!(out.contains("40 mutated scenes"), "{out}");
}

/// `--max-time` stops a parse that would take minutes where it is, with a
/// located message and exit code 124.
#[test]
fn max_time_stops_a_long_parse_with_a_located_message() {
    let dir = scratch("rel-max-time");
    let s = dir.join("slow.pov");
    std::fs::write(
        &s,
        "#macro Slow(N) #local S = 0; #local K = 0; #while (K < N) #local S = S + sin(K); #local K = K + 1; #end S #end\n\
         #declare I = 0;\n#while (I < 1000000)\n  #declare X = Slow(1000);\n  #declare I = I + 1;\n#end\n",
    )
    .unwrap();
    let o = tiny(&s, &dir.join("s.png"), &["--max-time", "1"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(124), "{err}");
    assert!(
        err.contains("stopped at the --max-time limit while parsing"),
        "{err}"
    );
    assert!(err.contains("slow.pov:"), "located: {err}");
}

/// Macro calls count with loop iterations towards the guard against endless
/// loops: a loop of three macro calls per turn stops after a quarter of the turns.
#[test]
fn macro_calls_count_towards_the_loop_guard() {
    let dir = scratch("rel-macro-guard");
    let s = dir.join("m.pov");
    std::fs::write(
        &s,
        "#macro M() 1 #end\n#declare I = 0;\n#while (I < 15)\n  #declare A = M() + M() + M();\n  #declare I = I - 1;\n#end\n",
    )
    .unwrap();
    let o = tiny(&s, &dir.join("m.png"), &["--max-loop-iterations", "4000"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("more than 4000 loop iterations and macro calls"),
        "{err}"
    );
}

/// One memory budget: what grows past it is a located error, never an abort.
#[test]
fn the_memory_budget_stops_what_grows_with_located_errors() {
    let dir = scratch("rel-budget");
    let cases = [
        (
            "#declare I = 0;\n#while (1)\n  sphere { <I, 0, 0>, 1 }\n  #declare I = I + 1;\n#end\n",
            "past the memory budget",
        ),
        (
            "#declare A = array[67108864];\n",
            "an array of [67108864] elements needs about",
        ),
        (
            "#declare S = \"x\";\n#while (1)\n  #declare S = concat(S, S);\n#end\n",
            "a string of more than 16 MB is refused",
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let s = dir.join(format!("b{i}.pov"));
        std::fs::write(&s, text).unwrap();
        let o = tiny(&s, &dir.join("b.png"), &["--max-memory", "64M"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{text}: {err}");
        assert!(
            err.contains(want) && err.contains(&format!("b{i}.pov:")),
            "{text}: {err}"
        );
    }
    // Six arrays of the largest size, under the default budget of a 6 GB
    // address space: the first that does not fit is the error.
    let s = dir.join("six.pov");
    let six: String = (1..=6)
        .map(|i| format!("#declare A{i} = array[67108864];\n"))
        .collect();
    std::fs::write(&s, six).unwrap();
    let o = tiny(&s, &dir.join("b.png"), &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("six.pov:") && err.contains("memory budget"),
        "{err}"
    );
    // An include file too large for the budget is refused before it is read.
    let big = dir.join("big.inc");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(1 << 30).unwrap();
    let s = dir.join("inc.pov");
    std::fs::write(&s, "#include \"big.inc\"\n").unwrap();
    let o = tiny(&s, &dir.join("b.png"), &["--max-memory", "64M"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("include file") && err.contains("memory budget"),
        "{err}"
    );
    let _ = std::fs::remove_file(&big);
    // An image too large for the budget, before anything is rendered.
    let o = limited(&[
        "render",
        s.to_str().unwrap(),
        "--width",
        "65536",
        "--height",
        "65536",
        "--output",
        dir.join("b.png").to_str().unwrap(),
    ]);
    assert!(
        stderr(&o).contains("a 65536x65536 image needs about"),
        "{}",
        stderr(&o)
    );
    assert!(!o.status.success());
}

/// SIGTERM while a tile never finishes (an exploding ray tree): the render
/// stops within moments, keeps what it finished and says so.
#[cfg(unix)]
#[test]
fn sigterm_stops_a_render_whose_tiles_never_finish() {
    let dir = scratch("rel-sigterm");
    let s = dir.join("explode.pov");
    std::fs::write(&s, EXPLODING).unwrap();
    let mut child = crate::common::luz()
        .args([
            "render",
            s.to_str().unwrap(),
            "--width",
            "640",
            "--height",
            "480",
            "--threads",
            "2",
            "--output",
            dir.join("e.png").to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    let asked = std::time::Instant::now();
    let killed = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let _ = child.wait();
    let waited = asked.elapsed();
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("e.partial.png"), "{err}");
    // Generous for a loaded test machine; before, it ran on for minutes.
    assert!(waited.as_secs_f64() < 10.0, "stopped after {waited:?}");
}

/// POV-Ray's shell-out hooks run only with `--allow-shell`: without it a render whose
/// .ini file asks for a command is refused before anything runs; with it the hooks
/// run around the scene and each frame with POV-Ray's substitutions, and a return
/// action skips frames.
#[test]
fn shell_commands_run_only_when_allowed() {
    let dir = scratch("rel-shell");
    let s = dir.join("anim.pov");
    std::fs::write(
        &s,
        "camera { location <0,0,-3> look_at 0 }\nlight_source { <2,2,-2> rgb 1 }\n\
         sphere { <clock,0,0>, 1 pigment { rgb 1 } }\n",
    )
    .unwrap();
    let log = dir.join("log.txt");
    let ini = dir.join("hooks.ini");
    let l = log.to_str().unwrap();
    std::fs::write(
        &ini,
        format!(
            "Initial_Frame=1\nFinal_Frame=3\n\
             Pre_Scene_Command=echo pre-scene %s >> {l}\n\
             Pre_Frame_Command=test %n -ne 2\nPre_Frame_Return=s\n\
             Post_Frame_Command=echo post-frame %n %k %wx%h %o 100%% >> {l}\n\
             Post_Scene_Command=echo post-scene >> {l}\n"
        ),
    )
    .unwrap();
    let out = dir.join("a.png");
    let args = |allow: bool| {
        let mut a = vec![
            "render",
            s.to_str().unwrap(),
            ini.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "6",
            "--output",
            out.to_str().unwrap(),
        ];
        if allow {
            a.push("--allow-shell");
        }
        a
    };
    let refused = run(&args(false));
    let err = stderr(&refused);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(
        err.contains("Pre_Scene_Command") && err.contains("--allow-shell"),
        "{err}"
    );
    assert!(!log.exists() && !dir.join("a1.png").exists());

    let allowed = run(&args(true));
    assert!(allowed.status.success(), "{}", stderr(&allowed));
    let text = std::fs::read_to_string(&log).unwrap();
    let a1 = dir.join("a1.png");
    let a3 = dir.join("a3.png");
    assert_eq!(
        text,
        format!(
            "pre-scene anim\npost-frame 1 0.000000 8x6 {} 100%\npost-frame 3 1.000000 8x6 {} 100%\npost-scene\n",
            a1.display(),
            a3.display()
        )
    );
    // Frame 2 was skipped by its pre-frame hook's return action.
    assert!(a1.is_file() && a3.is_file() && !dir.join("a2.png").exists());
}

/// Memory made while rendering counts against the budget too: a radiosity solution
/// whose form-factor table would pass `--max-memory` stops with an error naming it
/// (and what to change), not an allocation abort.
#[test]
fn a_radiosity_solution_over_the_memory_budget_is_an_error() {
    let dir = scratch("rel-rad-budget");
    let s = dir.join("room.pov");
    std::fs::write(
        &s,
        "camera { location <0,0,-2.5> look_at 0 }\n\
         box { -1, 1 inverse pigment { rgb 0.7 } }\n\
         box { <-0.3,0.98,-0.3>, <0.3,0.99,0.3> pigment { rgb 1 } finish { emission 5 } }\n\
         sphere { <0,-0.6,0>, 0.4 pigment { rgb <0.8,0.3,0.2> } }\n",
    )
    .unwrap();
    let out = dir.join("r.png");
    let o = tiny(
        &s,
        &out,
        &[
            "--method",
            "radiosity",
            "--patch-size",
            "0.02",
            "--max-memory",
            "40M",
        ],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("form-factor table") && err.contains("--max-memory"),
        "{err}"
    );
    assert!(!out.exists());
}

/// An image map whose header promises more pixels than the memory budget can
/// decode is refused at its name, from the header, before the pixels are
/// allocated (a small file that inflates to gigabytes is no abort).
#[test]
fn an_image_map_larger_than_the_budget_is_refused_from_its_header() {
    let dir = scratch("rel-image-budget");
    let side = 4096;
    luz_image::write_png_rgb8(
        dir.join("big.png"),
        side,
        side,
        &vec![128u8; side * side * 3],
    )
    .unwrap();
    let s = dir.join("map.pov");
    std::fs::write(
        &s,
        "camera { location <0,0,-3> look_at 0 }\nlight_source { <2,2,-2> rgb 1 }\n\
         plane { z, 1 pigment { image_map { png \"big.png\" } } }\n",
    )
    .unwrap();
    let out = dir.join("m.png");
    let o = tiny(&s, &out, &["--max-memory", "100M"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("map.pov:3:") && err.contains("big.png") && err.contains("memory budget"),
        "{err}"
    );
    assert!(!out.exists());
    // With room for it, the same scene renders.
    let o = tiny(&s, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A radiosity `count` that would run for ever is clamped with a located warning,
/// as the other sample counts are, and the scene renders.
#[test]
fn a_huge_radiosity_count_is_clamped_with_a_warning() {
    let dir = scratch("rel-rad-count");
    let s = dir.join("count.pov");
    std::fs::write(
        &s,
        "global_settings { radiosity { count 1e9 } }\ncamera { location -3*z look_at 0 }\n\
         sphere { 0, 1 pigment { rgb 1 } }\n",
    )
    .unwrap();
    let out = dir.join("c.png");
    let o = tiny(&s, &out, &[]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("count.pov:1:31: warning: radiosity count") && err.contains("taken as 10000"),
        "{err}"
    );
    assert!(out.is_file());
}

/// A link in the scene's folder to a file elsewhere reads nothing through
/// `#include` (the rule follows the link), while a font linked into an allowed
/// folder, as Debian links POV-Ray's fonts into its include folder, is read.
#[test]
fn links_out_of_the_allowed_folders_are_refused_except_for_fonts() {
    let dir = scratch("rel-links");
    let scene_dir = dir.join("scene");
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&scene_dir).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(
        elsewhere.join("secret.inc"),
        "#declare SECRET_TOKEN_42 = 1;\n",
    )
    .unwrap();
    std::os::unix::fs::symlink(elsewhere.join("secret.inc"), scene_dir.join("x.inc")).unwrap();
    let scene = scene_dir.join("s.pov");
    std::fs::write(&scene, "#include \"x.inc\"\nsphere { 0, 1 }\n").unwrap();
    let out = scene_dir.join("s.png");
    let render = || {
        crate::common::run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--output",
            out.to_str().unwrap(),
        ])
    };
    let o = render();
    let e = crate::common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("refusing to read") && !e.contains("SECRET"),
        "{e}"
    );
    assert!(!out.exists());
    // A font linked into the scene's folder from elsewhere is read.
    let font = std::path::Path::new("/usr/share/povray-3.7/include/timrom.ttf");
    if !font.exists() {
        assert!(
            std::env::var_os("CI").is_none(),
            "povray-includes is missing"
        );
        eprintln!("skipped the font half: povray-includes is not installed");
        return;
    }
    std::fs::copy(font, elsewhere.join("f.ttf")).unwrap();
    std::os::unix::fs::symlink(elsewhere.join("f.ttf"), scene_dir.join("f.ttf")).unwrap();
    std::fs::write(
        &scene,
        "camera { location -3*z look_at 0 }\ntext { ttf \"f.ttf\" \"A\" 0.2, 0 }\n",
    )
    .unwrap();
    let o = render();
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
}
