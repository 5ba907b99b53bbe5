//! Parameter sweeps end to end: grid parsing, the CSV they write, resuming,
//! torn rows, shards and failing runs. Runs are short (3 s of simulated time).

use boxfish::catalog;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use boxfish::scenario::Scenario;
use boxfish::sweep::{SweepArgs, SweepReport, parse_grid, run_sweep, split_csv_line};

/// A fresh, empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "boxfish-sweep-test-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn base(name: &str) -> Scenario {
    let mut sc = catalog::default_builtin(name).unwrap();
    sc.set("duration", "3").unwrap();
    sc
}

fn args(base: Scenario, grid: &[&str], out: &Path) -> SweepArgs {
    SweepArgs {
        base,
        grid: grid.iter().map(|g| parse_grid(g).unwrap()).collect(),
        out: out.to_path_buf(),
        jobs: 2,
        shard: None,
        lanes: false,
    }
}

/// The columns after the grid's, as docs/sweeps.md names them (written
/// here by hand: a column the table loses or renames fails this test).
const METRIC_COLUMNS: [&str; 15] = [
    "mean_speed_m_s",
    "mean_speed_bl_s",
    "yaw_p2p_deg",
    "sway_m",
    "turning_radius_m",
    "aoa_min_deg",
    "aoa_max_deg",
    "mean_thrust_n",
    "steady_from_s",
    "mean_power_w",
    "peak_torque_nm",
    "cost_of_transport",
    "status",
    "error",
    "wall_s",
];

/// The data rows of a sweep file, as fields (the header checked and dropped).
fn rows(path: &Path, n_axes: usize) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.ends_with('\n'), "the file ends with a whole line");
    let mut lines = text.lines();
    let header = split_csv_line(lines.next().unwrap());
    assert_eq!(header.len(), n_axes + METRIC_COLUMNS.len());
    assert_eq!(&header[n_axes..], METRIC_COLUMNS);
    lines
        .map(|l| {
            let f = split_csv_line(l);
            assert_eq!(f.len(), header.len(), "row `{l}`");
            f
        })
        .collect()
}

fn column(name: &str) -> usize {
    METRIC_COLUMNS.iter().position(|c| *c == name).unwrap()
}

fn keys(rows: &[Vec<String>], n_axes: usize) -> BTreeSet<Vec<String>> {
    rows.iter().map(|r| r[..n_axes].to_vec()).collect()
}

#[test]
fn parse_grid_ranges_and_lists() {
    let (n, v) = parse_grid("f=0.5:3:0.5").unwrap();
    assert_eq!(n, "f");
    assert_eq!(v, ["0.5", "1.0", "1.5", "2.0", "2.5", "3.0"]);
    // Float steps: 0.1 * 3 is 0.30000000000000004, the stop is still in.
    assert_eq!(
        parse_grid("f=0.1:0.3:0.1").unwrap().1,
        ["0.1", "0.2", "0.3"]
    );
    assert_eq!(parse_grid("K_T=10:30:10").unwrap().1, ["10", "20", "30"]);
    // A stop between steps is not overshot.
    assert_eq!(parse_grid("K_T=10:35:10").unwrap().1, ["10", "20", "30"]);
    assert_eq!(
        parse_grid("X0=-0.2:0.2:0.1").unwrap().1,
        ["-0.2", "-0.1", "0.0", "0.1", "0.2"]
    );
    assert_eq!(
        parse_grid("rtol=1e-3:3e-3:1e-3").unwrap().1,
        ["0.001", "0.002", "0.003"]
    );
    assert_eq!(parse_grid("f=2:2:1").unwrap().1, ["2"]);
    assert_eq!(
        parse_grid(" K_T = 10, 20 ,30").unwrap(),
        (
            "K_T".to_string(),
            vec!["10".into(), "20".into(), "30".into()]
        )
    );
    assert_eq!(
        parse_grid("force_law=paper,quasi-steady").unwrap().1,
        ["paper", "quasi-steady"]
    );
    assert_eq!(parse_grid("f=1.5").unwrap().1, ["1.5"]);

    for bad in [
        "f",
        "=1,2",
        "f=",
        "f=1,,2",
        "f=1,",
        "f=1,1",
        "f=1:2",
        "f=1:2:3:4",
        "f=a:2:1",
        "f=1:2:0",
        "f=1:2:-0.5",
        "f=3:1:0.5",
        "f=1:inf:1",
        "f=0:1e9:1e-9",
        "f=1:2:1e-15",
        "f name=1",
    ] {
        assert!(parse_grid(bad).is_err(), "`{bad}` should be refused");
    }
    let e = parse_grid("f=1:2:0").unwrap_err();
    assert!(e.contains("step must be positive"), "{e}");
}

