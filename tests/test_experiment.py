"""The experiment end to end: the CLI into a temp dir, resume after SIGKILL, the local pool
against a Dask LocalCluster and 1 worker against 2, bit for bit; the config, the database and
the tables."""

import csv
import io
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fuzzynav import ConfigError
from fuzzynav.cli import app
from fuzzynav.executors import DaskExecutor
from fuzzynav.experiment import sweep, tasks_of
from fuzzynav.experiment_config import ExperimentConfig, load_config
from fuzzynav.reproduce import CSV_COLUMNS
from fuzzynav.results_db import ResultsDb, RunRow
from fuzzynav.run import CONTROLLERS
from fuzzynav.statistics import bootstrap_mean_ci
from fuzzynav.tables import CONTROLLER_LABELS, fidelity, summarize, tables_markdown
from rich.console import Console
from typer.testing import CliRunner

SMALL_TOML = """
envs = 3
ratios = [0, 100]
seed = 5
[generator]
width_m = 16.0
height_m = 12.0
known_obstacles = 6
wall_length_m = [3.0, 8.0]
[run]
time_limit_s = 400
"""


def small_config(tmp: Path, name: str, **changes: object) -> ExperimentConfig:
    path = tmp / f"{name}.toml"
    path.write_text(SMALL_TOML)
    return load_config(path).replace(db=tmp / f"{name}.sqlite", out=tmp / name, **changes)


@pytest.fixture(scope="module")
def pool_rows(tmp_path_factory: pytest.TempPathFactory) -> list[RunRow]:
    """The small sweep on a local pool of two workers, from scratch."""
    tmp = tmp_path_factory.mktemp("pool")
    outcome = sweep(small_config(tmp, "pool", workers=2))
    assert outcome.ran == len(outcome.rows) == 3 * 2 * len(CONTROLLERS)
    return outcome.rows


