//! NF1, the wavefront navigation function of Latombe (1991, ch. 7 §4.2.1) and Barraquand,
//! Langlois & Latombe (1992): behavior RP's planner.
//!
//! A breadth-first wave spreads from the goal cell over the free cells, 4-connected (the
//! "1-neighbours", L1): U(goal) = 0 and every unlabelled free neighbour of a cell labelled i
//! gets i + 1. U is then the length, in unit steps, of the shortest 4-connected free path to
//! the goal; obstacles and cells the wave never reaches keep U = ∞. The field has no local
//! minima, so steepest descent from any reachable cell ends at the goal
//! ([`crate::plan`] does that).
//!
//! Cost: O(cells). The wave runs level by level on a `u32` label grid with a one-cell border
//! of walls, so a neighbour needs no bounds arithmetic; the two wavefront lists are reused from
//! level to level, and one streaming pass turns labels into the `f64` result. No allocation
//! happens per cell.

use crate::error::{Error, Result};

/// Label of a free cell the wave has not reached yet.
const UNSEEN: u32 = u32::MAX;
/// Label of an obstacle or border cell.
const WALL: u32 = u32::MAX - 1;

/// The largest grid [`nf1`] accepts, padding included (labels and cell indices are `u32`).
pub const MAX_NF1_CELLS: usize = (u32::MAX - 2) as usize;

/// The NF1 potential of a `rows × cols` grid (row-major, `occupied[r·cols + c]` true for an
/// obstacle) towards `goal_cell = (row, col)`: unit steps, 0 at the goal, `f64::INFINITY` on
/// obstacles and on every cell the goal cannot reach.
///
/// Refused: an `occupied` slice whose length is not `rows · cols`, an empty grid, or a grid
/// over [`MAX_NF1_CELLS`] ([`Error::Config`]); a goal outside the grid
/// ([`Error::Config`], naming `goal_cell`); a goal on an obstacle ([`Error::Planning`]).
///
/// # Examples
/// ```
/// use fuzzynav_core::nf1::nf1;
/// // A 3 × 3 grid with an obstacle in the middle, goal at the lower-left corner.
/// let occupied = [false, false, false, false, true, false, false, false, false];
/// let u = nf1(&occupied, 3, 3, (0, 0)).unwrap();
/// assert_eq!(&u[0..3], &[0.0, 1.0, 2.0]);
/// assert_eq!(u[4], f64::INFINITY);
/// assert_eq!(u[8], 4.0);
/// ```
pub fn nf1(occupied: &[bool], rows: usize, cols: usize, goal_cell: (usize, usize)) -> Result<Vec<f64>> {
    let n = check(occupied, rows, cols, goal_cell)?;
    // Labels of the padded grid: the potential of each labelled cell, WALL on obstacles and
    // the border, UNSEEN on free cells the wave has not reached. Four bytes per cell keep the
    // wave's working set at half that of writing the f64 result directly.
    let width = cols + 2;
    let mut labels = vec![WALL; (rows + 2) * width];
    for (r, src) in occupied.chunks_exact(cols).enumerate() {
        let dst = &mut labels[(r + 1) * width + 1..(r + 1) * width + 1 + cols];
        for (d, &o) in dst.iter_mut().zip(src) {
            *d = if o { WALL } else { UNSEEN };
        }
    }
    let goal = (goal_cell.0 + 1) * width + goal_cell.1 + 1;
    labels[goal] = 0;
    // Level-synchronous wave: `front` holds the cells labelled `level`, `next` collects the
    // level after. Both only ever hold one wavefront, so they stay small and are reused.
    let mut front: Vec<u32> = vec![goal as u32];
    let mut next: Vec<u32> = Vec::new();
    let mut level = 0u32;
    while !front.is_empty() {
        level += 1;
        for &cell in &front {
            let p = cell as usize;
            for q in [p - 1, p + 1, p - width, p + width] {
                if labels[q] == UNSEEN {
                    labels[q] = level;
                    next.push(q as u32);
                }
            }
        }
        std::mem::swap(&mut front, &mut next);
        next.clear();
    }
    let mut potential = Vec::with_capacity(n);
    for r in 0..rows {
        let row = &labels[(r + 1) * width + 1..(r + 1) * width + 1 + cols];
        potential.extend(row.iter().map(|&l| if l < WALL { f64::from(l) } else { f64::INFINITY }));
    }
    Ok(potential)
}

