"""GridMap: construction, masks, cell coordinates, and the ROS map_server files."""

import math
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from fuzzynav import ConfigError, GridMap, MapError
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from numpy.typing import NDArray
from pgm_reference import parse_pgm

# --- construction and masks --------------------------------------------------------------------


def test_construction_and_properties() -> None:
    occ = np.array([[0, 100, -1], [50, 0, 100]], dtype=np.int8)
    grid = GridMap(occ, 0.25, origin=(1.5, -2.0))
    assert grid.shape == (2, 3)
    assert grid.cell_m == 0.25
    assert grid.origin == (1.5, -2.0)
    assert grid.width_m == 0.75
    assert grid.height_m == 0.5
    assert grid.occupancy.dtype == np.int8
    np.testing.assert_array_equal(grid.occupancy, occ)


def test_default_origin_is_zero_and_lists_are_accepted() -> None:
    grid = GridMap([[0, 100], [-1, 7]], 0.1)
    assert grid.origin == (0.0, 0.0)
    np.testing.assert_array_equal(grid.occupancy, np.array([[0, 100], [-1, 7]], dtype=np.int8))


def test_occupancy_is_a_copy() -> None:
    occ = np.zeros((2, 2), dtype=np.int8)
    grid = GridMap(occ, 0.1)
    occ[0, 0] = 100
    assert grid.occupancy[0, 0] == 0
    out = grid.occupancy
    out[1, 1] = 100
    assert grid.occupancy[1, 1] == 0


@settings(max_examples=100, deadline=None)
@given(
    hnp.arrays(np.int8, hnp.array_shapes(min_dims=2, max_dims=2, max_side=12), elements=st.integers(-1, 100))
)
def test_masks(occ: NDArray[np.int8]) -> None:
    grid = GridMap(occ, 0.1)
    np.testing.assert_array_equal(grid.occupied, occ == 100)
    np.testing.assert_array_equal(grid.unknown, occ == -1)
    np.testing.assert_array_equal(grid.free, occ == 0)
    for mask in (grid.occupied, grid.unknown, grid.free):
        assert mask.dtype == np.bool_
        assert mask.shape == occ.shape


def test_intermediate_values_are_in_no_mask() -> None:
    grid = GridMap(np.array([[1, 50, 99]], dtype=np.int8), 0.1)
    assert not grid.occupied.any()
    assert not grid.free.any()
    assert not grid.unknown.any()


@settings(max_examples=100, deadline=None)
@given(hnp.arrays(np.bool_, hnp.array_shapes(min_dims=2, max_dims=2, max_side=12)))
def test_from_occupied(mask: NDArray[np.bool_]) -> None:
    grid = GridMap.from_occupied(mask, 0.5, origin=np.array([-1.0, 2.0]))
    np.testing.assert_array_equal(grid.occupancy, np.where(mask, 100, 0).astype(np.int8))
    np.testing.assert_array_equal(grid.occupied, mask)
    assert grid.origin == (-1.0, 2.0)


def test_equality() -> None:
    occ = np.array([[0, 100], [-1, 50]], dtype=np.int8)
    a = GridMap(occ, 0.1, origin=(1.0, 2.0))
    assert a == GridMap(occ.copy(), 0.1, origin=(1.0, 2.0))
    assert a != GridMap(occ, 0.2, origin=(1.0, 2.0))
    assert a != GridMap(occ, 0.1, origin=(1.0, 2.5))
    other = occ.copy()
    other[1, 1] = 51
    assert a != GridMap(other, 0.1, origin=(1.0, 2.0))
    assert a != GridMap(occ.reshape(1, 4), 0.1, origin=(1.0, 2.0))
    assert a != "a grid"
    assert a != occ.tolist()


# --- cell coordinates --------------------------------------------------------------------------


def test_row_zero_is_the_bottom() -> None:
    grid = GridMap(np.zeros((3, 4), dtype=np.int8), 0.5, origin=(10.0, 20.0))
    assert grid.cell_to_world(0, 0) == (10.25, 20.25)
    assert grid.cell_to_world(2, 0) == (10.25, 21.25)
    assert grid.cell_to_world(0, 3) == (11.75, 20.25)
    assert grid.world_to_cell(10.0, 20.0) == (0, 0)
    assert grid.world_to_cell(10.1, 21.4) == (2, 0)
    assert grid.world_to_cell(11.9, 20.1) == (0, 3)


