"""Suite-wide configuration."""

import pytest


def pytest_configure(config: pytest.Config) -> None:
    # When a hypothesis test fails, its pytest plugin imports libcst to suggest an `@example`
    # patch, and libcst's import of `mypy_extensions.TypedDict` emits a DeprecationWarning that
    # `filterwarnings = error` would turn into an INTERNALERROR hiding the real failure.
    config.addinivalue_line(
        "filterwarnings", "ignore:mypy_extensions.TypedDict is deprecated:DeprecationWarning"
    )
