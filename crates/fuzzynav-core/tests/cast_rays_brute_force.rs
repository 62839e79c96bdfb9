//! `World::cast_rays` against an independent brute force: every obstacle edge as a segment,
//! the ray–segment intersection solved directly, plus a point-in-polygon test for origins
//! inside, on random worlds of boxes and convex polygons.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fuzzynav_core::rng::Rng;
use fuzzynav_core::world::World;

/// Distance along the unit ray to the segment `a`–`b`, if they meet within `max_t`.
fn ray_segment(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2], max_t: f64) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let denom = d[0] * e[1] - d[1] * e[0];
    let w = [a[0] - o[0], a[1] - o[1]];
    if denom == 0.0 {
        // Parallel: a hit only if collinear; then the nearer end point ahead of the origin.
        if w[0] * d[1] - w[1] * d[0] != 0.0 {
            return None;
        }
        let (ta, tb) = (w[0] * d[0] + w[1] * d[1], (b[0] - o[0]) * d[0] + (b[1] - o[1]) * d[1]);
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        return (hi >= 0.0 && lo.max(0.0) <= max_t).then_some(lo.max(0.0));
    }
    let t = (w[0] * e[1] - w[1] * e[0]) / denom;
    let s = (w[0] * d[1] - w[1] * d[0]) / denom;
    (t >= 0.0 && t <= max_t && (0.0..=1.0).contains(&s)).then_some(t)
}

fn inside(p: [f64; 2], vertices: &[[f64; 2]]) -> bool {
    let n = vertices.len();
    (0..n).all(|i| {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

fn random_world(rng: &mut Rng, obstacles: usize) -> (World, Vec<Vec<[f64; 2]>>) {
    let mut world = World::new(20.0, 15.0).unwrap();
    for i in 0..obstacles {
        let (cx, cy) = (rng.uniform(0.0, 20.0), rng.uniform(0.0, 15.0));
        let r = rng.uniform(0.1, 1.5);
        let known = i % 3 != 0;
        if i % 2 == 0 {
            world.add_box(cx - r, cy - r / 2.0, cx + r, cy + r / 2.0, known).unwrap();
        } else {
            let k = 3 + (i % 5);
            let phase = rng.uniform(0.0, 1.0);
            let pts: Vec<[f64; 2]> = (0..k)
                .map(|j| {
                    let a = (j as f64 + phase) * std::f64::consts::TAU / k as f64;
                    [cx + r * a.cos(), cy + r * a.sin()]
                })
                .collect();
            world.add_polygon(&pts, known).unwrap();
        }
    }
    let polygons = world.obstacles().iter().map(|o| o.polygon.points().iter().map(|p| [p.x, p.y]).collect()).collect();
    (world, polygons)
}

#[test]
fn cast_rays_equals_ray_segment_brute_force() {
    let mut rng = Rng::new(11);
    let max_range_m = 8.0;
    for &obstacles in &[0usize, 5, 40, 150] {
        let (world, polygons) = random_world(&mut rng, obstacles);
        let known: Vec<bool> = world.obstacles().iter().map(|o| o.known).collect();
        let n = 3000;
        let origins: Vec<[f64; 2]> = (0..n).map(|_| [rng.uniform(-0.5, 20.5), rng.uniform(-0.5, 15.5)]).collect();
        let angles: Vec<f64> = (0..n).map(|_| rng.uniform(-4.0, 4.0)).collect();
        for known_only in [false, true] {
            let mut out = vec![0.0; n];
            world.cast_rays(&origins, &angles, max_range_m, known_only, &mut out).unwrap();
            for i in 0..n {
                let (o, d) = (origins[i], [angles[i].cos(), angles[i].sin()]);
                let mut expect = max_range_m;
                for (poly, &k) in polygons.iter().zip(&known) {
                    if known_only && !k {
                        continue;
                    }
                    if inside(o, poly) {
                        expect = 0.0;
                        break;
                    }
                    for j in 0..poly.len() {
                        if let Some(t) = ray_segment(o, d, poly[j], poly[(j + 1) % poly.len()], max_range_m) {
                            expect = expect.min(t);
                        }
                    }
                }
                assert!(
                    (out[i] - expect).abs() <= 1e-9,
                    "{obstacles} obstacles, known_only {known_only}, ray {i} from {o:?} at {} rad: {} vs brute force {}",
                    angles[i],
                    out[i],
                    expect
                );
            }
        }
    }
}
