"""The real building maps in shared/maps: loading, simulation as geometry, sensing."""

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fuzzynav import GridMap, Nomad200, Rng, World
from numpy.typing import NDArray
from pgm_reference import parse_pgm


def maps_dir() -> Path:
    """shared/maps beside the repository (CI clones the repo next to a copy of shared/).

    FUZZYNAV_SHARED, when set, is the shared/ directory to use instead.
    """
    env = os.environ.get("FUZZYNAV_SHARED")
    root = Path(env) if env else Path(__file__).resolve().parents[2] / "shared"
    return root / "maps"


@dataclass(frozen=True)
class RealMap:
    yaml: str
    width_px: int
    height_px: int
    cell_m: float
    origin: tuple[float, float]


MAPS = [
    RealMap("depot/depot.yaml", 604, 307, 0.05, (0.0, 0.0)),
    RealMap("warehouse/warehouse.yaml", 1006, 1674, 0.03, (-15.1, -25.0)),
    RealMap("turtlebot3_world/map.yaml", 384, 384, 0.05, (-10.0, -10.0)),
]


def read_yaml_keys(path: Path) -> dict[str, str]:
    """The flat `key: value` lines of a map YAML."""
    keys = {}
    for line in path.read_text().splitlines():
        if ":" in line and not line.lstrip().startswith("#"):
            k, v = line.split(":", 1)
            keys[k.strip()] = v.strip()
    return keys


def read_pgm(path: Path) -> NDArray[np.uint8]:
    """A binary PGM (P5, maxval 255) as (height, width) pixels, top row first; `#` comments allowed."""
    width, height, maxval, pixels = parse_pgm(path.read_bytes())
    assert maxval == 255
    return np.frombuffer(pixels, dtype=np.uint8, count=width * height).reshape(height, width)


@dataclass(frozen=True)
class Loaded:
    spec: RealMap
    grid: GridMap
    expected: NDArray[np.int8]


@pytest.fixture(scope="module", params=MAPS, ids=[m.yaml.split("/")[0] for m in MAPS])
def loaded(request: pytest.FixtureRequest) -> Loaded:
    spec: RealMap = request.param
    yaml_path = maps_dir() / spec.yaml
    keys = read_yaml_keys(yaml_path)
    assert keys.get("mode", "trinary") == "trinary"
    assert keys["negate"] == "0"
    pixels = read_pgm(yaml_path.parent / keys["image"]).astype(np.float64)
    p = (255.0 - pixels) / 255.0
    occ_t, free_t = float(keys["occupied_thresh"]), float(keys["free_thresh"])
    expected = np.where(p >= occ_t, 100, np.where(p <= free_t, 0, -1)).astype(np.int8)[::-1]
    return Loaded(spec, GridMap.load(yaml_path), expected)


def test_the_maps_are_there() -> None:
    for m in MAPS:
        assert (maps_dir() / m.yaml).is_file(), maps_dir() / m.yaml


def test_shape_origin_and_cell(loaded: Loaded) -> None:
    spec, grid = loaded.spec, loaded.grid
    assert grid.shape == (spec.height_px, spec.width_px)
    assert grid.origin == spec.origin
    assert grid.cell_m == spec.cell_m
    assert grid.width_m == pytest.approx(spec.width_px * spec.cell_m)
    assert grid.height_m == pytest.approx(spec.height_px * spec.cell_m)


def test_cells_match_an_independent_decoding(loaded: Loaded) -> None:
    grid, expected = loaded.grid, loaded.expected
    assert int(grid.occupied.sum()) == int((expected == 100).sum())
    assert int(grid.free.sum()) == int((expected == 0).sum())
    assert int(grid.unknown.sum()) == int((expected == -1).sum())
    # Occupied and free cells are present in every map, so the counts above are not vacuous
    # (depot has no unknown cell: its grey 205 is p = 0.196 <= free_thresh = 0.25).
    assert grid.occupied.any()
    assert grid.free.any()
    np.testing.assert_array_equal(grid.occupancy, expected)


