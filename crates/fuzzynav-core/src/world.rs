//! The simulated world: an arena with boundary walls and convex obstacles, each known (in the
//! robot's map) or unknown (only the simulator knows it).
//!
//! The geometry is exact: every obstacle is a parry2d [`ConvexPolygon`], and all of them sit
//! under one acceleration structure, a uniform grid ([`crate::ray_grid::RayGrid`]; a second
//! one holds only the known obstacles, for `known_only` queries). Both are built lazily on the
//! first query after an edit.
//!
//! The arena is `[x_min, x_max] × [y_min, y_max]`; its four walls are boxes of
//! [`WALL_THICKNESS_M`] just outside it, known, and always obstacles `0..4`.

use std::sync::OnceLock;

use parry2d_f64::shape::ConvexPolygon;

use crate::error::{bounded, finite, non_negative, positive, show, Error, Result};
use crate::geometry::{box_polygon, closest_boundary_point, convex_polygon, Vec2};
use crate::grid_map::GridMap;
use crate::ray_grid::{Nearby, RayGrid};

/// Thickness of the four boundary walls, outside the arena.
pub const WALL_THICKNESS_M: f64 = 0.1;

/// The number of boundary walls; obstacles `0..WALL_COUNT` are the walls.
pub const WALL_COUNT: usize = 4;

/// Largest coordinate magnitude a world accepts (1000 km). Far beyond any building, and small
/// enough that 0.1 m walls and the 1e-9 m padding of the acceleration grid keep their meaning
/// in f64.
pub const MAX_COORDINATE_M: f64 = 1e6;

/// One obstacle: an exact convex polygon and whether the robot's map knows it.
#[derive(Clone, Debug)]
pub struct Obstacle {
    /// The polygon, counter-clockwise, in world coordinates (metres).
    pub polygon: ConvexPolygon,
    /// `true` if the obstacle is in the robot's map, `false` if only the simulator knows it.
    pub known: bool,
    /// `true` for the four boundary walls.
    pub wall: bool,
}

/// A touch between a disk and an obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Index of the obstacle touched.
    pub obstacle: usize,
    /// The point of the obstacle's boundary nearest the disk centre.
    pub point: Vec2,
    /// Unit normal of the obstacle's surface at `point`, pointing out of the obstacle (toward
    /// the disk centre when the centre is outside).
    pub normal: Vec2,
    /// How far the disk reaches into the obstacle: `radius − distance` from the centre to the
    /// boundary (`radius + depth of the centre` when the centre is inside). 0 is a touch.
    pub depth_m: f64,
}

#[derive(Clone, Debug)]
struct Index {
    all: RayGrid,
    known: RayGrid,
}

/// The arena, its walls and its obstacles.
#[derive(Clone, Debug)]
pub struct World {
    bounds: [f64; 4],
    obstacles: Vec<Obstacle>,
    index: OnceLock<Index>,
}

impl World {
    /// An empty `width_m × height_m` arena with its lower-left corner at the origin.
    ///
    /// # Examples
    /// ```
    /// let world = fuzzynav_core::world::World::new(10.0, 5.0).unwrap();
    /// assert_eq!(world.obstacles().len(), 4); // the walls
    /// ```
    pub fn new(width_m: f64, height_m: f64) -> Result<Self> {
        positive("width_m", width_m)?;
        positive("height_m", height_m)?;
        bounded("width_m", width_m, MAX_COORDINATE_M)?;
        bounded("height_m", height_m, MAX_COORDINATE_M)?;
        Self::with_bounds(0.0, 0.0, width_m, height_m)
    }

