"""The pure-Python Bug state machine that ``fuzzynav.bug`` ran before its loop moved to Rust
(``crates/fuzzynav-core/src/bug.rs``), kept as the readable reference the port is tested
against (``tests/test_bug_reference.py``) and for the tests that drive a Bug cycle by cycle.

``BugRun`` is the former ``fuzzynav.bug.BugRun`` verbatim; ``run_bug_reference`` is the former
``fuzzynav.bug.run_bug``. The definitions and conventions are in ``fuzzynav.bug``'s docstring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from fuzzynav._fuzzynav import BoundaryTrail, ConfigError, Nomad200, Simulator
from fuzzynav.behaviors import Command, wrap_angle
from fuzzynav.bug import BUG_CONTROLLERS, BugParams
from fuzzynav.run_result import RunRecorder, RunResult
from fuzzynav.scenario import Scenario
from fuzzynav.wall_following import RingScan, SensorRing, follow

MOVE_TO_GOAL = "MOVE_TO_GOAL"
FOLLOW_BOUNDARY = "FOLLOW_BOUNDARY"
GO_TO_LEAVE_POINT = "GO_TO_LEAVE_POINT"


@dataclass(eq=False)
class BugRun:
    """One Bug controller's state machine over one simulator.

    ``cycle()`` runs one control cycle: it reads the belief and the scan, changes state as the
    definition says and returns the command. ``verdict`` becomes "unreachable" when the
    algorithm proves the goal cannot be reached.
    """

    algorithm: str
    local_direction: int
    sim: Simulator
    goal_xy: tuple[float, float]
    params: BugParams
    state: str = MOVE_TO_GOAL
    verdict: str | None = None
    #: The wall side while following: +1 the obstacle on the left, -1 on the right.
    side: int = 0
    hit_xy: tuple[float, float] = (math.nan, math.nan)
    left_hit: bool = False
    boundary_m: float = 0.0
    leave_xy: tuple[float, float] = (math.nan, math.nan)
    leave_goal_m: float = math.inf
    leave_boundary_m: float = 0.0
    target_boundary_m: float = 0.0
    start_xy: tuple[float, float] = (math.nan, math.nan)
    last_xy: tuple[float, float] = (math.nan, math.nan)
    last_mline_m: float = math.nan
    #: Bug1 is going to L back the other way round; once that has missed L, it never does.
    going_back: bool = False
    back_missed: bool = False
    #: Bug1 has just turned to go back and has not yet got the wall on its new side.
    turning_round: bool = False
    turn_round_rad: float = 0.0
    #: The follower's last turn in place (+1 left, -1 right, 0 while driving) and how often it
    #: reversed without driving since (see ``_follow``).
    turn_sign: float = 0.0
    reversals: int = 0
    #: The boundary followed since the hit: (x, y, theta, boundary length) every trail spacing.
    trail: list[tuple[float, float, float, float]] = field(default_factory=list)
    #: The same poses by grid cell of the return tolerance's size, for the loop-closure test
    #: (``_start_boundary`` makes it before anything reads it).
    _trail_index: BoundaryTrail = field(init=False, repr=False)
    #: This cycle's scan as points in the robot frame (``cycle`` sets it before anything reads it).
    _ring: RingScan = field(init=False, repr=False)
    #: The simulator's robot, its body radius and its ring, fetched once (``Simulator.robot``
    #: returns a new copy on every call).
    _robot: Nomad200 = field(init=False, repr=False)
    _body_radius_m: float = field(init=False, repr=False)
    _sensor_ring: SensorRing = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._robot = self.sim.robot
        self._body_radius_m = self._robot.body_radius_m
        self._sensor_ring = SensorRing(self._robot)
        x, y, _ = self.sim.believed
        self.start_xy = self.last_xy = (x, y)
        self.last_mline_m = self._mline_offset((x, y))

    @property
    def robot(self) -> Nomad200:
        """The simulated robot."""
        return self._robot

    @property
    def target_xy(self) -> tuple[float, float]:
        """Where the robot is heading this cycle: the goal, L, or NaN while circling."""
        if self.state == MOVE_TO_GOAL:
            return self.goal_xy
        if self.state == GO_TO_LEAVE_POINT:
            return self.leave_xy
        return (math.nan, math.nan)

    def cycle(self) -> Command:
        """One control cycle: the state's transitions, then its command."""
        x, y, theta = self.sim.believed
        self._ring = self._sensor_ring.ring_scan(self.sim.scan)
        here = (x, y)
        step_m = math.dist(here, self.last_xy)
        self.last_xy = here
        goal_m = math.dist(here, self.goal_xy)
        goal_bearing = wrap_angle(math.atan2(self.goal_xy[1] - y, self.goal_xy[0] - x) - theta)
        mline = self._mline_offset(here)
        on_mline = abs(mline) <= self.params.mline_tolerance_m or (mline * self.last_mline_m < 0.0)
        self.last_mline_m = mline
        if self.state == MOVE_TO_GOAL and self._hit(goal_bearing, goal_m):
            self._start_boundary(here)
        elif self.state in (FOLLOW_BOUNDARY, GO_TO_LEAVE_POINT):
            self.boundary_m += step_m
            near_hit = math.dist(here, self.hit_xy)
            if near_hit > 2.0 * self.params.return_tolerance_m:
                self.left_hit = True
            loop_m = self._closed_loop(here, theta, near_hit)
            if self.algorithm == "bug1":
                self._bug1(here, goal_m, goal_bearing, loop_m)
            else:
                self._bug2(here, goal_m, goal_bearing, on_mline, loop_m)
        if self.verdict is not None:
            return Command(0.0, 0.0)
        if self.state == MOVE_TO_GOAL:
            return self._toward(goal_bearing)
        return self._follow()

    # -- transitions ---------------------------------------------------------------------------

    def _start_boundary(self, here: tuple[float, float]) -> None:
        """A hit: remember H and start following in the local direction."""
        self.state = FOLLOW_BOUNDARY
        # Turning left at the hit puts the obstacle on the right.
        self.side = -self.local_direction
        self.hit_xy = here
        self.left_hit = False
        self.boundary_m = 0.0
        self.leave_xy = here
        self.leave_goal_m = math.dist(here, self.goal_xy)
        self.leave_boundary_m = 0.0
        self.trail = []
        self._trail_index = BoundaryTrail(self.params.return_tolerance_m, self.params.loop_heading_rad)
        self.turn_sign, self.reversals = 0.0, 0
        self.turning_round = False

    def _closed_loop(self, here: tuple[float, float], theta: float, near_hit: float) -> float | None:
        """Where the boundary loop closed (its start's boundary length), or ``None`` while open.

        Back at H closes the loop at 0. So does coming back onto the trail, at a pose passed at
        least ``loop_min_m`` earlier with about the same heading: the follower is repeating a
        loop that does not pass through H (two obstacles closer than twice the standoff are
        one boundary one way round and a passage the other; odometry drift can also miss H).
        """
        p = self.params
        if self.state != FOLLOW_BOUNDARY:
            return None
        if self.left_hit and near_hit <= p.return_tolerance_m:
            return 0.0
        if not self.trail or self.boundary_m - self.trail[-1][3] >= p.trail_spacing_m:
            pose = (here[0], here[1], theta, self.boundary_m)
            self.trail.append(pose)
            self._trail_index.add(*pose)
        latest_m = self.boundary_m - p.loop_min_m
        if latest_m < 0.0:
            return None  # no trail pose is that far back yet
        # The earliest trail pose along the boundary within the return tolerance and the loop
        # heading closes the loop (the index looks only at the 3 x 3 cells, of the tolerance's
        # size, around the robot).
        return self._trail_index.earliest_closing(here[0], here[1], theta, latest_m)

    def _bug1(
        self, here: tuple[float, float], goal_m: float, goal_bearing: float, loop_m: float | None
    ) -> None:
        """Bug1's circumnavigation and its way back to L."""
        p = self.params
        if self.state == FOLLOW_BOUNDARY:
            if goal_m < self.leave_goal_m:
                self.leave_xy, self.leave_goal_m, self.leave_boundary_m = here, goal_m, self.boundary_m
            if loop_m is not None:
                if loop_m > 0.0:
                    # A loop without H: L is the trail's point nearest the goal on the loop.
                    loop = [t for t in self.trail if t[3] >= loop_m]
                    best = min(loop, key=lambda t: math.dist(t[:2], self.goal_xy))
                    self.leave_xy, self.leave_boundary_m = (best[0], best[1]), best[3]
                    self.leave_goal_m = math.dist(self.leave_xy, self.goal_xy)
                circumference = self.boundary_m - loop_m
                ahead_m = self.leave_boundary_m - loop_m
                self.state = GO_TO_LEAVE_POINT
                self.boundary_m = 0.0
                # A loop without H is known only the way it was followed (the other way
                # round may take the gap it skipped): go on round it, never back. So too
                # once going back has missed L in this run (see below).
                self.going_back = not (ahead_m <= circumference / 2.0 or loop_m > 0.0 or self.back_missed)
                if self.going_back:
                    self.side = -self.side
                    self.turning_round = True
                    self.turn_round_rad = wrap_angle(self.sim.believed[2] + math.pi)
                    self.target_boundary_m = circumference - ahead_m
                else:
                    self.target_boundary_m = ahead_m
        elif self.state == GO_TO_LEAVE_POINT:
            # Blocked only beyond the hit distance at an L nearer than H is the next obstacle
            # (a neighbour across a gap near the closing width), not this one: Lumelsky's Bug1
            # leaves ("can move toward the target") and meets it as the next hit. Calling that
            # "unreachable" was Bug1's false verdict in room 0.
            beyond_hit = self._strip_m(goal_bearing) >= self._hit_m()
            nearer = goal_m < math.dist(self.hit_xy, self.goal_xy) - p.leave_margin_m
            can_leave = self._goal_direction_free(goal_bearing) or (beyond_hit and nearer)
            # Near L's boundary length and as near the goal as L was: this is L for Bug1's
            # purpose (leave where the boundary comes nearest the goal), though the follower's
            # swing at a corner may put it more than the tolerance from L's recorded spot: the
            # way back, the wall on the other hand, swings out elsewhere. Without noise it had
            # missed L in 13 of 56 goings to L on the hand-made rooms, mostly on the way back.
            as_near = (
                abs(self.boundary_m - self.target_boundary_m) <= p.leave_slack_m
                and goal_m <= self.leave_goal_m + p.leave_tolerance_m
            )
            if math.dist(here, self.leave_xy) <= p.leave_tolerance_m:
                if can_leave:
                    self.state = MOVE_TO_GOAL
                else:
                    self.verdict = "unreachable"
            elif as_near and can_leave:
                self.state = MOVE_TO_GOAL
            elif self.boundary_m >= self.target_boundary_m + p.leave_slack_m:
                # Past L's boundary length and L not met: odometry drifted, or this lap took
                # another way (the follower did not repeat its loop). Leave if the goal
                # direction is free here, else circle again from here as a new hit. If it
                # was the way back, the boundaries here are not the same loop both ways
                # round (gaps near the closing width): from now on go on round to L.
                # Hand-made room 9 (no noise) went back, missed L, left, hit the same
                # boundary and did it again to the time limit.
                self.back_missed = self.back_missed or self.going_back
                if self._goal_direction_free(goal_bearing):
                    self.state = MOVE_TO_GOAL
                else:
                    self._start_boundary(here)

    def _bug2(
        self,
        here: tuple[float, float],
        goal_m: float,
        goal_bearing: float,
        on_mline: bool,
        loop_m: float | None,
    ) -> None:
        """Bug2's leave test on the M-line, and its unreachability test at H.

        A loop that closes without passing H is no proof: the follower has left H's boundary
        (it took a gap near the closing width one way and not the other), so Bug2 does what
        Bug1 does with such a loop: goes to its point nearest the goal and leaves there if the
        goal direction is free.
        """
        if self.state == GO_TO_LEAVE_POINT:
            self._bug1(here, goal_m, goal_bearing, None)
            return
        hit_goal_m = math.dist(self.hit_xy, self.goal_xy)
        closer = goal_m < hit_goal_m - self.params.leave_margin_m
        if on_mline and closer and self._goal_direction_free(goal_bearing):
            self.state = MOVE_TO_GOAL
            return
        if loop_m is not None and loop_m > 0.0:
            self._bug1(here, goal_m, goal_bearing, loop_m)
        elif loop_m is not None:
            self.verdict = "unreachable"

    # -- sensing -------------------------------------------------------------------------------

    def _strip_m(self, bearing_rad: float) -> float:
        """The free distance along ``bearing_rad`` in a strip as wide as the body plus margins."""
        half = self._body_radius_m + self.params.body_margin_m
        return self._ring.free_distance(bearing_rad, half)

    def _hit_m(self) -> float:
        """The hit distance from the centre: the body radius plus the standoff."""
        return self._body_radius_m + self.params.standoff_m

    def _hit(self, goal_bearing: float, goal_m: float) -> bool:
        """Whether an obstacle blocks the way to the goal within the standoff (or touches)."""
        if self.sim.in_contact:
            return True
        reach = min(self._hit_m(), goal_m + self._body_radius_m)
        return self._strip_m(goal_bearing) < reach

    def _goal_direction_free(self, goal_bearing: float) -> bool:
        """Whether the strip toward the goal is empty to the leave clearance past the standoff."""
        return self._strip_m(goal_bearing) >= self._hit_m() + self.params.leave_clearance_m

    def _mline_offset(self, xy: tuple[float, float]) -> float:
        """Signed distance from the M-line (NaN beyond its ends, so no crossing is seen there)."""
        (sx, sy), (gx, gy) = self.start_xy, self.goal_xy
        dx, dy = gx - sx, gy - sy
        length = math.hypot(dx, dy)
        if length == 0.0:
            return 0.0
        t = ((xy[0] - sx) * dx + (xy[1] - sy) * dy) / (length * length)
        if not 0.0 <= t <= 1.0:
            return math.nan
        return (dx * (xy[1] - sy) - dy * (xy[0] - sx)) / length

    # -- commands ------------------------------------------------------------------------------

    def _toward(self, goal_bearing: float) -> Command:
        """Turn toward the goal and drive at it, slowing to stop at the standoff."""
        p = self.params
        omega = max(-p.wall.max_turn_radps, min(p.wall.max_turn_radps, p.heading_gain * goal_bearing))
        if abs(goal_bearing) > math.radians(45.0):
            return Command(0.0, omega)
        gap = self._strip_m(0.0) - self._hit_m()
        v = min(p.max_speed_mps, max(0.05, p.approach_gain * gap)) * math.cos(goal_bearing) ** 2
        return Command(v, omega)

    def _follow(self) -> Command:
        """The wall follower's command on the current side."""
        p = self.params
        distance = self._hit_m()
        # Ahead is blocked by a return in the body's strip, or on the side away from the wall
        # nearer the wall line than twice the standoff distance: such a gap is closed whichever
        # way and at whatever distance the robot comes to it (the boundary of the
        # standoff-inflated obstacles).
        wall = self._ring.wall_estimate(self.side)
        blocked = self._ring.front_blocked(
            wall,
            self.side,
            body_half_m=self._body_radius_m + p.body_margin_m,
            reach_m=self._body_radius_m + 0.5 * p.standoff_m,
            closing_m=2.0 * distance - p.gap_margin_m,
        )
        command = follow(wall, self.side, distance, blocked, p.wall)
        # Going back the other way round: turn in place (toward the new wall side, away from
        # the wall) to the reverse heading, so the wall followed is on the new side, abeam.
        # Left to the follower, the blind side made it arc a full circle off the boundary
        # (hand-made room 24, no noise: 1.1 m of boundary length that was no boundary, and L
        # missed); turning only until some wall was seen on the new side, it took the nearest
        # obstacle on the free side for the wall (room 21: the boxes across a 1.1 m gap).
        if self.turning_round:
            if abs(wrap_angle(self.turn_round_rad - self.sim.believed[2])) > 0.2:
                return Command(0.0, self.side * p.wall.max_turn_radps)
            self.turning_round = False
        # A turn in place that keeps reversing is a dither between two nearest returns about
        # equally far (two corners across a gap near the closing width): the wall estimate
        # jumps from one to the other and each asks for the other turn. After two reversals
        # without moving, turn away from the wall, as at a concave corner (the gap is closed),
        # until the follower drives again. Hand-made room 39 (Bug1, no noise) stalled so to
        # the time limit between the corners of two boxes 0.85 m apart.
        if command.v_mps > 0.0:
            self.turn_sign, self.reversals = 0.0, 0
        elif self.reversals >= 2:
            command = Command(0.0, -self.side * p.wall.max_turn_radps)
        elif command.omega_radps != 0.0:
            sign = math.copysign(1.0, command.omega_radps)
            if self.turn_sign * sign < 0.0:
                self.reversals += 1
            self.turn_sign = sign
        return command


