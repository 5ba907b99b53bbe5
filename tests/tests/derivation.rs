//! Derivation tests: the generated equations (`boxfish-generated`) against
//! closed forms and hand-written kinematics, never against themselves.
//!
//! - The boxfish mass matrix is symmetric positive definite away from
//!   pitch = +-90 deg, and its translational block is the total mass.
//! - The boxfish Lagrangian and `observe`'s kinematics equal docs/model.md 2
//!   written out by hand.
//! - The second robot, `cart_arm`, has a closed form (derived by hand in
//!   [`cart_arm_closed_form`]); every generated function must match it, also
//!   with non-default parameters.
//! - At rest and near rest no function returns NaN, and at complete rest
//!   every force is exactly zero, under both fin laws.

use boxfish_generated::boxfish::{self, FinLaw, Laws, Parameters};
use boxfish_generated::cart_arm;
use boxfish_tests::{
    Rng, assert_close, assert_slice_close, cart_arm_other_parameters, hand_kinematics,
    kinetic_energy, max_abs, observed_bodies, observed_numbers,
};
use nalgebra::{SMatrix, Vector3};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// One boxfish state: coordinates, rates, fin angles and their two rates.
#[derive(Debug, Clone, Copy)]
struct State {
    q: [f64; 6],
    qd: [f64; 6],
    u: [f64; 3],
    ud: [f64; 3],
    udd: [f64; 3],
}

/// A random boxfish state: |pitch| < 80 deg, fin angles within 60 deg,
/// moderate rates.
fn random_state(rng: &mut Rng) -> State {
    let q = [
        rng.sym(2.0),
        rng.sym(2.0),
        rng.sym(2.0),
        rng.sym(std::f64::consts::PI),
        rng.sym(80.0 * DEG),
        rng.sym(std::f64::consts::PI),
    ];
    State {
        q,
        qd: rng.sym_array::<6>(1.0),
        u: rng.sym_array::<3>(60.0 * DEG),
        ud: rng.sym_array::<3>(4.0),
        udd: rng.sym_array::<3>(30.0),
    }
}

#[test]
fn boxfish_mass_matrix_is_symmetric_positive_definite() {
    let p = Parameters::default();
    let m_total = p.m_b + p.m_L + p.m_R + p.m_T;
    let mut rng = Rng::new(1);
    for case in 0..200 {
        let State { q, u, .. } = random_state(&mut rng);
        let m = boxfish::mass_matrix(&q, &u, &p);
        let mm = SMatrix::<f64, 6, 6>::from_fn(|i, j| m[i][j]);
        let scale = mm.amax();
        for (i, j) in (0..6).flat_map(|i| (0..6).map(move |j| (i, j))) {
            let what = format!("case {case}: M[{i}][{j}]");
            assert_close(
                mm[(i, j)],
                mm[(j, i)],
                1e-14,
                scale,
                &format!("{what} vs M[{j}][{i}]"),
            );
            // The translational block: d2L/dXd_i dXd_j = (sum of masses) delta_ij,
            // since every point's velocity has the body's translation rate added.
            if i < 3 && j < 3 {
                let expected = if i == j { m_total } else { 0.0 };
                assert_close(mm[(i, j)], expected, 1e-14, m_total, &what);
            }
        }
        assert!(
            mm.cholesky().is_some(),
            "case {case}: Cholesky of M failed at q = {q:?}, u = {u:?}"
        );
        let sym = 0.5 * (mm + mm.transpose());
        let smallest = sym.symmetric_eigenvalues().min();
        assert!(
            smallest > 0.0,
            "case {case}: smallest eigenvalue of M is {smallest:e} at q = {q:?}"
        );
    }
}

