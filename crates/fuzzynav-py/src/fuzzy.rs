//! `fuzzynav.fuzzy.Engine`: the fuzzy controller, its FLL rule files, single and batch
//! evaluation.

use std::path::PathBuf;
use std::sync::OnceLock;

use fuzzynav_core::fuzzy::Engine as CoreEngine;
use fuzzynav_core::{fis, fll};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyMapping, PyString, PyTuple};

use crate::detach::{attached, detach};
use crate::errors::config_error;
use crate::input::{f64_array, short_repr};

/// A fuzzy inference engine (multiple inputs, one output), read from the fuzzylite language.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Engine {
    inner: CoreEngine,
    /// The input names as Python strings, made once: looking a point up by them is a hash hit.
    input_names: Vec<Py<PyString>>,
    /// The output's term names, shared by every evaluation.
    terms: Py<PyTuple>,
}

/// One evaluation: every output term's degree, every rule's strength, the decision. The
/// arrays are made on first access, so a caller that only wants the decision pays for none.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Evaluation {
    degrees: Vec<f64>,
    strengths: Vec<f64>,
    term_degrees: OnceLock<Py<PyArray1<f64>>>,
    rule_strengths: OnceLock<Py<PyArray1<f64>>>,
    /// Index into `terms` of the highest-activated term (ties and nothing firing: earliest).
    #[pyo3(get)]
    decision: usize,
    /// The output's term names.
    #[pyo3(get)]
    terms: Py<PyTuple>,
}

/// A batch evaluation: one row per input row.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct BatchEvaluation {
    /// (n, n_terms) float64.
    #[pyo3(get)]
    term_degrees: Py<PyArray2<f64>>,
    /// (n, n_rules) float64.
    #[pyo3(get)]
    rule_strengths: Py<PyArray2<f64>>,
    /// (n,) int64 indices into `terms`.
    #[pyo3(get)]
    decisions: Py<PyArray1<i64>>,
    /// The output's term names.
    #[pyo3(get)]
    terms: Py<PyTuple>,
}

/// `values` as a read-only numpy array, made on the first call and the same object after.
fn cached<'py>(
    py: Python<'py>,
    cell: &OnceLock<Py<PyArray1<f64>>>,
    values: &[f64],
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    if let Some(a) = cell.get() {
        return Ok(a.bind(py).clone());
    }
    let a = PyArray1::from_slice(py, values);
    a.call_method1("setflags", (false,))?;
    // Another thread may have won the race (free-threaded builds): return whichever is stored.
    let _ = cell.set(a.clone().unbind());
    Ok(cell.get().map_or(a, |c| c.bind(py).clone()))
}

impl Engine {
    fn new(py: Python<'_>, inner: CoreEngine) -> PyResult<Self> {
        let input_names = inner.inputs().iter().map(|v| PyString::new(py, &v.name).unbind()).collect();
        let names = inner.output().variable.terms.iter().map(|t| t.name.as_str());
        let terms = PyTuple::new(py, names)?.unbind();
        Ok(Engine { inner, input_names, terms })
    }

    /// One value per input from a mapping of names or a 1-D sequence in input order.
    fn point(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let inputs = self.inner.inputs();
        let number = |v: &Bound<'_, PyAny>, field: &str| -> PyResult<f64> {
            if v.is_instance_of::<PyBool>() {
                return Err(config_error(field, short_repr(v), "expected a number"));
            }
            v.extract::<f64>().map_err(|_| config_error(field, short_repr(v), "expected a number"))
        };
        let missing = |name: &str| config_error("x", name, "missing input variable");
        let unknown_key = |keys: Bound<'_, PyAny>| -> PyResult<PyErr> {
            for key in keys.try_iter()? {
                let key = key?;
                let known = key.extract::<String>().is_ok_and(|k| inputs.iter().any(|v| v.name == k));
                if !known {
                    let names = inputs.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
                    return Ok(config_error(
                        "x",
                        short_repr(&key),
                        &format!("unknown input variable (expected {names})"),
                    ));
                }
            }
            Ok(config_error("x", "keys", "expected one value per input variable"))
        };
        if let Ok(d) = x.cast::<PyDict>() {
            let mut values = Vec::with_capacity(inputs.len());
            for (name, v) in self.input_names.iter().zip(inputs) {
                let item = d.get_item(name.bind(py))?.ok_or_else(|| missing(&v.name))?;
                values.push(number(&item, &v.name)?);
            }
            if d.len() != inputs.len() {
                return Err(unknown_key(d.keys().into_any())?);
            }
            return Ok(values);
        }
        // Fast paths for a tuple or list of numbers; anything else goes through numpy.
        if let Ok(t) = x.cast::<PyTuple>() {
            if t.len() == inputs.len() {
                return t.iter().zip(inputs).map(|(item, v)| number(&item, &v.name)).collect();
            }
        }
        if let Ok(l) = x.cast::<PyList>() {
            if l.len() == inputs.len() {
                return l.iter().zip(inputs).map(|(item, v)| number(&item, &v.name)).collect();
            }
        }
        if let Ok(m) = x.cast::<PyMapping>() {
            let mut values = Vec::with_capacity(inputs.len());
            for (name, v) in self.input_names.iter().zip(inputs) {
                let item = m.get_item(name.bind(py)).map_err(|_| missing(&v.name))?;
                values.push(number(&item, &v.name)?);
            }
            if m.len()? != inputs.len() {
                return Err(unknown_key(m.keys()?.into_any())?);
            }
            return Ok(values);
        }
        if x.is_instance_of::<PyString>() {
            return Err(config_error("x", short_repr(x), "expected a mapping of input names or a 1-D array"));
        }
        let arr = f64_array(x, "x", &[Some(inputs.len())])?;
        Ok(arr.as_slice()?.to_vec())
    }
}

