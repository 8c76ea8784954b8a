//! POV-Ray's objects beyond the first few, each against POV-Ray 3.7's image of a
//! small scene that shows it, rendered in the same run (96 × 72, no antialiasing,
//! mean LDR FLIP). The shapes' own hits, normals, insides and bounds are tested
//! in `luz-render`'s shape tests.

use crate::common::{povray_binary, scratch};
use crate::reference::{flip_against_povray, flip_against_povray_of};

/// Camera, light and floor shared by the object scenes.
const STAGE: &str = "camera { location <0, 3, -7> look_at <0, 0.3, 0> angle 50 }\n\
    light_source { <-5, 10, -8> rgb 1 }\n\
    light_source { <6, 4, -3> rgb 0.4 }\n\
    plane { y, -1.5 pigment { checker rgb 0.9 rgb 0.4 } }\n";

fn check(name: &str, cases: &[(&str, &str)], bound: f32) {
    if povray_binary().is_some() {
        check_in(&scratch(name), cases, bound);
    }
}

/// [`check`] in a folder made already (with the files the scenes read).
fn check_in(dir: &std::path::Path, cases: &[(&str, &str)], bound: f32) {
    let Some(povray) = povray_binary() else {
        return;
    };
    let mut worst = Vec::new();
    for (case, body) in cases {
        let f = flip_against_povray(&povray, dir, case, &format!("{STAGE}{body}"));
        if f > bound {
            worst.push(format!("{case}: {f:.4}"));
        }
    }
    assert!(worst.is_empty(), "mean FLIP over {bound}: {worst:?}");
}

/// `quadric`, `cubic`, `quartic`, `poly` and `polynomial`, alone, clipped and in
/// CSG: an ellipsoid, a clipped paraboloid and hyperboloid, a quartic torus (the
/// `torus` object's surface), a sextic of three nested shells cut open, a cubic
/// saddle and a `polynomial` sphere.
#[test]
fn algebraic_surfaces_match_povray() {
    check(
        "objects-poly",
        &[
            (
                "quadrics",
                "quadric { <1, 2, 1.5>, <0.4, 0, 0>, <0, 0, 0>, -1 pigment { rgb <1, 0.3, 0.2> } translate <-2.2, 0, 0> }\n\
                 quadric { <1, 0, 1>, <0, 0, 0>, <0, -1, 0>, 0 clipped_by { box { -1.2, 1.2 } } pigment { rgb <0.2, 0.5, 1> } }\n\
                 intersection { quadric { <1, -1, 1>, <0, 0, 0>, <0, 0, 0>, -0.1 } box { -1, 1 } pigment { rgb <0.3, 1, 0.3> } translate <2.2, 0, 0> }\n",
            ),
            (
                "quartic_torus",
                "quartic { <1, 0, 0, 0, 2, 0, 0, 2, 0, -2.72, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 1.28, 0, 0, 0, 0, 1, 0, -2.72, 0, 0.4096>\n\
                   sturm pigment { rgb <1, 0.8, 0.2> } rotate <-60, 20, 0> }\n",
            ),
            (
                "shells_and_cubic",
                "difference { polynomial { 4, xyz(4,0,0): 1, xyz(0,4,0): 1, xyz(0,0,4): 1, xyz(2,2,0): 2, xyz(2,0,2): 2, xyz(0,2,2): 2,\n\
                   xyz(2,0,0): -5, xyz(0,2,0): -5, xyz(0,0,2): -5, xyz(0,0,0): 4 }\n\
                   box { <-3, 0, -3>, <0, 3, 0> } pigment { rgb <0.9, 0.4, 0.9> } translate <-1.5, 0, 0> }\n\
                 cubic { <0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -1, 0, 0> clipped_by { sphere { 0, 1.3 } }\n\
                   pigment { rgb <0.2, 0.9, 0.9> } translate <1.8, 0, 0> }\n",
            ),
        ],
        0.02,
    );
}

/// `superellipsoid`: a rounded box, a cylinder, a star and one cut by CSG
/// (measured 0.0012 at 320 × 240).
#[test]
fn superellipsoids_match_povray() {
    check(
        "objects-superellipsoid",
        &[(
            "superellipsoids",
            "superellipsoid { <0.25, 0.25> pigment { rgb <1, 0.3, 0.2> } scale 0.8 rotate <20, 30, 0> translate <-2.2, 0, 0> }\n\
             superellipsoid { <1, 0.2> pigment { rgb <0.2, 0.5, 1> } scale 0.8 rotate <-70, 0, 0> }\n\
             superellipsoid { <2.5, 2.5> pigment { rgb <0.3, 1, 0.3> } rotate <10, 40, 0> translate <2.2, 0, 0> }\n\
             difference { superellipsoid { <0.5, 1> } sphere { <0, 0, -1>, 0.7 } pigment { rgb <1, 0.9, 0.3> } scale 0.7 translate <0, -0.7, -2.5> }\n",
        )],
        0.02,
    );
}

