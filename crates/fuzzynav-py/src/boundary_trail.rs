//! `fuzzynav.BoundaryTrail`: the Bug baselines' trail of boundary poses and its loop-closure
//! search. Per-cycle calls of well under a microsecond: they run holding the GIL (`attached`).

use fuzzynav_core::boundary_trail::BoundaryTrail as CoreTrail;
use pyo3::prelude::*;

use crate::detach::attached;

/// The poses passed along one followed boundary, kept by grid cell of `tolerance_m`'s size so
/// the loop-closure test looks only at the 3 x 3 cells around the robot.
#[pyclass(module = "fuzzynav._fuzzynav")]
pub struct BoundaryTrail {
    inner: CoreTrail,
}

#[pymethods]
impl BoundaryTrail {
    #[new]
    fn new(tolerance_m: f64, heading_tolerance_rad: f64) -> PyResult<Self> {
        Ok(BoundaryTrail { inner: attached(|| CoreTrail::new(tolerance_m, heading_tolerance_rad))? })
    }

    /// Keeps the pose (x_m, y_m, theta_rad) reached at boundary length at_m.
    fn add(&mut self, x_m: f64, y_m: f64, theta_rad: f64, at_m: f64) -> PyResult<()> {
        attached(|| self.inner.add(x_m, y_m, theta_rad, at_m))
    }

    /// The boundary length of the earliest pose passed at or before latest_m that lies within
    /// the tolerances of (x_m, y_m, theta_rad); None when there is none.
    fn earliest_closing(&self, x_m: f64, y_m: f64, theta_rad: f64, latest_m: f64) -> PyResult<Option<f64>> {
        attached(|| self.inner.earliest_closing(x_m, y_m, theta_rad, latest_m))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}
