//! Every option of POV-Ray 3.7's command line and `.ini` files (the tables of its
//! `frontend/processrenderoptions.cpp`), each with what luz does with it:
//! honoured, accepted because luz already behaves as asked (or it only concerns
//! POV-Ray's display or its internal speed-ups), or refused with a warning that
//! names it and says what luz does instead. None is ignored silently.
//!
//! The same table makes `docs/povray-options.md` (`luz help options`) and is
//! walked by a test.

use crate::args::RenderArgs;

/// The type of an option's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// On/off (`+X` / `-X`; `Key=on|off|true|false|yes|no|1|0`).
    Bool,
    /// A whole number.
    Int,
    /// A number.
    Float,
    /// A file name or text.
    Text,
}

/// What luz does with an option.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// Done as POV-Ray does it.
    Honoured,
    /// Accepted: luz already behaves as asked, or it concerns only POV-Ray's
    /// display or internal speed-ups and the image is the same.
    Accepted,
    /// Not done: a warning says so (and what luz does instead).
    Refused,
}

/// One POV-Ray option.
#[derive(Clone, Copy, Debug)]
pub struct PovOption {
    /// The `.ini` key.
    pub ini: &'static str,
    /// Its command-line switches (without `+`/`-`), longest first.
    pub switches: &'static [&'static str],
    /// The value's type.
    pub kind: Kind,
    /// What luz does.
    pub support: Support,
    /// What luz does, in a sentence (the docs table and the warnings say it).
    pub luz: &'static str,
}

use Kind::*;
use Support::*;

const fn o(
    ini: &'static str,
    switches: &'static [&'static str],
    kind: Kind,
    support: Support,
    luz: &'static str,
) -> PovOption {
    PovOption {
        ini,
        switches,
        kind,
        support,
        luz,
    }
}

const SHELL: &str =
    "run by `sh -c` with POV-Ray's `%o %s %n %k %w %h` substitutions when --allow-shell is given; without it a render that asks for a command is refused before anything runs (POV-Ray's [Shellout Security])";
const SHELL_RETURN: &str =
    "POV-Ray's actions: i ignore, s skip, a skip all, q quit, u user abort, f fatal error, on failure (after - or !: on success)";
const DISPLAY_ONLY: &str = "concerns POV-Ray's preview window, which luz does not have";
const SPEED_ONLY: &str =
    "one of POV-Ray's internal speed-ups; luz's own accelerator (--accel) gives the same image";