/// `text`: POV-Ray's own fonts (Times, Cyrvetica, Crystal, and `internal 0`/`internal 2`
/// read from the same files) laid out with their
/// advances, side bearings, kerning and an offset, alone, rotated and cut
/// out of a box (measured 0.0012 at 320 × 240).
#[test]
fn text_matches_povray() {
    let fonts = std::path::Path::new("/usr/share/povray-3.7/include");
    if povray_binary().is_none() {
        return;
    }
    let dir = scratch("objects-text");
    for f in ["timrom.ttf", "cyrvetic.ttf", "crystal.ttf", "povlogo.ttf"] {
        std::fs::copy(fonts.join(f), dir.join(f)).expect("povray-includes has POV-Ray's fonts");
    }
    check_in(
        &dir,
        &[(
            "text",
            "text { ttf \"timrom.ttf\" \"AVe 08&\" 0.3, 0 pigment { rgb <1, 0.3, 0.2> } translate <-2, 0.6, 0> }\n\
             text { internal 2 \"Quo@%\" 0.5, <0.1, 0, 0> pigment { rgb <0.2, 0.5, 1> } rotate <0, 30, 0> translate <-1.8, -0.6, 0> }\n\
             difference { box { <-0.2, -0.2, 0.1>, <1.6, 1, 0.5> } text { ttf \"crystal.ttf\" \"ok\" 1, 0 translate <0, 0, -0.2> }\n\
               pigment { rgb <0.3, 1, 0.3> } translate <1.0, -0.9, -1> }\n\
             text { internal 0 \"P\" 0.2, 0 pigment { rgb 1 } translate <1.5, 1.2, 0> }\n",
        )],
        0.02,
    );
}

/// `prism`: linear, quadratic, cubic and Bézier outlines, a hole, and a conic
/// sweep (measured 0.0012 at 320 × 240).
#[test]
fn prisms_match_povray() {
    check(
        "objects-prism",
        &[(
            "prisms",
            "prism { linear_sweep linear_spline -1, 0.5, 10, <-1,-1>, <1,-1>, <1,1>, <-1,1>, <-1,-1>, <-0.5,-0.5>, <0.5,-0.5>, <0.5,0.5>, <-0.5,0.5>, <-0.5,-0.5>\n\
               pigment { rgb <1, 0.3, 0.2> } rotate <0, 20, 0> translate <-2.4, 0, 0> }\n\
             prism { cubic_spline 0, 1, 8, <0.5,-0.6>, <1,0>, <0,1>, <-1,0>, <0,-1>, <1,0>, <0,1>, <-0.5, 0.6> pigment { rgb <0.2, 0.5, 1> } translate <0, -1.2, 0> }\n\
             prism { conic_sweep linear_spline 0, 1, 5, <1,1>, <-1,1>, <-1,-1>, <1,-1>, <1,1> rotate <180, 0, 0> translate <0, 1.2, 0> pigment { rgb <0.3, 1, 0.3> } scale 0.9 translate <0, -0.5, 0> }\n\
             prism { bezier_spline 0, 0.8, 8, <0,0>, <1,0>, <1,1>, <0,1>, <0,1>, <-1,1>, <-1,0>, <0,0> pigment { rgb <1,0.9,0.3> } translate <2.2, -1, 0> }\n\
             prism { quadratic_spline -0.3, 0.3, 6, <0,-1>, <1,0>, <0,1>, <-1,0>, <0,-1>, <1,0> pigment { rgb <0.9,0.4,0.9> } rotate <-90, 0, 0> scale 0.6 translate <2, 0.6, -1.5> }\n",
        ), (
            // A linear outline left open: POV-Ray closes it (with a warning), and so does luz.
            "open_outline",
            "prism { 0, 1, 4, <0,0>, <1,0>, <1,1>, <0,1> pigment { rgb <1, 0.3, 0.2> } rotate <0, -60, 0> translate <-0.5, -1, -1> }\n",
        )],
        0.02,
    );
}

