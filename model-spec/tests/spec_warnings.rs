//! Warnings: a body whose principal inertias break a triangle inequality
//! still loads, and the loader says where (docs/model.md 11, "Physically
//! possible bodies"). Table I's pectoral fins are such bodies. The warnings
//! about drawing shapes (`body[i].shape`) are tests/spec_shapes.rs'; here
//! they are left out where a test is about the inequality.

use boxfish_model_spec::{BOXFISH_SPEC, BOXFISH_SPEC_PATH, CART_ARM_SPEC, Spec, SpecWarning};

/// `text` with every `from` replaced by `to` (at least one must be there).
fn edited(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "the spec no longer contains {from:?}");
    text.replace(from, to)
}

/// The triangle-inequality warnings of a spec text (those on `inertia`).
fn warnings_of(text: &str) -> Vec<SpecWarning> {
    match Spec::parse(BOXFISH_SPEC_PATH, text) {
        Ok(spec) => inertia_only(&spec.warnings),
        Err(e) => panic!("the spec was refused:\n{}", e.render()),
    }
}

fn inertia_only(warnings: &[SpecWarning]) -> Vec<SpecWarning> {
    warnings
        .iter()
        .filter(|w| w.field.ends_with(".inertia"))
        .cloned()
        .collect()
}

/// 1-based line and column of the inertia array of the body whose inertia
/// parameters are `names`, found by hand in `text`.
fn inertia_line_column(text: &str, names: [&str; 3]) -> (usize, usize) {
    let line = format!(
        "inertia = [\"{}\", \"{}\", \"{}\"]",
        names[0], names[1], names[2]
    );
    let at = text.find(&line).expect("inertia line present") + "inertia = ".len();
    let line = text[..at].matches('\n').count() + 1;
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..at].chars().count() + 1)
}

fn fields(warnings: &[SpecWarning]) -> Vec<&str> {
    warnings.iter().map(|w| w.field.as_str()).collect()
}

#[test]
fn boxfish_spec_warns_about_the_two_pectoral_fins_and_the_body_shape() {
    let spec = Spec::boxfish();
    // In the order of the file: the body's shape (its yaw inertia is far
    // below its box's), then the two fins' inertias.
    assert_eq!(
        fields(&spec.warnings),
        ["body[0].shape", "body[1].inertia", "body[2].inertia"],
        "{:#?}",
        spec.warnings
    );
    let w = &inertia_only(&spec.warnings);
    for (w, fin, names) in [
        (&w[0], "fin_L", ["I_Lx", "I_Ly", "I_Lz"]),
        (&w[1], "fin_R", ["I_Rx", "I_Ry", "I_Rz"]),
    ] {
        let array = format!("[\"{}\", \"{}\", \"{}\"]", names[0], names[1], names[2]);
        assert_eq!((w.line, w.column), inertia_line_column(BOXFISH_SPEC, names),);
        // The marker points at the array itself, not at `inertia =`.
        assert_eq!(w.snippet(), array);
        assert_eq!(w.path, BOXFISH_SPEC_PATH);
        for part in [
            format!("body `{fin}`"),
            format!("`{}` = 8.33e-5 kg m^2", names[1]),
            format!("`{}` + `{}` = 1.43e-5 kg m^2", names[0], names[2]),
        ] {
            assert!(w.message.contains(&part), "{part:?} not in {:?}", w.message);
        }
        assert!(w.help.as_deref().unwrap_or("").contains("MuJoCo"));
    }
}

#[test]
fn the_fin_warnings_are_on_the_bodies_lines() {
    // The shipped file, as it stands: the left fin's inertia is declared on
    // its own line of the `[[body]]` table named fin_L.
    let w = &inertia_only(&Spec::boxfish().warnings);
    let line = |n: usize| BOXFISH_SPEC.lines().nth(n - 1).unwrap();
    assert_eq!(
        line(w[0].line).trim(),
        "inertia = [\"I_Lx\", \"I_Ly\", \"I_Lz\"]"
    );
    assert_eq!(
        line(w[1].line).trim(),
        "inertia = [\"I_Rx\", \"I_Ry\", \"I_Rz\"]"
    );
    assert_eq!(line(w[0].line - 3).trim(), "name = \"fin_L\"");
    assert_eq!(line(w[1].line - 3).trim(), "name = \"fin_R\"");
}

