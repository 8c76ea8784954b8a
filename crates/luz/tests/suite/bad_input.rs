//! Malformed scenes: each must give a located error (file:line:column, the source
//! line and a caret), exit code 1, no output file, and no panic.

use crate::common::{run, scratch, stderr};

/// (name, scene text, expected message part, line, column of the error).
const CASES: &[(&str, &str, &str, usize, usize)] = &[
    (
        "truncated",
        "sphere { <0, 0, 0>, 1\n  pigment { color rgb <1, 0",
        "expected `,` between vector components",
        2,
        28,
    ),
    (
        "unknown_keyword",
        "camera { location -5*z look_at 0 }\nspheer { 0, 1 }\n",
        "undeclared identifier `spheer`",
        2,
        1,
    ),
    (
        "misspelt_keyword",
        "sphere { 0, 1\n  pigmnet { color rgb 1 }\n}\n",
        "did you mean `pigment`",
        2,
        3,
    ),
    (
        "wrong_type",
        "#declare S = \"text\";\nsphere { S, 1 }\n",
        "expected a number or vector, found a string",
        2,
        10,
    ),
    (
        "missing_brace",
        "sphere { 0, 1\n  pigment { color rgb 1 }\n",
        "in `sphere`, found the end of the file: this `{` is never closed",
        1,
        8,
    ),
    (
        "declare_without_semicolon",
        "#version 3.7;\n#declare R = 2\nsphere { 0, R }\n",
        "expected `;` after the value of `R`",
        3,
        1,
    ),
    (
        "missing_include",
        "#include \"no_such_file.inc\"\nsphere { 0, 1 }\n",
        "cannot find include file \"no_such_file.inc\"",
        1,
        1,
    ),
    (
        "missing_image",
        "sphere { 0, 1\n  pigment { image_map { png \"no_such_image.png\" map_type 1 } }\n}\n",
        "cannot find image file \"no_such_image.png\"",
        2,
        29,
    ),
    (
        "bad_image_modifier",
        "sphere { 0, 1 pigment { image_map { png \"x.png\"\n  map_typ 1 } } }\n",
        "`map_typ` is not an image_map modifier",
        2,
        3,
    ),
    (
        "bad_map_type",
        "sphere { 0, 1 pigment { image_map { png \"x.png\" map_type 9 } } }\n",
        "map_type 9 is not one of",
        1,
        58,
    ),
    (
        "endless_while",
        "#declare I = 0;\n#while (I < 1)\n  #declare J = I;\n#end\n",
        "endless",
        2,
        1,
    ),
    (
        "unbounded_recursion",
        "#macro Down(N) Down(N + 1) #end\n#declare X = Down(0);\n",
        "unbounded recursion",
        1,
        16,
    ),
    (
        "division_by_zero",
        "#declare A = 1;\n#declare B = A / (A - 1);\n",
        "division by zero",
        2,
        16,
    ),
    (
        "huge_allocation",
        "#declare Big = array[1000000][1000000];\n",
        "too large",
        1,
        16,
    ),
    (
        "unterminated_string",
        "#declare S = \"never closed;\n",
        "unterminated string",
        1,
        14,
    ),
    (
        "unterminated_comment",
        "sphere { 0, 1 }\n/* no end\n",
        "unterminated comment",
        2,
        1,
    ),
    ("if_without_end", "#if (1)\nsphere { 0, 1 }\n", "#end", 3, 1),
    (
        "end_without_if",
        "sphere { 0, 1 }\n#end\n",
        "#end without a matching",
        2,
        1,
    ),
    (
        "vector_too_long",
        "#declare V = <1, 2, 3, 4, 5, 6>;\n",
        "2 to 5 components",
        1,
        14,
    ),
    (
        "undeclared_in_expression",
        "#declare A = B + 1;\n",
        "undeclared identifier `B`",
        1,
        14,
    ),
    (
        "error_directive",
        "#error \"stop here\"\n",
        "#error: stop here",
        1,
        1,
    ),
    (
        "camera_angle",
        "camera { location -5*z angle 200 look_at 0 }\n",
        "between 0 and 180",
        1,
        30,
    ),
    (
        "roughness_zero",
        "sphere { 0, 1 finish { roughness 0 } }\n",
        "roughness must be greater than 0",
        1,
        34,
    ),
    (
        "zero_plane_normal",
        "plane { <0, 0, 0>, 1 }\n",
        "normal cannot be zero",
        1,
        9,
    ),
    (
        "macro_arguments",
        "#macro M(A, B) A + B #end\n#declare X = M(1);\n",
        "argument",
        2,
        14,
    ),
    (
        "stray_character",
        "sphere { 0, 1 } @\n",
        "unexpected character `@`",
        1,
        17,
    ),
    (
        "mesh2_bad_index",
        "mesh2 { vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> } face_indices { 1, <0, 1, 7> } }\n",
        "refers past the 3 vertices",
        1,
        1,
    ),
    (
        "polygon_too_few",
        "polygon { 2, <0, 0>, <1, 0> }\n",
        "at least 3 points",
        1,
        1,
    ),
    (
        "reserved_declare",
        "#declare sphere = 1;\n",
        "reserved word",
        1,
        10,
    ),
    (
        "array_out_of_range",
        "#declare A = array[2] { 1, 2 };\n#declare B = A[5];\n",
        "out of range",
        2,
        14,
    ),
    (
        "parametric_without_function",
        "parametric {\n  function { u }, function { v },\n  <0, 0>, <1, 1>\n}\n",
        "a parametric's z is `function { ... }` of u and v",
        3,
        3,
    ),
    (
        "parametric_bad_function",
        "parametric {\n  function { u + }, function { v }, function { 0 }\n  <0, 0>, <1, 1>\n}\n",
        "expected a function expression, found `}`",
        2,
        18,
    ),
];

