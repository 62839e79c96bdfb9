//! The calibration of the VFH's empirical constants τ (`threshold`) and h_m (`density_max`),
//! with the magnitude scale a = 1 and SPEC §6's other values.
//!
//! The default Nomad 200 (16 sonars in 25° cones, 16 IR) reads a real `World` with noise
//! (`Nomad200::read`) and updates a 0.1 m certainty grid, then the smoothed polar histogram is
//! measured. Scenes, in the robot's frame, at several headings so that no result hangs on the
//! grid's alignment:
//!
//! - **wall**: a wall 4 m long, face `D` ahead, across the heading;
//! - **gap**: the wall at 1.0 m with a 1.2 m opening centred on the heading;
//! - **corridor**: walls 1.2 m apart (faces at ±0.6 m), parallel to the heading.
//!
//! Two histories per scene: the robot standing at the pose for `STANDING` scans, and the robot
//! driving to the pose along its heading from 2 m back at 0.05 m per scan (0.5 m/s at 10 Hz).
//! `cargo test --release -p fuzzynav-core --test vfh_calibration -- --nocapture` prints the
//! table quoted in docs/decisions.md ("VFH"); the asserts keep the defaults inside the margins.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fuzzynav_core::nomad200::{Nomad200, Pose};
use fuzzynav_core::rng::Rng;
use fuzzynav_core::vfh::{Vfh, VfhParams};
use fuzzynav_core::world::World;

const STANDING: usize = 5;
const HEADINGS_DEG: [f64; 6] = [0.0, 7.0, 22.5, 45.0, 100.0, 203.0];
const CENTRE: [f64; 2] = [8.0, 8.0];

/// A world point from robot-frame `(forward, left)` at heading `theta`.
fn at(theta: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    [CENTRE[0] + c * p[0] - s * p[1], CENTRE[1] + s * p[0] + c * p[1]]
}

/// Adds the robot-frame box `[f0, f1] × [l0, l1]` (rotated by `theta`) to `world`.
fn add_box(world: &mut World, theta: f64, f0: f64, f1: f64, l0: f64, l1: f64) {
    let corners = [[f0, l0], [f1, l0], [f1, l1], [f0, l1]].map(|p| at(theta, p));
    world.add_polygon(&corners, true).unwrap();
}

#[derive(Clone, Copy, Debug)]
enum Scene {
    Wall(f64),
    Gap,
    Corridor,
}

fn world(scene: Scene, theta: f64) -> World {
    let mut w = World::new(16.0, 16.0).unwrap();
    match scene {
        Scene::Wall(d) => add_box(&mut w, theta, d, d + 0.2, -2.0, 2.0),
        Scene::Gap => {
            add_box(&mut w, theta, 1.0, 1.2, -2.0, -0.6);
            add_box(&mut w, theta, 1.0, 1.2, 0.6, 2.0);
        }
        Scene::Corridor => {
            add_box(&mut w, theta, -3.0, 4.0, 0.6, 0.8);
            add_box(&mut w, theta, -3.0, 4.0, -0.8, -0.6);
        }
    }
    w
}

/// The smoothed histogram at the robot's pose after its history, the pose, the VFH and its grid.
fn measure(scene: Scene, theta: f64, driving: bool, seed: u64) -> (Vec<f64>, Pose, Vfh, Vec<u8>) {
    let robot = Nomad200::default();
    let vfh = Vfh::new(160, 160, 0.1, [0.0, 0.0], &robot, VfhParams::default()).unwrap();
    let w = world(scene, theta);
    let mut rng = Rng::new(seed);
    let mut grid = vec![0u8; 160 * 160];
    let poses: Vec<Pose> = if driving {
        (0..=40)
            .rev()
            .map(|k| {
                let [x, y] = at(theta, [-0.05 * k as f64, 0.0]);
                [x, y, theta]
            })
            .collect()
    } else {
        vec![[CENTRE[0], CENTRE[1], theta]; STANDING]
    };
    for &pose in &poses {
        let scan = robot.read(&w, pose, &mut rng).unwrap();
        vfh.update(&mut grid, pose, &scan.sonar_m, Some(&scan.ir_m)).unwrap();
    }
    let pose = poses[poses.len() - 1];
    let h = vfh.polar_histogram(&grid, pose).unwrap();
    (h.smoothed, pose, vfh, grid)
}

