//! The two derivation routes agree (docs/model.md 12): for every model whose
//! generated module carries the other route as its cross-check, M, the
//! right-hand side (fused and separate), the joint torques, every observed
//! output, the Lagrangian and the momenta of the route the model uses equal
//! the other route's at random states, under every combination of the
//! selectors' options and every preset, to 1e-12 relative (of each output
//! against its largest entry). The closed-form route differentiates the
//! whole Lagrangian; the recursive one carries each frame's twist up the
//! tree and its wrench and composite inertia back: the two share only the
//! spec and the force laws' functions.

use boxfish::catalog;
use boxfish_generated::{MODEL_NAMES, new_cross_check_model, new_model};
use boxfish_model::{Model, Point};
use boxfish_tests::Rng;

const TOLERANCE: f64 = 1e-12;
const CASES: usize = 40;

/// The largest difference of `a` and `b`, relative to the largest entry.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 { diff } else { diff / scale }
}

/// Every setting to compare under: each selector combination with the
/// spec's defaults, then each preset.
fn settings(model: &dyn Model) -> Vec<(String, Box<dyn Model>)> {
    let info = model.info();
    let mut out: Vec<(String, Box<dyn Model>)> = Vec::new();
    for c in info.selector_combinations() {
        let mut m = model.boxed();
        for (i, &o) in c.iter().enumerate() {
            m.set_selector(i, o);
        }
        let chosen: Vec<&str> = (0..c.len())
            .map(|i| info.selectors[i].options[c[i]])
            .collect();
        out.push((format!("{chosen:?}"), m));
    }
    for p in info.presets {
        let mut m = model.boxed();
        for (name, v) in p.parameters {
            m.set_parameter(info.parameter(name).expect("a preset's parameter"), *v);
        }
        for (sel, opt) in p.selectors {
            let i = info.selector(sel).expect("a preset's selector");
            let o = info.selectors[i]
                .options
                .iter()
                .position(|x| x == opt)
                .expect("a preset's option");
            m.set_selector(i, o);
        }
        out.push((format!("preset {}", p.name), m));
    }
    out
}

/// Copy the parameters and law choices of `from` into `to`.
fn same_settings(from: &dyn Model, to: &mut dyn Model) {
    let info = from.info();
    for i in 0..info.parameters.len() {
        to.set_parameter(i, from.parameter(i));
    }
    for i in 0..info.selectors.len() {
        to.set_selector(i, from.selector(i));
    }
}

/// The other route of a model: its cross-check, or a model of the same
/// spec derived by the closed form and named `NAME_closed` (as
/// scripts/nlink-cost.sh writes the N-link family), when there is one.
fn other_route(name: &str) -> Option<Box<dyn Model>> {
    new_cross_check_model(name).or_else(|| new_model(&format!("{name}_closed")))
}

