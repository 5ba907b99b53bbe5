//! Gait optimisation: `boxfish optimize`, a derivative-free search over a
//! box of scenario names (`--vary NAME=LOW:HIGH`) for the best value of
//! one measure, under bounds on others.
//!
//! - **Method.** argmin's particle swarm (SPSO 2011 as argmin implements
//!   it; docs/optimize.md says why), in the box of the `--vary` bounds,
//!   seeded (`--seed`) with a xoshiro generator, so that the same command
//!   proposes the same points in the same order every time.
//! - **Evaluation.** Each point is a full run of the base scenario with the
//!   point's values set by name, measured as a sweep row is
//!   ([`crate::sweep`]'s run and [`crate::measure::settled`]: settled cycle
//!   means).
//! - **Names.** The objective and the constraints name a measure of
//!   [`crate::measure::table::SETTLED`] by its key (the summary's `steady`,
//!   SI, angles in rad) or by its sweep column (in the column's units,
//!   angles in degrees, unrounded). A measure added to the table is
//!   available here as it is.
//! - **Cost** (minimised): the objective's value (`-v` for a maximum,
//!   `|v - target|` for a target) when every constraint holds; else
//!   [`PENALTY`] plus the summed relative violations, so that a less
//!   infeasible point ranks better; a run whose speed did not settle, or
//!   that lacks the objective's measure, costs [`UNSETTLED_COST`]; a failed
//!   run (a diverging simulation, an invalid value) costs [`FAILED_COST`]
//!   and the search goes on.
//! - **Files** in the output folder: `evaluations.csv` (one row per
//!   evaluation, written and flushed as each finishes), `optimize.toml`
//!   (the base scenario, the box, objective, constraints and seed: a rerun
//!   must match it), `best.toml` (the best feasible point's scenario, which
//!   `boxfish simulate` replays), `convergence.png` and `.svg`.
//! - **Resumable.** A rerun with the same folder reads `evaluations.csv`
//!   (dropping a torn last line) and, as the seeded swarm proposes the same
//!   points again, takes each one's cost from its row instead of running
//!   it. A larger `--budget` goes on from where the last run stopped.
//! - **Parallel.** The swarm evaluates a whole generation at once, so
//!   `--jobs` runs the particles of one generation in parallel (rayon).

use std::collections::HashMap;
use std::fs::OpenOptions;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use argmin::core::{CostFunction, Error as ArgminError, Executor, SyncAlias};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use rayon::prelude::*;

use crate::measure::Settled;
use crate::measure::table;
use crate::scenario::{Scenario, settable_names_of};
use crate::sweep::{self, Outcome};

/// Cost of a feasible point is its objective; an infeasible one costs this
/// plus its violations.
pub const PENALTY: f64 = 1e6;
/// Cost of a run that did not settle or lacks the objective's measure.
pub const UNSETTLED_COST: f64 = 2e6;
/// Cost of a failed run.
pub const FAILED_COST: f64 = 3e6;

/// One `--vary NAME=LOW:HIGH`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    pub name: String,
    pub low: f64,
    pub high: f64,
}

/// Parse `NAME=LOW:HIGH` (LOW < HIGH, both finite).
pub fn parse_vary(spec: &str) -> Result<Vary, String> {
    let bad = |m: &str| format!("--vary {spec}: {m}");
    let (name, range) = spec
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=LOW:HIGH, e.g. f=0.5:3"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| bad("expected NAME=LOW:HIGH, e.g. f=0.5:3"))?;
    let num = |s: &str, what: &str| -> Result<f64, String> {
        match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(bad(&format!(
                "the {what} `{}` is not a finite number",
                s.trim()
            ))),
        }
    };
    let (low, high) = (num(lo, "low bound")?, num(hi, "high bound")?);
    if low >= high {
        return Err(bad("the low bound must be below the high bound"));
    }
    Ok(Vary {
        name: name.trim().to_string(),
        low,
        high,
    })
}

/// What is optimised.
#[derive(Debug, Clone, PartialEq)]
pub enum Objective {
    Maximize(String),
    Minimize(String),
    /// Bring the measure to a value: minimise `|v - value|`.
    Target {
        key: String,
        value: f64,
    },
}

impl Objective {
    pub fn key(&self) -> &str {
        match self {
            Objective::Maximize(k) | Objective::Minimize(k) | Objective::Target { key: k, .. } => k,
        }
    }

