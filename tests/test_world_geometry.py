"""World geometry: polygon validation, obstacles, disk contacts and rasterization."""

import math
from dataclasses import dataclass

import numpy as np
import pytest
import shapely
from fuzzynav import ConfigError, Contact, World
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

WALL_M = 0.1
TOL = 1e-9


def box_vertices(x0: float, y0: float, x1: float, y1: float) -> NDArray[np.float64]:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


def walls(width: float, height: float) -> list[NDArray[np.float64]]:
    t = WALL_M
    return [
        box_vertices(-t, -t, width + t, 0.0),
        box_vertices(-t, height, width + t, height + t),
        box_vertices(-t, 0.0, 0.0, height),
        box_vertices(width, 0.0, width + t, height),
    ]


def signed_area(v: NDArray[np.float64]) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def same_cycle(a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    """Whether b lists the vertices of a in the same cyclic order (any starting vertex)."""
    if a.shape != b.shape:
        return False
    return any(np.array_equal(np.roll(a, -k, axis=0), b) for k in range(len(a)))


# --- add_polygon validation --------------------------------------------------------------------

PENTAGRAM = [[math.cos(4 * math.pi * i / 5), math.sin(4 * math.pi * i / 5)] for i in range(5)]

BAD_POLYGONS = {
    "non-convex": [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]],
    "collinear": [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
    "collinear vertex on an edge": [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]],
    "repeated vertex": [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
    "all the same point": [[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]],
    "two vertices": [[0.0, 0.0], [1.0, 0.0]],
    "one vertex": [[0.0, 0.0]],
    "bow tie": [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]],
    "pentagram": PENTAGRAM,
    "square wound twice": [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]] * 2,
    "NaN x": [[0.0, 0.0], [math.nan, 0.0], [1.0, 1.0]],
    "NaN y": [[0.0, 0.0], [1.0, 0.0], [1.0, math.nan]],
    "inf": [[0.0, 0.0], [math.inf, 0.0], [1.0, 1.0]],
    "-inf": [[0.0, 0.0], [1.0, 0.0], [1.0, -math.inf]],
}


@pytest.mark.parametrize("vertices", list(BAD_POLYGONS.values()), ids=list(BAD_POLYGONS))
def test_add_polygon_refuses(vertices: list[list[float]]) -> None:
    world = World(10.0, 10.0)
    with pytest.raises(ConfigError, match="vertices"):
        world.add_polygon(np.array(vertices))
    assert len(world) == 4


