//! `sweep`: a scenario over a grid, as `boxfish sweep` does, with progress
//! callbacks and Ctrl-C from the calling thread while the runs go on.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use boxfish::measure::table;
use boxfish::sweep::{self as rsweep, Outcome};

use crate::args::{overrides, value_text};
use crate::errors::scenario_error;

/// How long a sweep waits between checks for Ctrl-C and progress.
const POLL: Duration = Duration::from_millis(50);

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
pub(crate) fn sweep<'py>(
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
            // On lanes, as `boxfish sweep` runs by default: the same rows.
            let lanes = true;
            let r = rsweep::sweep_rows(&base, &axes, jobs, shard, lanes, &stop, |done, total| {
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
