"""Side-by-side benchmark of fuzzynav's NF1 wavefront against scikit-image's MCP and a numpy BFS.

What is measured, in one run: milliseconds per call and nanoseconds per grid cell (all cells,
obstacles included) of ``fuzzynav.nf1(occupied, goal_cell)``, the NF1 potential (4-connected
unit steps, 0 at the goal, inf on obstacles and unreachable cells, float64 (rows, cols)), on
square grids of 100², 500², 1000² and 2000² cells. The grids are those of the Rust criterion
bench ``crates/fuzzynav-core/benches/nf1.rs``: from ``fuzzynav.Rng(side)``, random rectangles of
width then height in [side // 50 + 1, side // 10 + 2), then first row and first column (each
clipped at the edge), drawn with ``Rng.integers(low, high)`` (the Rust ``Rng::integer``, [low,
high)) in the Rust order until at least 20 % of the cells are covered; the goal is the centre
cell (side // 2, side // 2), moved right (wrapping) to the first free cell. Two peers compute
the same field from the same ``occupied`` array:

* scikit-image: ``skimage.graph.MCP(costs, fully_connected=False).find_costs([goal])`` with
  costs 1.0 on free cells, 0.0 at the goal and inf on obstacles; building ``costs`` and the
  ``MCP`` object is timed with ``find_costs``, as a user would call it;
* numpy: a level-synchronous vectorised BFS on a flat grid padded with a one-cell wall border.
  Each level gathers the four neighbours of the frontier by index arithmetic, keeps the unseen
  free ones, removes duplicates with a stamp scatter (each candidate writes its position into a
  scratch array at its cell and keeps itself only if it reads its own position back: O(k), no
  sort; 2-3x faster here than ``np.unique``) and labels them. Padding and the final copy
  to a contiguous (rows, cols) array are timed.

Before anything is timed each peer's result is checked against fuzzynav's for exact equality
(``np.array_equal``: same shape, same values, inf included); a disagreement prints the first
differing cell and exits 1. The checking call doubles as the warm-up call.

Timing: ``time.perf_counter``, garbage collector off while timing, numpy's thread pools limited
to one thread (fuzzynav's NF1 is single-threaded). Each repeat runs back-to-back calls, as many
as make it last at least 0.2 s going by the warm-up call (one call for anything slower), and the
best repeat's time per call is reported. fuzzynav gets 5 repeats. Peers get 5 repeats too, but
only 3 when their warm-up call took over 0.25 s: MCP at 1000² and 2000² (1.2-2.3 s per call at
2000² on a 2-core VM), to keep the run under a minute. Ratios are the peer's time over
fuzzynav's (speedup). The issue's targets (fuzzynav >= 60x MCP at 2000², <= 5 ns per cell at
2000²) are reported as PASS or MISS, never asserted; in a --quick run (0.02 s repeats, 3
repeats for fuzzynav, 1 per peer) they are evaluated on the largest grid measured and say so.

Run from the repository root (with fuzzynav and scikit-image installed)::

    python benches/bench_nf1.py           # full run, under a minute
    python benches/bench_nf1.py --quick   # smoke run: 100² and 500² only, 1 repeat per peer

It prints the tables and writes the figures to ``benches/results/nf1.json``.
"""

from __future__ import annotations

import os

# Single-threaded numpy: set before numpy (and its BLAS) is imported. OPENBLAS_CORETYPE is left as is.
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ["NUMEXPR_NUM_THREADS"] = "1"
os.environ["VECLIB_MAXIMUM_THREADS"] = "1"
os.environ["RAYON_NUM_THREADS"] = "1"

import argparse
import gc
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import fuzzynav
import numpy as np
from bench_support import DisagreementError, load_average, machine, verdict, write_json
from fuzzynav import Rng
from numpy.typing import NDArray
from rich.console import Console
from rich.table import Table
from skimage.graph import MCP

F64 = NDArray[np.float64]
Bools = NDArray[np.bool_]
Cell = tuple[int, int]

COVER_FRACTION = 0.2  # the Rust bench's `covered * 5 < side * side`
TARGET_SIDE = 2000
TARGET_RATIO_VS_MCP = 60.0
TARGET_NS_PER_CELL = 5.0
RESULTS_PATH = Path(__file__).resolve().parent / "results" / "nf1.json"