/// Smoothed densities of the sectors within `half_deg` of the heading (by sector centre).
fn ahead(h: &[f64], theta: f64, half_deg: f64) -> Vec<f64> {
    let n = h.len();
    let alpha = 360.0 / n as f64;
    (0..n)
        .filter(|&k| {
            let centre = (k as f64 + 0.5) * alpha;
            let off = (centre - theta.to_degrees()).rem_euclid(360.0);
            off.min(360.0 - off) <= half_deg
        })
        .map(|k| h[k])
        .collect()
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Over headings and seeds: (min, max) of `stat` of the histogram.
fn spread(scene: Scene, driving: bool, stat: impl Fn(&[f64], f64) -> f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (i, deg) in HEADINGS_DEG.iter().enumerate() {
        for seed in 0..4 {
            let theta = deg.to_radians();
            let (h, _, _, _) = measure(scene, theta, driving, 100 * i as u64 + seed);
            let v = stat(&h, theta);
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    (lo, hi)
}

#[test]
fn vfh_calibration_of_threshold_and_density_max() {
    let d = VfhParams::default();
    println!("smoothed density h' (a = 1), min..max over 6 headings x 4 seeds");
    println!("{:<22} {:>8} {:>21} {:>21}", "scene", "history", "h' ahead (sector c)", "min h' within ±10°");
    let mut blocked_min = f64::INFINITY;
    let mut free_max = f64::NEG_INFINITY;
    let mut density_at = Vec::new();
    for scene in [
        Scene::Wall(0.5),
        Scene::Wall(0.75),
        Scene::Wall(1.0),
        Scene::Wall(1.5),
        Scene::Wall(2.0),
        Scene::Gap,
        Scene::Corridor,
    ] {
        for driving in [false, true] {
            let centre = spread(scene, driving, |h, t| ahead(h, t, 2.5)[0]);
            let within = spread(scene, driving, |h, t| min(&ahead(h, t, 10.0)));
            let widest = spread(scene, driving, |h, t| max(&ahead(h, t, 10.0)));
            let history = if driving { "driving" } else { "standing" };
            println!(
                "{:<22} {:>8} {:>9.1} .. {:>8.1} {:>9.1} .. {:>8.1}   (max within ±10°: {:.1} .. {:.1})",
                format!("{scene:?}"),
                history,
                centre.0,
                centre.1,
                within.0,
                within.1,
                widest.0,
                widest.1
            );
            match scene {
                Scene::Wall(d) if d <= 1.0 => blocked_min = blocked_min.min(within.0),
                Scene::Gap | Scene::Corridor => free_max = free_max.max(widest.1),
                _ => {}
            }
            if let Scene::Wall(d) = scene {
                density_at.push((d, driving, centre));
            }
        }
    }
    println!("walls at <= 1.0 m: every sector within ±10° has h' >= {blocked_min:.1}");
    println!("gap and corridor: every sector within ±10° has h' <= {free_max:.1}");
    println!("threshold = {}, density_max = {}", d.threshold, d.density_max);
    // τ blocks the walls and keeps the gap and the corridor open, with margin both ways.
    assert!(free_max * 1.25 < d.threshold, "free {free_max} vs τ {}", d.threshold);
    assert!(d.threshold * 1.25 < blocked_min, "blocked {blocked_min} vs τ {}", d.threshold);
    // h_m: facing a wall 0.5 m ahead the speed is V_min whatever the history; along the
    // corridor it stays above 90 % of V_max.
    let (closest, _) = density_at
        .iter()
        .filter(|(d, _, _)| *d == 0.5)
        .map(|(_, _, c)| *c)
        .fold((f64::INFINITY, 0.0), |(lo, hi), (a, b)| (f64::min(lo, a), f64::max(hi, b)));
    println!("wall at 0.5 m: h' ahead >= {closest:.1}");
    assert!(closest >= d.density_max, "{closest} vs h_m {}", d.density_max);
    let corridor = spread(Scene::Corridor, true, |h, t| ahead(h, t, 2.5)[0])
        .1
        .max(spread(Scene::Corridor, false, |h, t| ahead(h, t, 2.5)[0]).1);
    assert!(1.0 - corridor / d.density_max > 0.9, "corridor h' ahead {corridor}");
}

#[test]
fn vfh_calibration_steers_off_the_wall_and_through_the_gap() {
    let turn = |heading: f64, theta: f64| {
        let (pi, tau) = (std::f64::consts::PI, std::f64::consts::TAU);
        ((heading - theta + pi).rem_euclid(tau) - pi).abs()
    };
    for (i, deg) in HEADINGS_DEG.iter().enumerate() {
        let theta = deg.to_radians();
        let target = at(theta, [3.0, 0.0]);
        // Driving at the wall 1.0 m ahead with the target behind it: the heading turns away.
        let (_, pose, vfh, grid) = measure(Scene::Wall(1.0), theta, true, i as u64);
        let s = vfh.steer(&grid, pose, target).unwrap();
        assert!(s.found && turn(s.heading_rad, theta) > 20f64.to_radians(), "wall, heading {deg}: {s:?}");
        // Driving at the 1.2 m gap: straight on, within a sector.
        let (_, pose, vfh, grid) = measure(Scene::Gap, theta, true, i as u64);
        let s = vfh.steer(&grid, pose, target).unwrap();
        assert!(s.found && turn(s.heading_rad, theta) <= 5f64.to_radians(), "gap, heading {deg}: {s:?}");
    }
}
