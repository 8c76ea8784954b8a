//! POV-Ray's message streams written to files (`Debug_File`, `Fatal_File`,
//! `Render_File`, `Statistic_File`, `Warning_File`, `All_File`, and `+GDfile`
//! ...): each message goes to the terminal (unless its console is off) and is
//! appended to its stream's file. The files are emptied when a render starts,
//! unless `Append_File` (`+GP`).

use std::io::Write;
use std::path::PathBuf;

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

/// Empty the stream files for a new render (unless they are appended to).
pub fn start(args: &RenderArgs) -> Result<(), String> {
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
