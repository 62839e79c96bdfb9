"""Nomad200: SPEC §3 defaults, the sensor model against a brute force, noise and bumper."""

import math
from typing import Any

import numpy as np
import pytest
from fuzzynav import ConfigError, Nomad200, Rng, Scan, World
from fuzzynav.demo import demo_world
from hypothesis import example, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

INCH = 0.0254

SPEC_DEFAULTS: dict[str, float] = {
    "body_radius_m": 0.2625,
    "sensor_ring_radius_m": 0.225,
    "sonar_count": 16,
    "sonar_min_range_m": 17 * INCH,
    "sonar_max_range_m": 255 * INCH,
    "sonar_cone_rad": math.radians(25.0),
    "sonar_rays": 5,
    "sonar_noise_m": 0.01,
    "sonar_noise_per_m": 0.02,
    "ir_count": 16,
    "ir_max_range_m": 36 * INCH,
    "ir_beam_rad": math.radians(10.0),
    "ir_rays": 3,
    "ir_noise_m": 0.01,
    "bumper_rings": 2,
    "bumper_switches": 10,
    "bumper_travel_m": 0.01,
    "max_speed_mps": 0.5,
    "max_turn_rate_radps": math.radians(60.0),
    "max_accel_mps2": 0.5,
    "max_turn_accel_radps2": math.radians(120.0),
}

# A valid value different from the default, per parameter.
OVERRIDES: dict[str, float] = {
    "body_radius_m": 0.3,
    "sensor_ring_radius_m": 0.2,
    "sonar_count": 8,
    "sonar_min_range_m": 0.2,
    "sonar_max_range_m": 4.0,
    "sonar_cone_rad": 0.5,
    "sonar_rays": 3,
    "sonar_noise_m": 0.05,
    "sonar_noise_per_m": 0.0,
    "ir_count": 4,
    "ir_max_range_m": 0.5,
    "ir_beam_rad": 0.0,
    "ir_rays": 1,
    "ir_noise_m": 0.0,
    "bumper_rings": 1,
    "bumper_switches": 12,
    "bumper_travel_m": 0.0,
    "max_speed_mps": 1.2192,
    "max_turn_rate_radps": 2.0,
    "max_accel_mps2": 1.0,
    "max_turn_accel_radps2": 3.0,
}


def test_defaults_are_spec_section_3() -> None:
    robot = Nomad200()
    assert set(SPEC_DEFAULTS) == set(OVERRIDES)
    for name, value in SPEC_DEFAULTS.items():
        got = getattr(robot, name)
        if isinstance(value, int):
            assert got == value, name
            assert isinstance(got, int), name
        else:
            assert got == pytest.approx(value, abs=1e-12), name
    assert robot.sonar_min_range_m == pytest.approx(0.4318, abs=1e-12)
    assert robot.sonar_max_range_m == pytest.approx(6.477, abs=1e-12)
    assert robot.ir_max_range_m == pytest.approx(0.9144, abs=1e-12)


def test_default_scan_sizes() -> None:
    scan = Nomad200().predict(World(5.0, 5.0), (2.5, 2.5, 0.0))
    assert scan.sonar_m.shape == (16,)
    assert scan.sonar_m.dtype == np.float64
    assert scan.ir_m.shape == (16,)
    assert scan.ir_m.dtype == np.float64
    assert scan.bumper.shape == (20,)
    assert scan.bumper.dtype == np.bool_


@pytest.mark.parametrize("name", list(OVERRIDES))
def test_every_parameter_is_overridable_by_keyword(name: str) -> None:
    kwargs: dict[str, Any] = {name: OVERRIDES[name]}
    robot = Nomad200(**kwargs)
    assert getattr(robot, name) == OVERRIDES[name]
    for other, value in SPEC_DEFAULTS.items():
        if other != name:
            assert getattr(robot, other) == pytest.approx(value, abs=1e-12), other
    scan = robot.predict(World(5.0, 5.0), (2.5, 2.5, 0.0))
    assert scan.sonar_m.shape == (robot.sonar_count,)
    assert scan.ir_m.shape == (robot.ir_count,)
    assert scan.bumper.shape == (robot.bumper_rings * robot.bumper_switches,)