def test_world_to_cell_edges_belong_to_the_upper_right_cell() -> None:
    grid = GridMap(np.zeros((3, 4), dtype=np.int8), 0.5, origin=(10.0, 20.0))
    assert grid.world_to_cell(10.5, 20.5) == (1, 1)
    assert grid.world_to_cell(10.5 - 1e-12, 20.5 - 1e-12) == (0, 0)
    # The top and right borders are outside, as is everything left of or below the origin.
    assert grid.world_to_cell(12.0, 20.1) is None
    assert grid.world_to_cell(10.1, 21.5) is None
    assert grid.world_to_cell(10.0 - 1e-12, 20.1) is None
    assert grid.world_to_cell(10.1, 20.0 - 1e-12) is None


def brute_cell(v: float, origin: float, n: int, cell: float) -> int | None:
    """The k with origin + k·cell <= v < origin + (k+1)·cell, by scanning every edge."""
    edges = [origin + k * cell for k in range(n + 1)]
    for k in range(n):
        if edges[k] <= v < edges[k + 1]:
            return k
    return None


@settings(max_examples=200, deadline=None)
@given(
    rows=st.integers(1, 20),
    cols=st.integers(1, 20),
    cell=st.floats(1e-3, 10.0),
    ox=st.floats(-1e3, 1e3),
    oy=st.floats(-1e3, 1e3),
    fx=st.floats(-0.2, 1.2),
    fy=st.floats(-0.2, 1.2),
)
def test_world_to_cell_matches_brute_force_and_round_trips(
    rows: int, cols: int, cell: float, ox: float, oy: float, fx: float, fy: float
) -> None:
    grid = GridMap(np.zeros((rows, cols), dtype=np.int8), cell, origin=(ox, oy))
    x, y = ox + fx * cols * cell, oy + fy * rows * cell
    col, row = brute_cell(x, ox, cols, cell), brute_cell(y, oy, rows, cell)
    expected = None if row is None or col is None else (row, col)
    assert grid.world_to_cell(x, y) == expected
    # Every cell's centre maps back to the cell.
    for r in {0, rows // 2, rows - 1}:
        for c in {0, cols // 2, cols - 1}:
            cx, cy = grid.cell_to_world(r, c)
            assert (cx, cy) == (ox + (c + 0.5) * cell, oy + (r + 0.5) * cell)
            assert grid.world_to_cell(cx, cy) == (r, c)


def test_cell_to_world_out_of_range() -> None:
    grid = GridMap(np.zeros((3, 4), dtype=np.int8), 0.5)
    with pytest.raises(ConfigError, match="row"):
        grid.cell_to_world(3, 0)
    with pytest.raises(ConfigError, match="col"):
        grid.cell_to_world(0, 4)


# --- save and load -----------------------------------------------------------------------------

grid_shapes = hnp.array_shapes(min_dims=2, max_dims=2, max_side=6)
origins = st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6))
cells = st.floats(1e-4, 100.0)


def assert_round_trip(
    d: Path, occ: NDArray[np.int8], cell: float, origin: tuple[float, float], mode: str
) -> None:
    """save then load gives the same grid, and leaves exactly the YAML and the PGM behind."""
    grid = GridMap(occ, cell, origin=origin)
    grid.save(d / "m.yaml", mode=mode)
    back = GridMap.load(str(d / "m.yaml"))
    assert back == grid
    np.testing.assert_array_equal(back.occupancy, occ)
    assert (back.cell_m, back.origin) == (cell, origin)
    assert sorted(p.name for p in d.iterdir()) == ["m.pgm", "m.yaml"]


@settings(max_examples=60, deadline=None)
@given(
    occ=hnp.arrays(np.int8, grid_shapes, elements=st.sampled_from([-1, 0, 100])),
    cell=cells,
    origin=origins,
)
def test_trinary_save_load_identity(
    tmp_path_factory: pytest.TempPathFactory, occ: NDArray[np.int8], cell: float, origin: tuple[float, float]
) -> None:
    assert_round_trip(tmp_path_factory.mktemp("trinary"), occ, cell, origin, "trinary")


@settings(max_examples=60, deadline=None)
@given(
    occ=hnp.arrays(np.int8, grid_shapes, elements=st.integers(-1, 100)),
    cell=cells,
    origin=origins,
)
def test_raw_save_load_identity(
    tmp_path_factory: pytest.TempPathFactory, occ: NDArray[np.int8], cell: float, origin: tuple[float, float]
) -> None:
    assert_round_trip(tmp_path_factory.mktemp("raw"), occ, cell, origin, "raw")


