"""Worlds for the Bug baseline tests: seeded separated boxes, a closed room, a U-trap, a spiral.

``separated_boxes`` draws a 14 m x 10 m arena with up to five boxes so far apart (and from the
arena walls) that the robot following one box at its standoff never senses another, so each
box's standoff boundary is its own convex curve and Lumelsky's bounds apply per box.
"""

import math

from fuzzynav import Rng, Scenario, World

#: Box gap: two standoff boundaries (0.5625 m each) plus the body and the IR range margin.
GAP_M = 2.2
#: Clearance of every box from the arena walls and from the start and goal.
WALL_GAP_M = 1.6
CLEAR_M = 1.0


def _gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Distance between two axis-aligned boxes (0 when they overlap)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)


def separated_boxes(seed: int) -> tuple[Scenario, list[tuple[float, float, float, float]]]:
    """A scenario of ``seed`` and its boxes (x0, y0, x1, y1), at least one on the M-line's way."""
    rng = Rng(seed, 11)
    width, height = 14.0, 10.0
    while True:
        start, goal = (1.0, rng.uniform(1.5, 8.5)), (13.0, rng.uniform(1.5, 8.5))
        boxes: list[tuple[float, float, float, float]] = []
        for _ in range(40):
            if len(boxes) == 5:
                break
            sx, sy = rng.uniform(0.4, 2.2), rng.uniform(0.4, 2.2)
            cx = rng.uniform(WALL_GAP_M + sx / 2, width - WALL_GAP_M - sx / 2)
            cy = rng.uniform(WALL_GAP_M + sy / 2, height - WALL_GAP_M - sy / 2)
            box = (cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2)
            if any(_gap(box, other) < GAP_M for other in boxes):
                continue
            if any(_gap(box, (p[0], p[1], p[0], p[1])) < CLEAR_M + 0.5 for p in (start, goal)):
                continue
            boxes.append(box)
        if not any(mline_crosses(box, start, goal, 0.5625) for box in boxes):
            continue
        world = World(width, height)
        for box in boxes:
            world.add_box(*box)
        return Scenario(world, start, goal), boxes


def mline_crosses(
    box: tuple[float, float, float, float],
    start: tuple[float, float],
    goal: tuple[float, float],
    inflate_m: float,
) -> bool:
    """Whether the start-goal segment passes within ``inflate_m`` of ``box`` (sampled finely)."""
    n = 400
    for i in range(n + 1):
        t = i / n
        x, y = start[0] + t * (goal[0] - start[0]), start[1] + t * (goal[1] - start[1])
        if _gap(box, (x, y, x, y)) < inflate_m:
            return True
    return False


def closed_room() -> Scenario:
    """The goal inside a 3 m x 3 m room walled by four 0.2 m boxes; the start outside."""
    world = World(12.0, 8.0)
    x0, y0, x1, y1, t = 6.0, 2.5, 9.0, 5.5, 0.2
    world.add_box(x0, y0, x1, y0 + t)
    world.add_box(x0, y1 - t, x1, y1)
    world.add_box(x0, y0, x0 + t, y1)
    world.add_box(x1 - t, y0, x1, y1)
    return Scenario(world, (1.5, 4.0), (7.5, 4.0))


def u_trap() -> Scenario:
    """A U open toward the start, the goal behind its back wall: the robot drives into it."""
    world = World(14.0, 10.0)
    world.add_box(6.0, 3.0, 8.0, 3.3)  # lower arm
    world.add_box(6.0, 6.7, 8.0, 7.0)  # upper arm
    world.add_box(7.7, 3.0, 8.0, 7.0)  # back wall
    return Scenario(world, (2.0, 5.0), (12.0, 5.0))


def spiral() -> Scenario:
    """A square spiral of 0.2 m walls around the start, open once; the goal outside it."""
    world = World(16.0, 12.0)
    t = 0.2
    # Outer square 2..12 x 1.5..10.5 with an opening at the bottom-left; an inner wall pocket.
    world.add_box(3.0, 1.5, 12.0, 1.5 + t)  # bottom (opening from x = 2 to 3)
    world.add_box(12.0 - t, 1.5, 12.0, 10.5)  # right
    world.add_box(2.0, 10.5 - t, 12.0, 10.5)  # top
    world.add_box(2.0, 3.5, 2.0 + t, 10.5)  # left (open below y = 3.5)
    # Inner walls: a C around the start, open toward the right, so the way out winds around.
    world.add_box(4.0, 3.5, 10.0, 3.5 + t)  # inner bottom
    world.add_box(4.0, 8.5 - t, 10.0, 8.5)  # inner top
    world.add_box(4.0, 3.5, 4.0 + t, 8.5)  # inner left
    return Scenario(world, (6.0, 6.0), (14.5, 6.0))


def box_by_the_wall(gap_m: float) -> Scenario:
    """A box ``gap_m`` above the arena's bottom wall, across the M-line y = 2.5."""
    world = World(12.0, 8.0)
    world.add_box(5.0, gap_m, 7.0, 4.0)
    return Scenario(world, (1.5, 2.5), (10.5, 2.5))
