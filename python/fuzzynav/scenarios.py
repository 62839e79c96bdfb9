"""The experiment's seeded environment generator (SPEC §11).

Walls, hallways and boxes the robot knows, and ``round(ratio x K)`` boxes it does not.

``generate(seed, ratio)`` draws from two streams of the seed: stream 0 the arena's known part
(K obstacles, the start and the goal), stream 1 the unknown boxes. So the known part is the same
at every ratio, and the unknown boxes of a lower ratio are the first ones of a higher ratio's
(each candidate is accepted or rejected given only the obstacles before it). Every obstacle keeps
``min_gap_m`` from every other and from the arena's walls, or touches them (wall segments
attached to the boundary): a passage is either wide enough for the robot to pass with its
sensors' margin, or closed. The start and goal keep ``clearance_m`` from everything. A known part
whose goal is unreachable on its own map is redrawn; an unknown box that would cut the goal off
in the true world is rejected and the next one drawn. See ``docs/decisions.md`` for the
calibration of the defaults.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from fuzzynav._fuzzynav import ConfigError, PlanningError, Rng, World, plan
from fuzzynav.scenario import Scenario

__all__ = ["GeneratorParams", "generate", "generator_params", "params_dict"]

#: The Nomad 200's body radius: reachability is planned for it (SPEC §3).
BODY_RADIUS_M = 0.2625

Box = tuple[float, float, float, float]


@dataclass(frozen=True)
class GeneratorParams:
    """The generator's knobs; defaults calibrated so that Bug2(L) averages 200-260 s at 0 %.

    Attributes:
        width_m: arena width (x).
        height_m: arena height (y).
        known_obstacles: K, the number of known obstacles.
        wall_fraction: the share of the K that are wall segments (the rest are boxes).
        wall_length_m: (min, max) length of a wall segment.
        wall_thickness_m: a wall segment's thickness.
        attached_wall_fraction: the share of wall segments that start at the arena's boundary.
        box_size_m: (min, max) side of a box, known or unknown.
        min_gap_m: the least distance between two obstacles that do not touch.
        clearance_m: the least distance from the start or the goal to any obstacle.
        edge_margin_m: how far from the boundary the start and goal are drawn.
        min_start_goal_m: the least start-to-goal distance, as a fraction of the diagonal.
        plan_margin_m: the margin beyond the body radius reachability is planned with.
        cell_m: the known map's cell size (the Scenario's ``cell_m``).
        max_ratio: unknown boxes are drawn for this ratio (or the one asked, if higher) and the
            first ``round(ratio x K)`` kept, so every ratio up to it has the same known part.
        max_draws: how many draws of a world, or of one obstacle, before giving up.
    """

    width_m: float = 36.0
    height_m: float = 27.0
    known_obstacles: int = 28
    wall_fraction: float = 0.5
    wall_length_m: tuple[float, float] = (4.0, 12.0)
    wall_thickness_m: float = 0.2
    attached_wall_fraction: float = 0.5
    box_size_m: tuple[float, float] = (0.5, 2.0)
    min_gap_m: float = 1.2
    clearance_m: float = 1.0
    edge_margin_m: float = 1.0
    min_start_goal_m: float = 0.6
    plan_margin_m: float = 0.05
    cell_m: float = 0.1
    max_ratio: float = 1.4
    max_draws: int = 2000

    def __post_init__(self) -> None:
        for name in ("width_m", "height_m", "wall_thickness_m", "min_gap_m", "clearance_m", "cell_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ConfigError(f"{name} = {value!r}: expected a finite number > 0")
        for name in ("edge_margin_m", "plan_margin_m", "max_ratio"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"{name} = {value!r}: expected a finite number >= 0")
        for name in ("wall_fraction", "attached_wall_fraction", "min_start_goal_m"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
                raise ConfigError(f"{name} = {value!r}: expected a fraction in [0, 1]")
        for name in ("known_obstacles", "max_draws"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < (name == "max_draws"):
                raise ConfigError(f"{name} = {value!r}: expected an integer >= {int(name == 'max_draws')}")
        for name in ("wall_length_m", "box_size_m"):
            value = getattr(self, name)
            if not (
                isinstance(value, tuple | list)
                and len(value) == 2
                and all(isinstance(v, int | float) and math.isfinite(v) for v in value)
                and 0 < value[0] <= value[1]
            ):
                raise ConfigError(f"{name} = {value!r}: expected (min, max) with 0 < min <= max")
            object.__setattr__(self, name, (float(value[0]), float(value[1])))
        room = min(self.width_m, self.height_m) - 2 * self.min_gap_m
        for name in ("wall_length_m", "box_size_m"):
            if getattr(self, name)[1] > room:
                raise ConfigError(
                    f"{name} = {getattr(self, name)!r}: the largest must fit the arena with min_gap_m "
                    f"on both sides (at most {room:g} m)"
                )
        if 2 * self.edge_margin_m >= min(self.width_m, self.height_m):
            raise ConfigError(f"edge_margin_m = {self.edge_margin_m!r}: leaves no room in the arena")


def generator_params(**params: Any) -> GeneratorParams:
    """``GeneratorParams`` from keywords, refusing unknown ones by name."""
    names = {f.name for f in dataclasses.fields(GeneratorParams)}
    bad = sorted(set(params) - names)
    if bad:
        raise ConfigError(f"{bad[0]} = {params[bad[0]]!r}: not a parameter of the generator")
    return GeneratorParams(**params)


def generate(seed: int, ratio: float, **params: Any) -> Scenario:
    """The scenario of ``seed`` with ``round(ratio x K)`` unknown boxes (``ratio`` 1.4 is 140 %).

    Args:
        seed: the world's seed; the same seed gives the same known part at every ratio up to
            ``max_ratio``.
        ratio: unknown obstacles per known one, >= 0.
        **params: ``GeneratorParams`` fields.

    Returns:
        A ``Scenario`` whose goal is reachable on the known map and in the true world.

    Raises:
        ConfigError: a bad ratio or parameter, or no valid world within ``max_draws`` draws
            (the parameters ask for more obstacles than the arena holds).
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"seed = {seed!r}: expected an integer >= 0")
    if (
        isinstance(ratio, bool)
        or not isinstance(ratio, int | float)
        or not (math.isfinite(ratio) and ratio >= 0)
    ):
        raise ConfigError(f"ratio = {ratio!r}: expected a finite number >= 0 (1.4 is 140 %)")
    p = generator_params(**params)
    cap = round(max(ratio, p.max_ratio) * p.known_obstacles)
    drawn = _draw(seed, p, cap)
    if drawn is None:
        raise ConfigError(
            f"ratio = {ratio!r}: no room for {cap} unknown boxes beside {p.known_obstacles} known ones "
            f"for seed {seed} in {p.max_draws} draws (arena {p.width_m} m x {p.height_m} m)"
        )
    known, start, goal, unknown = drawn
    world = World(p.width_m, p.height_m)
    for box in known:
        world.add_box(*box, known=True)
    for box in unknown[: round(ratio * p.known_obstacles)]:
        world.add_box(*box, known=False)
    return Scenario(world, start, goal, cell_m=p.cell_m)


