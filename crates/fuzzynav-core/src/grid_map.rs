//! The occupancy grid: the robot's map of the KNOWN obstacles.
//!
//! Cell values follow ROS `nav_msgs/OccupancyGrid`: [`UNKNOWN`] (−1) for unknown, `0..=100` for
//! the occupancy probability in percent, [`FREE`] (0) and [`OCCUPIED`] (100) at the ends. Cells
//! are stored row-major; row 0 is the BOTTOM row (lowest y) and column 0 the leftmost, and
//! `origin_xy` is the world position of the lower-left corner of cell (0, 0), as in a ROS map
//! YAML with yaw = 0.
//!
//! Cell edges are the floating-point values `origin + k·cell_m` (one multiplication and one
//! addition, the same expression everywhere in this module): cell `k` covers the half-open
//! interval `[origin + k·cell_m, origin + (k+1)·cell_m)`, so a point exactly on an edge belongs to
//! the upper/right cell, and [`GridMap::rasterize`], [`GridMap::world_to_cell`] and
//! [`GridMap::occupied_boxes`] agree to the last bit.

use crate::error::{finite, positive, Error, Result};
use parry2d_f64::shape::ConvexPolygon;
use std::collections::HashMap;

/// A free cell (occupancy 0 %).
pub const FREE: i8 = 0;
/// An occupied cell (occupancy 100 %); the only value [`GridMap::occupied_mask`] counts, as
/// Nav2's static layer treats only 100 as lethal.
pub const OCCUPIED: i8 = 100;
/// A cell of unknown occupancy.
pub const UNKNOWN: i8 = -1;

/// The largest grid [`GridMap::rasterize`] builds, in cells.
pub const MAX_RASTER_CELLS: usize = 100_000_000;

/// An occupancy grid with square cells, axis-aligned with the world frame (yaw = 0).
#[derive(Clone, Debug, PartialEq)]
pub struct GridMap {
    rows: usize,
    cols: usize,
    cell_m: f64,
    origin_xy: [f64; 2],
    occupancy: Vec<i8>,
}

/// The world coordinate of cell edge `k` along one axis.
#[inline]
fn edge(origin: f64, k: usize, cell_m: f64) -> f64 {
    origin + (k as f64) * cell_m
}

/// The cell index of `v` along one axis of `n` cells, under the half-open edge convention.
fn axis_cell(v: f64, origin: f64, n: usize, cell_m: f64) -> Option<usize> {
    if !v.is_finite() {
        return None;
    }
    let guess = ((v - origin) / cell_m).floor();
    if guess.is_nan() || guess < -1.0 || guess > n as f64 {
        return None;
    }
    // `guess` is within one cell of the truth; settle it against the exact edge expressions.
    let mut k = guess as i64;
    while k >= 0 && edge(origin, k as usize, cell_m) > v {
        k -= 1;
    }
    while k + 1 >= 0 && (k + 1) as usize <= n && edge(origin, (k + 1) as usize, cell_m) <= v {
        k += 1;
    }
    if k < 0 || k as usize >= n {
        None
    } else {
        Some(k as usize)
    }
}

impl GridMap {
    /// A grid of `rows × cols` cells of side `cell_m` metres, lower-left corner at `origin_xy`,
    /// with values `occupancy` (row-major, row 0 at the bottom).
    ///
    /// Refused (as [`Error::Config`]): zero `rows` or `cols`, `occupancy.len() != rows·cols`,
    /// a non-finite or non-positive `cell_m`, a non-finite origin, or a value outside −1..=100
    /// (the error names the cell, e.g. `occupancy[12]`).
    pub fn new(rows: usize, cols: usize, cell_m: f64, origin_xy: [f64; 2], occupancy: Vec<i8>) -> Result<Self> {
        if rows == 0 {
            return Err(Error::config("rows", rows, "must be > 0"));
        }
        if cols == 0 {
            return Err(Error::config("cols", cols, "must be > 0"));
        }
        positive("cell_m", cell_m)?;
        finite("origin_xy[0]", origin_xy[0])?;
        finite("origin_xy[1]", origin_xy[1])?;
        let n = rows.checked_mul(cols).ok_or_else(|| Error::config("cols", cols, "rows · cols overflows"))?;
        if occupancy.len() != n {
            return Err(Error::config(
                "occupancy",
                format!("{} values", occupancy.len()),
                format!("must hold rows · cols = {rows} · {cols} = {n} values"),
            ));
        }
        if let Some((i, v)) = occupancy.iter().enumerate().find(|(_, v)| !(UNKNOWN..=OCCUPIED).contains(*v)) {
            return Err(Error::config(format!("occupancy[{i}]"), v, "must be -1 (unknown) or 0..=100"));
        }
        Ok(GridMap { rows, cols, cell_m, origin_xy, occupancy })
    }

