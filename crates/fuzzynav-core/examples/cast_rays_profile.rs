//! A driver for instruction counts of the ray-casting kernel under callgrind, whose counts,
//! unlike wall-clock times, do not depend on what else the machine is running.
//!
//! `cargo build --release -p fuzzynav-core --example cast_rays_profile`, then
//! `valgrind --tool=callgrind target/release/examples/cast_rays_profile OBSTACLES REPEATS`:
//! the criterion bench's world with `OBSTACLES` obstacles and 4096 rays, cast `REPEATS` times
//! (plus a Nomad 200 scan per pose when `OBSTACLES` is `scan`). The difference of the totals
//! of two runs with different `REPEATS`, divided by the extra rays, is the kernel's cost a
//! ray, set-up excluded. The checksum printed keeps the work from being optimized away and
//! tells two builds' results apart.

#![allow(clippy::expect_used)]

#[path = "../benches/common/mod.rs"]
mod common;

use common::{arena, free_points};
use fuzzynav_core::nomad200::Nomad200;
use fuzzynav_core::rng::Rng;
use std::hint::black_box;

const RAYS: usize = 4096;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("200", String::as_str);
    let repeats: usize = args.get(2).map_or(Ok(10), |s| s.parse()).expect("REPEATS");
    let mut sum = 0.0_f64;
    let mut bits = 0u64;
    if what == "scan" {
        let mut rng = Rng::new(200);
        let world = arena(200, &mut rng);
        let poses: Vec<[f64; 3]> = free_points(&world, 256, &mut rng)
            .into_iter()
            .map(|[x, y]| [x, y, rng.uniform(0.0, std::f64::consts::TAU)])
            .collect();
        let robot = Nomad200::default();
        world.prepare();
        for _ in 0..repeats {
            for &pose in &poses {
                let r = robot.predict(&world, black_box(pose), false).expect("scan");
                for v in r.sonar_m.iter().chain(&r.ir_m) {
                    sum += v;
                    bits = bits.rotate_left(5) ^ v.to_bits();
                }
            }
        }
    } else {
        let obstacles: usize = what.parse().expect("OBSTACLES");
        let mut rng = Rng::new(obstacles as u64);
        let world = arena(obstacles, &mut rng);
        let origins = free_points(&world, RAYS, &mut rng);
        let angles: Vec<f64> = (0..RAYS).map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)).collect();
        let mut out = vec![0.0; RAYS];
        world.prepare();
        for _ in 0..repeats {
            world.cast_rays(black_box(&origins), black_box(&angles), 6.477, false, &mut out).expect("cast");
        }
        for v in &out {
            sum += v;
            bits = bits.rotate_left(5) ^ v.to_bits();
        }
    }
    println!("{what} x{repeats}: sum {sum:.17e}, hash {bits:016x}");
}
