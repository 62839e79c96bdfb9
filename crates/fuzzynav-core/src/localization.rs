//! Behavior LO: localization by matching the current readings to the known map (SPEC §7).
//!
//! The readings become a local model: each reading with a hit is the set of points at its
//! range on the rays the sensor model casts for that sensor (a sonar's 5 rays over its 25°
//! cone, an IR's 3 over ±5°), since a sonar cannot say where in its cone the echo came from.
//! A candidate pose is scored against a likelihood field, the distance from a point to the
//! nearest obstacle boundary of the known grid, computed once (an exact Euclidean distance
//! transform) when the [`Localizer`] is built:
//!
//! - a reading's residual `d` is the smallest distance over its points (the arc point that
//!   best explains it); its cost is `w·min(d², τ²)`, a truncated quadratic weighted by
//!   `w = 1/(σ² + (cell_m/4)²)` (σ the sensor's noise at that range), so a reading from an
//!   obstacle that is not in the map costs at most `w·τ²` (τ = `robust_cutoff_m`, 0.2 m)
//!   however far it lands, and cannot drag the estimate;
//! - a reading at the sensor's maximum range carries no hit and is ignored by the field; a
//!   sonar reading at or below its minimum range is saturated and ignored too.
//!
//! The search (SPEC §7's proposal): every pose of a grid around the believed pose (±0.5 m in
//! steps of 0.1 m, ±10° in steps of 2°: 1331 poses), the best `keep_count` (50) of them
//! clustered (a candidate joins the first cluster whose seed, its best member, lies within
//! 0.15 m and 5°; else it seeds a new one), each cluster's mean taken (circular mean for
//! theta). The arc model only says *some* ray hit at that range, not that the others saw
//! nothing nearer, so it pins the heading poorly (a wall inside a 25° cone reads the same
//! over ±10° of rotation). So, with `raycast_refine` (the default), the exact sensor model
//! decides: the means of the largest clusters (up to 6, of at least 2 members; the largest
//! always) are scored by the ray-cast cost, per sensor `w·min((r − r̂)², τ²)` with `r̂` the
//! noise-free reading [`Nomad200::predict`] gives on the map's geometry (max-range readings
//! included: a predicted hit where the sensor saw nothing costs like any other miss), and
//! the best is the hypothesis. Its mean is refined by `refine_levels` (2) finer likelihood
//! grids (each ± the previous step in quarter steps; its best pose is the next centre), then
//! by the ray cast: the best of a small grid (±0.06 m in 0.03 m, ±6° in 1.5°), then a
//! pattern search down to 4 mm. Nothing is random; equal costs keep the grid order.
//!
//! A localization is *not found*, and the believed pose is returned unchanged, when fewer than
//! `min_hits` readings carry a hit; when the *margin* (how much more a distinct hypothesis,
//! farther than twice the cluster radii, costs than the chosen one; ray-cast costs of the
//! cluster means, or with `raycast_refine` off the field's costs of the best coarse poses)
//! is below `min_margin` (3; a corridor gives 0); or when fewer than `min_inlier_fraction`
//! (0.35) of the hits lie within τ of the map at the result (`quality`).
//!
//! The distance field lives on the grid's cell *corners*: a corner's value is its distance to
//! the nearest corner shared by an occupied and a free cell (the obstacle boundary), and a
//! point's distance is the bilinear interpolation of its cell's four corners, which is exact
//! for a point in front of an axis-aligned wall. With `outside_is_occupied` (the default: a
//! World's walls lie just outside its rasterized grid) the cells beyond the grid count as
//! occupied; a point beyond the grid adds its distance to the grid.

use crate::error::{finite, positive, show, Error, Result};
use crate::grid_map::{GridMap, OCCUPIED};
use crate::nomad200::{ray_offsets, Nomad200, Pose};
use crate::ray_cost::{Envelope, RayModel, ScanCost};
use crate::world::World;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashSet};
use std::f64::consts::TAU;

/// The search and decision parameters; `Default` gives the documented values.
#[derive(Clone, Debug, PartialEq)]
pub struct LocalizerParams {
    /// Half-width of the position search around the believed pose, metres (0.5).
    pub search_xy_m: f64,
    /// Half-width of the heading search, radians (10°).
    pub search_theta_rad: f64,
    /// Position step of the coarse grid, metres (0.1).
    pub step_xy_m: f64,
    /// Heading step of the coarse grid, radians (2°).
    pub step_theta_rad: f64,
    /// Best coarse candidates kept for clustering (50).
    pub keep_count: usize,
    /// Position radius of a cluster around its seed, metres (0.15).
    pub cluster_xy_m: f64,
    /// Heading radius of a cluster around its seed, radians (5°).
    pub cluster_theta_rad: f64,
    /// Finer grids searched around the cluster mean (2); 0 takes the mean as it is.
    pub refine_levels: usize,
    /// τ of the truncated quadratic cost `min(d², τ²)`, metres (0.2); also the inlier radius.
    pub robust_cutoff_m: f64,
    /// Fewest readings with a hit for a localization (6).
    pub min_hits: usize,
    /// Smallest margin: how much higher (weighted cost, ≈ χ²) the best coarse candidate of
    /// another hypothesis must score than the chosen cluster's best (3).
    pub min_margin: f64,
    /// Smallest share of the hits within τ of the map at the result (0.5).
    pub min_inlier_fraction: f64,
    /// Whether everything outside the grid is an obstacle (true).
    pub outside_is_occupied: bool,
    /// Whether to finish with the ray-cast refinement (true; see the module docs).
    pub raycast_refine: bool,
}

impl Default for LocalizerParams {
    fn default() -> Self {
        LocalizerParams {
            search_xy_m: 0.5,
            search_theta_rad: 10f64.to_radians(),
            step_xy_m: 0.1,
            step_theta_rad: 2f64.to_radians(),
            keep_count: 50,
            cluster_xy_m: 0.15,
            cluster_theta_rad: 5f64.to_radians(),
            refine_levels: 2,
            robust_cutoff_m: 0.2,
            min_hits: 6,
            min_margin: 3.0,
            min_inlier_fraction: 0.35,
            outside_is_occupied: true,
            raycast_refine: true,
        }
    }
}

/// The most poses one search level may score (bounds the work a parameter can ask for).
pub const MAX_CANDIDATES: usize = 10_000_000;

fn fraction(field: &str, v: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::config(field, show(v), "must be in [0, 1]"))
    }
}

/// Steps either side of the centre for a half-width `search` in steps of `step`.
fn half_steps(search: f64, step: f64) -> usize {
    (search / step + 1e-9).floor() as usize
}

