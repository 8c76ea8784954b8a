//! POV-Ray's functions: values computed while parsing (every kind of function
//! luz compiles: expressions, calls, built-ins, functions.inc's internal
//! functions, pattern, pigment, transform and spline functions) against the
//! numbers POV-Ray 3.7 prints for the same `#debug` lines, and the `function`
//! pattern in pigments and normals against POV-Ray's image.

use crate::common::{povray_binary, povray_includes, run, scratch, stderr};
use crate::reference::flip_against_povray;

/// Declarations shared by the value test and the image test.
const DECLARATIONS: &str = "#include \"functions.inc\"\n\
    #declare F = function(a, b) { a*a - 2*b }\n\
    #declare G = function { F(x, y) + sin(z*3) }\n\
    #declare H = function { G(x, y, z) * 2 }\n\
    #declare Bozo = function { pattern { bozo scale 0.3 turbulence 0.2 } }\n\
    #declare Check = function { pattern { checker scale 0.5 } }\n\
    #declare Grad = function { pattern { gradient x scale 0.4 } }\n\
    #declare Pig = function { pigment { gradient y color_map { [0 rgbt <1, 0.2, 0, 0.3>] [1 rgbf <0, 0.5, 1, 0.6>] } } }\n\
    #declare Tr = function { transform { rotate <10, 20, 30> translate <1, 2, 3> } }\n\
    #declare Sp = function { spline { linear_spline 0, <1, 2, 3>, 1, <3, 5, 9>, 2, <0, 0, 0> } }\n\
    #declare Iso = function { f_torus(x, y, z, 0.8, 0.25) - 0.1*f_noise3d(x*4, y*4, z*4) }\n\
    #declare Ternary = function(a) { select(a, -a, sqrt(a)) }\n\
    #declare Logic = function(a, b) { (a < b) + 2*(a >= b | b = 1) + 4*(a & b) }\n\
    #declare Sum = function { sum(i, 1, x, sin(i*y)/i) + prod(k, 2, 4.5, k*z) }\n\
    #declare Nest = function(a, b) { prod(i, 1, 3, sum(j, 0, i, j*a + b)) + sum(a, 1, 2, a) }\n\
    #declare Shadow = function { sum(x, 1, 3, x*y) + sum(y, 5, 4, 1) }\n\
    #declare Modiv = function(a, b) { mod(a, b) + 100*div(a, b) }\n\
    #declare Math = function(a) { exp(a) + ln(a + 2) + log(a + 5) + atan2(a, 2) + pow(a, 3) + cosh(a) + degrees(a) }\n\
    #declare Mixed = function { Pig(x, y, z).green + Tr(x, y, z).y*Bozo(x, y, z) }\n";

/// `name expression` pairs printed as `name value`.
const VALUES: &[(&str, &str)] = &[
    ("call", "G(1.5, -0.5, 0.7)"),
    ("call_params", "H(0.3, 0.9, -2)"),
    ("select3", "select(-1, 5, 6) + select(1, 5, 6)"),
    ("select4", "select(0, 1, 2, 3) * 10 + select(2, 1, 2, 3)"),
    ("minmax", "min(3, -1, 2) + 10*max(0.5, 4, 2)"),
    ("ternary", "Ternary(-5) + Ternary(16)"),
    ("logic", "Logic(0.5, 1) + 10*Logic(2, 0)"),
    ("sum_prod", "Sum(5.5, 0.7, -1.25)"),
    ("sum_nested", "Nest(0.5, 2)"),
    ("sum_shadowed", "Shadow(2, 3, 0)"),
    ("modiv", "Modiv(-7.5, 2)"),
    ("math", "Math(0.3)"),
    ("f_sphere", "f_sphere(0.3, -0.7, 1.1, 0.5)"),
    (
        "f_rounded_box",
        "f_rounded_box(0.9, 0.2, -0.3, 0.1, 1, 0.5, 0.7)",
    ),
    ("f_noise3d", "f_noise3d(0.37, 1.21, -2.3)"),
    (
        "f_ridged_mf",
        "f_ridged_mf(0.3, 0.5, 0.7, 0.5, 2, 6, 1, 2, 2)",
    ),
    ("iso", "Iso(0.5, 0.1, 0.4)"),
    ("bozo", "Bozo(0.35, 0.8, -1.2)"),
    ("checker", "Check(0.3, 0.1, 0.7) + 2*Check(0.8, 0.1, 0.2)"),
    ("gradient", "Grad(1.0, 0, 0)"),
    ("pigment_red", "Pig(0, 0.25, 0).red"),
    ("pigment_gray", "Pig(0, 0.25, 0).gray"),
    (
        "pigment_filter",
        "Pig(0, 0.75, 0).filter + 10*Pig(0, 0.75, 0).transmit",
    ),
    ("transform", "Tr(0.5, 0.5, 0.5).x + 10*Tr(0.5, 0.5, 0.5).z"),
    ("spline", "Sp(0.25).y + 10*Sp(1.5).z"),
    ("in_function", "Mixed(0.1, 0.6, 0.2)"),
];

