//! The Nomad 200's sensors: a ring of sonars, a ring of infrared rangers and a bumper.
//!
//! Geometry (SPEC §3, Player's `nomad` driver): sensors on a ring of radius 0.225 m at equal
//! spacing (22.5° for 16), sensor 0 facing forward, numbered counter-clockwise; each range is
//! measured from the sensor's own position. A sonar's 25° cone is sampled by `sonar_rays`
//! rays spread evenly over it and reads the nearest hit; an IR beam likewise over ±5°.
//!
//! Noise: a hit at true range r reads `r + N(0, (c + p·r)²)` for sonar and `r + N(0, σ²)` for
//! IR, then saturates to the sensor's span (a Polaroid transducer cannot report less than its
//! blanking distance, 17 in, nor more than 255 in). Nothing in range reads exactly the maximum.
//! Exactly one Gaussian is drawn per sensor per scan, hit or not, so the generator's stream
//! stays aligned across controllers and worlds (common random numbers).
//!
//! Bumper: `bumper_rings` rings of `bumper_switches` switches each; switch `j` of ring `k`
//! covers the arc of width 360°/switches centred at bearing `(j + k/rings)·width` from the
//! heading, so two rings of 10 resolve a contact to 18°. A switch closes when an obstacle
//! comes within `bumper_travel_m` of the body at a bearing in its arc.

use crate::error::{finite, non_negative, positive, Error, Result};
use crate::geometry::Vec2;
use crate::ray_grid::Nearby;
use crate::rng::Rng;
use crate::units::{degrees, inches};
use crate::world::World;
use std::f64::consts::TAU;

/// The robot's pose in the world frame: x, y (metres), theta (radians, CCW from +x).
pub type Pose = [f64; 3];

/// The Nomad 200's body and sensor parameters; `Default` gives SPEC §3's values.
#[derive(Clone, Debug, PartialEq)]
pub struct Nomad200 {
    /// Radius of the round body: 0.2625 m, SPEC §3's figure (its "21 in diameter" would be
    /// 0.2667 m; other Nomad sources give 53 cm, so the SPEC's metric value is kept).
    pub body_radius_m: f64,
    /// Radius of the ring the sonars and IR sensors sit on.
    pub sensor_ring_radius_m: f64,
    /// Number of sonars (16), equally spaced, sensor 0 forward.
    pub sonar_count: usize,
    /// Shortest sonar reading (17 in).
    pub sonar_min_range_m: f64,
    /// Longest sonar reading (255 in).
    pub sonar_max_range_m: f64,
    /// Full opening angle of the sonar cone (25°).
    pub sonar_cone_rad: f64,
    /// Rays sampling the cone (5).
    pub sonar_rays: usize,
    /// Constant part of the sonar noise's standard deviation (0.01 m).
    pub sonar_noise_m: f64,
    /// Range-proportional part of the sonar noise's standard deviation (0.02 per metre).
    pub sonar_noise_per_m: f64,
    /// Number of IR sensors (16), at the sonars' bearings.
    pub ir_count: usize,
    /// Longest IR reading (36 in).
    pub ir_max_range_m: f64,
    /// Full opening angle of the IR beam (10°, i.e. ±5°).
    pub ir_beam_rad: f64,
    /// Rays sampling the IR beam (3).
    pub ir_rays: usize,
    /// Standard deviation of the IR noise (0.01 m).
    pub ir_noise_m: f64,
    /// Number of bumper rings (2).
    pub bumper_rings: usize,
    /// Switches per bumper ring (10).
    pub bumper_switches: usize,
    /// How near an obstacle must come to the body to close a switch (0.01 m).
    pub bumper_travel_m: f64,
    /// Translation speed limit (0.5 m/s; the paper's 4 ft/s is [`PAPER_MAX_SPEED_MPS`]).
    pub max_speed_mps: f64,
    /// Rotation speed limit (60°/s).
    pub max_turn_rate_radps: f64,
    /// Translational acceleration limit (0.5 m/s²).
    pub max_accel_mps2: f64,
    /// Rotational acceleration limit (120°/s²).
    pub max_turn_accel_radps2: f64,
}

