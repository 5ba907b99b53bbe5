//! Every kind of mistake in a spec gets a message that names the file, the
//! line and column, the field, shows the offending text and says what was
//! expected. One test per case; each edits the shipped boxfish spec.

use boxfish_model_spec::{BOXFISH_SPEC, Spec, SpecError};

const PATH: &str = "model-spec/specs/boxfish.toml";

/// The shipped spec with `from` replaced once by `to`.
fn edited(from: &str, to: &str) -> String {
    assert!(
        BOXFISH_SPEC.contains(from),
        "the spec no longer contains {from:?}"
    );
    BOXFISH_SPEC.replacen(from, to, 1)
}

fn error_of(text: &str) -> SpecError {
    match Spec::parse(PATH, text) {
        Ok(_) => panic!("the edited spec was accepted"),
        Err(e) => e,
    }
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle present")]
        .matches('\n')
        .count()
        + 1
}

fn assert_mentions(e: &SpecError, parts: &[&str]) {
    let shown = format!("{e}\n{}", e.render());
    for p in parts {
        assert!(shown.contains(p), "message lacks {p:?}:\n{shown}");
    }
    assert!(
        shown.contains(PATH),
        "message lacks the file name:\n{shown}"
    );
}

#[test]
fn syntax_error() {
    let text = edited(
        "name = \"m_b\"\nvalue = 3.093",
        "name = \"m_b\"\nvalue = 3.093 kg",
    );
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "3.093 kg"));
    assert_mentions(&e, &["parameter"]);
}

#[test]
fn unknown_symbol_in_an_expression() {
    let text = edited("\"flow_p = -w_x\"", "\"flow_p = -w_q\"");
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "-w_q"));
    assert_eq!(e.snippet(), "w_q");
    assert!(
        e.field.starts_with("force_law[0].definitions["),
        "{}",
        e.field
    );
    assert_mentions(&e, &["unknown symbol `w_q`", "did you mean `w_"]);
}

#[test]
fn unknown_function_in_an_expression() {
    let text = edited("atan2(-flow_n, flow_p)", "atan3(-flow_n, flow_p)");
    let e = error_of(&text);
    assert_mentions(&e, &["unknown function `atan3`", "did you mean `atan2`?"]);
}

#[test]
fn malformed_expression() {
    let text = edited(
        "\"speed = sqrt(w_x^2 + w_y^2 + w_z^2)\"",
        "\"speed = sqrt(w_x^2 + * w_z^2)\"",
    );
    let e = error_of(&text);
    assert_eq!(e.snippet(), "*");
    let (line, col) = (e.line, e.column);
    assert_eq!(line, line_of(&text, "+ * w_z"));
    let line_text = text.lines().nth(line - 1).unwrap();
    assert_eq!(line_text.chars().nth(col - 1), Some('*'));
    assert_mentions(
        &e,
        &["malformed expression", "expected a number, a name or `(`"],
    );
}

#[test]
fn missing_parameter() {
    // Delete the declaration of m_T: the tail body still names it.
    let text = edited(
        "[[parameter]]\nname = \"m_T\"\nvalue = 0.040\nunit = \"kg\"\ndoc = \"tail fin mass (Table I)\"\n",
        "",
    );
    let e = error_of(&text);
    assert_eq!(e.snippet(), "\"m_T\"");
    assert_eq!(e.field, "body[3].mass");
    assert_mentions(&e, &["`m_T` is not a parameter"]);
}

#[test]
fn duplicated_parameter() {
    let text = edited("name = \"m_R\"", "name = \"m_L\"");
    let e = error_of(&text);
    assert_mentions(&e, &["duplicated parameter", "`m_L`"]);
    assert!(e.field.starts_with("parameter["), "{}", e.field);
}

#[test]
fn parameter_with_a_wrong_unit() {
    // A mass written in metres.
    let text = edited(
        "value = 3.093\nunit = \"kg\"",
        "value = 3.093\nunit = \"m\"",
    );
    let e = error_of(&text);
    assert_eq!(e.field, "body[0].mass");
    assert_mentions(&e, &["`m_b` is in m", "must be in `kg`"]);
}

#[test]
fn parameter_with_an_unknown_unit() {
    let text = edited(
        "value = 3.093\nunit = \"kg\"",
        "value = 3.093\nunit = \"kilo\"",
    );
    let e = error_of(&text);
    assert_eq!(e.snippet(), "\"kilo\"");
    assert_mentions(&e, &["unknown unit for parameter `m_b`", "`kg`"]);
}

#[test]
fn parameter_with_a_missing_unit() {
    let text = edited("value = 3.093\nunit = \"kg\"\n", "value = 3.093\n");
    let e = error_of(&text);
    assert!(e.field.ends_with(".unit"), "{}", e.field);
    assert_mentions(&e, &["parameter `m_b` has no unit"]);
}

#[test]
fn frame_whose_parent_does_not_exist() {
    let text = edited(
        "name = \"tail\"\nparent = \"body\"",
        "name = \"tail\"\nparent = \"bodyy\"",
    );
    let e = error_of(&text);
    assert_eq!(e.snippet(), "\"bodyy\"");
    assert_eq!(e.line, line_of(&text, "\"bodyy\""));
    assert_mentions(
        &e,
        &[
            "parent frame `bodyy` does not exist",
            "did you mean `body`?",
        ],
    );
}

#[test]
fn cycle_of_frames() {
    let text = edited(
        "name = \"body\"\nparent = \"earth\"",
        "name = \"body\"\nparent = \"tail\"",
    );
    let e = error_of(&text);
    assert_mentions(
        &e,
        &["cycle", "body -> tail -> body", "never reach `earth`"],
    );
}

#[test]
fn body_with_a_negative_mass() {
    let text = edited("value = 0.040", "value = -0.040");
    let e = error_of(&text);
    assert_eq!(e.field, "body[3].mass");
    assert_mentions(&e, &["mass `m_T` = -0.04 must be positive"]);
}

#[test]
fn body_with_an_inertia_that_is_not_positive_definite() {
    let text = edited("value = 321\n", "value = 0\n");
    let e = error_of(&text);
    assert_eq!(e.field, "body[0].inertia[2]");
    assert_mentions(&e, &["positive definite", "`I_bz`"]);
}

#[test]
fn rendered_report_shows_the_source_line() {
    let text = edited("\"flow_p = -w_x\"", "\"flow_p = -w_q\"");
    let r = error_of(&text).render();
    assert!(
        r.contains("\"flow_p = -w_q\","),
        "the report does not quote the line:\n{r}"
    );
    assert!(r.contains("did you mean"), "{r}");
}
