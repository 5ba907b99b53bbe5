//! Runs side by side: up to [`LANES`] open-loop runs of one robot (the same
//! equations, parameters, laws, CPG gains and solver settings; each its own
//! gait schedule, with the same switch times, and its own initial state)
//! integrated as one system, so that every evaluation of the equations of
//! motion computes all lanes at once on [`Lanes`]
//! ([`Model::equations_of_motion_lanes`]: SIMD arithmetic where the model
//! is generated generic over its number type).
//!
//! Each lane's derivative is bit for bit its own run's: the CPG, the checks
//! and the Cholesky solve run lane by lane with the scalar code, and the
//! equations' lanes are independent. What the lanes share is the solver's
//! steps. `ode_solvers` measures a step's error as the RMS over every
//! component of every lane, so one lane's error may reach `sqrt(LANES)`
//! times that norm; the batch therefore runs at its tolerances divided by
//! `sqrt(LANES)`, which keeps every lane's local error within the tolerance
//! it asked for. A lane's results differ from its run alone by the solver's
//! error, not by rounding (docs/performance.md measures by how much).
//!
//! A lane whose dynamics fail (a singular pitch, a NaN) is frozen, its
//! derivative zero from then on, and the other lanes go on; [`run_lanes`]
//! gives `None` for it, and the caller runs it alone for its failure report.

use std::cell::RefCell;

use boxfish_model::{LANES, Lanes, Model, Point};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector};
use ode_solvers::System;

use crate::cpg::{self, Gait, Schedule, Signals};
use crate::evaluation::{
    DynamicsError, Evaluator, Layout, STATIC_COORDINATES, Workspace, finite_state,
};
use crate::output::{Initial, Run, Sample, Settings};
use crate::robot::Robot;
use crate::samples as sample;
use crate::simulate::initial_state;
use crate::solver::{self, Counts};

/// One run of a batch: its gait schedule and initial state.
#[derive(Debug, Clone, Copy)]
pub struct Lane<'a> {
    pub schedule: &'a Schedule,
    pub init: &'a Initial,
}

/// Why runs cannot share lanes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unbatchable {
    /// No run, or more than [`LANES`].
    Count(usize),
    /// More coordinates than the lanes' stack solve takes.
    TooManyCoordinates(usize),
    /// The schedules switch gait at different times.
    SwitchTimes,
}

impl std::fmt::Display for Unbatchable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unbatchable::Count(k) => write!(f, "{k} runs: a batch has 1 to {LANES}"),
            Unbatchable::TooManyCoordinates(n) => write!(
                f,
                "{n} coordinates: batches take at most {STATIC_COORDINATES}"
            ),
            Unbatchable::SwitchTimes => write!(f, "the runs change gait at different times"),
        }
    }
}

/// Integrate `lanes` of `robot` side by side for `settings.duration`:
/// each lane's run, or `None` for a lane that failed (run it alone for
/// the failure's report). Every lane is `None` when the shared integration
/// itself failed (its step size collapsed, ...).
pub fn run_lanes(
    robot: &Robot,
    lanes: &[Lane],
    settings: &Settings,
) -> Result<Vec<Option<Run>>, Unbatchable> {
    if lanes.is_empty() || lanes.len() > LANES {
        return Err(Unbatchable::Count(lanes.len()));
    }
    let n = robot.info().n();
    if n > STATIC_COORDINATES {
        return Err(Unbatchable::TooManyCoordinates(n));
    }
    let first = lanes[0].schedule.switches_within(settings.duration);
    if lanes
        .iter()
        .any(|l| l.schedule.switches_within(settings.duration) != first)
    {
        return Err(Unbatchable::SwitchTimes);
    }
    let y: Vec<f64> = (0..LANES)
        .flat_map(|i| {
            let lane = &lanes[i.min(lanes.len() - 1)];
            initial_state(robot, lane.init, lane.schedule.initial())
        })
        .collect();
    macro_rules! static_path {
        ($(($ty:ty, $n:expr, $m:expr)),* $(,)?) => {
            $(
                if let Some(equations) = robot.equations.as_any().downcast_ref::<$ty>() {
                    let ev = Evaluator::new(equations, &robot.gains);
                    return Ok(integrate_lanes::<$ty, Const<{ LANES * (2 * $n + cpg::states($m)) }>>(
                        ev, y, lanes, &first, settings,
                    ));
                }
            )*
        };
    }
    boxfish_generated::for_each_model!(static_path);
    let ev: Evaluator<dyn Model> = robot.evaluator();
    Ok(integrate_lanes::<dyn Model, Dyn>(
        ev, y, lanes, &first, settings,
    ))
}

