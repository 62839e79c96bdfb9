"""Side-by-side benchmark of one simulator step from Python: fuzzynav's ``Simulator.step`` vs IR-SIM.

What is measured, in one run: steps per second of a differential-drive robot stepped with one
constant command in the 20 m x 20 m arena of ``bench_cast_rays.py`` (50 random boxes and hexagons
from ``fuzzynav.Rng(50)``, plus the four boundary walls), the same scene in both simulators.

What each side does per step (0.25 s of simulated time):

- fuzzynav ``Simulator.step(0.4, 0.3)``: 5 sub-steps of 0.05 s, each with the speed and
  acceleration limits, the motion noise of SPEC §4 (two Gaussians per sub-step, per-run bias) and
  an exact collision test of the 0.2625 m body at the sub-step's end pose (bisection to the contact
  when it overlaps); then the scan at the true pose: 16 sonar cones of 5 rays (6.48 m) + 16 IR
  beams of 3 rays (0.91 m) with their noise, and the 20 bumper switches; the scan is handed back as
  numpy arrays.
- IR-SIM ``env.step([0.4, 0.3])`` (``irsim.make(..., headless=True)``: no figure, no window): one
  differential-drive kinematic step of 0.25 s with its velocity and acceleration limits (set to the
  Nomad's: 0.5 m/s, 60°/s, 0.5 m/s², 120°/s²), its collision check against every object
  (``collision_mode: stop``), a 32-beam 2-D lidar over 360° with 6.5 m range (its shapely ray cast,
  noise off), and its status update (arrival, collision).

So fuzzynav casts 128 rays and tests 5 body poses per step; IR-SIM casts 32 beams and tests one pose.
Matplotlib is forced to the Agg backend before IR-SIM is imported (IR-SIM tries its interactive
backends at import and logs that they fail on a headless machine), and ``headless=True`` builds no
figure at all.

Scene: each start pose is drawn so that the whole circle of the steady turn (0.4 m/s, 0.3 rad/s, a
1.33 m radius) keeps 0.4 m clear of every obstacle, so both robots keep moving; should fuzzynav's
noisy robot drift into contact anyway, it is re-created at the next start (the count is reported).

Cross-checks before anything is timed (a failure prints what differs and exits 1):

- the scene is the same: at the start pose, IR-SIM's 32 lidar ranges equal ``World.cast_rays`` from
  the robot's centre along the same 32 bearings, within 1e-6 m;
- both robots move the commanded distance in free space: in an empty 20 m room, noise off, after
  the acceleration ramp both advance 0.5 m/s x 5 s = 2.5 m straight ahead and turn 0.5 rad/s x 5 s
  = 2.5 rad in place, within 1e-9.
  (That fuzzynav's scan ranges equal a brute-force shapely ray cast is tested in tests/.)

Timing: best of ``repeats`` runs of ``steps`` consecutive steps each, one warm-up run, garbage
collector off while timing, numpy single-threaded. The target from the issue (fuzzynav >= 100x
IR-SIM's steps/s) is reported, never asserted.

Run from the repository root (with fuzzynav and ``ir-sim`` installed, ``pip install .[bench]``)::

    python benches/bench_simulator.py           # full run, about a minute
    python benches/bench_simulator.py --quick   # smoke run

It prints the tables and writes the figures to ``benches/results/simulator.json``.
"""

from __future__ import annotations

import os

# Single-threaded numpy: set before numpy (and its BLAS) is imported.
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ["NUMEXPR_NUM_THREADS"] = "1"
os.environ["VECLIB_MAXIMUM_THREADS"] = "1"
os.environ["MPLBACKEND"] = "Agg"

import argparse
import json
import math
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # before IR-SIM imports pyplot

import numpy as np
from bench_support import DisagreementError, arena, best_of, machine, verdict, write_json
from fuzzynav import Nomad200, Rng, Simulator, World
from rich.console import Console
from rich.table import Table

Pose = tuple[float, float, float]

OBSTACLES = 50
V_MPS, OMEGA_RADPS = 0.4, 0.3
DT_S = 0.25
LIDAR_BEAMS = 32
LIDAR_RANGE_M = 6.5
CIRCLE_CLEARANCE_M = 0.4
STARTS = 16
SCENE_TOLERANCE_M = 1e-6
MOTION_TOLERANCE = 1e-9
TARGET_RATIO = 100.0
RESULTS_PATH = Path(__file__).resolve().parent / "results" / "simulator.json"


