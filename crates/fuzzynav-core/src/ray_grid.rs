//! The acceleration structure over a world's obstacles: a uniform grid of cells, each listing
//! the obstacles whose bounding box overlaps it, walked by a 3-DDA-style traversal in the
//! ray's order (Amanatides & Woo 1987).
//!
//! Why a grid: a 2-D world of sensor rays a few metres long through rooms of similar-sized
//! obstacles is the grid's best case. A ray visits the handful of cells it crosses, in order,
//! and stops as soon as the nearest hit so far lies before the next cell, with no tree descent
//! and its unpredictable branches. Two hierarchies were built and measured first on the same
//! benchmark (`benches/cast_rays.rs`, 200 obstacles): parry2d's `Bvh`, 1.8 M rays/s, and a
//! flat SAH-built 2-D BVH, about 3 M rays/s; see `docs/decisions.md` for this one's figure.
//!
//! Exactness: cells only prune. Obstacles are listed in every cell their box, padded by
//! [`PAD_M`], touches, so no rounding in the traversal can skip an obstacle the ray reaches;
//! the distance itself is the exact clip of the ray against the obstacle's edge half-planes.
//!
//! Small worlds (at most `BRUTE_MAX` primitives: a room and a few obstacles) skip the grid:
//! a ray tests every box, two at a time, which costs less than setting up the walk.
//!
//! Speed comes from keeping the processor's pipeline full more than from doing less work: a
//! ray is a chain of dependent steps, so the clip and the cell step use selects where their
//! branches would follow the ray's direction, and [`RayGrid::cast_rays`] prepares a batch of
//! rays before tracing any, so that the set-up of one overlaps that of the next.

use parry2d_f64::shape::ConvexPolygon;

use crate::geometry::{fmax, fmin, Vec2};

/// Padding of obstacle boxes when they are listed in cells, relative to the world's scale.
pub const PAD_M: f64 = 1e-9;

/// Upper bound on the number of cells.
const MAX_CELLS: usize = 1 << 22;

/// Cells per obstacle the grid aims at. With the branchy walk, 0.5 to 16 measured within noise
/// of each other on the 200-obstacle benchmark and 1 was the fastest; with the branch-free,
/// batched one (100,000 rays, three runs each), 0.5 beat 1 by 2-6 % at 50 and 200 obstacles,
/// 0.25 was no better and 2 or 4 were slower.
const CELLS_PER_OBSTACLE: f64 = 0.5;

/// Boxes tested together by [`BoxColumns::entered`] (two f64 lanes of an SSE2 register):
/// its columns are padded to a multiple of this, so the loop has no scalar remainder. (Four
/// cost a pair of padding boxes a ray at 10 obstacles and 4 walls: 26 instructions.)
const LANES: usize = 2;

/// Up to this many primitives (one bit each in [`Prepared`]), a ray tests every box rather
/// than walk the grid: at 10 obstacles and the 4 walls that took 67 ns a ray against the
/// walk's 92; at 50 (54 boxes) about 180 against 140, so the grid from there (the criterion
/// bench's worlds, before batching).
const BRUTE_MAX: usize = 32;

/// Where the padding lanes of [`BoxColumns`] put their (empty) box: far beyond any world
/// ([`crate::world::MAX_COORDINATE_M`] is 1e6), so every ray's entry into it lies beyond its
/// exit or is infinite. No NaN can arise: `inv` is never 0 and `FAR − origin` never 0.
const FAR: f64 = 1e300;

/// Up to [`BRUTE_MAX`] primitives' padded boxes, one column per bound, in build order, the
/// first `count` lanes used and the next one, when `count` is odd, an empty box at [`FAR`]:
/// contiguous lanes the compiler loads and tests two at a time, up to the multiple of
/// [`LANES`] after `count`. `ids[j]` is lane `j`'s
/// primitive. All of a small grid's primitives ([`RayGrid::build`]), or those near a point
/// ([`RayGrid::local`]).
#[derive(Clone, Debug)]
pub struct BoxColumns {
    count: usize,
    lo_x: [f64; BRUTE_MAX],
    lo_y: [f64; BRUTE_MAX],
    hi_x: [f64; BRUTE_MAX],
    hi_y: [f64; BRUTE_MAX],
    ids: [u32; BRUTE_MAX],
}

impl Default for BoxColumns {
    /// No box. The lanes are zeros, never read: [`BoxColumns::push`] writes the padding lane.
    fn default() -> Self {
        BoxColumns {
            count: 0,
            lo_x: [0.0; BRUTE_MAX],
            lo_y: [0.0; BRUTE_MAX],
            hi_x: [0.0; BRUTE_MAX],
            hi_y: [0.0; BRUTE_MAX],
            ids: [0; BRUTE_MAX],
        }
    }
}

impl BoxColumns {
    /// Bit `k` set when the ray enters box `k` within `[0, best]`.
    ///
    /// [`box_hit`] with the ray's sign taken out of the loop: for `inv ≥ 0` the low bound's
    /// distance is the smaller one (a rounded product is monotone in its factor), otherwise the
    /// high one's, so the near and far columns are chosen once per ray and the per-box `fmin`
    /// and `fmax` of each slab go. A NaN product (a subnormal direction component gives an
    /// infinite `inv`) drops out of the `fmax`/`fmin` as in [`box_hit`]: the test only widens.
    #[inline(always)]
    fn entered(&self, origin: Vec2, inv: Vec2, best: f64) -> u32 {
        let n = self.count.div_ceil(LANES) * LANES;
        let (lo_x, lo_y, hi_x, hi_y) = (&self.lo_x[..n], &self.lo_y[..n], &self.hi_x[..n], &self.hi_y[..n]);
        let (near_x, far_x) = if inv[0] >= 0.0 { (lo_x, hi_x) } else { (hi_x, lo_x) };
        let (near_y, far_y) = if inv[1] >= 0.0 { (lo_y, hi_y) } else { (hi_y, lo_y) };
        // One box a step into an array of 0/1 bytes, then eight bytes at a time into bits: a
        // loop the compiler vectorizes with contiguous loads (a mask built inside the loop, by
        // a shift per box, it vectorized across iterations with shuffles).
        let mut hit = [0u8; BRUTE_MAX];
        let boxes = near_x.iter().zip(near_y).zip(far_x.iter().zip(far_y));
        for (h, ((&nx, &ny), (&fx, &fy))) in hit.iter_mut().zip(boxes) {
            let t_in = fmax(fmax((nx - origin[0]) * inv[0], (ny - origin[1]) * inv[1]), 0.0);
            let t_out = fmin(fmin((fx - origin[0]) * inv[0], (fy - origin[1]) * inv[1]), best);
            *h = u8::from(t_in <= t_out);
        }
        hit.as_chunks::<8>().0.iter().enumerate().fold(0, |m, (i, bytes)| m | byte_bits(*bytes) << (8 * i))
    }

