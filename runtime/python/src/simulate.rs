//! `simulate`: one run, as `boxfish simulate` does.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use boxfish::run;

use crate::args::{optional_text, overrides};
use crate::convert::{columns_dict, from_json};
use crate::errors::{run_error, scenario_error};

/// Simulate a gait, as `boxfish simulate SCENARIO [--model M] [--set
/// NAME=VALUE]... [--duration S] [--rtol X] [--atol X]` does.
///
/// `scenario` is a built-in (`forward`, `turning`) or a scenario file's
/// path; `set` maps names to values (numbers or strings, applied in
/// order, units as at the CLI: degrees, Hz, SI); `preset` names a model
/// preset applied before `set` (as `--preset`).
///
/// Returns `(samples, summary)`: the CSV's columns as a dict of numpy
/// arrays (`boxfish.model_info(model)["columns"]` gives their units), and
/// the summary `--summary` writes, as a dict (its `wall_time_s` is this
/// run's integration time).
///
/// Raises ScenarioError for bad input and SimulationError when the run
/// fails, with the CLI's messages. The GIL is released during the run (a
/// Ctrl-C takes effect when it returns).
#[pyfunction]
#[pyo3(signature = (scenario = PathBuf::from("forward"), *, model = None, duration = None, set = None, preset = None, rtol = None, atol = None))]
#[pyo3(
    text_signature = "(scenario='forward', *, model=None, duration=None, set=None, preset=None, rtol=None, atol=None)"
)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    model: Option<&str>,
    duration: Option<&Bound<'py, PyAny>>,
    set: Option<&Bound<'py, PyDict>>,
    preset: Option<&str>,
    rtol: Option<&Bound<'py, PyAny>>,
    atol: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let request = run::Request {
        scenario: Some(scenario.to_string_lossy().into_owned()),
        model: model.map(str::to_string),
        sets: overrides(preset, set)?,
        duration: optional_text("duration", duration)?,
        rtol: optional_text("rtol", rtol)?,
        atol: optional_text("atol", atol)?,
    };
    let sc = run::load_scenario(&request).map_err(|e| scenario_error(e.to_string()))?;
    let result = py.detach(|| run::simulate_scenario(&sc));
    let out = result.map_err(|e| run_error(py, &sc.model, sc.settings.output_interval, e))?;
    let samples = columns_dict(py, &sc.model, &out.rows)?;
    let summary = from_json(py, &out.summary.to_json())?;
    Ok((samples, summary))
}
