//! `fuzzynav.Nomad200` and its `Scan`.

use fuzzynav_core::nomad200::{Nomad200 as CoreNomad200, Scan as CoreScan};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::detach::detach;
use crate::errors::OrRaise;
use crate::input::{pose_arg, FromArg};
use crate::rng::Rng;
use crate::world::World;

/// One reading of every sensor of the robot.
///
/// The readings stay in Rust until an attribute asks for them: each array is made on first
/// access and then kept, so a controller that reads the scan through a kernel (the Bugs'
/// `SensorRing.ring_scan`) costs no numpy arrays, and one that reads an attribute twice gets
/// the same array.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct Scan {
    inner: CoreScan,
    sonar_m: PyOnceLock<Py<PyArray1<f64>>>,
    ir_m: PyOnceLock<Py<PyArray1<f64>>>,
    bumper: PyOnceLock<Py<PyArray1<bool>>>,
}

impl Scan {
    pub(crate) fn from_core(s: CoreScan) -> Self {
        Scan { inner: s, sonar_m: PyOnceLock::new(), ir_m: PyOnceLock::new(), bumper: PyOnceLock::new() }
    }

    /// The IR and sonar readings, when neither array has been made yet (an array handed to
    /// Python may have been changed in place; then the array is what the scan says).
    pub(crate) fn readings_if_unread(&self, py: Python<'_>) -> Option<(&[f64], &[f64])> {
        (self.ir_m.get(py).is_none() && self.sonar_m.get(py).is_none())
            .then_some((&self.inner.ir_m[..], &self.inner.sonar_m[..]))
    }
}

#[pymethods]
impl Scan {
    /// Sonar ranges in metres, sensor 0 forward, counter-clockwise.
    #[getter]
    fn sonar_m(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.sonar_m.get_or_init(py, || PyArray1::from_slice(py, &self.inner.sonar_m).unbind()).clone_ref(py)
    }

    /// IR ranges in metres, same order.
    #[getter]
    fn ir_m(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.ir_m.get_or_init(py, || PyArray1::from_slice(py, &self.inner.ir_m).unbind()).clone_ref(py)
    }

    /// Bumper switches, ring 0 then ring 1.
    #[getter]
    fn bumper(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.bumper.get_or_init(py, || PyArray1::from_slice(py, &self.inner.bumper).unbind()).clone_ref(py)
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
                Ok(Scan::from_core(scan))
            }

            /// The noise-free reading at pose, against known obstacles only when known_only.
            #[pyo3(signature = (world, pose, known_only = true))]
            fn predict(&self, py: Python<'_>, world: &World, pose: &Bound<'_, PyAny>, known_only: bool) -> PyResult<Scan> {
                let pose = pose_arg(pose, "pose")?;
                let (robot, world) = (&self.inner, &world.inner);
                let scan = detach(py, || robot.predict(world, pose, known_only))?;
                Ok(Scan::from_core(scan))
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
