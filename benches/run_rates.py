"""The run figures the README quotes, from the scenarios the tests use: success rates and
collisions of the fuzzy controller on the seeded hand-made rooms (known-only and with five
unknown boxes), the 290 m switchback corridor with and without LO, and the Bug baselines on
the same rooms and on the Bug tests' separated-box worlds, 50 seeds each. The tests assert
floors under these numbers; this prints the numbers.

Run from the repository root (with fuzzynav installed)::

    python benches/run_rates.py      # about half a minute
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from bug_worlds import separated_boxes
from fuzzynav import Scenario, run
from hand_made_worlds import room
from rich.console import Console
from rich.table import Table
from test_fuzzy_run import serpentine

BUGS = ("bug1", "bug2-left", "bug2-right")


def world(family: str, seed: int, unknown: int) -> Scenario:
    """The tests' scenario of ``seed``: a hand-made room, or a separated-box world (the Bugs')."""
    return room(seed, unknown) if family == "rooms" else separated_boxes(seed)[0]


def main() -> int:
    console = Console()
    table = Table(title="Runs on the tests' seeded scenarios (default noise)")
    for column in ("controller", "scenarios", "reached", "collisions", "mean time s", "failures"):
        table.add_column(column)
    n = 50
    cases = [("fuzzy", "rooms", 0), ("fuzzy", "rooms", 5)]
    cases += [(bug, family, 0) for family in ("rooms", "separated boxes") for bug in BUGS]
    for controller, family, unknown in cases:
        # The fuzzy rows keep the 600 s limit they were quoted with; the Bugs run to their own
        # 1,500 s limit, as the tests do.
        limit_s = 600.0 if controller == "fuzzy" else 1500.0
        results = [
            run(world(family, seed, unknown), controller, seed, time_limit_s=limit_s) for seed in range(n)
        ]
        reached = [r for r in results if r.success]
        failures = ", ".join(f"{r.seed}:{r.reason}" for r in results if not r.success) or "-"
        table.add_row(
            controller,
            f"{n} {family}, {unknown} unknown boxes",
            f"{len(reached)}/{n}",
            str(sum(r.collisions for r in results)),
            f"{statistics.mean(r.time_s for r in reached):.1f}" if reached else "-",
            failures,
        )
    console.print(table)
    for localize in (False, True):
        r = run(serpentine(), seed=4, localize=localize)
        console.print(
            f"290 m switchback corridor, seed 4, LO {'on' if localize else 'off'}: {r.reason}, "
            f"{r.path_length_m:.1f} m driven, final belief error {r.final_error_m:.3f} m"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