#[test]
fn small_sweep_writes_every_row_and_a_rerun_skips_them() {
    let dir = scratch("rerun");
    let out = dir.join("nested/s.csv");
    let a = args(base("forward"), &["f=1,2", "K_T=10,20"], &out);
    let r = run_sweep(&a, &boxfish::Silent).unwrap();
    assert_eq!(
        r,
        SweepReport {
            total: 4,
            skipped: 0,
            ran: 4,
            failed: 0,
            unsettled: 4,
        }
    );
    let got = rows(&out, 2);
    assert_eq!(got.len(), 4);
    let all: BTreeSet<Vec<String>> = [["1", "10"], ["1", "20"], ["2", "10"], ["2", "20"]]
        .iter()
        .map(|p| p.iter().map(|s| s.to_string()).collect())
        .collect();
    assert_eq!(keys(&got, 2), all);
    let speed = |f: &str, k: &str| -> f64 {
        let r = got.iter().find(|r| r[0] == f && r[1] == k).unwrap();
        assert_eq!(r[2 + column("status")], "ok");
        assert_eq!(r[2 + column("error")], "");
        // 3 s is far too short to settle: flagged, not hidden.
        assert_eq!(r[2 + column("steady_from_s")], "");
        assert_eq!(r[2 + column("turning_radius_m")], "");
        r[2 + column("mean_speed_m_s")].parse().unwrap()
    };
    // Faster with a larger amplitude at either frequency (the run starts
    // at 0.1 m/s and K_T = 10 deg cannot hold that).
    assert!(speed("1", "20") > speed("1", "10"));
    assert!(speed("2", "20") > speed("2", "10"));
    let before = std::fs::read(&out).unwrap();

    let r = run_sweep(&a, &boxfish::Silent).unwrap();
    assert_eq!((r.total, r.skipped, r.ran), (4, 4, 0));
    assert_eq!(
        std::fs::read(&out).unwrap(),
        before,
        "a rerun leaves the file alone"
    );
}

#[test]
fn a_torn_last_line_is_dropped_and_its_run_redone() {
    let dir = scratch("torn");
    let out = dir.join("s.csv");
    let a = args(base("forward"), &["f=1,2", "K_T=10,20"], &out);
    run_sweep(&a, &boxfish::Silent).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    // Cut the last row in half, as a SIGKILL during its write could.
    let last_start = text[..text.len() - 1].rfind('\n').unwrap() + 1;
    let torn_key = split_csv_line(&text[last_start..text.len() - 1])[..2].to_vec();
    let cut = last_start + (text.len() - last_start) / 2;
    std::fs::write(&out, &text[..cut]).unwrap();

    let r = run_sweep(&a, &boxfish::Silent).unwrap();
    assert_eq!((r.skipped, r.ran, r.failed), (3, 1, 0));
    let got = rows(&out, 2);
    assert_eq!(got.len(), 4);
    assert_eq!(keys(&got, 2).len(), 4);
    assert!(keys(&got, 2).contains(&torn_key));

    // Garbage after the last whole line goes too, and nothing reruns.
    let mut text = std::fs::read_to_string(&out).unwrap();
    text.push_str("2,2");
    std::fs::write(&out, &text).unwrap();
    let r = run_sweep(&a, &boxfish::Silent).unwrap();
    assert_eq!((r.skipped, r.ran), (4, 0));
    assert_eq!(rows(&out, 2).len(), 4);

    // A torn header alone is rewritten.
    let header = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    std::fs::write(&out, &header[..10]).unwrap();
    let r = run_sweep(&a, &boxfish::Silent).unwrap();
    assert_eq!((r.skipped, r.ran), (0, 4));
    assert_eq!(rows(&out, 2).len(), 4);
}