@pytest.mark.parametrize(
    "vertices",
    [
        [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
        [[0.0, 0.0], [0.0, 1.0], [1.0, 0.0]],
        [[3.0, 3.0], [2.0, 2.0], [1.0, 3.0], [2.0, 4.0]],
    ],
    ids=["clockwise square", "clockwise triangle", "clockwise diamond"],
)
def test_clockwise_polygons_are_accepted_and_stored_counter_clockwise(vertices: list[list[float]]) -> None:
    world = World(10.0, 10.0)
    cw = np.array(vertices)
    assert signed_area(cw) < 0
    index = world.add_polygon(cw)
    assert index == 4
    stored = world.obstacles[index].vertices
    assert signed_area(stored) == pytest.approx(-signed_area(cw))
    assert same_cycle(cw[::-1], stored)


def test_counter_clockwise_polygons_are_stored_as_given() -> None:
    world = World(10.0, 10.0)
    ccw = np.array([[1.0, 1.0], [3.0, 1.5], [2.0, 3.0]])
    world.add_polygon(ccw)
    assert same_cycle(ccw, world.obstacles[4].vertices)


def test_obstacles_walls_first_then_in_order() -> None:
    world = World(10.0, 8.0)
    assert len(world) == 4
    assert world.bounds == (0.0, 0.0, 10.0, 8.0)
    assert world.add_box(1.0, 1.0, 2.5, 2.0) == 4
    assert world.add_box(5.6, 4.6, 5.0, 3.5, known=False) == 5
    tri = np.array([[3.0, 6.0], [4.0, 6.0], [3.5, 7.0]])
    assert world.add_polygon(tri, known=False) == 6
    obs = world.obstacles
    assert len(obs) == len(world) == 7
    assert [o.wall for o in obs] == [True] * 4 + [False] * 3
    assert [o.known for o in obs] == [True] * 5 + [False] * 2
    for o, expected in zip(obs[:4], walls(10.0, 8.0), strict=True):
        assert o.vertices.dtype == np.float64
        assert same_cycle(expected, o.vertices)
    assert same_cycle(box_vertices(1.0, 1.0, 2.5, 2.0), obs[4].vertices)
    # Corners given in the other order still make the same box.
    assert same_cycle(box_vertices(5.0, 3.5, 5.6, 4.6), obs[5].vertices)
    assert same_cycle(tri, obs[6].vertices)


@pytest.mark.parametrize(
    ("x0", "y0", "x1", "y1", "field"),
    [(1.0, 1.0, 1.0, 2.0, "x1"), (1.0, 2.0, 3.0, 2.0, "y1"), (math.nan, 0.0, 1.0, 1.0, "x0")],
)
def test_add_box_refuses_empty_or_nan_boxes(x0: float, y0: float, x1: float, y1: float, field: str) -> None:
    world = World(10.0, 10.0)
    with pytest.raises(ConfigError, match=field):
        world.add_box(x0, y0, x1, y1)
    assert len(world) == 4


# --- disk contacts -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Nearest:
    """Brute-force nearest boundary data of one polygon for a point."""

    signed_distance: float
    # Per edge: the closest point of the edge, its distance and the edge's outward normal.
    points: NDArray[np.float64]
    distances: NDArray[np.float64]
    normals: NDArray[np.float64]


def nearest_boundary(ccw: NDArray[np.float64], q: NDArray[np.float64]) -> Nearest:
    """Closest point on each edge segment by projection, clamped; signed distance to the boundary."""
    a = ccw
    b = np.roll(ccw, -1, axis=0)
    e = b - a
    s = np.clip(np.sum((q - a) * e, axis=1) / np.sum(e * e, axis=1), 0.0, 1.0)
    c = a + s[:, None] * e
    d = np.hypot(*(q - c).T)
    cross = e[:, 0] * (q[1] - a[:, 1]) - e[:, 1] * (q[0] - a[:, 0])
    inside = bool(np.all(cross >= 0.0))
    normals = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(*e.T)[:, None]
    dmin = float(d.min())
    return Nearest(-dmin if inside else dmin, c, d, normals)


def check_contact(contact: Contact, ccw: NDArray[np.float64], q: NDArray[np.float64], radius: float) -> None:
    near = nearest_boundary(ccw, q)
    assert contact.depth_m == pytest.approx(radius - near.signed_distance, abs=TOL)
    point = np.array(contact.point)
    normal = np.array(contact.normal)
    assert np.hypot(*normal) == pytest.approx(1.0, abs=TOL)
    # The reported point is a nearest point of some edge, and the normal belongs to it.
    candidates = np.flatnonzero(near.distances <= near.distances.min() + TOL)
    ok = False
    for i in candidates:
        if np.hypot(*(point - near.points[i])) > TOL:
            continue
        expected = []
        if near.signed_distance > -TOL and near.distances[i] > 0.0:
            # Scaled before normalizing: a subnormal offset (hypothesis found a centre 5e-324
            # from a corner) would not normalize to unit length directly.
            offset = q - near.points[i]
            offset = offset / np.abs(offset).max()
            # The reference's nearest point carries rounding of ~1e-16 x the coordinates, so the
            # direction of a tiny offset is only that good (a centre 1e-9 m off an edge: 2e-7).
            # Python floats, floored: an offset of 5e-324 m would overflow the division (any
            # direction is within 2 of the normal, so the tolerance stops there).
            rounding = 1e-14 * (1.0 + float(np.abs(q).max())) / max(float(near.distances[i]), 1e-300)
            expected.append((offset / np.hypot(*offset), min(1e-7 + rounding, 2.0)))
        if near.signed_distance <= TOL:
            expected.append((near.normals[i], 1e-7))
        ok = ok or any(bool(np.hypot(*(normal - e)) <= tol) for e, tol in expected)
    assert ok, (contact, near)


def test_touch_is_a_contact_of_depth_zero_but_not_a_collision(room: World) -> None:
    assert not room.collides_disk(3.5, 5.0, 0.5)
    contact = room.contact_disk(3.5, 5.0, 0.5)
    assert contact is not None
    assert (contact.obstacle, contact.point, contact.normal, contact.depth_m) == (
        4,
        (4.0, 5.0),
        (-1.0, 0.0),
        0.0,
    )
    assert room.collides_disk(3.6, 5.0, 0.5)
    assert room.contact_disk(3.4, 5.0, 0.5) is None
    assert room.contacts_disk(3.4, 5.0, 0.5) == []


def test_touching_a_corner(room: World) -> None:
    r = math.sqrt(2.0)
    contact = room.contact_disk(7.0, 7.0, r)
    assert contact is not None
    assert contact.obstacle == 4
    assert contact.point == (6.0, 6.0)
    assert contact.normal == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)), abs=1e-12)
    assert contact.depth_m == pytest.approx(0.0, abs=1e-12)


