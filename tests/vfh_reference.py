"""A plain-Python reference of the 1991 VFH as fuzzynav defines it (``crates/fuzzynav-core/src/vfh.rs``).

Written for obviousness, not speed: per-cell loops, the grid traversal as a sorted list of edge
crossings, a sector found by trying every sector, the smoothing as the paper's sum, the valley
rules spelled out case by case. The floating-point expressions are the core's, operation for
operation (IEEE doubles and the same libm give the same bits), so certainty grids agree exactly
and histograms to the last bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

U8 = NDArray[np.uint8]


@dataclass(frozen=True)
class Params:
    """The VFH parameters; the defaults are fuzzynav's."""

    window_cells: int = 33
    sectors: int = 72
    smoothing_l: int = 5
    threshold: float = 40.0
    s_max_sectors: int = 18
    increment: int = 3
    decrement: int = 1
    certainty_max: int = 15
    magnitude_a: float = 1.0
    density_max: float = 90.0
    turn_full_rad: float = math.pi / 2
    speed_min_fraction: float = 0.0


@dataclass(frozen=True)
class Ring:
    """Sensor count and maximum range of one ring."""

    count: int
    max_range_m: float


@dataclass(frozen=True)
class Steer:
    """A steering decision, fields as ``fuzzynav.Steering``."""

    heading_rad: float
    speed_fraction: float
    found: bool
    target_sector: int
    steer_sector: int
    valley: tuple[int, int] | None
    density_ahead: float


def edge(origin: float, k: int, cell_m: float) -> float:
    """World coordinate of cell edge ``k``: GridMap's ``origin + k * cell_m``."""
    return origin + float(k) * cell_m


def axis_index(v: float, origin: float, cell_m: float) -> int:
    """The ``k`` with ``edge(k) <= v < edge(k + 1)``."""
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


