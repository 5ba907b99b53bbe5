//! The frame tree walked from the earth (poses, velocities, angular
//! velocities), generic over dual numbers, and the point Jacobians taken from
//! it by forward-mode AD.

use nalgebra::{DMatrix, DVector, Matrix3, U3, Vector3};
use num_dual::{DualDVec64, DualNum, jacobian};

use crate::reference::{Reference, Scaled, Symbol};
use crate::vectors::{
    M3, V3, add, cross, elementary, identity, mat_mul, mat_t_vec, mat_vec, zero3,
};

/// A frame's pose and motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMotion {
    /// Frame coordinates to earth coordinates.
    pub rotation: Matrix3<f64>,
    /// Origin, earth coordinates.
    pub origin: [f64; 3],
    /// Velocity of the origin in the frame's own axes.
    pub velocity_local: [f64; 3],
    /// Angular velocity in the frame's own axes.
    pub omega: [f64; 3],
}

/// The arguments of every kinematic quantity: coordinates, their rates,
/// inputs, their rates.
pub(crate) struct Args<'a, T> {
    pub(crate) q: &'a [T],
    pub(crate) qd: &'a [T],
    pub(crate) u: &'a [T],
    pub(crate) ud: &'a [T],
}

/// Where a frame is and how it moves.
pub(crate) struct FrameState<T> {
    /// Frame coordinates to earth coordinates.
    pub(crate) rot: M3<T>,
    /// Origin in earth coordinates.
    pub(crate) origin: V3<T>,
    /// Velocity of the origin in earth coordinates.
    pub(crate) velocity: V3<T>,
    /// Angular velocity in the frame's own coordinates.
    pub(crate) omega: V3<T>,
}

impl<T: DualNum<f64>> FrameState<T> {
    pub(crate) fn earth() -> Self {
        FrameState {
            rot: identity(),
            origin: zero3(),
            velocity: zero3(),
            omega: zero3(),
        }
    }

    /// `r = R p + o`.
    pub(crate) fn point_position(&self, p: &V3<T>) -> V3<T> {
        add(&self.origin, &mat_vec(&self.rot, p))
    }

    /// `v = v_o + R (omega x p + dp/dt)`: the rigid-body velocity of a point,
    /// plus its own motion in the frame when `p` holds coordinates.
    pub(crate) fn point_velocity(&self, p: &V3<T>, pd: &V3<T>) -> V3<T> {
        add(
            &self.velocity,
            &mat_vec(&self.rot, &add(&cross(&self.omega, p), pd)),
        )
    }
}

impl Reference {
    pub(crate) fn value<T: DualNum<f64>>(&self, s: &Scaled, x: &Args<T>) -> T {
        match s.symbol {
            None => T::from(s.coefficient),
            Some(Symbol::Parameter(i)) => T::from(s.coefficient * self.values[i]),
            Some(Symbol::Coordinate(i)) => x.q[i].clone() * s.coefficient,
            Some(Symbol::Input(i)) => x.u[i].clone() * s.coefficient,
        }
    }

    /// Time derivative of a term: only coordinates and inputs move.
    pub(crate) fn rate<T: DualNum<f64>>(&self, s: &Scaled, x: &Args<T>) -> T {
        match s.symbol {
            None | Some(Symbol::Parameter(_)) => T::zero(),
            Some(Symbol::Coordinate(i)) => x.qd[i].clone() * s.coefficient,
            Some(Symbol::Input(i)) => x.ud[i].clone() * s.coefficient,
        }
    }

    pub(crate) fn symbol_value<T: DualNum<f64>>(&self, s: Symbol, x: &Args<T>) -> T {
        self.value(
            &Scaled {
                coefficient: 1.0,
                symbol: Some(s),
            },
            x,
        )
    }

    pub(crate) fn symbol_rate<T: DualNum<f64>>(&self, s: Symbol, x: &Args<T>) -> T {
        self.rate(
            &Scaled {
                coefficient: 1.0,
                symbol: Some(s),
            },
            x,
        )
    }

