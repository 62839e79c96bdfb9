//! Configuration space: the grid's obstacles grown by the robot's radius (plus a margin), so
//! the robot can be planned for as a point at a cell centre (SPEC §5).
//!
//! The growth is an exact disk, not a square: a cell becomes blocked when its centre lies
//! closer than the radius to any point of a blocked cell's square, i.e. when a disk of that
//! radius centred there would overlap the blocked cell's (open) square. For cells `dr` rows
//! and `dc` columns apart that distance is `√(f(dr)² + f(dc)²)·cell_m` with
//! `f(k) = max(|k| − ½, 0)`. Because the map rasterizes an obstacle onto every cell it
//! overlaps, a cell centre left free is more than the radius from every obstacle.
//!
//! Only blocked cells with a free 4-neighbour are stamped (a nearest blocked cell can always
//! be found among them, since the distance above grows with |dr| and |dc|), one row span of
//! the disk at a time, so the cost is the obstacles' perimeter times the disk's diameter.

use crate::error::{Error, Result};
use crate::grid_map::{GridMap, OCCUPIED};

/// Per row offset `dr` in `−reach..=reach`, the largest column offset `w` such that every
/// `|dc| ≤ w` lies within `radius_cells` of the centre cell (see the module docs); rows with
/// no cell inside are absent. Always contains `(0, 0)`.
fn disk_spans(radius_cells: f64, rows: usize, cols: usize) -> Vec<(i64, i64)> {
    let f = |k: i64| ((k.unsigned_abs() as f64) - 0.5).max(0.0);
    let r2 = radius_cells * radius_cells;
    // Offsets beyond the grid's size can never land in it.
    let row_limit = rows as i64;
    let col_limit = cols as i64;
    let mut spans = Vec::new();
    for dr in -row_limit..=row_limit {
        let fr = f(dr);
        if dr != 0 && fr * fr >= r2 {
            continue;
        }
        // Largest w with f(w)² + f(dr)² < r², found by stepping (w ≤ radius + 1).
        let mut w = 0i64;
        while w < col_limit && {
            let fc = f(w + 1);
            fc * fc + fr * fr < r2
        } {
            w += 1;
        }
        spans.push((dr, w));
    }
    spans
}

/// `mask` (row-major, `rows × cols`, true = blocked) with every blocked cell grown by an exact
/// disk of `radius_cells` cells (see the module docs). A radius of 0 returns the mask as it is.
///
/// Refused ([`Error::Config`]): a mask whose length is not `rows · cols` (named `mask`) or a
/// negative or non-finite `radius_cells`.
///
/// # Examples
/// ```
/// use fuzzynav_core::c_space::dilate_mask;
/// // One blocked cell in a 5 × 5 grid grown by 1.2 cells: its 4-neighbours (0.5 cell away)
/// // and diagonal neighbours (0.71) are blocked, the cells two steps away (1.5) are not.
/// let mut mask = vec![false; 25];
/// mask[12] = true;
/// let grown = dilate_mask(&mask, 5, 5, 1.2).unwrap();
/// assert_eq!(grown.iter().filter(|&&b| b).count(), 9);
/// ```
pub fn dilate_mask(mask: &[bool], rows: usize, cols: usize, radius_cells: f64) -> Result<Vec<bool>> {
    if rows.checked_mul(cols) != Some(mask.len()) {
        return Err(Error::config(
            "mask",
            format!("{} values", mask.len()),
            format!("must hold rows · cols = {rows} · {cols} values"),
        ));
    }
    if !radius_cells.is_finite() || radius_cells < 0.0 {
        return Err(Error::config("radius_cells", radius_cells, "must be finite and >= 0"));
    }
    let mut grown = mask.to_vec();
    let spans = disk_spans(radius_cells, rows, cols);
    if spans.len() == 1 && spans[0] == (0, 0) {
        return Ok(grown);
    }
    let blocked = |r: usize, c: usize| mask[r * cols + c];
    for r in 0..rows {
        for c in 0..cols {
            if !blocked(r, c) {
                continue;
            }
            let boundary = (r > 0 && !blocked(r - 1, c))
                || (r + 1 < rows && !blocked(r + 1, c))
                || (c > 0 && !blocked(r, c - 1))
                || (c + 1 < cols && !blocked(r, c + 1));
            if !boundary {
                continue;
            }
            for &(dr, w) in &spans {
                let rr = r as i64 + dr;
                if rr < 0 || rr >= rows as i64 {
                    continue;
                }
                let c0 = (c as i64 - w).max(0) as usize;
                let c1 = (c as i64 + w).min(cols as i64 - 1) as usize;
                let row = rr as usize * cols;
                grown[row + c0..=row + c1].fill(true);
            }
        }
    }
    Ok(grown)
}

