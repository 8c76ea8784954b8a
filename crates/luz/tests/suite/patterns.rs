//! Pattern features against POV-Ray 3.7's images of small scenes that show
//! them (96 × 72, no antialiasing, mean LDR FLIP): every kind of `warp`, in
//! pigments and normals, interleaved with transforms, and the `average` pattern.

use crate::common::{povray_binary, scratch};
use crate::reference::flip_against_povray;

/// Each warp (repeat with offset and flip, turbulence, spherical, cylindrical,
/// toroidal, planar, cubic, black holes plain, inverted, repeated and moved at
/// random) and a warp in a normal (measured 0.0000).
#[test]
fn warps_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-warps");
    let body = "camera { location <0, 3, -7> look_at <0, 0.3, 0> angle 50 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        plane { y, -1.5 pigment { checker rgb 0.9 rgb 0.4 warp { repeat x*0.7 offset <0, 0, 0.3> flip x } scale 0.5 warp { turbulence 0.3 octaves 3 } } }\n\
        sphere { <-2, 0, 0>, 0.9 pigment { gradient x color_map { [0 rgb <1,0,0>] [1 rgb <0,0,1>] } scale 0.3 warp { spherical orientation y dist_exp 1 } } }\n\
        sphere { <0, 0, 0>, 0.9 pigment { checker rgb 1 rgb 0 scale 0.25 warp { cylindrical } rotate 20 } }\n\
        sphere { <2, 0, 0>, 0.9 pigment { onion color_map { [0 rgb 1] [1 rgb <0,0.5,0>] } scale 0.2 warp { black_hole <0.3, 0.2, -0.8>, 0.6 strength 1.5 falloff 3 } warp { black_hole <-0.3, 0.3, -0.7>, 0.4 inverse } translate <2, 0, 0> } }\n\
        box { <-1, -1, -1>, <1, 1, 1> pigment { brick rgb 1 rgb <0.8,0.2,0> scale 0.05 warp { cubic } } scale 0.5 rotate <20, 30, 0> translate <-1, 1.6, 1> }\n\
        torus { 0.6, 0.25 pigment { hexagon rgb 1 rgb 0.3 rgb <0,0,1> scale 0.1 warp { toroidal major_radius 0.6 dist_exp 0.5 } } translate <1, 1.5, 1> }\n\
        sphere { <0, 1.8, 2>, 0.5 pigment { bozo scale 0.1 warp { planar } warp { black_hole 0, 0.3 repeat <1.4, 1.4, 1.4> turbulence <0.2, 0.2, 0.2> } } }\n\
        sphere { <2.8, 1.8, 2>, 0.5 pigment { rgb 0.8 } normal { bumps 1 scale 0.1 warp { turbulence 0.5 } } }\n";
    let f = flip_against_povray(&povray, &dir, "warps", body);
    assert!(f <= 0.02, "mean FLIP {f}");
}

/// `average` and `pigment_pattern` (in a pigment and in a normal): weighted pigments (one given without its weight, as POV-Ray
/// allows when the entry does not start with a number), a transparent entry,
/// and the average's own transform reaching its pigments once (measured
/// 0.0000 at 160 × 120).
#[test]
fn average_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-average");
    let body = "camera { location <0, 0, -4> look_at 0 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        sphere { <-1.1, 0, 0>, 1 pigment { average pigment_map { [1 gradient x color_map { [0 rgb <1,0,0>] [1 rgb 0] }] [2 checker rgb <0,0,1> rgb 1 scale 0.3] [0.5 rgb <0,1,0>] } scale 0.5 } }\n\
        sphere { <1.1, 0, 0>, 1 pigment { average pigment_map { [function { abs(x) } color_map { [0 rgb 0] [1 rgb <3, 0, 0>] } scale 0.4] [3 rgbt <1, 1, 0, 0.5>] } translate y*0.3 } }\n\
        sphere { <0, -1.2, -1>, 0.5 pigment { pigment_pattern { gradient x color_map { [0 rgb <1, 0, 0>] [1 rgb <0, 1, 1>] } scale 0.3 } color_map { [0 rgb 0] [0.6 rgb <1, 1, 0>] } } normal { pigment_pattern { bozo scale 0.1 } 0.8 } }\n";
    let f = flip_against_povray(&povray, &dir, "average", body);
    assert!(f <= 0.01, "mean FLIP {f}");
}

