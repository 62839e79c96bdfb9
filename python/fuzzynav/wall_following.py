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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from fuzzynav._fuzzynav import Nomad200, Scan
from fuzzynav.behaviors import Command, wrap_angle

__all__ = ["WallEstimate", "WallFollowingParams", "follow", "free_distance", "ring_points", "wall_estimate"]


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


class WallEstimate(NamedTuple):
    """The local wall on the following side, in the robot frame.

    ``distance_m`` from the robot's centre to the wall line, ``normal_rad`` the bearing of the
    line's nearest point (the wall's normal toward it).
    """

    distance_m: float
    normal_rad: float


def ring_points(
    ranges_m: NDArray[np.float64], max_range_m: float, ring_radius_m: float
) -> NDArray[np.float64]:
    """(n, 3) bearing, x, y of each sensor's return in the robot frame; NaN rows where none."""
    n = ranges_m.shape[0]
    bearing = np.arange(n) * (math.tau / n)
    bearing = np.where(bearing > math.pi, bearing - math.tau, bearing)
    r = np.where(ranges_m < max_range_m - 1e-9, ranges_m + ring_radius_m, np.nan)
    return np.column_stack([bearing, r * np.cos(bearing), r * np.sin(bearing)])


def wall_estimate(ir_m: NDArray[np.float64], side: int, robot: Nomad200) -> WallEstimate | None:
    """The wall on ``side`` (+1 left, -1 right) from the infrared ring; ``None`` when none is seen."""
    points = ring_points(ir_m, robot.ir_max_range_m, robot.sensor_ring_radius_m)
    n = points.shape[0]
    bearing = points[:, 0]
    # The following half of the ring plus the front sensors (up to 22.5 deg on the other side).
    # The three rearmost sensors are left out: behind the robot they see the wall it turned
    # away from at a closed gap, never the wall it is to follow.
    usable = (side * np.sin(bearing) > -0.39) & (np.abs(bearing) < 0.76 * math.pi) & ~np.isnan(points[:, 1])
    if not usable.any():
        return None
    dist = np.where(usable, np.hypot(points[:, 1], points[:, 2]), np.inf)
    k = int(np.argmin(dist))
    p0 = points[k, 1:]
    neighbours = [j % n for j in (k - 1, k + 1) if usable[j % n]]
    if not neighbours:
        return WallEstimate(float(dist[k]), float(bearing[k]))
    j = min(neighbours, key=lambda i: dist[i])
    p1 = points[j, 1:]
    d = p1 - p0
    length = math.hypot(d[0], d[1])
    if length < 1e-9:
        return WallEstimate(float(dist[k]), float(bearing[k]))
    # The foot of the perpendicular from the centre onto the line p0-p1.
    t = -float(np.dot(p0, d)) / (length * length)
    foot = p0 + t * d
    return WallEstimate(math.hypot(foot[0], foot[1]), math.atan2(foot[1], foot[0]))


def free_distance(
    scan: Scan, robot: Nomad200, direction_rad: float, half_width_m: float, left_m: float | None = None
) -> float:
    """How far from the centre the nearest sensed return lies along ``direction_rad`` (robot frame).

    Only returns within ``half_width_m`` of the line count (a strip as wide as the body plus a
    margin; ``left_m``, when given, is the strip's extent on the left instead); ``inf`` when the
    strip is empty. Infrared and sonar returns both count, sonar at
    its axis bearing (a reading clamped at the sonar's minimum counts there).
    """
    c, s = math.cos(direction_rad), math.sin(direction_rad)
    ring = robot.sensor_ring_radius_m
    nearest = math.inf
    left = half_width_m if left_m is None else left_m
    for ranges, max_m in ((scan.ir_m, robot.ir_max_range_m), (scan.sonar_m, robot.sonar_max_range_m)):
        pts = ring_points(np.asarray(ranges, dtype=np.float64), max_m, ring)
        ok = ~np.isnan(pts[:, 1])
        along = pts[ok, 1] * c + pts[ok, 2] * s
        across = -pts[ok, 1] * s + pts[ok, 2] * c
        ahead = along[(along > 0.0) & (across > -half_width_m) & (across < left)]
        if ahead.size:
            nearest = min(nearest, float(ahead.min()))
    return nearest


def follow(
    wall: WallEstimate | None, side: int, distance_m: float, front_blocked: bool, params: WallFollowingParams
) -> Command:
    """The command that keeps ``wall`` on ``side`` (+1 left, -1 right) at ``distance_m``."""
    p = params
    if wall is None:
        # Lost the wall (past a convex corner): arc toward the wall side around the corner.
        v = 0.0 if front_blocked else p.follow_speed_mps * 0.5
        return Command(v, -side * p.max_turn_radps if front_blocked else side * v / distance_m)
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
        return Command(0.0, omega)
    v = p.follow_speed_mps * max(0.0, math.cos(steer)) ** 2
    return Command(v, omega)
