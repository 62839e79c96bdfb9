//! `fuzzynav.Vfh`: the 1991 Vector Field Histogram (behavior OA), its `Steering` and
//! `PolarHistogram`.
//!
//! The certainty grid is a numpy uint8 array owned by the `Vfh` object; the core kernels work
//! on its buffer in place, and `Vfh.certainty` is a read-only view of it (no copy).
//!
//! The per-cycle calls (`update`, `steer`, `polar_histogram`) take a few microseconds, so they
//! run holding the GIL (`attached`): releasing and retaking it would cost a good part of the
//! work. They still catch panics, so none reaches Python.

use fuzzynav_core::nomad200::Nomad200 as CoreNomad200;
use fuzzynav_core::vfh::{Steering as CoreSteering, Vfh as CoreVfh, VfhParams};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::detach::attached;
use crate::errors::{FuzzyNavError, OrRaise};
use crate::grid_map::GridMap;
use crate::input::{f64_array, point_arg, pose_arg, FromArg};
use crate::nomad200::Nomad200;

/// One steering decision: heading, speed and the valley it came from.
///
/// Attributes only (no tuple unpacking: seven fields are too many to unpack by position).
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Steering {
    /// The chosen heading (world frame, radians in (-pi, pi]); theta when no valley exists.
    #[pyo3(get)]
    heading_rad: f64,
    /// V / V_max in [0, 1]; 0 when no valley exists.
    #[pyo3(get)]
    speed_fraction: f64,
    /// False when every sector is blocked ("no valley").
    #[pyo3(get)]
    found: bool,
    /// The sector of the direction to the target.
    #[pyo3(get)]
    target_sector: usize,
    /// The sector of heading_rad.
    #[pyo3(get)]
    steer_sector: usize,
    /// The chosen valley (start, end), inclusive, counter-clockwise; (0, sectors - 1) when every
    /// sector is free; None when none is.
    #[pyo3(get)]
    valley: Option<(usize, usize)>,
    /// The smoothed density in the sector of the current heading.
    #[pyo3(get)]
    density_ahead: f64,
}

impl From<CoreSteering> for Steering {
    fn from(s: CoreSteering) -> Self {
        Steering {
            heading_rad: s.heading_rad,
            speed_fraction: s.speed_fraction,
            found: s.found,
            target_sector: s.target_sector,
            steer_sector: s.steer_sector,
            valley: s.valley,
            density_ahead: s.density_ahead,
        }
    }
}

#[pymethods]
impl Steering {
    fn __repr__(&self) -> String {
        let valley = self.valley.map_or("None".to_string(), |(s, e)| format!("({s}, {e})"));
        format!(
            "Steering(heading_rad={:?}, speed_fraction={:?}, found={}, target_sector={}, steer_sector={}, \
             valley={valley}, density_ahead={:?})",
            self.heading_rad,
            self.speed_fraction,
            if self.found { "True" } else { "False" },
            self.target_sector,
            self.steer_sector,
            self.density_ahead
        )
    }
}

/// The raw and smoothed polar obstacle densities, float64 (sectors,), sector 0 starting at +x.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct PolarHistogram {
    /// h_k: the sum of the magnitudes of the active window's cells in sector k.
    #[pyo3(get)]
    raw: Py<PyArray1<f64>>,
    /// h'_k: raw smoothed with weights l - |i| over 2l - 1 sectors.
    #[pyo3(get)]
    smoothed: Py<PyArray1<f64>>,
}

/// The 1991 Vector Field Histogram (Borenstein & Koren; behavior OA).
///
/// The certainty grid takes the geometry of `grid` (rows, cols, cell_m, origin), so sensed cells
/// line up 1:1 with the planning map; the grid's values are not used. `robot` gives the sonar
/// and IR rings (default Nomad200()). Every parameter is a keyword argument; None takes SPEC
/// section 6's value (threshold and density_max are calibrated, see docs/decisions.md).
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Vfh {
    inner: CoreVfh,
    /// The certainty grid, uint8 (rows, cols), row 0 at the bottom; owned here, lent to the core.
    certainty: Py<PyArray2<u8>>,
}

impl Vfh {
    fn certainty_error(e: impl std::fmt::Display) -> PyErr {
        FuzzyNavError::new_err(format!("certainty grid is in use by another call: {e}"))
    }
}

