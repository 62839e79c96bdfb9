"""``fuzzynav reproduce``: the sweep, then its files.

``runs.csv``, ``tables.md``, ``sweep.json``, ``figure2.png`` (the four controllers on one
world) and ``table1.png`` (Table I as bars).

Every file is written atomically and is a function of the sweep's rows, so a resumed sweep and
an uninterrupted one write the same files (``sweep.json``'s timings aside).
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass, fields
from pathlib import Path

from rich.console import Console

from fuzzynav.atomic_write import write_text_atomically
from fuzzynav.experiment import SweepOutcome, scenario_of, sweep
from fuzzynav.experiment_config import ExperimentConfig
from fuzzynav.results_db import COUNT_COLUMNS, RunRow
from fuzzynav.run import run
from fuzzynav.tables import CONTROLLER_LABELS, Summary, summarize, tables_markdown

__all__ = ["CSV_COLUMNS", "Reproduction", "figure2_world", "reproduce"]

#: ``runs.csv``'s columns: every ``RunRow`` field but the worker's wall time.
CSV_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(RunRow) if f.name != "wall_s")


@dataclass(frozen=True)
class Reproduction:
    """A finished ``reproduce``: the sweep, its summary and the files written."""

    outcome: SweepOutcome
    summary: Summary
    files: tuple[Path, ...]


def reproduce(config: ExperimentConfig, *, console: Console | None = None) -> Reproduction:
    """Runs the sweep (resuming from ``config.db``) and writes its files into ``config.out``."""
    outcome = sweep(config, console=console)
    # matplotlib takes seconds to import: after the sweep, not before its workers start.
    from fuzzynav.plotting import plot_mean_times, plot_runs

    summary = summarize(outcome.rows, config.controllers, config.ratios_percent, seed=config.seed)
    out = config.out
    files = [
        write_text_atomically(out / "runs.csv", runs_csv(outcome.rows)),
        write_text_atomically(
            out / "tables.md", tables_markdown(summary, outcome.rows, title=_title(config))
        ),
        write_text_atomically(out / "sweep.json", _sweep_json(config, outcome)),
        plot_mean_times(summary, out / "table1.png"),
    ]
    world, ratio = figure2_world(outcome.rows, config)
    scenario = scenario_of(world, ratio, dict(config.generator))
    results = [run(scenario, c, world, **config.run_params(c)) for c in config.controllers]
    titles = [f"{CONTROLLER_LABELS[c]}, world {world}, {ratio} % unknown" for c in config.controllers]
    files.append(plot_runs(scenario, results, out / "figure2.png", titles=titles, ncols=2))
    return Reproduction(outcome, summary, tuple(files))


def runs_csv(rows: list[RunRow]) -> str:
    """One CSV line per run, in the sweep's order."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in rows:
        writer.writerow([_csv_value(getattr(row, c)) for c in CSV_COLUMNS])
    return buffer.getvalue()


def _csv_value(value: object) -> object:
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float):
        return repr(value)  # shortest round-trip text: the CSV holds the exact doubles
    return value


def figure2_world(rows: list[RunRow], config: ExperimentConfig) -> tuple[int, int]:
    """The world and ratio Figure 2 shows.

    Like the paper's: the first world (in sweep order) on which every controller reached the
    goal, at 100 % when the sweep has it (else its highest ratio); the first world when there
    is none.
    """
    ratio = 100 if 100 in config.ratios_percent else max(config.ratios_percent)
    for seed in config.world_seeds:
        mine = [r for r in rows if r.world_seed == seed and r.ratio_percent == ratio]
        if len(mine) == len(config.controllers) and all(r.success for r in mine):
            return seed, ratio
    return config.world_seeds[0], ratio


def _title(config: ExperimentConfig) -> str:
    ratios = ", ".join(f"{r} %" for r in config.ratios_percent)
    return f"fuzzynav reproduce: {config.envs} worlds x ratios {ratios}, seed {config.seed}"


def _cost(controller: str, rows: list[RunRow]) -> dict[str, float | int]:
    """Where a controller's share of the workers' time went.

    CPU, simulated time, cycles, and the calls of the behaviors that stand the robot still for
    a costly computation (LO's matching, RP's planning).
    """
    mine = [r for r in rows if r.controller == controller]
    cycles = sum(sum(getattr(r, c) for c in COUNT_COLUMNS) for r in mine)
    cpu_s = sum(r.wall_s for r in mine)
    return {
        "runs": len(mine),
        "cpu_s": round(cpu_s, 3),
        "simulated_s_per_run": round(sum(r.time_s for r in mine) / max(len(mine), 1), 1),
        "cycles": cycles,
        "us_per_cycle": round(1e6 * cpu_s / max(cycles, 1), 1),
        "lo_calls": sum(r.n_lo for r in mine),
        "rp_calls": sum(r.n_rp for r in mine),
        "timeout_runs": sum(r.reason == "timeout" for r in mine),
        "timeout_cpu_s": round(sum(r.wall_s for r in mine if r.reason == "timeout"), 3),
    }


def _sweep_json(config: ExperimentConfig, outcome: SweepOutcome) -> str:
    report = {
        "envs": config.envs,
        "ratios_percent": list(config.ratios_percent),
        "controllers": list(config.controllers),
        "seed": config.seed,
        "runs": len(outcome.rows),
        "ran_now": outcome.ran,
        "skipped_as_done": outcome.skipped,
        "workers": outcome.workers,
        "wall_s": round(outcome.wall_s, 3),
        "runs_per_s": round(outcome.ran / outcome.wall_s, 3) if outcome.ran else None,
        "worker_run_s": round(sum(r.wall_s for r in outcome.rows), 3),
        "per_controller": {c: _cost(c, outcome.rows) for c in config.controllers},
        "params": {c: config.effective_params(c) for c in config.controllers},
        "params_hash": {c: config.params_hash(c) for c in config.controllers},
    }
    return json.dumps(report, indent=2) + "\n"