    /// Every frame's pose and motion, walking the tree from the earth.
    ///
    /// For a frame with parent P and rotations `R = R_1 ... R_k` by angles
    /// `a_j`: `R_F = R_P R`, `o_F = o_P + R_P o`,
    /// `v_F = v_P + R_P (omega_P x o + do/dt)` and
    /// `omega_F = R^T omega_P + sum_j (R_{j+1} ... R_k)^T e_j da_j/dt`.
    pub(crate) fn frame_states<T: DualNum<f64>>(&self, x: &Args<T>) -> Vec<FrameState<T>> {
        let mut out: Vec<FrameState<T>> = Vec::with_capacity(self.frames.len());
        let earth = FrameState::earth();
        for f in &self.frames {
            let parent = f.parent.map_or(&earth, |p| &out[p]);
            let mats: Vec<M3<T>> = f
                .rotations
                .iter()
                .map(|&(axis, angle)| elementary(axis, &self.symbol_value(angle, x)))
                .collect();
            let mut local = identity();
            for m in &mats {
                local = mat_mul(&local, m);
            }
            // Walk the rotations right to left, keeping the product of those
            // to the right of the current one: its transpose carries the
            // current joint axis into this frame's coordinates (its row).
            let mut suffix: M3<T> = identity();
            let mut omega = mat_t_vec(&local, &parent.omega);
            for (j, &(axis, angle)) in f.rotations.iter().enumerate().rev() {
                let rate = self.symbol_rate(angle, x);
                let row = &suffix[axis.index()];
                omega = std::array::from_fn(|i| omega[i].clone() + row[i].clone() * &rate);
                suffix = mat_mul(&mats[j], &suffix);
            }
            let o: V3<T> = std::array::from_fn(|i| self.value(&f.offset[i], x));
            let od: V3<T> = std::array::from_fn(|i| self.rate(&f.offset[i], x));
            let state = FrameState {
                rot: mat_mul(&parent.rot, &local),
                origin: add(&parent.origin, &mat_vec(&parent.rot, &o)),
                velocity: add(
                    &parent.velocity,
                    &mat_vec(&parent.rot, &add(&cross(&parent.omega, &o), &od)),
                ),
                omega,
            };
            out.push(state);
        }
        out
    }

    /// Frame poses at `(q, u)`; the rates are zero, so only positions and
    /// rotations are meaningful.
    pub(crate) fn poses(&self, q: &[f64], u: &[f64]) -> Vec<FrameState<f64>> {
        self.check_sizes(q, None, u, None);
        let (qd, ud) = (vec![0.0; self.n()], vec![0.0; self.m()]);
        self.frame_states(&Args {
            q,
            qd: &qd,
            u,
            ud: &ud,
        })
    }

