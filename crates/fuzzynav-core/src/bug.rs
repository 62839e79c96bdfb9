//! The Bug baselines' state machine and run loop: Bug1, Bug2(L) and Bug2(R) of Lumelsky &
//! Stepanov (1987), one whole run per call.
//!
//! The definitions, the states and the reasons behind each transition are documented in
//! `python/fuzzynav/bug.py` (the module docstring) and in the readable Python reference
//! `tests/bug_reference.py`, which this is a port of, operation for operation: the tests
//! compare whole runs of the two bit for bit. So every float expression is evaluated as the
//! Python evaluates it:
//!
//! - `math.hypot` and `math.dist` are CPython 3.11's `vector_norm` (a scaled, compensated sum
//!   and a corrected square root), not the C library's `hypot`: [`py_hypot`].
//! - `(a + pi) % tau - pi` uses Python's float `%`: [`wrap_angle`].
//! - `min(a, b)` is `a` unless `b < a`, `max(a, b)` is `a` unless `b > a` (not `f64::min`).
//! - `x ** 2` is the C library's `pow(x, 2.0)`, which may round unlike `x * x`.
//!
//! A run steps the given [`Simulator`] in place and records one [`BugRow`] per cycle, after
//! its step: the clock, the true and the believed pose and the cycle's target.
//!
//! # Examples
//!
//! ```
//! use fuzzynav_core::bug::{run_bug, Algorithm, BugParams, EndReason};
//! use fuzzynav_core::nomad200::Nomad200;
//! use fuzzynav_core::simulator::{MotionParams, Simulator};
//! use fuzzynav_core::world::World;
//!
//! let world = World::new(10.0, 6.0).unwrap();
//! let mut sim = Simulator::new(world, Nomad200::default(), MotionParams::default(), [1.0, 3.0, 0.0], 0).unwrap();
//! let run = run_bug(&mut sim, [8.0, 3.0], Algorithm::Bug2, 1, &BugParams::default()).unwrap();
//! assert_eq!(run.reason, EndReason::Goal);
//! assert_eq!(run.rows.len(), run.behaviors.len());
//! ```

use std::f64::consts::{PI, TAU};
use std::hint::black_box;

use crate::boundary_trail::BoundaryTrail;
use crate::error::{finite, non_negative, positive, Error, Result};
use crate::simulator::Simulator;
use crate::wall_following::{follow, RingScan, SensorRing, Side, WallFollowingParams};

/// Which of the two algorithms runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    /// Circle the whole boundary, then leave at its point nearest the goal.
    Bug1,
    /// Leave at the first M-line point nearer the goal than the hit point.
    Bug2,
}

impl Algorithm {
    /// The algorithm called `name` ("bug1" or "bug2").
    ///
    /// # Errors
    ///
    /// [`Error::Config`] naming `algorithm` for any other name.
    pub fn from_name(name: &str) -> Result<Algorithm> {
        match name {
            "bug1" => Ok(Algorithm::Bug1),
            "bug2" => Ok(Algorithm::Bug2),
            _ => Err(Error::config("algorithm", format!("{name:?}"), "expected \"bug1\" or \"bug2\"")),
        }
    }
}

/// The state of a Bug controller: the steps of the published definitions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BugState {
    /// Turn toward the goal and drive straight at it.
    MoveToGoal,
    /// Follow the obstacle's boundary from the hit point.
    FollowBoundary,
    /// Follow the boundary to the leave point L (Bug1, and Bug2 after a loop without H).
    GoToLeavePoint,
}