/// `lathe`: linear, cubic, Bézier and quadratic profiles, one cut by CSG
/// (which shows POV-Ray's rule that nearer the axis than the curve's least
/// radius is outside; measured 0.0011 at 320 × 240).
#[test]
fn lathes_match_povray() {
    check(
        "objects-lathe",
        &[(
            "lathes",
            "lathe { linear_spline 5, <0, -1>, <1, -1>, <0.6, 0>, <1, 1>, <0, 1> pigment { rgb <1, 0.3, 0.2> } translate <-2.4, -0.3, 0> }\n\
             lathe { cubic_spline 7, <0.3, -1.5>, <0, -1>, <0.8, -0.6>, <0.3, 0.2>, <0.8, 0.9>, <0, 1.2>, <0.3, 1.5> pigment { rgb <0.2, 0.5, 1> } rotate <-30, 0, 0> }\n\
             lathe { bezier_spline 8, <0, -1>, <1.2, -1>, <0.2, 0>, <0.6, 0>, <0.6, 0>, <1, 0.3>, <0.5, 1>, <0, 1> sturm pigment { rgb <0.3, 1, 0.3> } translate <2.3, -0.3, 0> }\n\
             difference { lathe { quadratic_spline 5, <0, -1>, <0.8, -0.8>, <0.6, 0>, <0.9, 0.6>, <0.3, 1> } box { <0, -2, -2>, <2, 2, 0> }\n\
               pigment { rgb <1, 0.9, 0.3> } scale 0.8 translate <0.3, -0.7, -2.2> }\n",
        )],
        0.02,
    );
}

/// `sor`: a closed vase, an open cup (its inside seen through the top), a
/// waisted sor of four points with `sturm`, a checker and `clipped_by`, and
/// one cut by CSG. The cup
/// has no `sturm`: POV-Ray's Sturm solver misses some of its inner wall's
/// crossings with shadow rays (lit specks where its closed-form cubic, and
/// luz, find the wall), so only there do the images differ (0.0014 at
/// 320 × 240 with `sturm` on the cup; measured 0.0000 at 320 × 240 as here).
#[test]
fn sors_match_povray() {
    check(
        "objects-sor",
        &[(
            "sors",
            "sor { 6, <0, -1.2>, <0.8, -1>, <0.3, -0.2>, <0.9, 0.5>, <0.4, 1>, <0.6, 1.3> pigment { rgb <1, 0.3, 0.2> } translate <-2.4, 0, 0> }\n\
             sor { 5, <0.2, -1>, <0.5, -0.8>, <0.9, 0.2>, <0.4, 0.9>, <0, 1.5> open pigment { rgb <0.2, 0.5, 1> } rotate <-35, 0, 0> translate <0, 0.2, 0> }\n\
             sor { 4, <1, -2>, <0.6, -1>, <0.6, 1>, <1, 2> sturm pigment { checker rgb <0.3, 1, 0.3> rgb 1 scale 0.5 }\n\
               clipped_by { plane { -z, 0.2 } } rotate <0, 0, 20> translate <2.3, -0.3, 0> }\n\
             difference { sor { 5, <0, -1.1>, <0.9, -1>, <0.5, 0>, <0.8, 0.8>, <0.4, 1.2> } box { <0, -2, -2>, <2, 2, 0> }\n\
               pigment { rgb <1, 0.9, 0.3> } scale 0.8 translate <0.3, -0.7, -2.2> }\n",
        )],
        0.02,
    );
}