    /// The objective as written on the command line.
    pub fn describe(&self) -> String {
        match self {
            Objective::Maximize(k) => format!("max:{k}"),
            Objective::Minimize(k) => format!("min:{k}"),
            Objective::Target { key, value } => format!("{key}={value:?}"),
        }
    }
}

/// Parse `--objective`: `speed` (maximise `mean_speed`), `cost-of-transport`
/// (minimise `cost_of_transport`), `radius=R` (turning radius R m), or any
/// key as `max:KEY`, `min:KEY` or `KEY=VALUE`.
pub fn parse_objective(text: &str) -> Result<Objective, String> {
    let t = text.trim();
    let bad = |m: String| format!("--objective {t}: {m}");
    if t == "speed" {
        return Ok(Objective::Maximize("mean_speed".into()));
    }
    if t == "cost-of-transport" {
        return Ok(Objective::Minimize("cost_of_transport".into()));
    }
    if let Some(k) = t.strip_prefix("max:") {
        return Ok(Objective::Maximize(k.trim().into()));
    }
    if let Some(k) = t.strip_prefix("min:") {
        return Ok(Objective::Minimize(k.trim().into()));
    }
    if let Some((k, v)) = t.split_once('=') {
        let key = match k.trim() {
            "radius" => "turning_radius".to_string(),
            other => other.to_string(),
        };
        let value: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|x: &f64| x.is_finite())
            .ok_or_else(|| bad(format!("`{}` is not a finite number", v.trim())))?;
        return Ok(Objective::Target { key, value });
    }
    Err(bad(
        "expected speed, cost-of-transport, radius=R, max:KEY, min:KEY or KEY=VALUE".into(),
    ))
}

/// `KEY<=VALUE` or `KEY>=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    pub key: String,
    /// `true` for `<=`.
    pub at_most: bool,
    pub value: f64,
}

impl Constraint {
    pub fn describe(&self) -> String {
        format!(
            "{}{}{:?}",
            self.key,
            if self.at_most { "<=" } else { ">=" },
            self.value
        )
    }

    /// How far `v` is outside the bound, relative to the bound (0 inside).
    fn violation(&self, v: f64) -> f64 {
        let excess = if self.at_most {
            v - self.value
        } else {
            self.value - v
        };
        (excess.max(0.0) / self.value.abs().max(1e-9)).min(0.1 * PENALTY)
    }
}

/// Parse `--constraint KEY<=VALUE` (or `>=`).
pub fn parse_constraint(text: &str) -> Result<Constraint, String> {
    let t = text.trim();
    let (k, v, at_most) = if let Some((k, v)) = t.split_once("<=") {
        (k, v, true)
    } else if let Some((k, v)) = t.split_once(">=") {
        (k, v, false)
    } else {
        return Err(format!(
            "--constraint {t}: expected KEY<=VALUE or KEY>=VALUE, e.g. mean_thrust<=0.1"
        ));
    };
    let value = v
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("--constraint {t}: `{}` is not a finite number", v.trim()))?;
    Ok(Constraint {
        key: k.trim().to_string(),
        at_most,
        value,
    })
}

/// The keys an objective or a constraint may name: every settled measure's
/// key, then the sweep's columns ([`table::settled_names`]).
pub fn available_keys() -> Vec<String> {
    table::settled_names()
}

/// A run's measure `key` (a key in SI, or a sweep column in its units);
/// `None` when the run has none (e.g. no turning circle) or no measure
/// has that name.
pub fn measure(m: &Settled, key: &str) -> Option<f64> {
    table::settled_value(key, m).flatten()
}

fn check_key(key: &str, flag: &str) -> Result<(), String> {
    let keys = available_keys();
    if keys.iter().any(|k| k == key) {
        return Ok(());
    }
    let hint = boxfish_model_spec::nearest(key, keys.iter().map(String::as_str))
        .map_or(String::new(), |n| format!("did you mean `{n}`? "));
    Err(format!(
        "{flag}: no run measures `{key}`; {hint}the available keys are {}",
        keys.join(", ")
    ))
}

/// What `boxfish optimize` is asked for.
#[derive(Debug, Clone)]
pub struct OptimizeArgs {
    pub base: Scenario,
    pub vary: Vec<Vary>,
    pub objective: Objective,
    pub constraints: Vec<Constraint>,
    /// Most evaluations.
    pub budget: usize,
    /// Runs at a time; 0: one per core.
    pub jobs: usize,
    pub seed: u64,
    /// The output folder.
    pub out: PathBuf,
}