impl BugState {
    /// The state's index in `fuzzynav.run_result.BEHAVIORS`.
    pub fn behavior_index(self) -> i8 {
        match self {
            BugState::MoveToGoal => 4,
            BugState::FollowBoundary => 5,
            BugState::GoToLeavePoint => 6,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    /// The true position came within the goal tolerance.
    Goal,
    /// The clock reached the time limit.
    Timeout,
    /// Odometry put the robot at the goal for the arrival dwell while the truth was not there.
    StoppedOffGoal,
    /// The algorithm proved the goal unreachable.
    Unreachable,
}

impl EndReason {
    /// The reason as `RunResult.reason` spells it.
    pub fn as_str(self) -> &'static str {
        match self {
            EndReason::Goal => "goal",
            EndReason::Timeout => "timeout",
            EndReason::StoppedOffGoal => "stopped-off-goal",
            EndReason::Unreachable => "unreachable",
        }
    }
}

/// The Bug baselines' parameters (`Default`: the Python `BugParams`' defaults); each field is
/// documented on `fuzzynav.bug.BugParams`.
#[derive(Clone, Debug, PartialEq)]
pub struct BugParams {
    /// The run fails when the clock passes this.
    pub time_limit_s: f64,
    /// Success when the true position is this near the goal.
    pub goal_tolerance_m: f64,
    /// The run stops when odometry has put the robot at the goal for this long.
    pub arrival_dwell_s: f64,
    /// Control cycle.
    pub cycle_s: f64,
    /// Clearance between the body and the boundary followed; also the hit distance.
    pub standoff_m: f64,
    /// Speed toward the goal.
    pub max_speed_mps: f64,
    /// Turn rate per radian of heading error toward the goal, 1/s.
    pub heading_gain: f64,
    /// Toward an obstacle the speed is at most this times the gap beyond the hit distance, 1/s.
    pub approach_gain: f64,
    /// The strips ahead are the body's width plus this on each side.
    pub body_margin_m: f64,
    /// Back at H when odometry puts the robot this near it.
    pub return_tolerance_m: f64,
    /// At L when odometry puts the robot this near it.
    pub leave_tolerance_m: f64,
    /// How far past L's boundary length the robot goes without meeting L.
    pub leave_slack_m: f64,
    /// The goal direction is free when its strip is empty this far beyond the standoff.
    pub leave_clearance_m: f64,
    /// Bug2 is on the M-line within this distance of it.
    pub mline_tolerance_m: f64,
    /// Bug2 leaves only where d(Q, goal) < d(H, goal) minus this.
    pub leave_margin_m: f64,
    /// A gap narrower than twice the standoff distance minus this is closed.
    pub gap_margin_m: f64,
    /// The boundary trail keeps a pose every this far.
    pub trail_spacing_m: f64,
    /// A loop closes only on a trail pose at least this far back along the boundary.
    pub loop_min_m: f64,
    /// ... and only with a heading within this of the trail pose's.
    pub loop_heading_rad: f64,
    /// The wall follower's gains.
    pub wall: WallFollowingParams,
}

impl Default for BugParams {
    fn default() -> Self {
        BugParams {
            time_limit_s: 1500.0,
            goal_tolerance_m: 0.3,
            arrival_dwell_s: 20.0,
            cycle_s: 0.25,
            standoff_m: 0.2,
            max_speed_mps: 0.5,
            heading_gain: 2.0,
            approach_gain: 0.8,
            body_margin_m: 0.05,
            return_tolerance_m: 0.35,
            leave_tolerance_m: 0.25,
            leave_slack_m: 1.0,
            leave_clearance_m: 0.15,
            mline_tolerance_m: 0.1,
            leave_margin_m: 0.1,
            gap_margin_m: 0.05,
            trail_spacing_m: 0.2,
            loop_min_m: 3.0,
            loop_heading_rad: 45.0 * (PI / 180.0),
            wall: WallFollowingParams::default(),
        }
    }
}

impl BugParams {
    /// Checks every parameter; the error names the first bad one.
    ///
    /// # Errors
    ///
    /// [`Error::Config`]: a duration, distance or speed that is not finite and >= 0 (the control
    /// cycle and the loop-closure tolerances must be > 0), a gain or margin that is not finite,
    /// or a bad wall-follower gain ([`WallFollowingParams::validate`]).
    pub fn validate(&self) -> Result<()> {
        non_negative("time_limit_s", self.time_limit_s)?;
        non_negative("goal_tolerance_m", self.goal_tolerance_m)?;
        non_negative("arrival_dwell_s", self.arrival_dwell_s)?;
        positive("cycle_s", self.cycle_s)?;
        non_negative("standoff_m", self.standoff_m)?;
        non_negative("max_speed_mps", self.max_speed_mps)?;
        finite("heading_gain", self.heading_gain)?;
        finite("approach_gain", self.approach_gain)?;
        non_negative("body_margin_m", self.body_margin_m)?;
        positive("return_tolerance_m", self.return_tolerance_m)?;
        non_negative("leave_tolerance_m", self.leave_tolerance_m)?;
        non_negative("leave_slack_m", self.leave_slack_m)?;
        finite("leave_clearance_m", self.leave_clearance_m)?;
        non_negative("mline_tolerance_m", self.mline_tolerance_m)?;
        finite("leave_margin_m", self.leave_margin_m)?;
        finite("gap_margin_m", self.gap_margin_m)?;
        non_negative("trail_spacing_m", self.trail_spacing_m)?;
        non_negative("loop_min_m", self.loop_min_m)?;
        positive("loop_heading_rad", self.loop_heading_rad)?;
        self.wall.validate()
    }
}

/// One trace row, recorded after a cycle's step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BugRow {
    /// The simulator's clock.
    pub clock_s: f64,
    /// The true pose (x, y, theta).
    pub truth: [f64; 3],
    /// The believed pose (x, y, theta).
    pub believed: [f64; 3],
    /// Where the cycle headed: the goal, L, or NaN while circling.
    pub target_xy: [f64; 2],
}

/// A finished run: why it ended, one row per cycle and the state each cycle ran in.
#[derive(Clone, Debug, PartialEq)]
pub struct BugOutcome {
    /// Why the run ended.
    pub reason: EndReason,
    /// One row per cycle, after its step.
    pub rows: Vec<BugRow>,
    /// The state of each cycle before its step.
    pub behaviors: Vec<BugState>,
}

