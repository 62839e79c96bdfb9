"""Pictures of runs: the world, the true and believed paths, the plans and the active behavior.

``plot_run`` draws one run as a PNG; ``plot_runs`` draws several runs on the same scenario as
panels of one figure (the paper's Figure 2 is four controllers on one world, 2 x 2).

Conventions (also in ``docs/decisions.md``): walls dark grey, known obstacles filled mid grey,
unknown obstacles hatched ``///`` on a light fill; the true path solid and coloured per cycle by
the behavior that moved the robot (``BEHAVIOR_COLORS``), the believed path dashed black; each
plan's subgoals as small dots, later plans darker; start a white circle, goal a gold star.

Figures are built on ``matplotlib.figure.Figure`` with the Agg canvas, never through pyplot, so
no global figure state is created or leaked, and the file is written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon, Rectangle

from fuzzynav._fuzzynav import ConfigError
from fuzzynav.atomic_write import write_atomically
from fuzzynav.run_result import BEHAVIORS, RunResult
from fuzzynav.scenario import Scenario
from fuzzynav.tables import CONTROLLER_LABELS, PAPER_TIME_S, Summary

__all__ = ["BEHAVIOR_COLORS", "CONTROLLER_COLORS", "plot_mean_times", "plot_run", "plot_runs"]

#: The colour of each behavior's stretch of the true path, the same in every figure.
BEHAVIOR_COLORS: Mapping[str, str] = {
    "PT": "#1f77b4",
    "RP": "#9467bd",
    "LO": "#2ca02c",
    "OA": "#d62728",
    "MOVE_TO_GOAL": "#17becf",
    "FOLLOW_BOUNDARY": "#ff7f0e",
    "GO_TO_LEAVE_POINT": "#bcbd22",
}

WALL_COLOR = "#404040"
KNOWN_COLOR = "#9e9e9e"
UNKNOWN_FILL = "#eeeeee"
UNKNOWN_EDGE = "#606060"

# One panel, in inches: a left margin for the y label, the axes, a legend column; a bottom margin
# for the x label, the axes, two title lines. Fixed (no constrained/tight layout), so a grid of
# r x c panels is exactly r x c single plots and panels line up whatever their legends hold.
_DPI = 100
_LEFT_IN = 0.75
_AXES_WIDTH_IN = 5.0
_LEGEND_WIDTH_IN = 2.4
_BOTTOM_IN = 0.6
_TITLE_HEIGHT_IN = 0.75


def plot_run(
    scenario: Scenario,
    result: RunResult,
    path: str | os.PathLike[str],
    *,
    title: str | None = None,
) -> Path:
    """Draws one run on its world and writes it as a PNG.

    Args:
        scenario: the world, start and goal the run was made on.
        result: the run; its trace gives the paths and the active behavior per cycle.
        path: where to write; must end in ``.png``. Missing parent directories are created.
        title: a first title line; the second always reads controller, seed, outcome, time.

    Returns:
        ``path`` as a ``Path``.

    Raises:
        ConfigError: ``path`` does not end in ``.png``, or the trace or plans are malformed
            (the message names the field).
    """
    return plot_runs(scenario, [result], path, titles=[title], ncols=1)


def plot_runs(
    scenario: Scenario,
    results: Sequence[RunResult],
    path: str | os.PathLike[str],
    *,
    titles: Sequence[str | None] | None = None,
    ncols: int = 2,
) -> Path:
    """Draws several runs on the same scenario as a grid of panels, one per run, in one PNG.

    Args:
        scenario: the world, start and goal every run was made on.
        results: the runs, drawn row by row.
        path: where to write; must end in ``.png``. Missing parent directories are created.
        titles: a first title line per run (``None`` entries get none), or ``None``.
        ncols: panels per row (fewer when there are fewer runs).

    Returns:
        ``path`` as a ``Path``.

    Raises:
        ConfigError: ``path`` does not end in ``.png``, ``results`` is empty, ``titles`` has the
            wrong length, ``ncols`` < 1, or a trace or plan is malformed (the message names it).
    """
    out = _png_path(path)
    if len(results) == 0:
        raise ConfigError("results: expected at least one RunResult")
    if isinstance(ncols, bool) or not isinstance(ncols, int) or ncols < 1:
        raise ConfigError(f"ncols = {ncols!r}: expected an integer >= 1")
    if titles is not None and len(titles) != len(results):
        raise ConfigError(f"titles: {len(titles)} titles for {len(results)} results")
    for i, result in enumerate(results):
        _check_result(result, f"results[{i}]" if len(results) > 1 else "result")

    cols = min(ncols, len(results))
    rows = -(-len(results) // cols)
    panel_w, panel_h = _panel_size_in(scenario)
    fig_w, fig_h = cols * panel_w, rows * panel_h
    fig = Figure(figsize=(fig_w, fig_h), dpi=_DPI)
    FigureCanvasAgg(fig)
    axes_w, axes_h = _AXES_WIDTH_IN, panel_h - _BOTTOM_IN - _TITLE_HEIGHT_IN
    for i, result in enumerate(results):
        row, col = divmod(i, cols)
        left = col * panel_w + _LEFT_IN
        bottom = (rows - 1 - row) * panel_h + _BOTTOM_IN
        ax = fig.add_axes((left / fig_w, bottom / fig_h, axes_w / fig_w, axes_h / fig_h))
        ax.set_anchor("W")  # equal aspect shrinks the box: keep it by its labels, legend beside it
        _draw_panel(ax, scenario, result, None if titles is None else titles[i])
    _save_atomically(fig, out)
    return out


def _png_path(path: str | os.PathLike[str]) -> Path:
    out = Path(path)
    if out.suffix.lower() != ".png":
        raise ConfigError(f"path = {str(out)!r}: expected a file name ending in .png")
    return out


def _check_result(result: RunResult, name: str) -> None:
    """Refuses a trace whose arrays disagree in length or shape, or plans that are not (k, 2)."""
    trace = result.trace
    n = np.shape(trace.time_s)[0] if np.ndim(trace.time_s) == 1 else None
    if n is None:
        raise ConfigError(f"{name}.trace.time_s: expected shape (n,), got {np.shape(trace.time_s)}")
    expected: dict[str, tuple[int, ...]] = {
        "true_pose": (n, 3),
        "believed_pose": (n, 3),
        "behavior": (n,),
        "inputs": (n, 5),
        "subgoal_xy": (n, 2),
    }
    for field, shape in expected.items():
        got = np.shape(getattr(trace, field))
        if got != shape:
            raise ConfigError(f"{name}.trace.{field}: expected shape {shape} (n = {n} cycles), got {got}")
    behavior = np.asarray(trace.behavior)
    if behavior.size and not np.issubdtype(behavior.dtype, np.integer):
        raise ConfigError(f"{name}.trace.behavior: expected integers, got dtype {behavior.dtype}")
    if behavior.size and (behavior.min() < 0 or behavior.max() >= len(BEHAVIORS)):
        raise ConfigError(
            f"{name}.trace.behavior: values must index BEHAVIORS (0..{len(BEHAVIORS) - 1}), "
            f"got {behavior.min()}..{behavior.max()}"
        )
    for k, plan in enumerate(result.plans_xy):
        got = np.shape(plan)
        if len(got) != 2 or got[1] != 2:
            raise ConfigError(f"{name}.plans_xy[{k}]: expected shape (k, 2), got {got}")


def _panel_size_in(scenario: Scenario) -> tuple[float, float]:
    """One panel's size in inches: the axes at the world's aspect, a legend column, a title."""
    x0, y0, x1, y1 = scenario.world.bounds
    aspect = (y1 - y0) / (x1 - x0) if x1 > x0 else 1.0
    axes_h = min(max(_AXES_WIDTH_IN * aspect, 2.5), 8.0)
    return (_LEFT_IN + _AXES_WIDTH_IN + _LEGEND_WIDTH_IN, _BOTTOM_IN + axes_h + _TITLE_HEIGHT_IN)


def _summary(result: RunResult) -> str:
    outcome = "success" if result.success else "failure"
    return f"{result.controller}, seed {result.seed}: {outcome} ({result.reason}), {result.time_s:.1f} s"


def _draw_panel(ax: Axes, scenario: Scenario, result: RunResult, title: str | None) -> None:
    world = scenario.world
    x0, y0, x1, y1 = world.bounds
    handles: list[Artist] = []

    obstacles = world.obstacles
    xs, ys = [x0, x1], [y0, y1]
    has_known = has_unknown = False
    for obstacle in obstacles:
        vertices = np.asarray(obstacle.vertices, dtype=np.float64)
        xs += [float(vertices[:, 0].min()), float(vertices[:, 0].max())]
        ys += [float(vertices[:, 1].min()), float(vertices[:, 1].max())]
        if obstacle.wall:
            patch = Polygon(vertices, closed=True, facecolor=WALL_COLOR, edgecolor=WALL_COLOR, zorder=1)
        elif obstacle.known:
            has_known = True
            patch = Polygon(vertices, closed=True, facecolor=KNOWN_COLOR, edgecolor="#505050", zorder=1)
        else:
            has_unknown = True
            patch = Polygon(
                vertices, closed=True, facecolor=UNKNOWN_FILL, edgecolor=UNKNOWN_EDGE, hatch="///", zorder=1
            )
        ax.add_patch(patch)
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="black", lw=0.8, zorder=2))
    if has_known:
        handles.append(Patch(facecolor=KNOWN_COLOR, edgecolor="#505050", label="known obstacle"))
    if has_unknown:
        handles.append(
            Patch(facecolor=UNKNOWN_FILL, edgecolor=UNKNOWN_EDGE, hatch="///", label="unknown obstacle")
        )

    trace = result.trace
    true_xy = np.asarray(trace.true_pose, dtype=np.float64)[:, :2]
    believed_xy = np.asarray(trace.believed_pose, dtype=np.float64)[:, :2]
    behavior = np.asarray(trace.behavior, dtype=np.int64)
    if len(true_xy) >= 2:
        # Row i is the pose after cycle i, so the segment from row i-1 to row i is cycle i's move.
        segments = np.stack([true_xy[:-1], true_xy[1:]], axis=1)
        seg_behavior = behavior[1:]
        colors = [BEHAVIOR_COLORS[BEHAVIORS[b]] for b in seg_behavior]
        ax.add_collection(
            LineCollection(list(segments), colors=colors, linewidths=2.5, capstyle="round", zorder=4),
            autolim=False,
        )
        for b in sorted(set(seg_behavior.tolist())):
            name = BEHAVIORS[b]
            handles.append(Line2D([], [], color=BEHAVIOR_COLORS[name], lw=2.5, label=name))
    if len(believed_xy) >= 2:
        (believed,) = ax.plot(
            believed_xy[:, 0],
            believed_xy[:, 1],
            color="black",
            ls="--",
            lw=1.0,
            zorder=5,
            label="believed path",
        )
        handles.append(believed)

    plans = [np.asarray(p, dtype=np.float64) for p in result.plans_xy]
    plans = [p for p in plans if len(p)]
    for k, subgoals in enumerate(plans):
        shade = 0.75 - 0.65 * (k / (len(plans) - 1) if len(plans) > 1 else 1.0)
        ax.plot(subgoals[:, 0], subgoals[:, 1], ls="none", marker="o", ms=3.5, color=str(shade), zorder=6)
    if plans:
        label = "subgoals" if len(plans) == 1 else f"subgoals, {len(plans)} plans (later darker)"
        handles.append(Line2D([], [], ls="none", marker="o", ms=3.5, color="0.1", label=label))

    (start,) = ax.plot(
        *scenario.start_xy, ls="none", marker="o", ms=9, mfc="white", mec="black", zorder=7, label="start"
    )
    (goal,) = ax.plot(
        *scenario.goal_xy, ls="none", marker="*", ms=14, mfc="#ffd700", mec="black", zorder=7, label="goal"
    )
    handles += [start, goal]

    pad = 0.05 * max(x1 - x0, y1 - y0, 1e-9)
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    summary = _summary(result)
    ax.set_title(summary if title is None else f"{title}\n{summary}", fontsize=10)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)


def _save_atomically(fig: Figure, path: Path) -> None:
    """Renders ``fig`` as a PNG to ``path``, atomically."""
    write_atomically(path, lambda f: fig.savefig(f, format="png", dpi=_DPI))


#: The experiment's controllers' colours in the bar chart of Table I.
CONTROLLER_COLORS: Mapping[str, str] = {
    "fuzzy": "#2ca02c",
    "bug1": "#7f7f7f",
    "bug2-left": "#1f77b4",
    "bug2-right": "#ff7f0e",
}


def plot_mean_times(summary: Summary, path: str | os.PathLike[str]) -> Path:
    """Table I as a bar chart, with its intervals and the paper's figures.

    Per ratio, a bar per controller (mean time to goal over the successes) with its 95 %
    bootstrap interval, and the paper's figure as a red diamond.

    Raises:
        ConfigError: ``path`` does not end in ``.png``.
    """
    out = _png_path(path)
    ratios, controllers = summary.ratios_percent, summary.controllers
    fig = Figure(figsize=(1.6 + 1.5 * len(ratios), 4.2), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    width = 0.8 / len(controllers)
    for k, controller in enumerate(controllers):
        xs = np.arange(len(ratios)) + (k - (len(controllers) - 1) / 2) * width
        cells = [summary.cell(controller, r) for r in ratios]
        means = np.array([c.mean_time_s for c in cells])
        lo = np.array([c.time_ci_s[0] for c in cells])
        hi = np.array([c.time_ci_s[1] for c in cells])
        err = np.vstack([np.nan_to_num(means - lo), np.nan_to_num(hi - means)])
        ax.bar(
            xs,
            np.nan_to_num(means),
            width,
            yerr=err,
            capsize=3,
            color=CONTROLLER_COLORS.get(controller, "#bbbbbb"),
            label=CONTROLLER_LABELS.get(controller, controller),
        )
        paper = [PAPER_TIME_S.get(controller, {}).get(r) for r in ratios]
        px = [x for x, v in zip(xs, paper, strict=True) if v is not None]
        py = [v for v in paper if v is not None]
        if py:
            ax.scatter(px, py, marker="D", s=28, color="#d62728", edgecolors="black", zorder=3)
    ax.scatter([], [], marker="D", s=28, color="#d62728", edgecolors="black", label="paper")
    ax.set_xticks(np.arange(len(ratios)), [f"{r} %" for r in ratios])
    ax.set_xlabel("unknown / known obstacles")
    ax.set_ylabel("mean time to goal, successful runs (s)")
    ax.set_title("Table I with 95 % bootstrap intervals")
    ax.legend(fontsize=8, frameon=False, loc="upper left")
    _save_atomically(fig, out)
    return out
