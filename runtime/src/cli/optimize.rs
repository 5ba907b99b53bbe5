//! `boxfish optimize`: a particle-swarm search of gait or model values, its
//! evaluations, best scenario and convergence plot.

use std::path::{Path, PathBuf};

use clap::Args;

use super::CliError;
use super::base::BaseArgs;
use super::output::{print_out, throughput};
use super::progress::TerminalProgress;
use super::view::{check_page_path, write_page};
use boxfish::optimize::{OptimizeArgs, OptimizeReport};
use boxfish::run;
use boxfish::view::{self, SampleTable};

/// The page of a finished search: its evaluations and, when one was
/// feasible, the best gait run again with every sample.
fn optimize_page(path: &Path, args: &OptimizeArgs, r: &OptimizeReport) -> Result<String, CliError> {
    let best_run = match &r.best_scenario {
        Some(best) => {
            let sc = run::load_scenario(&run::Request {
                scenario: Some(best.display().to_string()),
                ..Default::default()
            })?;
            let out = run::simulate_scenario(&sc).map_err(|e| {
                CliError::Failed(format!(
                    "the best gait ({}) did not run again: {e}",
                    best.display()
                ))
            })?;
            let table = SampleTable::from_rows(&sc.model, &out.rows);
            let cx = view::run_page::run_context(&sc, Some(&out.summary), "the best gait")
                .map_err(CliError::Failed)?;
            Some(view::run_data(&cx, &table).map_err(CliError::Failed)?)
        }
        None => None,
    };
    let text = std::fs::read_to_string(&r.csv)
        .map_err(|e| CliError::Failed(format!("cannot read {}: {e}", r.csv.display())))?;
    let cx = view::optimize_page::OptimizeContext {
        objective: args.objective.describe(),
        vary: &args.vary,
        best_run,
    };
    let data = view::optimize_page::optimize_data(&cx, &r.csv.display().to_string(), &text)
        .map_err(CliError::Failed)?;
    let title = format!("boxfish optimize: {}", args.base.name);
    write_page(path, &view::html(&title, &args.objective.describe(), &data))
}

#[derive(Args, Debug, Clone)]
pub struct OptimizeCliArgs {
    #[command(flatten)]
    pub base: BaseArgs,
    /// One searched name and its bounds, e.g. `f=0.5:3`; repeatable.
    #[arg(long, value_name = "NAME=LOW:HIGH", required = true)]
    pub vary: Vec<String>,
    /// `speed` (maximise mean_speed), `cost-of-transport`, `radius=R` (m), or `max:KEY`, `min:KEY`, `KEY=VALUE`.
    #[arg(long, value_name = "GOAL", required = true)]
    pub objective: String,
    /// A bound on a measure, `KEY<=VALUE` or `KEY>=VALUE`; repeatable.
    #[arg(long, value_name = "KEY<=VALUE")]
    pub constraint: Vec<String>,
    /// Most simulations (whole generations of the swarm).
    #[arg(long, value_name = "N", default_value_t = 60)]
    pub budget: usize,
    /// Runs at a time within a generation (default and 0: one per CPU core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Seed of the swarm (a rerun with the same seed reuses the folder's rows).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Output folder: evaluations.csv, best.toml, convergence.png/.svg, optimize.toml.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: PathBuf,
    /// Write the search as a page to open in a browser: the convergence,
    /// the evaluated points in the varied box and the best gait's run.
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
}

pub(super) fn optimize_command(a: &OptimizeCliArgs) -> Result<(), CliError> {
    use boxfish::optimize;
    let base = a.base.scenario()?;
    let vary = a
        .vary
        .iter()
        .map(|v| optimize::parse_vary(v))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::Input)?;
    let objective = optimize::parse_objective(&a.objective).map_err(CliError::Input)?;
    let constraints = a
        .constraint
        .iter()
        .map(|c| optimize::parse_constraint(c))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::Input)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::Input(format!(
            "--out {}: exists and is not a folder",
            a.out.display()
        )));
    }
    let args = optimize::OptimizeArgs {
        base,
        vary,
        objective,
        constraints,
        budget: a.budget,
        jobs: a.jobs.unwrap_or(0),
        seed: a.seed,
        out: a.out.clone(),
    };
    optimize::check(&args).map_err(CliError::Input)?;
    check_page_path(a.html.as_deref())?;
    let r = optimize::run_optimize(&args, &TerminalProgress::new()).map_err(CliError::Failed)?;
    let convergence = boxfish::figures::convergence_figure(
        &args.out.join("convergence"),
        &args.objective.describe(),
        &r.costs,
        optimize::PENALTY,
    )
    .map_err(CliError::Failed)?;
    let simulated = r.evaluations - r.reused - r.repeated;
    let mut text = format!(
        "optimize: {} evaluations ({} particles x {} generations), {simulated} simulated, {} reused from {}, {} proposed twice, {} failed\n{}\n",
        r.evaluations,
        r.particles,
        r.generations,
        r.reused,
        r.csv.display(),
        r.repeated,
        r.failed,
        throughput(simulated, r.wall_s)
    );
    let mut files: Vec<String> = r
        .best_scenario
        .iter()
        .chain(&convergence)
        .map(|p| p.display().to_string())
        .collect();
    if let Some(path) = &a.html {
        files.push(optimize_page(path, &args, &r)?);
    }
    match &r.best {
        Some((values, cost, index)) => {
            let point: Vec<String> = args
                .vary
                .iter()
                .zip(values)
                .map(|(v, x)| format!("{} = {x:.6}", v.name))
                .collect();
            text.push_str(&format!(
                "  best: evaluation {index}, {}, cost {cost:.6} ({})\n  wrote {}\n",
                point.join(", "),
                args.objective.describe(),
                files.join(", ")
            ));
            print_out(&text)
        }
        None => {
            print_out(&text)?;
            Err(CliError::Failed(format!(
                "no evaluation was feasible (every run failed, did not settle or broke a constraint; see {})",
                r.csv.display()
            )))
        }
    }
}
