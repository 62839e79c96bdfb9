"""The Bug baselines (Bug1, Bug2(L), Bug2(R)) driving the robot: whole runs, judged on the truth."""

import math

import numpy as np
import pytest
from bug_reference import BugRun
from bug_worlds import box_by_the_wall, closed_room, separated_boxes, spiral, u_trap
from fuzzynav import ConfigError, Nomad200, Scenario, Simulator, World, run
from fuzzynav.bug import BugParams
from fuzzynav.run_result import BEHAVIORS
from hand_made_worlds import room

BUGS = ("bug1", "bug2-left", "bug2-right")
EXACT_MOTION = {"translation_noise": 0.0, "rotation_noise": 0.0, "rotation_noise_per_m_rad": 0.0, "bias": 0.0}
#: The standoff boundary's distance from an obstacle: body radius plus the default standoff.
RHO_M = 0.2625 + BugParams().standoff_m


def exact_robot() -> Nomad200:
    """A Nomad 200 whose sonar and infrared readings carry no noise."""
    return Nomad200(sonar_noise_m=0.0, sonar_noise_per_m=0.0, ir_noise_m=0.0)


def box_gap(box: tuple[float, float, float, float], x: float, y: float) -> float:
    """Distance from a point to an axis-aligned box."""
    return math.hypot(max(box[0] - x, x - box[2], 0.0), max(box[1] - y, y - box[3], 0.0))


@pytest.mark.parametrize("controller", BUGS)
def test_zero_noise_separated_boxes_reach_the_goal_within_lumelsky_bounds(controller: str) -> None:
    # Bug1 <= D + 1.5 sum p_i; Bug2 <= D + 1/2 sum n_i p_i with n_i = 2 for a convex obstacle the
    # M-line crosses. p_i: the perimeter of the standoff boundary of each obstacle met (its path
    # came within the standoff boundary + 0.15 m). Tolerance: 0.5 m for the stops at standoff.
    reached, excess = 0, []
    for seed in range(50):
        scenario, boxes = separated_boxes(seed)
        result = run(scenario, controller, seed, robot=exact_robot(), **EXACT_MOTION)
        assert result.collisions == 0, (seed, result.collisions)
        if not result.success:
            continue
        reached += 1
        path = result.trace.true_pose[:, :2]
        met = [b for b in boxes if min(box_gap(b, x, y) for x, y in path) < RHO_M + 0.15]
        perimeters = [2.0 * (b[2] - b[0] + b[3] - b[1]) + math.tau * RHO_M for b in met]
        factor = 1.5 if controller == "bug1" else 1.0
        bound = scenario.straight_line_m + factor * sum(perimeters)
        excess.append((result.path_length_m - bound, seed))
        assert result.path_length_m <= bound + 0.5, (seed, result.path_length_m, bound)
    assert reached == 50, f"{controller}: {reached}/50 reached the goal; worst path minus bound {max(excess)}"


@pytest.mark.parametrize("controller", BUGS)
def test_a_goal_inside_a_closed_room_is_reported_unreachable(controller: str) -> None:
    for seed in range(3):
        result = run(closed_room(), controller, seed)
        assert result.reason == "unreachable", (seed, result.reason)
        assert not result.success
        assert result.time_s < 200.0, result.time_s
        assert result.collisions == 0


@pytest.mark.parametrize("controller", BUGS)
def test_the_u_trap_is_escaped(controller: str) -> None:
    result = run(u_trap(), controller, 1, robot=exact_robot(), **EXACT_MOTION)
    assert result.success, result.reason
    assert result.collisions == 0


def test_bug2_left_and_right_go_around_the_u_trap_on_different_sides() -> None:
    # The U spans y = 3..7 across the M-line y = 5: left (turn left at the hit, the obstacle on
    # the right hand) passes above it, right passes below.
    for seed in range(3):
        left = run(u_trap(), "bug2-left", seed)
        right = run(u_trap(), "bug2-right", seed)
        assert left.success, left.reason
        assert right.success, right.reason
        assert left.trace.true_pose[:, 1].max() > 7.0
        assert left.trace.true_pose[:, 1].min() > 4.5
        assert right.trace.true_pose[:, 1].min() < 3.0
        assert right.trace.true_pose[:, 1].max() < 5.5


