//! Shared helpers of the derivation and physics tests (`tests/tests/*.rs`).
//!
//! Nothing here calls the code under test to produce an expected value:
//! the kinematics below are written by hand from docs/model.md sections 1-2, so
//! that a test can hold the generated functions against them.

use boxfish::cpg::{Gait, Schedule};
use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Run, Settings, run};
use boxfish_generated::boxfish::{Observed, Parameters};
use nalgebra::{Matrix3, Vector3};

/// One degree in radians.
pub const DEG: f64 = std::f64::consts::PI / 180.0;

/// Solver settings for the tight conservation runs.
pub fn tight(duration: f64) -> Settings {
    Settings {
        duration,
        rtol: 1e-10,
        atol: 1e-12,
        output_interval: 0.01,
        ..Settings::default()
    }
}

/// A run of a constant gait that must succeed.
pub fn simulate(model: &Robot, gait: Gait, init: &Initial, settings: &Settings) -> Run {
    run(model, &Schedule::constant(gait), init, settings, |_| {})
        .unwrap_or_else(|f| panic!("the run failed: {f}"))
}

/// A deterministic xorshift64* generator: the tests draw the same states on
/// every run and every machine.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed (any value; 0 is replaced by a fixed odd constant).
    pub fn new(seed: u64) -> Self {
        Rng(if seed == 0 {
            0x9E37_79B9_7F4A_7C15
        } else {
            seed
        })
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [-a, a).
    pub fn sym(&mut self, a: f64) -> f64 {
        self.uniform(-a, a)
    }

    /// An array of values uniform in [-a, a).
    pub fn sym_array<const K: usize>(&mut self, a: f64) -> [f64; K] {
        std::array::from_fn(|_| self.sym(a))
    }
}

/// Elementary rotation about x (right-hand rule), mapping rotated to fixed coordinates.
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Elementary rotation about y.
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Elementary rotation about z.
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `R = Rz(psi) Ry(theta) Rx(phi)`, body to earth (docs/model.md 1, eq. 2).
pub fn body_rotation(q: &[f64; 6]) -> Matrix3<f64> {
    rot_z(q[5]) * rot_y(q[4]) * rot_x(q[3])
}

/// Body angular velocity in body coordinates from the Euler rates (docs/model.md 1, eq. 3).
pub fn body_omega(q: &[f64; 6], qd: &[f64; 6]) -> Vector3<f64> {
    let (phi, theta) = (q[3], q[4]);
    let (phid, thetad, psid) = (qd[3], qd[4], qd[5]);
    Vector3::new(
        phid - psid * theta.sin(),
        thetad * phi.cos() + psid * phi.sin() * theta.cos(),
        -thetad * phi.sin() + psid * phi.cos() * theta.cos(),
    )
}

/// Index of each rigid body in [`Bodies`].
pub const BODY: usize = 0;
pub const FIN_L: usize = 1;
pub const FIN_R: usize = 2;
pub const TAIL: usize = 3;

/// One rigid body's mass properties and motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    pub mass: f64,
    /// Diagonal inertia in the body's own frame axes.
    pub inertia: Vector3<f64>,
    /// Own frame to earth.
    pub rotation: Matrix3<f64>,
    /// Centre of mass, earth coordinates.
    pub cm: Vector3<f64>,
    /// Velocity of the centre of mass, earth coordinates.
    pub v: Vector3<f64>,
    /// Angular velocity in the body's own coordinates.
    pub omega: Vector3<f64>,
}

/// Body, left fin, right fin, tail (indices [`BODY`], [`FIN_L`], [`FIN_R`], [`TAIL`]).
pub type Bodies = [BodyState; 4];