/// `bicubic_patch`: types 0 and 1 at one step (the two triangles POV-Ray
/// draws) and at four; `flatness` on a non-uniformly scaled patch (measured
/// where it is placed, as POV-Ray measures it), patches in an intersection
/// and a difference. (POV-Ray 3.7 ignores a patch's `clipped_by`, so none is
/// shown here.)
#[test]
fn bicubic_patches_match_povray() {
    check(
        "objects-bicubic",
        &[
            (
                "patch_steps",
                "#declare P = bicubic_patch { type 0 u_steps 1 v_steps 1\n\
             <0, 0, 2>, <1, 0, 0>, <2, 0, 0>, <3, 0, -2>, <0, 1, 0>, <1, 1, 0>, <2, 1, 0>, <3, 1, 0>,\n\
             <0, 2, 0>, <1, 2, 0>, <2, 2, 0>, <3, 2, 0>, <0, 3, 2>, <1, 3, 0>, <2, 3, 0>, <3, 3, -2>\n\
             translate <-1.5, -1.5, 0> scale 0.7 }\n\
             object { P pigment { rgb <1, 0.3, 0.2> } finish { phong 0.8 } rotate <20, -40, 0> translate <-1.7, 0.3, 0> }\n\
             bicubic_patch { type 1 u_steps 4 v_steps 4\n\
             <0, 0, 2>, <1, 0, 0>, <2, 0, 0>, <3, 0, -2>, <0, 1, 0>, <1, 1, 0>, <2, 1, 0>, <3, 1, 0>,\n\
             <0, 2, 0>, <1, 2, 0>, <2, 2, 0>, <3, 2, 0>, <0, 3, 2>, <1, 3, 0>, <2, 3, 0>, <3, 3, -2>\n\
             pigment { rgb <0.2, 0.5, 1> } finish { phong 0.8 } translate <-1.5, -1.5, 0> scale 0.7 rotate <20, -40, 0> translate <1.7, 0.3, 0> }\n",
            ),
            (
                "patch_flatness_csg",
                "bicubic_patch { type 1 flatness 0.05 u_steps 6 v_steps 2\n\
             <0, 0, 0>, <1, 1, 0>, <2, -1, 0>, <3, 0, 0>, <0, 0, 1>, <1, 2, 1>, <2, -2, 1>, <3, 0, 1>,\n\
             <0, 0, 2>, <1, 1, 2>, <2, -1, 2>, <3, 0, 2>, <0, 0, 3>, <1, 0, 3>, <2, 0, 3>, <3, 0, 3>\n\
             pigment { rgb <0.3, 1, 0.3> } scale <1, 0.6, 0.7> translate <-3.3, 0, -1> rotate <-20, 0, 0> }\n\
             intersection { bicubic_patch { type 0 u_steps 3 v_steps 3\n\
             <-1.5, 0, -1.5>, <-0.5, 2, -1.5>, <0.5, 2, -1.5>, <1.5, 0, -1.5>, <-1.5, 2, -0.5>, <-0.5, 3, -0.5>, <0.5, 3, -0.5>, <1.5, 2, -0.5>,\n\
             <-1.5, 2, 0.5>, <-0.5, 3, 0.5>, <0.5, 3, 0.5>, <1.5, 2, 0.5>, <-1.5, 0, 1.5>, <-0.5, 2, 1.5>, <0.5, 2, 1.5>, <1.5, 0, 1.5> }\n\
             sphere { <0, 1.5, 0>, 1.3 } pigment { rgb <1, 0.8, 0.2> } translate <1.5, -1, 0> }\n\
             difference { bicubic_patch { type 1 u_steps 3 v_steps 3\n\
             <0, 0, 0>, <1, 0, 1>, <2, 0, 1>, <3, 0, 0>, <0, 1, 1>, <1, 1, 2>, <2, 1, 2>, <3, 1, 1>,\n\
             <0, 2, 1>, <1, 2, 2>, <2, 2, 2>, <3, 2, 1>, <0, 3, 0>, <1, 3, 1>, <2, 3, 1>, <3, 3, 0> }\n\
             box { <1, 1, -1>, <2, 2, 3> } pigment { rgb <0.9, 0.4, 0.9> } rotate <-30, 0, 0> scale 0.6 translate <-0.9, -1.2, -2.6> }\n",
            ),
        ],
        0.02,
    );
}

/// `ovus`: both of POV-Ray 3.7's cases (top radius below and above the
/// bottom one), one with `sturm`, a checker and `clipped_by` (its inside
/// seen), and one cut by CSG (measured 0.0001 at 320 × 240).
#[test]
fn ovus_matches_povray() {
    check(
        "objects-ovus",
        &[(
            "ovus",
            "ovus { 1, 0.65 pigment { rgb <1, 0.3, 0.2> } translate <-2.2, -0.5, 0> }\n\
             ovus { 0.6, 1.0 pigment { rgb <0.2, 0.5, 1> } rotate <-40, 0, 0> translate <0, -0.6, 0> }\n\
             ovus { 1, 0.3 sturm pigment { checker rgb <0.3, 1, 0.3> rgb 1 scale 0.4 } clipped_by { plane { -z, 0.3 } }\n\
               rotate <0, 0, 30> translate <2.2, -0.5, 0> }\n\
             difference { ovus { 1, 0.7 } box { <0, -2, -2>, <2, 3, 0> } pigment { rgb <1, 0.9, 0.3> } scale 0.7 translate <0.3, -1, -2.5> }\n",
        )],
        0.02,
    );
}

