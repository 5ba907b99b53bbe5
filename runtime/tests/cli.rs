//! The real `boxfish` binary, one case per test: what it prints, the files it
//! writes (and does not write), and its exit status.

mod support;

use std::path::Path;
use std::process::Output;

use support::cli::{boxfish, stderr};

/// The columns every CSV must start with, in this order (from the CLI's contract).
const REQUIRED: [&str; 28] = [
    "t", "X", "Y", "Z", "phi", "theta", "psi", "Xd", "Yd", "Zd", "phid", "thetad", "psid",
    "theta_L", "theta_R", "theta_T", "alpha_L", "alpha_R", "alpha_T", "F_X", "F_Y", "F_Z", "v_x",
    "v_y", "v_z", "a_x", "a_y", "a_z",
];

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn status(o: &Output) -> i32 {
    o.status.code().expect("exited normally, not by a signal")
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Header and numeric rows of a CSV file; panics on a non-number.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header line")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| {
                    x.parse::<f64>()
                        .unwrap_or_else(|_| panic!("`{x}` is not a number in {l}"))
                })
                .collect::<Vec<f64>>()
        })
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column `{name}`"))
}

/// An input error: status 2, a message on stderr, nothing on stdout.
fn assert_input_error(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(
        status(o),
        2,
        "expected an input error (status 2), stderr:\n{err}"
    );
    assert!(err.starts_with("error: "), "{err}");
    assert!(
        stdout(o).is_empty(),
        "an input error printed to stdout: {}",
        stdout(o)
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn default_run_succeeds_and_prints_a_summary() {
    let d = tmp();
    let o = boxfish(&[], d.path());
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        "boxfish simulate forward",
        "final time           20.000 s",
        "distance",
        "forward speed",
        "peak-to-peak",
        "tail angle of attack",
        "evaluations",
        "wall time",
    ] {
        assert!(
            out.contains(needle),
            "`{needle}` missing from the summary:\n{out}"
        );
    }
    // No file appears without --out / --summary.
    assert!(files_in(d.path()).is_empty(), "{:?}", files_in(d.path()));
}

#[test]
fn csv_header_rows_and_summary_keys() {
    let d = tmp();
    let o = boxfish(
        &[
            "simulate",
            "forward",
            "--duration",
            "2",
            "--out",
            "run.csv",
            "--summary",
            "s.json",
        ],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let (header, rows) = read_csv(&d.path().join("run.csv"));
    assert_eq!(&header[..REQUIRED.len()], REQUIRED.as_slice());
    assert!(header.len() > REQUIRED.len(), "no extra columns");
    assert!(!rows.is_empty());
    for r in &rows {
        assert_eq!(r.len(), header.len());
        assert!(r.iter().all(|v| v.is_finite()), "non-finite value in {r:?}");
    }

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("s.json")).unwrap())
            .expect("valid JSON");
    for key in [
        "t_final",
        "final_state",
        "final_qdd",
        "steps",
        "rejected_steps",
        "evaluations",
        "scenario",
        "force_law",
        "wall_time_s",
        "metrics",
    ] {
        assert!(json.get(key).is_some(), "summary lacks `{key}`");
    }
    assert_eq!(json["scenario"], "forward");
    assert_eq!(json["force_law"], "quasi-steady");
    let state = &json["final_state"];
    let last = rows.last().unwrap();
    for name in [
        "X", "Y", "Z", "phi", "theta", "psi", "Xd", "Yd", "Zd", "phid", "thetad", "psid",
    ] {
        let v = state[name]
            .as_f64()
            .unwrap_or_else(|| panic!("final_state.{name}"));
        let w = last[column(&header, name)];
        // serde_json's default float parser may be 1 ulp off.
        assert!(
            (v - w).abs() <= 1e-15 * w.abs(),
            "final_state.{name} = {v}, last CSV row {w}"
        );
    }
    for fin in ["L", "R", "T"] {
        for f in ["k", "kd", "x", "xd", "zeta"] {
            assert!(
                state[format!("{f}_{fin}")].is_f64(),
                "final_state.{f}_{fin}"
            );
        }
    }
    for name in ["Xdd", "Ydd", "Zdd", "phidd", "thetadd", "psidd"] {
        assert!(json["final_qdd"][name].is_f64(), "final_qdd.{name}");
    }
    assert_eq!(json["t_final"].as_f64(), Some(2.0));
    assert_eq!(last[0], 2.0);
    assert!(json["steps"].as_u64().unwrap() > 0);
    assert!(json["evaluations"].as_u64().unwrap() > json["steps"].as_u64().unwrap());
    let m = &json["metrics"];
    for key in [
        "mean_forward_speed",
        "yaw_peak_to_peak",
        "tail_aoa_min",
        "tail_aoa_max",
    ] {
        assert!(m[key].is_f64(), "metrics.{key}");
    }
    // The tail swings both ways, so its angle of attack changes sign.
    assert!(m["tail_aoa_min"].as_f64().unwrap() < 0.0 && m["tail_aoa_max"].as_f64().unwrap() > 0.0);
    assert!(d.path().join("run.scenario.toml").is_file());
}

