//! Runs the generator on every spec of `model-spec/specs/` and writes the
//! Rust module, the equations in Markdown and the derivative texts to
//! OUT_DIR.
//!
//! Symbolica runs only when a spec's text or the generator's source changed
//! since the last run into this OUT_DIR (the stamp in each output's header
//! says which): its free mode allows one running instance per user, so a
//! second build (an IDE beside a terminal) must not start it for nothing.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

const SPECS: &[&str] = &["boxfish", "cart_arm"];

fn main() -> ExitCode {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let specs_dir = manifest.join("../model-spec/specs");
    println!("cargo:rerun-if-changed=build.rs");
    for name in SPECS {
        let spec_path = specs_dir.join(format!("{name}.toml"));
        println!("cargo:rerun-if-changed={}", spec_path.display());
        let shown = format!("model-spec/specs/{name}.toml");
        let text = match std::fs::read_to_string(&spec_path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("error: cannot read the spec {}: {e}", spec_path.display());
                return ExitCode::FAILURE;
            }
        };
        let stamp = boxfish_codegen::stamp(&text);
        let rust_path = out_dir.join(format!("{name}.rs"));
        if is_current(&rust_path, &stamp) {
            continue;
        }
        let start = Instant::now();
        let generated = match boxfish_codegen::generate(&shown, &text) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("error: the model spec {shown} is not valid\n\n{e}");
                return ExitCode::FAILURE;
            }
        };
        let total = start.elapsed();
        let timing = format!(
            "derivation and emission: {:.3} s\nwhole generator run (with formatting): {:.3} s\n",
            generated.elapsed.as_secs_f64(),
            total.as_secs_f64()
        );
        let files = [
            (format!("{name}.md"), generated.math.as_str()),
            (
                format!("{name}.derivatives.txt"),
                generated.derivatives.as_str(),
            ),
            (format!("{name}.timing.txt"), timing.as_str()),
            // Last: its stamp marks the set as complete.
            (format!("{name}.rs"), generated.rust.as_str()),
        ];
        for (file, content) in files {
            if let Err(e) = write_if_changed(&out_dir.join(&file), content) {
                eprintln!("error: cannot write {}: {e}", out_dir.join(&file).display());
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}

/// Whether the module at `path` was generated from this spec by this generator.
fn is_current(path: &Path, stamp: &str) -> bool {
    std::fs::read_to_string(path)
        .map(|t| t.lines().take(3).any(|l| l == format!("// stamp: {stamp}")))
        .unwrap_or(false)
}

/// Write through a temporary file, and only when the content changes.
fn write_if_changed(path: &Path, content: &str) -> std::io::Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(());
    }
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, content)?;
    std::fs::rename(tmp, path)
}
