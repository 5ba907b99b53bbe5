//! `boxfish sweep`: a scenario over a grid of values, one CSV row per run
//! (`--shard I/N` for part of the grid; `sweep merge` joins the parts).

use std::path::PathBuf;

use clap::{Args, Subcommand};

use boxfish::sweep::{self, SweepArgs};

use super::CliError;
use super::base::BaseArgs;
use super::merge::{MergeArgs, merge_command};
use super::output::{check_output_path, print_out, say, throughput};
use super::progress::TerminalProgress;
use super::view::{check_page_path, write_page};
use boxfish::view;

#[derive(Args, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepCliArgs {
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    #[command(flatten)]
    pub base: BaseArgs,
    /// One axis of the grid: `NAME=start:stop:step` or `NAME=a,b,c`; repeatable (the grid is their product).
    #[arg(long, value_name = "NAME=VALUES", required = true)]
    pub grid: Vec<String>,
    /// The CSV file of results, one row per run.
    #[arg(long, value_name = "FILE.csv", required = true)]
    pub out: Option<PathBuf>,
    /// Runs at a time (default and 0: one per CPU core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only part I of N disjoint parts of the grid (1-based), e.g. `--shard 2/4`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Run every point alone. By default points that can share lanes (the
    /// same robot and solver settings) run side by side, four or eight at
    /// a time (the CPU's vector width) with SIMD arithmetic, each with its own steps; every row is the same
    /// either way, bit for bit (docs/performance.md measures the gain).
    #[arg(long)]
    pub alone: bool,
    /// Write the sweep as a page to open in a browser: any measure over the
    /// grid, and each point's row and the command that reruns it.
    #[arg(long, value_name = "FILE.html")]
    pub html: Option<PathBuf>,
}

#[derive(Subcommand, Debug, Clone)]
pub enum SweepAction {
    /// Join the CSVs of a sweep's shards (`--shard I/N` runs) into one,
    /// every grid point once, after checking they are shards of one sweep.
    Merge(MergeArgs),
}

/// `I/N` with 1 <= I <= N.
fn parse_shard(text: &str) -> Result<(usize, usize), CliError> {
    let bad = || {
        CliError::Input(format!(
            "--shard `{text}`: expected I/N with 1 <= I <= N, e.g. `--shard 2/4`"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

pub(super) fn sweep_command(a: &SweepCliArgs) -> Result<(), CliError> {
    if let Some(SweepAction::Merge(m)) = &a.action {
        return merge_command(m);
    }
    let Some(out) = a.out.clone() else {
        return Err(CliError::Input("sweep needs --out FILE.csv".into()));
    };
    let base = a.base.scenario()?;
    // Unknown names are input errors here; a bad value becomes a failed row
    // of the sweep, which goes on.
    let grid = sweep::grid_axes(&a.grid, &base).map_err(CliError::Input)?;
    check_output_path(&out, "--out")?;
    check_page_path(a.html.as_deref())?;
    let jobs = a.jobs.unwrap_or(0);
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let args = SweepArgs {
        base,
        grid,
        out,
        jobs,
        shard,
        lanes: !a.alone,
    };
    let start = std::time::Instant::now();
    let report = sweep::run_sweep(&args, &TerminalProgress::new()).map_err(CliError::Failed)?;
    let wall = start.elapsed().as_secs_f64();
    let wrote = match &a.html {
        Some(path) => {
            let text = std::fs::read_to_string(&args.out).map_err(|e| {
                CliError::Failed(format!("cannot read {}: {e}", args.out.display()))
            })?;
            let cx = view::sweep_page::SweepContext {
                axes: &args.grid,
                rerun: a.base.simulate_command(),
            };
            let data = view::sweep_page::sweep_data(&cx, &args.out.display().to_string(), &text)
                .map_err(CliError::Failed)?;
            let title = format!("boxfish sweep: {}", args.base.name);
            let page = view::html(&title, &args.base.description, &data);
            Some(write_page(path, &page)?)
        }
        None => None,
    };
    print_out(&format!(
        "sweep: {} grid points, {} ran, {} skipped (already in {}), {} failed, {} not settled\n{}\n",
        report.total,
        report.ran,
        report.skipped,
        args.out.display(),
        report.failed,
        report.unsettled,
        throughput(report.ran, wall)
    ))?;
    if let Some(line) = wrote {
        say(&format!("wrote {line}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_parsing() {
        assert_eq!(parse_shard("2/4"), Ok((2, 4)));
        for bad in ["0/4", "5/4", "2", "a/b", "1/0", ""] {
            assert!(matches!(parse_shard(bad), Err(CliError::Input(_))), "{bad}");
        }
    }
}
