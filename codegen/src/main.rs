//! `boxfish-codegen SPEC.toml [--out DIR]`: run the generator on any spec and
//! write its Rust module, its equations (Markdown/LaTeX) and its derivative
//! texts, for designing a new robot before wiring it into `generated/`.
//!
//! This starts Symbolica: do not run it while a build regenerates the
//! equations (its free mode allows one instance at a time).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: boxfish-codegen SPEC.toml [--out DIR]";
    let (mut spec, mut out) = (None, PathBuf::from("."));
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => match it.next() {
                Some(d) => out = PathBuf::from(d),
                None => {
                    eprintln!("error: --out needs a folder\n{usage}");
                    return ExitCode::from(2);
                }
            },
            "-h" | "--help" => {
                println!(
                    "{usage}\n\nWrites NAME.rs, NAME.md and NAME.derivatives.txt into DIR (default: .)."
                );
                return ExitCode::SUCCESS;
            }
            s if spec.is_none() && !s.starts_with('-') => spec = Some(s.to_string()),
            s => {
                eprintln!("error: unexpected argument `{s}`\n{usage}");
                return ExitCode::from(2);
            }
        }
    }
    let Some(spec) = spec else {
        eprintln!("error: no spec file given\n{usage}");
        return ExitCode::from(2);
    };
    if !out.is_dir() {
        eprintln!("error: --out {}: no such folder", out.display());
        return ExitCode::from(2);
    }
    let text = match std::fs::read_to_string(&spec) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read {spec}: {e}");
            return ExitCode::from(2);
        }
    };
    let g = match boxfish_codegen::generate(&spec, &text) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let stem = std::path::Path::new(&spec)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("model")
        .to_string();
    for (ext, content) in [
        ("rs", &g.rust),
        ("md", &g.math),
        ("derivatives.txt", &g.derivatives),
    ] {
        let path = out.join(format!("{stem}.{ext}"));
        let tmp = path.with_extension(format!("{ext}.tmp"));
        if let Err(e) = std::fs::write(&tmp, content).and_then(|_| std::fs::rename(&tmp, &path)) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        println!("wrote {}", path.display());
    }
    println!("derivation and emission: {:.3} s", g.elapsed.as_secs_f64());
    for (name, ops) in &g.stats.functions {
        println!(
            "  {name:<20} {:>5} operations ({} add, {} mul, {} div, {} function calls)",
            ops.total(),
            ops.additions,
            ops.multiplications,
            ops.divisions,
            ops.functions
        );
    }
    ExitCode::SUCCESS
}
