//! The `boxfish` command line: argument parsing (clap) and the subcommands,
//! one file each.
//!
//! Exit status: 0 on success, 2 for an input error (a bad flag, name, value,
//! scenario file or output path, found before anything runs), 1 when a run
//! fails (numerically, or a file cannot be written) or `verify` finds a
//! mismatch.
//!
//! - `mod.rs`: the clap `Cli` and `Command`, parsing and dispatch;
//! - `error.rs`: `CliError` and its exit status;
//! - `help.rs`: the long help texts (`--help`, `simulate --help`);
//! - `output.rs`: standard output and error, output paths and files;
//! - `progress.rs`: the progress bars on a terminal;
//! - `base.rs`: the scenario a sweep or an optimisation starts from, and `--preset`;
//! - one file per subcommand, its arguments and its handler: `simulate.rs`,
//!   `verify.rs`, `equations.rs`, `sweep.rs` (with `merge.rs`), `optimize.rs`,
//!   `figures.rs`, `view.rs` (`boxfish view` and every `--html`),
//!   `export.rs`, `import.rs` (MJCF and URDF out and in).

mod base;
mod equations;
mod error;
mod export;
mod figures;
mod help;
mod import;
mod merge;
mod optimize;
mod output;
mod progress;
mod simulate;
mod sweep;
mod verify;
mod view;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use equations::EquationsArgs;
pub use error::CliError;
use export::ExportArgs;
use figures::FiguresArgs;
use help::{ABOUT, LONG_ABOUT};
use import::ImportArgs;
use optimize::OptimizeCliArgs;
use output::say;
use simulate::SimulateArgs;
use sweep::SweepCliArgs;
use verify::VerifyArgs;
use view::ViewArgs;

#[derive(Parser, Debug)]
#[command(name = "boxfish", version, about = ABOUT, long_about = LONG_ABOUT)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate a gait: a built-in scenario or a scenario file, with overrides.
    Simulate(SimulateArgs),
    /// Check the generated equations against the numeric reference at random states.
    Verify(VerifyArgs),
    /// Print the generated equations (Markdown with LaTeX math) or their Rust source.
    Equations(EquationsArgs),
    /// Run a scenario over a grid of parameter values, one CSV row per run.
    Sweep(SweepCliArgs),
    /// Search a box of gait or model values for the best objective (particle swarm), one CSV row per run.
    Optimize(OptimizeCliArgs),
    /// Write the paper's figures (PNG and SVG).
    Figures(FiguresArgs),
    /// Turn a run's CSV (and the scenario beside it) into a page to open in a browser.
    View(ViewArgs),
    /// Write a model's rigid robot as MJCF (MuJoCo) or URDF.
    Export(ExportArgs),
    /// Turn a URDF into a spec file (the rigid robot; add its force laws).
    Import(ImportArgs),
}

/// The clap command with the help that depends on the model (settable names).
pub fn command() -> clap::Command {
    Cli::command().mut_subcommand("simulate", |c| c.after_long_help(help::simulate_help()))
}

/// Parse arguments (clap's own errors exit with status 2, `--help` with 0).
pub fn parse_from<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let matches = command().try_get_matches_from(args)?;
    Cli::from_arg_matches(&matches)
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = match parse_from(std::env::args_os()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            say(&format!("error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => {
            simulate::simulate_command(&SimulateArgs::default())?;
            say("(`boxfish --help` lists the commands; `boxfish simulate --help` the settings.)");
            Ok(())
        }
        Some(Command::Simulate(a)) => simulate::simulate_command(&a),
        Some(Command::Verify(a)) => verify::verify_command(&a),
        Some(Command::Equations(a)) => equations::equations_command(&a),
        Some(Command::Sweep(a)) => sweep::sweep_command(&a),
        Some(Command::Optimize(a)) => optimize::optimize_command(&a),
        Some(Command::Figures(a)) => figures::figures_command(&a),
        Some(Command::View(a)) => view::view_command(&a),
        Some(Command::Export(a)) => export::export_command(&a),
        Some(Command::Import(a)) => import::import_command(&a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clap_definition_is_consistent() {
        command().debug_assert();
    }
}
