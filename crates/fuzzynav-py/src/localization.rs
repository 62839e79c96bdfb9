//! `fuzzynav.Localizer` and its `Localization`: behavior LO, matching readings to the known map.
//!
//! The distance field is built once in the constructor; `localize` scores a few thousand poses
//! (about a millisecond), so it runs without the GIL (`detach`).

use fuzzynav_core::localization::{Localization as CoreLocalization, Localizer as CoreLocalizer, LocalizerParams};
use fuzzynav_core::nomad200::Nomad200 as CoreNomad200;
use pyo3::prelude::*;

use crate::detach::detach;
use crate::errors::config_error;
use crate::grid_map::GridMap;
use crate::input::{f64_array, pose_arg};
use crate::nomad200::Nomad200;

/// The outcome of one localization.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Localization {
    inner: CoreLocalization,
}

#[pymethods]
impl Localization {
    /// The new belief (x, y, theta); the believed pose itself when not found. Theta is the
    /// believed heading plus the correction (not wrapped).
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let [x, y, t] = self.inner.pose;
        (x, y, t)
    }

    /// Whether a clear cluster was found; if not, pose is the believed pose and reason says why.
    #[getter]
    fn found(&self) -> bool {
        self.inner.found
    }

    /// Kept candidates in the largest cluster.
    #[getter]
    fn cluster_size(&self) -> usize {
        self.inner.cluster_size
    }

    /// Share of the readings with a hit that lie within robust_cutoff_m of the map at the
    /// refined pose, in [0, 1] (0 without hits).
    #[getter]
    fn quality(&self) -> f64 {
        self.inner.quality
    }

    /// Poses scored, over the coarse grid and the refinement levels.
    #[getter]
    fn candidates(&self) -> usize {
        self.inner.candidates
    }

    /// Readings that carry a hit (below the maximum range; a sonar also above its minimum).
    #[getter]
    fn hits(&self) -> usize {
        self.inner.hits
    }

    /// How much more (weighted squared residuals, about chi-square) the best distinct other
    /// hypothesis costs than the chosen one; inf when there is none, 0 without a search.
    #[getter]
    fn margin(&self) -> f64 {
        self.inner.margin
    }

    /// Why the localization was not found; "" when it was.
    #[getter]
    fn reason(&self) -> &str {
        &self.inner.reason
    }

    fn __repr__(&self) -> String {
        let l = &self.inner;
        let [x, y, t] = l.pose;
        format!(
            "Localization(pose=({x:?}, {y:?}, {t:?}), found={}, cluster_size={}, quality={:?}, candidates={}, \
             hits={}, margin={:?}, reason={:?})",
            if l.found { "True" } else { "False" },
            l.cluster_size,
            l.quality,
            l.candidates,
            l.hits,
            l.margin,
            l.reason
        )
    }
}

/// A count argument: a ConfigError naming it when negative.
fn count(field: &str, v: i64) -> PyResult<usize> {
    usize::try_from(v).map_err(|_| config_error(field, v, "must be >= 0"))
}

/// Localization by matching readings to a known grid (SPEC section 7): a grid search around
/// the believed pose scored on the map's distance field, the best candidates clustered, the
/// largest cluster's mean refined. See docs/decisions.md for the choices and measured figures.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Localizer {
    inner: CoreLocalizer,
}

