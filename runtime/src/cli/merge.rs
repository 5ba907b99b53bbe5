//! `boxfish sweep merge`: the CSVs of a sweep's shards joined into one.

use std::path::PathBuf;

use clap::Args;

use boxfish::sweep;

use super::CliError;
use super::output::check_output_path;

#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shards' CSV files (each with its STEM.sweep.toml beside it).
    #[arg(value_name = "SHARD.csv", required = true)]
    pub shards: Vec<PathBuf>,
    /// The joined CSV.
    #[arg(long, value_name = "ALL.csv")]
    pub out: PathBuf,
}

pub(super) fn merge_command(a: &MergeArgs) -> Result<(), CliError> {
    check_output_path(&a.out, "--out")?;
    if a.shards.contains(&a.out) {
        return Err(CliError::Input(format!(
            "--out {} is one of the shards",
            a.out.display()
        )));
    }
    let r = sweep::merge(&a.shards, &a.out).map_err(CliError::Input)?;
    eprintln!(
        "merged {} shards: {} rows, every grid point once, into {}",
        r.shards,
        r.rows,
        a.out.display()
    );
    Ok(())
}
