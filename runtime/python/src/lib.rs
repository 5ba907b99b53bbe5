//! The `boxfish` Python package (`boxfish._boxfish`, re-exported by
//! `python/boxfish/__init__.py`): the models and their names, `simulate`,
//! `sweep` and `verify` through the same library functions as the CLI
//! (`boxfish::run`, `boxfish::sweep`, `boxfish::verify`), and the raw
//! equations of motion at a state as numpy arrays.
//!
//! Errors are Python exceptions carrying the CLI's message text:
//! [`ScenarioError`] (a `ValueError`) for what the CLI calls bad input
//! (exit status 2), [`SimulationError`] (a `RuntimeError`) for a run that
//! fails numerically, with the samples computed up to the failure. Long
//! work (a simulation, a sweep, verify) runs with the GIL released; a sweep
//! checks for Ctrl-C every 50 ms and stops starting runs when it comes.

use boxfish::{catalog, load};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use numpy::{PyArray1, PyArray2, PyArrayLike1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString};

use boxfish::measure::table;
use boxfish::record;
use boxfish::robot::Robot;
use boxfish::run::{self, RunError};
use boxfish::scenario;
use boxfish::sweep::{self as rsweep, Outcome};
use boxfish_model::Point;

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

/// How long a sweep waits between checks for Ctrl-C and progress.
const POLL: Duration = Duration::from_millis(50);

fn scenario_error(message: impl Into<String>) -> PyErr {
    ScenarioError::new_err(message.into())
}

// -------------------------------------------------------------- arguments

/// A `set` value as the text `--set NAME=VALUE` would carry: a string as
/// it is, an integer in decimal, a float as its shortest round-trip
/// decimal (so it parses back to the very same number).
fn value_text(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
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
fn set_items(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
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

fn optional_text(name: &str, v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    v.map(|v| value_text(name, v)).transpose()
}

/// The overrides of a call: `preset=NAME` first (as the CLI's `--preset`),
/// then `set` in order, so that `set` wins.
fn overrides(preset: Option<&str>, set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let mut items: Vec<String> = preset
        .map(|p| format!("{}={p}", scenario::PRESET))
        .into_iter()
        .collect();
    items.extend(set_items(set)?);
    Ok(items)
}

/// A vector argument of the equations: `n` numbers, or zeros when omitted.
fn vector(
    what: &str,
    v: Option<PyArrayLike1<'_, f64, numpy::AllowTypeChange>>,
    n: usize,
    names: &[&str],
    model: &str,
) -> PyResult<Vec<f64>> {
    let Some(v) = v else {
        return Ok(vec![0.0; n]);
    };
    let x: Vec<f64> = v.as_array().iter().copied().collect();
    if x.len() != n {
        return Err(PyValueError::new_err(format!(
            "`{what}` has {} values; the model `{model}` needs {n} ({})",
            x.len(),
            names.join(", ")
        )));
    }
    Ok(x)
}

// ------------------------------------------------------------- conversion

/// CSV rows as a dict of numpy arrays by column name.
fn columns_dict<'py>(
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
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

fn run_error(py: Python<'_>, model: &Robot, interval: f64, e: RunError) -> PyErr {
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
fn simulation_error(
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

// ------------------------------------------------------------------ names

/// The names of every generated model (`boxfish`, ...).
#[pyfunction]
fn models() -> Vec<&'static str> {
    boxfish_generated::MODEL_NAMES.to_vec()
}

/// The built-in scenarios every model has (`forward`, `turning`).
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    catalog::GENERIC.to_vec()
}

fn new_model(name: &str) -> PyResult<Robot> {
    Robot::new(name).map_err(scenario_error)
}

fn info_dict<'py>(py: Python<'py>, model: &Robot) -> PyResult<Bound<'py, PyDict>> {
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
    d.set_item("body_length", boxfish::catalog::body_length(info.name))?;
    Ok(d)
}

/// Everything about a model that is names: coordinates (with units, rates
/// and accelerations), inputs, parameters (unit, note, default in SI),
/// force-law selectors (options, default first), observed outputs, the
/// columns of `simulate`'s samples (unit, meaning), every name `set`
/// accepts, the built-in scenarios and the presets (name, note, and the
/// parameter values in SI and selector options each sets).
#[pyfunction]
#[pyo3(signature = (model = "boxfish"))]
fn model_info<'py>(py: Python<'py>, model: &str) -> PyResult<Bound<'py, PyDict>> {
    info_dict(py, &new_model(model)?)
}

