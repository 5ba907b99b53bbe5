//! The simulator's output and gait segments (`boxfish::simulate::run`):
//! where a run ends or a gait segment hands over must not change the
//! trajectory. Two runs of the same ODE that differ only in their length or
//! in a gait "switch" to the identical gait must agree to the solver's
//! tolerance, and agree with a fixed-step RK4 integration of the same
//! vector field (`Robot::derivative`).

use boxfish::cpg::{Gait, Schedule};
use boxfish::robot::Robot;
use boxfish::simulate::{Initial, Run, Settings, Solver, initial_state, run};
use boxfish_tests::boxfish_view::{LEFT, RIGHT, at_rest, forward};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn gait() -> Gait {
    forward(1.0, 20.0 * DEG)
        .with_amplitude(LEFT, 15.0 * DEG)
        .with_amplitude(RIGHT, 10.0 * DEG)
}

fn settings(duration: f64, solver: Solver) -> Settings {
    Settings {
        duration,
        rtol: 1e-10,
        atol: 1e-12,
        output_interval: 0.25,
        solver,
        ..Settings::default()
    }
}

fn init() -> Initial {
    let mut i = at_rest();
    i.qd[0] = 0.1;
    i
}

fn go(schedule: &Schedule, duration: f64, solver: Solver) -> Run {
    run(
        &Robot::new("boxfish").unwrap(),
        schedule,
        &init(),
        &settings(duration, solver),
        |_| {},
    )
    .unwrap_or_else(|f| panic!("the run failed: {f}"))
}

/// Largest difference between the states of two runs at the times both
/// have: (difference, time, state index).
fn max_state_difference(a: &Run, b: &Run, until: f64) -> (f64, f64, usize) {
    let mut worst = (0.0f64, 0.0f64, 0usize);
    for sa in a.samples.iter().filter(|s| s.t <= until + 1e-9) {
        let sb = b
            .samples
            .iter()
            .find(|s| (s.t - sa.t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no sample at t = {} in the other run", sa.t));
        for (k, (x, y)) in sa.y.iter().zip(&sb.y).enumerate() {
            if (x - y).abs() > worst.0 {
                worst = ((x - y).abs(), sa.t, k);
            }
        }
    }
    worst
}

#[test]
fn last_sample_equals_the_same_time_in_a_longer_run() {
    // The sample at t = duration is the run's end state; it must be the
    // solution there, as the same instant of a longer run is.
    // Both solvers: DOP853's dense output ends with an extrapolated point
    // when a run ends on the output grid (solver.rs), which must not reach
    // the samples.
    for solver in Solver::ALL {
        let schedule = Schedule::constant(gait());
        let short = go(&schedule, 2.0, solver);
        let long = go(&schedule, 2.5, solver);
        assert!(
            (short.samples.last().expect("samples").t - 2.0).abs() < 1e-9,
            "the run does not end with a sample at t = 2"
        );
        let (d, t, k) = max_state_difference(&short, &long, 2.0);
        assert!(
            d < 1e-7,
            "{solver:?}: the 2 s run and the 2.5 s run differ by {d:e} in state {k} at t = {t} s (the end of the shorter run)"
        );
    }
}

#[test]
fn a_switch_to_the_same_gait_does_not_change_the_trajectory() {
    // A gait segment boundary must hand the exact state to the next segment.
    for solver in Solver::ALL {
        // On the output grid (1 s) and between two grid times (1.1 s).
        for at in [1.0, 1.1] {
            let plain = Schedule::constant(gait());
            let split = Schedule::new(gait(), vec![(at, gait())]).expect("valid schedule");
            let a = go(&plain, 2.0, solver);
            let b = go(&split, 2.0, solver);
            let (d, t, k) = max_state_difference(&a, &b, 2.0);
            assert!(
                d < 1e-7,
                "{solver:?}: a no-op gait switch at t = {at} s changed state {k} by {d:e} (at t = {t} s)"
            );
        }
    }
}

/// Classic RK4 of `Robot::derivative` under one gait, from `y0` for `steps` steps of `h`.
fn rk4(model: &Robot, g: &Gait, y0: Vec<f64>, h: f64, steps: usize) -> Vec<Vec<f64>> {
    let f = |y: &[f64]| {
        let mut d = vec![0.0; y.len()];
        model.derivative(y, g, &mut d).expect("finite dynamics");
        d
    };
    let add = |a: &[f64], b: &[f64], c: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + c * y).collect()
    };
    let mut out = vec![y0.clone()];
    let mut y = y0;
    for _ in 0..steps {
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, 0.5 * h));
        let k3 = f(&add(&y, &k2, 0.5 * h));
        let k4 = f(&add(&y, &k3, h));
        y = (0..y.len())
            .map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect();
        out.push(y.clone());
    }
    out
}

#[test]
fn samples_before_the_end_match_a_fixed_step_rk4_reference() {
    // The adaptive solver's dense output inside a run is the solution: it
    // matches RK4 with h = 1 ms (global error ~1e-10 here) at every output
    // time before the end of the run (the end is the test above).
    let model = Robot::new("boxfish").unwrap();
    let h = 1e-3;
    let reference = rk4(
        &model,
        &gait(),
        initial_state(&model, &init(), &gait()),
        h,
        2000,
    );
    let r = go(&Schedule::constant(gait()), 2.0, Solver::default());
    let mut compared = 0;
    let mut worst = 0.0f64;
    for s in r.samples.iter().filter(|s| s.t < 2.0 - 1e-9) {
        let k = (s.t / h).round() as usize;
        assert!(
            (k as f64 * h - s.t).abs() < 1e-9,
            "sample time {} off the RK4 grid",
            s.t
        );
        for (i, (a, b)) in s.y.iter().zip(&reference[k]).enumerate() {
            assert!(
                (a - b).abs() < 1e-7,
                "t = {}: state {i} is {a:e}, RK4 gives {b:e}",
                s.t
            );
            worst = worst.max((a - b).abs());
        }
        compared += 1;
    }
    assert_eq!(compared, 8, "samples at 0, 0.25, ..., 1.75 s");
    eprintln!(
        "adaptive run vs RK4 (h = 1 ms), samples before the end: max state difference {worst:.1e}"
    );
}
