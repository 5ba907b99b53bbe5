//! `boxfish optimize`: a particle-swarm search of gait or model values, its
//! evaluations, best scenario and convergence plot.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::base::BaseArgs;
use super::output::{print_out, throughput};
use super::progress::TerminalProgress;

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
    let files: Vec<String> = r
        .best_scenario
        .iter()
        .chain(&convergence)
        .map(|p| p.display().to_string())
        .collect();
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
