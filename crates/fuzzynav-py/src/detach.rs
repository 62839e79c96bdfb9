//! The helper every heavy entry point goes through: run core code without the GIL, catch a
//! panic (a fuzzynav bug) as `FuzzyNavError` instead of letting it reach Python, and map the
//! core's error.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::prelude::*;

use crate::errors::{FuzzyNavError, OrRaise};

/// Runs `work` with the GIL released.
pub fn detach<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    F: Send + FnOnce() -> fuzzynav_core::Result<T>,
    T: Send,
{
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(result) => result.or_raise(),
        Err(panic) => Err(internal_error(panic)),
    }
}

/// Runs `work` holding the GIL, with the same panic and error handling as [`detach`]: for
/// per-cycle calls of a few microseconds, where releasing and retaking the GIL would cost a
/// good part of the work.
pub fn attached<T>(work: impl FnOnce() -> fuzzynav_core::Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(result) => result.or_raise(),
        Err(panic) => Err(internal_error(panic)),
    }
}

/// The `FuzzyNavError` for a caught panic.
fn internal_error(panic: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    FuzzyNavError::new_err(format!("internal error in fuzzynav (please report it): {what}"))
}
