//! The command line: luz's flags, POV-Ray's switches and .ini files, output formats.

use std::path::Path;

use crate::common::{repo, run, scratch, stderr};

#[test]
fn povray_switches_and_ini_match_luz_flags() {
    let dir = scratch("cli-switches");
    let scene = repo().join("examples/classic.pov");
    let a = dir.join("a.png");
    let b = dir.join("b.png");
    let c = dir.join("c.png");
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "--antialias",
        "0.3",
        "--aa-method",
        "2",
        "--threads",
        "2",
        "--output",
        a.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "render",
        &format!("+I{}", scene.display()),
        &format!("+O{}", b.display()),
        "+W64",
        "+H48",
        "+A0.3",
        "+AM2",
        "+R3",
        "+J",
        "+WT2",
        "-D",
        "+Q9",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ini = dir.join("render.ini");
    std::fs::write(&ini, format!("; a POV-Ray ini file\nInput_File_Name={}\nOutput_File_Name={}\nWidth=64\nHeight=48\nAntialias=on\nAntialias_Threshold=0.3\nSampling_Method=2\n", scene.display(), c.display())).unwrap();
    let o = run(&["render", ini.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fa = std::fs::read(&a).unwrap();
    assert_eq!(
        fa,
        std::fs::read(&b).unwrap(),
        "+switches differ from --flags"
    );
    assert_eq!(fa, std::fs::read(&c).unwrap(), ".ini differs from --flags");
}

#[test]
fn output_formats_follow_the_extension() {
    let dir = scratch("cli-formats");
    let scene = repo().join("examples/classic.pov");
    for ext in ["png", "exr", "ppm"] {
        let out = dir.join(format!("o.{ext}"));
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "32",
            "--height",
            "24",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let bytes = std::fs::read(&out).unwrap();
        match ext {
            "png" => assert_eq!(&bytes[1..4], b"PNG"),
            "exr" => assert_eq!(&bytes[..4], &[0x76, 0x2f, 0x31, 0x01]),
            _ => assert_eq!(&bytes[..2], b"P6"),
        }
    }
    let exr = luz_image::read_exr_rgb32(dir.join("o.exr")).unwrap();
    let png = luz_image::read_png(dir.join("o.png")).unwrap();
    // The PNG is the sRGB encoding of the linear EXR (the scene has assumed_gamma 1).
    for (e, p) in exr.pixels.iter().zip(&png.pixels) {
        for k in 0..3 {
            let want = luz_image::linear_to_srgb8(e[k].clamp(0.0, 1.0));
            assert!((want as i32 - p[k] as i32).abs() <= 1);
        }
    }
}

#[test]
fn default_output_is_the_scene_name_with_png() {
    let dir = scratch("cli-default-output");
    let scene = dir.join("tiny.pov");
    std::fs::write(&scene, "sphere { 0, 1 pigment { rgb 1 } }\nlight_source { <0, 5, -5> rgb 1 }\ncamera { location -4*z look_at 0 }\n").unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("tiny.png").is_file());
}

#[test]
fn views_render() {
    let dir = scratch("cli-views");
    let scene = repo().join("examples/classic.pov");
    for v in ["normal", "depth", "albedo", "ray-depth", "cost"] {
        let out = dir.join(format!("{v}.png"));
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "40",
            "--height",
            "30",
            "--view",
            v,
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{v}: {}", stderr(&o));
        let img = luz_image::read_png(&out).unwrap();
        // Each view shows more than one colour.
        assert!(
            img.pixels.iter().any(|p| *p != img.pixels[0]),
            "{v} is flat"
        );
    }
}

#[test]
fn samples_view_shows_where_area_lights_and_antialiasing_work() {
    // An area light over a sphere on a plane: penumbra pixels take more shadow rays
    // than fully lit ones, so the heat map is brightest around the shadow's edge.
    let dir = scratch("cli-samples");
    let scene = dir.join("penumbra.pov");
    std::fs::write(
        &scene,
        "camera { location <0, 4, -6> look_at <0, 0, 0> }\n\
         light_source { <0, 6, 0> color rgb 1 area_light <3, 0, 0>, <0, 0, 3>, 6, 6 adaptive 1 jitter }\n\
         plane { y, 0 pigment { color rgb 1 } }\n\
         sphere { <0, 1, 0>, 1 pigment { color rgb 1 } }\n",
    )
    .unwrap();
    let mut maxima = Vec::new();
    for aa in [None, Some("2")] {
        let out = dir.join(format!("samples-{}.png", aa.unwrap_or("none")));
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
            "--view",
            "samples",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ];
        if let Some(m) = aa {
            args.extend_from_slice(&["--antialias", "0.1", "--aa-method", m]);
        }
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let img = luz_image::read_png(&out).unwrap();
        let lum: Vec<u32> = img
            .pixels
            .iter()
            .map(|p| p[0] as u32 + p[1] as u32 + p[2] as u32)
            .collect();
        let (lo, hi) = (*lum.iter().min().unwrap(), *lum.iter().max().unwrap());
        assert!(hi > lo + 100, "the heat map is flat: {lo}..{hi}");
        maxima.push(lum.iter().filter(|&&l| l + 50 >= hi).count());
    }
    // The costliest pixels are a minority (the penumbra and the edges), not the image.
    assert!(maxima.iter().all(|&n| n < 64 * 48 / 4), "{maxima:?}");
}