    /// An empty arena `[x_min, x_max] × [y_min, y_max]`.
    pub fn with_bounds(x_min: f64, y_min: f64, x_max: f64, y_max: f64) -> Result<Self> {
        for (field, v) in [("x_min", x_min), ("y_min", y_min), ("x_max", x_max), ("y_max", y_max)] {
            bounded(field, v, MAX_COORDINATE_M)?;
        }
        if x_max <= x_min {
            return Err(Error::config("x_max", x_max, format!("must exceed x_min = {x_min}")));
        }
        if y_max <= y_min {
            return Err(Error::config("y_max", y_max, format!("must exceed y_min = {y_min}")));
        }
        let t = WALL_THICKNESS_M;
        let walls = [
            box_polygon(x_min - t, y_min - t, x_max + t, y_min)?,
            box_polygon(x_min - t, y_max, x_max + t, y_max + t)?,
            box_polygon(x_min - t, y_min, x_min, y_max)?,
            box_polygon(x_max, y_min, x_max + t, y_max)?,
        ];
        Ok(World {
            bounds: [x_min, y_min, x_max, y_max],
            obstacles: walls.into_iter().map(|polygon| Obstacle { polygon, known: true, wall: true }).collect(),
            index: OnceLock::new(),
        })
    }

    /// A world whose obstacles are the occupied cells of `grid` (merged into boxes), all known,
    /// in an arena the size of the grid. Free and unknown cells are free space.
    pub fn from_grid(grid: &GridMap) -> Result<Self> {
        let [ox, oy] = grid.origin_xy();
        let mut world = Self::with_bounds(ox, oy, ox + grid.width_m(), oy + grid.height_m())?;
        for [x0, y0, x1, y1] in grid.occupied_boxes() {
            world.add_box(x0, y0, x1, y1, true)?;
        }
        Ok(world)
    }

    /// The arena `[x_min, y_min, x_max, y_max]`, walls excluded.
    pub fn bounds(&self) -> [f64; 4] {
        self.bounds
    }

    /// All obstacles, walls first.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Adds the axis-aligned box with corners `(x0, y0)`, `(x1, y1)`; returns its index.
    pub fn add_box(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, known: bool) -> Result<usize> {
        for (field, v) in [("x0", x0), ("y0", y0), ("x1", x1), ("y1", y1)] {
            bounded(field, v, MAX_COORDINATE_M)?;
        }
        let polygon = box_polygon(x0, y0, x1, y1)?;
        Ok(self.push(polygon, known))
    }

