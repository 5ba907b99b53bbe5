//! Results as Python objects: CSV rows as numpy columns, JSON as dicts.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use boxfish::record;
use boxfish::robot::Robot;

/// CSV rows as a dict of numpy arrays by column name.
pub(crate) fn columns_dict<'py>(
    py: Python<'py>,
    model: &Robot,
    rows: &[Vec<f64>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (j, name) in record::column_names(model).iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[j]).collect();
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

/// A JSON text as Python objects (`json.loads`: floats round-trip exactly).
pub(crate) fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}
