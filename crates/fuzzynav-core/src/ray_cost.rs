//! The ray-cast cost of a pose for behavior LO: how badly the noise-free sensor model at that
//! pose explains one scan, computed with as few rays as decide it.
//!
//! The cost is the localizer's (see [`crate::localization`]): per sensor
//! `min((r − r̂)², τ²) / (σ² + σ_map²)`, `r` the reading and `r̂` what [`Nomad200::predict`]
//! reads on the map at the pose, summed over the sonars, then the IR sensors, and the two sums
//! added. [`ScanCost::cost_below`] gives that very number, bit for bit, but casts fewer rays:
//!
//! - A term saturates at `τ²` as soon as `r̂` is farther than `τ` from `r`. So a sensor's rays
//!   are cast one after another, each only as far as the nearest hit so far and never farther
//!   than just beyond `r + τ` (nothing within that: the term is saturated, wherever the hit
//!   lies), and its remaining rays are skipped once a hit lies short of `r − τ` (the nearest
//!   hit can only come nearer). `UNDECIDED` puts these cut-offs a relative 1e-9 beyond `τ`,
//!   where rounding cannot bring the difference back within `τ`, and a saturated term is the
//!   same number whatever `r̂` is.
//! - The caller only asks whether the cost is below a limit (the best so far of a search).
//!   The terms are non-negative, so each partial sum bounds the total from below (rounding is
//!   monotone: adding a non-negative number never lowers a float); the IR sensors go first
//!   (short rays, large weights), then the sonars in order, and the pose is dropped as soon as
//!   `partial sonar sum + IR sum` reaches the limit.
//!
//! - A search scores hundreds of poses near one centre ([`ScanCost::near`]): each sensor's
//!   rays from there stay in a wedge a little wider than its cone and no longer than the
//!   farthest it is cast, which holds a few of the map's obstacles. So each sensor gets a
//!   [`RayGrid`] of just those, and a ray tests them instead of every obstacle.
//!
//! Exactness rests on two properties of the ray casting ([`crate::ray_grid`]'s "cells only
//! prune; the distance is the exact clip against the obstacle's edges"): casting up to a
//! bound reads `min(nearest hit, bound)`, the hit's distance not depending on the bound (the
//! sensor model itself relies on it: its cone rays are cast up to the axis ray's range); and
//! a hit's distance depends on the ray and the obstacle alone, so a grid of fewer obstacles
//! reads the same wherever none of the others is hit. The tests compare every cost with
//! [`Nomad200::predict_ranges`]'s on the whole world.

use crate::error::{finite, Result};
use crate::geometry::Vec2;
use crate::nomad200::{ray_offsets, Nomad200, Pose};
use crate::ray_grid::RayGrid;
use crate::world::World;
use std::f64::consts::{PI, TAU};

/// How far beyond `τ`, relative to the ranges involved, a predicted range must lie for its term
/// to count as saturated without casting on: far above the rounding of `r ± τ` (≈ 1e-16).
const UNDECIDED: f64 = 1e-9;

/// Slack of the wedges' bounds (metres, radians), far above the rounding of the ray geometry.
const WEDGE_SLACK: f64 = 1e-6;

/// One ring of sensors, as [`Nomad200`]'s scan sees it.
#[derive(Clone, Debug)]
pub(crate) struct Ring {
    /// (sin, cos) of each sensor's mount bearing, `TAU·i/n`.
    mounts: Vec<(f64, f64)>,
    /// Each ray's offset from the sensor's axis and its (sin, cos).
    offsets: Vec<(f64, (f64, f64))>,
    /// Readings at or below `lo` read `lo`, at or above `hi` read `hi`.
    lo: f64,
    hi: f64,
    /// The largest offset of a ray from its sensor's axis, radians.
    half_cone_rad: f64,
    /// Each sensor's mount bearing, radians.
    bearings_rad: Vec<f64>,
}

