//! `boxfish-codegen [--out DIR] [--if-stale] [--fingerprint HEX] SPEC.toml...`:
//! run the generator on specs and write, per spec, its Rust module, its
//! equations (Markdown/LaTeX) and its derivative texts.
//!
//! It is both the command for designing a new robot by hand and the program
//! the build script of `boxfish-generated` runs when a committed copy is
//! stale. Either way it first takes the per-user Symbolica lock (Symbolica's
//! free mode allows one running instance per user), so a second run waits
//! for the first instead of failing. With `--if-stale` a spec whose output in
//! DIR already carries the current stamp is skipped; that check is made
//! after the lock is taken, so a build that waited finds the work done.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str =
    "usage: boxfish-codegen [--out DIR] [--if-stale] [--fingerprint HEX] SPEC.toml...";

struct Args {
    specs: Vec<PathBuf>,
    out: PathBuf,
    if_stale: bool,
    fingerprint: Option<u64>,
}

fn parse_args() -> Result<Option<Args>, String> {
    let mut args = Args {
        specs: Vec::new(),
        out: PathBuf::from("."),
        if_stale: false,
        fingerprint: None,
    };
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let mut it = raw.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => args.out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
            "--if-stale" => args.if_stale = true,
            "--fingerprint" => {
                let hex = it.next().ok_or("--fingerprint needs a hex value")?;
                let v = u64::from_str_radix(hex, 16)
                    .map_err(|_| format!("--fingerprint {hex}: not a hex number"))?;
                args.fingerprint = Some(v);
            }
            "-h" | "--help" => return Ok(None),
            s if !s.starts_with('-') => args.specs.push(PathBuf::from(s)),
            s => return Err(format!("unexpected argument `{s}`")),
        }
    }
    if args.specs.is_empty() {
        return Err("no spec file given".into());
    }
    if !args.out.is_dir() {
        return Err(format!("--out {}: no such folder", args.out.display()));
    }
    Ok(Some(args))
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(Some(a)) => a,
        Ok(None) => {
            println!(
                "{USAGE}\n\nWrites NAME.rs, NAME.md, NAME.derivatives.txt and NAME.timing.txt into DIR (default: .)\n\
                 for each SPEC. --if-stale skips a spec whose NAME.rs in DIR already has the current stamp.\n\
                 --fingerprint gives the generator fingerprint (default: computed from this generator's\n\
                 sources on disk, {}).",
                workspace_root().display()
            );
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let fingerprint = match args.fingerprint {
        Some(f) => f,
        None => match boxfish_stamp::generator_fingerprint(&workspace_root()) {
            Ok(f) => f,
            Err(e) => {
                eprintln!(
                    "error: cannot read the generator's sources under {} to compute the stamp: {e}\n\
                     (pass --fingerprint HEX to run a generator that was moved away from its sources)",
                    workspace_root().display()
                );
                return ExitCode::FAILURE;
            }
        },
    };
    let waited = Instant::now();
    let _lock = match boxfish_stamp::lock_symbolica(|path| {
        eprintln!(
            "boxfish-codegen: waiting for another Symbolica run of this user to finish (lock {})",
            path.display()
        )
    }) {
        Ok(l) => l,
        Err(e) => {
            eprintln!(
                "error: cannot take the Symbolica lock {}: {e}",
                boxfish_stamp::lock_path().display()
            );
            return ExitCode::FAILURE;
        }
    };
    let wait = waited.elapsed().as_secs_f64();
    if wait > 0.5 {
        eprintln!("boxfish-codegen: got the Symbolica lock after {wait:.1} s");
    }
    for spec in &args.specs {
        if let Err(code) = run_one(spec, &args, fingerprint) {
            return code;
        }
    }
    ExitCode::SUCCESS
}

/// The workspace this generator was built from.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run_one(spec: &Path, args: &Args, fingerprint: u64) -> Result<(), ExitCode> {
    let shown = spec.display().to_string();
    let text = std::fs::read_to_string(spec).map_err(|e| {
        eprintln!("error: cannot read {shown}: {e}");
        ExitCode::from(2)
    })?;
    let stem = spec
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("model")
        .to_string();
    let stamp = boxfish_stamp::stamp(&text, fingerprint);
    let rust_path = args.out.join(format!("{stem}.rs"));
    if args.if_stale && boxfish_stamp::has_stamp(&rust_path, &stamp) {
        eprintln!("boxfish-codegen: {stem} is current (stamp {stamp}); skipped");
        return Ok(());
    }
    // What no rigid body can be (docs/model.md 11) is a warning, not an
    // error: the paper's own values must still run.
    if let Ok(spec) = boxfish_model_spec::Spec::parse(&shown, &text) {
        // The file's name is the model's name everywhere (module, --model).
        if spec.name != stem {
            eprintln!(
                "error: {shown}: the spec's `[model] name` is `{}`, but the file is `{stem}.toml`; a model is named by its file: set `name = \"{stem}\"`",
                spec.name
            );
            return Err(ExitCode::from(2));
        }
        for w in &spec.warnings {
            for line in w.render().lines() {
                eprintln!("boxfish-codegen: {line}");
            }
        }
    }
    let start = Instant::now();
    let g = boxfish_codegen::generate(&shown, &text, &stamp).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })?;
    let timing = format!(
        "derivation and emission: {:.3} s\nwhole generator run (with formatting): {:.3} s\n",
        g.elapsed.as_secs_f64(),
        start.elapsed().as_secs_f64()
    );
    // The module last: its stamp marks the set as complete.
    for (ext, content) in [
        ("md", &g.math),
        ("derivatives.txt", &g.derivatives),
        ("timing.txt", &timing),
        ("rs", &g.rust),
    ] {
        let path = args.out.join(format!("{stem}.{ext}"));
        write_if_changed(&path, content).map_err(|e| {
            eprintln!("error: cannot write {}: {e}", path.display());
            ExitCode::FAILURE
        })?;
        println!("wrote {}", path.display());
    }
    println!(
        "{stem}: derivation and emission {:.3} s",
        g.elapsed.as_secs_f64()
    );
    for (name, ops) in &g.stats.functions {
        println!(
            "  {name:<36} {:>5} operations ({} add, {} mul, {} div, {} function calls)",
            ops.total(),
            ops.additions,
            ops.multiplications,
            ops.divisions,
            ops.functions
        );
    }
    Ok(())
}

/// Write through a temporary file (never a half-written file), and only when
/// the content changes (so the downstream crates do not rebuild for nothing).
fn write_if_changed(path: &Path, content: &str) -> std::io::Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(());
    }
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, content)?;
    std::fs::rename(tmp, path)
}
