//! The generated equations of motion over `Lanes` against `f64`: one
//! `equations_of_motion` call (one run) and one `equations_of_motion_lanes`
//! call (`LANES` runs side by side, one a lane), for the boxfish, the
//! carangiform fish and the eel, at `LANES` swimming states of each model's
//! built-in forward run (2 s in and the samples before). The per-run time
//! of the lanes call is its time over `boxfish_model::LANES`.

use std::hint::black_box;

use boxfish::catalog;
use boxfish::robot::point;
use boxfish::simulate::run;
use boxfish_model::{LANES, Lanes, Point};
use criterion::{Criterion, criterion_group, criterion_main};

/// The model of `name`'s forward run and `LANES` of its states, each with
/// its joint signals: the state vector, then the signals.
fn states(
    name: &str,
) -> (
    boxfish::robot::Robot,
    Vec<(Vec<f64>, boxfish::cpg::Signals)>,
) {
    let mut sc = catalog::builtin(name, "forward")
        .expect("a model")
        .expect("every model has a forward run");
    sc.settings.duration = 2.0;
    let r = run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {})
        .expect("the run succeeds");
    let gait = sc.gait.clone();
    let model = sc.model;
    let states = (0..LANES)
        .map(|k| {
            let y = r.samples[r.samples.len() - 1 - 5 * k].y.clone();
            let s = model.signals(&y, &gait);
            (y, s)
        })
        .collect();
    (model, states)
}

fn lanes(c: &mut Criterion) {
    for name in ["boxfish", "carangiform", "anguilliform"] {
        let (model, states) = states(name);
        let layout = model.layout();
        let points: Vec<Point> = states.iter().map(|(y, s)| point(y, &layout, s)).collect();
        let pack = |part: &dyn Fn(&Point) -> Vec<f64>| -> Vec<Lanes> {
            let parts: Vec<Vec<f64>> = points.iter().map(part).collect();
            (0..parts[0].len())
                .map(|k| Lanes::new(std::array::from_fn(|i| parts[i][k])))
                .collect()
        };
        let (q, qd, u) = (
            pack(&|x| x.q.to_vec()),
            pack(&|x| x.qd.to_vec()),
            pack(&|x| x.u.to_vec()),
        );
        let (ud, udd) = (pack(&|x| x.ud.to_vec()), pack(&|x| x.udd.to_vec()));
        let lanes_point = Point {
            q: &q,
            qd: &qd,
            u: &u,
            ud: &ud,
            udd: &udd,
        };
        let eqs = &model.equations;
        let n = eqs.info().n();
        let mut group = c.benchmark_group(format!("lanes {name}"));
        let (mut mass, mut rhs) = (vec![0.0; n * n], vec![0.0; n]);
        group.bench_function("f64, one run", |b| {
            b.iter(|| eqs.equations_of_motion(black_box(&points[0]), &mut mass, &mut rhs))
        });
        let (mut mass, mut rhs) = (vec![Lanes::default(); n * n], vec![Lanes::default(); n]);
        group.bench_function(format!("lanes, {LANES} runs"), |b| {
            b.iter(|| eqs.equations_of_motion_lanes(black_box(&lanes_point), &mut mass, &mut rhs))
        });
        group.finish();
    }
}

criterion_group!(benches, lanes);
criterion_main!(benches);