impl GridMap {
    /// A copy of this grid with its [`OCCUPIED`] cells grown by an exact disk of `radius_m`
    /// metres (see the module docs): cells whose centre lies closer than `radius_m` to an
    /// occupied cell become occupied, every other cell keeps its value (unknown stays unknown).
    /// Typically `radius_m` = robot radius + margin. Monotone: a larger radius never frees a
    /// cell. Refused ([`Error::Config`], named `radius_m`): a negative or non-finite radius.
    pub fn dilate(&self, radius_m: f64) -> Result<GridMap> {
        if !radius_m.is_finite() || radius_m < 0.0 {
            return Err(Error::config("radius_m", radius_m, "must be finite and >= 0"));
        }
        let grown = dilate_mask(&self.occupied_mask(), self.rows(), self.cols(), radius_m / self.cell_m())?;
        self.with_occupied(&grown)
    }

    /// A copy of this grid with the cells where `mask` is true set to [`OCCUPIED`] and every
    /// other cell unchanged: how sensed obstacles (e.g. `vfh` certainty at or above a
    /// threshold) are merged into a planning grid without touching the map itself.
    /// Refused ([`Error::Config`], named `mask`): a mask of the wrong length.
    pub fn with_occupied(&self, mask: &[bool]) -> Result<GridMap> {
        if mask.len() != self.occupancy().len() {
            return Err(Error::config(
                "mask",
                format!("{} values", mask.len()),
                format!("must hold rows · cols = {} · {} values", self.rows(), self.cols()),
            ));
        }
        let occupancy = self.occupancy().iter().zip(mask).map(|(&v, &m)| if m { OCCUPIED } else { v }).collect();
        GridMap::new(self.rows(), self.cols(), self.cell_m(), self.origin_xy(), occupancy)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Reference: every pair of cells, the distance of the module docs.
    fn brute_force(mask: &[bool], rows: usize, cols: usize, radius_cells: f64) -> Vec<bool> {
        let f = |k: i64| ((k.unsigned_abs() as f64) - 0.5).max(0.0);
        let mut out = mask.to_vec();
        for r in 0..rows {
            for c in 0..cols {
                for br in 0..rows {
                    for bc in 0..cols {
                        if mask[br * cols + bc] {
                            let (fr, fc) = (f(r as i64 - br as i64), f(c as i64 - bc as i64));
                            if fr * fr + fc * fc < radius_cells * radius_cells {
                                out[r * cols + c] = true;
                            }
                        }
                    }
                }
            }
        }
        out
    }

    #[test]
    fn equals_brute_force_on_random_masks() {
        let mut state = 0xdead_beef_cafe_f00du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for trial in 0..300 {
            let rows = 1 + (next() % 14) as usize;
            let cols = 1 + (next() % 14) as usize;
            let density = (next() % 40) as f64 / 100.0;
            let mask: Vec<bool> = (0..rows * cols).map(|_| (next() % 1000) as f64 / 1000.0 < density).collect();
            let radius = (next() % 700) as f64 / 100.0;
            assert_eq!(
                dilate_mask(&mask, rows, cols, radius).unwrap(),
                brute_force(&mask, rows, cols, radius),
                "trial {trial}: {rows} × {cols}, radius {radius}"
            );
        }
    }

    #[test]
    fn exact_disk_not_square() {
        // Radius 2 cells: (2, 2) away is at √(1.5² + 1.5²) = 2.12 > 2, so the corner stays free
        // while (2, 0) at 1.5 and (2, 1) at √(1.5² + 0.5²) = 1.58 are blocked.
        let mut mask = vec![false; 49];
        mask[3 * 7 + 3] = true;
        let g = dilate_mask(&mask, 7, 7, 2.0).unwrap();
        assert!(g[5 * 7 + 3] && g[5 * 7 + 4]);
        assert!(!g[5 * 7 + 5]);
        assert!(!g[6 * 7 + 3]);
    }

    #[test]
    fn grid_map_dilate_keeps_unknown_and_leaves_the_original() {
        let occupancy = vec![100, 0, 0, 0, -1, 0];
        let grid = GridMap::new(1, 6, 0.1, [0.0, 0.0], occupancy.clone()).unwrap();
        let grown = grid.dilate(0.14).unwrap();
        assert_eq!(grown.occupancy(), &[100, 100, 0, 0, -1, 0]);
        assert_eq!(grid.occupancy(), occupancy.as_slice());
        assert!(grid.dilate(-0.1).unwrap_err().to_string().starts_with("radius_m"));
        assert!(grid.dilate(f64::NAN).unwrap_err().to_string().starts_with("radius_m"));
    }

    #[test]
    fn with_occupied_merges_a_mask() {
        let grid = GridMap::new(1, 3, 0.1, [0.0, 0.0], vec![0, -1, 40]).unwrap();
        let merged = grid.with_occupied(&[false, true, false]).unwrap();
        assert_eq!(merged.occupancy(), &[0, 100, 40]);
        assert!(grid.with_occupied(&[true]).unwrap_err().to_string().starts_with("mask"));
    }
}