/// Mass and diagonal inertia of each body, from the parameters.
pub fn mass_properties(p: &Parameters) -> [(f64, Vector3<f64>); 4] {
    [
        (p.m_b, Vector3::new(p.I_bx, p.I_by, p.I_bz)),
        (p.m_L, Vector3::new(p.I_Lx, p.I_Ly, p.I_Lz)),
        (p.m_R, Vector3::new(p.I_Rx, p.I_Ry, p.I_Rz)),
        (p.m_T, Vector3::new(p.I_Tx, p.I_Ty, p.I_Tz)),
    ]
}

/// Fin joint rotations H_L = Ry, H_R = Ry, H_T = Rz (docs/model.md 2).
pub fn fin_rotations(u: &[f64; 3]) -> [Matrix3<f64>; 3] {
    [rot_y(u[0]), rot_y(u[1]), rot_z(u[2])]
}

/// The four bodies' motion, written by hand from docs/model.md 2:
/// `r_i = R (H_i r_i^i + b_i) + r_b`,
/// `v_i = v_b + R (omega_b x rho_i + w_i x H_i r_i^i)`,
/// `omega_i^i = H_i^T (omega_b + w_i)`.
pub fn hand_kinematics(
    q: &[f64; 6],
    qd: &[f64; 6],
    u: &[f64; 3],
    ud: &[f64; 3],
    p: &Parameters,
) -> Bodies {
    let r = body_rotation(q);
    let rb = Vector3::new(q[0], q[1], q[2]);
    let vb = Vector3::new(qd[0], qd[1], qd[2]);
    let wb = body_omega(q, qd);
    let props = mass_properties(p);
    let h = fin_rotations(u);
    let joints = [
        Vector3::new(p.a, -p.b, 0.0),
        Vector3::new(p.a, p.b, 0.0),
        Vector3::new(p.c, -p.d, 0.0),
    ];
    let cps = [
        Vector3::new(-p.l_L, 0.0, 0.0),
        Vector3::new(-p.l_R, 0.0, 0.0),
        Vector3::new(-p.l_T, 0.0, 0.0),
    ];
    let rates = [
        Vector3::new(0.0, ud[0], 0.0),
        Vector3::new(0.0, ud[1], 0.0),
        Vector3::new(0.0, 0.0, ud[2]),
    ];
    let body = BodyState {
        mass: props[0].0,
        inertia: props[0].1,
        rotation: r,
        cm: rb,
        v: vb,
        omega: wb,
    };
    let fin = |i: usize| {
        let arm = h[i] * cps[i];
        let rho = arm + joints[i];
        BodyState {
            mass: props[i + 1].0,
            inertia: props[i + 1].1,
            rotation: r * h[i],
            cm: r * rho + rb,
            v: vb + r * (wb.cross(&rho) + rates[i].cross(&arm)),
            omega: h[i].transpose() * (wb + rates[i]),
        }
    };
    [body, fin(0), fin(1), fin(2)]
}

/// The four bodies' motion as the generated `observe` reports it (centres of
/// mass, their velocities, the frames' angular velocities), with the frame
/// rotations written by hand. The fins' C.M. is their force point (docs/model.md 2),
/// so `v_L`, `v_R`, `v_T` are the C.M. velocities; the body's is `v_body`.
pub fn observed_bodies(q: &[f64; 6], u: &[f64; 3], o: &Observed, p: &Parameters) -> Bodies {
    let r = body_rotation(q);
    let h = fin_rotations(u);
    let props = mass_properties(p);
    let v3 = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let make =
        |i: usize, rotation: Matrix3<f64>, cm: [f64; 3], v: [f64; 3], omega: [f64; 3]| BodyState {
            mass: props[i].0,
            inertia: props[i].1,
            rotation,
            cm: v3(cm),
            v: v3(v),
            omega: v3(omega),
        };
    [
        make(BODY, r, o.cm_body, o.v_body, o.omega_body),
        make(FIN_L, r * h[0], o.cm_fin_L, o.v_L, o.omega_fin_L),
        make(FIN_R, r * h[1], o.cm_fin_R, o.v_R, o.omega_fin_R),
        make(TAIL, r * h[2], o.cm_tail, o.v_T, o.omega_tail),
    ]
}

