//! The command line: luz's own flags and POV-Ray's switches and `.ini` files,
//! parsed by hand because POV-Ray's `+W320 -A +AM2` syntax is not a GNU-style
//! command line that an argument crate would accept.

use std::path::PathBuf;

/// Settings of `luz render`.
#[derive(Debug, Clone)]
pub struct RenderArgs {
    /// The scene file.
    pub scene: Option<PathBuf>,
    /// Output file; `None`: the scene's name with `.png`.
    pub output: Option<PathBuf>,
    /// Width (default 800, as POV-Ray).
    pub width: u32,
    /// Height (default 600).
    pub height: u32,
    /// Antialiasing on and its threshold.
    pub antialias: Option<f64>,
    /// `+AM`.
    pub aa_method: u8,
    /// `+R`.
    pub aa_depth: u32,
    /// `+J` amount (0 with `-J`).
    pub jitter: f64,
    /// Threads (0: all cores).
    pub threads: usize,
    /// `--include-path`/`+L`.
    pub include_paths: Vec<PathBuf>,
    /// No progress or statistics.
    pub quiet: bool,
    /// Debug view.
    pub view: String,
    /// Integrator.
    pub method: String,
    /// Samples per pixel (for methods that take them).
    pub spp: Option<u32>,
    /// `--filter`: reconstruction filter of the `--spp` samples (`None`: the method's default).
    pub filter: Option<String>,
    /// `--max-depth`: longest path of the physically based methods (Mitsuba's convention).
    pub max_depth: u32,
    /// `--rr-depth`: bounces before Russian roulette starts.
    pub rr_depth: u32,
    /// `--clamp`: largest luminance of one sample (off by default).
    pub clamp: Option<f64>,
    /// `--noise`: adaptive sampling's relative error.
    pub noise: Option<f64>,
    /// `--resume`: continue from the output's checkpoint.
    pub resume: bool,
    /// `--aux`: also write albedo, normal and depth images.
    pub aux: bool,
    /// `--stop-after-passes N`: stop as Ctrl-C would after N passes.
    pub stop_after_passes: Option<u32>,
    /// Refraction on (off: `T = I`).
    pub refraction: bool,
    /// `clock` value.
    pub clock: f64,
    /// Accelerator over the scene's objects and inside meshes: bvh, grid, kdtree or none.
    pub accel: String,
    /// Print accelerator statistics.
    pub stats: bool,
}

impl Default for RenderArgs {
    fn default() -> Self {
        RenderArgs {
            scene: None,
            output: None,
            width: 800,
            height: 600,
            antialias: None,
            aa_method: 1,
            aa_depth: 3,
            jitter: 1.0,
            threads: 0,
            include_paths: Vec::new(),
            quiet: false,
            view: "beauty".into(),
            method: "whitted".into(),
            spp: None,
            filter: None,
            max_depth: 8,
            rr_depth: 5,
            clamp: None,
            noise: None,
            resume: false,
            aux: false,
            stop_after_passes: None,
            refraction: true,
            clock: 0.0,
            accel: "bvh".into(),
            stats: false,
        }
    }
}

fn num<T: std::str::FromStr>(flag: &str, v: &str) -> Result<T, String> {
    v.trim()
        .parse()
        .map_err(|_| format!("{flag}: `{v}` is not a valid number"))
}