/// The `name value` lines a renderer printed (POV-Ray prints its own lines too).
fn values(text: &str) -> Vec<(String, f64)> {
    text.lines()
        .filter_map(|l| {
            let (name, v) = l.trim().split_once(' ')?;
            if !VALUES.iter().any(|(n, _)| *n == name) {
                return None;
            }
            Some((name.to_string(), v.trim().parse().ok()?))
        })
        .collect()
}

/// The `#debug` text POV-Ray and luz print for `scene`, written to `dir/name`
/// and parsed by each at 8 × 8 with the include folder, if any.
fn debug_texts(
    povray: &std::path::Path,
    dir: &std::path::Path,
    name: &str,
    scene: &str,
    includes: Option<&std::path::Path>,
) -> (String, String) {
    let path = dir.join(name);
    std::fs::write(&path, scene).unwrap();
    let mut args = vec![
        format!("+I{name}"),
        "-O/dev/null".into(),
        "+W8".into(),
        "+H8".into(),
        "-D".into(),
    ];
    args.extend(includes.map(|i| format!("+L{}", i.display())));
    let o = std::process::Command::new(povray)
        .current_dir(dir)
        .args(&args)
        .output()
        .expect("povray runs");
    let pov = String::from_utf8_lossy(&o.stderr).into_owned();
    let out = dir.join("debug.png");
    let mut luz_args = vec![
        "render",
        path.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--output",
        out.to_str().unwrap(),
    ];
    if let Some(i) = includes {
        luz_args.extend(["--include-path", i.to_str().unwrap()]);
    }
    let o = run(&luz_args);
    assert!(o.status.success(), "{}", stderr(&o));
    (pov, stderr(&o))
}