def test_centre_inside_an_obstacle(room: World) -> None:
    contact = room.contact_disk(5.0, 4.2, 0.1)
    assert contact is not None
    assert contact.obstacle == 4
    assert contact.point == pytest.approx((5.0, 4.0), abs=1e-12)
    assert contact.normal == (0.0, -1.0)
    assert contact.depth_m == pytest.approx(0.3, abs=1e-12)
    assert room.collides_disk(5.0, 4.2, 0.0)


def test_contacts_deepest_first_and_known_only(room: World) -> None:
    # Between the box and the left wall, nearer the wall; the disk reaches both.
    contacts = room.contacts_disk(1.5, 5.0, 2.6)
    assert [c.obstacle for c in contacts] == [2, 4]
    assert [c.depth_m for c in contacts] == pytest.approx([1.1, 0.1], abs=1e-12)
    # The unknown triangle is skipped with known_only.
    assert [c.obstacle for c in room.contacts_disk(1.5, 7.5, 0.6)] == [5]
    assert room.contacts_disk(1.5, 7.5, 0.6, known_only=True) == []
    assert room.collides_disk(1.5, 7.5, 0.6)
    assert not room.collides_disk(1.5, 7.5, 0.6, known_only=True)
    assert room.contact_disk(1.5, 7.5, 0.6, known_only=True) is None


@pytest.mark.parametrize("xy", [0.5, 1e-300, 1e-310, 5e-324], ids=["0.5", "1e-300", "1e-310", "5e-324"])
def test_contact_normals_are_unit_vectors_near_a_corner(xy: float) -> None:
    # A disk centred just inside the arena's corner touches the bottom and the left wall.
    contacts = World(2.0, 2.0).contacts_disk(xy, xy, 1.0)
    assert sorted(c.obstacle for c in contacts) == [0, 2]
    for c in contacts:
        assert math.hypot(*c.normal) == pytest.approx(1.0, abs=1e-12), c
        assert c.depth_m == pytest.approx(1.0 - xy, abs=1e-12)


def test_a_zero_radius_disk_on_the_boundary_touches(room: World) -> None:
    contact = room.contact_disk(4.0, 5.0, 0.0)
    assert contact is not None
    assert (contact.obstacle, contact.depth_m) == (4, 0.0)
    assert not room.collides_disk(4.0, 5.0, 0.0)


@st.composite
def polygons(draw: st.DrawFn, width: float, height: float) -> NDArray[np.float64]:
    """A convex polygon, counter-clockwise: a box or points on a circle at spread angles.

    Coordinates stay at ordinary scales: GEOS (shapely) computes wrong intersections with
    subnormal coordinates, e.g. zero area for a box whose left side is at x = 5e-324.
    """
    cx = draw(st.floats(0.0, width).map(lambda v: 0.0 if v < 1e-6 else v))
    cy = draw(st.floats(0.0, height).map(lambda v: 0.0 if v < 1e-6 else v))
    if draw(st.booleans()):
        w = draw(st.floats(0.05, 3.0))
        h = draw(st.floats(0.05, 3.0))
        return box_vertices(cx, cy, cx + w, cy + h)
    k = draw(st.integers(3, 8))
    r = draw(st.floats(0.05, 2.0))
    base = draw(st.floats(0.0, 2 * math.pi))
    jitter = draw(st.lists(st.floats(-0.3, 0.3), min_size=k, max_size=k))
    angles = [base + 2 * math.pi * (j + jitter[j]) / k for j in range(k)]
    return np.array([[cx + r * math.cos(a), cy + r * math.sin(a)] for a in angles])


