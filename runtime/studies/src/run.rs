//! One simulation from request to summary: the steps `boxfish simulate`
//! takes between reading its arguments and writing its files, as library
//! functions, so that every front end (the CLI, the Python package) runs the
//! same code and reports the same messages.
//!
//! 1. [`load_scenario`]: the scenario (built-in or file), every `--set`
//!    override and the `--duration`/`--rtol`/`--atol` shorthands, in that
//!    order; a mistake is a [`ScenarioError`] whose text names the flag.
//! 2. [`prepare`]: the checks that need the whole scenario (usable gait
//!    changes, a bounded number of samples); a mistake is an input error.
//! 3. [`execute`]: the run, its CSV rows and its [`Summary`]; a numerical
//!    failure keeps the samples computed up to it ([`RunError::Failed`]).
//!
//! [`simulate_scenario`] is 2 and 3 together.

use std::fmt;
use std::time::Instant;

use crate::control::HeadingController;
use crate::load;
use crate::measure::Settled;
use crate::record::{self, Summary};
use crate::scenario::{Scenario, ScenarioError};
use boxfish_sim::cpg::Schedule;
use boxfish_sim::lanes::{self, Lane};
use boxfish_sim::simulate::{self, Failure, Run};

/// The largest number of output samples a run may keep in memory.
pub const MAX_SAMPLES: f64 = 2e7;

/// Apply `NAME=VALUE` items in order, as `--set` does (the error names the
/// item: `--set K_TT=30: unknown name ...`).
pub fn apply_sets(sc: &mut Scenario, sets: &[String]) -> Result<(), ScenarioError> {
    for item in sets {
        let Some((name, value)) = item.split_once('=') else {
            return Err(ScenarioError {
                location: format!("--set `{item}`"),
                message: "expected NAME=VALUE, e.g. `--set K_T=30` (tail amplitude 30 deg); \
                          `boxfish simulate --help` lists the names"
                    .into(),
            });
        };
        sc.set(name.trim(), value.trim()).map_err(|mut e| {
            // `--preset NAME` arrives as the first item `preset=NAME`.
            e.location = if name.trim() == crate::scenario::PRESET {
                format!("--preset {}", value.trim())
            } else {
                format!("--set {item}")
            };
            e
        })?;
    }
    Ok(())
}

/// What `boxfish simulate` is asked to run, before anything is loaded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Request {
    /// A built-in scenario name or a scenario file's path (default `forward`).
    pub scenario: Option<String>,
    /// The model (default: a scenario file's own, else the boxfish).
    pub model: Option<String>,
    /// `NAME=VALUE` overrides, applied in order.
    pub sets: Vec<String>,
    /// `--duration`, `--rtol`, `--atol` as text, applied after the sets.
    pub duration: Option<String>,
    pub rtol: Option<String>,
    pub atol: Option<String>,
}

/// The scenario of a request: loaded, every override applied.
pub fn load_scenario(req: &Request) -> Result<Scenario, ScenarioError> {
    let mut sc = load::scenario(req.scenario.as_deref(), req.model.as_deref())?;
    apply_sets(&mut sc, &req.sets)?;
    for (flag, name, value) in [
        ("--duration", "duration", &req.duration),
        ("--rtol", "rtol", &req.rtol),
        ("--atol", "atol", &req.atol),
    ] {
        if let Some(v) = value {
            sc.set(name, v).map_err(|mut e| {
                e.location = format!("{flag} {v}");
                e
            })?;
        }
    }
    Ok(sc)
}

/// The gait schedule of a scenario, after the checks no single `--set`
/// can make: usable gait changes and at most [`MAX_SAMPLES`] samples. The
/// error is an input error's message.
pub fn prepare(sc: &Scenario) -> Result<Schedule, String> {
    let schedule = Schedule::new(sc.gait.clone(), sc.changes.clone()).map_err(|e| {
        format!(
            "scenario `{}`: the gait changes are not usable: {e}",
            sc.name
        )
    })?;
    let st = sc.settings;
    if st.duration / st.output_interval > MAX_SAMPLES {
        return Err(format!(
            "a duration of {:?} s with output_interval = {:?} s would keep {:.1e} samples (at most {MAX_SAMPLES:.0e}); \
             raise `output_interval` or shorten the run",
            st.duration,
            st.output_interval,
            st.duration / st.output_interval
        ));
    }
    Ok(schedule)
}

