"""The Bug baselines' Rust loop (``fuzzynav.bug.run_bug``) against the Python reference
(``tests/bug_reference.py``): whole runs, every trace array equal bit for bit."""

import dataclasses
import math
import re
from typing import Any

import numpy as np
import pytest
from bug_reference import BugRun, run_bug_reference
from fuzzynav import ConfigError, Nomad200, Simulator, World
from fuzzynav._fuzzynav import run_bug_loop
from fuzzynav.bug import BugParams, run_bug
from fuzzynav.run_result import RunResult
from fuzzynav.scenario import Scenario
from fuzzynav.scenarios import generate
from hand_made_worlds import room

BUGS = ("bug1", "bug2-left", "bug2-right")
EXACT_MOTION = {"translation_noise": 0.0, "rotation_noise": 0.0, "rotation_noise_per_m_rad": 0.0, "bias": 0.0}
TRACE_FIELDS = ("time_s", "true_pose", "believed_pose", "behavior", "inputs", "subgoal_xy")


def exact_robot() -> Nomad200:
    """A Nomad 200 whose sonar and infrared readings carry no noise."""
    return Nomad200(sonar_noise_m=0.0, sonar_noise_per_m=0.0, ir_noise_m=0.0)


def assert_same_run(rust: RunResult, python: RunResult) -> None:
    """Every field and every trace array the same, to the last bit (NaN where NaN)."""
    for name in TRACE_FIELDS:
        a, b = getattr(rust.trace, name), getattr(python.trace, name)
        assert a.dtype == b.dtype, name
        assert a.shape == b.shape, (name, a.shape, b.shape)
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), name
    for f in dataclasses.fields(RunResult):
        if f.name != "trace":
            assert getattr(rust, f.name) == getattr(python, f.name), f.name


def both(
    scenario: Scenario, controller: str, seed: int, params: BugParams, exact: bool = False
) -> tuple[RunResult, RunResult]:
    """The run in Rust and in the reference, with the default noise or none."""
    robot, motion = (exact_robot(), EXACT_MOTION) if exact else (None, None)
    rust = run_bug(scenario, controller, seed, params, robot=robot, motion=motion)
    python = run_bug_reference(scenario, controller, seed, params, robot=robot, motion=motion)
    return rust, python


@pytest.mark.parametrize("controller", BUGS)
@pytest.mark.parametrize("exact", [False, True])
def test_the_hand_made_rooms_run_the_same_as_the_reference(controller: str, exact: bool) -> None:
    # Rooms 9, 21, 24 and 39 exercise the turning round, the missed L and the dither breaking.
    reasons = set()
    for seed in (0, 1, 9, 21, 24, 39):
        rust, python = both(room(seed), controller, seed, BugParams(time_limit_s=400.0), exact)
        assert_same_run(rust, python)
        reasons.add(rust.reason)
    assert "goal" in reasons


@pytest.mark.parametrize("controller", BUGS)
@pytest.mark.parametrize("ratio", [0.0, 1.4])
def test_generated_sweep_worlds_run_the_same_as_the_reference(controller: str, ratio: float) -> None:
    for seed in (0, 1):
        rust, python = both(generate(seed, ratio), controller, seed, BugParams(time_limit_s=250.0))
        assert_same_run(rust, python)


def test_the_reasons_other_than_the_goal_match_too() -> None:
    # A short time limit, and a believed arrival that is not the goal (10 % odometry bias).
    rust, python = both(room(3), "bug1", 3, BugParams(time_limit_s=20.0))
    assert rust.reason == "timeout"
    assert_same_run(rust, python)
    scenario = Scenario(World(14.0, 10.0), (1.0, 5.0), (13.0, 5.0))
    params = BugParams(arrival_dwell_s=15.0)
    rust = run_bug(scenario, "bug2-left", 3, params, motion={"bias": 0.1})
    python = run_bug_reference(scenario, "bug2-left", 3, params, motion={"bias": 0.1})
    assert rust.reason == "stopped-off-goal"
    assert_same_run(rust, python)


def test_the_simulator_is_left_where_the_run_ended() -> None:
    scenario = room(2)
    params = BugParams(time_limit_s=30.0)
    sim = Simulator(scenario.world, scenario.start_pose, seed=2)
    reason, rows, behavior = run_bug_loop(sim, scenario.goal_xy, "bug2", -1, params)
    assert reason == "timeout"
    assert rows.shape == (len(behavior), 14)
    assert behavior.dtype == np.int8
    assert rows[-1, 0] == sim.clock_s
    assert tuple(rows[-1, 1:4]) == sim.truth
    assert tuple(rows[-1, 4:7]) == sim.believed
    assert np.isnan(rows[:, 7:12]).all()
    # The reference, stepped as many cycles, leaves its simulator with the same scan.
    other = Simulator(scenario.world, scenario.start_pose, seed=2)
    bug = BugRun("bug2", -1, other, scenario.goal_xy, params)
    for _ in range(len(behavior)):
        command = bug.cycle()
        other.step(command.v_mps, command.omega_radps, params.cycle_s)
    assert np.array_equal(sim.scan.ir_m, other.scan.ir_m)
    assert np.array_equal(sim.scan.sonar_m, other.scan.sonar_m)
    assert (sim.clock_s, sim.path_length_m, sim.collisions) == (
        other.clock_s,
        other.path_length_m,
        other.collisions,
    )


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"cycle_s": 0.0}, "cycle_s = 0.0: must be finite and > 0"),
        ({"time_limit_s": math.nan}, "time_limit_s = NaN: must be finite and >= 0"),
        ({"heading_gain": math.inf}, "heading_gain = inf: must be finite"),
        ({"loop_heading_rad": -1.0}, "loop_heading_rad = -1.0: must be finite and > 0"),
    ],
)
def test_bad_parameters_are_named(change: dict[str, Any], message: str) -> None:
    with pytest.raises(ConfigError, match=f"^{re.escape(message)}$"):
        run_bug(room(0), "bug1", 0, dataclasses.replace(BugParams(), **change))


def test_bad_arguments_of_the_loop_are_named() -> None:
    scenario = room(0)
    sim = Simulator(scenario.world, scenario.start_pose, seed=0)
    with pytest.raises(ConfigError, match=r'^algorithm = "bug3"'):
        run_bug_loop(sim, scenario.goal_xy, "bug3", 1, BugParams())
    with pytest.raises(ConfigError, match=r"^local_direction = 0: must be"):
        run_bug_loop(sim, scenario.goal_xy, "bug1", 0, BugParams())
    with pytest.raises(ConfigError, match="goal_xy"):
        run_bug_loop(sim, (math.nan, 1.0), "bug1", 1, BugParams())
    with pytest.raises(AttributeError):
        run_bug_loop(sim, scenario.goal_xy, "bug1", 1, object())  # type: ignore[arg-type]
    assert sim.clock_s == 0.0
