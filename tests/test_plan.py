"""Planning: configuration space, NF1 paths, subgoals, sensed obstacles, and bad input."""

import itertools
import math

import numpy as np
import pytest
from fuzzynav import ConfigError, GridMap, Plan, PlanningError, World, plan, plan_from_first
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

NOMAD_RADIUS_M = 0.2625


def dilate_reference(occupied: NDArray[np.bool_], radius_cells: float) -> NDArray[np.bool_]:
    """Every cell against every occupied cell: blocked when its centre is closer than the radius
    to the occupied cell's square."""
    rows, cols = occupied.shape
    out = occupied.copy()
    rr, cc = np.mgrid[0:rows, 0:cols]
    for r, c in zip(*np.nonzero(occupied), strict=True):
        fr = np.maximum(np.abs(rr - r) - 0.5, 0.0)
        fc = np.maximum(np.abs(cc - c) - 0.5, 0.0)
        out |= fr**2 + fc**2 < radius_cells**2
    return out


def c_space_reference(grid: GridMap, clearance_m: float) -> NDArray[np.bool_]:
    """The plan's configuration space: occupied and unknown cells, ringed by occupied cells
    outside the map, grown by the clearance."""
    blocked = np.pad(grid.occupied | grid.unknown, 1, constant_values=True)
    return dilate_reference(blocked, clearance_m / grid.cell_m)[1:-1, 1:-1]


def cells_touched(grid: GridMap, p: NDArray[np.float64], q: NDArray[np.float64]) -> set[tuple[int, int]]:
    """Cells a dense sampling of segment p -> q lands in (a subset of what the walk visits)."""
    out = set()
    for t in np.linspace(0.0, 1.0, 2000):
        # (1 - t) p + t q lands exactly on both end points; p + t (q - p) can miss q by a
        # rounding and fall in the cell next to it when q lies on a cell edge.
        cell = grid.world_to_cell(*((1.0 - t) * p + t * q))
        if cell is not None:
            out.add(cell)
    return out


def check_plan(grid: GridMap, result: Plan, start: tuple[float, float], goal: tuple[float, float]) -> None:
    """The invariants of every plan."""
    cells = result.path_cells
    u = result.potential
    free = ~result.c_space
    assert cells.dtype == np.int64
    for r, c in cells:
        assert free[r, c], f"path cell ({r}, {c}) is blocked in C-space"
    steps = u[cells[:-1, 0], cells[:-1, 1]] - u[cells[1:, 0], cells[1:, 1]]
    np.testing.assert_array_equal(steps, np.ones(len(cells) - 1))
    assert u[cells[-1, 0], cells[-1, 1]] == 0.0
    assert np.abs(np.diff(cells, axis=0)).sum(axis=1).tolist() == [1] * (len(cells) - 1)
    np.testing.assert_array_equal(result.path_xy[0], start)
    np.testing.assert_array_equal(result.path_xy[-1], goal)
    np.testing.assert_array_equal(result.subgoals_xy[-1], goal)
    corners = np.vstack([np.asarray(start)[None, :], result.subgoals_xy])
    for p, q in itertools.pairwise(corners):
        for r, c in cells_touched(grid, p, q):
            assert free[r, c], f"segment {p} -> {q} crosses blocked cell ({r}, {c})"
    assert math.isclose(result.length_m, float(np.linalg.norm(np.diff(corners, axis=0), axis=1).sum()))
    # Every subgoal is a point of the path.
    path_points = {tuple(p) for p in result.path_xy.tolist()}
    assert all(tuple(s) in path_points for s in result.subgoals_xy.tolist())


# --- fixtures by hand ---------------------------------------------------------------------------


def room_grid(world: World) -> GridMap:
    return world.rasterize(0.1)


def test_corridor_is_one_straight_segment() -> None:
    world = World(10.0, 3.0)
    world.add_box(0.0, 0.0, 10.0, 1.0)
    world.add_box(0.0, 2.0, 10.0, 3.0)
    grid = room_grid(world)
    result = plan(grid, (0.5, 1.5), (9.5, 1.5), NOMAD_RADIUS_M)
    check_plan(grid, result, (0.5, 1.5), (9.5, 1.5))
    np.testing.assert_array_equal(result.subgoals_xy, [[9.5, 1.5]])
    assert result.length_m == pytest.approx(9.0)


