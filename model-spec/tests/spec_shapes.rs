//! Drawing shapes: what the shipped specs draw, the mistakes a `shape` can
//! have (each an error with file, line, column and field), the warning for
//! a shape whose inertia as a uniform solid is far from the body's, and that
//! a shape never changes anything else of the spec.

use boxfish_model_spec::{
    Axis, BOXFISH_SPEC, CART_ARM_SPEC, SHAPE_INERTIA_FACTOR, ShapeKind, Spec, SpecError,
    shape_inertia,
};

const PATH: &str = "model-spec/specs/boxfish.toml";
const CARANGIFORM: &str = include_str!("../specs/carangiform.toml");
const ANGUILLIFORM: &str = include_str!("../specs/anguilliform.toml");

/// The tail's shape as shipped; most tests edit it.
const TAIL: &str = r#"shape = { kind = "plate", size = ["e_T", "0", "(hj_T + he_T)/2"], center = ["-e_T/2", "0", "0"] }"#;

/// The boxfish spec with the tail's shape replaced by `to` (a whole line).
fn with_tail_shape(to: &str) -> String {
    assert!(BOXFISH_SPEC.contains(TAIL), "the tail's shape changed");
    BOXFISH_SPEC.replacen(TAIL, to, 1)
}

fn error_of(text: &str) -> SpecError {
    match Spec::parse(PATH, text) {
        Ok(_) => panic!("the edited spec was accepted"),
        Err(e) => e,
    }
}

/// 1-based line and column of the first `needle` in `text`, by hand.
fn line_column_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).expect("needle present");
    let line = text[..at].matches('\n').count() + 1;
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    (line, at - start + 1)
}

/// An error whose field, offending text and message are these, on the
/// tail's shape line (the one edited).
fn assert_error(text: &str, field: &str, snippet: &str, parts: &[&str]) -> SpecError {
    let e = error_of(text);
    assert_eq!(e.field, field, "{e}");
    assert_eq!(e.snippet(), snippet, "{e}");
    let tail_line = text
        .lines()
        .position(|l| l.starts_with("shape = ") && l.contains("e_T"))
        .map(|i| i + 1);
    assert_eq!(Some(e.line), tail_line, "{e}");
    let shown = format!("{e}\n{}", e.render());
    for p in parts.iter().chain(&[PATH]) {
        assert!(shown.contains(p), "message lacks {p:?}:\n{shown}");
    }
    e
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs()
}

#[test]
fn every_shipped_body_has_a_shape() {
    for (name, text) in [
        ("boxfish", BOXFISH_SPEC),
        ("cart_arm", CART_ARM_SPEC),
        ("carangiform", CARANGIFORM),
        ("anguilliform", ANGUILLIFORM),
    ] {
        let spec = Spec::parse(name, text).unwrap();
        for b in &spec.bodies {
            let shape = b
                .shape
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: {}", b.name));
            for e in shape.size.iter().chain(&shape.center) {
                // Each expression points at its own text in the file.
                assert_eq!(&text[e.span.clone()], e.text, "{name}: {}", e.field);
            }
        }
    }
}

#[test]
fn the_boxfish_is_drawn_at_its_parameters() {
    let spec = Spec::boxfish();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let body = spec.bodies[0].shape.as_ref().unwrap();
    assert_eq!(body.kind, ShapeKind::Box);
    // The box of Table I's areas holding V = m_b/rho = 3.093e-3 m^3:
    // L = V/S_xy = 3.093e-3/0.0112, w = V/S_xz = 3.093e-3/0.0305,
    // h = S_xy S_xz/V = 0.0112*0.0305/3.093e-3: 0.2762 x 0.1014 x 0.1104 m,
    // the length the spec's body_length comment names.
    let size = body.size.each_ref().map(|e| e.value(&value));
    for (got, want) in size
        .iter()
        .zip([0.276_160_714, 0.101_409_836, 0.110_442_936])
    {
        assert!((got - want).abs() < 1e-8, "{size:?}");
    }
    assert!(close(size[0] * size[1] * size[2], 3.093e-3));
    // Without `center`, the body's centre of mass, as written.
    assert_eq!(body.center.each_ref().map(|c| c.text.as_str()), ["0"; 3]);
    assert_eq!(body.center[2].field, "body[0].center_of_mass[2]");
    // The tail: a sheet of chord e_T back from its joint, mean span
    // (25 + 100)/2 mm, so its area is S_T = 8750 mm^2.
    let tail = spec.bodies[3].shape.as_ref().unwrap();
    assert_eq!(tail.kind, ShapeKind::Plate);
    let size = tail.size.each_ref().map(|e| e.value(&value));
    assert_eq!(size[1], 0.0);
    assert!(close(size[0] * size[2], 8.75e-3), "{size:?}");
    assert!(close(tail.center[0].value(&value), -0.07));
    assert_eq!(tail.center[0].field, "body[3].shape.center[0]");
    // A run's own values change the picture: --set e_T=0.2.
    let set = |n: &str| if n == "e_T" { 0.2 } else { value(n) };
    assert!(close(tail.size[0].value(&set), 0.2));
    assert!(close(tail.center[0].value(&set), -0.1));
}