#[test]
fn another_header_is_refused_and_the_file_kept() {
    let dir = scratch("header");
    let out = dir.join("s.csv");
    run_sweep(
        &args(base("forward"), &["f=1", "K_T=10"], &out),
        &boxfish::Silent,
    )
    .unwrap();
    let before = std::fs::read(&out).unwrap();
    // Same names, other order: another table.
    let e = run_sweep(
        &args(base("forward"), &["K_T=10", "f=1"], &out),
        &boxfish::Silent,
    )
    .unwrap_err();
    assert!(e.contains("another header"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), before);
    // Not a sweep file at all.
    let other = dir.join("notes.txt");
    std::fs::write(&other, "some notes").unwrap();
    assert!(run_sweep(&args(base("forward"), &["f=1"], &other), &boxfish::Silent).is_err());
    assert_eq!(std::fs::read_to_string(&other).unwrap(), "some notes");
}

#[test]
fn shards_are_disjoint_and_together_cover_the_grid() {
    let dir = scratch("shards");
    let grid = ["f=1:3:1", "K_T=10,20"];
    let full = dir.join("full.csv");
    run_sweep(&args(base("forward"), &grid, &full), &boxfish::Silent).unwrap();
    let mut parts = Vec::new();
    for i in 1..=2 {
        let out = dir.join(format!("shard{i}.csv"));
        let mut a = args(base("forward"), &grid, &out);
        a.shard = Some((i, 2));
        let r = run_sweep(&a, &boxfish::Silent).unwrap();
        assert_eq!((r.total, r.ran), (3, 3));
        parts.push(out);
    }
    let (k1, k2) = (keys(&rows(&parts[0], 2), 2), keys(&rows(&parts[1], 2), 2));
    assert!(k1.is_disjoint(&k2));
    let union: BTreeSet<_> = k1.union(&k2).cloned().collect();
    let all = keys(&rows(&full, 2), 2);
    assert_eq!(all.len(), 6);
    assert_eq!(union, all);
    // The documented concatenation (`tail -n +2` of the later shards) is
    // one table with a single header, and the same runs give the same numbers.
    let mut joined = std::fs::read_to_string(&parts[0]).unwrap();
    joined.extend(
        std::fs::read_to_string(&parts[1])
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| format!("{l}\n")),
    );
    let cat = dir.join("cat.csv");
    std::fs::write(&cat, joined).unwrap();
    let speeds = |p: &Path| -> BTreeSet<(String, String, String)> {
        rows(p, 2)
            .into_iter()
            .map(|r| (r[0].clone(), r[1].clone(), r[2].clone()))
            .collect()
    };
    assert_eq!(speeds(&cat), speeds(&full));

    for bad in [(0, 2), (3, 2), (1, 0)] {
        let mut a = args(base("forward"), &grid, &dir.join("bad.csv"));
        a.shard = Some(bad);
        assert!(run_sweep(&a, &boxfish::Silent).is_err(), "shard {bad:?}");
    }
}

