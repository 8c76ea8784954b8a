//! `luz fuzz --corpus DIR [--count N] [--seed S] [--timeout SECS] [--max-time SECS]
//! [--memory SIZE] [--jobs J] [--keep DIR]`: a mutation harness over a folder of scenes (POV-Ray's
//! sample scenes). Each case takes one scene, changes it a few times (numbers
//! made extreme, bytes and tokens deleted, lines repeated or swapped, keywords
//! and brackets put in), and renders it at 32 × 24 with this same binary in a
//! process of its own, under an address-space limit and a time limit, with
//! `--max-time` as a render service would set it (default 25 s; 0: none).
//!
//! A case passes when the process exits by itself with 0 (an image), 1 (a
//! located error), 2 (bad options) or 124 (stopped at `--max-time`, with a
//! located message) within the time. A panic (exit 101), a
//! signal (abort, segmentation fault, a memory allocation abort) or a run past
//! the time is a failure: the mutated scene is written to `--keep` (default
//! `fuzz-failures`), to become a regression test once fixed. The cases are a
//! pure function of the seed, so a run can be repeated exactly.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// What a `luz fuzz` run is asked to do.
struct FuzzArgs {
    corpus: PathBuf,
    count: usize,
    seed: u64,
    timeout: Duration,
    max_time: u64,
    memory: u64,
    jobs: usize,
    keep: PathBuf,
}

fn parse(args: &[String]) -> Result<FuzzArgs, String> {
    let mut a = FuzzArgs {
        corpus: PathBuf::new(),
        count: 1000,
        seed: 1,
        timeout: Duration::from_secs(30),
        max_time: 25,
        memory: 6 << 30,
        jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
        keep: PathBuf::from("fuzz-failures"),
    };
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        let value = args
            .get(i + 1)
            .cloned()
            .ok_or_else(|| format!("{flag} needs a value"))?;
        let num = |v: &str| {
            v.parse::<u64>()
                .map_err(|_| format!("{flag} {v}: not a number"))
        };
        match flag {
            "--corpus" => a.corpus = PathBuf::from(value),
            "--count" => a.count = num(&value)? as usize,
            "--seed" => a.seed = num(&value)?,
            "--timeout" => a.timeout = Duration::from_secs(num(&value)?),
            "--max-time" => a.max_time = num(&value)?,
            "--memory" => {
                a.memory = luz_scene::budget::parse_size(&value)
                    .ok_or_else(|| format!("--memory {value}: give a size such as 6G"))?
                    as u64
            }
            "--jobs" => a.jobs = num(&value)?.max(1) as usize,
            "--keep" => a.keep = PathBuf::from(value),
            _ => return Err(format!("unknown option {flag}")),
        }
        i += 2;
    }
    if a.corpus.as_os_str().is_empty() {
        return Err("--corpus DIR is needed (e.g. /usr/share/povray-3.7/scenes)".into());
    }
    Ok(a)
}

/// SplitMix64: the cases' random numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers a mutation puts in place of a number of the scene.
const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "1e400",
    "-1e400",
    "1e-400",
    "1e308",
    "-1",
    "65536",
    "2147483648",
    "1e9",
    "0.000001",
    "(1e400-1e400)",
    "100000",
    "-100000",
    "256",
    "3e38",
];

/// Text a mutation puts in at a random place.
const INSERTS: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "<",
    ">",
    ",",
    ";",
    "#",
    "\"",
    "#declare X = ",
    "#local ",
    "#end\n",
    "#while (1)\n",
    "#if (0)\n",
    "#else\n",
    "#macro M(A) A #end\n",
    "M(M(1))",
    "union {",
    "difference { ",
    "object { ",
    "pigment { rgb ",
    "texture { ",
    "finish { reflection 1 } ",
    "interior { ior ",
    "transform { ",
    "scale 0 ",
    "rotate <1e400,0,0> ",
    "matrix <0,0,0,0,0,0,0,0,0,0,0,0> ",
    "#include \"",
    "array[1000000000]",
    "str(1,70000,0)",
    "concat(",
    "#fopen F \"/etc/passwd\" read ",
    "\u{1b}[2J",
    "\0",
    "\u{feff}",
    "sphere { 0, 1 } ",
    "light_source { 0, 1 area_light x, y, 1e9, 1e9 } ",
    "global_settings { max_trace_level 1e9 adc_bailout 0 } ",
    "image_map { png \"/dev/zero\" } ",
];

