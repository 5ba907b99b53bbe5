//! Physics of the fluid inertia (docs/model.md 3d): the added mass of the
//! body and fins in the Lagrangian, and the wake force.
//!
//! Every expected value is a law of mechanics, a hand derivation in this
//! file, or (for the default model) the state the model had before 3d was
//! added; never an output of the code under test. Measured numbers are
//! printed (`cargo test -p boxfish-tests --test fluid_inertia -- --nocapture`).

use boxfish::cpg::Gait;
use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Sample, Settings, Solver, run};
use boxfish_generated::boxfish as generated;
use boxfish_tests::boxfish_view::{
    self, LEFT, N, RIGHT, assert_mirrored, at_rest, forward, params, qv, with_preset,
};
use boxfish_tests::{DEG, Rng, assert_close, body_rotation, simulate, tight};
use nalgebra::{Matrix2, Matrix6, Vector3};

/// Added mass on, every fluid force off: no fin force, no wake, no body
/// drag. What is left is the water's inertia alone (potential flow).
fn inertia_only() -> Robot {
    let mut m = boxfish_view::model();
    m.set_parameter("added_mass", 1.0).unwrap();
    m.set_selector("fin_law", "none").unwrap();
    m.set_selector("wake_law", "none").unwrap();
    for c in ["C_Dxy", "C_Dxz", "C_Dz"] {
        m.set_parameter(c, 0.0).unwrap();
    }
    m
}

fn point_of(s: &Sample) -> ([f64; N], [f64; N], [f64; 3], [f64; 3]) {
    let (q, qd) = qv(s);
    let (u, ud) = boxfish_view::inputs(s);
    (q, qd, u, ud)
}

/// The Lagrangian (all kinetic: bodies and water) at a sample.
fn energy(model: &Robot, s: &Sample) -> f64 {
    let (q, qd, u, ud) = point_of(s);
    generated::lagrangian(&q, &qd, &u, &ud, &params(model))
}

fn momenta(model: &Robot, s: &Sample) -> [f64; N] {
    let (q, qd, u, ud) = point_of(s);
    generated::momenta(&q, &qd, &u, &ud, &params(model))
}

// ------------------------------------------------------ the default model

#[test]
fn added_mass_off_leaves_the_forward_run_unchanged() {
    // The 2 s forward run (1 Hz, K_T = 20 deg, from rest) of the model as it
    // was before docs/model.md 3d was added (commit 15d999a), printed by
    // `boxfish simulate forward --duration 2 --summary -` at that commit.
    // With added_mass = 0 and wake_law = none the new terms vanish, so the
    // run must agree to rounding.
    let before: [(&str, f64); 12] = [
        ("X", 0.19419413208597536),
        ("Y", -9.061357494501558e-05),
        ("Z", 0.0),
        ("phi", 0.0),
        ("theta", 0.0),
        ("psi", 0.027302371283372304),
        ("Xd", 0.09488177380459559),
        ("Yd", 0.0020250415694280277),
        ("Zd", 0.0),
        ("phid", 0.0),
        ("thetad", 0.0),
        ("psid", -0.4414510336102104),
    ];
    let sc = boxfish::catalog::default_builtin("forward").unwrap();
    // The solver settings of that run (the defaults then).
    let settings = Settings {
        duration: 2.0,
        rtol: 1e-6,
        atol: 1e-9,
        solver: Solver::Dopri5,
        ..sc.settings
    };
    let r = run(&sc.model, &sc.schedule(), &sc.initial, &settings, |_| {}).unwrap();
    let last = r.samples.last().unwrap();
    let mut worst = 0.0f64;
    for (k, (name, b)) in before.iter().enumerate() {
        let a = last.y[k];
        // Relative to the size of the quantity's group (positions, angles,
        // rates), so that a component that is nearly zero is not held to
        // more digits than its neighbours.
        let scale = [
            0.19, 0.19, 0.19, 0.03, 0.03, 0.03, 0.44, 0.44, 0.44, 0.44, 0.44, 0.44,
        ][k];
        let rel = (a - b).abs() / scale;
        worst = worst.max(rel);
        assert!(
            rel <= 1e-12,
            "{name}: {a:e} now, {b:e} before 3d (relative {rel:.1e})"
        );
    }
    eprintln!("2 s forward run, added_mass = 0: worst relative change {worst:.1e}");
}