/// One evaluation's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Feasible,
    Infeasible,
    Unsettled,
    Failed,
}

impl Verdict {
    fn as_str(self) -> &'static str {
        match self {
            Verdict::Feasible => "feasible",
            Verdict::Infeasible => "infeasible",
            Verdict::Unsettled => "unsettled",
            Verdict::Failed => "failed",
        }
    }
}

/// A point's cost and verdict, from its outcome.
pub fn cost(
    outcome: &Outcome,
    objective: &Objective,
    constraints: &[Constraint],
) -> (f64, Verdict, Option<f64>) {
    let m = match outcome {
        Outcome::Failed(_) => return (FAILED_COST, Verdict::Failed, None),
        Outcome::Ok(m) => m,
    };
    let value = measure(m, objective.key());
    let Some(v) = value.filter(|_| m.steady_from.is_some()) else {
        return (UNSETTLED_COST, Verdict::Unsettled, value);
    };
    let c = match objective {
        Objective::Maximize(_) => -v,
        Objective::Minimize(_) => v,
        Objective::Target { value: r, .. } => (v - r).abs(),
    };
    let violation: f64 = constraints
        .iter()
        .map(|k| measure(m, &k.key).map_or(1.0, |x| k.violation(x)))
        .sum();
    if violation > 0.0 {
        (PENALTY + violation, Verdict::Infeasible, Some(v))
    } else {
        (c, Verdict::Feasible, Some(v))
    }
}

/// What a finished optimisation found.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeReport {
    /// Evaluations the swarm made (its budget, rounded down to whole generations).
    pub evaluations: usize,
    /// Of those, the ones whose row was already in the file.
    pub reused: usize,
    /// Of those, points the swarm proposed a second time in this run (not
    /// run again, no second row).
    pub repeated: usize,
    pub particles: usize,
    pub generations: usize,
    pub failed: usize,
    /// The best feasible point's values (in `--vary` order) and cost.
    pub best: Option<(Vec<f64>, f64, usize)>,
    /// The best point's scenario file, when there is a feasible point.
    pub best_scenario: Option<PathBuf>,
    pub csv: PathBuf,
    /// Every evaluation's cost, in evaluation order (penalised ones at or
    /// above [`PENALTY`]): what the convergence figure draws.
    pub costs: Vec<f64>,
    pub wall_s: f64,
}

/// Particles of the swarm for `dims` varied names **\[choice\]**: 5 per
/// name, at least 6, so that a budget of 60 on two names is six generations.
pub fn particles(dims: usize, budget: usize) -> usize {
    (5 * dims).max(6).min(budget)
}

/// The swarm searches each name in `u` over `[-0.5, 1.5]`, folded into the
/// box as `low + (high - low) * reflect(u)` **\[choice\]**: argmin's swarm
/// clamps a particle that leaves its bounds to them, and particles then
/// pile up on the box's faces and corners; folded, one that flies past a
/// face comes back inside, and the faces are still reached exactly. Uniform
/// in `u` is uniform in the box.
fn reflect(u: f64) -> f64 {
    if u < 0.0 {
        (-u).min(1.0)
    } else if u > 1.0 {
        (2.0 - u).max(0.0)
    } else {
        u
    }
}

/// The value text a point's value is set and recorded with (round-trip exact).
fn text(v: f64) -> String {
    format!("{v:?}")
}

struct Record {
    cost: f64,
    verdict: String,
}

/// The problem argmin sees: runs each generation in parallel, writes rows,
/// reuses rows already written.
struct Problem<'a> {
    args: &'a OptimizeArgs,
    names: Vec<&'a str>,
    pool: rayon::ThreadPool,
    done: HashMap<Vec<String>, Record>,
    state: Mutex<State>,
    progress: &'a dyn crate::Progress,
}

