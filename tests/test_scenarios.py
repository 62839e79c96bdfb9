"""The experiment's generator: seeded, the known part shared across ratios, the unknown boxes
nested, clear of start and goal, gaps kept, the goal reachable in the true world."""

import itertools
import math

import pytest
from fuzzynav import ConfigError, Scenario, World, plan
from fuzzynav.scenarios import BODY_RADIUS_M, GeneratorParams, _draw, generate
from hypothesis import given, settings
from hypothesis import strategies as st

RATIOS = (0.0, 0.6, 1.0, 1.4)
SMALL = {"width_m": 18.0, "height_m": 14.0, "known_obstacles": 8, "wall_length_m": (3.0, 8.0)}


Box = tuple[float, float, float, float]


def boxes(scenario: Scenario, known: bool) -> list[Box]:
    out = []
    for o in scenario.world.obstacles[4:]:  # the first four are the arena's walls
        if o.known == known:
            v = o.vertices
            out.append(
                (float(v[:, 0].min()), float(v[:, 1].min()), float(v[:, 0].max()), float(v[:, 1].max()))
            )
    return out


def gap(a: Box, b: Box) -> float:
    return math.hypot(max(a[0] - b[2], b[0] - a[2], 0.0), max(a[1] - b[3], b[1] - a[3], 0.0))


@given(seed=st.integers(0, 10_000))
@settings(max_examples=15, deadline=None)
def test_known_part_is_the_same_at_every_ratio_and_unknowns_are_nested(seed: int) -> None:
    scenarios = [generate(seed, r, **SMALL) for r in RATIOS]
    known = [boxes(s, True) for s in scenarios]
    assert all(k == known[0] for k in known)
    assert len(known[0]) == SMALL["known_obstacles"]
    assert all(s.start_xy == scenarios[0].start_xy and s.goal_xy == scenarios[0].goal_xy for s in scenarios)
    unknown = [boxes(s, False) for s in scenarios]
    for r, u in zip(RATIOS, unknown, strict=True):
        assert len(u) == round(r * SMALL["known_obstacles"])
    for lower, higher in itertools.pairwise(unknown):
        assert higher[: len(lower)] == lower


@given(seed=st.integers(0, 10_000), ratio=st.sampled_from(RATIOS))
@settings(max_examples=15, deadline=None)
def test_worlds_keep_gaps_clearances_and_a_true_path(seed: int, ratio: float) -> None:
    p = GeneratorParams(**SMALL)  # type: ignore[arg-type]
    scenario = generate(seed, ratio, **SMALL)
    every = boxes(scenario, True) + boxes(scenario, False)
    for i, a in enumerate(every):
        for q in (scenario.start_xy, scenario.goal_xy):
            assert gap(a, (q[0], q[1], q[0], q[1])) >= p.clearance_m
        for b in every[i + 1 :]:
            assert gap(a, b) >= p.min_gap_m
        touches_boundary = a[0] <= 0 or a[1] <= 0 or a[2] >= p.width_m or a[3] >= p.height_m
        if not touches_boundary:
            assert min(a[0], a[1], p.width_m - a[2], p.height_m - a[3]) >= p.min_gap_m - 1e-9
    assert math.dist(scenario.start_xy, scenario.goal_xy) >= p.min_start_goal_m * math.hypot(
        p.width_m, p.height_m
    )
    true_grid = scenario.world.rasterize(0.1, known_only=False)
    plan(true_grid, scenario.start_xy, scenario.goal_xy, BODY_RADIUS_M, p.plan_margin_m)
    plan(scenario.known_grid, scenario.start_xy, scenario.goal_xy, BODY_RADIUS_M, p.plan_margin_m)


def test_same_seed_same_world_and_seeds_differ() -> None:
    a, b, c = generate(3, 1.0), generate(3, 1.0), generate(4, 1.0)
    assert boxes(a, True) == boxes(b, True)
    assert boxes(a, False) == boxes(b, False)
    assert boxes(a, True) != boxes(c, True)


