"""Simulator: SPEC §3-§4 behaviour against expectations worked out here, not read back from the core.

Limits and the noise-free motion are checked against closed forms; contact against the world's
own overlap query at every step; odometry drift statistically against the SPEC's noise model
(2 % of the distance, 1 % of the turn + 0.5°/m, a per-run bias uniform in ±1 %) over long runs
and many seeds; determinism bit for bit; every bad argument against the field it must name.
"""

import math
import re
from collections.abc import Callable

import numpy as np
import pytest
from fuzzynav import ConfigError, Nomad200, Scan, Simulator, World
from hypothesis import given, settings
from hypothesis import strategies as st

R = 0.2625  # SPEC §3 body radius
V_MAX, A_MAX = 0.5, 0.5  # m/s, m/s²
W_MAX, B_MAX = math.radians(60.0), math.radians(120.0)  # rad/s, rad/s²
H = 0.05  # default sub-step


def wrap_pi(a: float) -> float:
    """``a`` in (-pi, pi]."""
    r = a % math.tau
    return r - math.tau if r > math.pi else r


def open_field(width_m: float = 20.0, height_m: float = 20.0) -> World:
    return World(width_m, height_m)


def wall_world() -> World:
    """A 10 m x 10 m room with a wall across it at x in [5, 6]."""
    world = World(10.0, 10.0)
    world.add_box(5.0, 0.0, 6.0, 10.0)
    return world


# --- speed and acceleration limits ----------------------------------------------------------------


def ramp(target: float, limit: float, accel: float, t: float) -> float:
    """Velocity after ``t`` s from rest toward ``target``: min(a t, |clamped target|), signed."""
    goal = max(-limit, min(limit, target))
    return math.copysign(min(accel * t, abs(goal)), goal)