#[test]
fn focal_blur_blurs_off_the_focal_plane_and_is_deterministic() {
    let dir = scratch("cli-focal");
    let write = |name: &str, aperture: f64| {
        let p = dir.join(name);
        std::fs::write(
            &p,
            format!(
                "camera {{ location <0, 1, -6> look_at <0, 1, 0> aperture {aperture} \
                 blur_samples 4, 37 focal_point <0, 1, 0> }}\n\
                 light_source {{ <5, 10, -10> color rgb 1 }}\n\
                 plane {{ y, 0 pigment {{ checker color rgb 1, color rgb 0 }} }}\n\
                 sphere {{ <0, 1, 0>, 1 pigment {{ checker color rgb <1, 0, 0>, color rgb 1 scale 0.25 }} }}\n"
            ),
        )
        .unwrap();
        p
    };
    let render = |scene: &std::path::Path, threads: &str, out: &str| {
        let out = dir.join(out);
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
            "--threads",
            threads,
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        luz_image::read_png(&out).unwrap()
    };
    let sharp = render(&write("sharp.pov", 0.0), "2", "sharp.png");
    let blur_scene = write("blur.pov", 1.5);
    let a = render(&blur_scene, "1", "blur1.png");
    let b = render(&blur_scene, "3", "blur3.png");
    assert_eq!(
        a.pixels, b.pixels,
        "focal blur differs between 1 and 3 threads"
    );
    // The sphere (on the focal plane) stays close to the pinhole image; the far
    // checkerboard gets smoothed: fewer pure black or white pixels near the horizon.
    let at = |img: &luz_image::Rgb8Image, x: usize, y: usize| img.pixels[y * 64 + x];
    let diff = |p: [u8; 3], q: [u8; 3]| {
        (0..3)
            .map(|i| (p[i] as i32 - q[i] as i32).abs())
            .sum::<i32>()
    };
    let centre: i32 = (20..28)
        .map(|y| diff(at(&sharp, 32, y), at(&a, 32, y)))
        .sum();
    let horizon: i32 = (0..64)
        .map(|x| diff(at(&sharp, x, 26), at(&a, x, 26)))
        .sum::<i32>()
        + (0..64)
            .map(|x| diff(at(&sharp, x, 22), at(&a, x, 22)))
            .sum::<i32>();
    assert!(centre < 8 * 3 * 40, "the focal plane blurred: {centre}");
    assert!(horizon > 0, "nothing blurred");
}

#[test]
fn spp_and_filters_render_deterministically() {
    let dir = scratch("cli-spp");
    // A flat, evenly lit scene: every filter must give the same flat image.
    let flat = dir.join("flat.pov");
    std::fs::write(
        &flat,
        "camera { location <0, 0, -5> look_at <0, 0, 0> }\n\
         plane { z, 0 pigment { color rgb <0.2, 0.5, 0.8> } finish { ambient 1 diffuse 0 } }\n",
    )
    .unwrap();
    let classic = repo().join("examples/classic.pov");
    let render = |scene: &std::path::Path, filter: &str, threads: &str, out: &str| {
        let out = dir.join(out);
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "48",
            "--height",
            "36",
            "--spp",
            "9",
            "--filter",
            filter,
            "--threads",
            threads,
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{filter}: {}", stderr(&o));
        luz_image::read_png(&out).unwrap()
    };
    for f in ["box", "tent", "gaussian", "mitchell"] {
        let img = render(&flat, f, "2", &format!("flat-{f}.png"));
        assert!(
            img.pixels.iter().all(|p| *p == img.pixels[0]),
            "{f} is not flat"
        );
        let a = render(&classic, f, "1", &format!("classic-{f}-1.png"));
        let b = render(&classic, f, "3", &format!("classic-{f}-3.png"));
        assert_eq!(a.pixels, b.pixels, "{f}: 1 and 3 threads differ");
    }
    let o = run(&[
        "render",
        classic.to_str().unwrap(),
        "--spp",
        "4",
        "--antialias",
        "0.3",
        "--output",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success(),
        "--spp with --antialias must be refused"
    );
    let o = run(&["render", classic.to_str().unwrap(), "--filter", "sinc"]);
    assert!(!o.status.success() && stderr(&o).contains("unknown filter"));
}

#[test]
fn statistics_are_printed() {
    let dir = scratch("cli-stats");
    let scene = repo().join("examples/classic.pov");
    let out = dir.join("s.png");
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--output",
        out.to_str().unwrap(),
        "--stats",
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("parse")
            && err.contains("camera")
            && err.contains("shadow")
            && err.contains("Mrays/s"),
        "{err}"
    );
    assert!(
        err.contains("accelerators: scene bvh") && err.contains("nodes visited"),
        "{err}"
    );
}

