//! `luz`, the command line: `luz render SCENE ...` (see `luz help`).

mod args;
mod bench;
mod fuzz;
mod language;
mod manual;
mod output;
mod povopts;
mod shellout;
mod streams;

use std::sync::atomic::Ordering;
use std::time::Instant;

use args::{parse_render_args, RenderArgs};

/// The system allocator, counting the bytes in use for the memory budget
/// (`luz_scene::budget`).
struct Counting;

// SAFETY: every call goes to the system allocator unchanged; only counts are kept.
unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let p = std::alloc::System.alloc(layout);
        if !p.is_null() {
            luz_scene::budget::allocated(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        let p = std::alloc::System.alloc_zeroed(layout);
        if !p.is_null() {
            luz_scene::budget::allocated(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        std::alloc::System.dealloc(ptr, layout);
        luz_scene::budget::freed(layout.size());
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new: usize) -> *mut u8 {
        let p = std::alloc::System.realloc(ptr, layout, new);
        if !p.is_null() {
            if new >= layout.size() {
                luz_scene::budget::allocated(new - layout.size());
            } else {
                luz_scene::budget::freed(layout.size() - new);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The default memory budget: half the machine's memory, and half the
/// address space a limit (`ulimit -v`) leaves the process.
fn default_memory_budget() -> usize {
    // SAFETY: sysconf and getrlimit only read values into locals.
    let (ram, space) = unsafe {
        let pages = libc::sysconf(libc::_SC_PHYS_PAGES);
        let size = libc::sysconf(libc::_SC_PAGESIZE);
        let ram = if pages > 0 && size > 0 {
            (pages as u128 * size as u128).min(usize::MAX as u128) as usize
        } else {
            usize::MAX
        };
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        let space =
            if libc::getrlimit(libc::RLIMIT_AS, &mut r) == 0 && r.rlim_cur != libc::RLIM_INFINITY {
                (r.rlim_cur as u128).min(usize::MAX as u128) as usize
            } else {
                usize::MAX
            };
        (ram, space)
    };
    (ram / 2).min(space / 2)
}
use luz_render::{Antialias, RenderSettings, TracerOptions, View, World};

pub(crate) const HELP: &str = "luz: realistic image synthesis from POV-Ray scenes

USAGE:
    luz render SCENE [OPTIONS]          render a scene (.pov) to an image
    luz bench accel --mesh FILE.obj|ply --rays FILE.rays [--accel bvh|grid|kdtree|none] [--threads N] [--reps R]
                                        time an accelerator on shared mesh and ray files (JSON)
    luz bench photons SCENE [--photons N] [--threads N] [--max-depth D]
                                        trace photons from a scene's lights into the caustic and
                                        global photon maps (JSON: time, counts, flux, a hash)
    luz help                            this text
    luz help options                    every POV-Ray 3.7 switch and .ini key, and what luz does with it
    luz help language                   what luz renders of POV-Ray's scene language
    luz help man                        the man page (roff)

RENDER OPTIONS:
    --output FILE        (+O) output image: .png (8-bit, POV-Ray's gamma rules; 16-bit with +FN16),
                         .exr and .hdr (linear float), .ppm, .tga, .jpg, .bmp; or POV-Ray's +Fx
                         type (+FNg, +FPg, Grayscale_Output: grey PNG or PGM);
                         default: the scene's name with .png
    --width W            (+W) image width (default 800)
    --height H           (+H) image height (default 600)
    --antialias T        (+A0.3) adaptive antialiasing with threshold T (default: none)
    --aa-method M        (+AM) 1 (supersample pixels unlike their neighbours, default) or 2 (recursive)
    --aa-depth R         (+R) antialiasing depth (default 3)
    --spp N              N camera samples per pixel instead (Owen-scrambled Sobol over the filter;
                         default 64 for path, photon and the debug methods)
    --filter F           their reconstruction filter: box (default), tent, gaussian (Mitsuba's:
                         σ 0.5 px, radius 2; the default of path), mitchell
    --jitter J           (+J) jitter amount for antialiasing samples (default 1, 0 for none)
    --threads N          (+WT) worker threads (default: all cores)
    --include-path DIR   (+L) where #include looks (repeatable)
    --method M           whitted (default: the classic recursive ray tracer), path (Monte Carlo
                         path tracing), radiosity (patches and form factors; --output X.ply
                         writes the solved mesh), normals, albedo, furnace (debug methods)
    --max-depth D        path length of path/furnace (default 8: at most 7 bounces)
    --rr-depth R         bounces before Russian roulette (default 5)
    --clamp L            clamp each sample's luminance to L (default: off)
    --noise T            path: stop each pixel when its relative error is below T
    --aux                path: also write FILE.albedo.exr, FILE.normal.exr, FILE.depth.exr
    --resume             (+C) continue an interrupted render from its checkpoint (FILE.luzckpt);
                         +C renders from the start when there is none
    --patch-size S       radiosity: longest patch edge (default: about 20000 patches)
    --ff-rays N          radiosity: form-factor rays a patch (default 1024; the hemicube's cells)
    --ply FORMAT         radiosity's .ply output: ascii (default) or binary (little-endian)
    --form-factors F     radiosity: raycast (default; rays from the whole patch) or hemicube
                         (cells of a hemicube at the patch's centre, about --ff-rays of them)
    --solver S           radiosity: gauss-seidel (default), southwell or hierarchical
    --photons N          photon method and photon views: photons to trace (default 200000)
    --gather K           photon method: photons in each radiance estimate (default 64)
    --photon-radius R    photon method: largest radius of an estimate (default: the scene's
                         bounding sphere's diameter / 50)
    --final-gather on|off  photon method: final gathering for the global map (default on)
    --photon-filter F    photon method: box, cone (default) or gaussian
    --passes P           sppm: passes of camera paths and photons (default 16)
    --link-error E       hierarchical radiosity: link where the error is below E x the mean radiosity (default 0.005)
    --refine N           radiosity: N rounds of cutting patches in four where the solution changes fast, solving again (default 0)
    --refine-contrast C  radiosity: cut where a patch and a corner differ by more than C of the larger (default 0.2)
    --residual R         radiosity: stop the solver at this relative residual (default 1e-3)
    --max-memory SIZE    memory budget for the scene and its render, e.g. 512M, 4G (default:
                         half the machine's memory, or of an address-space limit)
    --max-time SECS      stop the parse or the render after SECS seconds, as Ctrl-C would (what
                         was finished is kept; exit code 124); default: no limit
    --max-loop-iterations N  stop a parse after N #while/#for iterations in all (default 5 million)
    --allow-read DIR     a folder the scene may read from besides its own, the include and
                         library paths (repeatable); --read-anywhere lifts the confinement
    --allow-write DIR    a folder message files (+GF, All_File...) may be written to besides
                         the scene's and the output's (repeatable)
    --allow-shell        run the .ini file's shell commands (Pre_Frame_Command...); without it
                         a render that asks for one is refused before anything runs
    --stop-after-passes N  stop as Ctrl-C would after N passes (image and checkpoint written)
    --accel A            accelerator over objects and in meshes: bvh (default), grid, kdtree, none
    --view V             beauty, normal, depth, albedo, patches (radiosity's mesh, false colour),
                         progressive (radiosity: NAME-stepK.EXT after each of --steps N
                         shooting steps, default 8), form-factors (radiosity: the form factors
                         of the patch seen at --pixel X,Y as a heat map), photons (the
                         stored photons as dots: global blue, caustic orange; --photons N),
                         photon-density (photons seen per pixel as a heat map),
                         ray-depth (how deep recursion went) or
                         cost (traversal work of each camera ray, as a heat map) or
                         samples (rays each pixel took: antialiasing, focal blur, area lights)
    --stats              accelerator statistics: build time, memory, nodes and tests per ray
    --no-refraction      transmitted rays go straight on (T = I)
    --clock C            (+K) value of `clock`
    --quiet              (-GA) no progress bar, warnings or statistics
    --strict             a POV-Ray option luz does not honour is an error, not a warning
    --help, -h           this text
  POV-Ray's switches and .ini files work too, with sections and any key on the command line:
    luz render +Iscene.pov +Oout.png +W320 +H240 +A0.3 +AM2 +R3 +J +WT2 +Ldir -D render.ini
    luz render scene.pov +KFI1 +KFF10 \"quickres.ini[320x240, No AA]\" Declare=SIZE=2
";

/// Stack of the thread that builds and renders (deeply nested CSG recurses).
const MAIN_STACK: usize = 512 << 20;
/// Stack of each render worker.
pub(crate) const WORKER_STACK: usize = 64 << 20;

fn main() {
    // The work runs on a thread with a large stack: a `difference` nested 4000
    // deep overflowed the main thread's 8 MB.
    let code = std::thread::Builder::new()
        .name("luz".into())
        .stack_size(MAIN_STACK)
        .spawn(run_main)
        .map(|h| h.join().unwrap_or(101))
        .unwrap_or_else(|e| {
            eprintln!("luz: cannot start: {e}");
            1
        });
    std::process::exit(code);
}

fn run_main() -> i32 {
    // SIGINT and SIGTERM ask the parse or the render to stop (it then keeps what
    // it finished); a second signal ends the process at once.
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // SAFETY: the handler does one atomic swap and, the second time, `_exit`:
        // both are async-signal-safe.
        let _ = unsafe {
            signal_hook::low_level::register(signal, || {
                if luz_scene::interrupt::request() {
                    signal_hook::low_level::exit(130);
                }
            })
        };
    }
    // Past a file-size limit (`ulimit -f`) a write fails with an error that luz
    // reports and cleans up after, instead of the signal ending the process.
    // SAFETY: setting a signal's disposition to "ignore" touches no memory of ours.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = match args.first().map(String::as_str) {
        Some("render") => run_render(&args[1..]),
        Some("fuzz") => match fuzz::run(&args[1..]) {
            Ok(true) => 0,
            Ok(false) => 1,
            Err(e) => {
                eprintln!("luz fuzz: {e}");
                2
            }
        },
        Some("bench") => match bench::run(&args[1..]) {
            Ok(()) => 0,
            Err(e) => {
                eprintln!("luz bench: {e}");
                2
            }
        },
        Some("help") if args.get(1).map(String::as_str) == Some("language") => {
            print!("{}", language::markdown());
            0
        }
        Some("help") if args.get(1).map(String::as_str) == Some("man") => {
            print!("{}", manual::man_page(HELP));
            0
        }
        Some("help") if args.get(1).map(String::as_str) == Some("options") => {
            print!("{}", povopts::markdown());
            0
        }
        Some("help") | Some("--help") | Some("-h") | None => {
            print!("{HELP}");
            0
        }
        Some("--version") | Some("version") => {
            println!("luz {}", env!("CARGO_PKG_VERSION"));
            0
        }
        Some(other) if other.ends_with(".pov") || other.starts_with('+') => run_render(&args),
        Some(other) => {
            eprintln!("luz: unknown command `{other}` (try `luz help`)");
            2
        }
    };
    code
}

fn run_render(raw: &[String]) -> i32 {
    let args = match parse_render_args(raw) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("luz: {e}");
            return 2;
        }
    };
    if args.help {
        print!("{HELP}");
        return 0;
    }
    if let Err(e) = streams::start(&args) {
        eprintln!("luz: {e}");
        return 2;
    }
    for w in &args.warnings {
        let line = format!("luz: warning: {w}\n");
        if !args.quiet && args.warning_console {
            eprint!("{line}");
        }
        streams::to_file(&args, streams::Stream::Warning, &line);
    }
    if args.strict && !args.warnings.is_empty() {
        eprintln!(
            "luz: --strict: {} option(s) not done (see the warnings above); no image written",
            args.warnings.len()
        );
        return 2;
    }
    if !args.allow_shell {
        if let Some(refusal) = args.hooks.refusal() {
            eprintln!("luz: {refusal}");
            return 2;
        }
    }
    let frames = match animation_frames(&args) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("luz: {e}");
            return 2;
        }
    };
    let animated = !frames.is_empty();
    let frames: Vec<(RenderArgs, Option<luz_pov::Animation>)> = if animated {
        frames.into_iter().map(|(a, f)| (a, Some(f))).collect()
    } else {
        vec![(args.clone(), None)]
    };
    // POV-Ray's shell-out hooks around the scene and each frame (none unless asked for).
    use shellout::{Event, Outcome};
    let hook = |e: Event, a: &RenderArgs| -> Outcome {
        let scene = a.scene.clone().unwrap_or_default();
        let output = a
            .output
            .clone()
            .unwrap_or_else(|| scene.with_extension("png"));
        let sub = shellout::Subst {
            scene: &scene,
            output: &output,
            frame: a.frame.map_or(0, |f| f.frame),
            clock: a.clock,
            width: a.width,
            height: a.height,
        };
        args.hooks.run(e, &sub, a.quiet)
    };
    // What a hook's outcome ends with: `None` goes on.
    let stop = |o: Outcome, a: &RenderArgs| -> Option<i32> {
        match o {
            Outcome::Quit => Some(0),
            Outcome::Abort => {
                hook(Event::UserAbort, a);
                Some(130)
            }
            Outcome::Fatal => {
                hook(Event::FatalError, a);
                Some(1)
            }
            Outcome::Continue | Outcome::Skip | Outcome::SkipAll => None,
        }
    };
    match hook(Event::PreScene, &frames[0].0) {
        Outcome::Skip => return stop(hook(Event::PostScene, &args), &args).unwrap_or(0),
        Outcome::SkipAll => return 0,
        o => {
            if let Some(code) = stop(o, &args) {
                return code;
            }
        }
    }
    let count = frames.len();
    let mut last = args.clone();
    for (k, (frame_args, frame)) in frames.into_iter().enumerate() {
        match hook(Event::PreFrame, &frame_args) {
            Outcome::Skip => continue,
            Outcome::SkipAll => break,
            o => {
                if let Some(code) = stop(o, &frame_args) {
                    return code;
                }
            }
        }
        if let Some(frame) = frame {
            if !args.quiet && args.render_console {
                eprintln!(
                    "luz: frame {} ({} of {count}), clock {:.6}",
                    frame.frame,
                    k + 1,
                    frame_args.clock
                );
            }
        }
        match render_scene(&frame_args) {
            Ok(0) => {}
            Ok(code) => {
                // Stopped (interrupt, --max-time) or refused before rendering.
                if code == 130 || code == 124 {
                    hook(Event::UserAbort, &frame_args);
                }
                return code;
            }
            Err(e) => {
                let e = match frame {
                    Some(f) => format!("frame {}: {e}", f.frame),
                    None => e,
                };
                eprintln!("luz: {e}");
                streams::to_file(&args, streams::Stream::Fatal, &format!("luz: {e}\n"));
                hook(Event::FatalError, &frame_args);
                return 1;
            }
        }
        match hook(Event::PostFrame, &frame_args) {
            Outcome::SkipAll => break,
            o => {
                if let Some(code) = stop(o, &frame_args) {
                    return code;
                }
            }
        }
        last = frame_args;
    }
    stop(hook(Event::PostScene, &last), &last).unwrap_or(0)
}

/// The frames of an animation (`+KFI +KFF +KI +KF +KC +SF +EF`, `Frame_Step`), each
/// with its own arguments (clock, numbered output file) and what the language sees;
/// empty for a still image. As POV-Ray 3.7 does it: clock = initial + (final −
/// initial)·(frame − first)/(last − first), a cyclic animation counting one frame
/// more; files numbered with as many digits as the final frame has.
fn animation_frames(args: &RenderArgs) -> Result<Vec<(RenderArgs, luz_pov::Animation)>, String> {
    let a = &args.anim;
    let Some(last) = a.final_frame else {
        return Ok(Vec::new());
    };
    let first = a.initial_frame.unwrap_or(1);
    if last < first {
        return Err(format!(
            "Final_Frame {last} is before Initial_Frame {first}"
        ));
    }
    if last - first > 1_000_000 {
        return Err(format!(
            "{} frames are too many (at most 1000000)",
            last - first + 1
        ));
    }
    let end = if a.cyclic { last + 1 } else { last };
    let delta = if end > first {
        (a.final_clock - a.initial_clock) / (end - first) as f64
    } else {
        0.0
    };
    // Subsets: frame numbers, or fractions of the animation below 1.
    let pick = |v: Option<f64>, default: i64| -> i64 {
        match v {
            Some(x) if x > 0.0 && x < 1.0 => first + (x * (last - first) as f64).ceil() as i64,
            Some(x) => x as i64,
            None => default,
        }
    };
    let (from, to) = (
        pick(a.subset_start, first).max(first),
        pick(a.subset_end, last).min(last),
    );
    let digits = last.abs().to_string().len();
    let scene = args.scene.clone().unwrap_or_default();
    let base = args
        .output
        .clone()
        .unwrap_or_else(|| scene.with_extension("png"));
    let mut out = Vec::new();
    let mut f = from;
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = base
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    while f <= to {
        let mut fa = args.clone();
        fa.clock = a.initial_clock + delta * (f - first) as f64;
        fa.output = Some(base.with_file_name(format!("{stem}{f:0digits$}{ext}")));
        let frame = luz_pov::Animation {
            frame: f,
            initial_frame: first,
            final_frame: end,
            initial_clock: a.initial_clock,
            final_clock: a.final_clock,
            clock_delta: delta,
        };
        fa.frame = Some(frame);
        out.push((fa, frame));
        f += a.frame_step;
    }
    Ok(out)
}

/// A scene around a mesh file (OBJ or PLY, `ply` picked by the extension): the mesh in light
/// grey, seen from the front-left-above at a distance that frames its bounds, a light at the eye
/// and one above, a dark background.
fn quick_look_mesh(
    path: &std::path::Path,
    ply: bool,
    options: &luz_pov::ParseOptions,
) -> luz_pov::ParsedScene {
    let result = if ply {
        luz_pov::mesh_files::read_mesh_file(path)
    } else {
        // OBJ errors point into the file: line, column and a caret.
        match std::fs::read(path) {
            Ok(bytes) => match luz_pov::mesh_files::parse_obj(&bytes) {
                Ok(d) => Ok(d),
                Err((line, message)) => {
                    let text = String::from_utf8_lossy(&bytes).into_owned();
                    return luz_pov::error_in_text(path, text, line, message);
                }
            },
            Err(e) => Err(format!("cannot read {}: {e}", path.display())),
        }
    };
    let data = match result {
        Ok(d) => d,
        Err(e) => {
            // A PLY file has no lines to point at (binary) or the file is unreadable:
            // the message names the file and the element.
            return luz_pov::ParsedScene {
                scene: None,
                diagnostics: vec![luz_pov::Diagnostic {
                    severity: luz_pov::Severity::Error,
                    message: e,
                    span: None,
                    chain: Vec::new(),
                    about_scene: false,
                }],
                sources: luz_pov::SourceMap::default(),
            };
        }
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in &data.vertices {
        for (k, c) in [v.x, v.y, v.z].into_iter().enumerate() {
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
        }
    }
    if data.vertices.is_empty() {
        (lo, hi) = ([-1.0; 3], [1.0; 3]);
    }
    let c = [
        (lo[0] + hi[0]) / 2.0,
        (lo[1] + hi[1]) / 2.0,
        (lo[2] + hi[2]) / 2.0,
    ];
    let d = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6) / 2.0;
    let eye = [c[0] - 1.2 * r, c[1] + 1.0 * r, c[2] - 2.4 * r];
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let text = format!(
        "#version 3.7;\nglobal_settings {{ assumed_gamma 1 }}\nbackground {{ rgb 0.08 }}\n\
         camera {{ location <{},{},{}> look_at <{},{},{}> angle 40 }}\n\
         light_source {{ <{},{},{}> rgb 0.8 }}\nlight_source {{ <{},{},{}> rgb 0.5 }}\n\
         mesh {{ {} \"{}\" pigment {{ rgb 0.8 }} finish {{ ambient 0.15 diffuse 0.7 specular 0.3 roughness 0.05 }} }}\n",
        eye[0], eye[1], eye[2], c[0], c[1], c[2], eye[0], eye[1], eye[2],
        c[0] + r, c[1] + 4.0 * r, c[2] - r,
        if ply { "ply_file" } else { "obj_file" },
        name
    );
    luz_pov::parse_str(path, text, options)
}

fn render_scene(args: &RenderArgs) -> Result<i32, String> {
    let Some(scene_path) = &args.scene else {
        return Err("no scene given (luz render SCENE.pov)".into());
    };
    if args.width == 0 || args.height == 0 || args.width > 65536 || args.height > 65536 {
        return Err(format!(
            "image size {}x{} is out of range (1 to 65536)",
            args.width, args.height
        ));
    }
    luz_scene::budget::set_limit(args.max_memory.unwrap_or_else(default_memory_budget));
    if let Some(secs) = args.max_time {
        // The limit stops the parse or the render as an interrupt does.
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(secs));
            luz_scene::interrupt::request_for_time_limit();
        });
    }
    // The film and the driver's per-pixel buffers (passes, checkpoints): about
    // 128 bytes a pixel.
    let film_bytes = (args.width as usize) * (args.height as usize) * 128;
    if luz_scene::budget::would_exceed(film_bytes) {
        return Err(luz_scene::budget::refusal(
            &format!("a {}x{} image", args.width, args.height),
            film_bytes,
        ));
    }
    let method = luz_render::find_method(&args.method)?;
    let progressive = method.sampling == luz_render::Sampling::Progressive;
    if progressive && args.view != "beauty" && args.view != "image" {
        return Err(format!(
            "--view {} belongs to the classic method; `--method {}` shows one picture (try `--method normals`, `--method albedo`, or `--aux`)",
            args.view, method.name
        ));
    }
    if progressive && args.antialias.is_some() {
        return Err(format!(
            "--antialias is POV-Ray's adaptive antialiasing of the classic method; `--method {}` takes --spp N (and --noise T)",
            method.name
        ));
    }
    if args.max_depth == 0 {
        return Err("--max-depth must be at least 1".into());
    }
    if let Some(c) = args.clamp {
        if !(c > 0.0 && c.is_finite()) {
            return Err(format!("--clamp {c}: give a luminance above 0"));
        }
    }
    if let Some(t) = args.noise {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!(
                "--noise {t}: give a relative error above 0, such as 0.02"
            ));
        }
    }
    if !matches!(args.accel.as_str(), "bvh" | "grid" | "kdtree" | "none") {
        return Err(format!(
            "unknown accelerator `{}`: bvh, grid, kdtree or none",
            args.accel
        ));
    }
    // `--view patches` is the radiosity method's: its mesh in false colour.
    let patches_view = args.view == "patches";
    if patches_view && args.method != "radiosity" && args.method != "rad" {
        return Err("--view patches shows the patches of --method radiosity".into());
    }
    // The radiosity solution's own pictures: after each shooting step, or one
    // patch's form factors.
    let solution_view = matches!(args.view.as_str(), "progressive" | "form-factors");
    if solution_view && !matches!(args.method.as_str(), "radiosity" | "rad" | "hybrid") {
        return Err(format!(
            "--view {} shows the solution of --method radiosity",
            args.view
        ));
    }
    if args.view == "form-factors" {
        match args.pixel {
            None => {
                return Err("--view form-factors needs --pixel X,Y (the patch seen there)".into())
            }
            Some((x, y)) if x >= args.width || y >= args.height => {
                return Err(format!(
                    "--pixel {x},{y} lies outside the {}x{} image",
                    args.width, args.height
                ))
            }
            Some(_) => {}
        }
    }
    let view = match args.view.as_str() {
        "beauty" | "image" | "patches" | "progressive" | "form-factors" | "photons"
        | "photon-density" => View::Beauty,
        "normal" | "normals" => View::Normal,
        "depth" => View::Depth,
        "albedo" => View::Albedo,
        "ray-depth" | "raydepth" => View::RayDepth,
        "cost" => View::Cost,
        "samples" => View::Samples,
        v => {
            return Err(format!(
                "unknown view `{v}`: beauty, normal, depth, albedo, ray-depth, cost, samples, photons, photon-density, or patches, progressive, form-factors (radiosity)"
            ))
        }
    };
    let named = args.output.clone().unwrap_or_else(|| {
        scene_path.with_extension(
            args.file_type
                .and_then(output::Format::from_letter)
                .map_or("png", |f| f.extension()),
        )
    });
    // A folder takes the scene's name, as POV-Ray's +O does.
    let named = if named.is_dir() {
        named
            .join(scene_path.file_name().unwrap_or_default())
            .with_extension("")
    } else {
        named
    };
    // A `.ply` output is the radiosity solution's patch mesh, not an image.
    let ply = named
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    if ply && method.name != "radiosity" && method.name != "hybrid" {
        return Err(format!(
            "{}: a .ply output is the solved patch mesh of --method radiosity or hybrid",
            named.display()
        ));
    }
    let (output, format) = if ply {
        (named.clone(), output::Format::Exr)
    } else {
        output::resolve(&named, args.file_type)?
    };
    let bits = args.bits.unwrap_or(8);
    if !(1..=32).contains(&bits) {
        return Err(format!(
            "{bits} bits per colour: POV-Ray takes 5 to 16 (32 for EXR)"
        ));
    }
    let deep = match format {
        output::Format::Png => bits <= 16,
        output::Format::Exr => matches!(bits, 8 | 16 | 32),
        _ => bits <= 8,
    };
    if args.grayscale && !matches!(format, output::Format::Png | output::Format::Ppm) {
        return Err(format!(
            "{}: Grayscale_Output is for PNG and PPM (PGM) files, as in POV-Ray",
            output.display()
        ));
    }
    if !deep {
        return Err(format!(
            "{bits} bits per colour: luz writes PNG at up to 16 bits (+FN16) and EXR as 16-bit half or 32-bit float (+FE16, +FE32)"
        ));
    }
    // Found before the render, not after: the folder the image goes to.
    if args.output_to_file {
        if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                return Err(format!(
                    "cannot write {}: the folder {} does not exist",
                    output.display(),
                    dir.display()
                ));
            }
        }
    }

    let t0 = Instant::now();
    let options = luz_pov::ParseOptions {
        geometry: Some(std::sync::Arc::new(luz_render::Geometry)),
        functions: Some(std::sync::Arc::new(luz_render::Functions)),
        include_paths: args.include_paths.clone(),
        clock: args.clock,
        image_width: args.width,
        image_height: args.height,
        // LUZ_MAX_LOOP_ITERATIONS lowers the guard against endless loops (used by the tests).
        max_loop_iterations: args.max_loop_iterations.unwrap_or_else(|| {
            std::env::var("LUZ_MAX_LOOP_ITERATIONS")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(0)
        }),
        animation: args.frame,
        declares: args.declares.clone(),
        version: args.version,
        include_header: args.include_header.clone(),
        allow_read: args.allow_read.clone(),
        read_anywhere: args.read_anywhere,
    };
    // `luz render model.obj` (or `.ply`): a quick look with a default camera and light.
    let ext = scene_path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    // A long parse shows that it is going on (on a terminal only).
    let spinner = if args.quiet || !args.render_console {
        indicatif::ProgressBar::hidden()
    } else {
        let b =
            indicatif::ProgressBar::with_draw_target(None, indicatif::ProgressDrawTarget::stderr());
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} parsing {msg} {elapsed}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b.set_message(scene_path.display().to_string());
        b.enable_steady_tick(std::time::Duration::from_millis(200));
        b
    };
    let parsed = if let Some(e @ ("obj" | "ply")) = ext.as_deref() {
        quick_look_mesh(scene_path, e == "ply", &options)
    } else {
        luz_pov::parse_file(scene_path, &options)
    };
    spinner.finish_and_clear();
    // `#debug` text runs on without newlines of its own; a message after it
    // starts on a line of its own.
    let mut mid_line = false;
    for d in &parsed.diagnostics {
        let debug = d.severity == luz_pov::Severity::Note && d.span.is_none();
        let show = match d.severity {
            luz_pov::Severity::Error => true,
            luz_pov::Severity::Warning => !args.quiet && args.warning_console,
            luz_pov::Severity::Note if debug => !args.quiet && args.debug_console,
            luz_pov::Severity::Note => !args.quiet,
        };
        let stream = match d.severity {
            luz_pov::Severity::Error => streams::Stream::Fatal,
            luz_pov::Severity::Warning => streams::Stream::Warning,
            luz_pov::Severity::Note if debug => streams::Stream::Debug,
            luz_pov::Severity::Note => streams::Stream::Render,
        };
        let text = d.render(&parsed.sources);
        streams::to_file(args, stream, &text);
        if show {
            if mid_line && !debug {
                eprintln!();
            }
            eprint!("{text}");
            if !text.is_empty() {
                mid_line = debug && !text.ends_with('\n');
            }
        }
    }
    if mid_line {
        eprintln!();
    }
    let Some(scene) = parsed.scene else {
        if luz_scene::interrupt::requested() {
            eprintln!(
                "luz: {}: {} while parsing; no image written",
                scene_path.display(),
                luz_scene::interrupt::what_stopped()
            );
            return Ok(stop_code());
        }
        eprintln!(
            "luz: {}: parsing failed; no image written",
            scene_path.display()
        );
        return Ok(1);
    };
    if args.strict {
        // Missing features and ignored settings (not the scene's own #warning).
        let missing = parsed
            .diagnostics
            .iter()
            .filter(|d| d.is_missing_feature())
            .count();
        if missing > 0 {
            eprintln!(
                "luz: --strict: the scene uses {missing} thing(s) luz does not do (see the warnings{}); no image written",
                if args.quiet { "; drop --quiet to see them" } else { " above" }
            );
            return Ok(1);
        }
    }
    let parse_time = t0.elapsed();

    let t1 = Instant::now();
    let world = World::build_with(&scene, &args.accel);
    let build_time = t1.elapsed();
    if luz_scene::budget::exceeded() {
        return Err(format!(
            "the scene and its accelerator ({}) take {}, over the memory budget of {} (--max-memory SIZE sets it)",
            args.accel,
            luz_scene::budget::describe(luz_scene::budget::in_use()),
            luz_scene::budget::describe(luz_scene::budget::limit())
        ));
    }

    let gamma = output::GammaRule::for_scene(&scene.settings);
    // Radiosity is compared with path-traced references: Mitsuba's film (16
    // samples a pixel through its Gaussian) unless asked otherwise.
    let radiosity = method.name == "radiosity";
    let default_filter = if progressive || radiosity {
        "gaussian"
    } else {
        "box"
    };
    let filter_name = args.filter.as_deref().unwrap_or(default_filter);
    let filter = luz_render::sampling::PixelFilter::from_name(filter_name).ok_or_else(|| {
        format!("unknown filter `{filter_name}`: box, tent, gaussian or mitchell")
    })?;
    let settings = RenderSettings {
        width: args.width,
        height: args.height,
        antialias: args.antialias.map(|threshold| Antialias {
            threshold,
            method: args.aa_method,
            depth: args.aa_depth.clamp(1, 9),
            jitter: args.jitter,
        }),
        tracer: TracerOptions {
            refraction: args.refraction,
            legacy_filter: matches!(gamma, output::GammaRule::Off),
            quality: args.quality,
            width: args.width,
            height: args.height,
            reuse_centres: matches!(view, View::Beauty),
        },
        view,
        spp: args
            .spp
            .unwrap_or(if radiosity && args.antialias.is_none() {
                16
            } else {
                1
            })
            .max(1),
        filter,
    };
    if args.antialias.is_some() && (settings.spp > 1 || args.filter.is_some()) {
        return Err("--antialias (POV-Ray's adaptive antialiasing) and --spp/--filter are alternatives: pick one".into());
    }

    // Set by the signal handlers of `run_main`.
    let cancel = luz_scene::interrupt::flag();

    let ff_rays = clamped_ff_rays(args);
    let options = luz_render::MethodOptions {
        tracer: settings.tracer,
        max_depth: args.max_depth,
        rr_depth: args.rr_depth,
        clamp: args.clamp,
        radiosity: luz_render::integrator::radiosity::RadiosityOptions {
            show_patches: patches_view,
            rays: ff_rays,
            steps: if args.view == "progressive" {
                args.steps.clamp(1, 1000)
            } else {
                0
            },
            ..args.radiosity
        },
        photon: luz_render::integrator::photon::PhotonSettings {
            photons: args.photons.clamp(1, 100_000_000),
            ..args.photon
        },
    };
    let mut integrator = (method.build)(&world, &scene, &options);
    // More threads than a few per core only cost their start (10000 took 30 s).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = (cores * 4).max(4);
    let threads = if args.threads > most {
        if !args.quiet && args.warning_console {
            eprintln!(
                "luz: warning: {} threads asked for; using {most} ({cores} cores here)",
                args.threads
            );
        }
        most
    } else {
        args.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(WORKER_STACK)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))?;
    // The photon views: the photons traced from the lights, over the scene.
    if matches!(args.view.as_str(), "photons" | "photon-density") {
        let t = Instant::now();
        let opts = luz_render::photons::PhotonOptions {
            count: args.photons.clamp(1, 100_000_000),
            max_depth: args.max_depth,
            seed: 0,
            media: true,
        };
        let maps = pool.install(|| luz_render::photons::trace(&world, &scene, opts, cancel))?;
        let density = args.view == "photon-density";
        let pixels = pool.install(|| {
            luz_render::photons::picture(&world, &scene, &maps, args.width, args.height, density)
        });
        let enc = output::Encoding::plain(output::GammaRule::for_scene(&scene.settings));
        output::write(&output, format, &view_film(args, pixels), &enc)?;
        if !args.quiet {
            eprintln!(
                "luz: {} photons traced: {} in the caustic map, {} in the global map, in {:.3}s",
                maps.emitted,
                maps.caustic.len(),
                maps.global.len(),
                t.elapsed().as_secs_f64()
            );
            eprintln!("luz: wrote {}", output.display());
        }
        return Ok(0);
    }
    // POV-Ray's radiosity cache file: `+RFI` starts from it, `+RFO` writes it;
    // 3.6's `load_file`/`save_file` in the scene's `radiosity {}` do the same
    // (their names taken from the scene's folder).
    let cache_file = args
        .radiosity_file
        .clone()
        .unwrap_or_else(|| scene_path.with_extension("rca"));
    let scene_folder = scene_path.parent().unwrap_or(std::path::Path::new("."));
    let in_scene = |name: &Option<String>| {
        name.as_ref()
            .filter(|n| !n.is_empty())
            .map(|n| scene_folder.join(n))
    };
    let pov_rad = scene.settings.radiosity.as_ref();
    let save_to = if args.radiosity_to_file {
        Some(cache_file.clone())
    } else {
        pov_rad.and_then(|r| in_scene(&r.save_file))
    };
    let load_from = if args.radiosity_from_file {
        Some(cache_file.clone())
    } else {
        pov_rad.and_then(|r| in_scene(&r.load_file))
    };
    if let Some(f) = &save_to {
        streams::check_writable(args, f)?;
    }
    // A file that does not fit is a warning, and the work is done instead.
    let warn_unused = |f: &std::path::Path, what: &str, why: String, instead: &str| {
        if !args.quiet && args.warning_console {
            eprintln!(
                "luz: warning: {what} {} is not used ({why}); {instead}",
                f.display()
            );
        }
    };
    if let Some(f) = &load_from {
        if let Err(why) = std::fs::read(f)
            .map_err(|e| e.to_string())
            .and_then(|b| integrator.load_state(&b))
        {
            warn_unused(f, "the radiosity cache", why, "computing it");
        }
    }
    // POV-Ray's photon map: `load_file` instead of shooting, `save_file` after.
    let pov_photons = scene.settings.photons.as_ref();
    let photons_to = pov_photons.and_then(|p| in_scene(&p.save_file));
    let photons_from = pov_photons.and_then(|p| in_scene(&p.load_file));
    if let Some(f) = &photons_to {
        streams::check_writable(args, f)?;
    }
    if let Some(f) = &photons_from {
        if let Err(why) = std::fs::read(f)
            .map_err(|e| e.to_string())
            .and_then(|b| integrator.load_photons(&b))
        {
            warn_unused(f, "the photon map", why, "shooting photons");
        }
    }
    let t_prepare = Instant::now();
    // The method's preparation (a radiosity solution, the irradiance cache's
    // pretrace) runs on the same threads as the render (`--threads`).
    if let Err(e) = pool.install(|| integrator.prepare(cancel)) {
        // A stop during the method's preparation (a radiosity solution) is a
        // stop, not a failure: its exit code says which.
        if luz_scene::interrupt::requested() {
            eprintln!("luz: {e}; no image written");
            return Ok(stop_code());
        }
        return Err(e);
    }
    // What the preparation made, written whole or not at all.
    let save = |f: &std::path::Path, bytes: Option<Vec<u8>>, what: &str| -> Result<(), String> {
        if let Some(bytes) = bytes {
            output::replace_whole(f, |tmp| {
                std::fs::write(tmp, &bytes)
                    .map_err(|e| format!("cannot write {}: {e}", tmp.display()))
            })?;
            if !args.quiet {
                eprintln!("luz: wrote {what} {}", f.display());
            }
        }
        Ok(())
    };
    if let Some(f) = &save_to {
        save(f, integrator.saved_state(), "the radiosity cache")?;
    }
    if let Some(f) = &photons_to {
        save(f, integrator.saved_photons(), "the photon map")?;
    }
    if let Some(line) = integrator.prepare_summary() {
        if !args.quiet && args.statistic_console {
            eprintln!("luz: {line}, in {:.3}s", t_prepare.elapsed().as_secs_f64());
        }
    }
    if let Some(sol) = integrator.radiosity_solution() {
        if !args.quiet && args.statistic_console && sol.links > 0 {
            let n = sol.patches.len() as f64;
            eprintln!(
                "luz: radiosity: {} patches, hierarchical: {} nodes, {} links ({:.0}x fewer than the {:.3e} pairs of patches), {} Gauss-Seidel sweeps to residual {:.2e}, in {:.3}s",
                sol.patches.len(),
                sol.hierarchy_nodes,
                sol.links,
                n * n / sol.links as f64,
                n * n,
                sol.residuals.len(),
                sol.residuals.last().copied().unwrap_or(0.0),
                t_prepare.elapsed().as_secs_f64()
            );
        } else if !args.quiet && args.statistic_console {
            let links: usize = sol.form_factors.iter().map(Vec::len).sum();
            eprintln!(
                "luz: radiosity: {} patches, {} form factors ({}; objects' reciprocity within {:.3} %), {} {} to residual {:.2e}, in {:.3}s",
                sol.patches.len(),
                links,
                match args.radiosity.form_factors {
                    luz_render::integrator::radiosity::FormFactors::RayCast =>
                        format!("{ff_rays} rays a patch"),
                    luz_render::integrator::radiosity::FormFactors::Hemicube => {
                        let r = luz_render::integrator::radiosity::hemicube_resolution(ff_rays);
                        format!("hemicube of {r} x {r}, {} cells", 3 * r * r)
                    }
                },
                100.0 * sol.reciprocity_error(),
                sol.residuals.len(),
                match args.radiosity.solver {
                    luz_render::integrator::radiosity::Solver::GaussSeidel => "Gauss-Seidel sweeps",
                    luz_render::integrator::radiosity::Solver::Southwell => "Southwell shots",
                    luz_render::integrator::radiosity::Solver::Hierarchical => "sweeps",
                },
                sol.residuals.last().copied().unwrap_or(0.0),
                t_prepare.elapsed().as_secs_f64()
            );
        }
        if solution_view {
            let film = |pixels| view_film(args, pixels);
            let enc = output::Encoding::plain(output::GammaRule::for_scene(&scene.settings));
            if args.view == "form-factors" {
                let at = args.pixel.expect("checked");
                let (pixels, note) =
                    sol.form_factor_picture(&scene, args.width, args.height, at)?;
                output::write(&output, format, &film(pixels), &enc)?;
                if !args.quiet {
                    eprintln!("luz: --pixel {},{}: {note}", at.0, at.1);
                    eprintln!("luz: wrote {}", output.display());
                }
                return Ok(0);
            }
            let frames = sol.step_pictures(&scene, args.width, args.height);
            let digits = frames.len().to_string().len();
            let stem = output
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let ext = output
                .extension()
                .map(|e| e.to_string_lossy().into_owned())
                .unwrap_or_default();
            for (k, (shots, pixels)) in frames.into_iter().enumerate() {
                let path = output.with_file_name(format!("{stem}-step{:0digits$}.{ext}", k + 1));
                output::write(&path, format, &film(pixels), &enc)?;
                if !args.quiet {
                    eprintln!(
                        "luz: wrote {} (the solution after {shots} Southwell shot(s), with the ambient term)",
                        path.display()
                    );
                }
            }
            return Ok(0);
        }
        if ply {
            output::replace_whole(&output, |tmp| {
                let bytes = if args.ply_binary {
                    sol.to_binary_ply()
                } else {
                    sol.to_ply()
                };
                std::fs::write(tmp, bytes)
                    .map_err(|e| format!("cannot write {}: {e}", tmp.display()))
            })?;
            if !args.quiet {
                eprintln!("luz: wrote {} (the solved patch mesh)", output.display());
            }
            return Ok(0);
        }
    }

    let spp = args.spp.unwrap_or(if progressive { 64 } else { 1 }).max(1);
    let total = if progressive {
        (args.width as u64) * (args.height as u64) * u64::from(spp)
    } else {
        (args.width as u64) * (args.height as u64)
    };
    let bar = if args.quiet || !args.render_console {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::with_draw_target(
            Some(total),
            indicatif::ProgressDrawTarget::stderr(),
        );
        let template = if progressive {
            "{spinner} rendering [{bar:40}] {percent:>3}% {msg} {elapsed_precise} ETA {eta}"
        } else {
            "{spinner} rendering [{bar:40}] {percent:>3}% {elapsed_precise} ETA {eta}"
        };
        b.set_style(
            indicatif::ProgressStyle::with_template(template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        b
    };
    let t2 = Instant::now();
    let mut aux_images = None;
    let checkpoint = checkpoint_path(&output);
    // `--resume` insists on a checkpoint; `+C` continues one when it is there.
    let resume = args.resume || (args.continue_trace && checkpoint.exists());
    if args.continue_trace && !resume && !args.quiet && args.warning_console {
        eprintln!(
            "luz: warning: +C: no checkpoint {} to continue; rendering from the start",
            checkpoint.display()
        );
    }
    let read_checkpoint = || {
        std::fs::read(&checkpoint).map_err(|e| {
            format!(
                "{}: cannot read the checkpoint {}: {e}",
                if args.resume { "--resume" } else { "+C" },
                checkpoint.display()
            )
        })
    };
    let film = if progressive {
        let prog = luz_render::progressive::ProgressiveSettings {
            width: args.width,
            height: args.height,
            spp,
            filter,
            noise: args.noise,
            aux: args.aux,
            fingerprint: fingerprint(scene_path, args, method.name, spp, filter_name),
            stop_after_passes: args.stop_after_passes,
        };
        let state = if resume {
            let bytes = read_checkpoint()?;
            luz_render::progressive::Accumulation::from_bytes(&bytes, &prog)
                .map_err(|e| format!("--resume: {}: {e}", checkpoint.display()))?
        } else {
            luz_render::progressive::Accumulation::new(&prog)
        };
        let pixels = u64::from(args.width) * u64::from(args.height);
        let progress = |done: u64, _total: u64| {
            bar.set_position(done);
            bar.set_message(format!("{} spp", done / pixels.max(1)));
        };
        // A checkpoint every minute as well, so that a killed render (not only an
        // interrupted one) keeps its work.
        let mut last_save = Instant::now();
        let mut save_failed = None;
        let mut after_pass = |st: &luz_render::progressive::Accumulation| {
            if last_save.elapsed().as_secs() >= 60 && !st.finished() {
                if let Err(e) = write_atomically(&checkpoint, &st.to_bytes()) {
                    save_failed = Some(e);
                }
                last_save = Instant::now();
            }
        };
        let (film, state) = pool.install(|| {
            luz_render::progressive::render_progressive(
                &scene,
                integrator.as_ref(),
                &prog,
                state,
                cancel,
                &progress,
                &mut after_pass,
            )
        });
        if let Some(e) = save_failed {
            eprintln!("luz: warning: {e}");
        }
        if film.complete {
            let _ = std::fs::remove_file(&checkpoint);
        } else {
            write_atomically(&checkpoint, &state.to_bytes())?;
        }
        aux_images = state.aux_images();
        film
    } else {
        let progress = |done: usize, _total: usize| {
            if done.is_multiple_of(256) {
                bar.set_position(done as u64);
            }
        };
        let print = fingerprint(
            scene_path,
            args,
            method.name,
            spp,
            &format!("{filter_name}|{settings:?}"),
        );
        let mut store = if resume {
            luz_render::render::TileStore::from_bytes(&read_checkpoint()?, print)
                .map_err(|e| format!("{}: {e}", checkpoint.display()))?
        } else {
            luz_render::render::TileStore::new(print)
        };
        let film = pool.install(|| {
            luz_render::render::render_resumable(
                &scene,
                &world,
                integrator.as_ref(),
                &settings,
                cancel,
                &progress,
                &mut store,
            )
        });
        if film.complete {
            let _ = std::fs::remove_file(&checkpoint);
        } else {
            write_atomically(&checkpoint, &store.to_bytes())?;
        }
        film
    };
    let render_time = t2.elapsed();
    bar.finish_and_clear();
    // An interrupted render leaves the output as it was: what it finished goes
    // beside it, as NAME.partial.EXT.
    let written = if film.complete {
        let _ = std::fs::remove_file(partial_path(&output));
        output.clone()
    } else {
        partial_path(&output)
    };
    if let Some(aux) = aux_images {
        for (name, pixels) in [
            ("albedo", aux.albedo),
            ("normal", aux.normal),
            ("depth", aux.depth),
        ] {
            let path = aux_path(&written, name);
            let f = luz_render::Film {
                width: film.width,
                height: film.height,
                pixels,
                complete: film.complete,
                stats: Default::default(),
            };
            output::write(
                &path,
                output::Format::Exr,
                &f,
                &output::Encoding::plain(output::GammaRule::Srgb),
            )?;
        }
    }

    if film.stats.dropped > 0 && !args.quiet && args.warning_console {
        let line = format!(
            "luz: warning: {} camera sample(s) had no finite radiance (NaN or infinity, from values like 1e400 or inf - inf in the scene) and were dropped to black\n",
            film.stats.dropped
        );
        streams::to_file(args, streams::Stream::Warning, &line);
        eprint!("{line}");
    }
    // Floating-point outputs hold what the film holds: say where it was clamped.
    let float_out = matches!(format, output::Format::Exr | output::Format::Hdr);
    let most = if bits == 16 { 65504.0 } else { f32::MAX };
    let clamped = if float_out {
        film.pixels
            .iter()
            .flatten()
            .filter(|c| c.abs() >= most)
            .count()
    } else {
        0
    };
    if clamped > 0 && !args.quiet && args.warning_console {
        let line = format!(
            "luz: warning: {clamped} pixel value(s) lie beyond the largest number {} holds ({most:e}) and were written as that number\n",
            output.display()
        );
        streams::to_file(args, streams::Stream::Warning, &line);
        eprint!("{line}");
    }
    if film.stats.trees_cut > 0 && !args.quiet && args.warning_console {
        let line = format!(
            "luz: warning: the ray trees of {} camera sample(s) grew past {} rays (or {} area-light shadow rays) and were cut there (max_trace_level {}, adc_bailout {})\n",
            film.stats.trees_cut,
            luz_render::integrator::RAY_TREE_LIMIT,
            luz_render::integrator::AREA_RAY_LIMIT,
            scene.settings.max_trace_level,
            scene.settings.adc_bailout
        );
        streams::to_file(args, streams::Stream::Warning, &line);
        eprint!("{line}");
    }
    let raw_view = view != View::Beauty;
    // +UA: the classic method's coverage per pixel, written as PNG's alpha.
    let alpha = if args.alpha
        && !progressive
        && matches!(format, output::Format::Png | output::Format::Bmp)
        && film.complete
    {
        Some(
            pool.install(|| {
                luz_render::alpha::alpha_image(&world, &scene, args.width, args.height)
            }),
        )
    } else {
        if args.alpha && !args.quiet && args.warning_console {
            eprintln!(
                "luz: warning: +UA: luz writes alpha for the classic method into PNG and BMP files only; {} has none",
                output.display()
            );
        }
        None
    };
    let mut film = film;
    mask_region(&mut film, &args.region);
    if args.output_to_file {
        output::write(
            &written,
            format,
            &film,
            &output::Encoding {
                gamma: if raw_view {
                    output::GammaRule::Srgb
                } else {
                    gamma
                },
                bits,
                alpha: alpha.as_deref(),
                compression: args.compression,
                grayscale: args.grayscale,
            },
        )?;
    }
    {
        use std::fmt::Write as _;
        let mut out = String::new();
        let s = &film.stats;
        let _ = writeln!(
            out,
            "luz: {} {} ({}x{}{})",
            if args.output_to_file {
                "wrote"
            } else {
                "rendered, without writing (-F),"
            },
            written.display(),
            film.width,
            film.height,
            match (film.complete, progressive) {
                (true, _) => String::new(),
                (false, false) => format!(
                    ", {}: unfinished tiles are black; {} is as it was; `+C` or `--resume` continues from {}",
                    luz_scene::interrupt::what_stopped(),
                    output.display(),
                    checkpoint.display()
                ),
                (false, true) => format!(
                    ", {}: the passes done so far; {} is as it was; `+C` or `--resume` continues from {}",
                    luz_scene::interrupt::what_stopped(),
                    output.display(),
                    checkpoint.display()
                ),
            }
        );
        let _ = writeln!(
            out,
            "  parse {:.3}s, build {:.3}s ({} objects), render {:.3}s on {} threads",
            parse_time.as_secs_f64(),
            build_time.as_secs_f64(),
            world.object_count(),
            render_time.as_secs_f64(),
            pool.current_num_threads()
        );
        let _ = writeln!(
            out,
            "  rays: {} camera, {} reflected, {} transmitted, {} shadow; {:.2} Mrays/s",
            s.camera,
            s.reflected,
            s.transmitted,
            s.shadow,
            s.total() as f64 / render_time.as_secs_f64().max(1e-9) / 1e6
        );
        let _ = writeln!(
            out,
            "  recursion stopped by: miss {}, matte surface {}, max_trace_level {}, adc_bailout {}",
            s.stops[0], s.stops[1], s.stops[2], s.stops[3]
        );
        if s.dropped > 0 || s.trees_cut > 0 {
            let _ = writeln!(
                out,
                "  samples dropped (not finite): {}; ray trees cut at {} rays: {}",
                s.dropped,
                luz_render::integrator::RAY_TREE_LIMIT,
                s.trees_cut
            );
        }
        if args.stats {
            let st = world.accel_stats();
            let rays = s.total().max(1) as f64;
            let _ = writeln!(
            out,
                "  accelerators: scene {} {} {} ({:.1} kB) over {} bounded objects ({} unbounded); {} meshes ({} instances), {} triangles, {} ({:.1} MB); built in {:.3}s",
                st.scene_accel,
                st.scene_nodes,
                if st.scene_accel == "grid" { "cells" } else { "nodes" },
                st.scene_bytes as f64 / 1e3,
                st.bounded,
                st.unbounded,
                st.meshes,
                st.mesh_instances,
                st.triangles,
                args.accel,
                st.mesh_bytes as f64 / 1e6,
                build_time.as_secs_f64()
            );
            let _ = writeln!(
                out,
                "  per ray: {:.2} nodes visited, {:.2} objects and triangles tested",
                s.nodes as f64 / rays,
                s.primitives as f64 / rays
            );
        }

        // The first line says what was written (the render stream), the rest are
        // statistics.
        let (wrote, stats) = out.split_once('\n').unwrap_or((&out, ""));
        let wrote = format!("{wrote}\n");
        streams::to_file(args, streams::Stream::Render, &wrote);
        streams::to_file(args, streams::Stream::Statistic, stats);
        if !args.quiet && args.render_console {
            eprint!("{wrote}");
        }
        if !args.quiet && args.statistic_console {
            eprint!("{stats}");
        }
    }
    // The summary: what the scene asked for that luz did not do.
    let missing: Vec<&luz_pov::Diagnostic> = parsed
        .diagnostics
        .iter()
        .filter(|d| d.is_missing_feature())
        .collect();
    if !missing.is_empty() {
        let line = format!(
            "luz: {} kind(s) of what this scene uses are not done by luz (warned above), so the image may differ from POV-Ray's; --strict refuses such scenes\n",
            missing.len()
        );
        streams::to_file(args, streams::Stream::Warning, &line);
        if !args.quiet && args.warning_console {
            eprint!("{line}");
        }
    }
    if !film.complete || cancel.load(Ordering::Relaxed) {
        return Ok(stop_code());
    }
    Ok(0)
}

/// A partial render (`+SR +ER +SC +EC`): the pixels outside the region black, as
/// POV-Ray 3.7 writes them. Values below 1 are fractions of the image, others
/// 1-based pixel numbers.
fn mask_region(film: &mut luz_render::Film, region: &[Option<f64>; 4]) {
    if region.iter().all(Option::is_none) {
        return;
    }
    let (w, h) = (film.width as f64, film.height as f64);
    // First and last rendered row or column, 0-based: a fraction's end is exclusive
    // (rows below ⌊0.6·48⌋ = 28), a pixel number's inclusive, as POV-Ray has them.
    let at = |v: Option<f64>, size: f64, default: f64, end: bool| -> f64 {
        match v {
            Some(x) if x > 0.0 && x < 1.0 => (x * size).floor() - if end { 1.0 } else { 0.0 },
            Some(x) => (x - 1.0).max(0.0),
            None => default,
        }
    };
    let (r0, r1) = (
        at(region[0], h, 0.0, false),
        at(region[1], h, h - 1.0, true),
    );
    let (c0, c1) = (
        at(region[2], w, 0.0, false),
        at(region[3], w, w - 1.0, true),
    );
    let width = film.width as usize;
    for (i, p) in film.pixels.iter_mut().enumerate() {
        let (x, y) = ((i % width) as f64, (i / width) as f64);
        if y < r0 || y > r1 || x < c0 || x > c1 {
            *p = [0.0; 3];
        }
    }
}

/// Where a progressive render keeps its checkpoint: beside the output.
/// `--ff-rays`, clamped (with a warning) to a count that ends: 2^20 rays a patch.
fn clamped_ff_rays(args: &RenderArgs) -> u32 {
    const MOST: u32 = 1 << 20;
    let asked = args.radiosity.rays;
    if asked > MOST && matches!(args.method.as_str(), "radiosity" | "hybrid") {
        eprintln!(
            "luz: warning: --ff-rays {asked} is more than luz casts; using {MOST} rays a patch"
        );
    }
    asked.min(MOST)
}

fn checkpoint_path(output: &std::path::Path) -> std::path::PathBuf {
    let mut s = output.as_os_str().to_owned();
    s.push(".luzckpt");
    s.into()
}

/// The exit code of a stopped run: 124 at the `--max-time` limit (as
/// `timeout` has it), 130 for a signal.
fn stop_code() -> i32 {
    if luz_scene::interrupt::by_time_limit() {
        124
    } else {
        130
    }
}

/// `out.png` → `out.partial.png`: where an interrupted render puts what it finished.
fn partial_path(output: &std::path::Path) -> std::path::PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    match output.extension() {
        Some(ext) => output.with_file_name(format!("{stem}.partial.{}", ext.to_string_lossy())),
        None => output.with_file_name(format!("{stem}.partial")),
    }
}

