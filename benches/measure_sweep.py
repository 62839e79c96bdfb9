"""Wall time and peak memory of a ``fuzzynav reproduce`` sweep, measured from outside.

    python benches/measure_sweep.py                      # the full default sweep, fresh database
    python benches/measure_sweep.py -- --quick           # anything after -- goes to reproduce
    python benches/measure_sweep.py -- --out results     # keep the tables (a fresh --db unless given)

Starts the sweep in its own session with a fresh database and output directory, samples every
process of the session (the parent, the forkserver and its workers) from /proc every 0.1 s and
prints the wall time, runs/s and the peak of the summed resident memory (and of the largest
single process), then each controller's share of the workers' CPU time from ``sweep.json``.
Linux only.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def session_rss_kib(sid: int) -> tuple[int, int]:
    """(sum, max) of VmRSS over the processes of session ``sid``, KiB."""
    total = largest = 0
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = Path(entry.path, "stat").read_text()
            fields = stat[stat.rindex(")") + 2 :].split()
            if int(fields[3]) != sid:  # field 6 of stat, the session id
                continue
            for line in Path(entry.path, "status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    kib = int(line.split()[1])
                    total += kib
                    largest = max(largest, kib)
        except (OSError, ValueError, IndexError):
            continue
    return total, largest


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("extra", nargs="*", help="options for fuzzynav reproduce")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        command = [
            sys.executable,
            "-m",
            "fuzzynav",
            "reproduce",
            "--db",
            f"{tmp}/r.sqlite",
            "--out",
            f"{tmp}/out",
        ]
        command += ["--no-progress", *args.extra]
        print(" ".join(command[2:]), flush=True)
        start = time.perf_counter()
        process = subprocess.Popen(command, start_new_session=True)
        peak_sum = peak_one = 0
        while process.poll() is None:
            total, largest = session_rss_kib(process.pid)
            peak_sum, peak_one = max(peak_sum, total), max(peak_one, largest)
            time.sleep(0.1)
        wall_s = time.perf_counter() - start
        if process.returncode != 0:
            raise SystemExit(f"reproduce exited with {process.returncode}")
        out = args.extra[args.extra.index("--out") + 1] if "--out" in args.extra else f"{tmp}/out"
        with open(Path(out) / "runs.csv") as f:
            runs = sum(1 for _ in f) - 1
        cost = json.loads((Path(out) / "sweep.json").read_text())["per_controller"]
    rate = runs / wall_s
    print(f"runs {runs}, wall {wall_s:.1f} s, {rate:.1f} runs/s (process start and output files included)")
    print(
        f"peak resident memory: {peak_sum / 1024:.0f} MiB summed over the session's processes, "
        f"{peak_one / 1024:.0f} MiB the largest one"
    )
    columns = ["controller", "CPU s", "simulated s per run", "µs per 0.25 s cycle", "LO calls", "RP calls"]
    print("| " + " | ".join([*columns, "timeouts (CPU s)"]) + " |")
    print("|---|---|---|---|---|---|---|")
    for name, c in sorted(cost.items(), key=lambda item: -item[1]["cpu_s"]):
        cells = [name, f"{c['cpu_s']:.0f}", f"{c['simulated_s_per_run']:.0f}", f"{c['us_per_cycle']:.0f}"]
        print(
            "| "
            + " | ".join(
                [
                    *cells,
                    str(c["lo_calls"]),
                    str(c["rp_calls"]),
                    f"{c['timeout_runs']} ({c['timeout_cpu_s']:.0f})",
                ]
            )
            + " |"
        )


if __name__ == "__main__":
    main()