/// Patterned textures: a checker of textures, a texture_map over gradient and
/// over turbulent bozo (one entry with its own normal), `tiles` (POV-Ray keeps
/// the first tile as the checker's second entry), a hexagon of textures with
/// a nested texture_map, and an `average` of textures, each blended texture
/// shaded in full (highlights, reflection) as POV-Ray does (measured 0.0090
/// at 96 × 72).
#[test]
fn patterned_textures_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-textures");
    let body = "camera { location <0, 3, -7> look_at <0, 0.3, 0> angle 50 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        #declare T1 = texture { pigment { rgb <1, 0.3, 0.2> } finish { phong 0.8 } }\n\
        #declare T2 = texture { pigment { rgb <0.2, 0.4, 1> } finish { reflection 0.3 } }\n\
        plane { y, -1 texture { checker texture { T1 }, texture { pigment { rgb 0.9 } } scale 0.7 } }\n\
        sphere { <-2, 0, 0>, 0.9 texture { gradient y texture_map { [0.2 T1] [0.8 T2] } scale 0.5 translate y*0.2 } }\n\
        sphere { <0, 0, 0>, 0.9 texture { bozo turbulence 0.3 texture_map { [0 T1] [0.5 pigment { rgb <0,1,0> } normal { bumps 0.5 scale 0.1 }] [1 T2] } scale 0.4 } }\n\
        box { -0.8, 0.8 texture { tiles { texture { T1 } tile2 texture { T2 } } scale 0.4 } rotate <10, 30, 0> translate <2, 0, 0> }\n\
        sphere { <0, 1.8, 2>, 0.6 texture { hexagon texture { T1 } texture { T2 } texture { gradient x texture_map { [0 T1] [1 pigment { rgb 1 }] } } scale 0.2 rotate x*90 } }\n\
        sphere { <2.5, 1.8, 2>, 0.6 texture { average texture_map { [T1] [3 pigment { radial frequency 6 } finish { phong 1 } rotate x*90] } } }\n";
    let f = flip_against_povray(&povray, &dir, "textures", body);
    assert!(f <= 0.02, "mean FLIP {f}");
}

/// `global_settings { noise_generator }` reaches the patterns of patterned
/// textures and of `pigment_pattern` too (measured 0.0000).
#[test]
fn the_scenes_noise_generator_reaches_every_pattern() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-noise-generator");
    let body = "global_settings { noise_generator 1 }\n\
        camera { location <0, 0, -4> look_at 0 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        sphere { <-1.1, 0, 0>, 1 texture { bozo texture_map { [0 pigment { rgb <1, 0, 0> }] [1 pigment { granite scale 0.3 }] } scale 0.3 } }\n\
        sphere { <1.1, 0, 0>, 1 pigment { pigment_pattern { bozo scale 0.2 color_map { [0 rgb 0] [1 rgb 1] } } color_map { [0 rgb <0, 0, 1>] [1 rgb 1] } } }\n";
    let f = flip_against_povray(&povray, &dir, "noise_generator", body);
    assert!(f <= 0.01, "mean FLIP {f}");
}

