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

use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::measure::table::{self, SETTLED};
use crate::measure::{self, Settled};
use crate::scenario::{Scenario, settable_names_of};

/// Run length for speed sweeps, s **\[choice\]**: from the built-in 0.1 m/s
/// start the speed approaches its final value slowly when that value is
/// low (quadratic drag): at 0.5 Hz and K_T = 20 deg it is within 1 % after
/// about 120 s, at K_T = 10 deg only after about 250 s (at 1 Hz after about
/// 40 s). A 300 s run costs 0.1 to 0.5 s of CPU under the default law.
pub const SWEEP_DURATION: f64 = 300.0;

/// Most values one axis may have, and most runs one sweep may have.
const MAX_AXIS_VALUES: usize = 100_000;
const MAX_RUNS: usize = 10_000_000;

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

/// The columns of a sweep row after the grid's: every measure with a CSV
/// column ([`crate::measure::table::SETTLED`]), then [`RESULT_COLUMNS`].
pub fn measure_columns() -> Vec<String> {
    let mut v = table::columns();
    v.extend(RESULT_COLUMNS.iter().map(|c| c.to_string()));
    v
}

/// Parse `NAME=VALUES`, VALUES being `start:stop:step` or `a,b,c`.
///
/// A range's values are `start + k*step` up to `stop` inclusive (with a
/// tolerance of 1e-6 steps for float rounding), printed with as many
/// decimals as the most precise of the three numbers, so that the same
/// command always writes the same text. A list's items are kept as text
/// (e.g. `force_law=paper,quasi-steady`). The name and the values are
/// checked against the scenario only when the sweep runs.
pub fn parse_grid(spec: &str) -> Result<(String, Vec<String>), String> {
    let (name, values) = spec
        .split_once('=')
        .ok_or_else(|| format!("`{spec}`: a grid is NAME=start:stop:step or NAME=a,b,c"))?;
    let name = name.trim();
    if name.is_empty() || name.contains(|c: char| c.is_whitespace() || c == ',' || c == '"') {
        return Err(format!(
            "`{spec}`: the grid needs a parameter name before `=`"
        ));
    }
    let values = values.trim();
    if values.is_empty() {
        return Err(format!("`{spec}`: no values after `{name}=`"));
    }
    let out = if values.contains(':') {
        parse_range(values).map_err(|e| format!("`{spec}`: {e}"))?
    } else {
        let items: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
        if let Some(i) = items.iter().position(|v| v.is_empty()) {
            return Err(format!("`{spec}`: value {} of the list is empty", i + 1));
        }
        if let Some(v) = items
            .iter()
            .find(|v| v.contains(|c: char| c == '"' || c.is_whitespace()))
        {
            return Err(format!("`{spec}`: the value `{v}` has a quote or a space"));
        }
        let mut seen = HashSet::new();
        if let Some(v) = items.iter().find(|v| !seen.insert(v.as_str())) {
            return Err(format!("`{spec}`: the value `{v}` is listed twice"));
        }
        if items.len() > MAX_AXIS_VALUES {
            return Err(format!("`{spec}`: more than {MAX_AXIS_VALUES} values"));
        }
        items
    };
    Ok((name.to_string(), out))
}

fn parse_range(text: &str) -> Result<Vec<String>, String> {
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    if parts.len() != 3 {
        return Err("a range is start:stop:step (three numbers)".into());
    }
    let num = |what: &str, s: &str| -> Result<f64, String> {
        let x: f64 = s
            .parse()
            .map_err(|_| format!("the range's {what} `{s}` is not a number"))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("the range's {what} `{s}` is not finite"))
        }
    };
    let (start, stop, step) = (
        num("start", parts[0])?,
        num("stop", parts[1])?,
        num("step", parts[2])?,
    );
    if step <= 0.0 {
        return Err(format!("the step must be positive, found {}", parts[2]));
    }
    if stop < start {
        return Err(format!(
            "the stop {} is below the start {}",
            parts[1], parts[0]
        ));
    }
    let steps = ((stop - start) / step + 1e-6).floor();
    if !(steps.is_finite() && steps < MAX_AXIS_VALUES as f64) {
        return Err(format!("the range has more than {MAX_AXIS_VALUES} values"));
    }
    let decimals = parts.iter().map(|p| decimals(p)).max().unwrap_or(0);
    let values = (0..=steps as usize)
        .map(|k| {
            let v = start + k as f64 * step;
            let s = format!("{v:.decimals$}");
            // No "-0.0" from rounding.
            if s.parse::<f64>() == Ok(0.0) {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        })
        .collect::<Vec<_>>();
    let mut seen = HashSet::new();
    if values.iter().any(|v| !seen.insert(v.clone())) {
        return Err("the step is too small for the values to differ as printed".into());
    }
    Ok(values)
}

