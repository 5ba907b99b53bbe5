//! `boxfish figures`: the paper's figures into a folder.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::output::print_out;
use super::progress::TerminalProgress;

#[derive(Args, Debug, Clone)]
pub struct FiguresArgs {
    /// Folder to write the figures into (created if missing).
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
}

pub(super) fn figures_command(a: &FiguresArgs) -> Result<(), CliError> {
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::Input(format!(
            "--out {}: exists and is not a folder",
            a.out.display()
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| {
        CliError::Failed(format!("cannot create the folder {}: {e}", a.out.display()))
    })?;
    let files = boxfish::figures::write_figures(&a.out, &TerminalProgress::new())
        .map_err(CliError::Failed)?;
    let mut text = String::new();
    for f in files {
        text.push_str(&format!("{}\n", f.display()));
    }
    print_out(&text)
}
