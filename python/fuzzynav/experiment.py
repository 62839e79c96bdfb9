"""The paper's experiment (SPEC §11): every controller on every generated world at every ratio.

``sweep(config)`` runs what the results database does not hold yet, in parallel, committing
each run as it finishes, and returns every row of the sweep. A run is a pure function of its
``RunTask`` (world seed, ratio, controller, parameters): the same sweep gives the same rows, bit
for bit, on one worker or many, in a local pool or on a Dask cluster, in one go or resumed.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from fuzzynav.executors import Executor, make_executor
from fuzzynav.experiment_config import ExperimentConfig
from fuzzynav.results_db import ResultsDb, RunKey, RunRow
from fuzzynav.run import run
from fuzzynav.scenario import Scenario
from fuzzynav.scenarios import generate

__all__ = ["RunTask", "SweepOutcome", "run_task", "scenario_of", "sweep"]


@dataclass(frozen=True)
class RunTask:
    """Everything one run depends on; what a worker gets."""

    world_seed: int
    ratio_percent: int
    controller: str
    params_hash: str
    generator: dict[str, Any] = field(hash=False)
    params: dict[str, Any] = field(hash=False)

    @property
    def key(self) -> RunKey:
        """The run's key in the results database."""
        return (self.world_seed, self.ratio_percent, self.controller, self.params_hash)


def scenario_of(world_seed: int, ratio_percent: int, generator: dict[str, Any]) -> Scenario:
    """The generated world of a run."""
    return generate(world_seed, ratio_percent / 100.0, **generator)


def run_task(task: RunTask) -> RunRow:
    """Generates the task's world and runs its controller there (in a worker process)."""
    scenario = scenario_of(task.world_seed, task.ratio_percent, task.generator)
    start = time.perf_counter()
    result = run(scenario, task.controller, task.world_seed, **task.params)
    return RunRow.from_result(task.key, result, time.perf_counter() - start)


def tasks_of(config: ExperimentConfig) -> list[RunTask]:
    """The sweep's runs, world by world, then ratio, then controller."""
    hashes = {c: config.params_hash(c) for c in config.controllers}
    generator = dict(config.generator)
    return [
        RunTask(seed, ratio, controller, hashes[controller], generator, config.run_params(controller))
        for seed in config.world_seeds
        for ratio in config.ratios_percent
        for controller in config.controllers
    ]


@dataclass(frozen=True)
class SweepOutcome:
    """A finished sweep: every row (in task order), and what this call did."""

    rows: list[RunRow]
    ran: int
    skipped: int
    wall_s: float
    workers: int


def sweep(
    config: ExperimentConfig,
    *,
    console: Console | None = None,
    executor: Executor | None = None,
    on_row: Callable[[RunRow], None] | None = None,
) -> SweepOutcome:
    """Runs every run of ``config`` not yet in ``config.db``, committing each as it finishes.

    Args:
        config: the sweep.
        console: where the progress bar goes (None: no progress bar).
        executor: where runs execute (None: ``config.workers`` local processes, or the Dask
            scheduler at ``config.scheduler``); closed by the caller when given.
        on_row: called in this process with every new row, after it is committed.

    Returns:
        Every row of the sweep, those from earlier calls included, in task order.

    Raises:
        ConfigError: a bad database or scheduler.
    """
    tasks = tasks_of(config)
    start = time.perf_counter()
    with ResultsDb(config.db) as db:
        done = db.done({t.params_hash for t in tasks})
        todo = [t for t in tasks if t.key not in done]
        owned = executor is None and todo
        pool = make_executor(config.workers, config.scheduler) if owned else executor
        workers = pool.workers if pool is not None else 0
        try:
            if todo and pool is not None:
                _execute(pool, todo, db, len(tasks) - len(todo), len(tasks), console, on_row)
        finally:
            if owned and pool is not None:
                pool.close()
        rows = db.rows(t.key for t in tasks)
    return SweepOutcome(rows, len(todo), len(tasks) - len(todo), time.perf_counter() - start, workers)


def _execute(
    pool: Executor,
    todo: list[RunTask],
    db: ResultsDb,
    already: int,
    total: int,
    console: Console | None,
    on_row: Callable[[RunRow], None] | None,
) -> None:
    progress = Progress(
        TextColumn("[bold]runs"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rate]}"),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        TextColumn("failures {task.fields[failures]}"),
        console=console,
        disable=console is None,
    )
    failures = 0
    start = time.perf_counter()
    with progress:
        bar = progress.add_task("runs", total=total, completed=already, rate="", failures=0)
        for i, row in enumerate(pool.map_unordered(run_task, todo), start=1):
            db.add(row)
            failures += not row.success
            rate = i / max(time.perf_counter() - start, 1e-9)
            progress.update(bar, advance=1, rate=f"{rate:.1f} runs/s", failures=failures)
            if on_row is not None:
                on_row(row)
