"""What one fuzzy control cycle costs from Python: sensors, the five inputs, the decision, the
behavior and the step, as ``fuzzynav.run`` does them.

The scene is the 20 m x 20 m arena of the other benches with 50 known obstacles (boxes and
hexagons from ``fuzzynav.Rng(50)``); the robot drives from a free point near one corner to
one near the opposite corner, localizing with LO when the rules say so. The per-cycle figure
is the wall time of whole runs minus the setup (a run cut off at 0 s: loading the rule file,
the first plan, the VFH grid, the localizer), divided by the cycles run, best of ``repeats``.
The issue's target (<= 30 us per cycle) is reported, never asserted, for the cycles that
drive (PT and OA): the wall time spent inside RP's planning and LO's matching is measured
apart (each wraps one call that costs milliseconds and stands for 0.5 s or 2 s of simulated
standstill) and subtracted. There is no peer: no other library runs this controller. The
breakdown below times each call of the cycle in isolation with the robot at rest at the start
pose, where the calls are cheaper than in the loop (a moving step checks collisions; readings
in clutter walk longer VFH rays), so "the rest" is an upper bound on the loop's own Python.

Run from the repository root (with fuzzynav installed)::

    python benches/bench_control_cycle.py           # about 20 s
    python benches/bench_control_cycle.py --quick   # smoke run

It prints the tables and writes the figures to ``benches/results/control_cycle.json``.
"""

from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse
import gc
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import fuzzynav.behaviors as behaviors
from bench_support import arena, machine, verdict, write_json
from fuzzynav import PlanningError, Rng, Scenario, Simulator, Vfh, controller_inputs, plan, run
from fuzzynav.fuzzy import load_rulebase
from rich.console import Console
from rich.table import Table

TARGET_US = 30.0


def scenario() -> Scenario:
    world = arena(50, Rng(50))
    grid = world.rasterize(0.1)
    candidates = [(1.0 + i * 0.5, 1.0 + j * 0.5) for i in range(8) for j in range(8)]
    free = [p for p in candidates if not world.collides_disk(p[0], p[1], 0.6)]
    goals = [(20.0 - x, 20.0 - y) for x, y in free if not world.collides_disk(20.0 - x, 20.0 - y, 0.6)]
    for start in free:
        for goal in goals:
            try:
                plan(grid, start, goal, 0.2625, 0.05)
            except PlanningError:
                continue
            return Scenario(world, start, goal)
    raise SystemExit("no solvable start/goal pair in the arena")


def per_call_us(fn: Callable[[], object], n: int) -> float:
    fn()
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t) / n * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--out", type=Path, default=Path("benches/results/control_cycle.json"))
    args = parser.parse_args()
    repeats = 2 if args.quick else 7
    sc = scenario()
    spent = {"RP": [0.0, 0], "LO": [0.0, 0]}

    def timed(name: str, fn: Callable[..., object]) -> Callable[..., object]:
        def wrapper(*a: object) -> object:
            t0 = time.perf_counter()
            try:
                return fn(*a)
            finally:
                spent[name][0] += time.perf_counter() - t0
                spent[name][1] += 1

        return wrapper

    behaviors.Replanning.act = timed("RP", behaviors.Replanning.act)  # type: ignore[method-assign,assignment]
    behaviors.Localization.finish = staticmethod(timed("LO", behaviors.Localization.finish))  # type: ignore[method-assign,assignment]
    gc.disable()
    setup_s = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(sc, seed=1, time_limit_s=0.0)
        setup_s = min(setup_s, time.perf_counter() - t0)
    best, best_rp, best_lo = math.inf, 0.0, 0.0
    result = run(sc, seed=1)
    for _ in range(repeats):
        for v in spent.values():
            v[:] = [0.0, 0]
        t0 = time.perf_counter()
        result = run(sc, seed=1)
        wall = time.perf_counter() - t0
        if wall < best:
            best, best_rp, best_lo = wall, spent["RP"][0], spent["LO"][0]
    gc.enable()
    cycles = len(result.trace)
    n_rp, n_lo = result.behavior_counts.get("RP", 0), result.behavior_counts.get("LO", 0)
    mean_us = (best - setup_s) / cycles * 1e6
    cycle_us = (best - setup_s - best_rp - best_lo) / cycles * 1e6

    sim = Simulator(sc.world, sc.start_pose, seed=1)
    vfh = Vfh(sc.known_grid)
    engine = load_rulebase()
    scan, pose = sim.scan, sim.believed
    n = 300 if args.quick else 3000
    inputs = controller_inputs(pose, scan.sonar_m, scan.ir_m, sc.goal_xy, sc.world, 1.0, 0.0)
    parts = {
        "Simulator.step at rest (16+16 scan)": per_call_us(lambda: sim.step(0.0, 0.0), n),
        "Vfh.update": per_call_us(lambda: vfh.update(pose, scan.sonar_m, scan.ir_m), n),
        "controller_inputs (incl. predicted scan)": per_call_us(
            lambda: controller_inputs(pose, scan.sonar_m, scan.ir_m, sc.goal_xy, sc.world, 1.0, 0.0), n
        ),
        "Engine.evaluate(values).decision": per_call_us(lambda: engine.evaluate(inputs.values).decision, n),
    }
    console = Console()
    table = Table(
        title=f"One fuzzy control cycle from Python ({cycles} cycles, {result.time_s:.0f} s simulated)"
    )
    table.add_column("what")
    table.add_column("µs", justify="right")
    table.add_row("mean cycle, all behaviors ((run wall - setup) / cycles, best run)", f"{mean_us:.1f}")
    table.add_row(f"  RP's planning, {n_rp} calls: ms per call", f"{best_rp / max(n_rp, 1) * 1e3:.2f}")
    table.add_row(f"  LO's matching, {n_lo} calls: ms per call", f"{best_lo / max(n_lo, 1) * 1e3:.2f}")
    table.add_row("[bold]driving cycle (PT, OA): the rest / cycles[/]", f"[bold]{cycle_us:.1f}[/]")
    for name, us in parts.items():
        table.add_row(f"  {name}", f"{us:.1f}")
    rest_us = cycle_us - sum(parts.values())
    table.add_row("  the rest: the loop's Python, the behaviors, moving", f"{rest_us:.1f}")
    table.add_row("setup per run (rule file, first plan, VFH grid, localizer), ms", f"{setup_s * 1e3:.2f}")
    console.print(table)
    console.print(
        f"run: success={result.success} ({result.reason}), {result.path_length_m:.1f} m, "
        f"behaviors {result.behavior_counts}"
    )
    met = cycle_us <= TARGET_US
    console.print(f"target <= {TARGET_US:.0f} µs per driving cycle: {cycle_us:.1f} µs {verdict(met)}")
    write_json(
        args.out,
        {
            "machine": machine(),
            "cycles": cycles,
            "cycle_us": cycle_us,
            "mean_cycle_us": mean_us,
            "rp_ms_per_call": best_rp / max(n_rp, 1) * 1e3,
            "lo_ms_per_call": best_lo / max(n_lo, 1) * 1e3,
            "setup_ms": setup_s * 1e3,
            "parts_us": parts,
            "target_us": TARGET_US,
            "met": met,
        },
    )
    console.print(f"figures written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
