"""Replanning: obstacles the VFH certainty grid has sensed, merged into the NF1 plan (SPEC §5)."""

import numpy as np
from fuzzynav import Nomad200, Rng, Vfh, World, plan

NOMAD_RADIUS_M = 0.2625


def two_door_world() -> World:
    """A wall across a 10 m x 10 m room at y = 5 with doors at x in [2, 3.2] and [7, 8.2];
    an unknown box the map does not have stands in the left door."""
    world = World(10.0, 10.0)
    world.add_box(0.0, 4.8, 2.0, 5.2)
    world.add_box(3.2, 4.8, 7.0, 5.2)
    world.add_box(8.2, 4.8, 10.0, 5.2)
    world.add_box(2.0, 4.8, 3.2, 5.2, known=False)
    return world


def test_sensed_obstacle_in_the_planned_door_moves_the_plan_to_the_other_door() -> None:
    world = two_door_world()
    grid = world.rasterize(0.1)
    start, goal = (2.6, 2.5), (2.6, 8.0)
    first = plan(grid, start, goal, NOMAD_RADIUS_M)
    door_y = np.abs(first.path_xy[:, 1] - 5.0).argmin()
    assert 2.0 < first.path_xy[door_y, 0] < 3.2, "the map alone plans through the left door"

    # The robot drives up to the door and looks at it: the unknown box fills the certainty grid.
    robot, rng = Nomad200(), Rng(3)
    vfh = Vfh(grid, robot=robot)
    for y in np.linspace(2.5, 3.6, 12):
        pose = (2.6, float(y), np.pi / 2)
        scan = robot.read(world, pose, rng)
        vfh.update(pose, scan.sonar_m, scan.ir_m)
    sensed = vfh.certainty >= 3
    cell = grid.world_to_cell(2.6, 4.85)
    assert cell is not None
    row, col = cell
    assert sensed[row - 1 : row + 2, col - 3 : col + 4].any(), "the box in the door was sensed"

    before = grid.occupancy.copy()
    second = plan(grid, (2.6, 3.6), goal, NOMAD_RADIUS_M, sensed=sensed)
    np.testing.assert_array_equal(grid.occupancy, before)
    door_y = np.abs(second.path_xy[:, 1] - 5.0).argmin()
    assert 7.0 < second.path_xy[door_y, 0] < 8.2, "the replanned path takes the right door"
    # The same merge through GridMap.with_occupied gives the same plan.
    third = plan(grid.with_occupied(sensed), (2.6, 3.6), goal, NOMAD_RADIUS_M)
    np.testing.assert_array_equal(third.path_xy, second.path_xy)
    # What the robot has seen is blocked in the configuration space planned in.
    assert second.c_space[sensed].all()
    cells = second.path_cells
    assert not sensed[cells[:, 0], cells[:, 1]].any()
