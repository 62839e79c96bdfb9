//! The Bug baselines' per-cycle geometry: the range ring's returns in the robot frame, the
//! local wall on the following side, the strip tests ahead and the wall follower's steering law.
//!
//! The state machine of Bug1/Bug2 (`crate::bug`, once `fuzzynav/bug.py`) runs these loops over
//! the ring's 16 + 16 readings every control cycle, moved here so a cycle costs a few
//! microseconds. The formulas are those of the former pure-Python `fuzzynav.wall_following`
//! (kept as a reference in `tests/wall_following_reference.py`), operation for operation, so
//! results match it to the last bit except where Python's `math.hypot` and the C library's
//! `hypot` round differently.
//!
//! - **Ring points.** Sensor `i` of `n` looks along bearing `2πi/n` (wrapped to `(-π, π]`) from
//!   the ring of radius `ring_radius_m`; a reading below the sensor's maximum (by more than
//!   1 nm) is an obstacle point at `range + ring_radius_m` from the centre along that bearing.
//! - **Wall estimate.** Among the infrared points on the following side (`side · sin β >
//!   −0.39`, i.e. that half plus the front 22.5° of the other, and `|β| < 0.76π`, leaving out
//!   the three rearmost sensors) the nearest point and the nearer of its two ring neighbours
//!   define a line; its distance from the centre and the bearing of its foot are the estimate.
//! - **Free distance.** The nearest return ahead along a direction within a strip of given
//!   half-width.
//! - **Front blocked.** A return less than `reach_m` ahead in the body's strip, or on the free
//!   side nearer the wall line than the closing width.
//! - **Follow.** Heading error to the wall normal plus a bounded offset for the distance
//!   error; turn in place beyond `turn_in_place_rad`, else `v = speed · cos²(steer)`.
//!
//! # Examples
//!
//! ```
//! use fuzzynav_core::nomad200::Nomad200;
//! use fuzzynav_core::wall_following::{Side, SensorRing};
//!
//! let robot = Nomad200::default();
//! let ring = SensorRing::of_robot(&robot).unwrap();
//! // A wall 0.5 m to the left of the centre: sensor 4 (bearing 90°) reads 0.5 - 0.225.
//! let mut ir = vec![robot.ir_max_range_m; 16];
//! ir[4] = 0.275;
//! let sonar = vec![robot.sonar_max_range_m; 16];
//! let scan = ring.scan(&ir, &sonar).unwrap();
//! let wall = scan.wall_estimate(Side::Left).unwrap();
//! assert!((wall.distance_m - 0.5).abs() < 1e-12);
//! assert!(scan.wall_estimate(Side::Right).is_none());
//! ```

use crate::error::{finite, non_negative, positive, show, Error, Result};
use crate::nomad200::Nomad200;
use std::f64::consts::{PI, TAU};

/// Which hand the followed wall is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The wall on the robot's left (+1).
    Left,
    /// The wall on the robot's right (−1).
    Right,
}

impl Side {
    /// `+1.0` for left, `−1.0` for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// The other side.
    pub fn opposite(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// The side of `sign` (+1 left, −1 right); any other value is a [`Error::Config`] naming
    /// `field`.
    pub fn from_sign(field: &str, sign: i64) -> Result<Side> {
        match sign {
            1 => Ok(Side::Left),
            -1 => Ok(Side::Right),
            _ => Err(Error::config(field, sign, "must be +1 (wall on the left) or -1 (on the right)")),
        }
    }
}

/// One sensor's return in the robot frame: its bearing and the obstacle point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingPoint {
    /// The sensor's bearing from the heading, in `(-π, π]`.
    pub bearing_rad: f64,
    /// The point ahead of the centre.
    pub x_m: f64,
    /// The point left of the centre.
    pub y_m: f64,
}

/// The local wall on the following side, in the robot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallEstimate {
    /// From the robot's centre to the wall line.
    pub distance_m: f64,
    /// The bearing of the line's nearest point (the wall's normal toward it).
    pub normal_rad: f64,
}

/// A sensor's bearing with its cosine and sine, computed once per ring.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bearing {
    rad: f64,
    cos: f64,
    sin: f64,
}