struct State {
    file: std::fs::File,
    /// Evaluations proposed so far (the next one's number).
    next: usize,
    reused: usize,
    /// Points proposed again in this run, not run again.
    repeated: usize,
    failed: usize,
    /// `(evaluation, values, cost)`, in the order they finished.
    seen: Vec<(usize, Vec<f64>, f64)>,
    error: Option<String>,
    best: f64,
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        Ok(self.bulk_cost(std::slice::from_ref(p))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Vec<f64>> + SyncAlias,
        f64: argmin::core::SendAlias,
        Self: SyncAlias,
    {
        let first = {
            let mut s = self.state.lock().map_err(|_| anyhow("a worker panicked"))?;
            let n = s.next;
            s.next += params.len();
            n
        };
        let generation = first / params.len().max(1);
        let points: Vec<&Vec<f64>> = params.iter().map(|p| p.borrow()).collect();
        let costs: Vec<f64> = self.pool.install(|| {
            points
                .par_iter()
                .enumerate()
                .map(|(i, p)| self.evaluate(first + i, generation, p))
                .collect()
        });
        let s = self.state.lock().map_err(|_| anyhow("a worker panicked"))?;
        if let Some(e) = &s.error {
            return Err(anyhow(e));
        }
        Ok(costs)
    }
}

fn anyhow(m: &str) -> ArgminError {
    ArgminError::msg(m.to_string())
}

impl Problem<'_> {
    fn evaluate(&self, index: usize, generation: usize, p: &[f64]) -> f64 {
        let values: Vec<f64> = p
            .iter()
            .zip(&self.args.vary)
            .map(|(u, v)| v.low + (v.high - v.low) * reflect(*u))
            .collect();
        let point: Vec<String> = values.iter().map(|v| text(*v)).collect();
        let known = self
            .done
            .get(&point)
            .map(|r| (r.cost, r.verdict == "failed"));
        // The same point proposed again in this run (a swarm that
        // converged) is not run twice either.
        let again = || {
            let s = self.state.lock().ok()?;
            let (_, _, c) = s.seen.iter().find(|(_, v, _)| *v == values)?;
            Some((*c, *c >= FAILED_COST))
        };
        if let Some((c, failed)) = known.or_else(again) {
            if let Ok(mut s) = self.state.lock() {
                s.reused += usize::from(known.is_some());
                s.repeated += usize::from(known.is_none());
                s.failed += usize::from(failed);
                s.seen.push((index, values, c));
                s.best = s.best.min(c);
            }
            self.progress.advance(1);
            return c;
        }
        let start = Instant::now();
        let outcome = sweep::run_point(&self.args.base, &self.names, &point);
        let wall = start.elapsed().as_secs_f64();
        let (c, verdict, value) = cost(&outcome, &self.args.objective, &self.args.constraints);
        let mut cols = vec![index.to_string(), generation.to_string()];
        cols.extend(point.iter().cloned());
        cols.push(text(c));
        cols.push(verdict.as_str().into());
        cols.push(value.map_or(String::new(), text));
        let line = format!("{},{}", cols.join(","), sweep::csv_row(&[], &outcome, wall));
        if let Ok(mut s) = self.state.lock() {
            let written = s
                .file
                .write_all(line.as_bytes())
                .and_then(|_| s.file.flush());
            if let Err(e) = written
                && s.error.is_none()
            {
                s.error = Some(format!("cannot write a row to the evaluations file: {e}"));
            }
            s.failed += usize::from(verdict == Verdict::Failed);
            s.seen.push((index, values, c));
            s.best = s.best.min(c);
            if s.best < PENALTY {
                self.progress.note(&format!("best cost {:.6}", s.best));
            }
        }
        self.progress.advance(1);
        c
    }
}

/// The header of `evaluations.csv` for these names.
pub fn header(names: &[&str]) -> String {
    let mut cols = vec!["evaluation".to_string(), "generation".to_string()];
    cols.extend(names.iter().map(|n| n.to_string()));
    cols.extend(["cost", "verdict", "objective"].map(String::from));
    cols.extend(sweep::measure_columns());
    cols.join(",") + "\n"
}

/// The record of what an output folder is the result of.
fn record(args: &OptimizeArgs) -> String {
    let mut t = toml::Table::new();
    t.insert("seed".into(), toml::Value::Integer(args.seed as i64));
    t.insert(
        "objective".into(),
        toml::Value::String(args.objective.describe()),
    );
    t.insert(
        "constraints".into(),
        toml::Value::Array(
            args.constraints
                .iter()
                .map(|c| toml::Value::String(c.describe()))
                .collect(),
        ),
    );
    t.insert(
        "vary".into(),
        toml::Value::Array(
            args.vary
                .iter()
                .map(|v| toml::Value::String(format!("{}={:?}:{:?}", v.name, v.low, v.high)))
                .collect(),
        ),
    );
    t.insert(
        "base_scenario".into(),
        toml::Value::String(args.base.to_toml()),
    );
    format!(
        "# The optimisation that wrote evaluations.csv beside this file; a rerun must match it.\n{}",
        toml::to_string(&t).unwrap_or_default()
    )
}

