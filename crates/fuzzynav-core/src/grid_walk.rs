//! Exact traversal of the grid cells a line segment passes through (Amanatides & Woo, 1987).
//!
//! Coordinates are in cell units: `[x, y]` with x along columns and y along rows, so cell
//! (row r, col c) covers `[c, c + 1) × [r, r + 1)`; a caller converts world metres with
//! `(x − origin_x) / cell_m`. The walk visits cells in order from the first end point to the
//! second. Where the segment passes exactly through a cell corner, both cells beside the corner
//! are visited too (a conservative "supercover" at corners), so a segment that a visibility test
//! accepts never slips diagonally between two blocked cells. Cells outside the grid are not
//! visited; the walk goes on through them.

use std::ops::ControlFlow;

/// Visits, in order from `p` to `q`, every cell of a `rows × cols` grid that the segment
/// `p → q` passes through (see the module docs), calling `visit(row, col)`. Stops early, and
/// returns `Break`, when `visit` breaks. Non-finite end points visit nothing.
///
/// # Examples
/// ```
/// use fuzzynav_core::grid_walk::walk_segment;
/// use std::ops::ControlFlow;
/// let mut cells = Vec::new();
/// let _ = walk_segment([0.5, 0.5], [2.5, 1.5], 3, 3, |r, c| {
///     cells.push((r, c));
///     ControlFlow::<()>::Continue(())
/// });
/// // y = 0.5 + (x − 0.5)/2 crosses x = 1 at y = 0.75, y = 1 at x = 1.5 and x = 2 at y = 1.25.
/// assert_eq!(cells, vec![(0, 0), (0, 1), (1, 1), (1, 2)]);
/// ```
pub fn walk_segment<B>(
    p: [f64; 2],
    q: [f64; 2],
    rows: usize,
    cols: usize,
    mut visit: impl FnMut(usize, usize) -> ControlFlow<B>,
) -> ControlFlow<B> {
    if !(p[0].is_finite() && p[1].is_finite() && q[0].is_finite() && q[1].is_finite()) {
        return ControlFlow::Continue(());
    }
    // Clip to the grid grown by one cell (Liang–Barsky), so the walk's length is bounded by
    // the grid's size whatever the end points; the clipped ends lie on the same line, so the
    // cells visited inside the grid are the same.
    let Some((p, q)) = clip(p, q, [-1.0, -1.0], [cols as f64 + 1.0, rows as f64 + 1.0]) else {
        return ControlFlow::Continue(());
    };
    let mut emit = |x: i64, y: i64| -> ControlFlow<B> {
        if x >= 0 && y >= 0 && (x as u64) < cols as u64 && (y as u64) < rows as u64 {
            visit(y as usize, x as usize)
        } else {
            ControlFlow::Continue(())
        }
    };
    let cell = |v: f64| v.floor() as i64;
    let (mut x, mut y) = (cell(p[0]), cell(p[1]));
    let (end_x, end_y) = (cell(q[0]), cell(q[1]));
    let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
    let (step_x, step_y) = (if end_x >= x { 1 } else { -1 }, if end_y >= y { 1 } else { -1 });
    // Parameter t ∈ [0, 1] along the segment at which it crosses the next vertical/horizontal
    // cell edge, and the increment of t per cell.
    let first_edge = |v: f64, c: i64, step: i64| if step > 0 { (c + 1) as f64 - v } else { v - c as f64 };
    let (delta_x, delta_y) = (1.0 / dx.abs(), 1.0 / dy.abs());
    let mut t_x = if dx == 0.0 { f64::INFINITY } else { first_edge(p[0], x, step_x) * delta_x };
    let mut t_y = if dy == 0.0 { f64::INFINITY } else { first_edge(p[1], y, step_y) * delta_y };
    emit(x, y)?;
    // Exactly |Δx| + |Δy| cell steps reach the end cell, whatever rounding did to t_x and t_y.
    let (mut left_x, mut left_y) = ((end_x - x).unsigned_abs(), (end_y - y).unsigned_abs());
    while left_x + left_y > 0 {
        let go_x = left_y == 0 || (left_x > 0 && t_x < t_y);
        let go_y = left_x == 0 || (left_y > 0 && t_y < t_x);
        if go_x {
            x += step_x;
            t_x += delta_x;
            left_x -= 1;
        } else if go_y {
            y += step_y;
            t_y += delta_y;
            left_y -= 1;
        } else {
            // Through a corner: both side cells, then the diagonal one.
            emit(x + step_x, y)?;
            emit(x, y + step_y)?;
            x += step_x;
            y += step_y;
            t_x += delta_x;
            t_y += delta_y;
            left_x -= 1;
            left_y -= 1;
        }
        emit(x, y)?;
    }
    ControlFlow::Continue(())
}

