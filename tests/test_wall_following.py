"""The wall follower's Rust kernels against the pure-Python functions they replaced.

``wall_following_reference`` is the old ``fuzzynav.wall_following``, verbatim. The kernels
repeat its arithmetic operation for operation; the differences are two roundings. ``hypot``:
Rust calls the C library's, Python's ``math.hypot`` has its own algorithm, and the two differ in
the last bit for about 0.6 % of arguments; so the reference runs here with the C library's
``hypot`` and everything but the follower's speed must agree bit for bit. The speed is within
one ulp (see ``test_follow_is_the_references``).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
from dataclasses import dataclass

import numpy as np
import pytest
import wall_following_reference as ref
from fuzzynav import ConfigError, Nomad200
from fuzzynav.behaviors import Command
from fuzzynav.wall_following import (
    RingScan,
    SensorRing,
    WallEstimate,
    WallFollowingParams,
    follow,
    free_distance,
    front_blocked,
    ring_points,
    wall_estimate,
)
from hypothesis import given, settings
from hypothesis import strategies as st

ROBOT = Nomad200()
RING = SensorRing(ROBOT)
_LIBM = ctypes.CDLL(ctypes.util.find_library("m"))
_LIBM.hypot.restype = ctypes.c_double
_LIBM.hypot.argtypes = [ctypes.c_double, ctypes.c_double]


class _CMath:
    """``math`` with the C library's ``hypot``, as Rust's ``f64::hypot`` calls it."""

    def __getattr__(self, name: str) -> object:
        return _LIBM.hypot if name == "hypot" else getattr(math, name)


# The reference is imported by this module only.
vars(ref)["math"] = _CMath()


@dataclass(frozen=True)
class FakeScan:
    """What ``SensorRing.ring_scan`` reads of a ``Scan``."""

    ir_m: np.ndarray
    sonar_m: np.ndarray


def ranges(max_m: float, min_m: float = 0.0) -> st.SearchStrategy[list[float]]:
    """16 readings: a third at the maximum (nothing seen), the rest in [min_m, max_m]."""
    reading = st.one_of(
        st.just(max_m), st.floats(min_m, max_m, allow_nan=False), st.sampled_from([min_m, 0.1, 0.3])
    )
    return st.lists(reading, min_size=16, max_size=16)


scans = st.builds(
    FakeScan,
    ranges(ROBOT.ir_max_range_m).map(np.array),
    ranges(ROBOT.sonar_max_range_m, ROBOT.sonar_min_range_m).map(np.array),
)
sides = st.sampled_from([1, -1])
angles = st.floats(-math.pi, math.pi, allow_nan=False)


def reference_scan(scan: FakeScan) -> tuple[list[ref.RingPoint | None], list[tuple[float, float]]]:
    """The reference's points and returns of ``scan``."""
    return ref.ring_scan(
        scan.ir_m.tolist(),
        scan.sonar_m.tolist(),
        ROBOT.ir_max_range_m,
        ROBOT.sonar_max_range_m,
        ROBOT.sensor_ring_radius_m,
    )


def as_reference(wall: WallEstimate | None) -> ref.WallEstimate | None:
    """The kernel's estimate as the reference's tuple."""
    return None if wall is None else ref.WallEstimate(wall.distance_m, wall.normal_rad)


def as_kernel(wall: ref.WallEstimate | None) -> WallEstimate | None:
    """The reference's estimate as the kernel's."""
    return None if wall is None else WallEstimate(wall.distance_m, wall.normal_rad)


@settings(max_examples=300, deadline=None)
@given(scans)
def test_the_ring_scan_is_the_references_points_and_returns(scan: FakeScan) -> None:
    ir, returns = reference_scan(scan)
    got = RING.ring_scan(scan)
    assert got.ir == ir
    assert got.returns == returns
    assert RingScan.of(scan, ROBOT).ir == ir
    assert ring_points(scan.ir_m, ROBOT.ir_max_range_m, ROBOT.sensor_ring_radius_m) == ir


@settings(max_examples=500, deadline=None)
@given(scans, sides)
def test_the_wall_estimate_is_the_references(scan: FakeScan, side: int) -> None:
    ir, _ = reference_scan(scan)
    expected = ref.wall_estimate(ir, side)
    assert as_reference(RING.ring_scan(scan).wall_estimate(side)) == expected
    assert as_reference(wall_estimate(ir, side)) == expected


@settings(max_examples=300, deadline=None)
@given(scans, angles, st.floats(0.0, 0.6), st.one_of(st.none(), st.floats(-0.2, 0.8)))
def test_free_distance_is_the_references(
    scan: FakeScan, direction_rad: float, half_width_m: float, left_m: float | None
) -> None:
    _, returns = reference_scan(scan)
    expected = ref.free_distance(returns, direction_rad, half_width_m, left_m)
    assert RING.ring_scan(scan).free_distance(direction_rad, half_width_m, left_m) == expected
    assert free_distance(returns, direction_rad, half_width_m, left_m) == expected


