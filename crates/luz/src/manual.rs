//! The man page (`luz help man`, committed as `docs/luz.1`), made from the same
//! sources as `luz help` and `luz help options`: the help text's option lines and
//! the table of POV-Ray's options.

/// Escape roff's special characters.
fn roff(s: &str) -> String {
    let t = s.replace('\\', "\\\\").replace('-', "\\-");
    // A line that starts with a dot or a quote would be read as a request.
    if t.starts_with('.') || t.starts_with('\'') {
        format!("\\&{t}")
    } else {
        t
    }
}

/// The man page in roff.
pub fn man_page(help: &str) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        ".TH LUZ 1 \"\" \"luz {}\" \"User Commands\"\n",
        env!("CARGO_PKG_VERSION")
    ));
    out.push_str(".SH NAME\nluz \\- realistic image synthesis from POV\\-Ray scenes\n");
    out.push_str(".SH SYNOPSIS\n.B luz render\n\\fISCENE\\fR [\\fIOPTIONS\\fR] [\\fIPOV\\-Ray switches\\fR] [\\fIfile.ini\\fR[\\fI[Section]\\fR]]\n.br\n.B luz help\n[\\fBoptions\\fR|\\fBman\\fR]\n.br\n.B luz bench accel\n\\fI...\\fR\n");
    out.push_str(".SH DESCRIPTION\nluz renders POV\\-Ray 3.7 scenes by the classic methods of realistic image synthesis: Whitted ray tracing as POV\\-Ray computes it, and Monte Carlo path tracing with \\fB\\-\\-method path\\fR.\n");
    out.push_str(".SH OPTIONS\n");
    // Option lines of the help text: "    --flag ARG   what it does", continued by
    // deeper-indented lines.
    let mut in_options = false;
    for line in help.lines() {
        if line.starts_with("RENDER OPTIONS") {
            in_options = true;
            continue;
        }
        if !in_options {
            continue;
        }
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        if indent == 4 && trimmed.starts_with('-') {
            let (flag, text) = match trimmed.find("  ") {
                Some(i) => (&trimmed[..i], trimmed[i..].trim()),
                None => (trimmed, ""),
            };
            out.push_str(&format!(".TP\n\\fB{}\\fR\n{}\n", roff(flag), roff(text)));
        } else if indent > 4 && !trimmed.is_empty() {
            out.push_str(&format!("{}\n", roff(trimmed)));
        } else if indent == 2 && !trimmed.is_empty() {
            out.push_str(&format!(".PP\n{}\n", roff(trimmed)));
        }
    }
    out.push_str(".SH POV-RAY OPTIONS\nEvery switch and .ini key of POV\\-Ray 3.7, with what luz does: \\fIhonoured\\fR, \\fIaccepted\\fR (luz already behaves so, or it only concerns POV\\-Ray's display or speed\\-ups), or \\fIrefused\\fR with a warning (an error with \\fB\\-\\-strict\\fR).\n");
    for o in crate::povopts::OPTIONS {
        let (sw, sup) = (o.typed_switches(), o.support.name());
        out.push_str(&format!(
            ".TP\n\\fB{}\\fR{}\n{}: {}\n",
            roff(o.ini),
            if sw.is_empty() {
                String::new()
            } else {
                format!(" ({})", roff(&sw.join(", ")))
            },
            sup,
            roff(o.luz)
        ));
    }
    out.push_str(".SH SEE ALSO\n\\fBpovray\\fR(1); the user guide docs/guide.md and docs/povray\\-options.md in luz's repository.\n");
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_committed_man_page_is_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/luz.1");
        let text = std::fs::read_to_string(&path).expect("docs/luz.1");
        let now = super::man_page(crate::HELP);
        assert!(
            text == now,
            "docs/luz.1 is stale: run `luz help man > docs/luz.1`"
        );
        // Every luz flag of the help text is in it.
        for flag in ["\\-\\-method", "\\-\\-spp", "\\-\\-strict", "\\-\\-output"] {
            assert!(now.contains(flag), "{flag}");
        }
    }
}
