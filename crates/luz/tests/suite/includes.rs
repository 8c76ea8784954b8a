//! Every standard include file of POV-Ray 3.7 parses, and a scene that includes
//! all of them renders.

use crate::common::{povray_includes, run, scratch, stderr};

#[test]
fn a_scene_including_every_standard_include_renders() {
    let Some(inc) = povray_includes() else { return };
    let mut names: Vec<String> = std::fs::read_dir(&inc)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".inc"))
        .collect();
    names.sort();
    assert!(
        names.len() >= 35,
        "only {} include files found",
        names.len()
    );
    let dir = scratch("all-includes");
    let mut text = String::from("#version 3.7;\nglobal_settings { assumed_gamma 1 }\n");
    for n in &names {
        text.push_str(&format!("#include \"{n}\"\n"));
    }
    // Use something from a few of them.
    text.push_str(
        "camera { location <0, 1, -4> look_at 0 }\nlight_source { <2, 4, -3> color White }\n",
    );
    text.push_str("sphere { 0, 1 texture { T_Gold_1A } }\nobject { Cube scale 0.3 translate <1.5, 0, 0> pigment { Jade } }\n");
    let scene = dir.join("all.pov");
    std::fs::write(&scene, &text).unwrap();
    let out = dir.join("all.png");
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--include-path",
        inc.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.is_file());
    // Each file also parses on its own, after colors.inc and shapes.inc (which some,
    // like shapes2.inc, use without including them, as in POV-Ray).
    for n in &names {
        let one = dir.join(format!("one_{n}.pov"));
        std::fs::write(
            &one,
            format!("#include \"colors.inc\"\n#include \"shapes.inc\"\n#include \"{n}\"\n"),
        )
        .unwrap();
        let out = dir.join("one.png");
        let o = run(&[
            "render",
            one.to_str().unwrap(),
            "--include-path",
            inc.to_str().unwrap(),
            "--width",
            "4",
            "--height",
            "3",
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{n}: {}", stderr(&o));
    }
}
