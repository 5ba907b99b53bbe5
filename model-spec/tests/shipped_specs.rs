//! The shipped specs parse, and their parameters come out in SI.

use boxfish_model_spec::Spec;

#[test]
fn boxfish_spec_is_valid_and_in_si() {
    let spec = Spec::boxfish();
    assert_eq!(spec.coordinates.len(), 6);
    assert_eq!(spec.inputs.len(), 3);
    assert_eq!(spec.frames.len(), 4);
    assert_eq!(spec.bodies.len(), 4);
    assert_eq!(spec.forces.len(), 4);
    // 5600 mm^2 and 1049e-5 kg m^2 in SI.
    assert!((spec.parameter("S_L").unwrap().value - 5.6e-3).abs() < 1e-15);
    assert!((spec.parameter("I_by").unwrap().value - 1.049e-2).abs() < 1e-15);
    let fin = &spec.forces[0];
    assert_eq!(fin.selector.as_deref(), Some("fin_law"));
    assert_eq!(fin.laws.len(), 2);
}

#[test]
fn cart_arm_spec_is_valid() {
    let spec = Spec::cart_arm();
    assert_eq!(spec.coordinates.len(), 3);
    assert!((spec.parameter("m_a").unwrap().value - 0.3).abs() < 1e-15);
    assert!((spec.parameter("I_a").unwrap().value - 4e-6).abs() < 1e-18);
}
