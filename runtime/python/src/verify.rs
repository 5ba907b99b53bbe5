//! `verify`: the generated equations against the numeric reference, as
//! `boxfish verify` does.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use boxfish::robot::Robot;

use crate::errors::scenario_error;

/// Check the generated equations against the independent numeric
/// Euler-Lagrange reference at `samples` random states (seed `seed`), as
/// `boxfish verify` does: every model, or only `model`. Returns a dict: `passed`, `samples`, `seed`,
/// `tolerance`, `terms` (one dict per compared term: model, term, entries,
/// scale, max_relative_error, worst_sample, worst_entry, passed) and
/// `table` (the text `boxfish verify` prints). The GIL is released.
#[pyfunction]
#[pyo3(signature = (samples = 100, seed = 1, model = None))]
pub(crate) fn verify<'py>(
    py: Python<'py>,
    samples: usize,
    seed: u64,
    model: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    if samples == 0 {
        return Err(scenario_error("--samples must be at least 1"));
    }
    if let Some(m) = model
        && !boxfish_generated::MODEL_NAMES.contains(&m)
    {
        return Err(scenario_error(Robot::new(m).err().unwrap_or_default()));
    }
    let models: Vec<&str> = model.into_iter().collect();
    let report = py
        .detach(|| boxfish::verify::verify(samples, seed, &models))
        .map_err(|e| PyRuntimeError::new_err(format!("verify could not run: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("passed", report.passed())?;
    d.set_item("samples", report.samples)?;
    d.set_item("seed", report.seed)?;
    d.set_item("tolerance", boxfish::verify::TOLERANCE)?;
    let terms = PyList::empty(py);
    for t in &report.terms {
        let e = PyDict::new(py);
        e.set_item("model", t.model)?;
        e.set_item("term", &t.term)?;
        e.set_item("entries", t.entries)?;
        e.set_item("scale", t.scale)?;
        e.set_item("max_relative_error", t.max_relative_error)?;
        e.set_item("worst_sample", t.worst_sample)?;
        e.set_item("worst_entry", &t.worst_entry)?;
        e.set_item("passed", t.passed())?;
        terms.append(e)?;
    }
    d.set_item("terms", terms)?;
    d.set_item("table", report.table())?;
    Ok(d)
}
