//! `--html FILE` of `simulate`, `sweep` and `optimize`, and `boxfish view`:
//! the browser pages of a run, a sweep and an optimisation
//! (`boxfish-view`).

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;

use boxfish::record::{self, Summary};
use boxfish::run;
use boxfish::scenario::Scenario;
use boxfish::view::{self, SampleTable};

use super::CliError;
use super::output::{check_output_path, say, write_file};

#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// A run's CSV file (`simulate --out`); its scenario is read from
    /// STEM.scenario.toml beside it.
    #[arg(value_name = "RUN.csv")]
    pub csv: PathBuf,
    /// The page to write.
    #[arg(long, value_name = "FILE.html", required = true)]
    pub out: PathBuf,
    /// The run's summary (`simulate --summary FILE.json`), shown in the page's panel.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
}

/// The page's path must be writable before anything runs.
pub(super) fn check_page_path(path: Option<&Path>) -> Result<(), CliError> {
    match path {
        Some(p) => check_output_path(p, "--html"),
        None => Ok(()),
    }
}

/// Write `page` to `path`; the line that says so.
pub(super) fn write_page(path: &Path, page: &str) -> Result<String, CliError> {
    write_file(path, "page", |w| w.write_all(page.as_bytes()))?;
    Ok(format!(
        "{} ({:.1} MB page)",
        path.display(),
        page.len() as f64 / 1e6
    ))
}

/// The page of a finished run of `sc`.
pub(super) fn run_page(
    path: &Path,
    sc: &Scenario,
    rows: &[Vec<f64>],
    summary: Option<&Summary>,
) -> Result<String, CliError> {
    let table = SampleTable::from_rows(&sc.model, rows);
    let page =
        view::run_page::run_page(sc, &table, summary, "the run").map_err(CliError::Failed)?;
    write_page(path, &page)
}

pub(super) fn view_command(a: &ViewArgs) -> Result<(), CliError> {
    check_output_path(&a.out, "--out")?;
    let shown = a.csv.display().to_string();
    let text = std::fs::read_to_string(&a.csv)
        .map_err(|e| CliError::Input(format!("cannot read {shown}: {e}")))?;
    let scenario_path = record::beside(&a.csv, "scenario.toml");
    if !scenario_path.is_file() {
        return Err(CliError::Input(format!(
            "{}: no scenario file beside {shown} (`boxfish simulate --out {shown}` writes it)",
            scenario_path.display()
        )));
    }
    let sc = run::load_scenario(&run::Request {
        scenario: Some(scenario_path.display().to_string()),
        ..Default::default()
    })?;
    let summary = match &a.summary {
        None => None,
        Some(p) => {
            let s = std::fs::read_to_string(p)
                .map_err(|e| CliError::Input(format!("cannot read {}: {e}", p.display())))?;
            Some(serde_json::from_str::<serde_json::Value>(&s).map_err(|e| {
                CliError::Input(format!("{}: not a summary file (JSON): {e}", p.display()))
            })?)
        }
    };
    let table = SampleTable::from_csv(&shown, &text).map_err(CliError::Input)?;
    let mut cx = view::run_page::run_context(&sc, None, &shown).map_err(CliError::Failed)?;
    cx.summary = summary;
    let data = view::run_data(&cx, &table).map_err(CliError::Input)?;
    let page = view::html(&cx.title, &sc.description, &data);
    say(&format!("wrote {}", write_page(&a.out, &page)?));
    Ok(())
}