impl Ring {
    fn new(count: usize, cone_rad: f64, rays: usize, lo: f64, hi: f64) -> Self {
        Ring {
            mounts: (0..count).map(|i| (TAU * i as f64 / count as f64).sin_cos()).collect(),
            offsets: ray_offsets(cone_rad, rays).map(|off| (off, off.sin_cos())).collect(),
            lo,
            hi,
            half_cone_rad: ray_offsets(cone_rad, rays).fold(0.0, |a, off| a.max(off.abs())),
            bearings_rad: (0..count).map(|i| TAU * i as f64 / count as f64).collect(),
        }
    }
}

/// The robot's two rings and the cost's constants, built once per localizer.
#[derive(Clone, Debug)]
pub(crate) struct RayModel {
    sonar: Ring,
    ir: Ring,
    ring_radius_m: f64,
    sonar_noise_m: f64,
    sonar_noise_per_m: f64,
    ir_noise_m: f64,
    /// τ, and τ² as the cost computes it.
    tau_m: f64,
    tau2: f64,
    /// The map's share of a reading's variance, m².
    map_sigma2: f64,
}

/// One sensor's reading and what its term needs.
#[derive(Clone, Copy, Debug)]
struct Term {
    reading_m: f64,
    /// σ² + σ_map² of the reading.
    denominator: f64,
    /// Rays are cast no farther than this: beyond it the term is saturated.
    upper_m: f64,
    /// A predicted range short of this saturates the term.
    lower_m: f64,
}

/// Where a search's poses lie: within `radius_m` of `centre`'s position and `heading_rad` of
/// its heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Envelope {
    pub(crate) centre: Pose,
    pub(crate) radius_m: f64,
    pub(crate) heading_rad: f64,
}

impl Envelope {
    fn contains(&self, pose: Pose) -> bool {
        (pose[0] - self.centre[0]).hypot(pose[1] - self.centre[1]) <= self.radius_m
            && (pose[2] - self.centre[2]).abs() <= self.heading_rad
    }
}

/// Per sensor (IR, then sonar), the obstacles its rays can reach from poses in `envelope`.
#[derive(Clone, Debug)]
struct Local {
    envelope: Envelope,
    ir: Vec<Wedge>,
    sonar: Vec<Wedge>,
}

/// One sensor's obstacles, and its term when there are none: then every ray reads its bound
/// whatever the pose, and the term is the same number everywhere in the envelope.
#[derive(Clone, Debug)]
struct Wedge {
    grid: RayGrid,
    fixed: Option<f64>,
}

/// One scan, ready to be scored at many poses.
#[derive(Clone, Debug)]
pub(crate) struct ScanCost<'a> {
    model: &'a RayModel,
    sonar: Vec<Term>,
    ir: Vec<Term>,
    local: Option<Local>,
}

/// Whether a ray from within `radius_m` of `apex`, at a direction within `half_rad` of
/// `dir_rad` and no longer than `reach_m`, can touch the box `[lo, hi]`: whether the box grown
/// by `radius_m` meets that sector around `apex` (never false when it does).
fn may_reach(lo: Vec2, hi: Vec2, apex: Vec2, radius_m: f64, dir_rad: f64, half_rad: f64, reach_m: f64) -> bool {
    let (lo, hi) = ([lo[0] - radius_m, lo[1] - radius_m], [hi[0] + radius_m, hi[1] + radius_m]);
    let dx = (lo[0] - apex[0]).max(apex[0] - hi[0]).max(0.0);
    let dy = (lo[1] - apex[1]).max(apex[1] - hi[1]).max(0.0);
    if dx.hypot(dy) > reach_m {
        return false;
    }
    if dx == 0.0 && dy == 0.0 {
        return true;
    }
    // The apex is outside: the box spans less than half a turn as seen from it, between the
    // directions of two of its corners. Angles relative to its centre's direction, in (−π, π).
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let mid = (0.5 * (lo[1] + hi[1]) - apex[1]).atan2(0.5 * (lo[0] + hi[0]) - apex[0]);
    let (mut first, mut last) = (0.0f64, 0.0f64);
    for [x, y] in [[lo[0], lo[1]], [hi[0], lo[1]], [lo[0], hi[1]], [hi[0], hi[1]]] {
        let a = wrap((y - apex[1]).atan2(x - apex[0]) - mid);
        first = first.min(a);
        last = last.max(a);
    }
    wrap(mid + 0.5 * (first + last) - dir_rad).abs() <= 0.5 * (last - first) + half_rad
}