@settings(max_examples=60, deadline=None)
@given(
    v=st.floats(-1e6, 1e6),
    w=st.floats(-1e6, 1e6),
    t=st.floats(0.05, 4.0),
)
def test_velocities_ramp_at_the_acceleration_limits_and_saturate(v: float, w: float, t: float) -> None:
    sim = Simulator(open_field(200.0, 200.0), (100.0, 100.0, 0.0), seed=1)
    sim.step(v, w, t)
    got_v, got_w = sim.velocity
    # One call of t s is ceil(t / 0.05) equal sub-steps of t / n: the ramp lands exactly on a t.
    assert got_v == pytest.approx(ramp(v, V_MAX, A_MAX, t), abs=1e-12)
    assert got_w == pytest.approx(ramp(w, W_MAX, B_MAX, t), abs=1e-12)
    assert sim.clock_s == pytest.approx(t, abs=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_huge_commands_ramp_cycle_by_cycle_to_the_limits(sign: float) -> None:
    sim = Simulator(open_field(200.0, 200.0), (100.0, 100.0, 0.0), seed=2)
    for k in range(1, 13):
        sim.step(sign * 1e9, sign * 1e9)
        v, w = sim.velocity
        t = 0.25 * k
        assert v == pytest.approx(sign * min(A_MAX * t, V_MAX), abs=1e-12), k
        assert w == pytest.approx(sign * min(B_MAX * t, W_MAX), abs=1e-12), k
    # Braking is limited too: from full speed, a 0 command takes v / a seconds to stop.
    sim.step(0.0, 0.0, 0.5)
    assert sim.velocity[0] == pytest.approx(sign * (V_MAX - A_MAX * 0.5), abs=1e-12)
    assert sim.velocity[1] == pytest.approx(0.0, abs=1e-12)


def test_a_command_within_the_limits_is_reached_exactly() -> None:
    sim = Simulator(open_field(200.0, 200.0), (100.0, 100.0, 0.0), seed=3)
    sim.step(0.3, -0.4, 2.0)
    assert sim.velocity == pytest.approx((0.3, -0.4), abs=1e-15)


def test_the_papers_faster_robot_has_its_own_limit() -> None:
    fast = Nomad200(max_speed_mps=1.2192, max_accel_mps2=1.0)
    sim = Simulator(open_field(200.0, 200.0), (100.0, 100.0, 0.0), seed=4, robot=fast)
    sim.step(5.0, 0.0, 3.0)
    assert sim.velocity[0] == pytest.approx(1.2192, abs=1e-12)
    assert sim.robot.max_speed_mps == 1.2192


# --- noise-free motion: closed forms ----------------------------------------------------------------


def quiet_sim(start: tuple[float, float, float], world: World | None = None) -> Simulator:
    return Simulator(
        world or open_field(40.0, 40.0),
        start,
        seed=5,
        translation_noise=0.0,
        rotation_noise=0.0,
        rotation_noise_per_m_rad=0.0,
        bias=0.0,
    )


def test_noise_free_straight_line_is_the_ramp_plus_v_t() -> None:
    sim = quiet_sim((2.0, 20.0, 0.0))
    sim.step(0.5, 0.0, 1.0)
    # The ramp is forward Euler over 20 sub-steps of 0.05 s: v_i = 0.025 i, x = sum v_i h.
    ramp_m = sum(0.025 * i * H for i in range(1, 21))
    assert sim.truth == pytest.approx((2.0 + ramp_m, 20.0, 0.0), abs=1e-12)
    for _ in range(40):
        sim.step(0.5, 0.0)
    assert sim.truth == pytest.approx((2.0 + ramp_m + 0.5 * 10.0, 20.0, 0.0), abs=1e-12)
    assert sim.truth == sim.believed
    assert sim.path_length_m == pytest.approx(ramp_m + 5.0, abs=1e-12)
    assert sim.clock_s == pytest.approx(11.0, abs=1e-12)
    assert sim.collisions == 0


def test_noise_free_circle_follows_the_closed_form_arc() -> None:
    v, w = 0.3, 0.5  # a circle of radius 0.6 m
    sim = quiet_sim((20.0, 20.0, 0.3))
    sim.step(v, w, 1.0)  # both ramps end within 1 s (0.6 s and 0.24 s)
    assert sim.velocity == pytest.approx((v, w), abs=1e-15)
    x0, y0, t0 = sim.truth
    radius = v / w
    cx, cy = x0 - radius * math.sin(t0), y0 + radius * math.cos(t0)
    for k in range(1, 81):
        sim.step(v, w)
        t = 0.25 * k
        theta = t0 + w * t
        expected = (cx + radius * math.sin(theta), cy - radius * math.cos(theta))
        x, y, th = sim.truth
        # The midpoint rule's chord is the arc's exactly in direction, and longer by d·φ²/24 per
        # sub-step (φ = 0.025 rad): under 1e-4 m over the 20 s here.
        assert (x, y) == pytest.approx(expected, abs=2e-4), k
        assert wrap_pi(th - theta) == pytest.approx(0.0, abs=1e-9), k
        assert sim.truth == sim.believed
    assert sim.path_length_m > v * 20.0


# --- contact ---------------------------------------------------------------------------------------


def bumper_centres_deg(robot: Nomad200) -> list[float]:
    """Centre bearing of every switch, ring by ring (SPEC §3: 2 rings of 10, ring 1 offset half a switch)."""
    n, rings = robot.bumper_switches, robot.bumper_rings
    width = 360.0 / n
    return [(j + k / rings) * width for k in range(rings) for j in range(n)]


def closed_switch_bearings(scan: Scan, robot: Nomad200) -> list[float]:
    return [c for c, on in zip(bumper_centres_deg(robot), scan.bumper.tolist(), strict=True) if on]


def angle_gap_deg(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_driving_into_a_wall_stops_at_the_wall_without_overlap() -> None:
    world = wall_world()
    sim = Simulator(world, (3.0, 5.0, 0.1), seed=4)
    hit_at = None
    for k in range(60):
        scan = sim.step(0.5, 0.0)
        x, y, _ = sim.truth
        assert not world.collides_disk(x, y, R), f"step {k}: body overlaps the wall at {sim.truth}"
        if hit_at is None and sim.collisions:
            hit_at = k
            assert sim.in_contact
            assert sim.velocity == (0.0, 0.0), "contact stops both velocities"
    assert hit_at is not None
    assert sim.collisions == 1, "pushing on against the same wall is one contact"
    gap = 5.0 - R - sim.truth[0]
    assert 0.0 <= gap < 1e-5, gap
    # The wall is at world bearing 0: relative to the body, -theta.
    bearing = math.degrees(-sim.truth[2]) % 360.0
    closed = closed_switch_bearings(scan, sim.robot)
    assert closed, "the bumper fires"
    assert all(angle_gap_deg(c, bearing) <= 18.0 for c in closed), (bearing, closed)
    assert {round(c) % 36 for c in closed} == {0, 18}, "one switch of each ring faces the wall"
    assert sim.scan.sonar_m.shape == (16,)


def test_rotating_in_place_against_the_wall_is_allowed() -> None:
    world = wall_world()
    sim = Simulator(world, (3.0, 5.0, 0.0), seed=6)
    for _ in range(30):
        sim.step(0.5, 0.0)
    assert sim.collisions == 1
    x, y, theta = sim.truth
    for _ in range(8):
        sim.step(0.0, 1.0)
        assert not world.collides_disk(sim.truth[0], sim.truth[1], R)
    assert sim.truth[:2] == (x, y), "a turn in place moves a disk nowhere"
    assert sim.truth[2] - theta > 1.0
    assert sim.collisions == 1


def test_backing_off_and_hitting_again_counts_two() -> None:
    world = wall_world()
    sim = Simulator(world, (3.0, 5.0, 0.0), seed=7)
    for _ in range(30):
        sim.step(0.5, 0.0)
    assert sim.collisions == 1
    sim.step(-0.3, 0.0, 1.0)
    sim.step(0.0, 0.0, 1.0)
    assert sim.truth[0] < 5.0 - R - 0.1, "backed off"
    for _ in range(30):
        sim.step(0.5, 0.0)
        assert not world.collides_disk(sim.truth[0], sim.truth[1], R)
    assert sim.collisions == 2


@st.composite
def box_worlds(draw: st.DrawFn) -> tuple[World, tuple[float, float, float]]:
    world = World(8.0, 8.0)
    for _ in range(draw(st.integers(1, 10))):
        x0, y0 = draw(st.floats(0.0, 7.5)), draw(st.floats(0.0, 7.5))
        w, h = draw(st.floats(0.05, 2.0)), draw(st.floats(0.05, 2.0))
        world.add_box(x0, y0, min(x0 + w, 8.0), min(y0 + h, 8.0))
    for _ in range(200):
        x, y = draw(st.floats(0.3, 7.7)), draw(st.floats(0.3, 7.7))
        if not world.collides_disk(x, y, R):
            return world, (x, y, draw(st.floats(-math.pi, math.pi)))
    world = World(8.0, 8.0)  # too crowded for a start: the empty room still tests the walls
    return world, (4.0, 4.0, 0.0)


@settings(max_examples=40, deadline=None)
@given(
    scene=box_worlds(),
    commands=st.lists(
        st.tuples(st.floats(-1.0, 1.0), st.floats(-2.0, 2.0), st.integers(10, 40)), min_size=4, max_size=12
    ),
    seed=st.integers(0, 2**32),
)
def test_random_box_worlds_never_overlap(
    scene: tuple[World, tuple[float, float, float]], commands: list[tuple[float, float, int]], seed: int
) -> None:
    world, start = scene
    sim = Simulator(world, start, seed=seed)
    contacts_before = 0
    for v, w, repeat in commands:
        for _ in range(repeat):
            sim.step(v, w)
            x, y, _ = sim.truth
            assert not world.collides_disk(x, y, R), sim
            assert sim.collisions >= contacts_before
            contacts_before = sim.collisions
            if sim.in_contact:
                assert sim.scan.bumper.any(), "a contact closes a switch"


# --- odometry drift: SPEC §4 statistics ----------------------------------------------------------

SEEDS = range(16)


def rms(values: list[float]) -> float:
    return math.sqrt(sum(v * v for v in values) / len(values))


def test_dead_reckoning_drifts_as_the_spec_noise_predicts() -> None:
    """300 m straight ahead at 0.5 m/s in an empty 330 m hall, 16 seeds.

    Expected per SPEC §4 (sub-steps of 0.05 s, d = 0.025 m): the true distance is the encoders'
    times (1 + b_d) plus slip of std 0.02·d per sub-step; the heading is a random walk of std
    0.5°/m · d per sub-step. Over D = 300 m (N = 12000 sub-steps) that is a distance residual of
    std 0.02·d·√N = 0.055 m after the bias, and a heading error of std 0.0087·√(d·D) = 0.024 rad.
    Measured (seeds 0-15): position error after 300 m mean 3.6 m (1.2-6.7 m), after 30 m mean 0.20 m;
    heading rms 0.020 rad (expected 0.024); distance scale errors equal to each run's bias within 5e-4.
    """
    d = 0.5 * H
    residuals, heading_errors, scale_errors, biases = [], [], [], []
    error_30, error_300 = [], []
    for seed in SEEDS:
        sim = Simulator(World(330.0, 40.0), (5.0, 20.0, 0.0), seed=seed)
        sim.step(0.5, 0.0, 1.0)  # the ramp: from here on every sub-step is d = 0.025 m
        bx, path0 = sim.believed[0], sim.path_length_m
        x0, y0 = sim.truth[:2]
        for k in range(600):
            sim.step(0.5, 0.0, 1.0)
            if k == 59:
                error_30.append(math.dist(sim.truth[:2], sim.believed[:2]))
        error_300.append(math.dist(sim.truth[:2], sim.believed[:2]))
        assert sim.collisions == 0
        believed_m = sim.believed[0] - bx
        assert believed_m == pytest.approx(300.0, abs=1e-9), "the encoders report the commanded motion"
        assert sim.believed[1:] == (20.0, 0.0)
        true_m = sim.path_length_m - path0
        b_d = sim.bias[0]
        biases.append(b_d)
        scale_errors.append(true_m / believed_m - 1.0)
        residuals.append(true_m - (1.0 + b_d) * believed_m)
        heading_errors.append(wrap_pi(sim.truth[2] - sim.believed[2]))
        assert math.dist(sim.truth[:2], (x0, y0)) == pytest.approx(true_m, rel=1e-3)
    n = 12000
    slip_std = 0.02 * d * math.sqrt(n)
    heading_std = math.radians(0.5) * math.sqrt(d * 300.0)
    msg = (
        f"scale errors {np.round(scale_errors, 4)}, biases {np.round(biases, 4)}, "
        f"slip rms {rms(residuals):.4f} m (expected {slip_std:.4f}), heading rms {rms(heading_errors):.4f} "
        f"rad (expected {heading_std:.4f}), position error 30 m: mean {np.mean(error_30):.3f} m, "
        f"300 m: mean {np.mean(error_300):.3f} m"
    )
    # The distance scale error is the run's bias, within ±1 %, and their mean is within the bound.
    assert all(abs(b) <= 0.01 for b in biases), msg
    assert all(abs(s - b) < 5 * slip_std / 300.0 for s, b in zip(scale_errors, biases, strict=True)), msg
    assert abs(float(np.mean(scale_errors))) <= 0.01, msg
    assert max(abs(b) for b in biases) > 0.003, "a ±1 % uniform bias: 16 draws are not all tiny\n" + msg
    # The slip and the per-metre heading noise have the SPEC's size (chi-square with 16 dof).
    assert 0.5 < rms(residuals) / slip_std < 1.6, msg
    assert 0.5 < rms(heading_errors) / heading_std < 1.6, msg
    # Dead reckoning visibly drifts over a few hundred metres, and the error grows with distance.
    assert float(np.mean(error_300)) > 1.0, msg
    assert float(np.mean(error_300)) > 5.0 * float(np.mean(error_30)), msg


def test_turning_in_place_drifts_by_the_turn_bias_and_one_percent() -> None:
    """300 s spinning at 1 rad/s, 16 seeds: the true turn is (1 + b_φ) times the encoders' plus
    slip of std 0.01·φ per sub-step (φ = 0.05 rad, N = 6000): 0.039 rad in all; no per-metre
    term since the body does not travel."""
    residuals, scale_errors, biases = [], [], []
    for seed in SEEDS:
        sim = Simulator(open_field(), (10.0, 10.0, 0.0), seed=seed)
        sim.step(0.0, 1.0, 1.0)  # ramp to 1 rad/s (0.48 s)
        true_turn = believed_turn = 0.0
        last_true, last_believed = sim.truth[2], sim.believed[2]
        for _ in range(300):
            sim.step(0.0, 1.0, 1.0)
            true_turn += wrap_pi(sim.truth[2] - last_true)
            believed_turn += wrap_pi(sim.believed[2] - last_believed)
            last_true, last_believed = sim.truth[2], sim.believed[2]
            assert sim.truth[:2] == (10.0, 10.0)
        assert believed_turn == pytest.approx(300.0, abs=1e-6)
        b_phi = sim.bias[1]
        biases.append(b_phi)
        scale_errors.append(true_turn / believed_turn - 1.0)
        residuals.append(true_turn - (1.0 + b_phi) * believed_turn)
    slip_std = 0.01 * 0.05 * math.sqrt(6000)
    msg = (
        f"turn scale errors {np.round(scale_errors, 4)}, biases {np.round(biases, 4)}, "
        f"slip rms {rms(residuals):.4f} rad (expected {slip_std:.4f})"
    )
    assert all(abs(b) <= 0.01 for b in biases), msg
    assert all(abs(s - b) < 5 * slip_std / 300.0 for s, b in zip(scale_errors, biases, strict=True)), msg
    assert 0.5 < rms(residuals) / slip_std < 1.6, msg


# --- determinism ---------------------------------------------------------------------------------


def trace(seed: int, commands: list[tuple[float, float]]) -> list[bytes]:
    world = wall_world()
    world.add_polygon([[1.0, 1.0], [2.0, 1.2], [1.5, 2.0]])
    sim = Simulator(world, (3.0, 5.0, 0.2), seed=seed)
    out = []
    for v, w in commands:
        s = sim.step(v, w)
        out.append(
            np.array([*sim.truth, *sim.believed, *sim.velocity]).tobytes()
            + s.sonar_m.tobytes()
            + s.ir_m.tobytes()
            + s.bumper.tobytes()
        )
    return out


COMMANDS = [(0.5 * math.sin(0.1 * k), 0.8 * math.cos(0.07 * k)) for k in range(300)]


def test_the_same_seed_repeats_bit_for_bit_and_another_differs() -> None:
    a, b = trace(11, COMMANDS), trace(11, COMMANDS)
    assert a == b
    c = trace(12, COMMANDS)
    assert sum(x != y for x, y in zip(a, c, strict=True)) > 250


def test_the_bias_belongs_to_the_seed_not_the_commands() -> None:
    a = Simulator(open_field(), (10.0, 10.0, 0.0), seed=21)
    b = Simulator(open_field(), (10.0, 10.0, 0.0), seed=21)
    a.step(0.5, 0.0, 5.0)
    b.step(-0.2, 1.0, 0.3)
    assert a.bias == b.bias
    assert Simulator(open_field(), (10.0, 10.0, 0.0), seed=22).bias != a.bias
    assert a.seed == 21


@pytest.mark.parametrize("other_dt", [0.05, 1.0, 3.0])
def test_the_sensor_stream_is_separate_from_the_motion_stream(other_dt: float) -> None:
    """Standing still for 0.25 s or for ``other_dt`` draws 10 or many more motion Gaussians, but one
    scan each: the scans must be identical, step after step, only if the sensors have their own stream."""
    world = wall_world()
    a = Simulator(world, (4.0, 5.0, 0.0), seed=31)
    b = Simulator(world, (4.0, 5.0, 0.0), seed=31)
    assert np.array_equal(a.scan.sonar_m, b.scan.sonar_m)
    for _ in range(5):
        sa, sb = a.step(0.0, 0.0, 0.25), b.step(0.0, 0.0, other_dt)
        assert sa.sonar_m.tobytes() == sb.sonar_m.tobytes()
        assert sa.ir_m.tobytes() == sb.ir_m.tobytes()
    # ... and the sensor noise is not frozen: consecutive scans at the same pose differ.
    assert a.step(0.0, 0.0).sonar_m.tobytes() != a.step(0.0, 0.0).sonar_m.tobytes()


def test_the_motion_stream_does_not_depend_on_the_scans() -> None:
    """A robot with no sensors and one with the default ring drive the same truth on one seed."""
    blind = Nomad200(sonar_count=0, ir_count=0)
    world = open_field()
    a = Simulator(world, (10.0, 10.0, 0.0), seed=41)
    b = Simulator(world, (10.0, 10.0, 0.0), seed=41, robot=blind)
    for v, w in COMMANDS[:100]:
        a.step(v, w)
        b.step(v, w)
    assert a.truth == b.truth
    assert a.believed == b.believed


# --- bad inputs ----------------------------------------------------------------------------------


def names(field: str) -> re.Pattern[str]:
    return re.compile(rf"\b{re.escape(field)}\b")


def new(**kwargs: object) -> Callable[[], object]:
    def make() -> object:
        args: dict[str, object] = {"seed": 0, **kwargs}
        start = args.pop("start_pose", (3.0, 5.0, 0.0))
        world = args.pop("world", wall_world())
        return Simulator(world, start, **args)  # type: ignore[arg-type]

    return make


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (new(start_pose=(math.nan, 5.0, 0.0)), "start_pose.x"),
        (new(start_pose=(3.0, math.inf, 0.0)), "start_pose.y"),
        (new(start_pose=(3.0, 5.0, -math.inf)), "start_pose.theta"),
        (new(start_pose=(5.5, 5.0, 0.0)), "start"),
        (new(start_pose=(4.8, 5.0, 0.0)), "start"),
        (new(substep_s=0.0), "substep_s"),
        (new(substep_s=-0.1), "substep_s"),
        (new(substep_s=math.nan), "substep_s"),
        (new(bias=1.0), "bias"),
        (new(bias=3.0), "bias"),
        (new(bias=-0.1), "bias"),
        (new(translation_noise=-0.01), "translation_noise"),
        (new(rotation_noise=math.inf), "rotation_noise"),
        (new(rotation_noise_per_m_rad=-1.0), "rotation_noise_per_m_rad"),
    ],
)
def test_bad_construction_raises_config_error_naming_the_field(
    call: Callable[[], object], field: str
) -> None:
    with pytest.raises(ConfigError, match=names(field)):
        call()