/// A finished run: its samples, the CSV rows (in the order of
/// [`record::columns`]) and the summary.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub run: Run,
    pub rows: Vec<Vec<f64>>,
    pub summary: Summary,
    /// The controller after the run, with its log of ticks (a closed-loop
    /// scenario).
    pub controller: Option<HeadingController>,
}

/// Integrate a scenario, in closed loop when it has a controller: the one
/// place every front end (simulate, sweep, optimize, figures) runs a
/// scenario's dynamics. Returns the run and the controller with its log.
pub fn integrate(
    sc: &Scenario,
    schedule: &Schedule,
    progress: impl FnMut(f64),
) -> Result<(Run, Option<HeadingController>), Box<Failure>> {
    let st = &sc.settings;
    match &sc.controller {
        None => simulate::run(&sc.model, schedule, &sc.initial, st, progress).map(|r| (r, None)),
        Some(spec) => {
            let beat = crate::measure::beat_frequency(schedule.gait_at(st.duration));
            let mut c = HeadingController::new(spec.clone(), beat);
            let run =
                simulate::run_controlled(&sc.model, schedule, &sc.initial, st, &mut c, progress)?;
            Ok((run, Some(c)))
        }
    }
}

/// Why [`execute`] or [`simulate_scenario`] produced no summary.
/// The settled measures of a summary-only run (a sweep's row, an
/// optimiser's evaluation), with the cost of transport from the robot's
/// mass. The samples carry their states only
/// ([`simulate::Detail::States`]); after the run, those the measures read
/// beyond the state (the window's) are completed, so the values are those
/// of a full run.
pub fn settle(sc: &Scenario, schedule: &Schedule) -> Result<Settled, String> {
    let mut states = sc.clone();
    states.settings.detail = simulate::Detail::States;
    let (run, _) = integrate(&states, schedule, |_| {}).map_err(|e| e.to_string())?;
    measure_states(sc, schedule, run)
}

/// The settled measures of a state-only run of `sc`.
fn measure_states(sc: &Scenario, schedule: &Schedule, mut run: Run) -> Result<Settled, String> {
    let f = crate::measure::beat_frequency(schedule.gait_at(sc.settings.duration));
    let window = crate::measure::window(&run.samples, f)?;
    let all = run.samples.len();
    run.complete(&sc.model, window.detailed_from()..all)
        .map_err(|e| format!("the run's window cannot be evaluated: {e}"))?;
    let m = crate::measure::settled_in(&run.samples, window)?;
    Ok(m.with_mass(sc.model.mass()))
}

/// Whether two scenarios may run side by side ([`lanes::run_lanes`]): the
/// same robot (equations, parameters, laws, CPG gains), the same solver
/// settings, open loop.
pub fn can_share_lanes(a: &Scenario, b: &Scenario) -> bool {
    a.model == b.model
        && a.settings == b.settings
        && a.controller.is_none()
        && b.controller.is_none()
}

/// [`settle`] for many scenarios: on [`boxfish_model::LANES`] lanes, each taking the next
/// scenario when its run ends, when they can share lanes, else one by one.
/// Each lane's run is bit for bit the run alone ([`lanes::run_lanes`]), so
/// the results are [`settle`]'s whatever ran beside what. A lane that fails
/// is run alone, so a failure's message is the one [`settle`] gives.
pub fn settle_lanes(scs: &[Scenario]) -> Vec<Result<Settled, String>> {
    let alone = || scs.iter().map(|sc| settle(sc, &sc.schedule())).collect();
    let Some(first) = scs.first() else {
        return Vec::new();
    };
    if scs.len() < 2 || !scs.iter().all(|sc| can_share_lanes(first, sc)) {
        return alone();
    }
    let schedules: Vec<Schedule> = scs.iter().map(Scenario::schedule).collect();
    let lanes: Vec<Lane> = scs
        .iter()
        .zip(&schedules)
        .map(|(sc, schedule)| Lane {
            schedule,
            init: &sc.initial,
        })
        .collect();
    let mut settings = first.settings;
    settings.detail = simulate::Detail::States;
    // Each run is measured as it ends and its samples dropped, so that a
    // batch holds a run a lane, not all of its runs.
    let mut measured: Vec<Option<Result<Settled, String>>> = vec![None; scs.len()];
    let mut on_run = |i: usize, run: Option<Run>| {
        let (sc, schedule) = (&scs[i], &schedules[i]);
        measured[i] = Some(match run {
            Some(run) => measure_states(sc, schedule, run),
            None => settle(sc, schedule),
        });
    };
    if lanes::run_lanes_each(&first.model, &lanes, &settings, &mut on_run).is_err() {
        return alone();
    }
    measured
        .into_iter()
        .map(|m| m.unwrap_or_else(|| Err("a run on lanes was never reported: a bug".into())))
        .collect()
}