@settings(max_examples=500, deadline=None)
@given(scans, sides, st.floats(0.2, 0.5), st.floats(0.0, 0.6), st.floats(0.3, 1.2))
def test_front_blocked_is_the_references(
    scan: FakeScan, side: int, body_half_m: float, reach_m: float, closing_m: float
) -> None:
    ir, returns = reference_scan(scan)
    wall = ref.wall_estimate(ir, side)
    expected = ref.front_blocked(returns, wall, side, body_half_m, reach_m, closing_m)
    kernel_wall = RING.ring_scan(scan).wall_estimate(side)
    assert RING.ring_scan(scan).front_blocked(kernel_wall, side, body_half_m, reach_m, closing_m) == expected
    assert front_blocked(returns, as_kernel(wall), side, body_half_m, reach_m, closing_m) == expected


walls = st.one_of(st.none(), st.builds(ref.WallEstimate, st.floats(0.0, 1.5), angles))


@settings(max_examples=500, deadline=None)
@given(walls, sides, st.floats(0.1, 1.0), st.booleans(), st.floats(0.0, 0.5), st.floats(0.0, 4.0))
def test_follow_is_the_references(
    wall: ref.WallEstimate | None,
    side: int,
    distance_m: float,
    blocked: bool,
    speed_mps: float,
    gain: float,
) -> None:
    params = WallFollowingParams(follow_speed_mps=speed_mps, wall_distance_gain=gain)
    v_mps, omega_radps = ref.follow(wall, side, distance_m, blocked, params)
    command = follow(as_kernel(wall), side, distance_m, blocked, params)
    assert command.omega_radps == omega_radps
    # The reference squares with ``** 2``, C's ``pow``, which misses the correctly rounded
    # square (Rust's ``c * c``) by one ulp for about 0.1 % of arguments.
    assert abs(command.v_mps - v_mps) <= math.ulp(v_mps)
    assert isinstance(command, Command)
    assert command.dt_s is None


def test_bad_arguments_are_named() -> None:
    scan = RING.ring_scan(FakeScan(np.full(16, 0.3), np.full(16, 1.0)))
    with pytest.raises(ConfigError, match=r"^side = 0: must be \+1"):
        scan.wall_estimate(0)
    with pytest.raises(TypeError, match="side"):
        scan.wall_estimate(True)
    with pytest.raises(ConfigError, match="direction_rad = NaN"):
        scan.free_distance(math.nan, 0.3)
    with pytest.raises(ConfigError, match="closing_m = inf"):
        scan.front_blocked(None, 1, 0.3, 0.3, math.inf)
    with pytest.raises(ConfigError, match="ir_m = 15 readings"):
        RING.ring_scan(FakeScan(np.full(15, 0.3), np.full(16, 1.0)))
    with pytest.raises(ConfigError, match=r"ir\[1\].x_m = NaN"):
        RingScan([None, (0.0, math.nan, 0.0)], [])
    with pytest.raises(ConfigError, match=r"distance_m = 0\.0"):
        follow(None, 1, 0.0, False, WallFollowingParams())
    with pytest.raises(ConfigError, match=r"max_turn_radps = -1\.0"):
        follow(None, 1, 0.5, False, WallFollowingParams(max_turn_radps=-1.0))
    with pytest.raises(ConfigError, match="max_range_m = NaN"):
        ring_points([0.1], math.nan, 0.225)


def test_a_wall_estimate_reads_like_the_named_tuple_it_replaced() -> None:
    wall = WallEstimate(0.5, -math.pi / 2)
    assert (wall.distance_m, wall.normal_rad) == (0.5, -math.pi / 2)
    assert wall == WallEstimate(0.5, -math.pi / 2)
    assert wall != WallEstimate(0.5, math.pi / 2)
    assert repr(wall) == f"WallEstimate(distance_m=0.5, normal_rad={-math.pi / 2!r})"


def test_ring_scan_of_a_simulator_scan_equals_its_arrays_and_follows_an_edit() -> None:
    # ring_scan reads a fresh Scan from Rust without making arrays; once an array has been
    # handed out (and may have been changed in place), the array is what it reads.
    from fuzzynav import Simulator, World

    world = World(4.0, 3.0)
    world.add_box(2.5, 0.5, 3.0, 2.5)
    sim = Simulator(world, (1.0, 1.5, 0.3), seed=4)
    ring = SensorRing(sim.robot)
    fresh = ring.ring_scan(sim.scan)

    @dataclass
    class Readings:
        ir_m: np.ndarray
        sonar_m: np.ndarray

    scan = sim.scan
    copied = ring.ring_scan(Readings(scan.ir_m.copy(), scan.sonar_m.copy()))
    assert fresh.returns == copied.returns
    assert fresh.ir == copied.ir
    assert scan.ir_m is scan.ir_m
    assert scan.bumper is scan.bumper
    scan.ir_m[:] = Nomad200().ir_max_range_m
    scan.sonar_m[:] = Nomad200().sonar_max_range_m
    edited = ring.ring_scan(scan)
    assert edited.returns == []
    assert all(p is None for p in edited.ir)
    assert fresh.returns != []
