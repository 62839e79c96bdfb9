//! Criterion benchmark of one control cycle of the simulator: [`Simulator::step`] of 0.25 s,
//! i.e. 5 sub-steps of 0.05 s (limits, slip and bias, the collision test of the body at each
//! sub-step's end pose) and the scan at the end (16 sonar cones of 5 rays + 16 IR beams of
//! 3 rays + the bumper), with SPEC §4's default noise.
//!
//! World: the 20 m × 20 m arena of `cast_rays.rs` with 50 random obstacles. The robot drives
//! a steady turn (0.4 m/s, 0.3 rad/s: a 1.33 m radius circle) from one of 64 random starts
//! whose whole circle keeps 0.4 m clear of obstacles, so every timed step moves and scans a
//! cluttered neighbourhood. Should the drift bring the bumper on, the run is re-created at the
//! next start inside the timed loop (the count is printed; it is expected to be 0 or rare).
//! `cargo bench -p fuzzynav-core --bench simulator` prints µs per step.

#![allow(clippy::expect_used)]

mod common;

use common::arena;
use criterion::{criterion_group, criterion_main, Criterion};
use fuzzynav_core::nomad200::{Nomad200, Pose};
use fuzzynav_core::rng::Rng;
use fuzzynav_core::simulator::{MotionParams, Simulator};
use fuzzynav_core::world::World;
use std::f64::consts::TAU;
use std::hint::black_box;

const V_MPS: f64 = 0.4;
const OMEGA_RADPS: f64 = 0.3;

/// `n` random poses from which the whole circle of the steady turn keeps `clearance_m` to
/// every obstacle (checked at 64 points of the circle).
fn circle_starts(world: &World, n: usize, clearance_m: f64, rng: &mut Rng) -> Vec<Pose> {
    let radius_m = V_MPS / OMEGA_RADPS;
    let mut starts = Vec::with_capacity(n);
    while starts.len() < n {
        let (x, y, theta) = (rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0), rng.uniform(0.0, TAU));
        let centre = [x - radius_m * theta.sin(), y + radius_m * theta.cos()];
        let free = (0..64).all(|i| {
            let a = TAU * i as f64 / 64.0;
            let p = [centre[0] + radius_m * a.cos(), centre[1] + radius_m * a.sin()];
            !world.collides_disk(p, clearance_m, false).expect("query")
        });
        if free {
            starts.push([x, y, theta]);
        }
    }
    starts
}

fn bench_simulator(c: &mut Criterion) {
    let mut rng = Rng::new(50);
    let world = arena(50, &mut rng);
    world.prepare();
    let starts = circle_starts(&world, 64, 0.4, &mut rng);
    let run = |k: usize| {
        Simulator::new(world.clone(), Nomad200::default(), MotionParams::default(), starts[k % starts.len()], k as u64)
            .expect("simulator")
    };
    let mut k = 0;
    let mut sim = run(k);
    let mut restarts = 0u64;
    let mut steps = 0u64;
    c.bench_function("simulator_step_0.25s/50", |b| {
        b.iter(|| {
            steps += 1;
            let contact =
                sim.step(black_box(V_MPS), black_box(OMEGA_RADPS), 0.25).expect("step").bumper.iter().any(|&x| x);
            if contact || sim.in_contact() {
                k += 1;
                restarts += 1;
                sim = run(k);
            }
        })
    });
    println!("{steps} steps, {restarts} restarts after contact; last run: {:.1} m driven", sim.path_length_m());
}

criterion_group!(benches, bench_simulator);
criterion_main!(benches);