macro_rules! vfh_class {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[pymethods]
        impl Vfh {
            #[new]
            #[pyo3(signature = (grid, *, robot = None, $($field = None),*))]
            #[allow(clippy::too_many_arguments)]
            fn new(
                py: Python<'_>,
                grid: &GridMap,
                robot: Option<&Nomad200>,
                $($field: Option<&Bound<'_, PyAny>>),*
            ) -> PyResult<Self> {
                let d = VfhParams::default();
                let params = VfhParams {
                    $($field: match $field {
                        Some(v) => <$ty as FromArg>::from_arg(v, stringify!($field))?,
                        None => d.$field,
                    }),*
                };
                let robot = robot.map_or_else(CoreNomad200::default, |r| r.inner.clone());
                let g = &grid.inner;
                let inner = CoreVfh::new(g.rows(), g.cols(), g.cell_m(), g.origin_xy(), &robot, params).or_raise()?;
                let certainty = PyArray2::<u8>::zeros(py, [g.rows(), g.cols()], false).unbind();
                Ok(Vfh { inner, certainty })
            }

            $(
                #[getter]
                fn $field(&self) -> $ty {
                    self.inner.params().$field
                }
            )*

            /// One HIMM update from a scan at pose (x, y, theta): the sonar ranges (metres,
            /// sensor 0 forward, counter-clockwise), then the IR ranges if given.
            #[pyo3(signature = (pose, sonar_m, ir_m = None))]
            fn update(
                &self,
                py: Python<'_>,
                pose: &Bound<'_, PyAny>,
                sonar_m: &Bound<'_, PyAny>,
                ir_m: Option<&Bound<'_, PyAny>>,
            ) -> PyResult<()> {
                let pose = pose_arg(pose, "pose")?;
                let sonar = f64_array(sonar_m, "sonar_m", &[None])?;
                let ir = ir_m.map(|a| f64_array(a, "ir_m", &[None])).transpose()?;
                let mut grid = self.certainty.bind(py).try_readwrite().map_err(Self::certainty_error)?;
                let cells = grid.as_slice_mut()?;
                let sonar = sonar.as_slice()?;
                let ir = match &ir {
                    Some(a) => Some(a.as_slice()?),
                    None => None,
                };
                attached(|| self.inner.update(cells, pose, sonar, ir))
            }

            /// The raw and smoothed polar histograms at pose.
            fn polar_histogram(&self, py: Python<'_>, pose: &Bound<'_, PyAny>) -> PyResult<PolarHistogram> {
                let pose = pose_arg(pose, "pose")?;
                let grid = self.certainty.bind(py).try_readonly().map_err(Self::certainty_error)?;
                let cells = grid.as_slice()?;
                let h = attached(|| self.inner.polar_histogram(cells, pose))?;
                Ok(PolarHistogram {
                    raw: h.raw.into_pyarray(py).unbind(),
                    smoothed: h.smoothed.into_pyarray(py).unbind(),
                })
            }

            /// The heading and speed from pose toward target_xy (the next subgoal).
            fn steer(&self, py: Python<'_>, pose: &Bound<'_, PyAny>, target_xy: &Bound<'_, PyAny>) -> PyResult<Steering> {
                let pose = pose_arg(pose, "pose")?;
                let target = point_arg(target_xy, "target_xy")?;
                let grid = self.certainty.bind(py).try_readonly().map_err(Self::certainty_error)?;
                let cells = grid.as_slice()?;
                Ok(attached(|| self.inner.steer(cells, pose, target))?.into())
            }

            /// Clears the certainty grid (every cell 0).
            fn reset(&self, py: Python<'_>) -> PyResult<()> {
                let mut grid = self.certainty.bind(py).try_readwrite().map_err(Self::certainty_error)?;
                grid.as_slice_mut()?.fill(0);
                Ok(())
            }

            /// The certainty grid, uint8 (rows, cols), row 0 at the bottom: a read-only view of
            /// the grid itself (no copy), so it changes with every update.
            #[getter]
            fn certainty<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u8>>> {
                let view = self.certainty.bind(py).call_method0("view")?;
                view.getattr("flags")?.setattr("writeable", false)?;
                Ok(view.cast_into::<PyArray2<u8>>()?)
            }

            /// (rows, cols) of the certainty grid.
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

            /// The sector width alpha = 2 pi / sectors, radians.
            #[getter]
            fn sector_rad(&self) -> f64 {
                self.inner.params().sector_rad()
            }

            /// d_max = sqrt(2) (window_cells - 1) / 2, cells: where the magnitude falls to 0.
            #[getter]
            fn d_max_cells(&self) -> f64 {
                self.inner.params().d_max_cells()
            }

            /// b = a / d_max of the magnitude c^2 (a - b d).
            #[getter]
            fn magnitude_b(&self) -> f64 {
                self.inner.params().magnitude_b()
            }

            fn __repr__(&self) -> String {
                let d = VfhParams::default();
                let p = self.inner.params();
                let [x, y] = self.inner.origin_xy();
                let mut parts = vec![format!(
                    "shape=({}, {}), cell_m={}, origin=({x}, {y})",
                    self.inner.rows(),
                    self.inner.cols(),
                    self.inner.cell_m()
                )];
                $(
                    if p.$field != d.$field {
                        parts.push(format!("{}={:?}", stringify!($field), p.$field));
                    }
                )*
                format!("Vfh({})", parts.join(", "))
            }
        }
    };
}

vfh_class!(
    window_cells: usize,
    sectors: usize,
    smoothing_l: usize,
    threshold: f64,
    s_max_sectors: usize,
    increment: u8,
    decrement: u8,
    certainty_max: u8,
    magnitude_a: f64,
    density_max: f64,
    turn_full_rad: f64,
    speed_min_fraction: f64,
);
