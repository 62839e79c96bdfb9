"""Side-by-side benchmark of fuzzynav's ray casting and Nomad 200 scan against Python peers.

What is measured, in one run:

1. ``World.cast_rays`` throughput (rays/s, one core) in the worlds of the Rust criterion bench
   ``crates/fuzzynav-core/benches/cast_rays.rs``: a 20 m x 20 m ``World(20, 20)`` with 10, 50
   and 200 random obstacles (alternating axis-aligned boxes 0.2-1.2 m wide with aspect 0.3-1
   and convex hexagons of that diameter, centres uniform in [0.5, 19.5]^2), rays from random
   free points (no obstacle within 0.3 m) in random directions, 6.477 m range, every draw from
   ``fuzzynav.Rng(obstacles)`` in the Rust bench's order. Two peers compute the same distances:

   * numpy: brute force over every obstacle edge (walls included), every ray x every segment
     intersection parameter at once, in chunks of rays, min over segments;
   * shapely 2: an STRtree over the obstacle polygons; per ray a LineString of length
     max_range, ``tree.query`` candidates, intersection with each candidate's boundary, the
     distance from the origin to it, min per ray (all through shapely's array functions).

   Before anything is timed the peers are checked against fuzzynav (max abs difference at
   most 1e-9 m on every ray either peer is timed on); a disagreement prints the ray and exits 1.

2. Microseconds per full Nomad 200 scan from Python, ``Nomad200().read(world, pose, rng)``, in
   the 200-obstacle world over random free poses, against a pure-numpy peer that casts the same
   16 x 5 sonar and 16 x 3 IR rays with the brute force above, one numpy call per scan, and
   reduces them to noise-free readings (no noise draw, no bumper: less work than ``read``). The
   peer is checked against ``Nomad200().predict(world, pose, known_only=False)`` first.

Timing: ``time.perf_counter``, one warm-up call, then the best of 5 repeats, garbage collector
off while timing; numpy's thread pools are limited to one thread. Ratios are fuzzynav's rate
over the peer's. The issue's targets (>= 10 M rays/s at 200 obstacles, >= 50x the numpy peer,
<= 15 us per scan) are reported as PASS or MISS, never asserted.

Run from the repository root (with fuzzynav installed)::

    python benches/bench_cast_rays.py           # full run, a few minutes
    python benches/bench_cast_rays.py --quick   # smoke run: fewer rays and repeats

It prints the tables and writes the figures to ``benches/results/cast_rays.json``.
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
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from bench_support import DisagreementError, arena, best_of, machine, verdict, write_json
from fuzzynav import Nomad200, Rng, World
from numpy.typing import NDArray
from rich.console import Console
from rich.table import Table

F64 = NDArray[np.float64]

MAX_RANGE_M = 6.477
OBSTACLE_COUNTS = (10, 50, 200)
CLEARANCE_M = 0.3
TOLERANCE_M = 1e-9
CHUNK_ELEMENTS = 1 << 20  # rays x segments per numpy chunk: 8 MiB per float64 temporary
TARGET_RAYS_PER_S = 10e6
TARGET_RATIO_VS_NUMPY = 50.0
TARGET_SCAN_US = 15.0
RESULTS_PATH = Path(__file__).resolve().parent / "results" / "cast_rays.json"


@dataclass(frozen=True)
class Settings:
    """How much work each measurement does."""

    fuzzynav_rays: int
    numpy_rays: int
    shapely_rays: int
    scan_poses: int
    scan_calls: int
    peer_scan_calls: int
    repeats: int


FULL = Settings(
    fuzzynav_rays=100_000,
    numpy_rays=20_000,
    shapely_rays=2_000,
    scan_poses=4_096,
    scan_calls=20_000,
    peer_scan_calls=2_000,
    repeats=5,
)
QUICK = Settings(
    fuzzynav_rays=10_000,
    numpy_rays=2_000,
    shapely_rays=200,
    scan_poses=256,
    scan_calls=2_000,
    peer_scan_calls=200,
    repeats=2,
)


# --- worlds, mirroring crates/fuzzynav-core/benches/cast_rays.rs -------------------------------


def free_points(world: World, n: int, rng: Rng) -> F64:
    """``n`` uniform points of the arena with no obstacle within ``CLEARANCE_M``, shape (n, 2)."""
    points: list[tuple[float, float]] = []
    while len(points) < n:
        x, y = rng.uniform(0.0, 20.0), rng.uniform(0.0, 20.0)
        if not world.collides_disk(x, y, CLEARANCE_M):
            points.append((x, y))
    return np.array(points, dtype=np.float64).reshape(n, 2)


def uniform_array(rng: Rng, n: int, low: float, high: float) -> F64:
    """``n`` draws ``rng.uniform(low, high)`` in order."""
    return np.array([rng.uniform(low, high) for _ in range(n)], dtype=np.float64)


# --- numpy brute-force peer --------------------------------------------------------------------


@dataclass(frozen=True)
class Segments:
    """Every obstacle edge as ``a + s * e``, s in [0, 1]: start points and edge vectors."""

    ax: F64
    ay: F64
    ex: F64
    ey: F64

    @staticmethod
    def of(world: World) -> Segments:
        """All edges of all obstacles (walls included), each polygon closed."""
        starts = [o.vertices for o in world.obstacles]
        ends = [np.roll(v, -1, axis=0) for v in starts]
        a = np.concatenate(starts)
        e = np.concatenate(ends) - a
        return Segments(
            ax=np.ascontiguousarray(a[:, 0]),
            ay=np.ascontiguousarray(a[:, 1]),
            ex=np.ascontiguousarray(e[:, 0]),
            ey=np.ascontiguousarray(e[:, 1]),
        )

    def __len__(self) -> int:
        return len(self.ax)


def numpy_cast(segs: Segments, origins: F64, angles: F64, max_range: float | F64) -> F64:
    """Distance along each ray to the nearest segment, ``max_range`` (scalar or per ray) if none.

    Solves ``o + t d = a + s e`` for every ray x segment pair of a chunk at once, keeps
    ``t >= 0, 0 <= s <= 1`` and takes the min over segments. Origins are assumed free.
    """
    n = len(angles)
    dx, dy = np.cos(angles), np.sin(angles)
    limit = np.broadcast_to(np.asarray(max_range, dtype=np.float64), (n,))
    out = np.empty(n, dtype=np.float64)
    chunk = max(1, CHUNK_ELEMENTS // len(segs))
    with np.errstate(divide="ignore", invalid="ignore"):
        for lo in range(0, n, chunk):
            hi = min(n, lo + chunk)
            cx, cy = dx[lo:hi, None], dy[lo:hi, None]
            wx = segs.ax - origins[lo:hi, 0, None]
            wy = segs.ay - origins[lo:hi, 1, None]
            den = cx * segs.ey - cy * segs.ex
            t = (wx * segs.ey - wy * segs.ex) / den
            s = (wx * cy - wy * cx) / den
            hit = (s >= 0.0) & (s <= 1.0) & (t >= 0.0)
            nearest = np.where(hit, t, np.inf).min(axis=1)
            np.minimum(nearest, limit[lo:hi], out=out[lo:hi])
    return out


# --- shapely peer ------------------------------------------------------------------------------


class ShapelyPeer:
    """Ray casting with shapely 2: an STRtree over the obstacle polygons."""

    def __init__(self, world: World) -> None:
        polygons = [shapely.Polygon(o.vertices) for o in world.obstacles]
        self.tree = shapely.STRtree(polygons)
        self.boundaries: Any = shapely.boundary(np.array(polygons, dtype=object))

    def cast(self, origins: F64, angles: F64, max_range: float) -> F64:
        """One LineString of length ``max_range`` per ray; min distance to its boundary hits."""
        n = len(angles)
        ends = origins + max_range * np.column_stack((np.cos(angles), np.sin(angles)))
        lines: Any = shapely.linestrings(np.stack((origins, ends), axis=1))
        starts: Any = shapely.points(origins)
        ray_idx, obstacle_idx = self.tree.query(lines)
        hits = shapely.intersection(lines[ray_idx], self.boundaries[obstacle_idx])
        distance = np.asarray(shapely.distance(starts[ray_idx], hits), dtype=np.float64)  # NaN: no hit
        out = np.full(n, max_range, dtype=np.float64)
        np.fmin.at(out, ray_idx, distance)
        return out


# --- numpy Nomad 200 scan peer -----------------------------------------------------------------


def ray_offsets(cone_rad: float, rays: int) -> F64:
    """Offsets of ``rays`` rays spread evenly over a cone (the axis alone for one ray), as in Rust."""
    step = cone_rad / (rays - 1) if rays > 1 else 0.0
    start = -cone_rad / 2.0 if rays > 1 else 0.0
    return np.array([start + step * k for k in range(rays)], dtype=np.float64)


class NumpyScan:
    """The Nomad 200's noise-free sonar and IR readings through ``numpy_cast``, one call per scan."""

    def __init__(self, robot: Nomad200, segs: Segments) -> None:
        self.segs = segs
        self.ring = robot.sensor_ring_radius_m
        self.sonar = (robot.sonar_count, robot.sonar_rays)
        self.ir = (robot.ir_count, robot.ir_rays)
        self.sonar_span = (robot.sonar_min_range_m, robot.sonar_max_range_m)
        self.ir_max = robot.ir_max_range_m
        bearings: list[F64] = []
        offsets: list[F64] = []
        limits: list[F64] = []
        for (count, rays), cone, limit in (
            (self.sonar, robot.sonar_cone_rad, robot.sonar_max_range_m),
            (self.ir, robot.ir_beam_rad, robot.ir_max_range_m),
        ):
            bearing = math.tau * np.arange(count, dtype=np.float64) / count
            bearings.append(np.repeat(bearing, rays))
            offsets.append(np.tile(ray_offsets(cone, rays), count))
            limits.append(np.full(count * rays, limit, dtype=np.float64))
        self.bearings = np.concatenate(bearings)
        self.offsets = np.concatenate(offsets)
        self.limits = np.concatenate(limits)
        self.split = self.sonar[0] * self.sonar[1]

    def scan(self, pose: F64) -> tuple[F64, F64]:
        """Sonar and IR ranges at ``pose`` (x, y, theta), noise-free, saturated like ``predict``."""
        phi = pose[2] + self.bearings
        origins = np.column_stack((pose[0] + self.ring * np.cos(phi), pose[1] + self.ring * np.sin(phi)))
        ranges = numpy_cast(self.segs, origins, phi + self.offsets, self.limits)
        lo, hi = self.sonar_span
        sonar = ranges[: self.split].reshape(self.sonar).min(axis=1)
        sonar = np.where(sonar >= hi, hi, np.clip(sonar, lo, hi))
        ir = ranges[self.split :].reshape(self.ir).min(axis=1)
        ir = np.where(ir >= self.ir_max, self.ir_max, np.clip(ir, 0.0, self.ir_max))
        return sonar, ir