#[test]
fn csv_row_count_is_duration_over_interval_plus_one() {
    let d = tmp();
    let o = boxfish(
        &[
            "simulate",
            "--duration",
            "1.5",
            "--set",
            "output_interval=0.05",
            "--out",
            "r.csv",
        ],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let (_, rows) = read_csv(&d.path().join("r.csv"));
    assert_eq!(rows.len(), 31, "1.5 s / 0.05 s + 1 rows");
    for (k, r) in rows.iter().enumerate() {
        assert!(
            (r[0] - k as f64 * 0.05).abs() < 1e-9,
            "row {k} at t = {}",
            r[0]
        );
    }
}

/// The derived columns follow their definitions: F is the sum of the four
/// forces, a = R^T [Xdd, Ydd, Zdd] with R = Rz(psi) Ry(theta) Rx(phi).
#[test]
fn csv_force_and_body_acceleration_columns_follow_their_definitions() {
    let d = tmp();
    let o = boxfish(
        &[
            "simulate",
            "turning",
            "--duration",
            "1",
            "--set",
            "theta0=10",
            "--set",
            "phi0=-15",
            "--out",
            "r.csv",
        ],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let (h, rows) = read_csv(&d.path().join("r.csv"));
    let c = |n: &str| column(&h, n);
    let mut max_a = 0.0f64;
    for r in &rows {
        for axis in ["X", "Y", "Z"] {
            let sum: f64 = ["L", "R", "T", "body"]
                .iter()
                .map(|p| r[c(&format!("F_{p}_{axis}"))])
                .sum();
            assert!((r[c(&format!("F_{axis}"))] - sum).abs() <= 1e-12 * (1.0 + sum.abs()));
        }
        let (phi, theta, psi) = (r[c("phi")], r[c("theta")], r[c("psi")]);
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, phi.cos(), -phi.sin()],
            [0.0, phi.sin(), phi.cos()],
        ];
        let ry = [
            [theta.cos(), 0.0, theta.sin()],
            [0.0, 1.0, 0.0],
            [-theta.sin(), 0.0, theta.cos()],
        ];
        let rz = [
            [psi.cos(), -psi.sin(), 0.0],
            [psi.sin(), psi.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())
            })
        };
        let rot = mul(mul(rz, ry), rx);
        let acc = [r[c("Xdd")], r[c("Ydd")], r[c("Zdd")]];
        let vel = [r[c("Xd")], r[c("Yd")], r[c("Zd")]];
        for (j, axis) in ["x", "y", "z"].iter().enumerate() {
            let a: f64 = (0..3).map(|i| rot[i][j] * acc[i]).sum();
            let v: f64 = (0..3).map(|i| rot[i][j] * vel[i]).sum();
            assert!(
                (r[c(&format!("a_{axis}"))] - a).abs() <= 1e-9 * (1.0 + a.abs()),
                "a_{axis} at t = {}",
                r[0]
            );
            assert!(
                (r[c(&format!("v_{axis}"))] - v).abs() <= 1e-9 * (1.0 + v.abs()),
                "v_{axis} at t = {}",
                r[0]
            );
            max_a = max_a.max(a.abs());
        }
    }
    assert!(max_a > 0.0, "the check saw no acceleration at all");
}

#[test]
fn scenario_file_written_beside_the_csv_reproduces_the_run() {
    let d = tmp();
    let first = boxfish(
        &[
            "simulate",
            "turning",
            "--duration",
            "1",
            "--set",
            "K_T=25",
            "--set",
            "m_b=3.2",
            "--out",
            "a.csv",
        ],
        d.path(),
    );
    assert_eq!(status(&first), 0, "{}", stderr(&first));
    let again = boxfish(&["simulate", "a.scenario.toml", "--out", "b.csv"], d.path());
    assert_eq!(status(&again), 0, "{}", stderr(&again));
    let a = std::fs::read(d.path().join("a.csv")).unwrap();
    let b = std::fs::read(d.path().join("b.csv")).unwrap();
    assert!(
        a == b,
        "rerunning the written scenario file gave a different CSV"
    );
    // And the override really was in force (the default tail amplitude is 20 deg).
    let toml = std::fs::read_to_string(d.path().join("a.scenario.toml")).unwrap();
    assert!(toml.contains("K_T = 25.0"), "{toml}");
}