    /// Adds a convex polygon (vertices in either orientation); returns its index.
    pub fn add_polygon(&mut self, vertices: &[Vec2], known: bool) -> Result<usize> {
        if let Some((i, v)) = vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !(v[0].abs() <= MAX_COORDINATE_M && v[1].abs() <= MAX_COORDINATE_M))
        {
            return Err(Error::config(
                format!("vertices[{i}]"),
                format!("[{}, {}]", show(v[0]), show(v[1])),
                format!("coordinates must be finite and within ±{}", show(MAX_COORDINATE_M)),
            ));
        }
        let polygon = convex_polygon("vertices", vertices)?;
        Ok(self.push(polygon, known))
    }

    fn push(&mut self, polygon: ConvexPolygon, known: bool) -> usize {
        self.obstacles.push(Obstacle { polygon, known, wall: false });
        self.index = OnceLock::new();
        self.obstacles.len() - 1
    }

    fn index(&self) -> &Index {
        self.index.get_or_init(|| {
            let polygons = |known_only: bool| {
                self.obstacles
                    .iter()
                    .enumerate()
                    .filter(move |(_, o)| o.known || !known_only)
                    .map(|(i, o)| (i, &o.polygon))
            };
            Index { all: RayGrid::build(polygons(false)), known: RayGrid::build(polygons(true)) }
        })
    }

    fn grid(&self, known_only: bool) -> &RayGrid {
        let index = self.index();
        if known_only {
            &index.known
        } else {
            &index.all
        }
    }

    /// Builds the acceleration structures now rather than on the first query.
    pub fn prepare(&self) {
        let _ = self.index();
    }

    /// Distance from `origin` along the unit vector `dir` to the nearest obstacle, or
    /// `max_range_m` when nothing is hit within it; 0 when `origin` is inside an obstacle.
    /// Inputs are assumed valid (see [`World::cast_rays`] for the checked batch version).
    #[inline]
    pub fn cast_ray_unchecked(&self, origin: Vec2, dir: Vec2, max_range_m: f64, known_only: bool) -> f64 {
        self.grid(known_only).cast_ray(origin, dir, max_range_m).map_or(max_range_m, |(_, t)| t)
    }

    /// [`World::cast_ray_unchecked`] for each `(origin, unit direction, max_range_m)` of
    /// `rays`, into `out` (rays beyond `out.len()` are not cast). Faster than one call per ray
    /// when the rays do not depend on each other's results: they are prepared in batches.
    pub fn cast_many_unchecked(
        &self,
        rays: impl IntoIterator<Item = (Vec2, Vec2, f64)>,
        known_only: bool,
        out: &mut [f64],
    ) {
        self.grid(known_only).cast_many(rays, out);
    }

    /// The obstacles that rays staying within `reach_m` of `center` can meet, for casting
    /// many such rays ([`Nearby::cast_many`], the same distances as
    /// [`World::cast_many_unchecked`]); see [`RayGrid::nearby`].
    pub fn nearby(&self, center: Vec2, reach_m: f64, known_only: bool) -> Nearby<'_> {
        self.grid(known_only).nearby(center, reach_m)
    }

    /// Casts one ray per origin: `out[i]` is the distance from `origins[i]` in direction
    /// `angles_rad[i]` to the nearest obstacle, `max_range_m` when nothing is hit, 0 for an
    /// origin inside an obstacle.
    ///
    /// # Examples
    /// ```
    /// let mut world = fuzzynav_core::world::World::new(10.0, 10.0).unwrap();
    /// world.add_box(4.0, 4.0, 6.0, 6.0, true).unwrap();
    /// let mut out = [0.0; 2];
    /// world.cast_rays(&[[1.0, 5.0], [1.0, 5.0]], &[0.0, std::f64::consts::PI], 20.0, false, &mut out).unwrap();
    /// assert_eq!(out, [3.0, 1.0]);
    /// ```
    pub fn cast_rays(
        &self,
        origins: &[Vec2],
        angles_rad: &[f64],
        max_range_m: f64,
        known_only: bool,
        out: &mut [f64],
    ) -> Result<()> {
        positive("max_range_m", max_range_m)?;
        if angles_rad.len() != origins.len() {
            return Err(Error::config(
                "angles_rad",
                format!("{} angles", angles_rad.len()),
                format!("must have one angle per origin ({} origins)", origins.len()),
            ));
        }
        if out.len() != origins.len() {
            return Err(Error::config("out", format!("{} slots", out.len()), "must match the number of origins"));
        }
        // One pass over all the inputs without early exit (`&`, not `&&`), which the compiler
        // vectorizes, and the search for the culprit only when there is one: two `position`
        // scans cost 21 instructions a ray, a twentieth of a 10-obstacle cast.
        let all_finite = origins.iter().fold(true, |ok, o| ok & o[0].is_finite() & o[1].is_finite())
            & angles_rad.iter().fold(true, |ok, a| ok & a.is_finite());
        if !all_finite {
            if let Some(i) = origins.iter().position(|o| !(o[0].is_finite() && o[1].is_finite())) {
                return Err(Error::config(
                    format!("origins[{i}]"),
                    format!("[{}, {}]", origins[i][0], origins[i][1]),
                    "must be finite",
                ));
            }
            if let Some(i) = angles_rad.iter().position(|a| !a.is_finite()) {
                return Err(Error::config(format!("angles_rad[{i}]"), angles_rad[i], "must be finite"));
            }
        }
        // One `cast_ray_unchecked` per ray with direction `[cos, sin]`, batched by the grid.
        self.grid(known_only).cast_rays(origins, angles_rad, max_range_m, out);
        Ok(())
    }

    /// Every obstacle the disk of `radius_m` around `center` touches or overlaps (boundary
    /// distance ≤ `radius_m`), deepest first.
    pub fn contacts_disk(&self, center: Vec2, radius_m: f64, known_only: bool) -> Result<Vec<Contact>> {
        finite("x", center[0])?;
        finite("y", center[1])?;
        non_negative("radius_m", radius_m)?;
        let (min, max) = ([center[0] - radius_m, center[1] - radius_m], [center[0] + radius_m, center[1] + radius_m]);
        let mut contacts = Vec::new();
        self.grid(known_only).for_each_overlap(min, max, |obstacle| {
            let (point, normal, distance) = closest_boundary_point(&self.obstacles[obstacle].polygon, center);
            if distance <= radius_m {
                contacts.push(Contact { obstacle, point, normal, depth_m: radius_m - distance });
            }
        });
        contacts.sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m).then(a.obstacle.cmp(&b.obstacle)));
        Ok(contacts)
    }

    /// Whether the open disk of `radius_m` around `center` overlaps any obstacle (a mere touch,
    /// boundary distance = `radius_m`, is not a collision).
    pub fn collides_disk(&self, center: Vec2, radius_m: f64, known_only: bool) -> Result<bool> {
        Ok(self.contacts_disk(center, radius_m, known_only)?.iter().any(|c| c.depth_m > 0.0))
    }

    /// The robot's map: an occupancy grid of the arena (walls outside it), `cell_m` cells, a
    /// cell occupied (100) when its open square overlaps an obstacle's interior, else free (0).
    pub fn rasterize(&self, cell_m: f64, known_only: bool) -> Result<GridMap> {
        positive("cell_m", cell_m)?;
        let [x0, y0, x1, y1] = self.bounds;
        GridMap::rasterize(
            self.obstacles.iter().filter(|o| !o.wall && (o.known || !known_only)).map(|o| &o.polygon),
            x0,
            y0,
            x1,
            y1,
            cell_m,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn world() -> World {
        let mut w = World::new(10.0, 10.0).unwrap();
        w.add_box(4.0, 4.0, 6.0, 6.0, true).unwrap();
        w.add_polygon(&[[1.0, 8.0], [2.0, 8.0], [1.5, 9.0]], false).unwrap();
        w
    }

    fn cast(w: &World, o: Vec2, a: f64, known_only: bool) -> f64 {
        let mut out = [0.0];
        w.cast_rays(&[o], &[a], 100.0, known_only, &mut out).unwrap();
        out[0]
    }

    #[test]
    fn ray_onto_box_and_walls() {
        let w = world();
        assert_eq!(cast(&w, [1.0, 5.0], 0.0, false), 3.0);
        assert_eq!(cast(&w, [1.0, 5.0], PI, false), 1.0);
        assert!((cast(&w, [1.0, 5.0], -FRAC_PI_2, false) - 5.0).abs() < 1e-12);
        assert_eq!(cast(&w, [5.0, 5.0], 1.0, false), 0.0);
    }

    #[test]
    fn max_range_when_nothing_hit() {
        let w = world();
        let mut out = [0.0];
        w.cast_rays(&[[1.0, 5.0]], &[0.0], 2.5, false, &mut out).unwrap();
        assert_eq!(out[0], 2.5);
    }

    #[test]
    fn known_only_ignores_unknown() {
        let w = world();
        assert!((cast(&w, [1.5, 7.0], FRAC_PI_2, false) - 1.0).abs() < 1e-12);
        assert!((cast(&w, [1.5, 7.0], FRAC_PI_2, true) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let w = world();
        let mut out = [0.0];
        assert!(w.cast_rays(&[[1.0, 5.0]], &[0.0], f64::NAN, false, &mut out).is_err());
        assert!(w.cast_rays(&[[f64::INFINITY, 5.0]], &[0.0], 1.0, false, &mut out).is_err());
        assert!(w.cast_rays(&[[1.0, 5.0]], &[0.0, 1.0], 1.0, false, &mut out).is_err());
        assert!(World::new(-1.0, 1.0).is_err());
        assert!(w.contacts_disk([0.0, 0.0], -1.0, false).is_err());
    }

    #[test]
    fn disk_contacts() {
        let w = world();
        assert!(!w.collides_disk([3.5, 5.0], 0.5, false).unwrap());
        let c = w.contacts_disk([3.5, 5.0], 0.5, false).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!((c[0].obstacle, c[0].point, c[0].normal, c[0].depth_m), (4, [4.0, 5.0], [-1.0, 0.0], 0.0));
        assert!(w.collides_disk([3.6, 5.0], 0.5, false).unwrap());
        assert!(w.collides_disk([0.1, 5.0], 0.2, false).unwrap());
        assert!(!w.collides_disk([0.3, 5.0], 0.2, false).unwrap());
    }
}
