//! `fuzzynav.plan` and its `Plan`: NF1 on the configuration space, path and subgoals.

use fuzzynav_core::plan::{plan as core_plan, plan_from_first as core_plan_from_first, Plan as CorePlan, PlanParams};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::detach::detach;
use crate::errors::config_error;
use crate::grid_map::GridMap;
use crate::input::{bool_array, f64_array, point_arg};

/// A plan: the NF1 path from the start, its subgoals and length.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Plan {
    /// The path, (n, 2) metres: the exact start, cell centres, the exact goal.
    #[pyo3(get)]
    path_xy: Py<PyArray2<f64>>,
    /// The path's cells, (n, 2) int64 (row, col), start cell first.
    #[pyo3(get)]
    path_cells: Py<PyArray2<i64>>,
    /// End points of the straight obstacle-free segments, (m, 2) metres; the goal last.
    #[pyo3(get)]
    subgoals_xy: Py<PyArray2<f64>>,
    /// Length of the polyline start -> subgoals, metres.
    #[pyo3(get)]
    length_m: f64,
    /// The NF1 potential, (rows, cols) float64, inf where blocked or cut off.
    #[pyo3(get)]
    potential: Py<PyArray2<f64>>,
    /// The configuration space planned in, (rows, cols) bool, True = blocked.
    #[pyo3(get)]
    c_space: Py<PyArray2<bool>>,
}

/// `points` as an (n, 2) array, read-only so a Plan stays as it was computed.
fn points<'py, T: numpy::Element + Copy>(py: Python<'py>, points: &[[T; 2]]) -> PyResult<Py<PyArray2<T>>> {
    let flat: Vec<T> = points.iter().flatten().copied().collect();
    frozen(flat.into_pyarray(py).reshape([points.len(), 2])?)
}

fn frozen<T: numpy::Element>(arr: Bound<'_, PyArray2<T>>) -> PyResult<Py<PyArray2<T>>> {
    arr.call_method1("setflags", (false,))?;
    Ok(arr.unbind())
}

impl Plan {
    fn from_core(py: Python<'_>, p: CorePlan, rows: usize, cols: usize) -> PyResult<Self> {
        let cells: Vec<[i64; 2]> = p.path_cells.iter().map(|&[r, c]| [r as i64, c as i64]).collect();
        Ok(Plan {
            path_xy: points(py, &p.path_xy)?,
            path_cells: points(py, &cells)?,
            subgoals_xy: points(py, &p.subgoals_xy)?,
            length_m: p.length_m,
            potential: frozen(p.potential.into_pyarray(py).reshape([rows, cols])?)?,
            c_space: frozen(p.c_space.into_pyarray(py).reshape([rows, cols])?)?,
        })
    }
}

#[pymethods]
impl Plan {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Plan(path points={}, subgoals={}, length_m={})",
            self.path_xy.bind(py).shape()[0],
            self.subgoals_xy.bind(py).shape()[0],
            self.length_m
        )
    }
}

/// The `sensed` mask as a row-major slice owner, checked against the grid's shape.
fn sensed_mask<'py>(
    sensed: Option<&Bound<'py, PyAny>>,
    rows: usize,
    cols: usize,
) -> PyResult<Option<numpy::PyReadonlyArrayDyn<'py, bool>>> {
    let sensed = sensed.map(|s| bool_array(s, "sensed", &[None, None])).transpose()?;
    if let Some(s) = &sensed {
        if s.shape() != [rows, cols] {
            return Err(config_error(
                "sensed",
                format!("array of shape {:?}", s.shape()),
                &format!("expected the grid's shape ({rows}, {cols})"),
            ));
        }
    }
    Ok(sensed)
}

/// Plans from start_xy to goal_xy on grid with NF1 in the configuration space.
#[pyfunction]
#[pyo3(signature = (grid, start_xy, goal_xy, robot_radius_m, margin_m = 0.05, *, sensed = None, unknown_is_occupied = true))]
#[allow(clippy::too_many_arguments)]
pub fn plan(
    py: Python<'_>,
    grid: &GridMap,
    start_xy: &Bound<'_, PyAny>,
    goal_xy: &Bound<'_, PyAny>,
    robot_radius_m: f64,
    margin_m: f64,
    sensed: Option<&Bound<'_, PyAny>>,
    unknown_is_occupied: bool,
) -> PyResult<Plan> {
    let start = point_arg(start_xy, "start_xy")?;
    let goal = point_arg(goal_xy, "goal_xy")?;
    let g = &grid.inner;
    let (rows, cols) = (g.rows(), g.cols());
    let sensed = sensed_mask(sensed, rows, cols)?;
    let sensed = sensed.as_ref().map(|s| s.as_slice()).transpose()?;
    let params = PlanParams { robot_radius_m, margin_m, unknown_is_occupied };
    let p = detach(py, || core_plan(g, start, goal, &params, sensed))?;
    Plan::from_core(py, p, rows, cols)
}

/// Plans from the first of starts_xy (n, 2) that has a plan: (its index, the plan), the same
/// as calling plan on each in turn, with the NF1 field computed once.
#[pyfunction]
#[pyo3(signature = (grid, starts_xy, goal_xy, robot_radius_m, margin_m = 0.05, *, sensed = None, unknown_is_occupied = true))]
#[allow(clippy::too_many_arguments)]
pub fn plan_from_first(
    py: Python<'_>,
    grid: &GridMap,
    starts_xy: &Bound<'_, PyAny>,
    goal_xy: &Bound<'_, PyAny>,
    robot_radius_m: f64,
    margin_m: f64,
    sensed: Option<&Bound<'_, PyAny>>,
    unknown_is_occupied: bool,
) -> PyResult<(usize, Plan)> {
    let starts = f64_array(starts_xy, "starts_xy", &[None, Some(2)])?;
    let (starts, _) = starts.as_slice()?.as_chunks::<2>();
    let goal = point_arg(goal_xy, "goal_xy")?;
    let g = &grid.inner;
    let (rows, cols) = (g.rows(), g.cols());
    let sensed = sensed_mask(sensed, rows, cols)?;
    let sensed = sensed.as_ref().map(|s| s.as_slice()).transpose()?;
    let params = PlanParams { robot_radius_m, margin_m, unknown_is_occupied };
    let (index, p) = detach(py, || core_plan_from_first(g, starts, goal, &params, sensed))?;
    Ok((index, Plan::from_core(py, p, rows, cols)?))
}
