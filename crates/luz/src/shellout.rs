//! POV-Ray's shell-out hooks (`Pre_Scene_Command`, `Pre_Frame_Command`,
//! `Post_Frame_Command`, `Post_Scene_Command`, `User_Abort_Command`,
//! `Fatal_Error_Command`, each with its `*_Return` action), run only with
//! `--allow-shell`, as POV-Ray's `[Shellout Security]` runs them only when
//! allowed. Without it a scene or `.ini` file that asks for a command is refused
//! before anything runs.
//!
//! A command is run by `sh -c` after POV-Ray's substitutions: `%o` the output
//! file, `%s` the scene's name without folder or extension, `%n` the frame
//! number, `%k` the clock (six decimals), `%w` and `%h` the image size, `%%` a
//! percent sign. The return action is one letter, `i` ignore, `s` skip (the scene
//! or this frame), `a` skip all (remaining frames), `q` quit, `u` user abort,
//! `f` fatal error; it is taken when the command fails (non-zero exit), or when it
//! succeeds if the letter has a `-` or `!` before it.

use std::path::Path;

/// When a hook runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    PreScene,
    PreFrame,
    PostFrame,
    PostScene,
    UserAbort,
    FatalError,
}

impl Event {
    pub const ALL: [Event; 6] = [
        Event::PreScene,
        Event::PreFrame,
        Event::PostFrame,
        Event::PostScene,
        Event::UserAbort,
        Event::FatalError,
    ];

    /// The `.ini` key of the command (`Pre_Scene_Command`); the return's key
    /// ends in `_Return` instead.
    pub fn key(self) -> &'static str {
        match self {
            Event::PreScene => "Pre_Scene_Command",
            Event::PreFrame => "Pre_Frame_Command",
            Event::PostFrame => "Post_Frame_Command",
            Event::PostScene => "Post_Scene_Command",
            Event::UserAbort => "User_Abort_Command",
            Event::FatalError => "Fatal_Error_Command",
        }
    }

    fn index(self) -> usize {
        Event::ALL.iter().position(|&e| e == self).expect("listed")
    }

    /// The event of an `.ini` key (`Pre_Frame_Command` or `Pre_Frame_Return`) and
    /// whether it is the command (else the return action).
    pub fn of_key(key: &str) -> Option<(Event, bool)> {
        Event::ALL.into_iter().find_map(|e| {
            let cmd = e.key();
            let ret = cmd.replace("_Command", "_Return");
            if key.eq_ignore_ascii_case(cmd) {
                Some((e, true))
            } else if key.eq_ignore_ascii_case(&ret) {
                Some((e, false))
            } else {
                None
            }
        })
    }
}

/// What a hook's result asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Go on.
    Continue,
    /// Skip this frame (a pre-frame hook) or the whole scene (a pre-scene hook).
    Skip,
    /// Skip every remaining frame.
    SkipAll,
    /// Stop now, exit 0.
    Quit,
    /// Stop as a user abort does (exit 130).
    Abort,
    /// Stop as a fatal error does (exit 1).
    Fatal,
}

/// The hooks of a render: each event's command (with where it was given) and
/// return action.
#[derive(Clone, Debug, Default)]
pub struct Hooks {
    commands: [Option<(String, String)>; 6],
    returns: [String; 6],
}

/// What the substitutions need.
pub struct Subst<'a> {
    pub scene: &'a Path,
    pub output: &'a Path,
    pub frame: i64,
    pub clock: f64,
    pub width: u32,
    pub height: u32,
}

impl Hooks {
    /// Set a command (an empty one clears it, as POV-Ray's sample .ini files do);
    /// `how` says where it was given, for the refusal.
    pub fn set_command(&mut self, e: Event, command: &str, how: &str) {
        let c = command.trim();
        self.commands[e.index()] = (!c.is_empty()).then(|| (c.to_string(), how.to_string()));
    }

    /// Set a return action (checked: one of `i s a q u f`, maybe after `-` or `!`).
    pub fn set_return(&mut self, e: Event, action: &str) -> Result<(), String> {
        let a = action.trim();
        let letter = a.trim_start_matches(['-', '!']);
        if !(a.is_empty()
            || letter.len() == 1 && "isaquf".contains(letter.to_ascii_lowercase().as_str()))
        {
            return Err(format!(
                "{}: `{a}` is not a return action (i, s, a, q, u or f, maybe after - or !)",
                e.key().replace("_Command", "_Return")
            ));
        }
        self.returns[e.index()] = a.to_string();
        Ok(())
    }

    /// The commands asked for, with where each was given.
    pub fn asked(&self) -> impl Iterator<Item = (Event, &str, &str)> {
        Event::ALL.into_iter().filter_map(|e| {
            self.commands[e.index()]
                .as_ref()
                .map(|(c, how)| (e, c.as_str(), how.as_str()))
        })
    }

    /// Why the hooks may not run without `--allow-shell`, if any is set.
    pub fn refusal(&self) -> Option<String> {
        let (e, c, how) = self.asked().next()?;
        Some(format!(
            "{} `{}` ({how}) is not run: shell commands are refused unless --allow-shell is given (POV-Ray's [Shellout Security] rule); no image written",
            e.key(),
            printable(c)
        ))
    }