#[test]
fn rendered_warning_reads_like_an_error() {
    let w = &inertia_only(&Spec::boxfish().warnings)[0];
    let r = w.render();
    let location = format!("{}:{}:{}", BOXFISH_SPEC_PATH, w.line, w.column);
    for part in [
        location.as_str(),
        "body[1].inertia",
        "inertia = [\"I_Lx\", \"I_Ly\", \"I_Lz\"]",
        "exceeds",
        "MuJoCo",
    ] {
        assert!(r.contains(part), "{part:?} not in the report:\n{r}");
    }
    // miette marks a warning with its own sign, not the error's cross.
    assert!(r.contains('⚠'), "not marked as a warning:\n{r}");
    let line = w.to_string();
    assert!(
        line.starts_with(&format!("{location}: warning: in `body[1].inertia`: ")),
        "{line}"
    );
}

#[test]
fn cart_arm_spec_has_no_warning() {
    // Its inertias pass the inequalities, and its shapes are drawn to agree
    // with them (tests/spec_shapes.rs).
    assert_eq!(Spec::cart_arm().warnings, []);
    let spec = Spec::parse("cart_arm.toml", CART_ARM_SPEC).unwrap();
    assert!(spec.warnings.is_empty());
}

#[test]
fn a_tail_that_breaks_the_inequality_is_warned_about() {
    // I_Ty = 8.01 > I_Tx + I_Tz = 0.333 + 7.0.
    let text = edited(BOXFISH_SPEC, "value = 7.68\n", "value = 7.0\n");
    let w = warnings_of(&text);
    assert_eq!(
        fields(&w),
        ["body[1].inertia", "body[2].inertia", "body[3].inertia"]
    );
    let tail = &w[2];
    assert_eq!(
        (tail.line, tail.column),
        inertia_line_column(&text, ["I_Tx", "I_Ty", "I_Tz"])
    );
    assert!(tail.message.contains("body `tail`"), "{}", tail.message);
    assert!(
        tail.message
            .contains("`I_Ty` = 8.01e-5 kg m^2 (about y) exceeds `I_Tx` + `I_Tz` = 7.333e-5"),
        "{}",
        tail.message
    );
}

#[test]
fn a_violation_about_x_or_z_is_found_too() {
    // The body's roll inertia above the sum of the other two.
    let text = edited(BOXFISH_SPEC, "value = 1045\n", "value = 1500\n");
    let w = warnings_of(&text);
    assert_eq!(fields(&w)[0], "body[0].inertia");
    assert!(w[0].message.contains("`I_bx`") && w[0].message.contains("(about x)"));
    // The tail's yaw inertia.
    let text = edited(BOXFISH_SPEC, "value = 7.68\n", "value = 9.0\n");
    let w = warnings_of(&text);
    assert_eq!(fields(&w)[2], "body[3].inertia");
    assert!(
        w[2].message.contains("`I_Tz` = 9e-5 kg m^2 (about z)"),
        "{}",
        w[2].message
    );
}

#[test]
fn a_thin_plate_on_the_boundary_is_no_warning() {
    // I_z = I_x + I_y = 0.300 + 8.33 = 8.63 (1e-5 kg m^2): a plate in the
    // fin's x-y plane, exactly on the boundary of the inequality.
    let text = edited(BOXFISH_SPEC, "value = 1.13\n", "value = 8.63\n");
    assert_eq!(warnings_of(&text), []);
    // The same plate with I_Lz written in another unit, 86.3 kg mm^2.
    let text = edited(
        BOXFISH_SPEC,
        "value = 1.13\nunit = \"1e-5 kg m^2\"\ndoc = \"left",
        "value = 86.3\nunit = \"kg mm^2\"\ndoc = \"left",
    );
    assert_eq!(fields(&warnings_of(&text)), ["body[2].inertia"]);
}

#[test]
fn just_beyond_the_boundary_warns() {
    let text = edited(BOXFISH_SPEC, "value = 1.13\n", "value = 8.6301\n");
    assert_eq!(
        fields(&warnings_of(&text)),
        ["body[1].inertia", "body[2].inertia"]
    );
}

#[test]
fn a_warning_is_no_error() {
    // The pectoral fins warn, and everything else of the spec is as before.
    let spec = Spec::boxfish();
    assert_eq!(spec.bodies.len(), 4);
    assert!((spec.parameter("I_Ly").unwrap().value - 8.33e-5).abs() < 1e-18);
    assert!((spec.parameter("I_Lz").unwrap().value - 1.13e-5).abs() < 1e-18);
}
