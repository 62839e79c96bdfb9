"""A navigation task: the true world, the start and the goal, and what the robot knows of it."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from fuzzynav._fuzzynav import ConfigError, GridMap, World

__all__ = ["Scenario"]


@dataclass(frozen=True, eq=False)
class Scenario:
    """The world (the simulator's truth), the start pose and the goal.

    The robot's map is ``known_grid``: the world's known obstacles rasterized at ``cell_m``
    (SPEC §2, 0.1 m cells). Unknown obstacles exist only in ``world``. The robot starts at
    ``start_xy`` facing ``start_theta_rad`` (by default toward the goal).

    Raises:
        ConfigError: a non-finite coordinate, or a start or goal outside the world.
    """

    world: World
    start_xy: tuple[float, float]
    goal_xy: tuple[float, float]
    start_theta_rad: float | None = None
    cell_m: float = 0.1

    def __post_init__(self) -> None:
        x0, y0, x1, y1 = self.world.bounds
        for name, point in (("start_xy", self.start_xy), ("goal_xy", self.goal_xy)):
            if len(point) != 2 or not all(math.isfinite(v) for v in point):
                raise ConfigError(f"{name} = {point!r}: expected two finite numbers")
            if not (x0 <= point[0] <= x1 and y0 <= point[1] <= y1):
                raise ConfigError(f"{name} = {point!r}: outside the world {self.world.bounds}")
        object.__setattr__(self, "start_xy", (float(self.start_xy[0]), float(self.start_xy[1])))
        object.__setattr__(self, "goal_xy", (float(self.goal_xy[0]), float(self.goal_xy[1])))
        if self.start_theta_rad is not None and not math.isfinite(self.start_theta_rad):
            raise ConfigError(f"start_theta_rad = {self.start_theta_rad!r}: must be finite")
        if not (isinstance(self.cell_m, int | float) and math.isfinite(self.cell_m) and self.cell_m > 0):
            raise ConfigError(f"cell_m = {self.cell_m!r}: expected a finite number > 0")

    @cached_property
    def known_grid(self) -> GridMap:
        """The robot's map: the world's known obstacles rasterized at ``cell_m``.

        Rasterized on first use (the Bug baselines never use it), then kept.
        """
        return self.world.rasterize(self.cell_m, known_only=True)

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """(x, y, theta): the start, facing the goal unless ``start_theta_rad`` says otherwise."""
        sx, sy = self.start_xy
        if self.start_theta_rad is not None:
            return (sx, sy, float(self.start_theta_rad))
        return (sx, sy, math.atan2(self.goal_xy[1] - sy, self.goal_xy[0] - sx))

    @property
    def straight_line_m(self) -> float:
        """The start-to-goal distance (Lumelsky's D)."""
        return math.dist(self.start_xy, self.goal_xy)
