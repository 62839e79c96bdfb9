//! The Bug baselines' boundary trail: the poses passed while following a boundary, indexed for
//! the loop-closure test they run every control cycle.
//!
//! A loop closes where the robot comes back within `tolerance_m` of a trail pose passed long
//! enough ago (its boundary length at most `latest_m`) with a heading within
//! `heading_tolerance_rad` of that pose's; the earliest such pose along the boundary is where
//! the loop began. Poses are kept by grid cell of the tolerance's size, so only the 3 × 3 cells
//! around the robot can hold one within the tolerance. This is the search `fuzzynav/bug.py`
//! did over a dict of cells, operation for operation (the distance through the C library's
//! `hypot`, which may round the last bit unlike Python's `math.hypot`).
//!
//! # Examples
//!
//! ```
//! use fuzzynav_core::boundary_trail::BoundaryTrail;
//!
//! let mut trail = BoundaryTrail::new(0.35, 45.0_f64.to_radians()).unwrap();
//! trail.add(1.0, 1.0, 0.0, 0.0).unwrap();
//! trail.add(1.2, 1.0, 0.0, 0.2).unwrap();
//! // Back near the start, heading the same way, 5 m of boundary later.
//! assert_eq!(trail.earliest_closing(1.1, 1.1, 0.1, 2.0).unwrap(), Some(0.0));
//! // Heading the other way: no loop.
//! assert_eq!(trail.earliest_closing(1.1, 1.1, 3.0, 2.0).unwrap(), None);
//! ```

use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

use crate::error::{finite, positive, Result};

/// One trail pose: where the robot was, its heading, and the boundary length there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TrailPose {
    x_m: f64,
    y_m: f64,
    theta_rad: f64,
    at_m: f64,
}

/// The poses along one followed boundary, by grid cell (cells as wide as the tolerance).
#[derive(Clone, Debug)]
pub struct BoundaryTrail {
    tolerance_m: f64,
    heading_tolerance_rad: f64,
    cells: HashMap<(i64, i64), Vec<TrailPose>>,
    len: usize,
}

impl BoundaryTrail {
    /// An empty trail whose loops close within `tolerance_m` and `heading_tolerance_rad`.
    ///
    /// # Errors
    ///
    /// [`crate::Error::Config`] when either tolerance is not finite and > 0.
    pub fn new(tolerance_m: f64, heading_tolerance_rad: f64) -> Result<Self> {
        positive("tolerance_m", tolerance_m)?;
        positive("heading_tolerance_rad", heading_tolerance_rad)?;
        Ok(BoundaryTrail { tolerance_m, heading_tolerance_rad, cells: HashMap::new(), len: 0 })
    }

    /// The number of poses kept.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no pose is kept yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The cell of a point (`floor` of the coordinates over the tolerance).
    fn cell(&self, x_m: f64, y_m: f64) -> (i64, i64) {
        ((x_m / self.tolerance_m).floor() as i64, (y_m / self.tolerance_m).floor() as i64)
    }

    /// Keeps the pose `(x_m, y_m, theta_rad)` reached at boundary length `at_m`.
    ///
    /// # Errors
    ///
    /// [`crate::Error::Config`] naming the first argument that is not finite.
    pub fn add(&mut self, x_m: f64, y_m: f64, theta_rad: f64, at_m: f64) -> Result<()> {
        let pose = TrailPose {
            x_m: finite("x_m", x_m)?,
            y_m: finite("y_m", y_m)?,
            theta_rad: finite("theta_rad", theta_rad)?,
            at_m: finite("at_m", at_m)?,
        };
        self.cells.entry(self.cell(x_m, y_m)).or_default().push(pose);
        self.len += 1;
        Ok(())
    }