/// Read the rows already in `path` (dropping a torn last line), or create
/// it with its header.
fn open_rows(
    path: &Path,
    head: &str,
    n_names: usize,
) -> Result<(std::fs::File, HashMap<Vec<String>, Record>), String> {
    let shown = path.display();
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
    let whole = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut done = HashMap::new();
    if whole == 0 {
        if !head.as_bytes().starts_with(&bytes) {
            return Err(format!(
                "{shown} exists and is not an evaluations file of this optimisation; choose another --out or remove it"
            ));
        }
        file.set_len(0)
            .and_then(|_| file.write_all(head.as_bytes()))
            .and_then(|_| file.flush())
            .map_err(|e| format!("cannot write {shown}: {e}"))?;
        return Ok((file, done));
    }
    let text = std::str::from_utf8(&bytes[..whole])
        .map_err(|_| format!("{shown} is not a text file; choose another --out or remove it"))?;
    let mut lines = text.lines();
    if lines.next().map(|h| format!("{h}\n")).as_deref() != Some(head) {
        return Err(format!(
            "{shown}:1: another header than this optimisation's (other --vary names?); choose another --out or remove it"
        ));
    }
    let n_cols = 2 + n_names + 3 + sweep::measure_columns().len();
    for (i, line) in lines.enumerate() {
        let fields = sweep::split_csv_line(line);
        let cost = fields.get(2 + n_names).and_then(|c| c.parse::<f64>().ok());
        let (true, Some(cost)) = (fields.len() == n_cols, cost) else {
            return Err(format!(
                "{shown}:{}: not a row of this optimisation (edited?); choose another --out or remove it",
                i + 2
            ));
        };
        done.insert(
            fields[2..2 + n_names].to_vec(),
            Record {
                cost,
                verdict: fields[3 + n_names].clone(),
            },
        );
    }
    if whole < bytes.len() {
        file.set_len(whole as u64)
            .map_err(|e| format!("cannot drop the torn last line of {shown}: {e}"))?;
    }
    use std::io::Seek;
    file.seek(std::io::SeekFrom::End(0))
        .map_err(|e| format!("cannot write {shown}: {e}"))?;
    Ok((file, done))
}

/// Check the arguments before anything runs (names, keys, budget): the
/// error is an input error's message.
pub fn check(args: &OptimizeArgs) -> Result<(), String> {
    if args.vary.is_empty() {
        return Err("optimize needs at least one --vary NAME=LOW:HIGH".into());
    }
    let known = settable_names_of(&args.base.model);
    for (i, v) in args.vary.iter().enumerate() {
        if !known.contains(&v.name) {
            let hint = boxfish_model_spec::nearest(&v.name, known.iter().map(String::as_str))
                .map_or_else(
                    || "; `boxfish simulate --help` lists the names".to_string(),
                    |n| format!("; did you mean `{n}`?"),
                );
            return Err(format!(
                "--vary {}: unknown name `{}`{hint}",
                v.name, v.name
            ));
        }
        if args.vary[..i].iter().any(|w| w.name == v.name) {
            return Err(format!("--vary names `{}` twice", v.name));
        }
    }
    check_key(args.objective.key(), "--objective")?;
    for c in &args.constraints {
        check_key(&c.key, &format!("--constraint {}", c.describe()))?;
    }
    if args.budget < 2 {
        return Err(format!("--budget {}: at least 2 evaluations", args.budget));
    }
    Ok(())
}