#[test]
fn boxfish_mass_matrix_degenerates_towards_vertical_pitch() {
    // Away from +-90 deg M is well conditioned; towards it the yaw and roll
    // columns become dependent (Euler singularity, docs/model.md 4), so the
    // smallest eigenvalue must shrink. This keeps the test above honest: it
    // would not notice a matrix that is positive definite for a wrong reason.
    let p = Parameters::default();
    let u = [0.2, -0.3, 0.4];
    let smallest = |pitch: f64| {
        let m = boxfish::mass_matrix(&[0.0, 0.0, 0.0, 0.3, pitch, 0.5], &u, &p);
        SMatrix::<f64, 6, 6>::from_fn(|i, j| m[i][j])
            .symmetric_eigenvalues()
            .min()
    };
    let near = smallest(89.9 * DEG);
    let level = smallest(0.0);
    assert!(
        near > 0.0 && near < 1e-4 * level,
        "smallest eigenvalue {near:e} at 89.9 deg vs {level:e} level"
    );
}

#[test]
fn boxfish_lagrangian_and_observed_kinematics_match_hand_kinematics() {
    // L = T (constant potential), T from docs/model.md 2 and 4 written by hand.
    let mut rng = Rng::new(2);
    let mut p = Parameters::default();
    for case in 0..100 {
        if case == 50 {
            // A lopsided robot, to catch a parameter swapped for its twin.
            p.m_L = 0.031;
            p.m_R = 0.019;
            p.I_Lx = 4e-6;
            p.I_Ly = 9e-5;
            p.I_Lz = 1.5e-5;
            p.I_Rz = 0.9e-5;
            p.l_L = 0.045;
            p.l_R = 0.055;
            p.l_T = 0.09;
            p.a = 0.035;
            p.b = 0.08;
            p.c = -0.12;
            p.d = 0.004;
            p.I_bx = 0.011;
            p.I_Tx = 4e-6;
            p.I_Ty = 7e-5;
        }
        let State { q, qd, u, ud, .. } = random_state(&mut rng);
        let hand = hand_kinematics(&q, &qd, &u, &ud, &p);
        let t_hand = kinetic_energy(&hand);
        let l = boxfish::lagrangian(&q, &qd, &u, &ud, &p);
        assert_close(
            l,
            t_hand,
            1e-12,
            t_hand,
            &format!("case {case}: lagrangian"),
        );

        let o = boxfish::observe(&q, &qd, &u, &ud, &p, &Laws::default());
        let obs = observed_bodies(&q, &u, &o, &p);
        for (k, (a, b)) in obs.iter().zip(&hand).enumerate() {
            let s = b.v.amax().max(1.0);
            for i in 0..3 {
                assert_close(
                    a.cm[i],
                    b.cm[i],
                    1e-12,
                    s.max(b.cm.amax()),
                    &format!("case {case}: body {k} cm[{i}]"),
                );
                assert_close(
                    a.v[i],
                    b.v[i],
                    1e-12,
                    s,
                    &format!("case {case}: body {k} v[{i}]"),
                );
                assert_close(
                    a.omega[i],
                    b.omega[i],
                    1e-12,
                    b.omega.amax().max(1.0),
                    &format!("case {case}: body {k} omega[{i}]"),
                );
            }
        }
        // The body's own velocity in its coordinates.
        let vb = hand[0].rotation.transpose() * hand[0].v;
        assert_slice_close(
            &o.velocity_body,
            vb.as_slice(),
            1e-12,
            &format!("case {case}: velocity_body"),
        );
    }
}

// ------------------------------------------------------------------ cart_arm

/// The cart-arm equations in closed form (derived by hand, not by the
/// generator): cart at (X, Y) with heading psi, arm joint at distance c ahead
/// of the cart's centre, arm C.M. at l from the joint, arm angle theta
/// prescribed. Arm C.M.: `(X + c cos psi + l cos(psi+theta), Y + c sin psi + l sin(psi+theta))`.
struct CartArm {
    mass: [[f64; 3]; 3],
    forcing: [f64; 3],
    q_forces: [f64; 3],
    momenta: [f64; 3],
    kinetic: f64,
    arm_cm: [f64; 2],
}

