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
//! Cost: O(cells). The wave runs level by level on a grid of labels with a one-cell border of
//! walls, so a neighbour needs no bounds arithmetic; the two wavefront lists are reused from
//! level to level, and one streaming pass turns labels into the `f64` result. No allocation
//! happens per cell. Labels are `u16` (half the memory traffic of `u32` once the grid outgrows
//! the cache); a wave of more than 65,532 levels (a long maze) is run again on `u32` labels.

use crate::error::{Error, Result};

/// The largest grid [`nf1`] accepts, padding included (cell indices are `u32`).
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
    check(occupied, rows, cols, goal_cell)?;
    // Two-byte labels halve the wave's working set, which decides its speed once the grid
    // outgrows the cache; a wave longer than they can count (a maze) is run again with four.
    match wave::<u16>(occupied, rows, cols, goal_cell) {
        Some(potential) => Ok(potential),
        // Unreachable: a grid of at most MAX_NF1_CELLS cells has fewer levels than u32 labels.
        None => wave::<u32>(occupied, rows, cols, goal_cell)
            .ok_or_else(|| Error::config("occupied", format!("{rows} × {cols} grid"), "too many wave levels")),
    }
}

/// An unsigned label type for the wave: the potential of a labelled cell, with the two largest
/// values reserved.
trait Label: Copy + PartialEq + PartialOrd {
    /// A free cell the wave has not reached yet.
    const UNSEEN: Self;
    /// An obstacle or border cell.
    const WALL: Self;
    /// `level` as a label, or `None` if it would collide with the reserved values.
    fn from_level(level: u32) -> Option<Self>;
    /// The label as a potential.
    fn potential(self) -> f64;
}

impl Label for u16 {
    const UNSEEN: u16 = u16::MAX;
    const WALL: u16 = u16::MAX - 1;
    fn from_level(level: u32) -> Option<u16> {
        u16::try_from(level).ok().filter(|&l| l < Self::WALL)
    }
    fn potential(self) -> f64 {
        f64::from(self)
    }
}

impl Label for u32 {
    const UNSEEN: u32 = u32::MAX;
    const WALL: u32 = u32::MAX - 1;
    fn from_level(level: u32) -> Option<u32> {
        Some(level).filter(|&l| l < Self::WALL)
    }
    fn potential(self) -> f64 {
        f64::from(self)
    }
}

/// The wave on labels of type `L` (arguments already checked), or `None` when a potential
/// does not fit `L`.
fn wave<L: Label>(occupied: &[bool], rows: usize, cols: usize, goal_cell: (usize, usize)) -> Option<Vec<f64>> {
    // Labels of the padded grid, WALL on obstacles and the border, UNSEEN on free cells the
    // wave has not reached.
    let width = cols + 2;
    let mut labels = vec![L::WALL; (rows + 2) * width];
    for (r, src) in occupied.chunks_exact(cols).enumerate() {
        let dst = &mut labels[(r + 1) * width + 1..(r + 1) * width + 1 + cols];
        for (d, &o) in dst.iter_mut().zip(src) {
            *d = if o { L::WALL } else { L::UNSEEN };
        }
    }
    let goal = (goal_cell.0 + 1) * width + goal_cell.1 + 1;
    labels[goal] = L::from_level(0)?;
    // Level-synchronous wave: `front` holds the cells labelled `level`, `next` collects the
    // level after. Both only ever hold one wavefront, so they stay small and are reused.
    let mut front: Vec<u32> = vec![goal as u32];
    let mut next: Vec<u32> = Vec::new();
    let mut level = 0u32;
    while !front.is_empty() {
        level += 1;
        let label = L::from_level(level)?;
        for &cell in &front {
            let p = cell as usize;
            for q in [p - 1, p + 1, p - width, p + width] {
                if labels[q] == L::UNSEEN {
                    labels[q] = label;
                    next.push(q as u32);
                }
            }
        }
        std::mem::swap(&mut front, &mut next);
        next.clear();
    }
    let mut potential = Vec::with_capacity(rows * cols);
    for r in 0..rows {
        let row = &labels[(r + 1) * width + 1..(r + 1) * width + 1 + cols];
        potential.extend(row.iter().map(|&l| if l < L::WALL { l.potential() } else { f64::INFINITY }));
    }
    Some(potential)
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
    fn a_maze_longer_than_u16_labels_falls_back_to_u32() {
        // A serpentine: free rows joined by one gap per wall row, alternately at the right and
        // left ends, so the far end is more steps from the goal than u16 labels can count.
        let (rows, cols) = (241, 600);
        let mut occ = vec![false; rows * cols];
        for wall in (1..rows).step_by(2) {
            let gap = if (wall / 2) % 2 == 0 { cols - 1 } else { 0 };
            for c in 0..cols {
                occ[wall * cols + c] = c != gap;
            }
        }
        assert!(wave::<u16>(&occ, rows, cols, (0, 0)).is_none());
        let u = nf1(&occ, rows, cols, (0, 0)).unwrap();
        assert_eq!(Some(u.clone()), wave::<u32>(&occ, rows, cols, (0, 0)));
        // The far end, (240, 599): 121 free rows of 600 cells and 120 gaps, in one line.
        let far = (rows - 1) * cols + cols - 1;
        assert_eq!(u[far], (121 * 600 + 120 - 1) as f64);
        assert!(u[far] > f64::from(u16::MAX));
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