/// The paper's stated top speed, 4 ft/s (other Nomad sources give 20 in/s ≈ 0.51 m/s).
pub const PAPER_MAX_SPEED_MPS: f64 = inches(48.0);

impl Default for Nomad200 {
    fn default() -> Self {
        Nomad200 {
            body_radius_m: 0.2625,
            sensor_ring_radius_m: 0.225,
            sonar_count: 16,
            sonar_min_range_m: inches(17.0),
            sonar_max_range_m: inches(255.0),
            sonar_cone_rad: degrees(25.0),
            sonar_rays: 5,
            sonar_noise_m: 0.01,
            sonar_noise_per_m: 0.02,
            ir_count: 16,
            ir_max_range_m: inches(36.0),
            ir_beam_rad: degrees(10.0),
            ir_rays: 3,
            ir_noise_m: 0.01,
            bumper_rings: 2,
            bumper_switches: 10,
            bumper_travel_m: 0.01,
            max_speed_mps: 0.5,
            max_turn_rate_radps: degrees(60.0),
            max_accel_mps2: 0.5,
            max_turn_accel_radps2: degrees(120.0),
        }
    }
}

/// One reading of every sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Sonar ranges, sensor 0 forward, counter-clockwise.
    pub sonar_m: Vec<f64>,
    /// IR ranges, same order.
    pub ir_m: Vec<f64>,
    /// Bumper switches: ring 0's switches, then ring 1's.
    pub bumper: Vec<bool>,
}

const MAX_SENSORS: usize = 1024;

fn count(field: &str, n: usize, min: usize) -> Result<()> {
    if n < min || n > MAX_SENSORS {
        return Err(Error::config(field, n, format!("must be in {min}..={MAX_SENSORS}")));
    }
    Ok(())
}

/// Offsets of `rays` rays spread evenly over a cone of `cone_rad` (the axis alone for 1 ray).
pub(crate) fn ray_offsets(cone_rad: f64, rays: usize) -> impl Iterator<Item = f64> {
    let step = if rays > 1 { cone_rad / (rays - 1) as f64 } else { 0.0 };
    let start = if rays > 1 { -cone_rad / 2.0 } else { 0.0 };
    (0..rays).map(move |k| start + step * k as f64)
}

/// The (sin, cos) of a robot's sensor mount bearings and of its cone rays' offsets from the
/// sensor axis: what every scan of that geometry rotates by the heading. Computed once per
/// thread for the last geometry scanned (the libm calls were a scan's 25 of them, about 4,000
/// instructions, 5 % of a read), with the same values as computing them each scan.
#[derive(Debug, PartialEq)]
struct ScanTrig {
    /// `(sonar_count, ir_count, sonar_rays, ir_rays, sonar_cone_rad bits, ir_beam_rad bits)`.
    key: (usize, usize, usize, usize, u64, u64),
    sonar_mounts: Vec<(f64, f64)>,
    ir_mounts: Vec<(f64, f64)>,
    sonar_offsets: Vec<(f64, (f64, f64))>,
    ir_offsets: Vec<(f64, (f64, f64))>,
}

thread_local! {
    static SCAN_TRIG: std::cell::RefCell<Option<std::rc::Rc<ScanTrig>>> = const { std::cell::RefCell::new(None) };
}

impl ScanTrig {
    fn key(robot: &Nomad200) -> (usize, usize, usize, usize, u64, u64) {
        let r = robot;
        (r.sonar_count, r.ir_count, r.sonar_rays, r.ir_rays, r.sonar_cone_rad.to_bits(), r.ir_beam_rad.to_bits())
    }

