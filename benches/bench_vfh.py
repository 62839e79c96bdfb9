"""Side-by-side benchmark of fuzzynav's VFH per control cycle against a vectorised numpy VFH.

What is measured, in one run: the cost of behavior OA's per-cycle work from Python, one
``Vfh.update`` from a full scan (16 sonar + 16 IR readings) plus one ``Vfh.steer``, along a
trajectory, against a numpy implementation of the same VFH (``NumpyVfh`` below).

World and trajectory mirror the criterion bench ``crates/fuzzynav-core/benches/vfh.rs``: the
20 m x 20 m arena of ``bench_cast_rays.py`` with 50 random obstacles, drawn from
``fuzzynav.Rng(50)``; then 12 straight legs between random points, a pose every 0.05 m (0.5 m/s
at 10 Hz) heading along the leg, poses with less than 0.3 m clearance dropped; one noisy
``Nomad200.read`` per pose from the same generator. The certainty grid is 200 x 200 cells of
0.1 m; the target of each cycle is 3 m ahead along the heading.

The numpy peer vectorises what numpy can: per reading, the edge crossings of its segment are
``cumsum`` s, merged with a stable ``argsort``, the cells updated with fancy indexing; the
histogram is ``nonzero`` + ``arctan2`` + ``bincount`` over the window, the smoothing shifted
adds, the valleys ``diff`` s of the free mask. A VFH update is a chain of saturating updates
that depend on each other's order, so the 32 readings stay a Python loop. Before anything is
timed, the peer runs the whole trajectory beside fuzzynav and must agree on every cycle:
certainty grids equal, smoothed histograms within 1e-9, the same valley, sectors and found
flag, heading and speed within 1e-12. A disagreement prints the cycle and exits 1.

Timing: both are first run over the whole trajectory (a lived-in grid), then the timed pass
repeats the first ``cycles`` cycles from that same state, best of ``repeats``; one warm-up;
garbage collector off while timing; numpy on one thread. fuzzynav is also timed over the whole
trajectory. The target (<= 10 us per update + steer from Python) is reported, never asserted.

Run from the repository root (with fuzzynav installed)::

    python benches/bench_vfh.py           # full run, about a minute
    python benches/bench_vfh.py --quick   # smoke run

It prints the tables and writes the figures to ``benches/results/vfh.json``.
"""

from __future__ import annotations

import os

# Single-threaded numpy: set before numpy (and its BLAS) is imported.
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ["NUMEXPR_NUM_THREADS"] = "1"
os.environ["VECLIB_MAXIMUM_THREADS"] = "1"

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from bench_support import DisagreementError, arena, best_of, machine, write_json
from fuzzynav import GridMap, Nomad200, Rng, Scan, Steering, Vfh, World
from numpy.typing import NDArray
from rich.console import Console
from rich.table import Table

F64 = NDArray[np.float64]
U8 = NDArray[np.uint8]
Pose = tuple[float, float, float]

OBSTACLES = 50
LEGS = 12
STEP_M = 0.05
CLEARANCE_M = 0.3
GRID_CELLS = 200
CELL_M = 0.1
TARGET_AHEAD_M = 3.0
HISTOGRAM_TOLERANCE = 1e-9
ANGLE_TOLERANCE = 1e-12
TARGET_CYCLE_US = 10.0
RESULTS_PATH = Path(__file__).resolve().parent / "results" / "vfh.json"


@dataclass(frozen=True)
class Settings:
    """How much work each measurement does."""

    cycles: int
    repeats: int


FULL = Settings(cycles=400, repeats=5)
QUICK = Settings(cycles=40, repeats=2)


# --- world and trajectory, mirroring crates/fuzzynav-core/benches/vfh.rs ------------------------


def trajectory(world: World, legs: int, rng: Rng) -> list[Pose]:
    """Poses every 0.05 m along straight legs between random points, keeping 0.3 m clearance."""
    poses: list[Pose] = []
    fx, fy = 10.0, 10.0
    for _ in range(legs):
        tx, ty = rng.uniform(1.0, 19.0), rng.uniform(1.0, 19.0)
        dx, dy = tx - fx, ty - fy
        steps = int(math.sqrt(dx * dx + dy * dy) / STEP_M)
        theta = math.atan2(dy, dx)
        for k in range(steps):
            t = k / steps
            x, y = fx + t * dx, fy + t * dy
            if not world.collides_disk(x, y, CLEARANCE_M):
                poses.append((x, y, theta))
        fx, fy = tx, ty
    return poses


