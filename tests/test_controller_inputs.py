"""The five crisp inputs of the paper's controller, on hand-made scans and hand-made worlds.

Expected values come from closed-form geometry written here, not from fuzzynav's sensor
model: a wall perpendicular to the heading, each sensor's nearest ray to it, and the disk
sweep toward the subgoal found by brute force over the travel.
"""

import math

import numpy as np
import pytest
from fuzzynav import ConfigError, Nomad200, Rng, World, controller_inputs
from fuzzynav.fuzzy import load_rulebase
from hypothesis import given, settings
from hypothesis import strategies as st

ROBOT = Nomad200()
QUIET = Nomad200(sonar_noise_m=0.0, sonar_noise_per_m=0.0, ir_noise_m=0.0)
SONAR_MAX, IR_MAX = ROBOT.sonar_max_range_m, ROBOT.ir_max_range_m
RING, BODY = ROBOT.sensor_ring_radius_m, ROBOT.body_radius_m
IN = 0.0254


def max_scan() -> tuple[np.ndarray, np.ndarray]:
    """Nothing in range on any sensor."""
    return np.full(16, SONAR_MAX), np.full(16, IR_MAX)


def cone(bearing: float, cone_rad: float, rays: int) -> np.ndarray:
    return bearing + np.linspace(-cone_rad / 2, cone_rad / 2, rays)


def returns(sonar: np.ndarray, ir: np.ndarray) -> list[tuple[float, float]]:
    """Every point a reading below its maximum puts on its cone's rays, robot frame."""
    points = []
    for ranges, max_m, cone_rad, rays in (
        (sonar, SONAR_MAX, ROBOT.sonar_cone_rad, ROBOT.sonar_rays),
        (ir, IR_MAX, ROBOT.ir_beam_rad, ROBOT.ir_rays),
    ):
        for i, r in enumerate(ranges):
            if r >= max_m:
                continue
            b = 2 * math.pi * i / len(ranges)
            for a in cone(b, cone_rad, rays):
                points.append((RING * math.cos(b) + r * math.cos(a), RING * math.sin(b) + r * math.sin(a)))
    return points


def swept_travel(points: list[tuple[float, float]], direction: float, limit: float) -> float:
    """How far the body disk slides along `direction` before a point is within its radius and
    still ahead of its centre (so closing in), by brute force in 0.1 mm steps."""
    u = np.array([math.cos(direction), math.sin(direction)])
    pts = np.array(points).reshape(-1, 2)
    for t in np.arange(0.0, limit, 1e-4):
        inside = np.hypot(*(pts - t * u).T) < BODY
        if np.any(inside & (pts @ u - t > 0)):
            return float(t)
    return limit


