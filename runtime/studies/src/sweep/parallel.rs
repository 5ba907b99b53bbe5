//! Running grid points on a worker pool, longest first.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use boxfish_model::LANES;

use crate::run::can_share_lanes;
use crate::scenario::Scenario;
use crate::sweep::grid::Point;
use crate::sweep::point::{Outcome, expected_cost, point_scenario, run_batch};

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

/// How many open batches a point may join: the nearest in cost order.
const OPEN_BATCHES: usize = 8;

/// The points (indices into `order`) grouped into batches of up to `lanes`
/// that can share lanes, in cost order: each point joins the first of the
/// last [`OPEN_BATCHES`] unfilled batches whose first point it can share
/// lanes with, else starts a batch.
fn batches(base: &Scenario, names: &[&str], order: &[Point], lanes: usize) -> Vec<Vec<usize>> {
    if lanes < 2 {
        return (0..order.len()).map(|k| vec![k]).collect();
    }
    let scenarios: Vec<Option<Scenario>> = order
        .iter()
        .map(|p| point_scenario(base, names, p).ok())
        .collect();
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    for (k, sc) in scenarios.iter().enumerate() {
        let join = sc.as_ref().and_then(|sc| {
            open.iter().position(|&b| {
                scenarios[out[b][0]]
                    .as_ref()
                    .is_some_and(|first| can_share_lanes(first, sc))
            })
        });
        match join {
            Some(at) => {
                let b = open[at];
                out[b].push(k);
                if out[b].len() == lanes {
                    open.remove(at);
                }
            }
            None => {
                out.push(vec![k]);
                if sc.is_some() {
                    open.push(out.len() - 1);
                    if open.len() > OPEN_BATCHES {
                        open.remove(0);
                    }
                }
            }
        }
    }
    out
}

/// Points in a batch that runs on lanes: [`LANES`] lanes each run four
/// points in turn, so that only a batch's last runs leave lanes idle.
pub(crate) const LANE_BATCH: usize = 4 * LANES;

/// Run `pending` grid points from `base` on `jobs` threads (0: one per
/// core), longest first, each worker taking the next batch when it is
/// free; points of similar cost that can share lanes run on lanes in
/// batches of up to [`LANE_BATCH`] when `lanes` is set (a batch's rows
/// share its wall time equally; every row is its point's run alone, bit
/// for bit). `on_row` is called with each finished run, one call
/// at a time. No new batch starts once `stop` is set or `on_row` has failed
/// (batches under way finish). Returns the number of runs reported.
pub(crate) fn run_points(
    base: &Scenario,
    names: &[&str],
    pending: Vec<(usize, Point)>,
    jobs: usize,
    lanes: bool,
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
    let order: Vec<Point> = pending.iter().map(|(_, _, p)| p.clone()).collect();
    let work_items = batches(base, names, &order, if lanes { LANE_BATCH } else { 1 });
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
    // Each worker takes the next batch in cost order when it is free (a
    // parallel iterator would split the list into halves instead).
    let next = std::sync::atomic::AtomicUsize::new(0);
    let work = || loop {
        let k = next.fetch_add(1, Ordering::Relaxed);
        let Some(batch) = work_items.get(k) else {
            return;
        };
        let failed = || sink.lock().map(|s| s.0.is_some()).unwrap_or(true);
        if stop.load(Ordering::Relaxed) || failed() {
            return;
        }
        let start = Instant::now();
        let points: Vec<&[String]> = batch.iter().map(|&j| order[j].as_slice()).collect();
        let outcomes: Vec<Outcome> = run_batch(base, names, &points, lanes);
        let wall_s = start.elapsed().as_secs_f64() / batch.len() as f64;
        let Ok(mut s) = sink.lock() else { return };
        for (&j, outcome) in batch.iter().zip(outcomes) {
            if s.0.is_some() {
                return;
            }
            let row = SweepRow {
                index: pending[j].1,
                point: order[j].clone(),
                outcome,
                wall_s,
            };
            match on_row(row) {
                Ok(()) => s.1 += 1,
                Err(e) => {
                    s.0 = Some(e);
                    return;
                }
            }
        }
    };
    pool.scope(|scope| {
        for _ in 0..jobs.min(work_items.len()) {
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
