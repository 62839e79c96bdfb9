"""Suite-wide configuration."""

import numpy as np
import pytest
from fuzzynav import World


def pytest_configure(config: pytest.Config) -> None:
    # When a hypothesis test fails, its pytest plugin imports libcst to suggest an `@example`
    # patch, and libcst's import of `mypy_extensions.TypedDict` emits a DeprecationWarning that
    # `filterwarnings = error` would turn into an INTERNALERROR hiding the real failure.
    config.addinivalue_line(
        "filterwarnings", "ignore:mypy_extensions.TypedDict is deprecated:DeprecationWarning"
    )


@pytest.fixture
def room() -> World:
    """A 10 m x 10 m room with a known 2 m box in the middle and an unknown triangle."""
    world = World(10.0, 10.0)
    world.add_box(4.0, 4.0, 6.0, 6.0)
    world.add_polygon(np.array([[1.0, 8.0], [2.0, 8.0], [1.5, 9.0]]), known=False)
    return world
