"""The pure-Python wall follower that ``fuzzynav.wall_following`` had before its loops moved to
Rust (``crates/fuzzynav-core/src/wall_following.rs``), kept verbatim as the reference the kernels
are tested against (``tests/test_wall_following.py``).

Only ``ring_scan`` is new (it was ``RingScan.of``); ``follow`` returns the pair
``(v_mps, omega_radps)`` instead of a command.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache
from typing import NamedTuple, Protocol

from fuzzynav.behaviors import wrap_angle


class Gains(Protocol):
    """The wall follower's gains (``fuzzynav.wall_following.WallFollowingParams``)."""

    @property
    def follow_speed_mps(self) -> float: ...
    @property
    def wall_heading_gain(self) -> float: ...
    @property
    def wall_distance_gain(self) -> float: ...
    @property
    def max_offset_rad(self) -> float: ...
    @property
    def turn_in_place_rad(self) -> float: ...
    @property
    def max_turn_radps(self) -> float: ...


class WallEstimate(NamedTuple):
    """The local wall on the following side, in the robot frame.

    ``distance_m`` from the robot's centre to the wall line, ``normal_rad`` the bearing of the
    line's nearest point (the wall's normal toward it).
    """

    distance_m: float
    normal_rad: float


#: A sensor's return in the robot frame: (bearing, x, y).
RingPoint = tuple[float, float, float]


@cache
def _ring_bearings(n: int) -> tuple[tuple[float, float, float], ...]:
    """(bearing in (-pi, pi], cos, sin) of each of ``n`` sensors at 2*pi*i/n."""
    out = []
    for i in range(n):
        b = i * (math.tau / n)
        if b > math.pi:
            b -= math.tau
        out.append((b, math.cos(b), math.sin(b)))
    return tuple(out)


def ring_points(
    ranges_m: Sequence[float], max_range_m: float, ring_radius_m: float
) -> list[RingPoint | None]:
    """Each sensor's return as (bearing, x, y) in the robot frame; ``None`` where it sees nothing.

    Plain Python on purpose: for the ring's 16 readings a list is several times faster than
    numpy, and the Bugs call this every control cycle (see ``benches/bench_bug_cycle.py``).
    """
    limit = max_range_m - 1e-9
    points: list[RingPoint | None] = []
    for (b, c, s), range_m in zip(_ring_bearings(len(ranges_m)), ranges_m, strict=True):
        if range_m < limit:
            r = range_m + ring_radius_m
            points.append((b, r * c, r * s))
        else:
            points.append(None)
    return points


def ring_scan(
    ir_m: Sequence[float], sonar_m: Sequence[float], ir_max_m: float, sonar_max_m: float, ring_m: float
) -> tuple[list[RingPoint | None], list[tuple[float, float]]]:
    """The infrared points and every return (x, y), as ``RingScan.of`` computed them."""
    ir = ring_points(ir_m, ir_max_m, ring_m)
    sonar = ring_points(sonar_m, sonar_max_m, ring_m)
    return ir, [(p[1], p[2]) for p in ir + sonar if p is not None]


def wall_estimate(ir: Sequence[RingPoint | None], side: int) -> WallEstimate | None:
    """The wall on ``side`` (+1 left, -1 right) from the infrared points; ``None`` when none is seen."""
    n = len(ir)
    # The following half of the ring plus the front sensors (up to 22.5 deg on the other side).
    # The three rearmost sensors are left out: behind the robot they see the wall it turned
    # away from at a closed gap, never the wall it is to follow.
    dist: list[float] = []
    for p in ir:
        if p is not None and side * math.sin(p[0]) > -0.39 and abs(p[0]) < 0.76 * math.pi:
            dist.append(math.hypot(p[1], p[2]))
        else:
            dist.append(math.inf)
    k = min(range(n), key=dist.__getitem__)
    if dist[k] == math.inf:
        return None
    p0 = ir[k]
    assert p0 is not None
    neighbours = [j % n for j in (k - 1, k + 1) if dist[j % n] < math.inf]
    if not neighbours:
        return WallEstimate(dist[k], p0[0])
    j = min(neighbours, key=dist.__getitem__)
    p1 = ir[j]
    assert p1 is not None
    dx, dy = p1[1] - p0[1], p1[2] - p0[2]
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return WallEstimate(dist[k], p0[0])
    # The foot of the perpendicular from the centre onto the line p0-p1.
    t = -(p0[1] * dx + p0[2] * dy) / (length * length)
    fx, fy = p0[1] + t * dx, p0[2] + t * dy
    return WallEstimate(math.hypot(fx, fy), math.atan2(fy, fx))


