//! The carangiform robot's spec parses, describes the robot it says it
//! does, and its bodies are physically possible: positive masses, and
//! inertias that satisfy the triangle inequalities of a rigid body.

use boxfish_model_spec::Spec;

const PATH: &str = "model-spec/specs/carangiform.toml";
const TEXT: &str = include_str!("../specs/carangiform.toml");

fn spec() -> Spec {
    match Spec::parse(PATH, TEXT) {
        Ok(s) => s,
        Err(e) => panic!("the carangiform spec is not valid:\n{}", e.render()),
    }
}

fn value(spec: &Spec, name: &str) -> f64 {
    spec.parameter(name)
        .unwrap_or_else(|| panic!("no parameter `{name}`"))
        .value
}

#[test]
fn carangiform_spec_is_valid() {
    let spec = spec();
    assert_eq!(spec.name, "carangiform");
    let names = |v: &[boxfish_model_spec::Variable]| -> Vec<String> {
        v.iter().map(|x| x.name.clone()).collect()
    };
    assert_eq!(
        names(&spec.coordinates),
        ["X", "Y", "Z", "phi", "theta", "psi"]
    );
    assert_eq!(names(&spec.inputs), ["theta_1", "theta_2", "theta_3"]);
    assert_eq!(spec.frames.len(), 4);
    assert_eq!(spec.bodies.len(), 4);
    // Three link plates and the head's drag.
    assert_eq!(spec.forces.len(), 4);
    for f in &spec.forces[..3] {
        assert_eq!(f.selector.as_deref(), Some("fin_law"));
        assert_eq!(spec.force_laws[f.laws[0]].name, "quasi-steady");
    }
    assert_eq!(spec.force_laws[spec.forces[3].laws[0]].name, "body-drag");
    // 4900 mm^2 and 284.7e-5 kg m^2 in SI.
    assert!((value(&spec, "S_1") - 4.9e-3).abs() < 1e-15);
    assert!((value(&spec, "I_hy") - 2.847e-3).abs() < 1e-15);
}

#[test]
fn tail_is_a_chain_of_yawing_links() {
    let spec = spec();
    let head = spec.frame_index("head").unwrap();
    assert_eq!(spec.frames[head].parent, None);
    let mut parent = head;
    for (k, name) in ["link1", "link2", "link3"].iter().enumerate() {
        let i = spec.frame_index(name).unwrap();
        let f = &spec.frames[i];
        assert_eq!(
            f.parent,
            Some(parent),
            "{name} hangs from the previous frame"
        );
        assert_eq!(f.rotations.len(), 1);
        assert_eq!(f.rotations[0].axis, boxfish_model_spec::Axis::Z);
        assert_eq!(f.rotations[0].angle, format!("theta_{}", k + 1));
        // Each joint lies behind its parent's origin, on its x axis.
        let offset: Vec<f64> = f
            .offset
            .iter()
            .map(|t| t.coefficient * t.symbol.as_deref().map_or(1.0, |s| value(&spec, s)))
            .collect();
        assert!(offset[0] < 0.0 && offset[1] == 0.0 && offset[2] == 0.0);
        parent = i;
    }
}

#[test]
fn bodies_are_physically_possible() {
    let spec = spec();
    let mut total = 0.0;
    for b in &spec.bodies {
        let m = value(&spec, &b.mass);
        assert!(m > 0.0, "body {} has mass {m}", b.name);
        total += m;
        let [ix, iy, iz] = [0, 1, 2].map(|k| value(&spec, &b.inertia[k]));
        for (a, o1, o2) in [(ix, iy, iz), (iy, iz, ix), (iz, ix, iy)] {
            assert!(a > 0.0, "body {}: inertia {a} is not positive", b.name);
            assert!(
                a <= o1 + o2,
                "body {}: principal inertia {a} exceeds the sum of the others {o1} + {o2}",
                b.name
            );
        }
    }
    // A 0.4-0.6 m robot fish of about a kilogram.
    assert!((0.8..1.3).contains(&total), "total mass {total} kg");
    // Head 250 mm (joint 1 at its rear end, c = -125 mm), links 1 and 2,
    // and the caudal link's 80 mm chord (the spec's header).
    let length = -2.0 * value(&spec, "c") + value(&spec, "e_1") + value(&spec, "e_2") + 0.080;
    assert!((0.4..0.6).contains(&length), "length {length} m");
}

#[test]
fn neutral_buoyancy_as_documented() {
    // Each mass is the water its documented shape displaces.
    let spec = spec();
    let rho = value(&spec, "rho");
    let pi = std::f64::consts::PI;
    let shapes = [
        ("m_h", 4.0 / 3.0 * pi * 0.125 * 0.030 * 0.050),
        ("m_1", pi / 4.0 * 0.035 * 0.070 * 0.070),
        ("m_2", pi / 4.0 * 0.025 * 0.050 * 0.060),
        ("m_3", value(&spec, "S_3") * 0.006),
    ];
    for (name, volume) in shapes {
        let m = value(&spec, name);
        assert!(
            (m - rho * volume).abs() < 1e-3 * m,
            "{name} = {m} kg, displaced water {} kg",
            rho * volume
        );
    }
}
