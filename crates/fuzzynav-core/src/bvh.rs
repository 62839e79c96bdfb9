//! The acceleration structure over a world's obstacles: a flat binary bounding-volume
//! hierarchy (SAH-built, near-child-first traversal), specialised for 2-D rays.
//!
//! Why not parry2d's own `Bvh`: its generic best-first traversal measured 1.8 M rays/s on 200
//! obstacles (criterion, `benches/cast_rays.rs`), far from the 10 M rays/s the sensors need.
//! This tree keeps each leaf's edge half-planes inline, in leaf order, so a ray touches only
//! contiguous memory, and tests node boxes with a precomputed inverse direction.
//!
//! Exactness: node boxes only prune, and are padded so that they can never reject a ray that
//! reaches the obstacle (a zero direction component is replaced by a tiny one in the box
//! test only); the distance itself is the exact clip of [`crate::geometry::ray_polygon`]'s
//! half-plane formula against the obstacle's edges.

use parry2d_f64::shape::ConvexPolygon;

use crate::geometry::Vec2;

/// An edge's half-plane: points `x` with `n·(x − p) ≤ 0` are on the obstacle's side.
#[derive(Clone, Copy, Debug)]
struct HalfPlane {
    p: Vec2,
    n: Vec2,
}

/// An inner node: the boxes of its two children side by side (so both are tested at once,
/// two lanes of one vector operation), and the children themselves. A child is another inner
/// node, a primitive (`LEAF | k`, `k` in leaf order), or [`EMPTY`] (with an empty box).
#[derive(Clone, Copy, Debug)]
struct Node {
    min_x: [f64; 2],
    min_y: [f64; 2],
    max_x: [f64; 2],
    max_y: [f64; 2],
    child: [u32; 2],
}

const LEAF: u32 = 1 << 31;
const EMPTY: u32 = u32::MAX;
const STACK: usize = 64;

/// The traversal stack of [`Bvh::cast_ray`], made once and reused across rays (zeroing it per
/// ray would cost more than a short ray's traversal).
#[derive(Clone, Debug)]
pub struct RayStack([(u32, f64); STACK]);

impl Default for RayStack {
    fn default() -> Self {
        RayStack([(0, 0.0); STACK])
    }
}

/// A hierarchy over a set of convex polygons, each identified by the caller's index.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// Caller's index of each primitive, in leaf order.
    ids: Vec<u32>,
    /// Padded bounding box of each primitive, in leaf order.
    boxes: Vec<(Vec2, Vec2)>,
    /// `edges[spans[k].0 .. spans[k].1]` are the half-planes of primitive `k` (leaf order).
    spans: Vec<(u32, u32)>,
    edges: Vec<HalfPlane>,
}

/// `max` for values known not to be NaN (a single `maxsd`, unlike `f64::max`).
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// `min` for values known not to be NaN.
#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

fn pad(min: Vec2, max: Vec2) -> (Vec2, Vec2) {
    let scale = min[0].abs().max(min[1].abs()).max(max[0].abs()).max(max[1].abs()).max(1.0);
    let e = scale * 1e-12;
    ([min[0] - e, min[1] - e], [max[0] + e, max[1] + e])
}

fn bounds_of(polygon: &ConvexPolygon) -> (Vec2, Vec2) {
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for p in polygon.points() {
        min = [min[0].min(p.x), min[1].min(p.y)];
        max = [max[0].max(p.x), max[1].max(p.y)];
    }
    pad(min, max)
}

fn union(items: &[Item<'_>]) -> (Vec2, Vec2) {
    let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for it in items {
        min = [min[0].min(it.min[0]), min[1].min(it.min[1])];
        max = [max[0].max(it.max[0]), max[1].max(it.max[1])];
    }
    (min, max)
}

/// The 2-D analogue of a box's surface area: half its perimeter.
fn half_perimeter(min: Vec2, max: Vec2) -> f64 {
    (max[0] - min[0]) + (max[1] - min[1])
}

struct Item<'a> {
    id: u32,
    polygon: &'a ConvexPolygon,
    min: Vec2,
    max: Vec2,
    centre: Vec2,
}

