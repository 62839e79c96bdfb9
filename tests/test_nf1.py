"""NF1: the wavefront against scikit-image's MCP, worked fixtures, and bad input."""

import re

import numpy as np
import pytest
from fuzzynav import ConfigError, PlanningError, nf1
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from skimage.graph import MCP

INF = np.inf


def mcp_reference(occupied: NDArray[np.bool_], goal: tuple[int, int]) -> NDArray[np.float64]:
    """scikit-image's minimum-cost path, 4-connected: cost 1 per free cell, 0 at the goal."""
    costs = np.where(occupied, np.inf, 1.0)
    costs[goal] = 0.0
    cumulative, _ = MCP(costs, fully_connected=False).find_costs([goal])
    return np.asarray(cumulative, dtype=np.float64)


@st.composite
def grids_and_goals(draw: st.DrawFn) -> tuple[NDArray[np.bool_], tuple[int, int]]:
    rows = draw(st.integers(1, 40))
    cols = draw(st.integers(1, 40))
    density = draw(st.floats(0.0, 0.6))
    seed = draw(st.integers(0, 2**32 - 1))
    occupied = np.random.default_rng(seed).random((rows, cols)) < density
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    occupied[goal] = False
    return occupied, goal


@settings(max_examples=300, deadline=None)
@given(grids_and_goals())
def test_equals_scikit_image_mcp(case: tuple[NDArray[np.bool_], tuple[int, int]]) -> None:
    occupied, goal = case
    np.testing.assert_array_equal(nf1(occupied, goal), mcp_reference(occupied, goal))


def test_equals_mcp_on_a_disconnected_grid() -> None:
    # Two rooms split by a full wall: the far room is unreachable, hence inf, as in MCP.
    occupied = np.zeros((30, 50), dtype=bool)
    occupied[:, 25] = True
    occupied[10:20, 5:15] = True
    u = nf1(occupied, (0, 0))
    np.testing.assert_array_equal(u, mcp_reference(occupied, (0, 0)))
    assert np.isinf(u[:, 25:]).all()
    left = ~occupied[:, :25]
    assert np.isfinite(u[:, :25][left]).all()


def test_large_random_grid_equals_mcp() -> None:
    rng = np.random.default_rng(7)
    occupied = rng.random((300, 400)) < 0.3
    occupied[150, 200] = False
    np.testing.assert_array_equal(nf1(occupied, (150, 200)), mcp_reference(occupied, (150, 200)))


def test_worked_field() -> None:
    # Row 0 is the bottom row; the wall in row 1 leaves a gap in the last column.
    occupied = np.array([[0, 0, 0, 0], [1, 1, 1, 0], [0, 0, 0, 0]], dtype=bool)
    want = np.array([[0, 1, 2, 3], [INF, INF, INF, 4], [8, 7, 6, 5]], dtype=np.float64)
    u = nf1(occupied, (0, 0))
    assert u.dtype == np.float64
    assert u.shape == (3, 4)
    np.testing.assert_array_equal(u, want)


def test_goal_cell_accepts_numpy_integers_and_lists() -> None:
    occupied = np.zeros((3, 3), dtype=bool)
    a = nf1(occupied, (np.int64(1), np.int32(2)))
    b = nf1(occupied, [1, 2])
    np.testing.assert_array_equal(a, b)
    assert a[1, 2] == 0.0


def test_a_fortran_ordered_grid_gives_the_same_field() -> None:
    rng = np.random.default_rng(3)
    occupied = rng.random((20, 30)) < 0.3
    occupied[0, 0] = False
    np.testing.assert_array_equal(nf1(np.asfortranarray(occupied), (0, 0)), nf1(occupied, (0, 0)))


@pytest.mark.parametrize(
    ("occupied", "goal", "error", "field"),
    [
        (np.zeros((3, 3), dtype=bool), (3, 0), ConfigError, "goal_cell"),
        (np.zeros((3, 3), dtype=bool), (0, 7), ConfigError, "goal_cell"),
        (np.zeros((3, 3), dtype=bool), (-1, 0), ConfigError, "goal_cell[0]"),
        (np.zeros((3, 3), dtype=bool), (0, 1, 2), ConfigError, "goal_cell"),
        (np.zeros((3,), dtype=bool), (0, 0), ConfigError, "occupied"),
        (np.zeros((0, 3), dtype=bool), (0, 0), ConfigError, "occupied"),
        (np.zeros((3, 3), dtype=np.float64), (0, 0), ConfigError, "occupied"),
        (np.ones((3, 3), dtype=bool), (1, 1), PlanningError, "goal_cell"),
    ],
)
def test_bad_input_names_the_field(
    occupied: NDArray[np.generic], goal: tuple[int, ...], error: type[Exception], field: str
) -> None:
    with pytest.raises(error, match="^" + re.escape(field) + r"( |:)"):
        nf1(occupied, goal)


def test_goal_cell_of_the_wrong_type_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="goal_cell"):
        nf1(np.zeros((2, 2), dtype=bool), 3)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"goal_cell\[1\]"):
        nf1(np.zeros((2, 2), dtype=bool), (0, 1.5))  # type: ignore[arg-type]
