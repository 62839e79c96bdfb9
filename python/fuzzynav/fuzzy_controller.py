"""The paper's fuzzy behavior arbitration (its Section III), one control cycle at a time.

Each cycle:

1. read the sensors (the scan the last step returned) and update the VFH certainty grid;
2. move on past reached subgoals;
3. compute the five inputs PA, SI, SD, DS, TL (``fuzzynav.controller_inputs``);
4. evaluate the rulebase: the behavior with the highest degree runs (PT's fixed 0.5 is a
   rule of the file; ties go to the earliest output term);
5. run that one behavior and send its command to the robot.

Two guards sit outside the rules, both documented in ``docs/decisions.md``: LO and RP cannot
run again within ``lo_refractory_s`` / ``rp_refractory_s`` of their last run (a large SD caused
by unknown obstacles does not go away by localizing, nor a low PA by replanning into the same
opening, and the rules would otherwise repeat them forever), and PT and OA drive no faster
than lets the robot stop short of what the sensors see along its heading.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field
from os import PathLike
from typing import Any

import numpy as np

from fuzzynav._fuzzynav import ConfigError, Localizer, Nomad200, Simulator, Vfh, controller_inputs, plan
from fuzzynav.behaviors import (
    Behavior,
    Localization,
    NavigationParams,
    NavigationState,
    ObstacleAvoidance,
    PathTracking,
    Replanning,
)
from fuzzynav.flat_params import flat_params
from fuzzynav.fuzzy import load_rulebase
from fuzzynav.run_result import RunRecorder, RunResult
from fuzzynav.scenario import Scenario

__all__ = ["FuzzyParams", "run_fuzzy"]

INPUT_ORDER = ("PA", "SI", "SD", "DS", "TL")


@dataclass(frozen=True)
class FuzzyParams:
    """The fuzzy controller's run parameters beyond the behaviors' (``NavigationParams``).

    Attributes:
        rulebase: a shipped rulebase name (``fuzzynav.fuzzy.RULEBASES``) or an FLL path.
        time_limit_s: the run fails when the clock passes this (SPEC §11).
        arrival_dwell_s: the run stops ("stopped-off-goal") when the belief has been within the
            goal tolerance this long without the truth getting there. At its believed goal the
            controller goes on deciding and LO corrects the belief, which in the tests' rooms
            took up to 126 s; the default, 300 s, leaves LO more than twice that.
        localize: whether LO can correct the belief (off: pure odometry, for comparison).
        lo_refractory_s: LO is not chosen again sooner than this after a localization.
        rp_refractory_s: RP is not chosen again sooner than this after a replanning.
        pt_blocked_s: when the rules choose PT while its way ahead has been blocked (within the
            stopping margin) this long, OA runs instead.
        navigation: the behaviors' parameters.
    """

    rulebase: str | PathLike[str] = "paper"
    time_limit_s: float = 1500.0
    arrival_dwell_s: float = 300.0
    localize: bool = True
    lo_refractory_s: float = 10.0
    rp_refractory_s: float = 2.0
    pt_blocked_s: float = 2.0
    navigation: NavigationParams = field(default_factory=NavigationParams)


def _decide(degrees: np.ndarray, terms: tuple[str, ...], masked: frozenset[str]) -> str:
    """The highest-degree behavior, ties to the earliest, among those not ``masked``."""
    allowed = [i for i, t in enumerate(terms) if t not in masked] or [0]
    return terms[max(allowed, key=lambda i: (degrees[i], -i))]


def run_fuzzy(
    scenario: Scenario,
    seed: int = 0,
    params: FuzzyParams | None = None,
    *,
    robot: Nomad200 | None = None,
    motion: dict[str, Any] | None = None,
) -> RunResult:
    """One run of the fuzzy controller on ``scenario`` with the run's ``seed``.

    ``motion`` holds the simulator's noise parameters (``fuzzynav.Simulator``'s keywords).

    Raises:
        PlanningError: no path from the start to the goal on the known map.
    """
    p = params or FuzzyParams()
    nav_p = p.navigation
    engine = load_rulebase(p.rulebase)
    terms = engine.terms
    by_values = engine.inputs == INPUT_ORDER
    sim = Simulator(scenario.world, scenario.start_pose, seed=seed, robot=robot, **(motion or {}))
    body = sim.robot
    first = plan(scenario.known_grid, scenario.start_xy, scenario.goal_xy, body.body_radius_m, nav_p.margin_m)
    nav = NavigationState(
        sim=sim,
        robot=body,
        known_grid=scenario.known_grid,
        goal_xy=scenario.goal_xy,
        params=nav_p,
        vfh=Vfh(scenario.known_grid, robot=body),
        localizer=_localizer(scenario, body) if p.localize else None,
        subgoals_xy=np.array(first.subgoals_xy),
    )
    nav.plans_xy.append(nav.subgoals_xy)
    behaviors: dict[str, Behavior] = {
        "PT": PathTracking(),
        "OA": ObstacleAvoidance(),
        "RP": Replanning(),
        "LO": Localization(),
    }
    unknown = [t for t in terms if t not in behaviors]
    if unknown:
        raise ConfigError(f"rulebase = {str(p.rulebase)!r}: no behavior named {', '.join(unknown)}")

    recorder = RunRecorder(sim)
    gx, gy = scenario.goal_xy
    reason = "timeout"
    blocked_since_s: float | None = None
    dwell_s = p.arrival_dwell_s
    stop_at_belief = dwell_s < math.inf
    while True:
        tx, ty, _ = sim.truth
        if math.hypot(tx - gx, ty - gy) <= nav_p.goal_tolerance_m:
            reason = "goal"
            break
        clock_s = sim.clock_s
        if clock_s >= p.time_limit_s:
            break
        if stop_at_belief and recorder.stopped_off_goal(scenario.goal_xy, nav_p.goal_tolerance_m, dwell_s):
            reason = "stopped-off-goal"
            break
        # 1. Sensors: the scan of the last step, into the VFH grid.
        scan = sim.scan
        sonar_m, ir_m = scan.sonar_m, scan.ir_m
        believed = sim.believed
        nav.vfh.update(believed, sonar_m, ir_m)
        # 2-3. The subgoal and the five inputs.
        nav.advance_subgoal()
        subgoal = nav.subgoal_xy
        inputs = controller_inputs(
            believed,
            sonar_m,
            ir_m,
            subgoal,
            scenario.world,
            clock_s,
            nav.localized_at_s,
            robot=body,
        )
        clear_ahead_m = nav.clear_ahead_m = inputs.clear_ahead_m
        values = inputs.values
        # 4. The rules decide, LO and RP masked within their refractory times.
        x = values if by_values else {k: v for k, v in inputs.as_dict().items() if k in engine.inputs}
        evaluation = engine.evaluate(x)
        name = terms[evaluation.decision]
        if name == "LO" or name == "RP":
            masked = set()
            if inputs.tl_s < p.lo_refractory_s:
                masked.add("LO")
            if clock_s - nav.replanned_at_s < p.rp_refractory_s:
                masked.add("RP")
            if name in masked:
                name = _decide(evaluation.term_degrees, terms, frozenset(masked))
        if name == "PT" and clear_ahead_m <= nav_p.stop_margin_m and not sim.in_contact:
            # PT cannot advance: its way ahead is blocked within the stopping margin. PA's
            # sweep is 3 cm narrower than this guard's, so at a grazing corner PA can read
            # "free" while PT stands still forever; after pt_blocked_s of that, OA steers.
            blocked_since_s = clock_s if blocked_since_s is None else blocked_since_s
            if clock_s - blocked_since_s >= p.pt_blocked_s:
                name = "OA"
        elif name == "PT":
            blocked_since_s = None
        # 5. The one behavior runs; its command goes to the robot.
        command = behaviors[name].act(nav)
        sim.step(command.v_mps, command.omega_radps, command.dt_s or nav_p.cycle_s)
        if name == "LO":
            Localization.finish(nav)
        recorder.record(name, subgoal, values)
    return recorder.result("fuzzy", seed, reason, scenario.goal_xy, tuple(nav.plans_xy))


#: The robot's parameters (pyo3 getters), which a localizer depends on with the grid.
_ROBOT_FIELDS: tuple[str, ...] = tuple(
    name for name in dir(Nomad200) if type(getattr(Nomad200, name)).__name__ == "getset_descriptor"
)
#: Localizers by (known grid, robot), the newest last: building one (distance transform,
#: the grid as boxes) costs about 8 ms, and a sweep's worker meets each world's known grid at
#: every ratio. A localizer is immutable, so sharing one changes nothing.
_LOCALIZERS: OrderedDict[tuple[object, ...], Localizer] = OrderedDict()
_LOCALIZER_CACHE_SIZE = 4


def _localizer(scenario: Scenario, robot: Nomad200) -> Localizer:
    """The scenario's localizer, matching scans to its known grid."""
    grid = scenario.known_grid
    key = (
        grid.occupancy.tobytes(),
        grid.occupancy.shape,
        grid.cell_m,
        grid.origin,
        tuple(getattr(robot, name) for name in _ROBOT_FIELDS),
    )
    localizer = _LOCALIZERS.get(key)
    if localizer is None:
        localizer = _LOCALIZERS[key] = Localizer(grid, robot=robot)
        if len(_LOCALIZERS) > _LOCALIZER_CACHE_SIZE:
            _LOCALIZERS.popitem(last=False)
    else:
        _LOCALIZERS.move_to_end(key)
    return localizer


def fuzzy_params(**params: Any) -> FuzzyParams:
    """``FuzzyParams`` from flat keywords: its own fields and ``NavigationParams``' fields.

    Raises:
        ConfigError: an unknown keyword.
    """
    return flat_params(FuzzyParams, "navigation", NavigationParams, "the fuzzy controller", params)
