//! `fuzzynav.nf1`: the NF1 wavefront over a boolean grid.

use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::detach::detach;
use crate::input::{bool_array, cell_arg, grid_shape};

/// The NF1 potential: 4-connected unit steps to goal_cell, inf on obstacles and cut-off cells.
#[pyfunction]
pub fn nf1<'py>(
    py: Python<'py>,
    occupied: &Bound<'py, PyAny>,
    goal_cell: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let arr = bool_array(occupied, "occupied", &[None, None])?;
    let (rows, cols) = grid_shape("occupied", arr.shape())?;
    let goal = cell_arg(goal_cell, "goal_cell")?;
    let cells = arr.as_slice()?;
    let potential = detach(py, || fuzzynav_core::nf1::nf1(cells, rows, cols, goal))?;
    potential.into_pyarray(py).reshape([rows, cols])
}