// --------------------------------------------------------------- simulate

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
fn simulate<'py>(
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

// ------------------------------------------------------------------ sweep

fn sweep_row<'py>(
    py: Python<'py>,
    names: &[String],
    row: &rsweep::SweepRow,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (n, v) in names.iter().zip(&row.point) {
        match v.parse::<f64>() {
            Ok(x) => d.set_item(n, x)?,
            Err(_) => d.set_item(n, v)?,
        }
    }
    let (m, error) = match &row.outcome {
        Outcome::Ok(m) => (Some(m), None),
        Outcome::Failed(e) => (None, Some(e.as_str())),
    };
    // The sweep's columns, unrounded, from the one table of measures.
    for measure in table::SETTLED {
        if let Some(name) = measure.column_name() {
            d.set_item(name, m.and_then(|m| measure.column_value(m)))?;
        }
    }
    d.set_item("status", if m.is_some() { "ok" } else { "failed" })?;
    d.set_item("error", error)?;
    d.set_item("wall_s", row.wall_s)?;
    Ok(d)
}

/// What the sweep thread tells the waiting Python thread.
#[derive(Default)]
struct Progress {
    done: usize,
    total: usize,
    finished: bool,
}

/// Run a scenario over a grid of values, as `boxfish sweep SCENARIO
/// --grid NAME=VALUES... [--set NAME=VALUE]... [--duration S] [--jobs N]
/// [--shard I/N]` does, without a file.
///
/// `grid` maps each axis name to `"start:stop:step"` (inclusive),
/// `"a,b,c"` or a list of values; the runs are the product of the axes,
/// the first varying slowest. `duration` defaults to 300 s for a built-in
/// scenario (the speed sweeps' run length), else the file's own. `jobs`:
/// runs at a time (0: one per core). `progress`, if given, is called as
/// `progress(done, total)` once for each finished run (done = 1, 2, ...),
/// from the calling thread.
///
/// Returns one dict per grid point, in grid order: the axis values
/// (floats, or strings for a law name), then the CSV's metric columns at
/// full precision (`mean_speed_m_s`, ..., None where the CSV is empty),
/// `status` (`ok` or `failed`), `error` and `wall_s`.
///
/// Raises ScenarioError for bad input (an unknown name, a malformed
/// grid), with the CLI's messages; a run that fails is a `failed` row.
/// The GIL is released while the runs go on; Ctrl-C raises
/// KeyboardInterrupt after the runs under way finish (none new starts).
#[pyfunction]
#[pyo3(signature = (scenario = PathBuf::from("forward"), *, grid, model = None, duration = None, set = None, preset = None, jobs = 0, shard = None, progress = None))]
#[pyo3(
    text_signature = "(scenario='forward', *, grid, model=None, duration=None, set=None, preset=None, jobs=0, shard=None, progress=None)"
)]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    grid: &Bound<'py, PyDict>,
    model: Option<&str>,
    duration: Option<f64>,
    set: Option<&Bound<'py, PyDict>>,
    preset: Option<&str>,
    jobs: usize,
    shard: Option<(usize, usize)>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let sets = overrides(preset, set)?;
    let mut specs = Vec::new();
    for (k, v) in grid.iter() {
        let name: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("the names of `grid` must be strings"))?;
        let values = if let Ok(s) = v.cast::<PyString>() {
            s.to_str()?.to_string()
        } else {
            let items: Vec<String> = v
                .try_iter()
                .map_err(|_| {
                    PyTypeError::new_err(format!(
                        "grid `{name}`: expected \"start:stop:step\", \"a,b,c\" or a list of values"
                    ))
                })?
                .map(|x| value_text(&name, &x?))
                .collect::<PyResult<_>>()?;
            items.join(",")
        };
        specs.push(format!("{name}={values}"));
    }
    let base = rsweep::base_scenario(Some(&scenario.to_string_lossy()), model, duration, &sets)
        .map_err(scenario_error)?;
    let axes = rsweep::grid_axes(&specs, &base).map_err(scenario_error)?;
    let names: Vec<String> = axes.iter().map(|(n, _)| n.clone()).collect();
    let stop = AtomicBool::new(false);
    let state = (Mutex::new(Progress::default()), Condvar::new());
    let rows = std::thread::scope(|s| -> PyResult<Vec<rsweep::SweepRow>> {
        let (lock, cv) = &state;
        let worker = s.spawn(|| {
            let r = rsweep::sweep_rows(&base, &axes, jobs, shard, &stop, |done, total| {
                if let Ok(mut p) = lock.lock() {
                    p.done = done;
                    p.total = total;
                }
                cv.notify_all();
            });
            if let Ok(mut p) = lock.lock() {
                p.finished = true;
            }
            cv.notify_all();
            r
        });
        let mut reported = 0;
        let mut interrupted: Option<PyErr> = None;
        loop {
            let (done, total, finished) = py.detach(|| {
                let Ok(p) = lock.lock() else {
                    return (0, 0, true);
                };
                let p = match cv.wait_timeout_while(p, POLL, |p| p.done == reported && !p.finished)
                {
                    Ok((p, _)) => p,
                    Err(e) => e.into_inner().0,
                };
                (p.done, p.total, p.finished)
            });
            if let Err(e) = py.check_signals() {
                interrupted = Some(e);
            } else {
                // Every count once, in order, even when several runs
                // finished between two looks.
                while reported < done && interrupted.is_none() {
                    reported += 1;
                    if let Some(cb) = &progress
                        && let Err(e) = cb.call1((reported, total))
                    {
                        interrupted = Some(e);
                    }
                }
            }
            if interrupted.is_some() {
                stop.store(true, Ordering::Relaxed);
            }
            if finished || interrupted.is_some() {
                break;
            }
        }
        let joined = py.detach(|| worker.join());
        if let Some(e) = interrupted {
            return Err(e);
        }
        match joined {
            Ok(r) => r.map_err(scenario_error),
            Err(_) => Err(PyRuntimeError::new_err("the sweep thread panicked")),
        }
    })?;
    let out = PyList::empty(py);
    for r in &rows {
        out.append(sweep_row(py, &names, r)?)?;
    }
    Ok(out)
}