/// Run an optimisation into its folder; `progress` is told of each evaluation.
pub fn run_optimize(
    args: &OptimizeArgs,
    progress: &dyn crate::Progress,
) -> Result<OptimizeReport, String> {
    check(args)?;
    let started = Instant::now();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create the folder {}: {e}", args.out.display()))?;
    let names: Vec<&str> = args.vary.iter().map(|v| v.name.as_str()).collect();
    let csv = args.out.join("evaluations.csv");
    let (file, done) = open_rows(&csv, &header(&names), names.len())?;
    let record_path = args.out.join("optimize.toml");
    let rec = record(args);
    if let Ok(old) = std::fs::read_to_string(&record_path)
        && old != rec
        && !done.is_empty()
    {
        return Err(format!(
            "{} records another optimisation (base scenario, --vary, --objective, --constraint or --seed differ); choose another --out or remove the folder",
            record_path.display()
        ));
    }
    crate::record::write_atomically(&record_path, |w| w.write_all(rec.as_bytes()))
        .map_err(|e| format!("cannot write {}: {e}", record_path.display()))?;

    let n_particles = particles(names.len(), args.budget);
    let generations = args.budget / n_particles;
    let jobs = if args.jobs == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        args.jobs
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| format!("cannot start {jobs} worker threads: {e}"))?;
    let problem = Problem {
        args,
        names: names.clone(),
        pool,
        done,
        state: Mutex::new(State {
            file,
            next: 0,
            reused: 0,
            repeated: 0,
            failed: 0,
            seen: Vec::new(),
            error: None,
            best: f64::INFINITY,
        }),
        progress,
    };
    let lower: Vec<f64> = vec![-0.5; args.vary.len()];
    let upper: Vec<f64> = vec![1.5; args.vary.len()];
    let solver: ParticleSwarm<Vec<f64>, f64, _> = ParticleSwarm::new((lower, upper), n_particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(args.seed));
    progress.start("optimize", (n_particles * generations) as u64);
    let result = Executor::new(problem, solver)
        .configure(|s| s.max_iters((generations - 1) as u64))
        .run();
    progress.finish();
    let result = result.map_err(|e| e.to_string())?;
    let problem = result
        .problem
        .problem
        .ok_or_else(|| "the optimiser lost its problem (a bug)".to_string())?;
    let state = problem
        .state
        .into_inner()
        .map_err(|_| "a worker panicked".to_string())?;
    let mut seen = state.seen;
    seen.sort_by_key(|(i, _, _)| *i);
    let best = seen
        .iter()
        .filter(|(_, _, c)| *c < PENALTY)
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(i, v, c)| (v.clone(), *c, *i));
    let mut best_scenario = None;
    if let Some((values, _, index)) = &best {
        let mut sc = args.base.clone();
        for (n, v) in names.iter().zip(values) {
            sc.set(n, &text(*v)).map_err(|e| e.to_string())?;
        }
        sc.name = format!("{}-best", args.base.name);
        sc.description = format!(
            "boxfish optimize {}: evaluation {index}, {}",
            args.objective.describe(),
            names
                .iter()
                .zip(values)
                .map(|(n, v)| format!("{n} = {v:.6}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let path = args.out.join("best.toml");
        crate::record::write_atomically(&path, |w| w.write_all(sc.to_toml().as_bytes()))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        best_scenario = Some(path);
    }
    let costs: Vec<f64> = seen.iter().map(|(_, _, c)| *c).collect();
    Ok(OptimizeReport {
        evaluations: seen.len(),
        reused: state.reused,
        repeated: state.repeated,
        particles: n_particles,
        generations,
        failed: state.failed,
        best,
        best_scenario,
        csv,
        costs,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_flags() {
        assert_eq!(
            parse_vary("f=0.5:3").unwrap(),
            Vary {
                name: "f".into(),
                low: 0.5,
                high: 3.0
            }
        );
        assert!(parse_vary("f=3:0.5").is_err());
        assert!(parse_vary("f=0.5").is_err());
        assert!(parse_vary("f=a:3").is_err());
        assert_eq!(
            parse_objective("speed").unwrap(),
            Objective::Maximize("mean_speed".into())
        );
        assert_eq!(
            parse_objective("cost-of-transport").unwrap(),
            Objective::Minimize("cost_of_transport".into())
        );
        assert_eq!(
            parse_objective("radius=1.5").unwrap(),
            Objective::Target {
                key: "turning_radius".into(),
                value: 1.5
            }
        );
        assert_eq!(
            parse_objective("min:sway").unwrap(),
            Objective::Minimize("sway".into())
        );
        assert!(parse_objective("fast").is_err());
        let c = parse_constraint("mean_thrust<=0.2").unwrap();
        assert!(c.at_most && c.key == "mean_thrust" && c.value == 0.2);
        assert!(!parse_constraint("mean_speed >= 0.1").unwrap().at_most);
        assert!(parse_constraint("mean_speed<0.1").is_err());
    }

    #[test]
    fn keys_come_from_the_summary_and_the_sweep_row() {
        let keys = available_keys();
        for k in [
            "mean_speed",
            "turning_radius",
            "yaw_p2p",
            "mean_speed_m_s",
            "sway_m",
        ] {
            assert!(keys.iter().any(|x| x == k), "{k} in {keys:?}");
        }
        assert!(!keys.iter().any(|x| x == "status" || x == "wall_s"));
    }
}