/// Where one sensor's rays are cast: the world's known obstacles, or the grid of those of them
/// the sensor can reach.
struct Caster<'a> {
    world: &'a World,
    grid: Option<&'a RayGrid>,
}

impl Caster<'_> {
    #[inline]
    fn cast(&self, origin: Vec2, dir: Vec2, max_m: f64) -> f64 {
        match self.grid {
            Some(g) => g.cast_ray(origin, dir, max_m).map_or(max_m, |(_, t)| t),
            None => self.world.cast_ray_unchecked(origin, dir, max_m, true),
        }
    }
}

/// `(s, c)` of an angle rotated by the angle whose (sin, cos) is `(sb, cb)`; the sensor
/// model's own formula, so the directions are the same to the bit.
#[inline]
fn rotate((s, c): (f64, f64), (sb, cb): (f64, f64)) -> (f64, f64) {
    (s * cb + c * sb, c * cb - s * sb)
}

impl RayModel {
    /// The model of `robot`'s rings, for the truncation `tau_m` and the map variance
    /// `map_sigma2` (m²).
    pub(crate) fn new(robot: &Nomad200, tau_m: f64, map_sigma2: f64) -> Self {
        RayModel {
            sonar: Ring::new(
                robot.sonar_count,
                robot.sonar_cone_rad,
                robot.sonar_rays,
                robot.sonar_min_range_m,
                robot.sonar_max_range_m,
            ),
            ir: Ring::new(robot.ir_count, robot.ir_beam_rad, robot.ir_rays, 0.0, robot.ir_max_range_m),
            ring_radius_m: robot.sensor_ring_radius_m,
            sonar_noise_m: robot.sonar_noise_m,
            sonar_noise_per_m: robot.sonar_noise_per_m,
            ir_noise_m: robot.ir_noise_m,
            tau_m,
            tau2: tau_m * tau_m,
            map_sigma2,
        }
    }

    /// The scan to score; `sonar_m` and `ir_m` must hold one reading per sensor.
    pub(crate) fn scan<'a>(&'a self, sonar_m: &[f64], ir_m: &[f64]) -> ScanCost<'a> {
        let term = |r: f64, sigma: f64, ring: &Ring| {
            let margin = UNDECIDED * (1.0 + r.abs() + self.tau_m);
            Term {
                reading_m: r,
                denominator: sigma * sigma + self.map_sigma2,
                upper_m: (r + self.tau_m + margin).min(ring.hi),
                lower_m: r - self.tau_m - margin,
            }
        };
        ScanCost {
            model: self,
            sonar: sonar_m
                .iter()
                .map(|&r| term(r, self.sonar_noise_m + self.sonar_noise_per_m * r, &self.sonar))
                .collect(),
            ir: ir_m.iter().map(|&r| term(r, self.ir_noise_m, &self.ir)).collect(),
            local: None,
        }
    }
}

