//! `run_bug_loop`: one whole run of a Bug baseline (`fuzzynav_core::bug`) on a `Simulator`,
//! for `fuzzynav.bug.run_bug`. The loop runs without the GIL; the parameters are read from the
//! Python `BugParams` once per run.

use fuzzynav_core::bug::{run_bug, Algorithm, BugParams};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::detach::detach;
use crate::errors::OrRaise;
use crate::input::{f64_attr, i64_arg, point_arg};
use crate::simulator::Simulator;
use crate::wall_following::wall_params;

/// Trace columns per cycle: clock, true pose (3), believed pose (3), inputs (5), subgoal (2).
const COLUMNS: usize = 14;

/// `BugParams`' attributes of `params` (its `wall` through `wall_params`).
fn bug_params(params: &Bound<'_, PyAny>) -> PyResult<BugParams> {
    let py = params.py();
    let get = |name: &Bound<'_, PyString>| f64_attr(params, name);
    Ok(BugParams {
        time_limit_s: get(intern!(py, "time_limit_s"))?,
        goal_tolerance_m: get(intern!(py, "goal_tolerance_m"))?,
        arrival_dwell_s: get(intern!(py, "arrival_dwell_s"))?,
        cycle_s: get(intern!(py, "cycle_s"))?,
        standoff_m: get(intern!(py, "standoff_m"))?,
        max_speed_mps: get(intern!(py, "max_speed_mps"))?,
        heading_gain: get(intern!(py, "heading_gain"))?,
        approach_gain: get(intern!(py, "approach_gain"))?,
        body_margin_m: get(intern!(py, "body_margin_m"))?,
        return_tolerance_m: get(intern!(py, "return_tolerance_m"))?,
        leave_tolerance_m: get(intern!(py, "leave_tolerance_m"))?,
        leave_slack_m: get(intern!(py, "leave_slack_m"))?,
        leave_clearance_m: get(intern!(py, "leave_clearance_m"))?,
        mline_tolerance_m: get(intern!(py, "mline_tolerance_m"))?,
        leave_margin_m: get(intern!(py, "leave_margin_m"))?,
        gap_margin_m: get(intern!(py, "gap_margin_m"))?,
        trail_spacing_m: get(intern!(py, "trail_spacing_m"))?,
        loop_min_m: get(intern!(py, "loop_min_m"))?,
        loop_heading_rad: get(intern!(py, "loop_heading_rad"))?,
        wall: wall_params(&params.getattr(intern!(py, "wall"))?)?,
    })
}

/// Runs Bug `algorithm` ("bug1" or "bug2", turning `local_direction` at a hit: +1 left, -1
/// right) on `sim` toward `goal_xy` until the goal, the time limit, a believed arrival or a
/// verdict; `params` is anything with `BugParams`' attributes. Steps `sim` in place and returns
/// (reason, rows (n, 14): clock, truth, belief, five NaN inputs, target; behavior (n,) int8,
/// the `BEHAVIORS` index of each cycle's state).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn run_bug_loop<'py>(
    py: Python<'py>,
    mut sim: PyRefMut<'py, Simulator>,
    goal_xy: &Bound<'py, PyAny>,
    algorithm: &str,
    local_direction: &Bound<'py, PyAny>,
    params: &Bound<'py, PyAny>,
) -> PyResult<(&'static str, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i8>>)> {
    let goal = point_arg(goal_xy, "goal_xy")?;
    let algorithm = Algorithm::from_name(algorithm).or_raise()?;
    let direction = i64_arg(local_direction, "local_direction")?;
    let params = bug_params(params)?;
    let core = sim.core_mut();
    let outcome = detach(py, || run_bug(core, goal, algorithm, direction, &params));
    // The simulator may have stepped even when the run failed: its scan is the latest either way.
    sim.refresh_scan(py)?;
    let outcome = outcome?;
    let n = outcome.rows.len();
    let mut table = Vec::with_capacity(n * COLUMNS);
    for row in &outcome.rows {
        table.push(row.clock_s);
        table.extend_from_slice(&row.truth);
        table.extend_from_slice(&row.believed);
        table.extend_from_slice(&[f64::NAN; 5]);
        table.extend_from_slice(&row.target_xy);
    }
    let behavior: Vec<i8> = outcome.behaviors.iter().map(|b| b.behavior_index()).collect();
    let table = table.into_pyarray(py).reshape([n, COLUMNS])?;
    Ok((outcome.reason.as_str(), table, behavior.into_pyarray(py)))
}