    /// Appends primitive `k`'s box `[lo, hi]` (there must be room: fewer than [`BRUTE_MAX`]).
    /// The next lane, if any, becomes an empty box: the padding lane of an odd count.
    fn push(&mut self, k: u32, (lo, hi): (Vec2, Vec2)) {
        let j = self.count;
        (self.lo_x[j], self.lo_y[j], self.hi_x[j], self.hi_y[j], self.ids[j]) = (lo[0], lo[1], hi[0], hi[1], k);
        if j + 1 < BRUTE_MAX {
            (self.lo_x[j + 1], self.lo_y[j + 1], self.hi_x[j + 1], self.hi_y[j + 1]) = (FAR, FAR, FAR, FAR);
        }
        self.count += 1;
    }

    /// No box (lanes are overwritten by the next pushes).
    fn clear(&mut self) {
        self.count = 0;
    }
}

/// `floor(v)` clamped to `0..n` (`n ≥ 1`), 0 for NaN. Through `i64`: truncation of a
/// non-negative value is its floor, a negative one clamps to 0 either way, and the conversion
/// saturates (NaN to 0); on x86-64, f64 to i64 is one instruction and its checks, f64 to usize
/// twice that, and i64 to f64 one where usize to f64 is a sequence.
#[inline(always)]
fn cell_index(v: f64, n: usize) -> usize {
    (v as i64).clamp(0, n as i64 - 1) as usize
}

/// Eight 0/1 bytes as the low eight bits, byte `j` in bit `j`: the multiplication adds byte
/// `j`, shifted by `56 − 7j`, into bit `56 + j`, and no other partial product reaches bits
/// 56 to 63 (nor carries into them: they are distinct bits below 56).
#[inline(always)]
fn byte_bits(bytes: [u8; 8]) -> u32 {
    (u64::from_le_bytes(bytes).wrapping_mul(0x0102_0408_1020_4080) >> 56) as u32
}

/// Rays prepared together by [`RayGrid::cast_rays`] before any is traced.
const BATCH: usize = 32;

/// A ray ready for [`RayGrid::trace`]: its direction's inverse and, for the grid walk, its
/// first cell, the distances to that cell's exit lines and between lines.
#[derive(Clone, Copy, Debug, Default)]
struct Prepared {
    origin: Vec2,
    dir: Vec2,
    inv: Vec2,
    max_t: f64,
    misses_grid: bool,
    /// For grids of at most [`BRUTE_MAX`] primitives: bit `k` set when the ray enters box `k`.
    boxes_entered: u32,
    cell: [usize; 2],
    first: (u32, u32),
    step: [usize; 2],
    /// Where in [`RayGrid::entered_starts`] the lists of cells entered across a column line
    /// and across a row line begin (`d·cells`, see there).
    entered: [usize; 2],
    t_edge: [f64; 2],
    dt_edge: [f64; 2],
}

/// Two edges' half-planes, lane by lane: points `x` with `n·(x − p) ≤ 0` are on the
/// obstacle's side. A polygon's edges fill pairs in order; an odd one out is paired with
/// `p = n = 0`, whose quotient is NaN (`0 / +0`, see [`RayGrid::clip`]) and changes nothing.
#[derive(Clone, Copy, Debug, Default)]
struct EdgePair {
    px: [f64; 2],
    py: [f64; 2],
    nx: [f64; 2],
    ny: [f64; 2],
}

/// One step of [`RayGrid::clip`]'s interval `(t_enter, t_exit)` over the edge `(p, n)`.
///
/// `ray_half_planes` with selects in place of its branches on the sign of `den`, which follow
/// the ray's direction and are no better than coin tosses to the predictor: the same quotients
/// and the same `fmax` for the entry. Its test for a ray parallel to an edge and outside it
/// (`den = 0`, `num < 0`) is folded into the exit: `den + 0.0` makes a zero `den` +0, so such
/// an edge's quotient is −∞ and, taken as an exit, empties the interval; one parallel with
/// `num > 0` gives +∞ and one along the edge's line (`num = 0`) NaN, which `fmin(t, t_exit)`
/// drops. An exit tie keeps the other equal value, which can differ only in the sign of a
/// zero, which `t_enter <= t_exit` ignores.
#[inline(always)]
fn clip_step(interval: (f64, f64), p: Vec2, n: Vec2, origin: Vec2, dir: Vec2) -> (f64, f64) {
    let (t_enter, t_exit) = interval;
    let num = n[0] * (p[0] - origin[0]) + n[1] * (p[1] - origin[1]);
    let den = (n[0] * dir[0] + n[1] * dir[1]) + 0.0;
    let t = num / den;
    let (enter, exit) = (fmax(t_enter, t), fmin(t, t_exit));
    (if den < 0.0 { enter } else { t_enter }, if den >= 0.0 { exit } else { t_exit })
}

/// A primitive as a cell's list holds it for the walk: its padded box beside its index, so the
/// walk reads the list in order with no lookup of the box.
#[derive(Clone, Copy, Debug)]
struct Listed {
    lo: Vec2,
    hi: Vec2,
    k: u32,
    span: (u32, u32),
}

/// A uniform grid over a set of convex polygons, each identified by the caller's index.
#[derive(Clone, Debug, Default)]
pub struct RayGrid {
    min: Vec2,
    max: Vec2,
    cell_m: f64,
    inv_cell: f64,
    cols: usize,
    rows: usize,
    /// `items[starts[c] .. starts[c + 1]]` are the primitives listed in cell `c` (row-major).
    starts: Vec<u32>,
    items: Vec<u32>,
    /// `items` as [`Listed`], for the walk's first cell.
    listed: Vec<Listed>,
    /// Cell `c`'s list without the primitives also listed in the neighbour a walk enters it
    /// from ([`RayGrid::entered_from`]), `d` = 0 to 3 for a step of +1 column, −1 column, +1
    /// row, −1 row: `entered_listed[entered_starts[d·cells + c] .. entered_starts[d·cells + c +
    /// 1]]`. A walk is monotone along both axes, and a primitive is listed in a rectangle of
    /// cells, so one listed in a cell already walked and in this one is listed in the
    /// neighbour just left: these lists hold each primitive once per walk with no check.
    entered_starts: Vec<u32>,
    entered_listed: Vec<Listed>,
    /// Every primitive's box, for grids of at most [`BRUTE_MAX`].
    all: BoxColumns,
    /// Per primitive: the caller's index, its padded box, its span of `edges`.
    /// (`edges` holds each polygon's edges two at a time.)
    ids: Vec<u32>,
    boxes: Vec<(Vec2, Vec2)>,
    spans: Vec<(u32, u32)>,
    edges: Vec<EdgePair>,
}