def test_from_grid_rasterizes_back_to_the_same_occupied_cells(loaded: Loaded) -> None:
    grid = loaded.grid
    world = World.from_grid(grid)
    x0, y0, x1, y1 = world.bounds
    assert (x0, y0) == grid.origin
    assert x1 == pytest.approx(x0 + grid.width_m)
    assert y1 == pytest.approx(y0 + grid.height_m)
    obstacles = world.obstacles
    assert all(o.known for o in obstacles)
    assert sum(not o.wall for o in obstacles) >= 1
    back = world.rasterize(cell_m=grid.cell_m, known_only=True)
    assert back.shape == grid.shape
    assert back.origin == grid.origin
    np.testing.assert_array_equal(back.occupied, grid.occupied)


def free_cells_far_from_obstacles(grid: GridMap, clearance_cells: int) -> NDArray[np.intp]:
    """(row, col) of free cells with no occupied cell within `clearance_cells` in either axis."""
    occ = grid.occupied
    rows, cols = occ.shape
    k = clearance_cells
    padded = np.pad(occ, k, constant_values=True)
    near = np.zeros_like(occ)
    for dr in range(2 * k + 1):
        for dc in range(2 * k + 1):
            near |= padded[dr : dr + rows, dc : dc + cols]
    return np.argwhere(grid.free & ~near)


def test_a_scan_at_a_free_cell_is_finite_and_in_range(loaded: Loaded) -> None:
    grid = loaded.grid
    world = World.from_grid(grid)
    robot = Nomad200()
    candidates = free_cells_far_from_obstacles(grid, math.ceil(robot.body_radius_m / grid.cell_m) + 1)
    assert len(candidates) > 0
    row, col = candidates[len(candidates) // 2]
    x, y = grid.cell_to_world(int(row), int(col))
    assert not world.collides_disk(x, y, robot.body_radius_m)
    scan = robot.read(world, (x, y, 0.3), Rng(7))
    assert scan.sonar_m.shape == (16,)
    assert scan.ir_m.shape == (16,)
    assert scan.bumper.shape == (20,)
    assert np.all(np.isfinite(scan.sonar_m))
    assert np.all(np.isfinite(scan.ir_m))
    assert np.all((scan.sonar_m >= robot.sonar_min_range_m) & (scan.sonar_m <= robot.sonar_max_range_m))
    assert np.all((scan.ir_m >= 0.0) & (scan.ir_m <= robot.ir_max_range_m))
    assert not scan.bumper.any()
    predicted = robot.predict(world, (x, y, 0.3))
    assert np.all(
        (predicted.sonar_m >= robot.sonar_min_range_m) & (predicted.sonar_m <= robot.sonar_max_range_m)
    )


def test_rays_along_rows_stop_at_the_first_occupied_cell(loaded: Loaded) -> None:
    grid = loaded.grid
    world = World.from_grid(grid)
    occ = grid.occupied
    cell = grid.cell_m
    origins, angles, lo, hi = [], [], [], []
    rows_with_both = [r for r in range(occ.shape[0]) if occ[r].any() and grid.free[r].any()]
    assert rows_with_both
    for r in rows_with_both[:: max(1, len(rows_with_both) // 40)]:
        free_cols = np.flatnonzero(grid.free[r])
        occ_cols = np.flatnonzero(occ[r])
        for c in free_cols[:: max(1, len(free_cols) // 5)]:
            x, y = grid.cell_to_world(r, int(c))
            right = occ_cols[occ_cols > c]
            if right.size:
                # The first occupied cell to the right: the ray enters it at its left edge.
                d = (right[0] - c - 0.5) * cell
                origins.append((x, y))
                angles.append(0.0)
                lo.append(d - 1e-9)
                hi.append(d + 1e-9)
            left = occ_cols[occ_cols < c]
            if left.size:
                d = (c - left[-1] - 0.5) * cell
                origins.append((x, y))
                angles.append(math.pi)
                lo.append(d - 1e-9)
                hi.append(d + 1e-9)
    assert len(origins) >= 20
    max_range = 2 * (grid.width_m + grid.height_m)
    got = world.cast_rays(np.array(origins), np.array(angles), max_range)
    assert np.all(got >= np.array(lo)), np.flatnonzero(got < np.array(lo))
    assert np.all(got <= np.array(hi)), np.flatnonzero(got > np.array(hi))
