//! The fused evaluation: each generated model's one-pass
//! `equations_of_motion` (M and `forcing + Q` from one optimizer pass)
//! against its three separate functions `mass_matrix`, `forcing` and
//! `generalized_forces`, through the model trait, for every model and every
//! combination of its selectors' options, and for a model whose water is
//! scaled by a parameter (docs/model.md 3d) with the water off and on (the
//! fused function has a pass without the water, used while its scale is
//! 0, and one with it). The two are different orders of the same
//! arithmetic, so they agree to rounding.

use boxfish_generated::{MODEL_NAMES, TEXTS, new_model};
use boxfish_model::Point;
use boxfish_model_spec::Spec;
use boxfish_tests::Rng;

/// Relative agreement required, of each entry against the largest entry of
/// the same output (M or the right-hand side).
const TOLERANCE: f64 = 1e-12;

/// Random states per model and option combination.
const CASES: usize = 200;

/// The largest difference of `a` and `b`, relative to the largest entry.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 { diff } else { diff / scale }
}

#[test]
fn fused_equations_of_motion_equal_the_three_separate_functions() {
    for name in MODEL_NAMES {
        let mut model = new_model(name).expect("a listed model");
        let info = model.info();
        let (n, m) = (info.n(), info.m());
        let texts = TEXTS.iter().find(|t| t.name == *name).expect("texts");
        let spec = Spec::parse(texts.spec_path, texts.spec).expect("a shipped spec parses");
        let scales: Vec<(usize, f64)> = match spec.fluid_energy_scale.as_deref() {
            Some(s) => {
                let i = info.parameter(s).expect("the scale is a parameter");
                vec![(i, 0.0), (i, 1.0)]
            }
            None => Vec::new(),
        };
        let settings = info
            .selector_combinations()
            .into_iter()
            .flat_map(|c| {
                let with: Vec<_> = scales.iter().map(|s| (c.clone(), Some(*s))).collect();
                if with.is_empty() {
                    vec![(c, None)]
                } else {
                    with
                }
            })
            .collect::<Vec<_>>();
        for (combination, scale) in settings {
            for (i, &o) in combination.iter().enumerate() {
                model.set_selector(i, o);
            }
            if let Some((i, v)) = scale {
                model.set_parameter(i, v);
            }
            let mut chosen: Vec<String> = (0..combination.len())
                .map(|i| info.selectors[i].options[model.selector(i)].to_string())
                .collect();
            if let Some((i, v)) = scale {
                chosen.push(format!("{} = {v}", info.parameters[i].name));
            }
            let mut rng = Rng::new(0x5eed ^ combination.len() as u64);
            let mut worst = (0.0f64, 0.0f64);
            for case in 0..CASES {
                // Angles within 1 rad keep every pitch away from +-90 deg.
                let q: Vec<f64> = (0..n).map(|_| rng.sym(1.0)).collect();
                let qd: Vec<f64> = (0..n).map(|_| rng.sym(1.0)).collect();
                let u: Vec<f64> = (0..m).map(|_| rng.sym(1.0)).collect();
                let ud: Vec<f64> = (0..m).map(|_| rng.sym(4.0)).collect();
                let udd: Vec<f64> = (0..m).map(|_| rng.sym(30.0)).collect();
                let x = Point {
                    q: &q,
                    qd: &qd,
                    u: &u,
                    ud: &ud,
                    udd: &udd,
                };
                let (mut m1, mut r1) = (vec![0.0; n * n], vec![0.0; n]);
                let (mut m2, mut r2) = (vec![0.0; n * n], vec![0.0; n]);
                model.equations_of_motion(&x, &mut m1, &mut r1);
                model.equations_of_motion_separate(&x, &mut m2, &mut r2);
                let what = format!("{name} {chosen:?}, case {case}");
                assert!(
                    m1.iter().chain(&r1).all(|v| v.is_finite()),
                    "{what}: not finite"
                );
                let (dm, dr) = (relative_difference(&m1, &m2), relative_difference(&r1, &r2));
                assert!(
                    dm <= TOLERANCE,
                    "{what}: M differs by {dm:e} relative\n fused {m1:?}\n separate {m2:?}"
                );
                assert!(
                    dr <= TOLERANCE,
                    "{what}: rhs differs by {dr:e} relative\n fused {r1:?}\n separate {r2:?}"
                );
                worst = (worst.0.max(dm), worst.1.max(dr));
            }
            eprintln!(
                "{name} {chosen:?}: largest relative difference M {:.1e}, rhs {:.1e}",
                worst.0, worst.1
            );
        }
    }
}
