//! The cost of every generated model, for the cost-as-the-robot-grows table
//! of docs/performance.md (scripts/nlink-cost.sh adds the N-link family to a
//! copy of the workspace and runs this bench there):
//!
//! - one evaluation of the generated equations (M, rhs, the L D L^T solve);
//! - one evaluation of the numeric reference's M and forcing (num-dual
//!   Hessian of the same Lagrangian, read from the spec), the recursive
//!   numeric alternative the symbolic route is weighed against;
//! - the 20 s `forward` built-in (each model's own gait, or the generic one).

use boxfish::catalog;
use std::hint::black_box;

use boxfish::reference::Reference;
use boxfish::robot::{Robot, point};
use boxfish::scenario::Scenario;
use boxfish::simulate::{initial_state, run};
use boxfish_model_spec::Spec;
use criterion::{Criterion, criterion_group, criterion_main};

/// A swimming state of the built-in forward run, 2 s in (a moving body,
/// inputs mid-stroke), for one model.
fn state(name: &str) -> (Scenario, Vec<f64>) {
    let mut sc = catalog::builtin(name, "forward")
        .expect("a model")
        .expect("every model has a forward run");
    sc.settings.duration = 2.0;
    let y = match run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {}) {
        Ok(r) => r.samples.last().expect("samples").y.clone(),
        Err(_) => initial_state(&sc.model, &sc.initial, &sc.gait),
    };
    (sc, y)
}

fn spec_of(name: &str) -> Spec {
    let t = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == name)
        .expect("a model");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(t.spec_path);
    let text = std::fs::read_to_string(&path).expect("the spec is in the workspace");
    Spec::parse(t.spec_path, &text).expect("the shipped spec parses")
}

fn models(c: &mut Criterion) {
    for name in boxfish_generated::MODEL_NAMES {
        let (sc, y) = state(name);
        let model: &Robot = &sc.model;
        let layout = model.layout();
        let s = boxfish::cpg::signals(&y[layout.cpg()], &sc.gait, &model.gains);
        let x = point(&y, &layout, &s);
        let mut group = c.benchmark_group(format!("model {name}"));
        group.bench_function("generated evaluation", |b| {
            b.iter(|| model.accelerations(black_box(&x)).unwrap())
        });
        if let Ok(reference) = Reference::new(&spec_of(name)) {
            group.bench_function("reference M and forcing", |b| {
                b.iter(|| reference.dynamics(black_box(x.q), x.qd, x.u, x.ud, x.udd))
            });
        }
        let mut long = sc.clone();
        long.settings.duration = 20.0;
        group.sample_size(10);
        group.bench_function("20 s forward", |b| {
            b.iter(|| {
                run(
                    &long.model,
                    &long.schedule(),
                    &long.initial,
                    &long.settings,
                    |_| {},
                )
                .map(|r| r.counts.evaluations)
                .unwrap_or(0)
            })
        });
        group.finish();
    }
}

criterion_group!(benches, models);
criterion_main!(benches);