@dataclass(frozen=True)
class Settings:
    """How much work each measurement does."""

    sides: tuple[int, ...]
    fuzzynav_repeats: int
    peer_repeats: int
    slow_peer_repeats: int
    slow_call_s: float
    min_repeat_s: float


FULL = Settings(
    sides=(100, 500, 1000, 2000),
    fuzzynav_repeats=5,
    peer_repeats=5,
    slow_peer_repeats=3,
    slow_call_s=0.25,
    min_repeat_s=0.2,
)
QUICK = Settings(
    sides=(100, 500),
    fuzzynav_repeats=3,
    peer_repeats=1,
    slow_peer_repeats=1,
    slow_call_s=0.25,
    min_repeat_s=0.02,
)


# --- grids, mirroring crates/fuzzynav-core/benches/nf1.rs --------------------------------------


def obstacle_grid(side: int, rng: Rng) -> tuple[Bools, Cell]:
    """The Rust bench's grid: random rectangles until 20 % is covered, and a free goal near the centre."""
    occupied = np.zeros((side, side), dtype=bool)
    covered = 0
    low, high = side // 50 + 1, side // 10 + 2
    while covered * 5 < side * side:
        w = rng.integers(low, high)
        h = rng.integers(low, high)
        r0 = rng.integers(0, side - min(h, side - 1))
        c0 = rng.integers(0, side - min(w, side - 1))
        block = occupied[r0 : r0 + h, c0 : c0 + w]  # slicing clips at the edge, as the Rust min()
        covered += block.size - int(np.count_nonzero(block))
        block[...] = True
    row, col = side // 2, side // 2
    while occupied[row, col]:
        col = (col + 1) % side
    return occupied, (row, col)


# --- peers -------------------------------------------------------------------------------------


def mcp_nf1(occupied: Bools, goal: Cell) -> F64:
    """scikit-image's minimum-cost path, 4-connected: cost 1 per free cell, 0 at the goal, inf on walls."""
    costs = np.where(occupied, np.inf, 1.0)
    costs[goal] = 0.0
    cumulative, _ = MCP(costs, fully_connected=False).find_costs([goal])
    return np.asarray(cumulative, dtype=np.float64)


def numpy_nf1(occupied: Bools, goal: Cell) -> F64:
    """Level-synchronous vectorised BFS on a padded flat grid; see the module docstring."""
    rows, cols = occupied.shape
    width = cols + 2
    padded = np.zeros((rows + 2, width), dtype=bool)
    padded[1:-1, 1:-1] = ~occupied
    unseen = padded.ravel()  # free and not labelled yet; the border is False
    dist = np.full(unseen.size, np.inf)
    start = (goal[0] + 1) * width + goal[1] + 1
    unseen[start] = False
    dist[start] = 0.0
    offsets = np.array([-1, 1, -width, width], dtype=np.intp)[:, None]
    stamp = np.empty(unseen.size, dtype=np.intp)
    order = np.arange(4 * (rows + cols) + 8, dtype=np.intp)
    front = np.array([start], dtype=np.intp)
    level = 1.0
    while True:
        candidates = (front + offsets).ravel()
        candidates = candidates[unseen[candidates]]
        if candidates.size == 0:
            break
        if candidates.size > order.size:
            order = np.arange(2 * candidates.size, dtype=np.intp)
        position = order[: candidates.size]
        stamp[candidates] = position  # repeated cells: exactly one of their positions survives
        candidates = candidates[stamp[candidates] == position]
        unseen[candidates] = False
        dist[candidates] = level
        front = candidates
        level += 1.0
    return dist.reshape(rows + 2, width)[1:-1, 1:-1].copy()


# --- timing and checks -------------------------------------------------------------------------


@dataclass(frozen=True)
class Timing:
    """The best repeat of back-to-back calls, as seconds per call."""

    best_s: float
    calls_per_repeat: int
    repeats: int
    warmup_s: float


def first_call(work: Callable[[], F64]) -> tuple[F64, float]:
    """The result of ``work`` and the seconds it took (the checking call, which is also the warm-up)."""
    start = time.perf_counter()
    result = work()
    return result, time.perf_counter() - start