def outcomes(rows: list[RunRow]) -> list[tuple[object, ...]]:
    return [r.outcome for r in rows]


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_cli_envs_4_end_to_end(tmp_path: Path) -> None:
    db, out = tmp_path / "results.sqlite", tmp_path / "out"
    args = ["reproduce", "--envs", "4", "--db", str(db), "--out", str(out), "--workers", "2", "--no-progress"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "64 runs" in result.output
    for name in ("runs.csv", "tables.md", "sweep.json", "figure2.png", "table1.png"):
        assert (out / name).is_file(), name
    for name in ("figure2.png", "table1.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    rows = read_csv(out / "runs.csv")
    assert tuple(rows[0]) == CSV_COLUMNS
    keys = {(int(r["world_seed"]), int(r["ratio_percent"]), r["controller"]) for r in rows}
    assert len(rows) == len(keys) == 64
    assert keys == {(s, p, c) for s in range(4) for p in (0, 60, 100, 140) for c in CONTROLLERS}

    # Table I's cells are the CSV's means over successes, Table II's its failure rates.
    table = (out / "tables.md").read_text()
    lines = [line for line in table.splitlines() if line.startswith("| ")]
    by_label: dict[str, list[list[str]]] = {}
    for line in lines:
        cells = [c.strip() for c in line.strip("|").split("|")]
        by_label.setdefault(cells[0], []).append(cells)
    for controller in CONTROLLERS:
        time_row, failure_row, reasons_row = by_label[CONTROLLER_LABELS[controller]]
        assert len(time_row) == len(failure_row) == 1 + 3 * 4
        failures = sum(r["success"] == "0" for r in rows if r["controller"] == controller)
        assert reasons_row[1] == "16"
        assert sum(int(n) for n in reasons_row[2:]) == failures
        for k, ratio in enumerate((0, 60, 100, 140)):
            mine = [r for r in rows if r["controller"] == controller and int(r["ratio_percent"]) == ratio]
            ok = [float(r["time_s"]) for r in mine if r["success"] == "1"]
            shown = time_row[1 + 3 * k]
            if ok:
                assert shown == f"{sum(ok) / len(ok):,.0f} ({len(ok)})"
            else:
                assert shown == "— (0)"
            failed = 100.0 * sum(r["success"] == "0" for r in mine) / len(mine)
            assert failure_row[1 + 3 * k] == f"{failed:,.1f} % of 4"
    assert "## Fidelity" in table

    # sweep.json's cost breakdown adds up to the CSV's runs and cycles.
    cost = json.loads((out / "sweep.json").read_text())["per_controller"]
    count_columns = [c for c in CSV_COLUMNS if c.startswith("n_")]
    for controller in CONTROLLERS:
        mine = [r for r in rows if r["controller"] == controller]
        assert cost[controller]["runs"] == len(mine) == 16
        assert cost[controller]["cycles"] == sum(int(r[c]) for r in mine for c in count_columns)
        assert cost[controller]["lo_calls"] == sum(int(r["n_lo"]) for r in mine)
        assert cost[controller]["timeout_runs"] == sum(r["reason"] == "timeout" for r in mine)
        assert cost[controller]["cpu_s"] > 0.0

    # Run again: everything is in the database already.
    again = CliRunner().invoke(app, args)
    assert again.exit_code == 0, again.output
    assert "0 runs now: all 64 were already in" in again.output
    assert read_csv(out / "runs.csv") == rows


def test_resume_after_sigkill_loses_and_repeats_nothing(tmp_path: Path, pool_rows: list[RunRow]) -> None:
    config = small_config(tmp_path, "killed", workers=2)
    command = [sys.executable, "-m", "fuzzynav", "reproduce", "--config", str(tmp_path / "killed.toml")]
    command += ["--db", str(config.db), "--out", str(config.out), "--workers", "2", "--no-progress"]
    total = len(pool_rows)
    log = tmp_path / "killed.log"
    with (
        open(log, "wb") as err,
        subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=err) as process,
    ):
        try:
            deadline = time.monotonic() + 120.0
            while time.monotonic() < deadline and process.poll() is None:
                if config.db.exists() and _count(config.db) >= 3:
                    break
                time.sleep(0.05)
            assert process.poll() is None, log.read_text()
        finally:
            os.killpg(process.pid, signal.SIGKILL)  # the parent and its pool, mid-sweep
            process.wait()
    assert process.returncode == -signal.SIGKILL
    kept = _count(config.db)
    assert 3 <= kept < total

    resumed = sweep(config)
    assert resumed.skipped == kept
    assert resumed.ran == total - kept
    assert _count(config.db) == total
    assert outcomes(resumed.rows) == outcomes(pool_rows)


def _count(db: Path) -> int:
    with sqlite3.connect(db) as connection:
        try:
            return int(connection.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
        except sqlite3.OperationalError:  # the table is not created yet
            return 0


def test_one_worker_gives_the_two_workers_rows(tmp_path: Path, pool_rows: list[RunRow]) -> None:
    one = sweep(small_config(tmp_path, "one", workers=1))
    assert one.workers == 1
    assert outcomes(one.rows) == outcomes(pool_rows)


@pytest.fixture
def dask_address() -> Iterator[str]:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        yield cluster.scheduler_address


def test_a_dask_cluster_gives_the_local_pools_rows(
    tmp_path: Path, pool_rows: list[RunRow], dask_address: str
) -> None:
    config = small_config(tmp_path, "dask", scheduler=dask_address)
    with DaskExecutor(dask_address) as executor:
        assert executor.workers == 2
        outcome = sweep(config, executor=executor)
    assert outcome.ran == len(pool_rows)
    assert outcomes(outcome.rows) == outcomes(pool_rows)


def test_tasks_are_every_combination_with_per_controller_hashes(tmp_path: Path) -> None:
    config = small_config(tmp_path, "tasks")
    tasks = tasks_of(config)
    assert [t.key[:3] for t in tasks] == [
        (s, r, c) for s in (5_000_000, 5_000_001, 5_000_002) for r in (0, 100) for c in CONTROLLERS
    ]
    hashes = {t.controller: t.params_hash for t in tasks}
    assert len(set(hashes.values())) == len(CONTROLLERS)
    assert all(t.params["time_limit_s"] == 400 for t in tasks)


def test_the_parameter_hash_follows_the_effective_parameters(tmp_path: Path) -> None:
    base = ExperimentConfig()
    same = ExperimentConfig(generator={"width_m": base_width()}, run={"time_limit_s": 1500.0})
    assert same.params_hash("fuzzy") == base.params_hash("fuzzy")  # defaults spelled out
    assert ExperimentConfig(run={"time_limit_s": 600}).params_hash("fuzzy") != base.params_hash("fuzzy")
    bug_only = ExperimentConfig(bug={"standoff_m": 0.3})
    assert bug_only.params_hash("fuzzy") == base.params_hash("fuzzy")
    assert bug_only.params_hash("bug1") != base.params_hash("bug1")
    # An edited rule file is a new sweep even under the same path.
    fll = tmp_path / "rules.fll"
    from fuzzynav.fuzzy import rulebase_path

    text = rulebase_path("paper").read_text()
    fll.write_text(text)
    first = ExperimentConfig(fuzzy={"rulebase": str(fll)}).params_hash("fuzzy")
    fll.write_text(text.replace("with 0.5", "with 0.45"))
    assert ExperimentConfig(fuzzy={"rulebase": str(fll)}).params_hash("fuzzy") != first


def base_width() -> float:
    from fuzzynav.scenarios import GeneratorParams

    return GeneratorParams().width_m


@pytest.mark.parametrize(
    ("toml", "field"),
    [
        ("envs = 0", "envs"),
        ("envs = 2.5", "envs"),
        ("ratios = [0, 60, 60]", "ratios"),
        ("ratios = [-10]", "ratios"),
        ("ratios = 60", "ratios"),
        ('controllers = ["fuzzy", "bug3"]', "controllers"),
        ("workers = 0", "workers"),
        ('scheduler = "localhost"', "scheduler"),
        ("colour = 3", "colour"),
        ("[generator]\nwidth_m = -4", "width_m"),
        ("[generator]\narena_m = 4", "arena_m"),
        ("[run]\nheading_gain_x = 4", "heading_gain_x"),
        ("[fuzzy]\nrulebase = 'nope'", "rulebase"),
        ("[bug]\nrulebase = 'paper'", "rulebase"),
        ("[run]\ntranslation_noise = -1", "translation_noise"),
        ("envs = [", "TOML"),
    ],
)
def test_bad_config_names_the_field(tmp_path: Path, toml: str, field: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(toml)
    with pytest.raises(ConfigError, match=field):
        load_config(path)


def test_cli_refuses_bad_options_with_exit_2(tmp_path: Path) -> None:
    runner = CliRunner()
    bad = runner.invoke(app, ["reproduce", "--ratios", "0,sixty", "--db", str(tmp_path / "x.sqlite")])
    assert bad.exit_code == 2
    assert "--ratios" in bad.output
    missing = runner.invoke(app, ["reproduce", "--config", str(tmp_path / "missing.toml")])
    assert missing.exit_code == 2
    assert "missing.toml" in missing.output


def test_config_paths_are_relative_to_the_file_and_flags_override(tmp_path: Path) -> None:
    path = tmp_path / "sub" / "c.toml"
    path.parent.mkdir()
    path.write_text('db = "r.sqlite"\nout = "o"\nenvs = 7\n')
    config = load_config(path)
    assert (config.db, config.out, config.envs) == (path.parent / "r.sqlite", path.parent / "o", 7)
    assert config.replace(envs=3, seed=None).envs == 3


def row(seed: int, ratio: int, controller: str, success: bool, time_s: float) -> RunRow:
    counts = dict.fromkeys(("n_pt", "n_rp", "n_lo", "n_oa", "n_move_to_goal", "n_follow_boundary"), 0)
    return RunRow(
        world_seed=seed,
        ratio_percent=ratio,
        controller=controller,
        params_hash="h",
        success=success,
        reason="goal" if success else "timeout",
        time_s=time_s,
        path_length_m=1.0,
        collisions=0,
        final_error_m=0.0,
        goal_distance_m=0.0,
        n_go_to_leave_point=0,
        wall_s=0.5,
        **counts,
    )


def test_the_database_keeps_a_run_once_and_refuses_other_files(tmp_path: Path) -> None:
    with ResultsDb(tmp_path / "r.sqlite") as db:
        first = row(1, 0, "fuzzy", True, 10.0)
        assert db.add(first)
        assert not db.add(row(1, 0, "fuzzy", False, 99.0))
        assert db.done(["h"]) == {first.key}
        assert db.rows([first.key, (2, 0, "fuzzy", "h")]) == [first]
    other = tmp_path / "other.sqlite"
    with sqlite3.connect(other) as connection:
        connection.execute("CREATE TABLE runs (x INTEGER)")
    with pytest.raises(ConfigError, match=r"other\.sqlite"):
        ResultsDb(other)
    (tmp_path / "text.sqlite").write_text("not a database")
    with pytest.raises(ConfigError, match=r"text\.sqlite"):
        ResultsDb(tmp_path / "text.sqlite")


def test_summary_cells_equal_brute_force_means() -> None:
    rng = np.random.default_rng(0)
    rows = [
        row(s, r, c, bool(rng.random() < 0.8), float(rng.uniform(50, 500)))
        for s in range(30)
        for r in (0, 60)
        for c in ("fuzzy", "bug1")
    ]
    summary = summarize(rows, ["fuzzy", "bug1"], [0, 60], seed=1)
    for c in ("fuzzy", "bug1"):
        for r in (0, 60):
            mine = [x for x in rows if x.controller == c and x.ratio_percent == r]
            ok = [x.time_s for x in mine if x.success]
            cell = summary.cell(c, r)
            assert cell.runs == 30
            assert cell.successes == len(ok)
            assert cell.mean_time_s == pytest.approx(np.mean(ok), rel=1e-12)
            assert cell.failure_percent == pytest.approx(100 * (30 - len(ok)) / 30)
            lo, hi = cell.time_ci_s
            assert min(ok) < lo < cell.mean_time_s < hi < max(ok)
    assert summarize(rows, ["fuzzy", "bug1"], [0, 60], seed=1) == summary  # seeded


def test_bootstrap_interval_is_seeded_and_narrows_with_data() -> None:
    rng = np.random.default_rng(3)
    small, large = rng.normal(100, 20, 20), rng.normal(100, 20, 2000)
    assert bootstrap_mean_ci(small, seed=4) == bootstrap_mean_ci(small, seed=4)
    lo_s, hi_s = bootstrap_mean_ci(small, seed=4)
    lo_l, hi_l = bootstrap_mean_ci(large, seed=4)
    assert hi_l - lo_l < (hi_s - lo_s) / 5
    # The normal-theory interval, for data this normal, is close to BCa's.
    half = 1.96 * float(np.std(large, ddof=1)) / math.sqrt(large.size)
    centre = float(large.mean())
    assert lo_l == pytest.approx(centre - half, abs=0.15 * half)
    assert hi_l == pytest.approx(centre + half, abs=0.15 * half)
    assert all(math.isnan(v) for v in bootstrap_mean_ci([5.0], seed=0))
    assert bootstrap_mean_ci([5.0, 5.0, 5.0], seed=0) == (5.0, 5.0)


def test_fidelity_reads_the_papers_structure_from_the_cells() -> None:
    paper_like = {"fuzzy": (100, 120), "bug1": (300, 340), "bug2-right": (200, 230), "bug2-left": (150, 170)}
    rows = []
    for c, (t0, t1) in paper_like.items():
        for s in range(10):
            rows.append(row(s, 0, c, True, t0 + s))
            rows.append(row(s, 140, c, not (c == "fuzzy" and s == 0), t1 + s))
    lines = fidelity(summarize(rows, list(paper_like), [0, 140], seed=0))
    assert all(line.startswith("agrees: ") for line in lines), lines
    flipped = [
        r if r.controller != "bug1" else row(r.world_seed, r.ratio_percent, "bug1", True, 50.0) for r in rows
    ]
    lines = fidelity(summarize(flipped, list(paper_like), [0, 140], seed=0))
    assert any(line.startswith("differs: the paper's order") for line in lines), lines
    markdown = tables_markdown(summarize(rows, list(paper_like), [0, 140], seed=0), rows, title="t")
    assert markdown.count("\n| Bug1 |") == 3
    assert "| fuzzy | 20 | 1 |" in markdown  # one timeout among the fuzzy controller's 20 runs


def test_the_cli_sends_runs_to_a_dask_scheduler(
    tmp_path: Path, pool_rows: list[RunRow], dask_address: str
) -> None:
    small_config(tmp_path, "cli-dask")  # writes cli-dask.toml
    out = tmp_path / "out"
    args = ["reproduce", "--config", str(tmp_path / "cli-dask.toml"), "--scheduler", dask_address]
    args += ["--db", str(tmp_path / "d.sqlite"), "--out", str(out), "--no-progress"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert f"{len(pool_rows)} runs now" in result.output
    rows = read_csv(out / "runs.csv")
    assert [(int(r["world_seed"]), int(r["ratio_percent"]), r["controller"]) for r in rows] == [
        r.key[:3] for r in pool_rows
    ]
    assert [float(r["time_s"]) for r in rows] == [r.time_s for r in pool_rows]


def test_the_progress_bar_shows_runs_rate_eta_and_failures(tmp_path: Path) -> None:
    config = small_config(tmp_path, "bar", controllers=("bug2-left",), ratios_percent=(0,), envs=2, workers=1)
    buffer = io.StringIO()
    console = Console(file=buffer, force_terminal=True, width=140)
    outcome = sweep(config, console=console)
    text = buffer.getvalue()
    assert outcome.ran == 2
    assert "2/2" in text
    assert "runs/s" in text
    assert "ETA" in text
    assert f"failures {sum(not r.success for r in outcome.rows)}" in text
