//! The command line: luz's own flags and POV-Ray's switches and `.ini` files,
//! parsed by hand because POV-Ray's `+W320 -A +AM2` syntax is not a GNU-style
//! command line that an argument crate would accept.

use std::path::PathBuf;

use crate::povopts;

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
    /// `+C`/`Continue_Trace`: continue from the checkpoint when there is one.
    pub continue_trace: bool,
    /// `--allow-read DIR`: more folders the scene may read from.
    pub allow_read: Vec<PathBuf>,
    /// `--allow-write DIR`: more folders message streams may be written to.
    pub allow_write: Vec<PathBuf>,
    /// `--read-anywhere`: no confinement of the scene's reads.
    pub read_anywhere: bool,
    /// `--max-loop-iterations N`.
    pub max_loop_iterations: Option<u64>,
    /// `--max-memory SIZE`, in bytes.
    pub max_memory: Option<usize>,
    /// `--max-time SECS`.
    pub max_time: Option<f64>,
    /// `--patch-size`, `--ff-rays`, `--solver`, `--residual`.
    pub radiosity: luz_render::integrator::radiosity::RadiosityOptions,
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
    /// Warnings about POV-Ray options that luz does not honour (printed before the render).
    pub warnings: Vec<String>,
    /// `--strict`: a refused option or a missing feature is an error.
    pub strict: bool,
    /// POV-Ray's message streams on the console (`-GD`, `-GW`, `-GS`, `-GR`, `-GA`).
    pub debug_console: bool,
    pub warning_console: bool,
    pub statistic_console: bool,
    pub render_console: bool,
    /// Animation options.
    pub anim: AnimArgs,
    /// Partial render: start row, end row, start column, end column (fractions below 1,
    /// else 1-based pixels).
    pub region: [Option<f64>; 4],
    /// `Declare=NAME=VALUE`.
    pub declares: Vec<(String, luz_pov::Declared)>,
    /// `Version=` / `+MV`.
    pub version: Option<f64>,
    /// `-F`: render without writing a file.
    pub output_to_file: bool,
    /// `+Fx`: POV-Ray's output type letter.
    pub file_type: Option<char>,
    /// `+FN16`, `Bits_Per_Color`.
    pub bits: Option<u32>,
    /// `luz render --help`.
    pub help: bool,
    /// `+UA`: write an alpha channel.
    pub alpha: bool,
    /// `Grayscale_Output`, `+FNg`: write grey.
    pub grayscale: bool,
    /// `+Q`: POV-Ray's quality level (9: everything).
    pub quality: u8,
    /// `+HI`: a file included before the scene.
    pub include_header: Option<String>,
    /// POV-Ray's `Compression`: ZIP for EXR from 1 on, JPEG quality above 1.
    pub compression: u32,
    /// The files of POV-Ray's message streams (debug, fatal, render, statistic,
    /// warning), see [`crate::streams`].
    pub stream_files: [Option<PathBuf>; 5],
    /// `Append_File`: append to the stream files instead of emptying them.
    pub append_files: bool,
    /// The animation frame being rendered (set per frame by the driver).
    pub frame: Option<luz_pov::Animation>,
    /// POV-Ray's shell-out hooks (`Pre_Frame_Command`, ...).
    pub hooks: crate::shellout::Hooks,
    /// `--allow-shell`: run them.
    pub allow_shell: bool,
    /// `--ply binary`: the radiosity solution as a binary PLY.
    pub ply_binary: bool,
    /// `--steps N`: frames of `--view progressive`.
    pub steps: u32,
    /// `--pixel X,Y`: the patch `--view form-factors` shows.
    pub pixel: Option<(u32, u32)>,
    /// `--photons N`: photons the photon method and the photon views trace.
    pub photons: usize,
    /// The photon method's settings but for the photon count (`--gather K`,
    /// `--photon-radius R`, `--final-gather on|off`, `--photon-filter F`).
    pub photon: luz_render::integrator::photon::PhotonSettings,
    /// `Radiosity_File_Name` (`+RF`).
    pub radiosity_file: Option<PathBuf>,
    /// `+RFI`: start from the radiosity cache file.
    pub radiosity_from_file: bool,
    /// `+RFO`: write the radiosity cache file.
    pub radiosity_to_file: bool,
}

/// POV-Ray's animation options.
#[derive(Debug, Clone)]
pub struct AnimArgs {
    pub initial_frame: Option<i64>,
    pub final_frame: Option<i64>,
    pub initial_clock: f64,
    pub final_clock: f64,
    pub subset_start: Option<f64>,
    pub subset_end: Option<f64>,
    pub cyclic: bool,
    pub frame_step: i64,
}