#[pymethods]
impl Localizer {
    #[new]
    #[pyo3(signature = (
        known_grid, *, robot = None, search_xy_m = 0.5, search_theta_rad = 0.17453292519943295,
        step_xy_m = 0.1, step_theta_rad = 0.03490658503988659, keep_count = 50, cluster_xy_m = 0.15,
        cluster_theta_rad = 0.08726646259971647, refine_levels = 2, robust_cutoff_m = 0.2, min_hits = 6,
        min_margin = 3.0, min_inlier_fraction = 0.35, outside_is_occupied = true, raycast_refine = true,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        known_grid: &GridMap,
        robot: Option<&Nomad200>,
        search_xy_m: f64,
        search_theta_rad: f64,
        step_xy_m: f64,
        step_theta_rad: f64,
        keep_count: i64,
        cluster_xy_m: f64,
        cluster_theta_rad: f64,
        refine_levels: i64,
        robust_cutoff_m: f64,
        min_hits: i64,
        min_margin: f64,
        min_inlier_fraction: f64,
        outside_is_occupied: bool,
        raycast_refine: bool,
    ) -> PyResult<Self> {
        let params = LocalizerParams {
            search_xy_m,
            search_theta_rad,
            step_xy_m,
            step_theta_rad,
            keep_count: count("keep_count", keep_count)?,
            cluster_xy_m,
            cluster_theta_rad,
            refine_levels: count("refine_levels", refine_levels)?,
            robust_cutoff_m,
            min_hits: count("min_hits", min_hits)?,
            min_margin,
            min_inlier_fraction,
            outside_is_occupied,
            raycast_refine,
        };
        let robot = robot.map_or_else(CoreNomad200::default, |r| r.inner.clone());
        let grid = &known_grid.inner;
        let inner = detach(py, || CoreLocalizer::new(grid, &robot, params))?;
        Ok(Localizer { inner })
    }

    /// Localizes from readings (metres, sensor 0 forward, counter-clockwise) taken at the true
    /// pose, starting from the believed pose (x, y, theta).
    fn localize(
        &self,
        py: Python<'_>,
        believed_pose: &Bound<'_, PyAny>,
        sonar_m: &Bound<'_, PyAny>,
        ir_m: &Bound<'_, PyAny>,
    ) -> PyResult<Localization> {
        let pose = pose_arg(believed_pose, "pose")?;
        let sonar = f64_array(sonar_m, "sonar_m", &[None])?;
        let ir = f64_array(ir_m, "ir_m", &[None])?;
        let (sonar, ir) = (sonar.as_slice()?, ir.as_slice()?);
        let inner = detach(py, || self.inner.localize(pose, sonar, ir))?;
        Ok(Localization { inner })
    }

    /// Distance (m) from world point (x, y) to the map's nearest obstacle boundary, as the
    /// scoring sees it.
    fn distance_m(&self, x: f64, y: f64) -> PyResult<f64> {
        crate::input::finite("x", x)?;
        crate::input::finite("y", y)?;
        Ok(self.inner.distance_m(x, y))
    }

    #[getter]
    fn search_xy_m(&self) -> f64 {
        self.inner.params().search_xy_m
    }

    #[getter]
    fn search_theta_rad(&self) -> f64 {
        self.inner.params().search_theta_rad
    }

    #[getter]
    fn step_xy_m(&self) -> f64 {
        self.inner.params().step_xy_m
    }

    #[getter]
    fn step_theta_rad(&self) -> f64 {
        self.inner.params().step_theta_rad
    }

    #[getter]
    fn keep_count(&self) -> usize {
        self.inner.params().keep_count
    }

    #[getter]
    fn cluster_xy_m(&self) -> f64 {
        self.inner.params().cluster_xy_m
    }

    #[getter]
    fn cluster_theta_rad(&self) -> f64 {
        self.inner.params().cluster_theta_rad
    }

    #[getter]
    fn refine_levels(&self) -> usize {
        self.inner.params().refine_levels
    }

    #[getter]
    fn robust_cutoff_m(&self) -> f64 {
        self.inner.params().robust_cutoff_m
    }

    #[getter]
    fn min_hits(&self) -> usize {
        self.inner.params().min_hits
    }

    #[getter]
    fn min_margin(&self) -> f64 {
        self.inner.params().min_margin
    }

    #[getter]
    fn min_inlier_fraction(&self) -> f64 {
        self.inner.params().min_inlier_fraction
    }

    #[getter]
    fn outside_is_occupied(&self) -> bool {
        self.inner.params().outside_is_occupied
    }

    #[getter]
    fn raycast_refine(&self) -> bool {
        self.inner.params().raycast_refine
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "Localizer(search_xy_m={:?}, search_theta_rad={:?}, step_xy_m={:?}, step_theta_rad={:?}, keep_count={}, \
             robust_cutoff_m={:?})",
            p.search_xy_m, p.search_theta_rad, p.step_xy_m, p.step_theta_rad, p.keep_count, p.robust_cutoff_m
        )
    }
}
