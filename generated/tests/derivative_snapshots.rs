//! Snapshot tests of the derivation: every section of every spec's
//! derivative text (written by the generator, never a Symbolica call from a
//! test thread) is an insta snapshot, so a change in the derivation shows as
//! a readable diff. A new spec gets its snapshots with no test edit.
//! Review changes with `cargo insta review` (or INSTA_UPDATE=always).

use boxfish_generated::{TEXTS, derivative_sections};

/// A file-name-safe snapshot name: `boxfish M[0][5]` -> `boxfish__M_0_5`.
fn snap(model: &str, title: &str) -> String {
    let mut name = format!("{model}__");
    let mut last_underscore = true;
    for c in title.chars() {
        if c.is_ascii_alphanumeric() {
            name.push(c);
            last_underscore = false;
        } else if !last_underscore {
            name.push('_');
            last_underscore = true;
        }
    }
    name.trim_end_matches('_').to_string()
}

#[test]
fn every_spec_has_derivative_texts() {
    for t in TEXTS {
        let sections = derivative_sections(t.derivatives);
        assert!(
            sections
                .iter()
                .any(|(title, _)| title.starts_with("M[0][0]")),
            "{}: no mass-matrix section in its derivative text",
            t.name
        );
        let mut names: Vec<String> = sections.iter().map(|(s, _)| snap(t.name, s)).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(
            names.len(),
            n,
            "{}: two sections share a snapshot name",
            t.name
        );
    }
}

#[test]
fn derivatives_of_every_spec() {
    for t in TEXTS {
        for (title, body) in derivative_sections(t.derivatives) {
            insta::assert_snapshot!(snap(t.name, title), body);
        }
    }
}