/// CPython 3.11's `vector_norm` (Modules/mathmodule.c) for two coordinates, as `math.hypot`
/// and `math.dist` compute them; `ax` and `ay` are the coordinates' absolute values.
fn vector_norm2(ax: f64, ay: f64) -> f64 {
    const T27: f64 = 134217729.0; // ldexp(1.0, 27) + 1.0
    let found_nan = ax.is_nan() || ay.is_nan();
    let mut max = 0.0;
    for x in [ax, ay] {
        if x > max {
            max = x;
        }
    }
    if max.is_infinite() {
        return max;
    }
    if found_nan {
        return f64::NAN;
    }
    if max == 0.0 {
        return max;
    }
    let max_e = frexp_exponent(max);
    let vec = [ax, ay];
    let (mut csum, mut frac1, mut frac2, mut frac3) = (1.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    if max_e >= -1023 {
        let scale = pow2(-max_e);
        for &v in &vec {
            let mut x = v;
            x *= scale;
            let t = x * T27;
            let hi = t - (t - x);
            let lo = x - hi;
            x = hi * hi;
            let oldcsum = csum;
            csum += x;
            frac1 += (oldcsum - csum) + x;
            x = 2.0 * hi * lo;
            let oldcsum = csum;
            csum += x;
            frac2 += (oldcsum - csum) + x;
            frac3 += lo * lo;
        }
        let h = (csum - 1.0 + (frac1 + frac2 + frac3)).sqrt();
        let mut x = h;
        let t = x * T27;
        let hi = t - (t - x);
        let lo = x - hi;
        x = -hi * hi;
        let oldcsum = csum;
        csum += x;
        frac1 += (oldcsum - csum) + x;
        x = -2.0 * hi * lo;
        let oldcsum = csum;
        csum += x;
        frac2 += (oldcsum - csum) + x;
        x = -lo * lo;
        let oldcsum = csum;
        csum += x;
        frac3 += (oldcsum - csum) + x;
        x = csum - 1.0 + (frac1 + frac2 + frac3);
        return (h + x / (2.0 * h)) / scale;
    }
    // max_e < -1023: ldexp(1.0, -max_e) would overflow, so divide by max instead.
    for &v in &vec {
        let mut x = v;
        x /= max;
        x = x * x;
        let oldcsum = csum;
        csum += x;
        frac1 += (oldcsum - csum) + x;
    }
    max * (csum - 1.0 + frac1).sqrt()
}

/// The exponent `frexp` gives a finite `x > 0`: `x = m · 2^e` with `m` in `[0.5, 1)`.
fn frexp_exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: scale into the normal range first.
        return frexp_exponent(x * pow2(54)) - 54;
    }
    biased - 1022
}

/// `2^k` exactly, for `k` in `-1074..=1023`.
fn pow2(k: i32) -> f64 {
    if k >= -1022 {
        f64::from_bits(((k + 1023) as u64) << 52)
    } else {
        f64::from_bits(1_u64 << (k + 1074))
    }
}

/// Python's `math.hypot(dx, dy)`.
pub fn py_hypot(dx: f64, dy: f64) -> f64 {
    vector_norm2(dx.abs(), dy.abs())
}

/// Python's `math.dist(p, q)` for two points.
fn py_dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    vector_norm2((p[0] - q[0]).abs(), (p[1] - q[1]).abs())
}

/// Python's float `%` for `wx != 0`: `fmod`, then the divisor added when the signs differ; a
/// zero remainder takes the divisor's sign.
fn py_mod(vx: f64, wx: f64) -> f64 {
    let m = vx % wx;
    if m != 0.0 {
        if (wx < 0.0) != (m < 0.0) {
            return m + wx;
        }
        return m;
    }
    0.0_f64.copysign(wx)
}

/// `a` wrapped to `[-π, π)`, as `fuzzynav.behaviors.wrap_angle`: `(a + pi) % tau - pi`.
pub fn wrap_angle(a: f64) -> f64 {
    py_mod(a + PI, TAU) - PI
}

/// Python's `min(a, b)`: `a` unless `b < a`.
fn py_min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// Python's `max(a, b)`: `a` unless `b > a`.
fn py_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// Python's `x ** 2` on a float: the C library's `pow(|x|, 2.0)` (`black_box` keeps the
/// compiler from turning it into `x * x`, which may round differently).
fn py_square(x: f64) -> f64 {
    x.abs().powf(black_box(2.0))
}

/// One trail pose: (x, y, theta, boundary length).
type TrailPose = (f64, f64, f64, f64);

