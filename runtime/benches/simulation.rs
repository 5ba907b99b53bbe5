//! Whole runs: the 20 s forward gait (Fig. 4) at two tolerances; each
//! robot's 20 s forward gait as a sweep's row runs it (summary only, the
//! default solver and tolerance), alone and `LANES` side by side; and a sweep
//! of 32 gaits of 20 s with one and with two threads: once as a plain rayon
//! iterator over the grid (which splits the list into halves, the cheap
//! low-frequency half on one thread), and once through the sweep's own
//! scheduler (`sweep_rows`: longest run first, each worker taking the next
//! run when it is free), as `boxfish sweep` runs it.

use boxfish::catalog;
use boxfish::scenario::Scenario;
use boxfish::simulate::{Settings, run};
use boxfish::sweep::sweep_rows;
use boxfish_model::LANES;
use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;

fn forward(rtol: f64) -> Scenario {
    let mut s = catalog::default_builtin("forward").expect("built-in");
    s.settings = Settings {
        duration: 20.0,
        rtol,
        atol: rtol * 1e-3,
        output_interval: 0.01,
        ..Settings::default()
    };
    s
}

fn one_run(s: &Scenario) -> usize {
    run(&s.model, &s.schedule(), &s.initial, &s.settings, |_| {})
        .expect("the forward gait runs")
        .samples
        .len()
}

fn forward_gait(c: &mut Criterion) {
    let mut group = c.benchmark_group("forward gait, 20 s");
    group.sample_size(20);
    for rtol in [1e-6, 1e-9] {
        let s = forward(rtol);
        group.bench_function(format!("rtol {rtol:e}"), |b| {
            b.iter(|| one_run(black_box(&s)))
        });
    }
    // The same run through the other derivation route (the closed form,
    // the boxfish's cross-check): the routes' cost in whole runs, paired.
    let mut s = forward(1e-6);
    s.model.equations =
        boxfish_generated::new_cross_check_model("boxfish").expect("the boxfish has a cross-check");
    group.bench_function("rtol 1e-6, cross-check route", |b| {
        b.iter(|| one_run(black_box(&s)))
    });
    group.finish();
}

/// 32 gaits: 8 frequencies x 4 tail amplitudes.
fn gaits() -> Vec<Scenario> {
    let mut out = Vec::new();
    for i in 0..8 {
        for k in [10.0, 15.0, 20.0, 25.0] {
            let mut s = forward(1e-6);
            s.set("f", &format!("{}", 0.75 + 0.25 * i as f64)).unwrap();
            s.set("K_T", &format!("{k}")).unwrap();
            out.push(s);
        }
    }
    out
}

fn scheduled_sweep(c: &mut Criterion) {
    let base = forward(1e-6);
    let grid = vec![
        (
            "f".to_string(),
            (0..8)
                .map(|i| format!("{}", 0.75 + 0.25 * i as f64))
                .collect(),
        ),
        (
            "K_T".to_string(),
            ["10", "15", "20", "25"].map(String::from).to_vec(),
        ),
    ];
    let stop = AtomicBool::new(false);
    let mut group = c.benchmark_group("sweep of 32 gaits, 20 s each, longest first");
    group.sample_size(10);
    for jobs in [1, 2] {
        group.bench_function(format!("{jobs} job(s)"), |b| {
            b.iter(|| {
                let rows = sweep_rows(&base, &grid, jobs, None, false, &stop, |_, _| {}).unwrap();
                assert_eq!(rows.len(), 32);
                rows.len()
            })
        });
    }
    group.finish();
}

fn sweep(c: &mut Criterion) {
    let scenarios = gaits();
    let mut group = c.benchmark_group("sweep of 32 gaits, 20 s each");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| pool.install(|| scenarios.par_iter().map(one_run).sum::<usize>()))
        });
    }
    group.finish();
}

/// The built-in forward gait of `model`, 20 s, default solver settings,
/// and more with other frequencies: as many as the build has lanes.
fn lane_gaits(model: &str) -> Vec<Scenario> {
    (0..LANES)
        .map(|i| {
            let mut s = catalog::builtin(model, "forward").unwrap().unwrap();
            s.set("duration", "20").unwrap();
            if i > 0 {
                let f = boxfish::measure::beat_frequency(&s.gait) * (1.0 + 0.1 * i as f64);
                s.set("f", &f.to_string()).unwrap();
            }
            s
        })
        .collect()
}

fn summary_only(c: &mut Criterion) {
    let mut group = c.benchmark_group("20 s forward gait, summary only");
    group.sample_size(20);
    for model in ["boxfish", "carangiform", "anguilliform"] {
        let gaits = lane_gaits(model);
        let one = &gaits[0];
        let schedule = one.schedule();
        group.bench_function(format!("{model}, one run"), |b| {
            b.iter(|| boxfish::run::settle(black_box(one), &schedule).unwrap())
        });
        group.bench_function(format!("{model}, {LANES} runs alone"), |b| {
            b.iter(|| {
                gaits
                    .iter()
                    .map(|s| boxfish::run::settle(s, &s.schedule()).unwrap().mean_speed)
                    .sum::<f64>()
            })
        });
        group.bench_function(format!("{model}, {LANES} runs side by side"), |b| {
            b.iter(|| {
                boxfish::run::settle_lanes(black_box(&gaits))
                    .into_iter()
                    .map(|m| m.unwrap().mean_speed)
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, summary_only, forward_gait, sweep, scheduled_sweep);
criterion_main!(benches);
