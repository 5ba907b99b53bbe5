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
fn parameter_outside_its_range() {
    // A mass is positive unless its parameter says otherwise.
    let e = error_of(&edited("value = 0.040", "value = -0.040"));
    assert_eq!(e.field, "parameter[3].value");
    assert_mentions(&e, &["`m_T` is outside its range > 0 kg"]);
    // A stated range is checked as written, in the parameter's unit.
    let e = error_of(&edited("range = [-inf, 0]", "range = [-0.1, 0]"));
    assert!(e.field.ends_with("].range"), "{}", e.field);
    assert_mentions(&e, &["`c` is outside its range in [-0.1, 0] m"]);
    let e = error_of(&edited("range = [-inf, 0]", "range = [0]"));
    assert_mentions(&e, &["`[low, high]`"]);
}

#[test]
fn body_with_a_negative_mass() {
    // The parameter's range lets it through; the body still refuses it.
    let text = edited("value = 0.040", "value = -0.040\nrange = [-1, 1]");
    let e = error_of(&text);
    assert_eq!(e.field, "body[3].mass");
    assert_mentions(&e, &["mass `m_T` = -0.04 must be positive"]);
}

#[test]
fn body_with_an_inertia_that_is_not_positive_definite() {
    let text = edited("value = 321\n", "value = 0\nrange = [0, inf]\n");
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

// ------------------------------------------------ fluid inertia (3d)

#[test]
fn unknown_frame_of_a_fluid_energy_term() {
    let text = edited(
        "name = \"T\"\nframe = \"tail\"\nlaw = \"lighthill-strip\"",
        "name = \"T\"\nframe = \"tial\"\nlaw = \"lighthill-strip\"",
    );
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "\"tial\""));
    assert_eq!(e.field, "fluid_energy[3].frame");
    assert_mentions(&e, &["`tial` does not exist", "did you mean `tail`?"]);
}

#[test]
fn unknown_name_in_a_fluid_energy_law() {
    // `v_x` is a built-in of fluid-energy laws, `vj_x` only of force laws.
    let text = edited(
        "\"nu_0 = n_y*v_y + n_z*v_z\"",
        "\"nu_0 = n_y*vj_y + n_z*v_z\"",
    );
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "vj_y + n_z"));
    assert_eq!(e.snippet(), "vj_y");
    assert!(e.field.starts_with("fluid_energy_law[1].definitions"));
}

#[test]
fn a_fluid_energy_law_must_define_its_energy() {
    let text = edited(
        "\"T = 1/2*(M0*nu_0^2 + 2*M1*nu_0*Om + M2*Om^2)\",",
        "\"E = 1/2*(M0*nu_0^2 + 2*M1*nu_0*Om + M2*Om^2)\",",
    );
    let e = error_of(&text);
    assert_mentions(&e, &["never defines its energy `T`"]);
}

#[test]
fn a_missing_argument_of_a_fluid_energy_term() {
    let text = edited(
        "arguments = { n_y = \"1\", n_z = \"0\", Ca = \"Ca_T\", e = \"e_T\", hj = \"hj_T\", he = \"he_T\" }",
        "arguments = { n_y = \"1\", n_z = \"0\", Ca = \"Ca_T\", e = \"e_T\", hj = \"hj_T\" }",
    );
    let e = error_of(&text);
    assert_mentions(&e, &["needs the argument `he`"]);
}

#[test]
fn the_fluid_energy_scale_must_be_a_parameter() {
    let text = edited(
        "fluid_energy_scale = \"added_mass\"",
        "fluid_energy_scale = \"added_mas\"",
    );
    let e = error_of(&text);
    assert_eq!(e.field, "lagrangian.fluid_energy_scale");
    assert_mentions(&e, &["did you mean `added_mass`?"]);
}

#[test]
fn an_extending_law_needs_a_law_above_it() {
    let text = edited("extends = \"lighthill\"", "extends = \"lighthil\"");
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "\"lighthil\""));
    assert_mentions(&e, &["not defined above", "did you mean `lighthill`?"]);
}

#[test]
fn a_selector_option_maps_to_a_real_law() {
    let text = edited(
        "laws = { none = \"no-wake\" }",
        "laws = { none = \"no-wak\" }",
    );
    let e = error_of(&text);
    assert_eq!(e.field, "selector.wake_law.laws.none");
    assert_mentions(&e, &["`no-wak` does not exist", "did you mean `no-wake`?"]);
}

#[test]
fn a_preset_names_real_options() {
    let text = edited(
        "selectors = { fin_law = \"none\", wake_law = \"lighthill\" }",
        "selectors = { fin_law = \"none\", wake_law = \"lighthil\" }",
    );
    let e = error_of(&text);
    assert_eq!(e.field, "preset.reactive.selectors.wake_law");
    assert_mentions(&e, &["did you mean `lighthill`?"]);
    let text = edited(
        "parameters = { added_mass = 1 }",
        "parameters = { added_mas = 1 }",
    );
    let e = error_of(&text);
    assert_mentions(
        &e,
        &[
            "`added_mas` is not a parameter",
            "did you mean `added_mass`?",
        ],
    );
}

#[test]
fn unknown_derivation_route() {
    let text = format!("{BOXFISH_SPEC}\n[derivation]\nroute = \"lagrange\"\n");
    let e = error_of(&text);
    assert_eq!(e.line, line_of(&text, "\"lagrange\""));
    assert_eq!(e.field, "derivation.route");
    assert_mentions(
        &e,
        &["unknown route `lagrange`", "recursive", "closed-form"],
    );
}

#[test]
fn derivation_table_and_its_defaults() {
    // No table: the recursive route, stated by nobody, with the cross-check
    // for a spec of at most five frames (the boxfish has four).
    let d = Spec::parse(PATH, BOXFISH_SPEC).unwrap().derivation;
    assert_eq!(d.route, boxfish_model_spec::Route::Recursive);
    assert!(d.cross_check && !d.stated);
    let text =
        format!("{BOXFISH_SPEC}\n[derivation]\nroute = \"closed-form\"\ncross_check = false\n");
    let d = Spec::parse(PATH, &text).unwrap().derivation;
    assert_eq!(d.route, boxfish_model_spec::Route::ClosedForm);
    assert!(!d.cross_check && d.stated);
}