@dataclass(frozen=True)
class Settings:
    """How much work each measurement does."""

    fuzzynav_steps: int
    irsim_steps: int
    repeats: int


FULL = Settings(fuzzynav_steps=20000, irsim_steps=400, repeats=5)
QUICK = Settings(fuzzynav_steps=2000, irsim_steps=40, repeats=2)


# --- the scene -------------------------------------------------------------------------------------


def circle_starts(world: World, n: int, rng: Rng) -> list[Pose]:
    """``n`` poses whose whole steady-turn circle keeps ``CIRCLE_CLEARANCE_M`` to every obstacle."""
    radius = V_MPS / OMEGA_RADPS
    starts: list[Pose] = []
    while len(starts) < n:
        x, y, theta = rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0), rng.uniform(0.0, math.tau)
        cx, cy = x - radius * math.sin(theta), y + radius * math.cos(theta)
        if all(
            not world.collides_disk(
                cx + radius * math.cos(math.tau * i / 64),
                cy + radius * math.sin(math.tau * i / 64),
                CIRCLE_CLEARANCE_M,
            )
            for i in range(64)
        ):
            starts.append((x, y, theta))
    return starts


def lidar_angle_range() -> float:
    """IR-SIM spreads ``number`` beams over ``angle_range`` inclusive: 31/32 of a turn gives 32 distinct
    bearings 11.25° apart."""
    return math.tau * (LIDAR_BEAMS - 1) / LIDAR_BEAMS


def lidar_bearings() -> list[float]:
    """IR-SIM's beam bearings relative to the heading: ``-range/2 + i * range / (n - 1)``."""
    span = lidar_angle_range()
    return [-span / 2 + i * span / (LIDAR_BEAMS - 1) for i in range(LIDAR_BEAMS)]


def irsim_world(world: World | None, start: Pose) -> dict[str, Any]:
    """IR-SIM's description of ``world`` (every obstacle and wall a polygon), the Nomad at ``start``."""
    robot = Nomad200()
    obstacles = (
        [
            {"shape": {"name": "polygon", "vertices": o.vertices.tolist()}, "state": [0.0, 0.0, 0.0]}
            for o in world.obstacles
        ]
        if world is not None
        else []
    )
    description: dict[str, Any] = {
        "world": {
            "height": 20.0,
            "width": 20.0,
            "step_time": DT_S,
            "sample_time": DT_S,
            "offset": [0.0, 0.0],
            "collision_mode": "stop",
            "control_mode": "auto",
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": robot.body_radius_m},
                "state": list(start),
                "goal": [100.0, 100.0, 0.0],  # out of reach: the run never "arrives"
                "vel_min": [-robot.max_speed_mps, -robot.max_turn_rate_radps],
                "vel_max": [robot.max_speed_mps, robot.max_turn_rate_radps],
                "acce": [robot.max_accel_mps2, robot.max_turn_accel_radps2],
                "sensors": [
                    {
                        "name": "lidar2d",
                        "range_min": 0.0,
                        "range_max": LIDAR_RANGE_M,
                        "angle_range": lidar_angle_range(),
                        "number": LIDAR_BEAMS,
                        "noise": False,
                    }
                ],
            }
        ],
    }
    if obstacles:
        description["obstacle"] = obstacles
    return description


class IrSim:
    """An IR-SIM environment built from a generated YAML file (JSON is YAML) in a temporary directory."""

    def __init__(self, world: World | None, start: Pose) -> None:
        import irsim

        with tempfile.TemporaryDirectory(prefix="bench_simulator_") as tmp:
            path = Path(tmp) / "arena.yaml"
            path.write_text(json.dumps(irsim_world(world, start)), encoding="utf-8")
            self.env = irsim.make(str(path), headless=True, log_level="ERROR", seed=0)
        self.robot = self.env.robot

    def step(self, v: float, w: float) -> None:
        """One ``env.step``: kinematics, collision check, lidar, status."""
        self.env.step([v, w])

    @property
    def pose(self) -> Pose:
        """The robot's (x, y, theta)."""
        x, y, theta = (float(c) for c in np.asarray(self.robot.state).ravel()[:3])
        return x, y, theta

    def ranges(self) -> list[float]:
        """The latest lidar ranges."""
        return [float(r) for r in np.asarray(self.robot.get_lidar_scan()["ranges"]).ravel()]

    def collided(self) -> bool:
        """Whether IR-SIM has flagged a collision."""
        return bool(self.robot.collision_flag)