#[test]
fn function_values_match_povray() {
    let (Some(povray), Some(includes)) = (povray_binary(), povray_includes()) else {
        return;
    };
    let dir = scratch("functions-values");
    let mut scene = format!("#version 3.7;\n{DECLARATIONS}");
    for (name, e) in VALUES {
        scene.push_str(&format!(
            "#debug concat(\"{name} \", str({e}, 0, 12), \"\\n\")\n"
        ));
    }
    scene.push_str("camera { location -5*z look_at 0 }\nsphere { 0, 1 pigment { rgb 1 } }\n");
    let (pov_text, luz_text) = debug_texts(&povray, &dir, "values.pov", &scene, Some(&includes));
    let pov = values(&pov_text);
    assert_eq!(pov.len(), VALUES.len(), "POV-Ray printed {pov:?}");
    let luz = values(&luz_text);
    assert_eq!(luz.len(), VALUES.len(), "luz printed {luz:?}");
    let wrong: Vec<String> = pov
        .iter()
        .zip(&luz)
        .filter(|((n, a), (_, b))| {
            // POV-Ray keeps colours in single precision: what reads a
            // pigment agrees to float rounding only.
            let tol = if n.starts_with("pigment") || *n == "in_function" {
                1e-7
            } else {
                1e-9
            };
            (a - b).abs() > tol * a.abs().max(1.0)
        })
        .map(|((n, a), (_, b))| format!("{n}: POV-Ray {a}, luz {b}"))
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// The `function` pattern in pigments (of a declared function, of an internal
/// one, of a pigment function's member) and in a normal, against POV-Ray's
/// image (measured 0.0000 at 96 × 72).
#[test]
fn function_patterns_match_povray() {
    let (Some(povray), Some(includes)) = (povray_binary(), povray_includes()) else {
        return;
    };
    let dir = scratch("functions-patterns");
    std::fs::copy(includes.join("functions.inc"), dir.join("functions.inc")).unwrap();
    let body = format!(
        "{DECLARATIONS}\
         camera {{ location <0, 0, -4> look_at 0 }}\n\
         light_source {{ <-5, 10, -8> rgb 1 }}\n\
         plane {{ z, 1 pigment {{ function {{ G(x, y, z) * 0.5 }} color_map {{ [0 rgb <1, 0.8, 0>] [1 rgb <0, 0.3, 1>] }} }} }}\n\
         sphere {{ <-1.2, 0.5, 0>, 0.7 pigment {{ function {{ f_noise3d(x*4, y*4, z*4) }} }} }}\n\
         sphere {{ <0.3, 0.5, 0>, 0.7 pigment {{ function {{ Pig(x, y, z).gray }} }} normal {{ function {{ sin(x*10)*cos(y*10) }} 0.6 }} }}\n\
         sphere {{ <1.5, -0.6, 0>, 0.7 pigment {{ function {{ Bozo(x, y, z) + Check(x, y, z)*0.3 }} color_map {{ [0 rgb 0] [1 rgb <1, 0.5, 0.2>] }} }} }}\n"
    );
    let f = flip_against_povray(&povray, &dir, "function_patterns", &body);
    assert!(f <= 0.01, "mean FLIP {f}");
}

/// `seed()` and `rand()` give POV-Ray 3.7's numbers (its 32-bit generator
/// over 2^32 - 1), so scenes that scatter objects at random place them where
/// POV-Ray does.
#[test]
fn rand_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("functions-rand");
    let mut scene =
        String::from("#version 3.7;\n#declare A = seed(9821);\n#declare B = seed(-7);\n");
    for i in 0..8 {
        scene.push_str(&format!(
            "#debug concat(\"r{i} \", str(rand(A) + 10*rand(B), 0, 12), \"\\n\")\n"
        ));
    }
    scene.push_str("camera { location -5*z look_at 0 }\nsphere { 0, 1 }\n");
    let (pov_text, luz_text) = debug_texts(&povray, &dir, "rand.pov", &scene, None);
    let nums = |text: &str| -> Vec<f64> {
        text.lines()
            .filter_map(|l| {
                l.trim()
                    .strip_prefix('r')?
                    .split_once(' ')?
                    .1
                    .trim()
                    .parse()
                    .ok()
            })
            .collect()
    };
    let pov = nums(&pov_text);
    assert_eq!(pov.len(), 8, "POV-Ray printed {pov:?}");
    let luz = nums(&luz_text);
    assert_eq!(luz.len(), 8, "luz printed {luz:?}");
    for (a, b) in pov.iter().zip(&luz) {
        assert!((a - b).abs() < 1e-11, "POV-Ray {a}, luz {b}");
    }
}

/// `spline { }` of each kind (linear, quadratic, cubic as Catmull-Rom
/// between the second and next-to-last points, natural) evaluated before,
/// between and past its points gives POV-Ray's values (printed by `#debug`
/// to six decimals; all 41 the same).
#[test]
fn splines_of_every_kind_give_povrays_values() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("functions-splines");
    let scene = "#macro P(S, name)\n#local T = -0.2;\n#while (T < 1.25)\n\
        #debug concat(name, \" \", str(T, 0, 2), \" \", vstr(2, S(T), \" \", 0, 6), \"\\n\")\n\
        #local T = T + 0.15;\n#end\n#end\n\
        #declare Pts = spline { linear_spline 0, <0, 1> 0.2, <1, 3> 0.5, <2, -1> 0.6, <4, 0> 1, <5, 2> }\n\
        P(spline { Pts }, \"linear\")\nP(spline { Pts quadratic_spline }, \"quadratic\")\n\
        P(spline { Pts cubic_spline }, \"cubic\")\nP(spline { Pts natural_spline }, \"natural\")\n\
        #declare F = function { spline { Pts natural_spline } }\n\
        #debug concat(\"function \", vstr(2, F(0.33), \" \", 0, 6), \"\\n\")\n\
        sphere { 0, 1 }\n";
    let (pov_text, luz_text) = debug_texts(&povray, &dir, "splines.pov", scene, None);
    let values = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| {
                ["linear ", "quadratic ", "cubic ", "natural ", "function "]
                    .iter()
                    .any(|k| l.starts_with(k))
            })
            .map(str::to_string)
            .collect()
    };
    let (pov, luz) = (values(&pov_text), values(&luz_text));
    assert_eq!(pov.len(), 41, "POV-Ray printed {pov:?}");
    assert_eq!(luz, pov);
}
