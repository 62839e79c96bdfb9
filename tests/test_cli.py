"""The `fuzzynav` command line, through typer's CliRunner."""

import os
import re
from pathlib import Path

import pytest
from fuzzynav.cli import app
from typer.testing import CliRunner

ROW = re.compile(
    r"^\W*(\d+)\s*\W\s*(\d+\.\d)\s*\W\s*(\d+\.\d{3})\s*\W\s*(\d+\.\d{3})\s*\W\s*(\d+\.\d{3})\W*$"
)


def depot_yaml() -> Path:
    env = os.environ.get("FUZZYNAV_SHARED")
    root = Path(env) if env else Path(__file__).resolve().parents[2] / "shared"
    return root / "maps" / "depot" / "depot.yaml"


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def sensor_rows(output: str) -> list[tuple[int, float, float, float, float]]:
    rows = []
    for line in output.splitlines():
        m = ROW.match(line)
        if m:
            i, bearing, sonar, predicted, ir = m.groups()
            rows.append((int(i), float(bearing), float(sonar), float(predicted), float(ir)))
    return rows


def test_help_lists_demo(runner: CliRunner) -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0, result.output
    assert "demo" in result.output
    assert "Nomad 200" in result.output


def test_no_arguments_shows_help(runner: CliRunner) -> None:
    result = runner.invoke(app, [])
    assert "demo" in result.output
    assert "Usage" in result.output


def test_demo_help_explains_options(runner: CliRunner) -> None:
    result = runner.invoke(app, ["demo", "--help"])
    assert result.exit_code == 0, result.output
    for option in ("--seed", "--x", "--y", "--theta-deg", "--map"):
        assert option in result.output, option
    assert "same seed" in result.output
    assert "map_server" in result.output


def test_demo_prints_16_sensor_rows_and_a_bumper_line(runner: CliRunner) -> None:
    result = runner.invoke(app, ["demo"])
    assert result.exit_code == 0, result.output
    rows = sensor_rows(result.output)
    assert [r[0] for r in rows] == list(range(16))
    assert [r[1] for r in rows] == [i * 22.5 for i in range(16)]
    for _, _, sonar, predicted, ir in rows:
        assert 0.431 <= sonar <= 6.477
        assert 0.431 <= predicted <= 6.477
        assert 0.0 <= ir <= 0.915
    bumper = [line for line in result.output.splitlines() if line.startswith("bumper switches closed:")]
    assert bumper == ["bumper switches closed: none"]
    assert "8 obstacles (4 walls)" in result.output


def test_demo_sees_the_unknown_box_its_map_does_not_have(runner: CliRunner) -> None:
    # The unknown box is 0.775 m ahead of sensor 0 at the default pose; the map predicts the wall.
    rows = sensor_rows(runner.invoke(app, ["demo"]).output)
    _, _, sonar, predicted, ir = rows[0]
    assert abs(sonar - 0.775) < 0.1
    assert predicted > 5.0
    assert abs(ir - 0.775) < 0.05


def test_same_seed_same_output_different_seed_different_output(runner: CliRunner) -> None:
    a = runner.invoke(app, ["demo", "--seed", "1"])
    b = runner.invoke(app, ["demo", "--seed", "1"])
    c = runner.invoke(app, ["demo", "--seed", "2"])
    assert a.exit_code == b.exit_code == c.exit_code == 0
    assert a.output == b.output
    assert sensor_rows(a.output) != sensor_rows(c.output)
    # Only the noisy columns change with the seed.
    assert [r[3] for r in sensor_rows(a.output)] == [r[3] for r in sensor_rows(c.output)]


def test_demo_on_a_map_file(runner: CliRunner) -> None:
    result = runner.invoke(app, ["demo", "--map", str(depot_yaml()), "--x", "2", "--y", "2"])
    assert result.exit_code == 0, result.output
    assert len(sensor_rows(result.output)) == 16
    assert "bumper switches closed:" in result.output
    assert "(2.00 m, 2.00 m" in result.output


def test_demo_pose_options(runner: CliRunner) -> None:
    result = runner.invoke(app, ["demo", "--x", "3", "--y", "2.5", "--theta-deg", "90"])
    assert result.exit_code == 0, result.output
    assert "(3.00 m, 2.50 m, 90.0 deg)" in result.output
    assert len(sensor_rows(result.output)) == 16


def test_demo_with_a_missing_map_fails(runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["demo", "--map", str(tmp_path / "absent.yaml")])
    assert result.exit_code != 0
    # The user learns which file is missing, from the output or the error raised.
    assert "absent.yaml" in result.output + str(result.exception)
    assert "bumper switches closed" not in result.output


def test_demo_refuses_a_bad_seed(runner: CliRunner) -> None:
    result = runner.invoke(app, ["demo", "--seed", "-1"])
    assert result.exit_code != 0
    assert "seed" in result.output + str(result.exception)


