//! Runs side by side: open-loop runs of one robot (the same equations,
//! parameters, laws, CPG gains and solver settings; each its own gait
//! schedule and initial state) integrated on [`LANES`] lanes, so that
//! every evaluation of the equations of motion computes [`LANES`] runs at once
//! on [`Lanes`] ([`Model::equations_of_motion_lanes`]: SIMD arithmetic
//! where the model is generated generic over its number type).
//!
//! Each lane steps on its own ([`crate::dopri5::Stepper`]): its own step
//! size, its own rejected steps, its own gait changes and its own end. A
//! lane whose run ends takes the next run of the queue, so that no lane
//! waits for another but at the queue's end. Each lane's derivative is bit
//! for bit its run's (the CPG, the equations, the checks and the L D L^T
//! solve run on all lanes at once with the operations of a run alone, and
//! the lanes of every operation are independent), and so each lane's run
//! is bit for bit the run alone: samples, counts and failures.
//!
//! A lane whose run fails (a singular pitch, a NaN, a collapsed step)
//! gives `None`, and the caller runs it alone for the failure's report.

use boxfish_model::{LANES, Lanes, Model, Point};

use crate::cpg::{self, Gait, Schedule};
use crate::dopri5::{Event, LaneSystem, Stepper};
use crate::evaluation::{
    DynamicsError, Evaluator, STATIC_COORDINATES, SolveChecks, Workspace, check_pitch,
    finite_state, finite_sum, solve_checked,
};
use crate::lane_number::LaneNumber;
use crate::output::{Initial, Run, Sample, Settings};
use crate::robot::Robot;
use crate::samples as sample;
use crate::simulate::initial_state;
use crate::solver::{Counts, GridTimes, Solver};

/// One run of a batch: its gait schedule and initial state.
#[derive(Debug, Clone, Copy)]
pub struct Lane<'a> {
    pub schedule: &'a Schedule,
    pub init: &'a Initial,
}

/// Why runs cannot share lanes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unbatchable {
    /// No run at all.
    Empty,
    /// A robot without free coordinates: no mass matrix to solve (a run
    /// alone skips the solve).
    NoCoordinates,
    /// More coordinates than the lanes' stack solve takes.
    TooManyCoordinates(usize),
    /// A solver other than Dopri5 (only [`Stepper`] steps lanes).
    Solver(Solver),
}

impl std::fmt::Display for Unbatchable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unbatchable::Empty => write!(f, "no run to batch"),
            Unbatchable::NoCoordinates => {
                write!(f, "no free coordinate: nothing to solve on lanes")
            }
            Unbatchable::TooManyCoordinates(n) => write!(
                f,
                "{n} coordinates: batches take at most {STATIC_COORDINATES}"
            ),
            Unbatchable::Solver(s) => write!(f, "{}: only dopri5 runs side by side", s.name()),
        }
    }
}

/// Integrate every run of `runs` of `robot` for `settings.duration`,
/// [`LANES`] at a time on lanes that each take the next run when theirs ends: each
/// run's result, or `None` for a run that failed (run it alone for the
/// failure's report).
pub fn run_lanes(
    robot: &Robot,
    runs: &[Lane],
    settings: &Settings,
) -> Result<Vec<Option<Run>>, Unbatchable> {
    let mut results = vec![None; runs.len()];
    run_lanes_each(robot, runs, settings, &mut |i, run| results[i] = run)?;
    Ok(results)
}