/// The bearings of `n` sensors at `2πi/n`, wrapped to `(-π, π]`.
fn bearings(n: usize) -> Vec<Bearing> {
    (0..n)
        .map(|i| {
            let mut rad = i as f64 * (TAU / n as f64);
            if rad > PI {
                rad -= TAU;
            }
            Bearing { rad, cos: rad.cos(), sin: rad.sin() }
        })
        .collect()
}

/// The point of each reading of a ring (`None` where it sees nothing), with its bearing's sine.
fn points_of<'a>(
    bearings: &'a [Bearing],
    ranges_m: &'a [f64],
    max_range_m: f64,
    ring_radius_m: f64,
) -> impl Iterator<Item = (Option<RingPoint>, f64)> + 'a {
    let limit = max_range_m - 1e-9;
    bearings.iter().zip(ranges_m).map(move |(b, &range_m)| {
        // `<` is false for NaN: a reading that is not a number sees nothing.
        let point = (range_m < limit).then(|| {
            let r = range_m + ring_radius_m;
            RingPoint { bearing_rad: b.rad, x_m: r * b.cos, y_m: r * b.sin }
        });
        (point, b.sin)
    })
}

/// Each reading of a ring of `ranges_m.len()` sensors as a point in the robot frame; `None`
/// where the reading is at (or within 1 nm of) `max_range_m`.
///
/// # Errors
///
/// [`Error::Config`] when `max_range_m` or `ring_radius_m` is not finite.
pub fn ring_points(ranges_m: &[f64], max_range_m: f64, ring_radius_m: f64) -> Result<Vec<Option<RingPoint>>> {
    finite("max_range_m", max_range_m)?;
    finite("ring_radius_m", ring_radius_m)?;
    Ok(points_of(&bearings(ranges_m.len()), ranges_m, max_range_m, ring_radius_m).map(|(p, _)| p).collect())
}

/// The robot's ring geometry, with the sensors' bearings worked out once: turns a scan's
/// ranges into a [`RingScan`].
#[derive(Clone, Debug, PartialEq)]
pub struct SensorRing {
    ring_radius_m: f64,
    ir_max_range_m: f64,
    sonar_max_range_m: f64,
    ir: Vec<Bearing>,
    sonar: Vec<Bearing>,
}

impl SensorRing {
    /// `ir_count` infrared and `sonar_count` sonar sensors on a ring of `ring_radius_m`.
    ///
    /// # Errors
    ///
    /// [`Error::Config`] naming the first range or radius that is not finite and > 0 (the
    /// radius may be 0).
    pub fn new(
        ring_radius_m: f64,
        ir_count: usize,
        ir_max_range_m: f64,
        sonar_count: usize,
        sonar_max_range_m: f64,
    ) -> Result<Self> {
        non_negative("sensor_ring_radius_m", ring_radius_m)?;
        positive("ir_max_range_m", ir_max_range_m)?;
        positive("sonar_max_range_m", sonar_max_range_m)?;
        Ok(SensorRing {
            ring_radius_m,
            ir_max_range_m,
            sonar_max_range_m,
            ir: bearings(ir_count),
            sonar: bearings(sonar_count),
        })
    }

    /// The ring of `robot`.
    ///
    /// # Errors
    ///
    /// As [`SensorRing::new`].
    pub fn of_robot(robot: &Nomad200) -> Result<Self> {
        SensorRing::new(
            robot.sensor_ring_radius_m,
            robot.ir_count,
            robot.ir_max_range_m,
            robot.sonar_count,
            robot.sonar_max_range_m,
        )
    }

    /// The returns of one scan's infrared and sonar ranges (sensor 0 forward,
    /// counter-clockwise). A sonar reading clamped at the sonar's minimum counts there.
    ///
    /// # Errors
    ///
    /// [`Error::Config`] when `ir_m` or `sonar_m` does not hold one reading per sensor.
    pub fn scan(&self, ir_m: &[f64], sonar_m: &[f64]) -> Result<RingScan> {
        for (field, got, want) in [("ir_m", ir_m.len(), self.ir.len()), ("sonar_m", sonar_m.len(), self.sonar.len())] {
            if got != want {
                return Err(Error::config(
                    field,
                    format!("{got} readings"),
                    format!("expected {want}, one per sensor"),
                ));
            }
        }
        let mut ir = Vec::with_capacity(ir_m.len());
        let mut ir_sin = Vec::with_capacity(ir_m.len());
        let mut returns = Vec::with_capacity(ir_m.len() + sonar_m.len());
        for (point, sin) in points_of(&self.ir, ir_m, self.ir_max_range_m, self.ring_radius_m) {
            ir.push(point);
            ir_sin.push(sin);
        }
        returns.extend(ir.iter().flatten().map(|p| [p.x_m, p.y_m]));
        returns.extend(
            points_of(&self.sonar, sonar_m, self.sonar_max_range_m, self.ring_radius_m)
                .filter_map(|(p, _)| p.map(|p| [p.x_m, p.y_m])),
        );
        Ok(RingScan { ir, ir_sin, returns })
    }
}

