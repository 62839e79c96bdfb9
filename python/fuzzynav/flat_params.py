"""Flat keyword parameters into a controller's nested parameter dataclasses.

``run(scenario, time_limit_s=600, heading_gain=3)`` mixes a controller's own fields with its
behaviors' (or wall follower's); this splits them and names any keyword that is neither.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, TypeVar

from fuzzynav._fuzzynav import ConfigError

__all__ = ["flat_params"]

Outer = TypeVar("Outer")


def flat_params(
    outer: type[Outer], nested: str, inner: type[Any], owner: str, params: dict[str, Any]
) -> Outer:
    """``outer`` from ``params``: its own fields, and ``inner``'s fields for its field ``nested``.

    Raises:
        ConfigError: a keyword that is neither's field, naming it and ``owner``.
    """
    own = {f.name for f in fields(outer)} - {nested}  # type: ignore[arg-type]
    theirs = {f.name for f in fields(inner)}
    bad = sorted(set(params) - own - theirs)
    if bad:
        raise ConfigError(f"{bad[0]} = {params[bad[0]]!r}: not a parameter of {owner}")
    inner_value = inner(**{k: v for k, v in params.items() if k in theirs})
    return outer(**{k: v for k, v in params.items() if k in own}, **{nested: inner_value})
