//! POV-Ray 3.7's scene language in luz: the compatibility table of its objects,
//! patterns, cameras, lights and global features, each *supported*, *partial* or
//! *missing*, with a snippet that shows it. `luz help language` prints it
//! (committed as `docs/language.md`), and a test parses every snippet: supported
//! ones give no warning, partial and missing ones the warning that says so.

/// How far luz supports a feature.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Rendered as POV-Ray renders it.
    Supported,
    /// Rendered, with a difference the warning names.
    Partial,
    /// Parsed and skipped (or evaluating to nothing), with a warning.
    Missing,
}

use Status::*;

/// (area, feature, status, snippet in a 3.7 scene, note).
pub const LANGUAGE: &[(&str, &str, Status, &str, &str)] = &[
    ("object", "sphere", Supported, "sphere { 0, 1 }", ""),
    ("object", "plane", Supported, "plane { y, 0 }", ""),
    ("object", "box", Supported, "box { -1, 1 }", ""),
    ("object", "cylinder", Supported, "cylinder { 0, y, 1 }", ""),
    ("object", "cone", Supported, "cone { 0, 1, y, 0.5 }", ""),
    ("object", "disc", Supported, "disc { 0, y, 1 }", ""),
    ("object", "torus", Supported, "torus { 1, 0.2 }", ""),
    ("object", "polygon", Supported, "polygon { 4, <0,0>, <1,0>, <1,1>, <0,0> }", ""),
    ("object", "triangle", Supported, "triangle { 0, x, y }", ""),
    ("object", "smooth_triangle", Supported, "smooth_triangle { 0, z, x, z, y, z }", ""),
    ("object", "mesh", Supported, "mesh { triangle { 0, x, y } }", "also obj_file and ply_file (luz's own)"),
    ("object", "mesh2", Supported, "mesh2 { vertex_vectors { 3, 0, x, y } face_indices { 1, <0, 1, 2> } }", ""),
    ("object", "union, merge, intersection, difference", Supported, "difference { sphere { 0, 1 } box { 0, 2 } }", ""),
    ("object", "light_group, global_lights", Supported, "light_group { sphere { 0, 1 } light_source { <2, 3, -4> rgb 1 } global_lights on }", "a group's lights light only its objects (media are lit by the global lights only)"),
    ("object", "double_illuminate", Supported, "sphere { 0, 1 double_illuminate }", "lights behind a surface light it too, in the classic method (not the photons gathered on it)"),
    ("object", "clipped_by, bounded_by, inverse", Supported, "sphere { 0, 1 clipped_by { plane { y, 0 } } }", ""),
    ("object", "blob", Supported, "blob { threshold 0.5 sphere { 0, 1, 1 texture { pigment { rgb 1 } } } }", "spheres, cylinders, `component`, strengths and transforms by POV-Ray's quartics; a component's own texture is blended by the magnitude of its field, as POV-Ray blends them"),
    ("object", "lathe", Supported, "lathe { linear_spline 3, <0, 0>, <1, 1>, <0, 2> }", "linear, quadratic, cubic and Bézier profiles; the degree-6 ray polynomial by Sturm sequences"),
    ("object", "sor", Supported, "sor { 4, <0, 0>, <1, 0>, <1, 1>, <0, 1> open }", "POV-Ray's cubic in the squared radius; caps unless `open`; the ray's cubic by Sturm sequences (`sturm` is accepted and always in effect)"),
    ("object", "prism", Supported, "prism { 0, 1, 4, <0, 0>, <1, 0>, <0, 1>, <0, 0> }", "linear, quadratic, cubic and Bézier splines; linear and conic sweeps; open"),
    ("object", "superellipsoid", Supported, "superellipsoid { <1, 1> }", "POV-Ray's method: the ray cut at the nine planes of symmetry, sign changes bisected, dips searched"),
    ("object", "height_field", Supported, "height_field { function 8, 8 { x } smooth water_level 0.1 }", "from PNG, GIF, TGA, PGM, PPM, JPEG, BMP, HDR and EXR files (heights as POV-Ray takes them: palette index, grey, or red and green bytes), Fractint POT files (16-bit heights in a double-width GIF) and from functions; smooth normals stored as POV-Ray stores them; `hierarchy` accepted"),
    ("object", "text", Supported, "text { ttf \"timrom.ttf\" \"a\" 1, 0 }", "TrueType glyphs (quadratic and cubic outlines) laid out by POV-Ray's rules: advances, side bearings, `kern` pairs, the offset; `internal 0-3` are POV-Ray's four built-in fonts, read from fonts-povray's files on the include path"),
    ("object", "julia_fractal", Supported, "julia_fractal { <0, 0, 0, 0> }", "quaternion sqr and cube, hypercomplex sqr, cube, reciprocal, pwr and the 14 complex functions, slice, max_iteration, precision; POV-Ray 3.7's ray march, bisection, bounding sphere and normals, its quirks included"),
    ("object", "isosurface", Supported, "isosurface { function { x*x + y*y + z*z - 1 } contained_by { sphere { 0, 1.2 } } }", "POV-Ray 3.7's root search (max_gradient, accuracy, evaluate, max_trace, all_intersections, open, threshold; box and sphere containers); not POV-Ray's between-rays shortcut, so a too-low max_gradient misses less than in POV-Ray"),
    ("object", "parametric", Supported, "parametric { function { u } function { v } function { 0 } <0, 0>, <1, 1> }", "the nearest point in the container, found on a grid of the surface and refined by Newton's method (precompute and max_gradient are accepted and not needed: where a scene's max_gradient is below the functions' slopes and nothing is precomputed, POV-Ray misses parts of the surface that luz shows)"),
    ("object", "quadric", Supported, "quadric { <1, 1, 1>, <0, 0, 0>, <0, 0, 0>, -1 }", "closed-form roots; ellipsoids get finite bounds, other quadrics are unbounded as in POV-Ray"),
    ("object", "quartic, cubic, poly, polynomial", Supported, "poly { 2, <1, 0, 0, 0, 1, 0, 0, 1, 0, -1> }", "orders 2 to 35; every order above 2 by Sturm sequences (`sturm` is accepted and always in effect)"),
    ("object", "ovus", Supported, "ovus { 1, 0.5 }", "POV-Ray 3.7's two spheres joined by a spindle torus (a top radius of at least twice the bottom one makes the sphere, as in 3.7); also 3.8's `radius`, `distance` and `precision`"),
    ("object", "lemon", Supported, "lemon { <0, 1, 0>, 0.2, <0, 0, 0>, 0.3, 0.8 open }", "POV-Ray 3.8's object (3.7 has none): the inner radius raised to the least that reaches both rims, with a warning, as 3.8 does"),
    ("object", "bicubic_patch", Supported, "bicubic_patch { type 0 <0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0>, <3,3,0> }", "types 0 and 1 (the same surface), u_steps, v_steps (at most 9) and flatness as POV-Ray subdivides (flatness measured where the patch is placed), its triangles with the patch's blended normals, uv_vectors; `accuracy` is read and unused, as in POV-Ray; clipped_by clips (POV-Ray 3.7 ignores it on patches)"),
    ("object", "sphere_sweep", Supported, "sphere_sweep { linear_spline 2, 0, 1, x, 1 }", "linear_spline, cubic_spline (Catmull-Rom) and b_spline, tolerance; POV-Ray's candidate hits (end spheres, closing discs, the envelope's degree-2 or -10 polynomial, solved by Sturm sequences and a grid of sign changes), kept where the inside changes; inside is inside some sphere of the family (POV-Ray's test misses points within every sphere of a short, thick segment)"),
    ("pattern", "checker, hexagon, brick", Supported, "sphere { 0, 1 pigment { checker } }", ""),
    ("pattern", "gradient, marble, wood, agate, granite", Supported, "sphere { 0, 1 pigment { agate } }", ""),
    ("pattern", "bozo, spotted, bumps, dents, wrinkles, leopard, onion", Supported, "sphere { 0, 1 pigment { leopard } }", ""),
    ("pattern", "radial, spherical, cylindrical, planar, boxed", Supported, "sphere { 0, 1 pigment { radial } }", ""),
    ("pattern", "ripples, waves, spiral1, spiral2", Supported, "sphere { 0, 1 pigment { spiral1 3 } }", ""),
    ("pattern", "image_map", Supported, "sphere { 0, 1 pigment { image_map { png \"missing.png\" } } }", "PNG, JPEG, GIF, TGA, BMP, PPM/PGM, HDR, EXR; `transmit INDEX, AMOUNT` for PNG palettes; not iff, tiff, sys or function images, nor `filter INDEX`"),
    ("pattern", "crackle (form, metric, offset, solid)", Supported, "sphere { 0, 1 pigment { crackle form <1, 0, 0> metric 1 } }", "POV-Ray's cell points and order; not 3.8's `repeat`"),
    ("pattern", "cells", Supported, "sphere { 0, 1 pigment { cells } }", "POV-Ray's value per cell"),
    ("pattern", "facets (coords, size, metric), in normals", Supported, "sphere { 0, 1 normal { facets coords 0.5 size 0.2 } }", "POV-Ray 3.7's nearest random cell point within a knight's move, by direction or (coords) by position with the noise gradient across the normal; every metric as POV-Ray computes it (1 without absolute values)"),
    ("pattern", "quilted (control0, control1), as pigment and normal", Supported, "sphere { 0, 1 normal { quilted 0.5 control0 0.2 control1 0.8 } }", "POV-Ray's cubic of the distance from each cell's centre"),
    ("pattern", "tiling", Supported, "sphere { 0, 1 pigment { tiling 25 } }", "all 27 of POV-Ray 3.7's tilings, Penrose's three included, folded as POV-Ray folds them; in pigments, normals, textures, functions and densities"),
    ("pattern", "pavement", Missing, "sphere { 0, 1 pigment { pavement } }", "read and checked (sides, tiles, pattern) as POV-Ray checks them; evaluates to 0"),
    ("pattern", "mandel, julia, magnet (exponent, interior, exterior)", Supported, "sphere { 0, 1 pigment { mandel 10 exponent 3 interior 1, 1 } }", "POV-Ray 3.7's iterations for exponents 2 to 33, both magnet formulas of both kinds, every interior and exterior type, `mandel`'s default colour map; in pigments, normals, textures, functions and densities"),
    ("pattern", "slope (VECTOR, or { [point_at] VECTOR [, LO, HI] [altitude VECTOR [, LO, HI]] }), aoi", Supported, "sphere { 0, 1 pigment { slope { y, 0, 1 altitude y } } }", "from the hit's normal before `normal { }`, turned to face the ray, as POV-Ray 3.7 takes it; in pigments, normals and patterned textures; 0 in media densities; refused in pattern functions, as POV-Ray refuses them"),
    ("pattern", "density_file df3 (interpolate 0, 1, 2)", Supported, "sphere { 0, 1 pigment { density_file df3 \"missing.df3\" } }", "8-, 16- and 32-bit files"),
    ("pattern", "function", Supported, "sphere { 0, 1 pigment { function { abs(x) } } }", "in pigments and normals; values above 1 wrap as in POV-Ray"),
    ("pattern", "warp (turbulence, repeat, black_hole, cylindrical, spherical, toroidal, planar, cubic)", Supported, "sphere { 0, 1 pigment { checker warp { repeat x offset y flip x } scale 0.5 warp { black_hole 0, 1 } } }", "in pigments, normals and media densities, in POV-Ray's order among the transforms; black holes' repeat cells and random centres as POV-Ray computes them"),
    ("pattern", "average", Supported, "sphere { 0, 1 pigment { average pigment_map { [1 rgb 1] [2 checker] } } }", "weights optional where POV-Ray allows; of pigments, of normals (`normal { average normal_map { ... } }`) and of textures"),
    ("pattern", "pigment_pattern", Supported, "sphere { 0, 1 pigment { pigment_pattern { checker rgb 1 rgb 0 } color_map { [0 rgb <1, 0, 0>] [1 rgb 1] } } }", "the pigment's grey (0.297, 0.589, 0.114); in pigments and normals"),
    ("pattern", "object", Supported, "sphere { 0, 1 pigment { object { box { 0, 1 } rgb 1, rgb 0 } } }", "any object, CSG included, with its transforms; colours, pigments, (in a texture) textures or (in a normal) normals as its two entries"),
    ("pattern", "image_pattern (use_color, use_alpha)", Supported, "sphere { 0, 1 pigment { image_pattern { png \"missing.png\" } } }", "the image's grey (or its alpha; its red where it has none) as the value, read as data (no gamma unless given), as POV-Ray 3.7; map_type, interpolate, once; in pigments, normals and textures; a palette index is never read, as in POV-Ray 3.7, which marks every image pattern as using its colours"),
    ("texture", "patterned textures: texture_map, checker/hexagon/brick of textures, tiles, average, layered textures", Supported, "sphere { 0, 1 texture { checker texture { pigment { rgb 1 } } texture { pigment { rgb 0 } finish { phong 1 } } } }", "the classic method shades each blended texture in full and weighs them as POV-Ray does; the physical methods and shadows through a patterned texture use the texture with the largest share at the point"),
    ("texture", "uv_mapping (in pigments, normals and textures, and on objects before their texture)", Supported, "sphere { 0, 1 texture { uv_mapping pigment { checker scale <0.125, 0.25, 1> } } }", "POV-Ray's uv coordinates: spheres, boxes (the six faces as a cube cross), tori, lathes, sors, ovus, bicubic patches, meshes by their uv_vectors (<0,0> without); other shapes the world point's x and y, as POV-Ray; transforms outside the uv-mapped block do not reach it, as in POV-Ray's renders"),
    ("texture", "material_map", Supported, "sphere { 0, 1 texture { material_map { png \"missing.png\" texture { pigment { rgb 1 } } } } }", "each pixel's palette index picks the texture (PNG and GIF palettes; other images by their red × 255, as POV-Ray), wrapping round past the last; map_type, once and interpolate as image_map"),
    ("texture", "textures by an image (texture { image_map })", Partial, "sphere { 0, 1 texture { image_map { png \"missing.png\" } } }", "the first texture stands for all, with a warning"),
    ("normal", "bumps, dents, wrinkles and any value pattern", Supported, "sphere { 0, 1 normal { bumps 0.5 } }", ""),
    ("normal", "normal_map, checker/hexagon/brick/object of normals, average of normals, slope_map, bump_size, accuracy, declared normals", Supported, "sphere { 0, 1 normal { bozo normal_map { [0.3 bumps 0.5 scale 0.2] [0.7 gradient x slope_map { [0 <0, 1>] [1 <1, 0>] }] } } }", "as POV-Ray 3.7's Perturb_Normal: entries (nested maps and declared normals too) perturb at the map pattern's point and are blended by its value, `average` weighs all its entries, a slope_map's heights and slopes give the slope pattern's height (a Hermite cubic between entries); a normal block is read into the normal the texture has (an object's: its top layer's), and new normals start from the `#default` one"),
    ("normal", "bump_map (bump_size, use_color, use_index)", Supported, "sphere { 0, 1 normal { bump_map { png \"missing.png\" } } }", "POV-Ray 3.7's normal of the triangle of heights at the pixel and at its two neighbours on the next row; heights by the grey, or by the palette index with use_index (PNG and GIF palettes); read as data, without gamma unless given; map_type, interpolate, once"),
    ("finish", "ambient, diffuse, brilliance, phong, specular, roughness, metallic, reflection, conserve_energy, emission", Supported, "sphere { 0, 1 finish { phong 0.5 reflection { 0.2 metallic } } }", ""),
    ("interior", "ior, fade_distance, fade_power, caustics (faked)", Supported, "sphere { 0, 1 pigment { rgbf 1 } interior { ior 1.5 fade_distance 1 fade_power 2 caustics 1 } }", ""),
    ("interior", "media (absorption, emission, scattering types 1-5 with eccentricity and extinction, density with patterns and density_map, several media and densities, method 1-3, intervals, samples, aa_level, aa_threshold, jitter) in hollow objects and the atmosphere; light media_interaction, media_attenuation", Supported, "sphere { 0, 1 hollow pigment { rgbt 1 } interior { media { absorption 1 } } }", "POV-Ray's lit intervals per light (a spotlight's falloff cone), method 3's adaptive midpoints weighted as POV-Ray 3.7 does (3.8's exact form for `#version 3.8` scenes); methods 1 and 2 take extra samples by variance (`samples min, max`, `confidence`, `variance`); media photons (`photons { media }`) as POV-Ray leaves and gathers them. `--method path` and `--method photon` render media too"),
    ("camera", "perspective, orthographic", Supported, "camera { orthographic location -5*z look_at 0 }", "focal blur and motion blur too"),
    ("camera", "fisheye, ultra_wide_angle, omnimax, panoramic, cylinder 1-4, spherical", Supported, "camera { fisheye location -5*z look_at 0 }", "POV-Ray 3.7's ray formulas and default angles; the pixels a fisheye or omnimax casts no ray through are black (in the classic method)"),
    ("camera", "mesh_camera", Supported, "camera { mesh_camera { 1 0 mesh { triangle { 0, x, y } } } location -5*z }", "distribution types 0 to 3, smooth, max_distance, several meshes and rays per pixel, each ray placed as POV-Ray 3.7 places it (its rows start a pixel late); pixels without a face are black"),
    ("camera", "normal { } (perturbed camera rays)", Supported, "camera { location -5*z look_at 0 normal { bumps 0.3 scale 0.1 } }", "the pattern taken at POV-Ray's film coordinates of each ray"),
    ("light", "point, spotlight, parallel, area_light, shadowless, looks_like, fade", Supported, "light_source { <5, 5, -5> rgb 1 area_light x, y, 3, 3 adaptive 1 jitter }", ""),
    ("light", "projected_through", Supported, "light_source { <5, 5, -5> rgb 1 projected_through { sphere { 0, 1 } } }", "in the classic method (the path tracer and the photons treat the light as a plain one)"),
    ("atmosphere", "background, sky_sphere, fog (fog_type 1)", Supported, "fog { distance 5 color rgb 1 }", "filter and transmit as POV-Ray 3.7 mixes them; no fog for a camera inside a solid that is not hollow"),
    ("atmosphere", "ground fog (fog_type 2: fog_offset, fog_alt, up)", Supported, "fog { fog_type 2 distance 5 fog_alt 0.5 color rgb 1 }", "POV-Ray's 1/(1+y²) density above fog_offset, integrated exactly along the ray"),
    ("atmosphere", "rainbow (angle, width, distance, direction, up, jitter, arc_angle, falloff_angle, colour_map)", Supported, "rainbow { angle 42.5 width 5 distance 1e7 direction <0, 0, 1> colour_map { [0 rgbf <1, 0, 0, 0.8>] [1 rgbf <0, 0, 1, 0.8>] } }", "POV-Ray 3.7's ComputeRainbow over camera, reflected and refracted rays of the classic method; several rainbows averaged; POV-Ray's unconverted default arc of 180"),
    ("atmosphere", "fog turbulence (turbulence, omega, lambda, octaves, turb_depth)", Supported, "fog { distance 5 turbulence 0.5 color rgb 1 }", "POV-Ray's thinning of each span by the noise at its middle"),
    ("global", "number_of_waves", Supported, "global_settings { number_of_waves 3 } sphere { 0, 1 normal { ripples 0.5 } }", "POV-Ray's first N wave sources for the ripples and waves patterns read after it (a warning where some were read before)"),
    ("global", "radiosity (POV-Ray's irradiance cache: pretrace_start/end, count, nearest_count, error_bound, low_error_factor, recursion_limit, minimum/maximum_reuse, gray_threshold, brightness, adc_bailout, always_sample, normal, max_sample)", Supported, "global_settings { radiosity { count 100 } }", "deterministic on any thread count; the cache file by +RFO/+RFI or 3.6's save_file/load_file (names from the scene's folder); object importance is not done; media are not seen by sample rays (POV-Ray's default)"),
    ("global", "photons (POV-Ray's photon map: spacing, count, gather, jitter, autostop, expand_thresholds, radius, max_trace_level, adc_bailout; object target, refraction, reflection, collect, pass_through; light refraction, reflection, area_light)", Supported, "global_settings { photons { count 100 } }\nsphere { 0, 1 pigment { rgbf 1 } interior { ior 1.5 } photons { target refraction on } }\nlight_source { <2, 4, -3> rgb 1 }\nplane { y, -1 }", "POV-Ray's grid of directions at each target, caustic photons only, its gather radius and full shadows of targets; deterministic on any thread count; media photons (`media N`) are not traced yet, with a warning"),
    ("language", "functions: expressions, built-ins, sum and prod, calls, functions.inc's 79 internal functions, function { pattern }, function { pigment } with members, transform and spline functions", Supported, "#declare F = function { sin(x) * y }\n#declare P = function { pigment { rgb <1, 0, 0> } }\n#declare V = F(1, 2, 3) + P(0, 0, 0).red;\nsphere { 0, 1 }", "compiled to one stack machine for the parser and the renderer (calls inlined); internal functions agree with POV-Ray's to the last bit; `?:` accepted as well; `sum(i, from, to, f)` and `prod(...)` loop as POV-Ray compiles them (x, y, z name the parameters even where a loop's variable has their name, as in POV-Ray)"),
    ("language", "#declare, #local, #macro, #if, #while, #for, #switch, #include, #version, arrays, strings, splines, functions", Supported, "#declare A = array[2] { 1, 2 }\n#for (I, 0, 1) #declare B = A[I]; #end\nsphere { 0, B }", ""),
    ("language", "#fopen, #read, #write, #fclose", Supported, "#fopen F \"out.txt\" write\n#write (F, \"x\")\n#fclose F\nsphere { 0, 1 }", "read, write and append; #read takes floats, vectors and strings and closes the file at its end (so `defined(F)` ends a loop); #write writes strings, floats and vectors as POV-Ray's %g does, and uint8 … sint32le binary values; files are read where an #include may be, written only under the scene's folder"),
];

