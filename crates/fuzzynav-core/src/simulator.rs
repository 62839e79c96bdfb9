//! The simulator of one run: the true world, the robot's true and believed poses, the clock
//! and the run's random generators (SPEC §3, §4).
//!
//! Each [`Simulator::step`] takes a command `(v, ω)` for `dt` seconds (a control cycle),
//! integrated in sub-steps of at most `substep_s`:
//! - **Limits.** The command is clamped to the robot's speed limits; the actual velocities
//!   move toward it by at most the acceleration limits per sub-step (synchro drive: `v` and
//!   `ω` are independent).
//! - **Belief (odometry).** The encoders report the wheels' motion, which is the commanded
//!   motion after the limits: the belief integrates it exactly (arc midpoint rule).
//! - **Truth.** The floor does not: the true motion is the encoders' distance `d` and turn `φ`
//!   with the per-run systematic bias and per-sub-step slip (SPEC §4, Stage-style):
//!   `d' = d (1 + b_d) + N(0, (σ_d |d|)²)`, `φ' = φ (1 + b_φ) + N(0, (σ_φ |φ| + σ_φd |d|)²)`;
//!   `b_d` and `b_φ` are drawn once per run, uniform in `±bias`. Two Gaussians are drawn every
//!   sub-step, moving or not, so the motion stream stays aligned whatever the controller does.
//! - **Contact.** The body never overlaps an obstacle: a sub-step whose end pose would overlap
//!   is cut, by bisection on the fraction of the sub-step's motion, to the last free pose
//!   (within 1e-6 of the motion), the belief advanced by the same fraction, both velocities set
//!   to 0, and the collision counted once per contact (a robot that keeps pushing against the
//!   same obstacle is not counted again until it has moved free).
//! - After the last sub-step the robot reads its sensors at the true pose.
//!
//! Random streams: `(seed, 0)` for the bias and the motion, `(seed, 1)` for the sensors, so
//! two controllers on the same seed see the same bias and the same sensor noise sequence.
//! A waiting robot (localizing, replanning) is `step(0, 0, duration)`: it brakes within the
//! acceleration limits and stands still, and the clock runs.

use crate::error::{finite, non_negative, positive, Error, Result};
use crate::nomad200::{Nomad200, Pose, Scan};
use crate::rng::Rng;
use crate::units::degrees;
use crate::world::World;

/// The motion model's parameters; `Default` gives SPEC §4's.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionParams {
    /// Longest integration sub-step (0.05 s).
    pub substep_s: f64,
    /// Slip: standard deviation of the distance error per sub-step, as a fraction of the
    /// distance (0.02).
    pub translation_noise: f64,
    /// Slip: standard deviation of the turn error, as a fraction of the turn (0.01).
    pub rotation_noise: f64,
    /// Slip: turn error per metre travelled (0.5°/m).
    pub rotation_noise_per_m_rad: f64,
    /// Systematic bias bound: the run's distance and turn scale errors are uniform in ±bias
    /// (0.01).
    pub bias: f64,
}

impl Default for MotionParams {
    fn default() -> Self {
        MotionParams {
            substep_s: 0.05,
            translation_noise: 0.02,
            rotation_noise: 0.01,
            rotation_noise_per_m_rad: degrees(0.5),
            bias: 0.01,
        }
    }
}

impl MotionParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("substep_s", self.substep_s)?;
        non_negative("translation_noise", self.translation_noise)?;
        non_negative("rotation_noise", self.rotation_noise)?;
        non_negative("rotation_noise_per_m_rad", self.rotation_noise_per_m_rad)?;
        non_negative("bias", self.bias)?;
        if self.bias >= 1.0 {
            return Err(Error::config("bias", self.bias, "must be below 1"));
        }
        Ok(())
    }
}

/// Longest single step, so a typo cannot make a call integrate for hours.
const MAX_STEP_S: f64 = 3600.0;