# --- timing and checks -------------------------------------------------------------------------


def check_rays(what: str, origins: F64, angles: F64, ours: F64, theirs: F64) -> float:
    """Max abs difference of two distance arrays; raises ``DisagreementError`` naming the worst ray."""
    diff = np.abs(ours - theirs)
    worst = int(np.argmax(diff))
    if not np.all(diff <= TOLERANCE_M):  # also catches NaN
        raise DisagreementError(
            f"{what}: ray {worst} origin=({origins[worst, 0]!r}, {origins[worst, 1]!r}) "
            f"angle={angles[worst]!r} rad: fuzzynav={ours[worst]!r} m, peer={theirs[worst]!r} m, "
            f"|diff|={diff[worst]!r} m > {TOLERANCE_M} m ({int(np.sum(~(diff <= TOLERANCE_M)))} rays)"
        )
    return float(diff[worst])


def rate(n: int, seconds: float) -> float:
    """Items per second."""
    return n / seconds


def si(x: float) -> str:
    """``x`` with an SI prefix, 3 significant digits."""
    for factor, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(x) >= factor:
            return f"{x / factor:.3g} {prefix}"
    return f"{x:.3g}"


# --- the two benchmarks ------------------------------------------------------------------------


def bench_cast_rays(obstacles: int, cfg: Settings, log: Console) -> dict[str, Any]:
    """Rays/s of fuzzynav and both peers in the ``obstacles`` world, after checking agreement."""
    rng = Rng(obstacles)
    world = arena(obstacles, rng)
    n = cfg.fuzzynav_rays
    origins = free_points(world, n, rng)
    angles = uniform_array(rng, n, -math.pi, math.pi)
    segs = Segments.of(world)
    shapely_peer = ShapelyPeer(world)
    n_np, n_sh = min(cfg.numpy_rays, n), min(cfg.shapely_rays, n)
    o_np, a_np = origins[:n_np], angles[:n_np]
    o_sh, a_sh = origins[:n_sh], angles[:n_sh]

    log.log(f"{obstacles} obstacles ({len(world)} with walls, {len(segs)} edges): checking peers")
    ours = world.cast_rays(origins, angles, MAX_RANGE_M)
    diff_numpy = check_rays(
        f"numpy peer, {obstacles} obstacles",
        origins,
        angles,
        ours,
        numpy_cast(segs, origins, angles, MAX_RANGE_M),
    )
    diff_shapely = check_rays(
        f"shapely peer, {obstacles} obstacles",
        o_sh,
        a_sh,
        ours[:n_sh],
        shapely_peer.cast(o_sh, a_sh, MAX_RANGE_M),
    )
    hit_fraction = float(np.mean(ours < MAX_RANGE_M))

    log.log(f"{obstacles} obstacles: timing")
    t_fz = best_of(lambda: world.cast_rays(origins, angles, MAX_RANGE_M), cfg.repeats)
    t_np = best_of(lambda: numpy_cast(segs, o_np, a_np, MAX_RANGE_M), cfg.repeats)
    t_sh = best_of(lambda: shapely_peer.cast(o_sh, a_sh, MAX_RANGE_M), cfg.repeats)
    fz, npr, shr = rate(n, t_fz), rate(n_np, t_np), rate(n_sh, t_sh)
    return {
        "obstacles": obstacles,
        "polygons_with_walls": len(world),
        "segments": len(segs),
        "hit_fraction": hit_fraction,
        "fuzzynav": {"rays": n, "best_s": t_fz, "rays_per_s": fz},
        "numpy": {
            "rays": n_np,
            "best_s": t_np,
            "rays_per_s": npr,
            "max_abs_diff_m": diff_numpy,
            "checked_rays": n,
        },
        "shapely": {
            "rays": n_sh,
            "best_s": t_sh,
            "rays_per_s": shr,
            "max_abs_diff_m": diff_shapely,
            "checked_rays": n_sh,
        },
        "ratio_vs_numpy": fz / npr,
        "ratio_vs_shapely": fz / shr,
    }


