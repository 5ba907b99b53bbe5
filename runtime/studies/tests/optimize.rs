//! `boxfish optimize` as a library: the swarm finds the better gait, a rerun
//! reuses the rows, constraints and failures are penalised, unknown keys
//! are errors naming the available ones.

use boxfish_studies::catalog;
use boxfish_studies::optimize::{self, OptimizeArgs, PENALTY};
use boxfish_studies::{Silent, sweep};

fn args(dir: &std::path::Path, vary: &[&str], objective: &str, budget: usize) -> OptimizeArgs {
    let mut base = catalog::default_builtin("forward").unwrap();
    base.set("duration", "60").unwrap();
    OptimizeArgs {
        base,
        vary: vary
            .iter()
            .map(|v| optimize::parse_vary(v).unwrap())
            .collect(),
        objective: optimize::parse_objective(objective).unwrap(),
        constraints: Vec::new(),
        budget,
        jobs: 2,
        seed: 7,
        out: dir.to_path_buf(),
    }
}

fn rows(dir: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(dir.join("evaluations.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(sweep::split_csv_line)
        .collect()
}

#[test]
fn finds_the_faster_frequency_and_a_rerun_reuses_every_row() {
    let tmp = tempfile::tempdir().unwrap();
    let a = args(tmp.path(), &["f=0.5:2"], "speed", 12);
    let r = optimize::run_optimize(&a, &Silent).unwrap();
    assert_eq!((r.particles, r.generations, r.evaluations), (6, 2, 12));
    assert_eq!(r.reused, 0);
    let (best, cost, _) = r.best.clone().expect("a feasible point");
    assert!((0.5..=2.0).contains(&best[0]), "{best:?}");
    // Speed grows with the frequency here: the best is high in the box and
    // beats the 1 Hz gait.
    let mut one = a.base.clone();
    one.set("f", "1").unwrap();
    let at_1hz = boxfish_studies::run::simulate_scenario(&one)
        .unwrap()
        .summary
        .steady
        .unwrap()
        .mean_speed;
    assert!(best[0] > 1.4, "{best:?}");
    assert!(-cost > at_1hz, "best {} m/s vs {at_1hz} m/s at 1 Hz", -cost);
    assert_eq!(rows(tmp.path()).len(), 12 - r.repeated);

    // The best scenario replays to the same speed.
    let path = r.best_scenario.clone().unwrap();
    let sc = boxfish_studies::load::scenario(Some(path.to_str().unwrap()), None).unwrap();
    let replay = boxfish_studies::run::simulate_scenario(&sc).unwrap();
    assert_eq!(replay.summary.steady.unwrap().mean_speed, -cost);
    assert_eq!(r.costs.len(), r.evaluations);
    assert!(r.costs.contains(&cost));

    // A rerun runs nothing and finds the same best.
    let before = std::fs::read_to_string(tmp.path().join("evaluations.csv")).unwrap();
    let again = optimize::run_optimize(&a, &Silent).unwrap();
    assert_eq!(again.reused, 12);
    assert_eq!(again.repeated, 0);
    assert_eq!(again.best, r.best);
    let after = std::fs::read_to_string(tmp.path().join("evaluations.csv")).unwrap();
    assert_eq!(before, after);

    // A torn last row (a killed run) is dropped and that evaluation rerun.
    let cut = before.trim_end().rfind('\n').unwrap() + 10;
    std::fs::write(tmp.path().join("evaluations.csv"), &before[..cut]).unwrap();
    let resumed = optimize::run_optimize(&a, &Silent).unwrap();
    assert_eq!(resumed.reused + resumed.repeated, 11);
    assert_eq!(resumed.best, r.best);
    assert_eq!(rows(tmp.path()).len(), 12 - r.repeated);

    // Another objective in the same folder is refused.
    let other = args(tmp.path(), &["f=0.5:2"], "min:sway", 12);
    let e = optimize::run_optimize(&other, &Silent).unwrap_err();
    assert!(e.contains("another optimisation"), "{e}");
}

#[test]
fn constraints_and_failures_are_penalised_points() {
    let tmp = tempfile::tempdir().unwrap();
    // f below 0 is an invalid value: a failed run, never a crash.
    let mut a = args(tmp.path(), &["f=-0.5:2.5"], "speed", 18);
    a.base.set("duration", "80").unwrap();
    a.constraints = vec![optimize::parse_constraint("mean_speed<=0.12").unwrap()];
    let r = optimize::run_optimize(&a, &Silent).unwrap();
    let rows = rows(tmp.path());
    let verdict = |r: &Vec<String>| r[4].clone();
    assert!(rows.iter().any(|r| verdict(r) == "failed"), "{rows:?}");
    assert!(r.failed > 0);
    for row in &rows {
        let cost: f64 = row[3].parse().unwrap();
        let f: f64 = row[2].parse().unwrap();
        match verdict(row).as_str() {
            "failed" => assert!(f <= 0.0 && cost > PENALTY, "{row:?}"),
            "infeasible" => assert!(row[5].parse::<f64>().unwrap() > 0.12 && cost > PENALTY),
            "feasible" => assert!(-cost <= 0.12 && cost < PENALTY),
            "unsettled" => assert!(cost > PENALTY),
            v => panic!("verdict {v}"),
        }
    }
    let (best, cost, _) = r
        .best
        .unwrap_or_else(|| panic!("no feasible point: {rows:?}"));
    assert!(best[0] > 0.0 && -cost <= 0.12, "{best:?} {cost}");
    assert!(rows.iter().any(|r| verdict(r) == "infeasible"), "{rows:?}");
}

#[test]
fn unknown_keys_name_the_available_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let known = optimize::available_keys();
    for k in ["cost_of_transport", "mean_power", "peak_torque"] {
        assert!(known.iter().any(|x| x == k), "{k} in {known:?}");
    }
    let a = args(tmp.path(), &["f=0.5:2"], "min:cost_of_transprt", 12);
    let e = optimize::run_optimize(&a, &Silent).unwrap_err();
    assert!(e.contains("did you mean `cost_of_transport`"), "{e}");
    let mut a = args(tmp.path(), &["f=0.5:2"], "speed", 12);
    a.constraints = vec![optimize::parse_constraint("mean_sped<=1").unwrap()];
    let e = optimize::run_optimize(&a, &Silent).unwrap_err();
    assert!(e.contains("did you mean `mean_speed`"), "{e}");
    let a = args(tmp.path(), &["K_TT=1:2"], "speed", 12);
    let e = optimize::run_optimize(&a, &Silent).unwrap_err();
    assert!(e.contains("did you mean `K_T`"), "{e}");
    assert!(!tmp.path().join("evaluations.csv").exists());
}

#[test]
fn cost_of_transport_is_an_objective_and_power_and_torque_are_constraints() {
    let tmp = tempfile::tempdir().unwrap();
    let mut a = args(tmp.path(), &["f=0.5:2"], "cost-of-transport", 6);
    a.constraints = vec![
        optimize::parse_constraint("peak_torque<=1").unwrap(),
        optimize::parse_constraint("mean_power<=1").unwrap(),
    ];
    let r = optimize::run_optimize(&a, &Silent).unwrap();
    let (best, cost, _) = r.best.clone().expect("a feasible point");
    // The cost is the best point's cost of transport, as its replay measures it.
    let mut sc = a.base.clone();
    sc.set("f", &format!("{}", best[0])).unwrap();
    let steady = boxfish_studies::run::simulate_scenario(&sc)
        .unwrap()
        .summary
        .steady
        .unwrap();
    let cot = steady.cost_of_transport.unwrap();
    assert!(cot > 0.0 && steady.mean_power > 0.0 && steady.peak_torque > 0.0);
    assert!(
        (cost - cot).abs() <= 1e-6 * cot,
        "cost {cost} vs replayed CoT {cot}"
    );

    // A power limit no gait meets leaves no feasible point.
    let tmp = tempfile::tempdir().unwrap();
    let mut a = args(tmp.path(), &["f=0.5:2"], "cost-of-transport", 6);
    a.constraints = vec![optimize::parse_constraint("mean_power<=1e-9").unwrap()];
    let r = optimize::run_optimize(&a, &Silent).unwrap();
    assert!(r.best.is_none(), "{:?}", r.best);
    let tmp = tempfile::tempdir().unwrap();
    let mut a = args(tmp.path(), &["f=0.5:2"], "speed", 6);
    a.constraints = vec![optimize::parse_constraint("peak_torque<=1e-9").unwrap()];
    let r = optimize::run_optimize(&a, &Silent).unwrap();
    assert!(r.best.is_none(), "{:?}", r.best);
}
