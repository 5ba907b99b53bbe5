//! The robot imported from a URDF that nobody here wrote (the Franka Panda
//! arm, `model-spec/specs/panda.toml`, docs/exchange.md), run by the
//! simulator in vacuum through the generic model interface: its links turned
//! by fixed rotations and carrying products of inertia, so these runs
//! exercise both through the generated code. Every expected value is a law
//! of mechanics.

use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Sample};
use boxfish_model::Point;
use boxfish_tests::{Rng, simulate, tight};

fn panda() -> Robot {
    Robot::new("panda").expect("a shipped spec")
}

fn momenta(m: &Robot, s: &Sample) -> Vec<f64> {
    let n = m.info().n();
    let x = Point {
        q: &s.y[..n],
        qd: &s.y[n..2 * n],
        u: &s.signals.theta,
        ud: &s.signals.thetad,
        udd: &s.signals.thetadd,
    };
    let mut p = vec![0.0; n];
    m.equations.momenta(&x, &mut p);
    p
}

/// The robot's mass: its bodies' mass parameters, summed.
fn total_mass(m: &Robot) -> f64 {
    let t = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == "panda")
        .expect("a shipped spec");
    let spec = boxfish_model_spec::Spec::parse(t.spec_path, t.spec).expect("it parses");
    spec.bodies
        .iter()
        .map(|b| m.parameter(&b.mass).expect("a mass parameter"))
        .sum()
}

/// The momentum the motion is measured against: `sqrt(2 m T)`, with `m`
/// the robot's mass and `T` its kinetic energy.
fn momentum_scale(mass: f64, energy: f64) -> f64 {
    (2.0 * mass * energy).sqrt()
}

fn index(m: &Robot, name: &str) -> usize {
    m.info().coordinate(name).expect("a floating base")
}

/// Kinetic energy, the linear momenta and the Noether momentum of a
/// rotation about earth Z through the origin, `-Y p_X + X p_Y + p_psi`.
fn constants(m: &Robot, s: &Sample) -> (f64, [f64; 3], f64) {
    let n = m.info().n();
    let p = momenta(m, s);
    let [x, y, z, psi] = ["X", "Y", "Z", "psi"].map(|c| index(m, c));
    (
        m.kinetic_energy(&s.y[..n], &s.y[n..2 * n], &s.signals),
        [p[x], p[y], p[z]],
        -s.y[y] * p[x] + s.y[x] * p[y] + p[psi],
    )
}

#[test]
fn the_tumbling_arm_keeps_its_energy_and_momenta() {
    // Joints still: one rigid body, thrown.
    let m = panda();
    let mass = total_mass(&m);
    let n = m.info().n();
    let mut rng = Rng::new(11);
    let (mut energy, mut linear, mut angular) = (0.0f64, 0.0f64, 0.0f64);
    let mut scale = 0.0f64;
    for _ in 0..3 {
        let init = Initial {
            q: (0..n).map(|_| rng.sym(0.4)).collect(),
            qd: (0..n).map(|_| rng.sym(0.5)).collect(),
        };
        let r = simulate(&m, m.still_gait(), &init, &tight(2.0));
        let (e0, p0, l0) = constants(&m, &r.samples[0]);
        assert!(e0 > 1e-2, "a trivial initial state");
        scale = scale.max(momentum_scale(mass, e0));
        for s in &r.samples {
            let (e, p, l) = constants(&m, s);
            energy = energy.max((e - e0).abs() / e0);
            linear = linear.max((0..3).map(|k| (p[k] - p0[k]).abs()).fold(0.0, f64::max));
            angular = angular.max((l - l0).abs());
        }
    }
    eprintln!(
        "panda, joints still (3 x 2 s): energy drift {energy:.1e} (relative), linear momentum {linear:.1e} kg m/s, Z angular momentum {angular:.1e} kg m^2/s, against sqrt(2 m T) = {scale:.2} kg m/s"
    );
    assert!(energy < 1e-8, "energy drifted by {energy:e}");
    // Momenta within 1e-9 of the motion's own (a metre of lever for L_Z).
    assert!(
        linear < 1e-9 * scale,
        "linear momentum changed by {linear:e}"
    );
    assert!(
        angular < 1e-9 * scale,
        "angular momentum changed by {angular:e}"
    );
}

#[test]
fn the_arm_moving_its_joints_from_rest_keeps_its_momenta_zero() {
    // The joints driven (every joint 20 deg at 1 Hz): internal forces
    // only, so the momenta stay zero while the base recoils.
    let m = panda();
    let mass = total_mass(&m);
    let n = m.info().n();
    let gait = boxfish::catalog::builtin("panda", "forward")
        .unwrap()
        .unwrap()
        .gait;
    let r = simulate(&m, gait, &Initial::zero(n), &tight(2.0));
    let (mut linear, mut angular, mut recoil) = (0.0f64, 0.0f64, 0.0f64);
    let mut scale = 0.0f64;
    let psi = index(&m, "psi");
    for s in &r.samples {
        let (e, p, l) = constants(&m, s);
        scale = scale.max(momentum_scale(mass, e));
        linear = linear.max(p.iter().fold(0.0, |a, v| a.max(v.abs())));
        angular = angular.max(l.abs());
        recoil = recoil.max(s.y[psi].abs());
    }
    eprintln!(
        "panda, joints driven from rest (2 s): max |p_XYZ| {linear:.1e} kg m/s, max |L_Z| {angular:.1e} kg m^2/s, against sqrt(2 m T) up to {scale:.2} kg m/s; base yaw up to {recoil:.2e} rad"
    );
    assert!(
        recoil > 1e-3,
        "the base did not recoil: the test would be vacuous"
    );
    assert!(
        linear < 1e-9 * scale,
        "the linear momentum reached {linear:e}"
    );
    assert!(
        angular < 1e-9 * scale,
        "the angular momentum reached {angular:e}"
    );
}
