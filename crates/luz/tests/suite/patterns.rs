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
