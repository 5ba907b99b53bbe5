//! Physics tests (docs/model.md 8, 3a, 9): the simulator (`boxfish::simulate::run`)
//! with the generated equations must obey the conservation laws and
//! symmetries of the model, swim the right way, and fail cleanly where the
//! paper's law diverges. Every expected value is a law of mechanics or a
//! closed-form kinematic relation, never an output of the code under test.
//!
//! Measured numbers are printed (`cargo test -p boxfish-tests -- --nocapture`).

use boxfish::catalog;
use boxfish::cpg::Gait;
use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Run, Sample, Settings, run};
use boxfish_generated::boxfish::{self as generated, FinLaw, Laws, Parameters};
use boxfish_tests::boxfish_view::{
    self, LEFT, N, RIGHT, assert_mirrored, at_rest, forward, params, qv,
};
use boxfish_tests::{
    DEG, Rng, angular_momentum, assert_close, body_rotation, linear_momentum, observed_bodies,
    simulate, system_cm, tight, total_mass,
};
use nalgebra::Vector3;

/// A model with every fluid force off (docs/model.md: rho = 0 switches them off).
fn dry_model() -> Robot {
    let mut m = boxfish_view::model();
    m.set_parameter("rho", 0.0).unwrap();
    m
}

/// The boxfish under one fin law.
fn with_law(law: FinLaw) -> Robot {
    let mut m = boxfish_view::model();
    m.set_selector("fin_law", law.name()).unwrap();
    m
}

/// The generated generalized momenta at a sample.
fn momenta(model: &Robot, s: &Sample) -> [f64; N] {
    let (q, qd) = qv(s);
    let (u, ud) = boxfish_view::inputs(s);
    generated::momenta(&q, &qd, &u, &ud, &params(model))
}

/// The conserved Z angular momentum about the earth origin, from the
/// generated momenta (Noether's theorem): L is invariant under a rotation
/// about the earth's Z axis through the origin, whose generator moves
/// `(X, Y, psi)` by `(-Y, X, 1)`, so `J = -Y p_X + X p_Y + p_psi` is conserved.
/// (`p_psi` alone is the Z angular momentum about the *body's* C.M., which the
/// body's own motion changes; the `r_b x P` term completes it.)
fn noether_z(model: &Robot, s: &Sample) -> f64 {
    let (q, _) = qv(s);
    let p = momenta(model, s);
    -q[1] * p[0] + q[0] * p[1] + p[5]
}

/// The four bodies at a sample, as `observe` reports them.
fn bodies(model: &Robot, s: &Sample) -> boxfish_tests::Bodies {
    let (q, _) = qv(s);
    let (u, _) = boxfish_view::inputs(s);
    observed_bodies(&q, &u, &boxfish_view::observed(model, s), &params(model))
}

// ------------------------------------------------------------ conservation