/// The part of segment `p → q` inside the box `[lo, hi]`, or `None` if it misses the box.
fn clip(p: [f64; 2], q: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for axis in 0..2 {
        let d = q[axis] - p[axis];
        if d == 0.0 {
            if p[axis] < lo[axis] || p[axis] > hi[axis] {
                return None;
            }
            continue;
        }
        let (a, b) = ((lo[axis] - p[axis]) / d, (hi[axis] - p[axis]) / d);
        let (enter, leave) = if a < b { (a, b) } else { (b, a) };
        t0 = t0.max(enter);
        t1 = t1.min(leave);
        if t0 > t1 {
            return None;
        }
    }
    let at = |t: f64| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
    Some((if t0 > 0.0 { at(t0) } else { p }, if t1 < 1.0 { at(t1) } else { q }))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn cells(p: [f64; 2], q: [f64; 2], rows: usize, cols: usize) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let _ = walk_segment(p, q, rows, cols, |r, c| {
            out.push((r, c));
            ControlFlow::<()>::Continue(())
        });
        out
    }

    #[test]
    fn horizontal_and_vertical() {
        assert_eq!(cells([0.5, 0.5], [3.2, 0.5], 2, 5), vec![(0, 0), (0, 1), (0, 2), (0, 3)]);
        assert_eq!(cells([3.2, 0.5], [0.5, 0.5], 2, 5), vec![(0, 3), (0, 2), (0, 1), (0, 0)]);
        assert_eq!(cells([1.5, 1.9], [1.5, 0.1], 2, 5), vec![(1, 1), (0, 1)]);
        assert_eq!(cells([1.5, 1.5], [1.7, 1.2], 2, 5), vec![(1, 1)]);
    }

    #[test]
    fn exact_diagonal_takes_both_corner_cells() {
        assert_eq!(cells([0.5, 0.5], [1.5, 1.5], 2, 2), vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
        assert_eq!(cells([1.5, 1.5], [0.5, 0.5], 2, 2), vec![(1, 1), (1, 0), (0, 1), (0, 0)]);
    }

    #[test]
    fn outside_cells_are_skipped() {
        assert_eq!(cells([-1.5, 0.5], [1.5, 0.5], 1, 1), vec![(0, 0)]);
        assert_eq!(cells([-1.5, 5.5], [1.5, 5.5], 1, 1), vec![]);
        assert_eq!(cells([-1e6, 0.5], [1e6, 0.5], 1, 2), vec![(0, 0), (0, 1)]);
        // Far end points cost no more than the grid's size (precision is theirs to lose).
        assert!(cells([-1e300, 0.5], [1e300, 0.5], 1, 2).len() <= 2);
        assert_eq!(cells([0.5, 0.5], [f64::NAN, 0.5], 1, 2), vec![]);
    }

    #[test]
    fn break_stops_the_walk() {
        let mut seen = 0;
        let r = walk_segment([0.5, 0.5], [9.5, 0.5], 1, 10, |_, c| {
            seen += 1;
            if c == 3 {
                ControlFlow::Break(c)
            } else {
                ControlFlow::Continue(())
            }
        });
        assert_eq!(r, ControlFlow::Break(3));
        assert_eq!(seen, 4);
    }

    /// Reference: dense sampling along the segment (misses only cells clipped at a corner).
    #[test]
    fn contains_every_sampled_cell_and_stays_connected() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move |lo: f64, hi: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let p = [uniform(-2.0, 12.0), uniform(-2.0, 12.0)];
            let q = [uniform(-2.0, 12.0), uniform(-2.0, 12.0)];
            let walked = cells(p, q, 10, 10);
            for k in 0..=4000 {
                let t = k as f64 / 4000.0;
                let (x, y) = (p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]));
                let (c, r) = (x.floor(), y.floor());
                if (0.0..10.0).contains(&c) && (0.0..10.0).contains(&r) {
                    assert!(walked.contains(&(r as usize, c as usize)), "{p:?} → {q:?} misses ({r}, {c})");
                }
            }
            let mut sorted = walked.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), walked.len(), "a cell visited twice on {p:?} → {q:?}");
        }
    }
}