// ----------------------------------------------------------------- verify

/// Check the generated equations against the independent numeric
/// Euler-Lagrange reference at `samples` random states (seed `seed`), as
/// `boxfish verify` does: every model, or only `model`. Returns a dict: `passed`, `samples`, `seed`,
/// `tolerance`, `terms` (one dict per compared term: model, term, entries,
/// scale, max_relative_error, worst_sample, worst_entry, passed) and
/// `table` (the text `boxfish verify` prints). The GIL is released.
#[pyfunction]
#[pyo3(signature = (samples = 100, seed = 1, model = None))]
fn verify<'py>(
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

// -------------------------------------------------------------- equations

/// One generated model with its parameter values and force-law choices:
/// the equations of motion `M(q, u) qdd = rhs(q, qd, u, ud, udd)` at any
/// state, as numpy arrays.
///
/// `Model(name="boxfish", set={"l_T": 0.09, "force_law": "paper"})`:
/// `set` takes model parameters (SI, by spec name) and selectors only;
/// the state is given to each call. Vectors are in the order of
/// `coordinates` (q, qd: `n` values) and `inputs` (u, ud, udd: `m`
/// values; zeros when omitted); SI units, angles in rad.
#[pyclass(name = "Model", module = "boxfish", frozen)]
struct PyModel {
    model: Robot,
}

type Array<'py> = PyArrayLike1<'py, f64, numpy::AllowTypeChange>;
type Vector<'py> = Option<Array<'py>>;
/// `(M, rhs)` as numpy arrays.
type MassAndRhs<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

impl PyModel {
    /// q, qd, u, ud, udd checked against the model's sizes.
    fn state(
        &self,
        q: Vector<'_>,
        qd: Vector<'_>,
        u: Vector<'_>,
        ud: Vector<'_>,
        udd: Vector<'_>,
    ) -> PyResult<[Vec<f64>; 5]> {
        let info = self.model.info();
        let (n, m, name) = (info.n(), info.m(), info.name);
        Ok([
            vector("q", q, n, info.coordinates, name)?,
            vector("qd", qd, n, info.rates, name)?,
            vector("u", u, m, info.inputs, name)?,
            vector("ud", ud, m, info.input_rates, name)?,
            vector("udd", udd, m, info.input_accelerations, name)?,
        ])
    }