impl ScanCost<'_> {
    /// The same costs, faster at poses in `envelope` (elsewhere unchanged): each sensor's rays
    /// then test only the obstacles of `world` they can reach from there.
    pub(crate) fn near(&self, world: &World, envelope: Envelope) -> Self {
        let m = self.model;
        let boxes: Vec<(usize, Vec2, Vec2)> = world
            .obstacles()
            .iter()
            .enumerate()
            .filter(|(_, o)| o.known)
            .map(|(i, o)| {
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for p in o.polygon.points() {
                    lo = [lo[0].min(p.x), lo[1].min(p.y)];
                    hi = [hi[0].max(p.x), hi[1].max(p.y)];
                }
                (i, lo, hi)
            })
            .collect();
        let apex = [envelope.centre[0], envelope.centre[1]];
        let radius_m = envelope.radius_m + m.ring_radius_m + WEDGE_SLACK;
        let heading = envelope.centre[2].sin_cos();
        let grids = |ring: &Ring, terms: &[Term]| -> Vec<Wedge> {
            ring.bearings_rad
                .iter()
                .zip(ring.mounts.iter().zip(terms))
                .map(|(&bearing, (&mount, t))| {
                    let (dir, half) = (envelope.centre[2] + bearing, envelope.heading_rad + ring.half_cone_rad);
                    let reach = t.upper_m + WEDGE_SLACK * (1.0 + t.upper_m);
                    let grid = RayGrid::build(
                        boxes
                            .iter()
                            .filter(|(_, lo, hi)| may_reach(*lo, *hi, apex, radius_m, dir, half + WEDGE_SLACK, reach))
                            .map(|&(i, _, _)| (i, &world.obstacles()[i].polygon)),
                    );
                    let fixed = grid.is_empty().then(|| {
                        self.term(&Caster { world, grid: Some(&grid) }, envelope.centre, heading, mount, ring, t)
                    });
                    Wedge { grid, fixed }
                })
                .collect()
        };
        let (ir, sonar) = (grids(&m.ir, &self.ir), grids(&m.sonar, &self.sonar));
        ScanCost {
            model: m,
            sonar: self.sonar.clone(),
            ir: self.ir.clone(),
            local: Some(Local { envelope, ir, sonar }),
        }
    }

    /// The ray-cast cost of `pose` on `world` if it is below `limit`, else `None` (pass
    /// infinity for the cost itself). Refused like [`Nomad200::predict`]: a non-finite pose.
    pub(crate) fn cost_below(&self, world: &World, pose: Pose, limit: f64) -> Result<Option<f64>> {
        finite("pose.x", pose[0])?;
        finite("pose.y", pose[1])?;
        finite("pose.theta", pose[2])?;
        let m = self.model;
        let heading = pose[2].sin_cos();
        let local = self.local.as_ref().filter(|l| l.envelope.contains(pose));
        let (ir_grids, sonar_grids) = match local {
            Some(l) => (Some(&l.ir[..]), Some(&l.sonar[..])),
            None => (None, None),
        };
        // The empty sum of `Iterator::sum`, which the cost's sums start from.
        let zero: f64 = std::iter::empty::<f64>().sum();
        let mut ir = zero;
        for (i, (&mount, term)) in m.ir.mounts.iter().zip(&self.ir).enumerate() {
            ir += match ir_grids.map(|g| &g[i]) {
                Some(Wedge { fixed: Some(t), .. }) => *t,
                wedge => self.term(&Caster { world, grid: wedge.map(|w| &w.grid) }, pose, heading, mount, &m.ir, term),
            };
            if ir >= limit {
                return Ok(None);
            }
        }
        let mut sonar = zero;
        for (i, (&mount, term)) in m.sonar.mounts.iter().zip(&self.sonar).enumerate() {
            sonar += match sonar_grids.map(|g| &g[i]) {
                Some(Wedge { fixed: Some(t), .. }) => *t,
                wedge => {
                    self.term(&Caster { world, grid: wedge.map(|w| &w.grid) }, pose, heading, mount, &m.sonar, term)
                }
            };
            if sonar + ir >= limit {
                return Ok(None);
            }
        }
        Ok(Some(sonar + ir))
    }

    /// One sensor's term at `pose` (whose heading's (sin, cos) is `heading`).
    #[inline]
    fn term(&self, caster: &Caster, pose: Pose, heading: (f64, f64), mount: (f64, f64), ring: &Ring, t: &Term) -> f64 {
        let m = self.model;
        let axis = rotate(heading, mount);
        let origin = [pose[0] + m.ring_radius_m * axis.1, pose[1] + m.ring_radius_m * axis.0];
        // What the sensor model reads from a nearest hit (the noise it adds is +0).
        let read = |near: f64| if near >= ring.hi { ring.hi } else { (near + 0.0).clamp(ring.lo, ring.hi) };
        let mut near = t.upper_m;
        for &(off, turn) in &ring.offsets {
            let (s, c) = if off == 0.0 { axis } else { rotate(axis, turn) };
            near = near.min(caster.cast(origin, [c, s], near));
            if read(near) < t.lower_m {
                break;
            }
        }
        (t.reading_m - read(near)).powi(2).min(m.tau2) / t.denominator
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The cost as the localizer first computed it: one full prediction per pose.
    fn reference(robot: &Nomad200, world: &World, model: &RayModel, pose: Pose, sonar_m: &[f64], ir_m: &[f64]) -> f64 {
        let predicted = robot.predict_ranges(world, pose, true).unwrap();
        let term = |r: f64, p: f64, sigma: f64| (r - p).powi(2).min(model.tau2) / (sigma * sigma + model.map_sigma2);
        let sonar: f64 = sonar_m
            .iter()
            .zip(&predicted.sonar_m)
            .map(|(&r, &p)| term(r, p, robot.sonar_noise_m + robot.sonar_noise_per_m * r))
            .sum();
        let ir: f64 = ir_m.iter().zip(&predicted.ir_m).map(|(&r, &p)| term(r, p, robot.ir_noise_m)).sum();
        sonar + ir
    }

    fn cluttered(rng: &mut Rng, boxes: usize) -> World {
        let mut w = World::new(12.0, 9.0).unwrap();
        for _ in 0..boxes {
            let (x, y) = (rng.uniform(0.0, 11.5), rng.uniform(0.0, 8.5));
            w.add_box(x, y, x + rng.uniform(0.1, 0.8), y + rng.uniform(0.1, 0.8), true).unwrap();
        }
        w
    }

    #[test]
    fn costs_equal_full_predictions_bit_for_bit() {
        let mut rng = Rng::new(11);
        // 20 boxes and the walls: rays test every box; 60: they walk the grid.
        for boxes in [20, 60] {
            check_against_predictions(&cluttered(&mut rng, boxes), &mut rng);
        }
    }

    fn check_against_predictions(world: &World, rng: &mut Rng) {
        let robots = [
            Nomad200::default(),
            Nomad200 { sonar_rays: 4, ir_rays: 1, ..Nomad200::default() },
            Nomad200 { sonar_count: 8, ir_count: 12, ..Nomad200::default() },
        ];
        for robot in robots {
            for tau in [0.2, 0.05, 1.0] {
                let model = RayModel::new(&robot, tau, 0.000625);
                for _ in 0..60 {
                    let truth = [rng.uniform(0.5, 11.5), rng.uniform(0.5, 8.5), rng.uniform(-4.0, 4.0)];
                    // Readings at a nearby pose (real scans, noise and all), or anything in span.
                    let (sonar_m, ir_m) = if rng.uniform01() < 0.7 {
                        let s = robot.read(world, truth, rng).unwrap();
                        (s.sonar_m, s.ir_m)
                    } else {
                        (
                            (0..robot.sonar_count).map(|_| rng.uniform(0.0, robot.sonar_max_range_m)).collect(),
                            (0..robot.ir_count).map(|_| rng.uniform(0.0, robot.ir_max_range_m)).collect(),
                        )
                    };
                    let plain = model.scan(&sonar_m, &ir_m);
                    let envelope = Envelope { centre: truth, radius_m: 0.15, heading_rad: 8f64.to_radians() };
                    let near = plain.near(world, envelope);
                    for n in 0..12 {
                        // Poses inside the envelope, on its rim, and (one in four) beyond it.
                        let (r, a) = (0.15 * [rng.uniform01().sqrt(), 1.0, 1.3][n % 3], rng.uniform(0.0, TAU));
                        let dth = 8f64.to_radians() * [rng.uniform(-1.0, 1.0), 1.0, -1.0, 1.2][n % 4];
                        let pose = [truth[0] + r * a.cos(), truth[1] + r * a.sin(), truth[2] + dth];
                        let want = reference(&robot, world, &model, pose, &sonar_m, &ir_m);
                        for scan in [&plain, &near] {
                            let got = scan.cost_below(world, pose, f64::INFINITY).unwrap().unwrap();
                            assert_eq!(got.to_bits(), want.to_bits(), "{pose:?}: {got} vs {want}");
                            // Below a limit: the same cost exactly when it is below, else None.
                            for limit in [want, want * 1.5, want * 0.5, want + 1e-9, 0.0] {
                                let below = scan.cost_below(world, pose, limit).unwrap();
                                let expected = (want < limit).then_some(want.to_bits());
                                assert_eq!(below.map(f64::to_bits), expected, "{limit}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// Whether the segment `o + t·d`, `t ∈ [0, len]`, meets the box `[lo, hi]` (slab test).
    fn segment_meets(lo: Vec2, hi: Vec2, o: Vec2, d: Vec2, len: f64) -> bool {
        let (mut t0, mut t1) = (0.0f64, len);
        for k in 0..2 {
            if d[k] == 0.0 {
                if o[k] < lo[k] || o[k] > hi[k] {
                    return false;
                }
            } else {
                let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        t0 <= t1
    }

    #[test]
    fn the_wedge_keeps_every_box_a_ray_can_reach() {
        let mut rng = Rng::new(5);
        let (mut kept, mut dropped) = (0, 0);
        for _ in 0..3000 {
            let apex = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
            let (radius, dir, half, reach) =
                (rng.uniform(0.0, 0.5), rng.uniform(-7.0, 7.0), rng.uniform(0.0, 0.6), rng.uniform(0.1, 7.0));
            let (x, y) = (rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
            let (lo, hi) = ([x, y], [x + rng.uniform(0.0, 1.0), y + rng.uniform(0.0, 1.0)]);
            let claimed = may_reach(lo, hi, apex, radius, dir, half, reach);
            kept += claimed as usize;
            dropped += !claimed as usize;
            if claimed {
                continue;
            }
            // Rays from the rim and inside of the disk, at the wedge's edges and inside it.
            for _ in 0..300 {
                let (r, a) = (radius * [1.0, rng.uniform01()][rng.uniform01().round() as usize], rng.uniform(0.0, TAU));
                let o = [apex[0] + r * a.cos(), apex[1] + r * a.sin()];
                let phi = dir + half * [1.0, -1.0, rng.uniform(-1.0, 1.0)][(rng.uniform01() * 2.99) as usize];
                let meets = segment_meets(lo, hi, o, [phi.cos(), phi.sin()], reach);
                assert!(!meets, "apex {apex:?} r {radius} dir {dir} half {half} reach {reach}: box {lo:?} {hi:?}");
            }
        }
        // And it does drop boxes (a test that could not fail otherwise).
        assert!(dropped > 1000 && kept > 200, "kept {kept}, dropped {dropped}");
    }

    #[test]
    fn a_non_finite_pose_is_refused() {
        let robot = Nomad200::default();
        let model = RayModel::new(&robot, 0.2, 0.000625);
        let scan = model.scan(&[1.0; 16], &[0.5; 16]);
        let e = scan.cost_below(&World::new(5.0, 5.0).unwrap(), [1.0, f64::INFINITY, 0.0], 1.0).unwrap_err();
        assert!(e.to_string().starts_with("pose.y = inf"), "{e}");
    }
}
