"""The ``fuzzynav`` command line."""

import math
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from fuzzynav._fuzzynav import FuzzyNavError
from fuzzynav.demo import DEFAULT_POSE, run_demo

app = typer.Typer(
    help=(
        "fuzzynav: fuzzy behavior arbitration for a Nomad 200 robot in partially known worlds.\n\n"
        "Start with `fuzzynav demo`: it builds a small room, puts the robot in it and prints one "
        "reading of its 16 sonars, 16 infrared sensors and 20 bumper switches."
    ),
    no_args_is_help=True,
    add_completion=False,
)


@app.callback()
def main() -> None:
    """Fuzzy behavior arbitration for mobile robots."""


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
        Console(stderr=True).print(f"[bold red]error:[/] {type(error).__name__}: {error}")
        raise typer.Exit(code=2) from error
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