/// POV-Ray 3.7's options, by `.ini` key.
pub const OPTIONS: &[PovOption] = &[
    o("All_Console", &["GA"], Bool, Honoured, "-GA hides warnings, debug text and statistics (errors still show)"),
    o("All_File", &[], Text, Honoured, "every message stream is also appended to the file (true: alltext.out)"),
    o("Antialias", &["A"], Bool, Honoured, "POV-Ray's adaptive antialiasing (method 1 or 2)"),
    o("Antialias_Depth", &["R"], Int, Honoured, "antialiasing depth"),
    o("Antialias_Gamma", &["AG"], Float, Refused, "luz compares samples with POV-Ray's default gamma, 2.5; other values are not used"),
    o("Antialias_Threshold", &["A0"], Float, Honoured, "antialiasing threshold (+A0.3)"),
    o("Append_File", &["GP"], Bool, Honoured, "the stream files are appended to instead of emptied"),
    o("Bits_Per_Color", &[], Int, Honoured, "8 bits per channel; 16 with +FN16 (PNG); EXR as 16-bit half (+FE16) or 32-bit float (default)"),
    o("Bits_Per_Colour", &[], Int, Honoured, "as Bits_Per_Color"),
    o("Bounding", &["MB", "B"], Bool, Accepted, SPEED_ONLY),
    o("Bounding_Method", &["BM"], Int, Accepted, SPEED_ONLY),
    o("Bounding_Threshold", &[], Int, Accepted, SPEED_ONLY),
    o("BSP_BaseAccessCost", &[], Float, Accepted, SPEED_ONLY),
    o("BSP_ChildAccessCost", &[], Float, Accepted, SPEED_ONLY),
    o("BSP_ISectCost", &[], Float, Accepted, SPEED_ONLY),
    o("BSP_MaxDepth", &[], Int, Accepted, SPEED_ONLY),
    o("BSP_MissChance", &[], Float, Accepted, SPEED_ONLY),
    o("Buffer_Output", &[], Bool, Accepted, "obsolete in POV-Ray 3.7 (it ignores it too)"),
    o("Buffer_Size", &[], Int, Accepted, "obsolete in POV-Ray 3.7 (it ignores it too)"),
    o("Clock", &["K"], Float, Honoured, "the value of `clock` for a still image"),
    o("Clockless_Animation", &["KLA"], Bool, Refused, "luz animates through `clock`; frames without a clock are not rendered as an animation"),
    o("Compression", &[], Int, Honoured, "EXR: ZIP from 1 on (none at 0); JPEG: the quality above 1 (95 otherwise); PNG at its default level"),
    o("Continue_Trace", &["C"], Bool, Honoured, "continues an interrupted render from the checkpoint beside its output (FILE.luzckpt), as --resume does, for every method; the result has the same bytes as an uninterrupted render. Without a checkpoint the render starts from the beginning, as POV-Ray's does without a partial image"),
    o("Create_Continue_Trace_Log", &["CC"], Bool, Refused, "luz keeps no continue-trace log; path renders keep a checkpoint (FILE.luzckpt)"),
    o("Create_Histogram", &[], Bool, Accepted, "obsolete in POV-Ray 3.7; luz's --view cost shows where render time goes"),
    o("Create_Ini", &["GI"], Text, Refused, "luz does not write .ini files"),
    o("Cyclic_Animation", &["KC"], Bool, Honoured, "the last frame stops one step short of the final clock, as POV-Ray does"),
    o("Debug_Console", &["GD"], Bool, Honoured, "-GD hides #debug text"),
    o("Debug_File", &[], Text, Honoured, "the stream is also appended to the file (true: debug.out; +GDfile too)"),
    o("Declare", &[], Text, Honoured, "Declare=NAME=VALUE declares a float (or a string in quotes) before the scene is read"),
    o("Display", &["D"], Bool, Refused, "luz has no preview window; the image goes to the output file (-D is what luz does)"),
    o("Display_Gamma", &[], Text, Accepted, DISPLAY_ONLY),
    o("Dither", &["TH"], Bool, Refused, "luz writes without dithering"),
    o("Dither_Method", &[], Text, Refused, "luz writes without dithering"),
    o("Draw_Vistas", &["UD"], Bool, Accepted, DISPLAY_ONLY),
    o("End_Column", &["EC"], Float, Honoured, "partial render: last column (a fraction of the width below 1)"),
    o("End_Row", &["ER"], Float, Honoured, "partial render: last row (a fraction of the height below 1)"),
    o("Fatal_Console", &["GF"], Bool, Accepted, "luz always prints errors"),
    o("Fatal_Error_Command", &[], Text, Honoured, SHELL),
    o("Fatal_Error_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Fatal_File", &[], Text, Honoured, "the stream is also appended to the file (true: fatal.out; +GFfile too)"),
    o("Field_Render", &["UF"], Bool, Refused, "luz renders whole frames, not interlaced fields"),
    o("File_Gamma", &[], Text, Refused, "luz encodes 8-bit files by POV-Ray's rules for the scene (sRGB for 3.7 scenes); EXR and HDR are linear"),
    o("Final_Clock", &["KF"], Float, Honoured, "the clock of the last frame"),
    o("Final_Frame", &["KFF"], Int, Honoured, "the last frame of an animation; frames are written as NAME01.png ..."),
    o("Frame_Step", &["STP"], Int, Honoured, "render every n-th frame"),
    o("Grayscale_Output", &[], Bool, Honoured, "grey as POV-Ray weighs it (0.297 R + 0.589 G + 0.114 B): PNG as 16-bit grey (grey and alpha with +UA), PPM as 8-bit PGM; other types refused, as POV-Ray refuses them"),
    o("Height", &["H"], Int, Honoured, "image height"),
    o("High_Reproducibility", &["HR"], Bool, Accepted, "luz's output is always the same on any thread count"),
    o("Histogram_Grid_Size", &[], Text, Accepted, "obsolete in POV-Ray 3.7"),
    o("Histogram_Name", &[], Text, Accepted, "obsolete in POV-Ray 3.7"),
    o("Histogram_Type", &[], Text, Accepted, "obsolete in POV-Ray 3.7"),
    o("Include_Header", &["HI"], Text, Honoured, "a file #included before the scene's first line"),
    o("Include_Ini", &[], Text, Honoured, "reads another .ini file (with an optional [section])"),
    o("Initial_Clock", &["KI"], Float, Honoured, "the clock of the first frame"),
    o("Initial_Frame", &["KFI"], Int, Honoured, "the first frame of an animation"),
    o("Input_File_Name", &["I"], Text, Honoured, "the scene"),
    o("Jitter", &["J"], Bool, Honoured, "jitter of antialiasing samples"),
    o("Jitter_Amount", &[], Float, Honoured, "jitter amount (+J0.5)"),
    o("Library_Path", &["L"], Text, Honoured, "a folder searched for #include files, image files and .ini files"),
    o("Light_Buffer", &["UL"], Bool, Accepted, SPEED_ONLY),
    o("Max_Image_Buffer_Memory", &["MI"], Int, Accepted, "luz keeps the image in memory"),
    o("Odd_Field", &["UO"], Bool, Refused, "luz renders whole frames, not interlaced fields"),
    o("Output_Alpha", &["UA"], Bool, Honoured, "PNG with alpha (8 or 16 bits) for the classic method: transparent where camera rays reach a transparent background, colour not premultiplied"),
    o("Output_File_Name", &["O"], Text, Honoured, "the output file (a folder takes the scene's name)"),
    o("Output_File_Type", &[], Text, Honoured, "N png, E exr, P ppm (pgm with g, as +FPg); T, C tga, H hdr, J jpeg, B bmp through the image crate; S (the system's own type) png"),
    o("Output_To_File", &["F"], Bool, Honoured, "-F renders without writing a file; +Fx picks the type"),
    o("Palette", &[], Text, Accepted, DISPLAY_ONLY),
    o("Pause_When_Done", &["P"], Bool, Refused, "luz returns when the image is written"),
    o("Post_Frame_Command", &[], Text, Honoured, SHELL),
    o("Post_Frame_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Post_Scene_Command", &[], Text, Honoured, SHELL),
    o("Post_Scene_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Pre_Frame_Command", &[], Text, Honoured, SHELL),
    o("Pre_Frame_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Pre_Scene_Command", &[], Text, Honoured, SHELL),
    o("Pre_Scene_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Preview_End_Size", &["EP"], Int, Accepted, DISPLAY_ONLY),
    o("Preview_Start_Size", &["SP"], Int, Accepted, DISPLAY_ONLY),
    o("Quality", &["Q"], Int, Honoured, "the classic method at POV-Ray's levels: 0-1 pigment colours only, 2-3 no shadows, 4 area lights as points, 5 no transmitted rays, 6-7 no reflection or normal perturbation, 8 and above everything (luz has no media or radiosity yet)"),
    o("Radiosity_File_Name", &["RF"], Text, Honoured, "the radiosity cache file for +RFI/+RFO (default: the scene's name with .rca; luz's own format, not POV-Ray's)"),
    o("Radiosity_From_File", &["RFI"], Bool, Honoured, "start the radiosity pretrace from the cache file (one made with the same radiosity settings; another is refused with a warning)"),
    o("Radiosity_To_File", &["RFO"], Bool, Honoured, "write the radiosity cache to the file after the pretrace (written whole or not at all, under the folders the render may write to)"),
    o("Radiosity_Vain_Pretrace", &["RVP"], Bool, Accepted, "luz shows no preview of the pretrace, so the image is the same either way"),
    o("Real_Time_Raytracing", &["RTR"], Bool, Refused, "luz renders each frame to a file"),
    o("Remove_Bounds", &["UR"], Bool, Accepted, SPEED_ONLY),
    o("Render_Block_Size", &["BS"], Int, Accepted, "luz renders in tiles of its own; the image is the same"),
    o("Render_Block_Step", &["RS"], Int, Accepted, "luz renders in tiles of its own; the image is the same"),
    o("Render_Console", &["GR"], Bool, Honoured, "-GR hides the progress bar"),
    o("Render_File", &[], Text, Honoured, "the stream is also appended to the file (true: render.out; +GRfile too)"),
    o("Render_Pattern", &["RP"], Int, Accepted, "luz renders in tiles of its own; the image is the same"),
    o("Sampling_Method", &["AM"], Int, Honoured, "antialiasing method 1 or 2"),
    o("Split_Unions", &["SU"], Bool, Accepted, SPEED_ONLY),
    o("Start_Column", &["SC"], Float, Honoured, "partial render: first column (a fraction of the width below 1)"),
    o("Start_Row", &["SR"], Float, Honoured, "partial render: first row (a fraction of the height below 1)"),
    o("Statistic_Console", &["GS"], Bool, Honoured, "-GS hides the statistics"),
    o("Statistic_File", &[], Text, Honoured, "the stream is also appended to the file (true: stats.out; +GSfile too)"),
    o("Subset_End_Frame", &["EF0", "EF"], Float, Honoured, "the last frame to render (a fraction of the animation below 1)"),
    o("Subset_Start_Frame", &["SF0", "SF"], Float, Honoured, "the first frame to render (a fraction of the animation below 1)"),
    o("Test_Abort", &["X"], Bool, Accepted, "luz always stops cleanly on Ctrl-C, writing what it has"),
    o("Test_Abort_Count", &[], Int, Accepted, "luz always stops cleanly on Ctrl-C, writing what it has"),
    o("User_Abort_Command", &[], Text, Honoured, SHELL),
    o("User_Abort_Return", &[], Text, Honoured, SHELL_RETURN),
    o("Verbose", &["V"], Bool, Accepted, "luz prints its statistics unless -GS or --quiet"),
    o("Version", &["MV"], Float, Honoured, "the language version the scene starts in"),
    o("Video_Mode", &[], Text, Accepted, DISPLAY_ONLY),
    o("Vista_Buffer", &["UV"], Bool, Accepted, SPEED_ONLY),
    o("Warning_Console", &["GW"], Bool, Honoured, "-GW hides warnings"),
    o("Warning_File", &[], Text, Honoured, "the stream is also appended to the file (true: warning.out; +GWfile too)"),
    o("Warning_Level", &["WL"], Int, Accepted, "luz prints every warning (each kind once)"),
    o("Width", &["W"], Int, Honoured, "image width"),
    o("Work_Threads", &["WT"], Int, Honoured, "worker threads"),
];

