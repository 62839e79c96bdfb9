//! The exception tree, and the one place core errors become Python exceptions.

use fuzzynav_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(fuzzynav, FuzzyNavError, PyException, "Base class of every error fuzzynav raises.");
create_exception!(fuzzynav, ConfigError, FuzzyNavError, "A parameter or argument is out of its domain.");
create_exception!(fuzzynav, MapError, FuzzyNavError, "A map file or grid is malformed, missing or unwritable.");
create_exception!(fuzzynav, PlanningError, FuzzyNavError, "No plan exists for the given start and goal.");

/// The Python exception for a core error.
pub fn to_py_err(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::Config { .. } => ConfigError::new_err(message),
        Error::Map { .. } => MapError::new_err(message),
        Error::Planning { .. } => PlanningError::new_err(message),
    }
}

/// `?`-friendly conversion of core results.
pub trait OrRaise<T> {
    /// The value, or the mapped Python exception.
    fn or_raise(self) -> PyResult<T>;
}

impl<T> OrRaise<T> for fuzzynav_core::Result<T> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(to_py_err)
    }
}

/// A [`ConfigError`] naming `field` and `value`, in the core's message format.
pub fn config_error(field: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    to_py_err(Error::config(field, value, reason))
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FuzzyNavError", py.get_type::<FuzzyNavError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("MapError", py.get_type::<MapError>())?;
    m.add("PlanningError", py.get_type::<PlanningError>())?;
    Ok(())
}