fn cart_arm_closed_form(
    q: &[f64; 3],
    qd: &[f64; 3],
    th: f64,
    thd: f64,
    thdd: f64,
    p: &cart_arm::Parameters,
) -> CartArm {
    let (psi, xd, yd, psid) = (q[2], qd[0], qd[1], qd[2]);
    let (s1, c1) = psi.sin_cos();
    let (s12, c12) = (psi + th).sin_cos();
    let (w1, w12) = (psid, psid + thd);
    let (c, l, ma) = (p.c, p.l, p.m_a);
    let a = c * s1 + l * s12;
    let b = c * c1 + l * c12;
    let m = p.m_c + p.m_a;
    let mass = [
        [m, 0.0, -ma * a],
        [0.0, m, ma * b],
        [
            -ma * a,
            ma * b,
            p.I_c + p.I_a + ma * (c * c + l * l + 2.0 * c * l * th.cos()),
        ],
    ];
    let forcing = [
        ma * (c * c1 * w1 * w1 + l * c12 * w12 * w12 + l * s12 * thdd),
        ma * (c * s1 * w1 * w1 + l * s12 * w12 * w12 - l * c12 * thdd),
        -(p.I_a + ma * l * l + ma * c * l * th.cos()) * thdd
            + ma * c * l * th.sin() * thd * (2.0 * psid + thd),
    ];
    // Arm C.M. velocity and the kinetic energy.
    let vax = xd - c * s1 * w1 - l * s12 * w12;
    let vay = yd + c * c1 * w1 + l * c12 * w12;
    let kinetic = 0.5 * p.m_c * (xd * xd + yd * yd)
        + 0.5 * p.I_c * w1 * w1
        + 0.5 * ma * (vax * vax + vay * vay)
        + 0.5 * p.I_a * w12 * w12;
    // dT/dqd: d v_a / d psid = (-A, B).
    let momenta = [
        p.m_c * xd + ma * vax,
        p.m_c * yd + ma * vay,
        p.I_c * w1 + p.I_a * w12 + ma * (-a * vax + b * vay),
    ];
    CartArm {
        mass,
        forcing,
        q_forces: [-p.k_d * xd, -p.k_d * yd, 0.0],
        momenta,
        kinetic,
        arm_cm: [q[0] + c * c1 + l * c12, q[1] + c * s1 + l * s12],
    }
}

fn check_cart_arm(p: &cart_arm::Parameters, seed: u64) {
    let mut rng = Rng::new(seed);
    let laws = cart_arm::Laws::default();
    for case in 0..50 {
        let q = [rng.sym(3.0), rng.sym(3.0), rng.sym(std::f64::consts::PI)];
        let qd = rng.sym_array::<3>(2.0);
        let (th, thd, thdd) = (rng.sym(std::f64::consts::PI), rng.sym(5.0), rng.sym(40.0));
        let (u, ud, udd) = ([th], [thd], [thdd]);
        let want = cart_arm_closed_form(&q, &qd, th, thd, thdd, p);
        let what = |name: &str| format!("seed {seed} case {case}: {name}");

        let m = cart_arm::mass_matrix(&q, &u, p);
        let flat_got: Vec<f64> = m.iter().flatten().copied().collect();
        let flat_want: Vec<f64> = want.mass.iter().flatten().copied().collect();
        assert_slice_close(&flat_got, &flat_want, 1e-12, &what("mass matrix"));

        let f = cart_arm::forcing(&q, &qd, &u, &ud, &udd, p);
        assert_slice_close(&f, &want.forcing, 1e-12, &what("forcing"));

        let g = cart_arm::generalized_forces(&q, &qd, &u, &ud, p, &laws);
        assert_slice_close(&g, &want.q_forces, 1e-12, &what("generalized forces"));

        let pm = cart_arm::momenta(&q, &qd, &u, &ud, p);
        assert_slice_close(&pm, &want.momenta, 1e-12, &what("momenta"));

        let l = cart_arm::lagrangian(&q, &qd, &u, &ud, p);
        assert_close(l, want.kinetic, 1e-12, want.kinetic, &what("lagrangian"));

        let o = cart_arm::observe(&q, &qd, &u, &ud, p, &laws);
        assert_slice_close(&o.Q, &want.q_forces, 1e-12, &what("observed Q"));
        assert_slice_close(&o.cm_arm[..2], &want.arm_cm, 1e-12, &what("arm C.M."));
        assert_eq!(o.cm_arm[2], 0.0, "{}", what("arm C.M. z"));
    }
}

