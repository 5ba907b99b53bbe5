//! Provides the generated module of every spec in `model-spec/specs/`.
//!
//! For each spec the stamp (spec text + the generator's sources on disk +
//! the Symbolica version in `Cargo.lock`, see `boxfish_stamp`) is compared
//! with the committed copy under `generated/equations/`. When they agree the
//! copy is used as it is: neither Symbolica nor the generator is compiled.
//! Only a stale stamp runs the generator, as its own program
//! (`cargo run --release -p boxfish-codegen` into `target/codegen`, so the
//! nested build cannot wait on this build's own lock), which takes the
//! per-user Symbolica lock and writes into OUT_DIR. The committed-copies test
//! then says how to refresh the copies.
//!
//! Specs are discovered: a new `NAME.toml` becomes the module `NAME` with no
//! Rust edit (`models.rs`, written here, declares the modules).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// The three texts the generator writes per spec, besides its timing.
const EXTENSIONS: [&str; 3] = ["rs", "md", "derivatives.txt"];

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

struct SpecFile {
    name: String,
    stamp: String,
}

fn run() -> Result<(), String> {
    let manifest = PathBuf::from(env("CARGO_MANIFEST_DIR")?);
    let out_dir = PathBuf::from(env("OUT_DIR")?);
    let root = manifest
        .join("..")
        .canonicalize()
        .map_err(|e| format!("cannot find the workspace root: {e}"))?;
    let committed = manifest.join("equations");
    println!("cargo:rerun-if-changed=build.rs");
    for watched in boxfish_stamp::SOURCE_DIRS
        .iter()
        .chain(boxfish_stamp::SOURCE_FILES)
        .chain(&["model-spec/specs", "Cargo.lock"])
    {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    println!("cargo:rerun-if-changed={}", committed.display());

    let fingerprint = boxfish_stamp::generator_fingerprint(&root)
        .map_err(|e| format!("cannot read the generator's sources to compute the stamp: {e}"))?;
    let specs = discover(&root.join("model-spec/specs"), fingerprint)?;

    let mut stale = Vec::new();
    for spec in &specs {
        let committed_rs = committed.join(format!("{}.rs", spec.name));
        let complete = EXTENSIONS
            .iter()
            .all(|e| committed.join(format!("{}.{e}", spec.name)).is_file());
        if complete && boxfish_stamp::has_stamp(&committed_rs, &spec.stamp) {
            for ext in EXTENSIONS {
                let file = format!("{}.{ext}", spec.name);
                let text = std::fs::read_to_string(committed.join(&file))
                    .map_err(|e| format!("cannot read generated/equations/{file}: {e}"))?;
                write_if_changed(&out_dir.join(&file), &text)?;
            }
        } else if !boxfish_stamp::has_stamp(&out_dir.join(format!("{}.rs", spec.name)), &spec.stamp)
        {
            stale.push(spec);
        }
    }
    if !stale.is_empty() {
        // One generator run per spec: Symbolica prints the terms of an
        // expression in the order its symbols were made, so a spec's texts
        // must not depend on which specs were derived before it.
        for spec in &stale {
            regenerate(&root, &out_dir, fingerprint, std::slice::from_ref(spec))?;
        }
    }
    write_if_changed(
        &out_dir.join("models.rs"),
        &models_rs(&specs, &out_dir, &root)?,
    )?;
    Ok(())
}

fn env(key: &str) -> Result<String, String> {
    std::env::var(key).map_err(|_| format!("cargo did not set {key}"))
}

/// Every `*.toml` of the specs folder, sorted by name, with its stamp.
fn discover(dir: &Path, fingerprint: u64) -> Result<Vec<SpecFile>, String> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    let mut specs = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default()
            .to_string();
        if !is_module_name(&name) {
            return Err(format!(
                "model-spec/specs/{name}.toml: the file name must be a lower-case Rust identifier \
                 (letters, digits, `_`, not starting with a digit), since it names the model's module"
            ));
        }
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read the spec {}: {e}", path.display()))?;
        let stamp = boxfish_stamp::stamp(&text, fingerprint);
        specs.push(SpecFile { name, stamp });
    }
    specs.sort_by(|a, b| a.name.cmp(&b.name));
    if specs.is_empty() {
        return Err(format!("no spec (*.toml) in {}", dir.display()));
    }
    Ok(specs)
}