@lru_cache(maxsize=8)
def _draw(
    seed: int, p: GeneratorParams, cap: int
) -> tuple[tuple[Box, ...], tuple[float, float], tuple[float, float], tuple[Box, ...]] | None:
    """The known obstacles, the start, the goal and ``cap`` unknown boxes of ``seed``.

    None when no draw of ``max_draws`` finds room for them.

    The draw does not depend on the ratio (only on ``cap``, the same for every ratio up to
    ``max_ratio``), so it is cached: an experiment's worker generates a world's four ratios
    (and each of them once per controller) from one draw instead of sixteen. The result is
    immutable; each ``generate`` call builds its own ``World`` from it.
    """
    known_rng, unknown_rng = Rng(seed, 0), Rng(seed, 1)
    for _ in range(p.max_draws):
        known, start, goal = _known_part(known_rng, p, seed)
        unknown = _unknown_boxes(unknown_rng, p, known, start, goal, cap)
        # Every prefix of the unknown boxes is reachable when the whole set is: fewer obstacles
        # never cut a path. (With every gap >= min_gap_m this holds by construction; the plan
        # checks it on the grid the robot plans with.)
        if unknown is not None and _reachable(p, known + unknown, start, goal):
            return tuple(known), start, goal, tuple(unknown)
    return None


def _known_part(
    rng: Rng, p: GeneratorParams, seed: int
) -> tuple[list[Box], tuple[float, float], tuple[float, float]]:
    """The K known obstacles, the start and the goal, redrawn until the goal is reachable."""
    for _ in range(p.max_draws):
        start, goal = _start_goal(rng, p)
        boxes: list[Box] = []
        for i in range(p.known_obstacles):
            wall = i < round(p.wall_fraction * p.known_obstacles)
            box = _place(rng, p, boxes, start, goal, wall)
            if box is None:
                break
            boxes.append(box)
        else:
            if _reachable(p, boxes, start, goal):
                return boxes, start, goal
    raise ConfigError(
        f"known_obstacles = {p.known_obstacles}: no valid known part for seed {seed} "
        f"in {p.max_draws} draws (arena {p.width_m} m x {p.height_m} m)"
    )


def _unknown_boxes(
    rng: Rng,
    p: GeneratorParams,
    known: list[Box],
    start: tuple[float, float],
    goal: tuple[float, float],
    count: int,
) -> list[Box] | None:
    """``count`` unknown boxes keeping their gaps, or None when one finds no room."""
    placed: list[Box] = []
    for _ in range(count):
        box = _place(rng, p, known + placed, start, goal, wall=False)
        if box is None:
            return None
        placed.append(box)
    return placed