def bench_scan(cfg: Settings, log: Console) -> dict[str, Any]:
    """Microseconds per Nomad 200 scan, fuzzynav ``read``/``predict`` and the numpy peer."""
    rng = Rng(200)
    world = arena(200, rng)
    points = free_points(world, cfg.scan_poses, rng)
    thetas = uniform_array(rng, cfg.scan_poses, 0.0, 6.283)
    pose_array = np.column_stack((points, thetas))
    poses: list[F64] = [np.ascontiguousarray(p) for p in pose_array]
    robot = Nomad200()
    peer = NumpyScan(robot, Segments.of(world))
    calls: Sequence[F64] = [poses[i % len(poses)] for i in range(cfg.scan_calls)]
    peer_calls: Sequence[F64] = [poses[i % len(poses)] for i in range(cfg.peer_scan_calls)]

    log.log("Nomad 200 scan, 200 obstacles: checking the numpy peer against predict()")
    diff = 0.0
    for i, pose in enumerate(poses[: cfg.peer_scan_calls]):
        want = robot.predict(world, pose, known_only=False)
        sonar, ir = peer.scan(pose)
        for name, ours, theirs in (("sonar", want.sonar_m, sonar), ("ir", want.ir_m, ir)):
            d = np.abs(ours - theirs)
            if not np.all(d <= TOLERANCE_M):
                k = int(np.nanargmax(np.where(np.isnan(d), np.inf, d)))
                raise DisagreementError(
                    f"numpy scan peer: pose {i} = {tuple(float(v) for v in pose)!r}, {name}[{k}]: "
                    f"fuzzynav={ours[k]!r} m, peer={theirs[k]!r} m, |diff|={d[k]!r} m > {TOLERANCE_M} m"
                )
            diff = max(diff, float(d.max()))

    log.log("Nomad 200 scan: timing")
    read, predict, world_ = robot.read, robot.predict, world

    def run_read() -> None:
        for pose in calls:
            read(world_, pose, rng)

    def run_predict() -> None:
        for pose in calls:
            predict(world_, pose, False)

    def run_peer() -> None:
        scan = peer.scan
        for pose in peer_calls:
            scan(pose)

    t_read = best_of(run_read, cfg.repeats)
    t_predict = best_of(run_predict, cfg.repeats)
    t_peer = best_of(run_peer, cfg.repeats)
    read_us = t_read / len(calls) * 1e6
    predict_us = t_predict / len(calls) * 1e6
    peer_us = t_peer / len(peer_calls) * 1e6
    return {
        "obstacles": 200,
        "poses": len(poses),
        "rays_per_scan": len(peer.bearings),
        "read": {"calls": len(calls), "best_s": t_read, "us_per_scan": read_us},
        "predict": {"calls": len(calls), "best_s": t_predict, "us_per_scan": predict_us},
        "numpy": {
            "calls": len(peer_calls),
            "best_s": t_peer,
            "us_per_scan": peer_us,
            "max_abs_diff_m": diff,
            "checked_poses": min(len(poses), cfg.peer_scan_calls),
        },
        "ratio_read_vs_numpy": peer_us / read_us,
        "ratio_predict_vs_numpy": peer_us / predict_us,
    }


