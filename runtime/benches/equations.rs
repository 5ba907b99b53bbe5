//! One evaluation of the equations of motion — mass matrix, forcing,
//! generalized forces and the 6x6 mass-matrix solve (L D L^T) — with the generated code
//! and with the numeric automatic-differentiation reference, at the same state.

use boxfish::cpg::Signals;
use boxfish::reference::{FinLaw as ReferenceLaw, Reference, WakeLaw};
use boxfish::robot::Robot;
use boxfish_model::Point;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector};
use std::hint::black_box;

/// A representative swimming state (forward speed, some yaw, fins mid-stroke).
fn state() -> ([f64; 6], [f64; 6], Signals) {
    let q = [0.3, -0.02, 0.0, 0.01, -0.02, 0.15];
    let qd = [0.09, 0.01, 0.0, 0.02, -0.01, 0.3];
    let s = Signals {
        theta: vec![0.05, -0.05, 0.3],
        thetad: vec![0.4, -0.4, 1.2],
        thetadd: vec![-2.0, 2.0, -8.0],
    };
    (q, qd, s)
}

fn equations(c: &mut Criterion) {
    let (q, qd, s) = state();
    let model = Robot::new("boxfish").unwrap();
    let reference = Reference::new(&boxfish_model_spec::Spec::boxfish()).expect("the boxfish spec");
    let mut group = c.benchmark_group("equations of motion, one evaluation");
    // The generated boxfish functions alone, without the solve: the fused
    // evaluation against the three functions it replaced, at the same point.
    {
        use boxfish_generated::boxfish as g;
        let (p, laws) = (g::Parameters::default(), g::Laws::default());
        let u: [f64; 3] = std::array::from_fn(|i| s.theta[i]);
        let ud: [f64; 3] = std::array::from_fn(|i| s.thetad[i]);
        let udd: [f64; 3] = std::array::from_fn(|i| s.thetadd[i]);
        // The default model, and with the water's inertia on (docs/model.md
        // 3d), where the fused function takes its pass with the water.
        let wet = g::Parameters {
            added_mass: 1.0,
            ..g::Parameters::default()
        };
        for (name, params) in [
            ("fused equations_of_motion (M, forcing + Q)", &p),
            ("fused equations_of_motion, added_mass = 1", &wet),
        ] {
            group.bench_function(name, |b| {
                b.iter(|| {
                    g::equations_of_motion(
                        black_box(&q),
                        black_box(&qd),
                        black_box(&u),
                        &ud,
                        &udd,
                        params,
                        &laws,
                    )
                })
            });
        }
        group.bench_function(
            "three functions (mass_matrix, forcing, generalized_forces)",
            |b| {
                b.iter(|| {
                    let (q, qd) = (black_box(&q), black_box(&qd));
                    let m = g::mass_matrix(q, &u, &p);
                    let f = g::forcing(q, qd, &u, &ud, &udd, &p);
                    let gf = g::generalized_forces(q, qd, &u, &ud, &p, &laws);
                    (m, f, gf)
                })
            },
        );
    }
    group.bench_function(
        "generated, with the mass-matrix solve (Robot::accelerations)",
        |b| {
            b.iter(|| {
                let x = Point {
                    q: black_box(&q),
                    qd: black_box(&qd),
                    u: black_box(&s.theta),
                    ud: &s.thetad,
                    udd: &s.thetadd,
                };
                model.accelerations(&x).unwrap()
            })
        },
    );
    group.bench_function("AD reference", |b| {
        b.iter(|| {
            let (q, qd) = (black_box(&q), black_box(&qd));
            let (m, f) = reference.dynamics(q, qd, &s.theta, &s.thetad, &s.thetadd);
            let forces = reference.boxfish_forces(
                q,
                qd,
                &s.theta,
                &s.thetad,
                ReferenceLaw::QuasiSteady,
                WakeLaw::None,
            );
            let rhs: DVector<f64> = f + forces.q_forces;
            let m: DMatrix<f64> = m;
            m.cholesky().unwrap().solve(&rhs)
        })
    });
    group.finish();
}

criterion_group!(benches, equations);
criterion_main!(benches);