impl Support {
    /// The word the docs use.
    pub fn name(self) -> &'static str {
        match self {
            Honoured => "honoured",
            Accepted => "accepted",
            Refused => "refused",
        }
    }
}

impl PovOption {
    /// Its switches as typed (`+KFF`, `+A`: the table's `A0` and `SF0` without their 0).
    pub fn typed_switches(&self) -> Vec<String> {
        self.switches
            .iter()
            .map(|s| format!("+{}", s.trim_end_matches('0')))
            .collect()
    }
}

/// The option of an `.ini` key (case-insensitive).
pub fn by_ini(key: &str) -> Option<&'static PovOption> {
    OPTIONS.iter().find(|o| o.ini.eq_ignore_ascii_case(key))
}

/// The option of a switch body such as `KFF10` or `A0.3`, with the value part:
/// the longest switch that starts it, as POV-Ray's table order gives it.
pub fn by_switch(body: &str) -> Option<(&'static PovOption, &str)> {
    let upper = body.to_ascii_uppercase();
    let mut best: Option<(&'static PovOption, usize)> = None;
    for o in OPTIONS {
        for s in o.switches {
            let matches = upper.starts_with(s);
            // `A0.3` is the threshold, `A` alone is on/off; `+F` followed by a
            // letter is the file type.
            if matches && best.is_none_or(|(_, n)| s.len() > n) {
                best = Some((o, s.len()));
            }
        }
    }
    let (o, n) = best?;
    // `+A0.3`: the switch `A0` keeps its `0` as part of the value.
    let n = if o.ini == "Antialias_Threshold"
        || o.ini.starts_with("Subset_") && body[n - 1..].starts_with('0')
    {
        n - 1
    } else {
        n
    };
    Some((o, &body[n..]))
}

/// True/false of an `.ini` value.
pub fn truth(v: &str) -> Option<bool> {
    match v.trim().to_ascii_lowercase().as_str() {
        "on" | "true" | "yes" | "1" => Some(true),
        "off" | "false" | "no" | "0" => Some(false),
        _ => None,
    }
}

fn number<T: std::str::FromStr>(o: &PovOption, v: &str) -> Result<T, String> {
    v.trim()
        .parse()
        .map_err(|_| format!("{}: `{v}` is not a valid number", o.ini))
}

/// The warning for a refused option.
fn refusal(o: &PovOption, how: &str) -> String {
    format!("POV-Ray's {} ({how}) is not done: {}", o.ini, o.luz)
}

/// Apply option `o`: `on` is the switch's sign (`None` from an `.ini` file),
/// `value` the text after the switch or the `=`. Refused options add a warning.
pub fn apply(
    r: &mut RenderArgs,
    o: &PovOption,
    on: Option<bool>,
    value: &str,
    how: &str,
) -> Result<(), String> {
    let value = value.trim();
    // The switch sign, or the .ini value, as on/off.
    let flag = || -> Result<bool, String> {
        match on {
            Some(b) => Ok(b),
            None => truth(value).ok_or_else(|| format!("{}: `{value}` is not on or off", o.ini)),
        }
    };
    let has_value = !value.is_empty();
    let warn = |r: &mut RenderArgs| r.warnings.push(refusal(o, how));
    if o.ini.ends_with("_Console") && on == Some(true) && has_value {
        // `+GDfile`: the stream on the console and in a file.
        set_stream_file(r, &o.ini.replace("_Console", "_File"), value);
        return Ok(());
    }
    match o.ini {
        "All_Console" => {
            let b = flag()?;
            r.debug_console = b;
            r.warning_console = b;
            r.statistic_console = b;
            r.render_console = b;
        }
        "Debug_Console" => r.debug_console = flag()?,
        "Warning_Console" => r.warning_console = flag()?,
        "Statistic_Console" => r.statistic_console = flag()?,
        "Render_Console" => r.render_console = flag()?,
        "Antialias" if on == Some(true) && has_value => r.antialias = Some(number(o, value)?),
        "Antialias" => {
            if flag()? {
                r.antialias.get_or_insert(0.3);
            } else {
                r.antialias = None;
            }
        }
        "Antialias_Threshold" => {
            if on == Some(false) {
                r.antialias = None;
            } else {
                r.antialias = Some(number(o, value)?);
            }
        }
        "Antialias_Depth" => r.aa_depth = number(o, value)?,
        "Sampling_Method" => r.aa_method = number(o, value)?,
        "Antialias_Gamma" => {
            if has_value && (number::<f64>(o, value)? - 2.5).abs() > 1e-9 {
                warn(r);
            }
        }
        "Jitter" => {
            r.jitter = if !flag()? {
                0.0
            } else if has_value && on.is_some() {
                number(o, value)?
            } else {
                1.0
            }
        }
        "Jitter_Amount" => r.jitter = number(o, value)?,
        "Width" => r.width = number(o, value)?,
        "Height" => r.height = number(o, value)?,
        "Work_Threads" => r.threads = number(o, value)?,
        "Input_File_Name" => r.scene = Some(value.into()),
        "Output_File_Name" => {
            if on != Some(false) && has_value {
                r.output = Some(value.into());
            }
        }
        "Library_Path" => r.include_paths.push(value.into()),
        "Clock" => r.clock = number(o, value)?,
        "Initial_Frame" => r.anim.initial_frame = Some(number(o, value)?),
        "Final_Frame" => r.anim.final_frame = Some(number(o, value)?),
        "Initial_Clock" => r.anim.initial_clock = number(o, value)?,
        "Final_Clock" => r.anim.final_clock = number(o, value)?,
        "Subset_Start_Frame" => r.anim.subset_start = Some(number(o, value)?),
        "Subset_End_Frame" => r.anim.subset_end = Some(number(o, value)?),
        "Cyclic_Animation" => r.anim.cyclic = flag()?,
        "Frame_Step" => {
            let n: i64 = number(o, value)?;
            if n < 1 {
                return Err(format!("{}: the frame step must be at least 1", o.ini));
            }
            r.anim.frame_step = n;
        }
        "Start_Row" => r.region[0] = Some(number(o, value)?),
        "End_Row" => r.region[1] = Some(number(o, value)?),
        "Start_Column" => r.region[2] = Some(number(o, value)?),
        "End_Column" => r.region[3] = Some(number(o, value)?),
        "Declare" => {
            let Some((name, v)) = value.split_once('=') else {
                return Err(format!("Declare={value}: give NAME=VALUE"));
            };
            let name = name.trim();
            let starts_well = name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
            if !starts_well || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!("Declare={value}: `{name}` is not an identifier"));
            }
            let v = v.trim();
            let d = if let Some(s) = v.strip_prefix('"') {
                luz_pov::Declared::Str(s.trim_end_matches('"').to_string())
            } else {
                luz_pov::Declared::Float(v.parse().map_err(|_| {
                    format!("Declare={value}: `{v}` is not a number (put a string in quotes)")
                })?)
            };
            r.declares.push((name.to_string(), d));
        }
        "Version" => r.version = Some(number(o, value)?),
        "Output_Alpha" => r.alpha = flag()?,
        "Radiosity_File_Name" => r.radiosity_file = Some(value.into()),
        "Radiosity_From_File" => r.radiosity_from_file = flag()?,
        "Radiosity_To_File" => r.radiosity_to_file = flag()?,
        "Grayscale_Output" => r.grayscale = flag()?,
        "Continue_Trace" => r.continue_trace = flag()?,
        "Include_Header" => r.include_header = Some(value.to_string()),
        "Compression" => r.compression = number::<i64>(o, value)?.clamp(0, 100) as u32,
        "Output_To_File" => {
            // `+F` alone or with a type; `-F` writes nothing.
            let b = flag()?;
            r.output_to_file = b;
            if b && has_value && on.is_some() {
                set_file_type(r, value, how)?;
            }
        }
        "Output_File_Type" => set_file_type(r, value, how)?,
        "Bits_Per_Color" | "Bits_Per_Colour" => {
            let b: u32 = number(o, value)?;
            r.bits = Some(b);
        }
        "Include_Ini" => crate::args::read_ini_spec(r, value)?,
        "Quality" => r.quality = number::<i64>(o, value)?.clamp(0, 11) as u8,
        "Debug_File" | "Warning_File" | "Statistic_File" | "Render_File" | "Fatal_File"
        | "All_File" => set_stream_file(r, o.ini, value),
        "Append_File" => r.append_files = flag()?,
        k if crate::shellout::Event::of_key(k).is_some() => {
            let (e, is_command) = crate::shellout::Event::of_key(k).expect("checked");
            if is_command {
                r.hooks.set_command(e, value, how);
            } else {
                r.hooks.set_return(e, value)?;
            }
        }
        "Display" => {
            if flag().unwrap_or(true) {
                warn(r);
            }
        }
        _ => match o.support {
            Refused => {
                // On/off options are refused only when switched on.
                let asked = match o.kind {
                    Bool => flag().unwrap_or(true),
                    _ => true,
                };
                if asked {
                    warn(r);
                }
            }
            Accepted | Honoured => {}
        },
    }
    Ok(())
}