/// The fractal patterns (`mandel`, `julia`, `magnet`): each exponent form
/// (2, 3, 4 and the binomial sums above), every interior and exterior type,
/// both magnet formulas of both kinds, POV-Ray's default colour maps, and the
/// patterns as normals, in a patterned texture, through `function { pattern
/// { } }` and as a media density.
#[test]
fn fractal_patterns_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-fractals");
    let map = "color_map { [0 rgb <0,0,0.3>] [0.3 rgb <1,0.5,0>] [1 rgb <1,1,1>] }";
    let cases: &[(&str, &str, f32)] = &[
        ("mandel 50", "", 0.01),
        ("mandel 30", map, 0.01),
        ("mandel 30 exponent 3", map, 0.01),
        ("mandel 30 exponent 3", "", 0.01),
        ("mandel 25 exponent 4 interior 1, 1", map, 0.01),
        (
            "mandel 20 exponent 7 interior 1, 1 exterior 7, 5",
            map,
            0.01,
        ),
        ("mandel 15 exponent 33 exterior 8, 3", map, 0.01),
        ("mandel 30 exponent 40", map, 0.01),
        (
            "julia <0.353, 0.288>, 30 interior 2, 0.5 exterior 6, 0.3",
            map,
            0.01,
        ),
        (
            "julia <-0.4, 0.6>, 40 exponent 4 interior 6, 0.5",
            map,
            0.01,
        ),
        ("julia <0.3, 0.5>, 20 exponent 5 exterior 2, 0.2", map, 0.01),
        ("julia <0.3, 0.5>, 20 exponent 3 exterior 3, 0.3", map, 0.01),
        ("magnet 1 mandel 40 exterior 4, 0.01", map, 0.01),
        (
            "magnet 2 mandel 30 interior 3, 1 exterior 0, 0.7",
            map,
            0.01,
        ),
        (
            "magnet 1 julia <0.2, 0.1>, 30 interior 4, 1 exterior 5, 0.002",
            map,
            0.01,
        ),
        (
            "magnet 2 julia <1.3, 0.4>, 30 interior 5, 1 exterior 1, 1",
            map,
            0.01,
        ),
    ];
    let pigments = cases.iter().map(|(pattern, map, bound)| {
        (
            format!(
                "camera {{ orthographic location <0,0,-5> look_at 0 right 4*x up 3*y }}\n\
                 plane {{ z, 0 pigment {{ {pattern} {map} scale 1.3 rotate <10, 20, 5> translate <0.3, 0.2, 0> }} \
                 finish {{ ambient 1 diffuse 0 }} }}\n"
            ),
            format!("pigment {{ {pattern} {map} }}"),
            *bound,
        )
    });
    let normals = [
        "mandel 60 0.6 scale 0.8",
        "mandel 30 0.6 exponent 5 scale 0.8 translate 0.3*x",
        "julia <0.3, 0.5>, 30 0.5 accuracy 0.01 interior 1, 1",
        "magnet 1 mandel 30 0.4 scale 0.5 translate x",
        "magnet 2 julia <1.3, 0.4>, 20 0.5 scale 0.5",
    ]
    .map(|n| {
        (
            format!(
                "camera {{ location <0,0,-4> look_at 0 angle 40 }}\n\
                 light_source {{ <-5, 6, -8> color rgb 1 }}\n\
                 sphere {{ 0, 1 pigment {{ rgb <0.8, 0.7, 0.5> }} normal {{ {n} }} \
                 finish {{ ambient 0.1 diffuse 0.8 phong 0.5 }} scale <1.2, 0.8, 1> rotate 30*y }}\n"
            ),
            format!("normal {{ {n} }}"),
            0.01f32,
        )
    });
    let scenes = [
        (
            "camera { orthographic location <0,0,-5> look_at 0 right 4*x up 3*y }\n\
             #declare F = finish { ambient 1 diffuse 0 }\n\
             plane { z, 0 texture { julia <-0.7, 0.3>, 25 texture_map { [0 pigment { rgb <0,0,1> } finish { F }] \
             [0.2 pigment { rgb <1,1,0> } finish { F }] [1 pigment { checker rgb 1 rgb 0 scale 0.1 } finish { F }] } } }\n",
            "patterned texture",
            0.01f32,
        ),
        (
            "#declare F = function { pattern { mandel 40 exponent 3 interior 1, 2 } }\n\
             camera { orthographic location <0,0,-5> look_at 0 right 4*x up 3*y }\n\
             plane { z, 0 pigment { function { F(x, y, z) * 0.8 } } finish { ambient 1 diffuse 0 } }\n",
            "function { pattern { } }",
            0.01,
        ),
        (
            "camera { location <0,0,-5> look_at 0 angle 40 }\n\
             background { rgb <0.2, 0.3, 0.5> }\n\
             box { <-1.5, -1.5, -0.2>, <1.5, 1.5, 0.2> pigment { rgbt 1 } hollow \
             interior { media { emission 1 density { mandel 30 color_map { [0 rgb 0] [1 rgb <1,0.5,0.2>] } } } } }\n",
            "media density",
            0.02,
        ),
    ]
    .map(|(body, name, bound)| (body.to_string(), name.to_string(), bound));
    for (i, (body, what, bound)) in pigments.chain(normals).chain(scenes).enumerate() {
        let mean = flip_against_povray(&povray, &dir, &format!("f{i}"), &body);
        eprintln!("{what}: mean FLIP {mean:.4}");
        assert!(mean <= bound, "{what}: mean FLIP {mean:.4} > {bound}");
    }
}