/// `sphere_sweep`: linear, Catmull-Rom and B-spline sweeps; a B-spline
/// sweep less a box, a linear one intersected with a sphere, and a clipped,
/// scaled and turned Catmull-Rom sweep.
#[test]
fn sphere_sweeps_match_povray() {
    check(
        "objects-sphere-sweep",
        &[
            (
                "sweeps",
                "sphere_sweep { linear_spline 4, <-3, -1, 0>, 0.3, <-2, 1, 0>, 0.5, <-1, -0.5, 0.5>, 0.2, <-1.5, 0.5, -1>, 0.4 pigment { rgb <1, 0.3, 0.2> } }\n\
             sphere_sweep { cubic_spline 6, <-0.5, -1, 0>, 0.2, <0, -1, 0>, 0.3, <0.5, 0.5, 0>, 0.4, <0, 1.2, -0.5>, 0.2, <0.5, 1.5, 0>, 0.3, <1, 1, 0>, 0.3 pigment { rgb <0.2, 0.5, 1> } }\n\
             sphere_sweep { b_spline 6, <1.5, -1, 0>, 0.3, <2, -1, 0>, 0.3, <2.5, 0.5, 0>, 0.5, <2, 1.2, -0.5>, 0.2, <2.5, 1.5, 0>, 0.4, <3, 1, 0>, 0.3 tolerance 1e-4 pigment { rgb <0.3, 1, 0.3> } }\n",
            ),
            (
                "sweeps_csg",
                "difference { sphere_sweep { b_spline 5, <-3, -1, 0>, 0.5, <-2.5, -1, 0>, 0.5, <-2, 1, 0>, 0.6, <-1, 0, 0.5>, 0.4, <-0.5, 1, 0>, 0.5 }\n\
             box { <-3, 0, -2>, <0, 2, 0> } pigment { rgb <1, 0.8, 0.2> } }\n\
             intersection { sphere_sweep { linear_spline 3, <0, -1, 0>, 0.4, <1.5, 1, 0>, 0.6, <3, -1, 0.3>, 0.3 } sphere { <1.5, 0.3, 0>, 1.1 } pigment { rgb <0.9, 0.4, 0.9> } }\n\
             sphere_sweep { cubic_spline 5, <0, 0, 0>, 0.3, <1, 0, 0>, 0.3, <2, 1, 0>, 0.4, <3, 0, 0>, 0.3, <4, 0, 0>, 0.3\n\
             clipped_by { plane { y, 0.6 } } pigment { rgb <0.2, 0.9, 0.9> } scale <0.8, 1, 0.6> rotate <0, 20, 0> translate <-0.8, -1.0, -1.6> }\n",
            ),
        ],
        0.02,
    );
}

/// POV-Ray 3.7's `lathe` that draws the lemon with discs of radii `b` (at
/// height 0) and `a` (at height 1) and inner radius `r` (lengths over the
/// distance between the discs): its circle in eight Bézier arcs (within
/// 1e-6 of it), the discs as straight pieces unless `open`; the lathe is left
/// open for the modifiers.
fn lemon_lathe(a: f64, b: f64, r: f64, open: bool) -> String {
    // The circle through both rims, its centre across the chord from the axis.
    let (dx, dy) = (a - b, 1.0f64);
    let l = dx.hypot(dy);
    let k = (r * r - l * l / 4.0).max(0.0).sqrt();
    let (cx, cy) = ((a + b) / 2.0 - dy / l * k, 0.5 + dx / l * k);
    let (a0, a1) = ((0.0 - cy).atan2(b - cx), (1.0 - cy).atan2(a - cx));
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let line = |p: (f64, f64), q: (f64, f64), pts: &mut Vec<(f64, f64)>| {
        let at = |t: f64| (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
        pts.extend([p, at(1.0 / 3.0), at(2.0 / 3.0), q]);
    };
    if !open && b > 0.0 {
        line((0.0, 0.0), (b, 0.0), &mut pts);
    }
    let n = 8;
    for i in 0..n {
        let (t0, t1) = (
            a0 + (a1 - a0) * i as f64 / n as f64,
            a0 + (a1 - a0) * (i + 1) as f64 / n as f64,
        );
        let kappa = 4.0 / 3.0 * ((t1 - t0) / 4.0).tan() * r;
        let on = |t: f64| (cx + r * t.cos(), cy + r * t.sin());
        let (p0, p3) = (on(t0), on(t1));
        pts.extend([
            p0,
            (p0.0 - kappa * t0.sin(), p0.1 + kappa * t0.cos()),
            (p3.0 + kappa * t1.sin(), p3.1 - kappa * t1.cos()),
            p3,
        ]);
    }
    if !open && a > 0.0 {
        line((a, 1.0), (0.0, 1.0), &mut pts);
    }
    let list: Vec<String> = pts
        .iter()
        .map(|p| format!("<{:.9}, {:.9}>", p.0, p.1))
        .collect();
    format!(
        "lathe {{ bezier_spline {}, {} sturm",
        pts.len(),
        list.join(", ")
    )
}

/// `lemon` (POV-Ray 3.8's; 3.7 has none): against POV-Ray 3.7's render of
/// the same lemons as Bézier lathes: with discs and a checker, pointed,
/// tilted by its apex and base (and by a rotation), open, and cut by CSG
/// (measured 0.0000 at 320 × 240).
#[test]
fn lemons_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("objects-lemon");
    let luz = "lemon { <0, 1, 0>, 0.2, <0, -1, 0>, 0.4, 1.6 pigment { checker rgb <1, 0.3, 0.2> rgb 1 scale 0.3 } translate <-2.2, 0, 0> }\n\
        lemon { <0, 0.5, 0>, 0, <0, -0.5, 0>, 0, 0.7 pigment { rgb <0.2, 0.5, 1> } scale 1.5 rotate <0, 0, 30> }\n\
        lemon { <0, 1.2, 0.6>, 0.6, <0, -0.8, 0.6>, 0.36, 3.0 pigment { rgb <0.3, 1, 0.3> } rotate <-30, 0, 0> translate <2.2, 0, 0> }\n\
        lemon { <0.5, 1.4, -1>, 0.3, <0.5, 0.4, -1>, 0.5, 0.8 open pigment { rgb <0.9, 0.4, 0.9> } rotate <-60, 0, 0> }\n\
        difference { lemon { <1.2, -0.2, -2.5>, 0.3, <-0.4, -1.4, -2.5>, 0.5, 2 } box { <0, -2, -4>, <2, 0, -2.5> } pigment { rgb <1, 0.9, 0.3> } }\n";
    let pov = format!(
        "{} scale 2 translate <0, -1, 0> pigment {{ checker rgb <1, 0.3, 0.2> rgb 1 scale 0.3 }} translate <-2.2, 0, 0> }}\n\
         {} pigment {{ rgb <0.2, 0.5, 1> }} translate <0, -0.5, 0> scale 1.5 rotate <0, 0, 30> }}\n\
         {} pigment {{ rgb <0.3, 1, 0.3> }} scale 2 translate <0, -0.8, 0.6> rotate <-30, 0, 0> translate <2.2, 0, 0> }}\n\
         {} pigment {{ rgb <0.9, 0.4, 0.9> }} translate <0.5, 0.4, -1> rotate <-60, 0, 0> }}\n\
         difference {{ {} scale 2 rotate <0, 0, -53.130102354> translate <-0.4, -1.4, -2.5> }} box {{ <0, -2, -4>, <2, 0, -2.5> }} pigment {{ rgb <1, 0.9, 0.3> }} }}\n",
        lemon_lathe(0.1, 0.2, 0.8, false),
        lemon_lathe(0.0, 0.0, 0.7, false),
        lemon_lathe(0.3, 0.18, 1.5, false),
        lemon_lathe(0.3, 0.5, 0.8, true),
        lemon_lathe(0.15, 0.25, 1.0, false),
    );
    let f = flip_against_povray_of(
        &povray,
        &dir,
        "lemons",
        &format!("{STAGE}{luz}"),
        &format!("{STAGE}{pov}"),
    );
    assert!(f <= 0.02, "mean FLIP {f:.4}");
}

