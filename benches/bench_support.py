"""What the side-by-side benchmark scripts share: the arena of the Rust benches, the machine
description, the PASS/MISS verdict, the best-of timer and the atomic JSON write.

Each script sets the single-thread environment variables before importing anything that loads
numpy, then imports this module.
"""

from __future__ import annotations

import gc
import json
import math
import os
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import fuzzynav
from fuzzynav import Rng, World
from fuzzynav.atomic_write import write_text_atomically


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
    """Writes ``payload`` to ``path`` atomically (``fuzzynav.atomic_write``)."""
    write_text_atomically(path, json.dumps(payload, indent=2) + "\n")


def best_of(work: Callable[[], object], repeats: int, before: Callable[[], object] | None = None) -> float:
    """Seconds of the fastest of ``repeats`` calls of ``work`` after one warm-up call, each call
    after an untimed ``before`` (if given), with the garbage collector off while timing."""
    if before:
        before()
    work()
    best = math.inf
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            if before:
                before()
            start = time.perf_counter()
            work()
            best = min(best, time.perf_counter() - start)
    finally:
        if gc_was_enabled:
            gc.enable()
    return best
