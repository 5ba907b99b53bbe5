//! The package's exceptions and how a failed run becomes one: what the CLI
//! calls bad input is a [`ScenarioError`], a run that fails a
//! [`SimulationError`] with the samples up to the failure.

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use boxfish::record;
use boxfish::robot::Robot;
use boxfish::run::RunError;

use crate::convert::columns_dict;

create_exception!(
    boxfish,
    ScenarioError,
    PyValueError,
    "Bad input, found before anything ran: an unknown name (with the nearest one as a hint), a value that is not a number or out of range, a scenario file's mistake. The message is the CLI's (it exits with status 2 for these)."
);
create_exception!(
    boxfish,
    SimulationError,
    PyRuntimeError,
    "A run failed numerically (the CLI exits with status 1). The message is the CLI's; `t` is the time of the failure (s), `samples` the number of samples kept up to it and `partial` those samples as a dict of numpy arrays, by CSV column."
);

pub(crate) fn scenario_error(message: impl Into<String>) -> PyErr {
    ScenarioError::new_err(message.into())
}

pub(crate) fn run_error(py: Python<'_>, model: &Robot, interval: f64, e: RunError) -> PyErr {
    let (message, t, rows) = match e {
        RunError::Input(m) => return scenario_error(m),
        RunError::Failed(f) => {
            let (rows, _) = record::rows(&f.partial, model, interval);
            (f.to_string(), f.t, rows)
        }
        RunError::NonFinite { message, rows } => {
            let t = rows.last().map_or(0.0, |r| r[0]);
            (message, t, rows)
        }
        RunError::Internal(m) => (m, f64::NAN, Vec::new()),
    };
    simulation_error(py, message, t, &rows, model)
}

/// A SimulationError with its `t`, `samples` and `partial` attributes.
pub(crate) fn simulation_error(
    py: Python<'_>,
    message: String,
    t: f64,
    rows: &[Vec<f64>],
    model: &Robot,
) -> PyErr {
    let err = SimulationError::new_err(message);
    let value = err.value(py);
    let attach = || -> PyResult<()> {
        value.setattr("t", t)?;
        value.setattr("samples", rows.len())?;
        value.setattr("partial", columns_dict(py, model, rows)?)?;
        Ok(())
    };
    match attach() {
        Ok(()) => err,
        Err(e) => e,
    }
}