/// `out.exr` → `out.albedo.exr`.
fn aux_path(output: &std::path::Path, name: &str) -> std::path::PathBuf {
    let stem = output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    output.with_file_name(format!("{stem}.{name}.exr"))
}

/// Write a file through a temporary beside it, so that a failed write leaves the
/// previous file whole.
fn write_atomically(path: &std::path::Path, bytes: &[u8]) -> Result<(), String> {
    output::replace_whole(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| format!("cannot write {}: {e}", tmp.display()))
    })
}

/// A hash of everything that decides a progressive render's pixels: the scene
/// file's bytes and the settings (FNV-1a, 64 bits).
fn fingerprint(
    scene: &std::path::Path,
    a: &RenderArgs,
    method: &str,
    spp: u32,
    filter: &str,
) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(&std::fs::read(scene).unwrap_or_default());
    let settings = format!(
        "{method}|{}x{}|{spp}|{filter}|{}|{}|{:?}|{:?}|{}|{}|{}",
        a.width, a.height, a.max_depth, a.rr_depth, a.clamp, a.noise, a.aux, a.clock, a.refraction
    );
    eat(settings.as_bytes());
    h
}

/// A finished picture of a view computed outside the render driver (the
/// photon views, the radiosity solution's own pictures).
fn view_film(args: &RenderArgs, pixels: Vec<[f32; 3]>) -> luz_render::Film {
    luz_render::Film {
        width: args.width,
        height: args.height,
        pixels,
        complete: true,
        stats: Default::default(),
    }
}