impl LocalizerParams {
    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        positive("search_xy_m", self.search_xy_m)?;
        positive("search_theta_rad", self.search_theta_rad)?;
        if self.search_theta_rad > std::f64::consts::PI {
            return Err(Error::config("search_theta_rad", show(self.search_theta_rad), "must be at most pi"));
        }
        positive("step_xy_m", self.step_xy_m)?;
        positive("step_theta_rad", self.step_theta_rad)?;
        if self.keep_count == 0 {
            return Err(Error::config("keep_count", self.keep_count, "must be > 0"));
        }
        positive("cluster_xy_m", self.cluster_xy_m)?;
        positive("cluster_theta_rad", self.cluster_theta_rad)?;
        if self.refine_levels > 8 {
            return Err(Error::config("refine_levels", self.refine_levels, "must be in 0..=8"));
        }
        positive("robust_cutoff_m", self.robust_cutoff_m)?;
        crate::error::non_negative("min_margin", self.min_margin)?;
        fraction("min_inlier_fraction", self.min_inlier_fraction)?;
        let (nxy, nth) =
            (half_steps(self.search_xy_m, self.step_xy_m), half_steps(self.search_theta_rad, self.step_theta_rad));
        let count = (2.0 * nxy as f64 + 1.0).powi(2) * (2.0 * nth as f64 + 1.0);
        if count > MAX_CANDIDATES as f64 {
            return Err(Error::config(
                "step_xy_m",
                show(self.step_xy_m),
                format!("the search grid would hold {count} poses, more than {MAX_CANDIDATES}"),
            ));
        }
        Ok(())
    }
}

/// The outcome of one localization.
#[derive(Clone, Debug, PartialEq)]
pub struct Localization {
    /// The new belief; the believed pose itself when not `found`. Theta is the believed
    /// heading plus the correction (not wrapped).
    pub pose: Pose,
    /// Whether a clear cluster was found (see the module docs).
    pub found: bool,
    /// Kept candidates in the largest cluster.
    pub cluster_size: usize,
    /// Share of the hits within `robust_cutoff_m` of the map at the returned pose, in [0, 1]
    /// (0 without hits).
    pub quality: f64,
    /// Poses scored, over all levels.
    pub candidates: usize,
    /// Readings that carry a hit (below the maximum range, above a sonar's minimum).
    pub hits: usize,
    /// How much worse (in the weighted cost, ≈ χ²) the best candidate of any other hypothesis
    /// is than the largest cluster's best; infinite when there is no other; 0 without a search.
    pub margin: f64,
    /// Why the localization was not found; empty when it was.
    pub reason: String,
}

/// Matches readings to a known grid; holds the grid's distance field.
#[derive(Clone, Debug)]
pub struct Localizer {
    robot: Nomad200,
    /// The known grid as exact geometry (its occupied cells merged into boxes), for the
    /// ray-cast refinement.
    world: World,
    /// The sensor rings and the constants of the ray-cast cost.
    rays: RayModel,
    params: LocalizerParams,
    /// Distance (m) from each cell corner to the obstacle boundary, (rows + 1) × (cols + 1),
    /// row-major, corner row 0 at the bottom.
    field: Vec<f64>,
    rows: usize,
    cols: usize,
    cell_m: f64,
    /// 1 / cell_m: a multiplication per lookup instead of a division.
    inv_cell: f64,
    /// [`Localizer::distance_m`] at the corners of the grid grown by [`PAD_CELLS`] on every
    /// side, `(rows + 1 + 2·PAD) × (cols + 1 + 2·PAD)`: the coarse search's lattice.
    padded: Vec<f64>,
    origin_xy: [f64; 2],
    /// Per sensor of each ring, its mount bearing's direction and each ray's (sonar, then IR).
    sonar_rays: Vec<Vec<[f64; 2]>>,
    ir_rays: Vec<Vec<[f64; 2]>>,
    sonar_mounts: Vec<[f64; 2]>,
    ir_mounts: Vec<[f64; 2]>,
}

/// A rotated point's lattice index and bilinear weights ([`Localizer::shifted_lookups`]).
type Lookup = (usize, [f64; 4]);

/// One heading of a grid search: its theta, and those of the readings' points rotated to it
/// that can matter, as `lookups` when the grid's step is whole cells (`shifted`), else as
/// points (`near`); reading `r`'s are at `kept[r]..kept[r + 1]`.
struct Heading {
    theta: f64,
    shifted: bool,
    lookups: Vec<Lookup>,
    near: Vec<[f64; 2]>,
    kept: Vec<usize>,
}

/// Relative slack of the bound on a point's distance over a grid's translations: far above
/// the rounding of the distance field and of the translated coordinates.
const NEAR_SLACK: f64 = 1e-9;

/// What a grid search keeps of the poses it scores ([`Localizer::score_grid`]); `index` is a
/// pose's place in the grid order.
trait Keep {
    /// Whether to score the grid's centre before the others (its index stays its own).
    fn centre_first(&self) -> bool {
        false
    }
    /// A pose whose cost reaches this is of no interest (infinity: every pose is).
    fn limit(&self, index: usize) -> f64;
    /// A pose and its cost, below its limit.
    fn offer(&mut self, cost: f64, pose: Pose, index: usize);
}

/// Every pose, in grid order.
impl Keep for Vec<(f64, Pose)> {
    fn limit(&self, _: usize) -> f64 {
        f64::INFINITY
    }
    fn offer(&mut self, cost: f64, pose: Pose, _: usize) {
        self.push((cost, pose));
    }
}

/// The first pose of least cost in grid order: what `min_by(total_cmp)` over every pose in
/// grid order gives, the least (cost, index). Costs are sums of non-negative terms from +0,
/// never NaN or −0, so `<` orders them as `total_cmp` does. The centre goes first: it is the
/// previous level's best, so its cost drops most of the others early.
#[derive(Default)]
struct Least {
    best: Option<(f64, Pose, usize)>,
}

impl Keep for Least {
    fn centre_first(&self) -> bool {
        true
    }
    fn limit(&self, index: usize) -> f64 {
        match self.best {
            None => f64::INFINITY,
            // A pose before the best in grid order wins a tie, so only a greater cost drops it.
            Some((c, _, at)) if index < at => c.next_up(),
            Some((c, _, _)) => c,
        }
    }
    fn offer(&mut self, cost: f64, pose: Pose, index: usize) {
        if cost < self.limit(index) {
            self.best = Some((cost, pose, index));
        }
    }
}

/// The `count` least (cost, index) poses: a stable sort by cost of every pose, truncated.
/// Poses come in grid order, so one that costs as much as the worst kept sorts after it.
struct Best {
    count: usize,
    heap: BinaryHeap<Ranked>,
}

/// A pose ranked by (cost, index), for [`Best`]'s heap (its top is the worst kept).
struct Ranked(f64, usize, Pose);

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

impl Best {
    fn new(count: usize) -> Self {
        Best { count, heap: BinaryHeap::with_capacity(count + 1) }
    }

    /// The kept poses, best first.
    fn into_sorted(self) -> Vec<(f64, Pose)> {
        self.heap.into_sorted_vec().into_iter().map(|Ranked(c, _, p)| (c, p)).collect()
    }
}

impl Keep for Best {
    fn limit(&self, _: usize) -> f64 {
        match self.heap.peek() {
            Some(worst) if self.heap.len() >= self.count => worst.0,
            _ => f64::INFINITY,
        }
    }
    fn offer(&mut self, cost: f64, pose: Pose, index: usize) {
        self.heap.push(Ranked(cost, index, pose));
        if self.heap.len() > self.count {
            self.heap.pop();
        }
    }
}

