"""Vfh: the 1991 VFH against the plain-Python reference, its invariants, behaviour and errors."""

import math
import re
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from fuzzynav import ConfigError, FuzzyNavError, GridMap, Nomad200, PolarHistogram, Rng, Steering, Vfh, World
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from vfh_reference import Params, ReferenceVfh, Ring, wrap_pi

SPEC_DEFAULTS: dict[str, float] = {
    "window_cells": 33,
    "sectors": 72,
    "smoothing_l": 5,
    "threshold": 40.0,
    "s_max_sectors": 18,
    "increment": 3,
    "decrement": 1,
    "certainty_max": 15,
    "magnitude_a": 1.0,
    "density_max": 90.0,
    "turn_full_rad": math.pi / 2,
    "speed_min_fraction": 0.0,
}

# A valid value different from the default, per parameter.
OVERRIDES: dict[str, float] = {
    "window_cells": 21,
    "sectors": 36,
    "smoothing_l": 3,
    "threshold": 25.0,
    "s_max_sectors": 10,
    "increment": 4,
    "decrement": 2,
    "certainty_max": 20,
    "magnitude_a": 2.0,
    "density_max": 120.0,
    "turn_full_rad": 1.0,
    "speed_min_fraction": 0.1,
}


def empty_grid(
    rows: int = 100, cols: int = 100, cell_m: float = 0.1, origin: tuple[float, float] = (0.0, 0.0)
) -> GridMap:
    return GridMap(np.zeros((rows, cols), dtype=np.int8), cell_m, origin)


def reference_for(vfh: Vfh, robot: Nomad200) -> ReferenceVfh:
    params = Params(**{name: getattr(vfh, name) for name in SPEC_DEFAULTS})
    return ReferenceVfh(
        *vfh.shape,
        vfh.cell_m,
        vfh.origin,
        robot.sensor_ring_radius_m,
        Ring(robot.sonar_count, robot.sonar_max_range_m),
        Ring(robot.ir_count, robot.ir_max_range_m),
        params,
    )


# --- construction and the certainty view ------------------------------------------------------


def test_defaults_are_spec_section_6() -> None:
    vfh = Vfh(empty_grid())
    for name, value in SPEC_DEFAULTS.items():
        got = getattr(vfh, name)
        assert got == pytest.approx(value, abs=1e-15), name
        assert isinstance(got, type(value)), name
    assert vfh.sector_rad == pytest.approx(math.radians(5.0), abs=1e-15)
    assert vfh.d_max_cells == pytest.approx(math.sqrt(2) * 16, abs=1e-12)
    assert vfh.magnitude_b == pytest.approx(1.0 / (math.sqrt(2) * 16), abs=1e-15)
    assert vfh.shape == (100, 100)
    assert vfh.cell_m == 0.1
    assert vfh.origin == (0.0, 0.0)


@pytest.mark.parametrize("name", list(OVERRIDES))
def test_every_parameter_is_overridable_by_keyword(name: str) -> None:
    kwargs: dict[str, Any] = {name: OVERRIDES[name]}
    vfh = Vfh(empty_grid(), **kwargs)
    assert getattr(vfh, name) == OVERRIDES[name]
    for other, value in SPEC_DEFAULTS.items():
        if other != name:
            assert getattr(vfh, other) == pytest.approx(value, abs=1e-15), other
    assert f"{name}=" in repr(vfh)


def test_parameters_are_keyword_only_and_none_is_default() -> None:
    with pytest.raises(TypeError):
        Vfh(empty_grid(), None)  # type: ignore[call-arg]
    assert Vfh(empty_grid(), threshold=None, robot=None).threshold == 40.0


