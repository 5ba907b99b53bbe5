//! The applied forces of any spec from its laws: the built-ins from the
//! reference's own kinematics, the law evaluated, `Q = F . d r / d q`.

use nalgebra::{DMatrix, DVector, Vector3};
use num_dual::DualNum;

use crate::kinematics::{Args, FrameState};
use crate::reference::{Reference, Symbol};
use crate::vectors::{V3, mat_t_vec, mat_vec};

/// The kinematics a force law reads, at a force's point, in its frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Builtins {
    /// Velocity of the point relative to still water.
    pub v: [f64; 3],
    /// The part of `v` due to the frame's own joint angles: `sum_j (d r /
    /// d a_j) da_j/dt` over the distinct angles of the frame's rotations.
    pub vj: [f64; 3],
    /// Velocity of the parent frame's origin (zero for a child of the earth).
    pub vp: [f64; 3],
    /// The frame's joint angle and rate, when exactly one of its rotations moves.
    pub joint: Option<(f64, f64)>,
}

impl Builtins {
    /// The value table's first slots, in the order of [`BUILTINS`] (NaN for
    /// a joint the frame does not have).
    pub(crate) fn slots(&self) -> [f64; 11] {
        let (a, r) = self.joint.unwrap_or((f64::NAN, f64::NAN));
        [
            self.v[0], self.v[1], self.v[2], self.vj[0], self.vj[1], self.vj[2], self.vp[0],
            self.vp[1], self.vp[2], a, r,
        ]
    }
}

/// One applied force of the spec, evaluated from its law.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedForce {
    /// The force's name (`L`, `body`, ...).
    pub name: String,
    /// The law that gave it (the chosen option of its selector).
    pub law: String,
    /// The force in its frame's axes (`F_x, F_y, F_z` of the law).
    pub force_local: [f64; 3],
    /// The force in earth coordinates.
    pub force: [f64; 3],
    /// Point of application, earth coordinates.
    pub position: [f64; 3],
    /// Velocity of that point, earth coordinates.
    pub velocity: [f64; 3],
    /// The law's observed names with their values.
    pub observed: Vec<(String, f64)>,
    /// What the law read.
    pub builtins: Builtins,
}

/// Every applied force of the spec and their generalized forces.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedForces {
    /// `Q_k = sum_forces F . d r / d q_k`.
    pub q_forces: DVector<f64>,
    /// The load on the inputs, `Q_uj = sum_forces F . d r / d u_j`.
    pub input_forces: DVector<f64>,
    /// In the spec's order.
    pub forces: Vec<AppliedForce>,
}

impl Reference {
    /// Names of the applied forces, in the spec's order.
    pub fn force_names(&self) -> Vec<&str> {
        self.forces.iter().map(|f| f.name.as_str()).collect()
    }

    /// Evaluate law option `option` of applied force `force` with the
    /// built-ins `builtins` (in the order `v_x, v_y, v_z, vj_x, vj_y, vj_z,
    /// vp_x, vp_y, vp_z, joint_angle, joint_rate`), for any dual number: the
    /// force in the frame's axes and the observed values, in the order of
    /// the law's `observed`.
    pub fn law_force<T: DualNum<f64>>(
        &self,
        force: usize,
        option: usize,
        builtins: &[T; 11],
    ) -> ([T; 3], Vec<T>) {
        let f = &self.forces[force];
        let law = &self.laws[f.laws[option]];
        debug_assert_eq!(f.arguments.len(), law.n_arguments);
        let table = self.evaluate(builtins.to_vec(), &f.arguments, &law.definitions);
        (
            law.force.map(|s| table[s].clone()),
            law.observed
                .iter()
                .map(|(_, s)| table[*s].clone())
                .collect(),
        )
    }

    /// The kinematic built-ins at applied force `force`, from the reference's
    /// own kinematics: `v` from the angular velocities walked down the frame
    /// tree, `vj` from the AD Jacobian of the point's position with respect
    /// to the frame's own angles, `vp` the parent origin's velocity; all
    /// rotated into the frame's axes.
    pub(crate) fn builtins_at(
        &self,
        force: usize,
        states: &[FrameState<f64>],
        jac: &DMatrix<f64>,
        x: &Args<f64>,
    ) -> Builtins {
        let f = &self.forces[force];
        let fs = &states[f.frame];
        let p: V3<f64> = std::array::from_fn(|i| self.value(&f.point[i], x));
        let v = fs.point_velocity(&p, &[0.0; 3]);
        let n = self.n();
        let mut angles: Vec<Symbol> = Vec::new();
        for &(_, a) in &self.frames[f.frame].rotations {
            if !angles.contains(&a) {
                angles.push(a);
            }
        }
        let mut vj = [0.0; 3];
        for a in angles {
            let (column, rate) = match a {
                Symbol::Coordinate(i) => (i, x.qd[i]),
                Symbol::Input(i) => (n + i, x.ud[i]),
                Symbol::Parameter(_) => continue,
            };
            for (k, vjk) in vj.iter_mut().enumerate() {
                *vjk += jac[(k, column)] * rate;
            }
        }
        let vp = self.frames[f.frame]
            .parent
            .map_or([0.0; 3], |pi| states[pi].velocity);
        let joint = self.frames[f.frame]
            .joint()
            .map(|a| (self.symbol_value(a, x), self.symbol_rate(a, x)));
        Builtins {
            v: mat_t_vec(&fs.rot, &v),
            vj: mat_t_vec(&fs.rot, &vj),
            vp: mat_t_vec(&fs.rot, &vp),
            joint,
        }
    }

