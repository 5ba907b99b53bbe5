//! Two generator runs at once both succeed: the second waits for the
//! per-user Symbolica lock instead of failing on Symbolica's one-instance
//! limit, then finds the stamp current and skips the work (what a second
//! `cargo build` beside a first one does).
//!
//! This is the one test that starts Symbolica (in child processes, one at a
//! time, on the small cart_arm spec).

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn spawn(spec: &Path, out: &Path) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_boxfish-codegen"))
        .arg("--if-stale")
        .arg("--out")
        .arg(out)
        .arg(spec)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the generator starts")
}

#[test]
fn two_runs_at_once_both_succeed() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let spec = root.join("model-spec/specs/cart_arm.toml");
    let out = std::env::temp_dir().join(format!("boxfish-two-runs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();

    // Hold the lock, as a first build would, so both runs must wait.
    let held = boxfish_stamp::lock_symbolica(|_| {}).expect("the lock can be taken");
    let mut children: Vec<_> = (0..2).map(|_| spawn(&spec, &out)).collect();
    let (tx, rx) = mpsc::channel();
    let readers: Vec<_> = children
        .iter_mut()
        .enumerate()
        .map(|(i, c)| {
            let stderr = c.stderr.take().unwrap();
            let tx = tx.clone();
            std::thread::spawn(move || {
                let mut lines = Vec::new();
                for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                    if line.contains("waiting for another Symbolica run") {
                        tx.send(i).unwrap();
                    }
                    lines.push(line);
                }
                lines
            })
        })
        .collect();
    let mut waiting = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(120);
    while waiting.len() < 2 {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(i) => waiting.push(i),
            Err(_) => panic!("the runs did not report waiting for the lock: {waiting:?}"),
        }
    }
    // Both are blocked, not finished, while the lock is held.
    std::thread::sleep(Duration::from_millis(200));
    for c in &mut children {
        assert!(
            c.try_wait().unwrap().is_none(),
            "a run went on without the lock"
        );
    }
    drop(held);

    let mut stderrs = Vec::new();
    for (c, r) in children.into_iter().zip(readers) {
        let status = c.wait_with_output().unwrap().status;
        let lines = r.join().unwrap();
        assert!(status.success(), "a run failed: {}", lines.join("\n"));
        stderrs.push(lines.join("\n"));
    }
    let skipped = stderrs.iter().filter(|s| s.contains("is current")).count();
    assert_eq!(
        skipped, 1,
        "exactly one run should find the other's output current:\n{stderrs:#?}"
    );
    let text = std::fs::read_to_string(spec).unwrap();
    let fingerprint = boxfish_stamp::generator_fingerprint(&root).unwrap();
    let stamp = boxfish_stamp::stamp(&text, fingerprint);
    assert!(boxfish_stamp::has_stamp(&out.join("cart_arm.rs"), &stamp));
    std::fs::remove_dir_all(&out).unwrap();
}