#[pymethods]
impl Engine {
    /// Reads an FLL file.
    #[staticmethod]
    fn from_fll(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            crate::errors::config_error("path", path.display(), &format!("cannot read the FLL file: {e}"))
        })?;
        let inner = detach(py, || fll::from_fll(&text))?;
        Engine::new(py, inner)
    }

    /// Reads a MATLAB `.fis` file (Mamdani, or zero-order Sugeno with constant outputs).
    #[staticmethod]
    fn from_fis(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            crate::errors::config_error("path", path.display(), &format!("cannot read the FIS file: {e}"))
        })?;
        let inner = detach(py, || fis::from_fis(&text))?;
        Engine::new(py, inner)
    }

    /// Reads FLL text.
    #[staticmethod]
    fn from_fll_text(py: Python<'_>, text: &str) -> PyResult<Self> {
        Engine::new(py, attached(|| fll::from_fll(text))?)
    }

    /// The engine in the fuzzylite language.
    fn to_fll(&self) -> String {
        fll::to_fll(&self.inner)
    }

    /// The engine's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The input variables' names, in input order.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.inner.inputs().iter().map(|v| v.name.as_str()))
    }

    /// The output variable's name.
    #[getter]
    fn output(&self) -> String {
        self.inner.output().variable.name.clone()
    }

    /// The output's term names, in decision tie order.
    #[getter]
    fn terms(&self, py: Python<'_>) -> Py<PyTuple> {
        self.terms.clone_ref(py)
    }

    /// Number of rules over all rule blocks.
    #[getter]
    fn n_rules(&self) -> usize {
        self.inner.n_rules()
    }

    /// Evaluates one point: a mapping of input names to values, or a 1-D array in input order.
    fn evaluate(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Evaluation> {
        let values = self.point(py, x)?;
        let e = attached(|| self.inner.evaluate(&values))?;
        Ok(Evaluation {
            degrees: e.term_degrees,
            strengths: e.rule_strengths,
            term_degrees: OnceLock::new(),
            rule_strengths: OnceLock::new(),
            decision: e.decision,
            terms: self.terms.clone_ref(py),
        })
    }

    /// The crisp output for `term_degrees` (an evaluation's) by the output's defuzzifier;
    /// the output's default (NaN unless set) when nothing is activated.
    fn defuzzify(&self, term_degrees: &Bound<'_, PyAny>) -> PyResult<f64> {
        let arr = f64_array(term_degrees, "term_degrees", &[Some(self.inner.n_terms())])?;
        let degrees = arr.as_slice()?;
        attached(|| self.inner.defuzzify(degrees))
    }

    /// Evaluates every row of an (n, n_inputs) array, without the GIL.
    fn evaluate_batch(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<BatchEvaluation> {
        let (n_in, n_t, n_r) = (self.inner.n_inputs(), self.inner.n_terms(), self.inner.n_rules());
        let arr = f64_array(x, "X", &[None, Some(n_in)])?;
        let rows = arr.shape()[0];
        let xs = arr.as_slice()?;
        let engine = &self.inner;
        let (td, rs, ds) = detach(py, || {
            let mut td = vec![0.0; rows * n_t];
            let mut rs = vec![0.0; rows * n_r];
            let mut ds = vec![0usize; rows];
            engine.evaluate_batch(xs, &mut td, &mut rs, &mut ds)?;
            Ok((td, rs, ds.into_iter().map(|d| d as i64).collect::<Vec<i64>>()))
        })?;
        Ok(BatchEvaluation {
            term_degrees: td.into_pyarray(py).reshape([rows, n_t])?.unbind(),
            rule_strengths: rs.into_pyarray(py).reshape([rows, n_r])?.unbind(),
            decisions: ds.into_pyarray(py).unbind(),
            terms: self.terms.clone_ref(py),
        })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Engine(name={:?}, inputs={}, output={:?}, terms={}, n_rules={})",
            self.inner.name,
            self.inputs(py)?,
            self.inner.output().variable.name,
            self.terms.bind(py),
            self.inner.n_rules()
        ))
    }
}

#[pymethods]
impl Evaluation {
    /// Activation degree of every output term, (n_terms,) float64, read-only.
    #[getter]
    fn term_degrees<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        cached(py, &self.term_degrees, &self.degrees)
    }

    /// Firing strength (weight x antecedent degree) of every rule, (n_rules,) float64, read-only.
    #[getter]
    fn rule_strengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        cached(py, &self.rule_strengths, &self.strengths)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let terms = self.terms.bind(py);
        let name = terms.get_item(self.decision).map_or_else(|_| "?".to_string(), |t| t.to_string());
        format!("Evaluation(decision={} ({name}), terms={})", self.decision, terms)
    }
}

#[pymethods]
impl BatchEvaluation {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("BatchEvaluation(rows={}, terms={})", self.decisions.bind(py).len(), self.terms.bind(py))
    }
}