def wrap_pi(a: float) -> float:
    """``a`` in (-pi, pi]."""
    r = a % math.tau
    return r - math.tau if r > math.pi else r


# --- cross-checks ------------------------------------------------------------------------------------


def check_scene(world: World, start: Pose, peer: IrSim) -> float:
    """IR-SIM's lidar at ``start`` against ``World.cast_rays`` from the centre; returns the max |diff|."""
    x, y, theta = start
    angles = np.array([theta + b for b in lidar_bearings()])
    ours = world.cast_rays(np.array([[x, y]] * LIDAR_BEAMS), angles, LIDAR_RANGE_M)
    theirs = np.array(peer.ranges())
    if theirs.shape != ours.shape:
        raise DisagreementError(f"IR-SIM's lidar has {theirs.shape} ranges, expected {ours.shape}")
    diff = float(np.max(np.abs(ours - theirs)))
    if not diff <= SCENE_TOLERANCE_M:
        worst = int(np.argmax(np.abs(ours - theirs)))
        raise DisagreementError(
            f"scene differs: beam {worst} reads {theirs[worst]!r} in IR-SIM, {ours[worst]!r} in fuzzynav "
            f"(max |diff| {diff:.3g} m)"
        )
    return diff


def check_free_motion() -> dict[str, float]:
    """Both robots, noise off, in an empty room: 2.5 m straight after the ramp, then 2.5 rad in place."""
    out: dict[str, float] = {}
    start: Pose = (5.0, 10.0, 0.0)
    for name, (v, w) in {"straight_m": (0.5, 0.0), "turn_rad": (0.0, 0.5)}.items():
        ours = Simulator(
            World(20.0, 20.0),
            start,
            seed=0,
            translation_noise=0.0,
            rotation_noise=0.0,
            rotation_noise_per_m_rad=0.0,
            bias=0.0,
        )
        peer = IrSim(None, start)
        for _ in range(8):  # 2 s: both ramps are over (1 s and 0.24 s)
            ours.step(v, w, DT_S)
            peer.step(v, w)
        a0, b0 = ours.truth, peer.pose
        for _ in range(20):  # 5 s at the command
            ours.step(v, w, DT_S)
            peer.step(v, w)
        a1, b1 = ours.truth, peer.pose
        k = 0 if v else 2
        expected = (v or w) * 5.0
        # IR-SIM keeps theta in (-pi, pi]: a turn is read modulo a full turn, near the commanded one.
        moved = {
            who: expected + (wrap_pi(p1[k] - p0[k] - expected) if k == 2 else p1[k] - p0[k] - expected)
            for who, p0, p1 in (("fuzzynav", a0, a1), ("IR-SIM", b0, b1))
        }
        for who, got in moved.items():
            if not abs(got - expected) <= MOTION_TOLERANCE:
                raise DisagreementError(f"{who} moved {got!r} in free space, commanded {expected!r} ({name})")
        out[f"fuzzynav_{name}"], out[f"irsim_{name}"] = moved["fuzzynav"], moved["IR-SIM"]
    return out


# --- timing ----------------------------------------------------------------------------------------


def run(cfg: Settings, log: Console) -> dict[str, Any]:
    """Builds the scene, cross-checks both simulators, times both."""
    rng = Rng(OBSTACLES)
    world = arena(OBSTACLES, rng)
    starts = circle_starts(world, STARTS, rng)

    log.log("cross-check: same scene (lidar vs World.cast_rays), commanded motion in free space")
    peer = IrSim(world, starts[0])
    scene_diff = check_scene(world, starts[0], peer)
    motion = check_free_motion()

    restarts = 0
    k = 0
    sim = Simulator(world, starts[0], seed=0)
    step = sim.step

    def fz_steps() -> None:
        nonlocal sim, step, restarts, k
        for _ in range(cfg.fuzzynav_steps):
            step(V_MPS, OMEGA_RADPS, DT_S)
            if sim.in_contact:
                k += 1
                restarts += 1
                sim = Simulator(world, starts[k % len(starts)], seed=k)
                step = sim.step

    def peer_steps() -> None:
        for _ in range(cfg.irsim_steps):
            peer.step(V_MPS, OMEGA_RADPS)

    log.log(
        f"timing: fuzzynav {cfg.fuzzynav_steps} steps, IR-SIM {cfg.irsim_steps} steps, best of {cfg.repeats}"
    )
    fz_s = best_of(fz_steps, cfg.repeats)
    ir_s = best_of(peer_steps, cfg.repeats)
    if peer.collided():
        raise DisagreementError(f"IR-SIM's robot collided at {peer.pose}: the timed steps did not all move")
    fz_rate = cfg.fuzzynav_steps / fz_s
    ir_rate = cfg.irsim_steps / ir_s
    return {
        "obstacles": OBSTACLES,
        "command": [V_MPS, OMEGA_RADPS],
        "dt_s": DT_S,
        "check": {"scene_max_abs_diff_m": scene_diff, **motion},
        "fuzzynav": {
            "steps": cfg.fuzzynav_steps,
            "seconds": fz_s,
            "steps_per_s": fz_rate,
            "us_per_step": 1e6 / fz_rate,
            "restarts_after_contact": restarts,
            "simulated_path_m": sim.path_length_m,
        },
        "irsim": {
            "steps": cfg.irsim_steps,
            "seconds": ir_s,
            "steps_per_s": ir_rate,
            "us_per_step": 1e6 / ir_rate,
            "final_pose": list(peer.pose),
        },
        "ratio": fz_rate / ir_rate,
    }


