//! The fuzzy controller's five crisp inputs (SPEC §8), computed once per control cycle from
//! the scan, the believed pose, the next subgoal, the robot's map and the clock.
//!
//! - **PA**, the possibility to pass to the subgoal moving straight: the fraction of the way
//!   the robot's disk can sweep toward the subgoal before it touches a sensed return, over the
//!   part of the way the sonar can see, `min(DS, sonar range)`; in `[0, 1]`, 1 when nothing
//!   sensed is in the way (or the robot is at the subgoal). A return is a point at the measured
//!   range on each ray of the sensor's cone (the same rays the sensor model casts: a sonar
//!   cannot tell where in its 25° cone the echo came from, so every point of the arc counts);
//!   a reading at the sensor's maximum is no return. A point at lateral offset `y` from the
//!   robot's path, `x` ahead of its centre, is touched after `x − √(w² − y²)` of travel, `w` the
//!   corridor's half-width (the body radius by default); points behind the centre or beside the
//!   corridor never are, and a point already inside the body stops it at 0.
//! - **SI**, the difficulty: `#(IR < 15 in) + #(sonar < 30 in)`, the paper's count, 0..32.
//! - **SD**, real against predicted readings: the paper's `Σ (real − predicted)²` over every
//!   sonar and IR sensor, the prediction the noise-free sensor model ray-cast against the
//!   map's known obstacles from the believed pose. The rule files take it as the RMS,
//!   `√(Σ / sensors)` in metres, a monotone function of the sum that reads in metres; both are
//!   returned.
//! - **DS**, the distance from the believed position to the subgoal, metres.
//! - **TL**, the time since the last localization, seconds.

use crate::error::{finite, non_negative, positive, Error, Result};
use crate::geometry::Vec2;
use crate::nomad200::{Nomad200, Pose};
use crate::units::inches;
use crate::world::World;
use std::f64::consts::TAU;

/// The parameters of the inputs' computation; `Default` gives the paper's thresholds and the
/// Nomad 200's body radius as the corridor's half-width.
#[derive(Clone, Debug, PartialEq)]
pub struct InputParams {
    /// Half the width of the corridor PA checks (0.2625 m, the body radius).
    pub corridor_half_width_m: f64,
    /// An IR reading below this counts toward SI (15 in).
    pub si_ir_threshold_m: f64,
    /// A sonar reading below this counts toward SI (30 in).
    pub si_sonar_threshold_m: f64,
    /// `clear_ahead_m` sweeps a corridor this much wider on each side than PA's (0.03 m), so
    /// a robot that keeps it does not graze a corner beside its path.
    pub clear_ahead_margin_m: f64,
}

impl Default for InputParams {
    fn default() -> Self {
        InputParams {
            corridor_half_width_m: Nomad200::default().body_radius_m,
            si_ir_threshold_m: inches(15.0),
            si_sonar_threshold_m: inches(30.0),
            clear_ahead_margin_m: 0.03,
        }
    }
}

impl InputParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("corridor_half_width_m", self.corridor_half_width_m)?;
        non_negative("si_ir_threshold_m", self.si_ir_threshold_m)?;
        non_negative("si_sonar_threshold_m", self.si_sonar_threshold_m)?;
        non_negative("clear_ahead_margin_m", self.clear_ahead_margin_m)?;
        Ok(())
    }
}

/// One cycle's inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerInputs {
    /// Possibility to pass, in `[0, 1]`.
    pub pa: f64,
    /// Difficulty: the count of close readings, an integer.
    pub si: f64,
    /// Real vs predicted readings as the RMS over the sensors, metres.
    pub sd_rms_m: f64,
    /// The paper's SD: the sum of squared differences, m².
    pub sd_sum_m2: f64,
    /// Distance to the subgoal, metres.
    pub ds_m: f64,
    /// Time since the last localization, seconds.
    pub tl_s: f64,
    /// Not an input of the rules: how far the body can sweep straight along its current
    /// heading before touching a sensed return (PA's sweep, up to the sonar range), the
    /// stopping distance the behaviors keep.
    pub clear_ahead_m: f64,
}

impl ControllerInputs {
    /// PA, SI, SD (RMS), DS, TL: the order of the paper's rule files' inputs.
    pub fn values(&self) -> [f64; 5] {
        [self.pa, self.si, self.sd_rms_m, self.ds_m, self.tl_s]
    }
}

