"""The fuzzy controller's four behaviors (SPEC §9): PT, OA, RP and LO.

Path tracking, obstacle avoidance, replanning and localization. Each behavior is a small class
with one method, ``act(nav)``, that reads the robot's navigation state (its belief, the latest
scan, the plan, the clock) and returns the ``Command`` to send for this cycle; the arbitration
loop (``fuzzynav.fuzzy_controller``) picks one behavior per cycle and sends its command. A user
adds a behavior by writing a class with the same method (the ``Behavior`` protocol) and naming
it in the rule file's output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from fuzzynav._fuzzynav import GridMap, Nomad200, PlanningError, Scan, Simulator, Vfh, plan_from_first

if TYPE_CHECKING:
    from fuzzynav._fuzzynav import Localizer

__all__ = [
    "Behavior",
    "Command",
    "Localization",
    "NavigationParams",
    "NavigationState",
    "ObstacleAvoidance",
    "PathTracking",
    "Replanning",
    "wrap_angle",
]


def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi)."""
    return (a + math.pi) % math.tau - math.pi


class Command(NamedTuple):
    """What a behavior asks of the robot this cycle.

    Velocities held for ``dt_s`` seconds (``None``: one control cycle). A waiting behavior
    (RP, LO) commands 0, 0 for its cost.
    """

    v_mps: float
    omega_radps: float
    dt_s: float | None = None


@dataclass(frozen=True)
class NavigationParams:
    """The behaviors' parameters (SPEC §9 defaults).

    Attributes:
        cycle_s: control cycle.
        subgoal_tolerance_m: PT moves on to the next subgoal within this distance.
        goal_tolerance_m: the run succeeds when the true position is this near the goal.
        max_speed_mps: cruise speed (the robot's limit by default).
        heading_gain: turn rate per radian of heading error, 1/s.
        stop_margin_m: PT and OA stop this short of a sensed return on their way.
        margin_m: planning clearance beyond the body radius (SPEC §5).
        sensed_threshold: VFH certainty at or above which a cell counts as sensed for RP (6:
            two hits; one sonar echo's +3 alone is too often cone spill).
        replan_cost_s: simulated time one RP costs (standing still).
        localize_cost_s: simulated time one LO costs (standing still).
    """

    cycle_s: float = 0.25
    subgoal_tolerance_m: float = 0.3
    goal_tolerance_m: float = 0.3
    max_speed_mps: float = 0.5
    heading_gain: float = 2.0
    stop_margin_m: float = 0.1
    margin_m: float = 0.05
    sensed_threshold: int = 6
    replan_cost_s: float = 0.5
    localize_cost_s: float = 2.0


@dataclass(eq=False)
class NavigationState:
    """What the behaviors share.

    The simulator (the robot's interface to the world), the known map, the plan, the VFH grid
    and the time of the last localization.
    """

    sim: Simulator
    robot: Nomad200
    known_grid: GridMap
    goal_xy: tuple[float, float]
    params: NavigationParams
    vfh: Vfh
    localizer: Localizer | None
    subgoals_xy: NDArray[np.float64]
    subgoal_index: int = 0
    localized_at_s: float = 0.0
    plans_xy: list[NDArray[np.float64]] = field(default_factory=list)
    #: How far the body can sweep along its heading before touching a sensed return.
    clear_ahead_m: float = math.inf
    replanned_at_s: float = -math.inf
    # ``subgoals_xy`` as Python floats, rebuilt when the plan array is replaced: indexing a
    # numpy row each cycle cost more than the rest of the subgoal logic.
    _plan_of: NDArray[np.float64] | None = field(default=None, repr=False)
    _plan: list[tuple[float, float]] = field(default_factory=list, repr=False)

    def _subgoals(self) -> list[tuple[float, float]]:
        if self._plan_of is not self.subgoals_xy:
            self._plan = [(float(x), float(y)) for x, y in self.subgoals_xy.tolist()]
            self._plan_of = self.subgoals_xy
        return self._plan

    @property
    def scan(self) -> Scan:
        """The latest scan."""
        return self.sim.scan

    @property
    def subgoal_xy(self) -> tuple[float, float]:
        """The subgoal being tracked (the goal once the plan is used up)."""
        plan = self._subgoals()
        if self.subgoal_index < len(plan):
            return plan[self.subgoal_index]
        return self.goal_xy

    def advance_subgoal(self) -> None:
        """Moves on past every subgoal within the tolerance of the belief (not past the last)."""
        x, y, _ = self.sim.believed
        plan = self._subgoals()
        tolerance = self.params.subgoal_tolerance_m
        while self.subgoal_index < len(plan) - 1:
            sx, sy = plan[self.subgoal_index]
            if math.hypot(sx - x, sy - y) > tolerance:
                break
            self.subgoal_index += 1


class Behavior(Protocol):
    """One behavior: the command for this cycle from the navigation state."""

    def act(self, nav: NavigationState) -> Command:
        """The command to send this cycle."""
        ...


