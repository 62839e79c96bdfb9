//! Behavior RP's plan: NF1 on the configuration space of the robot's grid, the path down the
//! field from the start, and that path cut into straight subgoal segments (SPEC §5).
//!
//! Steps of [`plan`]:
//! 1. Blocked cells: the grid's [`OCCUPIED`](crate::grid_map::OCCUPIED) cells, its unknown
//!    cells unless `unknown_is_occupied` is false (Player's wavefront and Nav2 do the same),
//!    and any `sensed` cells (obstacles the robot has seen, e.g. VFH certainty at or above a
//!    threshold), merged into a copy: the caller's grid is never changed.
//! 2. Configuration space: the blocked cells grown by an exact disk of robot radius + margin
//!    ([`crate::c_space`]), and the cells whose centre is closer than that to the map's edge
//!    (the robot may not leave the map, as if it were ringed by occupied cells).
//! 3. NF1 from the goal's cell ([`crate::nf1`]).
//! 4. Path: from the start's cell, steepest descent on NF1, one 4-neighbour whose potential is
//!    one lower per step; among several, the one whose centre is nearest the goal (then the
//!    first of down, up, left, right), which keeps the staircase close to the straight line.
//!    The path's points are the cells' centres, except the first and last, which are the exact
//!    start and goal.
//! 5. Subgoals: from the start, the path is followed for as long as the straight segment from
//!    the segment's first point stays in free configuration space (every cell it touches is
//!    free, corners included, by [`crate::grid_walk`]); the last such point ends the segment
//!    and starts the next. The end points are the subgoals, the goal last; `length_m` is the
//!    length of the polyline start → subgoals, the route the robot is asked to drive.

use std::ops::ControlFlow;

use crate::c_space::dilate_mask;
use crate::error::{finite, non_negative, Error, Result};
use crate::grid_map::{GridMap, OCCUPIED, UNKNOWN};
use crate::grid_walk::walk_segment;
use crate::nf1::nf1;

/// How [`plan`] treats the robot and the map.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanParams {
    /// Radius of the robot's disk (the Nomad 200's is 0.2625 m).
    pub robot_radius_m: f64,
    /// Clearance kept beyond the radius (SPEC §5: 0.05 m).
    pub margin_m: f64,
    /// Whether unknown cells (−1) are obstacles (default true).
    pub unknown_is_occupied: bool,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams { robot_radius_m: 0.2625, margin_m: 0.05, unknown_is_occupied: true }
    }
}

/// A plan from a start to a goal.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The cells of the path, (row, col), from the start's cell to the goal's.
    pub path_cells: Vec<[usize; 2]>,
    /// The path in world coordinates: the exact start, the centres of the cells between, the
    /// exact goal. At least two points (start and goal) even when they share a cell.
    pub path_xy: Vec<[f64; 2]>,
    /// The end points of the straight obstacle-free segments the path is cut into; the last
    /// is the goal.
    pub subgoals_xy: Vec<[f64; 2]>,
    /// Length of the polyline start → subgoals, in metres.
    pub length_m: f64,
    /// The NF1 potential over the configuration space (row-major; ∞ where blocked or cut off).
    pub potential: Vec<f64>,
    /// The configuration space planned in (row-major, true = blocked).
    pub c_space: Vec<bool>,
}

/// Plans from `start_xy` to `goal_xy` (world metres) on `grid`, with `sensed` (row-major,
/// true = an obstacle the robot has sensed) merged into the blocked cells first. See the
/// module docs for the steps.
///
/// Refused: non-finite coordinates, a negative radius or margin, a `sensed` mask of the wrong
/// length ([`Error::Config`]); a start or goal off the map, in an obstacle or closer to one
/// than radius + margin, or a goal the start cannot reach ([`Error::Planning`], named `start`
/// or `goal` and saying which of these it is).
pub fn plan(
    grid: &GridMap,
    start_xy: [f64; 2],
    goal_xy: [f64; 2],
    params: &PlanParams,
    sensed: Option<&[bool]>,
) -> Result<Plan> {
    finite("start_xy.x", start_xy[0])?;
    finite("start_xy.y", start_xy[1])?;
    let space = ConfigurationSpace::new(grid, goal_xy, params, sensed)?;
    let start = space.endpoint(grid, "start", start_xy)?;
    let field = space.goal_field(grid, goal_xy)?;
    field.plan_from(grid, start, start_xy, goal_xy, space.c_space)
}