/// The inputs of one cycle. `sonar_m` and `ir_m` are the scan's readings (one per sensor of
/// `robot`), `believed` the odometry pose, `subgoal` the next subgoal, `map` the robot's map
/// (its known obstacles are what it predicts from), `clock_s` now and `localized_at_s` the
/// last localization (not after `clock_s`).
#[allow(clippy::too_many_arguments)]
pub fn controller_inputs(
    robot: &Nomad200,
    params: &InputParams,
    believed: Pose,
    sonar_m: &[f64],
    ir_m: &[f64],
    subgoal: Vec2,
    map: &World,
    clock_s: f64,
    localized_at_s: f64,
) -> Result<ControllerInputs> {
    params.validate()?;
    robot.validate()?;
    readings("sonar_m", sonar_m, robot.sonar_count)?;
    readings("ir_m", ir_m, robot.ir_count)?;
    finite("subgoal.x", subgoal[0])?;
    finite("subgoal.y", subgoal[1])?;
    finite("clock_s", clock_s)?;
    finite("localized_at_s", localized_at_s)?;
    if localized_at_s > clock_s {
        return Err(Error::config("localized_at_s", localized_at_s, format!("must not be after clock_s = {clock_s}")));
    }
    // `predict` checks the pose.
    let predicted = robot.predict_ranges(map, believed, true)?;
    let (dx, dy) = (subgoal[0] - believed[0], subgoal[1] - believed[1]);
    let ds_m = dx.hypot(dy);
    let seen_m = ds_m.min(robot.sonar_max_range_m);
    let points = returns(robot, sonar_m, ir_m);
    let pa = if seen_m > 0.0 {
        let subgoal_bearing = dy.atan2(dx) - believed[2];
        free_travel_m(&points, params.corridor_half_width_m, subgoal_bearing, seen_m) / seen_m
    } else {
        1.0
    };
    let clear_ahead_m = free_travel_m(
        &points,
        params.corridor_half_width_m + params.clear_ahead_margin_m,
        0.0,
        robot.sonar_max_range_m,
    );
    let si = sonar_m.iter().filter(|&&r| r < params.si_sonar_threshold_m).count()
        + ir_m.iter().filter(|&&r| r < params.si_ir_threshold_m).count();
    let sd_sum_m2: f64 = sonar_m
        .iter()
        .zip(&predicted.sonar_m)
        .chain(ir_m.iter().zip(&predicted.ir_m))
        .map(|(real, pred)| (real - pred) * (real - pred))
        .sum();
    let sensors = sonar_m.len() + ir_m.len();
    let sd_rms_m = if sensors == 0 { 0.0 } else { (sd_sum_m2 / sensors as f64).sqrt() };
    Ok(ControllerInputs {
        pa: pa.clamp(0.0, 1.0),
        si: si as f64,
        sd_rms_m,
        sd_sum_m2,
        ds_m,
        tl_s: clock_s - localized_at_s,
        clear_ahead_m,
    })
}

/// Checks a ring's readings: one per sensor, finite, non-negative.
fn readings(field: &str, values: &[f64], sensors: usize) -> Result<()> {
    if values.len() != sensors {
        return Err(Error::config(field, format!("{} readings", values.len()), format!("expected {sensors}")));
    }
    // The field's name is formatted only for a bad reading: formatting it for every reading
    // cost about 2 µs a cycle.
    match values.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        Some(i) => non_negative(&format!("{field}[{i}]"), values[i]).map(|_| ()),
        None => Ok(()),
    }
}

/// The points the readings put in the robot's frame (x forward): for each reading below its
/// sensor's maximum, the point at the measured range on each ray of the sensor's cone (the
/// rays the sensor model casts). One `sin_cos` per sensor; the rays are its axis rotated by
/// the cone's offsets.
fn returns(robot: &Nomad200, sonar_m: &[f64], ir_m: &[f64]) -> Vec<[f64; 2]> {
    let mut points = Vec::with_capacity(sonar_m.len() * robot.sonar_rays + ir_m.len() * robot.ir_rays);
    let mut ring = |readings: &[f64], max_m: f64, cone_rad: f64, rays: usize| {
        let offsets: Vec<(f64, f64)> = (0..rays)
            .map(|k| if rays > 1 { -cone_rad / 2.0 + cone_rad * k as f64 / (rays - 1) as f64 } else { 0.0 })
            .map(f64::sin_cos)
            .collect();
        let n = readings.len();
        for (i, &range) in readings.iter().enumerate() {
            if range >= max_m {
                continue;
            }
            let (ms, mc) = (TAU * i as f64 / n as f64).sin_cos();
            let origin = [robot.sensor_ring_radius_m * mc, robot.sensor_ring_radius_m * ms];
            for &(os, oc) in &offsets {
                let (s, c) = (ms * oc + mc * os, mc * oc - ms * os);
                points.push([origin[0] + range * c, origin[1] + range * s]);
            }
        }
    };
    ring(sonar_m, robot.sonar_max_range_m, robot.sonar_cone_rad, robot.sonar_rays);
    ring(ir_m, robot.ir_max_range_m, robot.ir_beam_rad, robot.ir_rays);
    points
}