/// [`run_lanes`], each run handed to `on_run` with its index in `runs` as
/// soon as it ends (`None`: it failed), so that a caller that measures
/// and drops it holds a run a lane at a time, not the whole batch.
pub fn run_lanes_each(
    robot: &Robot,
    runs: &[Lane],
    settings: &Settings,
    on_run: &mut dyn FnMut(usize, Option<Run>),
) -> Result<(), Unbatchable> {
    if runs.is_empty() {
        return Err(Unbatchable::Empty);
    }
    coordinates_fit(robot.info().n())?;
    if settings.solver != Solver::Dopri5 {
        return Err(Unbatchable::Solver(settings.solver));
    }
    macro_rules! static_path {
        ($(($ty:ty, $n:expr, $m:expr)),* $(,)?) => {
            $(
                if let Some(equations) = robot.equations.as_any().downcast_ref::<$ty>() {
                    let ev = Evaluator::new(equations, &robot.gains);
                    Queue::new(ev, robot, runs, settings, on_run).run();
                    return Ok(());
                }
            )*
        };
    }
    boxfish_generated::for_each_model!(static_path);
    let ev: Evaluator<dyn Model> = robot.evaluator();
    Queue::new(ev, robot, runs, settings, on_run).run();
    Ok(())
}

/// Whether the lanes take a robot of `n` coordinates: their solve takes 1
/// to [`STATIC_COORDINATES`] unknowns (a run alone skips the solve of a
/// robot without any, and solves a larger one with nalgebra).
pub(crate) fn coordinates_fit(n: usize) -> Result<(), Unbatchable> {
    match n {
        0 => Err(Unbatchable::NoCoordinates),
        n if n > STATIC_COORDINATES => Err(Unbatchable::TooManyCoordinates(n)),
        _ => Ok(()),
    }
}

/// A lane's first failure: the time, its state, why.
type LaneError = Option<(f64, Vec<f64>, DynamicsError)>;

/// The system of every lane: each lane's gait and first failure, and what
/// an evaluation writes besides its outputs (made once per batch).
pub(crate) struct LanesSystem<'a, E: Model + ?Sized> {
    ev: Evaluator<'a, E>,
    gaits: Vec<Gait>,
    /// The gaits' commands a lane each: `f`, `amplitude`, `offset`, `lag`.
    commands: [Vec<Lanes>; 4],
    cpg: cpg::Scratch<Lanes>,
    /// Lanes without a run: not evaluated, their derivative zero.
    pub(crate) idle: [bool; LANES],
    pub(crate) errors: Vec<LaneError>,
    scalar: Workspace,
    /// The joint signals of the last evaluation: `theta`, `thetad`,
    /// `thetadd` (docs/model.md 5), an input a value.
    pub(crate) u: Vec<Lanes>,
    pub(crate) ud: Vec<Lanes>,
    pub(crate) udd: Vec<Lanes>,
    mass: Vec<Lanes>,
    /// D's diagonal of the last solve.
    pivots: Vec<Lanes>,
}

impl<'a, E: Model + ?Sized> LanesSystem<'a, E> {
    pub(crate) fn new(ev: Evaluator<'a, E>) -> Self {
        let l = ev.layout;
        let zeros = |k: usize| vec![Lanes::default(); k];
        LanesSystem {
            ev,
            gaits: vec![Gait::still(l.m); LANES],
            commands: std::array::from_fn(|_| zeros(l.m)),
            cpg: cpg::Scratch::new(l.m),
            idle: [true; LANES],
            errors: vec![None; LANES],
            scalar: Workspace::new(l),
            u: zeros(l.m),
            ud: zeros(l.m),
            udd: zeros(l.m),
            mass: zeros(l.n * l.n),
            pivots: zeros(l.n),
        }
    }

    /// Lane `i` runs under `gait` from now on.
    pub(crate) fn set_gait(&mut self, i: usize, gait: &Gait) {
        let fields = [&gait.f, &gait.amplitude, &gait.offset, &gait.lag];
        for (lanes, values) in self.commands.iter_mut().zip(fields) {
            for (l, &v) in lanes.iter_mut().zip(values) {
                *l = l.with_lane(i, v);
            }
        }
        self.gaits[i] = gait.clone();
    }

    /// Lane `i` failed at `(t, y)`: the first failure is kept.
    fn fail(&mut self, i: usize, t: f64, y: &[f64], e: DynamicsError) {
        if self.errors[i].is_none() {
            self.errors[i] = Some((t, y.to_vec(), e));
        }
    }
}

