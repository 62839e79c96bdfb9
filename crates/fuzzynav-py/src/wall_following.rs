//! `fuzzynav.wall_following`'s kernels: `SensorRing`, `RingScan`, `WallEstimate`,
//! `ring_points` and `follow_wall`, the per-cycle geometry of the Bug baselines.
//!
//! Every call takes a microsecond or less, so all run holding the GIL (`attached`), still
//! catching panics. A `RingScan` keeps its points in Rust; `ir` and `returns` build Python
//! lists only when asked for.

use fuzzynav_core::nomad200::Nomad200 as CoreNomad200;
use fuzzynav_core::wall_following::{
    follow, ring_points as core_ring_points, RingPoint, RingScan as CoreRingScan, SensorRing as CoreSensorRing, Side,
    WallEstimate as CoreWallEstimate, WallFollowingParams,
};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::detach::attached;
use crate::errors::OrRaise;
use crate::input::{f64_array, f64_attr, i64_arg};
use crate::nomad200::{Nomad200, Scan};

/// The side argument (+1 left, -1 right) as the core's `Side`.
fn side_arg(side: &Bound<'_, PyAny>) -> PyResult<Side> {
    Side::from_sign("side", i64_arg(side, "side")?).or_raise()
}

/// The local wall on the following side, in the robot frame: `distance_m` from the robot's
/// centre to the wall line, `normal_rad` the bearing of the line's nearest point.
#[pyclass(module = "fuzzynav._fuzzynav", frozen, eq)]
#[derive(PartialEq)]
pub struct WallEstimate {
    inner: CoreWallEstimate,
}

#[pymethods]
impl WallEstimate {
    #[new]
    fn new(distance_m: f64, normal_rad: f64) -> Self {
        WallEstimate { inner: CoreWallEstimate { distance_m, normal_rad } }
    }

    /// From the robot's centre to the wall line, metres.
    #[getter]
    fn distance_m(&self) -> f64 {
        self.inner.distance_m
    }

    /// The bearing of the wall line's nearest point, robot frame, radians.
    #[getter]
    fn normal_rad(&self) -> f64 {
        self.inner.normal_rad
    }

    fn __repr__(&self) -> String {
        format!("WallEstimate(distance_m={:?}, normal_rad={:?})", self.inner.distance_m, self.inner.normal_rad)
    }
}

/// One scan's returns in the robot frame, computed once per control cycle.
///
/// `ir` holds the infrared ring sensor by sensor ((bearing, x, y), None where it sees nothing),
/// for the wall estimate; `returns` the (x, y) of every infrared and sonar return, for the strip
/// tests. Made from those two lists, by `RingScan.of(scan, robot)`, or (faster, the ring's
/// bearings worked out once) by `SensorRing(robot).ring_scan(scan)`.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct RingScan {
    inner: CoreRingScan,
}

#[pymethods]
impl RingScan {
    #[new]
    fn new(ir: Vec<Option<(f64, f64, f64)>>, returns: Vec<(f64, f64)>) -> PyResult<Self> {
        let ir = ir.into_iter().map(|p| p.map(|(bearing_rad, x_m, y_m)| RingPoint { bearing_rad, x_m, y_m })).collect();
        let returns = returns.into_iter().map(|(x, y)| [x, y]).collect();
        Ok(RingScan { inner: attached(|| CoreRingScan::new(ir, returns))? })
    }

    /// The returns of `scan` (anything with `ir_m` and `sonar_m`) as `robot`'s ring sees them.
    #[staticmethod]
    fn of(scan: &Bound<'_, PyAny>, robot: &Nomad200) -> PyResult<Self> {
        let ring = attached(|| CoreSensorRing::of_robot(&robot.inner))?;
        ring_scan_of(&ring, scan)
    }

    /// The infrared ring, sensor by sensor: (bearing, x, y), or None where it sees nothing.
    #[getter]
    fn ir(&self) -> Vec<Option<(f64, f64, f64)>> {
        self.inner.ir().iter().map(|p| p.map(|p| (p.bearing_rad, p.x_m, p.y_m))).collect()
    }

    /// The (x, y) of every infrared and sonar return, infrared first.
    #[getter]
    fn returns(&self) -> Vec<(f64, f64)> {
        self.inner.returns().iter().map(|&[x, y]| (x, y)).collect()
    }

    /// The wall on `side` (+1 left, -1 right) from the infrared points; None when none is seen.
    fn wall_estimate(&self, side: &Bound<'_, PyAny>) -> PyResult<Option<WallEstimate>> {
        let side = side_arg(side)?;
        Ok(self.inner.wall_estimate(side).map(|inner| WallEstimate { inner }))
    }

    /// How far from the centre the nearest return lies along `direction_rad` (robot frame),
    /// in the strip `half_width_m` each side of the line (`left_m`, when given, its extent on
    /// the left instead); inf when the strip is empty.
    #[pyo3(signature = (direction_rad, half_width_m, left_m = None))]
    fn free_distance(&self, direction_rad: f64, half_width_m: f64, left_m: Option<f64>) -> PyResult<f64> {
        attached(|| self.inner.free_distance(direction_rad, half_width_m, left_m))
    }

