//! Running grid points on a worker pool, longest first.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::scenario::Scenario;
use crate::sweep::grid::Point;
use crate::sweep::point::{Outcome, expected_cost, run_point};

/// One finished run of a sweep.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// The point's index in the whole grid (first axis slowest).
    pub index: usize,
    /// The value text of every axis.
    pub point: Vec<String>,
    pub outcome: Outcome,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// Run `pending` grid points from `base` on `jobs` threads (0: one per
/// core), longest first, each worker taking the next point when it is
/// free; `on_row` is called with each finished run, one call at a time. No
/// new run starts once `stop` is set or `on_row` has failed (runs under way
/// finish). Returns the number of runs reported.
pub(crate) fn run_points(
    base: &Scenario,
    names: &[&str],
    pending: Vec<(usize, Point)>,
    jobs: usize,
    stop: &AtomicBool,
    on_row: impl Fn(SweepRow) -> Result<(), String> + Sync,
) -> Result<usize, String> {
    let mut pending: Vec<(f64, usize, Point)> = pending
        .into_iter()
        .map(|(i, p)| (expected_cost(base, names, &p), i, p))
        .collect();
    // Longest first (a stable sort keeps grid order among equals).
    pending.sort_by(|a, b| b.0.total_cmp(&a.0));
    if pending.is_empty() {
        return Ok(0);
    }
    let jobs = if jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        jobs
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    // The first error of `on_row`, and the runs reported.
    let sink = Mutex::new((None::<String>, 0usize));
    // Each worker takes the next run in cost order when it is free (a
    // parallel iterator would split the list into halves instead).
    let next = std::sync::atomic::AtomicUsize::new(0);
    let work = || loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        let Some((_, index, point)) = pending.get(k) else {
            return;
        };
        let failed = || sink.lock().map(|s| s.0.is_some()).unwrap_or(true);
        if stop.load(Ordering::Relaxed) || failed() {
            return;
        }
        let start = Instant::now();
        let outcome = run_point(base, names, point);
        let row = SweepRow {
            index: *index,
            point: point.clone(),
            outcome,
            wall_s: start.elapsed().as_secs_f64(),
        };
        let Ok(mut s) = sink.lock() else { return };
        if s.0.is_some() {
            return;
        }
        match on_row(row) {
            Ok(()) => s.1 += 1,
            Err(e) => {
                s.0 = Some(e);
                return;
            }
        }
    };
    pool.scope(|scope| {
        for _ in 0..jobs.min(pending.len()) {
            scope.spawn(|_| work());
        }
    });
    let (error, ran) = sink
        .into_inner()
        .map_err(|_| "a sweep worker panicked while reporting a row".to_string())?;
    match error {
        Some(e) => Err(e),
        None => Ok(ran),
    }
}