/// Lane `i` of every value of `y`.
pub(crate) fn lane_of(y: &[Lanes], i: usize) -> Vec<f64> {
    y.iter().map(|v| v.lane(i)).collect()
}

/// Every lane of `dy` set to `v` in lane `i`.
fn fill_lane(dy: &mut [Lanes], i: usize, v: f64) {
    for d in dy {
        *d = d.with_lane(i, v);
    }
}

impl<E: Model + ?Sized> LaneSystem<Lanes> for LanesSystem<'_, E> {
    fn derivative(&mut self, t: Lanes, y: &[Lanes], dy: &mut [Lanes]) {
        let l = self.ev.layout;
        let n = l.n;
        // The state's checks, in the run alone's order: finite, then the
        // pitch.
        let finite = finite_sum(y);
        let pitch = self.ev.pitch(&y[l.q()]);
        let mut live = [false; LANES];
        let mut failed = [false; LANES];
        for i in 0..LANES {
            if self.idle[i] {
                continue;
            }
            let check = if finite.lane(i) == 0.0 {
                check_pitch(pitch.map(|(theta, cos)| (theta.lane(i), cos.lane(i))))
            } else {
                finite_state(&lane_of(y, i))
            };
            if let Err(e) = check {
                self.fail(i, t.lane(i), &lane_of(y, i), e);
                failed[i] = true;
                continue;
            }
            live[i] = true;
        }
        // The CPG of every lane at once, each under its own gait.
        let [f, amplitude, offset, lag] = &self.commands;
        let commands = cpg::Commands {
            f,
            amplitude,
            offset,
            lag,
        };
        cpg::evaluate_lanes(
            &y[l.cpg()],
            commands,
            self.ev.gains,
            &mut self.u,
            &mut self.ud,
            &mut self.udd,
            Some(&mut dy[l.cpg()]),
            &mut self.cpg,
        );
        // dq = qd in every lane at once; the accelerations are solved in
        // place of the right-hand side, in dy.
        let (dq, rest) = dy.split_at_mut(n);
        let qdd = &mut rest[..n];
        dq.copy_from_slice(&y[n..2 * n]);
        let x = Point {
            q: &y[..n],
            qd: &y[n..2 * n],
            u: &self.u,
            ud: &self.ud,
            udd: &self.udd,
        };
        self.ev
            .equations
            .equations_of_motion_lanes(&x, &mut self.mass, qdd);
        let mut checks = [SolveChecks::NONE; LANES];
        solve_checked(&self.mass, qdd, &mut self.pivots, &mut checks);
        for i in 0..LANES {
            if !live[i] {
                continue;
            }
            if let Err(e) = checks[i].verdict() {
                self.fail(i, t.lane(i), &lane_of(y, i), e);
                failed[i] = true;
            }
        }
        // As the scalar run's: a failed evaluation's derivative is NaN;
        // an idle lane's is zero.
        for (i, (&failed, &idle)) in failed.iter().zip(&self.idle).enumerate() {
            if failed {
                fill_lane(dy, i, f64::NAN);
            } else if idle {
                fill_lane(dy, i, 0.0);
            }
        }
    }

    fn derivative_of_lane(&mut self, lane: usize, t: f64, y: &[f64], dy: &mut [f64]) {
        if let Err(e) = self
            .ev
            .derivative(y, &self.gaits[lane], dy, &mut self.scalar)
        {
            self.fail(lane, t, y, e);
            dy.fill(f64::NAN);
        }
    }

    fn stop(&mut self, lane: usize, y: &[f64]) -> bool {
        self.errors[lane].is_some() || finite_state(y).is_err()
    }
}

/// A run on a lane: where it is in its schedule and what it has produced.
struct Job {
    /// Its index in the queue.
    index: usize,
    /// The ends of its gait segments still to come (switches, then the end).
    bounds: Vec<f64>,
    /// The segment under way, from `t0` to `t1`.
    t0: f64,
    t1: f64,
    grid: GridTimes,
    /// A grid sample of this segment could not be evaluated: as in the
    /// run alone, the segment's later grid times give none.
    grid_broken: bool,
    samples: Vec<Sample>,
    gaits: Vec<(usize, Gait)>,
    counts: Counts,
}