/// Total kinetic energy `sum 1/2 m v.v + 1/2 omega.(I omega)` (docs/model.md 4).
pub fn kinetic_energy(bodies: &Bodies) -> f64 {
    bodies
        .iter()
        .map(|b| {
            0.5 * b.mass * b.v.norm_squared()
                + 0.5 * b.omega.dot(&b.inertia.component_mul(&b.omega))
        })
        .sum()
}

/// Total mass.
pub fn total_mass(bodies: &Bodies) -> f64 {
    bodies.iter().map(|b| b.mass).sum()
}

/// Centre of mass of the whole system, earth coordinates.
pub fn system_cm(bodies: &Bodies) -> Vector3<f64> {
    bodies.iter().map(|b| b.mass * b.cm).sum::<Vector3<f64>>() / total_mass(bodies)
}

/// Total linear momentum `sum m v`, earth coordinates.
pub fn linear_momentum(bodies: &Bodies) -> Vector3<f64> {
    bodies.iter().map(|b| b.mass * b.v).sum()
}

/// Total angular momentum about the earth-fixed point `about`, earth
/// coordinates: `sum (r_i - about) x m_i v_i + R_i I_i omega_i^i`.
pub fn angular_momentum(bodies: &Bodies, about: &Vector3<f64>) -> Vector3<f64> {
    bodies
        .iter()
        .map(|b| {
            (b.cm - about).cross(&(b.mass * b.v)) + b.rotation * b.inertia.component_mul(&b.omega)
        })
        .sum()
}

/// Every number of an [`Observed`], for finiteness checks.
pub fn observed_numbers(o: &Observed) -> Vec<f64> {
    let mut v: Vec<f64> = Vec::new();
    for a in [
        &o.F_L,
        &o.r_L,
        &o.v_L,
        &o.F_R,
        &o.r_R,
        &o.v_R,
        &o.F_T,
        &o.r_T,
        &o.v_T,
        &o.F_body,
        &o.r_body,
        &o.v_body,
        &o.velocity_body,
        &o.omega_body,
        &o.velocity_fin_L,
        &o.omega_fin_L,
        &o.velocity_fin_R,
        &o.omega_fin_R,
        &o.velocity_tail,
        &o.omega_tail,
        &o.cm_body,
        &o.cm_fin_L,
        &o.cm_fin_R,
        &o.cm_tail,
    ] {
        v.extend_from_slice(a);
    }
    v.extend_from_slice(&o.Q);
    v.extend_from_slice(&[
        o.alpha_L, o.speed_L, o.alpha_R, o.speed_R, o.alpha_T, o.speed_T,
    ]);
    v
}

/// `|a - b| <= tol * scale`, with a message naming `what`.
#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, scale: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol * scale,
        "{what}: {a:e} vs {b:e} (difference {:e}, allowed {:e})",
        (a - b).abs(),
        tol * scale
    );
}

/// Largest absolute value of a slice (at least `floor`).
pub fn max_abs(values: &[f64], floor: f64) -> f64 {
    values.iter().fold(floor, |m, v| m.max(v.abs()))
}

