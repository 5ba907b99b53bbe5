//! `boxfish verify` on every generated model, and proof that it catches a
//! wrong law: the generated code of a model against the reference built
//! from a deliberately wrong copy of its spec must fail exactly the terms
//! the wrong line reaches.

use boxfish::verify::{self, Report};
use boxfish_model_spec::Spec;

/// Every model passes, every term compares something (a term whose
/// reference is zero at every sample could never fail), and every law of
/// every force of every spec is compared.
#[test]
fn every_model_passes() {
    let report = verify::verify(8, 5, &[]).unwrap();
    println!("{}", report.table());
    assert!(report.passed(), "{}", report.table());
    assert_eq!(report.models, boxfish_generated::MODEL_NAMES);
    for name in boxfish_generated::MODEL_NAMES {
        let spec = verify::model_spec(name).unwrap();
        let terms: Vec<&str> = report.model_terms(name).map(|t| t.term.as_str()).collect();
        for f in &spec.forces {
            for &l in &f.laws {
                let law = &spec.force_laws[l];
                let term = format!("F_{} {}", f.name, law.name);
                assert!(terms.contains(&term.as_str()), "{name}: no `{term}`");
                for o in &law.observed {
                    let term = format!("{o}_{} {}", f.name, law.name);
                    assert!(terms.contains(&term.as_str()), "{name}: no `{term}`");
                }
            }
        }
        // A law that applies no force (an option `none`) is compared too,
        // and its zero force is all there is to compare.
        let zero_laws: Vec<&str> = spec
            .force_laws
            .iter()
            .filter(|l| {
                l.definitions
                    .iter()
                    .filter(|d| d.name.starts_with("F_"))
                    .all(|d| d.expression == "0")
            })
            .map(|l| l.name.as_str())
            .collect();
        for t in report.model_terms(name) {
            let zero_force = (t.term.starts_with("F_")
                && zero_laws.iter().any(|l| t.term.ends_with(&format!(" {l}"))))
                || (t.term.starts_with("hand: F_") && t.term.ends_with(" none"));
            // A robot with no applied force (the imported arm) has Q = 0 by its spec.
            let no_forces = t.term == "Q" && spec.forces.is_empty();
            assert!(
                t.scale > 0.0 || zero_force || no_forces,
                "{name} {} is zero at every sample",
                t.term
            );
        }
    }
    // One model alone gives the same figures as in the full run.
    let alone = verify::verify(8, 5, &["carangiform"]).unwrap();
    let full: Vec<_> = report.model_terms("carangiform").cloned().collect();
    assert_eq!(alone.terms, full);
}

/// `model`'s generated code against the reference of its spec with
/// `from` replaced by `to` (which must occur exactly once).
fn against_wrong_spec(model: &str, from: &str, to: &str) -> Report {
    let texts = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == model)
        .unwrap();
    assert_eq!(
        texts.spec.matches(from).count(),
        1,
        "`{from}` must occur once in {model}'s spec"
    );
    let spec = Spec::parse("wrong.toml", &texts.spec.replace(from, to)).unwrap();
    let generated = boxfish_generated::new_model(model).unwrap();
    let report = verify::verify_against(generated.as_ref(), &spec, 4, 2).unwrap();
    println!("{model} with `{to}`:");
    for t in report.terms.iter().filter(|t| !t.passed()) {
        println!("  {:<45} {:.3e}", t.term, t.max_relative_error);
    }
    report
}

fn failed(report: &Report) -> Vec<&str> {
    report
        .terms
        .iter()
        .filter(|t| !t.passed())
        .map(|t| t.term.as_str())
        .collect()
}

/// A relative error of 1e-6 in one line of the boxfish's paper law fails
/// that law's forces and the generalized forces under it, and nothing else:
/// not the quasi-steady law, not M, not the comparison with the
/// hand-written laws (which reads only the generated code).
#[test]
fn a_wrong_coefficient_in_one_law_fails_that_law_only() {
    let r = against_wrong_spec(
        "boxfish",
        "\"F_p = -cos(alpha)*F_D + s*sin(alpha)*F_L\"",
        "\"F_p = -(1 + 1e-6)*cos(alpha)*F_D + s*sin(alpha)*F_L\"",
    );
    let mut f = failed(&r);
    f.sort();
    // The paper law under every wake law, with the water's inertia off and on.
    let mut expected = vec![
        "F_L paper".to_string(),
        "F_R paper".to_string(),
        "F_T paper".to_string(),
    ];
    for wake in ["none", "lighthill"] {
        for water in ["off", "on"] {
            let config = format!("(fin_law = paper, wake_law = {wake}, added_mass {water})");
            expected.push(format!("Q {config}"));
            expected.push(format!("rhs = forcing + Q {config}"));
        }
    }
    expected.sort();
    assert_eq!(f, expected, "{}", r.table());
    assert!(r.table().contains("FAIL"));
}

/// A kinematic built-in read in place of another (the parent's velocity
/// for the joint's part of the velocity) fails the quasi-steady law,
/// including the angle of attack and speed it observes, and what the law
/// that extends it (`no-fin-force`, fin law `none`) observes.
#[test]
fn a_wrong_builtin_fails_the_law_and_what_it_observes() {
    let r = against_wrong_spec(
        "boxfish",
        "\"u_x = v_x - (1 - beta)*vj_x\"",
        "\"u_x = v_x - (1 - beta)*vp_x\"",
    );
    let f = failed(&r);
    for term in [
        "F_L quasi-steady",
        "alpha_L quasi-steady",
        "speed_T quasi-steady",
        "alpha_T no-fin-force",
        "Q (fin_law = quasi-steady, wake_law = lighthill, added_mass on)",
    ] {
        assert!(f.contains(&term), "`{term}` passed:\n{}", r.table());
    }
    assert!(
        f.iter().all(|t| (t.contains("quasi-steady")
            || t.starts_with("alpha_")
            || t.starts_with("speed_"))
            && !t.starts_with("hand")),
        "{}",
        r.table()
    );
    // The zero force of `none` does not read the line.
    assert!(
        !f.iter()
            .any(|t| t.starts_with("F_") && t.ends_with("no-fin-force"))
    );
}

/// A wrong argument of one applied force (the caudal link's plate read with
/// the second link's flexibility) fails that force only.
#[test]
fn a_wrong_argument_fails_that_force_only() {
    let r = against_wrong_spec(
        "carangiform",
        "area = \"S_3\", beta = \"beta_3\"",
        "area = \"S_3\", beta = \"beta_2\"",
    );
    let f = failed(&r);
    assert!(f.contains(&"F_link3 quasi-steady"), "{}", r.table());
    assert!(f.contains(&"Q (fin_law = quasi-steady)"), "{}", r.table());
    assert!(
        !f.iter()
            .any(|t| t.contains("link1") || t.contains("link2") || t.contains("head")),
        "{}",
        r.table()
    );
}

/// The cart-arm's damping with a wrong component fails its force, Q and
/// the right-hand side; the Lagrangian terms still pass.
#[test]
fn a_wrong_component_fails_the_cart_arm() {
    let r = against_wrong_spec("cart_arm", "\"F_y = -k_d*v_y\"", "\"F_y = -k_d*v_x\"");
    let mut f = failed(&r);
    f.sort();
    assert_eq!(
        f,
        ["F_cart linear-damping", "Q", "rhs = forcing + Q"],
        "{}",
        r.table()
    );
}
