//! The boxfish's fluid forces written a second time, by hand, from
//! docs/model.md sections 2 and 3: they double-check the force-law text of
//! the boxfish spec (the spec's laws are evaluated in [`crate::applied`]).

use boxfish_model_spec::expr::sgn;
use nalgebra::{DVector, Matrix3, Vector3};

use crate::reference::Reference;
use crate::vectors::{rx, ry, rz};

/// Which fin force law of docs/model.md section 3 to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FinLaw {
    /// docs/model.md 3a: flat plate in the flow seen by the fin, four-quadrant AoA.
    QuasiSteady,
    /// docs/model.md 3b: the paper's eqs. 6-10 as printed.
    Paper,
    /// docs/model.md 3d: no circulatory force; the flow angle and speed are
    /// those of [`FinLaw::QuasiSteady`].
    None,
}

/// Which trailing-edge wake force of docs/model.md 3d to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WakeLaw {
    None,
    /// `F = m'_TE V_n (1/2 V_n tau - V_t n)` at each fin's trailing edge.
    Lighthill,
}

/// One fin's force and the kinematics it was computed from, all in earth
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinForce {
    /// Angle of attack (rad).
    pub alpha: f64,
    /// The speed the law uses: `|c|` for [`FinLaw::QuasiSteady`], `|v_i|` for
    /// [`FinLaw::Paper`].
    pub speed: f64,
    /// Force on the fin at its centre of pressure (N, earth frame).
    pub force: [f64; 3],
    /// Centre of pressure (m, earth frame).
    pub position: [f64; 3],
    /// Full velocity of the centre of pressure (m/s, earth frame).
    pub velocity: [f64; 3],
}

/// The boxfish's fluid forces, hand-written from docs/model.md section 3.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxfishForces {
    /// Generalized forces `Q_k = sum_j F_j . d r_j / d q_k` (fins and body drag).
    pub q_forces: DVector<f64>,
    /// Left pectoral, right pectoral, tail.
    pub fins: [FinForce; 3],
    /// Body drag at the body C.M. (N, earth frame).
    pub body_drag: [f64; 3],
    /// Wake force at each fin's trailing edge (N, earth frame), fins in the
    /// order of `fins`.
    pub wake: [[f64; 3]; 3],
}

impl Reference {
    /// A parameter the hand-written boxfish forces cannot do without.
    pub(crate) fn required(&self, name: &str) -> f64 {
        self.parameter(name).unwrap_or_else(|| {
            panic!("the boxfish forces need parameter `{name}`, which the spec lacks")
        })
    }

    pub(crate) fn frame_required(&self, name: &str) -> usize {
        self.spec.frame_index(name).unwrap_or_else(|| {
            panic!("the boxfish forces need frame `{name}`, which the spec lacks")
        })
    }