def test_trinary_files_are_map_saver_files(tmp_path: Path) -> None:
    occ = np.array([[100, 0, -1], [0, 0, 100]], dtype=np.int8)
    GridMap(occ, 0.05, origin=(-1.0, 2.5)).save(tmp_path / "room.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["room.pgm", "room.yaml"]
    width, height, maxval, pixels = parse_pgm((tmp_path / "room.pgm").read_bytes())
    assert (width, height, maxval) == (3, 2, 255)
    # Top image row = the grid's top row; 100 → 0, 0 → 254, -1 → 205.
    assert list(pixels) == [254, 254, 0, 0, 254, 205]
    text = (tmp_path / "room.yaml").read_text()
    keys = dict(line.split(": ", 1) for line in text.splitlines())
    assert keys["image"] == "room.pgm"
    assert keys["mode"] == "trinary"
    assert float(keys["resolution"]) == 0.05
    assert keys["negate"] == "0"
    assert float(keys["occupied_thresh"]) == 0.65
    assert float(keys["free_thresh"]) == 0.196
    assert [float(v) for v in keys["origin"].strip("[]").split(",")] == [-1.0, 2.5, 0.0]


def test_raw_files_hold_the_values(tmp_path: Path) -> None:
    occ = np.array([[100, 0, -1], [1, 50, 99]], dtype=np.int8)
    GridMap(occ, 0.05).save(tmp_path / "raw.yaml", mode="raw")
    _, _, _, pixels = parse_pgm((tmp_path / "raw.pgm").read_bytes())
    assert list(pixels) == [1, 50, 99, 100, 0, 255]
    assert "mode: raw" in (tmp_path / "raw.yaml").read_text()


def test_save_overwrites_and_leaves_no_temp_files(tmp_path: Path) -> None:
    first = GridMap(np.zeros((2, 2), dtype=np.int8), 0.1)
    second = GridMap(np.full((3, 1), 100, dtype=np.int8), 0.2, origin=(1.0, 1.0))
    first.save(tmp_path / "m.yaml")
    second.save(tmp_path / "m.yaml")
    assert GridMap.load(tmp_path / "m.yaml") == second
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]


def test_trinary_save_of_an_intermediate_value_fails_and_writes_nothing(tmp_path: Path) -> None:
    grid = GridMap(np.array([[0, 100], [50, -1]], dtype=np.int8), 0.1)
    with pytest.raises(MapError, match=r"occupancy\[\d+\]") as info:
        grid.save(tmp_path / "m.yaml")
    assert "50" in str(info.value)
    assert "raw" in str(info.value).lower()
    assert list(tmp_path.iterdir()) == []
    # Raw keeps it.
    grid.save(tmp_path / "m.yaml", mode="raw")
    assert GridMap.load(tmp_path / "m.yaml") == grid


def write_yaml(path: Path, image: str | None = "f.pgm", **override: str | None) -> Path:
    keys: dict[str, str | None] = {
        "image": image,
        "resolution": "0.1",
        "origin": "[1.5, -2, 0.0]",
        "negate": "0",
        "occupied_thresh": "0.65",
        "free_thresh": "0.196",
    }
    keys.update(override)
    path.write_text("".join(f"{k}: {v}\n" for k, v in keys.items() if v is not None))
    return path


def write_pgm(path: Path, width: int, height: int, pixels: bytes) -> None:
    path.write_bytes(b"P5\n# a comment\n%d %d\n# another\n255\n" % (width, height) + pixels)


# 3 x 2 px: top row 0, 254, 205; bottom row 100, 128, 255.
FIXTURE = bytes([0, 254, 205, 100, 128, 255])
# With the thresholds 0.65/0.196 (p = (255 - v)/255): 0 is occupied, 254 and 255 free, 100, 128
# and 205 unknown (p = 50/255 = 0.19608 > 0.196 for 205); the bottom row is grid row 0.


def expected_trinary(
    pixels: bytes, width: int, height: int, occ: float = 0.65, free: float = 0.196
) -> NDArray[np.int8]:
    v = np.frombuffer(pixels, dtype=np.uint8).reshape(height, width).astype(np.float64)
    p = (255.0 - v) / 255.0
    out = np.where(p >= occ, 100, np.where(p <= free, 0, -1)).astype(np.int8)
    return out[::-1]


def test_load_pgm_with_comments(tmp_path: Path) -> None:
    write_pgm(tmp_path / "f.pgm", 3, 2, FIXTURE)
    grid = GridMap.load(write_yaml(tmp_path / "f.yaml"))
    assert grid.shape == (2, 3)
    assert grid.cell_m == 0.1
    assert grid.origin == (1.5, -2.0)
    np.testing.assert_array_equal(grid.occupancy, [[-1, -1, 0], [100, 0, -1]])
    np.testing.assert_array_equal(grid.occupancy, expected_trinary(FIXTURE, 3, 2))


def test_load_accepts_str_and_pathlike(tmp_path: Path) -> None:
    write_pgm(tmp_path / "f.pgm", 3, 2, FIXTURE)
    y = write_yaml(tmp_path / "f.yaml")
    assert GridMap.load(str(y)) == GridMap.load(y)


