"""plot_run / plot_runs: valid PNGs of the right size, what is drawn where, atomic writes, bad input."""

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fuzzynav import ConfigError, World
from fuzzynav.plotting import BEHAVIOR_COLORS, plot_run, plot_runs
from fuzzynav.run_result import BEHAVIORS, RunResult, Trace
from fuzzynav.scenario import Scenario
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.image import imread
from numpy.typing import NDArray

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
BIG_BOX = (1.0, 0.5, 3.5, 2.5)  # lower left of the 10 m x 8 m world, clear of the path at y ~ 4


def make_scenario(extra_known: bool = False, extra_unknown: bool = False) -> Scenario:
    world = World(10.0, 8.0)
    world.add_box(6.5, 5.5, 8.5, 7.0)
    world.add_box(4.0, 5.5, 5.5, 7.0, known=False)
    if extra_known:
        world.add_box(*BIG_BOX)
    if extra_unknown:
        world.add_box(*BIG_BOX, known=False)
    return Scenario(world, start_xy=(1.0, 4.0), goal_xy=(9.0, 4.0))


def make_result(behaviors: list[str] | None = None, n: int = 81) -> RunResult:
    t = np.linspace(0.0, 40.0, n)
    x = np.linspace(1.0, 9.0, n)
    y = 4.0 + 0.3 * np.sin(x)
    theta = np.arctan(0.3 * np.cos(x))  # the heading along y = 4 + 0.3 sin(x)
    true_pose = np.column_stack([x, y, theta])
    believed_pose = true_pose + np.column_stack([np.zeros(n), np.linspace(0.0, 0.4, n), np.zeros(n)])
    if behaviors is None:  # PT, then OA around the middle, a replan, PT again; never LO
        names = ["PT"] * n
        names[3 * n // 8 : 9 * n // 16] = ["OA"] * (9 * n // 16 - 3 * n // 8)
        names[9 * n // 16 : 5 * n // 8] = ["RP"] * (5 * n // 8 - 9 * n // 16)
    else:
        names = [behaviors[i * len(behaviors) // n] for i in range(n)]
    behavior = np.array([BEHAVIORS.index(b) for b in names], dtype=np.int8)
    trace = Trace(
        time_s=t,
        true_pose=true_pose,
        believed_pose=believed_pose,
        behavior=behavior,
        inputs=np.full((n, 5), np.nan),
        subgoal_xy=np.full((n, 2), np.nan),
    )
    plans = (
        np.array([[3.0, 4.0], [5.0, 4.0], [7.0, 4.0], [9.0, 4.0]]),
        np.array([[6.0, 3.5], [7.5, 3.8], [9.0, 4.0]]),
    )
    return RunResult(
        controller="fuzzy",
        seed=7,
        success=True,
        reason="goal",
        time_s=40.0,
        path_length_m=8.4,
        collisions=0,
        final_error_m=0.4,
        goal_distance_m=0.1,
        behavior_counts={name: names.count(name) for name in set(names)},
        plans_xy=plans,
        trace=trace,
    )


def read_rgb(path: Path) -> NDArray[np.float64]:
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = np.asarray(imread(path), dtype=np.float64)
    assert image.ndim == 3
    assert image.shape[2] in (3, 4)
    return image[:, :, :3]


def luminance(rgb: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(rgb @ np.array([0.299, 0.587, 0.114]), dtype=np.float64)


def pixels_of(rgb: NDArray[np.float64], color: str, tol: float = 0.02) -> int:
    return int(np.all(np.abs(rgb - np.array(to_rgb(color))) < tol, axis=2).sum())


def test_plot_run_writes_a_png_creating_the_directory(tmp_path: Path) -> None:
    target = tmp_path / "figures" / "nested" / "run.png"
    out = plot_run(make_scenario(), make_result(), target, title="Demo world")
    assert out == target
    assert isinstance(out, Path)
    rgb = read_rgb(target)
    height, width = rgb.shape[:2]
    assert width > height > 100  # a 10 m x 8 m world plus a legend column
    assert luminance(rgb).min() < 0.3  # not blank: walls, labels
    assert os.listdir(target.parent) == ["run.png"]  # the temp file is gone
    assert oct(target.stat().st_mode & 0o777) == oct(0o644)


def test_plot_run_accepts_str_path_and_overwrites(tmp_path: Path) -> None:
    target = tmp_path / "run.png"
    target.write_bytes(b"old")
    plot_run(make_scenario(), make_result(), str(target))
    assert target.read_bytes()[:8] == PNG_SIGNATURE
    assert os.listdir(tmp_path) == ["run.png"]


def test_plot_runs_tiles_panels(tmp_path: Path) -> None:
    scenario, result = make_scenario(), make_result()
    single = read_rgb(plot_run(scenario, result, tmp_path / "one.png"))
    h, w = single.shape[:2]
    grid = read_rgb(
        plot_runs(scenario, [result] * 4, tmp_path / "grid.png", titles=["PT", None, "Bug1", "Bug2"], ncols=2)
    )
    assert grid.shape[:2] == (2 * h, 2 * w)
    column = read_rgb(plot_runs(scenario, [result] * 3, tmp_path / "col.png", ncols=1))
    assert column.shape[:2] == (3 * h, w)
    wide = read_rgb(plot_runs(scenario, [result] * 2, tmp_path / "wide.png", ncols=5))
    assert wide.shape[:2] == (h, 2 * w)  # no more columns than runs
    assert sorted(os.listdir(tmp_path)) == ["col.png", "grid.png", "one.png", "wide.png"]


def changed_region(base: NDArray[np.float64], other: NDArray[np.float64]) -> NDArray[np.bool_]:
    assert base.shape == other.shape
    return np.asarray(np.abs(base - other).max(axis=2) > 0.1)


def test_known_obstacles_are_filled_and_unknown_ones_hatched(tmp_path: Path) -> None:
    result = make_result()
    base = read_rgb(plot_run(make_scenario(), result, tmp_path / "base.png"))
    known = read_rgb(plot_run(make_scenario(extra_known=True), result, tmp_path / "known.png"))
    unknown = read_rgb(plot_run(make_scenario(extra_unknown=True), result, tmp_path / "unknown.png"))
    height, width = base.shape[:2]

    mask = changed_region(base, known)
    assert mask.sum() > 2000  # a 2.5 m x 2 m box is thousands of pixels
    rows, cols = np.nonzero(mask)
    assert cols.mean() < width / 2  # the box is in the world's lower left...
    assert rows.mean() > height / 2  # ...and image rows grow downward
    assert luminance(base)[mask].mean() > 0.95  # free space was white there
    known_lum = luminance(known)[mask].mean()
    assert known_lum < 0.7  # filled grey

    # The unknown box changes the same region, but hatched on a light fill: lighter than the
    # known fill, yet not white, and with texture (the hatch lines) inside it.
    umask = changed_region(base, unknown)
    assert umask.sum() > 200
    inside = np.zeros_like(mask)
    r0, r1, c0, c1 = rows.min(), rows.max(), cols.min(), cols.max()
    inside[r0 + 5 : r1 - 5, c0 + 5 : c1 - 5] = True
    unknown_lum = luminance(unknown)[inside]
    assert known_lum + 0.1 < unknown_lum.mean() < 0.97
    assert unknown_lum.std() > 0.05  # hatch lines, not a flat fill
    assert luminance(known)[inside].std() < 0.02  # the known fill is flat


def test_path_is_coloured_by_behavior_and_legend_names_only_those_that_ran(tmp_path: Path) -> None:
    scenario = make_scenario()
    mixed = read_rgb(plot_run(scenario, make_result(), tmp_path / "mixed.png"))
    for name in ("PT", "OA", "RP"):
        assert pixels_of(mixed, BEHAVIOR_COLORS[name]) > 20, name
    for name in ("LO", "MOVE_TO_GOAL", "FOLLOW_BOUNDARY"):
        assert pixels_of(mixed, BEHAVIOR_COLORS[name]) == 0, name

    bug = read_rgb(plot_run(scenario, make_result(["MOVE_TO_GOAL", "FOLLOW_BOUNDARY"]), tmp_path / "bug.png"))
    assert pixels_of(bug, BEHAVIOR_COLORS["MOVE_TO_GOAL"]) > 20
    assert pixels_of(bug, BEHAVIOR_COLORS["FOLLOW_BOUNDARY"]) > 20
    for name in ("PT", "OA", "RP", "LO"):
        assert pixels_of(bug, BEHAVIOR_COLORS[name]) == 0, name


def test_behavior_colors_cover_every_behavior_and_are_distinct() -> None:
    assert set(BEHAVIOR_COLORS) == set(BEHAVIORS)
    assert len({to_rgb(c) for c in BEHAVIOR_COLORS.values()}) == len(BEHAVIORS)


def test_bad_suffix_is_refused_and_writes_nothing(tmp_path: Path) -> None:
    for name in ("run.jpg", "run", "run.png.tmp"):
        with pytest.raises(ConfigError, match="path"):
            plot_run(make_scenario(), make_result(), tmp_path / "out" / name)
    assert os.listdir(tmp_path) == []


def test_malformed_traces_name_the_field(tmp_path: Path) -> None:
    scenario, good = make_scenario(), make_result()
    trace = good.trace
    bad = {
        "believed_pose": replace(good, trace=replace(trace, believed_pose=trace.believed_pose[:-1])),
        "true_pose": replace(good, trace=replace(trace, true_pose=trace.true_pose[:, :2])),
        "time_s": replace(good, trace=replace(trace, time_s=trace.time_s[:, None])),
        r"trace\.behavior": replace(
            good, trace=replace(trace, behavior=np.full(len(trace), len(BEHAVIORS), dtype=np.int8))
        ),
        "subgoal_xy": replace(good, trace=replace(trace, subgoal_xy=trace.subgoal_xy[1:])),
        r"plans_xy\[1\]": replace(good, plans_xy=(good.plans_xy[0], np.zeros((3, 3)))),
    }
    for field, result in bad.items():
        with pytest.raises(ConfigError, match=field):
            plot_run(scenario, result, tmp_path / "bad.png")
    with pytest.raises(ConfigError, match=r"results\[1\]\.trace\.believed_pose"):
        plot_runs(scenario, [good, bad["believed_pose"]], tmp_path / "bad.png")
    assert os.listdir(tmp_path) == []


def test_plot_runs_argument_errors(tmp_path: Path) -> None:
    scenario, result = make_scenario(), make_result()
    with pytest.raises(ConfigError, match="results"):
        plot_runs(scenario, [], tmp_path / "x.png")
    with pytest.raises(ConfigError, match="titles"):
        plot_runs(scenario, [result, result], tmp_path / "x.png", titles=["only one"])
    with pytest.raises(ConfigError, match="ncols"):
        plot_runs(scenario, [result], tmp_path / "x.png", ncols=0)
    assert os.listdir(tmp_path) == []


def test_failed_render_leaves_the_old_file_and_no_temp(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "run.png"
    target.write_bytes(b"old")

    def broken_savefig(self: Figure, fname: object, **kwargs: object) -> None:
        assert hasattr(fname, "write")
        fname.write(PNG_SIGNATURE + b"partial")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        plot_run(make_scenario(), make_result(), target)
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["run.png"]
    with pytest.raises(RuntimeError, match="disk full"):
        plot_run(make_scenario(), make_result(), tmp_path / "new.png")
    assert os.listdir(tmp_path) == ["run.png"]


def test_short_traces_and_no_plans_still_plot(tmp_path: Path) -> None:
    result = make_result(n=1)
    result = replace(result, plans_xy=())
    read_rgb(plot_run(make_scenario(), result, tmp_path / "short.png"))


def test_plotting_does_not_touch_pyplot(tmp_path: Path) -> None:
    code = (
        "import sys\n"
        "sys.path.insert(0, sys.argv[1])\n"
        "import test_plotting as t\n"
        "from fuzzynav.plotting import plot_run\n"
        "plot_run(t.make_scenario(), t.make_result(), sys.argv[2])\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot was imported'\n"
    )
    target = tmp_path / "run.png"
    subprocess.run(
        [sys.executable, "-c", code, str(Path(__file__).parent), str(target)], check=True, timeout=120
    )
    assert target.exists()
