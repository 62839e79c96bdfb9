"""The experiment's results on disk: one SQLite row per finished run, committed as it arrives.

A run is keyed by (world seed, ratio, controller, parameter hash). Each row is committed in its
own transaction the moment its result reaches the parent process, so a sweep killed at any
moment (SIGKILL included) keeps every run it finished, and the primary key makes a run that is
somehow delivered twice count once. SQLite's write-ahead log keeps a committed transaction
through the death of the process.
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterable
from dataclasses import astuple, dataclass, fields
from pathlib import Path
from types import TracebackType

from fuzzynav._fuzzynav import ConfigError
from fuzzynav.run_result import BEHAVIORS, RunResult

__all__ = ["ResultsDb", "RunKey", "RunRow"]

RunKey = tuple[int, int, str, str]


@dataclass(frozen=True)
class RunRow:
    """One finished run of the sweep: its key, its metrics and its behavior counts.

    ``wall_s`` (the worker's time for the run) is the only field that is not a function of the
    key: it is kept for the performance report and left out of every comparison of results.
    """

    world_seed: int
    ratio_percent: int
    controller: str
    params_hash: str
    success: bool
    reason: str
    time_s: float
    path_length_m: float
    collisions: int
    final_error_m: float
    goal_distance_m: float
    n_pt: int
    n_rp: int
    n_lo: int
    n_oa: int
    n_move_to_goal: int
    n_follow_boundary: int
    n_go_to_leave_point: int
    wall_s: float

    @property
    def key(self) -> RunKey:
        """(world seed, ratio in percent, controller, parameter hash)."""
        return (self.world_seed, self.ratio_percent, self.controller, self.params_hash)

    @property
    def outcome(self) -> tuple[object, ...]:
        """Every field but ``wall_s``: what two sweeps with the same parameters agree on, bit for bit."""
        return astuple(self)[:-1]

    @classmethod
    def from_result(cls, key: RunKey, result: RunResult, wall_s: float) -> RunRow:
        """The row of ``result``, the run of ``key``."""
        counts = {
            c: int(result.behavior_counts.get(b, 0)) for c, b in zip(COUNT_COLUMNS, BEHAVIORS, strict=True)
        }
        world_seed, ratio_percent, controller, params_hash = key
        return cls(
            world_seed=world_seed,
            ratio_percent=ratio_percent,
            controller=controller,
            params_hash=params_hash,
            success=bool(result.success),
            reason=result.reason,
            time_s=float(result.time_s),
            path_length_m=float(result.path_length_m),
            collisions=int(result.collisions),
            final_error_m=float(result.final_error_m),
            goal_distance_m=float(result.goal_distance_m),
            wall_s=float(wall_s),
            **counts,
        )


#: The behavior-count columns, in ``BEHAVIORS`` order.
COUNT_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(RunRow) if f.name.startswith("n_"))

_COLUMNS = tuple(f.name for f in fields(RunRow))


def _schema() -> str:
    hints = {f.name: f.type for f in fields(RunRow)}
    names = {"int": "INTEGER", "bool": "INTEGER", "float": "REAL", "str": "TEXT"}
    columns = ",\n  ".join(f"{name} {names[str(hints[name])]} NOT NULL" for name in _COLUMNS)
    return (
        f"CREATE TABLE IF NOT EXISTS runs (\n  {columns},\n"
        "  PRIMARY KEY (world_seed, ratio_percent, controller, params_hash)\n) WITHOUT ROWID"
    )


class ResultsDb:
    """The runs table of one SQLite file, created if missing.

    Raises:
        ConfigError: the file cannot be opened or is not a fuzzynav results database.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, isolation_level=None)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.execute(_schema())
            found = [row[1] for row in self._db.execute("PRAGMA table_info(runs)")]
        except (OSError, sqlite3.Error) as error:
            raise ConfigError(
                f"db = {str(path)!r}: cannot open it as a results database ({error})"
            ) from error
        if tuple(found) != _COLUMNS:
            self._db.close()
            raise ConfigError(
                f"db = {str(path)!r}: its runs table has other columns ({', '.join(found)}); "
                "it was written by another version: use a new --db"
            )

    def __enter__(self) -> ResultsDb:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def close(self) -> None:
        """Closes the connection (every row is already committed)."""
        self._db.close()

    def done(self, params_hashes: Iterable[str]) -> set[RunKey]:
        """The keys of the runs already stored under any of ``params_hashes``."""
        hashes = sorted(set(params_hashes))
        marks = ",".join("?" * len(hashes))
        query = (
            "SELECT world_seed, ratio_percent, controller, params_hash FROM runs "
            f"WHERE params_hash IN ({marks})"
        )
        return {(int(s), int(r), str(c), str(h)) for s, r, c, h in self._db.execute(query, hashes)}

    def add(self, row: RunRow) -> bool:
        """Commits ``row``; False (and nothing written) when its key is already stored."""
        marks = ",".join("?" * len(_COLUMNS))
        cursor = self._db.execute(f"INSERT OR IGNORE INTO runs VALUES ({marks})", astuple(row))
        return cursor.rowcount == 1

    def rows(self, keys: Iterable[RunKey]) -> list[RunRow]:
        """The stored rows of ``keys``, in the order given (keys not stored are left out)."""
        wanted = list(keys)
        hashes = sorted({key[3] for key in wanted})
        query = f"SELECT {', '.join(_COLUMNS)} FROM runs WHERE params_hash IN ({','.join('?' * len(hashes))})"
        stored = {}
        for values in self._db.execute(query, hashes):
            fields_ = dict(zip(_COLUMNS, values, strict=True))
            fields_["success"] = bool(fields_["success"])
            row = RunRow(**fields_)
            stored[row.key] = row
        return [stored[key] for key in wanted if key in stored]

    def count(self) -> int:
        """How many runs the file holds, under any parameters."""
        return int(self._db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])