#[allow(clippy::too_many_arguments)]
/// Render `NAME.pov` (with `text`, and `files` beside it) and say what is wrong, if
/// anything, with its error: it must exit with 1, write no image, not panic, and say
/// `LOCATED:LINE:COL: error` (LOCATED the scene's or an include file's name) with
/// `expected`, the source line and a caret.
pub fn located_error_problem(
    dir: &std::path::Path,
    name: &str,
    files: &[(&str, &str)],
    text: &str,
    expected: &str,
    located: &str,
    line: usize,
    col: usize,
) -> Option<String> {
    for (f, t) in files {
        std::fs::write(dir.join(f), t).unwrap();
    }
    let scene = dir.join(format!("{name}.pov"));
    std::fs::write(&scene, text).unwrap();
    let out = dir.join(format!("{name}.png"));
    let o = crate::common::luz()
        .current_dir(dir)
        .args([
            "render",
            scene.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--width",
            "16",
            "--height",
            "12",
            "--quiet",
        ])
        .env("LUZ_MAX_LOOP_ITERATIONS", "200000")
        .output()
        .unwrap();
    let err = stderr(&o);
    let location = format!("{located}:{line}:{col}: error");
    let problems: Vec<&str> = [
        (o.status.code() != Some(1), "exit code is not 1"),
        (err.contains("panicked"), "panicked"),
        (out.exists(), "an output file was written"),
        (!err.contains(&location), "wrong or missing location"),
        (
            !err.contains(expected),
            "message does not say what is wrong",
        ),
        (
            !err.lines().any(|l| {
                l.trim_start().starts_with("| ") && l.contains('^') || l.trim_end().ends_with('^')
            }),
            "no caret",
        ),
    ]
    .iter()
    .filter(|(bad, _)| *bad)
    .map(|(_, what)| *what)
    .collect();
    (!problems.is_empty()).then(|| {
        format!(
            "{name}: {} (expected `{location}` and \"{expected}\"), got exit {:?}:\n{err}",
            problems.join(", "),
            o.status.code()
        )
    })
}

