//! The generated sources committed under `generated/equations/` must be
//! exactly what this build used (rust-analyzer's "sourcegen" check), for
//! every spec of `model-spec/specs/`, and no copy may be left of a spec
//! that is gone.
//!
//! When the spec or the generator changes, the build regenerates into
//! OUT_DIR; refresh the copies with
//!     BOXFISH_BLESS=1 cargo test -p boxfish-generated --test committed_copies
//! which copies this build's output (no second Symbolica run).

use std::path::PathBuf;

use boxfish_generated::TEXTS;

fn equations_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("equations")
}

fn check(file: &str, generated: &str) -> Option<String> {
    let path = equations_dir().join(file);
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed == generated {
        return None;
    }
    if std::env::var_os("BOXFISH_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, generated).unwrap();
        return None;
    }
    Some(format!("generated/equations/{file}"))
}

#[test]
fn committed_generated_sources_are_current() {
    let stale: Vec<String> = TEXTS
        .iter()
        .flat_map(|t| {
            [
                (format!("{}.rs", t.name), t.rust),
                (format!("{}.md", t.name), t.markdown),
                (format!("{}.derivatives.txt", t.name), t.derivatives),
            ]
        })
        .filter_map(|(f, g)| check(&f, g))
        .collect();
    assert!(
        stale.is_empty(),
        "the committed generated files are stale: {}\nrefresh them with:\n    BOXFISH_BLESS=1 cargo test -p boxfish-generated --test committed_copies",
        stale.join(", ")
    );
}

#[test]
fn no_copy_of_a_spec_that_is_gone() {
    let known: Vec<&str> = TEXTS.iter().map(|t| t.name).collect();
    let orphans: Vec<String> = std::fs::read_dir(equations_dir())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|f| {
            let stem = f.split('.').next().unwrap_or_default();
            !known.contains(&stem)
        })
        .collect();
    assert!(
        orphans.is_empty(),
        "generated/equations/ has files of no spec in model-spec/specs/: {}",
        orphans.join(", ")
    );
}
