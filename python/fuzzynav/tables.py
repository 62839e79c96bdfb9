"""Tables I and II of the paper from a sweep's rows, and the "fidelity" block.

The tables carry bootstrap intervals and the paper's figures beside ours; the fidelity block
says where our results keep the paper's structure.

Table I is the mean time to goal over the successful runs of each controller at each ratio;
Table II the failure rate. Every mean has a 95 % BCa bootstrap interval
(``fuzzynav.statistics``), its resampling seeded by the sweep's seed and the cell.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from rich.table import Table

from fuzzynav.results_db import RunRow
from fuzzynav.statistics import bootstrap_mean_ci

__all__ = [
    "CONTROLLER_LABELS",
    "PAPER_FAILURE_PERCENT",
    "PAPER_TIME_S",
    "Cell",
    "Summary",
    "fidelity",
    "rich_tables",
    "summarize",
    "tables_markdown",
]

#: A table of the paper's: a figure by controller and ratio in percent.
PaperTable = Mapping[str, Mapping[int, float]]

#: The paper's Table I (mean time to goal, s) by controller and ratio in percent. Its fuzzy row
#: is lost in the OCR; the text says the fuzzy controller is "about 25 % to three times" better.
PAPER_TIME_S: PaperTable = {
    "bug1": {0: 512.0, 60: 553.0, 100: 602.0, 140: 650.0},
    "bug2-right": {0: 277.0, 60: 327.0, 100: 361.0, 140: 363.0},
    "bug2-left": {0: 227.0, 60: 262.0, 100: 305.0, 140: 297.0},
}

#: The paper's Table II (the fuzzy controller's failure rate, %) by ratio in percent.
PAPER_FAILURE_PERCENT: PaperTable = {"fuzzy": {0: 0.0, 60: 1.8, 100: 1.7, 140: 7.9}}

#: How the tables name the controllers.
CONTROLLER_LABELS: Mapping[str, str] = {
    "fuzzy": "fuzzy",
    "bug1": "Bug1",
    "bug2-left": "Bug2(L)",
    "bug2-right": "Bug2(R)",
}


@dataclass(frozen=True)
class Cell:
    """One controller at one ratio.

    Attributes:
        runs: runs in the cell.
        successes: runs that reached the goal.
        mean_time_s: mean time to goal over the successes (nan when none).
        time_ci_s: its 95 % bootstrap interval (nan, nan with fewer than two successes).
        failure_percent: failed runs, percent.
        failure_ci_percent: its 95 % bootstrap interval.
        collisions: mean collisions per run.
        mean_path_m: mean path length over the successes.
    """

    runs: int
    successes: int
    mean_time_s: float
    time_ci_s: tuple[float, float]
    failure_percent: float
    failure_ci_percent: tuple[float, float]
    collisions: float
    mean_path_m: float


@dataclass(frozen=True)
class Summary:
    """Every cell of a sweep, by controller then ratio."""

    controllers: tuple[str, ...]
    ratios_percent: tuple[int, ...]
    cells: Mapping[str, Mapping[int, Cell]]

    def cell(self, controller: str, ratio: int) -> Cell:
        """The cell of ``controller`` at ``ratio`` percent."""
        return self.cells[controller][ratio]


def summarize(
    rows: Sequence[RunRow], controllers: Sequence[str], ratios_percent: Sequence[int], *, seed: int
) -> Summary:
    """The cells of Tables I and II from ``rows``; ``seed`` seeds the bootstrap."""
    cells: dict[str, dict[int, Cell]] = {}
    for ci, controller in enumerate(controllers):
        cells[controller] = {}
        for ri, ratio in enumerate(ratios_percent):
            mine = [r for r in rows if r.controller == controller and r.ratio_percent == ratio]
            ok = [r for r in mine if r.success]
            times = [r.time_s for r in ok]
            failed = [0.0 if r.success else 100.0 for r in mine]
            cell_seed = (seed * 1009 + ci) * 1009 + ri
            cells[controller][ratio] = Cell(
                runs=len(mine),
                successes=len(ok),
                mean_time_s=_mean(times),
                time_ci_s=bootstrap_mean_ci(times, seed=cell_seed),
                failure_percent=_mean(failed),
                failure_ci_percent=bootstrap_mean_ci(failed, seed=cell_seed + 1),
                collisions=_mean([float(r.collisions) for r in mine]),
                mean_path_m=_mean([r.path_length_m for r in ok]),
            )
    return Summary(tuple(controllers), tuple(ratios_percent), cells)


def _mean(values: Sequence[float]) -> float:
    return math.fsum(values) / len(values) if values else math.nan


def _num(value: float, digits: int = 0) -> str:
    return "—" if math.isnan(value) else f"{value:,.{digits}f}"


def _ci(interval: tuple[float, float], digits: int = 0) -> str:
    lo, hi = interval
    return "—" if math.isnan(lo) else f"{lo:,.{digits}f} to {hi:,.{digits}f}"


def _paper(table: PaperTable, controller: str, ratio: int, digits: int = 0) -> str:
    value = table.get(controller, {}).get(ratio)
    return "—" if value is None else f"{value:,.{digits}f}"


def _ratio_table(
    summary: Summary,
    ours: str,
    ours_text: Callable[[Cell], str],
    ci: Callable[[Cell], str],
    paper: PaperTable,
    paper_digits: int,
) -> tuple[list[str], list[list[str]]]:
    """A table of three columns per ratio (ours, its 95 % CI, the paper's), a row per controller."""
    header = ["controller"]
    for ratio in summary.ratios_percent:
        header += [f"{ratio} % {ours}", f"{ratio} % 95 % CI", f"{ratio} % paper"]
    body = []
    for controller in summary.controllers:
        line = [CONTROLLER_LABELS[controller]]
        for ratio in summary.ratios_percent:
            c = summary.cell(controller, ratio)
            line += [ours_text(c), ci(c), _paper(paper, controller, ratio, paper_digits)]
        body.append(line)
    return header, body


def table_i_rows(summary: Summary) -> tuple[list[str], list[list[str]]]:
    """Table I as a header and rows of text: per ratio, ours (n), 95 % CI and the paper's."""
    return _ratio_table(
        summary,
        "mean s (n)",
        lambda c: f"{_num(c.mean_time_s)} ({c.successes})",
        lambda c: _ci(c.time_ci_s),
        PAPER_TIME_S,
        0,
    )


def table_ii_rows(summary: Summary) -> tuple[list[str], list[list[str]]]:
    """Table II as a header and rows of text: per ratio, our failure rate, 95 % CI, the paper's."""
    return _ratio_table(
        summary,
        "failed",
        lambda c: f"{_num(c.failure_percent, 1)} % of {c.runs}",
        lambda c: _ci(c.failure_ci_percent, 1),
        PAPER_FAILURE_PERCENT,
        1,
    )


def fidelity(summary: Summary) -> list[str]:
    """Statements of where the sweep keeps the paper's structure and where it does not.

    Each is computed from the cells: the Bugs' order (Bug1 slowest, then Bug2(R), then Bug2(L)),
    Bug times growing with the ratio, the fuzzy controller "25 % to three times" faster than the
    Bugs, and its failure rate low (the paper: at most 7.9 %) and growing with the ratio.
    """
    out: list[str] = []
    ratios = summary.ratios_percent
    have = set(summary.controllers)

    def mean(controller: str, ratio: int) -> float:
        return summary.cell(controller, ratio).mean_time_s

    bugs = [b for b in ("bug1", "bug2-right", "bug2-left") if b in have]
    if len(bugs) >= 2:
        kept = [r for r in ratios if all(mean(a, r) > mean(b, r) for a, b in itertools.pairwise(bugs))]
        order = " > ".join(CONTROLLER_LABELS[b] for b in bugs)
        out.append(
            _verdict(
                len(kept) == len(ratios),
                f"the paper's order of Bug times, {order}, holds at {_pct(kept, ratios)}",
            )
        )
    for b in bugs:
        times = [mean(b, r) for r in ratios]
        if len(ratios) >= 2 and not any(math.isnan(t) for t in times):
            grows = times[-1] > times[0]
            out.append(
                _verdict(
                    grows,
                    f"{CONTROLLER_LABELS[b]}'s time {'grows' if grows else 'does not grow'} from "
                    f"{ratios[0]} % to {ratios[-1]} % ({times[0]:.0f} s to {times[-1]:.0f} s; "
                    "the paper's grows)",
                )
            )
    if "fuzzy" in have and bugs:
        factors = [mean(b, r) / mean("fuzzy", r) for b in bugs for r in ratios]
        factors = [f for f in factors if not math.isnan(f)]
        if factors:
            lo, hi = min(factors), max(factors)
            out.append(
                _verdict(
                    lo > 1.0,
                    f"the fuzzy controller is {'faster' if lo > 1.0 else 'not faster'} than every Bug at "
                    "every ratio, as in the paper",
                )
            )
            out.append(
                _verdict(
                    lo > 1.0 and hi <= 3.5,
                    f"the Bugs take {lo:.2f}x to {hi:.2f}x the fuzzy controller's mean time "
                    "(the paper: the fuzzy controller is about 1.25x to 3x faster)",
                )
            )
        failures = [summary.cell("fuzzy", r).failure_percent for r in ratios]
        worst = max(failures)
        out.append(
            _verdict(
                worst <= 10.0,
                f"the fuzzy controller fails in {', '.join(f'{f:.1f} %' for f in failures)} of runs "
                f"at {', '.join(f'{r} %' for r in ratios)} (the paper: 0 %, 1.8 %, 1.7 %, 7.9 %)",
            )
        )
        if len(ratios) >= 2:
            out.append(
                _verdict(
                    failures[-1] > failures[0],
                    f"its failure rate is {'higher' if failures[-1] > failures[0] else 'not higher'} at "
                    f"{ratios[-1]} % than at {ratios[0]} % (the paper's is higher)",
                )
            )
    return out


def _pct(kept: Sequence[int], ratios: Sequence[int]) -> str:
    if not kept:
        return "no ratio"
    return f"{len(kept)} of {len(ratios)} ratios ({', '.join(f'{r} %' for r in kept)})"


def _verdict(agrees: bool, text: str) -> str:
    return f"{'agrees' if agrees else 'differs'}: {text}"


def _markdown_table(header: list[str], body: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in body]
    return "\n".join(lines)


def failure_reason_rows(rows: Sequence[RunRow]) -> tuple[list[str], list[list[str]]]:
    """How the failed runs ended, per controller over every ratio."""
    controllers = list(dict.fromkeys(r.controller for r in rows))
    reasons = sorted({r.reason for r in rows if not r.success})
    header = ["controller", "runs", *reasons]
    body = []
    for controller in controllers:
        mine = [r for r in rows if r.controller == controller]
        body.append(
            [CONTROLLER_LABELS.get(controller, controller), str(len(mine))]
            + [str(sum(r.reason == reason for r in mine)) for reason in reasons]
        )
    return header, body


def tables_markdown(summary: Summary, rows: Sequence[RunRow], *, title: str) -> str:
    """Tables I and II, the failures by reason and the fidelity block as one Markdown document."""
    parts = [
        f"# {title}",
        "## Table I: mean time to goal over successful runs (s)",
        "n is the number of successful runs; the interval is a 95 % BCa bootstrap of the mean. "
        "The paper's fuzzy row is lost; its text says the fuzzy controller is about 25 % to three "
        "times faster.",
        _markdown_table(*table_i_rows(summary)),
        "## Table II: failure rate",
        "A run fails when the robot's true position does not come within 0.3 m of the goal: it runs out "
        "of time, a Bug gives its unreachable verdict, or the robot stops where its drifted odometry puts "
        "the goal. The paper gives only the fuzzy controller's rates.",
        _markdown_table(*table_ii_rows(summary)),
        "### Failures by reason, all ratios",
        _markdown_table(*failure_reason_rows(rows)),
        "## Fidelity",
        "\n".join(f"- {line}" for line in fidelity(summary)),
    ]
    return "\n\n".join(parts) + "\n"


def rich_tables(summary: Summary) -> list[Table]:
    """Tables I and II as rich tables for the terminal.

    A column per ratio; each cell holds ours, its 95 % interval, and the paper's figure below.
    """
    out = []
    for title, (_header, body) in (
        ("Table I: mean time to goal over successful runs, s (n successes)", table_i_rows(summary)),
        ("Table II: failure rate", table_ii_rows(summary)),
    ):
        table = Table(title=title, show_lines=True)
        table.add_column("controller", style="bold")
        for ratio in summary.ratios_percent:
            table.add_column(f"{ratio} %", justify="right")
        for row in body:
            cells = [row[0]]
            for k in range(len(summary.ratios_percent)):
                ours, ci, paper = row[1 + 3 * k : 4 + 3 * k]
                cells.append(f"[bold]{ours}[/]\n{ci}\n[dim]paper {paper}[/]")
            table.add_row(*cells)
        out.append(table)
    return out