def test_u_trap_is_walked_around() -> None:
    # A U open to the left, the start inside it, the goal behind its closed right side.
    world = World(12.0, 10.0)
    world.add_box(3.0, 2.0, 8.0, 2.5)
    world.add_box(3.0, 7.5, 8.0, 8.0)
    world.add_box(7.5, 2.0, 8.0, 8.0)
    grid = room_grid(world)
    start, goal = (6.0, 5.0), (10.5, 5.0)
    result = plan(grid, start, goal, NOMAD_RADIUS_M)
    check_plan(grid, result, start, goal)
    xs = result.path_xy[:, 0]
    assert xs.min() < 3.0, "the path must leave the U through its open side"
    assert result.length_m > 2 * (6.0 - 3.0) + (10.5 - 3.0)
    assert len(result.subgoals_xy) >= 3


def test_wall_with_one_gap_goes_through_the_gap() -> None:
    world = World(10.0, 10.0)
    world.add_box(0.0, 4.8, 6.0, 5.2)
    world.add_box(7.0, 4.8, 10.0, 5.2)
    grid = room_grid(world)
    start, goal = (1.0, 1.0), (1.0, 9.0)
    result = plan(grid, start, goal, NOMAD_RADIUS_M)
    check_plan(grid, result, start, goal)
    crossing = result.path_xy[np.argmin(np.abs(result.path_xy[:, 1] - 5.0))]
    assert 6.0 < crossing[0] < 7.0
    # To the gap, through it (NF1 hugs its corners, so a few short legs there), to the goal.
    assert 2 <= len(result.subgoals_xy) <= 6
    assert result.length_m < 1.2 * (math.dist(start, (6.5, 5.0)) + math.dist((6.5, 5.0), goal))


def test_a_gap_narrower_than_the_robot_is_refused() -> None:
    world = World(10.0, 10.0)
    world.add_box(0.0, 4.8, 6.0, 5.2)
    world.add_box(6.5, 4.8, 10.0, 5.2)
    grid = room_grid(world)
    assert plan(grid, (1.0, 1.0), (1.0, 9.0), 0.1).length_m > 0
    with pytest.raises(PlanningError, match=r"^goal: .*cannot be reached from start"):
        plan(grid, (1.0, 1.0), (1.0, 9.0), NOMAD_RADIUS_M)


def test_sensed_obstacles_are_merged_without_changing_the_map() -> None:
    world = World(10.0, 10.0)
    world.add_box(0.0, 4.8, 6.0, 5.2)
    world.add_box(7.0, 4.8, 10.0, 5.2)
    grid = room_grid(world)
    before = grid.occupancy.copy()
    sensed = np.zeros(grid.shape, dtype=bool)
    sensed[47:53, 60:70] = True  # something now stands in the gap
    with pytest.raises(PlanningError, match="cannot be reached"):
        plan(grid, (1.0, 1.0), (1.0, 9.0), NOMAD_RADIUS_M, sensed=sensed)
    np.testing.assert_array_equal(grid.occupancy, before)
    merged = grid.with_occupied(sensed)
    np.testing.assert_array_equal(merged.occupied, grid.occupied | sensed)
    np.testing.assert_array_equal(grid.occupancy, before)
    with pytest.raises(ConfigError, match=r"^sensed"):
        plan(grid, (1.0, 1.0), (1.0, 9.0), NOMAD_RADIUS_M, sensed=sensed[:10])
    with pytest.raises(ConfigError, match=r"^mask"):
        grid.with_occupied(sensed[:, :5])


def test_unknown_cells_block_unless_told_otherwise() -> None:
    occupancy = np.zeros((10, 30), dtype=np.int8)
    occupancy[:, 15] = -1
    grid = GridMap(occupancy, 0.1)
    with pytest.raises(PlanningError, match="cannot be reached"):
        plan(grid, (0.5, 0.5), (2.5, 0.5), 0.0, 0.0)
    result = plan(grid, (0.5, 0.5), (2.5, 0.5), 0.0, 0.0, unknown_is_occupied=False)
    check_plan(grid, result, (0.5, 0.5), (2.5, 0.5))


# --- properties ---------------------------------------------------------------------------------


