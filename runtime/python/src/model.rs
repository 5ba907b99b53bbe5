//! The `Model` class: one generated model with its parameter values and
//! force-law choices, its equations of motion at any state as numpy arrays;
//! and the module-level shorthands `equations_of_motion`, `mass_matrix` and
//! `rhs`.

use numpy::{PyArray1, PyArray2, PyArrayLike1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use boxfish::load;
use boxfish::robot::Robot;
use boxfish::run;
use boxfish::scenario;
use boxfish_model::Point;

use crate::args::set_items;
use crate::errors::{scenario_error, simulation_error};
use crate::info::info_dict;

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
pub(crate) struct PyModel {
    model: Robot,
}

type Array<'py> = PyArrayLike1<'py, f64, numpy::AllowTypeChange>;
type Vector<'py> = Option<Array<'py>>;
/// `(M, rhs)` as numpy arrays.
type MassAndRhs<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The point of the generated interface at a checked state `[q, qd, u, ud, udd]`.
fn point(s: &[Vec<f64>; 5]) -> Point<'_> {
    Point {
        q: &s[0],
        qd: &s[1],
        u: &s[2],
        ud: &s[3],
        udd: &s[4],
    }
}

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
        self.model
            .equations
            .equations_of_motion(&point(s), &mut mass, &mut rhs);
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
    #[pyo3(signature = (name = boxfish::catalog::DEFAULT_ROBOT, set = None))]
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

    /// The kinetic energy T(q, qd, u, ud) of the bodies and the water they
    /// carry (docs/model.md 4), J: the generated `kinetic_energy`.
    #[pyo3(signature = (q, qd = None, u = None, ud = None))]
    fn kinetic_energy(
        &self,
        q: Array<'_>,
        qd: Vector<'_>,
        u: Vector<'_>,
        ud: Vector<'_>,
    ) -> PyResult<f64> {
        let s = self.state(Some(q), qd, u, ud, None)?;
        Ok(self.model.equations.kinetic_energy(&point(&s)))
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
    /// (L D L^T); the same numbers as the simulator's qdd at that state.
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
#[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None, *, model = boxfish::catalog::DEFAULT_ROBOT, set = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn equations_of_motion<'py>(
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
#[pyo3(signature = (q, u = None, *, model = boxfish::catalog::DEFAULT_ROBOT, set = None))]
pub(crate) fn mass_matrix<'py>(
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
#[pyo3(signature = (q, qd = None, u = None, ud = None, udd = None, *, model = boxfish::catalog::DEFAULT_ROBOT, set = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rhs<'py>(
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