// ---------------------------------------------------- conservation laws

#[test]
fn with_the_fluid_forces_off_the_energy_with_the_water_is_conserved() {
    // Fins held still, no fluid force: the body and the water it carries
    // form a conservative system, L = T (bodies) + T (water) with V = 0, so
    // T is constant along every motion. Without the water's share it is not.
    let model = inertia_only();
    let mut rng = Rng::new(7);
    for case in 0..3 {
        let init = Initial {
            q: vec![0.0, 0.0, 0.0, rng.sym(0.3), rng.sym(0.3), rng.sym(3.0)],
            qd: vec![
                rng.sym(0.3),
                rng.sym(0.3),
                rng.sym(0.3),
                rng.sym(0.5),
                rng.sym(0.5),
                rng.sym(0.5),
            ],
        };
        let r = simulate(&model, Gait::still(3), &init, &tight(3.0));
        let e0 = energy(&model, &r.samples[0]);
        let mut dry = model.clone();
        dry.set_parameter("added_mass", 0.0).unwrap();
        let (mut worst, mut dry_change) = (0.0f64, 0.0f64);
        let dry0 = energy(&dry, &r.samples[0]);
        for s in &r.samples {
            worst = worst.max((energy(&model, s) - e0).abs() / e0);
            dry_change = dry_change.max((energy(&dry, s) - dry0).abs() / dry0);
        }
        eprintln!(
            "case {case}: T = {e0:.4e} J; relative drift with the water {worst:.1e}, of the bodies' share alone {dry_change:.1e}"
        );
        assert!(worst < 1e-7, "case {case}: energy drifts by {worst:e}");
        // The water exchanges energy with the bodies: the check above is not
        // the bodies' energy alone being constant by accident.
        assert!(dry_change > 1e-3, "case {case}: {dry_change:e}");
    }
}

#[test]
fn beating_from_rest_conserves_the_momenta_of_robot_and_water() {
    // L does not depend on X, Y, Z and no force acts, so p_X, p_Y, p_Z
    // (dL/dXd, ...) stay 0 while the fins beat. They include the water's
    // impulse: the fins' added mass changes as they sweep, so the momentum of
    // the rigid bodies alone is not conserved, and the centre of mass of the
    // robot moves (it is the robot and its water whose momentum is fixed;
    // with added_mass = 0 it would stay put).
    let model = inertia_only();
    let gait = forward(1.5, 25.0 * DEG)
        .with_amplitude(LEFT, 15.0 * DEG)
        .with_amplitude(RIGHT, 10.0 * DEG);
    let r = simulate(&model, gait, &at_rest(), &tight(4.0));
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for s in &r.samples {
        let p = momenta(&model, s);
        for (k, pk) in p.iter().take(3).enumerate() {
            worst = worst.max(pk.abs());
            assert!(pk.abs() < 1e-9, "t = {:.2}: p[{k}] = {pk:e}", s.t);
        }
        let (q, _) = qv(s);
        moved = moved.max(q[0].abs()).max(q[1].abs()).max(q[2].abs());
    }
    eprintln!(
        "beating from rest, no fluid force: max |p_X,Y,Z| {worst:.1e} kg m/s; the body moved up to {:.2} mm",
        moved * 1e3
    );
    // The robot does move: the test is not of a robot that stays still.
    assert!(moved > 1e-4, "the body moved only {moved:e} m");
}

// ------------------------------------------------------ the Munk moment

