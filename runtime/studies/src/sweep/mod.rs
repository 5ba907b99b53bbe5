//! Parameter sweeps: one scenario run for every point of a grid, measured
//! with [`crate::measure`], one CSV row per run.
//!
//! - **Grid.** Each `--grid NAME=VALUES` is an axis, VALUES being
//!   `start:stop:step` (inclusive stop, step > 0) or a list `a,b,c`. NAME is
//!   any name [`Scenario::set`] accepts. The runs are the cartesian product of
//!   the axes, the first axis varying slowest.
//! - **Parallel.** `jobs` runs at a time on a local rayon pool (0: one per
//!   core). Rows are written as runs finish, so their order is not the
//!   grid's.
//! - **Resumable.** Every row is written whole with one `write` call under a
//!   lock, and flushed. Rerunning the same command skips the grid points
//!   already in the file (matched on the grid values' text, failed rows
//!   included: delete a row to rerun it); a partial last line, as a killed
//!   process may leave, is dropped first. The file's header must be the one
//!   this command writes, else the sweep refuses to touch it.
//! - **Order.** Runs start longest first (expected cost: duration times the
//!   highest frequency of the run's gaits, since the solver's steps per
//!   cycle hardly change), each worker taking the next run when it is free,
//!   so the last runs to finish are short ones and both cores stay busy.
//! - **Shards.** `shard = (i, n)` runs only the grid points whose index `k`
//!   (0-based, in grid order) has `k % n == i - 1`, so `n` machines can share
//!   a sweep. Beside its CSV each run writes `STEM.sweep.toml` (the base
//!   scenario, the grid and the shard); [`merge`] checks the shards' records
//!   against each other and joins their rows, each grid point exactly once
//!   (`boxfish sweep merge`; docs/sweeps.md runs shards as a SLURM job
//!   array or a Kubernetes Indexed Job).
//! - **Failures.** A run that fails (an invalid value, a diverging
//!   simulation, a run too short to measure) gets a `failed` row with its
//!   one-line message and the sweep goes on.
//!
//! Duration: each run lasts the base scenario's `duration`. Steady speeds
//! need long runs at low frequency (the quadratic drag makes the approach to
//! the final speed slow): [`SWEEP_DURATION`] is what the speed sweeps of
//! `docs/paper-comparison.md` use. Rows whose speed had not settled have an
//! empty `steady_from_s`.

pub(crate) mod csv;
mod grid;
mod merge;
pub(crate) mod parallel;
pub(crate) mod point;
pub(crate) mod resume;

pub use csv::{RESULT_COLUMNS, header, measure_columns, split_csv_line};
pub use grid::{grid_axes, parse_grid};
pub use merge::{GridRecord, MergeReport, merge, record_path};
pub use parallel::SweepRow;
pub use point::Outcome;

use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::AtomicBool;

use crate::scenario::Scenario;
use crate::sweep::grid::{Point, shard_points};
use crate::sweep::parallel::run_points;
use crate::sweep::point::csv_row;
use crate::sweep::resume::prepare_output;

/// Run length for speed sweeps, s **\[choice\]**: from the built-in 0.1 m/s
/// start the speed approaches its final value slowly when that value is
/// low (quadratic drag): at 0.5 Hz and K_T = 20 deg it is within 1 % after
/// about 120 s, at K_T = 10 deg only after about 250 s (at 1 Hz after about
/// 40 s). A 300 s run costs 0.1 to 0.5 s of CPU under the default law.
pub const SWEEP_DURATION: f64 = 300.0;

/// What `boxfish sweep` asks for.
#[derive(Debug, Clone)]
pub struct SweepArgs {
    /// The scenario every run starts from.
    pub base: Scenario,
    /// `(NAME, values as text)` per `--grid NAME=VALUES`, in command-line order.
    pub grid: Vec<(String, Vec<String>)>,
    pub out: PathBuf,
    /// Runs at a time; 0 means one per available core.
    pub jobs: usize,
    /// `Some((i, n))`: run only the i-th (1-based) of n disjoint parts.
    pub shard: Option<(usize, usize)>,
    /// Run points that can share lanes side by side (SIMD batches).
    pub lanes: bool,
}

/// Counts of a finished sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepReport {
    /// Grid points in this shard (the whole grid without a shard).
    pub total: usize,
    /// Points already in the output file, not run again.
    pub skipped: usize,
    /// Points run now (ok or failed).
    pub ran: usize,
    /// Of those, the runs that failed.
    pub failed: usize,
    /// Of those, the runs that succeeded but whose speed had not settled
    /// (empty `steady_from_s`: a longer `duration` is needed).
    pub unsettled: usize,
}

