//! `fuzzynav.Simulator`: one run's truth, belief, clock and random streams.

use fuzzynav_core::nomad200::Nomad200 as CoreNomad200;
use fuzzynav_core::simulator::{MotionParams, Simulator as CoreSimulator};
use pyo3::prelude::*;

use crate::detach::attached;
use crate::input::{pose_arg, u64_arg, FromArg};
use crate::nomad200::{Nomad200, Scan};
use crate::world::World;

/// A run: the robot in a copy of `world` from `start_pose`, at rest, clock 0. The true pose
/// is only for metrics and plots (`truth`); a controller sees `believed` and the scans.
#[pyclass(module = "fuzzynav._fuzzynav")]
pub struct Simulator {
    inner: CoreSimulator,
    seed: u64,
    scan: Py<Scan>,
}

impl Simulator {
    /// The core simulator, for a binding that runs a whole loop on it (`run_bug_loop`); call
    /// [`Simulator::refresh_scan`] after stepping it.
    pub(crate) fn core_mut(&mut self) -> &mut CoreSimulator {
        &mut self.inner
    }

    /// Makes `scan` the core simulator's latest scan.
    pub(crate) fn refresh_scan(&mut self, py: Python<'_>) -> PyResult<()> {
        self.scan = Py::new(py, Scan::from_core(self.inner.scan().clone()))?;
        Ok(())
    }
}

#[pymethods]
impl Simulator {
    #[new]
    #[pyo3(signature = (
        world, start_pose, *, seed = None, robot = None, substep_s = None, translation_noise = None,
        rotation_noise = None, rotation_noise_per_m_rad = None, bias = None,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        world: &World,
        start_pose: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        robot: Option<&Nomad200>,
        substep_s: Option<&Bound<'_, PyAny>>,
        translation_noise: Option<&Bound<'_, PyAny>>,
        rotation_noise: Option<&Bound<'_, PyAny>>,
        rotation_noise_per_m_rad: Option<&Bound<'_, PyAny>>,
        bias: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let start = pose_arg(start_pose, "start_pose")?;
        let seed = seed.map(|s| u64_arg(s, "seed")).transpose()?.unwrap_or(0);
        let d = MotionParams::default();
        let pick =
            |v: Option<&Bound<'_, PyAny>>, name: &str, default: f64| v.map_or(Ok(default), |v| f64::from_arg(v, name));
        let params = MotionParams {
            substep_s: pick(substep_s, "substep_s", d.substep_s)?,
            translation_noise: pick(translation_noise, "translation_noise", d.translation_noise)?,
            rotation_noise: pick(rotation_noise, "rotation_noise", d.rotation_noise)?,
            rotation_noise_per_m_rad: pick(
                rotation_noise_per_m_rad,
                "rotation_noise_per_m_rad",
                d.rotation_noise_per_m_rad,
            )?,
            bias: pick(bias, "bias", d.bias)?,
        };
        let robot = robot.map_or_else(CoreNomad200::default, |r| r.inner.clone());
        let world = world.inner.clone();
        let inner = attached(|| CoreSimulator::new(world, robot, params, start, seed))?;
        let scan = Py::new(py, Scan::from_core(inner.scan().clone()))?;
        Ok(Simulator { inner, seed, scan })
    }

    /// Commands (v_mps, omega_radps) for dt_s seconds (one control cycle by default); returns
    /// the scan at the end. A waiting robot is step(0, 0, duration).
    #[pyo3(signature = (v_mps, omega_radps, dt_s = 0.25))]
    fn step(&mut self, py: Python<'_>, v_mps: f64, omega_radps: f64, dt_s: f64) -> PyResult<Py<Scan>> {
        attached(|| self.inner.step(v_mps, omega_radps, dt_s).map(|_| ()))?;
        self.refresh_scan(py)?;
        Ok(self.scan.clone_ref(py))
    }

    /// The latest scan.
    #[getter]
    fn scan(&self, py: Python<'_>) -> Py<Scan> {
        self.scan.clone_ref(py)
    }

    /// The robot's belief (x, y, theta): odometry, as corrected by localization.
    #[getter]
    fn believed(&self) -> (f64, f64, f64) {
        let [x, y, t] = self.inner.believed();
        (x, y, t)
    }

    /// Replaces the belief (a localization's result).
    fn set_believed(&mut self, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let pose = pose_arg(pose, "pose")?;
        attached(|| self.inner.set_believed(pose))
    }

    /// The true pose (x, y, theta): for metrics and plots, not for controllers.
    #[getter]
    fn truth(&self) -> (f64, f64, f64) {
        let [x, y, t] = self.inner.truth();
        (x, y, t)
    }

    /// The actual velocities (v_mps, omega_radps).
    #[getter]
    fn velocity(&self) -> (f64, f64) {
        let [v, w] = self.inner.velocity();
        (v, w)
    }

    /// Simulated seconds since the start.
    #[getter]
    fn clock_s(&self) -> f64 {
        self.inner.clock_s()
    }

    /// Length of the true path so far.
    #[getter]
    fn path_length_m(&self) -> f64 {
        self.inner.path_length_m()
    }

    /// Contacts so far (each stopped the robot).
    #[getter]
    fn collisions(&self) -> u64 {
        self.inner.collisions()
    }

    /// Whether the last sub-step was stopped by contact.
    #[getter]
    fn in_contact(&self) -> bool {
        self.inner.in_contact()
    }

    /// The run's systematic (distance, turn) scale errors.
    #[getter]
    fn bias(&self) -> (f64, f64) {
        let [d, t] = self.inner.bias();
        (d, t)
    }

    /// The run's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The robot (a copy).
    #[getter]
    fn robot(&self) -> Nomad200 {
        Nomad200 { inner: self.inner.robot().clone() }
    }

    fn __repr__(&self) -> String {
        let [x, y, t] = self.inner.truth();
        format!(
            "Simulator(seed={}, clock_s={}, truth=({x:.3}, {y:.3}, {t:.3}), collisions={})",
            self.seed,
            self.inner.clock_s(),
            self.inner.collisions()
        )
    }
}
