//! `boxfish optimize` and the closed-loop `heading` scenario from the
//! command line: a killed optimisation resumes, bad input exits 2, the
//! heading run plots its heading and reports its response.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn boxfish() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boxfish"))
}

const OPTIMIZE: [&str; 12] = [
    "optimize",
    "forward",
    "--vary",
    "f=0.8:2",
    "--objective",
    "speed",
    "--budget",
    "12",
    "--duration",
    "40",
    "--jobs",
    "1",
];

fn rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("evaluations.csv"))
        .unwrap_or_default()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

#[test]
fn a_killed_optimisation_resumes_and_finishes_every_evaluation_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("opt");
    let mut child = boxfish()
        .args(OPTIMIZE)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while rows(&out).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no row in 2 min"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("optimize ended ({status}) before it could be killed");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
    let before = rows(&out).len();
    assert!(before < 12, "killed after {before} rows");
    let done = boxfish()
        .args(OPTIMIZE)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&done.stdout);
    assert!(
        done.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&done.stderr)
    );
    assert!(stdout.starts_with("optimize: 12 evaluations"), "{stdout}");
    // The CLI draws the convergence from the optimiser's report.
    for ext in ["png", "svg"] {
        assert!(out.join(format!("convergence.{ext}")).exists(), "{stdout}");
    }
    let reused: usize = stdout
        .split(" reused")
        .next()
        .and_then(|t| t.rsplit(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap();
    assert!(reused >= before, "{stdout}");
    // Every evaluation at most once (a point the swarm proposes twice has
    // one row), none torn.
    let mut evaluations: Vec<usize> = rows(&out)
        .iter()
        .map(|r| r.split(',').next().unwrap().parse().unwrap())
        .collect();
    evaluations.sort();
    let n = evaluations.len();
    evaluations.dedup();
    assert_eq!(evaluations.len(), n, "an evaluation twice");
    assert!(
        n >= 10 && evaluations.iter().all(|&e| e < 12),
        "{evaluations:?}"
    );
    // The best scenario replays with simulate.
    let replay = boxfish()
        .arg("simulate")
        .arg(out.join("best.toml"))
        .args(["--summary", "-"])
        .output()
        .unwrap();
    assert!(replay.status.success());
    let s: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap();
    let speed = s["steady"]["mean_speed"].as_f64().unwrap();
    let best_cost = stdout
        .split("cost ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse::<f64>().ok())
        .unwrap();
    assert!((speed + best_cost).abs() < 1e-6, "{speed} vs {best_cost}");
}

fn input_error(args: &[&str]) -> String {
    let o = boxfish().args(args).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn bad_optimize_input_exits_2_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    let e = input_error(&[
        "optimize",
        "--vary",
        "f=0.5:3",
        "--objective",
        "min:cost_of_transprt",
        "--out",
        o,
    ]);
    assert!(e.contains("did you mean `cost_of_transport`"), "{e}");
    let e = input_error(&[
        "optimize",
        "--vary",
        "f=3:1",
        "--objective",
        "speed",
        "--out",
        o,
    ]);
    assert!(e.contains("low bound"), "{e}");
    let e = input_error(&[
        "optimize",
        "--vary",
        "K_TT=1:3",
        "--objective",
        "speed",
        "--out",
        o,
    ]);
    assert!(e.contains("did you mean `K_T`"), "{e}");
    let e = input_error(&[
        "optimize",
        "--vary",
        "f=1:3",
        "--objective",
        "speed",
        "--constraint",
        "sway=1",
        "--out",
        o,
    ]);
    assert!(e.contains("KEY<=VALUE"), "{e}");
    assert!(!out.exists(), "nothing is written for bad input");
}

#[test]
fn heading_run_plots_its_heading_and_reports_the_response() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("h.csv");
    let o = boxfish()
        .args(["simulate", "heading", "--summary", "-", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &s["control"];
    assert_eq!(c["band_deg"].as_f64(), Some(5.0));
    assert!(c["settling_time_s"].as_f64().is_some(), "{c}");
    assert!(c["overshoot_deg"].as_f64().is_some(), "{c}");
    for ext in ["png", "svg"] {
        assert!(dir.path().join(format!("h.heading.{ext}")).exists());
    }
    // The scenario file beside the CSV replays the closed loop.
    let text = std::fs::read_to_string(dir.path().join("h.scenario.toml")).unwrap();
    assert!(text.contains("[controller]"));
}

#[test]
fn a_bad_controller_table_is_an_input_error_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("c.toml");
    std::fs::write(
        &f,
        "duration = 5\n\n[controller]\nheading = 45\nperiode = 0.1\n",
    )
    .unwrap();
    let e = input_error(&["simulate", f.to_str().unwrap()]);
    assert!(
        e.contains("c.toml:5:") && e.contains("did you mean `period`"),
        "{e}"
    );
}
