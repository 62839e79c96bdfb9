"""Behavior LO's cost on the experiment's own inputs: record, then replay and time.

``record`` runs the fuzzy controller on the first worlds of the default sweep (every ratio) with
its localizer wrapped, and saves each call's inputs (the known grid, the belief, the scan) and
its ``Localization`` to an ``.npz`` file. ``replay`` rebuilds the localizers, calls
``Localizer.localize`` on every recorded input and checks each result against the recorded one,
bit for bit (pose, found, cluster size, quality, candidates, hits, margin, reason), before it
times anything; then it prints the time per call, best and worst over ``--repeats`` passes.

Record with one build and replay with another to check that a change keeps LO's results::

    python benches/bench_localize.py record --worlds 5 --out /tmp/lo/calls.npz
    python benches/bench_localize.py replay /tmp/lo/calls.npz --repeats 5

``export`` writes the same calls and results as plain text for the Rust replay, which checks
and times them without Python (and runs under callgrind)::

    python benches/bench_localize.py export /tmp/lo/calls.npz --out /tmp/lo/calls.txt
    cargo bench -p fuzzynav-core --bench localize_replay -- /tmp/lo/calls.txt 5
"""

from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"

import argparse
import gc
import math
import time
from pathlib import Path
from typing import Any

import fuzzynav
import fuzzynav.fuzzy_controller as fuzzy_controller
import numpy as np
from bench_support import DisagreementError
from fuzzynav import GridMap, Localization, Localizer
from fuzzynav.experiment import run_task, tasks_of
from fuzzynav.experiment_config import ExperimentConfig
from fuzzynav.scenario import Scenario


def _outcome(result: Localization) -> tuple[Any, ...]:
    """The fields a result is compared by (floats as their bit patterns)."""
    bits = np.array([*result.pose, result.quality, result.margin], dtype=np.float64).view(np.uint64)
    return (*bits.tolist(), result.found, result.cluster_size, result.candidates, result.hits, result.reason)


def _object_array(items: list[Any]) -> Any:
    """A 1-D object array of ``items`` (numpy would stack equal-shaped ones)."""
    out = np.empty(len(items), dtype=object)
    for i, item in enumerate(items):
        out[i] = item
    return out


def record(worlds: int, out: Path) -> None:
    """Runs the fuzzy controller on the first ``worlds`` worlds, saving every LO call."""
    grids: list[GridMap] = []
    calls: list[tuple[int, Any, Any, Any, Localization]] = []

    class Recording:
        def __init__(self, grid: GridMap, robot: fuzzynav.Nomad200) -> None:
            self.inner = Localizer(grid, robot=robot)
            self.index = len(grids)
            grids.append(grid)

        def localize(self, believed: Any, sonar_m: Any, ir_m: Any) -> Localization:
            result = self.inner.localize(believed, sonar_m, ir_m)
            calls.append((self.index, tuple(believed), np.array(sonar_m), np.array(ir_m), result))
            return result

    def wrapped(scenario: Scenario, robot: fuzzynav.Nomad200) -> Any:
        return Recording(scenario.known_grid, robot)

    fuzzy_controller._localizer = wrapped
    config = ExperimentConfig(envs=worlds, controllers=("fuzzy",))
    for task in tasks_of(config):
        run_task(task)
    outcomes = [_outcome(c[4]) for c in calls]
    np.savez_compressed(
        out,
        grid_occupancy=_object_array([g.occupancy for g in grids]),
        grid_cell_m=np.array([g.cell_m for g in grids]),
        grid_origin=np.array([g.origin for g in grids]),
        call_grid=np.array([c[0] for c in calls], dtype=np.int64),
        call_believed=np.array([c[1] for c in calls], dtype=np.float64),
        call_sonar=np.array([c[2] for c in calls], dtype=np.float64),
        call_ir=np.array([c[3] for c in calls], dtype=np.float64),
        outcome=_object_array(outcomes),
    )
    print(f"{len(calls)} LO calls on {len(grids)} grids from {worlds} worlds -> {out}")


