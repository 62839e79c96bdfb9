"""World.cast_rays: exact fixtures, a shapely reference and monotonicity properties."""

import math
from dataclasses import dataclass

import numpy as np
import pytest
import shapely
from fuzzynav import World
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

WALL_M = 0.1


@dataclass(frozen=True)
class Obstacle:
    """An obstacle as drawn by the test: counter-clockwise vertices and the known flag."""

    vertices: NDArray[np.float64]
    known: bool
    is_box: bool

    def translated(self, dx: float, dy: float) -> "Obstacle":
        return Obstacle(self.vertices + np.array([dx, dy]), self.known, self.is_box)


@dataclass(frozen=True)
class Spec:
    """A random world: arena size and obstacles (walls excluded)."""

    width: float
    height: float
    obstacles: tuple[Obstacle, ...]

    def build(self, skip: int | None = None) -> World:
        world = World(self.width, self.height)
        for i, ob in enumerate(self.obstacles):
            if i == skip:
                continue
            if ob.is_box:
                (x0, y0), (x1, y1) = ob.vertices[0], ob.vertices[2]
                world.add_box(float(x0), float(y0), float(x1), float(y1), known=ob.known)
            else:
                world.add_polygon(ob.vertices, known=ob.known)
        return world

    def walls(self) -> list[NDArray[np.float64]]:
        w, h, t = self.width, self.height, WALL_M
        return [
            box_vertices(-t, -t, w + t, 0.0),
            box_vertices(-t, h, w + t, h + t),
            box_vertices(-t, 0.0, 0.0, h),
            box_vertices(w, 0.0, w + t, h),
        ]


def box_vertices(x0: float, y0: float, x1: float, y1: float) -> NDArray[np.float64]:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64)


coord = st.floats(0.0, 1.0)
# For the shapely comparison: GEOS computes wrong intersections for subnormal coordinates
# (e.g. a box corner at x = 3e-312), so its coordinates stay at ordinary scales.
plain_coord = st.one_of(st.just(0.0), st.floats(1e-6, 1.0))


def well_posed(angle: float) -> bool:
    """Whether shapely's segment can represent the ray's direction.

    A direction component that is not 0 but below ~1e-10 vanishes when the segment's far end
    ``origin + max_range·dir`` is rounded, so shapely would see a different ray than the one cast.
    """
    return all(v == 0.0 or abs(v) > 1e-10 for v in (math.sin(angle), math.cos(angle)))


any_angle = st.floats(-10.0, 10.0)
plain_angle = any_angle.filter(well_posed)


@st.composite
def obstacles(
    draw: st.DrawFn, width: float, height: float, coord: st.SearchStrategy[float] = coord
) -> Obstacle:
    known = draw(st.booleans())
    if draw(st.booleans()):
        x0 = draw(coord) * width
        y0 = draw(coord) * height
        w = draw(st.floats(0.05, 3.0))
        h = draw(st.floats(0.05, 3.0))
        return Obstacle(box_vertices(x0, y0, x0 + w, y0 + h), known, True)
    k = draw(st.integers(3, 8))
    cx, cy = draw(coord) * width, draw(coord) * height
    r = draw(st.floats(0.05, 2.0))
    base = draw(st.floats(0.0, 2 * math.pi))
    jitter = draw(st.lists(st.floats(-0.3, 0.3), min_size=k, max_size=k))
    angles = [base + 2 * math.pi * (j + jitter[j]) / k for j in range(k)]
    vertices = np.array([[cx + r * math.cos(a), cy + r * math.sin(a)] for a in angles])
    return Obstacle(vertices, known, False)


@st.composite
def specs(draw: st.DrawFn, coord: st.SearchStrategy[float] = coord) -> Spec:
    width = draw(st.floats(2.0, 20.0))
    height = draw(st.floats(2.0, 20.0))
    obs = draw(st.lists(obstacles(width, height, coord), min_size=1, max_size=6))
    return Spec(width, height, tuple(obs))