def test_parameters_are_keyword_only() -> None:
    with pytest.raises(TypeError):
        Nomad200(0.3)  # type: ignore[call-arg]


def test_none_takes_the_default() -> None:
    assert Nomad200(sonar_count=None, body_radius_m=None).sonar_count == 16


# --- the sensor model against a brute force ----------------------------------------------------


def cone_offsets(cone: float, rays: int) -> list[float]:
    if rays == 1:
        return [0.0]
    step = cone / (rays - 1)
    return [-cone / 2 + step * k for k in range(rays)]


def brute_ranges(
    world: World,
    pose: tuple[float, float, float],
    count: int,
    ring: float,
    cone: float,
    rays: int,
    max_range: float,
    known_only: bool,
    turn: float = 0.0,
) -> NDArray[np.float64]:
    """Per sensor: min over the cone's rays of World.cast_rays from the sensor's ring position,
    every ray turned by `turn` radians."""
    x, y, theta = pose
    origins, angles = [], []
    for i in range(count):
        phi = theta + 2 * math.pi * i / count
        origin = (x + ring * math.cos(phi), y + ring * math.sin(phi))
        for off in cone_offsets(cone, rays):
            origins.append(origin)
            angles.append(phi + off + turn)
    out = world.cast_rays(
        np.array(origins).reshape(-1, 2), np.array(angles), max_range, known_only=known_only
    )
    return np.asarray(out.reshape(count, rays).min(axis=1), dtype=np.float64)


def assert_within_rounding_of_brute_force(
    got: NDArray[np.float64], ranges: list[NDArray[np.float64]], lo: float, hi: float
) -> None:
    """The scan builds each ray's direction and origin by rotations (one sin_cos per sensor), the
    reference by adding angles: they agree to ~1e-16, which a grazing ray, or an origin on an
    obstacle's face (inside it or just outside), can turn into a larger range difference. So
    each reading must lie within the span of the reference at the exact pose and angles, at
    angles turned by +-1e-12 rad and at the pose moved by +-1e-12 m along x and y (then
    saturated as the sensor does)."""
    stack = np.clip(np.stack(ranges), lo, hi)
    assert (got >= stack.min(axis=0) - 1e-12).all(), (got, stack)
    assert (got <= stack.max(axis=0) + 1e-12).all(), (got, stack)


