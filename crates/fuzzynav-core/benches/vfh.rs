//! Criterion benchmarks of the VFH's per-cycle kernels: the HIMM update from a full scan
//! (16 sonar + 16 IR readings), the steering decision (histogram, smoothing, valleys), and the
//! two together, which is behavior OA's cost per control cycle.
//!
//! World: the 20 m × 20 m arena of `cast_rays.rs` with 50 random obstacles; the robot drives
//! a trajectory through free space (straight legs between random free points, 0.05 m apart,
//! i.e. 0.5 m/s at 10 Hz), reading noisy scans; a 200 × 200 certainty grid of 0.1 m cells is
//! warmed up over the whole trajectory first so the timed cycles see a lived-in grid.
//! `cargo bench -p fuzzynav-core --bench vfh` prints µs per call.

#![allow(clippy::expect_used)]

mod common;

use common::arena;
use criterion::{criterion_group, criterion_main, Criterion};
use fuzzynav_core::nomad200::{Nomad200, Pose, Scan};
use fuzzynav_core::rng::Rng;
use fuzzynav_core::vfh::{Vfh, VfhParams};
use fuzzynav_core::world::World;
use std::hint::black_box;

/// Poses every 0.05 m along straight legs between random points, heading along the leg,
/// keeping only those with 0.3 m of clearance.
fn trajectory(world: &World, legs: usize, rng: &mut Rng) -> Vec<Pose> {
    let mut poses = Vec::new();
    let mut from = [10.0, 10.0];
    for _ in 0..legs {
        let to = [rng.uniform(1.0, 19.0), rng.uniform(1.0, 19.0)];
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        let steps = ((dx * dx + dy * dy).sqrt() / 0.05) as usize;
        let theta = dy.atan2(dx);
        for k in 0..steps {
            let t = k as f64 / steps as f64;
            let p = [from[0] + t * dx, from[1] + t * dy];
            if !world.collides_disk(p, 0.3, false).expect("query") {
                poses.push([p[0], p[1], theta]);
            }
        }
        from = to;
    }
    poses
}

fn bench_vfh(c: &mut Criterion) {
    let mut rng = Rng::new(50);
    let world = arena(50, &mut rng);
    let poses = trajectory(&world, 12, &mut rng);
    let robot = Nomad200::default();
    let scans: Vec<Scan> = poses.iter().map(|&p| robot.read(&world, p, &mut rng).expect("scan")).collect();
    let vfh = Vfh::new(200, 200, 0.1, [0.0, 0.0], &robot, VfhParams::default()).expect("vfh");
    let mut grid = vec![0u8; 200 * 200];
    for (p, s) in poses.iter().zip(&scans) {
        vfh.update(&mut grid, *p, &s.sonar_m, Some(&s.ir_m)).expect("update");
    }
    let target = |p: &Pose| [p[0] + 3.0 * p[2].cos(), p[1] + 3.0 * p[2].sin()];

    let mut group = c.benchmark_group("vfh");
    let mut i = 0;
    group.bench_function("update_16_sonar_16_ir", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            let s = &scans[i];
            vfh.update(black_box(&mut grid), poses[i], &s.sonar_m, Some(&s.ir_m)).expect("update")
        })
    });
    group.bench_function("steer", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            vfh.steer(black_box(&grid), poses[i], target(&poses[i])).expect("steer")
        })
    });
    group.bench_function("cycle_update_and_steer", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            let s = &scans[i];
            vfh.update(black_box(&mut grid), poses[i], &s.sonar_m, Some(&s.ir_m)).expect("update");
            vfh.steer(black_box(&grid), poses[i], target(&poses[i])).expect("steer")
        })
    });
    group.finish();
    let nonzero = grid.iter().filter(|&&c| c > 0).count();
    println!("trajectory: {} poses; certainty grid: {nonzero} cells > 0 of {}", poses.len(), grid.len());
}

criterion_group!(benches, bench_vfh);
criterion_main!(benches);