/// The wall follower's gains and limits (`Default`: the Python `WallFollowingParams`'
/// defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct WallFollowingParams {
    /// Forward speed along a straight wall.
    pub follow_speed_mps: f64,
    /// Turn rate per radian of heading error, 1/s.
    pub wall_heading_gain: f64,
    /// Heading offset away from the wall per metre of distance error, rad/m.
    pub wall_distance_gain: f64,
    /// The largest heading offset the distance error may ask for.
    pub max_offset_rad: f64,
    /// Above this heading error the robot turns without moving.
    pub turn_in_place_rad: f64,
    /// Turn-rate limit of the follower.
    pub max_turn_radps: f64,
}

impl Default for WallFollowingParams {
    fn default() -> Self {
        WallFollowingParams {
            follow_speed_mps: 0.3,
            wall_heading_gain: 1.5,
            wall_distance_gain: 2.0,
            max_offset_rad: PI / 4.0,
            turn_in_place_rad: 60.0_f64.to_radians(),
            max_turn_radps: 60.0_f64.to_radians(),
        }
    }
}

impl WallFollowingParams {
    /// Checks every parameter; the error names the first bad one.
    ///
    /// # Errors
    ///
    /// [`Error::Config`]: a gain that is not finite, a speed, offset or limit that is negative.
    pub fn validate(&self) -> Result<()> {
        non_negative("follow_speed_mps", self.follow_speed_mps)?;
        finite("wall_heading_gain", self.wall_heading_gain)?;
        finite("wall_distance_gain", self.wall_distance_gain)?;
        non_negative("max_offset_rad", self.max_offset_rad)?;
        non_negative("turn_in_place_rad", self.turn_in_place_rad)?;
        non_negative("max_turn_radps", self.max_turn_radps)?;
        Ok(())
    }
}

/// One scan's returns in the robot frame, computed once per control cycle: the infrared ring
/// sensor by sensor for the wall estimate, and every infrared and sonar return for the strip
/// tests.
#[derive(Clone, Debug, PartialEq)]
pub struct RingScan {
    ir: Vec<Option<RingPoint>>,
    /// `sin` of each infrared sensor's bearing (the side test of the wall estimate).
    ir_sin: Vec<f64>,
    returns: Vec<[f64; 2]>,
}

impl RingScan {
    /// A scan from its infrared points (sensor by sensor, `None` where a sensor sees nothing)
    /// and its returns `[x, y]`.
    ///
    /// # Errors
    ///
    /// [`Error::Config`] naming the first coordinate that is not finite (`ir[3].x_m`,
    /// `returns[0].y_m`, ...).
    pub fn new(ir: Vec<Option<RingPoint>>, returns: Vec<[f64; 2]>) -> Result<Self> {
        for (i, p) in ir.iter().enumerate() {
            if let Some(p) = p {
                finite(&format!("ir[{i}].bearing_rad"), p.bearing_rad)?;
                finite(&format!("ir[{i}].x_m"), p.x_m)?;
                finite(&format!("ir[{i}].y_m"), p.y_m)?;
            }
        }
        for (i, [x, y]) in returns.iter().enumerate() {
            finite(&format!("returns[{i}].x_m"), *x)?;
            finite(&format!("returns[{i}].y_m"), *y)?;
        }
        let ir_sin = ir.iter().map(|p| p.map_or(0.0, |p| p.bearing_rad.sin())).collect();
        Ok(RingScan { ir, ir_sin, returns })
    }

    /// The infrared points, sensor by sensor.
    pub fn ir(&self) -> &[Option<RingPoint>] {
        &self.ir
    }