/// One run's simulation. The true pose is for metrics and plots only ([`Simulator::truth`]);
/// a controller sees [`Simulator::believed`] and the scans.
#[derive(Clone, Debug)]
pub struct Simulator {
    world: World,
    robot: Nomad200,
    params: MotionParams,
    truth: Pose,
    believed: Pose,
    velocity: [f64; 2],
    clock_s: f64,
    path_length_m: f64,
    collisions: u64,
    in_contact: bool,
    bias: [f64; 2],
    motion_rng: Rng,
    sensor_rng: Rng,
    scan: Scan,
}

impl Simulator {
    /// A run in `world` from `start` (also the initial belief), at rest, clock 0, with the
    /// first scan taken. The start must not overlap an obstacle.
    pub fn new(world: World, robot: Nomad200, params: MotionParams, start: Pose, seed: u64) -> Result<Self> {
        robot.validate()?;
        params.validate()?;
        finite("start.x", start[0])?;
        finite("start.y", start[1])?;
        finite("start.theta", start[2])?;
        if world.collides_disk([start[0], start[1]], robot.body_radius_m, false)? {
            return Err(Error::config(
                "start",
                format!("({}, {})", start[0], start[1]),
                "the robot's body overlaps an obstacle there",
            ));
        }
        let mut motion_rng = Rng::with_stream(seed, 0);
        let bias = [motion_rng.uniform(-params.bias, params.bias), motion_rng.uniform(-params.bias, params.bias)];
        let mut sensor_rng = Rng::with_stream(seed, 1);
        let scan = robot.read(&world, start, &mut sensor_rng)?;
        Ok(Simulator {
            world,
            robot,
            params,
            truth: start,
            believed: start,
            velocity: [0.0, 0.0],
            clock_s: 0.0,
            path_length_m: 0.0,
            collisions: 0,
            in_contact: false,
            bias,
            motion_rng,
            sensor_rng,
            scan,
        })
    }

    /// Commands `(v_mps, omega_radps)` for `dt_s` seconds and returns the scan at the end.
    pub fn step(&mut self, v_mps: f64, omega_radps: f64, dt_s: f64) -> Result<&Scan> {
        finite("v_mps", v_mps)?;
        finite("omega_radps", omega_radps)?;
        non_negative("dt_s", dt_s)?;
        if dt_s > MAX_STEP_S {
            return Err(Error::config("dt_s", dt_s, format!("must be at most {MAX_STEP_S} s")));
        }
        let r = &self.robot;
        let target = [
            v_mps.clamp(-r.max_speed_mps, r.max_speed_mps),
            omega_radps.clamp(-r.max_turn_rate_radps, r.max_turn_rate_radps),
        ];
        let substeps = (dt_s / self.params.substep_s).ceil().max(1.0) as usize;
        let h = dt_s / substeps as f64;
        let accel = [r.max_accel_mps2 * h, r.max_turn_accel_radps2 * h];
        for _ in 0..substeps {
            for k in 0..2 {
                self.velocity[k] += (target[k] - self.velocity[k]).clamp(-accel[k], accel[k]);
            }
            self.substep(h)?;
        }
        self.scan = self.robot.read(&self.world, self.truth, &mut self.sensor_rng)?;
        Ok(&self.scan)
    }

