"""The built-in demonstration: a small partially known world and one Nomad 200 scan.

Until the experiment exists this is what ``fuzzynav demo`` runs on defaults. The world is a
10 m x 8 m room with two known boxes and a known triangular pillar (in the robot's map) and one
unknown box (only the simulator knows it), the robot near the middle facing +x.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fuzzynav._fuzzynav import GridMap, Nomad200, Rng, Scan, World

DEFAULT_POSE = (4.0, 4.0, 0.0)


def demo_world() -> World:
    """The demonstration room: known boxes and pillar, one unknown box ahead of the robot."""
    world = World(10.0, 8.0)
    world.add_box(1.0, 1.0, 2.5, 2.0)
    world.add_box(6.5, 5.0, 8.5, 6.0)
    world.add_polygon(np.array([[3.0, 6.0], [4.0, 6.0], [3.5, 7.0]]))
    world.add_box(5.0, 3.5, 5.6, 4.6, known=False)
    return world


@dataclass(frozen=True)
class DemoResult:
    """One scan of the demo, with what the robot's map predicts it should read."""

    world: World
    pose: tuple[float, float, float]
    scan: Scan
    predicted: Scan


def run_demo(
    seed: int = 0, pose: tuple[float, float, float] = DEFAULT_POSE, map_path: Path | None = None
) -> DemoResult:
    """Builds the world (or simulates a ROS map file), reads every sensor once.

    Args:
        seed: the run's seed; every noise draw comes from ``Rng(seed)``.
        pose: the robot's true pose (x, y, theta) in metres and radians.
        map_path: a ROS map_server YAML to simulate instead of the demo room.

    Returns:
        The world, the pose, the noisy scan and the noise-free known-map prediction.
    """
    world = World.from_grid(GridMap.load(map_path)) if map_path is not None else demo_world()
    robot = Nomad200()
    scan = robot.read(world, pose, Rng(seed))
    predicted = robot.predict(world, pose, known_only=True)
    return DemoResult(world=world, pose=pose, scan=scan, predicted=predicted)
