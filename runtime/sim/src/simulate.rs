//! Integration of the state (q, qd, CPG; 27 numbers for the boxfish) with an
//! adaptive Dormand-Prince 5(4) solver (`ode_solvers`), segment by segment
//! between gait changes, for any generated model.
//!
//! A numerical failure (singular M, NaN, step-size collapse) stops the run
//! with a [`Failure`] that names the time and the state, and keeps the
//! samples computed up to that point so that they can be saved as partial.

use std::cell::RefCell;

use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::dop_shared::IntegrationError;
use ode_solvers::{DVector, Dopri5, System};

use crate::cpg::{self, Gait, Schedule, Signals};
use crate::robot::{DynamicsError, Robot, point};
use boxfish_model::ModelInfo;

type State = DVector<f64>;

/// Solver settings of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Simulated time, s.
    pub duration: f64,
    pub rtol: f64,
    pub atol: f64,
    /// Spacing of the output samples, s (dense output; independent of the steps).
    pub output_interval: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            duration: 20.0,
            rtol: 1e-6,
            atol: 1e-9,
            output_interval: 0.01,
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

/// One output sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// The whole state, in the model's [`crate::robot::Layout`].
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

/// Integrator statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    pub evaluations: u64,
    pub accepted_steps: u64,
    pub rejected_steps: u64,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    pub counts: Counts,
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

/// The system seen by the solver during one gait segment.
struct Segment<'a> {
    model: &'a Robot,
    gait: Gait,
    error: &'a RefCell<Option<(f64, Vec<f64>, DynamicsError)>>,
}

impl System<f64, State> for Segment<'_> {
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        if let Err(e) = self
            .model
            .derivative(y.as_slice(), &self.gait, dy.as_mut_slice())
        {
            let mut slot = self.error.borrow_mut();
            if slot.is_none() {
                *slot = Some((t, y.as_slice().to_vec(), e));
            }
            dy.fill(f64::NAN);
        }
    }

    fn solout(&mut self, _t: f64, y: &State, _dy: &State) -> bool {
        self.error.borrow().is_some() || !y.iter().all(|v| v.is_finite())
    }
}

fn sample(model: &Robot, gait: &Gait, t: f64, y: Vec<f64>) -> Result<Sample, DynamicsError> {
    crate::robot::finite_state(&y)?;
    // The signals once, for the accelerations, the outputs and the torques.
    let signals = model.signals(&y, gait);
    let qdd = model.accelerations(&point(&y, &model.layout(), &signals))?;
    let observed = model.observe(&y, &signals);
    let torques = model.joint_torques(&y, &signals, &qdd);
    Ok(Sample {
        t,
        qdd,
        y,
        signals,
        observed,
        torques,
        info: model.info(),
    })
}

/// The initial state vector: `init`, and the CPG at rest with the
/// initial gait's phase lags.
pub fn initial_state(model: &Robot, init: &Initial, gait: &Gait) -> Vec<f64> {
    let l = model.layout();
    let mut y = vec![0.0; l.len()];
    y[l.q()].copy_from_slice(&init.q);
    y[l.qd()].copy_from_slice(&init.qd);
    y[l.cpg()].copy_from_slice(&cpg::initial_state(gait));
    y
}

/// The names and units of the coordinates and rates, for messages.
fn state_names(model: &Robot) -> Vec<(String, String)> {
    let info = model.info();
    let q = info
        .coordinates
        .iter()
        .zip(info.coordinate_units)
        .map(|(c, u)| (c.to_string(), u.to_string()));
    let qd = info
        .rates
        .iter()
        .zip(info.coordinate_units)
        .map(|(r, u)| (r.to_string(), format!("{u}/s")));
    q.chain(qd).collect()
}

/// What closes the loop: a controller the simulator calls back at its
/// control ticks, `t = k * period` (k = 0, 1, ...), with the state measured
/// there. Between ticks its outputs are held (a zero-order hold, as a servo
/// that updates at a finite rate), so the gait changes only at ticks and at
/// the schedule's own switches; the integration restarts at each, as at a
/// gait change.
///
/// The simulator knows nothing of what is controlled or how: the law lives
/// with its user (`boxfish_studies::control` has the heading controller).
pub trait Controller {
    /// Time between ticks, s; positive and finite (anything else: one tick
    /// at t = 0 only).
    fn period(&self) -> f64;
    /// A control tick at `t` with the sample measured there: update the
    /// held outputs.
    fn tick(&mut self, t: f64, measured: &Sample);
    /// The gait to run until the next tick or switch: the scheduled gait
    /// with the held outputs applied.
    fn apply(&self, scheduled: &Gait) -> Gait;
}