# --- output ------------------------------------------------------------------------------------


def targets(cast: list[dict[str, Any]], scan: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with the measured value and whether it is met."""
    at200 = next(r for r in cast if r["obstacles"] == 200)
    rows: list[dict[str, Any]] = [
        {
            "name": "cast_rays rays/s at 200 obstacles",
            "target": f">= {si(TARGET_RAYS_PER_S)} rays/s",
            "value": at200["fuzzynav"]["rays_per_s"],
            "met": at200["fuzzynav"]["rays_per_s"] >= TARGET_RAYS_PER_S,
        }
    ]
    rows += [
        {
            "name": f"cast_rays vs numpy peer at {r['obstacles']} obstacles",
            "target": f">= {TARGET_RATIO_VS_NUMPY:g}x",
            "value": r["ratio_vs_numpy"],
            "met": r["ratio_vs_numpy"] >= TARGET_RATIO_VS_NUMPY,
        }
        for r in cast
    ]
    rows.append(
        {
            "name": "Nomad200.read µs per scan at 200 obstacles",
            "target": f"<= {TARGET_SCAN_US:g} µs",
            "value": scan["read"]["us_per_scan"],
            "met": scan["read"]["us_per_scan"] <= TARGET_SCAN_US,
        }
    )
    return rows


def render(
    out: Console, cast: list[dict[str, Any]], scan: dict[str, Any], goals: list[dict[str, Any]]
) -> None:
    """Prints the three tables."""
    table = Table(title="World.cast_rays, one core, 6.477 m range (rays/s; ratio = fuzzynav / peer)")
    for name in (
        "obstacles",
        "edges",
        "fuzzynav",
        "numpy",
        "x numpy",
        "shapely",
        "x shapely",
        "max|Δ| numpy",
        "max|Δ| shapely",
    ):
        table.add_column(name, justify="right")
    for r in cast:
        table.add_row(
            str(r["obstacles"]),
            str(r["segments"]),
            si(r["fuzzynav"]["rays_per_s"]),
            si(r["numpy"]["rays_per_s"]),
            f"{r['ratio_vs_numpy']:.1f}x",
            si(r["shapely"]["rays_per_s"]),
            f"{r['ratio_vs_shapely']:.0f}x",
            f"{r['numpy']['max_abs_diff_m']:.1e}",
            f"{r['shapely']['max_abs_diff_m']:.1e}",
        )
    r0 = cast[0]
    table.caption = (
        f"rays timed: fuzzynav {r0['fuzzynav']['rays']:,}, numpy {r0['numpy']['rays']:,}, "
        f"shapely {r0['shapely']['rays']:,}; numpy checked on all {r0['numpy']['checked_rays']:,}"
    )
    out.print(table)

    scans = Table(title="Nomad 200 full scan from Python, 200 obstacles (16x5 sonar + 16x3 IR rays)")
    for name in ("implementation", "calls", "µs / scan", "scan / s", "numpy ÷ this", "max|Δ| vs predict"):
        scans.add_column(name, justify="left" if name == "implementation" else "right")
    for label, key in (("fuzzynav Nomad200.read", "read"), ("fuzzynav Nomad200.predict", "predict")):
        us = scan[key]["us_per_scan"]
        scans.add_row(
            label,
            f"{scan[key]['calls']:,}",
            f"{us:.2f}",
            si(1e6 / us),
            f"{scan['numpy']['us_per_scan'] / us:.1f}x",
            "",
        )
    peer = scan["numpy"]
    scans.add_row(
        "numpy brute force (noise-free)",
        f"{peer['calls']:,}",
        f"{peer['us_per_scan']:.2f}",
        si(1e6 / peer["us_per_scan"]),
        "1.0x",
        f"{peer['max_abs_diff_m']:.1e}",
    )
    out.print(scans)

    goal_table = Table(title="Targets from the issue (reported, not asserted)")
    for name in ("target", "wanted", "measured", ""):
        goal_table.add_column(name, justify="left" if name == "target" else "right")
    for g in goals:
        value = g["value"]
        shown = (
            si(value) + " rays/s"
            if "rays/s" in g["target"]
            else (f"{value:.1f}x" if g["target"].endswith("x") else f"{value:.2f} µs")
        )
        goal_table.add_row(g["name"], g["target"], shown, verdict(g["met"]))
    out.print(goal_table)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="smoke run: fewer rays, calls and repeats")
    parser.add_argument(
        "--json", type=Path, default=RESULTS_PATH, help=f"where to write (default {RESULTS_PATH})"
    )
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    out = Console(width=None if sys.stdout.isatty() else 132)
    log = Console(stderr=True, log_path=False)
    meta = machine(numpy=np.__version__, shapely=shapely.__version__)
    started = time.perf_counter()
    try:
        cast = [bench_cast_rays(k, cfg, log) for k in OBSTACLE_COUNTS]
        scan = bench_scan(cfg, log)
    except DisagreementError as e:
        out.print(f"[bold red]DISAGREEMENT[/bold red] beyond {TOLERANCE_M} m: {e}")
        return 1
    goals = targets(cast, scan)
    meta["load_average_at_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    meta["wall_s"] = time.perf_counter() - started
    render(out, cast, scan, goals)
    payload = {
        "benchmark": "bench_cast_rays",
        "quick": args.quick,
        "settings": {**cfg.__dict__, "max_range_m": MAX_RANGE_M, "tolerance_m": TOLERANCE_M},
        "machine": meta,
        "cast_rays": cast,
        "scan": scan,
        "targets": goals,
    }
    write_json(args.json, payload)
    out.print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
