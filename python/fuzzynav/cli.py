"""The ``fuzzynav`` command line."""

import math
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.table import Table

from fuzzynav._fuzzynav import FuzzyNavError, GridMap, Nomad200, plan
from fuzzynav.demo import DEFAULT_POSE, demo_world, run_demo

app = typer.Typer(
    help=(
        "fuzzynav: fuzzy behavior arbitration for a Nomad 200 robot in partially known worlds.\n\n"
        "Start with `fuzzynav demo`: it builds a small room, puts the robot in it and prints one "
        "reading of its 16 sonars, 16 infrared sensors and 20 bumper switches. `fuzzynav plan` "
        "plans a path with NF1 in the same room or on a ROS map file and prints its subgoals. "
        "`fuzzynav run` drives the robot across the room with the paper's fuzzy controller and "
        "can plot the run (`--plot run.png`). `fuzzynav reproduce` runs the paper's experiment: "
        "Tables I and II and Figure 2."
    ),
    no_args_is_help=True,
    add_completion=False,
    # Markdown: a docstring's wrapped lines flow into paragraphs instead of keeping its breaks.
    rich_markup_mode="markdown",
)


@app.callback()
def main() -> None:
    """Fuzzy behavior arbitration for mobile robots."""


def fail(error: FuzzyNavError) -> NoReturn:
    """Prints a fuzzynav error as one line and exits with status 2."""
    Console(stderr=True).print(f"[bold red]error:[/] {type(error).__name__}: {error}")
    raise typer.Exit(code=2) from error


@app.command()
def demo(
    seed: Annotated[int, typer.Option(help="Seed of the run: the same seed gives the same readings.")] = 0,
    x: Annotated[
        float, typer.Option(help="Robot x in metres (world frame, origin lower-left).")
    ] = DEFAULT_POSE[0],
    y: Annotated[float, typer.Option(help="Robot y in metres.")] = DEFAULT_POSE[1],
    theta_deg: Annotated[
        float, typer.Option(help="Robot heading in degrees, counter-clockwise from +x.")
    ] = 0.0,
    map_path: Annotated[
        Path | None,
        typer.Option(
            "--map", help="Simulate a ROS map_server map (YAML + PGM/PNG) instead of the demo room."
        ),
    ] = None,
) -> None:
    """Take one Nomad 200 scan in the demo room (or a map file) and print it.

    Sensor 0 faces forward and the numbering runs counter-clockwise at 22.5 degrees. "predicted"
    is what the robot's map (known obstacles only, no noise) says the sonar should read: where
    the two differ, the robot is seeing something its map does not have.
    """
    try:
        result = run_demo(seed=seed, pose=(x, y, math.radians(theta_deg)), map_path=map_path)
    except FuzzyNavError as error:
        fail(error)
    table = Table(title=f"Nomad 200 at ({x:.2f} m, {y:.2f} m, {theta_deg:.1f} deg), seed {seed}")
    for column in ("sensor", "bearing deg", "sonar m", "predicted m", "IR m"):
        table.add_column(column, justify="right")
    scan, predicted = result.scan, result.predicted
    for i, (sonar, pred, ir) in enumerate(zip(scan.sonar_m, predicted.sonar_m, scan.ir_m, strict=True)):
        table.add_row(str(i), f"{i * 22.5:.1f}", f"{sonar:.3f}", f"{pred:.3f}", f"{ir:.3f}")
    console = Console()
    console.print(table)
    closed = [str(i) for i, b in enumerate(scan.bumper) if b]
    console.print(f"bumper switches closed: {', '.join(closed) if closed else 'none'}")
    console.print(f"world: {len(result.world)} obstacles (4 walls), bounds {result.world.bounds}")


DEFAULT_GOAL = (9.0, 7.0)