/// Whether the ray enters the box `[min, max]` within `[0, best]`: [`box_entry`]'s test
/// without the select of its result, one compare and branch fewer per listed primitive
/// (50 obstacles, three runs: 97 -> 89-94 ns a ray; 10 and 200 within noise).
#[inline(always)]
fn box_hit(min: Vec2, max: Vec2, origin: Vec2, inv: Vec2, best: f64) -> bool {
    let (tx1, tx2) = ((min[0] - origin[0]) * inv[0], (max[0] - origin[0]) * inv[0]);
    let (ty1, ty2) = ((min[1] - origin[1]) * inv[1], (max[1] - origin[1]) * inv[1]);
    let t_in = fmax(fmax(fmin(tx1, tx2), fmin(ty1, ty2)), 0.0);
    let t_out = fmin(fmin(fmax(tx1, tx2), fmax(ty1, ty2)), best);
    t_in <= t_out
}

/// Entry distance of the ray into the box `[min, max]` within `[0, best]`, or infinity.
#[inline(always)]
fn box_entry(min: Vec2, max: Vec2, origin: Vec2, inv: Vec2, best: f64) -> f64 {
    let (tx1, tx2) = ((min[0] - origin[0]) * inv[0], (max[0] - origin[0]) * inv[0]);
    let (ty1, ty2) = ((min[1] - origin[1]) * inv[1], (max[1] - origin[1]) * inv[1]);
    let t_in = fmax(fmax(fmin(tx1, tx2), fmin(ty1, ty2)), 0.0);
    let t_out = fmin(fmin(fmax(tx1, tx2), fmax(ty1, ty2)), best);
    if t_in <= t_out {
        t_in
    } else {
        f64::INFINITY
    }
}

/// Entries of the cells' lists [`RayGrid::nearby`] reads before it leaves the rays to the
/// grid walk (an obstacle listed in several cells counts once per cell).
const NEARBY_MAX_LISTED: usize = 4 * BRUTE_MAX;

/// Words of the bit set of primitives [`RayGrid::nearby`] collects: grids of up to 256.
const NEARBY_SEEN_WORDS: usize = 4;

/// A grid's primitives near a point ([`RayGrid::nearby`]).
#[derive(Clone, Debug)]
pub struct Nearby<'a> {
    grid: &'a RayGrid,
    /// `None`: too many; the rays walk the grid.
    local: Option<BoxColumns>,
    /// Where [`Nearby::cast_group`] narrows `local` down, reused from group to group.
    group: BoxColumns,
}

impl<'a> Nearby<'a> {
    /// [`RayGrid::cast_many`] for rays that stay within the reach given to [`RayGrid::nearby`]:
    /// the same distances (up to the sign of a zero where an origin lies inside two
    /// primitives), from the nearby primitives alone. Each ray tests all their boxes at once
    /// and clips those it enters, in build order. Rays beyond `out.len()` are not cast.
    pub fn cast_many(&self, rays: impl IntoIterator<Item = (Vec2, Vec2, f64)>, out: &mut [f64]) {
        match &self.local {
            Some(local) => self.grid.cast_local(local, rays, out),
            None => self.grid.cast_many(rays, out),
        }
    }

    /// [`Nearby::cast_many`] for a group of rays, such as a sensor's cone, that stay in a box
    /// smaller than the reach given to [`RayGrid::nearby`] (the box of their origins and ends,
    /// worked out here): against only the nearby primitives whose box overlaps it, fewer boxes
    /// for each ray to test. When there were too many nearby primitives, the rays walk the
    /// grid; a caller with many groups then does better to cast them as one batch
    /// ([`Nearby::cast_many`]), which the walk prepares together (a sensor's cones queried
    /// one by one from the grid cut instructions but cost more mispredicted branches than
    /// they saved: 68.3k instructions and 731 mispredictions a scan in the 200-obstacle
    /// bench world, against 76.3k and 683 batched, by callgrind's branch simulation).
    pub fn cast_group(&mut self, rays: &[(Vec2, Vec2, f64)], out: &mut [f64]) {
        let Some(local) = &self.local else {
            self.grid.cast_many(rays.iter().copied(), out);
            return;
        };
        let ends = rays.iter().flat_map(|&(o, d, t)| [o, [o[0] + t * d[0], o[1] + t * d[1]]]);
        let (min, max) = ends.fold(([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]), |(lo, hi), p| {
            ([lo[0].min(p[0]), lo[1].min(p[1])], [hi[0].max(p[0]), hi[1].max(p[1])])
        });
        let Some((min, max)) = widened(min, max) else {
            self.grid.cast_many(rays.iter().copied(), out);
            return;
        };
        let group = &mut self.group;
        group.clear();
        for j in 0..local.count {
            let (lo, hi) = ([local.lo_x[j], local.lo_y[j]], [local.hi_x[j], local.hi_y[j]]);
            if !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1]) {
                group.push(local.ids[j], (lo, hi));
            }
        }
        self.grid.cast_local(group, rays.iter().copied(), out);
    }

    /// Whether the rays test the nearby primitives rather than walk the grid.
    pub fn is_local(&self) -> bool {
        self.local.is_some()
    }
}

/// The box `[min, max]` widened by 1e-6 of its scale on every side, so that rounding in the
/// rays' and boxes' coordinates cannot put a reachable primitive outside it; `None` when it is
/// not finite or empty.
fn widened(min: Vec2, max: Vec2) -> Option<(Vec2, Vec2)> {
    let scale = min[0].abs().max(min[1].abs()).max(max[0].abs()).max(max[1].abs()).max(1.0);
    let pad = 1e-6 * scale;
    let (min, max) = ([min[0] - pad, min[1] - pad], [max[0] + pad, max[1] + pad]);
    let finite = min.iter().chain(&max).all(|v| v.is_finite());
    (finite && min[0] <= max[0] && min[1] <= max[1]).then_some((min, max))
}

/// The inverse of a ray's direction for the box and cell tests: a zero component becomes a
/// tiny one of the same sign, so they stay conservative and no 0·inf NaN can arise (the clip
/// uses the true direction).
#[inline(always)]
fn inverse(dir: Vec2) -> Vec2 {
    let tiny = |d: f64| if d == 0.0 { 1e-300_f64.copysign(d) } else { d };
    [1.0 / tiny(dir[0]), 1.0 / tiny(dir[1])]
}

