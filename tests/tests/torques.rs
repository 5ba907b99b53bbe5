//! Joint torques, power and cost of transport (docs/model.md 4b).
//!
//! The generated torques are checked against a hand derivation (the
//! cart_arm's driven arm) and against the energy balance of whole runs:
//! the work of the motors equals the change of the kinetic energy of the
//! bodies and the water less the work of the fluid forces. Measured numbers
//! are printed (`cargo test -p boxfish-tests --test torques -- --nocapture`).

use boxfish::cpg::Schedule;
use boxfish::measure;
use boxfish::robot::Robot;
use boxfish::simulate::{Sample, Settings, run};
use boxfish_generated::cart_arm;
use boxfish_tests::boxfish_view::{self, TAIL, at_rest, forward, with_preset};
use boxfish_tests::{Rng, assert_close, cart_arm_other_parameters};

/// The arm's torque in closed form, derived by hand (not by the generator).
/// Arm C.M. `r_a = (X + c cos psi + l cos(psi+theta), Y + c sin psi + l sin(psi+theta))`,
/// arm angular velocity `w = psid + thetad`; the damping acts at the cart's
/// centre, which theta does not move, so it loads the arm with nothing.
/// From `tau = d/dt(dT/dthetad) - dT/dtheta` with
/// `dT/dthetad = m_a (d r_a/d theta) . v_a + I_a w` and
/// `d/dt(d r_a / d theta) = d v_a / d theta`:
/// `tau = m_a (d r_a/d theta) . a_a + I_a (psidd + thetadd)`, which expands to
/// `m_a l (-sin(psi+theta) Xdd + cos(psi+theta) Ydd + c sin(theta) psid^2 + c cos(theta) psidd + l (psidd + thetadd)) + I_a (psidd + thetadd)`.
fn cart_arm_torque(
    q: &[f64; 3],
    qd: &[f64; 3],
    qdd: &[f64; 3],
    th: f64,
    thdd: f64,
    p: &cart_arm::Parameters,
) -> f64 {
    let (psi, psid) = (q[2], qd[2]);
    let (s12, c12) = (psi + th).sin_cos();
    let wd = qdd[2] + thdd;
    p.m_a
        * p.l
        * (-s12 * qdd[0]
            + c12 * qdd[1]
            + p.c * th.sin() * psid * psid
            + p.c * th.cos() * qdd[2]
            + p.l * wd)
        + p.I_a * wd
}

#[test]
fn the_cart_arm_torque_matches_the_hand_derivation() {
    let laws = cart_arm::Laws::default();
    let mut rng = Rng::new(12);
    for p in [cart_arm::Parameters::default(), cart_arm_other_parameters()] {
        for case in 0..50 {
            let q = [rng.sym(3.0), rng.sym(3.0), rng.sym(std::f64::consts::PI)];
            let qd = rng.sym_array::<3>(2.0);
            // Any accelerations: the torque is a function of them.
            let qdd = rng.sym_array::<3>(10.0);
            let (th, thd, thdd) = (rng.sym(std::f64::consts::PI), rng.sym(5.0), rng.sym(40.0));
            let got = cart_arm::joint_torques(&q, &qd, &qdd, &[th], &[thd], &[thdd], &p, &laws);
            let want = cart_arm_torque(&q, &qd, &qdd, th, thdd, &p);
            let scale = p.m_a * p.l * (qdd[0].abs() + qdd[1].abs() + 50.0) + p.I_a * 50.0;
            assert_close(
                got[0],
                want,
                1e-12,
                scale,
                &format!("case {case}: tau_theta"),
            );
        }
    }
}

#[test]
fn a_still_arm_on_a_cart_at_rest_needs_no_torque_and_a_spun_one_needs_its_inertia() {
    // Cart at rest and held (qdd = 0), arm still: nothing to react.
    let p = cart_arm::Parameters::default();
    let laws = cart_arm::Laws::default();
    let q = [0.3, -0.2, 0.7];
    let tau = cart_arm::joint_torques(&q, &[0.0; 3], &[0.0; 3], &[0.4], &[0.0], &[0.0], &p, &laws);
    assert_eq!(tau[0], 0.0);
    // Spinning the arm up about its joint with the cart held: the arm's
    // moment of inertia about the joint, I_a + m_a l^2, times thetadd.
    let tau = cart_arm::joint_torques(&q, &[0.0; 3], &[0.0; 3], &[0.4], &[0.0], &[3.0], &p, &laws);
    let want = (p.I_a + p.m_a * p.l * p.l) * 3.0;
    assert_close(tau[0], want, 1e-14, want, "I_joint * thetadd");
}

/// Simpson's rule over equally spaced samples (an even number of intervals).
fn simpson(dt: f64, y: &[f64]) -> f64 {
    assert!(
        y.len() % 2 == 1,
        "Simpson needs an even number of intervals"
    );
    let n = y.len() - 1;
    let mut s = y[0] + y[n];
    for (i, v) in y.iter().enumerate().take(n).skip(1) {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * v;
    }
    s * dt / 3.0
}