    /// Run event `e`'s command, if there is one, and say what its result asks for.
    /// `quiet` keeps the command's line off the console.
    pub fn run(&self, e: Event, s: &Subst, quiet: bool) -> Outcome {
        let Some((cmd, _)) = &self.commands[e.index()] else {
            return Outcome::Continue;
        };
        let line = expand(cmd, s);
        if !quiet {
            eprintln!("luz: {}: {}", e.key(), printable(&line));
        }
        let ok = match std::process::Command::new("sh")
            .arg("-c")
            .arg(&line)
            .stdin(std::process::Stdio::null())
            .status()
        {
            Ok(st) => st.success(),
            Err(err) => {
                eprintln!("luz: {}: cannot start sh: {err}", e.key());
                false
            }
        };
        let ret = &self.returns[e.index()];
        let negate = ret.starts_with(['-', '!']);
        let letter = ret
            .trim_start_matches(['-', '!'])
            .chars()
            .next()
            .map_or('i', |c| c.to_ascii_lowercase());
        if ok != negate {
            return Outcome::Continue;
        }
        let outcome = match (letter, e) {
            ('q', _) => Outcome::Quit,
            ('u', _) => Outcome::Abort,
            ('f', _) => Outcome::Fatal,
            ('s', Event::PreScene | Event::PreFrame) => Outcome::Skip,
            ('a', Event::PreScene | Event::PreFrame) => Outcome::SkipAll,
            ('s' | 'a', Event::PostFrame) => Outcome::SkipAll,
            _ => Outcome::Continue,
        };
        if outcome != Outcome::Continue && !quiet {
            eprintln!(
                "luz: {} {} (return action `{ret}`): {}",
                e.key(),
                if ok { "succeeded" } else { "failed" },
                match outcome {
                    Outcome::Skip if e == Event::PreScene => "the scene is skipped",
                    Outcome::Skip => "this frame is skipped",
                    Outcome::SkipAll => "the remaining frames are skipped",
                    Outcome::Quit => "rendering stops",
                    Outcome::Abort => "stopping as a user abort",
                    Outcome::Fatal => "stopping as a fatal error",
                    Outcome::Continue => "",
                }
            );
        }
        outcome
    }
}

/// POV-Ray's `%` substitutions.
pub fn expand(cmd: &str, s: &Subst) -> String {
    let mut out = String::new();
    let mut chars = cmd.chars();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('%') => out.push('%'),
            Some('o') => out.push_str(&s.output.display().to_string()),
            Some('s') => out.push_str(
                &s.scene
                    .file_stem()
                    .map(|x| x.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            ),
            Some('n') => out.push_str(&s.frame.to_string()),
            Some('k') => out.push_str(&format!("{:.6}", s.clock)),
            Some('w') => out.push_str(&s.width.to_string()),
            Some('h') => out.push_str(&s.height.to_string()),
            Some(other) => {
                out.push('%');
                out.push(other);
            }
            None => out.push('%'),
        }
    }
    out
}

/// A command line as it may be printed: control characters escaped, as the
/// parser's messages escape them.
fn printable(s: &str) -> String {
    luz_pov::source::printable(s, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn subst() -> Subst<'static> {
        Subst {
            scene: Path::new("/x/scenes/demo.pov"),
            output: Path::new("out/demo03.png"),
            frame: 3,
            clock: 0.25,
            width: 320,
            height: 240,
        }
    }

    #[test]
    fn substitutions_are_povrays() {
        assert_eq!(
            expand("cp %o %s-%n-%k-%wx%h.png 100%% %q", &subst()),
            "cp out/demo03.png demo-3-0.250000-320x240.png 100% %q"
        );
    }

    #[test]
    fn return_actions_follow_the_exit_status_and_the_sign() {
        let mut h = Hooks::default();
        h.set_command(Event::PreFrame, "false", "test");
        h.set_return(Event::PreFrame, "s").unwrap();
        assert_eq!(h.run(Event::PreFrame, &subst(), true), Outcome::Skip);
        h.set_return(Event::PreFrame, "-s").unwrap();
        assert_eq!(h.run(Event::PreFrame, &subst(), true), Outcome::Continue);
        h.set_command(Event::PreFrame, "true", "test");
        assert_eq!(h.run(Event::PreFrame, &subst(), true), Outcome::Skip);
        h.set_return(Event::PreFrame, "q").unwrap();
        assert_eq!(h.run(Event::PreFrame, &subst(), true), Outcome::Continue);
        h.set_command(Event::PostFrame, "exit 3", "test");
        h.set_return(Event::PostFrame, "s").unwrap();
        assert_eq!(h.run(Event::PostFrame, &subst(), true), Outcome::SkipAll);
        h.set_return(Event::PostFrame, "F").unwrap();
        assert_eq!(h.run(Event::PostFrame, &subst(), true), Outcome::Fatal);
        assert!(h.set_return(Event::PostFrame, "x").is_err());
        // An empty command (POV-Ray's sample .ini files have them) asks for nothing.
        let mut h = Hooks::default();
        h.set_command(Event::PreScene, "  ", "test");
        assert!(h.refusal().is_none());
        h.set_command(Event::PreScene, "touch x\x1b[2J", "in a.ini");
        let r = h.refusal().unwrap();
        assert!(r.contains("--allow-shell") && r.contains("in a.ini") && !r.contains('\x1b'));
    }
}