/// `Debug_File=name` (or `true` for POV-Ray's default name, `false` for none), and
/// `All_File` for every stream.
fn set_stream_file(r: &mut RenderArgs, ini: &str, value: &str) {
    use crate::streams::{stream_of, DEFAULT_NAMES};
    let file = |default: &str| match truth(value) {
        Some(true) => Some(std::path::PathBuf::from(default)),
        Some(false) => None,
        None => Some(std::path::PathBuf::from(value)),
    };
    match stream_of(ini) {
        Some(k) => r.stream_files[k] = file(DEFAULT_NAMES[k]),
        None => {
            let f = file("alltext.out");
            for slot in &mut r.stream_files {
                *slot = f.clone();
            }
        }
    }
}

/// `+FN16`, `+FE`, `Output_File_Type=T`, ...: the output type and its bits.
fn set_file_type(r: &mut RenderArgs, value: &str, how: &str) -> Result<(), String> {
    let mut chars = value.chars();
    let Some(t) = chars.next() else {
        return Ok(());
    };
    let rest: String = chars.collect();
    let t = t.to_ascii_uppercase();
    match t {
        'N' | 'E' | 'P' | 'T' | 'C' | 'H' | 'J' => r.file_type = Some(t),
        'S' => r.file_type = Some('N'),
        'B' => r.file_type = Some('B'),
        other => {
            return Err(format!(
                "{how}: unknown output file type `{other}` (N, E, P, T, C, H, J, B)"
            ))
        }
    }
    if !rest.is_empty() {
        if rest.eq_ignore_ascii_case("g") {
            r.grayscale = true;
        } else {
            r.bits = Some(
                rest.parse()
                    .map_err(|_| format!("{how}: `{rest}` is not a number of bits"))?,
            );
        }
    }
    Ok(())
}

