//! One evaluation of a robot's equations: `M qdd = rhs` solved for the
//! accelerations (by L D L^T, [`crate::ldlt`], up to
//! [`STATIC_COORDINATES`] coordinates; nalgebra's Cholesky beyond), and the time
//! derivative of the whole integrated state (mechanics and CPG).
//!
//! The [`Evaluator`] is generic over the equations' type. A run dispatches
//! once to the concrete generated type (the static path: direct calls that
//! the compiler can inline, see `simulate`) or runs on `dyn Model` (a model
//! the dispatch does not list); both paths run this same code. What an
//! evaluation writes besides its outputs lives in a [`Workspace`] made once
//! per run, so that a step allocates nothing.

use std::ops::Range;

use boxfish_model::{Model, Point};
use nalgebra::{Cholesky, DMatrix, DVector};

use crate::cpg::{self, Gains, Gait, Signals};
use crate::lane_number::LaneNumber;
use crate::ldlt;

/// Models of up to this many coordinates are solved on the stack
/// ([`ldlt`]); larger ones in the workspace's matrix.
pub const STATIC_COORDINATES: usize = ldlt::LARGEST;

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
    /// The layout of a model's state.
    pub fn of(equations: &(impl Model + ?Sized)) -> Layout {
        let info = equations.info();
        Layout {
            n: info.n(),
            m: info.m(),
        }
    }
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

/// A value that is 0 in each lane where every value of `values` is
/// finite, and NaN in the others: `v - v` is 0 for a finite `v` and NaN
/// for an infinity or a NaN, and NaN survives a sum. Four sums side by
/// side, so that the compiler keeps them in vector registers (each
/// evaluation checks some seventy values).
#[allow(clippy::eq_op)]
pub(crate) fn finite_sum<S: LaneNumber>(values: &[S]) -> S {
    let zero = S::splat(0.0);
    let mut sums = [zero; 4];
    let mut chunks = values.chunks_exact(4);
    for c in &mut chunks {
        for (s, &v) in sums.iter_mut().zip(c) {
            *s += v - v;
        }
    }
    let rest = chunks.remainder().iter().fold(zero, |a, &v| a + (v - v));
    sums[0] + sums[1] + sums[2] + sums[3] + rest
}

/// Whether every value is finite.
fn all_finite(values: &[f64]) -> bool {
    finite_sum(values) == 0.0
}

/// A state with a NaN or an infinity is refused before any evaluation.
pub fn finite_state(y: &[f64]) -> Result<(), DynamicsError> {
    if all_finite(y) {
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

/// What an evaluation writes besides its outputs, made once per run.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// M, row-major from the model (symmetric, so also its column-major
    /// storage), for models solved on the stack.
    mass: Vec<f64>,
    /// M and the right-hand side of a model with more than
    /// [`STATIC_COORDINATES`] coordinates, factorized in place.
    large: Option<(DMatrix<f64>, DVector<f64>)>,
    /// The joint signals of the last evaluation.
    pub signals: Signals,
    pub(crate) coupling: cpg::Scratch,
}

impl Workspace {
    /// A workspace for a state of this layout.
    pub fn new(layout: Layout) -> Workspace {
        let n = layout.n;
        let large = n > STATIC_COORDINATES;
        Workspace {
            mass: if large { Vec::new() } else { vec![0.0; n * n] },
            large: large.then(|| (DMatrix::zeros(n, n), DVector::zeros(n))),
            signals: Signals::zero(layout.m),
            coupling: cpg::Scratch::new(layout.m),
        }
    }
}

/// Refuses a pitch (and its cosine, [`Evaluator::pitch`]) at the
/// singularity of the root's Euler angles.
pub(crate) fn check_pitch(pitch: Option<(f64, f64)>) -> Result<(), DynamicsError> {
    match pitch {
        Some((theta, cos)) if cos.abs() < PITCH_SINGULARITY => {
            Err(DynamicsError::PitchSingular { theta })
        }
        _ => Ok(()),
    }
}

/// What the checks of one solve found, lane by lane: the verdict of
/// [`SolveChecks::verdict`], in one order for a run alone and a lane.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolveChecks {
    pub rhs_finite: bool,
    pub mass_finite: bool,
    pub positive_definite: bool,
    pub accelerations_finite: bool,
}