#[test]
fn fluid_off_fins_still_conserves_energy_and_momenta() {
    // Free rigid robot (rho = 0, fins held at 0): kinetic energy, linear
    // momentum and angular momentum are constants of the motion.
    //
    // Angular momentum is checked two ways:
    // - the full earth-frame vector about the system C.M.,
    //   `L_cm = sum_i (r_i - r_cm) x m_i v_i + R_i I_i omega_i^i`, from the
    //   generated `observe` (centres of mass, their velocities, the frames'
    //   angular velocities) and the frame rotations written by hand;
    // - its Z component about the origin from the generated `momenta`
    //   alone (Noether, see [`noether_z`]), which must also equal the
    //   `observe` value at every sample.
    let model = dry_model();
    let mut rng = Rng::new(11);
    let mut worst = [0.0f64; 4];
    for case in 0..3 {
        let init = Initial {
            q: vec![
                rng.sym(0.5),
                rng.sym(0.5),
                rng.sym(0.5),
                rng.sym(0.3),
                rng.sym(0.3),
                rng.sym(3.0),
            ],
            qd: vec![
                rng.sym(0.3),
                rng.sym(0.3),
                rng.sym(0.3),
                rng.sym(0.25),
                rng.sym(0.25),
                rng.sym(0.4),
            ],
        };
        let r = simulate(&model, Gait::still(3), &init, &tight(3.0));
        assert!(
            r.samples.len() > 290,
            "case {case}: only {} samples",
            r.samples.len()
        );
        let first = &r.samples[0];
        let e0 = model.kinetic_energy(&qv(first).0, &qv(first).1, &first.signals);
        let p0 = momenta(&model, first);
        let b0 = bodies(&model, first);
        let pv0 = Vector3::new(p0[0], p0[1], p0[2]);
        let cm0 = system_cm(&b0);
        let l0 = angular_momentum(&b0, &cm0);
        let j0 = noether_z(&model, first);
        assert!(
            e0 > 1e-3 && pv0.norm() > 0.05 && l0.norm() > 1e-3,
            "case {case}: a trivial initial state"
        );
        let mut max_pitch = 0.0f64;
        for s in &r.samples {
            let (q, qd) = qv(s);
            max_pitch = max_pitch.max(q[4].abs());
            let e = model.kinetic_energy(&q, &qd, &s.signals);
            let p = momenta(&model, s);
            let b = bodies(&model, s);
            let pv = Vector3::new(p[0], p[1], p[2]);
            let cm = system_cm(&b);
            let l = angular_momentum(&b, &cm);
            let j = noether_z(&model, s);
            let at = |w: &str| format!("case {case}, t = {:.2}: {w}", s.t);
            // The generated momenta are the physical ones (consistency).
            let pb = linear_momentum(&b);
            for k in 0..3 {
                assert_close(pv[k], pb[k], 1e-12, pv.norm(), &at("p_XYZ vs sum m v"));
            }
            assert_close(
                j,
                angular_momentum(&b, &Vector3::zeros())[2],
                1e-12,
                l0.norm() + pv0.norm(),
                &at("Noether J vs L_Z"),
            );
            // Conservation.
            assert_close(e, e0, 1e-6, e0, &at("energy"));
            for k in 0..3 {
                assert_close(pv[k], pv0[k], 1e-6, pv0.norm(), &at("linear momentum"));
                assert_close(
                    l[k],
                    l0[k],
                    1e-6,
                    l0.norm(),
                    &at("angular momentum about the C.M."),
                );
            }
            assert_close(
                j,
                j0,
                1e-6,
                j0.abs().max(l0.norm()),
                &at("Z angular momentum about the origin"),
            );
            worst[0] = worst[0].max((e - e0).abs() / e0);
            worst[1] = worst[1].max((pv - pv0).norm() / pv0.norm());
            worst[2] = worst[2].max((l - l0).norm() / l0.norm());
            worst[3] = worst[3].max((j - j0).abs() / j0.abs().max(l0.norm()));
        }
        assert!(
            max_pitch < 70.0 * DEG,
            "case {case}: the pitch reached {} deg",
            max_pitch / DEG
        );
        // The motion is not trivial: the body turned.
        let (ql, _) = qv(r.samples.last().expect("samples"));
        assert!(
            (ql[5] - init.q[5]).abs() + (ql[3] - init.q[3]).abs() > 0.1,
            "case {case}: the body hardly rotated"
        );
    }
    eprintln!(
        "conservation (rho = 0, fins still, 3 x 3 s, rtol 1e-10): max relative drift energy {:.2e}, linear momentum {:.2e}, L_cm {:.2e}, Noether J_Z {:.2e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}

#[test]
fn fluid_off_fins_beating_from_rest_keeps_centre_of_mass_and_momenta_zero() {
    // Internal motion cannot move the system's centre of mass nor give it
    // momentum: with rho = 0 and the fins beating (tail and both pectorals),
    // r_cm stays put, P = 0 and L (about the fixed C.M.) = 0.
    let model = dry_model();
    let gait = forward(1.0, 20.0 * DEG)
        .with_amplitude(LEFT, 15.0 * DEG)
        .with_amplitude(RIGHT, 15.0 * DEG);
    let r = simulate(&model, gait, &at_rest(), &tight(3.0));
    let first = &r.samples[0];
    let cm0 = system_cm(&bodies(&model, first));
    let m = total_mass(&bodies(&model, first));
    let p = &params(&model);
    assert_close(m, p.m_b + p.m_L + p.m_R + p.m_T, 1e-15, m, "total mass");
    let (mut cm_drift, mut p_max, mut l_max, mut body_move, mut fin_speed) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for s in &r.samples {
        let b = bodies(&model, s);
        let cm = system_cm(&b);
        let pm = momenta(&model, s);
        let pv = Vector3::new(pm[0], pm[1], pm[2]);
        let l = angular_momentum(&b, &cm0);
        cm_drift = cm_drift.max((cm - cm0).norm());
        p_max = p_max.max(pv.norm()).max(linear_momentum(&b).norm());
        l_max = l_max.max(l.norm()).max(noether_z(&model, s).abs());
        let (q, _) = qv(s);
        body_move = body_move.max(Vector3::new(q[0], q[1], q[2]).norm());
        fin_speed = fin_speed.max(Vector3::from(boxfish_view::observed(&model, s).v_T).norm());
    }
    eprintln!(
        "internal motion (rho = 0, K_T = 20, K_L = K_R = 15 deg, 3 s): C.M. drift {cm_drift:.2e} m, max |P| {p_max:.2e} kg m/s, max |L| {l_max:.2e} kg m^2/s; body C.M. moved {body_move:.2e} m, tail speed up to {fin_speed:.3} m/s"
    );
    // The test is not vacuous: the fins beat and the body recoils.
    assert!(fin_speed > 0.05, "the tail hardly moved ({fin_speed} m/s)");
    assert!(body_move > 1e-4, "the body did not recoil ({body_move} m)");
    assert!(cm_drift < 1e-7, "the system's C.M. moved by {cm_drift:e} m");
    assert!(p_max < 1e-9, "the linear momentum reached {p_max:e} kg m/s");
    assert!(
        l_max < 1e-9,
        "the angular momentum reached {l_max:e} kg m^2/s"
    );
}

// ------------------------------------------------------------------- mirror

#[test]
fn mirrored_gait_gives_mirrored_trajectory() {
    // The reflection Y -> -Y of the earth (boxfish_view::mirrored_gaits says
    // which gait is the mirror of which, and why).
    let settings = tight(3.0);
    for law in FinLaw::ALL {
        let model = with_law(law);
        // The paper's law diverges under any turning gait within about
        // 0.3 s (docs/model.md 9); compare it before that.
        let duration = if law == FinLaw::Paper {
            0.2
        } else {
            settings.duration
        };
        let s = Settings {
            duration,
            ..settings
        };
        let (worst, turned) = assert_mirrored(&model, &s, &format!("{} law", law.name()));
        eprintln!(
            "mirror ({} law, {duration} s): max |state - mirrored state| {worst:.2e}; max |Y|, |psi| reached {turned:.3}",
            law.name()
        );
        // The gait is asymmetric: the run leaves the symmetry plane, so the
        // comparison is not between two straight lines.
        assert!(
            turned > 1e-3,
            "{} law: the asymmetric gait did not turn ({turned})",
            law.name()
        );
    }
}

// ---------------------------------------------------------------- thrust sign

/// Mean body-x velocity and mean body-x tail force over [t0, t1).
fn late_means(r: &Run, t0: f64, t1: f64) -> (f64, f64) {
    let window: Vec<&Sample> = r
        .samples
        .iter()
        .filter(|s| s.t >= t0 - 1e-9 && s.t < t1 - 1e-9)
        .collect();
    assert!(
        window.len() >= 50,
        "only {} samples in [{t0}, {t1})",
        window.len()
    );
    let n = window.len() as f64;
    let model = boxfish_view::model();
    let u = window
        .iter()
        .map(|s| boxfish_view::observed(&model, s).velocity_body[0])
        .sum::<f64>()
        / n;
    let thrust = window
        .iter()
        .map(|s| {
            let (q, _) = qv(s);
            let f_t = boxfish_view::observed(&model, s).F_T;
            (body_rotation(&q).transpose() * Vector3::from(f_t))[0]
        })
        .sum::<f64>()
        / n;
    (u, thrust)
}

#[test]
fn beating_tail_gives_forward_thrust_and_more_amplitude_more_speed() {
    let model = boxfish_view::model();
    let mut init = at_rest();
    init.qd[0] = 0.1;
    let settings = Settings {
        duration: 6.0,
        ..Settings::default()
    };
    // f = 1 Hz: [5, 6) s is one whole late tail cycle.
    let r20 = simulate(&model, forward(1.0, 20.0 * DEG), &init, &settings);
    let (u20, thrust20) = late_means(&r20, 5.0, 6.0);
    let r30 = simulate(&model, forward(1.0, 30.0 * DEG), &init, &settings);
    let (u30, thrust30) = late_means(&r30, 5.0, 6.0);
    // Without a tail beat the robot only coasts down (drag opposes motion).
    let r0 = simulate(&model, forward(1.0, 0.0), &init, &settings);
    let (u0, thrust0) = late_means(&r0, 5.0, 6.0);
    eprintln!(
        "forward gait, cycle [5, 6) s: K_T = 20 deg: mean u = {u20:.4} m/s, mean tail thrust {thrust20:.4} N; K_T = 30 deg: u = {u30:.4} m/s, thrust {thrust30:.4} N; fins still: u = {u0:.4} m/s"
    );
    assert!(
        u20 > 0.0,
        "the forward gait swims backwards: mean u = {u20}"
    );
    assert!(
        thrust20 > 0.0,
        "the tail's cycle-mean thrust is not forward: {thrust20} N"
    );
    assert!(
        thrust30 > 0.0,
        "the tail's cycle-mean thrust is not forward at 30 deg: {thrust30} N"
    );
    assert!(
        u30 > u20,
        "a larger tail amplitude is not faster: {u30} <= {u20}"
    );
    assert!(
        u20 > u0,
        "beating is not faster than coasting: {u20} <= {u0}"
    );
    assert!(
        thrust0.abs() < 1e-12,
        "a still tail aligned with the flow gives a force: {thrust0}"
    );
}

// ------------------------------------------------------ the two fin laws

/// One fin's AoA by eq. 6 (by hand), the quasi-steady speed of the
/// beta-slowed velocity triangle, the paper's full speed |v_i|, and whether
/// the state is in the paper's regime.
struct Triangle {
    alpha: f64,
    speed_qs: f64,
    speed_paper: f64,
    in_regime: bool,
}

/// For a body translating at U along its own x axis without rotating, the
/// fin C.P. moves at `[U + beta l thd sin th, 0 or lateral, beta l thd cos th]`
/// relative to the body axes (docs/model.md 3a, with H_i r_i^i = l [-cos th, .., ..]).
fn triangle(u_body: f64, l: f64, beta: f64, th: f64, thd: f64) -> Triangle {
    let num = beta * l * thd * th.cos();
    let den = u_body + beta * l * thd * th.sin();
    let alpha = (num / den).atan() + th;
    let full = |b: f64| {
        ((u_body + b * l * thd * th.sin()).powi(2) + (b * l * thd * th.cos()).powi(2)).sqrt()
    };
    Triangle {
        alpha,
        speed_qs: full(beta),
        speed_paper: full(1.0),
        // For |theta| < 90 deg the sign condition already excludes den < 0
        // (it needs thd*sin(th) < 0, which makes alpha's sign that of -thd);
        // `den > 0` stays to state the regime as docs/model.md does. The margins
        // keep rounding from deciding a sign.
        in_regime: den > 0.0
            && thd.abs() > 1e-3
            && alpha.abs() > 1e-3
            && alpha.signum() == thd.signum(),
    }
}

#[test]
fn fin_laws_agree_in_the_papers_regime() {
    // docs/model.md 3a, last point: with the body not rotating, moving forward
    // along x_b, and sgn(alpha) = sgn(thetad), the quasi-steady law and the
    // paper's eqs. 6-9 give the same AoA and the same force direction.
    //
    // Their magnitudes differ at beta != 1, by design: both use
    // 0.5 rho S v^2 (C_L, C_D terms of the same alpha), but the quasi-steady
    // law takes v as the speed of the velocity triangle it took the AoA from
    // (the fin's beating slowed by beta, |u_i|), while eq. 7-8 as printed use
    // the fin's full C.P. speed |v_i|. So F_qs / |u_i|^2 = F_paper / |v_i|^2
    // component-wise, and with beta = 1 (u_i = v_i) the forces are equal.
    let qs = Laws {
        fin_law: FinLaw::QuasiSteady,
        ..Laws::default()
    };
    let paper = Laws {
        fin_law: FinLaw::Paper,
        ..Laws::default()
    };
    let mut rng = Rng::new(21);
    for beta in [0.6, 1.0] {
        let p = Parameters {
            beta_L: beta,
            beta_R: beta,
            beta_T: beta,
            ..Parameters::default()
        };
        let mut count = [0usize; 3];
        let mut max_alpha_diff = 0.0f64;
        let states = 400;
        for case in 0..states {
            let q = [
                rng.sym(1.0),
                rng.sym(1.0),
                rng.sym(1.0),
                rng.sym(0.5),
                rng.sym(0.5),
                rng.sym(3.0),
            ];
            let u_body = rng.uniform(0.02, 0.5);
            let v = body_rotation(&q) * Vector3::new(u_body, 0.0, 0.0);
            let qd = [v[0], v[1], v[2], 0.0, 0.0, 0.0];
            let th = rng.sym_array::<3>(40.0 * DEG);
            let thd = rng.sym_array::<3>(3.0);
            let a = generated::observe(&q, &qd, &th, &thd, &p, &qs);
            let b = generated::observe(&q, &qd, &th, &thd, &p, &paper);
            let fins = [
                (
                    "L", p.l_L, p.beta_L, a.alpha_L, b.alpha_L, a.speed_L, b.speed_L, a.F_L, b.F_L,
                ),
                (
                    "R", p.l_R, p.beta_R, a.alpha_R, b.alpha_R, a.speed_R, b.speed_R, a.F_R, b.F_R,
                ),
                (
                    "T", p.l_T, p.beta_T, a.alpha_T, b.alpha_T, a.speed_T, b.speed_T, a.F_T, b.F_T,
                ),
            ];
            for (i, (name, l, bet, al_qs, al_p, sp_qs, sp_p, f_qs, f_p)) in
                fins.into_iter().enumerate()
            {
                let tri = triangle(u_body, l, bet, th[i], thd[i]);
                if !tri.in_regime {
                    continue;
                }
                count[i] += 1;
                let at = |w: &str| format!("beta {beta}, case {case}, fin {name}: {w}");
                // AoA: both laws equal eq. 6.
                assert_close(
                    al_qs,
                    tri.alpha,
                    1e-12,
                    1.0,
                    &at("quasi-steady alpha vs eq. 6"),
                );
                assert_close(al_p, tri.alpha, 1e-12, 1.0, &at("paper alpha vs eq. 6"));
                max_alpha_diff = max_alpha_diff.max((al_qs - al_p).abs());
                // The speeds each law uses.
                assert_close(
                    sp_qs,
                    tri.speed_qs,
                    1e-12,
                    tri.speed_qs,
                    &at("quasi-steady speed |u_i|"),
                );
                assert_close(
                    sp_p,
                    tri.speed_paper,
                    1e-12,
                    tri.speed_paper,
                    &at("paper speed |v_i|"),
                );
                // The paper's magnitude, eqs. 7-8 (lift and drag are orthogonal).
                let q_dyn = 0.5 * p.rho * [p.S_L, p.S_R, p.S_T][i] * tri.speed_paper.powi(2);
                let two_a = 2.0 * tri.alpha.abs();
                let mag = q_dyn
                    * ((p.C_Lmax * two_a.sin()).powi(2) + (p.C_Dmax * (1.0 - two_a.cos())).powi(2))
                        .sqrt();
                let fp = Vector3::from(f_p);
                assert_close(fp.norm(), mag, 1e-12, mag, &at("|F_paper| vs eqs. 7-8"));
                assert!(mag > 1e-9, "{}", at("no force"));
                // Same direction; magnitudes in the ratio of squared speeds.
                let n_qs: Vec<f64> = f_qs.iter().map(|x| x / (sp_qs * sp_qs)).collect();
                let n_p: Vec<f64> = f_p.iter().map(|x| x / (sp_p * sp_p)).collect();
                let scale = n_p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for k in 0..3 {
                    assert_close(
                        n_qs[k],
                        n_p[k],
                        1e-12,
                        scale,
                        &at(&format!("F / speed^2 [{k}]")),
                    );
                    if beta == 1.0 {
                        assert_close(
                            f_qs[k],
                            f_p[k],
                            1e-12,
                            fp.amax(),
                            &at(&format!("F at beta = 1 [{k}]")),
                        );
                    }
                }
            }
        }
        eprintln!(
            "fin laws, beta = {beta}: {:?} (L, R, T) of {states} states in the paper's regime; max |alpha_qs - alpha_paper| = {max_alpha_diff:.1e}",
            count
        );
        for (name, c) in ["L", "R", "T"].iter().zip(count) {
            assert!(c >= 100, "beta {beta}: only {c} checks of fin {name} ran");
        }
    }
}

#[test]
fn fin_laws_differ_outside_the_papers_regime() {
    // The agreement above is a property of the regime, not of two identical
    // laws: with the body yawing the paper's AoA ignores the rotation.
    let p = Parameters::default();
    let q = [0.0; 6];
    let qd = [0.2, 0.0, 0.0, 0.0, 0.0, 1.5];
    let (th, thd) = ([0.1, 0.1, 0.2], [1.0, 1.0, 2.0]);
    let a = generated::observe(&q, &qd, &th, &thd, &p, &Laws::default());
    let b = generated::observe(
        &q,
        &qd,
        &th,
        &thd,
        &p,
        &Laws {
            fin_law: FinLaw::Paper,
            ..Laws::default()
        },
    );
    assert!(
        (a.alpha_T - b.alpha_T).abs() > 1e-2,
        "alpha_T {} vs {}",
        a.alpha_T,
        b.alpha_T
    );
}

// --------------------------------------------------------- paper law failure

#[test]
fn paper_law_turning_fails_cleanly() {
    // docs/model.md 9: under eqs. 6-10 the turning gait's yaw rate blows up; the
    // run must end in an Err(Failure) with a finite state, not in NaN.
    let mut sc = catalog::default_builtin("turning").expect("the built-in turning scenario");
    sc.model.set_selector("fin_law", "paper").unwrap();
    sc.settings.duration = 2.0;
    let schedule = sc.schedule();
    let result = run(&sc.model, &schedule, &sc.initial, &sc.settings, |_| {});
    let failure = match result {
        Ok(r) => {
            let (_, qd) = qv(r.samples.last().expect("samples"));
            panic!(
                "the paper-law turning run did not fail within 2 s (final yaw rate {} rad/s)",
                qd[5]
            );
        }
        Err(f) => f,
    };
    eprintln!("paper-law turning: {failure}");
    assert!(
        failure.t > 0.0 && failure.t <= 2.0,
        "failure at t = {}",
        failure.t
    );
    assert!(
        failure.state.iter().all(|x| x.is_finite()),
        "non-finite state in the failure: {:?}",
        failure.state
    );
    assert!(!failure.partial.is_empty(), "no partial samples");
    for s in &failure.partial {
        assert!(
            s.t <= failure.t + 1e-9,
            "a partial sample after the failure: {} > {}",
            s.t,
            failure.t
        );
        let all =
            s.y.iter()
                .chain(&s.qdd)
                .chain(&s.signals.theta)
                .chain(&s.signals.thetad)
                .chain(&s.signals.thetadd);
        assert!(
            all.copied()
                .chain(s.observed.iter().copied())
                .all(|x| x.is_finite()),
            "non-finite partial sample at t = {}",
            s.t
        );
    }
    // The same gait under the default law runs through.
    let mut ok = sc.clone();
    ok.model.set_selector("fin_law", "quasi-steady").unwrap();
    assert!(
        run(&ok.model, &ok.schedule(), &ok.initial, &ok.settings, |_| {}).is_ok(),
        "the quasi-steady turning run failed"
    );
}