#[test]
fn cart_arm_defaults_are_the_specs_values_in_si() {
    // model-spec/specs/cart_arm.toml writes m_a = 300 g, I_a = 40 g cm^2,
    // c = 20 cm: the generated defaults must be those values in SI, in the
    // spec's declaration order.
    let p = cart_arm::Parameters::default();
    let by_hand = [2.0, 0.05, 0.3, 40e-3 * 1e-4, 0.20, 0.15, 0.8];
    assert_slice_close(&p.values(), &by_hand, 1e-15, "cart_arm defaults");
    let spec = boxfish_model_spec::Spec::cart_arm();
    let names: Vec<&str> = spec.parameters.iter().map(|q| q.name.as_str()).collect();
    assert_eq!(names, cart_arm::PARAMETER_NAMES, "parameter order");
    for (q, v) in spec.parameters.iter().zip(by_hand) {
        assert_close(q.value, v, 1e-15, v, &format!("spec value of {}", q.name));
    }
}

#[test]
fn cart_arm_matches_closed_form_with_default_parameters() {
    check_cart_arm(&cart_arm::Parameters::default(), 3);
}

#[test]
fn cart_arm_matches_closed_form_with_other_parameters() {
    let p = cart_arm_other_parameters();
    assert_ne!(p.m_c, cart_arm::Parameters::default().m_c);
    check_cart_arm(&p, 4);
}

#[test]
fn cart_arm_equations_give_the_closed_form_accelerations() {
    // M qdd = forcing + Q solved with the generated terms equals the same
    // solve with the closed form; checks the split between the two sides.
    let p = cart_arm::Parameters::default();
    let laws = cart_arm::Laws::default();
    let mut rng = Rng::new(5);
    for case in 0..20 {
        let q = [rng.sym(1.0), rng.sym(1.0), rng.sym(3.0)];
        let qd = rng.sym_array::<3>(1.5);
        let (th, thd, thdd) = (rng.sym(2.0), rng.sym(4.0), rng.sym(20.0));
        let want = cart_arm_closed_form(&q, &qd, th, thd, thdd, &p);
        let solve = |m: [[f64; 3]; 3], rhs: [f64; 3]| {
            let mm = SMatrix::<f64, 3, 3>::from_fn(|i, j| m[i][j]);
            mm.cholesky().expect("M is SPD").solve(&Vector3::from(rhs))
        };
        let rhs_w: [f64; 3] = std::array::from_fn(|i| want.forcing[i] + want.q_forces[i]);
        let f = cart_arm::forcing(&q, &qd, &[th], &[thd], &[thdd], &p);
        let g = cart_arm::generalized_forces(&q, &qd, &[th], &[thd], &p, &laws);
        let rhs_g: [f64; 3] = std::array::from_fn(|i| f[i] + g[i]);
        let a_w = solve(want.mass, rhs_w);
        let a_g = solve(cart_arm::mass_matrix(&q, &[th], &p), rhs_g);
        assert_slice_close(
            a_g.as_slice(),
            a_w.as_slice(),
            1e-11,
            &format!("case {case}: accelerations"),
        );
    }
}

// ------------------------------------------------------------ no NaN at rest

