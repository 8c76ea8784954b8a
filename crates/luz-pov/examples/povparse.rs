//! Parse a scene and print its diagnostics and a summary: `cargo run -p luz-pov --example povparse -- FILE [INCLUDE_DIR]`.
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: povparse FILE [INCLUDE_DIR]");
        std::process::exit(2);
    };
    let mut opts = luz_pov::ParseOptions::default();
    if let Some(d) = args.get(2) {
        opts.include_paths.push(d.into());
    }
    let t = std::time::Instant::now();
    let parsed = luz_pov::parse_file(std::path::Path::new(path), &opts);
    for d in &parsed.diagnostics {
        eprint!("{}", d.render(&parsed.sources));
    }
    if let Some(s) = &parsed.scene {
        println!(
            "ok: {} objects, {} lights, parsed in {:.3}s",
            s.objects.len(),
            s.lights.len(),
            t.elapsed().as_secs_f64()
        );
    } else {
        std::process::exit(1);
    }
}
