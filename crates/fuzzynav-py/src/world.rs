//! `fuzzynav.World`: the exact simulated world.

use fuzzynav_core::world::{Contact as CoreContact, World as CoreWorld};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::detach::detach;
use crate::errors::OrRaise;
use crate::grid_map::GridMap;
use crate::input::f64_array;

/// An arena with boundary walls and convex obstacles, known or unknown.
#[pyclass(module = "fuzzynav._fuzzynav")]
pub struct World {
    pub(crate) inner: CoreWorld,
}

/// A disk touching an obstacle.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Contact {
    /// Index of the obstacle touched.
    #[pyo3(get)]
    obstacle: usize,
    /// The obstacle's boundary point nearest the disk centre, (x, y).
    #[pyo3(get)]
    point: (f64, f64),
    /// Outward unit normal of the obstacle there.
    #[pyo3(get)]
    normal: (f64, f64),
    /// How far the disk reaches into the obstacle; 0 for a touch.
    #[pyo3(get)]
    depth_m: f64,
}

impl From<CoreContact> for Contact {
    fn from(c: CoreContact) -> Self {
        Contact { obstacle: c.obstacle, point: c.point.into(), normal: c.normal.into(), depth_m: c.depth_m }
    }
}

#[pymethods]
impl Contact {
    fn __repr__(&self) -> String {
        format!(
            "Contact(obstacle={}, point={:?}, normal={:?}, depth_m={})",
            self.obstacle, self.point, self.normal, self.depth_m
        )
    }
}

/// One obstacle of a world.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Obstacle {
    /// Counter-clockwise vertices, shape (k, 2).
    #[pyo3(get)]
    vertices: Py<PyArray2<f64>>,
    /// Whether the robot's map knows it.
    #[pyo3(get)]
    known: bool,
    /// Whether it is one of the four boundary walls.
    #[pyo3(get)]
    wall: bool,
}

#[pymethods]
impl World {
    #[new]
    fn new(width_m: f64, height_m: f64) -> PyResult<Self> {
        Ok(World { inner: CoreWorld::new(width_m, height_m).or_raise()? })
    }

    /// A world whose obstacles are the occupied cells of a grid (a real building map).
    #[staticmethod]
    fn from_grid(py: Python<'_>, grid: &GridMap) -> PyResult<Self> {
        let g = &grid.inner;
        Ok(World { inner: detach(py, || CoreWorld::from_grid(g))? })
    }

    /// The arena (x_min, y_min, x_max, y_max), walls outside it.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let [a, b, c, d] = self.inner.bounds();
        (a, b, c, d)
    }

    /// Every obstacle, the four walls first.
    #[getter]
    fn obstacles(&self, py: Python<'_>) -> PyResult<Vec<Obstacle>> {
        self.inner
            .obstacles()
            .iter()
            .map(|o| {
                let flat: Vec<f64> = o.polygon.points().iter().flat_map(|p| [p.x, p.y]).collect();
                let k = flat.len() / 2;
                let vertices = flat.into_pyarray(py).reshape([k, 2])?.unbind();
                Ok(Obstacle { vertices, known: o.known, wall: o.wall })
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.inner.obstacles().len()
    }

    /// Adds the axis-aligned box with corners (x0, y0), (x1, y1); returns its index.
    #[pyo3(signature = (x0, y0, x1, y1, known = true))]
    fn add_box(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, known: bool) -> PyResult<usize> {
        self.inner.add_box(x0, y0, x1, y1, known).or_raise()
    }

    /// Adds a convex polygon, vertices of shape (k, 2) in either orientation; returns its index.
    #[pyo3(signature = (vertices, known = true))]
    fn add_polygon(&mut self, vertices: &Bound<'_, PyAny>, known: bool) -> PyResult<usize> {
        let arr = f64_array(vertices, "vertices", &[None, Some(2)])?;
        let (pts, _) = arr.as_slice()?.as_chunks::<2>();
        self.inner.add_polygon(pts, known).or_raise()
    }

    /// Exact distance from each origin (n, 2) along each angle (n,) to the nearest obstacle;
    /// max_range_m where nothing is hit, 0 for an origin inside an obstacle.
    #[pyo3(signature = (origins, angles_rad, max_range_m, known_only = false))]
    fn cast_rays<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        angles_rad: &Bound<'py, PyAny>,
        max_range_m: f64,
        known_only: bool,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let origins = f64_array(origins, "origins", &[None, Some(2)])?;
        let angles = f64_array(angles_rad, "angles_rad", &[None])?;
        let (o, _) = origins.as_slice()?.as_chunks::<2>();
        let a = angles.as_slice()?;
        let world = &self.inner;
        let out = detach(py, || {
            let mut out = vec![0.0; o.len()];
            world.cast_rays(o, a, max_range_m, known_only, &mut out).map(|_| out)
        })?;
        Ok(out.into_pyarray(py))
    }

    /// Whether the open disk overlaps an obstacle (a touch is not a collision).
    #[pyo3(signature = (x, y, radius_m, known_only = false))]
    fn collides_disk(&self, x: f64, y: f64, radius_m: f64, known_only: bool) -> PyResult<bool> {
        self.inner.collides_disk([x, y], radius_m, known_only).or_raise()
    }

    /// The deepest contact of the disk with an obstacle (boundary distance <= radius), or None.
    #[pyo3(signature = (x, y, radius_m, known_only = false))]
    fn contact_disk(&self, x: f64, y: f64, radius_m: f64, known_only: bool) -> PyResult<Option<Contact>> {
        Ok(self.inner.contacts_disk([x, y], radius_m, known_only).or_raise()?.into_iter().next().map(Contact::from))
    }

    /// Every contact of the disk with an obstacle, deepest first.
    #[pyo3(signature = (x, y, radius_m, known_only = false))]
    fn contacts_disk(&self, x: f64, y: f64, radius_m: f64, known_only: bool) -> PyResult<Vec<Contact>> {
        Ok(self.inner.contacts_disk([x, y], radius_m, known_only).or_raise()?.into_iter().map(Contact::from).collect())
    }

    /// The occupancy grid of the arena: a cell is occupied when its open square overlaps an
    /// obstacle (known ones only when known_only).
    #[pyo3(signature = (cell_m = 0.1, known_only = true))]
    fn rasterize(&self, py: Python<'_>, cell_m: f64, known_only: bool) -> PyResult<GridMap> {
        let world = &self.inner;
        Ok(GridMap { inner: detach(py, || world.rasterize(cell_m, known_only))? })
    }

    fn __repr__(&self) -> String {
        let [x0, y0, x1, y1] = self.inner.bounds();
        format!("World(bounds=({x0}, {y0}, {x1}, {y1}), obstacles={})", self.inner.obstacles().len())
    }
}