#[test]
fn the_other_robots_draw_what_their_inertias_were_made_of() {
    // The carangiform head: semi-axes 125 x 30 x 50 mm (its header).
    let spec = Spec::parse("carangiform.toml", CARANGIFORM).unwrap();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let head = spec.bodies[0].shape.as_ref().unwrap();
    assert_eq!(head.kind, ShapeKind::Ellipsoid);
    let size = head.size.each_ref().map(|e| e.value(&value));
    for (got, want) in size.iter().zip([0.25, 0.06, 0.10]) {
        assert!((got - want).abs() < 1e-4, "{size:?}");
    }
    // Link 1: an elliptic cylinder 70 mm long, 35 wide, 70 tall.
    let link = spec.bodies[1].shape.as_ref().unwrap();
    assert_eq!(link.kind, ShapeKind::Cylinder(Axis::X));
    let size = link.size.each_ref().map(|e| e.value(&value));
    for (got, want) in size.iter().zip([0.07, 0.035, 0.07]) {
        assert!((got - want).abs() < 1e-4, "{size:?}");
    }
    // The eel's fin: the 80 x 50 mm plate, 4 mm thick, from its joint back.
    let spec = Spec::parse("anguilliform.toml", ANGUILLIFORM).unwrap();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let fin = spec.bodies[9].shape.as_ref().unwrap();
    let size = fin.size.each_ref().map(|e| e.value(&value));
    for (got, want) in size.iter().zip([0.08, 0.004, 0.05]) {
        assert!((got - want).abs() < 1e-9, "{size:?}");
    }
    assert!(close(fin.center[0].value(&value), -0.04));
    // The cart: the cube of I_c = m_c s^2/6 = 0.05 kg m^2, s = sqrt(0.15) m.
    let spec = Spec::cart_arm();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let cart = spec.bodies[0].shape.as_ref().unwrap();
    assert!(close(cart.size[0].value(&value), 0.15f64.sqrt()));
    assert_eq!(spec.bodies[1].shape.as_ref().unwrap().center[0].text, "l");
}

#[test]
fn only_the_boxfish_body_is_far_from_its_shape() {
    // Table I's body yaw inertia, 3.21e-3 kg m^2, is about 7 times below
    // that of a uniform 3.093 kg box of 0.276 x 0.101 x 0.110 m,
    // 3.093/12 (0.276^2 + 0.101^2) = 2.23e-2 kg m^2. Its fins come within
    // the factor (their I_y, m e^2/3 about the joint, is 4 times m e^2/12
    // about the centre, just inside it).
    let spec = Spec::boxfish();
    let shape: Vec<_> = spec
        .warnings
        .iter()
        .filter(|w| w.field.ends_with(".shape"))
        .collect();
    assert_eq!(shape.len(), 1, "{shape:#?}");
    let w = shape[0];
    assert_eq!(w.field, "body[0].shape");
    // The marker is on the shape's table, after `shape = `.
    let table = r#"{ kind = "box", size = ["m_b/rho/S_xy""#;
    assert_eq!((w.line, w.column), line_column_of(BOXFISH_SPEC, table));
    assert!(w.snippet().starts_with("{ kind = \"box\"") && w.snippet().ends_with('}'));
    for part in [
        "body `body`",
        "box shape",
        "about z",
        "`I_bz` = 3.21e-3 kg m^2",
        "6.95",
        "smaller",
        "2.231e-2 kg m^2",
        "more than 4 times",
    ] {
        assert!(w.message.contains(part), "{part:?} not in {:?}", w.message);
    }
    assert!(!w.message.contains("about x") && !w.message.contains("about y"));
    for text in [CART_ARM_SPEC, CARANGIFORM, ANGUILLIFORM] {
        assert_eq!(Spec::parse("other.toml", text).unwrap().warnings, []);
    }
}

#[test]
fn a_tail_drawn_too_tall_warns_about_x() {
    // Spanning the trailing edge's 100 mm instead of the mean 62.5 mm: about
    // x, 0.04/12*0.1^2 = 3.333e-5 kg m^2 against I_Tx = 0.333e-5, ten times.
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let spec = Spec::parse(PATH, &text).unwrap();
    let w: Vec<_> = spec
        .warnings
        .iter()
        .filter(|w| w.field == "body[3].shape")
        .collect();
    assert_eq!(w.len(), 1, "{:#?}", spec.warnings);
    for part in [
        "body `tail`",
        "about x",
        "`I_Tx` = 3.33e-6",
        "3.333e-5",
        "10.01",
        "smaller",
    ] {
        assert!(
            w[0].message.contains(part),
            "{part:?} not in {:?}",
            w[0].message
        );
    }
    // The warnings stay in the order of the file.
    let starts: Vec<usize> = spec.warnings.iter().map(|w| w.span().start).collect();
    assert!(starts.is_sorted(), "{:#?}", spec.warnings);
}