/// One Bug controller's state machine; [`BugRun::cycle`] runs one control cycle.
#[derive(Clone, Debug)]
pub struct BugRun {
    algorithm: Algorithm,
    local_direction: Side,
    goal_xy: [f64; 2],
    params: BugParams,
    body_radius_m: f64,
    sensor_ring: SensorRing,
    state: BugState,
    verdict: Option<EndReason>,
    /// The wall side while following.
    side: Side,
    hit_xy: [f64; 2],
    left_hit: bool,
    boundary_m: f64,
    leave_xy: [f64; 2],
    leave_goal_m: f64,
    leave_boundary_m: f64,
    target_boundary_m: f64,
    start_xy: [f64; 2],
    last_xy: [f64; 2],
    last_mline_m: f64,
    going_back: bool,
    back_missed: bool,
    turning_round: bool,
    turn_round_rad: f64,
    turn_sign: f64,
    reversals: u32,
    trail: Vec<TrailPose>,
    trail_index: BoundaryTrail,
    ring: RingScan,
}

impl BugRun {
    /// The state machine of `algorithm` over `sim` toward `goal_xy`; `local_direction` is the
    /// way it turns at a hit point (+1 left, the obstacle on the right; -1 right).
    ///
    /// # Errors
    ///
    /// [`Error::Config`] for a bad parameter, goal or local direction.
    pub fn new(
        algorithm: Algorithm,
        local_direction: i64,
        sim: &Simulator,
        goal_xy: [f64; 2],
        params: &BugParams,
    ) -> Result<Self> {
        params.validate()?;
        finite("goal_xy.x", goal_xy[0])?;
        finite("goal_xy.y", goal_xy[1])?;
        let local_direction = match local_direction {
            1 => Side::Left,
            -1 => Side::Right,
            _ => {
                return Err(Error::config(
                    "local_direction",
                    local_direction,
                    "must be +1 (turn left at a hit) or -1 (turn right)",
                ))
            }
        };
        let robot = sim.robot();
        let sensor_ring = SensorRing::of_robot(robot)?;
        let scan = sim.scan();
        let ring = sensor_ring.scan(&scan.ir_m, &scan.sonar_m)?;
        let [x, y, _] = sim.believed();
        let mut run = BugRun {
            algorithm,
            local_direction,
            goal_xy,
            params: params.clone(),
            body_radius_m: robot.body_radius_m,
            sensor_ring,
            state: BugState::MoveToGoal,
            verdict: None,
            side: Side::Left,
            hit_xy: [f64::NAN, f64::NAN],
            left_hit: false,
            boundary_m: 0.0,
            leave_xy: [f64::NAN, f64::NAN],
            leave_goal_m: f64::INFINITY,
            leave_boundary_m: 0.0,
            target_boundary_m: 0.0,
            start_xy: [x, y],
            last_xy: [x, y],
            last_mline_m: f64::NAN,
            going_back: false,
            back_missed: false,
            turning_round: false,
            turn_round_rad: 0.0,
            turn_sign: 0.0,
            reversals: 0,
            trail: Vec::new(),
            trail_index: BoundaryTrail::new(params.return_tolerance_m, params.loop_heading_rad)?,
            ring,
        };
        run.last_mline_m = run.mline_offset([x, y]);
        Ok(run)
    }

    /// The current state.
    pub fn state(&self) -> BugState {
        self.state
    }

    /// `Some(EndReason::Unreachable)` once the algorithm has proved the goal unreachable.
    pub fn verdict(&self) -> Option<EndReason> {
        self.verdict
    }

    /// Where the robot is heading this cycle: the goal, L, or NaN while circling.
    pub fn target_xy(&self) -> [f64; 2] {
        match self.state {
            BugState::MoveToGoal => self.goal_xy,
            BugState::GoToLeavePoint => self.leave_xy,
            BugState::FollowBoundary => [f64::NAN, f64::NAN],
        }
    }

    /// One control cycle on `sim`'s belief and scan: the state's transitions, then its command
    /// `(v_mps, omega_radps)`.
    ///
    /// # Errors
    ///
    /// [`Error::Config`] when the simulator's scan or pose is not what the ring expects.
    pub fn cycle(&mut self, sim: &Simulator) -> Result<(f64, f64)> {
        let [x, y, theta] = sim.believed();
        let scan = sim.scan();
        self.ring = self.sensor_ring.scan(&scan.ir_m, &scan.sonar_m)?;
        let here = [x, y];
        let step_m = py_dist(here, self.last_xy);
        self.last_xy = here;
        let goal_m = py_dist(here, self.goal_xy);
        let goal_bearing = wrap_angle((self.goal_xy[1] - y).atan2(self.goal_xy[0] - x) - theta);
        let mline = self.mline_offset(here);
        let on_mline = mline.abs() <= self.params.mline_tolerance_m || (mline * self.last_mline_m < 0.0);
        self.last_mline_m = mline;
        if self.state == BugState::MoveToGoal {
            if self.hit(sim, goal_bearing, goal_m)? {
                self.start_boundary(here)?;
            }
        } else {
            self.boundary_m += step_m;
            let near_hit = py_dist(here, self.hit_xy);
            if near_hit > 2.0 * self.params.return_tolerance_m {
                self.left_hit = true;
            }
            let loop_m = self.closed_loop(here, theta, near_hit)?;
            match self.algorithm {
                Algorithm::Bug1 => self.bug1(here, theta, goal_m, goal_bearing, loop_m)?,
                Algorithm::Bug2 => self.bug2(here, theta, goal_m, goal_bearing, on_mline, loop_m)?,
            }
        }
        if self.verdict.is_some() {
            return Ok((0.0, 0.0));
        }
        if self.state == BugState::MoveToGoal {
            return self.toward(goal_bearing);
        }
        self.follow(theta)
    }