    /// Angular velocity of a frame in its own coordinates.
    pub fn frame_angular_velocity(
        &self,
        frame: usize,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> [f64; 3] {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })[frame].omega
    }

    /// Rotation of a frame: its coordinates to earth coordinates.
    pub fn frame_rotation(&self, frame: usize, q: &[f64], u: &[f64]) -> Matrix3<f64> {
        let r = self.poses(q, u)[frame].rot;
        Matrix3::from_fn(|i, j| r[i][j])
    }

    /// Position in earth coordinates of a point fixed in `frame`.
    pub fn point_position(&self, frame: usize, point: [f64; 3], q: &[f64], u: &[f64]) -> [f64; 3] {
        self.poses(q, u)[frame].point_position(&point)
    }

    /// Velocity in earth coordinates of a point fixed in `frame`.
    pub fn point_velocity(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        ud: &[f64],
    ) -> [f64; 3] {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })[frame].point_velocity(&point, &[0.0; 3])
    }

    /// `d r / d [q, u]` (3 x (n + m)) of a point fixed in `frame`, by
    /// forward-mode AD of its position: independent of the velocity formula.
    pub(crate) fn position_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.check_sizes(q, None, u, None);
        let (n, m) = (self.n(), self.m());
        let w = DVector::from_iterator(n + m, q.iter().chain(u).copied());
        let (_, jac) = jacobian(
            |w: DVector<DualDVec64>| {
                let (q, u) = w.as_slice().split_at(n);
                let zeros_n = vec![DualDVec64::from(0.0); n];
                let zeros_m = vec![DualDVec64::from(0.0); m];
                let states = self.frame_states(&Args {
                    q,
                    qd: &zeros_n,
                    u,
                    ud: &zeros_m,
                });
                let p: V3<DualDVec64> = point.map(DualDVec64::from);
                let [x, y, z] = states[frame].point_position(&p);
                nalgebra::OVector::<DualDVec64, U3>::new(x, y, z)
            },
            &w,
        );
        DMatrix::from_fn(3, n + m, |i, j| jac[(i, j)])
    }

    /// `d r / d q` (3 x n) of a point fixed in `frame`, by AD.
    pub fn point_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.position_jacobian(frame, point, q, u)
            .columns(0, self.n())
            .into_owned()
    }

    /// `d r / d u` (3 x m) of a point fixed in `frame`, by AD.
    pub fn point_input_jacobian(
        &self,
        frame: usize,
        point: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DMatrix<f64> {
        self.position_jacobian(frame, point, q, u)
            .columns(self.n(), self.m())
            .into_owned()
    }

    /// Generalized force `Q_k = F . d r / d q_k` of a force given in earth
    /// coordinates acting at a point fixed in `frame`.
    pub fn generalized_force_of(
        &self,
        frame: usize,
        point: [f64; 3],
        force_earth: [f64; 3],
        q: &[f64],
        u: &[f64],
    ) -> DVector<f64> {
        self.point_jacobian(frame, point, q, u).transpose() * Vector3::from(force_earth)
    }

    /// Every frame's pose and motion at one state.
    pub fn frame_motions(&self, q: &[f64], qd: &[f64], u: &[f64], ud: &[f64]) -> Vec<FrameMotion> {
        self.check_sizes(q, Some(qd), u, Some(ud));
        self.frame_states(&Args { q, qd, u, ud })
            .iter()
            .map(|s| FrameMotion {
                rotation: Matrix3::from_fn(|i, j| s.rot[i][j]),
                origin: s.origin,
                velocity_local: mat_t_vec(&s.rot, &s.velocity),
                omega: s.omega,
            })
            .collect()
    }

    /// Every body's centre of mass, earth coordinates, in the spec's order.
    pub fn centers_of_mass(&self, q: &[f64], u: &[f64]) -> Vec<[f64; 3]> {
        let poses = self.poses(q, u);
        let x = Args {
            q,
            qd: &vec![0.0; self.n()],
            u,
            ud: &vec![0.0; self.m()],
        };
        self.bodies
            .iter()
            .map(|b| {
                let p: V3<f64> = std::array::from_fn(|i| self.value(&b.center_of_mass[i], &x));
                poses[b.frame].point_position(&p)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::*;
    use crate::vectors::{rx, ry, rz};
    #[allow(unused_imports)]
    use std::f64::consts::{PI, TAU};

    #[test]
    fn boxfish_body_angular_velocity_is_eq_3() {
        let r = boxfish();
        let body = r.spec().frame_index("body").unwrap();
        let mut rng = Rng::new(5);
        for _ in 0..50 {
            let (q, qd, u, ud) = boxfish_state(&mut rng);
            let (phi, theta) = (q[3], q[4]);
            let (phid, thetad, psid) = (qd[3], qd[4], qd[5]);
            let eq3 = [
                phid - psid * theta.sin(),
                thetad * phi.cos() + psid * phi.sin() * theta.cos(),
                -thetad * phi.sin() + psid * phi.cos() * theta.cos(),
            ];
            let omega = r.frame_angular_velocity(body, &q, &qd, &u, &ud);
            assert_close(&omega, &eq3, 1e-14, "omega_b");
            // Eq. 2: the body's rotation is Rz(psi) Ry(theta) Rx(phi).
            let rot = r.frame_rotation(body, &q, &u);
            let eq2 = rz(q[5]) * ry(theta) * rx(phi);
            assert_close(rot.as_slice(), eq2.as_slice(), 1e-14, "R");
        }
    }

    /// The velocity formula (angular velocities walked down the tree) against
    /// the AD derivative of the position: `v = (dr/dq) qd + (dr/du) ud` for
    /// points in every frame.
    #[test]
    fn point_velocity_is_derivative_of_position() {
        for r in [boxfish(), cart_arm()] {
            let (n, m) = (r.n(), r.m());
            let mut rng = Rng::new(7);
            for _ in 0..20 {
                let q = rng.vec(n, -1.5, 1.5);
                let qd = rng.vec(n, -1.0, 1.0);
                let u = rng.vec(m, -1.0, 1.0);
                let ud = rng.vec(m, -3.0, 3.0);
                for frame in 0..r.spec().frames.len() {
                    let p = [
                        rng.uniform(-0.2, 0.2),
                        rng.uniform(-0.2, 0.2),
                        rng.uniform(-0.2, 0.2),
                    ];
                    let v = r.point_velocity(frame, p, &q, &qd, &u, &ud);
                    let from_jac = r.point_jacobian(frame, p, &q, &u)
                        * DVector::from_column_slice(&qd)
                        + r.point_input_jacobian(frame, p, &q, &u)
                            * DVector::from_column_slice(&ud);
                    assert_close(&v, from_jac.as_slice(), 1e-13, "point velocity");
                }
            }
        }
    }
}