/// The base scenario of `boxfish sweep`: `scenario` (a built-in or a file)
/// of `model`, its duration (`duration`, else [`SWEEP_DURATION`] for a
/// built-in, else the file's own), then the `NAME=VALUE` overrides in
/// order. The error is an input error's message.
pub fn base_scenario(
    scenario: Option<&str>,
    model: Option<&str>,
    duration: Option<f64>,
    sets: &[String],
) -> Result<Scenario, String> {
    let mut base = crate::load::scenario(scenario, model).map_err(|e| e.to_string())?;
    let builtin = scenario.is_none_or(|s| crate::catalog::GENERIC.contains(&s));
    match duration {
        Some(d) => base
            .set("duration", &d.to_string())
            .map_err(|e| format!("--duration: {}", e.message))?,
        None if builtin => base.settings.duration = SWEEP_DURATION,
        None => {}
    }
    crate::run::apply_sets(&mut base, sets).map_err(|e| e.to_string())?;
    Ok(base)
}

/// Run a sweep without a file: every grid point of the shard (all of them
/// without one), on `jobs` threads (0: one per core), the rows returned in
/// grid order. `progress` is told the number of runs finished so far and
/// the number in all after each run. Once `stop` is set no new run starts
/// and the rows finished so far are returned (fewer than the points).
pub fn sweep_rows(
    base: &Scenario,
    grid: &[(String, Vec<String>)],
    jobs: usize,
    shard: Option<(usize, usize)>,
    lanes: bool,
    stop: &AtomicBool,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Vec<SweepRow>, String> {
    let mine = shard_points(base, grid, shard)?;
    let names: Vec<&str> = grid.iter().map(|(n, _)| n.as_str()).collect();
    let total = mine.len();
    let rows = Mutex::new(Vec::with_capacity(total));
    run_points(base, &names, mine, jobs, lanes, stop, |row| {
        let mut r = rows
            .lock()
            .map_err(|_| "a sweep worker panicked".to_string())?;
        r.push(row);
        progress(r.len(), total);
        Ok(())
    })?;
    let mut rows = rows
        .into_inner()
        .map_err(|_| "a sweep worker panicked".to_string())?;
    rows.sort_by_key(|r| r.index);
    Ok(rows)
}

/// Run a sweep into its CSV file; `progress` is told of each run.
pub fn run_sweep(args: &SweepArgs, progress: &dyn crate::Progress) -> Result<SweepReport, String> {
    let mine = shard_points(&args.base, &args.grid, args.shard)?;
    let names: Vec<&str> = args.grid.iter().map(|(n, _)| n.as_str()).collect();
    let head = header(&names);
    let (file, done) = prepare_output(&args.out, &head, names.len())?;
    // Same axes but another base, grid values or shard: another sweep.
    let record = GridRecord::of(&args.base, &args.grid, args.shard);
    let record_path = record_path(&args.out);
    if let Ok(old) = std::fs::read_to_string(&record_path)
        && old != record.to_toml()
        && !done.is_empty()
    {
        return Err(format!(
            "{} records another sweep than this one (another base scenario, grid or shard); choose another output or remove both files",
            record_path.display()
        ));
    }
    crate::record::write_atomically(&record_path, |w| w.write_all(record.to_toml().as_bytes()))
        .map_err(|e| format!("cannot write {}: {e}", record_path.display()))?;
    let total = mine.len();
    let pending: Vec<(usize, Point)> = mine
        .into_iter()
        .filter(|(_, p)| !done.contains(p))
        .collect();
    let mut report = SweepReport {
        total,
        skipped: total - pending.len(),
        ..SweepReport::default()
    };
    if pending.is_empty() {
        return Ok(report);
    }

    progress.start("sweep", pending.len() as u64);
    let out = args.out.display().to_string();
    let sink = Mutex::new((file, report));
    let stop = AtomicBool::new(false);
    let result = run_points(
        &args.base,
        &names,
        pending,
        args.jobs,
        args.lanes,
        &stop,
        |row| {
            let line = csv_row(&row.point, &row.outcome, row.wall_s);
            let mut s = sink
                .lock()
                .map_err(|_| "a sweep worker panicked while writing".to_string())?;
            let (file, report) = &mut *s;
            // One write of the whole row, then flush: a killed sweep leaves
            // at most one partial line, which the next run drops.
            file.write_all(line.as_bytes())
                .and_then(|_| file.flush())
                .map_err(|e| format!("cannot write a row to {out}: {e}"))?;
            report.ran += 1;
            match &row.outcome {
                Outcome::Failed(_) => report.failed += 1,
                Outcome::Ok(m) if m.steady_from.is_none() => report.unsettled += 1,
                Outcome::Ok(_) => {}
            }
            if report.failed > 0 {
                progress.note(&format!("({} failed)", report.failed));
            }
            progress.advance(1);
            Ok(())
        },
    );
    progress.finish();
    result?;
    report = sink
        .into_inner()
        .map_err(|_| "a sweep worker panicked while writing".to_string())?
        .1;
    Ok(report)
}