    /// One sub-step of `h` seconds at the current velocities.
    fn substep(&mut self, h: f64) -> Result<()> {
        let p = &self.params;
        let (d, phi) = (self.velocity[0] * h, self.velocity[1] * h);
        let slip_d = self.motion_rng.standard_normal() * p.translation_noise * d.abs();
        let slip_phi =
            self.motion_rng.standard_normal() * (p.rotation_noise * phi.abs() + p.rotation_noise_per_m_rad * d.abs());
        let (true_d, true_phi) = (d * (1.0 + self.bias[0]) + slip_d, phi * (1.0 + self.bias[1]) + slip_phi);
        self.clock_s += h;
        if d == 0.0 && phi == 0.0 {
            return Ok(());
        }
        let radius = self.robot.body_radius_m;
        let overlaps = |pose: Pose| self.world.collides_disk([pose[0], pose[1]], radius, false);
        let end = advance(self.truth, true_d, true_phi, 1.0);
        let fraction = if overlaps(end)? {
            // Bisection for the last free fraction of the motion: lo is free, hi overlaps.
            let (mut lo, mut hi) = (0.0, 1.0);
            while (hi - lo) * true_d.abs().max(radius * true_phi.abs()) > 1e-6 {
                let mid = 0.5 * (lo + hi);
                if overlaps(advance(self.truth, true_d, true_phi, mid))? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        } else {
            1.0
        };
        let moved = advance(self.truth, true_d, true_phi, fraction);
        self.path_length_m += (moved[0] - self.truth[0]).hypot(moved[1] - self.truth[1]);
        self.truth = moved;
        self.believed = advance(self.believed, d, phi, fraction);
        if fraction < 1.0 {
            if !self.in_contact {
                self.collisions += 1;
            }
            self.in_contact = true;
            self.velocity = [0.0, 0.0];
        } else {
            self.in_contact = false;
        }
        Ok(())
    }

    /// The world the run drives in (the truth).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The robot.
    pub fn robot(&self) -> &Nomad200 {
        &self.robot
    }

    /// The motion parameters.
    pub fn params(&self) -> &MotionParams {
        &self.params
    }

    /// The true pose: for metrics and plots, not for controllers.
    pub fn truth(&self) -> Pose {
        self.truth
    }

    /// The robot's belief (odometry, as corrected by localization).
    pub fn believed(&self) -> Pose {
        self.believed
    }

    /// Replaces the belief (a localization's result).
    pub fn set_believed(&mut self, pose: Pose) -> Result<()> {
        finite("pose.x", pose[0])?;
        finite("pose.y", pose[1])?;
        finite("pose.theta", pose[2])?;
        self.believed = pose;
        Ok(())
    }

    /// The actual velocities `(v, ω)`.
    pub fn velocity(&self) -> [f64; 2] {
        self.velocity
    }

    /// Simulated seconds since the start.
    pub fn clock_s(&self) -> f64 {
        self.clock_s
    }

    /// Length of the true path so far.
    pub fn path_length_m(&self) -> f64 {
        self.path_length_m
    }

    /// Contacts so far (each stopped the robot).
    pub fn collisions(&self) -> u64 {
        self.collisions
    }

    /// Whether the last sub-step was stopped by contact.
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    /// The run's systematic bias `[distance, turn]` scale errors.
    pub fn bias(&self) -> [f64; 2] {
        self.bias
    }

    /// The latest scan (taken at the end of the last step, or at the start).
    pub fn scan(&self) -> &Scan {
        &self.scan
    }
}

/// `pose` moved by the fraction `s` of an arc of length `d` turning `phi` (midpoint rule).
#[inline]
fn advance(pose: Pose, d: f64, phi: f64, s: f64) -> Pose {
    let (d, phi) = (d * s, phi * s);
    let mid = pose[2] + 0.5 * phi;
    [pose[0] + d * mid.cos(), pose[1] + d * mid.sin(), pose[2] + phi]
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn quiet() -> MotionParams {
        MotionParams {
            translation_noise: 0.0,
            rotation_noise: 0.0,
            rotation_noise_per_m_rad: 0.0,
            bias: 0.0,
            ..MotionParams::default()
        }
    }

    #[test]
    fn accelerates_within_limits_and_integrates_exactly_without_noise() {
        let world = World::new(20.0, 20.0).unwrap();
        let mut sim = Simulator::new(world, Nomad200::default(), quiet(), [2.0, 10.0, 0.0], 1).unwrap();
        // 0.5 m/s² from rest: 1 s to reach 0.5 m/s, covering 0.25 m (plus the sub-step's
        // forward-Euler excess: v is updated before each sub-step's motion).
        sim.step(1.0, 0.0, 1.0).unwrap();
        assert!((sim.velocity()[0] - 0.5).abs() < 1e-12);
        let x = sim.truth()[0] - 2.0;
        assert!((x - 0.025 * (1..=20).sum::<i32>() as f64 * 0.05).abs() < 1e-12, "{x}");
        sim.step(1.0, 0.0, 2.0).unwrap();
        assert!((sim.truth()[0] - 2.0 - x - 1.0).abs() < 1e-12);
        assert_eq!(sim.truth(), sim.believed());
        assert!((sim.clock_s() - 3.0).abs() < 1e-12);
        assert!((sim.path_length_m() - (sim.truth()[0] - 2.0)).abs() < 1e-12);
    }

    #[test]
    fn stops_at_contact_and_never_overlaps() {
        let mut world = World::new(10.0, 10.0).unwrap();
        world.add_box(5.0, 0.0, 6.0, 10.0, true).unwrap();
        let mut sim = Simulator::new(world, Nomad200::default(), MotionParams::default(), [3.0, 5.0, 0.1], 4).unwrap();
        for _ in 0..40 {
            sim.step(0.5, 0.0, 0.25).unwrap();
            let t = sim.truth();
            assert!(!sim.world().collides_disk([t[0], t[1]], 0.2625, false).unwrap());
        }
        assert_eq!(sim.collisions(), 1, "pushing on counts once");
        let gap = 5.0 - sim.truth()[0] - 0.2625;
        assert!((0.0..1e-5).contains(&gap), "{gap}");
        assert!(sim.scan().bumper.iter().any(|&b| b), "the bumper fires");
        // Backing off and driving in again is a second collision.
        sim.step(-0.3, 0.0, 1.0).unwrap();
        sim.step(0.0, 0.0, 1.0).unwrap();
        for _ in 0..20 {
            sim.step(0.5, 0.0, 0.25).unwrap();
        }
        assert_eq!(sim.collisions(), 2);
    }

    #[test]
    fn odometry_drifts_and_the_same_seed_repeats_bit_for_bit() {
        let run = |seed: u64| {
            let world = World::new(30.0, 30.0).unwrap();
            let mut sim =
                Simulator::new(world, Nomad200::default(), MotionParams::default(), [15.0, 15.0, 0.0], seed).unwrap();
            // A 2 m circle, again and again: 10 laps, ~126 m.
            for _ in 0..1000 {
                sim.step(0.5, 0.25, 0.25).unwrap();
            }
            (sim.truth(), sim.believed(), sim.scan().sonar_m.clone())
        };
        let (a, b) = (run(9), run(9));
        assert_eq!(a, b);
        let (truth, believed, _) = a;
        let drift = (truth[0] - believed[0]).hypot(truth[1] - believed[1]);
        assert!(drift > 0.05, "{drift}");
        assert_ne!(run(10).0, truth);
    }

    #[test]
    fn bad_arguments_name_their_field() {
        let world = World::new(10.0, 10.0).unwrap();
        let err = |p: MotionParams, start: Pose| {
            Simulator::new(world.clone(), Nomad200::default(), p, start, 0).unwrap_err().to_string()
        };
        assert!(err(MotionParams { substep_s: 0.0, ..MotionParams::default() }, [5.0, 5.0, 0.0])
            .starts_with("substep_s = 0"));
        assert!(err(MotionParams::default(), [0.1, 5.0, 0.0]).starts_with("start = "));
        assert!(err(MotionParams::default(), [f64::NAN, 5.0, 0.0]).starts_with("start.x = NaN"));
        let mut sim =
            Simulator::new(world.clone(), Nomad200::default(), MotionParams::default(), [5.0, 5.0, 0.0], 0).unwrap();
        assert!(sim.step(f64::INFINITY, 0.0, 0.25).unwrap_err().to_string().starts_with("v_mps = inf"));
        assert!(sim.step(0.0, 0.0, -1.0).unwrap_err().to_string().starts_with("dt_s = -1"));
        assert!(sim.step(0.0, 0.0, 1e9).unwrap_err().to_string().starts_with("dt_s = 1000000000"));
    }
}
