//! The POV-Ray 3.7 scene language front end of luz.
//!
//! A scene file is tokenised ([`lexer`]), then read by the [`Parser`], which
//! carries out directives and macros as it goes (as POV-Ray does) and builds a
//! [`luz_scene::Scene`]. Parsing never panics: [`parse_file`] returns the scene
//! (or none, after an error) and every diagnostic, each located by file, line
//! and column, with the chain of includes and macro calls that led there.
#![deny(missing_docs)]

mod expr;
mod function;
mod images;
mod includes;
mod julia;
pub mod keywords;
pub mod lexer;
pub mod mesh_files;
mod objects;
mod parser;
mod scene;
pub mod source;
mod text;
mod textures;
mod value;

pub use function::{Function, Spline};
pub use includes::installed_library_paths;
pub use objects::PovObject;
pub use parser::{Animation, Declared, ParseError, ParseOptions, Parser};
pub use scene::{CameraBuilder, ParsedScene};
pub use source::{Diagnostic, Severity, SourceMap, Span};
pub use value::{Num, Value};

use std::path::Path;

/// Read `path` whole, unless it (times `factor`, for what is made of it) would
/// pass the memory budget.
pub(crate) fn read_within_budget(path: &Path, factor: usize) -> Result<Vec<u8>, String> {
    let len = std::fs::metadata(path).map_or(0, |m| m.len());
    let need = (len as usize).saturating_mul(factor);
    if len > u64::from(u32::MAX) || luz_scene::budget::would_exceed(need) {
        return Err(luz_scene::budget::refusal(
            &format!(
                "{} ({})",
                path.display(),
                luz_scene::budget::describe(len as usize)
            ),
            need,
        ));
    }
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Parse the scene at `path`.
pub fn parse_file(path: &Path, options: &ParseOptions) -> ParsedScene {
    match read_within_budget(path, 12) {
        Ok(bytes) => parse_str(
            path,
            String::from_utf8(bytes)
                .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()),
            options,
        ),
        Err(e) => ParsedScene {
            scene: None,
            diagnostics: vec![Diagnostic {
                severity: Severity::Error,
                message: e,
                span: None,
                chain: Vec::new(),
                about_scene: false,
            }],
            sources: SourceMap::default(),
        },
    }
}

/// Parse scene text as if it were the file `path`.
pub fn parse_str(path: &Path, text: String, options: &ParseOptions) -> ParsedScene {
    // The parser recurses on nested blocks and expressions (to a bounded depth): give it
    // a thread with a large stack so that the bound, not the stack, is what stops it.
    let (path2, options2) = (path.to_path_buf(), options.clone());
    let spawned = std::thread::Builder::new()
        .name("luz-parse".into())
        .stack_size(256 << 20)
        .spawn(move || parse_on_this_thread(&path2, text, &options2));
    match spawned.map(|h| h.join()) {
        Ok(Ok(parsed)) => parsed,
        _ => ParsedScene {
            scene: None,
            diagnostics: vec![Diagnostic {
                severity: Severity::Error,
                message: "internal error in the parser (please report this scene)".into(),
                span: None,
                chain: Vec::new(),
                about_scene: false,
            }],
            sources: SourceMap::default(),
        },
    }
}

/// A failed parse of a file that is not POV-Ray text (an OBJ file read for a quick
/// look): the error at 1-based `line` of `text`, the caret under the first
/// back-quoted word of `message` found on that line, else under the whole line.
pub fn error_in_text(path: &Path, text: String, line: usize, message: String) -> ParsedScene {
    let mut start = 0usize;
    for (i, l) in text.split('\n').enumerate() {
        if i + 1 == line {
            break;
        }
        start += l.len() + 1;
    }
    let start = start.min(text.len());
    let line_text = text[start..].split('\n').next().unwrap_or("");
    let word = message.split('`').nth(1).filter(|w| !w.is_empty());
    let (from, len) = match word.and_then(|w| line_text.find(w).map(|i| (i, w.len()))) {
        Some(x) => x,
        None => {
            let trimmed = line_text.trim_start();
            (
                line_text.len() - trimmed.len(),
                trimmed.trim_end().len().max(1),
            )
        }
    };
    let mut sources = SourceMap::default();
    let file = sources.add(path.to_path_buf(), text.clone());
    let span = Span {
        file,
        start: (start + from).min(text.len()) as u32,
        end: (start + from + len).min(text.len()) as u32,
    };
    ParsedScene {
        scene: None,
        diagnostics: vec![Diagnostic {
            severity: Severity::Error,
            message,
            span: Some(span),
            chain: Vec::new(),
            about_scene: false,
        }],
        sources,
    }
}