/// The 1-D squared distance transform of `f` (Felzenszwalb & Huttenlocher 2012) into `d`;
/// `v` and `z` are scratch of `f.len()` and `f.len() + 1`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        loop {
            let p = v[k];
            let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k] && k > 0 {
                k -= 1;
            } else if s <= z[k] {
                // k == 0 and the new parabola dominates from −∞: replace it.
                v[0] = q;
                z[1] = f64::INFINITY;
                break;
            } else {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let dq = q as f64 - p as f64;
        *out = dq * dq + f[p];
    }
}

/// The map's share of a reading's σ, in cells (a rasterized edge is off by up to a cell).
const MAP_SIGMA_CELLS: f64 = 0.25;

/// Clusters, largest first, checked against the exact sensor model.
const HYPOTHESES: usize = 6;

/// Margin of the coarse search's padded lattice, in cells: enough for wall hits that noise
/// puts beyond the grid and for beliefs near its edge.
const PAD_CELLS: usize = 16;

/// "No source": large enough to lose every comparison, small enough that sums stay finite.
const FAR: f64 = 1e20;

/// Exact Euclidean distance (in cells) from every point of a `rows × cols` lattice to the
/// nearest `source` point; `FAR.sqrt()` when there is none.
pub fn distance_transform(source: &[bool], rows: usize, cols: usize) -> Vec<f64> {
    let mut g: Vec<f64> = source.iter().map(|&s| if s { 0.0 } else { FAR }).collect();
    let n = rows.max(cols);
    let (mut f, mut d, mut v, mut z) = (vec![0.0; n], vec![0.0; n], vec![0usize; n], vec![0.0; n + 1]);
    for c in 0..cols {
        for r in 0..rows {
            f[r] = g[r * cols + c];
        }
        edt_1d(&f[..rows], &mut d[..rows], &mut v[..rows], &mut z[..=rows]);
        for r in 0..rows {
            g[r * cols + c] = d[r].min(FAR);
        }
    }
    for r in 0..rows {
        let row = &mut g[r * cols..(r + 1) * cols];
        f[..cols].copy_from_slice(row);
        edt_1d(&f[..cols], &mut d[..cols], &mut v[..cols], &mut z[..=cols]);
        for (out, &x) in row.iter_mut().zip(&d[..cols]) {
            *out = x.min(FAR).sqrt();
        }
    }
    g
}

/// One reading's points, in the robot frame (x forward).
struct Reading {
    points: Vec<[f64; 2]>,
    /// 1/σ² of the reading: the sensor's noise at its range and the map's resolution.
    weight: f64,
}

impl Localizer {
    /// A localizer for `known` (cells of value 100 are obstacles, all others free) and the
    /// sensor rings of `robot`.
    pub fn new(known: &GridMap, robot: &Nomad200, params: LocalizerParams) -> Result<Self> {
        robot.validate()?;
        params.validate()?;
        let (rows, cols) = (known.rows(), known.cols());
        let occ = known.occupancy();
        let cell_occupied = |r: i64, c: i64| {
            if r < 0 || c < 0 || r >= rows as i64 || c >= cols as i64 {
                params.outside_is_occupied
            } else {
                occ[r as usize * cols + c as usize] == OCCUPIED
            }
        };
        let (vr, vc) = (rows + 1, cols + 1);
        let mut boundary = vec![false; vr * vc];
        for i in 0..vr {
            for j in 0..vc {
                let (i, jj) = (i as i64, j as i64);
                let cells = [
                    cell_occupied(i - 1, jj - 1),
                    cell_occupied(i - 1, jj),
                    cell_occupied(i, jj - 1),
                    cell_occupied(i, jj),
                ];
                let any = cells.iter().any(|&o| o);
                let all = cells.iter().all(|&o| o);
                boundary[i as usize * vc + j] = any && !all;
            }
        }
        let cell_m = known.cell_m();
        let world = if params.outside_is_occupied {
            World::from_grid(known)?
        } else {
            // Walls far enough out that no ray from the search window reaches them.
            let pad = robot.sonar_max_range_m.max(robot.ir_max_range_m)
                + robot.sensor_ring_radius_m
                + params.search_xy_m
                + 2.0 * params.step_xy_m
                + 1.0;
            let [ox, oy] = known.origin_xy();
            let mut w =
                World::with_bounds(ox - pad, oy - pad, ox + known.width_m() + pad, oy + known.height_m() + pad)?;
            for [x0, y0, x1, y1] in known.occupied_boxes() {
                w.add_box(x0, y0, x1, y1, true)?;
            }
            w
        };
        world.prepare();
        let field = distance_transform(&boundary, vr, vc).into_iter().map(|d| d * cell_m).collect();
        let dirs = |n: usize| -> Vec<[f64; 2]> {
            (0..n)
                .map(|i| {
                    let (s, c) = (TAU * i as f64 / n as f64).sin_cos();
                    [c, s]
                })
                .collect()
        };
        let rays = |n: usize, cone: f64, count: usize| -> Vec<Vec<[f64; 2]>> {
            (0..n)
                .map(|i| {
                    let b = TAU * i as f64 / n as f64;
                    ray_offsets(cone, count)
                        .map(|off| {
                            let (s, c) = (b + off).sin_cos();
                            [c, s]
                        })
                        .collect()
                })
                .collect()
        };
        let map_sigma2 = (cell_m * MAP_SIGMA_CELLS).powi(2);
        let mut loc = Localizer {
            rays: RayModel::new(robot, params.robust_cutoff_m, map_sigma2),
            sonar_rays: rays(robot.sonar_count, robot.sonar_cone_rad, robot.sonar_rays),
            ir_rays: rays(robot.ir_count, robot.ir_beam_rad, robot.ir_rays),
            sonar_mounts: dirs(robot.sonar_count),
            ir_mounts: dirs(robot.ir_count),
            robot: robot.clone(),
            world,
            params,
            field,
            rows,
            cols,
            cell_m,
            inv_cell: 1.0 / cell_m,
            padded: Vec::new(),
            origin_xy: known.origin_xy(),
        };
        let (pw, ph) = (cols + 1 + 2 * PAD_CELLS, rows + 1 + 2 * PAD_CELLS);
        let [ox, oy] = loc.origin_xy;
        let corner = |k: usize, o: f64| o + (k as f64 - PAD_CELLS as f64) * cell_m;
        loc.padded = (0..ph)
            .flat_map(|i| (0..pw).map(move |j| (i, j)))
            .map(|(i, j)| loc.distance_m(corner(j, ox), corner(i, oy)))
            .collect();
        Ok(loc)
    }

    /// The parameters.
    pub fn params(&self) -> &LocalizerParams {
        &self.params
    }

    /// The robot whose readings are matched.
    pub fn robot(&self) -> &Nomad200 {
        &self.robot
    }

    /// The distance field at the cell corners, metres, `(rows + 1) × (cols + 1)` row-major.
    pub fn distance_field(&self) -> &[f64] {
        &self.field
    }