@settings(max_examples=100, deadline=None)
@example(
    x=1.0,
    y=0.0,
    theta=2.220446049250313e-16,
    known_only=False,
    sonar_rays=1,
    cone_deg=0.0,
    ir_rays=1,
    ring=0.25,
)
@example(
    x=0.0,
    y=1.0,
    theta=2.220446049250313e-16,
    known_only=False,
    sonar_rays=1,
    cone_deg=0.0,
    ir_rays=1,
    ring=0.25,
)
@given(
    x=st.floats(0.0, 10.0),
    y=st.floats(0.0, 8.0),
    theta=st.floats(-10.0, 10.0),
    known_only=st.booleans(),
    sonar_rays=st.integers(1, 7),
    cone_deg=st.floats(0.0, 60.0),
    ir_rays=st.integers(1, 4),
    ring=st.floats(0.0, 0.3),
)
def test_predict_equals_brute_force_over_cast_rays(
    x: float,
    y: float,
    theta: float,
    known_only: bool,
    sonar_rays: int,
    cone_deg: float,
    ir_rays: int,
    ring: float,
) -> None:
    robot = Nomad200(
        sonar_rays=sonar_rays,
        sonar_cone_rad=math.radians(cone_deg),
        ir_rays=ir_rays,
        sensor_ring_radius_m=ring,
    )
    world = demo_world()
    pose = (x, y, theta)
    scan = robot.predict(world, pose, known_only=known_only)
    # The exact pose and angles first (sonar[0] below), then the nudged ones.
    nudges = [(0.0, 0.0, 0.0), (0.0, 0.0, -1e-12), (0.0, 0.0, 1e-12)] + [
        (dx, dy, 0.0) for dx, dy in ((1e-12, 0.0), (-1e-12, 0.0), (0.0, 1e-12), (0.0, -1e-12))
    ]
    nudged = [((x + dx, y + dy, theta), turn) for dx, dy, turn in nudges]
    sonar = [
        brute_ranges(
            world, at, 16, ring, robot.sonar_cone_rad, sonar_rays, robot.sonar_max_range_m, known_only, turn
        )
        for at, turn in nudged
    ]
    ir = [
        brute_ranges(world, at, 16, ring, robot.ir_beam_rad, ir_rays, robot.ir_max_range_m, known_only, turn)
        for at, turn in nudged
    ]
    assert_within_rounding_of_brute_force(
        scan.sonar_m, sonar, robot.sonar_min_range_m, robot.sonar_max_range_m
    )
    assert_within_rounding_of_brute_force(scan.ir_m, ir, 0.0, robot.ir_max_range_m)
    # Away from grazing rays the agreement is far tighter than the span allows.
    assert (
        np.median(np.abs(scan.sonar_m - np.clip(sonar[0], robot.sonar_min_range_m, robot.sonar_max_range_m)))
        <= 1e-12
    )


def test_predict_default_is_known_only() -> None:
    world = demo_world()
    robot = Nomad200()
    pose = (4.0, 4.0, 0.0)
    default = robot.predict(world, pose)
    known = robot.predict(world, pose, known_only=True)
    full = robot.predict(world, pose, known_only=False)
    np.testing.assert_array_equal(default.sonar_m, known.sonar_m)
    # The unknown box 0.775 m ahead of sensor 0 is seen only by the full prediction.
    assert full.sonar_m[0] == pytest.approx(0.775, abs=1e-12)
    assert known.sonar_m[0] > 5.0
    assert full.ir_m[0] == pytest.approx(0.775, abs=1e-12)
    assert known.ir_m[0] == robot.ir_max_range_m


def test_single_ray_fixture() -> None:
    world = World(10.0, 10.0)
    world.add_box(6.0, 0.0, 7.0, 10.0)
    scan = Nomad200(sonar_rays=1).predict(world, (4.0, 5.0, 0.0), known_only=False)
    # Sensor 0 sits 0.225 m ahead of the centre; sensor 8 faces the x = 0 wall.
    assert scan.sonar_m[0] == pytest.approx(6.0 - 4.225, abs=1e-12)
    assert scan.sonar_m[8] == pytest.approx(4.0 - 0.225, abs=1e-12)
    assert np.all(scan.ir_m == Nomad200().ir_max_range_m)


def test_nothing_in_range_reads_max_and_near_reads_min() -> None:
    robot = Nomad200()
    big = World(40.0, 40.0)
    far = robot.predict(big, (20.0, 20.0, 0.0))
    assert np.all(far.sonar_m == robot.sonar_max_range_m)
    assert np.all(far.ir_m == robot.ir_max_range_m)
    # 0.3 m from a wall, sensor 0 is 0.075 m from it: below the sonar's blanking distance.
    near = robot.predict(big, (40.0 - 0.3, 20.0, 0.0))
    assert near.sonar_m[0] == robot.sonar_min_range_m
    assert near.ir_m[0] == pytest.approx(0.3 - 0.225, abs=1e-12)


# --- noise ---------------------------------------------------------------------------------