fn parse_on_this_thread(path: &Path, text: String, options: &ParseOptions) -> ParsedScene {
    let mut parser = match Parser::new(path, text.clone(), options.clone()) {
        Ok(p) => p,
        Err(e) => {
            let mut sources = SourceMap::default();
            sources.add(path.to_path_buf(), text);
            return ParsedScene {
                scene: None,
                diagnostics: vec![*e.0],
                sources,
            };
        }
    };
    // A panic (a bug in luz) still reports where the parse was.
    let result =
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parser.parse_scene())) {
            Ok(r) => r,
            Err(_) => Err(parser.error_at(
                parser.last_span,
                "internal error in the parser while reading here (please report this scene)",
            )),
        };
    let (sources, mut diagnostics) = parser.finish();
    let scene = match result {
        Ok(s) => Some(s),
        Err(e) => {
            diagnostics.push(*e.0);
            None
        }
    };
    ParsedScene {
        scene,
        diagnostics,
        sources,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh_of(text: &str) -> luz_scene::MeshData {
        let p = parse_str(
            Path::new("t.pov"),
            text.to_string(),
            &ParseOptions::default(),
        );
        assert!(
            !p.has_error(),
            "{:?}",
            p.diagnostics
                .iter()
                .map(|d| d.message.clone())
                .collect::<Vec<_>>()
        );
        let scene = p.scene.unwrap();
        match &scene.objects[0].shape {
            luz_scene::Shape::Mesh(m) => (**m).clone(),
            other => panic!("not a mesh: {other:?}"),
        }
    }

    fn scene_of(text: &str) -> luz_scene::Scene {
        let p = parse_str(
            Path::new("t.pov"),
            text.to_string(),
            &ParseOptions::default(),
        );
        let msgs: Vec<String> = p.diagnostics.iter().map(|d| d.message.clone()).collect();
        assert!(!p.has_error(), "{msgs:?}");
        p.scene.unwrap()
    }

    /// Counts how often the parser asks for an object to be made ready.
    #[derive(Default)]
    struct CountingGeometry(std::sync::atomic::AtomicUsize);

    struct Floor;

    impl luz_scene::PreparedGeometry for Floor {
        fn trace(
            &self,
            origin: luz_math::Vec3,
            direction: luz_math::Vec3,
        ) -> Option<(luz_math::Vec3, luz_math::Vec3)> {
            // The plane z = 0, hit from above.
            (origin.z > 0.0 && direction.z < 0.0).then(|| {
                let t = -origin.z / direction.z;
                (origin + direction * t, luz_math::Vec3::new(0.0, 0.0, 1.0))
            })
        }
        fn inside(&self, point: luz_math::Vec3) -> bool {
            point.z < 0.0
        }
    }

    impl luz_scene::GeometryQueries for CountingGeometry {
        fn prepare(&self, _: &luz_scene::Object) -> Box<dyn luz_scene::PreparedGeometry> {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Box::new(Floor)
        }
    }

    #[test]
    fn trace_and_inside_prepare_each_object_once() {
        // landscape.pov traces one height field 625 times: building it for
        // every call took 130 s of parsing.
        let counter = std::sync::Arc::new(CountingGeometry::default());
        let options = ParseOptions {
            geometry: Some(counter.clone()),
            ..ParseOptions::default()
        };
        let text = "#declare A = plane { z, 0 }\n#declare B = sphere { 0, 1 }\n\
                    #declare S = 0;\n#for (I, 1, 100)\n\
                    #declare P = trace(A, <I, 0, 2>, -z);\n#declare S = S + P.x + inside(B, -z);\n\
                    #end\n#declare Q = trace(object { A }, <0, 0, 1>, -z);\n\
                    #if (S != 5150) #error \"wrong answers\" #end\n";
        let p = parse_str(Path::new("t.pov"), text.to_string(), &options);
        let msgs: Vec<String> = p.diagnostics.iter().map(|d| d.message.clone()).collect();
        assert!(!p.has_error(), "{msgs:?}");
        // A, B, and the new object made by `object { A }`.
        assert_eq!(counter.0.load(std::sync::atomic::Ordering::Relaxed), 3);
    }

    #[test]
    fn uv_mapping_keeps_the_transforms_of_its_block_only() {
        let pattern = |o: &luz_scene::Object| match &o.texture.as_ref().unwrap().pigment {
            luz_scene::Pigment::Pattern(pp) => (**pp).clone(),
            other => panic!("not a pattern: {other:?}"),
        };
        let s = scene_of(
            "sphere { 0, 1 pigment { uv_mapping checker rgb 1 rgb 0 scale 0.5 } scale 3 }\n\
             sphere { 0, 1 pigment { checker rgb 1 rgb 0 scale 0.5 } scale 3 }\n\
             sphere { 0, 1 uv_mapping translate x texture { pigment { checker scale 2 } } rotate 9*y }\n\
             sphere { 0, 1 texture { uv_mapping pigment { checker } normal { bumps 0.5 } scale 2 } }\n",
        );
        let (a, b) = (pattern(&s.objects[0]), pattern(&s.objects[1]));
        let p = luz_math::Vec3::new(1.0, 1.0, 1.0);
        assert!(a.uv_mapping && !b.uv_mapping);
        // Only the scale inside the pigment reaches the uv-mapped one (the
        // object's placement reaches neither: the other moves with the object).
        assert!((a.transform.inverse_point(p) - p * 2.0).length() < 1e-12);
        assert!((b.transform.inverse_point(p) - p * 2.0).length() < 1e-12);
        let c = pattern(&s.objects[2]);
        assert!(c.uv_mapping && (c.transform.inverse_point(p) - p * 0.5).length() < 1e-12);
        let d = s.objects[3].texture.as_ref().unwrap();
        assert!(pattern(&s.objects[3]).uv_mapping);
        assert!(d.normal.as_ref().unwrap().pattern.uv_mapping);
        assert!((pattern(&s.objects[3]).transform.inverse_point(p) - p * 0.5).length() < 1e-12);
    }

    #[test]
    fn a_local_given_by_a_macro_lives_where_it_is_written() {
        // The macro's value ends before its `#end` is read (transforms.inc's
        // `#local Matrix = Matrix_Trans(...)`).
        let s = scene_of(
            "#macro MT(A) transform { translate A } #end\n\
             #macro Place(P) #local M = MT(P) sphere { 0, 1 transform { M } } #end\n\
             Place(<1, 2, 3>)\n",
        );
        let o = origin_at(&s.objects[0], 0.0);
        assert!(
            (o - luz_math::Vec3::new(1.0, 2.0, 3.0)).length() < 1e-12,
            "{o:?}"
        );
    }

    #[test]
    fn a_declared_texture_is_bound_before_a_macro_after_it_runs() {
        // incdemo/screen.pov: `#declare T = texture { }` then `Use(T)`; looking
        // for a second layer must not call the macro first.
        let s = scene_of(
            "#macro Use(T) sphere { 0, 1 texture { T } } #end\n\
             #declare T = texture { pigment { rgb <1, 0, 0> } }\nUse(T)\n\
             #declare L = texture { pigment { rgb 1 } } texture { pigment { rgbt <0, 1, 0, 0.5> } }\n\
             Use(L)\n",
        );
        assert_eq!(s.objects.len(), 2);
        assert_eq!(s.objects[1].texture.as_ref().unwrap().layers.len(), 1);
    }

    #[test]
    fn macro_arguments_may_leave_out_their_commas() {
        // POV-Ray's Parse_Comma (incdemo/shapes.pov passes an object, then `-y`).
        let s = scene_of(
            "#macro At(O, V) object { O translate V } #end\n\
             At(sphere { 0, 1 } -y)\nAt(sphere { 0, 1 }, 2*x)\n",
        );
        assert!((origin_at(&s.objects[0], 0.0) + luz_math::Vec3::Y).length() < 1e-12);
        assert!((origin_at(&s.objects[1], 0.0) - luz_math::Vec3::X * 2.0).length() < 1e-12);
    }

    #[test]
    fn uv_mapping_after_a_texture_is_a_located_error() {
        let p = parse_str(
            Path::new("t.pov"),
            "sphere { 0, 1 pigment { rgb 1 } uv_mapping }\n".to_string(),
            &ParseOptions::default(),
        );
        assert!(p.has_error());
        let e = p
            .diagnostics
            .iter()
            .find(|d| d.message.contains("uv_mapping"))
            .unwrap();
        assert_eq!(e.span.map(|s| s.start), Some(32));
    }

    /// Where the object's origin is at `time`.
    fn origin_at(o: &luz_scene::Object, time: f64) -> luz_math::Vec3 {
        o.timed_transform().at(time).point(luz_math::Vec3::ZERO)
    }

    #[test]
    fn str_with_huge_widths_and_precisions_gives_what_povray_gives() {
        // POV-Ray 3.7's answers, measured: a 256-byte buffer.
        let s = scene_of(
            "#declare A = str(1, 0, 70000);\n#declare B = str(1, 70000, 0);\n\
             #declare C = str(1, -70000, 2);\n#declare D = vstr(3, <1, 2, 3>, \", \", 0, 100000);\n\
             #declare E = str(1, 0, 252);\n#declare F = str(1, 254, 0);\n#declare G = str(-2.5, -8, 1);\n\
             #if (strcmp(A, \"1\") != 0 | strcmp(B, \"<invalid>\") != 0 | strcmp(C, \"<invalid>\") != 0) #error \"abc\" #end\n\
             #if (strcmp(D, \"1, 2, 3\") != 0 | strlen(E) != 254 | strlen(F) != 254) #error \"def\" #end\n\
             #if (strcmp(G, \"-00002.5\") != 0) #error G #end\n\
             sphere { 0, 1 }\n",
        );
        assert_eq!(s.objects.len(), 1);
    }

    #[test]
    fn array_elements_are_set_in_place_and_shared_arrays_copied_on_write() {
        // Elements assigned in a loop; a copy shares nothing with the original once
        // written; an index out of range is an error that leaves the array bound.
        let s = scene_of(
            "#declare A = array[5];\n\
             #for (I, 0, 4) #declare A[I] = I * 10; #end\n\
             #declare B = A;\n\
             #declare B[1] = -1;\n\
             #local C = A;\n\
             #local C[2] = -2;\n\
             sphere { <A[1], A[2], B[1]>, C[2] + 3 }\n",
        );
        match &s.objects[0].shape {
            luz_scene::Shape::Sphere { center, radius } => {
                assert_eq!((center.x, center.y, center.z), (10.0, 20.0, -1.0));
                assert_eq!(*radius, 1.0);
            }
            other => panic!("not a sphere: {other:?}"),
        }
        let p = parse_str(
            Path::new("t.pov"),
            "#declare A = array[2];\n#declare A[2] = 1;\n".to_string(),
            &ParseOptions::default(),
        );
        assert!(p.has_error());
        assert!(p
            .diagnostics
            .iter()
            .any(|d| d.message.contains("out of range")));
    }

    #[test]
    fn the_scene_noise_generator_reaches_earlier_patterns() {
        let gen = |text: &str| {
            let s = scene_of(text);
            match &s.objects[0].texture.as_ref().unwrap().pigment {
                luz_scene::Pigment::Pattern(pp) => pp.noise_generator,
                _ => panic!("no pattern"),
            }
        };
        assert_eq!(
            gen("sphere { 0, 1 pigment { bozo } }\nglobal_settings { noise_generator 1 }\n"),
            1
        );
        assert_eq!(gen("sphere { 0, 1 pigment { bozo noise_generator 3 } }\nglobal_settings { noise_generator 1 }\n"), 3);
        assert_eq!(gen("#version 3.1;\nsphere { 0, 1 pigment { bozo } }\n"), 1);
        // 3.7's default stays 0 ("the scene's"), which evaluation reads as 2.
        assert_eq!(gen("sphere { 0, 1 pigment { bozo } }\n"), 0);
        // Patterns inside functions take the generator given before them
        // (incdemo/func_gradient.pov's agate).
        let s = scene_of("global_settings { noise_generator 1 }\n#declare F = function { pattern { agate } }\nsphere { 0, 1 pigment { function { F(x, y, z) } } }\n");
        let luz_scene::Pigment::Pattern(pp) = &s.objects[0].texture.as_ref().unwrap().pigment
        else {
            panic!("no pattern");
        };
        let luz_scene::Pattern::Function(f) = &pp.pattern else {
            panic!("not a function pattern: {:?}", pp.pattern);
        };
        let inner: Vec<u8> = f.patterns.iter().map(|p| p.noise_generator).collect();
        assert_eq!(inner, vec![1]);
    }

    #[test]
    fn normals_parse_into_perturbations_or_are_left_out() {
        let s = scene_of(
            "sphere { 0, 1 normal { bumps 0.4 scale 0.2 turbulence 0.3 octaves 3 } }\n\
             sphere { 0, 1 texture { pigment { rgb 1 } normal { gradient x, 5.6 scale 0.24 } } }\n\
             sphere { 0, 1 normal { granite } }\n\
             sphere { 0, 1 normal { facets 0.5 } }\n\
             sphere { 0, 1 normal { bumps 0.3 slope_map { [0 <0, 1>] [1 <1, 0>] } } }\n",
        );
        let normal = |i: usize| s.objects[i].texture.as_ref().and_then(|t| t.normal.clone());
        let a = normal(0).unwrap();
        assert_eq!(a.kind, luz_scene::NormalKind::Bumps);
        assert_eq!((a.amount, a.pattern.octaves), (0.4, 3));
        assert_eq!(a.pattern.turbulence, luz_math::Vec3::splat(0.3));
        let b = normal(1).unwrap();
        assert_eq!((b.kind, b.amount), (luz_scene::NormalKind::Slope, 5.6));
        let c = normal(2).unwrap();
        assert_eq!((c.amount, c.accuracy), (0.5, 0.02));
        // facets with its amount (which POV-Ray reads and facets ignores).
        let d = normal(3).unwrap();
        assert_eq!((d.kind, d.amount), (luz_scene::NormalKind::Facets, 0.5));
        // POV-Ray keeps a slope_map of a normal-only pattern and ignores it.
        let e = normal(4).unwrap();
        assert_eq!((e.kind, e.amount), (luz_scene::NormalKind::Bumps, 0.3));
        assert!(matches!(&e.map, luz_scene::NormalMap::Slope(m) if m.len() == 2));
    }

    #[test]
    fn normal_maps_slope_maps_average_and_declared_normals() {
        use luz_scene::{NormalKind as K, NormalMap as M};
        let s = scene_of(
            "#default { normal { bump_size 1.5 } }\n\
             #declare N = normal { bozo normal_map { [0.3 waves] [0.7 bumps 0.2 scale 2] } }\n\
             sphere { 0, 1 normal { gradient x normal_map { [0.3 marble turbulence 0.5] [0.7 N] } } }\n\
             sphere { 0, 1 normal { N scale 2 bump_size 3 } }\n\
             sphere { 0, 1 normal { average normal_map { [gradient x, 2] [3 gradient y] } } }\n\
             sphere { 0, 1 normal { onion slope_map { [0 <0, 1>] [0.5 <1, 0>] } } }\n\
             sphere { 0, 1 normal { checker normal { bumps } normal { granite 0.4 } } }\n\
             sphere { 0, 1 normal { } }\n",
        );
        let normal = |i: usize| {
            s.objects[i]
                .texture
                .as_ref()
                .and_then(|t| t.normal.clone())
                .unwrap()
        };
        let a = normal(0);
        let M::Normals(m) = &a.map else {
            panic!("no normal_map: {:?}", a.map)
        };
        // Entries start from the #default normal: its bump_size.
        assert_eq!(
            (m[0].0, m[0].1.kind, m[0].1.amount),
            (0.3f32 as f64, K::Slope, 1.5)
        );
        assert_eq!(m[0].1.pattern.turbulence, luz_math::Vec3::splat(0.5));
        // A declared normal as an entry, its own map inside.
        assert!(matches!(&m[1].1.map, M::Normals(n) if n.len() == 2 && n[1].1.amount == 0.2));
        // A declared normal with modifiers: a copy, changed.
        let b = normal(1);
        assert_eq!(b.amount, 3.0);
        assert!(!b.pattern.transform.is_identity());
        assert!(matches!(&b.map, M::Normals(n) if n[0].1.kind == K::Waves));
        // average: a weight left out is 1.
        let c = normal(2);
        assert_eq!(c.kind, K::Average);
        assert!(
            matches!(&c.map, M::Normals(n) if n[0].0 == 1.0 && n[1].0 == 3.0 && n[0].1.amount == 2.0)
        );
        let d = normal(3);
        assert!(matches!(&d.map, M::Slope(m) if m[1] == (0.5, [1.0, 0.0])));
        let e = normal(4);
        assert!(matches!(&e.map, M::Normals(n) if n.len() == 2 && n[1].1.amount == 0.4));
        // `normal { }` keeps the default normal (here without a pattern).
        assert_eq!((normal(5).kind, normal(5).amount), (K::None, 1.5));
    }

    #[test]
    fn number_of_waves_reaches_the_ripples_and_waves_read_after_it() {
        let s = scene_of(
            "sphere { 0, 1 normal { ripples } }\n\
             global_settings { number_of_waves 3 }\n\
             sphere { 0, 1 normal { waves } }\n\
             sphere { 0, 1 pigment { ripples } }\n",
        );
        let normal = |i: usize| {
            s.objects[i]
                .texture
                .as_ref()
                .unwrap()
                .normal
                .clone()
                .unwrap()
        };
        assert_eq!(normal(0).pattern.number_of_waves, 10);
        assert_eq!(normal(1).pattern.number_of_waves, 3);
        let luz_scene::Pigment::Pattern(pp) = &s.objects[2].texture.as_ref().unwrap().pigment
        else {
            panic!("no pattern")
        };
        assert_eq!(pp.number_of_waves, 3);
    }

    #[test]
    fn bad_normal_maps_are_errors_with_their_place() {
        for (src, what) in [
            (
                "sphere { 0, 1 normal { bozo normal_map { } } }",
                "at least one entry",
            ),
            (
                "sphere { 0, 1 normal { bozo normal_map { [0.5 bumps } } }",
                "normal",
            ),
            (
                "sphere { 0, 1 normal { bozo slope_map { [0.5 <1>] } } }",
                "",
            ),
            (
                "sphere { 0, 1 normal { bozo slope_map { [0.5 <1, 2> } } }",
                "slope_map",
            ),
            (
                "sphere { 0, 1 normal { checker normal_map { [0 bumps] } } }",
                "normal_map",
            ),
            (
                "sphere { 0, 1 normal { average slope_map { [0 <0, 1>] } } }",
                "slope_map",
            ),
            (
                "#declare M = 3; sphere { 0, 1 normal { bozo normal_map { M } } }",
                "normal_map",
            ),
            (
                "sphere { 0, 1 normal { bozo normal_map { [0.5 bumps 1 ",
                "end of file",
            ),
        ] {
            let p = parse_str(
                Path::new("t.pov"),
                src.to_string(),
                &ParseOptions::default(),
            );
            assert!(p.has_error(), "{src}: no error");
            let e = p.diagnostics.iter().find(|d| d.severity == Severity::Error);
            let msg = e.unwrap().render(&p.sources);
            assert!(msg.contains(what), "{src}: {msg}");
            assert!(msg.contains("t.pov:1:"), "{src}: no place in {msg}");
        }
    }

    /// The located error message of a scene that must not parse.
    fn error_of(text: &str) -> String {
        let p = parse_str(
            Path::new("t.pov"),
            text.to_string(),
            &ParseOptions::default(),
        );
        let e = p
            .diagnostics
            .iter()
            .find(|d| d.severity == source::Severity::Error)
            .unwrap_or_else(|| panic!("{text}: no error"));
        format!(
            "{}: {}",
            e.span.map(|s| p.sources.location(s)).unwrap_or_default(),
            e.message
        )
    }

    #[test]
    fn mesh_cameras_and_their_errors() {
        use luz_scene::{FaceDistribution, Projection};
        let s = scene_of(
            "#declare M = mesh { triangle { 0, x, y } triangle { 0, 0, x } triangle { x, x+y, y } }\n\
             camera { mesh_camera { 2, 0, 7 mesh { M translate z } mesh { M } } location -0.5*z }\n\
             sphere { 0, 1 }\n",
        );
        let m = s.camera.mesh.as_ref().expect("a mesh camera");
        assert_eq!(s.camera.projection, Projection::Mesh);
        assert_eq!(
            (m.rays_per_pixel, m.distribution),
            (2, FaceDistribution::PerMesh)
        );
        assert_eq!((m.max_distance, m.meshes.len(), m.smooth), (7.0, 2, false));
        // POV-Ray drops the degenerate triangle from the mesh's faces.
        assert_eq!(m.meshes[0].face_count(), 2);
        assert_eq!(
            m.meshes[0].transform.point(luz_math::Vec3::ZERO),
            luz_math::Vec3::Z
        );
        // The mesh is the camera's: not an object of the scene.
        assert_eq!(s.objects.len(), 1);
        let s = scene_of(
            "camera { mesh_camera { 1 3 mesh { triangle { 0, x, y uv_vectors <0,0>, <1,0>, <0,1> } } smooth } }",
        );
        let m = s.camera.mesh.as_ref().unwrap();
        assert_eq!((m.distribution, m.smooth), (FaceDistribution::Uv, true));
        let t = "mesh { triangle { 0, x, y } }";
        for (text, want) in [
            (
                "camera {\n mesh_camera { 1 0 } }".to_string(),
                "t.pov:2:20: mesh_camera: expected a mesh or mesh2",
            ),
            (
                "camera { mesh_camera { 1 4 MESH } }".replace("MESH", t),
                "t.pov:1:26: mesh_camera: the distribution type is 0, 1, 2 or 3, found 4",
            ),
            (
                "camera { mesh_camera { 0 0 MESH } }".replace("MESH", t),
                "t.pov:1:24: mesh_camera: rays per pixel must be at least 1, found 0",
            ),
            (
                "camera { mesh_camera { 2 0 MESH } }".replace("MESH", t),
                "t.pov:1:24: mesh_camera: 2 rays per pixel with distribution type 0 need as many meshes, found 1",
            ),
            (
                "camera { mesh_camera { 2 3 MESH } }".replace("MESH", t),
                "t.pov:1:24: mesh_camera: rays per pixel must be 1 for distribution types 2 and 3",
            ),
            (
                "camera { mesh_camera { 1 1 MESH smooth } }".replace("MESH", t),
                "t.pov:1:58: mesh_camera: smooth can only be used with distribution type 3",
            ),
            (
                "camera { mesh_camera { 1 1 sphere { 0, 1 } } }".replace("MESH", t),
                "t.pov:1:28: expected a mesh, mesh2, smooth or `}` in mesh_camera, found `sphere`",
            ),
            (
                "camera { mesh_camera { 1 1 MESH } fisheye }".replace("MESH", t),
                "t.pov:1:60: a mesh_camera takes no other projection, found `fisheye`",
            ),
        ] {
            assert_eq!(error_of(&text), want, "{text}");
        }
    }

    #[test]
    fn camera_normals_are_kept() {
        let s = scene_of("camera { location -5*z normal { bumps 0.3 scale 2 } }");
        let n = s.camera.normal.as_ref().expect("a camera normal");
        assert_eq!((n.kind, n.amount), (luz_scene::NormalKind::Bumps, 0.3));
        assert!(scene_of("camera { }").camera.normal.is_none());
    }

    #[test]
    fn motion_keys_and_the_transforms_around_them() {
        use luz_math::Vec3;
        let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-12;
        let s = scene_of(
            "camera { shutter 0, 2 shutter_samples 5 }\n\
             sphere { 0, 1 translate y motion { 0 { translate x } 2 { translate 3*x } } }\n\
             sphere { 0, 1 motion { 0 { translate x } 2 { translate 3*x } } rotate y*90 }\n\
             #declare B = sphere { 0, 1 motion { 0 { } 1 { translate z } } }\n\
             object { B translate 5*x }\n",
        );
        assert_eq!(s.camera.shutter, Some((0.0, 2.0)));
        assert_eq!(s.camera.shutter_samples, 5);
        // Before the motion: translate y, then the keys.
        assert!(close(
            origin_at(&s.objects[0], 1.0),
            Vec3::new(2.0, 1.0, 0.0)
        ));
        // After it: the keys, then rotate (+x goes to -z).
        assert!(close(
            origin_at(&s.objects[1], 0.0),
            Vec3::new(0.0, 0.0, -1.0)
        ));
        assert!(close(
            origin_at(&s.objects[1], 2.0),
            Vec3::new(0.0, 0.0, -3.0)
        ));
        // A declared moving object placed by `object`.
        assert!(close(
            origin_at(&s.objects[2], 0.5),
            Vec3::new(5.0, 0.0, 0.5)
        ));
        // Modifiers after a motion and a transform land on the object itself: flags,
        // `inverse`, `open`, a texture that replaces the earlier one; two motions chain.
        let s = scene_of(
            "sphere { 0, 1 pigment { rgb <1, 0, 0> } motion { 0 { } 1 { translate x } } translate y\n\
               no_shadow inverse pigment { rgb <0, 0, 1> } }\n\
             cylinder { 0, y, 1 motion { 0 { } 1 { translate x } } scale 2 open\n\
               motion { 0 { } 1 { translate z } } translate y }\n",
        );
        let (a, b) = (&s.objects[0], &s.objects[1]);
        assert!(matches!(a.shape, luz_scene::Shape::Sphere { .. }) && a.no_shadow && a.inverse);
        let blue = match &a.texture.as_ref().unwrap().pigment {
            luz_scene::Pigment::Solid(c) => c.rgb == Vec3::new(0.0, 0.0, 1.0),
            _ => false,
        };
        assert!(blue, "{:?}", a.texture);
        assert!(matches!(b.shape, luz_scene::Shape::Cone { open: true, .. }));
        assert_eq!(b.motions.len(), 2);
        // (0,0,0) -> +x*t -> scale 2 -> +z*t -> +y
        assert!(close(origin_at(b, 0.5), Vec3::new(1.0, 1.0, 0.5)));
        assert!(close(
            b.rest_transform().point(Vec3::ZERO),
            Vec3::new(0.0, 1.0, 0.0)
        ));
        // The keys between stops of a #for loop keyed by a computed clock.
        let s = scene_of(
            "sphere { 0, 1 motion {\n\
               #for (i, 0, 4) #local c = i / 4; c { translate <c, sin(c * pi), 0> } #end\n\
             } }\n",
        );
        let m = &s.objects[0].motions[0].0;
        assert_eq!(m.key_count(), 5);
        assert!(close(
            origin_at(&s.objects[0], 0.5),
            Vec3::new(0.5, 1.0, 0.0)
        ));
    }

    #[test]
    fn mesh2_literal_fast_path_agrees_with_expressions() {
        let literal = mesh_of("mesh2 { vertex_vectors { 4, <0,0,0>, <1,-2.5,0>, <0,1,+3>, <1e-3,1,1> } texture_list { 1, texture { pigment { rgb 1 } } } face_indices { 2, <0,1,2>, <1,2,3>, 0 } }");
        let general = mesh_of("#declare A = 0;\nmesh2 { vertex_vectors { 4, <A,0,0>, <1,-2.5,0>*1, <0,1,3>, <0.001,1,1> } texture_list { 1, texture { pigment { rgb 1 } } } face_indices { 2, <0,1,2>, <1,2,3>, 0 } }");
        assert_eq!(literal.vertices, general.vertices);
        assert_eq!(literal.triangles, general.triangles);
        assert_eq!(literal.triangle_textures, vec![None, Some(0)]);
        assert_eq!(literal.triangle_textures, general.triangle_textures);
        // `<1,2,3>*2` is an expression, not a literal.
        let scaled = mesh_of("mesh2 { vertex_vectors { 3, <1,0,0>*2, <0,1,0>, <0,0,1> } face_indices { 1, <0,1,2> } }");
        assert_eq!(scaled.vertices[0].x, 2.0);
    }

    #[test]
    fn mesh2_and_mesh_keep_uvs() {
        let verts = "vertex_vectors { 3, <0,0,0>, <1,0,0>, <0,1,0> }";
        let m = mesh_of(&format!("mesh2 {{ {verts} uv_vectors {{ 2, <0,0>, <1,0.5> }} face_indices {{ 2, <0,1,2>, <2,1,0> }} uv_indices {{ 1, <1,0,1> }} }}"));
        assert_eq!(m.uvs, vec![[0.0, 0.0], [1.0, 0.5]]);
        assert_eq!(m.uv_indices, vec![Some([1, 0, 1]), None]);
        // Without uv_indices the face indices index the uvs too.
        let m = mesh_of(&format!("mesh2 {{ {verts} uv_vectors {{ 3, <0,0>, <1,0>, <0,1> }} face_indices {{ 2, <0,1,2>, <2,1,0> }} }}"));
        assert_eq!(m.uv_indices, vec![Some([0, 1, 2]), Some([2, 1, 0])]);
        let m = mesh_of(&format!(
            "mesh2 {{ {verts} face_indices {{ 1, <0,1,2> }} }}"
        ));
        assert!(m.uvs.is_empty() && m.uv_indices.is_empty());
        let p = parse_str(
            Path::new("t.pov"),
            format!("mesh2 {{ {verts} uv_vectors {{ 1, <0,0> }} face_indices {{ 1, <0,1,2> }} uv_indices {{ 1, <0,1,0> }} }}"),
            &ParseOptions::default(),
        );
        assert!(p.has_error());
        // mesh: uv_vectors inside triangles.
        let m = mesh_of("mesh { triangle { <0,0,0>, <1,0,0>, <0,1,0> } triangle { <0,0,1>, <1,0,1>, <0,1,1> uv_vectors <0,0>, <1,0>, <0,1> } smooth_triangle { <0,0,2>, y, <1,0,2>, y, <0,1,2>, y } }");
        assert_eq!(m.uvs, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(m.uv_indices, vec![None, Some([0, 1, 2]), None]);
        let m = mesh_of("mesh { triangle { <0,0,0>, <1,0,0>, <0,1,0> } }");
        assert!(m.uv_indices.is_empty());
    }

    #[test]
    fn obj_file_and_ply_file_in_mesh() {
        let dir = std::env::temp_dir().join(format!("luz-pov-mesh-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("tri.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/1/1\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("tri.ply"),
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 5 0 0 -1\n1 0 5 0 0 -1\n0 1 5 0 0 -1\n3 2 1 0\n",
        )
        .unwrap();
        let p = parse_str(
            &dir.join("t.pov"),
            "mesh { triangle { <0,0,9>, <1,0,9>, <0,1,9> uv_vectors <0,0>, <0,0>, <0,0> } obj_file \"tri.obj\" ply_file \"tri.ply\" inside_vector z }".into(),
            &ParseOptions::default(),
        );
        assert!(
            !p.has_error(),
            "{:?}",
            p.diagnostics.iter().map(|d| &d.message).collect::<Vec<_>>()
        );
        let luz_scene::Shape::Mesh(m) = &p.scene.unwrap().objects[0].shape else {
            panic!("not a mesh")
        };
        assert_eq!(m.vertices.len(), 9);
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5], [8, 7, 6]]);
        assert_eq!(m.normals.len(), 4);
        assert_eq!(
            m.normal_indices,
            vec![None, Some([0, 0, 0]), Some([3, 2, 1])]
        );
        assert_eq!(m.uvs.len(), 5);
        assert_eq!(m.uv_indices, vec![Some([0, 1, 2]), Some([3, 4, 3]), None]);
        assert!(m.inside_vector.is_some());
        // Missing and broken files are errors at the file name.
        std::fs::write(
            dir.join("bad.ply"),
            "ply\nformat ascii 1.0\nelement vertex 1\n",
        )
        .unwrap();
        for (text, want) in [
            (
                "mesh { ply_file \"none.ply\" }",
                "cannot find PLY file \"none.ply\"",
            ),
            (
                "mesh { obj_file \"none.obj\" }",
                "cannot find OBJ file \"none.obj\"",
            ),
            ("mesh { ply_file \"bad.ply\" }", "no end_header"),
        ] {
            let p = parse_str(&dir.join("t.pov"), text.into(), &ParseOptions::default());
            assert!(
                p.diagnostics.iter().any(|d| d.message.contains(want)),
                "{text}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