    /// Distance (m) from world point (`x`, `y`) to the map's nearest obstacle boundary, as the
    /// scoring sees it (bilinear between corners; beyond the grid, plus the distance to it).
    #[inline(always)]
    pub fn distance_m(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.origin_xy[0]) * self.inv_cell;
        let v = (y - self.origin_xy[1]) * self.inv_cell;
        // Through i64, the same numbers as through usize (`uc`, `vc`, `i`, `j` are small and
        // non-negative) in fewer instructions: x86-64 converts signed integers natively.
        let uc = u.clamp(0.0, self.cols as i64 as f64);
        let vc = v.clamp(0.0, self.rows as i64 as f64);
        let extra = if uc != u || vc != v { (u - uc).hypot(v - vc) * self.cell_m } else { 0.0 };
        let j = (uc as i64).min(self.cols as i64 - 1);
        let i = (vc as i64).min(self.rows as i64 - 1);
        let (fu, fv) = (uc - j as f64, vc - i as f64);
        let (i, j) = (i as usize, j as usize);
        let w = self.cols + 1;
        // The cell's four corners through one slice: one bounds check instead of four.
        let f = &self.field[i * w + j..i * w + j + w + 2];
        let (a, b) = (f[0], f[1]);
        let (c, d) = (f[w], f[w + 1]);
        let bottom = a + (b - a) * fu;
        let top = c + (d - c) * fu;
        bottom + (top - bottom) * fv + extra
    }

    fn check_ranges(field: &str, ranges: &[f64], count_field: &str, count: usize, max: f64) -> Result<()> {
        if ranges.len() != count {
            return Err(Error::config(
                format!("{field} length"),
                ranges.len(),
                format!("must equal {count_field} = {count}"),
            ));
        }
        if let Some((i, r)) = ranges.iter().enumerate().find(|(_, &r)| !(0.0..=max).contains(&r)) {
            return Err(Error::config(
                format!("{field}[{i}]"),
                show(*r),
                format!("must be in [0, {}] (the sensor's maximum range)", show(max)),
            ));
        }
        Ok(())
    }

    /// The readings with a hit, as points in the robot frame.
    fn local_model(&self, sonar_m: &[f64], ir_m: &[f64]) -> Vec<Reading> {
        let ring = self.robot.sensor_ring_radius_m;
        let mut out = Vec::new();
        let map_sigma2 = (self.cell_m * MAP_SIGMA_CELLS).powi(2);
        let mut add = |mount: [f64; 2], rays: &[[f64; 2]], r: f64, sigma: f64| {
            let s = [ring * mount[0], ring * mount[1]];
            out.push(Reading {
                points: rays.iter().map(|d| [s[0] + r * d[0], s[1] + r * d[1]]).collect(),
                weight: 1.0 / (sigma * sigma + map_sigma2),
            });
        };
        let rb = &self.robot;
        for (i, &r) in sonar_m.iter().enumerate() {
            if r < rb.sonar_max_range_m && r > rb.sonar_min_range_m {
                add(self.sonar_mounts[i], &self.sonar_rays[i], r, rb.sonar_noise_m + rb.sonar_noise_per_m * r);
            }
        }
        for (i, &r) in ir_m.iter().enumerate() {
            if r < rb.ir_max_range_m {
                add(self.ir_mounts[i], &self.ir_rays[i], r, rb.ir_noise_m);
            }
        }
        out
    }

    /// Scores every pose `centre + (i·sxy, j·sxy, k·sth)` for |i|, |j| ≤ nxy, |k| ≤ nth and
    /// offers each to `keep` with its cost, in the order k, j, i (with [`Keep::centre_first`],
    /// the centre first, then the others in that order). A pose whose readings' running sum
    /// reaches `keep`'s limit is dropped there (the sum can only grow), never offered.
    fn score_grid(
        &self,
        model: &[Reading],
        centre: Pose,
        (nxy, sxy): (usize, f64),
        (nth, sth): (usize, f64),
        keep: &mut impl Keep,
    ) {
        let tau = self.params.robust_cutoff_m;
        let tau2 = tau * tau;
        let mut starts: Vec<usize> = Vec::with_capacity(model.len() + 1);
        starts.push(0);
        for reading in model {
            starts.push(starts[starts.len() - 1] + reading.points.len());
        }
        let cells = self.whole_cells(sxy);
        let pw = self.cols + 1 + 2 * PAD_CELLS;
        let f = &self.padded;
        let headings: Vec<Heading> = (-(nth as i64)..=nth as i64)
            .map(|k| {
                let theta = centre[2] + k as f64 * sth;
                let (s, c) = theta.sin_cos();
                let rotated: Vec<[f64; 2]> = model
                    .iter()
                    .flat_map(|r| r.points.iter().map(move |p| [c * p[0] - s * p[1], s * p[0] + c * p[1]]))
                    .collect();
                // Only the points that can come within τ of the map at some translation: a
                // point farther than τ at every one cannot lower `min(d², τ²)`. Both ways of
                // computing the distance are 1-Lipschitz along each axis (bilinear between
                // corners that differ by at most a cell; `distance_m` adds the distance to the
                // grid beyond it), and a translation moves a point by at most `reach` in x plus
                // y from the centre's.
                let reach = 2.0 * nxy as f64 * sxy;
                let can_matter = |d: f64| d - reach - NEAR_SLACK * (1.0 + d.abs() + reach) < tau;
                let mut h = Heading { theta, shifted: false, lookups: Vec::new(), near: Vec::new(), kept: vec![0] };
                if let Some(all) = cells.and_then(|_| self.shifted_lookups(&rotated, centre, (nxy, sxy))) {
                    h.shifted = true;
                    let centre_shift = cells.map_or(0, |k| nxy * k * pw + nxy * k);
                    for w in starts.windows(2) {
                        for &(base, wt) in &all[w[0]..w[1]] {
                            let b = base + centre_shift;
                            let d = wt[0] * f[b] + wt[1] * f[b + 1] + wt[2] * f[b + pw] + wt[3] * f[b + pw + 1];
                            if can_matter(d) {
                                h.lookups.push((base, wt));
                            }
                        }
                        h.kept.push(h.lookups.len());
                    }
                } else {
                    for w in starts.windows(2) {
                        for &p in &rotated[w[0]..w[1]] {
                            if can_matter(self.distance_m(centre[0] + p[0], centre[1] + p[1])) {
                                h.near.push(p);
                            }
                        }
                        h.kept.push(h.near.len());
                    }
                }
                h
            })
            .collect();
        let n = 2 * nxy + 1;
        let first = keep.centre_first().then_some((nth, nxy, nxy));
        let mut score = |kk: usize, jj: usize, ii: usize| {
            let h = &headings[kk];
            let index = (kk * n + jj) * n + ii;
            let y = centre[1] + (jj as f64 - nxy as f64) * sxy;
            let x = centre[0] + (ii as f64 - nxy as f64) * sxy;
            let limit = keep.limit(index);
            let mut cost = 0.0;
            for (w, reading) in h.kept.windows(2).zip(model) {
                let mut best = tau2;
                if h.shifted {
                    let shift = cells.map_or(0, |k| jj * k * pw + ii * k);
                    for &(base, wt) in &h.lookups[w[0]..w[1]] {
                        let c = &f[base + shift..base + shift + pw + 2];
                        let d = wt[0] * c[0] + wt[1] * c[1] + wt[2] * c[pw] + wt[3] * c[pw + 1];
                        best = best.min(d * d);
                    }
                } else {
                    for p in &h.near[w[0]..w[1]] {
                        let d = self.distance_m(x + p[0], y + p[1]);
                        best = best.min(d * d);
                    }
                }
                cost += reading.weight * best;
                if cost >= limit {
                    return;
                }
            }
            keep.offer(cost, [x, y, h.theta], index);
        };
        if let Some((kk, jj, ii)) = first {
            score(kk, jj, ii);
        }
        for kk in 0..=2 * nth {
            for jj in 0..n {
                for ii in 0..n {
                    if first != Some((kk, jj, ii)) {
                        score(kk, jj, ii);
                    }
                }
            }
        }
    }

    /// The step `sxy` in cells when it is a whole number of them (and the padded lattice
    /// exists): then every translation of the grid shifts a point by whole cells.
    fn whole_cells(&self, sxy: f64) -> Option<usize> {
        let cells = sxy * self.inv_cell;
        let k = cells.round();
        (k >= 1.0 && (cells - k).abs() <= 1e-9 && !self.padded.is_empty()).then_some(k as usize)
    }

    /// For a grid whose step is whole cells ([`Localizer::whole_cells`]): per rotated point,
    /// the padded lattice's index of its cell's lower-left corner at the grid's first
    /// translation and its four bilinear weights, computed once for every translation, so a
    /// lookup is four loads. `None` when a point would leave the lattice.
    fn shifted_lookups(&self, rotated: &[[f64; 2]], centre: Pose, (nxy, sxy): (usize, f64)) -> Option<Vec<Lookup>> {
        let k = self.whole_cells(sxy)?;
        let (pw, ph) = (self.cols + 1 + 2 * PAD_CELLS, self.rows + 1 + 2 * PAD_CELLS);
        let span = 2 * nxy * k;
        let (x0, y0) = (centre[0] - nxy as f64 * sxy, centre[1] - nxy as f64 * sxy);
        let pad = PAD_CELLS as f64;
        let mut lookups: Vec<Lookup> = Vec::with_capacity(rotated.len());
        for p in rotated {
            let u = (x0 + p[0] - self.origin_xy[0]) * self.inv_cell + pad;
            let v = (y0 + p[1] - self.origin_xy[1]) * self.inv_cell + pad;
            // In floats first: a far-off pose must not saturate or wrap an index.
            if !(u >= 0.0 && v >= 0.0 && u + ((span + 1) as f64) < pw as f64 && v + ((span + 1) as f64) < ph as f64) {
                return None;
            }
            let (j, i) = (u as usize, v as usize);
            if j + span + 1 >= pw || i + span + 1 >= ph {
                return None;
            }
            let (fu, fv) = (u - j as f64, v - i as f64);
            lookups.push((i * pw + j, [(1.0 - fu) * (1.0 - fv), fu * (1.0 - fv), (1.0 - fu) * fv, fu * fv]));
        }
        Some(lookups)
    }

    /// The ray-cast refinement from `start`: the best of a small grid (±0.06 m in 0.03 m,
    /// ±6° in 1.5°), then a pattern search (±step on each axis, halving the steps when no
    /// move improves) down to 4 mm and 0.2°, never farther than 0.15 m and 8° from `start`
    /// (at most 400 poses). Returns the pose and the poses scored.
    ///
    /// Only whether a pose beats the best so far matters here, so each is scored only as far
    /// as decides that ([`ScanCost::cost_below`]), and a pose the pattern search comes back to
    /// is not scored again (it could not beat the best: it was no better than the best then).
    /// Both count in the poses scored as before.
    fn raycast_refine(&self, start: Pose, scan: &ScanCost) -> Result<(Pose, usize)> {
        let (reach_xy_m, reach_theta_rad) = (0.15, 8f64.to_radians());
        let envelope = Envelope { centre: start, radius_m: reach_xy_m, heading_rad: reach_theta_rad };
        let scan = scan.near(&self.world, envelope);
        let full = scan.cost_below(&self.world, start, f64::INFINITY)?;
        let mut best = (full.unwrap_or(f64::INFINITY), start);
        let mut scored = 1;
        let mut seen: HashSet<[u64; 3]> = HashSet::new();
        let key = |p: Pose| p.map(f64::to_bits);
        seen.insert(key(start));
        let (sxy, sth) = (0.03, 1.5f64.to_radians());
        for k in -4i32..=4 {
            for j in -2i32..=2 {
                for i in -2i32..=2 {
                    if i == 0 && j == 0 && k == 0 {
                        continue;
                    }
                    let pose = [start[0] + i as f64 * sxy, start[1] + j as f64 * sxy, start[2] + k as f64 * sth];
                    scored += 1;
                    if seen.insert(key(pose)) {
                        if let Some(c) = scan.cost_below(&self.world, pose, best.0)? {
                            best = (c, pose);
                        }
                    }
                }
            }
        }
        let (mut sxy, mut sth) = (sxy / 2.0, sth / 2.0);
        while sxy >= 0.004 {
            let centre = best.1;
            let mut moved = false;
            for step in [
                [sxy, 0.0, 0.0],
                [-sxy, 0.0, 0.0],
                [0.0, sxy, 0.0],
                [0.0, -sxy, 0.0],
                [0.0, 0.0, sth],
                [0.0, 0.0, -sth],
            ] {
                let pose = [centre[0] + step[0], centre[1] + step[1], centre[2] + step[2]];
                if (pose[0] - start[0]).hypot(pose[1] - start[1]) > reach_xy_m
                    || (pose[2] - start[2]).abs() > reach_theta_rad
                {
                    continue;
                }
                scored += 1;
                if !seen.insert(key(pose)) {
                    continue;
                }
                if let Some(c) = scan.cost_below(&self.world, pose, best.0)? {
                    best = (c, pose);
                    moved = true;
                }
            }
            if !moved {
                sxy /= 2.0;
                sth /= 2.0;
            }
            if scored > 400 {
                break;
            }
        }
        Ok((best.1, scored))
    }

    /// Residual distance of each reading at `pose`: the smallest over its points.
    fn residuals(&self, model: &[Reading], pose: Pose) -> Vec<f64> {
        let (s, c) = pose[2].sin_cos();
        model
            .iter()
            .map(|r| {
                r.points
                    .iter()
                    .map(|p| self.distance_m(pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    /// Localizes from readings taken at the true pose, starting from `believed` (see the
    /// module docs). Refused ([`Error::Config`]): a non-finite pose (`pose.x`), a reading list
    /// of the wrong length (`sonar_m length`), a reading that is NaN, negative or above the
    /// sensor's maximum (`sonar_m[3]`).
    pub fn localize(&self, believed: Pose, sonar_m: &[f64], ir_m: &[f64]) -> Result<Localization> {
        finite("pose.x", believed[0])?;
        finite("pose.y", believed[1])?;
        finite("pose.theta", believed[2])?;
        let rb = &self.robot;
        Self::check_ranges("sonar_m", sonar_m, "sonar_count", rb.sonar_count, rb.sonar_max_range_m)?;
        Self::check_ranges("ir_m", ir_m, "ir_count", rb.ir_count, rb.ir_max_range_m)?;
        let p = &self.params;
        let model = self.local_model(sonar_m, ir_m);
        let scan = self.rays.scan(sonar_m, ir_m);
        let hits = model.len();
        let not_found = |reason: String, cluster_size: usize, quality: f64, candidates: usize, margin: f64| {
            Localization { pose: believed, found: false, cluster_size, quality, candidates, hits, margin, reason }
        };
        if hits < p.min_hits.max(1) {
            return Ok(not_found(
                format!("too few hits: {hits} readings below their maximum range, need {}", p.min_hits.max(1)),
                0,
                0.0,
                0,
                0.0,
            ));
        }

        // Coarse grid, keep the best, cluster.
        let nxy = half_steps(p.search_xy_m, p.step_xy_m);
        let nth = half_steps(p.search_theta_rad, p.step_theta_rad);
        let (xy, th) = ((nxy, p.step_xy_m), (nth, p.step_theta_rad));
        let mut candidates = (2 * nxy + 1) * (2 * nxy + 1) * (2 * nth + 1);
        // Sorted by cost, equal costs in grid order (deterministic): with the ray-cast check
        // only the best `keep_count` matter, else every pose (the margin's rival).
        let mut scored = if p.raycast_refine {
            let mut best = Best::new(p.keep_count);
            self.score_grid(&model, believed, xy, th, &mut best);
            best.into_sorted()
        } else {
            let mut all = Vec::new();
            self.score_grid(&model, believed, xy, th, &mut all);
            all.sort_by(|a, b| a.0.total_cmp(&b.0));
            all
        };
        let all = scored.clone();
        scored.truncate(p.keep_count);
        let mut clusters: Vec<(Pose, Vec<Pose>)> = Vec::new();
        for &(_, pose) in &scored {
            let near = |seed: &Pose| {
                (pose[0] - seed[0]).hypot(pose[1] - seed[1]) <= p.cluster_xy_m
                    && (pose[2] - seed[2]).abs() <= p.cluster_theta_rad
            };
            match clusters.iter_mut().find(|(seed, _)| near(seed)) {
                Some((_, members)) => members.push(pose),
                None => clusters.push((pose, vec![pose])),
            }
        }
        // Hypotheses: the largest clusters (ties to the one seeded by the better candidate),
        // each as its mean pose (circular mean for theta, relative to the belief so theta is
        // not wrapped).
        let mut order: Vec<usize> = (0..clusters.len()).collect();
        order.sort_by_key(|&c| std::cmp::Reverse(clusters[c].1.len()));
        let mean = |members: &[Pose]| {
            let n = members.len() as f64;
            let (ss, cs) = members.iter().fold((0.0, 0.0), |(s, c), m| {
                let (sd, cd) = (m[2] - believed[2]).sin_cos();
                (s + sd, c + cd)
            });
            [
                members.iter().map(|m| m[0]).sum::<f64>() / n,
                members.iter().map(|m| m[1]).sum::<f64>() / n,
                believed[2] + ss.atan2(cs),
            ]
        };
        let Some(&largest) = order.first() else {
            return Ok(not_found("no candidates".to_string(), 0, 0.0, candidates, 0.0));
        };
        // With the ray-cast check, the hypothesis whose mean the exact sensor model explains
        // best among the HYPOTHESES largest (a cluster of 1 is no hypothesis); else the largest.
        let distinct = |a: Pose, b: Pose| {
            (a[0] - b[0]).hypot(a[1] - b[1]) > 2.0 * p.cluster_xy_m || (a[2] - b[2]).abs() > 2.0 * p.cluster_theta_rad
        };
        // The best coarse candidate of another hypothesis than `chosen`: farther than twice
        // the cluster radii from it.
        let rival_of = |chosen: Pose| all.iter().find(|(_, q)| distinct(*q, chosen)).copied();
        let (winner, margin) = if p.raycast_refine {
            // The hypothesis whose mean the exact sensor model explains best among the
            // HYPOTHESES largest (a cluster of 1 is no hypothesis, unless it is the largest).
            let mut scored_means: Vec<(f64, usize, Pose)> = Vec::new();
            for &c in order.iter().take(HYPOTHESES) {
                if c != largest && clusters[c].1.len() < 2 {
                    continue;
                }
                let m = mean(&clusters[c].1);
                let cost = scan.cost_below(&self.world, m, f64::INFINITY)?.unwrap_or(f64::INFINITY);
                scored_means.push((cost, c, m));
                candidates += 1;
            }
            let Some(&(win_cost, winner, win_mean)) = scored_means.iter().min_by(|a, b| a.0.total_cmp(&b.0)) else {
                return Ok(not_found("no candidates".to_string(), 0, 0.0, candidates, 0.0));
            };
            // Margin: the best ray-cast cost of a distinct hypothesis over the winner's.
            let rival =
                scored_means.iter().filter(|h| distinct(h.2, win_mean)).map(|h| h.0).fold(f64::INFINITY, f64::min);
            (winner, rival - win_cost)
        } else {
            let m = mean(&clusters[largest].1);
            let best_member = all.iter().find(|(_, q)| clusters[largest].1.contains(q)).map_or(0.0, |c| c.0);
            (largest, rival_of(m).map_or(f64::INFINITY, |(c, _)| c - best_member))
        };
        let members = &clusters[winner].1;
        let cluster_size = members.len();
        let mut best = mean(members);

        // Refinement: each level ± the previous step, in quarter steps; its best is the centre.
        let (mut sxy, mut sth) = (p.step_xy_m, p.step_theta_rad);
        for _ in 0..p.refine_levels {
            let mut least = Least::default();
            self.score_grid(&model, best, (4, sxy / 4.0), (4, sth / 4.0), &mut least);
            candidates += 9 * 9 * 9;
            if let Some((_, pose, _)) = least.best {
                best = pose;
            }
            sxy /= 4.0;
            sth /= 4.0;
        }
        if p.raycast_refine {
            let (pose, scored) = self.raycast_refine(best, &scan)?;
            best = pose;
            candidates += scored;
        }
        let residuals = self.residuals(&model, best);
        let inliers = residuals.iter().filter(|&&d| d <= p.robust_cutoff_m).count();
        let quality = inliers as f64 / hits as f64;
        if margin.is_nan() || margin < p.min_margin {
            return Ok(not_found(
                format!(
                    "no clear cluster: another hypothesis scores within {} of the chosen one (need {})",
                    show(margin),
                    show(p.min_margin)
                ),
                cluster_size,
                quality,
                candidates,
                margin,
            ));
        }
        if quality < p.min_inlier_fraction {
            return Ok(not_found(
                format!("the map explains {inliers} of {hits} hits at the best pose, need {}", p.min_inlier_fraction),
                cluster_size,
                quality,
                candidates,
                margin,
            ));
        }
        Ok(Localization {
            pose: best,
            found: true,
            cluster_size,
            quality,
            candidates,
            hits,
            margin,
            reason: String::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::world::World;

    /// The acceptance room: 10 m × 8 m, a few known boxes on 0.1 m edges.
    fn room() -> World {
        let mut w = World::new(10.0, 8.0).unwrap();
        w.add_box(2.0, 2.0, 3.0, 2.6, true).unwrap();
        w.add_box(6.5, 1.0, 7.2, 2.5, true).unwrap();
        w.add_box(4.0, 5.5, 5.5, 6.0, true).unwrap();
        w.add_box(8.0, 5.0, 8.6, 7.0, true).unwrap();
        w
    }

    fn brute_distance(source: &[bool], rows: usize, cols: usize, r: usize, c: usize) -> f64 {
        let mut best = FAR.sqrt();
        for rr in 0..rows {
            for cc in 0..cols {
                if source[rr * cols + cc] {
                    let d = ((rr as f64 - r as f64).powi(2) + (cc as f64 - c as f64).powi(2)).sqrt();
                    best = best.min(d);
                }
            }
        }
        best
    }

    #[test]
    fn distance_transform_equals_brute_force() {
        let mut rng = Rng::new(3);
        for trial in 0..20 {
            let (rows, cols) = (1 + trial % 7, 1 + (trial * 3) % 11);
            let source: Vec<bool> = (0..rows * cols).map(|_| rng.uniform01() < 0.15).collect();
            let d = distance_transform(&source, rows, cols);
            for r in 0..rows {
                for c in 0..cols {
                    let want = brute_distance(&source, rows, cols, r, c);
                    assert!((d[r * cols + c] - want).abs() < 1e-9, "{rows}x{cols} at ({r},{c})");
                }
            }
        }
    }

    #[test]
    fn distance_in_front_of_a_wall_is_exact() {
        let grid = room().rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        // 0.37 m from the left wall (x = 0), far from everything else.
        assert!((loc.distance_m(0.37, 4.03) - 0.37).abs() < 1e-12);
        // On the box's face, and 0.25 m below its bottom edge (y = 2).
        assert!(loc.distance_m(2.5, 2.0).abs() < 1e-12);
        assert!((loc.distance_m(2.5, 1.75) - 0.25).abs() < 1e-12);
        // Beyond the grid: the distance to it is added.
        assert!((loc.distance_m(-0.5, 4.0) - 0.5).abs() < 1e-12);
    }

    /// The grid search as first written: every point of every reading at every pose, through
    /// the padded lattice when the step is whole cells and every point stays on it, else
    /// through `distance_m`, in the order k, j, i.
    fn reference_grid(
        loc: &Localizer,
        model: &[Reading],
        centre: Pose,
        xy: (usize, f64),
        th: (usize, f64),
    ) -> Vec<(f64, Pose)> {
        let ((nxy, sxy), (nth, sth)) = (xy, th);
        let tau2 = loc.params.robust_cutoff_m * loc.params.robust_cutoff_m;
        let pw = loc.cols + 1 + 2 * PAD_CELLS;
        let mut out = Vec::new();
        for k in -(nth as i64)..=nth as i64 {
            let theta = centre[2] + k as f64 * sth;
            let (s, c) = theta.sin_cos();
            let rotated: Vec<Vec<[f64; 2]>> = model
                .iter()
                .map(|r| r.points.iter().map(|p| [c * p[0] - s * p[1], s * p[0] + c * p[1]]).collect())
                .collect();
            let flat: Vec<[f64; 2]> = rotated.iter().flatten().copied().collect();
            let lookups = loc.shifted_lookups(&flat, centre, (nxy, sxy));
            for j in -(nxy as i64)..=nxy as i64 {
                for i in -(nxy as i64)..=nxy as i64 {
                    let (x, y) = (centre[0] + i as f64 * sxy, centre[1] + j as f64 * sxy);
                    let mut cost = 0.0;
                    let mut at = 0;
                    for (points, reading) in rotated.iter().zip(model) {
                        let mut best = tau2;
                        for p in points {
                            let d = match (&lookups, loc.whole_cells(sxy)) {
                                (Some(l), Some(kc)) => {
                                    let (base, wt) = l[at];
                                    let b = base + (j + nxy as i64) as usize * kc * pw + (i + nxy as i64) as usize * kc;
                                    let f = &loc.padded;
                                    wt[0] * f[b] + wt[1] * f[b + 1] + wt[2] * f[b + pw] + wt[3] * f[b + pw + 1]
                                }
                                _ => loc.distance_m(x + p[0], y + p[1]),
                            };
                            best = best.min(d * d);
                            at += 1;
                        }
                        cost += reading.weight * best;
                    }
                    out.push((cost, [x, y, theta]));
                }
            }
        }
        out
    }

    #[test]
    fn pruned_grid_searches_equal_the_full_one_bit_for_bit() {
        let world = cluttered_room();
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        let mut rng = Rng::new(8);
        let mut exact_ties = 0;
        for n in 0..60 {
            // Poses anywhere, near walls and beyond the grid's edge included.
            let truth = [rng.uniform(-0.5, 10.5), rng.uniform(-0.5, 8.5), rng.uniform(-4.0, 4.0)];
            let scan = loc.robot().read(&world, truth, &mut rng).unwrap();
            let model = loc.local_model(&scan.sonar_m, &scan.ir_m);
            let centre = [truth[0] + rng.uniform(-0.3, 0.3), truth[1] + rng.uniform(-0.3, 0.3), truth[2] + 0.05];
            // The coarse step (whole cells: the lattice), the refinement's, and odd ones.
            let (xy, th) =
                [((5, 0.1), (5, 0.035)), ((4, 0.025), (4, 0.0087)), ((4, 0.00625), (4, 0.002)), ((2, 0.2), (3, 0.1))]
                    [n % 4];
            let want = reference_grid(&loc, &model, centre, xy, th);
            let mut all = Vec::new();
            loc.score_grid(&model, centre, xy, th, &mut all);
            assert_eq!(all.len(), want.len());
            for (a, b) in all.iter().zip(&want) {
                assert_eq!((a.0.to_bits(), a.1.map(f64::to_bits)), (b.0.to_bits(), b.1.map(f64::to_bits)));
            }
            // The best few: a stable sort of every pose by cost, truncated.
            for count in [1, 50, 2000] {
                let mut best = Best::new(count);
                loc.score_grid(&model, centre, xy, th, &mut best);
                let mut sorted = want.clone();
                sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
                sorted.truncate(count);
                let bits =
                    |v: &[(f64, Pose)]| v.iter().map(|(c, p)| (c.to_bits(), p.map(f64::to_bits))).collect::<Vec<_>>();
                assert_eq!(bits(&best.into_sorted()), bits(&sorted));
            }
            let first = want.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
            exact_ties += want.iter().filter(|c| c.0 == first.0).count() - 1;
            let mut least = Least::default();
            loc.score_grid(&model, centre, xy, th, &mut least);
            let (cost, pose, _) = least.best.unwrap();
            assert_eq!((cost.to_bits(), pose.map(f64::to_bits)), (first.0.to_bits(), first.1.map(f64::to_bits)));
        }
        eprintln!("{exact_ties} poses tie the least cost");
    }

    #[test]
    fn least_keeps_the_first_of_equal_costs_in_grid_order() {
        // Offered out of grid order (the centre first), ties go to the lower index.
        let mut least = Least::default();
        least.offer(2.0, [0.0; 3], 40);
        assert!(least.limit(50) == 2.0 && least.limit(10) > 2.0);
        least.offer(2.0, [1.0; 3], 10);
        least.offer(2.0, [2.0; 3], 20);
        least.offer(1.5, [3.0; 3], 60);
        least.offer(1.5, [4.0; 3], 61);
        assert_eq!(least.best, Some((1.5, [3.0; 3], 60)));
    }

    #[test]
    fn shifted_lattice_scores_equal_the_plain_lookups() {
        let world = room();
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        let scan = loc.robot().read(&world, [4.5, 3.5, 0.7], &mut Rng::new(4)).unwrap();
        let model = loc.local_model(&scan.sonar_m, &scan.ir_m);
        let mut out = Vec::new();
        loc.score_grid(&model, [4.6, 3.3, 0.8], (5, 0.1), (5, 2f64.to_radians()), &mut out);
        assert_eq!(out.len(), 1331);
        let tau2 = loc.params.robust_cutoff_m.powi(2);
        for (cost, pose) in out {
            let plain: f64 =
                loc.residuals(&model, pose).iter().zip(&model).map(|(d, r)| r.weight * (d * d).min(tau2)).sum();
            assert!((cost - plain).abs() <= 1e-9 * (1.0 + plain), "{pose:?}: {cost} vs {plain}");
        }
    }

    #[test]
    fn far_off_and_odd_beliefs_do_not_panic() {
        let world = room();
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        let scan = loc.robot().read(&world, [4.5, 3.5, 0.7], &mut Rng::new(4)).unwrap();
        for belief in [[1e12, -1e12, 0.0], [1e300, 1e300, 1e300], [-3.0, 50.0, -7.0], [0.0, 0.0, 0.0]] {
            let l = loc.localize(belief, &scan.sonar_m, &scan.ir_m).unwrap();
            assert!((0.0..=1.0).contains(&l.quality));
            if !l.found {
                assert_eq!(l.pose, belief);
            }
        }
        let e = loc.localize([f64::NAN, 0.0, 0.0], &scan.sonar_m, &scan.ir_m).unwrap_err();
        assert!(e.to_string().starts_with("pose.x = NaN"), "{e}");
        let e = loc.localize([0.0; 3], &scan.sonar_m[..3], &scan.ir_m).unwrap_err();
        assert!(e.to_string().starts_with("sonar_m length = 3"), "{e}");
    }

    fn trial(world: &World, loc: &Localizer, seed: u64) -> (Localization, Pose) {
        let mut rng = Rng::new(seed);
        let robot = loc.robot().clone();
        let truth = loop {
            let p = [
                rng.uniform(0.8, 9.2),
                rng.uniform(0.8, 7.2),
                rng.uniform(-std::f64::consts::PI, std::f64::consts::PI),
            ];
            if !world.collides_disk([p[0], p[1]], robot.body_radius_m + 0.05, false).unwrap() {
                break p;
            }
        };
        let dir = rng.uniform(0.0, TAU);
        let sign = if rng.uniform01() < 0.5 { -1.0 } else { 1.0 };
        let believed = [truth[0] + 0.4 * dir.cos(), truth[1] + 0.4 * dir.sin(), truth[2] + sign * 8f64.to_radians()];
        let scan = robot.read(world, truth, &mut rng).unwrap();
        (loc.localize(believed, &scan.sonar_m, &scan.ir_m).unwrap(), truth)
    }

    fn rate(world: &World, trials: u64) -> usize {
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        let mut ok = 0;
        for seed in 0..trials {
            let (l, truth) = trial(world, &loc, seed);
            let e_xy = (l.pose[0] - truth[0]).hypot(l.pose[1] - truth[1]);
            let e_th = (l.pose[2] - truth[2] + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
            let good = l.found && e_xy <= 0.1 && e_th.abs() <= 2f64.to_radians();
            if !good {
                eprintln!(
                    "seed {seed}: found {} margin {:.2} xy {e_xy:.3} th {:.2}° cluster {} q {:.2} hits {} {}",
                    l.found,
                    l.margin,
                    e_th.to_degrees(),
                    l.cluster_size,
                    l.quality,
                    l.hits,
                    l.reason
                );
            }
            ok += good as usize;
        }
        ok
    }

    fn cluttered_room() -> World {
        let mut w = room();
        for [x0, y0, x1, y1] in [
            [1.0, 4.0, 1.4, 4.4],
            [5.0, 3.0, 5.6, 3.3],
            [3.0, 6.8, 3.5, 7.3],
            [7.5, 3.8, 7.8, 4.4],
            [8.8, 1.2, 9.3, 1.5],
        ] {
            w.add_box(x0, y0, x1, y1, false).unwrap();
        }
        w
    }

    #[test]
    fn unknown_obstacles_do_not_drag_the_estimate() {
        let ok = rate(&cluttered_room(), 200);
        eprintln!("cluttered room: {ok}/200");
        assert!(ok >= 170, "{ok}/200");
    }

    #[test]
    fn a_corridor_is_ambiguous() {
        let world = World::new(30.0, 1.2).unwrap();
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        for seed in 0..20 {
            let scan = loc.robot().read(&world, [15.0, 0.6, 0.0], &mut Rng::new(seed)).unwrap();
            let believed = [15.3, 0.6, 0.05];
            let l = loc.localize(believed, &scan.sonar_m, &scan.ir_m).unwrap();
            assert!(!l.found, "{l:?}");
            assert_eq!(l.pose, believed);
        }
    }

    #[test]
    fn nothing_in_range_is_not_found() {
        let world = World::new(40.0, 40.0).unwrap();
        let grid = world.rasterize(0.1, true).unwrap();
        let loc = Localizer::new(&grid, &Nomad200::default(), LocalizerParams::default()).unwrap();
        let scan = loc.robot().read(&world, [20.0, 20.0, 0.3], &mut Rng::new(1)).unwrap();
        let l = loc.localize([20.2, 19.9, 0.35], &scan.sonar_m, &scan.ir_m).unwrap();
        assert!(!l.found);
        assert_eq!(l.pose, [20.2, 19.9, 0.35]);
        assert_eq!(l.hits, 0);
        assert!(l.reason.starts_with("too few hits"), "{}", l.reason);
    }

    #[test]
    fn corrects_a_belief_04_m_and_8_deg_off_in_the_known_room() {
        let ok = rate(&room(), 200);
        eprintln!("known room: {ok}/200");
        assert!(ok >= 190, "{ok}/200");
    }
}