/// The Markdown table (docs/language.md).
pub fn markdown() -> String {
    let mut s = String::from(
        "# POV-Ray 3.7's scene language in luz\n\n\
         What luz renders of POV-Ray's language. *supported*: as POV-Ray renders it. *partial*:\n\
         rendered, with a difference a warning names. *missing*: parsed and skipped with a warning\n\
         (`--strict` refuses such scenes). Made by `luz help language`; a test parses every\n\
         snippet and checks the warnings. The options of POV-Ray's command line and `.ini` files are\n\
         in [povray-options.md](povray-options.md).\n\n\
         | area | feature | luz | note |\n|---|---|---|---|\n",
    );
    for (area, feature, status, _, note) in LANGUAGE {
        let st = match status {
            Supported => "supported",
            Partial => "partial",
            Missing => "missing",
        };
        s.push_str(&format!("| {area} | {feature} | {st} | {note} |\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every row's snippet, parsed as a 3.7 scene: warnings exactly where the table
    /// says luz falls short.
    #[test]
    fn every_language_row_is_what_the_parser_does() {
        // A folder of its own: the #fopen row writes a file beside the scene.
        let dir = std::env::temp_dir().join(format!("luz-language-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        for (area, feature, status, snippet, _) in LANGUAGE {
            let text = format!("#version 3.7;\nglobal_settings {{ assumed_gamma 1 }}\n{snippet}\n");
            let p = luz_pov::parse_str(
                &dir.join("row.pov"),
                text,
                &luz_pov::ParseOptions::default(),
            );
            let warnings: Vec<&str> = p
                .diagnostics
                .iter()
                // What luz lacks; the scene's own faults (a snippet with no object) aside.
                .filter(|d| d.is_missing_feature())
                .map(|d| d.message.as_str())
                .collect();
            let errors: Vec<&str> = p
                .diagnostics
                .iter()
                .filter(|d| d.severity == luz_pov::Severity::Error)
                .map(|d| d.message.as_str())
                .collect();
            // The image_map and density_file rows name files that are not
            // there: an error, as in POV-Ray.
            if feature.starts_with("image_map")
                || feature.starts_with("image_pattern")
                || feature.starts_with("bump_map")
                || feature.starts_with("material_map")
                || feature.starts_with("density_file")
            {
                assert!(
                    errors.iter().any(|e| e.contains("cannot find image file")
                        || e.contains("cannot find density file")),
                    "{errors:?}"
                );
                continue;
            }
            assert!(errors.is_empty(), "{area} {feature}: {errors:?}");
            match status {
                Supported => assert!(warnings.is_empty(), "{area} {feature}: {warnings:?}"),
                Partial | Missing => assert!(!warnings.is_empty(), "{area} {feature}: no warning"),
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// docs/language.md is this table.
    #[test]
    fn the_language_table_is_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/language.md");
        let text = std::fs::read_to_string(&path).expect("docs/language.md");
        assert!(
            text == markdown(),
            "docs/language.md is stale: run `luz help language > docs/language.md`"
        );
    }
}