#[test]
fn malformed_scenes_give_located_errors() {
    assert!(CASES.len() >= 20);
    let dir = scratch("bad-input");
    let failures: Vec<String> = CASES
        .iter()
        .filter_map(|(name, text, expected, line, col)| {
            located_error_problem(
                &dir,
                name,
                &[],
                text,
                expected,
                &format!("{name}.pov"),
                *line,
                *col,
            )
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every other located error message of the parser (`error_spans.rs`), each with
/// its exact place.
#[test]
fn every_parse_error_message_is_located_where_it_is() {
    use crate::error_spans::{MORE_CASES, MORE_CASES_WITH_FILES};
    let dir = scratch("error-spans");
    let mut names = std::collections::HashSet::new();
    let mut failures = Vec::new();
    for (name, text, expected, line, col) in MORE_CASES {
        assert!(names.insert(*name), "{name} twice");
        failures.extend(located_error_problem(
            &dir,
            name,
            &[],
            text,
            expected,
            &format!("{name}.pov"),
            *line,
            *col,
        ));
    }
    for (name, files, text, expected, located, line, col) in MORE_CASES_WITH_FILES {
        assert!(names.insert(*name), "{name} twice");
        failures.extend(located_error_problem(
            &dir, name, files, text, expected, located, *line, *col,
        ));
    }
    assert!(
        CASES.iter().all(|c| !names.contains(c.0)),
        "a name of error_spans.rs is also in CASES"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// What luz prints (`#debug`) rendering `scene` at 8 × 8, written to a
/// fresh folder `name`: all of it, and the lines `keep` keeps. The render
/// must succeed.
fn debug_lines(name: &str, scene: &str, keep: impl Fn(&str) -> bool) -> (String, Vec<String>) {
    let dir = scratch(name);
    let path = dir.join("s.pov");
    std::fs::write(&path, scene).unwrap();
    let o = run(&[
        "render",
        path.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "-F",
    ]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let lines = err
        .lines()
        .filter(|l| keep(l))
        .map(str::to_string)
        .collect();
    (err, lines)
}

/// A `#break` in a macro's body, outside the macro's own loops, ends the macro
/// (as in POV-Ray 3.7), not the caller's `#while`.
#[test]
fn a_break_in_a_macro_ends_the_macro() {
    let (err, lines) = debug_lines(
        "break-macro",
        "#macro M(N)\n  #debug concat(\"in M \", str(N,0,0), \"\\n\")\n  #if (1) #break #end\n  #debug \"after break\\n\"\n#end\n\
         #declare I = 0;\n#while (I < 3)\n  #declare I = I + 1;\n  M(I)\n  #debug concat(\"after M \", str(I,0,0), \"\\n\")\n#end\n\
         #debug \"done\\n\"\nsphere { 0, 1 }\n",
        |l| l.starts_with("in M") || l.starts_with("after") || l == "done",
    );
    assert_eq!(
        lines,
        [
            "in M 1",
            "after M 1",
            "in M 2",
            "after M 2",
            "in M 3",
            "after M 3",
            "done"
        ],
        "{err}"
    );
}

/// A lone identifier passed to a macro is passed by reference, as in
/// POV-Ray: `#local` or `#declare` of the parameter inside the macro changes
/// the caller's variable (a global, a caller's local, a vector); anything
/// else is passed by value. (language/tracevines.pov grows its vines by it;
/// POV-Ray prints the same lines.)
#[test]
fn macro_arguments_that_are_identifiers_are_passed_by_reference() {
    let (err, lines) = debug_lines(
        "macro-by-reference",
        "#macro M(A) #local A = A + 1; #end\n#macro D(A) #declare A = A * 10; #end\n\
         #declare X = 1;\nM(X)\n#debug concat(\"after local \", str(X,0,0), \"\\n\")\n\
         D(X)\n#debug concat(\"after declare \", str(X,0,0), \"\\n\")\n\
         #macro Outer()\n  #local Y = 5;\n  M(Y)\n  #debug concat(\"after nested \", str(Y,0,0), \"\\n\")\n#end\nOuter()\n\
         #declare V = <1,2,3>;\n#macro MV(A) #local A = A + <1,1,1>; #end\nMV(V)\n\
         #debug concat(\"after vector \", vstr(3,V,\",\",0,0), \"\\n\")\n\
         M(X + 0)\n#debug concat(\"after value \", str(X,0,0), \"\\n\")\n\
         sphere { 0, 1 }\n",
        |l| l.starts_with("after"),
    );
    assert_eq!(
        lines,
        [
            "after local 2",
            "after declare 20",
            "after nested 6",
            "after vector 2,3,4",
            "after value 20"
        ],
        "{err}"
    );
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let dir = scratch("bad-nesting");
    // Nesting up to the limit (10000) parses: parentheses, function calls, unions.
    for (name, text) in [
        (
            "deep-parens",
            format!("#declare A = {}1{};\n", "(".repeat(9000), ")".repeat(9000)),
        ),
        (
            "deep-calls",
            format!(
                "#declare A = {}1{};\n",
                "cos(".repeat(9000),
                ")".repeat(9000)
            ),
        ),
        (
            "deep-unions",
            format!(
                "camera {{ location -5 look_at 0 }}\n{}sphere {{ 0, 1 }}{}\n",
                "union { ".repeat(9000),
                "}".repeat(9000)
            ),
        ),
    ] {
        let scene = dir.join(format!("{name}.pov"));
        std::fs::write(&scene, text).unwrap();
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "6",
            "--output",
            dir.join("o.png").to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
    for (name, text) in [
        (
            "parens",
            format!(
                "#declare A = {}1{};\n",
                "(".repeat(100_000),
                ")".repeat(100_000)
            ),
        ),
        (
            "unions",
            format!(
                "{}sphere {{ 0, 1 }}{}\n",
                "union { ".repeat(50_000),
                "}".repeat(50_000)
            ),
        ),
        (
            "function_parens",
            format!(
                "#declare F = function {{ {}x{} }}\n",
                "(".repeat(100_000),
                ")".repeat(100_000)
            ),
        ),
        (
            "function_signs",
            format!("#declare F = function {{ {}x }}\n", "-".repeat(100_000)),
        ),
    ] {
        let scene = dir.join(format!("{name}.pov"));
        std::fs::write(&scene, text).unwrap();
        let o = run(&[
            "render",
            scene.to_str().unwrap(),
            "--output",
            dir.join("o.png").to_str().unwrap(),
            "--quiet",
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(
            err.contains("nested more than") && err.contains(&format!("{name}.pov:1:")),
            "{name}: {err}"
        );
    }
}

#[test]
fn errors_inside_includes_and_macros_name_the_chain() {
    let dir = scratch("bad-chain");
    std::fs::write(
        dir.join("inner.inc"),
        "#macro Broken(X)\n  sphere { X, }\n#end\n",
    )
    .unwrap();
    let scene = dir.join("outer.pov");
    std::fs::write(&scene, "#include \"inner.inc\"\nBroken(<0, 0, 0>)\n").unwrap();
    let o = run(&[
        "render",
        scene.to_str().unwrap(),
        "--output",
        dir.join("o.png").to_str().unwrap(),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("inner.inc:2:"), "{err}");
    assert!(
        err.contains("in macro Broken called at") && err.contains("outer.pov:2:1"),
        "{err}"
    );
}

#[test]
fn bad_mesh_files_give_located_errors() {
    let dir = scratch("bad-mesh-files");
    for (name, text, want) in [
        ("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "nan.obj:3:3: error: `nan` is not a finite number"),
        ("index.obj", "v 0 0 0\nv 1 0 0\n  f 1 2 7\n", "index.obj:3:3: error: face index 7"),
        ("inf.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", "inf.ply"),
    ] {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let o = run(&["render", p.to_str().unwrap(), "--output", dir.join("o.png").to_str().unwrap(), "--quiet"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
        // OBJ errors point into the file with a caret; PLY ones name the element.
        if name.ends_with(".obj") {
            assert!(err.contains('^'), "{name}: {err}");
        } else {
            assert!(err.contains("element `vertex` 2 of 3"), "{name}: {err}");
        }
        assert!(!dir.join("o.png").exists(), "{name}: an image was written");
    }
}

/// A `difference` nested 4000 deep (built by a `#declare` loop) renders, as it does
/// in POV-Ray: building and tracing it recursed past the main thread's stack.
#[test]
fn deeply_nested_csg_renders() {
    let dir = scratch("deep-csg");
    let s = dir.join("deep.pov");
    std::fs::write(
        &s,
        "#declare D = sphere { 0, 1 }\n#declare I = 0;\n#while (I < 4000)\n\
         #declare D = difference { object { D } sphere { <2, 0, 0>, 0.5 } }\n\
         #declare I = I + 1;\n#end\nobject { D pigment { rgb 1 } }\n\
         camera { location -5*z look_at 0 }\nlight_source { <5, 5, -5> rgb 1 }\n",
    )
    .unwrap();
    let out = dir.join("deep.png");
    let o = run(&[
        "render",
        s.to_str().unwrap(),
        "--width",
        "16",
        "--height",
        "12",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        stderr(&o)
    );
    assert!(out.is_file());
}