/// `text` changed `n` times.
fn mutate(text: &str, rng: &mut Rng, n: usize) -> String {
    let mut s: Vec<u8> = text.as_bytes().to_vec();
    for _ in 0..n {
        if s.is_empty() {
            s.extend_from_slice(INSERTS[rng.below(INSERTS.len())].as_bytes());
            continue;
        }
        let at = rng.below(s.len());
        match rng.below(7) {
            // A number made extreme.
            0 | 1 => {
                let digits: Vec<usize> = (0..s.len())
                    .filter(|&i| {
                        s[i].is_ascii_digit() && (i == 0 || !s[i - 1].is_ascii_alphanumeric())
                    })
                    .collect();
                if digits.is_empty() {
                    continue;
                }
                let start = digits[rng.below(digits.len())];
                let mut end = start;
                while end < s.len() && (s[end].is_ascii_digit() || s[end] == b'.') {
                    end += 1;
                }
                let e = EXTREMES[rng.below(EXTREMES.len())].as_bytes();
                s.splice(start..end, e.iter().copied());
            }
            // A few bytes deleted.
            2 => {
                let end = (at + 1 + rng.below(24)).min(s.len());
                s.drain(at..end);
            }
            // A line repeated (loops, objects and declarations twice).
            3 => {
                let (a, b) = line_at(&s, at);
                let line = s[a..b].to_vec();
                s.splice(b..b, line);
            }
            // Two lines swapped.
            4 => {
                let (a, b) = line_at(&s, at);
                let (c, d) = line_at(&s, rng.below(s.len()));
                if b <= c {
                    let (first, second) = (s[a..b].to_vec(), s[c..d].to_vec());
                    s.splice(c..d, first);
                    s.splice(a..b, second);
                }
            }
            // Something put in.
            5 => {
                let t = INSERTS[rng.below(INSERTS.len())].as_bytes();
                s.splice(at..at, t.iter().copied());
            }
            // A byte changed to any other.
            _ => s[at] = (rng.next() & 0xFF) as u8,
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

/// The line around byte `at`: its start and the end past its newline.
fn line_at(s: &[u8], at: usize) -> (usize, usize) {
    let a = s[..at]
        .iter()
        .rposition(|&c| c == b'\n')
        .map_or(0, |i| i + 1);
    let b = s[at..]
        .iter()
        .position(|&c| c == b'\n')
        .map_or(s.len(), |i| at + i + 1);
    (a, b)
}

/// Every `.pov` file under `dir`, sorted (the cases must not depend on the
/// order the folder lists them in).
fn scenes(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            scenes(&p, out);
        } else if p.extension().is_some_and(|e| e == "pov") {
            out.push(p);
        }
    }
}

/// How one case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Outcome {
    Exit(i32),
    Signal(i32),
    Timeout,
    /// The binary could not be started (it was replaced while the run went on?).
    NotStarted,
}

impl Outcome {
    fn passed(self) -> bool {
        matches!(self, Outcome::Exit(0 | 1 | 2 | 124))
    }
}

/// Render `scene` (written in its own folder) with this binary under the
/// limits, its original's folder and the library folder `include` on the
/// include path.
fn run_case(
    exe: &Path,
    scene: &Path,
    source: &Path,
    a: &FuzzArgs,
    include: &Path,
) -> (Outcome, Duration) {
    let dir = scene.parent().unwrap_or(Path::new("."));
    let mut cmd = Command::new(exe);
    cmd.args(["render"])
        .arg(scene)
        .args([
            "--width",
            "32",
            "--height",
            "24",
            "--threads",
            "1",
            "--quiet",
        ])
        .arg("--output")
        .arg(dir.join("out.png"))
        .arg("--include-path")
        .arg(source)
        .arg("--include-path")
        .arg(include)
        .args(
            (a.max_time > 0)
                .then(|| ["--max-time".to_string(), a.max_time.to_string()])
                .into_iter()
                .flatten(),
        )
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    let memory = a.memory;
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: between fork and exec the closure only calls setrlimit, which
        // is async-signal-safe, on a local value.
        unsafe {
            cmd.pre_exec(move || {
                let r = libc::rlimit {
                    rlim_cur: memory as libc::rlim_t,
                    rlim_max: memory as libc::rlim_t,
                };
                libc::setrlimit(libc::RLIMIT_AS, &r);
                // No core files from a crash.
                let none = libc::rlimit {
                    rlim_cur: 0,
                    rlim_max: 0,
                };
                libc::setrlimit(libc::RLIMIT_CORE, &none);
                Ok(())
            });
        }
    }
    let start = Instant::now();
    let Ok(mut child) = cmd.spawn() else {
        return (Outcome::NotStarted, Duration::ZERO);
    };
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                let took = start.elapsed();
                #[cfg(unix)]
                {
                    use std::os::unix::process::ExitStatusExt;
                    if let Some(sig) = status.signal() {
                        return (Outcome::Signal(sig), took);
                    }
                }
                return (Outcome::Exit(status.code().unwrap_or(-1)), took);
            }
            Ok(None) if start.elapsed() > a.timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return (Outcome::Timeout, start.elapsed());
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(_) => return (Outcome::Exit(-1), start.elapsed()),
        }
    }
}

