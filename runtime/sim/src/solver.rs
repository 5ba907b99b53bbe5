//! The solvers a run may use, the adaptive Dormand-Prince pairs of
//! `ode_solvers`, and how each one gives a gait segment's states on the
//! global output grid `k * output_interval`.
//!
//! - **Dopri5**, order 5(4): its continuous output (order 4) is evaluated at
//!   the grid times, and its last step's end is the segment's end state.
//! - **Dop853**, order 8(5,3): `ode_solvers` gives its dense output (order
//!   7) only at `x0 + j * dx` from a leg's start, so a segment is integrated
//!   in up to three legs: from its start to the first grid time (when it
//!   starts between two), over the grid times with dense output, and from
//!   the last grid time to its end (when it ends between two). A dense
//!   point's time is `x0 + j * dx` summed by the solver, within a few
//!   rounding errors of `k * dx`; the sample carries `k * dx`.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector};
use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::dop_shared::{IntegrationError, OutputType, Stats};
use ode_solvers::{Dop853, Dopri5, System};

use crate::output::Counts;

/// An explicit adaptive Runge-Kutta pair of `ode_solvers`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Solver {
    /// Dormand-Prince 5(4), 7 stages (6 evaluations a step, first same as last).
    #[default]
    Dopri5,
    /// Dormand-Prince 8(5,3), 12 stages (12 evaluations a step).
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

/// One gait segment integrated from `t0` to `t1`.
pub(crate) struct Stretch<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    /// The first failure, if any.
    pub error: Option<IntegrationError>,
    /// The end state of the last step taken.
    pub end_state: Option<OVector<f64, D>>,
    /// The states at the grid times in `(t0, t1]` reached, in order.
    pub grid: Vec<(f64, OVector<f64, D>)>,
    pub counts: Counts,
}

/// Within this fraction of the output interval, an instant is on the grid.
const ON_GRID: f64 = 1e-9;

fn add(counts: &mut Counts, stats: &Stats) {
    counts.evaluations += u64::from(stats.num_eval);
    counts.accepted_steps += u64::from(stats.accepted_steps);
    counts.rejected_steps += u64::from(stats.rejected_steps);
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
    y0: OVector<f64, D>,
    rtol: f64,
    atol: f64,
) -> Stretch<D>
where
    F: System<f64, OVector<f64, D>>,
    D: Dim,
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    match solver {
        Solver::Dopri5 => dopri5(f(), t0, t1, dt, y0, rtol, atol),
        Solver::Dop853 => dop853(f, t0, t1, dt, y0, rtol, atol),
    }
}

fn dopri5<F, D>(
    f: F,
    t0: f64,
    t1: f64,
    dt: f64,
    y0: OVector<f64, D>,
    rtol: f64,
    atol: f64,
) -> Stretch<D>
where
    F: System<f64, OVector<f64, D>>,
    D: Dim,
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    // Continuous output: the grid's states from the solver's dense output,
    // and the segment's last state is the exact end of its last step.
    let mut stepper = Dopri5::new(f, t0, t1, dt, y0, rtol, atol);
    let mut dense = ContinuousOutputModel::new();
    let result = stepper.integrate_with_continuous_output_model(&mut dense);
    let end_state = stepper.y_out().last().cloned();
    let reached = stepper.x_out().last().copied().unwrap_or(t0);
    let mut counts = Counts::default();
    let error = match result {
        Ok(stats) => {
            add(&mut counts, &stats);
            None
        }
        Err(e) => Some(e),
    };
    let mut grid = Vec::new();
    let mut k = (t0 / dt + ON_GRID).floor() as u64 + 1;
    loop {
        let t = k as f64 * dt;
        if t > t1 + ON_GRID * dt || t > reached + 1e-12 {
            break;
        }
        k += 1;
        let Some(y) = dense.evaluate(t.min(t1)) else {
            break;
        };
        grid.push((t.min(t1), y));
    }
    Stretch {
        error,
        end_state,
        grid,
        counts,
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
) -> Stretch<D>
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
    // The first and last grid times of the segment (k * dt).
    let k0 = (t0 / dt - ON_GRID).ceil();
    let k1 = (t1 / dt + ON_GRID).floor();
    let at = |k: f64| (k * dt).clamp(t0, t1);
    let mut y = y0;
    let mut x = t0;
    // One leg from x to b: the end state, and the dense points when `dense`.
    let leg = |out: &mut Stretch<D>, x: f64, b: f64, y: OVector<f64, D>, dense: bool| {
        let mut stepper = Dop853::new(f(), x, b, dt, y, rtol, atol);
        if !dense {
            stepper.set_output(OutputType::Sparse);
        }
        let result = stepper.integrate();
        let (xs, ys) = (stepper.x_out(), stepper.y_out());
        if dense {
            // The first point is the leg's start.
            for (xj, yj) in xs.iter().zip(ys).skip(1) {
                out.grid.push((at((xj / dt).round()), yj.clone()));
            }
        }
        match result {
            Ok(stats) => {
                add(&mut out.counts, &stats);
                ys.last().cloned()
            }
            Err(e) => {
                out.error = Some(e);
                None
            }
        }
    };
    if k0 > k1 {
        // No grid time inside: one leg.
        out.end_state = leg(&mut out, x, t1, y, false);
        return out;
    }
    let (g0, g1) = (at(k0), at(k1));
    if g0 > x + ON_GRID * dt {
        let Some(end) = leg(&mut out, x, g0, y, false) else {
            return out;
        };
        out.grid.push((g0, end.clone()));
        (x, y) = (g0, end);
    }
    if g1 > x + ON_GRID * dt {
        let Some(end) = leg(&mut out, x, g1, y, true) else {
            return out;
        };
        (x, y) = (g1, end);
    }
    out.end_state = if t1 > x + ON_GRID * dt {
        leg(&mut out, x, t1, y, false)
    } else {
        Some(y)
    };
    out
}