/// Per-ray constants of the box test.
struct RaySetup {
    origin: Vec2,
    inv: Vec2,
    x_positive: bool,
    y_positive: bool,
}

impl RaySetup {
    fn new(origin: Vec2, dir: Vec2) -> Self {
        // A zero component becomes a tiny one of the same sign, in the box test only: the box
        // test stays conservative and no 0·inf NaN can arise.
        let tiny = |d: f64| if d == 0.0 { 1e-300_f64.copysign(d) } else { d };
        let inv = [1.0 / tiny(dir[0]), 1.0 / tiny(dir[1])];
        RaySetup { origin, inv, x_positive: inv[0] >= 0.0, y_positive: inv[1] >= 0.0 }
    }

    /// Entry distances into both child boxes of `node` (infinity for a miss within `best`).
    #[inline(always)]
    fn enter(&self, node: &Node, best: f64) -> [f64; 2] {
        let (near_x, far_x) = if self.x_positive { (&node.min_x, &node.max_x) } else { (&node.max_x, &node.min_x) };
        let (near_y, far_y) = if self.y_positive { (&node.min_y, &node.max_y) } else { (&node.max_y, &node.min_y) };
        let mut t = [0.0; 2];
        for j in 0..2 {
            let tx_in = (near_x[j] - self.origin[0]) * self.inv[0];
            let ty_in = (near_y[j] - self.origin[1]) * self.inv[1];
            let tx_out = (far_x[j] - self.origin[0]) * self.inv[0];
            let ty_out = (far_y[j] - self.origin[1]) * self.inv[1];
            let t_in = fmax(fmax(tx_in, ty_in), 0.0);
            let t_out = fmin(fmin(tx_out, ty_out), best);
            t[j] = if t_in <= t_out { t_in } else { f64::INFINITY };
        }
        t
    }
}

