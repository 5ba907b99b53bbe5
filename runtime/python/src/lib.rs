//! The `boxfish` Python package (`boxfish._boxfish`, re-exported by
//! `python/boxfish/__init__.py`): the models and their names, `simulate`,
//! `sweep` and `verify` through the same library functions as the CLI
//! (`boxfish::run`, `boxfish::sweep`, `boxfish::verify`), and the raw
//! equations of motion at a state as numpy arrays.
//!
//! Errors are Python exceptions carrying the CLI's message text:
//! [`ScenarioError`](errors::ScenarioError) (a `ValueError`) for what the CLI calls bad input
//! (exit status 2), [`SimulationError`](errors::SimulationError) (a `RuntimeError`) for a run that
//! fails numerically, with the samples computed up to the failure. Long
//! work (a simulation, a sweep, verify) runs with the GIL released; a sweep
//! checks for Ctrl-C every 50 ms and stops starting runs when it comes.
//!
//! One file per concept: `errors.rs` (the exceptions), `args.rs` (Python
//! arguments as the CLI's text), `convert.rs` (results as Python objects),
//! `info.rs` (`models`, `scenarios`, `model_info`), `simulate.rs`,
//! `sweep.rs`, `verify.rs`, `view.rs` (the run's browser page), and `model.rs` (the `Model` class and its
//! module-level shorthands); this file registers them.

mod args;
mod convert;
mod errors;
mod info;
mod model;
mod simulate;
mod sweep;
mod verify;
mod view;

use pyo3::prelude::*;

#[pymodule]
fn _boxfish(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add_class::<model::PyModel>()?;
    m.add_function(wrap_pyfunction!(info::models, m)?)?;
    m.add_function(wrap_pyfunction!(info::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(info::model_info, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(verify::verify, m)?)?;
    m.add_function(wrap_pyfunction!(view::view_html, m)?)?;
    m.add_function(wrap_pyfunction!(model::equations_of_motion, m)?)?;
    m.add_function(wrap_pyfunction!(model::mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(model::rhs, m)?)?;
    Ok(())
}
