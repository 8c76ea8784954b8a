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

/// What an include file merely declares is not warned about; it is when the scene
/// uses it (the warning points into the include file, where the object is).
/// POV-Ray's shapes.inc and functions.inc declare objects and internal functions
/// that a scene using neither used to be warned about.
#[test]
fn include_declarations_warn_only_when_used() {
    let dir = crate::common::scratch("includes-deferred");
    std::fs::write(
        dir.join("outer.inc"),
        "#include \"inner.inc\"\n#declare Wrapped = object { Q }\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("inner.inc"),
        "#declare Q = sphere { 0, 1 normal { pavement 0.5 } }\n#declare Unused = sphere { 0, 1 normal { pavement 0.6 } }\n",
    )
    .unwrap();
    let scene = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("#version 3.7;\n#include \"outer.inc\"\ncamera {{ location -5*z look_at 0 }}\n{body}")).unwrap();
        let out = dir.join(format!("{name}.png"));
        let o = crate::common::run(&[
            "render",
            p.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", crate::common::stderr(&o));
        crate::common::stderr(&o)
    };
    let quiet = scene("none.pov", "sphere { 0, 1 }\n");
    assert!(!quiet.contains("pavement"), "{quiet}");
    // Used through another declaration of the include file: warned, at the pattern.
    let used = scene("used.pov", "object { Wrapped }\n");
    assert!(
        used.contains("inner.inc:1:") && used.contains("`pavement`"),
        "{used}"
    );
    assert_eq!(used.matches("`pavement`").count(), 1, "{used}");
}

/// The scene's own declarations too: a missing feature in something declared and
/// never used (an object not placed, a function no pattern calls) is not warned
/// about, and does not count for `--strict`; used, it is, once. Warnings that are
/// not about missing features (`#warning`) come out where they are.
#[test]
fn scene_declarations_warn_of_missing_features_only_when_used() {
    let dir = crate::common::scratch("scene-deferred");
    let render = |name: &str, body: &str, strict: bool| {
        let p = dir.join(name);
        std::fs::write(
            &p,
            format!("#version 3.7;\ncamera {{ location -5*z look_at 0 }}\n#declare Q = sphere {{ 0, 1 normal {{ pavement 0.5 }} }}\n#declare W = pigment {{ #warning \"kept\" rgb 1 }}\n{body}"),
        )
        .unwrap();
        let out = dir.join(format!("{name}.png"));
        let mut a = vec![
            "render",
            p.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--output",
            out.to_str().unwrap(),
        ];
        if strict {
            a.push("--strict");
        }
        crate::common::run(&a)
    };
    let o = render("unused.pov", "sphere { 0, 1 }\n", true);
    let err = crate::common::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("pavement") && err.contains("kept"), "{err}");
    let o = render(
        "used.pov",
        "object { Q }\nobject { Q translate x }\n",
        false,
    );
    let err = crate::common::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("used.pov:3:37") && err.contains("`pavement`"),
        "{err}"
    );
    assert_eq!(err.matches("`pavement`").count(), 1, "{err}");
    let o = render("strict.pov", "object { Q }\n", true);
    assert_eq!(o.status.code(), Some(1), "{}", crate::common::stderr(&o));
}