def run_bug_reference(
    scenario: Scenario,
    controller: str,
    seed: int = 0,
    params: BugParams | None = None,
    *,
    robot: Nomad200 | None = None,
    motion: dict[str, Any] | None = None,
) -> RunResult:
    """One run of the Bug controller ``controller`` ("bug1", "bug2-left", "bug2-right"), in Python.

    ``motion`` holds the simulator's noise parameters (``fuzzynav.Simulator``'s keywords).

    Raises:
        ConfigError: an unknown controller.
    """
    if controller not in BUG_CONTROLLERS:
        raise ConfigError(f"controller = {controller!r}: expected one of {', '.join(BUG_CONTROLLERS)}")
    p = params or BugParams()
    algorithm, direction = BUG_CONTROLLERS[controller]
    sim = Simulator(scenario.world, scenario.start_pose, seed=seed, robot=robot, **(motion or {}))
    bug = BugRun(algorithm, direction, sim, scenario.goal_xy, p)
    recorder = RunRecorder(sim)
    gx, gy = scenario.goal_xy
    reason = "timeout"
    while True:
        tx, ty, _ = sim.truth
        if math.hypot(tx - gx, ty - gy) <= p.goal_tolerance_m:
            reason = "goal"
            break
        if sim.clock_s >= p.time_limit_s:
            break
        if recorder.stopped_off_goal(scenario.goal_xy, p.goal_tolerance_m, p.arrival_dwell_s):
            reason = "stopped-off-goal"
            break
        command = bug.cycle()
        if bug.verdict is not None:
            reason = bug.verdict
            break
        state = bug.state
        sim.step(command.v_mps, command.omega_radps, command.dt_s or p.cycle_s)
        recorder.record(state, bug.target_xy)
    return recorder.result(controller, seed, reason, scenario.goal_xy)