@st.composite
def worlds(
    draw: st.DrawFn, size: tuple[float, float] = (2.0, 12.0)
) -> tuple[World, list[NDArray[np.float64]], list[bool]]:
    """A world, every obstacle's CCW vertices (walls first) and known flags."""
    width = draw(st.floats(*size))
    height = draw(st.floats(*size))
    world = World(width, height)
    verts = walls(width, height)
    known = [True] * 4
    for _ in range(draw(st.integers(0, 5))):
        v = draw(polygons(width, height))
        k = draw(st.booleans())
        world.add_polygon(v, known=k)
        verts.append(v)
        known.append(k)
    return world, verts, known


def test_contact_a_subnormal_distance_off_a_face_is_checked_without_overflow() -> None:
    # Hypothesis found a centre 5e-324 m from the boundary; the reference must cope with it.
    world = World(4.0, 4.0)
    q = np.array([1.0, 5e-324])
    contacts = world.contacts_disk(1.0, 5e-324, 0.5)
    assert [c.obstacle for c in contacts] == [0]
    check_contact(contacts[0], walls(4.0, 4.0)[0], q, 0.5)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_disk_contacts_match_brute_force(data: st.DataObject) -> None:
    world, verts, known = data.draw(worlds())
    x0, y0, x1, y1 = world.bounds
    q = np.array([data.draw(st.floats(x0 - 0.5, x1 + 0.5)), data.draw(st.floats(y0 - 0.5, y1 + 0.5))])
    radius = data.draw(st.floats(0.0, 3.0))
    for known_only in (False, True):
        considered = [i for i in range(len(verts)) if known[i] or not known_only]
        signed = {i: nearest_boundary(verts[i], q).signed_distance for i in considered}
        must = {i for i, d in signed.items() if d < radius - TOL}
        may = {i for i, d in signed.items() if d <= radius + TOL}
        contacts = world.contacts_disk(float(q[0]), float(q[1]), radius, known_only=known_only)
        got = [c.obstacle for c in contacts]
        assert len(set(got)) == len(got)
        assert must <= set(got) <= may
        for c in contacts:
            check_contact(c, verts[c.obstacle], q, radius)
        depths = [c.depth_m for c in contacts]
        assert depths == sorted(depths, reverse=True)
        first = world.contact_disk(float(q[0]), float(q[1]), radius, known_only=known_only)
        if contacts:
            assert first is not None
            assert (first.obstacle, first.point, first.normal, first.depth_m) == (
                contacts[0].obstacle,
                contacts[0].point,
                contacts[0].normal,
                contacts[0].depth_m,
            )
        else:
            assert first is None
        collides = world.collides_disk(float(q[0]), float(q[1]), radius, known_only=known_only)
        if any(d < radius - TOL for d in signed.values()):
            assert collides
        if all(d >= radius + TOL for d in signed.values()):
            assert not collides
        assert collides == any(c.depth_m > 0.0 for c in contacts)


# --- rasterize ---------------------------------------------------------------------------------


def test_rasterize_aligned_box_marks_exactly_the_cells_inside() -> None:
    world = World(5.0, 4.0)
    world.add_box(1.0, 1.0, 2.0, 2.0)
    grid = world.rasterize(cell_m=0.1)
    assert grid.shape == (40, 50)
    assert grid.cell_m == 0.1
    assert grid.origin == (0.0, 0.0)
    expected = np.zeros((40, 50), dtype=bool)
    expected[10:20, 10:20] = True
    np.testing.assert_array_equal(grid.occupied, expected)
    np.testing.assert_array_equal(grid.free, ~expected)
    assert not grid.unknown.any()
    assert set(np.unique(grid.occupancy).tolist()) == {0, 100}