class ReferenceVfh:
    """The VFH of fuzzynav, one cell at a time."""

    def __init__(
        self,
        rows: int,
        cols: int,
        cell_m: float,
        origin: tuple[float, float],
        ring_radius_m: float,
        sonar: Ring,
        ir: Ring,
        params: Params | None = None,
    ) -> None:
        self.rows, self.cols, self.cell_m, self.origin = rows, cols, cell_m, origin
        self.ring_radius_m = ring_radius_m
        self.sonar, self.ir = sonar, ir
        self.p = params or Params()
        n = self.p.sectors
        self.alpha = math.tau / n
        d_max = math.sqrt(2.0) * (self.p.window_cells - 1) / 2.0
        self.b = self.p.magnitude_a / d_max
        self.bounds = [(math.cos(k * self.alpha), math.sin(k * self.alpha)) for k in range(n)]
        self.bounds.append(self.bounds[0])

    # --- HIMM -----------------------------------------------------------------------------

    def fixed(self, t: float) -> int:
        """``t`` in the walk's fixed point: units of cell_m / 2**40, rounded half up, capped at 2**62."""
        return int(min(t * (float(1 << 40) / self.cell_m) + 0.5, float(1 << 62)))

    def crossings(self, start: float, d: float, origin: float, k0: int, range_m: float) -> list[int]:
        """Fixed-point t of the successive edges crossed along one axis before ``range_m``."""
        # No motion along the axis, or so little (a subnormal component) that 1/d overflows.
        if d == 0.0 or math.isinf(1.0 / d):
            return []
        inv = 1.0 / d
        k = k0 + 1 if d > 0.0 else k0
        t = self.fixed((edge(origin, k, self.cell_m) - start) * inv)
        dt = self.fixed(self.cell_m * abs(inv))
        limit = self.fixed(range_m)
        out: list[int] = []
        while t < limit:
            out.append(t)
            t += dt
        return out

    def cells_along(
        self, start: tuple[float, float], direction: tuple[float, float], range_m: float
    ) -> list[tuple[int, int]]:
        """(col, row) of every cell the segment passes through, in order, from the sorted crossings."""
        col = axis_index(start[0], self.origin[0], self.cell_m)
        row = axis_index(start[1], self.origin[1], self.cell_m)
        xs = self.crossings(start[0], direction[0], self.origin[0], col, range_m)
        ys = self.crossings(start[1], direction[1], self.origin[1], row, range_m)
        sx = (direction[0] > 0.0) - (direction[0] < 0.0)
        sy = (direction[1] > 0.0) - (direction[1] < 0.0)
        cells = [(col, row)]
        i = j = 0
        while i < len(xs) or j < len(ys):
            tx = xs[i] if i < len(xs) else math.inf
            ty = ys[j] if j < len(ys) else math.inf  # ints and an inf compare exactly
            if tx <= ty:
                col += sx
                i += 1
            if ty <= tx:
                row += sy
                j += 1
            cells.append((col, row))
        return cells

    def inside(self, col: int, row: int) -> bool:
        """Whether (col, row) is a grid cell."""
        return 0 <= col < self.cols and 0 <= row < self.rows

    def paint(
        self, grid: U8, start: tuple[float, float], direction: tuple[float, float], r: float, hit: bool
    ) -> None:
        """One reading: -decrement before the hit cell, +increment on it (when ``hit``)."""
        end = (start[0] + r * direction[0], start[1] + r * direction[1])
        hit_cell = (
            (axis_index(end[0], self.origin[0], self.cell_m), axis_index(end[1], self.origin[1], self.cell_m))
            if hit
            else None
        )
        top = self.p.certainty_max
        for col, row in self.cells_along(start, direction, r):
            if (col, row) == hit_cell:
                break
            if self.inside(col, row):
                grid[row, col] = max(min(int(grid[row, col]), top) - self.p.decrement, 0)
        if hit_cell is not None and self.inside(*hit_cell):
            col, row = hit_cell
            grid[row, col] = min(int(grid[row, col]) + self.p.increment, top)

    def update(
        self,
        grid: U8,
        pose: tuple[float, float, float],
        sonar_m: list[float],
        ir_m: list[float] | None = None,
    ) -> None:
        """The HIMM update of a scan, sonar first, then IR; ``grid`` (rows, cols) in place."""
        x, y, theta = pose
        st, ct = math.sin(theta), math.cos(theta)
        rings: list[tuple[Ring, list[float]]] = [(self.sonar, sonar_m)]
        if ir_m is not None:
            rings.append((self.ir, ir_m))
        for ring, ranges in rings:
            for i, r in enumerate(ranges):
                b = math.tau * i / ring.count
                sb, cb = math.sin(b), math.cos(b)
                d = (ct * cb - st * sb, st * cb + ct * sb)
                start = (x + self.ring_radius_m * d[0], y + self.ring_radius_m * d[1])
                self.paint(grid, start, d, r, r < ring.max_range_m)

    # --- histogram ------------------------------------------------------------------------

    def sector(self, dx: float, dy: float) -> int:
        """The sector whose boundary cross products name direction (dx, dy); 0 for (0, 0)."""
        if dx == 0.0 and dy == 0.0:
            return 0
        for k in range(self.p.sectors):
            (ax, ay), (bx, by) = self.bounds[k], self.bounds[k + 1]
            if ax * dy - ay * dx >= 0.0 and bx * dy - by * dx < 0.0:
                return k
        raise AssertionError(f"no sector for ({dx}, {dy})")

    def raw_histogram(self, grid: U8, pose: tuple[float, float, float]) -> list[float]:
        """h_k over the active window, cells row by row from the bottom, left to right."""
        x, y, _ = pose
        u = (x - self.origin[0]) / self.cell_m
        v = (y - self.origin[1]) / self.cell_m
        rc = axis_index(x, self.origin[0], self.cell_m)
        rr = axis_index(y, self.origin[1], self.cell_m)
        half = (self.p.window_cells - 1) // 2
        h = [0.0] * self.p.sectors
        for row in range(max(rr - half, 0), min(rr + half, self.rows - 1) + 1):
            dy = (row + 0.5) - v
            for col in range(max(rc - half, 0), min(rc + half, self.cols - 1) + 1):
                c = int(grid[row, col])
                if c == 0:
                    continue
                dx = (col + 0.5) - u
                fall = self.p.magnitude_a - self.b * math.sqrt(dx * dx + dy * dy)
                if fall > 0.0:
                    h[self.sector(dx, dy)] += float(c) * float(c) * fall
        return h

    def smooth(self, raw: list[float]) -> list[float]:
        """h'_k = sum over i = -(l-1)..l-1 of (l - |i|) h_(k+i) / (2l - 1), circular."""
        n, l_ = len(raw), self.p.smoothing_l
        out = []
        for k in range(n):
            s = 0.0
            for i in range(-(l_ - 1), l_):
                s += float(l_ - abs(i)) * raw[(k + i) % n]
            out.append(s / float(2 * l_ - 1))
        return out

    # --- steering -------------------------------------------------------------------------

    def valleys(self, h: list[float]) -> list[tuple[int, int]]:
        """Maximal circular runs of free sectors (h' < threshold), sorted by start."""
        n = len(h)
        free = [x < self.p.threshold for x in h]
        if all(free):
            return [(0, n - 1)]
        runs = []
        for s in range(n):
            if free[s] and not free[(s - 1) % n]:
                e = s
                while free[(e + 1) % n]:
                    e = (e + 1) % n
                runs.append((s, e))
        return sorted(runs)

    def steer(
        self, grid: U8, pose: tuple[float, float, float], target: tuple[float, float]
    ) -> tuple[Steer, list[float]]:
        """The steering decision and the smoothed histogram it used."""
        h = self.smooth(self.raw_histogram(grid, pose))
        n, alpha, s_max = self.p.sectors, self.alpha, self.p.s_max_sectors
        theta = wrap_pi(pose[2])
        k_c = self.sector(math.cos(theta), math.sin(theta))
        dx, dy = target[0] - pose[0], target[1] - pose[1]
        if dx == 0.0 and dy == 0.0:
            target_rad, k_t = theta, k_c
        else:
            target_rad, k_t = math.atan2(dy, dx), self.sector(dx, dy)
            if target_rad == -math.pi:
                target_rad = math.pi
        runs = self.valleys(h)

        def length(v: tuple[int, int]) -> int:
            return (v[1] - v[0]) % n + 1

        def heading_from(v: tuple[int, int], start_border: bool) -> float:
            s, e = v
            if length(v) <= s_max:
                return wrap_pi((s + length(v) / 2.0) * alpha)
            if start_border:
                return wrap_pi((s + 0.5 + s_max / 2.0) * alpha)
            return wrap_pi((e + 0.5 - s_max / 2.0) * alpha)

        def sector_of_heading(a: float) -> int:
            return self.sector(math.cos(a), math.sin(a))

        chosen: tuple[float, int, tuple[int, int]] | None
        if not runs:
            chosen = None
        elif runs == [(0, n - 1)]:
            chosen = (target_rad, k_t, (0, n - 1))
        else:
            holding = [v for v in runs if (k_t - v[0]) % n < length(v)]
            if holding:
                v = holding[0]
                ds, de = (k_t - v[0]) % n, (v[1] - k_t) % n
                if length(v) > s_max and ds >= s_max / 2.0 and de >= s_max / 2.0:
                    chosen = (target_rad, k_t, v)
                else:
                    a = heading_from(v, length(v) <= s_max or ds < de)
                    chosen = (a, sector_of_heading(a), v)
            else:
                candidates = []
                for v in runs:
                    for dist, start_border in (((v[0] - k_t) % n, True), ((k_t - v[1]) % n, False)):
                        a = heading_from(v, start_border)
                        candidates.append((dist, abs(wrap_pi(a - theta)), not start_border, a, v))
                _, _, _, a, v = min(candidates, key=lambda c: (c[0], c[1], c[2]))
                chosen = (a, sector_of_heading(a), v)
        ahead = h[k_c]
        if chosen is None:
            return Steer(theta, 0.0, False, k_t, k_c, None, ahead), h
        a, k_s, v = chosen
        p = self.p
        density = min(ahead, p.density_max) / p.density_max
        turn = min(abs(wrap_pi(a - theta)), p.turn_full_rad) / p.turn_full_rad
        speed = (1.0 - density) * (1.0 - turn) * (1.0 - p.speed_min_fraction) + p.speed_min_fraction
        return Steer(a, speed, True, k_t, k_s, v, ahead), h
