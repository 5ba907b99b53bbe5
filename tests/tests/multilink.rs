//! The physics checks of docs/model.md 8 for the multi-link robots, the
//! carangiform fish and the anguilliform robot (the eel), through the
//! runtime's generic model interface only (no typed access: what any new
//! spec gets). Every expected value is a law of mechanics, never an output
//! of the code under test.

use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Sample, run};
use boxfish_model::Point;
use boxfish_model_spec::Spec;
use boxfish_tests::{DEG, Rng, simulate, tight};

/// The chains checked: each yaws its links about z, symmetric about its
/// x-z plane, with plate laws and body drag that `rho = 0` switches off.
/// `urdf_fish` is imported from a URDF with an overlay of force laws
/// (model-spec/imports/), its hull carrying products of inertia.
const MODELS: [&str; 3] = ["carangiform", "anguilliform", "urdf_fish"];

fn model(name: &str) -> Robot {
    Robot::new(name).expect("a shipped spec")
}

/// With rho = 0 every fluid force of these robots (plates and body drag) is off.
fn dry(name: &str) -> Robot {
    let mut m = model(name);
    m.set_parameter("rho", 0.0).unwrap();
    m
}

fn index(model: &Robot, name: &str) -> usize {
    model.info().coordinate(name).expect("a floating head")
}

/// The state of a sample as the generated code takes it.
fn point<'a>(model: &Robot, s: &'a Sample) -> Point<'a> {
    let n = model.info().n();
    Point {
        q: &s.y[..n],
        qd: &s.y[n..2 * n],
        u: &s.signals.theta,
        ud: &s.signals.thetad,
        udd: &s.signals.thetadd,
    }
}

/// The generalized momenta dL/dqd at a sample, from the generated code.
fn momenta(model: &Robot, s: &Sample) -> Vec<f64> {
    let mut p = vec![0.0; model.info().n()];
    model.equations.momenta(&point(model, s), &mut p);
    p
}

/// The system's centre of mass from the observed centres of mass of the
/// bodies, each weighted by the mass parameter its spec names.
fn system_cm(model: &Robot, spec: &Spec, s: &Sample) -> [f64; 3] {
    let info = model.info();
    let (mut total, mut cm) = (0.0, [0.0; 3]);
    for b in &spec.bodies {
        let m = model
            .parameter(b.mass.trim())
            .expect("a body's mass is a parameter");
        let at = info
            .observed_offset(&format!("cm_{}", b.name))
            .expect("observed centre of mass");
        for (k, c) in cm.iter_mut().enumerate() {
            *c += m * s.observed[at + k];
        }
        total += m;
    }
    cm.map(|c| c / total)
}

fn spec(name: &str) -> Spec {
    let t = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == name)
        .expect("a shipped spec");
    Spec::parse(t.spec_path, t.spec).expect("the shipped spec parses")
}

#[test]
fn fluid_off_joints_still_conserve_energy_and_momenta() {
    for name in MODELS {
        energy_and_momenta(name);
    }
}

fn energy_and_momenta(name: &str) {
    // A free rigid chain: kinetic energy, the linear momenta p_X, p_Y, p_Z
    // and the Noether momentum of a rotation about earth Z through the
    // origin, -Y p_X + X p_Y + p_psi, are constants of the motion.
    let m = dry(name);
    let (x, y, psi) = (index(&m, "X"), index(&m, "Y"), index(&m, "psi"));
    let n = m.info().n();
    let mut rng = Rng::new(5);
    let mut worst = [0.0f64; 3];
    for case in 0..3 {
        let init = Initial {
            q: (0..n)
                .map(|i| if i >= 3 { rng.sym(0.3) } else { rng.sym(0.5) })
                .collect(),
            qd: (0..n).map(|_| rng.sym(0.3)).collect(),
        };
        let r = simulate(&m, m.still_gait(), &init, &tight(3.0));
        let energy = |s: &Sample| m.kinetic_energy(&s.y[..n], &s.y[n..2 * n], &s.signals);
        let noether = |s: &Sample| {
            let p = momenta(&m, s);
            -s.y[y] * p[x] + s.y[x] * p[y] + p[psi]
        };
        let first = &r.samples[0];
        let (e0, p0, j0) = (energy(first), momenta(&m, first), noether(first));
        assert!(e0 > 1e-3, "case {case}: a trivial initial state");
        for s in &r.samples {
            let p = momenta(&m, s);
            worst[0] = worst[0].max((energy(s) - e0).abs() / e0);
            for k in [x, y, index(&m, "Z")] {
                worst[1] = worst[1].max((p[k] - p0[k]).abs());
            }
            worst[2] = worst[2].max((noether(s) - j0).abs());
        }
    }
    eprintln!(
        "{name}, fluid off, joints still (3 x 3 s): energy drift {:.1e} (relative), linear momentum {:.1e} kg m/s, Z angular momentum {:.1e} kg m^2/s",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] < 1e-8, "energy drifted by {:e}", worst[0]);
    assert!(worst[1] < 1e-9, "linear momentum changed by {:e}", worst[1]);
    assert!(
        worst[2] < 1e-9,
        "angular momentum changed by {:e}",
        worst[2]
    );
}

