//! The names: every model, the built-in scenarios, and `model_info`.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use boxfish::catalog;
use boxfish::record;
use boxfish::robot::Robot;
use boxfish::scenario;

use crate::errors::scenario_error;

/// The names of every generated model (`boxfish`, ...).
#[pyfunction]
pub(crate) fn models() -> Vec<&'static str> {
    boxfish_generated::MODEL_NAMES.to_vec()
}

/// The built-in scenarios every model has (`forward`, `turning`).
#[pyfunction]
pub(crate) fn scenarios() -> Vec<&'static str> {
    catalog::GENERIC.to_vec()
}

fn new_model(name: &str) -> PyResult<Robot> {
    Robot::new(name).map_err(scenario_error)
}

pub(crate) fn info_dict<'py>(py: Python<'py>, model: &Robot) -> PyResult<Bound<'py, PyDict>> {
    let info = model.info();
    let d = PyDict::new(py);
    d.set_item("name", info.name)?;
    d.set_item("doc", info.doc)?;
    let coords = PyList::empty(py);
    for i in 0..info.n() {
        let c = PyDict::new(py);
        c.set_item("name", info.coordinates[i])?;
        c.set_item("unit", info.coordinate_units[i])?;
        c.set_item("rate", info.rates[i])?;
        c.set_item("acceleration", info.accelerations[i])?;
        coords.append(c)?;
    }
    d.set_item("coordinates", coords)?;
    let short = scenario::input_short_names(model);
    let inputs = PyList::empty(py);
    for (i, short) in short.iter().enumerate() {
        let c = PyDict::new(py);
        c.set_item("name", info.inputs[i])?;
        c.set_item("unit", info.input_units[i])?;
        c.set_item("rate", info.input_rates[i])?;
        c.set_item("acceleration", info.input_accelerations[i])?;
        c.set_item("short", short)?;
        inputs.append(c)?;
    }
    d.set_item("inputs", inputs)?;
    let params = PyList::empty(py);
    for p in info.parameters {
        let c = PyDict::new(py);
        c.set_item("name", p.name)?;
        c.set_item("unit", p.unit)?;
        c.set_item("doc", p.doc)?;
        c.set_item("default", p.default)?;
        params.append(c)?;
    }
    d.set_item("parameters", params)?;
    let sels = PyList::empty(py);
    for s in info.selectors {
        let c = PyDict::new(py);
        c.set_item("name", s.name)?;
        c.set_item("doc", s.doc)?;
        c.set_item("options", s.options.to_vec())?;
        c.set_item("default", s.options[0])?;
        sels.append(c)?;
    }
    d.set_item("selectors", sels)?;
    let observed = PyList::empty(py);
    for o in info.observed {
        let c = PyDict::new(py);
        c.set_item("name", o.name)?;
        c.set_item("doc", o.doc)?;
        c.set_item("len", o.len)?;
        observed.append(c)?;
    }
    d.set_item("observed", observed)?;
    let cols = PyList::empty(py);
    for col in record::columns(model) {
        let c = PyDict::new(py);
        c.set_item("name", col.name)?;
        c.set_item("unit", col.unit)?;
        c.set_item("doc", col.doc)?;
        cols.append(c)?;
    }
    d.set_item("columns", cols)?;
    d.set_item("settable", scenario::settable_names_of(model))?;
    let vocabulary = PyList::empty(py);
    for name in scenario::vocabulary::names(model) {
        let e = PyDict::new(py);
        e.set_item("name", name.spelling(model))?;
        e.set_item("unit", name.unit(model))?;
        e.set_item("doc", name.describe(model))?;
        e.set_item("domain", name.domain(model).describe())?;
        vocabulary.append(e)?;
    }
    d.set_item("vocabulary", vocabulary)?;
    d.set_item("scenarios", catalog::GENERIC.to_vec())?;
    let presets = PyList::empty(py);
    for p in info.presets {
        let e = PyDict::new(py);
        e.set_item("name", p.name)?;
        e.set_item("doc", p.doc)?;
        let values = PyDict::new(py);
        for (k, v) in p.parameters {
            values.set_item(k, v)?;
        }
        for (k, v) in p.selectors {
            values.set_item(k, v)?;
        }
        e.set_item("values", values)?;
        presets.append(e)?;
    }
    d.set_item("presets", presets)?;
    d.set_item("body_length", info.body_length)?;
    Ok(d)
}

/// Everything about a model that is names: coordinates (with units, rates
/// and accelerations), inputs, parameters (unit, note, default in SI),
/// force-law selectors (options, default first), observed outputs, the
/// columns of `simulate`'s samples (unit, meaning), every name `set`
/// accepts, the built-in scenarios and the presets (name, note, and the
/// parameter values in SI and selector options each sets).
#[pyfunction]
#[pyo3(signature = (model = boxfish::catalog::DEFAULT_ROBOT))]
pub(crate) fn model_info<'py>(py: Python<'py>, model: &str) -> PyResult<Bound<'py, PyDict>> {
    info_dict(py, &new_model(model)?)
}
