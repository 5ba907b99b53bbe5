//! The solvers a run may use, the adaptive Dormand-Prince pairs of
//! `ode_solvers`, and how each one gives a gait segment's states on the
//! global output grid `k * output_interval`.
//!
//! - **Dopri5**, order 5(4), on [`crate::dopri5::Stepper`], the crate's
//!   method reproduced step for step without its storage: each accepted
//!   step's continuous output (order 4) gives the grid times it reaches,
//!   and its last step's end is the segment's end state.
//! - **Dop853**, order 8(5,3): `ode_solvers` gives its dense output (order
//!   7) only at `x0 + j * dx` from a leg's start, so a segment that starts
//!   between two grid times is integrated in two legs: to its first grid
//!   time, then over the grid times with dense output to its end. A dense
//!   point's time is `x0 + j * dx` summed by the solver, within a few
//!   rounding errors of `k * dx`; the sample carries `k * dx`. The end state
//!   is the last step's end, recorded as it is evaluated ([`LegEnd`]).

use std::cell::RefCell;

use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector};
use ode_solvers::dop_shared::{IntegrationError, OutputType, Stats};
use ode_solvers::{Dop853, System};

pub use crate::counts::Counts;
use crate::dopri5::{Dense, Event, LaneSystem, StepError, Stepper};
use crate::lane_number::LaneNumber;

/// An explicit adaptive Runge-Kutta pair of `ode_solvers`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Dormand-Prince 5(4), 7 stages (6 evaluations a step, first same as
    /// last). The default: at the accuracy a sweep needs it takes the
    /// fewest evaluations (docs/performance.md).
    #[default]
    Dopri5,
    /// Dormand-Prince 8(5,3), 12 stages (12 evaluations a step, 15 where
    /// its dense output is taken): more accurate than Dopri5 at the same
    /// tolerance, but looser than rtol 1e-6 its long steps let its dense
    /// output stray between accurate step ends (docs/performance.md).
    Dop853,
}

impl Solver {
    /// Every solver, in the order the docs list them.
    pub const ALL: [Solver; 2] = [Solver::Dopri5, Solver::Dop853];

    /// Its name in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Dopri5 => "dopri5",
            Solver::Dop853 => "dop853",
        }
    }

    /// What it is, in a few words.
    pub fn describe(self) -> &'static str {
        match self {
            Solver::Dopri5 => "Dormand-Prince 5(4)",
            Solver::Dop853 => "Dormand-Prince 8(5,3)",
        }
    }

    /// The solver called `name`.
    pub fn from_name(name: &str) -> Option<Solver> {
        Solver::ALL.into_iter().find(|s| s.name() == name)
    }
}

impl From<IntegrationError> for StepError {
    fn from(e: IntegrationError) -> StepError {
        match e {
            IntegrationError::StepSizeUnderflow { x } => StepError::StepSizeUnderflow { x },
            IntegrationError::MaxNumStepReached { x, .. } => StepError::MaxSteps { x },
            IntegrationError::StiffnessDetected { x } => StepError::Stiff { x },
        }
    }
}

impl From<Stats> for Counts {
    fn from(stats: Stats) -> Counts {
        Counts {
            evaluations: u64::from(stats.num_eval),
            accepted_steps: u64::from(stats.accepted_steps),
            rejected_steps: u64::from(stats.rejected_steps),
        }
    }
}

/// One gait segment integrated from `t0` to `t1`.
pub(crate) struct Stretch {
    /// The first failure, if any.
    pub error: Option<StepError>,
    /// The end state of the last step taken.
    pub end_state: Option<Vec<f64>>,
    /// The states at the grid times in `(t0, t1]` reached, in order.
    pub grid: Vec<(f64, Vec<f64>)>,
    pub counts: Counts,
}

/// Within this fraction of the output interval, an instant is on the grid.
const ON_GRID: f64 = 1e-9;

/// The output grid's times `k * dt` in `(t0, t1]`, handed out as the steps
/// that reach them are accepted: each from the dense output of the first
/// step that ends at or after it (the interval `ode_solvers`'
/// `ContinuousOutputModel` would look it up in), the last clamped to `t1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridTimes {
    k: u64,
    t1: f64,
    dt: f64,
}

impl GridTimes {
    /// The grid times of a segment from `t0` to `t1`.
    pub fn new(t0: f64, t1: f64, dt: f64) -> GridTimes {
        GridTimes {
            k: (t0 / dt + ON_GRID).floor() as u64 + 1,
            t1,
            dt,
        }
    }

    /// The grid times that the accepted step `dense` reaches, each with its
    /// state into `out` and handed to `emit`.
    pub fn reached<S: LaneNumber>(
        &mut self,
        dense: &Dense<S>,
        out: &mut [f64],
        mut emit: impl FnMut(f64, &[f64]),
    ) {
        loop {
            let t = self.k as f64 * self.dt;
            let te = t.min(self.t1);
            if t > self.t1 + ON_GRID * self.dt || te > dense.end() || t > dense.end() + 1e-12 {
                return;
            }
            dense.at(te, out);
            emit(te, out);
            self.k += 1;
        }
    }
}