#[test]
fn fluid_off_wave_from_rest_keeps_momenta_zero_and_the_centre_of_mass_still() {
    for name in MODELS {
        wave_from_rest(name);
    }
}

fn wave_from_rest(name: &str) {
    // Internal motion alone cannot give the system momentum or move its
    // centre of mass: the travelling wave of the model's own forward gait
    // in vacuum only makes the head recoil.
    let m = dry(name);
    let spec = spec(name);
    let wave = boxfish::catalog::builtin(name, "forward")
        .unwrap()
        .unwrap()
        .gait;
    let n = m.info().n();
    let r = simulate(&m, wave, &Initial::zero(n), &tight(3.0));
    let cm0 = system_cm(&m, &spec, &r.samples[0]);
    let (mut p_max, mut cm_drift, mut head_move) = (0.0f64, 0.0f64, 0.0f64);
    for s in &r.samples {
        let p = momenta(&m, s);
        p_max = p_max.max(p[..3].iter().fold(0.0, |a, v| a.max(v.abs())));
        let cm = system_cm(&m, &spec, s);
        cm_drift = cm_drift.max((0..3).map(|k| (cm[k] - cm0[k]).powi(2)).sum::<f64>().sqrt());
        head_move = head_move.max(s.y[index(&m, "Y")].abs());
    }
    eprintln!(
        "{name}, fluid off, wave from rest (3 s): max |p_XYZ| {p_max:.1e} kg m/s, C.M. drift {cm_drift:.1e} m, head recoil up to {head_move:.2e} m"
    );
    assert!(
        head_move > 1e-4,
        "the head did not recoil: the test would be vacuous"
    );
    assert!(p_max < 1e-9, "the linear momentum reached {p_max:e}");
    assert!(
        cm_drift < 1e-8,
        "the centre of mass moved by {cm_drift:e} m"
    );
}

#[test]
fn mirrored_wave_gives_the_mirrored_path() {
    for name in MODELS {
        mirrored(name);
    }
}

fn mirrored(name: &str) {
    // The robot is symmetric about its x-z plane and every joint yaws about
    // z: the earth reflection Y -> -Y maps (X, Y, Z, phi, theta, psi) to
    // (X, -Y, Z, -phi, theta, -psi) and every joint angle to its negative,
    // so the mirrored gait flips the amplitudes and offsets.
    //
    // The eel's turning swim amplifies any difference about tenfold every
    // half beat (measured: 1e-14 at 0.25 s, 6e-13 at 1 s, 4e-10 at 2 s,
    // 1e-4 at 4 s, all in X, Y, psi and their rates; roll and pitch stay 0):
    // its light head (0.14 of 0.96 kg) yaws +-0.4 rad a beat under the
    // chain's recoil, and rounding in the two runs grows on it. So its
    // mirror is checked over one and a half beats, where rounding is still
    // far below the tolerance; the carangiform fish's over four.
    let (duration, tolerance) = match name {
        "anguilliform" => (1.5, 1e-9),
        _ => (4.0, 1e-6),
    };
    let m = model(name);
    let sc = boxfish::catalog::builtin(name, "turning").unwrap().unwrap();
    let base = sc.gait.clone();
    let mut mirror = base.clone();
    for i in 0..mirror.len() {
        mirror.amplitude[i] = -base.amplitude[i];
        mirror.offset[i] = -base.offset[i];
    }
    let a = simulate(&m, base, &sc.initial, &tight(duration));
    let b = simulate(&m, mirror, &sc.initial, &tight(duration));
    let sign = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
    let n = m.info().n();
    let (mut worst, mut turned) = (0.0f64, 0.0f64);
    for (sa, sb) in a.samples.iter().zip(&b.samples) {
        assert_eq!(sa.t, sb.t);
        for k in 0..2 * n {
            let d = (sa.y[k] - sign[k % n] * sb.y[k]).abs();
            worst = worst.max(d);
        }
        turned = turned.max(sa.y[index(&m, "psi")].abs());
    }
    eprintln!(
        "{name} mirror (turning wave, {duration} s): max difference {worst:.1e}, heading turned {:.1} deg",
        turned / DEG
    );
    assert!(
        turned > 10.0 * DEG,
        "the gait hardly turned: the test would be vacuous"
    );
    assert!(
        worst < tolerance,
        "{name}: mirrored runs differ by {worst:e}"
    );
}