def target_of(pose: Pose) -> tuple[float, float]:
    """The cycle's target: 3 m ahead along the heading."""
    x, y, theta = pose
    return x + TARGET_AHEAD_M * math.cos(theta), y + TARGET_AHEAD_M * math.sin(theta)


# --- the vectorised numpy peer -----------------------------------------------------------------


def edge(origin: float, k: int, cell_m: float) -> float:
    """World coordinate of cell edge ``k``."""
    return origin + float(k) * cell_m


def axis_index(v: float, origin: float, cell_m: float) -> int:
    """The cell ``k`` with ``edge(k) <= v < edge(k + 1)``."""
    k = int((v - origin) / cell_m)
    while edge(origin, k, cell_m) > v:
        k -= 1
    while edge(origin, k + 1, cell_m) <= v:
        k += 1
    return k


def wrap_pi(a: float) -> float:
    """``a`` in (-pi, pi]."""
    r = a % math.tau
    return r - math.tau if r > math.pi else r


@dataclass(frozen=True)
class PeerSteering:
    """A steering decision of the numpy peer, fields as ``fuzzynav.Steering``."""

    heading_rad: float
    speed_fraction: float
    found: bool
    target_sector: int
    steer_sector: int
    valley: tuple[int, int] | None
    density_ahead: float