def best_of(work: Callable[[], object], warmup_s: float, repeats: int, min_repeat_s: float) -> Timing:
    """Seconds per call of the fastest of ``repeats`` repeats of back-to-back calls of ``work``.

    Each repeat makes enough calls to last ``min_repeat_s`` by the warm-up call's time ``warmup_s``.
    """
    calls = max(1, math.ceil(min_repeat_s / max(warmup_s, 1e-9)))
    best = math.inf
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            start = time.perf_counter()
            for _ in range(calls):
                work()
            best = min(best, (time.perf_counter() - start) / calls)
    finally:
        if gc_was_enabled:
            gc.enable()
    return Timing(best_s=best, calls_per_repeat=calls, repeats=repeats, warmup_s=warmup_s)


def check_equal(what: str, ours: F64, theirs: F64) -> None:
    """Raises ``DisagreementError`` naming the first differing cell unless the arrays are identical."""
    if ours.shape != theirs.shape or ours.dtype != theirs.dtype:
        raise DisagreementError(
            f"{what}: fuzzynav gives {ours.dtype} {ours.shape}, the peer {theirs.dtype} {theirs.shape}"
        )
    if np.array_equal(ours, theirs):
        return
    differ = ours != theirs  # NaN compares unequal, as in array_equal
    r, c = (int(v) for v in np.argwhere(differ)[0])
    raise DisagreementError(
        f"{what}: {int(np.count_nonzero(differ)):,} cells differ, first at (row {r}, col {c}): "
        f"fuzzynav={float(ours[r, c])!r}, peer={float(theirs[r, c])!r}"
    )


def figures(timing: Timing, cells: int) -> dict[str, Any]:
    """A timing as JSON-able figures."""
    return {
        "best_s": timing.best_s,
        "ms_per_call": timing.best_s * 1e3,
        "ns_per_cell": timing.best_s * 1e9 / cells,
        "calls_per_repeat": timing.calls_per_repeat,
        "repeats": timing.repeats,
        "warmup_s": timing.warmup_s,
    }


# --- the benchmark -----------------------------------------------------------------------------


def bench_grid(side: int, cfg: Settings, log: Console) -> dict[str, Any]:
    """Time per call of fuzzynav and both peers on the ``side``² grid, after checking agreement."""
    occupied, goal = obstacle_grid(side, Rng(side))
    cells = side * side

    def run_fuzzynav() -> F64:
        return fuzzynav.nf1(occupied, goal)

    def run_mcp() -> F64:
        return mcp_nf1(occupied, goal)

    def run_numpy() -> F64:
        return numpy_nf1(occupied, goal)

    log.log(f"{side}²: checking peers")
    ours, warm_fz = first_call(run_fuzzynav)
    theirs_mcp, warm_mcp = first_call(run_mcp)
    check_equal(f"scikit-image MCP, {side}²", ours, theirs_mcp)
    theirs_np, warm_np = first_call(run_numpy)
    check_equal(f"numpy BFS, {side}²", ours, theirs_np)
    reachable = np.isfinite(ours)

    def peer_repeats(warmup_s: float) -> int:
        return cfg.slow_peer_repeats if warmup_s > cfg.slow_call_s else cfg.peer_repeats

    log.log(f"{side}²: timing")
    t_fz = best_of(run_fuzzynav, warm_fz, cfg.fuzzynav_repeats, cfg.min_repeat_s)
    t_mcp = best_of(run_mcp, warm_mcp, peer_repeats(warm_mcp), cfg.min_repeat_s)
    t_np = best_of(run_numpy, warm_np, peer_repeats(warm_np), cfg.min_repeat_s)
    return {
        "side": side,
        "cells": cells,
        "goal_cell": list(goal),
        "obstacle_fraction": float(np.mean(occupied)),
        "reachable_fraction": float(np.mean(reachable)),
        "max_potential": float(ours[reachable].max()),
        "fuzzynav": figures(t_fz, cells),
        "mcp": {**figures(t_mcp, cells), "equal": True},
        "numpy": {**figures(t_np, cells), "equal": True},
        "speedup_vs_mcp": t_mcp.best_s / t_fz.best_s,
        "speedup_vs_numpy": t_np.best_s / t_fz.best_s,
    }


# --- output ------------------------------------------------------------------------------------