/// A fractal exponent outside 2 to 33 is warned about at its place and
/// replaced by 2, as POV-Ray does; the fractal patterns no longer say they are
/// not evaluated.
#[test]
fn fractal_exponent_out_of_range_is_a_located_warning() {
    let dir = scratch("patterns-fractal-warning");
    let s = dir.join("w.pov");
    std::fs::write(
        &s,
        "camera { location <0,0,-5> look_at 0 }\n\
         plane { z, 0 pigment { mandel 20 exponent 40 } normal { julia <0, 1>, 10 exponent 1 } }\n",
    )
    .unwrap();
    let out = dir.join("w.png");
    let s = s.to_str().unwrap();
    let o = crate::common::run(&[
        "render",
        s,
        "--output",
        out.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--strict",
    ]);
    let err = crate::common::stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("w.pov:2:43: warning: fractal exponent 40"),
        "{err}"
    );
    assert!(
        err.contains("w.pov:2:83: warning: fractal exponent 1"),
        "{err}"
    );
    assert!(!err.contains("not evaluated"), "{err}");
}

/// `tiling N`, all 27, each with POV-Ray's grey default map and with a
/// colour map that tells its tile kinds apart, and tilings as normals
/// (measured 0.0000 each but tiling 20 with the map, 0.0001).
#[test]
fn tilings_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-tilings");
    let map = "color_map { [0 rgb <0,0,0.4>] [0.33 rgb <1,0.6,0>] [0.34 rgb <0,0.5,0>] [0.66 rgb <1,1,0.6>] [0.67 rgb <0.6,0,0>] [1 rgb 1] }";
    let pigments = (1..=27).flat_map(|n| {
        [("", 0.01f32), (map, 0.01)].map(|(map, bound)| {
            (
                format!(
                    "camera {{ orthographic location <0,0,-5> look_at 0 right 8*x up 6*y }}\n\
                     plane {{ z, 0 pigment {{ tiling {n} {map} scale 0.6 rotate <90, 0, 0> rotate 7*z translate <0.3, 0.2, 0> }} \
                     finish {{ ambient 1 diffuse 0 }} }}\n"
                ),
                format!("pigment {{ tiling {n} {} }}", if map.is_empty() { "" } else { "(map)" }),
                bound,
            )
        })
    });
    let normals = [
        "tiling 1 0.5 scale 0.3",
        "tiling 3 0.8 scale 0.25 rotate 20*x",
        "tiling 7 0.6 scale 0.2 rotate <90, 20, 0>",
        "tiling 16 0.5 scale 0.2 rotate 90*x",
    ]
    .map(|n| {
        (
            format!(
                "camera {{ location <0,0,-4> look_at 0 angle 40 }}\n\
                 light_source {{ <-5, 6, -8> color rgb 1 }}\n\
                 sphere {{ 0, 1 pigment {{ rgb <0.8, 0.7, 0.5> }} normal {{ {n} }} \
                 finish {{ ambient 0.1 diffuse 0.8 phong 0.5 }} scale <1.2, 0.8, 1> rotate 30*y }}\n"
            ),
            format!("normal {{ {n} }}"),
            0.01f32,
        )
    });
    for (i, (body, what, bound)) in pigments.chain(normals).enumerate() {
        let mean = flip_against_povray(&povray, &dir, &format!("t{i}"), &body);
        eprintln!("{what}: mean FLIP {mean:.4}");
        assert!(mean <= bound, "{what}: mean FLIP {mean:.4} > {bound}");
    }
}