#[derive(Debug, Clone)]
pub enum RunError {
    /// Bad input found before the run (see [`prepare`]).
    Input(String),
    /// The run failed numerically; the failure keeps its partial samples.
    Failed(Box<Failure>),
    /// A value to be written is not finite: a bug. `rows` are the finite
    /// rows before it.
    NonFinite {
        message: String,
        rows: Vec<Vec<f64>>,
    },
    /// Any other bug.
    Internal(String),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Input(m) | RunError::Internal(m) => write!(f, "{m}"),
            RunError::Failed(failure) => write!(f, "{failure}"),
            RunError::NonFinite { message, .. } => write!(f, "{message}"),
        }
    }
}

impl std::error::Error for RunError {}

/// Run a prepared scenario. `progress` is told the simulated time reached
/// after each gait segment. The summary's `wall_time_s` is the time of the
/// integration alone.
pub fn execute(
    sc: &Scenario,
    schedule: &Schedule,
    progress: impl FnMut(f64),
) -> Result<RunOutput, RunError> {
    let st = sc.settings;
    let start = Instant::now();
    let result = integrate(sc, schedule, progress);
    let wall = start.elapsed().as_secs_f64();
    let (run, controller) = result.map_err(RunError::Failed)?;
    // Nothing non-finite may reach a file.
    let (rows, bad) = record::rows(&run.samples, &sc.model, st.output_interval);
    let mut summary = Summary::new(sc, &run.samples, &run.counts, wall).ok_or_else(|| {
        RunError::Internal("the run produced no samples (a bug; please report it)".into())
    })?;
    if let Some(c) = &controller {
        let beat = crate::measure::beat_frequency(schedule.gait_at(st.duration));
        summary.control = crate::control::response(c, &run.samples, beat);
    }
    let bad = bad.map(|b| b.to_string()).or_else(|| summary.non_finite());
    if let Some(bad) = bad {
        return Err(RunError::NonFinite {
            message: format!(
                "internal error: a value to be written is not finite ({bad}); this is a bug, please report it"
            ),
            rows,
        });
    }
    Ok(RunOutput {
        run,
        rows,
        summary,
        controller,
    })
}

/// [`prepare`] and [`execute`] with no progress report: the run of
/// `boxfish simulate` for a loaded scenario.
pub fn simulate_scenario(sc: &Scenario) -> Result<RunOutput, RunError> {
    let schedule = prepare(sc).map_err(RunError::Input)?;
    execute(sc, &schedule, |_| {})
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog;

    /// A summary-only run measures what the full run measures: the same
    /// window, and the forces, power and torques of the completed samples.
    #[test]
    fn a_summary_only_run_measures_what_the_full_run_measures() {
        for (model, scenario, duration) in [
            ("boxfish", "forward", "12"),
            ("boxfish", "turning", "25"),
            ("carangiform", "turning", "25"),
        ] {
            let mut sc = catalog::builtin(model, scenario)
                .unwrap()
                .expect("built-in");
            sc.set("duration", duration).unwrap();
            let schedule = sc.schedule();
            let f = crate::measure::beat_frequency(schedule.gait_at(sc.settings.duration));
            let (full, _) = integrate(&sc, &schedule, |_| {}).unwrap();
            let whole = crate::measure::settled(&full.samples, f)
                .unwrap()
                .with_mass(sc.model.mass());
            let lean = settle(&sc, &schedule).unwrap();
            assert_eq!(whole, lean, "{model} {scenario}");
            assert!(lean.mean_power > 0.0 && lean.peak_torque > 0.0);
        }
    }
}