def heading_command(nav: NavigationState, heading_rad: float, speed_fraction: float = 1.0) -> Command:
    """The command that turns toward ``heading_rad`` and drives on, safely.

    The turn is proportional, saturating at the turn limit; the speed is ``speed_fraction`` of
    cruise, slower the larger the heading error (none past 90°) and no faster than lets the
    robot stop ``stop_margin_m`` short of a sensed return ahead.
    """
    p = nav.params
    _, _, theta = nav.sim.believed
    error = wrap_angle(heading_rad - theta)
    robot = nav.robot
    turn_limit = robot.max_turn_rate_radps
    omega = max(-turn_limit, min(turn_limit, p.heading_gain * error))
    if nav.sim.in_contact:
        # Stopped against something: back off slowly while turning, or it would push forever.
        return Command(-0.1, omega)
    stop_m = max(0.0, nav.clear_ahead_m - p.stop_margin_m)
    safe_mps = math.sqrt(2.0 * robot.max_accel_mps2 * stop_m)
    v = min(p.max_speed_mps * speed_fraction * max(0.0, math.cos(error)), safe_mps)
    return Command(v, omega)


class PathTracking:
    """PT: steer from the believed pose straight at the next subgoal.

    At the goal (as believed, within 5 cm) it stands still.
    """

    def act(self, nav: NavigationState) -> Command:
        """Head for the subgoal."""
        x, y, _ = nav.sim.believed
        sx, sy = nav.subgoal_xy
        if (sx, sy) == nav.goal_xy and math.hypot(sx - x, sy - y) < 0.05:
            return Command(0.0, 0.0)
        return heading_command(nav, math.atan2(sy - y, sx - x))


class ObstacleAvoidance:
    """OA: the VFH's steering toward the next subgoal.

    Its certainty grid is updated every cycle by the loop. Boxed in (no valley), it turns in
    place toward the subgoal.
    """

    def act(self, nav: NavigationState) -> Command:
        """Follow the VFH's valley."""
        steering = nav.vfh.steer(nav.sim.believed, nav.subgoal_xy)
        if not steering.found:
            x, y, theta = nav.sim.believed
            sx, sy = nav.subgoal_xy
            turn = wrap_angle(math.atan2(sy - y, sx - x) - theta)
            return Command(0.0, math.copysign(nav.robot.max_turn_rate_radps, turn))
        return heading_command(nav, steering.heading_rad, steering.speed_fraction)


class Replanning:
    """RP: NF1 from the belief to the goal, with the sensed obstacles (SPEC §5).

    The VFH cells at or above the threshold are written into the known grid; the robot stands
    still meanwhile.
    Standing close to what it sensed, the robot's own position can lie inside the C-space
    obstacles; the plan then starts from the nearest point around it (rings of 0.1 m up to
    ``0.5 m``) that is free, which becomes the first subgoal. When the sensed obstacles cut the
    goal off, the plan on the known map alone is taken; with no path at all the old plan stays.
    """

    def act(self, nav: NavigationState) -> Command:
        """Plan again, standing still for the plan's cost."""
        new = self._plan(nav)
        if new is not None:
            nav.subgoals_xy = new
            nav.subgoal_index = 0
            nav.plans_xy.append(new)
        nav.replanned_at_s = nav.sim.clock_s + nav.params.replan_cost_s
        return Command(0.0, 0.0, nav.params.replan_cost_s)

    @staticmethod
    def _plan(nav: NavigationState) -> NDArray[np.float64] | None:
        x, y, _ = nav.sim.believed
        radius, margin = nav.robot.body_radius_m, nav.params.margin_m
        sensed = nav.vfh.certainty >= nav.params.sensed_threshold
        starts = [(x, y)] + [
            (x + r * math.cos(a), y + r * math.sin(a))
            for r in (0.1, 0.2, 0.3, 0.4, 0.5)
            for a in np.linspace(0.0, math.tau, 16, endpoint=False)
        ]
        grid, goal = nav.known_grid, nav.goal_xy
        for mask in (sensed, None):
            try:
                index, found = plan_from_first(grid, starts, goal, radius, margin, sensed=mask)
            except PlanningError:
                continue
            subgoals = np.array(found.subgoals_xy)
            return subgoals if index == 0 else np.vstack([starts[index], subgoals])
        return None


class Localization:
    """LO: stand still, then match the scan at rest to the known map.

    The wait is the localization's cost; ``fuzzynav.Localizer`` does the matching, and when it
    finds a clear answer the belief becomes it.
    """

    def act(self, nav: NavigationState) -> Command:
        """Brake and wait; the loop calls ``finish`` with the scan at rest."""
        return Command(0.0, 0.0, nav.params.localize_cost_s)

    @staticmethod
    def finish(nav: NavigationState) -> None:
        """Localize from the scan taken at rest and restart the TL clock."""
        if nav.localizer is not None:
            scan = nav.sim.scan
            result = nav.localizer.localize(nav.sim.believed, scan.sonar_m, scan.ir_m)
            if result.found:
                nav.sim.set_believed(result.pose)
        nav.localized_at_s = nav.sim.clock_s