/// `blob`: spheres with a negative component, crossed cylinders with a
/// squashed sphere, the old `component` syntax, and a blob cut by CSG
/// (measured 0.0012 at 320 × 240).
#[test]
fn blobs_match_povray() {
    check(
        "objects-blob",
        &[(
            "blobs",
            "blob { threshold 0.6 sphere { <-0.5, 0, 0>, 1, 1 } sphere { <0.5, 0.2, 0>, 0.9, strength 1 } sphere { <0, 0.8, -0.3>, 0.5, -1 }\n\
               pigment { rgb <1, 0.3, 0.2> } translate <-2.2, 0, 0> }\n\
             blob { threshold 0.5 cylinder { <-0.8, -0.8, 0>, <0.8, 0.8, 0>, 0.5, 1 } cylinder { <0.8, -0.8, 0>, <-0.8, 0.8, 0>, 0.5, 1 }\n\
               sphere { 0, 0.7, 1 scale <1, 2, 1> } pigment { rgb <0.2, 0.5, 1> } rotate <0, 30, 0> }\n\
             blob { threshold 0.3 component 1, 1, <0,0,0> component 1, 1, <0.9, 0, 0> component 0.6, 0.8, <0.45, 0.7, 0> sturm\n\
               pigment { rgb <0.3, 1, 0.3> } translate <1.9, -0.5, 0> }\n\
             difference { blob { threshold 0.4 sphere { <0,0,0>, 1, 1 } sphere { <0.7,0,0>, 1, 1 } } box { <0, 0, -2>, <2, 2, 0> }\n\
               pigment { rgb <1, 0.9, 0.3> } scale 0.7 translate <0, -1, -2> }\n",
        )],
        0.02,
    );
}