    /// Every infrared and sonar return `[x, y]`, infrared first.
    pub fn returns(&self) -> &[[f64; 2]] {
        &self.returns
    }

    /// The wall on `side` from the infrared points; `None` when that side sees nothing.
    pub fn wall_estimate(&self, side: Side) -> Option<WallEstimate> {
        let n = self.ir.len();
        let s = side.sign();
        // Distance of each usable point from the centre, infinity for the others.
        let dist = |i: usize| match self.ir[i] {
            Some(p) if s * self.ir_sin[i] > -0.39 && p.bearing_rad.abs() < 0.76 * PI => p.x_m.hypot(p.y_m),
            _ => f64::INFINITY,
        };
        // The first nearest, as Python's `min` picks it.
        let (mut k, mut best) = (0, f64::INFINITY);
        for i in 0..n {
            let d = dist(i);
            if d < best {
                (k, best) = (i, d);
            }
        }
        if best == f64::INFINITY {
            return None;
        }
        let p0 = self.ir[k]?;
        let alone = WallEstimate { distance_m: best, normal_rad: p0.bearing_rad };
        // The nearer of the two ring neighbours that see the wall; the one before on a tie.
        let mut j = None;
        for m in [(k + n - 1) % n, (k + 1) % n] {
            let d = dist(m);
            if d < f64::INFINITY && j.is_none_or(|(_, dj)| d < dj) {
                j = Some((m, d));
            }
        }
        let Some(p1) = j.and_then(|(m, _)| self.ir[m]) else {
            return Some(alone);
        };
        let (dx, dy) = (p1.x_m - p0.x_m, p1.y_m - p0.y_m);
        let length = dx.hypot(dy);
        if length < 1e-9 {
            return Some(alone);
        }
        // The foot of the perpendicular from the centre onto the line p0-p1.
        let t = -(p0.x_m * dx + p0.y_m * dy) / (length * length);
        let (fx, fy) = (p0.x_m + t * dx, p0.y_m + t * dy);
        Some(WallEstimate { distance_m: fx.hypot(fy), normal_rad: fy.atan2(fx) })
    }

    /// How far from the centre the nearest return lies along `direction_rad` (robot frame),
    /// counting only returns in the strip from `half_width_m` right of that line to `left_m`
    /// left of it (`half_width_m` when `None`); infinity when the strip is empty.
    ///
    /// # Errors
    ///
    /// [`Error::Config`] when an argument is not finite.
    pub fn free_distance(&self, direction_rad: f64, half_width_m: f64, left_m: Option<f64>) -> Result<f64> {
        finite("direction_rad", direction_rad)?;
        finite("half_width_m", half_width_m)?;
        let left = match left_m {
            Some(v) => finite("left_m", v)?,
            None => half_width_m,
        };
        let (c, s) = (direction_rad.cos(), direction_rad.sin());
        let mut nearest = f64::INFINITY;
        for &[x, y] in &self.returns {
            let along = x * c + y * s;
            if 0.0 < along && along < nearest {
                let across = -x * s + y * c;
                if -half_width_m < across && across < left {
                    nearest = along;
                }
            }
        }
        Ok(nearest)
    }

    /// Whether the follower must turn away from the wall: a return less than `reach_m` ahead
    /// of the centre either in the body's strip (`body_half_m` each side) or, on the side away
    /// from the wall, nearer than `closing_m` to the wall line (measured along the lateral
    /// axis from `wall`, when its normal is within 60° of abeam; else the wall is taken at
    /// `closing_m / 2`).
    ///
    /// # Errors
    ///
    /// [`Error::Config`] when a distance is not finite.
    pub fn front_blocked(
        &self,
        wall: Option<WallEstimate>,
        side: Side,
        body_half_m: f64,
        reach_m: f64,
        closing_m: f64,
    ) -> Result<bool> {
        finite("body_half_m", body_half_m)?;
        finite("reach_m", reach_m)?;
        finite("closing_m", closing_m)?;
        let s = side.sign();
        let mut d = closing_m / 2.0;
        if let Some(wall) = wall {
            let abeam = s * wall.normal_rad.sin();
            if abeam > 0.5 {
                d = wall.distance_m / abeam;
            }
        }
        let free_m = closing_m - d;
        Ok(self.returns.iter().any(|&[x, y]| {
            if !(0.0 < x && x < reach_m) {
                return false;
            }
            // In the body's strip, or beyond it on the free side nearer the wall than the
            // closing width.
            (-body_half_m < y && y < body_half_m) || (-s * y > 0.0 && -s * y < free_m)
        }))
    }
}