/// Parse the arguments after `render`.
pub fn parse_render_args(args: &[String]) -> Result<RenderArgs, String> {
    let mut r = RenderArgs::default();
    let mut i = 0;
    while i < args.len() {
        let a = &args[i];
        let value = |i: &mut usize| -> Result<String, String> {
            if let Some((_, v)) = a.split_once('=') {
                return Ok(v.to_string());
            }
            *i += 1;
            args.get(*i)
                .cloned()
                .ok_or_else(|| format!("{a} needs a value"))
        };
        let flag = a.split_once('=').map_or(a.as_str(), |(f, _)| f);
        match flag {
            "--output" | "-o" => r.output = Some(value(&mut i)?.into()),
            "--width" | "-w" => r.width = num(flag, &value(&mut i)?)?,
            "--height" | "-h" => r.height = num(flag, &value(&mut i)?)?,
            "--antialias" => r.antialias = Some(num(flag, &value(&mut i)?)?),
            "--aa-method" => r.aa_method = num(flag, &value(&mut i)?)?,
            "--aa-depth" => r.aa_depth = num(flag, &value(&mut i)?)?,
            "--jitter" => r.jitter = num(flag, &value(&mut i)?)?,
            "--threads" | "-j" => r.threads = num(flag, &value(&mut i)?)?,
            "--include-path" | "-I" => r.include_paths.push(value(&mut i)?.into()),
            "--quiet" | "-q" => r.quiet = true,
            "--view" => r.view = value(&mut i)?,
            "--method" => r.method = value(&mut i)?,
            "--spp" => r.spp = Some(num(flag, &value(&mut i)?)?),
            "--filter" => r.filter = Some(value(&mut i)?),
            "--max-depth" => r.max_depth = num(flag, &value(&mut i)?)?,
            "--rr-depth" => r.rr_depth = num(flag, &value(&mut i)?)?,
            "--clamp" => r.clamp = Some(num(flag, &value(&mut i)?)?),
            "--noise" => r.noise = Some(num(flag, &value(&mut i)?)?),
            "--resume" => r.resume = true,
            "--aux" => r.aux = true,
            "--stop-after-passes" => r.stop_after_passes = Some(num(flag, &value(&mut i)?)?),
            "--clock" => r.clock = num(flag, &value(&mut i)?)?,
            "--no-refraction" => r.refraction = false,
            "--accel" => r.accel = value(&mut i)?,
            "--stats" => r.stats = true,
            _ if a.starts_with("--") => return Err(format!("unknown option {a} (see `luz help`)")),
            _ if a.starts_with('+') || (a.starts_with('-') && a.len() > 1) => {
                pov_switch(&mut r, a)?
            }
            _ if a.to_ascii_lowercase().ends_with(".ini") => read_ini(&mut r, a)?,
            _ => {
                if r.scene.is_some() {
                    return Err(format!("more than one scene given: {a}"));
                }
                r.scene = Some(a.into());
            }
        }
        i += 1;
    }
    Ok(r)
}

/// One POV-Ray switch such as `+W320`, `-A`, `+A0.3`, `+AM2`, `+Ldir`.
fn pov_switch(r: &mut RenderArgs, a: &str) -> Result<(), String> {
    let on = a.starts_with('+');
    let s = &a[1..];
    let upper = s.to_ascii_uppercase();
    let rest = |n: usize| &s[n..];
    if upper.starts_with("AM") {
        r.aa_method = num(a, rest(2))?;
    } else if upper.starts_with('A') {
        r.antialias = if on {
            Some(if s.len() > 1 {
                num(a, rest(1))?
            } else {
                r.antialias.unwrap_or(0.3)
            })
        } else {
            None
        };
    } else if upper.starts_with("WT") {
        r.threads = num(a, rest(2))?;
    } else if upper.starts_with('W') {
        r.width = num(a, rest(1))?;
    } else if upper.starts_with('H') {
        r.height = num(a, rest(1))?;
    } else if upper.starts_with('I') {
        r.scene = Some(rest(1).into());
    } else if upper.starts_with('O') {
        if on {
            r.output = Some(rest(1).into());
        }
    } else if upper.starts_with('L') {
        r.include_paths.push(rest(1).into());
    } else if upper.starts_with('R') {
        r.aa_depth = num(a, rest(1))?;
    } else if upper.starts_with('J') {
        r.jitter = if on {
            if s.len() > 1 {
                num(a, rest(1))?
            } else {
                1.0
            }
        } else {
            0.0
        };
    } else if upper.starts_with('K') {
        r.clock = num(a, rest(1))?;
    } else if upper == "GA" && !on
        || upper.starts_with('D')
        || upper.starts_with('Q')
        || upper.starts_with('V')
        || upper.starts_with('F')
        || upper.starts_with('P')
        || upper.starts_with('X')
        || upper.starts_with('G')
        || upper.starts_with("UA")
        || upper.starts_with('B')
        || upper.starts_with('C')
    {
        // Display, quality, verbosity, file type, pause, abort, messages, alpha, blocks,
        // continue: accepted; luz renders at full quality and picks the file type from
        // the extension.
    } else {
        return Err(format!("unknown POV-Ray switch {a}"));
    }
    Ok(())
}