#[test]
fn the_factor_is_the_boundary() {
    // A tail plate whose I_x as a uniform solid is I_Tx times the factor,
    // then a little more: m c^2/12 = k I_Tx, c = sqrt(12 k I_Tx/m_T).
    let at = |k: f64| {
        let c = format!("sqrt(12*{k}*I_Tx/m_T)");
        let text = with_tail_shape(&format!(
            r#"shape = {{ kind = "plate", size = ["e_T", "0", "{c}"], center = ["-e_T/2", "0", "0"] }}"#
        ));
        let spec = Spec::parse(PATH, &text).unwrap();
        spec.warnings.iter().any(|w| w.field == "body[3].shape")
    };
    assert_eq!(SHAPE_INERTIA_FACTOR, 4.0);
    assert!(!at(1.0));
    assert!(!at(3.9));
    assert!(at(4.2));
    assert!(!at(1.0 / 3.9));
    assert!(at(1.0 / 4.2), "a shape far too small warns too");
}

#[test]
fn a_shape_changes_nothing_else() {
    // The shipped spec against the same spec with every shape line removed.
    let bare: String = BOXFISH_SPEC
        .lines()
        .filter(|l| !l.starts_with("shape = "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(bare, BOXFISH_SPEC);
    let (with, without) = (Spec::boxfish(), Spec::parse(PATH, &bare).unwrap());
    assert!(without.bodies.iter().all(|b| b.shape.is_none()));
    assert!(with.bodies.iter().all(|b| b.shape.is_some()));
    for (a, b) in with.bodies.iter().zip(&without.bodies) {
        assert_eq!(
            (&a.name, a.frame, &a.mass, &a.inertia, &a.center_of_mass),
            (&b.name, b.frame, &b.mass, &b.inertia, &b.center_of_mass)
        );
    }
    assert_eq!(with.parameters, without.parameters);
    assert_eq!(with.frames, without.frames);
    assert_eq!(with.forces, without.forces);
    assert_eq!(with.fluid_energies.len(), without.fluid_energies.len());
    assert_eq!(with.presets, without.presets);
    assert_eq!(with.derivation, without.derivation);
}

#[test]
fn the_loader_and_the_function_agree() {
    // The warning's numbers are shape_inertia's: the boxfish body's box.
    let spec = Spec::boxfish();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    let body = spec.bodies[0].shape.as_ref().unwrap();
    let size = body.size.each_ref().map(|e| e.value(&value));
    let i = shape_inertia(&body.kind, size, [0.0; 3], value("m_b"));
    assert!(close(
        i[2],
        3.093 / 12.0 * (size[0].powi(2) + size[1].powi(2))
    ));
    let ratio = i[2] / value("I_bz");
    assert!((ratio - 6.95).abs() < 1e-3, "{ratio}");
}

// ------------------------------------------------------------------ errors

#[test]
fn unknown_kind() {
    let text = with_tail_shape(
        r#"shape = { kind = "plates", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let e = assert_error(
        &text,
        "body[3].shape.kind",
        "\"plates\"",
        &[
            "unknown shape kind `plates`",
            "`box`, `ellipsoid`, `cylinder`, `plate`",
        ],
    );
    assert_eq!(e.help.as_deref(), Some("did you mean `plate`?"));
}

#[test]
fn a_cylinder_needs_its_axis() {
    let text = with_tail_shape(
        r#"shape = { kind = "cylinder", size = ["e_T", "0.01", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let e = assert_error(
        &text,
        "body[3].shape.axis",
        "\"cylinder\"",
        &["needs the axis"],
    );
    assert!(e.help.unwrap().contains("axis = \"x\""));
    let text = with_tail_shape(
        r#"shape = { kind = "cylinder", axis = "w", size = ["e_T", "0.01", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(&text, "body[3].shape.axis", "\"w\"", &["`x`, `y` or `z`"]);
    // With its axis it loads, along x.
    let text = with_tail_shape(
        r#"shape = { kind = "cylinder", axis = "x", size = ["e_T", "0.01", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let spec = Spec::parse(PATH, &text).unwrap();
    assert_eq!(
        spec.bodies[3].shape.as_ref().unwrap().kind,
        ShapeKind::Cylinder(Axis::X)
    );
}

#[test]
fn only_a_cylinder_has_an_axis() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", axis = "z", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.axis",
        "\"z\"",
        &["only a cylinder has an axis"],
    );
}

#[test]
fn three_sizes_and_three_centre_components() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.size",
        r#"["e_T", "he_T"]"#,
        &["expected the 3 full extents", "found 2"],
    );
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.center",
        r#"["-e_T/2", "0"]"#,
        &["found 2"],
    );
}