    fn evaluate(&self, s: &[Vec<f64>; 5]) -> (Vec<f64>, Vec<f64>) {
        let n = self.model.info().n();
        let mut mass = vec![0.0; n * n];
        let mut rhs = vec![0.0; n];
        let x = Point {
            q: &s[0],
            qd: &s[1],
            u: &s[2],
            ud: &s[3],
            udd: &s[4],
        };
        self.model
            .equations
            .equations_of_motion(&x, &mut mass, &mut rhs);
        (mass, rhs)
    }

    fn matrix<'py>(&self, py: Python<'py>, mass: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.model.info().n();
        PyArray1::from_vec(py, mass).reshape([n, n])
    }
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (name = "boxfish", set = None))]
    fn new(name: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut sc =
            load::scenario(Some("forward"), Some(name)).map_err(|e| scenario_error(e.message))?;
        let info = sc.model.info();
        let known: Vec<&str> = info
            .parameters
            .iter()
            .map(|p| p.name)
            .chain(info.selectors.iter().map(|s| s.name))
            .chain((!info.selectors.is_empty()).then_some(scenario::FIRST_SELECTOR_ALIAS))
            .collect();
        for item in set_items(set)? {
            let name = item.split_once('=').map_or(item.as_str(), |(n, _)| n);
            if !known.contains(&name) {
                let hint = boxfish_model_spec::nearest(name, known.iter().copied())
                    .map_or_else(String::new, |n| format!("; did you mean `{n}`?"));
                return Err(scenario_error(format!(
                    "--set {item}: `{name}` is not a parameter or force-law selector of the model `{}`{hint}",
                    info.name
                )));
            }
            run::apply_sets(&mut sc, std::slice::from_ref(&item))
                .map_err(|e| scenario_error(e.to_string()))?;
        }
        Ok(PyModel { model: sc.model })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &'static str {
        self.model.info().name
    }

    /// Number of generalized coordinates (the length of q and qd).
    #[getter]
    fn n(&self) -> usize {
        self.model.info().n()
    }

    /// Number of prescribed inputs (the length of u, ud, udd).
    #[getter]
    fn m(&self) -> usize {
        self.model.info().m()
    }

    /// The coordinates' names, in the order of q.
    #[getter]
    fn coordinates(&self) -> Vec<&'static str> {
        self.model.info().coordinates.to_vec()
    }

    /// The inputs' names, in the order of u.
    #[getter]
    fn inputs(&self) -> Vec<&'static str> {
        self.model.info().inputs.to_vec()
    }

    /// The parameters' current values (SI), by spec name.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (i, p) in self.model.info().parameters.iter().enumerate() {
            d.set_item(p.name, self.model.equations.parameter(i))?;
        }
        Ok(d)
    }

    /// The selectors' current options, by selector name.
    #[getter]
    fn selectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (i, s) in self.model.info().selectors.iter().enumerate() {
            d.set_item(s.name, s.options[self.model.equations.selector(i)])?;
        }
        Ok(d)
    }

    /// `boxfish.model_info(name)`.
    #[getter]
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        info_dict(py, &self.model)
    }

    /// `(M, rhs)` at one state, from one evaluation of the generated code:
    /// M the n x n mass matrix (symmetric), rhs the forcing terms plus the
    /// generalized forces, so that `M @ qdd == rhs`.
    #[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None))]
    fn equations_of_motion<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        qd: Vector<'py>,
        u: Vector<'py>,
        ud: Vector<'py>,
        udd: Vector<'py>,
    ) -> PyResult<MassAndRhs<'py>> {
        let s = self.state(Some(q), qd, u, ud, udd)?;
        let (mass, rhs) = self.evaluate(&s);
        Ok((self.matrix(py, mass)?, PyArray1::from_vec(py, rhs)))
    }

    /// The mass matrix M(q, u), n x n (it depends on the coordinates and
    /// the joint angles only).
    #[pyo3(signature = (q, u = None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        u: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.state(Some(q), None, u, None, None)?;
        let (mass, _) = self.evaluate(&s);
        self.matrix(py, mass)
    }

    /// The right-hand side rhs(q, qd, u, ud, udd) of `M qdd = rhs`.
    #[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None))]
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        qd: Vector<'py>,
        u: Vector<'py>,
        ud: Vector<'py>,
        udd: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.state(Some(q), qd, u, ud, udd)?;
        let (_, rhs) = self.evaluate(&s);
        Ok(PyArray1::from_vec(py, rhs))
    }

    /// The accelerations qdd, solving `M qdd = rhs` as the simulator does
    /// (Cholesky); the same numbers as the simulator's qdd at that state.
    /// Raises SimulationError where M is singular or a value is not finite.
    #[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None))]
    fn accelerations<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        qd: Vector<'py>,
        u: Vector<'py>,
        ud: Vector<'py>,
        udd: Vector<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.state(Some(q), qd, u, ud, udd)?;
        let x = Point {
            q: &s[0],
            qd: &s[1],
            u: &s[2],
            ud: &s[3],
            udd: &s[4],
        };
        let qdd = self
            .model
            .accelerations(&x)
            .map_err(|e| simulation_error(py, e.to_string(), f64::NAN, &[], &self.model))?;
        Ok(PyArray1::from_vec(py, qdd))
    }

    /// The observed outputs at one state (forces, angles of attack, Q, ...),
    /// by name: a float for a scalar, an array for a vector.
    #[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None))]
    fn observe<'py>(
        &self,
        py: Python<'py>,
        q: Array<'py>,
        qd: Vector<'py>,
        u: Vector<'py>,
        ud: Vector<'py>,
        udd: Vector<'py>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let s = self.state(Some(q), qd, u, ud, udd)?;
        let info = self.model.info();
        let mut out = vec![0.0; info.observed_len()];
        let x = Point {
            q: &s[0],
            qd: &s[1],
            u: &s[2],
            ud: &s[3],
            udd: &s[4],
        };
        self.model.equations.observe(&x, &mut out);
        let d = PyDict::new(py);
        let mut at = 0;
        for o in info.observed {
            if o.len == 1 {
                d.set_item(o.name, out[at])?;
            } else {
                d.set_item(o.name, PyArray1::from_slice(py, &out[at..at + o.len]))?;
            }
            at += o.len;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let info = self.model.info();
        format!(
            "boxfish.Model({:?}: {} coordinates, {} inputs, {} parameters)",
            info.name,
            info.n(),
            info.m(),
            info.parameters.len()
        )
    }
}

