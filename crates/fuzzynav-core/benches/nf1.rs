//! Criterion benchmark of the NF1 wavefront on square grids of 100² to 2000² cells with about
//! 20 % of them covered by random rectangles (the same recipe as `benches/bench_nf1.py`).
//! `cargo bench -p fuzzynav-core --bench nf1` prints the time per grid and cells/s.

#![allow(clippy::expect_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use fuzzynav_core::nf1::nf1;
use fuzzynav_core::rng::Rng;
use std::hint::black_box;

/// A `side × side` grid with random rectangles (2–10 % of the side) until 20 % is covered,
/// and a free goal cell near its centre.
fn obstacle_grid(side: usize, rng: &mut Rng) -> (Vec<bool>, (usize, usize)) {
    let mut occupied = vec![false; side * side];
    let mut covered = 0;
    while covered * 5 < side * side {
        let w = rng.integer(side as i64 / 50 + 1, side as i64 / 10 + 2) as usize;
        let h = rng.integer(side as i64 / 50 + 1, side as i64 / 10 + 2) as usize;
        let r0 = rng.integer(0, (side - h.min(side - 1)) as i64) as usize;
        let c0 = rng.integer(0, (side - w.min(side - 1)) as i64) as usize;
        for r in r0..(r0 + h).min(side) {
            for cell in &mut occupied[r * side + c0..r * side + (c0 + w).min(side)] {
                covered += usize::from(!*cell);
                *cell = true;
            }
        }
    }
    let mut goal = (side / 2, side / 2);
    while occupied[goal.0 * side + goal.1] {
        goal.1 = (goal.1 + 1) % side;
    }
    (occupied, goal)
}

fn bench_nf1(c: &mut Criterion) {
    let mut group = c.benchmark_group("nf1");
    for side in [100usize, 500, 1000, 2000] {
        let mut rng = Rng::new(side as u64);
        let (occupied, goal) = obstacle_grid(side, &mut rng);
        group.throughput(Throughput::Elements((side * side) as u64));
        if side >= 1000 {
            group.sample_size(20);
        }
        group.bench_with_input(BenchmarkId::from_parameter(format!("{side}x{side}")), &occupied, |b, occ| {
            b.iter(|| nf1(black_box(occ), side, side, goal).expect("nf1"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_nf1);
criterion_main!(benches);