#[test]
fn a_name_that_is_not_a_parameter() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_t", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let e = assert_error(
        &text,
        "body[3].shape.size[0]",
        "e_t",
        &["`e_t` is not a parameter"],
    );
    assert_eq!(e.help.as_deref(), Some("did you mean `e_T`?"));
    let (line, column) = line_column_of(&text, "e_t\"");
    assert_eq!((e.line, e.column), (line, column));
    // A coordinate moves; a shape reads only parameters.
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0.01 + Z"] }"#,
    );
    let e = assert_error(
        &text,
        "body[3].shape.center[2]",
        "Z",
        &["`Z` is not a parameter"],
    );
    let (line, column) = line_column_of(&text, "+ Z\"]");
    assert_eq!((e.line, e.column), (line, column + 2));
}

#[test]
fn an_expression_that_does_not_parse() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T*"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let e = error_of(&text);
    assert_eq!(e.field, "body[3].shape.size[2]");
    assert!(e.message.contains("malformed expression"), "{e}");
    // The column is the end of the expression, inside the quotes.
    let (line, column) = line_column_of(&text, "he_T*\"");
    assert_eq!((e.line, e.column), (line, column + "he_T*".len()));
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "hypot(he_T)"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.size[2]",
        "hypot",
        &["unknown function `hypot`"],
    );
}

#[test]
fn sizes_are_positive_at_the_defaults() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["-e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.size[0]",
        "-e_T",
        &["-0.14 m at the spec's defaults", "must be positive"],
    );
    // A plate may be flat along one axis, not two.
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "0"], center = ["-e_T/2", "0", "0"] }"#,
    );
    let e = assert_error(
        &text,
        "body[3].shape.size[2]",
        "0",
        &["flat along one axis only"],
    );
    assert!(e.message.contains("body[3].shape.size[1]"), "{e}");
    // Nothing else may be flat.
    let text = with_tail_shape(
        r#"shape = { kind = "box", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(
        &text,
        "body[3].shape.size[1]",
        "0",
        &["0 m at the spec's defaults"],
    );
    // A size that is no number at the defaults (0/0) is not positive either.
    let text = with_tail_shape(
        r#"shape = { kind = "box", size = ["e_T", "d/d", "he_T"], center = ["-e_T/2", "0", "0"] }"#,
    );
    assert_error(&text, "body[3].shape.size[1]", "d/d", &["NaN m"]);
    // Nor may a centre be.
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "1/d", "0"] }"#,
    );
    assert_error(&text, "body[3].shape.center[1]", "1/d", &["must be finite"]);
}

#[test]
fn unknown_keys_in_a_shape() {
    let text = with_tail_shape(
        r#"shape = { kind = "plate", size = ["e_T", "0", "he_T"], center = ["-e_T/2", "0", "0"], colour = "red" }"#,
    );
    let e = error_of(&text);
    assert!(e.message.contains("unknown field `colour`"), "{e}");
    assert_eq!((e.line, e.column), line_column_of(&text, "colour"));
    assert_eq!(e.field, "body[3].shape");
    // A shape needs its size.
    let text = with_tail_shape(r#"shape = { kind = "plate", center = ["-e_T/2", "0", "0"] }"#);
    let e = error_of(&text);
    assert!(e.message.contains("missing field `size`"), "{e}");
    assert_eq!(e.field, "body[3].shape");
    assert_eq!(
        e.line,
        line_column_of(&text, "shape = { kind = \"plate\", center").0
    );
}

#[test]
fn a_shape_as_its_own_table() {
    // `[body.shape]` under a `[[body]]` is the same shape.
    let text = BOXFISH_SPEC.replacen(
        &format!("{TAIL}\n"),
        "\n[body.shape]\nkind = \"plate\"\nsize = [\"e_T\", \"0\", \"(hj_T + he_T)/2\"]\ncenter = [\"-e_T/2\", \"0\", \"0\"]\n",
        1,
    );
    assert_ne!(text, BOXFISH_SPEC);
    let spec = Spec::parse(PATH, &text).unwrap();
    let (a, b) = (
        spec.bodies[3].shape.as_ref().unwrap(),
        Spec::boxfish().bodies[3].shape.clone().unwrap(),
    );
    assert_eq!(a.kind, b.kind);
    let texts = |s: &boxfish_model_spec::Shape| s.size.each_ref().map(|e| e.text.clone());
    assert_eq!(texts(a), texts(&b));
    for e in a.size.iter().chain(&a.center) {
        assert_eq!(&text[e.span.clone()], e.text);
    }
}