/// `slope` in all its forms and `aoi`: the short form on a rotated sphere (the
/// normal is the world's, the pattern does not turn), a slope with its range
/// and an altitude with its range (the altitude in pattern space, scaled),
/// `point_at` with a range, a slope `texture_map` (an entry with its own
/// normal: the pattern reads the normal before it), a slope texture nested in a
/// scaled gradient's `texture_map` (the entries see the gradient's scale), a
/// slope with altitude in a normal, and `aoi` on the floor (measured 0.0000).
#[test]
fn slope_and_aoi_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-slope");
    let body = "camera { location <0, 3, -7> look_at <0, 0.3, 0> angle 50 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        #declare R = texture { pigment { rgb <0.6, 0.5, 0.4> } }\n\
        #declare G = texture { pigment { rgb <0.2, 0.7, 0.2> } normal { bumps 0.5 scale 0.05 } }\n\
        #declare W = texture { pigment { rgb 1 } finish { phong 0.6 } }\n\
        plane { y, -1 pigment { aoi color_map { [0.5 rgb <0, 0, 0.4>] [1 rgb <1, 1, 0.8>] } } }\n\
        sphere { <-2, 0, 0>, 0.9 pigment { slope y color_map { [0 rgb <1, 0, 0>] [0.5 rgb <0, 1, 0>] [1 rgb <0, 0, 1>] } } rotate z*40 }\n\
        sphere { <0, 0, 0>, 0.9 pigment { slope { -y*3, 0, 0.5 altitude y, -0.9, 0.9 } color_map { [0 rgb 0] [1 rgb 1] } scale 2 } }\n\
        sphere { <2, 0, 0>, 0.9 pigment { slope { point_at <5, 5, -5>, 0.5, 1 } color_map { [0 rgb <0.2, 0, 0.3>] [1 rgb <1, 0.8, 0>] } } }\n\
        box { <-0.9, -0.9, -0.9>, <0.9, 0.9, 0.9> texture { slope { y, 0, 1 } texture_map { [0.7 R] [0.8 G] } } rotate <30, 20, 10> translate <-1.3, 1.6, 1.5> }\n\
        #declare S = texture { slope { -y altitude y, 0, 1 } texture_map { [0.5 R] [0.5 W] } }\n\
        sphere { <1.3, 1.6, 1.5>, 0.8 texture { gradient y scale 2 texture_map { [0.3 S] [0.6 G] } } }\n\
        sphere { <3.2, 1.7, 2>, 0.6 pigment { rgb 0.8 } normal { slope { y altitude y*2, 0, 0.4 } 1 scale 0.1 } }\n";
    let f = flip_against_povray(&povray, &dir, "slope", body);
    assert!(f <= 0.01, "mean FLIP {f}");
}