def test_geometry_is_the_grid_maps_and_its_values_are_ignored() -> None:
    occupied = np.zeros((30, 50), dtype=bool)
    occupied[5:10, 5:10] = True
    grid = GridMap.from_occupied(occupied, 0.2, (-1.0, 2.0))
    vfh = Vfh(grid)
    assert (vfh.shape, vfh.cell_m, vfh.origin) == ((30, 50), 0.2, (-1.0, 2.0))
    assert vfh.certainty.shape == (30, 50)
    assert not vfh.certainty.any()


def test_certainty_is_a_read_only_view_of_the_grid_itself() -> None:
    robot = Nomad200(sonar_count=1, ir_count=0)
    vfh = Vfh(empty_grid(20, 20), robot=robot)
    view = vfh.certainty
    assert view.dtype == np.uint8
    assert view.shape == (20, 20)
    assert not view.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        view[0, 0] = 1
    # The sensor at (0.725, 0.55), the hit at x = 1.225: cells 7..11 of row 5 were 0 and stay
    # 0, cell 12 gets 3 -- and the view taken before the update sees it: no copy.
    vfh.update((0.5, 0.55, 0.0), [0.5])
    assert view[5, 12] == 3
    assert np.shares_memory(view, vfh.certainty)
    vfh.reset()
    assert not view.any()


def test_a_reading_along_x_paints_the_cells_before_the_hit_and_the_hit() -> None:
    vfh = Vfh(empty_grid(20, 20), robot=Nomad200(sonar_count=1, ir_count=0))
    for _ in range(5):
        vfh.update((0.5, 0.55, 0.0), [0.5])
    want = np.zeros((20, 20), dtype=np.uint8)
    want[5, 12] = 15
    np.testing.assert_array_equal(vfh.certainty, want)
    # A max-range reading (1 m here) decrements from the sensor to its end, x = 0.725..1.725.
    vfh2 = Vfh(empty_grid(20, 20), robot=Nomad200(sonar_count=1, ir_count=0, sonar_max_range_m=1.0))
    vfh2.update((0.5, 0.55, 0.0), [0.6])
    vfh2.update((0.5, 0.55, 0.0), [1.0])
    assert vfh2.certainty[5, 13] == 2
    assert vfh2.certainty.sum() == 2


def test_results_are_final_classes_with_attributes() -> None:
    vfh = Vfh(empty_grid())
    h = vfh.polar_histogram((5.0, 5.0, 0.0))
    assert isinstance(h, PolarHistogram)
    assert h.raw.shape == (72,)
    assert h.smoothed.dtype == np.float64
    s = vfh.steer((5.0, 5.0, 0.0), (6.0, 6.0))
    assert isinstance(s, Steering)
    assert s.found
    assert s.valley == (0, 71)
    assert s.heading_rad == pytest.approx(math.pi / 4, abs=1e-15)
    assert (s.target_sector, s.steer_sector) == (9, 9)
    assert "found=True" in repr(s)


# --- against the reference -------------------------------------------------------------------


@st.composite
def robots(draw: st.DrawFn) -> Nomad200:
    sonar_max = draw(st.floats(0.6, 7.0))
    return Nomad200(
        sonar_count=draw(st.integers(1, 16)),
        ir_count=draw(st.integers(0, 16)),
        sensor_ring_radius_m=draw(st.sampled_from([0.0, 0.225, draw(st.floats(0.0, 0.4))])),
        sonar_min_range_m=0.1,
        sonar_max_range_m=sonar_max,
        ir_max_range_m=draw(st.floats(0.2, 1.5)),
    )


def readings(draw: Callable[..., Any], count: int, max_range: float) -> list[float]:
    return [
        draw(st.one_of(st.just(max_range), st.just(0.0), st.floats(0.0, max_range))) for _ in range(count)
    ]