impl SolveChecks {
    /// Nothing checked yet: every check failed.
    pub(crate) const NONE: SolveChecks = SolveChecks {
        rhs_finite: false,
        mass_finite: false,
        positive_definite: false,
        accelerations_finite: false,
    };

    /// The first check that failed, as an error.
    pub(crate) fn verdict(self) -> Result<(), DynamicsError> {
        let non_finite = |what| Err(DynamicsError::NonFinite { what });
        if !self.rhs_finite {
            non_finite("the generalized forces")
        } else if !self.mass_finite {
            non_finite("the mass matrix")
        } else if !self.positive_definite {
            Err(DynamicsError::SingularMass)
        } else if !self.accelerations_finite {
            non_finite("the accelerations")
        } else {
            Ok(())
        }
    }
}

/// `M qdd = rhs` in place of `rhs` for `n <= STATIC_COORDINATES` on any
/// lanes ([`ldlt::solve`], M row-major), and what lane `i`'s checks found
/// for each lane `i` into `checks`.
pub(crate) fn solve_checked<S: LaneNumber>(
    mass: &[S],
    rhs: &mut [S],
    pivots: &mut [S],
    checks: &mut [SolveChecks],
) {
    let (rhs_sum, mass_sum) = (finite_sum(rhs), finite_sum(mass));
    ldlt::solve(mass, rhs, pivots);
    let qdd_sum = finite_sum(rhs);
    for (i, c) in checks.iter_mut().enumerate().take(S::COUNT) {
        *c = SolveChecks {
            rhs_finite: rhs_sum.lane(i) == 0.0,
            mass_finite: mass_sum.lane(i) == 0.0,
            positive_definite: pivots.iter().all(|d| d.lane(i) > 0.0),
            accelerations_finite: qdd_sum.lane(i) == 0.0,
        };
    }
}

/// The equations of one robot with the CPG gains that drive them: what
/// every evaluation of a run reads.
#[derive(Debug)]
pub struct Evaluator<'a, E: Model + ?Sized> {
    pub equations: &'a E,
    pub gains: &'a Gains,
    pub layout: Layout,
    /// The middle angle of the root's three rotations, where it has three.
    pitch: Option<usize>,
}

// By hand: a derive would ask `E: Copy` of the equations themselves.
impl<E: Model + ?Sized> Clone for Evaluator<'_, E> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<E: Model + ?Sized> Copy for Evaluator<'_, E> {}

impl<'a, E: Model + ?Sized> Evaluator<'a, E> {
    pub fn new(equations: &'a E, gains: &'a Gains) -> Self {
        let r = equations.info().root_rotations;
        Evaluator {
            equations,
            gains,
            layout: Layout::of(equations),
            pitch: (r.len() == 3).then(|| r[1].1),
        }
    }