impl RayGrid {
    /// Builds the grid over `(index, polygon)` pairs.
    pub fn build<'a>(polygons: impl IntoIterator<Item = (usize, &'a ConvexPolygon)>) -> RayGrid {
        let mut grid = RayGrid::default();
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for (id, polygon) in polygons {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            let start = grid.edges.len() as u32;
            for (i, (p, n)) in polygon.points().iter().zip(polygon.normals()).enumerate() {
                lo = [lo[0].min(p.x), lo[1].min(p.y)];
                hi = [hi[0].max(p.x), hi[1].max(p.y)];
                if i % 2 == 0 {
                    grid.edges.push(EdgePair::default());
                }
                if let Some(pair) = grid.edges.last_mut() {
                    let lane = i % 2;
                    (pair.px[lane], pair.py[lane], pair.nx[lane], pair.ny[lane]) = (p.x, p.y, n.x, n.y);
                }
            }
            let scale = lo[0].abs().max(lo[1].abs()).max(hi[0].abs()).max(hi[1].abs()).max(1.0);
            let pad = PAD_M * scale;
            let (lo, hi) = ([lo[0] - pad, lo[1] - pad], [hi[0] + pad, hi[1] + pad]);
            min = [min[0].min(lo[0]), min[1].min(lo[1])];
            max = [max[0].max(hi[0]), max[1].max(hi[1])];
            grid.ids.push(id as u32);
            grid.boxes.push((lo, hi));
            grid.spans.push((start, grid.edges.len() as u32));
        }
        let n = grid.ids.len();
        if n == 0 {
            return grid;
        }
        let (w, h) = (max[0] - min[0], max[1] - min[1]);
        let target = (CELLS_PER_OBSTACLE * n as f64).clamp(1.0, MAX_CELLS as f64);
        let mut cell_m = (w * h / target).sqrt().max(w.max(h) / 4096.0);
        if !(cell_m.is_finite() && cell_m > 0.0) {
            cell_m = w.max(h).max(1e-6);
        }
        let cols = ((w / cell_m).ceil() as usize).clamp(1, 4096);
        let rows = ((h / cell_m).ceil() as usize).clamp(1, 4096);
        grid.min = min;
        grid.cell_m = cell_m;
        grid.inv_cell = 1.0 / cell_m;
        grid.max = [min[0] + cols as f64 * cell_m, min[1] + rows as f64 * cell_m];
        grid.max = [grid.max[0].max(max[0]), grid.max[1].max(max[1])];
        grid.cols = cols;
        grid.rows = rows;
        // Counting sort of (cell, primitive) pairs into CSR form.
        let mut counts = vec![0u32; cols * rows + 1];
        for k in 0..n {
            let (c0, c1, r0, r1) = grid.cell_range(grid.boxes[k].0, grid.boxes[k].1);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    counts[r * cols + c + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        grid.items = vec![0; counts[cols * rows] as usize];
        for k in 0..n {
            let (c0, c1, r0, r1) = grid.cell_range(grid.boxes[k].0, grid.boxes[k].1);
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let slot = &mut fill[r * cols + c];
                    grid.items[*slot as usize] = k as u32;
                    *slot += 1;
                }
            }
        }
        grid.starts = counts;
        grid.build_entered_lists();
        if n <= BRUTE_MAX {
            grid.all = grid.columns();
        }
        grid
    }

    /// The neighbour a walk leaves to enter cell `c` the way `d` (0 to 3: a step of +1 column,
    /// −1 column, +1 row, −1 row), `None` when `c` is on that edge of the grid.
    fn entered_from(&self, d: usize, c: usize) -> Option<usize> {
        let (cols, rows) = (self.cols, self.rows);
        let (col, row) = (c % cols, c / cols);
        match d {
            0 => (col > 0).then(|| c - 1),
            1 => (col + 1 < cols).then(|| c + 1),
            2 => (row > 0).then(|| c - cols),
            _ => (row + 1 < rows).then(|| c + cols),
        }
    }

    /// [`RayGrid::entered_listed`]: each cell's list less its neighbour's, for the four ways in.
    fn build_entered_lists(&mut self) {
        let cells = self.cols * self.rows;
        let list = |c: usize| &self.items[self.starts[c] as usize..self.starts[c + 1] as usize];
        let mut starts = Vec::with_capacity(4 * cells + 1);
        let mut items = Vec::with_capacity(4 * self.items.len());
        starts.push(0);
        for d in 0..4 {
            for c in 0..cells {
                let from = self.entered_from(d, c);
                // Both lists are in build order (ascending): a merge keeps what `from` lacks.
                let before = from.map_or(&[][..], list);
                let mut j = 0;
                for &k in list(c) {
                    while j < before.len() && before[j] < k {
                        j += 1;
                    }
                    if before.get(j) != Some(&k) {
                        items.push(k);
                    }
                }
                starts.push(items.len() as u32);
            }
        }
        let listed = |&k: &u32| {
            let (lo, hi) = self.boxes[k as usize];
            Listed { lo, hi, k, span: self.spans[k as usize] }
        };
        self.listed = self.items.iter().map(listed).collect();
        self.entered_listed = items.iter().map(listed).collect();
        self.entered_starts = starts;
    }

    /// The boxes of all primitives in columns, in build order (at most [`BRUTE_MAX`]).
    fn columns(&self) -> BoxColumns {
        let mut columns = BoxColumns::default();
        for (k, &b) in self.boxes.iter().enumerate().take(BRUTE_MAX) {
            columns.push(k as u32, b);
        }
        columns
    }

    /// Column and row ranges (inclusive) of the cells the box `[lo, hi]` touches.
    fn cell_range(&self, lo: Vec2, hi: Vec2) -> (usize, usize, usize, usize) {
        (self.col(lo[0]), self.col(hi[0]), self.row(lo[1]), self.row(hi[1]))
    }

    /// The column of `x`, clamped to the grid (0 for NaN).
    #[inline(always)]
    fn col(&self, x: f64) -> usize {
        cell_index((x - self.min[0]) * self.inv_cell, self.cols)
    }

    /// The row of `y`, clamped to the grid (0 for NaN).
    #[inline(always)]
    fn row(&self, y: f64) -> usize {
        cell_index((y - self.min[1]) * self.inv_cell, self.rows)
    }

    /// Whether the grid holds no primitive.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The exact entry distance of the ray into primitive `k`, at most `best`, or infinity.
    ///
    /// [`clip_step`] over the edges, two at a time: even edges in lane 0, odd ones in lane 1,
    /// which the compiler keeps in one register each (one division for two edges), then the
    /// lanes' entries and exits combined. The largest entry and the least exit are the same
    /// values in any order; only the sign of a zero entry can depend on it (`fmax` keeps its
    /// second argument on a tie), so a zero entry, rare (an origin inside the polygon or on
    /// an edge's line), is redone edge by edge in order: the same bits as before in all cases.
    #[inline(always)]
    fn clip(&self, k: usize, origin: Vec2, dir: Vec2, best: f64) -> f64 {
        self.clip_span(self.spans[k], origin, dir, best)
    }

    /// [`RayGrid::clip`] of the primitive whose edges are `span` of `edges`.
    #[inline(always)]
    fn clip_span(&self, (start, end): (u32, u32), origin: Vec2, dir: Vec2, best: f64) -> f64 {
        let pairs = &self.edges[start as usize..end as usize];
        let mut lanes = [(0.0_f64, best); 2];
        for e in pairs {
            lanes = std::array::from_fn(|l| clip_step(lanes[l], [e.px[l], e.py[l]], [e.nx[l], e.ny[l]], origin, dir));
        }
        let (t_enter, t_exit) = (fmax(lanes[0].0, lanes[1].0), fmin(lanes[0].1, lanes[1].1));
        if t_enter == 0.0 {
            return self.clip_in_order(pairs, origin, dir, best);
        }
        if t_enter <= t_exit {
            t_enter
        } else {
            f64::INFINITY
        }
    }

    /// [`RayGrid::clip`] one edge after another, in the polygon's order.
    #[cold]
    #[inline(never)]
    fn clip_in_order(&self, pairs: &[EdgePair], origin: Vec2, dir: Vec2, best: f64) -> f64 {
        let (t_enter, t_exit) = pairs.iter().fold((0.0_f64, best), |interval, e| {
            (0..2)
                .fold(interval, |interval, l| clip_step(interval, [e.px[l], e.py[l]], [e.nx[l], e.ny[l]], origin, dir))
        });
        if t_enter <= t_exit {
            t_enter
        } else {
            f64::INFINITY
        }
    }

    /// The nearest hit of the unit ray `origin + t·dir`, `t ∈ [0, max_t]`, as
    /// `(caller's index, t)`; `t = 0` when the origin is inside a polygon.
    #[inline]
    pub fn cast_ray(&self, origin: Vec2, dir: Vec2, max_t: f64) -> Option<(usize, f64)> {
        if self.ids.is_empty() {
            return None;
        }
        self.trace(&self.prepare(origin, dir, max_t))
    }

    /// [`RayGrid::cast_ray`] for each origin and direction angle: `out[i]` the distance of the
    /// nearest hit of ray `i`, `max_t` when it hits nothing. The lengths must match (the
    /// shortest is used otherwise). Same results as one `cast_ray` per ray with the direction
    /// `[cos, sin]` of the angle from [`crate::sin_cos::sin_cos_into`], which is
    /// `libm::sincos`'s bit for bit (not std's `sin_cos`, glibc's on Linux, which may differ
    /// by an ulp and between CPUs).
    ///
    /// Rays go `BATCH` (32) at a time: first all their directions (the batch's sines and
    /// cosines in one vectorized pass) and starting cells, then their walks. The set-up, a
    /// chain of dependent divisions, conversions and loads that is the same for every ray, thus
    /// runs for independent rays back to back, where the processor overlaps them, instead of
    /// each one waiting behind the previous ray's last branch.
    pub fn cast_rays(&self, origins: &[Vec2], angles_rad: &[f64], max_t: f64, out: &mut [f64]) {
        if self.ids.is_empty() {
            out.iter_mut().for_each(|slot| *slot = max_t);
            return;
        }
        let mut prepared = [Prepared::default(); BATCH];
        let (mut sin, mut cos) = ([0.0; BATCH], [0.0; BATCH]);
        for ((origins, angles), out) in origins.chunks(BATCH).zip(angles_rad.chunks(BATCH)).zip(out.chunks_mut(BATCH)) {
            crate::sin_cos::sin_cos_into(angles, &mut sin, &mut cos);
            let directions = sin.iter().zip(&cos).take(angles.len());
            for ((slot, &origin), (&s, &c)) in prepared.iter_mut().zip(origins).zip(directions) {
                *slot = self.prepare(origin, [c, s], max_t);
            }
            for (ray, slot) in prepared.iter().zip(out.iter_mut()) {
                *slot = self.trace(ray).map_or(max_t, |(_, t)| t);
            }
        }
    }

    /// [`RayGrid::cast_ray`] for each `(origin, unit direction, max_t)` of `rays`, batched as
    /// in [`RayGrid::cast_rays`]: `out[i]` the distance of the nearest hit of ray `i`, its
    /// `max_t` when it hits nothing. Rays beyond `out.len()` are not cast.
    pub fn cast_many(&self, rays: impl IntoIterator<Item = (Vec2, Vec2, f64)>, out: &mut [f64]) {
        let mut rays = rays.into_iter();
        let mut prepared = [Prepared::default(); BATCH];
        for out in out.chunks_mut(BATCH) {
            let mut n = 0;
            for (slot, (origin, dir, max_t)) in prepared.iter_mut().zip(out.iter()).map(|(p, _)| p).zip(&mut rays) {
                *slot = self.prepare(origin, dir, max_t);
                n += 1;
            }
            for (ray, slot) in prepared[..n].iter().zip(out.iter_mut()) {
                // An empty grid takes the all-boxes path, with no box: no hit.
                *slot = self.trace(ray).map_or(ray.max_t, |(_, t)| t);
            }
        }
    }

    /// What a ray's trace needs that does not depend on what it meets.
    #[inline(always)]
    fn prepare(&self, origin: Vec2, dir: Vec2, max_t: f64) -> Prepared {
        let inv = inverse(dir);
        let mut ray = Prepared { origin, dir, inv, max_t, ..Prepared::default() };
        if self.ids.len() <= BRUTE_MAX {
            ray.boxes_entered = self.all.entered(origin, inv, max_t);
            return ray;
        }
        // An origin in the grid (the common case) starts there; `box_entry` would give 0 too.
        let inside = origin[0] >= self.min[0]
            && origin[0] <= self.max[0]
            && origin[1] >= self.min[1]
            && origin[1] <= self.max[1];
        let t_start = if inside { 0.0 } else { box_entry(self.min, self.max, origin, inv, max_t) };
        ray.misses_grid = t_start == f64::INFINITY;
        // For a ray that misses the grid `p` is NaN or infinite; `col` and `row` still give
        // cells in range, and they are never visited.
        let p = [origin[0] + t_start * dir[0], origin[1] + t_start * dir[1]];
        let (col, row) = (self.col(p[0]), self.row(p[1]));
        let step_col = inv[0] >= 0.0;
        let step_row = inv[1] >= 0.0;
        // Where the ray leaves the first cell across a column and a row line, and how much
        // farther each next line is (Amanatides & Woo). Summing the steps drifts by ulps of
        // the world's size over a walk, far below the 1e-9 m padding of the boxes listed in
        // the cells, so a cell seen a hair early or late cannot lose an obstacle.
        // Cell counts are at most 4096: exact in i64 and f64.
        let edge_x = self.min[0] + (col as i64 + i64::from(step_col)) as f64 * self.cell_m;
        let edge_y = self.min[1] + (row as i64 + i64::from(step_row)) as f64 * self.cell_m;
        ray.cell = [col, row];
        let cell = row * self.cols + col;
        ray.first = (self.starts[cell], self.starts[cell + 1]);
        ray.step = [if step_col { 1 } else { usize::MAX }, if step_row { 1 } else { usize::MAX }];
        let cells = self.cols * self.rows;
        ray.entered = [if step_col { 0 } else { cells }, if step_row { 2 * cells } else { 3 * cells }];
        ray.t_edge = [(edge_x - origin[0]) * inv[0], (edge_y - origin[1]) * inv[1]];
        ray.dt_edge = [self.cell_m * inv[0].abs(), self.cell_m * inv[1].abs()];
        ray
    }

    /// The nearest hit of a prepared ray (of a non-empty grid).
    #[inline(always)]
    fn trace(&self, ray: &Prepared) -> Option<(usize, f64)> {
        let Prepared { origin, dir, inv, max_t, .. } = *ray;
        if self.ids.len() <= BRUTE_MAX {
            // The boxes the ray enters within `max_t`, found in `prepare`, in build order.
            let mut best = max_t;
            let mut hit = u32::MAX;
            let mut mask = ray.boxes_entered;
            while mask != 0 {
                let bit = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let k = bit as u32;
                let t = self.clip(bit, origin, dir, best);
                if t < best || (t == best && hit == u32::MAX) {
                    best = t;
                    hit = k;
                }
            }
            return (hit != u32::MAX).then(|| (self.ids[hit as usize] as usize, best));
        }
        if ray.misses_grid {
            return None;
        }
        let ([mut col, mut row], [col_step, row_step]) = (ray.cell, ray.step);
        let ([mut tx, mut ty], [dtx, dty]) = (ray.t_edge, ray.dt_edge);
        let mut best = max_t;
        let mut hit = u32::MAX;
        // The first cell's whole list, then each next cell's without its predecessor's: every
        // primitive is met once.
        let mut list = &self.listed[ray.first.0 as usize..ray.first.1 as usize];
        let [entered_col, entered_row] = ray.entered;
        loop {
            for &Listed { lo, hi, k, span } in list {
                if !box_hit(lo, hi, origin, inv, best) {
                    continue;
                }
                let t = self.clip_span(span, origin, dir, best);
                if t < best || (t == best && hit == u32::MAX) {
                    best = t;
                    hit = k;
                }
            }
            // Step to the neighbour across the nearer edge with selects, not branches: which
            // edge comes first follows no pattern the predictor could learn. A step off the
            // grid's low side wraps to `usize::MAX`, off either side it fails the bounds test.
            let across_col = tx <= ty;
            if (if across_col { tx } else { ty }) > best {
                break;
            }
            col = col.wrapping_add(if across_col { col_step } else { 0 });
            row = row.wrapping_add(if across_col { 0 } else { row_step });
            tx += if across_col { dtx } else { 0.0 };
            ty += if across_col { 0.0 } else { dty };
            if col >= self.cols || row >= self.rows {
                break;
            }
            let at = row * self.cols + col + if across_col { entered_col } else { entered_row };
            list = &self.entered_listed[self.entered_starts[at] as usize..self.entered_starts[at + 1] as usize];
        }
        (hit != u32::MAX).then(|| (self.ids[hit as usize] as usize, best))
    }

    /// [`RayGrid::cast_many`] against the primitives of `local` alone.
    fn cast_local(&self, local: &BoxColumns, rays: impl IntoIterator<Item = (Vec2, Vec2, f64)>, out: &mut [f64]) {
        for (slot, (origin, dir, max_t)) in out.iter_mut().zip(rays) {
            let mut mask = local.entered(origin, inverse(dir), max_t);
            let mut best = max_t;
            while mask != 0 {
                let j = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let t = self.clip(local.ids[j] as usize, origin, dir, best);
                if t < best {
                    best = t;
                }
            }
            *slot = best;
        }
    }

    /// The primitives that rays within `reach_m` of `center` can meet, for [`Nearby::cast_many`]:
    /// those whose padded box overlaps the square of half-side `reach_m` (plus a margin of
    /// 1e-6 of the scale for rounding) about `center`, in build order, as [`BoxColumns`]. When
    /// there are more than [`BRUTE_MAX`] of them, the cells the square touches list more than
    /// [`NEARBY_MAX_LISTED`] entries, or the grid has more than 64 × [`NEARBY_SEEN_WORDS`]
    /// primitives, the rays walk the whole grid instead.
    ///
    /// A Nomad 200 scan is such a set of rays: all start on the sensor ring and end within the
    /// sonar range. In the experiment's worlds (36 m × 36 m, 28 to 67 obstacles, cells about
    /// 6 m wide listing several obstacles each) the square around a robot holds a handful, and
    /// the 1.1 m one of its IR rays one or two, where the walk tested every box listed in the
    /// cells it crossed.
    pub fn nearby(&self, center: Vec2, reach_m: f64) -> Nearby<'_> {
        let (min, max) = ([center[0] - reach_m, center[1] - reach_m], [center[0] + reach_m, center[1] + reach_m]);
        Nearby { grid: self, local: self.local(min, max), group: BoxColumns::default() }
    }

    /// The primitives whose padded box overlaps `[min, max]` widened by the rounding margin
    /// [`widened`], or `None` when they are too many for [`BoxColumns`] (see [`RayGrid::nearby`]).
    fn local(&self, min: Vec2, max: Vec2) -> Option<BoxColumns> {
        let n = self.ids.len();
        if n == 0 || n > 64 * NEARBY_SEEN_WORDS {
            return None;
        }
        let (min, max) = widened(min, max)?;
        let mut columns = BoxColumns::default();
        if max[0] < self.min[0] || max[1] < self.min[1] || min[0] > self.max[0] || min[1] > self.max[1] {
            return Some(columns);
        }
        // The square's cells cover every primitive box that overlaps it: the cells of a box
        // and of the square come from the same rounding, which is monotone.
        let (c0, c1, r0, r1) = self.cell_range(min, max);
        let mut seen = [0u64; NEARBY_SEEN_WORDS];
        let mut listed = 0;
        for r in r0..=r1 {
            for c in c0..=c1 {
                let cell = r * self.cols + c;
                let list = &self.items[self.starts[cell] as usize..self.starts[cell + 1] as usize];
                listed += list.len();
                if listed > NEARBY_MAX_LISTED {
                    return None;
                }
                for &k in list {
                    let (lo, hi) = self.boxes[k as usize];
                    if !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1]) {
                        seen[k as usize / 64] |= 1 << (k % 64);
                    }
                }
            }
        }
        for (w, &word) in seen.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let k = w * 64 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if columns.count == BRUTE_MAX {
                    return None;
                }
                columns.push(k as u32, self.boxes[k]);
            }
        }
        Some(columns)
    }

    /// Calls `visit` once with the caller's index of every primitive whose (padded) bounding
    /// box overlaps the box `[min, max]`, in the order the primitives were given to
    /// [`RayGrid::build`].
    pub fn for_each_overlap(&self, min: Vec2, max: Vec2, mut visit: impl FnMut(usize)) {
        if self.ids.is_empty()
            || max[0] < self.min[0]
            || max[1] < self.min[1]
            || min[0] > self.max[0]
            || min[1] > self.max[1]
        {
            return;
        }
        let (c0, c1, r0, r1) = self.cell_range(min, max);
        if c0 == c1 && r0 == r1 {
            // One cell (the common case of a robot-sized query): its list is already in build
            // order without repeats, so no collecting and sorting.
            let cell = r0 * self.cols + c0;
            for &k in &self.items[self.starts[cell] as usize..self.starts[cell + 1] as usize] {
                let (lo, hi) = self.boxes[k as usize];
                if !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1]) {
                    visit(self.ids[k as usize] as usize);
                }
            }
            return;
        }
        let mut found: Vec<u32> = Vec::new();
        for r in r0..=r1 {
            for c in c0..=c1 {
                let cell = r * self.cols + c;
                for &k in &self.items[self.starts[cell] as usize..self.starts[cell + 1] as usize] {
                    let (lo, hi) = self.boxes[k as usize];
                    if !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1]) {
                        found.push(k);
                    }
                }
            }
        }
        found.sort_unstable();
        found.dedup();
        for k in found {
            visit(self.ids[k as usize] as usize);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{box_polygon, convex_polygon, ray_polygon};
    use crate::rng::Rng;

    fn random_world(rng: &mut Rng, n: usize, extent: f64) -> Vec<ConvexPolygon> {
        (0..n)
            .map(|i| {
                let (x, y) = (rng.uniform(0.0, extent), rng.uniform(0.0, extent));
                if i % 3 == 0 {
                    let r = rng.uniform(0.05, 1.5);
                    let pts: Vec<Vec2> = (0..5)
                        .map(|k| {
                            let a = k as f64 * std::f64::consts::TAU / 5.0 + 0.3;
                            [x + r * a.cos(), y + r * a.sin()]
                        })
                        .collect();
                    convex_polygon("v", &pts).unwrap()
                } else {
                    // Boxes on a 0.25 m lattice, so rays run exactly along edges and cell lines.
                    let (x, y) = ((x * 4.0).round() / 4.0, (y * 4.0).round() / 4.0);
                    box_polygon(x, y, x + 0.25 * (1 + i % 7) as f64, y + 0.25 * (1 + i % 3) as f64).unwrap()
                }
            })
            .collect()
    }

    #[test]
    fn matches_a_linear_scan() {
        let mut rng = Rng::new(3);
        for (n, extent) in [(1, 5.0), (7, 10.0), (300, 50.0), (2000, 40.0)] {
            let polys = random_world(&mut rng, n, extent);
            let grid = RayGrid::build(polys.iter().enumerate());
            for i in 0..5_000 {
                let mut o = [rng.uniform(-5.0, extent + 5.0), rng.uniform(-5.0, extent + 5.0)];
                let d = if i % 4 == 0 {
                    // Axis-aligned rays from lattice points: along edges and cell lines.
                    o = [(o[0] * 4.0).round() / 4.0, (o[1] * 4.0).round() / 4.0];
                    [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]][i / 4 % 4]
                } else {
                    let a = rng.uniform(0.0, std::f64::consts::TAU);
                    [a.cos(), a.sin()]
                };
                let expect = polys
                    .iter()
                    .enumerate()
                    .filter_map(|(k, p)| ray_polygon(p, o, d, 20.0).map(|t| (t, k)))
                    .fold(f64::INFINITY, |acc, (t, _)| acc.min(t));
                let got = grid.cast_ray(o, d, 20.0).map_or(f64::INFINITY, |h| h.1);
                assert_eq!(got, expect, "n {n}, ray {i} from {o:?} dir {d:?}");
            }
        }
    }

    #[test]
    fn batches_equal_single_rays() {
        let mut rng = Rng::new(5);
        for (n, extent) in [(0, 5.0), (7, 10.0), (300, 50.0)] {
            let polys = random_world(&mut rng, n, extent);
            let grid = RayGrid::build(polys.iter().enumerate());
            // Not a multiple of the batch size; some origins outside the grid, some inside boxes.
            let origins: Vec<Vec2> =
                (0..1001).map(|_| [rng.uniform(-5.0, extent + 5.0), rng.uniform(-5.0, extent + 5.0)]).collect();
            let angles: Vec<f64> = (0..1001).map(|_| rng.uniform(-4.0, 4.0)).collect();
            let mut out = vec![f64::NAN; origins.len()];
            grid.cast_rays(&origins, &angles, 20.0, &mut out);
            for ((&o, &a), &got) in origins.iter().zip(&angles).zip(&out) {
                let (s, c) = libm::sincos(a);
                let expect = grid.cast_ray(o, [c, s], 20.0).map_or(20.0, |h| h.1);
                assert_eq!(got.to_bits(), expect.to_bits(), "n {n}, ray from {o:?} at {a}");
            }
        }
    }

    /// Rays within `reach` of `center`, some from inside boxes, some along lattice lines (the
    /// boxes sit on a 0.25 m lattice), some ending exactly at the reach.
    fn rays_near(rng: &mut Rng, center: Vec2, reach: f64, count: usize) -> Vec<(Vec2, Vec2, f64)> {
        (0..count)
            .map(|i| {
                let (r, a) = (rng.uniform(0.0, 0.3 * reach), rng.uniform(-4.0, 4.0));
                let mut origin = [center[0] + r * a.cos(), center[1] + r * a.sin()];
                if i % 7 == 0 {
                    origin = [(origin[0] * 4.0).round() / 4.0, origin[1]];
                }
                let angle =
                    if i % 5 == 0 { (i % 4) as f64 * std::f64::consts::FRAC_PI_2 } else { rng.uniform(-4.0, 4.0) };
                let dir = if i % 5 == 0 {
                    [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]][i % 4]
                } else {
                    [angle.cos(), angle.sin()]
                };
                let max_t = if i % 3 == 0 { reach - r } else { rng.uniform(0.0, reach - r) };
                (origin, dir, max_t)
            })
            .collect()
    }

    #[test]
    fn nearby_rays_match_the_grid_walk() {
        let mut rng = Rng::new(11);
        let mut local_casts = 0;
        for (n, extent) in [(0, 5.0), (7, 10.0), (60, 36.0), (300, 50.0)] {
            let polys = random_world(&mut rng, n, extent);
            let grid = RayGrid::build(polys.iter().enumerate());
            for trial in 0..40 {
                let center = [rng.uniform(-2.0, extent + 2.0), rng.uniform(-2.0, extent + 2.0)];
                let reach = [0.5, 1.2, 3.0, 6.7, 15.0][trial % 5];
                let rays = rays_near(&mut rng, center, reach, 97);
                let mut walk = vec![f64::NAN; rays.len()];
                grid.cast_many(rays.iter().copied(), &mut walk);
                let mut near = grid.nearby(center, reach);
                local_casts += usize::from(near.is_local());
                let mut got = vec![f64::NAN; rays.len()];
                near.cast_many(rays.iter().copied(), &mut got);
                // In groups of 4 rays, each in the box of its rays' origins and ends.
                let mut grouped = vec![f64::NAN; rays.len()];
                for (group, out) in rays.chunks(4).zip(grouped.chunks_mut(4)) {
                    near.cast_group(group, out);
                }
                for (i, &expect) in walk.iter().enumerate() {
                    // Equal as numbers: an origin inside two primitives may read 0 or -0.
                    assert_eq!(got[i], expect, "n {n}, centre {center:?}, reach {reach}, ray {:?}", rays[i]);
                    assert_eq!(
                        grouped[i], expect,
                        "grouped: n {n}, centre {center:?}, reach {reach}, ray {:?}",
                        rays[i]
                    );
                }
            }
        }
        // Most of the sets were small enough to test the boxes directly, not all.
        assert!(local_casts > 40, "{local_casts} local sets");
        assert!(local_casts < 160, "{local_casts} local sets");
    }

    #[test]
    fn entered_lists_are_the_cell_lists_less_the_neighbours() {
        let mut rng = Rng::new(13);
        for (n, extent) in [(40, 10.0), (300, 50.0)] {
            let polys = random_world(&mut rng, n, extent);
            let grid = RayGrid::build(polys.iter().enumerate());
            let cells = grid.cols * grid.rows;
            assert!(cells > 4, "{cells} cells");
            let list = |c: usize| grid.items[grid.starts[c] as usize..grid.starts[c + 1] as usize].to_vec();
            let mut dropped = 0;
            for d in 0..4 {
                for c in 0..cells {
                    let before = grid.entered_from(d, c).map(list).unwrap_or_default();
                    let expect: Vec<u32> = list(c).into_iter().filter(|k| !before.contains(k)).collect();
                    let at = d * cells + c;
                    let entered =
                        &grid.entered_listed[grid.entered_starts[at] as usize..grid.entered_starts[at + 1] as usize];
                    let got: Vec<u32> = entered.iter().map(|l| l.k).collect();
                    assert_eq!(got, expect, "n {n}, direction {d}, cell {c}");
                    // Each entry carries its primitive's box and edge span.
                    assert!(entered
                        .iter()
                        .all(|l| (l.lo, l.hi) == grid.boxes[l.k as usize] && l.span == grid.spans[l.k as usize]));
                    dropped += list(c).len() - got.len();
                }
            }
            // Obstacles spanning cells exist, so the lists do drop some.
            assert!(dropped > 0);
        }
    }

    #[test]
    fn overlap_query_finds_exactly_the_overlapping_boxes() {
        let mut rng = Rng::new(4);
        let polys = random_world(&mut rng, 200, 20.0);
        let grid = RayGrid::build(polys.iter().enumerate());
        for _ in 0..500 {
            let c = [rng.uniform(-2.0, 22.0), rng.uniform(-2.0, 22.0)];
            let (min, max) = ([c[0] - 0.7, c[1] - 0.7], [c[0] + 0.7, c[1] + 0.7]);
            let mut got = Vec::new();
            grid.for_each_overlap(min, max, |i| got.push(i));
            let expect: Vec<usize> = (0..polys.len())
                .filter(|&k| {
                    let (lo, hi) = grid.boxes[k];
                    !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1])
                })
                .collect();
            assert_eq!(got, expect);
        }
    }

    #[test]
    fn rays_parallel_to_edges() {
        // One box (the all-boxes path) and 40 (the grid), the box [1, 3] × [-1, 1] first.
        for extra in [0, 39] {
            let mut polys = vec![box_polygon(1.0, -1.0, 3.0, 1.0).unwrap()];
            polys.extend((0..extra).map(|i| {
                let x = 10.0 + i as f64;
                box_polygon(x, 10.0, x + 0.5, 10.5).unwrap()
            }));
            let grid = RayGrid::build(polys.iter().enumerate());
            let hit = |o: Vec2, d: Vec2| grid.cast_ray(o, d, 10.0).map(|h| h.1);
            // Along the top and bottom edges' lines, also with a negative zero component.
            assert_eq!(hit([0.0, 1.0], [1.0, 0.0]), Some(1.0));
            assert_eq!(hit([0.0, 1.0], [1.0, -0.0]), Some(1.0));
            assert_eq!(hit([0.0, -1.0], [1.0, 0.0]), Some(1.0));
            assert_eq!(hit([4.0, -1.0], [-1.0, -0.0]), Some(1.0));
            // Parallel and just outside: a miss, on either side, whatever the zero's sign.
            assert_eq!(hit([0.0, 1.0 + 1e-12], [1.0, 0.0]), None);
            assert_eq!(hit([0.0, -1.0 - 1e-12], [1.0, -0.0]), None);
            assert_eq!(hit([0.5, 2.0], [0.0, -1.0]), None);
            assert_eq!(hit([3.5, -2.0], [-0.0, 1.0]), None);
            // Parallel and inside the slab: the face across, or 0 from inside.
            assert_eq!(hit([2.0, 3.0], [0.0, -1.0]), Some(2.0));
            assert_eq!(hit([2.0, 0.5], [-0.0, 1.0]), Some(0.0));
        }
    }

    #[test]
    fn origins_on_edge_lines_match_the_reference_bit_for_bit() {
        // A zero entry (an origin on an edge's line or inside) is where the order of the
        // clip's edges could show, in the sign of the zero: the reference's, edge by edge.
        let mut rng = Rng::new(9);
        let hexagon: Vec<Vec2> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 6.0;
                [2.0 + a.cos(), 2.0 + a.sin()]
            })
            .collect();
        let pentagon: Vec<Vec2> = (0..5)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 5.0 + 0.1;
                [2.0 + a.cos(), 2.0 + a.sin()]
            })
            .collect();
        let shapes = [
            box_polygon(1.0, -1.0, 3.0, 1.0).unwrap(),
            convex_polygon("h", &hexagon).unwrap(),
            convex_polygon("p", &pentagon).unwrap(),
        ];
        for poly in &shapes {
            let grid = RayGrid::build([(0, poly)]);
            let pts = poly.points();
            let mut zeros = 0;
            for i in 0..4000 {
                // A point of an edge, its vertices included, or of the edge's line beyond it.
                let (a, b) = (pts[i % pts.len()], pts[(i + 1) % pts.len()]);
                let s = [0.0, 1.0, 0.5, rng.uniform(-0.5, 1.5)][i / pts.len() % 4];
                let o = [a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)];
                let ang = [0.0, 1.0, 2.0, 3.0, -1.0, -2.0, rng.uniform(-4.0, 4.0)][i % 7] * std::f64::consts::FRAC_PI_2;
                let d = [ang.cos(), ang.sin()];
                let want = ray_polygon(poly, o, d, 10.0);
                let got = grid.cast_ray(o, d, 10.0).map(|h| h.1);
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "ray {i} from {o:?} dir {d:?}");
                zeros += usize::from(want == Some(0.0));
            }
            assert!(zeros > 100, "only {zeros} zero entries");
        }
    }

    #[test]
    fn empty_grid_hits_nothing() {
        let grid = RayGrid::build(std::iter::empty());
        assert!(grid.is_empty());
        assert_eq!(grid.cast_ray([0.0, 0.0], [1.0, 0.0], 5.0), None);
    }
}