    /// A grid whose cells are [`OCCUPIED`] where `occupied` is true and [`FREE`] elsewhere;
    /// validated as [`GridMap::new`] (a length mismatch names `occupied`).
    pub fn from_occupied(
        rows: usize,
        cols: usize,
        cell_m: f64,
        origin_xy: [f64; 2],
        occupied: &[bool],
    ) -> Result<Self> {
        if rows.checked_mul(cols) != Some(occupied.len()) {
            return Err(Error::config(
                "occupied",
                format!("{} values", occupied.len()),
                format!("must hold rows · cols = {rows} · {cols} values"),
            ));
        }
        let occupancy = occupied.iter().map(|&o| if o { OCCUPIED } else { FREE }).collect();
        GridMap::new(rows, cols, cell_m, origin_xy, occupancy)
    }

    /// Number of rows (cells along y).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (cells along x).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Side of a cell in metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// World position (m) of the lower-left corner of cell (0, 0).
    pub fn origin_xy(&self) -> [f64; 2] {
        self.origin_xy
    }

    /// The cell values, row-major, row 0 at the bottom.
    pub fn occupancy(&self) -> &[i8] {
        &self.occupancy
    }

    /// Extent along x in metres (`cols · cell_m`).
    pub fn width_m(&self) -> f64 {
        self.cols as f64 * self.cell_m
    }

    /// Extent along y in metres (`rows · cell_m`).
    pub fn height_m(&self) -> f64 {
        self.rows as f64 * self.cell_m
    }

    /// Per cell, whether its value is exactly [`OCCUPIED`] (100), Nav2's lethal threshold.
    pub fn occupied_mask(&self) -> Vec<bool> {
        self.occupancy.iter().map(|&v| v == OCCUPIED).collect()
    }

    /// Per cell, whether its value is [`UNKNOWN`] (−1).
    pub fn unknown_mask(&self) -> Vec<bool> {
        self.occupancy.iter().map(|&v| v == UNKNOWN).collect()
    }

    /// Per cell, whether its value is [`FREE`] (0).
    pub fn free_mask(&self) -> Vec<bool> {
        self.occupancy.iter().map(|&v| v == FREE).collect()
    }

    /// Whether cell (`row`, `col`) is [`OCCUPIED`]; false for a cell outside the grid.
    pub fn is_occupied(&self, row: usize, col: usize) -> bool {
        row < self.rows && col < self.cols && self.occupancy[row * self.cols + col] == OCCUPIED
    }

    /// The (row, col) of the cell containing world point (`x`, `y`), or `None` outside the grid
    /// or for a non-finite coordinate. A point on an edge between cells belongs to the
    /// upper/right cell; the top and right borders of the grid are outside.
    pub fn world_to_cell(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let col = axis_cell(x, self.origin_xy[0], self.cols, self.cell_m)?;
        let row = axis_cell(y, self.origin_xy[1], self.rows, self.cell_m)?;
        Some((row, col))
    }

    /// World position (m) of the centre of cell (`row`, `col`); not range-checked.
    pub fn cell_center(&self, row: usize, col: usize) -> [f64; 2] {
        [self.origin_xy[0] + (col as f64 + 0.5) * self.cell_m, self.origin_xy[1] + (row as f64 + 0.5) * self.cell_m]
    }