/// The runs of a batch and the lanes that integrate them.
struct Queue<'a, 'r, E: Model + ?Sized> {
    sys: LanesSystem<'a, E>,
    stepper: Stepper<Lanes>,
    runs: &'r [Lane<'r>],
    settings: &'r Settings,
    robot: &'r Robot,
    /// The next run to start.
    next: usize,
    lanes: [Option<Job>; LANES],
    /// Where each ended run goes.
    on_run: &'r mut dyn FnMut(usize, Option<Run>),
    /// Samples' scratch: one lane's state.
    state: Vec<f64>,
    ws: Workspace,
}

impl<'a, 'r, E: Model + ?Sized> Queue<'a, 'r, E> {
    fn new(
        ev: Evaluator<'a, E>,
        robot: &'r Robot,
        runs: &'r [Lane<'r>],
        settings: &'r Settings,
        on_run: &'r mut dyn FnMut(usize, Option<Run>),
    ) -> Self {
        let layout = ev.layout;
        Queue {
            sys: LanesSystem::new(ev),
            stepper: Stepper::new(layout.len(), settings.rtol, settings.atol),
            runs,
            settings,
            robot,
            next: 0,
            lanes: std::array::from_fn(|_| None),
            on_run,
            state: vec![0.0; layout.len()],
            ws: Workspace::new(layout),
        }
    }

    /// Every run, to its end or its failure, each handed to `on_run` as it
    /// ends.
    fn run(mut self) {
        for i in 0..LANES {
            self.refill(i);
        }
        while self.lanes.iter().any(Option::is_some) {
            let ev = self.sys.ev;
            let detail = self.settings.detail;
            let Queue {
                stepper,
                sys,
                lanes,
                state,
                ws,
                ..
            } = &mut self;
            let events = stepper.step(sys, |i, dense| {
                let Some(job) = lanes[i].as_mut() else {
                    return;
                };
                let gait = &job.gaits.last().expect("a segment has its gait").1;
                let (samples, broken) = (&mut job.samples, &mut job.grid_broken);
                job.grid.reached(dense, state, |t, y| {
                    if *broken {
                        return;
                    }
                    match sample::on_grid(&ev, detail, gait, t, y.to_vec(), ws) {
                        Ok(s) => samples.push(s),
                        Err(_) => *broken = true,
                    }
                });
            });
            for (i, event) in events.into_iter().enumerate() {
                match event {
                    Event::Accepted { done: true, .. } => self.segment_done(i),
                    Event::Failed(_) => self.drop_lane(i),
                    Event::Accepted { .. } | Event::Rejected | Event::Idle => {}
                }
            }
        }
    }

    /// Lane `i` takes the next run of the queue, if any: its first sample
    /// and its first segment.
    fn refill(&mut self, i: usize) {
        self.lanes[i] = None;
        self.sys.idle[i] = true;
        while self.next < self.runs.len() {
            let index = self.next;
            self.next += 1;
            let run = self.runs[index];
            let end = self.settings.duration;
            let mut bounds = run.schedule.switches_within(end);
            bounds.push(end);
            bounds.reverse();
            let gait = run.schedule.gait_at(0.0).clone();
            let y = initial_state(self.robot, run.init, run.schedule.initial());
            let ev = self.sys.ev;
            let Ok(first) = sample::full(&ev, &gait, 0.0, y.clone(), &mut self.ws) else {
                (self.on_run)(index, None);
                continue;
            };
            self.lanes[i] = Some(Job {
                index,
                bounds,
                t0: 0.0,
                t1: 0.0,
                grid: GridTimes::new(0.0, 0.0, self.settings.output_interval),
                grid_broken: false,
                samples: {
                    let mut samples = Vec::with_capacity(self.settings.grid_len());
                    samples.push(first);
                    samples
                },
                gaits: vec![(0, gait)],
                counts: Counts::default(),
            });
            self.start_segment(i, y);
            return;
        }
    }

    /// Lane `i`'s run starts its next segment from state `y` (its gait
    /// already pushed).
    fn start_segment(&mut self, i: usize, y: Vec<f64>) {
        let job = self.lanes[i].as_mut().expect("a lane with a run");
        let t1 = job.bounds.pop().expect("a segment to come");
        job.t1 = t1;
        job.grid = GridTimes::new(job.t0, t1, self.settings.output_interval);
        job.grid_broken = false;
        let gait = &job.gaits.last().expect("its gait").1;
        self.sys.set_gait(i, gait);
        self.sys.errors[i] = None;
        self.sys.idle[i] = false;
        self.stepper.start(&mut self.sys, i, job.t0, t1, &y);
    }

    /// Lane `i`'s segment ended: its exact end state, then its next
    /// segment, or the run's end and the next run.
    fn segment_done(&mut self, i: usize) {
        let counts = self.stepper.counts(i);
        let failed = self.sys.errors[i].is_some();
        self.stepper.state(i, &mut self.state);
        let y = self.state.clone();
        let ev = self.sys.ev;
        let dt = self.settings.output_interval;
        let Some(job) = self.lanes[i].as_mut() else {
            return;
        };
        job.counts += counts;
        if failed {
            return self.drop_lane(i);
        }
        let t1 = job.t1;
        // The exact end state replaces an interpolated sample at t1.
        sample::drop_interpolated_end(&mut job.samples, t1, dt);
        let gait = job.gaits.last().expect("its gait").1.clone();
        match sample::full(&ev, &gait, t1, y.clone(), &mut self.ws) {
            Ok(s) => job.samples.push(s),
            Err(_) => return self.drop_lane(i),
        }
        if job.bounds.is_empty() {
            let job = self.lanes[i].take().expect("a lane with a run");
            (self.on_run)(
                job.index,
                Some(Run {
                    samples: job.samples,
                    counts: job.counts,
                    gaits: job.gaits,
                }),
            );
            return self.refill(i);
        }
        job.t0 = t1;
        let next = self.runs[job.index].schedule.gait_at(t1).clone();
        job.gaits.push((job.samples.len(), next));
        self.start_segment(i, y);
    }

    /// Lane `i`'s run failed: `None`, and the lane takes the next run.
    fn drop_lane(&mut self, i: usize) {
        self.stepper.stop(i);
        if let Some(job) = self.lanes[i].take() {
            (self.on_run)(job.index, None);
        }
        self.refill(i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::model_names;
    use crate::simulate::run;

    /// Two more gaits of a robot than there are lanes: every input
    /// beating, with run-dependent frequency and amplitudes, and a gait
    /// change at a run's own time.
    fn schedules(robot: &Robot) -> Vec<Schedule> {
        (0..LANES + 2)
            .map(|i| {
                let mut g = robot.still_gait();
                for (j, k) in g.amplitude.iter_mut().enumerate() {
                    *k = 0.15 + 0.04 * i as f64 + 0.02 * j as f64;
                }
                g.f.iter_mut().for_each(|f| *f = 0.8 + 0.3 * i as f64);
                let mut faster = g.clone();
                faster.f.iter_mut().for_each(|f| *f *= 1.4);
                let changes = if i % 2 == 0 {
                    vec![(0.3 + 0.11 * i as f64, faster)]
                } else {
                    vec![]
                };
                Schedule::new(g, changes).unwrap()
            })
            .collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn each_lane_of_a_derivative_is_its_run_s_derivative() {
        for &name in model_names() {
            let robot = Robot::new(name).unwrap();
            let l = robot.layout();
            let settings = Settings {
                duration: 0.7,
                ..Settings::default()
            };
            let init = Initial::zero(l.n);
            // A state from a run a lane, so that no two lanes are alike.
            let scheds = &schedules(&robot)[..LANES];
            let states: Vec<Vec<f64>> = scheds
                .iter()
                .map(|s| {
                    let r = run(&robot, s, &init, &settings, |_| {}).unwrap();
                    r.samples.last().unwrap().y.clone()
                })
                .collect();
            let mut sys = LanesSystem::new(robot.evaluator());
            for (i, s) in scheds.iter().enumerate() {
                sys.set_gait(i, s.gait_at(0.7));
                sys.idle[i] = false;
            }
            let y: Vec<Lanes> = (0..l.len())
                .map(|j| Lanes::new(std::array::from_fn(|i| states[i][j])))
                .collect();
            let mut dy = vec![Lanes::default(); l.len()];
            sys.derivative(Lanes::new([0.7; LANES]), &y, &mut dy);
            assert!(sys.errors.iter().all(Option::is_none), "{name}");
            for (i, state) in states.iter().enumerate() {
                let mut alone = vec![0.0; l.len()];
                robot
                    .derivative(state, scheds[i].gait_at(0.7), &mut alone)
                    .unwrap();
                let lane: Vec<f64> = dy.iter().map(|d| d.lane(i)).collect();
                assert_eq!(bits(&lane), bits(&alone), "{name}, lane {i}");
            }
        }
    }

    #[test]
    fn each_run_on_a_lane_is_the_run_alone_bit_for_bit() {
        for &name in model_names() {
            let robot = Robot::new(name).unwrap();
            let init = Initial::zero(robot.info().n());
            let settings = Settings {
                duration: 1.5,
                output_interval: 0.02,
                ..Settings::default()
            };
            // Two runs more than lanes: two lanes take a second run.
            let scheds = schedules(&robot);
            let runs: Vec<Lane> = scheds
                .iter()
                .map(|schedule| Lane {
                    schedule,
                    init: &init,
                })
                .collect();
            let batch = run_lanes(&robot, &runs, &settings).unwrap();
            for (i, (b, s)) in batch.iter().zip(&scheds).enumerate() {
                let b = b.as_ref().expect("every run runs");
                let alone = run(&robot, s, &init, &settings, |_| {}).unwrap();
                assert_eq!(b.counts, alone.counts, "{name}, run {i}");
                assert_eq!(b.gaits, alone.gaits, "{name}, run {i}");
                assert_eq!(b.samples, alone.samples, "{name}, run {i}");
            }
        }
    }

    #[test]
    fn a_failing_run_is_dropped_and_the_others_go_on() {
        let robot = Robot::new("boxfish").unwrap();
        let n = robot.info().n();
        let fine = Initial::zero(n);
        // Pitched to the vertical: the Euler angles are singular at once.
        let mut pitched = Initial::zero(n);
        pitched.q[robot.info().root_rotations[1].1] = std::f64::consts::FRAC_PI_2;
        let scheds = schedules(&robot);
        // Every third run fails; the last runs on a lane a failed run left.
        let fails = |i: usize| i % 3 == 1;
        let runs: Vec<Lane> = scheds
            .iter()
            .enumerate()
            .map(|(i, schedule)| Lane {
                schedule,
                init: if fails(i) { &pitched } else { &fine },
            })
            .collect();
        let settings = Settings {
            duration: 1.0,
            ..Settings::default()
        };
        let out = run_lanes(&robot, &runs, &settings).unwrap();
        let ran: Vec<bool> = out.iter().map(Option::is_some).collect();
        let expected: Vec<bool> = (0..runs.len()).map(|i| !fails(i)).collect();
        assert_eq!(ran, expected);
        let last = runs.len() - 1;
        assert!(!fails(last));
        let alone = run(&robot, &scheds[last], &fine, &settings, |_| {}).unwrap();
        assert_eq!(out[last].as_ref().unwrap().samples, alone.samples);
        assert_eq!(
            run_lanes(&robot, &[], &settings).err(),
            Some(Unbatchable::Empty)
        );
    }
}
