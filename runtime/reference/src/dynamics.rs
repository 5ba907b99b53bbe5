//! The Lagrangian over num-dual (bodies plus fluid energy), and `M`, the
//! forcing, the joint torques and the momenta from its derivatives.

use nalgebra::{DMatrix, DVector};
use num_dual::{Dual2DVec64, DualDVec64, DualNum, hessian};

use crate::kinematics::{Args, FrameState};
use crate::reference::Reference;
use crate::vectors::{V3, check_len, dot, f64_slice, mat_t_vec};

impl Reference {
    /// The kinetic energy of the water term `k` carries (docs/model.md 3d),
    /// from its frame's motion in its own axes.
    pub(crate) fn fluid_energy_of<T: DualNum<f64>>(&self, k: usize, fs: &FrameState<T>) -> T {
        let e = &self.energies[k];
        let v = mat_t_vec(&fs.rot, &fs.velocity);
        let builtins: Vec<T> = v.into_iter().chain(fs.omega.iter().cloned()).collect();
        self.evaluate(builtins, &e.arguments, &e.definitions)[e.energy].clone()
    }

    /// `L = sum_bodies 1/2 m v_cm.v_cm + 1/2 omega.(I omega)` (docs/model.md 4)
    /// plus the scale times every fluid-energy term (docs/model.md 3d),
    /// generic so that one function gives values and every derivative.
    pub(crate) fn lagrangian_of<T: DualNum<f64>>(&self, x: &Args<T>) -> T {
        let states = self.frame_states(x);
        let mut l = T::zero();
        let scale = self.energy_scale.map_or(1.0, |i| self.values[i]);
        if scale != 0.0 {
            for (k, e) in self.energies.iter().enumerate() {
                l += self.fluid_energy_of(k, &states[e.frame]) * scale;
            }
        }
        for b in &self.bodies {
            let fs = &states[b.frame];
            let p: V3<T> = std::array::from_fn(|i| self.value(&b.center_of_mass[i], x));
            let pd: V3<T> = std::array::from_fn(|i| self.rate(&b.center_of_mass[i], x));
            let v = fs.point_velocity(&p, &pd);
            l += dot(&v, &v) * (0.5 * self.values[b.mass]);
            let w = &fs.omega;
            for (wk, &i) in w.iter().zip(&b.inertia) {
                l += wk.clone() * wk * (0.5 * self.values[i]);
            }
            // The off-diagonal entries of omega . (I omega), twice each.
            if let Some([xy, xz, yz]) = b.products {
                l += w[0].clone() * &w[1] * self.values[xy]
                    + w[0].clone() * &w[2] * self.values[xz]
                    + w[1].clone() * &w[2] * self.values[yz];
            }
        }
        l
    }

