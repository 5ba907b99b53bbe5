//! spec -> URDF -> spec: the imported spec has the same rigid-body
//! equations as the original, checked with the numeric reference (the
//! Lagrangian, `M` and the forcing at random states, joint angles and
//! rates; the water off, since a URDF has none).

use boxfish_exchange::{ImportOptions, RigidRobot, spec_from_urdf, urdf};
use boxfish_model_spec::Spec;
use boxfish_reference::reference::Reference;

/// A small deterministic generator (xorshift), numbers in [-a, a].
struct Numbers(u64);

impl Numbers {
    fn next(&mut self, a: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        a * (2.0 * (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
    }
    fn many(&mut self, n: usize, a: f64) -> Vec<f64> {
        (0..n).map(|_| self.next(a)).collect()
    }
}

fn round_trip(spec: &Spec, sets: &[(&str, f64)], free: &[&str]) -> f64 {
    let value = |n: &str| {
        sets.iter()
            .find(|(k, _)| *k == n)
            .map(|(_, v)| *v)
            .or_else(|| spec.parameter(n).map(|p| p.value))
            .unwrap_or(f64::NAN)
    };
    let robot = RigidRobot::new(spec, &value).unwrap();
    let text = urdf::write(&robot, "the test").unwrap();
    let options = ImportOptions {
        name: format!("{}_again", spec.name),
        free: free.iter().map(|s| s.to_string()).collect(),
    };
    let imported = spec_from_urdf("exported.urdf", &text, &options).unwrap();
    let again =
        Spec::parse("imported.toml", &imported).unwrap_or_else(|e| panic!("{e}\n{imported}"));
    let names = |s: &Spec| -> (Vec<String>, Vec<String>) {
        (
            s.coordinates.iter().map(|c| c.name.clone()).collect(),
            s.inputs.iter().map(|c| c.name.clone()).collect(),
        )
    };
    assert_eq!(
        names(&again),
        names(spec),
        "the same coordinates and inputs, in order"
    );
    let mut original = Reference::new(spec).unwrap();
    for (k, v) in sets {
        original.set_parameter(k, *v).unwrap();
    }
    let imported = Reference::new(&again).unwrap();
    let (n, m) = (original.n(), original.m());
    let mut rng = Numbers(0x9e37_79b9_7f4a_7c15);
    let mut worst: f64 = 0.0;
    let relative = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
    for _ in 0..20 {
        let (q, qd) = (rng.many(n, 0.6), rng.many(n, 1.0));
        let (u, ud, udd) = (rng.many(m, 0.6), rng.many(m, 2.0), rng.many(m, 5.0));
        let l = original.lagrangian(&q, &qd, &u, &ud);
        worst = worst.max(relative(imported.lagrangian(&q, &qd, &u, &ud), l, l.abs()));
        let (ma, fa) = original.dynamics(&q, &qd, &u, &ud, &udd);
        let (mb, fb) = imported.dynamics(&q, &qd, &u, &ud, &udd);
        let scale = ma.amax();
        worst = worst.max((&ma - &mb).amax() / scale);
        let fscale = fa.amax().max(1e-300);
        worst = worst.max((&fa - &fb).amax() / fscale);
    }
    worst
}

#[test]
fn the_boxfish_comes_back_with_its_equations() {
    let spec = Spec::boxfish();
    let value = |n: &str| spec.parameter(n).unwrap().value;
    // Thin-plate fins (Table I's break the triangle inequality) and no water.
    let sets = [
        ("I_Lz", value("I_Lx") + value("I_Ly")),
        ("I_Rz", value("I_Rx") + value("I_Ry")),
        ("added_mass", 0.0),
    ];
    let worst = round_trip(&spec, &sets, &[]);
    assert!(worst < 1e-12, "largest relative difference {worst:e}");
}

#[test]
fn the_carangiform_fish_and_the_cart_come_back_with_their_equations() {
    let carangiform = Spec::parse(
        "carangiform",
        include_str!("../../../model-spec/specs/carangiform.toml"),
    )
    .unwrap();
    let worst = round_trip(&carangiform, &[], &[]);
    assert!(worst < 1e-12, "carangiform: {worst:e}");
    let worst = round_trip(&Spec::cart_arm(), &[], &["X", "Y", "psi"]);
    assert!(worst < 1e-12, "cart_arm: {worst:e}");
}

#[test]
fn what_a_spec_cannot_hold_is_an_error_naming_the_element_and_line() {
    let turned = r#"<robot name="r">
  <link name="a"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="continuous">
    <parent link="a"/><child link="b"/><origin xyz="0 0 0" rpy="0 0 1.5"/><axis xyz="0 0 1"/>
  </joint>
</robot>"#;
    // A turned joint and products of inertia are what a spec holds now.
    let spec = spec_from_urdf("r.urdf", turned, &ImportOptions::default()).unwrap();
    assert!(
        spec.contains("rotations = [[\"z\", \"j_yaw\"], [\"z\", \"j\"]]"),
        "{spec}"
    );
    let skew = turned.replace(
        "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n  <joint",
        "ixy=\"0.2\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n  <joint",
    );
    let spec = spec_from_urdf("r.urdf", &skew, &ImportOptions::default()).unwrap();
    assert!(
        spec.contains("products = [\"I_b_xy\", \"I_b_xz\", \"I_b_yz\"]"),
        "{spec}"
    );
    let planar = turned.replace("type=\"continuous\"", "type=\"planar\"");
    let e = spec_from_urdf("r.urdf", &planar, &ImportOptions::default()).unwrap_err();
    assert!(e.starts_with("r.urdf:4: joint `j` is Planar"), "{e}");
    let looped = turned.replace(
        "</robot>",
        "<joint name=\"k\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
    );
    let e = spec_from_urdf("r.urdf", &looped, &ImportOptions::default()).unwrap_err();
    assert!(
        e.contains("joint `k`: link `b` is already the child of joint `j`"),
        "{e}"
    );
    let e = spec_from_urdf(
        "r.urdf",
        turned,
        &ImportOptions {
            free: vec!["nope".into()],
            ..Default::default()
        },
    )
    .unwrap_err();
    assert_eq!(e, "--free nope: r.urdf has no joint `nope`");
}

#[test]
fn a_free_joint_asks_for_the_closed_form_route() {
    // A free joint is a coordinate below the root frame, which the recursive
    // route does not take: the import says so in the spec it writes.
    let robot = r#"<robot name="r">
  <link name="a"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 0"/><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="continuous">
    <parent link="a"/><child link="b"/><origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
</robot>"#;
    let prescribed = spec_from_urdf("r.urdf", robot, &ImportOptions::default()).unwrap();
    assert!(!prescribed.contains("[derivation]"), "{prescribed}");
    let free = ImportOptions {
        free: vec!["j".into()],
        ..Default::default()
    };
    let text = spec_from_urdf("r.urdf", robot, &free).unwrap();
    let spec = Spec::parse("r.toml", &text).unwrap();
    assert_eq!(
        spec.derivation.route,
        boxfish_model_spec::Route::ClosedForm,
        "{text}"
    );
}