    fn compute(robot: &Nomad200) -> ScanTrig {
        let mounts = |n: usize| (0..n).map(|i| (TAU * i as f64 / n as f64).sin_cos()).collect();
        let offsets = |cone: f64, rays: usize| ray_offsets(cone, rays).map(|off| (off, off.sin_cos())).collect();
        ScanTrig {
            key: ScanTrig::key(robot),
            sonar_mounts: mounts(robot.sonar_count),
            ir_mounts: mounts(robot.ir_count),
            sonar_offsets: offsets(robot.sonar_cone_rad, robot.sonar_rays),
            ir_offsets: offsets(robot.ir_beam_rad, robot.ir_rays),
        }
    }

    /// This thread's tables for `robot`'s geometry, computed if the last ones were another's.
    fn of(robot: &Nomad200) -> std::rc::Rc<ScanTrig> {
        let key = ScanTrig::key(robot);
        SCAN_TRIG.with(|cell| {
            let mut slot = cell.borrow_mut();
            match &*slot {
                Some(trig) if trig.key == key => trig.clone(),
                _ => {
                    let trig = std::rc::Rc::new(ScanTrig::compute(robot));
                    *slot = Some(trig.clone());
                    trig
                }
            }
        })
    }
}

impl Nomad200 {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("body_radius_m", self.body_radius_m)?;
        non_negative("sensor_ring_radius_m", self.sensor_ring_radius_m)?;
        count("sonar_count", self.sonar_count, 0)?;
        non_negative("sonar_min_range_m", self.sonar_min_range_m)?;
        positive("sonar_max_range_m", self.sonar_max_range_m)?;
        if self.sonar_min_range_m >= self.sonar_max_range_m {
            return Err(Error::config(
                "sonar_min_range_m",
                self.sonar_min_range_m,
                format!("must be below sonar_max_range_m = {}", self.sonar_max_range_m),
            ));
        }
        non_negative("sonar_cone_rad", self.sonar_cone_rad)?;
        if self.sonar_cone_rad >= std::f64::consts::PI {
            return Err(Error::config("sonar_cone_rad", self.sonar_cone_rad, "must be below pi"));
        }
        count("sonar_rays", self.sonar_rays, 1)?;
        non_negative("sonar_noise_m", self.sonar_noise_m)?;
        non_negative("sonar_noise_per_m", self.sonar_noise_per_m)?;
        count("ir_count", self.ir_count, 0)?;
        positive("ir_max_range_m", self.ir_max_range_m)?;
        non_negative("ir_beam_rad", self.ir_beam_rad)?;
        if self.ir_beam_rad >= std::f64::consts::PI {
            return Err(Error::config("ir_beam_rad", self.ir_beam_rad, "must be below pi"));
        }
        count("ir_rays", self.ir_rays, 1)?;
        non_negative("ir_noise_m", self.ir_noise_m)?;
        count("bumper_rings", self.bumper_rings, 0)?;
        count("bumper_switches", self.bumper_switches, 1)?;
        non_negative("bumper_travel_m", self.bumper_travel_m)?;
        positive("max_speed_mps", self.max_speed_mps)?;
        positive("max_turn_rate_radps", self.max_turn_rate_radps)?;
        positive("max_accel_mps2", self.max_accel_mps2)?;
        positive("max_turn_accel_radps2", self.max_turn_accel_radps2)?;
        Ok(())
    }

    /// A noisy reading of every sensor at `pose`, all draws from `rng`.
    pub fn read(&self, world: &World, pose: Pose, rng: &mut Rng) -> Result<Scan> {
        self.scan(world, pose, Some(rng), false, true)
    }

    /// The noise-free reading at `pose`, against the known obstacles only when `known_only`:
    /// what the robot's map predicts its sensors should read.
    pub fn predict(&self, world: &World, pose: Pose, known_only: bool) -> Result<Scan> {
        self.scan(world, pose, None, known_only, true)
    }

    /// [`Nomad200::predict`] without the bumper (its `bumper` is empty): the ranges alone, for
    /// callers that score many poses (localization) and need no contact query.
    pub fn predict_ranges(&self, world: &World, pose: Pose, known_only: bool) -> Result<Scan> {
        self.scan(world, pose, None, known_only, false)
    }

    fn scan(
        &self,
        world: &World,
        pose: Pose,
        mut rng: Option<&mut Rng>,
        known_only: bool,
        with_bumper: bool,
    ) -> Result<Scan> {
        self.validate()?;
        finite("pose.x", pose[0])?;
        finite("pose.y", pose[1])?;
        finite("pose.theta", pose[2])?;
        let [x, y, theta] = pose;
        // The (sin, cos) of each sensor's axis and its position, for a ring of `n`: the mount
        // bearing's (sin, cos) rotated by the heading's, so one libm call for the pose instead
        // of one per ray. The mounts' and the cone offsets' (sin, cos) are the same every scan
        // for the same geometry: [`ScanTrig`] keeps them. The sonar and IR rings share them
        // when they have as many sensors.
        let trig = ScanTrig::of(self);
        let (st, ct) = theta.sin_cos();
        let rotate = |(s, c): (f64, f64), (sb, cb): (f64, f64)| (s * cb + c * sb, c * cb - s * sb);
        let ring = |mounts: &[(f64, f64)]| -> Vec<((f64, f64), [f64; 2])> {
            mounts
                .iter()
                .map(|&mount| {
                    let (s, c) = rotate((st, ct), mount);
                    ((s, c), [x + self.sensor_ring_radius_m * c, y + self.sensor_ring_radius_m * s])
                })
                .collect()
        };
        let (sonar_offsets, ir_offsets) = (&trig.sonar_offsets, &trig.ir_offsets);
        let has_axis = |cone: f64, rays: usize| ray_offsets(cone, rays).any(|off| off == 0.0);
        let sonar_ring = ring(&trig.sonar_mounts);
        let (lo, hi, ir_max) = (self.sonar_min_range_m, self.sonar_max_range_m, self.ir_max_range_m);
        // Each sonar's axis ray, cast first to the full sonar range. An IR sensor on the same
        // bearing with an axis ray of its own reads min(that, IR range) from it: the nearest hit
        // within the shorter range is the same hit.
        let sonar_axis = has_axis(self.sonar_cone_rad, self.sonar_rays);
        let mut axis_m = vec![hi; if sonar_axis { sonar_ring.len() } else { 0 }];
        // Every ray starts on the sensor ring and ends within its sensor's range: the rays
        // test only the obstacles within that reach of the centre (the same distances).
        let ring_m = self.sensor_ring_radius_m;
        let mut sonar_near = world.nearby([x, y], ring_m + hi, known_only);
        let mut ir_near = world.nearby([x, y], ring_m + ir_max, known_only);
        sonar_near.cast_many(sonar_ring.iter().map(|&((s, c), origin)| (origin, [c, s], hi)), &mut axis_m);
        let ir_shares_axis =
            sonar_axis && self.ir_count == self.sonar_count && has_axis(self.ir_beam_rad, self.ir_rays) && ir_max <= hi;
        let ir_ring = if self.ir_count == self.sonar_count { sonar_ring.clone() } else { ring(&trig.ir_mounts) };
        // The nearest hit over each sensor's cone: the least of `start(i)` (the range already
        // known: the axis ray's, or the maximum) and each ray's range cast up to it. A ray
        // cast up to any bound reads min(nearest hit, bound), so this equals casting the
        // rays one after another, each up to the nearest hit so far; but the rays of every
        // sensor are independent and go to the world as one batch. Ray directions are the
        // axis rotated by each offset's (sin, cos), computed once per cone; a ray on the axis
        // (offset exactly 0) is skipped when `start` already is its range.
        let nearest = |near: &mut Nearby<'_>,
                       ring: &[((f64, f64), [f64; 2])],
                       offsets: &[(f64, (f64, f64))],
                       start: &dyn Fn(usize) -> f64,
                       axis_done: bool|
         -> Vec<f64> {
            let offsets: Vec<(f64, (f64, f64))> =
                offsets.iter().copied().filter(|&(off, _)| !(off == 0.0 && axis_done)).collect();
            let per = offsets.len();
            let mut ranges = vec![0.0; ring.len() * per];
            let rays: Vec<(Vec2, Vec2, f64)> = ring
                .iter()
                .enumerate()
                .flat_map(|(i, &(axis, origin))| {
                    offsets.iter().map(move |&(off, turn)| {
                        let (s, c) = if off == 0.0 { axis } else { rotate(axis, turn) };
                        (origin, [c, s], start(i))
                    })
                })
                .collect();
            if !near.is_local() {
                // Too many obstacles within reach for the boxes test: the rays walk the grid,
                // all sensors' in one batch.
                near.cast_many(rays.iter().copied(), &mut ranges);
            } else if per > 0 {
                // A sensor's rays at a time, against the obstacles in the box of their origin
                // and ends only: after the axis ray's hit, that box is small.
                for (group, out) in rays.chunks(per).zip(ranges.chunks_mut(per)) {
                    near.cast_group(group, out);
                }
            }
            (0..ring.len()).map(|i| ranges[i * per..(i + 1) * per].iter().fold(start(i), |a, &b| a.min(b))).collect()
        };
        let sonar_start = |i: usize| if sonar_axis { axis_m[i] } else { hi };
        let ir_start = |i: usize| if ir_shares_axis { axis_m[i].min(ir_max) } else { ir_max };
        let sonar_r = nearest(&mut sonar_near, &sonar_ring, sonar_offsets, &sonar_start, sonar_axis);
        let ir_r = nearest(&mut ir_near, &ir_ring, ir_offsets, &ir_start, ir_shares_axis);
        let mut noise = |std: f64| rng.as_deref_mut().map_or(0.0, |r| std * r.standard_normal());

        let sonar_m = sonar_r
            .iter()
            .map(|&r| {
                let e = noise(self.sonar_noise_m + self.sonar_noise_per_m * r);
                if r >= hi {
                    hi
                } else {
                    (r + e).clamp(lo, hi)
                }
            })
            .collect();
        let ir_m = ir_r
            .iter()
            .map(|&r| {
                let e = noise(self.ir_noise_m);
                if r >= ir_max {
                    ir_max
                } else {
                    (r + e).clamp(0.0, ir_max)
                }
            })
            .collect();

        if !with_bumper {
            return Ok(Scan { sonar_m, ir_m, bumper: Vec::new() });
        }
        let n = self.bumper_switches;
        let width = TAU / n as f64;
        let mut bumper = vec![false; self.bumper_rings * n];
        for c in world.contacts_disk([x, y], self.body_radius_m + self.bumper_travel_m, false)? {
            let bearing = ((c.point[1] - y).atan2(c.point[0] - x) - theta).rem_euclid(TAU);
            for k in 0..self.bumper_rings {
                let centre0 = width * k as f64 / self.bumper_rings as f64;
                let j = ((bearing - centre0 + width / 2.0).rem_euclid(TAU) / width) as usize % n;
                bumper[k * n + j] = true;
            }
        }
        Ok(Scan { sonar_m, ir_m, bumper })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world() -> World {
        let mut w = World::new(10.0, 10.0).unwrap();
        w.add_box(6.0, 0.0, 7.0, 10.0, true).unwrap();
        w
    }

    #[test]
    fn cones_equal_rays_cast_one_after_another() {
        // The reference is the scan as it was before its rays were batched: each cone's rays
        // cast in turn, each up to the nearest hit so far, with the same rotated directions.
        let mut rng = Rng::new(9);
        let mut w = World::new(20.0, 20.0).unwrap();
        for _ in 0..120 {
            let (x, y) = (rng.uniform(0.0, 19.0), rng.uniform(0.0, 19.0));
            w.add_box(x, y, x + rng.uniform(0.1, 1.0), y + rng.uniform(0.1, 1.0), rng.uniform(0.0, 1.0) < 0.7).unwrap();
        }
        for robot in [Nomad200::default(), Nomad200 { sonar_rays: 4, ir_rays: 1, ..Nomad200::default() }] {
            for _ in 0..300 {
                let pose = [rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0), rng.uniform(-7.0, 7.0)];
                for known_only in [false, true] {
                    let got = robot.predict_ranges(&w, pose, known_only).unwrap();
                    let (st, ct) = pose[2].sin_cos();
                    let rotate = |(s, c): (f64, f64), (sb, cb): (f64, f64)| (s * cb + c * sb, c * cb - s * sb);
                    let reference = |n: usize, cone: f64, rays: usize, max: f64| -> Vec<f64> {
                        (0..n)
                            .map(|i| {
                                let (s, c) = rotate((st, ct), (TAU * i as f64 / n as f64).sin_cos());
                                let r = robot.sensor_ring_radius_m;
                                let origin = [pose[0] + r * c, pose[1] + r * s];
                                ray_offsets(cone, rays).fold(max, |nearest, off| {
                                    let (s, c) = if off == 0.0 { (s, c) } else { rotate((s, c), off.sin_cos()) };
                                    w.cast_ray_unchecked(origin, [c, s], nearest, known_only)
                                })
                            })
                            .collect()
                    };
                    let sonar =
                        reference(robot.sonar_count, robot.sonar_cone_rad, robot.sonar_rays, robot.sonar_max_range_m);
                    let ir = reference(robot.ir_count, robot.ir_beam_rad, robot.ir_rays, robot.ir_max_range_m);
                    let saturate = |r: f64, lo: f64, hi: f64| if r >= hi { hi } else { r.clamp(lo, hi) };
                    for (g, r) in got.sonar_m.iter().zip(&sonar) {
                        assert_eq!(*g, saturate(*r, robot.sonar_min_range_m, robot.sonar_max_range_m), "{pose:?}");
                    }
                    for (g, r) in got.ir_m.iter().zip(&ir) {
                        assert_eq!(*g, saturate(*r, 0.0, robot.ir_max_range_m), "{pose:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn defaults_are_the_papers_inches() {
        let n = Nomad200::default();
        assert!((n.sonar_min_range_m - 0.4318).abs() < 1e-12);
        assert!((n.sonar_max_range_m - 6.477).abs() < 1e-12);
        assert!((n.ir_max_range_m - 0.9144).abs() < 1e-12);
        assert_eq!(n.body_radius_m, 0.2625);
        n.validate().unwrap();
    }

    #[test]
    fn noise_free_sonar_sees_the_wall_ahead() {
        let n = Nomad200 { sonar_rays: 1, ..Nomad200::default() };
        let s = n.predict(&world(), [4.0, 5.0, 0.0], false).unwrap();
        // Sensor 0 sits 0.225 m ahead of the centre: 6.0 - 4.225.
        assert!((s.sonar_m[0] - 1.775).abs() < 1e-12);
        // Sensor 8 faces back toward the x = 0 wall: 4.0 - 0.225.
        assert!((s.sonar_m[8] - 3.775).abs() < 1e-12);
        // IR sees nothing within 0.91 m.
        assert!(s.ir_m.iter().all(|&r| r == n.ir_max_range_m));
        assert!(s.bumper.iter().all(|&b| !b));
    }

    #[test]
    fn cone_reads_the_nearest_ray() {
        let n = Nomad200::default();
        // Facing along the wall: the cone's edge rays reach the wall before the axis does.
        let s = n.predict(&world(), [5.0, 5.0, std::f64::consts::FRAC_PI_2], false).unwrap();
        let axis = Nomad200 { sonar_rays: 1, ..n.clone() }
            .predict(&world(), [5.0, 5.0, std::f64::consts::FRAC_PI_2], false)
            .unwrap();
        assert!(s.sonar_m[0] <= axis.sonar_m[0]);
        assert!(s.sonar_m[12] < axis.sonar_m[12] + 1e-12);
    }

    #[test]
    fn bumper_reports_the_switch_facing_the_contact() {
        let n = Nomad200::default();
        // Touching the obstacle at x = 6 straight ahead (bearing 0).
        let s = n.predict(&world(), [6.0 - n.body_radius_m, 5.0, 0.0], false).unwrap();
        let closed: Vec<usize> = s.bumper.iter().enumerate().filter(|(_, &b)| b).map(|(i, _)| i).collect();
        // Ring 0's switch 0 is centred on 0°; ring 1's switches 9 and 0 meet there, and 0 takes it.
        assert_eq!(closed, vec![0, 10]);
        // Heading 100°: the obstacle at x = 6 lies at bearing 260°, inside switch 7 of ring 0
        // (centred at 252°) and switch 7 of ring 1 (centred at 270°, index 17).
        let s = n.predict(&world(), [6.0 - n.body_radius_m, 5.0, 100f64.to_radians()], false).unwrap();
        let closed: Vec<usize> = s.bumper.iter().enumerate().filter(|(_, &b)| b).map(|(i, _)| i).collect();
        assert_eq!(closed, vec![7, 17]);
    }

    #[test]
    fn readings_are_seeded() {
        let n = Nomad200::default();
        let w = world();
        let a = n.read(&w, [3.0, 3.0, 0.3], &mut Rng::new(5)).unwrap();
        let b = n.read(&w, [3.0, 3.0, 0.3], &mut Rng::new(5)).unwrap();
        let c = n.read(&w, [3.0, 3.0, 0.3], &mut Rng::new(6)).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.sonar_m, c.sonar_m);
        for (&r, &p) in a.sonar_m.iter().zip(&n.predict(&w, [3.0, 3.0, 0.3], false).unwrap().sonar_m) {
            assert!((n.sonar_min_range_m..=n.sonar_max_range_m).contains(&r));
            if p < n.sonar_max_range_m {
                assert!((r - p).abs() < 6.0 * (0.01 + 0.02 * p));
            }
        }
    }

    #[test]
    fn scan_trig_follows_the_geometry_scanned() {
        let w = world();
        let pose = [3.0, 3.0, 0.3];
        let a = Nomad200::default();
        let geometries = [
            Nomad200 { sonar_rays: 7, ..Nomad200::default() },
            Nomad200 { ir_count: 8, ir_beam_rad: 0.3, ..Nomad200::default() },
            Nomad200 { sonar_count: 12, sonar_cone_rad: 0.5, ir_rays: 1, ..Nomad200::default() },
        ];
        let first = a.predict(&w, pose, false).unwrap();
        for b in &geometries {
            let tables = ScanTrig::of(b);
            assert_eq!(*tables, ScanTrig::compute(b));
            assert_eq!(tables.sonar_offsets.len(), b.sonar_rays);
            assert_eq!(tables.ir_mounts.len(), b.ir_count);
            let with_b = b.predict(&w, pose, false).unwrap();
            assert_eq!(with_b.sonar_m.len(), b.sonar_count);
            assert_eq!(with_b.ir_m.len(), b.ir_count);
            // Back to the default geometry: the same scan as before, not one with b's tables.
            assert_eq!(a.predict(&w, pose, false).unwrap(), first);
            assert_eq!(*ScanTrig::of(&a), ScanTrig::compute(&a));
        }
        // The tables are used: a wider cone reads the wall box at x = 6 m otherwise.
        let wide = Nomad200 { sonar_cone_rad: 1.2, ..Nomad200::default() };
        assert_ne!(wide.predict(&w, pose, false).unwrap().sonar_m, first.sonar_m);
    }

    #[test]
    fn bad_parameters_are_named() {
        let n = Nomad200 { sonar_rays: 0, ..Nomad200::default() };
        assert!(n.validate().unwrap_err().to_string().starts_with("sonar_rays = 0"));
        let e = Nomad200::default().predict(&world(), [f64::NAN, 0.0, 0.0], false).unwrap_err();
        assert!(e.to_string().starts_with("pose.x = NaN"));
    }
}