/// Component-wise `a ~ b` to `rel` relative to the largest magnitude of `b`
/// (so that a component that should be 0 is held to the vector's scale).
#[track_caller]
pub fn assert_slice_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    let scale = max_abs(b, f64::MIN_POSITIVE);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_close(*x, *y, rel, scale, &format!("{what}[{k}]"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_follow_the_right_hand_rule() {
        let q = std::f64::consts::FRAC_PI_2;
        let close = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() < 1e-15;
        assert!(close(rot_z(q) * Vector3::x(), Vector3::y()));
        assert!(close(rot_y(q) * Vector3::z(), Vector3::x()));
        assert!(close(rot_x(q) * Vector3::y(), Vector3::z()));
        let r = body_rotation(&[0.0, 0.0, 0.0, 0.3, -0.4, 1.1]);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-15);
        assert!((r - rot_z(1.1) * rot_y(-0.4) * rot_x(0.3)).norm() == 0.0);
    }

    #[test]
    fn euler_rates_map_to_body_rates() {
        // Level body: the rates are the body rates; pitched by 90 deg, yaw
        // rate appears as (minus) roll rate.
        let w = body_omega(&[0.0; 6], &[0.0, 0.0, 0.0, 0.1, 0.2, 0.3]);
        assert!((w - Vector3::new(0.1, 0.2, 0.3)).norm() < 1e-15);
        let w = body_omega(
            &[0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0],
            &[0.0, 0.0, 0.0, 0.0, 0.0, 0.3],
        );
        assert!((w - Vector3::new(-0.3, 0.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn rng_is_deterministic_and_in_range() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        for _ in 0..1000 {
            let x = a.uniform(-2.0, 3.0);
            assert_eq!(x, b.uniform(-2.0, 3.0));
            assert!((-2.0..3.0).contains(&x));
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }
}

/// The boxfish as the tests read it: the runtime's generic model and
/// samples seen through the generated module's typed items (parameters by
/// field, the law enum, the `Observed` struct).
/// The cart-arm's parameters with every value moved away from its spec
/// default, so that a value baked into the generated code (instead of read
/// from `p`) shows up in a comparison with a hand derivation.
pub fn cart_arm_other_parameters() -> boxfish_generated::cart_arm::Parameters {
    boxfish_generated::cart_arm::Parameters {
        m_c: 3.7,
        I_c: 0.21,
        m_a: 0.85,
        I_a: 0.013,
        c: -0.35,
        l: 0.42,
        k_d: 2.3,
    }
}

pub mod boxfish_view {
    use boxfish::cpg::Gait;
    use boxfish::robot::Robot;
    use boxfish::simulate::{Initial, Sample, Settings};
    use boxfish_generated::boxfish::{self as generated, Boxfish, Laws, Observed, Parameters};

    use crate::{DEG, assert_close, simulate};

    /// Oscillator (and input) indices of the boxfish: `theta_L, theta_R, theta_T`.
    pub const LEFT: usize = 0;
    pub const RIGHT: usize = 1;
    pub const TAIL: usize = 2;
    /// Generalized coordinates.
    pub const N: usize = 6;

    /// The concrete boxfish behind a runtime model.
    pub fn typed(model: &Robot) -> &Boxfish {
        model
            .equations
            .as_any()
            .downcast_ref::<Boxfish>()
            .expect("a boxfish model")
    }

    pub fn params(model: &Robot) -> Parameters {
        typed(model).params
    }

    pub fn laws(model: &Robot) -> Laws {
        typed(model).laws
    }

    /// The boxfish with its spec's parameters.
    pub fn model() -> Robot {
        Robot::new("boxfish").unwrap()
    }

    /// The boxfish under one of its presets (by name, as the spec lists them).
    pub fn with_preset(name: &str) -> Robot {
        let mut m = model();
        m.apply_preset(name).unwrap();
        m
    }

    /// Straight swimming: only the tail beats (`K_T = k`), all three
    /// oscillators at `f` Hz.
    pub fn forward(f: f64, k: f64) -> Gait {
        Gait::beating(3, f, TAIL, k)
    }

    /// At rest at the origin.
    pub fn at_rest() -> Initial {
        Initial::zero(N)
    }

    /// `(q, qd)` of a sample.
    pub fn qv(s: &Sample) -> ([f64; N], [f64; N]) {
        (
            std::array::from_fn(|i| s.y[i]),
            std::array::from_fn(|i| s.y[N + i]),
        )
    }

    /// An asymmetric turning gait and its mirror image under the reflection
    /// Y -> -Y of the earth.
    ///
    /// The robot is symmetric about its x_b-z_b plane. The reflection maps
    /// Rz(psi) Ry(theta) Rx(phi) to Rz(-psi) Ry(theta) Rx(-phi), so
    /// (X, Y, Z, phi, theta, psi) -> (X, -Y, Z, -phi, theta, -psi); it swaps
    /// the pectoral fins (Ry is unchanged: theta_L <-> theta_R) and reverses
    /// the tail (Rz(theta_T) -> Rz(-theta_T)). The mirror of
    /// theta_T = X_T + K_T sin(2 pi f t) is -X_T - K_T sin(2 pi f t): both the
    /// offset and the amplitude change sign (flipping X_T alone gives a gait
    /// half a period out of phase, not the mirror). With equal frequencies the
    /// CPG phases start equal and stay equal, so the coupling term vanishes
    /// and a negative K_T has no other effect.
    pub fn mirrored_gaits() -> (Gait, Gait) {
        let base = forward(1.0, 20.0 * DEG)
            .with_offset(TAIL, 10.0 * DEG)
            .with_amplitude(LEFT, 15.0 * DEG)
            .with_amplitude(RIGHT, 5.0 * DEG);
        let mirror = forward(1.0, -20.0 * DEG)
            .with_offset(TAIL, -10.0 * DEG)
            .with_amplitude(LEFT, 5.0 * DEG)
            .with_amplitude(RIGHT, 15.0 * DEG);
        (base, mirror)
    }

    /// Runs [`mirrored_gaits`] from 0.1 m/s forward and asserts that the
    /// second run is the mirror image of the first at every sample (state
    /// to 1e-6, inputs to 1e-12); `what` names the case in the messages.
    /// Returns the largest state difference and the largest |Y|, |psi|
    /// reached (so the caller can check that the run really turned).
    pub fn assert_mirrored(model: &Robot, settings: &Settings, what: &str) -> (f64, f64) {
        let (base, mirror) = mirrored_gaits();
        let mut init = at_rest();
        init.qd[0] = 0.1;
        let sign = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
        let a = simulate(model, base, &init, settings);
        let b = simulate(model, mirror, &init, settings);
        assert_eq!(a.samples.len(), b.samples.len(), "{what}");
        let (mut worst, mut turned) = (0.0f64, 0.0f64);
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            assert_eq!(sa.t, sb.t, "{what}");
            let (qa, qda) = qv(sa);
            let (qb, qdb) = qv(sb);
            for k in 0..N {
                let at = |w: &str| format!("{what}, t = {:.2}: {w}[{k}]", sa.t);
                assert_close(qa[k], sign[k] * qb[k], 1e-6, 1.0, &at("q"));
                assert_close(qda[k], sign[k] * qdb[k], 1e-6, 1.0, &at("qd"));
                worst = worst
                    .max((qa[k] - sign[k] * qb[k]).abs())
                    .max((qda[k] - sign[k] * qdb[k]).abs());
            }
            // The inputs really are mirrored.
            assert_close(
                sa.signals.theta[LEFT],
                sb.signals.theta[RIGHT],
                1e-12,
                1.0,
                &format!("{what}: theta_L vs mirrored theta_R"),
            );
            assert_close(
                sa.signals.theta[TAIL],
                -sb.signals.theta[TAIL],
                1e-12,
                1.0,
                &format!("{what}: theta_T vs mirrored -theta_T"),
            );
            turned = turned.max(qa[5].abs()).max(qa[1].abs());
        }
        (worst, turned)
    }

    /// The joint angles and rates of a sample.
    pub fn inputs(s: &Sample) -> ([f64; 3], [f64; 3]) {
        (
            std::array::from_fn(|i| s.signals.theta[i]),
            std::array::from_fn(|i| s.signals.thetad[i]),
        )
    }

    /// The typed observed outputs at a sample, from the generated `observe`.
    pub fn observed(model: &Robot, s: &Sample) -> Observed {
        let (q, qd) = qv(s);
        let (u, ud) = inputs(s);
        generated::observe(&q, &qd, &u, &ud, &params(model), &laws(model))
    }
}