#[test]
fn both_routes_give_the_same_equations() {
    let mut compared = 0;
    for name in MODEL_NAMES {
        let Some(mut other) = other_route(name) else {
            continue;
        };
        compared += 1;
        let model = new_model(name).expect("a listed model");
        let info = model.info();
        let (n, m, k) = (info.n(), info.m(), info.observed_len());
        for (what, one) in settings(model.as_ref()) {
            same_settings(one.as_ref(), other.as_mut());
            let mut rng = Rng::new(0x0a7e5 ^ what.len() as u64);
            let mut worst = [0.0f64; 7];
            for case in 0..CASES {
                // Angles within 1 rad keep every pitch away from +-90 deg.
                let q: Vec<f64> = (0..n).map(|_| rng.sym(1.0)).collect();
                let qd: Vec<f64> = (0..n).map(|_| rng.sym(1.0)).collect();
                let qdd: Vec<f64> = (0..n).map(|_| rng.sym(5.0)).collect();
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
                let eval = |model: &dyn Model| -> [Vec<f64>; 7] {
                    let (mut mm, mut r) = (vec![0.0; n * n], vec![0.0; n]);
                    model.equations_of_motion(&x, &mut mm, &mut r);
                    let (mut ms, mut rs) = (vec![0.0; n * n], vec![0.0; n]);
                    model.equations_of_motion_separate(&x, &mut ms, &mut rs);
                    ms.extend(rs);
                    let mut tau = vec![0.0; m];
                    model.joint_torques(&x, &qdd, &mut tau);
                    let mut obs = vec![0.0; k];
                    model.observe(&x, &mut obs);
                    let mut p = vec![0.0; n];
                    model.momenta(&x, &mut p);
                    [mm, r, ms, tau, obs, vec![model.lagrangian(&x)], p]
                };
                let a = eval(one.as_ref());
                let b = eval(other.as_ref());
                const PARTS: [&str; 7] = [
                    "M",
                    "rhs",
                    "separate M and rhs",
                    "joint torques",
                    "observed",
                    "Lagrangian",
                    "momenta",
                ];
                for (i, part) in PARTS.iter().enumerate() {
                    assert!(
                        a[i].iter().all(|v| v.is_finite()),
                        "{name} {what} case {case}: {part} not finite: {:?}",
                        a[i]
                    );
                    let d = relative_difference(&a[i], &b[i]);
                    assert!(
                        d <= TOLERANCE,
                        "{name} {what} case {case}: {part} differs by {d:e} relative\n {} route {:?}\n cross-check {:?}",
                        model_route(name),
                        a[i],
                        b[i]
                    );
                    worst[i] = worst[i].max(d);
                }
            }
            eprintln!(
                "{name} {what}: largest relative differences M {:.1e}, rhs {:.1e}, separate {:.1e}, torques {:.1e}, observed {:.1e}, L {:.1e}, momenta {:.1e}",
                worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6]
            );
        }
    }
    assert!(
        compared >= 3,
        "only {compared} models carry a cross-check (boxfish, carangiform and cart_arm should)"
    );
}

fn model_route(name: &str) -> &'static str {
    let texts = boxfish_generated::TEXTS
        .iter()
        .find(|t| t.name == name)
        .expect("texts");
    if texts
        .rust
        .contains("the closed-form route: the cross-check")
    {
        "recursive"
    } else {
        "closed-form"
    }
}

/// The built-in 20 s forward and turning runs of the boxfish and the
/// carangiform fish give the same trajectories through either route (the
/// route each model uses now against the closed form it used before), to
/// 1e-9 of each state component's largest magnitude over the run. With
/// Dopri5 at rtol 1e-12: the routes differ by rounding, which at a loose
/// tolerance can tip the solver into another step sequence and so move the
/// trajectory by up to the tolerance itself. (With DOP853 the boxfish's
/// lateral position `Y`, whose range is 2e-4 m, differs by 1.0e-9 of it,
/// about 2e-13 m, at rtol 1e-10 and 1e-12 alike: noted in
/// docs/performance.md, not explained yet.)
#[test]
fn both_routes_give_the_same_trajectories() {
    use boxfish::simulate::run;
    for name in ["boxfish", "carangiform"] {
        for gait in ["forward", "turning"] {
            let mut sc = catalog::builtin(name, gait)
                .expect("a model")
                .expect("a built-in run");
            sc.settings.duration = 20.0;
            sc.settings.rtol = 1e-12;
            sc.settings.atol = 1e-15;
            sc.settings.solver = boxfish::simulate::Solver::Dopri5;
            let mut other = sc.model.clone();
            let mut eqs = new_cross_check_model(name).expect("a cross-check");
            same_settings(sc.model.equations.as_ref(), eqs.as_mut());
            other.equations = eqs;
            let a = run(&sc.model, &sc.schedule(), &sc.initial, &sc.settings, |_| {})
                .expect("the run succeeds");
            let b = run(&other, &sc.schedule(), &sc.initial, &sc.settings, |_| {})
                .expect("the cross-check's run succeeds");
            assert_eq!(a.samples.len(), b.samples.len(), "{name} {gait}: samples");
            let k = a.samples[0].y.len();
            let mut worst = 0.0f64;
            for i in 0..k {
                let scale = a.samples.iter().fold(1e-12f64, |m, s| m.max(s.y[i].abs()));
                for (sa, sb) in a.samples.iter().zip(&b.samples) {
                    let d = (sa.y[i] - sb.y[i]).abs() / scale;
                    assert!(
                        d <= 1e-9,
                        "{name} {gait}: state {i} at t = {} differs by {d:e} of its range",
                        sa.t
                    );
                    worst = worst.max(d);
                }
            }
            eprintln!("{name} {gait}: largest state difference {worst:.1e} of its range over 20 s");
        }
    }
}