@app.command(name="plan")
def plan_command(
    start: Annotated[
        tuple[float, float] | None,
        typer.Option(help="Start x y in metres; default the demo's robot position (needs it with --map)."),
    ] = None,
    goal: Annotated[
        tuple[float, float] | None,
        typer.Option(help="Goal x y in metres; default (9, 7) in the demo room (needs it with --map)."),
    ] = None,
    map_path: Annotated[
        Path | None,
        typer.Option("--map", help="Plan on a ROS map_server map (YAML + PGM/PNG) instead of the demo room."),
    ] = None,
    radius_m: Annotated[
        float | None, typer.Option(help="Robot radius in metres; default the Nomad 200's 0.2625.")
    ] = None,
    margin_m: Annotated[float, typer.Option(help="Clearance kept beyond the radius, metres.")] = 0.05,
) -> None:
    """Plan a path with NF1 on the robot's map and print its subgoals (behavior RP).

    The map's obstacles (and unknown cells) are grown by radius + margin, the NF1 wavefront runs
    from the goal, the path descends it from the start and is cut into straight collision-free
    segments whose end points are the subgoals. A start or goal in an obstacle, off the map or
    cut off from the other is reported as a PlanningError (exit status 2).
    """
    if map_path is not None and (start is None or goal is None):
        raise typer.BadParameter("--map needs --start and --goal", param_hint="--start/--goal")
    start_xy = start if start is not None else (DEFAULT_POSE[0], DEFAULT_POSE[1])
    goal_xy = goal if goal is not None else DEFAULT_GOAL
    radius = radius_m if radius_m is not None else Nomad200().body_radius_m
    try:
        grid = GridMap.load(map_path) if map_path is not None else demo_world().rasterize(0.1)
        result = plan(grid, start_xy, goal_xy, radius, margin_m)
    except FuzzyNavError as error:
        fail(error)
    where = str(map_path) if map_path is not None else "the demo room's known map"
    table = Table(title=f"NF1 plan on {where}, {grid.shape[0]} x {grid.shape[1]} cells of {grid.cell_m} m")
    for column in ("subgoal", "x m", "y m", "leg m"):
        table.add_column(column, justify="right")
    previous = start_xy
    for i, (sx, sy) in enumerate(result.subgoals_xy.tolist()):
        leg = math.dist(previous, (sx, sy))
        table.add_row(str(i + 1), f"{sx:.3f}", f"{sy:.3f}", f"{leg:.3f}")
        previous = (sx, sy)
    console = Console()
    console.print(table)
    console.print(
        f"from ({start_xy[0]:.3f}, {start_xy[1]:.3f}) to ({goal_xy[0]:.3f}, {goal_xy[1]:.3f}): "
        f"{len(result.subgoals_xy)} subgoals, {result.length_m:.3f} m, "
        f"{len(result.path_cells)} path cells, clearance {radius + margin_m:.4f} m"
    )


DEFAULT_START = (1.0, 4.0)


@app.command(name="run")
def run_command(
    controller: Annotated[
        str, typer.Option(help="Controller: fuzzy, bug1, bug2-left or bug2-right.")
    ] = "fuzzy",
    seed: Annotated[
        int, typer.Option(help="Seed of the run: noise, bias and readings all come from it.")
    ] = 0,
    rulebase: Annotated[
        str | None,
        typer.Option(help="fuzzy: a shipped rulebase (paper, paper-r1-pa-low, ...) or an FLL path [paper]."),
    ] = None,
    time_limit_s: Annotated[float, typer.Option(help="Simulated seconds before the run fails.")] = 1500.0,
    localize: Annotated[
        bool | None, typer.Option(help="fuzzy: let LO correct the belief (--no-localize: odometry) [on].")
    ] = None,
    plot: Annotated[Path | None, typer.Option(help="Write a PNG of the run here.")] = None,
) -> None:
    """Drive the robot from (1, 4) to (9, 7) across the demo room and print a summary.

    The room has known boxes and a pillar (in the robot's map) and one unknown box on the way.
    Each 0.25 s cycle the fuzzy controller computes PA, SI, SD, DS and TL, evaluates the rule
    file and runs one behavior: PT (path tracking), OA (VFH), RP (NF1 replanning) or LO
    (localization). The Bug baselines ignore the map: they head for the goal and follow
    obstacle boundaries (bug2-left turns left at a hit, bug2-right right). The plot shows known
    obstacles filled, unknown hatched, the true path coloured by behavior or Bug state, the
    believed path dashed and every plan's subgoals.
    """
    from fuzzynav.run import run
    from fuzzynav.scenario import Scenario

    if plot is not None and plot.suffix.lower() != ".png":
        raise typer.BadParameter(f"{plot}: the plot is a PNG, name it *.png", param_hint="--plot")
    fuzzy_only: dict[str, Any] = {
        k: v for k, v in (("rulebase", rulebase), ("localize", localize)) if v is not None
    }
    if controller != "fuzzy" and fuzzy_only:
        raise typer.BadParameter(
            f"--{next(iter(fuzzy_only))} is an option of the fuzzy controller", param_hint="--controller"
        )
    try:
        scenario = Scenario(demo_world(), DEFAULT_START, DEFAULT_GOAL)
        result = run(scenario, controller, seed, time_limit_s=time_limit_s, **fuzzy_only)
    except FuzzyNavError as error:
        fail(error)
    what = f", rulebase {rulebase or 'paper'}" if controller == "fuzzy" else ""
    table = Table(title=f"{controller} on the demo room, seed {seed}{what}")
    table.add_column("metric")
    table.add_column("value", justify="right")
    rows = [
        ("success", f"{result.success} ({result.reason})"),
        ("time s", f"{result.time_s:.2f}"),
        ("path length m", f"{result.path_length_m:.3f}"),
        ("collisions", str(result.collisions)),
        ("final belief error m", f"{result.final_error_m:.3f}"),
        ("distance to goal m", f"{result.goal_distance_m:.3f}"),
        ("cycles", str(len(result.trace))),
        ("plans", str(len(result.plans_xy))),
    ]
    rows += [(f"cycles of {name}", str(n)) for name, n in sorted(result.behavior_counts.items())]
    for row in rows:
        table.add_row(*row)
    console = Console()
    console.print(table)
    if plot is not None:
        from fuzzynav.plotting import plot_run

        try:
            written = plot_run(scenario, result, plot)
        except FuzzyNavError as error:
            fail(error)
        console.print(f"plot written to {written}")


