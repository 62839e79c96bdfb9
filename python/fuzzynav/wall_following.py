"""Boundary following at a fixed standoff from the range ring, for the Bug baselines.

The follower sees the wall only through the ring's sensors. Each valid infrared reading is a
point on an obstacle in the robot frame (sensor ``i`` at bearing 2*pi*i/16, on the 0.225 m
ring, the reading measured from the ring). On the following side (that half of the ring, plus
the three front sensors) the nearest point and the nearer of its two ring neighbours define a
local wall line; its distance from the robot's centre and the bearing of its normal are the
wall estimate (``WallEstimate``). On a flat wall the two points lie on it and the estimate is
exact; across a corner the line is the chord, which lies nearer than either face, so the
follower keeps at least its standoff there too.

The steering law (``follow``) holds that normal at 90 degrees on the following side and the
distance at ``distance_m``: the heading error to the normal plus a bounded turn away from (or
toward) the wall proportional to the distance error. Corners need no special case beyond two:

* concave corner: the far wall ahead becomes the nearest point, the normal swings toward the
  front, the heading error exceeds ``turn_in_place_rad`` and the robot turns in place until the
  new wall is at its side;
* convex corner: the vertex stays the nearest point and the robot arcs around it at the
  standoff; if every reading on the side is lost (a thin edge between the beams) the robot
  arcs toward the wall side on a circle of radius ``distance_m`` until it sees the wall again.

The loops over the ring's readings run in the Rust core (``fuzzynav_core::wall_following``):
the Bugs' state machine (in Rust too, ``crates/fuzzynav-core/src/bug.rs``) calls them every
control cycle. ``SensorRing(robot).ring_scan(scan)`` turns a scan into a ``RingScan`` whose
methods are the per-cycle tests; the functions below are the same kernels over plain lists,
kept for callers that have points rather than a scan. The pure-Python
originals are ``tests/wall_following_reference.py``, which the tests compare the kernels with.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fuzzynav._fuzzynav import RingScan, SensorRing, WallEstimate, follow_wall, ring_points
from fuzzynav.behaviors import Command

__all__ = [
    "RingPoint",
    "RingScan",
    "SensorRing",
    "WallEstimate",
    "WallFollowingParams",
    "follow",
    "free_distance",
    "front_blocked",
    "ring_points",
    "wall_estimate",
]


@dataclass(frozen=True)
class WallFollowingParams:
    """The wall follower's gains and limits.

    Attributes:
        follow_speed_mps: forward speed along a straight wall.
        wall_heading_gain: turn rate per radian of heading error, 1/s.
        wall_distance_gain: heading offset away from the wall per metre of distance error, rad/m.
        max_offset_rad: the largest heading offset the distance error may ask for.
        turn_in_place_rad: above this heading error the robot turns without moving.
        max_turn_radps: turn-rate limit of the follower (the Nomad's 60 deg/s by default).
    """

    follow_speed_mps: float = 0.3
    wall_heading_gain: float = 1.5
    wall_distance_gain: float = 2.0
    max_offset_rad: float = math.pi / 4
    turn_in_place_rad: float = math.radians(60.0)
    max_turn_radps: float = math.radians(60.0)


#: A sensor's return in the robot frame: (bearing, x, y).
RingPoint = tuple[float, float, float]


def wall_estimate(ir: Sequence[RingPoint | None], side: int) -> WallEstimate | None:
    """The wall on ``side`` (+1 left, -1 right) from the infrared points; ``None`` when none is seen.

    The following half of the ring plus the front sensors (up to 22.5 deg on the other side)
    count; the three rearmost sensors are left out: behind the robot they see the wall it
    turned away from at a closed gap, never the wall it is to follow. ``RingScan.wall_estimate``
    without the lists.
    """
    return RingScan(ir, []).wall_estimate(side)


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
    ``RingScan.free_distance`` without the lists.
    """
    return RingScan([], returns).free_distance(direction_rad, half_width_m, left_m)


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
    boundaries. The width is measured along the robot's lateral axis, from the wall line (the
    nominal half of the closing width when the wall is unseen or its normal is more than 60
    degrees off abeam: rounding a corner, no gap beside the robot to measure).
    ``RingScan.front_blocked`` without the lists.
    """
    return RingScan([], returns).front_blocked(wall, side, body_half_m, reach_m, closing_m)


def follow(
    wall: WallEstimate | None, side: int, distance_m: float, front_blocked: bool, params: WallFollowingParams
) -> Command:
    """The command that keeps ``wall`` on ``side`` (+1 left, -1 right) at ``distance_m``.

    Error 0 is the wall's normal exactly abeam on the following side; the heading is rotated
    away from the wall by ``wall_distance_gain`` times the distance error (at most
    ``max_offset_rad``). Blocked ahead, or with the steering error past ``turn_in_place_rad``,
    the robot turns in place (away from the wall when blocked); else it drives at
    ``follow_speed_mps`` times cos^2 of the error. Without a wall it arcs toward the wall side.
    """
    v_mps, omega_radps = follow_wall(wall, side, distance_m, front_blocked, params)
    return Command(v_mps, omega_radps)
