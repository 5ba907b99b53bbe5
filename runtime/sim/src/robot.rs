//! A robot being simulated: its generated equations put together with its CPG: `M qdd = rhs` solved for
//! the accelerations with a Cholesky factorization of M, and the layout of
//! the integrated state.
//!
//! Nothing here knows a particular robot: sizes and names come from the
//! model's [`ModelInfo`], the equations from its [`boxfish_model::Model`]
//! implementation.

use std::ops::Range;

use boxfish_model::{ModelInfo, Point};
use nalgebra::{Cholesky, DMatrix, DVector};

use crate::cpg::{self, Gains, Gait, Signals};

use boxfish_model::Model;

thread_local! {
    /// The mass matrix and right-hand side of the last evaluation on this
    /// thread, reused by the next (each thread integrates its own run).
    static SCRATCH: std::cell::RefCell<(DMatrix<f64>, DVector<f64>)> =
        std::cell::RefCell::new((DMatrix::zeros(0, 0), DVector::zeros(0)));
    /// The joint signals of the last evaluation on this thread.
    static SIGNALS: std::cell::RefCell<Signals> = std::cell::RefCell::new(Signals::zero(0));
}

/// Models of up to this many coordinates are solved on the stack with a
/// statically sized matrix; larger ones in a reused per-thread matrix.
pub const STATIC_COORDINATES: usize = 12;

fn check_finite(mass: &[f64], rhs: &[f64]) -> Result<(), DynamicsError> {
    if !rhs.iter().all(|v| v.is_finite()) {
        return Err(DynamicsError::NonFinite {
            what: "the generalized forces",
        });
    }
    if !mass.iter().all(|v| v.is_finite()) {
        return Err(DynamicsError::NonFinite {
            what: "the mass matrix",
        });
    }
    Ok(())
}

fn finite_accelerations(qdd: &[f64]) -> Result<(), DynamicsError> {
    if qdd.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite {
            what: "the accelerations",
        })
    }
}

/// `M qdd = rhs` in place of `rhs` for `n <= STATIC_COORDINATES`, with
/// nalgebra's Cholesky on an `n x n` matrix of static size (M symmetric, so
/// the row-major slice is its column-major storage).
fn solve_static(n: usize, mass: &[f64], rhs: &mut [f64]) -> Result<(), DynamicsError> {
    macro_rules! sizes {
        ($($k:literal)*) => {
            match n {
                $($k => {
                    let m = nalgebra::SMatrix::<f64, $k, $k>::from_column_slice(mass);
                    let chol = m.cholesky().ok_or(DynamicsError::SingularMass)?;
                    let mut r = nalgebra::SVector::<f64, $k>::from_column_slice(rhs);
                    chol.solve_mut(&mut r);
                    rhs.copy_from_slice(r.as_slice());
                })*
                _ => unreachable!("solve_static is called for 1..=STATIC_COORDINATES"),
            }
        };
    }
    sizes!(1 2 3 4 5 6 7 8 9 10 11 12);
    finite_accelerations(rhs)
}

/// How close to +-90 deg the middle Euler angle (the pitch of a swimming
/// body) may come before the angles are called singular (|cos| below this).
pub const PITCH_SINGULARITY: f64 = 1e-3;

/// Why accelerations could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum DynamicsError {
    /// The middle angle of the root's three rotations is at +-90 deg: the
    /// Euler-angle rates are undefined there.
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

/// Where each part of the integrated state lives: `q`, then `qd`, then the
/// CPG's five states per oscillator (one oscillator per input).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Generalized coordinates.
    pub n: usize,
    /// Inputs (and oscillators).
    pub m: usize,
}

impl Layout {
    pub fn q(&self) -> Range<usize> {
        0..self.n
    }
    pub fn qd(&self) -> Range<usize> {
        self.n..2 * self.n
    }
    pub fn cpg(&self) -> Range<usize> {
        2 * self.n..self.len()
    }
    /// Length of the whole state.
    pub fn len(&self) -> usize {
        2 * self.n + cpg::states(self.m)
    }
    /// Whether the state is empty (never, for a model with a coordinate).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A robot being simulated: the generated equations with their parameters
/// and law choices, and the CPG gains that drive its inputs.
#[derive(Debug, Clone)]
pub struct Robot {
    pub equations: Box<dyn Model>,
    pub gains: Gains,
}

impl PartialEq for Robot {
    fn eq(&self, other: &Self) -> bool {
        let (a, b) = (&self.equations, &other.equations);
        let info = a.info();
        std::ptr::eq(info, b.info())
            && (0..info.parameters.len())
                .all(|i| a.parameter(i).to_bits() == b.parameter(i).to_bits())
            && (0..info.selectors.len()).all(|i| a.selector(i) == b.selector(i))
            && self.gains == other.gains
    }
}

/// The names of every generated model.
pub fn model_names() -> &'static [&'static str] {
    boxfish_generated::MODEL_NAMES
}