    /// The boxfish's fluid forces, written by hand from docs/model.md sections 2
    /// and 3 without the spec's frame tree or force-law text (the tree is only
    /// used for `d r / d q` in the generalized forces). `q = [X, Y, Z, phi,
    /// theta, psi]`, `u = [theta_L, theta_R, theta_T]`.
    ///
    /// # Panics
    /// If the spec lacks one of the boxfish's parameters or frames.
    pub fn boxfish_forces(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        law: FinLaw,
        wake: WakeLaw,
    ) -> BoxfishForces {
        self.check_sizes(q, Some(qd), u, Some(ud));
        assert_eq!(
            (self.n(), self.m()),
            (6, 3),
            "the boxfish has 6 coordinates and 3 inputs"
        );
        let p = |name: &str| self.required(name);
        let (rho, c_l, c_d) = (p("rho"), p("C_Lmax"), p("C_Dmax"));
        let (a, b, c, d) = (p("a"), p("b"), p("c"), p("d"));

        // docs/model.md 1: R = Rz(psi) Ry(theta) Rx(phi), omega_b from eq. 3.
        let (phi, theta, psi) = (q[3], q[4], q[5]);
        let (phid, thetad, psid) = (qd[3], qd[4], qd[5]);
        let rot = rz(psi) * ry(theta) * rx(phi);
        let omega_b = Vector3::new(
            phid - psid * theta.sin(),
            thetad * phi.cos() + psid * phi.sin() * theta.cos(),
            -thetad * phi.sin() + psid * phi.cos() * theta.cos(),
        );
        let r_b = Vector3::new(q[0], q[1], q[2]);
        let v_b = Vector3::new(qd[0], qd[1], qd[2]);

        // docs/model.md 2: joint origins, joint axes, fin parameters.
        struct Fin {
            frame: &'static str,
            axis: Vector3<f64>,
            /// The plate's normal (3d): z for the pectorals, y for the tail.
            normal: Vector3<f64>,
            joint: Vector3<f64>,
            area: f64,
            beta: f64,
            l: f64,
            /// Chord, trailing-edge span and added-mass coefficient (3d).
            chord: f64,
            span_te: f64,
            ca: f64,
        }
        let fins = [
            Fin {
                frame: "fin_L",
                axis: Vector3::y(),
                normal: Vector3::z(),
                joint: Vector3::new(a, -b, 0.0),
                area: p("S_L"),
                beta: p("beta_L"),
                l: p("l_L"),
                chord: p("e_L"),
                span_te: p("he_L"),
                ca: p("Ca_L"),
            },
            Fin {
                frame: "fin_R",
                axis: Vector3::y(),
                normal: Vector3::z(),
                joint: Vector3::new(a, b, 0.0),
                area: p("S_R"),
                beta: p("beta_R"),
                l: p("l_R"),
                chord: p("e_R"),
                span_te: p("he_R"),
                ca: p("Ca_R"),
            },
            Fin {
                frame: "tail",
                axis: Vector3::z(),
                normal: Vector3::y(),
                joint: Vector3::new(c, -d, 0.0),
                area: p("S_T"),
                beta: p("beta_T"),
                l: p("l_T"),
                chord: p("e_T"),
                span_te: p("he_T"),
                ca: p("Ca_T"),
            },
        ];

        let mut q_forces = DVector::zeros(6);
        let mut wake_forces = [[0.0; 3]; 3];
        let mut out = [FinForce {
            alpha: 0.0,
            speed: 0.0,
            force: [0.0; 3],
            position: [0.0; 3],
            velocity: [0.0; 3],
        }; 3];
        for (i, fin) in fins.iter().enumerate() {
            let (angle, rate) = (u[i], ud[i]);
            let h = if fin.axis == Vector3::z() {
                rz(angle)
            } else {
                ry(angle)
            };
            let w = fin.axis * rate;
            let cp = Vector3::new(-fin.l, 0.0, 0.0);
            let h_cp = h * cp;
            let rho_i = h_cp + fin.joint;
            let position = rot * rho_i + r_b;
            let velocity = v_b + rot * (omega_b.cross(&rho_i) + w.cross(&h_cp));

            let (alpha, speed, force) = match law {
                FinLaw::QuasiSteady | FinLaw::None => {
                    let u_i = v_b + rot * (omega_b.cross(&rho_i) + fin.beta * w.cross(&h_cp));
                    let c_i = -(rot * h).transpose() * u_i;
                    let c_in = c_i - c_i.dot(&fin.axis) * fin.axis;
                    let speed = c_in.norm();
                    if speed == 0.0 {
                        (0.0, 0.0, Vector3::zeros())
                    } else {
                        let plate = Vector3::new(-1.0, 0.0, 0.0);
                        let normal = fin.axis.cross(&plate);
                        let mut alpha = (-c_in.dot(&normal)).atan2(c_in.dot(&plate));
                        if alpha == -std::f64::consts::PI {
                            alpha = std::f64::consts::PI; // docs/model.md: in (-pi, pi]
                        }
                        let f_fin = 0.5
                            * rho
                            * fin.area
                            * speed
                            * (c_d * (1.0 - (2.0 * alpha).cos()) * c_in
                                + c_l * (2.0 * alpha).sin() * c_in.cross(&fin.axis));
                        let f_fin = if law == FinLaw::None {
                            Vector3::zeros()
                        } else {
                            f_fin
                        };
                        (alpha, speed, rot * h * f_fin)
                    }
                }
                FinLaw::Paper => {
                    let v_bf = v_b.norm();
                    let num = fin.beta * fin.l * rate * angle.cos();
                    let den = v_bf + fin.beta * fin.l * rate * angle.sin();
                    let alpha = atan_folded(num, den) + angle;
                    let speed = velocity.norm();
                    let k = 0.5 * rho * fin.area * speed * speed;
                    let f_l = k * c_l * (2.0 * alpha.abs()).sin();
                    let f_d = k * c_d * (1.0 - (2.0 * alpha.abs()).cos());
                    let s = sgn(rate);
                    let (sa, ca) = alpha.sin_cos();
                    // Eq. 9: pectoral and tail matrices, then H_i, then R.
                    let local = if fin.axis == Vector3::z() {
                        Matrix3::new(-ca, s * sa, 0.0, sa, s * ca, 0.0, 0.0, 0.0, 1.0)
                            * Vector3::new(f_d, f_l, 0.0)
                    } else {
                        Matrix3::new(-ca, 0.0, s * sa, 0.0, 1.0, 0.0, -sa, 0.0, -s * ca)
                            * Vector3::new(f_d, 0.0, f_l)
                    };
                    (alpha, speed, rot * h * local)
                }
            };
            let frame = self.frame_required(fin.frame);
            q_forces += self.generalized_force_of(frame, cp.into(), force.into(), q, u);

            // docs/model.md 3d: the momentum shed at the trailing edge.
            if wake == WakeLaw::Lighthill {
                let te = Vector3::new(-fin.chord, 0.0, 0.0);
                let h_te = h * te;
                let v_te = v_b + rot * (omega_b.cross(&(h_te + fin.joint)) + w.cross(&h_te));
                let v_fin = (rot * h).transpose() * v_te;
                let (v_t, v_n) = (v_fin.x, v_fin.dot(&fin.normal));
                let m_te = fin.ca * std::f64::consts::PI / 4.0 * rho * fin.span_te.powi(2);
                let f_fin = m_te * v_n * (0.5 * v_n * Vector3::x() - v_t * fin.normal);
                let f_earth = rot * h * f_fin;
                q_forces += self.generalized_force_of(frame, te.into(), f_earth.into(), q, u);
                wake_forces[i] = f_earth.into();
            }
            out[i] = FinForce {
                alpha,
                speed,
                force: force.into(),
                position: position.into(),
                velocity: velocity.into(),
            };
        }

        // docs/model.md 3c: quadratic drag against each body-axis velocity component.
        let vb_body = rot.transpose() * v_b;
        let coefficients = [
            p("C_Dxy") * p("S_xy"),
            p("C_Dxz") * p("S_xz"),
            p("C_Dz") * p("S_z"),
        ];
        let drag_body =
            Vector3::from_fn(|k, _| -0.5 * rho * coefficients[k] * vb_body[k] * vb_body[k].abs());
        let drag = rot * drag_body;
        let body = self.frame_required("body");
        q_forces += self.generalized_force_of(body, [0.0; 3], drag.into(), q, u);

        BoxfishForces {
            q_forces,
            fins: out,
            body_drag: drag.into(),
            wake: wake_forces,
        }
    }
}

