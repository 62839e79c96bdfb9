"""Localizer: behavior LO, correcting a belief by matching readings to the known map."""

import math

import numpy as np
import pytest
from fuzzynav import ConfigError, GridMap, Localization, Localizer, Nomad200, Rng, World
from hypothesis import given, settings
from hypothesis import strategies as st

MAX_XY_M = 0.1
MAX_THETA_RAD = math.radians(2.0)


def known_room() -> World:
    """The acceptance room: 10 m x 8 m with four known boxes."""
    world = World(10.0, 8.0)
    world.add_box(2.0, 2.0, 3.0, 2.6)
    world.add_box(6.5, 1.0, 7.2, 2.5)
    world.add_box(4.0, 5.5, 5.5, 6.0)
    world.add_box(8.0, 5.0, 8.6, 7.0)
    return world


def free_pose(world: World, rng: Rng) -> tuple[float, float, float]:
    """A random pose whose body (plus 5 cm) is clear of every obstacle."""
    while True:
        x, y = rng.uniform(0.8, 9.2), rng.uniform(0.8, 7.2)
        if not world.collides_disk(x, y, Nomad200().body_radius_m + 0.05, known_only=False):
            return x, y, rng.uniform(-math.pi, math.pi)


def angle_error(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def offset_belief(truth: tuple[float, float, float], rng: Rng) -> tuple[float, float, float]:
    """0.4 m off in a random direction and 8 degrees off in a random sense."""
    direction = rng.uniform(0.0, 2 * math.pi)
    sense = 1.0 if rng.uniform() < 0.5 else -1.0
    return (
        truth[0] + 0.4 * math.cos(direction),
        truth[1] + 0.4 * math.sin(direction),
        truth[2] + sense * math.radians(8.0),
    )


def success_rate(world: World, trials: int) -> tuple[int, list[Localization]]:
    """Corrected beliefs within 0.1 m and 2 degrees of the truth, over seeded trials."""
    loc = Localizer(world.rasterize(0.1, known_only=True))
    robot = Nomad200()
    good, results = 0, []
    for seed in range(trials):
        rng = Rng(seed)
        truth = free_pose(world, rng)
        belief = offset_belief(truth, rng)
        scan = robot.read(world, truth, rng)
        result = loc.localize(belief, scan.sonar_m, scan.ir_m)
        results.append(result)
        x, y, theta = result.pose
        if (
            result.found
            and math.hypot(x - truth[0], y - truth[1]) <= MAX_XY_M
            and angle_error(theta, truth[2]) <= MAX_THETA_RAD
        ):
            good += 1
    return good, results


def test_acceptance_corrects_04_m_and_8_degrees_in_a_known_room() -> None:
    good, results = success_rate(known_room(), 200)
    assert good >= 190, f"{good}/200 within 0.1 m and 2 degrees"
    assert all(0.0 <= r.quality <= 1.0 for r in results)


def test_unknown_obstacles_do_not_drag_the_estimate() -> None:
    world = known_room()
    # Unknown clutter: not in the map the localizer matches against.
    world.add_box(1.0, 4.0, 1.4, 4.4, known=False)
    world.add_box(5.0, 3.0, 5.6, 3.3, known=False)
    world.add_box(3.0, 6.8, 3.5, 7.3, known=False)
    world.add_box(7.5, 3.8, 7.8, 4.4, known=False)
    world.add_box(8.8, 1.2, 9.3, 1.5, known=False)
    good, _ = success_rate(world, 200)
    assert good >= 170, f"{good}/200 with unknown obstacles"


def test_featureless_world_is_not_found_and_keeps_the_belief() -> None:
    world = World(40.0, 40.0)
    loc = Localizer(world.rasterize(0.1, known_only=True))
    scan = Nomad200().read(world, (20.0, 20.0, 0.3), Rng(1))
    belief = (20.2, 19.9, 0.35)
    result = loc.localize(belief, scan.sonar_m, scan.ir_m)
    assert not result.found
    assert result.pose == belief
    assert result.hits == 0
    assert "too few hits" in result.reason


def test_a_corridor_is_ambiguous_along_its_axis() -> None:
    # Two parallel walls 1.2 m apart and 30 m long: nothing fixes the position along them.
    world = World(30.0, 1.2)
    loc = Localizer(world.rasterize(0.1, known_only=True))
    scan = Nomad200().read(world, (15.0, 0.6, 0.0), Rng(2))
    belief = (15.3, 0.6, 0.05)
    result = loc.localize(belief, scan.sonar_m, scan.ir_m)
    assert not result.found
    assert result.pose == belief
    assert "cluster" in result.reason


def test_noise_free_readings_at_the_belief_stay_put() -> None:
    world = known_room()
    loc = Localizer(world.rasterize(0.1, known_only=True))
    pose = (4.3, 3.7, 0.4)
    scan = Nomad200().predict(world, pose, known_only=True)
    result = loc.localize(pose, scan.sonar_m, scan.ir_m)
    assert result.found
    assert math.hypot(result.pose[0] - pose[0], result.pose[1] - pose[1]) < 0.02
    assert angle_error(result.pose[2], pose[2]) < math.radians(0.5)
    assert result.quality == 1.0
    assert result.candidates > 1000


def test_same_input_same_result() -> None:
    world = known_room()
    loc = Localizer(world.rasterize(0.1, known_only=True))
    scan = Nomad200().read(world, (6.0, 4.0, 1.0), Rng(9))
    a = loc.localize((6.3, 4.2, 1.1), scan.sonar_m, scan.ir_m)
    b = loc.localize((6.3, 4.2, 1.1), scan.sonar_m, scan.ir_m)
    assert a.pose == b.pose
    assert a.quality == b.quality
    assert a.margin == b.margin
    assert a.cluster_size == b.cluster_size


def test_distance_field_is_exact_in_front_of_walls() -> None:
    loc = Localizer(known_room().rasterize(0.1, known_only=True))
    assert loc.distance_m(0.37, 4.03) == pytest.approx(0.37, abs=1e-12)
    assert loc.distance_m(2.5, 1.75) == pytest.approx(0.25, abs=1e-12)
    assert loc.distance_m(-0.5, 4.0) == pytest.approx(0.5, abs=1e-12)
    free_outside = Localizer(known_room().rasterize(0.1, known_only=True), outside_is_occupied=False)
    assert free_outside.distance_m(0.37, 4.03) > 1.0


@settings(max_examples=40, deadline=None)
@given(
    x=st.floats(0.5, 9.5),
    y=st.floats(0.5, 7.5),
    theta=st.floats(-10.0, 10.0),
    seed=st.integers(0, 2**32),
)
def test_any_belief_gives_a_bounded_answer(x: float, y: float, theta: float, seed: int) -> None:
    world = known_room()
    loc = _shared_localizer()
    rng = Rng(seed)
    truth = free_pose(world, rng)
    scan = Nomad200().read(world, truth, rng)
    result = loc.localize((x, y, theta), scan.sonar_m, scan.ir_m)
    assert 0.0 <= result.quality <= 1.0
    assert 0 <= result.hits <= 32
    if result.found:
        # The answer stays in the search window plus the refinements' reach (0.3 m, 10.5 deg).
        assert abs(result.pose[0] - x) <= 0.85
        assert abs(result.pose[1] - y) <= 0.85
        assert abs(result.pose[2] - theta) <= math.radians(21)
    else:
        assert result.pose == (x, y, theta)
        assert result.reason


_LOCALIZER: list[Localizer] = []


def _shared_localizer() -> Localizer:
    if not _LOCALIZER:
        _LOCALIZER.append(Localizer(known_room().rasterize(0.1, known_only=True)))
    return _LOCALIZER[0]


def test_parameters_are_exposed() -> None:
    loc = Localizer(GridMap.from_occupied(np.zeros((5, 5), dtype=bool), 0.1), keep_count=20)
    assert loc.keep_count == 20
    assert loc.search_xy_m == 0.5
    assert loc.search_theta_rad == pytest.approx(math.radians(10))
    assert loc.cluster_theta_rad == pytest.approx(math.radians(5))
    assert loc.outside_is_occupied
    assert "Localizer(" in repr(loc)


GRID = GridMap.from_occupied(np.zeros((20, 20), dtype=bool), 0.1)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"search_xy_m": 0.0}, "search_xy_m"),
        ({"search_theta_rad": -1.0}, "search_theta_rad"),
        ({"step_xy_m": math.nan}, "step_xy_m"),
        ({"step_theta_rad": 0.0}, "step_theta_rad"),
        ({"keep_count": 0}, "keep_count"),
        ({"keep_count": -3}, "keep_count"),
        ({"cluster_xy_m": -0.1}, "cluster_xy_m"),
        ({"cluster_theta_rad": math.inf}, "cluster_theta_rad"),
        ({"robust_cutoff_m": 0.0}, "robust_cutoff_m"),
        ({"min_margin": -1.0}, "min_margin"),
        ({"min_inlier_fraction": -0.1}, "min_inlier_fraction"),
        ({"step_xy_m": 1e-5}, "step_xy_m"),
        ({"refine_levels": 100}, "refine_levels"),
    ],
)
def test_bad_parameters_name_the_field(kwargs: dict[str, float], field: str) -> None:
    with pytest.raises(ConfigError, match=rf"^{field} = "):
        Localizer(GRID, **kwargs)  # type: ignore[arg-type]