#[test]
fn a_preset_run_is_recorded_and_reproduced_and_set_after_it_wins() {
    // The reactive preset from rest, with one of its values overridden.
    let d = tmp();
    let first = boxfish(
        &[
            "simulate",
            "forward",
            "--preset",
            "reactive",
            "--set",
            "Xd0=0",
            "--set",
            "Ca_T=0.8",
            "--duration",
            "2",
            "--out",
            "a.csv",
        ],
        d.path(),
    );
    assert_eq!(status(&first), 0, "{}", stderr(&first));
    let toml = std::fs::read_to_string(d.path().join("a.scenario.toml")).unwrap();
    for line in [
        "preset = \"reactive\"",
        "force_law = \"none\"",
        "wake_law = \"lighthill\"",
        "added_mass = 1.0",
        "Ca_T = 0.8",
    ] {
        assert!(toml.contains(line), "`{line}` missing:\n{toml}");
    }
    let again = boxfish(&["simulate", "a.scenario.toml", "--out", "b.csv"], d.path());
    assert_eq!(status(&again), 0, "{}", stderr(&again));
    let a = std::fs::read(d.path().join("a.csv")).unwrap();
    let b = std::fs::read(d.path().join("b.csv")).unwrap();
    assert!(
        a == b,
        "the written scenario does not reproduce the preset run"
    );
    // From rest, the wake force moves the robot forward (the default model
    // would barely move in 2 s).
    let (h, rows) = read_csv(&d.path().join("a.csv"));
    let x = rows.last().unwrap()[column(&h, "X")];
    assert!(x > 0.005, "X = {x}");
}

#[test]
fn an_unknown_preset_suggests_the_nearest() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--preset", "reactiv"], d.path()));
    assert!(
        err.contains("--preset reactiv") && err.contains("did you mean `reactive`"),
        "{err}"
    );
}

#[test]
fn summary_to_stdout_is_json_and_the_human_summary_goes_to_stderr() {
    let d = tmp();
    let o = boxfish(&["simulate", "--duration", "1", "--summary", "-"], d.path());
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&o)).expect("stdout is exactly the JSON summary");
    assert_eq!(json["t_final"].as_f64(), Some(1.0));
    assert!(stderr(&o).contains("forward speed"));
}

#[test]
fn unknown_set_name_suggests_the_nearest() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "K_TT=30"], d.path()));
    assert!(
        err.contains("K_TT") && err.contains("did you mean `K_T`"),
        "{err}"
    );
}

#[test]
fn non_numeric_value_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "K_T=thirty"], d.path()));
    assert!(err.contains("thirty") && err.contains("K_T"), "{err}");
}

#[test]
fn nan_value_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "f_T=NaN"], d.path()));
    assert!(err.contains("f_T") && err.contains("finite"), "{err}");
}

#[test]
fn a_parameter_outside_its_spec_domain_is_an_input_error() {
    // A length is positive unless the spec gives a range.
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "l_T=-0.1"], d.path()));
    assert!(
        err.contains("`l_T`") && err.contains("must be positive"),
        "{err}"
    );
    // The tail joint sits behind the C.M.: the spec's range = [-inf, 0].
    let err = assert_input_error(&boxfish(&["simulate", "--set", "c=0.1"], d.path()));
    assert!(err.contains("`c`") && err.contains("in [-inf, 0]"), "{err}");
    assert!(files_in(d.path()).is_empty());
}

#[test]
fn zero_frequency_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "f=0"], d.path()));
    assert!(err.contains("frequency"), "{err}");
}

#[test]
fn negative_duration_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--duration", "-1"], d.path()));
    assert!(
        err.contains("--duration") && err.contains("positive"),
        "{err}"
    );
}

#[test]
fn zero_rtol_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--rtol", "0"], d.path()));
    assert!(err.contains("rtol") && err.contains("positive"), "{err}");
}

#[test]
fn set_without_equals_sign_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(&["simulate", "--set", "K_T"], d.path()));
    assert!(err.contains("NAME=VALUE"), "{err}");
}

#[test]
fn malformed_scenario_file_names_file_and_line() {
    let d = tmp();
    std::fs::write(
        d.path().join("bad.toml"),
        "base = \"forward\"\n[gait]\nK_T = 30\nf = [1.0,\n",
    )
    .unwrap();
    let err = assert_input_error(&boxfish(&["simulate", "bad.toml"], d.path()));
    assert!(err.contains("bad.toml:4"), "{err}");
}