    /// The Lagrangian's value.
    pub fn lagrangian(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> f64 {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.lagrangian_of(&Args { q, qd, u, ud })
    }

    /// `L`, its gradient and its Hessian over `z = [q, qd, u, ud]`, from one
    /// second-order dual evaluation.
    pub(crate) fn lagrangian_hessian(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> (f64, DVector<f64>, DMatrix<f64>) {
        // A dynamic-size dual: its derivative parts are `None` for constants
        // (parameters, zeros), which measured faster than a stack-allocated
        // `Dual2SVec64<18>` that always carries its full 18 x 18 Hessian.
        let (n, m) = (self.n(), self.m());
        let z = DVector::from_iterator(2 * (n + m), q.iter().chain(qd).chain(u).chain(ud).copied());
        hessian(
            |z: DVector<Dual2DVec64>| {
                let z = z.as_slice();
                let (q, rest) = z.split_at(n);
                let (qd, rest) = rest.split_at(n);
                let (u, ud) = rest.split_at(m);
                self.lagrangian_of(&Args { q, qd, u, ud })
            },
            &z,
        )
    }

    /// The mass matrix `M = d2L / dqd dqd`.
    ///
    /// The Lagrangian is quadratic in the rates, so `M` does not depend on
    /// them: the Hessian is taken over `qd` alone, at zero rates.
    pub fn mass_matrix(&self, q: &[f64], u: &[f64]) -> DMatrix<f64> {
        self.check_sizes(q, None, u, None);
        let (n, m) = (self.n(), self.m());
        let (_, _, h) = hessian(
            |qd: DVector<Dual2DVec64>| {
                let q = f64_slice::<Dual2DVec64>(q);
                let u = f64_slice::<Dual2DVec64>(u);
                let ud = vec![Dual2DVec64::from(0.0); m];
                self.lagrangian_of(&Args {
                    q: &q,
                    qd: qd.as_slice(),
                    u: &u,
                    ud: &ud,
                })
            },
            &DVector::zeros(n),
        );
        h
    }

    /// The right-hand side without generalized forces,
    /// `dL/dq - (d2L/dqd dq) qd - (d2L/dqd du) ud - (d2L/dqd dud) udd`,
    /// so that `M qdd = forcing + Q` (docs/model.md 4, the total time derivative of
    /// `dL/dqd` expanded with `u` prescribed).
    pub fn forcing(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> DVector<f64> {
        self.dynamics(q, qd, u, ud, udd).1
    }

    /// `(M, forcing)` from a single Hessian over `z = [q, qd, u, ud]`, for
    /// callers that need both (cheaper than [`Self::mass_matrix`] plus
    /// [`Self::forcing`]).
    pub fn dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>) {
        self.check_sizes(q, Some(qd), u, Some(ud));
        let (n, m) = (self.n(), self.m());
        check_len("udd", udd, m, "inputs");
        let (_, g, h) = self.lagrangian_hessian(q, qd, u, ud);
        // Blocks of z: q at 0, qd at n, u at 2n, ud at 2n + m.
        let (iq, iqd, iu, iud) = (0, n, 2 * n, 2 * n + m);
        let mass = h.view((iqd, iqd), (n, n)).into_owned();
        let qd_v = DVector::from_column_slice(qd);
        let ud_v = DVector::from_column_slice(ud);
        let udd_v = DVector::from_column_slice(udd);
        let forcing = g.rows(iq, n).into_owned()
            - h.view((iqd, iq), (n, n)) * qd_v
            - h.view((iqd, iu), (n, m)) * ud_v
            - h.view((iqd, iud), (n, m)) * udd_v;
        (mass, forcing)
    }

    /// The torque each input's motor supplies,
    /// `tau_j = d/dt(dL/dud_j) - dL/du_j - Q_uj`, from the same Hessian of
    /// `L` over `z = [q, qd, u, ud]` as [`Self::dynamics`]:
    /// `d/dt(dL/dud) = (d2L/dud dqd) qdd + (d2L/dud dq) qd + (d2L/dud du) ud + (d2L/dud dud) udd`.
    /// `input_forces` is `Q_u` ([`AppliedForces::input_forces`]).
    #[allow(clippy::too_many_arguments)]
    pub fn joint_torques(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
        input_forces: &DVector<f64>,
    ) -> DVector<f64> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        let (n, m) = (self.n(), self.m());
        check_len("qdd", qdd, n, "coordinates");
        check_len("udd", udd, m, "inputs");
        let (_, g, h) = self.lagrangian_hessian(q, qd, u, ud);
        let (iq, iqd, iu, iud) = (0, n, 2 * n, 2 * n + m);
        let v = |x: &[f64]| DVector::from_column_slice(x);
        h.view((iud, iqd), (m, n)) * v(qdd)
            + h.view((iud, iq), (m, n)) * v(qd)
            + h.view((iud, iu), (m, m)) * v(ud)
            + h.view((iud, iud), (m, m)) * v(udd)
            - g.rows(iu, m)
            - input_forces
    }

    /// The generalized momenta `dL/dqd`, by forward-mode AD.
    pub fn momenta(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> DVector<f64> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        num_dual::gradient(
            |qd: DVector<DualDVec64>| {
                let q = f64_slice::<DualDVec64>(q);
                let u = f64_slice::<DualDVec64>(u);
                let ud = f64_slice::<DualDVec64>(ud);
                self.lagrangian_of(&Args {
                    q: &q,
                    qd: qd.as_slice(),
                    u: &u,
                    ud: &ud,
                })
            },
            &DVector::from_column_slice(qd),
        )
        .1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;
    use boxfish_model_spec::Spec;
    use nalgebra::Matrix3;
    #[allow(unused_imports)]
    use std::f64::consts::{PI, TAU};

    /// The cart-arm's mass matrix and forcing in closed form.
    fn cart_arm_closed_form(
        r: &Reference,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        udd: &[f64],
    ) -> (DMatrix<f64>, DVector<f64>) {
        let p = |n: &str| r.parameter(n).unwrap();
        let (m_c, i_c, m_a, i_a, c, l) = (p("m_c"), p("I_c"), p("m_a"), p("I_a"), p("c"), p("l"));
        let (psi, theta) = (q[2], u[0]);
        let (psid, thetad, thetadd) = (qd[2], ud[0], udd[0]);
        let (s1, c1) = psi.sin_cos();
        let (s12, c12) = (psi + theta).sin_cos();
        let (w1, w12) = (psid, psid + thetad);
        let (aa, bb, m) = (c * s1 + l * s12, c * c1 + l * c12, m_c + m_a);
        let mass = DMatrix::from_row_slice(
            3,
            3,
            &[
                m,
                0.0,
                -m_a * aa,
                0.0,
                m,
                m_a * bb,
                -m_a * aa,
                m_a * bb,
                i_c + i_a + m_a * (c * c + l * l + 2.0 * c * l * theta.cos()),
            ],
        );
        let forcing = DVector::from_vec(vec![
            m_a * (c * c1 * w1 * w1 + l * c12 * w12 * w12 + l * s12 * thetadd),
            m_a * (c * s1 * w1 * w1 + l * s12 * w12 * w12 - l * c12 * thetadd),
            -(i_a + m_a * l * l + m_a * c * l * theta.cos()) * thetadd
                + m_a * c * l * theta.sin() * thetad * (2.0 * psid + thetad),
        ]);
        (mass, forcing)
    }

    fn check_cart_arm(r: &Reference, rng: &mut Rng) {
        for _ in 0..20 {
            let q = rng.vec(3, -3.0, 3.0);
            let qd = rng.vec(3, -2.0, 2.0);
            let u = rng.vec(1, -3.0, 3.0);
            let ud = rng.vec(1, -2.0, 2.0);
            let udd = rng.vec(1, -5.0, 5.0);
            let (m_ref, f_ref) = cart_arm_closed_form(r, &q, &qd, &u, &ud, &udd);
            let mass = r.mass_matrix(&q, &u);
            let forcing = r.forcing(&q, &qd, &u, &ud, &udd);
            assert_close(mass.as_slice(), m_ref.as_slice(), 1e-12, "cart-arm M");
            assert_close(
                forcing.as_slice(),
                f_ref.as_slice(),
                1e-12,
                "cart-arm forcing",
            );
            let (mass2, forcing2) = r.dynamics(&q, &qd, &u, &ud, &udd);
            assert_close(
                mass2.as_slice(),
                m_ref.as_slice(),
                1e-12,
                "cart-arm M (dynamics)",
            );
            assert_close(
                forcing2.as_slice(),
                forcing.as_slice(),
                1e-15,
                "cart-arm forcing (dynamics)",
            );
        }
    }

    #[test]
    fn cart_arm_matches_closed_form() {
        check_cart_arm(&cart_arm(), &mut Rng::new(1));
    }

    #[test]
    fn cart_arm_closed_form_holds_for_changed_parameters() {
        let mut r = cart_arm();
        for (name, value) in [
            ("m_c", 1.3),
            ("I_c", 0.2),
            ("m_a", 0.7),
            ("I_a", 0.01),
            ("c", -0.3),
            ("l", 0.4),
        ] {
            r.set_parameter(name, value).unwrap();
            assert_eq!(r.parameter(name), Some(value));
        }
        check_cart_arm(&r, &mut Rng::new(2));
        assert!(r.set_parameter("no_such", 1.0).is_err());
        assert!(r.set_parameter("m_a", 0.0).is_err());
        assert!(r.set_parameter("c", f64::NAN).is_err());
    }

    #[test]
    fn nonzero_potential_is_refused() {
        let mut spec = Spec::cart_arm();
        spec.potential = "m_a*9.81*X".into();
        assert!(Reference::new(&spec).is_err());
    }

    #[test]
    fn boxfish_mass_matrix_is_symmetric_positive_definite() {
        let r = boxfish();
        let mut rng = Rng::new(4);
        for _ in 0..50 {
            let (q, _, u, _) = boxfish_state(&mut rng);
            let mass = r.mass_matrix(&q, &u);
            let t = mass.transpose();
            assert_close(mass.as_slice(), t.as_slice(), 1e-14, "M symmetric");
            assert!(
                mass.clone().cholesky().is_some(),
                "M not positive definite at q={q:?} u={u:?}: {mass}"
            );
        }
    }

    #[test]
    fn boxfish_translational_mass_is_total_mass() {
        let r = boxfish();
        let total: f64 = ["m_b", "m_L", "m_R", "m_T"]
            .iter()
            .map(|n| r.parameter(n).unwrap())
            .sum();
        let mut rng = Rng::new(6);
        for k in 0..20 {
            let (q, _, mut u, _) = boxfish_state(&mut rng);
            if k == 0 {
                u = vec![0.0; 3]; // fins at rest at their neutral angle
            }
            let mass = r.mass_matrix(&q, &u);
            let block = mass.view((0, 0), (3, 3)).into_owned();
            let expected = Matrix3::<f64>::identity() * total;
            assert_close(
                block.as_slice(),
                expected.as_slice(),
                1e-14,
                "translational block",
            );
        }
    }

    /// The Euler-Lagrange left-hand side by a route that shares no code with
    /// the Hessian: the generalized momentum `p = dL/dqd` (a gradient)
    /// differentiated in time by central differences along a quadratic path.
    #[test]
    fn forcing_matches_momentum_rate() {
        let r = boxfish();
        let mut rng = Rng::new(8);
        let grad = |q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]| -> DVector<f64> {
            let (n, m) = (6, 3);
            let z =
                DVector::from_iterator(2 * (n + m), q.iter().chain(qd).chain(u).chain(ud).copied());
            num_dual::gradient(
                |z: DVector<DualDVec64>| {
                    let z = z.as_slice();
                    r.lagrangian_of(&Args {
                        q: &z[..n],
                        qd: &z[n..2 * n],
                        u: &z[2 * n..2 * n + m],
                        ud: &z[2 * n + m..],
                    })
                },
                &z,
            )
            .1
        };
        for _ in 0..10 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let qdd = rng.vec(6, -2.0, 2.0);
            let udd = rng.vec(3, -20.0, 20.0);
            let at = |t: f64| {
                let path = |x: &[f64], xd: &[f64], xdd: &[f64]| -> (Vec<f64>, Vec<f64>) {
                    (
                        (0..x.len())
                            .map(|i| x[i] + xd[i] * t + 0.5 * xdd[i] * t * t)
                            .collect(),
                        (0..x.len()).map(|i| xd[i] + xdd[i] * t).collect(),
                    )
                };
                let (qt, qdt) = path(&q, &qd, &qdd);
                let (ut, udt) = path(&u, &ud, &udd);
                grad(&qt, &qdt, &ut, &udt)
            };
            let h = 1e-4;
            let dp = (at(h).rows(6, 6) - at(-h).rows(6, 6)) / (2.0 * h);
            let dl_dq = at(0.0).rows(0, 6).into_owned();
            let lhs = dp - dl_dq; // = M qdd - forcing
            let (mass, forcing) = r.dynamics(&q, &qd, &u, &ud, &udd);
            let rhs = mass * DVector::from_column_slice(&qdd) - forcing;
            assert_close(lhs.as_slice(), rhs.as_slice(), 1e-7, "Euler-Lagrange");
        }
    }
}