def test_cached_draws_give_each_call_its_own_world_and_the_uncached_result() -> None:
    first = generate(5, 1.0)
    expected = (boxes(first, True), boxes(first, False), first.start_xy, first.goal_xy)
    first.world.add_box(1.0, 1.0, 1.5, 1.5, known=True)
    again = generate(5, 1.0)
    assert again.world is not first.world
    assert (boxes(again, True), boxes(again, False), again.start_xy, again.goal_xy) == expected
    _draw.cache_clear()
    fresh = generate(5, 1.0)
    assert (boxes(fresh, True), boxes(fresh, False), fresh.start_xy, fresh.goal_xy) == expected


def test_default_world_has_walls_and_boxes() -> None:
    p = GeneratorParams()
    scenario = generate(0, 0.0)
    walls = [
        b for b in boxes(scenario, True) if min(b[2] - b[0], b[3] - b[1]) == pytest.approx(p.wall_thickness_m)
    ]
    assert len(walls) == round(p.wall_fraction * p.known_obstacles)
    assert scenario.world.bounds == (0.0, 0.0, p.width_m, p.height_m)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"seed": -1, "ratio": 0.0}, "seed"),
        ({"seed": 0, "ratio": -0.5}, "ratio"),
        ({"seed": 0, "ratio": math.nan}, "ratio"),
        ({"seed": 0, "ratio": 0.0, "width_m": 0.0}, "width_m"),
        ({"seed": 0, "ratio": 0.0, "known_obstacles": -2}, "known_obstacles"),
        ({"seed": 0, "ratio": 0.0, "wall_fraction": 1.5}, "wall_fraction"),
        ({"seed": 0, "ratio": 0.0, "box_size_m": (2.0, 1.0)}, "box_size_m"),
        ({"seed": 0, "ratio": 0.0, "arena": 3}, "arena"),
        ({"seed": 0, "ratio": 0.0, "min_start_goal_m": 0.99, "max_draws": 20}, "min_start_goal_m"),
        ({"seed": 0, "ratio": 0.0, "width_m": 8.0, "height_m": 6.0}, "wall_length_m"),
        (
            {
                "seed": 0,
                "ratio": 0.0,
                "width_m": 16.0,
                "height_m": 12.0,
                "wall_length_m": (3.0, 8.0),
                "known_obstacles": 60,
                "max_draws": 50,
            },
            "known_obstacles",
        ),
        (
            {
                "seed": 0,
                "ratio": 40.0,
                "width_m": 16.0,
                "height_m": 12.0,
                "wall_length_m": (3.0, 8.0),
                "known_obstacles": 2,
                "max_draws": 60,
            },
            "ratio",
        ),
    ],
)
def test_bad_parameters_name_the_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        generate(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("cell_m", [0.0, -0.1, math.nan, math.inf])
def test_scenario_refuses_a_bad_cell_size_at_once(cell_m: float) -> None:
    # The known grid is rasterized on first use, but a bad cell size is refused up front.
    with pytest.raises(ConfigError, match=r"^cell_m = "):
        Scenario(World(5.0, 5.0), (1.0, 1.0), (4.0, 4.0), cell_m=cell_m)


def test_scenario_rasterizes_its_known_grid_once() -> None:
    world = World(5.0, 5.0)
    world.add_box(2.0, 2.0, 3.0, 3.0, known=True)
    world.add_box(0.5, 3.5, 1.0, 4.0, known=False)
    scenario = Scenario(world, (1.0, 1.0), (4.0, 4.0), cell_m=0.25)
    grid = scenario.known_grid
    assert scenario.known_grid is grid
    assert grid.cell_m == 0.25
    assert (grid.occupied == world.rasterize(0.25, known_only=True).occupied).all()
    assert grid.occupied.sum() == 16
