//! Criterion benchmark of behavior LO: one localization (16 sonar + 16 IR readings, default
//! parameters) in the acceptance room of `src/localization.rs`'s tests: 10 m × 8 m, four known
//! boxes, rasterized at 0.1 m. Each call starts from a belief 0.4 m and 8° off the truth, with
//! a noisy scan; 200 such (belief, scan) pairs are cycled. Also the same search without the
//! ray-cast check (`raycast_refine = false`), to show what the check costs.
//! `cargo bench -p fuzzynav-core --bench localization` prints µs per call.

#![allow(clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use fuzzynav_core::localization::{Localizer, LocalizerParams};
use fuzzynav_core::nomad200::{Nomad200, Pose, Scan};
use fuzzynav_core::rng::Rng;
use fuzzynav_core::world::World;
use std::f64::consts::{PI, TAU};
use std::hint::black_box;

fn room() -> World {
    let mut w = World::new(10.0, 8.0).expect("room");
    for [x0, y0, x1, y1] in [[2.0, 2.0, 3.0, 2.6], [6.5, 1.0, 7.2, 2.5], [4.0, 5.5, 5.5, 6.0], [8.0, 5.0, 8.6, 7.0]] {
        w.add_box(x0, y0, x1, y1, true).expect("box");
    }
    w
}

fn cases(world: &World, robot: &Nomad200, n: u64) -> Vec<(Pose, Scan)> {
    (0..n)
        .map(|seed| {
            let mut rng = Rng::new(seed);
            let truth = loop {
                let p = [rng.uniform(0.8, 9.2), rng.uniform(0.8, 7.2), rng.uniform(-PI, PI)];
                if !world.collides_disk([p[0], p[1]], robot.body_radius_m + 0.05, false).expect("query") {
                    break p;
                }
            };
            let dir = rng.uniform(0.0, TAU);
            let sign = if rng.uniform01() < 0.5 { -1.0 } else { 1.0 };
            let belief = [truth[0] + 0.4 * dir.cos(), truth[1] + 0.4 * dir.sin(), truth[2] + sign * 8f64.to_radians()];
            (belief, robot.read(world, truth, &mut rng).expect("scan"))
        })
        .collect()
}

fn bench_localization(c: &mut Criterion) {
    let world = room();
    let robot = Nomad200::default();
    let grid = world.rasterize(0.1, true).expect("grid");
    let cases = cases(&world, &robot, 200);
    let full = Localizer::new(&grid, &robot, LocalizerParams::default()).expect("localizer");
    let field_only =
        Localizer::new(&grid, &robot, LocalizerParams { raycast_refine: false, ..LocalizerParams::default() })
            .expect("localizer");
    let mut group = c.benchmark_group("localization");
    for (name, loc) in [("localize_default", &full), ("localize_field_only", &field_only)] {
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % cases.len();
                let (belief, scan) = &cases[i];
                loc.localize(black_box(*belief), &scan.sonar_m, &scan.ir_m).expect("localize")
            })
        });
    }
    group.finish();
    let l = full.localize(cases[0].0, &cases[0].1.sonar_m, &cases[0].1.ir_m).expect("localize");
    println!("poses scored per call (case 0): {}", l.candidates);
    group_construct(c, &grid, &robot);
}

fn group_construct(c: &mut Criterion, grid: &fuzzynav_core::grid_map::GridMap, robot: &Nomad200) {
    c.bench_function("localization/new_100x80_grid", |b| {
        b.iter(|| Localizer::new(black_box(grid), robot, LocalizerParams::default()).expect("localizer"))
    });
}

criterion_group!(benches, bench_localization);
criterion_main!(benches);