#[test]
fn no_nan_at_or_near_rest_and_zero_forces_at_rest() {
    let p = Parameters::default();
    let rest = State {
        q: [0.0; 6],
        qd: [0.0; 6],
        u: [0.0; 3],
        ud: [0.0; 3],
        udd: [0.0; 3],
    };
    let mut cases: Vec<(&str, State)> = vec![
        ("complete rest", rest),
        (
            "rest, fins deflected",
            State {
                q: [0.1, -0.2, 0.3, 0.0, 0.0, 0.0],
                u: [0.2, -0.3, 0.35],
                ..rest
            },
        ),
        (
            "fins beating, body still",
            State {
                ud: [1.5, -2.0, 2.5],
                udd: [3.0, 1.0, -4.0],
                ..rest
            },
        ),
        (
            "fins beating at an angle, body still",
            State {
                u: [0.3, -0.3, 0.2],
                ud: [1.5, 1.5, -2.5],
                ..rest
            },
        ),
        (
            "tail only beating",
            State {
                ud: [0.0, 0.0, 2.0],
                ..rest
            },
        ),
    ];
    // Only the body moving: each rate alone, then all together.
    for k in 0..6 {
        let mut qd = [0.0; 6];
        qd[k] = if k < 3 { 0.2 } else { 0.5 };
        cases.push((
            "body moving along one rate, fins still",
            State {
                q: [0.0, 0.0, 0.0, 0.1, -0.2, 0.3],
                qd,
                ..rest
            },
        ));
    }
    cases.push((
        "body moving, fins still and deflected",
        State {
            qd: [0.1, 0.05, -0.02, 0.3, -0.2, 0.4],
            u: [0.2, 0.2, -0.3],
            ..rest
        },
    ));
    let mut checked = 0;
    for law in FinLaw::ALL {
        let laws = Laws {
            fin_law: law,
            ..Laws::default()
        };
        for (label, st) in &cases {
            let State { q, qd, u, ud, udd } = st;
            let what = format!("{} law, {label}", law.name());
            let o = boxfish::observe(q, qd, u, ud, &p, &laws);
            let g = boxfish::generalized_forces(q, qd, u, ud, &p, &laws);
            let f = boxfish::forcing(q, qd, u, ud, udd, &p);
            let m = boxfish::mass_matrix(q, u, &p);
            let all: Vec<f64> = observed_numbers(&o)
                .into_iter()
                .chain(g)
                .chain(f)
                .chain(m.iter().flatten().copied())
                .collect();
            assert!(
                all.iter().all(|x| x.is_finite()),
                "{what}: non-finite value in {o:?} / Q {g:?} / forcing {f:?}"
            );
            checked += 1;
        }
        // At complete rest every force, Q and the forcing are exactly zero.
        let State { q, qd, u, ud, udd } = rest;
        let o = boxfish::observe(&q, &qd, &u, &ud, &p, &laws);
        let g = boxfish::generalized_forces(&q, &qd, &u, &ud, &p, &laws);
        let f = boxfish::forcing(&q, &qd, &u, &ud, &udd, &p);
        for (name, v) in [
            ("F_L", o.F_L.as_slice()),
            ("F_R", &o.F_R),
            ("F_T", &o.F_T),
            ("F_body", &o.F_body),
            ("observed Q", &o.Q),
            ("generalized forces", &g),
            ("forcing", &f),
        ] {
            assert!(
                v.iter().all(|x| *x == 0.0),
                "{} law at rest: {name} = {v:?}, expected exactly 0",
                law.name()
            );
        }
    }
    assert_eq!(checked, FinLaw::ALL.len() * cases.len());
    // A fin beating with the body still feels the water (a force is there,
    // finite), so the checks above are not vacuous.
    let o = boxfish::observe(
        &rest.q,
        &rest.qd,
        &rest.u,
        &[0.0, 0.0, 2.0],
        &p,
        &Laws::default(),
    );
    assert!(
        max_abs(&o.F_T, 0.0) > 1e-3,
        "a beating tail at rest feels no force: {:?}",
        o.F_T
    );
}
