//! Helpers: run the binary, find shared files, decide about optional peers.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `luz` binary under test.
pub fn luz() -> Command {
    Command::new(env!("CARGO_BIN_EXE_luz"))
}

/// Run `luz` with arguments; returns the output.
pub fn run(args: &[&str]) -> Output {
    luz().args(args).output().expect("luz runs")
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared` beside the repository.
pub fn shared() -> PathBuf {
    repo().join("../shared")
}

/// A fresh scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// `p` when `present`; otherwise, outside CI, a note that the test is skipped
/// (`what` is missing: install Debian's `package`), and under CI a failure.
fn installed(p: PathBuf, present: bool, what: &str, package: &str) -> Option<PathBuf> {
    if present {
        return Some(p);
    }
    if std::env::var_os("CI").is_some() {
        panic!("{what} are missing: .ci/run must install {package}");
    }
    eprintln!("skipped: {what} are not installed (apt-get install {package})");
    None
}

/// POV-Ray's include files, when installed (Debian `povray-includes`).
/// Outside CI a missing installation skips the test with a note; under CI it fails.
pub fn povray_includes() -> Option<PathBuf> {
    let p = PathBuf::from("/usr/share/povray-3.7/include");
    let present = p.join("colors.inc").is_file();
    installed(p, present, "POV-Ray's include files", "povray-includes")
}

/// POV-Ray's sample scenes, when installed (Debian `povray-examples`); as for
/// the include files, a missing installation skips outside CI and fails under it.
pub fn povray_scenes() -> Option<PathBuf> {
    let p = PathBuf::from("/usr/share/povray-3.7/scenes");
    let present = p.is_dir();
    installed(p, present, "POV-Ray's sample scenes", "povray-examples")
}

/// The `povray` program, when installed (Debian `povray`); as for the include files,
/// a missing one skips the test outside CI and fails it under CI.
pub fn povray_binary() -> Option<PathBuf> {
    for p in ["/usr/bin/povray", "/usr/local/bin/povray"] {
        if Path::new(p).is_file() {
            return Some(PathBuf::from(p));
        }
    }
    if std::env::var_os("CI").is_some() {
        panic!("povray is missing: .ci/run must install it");
    }
    eprintln!("skipped: povray is not installed (apt-get install povray)");
    None
}

/// The shared reference folder, required.
pub fn shared_or_skip() -> Option<PathBuf> {
    let s = shared();
    if s.join("reference").is_dir() {
        return Some(s);
    }
    if std::env::var_os("CI").is_some() {
        panic!("../shared/reference is missing");
    }
    eprintln!("skipped: ../shared is not beside the repository");
    None
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `luz render ARGS --quiet`; panics with its messages on failure.
pub fn render(args: &[&str]) {
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    all.push("--quiet");
    let o = run(&all);
    assert!(o.status.success(), "luz {}: {}", all.join(" "), stderr(&o));
}

/// The EXR image at `path`.
pub fn exr(path: &Path) -> luz_image::Rgb32Image {
    luz_image::read_exr_rgb32(path).expect("an EXR file")
}

/// Mean of each channel over the pixels `x0..x1` × `y0..y1`.
pub fn mean_of(
    img: &luz_image::Rgb32Image,
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
) -> [f64; 3] {
    let mut m = [0.0; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            for (mc, v) in m.iter_mut().zip(img.pixels[y * img.width + x]) {
                *mc += f64::from(v);
            }
        }
    }
    m.map(|v| v / ((x1 - x0) * (y1 - y0)) as f64)
}

/// Mean of each channel over the whole image.
pub fn mean(img: &luz_image::Rgb32Image) -> [f64; 3] {
    mean_of(img, 0, img.width, 0, img.height)
}
