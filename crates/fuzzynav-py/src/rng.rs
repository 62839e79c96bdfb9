//! `fuzzynav.Rng`: the run's seeded generator, shared by Rust and Python code.

use fuzzynav_core::rng::Rng as CoreRng;
use pyo3::prelude::*;

use crate::errors::config_error;
use crate::input::{finite, i64_arg, u64_arg};

/// A seeded PCG-64 generator; `Rng(seed, stream)` gives the same bits on every machine.
#[pyclass(module = "fuzzynav._fuzzynav")]
pub struct Rng {
    pub(crate) inner: CoreRng,
    seed: u64,
    stream: u64,
}

#[pymethods]
impl Rng {
    #[new]
    #[pyo3(signature = (seed, stream = None))]
    fn new(seed: &Bound<'_, PyAny>, stream: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let seed = u64_arg(seed, "seed")?;
        let stream = stream.map(|s| u64_arg(s, "stream")).transpose()?.unwrap_or(0);
        Ok(Rng { inner: CoreRng::with_stream(seed, stream), seed, stream })
    }

    /// The seed this generator was made from.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The stream this generator was made from.
    #[getter]
    fn stream(&self) -> u64 {
        self.stream
    }

    /// The next 64 random bits as an int.
    fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// A uniform float in [low, high).
    #[pyo3(signature = (low = 0.0, high = 1.0))]
    fn uniform(&mut self, low: f64, high: f64) -> PyResult<f64> {
        let (lo, hi) = (finite("low", low)?, finite("high", high)?);
        if hi < lo {
            return Err(config_error("high", hi, &format!("must be >= low = {lo}")));
        }
        Ok(self.inner.uniform(lo, hi))
    }

    /// A Gaussian float with the given mean and standard deviation.
    #[pyo3(signature = (mean = 0.0, std = 1.0))]
    fn normal(&mut self, mean: f64, std: f64) -> PyResult<f64> {
        let (mean, std) = (finite("mean", mean)?, finite("std", std)?);
        if std < 0.0 {
            return Err(config_error("std", std, "must be >= 0"));
        }
        Ok(self.inner.normal(mean, std))
    }

    /// A uniform integer in [low, high).
    fn integers(&mut self, low: &Bound<'_, PyAny>, high: &Bound<'_, PyAny>) -> PyResult<i64> {
        let (low, high) = (i64_arg(low, "low")?, i64_arg(high, "high")?);
        if high <= low {
            return Err(config_error("high", high, &format!("must be > low = {low}")));
        }
        Ok(self.inner.integer(low, high))
    }

    fn __repr__(&self) -> String {
        format!("Rng(seed={}, stream={})", self.seed, self.stream)
    }
}
