//! Python arguments as the text the CLI's flags carry (`--set NAME=VALUE`,
//! `--preset`, `--duration`), so that both go through the same parser.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

use boxfish::scenario;

/// A `set` value as the text `--set NAME=VALUE` would carry: a string as
/// it is, an integer in decimal, a float as its shortest round-trip
/// decimal (so it parses back to the very same number).
pub(crate) fn value_text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "`{name}`: expected a number or a string, found a bool"
        )));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(s.to_str()?.to_string());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(format!("{x:?}"));
    }
    Err(PyTypeError::new_err(format!(
        "`{name}`: expected a number or a string, found {}",
        v.get_type().name()?
    )))
}

/// `set={NAME: VALUE, ...}` as `NAME=VALUE` items, in the dict's order.
pub(crate) fn set_items(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut items = Vec::new();
    if let Some(d) = set {
        for (k, v) in d.iter() {
            let name: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("the names of `set` must be strings"))?;
            items.push(format!("{name}={}", value_text(&name, &v)?));
        }
    }
    Ok(items)
}

pub(crate) fn optional_text(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    v.map(|v| value_text(name, v)).transpose()
}

/// The overrides of a call: `preset=NAME` first (as the CLI's `--preset`),
/// then `set` in order, so that `set` wins.
pub(crate) fn overrides(
    preset: Option<&str>,
    set: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<String>> {
    let mut items: Vec<String> = preset
        .map(|p| format!("{}={p}", scenario::PRESET))
        .into_iter()
        .collect();
    items.extend(set_items(set)?);
    Ok(items)
}
