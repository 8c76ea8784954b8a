//! Where `#include` looks beyond the scene's folder and `--include-path`: the
//! `Library_Path` entries of an installed POV-Ray's `povray.ini`, then the
//! basic include files bundled with luz (written for luz; the colour values
//! are POV-Ray's, which are facts).

use std::path::PathBuf;

/// The bundled include file `name`, if luz has one.
pub fn bundled(name: &str) -> Option<&'static str> {
    match name {
        "colors.inc" => Some(include_str!("../includes/colors.inc")),
        _ => None,
    }
}

/// `Library_Path` folders from the installed POV-Ray's configuration, if any.
pub fn installed_library_paths() -> Vec<PathBuf> {
    thread_local! {
        static PATHS: Vec<PathBuf> = read_library_paths();
    }
    PATHS.with(|p| p.clone())
}

fn read_library_paths() -> Vec<PathBuf> {
    let mut out = Vec::new();
    let candidates = [
        std::env::var("HOME")
            .map(|h| PathBuf::from(h).join(".povray/3.7/povray.ini"))
            .ok(),
        Some(PathBuf::from("/etc/povray/3.7/povray.ini")),
        Some(PathBuf::from("/usr/local/etc/povray/3.7/povray.ini")),
    ];
    for c in candidates.into_iter().flatten() {
        let Ok(text) = std::fs::read_to_string(&c) else {
            continue;
        };
        for line in text.lines() {
            let line = line.split(';').next().unwrap_or("").trim();
            let Some((k, v)) = line.split_once('=') else {
                continue;
            };
            if k.trim().eq_ignore_ascii_case("library_path") {
                let v = v.trim().trim_matches('"');
                if !v.is_empty() {
                    out.push(PathBuf::from(v));
                }
            }
        }
        if !out.is_empty() {
            break;
        }
    }
    out
}