/// The planar added-mass matrix of the robot with its fins at zero, about
/// the body's C.M., for the body velocities (u, v, r): written by hand from
/// the masses' positions, the body's Kirchhoff terms and the tail strip
/// (docs/model.md 3d). The pectoral strips move along z only.
fn planar_inertia(model: &Robot) -> (f64, f64, f64, f64) {
    let p = |n: &str| model.parameter(n).unwrap();
    // Rigid bodies at (x_i, y_i): sway at a point is v + r x_i.
    let parts = [
        (p("m_b"), 0.0, 0.0, p("I_bz")),
        (p("m_L"), p("a") - p("l_L"), -p("b"), p("I_Lz")),
        (p("m_R"), p("a") - p("l_R"), p("b"), p("I_Rz")),
        (p("m_T"), p("c") - p("l_T"), -p("d"), p("I_Tz")),
    ];
    let mut m_uu = 0.0;
    let mut m_vv = 0.0;
    let mut m_vr = 0.0;
    let mut m_rr = 0.0;
    for (m, x, y, iz) in parts {
        m_uu += m;
        m_vv += m;
        m_vr += m * x;
        m_rr += iz + m * (x * x + y * y);
    }
    // Body: Kirchhoff.
    m_uu += p("ma_x");
    m_vv += p("ma_y");
    m_rr += p("Ia_z");
    // Tail strip at x = c: normal velocity nu_0 = v + c r, rate Om = r.
    let k = p("Ca_T") * std::f64::consts::PI / 4.0 * p("rho");
    let (e, hj, he) = (p("e_T"), p("hj_T"), p("he_T"));
    let d = he - hj;
    let m0 = k * e * (hj * hj + hj * he + he * he) / 3.0;
    let m1 = -k * e * e * (hj * hj / 2.0 + 2.0 * hj * d / 3.0 + d * d / 4.0);
    let m2 = k * e.powi(3) * (hj * hj / 3.0 + hj * d / 2.0 + d * d / 5.0);
    let c = p("c");
    m_vv += m0;
    m_vr += m0 * c + m1;
    m_rr += m0 * c * c + 2.0 * m1 * c + m2;
    (m_uu, m_vv, m_vr, m_rr)
}

#[test]
fn the_munk_moment_makes_straight_coasting_unstable_in_yaw() {
    // Kirchhoff's equations for the planar motion with T = 1/2 [u v r] A
    // [u v r]^T, A = [[M1, 0, 0], [0, M2, S], [0, S, J]]: with P = (M1 u,
    // M2 v + S r), H = S v + J r,
    //   dPx/dt = r Py,  dPy/dt = -r Px,  dH/dt = -(u Py - v Px).
    // About u = U, v = r = 0:
    //   [M2 S; S J] d/dt [v; r] = U [[0, -M1], [-(M2 - M1), -S]] [v; r],
    // whose positive eigenvalue is the growth rate of a small yaw rate.
    // M2 > M1 (the box is lighter to push forward than sideways), so the
    // moment (M2 - M1) U v turns the body away from its path.
    let model = inertia_only();
    let (m1, m2, s, j) = planar_inertia(&model);
    let u = 0.3;
    let a = Matrix2::new(m2, s, s, j);
    let b = Matrix2::new(0.0, -m1, -(m2 - m1), -s) * u;
    let system = a.try_inverse().unwrap() * b;
    let (tr, det) = (system.trace(), system.determinant());
    let growth = tr / 2.0 + (tr * tr / 4.0 - det).sqrt();
    assert!(growth > 0.0, "the linearised system is stable: {growth}");

    let init = Initial {
        q: vec![0.0; N],
        qd: vec![u, 0.0, 0.0, 0.0, 0.0, 1e-7],
    };
    let r = simulate(&model, Gait::still(3), &init, &tight(40.0));
    // Fit ln|psid| over the first stretch where it grows from 1e-5 to 1e-3
    // rad/s: past the start's transient, and still linear. (Later the body
    // swings through broadside to swim tail first, and the same range is
    // crossed again.)
    let pts: Vec<(f64, f64)> = r
        .samples
        .iter()
        .map(|s| (s.t, qv(s).1[5].abs()))
        .skip_while(|(_, w)| *w <= 1e-5)
        .take_while(|(_, w)| *w < 1e-3)
        .map(|(t, w)| (t, w.ln()))
        .collect();
    assert!(
        pts.len() > 20,
        "too few points in the linear range: {}",
        pts.len()
    );
    let n = pts.len() as f64;
    let (st, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| (a + t, b + y));
    let (mt, my) = (st / n, sy / n);
    let (mut num, mut den) = (0.0, 0.0);
    for (t, y) in &pts {
        num += (t - mt) * (y - my);
        den += (t - mt) * (t - mt);
    }
    let measured = num / den;
    eprintln!(
        "Munk instability at U = {u} m/s: M1 = {m1:.3} kg, M2 = {m2:.3} kg, S = {s:.4} kg m, J = {j:.4} kg m^2; \
         e-folding time predicted {:.3} s, measured {:.3} s",
        1.0 / growth,
        1.0 / measured
    );
    assert_close(measured, growth, 0.02, growth, "yaw growth rate");

    // It turns broadside: the angle between the body's x axis and its
    // velocity grows past 60 degrees.
    let mut widest = 0.0f64;
    for s in &r.samples {
        let (q, qd) = qv(s);
        let v = body_rotation(&q).transpose() * Vector3::new(qd[0], qd[1], qd[2]);
        widest = widest.max(
            v.y.atan2(v.x)
                .abs()
                .min(std::f64::consts::PI - v.y.atan2(v.x).abs()),
        );
    }
    eprintln!(
        "widest angle between heading and path: {:.1} deg",
        widest / DEG
    );
    assert!(widest > 60.0 * DEG, "only {:.1} deg", widest / DEG);
}

