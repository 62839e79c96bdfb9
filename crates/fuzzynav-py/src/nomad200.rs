//! `fuzzynav.Nomad200` and its `Scan`.

use fuzzynav_core::nomad200::{Nomad200 as CoreNomad200, Scan as CoreScan};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use crate::detach::detach;
use crate::errors::OrRaise;
use crate::input::{pose_arg, FromArg};
use crate::rng::Rng;
use crate::world::World;

/// One reading of every sensor of the robot.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Scan {
    /// Sonar ranges in metres, sensor 0 forward, counter-clockwise.
    #[pyo3(get)]
    sonar_m: Py<PyArray1<f64>>,
    /// IR ranges in metres, same order.
    #[pyo3(get)]
    ir_m: Py<PyArray1<f64>>,
    /// Bumper switches, ring 0 then ring 1.
    #[pyo3(get)]
    bumper: Py<PyArray1<bool>>,
}

impl Scan {
    pub(crate) fn from_core(py: Python<'_>, s: CoreScan) -> Self {
        Scan {
            sonar_m: s.sonar_m.into_pyarray(py).unbind(),
            ir_m: s.ir_m.into_pyarray(py).unbind(),
            bumper: s.bumper.into_pyarray(py).unbind(),
        }
    }
}

/// The robot: body, sensor ring and speed limits. Every parameter is a keyword argument;
/// None (the default) takes SPEC §3's value.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Nomad200 {
    pub(crate) inner: CoreNomad200,
}

macro_rules! nomad200_class {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[pymethods]
        impl Nomad200 {
            #[new]
            #[pyo3(signature = (*, $($field = None),*))]
            #[allow(clippy::too_many_arguments)]
            fn new($($field: Option<&Bound<'_, PyAny>>),*) -> PyResult<Self> {
                let d = CoreNomad200::default();
                let inner = CoreNomad200 {
                    $($field: match $field {
                        Some(v) => <$ty as FromArg>::from_arg(v, stringify!($field))?,
                        None => d.$field,
                    }),*
                };
                inner.validate().or_raise()?;
                Ok(Nomad200 { inner })
            }

            $(
                #[getter]
                fn $field(&self) -> $ty {
                    self.inner.$field
                }
            )*

            /// A noisy reading of every sensor at pose (x, y, theta), every draw from rng.
            fn read(&self, py: Python<'_>, world: &World, pose: &Bound<'_, PyAny>, rng: &mut Rng) -> PyResult<Scan> {
                let pose = pose_arg(pose, "pose")?;
                let (robot, world, rng) = (&self.inner, &world.inner, &mut rng.inner);
                let scan = detach(py, || robot.read(world, pose, rng))?;
                Ok(Scan::from_core(py, scan))
            }

            /// The noise-free reading at pose, against known obstacles only when known_only.
            #[pyo3(signature = (world, pose, known_only = true))]
            fn predict(&self, py: Python<'_>, world: &World, pose: &Bound<'_, PyAny>, known_only: bool) -> PyResult<Scan> {
                let pose = pose_arg(pose, "pose")?;
                let (robot, world) = (&self.inner, &world.inner);
                let scan = detach(py, || robot.predict(world, pose, known_only))?;
                Ok(Scan::from_core(py, scan))
            }

            fn __repr__(&self) -> String {
                let d = CoreNomad200::default();
                let changed: Vec<String> = [$((stringify!($field), self.inner.$field != d.$field, format!("{:?}", self.inner.$field))),*]
                    .into_iter()
                    .filter(|(_, c, _)| *c)
                    .map(|(n, _, v)| format!("{n}={v}"))
                    .collect();
                format!("Nomad200({})", changed.join(", "))
            }
        }
    };
}

nomad200_class!(
    body_radius_m: f64,
    sensor_ring_radius_m: f64,
    sonar_count: usize,
    sonar_min_range_m: f64,
    sonar_max_range_m: f64,
    sonar_cone_rad: f64,
    sonar_rays: usize,
    sonar_noise_m: f64,
    sonar_noise_per_m: f64,
    ir_count: usize,
    ir_max_range_m: f64,
    ir_beam_rad: f64,
    ir_rays: usize,
    ir_noise_m: f64,
    bumper_rings: usize,
    bumper_switches: usize,
    bumper_travel_m: f64,
    max_speed_mps: f64,
    max_turn_rate_radps: f64,
    max_accel_mps2: f64,
    max_turn_accel_radps2: f64,
);