#[test]
fn unknown_name_in_a_scenario_file_names_file_and_line() {
    let d = tmp();
    std::fs::write(
        d.path().join("typo.toml"),
        "base = \"forward\"\n\n[gait]\nK_TX = 30\n",
    )
    .unwrap();
    let err = assert_input_error(&boxfish(&["simulate", "typo.toml"], d.path()));
    assert!(err.contains("typo.toml:4") && err.contains("K_T"), "{err}");
}

#[test]
fn unreadable_scenario_path_is_an_input_error() {
    let d = tmp();
    // A folder cannot be read as a file, even by root.
    std::fs::create_dir(d.path().join("folder.toml")).unwrap();
    let err = assert_input_error(&boxfish(&["simulate", "folder.toml"], d.path()));
    assert!(
        err.contains("folder.toml") && err.contains("cannot read"),
        "{err}"
    );
    let err = assert_input_error(&boxfish(&["simulate", "no_such_file.toml"], d.path()));
    assert!(err.contains("no_such_file.toml"), "{err}");
}

#[test]
fn output_folder_missing_is_an_input_error_and_writes_nothing() {
    let d = tmp();
    let err = assert_input_error(&boxfish(
        &["simulate", "--out", "missing/run.csv"],
        d.path(),
    ));
    assert!(err.contains("missing"), "{err}");
    let err = assert_input_error(&boxfish(
        &["simulate", "--summary", "missing/s.json"],
        d.path(),
    ));
    assert!(err.contains("missing"), "{err}");
    assert!(
        files_in(d.path()).is_empty(),
        "files were created: {:?}",
        files_in(d.path())
    );
}

#[test]
fn numerical_failure_keeps_partial_samples_and_exits_1() {
    let d = tmp();
    let o = boxfish(
        &[
            "simulate",
            "turning",
            "--set",
            "force_law=paper",
            "--out",
            "run.csv",
            "--summary",
            "s.json",
        ],
        d.path(),
    );
    let err = stderr(&o);
    assert_eq!(status(&o), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // "the simulation failed at t = 0.26 s: ..." (docs/model.md 9: within the first second).
    let after = err
        .split("failed at t = ")
        .nth(1)
        .unwrap_or_else(|| panic!("no failure time in: {err}"));
    let t: f64 = after
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .expect("a time");
    assert!(t > 0.0 && t < 1.0, "failed at t = {t}");
    assert!(err.contains("likely cause"), "{err}");
    assert!(err.contains("run.partial.csv"), "{err}");
    let partial = d.path().join("run.partial.csv");
    assert!(partial.is_file());
    assert!(
        !d.path().join("run.csv").exists(),
        "the requested CSV must not exist after a failure"
    );
    assert!(
        !d.path().join("s.json").exists(),
        "no summary after a failure"
    );
    let (header, rows) = read_csv(&partial);
    assert_eq!(&header[..REQUIRED.len()], REQUIRED.as_slice());
    assert!(!rows.is_empty());
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    let last_t = rows.last().unwrap()[0];
    assert!(
        last_t <= t,
        "partial samples run to {last_t} s, past the failure at {t} s"
    );
}

#[test]
fn verify_passes() {
    let d = tmp();
    let o = boxfish(&["verify", "--samples", "20"], d.path());
    let out = stdout(&o);
    assert_eq!(status(&o), 0, "{out}\n{}", stderr(&o));
    for term in [
        "M (mass matrix) (added_mass on)",
        "rhs = forcing + Q (fin_law = quasi-steady, wake_law = none, added_mass off)",
        "Q (fin_law = paper, wake_law = lighthill, added_mass on)",
        "alpha_T paper",
        "F_T quasi-steady",
        "F_wake_T lighthill",
        "hand: Q quasi-steady, wake none",
        "hand: wake forces lighthill",
        "hand: alpha_T paper",
        "F_link3 quasi-steady",
        "F_cart linear-damping",
    ] {
        assert!(
            out.contains(term),
            "`{term}` missing from the table:\n{out}"
        );
    }
    // The per-model summary names every model.
    for model in boxfish_generated::MODEL_NAMES {
        assert!(
            out.lines()
                .any(|l| l.starts_with(model) && l.contains(" ok ")),
            "{model}: {out}"
        );
    }
    assert!(out.contains("PASS") && !out.contains("FAIL"), "{out}");
}

#[test]
fn verify_one_model() {
    let d = tmp();
    let o = boxfish(
        &["verify", "--samples", "3", "--model", "cart_arm"],
        d.path(),
    );
    let out = stdout(&o);
    assert_eq!(status(&o), 0, "{out}\n{}", stderr(&o));
    assert!(out.contains("F_cart linear-damping"), "{out}");
    assert!(
        !out.lines()
            .any(|l| l.starts_with("boxfish") || l.starts_with("carangiform")),
        "{out}"
    );
    assert!(out.contains("of 1 model(s)"), "{out}");
    let err = assert_input_error(&boxfish(
        &["verify", "--samples", "3", "--model", "cart_armm"],
        d.path(),
    ));
    assert!(err.contains("did you mean `cart_arm`"), "{err}");
}

#[test]
fn verify_rejects_zero_samples() {
    let d = tmp();
    assert_input_error(&boxfish(&["verify", "--samples", "0"], d.path()));
}

#[test]
fn equations_latex_prints_the_mass_matrix() {
    let d = tmp();
    let o = boxfish(&["equations", "--format", "latex"], d.path());
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("M_{1,1}"));
    let o = boxfish(
        &["equations", "--format", "rust", "--model", "cart_arm"],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).contains("pub fn mass_matrix"));
}

