"""Calibrates the experiment's generator: Bug2(L)'s mean time to goal at 0 % unknown obstacles
for arena sizes and known-obstacle counts K (SPEC §11 asks for 200-260 s, the paper's 227 s).

    python benches/calibrate_generator.py                       # the shipped defaults
    python benches/calibrate_generator.py --arena 24x18 --arena 30x20 --known 10 --known 14

Prints one row per (arena, K): runs, successes, mean time over successes with its 95 %
bootstrap interval, mean path length and seconds of wall time per run.
"""

from __future__ import annotations

import argparse
import ast
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from fuzzynav import run
from fuzzynav.scenarios import GeneratorParams, generate
from fuzzynav.statistics import bootstrap_mean_ci


def one(args: tuple[int, float, float, int, str, dict[str, object]]) -> tuple[bool, float, float, float, str]:
    seed, w, h, k, controller, extra = args
    scenario = generate(seed, 0.0, width_m=w, height_m=h, known_obstacles=k, **extra)
    t0 = time.perf_counter()
    result = run(scenario, controller, seed)
    return result.success, result.time_s, result.path_length_m, time.perf_counter() - t0, result.reason


def main() -> None:
    defaults = GeneratorParams()
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--arena", action="append", help="WxH in metres (repeatable)")
    parser.add_argument("--known", action="append", type=int, help="K (repeatable)")
    parser.add_argument("--envs", type=int, default=40)
    parser.add_argument("--controller", default="bug2-left")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--param", action="append", default=[], help="a generator parameter, key=python-literal"
    )
    a = parser.parse_args()
    extra = {k: ast.literal_eval(v) for k, v in (p.split("=", 1) for p in a.param)}
    arenas = [
        tuple(float(v) for v in s.split("x")) for s in a.arena or [f"{defaults.width_m}x{defaults.height_m}"]
    ]
    print(f"{a.controller} at 0 %, {a.envs} worlds each (seeds 0..{a.envs - 1}) {extra or ''}")
    print("| arena | K | runs | successes | mean time s (95 % CI) | mean path m | wall s/run | reasons |")
    print("|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(a.workers) as pool:
        for w, h in arenas:
            for k in a.known or [defaults.known_obstacles]:
                rows = list(pool.map(one, [(s, w, h, k, a.controller, extra) for s in range(a.envs)]))
                ok = np.array([r[0] for r in rows])
                times = np.array([r[1] for r in rows])[ok]
                paths = np.array([r[2] for r in rows])[ok]
                lo, hi = bootstrap_mean_ci(times, seed=0)
                reasons = sorted({r[4] for r in rows if not r[0]})
                wall_s = np.mean([r[3] for r in rows])
                cells = [f"{w:g} x {h:g}", k, len(rows), ok.sum(), f"{times.mean():.0f} ({lo:.0f}-{hi:.0f})"]
                cells += [f"{paths.mean():.1f}", f"{wall_s:.3f}", ", ".join(reasons) or "-"]
                print("| " + " | ".join(str(c) for c in cells) + " |", flush=True)


if __name__ == "__main__":
    main()