    /// Every applied force of the spec evaluated from its law, with
    /// `options[s]` the chosen option of selector `s` (in the spec's order of
    /// selectors, each an index into its options), and the generalized forces
    /// `Q_k = sum F . d r / d q_k`.
    ///
    /// # Panics
    /// If a slice or `options` has the wrong length, or an option is out of range.
    pub fn applied_forces(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
        options: &[usize],
    ) -> AppliedForces {
        self.check_sizes(q, Some(qd), u, Some(ud));
        assert_eq!(
            options.len(),
            self.spec.selectors.len(),
            "one option per selector"
        );
        let x = Args { q, qd, u, ud };
        let states = self.frame_states(&x);
        let n = self.n();
        let mut q_forces = DVector::zeros(n);
        let mut input_forces = DVector::zeros(self.m());
        let mut forces = Vec::new();
        for (k, f) in self.forces.iter().enumerate() {
            let option = f.selector.map_or(0, |s| options[s]);
            assert!(
                option < f.laws.len(),
                "option {option} of the selector of force `{}` is out of range",
                f.name
            );
            let p: V3<f64> = std::array::from_fn(|i| self.value(&f.point[i], &x));
            let jac = self.position_jacobian(f.frame, p, q, u);
            let builtins = self.builtins_at(k, &states, &jac, &x);
            let (local, observed) = self.law_force::<f64>(k, option, &builtins.slots());
            let fs = &states[f.frame];
            let earth = mat_vec(&fs.rot, &local);
            q_forces += jac.columns(0, n).transpose() * Vector3::from(earth);
            input_forces += jac.columns(n, self.m()).transpose() * Vector3::from(earth);
            let law = &self.laws[f.laws[option]];
            forces.push(AppliedForce {
                name: f.name.clone(),
                law: law.name.clone(),
                force_local: local,
                force: earth,
                position: fs.point_position(&p),
                velocity: fs.point_velocity(&p, &[0.0; 3]),
                observed: law
                    .observed
                    .iter()
                    .map(|(name, _)| name.clone())
                    .zip(observed)
                    .collect(),
                builtins,
            });
        }
        AppliedForces {
            q_forces,
            input_forces,
            forces,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;
    use boxfish_model_spec::Spec;
    #[allow(unused_imports)]
    use std::f64::consts::{PI, TAU};

    #[test]
    fn cart_arm_force_at_cart_origin() {
        let r = cart_arm();
        let cart = r.spec().frame_index("cart").unwrap();
        let mut rng = Rng::new(3);
        for _ in 0..10 {
            let q = rng.vec(3, -3.0, 3.0);
            let u = rng.vec(1, -3.0, 3.0);
            let f = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), 0.0];
            let g = r.generalized_force_of(cart, [0.0; 3], f, &q, &u);
            assert_close(g.as_slice(), &f, 1e-15, "Q of a force at the cart origin");
        }
        // A force at the arm's C.M. also has a moment about the cart.
        let arm = r.spec().frame_index("arm").unwrap();
        let (q, u) = ([0.0, 0.0, 0.0], [0.0]);
        let (c, l) = (r.parameter("c").unwrap(), r.parameter("l").unwrap());
        let g = r.generalized_force_of(arm, [l, 0.0, 0.0], [0.0, 2.0, 0.0], &q, &u);
        assert_close(
            g.as_slice(),
            &[0.0, 2.0, 2.0 * (c + l)],
            1e-15,
            "Q of a force at the arm",
        );
    }

    /// A law evaluates over dual numbers too: the derivative of the quadratic
    /// surge drag `-1/2 rho C S v |v|` with respect to `v` is `-rho C S |v|`.
    #[test]
    fn law_force_is_generic_over_duals() {
        let r = boxfish();
        let body = r.force_names().iter().position(|n| *n == "body").unwrap();
        let p = |n: &str| r.parameter(n).unwrap();
        for v in [-0.7, 0.3] {
            let mut b: [num_dual::Dual64; 11] = std::array::from_fn(|_| 0.1.into());
            b[0] = num_dual::Dual64::from(v).derivative();
            let (f, observed) = r.law_force(body, 0, &b);
            assert!(observed.is_empty());
            let k = p("rho") * p("C_Dxy") * p("S_xy");
            assert!((f[0].re + 0.5 * k * v * v.abs()).abs() < 1e-15);
            assert!((f[0].eps + k * v.abs()).abs() < 1e-14, "{}", f[0].eps);
            assert_eq!((f[1].eps, f[2].eps), (0.0, 0.0));
        }
    }

    /// Like the generator, the reference refuses a law that reads the joint
    /// of a frame that has none (the body has three rotations).
    #[test]
    fn a_joint_law_needs_a_frame_with_one_rotation() {
        let text = boxfish_model_spec::BOXFISH_SPEC.replace(
            "\"F_x = -1/2*rho*C_Dxy*S_xy*v_x*abs(v_x)\"",
            "\"F_x = -1/2*rho*C_Dxy*S_xy*v_x*abs(v_x)*sign(joint_rate)\"",
        );
        assert_ne!(text, boxfish_model_spec::BOXFISH_SPEC);
        let spec = Spec::parse("wrong.toml", &text).unwrap();
        let e = Reference::new(&spec).unwrap_err();
        assert!(e.contains("exactly 1 needed"), "{e}");
    }
}
