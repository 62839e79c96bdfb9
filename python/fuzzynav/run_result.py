"""What one run returns: the outcome, the metrics and a per-cycle trace as numpy arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from fuzzynav._fuzzynav import Simulator

__all__ = ["BEHAVIORS", "RunRecorder", "RunResult", "Trace", "run_result"]

#: Behavior names, indexed by ``Trace.behavior``: the fuzzy controller's four (the rule files'
#: output order), then the Bug baselines' states (``fuzzynav.bug``; GO_TO_LEAVE_POINT is Bug1's
#: way back along the boundary to the point nearest the goal).
BEHAVIORS: tuple[str, ...] = ("PT", "RP", "LO", "OA", "MOVE_TO_GOAL", "FOLLOW_BOUNDARY", "GO_TO_LEAVE_POINT")
_BEHAVIOR_INDEX = {name: i for i, name in enumerate(BEHAVIORS)}


@dataclass(frozen=True, eq=False)
class Trace:
    """One row per control cycle, after the cycle's command.

    Attributes:
        time_s: (n,) simulated clock.
        true_pose: (n, 3) the simulator's truth (x, y, theta).
        believed_pose: (n, 3) the robot's odometry belief.
        behavior: (n,) int8 index into ``BEHAVIORS``.
        inputs: (n, 5) PA, SI, SD (RMS, m), DS (m), TL (s); NaN for controllers without them.
        subgoal_xy: (n, 2) the subgoal the cycle steered to (NaN when none).
    """

    time_s: NDArray[np.float64]
    true_pose: NDArray[np.float64]
    believed_pose: NDArray[np.float64]
    behavior: NDArray[np.int8]
    inputs: NDArray[np.float64]
    subgoal_xy: NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.time_s.shape[0])


@dataclass(frozen=True, eq=False)
class RunResult:
    """The outcome of ``fuzzynav.run``.

    Attributes:
        controller: "fuzzy", "bug1", "bug2-left" or "bug2-right".
        seed: the run's seed.
        success: the true position came within the goal tolerance before the time limit.
        reason: "goal"; "timeout"; "unreachable" (a Bug's verdict); or "stopped-off-goal": the
            robot believed itself at the goal for ``arrival_dwell_s`` while it was not (its
            odometry had drifted), so it stopped there.
        time_s: simulated time at the end.
        path_length_m: length of the true path.
        collisions: contacts with an obstacle (each stops the robot).
        final_error_m: distance between the believed and the true position at the end.
        goal_distance_m: true distance to the goal at the end.
        behavior_counts: cycles per behavior name (only those that ran).
        plans_xy: every plan's subgoals, in order (the fuzzy controller's RP results).
        trace: the per-cycle trace.
    """

    controller: str
    seed: int
    success: bool
    reason: str
    time_s: float
    path_length_m: float
    collisions: int
    final_error_m: float
    goal_distance_m: float
    behavior_counts: dict[str, int]
    plans_xy: tuple[NDArray[np.float64], ...]
    trace: Trace


#: Trace columns per cycle: clock, true pose (3), believed pose (3), inputs (5), subgoal (2).
_COLUMNS = 14
_NO_INPUTS = (math.nan,) * 5


@dataclass(eq=False)
class RunRecorder:
    """What every controller's loop records: one trace row per cycle, then the ``RunResult``."""

    sim: Simulator
    #: Clock when the belief last came within the goal tolerance (None: it is not there).
    believed_arrival_s: float | None = None
    rows: list[tuple[float, ...]] = field(default_factory=list)
    chosen: list[int] = field(default_factory=list)

    def record(
        self,
        behavior: str,
        subgoal_xy: tuple[float, float],
        inputs: tuple[float, float, float, float, float] = _NO_INPUTS,
    ) -> None:
        """One row after the cycle's step: ``behavior`` ran toward ``subgoal_xy``."""
        sim = self.sim
        self.chosen.append(_BEHAVIOR_INDEX[behavior])
        self.rows.append((sim.clock_s, *sim.truth, *sim.believed, *inputs, *subgoal_xy))

    def stopped_off_goal(self, goal_xy: tuple[float, float], tolerance_m: float, dwell_s: float) -> bool:
        """Whether the belief has been within ``tolerance_m`` of the goal for ``dwell_s``.

        Checked each cycle, after the true position missed the goal.
        A robot whose odometry says it has arrived stops there: the run is over, and a failure,
        rather than an idle wait for the time limit.
        """
        bx, by, _ = self.sim.believed
        if math.hypot(bx - goal_xy[0], by - goal_xy[1]) > tolerance_m:
            self.believed_arrival_s = None
            return False
        if self.believed_arrival_s is None:
            self.believed_arrival_s = self.sim.clock_s
        return self.sim.clock_s - self.believed_arrival_s >= dwell_s

    def counts(self) -> dict[str, int]:
        """Cycles per behavior, in the order each first ran."""
        return _counts(np.array(self.chosen, dtype=np.int8))

    def result(
        self,
        controller: str,
        seed: int,
        reason: str,
        goal_xy: tuple[float, float],
        plans_xy: tuple[NDArray[np.float64], ...] = (),
    ) -> RunResult:
        """The run's outcome, ended for ``reason``, with the recorded trace."""
        table = np.array(self.rows, dtype=np.float64).reshape(-1, _COLUMNS)
        behavior = np.array(self.chosen, dtype=np.int8)
        return run_result(self.sim, controller, seed, reason, goal_xy, table, behavior, plans_xy)


def _counts(behavior: NDArray[np.int8]) -> dict[str, int]:
    """Cycles per behavior index, by name, in the order each first ran."""
    values, first, counts = np.unique(behavior, return_index=True, return_counts=True)
    return {BEHAVIORS[int(values[i])]: int(counts[i]) for i in np.argsort(first)}


def run_result(
    sim: Simulator,
    controller: str,
    seed: int,
    reason: str,
    goal_xy: tuple[float, float],
    table: NDArray[np.float64],
    behavior: NDArray[np.int8],
    plans_xy: tuple[NDArray[np.float64], ...] = (),
) -> RunResult:
    """The outcome of a run that ended on ``sim`` for ``reason``, from its finished trace.

    ``table`` holds ``RunRecorder``'s rows, (n, 14): clock, true pose, believed pose, the five
    inputs, subgoal; ``behavior`` (n,) the ``BEHAVIORS`` index of each row. A loop that records
    outside Python (the Bugs' in Rust) hands them over here; ``RunRecorder.result`` does too.
    """
    table = table.reshape(-1, _COLUMNS)
    trace = Trace(
        time_s=table[:, 0].copy(),
        true_pose=table[:, 1:4].copy(),
        believed_pose=table[:, 4:7].copy(),
        behavior=np.asarray(behavior, dtype=np.int8),
        inputs=table[:, 7:12].copy(),
        subgoal_xy=table[:, 12:14].copy(),
    )
    tx, ty, _ = sim.truth
    bx, by, _ = sim.believed
    return RunResult(
        controller=controller,
        seed=seed,
        success=reason == "goal",
        reason=reason,
        time_s=sim.clock_s,
        path_length_m=sim.path_length_m,
        collisions=sim.collisions,
        final_error_m=math.hypot(tx - bx, ty - by),
        goal_distance_m=math.hypot(tx - goal_xy[0], ty - goal_xy[1]),
        behavior_counts=_counts(trace.behavior),
        plans_xy=plans_xy,
        trace=trace,
    )