/// Plans from the first of `starts_xy` that has a plan to `goal_xy`, and returns its index
/// with the plan: the same result, bit for bit, as calling [`plan`] on each start in turn
/// until one succeeds, but the configuration space and the NF1 field (which do not depend on
/// the start) are computed once. RP uses it to start from the nearest free point around a
/// robot standing inside what it sensed.
///
/// Refused: the errors of [`plan`] that do not depend on the start (a bad goal, radius,
/// margin or `sensed` mask), an empty or non-finite `starts_xy` ([`Error::Config`]), and no
/// start with a plan ([`Error::Planning`], named `starts_xy`).
pub fn plan_from_first(
    grid: &GridMap,
    starts_xy: &[[f64; 2]],
    goal_xy: [f64; 2],
    params: &PlanParams,
    sensed: Option<&[bool]>,
) -> Result<(usize, Plan)> {
    if starts_xy.is_empty() {
        return Err(Error::config("starts_xy", "0 points", "must hold at least one start"));
    }
    for (i, s) in starts_xy.iter().enumerate() {
        finite(&format!("starts_xy[{i}].x"), s[0])?;
        finite(&format!("starts_xy[{i}].y"), s[1])?;
    }
    let space = ConfigurationSpace::new(grid, goal_xy, params, sensed)?;
    let field = space.goal_field(grid, goal_xy)?;
    for (i, &start_xy) in starts_xy.iter().enumerate() {
        let Ok(start) = space.endpoint(grid, "start", start_xy) else { continue };
        if field.potential[start[0] * grid.cols() + start[1]].is_finite() {
            return Ok((i, field.plan_from(grid, start, start_xy, goal_xy, space.c_space)?));
        }
    }
    Err(Error::Planning {
        field: "starts_xy".into(),
        reason: format!(
            "none of the {} starts reaches goal ({}, {}): each is off the map, blocked, or cut off from it",
            starts_xy.len(),
            goal_xy[0],
            goal_xy[1]
        ),
    })
}

/// Steps 1 and 2 of [`plan`]: the blocked cells and the configuration space.
struct ConfigurationSpace {
    blocked: Vec<bool>,
    c_space: Vec<bool>,
    clearance_m: f64,
}

/// Step 3 of [`plan`]: the goal's cell and the NF1 potential from it.
struct GoalField {
    goal: [usize; 2],
    potential: Vec<f64>,
}

impl ConfigurationSpace {
    fn new(grid: &GridMap, goal_xy: [f64; 2], params: &PlanParams, sensed: Option<&[bool]>) -> Result<Self> {
        finite("goal_xy.x", goal_xy[0])?;
        finite("goal_xy.y", goal_xy[1])?;
        non_negative("robot_radius_m", params.robot_radius_m)?;
        non_negative("margin_m", params.margin_m)?;
        let (rows, cols) = (grid.rows(), grid.cols());
        let mut blocked: Vec<bool> =
            grid.occupancy().iter().map(|&v| v == OCCUPIED || (params.unknown_is_occupied && v == UNKNOWN)).collect();
        if let Some(sensed) = sensed {
            if sensed.len() != blocked.len() {
                return Err(Error::config(
                    "sensed",
                    format!("{} values", sensed.len()),
                    format!("must hold rows · cols = {rows} · {cols} values"),
                ));
            }
            for (b, &s) in blocked.iter_mut().zip(sensed) {
                *b |= s;
            }
        }
        let clearance_m = params.robot_radius_m + params.margin_m;
        let mut c_space = dilate_mask(&blocked, rows, cols, clearance_m / grid.cell_m())?;
        block_border(&mut c_space, rows, cols, clearance_m / grid.cell_m());
        Ok(ConfigurationSpace { blocked, c_space, clearance_m })
    }

    fn endpoint(&self, grid: &GridMap, field: &str, xy: [f64; 2]) -> Result<[usize; 2]> {
        endpoint_cell(grid, &self.blocked, &self.c_space, field, xy, self.clearance_m)
    }

    fn goal_field(&self, grid: &GridMap, goal_xy: [f64; 2]) -> Result<GoalField> {
        let goal = self.endpoint(grid, "goal", goal_xy)?;
        let potential = nf1(&self.c_space, grid.rows(), grid.cols(), (goal[0], goal[1]))?;
        Ok(GoalField { goal, potential })
    }
}