@pytest.mark.parametrize("yaw", ["1.5", "-0.1", "3.14159"])
def test_load_refuses_yaw(tmp_path: Path, yaw: str) -> None:
    write_pgm(tmp_path / "f.pgm", 3, 2, FIXTURE)
    y = write_yaml(tmp_path / "f.yaml", origin=f"[1.5, -2, {yaw}]")
    with pytest.raises(MapError, match="origin") as info:
        GridMap.load(y)
    assert "yaw" in str(info.value)
    assert str(y) in str(info.value)


@pytest.mark.parametrize("key", ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"])
def test_load_refuses_a_missing_key(tmp_path: Path, key: str) -> None:
    write_pgm(tmp_path / "f.pgm", 3, 2, FIXTURE)
    drop: dict[str, str | None] = {key: None}
    y = write_yaml(tmp_path / "f.yaml", **drop)
    with pytest.raises(MapError, match=key) as info:
        GridMap.load(y)
    assert "missing" in str(info.value)


def test_load_refuses_a_missing_image(tmp_path: Path) -> None:
    y = write_yaml(tmp_path / "f.yaml", image="nope.pgm")
    with pytest.raises(MapError, match=r"nope\.pgm") as info:
        GridMap.load(y)
    assert str(tmp_path / "nope.pgm") in str(info.value)


def test_load_refuses_a_missing_yaml(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"absent\.yaml"):
        GridMap.load(tmp_path / "absent.yaml")


def test_load_refuses_an_undecodable_image(tmp_path: Path) -> None:
    (tmp_path / "f.pgm").write_bytes(b"not an image at all")
    with pytest.raises(MapError, match=r"f\.pgm"):
        GridMap.load(write_yaml(tmp_path / "f.yaml"))


def png_chunk(kind: bytes, data: bytes) -> bytes:
    return (
        struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    )


def gray_png(pixels: NDArray[np.uint8]) -> bytes:
    """A minimal 8-bit grayscale PNG (colour type 0, filter 0 on every row)."""
    height, width = pixels.shape
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    raw = b"".join(b"\x00" + pixels[r].tobytes() for r in range(height))
    return (
        b"\x89PNG\r\n\x1a\n"
        + png_chunk(b"IHDR", ihdr)
        + png_chunk(b"IDAT", zlib.compress(raw))
        + png_chunk(b"IEND", b"")
    )


def test_load_png(tmp_path: Path) -> None:
    pixels = np.array([[0, 254, 205, 10], [100, 128, 255, 60], [170, 200, 30, 0]], dtype=np.uint8)
    (tmp_path / "m.png").write_bytes(gray_png(pixels))
    grid = GridMap.load(write_yaml(tmp_path / "m.yaml", image="m.png", free_thresh="0.25"))
    assert grid.shape == (3, 4)
    np.testing.assert_array_equal(grid.occupancy, expected_trinary(pixels.tobytes(), 4, 3, free=0.25))
    # The same pixels as a PGM load to the same grid.
    write_pgm(tmp_path / "m.pgm", 4, 3, pixels.tobytes())
    assert GridMap.load(write_yaml(tmp_path / "p.yaml", image="m.pgm", free_thresh="0.25")) == grid


@settings(max_examples=40, deadline=None)
@given(pixels=hnp.arrays(np.uint8, hnp.array_shapes(min_dims=2, max_dims=2, max_side=8)))
def test_load_png_matches_the_threshold_rule(
    tmp_path_factory: pytest.TempPathFactory, pixels: NDArray[np.uint8]
) -> None:
    d = tmp_path_factory.mktemp("png")
    (d / "m.png").write_bytes(gray_png(pixels))
    grid = GridMap.load(write_yaml(d / "m.yaml", image="m.png"))
    height, width = pixels.shape
    np.testing.assert_array_equal(grid.occupancy, expected_trinary(pixels.tobytes(), width, height))
    assert math.isclose(grid.width_m, width * 0.1)
    assert math.isclose(grid.height_m, height * 0.1)


def test_cell_indices_accept_numpy_integers_but_not_bools_or_floats() -> None:
    grid = GridMap(np.zeros((4, 5), dtype=np.int8), 0.5, origin=(1.0, 2.0))
    cells = np.argwhere(grid.free)
    assert grid.cell_to_world(*cells[7]) == grid.cell_to_world(int(cells[7][0]), int(cells[7][1]))
    assert grid.cell_to_world(np.uint8(3), np.int32(4)) == (3.25, 3.75)
    for bad in (True, np.bool_(True), 1.0, np.float64(1.0)):
        with pytest.raises(TypeError, match="row"):
            grid.cell_to_world(bad, 0)  # type: ignore[arg-type]