/// Integrate from `init` for `settings.duration` seconds. `progress` is told
/// the simulated time reached after each gait segment.
pub fn run(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    run_with(model, schedule, init, settings, None, progress)
}

/// [`run`] in closed loop: `controller` is ticked at `t = k * period` and
/// its [`Controller::apply`] gives the gait of every segment.
pub fn run_controlled(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    controller: &mut dyn Controller,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    run_with(model, schedule, init, settings, Some(controller), progress)
}

/// Two instants closer than this, s, are one boundary (a tick that falls on
/// a gait switch, up to the rounding of `k * period`).
const SAME_INSTANT: f64 = 1e-9;

fn run_with(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    mut controller: Option<&mut dyn Controller>,
    mut progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    let mut y = initial_state(model, init, schedule.initial());
    let names = state_names(model);
    let mut samples: Vec<Sample> = Vec::new();
    let mut counts = Counts::default();
    let end = settings.duration;
    let dt = settings.output_interval;
    // Segment boundaries: gait switches inside (0, end), control ticks, end.
    let switches: Vec<f64> = schedule
        .switch_times()
        .into_iter()
        .filter(|&s| s > 0.0 && s < end)
        .collect();
    let period = controller
        .as_ref()
        .map(|c| c.period())
        .filter(|p| p.is_finite() && *p > 0.0);
    let mut next_switch = 0;
    let mut next_tick: u64 = 1;
    let mut t0 = 0.0;
    // The tick at t = 0 measures the initial state under the held gait.
    let mut gait = match controller.as_deref_mut() {
        Some(c) => {
            let held = c.apply(schedule.gait_at(0.0));
            let fail = Cause::Dynamics;
            match sample(model, &held, 0.0, y.clone()) {
                Ok(s) => c.tick(0.0, &s),
                Err(e) => {
                    return Err(Box::new(Failure {
                        t: 0.0,
                        state: y,
                        names,
                        cause: fail(e),
                        partial: samples,
                        counts,
                    }));
                }
            }
            c.apply(schedule.gait_at(0.0))
        }
        None => schedule.gait_at(0.0).clone(),
    };
    while t0 < end {
        let mut t1 = end;
        if let Some(&s) = switches.get(next_switch) {
            t1 = t1.min(s);
        }
        let mut is_tick = false;
        if let Some(p) = period {
            let tick = next_tick as f64 * p;
            if tick <= t1 + SAME_INSTANT {
                is_tick = true;
                if tick < t1 - SAME_INSTANT {
                    t1 = tick;
                }
            }
        }
        while switches
            .get(next_switch)
            .is_some_and(|&s| s <= t1 + SAME_INSTANT)
        {
            next_switch += 1;
        }
        if is_tick {
            next_tick += 1;
        }
        let fail = |t: f64, state: Vec<f64>, cause: Cause, samples: Vec<Sample>, counts: Counts| {
            Box::new(Failure {
                t,
                state,
                names: names.clone(),
                cause,
                partial: samples,
                counts,
            })
        };
        if samples.is_empty() {
            match sample(model, &gait, t0, y.clone()) {
                Ok(s) => samples.push(s),
                Err(e) => return Err(fail(t0, y, Cause::Dynamics(e), samples, counts)),
            }
        }
        let error = RefCell::new(None);
        let segment = Segment {
            model,
            gait: gait.clone(),
            error: &error,
        };
        let y0 = State::from_column_slice(&y);
        // Continuous output: samples on the global grid k*dt come from the
        // solver's dense output, and the segment's last state is the exact
        // end of its last step (plain output would extrapolate it).
        let mut stepper = Dopri5::new(segment, t0, t1, dt, y0, settings.rtol, settings.atol);
        let mut dense = ContinuousOutputModel::default();
        let result = stepper.integrate_with_continuous_output_model(&mut dense);
        let end_state = stepper.y_out().last().cloned();
        let reached = stepper.x_out().last().copied().unwrap_or(t0);
        drop(stepper);
        if let Ok(stats) = &result {
            counts.evaluations += u64::from(stats.num_eval);
            counts.accepted_steps += u64::from(stats.accepted_steps);
            counts.rejected_steps += u64::from(stats.rejected_steps);
        }
        let mut k = (t0 / dt + 1e-9).floor() as u64 + 1;
        loop {
            let t = k as f64 * dt;
            if t > t1 + 1e-9 * dt || t > reached + 1e-12 {
                break;
            }
            k += 1;
            let Some(yv) = dense.evaluate(t.min(t1)) else {
                break;
            };
            let ya: Vec<f64> = yv.as_slice().to_vec();
            if !ya.iter().all(|v| v.is_finite()) {
                break;
            }
            match sample(model, &gait, t.min(t1), ya) {
                Ok(s) => samples.push(s),
                Err(_) => break,
            }
        }
        if let Some((t, state, e)) = error.borrow_mut().take() {
            return Err(fail(t, state, Cause::Dynamics(e), samples, counts));
        }
        match result {
            Err(IntegrationError::StepSizeUnderflow { x }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::StepSizeTooSmall, samples, counts));
            }
            Err(IntegrationError::MaxNumStepReached { x, .. }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::MaxStepsReached, samples, counts));
            }
            Err(IntegrationError::StiffnessDetected { x }) => {
                let state = samples.last().map_or(y, |s| s.y.clone());
                return Err(fail(x, state, Cause::Stiff, samples, counts));
            }
            Ok(_) => {}
        }
        let Some(last) = end_state else {
            return Err(fail(t0, y, Cause::StepSizeTooSmall, samples, counts));
        };
        y = last.as_slice().to_vec();
        // The exact end state replaces an interpolated sample at t1, and is
        // appended when t1 is not on the output grid.
        let at_end = samples
            .last()
            .is_some_and(|s| (s.t - t1).abs() <= 1e-9 * dt);
        if at_end {
            samples.pop();
        }
        match sample(model, &gait, t1, y.clone()) {
            Ok(s) => samples.push(s),
            Err(e) => return Err(fail(t1, y, Cause::Dynamics(e), samples, counts)),
        }
        if !y.iter().all(|v| v.is_finite()) {
            let t = samples.last().map_or(t0, |s| s.t);
            return Err(fail(
                t,
                y,
                Cause::Dynamics(DynamicsError::NonFinite { what: "the state" }),
                samples,
                counts,
            ));
        }
        t0 = t1;
        progress(t1);
        if t1 >= end {
            break;
        }
        gait = match controller.as_deref_mut() {
            Some(c) => {
                if is_tick && let Some(measured) = samples.last() {
                    c.tick(t1, measured);
                }
                c.apply(schedule.gait_at(t1))
            }
            None => schedule.gait_at(t1).clone(),
        };
    }
    Ok(Run { samples, counts })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Offsets the last input by `step` rad from its first tick after `from`
    /// s on, and records every tick.
    struct Recorder {
        period: f64,
        from: f64,
        step: f64,
        ticks: Vec<f64>,
        on: bool,
    }

    impl Controller for Recorder {
        fn period(&self) -> f64 {
            self.period
        }
        fn tick(&mut self, t: f64, measured: &Sample) {
            assert_eq!(measured.t, t, "a tick measures the state at its own time");
            self.ticks.push(t);
            self.on = t >= self.from;
        }
        fn apply(&self, scheduled: &Gait) -> Gait {
            let mut g = scheduled.clone();
            if self.on {
                let last = g.len() - 1;
                g.offset[last] += self.step;
            }
            g
        }
    }

    #[test]
    fn ticks_honour_the_period_and_the_gait_changes_only_at_ticks() {
        let model = Robot::new("boxfish").unwrap();
        let n = model.info().m();
        let mut gait = model.still_gait();
        gait.amplitude[n - 1] = 0.3;
        let schedule = Schedule::new(gait.clone(), vec![(0.55, gait.clone())]).unwrap();
        let settings = Settings {
            duration: 1.0,
            output_interval: 0.01,
            ..Settings::default()
        };
        let mut c = Recorder {
            period: 0.25,
            from: 0.3,
            step: 0.2,
            ticks: Vec::new(),
            on: false,
        };
        let init = Initial::zero(model.info().n());
        let run = run_controlled(&model, &schedule, &init, &settings, &mut c, |_| {}).unwrap();
        assert_eq!(c.ticks, [0.0, 0.25, 0.5, 0.75]);
        // The tail's offset filter state `x` leaves the open-loop run's
        // only after the tick of 0.5 s, not at 0.3 s: outputs are held
        // between ticks. (Before it the runs differ only by the solver's
        // restarts at the ticks, within its tolerance.)
        let open = run_with(&model, &schedule, &init, &settings, None, |_| {}).unwrap();
        let x = model.layout().cpg().start + crate::cpg::state_index(n - 1, crate::cpg::OFFSET);
        for (a, b) in run.samples.iter().zip(&open.samples) {
            let d = (a.y[x] - b.y[x]).abs();
            if a.t <= 0.5 + 1e-12 {
                assert!(
                    d < 1e-7,
                    "t = {}: the offset moved before the 0.5 s tick ({d})",
                    a.t
                );
            } else if a.t >= 0.8 {
                assert!(d > 0.05, "t = {}: the held offset does not act ({d})", a.t);
            }
        }
        // Samples stay on the output grid and in order.
        assert!(run.samples.windows(2).all(|w| w[1].t > w[0].t));
        assert_eq!(run.samples.len(), open.samples.len());
    }
}
