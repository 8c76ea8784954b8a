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