def free_distance(
    returns: Sequence[tuple[float, float]],
    direction_rad: float,
    half_width_m: float,
    left_m: float | None = None,
) -> float:
    """How far from the centre the nearest return lies along ``direction_rad`` (robot frame).

    ``returns`` are (x, y) in the robot frame (``RingScan.returns``). Only returns within
    ``half_width_m`` of the line count (a strip as wide as the body plus a margin; ``left_m``,
    when given, is the strip's extent on the left instead); ``inf`` when the strip is empty.
    """
    c, s = math.cos(direction_rad), math.sin(direction_rad)
    left = half_width_m if left_m is None else left_m
    nearest = math.inf
    for x, y in returns:
        along = x * c + y * s
        if 0.0 < along < nearest:
            across = -x * s + y * c
            if -half_width_m < across < left:
                nearest = along
    return nearest


def front_blocked(
    returns: Sequence[tuple[float, float]],
    wall: WallEstimate | None,
    side: int,
    body_half_m: float,
    reach_m: float,
    closing_m: float,
) -> bool:
    """Whether the follower must turn away from the wall: a return ahead closes the way.

    A return blocks when it lies less than ``reach_m`` ahead of the centre and either in the
    body's strip (``body_half_m`` each side) or, on the side away from the wall, nearer than
    ``closing_m`` to the wall: a gap between the followed wall and another obstacle
    narrower than ``closing_m`` is closed. The test is on the gap's width, measured from the
    wall estimate, not on how far the robot happens to be from the wall this cycle: a fixed
    strip beside the robot closed a 1.0 m gap when the follower had swung out to 0.65 m from
    the wall and let it through at 0.46 m, so laps round the same obstacles took different
    boundaries. The width is measured along the robot's lateral axis, from the wall line.
    """
    # The wall's distance along the robot's lateral axis; the nominal half of the closing width
    # when the wall is unseen or its normal is more than 60 degrees off abeam (rounding a
    # corner, the wall behind or ahead: no gap beside the robot to measure).
    d = closing_m / 2.0
    if wall is not None:
        abeam = side * math.sin(wall.normal_rad)
        if abeam > 0.5:
            d = wall.distance_m / abeam
    free_m = closing_m - d
    for x, y in returns:
        if not 0.0 < x < reach_m:
            continue
        if -body_half_m < y < body_half_m:
            return True
        # Beyond the body on the free side, nearer the wall than the closing width.
        if -side * y > 0.0 and -side * y < free_m:
            return True
    return False


def follow(
    wall: WallEstimate | None, side: int, distance_m: float, front_blocked: bool, params: Gains
) -> tuple[float, float]:
    """The command that keeps ``wall`` on ``side`` (+1 left, -1 right) at ``distance_m``."""
    p = params
    if wall is None:
        # Lost the wall (past a convex corner): arc toward the wall side around the corner.
        v = 0.0 if front_blocked else p.follow_speed_mps * 0.5
        return (v, -side * p.max_turn_radps if front_blocked else side * v / distance_m)
    # Error 0: the wall's normal exactly abeam on the following side.
    error = wrap_angle(wall.normal_rad - side * math.pi / 2)
    offset = p.wall_distance_gain * (distance_m - wall.distance_m)
    offset = max(-p.max_offset_rad, min(p.max_offset_rad, offset))
    # Heading rotated away from the wall by ``offset`` puts the normal at error = side * offset.
    steer = wrap_angle(error - side * offset)
    omega = max(-p.max_turn_radps, min(p.max_turn_radps, p.wall_heading_gain * steer))
    if front_blocked or abs(steer) > p.turn_in_place_rad:
        if front_blocked and abs(steer) < p.turn_in_place_rad:
            omega = -side * p.max_turn_radps
        return (0.0, omega)
    v = p.follow_speed_mps * max(0.0, math.cos(steer)) ** 2
    return (v, omega)