impl Bvh {
    /// Builds the hierarchy over `(index, polygon)` pairs.
    pub fn build<'a>(polygons: impl IntoIterator<Item = (usize, &'a ConvexPolygon)>) -> Bvh {
        let mut items: Vec<Item> = polygons
            .into_iter()
            .map(|(id, polygon)| {
                let (min, max) = bounds_of(polygon);
                let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
                Item { id: id as u32, polygon, min, max, centre }
            })
            .collect();
        let mut bvh = Bvh::default();
        if items.is_empty() {
            return bvh;
        }
        bvh.nodes.push(Node {
            min_x: [f64::INFINITY; 2],
            min_y: [f64::INFINITY; 2],
            max_x: [f64::NEG_INFINITY; 2],
            max_y: [f64::NEG_INFINITY; 2],
            child: [EMPTY; 2],
        });
        if items.len() == 1 {
            let (min, max) = (items[0].min, items[0].max);
            bvh.set_child(0, 0, min, max, LEAF);
        } else {
            bvh.split(0, &mut items, 0);
        }
        for it in &items {
            let start = bvh.edges.len() as u32;
            for (p, n) in it.polygon.points().iter().zip(it.polygon.normals()) {
                bvh.edges.push(HalfPlane { p: [p.x, p.y], n: [n.x, n.y] });
            }
            bvh.spans.push((start, bvh.edges.len() as u32));
            bvh.ids.push(it.id);
            bvh.boxes.push((it.min, it.max));
        }
        bvh
    }

    fn set_child(&mut self, node: usize, side: usize, min: Vec2, max: Vec2, child: u32) {
        let n = &mut self.nodes[node];
        n.min_x[side] = min[0];
        n.min_y[side] = min[1];
        n.max_x[side] = max[0];
        n.max_y[side] = max[1];
        n.child[side] = child;
    }

    /// Splits `items` (at leaf-order offset `offset`, at least 2 of them) between the two
    /// children of inner node `node` by the surface-area heuristic over sorted centroids.
    fn split(&mut self, node: usize, items: &mut [Item<'_>], offset: usize) {
        let n = items.len();
        let mut best = (f64::INFINITY, 0usize, 1usize);
        let mut right_cost = vec![0.0; n];
        for axis in 0..2 {
            items.sort_by(|a, b| a.centre[axis].total_cmp(&b.centre[axis]));
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for i in (1..n).rev() {
                let it = &items[i];
                lo = [lo[0].min(it.min[0]), lo[1].min(it.min[1])];
                hi = [hi[0].max(it.max[0]), hi[1].max(it.max[1])];
                right_cost[i] = half_perimeter(lo, hi) * (n - i) as f64;
            }
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for i in 1..n {
                let it = &items[i - 1];
                lo = [lo[0].min(it.min[0]), lo[1].min(it.min[1])];
                hi = [hi[0].max(it.max[0]), hi[1].max(it.max[1])];
                let cost = half_perimeter(lo, hi) * i as f64 + right_cost[i];
                if cost < best.0 {
                    best = (cost, axis, i);
                }
            }
        }
        let (_, axis, mid) = best;
        items.sort_by(|a, b| a.centre[axis].total_cmp(&b.centre[axis]));
        let (left, right) = items.split_at_mut(mid);
        for (side, part, at) in [(0, left, offset), (1, right, offset + mid)] {
            let (min, max) = union(part);
            if part.len() == 1 {
                self.set_child(node, side, min, max, LEAF | at as u32);
            } else {
                let child = self.nodes.len();
                self.nodes.push(self.nodes[0]);
                self.nodes[child].child = [EMPTY; 2];
                self.set_child(node, side, min, max, child as u32);
                self.split(child, part, at);
            }
        }
    }

    /// Whether the tree holds no primitive.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The exact entry distance of the ray into primitive `k` (leaf order), at most `best`,
    /// or infinity.
    #[inline(always)]
    fn clip(&self, k: usize, origin: Vec2, dir: Vec2, best: f64) -> f64 {
        let (start, end) = self.spans[k];
        let mut t_enter = 0.0_f64;
        let mut t_exit = best;
        for h in &self.edges[start as usize..end as usize] {
            let num = h.n[0] * (h.p[0] - origin[0]) + h.n[1] * (h.p[1] - origin[1]);
            let den = h.n[0] * dir[0] + h.n[1] * dir[1];
            if den == 0.0 {
                if num < 0.0 {
                    return f64::INFINITY;
                }
                continue;
            }
            let t = num / den;
            if den < 0.0 {
                t_enter = fmax(t_enter, t);
            } else {
                t_exit = fmin(t_exit, t);
            }
        }
        if t_enter <= t_exit {
            t_enter
        } else {
            f64::INFINITY
        }
    }

    /// The nearest hit of the unit ray `origin + t·dir`, `t ∈ [0, max_t]`, as
    /// `(caller's index, t)`; `t = 0` when the origin is inside a polygon.
    #[inline]
    pub fn cast_ray(&self, stack: &mut RayStack, origin: Vec2, dir: Vec2, max_t: f64) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let ray = RaySetup::new(origin, dir);
        let mut best = max_t;
        let mut hit = u32::MAX;
        let stack = &mut stack.0;
        let mut top = 0usize;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            let t = ray.enter(n, best);
            let order = if t[1] < t[0] { [1, 0] } else { [0, 1] };
            let mut next = None;
            for side in order {
                if t[side] > best {
                    continue;
                }
                let child = n.child[side];
                if child & LEAF != 0 {
                    let k = (child & !LEAF) as usize;
                    let tk = self.clip(k, origin, dir, best);
                    if tk < best || (tk == best && hit == u32::MAX) {
                        best = tk;
                        hit = k as u32;
                    }
                } else if next.is_none() {
                    next = Some(child as usize);
                } else if top < STACK {
                    stack[top] = (child, t[side]);
                    top += 1;
                } else {
                    return self.cast_ray_linear(origin, dir, max_t);
                }
            }
            node = match next {
                Some(child) => child,
                None => loop {
                    if top == 0 {
                        return (hit != u32::MAX).then(|| (self.ids[hit as usize] as usize, best));
                    }
                    top -= 1;
                    let (candidate, t_in) = stack[top];
                    if t_in <= best {
                        break candidate as usize;
                    }
                },
            };
        }
    }

    /// The same answer as [`Bvh::cast_ray`] by testing every primitive (for trees deeper than
    /// the traversal stack, which only a degenerate input can build).
    fn cast_ray_linear(&self, origin: Vec2, dir: Vec2, max_t: f64) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for k in 0..self.ids.len() {
            let t = self.clip(k, origin, dir, best.map_or(max_t, |b| b.1));
            if t <= max_t && best.is_none_or(|b| t < b.1) {
                best = Some((self.ids[k] as usize, t));
            }
        }
        best
    }

    /// Calls `visit` with the caller's index of every primitive whose (padded) bounding box
    /// overlaps the box `[min, max]`.
    pub fn for_each_overlap(&self, min: Vec2, max: Vec2, mut visit: impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i];
            for side in 0..2 {
                let apart = n.max_x[side] < min[0]
                    || n.min_x[side] > max[0]
                    || n.max_y[side] < min[1]
                    || n.min_y[side] > max[1];
                let child = n.child[side];
                if apart || child == EMPTY {
                    continue;
                }
                if child & LEAF != 0 {
                    visit(self.ids[(child & !LEAF) as usize] as usize);
                } else {
                    stack.push(child as usize);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{box_polygon, ray_polygon};
    use crate::rng::Rng;

    #[test]
    fn matches_a_linear_scan_on_random_boxes() {
        let mut rng = Rng::new(3);
        let polys: Vec<ConvexPolygon> = (0..300)
            .map(|_| {
                let (x, y) = (rng.uniform(0.0, 50.0), rng.uniform(0.0, 50.0));
                box_polygon(x, y, x + rng.uniform(0.01, 3.0), y + rng.uniform(0.01, 3.0)).unwrap()
            })
            .collect();
        let bvh = Bvh::build(polys.iter().enumerate());
        for i in 0..20_000 {
            let o = [rng.uniform(-5.0, 55.0), rng.uniform(-5.0, 55.0)];
            // Every 10th ray is axis-aligned, to exercise the zero-component path.
            let a = if i % 10 == 0 { (i / 10 % 4) as f64 * std::f64::consts::FRAC_PI_2 } else { rng.uniform(0.0, 7.0) };
            let d = if i % 10 == 0 { [a.cos().round(), a.sin().round()] } else { [a.cos(), a.sin()] };
            let expect = polys.iter().filter_map(|p| ray_polygon(p, o, d, 20.0)).fold(f64::INFINITY, f64::min);
            let got = bvh.cast_ray(&mut RayStack::default(), o, d, 20.0).map_or(f64::INFINITY, |h| h.1);
            assert_eq!(got, expect, "ray {i} from {o:?} dir {d:?}");
        }
    }

    #[test]
    fn overlap_query_finds_exactly_the_overlapping_boxes() {
        let mut rng = Rng::new(4);
        let polys: Vec<ConvexPolygon> = (0..200)
            .map(|_| {
                let (x, y) = (rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0));
                box_polygon(x, y, x + 1.0, y + 0.5).unwrap()
            })
            .collect();
        let bvh = Bvh::build(polys.iter().enumerate());
        for _ in 0..500 {
            let c = [rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0)];
            let (min, max) = ([c[0] - 0.7, c[1] - 0.7], [c[0] + 0.7, c[1] + 0.7]);
            let mut got = Vec::new();
            bvh.for_each_overlap(min, max, |i| got.push(i));
            got.sort();
            let expect: Vec<usize> = polys
                .iter()
                .enumerate()
                .filter(|(_, p)| {
                    let (lo, hi) = bounds_of(p);
                    !(hi[0] < min[0] || lo[0] > max[0] || hi[1] < min[1] || lo[1] > max[1])
                })
                .map(|(i, _)| i)
                .collect();
            assert_eq!(got, expect);
        }
    }

    #[test]
    fn empty_tree_hits_nothing() {
        let bvh = Bvh::build(std::iter::empty());
        assert!(bvh.is_empty());
        assert_eq!(bvh.cast_ray(&mut RayStack::default(), [0.0, 0.0], [1.0, 0.0], 5.0), None);
    }
}