/// What the lanes' evaluations write besides their outputs, made once per batch.
struct LaneWorkspace {
    /// Each lane's joint signals, and the CPG's scratch.
    signals: Vec<Signals>,
    scalar: Workspace,
    q: Vec<Lanes>,
    qd: Vec<Lanes>,
    u: Vec<Lanes>,
    ud: Vec<Lanes>,
    udd: Vec<Lanes>,
    mass: Vec<Lanes>,
    rhs: Vec<Lanes>,
    /// One lane's M.
    lane_mass: Vec<f64>,
}

impl LaneWorkspace {
    fn new(l: Layout) -> Self {
        let zeros = |k: usize| vec![Lanes::default(); k];
        LaneWorkspace {
            signals: (0..LANES).map(|_| Signals::zero(l.m)).collect(),
            scalar: Workspace::new(l),
            q: zeros(l.n),
            qd: zeros(l.n),
            u: zeros(l.m),
            ud: zeros(l.m),
            udd: zeros(l.m),
            mass: zeros(l.n * l.n),
            rhs: zeros(l.n),
            lane_mass: vec![0.0; l.n * l.n],
        }
    }
}

/// A lane's first failure: the time, its state, why.
type LaneError = Option<(f64, Vec<f64>, DynamicsError)>;

/// The system of every lane during one gait segment.
struct LanesSegment<'a, E: Model + ?Sized> {
    ev: Evaluator<'a, E>,
    gaits: &'a [Gait],
    ws: &'a RefCell<LaneWorkspace>,
    /// Lanes that are padding or have failed: their derivative is zero.
    frozen: &'a RefCell<[bool; LANES]>,
    errors: &'a RefCell<Vec<LaneError>>,
}

impl<E: Model + ?Sized, D: Dim> System<f64, OVector<f64, D>> for LanesSegment<'_, E>
where
    DefaultAllocator: Allocator<D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        derivative_lanes(
            &self.ev,
            t,
            y.as_slice(),
            self.gaits,
            dy.as_mut_slice(),
            &mut self.ws.borrow_mut(),
            &mut self.frozen.borrow_mut(),
            &mut self.errors.borrow_mut(),
        );
    }
}

/// Every lane's state derivative into `dy` (lane `i` at `i * len`).
#[allow(clippy::too_many_arguments)]
fn derivative_lanes<E: Model + ?Sized>(
    ev: &Evaluator<E>,
    t: f64,
    y: &[f64],
    gaits: &[Gait],
    dy: &mut [f64],
    ws: &mut LaneWorkspace,
    frozen: &mut [bool; LANES],
    errors: &mut [LaneError],
) {
    let l = ev.layout;
    let (n, m, len) = (l.n, l.m, l.len());
    let mut fail = |i: usize, yi: &[f64], e: DynamicsError, frozen: &mut [bool; LANES]| {
        errors[i] = Some((t, yi.to_vec(), e));
        frozen[i] = true;
    };
    for i in 0..LANES {
        let (yi, dyi) = (&y[i * len..(i + 1) * len], &mut dy[i * len..(i + 1) * len]);
        if frozen[i] {
            dyi.fill(0.0);
            continue;
        }
        if let Err(e) = finite_state(yi).and_then(|()| ev.check_pitch(&yi[l.q()])) {
            fail(i, yi, e, frozen);
            dyi.fill(0.0);
            continue;
        }
        let (dq, rest) = dyi.split_at_mut(n);
        ev.signals_in(
            yi,
            &gaits[i],
            &mut ws.signals[i],
            Some(&mut rest[n..]),
            &mut ws.scalar.coupling,
        );
        dq.copy_from_slice(&yi[l.qd()]);
    }
    let lanes = |at: &dyn Fn(usize) -> f64| Lanes::new(std::array::from_fn(at));
    for j in 0..n {
        ws.q[j] = lanes(&|i| y[i * len + j]);
        ws.qd[j] = lanes(&|i| y[i * len + n + j]);
    }
    for j in 0..m {
        let s = &ws.signals;
        ws.u[j] = lanes(&|i| s[i].theta[j]);
        ws.ud[j] = lanes(&|i| s[i].thetad[j]);
        ws.udd[j] = lanes(&|i| s[i].thetadd[j]);
    }
    let x = Point {
        q: &ws.q,
        qd: &ws.qd,
        u: &ws.u,
        ud: &ws.ud,
        udd: &ws.udd,
    };
    ev.equations
        .equations_of_motion_lanes(&x, &mut ws.mass, &mut ws.rhs);
    for i in 0..LANES {
        if frozen[i] {
            continue;
        }
        for (k, v) in ws.lane_mass.iter_mut().enumerate() {
            *v = ws.mass[k].lane(i);
        }
        let qdd = &mut dy[i * len + n..i * len + 2 * n];
        for (k, v) in qdd.iter_mut().enumerate() {
            *v = ws.rhs[k].lane(i);
        }
        if let Err(e) = ev.solve_small(&ws.lane_mass, qdd) {
            let yi = &y[i * len..(i + 1) * len];
            fail(i, yi, e, frozen);
            dy[i * len..(i + 1) * len].fill(0.0);
        }
    }
}

