"""Seeded hand-made scenarios for the run tests, until the experiment's generator exists: a
14 m x 10 m room with six random known boxes and optional 0.8 m unknown ones, start on the
left wall's side, goal on the right, both clear of every box, the goal reachable on the known
map and in the true world."""

from fuzzynav import PlanningError, Rng, Scenario, World, plan

BODY_M = 0.2625


def room(seed: int, unknown: int = 0) -> Scenario:
    """The scenario of ``seed`` with ``unknown`` unknown boxes (redrawn until it is solvable)."""
    rng = Rng(seed, 7)
    while True:
        world = World(14.0, 10.0)
        boxes: list[tuple[float, float, float, float, bool]] = []
        for _ in range(6):
            cx, cy = rng.uniform(2.5, 11.5), rng.uniform(1.0, 9.0)
            sx, sy = rng.uniform(0.3, 2.5), rng.uniform(0.3, 2.5)
            boxes.append((cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2, True))
        for _ in range(unknown):
            cx, cy = rng.uniform(3.0, 11.0), rng.uniform(1.5, 8.5)
            boxes.append((cx - 0.4, cy - 0.4, cx + 0.4, cy + 0.4, False))
        start, goal = (1.0, rng.uniform(1.0, 9.0)), (13.0, rng.uniform(1.0, 9.0))
        clear = all(
            not (x0 - 0.8 < p[0] < x1 + 0.8 and y0 - 0.8 < p[1] < y1 + 0.8)
            for x0, y0, x1, y1, _ in boxes
            for p in (start, goal)
        )
        for x0, y0, x1, y1, known in boxes:
            world.add_box(x0, y0, x1, y1, known=known)
        if not clear:
            continue
        scenario = Scenario(world, start, goal)
        try:
            plan(scenario.known_grid, start, goal, BODY_M, 0.05)
            plan(world.rasterize(0.1, known_only=False), start, goal, BODY_M, 0.05)
        except PlanningError:
            continue
        return scenario