impl Default for AnimArgs {
    fn default() -> Self {
        AnimArgs {
            initial_frame: None,
            final_frame: None,
            initial_clock: 0.0,
            final_clock: 1.0,
            subset_start: None,
            subset_end: None,
            cyclic: false,
            frame_step: 1,
        }
    }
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
            continue_trace: false,
            allow_read: Vec::new(),
            allow_write: Vec::new(),
            read_anywhere: false,
            max_loop_iterations: None,
            max_memory: None,
            max_time: None,
            radiosity: Default::default(),
            aux: false,
            stop_after_passes: None,
            refraction: true,
            clock: 0.0,
            accel: "bvh".into(),
            stats: false,
            warnings: Vec::new(),
            strict: false,
            debug_console: true,
            warning_console: true,
            statistic_console: true,
            render_console: true,
            anim: AnimArgs::default(),
            region: [None; 4],
            declares: Vec::new(),
            version: None,
            output_to_file: true,
            file_type: None,
            bits: None,
            help: false,
            alpha: false,
            grayscale: false,
            quality: 9,
            include_header: None,
            compression: 0,
            stream_files: Default::default(),
            append_files: false,
            frame: None,
            hooks: Default::default(),
            allow_shell: false,
            ply_binary: false,
            steps: 8,
            pixel: None,
            photons: 200_000,
            photon: Default::default(),
            radiosity_file: None,
            radiosity_from_file: false,
            radiosity_to_file: false,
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
            "--height" => r.height = num(flag, &value(&mut i)?)?,
            "--help" | "-h" | "-?" => r.help = true,
            "--strict" => r.strict = true,
            "--antialias" => r.antialias = Some(num(flag, &value(&mut i)?)?),
            "--aa-method" => r.aa_method = num(flag, &value(&mut i)?)?,
            "--aa-depth" => r.aa_depth = num(flag, &value(&mut i)?)?,
            "--jitter" => r.jitter = num(flag, &value(&mut i)?)?,
            "--threads" | "-j" => r.threads = num(flag, &value(&mut i)?)?,
            "--include-path" | "-I" => r.include_paths.push(value(&mut i)?.into()),
            "--allow-read" => r.allow_read.push(value(&mut i)?.into()),
            "--allow-write" => r.allow_write.push(value(&mut i)?.into()),
            "--read-anywhere" => r.read_anywhere = true,
            "--allow-shell" => r.allow_shell = true,
            "--patch-size" => r.radiosity.patch_size = num(flag, &value(&mut i)?)?,
            "--ff-rays" => r.radiosity.rays = num(flag, &value(&mut i)?)?,
            "--residual" => r.radiosity.tolerance = num(flag, &value(&mut i)?)?,
            "--link-error" => r.radiosity.link_error = num(flag, &value(&mut i)?)?,
            "--refine" => r.radiosity.refine = num(flag, &value(&mut i)?)?,
            "--refine-contrast" => r.radiosity.refine_contrast = num(flag, &value(&mut i)?)?,
            "--solver" => {
                let v = value(&mut i)?;
                r.radiosity.solver = luz_render::integrator::radiosity::Solver::from_name(&v)
                    .ok_or_else(|| {
                        format!("--solver {v}: gauss-seidel, southwell or hierarchical")
                    })?;
            }
            "--steps" => r.steps = num(flag, &value(&mut i)?)?,
            "--photons" => r.photons = num(flag, &value(&mut i)?)?,
            "--gather" => r.photon.gather = num(flag, &value(&mut i)?)?,
            "--passes" => r.photon.passes = num::<u32>(flag, &value(&mut i)?)?.clamp(1, 100_000),
            "--photon-radius" => r.photon.radius = Some(num(flag, &value(&mut i)?)?),
            "--final-gather" => {
                r.photon.final_gather = match value(&mut i)?.as_str() {
                    "on" | "true" | "1" => true,
                    "off" | "false" | "0" => false,
                    v => return Err(format!("--final-gather {v}: on or off")),
                }
            }
            "--photon-filter" => {
                r.photon.filter =
                    luz_render::integrator::photon::PhotonFilter::parse(&value(&mut i)?)?
            }
            "--pixel" => {
                let v = value(&mut i)?;
                let (x, y) = v
                    .split_once(',')
                    .ok_or_else(|| format!("--pixel {v}: give X,Y"))?;
                r.pixel = Some((num(flag, x)?, num(flag, y)?));
            }
            "--ply" => {
                r.ply_binary = match value(&mut i)?.as_str() {
                    "binary" => true,
                    "ascii" => false,
                    v => return Err(format!("--ply {v}: ascii or binary")),
                }
            }
            "--form-factors" => {
                let v = value(&mut i)?;
                r.radiosity.form_factors =
                    luz_render::integrator::radiosity::FormFactors::from_name(&v)
                        .ok_or_else(|| format!("--form-factors {v}: raycast or hemicube"))?;
            }
            "--max-memory" => {
                let v = value(&mut i)?;
                r.max_memory =
                    Some(luz_scene::budget::parse_size(&v).ok_or_else(|| {
                        format!("--max-memory {v}: give a size such as 512M or 4G")
                    })?)
            }
            "--max-time" => {
                let t: f64 = num(flag, &value(&mut i)?)?;
                if !(t > 0.0 && t.is_finite()) {
                    return Err(format!("--max-time {t}: give a number of seconds above 0"));
                }
                r.max_time = Some(t);
            }
            "--max-loop-iterations" => r.max_loop_iterations = Some(num(flag, &value(&mut i)?)?),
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
            _ if is_ini_spec(a) => read_ini_spec(&mut r, a)?,
            // POV-Ray takes any .ini option on the command line: `Declare=N=3`, `Antialias=on`.
            _ if a
                .split_once('=')
                .is_some_and(|(k, _)| povopts::by_ini(k).is_some()) =>
            {
                let (k, v) = a.split_once('=').expect("checked");
                let o = povopts::by_ini(k).expect("checked");
                povopts::apply(&mut r, o, None, v, a)?;
            }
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

/// One POV-Ray switch such as `+W320`, `-A`, `+A0.3`, `+AM2`, `+Ldir`, `+KFF10`.
fn pov_switch(r: &mut RenderArgs, a: &str) -> Result<(), String> {
    let on = a.starts_with('+');
    let Some((o, value)) = povopts::by_switch(&a[1..]) else {
        return Err(format!("unknown POV-Ray switch {a}"));
    };
    povopts::apply(r, o, Some(on), value, a)
}

/// True for `file.ini` and `file.ini[Section]`.
fn is_ini_spec(a: &str) -> bool {
    let file = a.split('[').next().unwrap_or(a);
    file.to_ascii_lowercase().ends_with(".ini")
}

/// Where an .ini file is: as given, else in the library paths given so far, POV-Ray's
/// `ini` folder and the installed POV-Ray's `Library_Path`s (as POV-Ray looks).
fn find_ini(r: &RenderArgs, name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(name);
    if p.is_file() || p.is_absolute() {
        return p.is_file().then_some(p);
    }
    let mut dirs: Vec<PathBuf> = r.include_paths.clone();
    dirs.push(PathBuf::from("/usr/share/povray-3.7/ini"));
    dirs.extend(luz_pov::installed_library_paths());
    dirs.into_iter().map(|d| d.join(name)).find(|c| c.is_file())
}

/// `file.ini` or `file.ini[Section]`: the lines before the first section always, and
/// those of the named section (case-insensitive), as POV-Ray reads them.
pub fn read_ini_spec(r: &mut RenderArgs, spec: &str) -> Result<(), String> {
    let (file, section) = match spec.split_once('[') {
        Some((f, s)) => (f, Some(s.trim_end_matches(']').trim().to_string())),
        None => (spec, None),
    };
    let Some(path) = find_ini(r, file) else {
        return Err(format!(
            "cannot find {file} (looked in the current folder and the library paths)"
        ));
    };
    let path_s = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {path_s}: {e}"))?;
    let mut current: Option<String> = None;
    let mut found = section.is_none();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split(';').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        if let Some(name) = line.strip_prefix('[') {
            let name = name.trim_end_matches(']').trim().to_string();
            if section
                .as_ref()
                .is_some_and(|s| s.eq_ignore_ascii_case(&name))
            {
                found = true;
            }
            current = Some(name);
            continue;
        }
        let wanted = match (&current, &section) {
            (None, _) => true,
            (Some(c), Some(s)) => c.eq_ignore_ascii_case(s),
            (Some(_), None) => false,
        };
        if !wanted {
            continue;
        }
        let loc = |e: String| format!("{path_s}:{}: {e}", n + 1);
        if line.starts_with('+') || line.starts_with('-') {
            for sw in line.split_whitespace() {
                pov_switch(r, sw).map_err(loc)?;
            }
            continue;
        }
        let Some((k, v)) = line.split_once('=') else {
            // A bare name is an .ini file to read, or the scene.
            if is_ini_spec(line) {
                read_ini_spec(r, line).map_err(loc)?;
                continue;
            }
            return Err(loc("expected `Key=Value`".into()));
        };
        let (k, v) = (k.trim(), v.trim().trim_matches('"'));
        let Some(o) = povopts::by_ini(k) else {
            return Err(loc(format!(
                "unknown .ini key `{k}` (POV-Ray 3.7 has no such option)"
            )));
        };
        povopts::apply(r, o, None, v, &format!("{k}= in {path_s}")).map_err(loc)?;
    }
    if !found {
        return Err(format!(
            "{path_s} has no section [{}]",
            section.unwrap_or_default()
        ));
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
