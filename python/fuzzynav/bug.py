"""The Bug baselines (SPEC §10): Bug1, Bug2(L) and Bug2(R) of Lumelsky & Stepanov (1987).

They run on the same simulated Nomad 200 as the fuzzy controller but ignore the map: they know
the goal's coordinates, their odometry (``Simulator.believed``) and the range ring
(``Simulator.scan``), nothing else. Each is a state machine whose states are the steps of the
published definitions:

``MOVE_TO_GOAL``
    Turn toward the goal and drive straight at it. A *hit point* H is declared when a sensed
    return lies in the body-wide strip toward the goal nearer than ``standoff_m`` beyond the
    body (or the bumper touches); the state becomes ``FOLLOW_BOUNDARY``.
``FOLLOW_BOUNDARY``
    Follow the obstacle's boundary at the standoff (``fuzzynav.wall_following``) in the fixed
    local direction.

    * Bug1 circles the whole boundary, recording the point L nearest the goal and the boundary
      length travelled to it, until odometry says it is back at H (within
      ``return_tolerance_m``, after having been more than twice that away). Then
      ``GO_TO_LEAVE_POINT``.
    * Bug2 leaves at the first point Q on the M-line (start-goal segment, within
      ``mline_tolerance_m`` or crossed since the last cycle) with d(Q, goal) < d(H, goal) -
      ``leave_margin_m`` *from which the goal direction is free* (no return in the body-wide
      strip toward the goal within ``leave_clearance_m`` beyond the standoff). Crossing the
      M-line elsewhere does nothing. Back at H: the goal is unreachable. A loop that closes
      without passing H (the follower left H's boundary) is treated as Bug1 treats one: go
      to its point nearest the goal (``GO_TO_LEAVE_POINT``).
``GO_TO_LEAVE_POINT`` (Bug1, and Bug2 after a loop without H)
    Follow the boundary to L the shorter way, by the recorded boundary lengths: on in the same
    direction if L lies within the first half of the circumference, else the other way round
    (the wall on the other side). At L (odometry within ``leave_tolerance_m``): leave toward
    the goal if its direction is free, or blocked only beyond the hit distance with L at least
    ``leave_margin_m`` nearer the goal than H (the next obstacle, met as the next hit); else
    the goal is unreachable (the segment L-goal enters the obstacle). Past L's boundary
    length plus ``leave_slack_m`` without meeting L (odometry drifted, or the lap took another
    way): leave if the goal direction is free there, else a new hit there and
    ``FOLLOW_BOUNDARY`` again.

Conventions. The *local direction* is the way the robot turns at a hit point, as in Lumelsky's
"local direction left": **Bug2(L) turns left, keeping the obstacle on its right hand**
(clockwise around an obstacle), **Bug2(R) turns right, obstacle on its left hand**
(counter-clockwise). The paper's Fig. 2 does not say which it used (the OCR kept only the
captions). Bug1 uses the left local direction, Lumelsky's default.

Where it runs. The state machine and the run loop are in Rust
(``crates/fuzzynav-core/src/bug.rs``): ``run_bug`` hands the simulator, the goal and
``BugParams`` to ``fuzzynav._fuzzynav.run_bug_loop`` once per run and builds the ``RunResult``
from the rows it returns (a Bug cycle costs a few microseconds there, against about 11 of
Python on top of the simulator step). The readable reference is the former Python
implementation, ``BugRun`` and ``run_bug_reference`` in ``tests/bug_reference.py``; the tests
compare whole runs of the two bit for bit (``tests/test_bug_reference.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from fuzzynav._fuzzynav import ConfigError, Nomad200, Simulator, run_bug_loop
from fuzzynav.flat_params import flat_params
from fuzzynav.run_result import RunResult, run_result
from fuzzynav.scenario import Scenario
from fuzzynav.wall_following import WallFollowingParams

__all__ = ["BUG_CONTROLLERS", "BugParams", "bug_params", "run_bug"]

#: Controller name -> (algorithm, local direction: +1 turns left at a hit, -1 turns right).
BUG_CONTROLLERS: dict[str, tuple[str, int]] = {
    "bug1": ("bug1", +1),
    "bug2-left": ("bug2", +1),
    "bug2-right": ("bug2", -1),
}


@dataclass(frozen=True)
class BugParams:
    """The Bug baselines' parameters.

    Attributes:
        time_limit_s: the run fails when the clock passes this (SPEC §11).
        goal_tolerance_m: success when the true position is this near the goal.
        arrival_dwell_s: the run stops ("stopped-off-goal") when odometry has put the robot
            within ``goal_tolerance_m`` of the goal for this long without the truth getting there.
        cycle_s: control cycle.
        standoff_m: clearance between the body and the boundary it follows (the wall is kept
            at body radius + standoff from the centre); also the hit distance.
        max_speed_mps: speed toward the goal.
        heading_gain: turn rate per radian of heading error toward the goal, 1/s.
        approach_gain: toward an obstacle the speed is at most this times the gap beyond the
            hit distance, 1/s (so the robot stops at the standoff, not past it).
        body_margin_m: the strips ahead are the body's width plus this on each side.
        return_tolerance_m: back at H when odometry puts the robot this near it.
        leave_tolerance_m: Bug1 is at L when odometry puts the robot this near it.
        leave_slack_m: Bug1 leaves (goal direction free) or circles again from where it is
            when it has gone this far past L's recorded boundary length without meeting L.
        leave_clearance_m: the goal direction is free when the strip toward it is empty this
            far beyond the standoff.
        mline_tolerance_m: Bug2 is on the M-line within this distance of it.
        leave_margin_m: Bug2 leaves only where d(Q, goal) < d(H, goal) minus this.
        gap_margin_m: the follower treats a gap as closed when it is narrower than twice the
            standoff distance minus this (see ``_follow``).
        trail_spacing_m: the boundary trail (for loop closure) keeps a pose every this far.
        loop_min_m: a loop closes only on a trail pose at least this far back along the boundary.
        loop_heading_rad: ... and only with a heading within this of the trail pose's.
        wall: the wall follower's gains.
    """

    time_limit_s: float = 1500.0
    goal_tolerance_m: float = 0.3
    arrival_dwell_s: float = 20.0
    cycle_s: float = 0.25
    standoff_m: float = 0.2
    max_speed_mps: float = 0.5
    heading_gain: float = 2.0
    approach_gain: float = 0.8
    body_margin_m: float = 0.05
    return_tolerance_m: float = 0.35
    leave_tolerance_m: float = 0.25
    leave_slack_m: float = 1.0
    leave_clearance_m: float = 0.15
    mline_tolerance_m: float = 0.1
    leave_margin_m: float = 0.1
    gap_margin_m: float = 0.05
    trail_spacing_m: float = 0.2
    loop_min_m: float = 3.0
    loop_heading_rad: float = math.radians(45.0)
    wall: WallFollowingParams = field(default_factory=WallFollowingParams)


def bug_params(**params: Any) -> BugParams:
    """``BugParams`` from flat keywords: its own fields and ``WallFollowingParams``' fields.

    Raises:
        ConfigError: an unknown keyword.
    """
    return flat_params(BugParams, "wall", WallFollowingParams, "the Bug controllers", params)


def run_bug(
    scenario: Scenario,
    controller: str,
    seed: int = 0,
    params: BugParams | None = None,
    *,
    robot: Nomad200 | None = None,
    motion: dict[str, Any] | None = None,
) -> RunResult:
    """One run of the Bug controller ``controller`` ("bug1", "bug2-left", "bug2-right").

    ``motion`` holds the simulator's noise parameters (``fuzzynav.Simulator``'s keywords). The
    whole loop runs in Rust, one call per run.

    Raises:
        ConfigError: an unknown controller, or a parameter out of its domain.
    """
    if controller not in BUG_CONTROLLERS:
        raise ConfigError(f"controller = {controller!r}: expected one of {', '.join(BUG_CONTROLLERS)}")
    p = params or BugParams()
    algorithm, direction = BUG_CONTROLLERS[controller]
    sim = Simulator(scenario.world, scenario.start_pose, seed=seed, robot=robot, **(motion or {}))
    reason, table, behavior = run_bug_loop(sim, scenario.goal_xy, algorithm, direction, p)
    return run_result(sim, controller, seed, reason, scenario.goal_xy, table, behavior)