def test_same_seed_same_bits_different_seed_different_readings() -> None:
    world = demo_world()
    robot = Nomad200()
    pose = (3.0, 3.0, 0.3)
    a = robot.read(world, pose, Rng(5))
    b = robot.read(world, pose, Rng(5))
    c = robot.read(world, pose, Rng(6))
    assert a.sonar_m.tobytes() == b.sonar_m.tobytes()
    assert a.ir_m.tobytes() == b.ir_m.tobytes()
    assert a.bumper.tobytes() == b.bumper.tobytes()
    assert a.sonar_m.tobytes() != c.sonar_m.tobytes()
    # Consecutive reads from one generator differ too.
    rng = Rng(5)
    first, second = robot.read(world, pose, rng), robot.read(world, pose, rng)
    assert first.sonar_m.tobytes() == a.sonar_m.tobytes()
    assert second.sonar_m.tobytes() != first.sonar_m.tobytes()


@settings(max_examples=60, deadline=None)
@given(
    x=st.floats(0.0, 10.0),
    y=st.floats(0.0, 8.0),
    theta=st.floats(-10.0, 10.0),
    seed=st.integers(0, 2**64 - 1),
)
def test_readings_within_range(x: float, y: float, theta: float, seed: int) -> None:
    robot = Nomad200()
    scan = robot.read(demo_world(), (x, y, theta), Rng(seed))
    assert np.all(scan.sonar_m >= robot.sonar_min_range_m)
    assert np.all(scan.sonar_m <= robot.sonar_max_range_m)
    assert np.all(scan.ir_m >= 0.0)
    assert np.all(scan.ir_m <= robot.ir_max_range_m)


def test_noise_statistics() -> None:
    # A 6 m x 6 m room, the robot at its centre: every sonar reads 2.7-4 m, far from both ends
    # of the span, so clamping does not bias the error.
    world = World(6.0, 6.0)
    robot = Nomad200()
    pose = (3.0, 3.0, 0.2)
    truth = robot.predict(world, pose, known_only=False).sonar_m
    assert np.all((truth > 2.5) & (truth < 4.5))
    rng = Rng(2024)
    reads = np.array([robot.read(world, pose, rng).sonar_m for _ in range(500)])
    z = (reads - truth) / (0.01 + 0.02 * truth)
    assert abs(float(z.mean())) < 0.1
    assert 0.9 < float(z.std()) < 1.1
    per_sensor_std = z.std(axis=0)
    assert np.all((per_sensor_std > 0.75) & (per_sensor_std < 1.25))
    # Not all equal: the noise is drawn per sensor.
    assert np.unique(reads[0]).size == 16


def test_ir_noise_statistics() -> None:
    world = World(6.0, 6.0)
    robot = Nomad200()
    # 0.6 m from the right wall: IR sensor 0 sees it at 0.375 m.
    pose = (5.4, 3.0, 0.0)
    truth = robot.predict(world, pose, known_only=False).ir_m[0]
    assert truth == pytest.approx(0.375, abs=1e-12)
    rng = Rng(11)
    errors = np.array([robot.read(world, pose, rng).ir_m[0] - truth for _ in range(2000)])
    assert abs(float(errors.mean())) < 0.001
    assert 0.009 < float(errors.std()) < 0.011


def test_noise_free_robot_reads_the_prediction() -> None:
    world = demo_world()
    robot = Nomad200(sonar_noise_m=0.0, sonar_noise_per_m=0.0, ir_noise_m=0.0)
    pose = (4.0, 4.0, 1.0)
    scan = robot.read(world, pose, Rng(3))
    full = robot.predict(world, pose, known_only=False)
    np.testing.assert_array_equal(scan.sonar_m, full.sonar_m)
    np.testing.assert_array_equal(scan.ir_m, full.ir_m)


# --- bumper --------------------------------------------------------------------------------


def closed(scan: Scan) -> list[int]:
    return [int(i) for i in np.flatnonzero(scan.bumper)]