class NumpyVfh:
    """fuzzynav's VFH (``crates/fuzzynav-core/src/vfh.rs``) in numpy, vectorised per reading and window."""

    def __init__(self, vfh: Vfh, robot: Nomad200) -> None:
        self.rows, self.cols = vfh.shape
        self.cell_m, self.origin = vfh.cell_m, vfh.origin
        self.grid: U8 = np.zeros((self.rows, self.cols), dtype=np.uint8)
        self.ring_m = robot.sensor_ring_radius_m
        # Sensor bearings and sector boundaries with math.sin/cos (libm, as the core), not numpy's
        # own SIMD sin/cos, which may differ in the last bit.
        self.rings = [
            ([(math.cos(b), math.sin(b)) for b in (math.tau * i / n for i in range(n))], max_m)
            for n, max_m in (
                (robot.sonar_count, robot.sonar_max_range_m),
                (robot.ir_count, robot.ir_max_range_m),
            )
        ]
        self.n = vfh.sectors
        self.alpha = math.tau / self.n
        bounds = [(math.cos(k * self.alpha), math.sin(k * self.alpha)) for k in range(self.n)]
        bounds.append(bounds[0])
        self.bx = np.array([b[0] for b in bounds])
        self.by = np.array([b[1] for b in bounds])
        self.window_half = (vfh.window_cells - 1) // 2
        self.a, self.b = vfh.magnitude_a, vfh.magnitude_b
        self.l_ = vfh.smoothing_l
        self.threshold, self.s_max = vfh.threshold, vfh.s_max_sectors
        self.inc, self.dec, self.top = vfh.increment, vfh.decrement, vfh.certainty_max
        self.h_m, self.turn_full, self.v_min = vfh.density_max, vfh.turn_full_rad, vfh.speed_min_fraction

    # HIMM ------------------------------------------------------------------------------------

    def crossings(self, start: float, d: float, origin: float, k0: int, range_m: float) -> NDArray[np.int64]:
        """Fixed-point t (cell_m / 2**40) of the edges crossed along one axis before ``range_m``: a cumsum."""
        if d == 0.0 or math.isinf(1.0 / d):
            return np.empty(0, dtype=np.int64)
        inv = 1.0 / d
        scale = float(1 << 40) / self.cell_m

        def fixed(t: float) -> int:
            return int(min(t * scale + 0.5, float(1 << 62)))

        t0 = fixed((edge(origin, k0 + 1 if d > 0.0 else k0, self.cell_m) - start) * inv)
        dt, limit = fixed(self.cell_m * abs(inv)), fixed(range_m)
        if t0 >= limit:
            return np.empty(0, dtype=np.int64)
        steps = np.full((limit - t0) // dt + 2, dt, dtype=np.int64)
        steps[0] = t0
        ts = np.cumsum(steps)
        return ts[: int(np.searchsorted(ts, limit))]

    def paint(self, sx_m: float, sy_m: float, dx: float, dy: float, r: float, hit: bool) -> None:
        """One reading's update of ``self.grid``."""
        cell, (ox, oy) = self.cell_m, self.origin
        col, row = axis_index(sx_m, ox, cell), axis_index(sy_m, oy, cell)
        xs = self.crossings(sx_m, dx, ox, col, r)
        ys = self.crossings(sy_m, dy, oy, row, r)
        t = np.concatenate((xs, ys))
        is_x = np.concatenate((np.ones(len(xs), dtype=bool), np.zeros(len(ys), dtype=bool)))
        order = np.argsort(t, kind="stable")
        t, is_x = t[order], is_x[order]
        # Two crossings at the same t are one diagonal step: drop the cell between them.
        keep = np.ones(len(t), dtype=bool)
        keep[:-1] = t[:-1] != t[1:]
        cols = np.concatenate(([col], col + int(np.sign(dx)) * np.cumsum(is_x)[keep]))
        rows = np.concatenate(([row], row + int(np.sign(dy)) * np.cumsum(~is_x)[keep]))
        hit_col = hit_row = None
        if hit:
            hit_col = axis_index(sx_m + r * dx, ox, cell)
            hit_row = axis_index(sy_m + r * dy, oy, cell)
            at_hit = np.flatnonzero((cols == hit_col) & (rows == hit_row))
            if len(at_hit):
                cols, rows = cols[: at_hit[0]], rows[: at_hit[0]]
        inside = (cols >= 0) & (cols < self.cols) & (rows >= 0) & (rows < self.rows)
        rr, cc = rows[inside], cols[inside]
        g = self.grid
        g[rr, cc] = np.maximum(np.minimum(g[rr, cc], self.top).astype(np.int16) - self.dec, 0)
        if (
            hit_col is not None
            and hit_row is not None
            and 0 <= hit_col < self.cols
            and 0 <= hit_row < self.rows
        ):
            g[hit_row, hit_col] = min(int(g[hit_row, hit_col]) + self.inc, self.top)

    def update(self, pose: Pose, sonar_m: F64, ir_m: F64) -> None:
        """The HIMM update of one scan: sonar, then IR."""
        x, y, theta = pose
        st, ct = math.sin(theta), math.cos(theta)
        for (axes, max_m), ranges in zip(self.rings, (sonar_m, ir_m), strict=True):
            for (cb, sb), r in zip(axes, ranges.tolist(), strict=True):
                dx, dy = ct * cb - st * sb, st * cb + ct * sb
                self.paint(x + self.ring_m * dx, y + self.ring_m * dy, dx, dy, r, r < max_m)

    # histogram and steering ---------------------------------------------------------------------

    def sectors_of(self, dx: F64, dy: F64) -> NDArray[np.intp]:
        """The core's sector rule (boundary cross products), from an arctan2 estimate, vectorised."""
        n = self.n
        k = np.minimum((np.arctan2(dy, dx) % math.tau / self.alpha).astype(np.intp), n - 1)
        for _ in range(n):
            below = self.bx[k] * dy - self.by[k] * dx < 0.0
            above = ~below & (self.bx[k + 1] * dy - self.by[k + 1] * dx >= 0.0)
            if not (below.any() or above.any()):
                break
            k = np.where(below, k - 1, np.where(above, k + 1, k)) % n
        k[(dx == 0.0) & (dy == 0.0)] = 0
        return k

    def smoothed(self, pose: Pose) -> F64:
        """The smoothed polar histogram at ``pose``."""
        x, y, _ = pose
        cell, (ox, oy) = self.cell_m, self.origin
        u, v = (x - ox) / cell, (y - oy) / cell
        rc, rr = axis_index(x, ox, cell), axis_index(y, oy, cell)
        h = self.window_half
        c0, c1 = max(rc - h, 0), min(rc + h, self.cols - 1)
        r0, r1 = max(rr - h, 0), min(rr + h, self.rows - 1)
        raw = np.zeros(self.n)
        if c0 <= c1 and r0 <= r1:
            window = self.grid[r0 : r1 + 1, c0 : c1 + 1]
            wr, wc = np.nonzero(window)
            c = window[wr, wc].astype(np.float64)
            dx = (wc + c0).astype(np.float64) + 0.5 - u
            dy = (wr + r0).astype(np.float64) + 0.5 - v
            fall = self.a - self.b * np.sqrt(dx * dx + dy * dy)
            near = fall > 0.0
            k = self.sectors_of(dx[near], dy[near])
            raw = np.bincount(k, weights=c[near] * c[near] * fall[near], minlength=self.n).astype(np.float64)
        reach = self.l_ - 1
        padded = np.concatenate((raw[self.n - reach :], raw, raw[:reach]))
        out = np.zeros(self.n)
        for j in range(2 * reach + 1):
            out += float(self.l_ - abs(j - reach)) * padded[j : j + self.n]
        return out / float(2 * self.l_ - 1)

    def steer(self, pose: Pose, target: tuple[float, float]) -> tuple[PeerSteering, F64]:
        """The steering decision (and the smoothed histogram it used)."""
        hs = self.smoothed(pose)
        n, alpha, s_max = self.n, self.alpha, self.s_max
        theta = wrap_pi(pose[2])
        k_c = int(self.sectors_of(np.array([math.cos(theta)]), np.array([math.sin(theta)]))[0])
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        if dx == 0.0 and dy == 0.0:
            target_rad, k_t = theta, k_c
        else:
            target_rad = math.atan2(dy, dx)
            target_rad = math.pi if target_rad == -math.pi else target_rad
            k_t = int(self.sectors_of(np.array([dx]), np.array([dy]))[0])
        free = hs < self.threshold
        starts = np.flatnonzero(free & ~np.roll(free, 1))
        ends = np.flatnonzero(free & ~np.roll(free, -1))
        runs: list[tuple[int, int]]
        if free.all():
            runs = [(0, n - 1)]
        else:
            # Each run ends at the first run end at or after its start (circularly).
            runs = [(int(s), int(ends[np.searchsorted(ends, s) % len(ends)])) for s in starts]

        def length(v: tuple[int, int]) -> int:
            return (v[1] - v[0]) % n + 1

        def from_border(v: tuple[int, int], start: bool) -> float:
            if length(v) <= s_max:
                return wrap_pi((v[0] + length(v) / 2.0) * alpha)
            return wrap_pi(
                (v[0] + 0.5 + s_max / 2.0) * alpha if start else (v[1] + 0.5 - s_max / 2.0) * alpha
            )

        def sector(a: float) -> int:
            return int(self.sectors_of(np.array([math.cos(a)]), np.array([math.sin(a)]))[0])

        chosen: tuple[float, int, tuple[int, int]] | None = None
        if runs == [(0, n - 1)]:
            chosen = (target_rad, k_t, runs[0])
        elif runs:
            holding = [v for v in runs if (k_t - v[0]) % n < length(v)]
            if holding:
                v = holding[0]
                ds, de = (k_t - v[0]) % n, (v[1] - k_t) % n
                if length(v) > s_max and ds >= s_max / 2.0 and de >= s_max / 2.0:
                    chosen = (target_rad, k_t, v)
                else:
                    a = from_border(v, length(v) <= s_max or ds < de)
                    chosen = (a, sector(a), v)
            else:
                ranked = [
                    ((dist, abs(wrap_pi(from_border(v, start) - theta)), not start), from_border(v, start), v)
                    for v in runs
                    for dist, start in (((v[0] - k_t) % n, True), ((k_t - v[1]) % n, False))
                ]
                _, a, v = min(ranked, key=lambda c: c[0])
                chosen = (a, sector(a), v)
        ahead = float(hs[k_c])
        if chosen is None:
            return PeerSteering(theta, 0.0, False, k_t, k_c, None, ahead), hs
        a, k_s, v = chosen
        density = min(ahead, self.h_m) / self.h_m
        turn = min(abs(wrap_pi(a - theta)), self.turn_full) / self.turn_full
        speed = (1.0 - density) * (1.0 - turn) * (1.0 - self.v_min) + self.v_min
        return PeerSteering(a, speed, True, k_t, k_s, v, ahead), hs


# --- checks and timing ---------------------------------------------------------------------------


def check_cycle(
    i: int, vfh: Vfh, peer: NumpyVfh, ours: Steering, theirs: PeerSteering, hs: F64, pose: Pose
) -> float:
    """Raises ``DisagreementError`` naming cycle ``i`` unless both agree; returns the histogram |diff|."""
    if not np.array_equal(vfh.certainty, peer.grid):
        bad = np.argwhere(vfh.certainty != peer.grid)
        raise DisagreementError(
            f"cycle {i}, pose {pose!r}: certainty differs at {len(bad)} cells, first {bad[0]}"
        )
    diff = float(np.max(np.abs(vfh.polar_histogram(pose).smoothed - hs)))
    if not diff <= HISTOGRAM_TOLERANCE:
        raise DisagreementError(f"cycle {i}, pose {pose!r}: smoothed histogram |diff| = {diff!r}")
    near_threshold = bool(np.any(np.abs(hs - vfh.threshold) <= 1e-9))
    same = (ours.found, ours.valley, ours.target_sector, ours.steer_sector) == (
        theirs.found,
        theirs.valley,
        theirs.target_sector,
        theirs.steer_sector,
    )
    close = (
        abs(wrap_pi(ours.heading_rad - theirs.heading_rad)) <= ANGLE_TOLERANCE
        and abs(ours.speed_fraction - theirs.speed_fraction) <= ANGLE_TOLERANCE
    )
    if not (same and close) and not near_threshold:
        raise DisagreementError(f"cycle {i}, pose {pose!r}: fuzzynav {ours!r} vs peer {theirs!r}")
    return diff


def run(cfg: Settings, log: Console) -> dict[str, Any]:
    """Builds the scene, checks the peer cycle by cycle, times both."""
    rng = Rng(OBSTACLES)
    world = arena(OBSTACLES, rng)
    poses = trajectory(world, LEGS, rng)
    robot = Nomad200()
    scans: list[Scan] = [robot.read(world, p, rng) for p in poses]
    targets = [target_of(p) for p in poses]
    grid = GridMap(np.zeros((GRID_CELLS, GRID_CELLS), dtype=np.int8), CELL_M)
    vfh = Vfh(grid, robot=robot)
    peer = NumpyVfh(vfh, robot)

    log.log(f"{len(poses)} cycles along the trajectory: checking the numpy peer on every one")
    max_diff = 0.0
    found = 0
    for i, (pose, scan, target) in enumerate(zip(poses, scans, targets, strict=True)):
        vfh.update(pose, scan.sonar_m, scan.ir_m)
        peer.update(pose, scan.sonar_m, scan.ir_m)
        ours = vfh.steer(pose, target)
        theirs, hs = peer.steer(pose, target)
        max_diff = max(max_diff, check_cycle(i, vfh, peer, ours, theirs, hs, pose))
        found += ours.found
    lived_in: U8 = peer.grid.copy()
    nonzero = int(np.count_nonzero(lived_in))

    k = min(cfg.cycles, len(poses))
    log.log(f"timing: {k} cycles x {cfg.repeats} repeats each (fuzzynav also the whole trajectory)")
    update, steer = vfh.update, vfh.steer
    items = list(zip(poses, [s.sonar_m for s in scans], [s.ir_m for s in scans], targets, strict=True))

    def replay() -> None:
        vfh.reset()
        for pose, sonar, ir, _ in items:
            update(pose, sonar, ir)

    def restore_peer() -> None:
        peer.grid[...] = lived_in

    def fz_cycles(n: int) -> Callable[[], None]:
        def work() -> None:
            for pose, sonar, ir, target in items[:n]:
                update(pose, sonar, ir)
                steer(pose, target)

        return work

    def fz_updates() -> None:
        for pose, sonar, ir, _ in items[:k]:
            update(pose, sonar, ir)

    def fz_steers() -> None:
        for pose, _, _, target in items[:k]:
            steer(pose, target)

    def peer_cycles() -> None:
        for pose, sonar, ir, target in items[:k]:
            peer.update(pose, sonar, ir)
            peer.steer(pose, target)

    def peer_updates() -> None:
        for pose, sonar, ir, _ in items[:k]:
            peer.update(pose, sonar, ir)

    def peer_steers() -> None:
        for pose, _, _, target in items[:k]:
            peer.steer(pose, target)

    per = 1e6 / k
    fz_cycle = best_of(fz_cycles(k), cfg.repeats, replay) * per
    fz_update = best_of(fz_updates, cfg.repeats, replay) * per
    fz_steer = best_of(fz_steers, cfg.repeats, replay) * per
    fz_all = best_of(fz_cycles(len(items)), cfg.repeats, replay) * 1e6 / len(items)
    np_cycle = best_of(peer_cycles, cfg.repeats, restore_peer) * per
    np_update = best_of(peer_updates, cfg.repeats, restore_peer) * per
    np_steer = best_of(peer_steers, cfg.repeats, restore_peer) * per
    return {
        "obstacles": OBSTACLES,
        "trajectory_cycles": len(poses),
        "timed_cycles": k,
        "grid": [GRID_CELLS, GRID_CELLS],
        "cell_m": CELL_M,
        "lived_in_nonzero_cells": nonzero,
        "cycles_with_a_valley": found,
        "check": {"cycles": len(poses), "max_smoothed_abs_diff": max_diff, "certainty_equal": True},
        "fuzzynav_us": {
            "cycle": fz_cycle,
            "update": fz_update,
            "steer": fz_steer,
            "cycle_whole_trajectory": fz_all,
        },
        "numpy_us": {"cycle": np_cycle, "update": np_update, "steer": np_steer},
        "ratio": {
            "cycle": np_cycle / fz_cycle,
            "update": np_update / fz_update,
            "steer": np_steer / fz_steer,
        },
    }


# --- output ---------------------------------------------------------------------------------------


def render(out: Console, r: dict[str, Any]) -> list[dict[str, Any]]:
    """Prints the tables; returns the targets."""
    table = Table(
        title=f"VFH per control cycle from Python, {r['obstacles']} obstacles, "
        f"{r['grid'][0]}x{r['grid'][1]} grid of {r['cell_m']} m (µs; ratio = numpy / fuzzynav)"
    )
    for name in ("step", "fuzzynav", "numpy (vectorised)", "numpy ÷ fuzzynav"):
        table.add_column(name, justify="left" if name == "step" else "right")
    for key, label in (
        ("update", "update (16 sonar + 16 IR)"),
        ("steer", "steer (histogram, valleys)"),
        ("cycle", "update + steer"),
    ):
        table.add_row(
            label, f"{r['fuzzynav_us'][key]:.2f}", f"{r['numpy_us'][key]:.1f}", f"{r['ratio'][key]:.0f}x"
        )
    table.caption = (
        f"timed on the first {r['timed_cycles']} of {r['trajectory_cycles']} cycles from a lived-in grid "
        f"({r['lived_in_nonzero_cells']} cells > 0); fuzzynav over the whole trajectory: "
        f"{r['fuzzynav_us']['cycle_whole_trajectory']:.2f} µs per cycle; peer checked on every cycle, "
        f"max |Δh'| {r['check']['max_smoothed_abs_diff']:.1e}"
    )
    out.print(table)
    goals = [
        {
            "name": "Vfh.update + Vfh.steer µs per cycle from Python",
            "target": f"<= {TARGET_CYCLE_US:g} µs",
            "value": r["fuzzynav_us"]["cycle"],
            "met": r["fuzzynav_us"]["cycle"] <= TARGET_CYCLE_US,
        }
    ]
    goal_table = Table(title="Target from the brief (reported, not asserted)")
    for name in ("target", "wanted", "measured", ""):
        goal_table.add_column(name, justify="left" if name == "target" else "right")
    for g in goals:
        verdict = "[green]PASS[/green]" if g["met"] else "[red]MISS[/red]"
        goal_table.add_row(g["name"], g["target"], f"{g['value']:.2f} µs", verdict)
    out.print(goal_table)
    return goals


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="smoke run: fewer cycles and repeats")
    parser.add_argument(
        "--json", type=Path, default=RESULTS_PATH, help=f"where to write (default {RESULTS_PATH})"
    )
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    out = Console(width=None if sys.stdout.isatty() else 132)
    log = Console(stderr=True, log_path=False)
    meta = machine(numpy=np.__version__)
    started = time.perf_counter()
    try:
        result = run(cfg, log)
    except DisagreementError as e:
        out.print(f"[bold red]DISAGREEMENT[/bold red]: {e}")
        return 1
    meta["load_average_at_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    meta["wall_s"] = time.perf_counter() - started
    goals = render(out, result)
    payload = {
        "benchmark": "bench_vfh",
        "quick": args.quick,
        "settings": {
            **cfg.__dict__,
            "histogram_tolerance": HISTOGRAM_TOLERANCE,
            "angle_tolerance": ANGLE_TOLERANCE,
        },
        "machine": meta,
        "vfh": result,
        "targets": goals,
    }
    write_json(args.json, payload)
    out.print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