@st.composite
def box_worlds(draw: st.DrawFn) -> tuple[World, tuple[float, float], tuple[float, float]]:
    world = World(8.0, 6.0)
    for _ in range(draw(st.integers(0, 8))):
        x0 = draw(st.floats(0.0, 7.0))
        y0 = draw(st.floats(0.0, 5.0))
        w = draw(st.floats(0.1, 2.5))
        h = draw(st.floats(0.1, 2.5))
        world.add_box(x0, y0, min(x0 + w, 8.0), min(y0 + h, 6.0))
    start = (draw(st.floats(0.05, 7.95)), draw(st.floats(0.05, 5.95)))
    goal = (draw(st.floats(0.05, 7.95)), draw(st.floats(0.05, 5.95)))
    return world, start, goal


@settings(max_examples=150, deadline=None)
@given(box_worlds(), st.floats(0.0, 0.4))
def test_every_plan_keeps_the_invariants(
    case: tuple[World, tuple[float, float], tuple[float, float]], radius_m: float
) -> None:
    world, start, goal = case
    grid = world.rasterize(0.1)
    try:
        result = plan(grid, start, goal, radius_m)
    except PlanningError as e:
        # Only the three documented reasons, and they must be true.
        message = str(e)
        c_space = c_space_reference(grid, radius_m + 0.05)
        s, g = grid.world_to_cell(*start), grid.world_to_cell(*goal)
        assert s is not None
        assert g is not None
        if message.startswith("start:"):
            assert c_space[s]
        elif c_space[g]:
            assert message.startswith("goal:")
        else:
            assert "cannot be reached" in message
            from fuzzynav import nf1

            assert np.isinf(nf1(c_space, g)[s])
        return
    check_plan(grid, result, start, goal)
    np.testing.assert_array_equal(result.c_space, c_space_reference(grid, radius_m + 0.05))


@settings(max_examples=100, deadline=None)
@given(
    st.integers(1, 25),
    st.integers(1, 25),
    st.floats(0.0, 0.5),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
)
def test_dilation_is_an_exact_disk_and_monotone(
    rows: int, cols: int, density: float, seed: int, r1: float, r2: float
) -> None:
    occupied = np.random.default_rng(seed).random((rows, cols)) < density
    occupancy = np.where(occupied, 100, 0).astype(np.int8)
    occupancy[np.random.default_rng(seed + 1).random((rows, cols)) < 0.1] = -1
    occupancy[occupied] = 100
    grid = GridMap(occupancy, 0.1, origin=(-1.0, 2.0))
    small, large = sorted((r1, r2))
    a, b = grid.dilate(small), grid.dilate(large)
    np.testing.assert_array_equal(a.occupied, dilate_reference(occupied, small / 0.1))
    assert not (a.occupied & ~b.occupied).any(), "a larger radius freed a cell"
    assert (a.occupied >= grid.occupied).all()
    # Cells the growth does not reach keep their value; unknown stays unknown.
    untouched = ~a.occupied
    np.testing.assert_array_equal(a.occupancy[untouched], grid.occupancy[untouched])
    assert a.origin == grid.origin
    assert a.cell_m == grid.cell_m


@settings(max_examples=100, deadline=None)
@given(box_worlds(), st.lists(st.tuples(st.floats(-0.5, 8.5), st.floats(-0.5, 6.5)), min_size=1, max_size=8))
def test_plan_from_first_equals_plan_on_each_start_in_turn(
    case: tuple[World, tuple[float, float], tuple[float, float]], more_starts: list[tuple[float, float]]
) -> None:
    world, start, goal = case
    grid = world.rasterize(0.1)
    starts = [start, *more_starts]
    sensed = np.zeros(grid.occupied.shape, dtype=bool)
    sensed[::7, ::5] = True
    for mask in (None, sensed):
        expected: tuple[int, Plan] | None = None
        for i, s in enumerate(starts):
            try:
                expected = (i, plan(grid, s, goal, NOMAD_RADIUS_M, sensed=mask))
                break
            except PlanningError:
                continue
        if expected is None:
            with pytest.raises(PlanningError):
                plan_from_first(grid, starts, goal, NOMAD_RADIUS_M, sensed=mask)
            continue
        index, got = plan_from_first(grid, np.array(starts), goal, NOMAD_RADIUS_M, sensed=mask)
        assert index == expected[0]
        for name in ("path_xy", "path_cells", "subgoals_xy", "potential", "c_space"):
            np.testing.assert_array_equal(getattr(got, name), getattr(expected[1], name), err_msg=name)
        assert got.length_m == expected[1].length_m