def _load(path: Path) -> tuple[list[Localizer], dict[str, Any]]:
    data = dict(np.load(path, allow_pickle=True))
    localizers = [Localizer(grid) for grid in _grids(data)]
    return localizers, data


def _grids(data: dict[str, Any]) -> list[GridMap]:
    grids = zip(data["grid_occupancy"], data["grid_cell_m"], data["grid_origin"], strict=True)
    return [
        GridMap(np.ascontiguousarray(occ, dtype=np.int8), float(cell), tuple(origin))
        for occ, cell, origin in grids
    ]


def _inputs(data: dict[str, Any]) -> Any:
    return zip(data["call_grid"], data["call_believed"], data["call_sonar"], data["call_ir"], strict=True)


def replay(path: Path, repeats: int) -> None:
    """Checks every recorded call, then times all of them ``repeats`` times."""
    localizers, data = _load(path)
    inputs = list(_inputs(data))
    found = 0
    for n, ((g, believed, sonar, ir), want) in enumerate(zip(inputs, data["outcome"], strict=True)):
        got = _outcome(localizers[g].localize(believed, sonar, ir))
        if got != tuple(want):
            raise DisagreementError(f"call {n}: recorded {tuple(want)}, replayed {got}")
        found += bool(got[5])
    print(f"{len(inputs)} calls ({found} found) replay bit-identical to the recording")
    passes: list[float] = []
    per_call = np.full(len(inputs), np.inf)
    for _ in range(repeats):
        gc.collect()
        gc.disable()
        start = time.perf_counter()
        for n, (g, believed, sonar, ir) in enumerate(inputs):
            t0 = time.perf_counter()
            localizers[g].localize(believed, sonar, ir)
            per_call[n] = min(per_call[n], time.perf_counter() - t0)
        passes.append(time.perf_counter() - start)
        gc.enable()
    ms = [1e3 * p / len(inputs) for p in passes]
    print(
        f"ms per call over {repeats} passes: best {min(ms):.3f}, worst {max(ms):.3f}; "
        f"per call (best of passes) median {1e3 * float(np.median(per_call)):.3f}, "
        f"p95 {1e3 * float(np.quantile(per_call, 0.95)):.3f}, max {1e3 * float(per_call.max()):.3f}"
    )


def export(path: Path, out: Path) -> None:
    """The recorded calls as text: per grid a header and its occupancy rows, then the calls."""
    _, data = _load(path)
    lines = []
    for grid in _grids(data):
        (rows, cols), (ox, oy) = grid.shape, grid.origin
        lines.append(f"grid {rows} {cols} {grid.cell_m!r} {ox!r} {oy!r}")
        lines.extend(" ".join(str(int(v)) for v in row) for row in grid.occupancy)
    for (g, believed, sonar, ir), outcome in zip(_inputs(data), data["outcome"], strict=True):
        values = [*believed, *sonar, *ir]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"a recorded input is not finite: {values}")
        floats = np.array(outcome[:5], dtype=np.uint64).view(np.float64)
        want = [*(repr(float(v)) for v in floats), *(str(int(v)) for v in outcome[5:9])]
        lines.append(f"call {int(g)} {len(sonar)} {len(ir)} " + " ".join(repr(float(v)) for v in values))
        lines.append("want " + " ".join(want))
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"{len(data['call_grid'])} calls -> {out}")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="run fuzzy runs and save every LO call")
    rec.add_argument("--worlds", type=int, default=5)
    rec.add_argument("--out", type=Path, required=True)
    rep = sub.add_parser("replay", help="check and time the recorded calls")
    rep.add_argument("calls", type=Path)
    rep.add_argument("--repeats", type=int, default=5)
    exp = sub.add_parser("export", help="write the recorded calls as text for the Rust bench")
    exp.add_argument("calls", type=Path)
    exp.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    if args.command == "record":
        record(args.worlds, args.out)
    elif args.command == "replay":
        replay(args.calls, args.repeats)
    else:
        export(args.calls, args.out)


if __name__ == "__main__":
    main()
