//! `fuzzynav.GridMap`: occupancy grids and the ROS map_server format.

use std::path::PathBuf;

use fuzzynav_core::grid_map::GridMap as CoreGridMap;
use fuzzynav_core::map_yaml::{self, SaveMode};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::detach::detach;
use crate::errors::{config_error, OrRaise};
use crate::input::{bool_array, f64_array, finite, grid_shape, i8_array, short_repr, usize_arg};

/// An occupancy grid: row 0 at the bottom, ROS values (-1 unknown, 0 free .. 100 occupied).
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct GridMap {
    pub(crate) inner: CoreGridMap,
}

fn origin_arg(origin: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    let arr = f64_array(origin, "origin", &[Some(2)])?;
    let s = arr.as_slice()?;
    Ok([s[0], s[1]])
}

fn grid_2d<'py, T: numpy::Element>(
    py: Python<'py>,
    v: Vec<T>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    v.into_pyarray(py).reshape([rows, cols])
}

fn path_arg(path: &Bound<'_, PyAny>, field: &str) -> PyResult<PathBuf> {
    path.extract::<PathBuf>().map_err(|_| config_error(field, short_repr(path), "expected a path (str or os.PathLike)"))
}

#[pymethods]
impl GridMap {
    #[new]
    #[pyo3(signature = (occupancy, cell_m, origin = None))]
    fn new(occupancy: &Bound<'_, PyAny>, cell_m: f64, origin: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let arr = i8_array(occupancy, "occupancy", &[None, None])?;
        let (rows, cols) = grid_shape("occupancy", arr.shape())?;
        let origin = origin.map(origin_arg).transpose()?.unwrap_or([0.0, 0.0]);
        Ok(GridMap { inner: CoreGridMap::new(rows, cols, cell_m, origin, arr.as_slice()?.to_vec()).or_raise()? })
    }

    /// A grid from a boolean mask (True = occupied, False = free).
    #[staticmethod]
    #[pyo3(signature = (occupied, cell_m, origin = None))]
    fn from_occupied(occupied: &Bound<'_, PyAny>, cell_m: f64, origin: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let arr = bool_array(occupied, "occupied", &[None, None])?;
        let (rows, cols) = grid_shape("occupied", arr.shape())?;
        let origin = origin.map(origin_arg).transpose()?.unwrap_or([0.0, 0.0]);
        Ok(GridMap { inner: CoreGridMap::from_occupied(rows, cols, cell_m, origin, arr.as_slice()?).or_raise()? })
    }

    /// Loads a ROS map_server map (YAML + PGM/PNG).
    #[staticmethod]
    fn load(py: Python<'_>, yaml_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = path_arg(yaml_path, "yaml_path")?;
        Ok(GridMap { inner: detach(py, || map_yaml::load(&path))? })
    }

    /// Saves as a ROS map_server map: the YAML and `<stem>.pgm` beside it, written atomically.
    /// `mode="trinary"` (map_saver's 0/205/254) or `mode="raw"` (lossless occupancy values).
    #[pyo3(signature = (yaml_path, mode = "trinary"))]
    fn save(&self, py: Python<'_>, yaml_path: &Bound<'_, PyAny>, mode: &str) -> PyResult<()> {
        let path = path_arg(yaml_path, "yaml_path")?;
        let mode = match mode {
            "trinary" => SaveMode::Trinary,
            "raw" => SaveMode::Raw,
            other => return Err(config_error("mode", format!("{other:?}"), "expected \"trinary\" or \"raw\"")),
        };
        let grid = &self.inner;
        detach(py, || map_yaml::save(grid, &path, mode))
    }

    /// The ROS occupancy values, int8 (rows, cols): -1 unknown, 0..100.
    #[getter]
    fn occupancy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i8>>> {
        grid_2d(py, self.inner.occupancy().to_vec(), self.inner.rows(), self.inner.cols())
    }

    /// Occupied cells (value 100), bool (rows, cols).
    #[getter]
    fn occupied<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        grid_2d(py, self.inner.occupied_mask(), self.inner.rows(), self.inner.cols())
    }

    /// Unknown cells (value -1), bool (rows, cols).
    #[getter]
    fn unknown<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        grid_2d(py, self.inner.unknown_mask(), self.inner.rows(), self.inner.cols())
    }

    /// Free cells (value 0), bool (rows, cols).
    #[getter]
    fn free<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        grid_2d(py, self.inner.free_mask(), self.inner.rows(), self.inner.cols())
    }

    /// (rows, cols).
    #[getter]
    fn shape(&self) -> (usize, usize) {
        (self.inner.rows(), self.inner.cols())
    }

    /// Cell side in metres.
    #[getter]
    fn cell_m(&self) -> f64 {
        self.inner.cell_m()
    }

    /// World position (x, y) of the lower-left corner of cell (0, 0).
    #[getter]
    fn origin(&self) -> (f64, f64) {
        let [x, y] = self.inner.origin_xy();
        (x, y)
    }

    /// Width of the grid in metres.
    #[getter]
    fn width_m(&self) -> f64 {
        self.inner.width_m()
    }

    /// Height of the grid in metres.
    #[getter]
    fn height_m(&self) -> f64 {
        self.inner.height_m()
    }

    /// The (row, col) of the cell holding world point (x, y), or None outside the grid.
    fn world_to_cell(&self, x: f64, y: f64) -> PyResult<Option<(usize, usize)>> {
        Ok(self.inner.world_to_cell(finite("x", x)?, finite("y", y)?))
    }

    /// The world position (x, y) of the centre of cell (row, col).
    fn cell_to_world(&self, row: &Bound<'_, PyAny>, col: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let (row, col) = (usize_arg(row, "row")?, usize_arg(col, "col")?);
        if row >= self.inner.rows() {
            return Err(config_error("row", row, &format!("must be < rows = {}", self.inner.rows())));
        }
        if col >= self.inner.cols() {
            return Err(config_error("col", col, &format!("must be < cols = {}", self.inner.cols())));
        }
        let [x, y] = self.inner.cell_center(row, col);
        Ok((x, y))
    }

    /// A copy with the occupied cells grown by an exact disk of radius_m (configuration space).
    fn dilate(&self, py: Python<'_>, radius_m: f64) -> PyResult<GridMap> {
        let grid = &self.inner;
        Ok(GridMap { inner: detach(py, || grid.dilate(radius_m))? })
    }

    /// A copy with the cells where mask is True set to occupied (100), the others unchanged.
    fn with_occupied(&self, mask: &Bound<'_, PyAny>) -> PyResult<GridMap> {
        let arr = bool_array(mask, "mask", &[None, None])?;
        let (rows, cols) = (self.inner.rows(), self.inner.cols());
        if arr.shape() != [rows, cols] {
            return Err(config_error(
                "mask",
                format!("array of shape {:?}", arr.shape()),
                &format!("expected the grid's shape ({rows}, {cols})"),
            ));
        }
        Ok(GridMap { inner: self.inner.with_occupied(arr.as_slice()?).or_raise()? })
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<GridMap>().is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        let [x, y] = self.inner.origin_xy();
        format!(
            "GridMap(shape=({}, {}), cell_m={}, origin=({x}, {y}))",
            self.inner.rows(),
            self.inner.cols(),
            self.inner.cell_m()
        )
    }
}