def test_plan_from_first_skips_blocked_starts_and_names_bad_input(gap_grid: GridMap) -> None:
    starts = [(5.0, 5.0), (-1.0, 1.0), (1.0, 1.0)]
    index, result = plan_from_first(gap_grid, starts, (9.0, 9.0), NOMAD_RADIUS_M)
    assert index == 2
    check_plan(gap_grid, result, (1.0, 1.0), (9.0, 9.0))
    with pytest.raises(PlanningError, match=r"^starts_xy: none of the 2 starts"):
        plan_from_first(gap_grid, [(5.0, 5.0), (-1.0, 1.0)], (9.0, 9.0), NOMAD_RADIUS_M)
    with pytest.raises(PlanningError, match=r"^goal: .* is in an obstacle"):
        plan_from_first(gap_grid, [(1.0, 1.0)], (5.0, 5.0), NOMAD_RADIUS_M)
    with pytest.raises(ConfigError, match=r"^starts_xy\b"):
        plan_from_first(gap_grid, np.zeros((0, 2)), (9.0, 9.0), NOMAD_RADIUS_M)
    with pytest.raises(ConfigError, match=r"^starts_xy\[1\]\.y"):
        plan_from_first(gap_grid, [(1.0, 1.0), (2.0, math.nan)], (9.0, 9.0), NOMAD_RADIUS_M)
    with pytest.raises(ConfigError, match=r"^starts_xy\b"):
        plan_from_first(gap_grid, [(1.0, 1.0, 1.0)], (9.0, 9.0), NOMAD_RADIUS_M)


# --- errors -------------------------------------------------------------------------------------


@pytest.fixture
def gap_grid() -> GridMap:
    world = World(10.0, 10.0)
    world.add_box(4.0, 4.0, 6.0, 6.0)
    return world.rasterize(0.1)


@pytest.mark.parametrize(
    ("start", "goal", "pattern"),
    [
        ((-0.5, 1.0), (9.0, 9.0), r"^start: start \(-0\.5, 1(\.0)?\) is off the map"),
        ((1.0, 1.0), (9.0, 10.5), r"^goal: goal \(9(\.0)?, 10\.5\) is off the map"),
        ((5.0, 5.0), (9.0, 9.0), r"^start: .* is in an obstacle"),
        ((1.0, 1.0), (5.0, 5.0), r"^goal: .* is in an obstacle"),
        ((3.8, 5.0), (9.0, 9.0), r"^start: .* is within robot_radius_m \+ margin_m = 0\.3125 m"),
        ((0.1, 5.0), (9.0, 9.0), r"^start: .* is within robot_radius_m \+ margin_m .* or of the map's edge"),
    ],
)
def test_bad_start_or_goal_is_a_planning_error(
    gap_grid: GridMap, start: tuple[float, float], goal: tuple[float, float], pattern: str
) -> None:
    with pytest.raises(PlanningError, match=pattern):
        plan(gap_grid, start, goal, NOMAD_RADIUS_M)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"start_xy": (math.nan, 1.0)}, "start_xy.x"),
        ({"goal_xy": (1.0, math.inf)}, "goal_xy.y"),
        ({"start_xy": (1.0, 2.0, 3.0)}, "start_xy"),
        ({"robot_radius_m": -0.1}, "robot_radius_m"),
        ({"robot_radius_m": math.nan}, "robot_radius_m"),
        ({"margin_m": -1.0}, "margin_m"),
    ],
)
def test_bad_arguments_are_config_errors(gap_grid: GridMap, kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {"start_xy": (1.0, 1.0), "goal_xy": (9.0, 9.0), "robot_radius_m": 0.2}
    args.update(kwargs)
    with pytest.raises(ConfigError, match=rf"^{field}\b"):
        plan(gap_grid, **args)  # type: ignore[arg-type]


def test_dilate_refuses_a_bad_radius(gap_grid: GridMap) -> None:
    for bad in (-0.1, math.nan, math.inf):
        with pytest.raises(ConfigError, match=r"^radius_m"):
            gap_grid.dilate(bad)


def test_plan_arrays_are_read_only(gap_grid: GridMap) -> None:
    result = plan(gap_grid, (1.0, 1.0), (9.0, 9.0), NOMAD_RADIUS_M)
    check_plan(gap_grid, result, (1.0, 1.0), (9.0, 9.0))
    with pytest.raises(ValueError, match="read-only"):
        result.path_xy[0, 0] = 3.0
    assert repr(result).startswith("Plan(path points=")