/// The `object` pattern: a union of a declared torus and a sphere, scaled
/// inside the pattern and moved with it; a CSG difference with colour
/// entries and the pattern's transforms; an intersection turned inside the
/// pattern with pigment entries (a checker and a gradient); texture entries
/// (each shaded in full); an object pattern of textures inside a gradient's
/// `texture_map`; POV-Ray's default entries (blue, green) under turbulence
/// (measured 0.0000).
#[test]
fn object_pattern_matches_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-object");
    let body = "camera { location <0, 3, -7> look_at <0, 0.3, 0> angle 50 }\n\
        light_source { <-5, 10, -8> rgb 1 }\n\
        #declare O = difference { box { -1, 1 } sphere { 0, 1.25 } }\n\
        #declare Ring = torus { 0.6, 0.2 rotate x*90 }\n\
        #declare T1 = texture { pigment { rgb <1, 0.3, 0.2> } finish { phong 0.8 } }\n\
        #declare T2 = texture { pigment { rgb <0.2, 0.4, 1> } finish { reflection 0.3 } }\n\
        plane { y, -1 pigment { object { union { object { Ring } sphere { <1.5, 0, 0>, 0.5 } scale 1.5 } color rgb 0.9 color rgb <0, 0.4, 0> } translate <0, -1, 0> } }\n\
        sphere { <-2, 0, 0>, 0.9 pigment { object { O rgb <1, 1, 0>, rgb <0.3, 0, 0.5> } scale 0.8 translate <-2, 0, 0> } }\n\
        box { -0.8, 0.8 pigment { object { intersection { sphere { 0, 1 } cylinder { -y, y, 0.5 } rotate z*30 } pigment { checker rgb 1 rgb 0 scale 0.2 } pigment { gradient x color_map { [0 rgb <1,0,0>] [1 rgb <0,0,1>] } scale 0.5 } } } rotate <10, 30, 0> }\n\
        sphere { <2, 0, 0>, 0.9 texture { object { O texture { T1 }, texture { T2 } } scale 0.8 rotate y*30 translate <2, 0, 0> } }\n\
        #declare S = texture { object { object { Ring scale 0.4 } texture { T2 } texture { pigment { rgb 1 } } } }\n\
        sphere { <0, 1.8, 2>, 0.6 texture { gradient x texture_map { [0.4 S] [0.6 T1] } } }\n\
        sphere { <2.5, 1.8, 2>, 0.6 pigment { object { sphere { 0, 1 scale <1, 0.3, 1> } } scale 0.7 warp { turbulence 0.2 } translate <2.5, 1.8, 2> } }\n";
    let f = flip_against_povray(&povray, &dir, "object", body);
    assert!(f <= 0.01, "mean FLIP {f}");
}

/// A patterned texture's entries are evaluated at its pattern's transformed
/// point, so a transform given before the `texture_map` reaches them too:
/// the checker of the first entry is scaled by 4 with the gradient, and the
/// entries of a bozo turned, moved and scaled before its map, then scaled after
/// it, follow all of it (measured 0.0000; 0.281 before).
#[test]
fn texture_map_entries_see_the_patterns_earlier_transforms() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("patterns-entry-transforms");
    let body = "camera { location <0, 0, -5> look_at <0, 0, 0> }\n\
        light_source { <5, 10, -10> rgb 1 }\n\
        plane { z, 0 texture { gradient x scale 4 texture_map { [0.5 pigment { checker rgb 1 rgb 0 }] [0.5 pigment { rgb <1, 0, 0> }] } } }\n\
        sphere { <0, 0, -1>, 1 texture { bozo rotate z*30 translate y*0.2 scale 0.5 texture_map { [0.3 pigment { gradient y color_map { [0 rgb 0] [1 rgb <0, 1, 0>] } }] [0.7 pigment { checker rgb 1 rgb <0, 0, 1> scale 0.3 }] } scale 1.5 } }\n";
    let f = flip_against_povray(&povray, &dir, "entry_transforms", body);
    assert!(f <= 0.01, "mean FLIP {f}");
}