#[test]
fn failing_runs_are_recorded_and_the_others_still_run() {
    let dir = scratch("failing");
    let out = dir.join("s.csv");
    // The paper's law blows up on the turning gait within the first second.
    let r = run_sweep(
        &args(base("turning"), &["force_law=quasi-steady,paper"], &out),
        &boxfish::Silent,
    )
    .unwrap();
    assert_eq!((r.ran, r.failed), (2, 1));
    let got = rows(&out, 1);
    let row = |law: &str| got.iter().find(|r| r[0] == law).unwrap().clone();
    let paper = row("paper");
    assert_eq!(paper[1 + column("status")], "failed");
    let msg = &paper[1 + column("error")];
    assert!(msg.contains("failed at t ="), "{msg}");
    assert!(!msg.contains('\n'));
    assert_eq!(paper[1 + column("mean_speed_m_s")], "");
    let qs = row("quasi-steady");
    assert_eq!(qs[1 + column("status")], "ok");
    assert!(qs[1 + column("mean_speed_m_s")].parse::<f64>().unwrap() > 0.0);
    // The error column is quoted in the file itself.
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.lines().any(
            |l| l.starts_with("paper,") && l.contains(",failed,\"the simulation failed at t =")
        )
    );

    // An invalid value is a failed run too, not a failed sweep.
    let out = dir.join("f0.csv");
    let r = run_sweep(&args(base("forward"), &["f=0,1"], &out), &boxfish::Silent).unwrap();
    assert_eq!((r.ran, r.failed), (2, 1));
    let got = rows(&out, 1);
    let zero = got.iter().find(|r| r[0] == "0").unwrap();
    assert_eq!(zero[1 + column("status")], "failed");
    assert!(
        zero[1 + column("error")].contains("must be positive"),
        "{zero:?}"
    );
}

#[test]
fn unknown_or_repeated_names_stop_the_sweep_before_it_runs() {
    let dir = scratch("names");
    let out = dir.join("s.csv");
    let e = run_sweep(
        &args(base("forward"), &["K_t=10,20"], &out),
        &boxfish::Silent,
    )
    .unwrap_err();
    assert!(e.contains("K_t") && e.contains("K_T"), "{e}");
    assert!(
        run_sweep(
            &args(base("forward"), &["f=1", "f=2"], &out),
            &boxfish::Silent
        )
        .is_err()
    );
    let mut a = args(base("forward"), &["f=1"], &out);
    a.grid.clear();
    assert!(run_sweep(&a, &boxfish::Silent).is_err());
    assert!(!out.exists(), "nothing was written");
}

/// Three shards of one 2 x 3 grid, run into `dir`.
fn three_shards(dir: &Path) -> Vec<PathBuf> {
    let grid = ["f=1,2", "K_T=10,20,30"];
    (1..=3)
        .map(|i| {
            let out = dir.join(format!("shard-{i}.csv"));
            let mut a = args(base("forward"), &grid, &out);
            a.shard = Some((i, 3));
            run_sweep(&a, &boxfish::Silent).unwrap();
            out
        })
        .collect()
}

#[test]
fn merge_joins_shards_with_every_point_once_in_grid_order() {
    use boxfish::sweep::merge;
    let dir = scratch("merge");
    let shards = three_shards(&dir);
    let all = dir.join("all.csv");
    let r = merge(&shards, &all).unwrap();
    assert_eq!((r.shards, r.rows), (3, 6));
    let rows = rows(&all, 2);
    let points: Vec<(String, String)> = rows.iter().map(|r| (r[0].clone(), r[1].clone())).collect();
    let expected: Vec<(String, String)> = ["1", "2"]
        .iter()
        .flat_map(|f| ["10", "20", "30"].map(|k| (f.to_string(), k.to_string())))
        .collect();
    assert_eq!(points, expected, "every point once, in grid order");
    // Each merged row is its shard's row, byte for byte.
    let merged = std::fs::read_to_string(&all).unwrap();
    for s in &shards {
        for line in std::fs::read_to_string(s).unwrap().lines().skip(1) {
            assert!(merged.lines().any(|l| l == line), "{line} lost");
        }
    }
    // The merged file is a whole sweep: rerunning it without shards skips all.
    let again = run_sweep(
        &args(base("forward"), &["f=1,2", "K_T=10,20,30"], &all),
        &boxfish::Silent,
    )
    .unwrap();
    assert_eq!((again.skipped, again.ran), (6, 0));
}