/// How far a disk of radius `w` at the origin sweeps along `bearing` (robot frame) before it
/// touches one of `points`, at most `limit_m` (see the module documentation).
fn free_travel_m(points: &[[f64; 2]], w: f64, bearing: f64, limit_m: f64) -> f64 {
    let (s, c) = bearing.sin_cos();
    let mut free_m = limit_m;
    for &[px, py] in points {
        // The point in the sweep's frame: x along the way, y across it.
        let (x, y) = (px * c + py * s, py * c - px * s);
        if x > 0.0 && y.abs() < w {
            free_m = free_m.min((x - (w * w - y * y).sqrt()).max(0.0));
        }
    }
    free_m
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn inputs(world: &World, pose: Pose, scan: &crate::nomad200::Scan, subgoal: Vec2) -> ControllerInputs {
        let robot = Nomad200::default();
        controller_inputs(&robot, &InputParams::default(), pose, &scan.sonar_m, &scan.ir_m, subgoal, world, 12.0, 2.0)
            .unwrap()
    }

    #[test]
    fn an_empty_world_is_easy_and_passable() {
        let world = World::new(20.0, 20.0).unwrap();
        let pose = [10.0, 10.0, 0.3];
        let scan = Nomad200::default().read(&world, pose, &mut Rng::new(1)).unwrap();
        let got = inputs(&world, pose, &scan, [12.0, 11.0]);
        assert_eq!((got.pa, got.si, got.sd_sum_m2), (1.0, 0.0, 0.0));
        assert!((got.ds_m - 5f64.sqrt()).abs() < 1e-15);
        assert_eq!(got.tl_s, 10.0);
    }

    #[test]
    fn a_wall_ahead_blocks_the_corridor_it_crosses() {
        // A wall across the way 1 m ahead of the centre: the disk touches it after 1 − w.
        let mut world = World::new(20.0, 20.0).unwrap();
        world.add_box(11.0, 5.0, 11.5, 15.0, true).unwrap();
        let robot = Nomad200 { sonar_noise_m: 0.0, sonar_noise_per_m: 0.0, ir_noise_m: 0.0, ..Nomad200::default() };
        let pose = [10.0, 10.0, 0.0];
        let scan = robot.read(&world, pose, &mut Rng::new(1)).unwrap();
        let p = InputParams::default();
        let got =
            controller_inputs(&robot, &p, pose, &scan.sonar_m, &scan.ir_m, [13.0, 10.0], &world, 0.0, 0.0).unwrap();
        // The forward sonar's axis returns exactly at the wall: x = 1, y = 0.
        assert!((got.pa - (1.0 - p.corridor_half_width_m) / 3.0).abs() < 1e-12, "{}", got.pa);
        // No noise and an exact map: the predictions are the readings.
        assert_eq!(got.sd_sum_m2, 0.0);
        // Facing away from the wall, the subgoal behind: the same returns are behind the way.
        let back =
            controller_inputs(&robot, &p, pose, &scan.sonar_m, &scan.ir_m, [7.0, 10.0], &world, 0.0, 0.0).unwrap();
        assert_eq!(back.pa, 1.0);
    }

    #[test]
    fn bad_inputs_name_their_field() {
        let world = World::new(5.0, 5.0).unwrap();
        let robot = Nomad200::default();
        let p = InputParams::default();
        let ok = vec![1.0; 16];
        let call = |sonar: &[f64], ir: &[f64], clock: f64, at: f64| {
            controller_inputs(&robot, &p, [2.0, 2.0, 0.0], sonar, ir, [3.0, 3.0], &world, clock, at)
                .unwrap_err()
                .to_string()
        };
        assert!(call(&ok[..15], &ok, 1.0, 0.0).starts_with("sonar_m = 15 readings"));
        let mut nan = ok.clone();
        nan[3] = f64::NAN;
        assert!(call(&ok, &nan, 1.0, 0.0).starts_with("ir_m[3] = NaN"), "{}", call(&ok, &nan, 1.0, 0.0));
        assert!(call(&ok, &ok, 1.0, 2.0).starts_with("localized_at_s = 2"));
    }
}
