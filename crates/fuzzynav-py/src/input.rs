//! Reading Python arguments into Rust data, with errors that name the argument.
//!
//! Arrays arrive as numpy arrays or anything `numpy.asarray` accepts. A float64 C-contiguous
//! array is borrowed without a copy; integer arrays are converted; anything else (strings,
//! objects, complex, booleans where numbers are meant) is a `ConfigError` naming the field.

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyAnyMethods;

use crate::errors::config_error;

/// `numpy.asarray(arr, dtype, order="C")`: unlike `ascontiguousarray` it keeps a 0-d array
/// 0-d, so a scalar where an array is meant fails the shape check instead of passing as (1,).
fn c_contiguous<'py>(np: &Bound<'py, PyModule>, arr: &Bound<'py, PyAny>, dtype: &str) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = pyo3::types::PyDict::new(np.py());
    kwargs.set_item("dtype", dtype)?;
    kwargs.set_item("order", "C")?;
    np.call_method("asarray", (arr,), Some(&kwargs))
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

/// A C-contiguous array of element type `T` and the given rank (`None` in `shape` = any
/// length). One of that dtype is borrowed as it is; anything else goes through
/// `numpy.asarray`, must have a dtype kind in `kinds` (else a `ConfigError` naming `field` and
/// the dtype), passes `check_values`, and is converted to `dtype`.
fn contiguous_array<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
    (kinds, dtype, what): (&str, &str, &str),
    check_values: impl FnOnce(&Bound<'py, PyAny>) -> PyResult<()>,
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    let arr = match obj.cast::<PyArrayDyn<T>>() {
        Ok(a) if a.is_c_contiguous() => a.clone(),
        _ => {
            let np = obj.py().import("numpy")?;
            let raw = np
                .call_method1("asarray", (obj,))
                .map_err(|e| config_error(field, short_repr(obj), &format!("not an array ({e})")))?;
            let kind: String = raw.getattr("dtype")?.getattr("kind")?.extract()?;
            if !kinds.contains(kind.as_str()) {
                let name: String = raw.getattr("dtype")?.str()?.extract()?;
                return Err(config_error(field, format!("array of dtype {name}"), &format!("expected {what}")));
            }
            check_values(&raw)?;
            c_contiguous(&np, &raw, dtype)?.cast_into::<PyArrayDyn<T>>()?
        }
    };
    check_shape(field, arr.shape(), shape)?;
    Ok(arr.readonly())
}

/// A contiguous float64 array; integer arrays are converted.
pub fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    contiguous_array(obj, field, shape, ("fiu", "float64", "a float64 array"), |_| Ok(()))
}

/// A contiguous array of `bool` (numpy dtype `bool`; other dtypes are refused, not cast).
pub fn bool_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, bool>> {
    contiguous_array(obj, field, shape, ("b", "bool", "a bool array"), |_| Ok(()))
}

/// A contiguous array of `int8` (ROS occupancy values); other integer dtypes are converted
/// only when every value fits, floats and the rest are refused.
pub fn i8_array<'py>(
    obj: &Bound<'py, PyAny>,
    field: &str,
    shape: &[Option<usize>],
) -> PyResult<PyReadonlyArrayDyn<'py, i8>> {
    contiguous_array(obj, field, shape, ("iu", "int8", "an integer array"), |raw| {
        if raw.getattr("size")?.extract::<usize>()? == 0 {
            return Ok(());
        }
        // Python ints: exact whatever the dtype (a uint64 maximum would wrap in int64).
        for end in ["min", "max"] {
            let v: i128 = raw.call_method0(end)?.call_method0("item")?.extract()?;
            if !(-128..=127).contains(&v) {
                return Err(config_error(field, format!("value {v}"), "does not fit int8 (occupancy is -1..=100)"));
            }
        }
        Ok(())
    })
}

/// Checks an array's rank and fixed dimensions.
fn check_shape(field: &str, got: &[usize], want: &[Option<usize>]) -> PyResult<()> {
    let ok = got.len() == want.len() && got.iter().zip(want).all(|(g, w)| w.is_none_or(|w| w == *g));
    if ok {
        return Ok(());
    }
    let render = want.iter().map(|w| w.map_or("n".to_string(), |v| v.to_string())).collect::<Vec<_>>().join(", ");
    let trailing = if want.len() == 1 { "," } else { "" };
    Err(config_error(field, format!("array of shape {got:?}"), &format!("expected shape ({render}{trailing})")))
}

/// The float attribute `name` of `obj` (a parameters dataclass read once per call), converted
/// as [`FromArg`] converts an argument named `name`.
pub fn f64_attr(obj: &Bound<'_, PyAny>, name: &Bound<'_, pyo3::types::PyString>) -> PyResult<f64> {
    f64::from_arg(&obj.getattr(name)?, &name.to_string())
}

/// `value` if finite; a `ConfigError` naming `field` otherwise.
pub fn finite(field: &str, value: f64) -> PyResult<f64> {
    fuzzynav_core::error::finite(field, value).map_err(crate::errors::to_py_err)
}

