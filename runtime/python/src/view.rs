//! `view`: a run's browser page from the samples and summary `simulate`
//! returned, as `boxfish simulate --html` writes it.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use boxfish::load;
use boxfish::view::{self, SampleTable};

use crate::errors::scenario_error;

/// The page of a run, as `boxfish simulate ... --html FILE` writes it: an
/// HTML text (the package's `view` wraps it so that a notebook shows it).
///
/// `samples` and `summary` are what `simulate` returned: the columns (a
/// dict of arrays by CSV column name) and the summary, whose
/// `scenario_toml` says which robot and parameters ran.
#[pyfunction]
pub(crate) fn view_html(
    py: Python<'_>,
    samples: &Bound<'_, PyDict>,
    summary: &Bound<'_, PyAny>,
) -> PyResult<String> {
    let json: String = py
        .import("json")?
        .call_method1("dumps", (summary,))?
        .extract()?;
    let summary: serde_json::Value = serde_json::from_str(&json)
        .map_err(|e| scenario_error(format!("summary: not a summary (JSON): {e}")))?;
    let Some(toml) = summary["scenario_toml"].as_str() else {
        return Err(scenario_error(
            "summary: no `scenario_toml` (pass the summary that simulate returned with these samples)",
        ));
    };
    let sc = load::from_toml("summary['scenario_toml']", toml, "boxfish")
        .map_err(|e| scenario_error(e.to_string()))?;
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for (k, v) in samples.iter() {
        names.push(k.extract::<String>()?);
        columns.push(v.extract::<Vec<f64>>()?);
    }
    let len = columns.first().map_or(0, Vec::len);
    if let Some(j) = columns.iter().position(|c| c.len() != len) {
        return Err(scenario_error(format!(
            "samples: column `{}` has {} values, `{}` has {len}",
            names[j],
            columns[j].len(),
            names[0]
        )));
    }
    let table = SampleTable { names, columns };
    let mut cx = view::run_page::run_context(&sc, None, "samples").map_err(scenario_error)?;
    cx.summary = Some(summary);
    let data = view::run_data(&cx, &table).map_err(scenario_error)?;
    Ok(view::html(&cx.title, &sc.description, &data))
}