def wall_readings(gap_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free readings of a long wall across the heading, `gap_m` ahead of the body."""
    wall_x = BODY + gap_m

    def nearest(i: int, cone_rad: float, rays: int, max_m: float) -> float:
        b = 2 * math.pi * i / 16
        x0 = RING * math.cos(b)
        ranges = [(wall_x - x0) / math.cos(a) for a in cone(b, cone_rad, rays) if math.cos(a) > 1e-9]
        return min([max_m, *[r for r in ranges if r > 0]])

    sonar = np.array([nearest(i, ROBOT.sonar_cone_rad, ROBOT.sonar_rays, SONAR_MAX) for i in range(16)])
    ir = np.array([nearest(i, ROBOT.ir_beam_rad, ROBOT.ir_rays, IR_MAX) for i in range(16)])
    sonar = np.where(sonar >= SONAR_MAX, SONAR_MAX, np.clip(sonar, ROBOT.sonar_min_range_m, SONAR_MAX))
    return sonar, ir


def big_world() -> World:
    return World(20.0, 20.0)


def test_an_empty_world_gives_si_0_and_pa_1() -> None:
    world = big_world()
    pose = (10.0, 10.0, 0.4)
    scan = ROBOT.read(world, pose, Rng(3))
    got = controller_inputs(pose, scan.sonar_m, scan.ir_m, (12.0, 11.0), world, 30.0, 12.5)
    assert (got.pa, got.si, got.sd_rms_m, got.sd_sum_m2) == (1.0, 0.0, 0.0, 0.0)
    assert got.ds_m == pytest.approx(math.sqrt(5.0), abs=1e-15)
    assert got.tl_s == 17.5
    assert got.values == (got.pa, got.si, got.sd_rms_m, got.ds_m, got.tl_s)
    assert got.as_dict() == dict(zip(("PA", "SI", "SD", "DS", "TL"), got.values, strict=True))


def test_a_wall_0_3_m_ahead_by_hand() -> None:
    """A wall 0.3 m in front of the body: the body stops after 0.3 m, and 3 IR + 5 sonar
    readings are close (IR 0 and its neighbours; sonars 0, ±1 at their 17 in floor, ±2)."""
    sonar, ir = wall_readings(0.3)
    si = int(np.sum(ir < 15 * IN) + np.sum(sonar < 30 * IN))
    assert si == 8
    got = controller_inputs((0.0, 0.0, 0.0), sonar, ir, (2.0, 0.0), World(50, 50), 0.0, 0.0)
    assert got.si == si
    assert swept_travel(returns(sonar, ir), 0.0, 2.0) == pytest.approx(0.3, abs=2e-4)
    assert got.pa == pytest.approx(0.3 / 2.0, abs=1e-12)
    # The robot's own world with that wall, noise-free: the same inputs, and SD = 0.
    world = big_world()
    world.add_box(10.0 + BODY + 0.3, 2.0, 11.0 + BODY, 18.0)
    scan = QUIET.read(world, (10.0, 10.0, 0.0), Rng(0))
    np.testing.assert_allclose(scan.sonar_m, sonar, atol=1e-12)
    np.testing.assert_allclose(scan.ir_m, ir, atol=1e-12)
    real = controller_inputs(
        (10.0, 10.0, 0.0), scan.sonar_m, scan.ir_m, (12.0, 10.0), world, 0.0, 0.0, robot=QUIET
    )
    assert (real.si, real.sd_sum_m2) == (8.0, 0.0)
    assert real.pa == pytest.approx(0.15, abs=1e-12)


def test_the_paper_rulebase_at_a_wall_in_the_way() -> None:
    """A known wall 0.3 m ahead: replan right after a localization, not before. The same wall
    missing from the map: the readings disagree with it, so localize first."""
    sonar, ir = wall_readings(0.3)
    pose, subgoal = (25.0, 25.0, 0.0), (27.0, 25.0)
    known = World(50, 50)
    known.add_box(25.0 + BODY + 0.3, 20.0, 26.0 + BODY, 30.0)
    engine = load_rulebase("paper")

    def decide(world: World, tl_s: float) -> tuple[str, np.ndarray]:
        got = controller_inputs(pose, sonar, ir, subgoal, world, tl_s, 0.0)
        e = engine.evaluate(got.values)
        return engine.terms[e.decision], e.term_degrees

    # PA 0.15 is 0.4 very low and 0.6 low; TL 3 s is 0.3 short: RP at 0.3 < PT's 0.5.
    name, degrees = decide(known, 3.0)
    assert degrees[engine.terms.index("RP")] == pytest.approx(0.3)
    assert name == "PT"
    assert decide(known, 10.0)[0] == "RP"
    name, degrees = decide(World(50, 50), 3.0)
    assert name == "LO"
    assert degrees[engine.terms.index("LO")] == 1.0


@settings(max_examples=60, deadline=None)
@given(
    gap=st.floats(0.0, 1.5),
    bearing=st.floats(-math.pi, math.pi),
    ds=st.floats(0.05, 8.0),
)
def test_pa_is_the_swept_fraction_brute_force(gap: float, bearing: float, ds: float) -> None:
    sonar, ir = wall_readings(gap)
    got = controller_inputs(
        (0.0, 0.0, 0.0), sonar, ir, (ds * math.cos(bearing), ds * math.sin(bearing)), World(50, 50), 0, 0
    )
    seen = min(ds, SONAR_MAX)
    want = swept_travel(returns(sonar, ir), bearing, seen) / seen
    assert 0.0 <= got.pa <= 1.0
    assert got.pa == pytest.approx(want, abs=2e-4 / seen + 1e-12)


def test_pa_ignores_returns_beside_or_behind_the_way() -> None:
    sonar, ir = max_scan()
    sonar[4] = 0.5  # 90° left: beside a path straight ahead
    sonar[8] = 0.5  # behind
    got = controller_inputs((0.0, 0.0, 0.0), sonar, ir, (3.0, 0.0), World(50, 50), 0, 0)
    assert got.pa == 1.0
    # Turned toward that left return, it blocks.
    left = controller_inputs((0.0, 0.0, 0.0), sonar, ir, (0.0, 3.0), World(50, 50), 0, 0)
    assert left.pa < 0.2
    # The corridor's width is a parameter: wide enough, the side return is in the way.
    wide = controller_inputs(
        (0.0, 0.0, 0.0), sonar, ir, (3.0, 0.0), World(50, 50), 0, 0, corridor_half_width_m=1.0
    )
    assert wide.pa < 1.0


def test_pa_is_1_at_the_subgoal_and_0_with_a_return_inside_the_body() -> None:
    sonar, ir = max_scan()
    ir[0] = 0.0  # contact
    assert controller_inputs((0.0, 0.0, 0.0), sonar, ir, (0.0, 0.0), World(50, 50), 0, 0).pa == 1.0
    assert controller_inputs((0.0, 0.0, 0.0), sonar, ir, (1.0, 0.0), World(50, 50), 0, 0).pa == 0.0


def test_si_counts_strictly_below_the_thresholds() -> None:
    sonar, ir = max_scan()
    sonar[:3] = [30 * IN, np.nextafter(30 * IN, 0), 0.5]
    ir[:2] = [15 * IN, 0.2]
    got = controller_inputs((0.0, 0.0, 0.0), sonar, ir, (1.0, 0.0), World(50, 50), 0, 0)
    assert got.si == 3.0
    raised = controller_inputs(
        (0.0, 0.0, 0.0),
        sonar,
        ir,
        (1.0, 0.0),
        World(50, 50),
        0,
        0,
        si_ir_threshold_m=0.5,
        si_sonar_threshold_m=1.0,
    )
    assert raised.si == 5.0


def test_sd_is_the_sum_of_squared_differences_against_the_known_map_only() -> None:
    world = big_world()
    world.add_box(12.0, 8.0, 13.0, 12.0, known=True)
    world.add_box(7.0, 9.0, 8.0, 11.0, known=False)
    pose = (10.0, 10.0, 0.0)
    predicted = ROBOT.predict(world, pose, known_only=True)
    sonar, ir = predicted.sonar_m.copy(), predicted.ir_m.copy()
    got = controller_inputs(pose, sonar, ir, (11.0, 10.0), world, 0, 0)
    assert (got.sd_sum_m2, got.sd_rms_m) == (0.0, 0.0)
    sonar[3] += 0.4
    ir[5] = max(ir[5] - 0.3, 0.0)
    d_ir = predicted.ir_m[5] - ir[5]
    got = controller_inputs(pose, sonar, ir, (11.0, 10.0), world, 0, 0)
    assert got.sd_sum_m2 == pytest.approx(0.4**2 + d_ir**2, abs=1e-12)
    assert got.sd_rms_m == pytest.approx(math.sqrt(got.sd_sum_m2 / 32), abs=1e-15)
    # The true scan sees the unknown box behind the robot: SD rises though the map is right.
    truth = QUIET.read(world, pose, Rng(0))
    seen = controller_inputs(pose, truth.sonar_m, truth.ir_m, (11.0, 10.0), world, 0, 0, robot=QUIET)
    assert seen.sd_sum_m2 > 1.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"sonar_m": np.ones(15)}, "sonar_m"),
        ({"ir_m": np.ones(17)}, "ir_m"),
        ({"sonar_m": np.r_[np.ones(15), np.nan]}, "sonar_m[15]"),
        ({"ir_m": np.r_[-0.1, np.ones(15)]}, "ir_m[0]"),
        ({"sonar_m": np.ones((16, 1))}, "sonar_m"),
        ({"sonar_m": "abc"}, "sonar_m"),
        ({"pose": (0.0, math.nan, 0.0)}, "pose.y"),
        ({"subgoal_xy": (math.inf, 0.0)}, "subgoal_xy.x"),
        ({"subgoal_xy": (1.0,)}, "subgoal_xy"),
        ({"clock_s": math.nan}, "clock_s"),
        ({"localized_at_s": 5.0}, "localized_at_s"),
        ({"corridor_half_width_m": 0.0}, "corridor_half_width_m"),
        ({"si_ir_threshold_m": -1.0}, "si_ir_threshold_m"),
        ({"si_sonar_threshold_m": math.inf}, "si_sonar_threshold_m"),
    ],
)
def test_bad_arguments_name_their_field(kwargs: dict[str, object], field: str) -> None:
    args: dict[str, object] = {
        "pose": (1.0, 1.0, 0.0),
        "sonar_m": np.ones(16),
        "ir_m": np.ones(16),
        "subgoal_xy": (2.0, 2.0),
        "known_map": World(5, 5),
        "clock_s": 1.0,
        "localized_at_s": 0.0,
    }
    args.update(kwargs)
    with pytest.raises(ConfigError) as error:
        controller_inputs(**args)  # type: ignore[arg-type]
    assert str(error.value).startswith(f"{field} = "), str(error.value)


def test_wrong_python_types_are_type_errors() -> None:
    with pytest.raises(TypeError, match="clock_s"):
        controller_inputs((1.0, 1.0, 0.0), np.ones(16), np.ones(16), (2, 2), World(5, 5), "now", 0.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="known_map"):
        controller_inputs((1.0, 1.0, 0.0), np.ones(16), np.ones(16), (2, 2), None, 1.0, 0.0)  # type: ignore[arg-type]