    /// The boundary length of the earliest pose, at most `latest_m`, within the tolerances of
    /// `(x_m, y_m, theta_rad)`; `None` when there is none.
    ///
    /// # Errors
    ///
    /// [`crate::Error::Config`] naming the first argument that is not finite.
    pub fn earliest_closing(&self, x_m: f64, y_m: f64, theta_rad: f64, latest_m: f64) -> Result<Option<f64>> {
        finite("x_m", x_m)?;
        finite("y_m", y_m)?;
        finite("theta_rad", theta_rad)?;
        finite("latest_m", latest_m)?;
        let (cx, cy) = self.cell(x_m, y_m);
        let mut closing = f64::INFINITY;
        for i in [cx - 1, cx, cx + 1] {
            for j in [cy - 1, cy, cy + 1] {
                for p in self.cells.get(&(i, j)).map_or(&[][..], Vec::as_slice) {
                    if p.at_m <= latest_m
                        && p.at_m < closing
                        && (p.x_m - x_m).hypot(p.y_m - y_m) <= self.tolerance_m
                        && ((p.theta_rad - theta_rad + PI).rem_euclid(TAU) - PI).abs() <= self.heading_tolerance_rad
                    {
                        closing = p.at_m;
                    }
                }
            }
        }
        Ok((closing < f64::INFINITY).then_some(closing))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for the fixtures.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn the_cell_search_finds_what_a_scan_of_every_pose_finds() {
        let (tol, heading) = (0.35, 45.0_f64.to_radians());
        let mut rng = Lcg(3);
        let mut trail = BoundaryTrail::new(tol, heading).unwrap();
        let mut all = vec![];
        for k in 0..400 {
            let (x, y, t) = (rng.next() * 4.0 - 1.0, rng.next() * 4.0 - 1.0, rng.next() * 8.0 - 4.0);
            let at = 0.2 * k as f64;
            trail.add(x, y, t, at).unwrap();
            all.push((x, y, t, at));
        }
        assert_eq!(trail.len(), 400);
        for _ in 0..2000 {
            let (x, y, t, latest) =
                (rng.next() * 5.0 - 1.5, rng.next() * 5.0 - 1.5, rng.next() * 8.0 - 4.0, rng.next() * 80.0);
            let brute = all
                .iter()
                .filter(|p| {
                    p.3 <= latest
                        && (p.0 - x).hypot(p.1 - y) <= tol
                        && ((p.2 - t + PI).rem_euclid(TAU) - PI).abs() <= heading
                })
                .map(|p| p.3)
                .fold(f64::INFINITY, f64::min);
            let expected = (brute < f64::INFINITY).then_some(brute);
            assert_eq!(trail.earliest_closing(x, y, t, latest).unwrap(), expected);
        }
    }

    #[test]
    fn poses_just_inside_the_tolerance_across_a_cell_border_count() {
        let mut trail = BoundaryTrail::new(0.35, 0.5).unwrap();
        assert!(trail.is_empty());
        trail.add(0.34, 0.0, 0.0, 1.0).unwrap();
        // 0.349 away, two cells over at -0.009 (cell -1 vs cell 0): found.
        assert_eq!(trail.earliest_closing(-0.009, 0.0, 0.0, 1.0).unwrap(), Some(1.0));
        assert_eq!(trail.earliest_closing(-0.011, 0.0, 0.0, 1.0).unwrap(), None);
        // Too recent.
        assert_eq!(trail.earliest_closing(0.3, 0.0, 0.0, 0.99).unwrap(), None);
        // Headings wrap: 3.1 and -3.1 are 0.08 apart.
        trail.add(5.0, 5.0, 3.1, 2.0).unwrap();
        assert_eq!(trail.earliest_closing(5.0, 5.0, -3.1, 3.0).unwrap(), Some(2.0));
        assert!(trail.add(f64::NAN, 0.0, 0.0, 0.0).is_err());
        assert!(trail.earliest_closing(0.0, 0.0, 0.0, f64::INFINITY).is_err());
        assert!(BoundaryTrail::new(0.0, 0.5).is_err());
    }
}