/// `Model(model, set).equations_of_motion(q, qd, u, ud, udd)`: `(M, rhs)`.
#[pyfunction]
#[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None, *, model = "boxfish", set = None))]
#[allow(clippy::too_many_arguments)]
fn equations_of_motion<'py>(
    py: Python<'py>,
    q: Array<'py>,
    qd: Vector<'py>,
    u: Vector<'py>,
    ud: Vector<'py>,
    udd: Vector<'py>,
    model: &str,
    set: Option<&Bound<'py, PyDict>>,
) -> PyResult<MassAndRhs<'py>> {
    PyModel::new(model, set)?.equations_of_motion(py, q, qd, u, ud, udd)
}

/// `Model(model, set).mass_matrix(q, u)`: M, n x n.
#[pyfunction]
#[pyo3(signature = (q, u = None, *, model = "boxfish", set = None))]
fn mass_matrix<'py>(
    py: Python<'py>,
    q: Array<'py>,
    u: Vector<'py>,
    model: &str,
    set: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyModel::new(model, set)?.mass_matrix(py, q, u)
}

/// `Model(model, set).rhs(q, qd, u, ud, udd)`: the right-hand side of `M qdd = rhs`.
#[pyfunction]
#[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None, *, model = "boxfish", set = None))]
#[allow(clippy::too_many_arguments)]
fn rhs<'py>(
    py: Python<'py>,
    q: Array<'py>,
    qd: Vector<'py>,
    u: Vector<'py>,
    ud: Vector<'py>,
    udd: Vector<'py>,
    model: &str,
    set: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    PyModel::new(model, set)?.rhs(py, q, qd, u, ud, udd)
}

#[pymodule]
fn _boxfish(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(model_info, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(equations_of_motion, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(rhs, m)?)?;
    Ok(())
}