def targets(grids: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The issue's targets on the 2000² grid (the largest measured otherwise), each with whether it is met."""
    at = next((g for g in grids if g["side"] == TARGET_SIDE), grids[-1])
    side = at["side"]
    note = "" if side == TARGET_SIDE else f" (target is at {TARGET_SIDE}²)"
    return [
        {
            "name": f"nf1 speedup vs scikit-image MCP at {side}²{note}",
            "side": side,
            "target": f">= {TARGET_RATIO_VS_MCP:g}x",
            "value": at["speedup_vs_mcp"],
            "met": at["speedup_vs_mcp"] >= TARGET_RATIO_VS_MCP,
        },
        {
            "name": f"nf1 ns per cell at {side}²{note}",
            "side": side,
            "target": f"<= {TARGET_NS_PER_CELL:g} ns",
            "value": at["fuzzynav"]["ns_per_cell"],
            "met": at["fuzzynav"]["ns_per_cell"] <= TARGET_NS_PER_CELL,
        },
    ]


def ms(x: float) -> str:
    """Milliseconds with 3 significant digits (at least 3 decimals under 1 ms)."""
    return f"{x:.3f}" if x < 1.0 else f"{x:.3g}" if x < 100.0 else f"{x:.0f}"


def render(out: Console, grids: list[dict[str, Any]], goals: list[dict[str, Any]], load: str) -> None:
    """Prints the two tables."""
    table = Table(
        title="fuzzynav.nf1, one core (ms per call, ns per cell; speedup = peer time / fuzzynav time)"
    )
    for name in (
        "grid",
        "obstacles",
        "reachable",
        "max U",
        "fuzzynav ms",
        "ns/cell",
        "MCP ms",
        "ns/cell",
        "x MCP",
        "numpy ms",
        "ns/cell",
        "x numpy",
    ):
        table.add_column(name, justify="right")
    for g in grids:
        fz, mcp, npy = g["fuzzynav"], g["mcp"], g["numpy"]
        table.add_row(
            f"{g['side']}²",
            f"{g['obstacle_fraction']:.1%}",
            f"{g['reachable_fraction']:.1%}",
            f"{g['max_potential']:.0f}",
            ms(fz["ms_per_call"]),
            f"{fz['ns_per_cell']:.2f}",
            ms(mcp["ms_per_call"]),
            f"{mcp['ns_per_cell']:.0f}",
            f"{g['speedup_vs_mcp']:.0f}x",
            ms(npy["ms_per_call"]),
            f"{npy['ns_per_cell']:.1f}",
            f"{g['speedup_vs_numpy']:.1f}x",
        )
    repeats = ", ".join(
        f"{g['side']}²: {g['fuzzynav']['repeats']}/{g['mcp']['repeats']}/{g['numpy']['repeats']}"
        for g in grids
    )
    table.caption = (
        f"both peers equal to fuzzynav on every cell (inf included); best repeat, "
        f"repeats fuzzynav/MCP/numpy {repeats}; load average {load}"
    )
    out.print(table)

    goal_table = Table(title="Targets from the issue (reported, not asserted)")
    for name in ("target", "wanted", "measured", ""):
        goal_table.add_column(name, justify="left" if name == "target" else "right")
    for g in goals:
        shown = f"{g['value']:.1f}x" if g["target"].endswith("x") else f"{g['value']:.2f} ns"
        goal_table.add_row(g["name"], g["target"], shown, verdict(g["met"]))
    out.print(goal_table)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="smoke run: 100² and 500² only, fewer repeats")
    parser.add_argument(
        "--json", type=Path, default=RESULTS_PATH, help=f"where to write (default {RESULTS_PATH})"
    )
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    out = Console(width=None if sys.stdout.isatty() else 132)
    log = Console(stderr=True, log_path=False)
    meta = machine(numpy=np.__version__, **{"scikit-image": metadata.version("scikit-image")})
    started = time.perf_counter()
    try:
        grids = [bench_grid(side, cfg, log) for side in cfg.sides]
    except DisagreementError as e:
        out.print(f"[bold red]DISAGREEMENT[/bold red]: {e}")
        return 1
    goals = targets(grids)
    meta["load_average_at_end"] = load_average()
    meta["wall_s"] = time.perf_counter() - started
    loads = [meta["load_average_at_start"], meta["load_average_at_end"]]
    load = " -> ".join(f"{a[0]:.2f}" for a in loads if a is not None) or "n/a"
    render(out, grids, goals, load)
    payload = {
        "benchmark": "bench_nf1",
        "quick": args.quick,
        "settings": {**cfg.__dict__, "sides": list(cfg.sides), "cover_fraction": COVER_FRACTION},
        "machine": meta,
        "grids": grids,
        "targets": goals,
    }
    write_json(args.json, payload)
    out.print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
