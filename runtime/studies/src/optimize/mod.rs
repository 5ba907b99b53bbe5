//! Gait optimisation: `boxfish optimize`, a derivative-free search over a
//! box of scenario names (`--vary NAME=LOW:HIGH`) for the best value of
//! one measure, under bounds on others.
//!
//! - **Method.** argmin's particle swarm (SPSO 2011 as argmin implements
//!   it; docs/optimize.md says why), in the box of the `--vary` bounds,
//!   seeded (`--seed`) with a xoshiro generator, so that the same command
//!   proposes the same points in the same order every time.
//! - **Evaluation.** Each point is a full run of the base scenario with the
//!   point's values set by name, measured as a sweep row is
//!   ([`crate::sweep`]'s run and [`crate::measure::settled`]: settled cycle
//!   means).
//! - **Names.** The objective and the constraints name a measure of
//!   [`crate::measure::table::SETTLED`] by its key (the summary's `steady`,
//!   SI, angles in rad) or by its sweep column (in the column's units,
//!   angles in degrees, unrounded). A measure added to the table is
//!   available here as it is.
//! - **Cost** (minimised): the objective's value (`-v` for a maximum,
//!   `|v - target|` for a target) when every constraint holds; else
//!   [`PENALTY`] plus the summed relative violations, so that a less
//!   infeasible point ranks better; a run whose speed did not settle, or
//!   that lacks the objective's measure, costs [`UNSETTLED_COST`]; a failed
//!   run (a diverging simulation, an invalid value) costs [`FAILED_COST`]
//!   and the search goes on.
//! - **Files** in the output folder: `evaluations.csv` (one row per
//!   evaluation, written and flushed as each finishes), `optimize.toml`
//!   (the base scenario, the box, objective, constraints and seed: a rerun
//!   must match it), `best.toml` (the best feasible point's scenario, which
//!   `boxfish simulate` replays), `convergence.png` and `.svg`.
//! - **Resumable.** A rerun with the same folder reads `evaluations.csv`
//!   (dropping a torn last line) and, as the seeded swarm proposes the same
//!   points again, takes each one's cost from its row instead of running
//!   it. A larger `--budget` goes on from where the last run stopped.
//! - **Parallel.** The swarm evaluates a whole generation at once, so
//!   `--jobs` runs the particles of one generation in parallel (rayon).
//!
//! The files, from the bottom up: `objective` (the flags: the box, the
//! objective, the constraints, and a run's cost), `args` (what is asked,
//! checked), `evaluations` (the output folder's files, read back on a
//! rerun), `swarm` (the search).

mod args;
mod evaluations;
mod objective;
mod swarm;

pub use args::{OptimizeArgs, check};
pub use evaluations::header;
pub use objective::{
    Constraint, FAILED_COST, Objective, PENALTY, UNSETTLED_COST, Vary, Verdict, available_keys,
    cost, measure, parse_constraint, parse_objective, parse_vary,
};
pub use swarm::{OptimizeReport, particles, run_optimize};