impl Robot {
    /// The generated model `name` with its spec's parameters, default laws
    /// and uniform CPG coupling.
    pub fn new(name: &str) -> Result<Robot, String> {
        let equations = boxfish_generated::new_model(name).ok_or_else(|| {
            let hint = boxfish_model_spec::nearest(name, model_names().iter().copied())
                .map(|n| format!("; did you mean `{n}`?"))
                .unwrap_or_default();
            format!(
                "unknown model `{name}`{hint} (models: {})",
                model_names().join(", ")
            )
        })?;
        let m = equations.info().m();
        Ok(Robot {
            equations,
            gains: Gains::uniform(m),
        })
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.equations.info()
    }

    pub fn layout(&self) -> Layout {
        let info = self.info();
        Layout {
            n: info.n(),
            m: info.m(),
        }
    }

    /// A parameter by its spec name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.equations.parameter_by_name(name)
    }

    /// Set a parameter by its spec name; `Err` names an unknown one.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), String> {
        let i = self
            .info()
            .parameter(name)
            .ok_or_else(|| format!("unknown parameter `{name}`"))?;
        self.equations.set_parameter(i, value);
        Ok(())
    }

    /// Choose a selector's option by names; `Err` says what is known.
    pub fn set_selector(&mut self, name: &str, option: &str) -> Result<(), String> {
        let info = self.info();
        let i = info
            .selector(name)
            .ok_or_else(|| format!("unknown selector `{name}`"))?;
        let options = info.selectors[i].options;
        let o = options.iter().position(|o| *o == option).ok_or_else(|| {
            format!(
                "`{option}` is not an option of `{name}` (options: {})",
                options.join(", ")
            )
        })?;
        self.equations.set_selector(i, o);
        Ok(())
    }

    /// Set every parameter and selector of the model preset `name` (the
    /// spec's `[preset.NAME]`); `Err` names an unknown preset, or the entry
    /// of the preset the model refuses.
    pub fn apply_preset(&mut self, name: &str) -> Result<(), String> {
        let preset = self
            .info()
            .presets
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| format!("unknown preset `{name}`"))?;
        for (p, value) in preset.parameters {
            self.set_parameter(p, *value)?;
        }
        for (s, option) in preset.selectors {
            self.set_selector(s, option)
                .map_err(|_| format!("preset `{name}`: `{option}` is not an option of `{s}`"))?;
        }
        Ok(())
    }

    /// A still gait for this model's oscillators.
    pub fn still_gait(&self) -> Gait {
        Gait::still(self.info().m())
    }

    /// The singular angle of the root's Euler angles, when it has three
    /// rotations: the middle one.
    fn pitch_coordinate(&self) -> Option<usize> {
        let r = self.info().root_rotations;
        (r.len() == 3).then(|| r[1].1)
    }

    /// Accelerations qdd from `M qdd = rhs` at one point.
    pub fn accelerations(&self, x: &Point) -> Result<Vec<f64>, DynamicsError> {
        let mut qdd = vec![0.0; self.info().n()];
        self.accelerations_into(x, &mut qdd)?;
        Ok(qdd)
    }

    /// [`Robot::accelerations`] into `qdd` (length `n`). The mass matrix and
    /// right-hand side live in a per-thread scratch that is reused, so a run
    /// allocates nothing per evaluation: nalgebra's Cholesky factorizes the
    /// matrix in place and hands it back.
    pub fn accelerations_into(&self, x: &Point, qdd: &mut [f64]) -> Result<(), DynamicsError> {
        let n = self.info().n();
        if let Some(c) = self.pitch_coordinate()
            && x.q[c].cos().abs() < PITCH_SINGULARITY
        {
            return Err(DynamicsError::PitchSingular { theta: x.q[c] });
        }
        if n == 0 {
            return Ok(());
        }
        if n <= STATIC_COORDINATES {
            // On the stack, with nalgebra's statically sized Cholesky.
            let mut mass = [0.0; STATIC_COORDINATES * STATIC_COORDINATES];
            let mass = &mut mass[..n * n];
            self.equations.equations_of_motion(x, mass, qdd);
            check_finite(mass, qdd)?;
            return solve_static(n, mass, qdd);
        }
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let (mass, rhs) = &mut *scratch;
            if mass.nrows() != n {
                *mass = DMatrix::zeros(n, n);
                *rhs = DVector::zeros(n);
            }
            // Row-major from the model; M is symmetric, so column-major
            // storage holds the same matrix.
            self.equations
                .equations_of_motion(x, mass.as_mut_slice(), rhs.as_mut_slice());
            check_finite(mass.as_slice(), rhs.as_slice())?;
            let taken = std::mem::replace(mass, DMatrix::zeros(0, 0));
            let chol = Cholesky::new(taken).ok_or(DynamicsError::SingularMass)?;
            chol.solve_mut(rhs);
            *mass = chol.unpack();
            finite_accelerations(rhs.as_slice())?;
            qdd.copy_from_slice(rhs.as_slice());
            Ok(())
        })
    }

    /// The time derivative of the whole state under one gait, into `dy`.
    pub fn derivative(&self, y: &[f64], gait: &Gait, dy: &mut [f64]) -> Result<(), DynamicsError> {
        finite_state(y)?;
        let l = self.layout();
        SIGNALS.with(|cell| {
            let mut s = cell.borrow_mut();
            if s.theta.len() != l.m {
                *s = Signals::zero(l.m);
            }
            let Signals {
                theta,
                thetad,
                thetadd,
            } = &mut *s;
            let (dq, rest) = dy.split_at_mut(l.n);
            let (dqd, dcpg) = rest.split_at_mut(l.n);
            cpg::evaluate(
                &y[l.cpg()],
                gait,
                &self.gains,
                theta,
                thetad,
                thetadd,
                Some(dcpg),
            );
            dq.copy_from_slice(&y[l.qd()]);
            self.accelerations_into(&point(y, &l, &s), dqd)
        })
    }

    /// The joint signals at state `y` under `gait`.
    pub fn signals(&self, y: &[f64], gait: &Gait) -> Signals {
        cpg::signals(&y[self.layout().cpg()], gait, &self.gains)
    }

    /// The observed outputs at state `y` with joint signals `s`.
    pub fn observe(&self, y: &[f64], s: &Signals) -> Vec<f64> {
        let mut out = vec![0.0; self.info().observed_len()];
        self.equations
            .observe(&point(y, &self.layout(), s), &mut out);
        out
    }

    /// The robot's own mass: the sum of its bodies' masses, kg (the water
    /// it carries along, the added mass, is not the robot's).
    pub fn mass(&self) -> f64 {
        self.info()
            .body_masses
            .iter()
            .filter_map(|m| self.parameter(m))
            .sum()
    }

    /// The torque each input's motor supplies at state `y` (signals `s`,
    /// accelerations `qdd` from the equations of motion), in input order
    /// (see [`boxfish_model::Model::joint_torques`]).
    pub fn joint_torques(&self, y: &[f64], s: &Signals, qdd: &[f64]) -> Vec<f64> {
        let l = self.layout();
        let mut tau = vec![0.0; self.info().m()];
        self.equations
            .joint_torques(&point(y, &l, s), qdd, &mut tau);
        tau
    }

    /// The kinetic energy T = L + V of the bodies and the water they carry
    /// (docs/model.md 4): the generated model's `kinetic_energy`.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64], s: &Signals) -> f64 {
        let x = Point {
            q,
            qd,
            u: &s.theta,
            ud: &s.thetad,
            udd: &s.thetadd,
        };
        self.equations.kinetic_energy(&x)
    }
}

/// A state with a NaN or an infinity is refused before any evaluation.
pub fn finite_state(y: &[f64]) -> Result<(), DynamicsError> {
    if y.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DynamicsError::NonFinite { what: "the state" })
    }
}

/// The point of state `y` with inputs from `s`.
pub fn point<'a>(y: &'a [f64], l: &Layout, s: &'a Signals) -> Point<'a> {
    Point {
        q: &y[l.q()],
        qd: &y[l.qd()],
        u: &s.theta,
        ud: &s.thetad,
        udd: &s.thetadd,
    }
}