    /// Accelerations qdd (length `n`) from `M qdd = rhs` at one point.
    pub fn accelerations_into(
        &self,
        x: &Point,
        qdd: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<(), DynamicsError> {
        self.solve_in(x, qdd, &mut ws.mass, &mut ws.large)
    }

    /// [`Evaluator::accelerations_into`] with the workspace's matrices.
    fn solve_in(
        &self,
        x: &Point,
        qdd: &mut [f64],
        small: &mut [f64],
        large: &mut Option<(DMatrix<f64>, DVector<f64>)>,
    ) -> Result<(), DynamicsError> {
        let n = self.layout.n;
        check_pitch(self.pitch(x.q))?;
        if n == 0 {
            return Ok(());
        }
        let Some((mass, rhs)) = large.as_mut() else {
            self.equations.equations_of_motion(x, small, qdd);
            return self.solve_small(small, qdd);
        };
        self.equations
            .equations_of_motion(x, mass.as_mut_slice(), rhs.as_mut_slice());
        let finite = SolveChecks {
            rhs_finite: all_finite(rhs.as_slice()),
            mass_finite: all_finite(mass.as_slice()),
            positive_definite: true,
            accelerations_finite: true,
        };
        finite.verdict()?;
        // nalgebra's Cholesky factorizes the matrix in place and hands it back.
        let taken = std::mem::replace(mass, DMatrix::zeros(0, 0));
        let chol = Cholesky::new(taken);
        let result = match chol {
            Some(chol) => {
                chol.solve_mut(rhs);
                *mass = chol.unpack();
                SolveChecks {
                    accelerations_finite: all_finite(rhs.as_slice()),
                    ..finite
                }
                .verdict()
            }
            None => {
                *mass = DMatrix::zeros(n, n);
                Err(DynamicsError::SingularMass)
            }
        };
        qdd.copy_from_slice(rhs.as_slice());
        result
    }

    /// The pitch (the middle angle of the root's three rotations) of
    /// coordinates `q` and its cosine, in every lane; `None` for a root
    /// without three rotations.
    pub(crate) fn pitch<S: LaneNumber>(&self, q: &[S]) -> Option<(S, S)> {
        self.pitch.map(|c| (q[c], q[c].cos()))
    }

    /// `M qdd = rhs` solved in place of `rhs`, for a model of at most
    /// [`STATIC_COORDINATES`] coordinates (M row-major, symmetric).
    fn solve_small(&self, mass: &[f64], rhs: &mut [f64]) -> Result<(), DynamicsError> {
        let mut pivots = [0.0; STATIC_COORDINATES];
        let mut checks = [SolveChecks::NONE];
        solve_checked(mass, rhs, &mut pivots[..self.layout.n], &mut checks);
        checks[0].verdict()
    }

    /// The time derivative of the whole state under one gait, into `dy`;
    /// the joint signals are left in `ws.signals`.
    pub fn derivative(
        &self,
        y: &[f64],
        gait: &Gait,
        dy: &mut [f64],
        ws: &mut Workspace,
    ) -> Result<(), DynamicsError> {
        finite_state(y)?;
        let l = self.layout;
        let (dq, rest) = dy.split_at_mut(l.n);
        let (dqd, dcpg) = rest.split_at_mut(l.n);
        let Workspace {
            mass,
            large,
            signals,
            coupling,
        } = ws;
        self.signals_in(y, gait, signals, Some(dcpg), coupling);
        dq.copy_from_slice(&y[l.qd()]);
        self.solve_in(&point(y, &l, signals), dqd, mass, large)
    }

    /// The joint signals at state `y` under `gait`, into `signals`, and the
    /// CPG's derivative into `d` when given.
    pub fn signals_in(
        &self,
        y: &[f64],
        gait: &Gait,
        signals: &mut Signals,
        d: Option<&mut [f64]>,
        coupling: &mut cpg::Scratch,
    ) {
        let Signals {
            theta,
            thetad,
            thetadd,
        } = signals;
        cpg::evaluate_in(
            &y[self.layout.cpg()],
            gait,
            self.gains,
            theta,
            thetad,
            thetadd,
            d,
            coupling,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    #[test]
    fn all_finite_finds_every_infinity_and_nan_in_every_place() {
        for len in 0..11 {
            let values: Vec<f64> = (0..len).map(|i| (i as f64 - 4.5) * 1e300).collect();
            assert!(all_finite(&values), "{len}");
            for at in 0..len {
                for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                    let mut v = values.clone();
                    v[at] = bad;
                    assert!(!all_finite(&v), "{len}, {bad} at {at}");
                }
            }
        }
        assert!(all_finite(&[f64::MAX, -f64::MAX, f64::MIN_POSITIVE, -0.0]));
    }
}