#[test]
fn trace_and_inside_at_parse_time() {
    let dir = scratch("cli-trace");
    let scene = dir.join("trace.pov");
    std::fs::write(
        &scene,
        r#"#declare S = sphere { <0, 0, 0>, 1 scale 2 translate x };
#declare N = <0, 0, 0>;
#declare P = trace(S, <1, 0, -10>, z, N);
#if (vlength(P - <1, 0, -2>) > 1e-6) #error concat("trace gave ", vstr(3, P, ",", 0, 6)) #end
#if (vlength(N - <0, 0, -1>) > 1e-6) #error "trace normal is wrong" #end
#declare Miss = trace(S, <10, 10, -10>, z);
#if (vlength(Miss) != 0) #error "a miss must give <0,0,0>" #end
#if (!inside(S, <1, 1.5, 0>) | inside(S, <1, 2.5, 0>)) #error "inside is wrong" #end
#declare D = difference { box { -1, 1 } sphere { 0, 0.5 } };
#if (inside(D, 0) | !inside(D, <0.9, 0, 0>)) #error "inside of a difference is wrong" #end
"#,
    )
    .unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "4",
        "--height",
        "3",
        "--output",
        dir.join("t.png").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Send SIGINT to `child` after `ms` milliseconds and wait for it.
#[cfg(unix)]
fn interrupt_after(mut child: std::process::Child, ms: u64) -> std::process::Output {
    std::thread::sleep(std::time::Duration::from_millis(ms));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let _ = child.wait();
    child.wait_with_output().unwrap()
}

/// Render `scene` at `w`×`h` with `aa` whole, then again interrupted after
/// `ms` milliseconds and continued with `+C`: the interrupted render leaves the
/// output as it was and writes what it finished to NAME.partial.EXT with a
/// checkpoint; the continued one has the same bytes as the whole one.
#[cfg(unix)]
fn interrupt_and_continue(name: &str, scene: &Path, w: u32, h: u32, aa: &[&str], ms: u64) {
    let dir = scratch(name);
    let scene = scene.to_str().unwrap();
    let (whole, out) = (dir.join("whole.png"), dir.join("parts.png"));
    let args = |out: &Path, threads: &str| {
        let mut a: Vec<String> = ["render", scene, "--width", &w.to_string(), "--height"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        a.push(h.to_string());
        a.extend(aa.iter().map(|s| s.to_string()));
        a.extend(["--threads".into(), threads.into(), "--output".into()]);
        a.push(out.to_str().unwrap().to_string());
        a
    };
    let a = args(&whole, "2");
    let o = run(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    // An earlier image at the output, which the interrupted render must keep.
    let earlier = b"an earlier image".to_vec();
    std::fs::write(&out, &earlier).unwrap();
    let child = crate::common::luz()
        .args(args(&out, "1"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let o = interrupt_after(child, ms);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "interrupted: {err}");
    assert!(
        err.contains("parts.partial.png") && err.contains("+C"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(&out).unwrap(),
        earlier,
        "the output is as it was"
    );
    let partial = luz_image::read_png(dir.join("parts.partial.png")).expect("the finished part");
    assert_eq!((partial.width, partial.height), (w as usize, h as usize));
    let ckpt = dir.join("parts.png.luzckpt");
    assert!(ckpt.is_file(), "a checkpoint beside the output");
    let mut c = args(&out, "2");
    c.push("+C".into());
    let o = run(&c.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&out).unwrap(),
        "continued with +C: the same bytes as one uninterrupted render"
    );
    assert!(
        !ckpt.exists() && !dir.join("parts.partial.png").exists(),
        "cleaned up"
    );
    // +C with nothing to continue renders from the start, with a warning.
    let o = run(&c.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("no checkpoint"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&out).unwrap());
}

/// The classic method with adaptive antialiasing (method 2), interrupted and
/// continued with `+C`.
#[cfg(unix)]
#[test]
fn an_interrupted_classic_render_continues_with_plus_c_to_the_same_bytes() {
    let scene = repo().join("examples/classic.pov");
    let aa = ["--antialias", "0.1", "--aa-method", "2", "--aa-depth", "3"];
    interrupt_and_continue("cli-interrupt", &scene, 1200, 900, &aa, 700);
}

/// The issue's case: `whitted.pov` at 2560 × 1920 with antialiasing (method 1),
/// interrupted and continued with `+C`.
#[cfg(unix)]
#[test]
fn the_whitted_scene_interrupted_at_2560_by_1920_continues_to_the_same_bytes() {
    let Some(shared) = crate::common::shared_or_skip() else {
        return;
    };
    let scene = shared.join("scenes/whitted.pov");
    interrupt_and_continue(
        "cli-interrupt-whitted",
        &scene,
        2560,
        1920,
        &["--antialias", "0.3"],
        1000,
    );
}

/// SIGINT while a scene is parsed: a located message and exit code 130.
#[cfg(unix)]
#[test]
fn an_interrupt_while_parsing_stops_with_a_located_message() {
    let dir = scratch("cli-interrupt-parse");
    let scene = dir.join("endless.pov");
    std::fs::write(
        &scene,
        "#declare I = 0;\n#while (1)\n  #declare I = I + 1;\n#end\n",
    )
    .unwrap();
    let child = crate::common::luz()
        .args([
            "render",
            scene.to_str().unwrap(),
            "--output",
            dir.join("e.png").to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let o = interrupt_after(child, 300);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted while parsing"), "{err}");
    assert!(err.contains("endless.pov:"), "located: {err}");
    assert!(!dir.join("e.png").exists());
}

#[test]
fn sky_sphere_layers_over_the_background() {
    let dir = scratch("cli-sky");
    let scene = dir.join("sky.pov");
    // A half-transparent top layer over an opaque bottom layer: 0.5 * top + 0.5 * bottom.
    std::fs::write(
        &scene,
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location 0 look_at z }\nbackground { rgb 1 }\nsky_sphere { pigment { rgb <0.2, 0.4, 0.6> } pigment { rgbt <1, 0, 0, 0.5> } }\n",
    )
    .unwrap();
    let out = dir.join("sky.exr");
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "4",
        "--height",
        "3",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_exr_rgb32(&out).unwrap();
    for p in &img.pixels {
        for (got, want) in p.iter().zip([0.6f32, 0.2, 0.3]) {
            assert!((got - want).abs() < 1e-6, "{p:?}");
        }
    }
}

#[test]
fn obj_files_render_alone_and_from_scenes() {
    let dir = scratch("cli-obj");
    // A unit cube as an OBJ with quads (fanned into triangles).
    std::fs::write(
        dir.join("cube.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\n",
    )
    .unwrap();
    let out = dir.join("quick.png");
    let o = run(&[
        "render",
        dir.join("cube.obj").to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_png(&out).unwrap();
    assert!(img.pixels.iter().any(|p| p[0] > 100), "the cube is visible");
    // In a scene: the mesh is closed (inside_vector), so inside() works on it.
    let scene = dir.join("scene.pov");
    std::fs::write(
        &scene,
        "#declare M = mesh { obj_file \"cube.obj\" inside_vector x };\n#if (!inside(M, <0.5, 0.5, 0.5>) | inside(M, <1.5, 0.5, 0.5>)) #error \"inside is wrong\" #end\ncamera { location <0.5, 0.5, -3> look_at <0.5, 0.5, 0> }\nlight_source { <0, 2, -3> rgb 1 }\nobject { M pigment { rgb 1 } }\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--output",
        dir.join("scene.png").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&[
        "render",
        dir.join("missing.obj").to_str().unwrap(),
        "--output",
        dir.join("m.png").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1));
}

/// A unit cube: corners by bits (x 1, y 2, z 4), six quads, outward corner normals.
const CUBE_QUADS: [[u32; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

fn cube_corner(i: u32) -> [f32; 3] {
    [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]
}

/// The cube as a binary little endian PLY with per-vertex normals and uvs.
fn cube_ply() -> Vec<u8> {
    let mut b = b"ply\nformat binary_little_endian 1.0\ncomment luz test cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for i in 0..8 {
        let p = cube_corner(i);
        let n = p.map(|c| 2.0 * c - 1.0);
        for v in p.iter().chain(&n).chain(&[p[0], p[1]]) {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    for q in CUBE_QUADS {
        b.push(4);
        for i in q {
            b.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    b
}

/// The same cube as POV-Ray's mesh2, triangles fanned as the readers fan them.
fn cube_mesh2(normals: &str, uvs: &str, normal_indices: &str) -> String {
    let verts: Vec<String> = (0..8)
        .map(|i| {
            let [x, y, z] = cube_corner(i);
            format!("<{x},{y},{z}>")
        })
        .collect();
    let faces: Vec<String> = CUBE_QUADS
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .map(|[a, b, c]| format!("<{a},{b},{c}>"))
        .collect();
    format!(
        "mesh2 {{ vertex_vectors {{ 8, {} }} {normals} {uvs} face_indices {{ 12, {} }} {normal_indices}",
        verts.join(", "),
        faces.join(", ")
    )
}

#[test]
fn ply_and_obj_files_render_as_the_same_mesh2() {
    let dir = scratch("cli-mesh-files");
    std::fs::write(dir.join("cube.ply"), cube_ply()).unwrap();
    // The cube as OBJ: one normal per face (`v/t/n`), uvs by corner, negative indices for one quad.
    let mut obj = String::new();
    for i in 0..8 {
        let [x, y, z] = cube_corner(i);
        obj += &format!("v {x} {y} {z}\nvt {x} {y}\n");
    }
    for n in ["0 0 -1", "0 0 1", "0 -1 0", "0 1 0", "-1 0 0", "1 0 0"] {
        obj += &format!("vn {n}\n");
    }
    for (k, q) in CUBE_QUADS.iter().enumerate() {
        obj += "f";
        for &i in q {
            if k == 5 {
                obj += &format!(" {}/{}/-1", i as i64 - 8, i as i64 - 8);
            } else {
                obj += &format!(" {}/{}/{}", i + 1, i + 1, k + 1);
            }
        }
        obj += "\n";
    }
    std::fs::write(dir.join("cube.obj"), obj).unwrap();

    let render = |name: &str, w: &str, h: &str| {
        let out = dir.join(format!("{name}.png"));
        let o = run(&[
            "render",
            dir.join(name).to_str().unwrap(),
            "--width",
            w,
            "--height",
            h,
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        std::fs::read(out).unwrap()
    };
    // The quick look.
    render("cube.ply", "32", "24");
    let img = luz_image::read_png(dir.join("cube.ply.png")).unwrap();
    assert!(img.pixels.iter().any(|p| p[0] > 100), "the cube is visible");

    let scene = |name: &str, mesh: &str| {
        std::fs::write(
            dir.join(name),
            format!("#version 3.7;\nglobal_settings {{ assumed_gamma 1 }}\ncamera {{ location <-1.5, 2.2, -2.5> look_at <0.5, 0.5, 0.5> angle 40 }}\nlight_source {{ <-3, 4, -5> rgb 1 }}\n{mesh} pigment {{ rgb <1, 0.8, 0.6> }} finish {{ specular 0.5 roughness 0.02 }} rotate 10*y }}\n"),
        )
        .unwrap();
        render(name, "48", "36")
    };
    // Per-vertex normals and uvs from the PLY file: normal and uv indices are the faces'.
    let corners: Vec<String> = (0..8)
        .map(|i| {
            let [x, y, z] = cube_corner(i);
            format!("<{},{},{}>", 2.0 * x - 1.0, 2.0 * y - 1.0, 2.0 * z - 1.0)
        })
        .collect();
    let uvs: Vec<String> = (0..8)
        .map(|i| {
            let [x, y, _] = cube_corner(i);
            format!("<{x},{y}>")
        })
        .collect();
    let ply_mesh2 = cube_mesh2(
        &format!("normal_vectors {{ 8, {} }}", corners.join(", ")),
        &format!("uv_vectors {{ 8, {} }}", uvs.join(", ")),
        "",
    );
    let a = scene("ply.pov", "mesh { ply_file \"cube.ply\"");
    let b = scene("ply_mesh2.pov", &ply_mesh2);
    assert_eq!(a, b, "ply_file and its mesh2 render differently");
    // Face normals from the OBJ file.
    let normal_indices: Vec<String> = (0..12).map(|t| format!("<{0},{0},{0}>", t / 2)).collect();
    let obj_mesh2 = cube_mesh2(
        "normal_vectors { 6, <0,0,-1>, <0,0,1>, <0,-1,0>, <0,1,0>, <-1,0,0>, <1,0,0> }",
        &format!("uv_vectors {{ 8, {} }}", uvs.join(", ")),
        &format!("normal_indices {{ 12, {} }}", normal_indices.join(", ")),
    );
    let c = scene("obj.pov", "mesh { obj_file \"cube.obj\"");
    let d = scene("obj_mesh2.pov", &obj_mesh2);
    assert_eq!(c, d, "obj_file and its mesh2 render differently");
    assert_ne!(a, c, "corner normals and face normals shade alike");
}

#[test]
fn constant_fog_as_povray_computes_it() {
    let dir = scratch("cli-fog");
    let scene = dir.join("fog.pov");
    // A ray to infinity sees the fog colour, and through its transmit the background,
    // filtered by the fog's colour; POV-Ray 3.7 gives (0.5152, 0.6146, 0.7904) for this
    // scene (read from its 16-bit PPM with File_Gamma=1).
    std::fs::write(
        &scene,
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\ncamera { location <0, 1, -5> look_at <0, 1, 0> }\nbackground { rgb <0.2, 0.3, 0.8> }\nfog { distance 8 color rgbft <0.6, 0.7, 0.8, 0.3, 0.2> }\n",
    )
    .unwrap();
    let out = dir.join("fog.exr");
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "4",
        "--height",
        "3",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = luz_image::read_exr_rgb32(&out).unwrap();
    for p in &img.pixels {
        for (got, want) in p.iter().zip([0.5152f32, 0.6146, 0.7904]) {
            assert!((got - want).abs() < 1e-5, "{p:?}");
        }
    }
}

/// A scene whose objects move over the shutter; `shutter` is the camera's.
fn moving_scene(shutter: &str) -> String {
    format!(
        "camera {{ location <0, 1.5, -6> look_at <0, 0.8, 0> {shutter} }}\n\
         light_source {{ <-4, 8, -6> color rgb 1 }}\n\
         plane {{ y, 0 pigment {{ checker color rgb 0.9, color rgb 0.2 }} }}\n\
         sphere {{ 0, 0.6 pigment {{ color rgb <1, 0.2, 0.1> }}\n\
           motion {{ 0 {{ translate <-1.8, 0.6, 0> }} 1 {{ translate <0.6, 1.4, 0> }} }} }}\n\
         difference {{ box {{ -0.5, 0.5 }} cylinder {{ -z, z, 0.3 }}\n\
           pigment {{ gradient x color_map {{ [0.5 color rgb <0.1, 0.3, 1>] [0.5 color rgb 1] }} scale 0.4 }}\n\
           motion {{ 0 {{ rotate y*0 }} 0.5 {{ rotate y*40 }} 1 {{ rotate <20, 80, 0> }} }}\n\
           translate <1.6, 0.7, 0.5> }}\n"
    )
}

#[test]
fn motion_blur_is_the_mean_of_still_moments() {
    let dir = scratch("cli-motion");
    let render = |name: &str, scene: &str, threads: &str| {
        let p = dir.join(format!("{name}.pov"));
        std::fs::write(&p, scene).unwrap();
        let out = dir.join(format!("{name}.exr"));
        let o = run(&[
            "render",
            p.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
            "--threads",
            threads,
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        luz_image::read_exr_rgb32(&out).unwrap().pixels
    };
    let blurred = render(
        "blur",
        &moving_scene("shutter 0, 1 shutter_samples 32"),
        "2",
    );
    let again = render(
        "blur3",
        &moving_scene("shutter 0, 1 shutter_samples 32"),
        "3",
    );
    assert_eq!(
        blurred, again,
        "motion blur differs between 2 and 3 threads"
    );
    // Stills at 32 evenly spaced moments (a shutter that opens and closes at once).
    let n = 32;
    let mut mean = vec![[0.0f64; 3]; blurred.len()];
    let mut middle = Vec::new();
    for k in 0..n {
        let t = (k as f64 + 0.5) / n as f64;
        let still = render(
            &format!("still{k}"),
            &moving_scene(&format!("shutter {t}, {t}")),
            "2",
        );
        for (m, p) in mean.iter_mut().zip(&still) {
            for c in 0..3 {
                m[c] += f64::from(p[c]) / n as f64;
            }
        }
        if k == n / 2 {
            middle = still;
        }
    }
    let mad = |a: &[[f32; 3]]| {
        a.iter()
            .zip(&mean)
            .map(|(p, m)| (0..3).map(|c| (f64::from(p[c]) - m[c]).abs()).sum::<f64>() / 3.0)
            .sum::<f64>()
            / a.len() as f64
    };
    let err = mad(&blurred);
    let still_err = mad(&middle);
    eprintln!("motion blur: blurred vs mean {err:.5}, middle still vs mean {still_err:.5}");
    // Within the noise of where in each thirty-second of the shutter a blurred
    // sample's moment falls (0.0005 measured); a still image is far from the mean
    // (0.011), so the test can fail.
    assert!(err < 0.0015, "blurred vs mean of stills: {err}");
    assert!(
        still_err > 10.0 * err,
        "a still is as close as the blur: {still_err} vs {err}"
    );
    // Without motion keys or shutter, nothing changes: time 0 is the first key.
    let first = render("first", &moving_scene(""), "2");
    let at0 = render("at0", &moving_scene("shutter 0, 0"), "2");
    assert_eq!(first, at0);
}

#[test]
fn motion_syntax_errors_are_located() {
    let dir = scratch("cli-motion-errors");
    for (body, want) in [
        (
            "sphere { 0, 1 motion { 1 { translate x } 0 { translate y } } }",
            "must increase",
        ),
        ("sphere { 0, 1 motion { } }", "at least one key"),
        (
            "sphere { 0, 1 motion { 0 { pigment { color rgb 1 } } } }",
            "motion key",
        ),
        ("sphere { 0, 1 motion { 0 translate x } }", "expected"),
        ("camera { shutter 1, 0 } sphere { 0, 1 }", "closing time"),
        (
            "camera { shutter 0, 1 shutter_samples 0 } sphere { 0, 1 }",
            "shutter_samples",
        ),
    ] {
        let p = dir.join("bad.pov");
        std::fs::write(&p, body).unwrap();
        let o = run(&[
            "render",
            p.to_str().unwrap(),
            "--output",
            dir.join("x.png").to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert!(!o.status.success(), "{body}");
        assert!(
            e.contains(want) && e.contains("bad.pov:1:") && e.contains('^'),
            "{body}: {e}"
        );
    }
}

/// `#debug` text is printed as it is, as POV-Ray prints it: pieces run on until
/// the scene writes a newline; a warning after it starts on a line of its own.
#[test]
fn debug_text_runs_on_until_a_newline() {
    let dir = scratch("cli-debug");
    let s = dir.join("d.pov");
    std::fs::write(
        &s,
        "#debug \"a\"\n#debug \"b\"\n#debug concat(\"c\", \"\\n\")\n#debug \"tail\"\n\
         #warning \"after\"\nsphere { 0, 1 }\n",
    )
    .unwrap();
    let out = dir.join("d.png");
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("abc\ntail\n"), "{e}");
    assert!(!e.contains("note: a"), "{e}");
    assert!(e.contains("#warning: after"), "{e}");
}

/// `--strict`: a POV-Ray option luz refuses, or a feature the scene uses that luz
/// does not do, is an error with no image; without it, a warning naming it.
#[test]
fn strict_turns_refusals_and_missing_features_into_errors() {
    let dir = scratch("cli-strict");
    let plain = dir.join("plain.pov");
    std::fs::write(&plain, "#version 3.7;\nsphere { 0, 1 pigment { rgb 1 } }\n").unwrap();
    let fog = dir.join("fog.pov");
    std::fs::write(
        &fog,
        "#version 3.7;\nsphere { 0, 1 pigment { pavement } }\n",
    )
    .unwrap();
    let out = dir.join("o.png");
    let args = |scene: &std::path::Path, extra: &[&str]| {
        let _ = std::fs::remove_file(&out);
        let mut a = vec![
            "render",
            scene.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--output",
            out.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        run(&a)
    };
    let o = args(&plain, &["+UF"]);
    assert!(o.status.success() && out.is_file());
    assert!(
        stderr(&o).contains("Field_Render (+UF) is not done"),
        "{}",
        stderr(&o)
    );
    let o = args(&plain, &["+UF", "--strict"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.is_file());
    let o = args(&fog, &["--strict"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!out.is_file());
    assert!(args(&fog, &[]).status.success());
    let o = args(&plain, &["--strict", "-D", "+Q9"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// POV-Ray's output types (`+FT +FC +FH +FJ +FB +FN16 +FE +FP`), the extension added
/// when the name has none: TGA and BMP hold the 8-bit PNG's codes exactly, Radiance HDR
/// the EXR's linear values within RGBE's precision (1/128 relative), JPEG is close.
#[test]
fn output_types_read_back_as_the_exr_within_their_precision() {
    let dir = scratch("cli-output-types");
    let scene = repo().join("examples/classic.pov");
    let render = |extra: &[&str]| {
        let mut a = vec!["render", scene.to_str().unwrap(), "+W48", "+H36", "--quiet"];
        a.extend_from_slice(extra);
        let o = run(&a);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    };
    let base = dir.join("img");
    let b = base.to_str().unwrap();
    for (t, ext) in [
        ("+FT", "tga"),
        ("+FC", "tga"),
        ("+FH", "hdr"),
        ("+FJ", "jpg"),
        ("+FE", "exr"),
        ("+FN", "png"),
        ("+FB", "bmp"),
    ] {
        let name = format!("{b}{}", &t[2..]);
        render(&[&format!("+O{name}"), t]);
        assert!(
            std::path::Path::new(&format!("{name}.{ext}")).is_file(),
            "{t}: no {name}.{ext}"
        );
    }
    render(&[&format!("+O{b}16.png"), "+FN16"]);
    render(&[&format!("+O{b}H16"), "+FE16", "Compression=1"]);
    let exr = luz_image::read_exr_rgb32(format!("{b}E.exr")).unwrap();
    let png =
        luz_image::read_texture_image(std::path::Path::new(&format!("{b}N.png")), None).unwrap();
    for t in ["T", "C"] {
        let tga = luz_image::read_texture_image(std::path::Path::new(&format!("{b}{t}.tga")), None)
            .unwrap();
        assert_eq!(tga.pixels, png.pixels, "+F{t}: TGA codes differ from PNG's");
    }
    let bmp =
        luz_image::read_texture_image(std::path::Path::new(&format!("{b}B.bmp")), None).unwrap();
    assert_eq!(bmp.pixels, png.pixels, "+FB: BMP codes differ from PNG's");
    let hdr =
        luz_image::read_texture_image(std::path::Path::new(&format!("{b}H.hdr")), None).unwrap();
    assert!(hdr.linear);
    for (h, e) in hdr.pixels.iter().zip(&exr.pixels) {
        for c in 0..3 {
            let m = e[0].max(e[1]).max(e[2]);
            assert!(
                (h[c] - e[c]).abs() <= m / 64.0 + 1e-6,
                "HDR {h:?} vs EXR {e:?}"
            );
        }
    }
    // Half floats, ZIP-compressed (+FE16 Compression=1): the EXR within half's precision.
    let half = luz_image::read_exr_rgb32(format!("{b}H16.exr")).unwrap();
    for (h, e) in half.pixels.iter().zip(&exr.pixels) {
        for c in 0..3 {
            assert!(
                (h[c] - e[c]).abs() <= e[c].abs() / 1024.0 + 1e-4,
                "half {h:?} vs {e:?}"
            );
        }
    }
    let jpg =
        luz_image::read_texture_image(std::path::Path::new(&format!("{b}J.jpg")), None).unwrap();
    let mean_err: f32 = jpg
        .pixels
        .iter()
        .zip(&png.pixels)
        .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs()).sum::<f32>() / 3.0)
        .sum::<f32>()
        / png.pixels.len() as f32;
    assert!(mean_err < 0.02, "JPEG mean error {mean_err}");
    // The 16-bit PNG rounds to the 8-bit one.
    let p16 = luz_image::read_png(format!("{b}16.png")).unwrap();
    let p8 = luz_image::read_png(format!("{b}N.png")).unwrap();
    let worst = p16
        .pixels
        .iter()
        .zip(&p8.pixels)
        .flat_map(|(a, b)| (0..3).map(move |c| (i32::from(a[c]) - i32::from(b[c])).abs()))
        .max();
    assert!(
        worst <= Some(1),
        "16-bit PNG differs from the 8-bit one by {worst:?} codes"
    );
    // An output folder that does not exist is found before the render.
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "+W8",
        "+H8",
        "--output",
        "/no/such/folder/x.png",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
}

/// A feature luz does not do is warned about once per kind, with how often the
/// scene uses it, and summed up after the render.
#[test]
fn missing_features_are_counted_and_summed_up() {
    let dir = scratch("cli-counts");
    let s = dir.join("c.pov");
    let pavement = "sphere { 0, 1 pigment { pavement color_map { [0 rgb 0] [1 rgb 1] } } }\n";
    std::fs::write(
        &s,
        format!(
            "#version 3.7;\ncamera {{ location -5*z look_at 0 }}\n{pavement}{pavement}{pavement}"
        ),
    )
    .unwrap();
    let out = dir.join("c.png");
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(
        e.matches("`pavement` pattern is not evaluated yet").count(),
        1,
        "{e}"
    );
    assert!(e.contains("(3 times in all)"), "{e}");
    assert!(
        e.contains("1 kind(s) of what this scene uses are not done by luz"),
        "{e}"
    );
}

/// POV-Ray's message streams to files: `+GAfile` takes every stream, `Debug_File=true`
/// POV-Ray's default name; `-GS` keeps the statistics off the terminal but not out of
/// the file; a second render empties the files unless `+GP` (Append_File).
#[test]
fn message_streams_go_to_their_files() {
    let dir = scratch("cli-streams");
    let s = dir.join("m.pov");
    std::fs::write(
        &s,
        "#version 3.7;\n#debug \"hello\\n\"\nsphere { 0, 1 pigment { pavement } }\n",
    )
    .unwrap();
    let out = dir.join("m.png");
    let render = |extra: &[&str]| {
        let mut a = vec!["render", "m.pov", "+W8", "+H8"];
        let o_flag = format!("+O{}", out.display());
        a.push(&o_flag);
        a.extend_from_slice(extra);
        let o = crate::common::luz()
            .current_dir(&dir)
            .args(&a)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        o
    };
    let _ = std::fs::remove_file(dir.join("debug.out"));
    let o = render(&["+GAall.txt", "-GS", "Debug_File=true"]);
    let all = std::fs::read_to_string(dir.join("all.txt")).unwrap();
    assert!(
        all.contains("pavement") && all.contains("luz: wrote") && all.contains("rays:"),
        "{all}"
    );
    assert!(!stderr(&o).contains("rays:"), "-GS: {}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("debug.out")).unwrap(),
        "hello\n"
    );
    render(&["+GWwarn.txt"]);
    render(&["+GWwarn.txt", "+GP"]);
    let w = std::fs::read_to_string(dir.join("warn.txt")).unwrap();
    assert_eq!(w.matches("`pavement` pattern").count(), 2, "{w}");
}

/// `+HI` (Include_Header) reads a file before the scene's first line; errors in
/// the scene keep their own line numbers.
#[test]
fn include_header_comes_before_the_scene() {
    let dir = scratch("cli-header");
    std::fs::write(dir.join("head.inc"), "#declare R = 0.75;\n").unwrap();
    std::fs::write(dir.join("s.pov"), "#version 3.7;\nsphere { 0, R }\n").unwrap();
    std::fs::write(dir.join("bad.pov"), "#version 3.7;\nsphere { 0, Q }\n").unwrap();
    let out = dir.join("s.png");
    let luz = |scene: &str, extra: &[&str]| {
        let mut a = vec!["render", scene, "+W8", "+H8", "--quiet"];
        let o = format!("+O{}", out.display());
        a.push(&o);
        a.extend_from_slice(extra);
        crate::common::luz()
            .current_dir(&dir)
            .args(&a)
            .output()
            .unwrap()
    };
    assert!(
        !luz("s.pov", &[]).status.success(),
        "R is undeclared without the header"
    );
    let o = luz("s.pov", &["+HIhead.inc"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = luz("bad.pov", &["Include_Header=head.inc"]);
    assert!(stderr(&o).contains("bad.pov:2:"), "{}", stderr(&o));
}

/// The image is written beside its name and renamed over it once whole (a failed
/// write keeps the previous image), leaving nothing else behind; an absurd thread
/// count is lowered with a warning instead of starting ten thousand threads.
#[test]
fn outputs_are_replaced_whole_and_thread_counts_bounded() {
    let dir = scratch("cli-atomic");
    let scene = repo().join("examples/classic.pov");
    let out = dir.join("a.png");
    std::fs::write(&out, b"previous").unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "+W16",
        "+H12",
        "--threads",
        "10000",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("10000 threads asked for"),
        "{}",
        stderr(&o)
    );
    assert!(
        luz_image::read_png(&out).is_ok(),
        "the previous file was not replaced by the image"
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// A scene cannot send escape sequences to the terminal through luz's messages:
/// control characters in `#error`, `#warning` and `#debug` text are shown, not sent.
#[test]
fn messages_show_control_characters_instead_of_sending_them() {
    let dir = scratch("cli-escapes");
    let s = dir.join("e.pov");
    std::fs::write(
        &s,
        "#debug concat(chr(27), \"[2J cleared\\n\")\n#warning concat(\"w\", chr(27), \"]0;title\", chr(7))\n\
         #error concat(\"red \", chr(27), \"[31m alert\")\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--output",
        dir.join("e.png").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        !e.contains('\u{1b}') && !e.contains('\u{7}'),
        "raw control characters: {e:?}"
    );
    assert!(
        e.contains("\\u{1b}[31m alert") && e.contains("\\u{1b}[2J cleared\n"),
        "{e}"
    );
}

/// The 16-bit samples of a PNG file and its colour type.
fn png16(path: &Path) -> (Vec<u16>, png::ColorType) {
    let mut reader = png::Decoder::new(std::fs::File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Sixteen);
    let samples = buf[..info.buffer_size()]
        .chunks_exact(2)
        .map(|p| u16::from_be_bytes([p[0], p[1]]))
        .collect();
    (samples, info.color_type)
}

/// `Grayscale_Output` (`+FNg`): a 16-bit grey PNG (grey and alpha with `+UA`) and a
/// PGM, grey weighed as POV-Ray weighs it. The codes of red, green and blue are
/// those POV-Ray 3.7 writes for the same scene (`povray +W30 +H10 -A
/// Grayscale_Output=on`); other output types are refused, as POV-Ray refuses them.
#[test]
fn grayscale_output_writes_povrays_grey() {
    let dir = scratch("cli-grey");
    let scene = dir.join("rgb.pov");
    std::fs::write(
        &scene,
        "#version 3.7;\nglobal_settings { assumed_gamma 1 }\n\
         camera { orthographic location <0,0,-5> look_at 0 right x*3 up y*1 }\n\
         box { <-1.5,-0.5,0>, <-0.5,0.5,1> pigment { rgb <1,0,0> } finish { ambient 1 diffuse 0 } }\n\
         box { <-0.5,-0.5,0>, <0.5,0.5,1> pigment { rgb <0,1,0> } finish { ambient 1 diffuse 0 } }\n\
         box { <0.5,-0.5,0>, <1.5,0.5,1> pigment { rgb <0,0,1> } finish { ambient 1 diffuse 0 } }\n",
    )
    .unwrap();
    let render = |out: &Path, extra: &[&str]| {
        let mut a = vec![
            "render",
            scene.to_str().unwrap(),
            "+W30",
            "+H10",
            "-A",
            "--quiet",
        ];
        let o = format!("+O{}", out.display());
        a.push(&o);
        a.extend_from_slice(extra);
        run(&a)
    };
    let povray = [38086u16, 51851, 24371];
    let grey = dir.join("g.png");
    let o = render(&grey, &["Grayscale_Output=on"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (g, t) = png16(&grey);
    assert_eq!(t, png::ColorType::Grayscale);
    assert_eq!([g[5 * 30 + 5], g[5 * 30 + 15], g[5 * 30 + 25]], povray);
    let ga = dir.join("ga.png");
    let o = render(&ga, &["+FNg", "+UA"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (g, t) = png16(&ga);
    assert_eq!(t, png::ColorType::GrayscaleAlpha);
    assert_eq!([g[2 * 155], g[2 * 165], g[2 * 175]], povray);
    assert_eq!(g[2 * 155 + 1], 65535);
    // PGM: 8-bit codes of the same grey.
    let pgm = dir.join("g.ppm");
    let o = render(&pgm, &["+FPg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&pgm).unwrap();
    assert!(bytes.starts_with(b"P5\n30 10\n255\n"));
    let px = &bytes[13..];
    let eight = povray.map(|c| ((f64::from(c) / 65535.0 * 255.0).round()) as u8);
    assert_eq!([px[155], px[165], px[175]], eight);
    let o = render(&dir.join("g.tga"), &["+FTg"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("Grayscale_Output is for PNG and PPM"));
}

/// A declared spotlight used as `light_source { L translate ... }` keeps its cone,
/// moved with it (it used to become a point light): the same image as the
/// light written out where it ends up.
#[test]
fn a_declared_spotlight_keeps_its_cone_when_moved() {
    let dir = scratch("cli-declared-spot");
    let head = "#version 3.7;\ncamera { location <0,10,-20> look_at 0 }\n\
                plane { y, 0 pigment { rgb 1 } finish { diffuse 0.75 ambient 0 } }\n";
    let declared = format!(
        "{head}#declare L = light_source {{ <0,10,0> color 1 spotlight radius 10 falloff 20 tightness 1 point_at <0,0,0> }}\n\
         light_source {{ L translate <3,0,0> }}\n"
    );
    let written = format!(
        "{head}light_source {{ <3,10,0> color 1 spotlight radius 10 falloff 20 tightness 1 point_at <3,0,0> }}\n"
    );
    let mut images = Vec::new();
    for (name, text) in [("declared", declared), ("written", written)] {
        let s = dir.join(format!("{name}.pov"));
        std::fs::write(&s, text).unwrap();
        let out = dir.join(format!("{name}.png"));
        let o = run(&[
            "render",
            s.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        images.push(std::fs::read(&out).unwrap());
    }
    assert!(
        images[0] == images[1],
        "the moved declared spotlight differs"
    );
}
