//! A sweep really killed (SIGKILL, and SIGINT from a terminal's Ctrl-C) and
//! then rerun with the same command ends with every grid point exactly once
//! and no torn row.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// More points than one batch on lanes takes (32 where the CPU has eight
/// lanes), so that the sweep writes rows before its end.
const GRID: [&str; 4] = ["--grid", "f=0.5:3:0.25", "--grid", "K_T=10,15,20,25"];
/// 11 frequencies x 4 amplitudes.
const POINTS: usize = 44;

fn sweep(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_boxfish"));
    c.arg("sweep")
        .arg("forward")
        .args(GRID)
        .args(["--duration", "30", "--jobs", "1", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

fn data_rows(out: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(out).unwrap_or_default();
    text.lines().skip(1).map(str::to_string).collect()
}

/// Wait until the sweep has written at least one row, then stop it with `signal`.
fn interrupt_after_first_row(mut child: Child, out: &Path, signal: &str) -> usize {
    let start = Instant::now();
    while data_rows(out).is_empty() {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the sweep wrote no row within 2 minutes"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep ended ({status}) before it could be interrupted");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let status = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("the kill command exists");
    assert!(status.success());
    let status = child.wait().unwrap();
    assert!(!status.success(), "the interrupted sweep reported success");
    data_rows(out).len()
}

fn check_complete(out: &Path) {
    let rows = data_rows(out);
    let header = std::fs::read_to_string(out)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    let columns = header.split(',').count();
    let mut seen: BTreeMap<(String, String), usize> = BTreeMap::new();
    for r in &rows {
        let cells: Vec<&str> = r.split(',').collect();
        // An error message may hold commas inside quotes; ok rows have none.
        assert!(cells.len() >= columns, "torn row: {r:?}");
        *seen
            .entry((cells[0].to_string(), cells[1].to_string()))
            .or_default() += 1;
    }
    assert_eq!(seen.len(), POINTS, "grid points present: {seen:?}");
    assert!(
        seen.values().all(|&n| n == 1),
        "a grid point appears twice: {seen:?}"
    );
}

fn killed_then_rerun(signal: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let child = sweep(&out).spawn().unwrap();
    let before = interrupt_after_first_row(child, &out, signal);
    assert!(
        before < POINTS,
        "the sweep finished before it was interrupted"
    );
    let status = sweep(&out).status().unwrap();
    assert!(status.success(), "the rerun failed: {status}");
    check_complete(&out);
    // A third run has nothing left to do and changes nothing.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(sweep(&out).status().unwrap().success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
}

#[test]
fn sweep_killed_with_sigkill_then_rerun_has_every_row_once() {
    killed_then_rerun("-KILL");
}

#[test]
fn sweep_interrupted_with_sigint_then_rerun_has_every_row_once() {
    killed_then_rerun("-INT");
}