/// Run `luz fuzz`; prints a summary and returns whether every case passed.
pub fn run(args: &[String]) -> Result<bool, String> {
    let a = parse(args)?;
    // Once: a binary rebuilt during the run would otherwise be a deleted path.
    let exe = std::env::current_exe().map_err(|e| format!("cannot find luz itself: {e}"))?;
    let mut corpus = Vec::new();
    scenes(&a.corpus, &mut corpus);
    if corpus.is_empty() {
        return Err(format!("no .pov files under {}", a.corpus.display()));
    }
    let include = a
        .corpus
        .parent()
        .map(|p| p.join("include"))
        .filter(|p| p.is_dir())
        .unwrap_or_else(|| a.corpus.clone());
    let work = std::env::temp_dir().join(format!("luz-fuzz-{}", std::process::id()));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Outcome, Duration)>> = Mutex::new(Vec::new());
    let failures: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let stopped: Mutex<Vec<String>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..a.jobs {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= a.count {
                    break;
                }
                let mut rng = Rng(a.seed.wrapping_mul(0x1000_0000_01B3) ^ k as u64);
                let source = &corpus[rng.below(corpus.len())];
                let Ok(text) = std::fs::read(source) else {
                    continue;
                };
                let text = String::from_utf8_lossy(&text);
                let n = 1 + rng.below(4);
                let mutated = mutate(&text, &mut rng, n);
                // In a folder of its own; the original's folder is on the include
                // path, so that its includes are found.
                let dir = work.join(format!("case{k}"));
                let _ = std::fs::create_dir_all(&dir);
                let scene = dir.join("scene.pov");
                if std::fs::write(&scene, &mutated).is_err() {
                    continue;
                }
                let parent = source.parent().unwrap_or(Path::new("."));
                let (outcome, took) = run_case(&exe, &scene, parent, &a, &include);
                if outcome == Outcome::Exit(124) {
                    stopped
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push(format!("case {k} (from {})", source.display()));
                }
                if !outcome.passed() {
                    let _ = std::fs::create_dir_all(&a.keep);
                    let name = format!("seed{}-case{k}.pov", a.seed);
                    let _ = std::fs::write(a.keep.join(&name), &mutated);
                    failures
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push(format!(
                            "{outcome:?} after {:.1} s: {} (from {})",
                            took.as_secs_f64(),
                            a.keep.join(&name).display(),
                            source.display()
                        ));
                }
                let _ = std::fs::remove_dir_all(&dir);
                results
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .push((k, outcome, took));
            });
        }
    });
    let _ = std::fs::remove_dir_all(&work);
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    let failures = failures.into_inner().unwrap_or_else(|e| e.into_inner());
    let mut counts: std::collections::BTreeMap<Outcome, usize> = Default::default();
    for (_, o, _) in &results {
        *counts.entry(*o).or_insert(0) += 1;
    }
    let slowest = results.iter().map(|r| r.2).max().unwrap_or_default();
    println!(
        "luz fuzz: {} mutated scenes from {} under {} (seed {}), {} jobs, limits {} s (luz's --max-time {}) and {} of address space",
        results.len(),
        corpus.len(),
        a.corpus.display(),
        a.seed,
        a.jobs,
        a.timeout.as_secs(),
        a.max_time,
        luz_scene::budget::describe(a.memory as usize)
    );
    for (o, n) in &counts {
        let what = match o {
            Outcome::Exit(0) => "an image (exit 0)".to_string(),
            Outcome::Exit(1) => "a located error (exit 1)".to_string(),
            Outcome::Exit(2) => "bad options (exit 2)".to_string(),
            Outcome::Exit(124) => {
                "stopped at --max-time with a located message (exit 124)".to_string()
            }
            Outcome::Exit(101) => "PANIC (exit 101)".to_string(),
            Outcome::Exit(c) => format!("exit {c}"),
            Outcome::Signal(s) => format!("SIGNAL {s}"),
            Outcome::Timeout => "TIME LIMIT".to_string(),
            Outcome::NotStarted => "NOT STARTED (the binary could not be run)".to_string(),
        };
        println!("  {n:6} {what}");
    }
    println!("  slowest case: {:.1} s", slowest.as_secs_f64());
    let mut stopped = stopped.into_inner().unwrap_or_else(|e| e.into_inner());
    stopped.sort();
    for c in &stopped {
        println!("  stopped at --max-time: {c}");
    }
    for f in failures.iter().take(20) {
        println!("  failed: {f}");
    }
    if failures.len() > 20 {
        println!("  … and {} more failures", failures.len() - 20);
    }
    Ok(failures.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_a_function_of_the_seed() {
        let text = "#declare A = 1;\nsphere { <0, 1, 2>, 3 pigment { rgb 0.5 } }\n";
        let run = |seed| {
            let mut r = Rng(seed);
            (0..20).map(|_| mutate(text, &mut r, 3)).collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        assert!(run(7).iter().any(|m| m != text));
    }
}