    // -- transitions ----------------------------------------------------------------------

    /// A hit: remember H and start following in the local direction.
    fn start_boundary(&mut self, here: [f64; 2]) -> Result<()> {
        self.state = BugState::FollowBoundary;
        // Turning left at the hit puts the obstacle on the right.
        self.side = self.local_direction.opposite();
        self.hit_xy = here;
        self.left_hit = false;
        self.boundary_m = 0.0;
        self.leave_xy = here;
        self.leave_goal_m = py_dist(here, self.goal_xy);
        self.leave_boundary_m = 0.0;
        self.trail.clear();
        self.trail_index = BoundaryTrail::new(self.params.return_tolerance_m, self.params.loop_heading_rad)?;
        self.turn_sign = 0.0;
        self.reversals = 0;
        self.turning_round = false;
        Ok(())
    }

    /// Where the boundary loop closed (its start's boundary length), or `None` while open.
    fn closed_loop(&mut self, here: [f64; 2], theta: f64, near_hit: f64) -> Result<Option<f64>> {
        let p = &self.params;
        if self.state != BugState::FollowBoundary {
            return Ok(None);
        }
        if self.left_hit && near_hit <= p.return_tolerance_m {
            return Ok(Some(0.0));
        }
        let due = self.trail.last().is_none_or(|last| self.boundary_m - last.3 >= p.trail_spacing_m);
        if due {
            let pose = (here[0], here[1], theta, self.boundary_m);
            self.trail.push(pose);
            self.trail_index.add(pose.0, pose.1, pose.2, pose.3)?;
        }
        let latest_m = self.boundary_m - p.loop_min_m;
        if latest_m < 0.0 {
            return Ok(None); // no trail pose is that far back yet
        }
        self.trail_index.earliest_closing(here[0], here[1], theta, latest_m)
    }

    /// Bug1's circumnavigation and its way back to L.
    fn bug1(&mut self, here: [f64; 2], theta: f64, goal_m: f64, goal_bearing: f64, loop_m: Option<f64>) -> Result<()> {
        match self.state {
            BugState::FollowBoundary => {
                if goal_m < self.leave_goal_m {
                    self.leave_xy = here;
                    self.leave_goal_m = goal_m;
                    self.leave_boundary_m = self.boundary_m;
                }
                let Some(loop_m) = loop_m else {
                    return Ok(());
                };
                if loop_m > 0.0 {
                    // A loop without H: L is the trail's point nearest the goal on the loop
                    // (the first of equals, as Python's `min` picks).
                    let mut best: Option<(f64, TrailPose)> = None;
                    for &t in self.trail.iter().filter(|t| t.3 >= loop_m) {
                        let d = py_dist([t.0, t.1], self.goal_xy);
                        if best.is_none_or(|(best_d, _)| d < best_d) {
                            best = Some((d, t));
                        }
                    }
                    if let Some((_, best)) = best {
                        self.leave_xy = [best.0, best.1];
                        self.leave_boundary_m = best.3;
                        self.leave_goal_m = py_dist(self.leave_xy, self.goal_xy);
                    }
                }
                let circumference = self.boundary_m - loop_m;
                let ahead_m = self.leave_boundary_m - loop_m;
                self.state = BugState::GoToLeavePoint;
                self.boundary_m = 0.0;
                // A loop without H is known only the way it was followed: go on round it,
                // never back. So too once going back has missed L in this run.
                self.going_back = !(ahead_m <= circumference / 2.0 || loop_m > 0.0 || self.back_missed);
                if self.going_back {
                    self.side = self.side.opposite();
                    self.turning_round = true;
                    self.turn_round_rad = wrap_angle(theta + PI);
                    self.target_boundary_m = circumference - ahead_m;
                } else {
                    self.target_boundary_m = ahead_m;
                }
            }
            BugState::GoToLeavePoint => {
                let p = &self.params;
                // Blocked only beyond the hit distance at an L nearer than H is the next
                // obstacle, not this one: leave and meet it as the next hit.
                let beyond_hit = self.strip_m(goal_bearing)? >= self.hit_m();
                let nearer = goal_m < py_dist(self.hit_xy, self.goal_xy) - p.leave_margin_m;
                let can_leave = self.goal_direction_free(goal_bearing)? || (beyond_hit && nearer);
                // Near L's boundary length and as near the goal as L was: this is L.
                let as_near = (self.boundary_m - self.target_boundary_m).abs() <= p.leave_slack_m
                    && goal_m <= self.leave_goal_m + p.leave_tolerance_m;
                if py_dist(here, self.leave_xy) <= p.leave_tolerance_m {
                    if can_leave {
                        self.state = BugState::MoveToGoal;
                    } else {
                        self.verdict = Some(EndReason::Unreachable);
                    }
                } else if as_near && can_leave {
                    self.state = BugState::MoveToGoal;
                } else if self.boundary_m >= self.target_boundary_m + p.leave_slack_m {
                    // Past L's boundary length and L not met: leave if the goal direction is
                    // free here, else circle again from here as a new hit; after a way back
                    // that missed L, go on round from now on.
                    self.back_missed = self.back_missed || self.going_back;
                    if self.goal_direction_free(goal_bearing)? {
                        self.state = BugState::MoveToGoal;
                    } else {
                        self.start_boundary(here)?;
                    }
                }
            }
            BugState::MoveToGoal => {}
        }
        Ok(())
    }

