//! What the criterion benches share: the 20 m × 20 m arena of random boxes and hexagons,
//! drawn in the same order as `benches/bench_support.py`'s, so Rust and Python time the same
//! worlds.

#![allow(clippy::expect_used, dead_code)]

use fuzzynav_core::rng::Rng;
use fuzzynav_core::world::World;

/// The arena with `obstacles` random obstacles: boxes 0.2–1.2 m wide (aspect 0.3–1) and
/// convex hexagons of that diameter, alternating, centres uniform in [0.5, 19.5]².
pub fn arena(obstacles: usize, rng: &mut Rng) -> World {
    let mut world = World::new(20.0, 20.0).expect("arena");
    for i in 0..obstacles {
        let (cx, cy) = (rng.uniform(0.5, 19.5), rng.uniform(0.5, 19.5));
        let size = rng.uniform(0.2, 1.2);
        if i % 2 == 0 {
            let aspect = rng.uniform(0.3, 1.0);
            world.add_box(cx - size / 2.0, cy - aspect * size / 2.0, cx + size / 2.0, cy + aspect * size / 2.0, true)
        } else {
            let phase = rng.uniform(0.0, 1.0);
            let hexagon: Vec<[f64; 2]> = (0..6)
                .map(|k| {
                    let a = (k as f64 + phase) * std::f64::consts::TAU / 6.0;
                    [cx + size / 2.0 * a.cos(), cy + size / 2.0 * a.sin()]
                })
                .collect();
            world.add_polygon(&hexagon, true)
        }
        .expect("obstacle");
    }
    world
}

/// `n` points of the arena with no obstacle within 0.3 m (ray origins and poses).
pub fn free_points(world: &World, n: usize, rng: &mut Rng) -> Vec<[f64; 2]> {
    let mut points = Vec::with_capacity(n);
    while points.len() < n {
        let p = [rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0)];
        if !world.collides_disk(p, 0.3, false).expect("query") {
            points.push(p);
        }
    }
    points
}
