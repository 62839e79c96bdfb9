//! Criterion benchmarks of the fuzzy engine on the peer-check controller of
//! `shared/reference/fuzzy/peer-check.fll` (5 inputs × 5 terms, 7 rules, 4 singleton outputs)
//! with the paper's fixed PT degree added as the rule `if PA is any then BH is PT with 0.5`:
//! one evaluation into caller buffers, and a 100,000-row batch, rows drawn from `Rng(4)`.
//! `cargo bench -p fuzzynav-core --bench fuzzy` prints ns per point and per batch.

#![allow(clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use fuzzynav_core::fll::from_fll;
use fuzzynav_core::fuzzy::Engine;
use fuzzynav_core::rng::Rng;
use std::hint::black_box;

/// `shared/` beside the repository, as the tests find it.
const PEER_CHECK: &str = "../../../shared/reference/fuzzy/peer-check.fll";
const ROWS: usize = 100_000;

/// The peer-check engine with the PT rule appended after its last rule.
fn engine() -> Engine {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(PEER_CHECK);
    let text = std::fs::read_to_string(&path).expect("shared/reference/fuzzy/peer-check.fll beside the repository");
    let mut lines: Vec<&str> = text.lines().collect();
    let last_rule = lines.iter().rposition(|l| l.trim_start().starts_with("rule:")).expect("rules");
    lines.insert(last_rule + 1, "  rule: if PA is any then BH is PT with 0.5");
    from_fll(&lines.join("\n")).expect("peer-check.fll")
}

fn bench(c: &mut Criterion) {
    let engine = engine();
    let (n_in, n_t, n_r) = (engine.n_inputs(), engine.n_terms(), engine.n_rules());
    let mut rng = Rng::new(4);
    let xs: Vec<f64> = (0..ROWS * n_in).map(|_| rng.uniform(0.0, 1.0)).collect();
    let (mut td, mut rs) = (vec![0.0; n_t], vec![0.0; n_r]);
    let mut row = 0;
    c.bench_function("fuzzy/evaluate_into one point", |b| {
        b.iter(|| {
            row = (row + 1) % ROWS;
            black_box(engine.evaluate_into(&xs[row * n_in..(row + 1) * n_in], &mut td, &mut rs).expect("point"))
        })
    });
    let (mut btd, mut brs, mut bd) = (vec![0.0; ROWS * n_t], vec![0.0; ROWS * n_r], vec![0; ROWS]);
    let mut group = c.benchmark_group("fuzzy");
    group.throughput(Throughput::Elements(ROWS as u64));
    group.bench_function("evaluate_batch 100k rows", |b| {
        b.iter(|| engine.evaluate_batch(black_box(&xs), &mut btd, &mut brs, &mut bd).expect("batch"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