    /// Bug2's leave test on the M-line, and its unreachability test at H; a loop that closes
    /// without passing H is handled as Bug1 handles one.
    fn bug2(
        &mut self,
        here: [f64; 2],
        theta: f64,
        goal_m: f64,
        goal_bearing: f64,
        on_mline: bool,
        loop_m: Option<f64>,
    ) -> Result<()> {
        if self.state == BugState::GoToLeavePoint {
            return self.bug1(here, theta, goal_m, goal_bearing, None);
        }
        let hit_goal_m = py_dist(self.hit_xy, self.goal_xy);
        let closer = goal_m < hit_goal_m - self.params.leave_margin_m;
        if on_mline && closer && self.goal_direction_free(goal_bearing)? {
            self.state = BugState::MoveToGoal;
            return Ok(());
        }
        match loop_m {
            Some(m) if m > 0.0 => self.bug1(here, theta, goal_m, goal_bearing, loop_m)?,
            Some(_) => self.verdict = Some(EndReason::Unreachable),
            None => {}
        }
        Ok(())
    }

    // -- sensing ----------------------------------------------------------------------------

    /// The free distance along `bearing_rad` in a strip as wide as the body plus margins.
    fn strip_m(&self, bearing_rad: f64) -> Result<f64> {
        let half = self.body_radius_m + self.params.body_margin_m;
        self.ring.free_distance(bearing_rad, half, None)
    }

    /// The hit distance from the centre: the body radius plus the standoff.
    fn hit_m(&self) -> f64 {
        self.body_radius_m + self.params.standoff_m
    }

    /// Whether an obstacle blocks the way to the goal within the standoff (or touches).
    fn hit(&self, sim: &Simulator, goal_bearing: f64, goal_m: f64) -> Result<bool> {
        if sim.in_contact() {
            return Ok(true);
        }
        let reach = py_min(self.hit_m(), goal_m + self.body_radius_m);
        Ok(self.strip_m(goal_bearing)? < reach)
    }

    /// Whether the strip toward the goal is empty to the leave clearance past the standoff.
    fn goal_direction_free(&self, goal_bearing: f64) -> Result<bool> {
        Ok(self.strip_m(goal_bearing)? >= self.hit_m() + self.params.leave_clearance_m)
    }

    /// Signed distance from the M-line (NaN beyond its ends, so no crossing is seen there).
    fn mline_offset(&self, xy: [f64; 2]) -> f64 {
        let ([sx, sy], [gx, gy]) = (self.start_xy, self.goal_xy);
        let (dx, dy) = (gx - sx, gy - sy);
        let length = py_hypot(dx, dy);
        if length == 0.0 {
            return 0.0;
        }
        let t = ((xy[0] - sx) * dx + (xy[1] - sy) * dy) / (length * length);
        if !(0.0..=1.0).contains(&t) {
            return f64::NAN;
        }
        (dx * (xy[1] - sy) - dy * (xy[0] - sx)) / length
    }

    // -- commands ---------------------------------------------------------------------------

    /// Turn toward the goal and drive at it, slowing to stop at the standoff.
    fn toward(&self, goal_bearing: f64) -> Result<(f64, f64)> {
        let p = &self.params;
        let limit = p.wall.max_turn_radps;
        let omega = py_max(-limit, py_min(limit, p.heading_gain * goal_bearing));
        if goal_bearing.abs() > 45.0 * (PI / 180.0) {
            return Ok((0.0, omega));
        }
        let gap = self.strip_m(0.0)? - self.hit_m();
        let v = py_min(p.max_speed_mps, py_max(0.05, p.approach_gain * gap)) * py_square(goal_bearing.cos());
        Ok((v, omega))
    }