#: ``--quick``: the same tables from this many worlds (about 20 s on two cores).
QUICK_ENVS = 40


def _csv_list(text: str | None, name: str) -> tuple[str, ...] | None:
    if text is None:
        return None
    items = tuple(s.strip() for s in text.split(",") if s.strip())
    if not items:
        raise typer.BadParameter(f"{text!r}: expected a comma-separated list", param_hint=name)
    return items


def _ratios(text: str | None) -> tuple[int, ...] | None:
    items = _csv_list(text, "--ratios")
    if items is None:
        return None
    try:
        return tuple(int(s) for s in items)
    except ValueError:
        raise typer.BadParameter(
            f"{text!r}: expected whole percents such as 0,60,100,140", param_hint="--ratios"
        ) from None


@app.command()
def reproduce(
    envs: Annotated[int | None, typer.Option(help="Worlds to generate [200; 40 with --quick].")] = None,
    ratios: Annotated[
        str | None, typer.Option(help="Unknown per known obstacles, percent, comma-separated [0,60,100,140].")
    ] = None,
    controllers: Annotated[
        str | None, typer.Option(help="Comma-separated [fuzzy,bug1,bug2-left,bug2-right].")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="Local worker processes [all cores].")] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Send the runs to a Dask scheduler (tcp://host:8786) instead.")
    ] = None,
    db: Annotated[
        Path | None, typer.Option(help="SQLite file the runs are committed to [results.sqlite].")
    ] = None,
    out: Annotated[
        Path | None, typer.Option(help="Directory for runs.csv, tables.md and figures [results].")
    ] = None,
    seed: Annotated[
        int | None, typer.Option(help="The sweep's seed: world i has seed S x 1,000,000 + i [0].")
    ] = None,
    config: Annotated[
        Path | None, typer.Option(help="A TOML file of these settings and of generator/run parameters.")
    ] = None,
    quick: Annotated[bool, typer.Option(help="The same tables from 40 worlds: about 20 s.")] = False,
    progress: Annotated[bool, typer.Option(help="Show the progress bar.")] = True,
) -> None:
    """Reproduce the paper's experiment: Tables I and II and Figure 2.

    Generates the worlds (known walls and boxes, plus unknown boxes at each ratio), runs every
    controller on every world at every ratio in parallel, commits each finished run to the SQLite
    file at once and skips what it already holds, so an interrupted sweep resumes where it
    stopped. Then it prints Table I (mean time to goal over successful runs, 95 % bootstrap
    intervals, the paper's figures beside) and Table II (failure rates), and writes runs.csv,
    tables.md, sweep.json, figure2.png and table1.png into --out. Settings come from --config,
    then these options.
    """
    from fuzzynav.experiment_config import ExperimentConfig, load_config
    from fuzzynav.reproduce import reproduce as run_reproduction
    from fuzzynav.tables import fidelity, rich_tables

    console = Console()
    try:
        base = load_config(config) if config is not None else ExperimentConfig()
        if quick and envs is None:
            envs = QUICK_ENVS
        settings = base.replace(
            envs=envs,
            ratios_percent=_ratios(ratios),
            controllers=_csv_list(controllers, "--controllers"),
            workers=workers,
            scheduler=scheduler,
            db=db,
            out=out,
            seed=seed,
        )
        n = settings.envs * len(settings.ratios_percent) * len(settings.controllers)
        console.print(
            f"{n:,} runs: {settings.envs} worlds x {len(settings.ratios_percent)} ratios x "
            f"{len(settings.controllers)} controllers; results in {settings.db}"
        )
        done = run_reproduction(settings, console=console if progress else None)
    except FuzzyNavError as error:
        fail(error)
    for table in rich_tables(done.summary):
        console.print(table)
    for line in fidelity(done.summary):
        console.print(f"- {line}")
    o = done.outcome
    if o.ran:
        console.print(
            f"{o.ran:,} runs now and {o.skipped:,} already in {settings.db}, {o.wall_s:.1f} s on "
            f"{o.workers} workers, {o.ran / o.wall_s:.1f} runs/s"
        )
    else:
        console.print(f"0 runs now: all {o.skipped:,} were already in {settings.db}")
    console.print("wrote " + ", ".join(str(p) for p in done.files))