SUBGOAL_ROW = re.compile(r"^\W*(\d+)\s*\W\s*(\d+\.\d{3})\s*\W\s*(\d+\.\d{3})\s*\W\s*(\d+\.\d{3})\W*$")


def subgoal_rows(output: str) -> list[tuple[int, float, float, float]]:
    rows = []
    for line in output.splitlines():
        m = SUBGOAL_ROW.match(line)
        if m:
            i, x, y, leg = m.groups()
            rows.append((int(i), float(x), float(y), float(leg)))
    return rows


def test_plan_on_the_demo_room_ends_at_the_goal_and_matches_the_api(runner: CliRunner) -> None:
    from fuzzynav import plan
    from fuzzynav.demo import demo_world

    result = runner.invoke(app, ["plan"], terminal_width=120)
    assert result.exit_code == 0, result.output
    rows = subgoal_rows(result.output)
    expected = plan(demo_world().rasterize(0.1), (4.0, 4.0), (9.0, 7.0), 0.2625)
    assert [(x, y) for _, x, y, _ in rows] == [
        (round(x, 3), round(y, 3)) for x, y in expected.subgoals_xy.tolist()
    ]
    assert rows[-1][1:3] == (9.0, 7.0)
    assert f"{expected.length_m:.3f} m" in result.output


def test_plan_on_a_real_building_map(runner: CliRunner) -> None:
    args = ["plan", "--map", str(depot_yaml()), "--start", "24.425", "11.625", "--goal", "3.625", "14.275"]
    result = runner.invoke(app, args, terminal_width=120)
    assert result.exit_code == 0, result.output
    rows = subgoal_rows(result.output)
    assert len(rows) >= 2
    assert rows[-1][1:3] == (3.625, 14.275)
    assert "0.05 m" in result.output  # the depot's cells


def test_plan_errors_exit_with_status_2_and_one_line(runner: CliRunner) -> None:
    # Inside the demo's unknown box: not in the robot's map, so it plans from there.
    result = runner.invoke(app, ["plan", "--start", "5.3", "4.0"])
    assert result.exit_code == 0, result.output
    result = runner.invoke(app, ["plan", "--start", "1.5", "1.5"], terminal_width=200)
    assert result.exit_code == 2
    assert "PlanningError: start: start (1.5, 1.5) is in an obstacle" in result.output
    result = runner.invoke(app, ["plan", "--map", str(depot_yaml())])
    assert result.exit_code == 2
    assert "--map needs --start and --goal" in result.output


def test_run_drives_across_the_demo_room_and_plots(runner: CliRunner, tmp_path: Path) -> None:
    png = tmp_path / "figures" / "run.png"
    result = runner.invoke(app, ["run", "--seed", "2", "--plot", str(png)])
    assert result.exit_code == 0, result.output
    assert re.search(r"success\W+True \(goal\)", result.output), result.output
    assert re.search(r"collisions\W+0\b", result.output), result.output
    assert "cycles of PT" in result.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The summary is the API's.
    from fuzzynav import Scenario, run
    from fuzzynav.cli import DEFAULT_GOAL, DEFAULT_START
    from fuzzynav.demo import demo_world

    api = run(Scenario(demo_world(), DEFAULT_START, DEFAULT_GOAL), seed=2)
    assert f"{api.time_s:.2f}" in result.output
    assert f"{api.path_length_m:.3f}" in result.output


def test_run_errors_exit_with_status_2(runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["run", "--rulebase", "nonexistent"])
    assert result.exit_code == 2
    assert "rulebase = 'nonexistent'" in result.output
    result = runner.invoke(app, ["run", "--controller", "bug3"])
    assert result.exit_code == 2
    assert "controller = 'bug3'" in result.output
    result = runner.invoke(app, ["run", "--plot", str(tmp_path / "run.jpg")])
    assert result.exit_code == 2
    assert ".png" in result.output


@pytest.mark.parametrize("controller", ["bug1", "bug2-left", "bug2-right"])
def test_run_drives_the_bug_baselines_too(runner: CliRunner, controller: str, tmp_path: Path) -> None:
    result = runner.invoke(app, ["run", "--controller", controller, "--plot", str(tmp_path / "bug.png")])
    assert result.exit_code == 0, result.output
    assert re.search(r"success\W+True \(goal\)", result.output), result.output
    assert (tmp_path / "bug.png").exists()
    refused = runner.invoke(app, ["run", "--controller", controller, "--rulebase", "paper"])
    assert refused.exit_code == 2
    flat = " ".join(re.sub(r"[│╭╮╰╯─]", " ", refused.output).split())
    assert "--rulebase is an option of the fuzzy controller" in flat, flat