    /// The wall follower's command on the current side, with the turning round and the
    /// dither breaking of the reference (`_follow` in `tests/bug_reference.py` says why).
    fn follow(&mut self, theta: f64) -> Result<(f64, f64)> {
        let p = &self.params;
        let distance = self.hit_m();
        let s = self.side.sign();
        let wall = self.ring.wall_estimate(self.side);
        let blocked = self.ring.front_blocked(
            wall,
            self.side,
            self.body_radius_m + p.body_margin_m,
            self.body_radius_m + 0.5 * p.standoff_m,
            2.0 * distance - p.gap_margin_m,
        )?;
        let mut command = follow(wall, self.side, distance, blocked, &p.wall)?;
        // Going back the other way round: turn in place to the reverse heading first.
        if self.turning_round {
            if wrap_angle(self.turn_round_rad - theta).abs() > 0.2 {
                return Ok((0.0, s * p.wall.max_turn_radps));
            }
            self.turning_round = false;
        }
        // A turn in place that keeps reversing is a dither: after two reversals without
        // moving, turn away from the wall until the follower drives again.
        if command.0 > 0.0 {
            self.turn_sign = 0.0;
            self.reversals = 0;
        } else if self.reversals >= 2 {
            command = (0.0, -s * p.wall.max_turn_radps);
        } else if command.1 != 0.0 {
            let sign = 1.0_f64.copysign(command.1);
            if self.turn_sign * sign < 0.0 {
                self.reversals += 1;
            }
            self.turn_sign = sign;
        }
        Ok(command)
    }
}