impl GoalField {
    /// Steps 4 and 5 of [`plan`] from the start's cell, which must be free.
    fn plan_from(
        self,
        grid: &GridMap,
        start: [usize; 2],
        start_xy: [f64; 2],
        goal_xy: [f64; 2],
        c_space: Vec<bool>,
    ) -> Result<Plan> {
        let (rows, cols) = (grid.rows(), grid.cols());
        let GoalField { goal, potential } = self;
        if !potential[start[0] * cols + start[1]].is_finite() {
            return Err(Error::Planning {
                field: "goal".into(),
                reason: format!(
                    "goal ({}, {}) cannot be reached from start ({}, {}): they lie in different connected parts \
                     of the free configuration space",
                    goal_xy[0], goal_xy[1], start_xy[0], start_xy[1]
                ),
            });
        }
        let path_cells = descend(&potential, rows, cols, start, goal);
        let mut path_xy: Vec<[f64; 2]> = path_cells.iter().map(|&[r, c]| grid.cell_center(r, c)).collect();
        if path_xy.len() == 1 {
            path_xy.push(goal_xy);
        }
        path_xy[0] = start_xy;
        if let Some(last) = path_xy.last_mut() {
            *last = goal_xy;
        }
        let subgoals_xy = subgoals(grid, &c_space, &path_xy);
        let mut length_m = 0.0;
        let mut from = start_xy;
        for &p in &subgoals_xy {
            length_m += (p[0] - from[0]).hypot(p[1] - from[1]);
            from = p;
        }
        Ok(Plan { path_cells, path_xy, subgoals_xy, length_m, potential, c_space })
    }
}

/// Blocks the cells whose centre lies closer than `clearance_cells` to the grid's outer edge,
/// as if a ring of occupied cells surrounded the map: the robot may not leave it.
fn block_border(c_space: &mut [bool], rows: usize, cols: usize, clearance_cells: f64) {
    // Cells k = 0, 1, ... from an edge have their centre k + ½ cells from it.
    let band = |n: usize| ((clearance_cells - 0.5).ceil().max(0.0) as usize).min(n);
    let (band_rows, band_cols) = (band(rows), band(cols));
    for r in 0..rows {
        let row = &mut c_space[r * cols..(r + 1) * cols];
        if r < band_rows || r >= rows - band_rows {
            row.fill(true);
        } else {
            row[..band_cols].fill(true);
            row[cols - band_cols..].fill(true);
        }
    }
}

/// The cell of a start or goal, which must be on the map and free in configuration space.
fn endpoint_cell(
    grid: &GridMap,
    blocked: &[bool],
    c_space: &[bool],
    field: &str,
    xy: [f64; 2],
    clearance_m: f64,
) -> Result<[usize; 2]> {
    let [x, y] = xy;
    let Some((r, c)) = grid.world_to_cell(x, y) else {
        let [ox, oy] = grid.origin_xy();
        return Err(Error::Planning {
            field: field.into(),
            reason: format!(
                "{field} ({x}, {y}) is off the map, which covers x in [{ox}, {}) and y in [{oy}, {})",
                ox + grid.width_m(),
                oy + grid.height_m()
            ),
        });
    };
    let i = r * grid.cols() + c;
    if blocked[i] {
        return Err(Error::Planning {
            field: field.into(),
            reason: format!("{field} ({x}, {y}) is in an obstacle (cell ({r}, {c}) is occupied, unknown or sensed)"),
        });
    }
    if c_space[i] {
        return Err(Error::Planning {
            field: field.into(),
            reason: format!(
                "{field} ({x}, {y}) is within robot_radius_m + margin_m = {clearance_m} m of an obstacle \
                 or of the map's edge (cell ({r}, {c}) is blocked in configuration space)"
            ),
        });
    }
    Ok([r, c])
}

/// Steepest descent on a finite NF1 potential from `start` to `goal` (see the module docs).
fn descend(potential: &[f64], rows: usize, cols: usize, start: [usize; 2], goal: [usize; 2]) -> Vec<[usize; 2]> {
    let mut path = vec![start];
    let mut at = start;
    let distance2 = |[r, c]: [usize; 2]| {
        let (dr, dc) = (r as f64 - goal[0] as f64, c as f64 - goal[1] as f64);
        dr * dr + dc * dc
    };
    while at != goal {
        let want = potential[at[0] * cols + at[1]] - 1.0;
        let [r, c] = at;
        let neighbours = [
            (r > 0).then(|| [r - 1, c]),
            (r + 1 < rows).then(|| [r + 1, c]),
            (c > 0).then(|| [r, c - 1]),
            (c + 1 < cols).then(|| [r, c + 1]),
        ];
        let mut best: Option<[usize; 2]> = None;
        for n in neighbours.into_iter().flatten() {
            if potential[n[0] * cols + n[1]] == want && best.is_none_or(|b| distance2(n) < distance2(b)) {
                best = Some(n);
            }
        }
        // NF1 has no local minima: a finite cell other than the goal always has a neighbour
        // one step lower. Stop rather than loop should that ever fail.
        let Some(next) = best else { break };
        path.push(next);
        at = next;
    }
    path
}

