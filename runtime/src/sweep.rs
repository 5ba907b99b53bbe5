//! Parameter sweeps (placeholder: being written).

use std::path::PathBuf;

use crate::scenario::Scenario;

/// What `boxfish sweep` asks for.
#[derive(Debug, Clone)]
pub struct SweepArgs {
    /// The scenario every run starts from.
    pub base: Scenario,
    /// `(NAME, values as text)` per `--grid NAME=VALUES`, in command-line order.
    pub grid: Vec<(String, Vec<String>)>,
    pub out: PathBuf,
    pub jobs: usize,
    /// `Some((i, n))`: run only the i-th (1-based) of n disjoint parts.
    pub shard: Option<(usize, usize)>,
    /// Show a progress bar (only on a terminal).
    pub progress: bool,
}

/// Counts of a finished sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepReport {
    pub total: usize,
    pub skipped: usize,
    pub ran: usize,
    pub failed: usize,
}

/// Parse `NAME=VALUES`, VALUES being `start:stop:step` or `a,b,c`.
pub fn parse_grid(spec: &str) -> Result<(String, Vec<String>), String> {
    Err(format!("sweeps are not implemented yet (`{spec}`)"))
}

/// Run a sweep.
pub fn run_sweep(args: &SweepArgs) -> Result<SweepReport, String> {
    Err(format!("sweeps are not implemented yet ({} grid axes)", args.grid.len()))
}