/// One run of `algorithm` (turning `local_direction` at a hit) on `sim` toward `goal_xy`, as
/// `fuzzynav.bug.run_bug`'s loop: until the truth is at the goal, the clock at the time limit,
/// the belief at the goal for the arrival dwell, or a verdict.
///
/// # Errors
///
/// [`Error::Config`] for a bad parameter, goal or local direction ([`BugRun::new`]).
pub fn run_bug(
    sim: &mut Simulator,
    goal_xy: [f64; 2],
    algorithm: Algorithm,
    local_direction: i64,
    params: &BugParams,
) -> Result<BugOutcome> {
    let p = params;
    let mut bug = BugRun::new(algorithm, local_direction, sim, goal_xy, p)?;
    let [gx, gy] = goal_xy;
    let mut rows = Vec::new();
    let mut behaviors = Vec::new();
    // Clock when the belief last came within the goal tolerance (None: it is not there).
    let mut believed_arrival_s: Option<f64> = None;
    let reason = loop {
        let [tx, ty, _] = sim.truth();
        if py_hypot(tx - gx, ty - gy) <= p.goal_tolerance_m {
            break EndReason::Goal;
        }
        if sim.clock_s() >= p.time_limit_s {
            break EndReason::Timeout;
        }
        let [bx, by, _] = sim.believed();
        if py_hypot(bx - gx, by - gy) > p.goal_tolerance_m {
            believed_arrival_s = None;
        } else {
            let since = *believed_arrival_s.get_or_insert(sim.clock_s());
            if sim.clock_s() - since >= p.arrival_dwell_s {
                break EndReason::StoppedOffGoal;
            }
        }
        let (v, omega) = bug.cycle(sim)?;
        if let Some(verdict) = bug.verdict() {
            break verdict;
        }
        let state = bug.state();
        sim.step(v, omega, p.cycle_s)?;
        behaviors.push(state);
        rows.push(BugRow {
            clock_s: sim.clock_s(),
            truth: sim.truth(),
            believed: sim.believed(),
            target_xy: bug.target_xy(),
        });
    };
    Ok(BugOutcome { reason, rows, behaviors })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nomad200::Nomad200;
    use crate::simulator::MotionParams;
    use crate::world::World;

    #[test]
    fn hypot_is_pythons_bit_for_bit() {
        // (dx, dy, math.hypot(dx, dy)) computed with CPython 3.11.
        let cases: &[(f64, f64, u64)] = &[
            // Six where the C library's hypot rounds the other way, then ordinary, subnormal
            // and huge ones.
            (10.524901706199529, 7.074616747401464, 0x40295cfeb4143bb4),
            (5.745499568143508, 6.0700890765460365, 0x4020b750584a6f9b),
            (-4.573067149511179, -1.4326949569927585, 0x40132b40cad63f78),
            (11.916891762657823, -10.105032820939343, 0x402f3fba4227f038),
            (-2.831118720666076, 5.915226614220806, 0x401a3b37e2294004),
            (4.530558600715423, -2.043694111051501, 0x4013e175bf92a810),
            (2.9496406773528463, 5.802887742257504, 0x401a09c0541ebc4a),
            (7.084645573576719, 10.618806810649208, 0x402987cd1195cf77),
            (1e-310, 3e-310, 0x00003a365ff2ea11),
            (1e300, 1e300, 0x7e40e4d50f99b211),
            (0.1, 0.2, 0x3fcc9f25c5bfedda),
        ];
        for &(dx, dy, bits) in cases {
            assert_eq!(py_hypot(dx, dy).to_bits(), bits, "hypot({dx:?}, {dy:?})");
        }
        assert_eq!(py_hypot(3.0, 4.0), 5.0);
        assert_eq!(py_hypot(-3.0, 0.0), 3.0);
        assert_eq!(py_hypot(0.0, -0.0).to_bits(), 0.0_f64.to_bits());
        assert_eq!(py_hypot(f64::INFINITY, f64::NAN), f64::INFINITY);
        assert!(py_hypot(1.0, f64::NAN).is_nan());
        assert_eq!(py_hypot(5e-324, 5e-324), 5e-324);
        assert_eq!(py_dist([1.0, 1.0], [4.0, 5.0]), 5.0);
    }

    #[test]
    fn wrap_angle_is_pythons_modulo() {
        // (a, (a + math.pi) % math.tau - math.pi) computed with CPython 3.11.
        let cases: &[(f64, u64)] = &[
            (9.42477796076938, 0xc00921fb54442d18),
            (-9.42477796076938, 0xc00921fb54442d18),
            (7.5, 0x3ff37812aeef4ba0),
            (-7.5, 0xbff37812aeef4ba0),
            (1e-17, 0x0000000000000000),
            (100.0, 0xbfe0fdaa22168be0),
            (-2.5, 0xc004000000000000),
        ];
        for &(a, bits) in cases {
            assert_eq!(wrap_angle(a).to_bits(), bits, "wrap_angle({a:?})");
        }
        assert_eq!(wrap_angle(PI), -PI);
        assert_eq!(wrap_angle(-PI), -PI);
        assert_eq!(wrap_angle(0.25), 0.25);
        assert!(wrap_angle(f64::NAN).is_nan());
        assert_eq!(py_mod(-TAU, TAU).to_bits(), 0.0_f64.to_bits());
        assert_eq!(py_mod(-1.0, TAU), TAU - 1.0);
    }

    #[test]
    fn python_min_and_max_keep_the_first_unless_the_second_wins() {
        assert!(py_min(f64::NAN, 1.0).is_nan());
        assert_eq!(py_min(1.0, f64::NAN), 1.0);
        assert_eq!(py_max(0.05, f64::NAN), 0.05);
        assert_eq!(py_max(-0.0, 0.0).to_bits(), (-0.0_f64).to_bits());
        assert_eq!(py_square(-3.0), 9.0);
    }

    fn open_room() -> Simulator {
        let world = World::new(10.0, 6.0).unwrap();
        Simulator::new(world, Nomad200::default(), MotionParams::default(), [1.0, 3.0, 0.0], 0).unwrap()
    }

    #[test]
    fn bad_parameters_are_named() {
        let sim = open_room();
        let d = BugParams::default();
        for (params, field) in [
            (BugParams { cycle_s: 0.0, ..d.clone() }, "cycle_s = 0.0: must be finite and > 0"),
            (BugParams { time_limit_s: f64::NAN, ..d.clone() }, "time_limit_s = NaN: must be finite and >= 0"),
            (BugParams { heading_gain: f64::INFINITY, ..d.clone() }, "heading_gain = inf: must be finite"),
            (BugParams { return_tolerance_m: -1.0, ..d.clone() }, "return_tolerance_m = -1.0"),
            (
                BugParams { wall: WallFollowingParams { max_turn_radps: -1.0, ..d.wall.clone() }, ..d.clone() },
                "max_turn_radps = -1.0",
            ),
        ] {
            let err = BugRun::new(Algorithm::Bug1, 1, &sim, [8.0, 3.0], &params).unwrap_err().to_string();
            assert!(err.starts_with(field), "{err}");
        }
        let err = BugRun::new(Algorithm::Bug1, 0, &sim, [8.0, 3.0], &d).unwrap_err().to_string();
        assert_eq!(err, "local_direction = 0: must be +1 (turn left at a hit) or -1 (turn right)");
        let err = BugRun::new(Algorithm::Bug2, 1, &sim, [f64::NAN, 3.0], &d).unwrap_err().to_string();
        assert_eq!(err, "goal_xy.x = NaN: must be finite");
        assert_eq!(
            Algorithm::from_name("bug3").unwrap_err().to_string(),
            "algorithm = \"bug3\": expected \"bug1\" or \"bug2\""
        );
    }

    #[test]
    fn an_open_room_is_crossed_on_the_m_line() {
        let mut sim = open_room();
        let run = run_bug(&mut sim, [8.0, 3.0], Algorithm::Bug1, 1, &BugParams::default()).unwrap();
        assert_eq!(run.reason, EndReason::Goal);
        assert!(run.behaviors.iter().all(|&b| b == BugState::MoveToGoal));
        let last = run.rows.last().unwrap();
        assert_eq!(last.clock_s, sim.clock_s());
        assert_eq!(last.target_xy, [8.0, 3.0]);
        assert!(py_hypot(last.truth[0] - 8.0, last.truth[1] - 3.0) <= 0.3);
    }

    #[test]
    fn a_short_time_limit_times_out() {
        let mut sim = open_room();
        let params = BugParams { time_limit_s: 1.0, ..BugParams::default() };
        let run = run_bug(&mut sim, [8.0, 3.0], Algorithm::Bug2, -1, &params).unwrap();
        assert_eq!(run.reason, EndReason::Timeout);
        assert_eq!(run.rows.len(), 4);
    }
}