// ------------------------------------------------- the mass matrix with water

#[test]
fn the_mass_matrix_with_water_is_symmetric_positive_definite() {
    let model = with_preset("added-mass");
    let p = params(&model);
    let mut rng = Rng::new(3);
    let mut smallest = f64::INFINITY;
    for _ in 0..500 {
        let q = [
            rng.sym(1.0),
            rng.sym(1.0),
            rng.sym(1.0),
            rng.sym(3.1),
            rng.sym(1.4),
            rng.sym(3.1),
        ];
        let u = [rng.sym(1.5), rng.sym(1.5), rng.sym(1.5)];
        let m = generated::mass_matrix(&q, &u, &p);
        let m = Matrix6::from_fn(|i, j| m[i][j]);
        let asym = (m - m.transpose()).abs().max();
        assert!(asym <= 1e-14 * m.abs().max(), "asymmetry {asym:e}");
        let eig = m.symmetric_eigen().eigenvalues.min();
        smallest = smallest.min(eig);
        assert!(
            m.cholesky().is_some(),
            "not positive definite at q = {q:?}, u = {u:?}"
        );
    }
    eprintln!("smallest eigenvalue of M with water over 500 states: {smallest:.3e}");
}

// ------------------------------------------------------------- mirror

#[test]
fn every_preset_keeps_the_mirror_symmetry() {
    // The reflection Y -> -Y (boxfish_view::mirrored_gaits): the trajectory
    // must mirror under each fluid model.
    for preset in ["default", "added-mass", "reactive", "added-mass-wake"] {
        let model = with_preset(preset);
        let (worst, turned) = assert_mirrored(&model, &tight(3.0), preset);
        eprintln!(
            "mirror under `{preset}`: max |state - mirrored| {worst:.2e}, turned {turned:.3}"
        );
        assert!(turned > 1e-3, "{preset}: the asymmetric gait did not turn");
    }
}

// ------------------------------------------------------- from rest

#[test]
fn the_reactive_model_starts_from_rest() {
    // The quasi-steady law gives no thrust at zero speed; Lighthill's wake
    // force does: from rest the reactive model must swim forward.
    let model = with_preset("reactive");
    let r = simulate(&model, forward(1.0, 20.0 * DEG), &at_rest(), &tight(10.0));
    let last = r.samples.last().unwrap();
    let (q, qd) = qv(last);
    eprintln!(
        "reactive from rest: X = {:.3} m after 10 s, Xd = {:.3} m/s",
        q[0], qd[0]
    );
    assert!(q[0] > 0.05, "the reactive model went {:.3} m in 10 s", q[0]);
    assert!(r.samples.iter().all(|s| s.y.iter().all(|x| x.is_finite())));
}