# --- output ------------------------------------------------------------------------------------------


def render(out: Console, r: dict[str, Any]) -> list[dict[str, Any]]:
    """Prints the tables; returns the targets."""
    table = Table(
        title=f"One simulator step of {r['dt_s']} s from Python, {r['obstacles']} obstacles "
        f"(ratio = fuzzynav steps/s ÷ IR-SIM steps/s)"
    )
    for name in ("simulator", "per step", "steps/s", "µs/step"):
        table.add_column(name, justify="left" if name in ("simulator", "per step") else "right")
    table.add_row(
        "fuzzynav Simulator.step",
        "5 sub-steps + 16 sonar x 5 rays + 16 IR x 3 rays",
        f"{r['fuzzynav']['steps_per_s']:,.0f}",
        f"{r['fuzzynav']['us_per_step']:.1f}",
    )
    table.add_row(
        "IR-SIM env.step",
        "1 kinematic step + collision + 32-beam lidar",
        f"{r['irsim']['steps_per_s']:,.0f}",
        f"{r['irsim']['us_per_step']:.1f}",
    )
    table.caption = (
        f"ratio {r['ratio']:.0f}x; scene checked (lidar vs cast_rays max |diff| "
        f"{r['check']['scene_max_abs_diff_m']:.1e} m), free-space motion checked; "
        f"fuzzynav restarts after contact: {r['fuzzynav']['restarts_after_contact']}"
    )
    out.print(table)
    goals = [
        {
            "name": "fuzzynav steps/s ÷ IR-SIM steps/s",
            "target": f">= {TARGET_RATIO:g}x",
            "value": r["ratio"],
            "met": r["ratio"] >= TARGET_RATIO,
        }
    ]
    goal_table = Table(title="Target from the issue (reported, not asserted)")
    for name in ("target", "wanted", "measured", ""):
        goal_table.add_column(name, justify="left" if name == "target" else "right")
    for g in goals:
        goal_table.add_row(g["name"], g["target"], f"{g['value']:.0f}x", verdict(g["met"]))
    out.print(goal_table)
    return goals


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="smoke run: fewer steps and repeats")
    parser.add_argument(
        "--json", type=Path, default=RESULTS_PATH, help=f"where to write (default {RESULTS_PATH})"
    )
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    out = Console(width=None if sys.stdout.isatty() else 132)
    log = Console(stderr=True, log_path=False)
    try:
        irsim_version = version("ir-sim")
    except Exception:  # not installed: say so, time nothing
        out.print("[bold red]IR-SIM is not installed[/bold red]: pip install '.[bench]' (ir-sim)")
        return 1
    meta = machine(numpy=np.__version__, ir_sim=irsim_version, matplotlib=matplotlib.__version__)
    started = time.perf_counter()
    try:
        result = run(cfg, log)
    except DisagreementError as e:
        out.print(f"[bold red]DISAGREEMENT[/bold red]: {e}")
        return 1
    meta["load_average_at_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    meta["wall_s"] = time.perf_counter() - started
    goals = render(out, result)
    payload = {
        "benchmark": "bench_simulator",
        "quick": args.quick,
        "settings": {
            **cfg.__dict__,
            "scene_tolerance_m": SCENE_TOLERANCE_M,
            "motion_tolerance": MOTION_TOLERANCE,
        },
        "machine": meta,
        "simulator": result,
        "targets": goals,
    }
    write_json(args.json, payload)
    out.print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