    /// Rasterizes convex polygons onto a grid covering `[x_min, x_max] × [y_min, y_max]` with
    /// cells of `cell_m` metres.
    ///
    /// `cols = ceil((x_max − x_min)/cell_m − 1e-9)` (at least 1), likewise `rows`; the origin is
    /// (`x_min`, `y_min`), so the grid may overhang `x_max`/`y_max` by less than a cell. A cell
    /// is [`OCCUPIED`] when its open square overlaps a polygon's interior by more than 1e-9 m
    /// (see [`crate::geometry::polygon_overlaps_box`]), else [`FREE`]: a polygon that only
    /// touches a cell's edge does not mark it, so a box aligned to cell edges marks exactly the
    /// cells inside it. Only cells within each polygon's bounding box are tested.
    ///
    /// Refused (as [`Error::Config`]): non-finite bounds, `x_max <= x_min` or `y_max <= y_min`,
    /// a non-positive `cell_m`, or more than [`MAX_RASTER_CELLS`] cells (named `cell_m`).
    pub fn rasterize<'a>(
        polygons: impl IntoIterator<Item = &'a ConvexPolygon>,
        x_min: f64,
        y_min: f64,
        x_max: f64,
        y_max: f64,
        cell_m: f64,
    ) -> Result<GridMap> {
        for (field, v) in [("x_min", x_min), ("y_min", y_min), ("x_max", x_max), ("y_max", y_max)] {
            finite(field, v)?;
        }
        positive("cell_m", cell_m)?;
        if x_max <= x_min {
            return Err(Error::config("x_max", x_max, format!("must be > x_min = {x_min}")));
        }
        if y_max <= y_min {
            return Err(Error::config("y_max", y_max, format!("must be > y_min = {y_min}")));
        }
        let cols_f = ((x_max - x_min) / cell_m - 1e-9).ceil().max(1.0);
        let rows_f = ((y_max - y_min) / cell_m - 1e-9).ceil().max(1.0);
        let cells = cols_f * rows_f;
        if cells.is_nan() || cells > MAX_RASTER_CELLS as f64 {
            return Err(Error::config(
                "cell_m",
                cell_m,
                format!("the grid would have {cols_f} × {rows_f} cells, more than {MAX_RASTER_CELLS}"),
            ));
        }
        let (cols, rows) = (cols_f as usize, rows_f as usize);
        let mut occupancy = vec![FREE; rows * cols];
        for poly in polygons {
            let (mut px0, mut py0, mut px1, mut py1) =
                (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in poly.points() {
                px0 = px0.min(p.x);
                py0 = py0.min(p.y);
                px1 = px1.max(p.x);
                py1 = py1.max(p.y);
            }
            if !(px0.is_finite() && py0.is_finite() && px1.is_finite() && py1.is_finite()) {
                continue;
            }
            // Cell range of the bounding box, one cell of slack each side; the overlap test decides.
            let lo = |v: f64, o: f64, n: usize| (((v - o) / cell_m).floor() - 1.0).clamp(0.0, n as f64) as usize;
            let hi = |v: f64, o: f64, n: usize| (((v - o) / cell_m).ceil() + 1.0).clamp(0.0, n as f64) as usize;
            let (c0, c1) = (lo(px0, x_min, cols), hi(px1, x_min, cols));
            let (r0, r1) = (lo(py0, y_min, rows), hi(py1, y_min, rows));
            for r in r0..r1 {
                let (y0, y1) = (edge(y_min, r, cell_m), edge(y_min, r + 1, cell_m));
                for c in c0..c1 {
                    let cell = &mut occupancy[r * cols + c];
                    if *cell != OCCUPIED {
                        let (x0, x1) = (edge(x_min, c, cell_m), edge(x_min, c + 1, cell_m));
                        if crate::geometry::polygon_overlaps_box(poly, x0, y0, x1, y1, 1e-9) {
                            *cell = OCCUPIED;
                        }
                    }
                }
            }
        }
        GridMap::new(rows, cols, cell_m, [x_min, y_min], occupancy)
    }

    /// The [`OCCUPIED`] cells as disjoint axis-aligned rectangles `[x0, y0, x1, y1]` in world
    /// coordinates (m) whose union is exactly the occupied cells, for simulating a map file
    /// as exact geometry.
    ///
    /// Greedy: each row is split into maximal horizontal runs of occupied cells, and a run
    /// extends the rectangle of the identical run (same first and last column) in the row
    /// below, if any. Rectangle edges are the grid's cell edges `origin + k·cell_m`. Order:
    /// by bottom row, then by first column.
    pub fn occupied_boxes(&self) -> Vec<[f64; 4]> {
        // (c0, c1 exclusive, r0, r1 exclusive) in cells.
        let mut cell_boxes: Vec<(usize, usize, usize, usize)> = Vec::new();
        let mut open: HashMap<(usize, usize), usize> = HashMap::new();
        for r in 0..self.rows {
            let row = &self.occupancy[r * self.cols..(r + 1) * self.cols];
            let mut next_open = HashMap::new();
            let mut c = 0;
            while c < self.cols {
                if row[c] != OCCUPIED {
                    c += 1;
                    continue;
                }
                let start = c;
                while c < self.cols && row[c] == OCCUPIED {
                    c += 1;
                }
                let key = (start, c);
                let idx = match open.get(&key) {
                    Some(&i) => {
                        cell_boxes[i].3 = r + 1;
                        i
                    }
                    None => {
                        cell_boxes.push((start, c, r, r + 1));
                        cell_boxes.len() - 1
                    }
                };
                next_open.insert(key, idx);
            }
            open = next_open;
        }
        let [ox, oy] = self.origin_xy;
        cell_boxes
            .into_iter()
            .map(|(c0, c1, r0, r1)| {
                [
                    edge(ox, c0, self.cell_m),
                    edge(oy, r0, self.cell_m),
                    edge(ox, c1, self.cell_m),
                    edge(oy, r1, self.cell_m),
                ]
            })
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::geometry::{box_polygon, convex_polygon};
    use std::path::PathBuf;

    /// The shared maps, relative to the crate directory.
    const MAPS_REL: &str = "../../../shared/maps";

    fn maps_dir() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(MAPS_REL)
    }

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            self.0 >> 33
        }
    }

    #[test]
    fn new_validates_and_names_the_field() {
        assert!(GridMap::new(2, 2, 0.1, [0.0, 0.0], vec![0, 100, -1, 50]).is_ok());
        let e = GridMap::new(2, 2, 0.1, [0.0, 0.0], vec![0, 100, -2, 50]).unwrap_err();
        assert_eq!(e.to_string(), "occupancy[2] = -2: must be -1 (unknown) or 0..=100");
        let e = GridMap::new(2, 2, 0.1, [0.0, 0.0], vec![0; 3]).unwrap_err();
        assert!(e.to_string().starts_with("occupancy = 3 values"), "{e}");
        assert!(GridMap::new(0, 2, 0.1, [0.0, 0.0], vec![]).unwrap_err().to_string().starts_with("rows"));
        assert!(GridMap::new(2, 0, 0.1, [0.0, 0.0], vec![]).unwrap_err().to_string().starts_with("cols"));
        assert!(GridMap::new(1, 1, 0.0, [0.0, 0.0], vec![0]).unwrap_err().to_string().starts_with("cell_m"));
        assert!(GridMap::new(1, 1, f64::NAN, [0.0, 0.0], vec![0]).is_err());
        let e = GridMap::new(1, 1, 0.1, [0.0, f64::INFINITY], vec![0]).unwrap_err();
        assert!(e.to_string().starts_with("origin_xy[1]"));
        let e = GridMap::from_occupied(2, 2, 0.1, [0.0, 0.0], &[true]).unwrap_err();
        assert!(e.to_string().starts_with("occupied"));
    }

    #[test]
    fn accessors_and_masks() {
        let g = GridMap::new(2, 3, 0.5, [-1.0, 2.0], vec![0, 100, -1, 50, 100, 0]).unwrap();
        assert_eq!((g.rows(), g.cols(), g.cell_m(), g.origin_xy()), (2, 3, 0.5, [-1.0, 2.0]));
        assert_eq!((g.width_m(), g.height_m()), (1.5, 1.0));
        assert_eq!(g.occupied_mask(), vec![false, true, false, false, true, false]);
        assert_eq!(g.unknown_mask(), vec![false, false, true, false, false, false]);
        assert_eq!(g.free_mask(), vec![true, false, false, false, false, true]);
        assert!(g.is_occupied(0, 1) && g.is_occupied(1, 1) && !g.is_occupied(1, 0));
        assert!(!g.is_occupied(2, 0) && !g.is_occupied(0, 3));
        let g2 = GridMap::from_occupied(1, 2, 0.1, [0.0, 0.0], &[true, false]).unwrap();
        assert_eq!(g2.occupancy(), &[100, 0]);
    }

    #[test]
    fn world_to_cell_boundaries_and_centres() {
        let g = GridMap::new(3, 4, 0.1, [-0.2, 1.0], vec![0; 12]).unwrap();
        assert_eq!(g.world_to_cell(-0.2, 1.0), Some((0, 0)));
        assert_eq!(g.world_to_cell(-0.2 - 1e-12, 1.0), None);
        assert_eq!(g.world_to_cell(-0.2, 1.0 - 1e-12), None);
        // On an interior edge: the upper/right cell.
        assert_eq!(g.world_to_cell(-0.2 + 0.1, 1.0 + 2.0 * 0.1), Some((2, 1)));
        assert_eq!(g.world_to_cell(-0.2 + 3.0 * 0.1, 1.0), Some((0, 3)));
        // The top and right borders are outside.
        assert_eq!(g.world_to_cell(-0.2 + 4.0 * 0.1, 1.0), None);
        assert_eq!(g.world_to_cell(0.0, 1.0 + 3.0 * 0.1), None);
        assert_eq!(g.world_to_cell(f64::NAN, 1.0), None);
        assert_eq!(g.world_to_cell(0.0, f64::INFINITY), None);
        assert_eq!(g.world_to_cell(1e300, 1.0), None);
        for r in 0..3 {
            for c in 0..4 {
                let [x, y] = g.cell_center(r, c);
                assert_eq!(g.world_to_cell(x, y), Some((r, c)));
            }
        }
        // Every edge k·cell_m at 0.1 m belongs to cell k, even where k·0.1 is inexact.
        let g = GridMap::new(1, 1000, 0.1, [0.0, 0.0], vec![0; 1000]).unwrap();
        for k in 0..1000 {
            assert_eq!(g.world_to_cell(k as f64 * 0.1, 0.05), Some((0, k)), "edge {k}");
        }
    }

    #[test]
    fn rasterize_aligned_box_marks_exactly_the_cells_inside() {
        let b = box_polygon(1.0, 1.0, 2.0, 2.0).unwrap();
        let g = GridMap::rasterize([&b], 0.0, 0.0, 3.0, 3.0, 0.1).unwrap();
        assert_eq!((g.rows(), g.cols(), g.origin_xy()), (30, 30, [0.0, 0.0]));
        for r in 0..30 {
            for c in 0..30 {
                let inside = (10..=19).contains(&r) && (10..=19).contains(&c);
                assert_eq!(g.is_occupied(r, c), inside, "cell ({r}, {c})");
            }
        }
        assert_eq!(g.free_mask().iter().filter(|&&f| f).count(), 900 - 100);
    }

    #[test]
    fn rasterize_triangle() {
        // Right triangle (0,0), (1,0), (0,1) on 0.25 m cells: cell (r, c) overlaps the open
        // interior iff its lower-left corner lies strictly below the hypotenuse, r + c < 4.
        let t = convex_polygon("t", &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
        let g = GridMap::rasterize([&t], -0.5, -0.5, 1.5, 1.5, 0.25).unwrap();
        assert_eq!((g.rows(), g.cols()), (8, 8));
        for r in 0..8 {
            for c in 0..8 {
                let (rr, cc) = (r as i32 - 2, c as i32 - 2);
                let expect = rr >= 0 && cc >= 0 && rr + cc < 4;
                assert_eq!(g.is_occupied(r, c), expect, "cell ({r}, {c})");
            }
        }
    }

    #[test]
    fn rasterize_outside_polygon_and_partial_extent() {
        let far = box_polygon(10.0, 10.0, 11.0, 11.0).unwrap();
        let left = box_polygon(-5.0, 0.2, 0.05, 0.4).unwrap();
        let g = GridMap::rasterize([&far], 0.0, 0.0, 1.0, 1.0, 0.1).unwrap();
        assert!(g.free_mask().iter().all(|&f| f));
        // A polygon poking into the grid from outside marks only the cells it covers.
        let g = GridMap::rasterize([&far, &left], 0.0, 0.0, 1.0, 1.0, 0.1).unwrap();
        let occ: Vec<(usize, usize)> =
            (0..10).flat_map(|r| (0..10).map(move |c| (r, c))).filter(|&(r, c)| g.is_occupied(r, c)).collect();
        assert_eq!(occ, vec![(2, 0), (3, 0)]);
        // Non-multiple extent: the grid overhangs.
        let g = GridMap::rasterize(std::iter::empty(), 0.0, 0.0, 1.05, 0.3, 0.1).unwrap();
        assert_eq!((g.rows(), g.cols()), (3, 11));
    }

    #[test]
    fn rasterize_refuses_bad_arguments() {
        let none = std::iter::empty::<&ConvexPolygon>;
        let e = GridMap::rasterize(none(), 0.0, 0.0, 1e4, 1e4, 1e-3).unwrap_err();
        assert!(e.to_string().starts_with("cell_m = 0.001"), "{e}");
        assert!(GridMap::rasterize(none(), 0.0, 0.0, 0.0, 1.0, 0.1).is_err());
        assert!(GridMap::rasterize(none(), 0.0, 0.0, 1.0, 1.0, -0.1).is_err());
        assert!(GridMap::rasterize(none(), f64::NAN, 0.0, 1.0, 1.0, 0.1).is_err());
    }

    /// Checks that the boxes tile exactly the occupied cells, each cell once.
    fn assert_boxes_tile(g: &GridMap) {
        let boxes = g.occupied_boxes();
        let mut cover = vec![0u32; g.rows() * g.cols()];
        let h = g.cell_m() / 2.0;
        for b in &boxes {
            let (r0, c0) = g.world_to_cell(b[0] + h, b[1] + h).unwrap();
            let (r1, c1) = g.world_to_cell(b[2] - h, b[3] - h).unwrap();
            // Box edges are exactly cell edges.
            let [ox, oy] = g.origin_xy();
            assert_eq!(b[0], ox + c0 as f64 * g.cell_m());
            assert_eq!(b[1], oy + r0 as f64 * g.cell_m());
            assert_eq!(b[2], ox + (c1 + 1) as f64 * g.cell_m());
            assert_eq!(b[3], oy + (r1 + 1) as f64 * g.cell_m());
            for r in r0..=r1 {
                for c in c0..=c1 {
                    cover[r * g.cols() + c] += 1;
                }
            }
        }
        let expect: Vec<u32> = g.occupied_mask().iter().map(|&o| o as u32).collect();
        assert_eq!(cover, expect);
        // Cross-check through exact geometry: rasterizing the boxes gives the occupied mask back.
        let polys: Vec<ConvexPolygon> = boxes.iter().map(|b| box_polygon(b[0], b[1], b[2], b[3]).unwrap()).collect();
        let [ox, oy] = g.origin_xy();
        let back = GridMap::rasterize(
            &polys,
            ox,
            oy,
            ox + g.cols() as f64 * g.cell_m(),
            oy + g.rows() as f64 * g.cell_m(),
            g.cell_m(),
        )
        .unwrap();
        assert_eq!((back.rows(), back.cols()), (g.rows(), g.cols()));
        assert_eq!(back.occupied_mask(), g.occupied_mask());
    }

    #[test]
    fn occupied_boxes_tile_random_masks() {
        let mut rng = Lcg(42);
        for trial in 0..40 {
            let rows = 1 + (rng.next() % 30) as usize;
            let cols = 1 + (rng.next() % 30) as usize;
            let density = rng.next() % 100;
            let values: Vec<i8> = (0..rows * cols)
                .map(|_| match rng.next() % 100 {
                    x if x < density => OCCUPIED,
                    x if x % 3 == 0 => UNKNOWN,
                    x if x % 3 == 1 => 40,
                    _ => FREE,
                })
                .collect();
            let origin = [-(trial as f64) * 0.37, 1.3];
            let g = GridMap::new(rows, cols, 0.1, origin, values).unwrap();
            assert_boxes_tile(&g);
        }
        // A full grid is one box; an empty one none.
        let full = GridMap::from_occupied(3, 4, 0.5, [0.0, 0.0], &[true; 12]).unwrap();
        assert_eq!(full.occupied_boxes(), vec![[0.0, 0.0, 2.0, 1.5]]);
        let empty = GridMap::from_occupied(3, 4, 0.5, [0.0, 0.0], &[false; 12]).unwrap();
        assert!(empty.occupied_boxes().is_empty());
    }

    #[test]
    fn occupied_boxes_tile_depot() {
        let g = crate::map_yaml::load(&maps_dir().join("depot/depot.yaml")).unwrap();
        let boxes = g.occupied_boxes();
        let occupied = g.occupied_mask().iter().filter(|&&o| o).count();
        assert!(!boxes.is_empty() && boxes.len() < occupied, "{} boxes for {occupied} cells", boxes.len());
        assert_boxes_tile(&g);
    }
}
