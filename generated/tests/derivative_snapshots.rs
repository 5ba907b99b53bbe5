//! Snapshot tests of the derivation: each section of the derivative texts
//! the generator wrote (never a Symbolica call from a test thread) is an
//! insta snapshot, so a change in the derivation shows as a readable diff.
//! Review changes with `cargo insta review` (or INSTA_UPDATE=always).

use boxfish_generated::{boxfish, cart_arm, derivative_sections};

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

fn section<'a>(text: &'a str, title: &str) -> &'a str {
    derivative_sections(text)
        .into_iter()
        .find(|(t, _)| *t == title)
        .map(|(_, b)| b)
        .unwrap_or_else(|| panic!("the generator wrote no section `{title}`"))
}

#[test]
fn boxfish_yaw_momentum() {
    insta::assert_snapshot!(
        snap("boxfish", "dL/dpsid"),
        section(boxfish::DERIVATIVES, "dL/dpsid")
    );
}

#[test]
fn boxfish_surge_momentum() {
    insta::assert_snapshot!(
        snap("boxfish", "dL/dXd"),
        section(boxfish::DERIVATIVES, "dL/dXd")
    );
}

#[test]
fn boxfish_mass_matrix_entries() {
    for (i, j) in [(0, 0), (0, 5), (3, 3), (4, 4), (5, 5), (3, 5)] {
        let title = format!("M[{i}][{j}]");
        insta::assert_snapshot!(
            snap("boxfish", &title),
            section(boxfish::DERIVATIVES, &title)
        );
    }
}

#[test]
fn boxfish_tail_point_jacobian() {
    for q in ["X", "psi", "theta"] {
        let title = format!("d r_T / d {q}");
        insta::assert_snapshot!(
            snap("boxfish", &title),
            section(boxfish::DERIVATIVES, &title)
        );
    }
}

#[test]
fn boxfish_tail_angle_of_attack() {
    for law in ["quasi-steady", "paper"] {
        let title = format!("alpha_T ({law}) as a function of the state");
        insta::assert_snapshot!(
            snap("boxfish", &title),
            section(boxfish::DERIVATIVES, &title)
        );
    }
}

#[test]
fn cart_arm_derivatives() {
    for (title, _) in derivative_sections(cart_arm::DERIVATIVES) {
        insta::assert_snapshot!(
            snap("cart_arm", title),
            section(cart_arm::DERIVATIVES, title)
        );
    }
}
