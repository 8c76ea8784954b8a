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
mod includes;
pub mod keywords;
pub mod lexer;
pub mod mesh_files;
mod objects;
mod parser;
mod scene;
pub mod source;
mod textures;
mod value;

pub use function::{Function, Spline};
pub use objects::PovObject;
pub use parser::{ParseError, ParseOptions, Parser};
pub use scene::{CameraBuilder, ParsedScene};
pub use source::{Diagnostic, Severity, SourceMap, Span};
pub use value::{Num, Value};

use std::path::Path;

/// Parse the scene at `path`.
pub fn parse_file(path: &Path, options: &ParseOptions) -> ParsedScene {
    match std::fs::read(path) {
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
                message: format!("cannot read {}: {e}", path.display()),
                span: None,
                chain: Vec::new(),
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
            }],
            sources: SourceMap::default(),
        },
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
    let result = parser.parse_scene();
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
}