fn is_module_name(name: &str) -> bool {
    const RESERVED: &[&str] = &[
        "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn",
        "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref",
        "return", "self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use",
        "where", "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final",
        "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
    ];
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_lowercase() || c == '_')
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !RESERVED.contains(&name)
        && name != "_"
}

/// Run the generator as its own program on the stale specs, into OUT_DIR.
fn regenerate(
    root: &Path,
    out_dir: &Path,
    fingerprint: u64,
    stale: &[&SpecFile],
) -> Result<(), String> {
    let names: Vec<&str> = stale.iter().map(|s| s.name.as_str()).collect();
    println!(
        "cargo:warning=the committed equations of {} are stale: running the generator (this compiles and runs Symbolica)",
        names.join(", ")
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = std::env::var_os("BOXFISH_CODEGEN_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/codegen"));
    let mut cmd = Command::new(cargo);
    cmd.arg("run")
        .arg("--release")
        .arg("--locked")
        .arg("--quiet")
        .arg("--manifest-path")
        .arg(root.join("Cargo.toml"))
        .args(["-p", "boxfish-codegen", "--bin", "boxfish-codegen", "--"])
        .arg("--if-stale")
        .arg("--fingerprint")
        .arg(format!("{fingerprint:x}"))
        .arg("--out")
        .arg(out_dir)
        // Relative paths, so the generated headers name the spec as the
        // repository does, wherever it is checked out.
        .args(
            stale
                .iter()
                .map(|s| format!("model-spec/specs/{}.toml", s.name)),
        )
        .current_dir(root)
        .env("CARGO_TARGET_DIR", &target)
        // The outer build's flags are for its own target, not for the host
        // program the nested build makes.
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET");
    let output = cmd
        .output()
        .map_err(|e| format!("cannot start cargo to run the generator: {e}"))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    for line in stderr.lines().filter(|l| l.starts_with("boxfish-codegen:")) {
        println!("cargo:warning={line}");
    }
    if !output.status.success() {
        return Err(format!(
            "the generator failed ({}) on {}:\n\n{stderr}",
            output.status,
            names.join(", ")
        ));
    }
    for spec in stale {
        let rs = out_dir.join(format!("{}.rs", spec.name));
        if !boxfish_stamp::has_stamp(&rs, &spec.stamp) {
            return Err(format!(
                "the generator ran but {} does not carry the stamp {}",
                rs.display(),
                spec.stamp
            ));
        }
    }
    println!(
        "cargo:warning=regenerated {} into OUT_DIR; refresh the committed copies with: BOXFISH_BLESS=1 cargo test -p boxfish-generated --test committed_copies",
        names.join(", ")
    );
    Ok(())
}