def test_touching_a_wall_ahead_closes_switch_zero() -> None:
    robot = Nomad200()
    world = World(10.0, 10.0)
    scan = robot.predict(world, (10.0 - robot.body_radius_m, 5.0, 0.0))
    # Ring 0's switch 0 is centred on the heading; ring 1's switches 9 and 0 meet there, 0 takes it.
    assert closed(scan) == [0, 10]
    assert closed(robot.read(world, (10.0 - robot.body_radius_m, 5.0, 0.0), Rng(0))) == [0, 10]


def test_a_contact_at_bearing_260_closes_switches_7_and_17() -> None:
    robot = Nomad200()
    world = World(10.0, 10.0)
    world.add_box(6.0, 0.0, 7.0, 10.0)
    scan = robot.predict(world, (6.0 - robot.body_radius_m, 5.0, math.radians(100.0)))
    # Bearing 260°: switch 7 of ring 0 (centred at 252°) and switch 7 of ring 1 (270°).
    assert closed(scan) == [7, 17]


def test_bumper_sees_unknown_obstacles_even_in_a_known_only_prediction() -> None:
    robot = Nomad200()
    world = World(10.0, 10.0)
    world.add_box(6.0, 0.0, 7.0, 10.0, known=False)
    scan = robot.predict(world, (6.0 - robot.body_radius_m - 0.005, 5.0, 0.0), known_only=True)
    assert closed(scan) == [0, 10]


def test_no_contact_all_open() -> None:
    robot = Nomad200()
    world = World(10.0, 10.0)
    # Just beyond the bumper's travel.
    scan = robot.predict(world, (10.0 - robot.body_radius_m - robot.bumper_travel_m - 1e-6, 5.0, 0.0))
    assert scan.bumper.shape == (20,)
    assert not scan.bumper.any()
    assert closed(robot.predict(world, (5.0, 5.0, 0.0))) == []


@pytest.mark.parametrize("bearing_deg", [0, 30, 100, 135, 200, 260, 300, 350])
def test_bumper_switch_faces_the_contact(bearing_deg: int) -> None:
    # The right wall at world bearing 0; heading -bearing puts it at robot bearing `bearing`.
    robot = Nomad200()
    world = World(10.0, 10.0)
    theta = -math.radians(bearing_deg)
    scan = robot.predict(world, (10.0 - robot.body_radius_m, 5.0, theta))
    width = 36.0
    ring0 = math.floor(((bearing_deg + width / 2) % 360) / width) % 10
    ring1 = math.floor((bearing_deg % 360) / width) % 10
    assert closed(scan) == [ring0, 10 + ring1]


# --- bad poses -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("pose", "field"),
    [
        ((math.nan, 1.0, 0.0), "pose.x"),
        ((1.0, math.inf, 0.0), "pose.y"),
        ((1.0, 1.0, -math.inf), "pose.theta"),
    ],
)
def test_non_finite_pose(pose: tuple[float, float, float], field: str) -> None:
    robot, world = Nomad200(), World(5.0, 5.0)
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        robot.predict(world, pose)
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        robot.read(world, pose, Rng(0))


@pytest.mark.parametrize("pose", [(1.0, 1.0), (1.0, 1.0, 0.0, 0.0), [[1.0, 1.0, 0.0]], ()])
def test_pose_of_wrong_shape(pose: object) -> None:
    robot, world = Nomad200(), World(5.0, 5.0)
    with pytest.raises(ConfigError, match="pose"):
        robot.predict(world, pose)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="pose"):
        robot.read(world, pose, Rng(0))  # type: ignore[arg-type]


def test_pose_accepts_arrays_and_lists() -> None:
    robot, world = Nomad200(), demo_world()
    a = robot.predict(world, np.array([4.0, 4.0, 0.5]))
    b = robot.predict(world, [4.0, 4.0, 0.5])
    c = robot.predict(world, (4, 4, 0.5))
    np.testing.assert_array_equal(a.sonar_m, b.sonar_m)
    np.testing.assert_array_equal(a.sonar_m, c.sonar_m)