#[test]
fn simulate_help_lists_every_settable_name_and_the_units() {
    let d = tmp();
    let o = boxfish(&["simulate", "--help"], d.path());
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let help = stdout(&o);
    let robot = boxfish::robot::Robot::new(boxfish::catalog::DEFAULT_ROBOT).unwrap();
    for name in boxfish::scenario::settable_names_of(&robot) {
        assert!(
            help.lines()
                .any(|l| l.split_whitespace().next() == Some(name.as_str())),
            "`{name}` is not listed in `simulate --help`"
        );
    }
    for needle in [
        "deg/s",
        "degrees",
        "quasi-steady",
        "paper",
        "scenario.toml",
        "partial.csv",
    ] {
        assert!(help.contains(needle), "`{needle}` missing from the help");
    }
}

#[test]
fn malformed_sweep_grid_is_an_input_error() {
    let d = tmp();
    let err = assert_input_error(&boxfish(
        &["sweep", "--grid", "no-equals-sign", "--out", "s.csv"],
        d.path(),
    ));
    assert!(err.contains("--grid"), "{err}");
    assert!(files_in(d.path()).is_empty());
}

#[test]
fn unknown_sweep_name_is_an_input_error_that_suggests_the_nearest() {
    let d = tmp();
    let err = assert_input_error(&boxfish(
        &["sweep", "--grid", "K_TT=10,20", "--out", "s.csv"],
        d.path(),
    ));
    assert!(err.contains("did you mean `K_T`"), "{err}");
    assert!(files_in(d.path()).is_empty());
}

#[test]
fn sweep_writes_one_row_per_grid_point() {
    let d = tmp();
    let o = boxfish(
        &[
            "sweep",
            "--set",
            "duration=2",
            "--grid",
            "f=1,2",
            "--grid",
            "K_T=10,20",
            "--out",
            "s.csv",
            "--jobs",
            "2",
        ],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    let text = std::fs::read_to_string(d.path().join("s.csv")).unwrap();
    assert_eq!(text.lines().count(), 1 + 4, "{text}");
    assert!(stdout(&o).contains("4 grid points"), "{}", stdout(&o));
}

#[test]
fn unknown_subcommand_and_flag_are_usage_errors() {
    let d = tmp();
    let o = boxfish(&["simulat"], d.path());
    assert_eq!(status(&o), 2);
    let o = boxfish(&["simulate", "--no-such-flag"], d.path());
    assert_eq!(status(&o), 2);
}

#[test]
fn a_robot_without_fins_reports_no_angle_of_attack() {
    // The imported arm applies no force law, so no fin observes an angle of
    // attack: the summary says none (null), not 0.
    let d = tmp();
    let o = boxfish(
        &[
            "simulate",
            "forward",
            "--model",
            "panda",
            "--duration",
            "1",
            "--summary",
            "s.json",
        ],
        d.path(),
    );
    assert_eq!(status(&o), 0, "{}", stderr(&o));
    assert!(!stdout(&o).contains("angle of attack"), "{}", stdout(&o));
    let text = std::fs::read_to_string(d.path().join("s.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let m = &json["metrics"];
    assert!(m["mean_forward_speed"].is_f64(), "{m}");
    assert!(
        m["tail_aoa_min"].is_null() && m["tail_aoa_max"].is_null(),
        "{m}"
    );
}
