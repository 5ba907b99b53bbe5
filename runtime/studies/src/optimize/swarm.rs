//! The search: argmin's particle swarm over the box folded into `[-0.5,
//! 1.5]` per name, each generation's points run in parallel batches on
//! lanes (each particle's run bit for bit its run alone), rows written as
//! their batch finishes and rows already written reused.

use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use argmin::core::{CostFunction, Error as ArgminError, Executor, SyncAlias};
use argmin::solver::particleswarm::ParticleSwarm;
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use rayon::prelude::*;

use crate::optimize::args::{OptimizeArgs, check};
use crate::optimize::evaluations::{Record, header, open_rows, record, row, text, write_best};
use crate::optimize::objective::{FAILED_COST, PENALTY, Verdict, cost};
use crate::sweep::parallel::LANE_BATCH;
use crate::sweep::point::{Outcome, run_batch};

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
        // The particles already known cost nothing, and a point proposed
        // twice in the generation runs once (the second particle is its
        // twin's repeat). The others run in batches on lanes, the batches
        // in parallel, one per worker (a sweep's batch at most).
        let mut costs = vec![f64::NAN; params.len()];
        let mut pending: Vec<Pending> = Vec::new();
        let mut twins = Vec::new();
        for (i, p) in params.iter().enumerate() {
            let (values, point) = self.point(p.borrow());
            if let Some(c) = self.known(first + i, &values, &point) {
                costs[i] = c;
            } else if let Some(k) = pending.iter().position(|(_, v, _)| *v == values) {
                twins.push((i, k));
            } else {
                pending.push((i, values, point));
            }
        }
        let workers = self.pool.current_num_threads().max(1);
        let size = pending.len().div_ceil(workers).clamp(1, LANE_BATCH);
        let ran: Vec<Vec<(usize, f64)>> = self.pool.install(|| {
            pending
                .par_chunks(size)
                .map(|batch| self.run(first, generation, batch))
                .collect()
        });
        for (i, c) in ran.into_iter().flatten() {
            costs[i] = c;
        }
        for (i, k) in twins {
            let (twin, values, _) = &pending[k];
            costs[i] = costs[*twin];
            self.count(
                first + i,
                values,
                (costs[i], costs[i] >= FAILED_COST),
                false,
            );
        }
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

/// A particle to run: its place in the generation, its values and their
/// text.
type Pending = (usize, Vec<f64>, Vec<String>);

impl Problem<'_> {
    /// A particle's values (the box's fold of `p`) and their text.
    fn point(&self, p: &[f64]) -> (Vec<f64>, Vec<String>) {
        let values: Vec<f64> = p
            .iter()
            .zip(&self.args.vary)
            .map(|(u, v)| v.low + (v.high - v.low) * reflect(*u))
            .collect();
        let point = values.iter().map(|v| text(*v)).collect();
        (values, point)
    }

    /// The cost of evaluation `index` at `values` where it is already
    /// known: a row of the file, or a point this run already ran.
    fn known(&self, index: usize, values: &[f64], point: &[String]) -> Option<f64> {
        let known = self
            .done
            .get(point)
            .map(|r| (r.cost, r.verdict == "failed"));
        // The same point proposed again in this run (a swarm that
        // converged) is not run twice either.
        let again = || {
            let s = self.state.lock().ok()?;
            let (_, _, c) = s.seen.iter().find(|(_, v, _)| v == values)?;
            Some((*c, *c >= FAILED_COST))
        };
        let (c, failed) = known.or_else(again)?;
        self.count(index, values, (c, failed), known.is_some());
        Some(c)
    }

    /// Count evaluation `index`, not run: its point's cost `c` (and
    /// whether its run failed) is the file's (`from_file`) or that of a
    /// point this run ran.
    fn count(&self, index: usize, values: &[f64], (c, failed): (f64, bool), from_file: bool) {
        if let Ok(mut s) = self.state.lock() {
            s.reused += usize::from(from_file);
            s.repeated += usize::from(!from_file);
            s.failed += usize::from(failed);
            s.seen.push((index, values.to_vec(), c));
            s.best = s.best.min(c);
        }
        self.progress.advance(1);
    }

    /// Run a batch of particles of the generation that starts at
    /// evaluation `first` side by side, write their rows, and give each
    /// one's place and cost.
    fn run(&self, first: usize, generation: usize, batch: &[Pending]) -> Vec<(usize, f64)> {
        let start = Instant::now();
        let points: Vec<&[String]> = batch.iter().map(|(_, _, p)| p.as_slice()).collect();
        let outcomes = run_batch(&self.args.base, &self.names, &points, true);
        let wall = start.elapsed().as_secs_f64() / batch.len() as f64;
        batch
            .iter()
            .zip(outcomes)
            .map(|((i, values, point), outcome)| {
                let c = self.write(first + i, generation, values, point, &outcome, wall);
                (*i, c)
            })
            .collect()
    }

    /// Judge evaluation `index`'s outcome, write its row, and give its cost.
    fn write(
        &self,
        index: usize,
        generation: usize,
        values: &[f64],
        point: &[String],
        outcome: &Outcome,
        wall: f64,
    ) -> f64 {
        let judged = cost(outcome, &self.args.objective, &self.args.constraints);
        let (c, verdict, _) = judged;
        let line = row(index, generation, point, judged, outcome, wall);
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
            s.seen.push((index, values.to_vec(), c));
            s.best = s.best.min(c);
            if s.best < PENALTY {
                self.progress.note(&format!("best cost {:.6}", s.best));
            }
        }
        self.progress.advance(1);
        c
    }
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
    let best_scenario = match &best {
        Some((values, _, index)) => Some(write_best(args, &names, values, *index)?),
        None => None,
    };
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
