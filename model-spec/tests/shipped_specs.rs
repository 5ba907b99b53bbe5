//! The shipped specs parse, and their parameters come out in SI.

use boxfish_model_spec::Spec;

#[test]
fn boxfish_spec_is_valid_and_in_si() {
    let spec = Spec::boxfish();
    assert_eq!(spec.coordinates.len(), 6);
    assert_eq!(spec.inputs.len(), 3);
    assert_eq!(spec.frames.len(), 4);
    assert_eq!(spec.bodies.len(), 4);
    // Three fins, the body drag, three wake forces.
    assert_eq!(spec.forces.len(), 7);
    // 5600 mm^2 and 1049e-5 kg m^2 in SI.
    assert!((spec.parameter("S_L").unwrap().value - 5.6e-3).abs() < 1e-15);
    assert!((spec.parameter("I_by").unwrap().value - 1.049e-2).abs() < 1e-15);
    let fin = &spec.forces[0];
    assert_eq!(fin.selector.as_deref(), Some("fin_law"));
    assert_eq!(fin.laws.len(), 3);
    // Option `none` of each selector maps to its own zero-force law.
    let fin_law = &spec.selectors[0];
    assert_eq!(fin_law.options, ["quasi-steady", "paper", "none"]);
    assert_eq!(fin_law.laws, ["quasi-steady", "paper", "no-fin-force"]);
    assert_eq!(spec.selectors[1].laws, ["no-wake", "lighthill"]);
    // The extending law keeps the base's lines, with the force replaced in place.
    let law = |n: &str| spec.force_laws.iter().find(|l| l.name == n).unwrap();
    let (base, none) = (law("quasi-steady"), law("no-fin-force"));
    assert_eq!(none.arguments, base.arguments);
    assert_eq!(none.observed, base.observed);
    assert_eq!(none.definitions.len(), base.definitions.len());
    for (a, b) in none.definitions.iter().zip(&base.definitions) {
        assert_eq!(a.name, b.name);
        if a.name.starts_with("F_") {
            assert_eq!(a.expression, "0");
        } else {
            assert_eq!(a.expression, b.expression);
        }
    }
    // 3d: one Kirchhoff body term and three strips, all switched by added_mass.
    assert_eq!(spec.fluid_energy_scale.as_deref(), Some("added_mass"));
    let frames: Vec<&str> = spec
        .fluid_energies
        .iter()
        .map(|e| spec.frames[e.frame].name.as_str())
        .collect();
    assert_eq!(frames, ["body", "fin_L", "fin_R", "tail"]);
    assert_eq!(spec.parameter("added_mass").unwrap().value, 0.0);
    let presets: Vec<&str> = spec.presets.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        presets,
        ["added-mass", "added-mass-wake", "default", "reactive"]
    );
    let reactive = spec.presets.iter().find(|p| p.name == "reactive").unwrap();
    assert_eq!(reactive.parameters, [("added_mass".to_string(), 1.0)]);
    assert_eq!(
        reactive.selectors,
        [
            ("fin_law".to_string(), "none".to_string()),
            ("wake_law".to_string(), "lighthill".to_string())
        ]
    );
}

#[test]
fn cart_arm_spec_is_valid() {
    let spec = Spec::cart_arm();
    assert_eq!(spec.coordinates.len(), 3);
    assert!((spec.parameter("m_a").unwrap().value - 0.3).abs() < 1e-15);
    assert!((spec.parameter("I_a").unwrap().value - 4e-6).abs() < 1e-18);
}