    /// Whether the follower must turn away from the wall: a return less than `reach_m` ahead
    /// of the centre in the body's strip (`body_half_m` each side) or, on the side away from
    /// the wall, nearer than `closing_m` to the wall line.
    fn front_blocked(
        &self,
        wall: Option<PyRef<'_, WallEstimate>>,
        side: &Bound<'_, PyAny>,
        body_half_m: f64,
        reach_m: f64,
        closing_m: f64,
    ) -> PyResult<bool> {
        let side = side_arg(side)?;
        let wall = wall.map(|w| w.inner);
        attached(|| self.inner.front_blocked(wall, side, body_half_m, reach_m, closing_m))
    }

    fn __repr__(&self) -> String {
        let seen = self.inner.ir().iter().flatten().count();
        format!("RingScan({seen} of {} infrared seeing, {} returns)", self.inner.ir().len(), self.inner.returns().len())
    }
}

/// The readings of `scan`'s attribute `name`: a float64 array's copied straight out (no borrow
/// bookkeeping, 16 numbers), anything else through `f64_array`.
fn readings(scan: &Bound<'_, PyAny>, name: &Bound<'_, PyString>) -> PyResult<Vec<f64>> {
    let value = scan.getattr(name)?;
    if let Some(v) = value.cast::<PyArray1<f64>>().ok().and_then(|a| a.to_vec().ok()) {
        return Ok(v);
    }
    Ok(f64_array(&value, &name.to_string(), &[None])?.as_slice()?.to_vec())
}

/// The `RingScan` of `scan`'s `ir_m` and `sonar_m`.
fn ring_scan_of(ring: &CoreSensorRing, scan: &Bound<'_, PyAny>) -> PyResult<RingScan> {
    let py = scan.py();
    if let Ok(scan) = scan.cast::<Scan>() {
        // A scan whose arrays nobody has asked for (so none was changed in place): its
        // readings straight from Rust, no arrays made.
        if let Some((ir, sonar)) = scan.get().readings_if_unread(py) {
            return Ok(RingScan { inner: attached(|| ring.scan(ir, sonar))? });
        }
    }
    let ir = readings(scan, intern!(py, "ir_m"))?;
    let sonar = readings(scan, intern!(py, "sonar_m"))?;
    Ok(RingScan { inner: attached(|| ring.scan(&ir, &sonar))? })
}

/// A robot's sensor ring with its bearings worked out once: turns each scan into a
/// `RingScan`. `robot` defaults to `Nomad200()`.
#[pyclass(module = "fuzzynav._fuzzynav", frozen)]
pub struct SensorRing {
    inner: CoreSensorRing,
}

#[pymethods]
impl SensorRing {
    #[new]
    #[pyo3(signature = (robot = None))]
    fn new(robot: Option<&Nomad200>) -> PyResult<Self> {
        let default_robot = CoreNomad200::default();
        let robot = robot.map_or(&default_robot, |r| &r.inner);
        Ok(SensorRing { inner: attached(|| CoreSensorRing::of_robot(robot))? })
    }

    /// The returns of `scan` (anything with `ir_m` and `sonar_m`, one reading per sensor).
    fn ring_scan(&self, scan: &Bound<'_, PyAny>) -> PyResult<RingScan> {
        ring_scan_of(&self.inner, scan)
    }
}

/// Each sensor's return as (bearing, x, y) in the robot frame; None where it sees nothing
/// (a reading within 1 nm of `max_range_m`). Sensor i of n is at bearing 2*pi*i/n.
#[pyfunction]
pub fn ring_points(
    ranges_m: &Bound<'_, PyAny>,
    max_range_m: f64,
    ring_radius_m: f64,
) -> PyResult<Vec<Option<(f64, f64, f64)>>> {
    let ranges = f64_array(ranges_m, "ranges_m", &[None])?;
    let ranges = ranges.as_slice()?;
    let points = attached(|| core_ring_points(ranges, max_range_m, ring_radius_m))?;
    Ok(points.into_iter().map(|p| p.map(|p| (p.bearing_rad, p.x_m, p.y_m))).collect())
}

/// `WallFollowingParams`' six attributes of `params`, read once.
pub fn wall_params(params: &Bound<'_, PyAny>) -> PyResult<WallFollowingParams> {
    let py = params.py();
    let get = |name: &Bound<'_, PyString>| f64_attr(params, name);
    Ok(WallFollowingParams {
        follow_speed_mps: get(intern!(py, "follow_speed_mps"))?,
        wall_heading_gain: get(intern!(py, "wall_heading_gain"))?,
        wall_distance_gain: get(intern!(py, "wall_distance_gain"))?,
        max_offset_rad: get(intern!(py, "max_offset_rad"))?,
        turn_in_place_rad: get(intern!(py, "turn_in_place_rad"))?,
        max_turn_radps: get(intern!(py, "max_turn_radps"))?,
    })
}

/// The wall follower's command (v_mps, omega_radps) that keeps `wall` on `side` (+1 left, -1
/// right) at `distance_m`; `params` is anything with `WallFollowingParams`' six attributes.
#[pyfunction]
pub fn follow_wall(
    wall: Option<PyRef<'_, WallEstimate>>,
    side: &Bound<'_, PyAny>,
    distance_m: f64,
    front_blocked: bool,
    params: &Bound<'_, PyAny>,
) -> PyResult<(f64, f64)> {
    let side = side_arg(side)?;
    let params = wall_params(params)?;
    let wall = wall.map(|w| w.inner);
    attached(|| follow(wall, side, distance_m, front_blocked, &params))
}