/// The Markdown table of every option and what luz does (docs/povray-options.md).
pub fn markdown() -> String {
    let mut s = String::from(
        "# POV-Ray 3.7's options in luz\n\n\
         Every option of POV-Ray 3.7's command line and `.ini` files, with what luz does with it.\n\
         *honoured*: done as POV-Ray does it. *accepted*: luz already behaves as asked, or the option\n\
         only concerns POV-Ray's display or internal speed-ups and the image is the same.\n\
         *refused*: not done; luz prints a warning naming the option and saying what it does instead\n\
         (`--strict` makes that an error). Made by `luz help options`; a test walks this table.\n\n\
         | .ini key | switch | luz | what luz does |\n|---|---|---|---|\n",
    );
    for o in OPTIONS {
        let sw: Vec<String> = o
            .typed_switches()
            .iter()
            .map(|s| format!("`{s}`"))
            .collect();
        let (sw, sup) = (sw.join(" "), o.support.name());
        s.push_str(&format!("| `{}` | {} | {} | {} |\n", o.ini, sw, sup, o.luz));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::parse_render_args;

    /// A value of the option's type, for `Key=VALUE` and `+SWITCHVALUE`.
    fn sample(o: &PovOption) -> &'static str {
        match o.ini {
            "Declare" => "N=1",
            "Output_File_Type" => "N",
            "Include_Ini" => "",
            "Dither_Method" => "B2",
            k if k.ends_with("_Return") => "-q",
            _ => match o.kind {
                Bool => "on",
                Int => "2",
                Float => "0.5",
                Text => "x.txt",
            },
        }
    }

    fn parse(words: &[&str]) -> Result<RenderArgs, String> {
        parse_render_args(&words.iter().map(|w| w.to_string()).collect::<Vec<_>>())
    }

    /// Every option of the table, as an .ini key on the command line and as each of
    /// its switches: known to luz, and warned about exactly when it is refused.
    #[test]
    fn every_povray_option_is_honoured_accepted_or_refused_with_a_warning() {
        let mut seen = std::collections::HashSet::new();
        for o in OPTIONS {
            assert!(seen.insert(o.ini.to_ascii_lowercase()), "{} twice", o.ini);
            if o.ini == "Include_Ini" {
                continue;
            }
            let kv = format!("{}={}", o.ini, sample(o));
            let r = parse(&["s.pov", &kv]).unwrap_or_else(|e| panic!("{kv}: {e}"));
            let warned = r.warnings.iter().any(|w| w.contains(o.ini));
            assert_eq!(
                warned,
                o.support == Refused,
                "{kv}: warnings {:?}",
                r.warnings
            );
            if o.support != Refused {
                assert!(r.warnings.is_empty(), "{kv}: {:?}", r.warnings);
            }
            for sw in o.switches {
                let value = match o.kind {
                    Bool => "",
                    _ => sample(o),
                };
                // `A0` and `SF0` carry the value's leading zero.
                let text = format!("+{}{}", sw.trim_end_matches('0'), value);
                let r = parse(&["s.pov", &text]).unwrap_or_else(|e| panic!("{text}: {e}"));
                let (found, _) = by_switch(&text[1..]).expect("a switch");
                assert_eq!(found.ini, o.ini, "{text} is read as {}", found.ini);
                let warned = !r.warnings.is_empty();
                assert_eq!(warned, o.support == Refused, "{text}: {:?}", r.warnings);
                if o.kind == Bool {
                    // Switched off, nothing is refused.
                    let off = format!("-{sw}");
                    let r = parse(&["s.pov", &off]).unwrap_or_else(|e| panic!("{off}: {e}"));
                    assert!(r.warnings.is_empty(), "{off}: {:?}", r.warnings);
                }
            }
        }
        // A key POV-Ray does not have is an error, not silence.
        assert!(parse(&["s.pov", "+ZZ9"]).is_err());
    }

    #[test]
    fn switches_set_what_povray_sets() {
        let r = parse(&[
            "s.pov", "+KFI2", "+KFF12", "+KI0.5", "+KF2", "+KC", "+SF0.5", "+EF9", "+STP2",
        ])
        .unwrap();
        let a = &r.anim;
        assert_eq!(
            (a.initial_frame, a.final_frame, a.cyclic, a.frame_step),
            (Some(2), Some(12), true, 2)
        );
        assert_eq!(
            (a.initial_clock, a.final_clock, a.subset_start, a.subset_end),
            (0.5, 2.0, Some(0.5), Some(9.0))
        );
        let r = parse(&[
            "s.pov", "+A0.2", "+AM2", "+R4", "+J0.5", "+W10", "+H20", "+WT3", "-F",
        ])
        .unwrap();
        assert_eq!(
            (r.antialias, r.aa_method, r.aa_depth, r.jitter),
            (Some(0.2), 2, 4, 0.5)
        );
        assert_eq!(
            (r.width, r.height, r.threads, r.output_to_file),
            (10, 20, 3, false)
        );
        let r = parse(&[
            "s.pov",
            "+FN16",
            "+SR0.25",
            "+EC40",
            "Declare=S=\"a b\"",
            "Declare=N=2.5",
            "+MV3.5",
        ])
        .unwrap();
        assert_eq!(
            (r.file_type, r.bits, r.version),
            (Some('N'), Some(16), Some(3.5))
        );
        assert_eq!(r.region, [Some(0.25), None, None, Some(40.0)]);
        assert_eq!(r.declares.len(), 2);
        let r = parse(&["s.pov", "-GA"]).unwrap();
        assert!(
            !r.debug_console && !r.warning_console && !r.statistic_console && !r.render_console
        );
        let r = parse(&["s.pov", "+GAmessages.txt", "+GWwarn.txt"]).unwrap();
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        assert_eq!(
            r.stream_files[0].as_deref(),
            Some(std::path::Path::new("messages.txt"))
        );
        assert_eq!(
            r.stream_files[4].as_deref(),
            Some(std::path::Path::new("warn.txt"))
        );
        assert!(parse(&["s.pov", "Declare=1x=2"]).is_err());
        assert!(parse(&["s.pov", "+Q9"]).unwrap().warnings.is_empty());
    }

    /// docs/povray-options.md is this table (made by `luz help options`).
    #[test]
    fn the_docs_table_is_current() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/povray-options.md");
        let text = std::fs::read_to_string(&path).expect("docs/povray-options.md");
        assert!(
            text == markdown(),
            "docs/povray-options.md is stale: run `luz help options > docs/povray-options.md`"
        );
    }
}