@st.composite
def rays(
    draw: st.DrawFn,
    spec: Spec,
    coord: st.SearchStrategy[float] = coord,
    angle: st.SearchStrategy[float] = any_angle,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    n = draw(st.integers(1, 12))
    xs = draw(st.lists(coord, min_size=n, max_size=n))
    ys = draw(st.lists(coord, min_size=n, max_size=n))
    angles = draw(st.lists(angle, min_size=n, max_size=n))
    origins = np.column_stack([np.array(xs) * spec.width, np.array(ys) * spec.height])
    return origins, np.array(angles)


def shapely_ranges(
    polygons: list[NDArray[np.float64]],
    origins: NDArray[np.float64],
    angles: NDArray[np.float64],
    max_range: float,
) -> NDArray[np.float64]:
    """Exact ray ranges: distance from the origin to segment ∩ closed polygon, min over polygons."""
    dirs = np.array([[math.cos(a), math.sin(a)] for a in angles]).reshape(-1, 2)
    ends = origins + max_range * dirs
    segs = shapely.linestrings(np.stack([origins, ends], axis=1))
    polys = np.array([shapely.Polygon(v) for v in polygons], dtype=object)
    inter = shapely.intersection(segs[:, None], polys[None, :])
    # The intersection is a part of the segment, so its nearest point to the origin is one of
    # its vertices.
    coords, index = shapely.get_coordinates(inter.ravel(), return_index=True)
    ray_of = index // len(polygons)
    dist = np.full(len(origins), max_range)
    np.minimum.at(dist, ray_of, np.hypot(*(coords - origins[ray_of]).T))
    return dist


def cast1(
    world: World, x: float, y: float, angle: float, max_range: float = 100.0, known_only: bool = False
) -> float:
    return float(world.cast_rays(np.array([[x, y]]), np.array([angle]), max_range, known_only=known_only)[0])


class TestFixtures:
    def test_ray_onto_box_face(self, room: World) -> None:
        assert cast1(room, 1.0, 5.0, 0.0) == 3.0
        assert cast1(room, 9.0, 5.0, math.pi) == pytest.approx(3.0, abs=1e-12)
        assert cast1(room, 5.0, 1.0, math.pi / 2) == pytest.approx(3.0, abs=1e-12)

    def test_ray_onto_wall(self, room: World) -> None:
        assert cast1(room, 1.0, 5.0, math.pi) == pytest.approx(1.0, abs=1e-12)
        assert cast1(room, 1.0, 5.0, -math.pi / 2) == pytest.approx(5.0, abs=1e-12)
        assert cast1(room, 8.0, 2.0, 0.0) == 2.0

    def test_ray_through_corner(self, room: World) -> None:
        # From (2, 2) at 45 degrees the first point of the box is its corner (4, 4).
        assert cast1(room, 2.0, 2.0, math.pi / 4) == pytest.approx(2 * math.sqrt(2), abs=1e-12)
        # Aimed at the corner (6, 4) from below-right.
        assert cast1(room, 8.0, 2.0, 3 * math.pi / 4) == pytest.approx(2 * math.sqrt(2), abs=1e-12)

    def test_grazing_along_an_edge_is_a_hit(self, room: World) -> None:
        assert cast1(room, 1.0, 4.0, 0.0) == 3.0
        assert cast1(room, 1.0, 6.0, 0.0) == 3.0
        # Just outside the edge the ray passes the box and reaches the wall at x = 10.
        assert cast1(room, 1.0, 4.0 - 1e-9, 0.0) == 9.0
        assert cast1(room, 1.0, 6.0 + 1e-9, 0.0) == 9.0

    def test_origin_inside_or_on_an_obstacle_is_zero(self, room: World) -> None:
        for angle in np.linspace(-math.pi, math.pi, 13):
            assert cast1(room, 5.0, 5.0, float(angle)) == 0.0
            assert cast1(room, 4.0, 5.0, float(angle)) == 0.0
            assert cast1(room, 1.5, 8.2, float(angle)) == 0.0

    @pytest.mark.parametrize("angle", [-1e-310, 1e-310, -0.0, 0.0])
    @pytest.mark.parametrize(("x", "y"), [(5.0, 4.0), (6.0, 6.0)])
    def test_origin_on_a_face_is_zero_for_tiny_direction_components(
        self, room: World, x: float, y: float, angle: float
    ) -> None:
        # Nearly horizontal rays from a point of the box's bottom or top face (or a corner):
        # the origin is on the closed obstacle, so the range is 0 whatever the direction.
        assert cast1(room, x, y, angle) == 0.0
        assert cast1(room, x, y, math.pi - angle) == 0.0

    def test_max_range_where_nothing_is_hit(self, room: World) -> None:
        assert cast1(room, 1.0, 5.0, 0.0, max_range=2.5) == 2.5
        assert cast1(room, 1.0, 5.0, 0.0, max_range=3.0) == 3.0
        # Outside the arena, away from the walls, nothing is hit.
        assert cast1(room, 20.0, 20.0, 0.0, max_range=7.0) == 7.0

    def test_known_only_ignores_unknown_obstacles(self, room: World) -> None:
        assert cast1(room, 1.5, 7.0, math.pi / 2) == pytest.approx(1.0, abs=1e-12)
        assert cast1(room, 1.5, 7.0, math.pi / 2, known_only=True) == pytest.approx(3.0, abs=1e-12)
        # Known obstacles are seen in both modes.
        assert cast1(room, 1.0, 5.0, 0.0, known_only=True) == 3.0

    def test_batch_equals_single_rays(self, room: World) -> None:
        origins = np.array([[1.0, 5.0], [1.0, 5.0], [2.0, 2.0], [5.0, 5.0]])
        angles = np.array([0.0, math.pi, math.pi / 4, 1.0])
        batch = room.cast_rays(origins, angles, 100.0)
        single = [
            cast1(room, float(o[0]), float(o[1]), float(a)) for o, a in zip(origins, angles, strict=True)
        ]
        assert batch.dtype == np.float64
        assert batch.shape == (4,)
        assert batch.tolist() == single

    def test_rays_from_the_arena_hit_within_the_diagonal(self) -> None:
        world = World(7.0, 3.0)
        angles = np.linspace(0.0, 2 * math.pi, 73)
        origins = np.tile([[3.5, 1.5]], (angles.size, 1))
        out = world.cast_rays(origins, angles, 1000.0)
        assert np.all(out <= math.hypot(7.0, 3.0))
        assert np.all(out >= 1.5 - 1e-12)

    @pytest.mark.parametrize("angle", [-1e-310, -5e-324])
    def test_a_ray_along_the_arena_floor_stays_in_the_arena(self, angle: float) -> None:
        # The origin lies on the bottom wall (a closed obstacle): the range is 0, and in any
        # case a ray from the arena cannot leave it through the walls.
        world = World(3.0, 14.0)
        out = world.cast_rays(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([angle, angle]), 100.0)
        assert out.tolist() == [0.0, 0.0]


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_cast_rays_matches_shapely(data: st.DataObject) -> None:
    spec = data.draw(specs(plain_coord))
    origins, angles = data.draw(rays(spec, plain_coord, plain_angle))
    max_range = data.draw(st.floats(0.5, 40.0))
    world = spec.build()
    for known_only in (False, True):
        polys = spec.walls() + [o.vertices for o in spec.obstacles if o.known or not known_only]
        expected = shapely_ranges(polys, origins, angles, max_range)
        got = world.cast_rays(origins, angles, max_range, known_only=known_only)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_ranges_are_within_zero_and_max_range(data: st.DataObject) -> None:
    spec = data.draw(specs())
    origins, angles = data.draw(rays(spec))
    # Origins anywhere, also outside the arena.
    origins = origins * data.draw(st.floats(-3.0, 3.0))
    max_range = data.draw(st.floats(1e-3, 1e3))
    out = spec.build().cast_rays(origins, angles, max_range)
    assert out.dtype == np.float64
    assert np.all(out >= 0.0)
    assert np.all(out <= max_range)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_rays_from_the_arena_hit_a_wall_within_the_diagonal(data: st.DataObject) -> None:
    spec = data.draw(specs())
    origins, angles = data.draw(rays(spec))
    out = World(spec.width, spec.height).cast_rays(origins, angles, 10 * (spec.width + spec.height))
    assert np.all(out <= math.hypot(spec.width, spec.height) + 1e-9)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_removing_an_obstacle_never_shortens_a_ray(data: st.DataObject) -> None:
    spec = data.draw(specs())
    origins, angles = data.draw(rays(spec))
    k = data.draw(st.integers(0, len(spec.obstacles) - 1))
    with_it = spec.build().cast_rays(origins, angles, 50.0)
    without = spec.build(skip=k).cast_rays(origins, angles, 50.0)
    assert np.all(without >= with_it)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_moving_an_obstacle_away_along_the_ray_never_shortens_it(data: st.DataObject) -> None:
    spec = data.draw(specs())
    k = data.draw(st.integers(0, len(spec.obstacles) - 1))
    angle = data.draw(st.floats(-math.pi, math.pi))
    shift = data.draw(st.floats(1e-6, 5.0))
    d = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-d[1], d[0]])
    ob = spec.obstacles[k]
    centre = ob.vertices.mean(axis=0)
    radius = float(np.max(np.hypot(*(ob.vertices - centre).T)))
    # Origins behind the obstacle (every vertex ahead of them along d), some on its line of
    # sight and some beside it.
    n = data.draw(st.integers(1, 10))
    back = data.draw(st.lists(st.floats(0.0, 5.0), min_size=n, max_size=n))
    side = data.draw(st.lists(st.floats(-2.0, 2.0), min_size=n, max_size=n))
    origins = np.array(
        [centre - (radius + 1e-6 + b) * d + s * radius * normal for b, s in zip(back, side, strict=True)]
    )
    assert np.all((ob.vertices[None, :, :] - origins[:, None, :]) @ d >= 0.0)
    angles = np.full(n, angle)
    moved = Spec(
        spec.width,
        spec.height,
        tuple(o.translated(*(shift * d)) if i == k else o for i, o in enumerate(spec.obstacles)),
    )
    before = spec.build().cast_rays(origins, angles, 60.0)
    after = moved.build().cast_rays(origins, angles, 60.0)
    assert np.all(after >= before - 1e-9)
    # Alone in an empty arena, a ray that hits the obstacle is lengthened by the shift exactly.
    alone_before = Spec(spec.width, spec.height, (ob,)).build()
    alone_after = Spec(spec.width, spec.height, (moved.obstacles[k],)).build()
    walls_only = World(spec.width, spec.height).cast_rays(origins, angles, 60.0)
    b = alone_before.cast_rays(origins, angles, 60.0)
    a = alone_after.cast_rays(origins, angles, 60.0)
    hit = (b < walls_only) & (b + shift < walls_only - 1e-9)
    np.testing.assert_allclose(a[hit], b[hit] + shift, rtol=0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_known_only_ranges_are_never_shorter(data: st.DataObject) -> None:
    spec = data.draw(specs())
    origins, angles = data.draw(rays(spec))
    world = spec.build()
    full = world.cast_rays(origins, angles, 30.0)
    known = world.cast_rays(origins, angles, 30.0, known_only=True)
    assert np.all(known >= full)
    if all(o.known for o in spec.obstacles):
        assert known.tolist() == full.tolist()


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_rays_from_inside_an_obstacle_are_zero(data: st.DataObject) -> None:
    spec = data.draw(specs())
    k = data.draw(st.integers(0, len(spec.obstacles) - 1))
    verts = spec.obstacles[k].vertices
    n = data.draw(st.integers(1, 10))
    weights = np.array(
        data.draw(
            st.lists(
                st.lists(st.floats(0.05, 1.0), min_size=len(verts), max_size=len(verts)),
                min_size=n,
                max_size=n,
            )
        )
    )
    weights /= weights.sum(axis=1, keepdims=True)
    origins = weights @ verts
    angles = np.array(data.draw(st.lists(st.floats(-10.0, 10.0), min_size=n, max_size=n)))
    world = spec.build()
    assert world.cast_rays(origins, angles, 10.0).tolist() == [0.0] * n
    if spec.obstacles[k].known:
        assert world.cast_rays(origins, angles, 10.0, known_only=True).tolist() == [0.0] * n