@pytest.mark.parametrize("controller", BUGS)
def test_the_spiral_is_escaped(controller: str) -> None:
    result = run(spiral(), controller, 2, robot=exact_robot(), **EXACT_MOTION)
    assert result.success, result.reason
    assert result.collisions == 0


def test_bug2_left_and_right_leave_the_spiral_on_different_sides() -> None:
    # The spiral's way out is at its lower left; the M-line is y = 6. Left climbs over the top
    # (y > 10), right runs along the bottom (y < 1.5) and never goes above the M-line by much.
    left = run(spiral(), "bug2-left", 2, robot=exact_robot(), **EXACT_MOTION)
    right = run(spiral(), "bug2-right", 2, robot=exact_robot(), **EXACT_MOTION)
    assert left.trace.true_pose[:, 1].max() > 10.0
    assert right.trace.true_pose[:, 1].min() < 1.5
    assert right.trace.true_pose[:, 1].max() < 6.5


@pytest.mark.parametrize("controller", BUGS)
@pytest.mark.parametrize("gap_m", [0.4, 0.8])
def test_a_gap_narrower_than_twice_the_standoff_is_closed_both_ways_round(
    controller: str, gap_m: float
) -> None:
    # Followed one way the gap is a concave corner; the other way the follower must not slip
    # through it, or the boundary loop would not pass through H again. All three still arrive
    # (Bug2(R) goes round the whole arena, ~45 m of odometry: with the default noise 9 of 10
    # seeds arrive, seed 0 stops 0.5 m short, believing it is at the goal).
    result = run(box_by_the_wall(gap_m), controller, 3, robot=exact_robot(), **EXACT_MOTION)
    assert result.success, result.reason
    assert result.collisions == 0


def test_the_follower_does_not_stall_between_two_corners_across_a_closed_gap() -> None:
    # Hand-made room 39: a thin box's top corner and the next box's corner 0.85 m apart, the
    # robot between them about equally far from both; the wall estimate jumped from one to the
    # other and the follower turned left, right, left... in place to the time limit.
    result = run(room(39), "bug1", 39, robot=exact_robot(), **EXACT_MOTION)
    assert result.success, result.reason
    assert result.collisions == 0


def test_bug1_goes_on_round_once_going_back_has_missed_l() -> None:
    # Hand-made room 9: the boundary Bug1 circles (boxes and the arena wall, joined at gaps near
    # the closing width) is another loop the other way round, so the way back to L missed it;
    # Bug1 left from where it was, hit the same boundary and went back again to the time limit.
    result = run(room(9), "bug1", 9, robot=exact_robot(), **EXACT_MOTION)
    assert result.success, result.reason
    assert result.collisions == 0


@pytest.mark.parametrize("controller", BUGS)
def test_without_noise_every_hand_made_room_is_solved(controller: str) -> None:
    # What fails with the default noise is then drift, not the algorithms' logic.
    results = [run(room(seed), controller, seed, robot=exact_robot(), **EXACT_MOTION) for seed in range(50)]
    assert [(r.seed, r.reason) for r in results if not r.success] == []
    assert sum(r.collisions for r in results) == 0


def goings_to_l(seed: int, noisy: bool = False) -> list[tuple[bool, bool]]:
    """Bug1 in hand-made room ``seed`` (without noise unless ``noisy``): (back the other way,
    met L) for each time it went to L; missing L is getting past L's boundary length plus the
    slack without it."""
    scenario = room(seed)
    if noisy:
        sim = Simulator(scenario.world, scenario.start_pose, seed=seed)
    else:
        sim = Simulator(scenario.world, scenario.start_pose, seed=seed, robot=exact_robot(), **EXACT_MOTION)
    bug = BugRun("bug1", +1, sim, scenario.goal_xy, BugParams())
    out = []
    while sim.clock_s < 600.0 and bug.verdict is None:
        if math.dist(sim.truth[:2], scenario.goal_xy) <= 0.3:
            break
        before, back, target_m = bug.state, bug.going_back, bug.target_boundary_m
        command = bug.cycle()
        if before == "GO_TO_LEAVE_POINT" and bug.state != before:
            met = bug.state == "MOVE_TO_GOAL" and bug.boundary_m < target_m + BugParams().leave_slack_m
            out.append((back, met or bug.verdict is not None))
        sim.step(command.v_mps, command.omega_radps, 0.25)
    return out


