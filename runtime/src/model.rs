//! The generated boxfish equations put together: `M qdd = forcing + Q`,
//! solved for the accelerations with a Cholesky factorization of M.

use boxfish_generated::boxfish as generated;
use nalgebra::{SMatrix, SVector};

use crate::cpg::{self, CPG_STATES, FinSignals, Gains, Gait};

pub use generated::{FinLaw, Laws, Observed, Parameters};

/// Generalized coordinates.
pub const N: usize = generated::N_COORDINATES;
/// Fin inputs.
pub const M: usize = generated::N_INPUTS;
/// Integrated states: q, qd, then the CPG's.
pub const STATES: usize = 2 * N + CPG_STATES;

/// How close to +-90 deg the pitch may come before the Euler angles are
/// called singular (|cos(theta)| below this).
pub const PITCH_SINGULARITY: f64 = 1e-3;

/// Why accelerations could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum DynamicsError {
    /// The pitch is at +-90 deg: the Euler-angle rates are undefined there.
    PitchSingular { theta: f64 },
    /// M is not positive definite (numerically singular).
    SingularMass,
    /// A state or a computed term is NaN or infinite.
    NonFinite { what: &'static str },
}

impl std::fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DynamicsError::PitchSingular { theta } => write!(
                f,
                "the pitch reached {:.4} deg, where the Euler angles are singular (M is not invertible at +-90 deg)",
                theta.to_degrees()
            ),
            DynamicsError::SingularMass => {
                write!(f, "the mass matrix is singular (not positive definite)")
            }
            DynamicsError::NonFinite { what } => write!(f, "{what} became NaN or infinite"),
        }
    }
}

/// The robot: parameters, the chosen force laws, and the CPG gains.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Model {
    pub params: Parameters,
    pub laws: Laws,
    pub gains: Gains,
}

/// State split into its parts.
pub fn split(y: &[f64; STATES]) -> ([f64; N], [f64; N], [f64; CPG_STATES]) {
    let mut q = [0.0; N];
    let mut qd = [0.0; N];
    let mut c = [0.0; CPG_STATES];
    q.copy_from_slice(&y[..N]);
    qd.copy_from_slice(&y[N..2 * N]);
    c.copy_from_slice(&y[2 * N..]);
    (q, qd, c)
}

impl Model {
    /// Accelerations qdd from `M qdd = forcing + Q` at one state.
    pub fn accelerations(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        s: &FinSignals,
    ) -> Result<[f64; N], DynamicsError> {
        if q[4].cos().abs() < PITCH_SINGULARITY {
            return Err(DynamicsError::PitchSingular { theta: q[4] });
        }
        let p = &self.params;
        let m = generated::mass_matrix(q, &s.theta, p);
        let f = generated::forcing(q, qd, &s.theta, &s.thetad, &s.thetadd, p);
        let g = generated::generalized_forces(q, qd, &s.theta, &s.thetad, p, &self.laws);
        let mm = SMatrix::<f64, N, N>::from_fn(|i, j| m[i][j]);
        let rhs = SVector::<f64, N>::from_fn(|i, _| f[i] + g[i]);
        if !rhs.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite {
                what: "the generalized forces",
            });
        }
        if !mm.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite {
                what: "the mass matrix",
            });
        }
        let chol = mm.cholesky().ok_or(DynamicsError::SingularMass)?;
        let qdd = chol.solve(&rhs);
        let out: [f64; N] = std::array::from_fn(|i| qdd[i]);
        if !out.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite {
                what: "the accelerations",
            });
        }
        Ok(out)
    }

    /// The time derivative of the whole state under one gait.
    pub fn derivative(
        &self,
        y: &[f64; STATES],
        gait: &Gait,
    ) -> Result<[f64; STATES], DynamicsError> {
        if !y.iter().all(|x| x.is_finite()) {
            return Err(DynamicsError::NonFinite { what: "the state" });
        }
        let (q, qd, c) = split(y);
        let s = cpg::signals(&c, gait, &self.gains);
        let qdd = self.accelerations(&q, &qd, &s)?;
        let dc = cpg::derivative(&c, gait, &self.gains);
        let mut dy = [0.0; STATES];
        dy[..N].copy_from_slice(&qd);
        dy[N..2 * N].copy_from_slice(&qdd);
        dy[2 * N..].copy_from_slice(&dc);
        Ok(dy)
    }

    /// Everything a user may plot at one state.
    pub fn observe(&self, y: &[f64; STATES], gait: &Gait) -> (FinSignals, Observed) {
        let (q, qd, c) = split(y);
        let s = cpg::signals(&c, gait, &self.gains);
        let o = generated::observe(&q, &qd, &s.theta, &s.thetad, &self.params, &self.laws);
        (s, o)
    }

    /// Kinetic energy qd . p - L, which equals T here (the potential is constant).
    pub fn energy(&self, q: &[f64; N], qd: &[f64; N], s: &FinSignals) -> f64 {
        let p = generated::momenta(q, qd, &s.theta, &s.thetad, &self.params);
        let l = generated::lagrangian(q, qd, &s.theta, &s.thetad, &self.params);
        qd.iter().zip(&p).map(|(a, b)| a * b).sum::<f64>() - l
    }
}
