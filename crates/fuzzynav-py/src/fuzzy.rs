//! `fuzzynav.fuzzy.Engine`: the fuzzy controller, its FLL rule files, single and batch
//! evaluation.

use std::path::PathBuf;

use fuzzynav_core::fuzzy::Engine as CoreEngine;
use fuzzynav_core::{fis, fll};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyList, PyMapping, PyString, PyTuple};

use crate::detach::{attached, detach};
use crate::errors::config_error;
use crate::input::{f64_array, short_repr};

/// A fuzzy inference engine (multiple inputs, one output), read from the fuzzylite language.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Engine {
    inner: CoreEngine,
}

/// One evaluation: every output term's degree, every rule's strength, the decision.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Evaluation {
    /// Activation degree of every output term, (n_terms,) float64.
    #[pyo3(get)]
    term_degrees: Py<PyArray1<f64>>,
    /// Firing strength (weight x antecedent degree) of every rule, (n_rules,) float64.
    #[pyo3(get)]
    rule_strengths: Py<PyArray1<f64>>,
    /// Index into `terms` of the highest-activated term (ties and nothing firing: earliest).
    #[pyo3(get)]
    decision: usize,
    /// The output's term names.
    #[pyo3(get)]
    terms: Vec<String>,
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
    terms: Vec<String>,
}

impl Engine {
    fn term_names(&self) -> Vec<String> {
        self.inner.output().variable.terms.iter().map(|t| t.name.clone()).collect()
    }

    /// One value per input from a mapping of names or a 1-D sequence in input order.
    fn point(&self, x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let inputs = self.inner.inputs();
        let number = |v: &Bound<'_, PyAny>, field: &str| -> PyResult<f64> {
            if v.is_instance_of::<PyBool>() {
                return Err(config_error(field, short_repr(v), "expected a number"));
            }
            v.extract::<f64>().map_err(|_| config_error(field, short_repr(v), "expected a number"))
        };
        if let Ok(m) = x.cast::<PyMapping>() {
            let mut values = Vec::with_capacity(inputs.len());
            for v in inputs {
                let item =
                    m.get_item(v.name.as_str()).map_err(|_| config_error("x", &v.name, "missing input variable"))?;
                values.push(number(&item, &v.name)?);
            }
            if m.len()? != inputs.len() {
                for key in m.keys()?.iter() {
                    let known = key.extract::<String>().is_ok_and(|k| inputs.iter().any(|v| v.name == k));
                    if !known {
                        let names = inputs.iter().map(|v| v.name.as_str()).collect::<Vec<_>>().join(", ");
                        return Err(config_error(
                            "x",
                            short_repr(&key),
                            &format!("unknown input variable (expected {names})"),
                        ));
                    }
                }
            }
            return Ok(values);
        }
        // Fast path for a list or tuple of numbers; anything else goes through numpy.
        if x.is_instance_of::<PyList>() || x.is_instance_of::<PyTuple>() {
            let items: Vec<Bound<'_, PyAny>> = x.try_iter()?.collect::<PyResult<_>>()?;
            if items.len() == inputs.len() {
                return items.iter().zip(inputs).map(|(item, v)| number(item, &v.name)).collect();
            }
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
        Ok(Engine { inner })
    }

    /// Reads a MATLAB `.fis` file (Mamdani, or zero-order Sugeno with constant outputs).
    #[staticmethod]
    fn from_fis(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            crate::errors::config_error("path", path.display(), &format!("cannot read the FIS file: {e}"))
        })?;
        let inner = detach(py, || fis::from_fis(&text))?;
        Ok(Engine { inner })
    }

    /// Reads FLL text.
    #[staticmethod]
    fn from_fll_text(text: &str) -> PyResult<Self> {
        Ok(Engine { inner: attached(|| fll::from_fll(text))? })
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
    fn inputs(&self) -> Vec<String> {
        self.inner.inputs().iter().map(|v| v.name.clone()).collect()
    }

    /// The output variable's name.
    #[getter]
    fn output(&self) -> String {
        self.inner.output().variable.name.clone()
    }

    /// The output's term names, in decision tie order.
    #[getter]
    fn terms(&self) -> Vec<String> {
        self.term_names()
    }

    /// Number of rules over all rule blocks.
    #[getter]
    fn n_rules(&self) -> usize {
        self.inner.n_rules()
    }

    /// Evaluates one point: a mapping of input names to values, or a 1-D array in input order.
    fn evaluate(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<Evaluation> {
        let values = self.point(x)?;
        let e = attached(|| self.inner.evaluate(&values))?;
        Ok(Evaluation {
            term_degrees: e.term_degrees.into_pyarray(py).unbind(),
            rule_strengths: e.rule_strengths.into_pyarray(py).unbind(),
            decision: e.decision,
            terms: self.term_names(),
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
            terms: self.term_names(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Engine(name={:?}, inputs={:?}, output={:?}, terms={:?}, n_rules={})",
            self.inner.name,
            self.inputs(),
            self.inner.output().variable.name,
            self.term_names(),
            self.inner.n_rules()
        )
    }
}

#[pymethods]
impl Evaluation {
    fn __repr__(&self) -> String {
        let name = self.terms.get(self.decision).map_or("?", String::as_str);
        format!("Evaluation(decision={} ({name}), terms={:?})", self.decision, self.terms)
    }
}

#[pymethods]
impl BatchEvaluation {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!("BatchEvaluation(rows={}, terms={:?})", self.decisions.bind(py).len(), self.terms)
    }
}
