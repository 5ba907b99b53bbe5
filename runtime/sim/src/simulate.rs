//! A run of any generated model: integrate its equations and its CPG from
//! an initial state under a gait schedule, open or closed loop.
//!
//! A run is dispatched once, by the model's concrete type, to integration
//! code compiled for that type and a fixed-size state (the static path:
//! every generated model is listed by `boxfish_generated::for_each_model!`);
//! a model the list does not hold runs the same code on `dyn Model` and a
//! heap vector. A numerical failure (singular M, NaN, step-size collapse)
//! stops the run with a [`Failure`] that names the time and the state, and
//! keeps the samples computed up to that point so that they can be saved
//! as partial.

use boxfish_model::Model;
use nalgebra::{Const, Dyn};

use crate::cpg::{self, Gait, Schedule};
use crate::evaluation::Evaluator;
use crate::integrate::integrate;
use crate::robot::Robot;

pub use crate::control::Controller;
pub use crate::output::{Cause, Detail, Failure, Initial, Run, Sample, Settings};
pub use crate::solver::{Counts, Solver};

/// Integrate from `init` for `settings.duration` seconds. `progress` is told
/// the simulated time reached after each gait segment.
pub fn run(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    dispatch(model, schedule, init, settings, None, progress)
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
    dispatch(model, schedule, init, settings, Some(controller), progress)
}

/// The run on the static path of the model's concrete type when
/// `for_each_model!` lists it, else on `dyn Model`.
fn dispatch(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    controller: Option<&mut dyn Controller>,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    let y = initial_state(model, init, schedule.initial());
    let names = state_names(model);
    macro_rules! static_path {
        ($(($ty:ty, $n:expr, $m:expr)),* $(,)?) => {
            $(
                if let Some(equations) = model.equations.as_any().downcast_ref::<$ty>() {
                    let ev = Evaluator::new(equations, &model.gains);
                    return integrate::<$ty, Const<{ 2 * $n + cpg::states($m) }>>(
                        ev, y, names, schedule, settings, controller, progress,
                    );
                }
            )*
        };
    }
    boxfish_generated::for_each_model!(static_path);
    dynamic_path(model, y, names, schedule, settings, controller, progress)
}

/// [`run`] on `dyn Model` and a heap-allocated state, whatever the model's
/// type: the path of a model `for_each_model!` does not list, and the
/// check of the static path (the two give the same samples).
pub fn run_dynamic(
    model: &Robot,
    schedule: &Schedule,
    init: &Initial,
    settings: &Settings,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    let y = initial_state(model, init, schedule.initial());
    let names = state_names(model);
    dynamic_path(model, y, names, schedule, settings, None, progress)
}

/// The run on `dyn Model` and a heap-allocated state.
fn dynamic_path(
    model: &Robot,
    y: Vec<f64>,
    names: Vec<(String, String)>,
    schedule: &Schedule,
    settings: &Settings,
    controller: Option<&mut dyn Controller>,
    progress: impl FnMut(f64),
) -> Result<Run, Box<Failure>> {
    let ev: Evaluator<dyn Model> = model.evaluator();
    integrate::<dyn Model, Dyn>(ev, y, names, schedule, settings, controller, progress)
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::robot::model_names;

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

    /// A short run of every model's first input beating, with a gait
    /// change half way.
    pub(crate) fn beating(name: &str, detail: Detail) -> (Robot, Schedule, Initial, Settings) {
        let model = Robot::new(name).unwrap();
        let mut gait = model.still_gait();
        for (i, k) in gait.amplitude.iter_mut().enumerate() {
            *k = 0.2 + 0.05 * i as f64;
        }
        let mut faster = gait.clone();
        faster.f.iter_mut().for_each(|f| *f *= 1.5);
        let schedule = Schedule::new(gait, vec![(0.75, faster)]).unwrap();
        let settings = Settings {
            duration: 1.5,
            output_interval: 0.02,
            detail,
            ..Settings::default()
        };
        let init = Initial::zero(model.info().n());
        (model, schedule, init, settings)
    }

    #[test]
    fn the_static_and_dynamic_paths_give_the_same_samples() {
        for &name in model_names() {
            let (model, schedule, init, settings) = beating(name, Detail::Full);
            let fixed = run(&model, &schedule, &init, &settings, |_| {}).unwrap();
            let dynamic = run_dynamic(&model, &schedule, &init, &settings, |_| {}).unwrap();
            assert!(fixed.samples.len() > 50, "{name}");
            assert_eq!(fixed.counts, dynamic.counts, "{name}");
            assert_eq!(fixed.samples, dynamic.samples, "{name}: the paths differ");
        }
    }

    #[test]
    fn state_only_samples_completed_are_the_full_samples() {
        for &name in model_names() {
            let (model, schedule, init, settings) = beating(name, Detail::Full);
            let full = run(&model, &schedule, &init, &settings, |_| {}).unwrap();
            let states = Settings {
                detail: Detail::States,
                ..settings
            };
            let mut lean = run(&model, &schedule, &init, &states, |_| {}).unwrap();
            let inside = &lean.samples[1..lean.samples.len() - 1];
            assert!(inside.iter().any(|s| !s.is_complete()), "{name}");
            assert!(lean.samples.last().unwrap().is_complete(), "{name}");
            assert_eq!(lean.gaits.len(), 2, "{name}: one gait a segment");
            let all = lean.samples.len();
            lean.complete(&model, 0..all).unwrap();
            assert_eq!(full.samples, lean.samples, "{name}");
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
        let closed = run_controlled(&model, &schedule, &init, &settings, &mut c, |_| {}).unwrap();
        assert_eq!(c.ticks, [0.0, 0.25, 0.5, 0.75]);
        // The tail's offset filter state `x` leaves the open-loop run's
        // only after the tick of 0.5 s, not at 0.3 s: outputs are held
        // between ticks. (Before it the runs differ only by the solver's
        // restarts at the ticks, within its tolerance.)
        let open = run(&model, &schedule, &init, &settings, |_| {}).unwrap();
        let x = model.layout().cpg().start + crate::cpg::state_index(n - 1, crate::cpg::OFFSET);
        for (a, b) in closed.samples.iter().zip(&open.samples) {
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
        assert!(closed.samples.windows(2).all(|w| w[1].t > w[0].t));
        assert_eq!(closed.samples.len(), open.samples.len());
    }
}