/// The acute-angle `atan(num / den)` of eq. 6, made total: `sgn(num) pi/2`
/// where the denominator vanishes, 0 when both do (never NaN).
pub(crate) fn atan_folded(num: f64, den: f64) -> f64 {
    if den == 0.0 {
        sgn(num) * std::f64::consts::FRAC_PI_2
    } else {
        (num / den).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;
    #[allow(unused_imports)]
    use std::f64::consts::{PI, TAU};

    /// The spec's force points and frames are the C.P.s `boxfish_forces`
    /// hand-writes (docs/model.md 2: `[-l_i, 0, 0]` in the fin frame).
    #[test]
    fn spec_force_points_are_the_hand_written_ones() {
        let r = boxfish();
        for (name, frame, l) in [
            ("L", "fin_L", "l_L"),
            ("R", "fin_R", "l_R"),
            ("T", "tail", "l_T"),
            ("body", "body", ""),
        ] {
            let force = r.spec().forces.iter().find(|f| f.name == name).unwrap();
            assert_eq!(
                force.frame,
                r.spec().frame_index(frame).unwrap(),
                "force {name}"
            );
            let expected = if l.is_empty() {
                0.0
            } else {
                -r.parameter(l).unwrap()
            };
            assert_eq!(
                r.resolve_point(&force.point).unwrap(),
                [expected, 0.0, 0.0],
                "force {name}"
            );
        }
        let joint = &r.spec().frames[r.spec().frame_index("fin_L").unwrap()].offset;
        assert!(r.resolve_point(joint).is_ok());
        let body_offset = &r.spec().frames[r.spec().frame_index("body").unwrap()].offset;
        assert!(
            r.resolve_point(body_offset).is_err(),
            "X, Y, Z are coordinates, not fixed"
        );
    }

    /// The hand-written kinematics of `boxfish_forces` against the spec's
    /// frame tree, and the Lagrangian against docs/model.md 4 written out.
    #[test]
    fn boxfish_hand_kinematics_match_frame_tree() {
        let r = boxfish();
        let mut rng = Rng::new(9);
        let frames = ["fin_L", "fin_R", "tail"].map(|n| r.spec().frame_index(n).unwrap());
        let ls = ["l_L", "l_R", "l_T"].map(|n| r.parameter(n).unwrap());
        let body = r.spec().frame_index("body").unwrap();
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let f = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
            let mut kinetic = 0.0;
            let vb = [qd[0], qd[1], qd[2]];
            let wb = r.frame_angular_velocity(body, &q, &qd, &u, &ud);
            let ib = ["I_bx", "I_by", "I_bz"].map(|n| r.parameter(n).unwrap());
            kinetic += 0.5 * r.parameter("m_b").unwrap() * vb.iter().map(|x| x * x).sum::<f64>();
            kinetic += 0.5 * (0..3).map(|k| ib[k] * wb[k] * wb[k]).sum::<f64>();
            for (i, name) in ["L", "R", "T"].iter().enumerate() {
                let cp = [-ls[i], 0.0, 0.0];
                let pos = r.point_position(frames[i], cp, &q, &u);
                let vel = r.point_velocity(frames[i], cp, &q, &qd, &u, &ud);
                assert_close(&f.fins[i].position, &pos, 1e-14, "fin C.P. position");
                assert_close(&f.fins[i].velocity, &vel, 1e-13, "fin C.P. velocity");
                // docs/model.md 2: omega_i^i = H_i^T (omega_b + w_i).
                let mut w = Vector3::from(wb);
                let h = if i == 2 {
                    w.z += ud[i];
                    rz(u[i])
                } else {
                    w.y += ud[i];
                    ry(u[i])
                };
                let wi = h.transpose() * w;
                let omega = r.frame_angular_velocity(frames[i], &q, &qd, &u, &ud);
                assert_close(&omega, wi.as_slice(), 1e-13, "fin angular velocity");
                let m = r.parameter(&format!("m_{name}")).unwrap();
                let inertia =
                    ["x", "y", "z"].map(|a| r.parameter(&format!("I_{name}{a}")).unwrap());
                kinetic += 0.5 * m * vel.iter().map(|x| x * x).sum::<f64>();
                kinetic += 0.5 * (0..3).map(|k| inertia[k] * wi[k] * wi[k]).sum::<f64>();
            }
            let l = r.lagrangian(&q, &qd, &u, &ud);
            assert!(
                (l - kinetic).abs() <= 1e-13 * kinetic,
                "L = {l}, written out {kinetic}"
            );
        }
    }

    /// docs/model.md 3a, last point: in the paper's regime (body not rotating,
    /// moving forward, `v_bf + beta l thetad sin(theta) > 0`, sgn(alpha) =
    /// sgn(thetad)) the two laws give the same AoA, and the same force once
    /// both use the speed of the same velocity triangle.
    #[test]
    fn fin_laws_agree_in_the_papers_regime() {
        for beta in [1.0, 0.6] {
            let mut r = boxfish();
            for name in ["beta_L", "beta_R", "beta_T"] {
                r.set_parameter(name, beta).unwrap();
            }
            let ls = ["l_L", "l_R", "l_T"].map(|n| r.parameter(n).unwrap());
            let areas = ["S_L", "S_R", "S_T"].map(|n| r.parameter(n).unwrap());
            let mut rng = Rng::new(10);
            let mut checked = 0;
            let mut skipped_sign = 0;
            for _ in 0..200 {
                let mut q = rng.vec(6, -1.0, 1.0);
                q[3] = rng.uniform(-1.0, 1.0);
                q[4] = rng.uniform(-1.0, 1.0);
                q[5] = rng.uniform(-3.0, 3.0);
                let speed = rng.uniform(0.02, 0.5);
                // Forward along the body's x axis, no rotation.
                let rot = rz(q[5]) * ry(q[4]) * rx(q[3]);
                let v = rot * Vector3::new(speed, 0.0, 0.0);
                let qd = vec![v.x, v.y, v.z, 0.0, 0.0, 0.0];
                let u = rng.vec(3, -0.7, 0.7);
                let ud = rng.vec(3, -6.0, 6.0);
                let qs = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
                let paper = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::Paper, WakeLaw::None);
                for i in 0..3 {
                    let den = speed + beta * ls[i] * ud[i] * u[i].sin();
                    if den <= 0.0 {
                        continue;
                    }
                    let (a, b) = (&qs.fins[i], &paper.fins[i]);
                    assert!(
                        (a.alpha - b.alpha).abs() <= 1e-12 * b.alpha.abs().max(1e-3),
                        "beta {beta}, fin {i}: alpha {} (quasi-steady) vs {} (paper)",
                        a.alpha,
                        b.alpha
                    );
                    if sgn(a.alpha) != sgn(ud[i]) {
                        skipped_sign += 1;
                        continue;
                    }
                    // Quasi-steady uses |c| (the beta-slowed triangle), the
                    // paper |v_i|: compare F / speed^2. The tolerance is
                    // relative to the force scale 0.5 rho S C_Lmax v^2, not to
                    // |F| alone: near alpha = 0 the AoA is a cancellation
                    // (theta_i + atan(..) ~ 0), F ~ alpha, and the two routes
                    // round alpha differently by ~1e-17 rad.
                    let scale = 0.5
                        * r.parameter("rho").unwrap()
                        * areas[i]
                        * r.parameter("C_Lmax").unwrap();
                    let fa = Vector3::from(a.force) / (a.speed * a.speed);
                    let fb = Vector3::from(b.force) / (b.speed * b.speed);
                    assert!(
                        (fa - fb).norm() <= 1e-12 * (fb.norm() + scale),
                        "beta {beta}, fin {i}: F/v^2 {fa:?} (quasi-steady) vs {fb:?} (paper), alpha {}",
                        a.alpha
                    );
                    if beta == 1.0 {
                        assert!(
                            (a.speed - b.speed).abs() <= 1e-13 * b.speed,
                            "same triangle when beta = 1"
                        );
                        let (fa, fb) = (Vector3::from(a.force), Vector3::from(b.force));
                        let scale = scale * b.speed * b.speed;
                        assert!(
                            (fa - fb).norm() <= 1e-12 * (fb.norm() + scale),
                            "beta 1, fin {i}: {fa:?} vs {fb:?}, alpha {}",
                            a.alpha
                        );
                    } else {
                        // The default beta: same direction, magnitudes in the
                        // ratio of the two speeds squared, so not equal.
                        assert!(a.speed < b.speed);
                    }
                    checked += 1;
                }
            }
            println!("beta {beta}: {checked} fin checks, {skipped_sign} skipped on sign");
            assert!(
                checked >= 200,
                "only {checked} fin checks ran (beta {beta}, {skipped_sign} skipped on sign)"
            );
        }
    }

    /// With the default beta = 0.6 the paper's `v_if = |v_i|` is not the
    /// speed of the triangle its AoA comes from: the forces differ by
    /// `|c|^2 / |v_i|^2` (documented, not hidden).
    #[test]
    fn paper_speed_is_the_full_velocity() {
        let r = boxfish();
        let q = vec![0.0; 6];
        let qd = vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = vec![0.0, 0.0, 0.2];
        let ud = vec![0.0, 0.0, 2.0];
        let qs = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
        let paper = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::Paper, WakeLaw::None);
        let v = Vector3::from(paper.fins[2].velocity).norm();
        assert_eq!(paper.fins[2].speed, v);
        assert!(
            qs.fins[2].speed < v,
            "the beta-slowed flow is slower than the fin"
        );
        assert!(Vector3::from(qs.fins[2].force).norm() < Vector3::from(paper.fins[2].force).norm());
    }

    #[test]
    fn tail_beat_gives_thrust() {
        let r = boxfish();
        let q = vec![0.0; 6];
        let qd = vec![0.1, 0.0, 0.0, 0.0, 0.0, 0.0];
        let u = vec![0.0; 3];
        for thetad in [0.1, 1.0, 5.0] {
            let ud = vec![0.0, 0.0, thetad];
            let f = r.boxfish_forces(&q, &qd, &u, &ud, FinLaw::QuasiSteady, WakeLaw::None);
            // At zero attitude the body x axis is the earth X axis.
            assert!(
                f.fins[2].force[0] > 0.0,
                "thetad_T = {thetad}: tail force {:?}",
                f.fins[2].force
            );
            assert!(f.fins[2].alpha > 0.0);
            // The beating tail's lateral force opposes its motion (tail tip
            // moving to -y for thetad > 0 with the tail behind the joint).
            assert!(f.fins[2].force[1] > 0.0);
            // Still pectoral fins in a forward flow see alpha = 0: no force.
            assert_eq!(f.fins[0].force, [0.0; 3]);
            // Eq. 11: surge drag 0.5 rho C_Dxy S_xy v^2, against the motion.
            let p = |n: &str| r.parameter(n).unwrap();
            let drag = -0.5 * p("rho") * p("C_Dxy") * p("S_xy") * 0.1 * 0.1;
            assert_close(&f.body_drag, &[drag, 0.0, 0.0], 1e-15, "body drag");
        }
    }

    #[test]
    fn robot_at_rest_has_no_forces_and_no_nan() {
        let r = boxfish();
        let mut rng = Rng::new(11);
        for k in 0..10 {
            let (mut q, _, mut u, _) = boxfish_state(&mut rng);
            if k == 0 {
                q = vec![0.0; 6];
                u = vec![0.0; 3];
            }
            let (qd, ud) = (vec![0.0; 6], vec![0.0; 3]);
            for law in [FinLaw::QuasiSteady, FinLaw::Paper] {
                let f = r.boxfish_forces(&q, &qd, &u, &ud, law, WakeLaw::None);
                assert!(
                    f.q_forces.iter().all(|x| *x == 0.0),
                    "{law:?}: Q = {}",
                    f.q_forces
                );
                assert_eq!(f.body_drag, [0.0; 3]);
                for fin in &f.fins {
                    assert_eq!(fin.force, [0.0; 3], "{law:?}");
                    assert!(fin.alpha.is_finite() && fin.speed == 0.0);
                }
            }
            let forcing = r.forcing(&q, &qd, &u, &ud, &[0.0; 3]);
            assert!(
                forcing.iter().all(|x| *x == 0.0),
                "forcing at rest {forcing}"
            );
        }
    }

    #[test]
    fn paper_law_guards_its_atan() {
        assert_eq!(atan_folded(0.0, 0.0), 0.0);
        assert_eq!(atan_folded(2.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan_folded(-2.0, 0.0), -std::f64::consts::FRAC_PI_2);
        assert_eq!(sgn(0.0), 0.0);
        // A fin beating with the body at rest: den = 0 at theta_i = 0.
        let r = boxfish();
        let f = r.boxfish_forces(
            &[0.0; 6],
            &[0.0; 6],
            &[0.0; 3],
            &[1.0, -1.0, 2.0],
            FinLaw::Paper,
            WakeLaw::None,
        );
        for fin in &f.fins {
            assert!(
                fin.force.iter().all(|x| x.is_finite())
                    && fin.alpha.abs() == std::f64::consts::FRAC_PI_2
            );
        }
        assert!(f.q_forces.iter().all(|x| x.is_finite()));
    }

    /// The spec's force laws evaluated by the reference give the boxfish's
    /// fluid forces written by hand, under every fin law and wake law (the
    /// zero-default heave drag and tail offset switched on, so that every
    /// line counts).
    #[test]
    fn spec_laws_give_the_hand_written_boxfish_forces() {
        let mut r = boxfish();
        for (name, value) in [("S_z", 0.012), ("C_Dz", 0.4), ("d", 0.01)] {
            r.set_parameter(name, value).unwrap();
        }
        assert_eq!(
            r.force_names(),
            ["L", "R", "T", "body", "wake_L", "wake_R", "wake_T"]
        );
        let fin_laws = [
            (0, FinLaw::QuasiSteady, "quasi-steady"),
            (1, FinLaw::Paper, "paper"),
            (2, FinLaw::None, "no-fin-force"),
        ];
        let wake_laws = [(0, WakeLaw::None), (1, WakeLaw::Lighthill)];
        let mut rng = Rng::new(12);
        let mut wake_seen = 0.0f64;
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            for (option, law, law_name) in fin_laws {
                for (wake_option, wake) in wake_laws {
                    let spec = r.applied_forces(&q, &qd, &u, &ud, &[option, wake_option]);
                    let hand = r.boxfish_forces(&q, &qd, &u, &ud, law, wake);
                    let what = format!("{law:?}, {wake:?}");
                    assert_close(
                        spec.q_forces.as_slice(),
                        hand.q_forces.as_slice(),
                        1e-13,
                        &what,
                    );
                    for (i, fin) in hand.fins.iter().enumerate() {
                        let f = &spec.forces[i];
                        assert_eq!(f.law, law_name);
                        assert_close(&f.force, &fin.force, 1e-13, &what);
                        assert_close(&f.position, &fin.position, 1e-14, &what);
                        assert_close(&f.velocity, &fin.velocity, 1e-14, &what);
                        let value = |o: &str| f.observed.iter().find(|x| x.0 == o).unwrap().1;
                        let d = (value("alpha") - fin.alpha + PI).rem_euclid(TAU) - PI;
                        assert!(
                            d.abs() < 1e-13,
                            "{what} alpha {} vs {}",
                            value("alpha"),
                            fin.alpha
                        );
                        assert!((value("speed") - fin.speed).abs() < 1e-14 * fin.speed.max(1.0));
                        // The wake force at the fin's trailing edge.
                        let w = &spec.forces[4 + i];
                        assert_close(&w.force, &hand.wake[i], 1e-13, &what);
                        wake_seen = wake_seen.max(w.force[0].abs());
                    }
                    if law == FinLaw::None {
                        assert!(hand.fins.iter().all(|f| f.force == [0.0; 3]));
                    }
                    assert_close(&spec.forces[3].force, &hand.body_drag, 1e-14, &what);
                    assert!(hand.body_drag[2] != 0.0, "heave drag switched on");
                }
            }
        }
        assert!(wake_seen > 0.0, "no wake force was ever compared");
    }

    /// The kinematic built-ins against the hand-written kinematics of the
    /// tail (docs/model.md 2): `vj = H^T (w x H cp)`, `vp` the body C.M.'s velocity,
    /// all in the tail's axes; the body's drag point is its origin, so its own
    /// rotation moves it not at all (`vj = 0`), and its parent is the earth.
    #[test]
    fn builtins_are_the_hand_written_kinematics() {
        let r = boxfish();
        let mut rng = Rng::new(13);
        for _ in 0..20 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let f = r.applied_forces(&q, &qd, &u, &ud, &[0, 0]);
            let rot = rz(q[5]) * ry(q[4]) * rx(q[3]);
            let h = rz(u[2]);
            let cp = Vector3::new(-r.parameter("l_T").unwrap(), 0.0, 0.0);
            let w = Vector3::z() * ud[2];
            let vj = h.transpose() * w.cross(&(h * cp));
            let v_b = Vector3::new(qd[0], qd[1], qd[2]);
            let vp = (rot * h).transpose() * v_b;
            let v = (rot * h).transpose() * Vector3::from(f.forces[2].velocity);
            let b = f.forces[2].builtins;
            assert_close(&b.vj, vj.as_slice(), 1e-14, "vj");
            assert_close(&b.vp, vp.as_slice(), 1e-14, "vp");
            assert_close(&b.v, v.as_slice(), 1e-14, "v");
            assert_eq!(b.joint, Some((u[2], ud[2])));
            let body = f.forces[3].builtins;
            assert_eq!((body.vj, body.vp, body.joint), ([0.0; 3], [0.0; 3], None));
            assert_close(&body.v, (rot.transpose() * v_b).as_slice(), 1e-14, "v body");
        }
    }
}