/// A Python `int` in `[lo, hi]`: `TypeError` naming `field` for another type (`bool`
/// included), `ConfigError` for an int out of range (pyo3's own conversion would raise
/// `OverflowError` for a negative count).
fn int_in(obj: &Bound<'_, PyAny>, field: &str, lo: i128, hi: i128, range: &str) -> PyResult<i128> {
    let not_an_integer =
        || pyo3::exceptions::PyTypeError::new_err(format!("{field}: expected an integer, got {}", short_repr(obj)));
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(not_an_integer());
    }
    // Python ints as they are; other integers (numpy's int64, ...) through __index__, as
    // `operator.index` does. numpy's bool_ has no __index__, so it stays refused.
    let index;
    let obj = if obj.is_instance_of::<pyo3::types::PyInt>() {
        obj
    } else {
        index = obj.call_method0("__index__").map_err(|_| not_an_integer())?;
        &index
    };
    match obj.extract::<i128>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(config_error(field, short_repr(obj), &format!("must be an integer in {range}"))),
    }
}

/// An integer in `[0, 2**64)`.
pub fn u64_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<u64> {
    Ok(int_in(obj, field, 0, u64::MAX as i128, "[0, 2**64)")? as u64)
}

/// An integer in `[-2**63, 2**63)`.
pub fn i64_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<i64> {
    Ok(int_in(obj, field, i64::MIN as i128, i64::MAX as i128, "[-2**63, 2**63)")? as i64)
}

/// A non-negative index or count.
pub fn usize_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<usize> {
    Ok(int_in(obj, field, 0, u32::MAX as i128, "[0, 2**32)")? as usize)
}

/// Conversion of a keyword argument, naming it in the error.
pub trait FromArg: Sized {
    /// The value of argument `field`.
    fn from_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Self>;
}

impl FromArg for f64 {
    fn from_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Self> {
        obj.extract::<f64>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!("{field}: expected a number, got {}", short_repr(obj)))
        })
    }
}

impl FromArg for usize {
    fn from_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Self> {
        usize_arg(obj, field)
    }
}

impl FromArg for u8 {
    fn from_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Self> {
        Ok(int_in(obj, field, 0, u8::MAX as i128, "[0, 255]")? as u8)
    }
}

/// A pose `(x, y, theta)`: any sequence or array of three finite numbers.
pub fn pose_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; 3]> {
    finite_numbers(obj, field, ["x", "y", "theta"])
}

/// A point `(x, y)`: any sequence or array of two finite numbers.
pub fn point_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; 2]> {
    finite_numbers(obj, field, ["x", "y"])
}

/// `N` finite numbers given as a sequence or array; a non-finite one is named `field.name`.
fn finite_numbers<const N: usize>(obj: &Bound<'_, PyAny>, field: &str, names: [&str; N]) -> PyResult<[f64; N]> {
    // Fast path for the common tuple of floats (a control loop passes one every cycle):
    // numpy.asarray on a tuple costs more than the whole ray cast of an IR beam.
    // Booleans fall through to the array path, which refuses them as numbers.
    let mut values = [0.0; N];
    let fast = obj.cast::<pyo3::types::PyTuple>().ok().filter(|t| t.len() == N).is_some_and(|t| {
        t.iter()
            .zip(values.iter_mut())
            .all(|(v, out)| !v.is_instance_of::<pyo3::types::PyBool>() && v.extract::<f64>().map(|x| *out = x).is_ok())
    });
    if !fast {
        let arr = f64_array(obj, field, &[Some(N)])?;
        values.copy_from_slice(arr.as_slice()?);
    }
    for (v, name) in values.iter().zip(names) {
        if !v.is_finite() {
            return Err(config_error(&format!("{field}.{name}"), v, "must be finite"));
        }
    }
    Ok(values)
}

/// Rows and columns of a 2-D grid array, both at least 1.
pub fn grid_shape(field: &str, shape: &[usize]) -> PyResult<(usize, usize)> {
    match shape {
        [rows, cols] if *rows > 0 && *cols > 0 => Ok((*rows, *cols)),
        _ => Err(config_error(
            field,
            format!("array of shape {shape:?}"),
            "a grid needs at least one row and one column",
        )),
    }
}

/// A grid cell `(row, col)`: a sequence of two non-negative integers (numpy integers too).
pub fn cell_arg(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<(usize, usize)> {
    let items: Vec<Bound<'_, PyAny>> = match obj.try_iter() {
        Ok(it) if !obj.is_instance_of::<pyo3::types::PyString>() => it.collect::<PyResult<_>>()?,
        _ => {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{field}: expected a (row, col) pair of integers, got {}",
                short_repr(obj)
            )))
        }
    };
    if items.len() != 2 {
        return Err(config_error(field, short_repr(obj), "expected a (row, col) pair of integers"));
    }
    let index = |i: usize| usize_arg(&items[i], &format!("{field}[{i}]"));
    Ok((index(0)?, index(1)?))
}
