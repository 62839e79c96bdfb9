"""What the experiment's pieces outside the control loop cost, in the sweep's own worlds.

Times, best of ``--repeats``, on the default generator's worlds (36 m x 27 m, 28 known and up
to 39 unknown obstacles):

* a world's draw (``fuzzynav.scenarios`` with its cache cleared: known part, 39 unknown boxes,
  the reachability plans) and a cached ``generate`` call with its known grid;
* building a ``Localizer`` for a known grid (the distance transform, the grid as boxes);
* one ``Nomad200.read`` at random free poses of worlds at 0, 60 and 140 %.

There is no peer: the figures are compared with themselves across commits (the README and
docs/decisions.md quote them).

Run from the repository root (with fuzzynav installed)::

    python benches/bench_sweep_parts.py   # about 20 s

For instruction counts, which a shared machine's load does not move, ``--reads-once N`` makes
the same worlds and poses, then reads the first ``N`` poses of each world once, untimed: the
difference of two callgrind totals (say ``N`` = 20 and 120, with ``PYTHONHASHSEED=0``) divided
by the extra reads (24 worlds x 100) is the cost of a read from Python::

    PYTHONHASHSEED=0 valgrind --tool=callgrind python benches/bench_sweep_parts.py --reads-once 20
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from fuzzynav import Localizer, Nomad200, Rng, World
from fuzzynav.scenarios import _draw, generate, generator_params
from rich.console import Console
from rich.table import Table

SEEDS = range(8)


def best_ms(repeats: int, work: object) -> float:
    """Best wall time of ``work()`` over ``repeats``, ms."""
    assert callable(work)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        work()
        times.append(time.perf_counter() - t0)
    return min(times) * 1e3


POSES = 200


def world_poses() -> list[tuple[World, list[tuple[float, float, float]]]]:
    """The worlds of ``SEEDS`` at 0, 60 and 140 %, each with ``POSES`` random free poses."""
    p = generator_params()
    worlds_poses = []
    for seed in SEEDS:
        for ratio in (0.0, 0.6, 1.4):
            world = generate(seed, ratio).world
            draw = np.random.default_rng(seed)
            poses: list[tuple[float, float, float]] = []
            while len(poses) < POSES:
                x, y = draw.uniform(0.5, p.width_m - 0.5), draw.uniform(0.5, p.height_m - 0.5)
                if not world.collides_disk(x, y, 0.3):
                    poses.append((x, y, draw.uniform(-3.0, 3.0)))
            worlds_poses.append((world, poses))
    return worlds_poses


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--reads-once", type=int, metavar="N", help="only read N poses of each world once")
    args = parser.parse_args()
    if args.reads_once is not None:
        robot, rng = Nomad200(), Rng(1)
        worlds_poses = world_poses()
        for world, poses in worlds_poses:
            for pose in poses[: args.reads_once]:
                robot.read(world, pose, rng)
        print(f"{len(worlds_poses)} worlds x {min(args.reads_once, POSES)} reads")
        return 0

    def draws() -> None:
        _draw.cache_clear()
        for seed in SEEDS:
            generate(seed, 1.4)

    draw_ms = best_ms(args.repeats, draws) / len(SEEDS)
    generate(0, 1.0)
    cached_ms = best_ms(args.repeats, lambda: [generate(0, 1.0).known_grid for _ in range(20)]) / 20
    grids = [generate(seed, 0.0).known_grid for seed in SEEDS]
    localizer_ms = best_ms(args.repeats, lambda: [Localizer(g) for g in grids]) / len(grids)

    robot, rng = Nomad200(), Rng(1)
    worlds_poses = world_poses()
    reads = sum(len(poses) for _, poses in worlds_poses)

    def read_all() -> None:
        for world, poses in worlds_poses:
            for pose in poses:
                robot.read(world, pose, rng)

    read_us = best_ms(args.repeats, read_all) / reads * 1e3

    table = Table(title=f"The sweep's pieces, worlds {SEEDS.start}-{SEEDS.stop - 1} of the default generator")
    table.add_column("piece")
    table.add_column("time", justify="right")
    table.add_row("draw of a world (cache cleared)", f"{draw_ms:.1f} ms")
    table.add_row("cached generate + known grid", f"{cached_ms:.2f} ms")
    table.add_row("Localizer(known grid)", f"{localizer_ms:.1f} ms")
    table.add_row(f"Nomad200.read ({reads} free poses, 0/60/140 %)", f"{read_us:.2f} us")
    Console().print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
