//! The one error type of the core.
//!
//! Every fallible function of `fuzzynav-core` returns [`Result`]. Each variant names the
//! offending field (a function argument, a parameter or a map-file key) and its value, so the
//! message alone tells a user what to fix. The Python bindings map the variants, in one place,
//! onto the `fuzzynav.FuzzyNavError` exception tree.

use std::fmt::Display;
use std::path::Path;

/// What went wrong, with the field and value that caused it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter or argument is out of its domain (NaN, infinite, negative size, wrong
    /// shape, non-convex polygon, ...).
    #[error("{field} = {value}: {reason}")]
    Config {
        /// The argument or parameter, e.g. `max_range_m` or `origins`.
        field: String,
        /// The value as given, rendered for the message.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A map file or grid is malformed, missing or cannot be written.
    #[error("{path}: {field}: {reason}")]
    Map {
        /// The file concerned (or `<grid>` for an in-memory grid).
        path: String,
        /// The key, pixel or part of the file at fault, e.g. `origin` or `image`.
        field: String,
        /// Why it is refused.
        reason: String,
    },
    /// A start or goal that cannot be planned for.
    #[error("{field}: {reason}")]
    Planning {
        /// `start`, `goal`, ...
        field: String,
        /// Why no plan exists.
        reason: String,
    },
}

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A [`Error::Config`] for `field` holding `value`.
    pub fn config(field: impl Into<String>, value: impl Display, reason: impl Into<String>) -> Self {
        Error::Config { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    /// A [`Error::Map`] for `field` of the file at `path`.
    pub fn map(path: &Path, field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Map { path: path.display().to_string(), field: field.into(), reason: reason.into() }
    }
}

/// A float as messages show it: shortest round-trip form, `1e300` rather than 301 digits.
pub fn show(value: f64) -> String {
    format!("{value:?}")
}

/// `value` if it is finite, else a [`Error::Config`] naming `field`.
pub fn finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::config(field, show(value), "must be finite"))
    }
}

/// `value` if it is finite and > 0, else a [`Error::Config`] naming `field`.
pub fn positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::config(field, show(value), "must be finite and > 0"))
    }
}

/// `value` if it is finite and >= 0, else a [`Error::Config`] naming `field`.
pub fn non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::config(field, show(value), "must be finite and >= 0"))
    }
}

/// `value` if it is finite and within `±limit`, else a [`Error::Config`] naming `field`.
pub fn bounded(field: &str, value: f64, limit: f64) -> Result<f64> {
    if value.is_finite() && value.abs() <= limit {
        Ok(value)
    } else {
        Err(Error::config(field, show(value), format!("must be finite and within ±{}", show(limit))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_and_value() {
        let e = positive("max_range_m", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "max_range_m = NaN: must be finite and > 0");
        let e = Error::map(Path::new("a.yaml"), "origin", "yaw must be 0, got 1.5");
        assert_eq!(e.to_string(), "a.yaml: origin: yaw must be 0, got 1.5");
    }
}
