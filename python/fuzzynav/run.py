"""``fuzzynav.run``: one run of a controller on a scenario, by name."""

from __future__ import annotations

from typing import Any

from fuzzynav._fuzzynav import ConfigError, Nomad200
from fuzzynav.bug import BUG_CONTROLLERS, bug_params, run_bug
from fuzzynav.fuzzy_controller import fuzzy_params, run_fuzzy
from fuzzynav.run_result import RunResult
from fuzzynav.scenario import Scenario

__all__ = ["CONTROLLERS", "run"]

#: The controllers ``run`` knows: the fuzzy controller and the Bug baselines (``fuzzynav.bug``).
CONTROLLERS: tuple[str, ...] = ("fuzzy", *BUG_CONTROLLERS)

MOTION_KEYS = ("substep_s", "translation_noise", "rotation_noise", "rotation_noise_per_m_rad", "bias")


def run(
    scenario: Scenario,
    controller: str = "fuzzy",
    seed: int = 0,
    *,
    robot: Nomad200 | None = None,
    **params: Any,
) -> RunResult:
    """Runs ``controller`` on ``scenario`` with the run's ``seed``.

    ``params`` are the controller's parameters (for "fuzzy": ``FuzzyParams`` and
    ``NavigationParams`` fields, e.g. ``rulebase="paper-r2-oa"``, ``time_limit_s=600``,
    ``localize=False``; for the Bugs: ``BugParams`` and ``WallFollowingParams`` fields, e.g.
    ``standoff_m=0.3``, ``follow_speed_mps=0.3``) and the simulator's noise parameters
    (``translation_noise``, ``bias``, ...). The same scenario, controller, seed and parameters
    give the same result, bit for bit.

    Raises:
        ConfigError: an unknown controller or parameter.
        PlanningError: the goal cannot be reached on the known map.
    """
    if controller not in CONTROLLERS:
        raise ConfigError(f"controller = {controller!r}: expected one of {', '.join(CONTROLLERS)}")
    motion = {k: params.pop(k) for k in MOTION_KEYS if k in params}
    if controller in BUG_CONTROLLERS:
        return run_bug(scenario, controller, seed, bug_params(**params), robot=robot, motion=motion)
    return run_fuzzy(scenario, seed, fuzzy_params(**params), robot=robot, motion=motion)