/// `julia_fractal`: quaternion `sqr` and `cube`, a quaternion with its own
/// `slice`, one cut by CSG (all its crossings); hypercomplex `sqr`, `cube`
/// (POV-Ray's, which iterates z² again) under a non-uniform scale, `sin`,
/// `cos` on a slice; `pwr`, `reciprocal` cut by a sphere, `exp`, `cosh`; with
/// various `max_iteration` and `precision` (measured 0.0117, 0.0016 and
/// 0.0056 at 96 × 72; 0.0088, 0.0013 and 0.0053 at 320 × 240: the CSG cut
/// differs along the edges of its face, where POV-Ray orders the crossings
/// after the first by a depth that lags behind them).
#[test]
fn julia_fractals_match_povray() {
    check(
        "objects-julia",
        &[
            (
                "julia_quaternions",
                "julia_fractal { <-0.083, 0.0, -0.83, -0.025> quaternion sqr max_iteration 8 precision 15\n\
                   pigment { rgb <1, 0.4, 0.2> } scale 1.3 rotate <0, 30, 0> translate <-2.3, 0.2, 0> }\n\
                 julia_fractal { <-0.03, 0.5, -0.2, -0.5> quaternion cube max_iteration 8 precision 15\n\
                   pigment { rgb <0.2, 0.6, 1> } scale 1.6 translate <0, 0.4, 0> }\n\
                 julia_fractal { <-0.2, 0.6, 0.2, 0> slice <0.3, 0, 0.2, 1>, 0.2 max_iteration 12 precision 50\n\
                   pigment { rgb <0.3, 1, 0.3> } scale 1.2 rotate <0, -20, 30> translate <2.3, 0.2, 0> }\n\
                 intersection { julia_fractal { <0.33, 0.54, 0.52, 0.32> cube max_iteration 7 } box { <-2, -2, -0.1>, 2 }\n\
                   pigment { rgb <1, 1, 0.3> } rotate <0, 40, 0> scale 1.2 translate <0, 0.3, -2.4> }\n",
            ),
            (
                "julia_hypercomplex",
                "julia_fractal { <0.2, 0.1, 0.59, -0.2> hypercomplex sqr max_iteration 7\n\
                   pigment { rgb <1, 0.4, 0.2> } scale 1.2 rotate <83, 0, -70> translate <-2.3, 0.5, 0.5> }\n\
                 julia_fractal { <-0.745, 0, 0.113, 0.05> hypercomplex cube max_iteration 9\n\
                   pigment { rgb <0.2, 0.6, 1> } scale <1, 2, 1> rotate <135, -30, 0> scale 0.8 translate <0, 0.3, 1> }\n\
                 julia_fractal { <0.4, 0.3, 0.1, 0> hypercomplex sin max_iteration 6 precision 30\n\
                   pigment { rgb <0.3, 1, 0.3> } scale 0.5 translate <2.2, 0, 0> }\n\
                 julia_fractal { <0.4, 0.3, 0.1, 0> hypercomplex cos max_iteration 6 precision 30 slice <0, 0, 0.3, 1>, 0.1\n\
                   pigment { rgb <1, 1, 0.3> } scale 0.4 translate <-0.6, -0.6, -2> }\n",
            ),
            (
                "julia_functions",
                "julia_fractal { <-0.2, 0.6, 0.1, 0> hypercomplex pwr(2.5, 0.2) max_iteration 8\n\
                   pigment { rgb <1, 0.4, 0.2> } translate <-2, 0.3, 0> }\n\
                 intersection { julia_fractal { <0.3, 0.2, 0.1, 0> hypercomplex reciprocal max_iteration 6 } sphere { 0, 2.5 }\n\
                   pigment { rgb <0.2, 0.6, 1> } scale 0.6 translate <0.5, 0.2, 0.5> }\n\
                 julia_fractal { <0.4, 0.3, 0.1, 0> hypercomplex exp max_iteration 6 precision 30\n\
                   pigment { rgb <0.3, 1, 0.3> } scale 0.45 translate <2.3, 0.2, 0> }\n\
                 julia_fractal { <0.4, 0.3, 0.1, 0> hypercomplex cosh max_iteration 5 precision 25\n\
                   pigment { rgb <1, 1, 0.3> } scale 0.35 translate <-0.5, -0.6, -2.2> }\n",
            ),
        ],
        0.02,
    );
}

