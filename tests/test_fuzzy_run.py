"""The fuzzy controller driving the robot: whole runs, judged by what the robot does."""

import itertools
import math

import numpy as np
import pytest
from fuzzynav import ConfigError, Scenario, World, run
from fuzzynav.run_result import BEHAVIORS
from hand_made_worlds import room


def test_known_worlds_reach_the_goal_without_collisions() -> None:
    results = [run(room(seed), seed=seed, time_limit_s=600.0) for seed in range(50)]
    reached = sum(r.success for r in results)
    collisions = sum(r.collisions for r in results)
    failed = [(r.seed, r.reason) for r in results if not r.success]
    assert reached >= 48, f"{reached}/50 reached the goal; failures {failed}"
    assert collisions == 0, [(r.seed, r.collisions) for r in results if r.collisions]
    for r in results:
        assert r.success == (r.reason == "goal")
        assert r.goal_distance_m <= 0.3 or not r.success
        assert sum(r.behavior_counts.values()) == len(r.trace)


def blocked_corridor() -> Scenario:
    """A wall with two doors; an unknown box closes the near door the known map plans through."""
    world = World(12.0, 8.0)
    world.add_box(5.5, 0.0, 6.5, 3.0)
    world.add_box(5.5, 4.2, 6.5, 6.0)
    world.add_box(5.5, 7.2, 6.5, 8.0)
    world.add_box(5.6, 3.0, 6.4, 4.2, known=False)
    return Scenario(world, (1.5, 3.6), (10.5, 3.6))


def crossing_y(polyline: np.ndarray, x: float = 6.0) -> float:
    """Where a polyline first crosses the vertical line at ``x``."""
    for (x0, y0), (x1, y1) in itertools.pairwise(polyline):
        if (x0 - x) * (x1 - x) <= 0 and x0 != x1:
            return float(y0 + (y1 - y0) * (x - x0) / (x1 - x0))
    raise AssertionError("no crossing")


def test_an_unknown_obstacle_on_the_path_makes_rp_replan_around_it() -> None:
    scenario = blocked_corridor()
    result = run(scenario, seed=3, time_limit_s=600.0)
    assert result.success, result.reason
    assert result.behavior_counts.get("RP", 0) >= 1
    assert len(result.plans_xy) >= 2
    # The first plan goes through the closed door (y = 3..4.2); the robot crosses at the other.
    first = np.vstack([scenario.start_xy, result.plans_xy[0]])
    assert 3.0 < crossing_y(first) < 4.2
    crossing = crossing_y(result.trace.true_pose[:, :2])
    assert 6.0 < crossing < 7.2, f"the robot crossed the wall at y = {crossing:.2f}"


def test_the_same_seed_gives_the_same_trace_bit_for_bit() -> None:
    scenario = room(5, unknown=2)
    a, b = run(scenario, seed=11), run(scenario, seed=11)
    for name in ("time_s", "true_pose", "believed_pose", "behavior", "inputs", "subgoal_xy"):
        assert np.array_equal(getattr(a.trace, name), getattr(b.trace, name), equal_nan=True), name
    assert (a.time_s, a.path_length_m, a.collisions) == (b.time_s, b.path_length_m, b.collisions)
    c = run(scenario, seed=12)
    assert not np.array_equal(a.trace.true_pose[:50], c.trace.true_pose[:50])


def test_trace_shapes_and_behavior_names() -> None:
    result = run(room(1), seed=1, time_limit_s=600.0)
    n = len(result.trace)
    assert result.trace.true_pose.shape == result.trace.believed_pose.shape == (n, 3)
    assert result.trace.inputs.shape == (n, 5)
    assert result.trace.behavior.dtype == np.int8
    assert set(np.unique(result.trace.behavior)) <= {BEHAVIORS.index(b) for b in ("PT", "RP", "LO", "OA")}
    assert np.all(np.diff(result.trace.time_s) > 0)
    assert result.trace.inputs[:, 0].min() >= 0.0
    assert result.trace.inputs[:, 0].max() <= 1.0
    assert math.isclose(result.time_s, result.trace.time_s[-1])


def test_bad_controller_and_parameters_are_named() -> None:
    scenario = room(0)
    with pytest.raises(ConfigError, match=r"^controller = 'bugz'"):
        run(scenario, "bugz")
    with pytest.raises(ConfigError, match=r"^speed = 3"):
        run(scenario, speed=3)
    with pytest.raises(ConfigError, match=r"^rulebase = 'nope'"):
        run(scenario, rulebase="nope")
    with pytest.raises(ConfigError, match=r"^goal_xy = "):
        Scenario(World(5, 5), (1, 1), (7, 1))


def serpentine() -> Scenario:
    """Six 46 m lanes of a switchback corridor, 3.7 m wide, all walls known: ~290 m to drive."""
    world = World(50.0, 24.0)
    for k, y in enumerate((4.0, 8.0, 12.0, 16.0, 20.0)):
        x0, x1 = (0.0, 47.5) if k % 2 == 0 else (2.5, 50.0)
        world.add_box(x0, y - 0.15, x1, y + 0.15)
    return Scenario(world, (1.5, 2.0), (1.5, 22.0), start_theta_rad=0.0)


def test_localization_keeps_the_belief_near_the_truth_over_300_m() -> None:
    scenario = serpentine()
    odometry = run(scenario, seed=4, localize=False, time_limit_s=1500.0)
    corrected = run(scenario, seed=4, time_limit_s=1500.0)
    # Lost by 1.5 m, the odometry-only robot wanders in OA at a lane's end after ~200 m (where it
    # wedges depends on every earlier cycle; it drove 298 m before the blocked-PT guard).
    assert odometry.path_length_m > 190.0
    assert corrected.success, corrected.reason
    assert corrected.path_length_m > 280.0
    # Pure odometry drifts: its error grows along the run.
    drift = np.hypot(*(odometry.trace.true_pose[:, :2] - odometry.trace.believed_pose[:, :2]).T)
    n = len(drift)
    assert drift[-n // 10 :].mean() > 3.0 * drift[: n // 10].mean()
    assert corrected.behavior_counts.get("LO", 0) >= 5
    assert corrected.final_error_m * 5.0 <= odometry.final_error_m, (
        corrected.final_error_m,
        odometry.final_error_m,
    )