/// Checks the arguments of [`nf1`]; returns `rows · cols`.
fn check(occupied: &[bool], rows: usize, cols: usize, goal_cell: (usize, usize)) -> Result<usize> {
    if rows == 0 || cols == 0 {
        return Err(Error::config(
            "occupied",
            format!("{rows} × {cols} grid"),
            "needs at least one row and one column",
        ));
    }
    let padded = (rows + 2).checked_mul(cols + 2).filter(|&n| n <= MAX_NF1_CELLS);
    if padded.is_none() {
        return Err(Error::config(
            "occupied",
            format!("{rows} × {cols} grid"),
            format!("too large: (rows + 2) · (cols + 2) must be at most {MAX_NF1_CELLS}"),
        ));
    }
    let n = rows * cols;
    if occupied.len() != n {
        return Err(Error::config(
            "occupied",
            format!("{} values", occupied.len()),
            format!("must hold rows · cols = {rows} · {cols} = {n} values"),
        ));
    }
    let (gr, gc) = goal_cell;
    if gr >= rows || gc >= cols {
        return Err(Error::config(
            "goal_cell",
            format!("({gr}, {gc})"),
            format!("must lie in the {rows} × {cols} grid"),
        ));
    }
    if occupied[gr * cols + gc] {
        return Err(Error::Planning {
            field: "goal_cell".into(),
            reason: format!("goal cell ({gr}, {gc}) is an obstacle"),
        });
    }
    Ok(n)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    fn grid(rows: &[&str]) -> (Vec<bool>, usize, usize) {
        // Rows given top first, as drawn; row 0 of the grid is the last string.
        let cols = rows[0].len();
        let occupied = rows.iter().rev().flat_map(|r| r.chars().map(|c| c == '#')).collect();
        (occupied, rows.len(), cols)
    }

    #[test]
    fn field_worked_by_hand() {
        // Goal at the bottom-left; a wall with a gap on the right.
        let (occ, rows, cols) = grid(&["....", "###.", "...."]);
        let u = nf1(&occ, rows, cols, (0, 0)).unwrap();
        #[rustfmt::skip]
        let want = [
            0.0, 1.0, 2.0, 3.0,
            INF, INF, INF, 4.0,
            8.0, 7.0, 6.0, 5.0,
        ];
        assert_eq!(u, want);
    }

    #[test]
    fn unreachable_cells_are_infinite() {
        let (occ, rows, cols) = grid(&["..#..", "..#..", "..#.."]);
        let u = nf1(&occ, rows, cols, (1, 0)).unwrap();
        for r in 0..rows {
            assert!(u[r * cols + 1].is_finite());
            for c in 2..cols {
                assert_eq!(u[r * cols + c], INF, "cell ({r}, {c})");
            }
        }
    }

    #[test]
    fn one_cell_grid() {
        assert_eq!(nf1(&[false], 1, 1, (0, 0)).unwrap(), vec![0.0]);
    }

    #[test]
    fn open_grid_is_manhattan_distance() {
        let (rows, cols) = (7, 11);
        let u = nf1(&vec![false; rows * cols], rows, cols, (3, 4)).unwrap();
        for r in 0..rows {
            for c in 0..cols {
                let want = (r as f64 - 3.0).abs() + (c as f64 - 4.0).abs();
                assert_eq!(u[r * cols + c], want);
            }
        }
    }

    /// Reference: Bellman–Ford style relaxation until nothing changes.
    fn relaxation(occ: &[bool], rows: usize, cols: usize, goal: (usize, usize)) -> Vec<f64> {
        let mut u = vec![INF; rows * cols];
        u[goal.0 * cols + goal.1] = 0.0;
        loop {
            let mut changed = false;
            for r in 0..rows {
                for c in 0..cols {
                    if occ[r * cols + c] {
                        continue;
                    }
                    let mut best = u[r * cols + c];
                    let nbrs = [(r.wrapping_sub(1), c), (r + 1, c), (r, c.wrapping_sub(1)), (r, c + 1)];
                    for (nr, nc) in nbrs {
                        if nr < rows && nc < cols {
                            best = best.min(u[nr * cols + nc] + 1.0);
                        }
                    }
                    if best < u[r * cols + c] {
                        u[r * cols + c] = best;
                        changed = true;
                    }
                }
            }
            if !changed {
                return u;
            }
        }
    }

    #[test]
    fn equals_relaxation_on_random_grids() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for trial in 0..200 {
            let rows = 1 + (next() % 17) as usize;
            let cols = 1 + (next() % 23) as usize;
            let density = (next() % 60) as f64 / 100.0;
            let mut occ: Vec<bool> = (0..rows * cols).map(|_| (next() % 1000) as f64 / 1000.0 < density).collect();
            let goal = ((next() as usize) % rows, (next() as usize) % cols);
            occ[goal.0 * cols + goal.1] = false;
            assert_eq!(nf1(&occ, rows, cols, goal).unwrap(), relaxation(&occ, rows, cols, goal), "trial {trial}");
        }
    }

    #[test]
    fn bad_arguments_are_named() {
        let e = nf1(&[false; 5], 2, 3, (0, 0)).unwrap_err().to_string();
        assert!(e.starts_with("occupied"), "{e}");
        let e = nf1(&[false; 6], 2, 3, (2, 0)).unwrap_err().to_string();
        assert!(e.starts_with("goal_cell"), "{e}");
        let e = nf1(&[], 0, 3, (0, 0)).unwrap_err().to_string();
        assert!(e.starts_with("occupied"), "{e}");
        let e = nf1(&[true, false], 1, 2, (0, 0)).unwrap_err();
        assert!(matches!(e, Error::Planning { .. }), "{e}");
    }
}
