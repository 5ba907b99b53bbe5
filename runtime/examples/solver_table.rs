//! The table of solvers and tolerances that docs/performance.md chooses the
//! default by: for each robot's built-in gaits (20 s), each method and each
//! relative tolerance (atol = rtol / 1000), the solver's
//! evaluations and steps, the wall time of a summary-only run (the median
//! of `REPEATS`), and the relative error of the settled cycle-mean speed
//! and peak-to-peak yaw against the same method at rtol 1e-11.
//!
//!     cargo run --release -p boxfish --example solver_table [MODEL:SCENARIO ...]

use std::time::Instant;

use boxfish::catalog;
use boxfish::measure::{self, Settled};
use boxfish::run;
use boxfish::scenario::Scenario;
use boxfish::simulate::Solver;

const RTOLS: [f64; 8] = [1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 1e-7];
const REFERENCE_RTOL: f64 = 1e-11;
const REPEATS: usize = 7;

fn scenario(model: &str, gait: &str, method: Solver, rtol: f64) -> Scenario {
    let mut sc = catalog::builtin(model, gait)
        .expect("a known robot")
        .expect("a built-in of that robot");
    sc.set("duration", "20").unwrap();
    sc.set("method", method.name()).unwrap();
    sc.set("rtol", &rtol.to_string()).unwrap();
    sc.set("atol", &(rtol * 1e-3).to_string()).unwrap();
    sc
}

/// The settled measures and the solver's counts of one full run.
fn measured(sc: &Scenario) -> (Settled, boxfish::simulate::Counts) {
    let schedule = sc.schedule();
    let (r, _) = run::integrate(sc, &schedule, |_| {}).expect("the gait runs");
    let f = measure::beat_frequency(schedule.gait_at(sc.settings.duration));
    (
        measure::settled(&r.samples, f).expect("measurable"),
        r.counts,
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: Vec<(&str, &str)> = if args.is_empty() {
        vec![
            ("boxfish", "forward"),
            ("boxfish", "turning"),
            ("carangiform", "forward"),
            ("carangiform", "turning"),
            ("anguilliform", "forward"),
        ]
    } else {
        args.iter()
            .map(|a| a.split_once(':').unwrap_or((a.as_str(), "forward")))
            .collect()
    };
    println!(
        "| model | gait | method | rtol | evaluations | steps (rejected) | summary-only run | speed error | yaw error |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for (model, gait) in runs {
        for method in Solver::ALL {
            let (reference, _) = measured(&scenario(model, gait, method, REFERENCE_RTOL));
            for rtol in RTOLS {
                let sc = scenario(model, gait, method, rtol);
                let (m, counts) = measured(&sc);
                let schedule = sc.schedule();
                let mut times: Vec<f64> = (0..REPEATS)
                    .map(|_| {
                        let start = Instant::now();
                        run::settle(&sc, &schedule).expect("the gait runs");
                        start.elapsed().as_secs_f64()
                    })
                    .collect();
                times.sort_by(f64::total_cmp);
                let rel = |a: f64, b: f64| ((a - b) / b).abs();
                println!(
                    "| {model} | {gait} | {} | {rtol:.0e} | {} | {} ({}) | {:.2} ms | {:.1e} | {:.1e} |",
                    method.name(),
                    counts.evaluations,
                    counts.accepted_steps,
                    counts.rejected_steps,
                    times[REPEATS / 2] * 1e3,
                    rel(m.mean_speed, reference.mean_speed),
                    rel(m.yaw_p2p, reference.yaw_p2p),
                );
            }
        }
    }
}