@pytest.mark.parametrize("seed", [21, 24, 27, 31, 36, 49])
def test_bug1_going_back_to_l_meets_it(seed: int) -> None:
    # Going back the other way round, Bug1 first turns in place to the reverse heading, the wall
    # on its new side; left to the follower it arced a circle off the boundary (room 24: 1.1 m
    # of length that was no boundary) and L was missed; turning until any wall showed on the
    # new side, it took the boxes across a 1.1 m gap for the wall in room 21. Leaving where the
    # boundary comes as near the goal as L did (near L's length) also counts as at L.
    goings = goings_to_l(seed)
    assert any(back for back, _ in goings), goings
    assert all(met for _, met in goings), goings


def test_with_the_default_noise_bug1_mostly_meets_l() -> None:
    # Drift moves the belief off L's recorded spot by the time Bug1 comes back to L's boundary
    # length; it then went on 1 m past L and left from there (9 of 61 goings to L on these
    # rooms, 3 of 56 now). Near L's length and as near the goal as L was, it is at L for Bug1's
    # purpose.
    goings = [g for seed in range(NOISY_WORLDS) for g in goings_to_l(seed, noisy=True)]
    missed = sum(not met for _, met in goings)
    assert missed <= 4, (missed, len(goings))


#: Noisy runs per world family: the issue asks for the rate "on most worlds"; 50 runs of each
#: Bug on each family take about 20 s.
NOISY_WORLDS = 50


def closes_the_gap(gap_m: float, wall_m: float) -> bool:
    """Whether the follower, along a wall at ``wall_m`` from its centre, stops for a box ``gap_m``
    off the wall on its free side (it turns in place away from the wall: a closed gap)."""
    world = World(12.0, 8.0)
    world.add_box(1.0, 1.0, 11.0, 3.0)  # the followed wall: y = 3, on the robot's right
    world.add_box(6.0, 3.0 + gap_m, 8.0, 5.0)  # across the gap, on the left
    for i in range(30):
        x = 4.5 + 0.05 * i
        if x > 6.0 - 0.27 and gap_m - wall_m < 0.27:
            break  # the body would overlap the box
        sim = Simulator(world, (x, 3.0 + wall_m, 0.0), seed=0, robot=exact_robot())
        bug = BugRun("bug1", +1, sim, (11.5, 7.0), BugParams())
        bug._start_boundary(sim.believed[:2])  # following, the obstacle on the right
        if bug.cycle().v_mps == 0.0:
            return True
    return False


@pytest.mark.parametrize("wall_m", [0.40, 0.4625, 0.55, 0.65])
def test_the_follower_decides_a_gap_by_its_width_not_by_its_own_distance_from_the_wall(wall_m: float) -> None:
    # The follower's distance from the wall swings between laps (0.40-0.76 m round a 2 m box).
    # A gap closed at one distance and open at another made laps round the same obstacles take
    # different boundaries: with a fixed strip beside the robot, 0.85 m was open at 0.40 m from
    # the wall and 1.0 m closed at 0.65 m. The closing width is 2 x 0.4625 - 0.05 = 0.875 m.
    assert closes_the_gap(0.85, wall_m)
    assert not closes_the_gap(1.0, wall_m)


@pytest.mark.parametrize(("controller", "floor"), [("bug1", 46), ("bug2-left", 50), ("bug2-right", 50)])
def test_with_the_default_noise_most_worlds_are_solved(controller: str, floor: int) -> None:
    results = [run(separated_boxes(seed)[0], controller, seed) for seed in range(NOISY_WORLDS)]
    reached = sum(r.success for r in results)
    failed = [(r.seed, r.reason) for r in results if not r.success]
    assert reached >= floor, (
        f"{controller}: {reached}/{NOISY_WORLDS} reached the goal (default noise); {failed}"
    )
    assert sum(r.collisions for r in results) == 0