#[test]
fn the_wave_swims_forward_and_an_offset_turns() {
    for name in MODELS {
        swims(name);
    }
}

fn swims(name: &str) {
    // The CLI's built-ins for each robot: forward swims (faster with a
    // faster wave).
    let speed = |f: f64| {
        let mut sc = boxfish::catalog::builtin(name, "forward").unwrap().unwrap();
        sc.set("f", &f.to_string()).unwrap();
        sc.settings.duration = 30.0;
        let r = run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {}).unwrap();
        boxfish::measure::settled(&r.samples, f).unwrap().mean_speed
    };
    let (v1, v2) = (speed(1.0), speed(2.0));
    eprintln!("{name} forward wave: {v1:.4} m/s at 1 Hz, {v2:.4} m/s at 2 Hz");
    // The imported fish is 0.32 m long and its generic forward gait beats
    // both joints in phase, not as a wave: about 0.15 body lengths a second.
    let least = if name == "urdf_fish" { 0.02 } else { 0.1 };
    assert!(v1 > least, "{v1}");
    assert!(v2 > 1.5 * v1, "{v1} {v2}");
}

#[test]
fn e_kin_is_the_bodies_kinetic_energy_while_the_joints_move() {
    for name in MODELS {
        kinetic_energy_body_by_body(name);
    }
}

fn kinetic_energy_body_by_body(name: &str) {
    // E_kin (the model's kinetic_energy) against the sum over the spec's
    // bodies of 1/2 m |v_o + w x c|^2 + 1/2 w . (I w), with each
    // frame's origin velocity and angular velocity as observed (own axes)
    // and the masses, inertias and centres of mass read from the spec. The
    // coordinates' `qd . dL/dqd - L`, which the CSV reported before, is
    // the kinetic energy only while the joints are still.
    let m = model(name);
    let spec = spec(name);
    let info = m.info();
    let sc = boxfish::catalog::builtin(name, "forward").unwrap().unwrap();
    let r = simulate(&m, sc.gait.clone(), &sc.initial, &tight(2.0));
    let value = |t: &boxfish_model_spec::Term| match &t.symbol {
        Some(s) => t.coefficient * m.parameter(s).expect("a parameter"),
        None => t.coefficient,
    };
    let n = info.n();
    let (mut worst, mut old_worst) = (0.0f64, 0.0f64);
    for s in r.samples.iter().step_by(10) {
        let mut t = 0.0;
        for b in &spec.bodies {
            let frame = &spec.frames[b.frame].name;
            let at_v = info.observed_offset(&format!("velocity_{frame}")).unwrap();
            let at_w = info.observed_offset(&format!("omega_{frame}")).unwrap();
            let v = &s.observed[at_v..at_v + 3];
            let w = &s.observed[at_w..at_w + 3];
            let c: Vec<f64> = b.center_of_mass.iter().map(value).collect();
            let vc = [
                v[0] + w[1] * c[2] - w[2] * c[1],
                v[1] + w[2] * c[0] - w[0] * c[2],
                v[2] + w[0] * c[1] - w[1] * c[0],
            ];
            let mass = m.parameter(b.mass.trim()).unwrap();
            t += 0.5 * mass * (vc[0] * vc[0] + vc[1] * vc[1] + vc[2] * vc[2]);
            for (k, i) in b.inertia.iter().enumerate() {
                t += 0.5 * m.parameter(i).unwrap() * w[k] * w[k];
            }
            // The off-diagonal entries of w . (I w), twice each.
            if let Some([xy, xz, yz]) = &b.products {
                let p = |n: &str| m.parameter(n).unwrap();
                t += p(xy) * w[0] * w[1] + p(xz) * w[0] * w[2] + p(yz) * w[1] * w[2];
            }
        }
        let e = m.kinetic_energy(&s.y[..n], &s.y[n..2 * n], &s.signals);
        worst = worst.max((e - t).abs() / t);
        let p = momenta(&m, s);
        let old =
            (0..n).map(|k| s.y[n + k] * p[k]).sum::<f64>() - m.equations.lagrangian(&point(&m, s));
        old_worst = old_worst.max((old - t).abs() / t);
    }
    eprintln!(
        "{name} forward wave (2 s): E_kin against the body-by-body sum {worst:.1e} relative; qd . p - L was off by up to {:.1} %",
        100.0 * old_worst
    );
    assert!(
        worst < 1e-12,
        "{name}: E_kin differs from the bodies' sum by {worst:e}"
    );
    assert!(
        old_worst > 1e-3,
        "{name}: qd . p - L equals T here, so the test would not tell the two apart"
    );
}
