//! What a run is asked for and what it gives back: the solver's settings,
//! the initial state, the output samples, the integrator's counts, and the
//! failure that stops a run early with what it had computed.

use crate::cpg::{Gait, Signals};
use crate::evaluation::DynamicsError;
use crate::solver::{Counts, Solver};
use boxfish_model::ModelInfo;

/// Solver settings of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Simulated time, s.
    pub duration: f64,
    pub rtol: f64,
    pub atol: f64,
    /// Spacing of the output samples, s (dense output; independent of the steps).
    pub output_interval: f64,
    /// What each sample carries.
    pub detail: Detail,
    pub solver: Solver,
}

/// What each output sample carries. Every sample is the solver's dense
/// output at its time; what it needs beyond the state costs an evaluation
/// of the equations, the observed outputs and the joint torques.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detail {
    /// Every sample has its joint signals, accelerations, observed outputs
    /// and joint torques.
    #[default]
    Full,
    /// Samples inside the run have the state only; the first, the last and
    /// each gait segment's end are full. For a summary-only run (a sweep's
    /// row, an optimiser's evaluation): [`Run::complete`] computes the rest
    /// for the samples its measures read.
    States,
}

/// The default tolerances, with the default method ([`Solver::Dopri5`]):
/// the cheapest setting for which a 1,000-gait sweep of the boxfish (f =
/// 0.5 to 2.45 Hz, K_T = 10 to 34 deg) and every robot's built-in gaits give
/// the settled speed and yaw (and power, torque and cost of transport)
/// within 1e-4 of runs at rtol 1e-11; 17 % fewer evaluations than rtol 1e-6
/// (docs/performance.md, "The solver").
pub const DEFAULT_RTOL: f64 = 3e-6;
pub const DEFAULT_ATOL: f64 = 3e-9;

impl Settings {
    /// How many samples the output grid of a run holds (its start, every
    /// `output_interval`, its end), to reserve room for them once; at most
    /// a million, should the settings ask for more.
    pub fn grid_len(&self) -> usize {
        let steps = (self.duration / self.output_interval).ceil();
        if steps.is_finite() && steps >= 0.0 {
            (steps as usize).saturating_add(2).min(1 << 20)
        } else {
            0
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            duration: 20.0,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            output_interval: 0.01,
            detail: Detail::Full,
            solver: Solver::default(),
        }
    }
}

/// Initial mechanical state; the CPG always starts at rest (docs/model.md 5).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Initial {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
}

impl Initial {
    /// At rest at the origin, for `n` coordinates.
    pub fn zero(n: usize) -> Self {
        Initial {
            q: vec![0.0; n],
            qd: vec![0.0; n],
        }
    }
}

/// One output sample. Under [`Detail::States`] a sample may carry the
/// state only (`signals`, `qdd`, `observed` and `torques` empty):
/// [`Sample::is_complete`] tells, [`Run::complete`] fills them in.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// The whole state, in the model's [`crate::evaluation::Layout`].
    pub y: Vec<f64>,
    pub qdd: Vec<f64>,
    pub signals: Signals,
    /// The observed outputs, flattened in the order of the model's `observed`.
    pub observed: Vec<f64>,
    /// The torque of each input's motor (input order, `info.torques`), at
    /// the accelerations `qdd`.
    pub torques: Vec<f64>,
    /// The model's names and sizes, so a sample can be read by name
    /// (see `boxfish_studies::measure`).
    pub info: &'static ModelInfo,
}

impl Sample {
    /// Whether the sample has what the state alone does not give (signals,
    /// accelerations, observed outputs, torques).
    pub fn is_complete(&self) -> bool {
        self.qdd.len() == self.info.n() && self.torques.len() == self.info.m()
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub counts: Counts,
    /// The gait of each segment, from the index of the first sample
    /// computed under it (the first starts at 0), in order.
    pub gaits: Vec<(usize, Gait)>,
}

impl Run {
    /// The gait sample `i` was computed under.
    pub fn gait_of(&self, i: usize) -> &Gait {
        &self.gaits[self.segment_of(i)].1
    }

    /// The index in `gaits` of sample `i`'s gait segment.
    pub fn segment_of(&self, i: usize) -> usize {
        let k = self.gaits.partition_point(|(first, _)| *first <= i);
        k.saturating_sub(1)
    }
}

/// What stopped a run early.
#[derive(Debug, Clone, PartialEq)]
pub enum Cause {
    Dynamics(DynamicsError),
    StepSizeTooSmall,
    MaxStepsReached,
    Stiff,
}

impl std::fmt::Display for Cause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cause::Dynamics(e) => write!(f, "{e}"),
            Cause::StepSizeTooSmall => write!(
                f,
                "the step size collapsed (the solution is blowing up or the tolerances are too tight)"
            ),
            Cause::MaxStepsReached => write!(f, "the solver reached its step limit"),
            Cause::Stiff => write!(
                f,
                "the problem became stiff (the explicit solver's stiffness test fired)"
            ),
        }
    }
}

/// A run that failed, with what it had computed before.
#[derive(Debug, Clone)]
pub struct Failure {
    pub t: f64,
    pub state: Vec<f64>,
    /// The coordinate and rate names with their units, for the message.
    pub names: Vec<(String, String)>,
    pub cause: Cause,
    pub partial: Vec<Sample>,
    pub counts: Counts,
}

impl Failure {
    /// A likely explanation for a user.
    pub fn likely_cause(&self) -> &'static str {
        match &self.cause {
            Cause::Dynamics(DynamicsError::PitchSingular { .. }) => {
                "the robot pitched to the vertical; the Euler-angle model cannot pass +-90 deg"
            }
            Cause::Dynamics(DynamicsError::SingularMass) => {
                "a mass or inertia parameter is zero or negative"
            }
            _ => {
                "the motion diverged; under the `paper` fin law this is a known defect of eqs. 6-10 (docs/model.md 9), \
                 otherwise check the parameters and the initial state"
            }
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let values: Vec<String> = self
            .names
            .iter()
            .zip(&self.state)
            .map(|((name, unit), v)| match unit.as_str() {
                "rad" => format!("{name}={:.3} deg", v.to_degrees()),
                "rad/s" => format!("{name}={v:.4} rad/s"),
                u => format!("{name}={v:.6} {u}"),
            })
            .collect();
        write!(
            f,
            "the simulation failed at t = {:.6} s: {}.\n  state: {}.\n  likely cause: {}.",
            self.t,
            self.cause,
            values.join(", "),
            self.likely_cause()
        )
    }
}

impl std::error::Error for Failure {}