/// Decimals needed to print the number `s` as written (`0.25` -> 2,
/// `1e-3` -> 3, `2.5e1` -> 0), at most 12.
fn decimals(s: &str) -> usize {
    let lower = s.to_ascii_lowercase();
    let (mantissa, exp) = match lower.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse::<i64>().unwrap_or(0)),
        None => (lower.clone(), 0),
    };
    let frac = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i64;
    (frac - exp).clamp(0, 12) as usize
}

/// One grid point: the value text of every axis.
type Point = Vec<String>;

/// The grid's points in order (first axis slowest).
fn points(grid: &[(String, Vec<String>)]) -> Vec<Point> {
    let mut out: Vec<Point> = vec![Vec::new()];
    for (_, values) in grid {
        out = out
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(v.clone());
                    q
                })
            })
            .collect();
    }
    out
}

/// The header line (with its newline) of a sweep over these axes.
pub fn header(names: &[&str]) -> String {
    let mut cols: Vec<String> = names.iter().map(|n| csv_field(n)).collect();
    cols.extend(measure_columns());
    cols.join(",") + "\n"
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// Split one CSV line (no newline) into its fields, honouring quotes.
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut in_quotes = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, in_quotes) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => in_quotes = !in_quotes,
            (',', false) => fields.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    fields.push(cur);
    fields
}

/// What one run produced: its measures, or the one-line message of its failure.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Ok(Settled),
    Failed(String),
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Run one grid point from the base scenario.
pub(crate) fn run_point(base: &Scenario, names: &[&str], point: &[String]) -> Outcome {
    let mut sc = base.clone();
    for (n, v) in names.iter().zip(point) {
        if let Err(e) = sc.set(n, v) {
            return Outcome::Failed(one_line(&format!("{n}={v}: {}", e.message)));
        }
    }
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let schedule = sc.schedule();
        let f = measure::beat_frequency(schedule.gait_at(sc.settings.duration));
        match crate::run::integrate(&sc, &schedule, |_| {}) {
            Ok((run, _)) => match measure::settled(&run.samples, f) {
                Ok(m) => Outcome::Ok(m.with_mass(sc.model.mass())),
                Err(e) => Outcome::Failed(one_line(&e)),
            },
            Err(failure) => Outcome::Failed(one_line(&failure.to_string())),
        }
    }));
    caught.unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "unknown panic".into());
        Outcome::Failed(one_line(&format!("the run panicked: {msg}")))
    })
}

/// The CSV row (with its newline) of one finished run.
pub(crate) fn csv_row(point: &[String], outcome: &Outcome, wall_s: f64) -> String {
    let mut cols: Vec<String> = point.iter().map(|v| csv_field(v)).collect();
    match outcome {
        Outcome::Ok(m) => {
            cols.extend(
                SETTLED
                    .iter()
                    .filter(|c| c.column.is_some())
                    .map(|c| c.cell(m)),
            );
            cols.push("ok".into());
            cols.push(String::new());
        }
        Outcome::Failed(msg) => {
            cols.extend(std::iter::repeat_n(String::new(), table::columns().len()));
            cols.push("failed".into());
            cols.push(quoted(msg));
        }
    }
    cols.push(format!("{wall_s:.3}"));
    cols.join(",") + "\n"
}

/// The columns of a sweep row that are not measures of the run.
pub const RESULT_COLUMNS: [&str; 3] = ["status", "error", "wall_s"];

