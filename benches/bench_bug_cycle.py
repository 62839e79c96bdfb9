"""What one Bug control cycle costs from Python: the state machine's sensing and decision, the
wall follower and the simulator step, as ``fuzzynav.run`` does them for the Bug baselines.

The runs are the tests' first ten hand-made rooms (``tests/hand_made_worlds.py``, default
noise), each Bug on each room; the per-cycle figure is the wall time of all runs divided by
the cycles run, best of ``repeats``. ``Simulator.step`` alone (timed apart from Python, robot
driving in the first room) is shown beside it. Since the state machine and its loop moved to
Rust (``crates/fuzzynav-core/src/bug.rs``, one call per run), the rest is the Bug's own Rust
and the recording; before, it was the Bug's Python. The CPU time of the
process (``time.process_time``) is shown too: on a shared machine it moves less than the wall
time, which counts the time the process waited for a core. There is no peer: the figures are
compared with themselves across commits (docs/decisions.md quotes them).

Run from the repository root (with fuzzynav installed)::

    python benches/bench_bug_cycle.py             # about 10 s
    python benches/bench_bug_cycle.py --profile   # and the cProfile of one pass, top 15

For instruction counts, which a shared machine's load does not move, ``--once bug1 --rooms 3``
runs that Bug once on the first rooms, untimed, and prints the cycles run: the difference of
two builds' callgrind totals divided by the cycles is the change a cycle::

    valgrind --tool=callgrind python benches/bench_bug_cycle.py --once bug1 --rooms 3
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


def one_pass(controller: str, rooms: range = ROOMS) -> tuple[float, float, int]:
    """Wall time (s), CPU time (s) and cycles of ``controller`` on every room."""
    scenarios = [room(seed) for seed in rooms]
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    cycles = sum(len(run(s, controller, seed).trace) for seed, s in zip(rooms, scenarios, strict=True))
    return time.perf_counter() - t0, time.process_time() - c0, cycles


def step_us(steps: int = 2000) -> float:
    """``Simulator.step`` alone: a robot driving slowly in circles in room 0."""
    scenario = room(0)
    sim = Simulator(scenario.world, scenario.start_pose, seed=0)
    t0 = time.process_time()
    for _ in range(steps):
        sim.step(0.05, 0.3, 0.25)
    return (time.process_time() - t0) / steps * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--profile", action="store_true", help="print the cProfile of one bug1 pass")
    parser.add_argument("--once", choices=BUGS, help="run this Bug once, untimed (for callgrind)")
    parser.add_argument("--rooms", type=int, default=len(ROOMS), help="rooms for --once")
    args = parser.parse_args()
    if args.once:
        print(f"{args.once}: {one_pass(args.once, range(args.rooms))[2]} cycles")
        return 0
    console = Console()
    table = Table(title=f"Bug control cycle, hand-made rooms {ROOMS.start}-{ROOMS.stop - 1} (default noise)")
    columns = ("controller", "cycles", "us per cycle (best)", "CPU us per cycle", "Simulator.step (CPU us)")
    for column in columns:
        table.add_column(column)
    step = min(step_us() for _ in range(args.repeats))
    for controller in BUGS:
        passes = [one_pass(controller) for _ in range(args.repeats)]
        wall, cpu, cycles = min(p[0] for p in passes), min(p[1] for p in passes), passes[0][2]
        per_cycle = (f"{t / cycles * 1e6:.1f}" for t in (wall, cpu))
        table.add_row(controller, str(cycles), *per_cycle, f"{step:.1f}")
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