/// Integrate `f` from `(t0, y0)` to `t1` with `solver`, the output grid's
/// spacing being `dt`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stretch<F, D>(
    solver: Solver,
    f: impl Fn() -> F,
    t0: f64,
    t1: f64,
    dt: f64,
    y0: Vec<f64>,
    rtol: f64,
    atol: f64,
) -> Stretch
where
    F: System<f64, OVector<f64, D>> + LaneSystem<f64>,
    D: Dim,
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    match solver {
        Solver::Dopri5 => dopri5(f(), t0, t1, dt, y0, rtol, atol),
        Solver::Dop853 => {
            let dim = D::from_usize(y0.len());
            let y0 = OVector::<f64, D>::from_column_slice_generic(dim, Const::<1>, &y0);
            dop853(f, t0, t1, dt, y0, rtol, atol)
        }
    }
}

/// Dormand-Prince 5(4) on [`Stepper`]: the grid's states from each accepted
/// step's dense output, and the segment's last state the exact end of its
/// last step.
fn dopri5(
    mut f: impl LaneSystem<f64>,
    t0: f64,
    t1: f64,
    dt: f64,
    y0: Vec<f64>,
    rtol: f64,
    atol: f64,
) -> Stretch {
    let len = y0.len();
    let mut stepper = Stepper::<f64>::new(len, rtol, atol);
    stepper.start(&mut f, 0, t0, t1, &y0);
    let mut times = GridTimes::new(t0, t1, dt);
    let mut grid = Vec::new();
    let mut out = vec![0.0; len];
    let error = loop {
        let events = stepper.step(&mut f, |_, dense| {
            times.reached(dense, &mut out, |t, y| grid.push((t, y.to_vec())));
        });
        match events[0] {
            Event::Rejected => {}
            Event::Accepted { done: true, .. } => break None,
            Event::Accepted { .. } => {}
            Event::Failed(e) => break Some(e),
            Event::Idle => break None,
        }
    };
    // The end of the last accepted step, if one was.
    let end_state = (stepper.counts(0).accepted_steps > 0).then(|| {
        stepper.state(0, &mut out);
        out
    });
    Stretch {
        error,
        end_state,
        grid,
        counts: stepper.counts(0),
    }
}

/// `f` with the state at the end of its leg recorded: `ode_solvers`' DOP853
/// (0.6) keeps its dense output's points but not the state at the end of
/// its last step, and when a leg ends on the output grid its last dense
/// point is extrapolated from the step before (it is pushed as soon as it
/// is the next output time). The last step ends at the leg's end `b`, and
/// its last evaluation there is at its end state (first same as last,
/// after the stage at the same time; the dense output's three stages come
/// after it at earlier times), so the latest call at `b` is the end state.
struct LegEnd<'a, F, D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    f: F,
    b: f64,
    end: &'a RefCell<Option<OVector<f64, D>>>,
}

impl<F, D: Dim> System<f64, OVector<f64, D>> for LegEnd<'_, F, D>
where
    F: System<f64, OVector<f64, D>>,
    DefaultAllocator: Allocator<D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        // `x + (b - x)` is `b` up to its last bits.
        if (t - self.b).abs() <= 4.0 * f64::EPSILON * self.b.abs().max(1.0) {
            *self.end.borrow_mut() = Some(y.clone());
        }
        self.f.system(t, y, dy);
    }

    fn solout(&mut self, x: f64, y: &OVector<f64, D>, dy: &OVector<f64, D>) -> bool {
        self.f.solout(x, y, dy)
    }
}

fn dop853<F, D>(
    f: impl Fn() -> F,
    t0: f64,
    t1: f64,
    dt: f64,
    y0: OVector<f64, D>,
    rtol: f64,
    atol: f64,
) -> Stretch
where
    F: System<f64, OVector<f64, D>>,
    D: Dim,
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    let mut out = Stretch {
        error: None,
        end_state: None,
        grid: Vec::new(),
        counts: Counts::default(),
    };
    // The first grid time of the segment (k * dt).
    let k0 = (t0 / dt - ON_GRID).ceil();
    let g0 = (k0 * dt).clamp(t0, t1);
    // One leg from x to b: its end state, and its dense points when `dense`.
    let leg = |out: &mut Stretch, x: f64, b: f64, y: OVector<f64, D>, dense: bool| {
        let end = RefCell::new(None);
        let wrapped = LegEnd {
            f: f(),
            b,
            end: &end,
        };
        let mut stepper = Dop853::new(wrapped, x, b, dt, y, rtol, atol);
        if !dense {
            stepper.set_output(OutputType::Sparse);
        }
        let result = stepper.integrate();
        if dense {
            // The first point is the leg's start; one at the leg's end may
            // be extrapolated (above), and the end state replaces it.
            for (xj, yj) in stepper.x_out().iter().zip(stepper.y_out()).skip(1) {
                let t = ((xj / dt).round() * dt).clamp(t0, t1);
                if t < b - ON_GRID * dt {
                    out.grid.push((t, yj.as_slice().to_vec()));
                }
            }
        }
        match result {
            Ok(stats) => {
                out.counts += stats.into();
                end.into_inner()
            }
            Err(e) => {
                out.error = Some(e.into());
                None
            }
        }
    };
    let (mut x, mut y) = (t0, y0);
    if g0 > x + ON_GRID * dt && g0 < t1 - ON_GRID * dt {
        // From the segment's start to its first grid time.
        let Some(end) = leg(&mut out, x, g0, y, false) else {
            return out;
        };
        out.grid.push((g0, end.as_slice().to_vec()));
        (x, y) = (g0, end);
    }
    // Over the grid times to the segment's end.
    let Some(end) = leg(&mut out, x, t1, y, true) else {
        return out;
    };
    if (t1 / dt - (t1 / dt).round()).abs() <= ON_GRID {
        out.grid.push((t1, end.as_slice().to_vec()));
    }
    out.end_state = Some(end.as_slice().to_vec());
    out
}
