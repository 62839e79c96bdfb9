"""What one Bug control cycle costs from Python: the state machine's sensing and decision, the
wall follower and the simulator step, as ``fuzzynav.run`` does them for the Bug baselines.

The runs are the tests' first ten hand-made rooms (``tests/hand_made_worlds.py``, default
noise), each Bug on each room; the per-cycle figure is the wall time of all runs divided by
the cycles run, best of ``repeats``. ``Simulator.step`` alone (timed apart, robot driving in
the first room) is shown beside it, so the rest is the Bug's own Python. There is no peer: the
figure is compared with itself across commits (docs/decisions.md quotes it).

Run from the repository root (with fuzzynav installed)::

    python benches/bench_bug_cycle.py             # about 10 s
    python benches/bench_bug_cycle.py --profile   # and the cProfile of one pass, top 15
"""

from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import argparse
import cProfile
import gc
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from fuzzynav import Simulator, run
from hand_made_worlds import room
from rich.console import Console
from rich.table import Table

BUGS = ("bug1", "bug2-left", "bug2-right")
ROOMS = range(10)


def one_pass(controller: str) -> tuple[float, int]:
    """Wall time (s) and cycles of ``controller`` on every room."""
    scenarios = [room(seed) for seed in ROOMS]
    gc.collect()
    t0 = time.perf_counter()
    cycles = sum(len(run(s, controller, seed).trace) for seed, s in zip(ROOMS, scenarios, strict=True))
    return time.perf_counter() - t0, cycles


def step_us(steps: int = 2000) -> float:
    """``Simulator.step`` alone: a robot driving slowly in circles in room 0."""
    scenario = room(0)
    sim = Simulator(scenario.world, scenario.start_pose, seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(0.05, 0.3, 0.25)
    return (time.perf_counter() - t0) / steps * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--profile", action="store_true", help="print the cProfile of one bug1 pass")
    args = parser.parse_args()
    console = Console()
    table = Table(title=f"Bug control cycle, hand-made rooms {ROOMS.start}-{ROOMS.stop - 1} (default noise)")
    for column in ("controller", "cycles", "us per cycle (best)", "of which Simulator.step"):
        table.add_column(column)
    step = step_us()
    for controller in BUGS:
        best, cycles = min(one_pass(controller) for _ in range(args.repeats))
        table.add_row(controller, str(cycles), f"{best / cycles * 1e6:.1f}", f"{step:.1f}")
    console.print(table)
    if args.profile:
        profiler = cProfile.Profile()
        profiler.enable()
        one_pass("bug1")
        profiler.disable()
        pstats.Stats(profiler).sort_stats("tottime").print_stats(15)
    return 0


if __name__ == "__main__":
    sys.exit(main())