def test_rasterize_row_zero_is_the_bottom() -> None:
    world = World(1.0, 1.0)
    world.add_box(0.0, 0.0, 0.5, 0.25)
    grid = world.rasterize(cell_m=0.25)
    expected = np.zeros((4, 4), dtype=bool)
    expected[0, 0:2] = True
    np.testing.assert_array_equal(grid.occupied, expected)


def test_rasterize_known_only_drops_unknown_obstacles() -> None:
    world = World(5.0, 4.0)
    world.add_box(1.0, 1.0, 2.0, 2.0)
    world.add_box(3.0, 2.0, 4.0, 3.0, known=False)
    known = np.zeros((40, 50), dtype=bool)
    known[10:20, 10:20] = True
    both = known.copy()
    both[20:30, 30:40] = True
    np.testing.assert_array_equal(world.rasterize(0.1).occupied, known)
    np.testing.assert_array_equal(world.rasterize(0.1, known_only=True).occupied, known)
    np.testing.assert_array_equal(world.rasterize(0.1, known_only=False).occupied, both)


def test_rasterize_default_cell_and_no_walls() -> None:
    grid = World(2.0, 1.0).rasterize()
    assert grid.cell_m == 0.1
    assert grid.shape == (10, 20)
    assert not grid.occupied.any()


def test_rasterize_a_partial_last_cell_overhangs() -> None:
    # 1.05 m at 0.1 m cells needs 11 columns; the last one overhangs the arena.
    grid = World(1.05, 1.0).rasterize(0.1)
    assert grid.shape == (10, 11)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_rasterize_marks_covered_cells_and_only_overlapping_ones(data: st.DataObject) -> None:
    world, verts, known = data.draw(worlds(size=(1.0, 5.0)))
    cell = data.draw(st.floats(0.1, 0.5))
    known_only = data.draw(st.booleans())
    grid = world.rasterize(cell_m=cell, known_only=known_only)
    rows, cols = grid.shape
    x0, y0, x1, y1 = world.bounds
    assert grid.origin == (x0, y0)
    assert cols == max(1, math.ceil((x1 - x0) / cell - 1e-9))
    assert rows == max(1, math.ceil((y1 - y0) / cell - 1e-9))
    polys = [shapely.Polygon(v) for i, v in enumerate(verts) if i >= 4 and (known[i] or not known_only)]
    r, c = np.mgrid[0:rows, 0:cols]
    ex0, ey0 = x0 + c * cell, y0 + r * cell
    ex1, ey1 = x0 + (c + 1) * cell, y0 + (r + 1) * cell
    centres_x, centres_y = x0 + (c + 0.5) * cell, y0 + (r + 0.5) * cell
    cells = shapely.box(ex0, ey0, ex1, ey1)
    covered = np.zeros((rows, cols), dtype=bool)
    area = np.zeros((rows, cols))
    for p in polys:
        covered |= shapely.contains_xy(p, centres_x, centres_y)
        area = np.maximum(area, shapely.area(shapely.intersection(cells, p)))
    occupied = grid.occupied
    # A cell whose centre is strictly inside an obstacle is occupied.
    assert np.all(occupied[covered])
    # An occupied cell's square overlaps an obstacle.
    assert np.all(area[occupied] > 1e-12)
    # An overlap thicker than the rasterizer's 1e-9 m tolerance in every direction marks the
    # cell: a region within 1e-9 m of one line has area below 1e-9 · diagonal.
    assert np.all(occupied[area > 2e-9 * cell])
    assert set(np.unique(grid.occupancy).tolist()) <= {0, 100}


def test_contact_normal_of_a_centre_a_nanometre_off_an_edge() -> None:
    # Hypothesis found this: the reference's normal was 2e-7 off (its rounding), not the core's.
    world = World(2.0, 2.0)
    contacts = world.contacts_disk(0.25, 1e-9, 1.0)
    bottom = next(c for c in contacts if c.obstacle == 0)
    assert bottom.normal == (0.0, 1.0)
    assert bottom.depth_m == pytest.approx(1.0 - 1e-9, abs=1e-15)
    check_contact(bottom, walls(2.0, 2.0)[0], np.array([0.25, 1e-9]), 1.0)