/// Open the output for appending: create it with its header, or check the
/// header of an existing file, drop a partial last line, and return the
/// grid points it already holds.
fn prepare_output(
    path: &Path,
    header: &str,
    n_axes: usize,
) -> Result<(File, HashSet<Point>), String> {
    let shown = path.display();
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create the folder {}: {e}", dir.display()))?;
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| format!("cannot open {shown}: {e}"))?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    let mut done = HashSet::new();
    // Everything up to the last newline is whole; what follows is a torn row.
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    if whole == 0 {
        // Empty, or only a torn header: start afresh if it is ours.
        if !header.as_bytes().starts_with(&bytes) {
            return Err(format!(
                "{shown} exists and is not a sweep file of this grid (it starts `{}`); choose another output or remove it",
                one_line(&String::from_utf8_lossy(&bytes))
                    .chars()
                    .take(120)
                    .collect::<String>()
            ));
        }
        file.set_len(0)
            .map_err(|e| format!("cannot truncate {shown}: {e}"))?;
        file.seek(SeekFrom::Start(0))
            .map_err(|e| format!("cannot write {shown}: {e}"))?;
        file.write_all(header.as_bytes())
            .map_err(|e| format!("cannot write {shown}: {e}"))?;
        return Ok((file, done));
    }
    let text = std::str::from_utf8(&bytes[..whole])
        .map_err(|_| format!("{shown} is not a text file; choose another output or remove it"))?;
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or_default();
    if first != header {
        return Err(format!(
            "{shown} has another header than this sweep:\n  file:  {}\n  sweep: {}\nthe grid names must be the same, in the same order; choose another output or remove it",
            first.trim_end(),
            header.trim_end()
        ));
    }
    let n_cols = n_axes + measure_columns().len();
    for (i, line) in lines.enumerate() {
        let body = line.trim_end_matches(['\n', '\r']);
        if body.is_empty() {
            continue;
        }
        let fields = split_csv_line(body);
        if fields.len() != n_cols {
            return Err(format!(
                "{shown}:{}: a row with {} columns instead of {n_cols}; the file was edited or is not from this sweep",
                i + 2,
                fields.len()
            ));
        }
        done.insert(fields[..n_axes].to_vec());
    }
    if whole < bytes.len() {
        file.set_len(whole as u64)
            .map_err(|e| format!("cannot drop the partial last line of {shown}: {e}"))?;
    }
    file.seek(SeekFrom::End(0))
        .map_err(|e| format!("cannot write {shown}: {e}"))?;
    Ok((file, done))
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