/// Whether the straight segment `p → q` (world metres) touches only free cells of `c_space`.
pub fn segment_is_free(grid: &GridMap, c_space: &[bool], p: [f64; 2], q: [f64; 2]) -> bool {
    let [ox, oy] = grid.origin_xy();
    let to_cells = |v: [f64; 2]| [(v[0] - ox) / grid.cell_m(), (v[1] - oy) / grid.cell_m()];
    let cols = grid.cols();
    walk_segment(to_cells(p), to_cells(q), grid.rows(), cols, |r, c| {
        if c_space[r * cols + c] {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .is_continue()
}

/// The path's subgoals (see the module docs, step 5).
fn subgoals(grid: &GridMap, c_space: &[bool], path_xy: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    let mut anchor = 0;
    while anchor + 1 < path_xy.len() {
        let mut end = anchor + 1;
        while end + 1 < path_xy.len() && segment_is_free(grid, c_space, path_xy[anchor], path_xy[end + 1]) {
            end += 1;
        }
        out.push(path_xy[end]);
        anchor = end;
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A grid drawn top row first ('#' occupied, '?' unknown), 1 m cells, origin (0, 0).
    fn drawn(rows: &[&str]) -> GridMap {
        let cols = rows[0].len();
        let occupancy = rows
            .iter()
            .rev()
            .flat_map(|r| {
                r.chars().map(|ch| match ch {
                    '#' => OCCUPIED,
                    '?' => UNKNOWN,
                    _ => 0,
                })
            })
            .collect();
        GridMap::new(rows.len(), cols, 1.0, [0.0, 0.0], occupancy).unwrap()
    }

    fn point_robot() -> PlanParams {
        PlanParams { robot_radius_m: 0.0, margin_m: 0.0, unknown_is_occupied: true }
    }

    #[test]
    fn straight_corridor_is_one_segment() {
        let grid = drawn(&["#######", ".......", "#######"]);
        let p = plan(&grid, [0.5, 1.5], [6.5, 1.5], &point_robot(), None).unwrap();
        assert_eq!(p.path_cells.len(), 7);
        assert_eq!(p.subgoals_xy, vec![[6.5, 1.5]]);
        assert!((p.length_m - 6.0).abs() < 1e-12);
        for w in p.path_cells.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert_eq!(p.potential[a[0] * 7 + a[1]] - 1.0, p.potential[b[0] * 7 + b[1]]);
        }
    }

    #[test]
    fn wall_with_one_gap_goes_through_the_gap() {
        let grid = drawn(&[".......", ".......", "###.###", ".......", "......."]);
        let p = plan(&grid, [0.5, 0.5], [0.5, 4.5], &point_robot(), None).unwrap();
        assert!(p.path_cells.contains(&[2, 3]), "{:?}", p.path_cells);
        assert_eq!(p.subgoals_xy.len(), 3, "{:?}", p.subgoals_xy);
        for w in std::iter::once(&[0.5, 0.5]).chain(&p.subgoals_xy).collect::<Vec<_>>().windows(2) {
            assert!(segment_is_free(&grid, &p.c_space, *w[0], *w[1]));
        }
    }

    #[test]
    fn unknown_cells_block_unless_asked_not_to() {
        let grid = drawn(&["...", "???", "..."]);
        let e = plan(&grid, [0.5, 0.5], [0.5, 2.5], &point_robot(), None).unwrap_err();
        assert!(e.to_string().starts_with("goal: goal (0.5, 2.5) cannot be reached"), "{e}");
        let open = PlanParams { unknown_is_occupied: false, ..point_robot() };
        assert!(plan(&grid, [0.5, 0.5], [0.5, 2.5], &open, None).is_ok());
    }

    #[test]
    fn sensed_cells_are_merged_without_touching_the_grid() {
        let grid = drawn(&["...", "...", "..."]);
        let mut sensed = vec![false; 9];
        sensed[3..6].fill(true);
        let e = plan(&grid, [0.5, 0.5], [0.5, 2.5], &point_robot(), Some(&sensed)).unwrap_err();
        assert!(e.to_string().contains("cannot be reached"), "{e}");
        assert!(grid.occupancy().iter().all(|&v| v == 0));
        let e = plan(&grid, [0.5, 0.5], [0.5, 2.5], &point_robot(), Some(&sensed[..4])).unwrap_err();
        assert!(e.to_string().starts_with("sensed"), "{e}");
    }

    #[test]
    fn endpoints_are_checked_and_named() {
        let grid = drawn(&[".....", "..#..", "....."]);
        let msg = |s: [f64; 2], g: [f64; 2], p: &PlanParams| plan(&grid, s, g, p, None).unwrap_err().to_string();
        assert!(msg([-1.0, 0.5], [4.5, 0.5], &point_robot()).starts_with("start: start (-1, 0.5) is off the map"));
        assert!(msg([0.5, 0.5], [2.5, 1.5], &point_robot()).starts_with("goal: goal (2.5, 1.5) is in an obstacle"));
        let fat = PlanParams { robot_radius_m: 0.6, margin_m: 0.0, unknown_is_occupied: true };
        assert!(msg([1.5, 1.5], [4.5, 0.5], &fat).starts_with("start: start (1.5, 1.5) is within"));
        assert!(msg([f64::NAN, 0.5], [4.5, 0.5], &point_robot()).starts_with("start_xy.x"));
    }

    /// `plan` on each start in turn until one succeeds: what `plan_from_first` must equal.
    fn first_by_brute_force(
        grid: &GridMap,
        starts: &[[f64; 2]],
        goal: [f64; 2],
        p: &PlanParams,
        sensed: Option<&[bool]>,
    ) -> Option<(usize, Plan)> {
        starts.iter().enumerate().find_map(|(i, &s)| plan(grid, s, goal, p, sensed).ok().map(|plan| (i, plan)))
    }

    #[test]
    fn first_start_equals_planning_from_each_in_turn() {
        // Two rooms joined by a door, a pillar, and a cut-off pocket at the top right.
        let grid = drawn(&[
            ".........#...",
            "....#....#.#.",
            "....#......#.",
            ".........###.",
            "##.######....",
            ".............",
            ".....?.......",
        ]);
        let fat = PlanParams { robot_radius_m: 0.3, margin_m: 0.1, unknown_is_occupied: true };
        let mut sensed = [false; 7 * 13];
        sensed[2 * 13 + 6] = true;
        let mut rng = crate::rng::Rng::new(7);
        let mut found = 0;
        for trial in 0..300 {
            let starts: Vec<[f64; 2]> =
                (0..1 + trial % 6).map(|_| [rng.uniform(-0.5, 13.5), rng.uniform(-0.5, 7.5)]).collect();
            let goal = [rng.uniform(0.0, 13.0), rng.uniform(0.0, 7.0)];
            for (p, mask) in [(&point_robot(), None), (&fat, Some(&sensed[..]))] {
                let expected = first_by_brute_force(&grid, &starts, goal, p, mask);
                match plan_from_first(&grid, &starts, goal, p, mask) {
                    Ok(got) => {
                        assert_eq!(Some(&got), expected.as_ref(), "starts {starts:?} goal {goal:?}");
                        found += 1;
                    }
                    Err(e) => {
                        assert!(expected.is_none(), "{e}: starts {starts:?} goal {goal:?}");
                        assert!(matches!(e, Error::Planning { .. }), "{e}");
                    }
                }
            }
        }
        // Both outcomes were exercised.
        assert!((100..600).contains(&found), "{found} of 600 found a plan");
    }

    #[test]
    fn first_start_refuses_bad_input_by_name() {
        let grid = drawn(&["....."]);
        let msg = |starts: &[[f64; 2]], goal: [f64; 2]| {
            plan_from_first(&grid, starts, goal, &point_robot(), None).unwrap_err().to_string()
        };
        assert!(msg(&[], [4.5, 0.5]).starts_with("starts_xy"));
        assert!(msg(&[[0.5, 0.5], [f64::NAN, 0.5]], [4.5, 0.5]).starts_with("starts_xy[1].x"));
        assert!(msg(&[[-3.0, 0.5], [9.0, 0.5]], [4.5, 0.5]).starts_with("starts_xy: none of the 2 starts"));
        assert!(msg(&[[0.5, 0.5]], [9.5, 0.5]).starts_with("goal: goal (9.5, 0.5) is off the map"));
    }

    #[test]
    fn same_cell_gives_start_and_goal() {
        let grid = drawn(&["..."]);
        let p = plan(&grid, [1.2, 0.5], [1.8, 0.5], &point_robot(), None).unwrap();
        assert_eq!(p.path_xy, vec![[1.2, 0.5], [1.8, 0.5]]);
        assert_eq!(p.subgoals_xy, vec![[1.8, 0.5]]);
        assert!((p.length_m - 0.6).abs() < 1e-12);
    }
}