@pytest.mark.parametrize(
    ("args", "field"),
    [
        ((math.nan, 0.0, 0.25), "v_mps"),
        ((math.inf, 0.0, 0.25), "v_mps"),
        ((0.0, -math.inf, 0.25), "omega_radps"),
        ((0.0, math.nan, 0.25), "omega_radps"),
        ((0.1, 0.0, -0.25), "dt_s"),
        ((0.1, 0.0, math.nan), "dt_s"),
        ((0.1, 0.0, 1e9), "dt_s"),
    ],
)
def test_bad_step_raises_config_error_and_leaves_the_run_as_it_was(
    args: tuple[float, float, float], field: str
) -> None:
    sim = Simulator(wall_world(), (3.0, 5.0, 0.0), seed=0)
    sim.step(0.3, 0.1)
    before = (sim.truth, sim.believed, sim.velocity, sim.clock_s, sim.scan.sonar_m.tobytes())
    with pytest.raises(ConfigError, match=names(field)):
        sim.step(*args)
    assert (sim.truth, sim.believed, sim.velocity, sim.clock_s, sim.scan.sonar_m.tobytes()) == before


def test_set_believed_checks_and_replaces_the_belief_only() -> None:
    sim = Simulator(wall_world(), (3.0, 5.0, 0.0), seed=0)
    with pytest.raises(ConfigError, match=names("pose.x")):
        sim.set_believed((math.nan, 5.0, 0.0))
    with pytest.raises(ConfigError, match=names("pose.theta")):
        sim.set_believed((3.0, 5.0, math.inf))
    sim.set_believed(np.array([1.0, 2.0, 3.0]))
    assert sim.believed == (1.0, 2.0, 3.0)
    assert sim.truth == (3.0, 5.0, 0.0)


@pytest.mark.parametrize(
    "call",
    [
        new(seed="a"),
        new(robot=3),
        new(substep_s="0.05"),
        new(bias=[0.01]),
        new(world="room"),
    ],
)
def test_wrong_python_types_raise_type_error(call: Callable[[], object]) -> None:
    with pytest.raises(TypeError):
        call()


def test_wrong_python_types_in_step_raise_type_error() -> None:
    sim = Simulator(wall_world(), (3.0, 5.0, 0.0), seed=0)
    with pytest.raises(TypeError):
        sim.step("fast", 0.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        sim.step(0.1, None)  # type: ignore[arg-type]