#[test]
fn merge_refuses_a_shard_of_another_grid() {
    use boxfish::sweep::merge;
    let dir = scratch("merge-other");
    let mut shards = three_shards(&dir);
    let other_dir = scratch("merge-other-grid");
    let other = other_dir.join("shard-3.csv");
    let mut a = args(base("forward"), &["f=1,3", "K_T=10,20,30"], &other);
    a.shard = Some((3, 3));
    run_sweep(&a, &boxfish::Silent).unwrap();
    shards[2] = other;
    let e = merge(&shards, &dir.join("all.csv")).unwrap_err();
    assert!(e.contains("another sweep"), "{e}");
    assert!(!dir.join("all.csv").exists(), "nothing written on an error");
    // Another base scenario (duration) is another sweep too.
    let mut b = args(
        base("forward"),
        &["f=1,2", "K_T=10,20,30"],
        &other_dir.join("d.csv"),
    );
    b.base.set("duration", "2").unwrap();
    b.shard = Some((3, 3));
    run_sweep(&b, &boxfish::Silent).unwrap();
    shards[2] = other_dir.join("d.csv");
    assert!(
        merge(&shards, &dir.join("all.csv"))
            .unwrap_err()
            .contains("another sweep")
    );
}

#[test]
fn merge_refuses_a_duplicated_row_and_a_missing_one() {
    use boxfish::sweep::merge;
    let dir = scratch("merge-dup");
    let shards = three_shards(&dir);
    let text = std::fs::read_to_string(&shards[0]).unwrap();
    let row = text.lines().nth(1).unwrap().to_string();
    std::fs::write(&shards[0], format!("{text}{row}\n")).unwrap();
    let e = merge(&shards, &dir.join("all.csv")).unwrap_err();
    assert!(e.contains("again in") && e.contains("shard-1.csv"), "{e}");
    // Without that row at all, the point has none.
    let without: String = text
        .lines()
        .filter(|l| *l != row)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&shards[0], without).unwrap();
    let e = merge(&shards, &dir.join("all.csv")).unwrap_err();
    assert!(e.contains("has no row"), "{e}");
    // A shard missing altogether.
    let e = merge(&shards[..2], &dir.join("all.csv")).unwrap_err();
    assert!(e.contains("shard 3/3 is missing"), "{e}");
}

#[test]
fn merge_refuses_a_torn_last_line() {
    use boxfish::sweep::merge;
    let dir = scratch("merge-torn");
    let shards = three_shards(&dir);
    let mut text = std::fs::read_to_string(&shards[1]).unwrap();
    text.push_str("2,20,0.1");
    std::fs::write(&shards[1], text).unwrap();
    let e = merge(&shards, &dir.join("all.csv")).unwrap_err();
    assert!(e.contains("shard-2.csv") && e.contains("torn"), "{e}");
    assert!(!dir.join("all.csv").exists());
}

#[test]
fn a_sweep_on_lanes_writes_the_rows_of_its_points_run_alone() {
    let dir = scratch("lanes");
    // Nine points on four lanes: each lane takes a second or third run
    // when its first ends (runs with gait changes: boxfish-sim's lanes tests).
    let grid = ["f=0.8:1.6:0.4", "K_T=10,20,30"];
    let by_row = |path: &Path| {
        let wall = 2 + column("wall_s");
        let mut rows = rows(path, 2);
        rows.iter_mut().for_each(|r| {
            r.remove(wall);
        });
        rows.sort();
        rows
    };
    for scenario in ["forward", "turning"] {
        let alone = dir.join(format!("{scenario}-alone.csv"));
        run_sweep(&args(base(scenario), &grid, &alone), &boxfish::Silent).unwrap();
        let side = dir.join(format!("{scenario}-lanes.csv"));
        let mut a = args(base(scenario), &grid, &side);
        a.lanes = true;
        let r = run_sweep(&a, &boxfish::Silent).unwrap();
        assert_eq!((r.ran, r.failed), (9, 0), "{scenario}");
        assert_eq!(by_row(&alone), by_row(&side), "{scenario}");
    }
}
