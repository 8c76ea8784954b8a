//! POV-Ray's message streams written to files (`Debug_File`, `Fatal_File`,
//! `Render_File`, `Statistic_File`, `Warning_File`, `All_File`, and `+GDfile`
//! ...): each message goes to the terminal (unless its console is off) and is
//! appended to its stream's file. The files are emptied when a render starts,
//! unless `Append_File` (`+GP`).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::args::RenderArgs;

/// The streams, in the order of [`RenderArgs::stream_files`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// `#debug` text.
    Debug = 0,
    /// Errors.
    Fatal = 1,
    /// Progress and what was written.
    Render = 2,
    /// Statistics.
    Statistic = 3,
    /// Warnings.
    Warning = 4,
}

/// POV-Ray's default file name of each stream (`Debug_File=true`).
pub const DEFAULT_NAMES: [&str; 5] = [
    "debug.out",
    "fatal.out",
    "render.out",
    "stats.out",
    "warning.out",
];

/// The index of a `*_File` or `*_Console` option's stream (`None` for `All_*`).
pub fn stream_of(ini: &str) -> Option<usize> {
    Some(match ini.split('_').next()? {
        "Debug" => 0,
        "Fatal" => 1,
        "Render" => 2,
        "Statistic" => 3,
        "Warning" => 4,
        _ => return None,
    })
}

/// Refuse a message file outside the folders a render may write to: the
/// scene's, the output image's (the current folder when none is named) and
/// those given with `--allow-write`.
pub fn check_writable(args: &RenderArgs, p: &Path) -> Result<(), String> {
    let folder = |p: &Path| {
        let d = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::canonicalize(d).ok()
    };
    let mut roots: Vec<PathBuf> = Vec::new();
    roots.extend(args.scene.as_deref().and_then(folder));
    roots.extend(folder(args.output.as_deref().unwrap_or(Path::new("x"))));
    roots.extend(
        args.allow_write
            .iter()
            .filter_map(|d| std::fs::canonicalize(d).ok()),
    );
    match folder(p) {
        Some(d) if roots.iter().any(|r| d.starts_with(r)) => Ok(()),
        _ => Err(format!(
            "refusing to write {}: message and cache files go only under the scene's folder, the output's folder and folders given with --allow-write DIR",
            p.display()
        )),
    }
}

/// Empty the stream files for a new render (unless they are appended to),
/// after checking that each may be written.
pub fn start(args: &RenderArgs) -> Result<(), String> {
    for p in args.stream_files.iter().flatten() {
        check_writable(args, p)?;
    }
    if args.append_files {
        return Ok(());
    }
    let mut done: Vec<&PathBuf> = Vec::new();
    for p in args.stream_files.iter().flatten() {
        if done.contains(&p) {
            continue;
        }
        std::fs::File::create(p).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
        done.push(p);
    }
    Ok(())
}

/// Append `text` to the file of stream `s`, if it has one.
pub fn to_file(args: &RenderArgs, s: Stream, text: &str) {
    if let Some(p) = &args.stream_files[s as usize] {
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(p)
        {
            let _ = f.write_all(text.as_bytes());
        }
    }
}