/// The axes of `--grid NAME=VALUES` items, every name checked against
/// what `base` accepts (a bad value is not an error here: it becomes a
/// failed row). The error is an input error's message.
pub fn grid_axes(specs: &[String], base: &Scenario) -> Result<Vec<(String, Vec<String>)>, String> {
    let grid = specs
        .iter()
        .map(|g| parse_grid(g).map_err(|e| format!("--grid {g}: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let known = settable_names_of(&base.model);
    for (g, (name, _)) in specs.iter().zip(&grid) {
        if !known.iter().any(|k| k == name) {
            let hint = boxfish_model_spec::nearest(name, known.iter().map(String::as_str))
                .map_or_else(
                    || "; `boxfish simulate --help` lists the names".to_string(),
                    |n| format!("; did you mean `{n}`?"),
                );
            return Err(format!("--grid {g}: unknown name `{name}`{hint}"));
        }
    }
    Ok(grid)
}

/// The grid points of this shard, with their index in the whole grid,
/// after checking the grid and the shard.
fn shard_points(
    base: &Scenario,
    grid: &[(String, Vec<String>)],
    shard: Option<(usize, usize)>,
) -> Result<Vec<(usize, Point)>, String> {
    if grid.is_empty() {
        return Err("a sweep needs at least one grid axis (--grid NAME=VALUES)".into());
    }
    let names: Vec<&str> = grid.iter().map(|(n, _)| n.as_str()).collect();
    let known = settable_names_of(&base.model);
    for (i, (name, values)) in grid.iter().enumerate() {
        if names[..i].contains(&name.as_str()) {
            return Err(format!("the grid names `{name}` twice"));
        }
        if !known.iter().any(|k| k == name) {
            let hint = boxfish_model_spec::nearest(name, known.iter().map(String::as_str))
                .map_or(String::new(), |n| format!("; did you mean `{n}`?"));
            return Err(format!("the grid sweeps an unknown name `{name}`{hint}"));
        }
        if values.is_empty() {
            return Err(format!("the grid axis `{name}` has no values"));
        }
    }
    let n_runs = grid
        .iter()
        .try_fold(1usize, |acc, (_, v)| acc.checked_mul(v.len()));
    match n_runs {
        Some(n) if n <= MAX_RUNS => {}
        _ => return Err(format!("the grid has more than {MAX_RUNS} points")),
    }
    let (shard_i, shard_n) = shard.unwrap_or((1, 1));
    if shard_n == 0 || shard_i == 0 || shard_i > shard_n {
        return Err(format!("--shard {shard_i}/{shard_n}: needs 1 <= I <= N"));
    }
    Ok(points(grid)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % shard_n == shard_i - 1)
        .collect())
}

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
fn run_points(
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
    stop: &AtomicBool,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Vec<SweepRow>, String> {
    let mine = shard_points(base, grid, shard)?;
    let names: Vec<&str> = grid.iter().map(|(n, _)| n.as_str()).collect();
    let total = mine.len();
    let rows = Mutex::new(Vec::with_capacity(total));
    run_points(base, &names, mine, jobs, stop, |row| {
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
    let record = GridRecord::of(args);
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
    let result = run_points(&args.base, &names, pending, args.jobs, &stop, |row| {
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
    });
    progress.finish();
    result?;
    report = sink
        .into_inner()
        .map_err(|_| "a sweep worker panicked while writing".to_string())?
        .1;
    Ok(report)
}

/// The expected cost of a run, for ordering: duration times the highest
/// frequency of its gaits (0 for a point whose values are invalid: it
/// fails at once).
fn expected_cost(base: &Scenario, names: &[&str], point: &Point) -> f64 {
    let mut sc = base.clone();
    for (n, v) in names.iter().zip(point) {
        if sc.set(n, v).is_err() {
            return 0.0;
        }
    }
    let f_max = std::iter::once(&sc.gait)
        .chain(sc.changes.iter().map(|(_, g)| g))
        .flat_map(|g| g.f.iter().copied())
        .fold(0.0, f64::max);
    sc.settings.duration * f_max
}

/// What a sweep file is the result of: written beside it as
/// `STEM.sweep.toml`, so that shards can be checked against each other.
#[derive(Debug, Clone, PartialEq)]
pub struct GridRecord {
    /// The base scenario, as a scenario file.
    pub base: String,
    /// The axes and their values' text.
    pub grid: Vec<(String, Vec<String>)>,
    /// `(i, n)`: shard i of n.
    pub shard: (usize, usize),
}

impl GridRecord {
    fn of(args: &SweepArgs) -> GridRecord {
        GridRecord {
            base: args.base.to_toml(),
            grid: args.grid.clone(),
            shard: args.shard.unwrap_or((1, 1)),
        }
    }

    /// The record as TOML.
    pub fn to_toml(&self) -> String {
        let mut t = toml::Table::new();
        t.insert("shard".into(), toml::Value::Integer(self.shard.0 as i64));
        t.insert("shards".into(), toml::Value::Integer(self.shard.1 as i64));
        let axes = self
            .grid
            .iter()
            .map(|(n, v)| {
                let mut a = toml::Table::new();
                a.insert("name".into(), toml::Value::String(n.clone()));
                a.insert(
                    "values".into(),
                    toml::Value::Array(v.iter().cloned().map(toml::Value::String).collect()),
                );
                toml::Value::Table(a)
            })
            .collect();
        t.insert("axis".into(), toml::Value::Array(axes));
        t.insert(
            "base_scenario".into(),
            toml::Value::String(self.base.clone()),
        );
        format!(
            "# The sweep that wrote the CSV beside this file (`boxfish sweep merge` reads it).\n{}",
            toml::to_string(&t).unwrap_or_default()
        )
    }

    /// Read a record written by [`Self::to_toml`].
    pub fn parse(path: &Path) -> Result<GridRecord, String> {
        let shown = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {shown}: {e} (a sweep writes it beside its CSV)"))?;
        let t: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            format!("{shown}: not a sweep record: {}", e.message())
        })?;
        let bad = |what: &str| format!("{shown}: not a sweep record ({what})");
        let int = |k: &str| {
            t.get(k)
                .and_then(toml::Value::as_integer)
                .and_then(|v| usize::try_from(v).ok())
                .ok_or_else(|| bad(k))
        };
        let shard = (int("shard")?, int("shards")?);
        let base = t
            .get("base_scenario")
            .and_then(toml::Value::as_str)
            .ok_or_else(|| bad("base_scenario"))?
            .to_string();
        let mut grid = Vec::new();
        for a in t
            .get("axis")
            .and_then(toml::Value::as_array)
            .ok_or_else(|| bad("axis"))?
        {
            let name = a
                .get("name")
                .and_then(toml::Value::as_str)
                .ok_or_else(|| bad("axis name"))?;
            let values = a
                .get("values")
                .and_then(toml::Value::as_array)
                .ok_or_else(|| bad("axis values"))?
                .iter()
                .map(|v| {
                    v.as_str()
                        .map(String::from)
                        .ok_or_else(|| bad("axis values"))
                })
                .collect::<Result<Vec<_>, _>>()?;
            grid.push((name.to_string(), values));
        }
        Ok(GridRecord { base, grid, shard })
    }
}

/// `STEM.sweep.toml` beside a sweep's CSV.
pub fn record_path(csv: &Path) -> PathBuf {
    crate::record::beside(csv, "sweep.toml")
}

/// What [`merge`] joined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MergeReport {
    pub shards: usize,
    pub rows: usize,
}

/// Join the CSVs of the shards of one sweep into `out`, every grid point
/// exactly once. Each shard's record (`STEM.sweep.toml`) must name the same
/// base scenario and grid and a distinct shard of the same count, all
/// shards must be there, and each shard's rows must be exactly its grid
/// points: a shard of another grid, a row twice, a missing row or a torn
/// last line (a shard killed while writing; rerun it to finish) is an
/// error naming the file and line. `out` is written atomically.
pub fn merge(shards: &[PathBuf], out: &Path) -> Result<MergeReport, String> {
    let Some(first) = shards.first() else {
        return Err("sweep merge needs at least one shard file".into());
    };
    let reference = GridRecord::parse(&record_path(first))?;
    let names: Vec<&str> = reference.grid.iter().map(|(n, _)| n.as_str()).collect();
    let head = header(&names);
    let all = points(&reference.grid);
    let n = reference.shard.1;
    let mut seen_shards = vec![None::<&PathBuf>; n];
    let mut rows: Vec<(usize, String)> = Vec::new();
    let mut owner: std::collections::HashMap<Point, (String, usize)> = Default::default();
    for path in shards {
        let shown = path.display().to_string();
        let rec = GridRecord::parse(&record_path(path))?;
        if rec.base != reference.base || rec.grid != reference.grid || rec.shard.1 != n {
            return Err(format!(
                "{shown} is a shard of another sweep than {} (its base scenario, grid or shard count differs)",
                first.display()
            ));
        }
        let i = rec.shard.0;
        if i == 0 || i > n {
            return Err(format!("{shown}: shard {i} of {n} is out of range"));
        }
        if let Some(other) = seen_shards[i - 1] {
            return Err(format!(
                "{shown} and {} are both shard {i}/{n}",
                other.display()
            ));
        }
        seen_shards[i - 1] = Some(path);
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("cannot read {shown}: {e}"))?;
        if !text.is_empty() && !text.ends_with('\n') {
            let line = text.lines().count();
            return Err(format!(
                "{shown}:{line}: the last line is torn (the shard was stopped while writing); rerun the shard to finish it"
            ));
        }
        let mut lines = text.lines();
        if lines.next().map(|h| format!("{h}\n")) != Some(head.clone()) {
            return Err(format!("{shown}:1: the header is not that of this grid"));
        }
        for (k, line) in lines.enumerate() {
            let at = k + 2;
            let fields = split_csv_line(line);
            if fields.len() != names.len() + measure_columns().len() {
                return Err(format!(
                    "{shown}:{at}: expected {} fields, found {}",
                    names.len() + measure_columns().len(),
                    fields.len()
                ));
            }
            let point: Point = fields[..names.len()].to_vec();
            let Some(index) = all.iter().position(|p| *p == point) else {
                return Err(format!(
                    "{shown}:{at}: the point {} is not on the grid",
                    point.join(", ")
                ));
            };
            if index % n != i - 1 {
                return Err(format!(
                    "{shown}:{at}: the point {} belongs to shard {} of {n}, not {i}",
                    point.join(", "),
                    index % n + 1
                ));
            }
            if let Some((f, l)) = owner.insert(point.clone(), (shown.clone(), at)) {
                return Err(format!(
                    "the point {} is in {f}:{l} and again in {shown}:{at}",
                    point.join(", ")
                ));
            }
            rows.push((index, format!("{line}\n")));
        }
    }
    if let Some(missing) = seen_shards.iter().position(Option::is_none) {
        return Err(format!("shard {}/{n} is missing", missing + 1));
    }
    if let Some(p) = all.iter().find(|p| !owner.contains_key(*p)) {
        return Err(format!(
            "the point {} has no row (its shard has not finished: rerun it)",
            p.join(", ")
        ));
    }
    rows.sort_by_key(|(i, _)| *i);
    crate::record::write_atomically(out, |w| {
        w.write_all(head.as_bytes())?;
        for (_, r) in &rows {
            w.write_all(r.as_bytes())?;
        }
        Ok(())
    })
    .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    let record = GridRecord {
        shard: (1, 1),
        ..reference
    };
    crate::record::write_atomically(&record_path(out), |w| {
        w.write_all(record.to_toml().as_bytes())
    })
    .map_err(|e| format!("cannot write {}: {e}", record_path(out).display()))?;
    Ok(MergeReport {
        shards: n,
        rows: rows.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_follow_the_written_number() {
        assert_eq!(decimals("0.25"), 2);
        assert_eq!(decimals("3"), 0);
        assert_eq!(decimals("1e-3"), 3);
        assert_eq!(decimals("2.5e1"), 0);
        assert_eq!(decimals("1.25E-1"), 3);
    }

    #[test]
    fn points_are_the_product_first_axis_slowest() {
        let g = vec![
            ("a".to_string(), vec!["1".to_string(), "2".to_string()]),
            (
                "b".to_string(),
                vec!["x".to_string(), "y".to_string(), "z".to_string()],
            ),
        ];
        let p = points(&g);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], ["1", "x"]);
        assert_eq!(p[1], ["1", "y"]);
        assert_eq!(p[5], ["2", "z"]);
    }

    #[test]
    fn csv_lines_round_trip_quotes_and_commas() {
        let point = vec!["0.5".to_string(), "paper".to_string()];
        let line = csv_row(
            &point,
            &Outcome::Failed("it \"blew\" up, at t = 1 s".into()),
            0.25,
        );
        let fields = split_csv_line(line.trim_end());
        assert_eq!(fields.len(), 2 + measure_columns().len());
        assert_eq!(fields[0], "0.5");
        let at = |c: &str| 2 + measure_columns().iter().position(|x| x == c).unwrap();
        assert_eq!(fields[at("status")], "failed");
        assert_eq!(fields[at("error")], "it \"blew\" up, at t = 1 s");
        assert_eq!(fields[at("wall_s")], "0.250");
        assert_eq!(fields[at("cost_of_transport")], "");
        assert_eq!(split_csv_line("a,\"b,c\",,d"), ["a", "b,c", "", "d"]);
    }
}