@st.composite
def scenes(draw: st.DrawFn) -> tuple[Vfh, Nomad200, NDArray[np.uint8]]:
    robot = draw(robots())
    rows, cols = draw(st.integers(1, 40)), draw(st.integers(1, 40))
    cell = draw(st.sampled_from([0.1, 0.05, 0.25, draw(st.floats(0.02, 0.5))]))
    origin = (draw(st.sampled_from([0.0, -1.0, draw(st.floats(-3.0, 3.0))])), draw(st.floats(-3.0, 3.0)))
    vfh = Vfh(empty_grid(rows, cols, cell, origin), robot=robot)
    start = np.zeros((rows, cols), dtype=np.uint8)
    return vfh, robot, start


@st.composite
def poses_near(draw: st.DrawFn, vfh: Vfh) -> tuple[float, float, float]:
    rows, cols = vfh.shape
    ox, oy = vfh.origin
    # Nice values (cell centres and edges, exact axes) as well as arbitrary ones.
    grid_x = (
        ox + draw(st.integers(-2, cols + 2)) * vfh.cell_m + draw(st.sampled_from([0.0, 0.5 * vfh.cell_m]))
    )
    grid_y = (
        oy + draw(st.integers(-2, rows + 2)) * vfh.cell_m + draw(st.sampled_from([0.0, 0.5 * vfh.cell_m]))
    )
    x = draw(st.one_of(st.just(grid_x), st.floats(ox - 1.0, ox + cols * vfh.cell_m + 1.0)))
    y = draw(st.one_of(st.just(grid_y), st.floats(oy - 1.0, oy + rows * vfh.cell_m + 1.0)))
    theta = draw(
        st.one_of(st.sampled_from([0.0, math.pi / 2, -math.pi, math.pi / 4]), st.floats(-10.0, 10.0))
    )
    return x, y, theta


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_update_equals_the_reference_exactly(data: st.DataObject) -> None:
    vfh, robot, grid = data.draw(scenes())
    ref = reference_for(vfh, robot)
    for _ in range(data.draw(st.integers(1, 4))):
        pose = data.draw(poses_near(vfh))
        sonar = readings(data.draw, robot.sonar_count, robot.sonar_max_range_m)
        ir = readings(data.draw, robot.ir_count, robot.ir_max_range_m) if data.draw(st.booleans()) else None
        vfh.update(pose, sonar, ir)
        ref.update(grid, pose, sonar, ir)
        np.testing.assert_array_equal(vfh.certainty, grid)


