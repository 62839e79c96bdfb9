"""What the side-by-side benchmark scripts share: the arena of the Rust benches, the machine
description, the PASS/MISS verdict and the atomic JSON write.

Each script sets the single-thread environment variables before importing anything that loads
numpy, then imports this module.
"""

from __future__ import annotations

import json
import math
import os
import platform
import tempfile
from pathlib import Path
from typing import Any

import fuzzynav
from fuzzynav import Rng, World


class DisagreementError(Exception):
    """A peer's result differs from fuzzynav's: nothing is timed."""


def arena(obstacles: int, rng: Rng) -> World:
    """The Rust benches' arena: 20 m x 20 m, alternating boxes and hexagons, same draw order."""
    world = World(20.0, 20.0)
    for i in range(obstacles):
        cx, cy = rng.uniform(0.5, 19.5), rng.uniform(0.5, 19.5)
        size = rng.uniform(0.2, 1.2)
        if i % 2 == 0:
            aspect = rng.uniform(0.3, 1.0)
            world.add_box(cx - size / 2, cy - aspect * size / 2, cx + size / 2, cy + aspect * size / 2)
        else:
            phase = rng.uniform(0.0, 1.0)
            a = [(k + phase) * math.tau / 6.0 for k in range(6)]
            world.add_polygon([[cx + size / 2 * math.cos(t), cy + size / 2 * math.sin(t)] for t in a])
    return world


def verdict(met: bool) -> str:
    """PASS or MISS, coloured."""
    return "[green]PASS[/green]" if met else "[red]MISS[/red]"


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages, if the platform has them."""
    return list(os.getloadavg()) if hasattr(os, "getloadavg") else None


def machine(**versions: str) -> dict[str, Any]:
    """What the figures were measured on; ``versions`` names the peers' versions."""
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    return {
        "python": platform.python_version(),
        **versions,
        "fuzzynav": fuzzynav.__version__,
        "platform": platform.platform(),
        "cpu": cpu,
        "cpus": os.cpu_count(),
        "load_average_at_start": load_average(),
    }


def write_json(path: Path, payload: dict[str, Any]) -> None:
    """Writes ``payload`` to ``path`` atomically (temp file in the same directory + os.replace)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(payload, f, indent=2)
            f.write("\n")
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
