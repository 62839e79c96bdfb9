"""fuzzynav: fuzzy behavior arbitration for mobile robots.

A Nomad 200 class robot in a partially known 2-D world: exact geometry and fast ray casting,
occupancy grids in the ROS map_server format, and the robot's sonar, infrared and bumper
sensors, all in a Rust core (``fuzzynav._fuzzynav``) driven from this thin Python layer.
"""

from fuzzynav._fuzzynav import (
    ConfigError,
    Contact,
    ControllerInputs,
    FuzzyNavError,
    GridMap,
    Localization,
    Localizer,
    MapError,
    Nomad200,
    Obstacle,
    Plan,
    PlanningError,
    PolarHistogram,
    Rng,
    Scan,
    Simulator,
    Steering,
    Vfh,
    World,
    __version__,
    controller_inputs,
    nf1,
    plan,
    plan_from_first,
)
from fuzzynav.run import run
from fuzzynav.run_result import RunResult, Trace
from fuzzynav.scenario import Scenario

__all__ = [
    "ConfigError",
    "Contact",
    "ControllerInputs",
    "FuzzyNavError",
    "GridMap",
    "Localization",
    "Localizer",
    "MapError",
    "Nomad200",
    "Obstacle",
    "Plan",
    "PlanningError",
    "PolarHistogram",
    "Rng",
    "RunResult",
    "Scan",
    "Scenario",
    "Simulator",
    "Steering",
    "Trace",
    "Vfh",
    "World",
    "__version__",
    "controller_inputs",
    "nf1",
    "plan",
    "plan_from_first",
    "run",
]