def test_bad_types_are_type_errors() -> None:
    with pytest.raises(TypeError):
        Localizer("not a grid")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        Localizer(GRID, search_xy_m="wide")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        Localizer(GRID, robot="nomad")  # type: ignore[arg-type]


def test_bad_readings_and_poses_name_the_field() -> None:
    loc = Localizer(GRID)
    sonar, ir = np.full(16, 1.0), np.full(16, 0.5)
    with pytest.raises(ConfigError, match=r"^pose\.x = "):
        loc.localize((math.nan, 0.0, 0.0), sonar, ir)
    with pytest.raises(ConfigError, match=r"^pose\.theta = "):
        loc.localize((0.0, 0.0, math.inf), sonar, ir)
    with pytest.raises(ConfigError, match=r"^sonar_m length = 15"):
        loc.localize((0.0, 0.0, 0.0), sonar[:15], ir)
    with pytest.raises(ConfigError, match=r"^ir_m length = 17"):
        loc.localize((0.0, 0.0, 0.0), sonar, np.full(17, 0.5))
    bad = sonar.copy()
    bad[3] = math.nan
    with pytest.raises(ConfigError, match=r"^sonar_m\[3\] = NaN"):
        loc.localize((0.0, 0.0, 0.0), bad, ir)
    bad[3] = -0.2
    with pytest.raises(ConfigError, match=r"^sonar_m\[3\] = -0\.2"):
        loc.localize((0.0, 0.0, 0.0), bad, ir)
    with pytest.raises(ConfigError, match=r"^ir_m\[0\] = 2\.0"):
        loc.localize((0.0, 0.0, 0.0), sonar, np.r_[2.0, np.full(15, 0.5)])
    with pytest.raises(ConfigError, match=r"^sonar_m = "):
        loc.localize((0.0, 0.0, 0.0), ["a"] * 16, ir)
    with pytest.raises(ConfigError, match=r"^pose = "):
        loc.localize((0.0, 0.0), sonar, ir)
    with pytest.raises(TypeError):
        loc.localize((0.0, 0.0, 0.0), sonar, ir, 3)  # type: ignore[call-arg]
