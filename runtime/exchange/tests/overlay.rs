//! The water added to an imported robot (`--forces`): the shipped example
//! fish is its URDF and its overlay imported together, and a mistake in an
//! overlay is reported in the overlay's own file and line.

use boxfish_exchange::{ImportOptions, spec_from_urdf, with_overlay};
use boxfish_model_spec::Spec;

const URDF_PATH: &str = "model-spec/imports/urdf_fish.urdf";
const FORCES_PATH: &str = "model-spec/imports/urdf_fish.forces.toml";
const SPEC_PATH: &str = "model-spec/specs/urdf_fish.toml";
const URDF: &str = include_str!("../../../model-spec/imports/urdf_fish.urdf");
const FORCES: &str = include_str!("../../../model-spec/imports/urdf_fish.forces.toml");
const SHIPPED: &str = include_str!("../../../model-spec/specs/urdf_fish.toml");

fn imported() -> String {
    let options = ImportOptions {
        name: "urdf_fish".into(),
        free: Vec::new(),
    };
    spec_from_urdf(URDF_PATH, URDF, &options).unwrap()
}

#[test]
fn the_shipped_fish_is_its_urdf_and_its_water_imported() {
    let text = with_overlay(SPEC_PATH, &imported(), FORCES_PATH, FORCES).unwrap();
    assert!(
        text == SHIPPED,
        "{SPEC_PATH} differs from `boxfish import {URDF_PATH} --forces {FORCES_PATH} --out {SPEC_PATH}`: run it again"
    );
    let spec = Spec::parse(SPEC_PATH, &text).unwrap();
    assert!(spec.warnings.is_empty(), "{:?}", spec.warnings);
    let names: Vec<&str> = spec.forces.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["peduncle", "fin", "hull"]);
    // The battery's fixed joint folds it into the hull: three bodies, the
    // hull's mass both links', its centre of mass between them.
    assert_eq!(spec.bodies.len(), 3);
    let m = spec.parameter("m_hull").unwrap().value;
    assert!((m - 1.1).abs() < 1e-15, "{m}");
    let cx = spec.bodies[0].center_of_mass[0].coefficient;
    assert!((cx - 0.3 * 0.03 / 1.1).abs() < 1e-15, "{cx}");
    // Each visual box is the body's drawing shape.
    assert!(spec.bodies.iter().all(|b| b.shape.is_some()));
}

#[test]
fn a_mistake_in_the_overlay_is_shown_in_the_overlay() {
    let wrong = FORCES.replace("frame = \"caudal_fin\"", "frame = \"caudal\"");
    let e = with_overlay(SPEC_PATH, &imported(), FORCES_PATH, &wrong).unwrap_err();
    let line = wrong
        .lines()
        .position(|l| l.contains("frame = \"caudal\""))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("{FORCES_PATH}:{line}")), "{e}");
    assert!(e.contains("caudal"), "{e}");
    let e = with_overlay(SPEC_PATH, &imported(), "w.toml", "[model]\nname = \"x\"\n").unwrap_err();
    assert!(
        e.starts_with("w.toml:1: `[model]`: the URDF gives the model"),
        "{e}"
    );
}
