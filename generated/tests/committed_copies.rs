//! The generated sources committed under `generated/equations/` must be
//! exactly what this build generated (rust-analyzer's "sourcegen" check).
//!
//! When the spec or the generator changes, refresh them with
//!     BOXFISH_BLESS=1 cargo test -p boxfish-generated --test committed_copies
//! which copies this build's output (no second Symbolica run).

use std::path::PathBuf;

fn check(file: &str, generated: &str) -> Option<String> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("equations")
        .join(file);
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
    use boxfish_generated::{boxfish, cart_arm};
    let stale: Vec<String> = [
        ("boxfish.rs", boxfish::RUST_SOURCE),
        ("boxfish.md", boxfish::EQUATIONS_MARKDOWN),
        ("boxfish.derivatives.txt", boxfish::DERIVATIVES),
        ("cart_arm.rs", cart_arm::RUST_SOURCE),
        ("cart_arm.md", cart_arm::EQUATIONS_MARKDOWN),
        ("cart_arm.derivatives.txt", cart_arm::DERIVATIVES),
    ]
    .into_iter()
    .filter_map(|(f, g)| check(f, g))
    .collect();
    assert!(
        stale.is_empty(),
        "the committed generated files are stale: {}\nrefresh them with:\n    BOXFISH_BLESS=1 cargo test -p boxfish-generated --test committed_copies",
        stale.join(", ")
    );
}