/// `a` wrapped to `[-π, π)`, as Python's `(a + pi) % tau - pi`.
fn wrap_angle(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

/// `value` limited to `[-limit, limit]` (`limit` ≥ 0), as Python's `max(-l, min(l, v))`.
fn limit(value: f64, limit: f64) -> f64 {
    let v = if limit < value { limit } else { value };
    if -limit > v {
        -limit
    } else {
        v
    }
}

/// The wall follower's command `(v_mps, omega_radps)`: it keeps `wall` on `side` at
/// `distance_m`, turns in place away from it when `front_blocked`, and arcs toward the wall
/// side on a circle of radius `distance_m` when the wall is lost (`None`).
///
/// # Errors
///
/// [`Error::Config`] when `distance_m` is not finite and > 0, or a parameter is bad
/// ([`WallFollowingParams::validate`]).
pub fn follow(
    wall: Option<WallEstimate>,
    side: Side,
    distance_m: f64,
    front_blocked: bool,
    params: &WallFollowingParams,
) -> Result<(f64, f64)> {
    positive("distance_m", distance_m)?;
    params.validate()?;
    let p = params;
    let s = side.sign();
    let Some(wall) = wall else {
        // Lost the wall (past a convex corner): arc toward the wall side around the corner.
        let v = if front_blocked { 0.0 } else { p.follow_speed_mps * 0.5 };
        return Ok((v, if front_blocked { -s * p.max_turn_radps } else { s * v / distance_m }));
    };
    if !wall.distance_m.is_finite() || !wall.normal_rad.is_finite() {
        return Err(Error::config(
            "wall",
            format!("({}, {})", show(wall.distance_m), show(wall.normal_rad)),
            "must be finite",
        ));
    }
    // Error 0: the wall's normal exactly abeam on the following side.
    let error = wrap_angle(wall.normal_rad - s * PI / 2.0);
    let offset = limit(p.wall_distance_gain * (distance_m - wall.distance_m), p.max_offset_rad);
    // Heading rotated away from the wall by `offset` puts the normal at error = side * offset.
    let steer = wrap_angle(error - s * offset);
    let mut omega = limit(p.wall_heading_gain * steer, p.max_turn_radps);
    if front_blocked || steer.abs() > p.turn_in_place_rad {
        if front_blocked && steer.abs() < p.turn_in_place_rad {
            omega = -s * p.max_turn_radps;
        }
        return Ok((0.0, omega));
    }
    let c = steer.cos();
    let c = if 0.0 < c { c } else { 0.0 };
    Ok((p.follow_speed_mps * (c * c), omega))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> Nomad200 {
        Nomad200::default()
    }

    fn ring() -> SensorRing {
        SensorRing::of_robot(&robot()).unwrap()
    }

    /// Exact ranges of the 16 sensors from the ring to the line `a·x + b·y = c` (|(a, b)| = 1,
    /// c > ring radius), at the sensors' bearings; the maximum where a sensor misses it.
    fn ranges_to_line(a: f64, b: f64, c: f64, max_m: f64) -> Vec<f64> {
        let r0 = robot().sensor_ring_radius_m;
        bearings(16)
            .iter()
            .map(|bearing| {
                // The sensor at r0·u looks along u: the line is hit at t with a·u·(r0 + t) = c.
                let along = a * bearing.cos + b * bearing.sin;
                if along <= 1e-12 {
                    return max_m;
                }
                let t = c / along - r0;
                if t < max_m {
                    t
                } else {
                    max_m
                }
            })
            .collect()
    }

    /// The old Python formula of the wall estimate, by brute force over every pair.
    fn brute_wall(ir: &[Option<RingPoint>], side: f64) -> Option<WallEstimate> {
        let n = ir.len();
        let usable = |p: &RingPoint| side * p.bearing_rad.sin() > -0.39 && p.bearing_rad.abs() < 0.76 * PI;
        let dist: Vec<f64> =
            ir.iter().map(|p| p.filter(usable).map_or(f64::INFINITY, |p| p.x_m.hypot(p.y_m))).collect();
        let k = (0..n).fold(0, |k, i| if dist[i] < dist[k] { i } else { k });
        if dist[k].is_infinite() {
            return None;
        }
        let p0 = ir[k].unwrap();
        let nb: Vec<usize> = [(k + n - 1) % n, (k + 1) % n].into_iter().filter(|&j| dist[j].is_finite()).collect();
        if nb.is_empty() {
            return Some(WallEstimate { distance_m: dist[k], normal_rad: p0.bearing_rad });
        }
        let j = if nb.len() == 2 && dist[nb[1]] < dist[nb[0]] { nb[1] } else { nb[0] };
        let p1 = ir[j].unwrap();
        let (dx, dy) = (p1.x_m - p0.x_m, p1.y_m - p0.y_m);
        let length = dx.hypot(dy);
        if length < 1e-9 {
            return Some(WallEstimate { distance_m: dist[k], normal_rad: p0.bearing_rad });
        }
        let t = -(p0.x_m * dx + p0.y_m * dy) / (length * length);
        let (fx, fy) = (p0.x_m + t * dx, p0.y_m + t * dy);
        Some(WallEstimate { distance_m: fx.hypot(fy), normal_rad: fy.atan2(fx) })
    }

    /// A small deterministic generator for the fixtures (no dependency on the run's RNG).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn random_ranges(rng: &mut Lcg, max_m: f64) -> Vec<f64> {
        (0..16).map(|_| if rng.next() < 0.4 { max_m } else { rng.next() * max_m }).collect()
    }

    #[test]
    fn ring_points_lie_on_the_ring_bearings() {
        let points = ring_points(&[0.1, 0.5, 0.9144, 0.2], 0.9144, 0.225).unwrap();
        assert_eq!(points[2], None);
        let p0 = points[0].unwrap();
        assert_eq!((p0.bearing_rad, p0.x_m, p0.y_m), (0.0, 0.325, 0.0));
        let p1 = points[1].unwrap();
        assert_eq!(p1.bearing_rad, PI / 2.0);
        assert!((p1.x_m).abs() < 1e-15 && (p1.y_m - 0.725).abs() < 1e-15);
        // Bearings past pi wrap to negative: sensor 3 of 4 is at -pi/2.
        assert_eq!(points[3].unwrap().bearing_rad, 3.0 * (TAU / 4.0) - TAU);
        assert!(ring_points(&[0.1], f64::NAN, 0.225).is_err());
    }

    #[test]
    fn a_reading_within_a_nanometre_of_the_maximum_sees_nothing() {
        let max = 0.9144;
        let points = ring_points(&[max - 2e-9, max - 0.5e-9, f64::NAN], max, 0.225).unwrap();
        assert!(points[0].is_some());
        assert_eq!(points[1..], [None, None]);
    }

    #[test]
    fn a_flat_wall_is_estimated_exactly_on_its_side() {
        let r = robot();
        // Walls at 0.46 m on the left (normal +90°) and at 0.6 m on the right rotated by 20°.
        for (a, b, c, side, normal) in [
            (0.0, 1.0, 0.46, Side::Left, PI / 2.0),
            (
                (-70.0_f64).to_radians().cos(),
                (-70.0_f64).to_radians().sin(),
                0.6,
                Side::Right,
                (-70.0_f64).to_radians(),
            ),
        ] {
            let ir = ranges_to_line(a, b, c, r.ir_max_range_m);
            let scan = ring().scan(&ir, &[r.sonar_max_range_m; 16]).unwrap();
            let wall = scan.wall_estimate(side).unwrap();
            assert!((wall.distance_m - c).abs() < 1e-12, "{wall:?}");
            assert!((wall.normal_rad - normal).abs() < 1e-12, "{wall:?}");
        }
    }

    #[test]
    fn a_single_point_gives_its_own_distance_and_bearing() {
        let r = robot();
        let mut ir = vec![r.ir_max_range_m; 16];
        ir[12] = 0.3; // straight right
        let scan = ring().scan(&ir, &[r.sonar_max_range_m; 16]).unwrap();
        let wall = scan.wall_estimate(Side::Right).unwrap();
        assert_eq!(wall, WallEstimate { distance_m: 0.525, normal_rad: -PI / 2.0 });
        // Straight right is not on the left side, nor are the three rearmost sensors.
        assert_eq!(scan.wall_estimate(Side::Left), None);
        let mut ir = vec![r.ir_max_range_m; 16];
        ir[7..=9].fill(0.2);
        let scan = ring().scan(&ir, &[r.sonar_max_range_m; 16]).unwrap();
        assert_eq!((scan.wall_estimate(Side::Left), scan.wall_estimate(Side::Right)), (None, None));
    }

    #[test]
    fn the_wall_estimate_matches_the_old_formula_on_random_scans() {
        let r = robot();
        let mut rng = Lcg(7);
        for _ in 0..2000 {
            let ir = random_ranges(&mut rng, r.ir_max_range_m);
            let scan = ring().scan(&ir, &[r.sonar_max_range_m; 16]).unwrap();
            for side in [Side::Left, Side::Right] {
                assert_eq!(scan.wall_estimate(side), brute_wall(scan.ir(), side.sign()), "{ir:?}");
            }
        }
    }

    #[test]
    fn returns_are_infrared_then_sonar_points() {
        let r = robot();
        let mut ir = vec![r.ir_max_range_m; 16];
        let mut sonar = vec![r.sonar_max_range_m; 16];
        ir[0] = 0.1;
        sonar[0] = 0.5;
        sonar[4] = r.sonar_min_range_m;
        let scan = ring().scan(&ir, &sonar).unwrap();
        let ys = scan.returns().iter().map(|p| p[1]).collect::<Vec<_>>();
        assert_eq!(scan.returns().len(), 3);
        assert_eq!(scan.returns()[0], [0.325, 0.0]);
        assert_eq!(scan.returns()[1], [0.725, 0.0]);
        assert!((ys[2] - (r.sonar_min_range_m + 0.225)).abs() < 1e-12);
        assert!(ring().scan(&ir[..15], &sonar).is_err());
    }

    #[test]
    fn free_distance_is_the_nearest_return_in_the_strip() {
        let returns = vec![[1.0, 0.0], [0.8, 0.3], [0.5, -0.5], [-0.2, 0.0], [0.9, -0.1]];
        let scan = RingScan::new(vec![], returns.clone()).unwrap();
        assert_eq!(scan.free_distance(0.0, 0.2, None).unwrap(), 0.9);
        assert_eq!(scan.free_distance(0.0, 0.31, None).unwrap(), 0.8);
        // The left extent apart: 0.35 left but only 0.05 right.
        assert_eq!(scan.free_distance(0.0, 0.05, Some(0.35)).unwrap(), 0.8);
        assert_eq!(scan.free_distance(PI, 0.2, None).unwrap(), 0.2);
        assert_eq!(scan.free_distance(PI / 2.0, 0.01, None).unwrap(), f64::INFINITY);
        // Against brute force: every direction, the minimum over the strip's members.
        for i in 0..64 {
            let dir = i as f64 * TAU / 64.0 - PI;
            let (c, s) = (dir.cos(), dir.sin());
            let brute = returns
                .iter()
                .filter(|[x, y]| x * c + y * s > 0.0 && (-x * s + y * c).abs() < 0.3)
                .map(|[x, y]| x * c + y * s)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(scan.free_distance(dir, 0.3, None).unwrap(), brute, "{dir}");
        }
        assert!(scan.free_distance(f64::NAN, 0.3, None).is_err());
    }

    #[test]
    fn front_blocked_measures_the_gap_from_the_wall_line() {
        // Wall on the right at 0.5 m, abeam: closing 0.875 leaves 0.375 free on the left.
        let wall = Some(WallEstimate { distance_m: 0.5, normal_rad: -PI / 2.0 });
        let blocked = |x: f64, y: f64| {
            RingScan::new(vec![], vec![[x, y]])
                .unwrap()
                .front_blocked(wall, Side::Right, 0.3125, 0.3625, 0.875)
                .unwrap()
        };
        assert!(blocked(0.3, 0.0)); // in the body's strip
        assert!(blocked(0.3, 0.37)); // on the free side within the gap
        assert!(!blocked(0.3, 0.38)); // beyond it
        assert!(!blocked(0.37, 0.0)); // beyond the reach
        assert!(!blocked(-0.1, 0.0)); // behind
        assert!(!blocked(0.3, -0.4)); // on the wall side, beyond the body
                                      // The wall seen ahead (normal 0°): the nominal half of the closing width is the wall.
        let ahead = Some(WallEstimate { distance_m: 0.5, normal_rad: 0.0 });
        let scan = RingScan::new(vec![], vec![[0.3, 0.43]]).unwrap();
        assert!(scan.front_blocked(ahead, Side::Right, 0.3125, 0.3625, 0.875).unwrap());
        assert!(!scan.front_blocked(ahead, Side::Right, 0.3125, 0.3625, 0.86).unwrap());
        assert!(scan.front_blocked(None, Side::Right, 0.3125, 0.3625, 0.875).unwrap());
        assert!(scan.front_blocked(None, Side::Right, f64::INFINITY, 0.3, 0.8).is_err());
    }

    #[test]
    fn follow_worked_by_hand() {
        let p = WallFollowingParams::default();
        let deg = |d: f64| d.to_radians();
        // On the line: normal abeam at the distance, full speed, no turn.
        let on = Some(WallEstimate { distance_m: 0.4625, normal_rad: PI / 2.0 });
        assert_eq!(follow(on, Side::Left, 0.4625, false, &p).unwrap(), (0.3, 0.0));
        // 0.1 m too far from a left wall: offset 2 × (−0.1) = −0.2 rad, steer = 0 + 0.2 rad
        // toward it, omega = 1.5 × 0.2 = 0.3 rad/s, v = 0.3 cos²(0.2).
        let far = Some(WallEstimate { distance_m: 0.5625, normal_rad: PI / 2.0 });
        let (v, w) = follow(far, Side::Left, 0.4625, false, &p).unwrap();
        assert!((w - 0.3).abs() < 1e-12 && (v - 0.3 * 0.2_f64.cos().powi(2)).abs() < 1e-12, "{v} {w}");
        // A concave corner: the normal straight ahead, error −90°, turn in place right at the limit.
        let corner = Some(WallEstimate { distance_m: 0.4625, normal_rad: 0.0 });
        assert_eq!(follow(corner, Side::Left, 0.4625, false, &p).unwrap(), (0.0, -deg(60.0)));
        // Blocked with a small heading error: turn away from the wall at the limit.
        assert_eq!(follow(on, Side::Left, 0.4625, true, &p).unwrap(), (0.0, -deg(60.0)));
        let on_right = Some(WallEstimate { distance_m: 0.4625, normal_rad: -PI / 2.0 });
        assert_eq!(follow(on_right, Side::Right, 0.4625, true, &p).unwrap(), (0.0, deg(60.0)));
        // Blocked with the wall behind (error over the turn-in-place limit): the turn the
        // heading error asks for, as the Python follower did.
        assert_eq!(follow(on, Side::Right, 0.4625, true, &p).unwrap(), (0.0, -deg(60.0)));
        // Lost the wall: arc toward the wall side on a circle of radius distance_m.
        assert_eq!(follow(None, Side::Right, 0.5, false, &p).unwrap(), (0.15, -0.3));
        assert_eq!(follow(None, Side::Right, 0.5, true, &p).unwrap(), (0.0, deg(60.0)));
        assert!(follow(None, Side::Right, 0.0, true, &p).is_err());
        let bad = WallFollowingParams { max_offset_rad: -1.0, ..p };
        assert!(follow(on, Side::Left, 0.4625, false, &bad).unwrap_err().to_string().contains("max_offset_rad"));
    }

    #[test]
    fn side_comes_from_a_sign() {
        assert_eq!(Side::from_sign("side", 1).unwrap(), Side::Left);
        assert_eq!(Side::from_sign("side", -1).unwrap(), Side::Right);
        assert_eq!(
            Side::from_sign("side", 0).unwrap_err().to_string(),
            "side = 0: must be +1 (wall on the left) or -1 (on the right)"
        );
    }

    #[test]
    fn wrap_angle_matches_python_modulo() {
        // Python: (a + pi) % tau - pi
        assert_eq!(wrap_angle(PI), -PI);
        assert_eq!(wrap_angle(-PI), -PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert_eq!(wrap_angle(0.25), 0.25);
    }
}