def _start_goal(rng: Rng, p: GeneratorParams) -> tuple[tuple[float, float], tuple[float, float]]:
    """A start and a goal on opposite thirds, ``min_start_goal_m`` of the diagonal apart."""
    m = p.edge_margin_m
    min_d = p.min_start_goal_m * math.hypot(p.width_m, p.height_m)
    for _ in range(p.max_draws):
        start = (rng.uniform(m, p.width_m / 3), rng.uniform(m, p.height_m - m))
        goal = (rng.uniform(2 * p.width_m / 3, p.width_m - m), rng.uniform(m, p.height_m - m))
        if rng.uniform() < 0.5:
            start, goal = goal, start
        if math.dist(start, goal) >= min_d:
            return start, goal
    raise ConfigError(
        f"min_start_goal_m = {p.min_start_goal_m!r}: no start and goal {min_d:.2f} m apart in "
        f"{p.max_draws} draws (arena {p.width_m} m x {p.height_m} m, edge margin {p.edge_margin_m} m)"
    )


def _place(
    rng: Rng,
    p: GeneratorParams,
    others: list[Box],
    start: tuple[float, float],
    goal: tuple[float, float],
    wall: bool,
) -> Box | None:
    """One obstacle drawn until it keeps its gaps and clearances, or None after ``max_draws``."""
    w, h = p.width_m, p.height_m
    for _ in range(p.max_draws):
        if wall:
            length, t = rng.uniform(*p.wall_length_m), p.wall_thickness_m
            horizontal = rng.uniform() < 0.5
            sx, sy = (length, t) if horizontal else (t, length)
            attached = rng.uniform() < p.attached_wall_fraction
            if attached:
                # Start at the boundary, across the arena: a hallway's side.
                if horizontal:
                    x0 = 0.0 if rng.uniform() < 0.5 else w - sx
                    y0 = rng.uniform(p.min_gap_m, h - p.min_gap_m - sy)
                else:
                    y0 = 0.0 if rng.uniform() < 0.5 else h - sy
                    x0 = rng.uniform(p.min_gap_m, w - p.min_gap_m - sx)
            else:
                x0 = rng.uniform(p.min_gap_m, w - p.min_gap_m - sx)
                y0 = rng.uniform(p.min_gap_m, h - p.min_gap_m - sy)
        else:
            attached = False
            sx, sy = rng.uniform(*p.box_size_m), rng.uniform(*p.box_size_m)
            x0 = rng.uniform(p.min_gap_m, w - p.min_gap_m - sx)
            y0 = rng.uniform(p.min_gap_m, h - p.min_gap_m - sy)
        box = (x0, y0, x0 + sx, y0 + sy)
        if not attached and not _inside(box, p.min_gap_m, w, h):
            continue
        if any(_box_point_distance(box, q) < p.clearance_m for q in (start, goal)):
            continue
        if not _keeps_gap(box, others, p.min_gap_m):
            continue
        return box
    return None


def _keeps_gap(box: Box, others: list[Box], gap_m: float) -> bool:
    """Whether ``_box_gap(box, other) >= gap_m`` for every other box.

    The generator's innermost loop (a world's 68 boxes take thousands of candidates): the gap
    inlined, and its hypot skipped when one axis alone is already ``gap_m`` apart (the
    Euclidean gap is at least either axis's).
    """
    x0, y0, x1, y1 = box
    for a0, b0, a1, b1 in others:
        # max(x0 - a1, a0 - x1, 0.0) without the call, and the same for y.
        dx = x0 - a1
        if a0 - x1 > dx:
            dx = a0 - x1
        if dx >= gap_m:
            continue
        dy = y0 - b1
        if b0 - y1 > dy:
            dy = b0 - y1
        if dy >= gap_m:
            continue
        if math.hypot(max(dx, 0.0), max(dy, 0.0)) < gap_m:
            return False
    return True


def _inside(box: Box, margin: float, w: float, h: float) -> bool:
    return box[0] >= margin and box[1] >= margin and box[2] <= w - margin and box[3] <= h - margin


def _box_gap(a: Box, b: Box) -> float:
    """Euclidean distance between two axis-aligned boxes (0 when they touch or overlap)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)


def _box_point_distance(box: Box, q: tuple[float, float]) -> float:
    return _box_gap(box, (q[0], q[1], q[0], q[1]))


def _reachable(
    p: GeneratorParams, boxes: list[Box], start: tuple[float, float], goal: tuple[float, float]
) -> bool:
    world = World(p.width_m, p.height_m)
    for box in boxes:
        world.add_box(*box, known=True)
    try:
        plan(world.rasterize(p.cell_m, known_only=True), start, goal, BODY_RADIUS_M, p.plan_margin_m)
    except PlanningError:
        return False
    return True


def params_dict(p: GeneratorParams) -> dict[str, Any]:
    """The parameters as a plain dict (tuples as lists), for hashing and for the docs."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(p).items()}
