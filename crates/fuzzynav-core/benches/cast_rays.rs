//! Criterion benchmarks of the ray-casting kernel and of a full Nomad 200 scan.
//!
//! Worlds: a 20 m × 20 m arena with 10, 50 or 200 random obstacles (boxes and convex
//! hexagons 0.2–1.2 m across), rays from random free points in random directions, 6.477 m
//! range (the sonar's). `cargo bench -p fuzzynav-core` prints ns per ray; rays/s = 1e9 / that.

#![allow(clippy::expect_used)]

mod common;

use common::{arena, free_points};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fuzzynav_core::nomad200::Nomad200;
use fuzzynav_core::rng::Rng;
use std::hint::black_box;

const RAYS: usize = 4096;

fn bench_cast_rays(c: &mut Criterion) {
    let mut group = c.benchmark_group("cast_rays");
    group.throughput(Throughput::Elements(RAYS as u64));
    for obstacles in [10, 50, 200] {
        let mut rng = Rng::new(obstacles as u64);
        let world = arena(obstacles, &mut rng);
        let origins = free_points(&world, RAYS, &mut rng);
        let angles: Vec<f64> = (0..RAYS).map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)).collect();
        let mut out = vec![0.0; RAYS];
        world.prepare();
        group.bench_with_input(BenchmarkId::from_parameter(obstacles), &obstacles, |b, _| {
            b.iter(|| world.cast_rays(black_box(&origins), black_box(&angles), 6.477, false, &mut out).expect("cast"))
        });
    }
    group.finish();
}

fn bench_scan(c: &mut Criterion) {
    let mut rng = Rng::new(200);
    let world = arena(200, &mut rng);
    let poses: Vec<[f64; 3]> = free_points(&world, 256, &mut rng)
        .into_iter()
        .map(|[x, y]| [x, y, rng.uniform(0.0, std::f64::consts::TAU)])
        .collect();
    let robot = Nomad200::default();
    world.prepare();
    let mut i = 0;
    c.bench_function("nomad200_read/200", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            robot.read(&world, black_box(poses[i]), &mut rng).expect("scan")
        })
    });
}

criterion_group!(benches, bench_cast_rays, bench_scan);
criterion_main!(benches);