/// One module per spec, each wrapping the generated file (by absolute path,
/// so the file may carry its own inner attributes and docs).
fn models_rs(specs: &[SpecFile], out_dir: &Path, root: &Path) -> Result<String, String> {
    let mut s =
        String::from("// @generated by build.rs: one module per spec of model-spec/specs.\n\n");
    for spec in specs {
        let file = |ext: &str| {
            format!(
                "{:?}",
                out_dir
                    .join(format!("{}.{ext}", spec.name))
                    .display()
                    .to_string()
            )
        };
        let spec_file = format!(
            "{:?}",
            root.join(format!("model-spec/specs/{}.toml", spec.name))
                .display()
                .to_string()
        );
        let _ = write!(
            s,
            "/// The model of `model-spec/specs/{name}.toml`.\n\
             pub mod {name} {{\n\
             \x20   #[path = {rs}]\n\
             \x20   mod equations;\n\
             \x20   pub use equations::*;\n\
             \x20   /// The text of the spec this module was generated from.\n\
             \x20   pub const SPEC: &str = include_str!({spec_file});\n\
             \x20   /// The equations in Markdown with LaTeX math, as generated.\n\
             \x20   pub const EQUATIONS_MARKDOWN: &str = include_str!({md});\n\
             \x20   /// This module's Rust source, as generated.\n\
             \x20   pub const RUST_SOURCE: &str = include_str!({rs});\n\
             \x20   /// Canonical texts of selected derivatives (the snapshot tests read these).\n\
             \x20   pub const DERIVATIVES: &str = include_str!({dt});\n\
             }}\n\n",
            name = spec.name,
            rs = file("rs"),
            md = file("md"),
            dt = file("derivatives.txt"),
            spec_file = spec_file,
        );
    }
    s.push_str("/// The generated texts of every model, in name order.\npub const TEXTS: &[crate::GeneratedTexts] = &[\n");
    for spec in specs {
        let _ = writeln!(
            s,
            "    crate::GeneratedTexts {{ name: {n:?}, spec_path: \"model-spec/specs/{n}.toml\", spec: {n}::SPEC, rust: {n}::RUST_SOURCE, markdown: {n}::EQUATIONS_MARKDOWN, derivatives: {n}::DERIVATIVES }},",
            n = spec.name
        );
    }
    s.push_str(
        "];\n\n/// The name of every model, in name order.\npub const MODEL_NAMES: &[&str] = &[",
    );
    s.push_str(
        &specs
            .iter()
            .map(|m| format!("{:?}", m.name))
            .collect::<Vec<_>>()
            .join(", "),
    );
    s.push_str("];\n\n/// The model `name` with its spec's parameters and default laws.\npub fn new_model(name: &str) -> Option<Box<dyn boxfish_model::Model>> {\n    match name {\n");
    for spec in specs {
        let _ = writeln!(
            s,
            "        {:?} => Some({}::new_model()),",
            spec.name, spec.name
        );
    }
    s.push_str("        _ => None,\n    }\n}\n");
    s.push_str("\n/// The model `name` derived by its other route (the cross-check of the\n/// route it uses), where its spec has one.\npub fn new_cross_check_model(name: &str) -> Option<Box<dyn boxfish_model::Model>> {\n    match name {\n");
    for spec in specs {
        let _ = writeln!(
            s,
            "        {:?} => {}::new_cross_check_model(),",
            spec.name, spec.name
        );
    }
    s.push_str("        _ => None,\n    }\n}\n");
    s.push_str(&dispatch_macro(specs, out_dir)?);
    Ok(s)
}

/// The macro `for_each_model!(callback)`: `callback! { (TYPE, N, M), ... }`
/// with the type each spec's `new_model` makes, its coordinates and its
/// inputs, so that the simulator dispatches a `dyn Model` once per run to
/// code compiled for the concrete type (its static path).
fn dispatch_macro(specs: &[SpecFile], out_dir: &Path) -> Result<String, String> {
    let mut entries = Vec::new();
    for spec in specs {
        let rs = out_dir.join(format!("{}.rs", spec.name));
        let text = std::fs::read_to_string(&rs).map_err(|e| format!("{}: {e}", rs.display()))?;
        let ty = model_type(&text).ok_or_else(|| {
            format!(
                "{}: no `new_model` making a model type (`Box::new(TYPE::default())`)",
                rs.display()
            )
        })?;
        let m = &spec.name;
        entries.push(format!(
            "($crate::{m}::{ty}, $crate::{m}::N_COORDINATES, $crate::{m}::N_INPUTS)"
        ));
    }
    let mut s = String::from(
        "\n/// Calls `$callback!` with every model type (the one each spec's\n\
         /// `new_model` makes) and its numbers of coordinates and inputs:\n\
         /// `callback! { (TYPE, N_COORDINATES, N_INPUTS), ... }`.\n\
         #[macro_export]\nmacro_rules! for_each_model {\n    ($callback:ident) => {\n        $callback! {\n",
    );
    for e in &entries {
        let _ = writeln!(s, "            {e},");
    }
    s.push_str("        }\n    };\n}\n");
    Ok(s)
}

/// The type `new_model` makes in a generated module's source.
fn model_type(rust: &str) -> Option<&str> {
    let body = rust
        .split("pub fn new_model() -> Box<dyn boxfish_model::Model> {")
        .nth(1)?;
    let after = body.trim_start().strip_prefix("Box::new(")?;
    let ty = &after[..after.find("::default()")?];
    ty.chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_')
        .then_some(ty)
}

/// Write through a temporary file, and only when the content changes.
fn write_if_changed(path: &Path, content: &str) -> Result<(), String> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == content) {
        return Ok(());
    }
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, content)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}
