//! Reading Python arguments into Rust data, with errors that name the argument.
//!
//! Arrays arrive as numpy arrays or anything `numpy.asarray` accepts. A float64 C-contiguous
//! array is borrowed without a copy; integer arrays are converted; anything else (strings,
//! objects, complex, booleans where numbers are meant) is a `ConfigError` naming the field.

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyAnyMethods;

use crate::errors::config_error;

fn asarray<'py>(obj: &Bound<'py, PyAny>, field: &str, kinds: &str, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = obj.py().import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| config_error(field, short_repr(obj), &format!("not an array ({e})")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !kinds.contains(kind.as_str()) {
        let name: String = arr.getattr("dtype")?.str()?.extract()?;
        return Err(config_error(field, format!("array of dtype {name}"), &format!("expected a {dtype} array")));
    }
    np.call_method1("ascontiguousarray", (arr, dtype))
}

/// A short rendering of a Python value for messages.
pub fn short_repr(obj: &Bound<'_, PyAny>) -> String {
    let s = obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "<unprintable>".to_string());
    if s.chars().count() > 60 {
        format!("{}...", s.chars().take(57).collect::<String>())
    } else {
        s
    }
}

/// A contiguous float64 array of the given rank (`None` in `shape` = any length).
pub fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let arr = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => asarray(obj, field, "fiu", "float64")?.cast_into::<PyArrayDyn<f64>>()?,
    };
    check_shape(field, arr.shape(), shape)?;
    Ok(arr.readonly())
}

/// A contiguous array of `bool` (numpy dtype `bool`; other dtypes are refused, not cast).
pub fn bool_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, bool>> {
    let arr = match obj.cast::<PyArrayDyn<bool>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => asarray(obj, field, "b", "bool")?.cast_into::<PyArrayDyn<bool>>()?,
    };
    check_shape(field, arr.shape(), shape)?;
    Ok(arr.readonly())
}

/// A contiguous array of `int8` (ROS occupancy values); other integer dtypes are converted
/// only when every value fits, floats and the rest are refused.
pub fn i8_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, i8>> {
    let arr = match obj.cast::<PyArrayDyn<i8>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => {
            let wide = asarray(obj, field, "iu", "int64")?;
            let np = obj.py().import("numpy")?;
            let (lo, hi): (i64, i64) = if wide.getattr("size")?.extract::<usize>()? == 0 {
                (0, 0)
            } else {
                (np.call_method1("min", (&wide,))?.extract()?, np.call_method1("max", (&wide,))?.extract()?)
            };
            if lo < -128 || hi > 127 {
                let v = if lo < -128 { lo } else { hi };
                return Err(config_error(field, format!("value {v}"), "does not fit int8 (occupancy is -1..=100)"));
            }
            np.call_method1("ascontiguousarray", (wide, "int8"))?.cast_into::<PyArrayDyn<i8>>()?
        }
    };
    check_shape(field, arr.shape(), shape)?;
    Ok(arr.readonly())
}

fn check_shape(field: &str, got: &[usize], want: &[Option<usize>]) -> PyResult<()> {
    let ok = got.len() == want.len() && got.iter().zip(want).all(|(g, w)| w.is_none_or(|w| w == *g));
    if ok {
        return Ok(());
    }
    let render = want.iter().map(|w| w.map_or("n".to_string(), |v| v.to_string())).collect::<Vec<_>>().join(", ");
    let trailing = if want.len() == 1 { "," } else { "" };
    Err(config_error(field, format!("array of shape {got:?}"), &format!("expected shape ({render}{trailing})")))
}

/// `value` if finite; a `ConfigError` naming `field` otherwise.
pub fn finite(field: &str, value: f64) -> PyResult<f64> {
    fuzzynav_core::error::finite(field, value).map_err(crate::errors::to_py_err)
}

/// An integer in `0..2**64`; `ConfigError` naming `field` otherwise.
pub fn u64_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<u64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() || !obj.is_instance_of::<pyo3::types::PyInt>() {
        return Err(config_error(field, short_repr(obj), "expected an integer"));
    }
    obj.extract().map_err(|_| config_error(field, short_repr(obj), "must be an integer in [0, 2**64)"))
}

/// A pose `(x, y, theta)`: any sequence or array of three finite numbers.
pub fn pose_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; 3]> {
    let arr = f64_array(obj, field, &[Some(3)])?;
    let s = arr.as_slice()?;
    let names = ["x", "y", "theta"];
    for (v, name) in s.iter().zip(names) {
        if !v.is_finite() {
            return Err(config_error(&format!("{field}.{name}"), v, "must be finite"));
        }
    }
    Ok([s[0], s[1], s[2]])
}