/// A POV-Ray `.ini` file with its keys (`Input_File_Name`, `Width`, `Antialias`, ...).
fn read_ini(r: &mut RenderArgs, path: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {path}: {e}"))?;
    for (n, line) in text.lines().enumerate() {
        let line = line.split(';').next().unwrap_or("").trim();
        if line.is_empty() || line.starts_with('[') {
            continue;
        }
        if line.starts_with('+') || line.starts_with('-') {
            for sw in line.split_whitespace() {
                pov_switch(r, sw)?;
            }
            continue;
        }
        let Some((k, v)) = line.split_once('=') else {
            return Err(format!("{path}:{}: expected `Key=Value`", n + 1));
        };
        let (k, v) = (k.trim().to_ascii_lowercase(), v.trim().trim_matches('"'));
        let boolv = || matches!(v.to_ascii_lowercase().as_str(), "on" | "true" | "yes" | "1");
        let loc = |e: String| format!("{path}:{}: {e}", n + 1);
        match k.as_str() {
            "input_file_name" => r.scene = Some(v.into()),
            "output_file_name" => r.output = Some(v.into()),
            "width" => r.width = num(&k, v).map_err(loc)?,
            "height" => r.height = num(&k, v).map_err(loc)?,
            "antialias" => {
                if boolv() {
                    r.antialias.get_or_insert(0.3);
                } else {
                    r.antialias = None;
                }
            }
            "antialias_threshold" => r.antialias = Some(num(&k, v).map_err(loc)?),
            "antialias_depth" => r.aa_depth = num(&k, v).map_err(loc)?,
            "sampling_method" => r.aa_method = num(&k, v).map_err(loc)?,
            "jitter" => r.jitter = if boolv() { 1.0 } else { 0.0 },
            "jitter_amount" => r.jitter = num(&k, v).map_err(loc)?,
            "library_path" => r.include_paths.push(v.into()),
            "work_threads" => r.threads = num(&k, v).map_err(loc)?,
            "clock" => r.clock = num(&k, v).map_err(loc)?,
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> RenderArgs {
        parse_render_args(&s.split_whitespace().map(String::from).collect::<Vec<_>>()).unwrap()
    }

    #[test]
    fn luz_flags() {
        let r = parse("scene.pov --width 320 --height 240 --output out.png --antialias 0.3 --threads 2 --include-path inc --quiet");
        assert_eq!((r.width, r.height, r.threads), (320, 240, 2));
        assert_eq!(r.antialias, Some(0.3));
        assert_eq!(r.output.unwrap().to_str(), Some("out.png"));
        assert!(r.quiet);
    }

    #[test]
    fn povray_switches() {
        let r = parse("+Iscene.pov +Oout.png +W320 +H240 +A0.3 +AM2 +R3 +J +WT2 +Ldir -D +Q9");
        assert_eq!(r.scene.unwrap().to_str(), Some("scene.pov"));
        assert_eq!(
            (r.width, r.height, r.aa_method, r.aa_depth, r.threads),
            (320, 240, 2, 3, 2)
        );
        assert_eq!(r.antialias, Some(0.3));
        assert_eq!(r.include_paths.len(), 1);
        let r = parse("s.pov +A0.3 -A -J");
        assert_eq!(r.antialias, None);
        assert_eq!(r.jitter, 0.0);
    }
}
