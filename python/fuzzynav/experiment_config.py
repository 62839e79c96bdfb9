"""What one sweep of the experiment is, read from a TOML file and the command line.

Worlds, ratios, controllers, seed, where results go, and the parameters every run gets; the
command line's options override the file's.

A TOML file holds any of the top-level keys below and up to four tables::

    envs = 200
    ratios = [0, 60, 100, 140]        # percent of unknown per known obstacle
    controllers = ["fuzzy", "bug1", "bug2-left", "bug2-right"]
    seed = 0
    workers = 2
    scheduler = "tcp://10.0.0.5:8786"  # a Dask scheduler instead of the local pool
    db = "results.sqlite"
    out = "results"

    [generator]     # fuzzynav.scenarios.GeneratorParams fields
    known_obstacles = 24
    [run]           # every controller: time_limit_s, the simulator's noise (translation_noise, ...)
    time_limit_s = 1500
    [fuzzy]         # the fuzzy controller only: FuzzyParams / NavigationParams fields
    rulebase = "paper"
    [bug]           # the three Bugs only: BugParams / WallFollowingParams fields
    standoff_m = 0.2
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fuzzynav._fuzzynav import ConfigError, Simulator, World, __version__
from fuzzynav.bug import BUG_CONTROLLERS, bug_params
from fuzzynav.fuzzy import RULEBASES, load_rulebase, rulebase_path
from fuzzynav.fuzzy_controller import FuzzyParams, fuzzy_params
from fuzzynav.run import CONTROLLERS, MOTION_KEYS
from fuzzynav.scenarios import generator_params, params_dict

__all__ = ["DEFAULT_RATIOS_PERCENT", "ExperimentConfig", "load_config"]

#: The paper's ratios of unknown to known obstacles, in percent.
DEFAULT_RATIOS_PERCENT: tuple[int, ...] = (0, 60, 100, 140)

#: World i of a sweep with seed S has the seed S x WORLD_SEED_STRIDE + i.
WORLD_SEED_STRIDE = 1_000_000

_TABLES = ("generator", "run", "fuzzy", "bug")


@dataclass(frozen=True)
class ExperimentConfig:
    """One sweep: every (world, ratio, controller) combination.

    Attributes:
        envs: number of worlds.
        ratios_percent: unknown obstacles per known one, in percent (integers).
        controllers: names from ``fuzzynav.run.CONTROLLERS``.
        seed: the sweep's seed; world i has seed ``seed * 1_000_000 + i``, and each run's seed
            is its world's, the same for every controller and ratio.
        workers: local worker processes (None: all cores).
        scheduler: a Dask scheduler address (``tcp://host:port``) instead of the local pool.
        db: the SQLite file runs are committed to.
        out: the directory ``runs.csv``, ``tables.md`` and the figures are written to.
        generator: ``GeneratorParams`` fields.
        run: keyword parameters every controller's ``fuzzynav.run`` gets.
        fuzzy: keyword parameters the fuzzy controller's runs get.
        bug: keyword parameters the Bug runs get.
    """

    envs: int = 200
    ratios_percent: tuple[int, ...] = DEFAULT_RATIOS_PERCENT
    controllers: tuple[str, ...] = CONTROLLERS
    seed: int = 0
    workers: int | None = None
    scheduler: str | None = None
    db: Path = Path("results.sqlite")
    out: Path = Path("results")
    generator: Mapping[str, Any] = field(default_factory=dict)
    run: Mapping[str, Any] = field(default_factory=dict)
    fuzzy: Mapping[str, Any] = field(default_factory=dict)
    bug: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _check_int("envs", self.envs, 1, WORLD_SEED_STRIDE)
        _check_int("seed", self.seed, 0, (2**63 - 1) // WORLD_SEED_STRIDE - 1)
        if self.workers is not None:
            _check_int("workers", self.workers, 1, 1024)
        if not self.ratios_percent:
            raise ConfigError("ratios: expected at least one ratio")
        for r in self.ratios_percent:
            _check_int("ratios", r, 0, 10_000)
        if len(set(self.ratios_percent)) != len(self.ratios_percent):
            raise ConfigError(f"ratios = {list(self.ratios_percent)!r}: a ratio is repeated")
        if not self.controllers:
            raise ConfigError("controllers: expected at least one controller")
        for c in self.controllers:
            if c not in CONTROLLERS:
                raise ConfigError(f"controllers = {c!r}: expected one of {', '.join(CONTROLLERS)}")
        if len(set(self.controllers)) != len(self.controllers):
            raise ConfigError(f"controllers = {list(self.controllers)!r}: a controller is repeated")
        if self.scheduler is not None and not (isinstance(self.scheduler, str) and "://" in self.scheduler):
            raise ConfigError(f"scheduler = {self.scheduler!r}: expected an address like tcp://host:8786")
        object.__setattr__(self, "db", Path(self.db))
        object.__setattr__(self, "out", Path(self.out))
        for name in _TABLES:
            value = getattr(self, name)
            if not isinstance(value, Mapping):
                raise ConfigError(f"{name} = {value!r}: expected a table of parameters")
            object.__setattr__(self, name, dict(value))
        # Every parameter is checked now, not in a worker an hour into the sweep.
        generator_params(**self.generator)
        for controller in self.controllers:
            self.effective_params(controller)
        motion = {k: v for k, v in self.run.items() if k in MOTION_KEYS}
        try:
            Simulator(World(2.0, 2.0), (1.0, 1.0, 0.0), seed=0, **motion)
        except TypeError as error:
            raise ConfigError(f"run: {error}") from error

    @property
    def world_seeds(self) -> tuple[int, ...]:
        """The sweep's world seeds, in order."""
        return tuple(self.seed * WORLD_SEED_STRIDE + i for i in range(self.envs))

    def run_params(self, controller: str) -> dict[str, Any]:
        """The keyword parameters ``fuzzynav.run`` gets for ``controller``'s runs."""
        own = self.bug if controller in BUG_CONTROLLERS else self.fuzzy
        return {**self.run, **own}

    def effective_params(self, controller: str) -> dict[str, Any]:
        """Every parameter a ``controller`` run depends on, defaults filled in, as JSON values.

        Raises:
            ConfigError: a parameter the controller, the simulator or the generator does not have.
        """
        params = self.run_params(controller)
        motion = {k: params.pop(k) for k in MOTION_KEYS if k in params}
        make = bug_params if controller in BUG_CONTROLLERS else fuzzy_params
        try:
            built = make(**params)
        except TypeError as error:
            raise ConfigError(f"{controller}: {error}") from error
        effective: dict[str, Any] = {
            "fuzzynav": __version__,
            "controller": controller,
            "generator": params_dict(generator_params(**self.generator)),
            "motion": motion,
            "params": dataclasses.asdict(built),
        }
        if isinstance(built, FuzzyParams):
            # The rules themselves, not only the file's name: an edited file is a new sweep.
            load_rulebase(built.rulebase)
            rulebase = built.rulebase
            path = (
                rulebase_path(rulebase) if isinstance(rulebase, str) and rulebase in RULEBASES else rulebase
            )
            effective["rulebase_sha256"] = hashlib.sha256(Path(path).read_bytes()).hexdigest()
        return dict(_jsonable(effective))

    def params_hash(self, controller: str) -> str:
        """A short hash of ``effective_params(controller)``: runs are keyed by it in the database."""
        text = json.dumps(self.effective_params(controller), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def replace(self, **changes: Any) -> ExperimentConfig:
        """A copy with ``changes`` (``None`` values leave a field as it is)."""
        return dataclasses.replace(self, **{k: v for k, v in changes.items() if v is not None})


def load_config(path: str | os.PathLike[str]) -> ExperimentConfig:
    """The ``ExperimentConfig`` of a TOML file (see the module's docstring for its keys).

    Raises:
        ConfigError: the file is missing or not TOML, or a key is unknown or has a bad value.
    """
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except OSError as error:
        raise ConfigError(f"config = {str(path)!r}: cannot read it ({error.strerror})") from error
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"config = {str(path)!r}: not valid TOML ({error})") from error
    keys = {
        "envs": "envs",
        "ratios": "ratios_percent",
        "controllers": "controllers",
        "seed": "seed",
        "workers": "workers",
        "scheduler": "scheduler",
        "db": "db",
        "out": "out",
        **{t: t for t in _TABLES},
    }
    unknown = sorted(set(data) - set(keys))
    if unknown:
        raise ConfigError(f"{unknown[0]} = {data[unknown[0]]!r}: not a key of the experiment's config")
    values: dict[str, Any] = {keys[k]: v for k, v in data.items()}
    for name in ("ratios_percent", "controllers"):
        if name in values:
            if not isinstance(values[name], list):
                raise ConfigError(f"{name.split('_')[0]} = {values[name]!r}: expected a list")
            values[name] = tuple(values[name])
    base = Path(path).parent
    for name in ("db", "out"):
        if name in values:
            if not isinstance(values[name], str):
                raise ConfigError(f"{name} = {values[name]!r}: expected a path")
            values[name] = base / values[name]
    return ExperimentConfig(**values)


def _check_int(name: str, value: object, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ConfigError(f"{name} = {value!r}: expected an integer in [{low}, {high}]")


def _jsonable(value: Any) -> Any:
    """``value`` with paths as strings, tuples as lists and floats checked finite or inf."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value
