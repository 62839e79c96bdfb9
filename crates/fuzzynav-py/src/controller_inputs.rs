//! `fuzzynav.controller_inputs`: the fuzzy controller's five crisp inputs of one cycle.

use fuzzynav_core::controller_inputs::{
    controller_inputs as core_controller_inputs, ControllerInputs as CoreInputs, InputParams,
};
use fuzzynav_core::nomad200::Nomad200 as CoreNomad200;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::detach::attached;
use crate::input::{f64_array, point_arg, pose_arg, FromArg};
use crate::nomad200::Nomad200;
use crate::world::World;

/// One cycle's inputs of the paper's controller (SPEC §8).
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct ControllerInputs {
    inner: CoreInputs,
}

#[pymethods]
impl ControllerInputs {
    /// PA, the possibility to pass to the subgoal moving straight, in [0, 1].
    #[getter]
    fn pa(&self) -> f64 {
        self.inner.pa
    }

    /// SI, the difficulty: #(IR < 15 in) + #(sonar < 30 in).
    #[getter]
    fn si(&self) -> f64 {
        self.inner.si
    }

    /// SD as the RMS of real minus predicted readings over the sensors, metres.
    #[getter]
    fn sd_rms_m(&self) -> f64 {
        self.inner.sd_rms_m
    }

    /// The paper's SD: the sum of squared differences, m².
    #[getter]
    fn sd_sum_m2(&self) -> f64 {
        self.inner.sd_sum_m2
    }

    /// DS, the distance to the subgoal, metres.
    #[getter]
    fn ds_m(&self) -> f64 {
        self.inner.ds_m
    }

    /// TL, the time since the last localization, seconds.
    #[getter]
    fn tl_s(&self) -> f64 {
        self.inner.tl_s
    }

    /// Not a rule input: how far the body can sweep along its heading before touching a
    /// sensed return (up to the sonar range), metres.
    #[getter]
    fn clear_ahead_m(&self) -> f64 {
        self.inner.clear_ahead_m
    }

    /// (PA, SI, SD, DS, TL), the input order of the shipped rule files (SD as the RMS).
    #[getter]
    fn values(&self) -> (f64, f64, f64, f64, f64) {
        let [pa, si, sd, ds, tl] = self.inner.values();
        (pa, si, sd, ds, tl)
    }

    /// {"PA": ..., "SI": ..., "SD": ..., "DS": ..., "TL": ...} (SD as the RMS).
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in ["PA", "SI", "SD", "DS", "TL"].into_iter().zip(self.inner.values()) {
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!("ControllerInputs(pa={}, si={}, sd_rms_m={}, ds_m={}, tl_s={})", c.pa, c.si, c.sd_rms_m, c.ds_m, c.tl_s)
    }
}

/// The five inputs of one cycle from the readings at the believed pose.
#[pyfunction]
#[pyo3(signature = (
    pose, sonar_m, ir_m, subgoal_xy, known_map, clock_s, localized_at_s, *,
    robot = None, corridor_half_width_m = None, si_ir_threshold_m = None, si_sonar_threshold_m = None,
))]
#[allow(clippy::too_many_arguments)]
pub fn controller_inputs(
    pose: &Bound<'_, PyAny>,
    sonar_m: &Bound<'_, PyAny>,
    ir_m: &Bound<'_, PyAny>,
    subgoal_xy: &Bound<'_, PyAny>,
    known_map: &World,
    clock_s: &Bound<'_, PyAny>,
    localized_at_s: &Bound<'_, PyAny>,
    robot: Option<&Nomad200>,
    corridor_half_width_m: Option<&Bound<'_, PyAny>>,
    si_ir_threshold_m: Option<&Bound<'_, PyAny>>,
    si_sonar_threshold_m: Option<&Bound<'_, PyAny>>,
) -> PyResult<ControllerInputs> {
    let pose = pose_arg(pose, "pose")?;
    let sonar = f64_array(sonar_m, "sonar_m", &[None])?;
    let ir = f64_array(ir_m, "ir_m", &[None])?;
    let subgoal = point_arg(subgoal_xy, "subgoal_xy")?;
    let clock_s = f64::from_arg(clock_s, "clock_s")?;
    let localized_at_s = f64::from_arg(localized_at_s, "localized_at_s")?;
    let default_robot = CoreNomad200::default();
    let robot = robot.map_or(&default_robot, |r| &r.inner);
    let d = InputParams { corridor_half_width_m: robot.body_radius_m, ..InputParams::default() };
    let pick =
        |v: Option<&Bound<'_, PyAny>>, name: &str, default: f64| v.map_or(Ok(default), |v| f64::from_arg(v, name));
    let params = InputParams {
        corridor_half_width_m: pick(corridor_half_width_m, "corridor_half_width_m", d.corridor_half_width_m)?,
        si_ir_threshold_m: pick(si_ir_threshold_m, "si_ir_threshold_m", d.si_ir_threshold_m)?,
        si_sonar_threshold_m: pick(si_sonar_threshold_m, "si_sonar_threshold_m", d.si_sonar_threshold_m)?,
        clear_ahead_margin_m: d.clear_ahead_margin_m,
    };
    let (sonar, ir) = (sonar.as_slice()?, ir.as_slice()?);
    let inner = attached(|| {
        core_controller_inputs(robot, &params, pose, sonar, ir, subgoal, &known_map.inner, clock_s, localized_at_s)
    })?;
    Ok(ControllerInputs { inner })
}