/// `isosurface`: functions.inc's internal functions and a declared one,
/// box and sphere containers (closed, so the container caps the cut), `open`,
/// `evaluate`, `all_intersections` through glass and a threshold (measured
/// 0.0000 at 320 × 240).
#[test]
fn isosurfaces_match_povray() {
    let Some(includes) = crate::common::povray_includes() else {
        return;
    };
    if povray_binary().is_none() {
        return;
    }
    let dir = scratch("objects-isosurfaces");
    std::fs::copy(includes.join("functions.inc"), dir.join("functions.inc")).unwrap();
    check_in(
        &dir,
        &[(
            "isosurface",
            "#include \"functions.inc\"\n\
             #declare Wavy = function(x, y, z, R) { f_torus(x, y, z, R, 0.3) + 0.05*sin(x*20) }\n\
             isosurface { function { Wavy(x, y, z, 0.8) } contained_by { box { -1.2, 1.2 } } max_gradient 2\n\
               pigment { rgb <1, 0.4, 0.2> } translate <-1.8, 0, 0> }\n\
             isosurface { function { f_sphere(x, y, z, 1) + 0.1*sin(y*15) } contained_by { sphere { 0, 0.9 } } max_gradient 4\n\
               pigment { rgb <0.2, 0.6, 1> } translate <0.6, 0, 0> }\n\
             isosurface { function { y + 0.2*sin(x*4)*cos(z*4) } open contained_by { box { <-0.8, -1, -0.8>, <0.8, 1, 0.8> } }\n\
               evaluate 1, 1.2, 0.95 pigment { rgb <0.3, 1, 0.3> } translate <2.2, 0, 1> }\n\
             isosurface { function { abs(x) + abs(y) + abs(z) } threshold 0.9 contained_by { box { -1, 1 } } all_intersections max_gradient 1.8\n\
               pigment { rgbf <1, 1, 1, 0.7> } interior { ior 1.3 } translate <0, 1.5, 1.5> }\n\
             isosurface { function { f_rounded_box(x, y, z, 0.1, 0.4, 0.3, 0.4) } contained_by { box { -0.5, 0.5 } }\n\
               pigment { rgb <1, 1, 0.3> } rotate <0, 30, 0> translate <-1.2, -1, -1.5> }\n",
        )],
        0.01,
    );
}

/// `height_field`: from a grey PGM, from an 8-bit colour PNG (red the high
/// byte, green the low one), and from a function on a grid; flat and
/// `smooth`, with a `water_level` cutting the bottom away, scaled and in CSG
/// (measured 0.0020 at 96 × 72).
#[test]
fn height_fields_match_povray() {
    if povray_binary().is_none() {
        return;
    }
    let dir = scratch("objects-height-fields");
    let (w, h) = (24usize, 20usize);
    let grey: Vec<u8> = (0..w * h)
        .map(|i| {
            let (x, z) = ((i % w) as f64, (i / w) as f64);
            (128.0 + 100.0 * (x * 0.5).sin() * (z * 0.4).cos()) as u8
        })
        .collect();
    luz_image::write_pgm(dir.join("hf.pgm"), w, h, &grey).unwrap();
    let colour: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            let (x, z) = ((i % w) as f64, (i / w) as f64);
            let v = 20000.0 + 15000.0 * ((x - 12.0).powi(2) + (z - 10.0).powi(2)).sqrt().cos();
            let v = v as u32;
            [(v >> 8) as u8, (v & 255) as u8, 0]
        })
        .collect();
    luz_image::write_png_rgb8(dir.join("hf.png"), w, h, &colour).unwrap();
    check_in(
        &dir,
        &[(
            "height_field",
            "height_field { pgm \"hf.pgm\" pigment { rgb <1, 0.6, 0.3> } translate <-0.5, 0, -0.5> scale <2.5, 1, 2.5> translate <-1.6, -1, 0> }\n\
             height_field { \"hf.png\" smooth water_level 0.25 pigment { rgb <0.4, 0.7, 1> } translate <-0.5, 0, -0.5> scale <2, 3, 2> translate <1.4, -1.3, 0.3> }\n\
             difference {\n\
               height_field { function 40, 30 { 0.5 + 0.3*sin(x*9)*cos(y*7) } smooth translate <-0.5, 0, -0.5> scale <2, 1, 1.5> }\n\
               sphere { <0.3, 0.6, -0.2>, 0.4 }\n\
               pigment { rgb <0.5, 1, 0.4> } rotate <-20, 10, 0> translate <0, 0.6, 1.5> }\n",
        )],
        0.02,
    );
}

/// `plane { N, D }` with a normal that is not of unit length: POV-Ray makes
/// the normal unit and keeps `D`, so the plane is `N̂ · p = D`; a backdrop, a
/// sphere cut by a slanted plane and a box cut by an inverse one (measured
/// 0.0000; 0.217 when `D` was scaled by `|N|`).
#[test]
fn planes_with_long_normals_match_povray() {
    check(
        "objects-plane",
        &[(
            "long_normals",
            "plane { <0, 0, -4>, -3 pigment { rgb <0.5, 0.6, 0.9> } }\n\
             intersection { sphere { 0, 1.2 } plane { <-1, 0, -1>, 0.3 } pigment { rgb <1, 0.4, 0.2> } translate <-1.5, 0, 0> }\n\
             difference { box { -1, 1 } plane { <0, 3, 0>, 0.4 inverse } pigment { rgb <0.3, 0.9, 0.4> } translate <1.5, 0, 0> }\n",
        )],
        0.01,
    );
}