@st.composite
def certainty_scenes(
    draw: st.DrawFn,
) -> tuple[Vfh, ReferenceVfh, NDArray[np.uint8], tuple[float, float, float]]:
    """A Vfh with a random certainty grid (built by updates from random readings) and a pose."""
    robot = Nomad200(sonar_count=16, ir_count=16)
    rows, cols = draw(st.integers(1, 50)), draw(st.integers(1, 50))
    cell = draw(st.sampled_from([0.1, 0.05, draw(st.floats(0.03, 0.3))]))
    params: dict[str, Any] = {
        "window_cells": draw(st.sampled_from([33, 3, 15, 2 * draw(st.integers(1, 30)) + 1])),
        "sectors": draw(st.sampled_from([72, 36, draw(st.integers(3, 200))])),
        "s_max_sectors": draw(st.integers(1, 30)),
        "threshold": draw(st.sampled_from([40.0, draw(st.floats(0.5, 300.0))])),
    }
    params["smoothing_l"] = draw(st.integers(1, min(8, (params["sectors"] + 1) // 2)))
    params["s_max_sectors"] = min(params["s_max_sectors"], params["sectors"])
    vfh = Vfh(empty_grid(rows, cols, cell), robot=robot, **params)
    ref = reference_for(vfh, robot)
    grid = np.zeros((rows, cols), dtype=np.uint8)
    for _ in range(draw(st.integers(0, 6))):
        pose = draw(poses_near(vfh))
        sonar = readings(draw, 16, robot.sonar_max_range_m)
        ir = readings(draw, 16, robot.ir_max_range_m)
        vfh.update(pose, sonar, ir)
        ref.update(grid, pose, sonar, ir)
    np.testing.assert_array_equal(vfh.certainty, grid)
    return vfh, ref, grid, draw(poses_near(vfh))


@settings(max_examples=300, deadline=None)
@given(scene=certainty_scenes())
def test_polar_histogram_equals_the_reference(
    scene: tuple[Vfh, ReferenceVfh, NDArray[np.uint8], tuple[float, float, float]],
) -> None:
    vfh, ref, grid, pose = scene
    h = vfh.polar_histogram(pose)
    raw = ref.raw_histogram(grid, pose)
    np.testing.assert_allclose(h.raw, raw, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(h.smoothed, ref.smooth(raw), rtol=0.0, atol=1e-9)
    assert np.all(h.raw >= 0.0)


@settings(max_examples=300, deadline=None)
@given(scene=certainty_scenes(), data=st.data())
def test_steering_equals_the_reference(
    scene: tuple[Vfh, ReferenceVfh, NDArray[np.uint8], tuple[float, float, float]], data: st.DataObject
) -> None:
    vfh, ref, grid, pose = scene
    target = (
        pose[0] + data.draw(st.sampled_from([0.0, 1.0, -2.0, data.draw(st.floats(-5.0, 5.0))])),
        pose[1] + data.draw(st.sampled_from([0.0, 1.0, data.draw(st.floats(-5.0, 5.0))])),
    )
    want, smoothed = ref.steer(grid, pose, target)
    # A density within rounding of the threshold could fall either side of it.
    assume(all(abs(h - vfh.threshold) > 1e-9 for h in smoothed))
    got = vfh.steer(pose, target)
    assert (got.found, got.valley, got.target_sector, got.steer_sector) == (
        want.found,
        want.valley,
        want.target_sector,
        want.steer_sector,
    )
    assert got.heading_rad == pytest.approx(want.heading_rad, abs=1e-12)
    assert got.speed_fraction == pytest.approx(want.speed_fraction, abs=1e-12)
    assert got.density_ahead == pytest.approx(want.density_ahead, abs=1e-9)
    assert 0.0 <= got.speed_fraction <= 1.0
    assert -math.pi < got.heading_rad <= math.pi


def test_the_sector_rule_agrees_with_floor_of_the_angle() -> None:
    ref = ReferenceVfh(1, 1, 0.1, (0.0, 0.0), 0.0, Ring(1, 1.0), Ring(0, 1.0))
    rng = np.random.default_rng(5)
    for dx, dy in rng.normal(size=(2000, 2)):
        angle = math.atan2(dy, dx) % math.tau
        k = math.floor(angle / ref.alpha)
        if abs(angle / ref.alpha - round(angle / ref.alpha)) > 1e-9:
            assert ref.sector(dx, dy) == k
    # Exact directions on boundaries belong to the sector they start.
    assert [ref.sector(1.0, 0.0), ref.sector(0.0, 1.0), ref.sector(-1.0, 0.0), ref.sector(0.0, -1.0)] == [
        0,
        18,
        36,
        54,
    ]


# --- invariants and behaviour ----------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(data=st.data())
def test_certainty_stays_within_0_and_certainty_max(data: st.DataObject) -> None:
    top = data.draw(st.integers(1, 40))
    robot = Nomad200()
    vfh = Vfh(
        empty_grid(30, 30, 0.1),
        robot=robot,
        certainty_max=top,
        increment=data.draw(st.integers(1, top)),
        decrement=data.draw(st.integers(0, top)),
    )
    for _ in range(data.draw(st.integers(1, 30))):
        pose = data.draw(poses_near(vfh))
        vfh.update(
            pose,
            readings(data.draw, 16, robot.sonar_max_range_m),
            readings(data.draw, 16, robot.ir_max_range_m),
        )
    assert int(vfh.certainty.max()) <= top


@settings(max_examples=40, deadline=None)
@given(theta=st.floats(-math.pi, math.pi), seed=st.integers(0, 2**32))
def test_a_target_straight_ahead_in_free_space_is_steered_to_within_a_sector(theta: float, seed: int) -> None:
    robot = Nomad200()
    world = World(20.0, 20.0)
    vfh = Vfh(world.rasterize(0.1), robot=robot)
    pose = (10.0, 10.0, theta)
    rng = Rng(seed)
    for _ in range(5):
        scan = robot.read(world, pose, rng)
        vfh.update(pose, scan.sonar_m, scan.ir_m)
    target = (10.0 + 3.0 * math.cos(theta), 10.0 + 3.0 * math.sin(theta))
    s = vfh.steer(pose, target)
    assert s.found
    assert abs(wrap_pi(s.heading_rad - theta)) <= vfh.sector_rad
    assert s.speed_fraction > 0.9


def wall_ahead(theta: float, distance_m: float) -> World:
    """A 4 m wall across the heading, its face `distance_m` ahead of (10, 10)."""
    world = World(20.0, 20.0)
    c, s = math.cos(theta), math.sin(theta)

    def at(f: float, left: float) -> list[float]:
        return [10.0 + c * f - s * left, 10.0 + s * f + c * left]

    d = distance_m
    world.add_polygon([at(d, -2.0), at(d + 0.2, -2.0), at(d + 0.2, 2.0), at(d, 2.0)])
    return world


@settings(max_examples=40, deadline=None)
@given(theta=st.floats(-math.pi, math.pi), distance=st.floats(0.6, 1.0))
def test_an_obstacle_straight_ahead_turns_the_heading_away(theta: float, distance: float) -> None:
    robot = Nomad200()
    world = wall_ahead(theta, distance)
    vfh = Vfh(empty_grid(200, 200), robot=robot)
    pose = (10.0, 10.0, theta)
    for _ in range(4):
        scan = robot.predict(world, pose, known_only=False)
        vfh.update(pose, scan.sonar_m, scan.ir_m)
    behind = (10.0 + 4.0 * math.cos(theta), 10.0 + 4.0 * math.sin(theta))
    s = vfh.steer(pose, behind)
    h = vfh.polar_histogram(pose).smoothed
    assert s.found
    # The sector straight ahead is blocked, the chosen one is free, and the turn is real.
    assert h[s.target_sector] >= vfh.threshold
    assert h[s.steer_sector] < vfh.threshold
    assert abs(wrap_pi(s.heading_rad - theta)) > math.radians(20.0)
    assert s.density_ahead >= vfh.threshold


def test_boxed_in_there_is_no_valley() -> None:
    robot = Nomad200()
    world = World(20.0, 20.0)
    for x0, y0, x1, y1 in (
        (9.2, 9.2, 10.8, 9.4),
        (9.2, 10.6, 10.8, 10.8),
        (9.2, 9.2, 9.4, 10.8),
        (10.6, 9.2, 10.8, 10.8),
    ):
        world.add_box(x0, y0, x1, y1)
    vfh = Vfh(empty_grid(200, 200), robot=robot)
    rng = Rng(3)
    for k in range(8):
        pose = (10.0, 10.0, k * math.pi / 32)
        scan = robot.read(world, pose, rng)
        vfh.update(pose, scan.sonar_m, scan.ir_m)
    s = vfh.steer((10.0, 10.0, 0.3), (15.0, 10.0))
    assert not s.found
    assert s.valley is None
    assert s.speed_fraction == 0.0
    assert s.heading_rad == pytest.approx(0.3, abs=1e-15)


def test_speed_falls_with_the_turn() -> None:
    vfh = Vfh(empty_grid())
    ahead = vfh.steer((5.0, 5.0, 0.0), (8.0, 5.0))
    quarter = vfh.steer((5.0, 5.0, 0.0), (5.0 + math.cos(0.5), 5.0 + math.sin(0.5)))
    back = vfh.steer((5.0, 5.0, 0.0), (2.0, 5.0))
    assert ahead.speed_fraction == 1.0
    assert quarter.speed_fraction == pytest.approx(1.0 - 0.5 / (math.pi / 2), abs=1e-12)
    assert back.speed_fraction == 0.0
    slow = Vfh(empty_grid(), speed_min_fraction=0.2)
    assert slow.steer((5.0, 5.0, 0.0), (2.0, 5.0)).speed_fraction == pytest.approx(0.2, abs=1e-15)


# --- bad inputs ------------------------------------------------------------------------------

NAN, INF = math.nan, math.inf
Call = Callable[[], object]


def outcome(call: Call) -> BaseException | None:
    """The exception `call` raises (any BaseException, so that a panic is caught too), or None."""
    try:
        call()
    except BaseException as e:
        return e
    return None


def check(call: Call, expected: type[Exception], field: str) -> None:
    """`call` raises exactly `expected` (never a panic) with a message naming `field`."""
    error = outcome(call)
    assert error is not None, f"no error (expected {expected.__name__} naming {field!r})"
    assert type(error).__name__ != "PanicException", f"panic: {error!r}"
    assert type(error) is expected, f"{type(error).__name__}: {error}"
    if expected is not TypeError:
        assert isinstance(error, FuzzyNavError)
    message = "\n".join([str(error), *getattr(error, "__notes__", [])])
    assert re.search(rf"(?<![\w.]){re.escape(field)}", message), f"{field!r} not named in {message!r}"


def call_with(f: Callable[..., object], *args: Any, **kwargs: Any) -> Call:
    return lambda: f(*args, **kwargs)


BAD_PARAMS: list[tuple[str, object, type[Exception]]] = [
    ("window_cells", 32, ConfigError),
    ("window_cells", 1, ConfigError),
    ("window_cells", -3, ConfigError),
    ("window_cells", 2001, ConfigError),
    ("window_cells", 33.0, TypeError),
    ("window_cells", True, TypeError),
    ("sectors", 2, ConfigError),
    ("sectors", 10**6, ConfigError),
    ("sectors", "72", TypeError),
    ("smoothing_l", 0, ConfigError),
    ("smoothing_l", 37, ConfigError),
    ("threshold", 0.0, ConfigError),
    ("threshold", -1.0, ConfigError),
    ("threshold", NAN, ConfigError),
    ("threshold", INF, ConfigError),
    ("threshold", "40", TypeError),
    ("s_max_sectors", 0, ConfigError),
    ("s_max_sectors", 73, ConfigError),
    ("increment", 0, ConfigError),
    ("increment", 16, ConfigError),
    ("increment", 256, ConfigError),
    ("increment", -1, ConfigError),
    ("decrement", 16, ConfigError),
    ("certainty_max", 0, ConfigError),
    ("certainty_max", 300, ConfigError),
    ("magnitude_a", 0.0, ConfigError),
    ("magnitude_a", NAN, ConfigError),
    ("density_max", -5.0, ConfigError),
    ("density_max", INF, ConfigError),
    ("turn_full_rad", 0.0, ConfigError),
    ("turn_full_rad", NAN, ConfigError),
    ("speed_min_fraction", 1.5, ConfigError),
    ("speed_min_fraction", -0.1, ConfigError),
    ("speed_min_fraction", NAN, ConfigError),
]


@pytest.mark.parametrize(("field", "value", "expected"), BAD_PARAMS)
def test_bad_parameters_are_named(field: str, value: object, expected: type[Exception]) -> None:
    kwargs: dict[str, Any] = {field: value}
    check(call_with(Vfh, empty_grid(), **kwargs), expected, field)


def test_bad_construction_arguments() -> None:
    check(call_with(Vfh, np.zeros((3, 3), dtype=np.int8)), TypeError, "grid")
    check(call_with(Vfh, None), TypeError, "grid")
    check(call_with(Vfh, empty_grid(), robot=World(1.0, 1.0)), TypeError, "robot")
    check(call_with(Vfh, empty_grid(cell_m=1e-4)), ConfigError, "cell_m")
    check(call_with(Vfh, empty_grid(origin=(2e6, 0.0))), ConfigError, "origin_xy[0]")
    check(
        call_with(Vfh, empty_grid(cell_m=0.001), robot=Nomad200(sonar_max_range_m=200.0)),
        ConfigError,
        "sonar_max_range_m",
    )


def test_bad_update_arguments() -> None:
    vfh = Vfh(empty_grid())
    pose = (5.0, 5.0, 0.0)
    ok = np.full(16, 1.0)

    def with_value(i: int, v: float) -> NDArray[np.float64]:
        a = ok.copy()
        a[i] = v
        return a

    cases: list[tuple[Call, type[Exception], str]] = [
        (call_with(vfh.update, pose, with_value(3, NAN)), ConfigError, "sonar_m[3]"),
        (call_with(vfh.update, pose, with_value(3, -0.5)), ConfigError, "sonar_m[3]"),
        (call_with(vfh.update, pose, with_value(15, 6.5)), ConfigError, "sonar_m[15]"),
        (call_with(vfh.update, pose, with_value(0, INF)), ConfigError, "sonar_m[0]"),
        (call_with(vfh.update, pose, ok[:5]), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, np.ones(17)), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, np.ones((4, 4))), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, "abc"), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, None), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, np.array([1j] * 16)), ConfigError, "sonar_m"),
        (call_with(vfh.update, pose, ok, np.where(np.arange(16) == 2, 1.0, 0.5)), ConfigError, "ir_m[2]"),
        (call_with(vfh.update, pose, ok, np.full(16, NAN)), ConfigError, "ir_m[0]"),
        (call_with(vfh.update, pose, ok, np.ones(3) * 0.5), ConfigError, "ir_m"),
        (call_with(vfh.update, pose, ok, "x"), ConfigError, "ir_m"),
        (call_with(vfh.update, (NAN, 5.0, 0.0), ok), ConfigError, "pose.x"),
        (call_with(vfh.update, (5.0, INF, 0.0), ok), ConfigError, "pose.y"),
        (call_with(vfh.update, (5.0, 5.0, -INF), ok), ConfigError, "pose.theta"),
        (call_with(vfh.update, (5e6, 5.0, 0.0), ok), ConfigError, "pose.x"),
        (call_with(vfh.update, (5.0, 5.0), ok), ConfigError, "pose"),
        (call_with(vfh.update, "pose", ok), ConfigError, "pose"),
        (call_with(vfh.steer, pose, (NAN, 1.0)), ConfigError, "target_xy.x"),
        (call_with(vfh.steer, pose, (1.0, -INF)), ConfigError, "target_xy.y"),
        (call_with(vfh.steer, pose, (1.0, 3e6)), ConfigError, "target_xy.y"),
        (call_with(vfh.steer, pose, (1.0, 2.0, 3.0)), ConfigError, "target_xy"),
        (call_with(vfh.steer, pose, None), ConfigError, "target_xy"),
        (call_with(vfh.steer, (1.0, NAN, 0.0), (1.0, 2.0)), ConfigError, "pose.y"),
        (call_with(vfh.polar_histogram, (1.0, 1.0, NAN)), ConfigError, "pose.theta"),
        (call_with(vfh.polar_histogram, [1.0]), ConfigError, "pose"),
    ]
    for call, expected, field in cases:
        check(call, expected, field)
    # Nothing was written by the refused calls.
    assert not vfh.certainty.any()


def test_a_refused_update_writes_nothing() -> None:
    vfh = Vfh(empty_grid())
    sonar = np.full(16, 1.0)
    sonar[9] = NAN
    with pytest.raises(ConfigError, match=r"sonar_m\[9\]"):
        vfh.update((5.0, 5.0, 0.0), sonar)
    assert not vfh.certainty.any()