@pytest.mark.parametrize(
    ("controller", "floor", "verdicts"), [("bug1", 47, 1), ("bug2-left", 47, 0), ("bug2-right", 47, 0)]
)
def test_the_hand_made_rooms_are_mostly_solved_with_few_false_verdicts(
    controller: str, floor: int, verdicts: int
) -> None:
    # The fuzzy tests' rooms (overlapping boxes, boxes near walls, gaps near the closing width):
    # the goal is reachable in every one, so each "unreachable" is a false verdict. Bug2 used to
    # give three (a neighbouring box within the old leave clearance; two loops without H).
    # Bug2(L) reached 48 before runs stopped at a believed arrival: room 9 got within 0.3 m of
    # the goal only by dithering 300 s around where its odometry put the goal.
    results = [run(room(seed), controller, seed) for seed in range(NOISY_WORLDS)]
    reached = sum(r.success for r in results)
    failed = [(r.seed, r.reason) for r in results if not r.success]
    assert reached >= floor, f"{controller}: {reached}/{NOISY_WORLDS} rooms reached (default noise); {failed}"
    assert sum(r.reason == "unreachable" for r in results) <= verdicts, failed
    assert sum(r.collisions for r in results) == 0


@pytest.mark.parametrize("controller", BUGS)
def test_the_same_seed_gives_the_same_trace_bit_for_bit(controller: str) -> None:
    scenario = separated_boxes(3)[0]
    a, b = run(scenario, controller, 7), run(scenario, controller, 7)
    for name in ("time_s", "true_pose", "believed_pose", "behavior", "inputs", "subgoal_xy"):
        assert np.array_equal(getattr(a.trace, name), getattr(b.trace, name), equal_nan=True), name
    assert (a.reason, a.time_s, a.path_length_m) == (b.reason, b.time_s, b.path_length_m)


def test_result_and_trace_look_like_the_fuzzy_controllers() -> None:
    result = run(separated_boxes(1)[0], "bug1", 1, time_limit_s=600.0)
    n = len(result.trace)
    assert result.controller == "bug1"
    assert result.trace.true_pose.shape == result.trace.believed_pose.shape == (n, 3)
    assert result.trace.inputs.shape == (n, 5)
    assert np.isnan(result.trace.inputs).all()
    assert result.trace.behavior.dtype == np.int8
    names = {BEHAVIORS[i] for i in np.unique(result.trace.behavior)}
    assert names <= {"MOVE_TO_GOAL", "FOLLOW_BOUNDARY", "GO_TO_LEAVE_POINT"}
    assert sum(result.behavior_counts.values()) == n
    assert result.success == (result.reason == "goal")
    assert result.plans_xy == ()


def test_a_short_time_limit_times_out() -> None:
    result = run(separated_boxes(1)[0], "bug2-left", 1, time_limit_s=5.0)
    assert result.reason == "timeout"
    assert not result.success
    assert 5.0 <= result.time_s < 5.5


def test_unknown_parameters_are_named() -> None:
    with pytest.raises(ConfigError, match="rulebase"):
        run(separated_boxes(0)[0], "bug1", rulebase="paper")
    with pytest.raises(ConfigError, match="bug3"):
        run(separated_boxes(0)[0], "bug3")
    # Wall follower parameters pass through flat.
    result = run(separated_boxes(0)[0], "bug2-right", 0, follow_speed_mps=0.2, standoff_m=0.35)
    assert result.success, result.reason


@pytest.mark.parametrize("controller", ["bug2-left", "fuzzy"])
def test_a_robot_that_believes_it_arrived_stops_there(controller: str) -> None:
    # A 10 % odometry bias over 12 m of open floor: the belief reaches the goal while the truth
    # is about a metre off; after arrival_dwell_s of that the run ends instead of idling.
    world = World(14.0, 10.0)
    scenario = Scenario(world, (1.0, 5.0), (13.0, 5.0))
    extra = {"localize": False} if controller == "fuzzy" else {}
    result = run(scenario, controller, 3, bias=0.1, arrival_dwell_s=15.0, **extra)  # type: ignore[arg-type]
    assert result.reason == "stopped-off-goal"
    assert not result.success
    assert result.goal_distance_m > 0.3
    believed = result.trace.believed_pose[-1, :2]
    assert np.hypot(*(believed - scenario.goal_xy)) <= 0.3
    near = np.hypot(*(result.trace.believed_pose[:, :2] - scenario.goal_xy).T) <= 0.3
    first = int(np.argmax(near))
    assert near[first:].all()
    assert result.time_s - result.trace.time_s[first] == pytest.approx(15.0, abs=0.3)
    assert result.time_s < 200.0