/// The shared integration of [`run_lanes`], on a state of `D` numbers
/// (`LANES` blocks of the layout's length).
fn integrate_lanes<E: Model + ?Sized, D: Dim>(
    ev: Evaluator<E>,
    mut y: Vec<f64>,
    lanes: &[Lane],
    switches: &[f64],
    settings: &Settings,
) -> Vec<Option<Run>>
where
    DefaultAllocator: Allocator<D>,
    OVector<f64, D>: std::ops::Mul<f64, Output = OVector<f64, D>>,
{
    let k = lanes.len();
    let len = ev.layout.len();
    let dim = D::from_usize(y.len());
    let end = settings.duration;
    let dt = settings.output_interval;
    // One lane's error may reach sqrt(LANES) times the shared norm.
    let scale = (LANES as f64).sqrt();
    let (rtol, atol) = (settings.rtol / scale, settings.atol / scale);
    let ws = RefCell::new(LaneWorkspace::new(ev.layout));
    let mut scalar_ws = Workspace::new(ev.layout);
    let frozen = RefCell::new(std::array::from_fn(|i| i >= k));
    let errors = RefCell::new(vec![None; LANES]);
    let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); k];
    let mut gaits: Vec<Vec<(usize, Gait)>> = vec![Vec::new(); k];
    let mut counts = Counts::default();
    let all_failed = || vec![None; k];
    let mut t0 = 0.0;
    let mut bounds = switches.iter().copied().chain(std::iter::once(end));
    while t0 < end {
        let t1 = bounds.next().unwrap_or(end);
        let now: Vec<Gait> = (0..LANES)
            .map(|i| lanes[i.min(k - 1)].schedule.gait_at(t0).clone())
            .collect();
        for i in 0..k {
            gaits[i].push((samples[i].len(), now[i].clone()));
            if samples[i].is_empty() {
                let yi = y[i * len..(i + 1) * len].to_vec();
                match sample::full(&ev, &now[i], t0, yi, &mut scalar_ws) {
                    Ok(s) => samples[i].push(s),
                    Err(_) => frozen.borrow_mut()[i] = true,
                }
            }
        }
        let segment = || LanesSegment {
            ev,
            gaits: &now,
            ws: &ws,
            frozen: &frozen,
            errors: &errors,
        };
        let y0 = OVector::<f64, D>::from_column_slice_generic(dim, Const::<1>, &y);
        let stretch = solver::stretch(settings.solver, segment, t0, t1, dt, y0, rtol, atol);
        counts += stretch.counts;
        if stretch.error.is_some() {
            return all_failed();
        }
        let Some(last) = stretch.end_state else {
            return all_failed();
        };
        let live: Vec<usize> = (0..k).filter(|&i| !frozen.borrow()[i]).collect();
        for (t, yv) in &stretch.grid {
            for &i in &live {
                let yi = yv.as_slice()[i * len..(i + 1) * len].to_vec();
                match sample::on_grid(&ev, settings.detail, &now[i], *t, yi, &mut scalar_ws) {
                    Ok(s) => samples[i].push(s),
                    Err(_) => frozen.borrow_mut()[i] = true,
                }
            }
        }
        y = last.as_slice().to_vec();
        // The exact end state replaces an interpolated sample at t1.
        for &i in &live {
            sample::drop_interpolated_end(&mut samples[i], t1, dt);
            let yi = y[i * len..(i + 1) * len].to_vec();
            match sample::full(&ev, &now[i], t1, yi, &mut scalar_ws) {
                Ok(s) => samples[i].push(s),
                Err(_) => frozen.borrow_mut()[i] = true,
            }
        }
        t0 = t1;
    }
    let frozen = frozen.into_inner();
    samples
        .into_iter()
        .zip(gaits)
        .enumerate()
        .map(|(i, (samples, gaits))| {
            (!frozen[i]).then_some(Run {
                samples,
                counts,
                gaits,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::model_names;
    use crate::simulate::run;

    /// Four gaits of a robot: every input beating, with lane-dependent
    /// frequency and amplitudes.
    fn gaits(robot: &Robot) -> Vec<Gait> {
        (0..LANES)
            .map(|i| {
                let mut g = robot.still_gait();
                for (j, k) in g.amplitude.iter_mut().enumerate() {
                    *k = 0.15 + 0.04 * i as f64 + 0.02 * j as f64;
                }
                g.f.iter_mut().for_each(|f| *f = 0.8 + 0.3 * i as f64);
                g
            })
            .collect()
    }

    fn schedules(robot: &Robot) -> Vec<Schedule> {
        gaits(robot)
            .into_iter()
            .map(|g| Schedule::new(g, vec![]).unwrap())
            .collect()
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
            // Four states from four runs, so that no two lanes are alike.
            let scheds = schedules(&robot);
            let states: Vec<Vec<f64>> = scheds
                .iter()
                .map(|s| {
                    let r = run(&robot, s, &init, &settings, |_| {}).unwrap();
                    r.samples.last().unwrap().y.clone()
                })
                .collect();
            let g = gaits(&robot);
            let y: Vec<f64> = states.concat();
            let mut dy = vec![0.0; y.len()];
            let ev = robot.evaluator();
            let mut ws = LaneWorkspace::new(l);
            let mut frozen = [false; LANES];
            let mut errors = vec![None; LANES];
            derivative_lanes(&ev, 0.7, &y, &g, &mut dy, &mut ws, &mut frozen, &mut errors);
            assert_eq!(frozen, [false; LANES], "{name}");
            for i in 0..LANES {
                let mut alone = vec![0.0; l.len()];
                robot.derivative(&states[i], &g[i], &mut alone).unwrap();
                let lane = &dy[i * l.len()..(i + 1) * l.len()];
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(lane), bits(&alone), "{name}, lane {i}");
            }
        }
    }

    #[test]
    fn a_batch_agrees_with_its_runs_alone_to_the_solver_s_tolerance() {
        for name in ["boxfish", "carangiform"] {
            let robot = Robot::new(name).unwrap();
            let init = Initial::zero(robot.info().n());
            let settings = Settings {
                duration: 4.0,
                rtol: 1e-9,
                atol: 1e-12,
                ..Settings::default()
            };
            let scheds = schedules(&robot);
            let lanes: Vec<Lane> = scheds
                .iter()
                .map(|schedule| Lane {
                    schedule,
                    init: &init,
                })
                .collect();
            let batch = run_lanes(&robot, &lanes, &settings).unwrap();
            for (i, (b, s)) in batch.iter().zip(&scheds).enumerate() {
                let b = b.as_ref().expect("every lane runs");
                let alone = run(&robot, s, &init, &settings, |_| {}).unwrap();
                assert_eq!(b.samples.len(), alone.samples.len());
                let (yb, ya) = (
                    &b.samples.last().unwrap().y,
                    &alone.samples.last().unwrap().y,
                );
                let scale = ya.iter().fold(1.0f64, |a, v| a.max(v.abs()));
                let worst = yb
                    .iter()
                    .zip(ya)
                    .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
                assert!(worst < 1e-7 * scale, "{name}, lane {i}: {worst:e}");
                assert!(
                    b.samples
                        .iter()
                        .zip(&alone.samples)
                        .all(|(p, q)| p.t == q.t)
                );
            }
        }
    }

    #[test]
    fn a_failing_lane_is_dropped_and_the_others_go_on() {
        let robot = Robot::new("boxfish").unwrap();
        let n = robot.info().n();
        let fine = Initial::zero(n);
        // Pitched to the vertical: the Euler angles are singular at once.
        let mut pitched = Initial::zero(n);
        pitched.q[robot.info().root_rotations[1].1] = std::f64::consts::FRAC_PI_2;
        let scheds = schedules(&robot);
        let lanes = [
            Lane {
                schedule: &scheds[0],
                init: &fine,
            },
            Lane {
                schedule: &scheds[1],
                init: &pitched,
            },
            Lane {
                schedule: &scheds[2],
                init: &fine,
            },
        ];
        let settings = Settings {
            duration: 1.0,
            ..Settings::default()
        };
        let out = run_lanes(&robot, &lanes, &settings).unwrap();
        assert_eq!(out.len(), 3);
        assert!(out[0].is_some() && out[1].is_none() && out[2].is_some());
        assert!(run_lanes(&robot, &[], &settings).is_err());
    }
}