/// The power of every applied force on the robot, W: `sum_i F_i . v_i`,
/// which is `Q . qd + Q_u . ud` (each point's velocity is `J_q qd + J_u ud`).
fn fluid_power(s: &Sample) -> f64 {
    let info = s.info;
    measure::force_names(info)
        .iter()
        .map(|f| {
            let fa = info.observed_offset(&format!("F_{f}")).unwrap();
            let va = info.observed_offset(&format!("v_{f}")).unwrap();
            (0..3)
                .map(|k| s.observed[fa + k] * s.observed[va + k])
                .sum::<f64>()
        })
        .sum()
}

/// `(motor work, change of kinetic energy, fluid work)` of a 5 s forward
/// run from rest, J.
fn energy_balance(model: &Robot) -> (f64, f64, f64) {
    let dt = 1e-3;
    let settings = Settings {
        duration: 5.0,
        rtol: 1e-11,
        atol: 1e-13,
        output_interval: dt,
        ..Settings::default()
    };
    let r = run(
        model,
        &Schedule::constant(forward(1.0, 20f64.to_radians())),
        &at_rest(),
        &settings,
        |_| {},
    )
    .expect("the run succeeds");
    let s = &r.samples;
    assert_eq!(s.len(), 5001);
    let motor: Vec<f64> = s
        .iter()
        .map(|x| (0..x.torques.len()).map(|j| measure::power(x, j)).sum())
        .collect();
    let fluid: Vec<f64> = s.iter().map(fluid_power).collect();
    // The Lagrangian is all kinetic (V = 0): bodies and water.
    let kinetic = |x: &Sample| {
        let l = model.layout();
        let (q, qd) = (&x.y[l.q()], &x.y[l.qd()]);
        model.equations.lagrangian(&boxfish_model::Point {
            q,
            qd,
            u: &x.signals.theta,
            ud: &x.signals.thetad,
            udd: &x.signals.thetadd,
        })
    };
    let de = kinetic(&s[s.len() - 1]) - kinetic(&s[0]);
    (simpson(dt, &motor), de, simpson(dt, &fluid))
}

fn check_balance(preset: &str) {
    let model = with_preset(preset);
    let (w, de, wf) = energy_balance(&model);
    let residual = w - (de - wf);
    eprintln!(
        "{preset}: motor work {w:.9e} J, kinetic change {de:.9e} J, fluid work {wf:.9e} J, residual {residual:.2e} J ({:.1e} of the motor work)",
        (residual / w).abs()
    );
    assert!(w > 0.0, "{preset}: the motors do work");
    assert!(
        residual.abs() <= 1e-6 * w.abs(),
        "{preset}: motor work {w:e} J != kinetic change {de:e} J - fluid work {wf:e} J (residual {residual:e})"
    );
}

#[test]
fn motor_work_balances_the_kinetic_energy_and_the_fluid_work_by_default() {
    check_balance("default");
}

#[test]
fn motor_work_balances_the_kinetic_energy_and_the_fluid_work_with_added_mass() {
    check_balance("added-mass");
}

#[test]
fn the_power_measures_follow_their_definitions() {
    // A 12 s forward run: mean power, work per beat, energy per metre and
    // cost of transport from the samples by their definitions.
    let sc = boxfish::catalog::default_builtin("forward").unwrap();
    let settings = Settings {
        duration: 12.0,
        ..sc.settings
    };
    let r = run(&sc.model, &sc.schedule(), &sc.initial, &settings, |_| {}).unwrap();
    let mass = sc.model.mass();
    let p = boxfish_view::params(&sc.model);
    assert_close(
        mass,
        p.m_b + p.m_L + p.m_R + p.m_T,
        1e-15,
        1.0,
        "the robot's own mass is its bodies'",
    );
    let m = measure::settled(&r.samples, 1.0).unwrap().with_mass(mass);
    assert!(m.mean_power > 0.0);
    assert_close(
        m.work_per_beat,
        m.mean_power,
        1e-15,
        1.0,
        "1 Hz: work per beat = mean power * 1 s",
    );
    let epm = m.energy_per_metre.unwrap();
    assert_close(
        epm,
        m.mean_power / m.mean_speed,
        1e-15,
        epm,
        "energy per metre",
    );
    let cot = m.cost_of_transport.unwrap();
    assert_close(
        cot,
        epm / (mass * measure::G),
        1e-15,
        cot,
        "cost of transport",
    );
    // The peak torque is the largest |tau| of the window's samples.
    let (w0, _) = m.window;
    let peak = r
        .samples
        .iter()
        .filter(|s| s.t >= w0 - 1e-9)
        .flat_map(|s| s.torques.clone())
        .fold(0.0f64, |a, x| a.max(x.abs()));
    assert_eq!(m.peak_torque, peak);
    // Motor power counts each motor's positive power only.
    for s in &r.samples {
        let drawn = measure::motor_power(s);
        let net: f64 = (0..3).map(|j| measure::power(s, j)).sum();
        assert!(drawn >= net - 1e-15 && drawn >= 0.0);
    }
    // Only the tail beats: the pectoral fins' motors are idle.
    let last = r.samples.last().unwrap();
    assert!(last.torques[TAIL].abs() > 0.0);
    eprintln!(
        "forward 1 Hz: mean power {:.4e} W, peak torque {:.4e} N m, {:.4e} J/m, CoT {:.4e}",
        m.mean_power, m.peak_torque, epm, cot
    );
}
