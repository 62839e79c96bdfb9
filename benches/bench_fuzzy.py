"""Side-by-side benchmark of fuzzynav's fuzzy engine against pyfuzzylite, simpful and scikit-fuzzy.

What is measured, in one run: the cost of one behavior decision of the peer-check controller
(``shared/reference/fuzzy/peer-check.fll``: 5 inputs on [0, 1], 5 terms each, 7 two-antecedent
rules, singleton outputs PT, OA, RP, LO) from Python, one row at a time and in a batch of
100,000 seeded random rows (``numpy.random.default_rng(SEED).random((rows, 5))``). The decision
is the shared selection rule of ``shared/reference/fuzzy/README.md``: argmax over {PT: max(0.5,
PT strength), OA, RP, LO}, ties to the first of PT, OA, RP, LO.

How each library takes the decision (the fairest reading of each, after
``shared/background/fuzzy-libraries.md`` section 2):

* fuzzynav, native: ``peer-check.fll`` with ``rule: if PA is any then BH is PT with 0.5``
  appended to the rule block (PT is the first output term), so ``engine.evaluate(x).decision``
  (highest-activated term, ties to the earliest term) is the selection. Timed with ``x`` a dict
  and a tuple. Also timed as the peers are: the plain 7-rule engine, ``evaluate(x).term_degrees``
  read, and read plus the shared selection in Python. Batch: ``evaluate_batch(X).decisions``,
  and ``evaluate_batch(X).term_degrees`` of the 7-rule engine plus a numpy selection.
* pyfuzzylite (the same FLL: Takagi-Sugeno, ``Constant`` terms, ``WeightedAverage`` computed by
  ``process()`` and unused): single point both natively (the any-rule inserted FIRST in the
  rule block, ``Aggregated.highest_activated_term()``, which keeps the first of equal degrees;
  the background doc reports it agrees 28/28) and as the peers do (set the 5 ``InputVariable``
  values, ``process()``, one ``grouped_terms()``, the 4 degrees, shared selection). Its batch
  path is vectorised (``engine.input_values = X``); ``highest_activated_term`` raises on
  vectors, so the batch uses the 7-rule degrees plus the numpy selection (timed).
* simpful: Sugeno crisp singletons, ``set_variable`` x 5, ``get_firing_strengths()``, the
  per-term max over each term's rules and the shared selection in Python. Its batch API
  (``get_firing_strengths(input_values=...)``) is a Python loop over rows, so it is timed on
  the first ``simpful_rows`` rows and scaled to rows/s; its decisions are still checked on all
  rows (untimed).
* scikit-fuzzy: Mamdani on 101-point universes (every breakpoint is on the 0.01 grid, so the
  sampled MFs are exact up to rounding), narrow output triangles (half width 0.05) at the
  singletons, ``som`` defuzzification (computed, unused for the single point). Single point:
  the 7-rule system without PT, ``sim.input[...]`` x 5, ``compute()``, the OA/RP/LO strengths
  from ``Term.membership_value[sim]``, shared selection. Its array mode clears the per-term
  strengths and crashes on an output term no rule uses (scikit-fuzzy#313), so the batch
  system adds the PT default as an 8th rule (an all-ones term on PA, consequent ``PT % 0.5``)
  and maps the SOM crisp value to the nearest singleton: SOM's smallest-x tie rule is the
  PT, OA, RP, LO order, so the decision is exact. The scalar simulation keeps its default
  result cache (with ``cache=False`` it clears the term strengths at the end of ``compute()``),
  so it is ``reset()`` before every timed round and every round's inputs are distinct: no
  result is ever answered from the cache. Array mode turns the cache off itself.

Before anything is timed every library is cross-checked: on the 28 inputs of
``peer-check-expected.json``, the per-term strengths within 1e-12 of the expected values
(1e-9 for scikit-fuzzy, whose sampled universes give ~6e-16) and fuzzynav's rule strengths
within 1e-12, and every decision path, single and batch, must give the expected decision. Then
each batch path runs over all batch rows (that call is the warm-up) and each single path over
the first ``check_rows`` rows, and their decisions are compared with fuzzynav's batch
decisions. A mismatch is tolerated only as a near-tie (the two behaviors' degrees within 1e-9,
reported); any other disagreement prints it and exits 1.

Timing: ``time.perf_counter_ns`` around blocks of back-to-back calls, each block about 1 ms
(at most 1000 calls: 1000 for fuzzynav, a few or one for the peers, sized from a warm-up run),
per-call time = block time / calls, so the p99 is over block means. Inputs are distinct per
call: rows of a 4,096-row pool (the first batch rows, converted to each path's input form
before timing), each round starting where the last stopped. ``rounds`` interleaved rounds;
each reports the median and p99 over its blocks, the tables the median over rounds. Batch:
each round times each library's batch call once (more calls for fast ones, about 0.25 s per
round), best call reported with the worst in brackets. Garbage collector off while timing;
numpy and friends on one thread. Ratios are the peer's time over fuzzynav's. The issue's
targets (<= 1 µs per single decision including the call; >= 20 M rows/s batch on one core) are
reported as PASS or MISS, never asserted.

A peer that is not installed is reported and its rows are skipped. The peers are the
``bench`` extra (simpful, scikit-fuzzy and the scipy, networkx, packaging that scikit-fuzzy's
wheel does not declare) plus ``pip install --no-deps pyfuzzylite==8.0.6``: pyfuzzylite 8.0.6,
the newest, declares ``numpy<2``, which conflicts with fuzzynav's numpy pin (a plain install
downgrades numpy to 1.26), yet it runs and cross-checks exactly on numpy 2.4.

Run from the repository root (with fuzzynav installed)::

    python benches/bench_fuzzy.py           # full run, about 1.5 minutes on 2 cores
    python benches/bench_fuzzy.py --quick   # smoke run: 10,000 rows, short rounds

It prints the tables and writes the figures to ``benches/results/fuzzy.json``.
"""

from __future__ import annotations

import os

# Single-threaded numpy: set before numpy (and its BLAS) is imported.
os.environ["OMP_NUM_THREADS"] = "1"
os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["MKL_NUM_THREADS"] = "1"
os.environ["NUMEXPR_NUM_THREADS"] = "1"
os.environ["VECLIB_MAXIMUM_THREADS"] = "1"
os.environ["RAYON_NUM_THREADS"] = "1"

import argparse
import contextlib
import gc
import io
import json
import math
import statistics
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from bench_support import DisagreementError, load_average, machine, verdict, write_json
from fuzzynav.fuzzy import Engine
from numpy.typing import NDArray
from rich.console import Console
from rich.table import Table

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
Row = tuple[float, ...]
Block = Callable[[list[Any]], object]

SEED = 1990
TERMS = ("PT", "OA", "RP", "LO")
PT_DEFAULT = 0.5
ANY_RULE = "rule: if PA is any then BH is PT with 0.5"
FUZZYNAV_TOL = 1e-12
PEER_TOL = 1e-12
SKFUZZY_TOL = 1e-9
NEAR_TIE = 1e-9
SKFUZZY_POINTS = 101
SINGLE_POOL = 4096
BLOCK_S = 1e-3
MAX_BLOCK_CALLS = 1000
MIN_BLOCKS = 30
BATCH_ROUND_S = 0.25
TARGET_SINGLE_US = 1.0
TARGET_BATCH_ROWS_S = 20e6
RESULTS_PATH = Path(__file__).resolve().parent / "results" / "fuzzy.json"


@dataclass(frozen=True)
class Settings:
    """How much work each measurement does."""

    rows: int
    rounds: int
    single_round_s: float
    simpful_rows: int
    check_rows: int


FULL = Settings(rows=100_000, rounds=3, single_round_s=1.0, simpful_rows=10_000, check_rows=200)
QUICK = Settings(rows=10_000, rounds=2, single_round_s=0.05, simpful_rows=1_000, check_rows=50)


# --- the controller and the shared selection ----------------------------------------------------


def fuzzy_dir() -> Path:
    """shared/reference/fuzzy beside the repository (FUZZYNAV_SHARED overrides shared/)."""
    env = os.environ.get("FUZZYNAV_SHARED")
    root = Path(env) if env else Path(__file__).resolve().parents[2] / "shared"
    return root / "reference" / "fuzzy"


def with_rule(text: str, rule: str, first: bool) -> str:
    """``text`` with ``rule`` inserted before the first or after the last ``rule:`` line."""
    lines = text.rstrip("\n").split("\n")
    at = [i for i, line in enumerate(lines) if line.strip().startswith("rule:")]
    if not at:
        raise ValueError("no rule: lines in the FLL text")
    lines.insert(at[0] if first else at[-1] + 1, f"  {rule}")
    return "\n".join(lines) + "\n"


def select(pt: float, oa: float, rp: float, lo: float) -> int:
    """The shared selection: argmax over {PT: max(0.5, pt), OA, RP, LO}, ties to the first."""
    best, k = max(PT_DEFAULT, pt), 0
    if oa > best:
        best, k = oa, 1
    if rp > best:
        best, k = rp, 2
    if lo > best:
        k = 3
    return k


def select_batch(strengths: F64) -> I64:
    """The shared selection on (n, 4) per-term strengths (``argmax`` keeps the first of equals)."""
    s = np.array(strengths, dtype=np.float64)
    s[:, 0] = np.maximum(s[:, 0], PT_DEFAULT)
    chosen: I64 = np.argmax(s, axis=1).astype(np.int64)
    return chosen


@dataclass(frozen=True)
class Controller:
    """The peer-check controller as the reference JSON describes it."""

    fll: str
    inputs: list[str]
    sets: list[list[tuple[str, str, list[float]]]]  # per input: (term, triangle|trapezoid, params)
    singletons: list[float]
    rules: list[tuple[tuple[str, str], tuple[str, str], str]]  # ((var, term), (var, term), output term)
    narrow_half_width: float
    reference_inputs: list[list[float]]
    expected_strengths: F64
    expected_rules: F64
    expected_decisions: I64


def load_controller() -> Controller:
    """Reads ``peer-check.fll`` and ``peer-check-expected.json``."""
    d = fuzzy_dir()
    data: dict[str, Any] = json.loads((d / "peer-check-expected.json").read_text(encoding="utf-8"))
    c = data["controller"]
    if tuple(data["term_order"]) != TERMS or [t["name"] for t in c["output"]["terms"]] != list(TERMS):
        raise ValueError(f"unexpected output terms {data['term_order']!r}")
    exp = data["expected"]
    return Controller(
        fll=(d / "peer-check.fll").read_text(encoding="utf-8"),
        inputs=list(data["inputs_order"]),
        sets=[[(t["name"], t["type"], list(t["params"])) for t in v["terms"]] for v in c["inputs"]],
        singletons=[float(t["singleton"]) for t in c["output"]["terms"]],
        rules=[
            ((r["if"][0]["var"], r["if"][0]["is"]), (r["if"][1]["var"], r["if"][1]["is"]), r["then"]["BH"])
            for r in c["rules"]
        ],
        narrow_half_width=float(c["output"]["narrow_triangle_half_width_for_mamdani_libraries"]),
        reference_inputs=data["reference_inputs"]["random"] + data["reference_inputs"]["edge"],
        expected_strengths=np.array(exp["term_strengths"], dtype=np.float64),
        expected_rules=np.array(exp["rule_strengths"], dtype=np.float64),
        expected_decisions=np.array([TERMS.index(t) for t in exp["selected"]], dtype=np.int64),
    )


# --- the libraries ----------------------------------------------------------------------------


@dataclass
class SinglePath:
    """One timed scalar path: ``block`` runs it on a list of inputs, ``decide`` on one input."""

    label: str
    block: Block
    decide: Callable[[Any], int]
    convert: Callable[[Row], Any]


@dataclass
class BatchPath:
    """One timed batch path: decisions of the rows of an (n, 5) array."""

    label: str
    run: Callable[[F64], I64]
    timed_rows: int | None = None  # None: all rows
    note: str = ""


@dataclass
class Library:
    """A library's checking entry points and timed paths."""

    key: str
    name: str
    version: str
    encoding: str
    strengths: Callable[[Row], list[float]]  # the 4 per-term strengths (PT from the rules, 0 if none)
    tolerance: float
    single: list[SinglePath]
    batch: list[BatchPath]
    extra_check: Callable[[Controller], float] | None = None  # further strengths check, returns max |diff|
    before_round: Callable[[], object] | None = None  # untimed, before each timed round of single points
    check: dict[str, Any] = field(default_factory=dict)


def peer_block(decide: Callable[[Any], int]) -> Block:
    """A block that calls ``decide`` on each input (the peers' adapters are functions anyway)."""

    def block(xs: list[Any]) -> object:
        last = 0
        for x in xs:
            last = decide(x)
        return last

    return block


def build_fuzzynav(ctl: Controller) -> Library:
    """fuzzynav: the native decision (with the any-rule) and the 7-rule strengths."""
    plain = Engine.from_fll_text(ctl.fll)
    native = Engine.from_fll_text(with_rule(ctl.fll, ANY_RULE, first=False))
    if list(native.terms) != list(TERMS) or list(plain.inputs) != ctl.inputs:
        raise DisagreementError(f"fuzzynav reads terms {native.terms!r}, inputs {plain.inputs!r}")
    names = list(plain.inputs)
    ev_native, ev_plain = native.evaluate, plain.evaluate

    def dict_block(xs: list[Any]) -> object:
        ev = ev_native
        last = 0
        for x in xs:
            last = ev(x).decision
        return last

    def read_block(xs: list[Any]) -> object:
        ev = ev_plain
        last = None
        for x in xs:
            last = ev(x).term_degrees
        return last

    def select_block(xs: list[Any]) -> object:
        ev = ev_plain
        last = 0
        for x in xs:
            pt, oa, rp, lo = ev(x).term_degrees.tolist()
            last = select(pt, oa, rp, lo)
        return last

    def strengths(x: Row) -> list[float]:
        return [float(v) for v in ev_plain(x).term_degrees]

    def via_strengths(x: Row) -> int:
        pt, oa, rp, lo = ev_plain(x).term_degrees.tolist()
        return select(pt, oa, rp, lo)

    def read_decide(x: Row) -> int:
        return int(select_batch(ev_plain(x).term_degrees[None, :])[0])

    def as_dict(x: Row) -> dict[str, float]:
        return dict(zip(names, x, strict=True))

    def native_decide(x: Any) -> int:
        return ev_native(x).decision

    def batch_native(x: F64) -> I64:
        return native.evaluate_batch(x).decisions

    def batch_strengths(x: F64) -> I64:
        return select_batch(plain.evaluate_batch(x).term_degrees)

    def extra_check(c: Controller) -> float:
        x = np.array(c.reference_inputs, dtype=np.float64)
        rules = max(
            float(np.max(np.abs(ev_plain(r).rule_strengths - e)))
            for r, e in zip(x, c.expected_rules, strict=True)
        )
        batch = plain.evaluate_batch(x)
        rules = max(rules, float(np.max(np.abs(batch.rule_strengths - c.expected_rules))))
        terms = float(np.max(np.abs(batch.term_degrees - c.expected_strengths)))
        with_pt = c.expected_strengths.copy()
        with_pt[:, 0] = np.maximum(with_pt[:, 0], PT_DEFAULT)
        terms = max(terms, float(np.max(np.abs(native.evaluate_batch(x).term_degrees - with_pt))))
        if not rules <= FUZZYNAV_TOL:
            raise DisagreementError(f"fuzzynav rule strengths differ from the expected by {rules!r}")
        return terms

    return Library(
        key="fuzzynav",
        name="fuzzynav",
        version=metadata.version("fuzzynav"),
        encoding="peer-check.fll; native: + 'if PA is any then BH is PT with 0.5' appended, .decision",
        strengths=strengths,
        tolerance=FUZZYNAV_TOL,
        single=[
            SinglePath("evaluate(dict).decision (native)", dict_block, native_decide, as_dict),
            SinglePath("evaluate(tuple).decision (native)", dict_block, native_decide, tuple),
            SinglePath("evaluate(tuple).term_degrees, read (7 rules)", read_block, read_decide, tuple),
            SinglePath("evaluate(tuple).term_degrees + selection", select_block, via_strengths, tuple),
        ],
        batch=[
            BatchPath("evaluate_batch(X).decisions (native)", batch_native),
            BatchPath("evaluate_batch(X).term_degrees + numpy selection", batch_strengths),
        ],
        extra_check=extra_check,
    )


def build_pyfuzzylite(ctl: Controller) -> Library:
    """pyfuzzylite from the same FLL: native (any-rule first) and 7-rule strengths."""
    import fuzzylite as fl

    importer = fl.FllImporter()
    plain = importer.from_string(ctl.fll)
    native = importer.from_string(with_rule(ctl.fll, ANY_RULE, first=True))
    vectorised = importer.from_string(ctl.fll)
    index = {name: k for k, name in enumerate(TERMS)}

    def setter(engine: Any) -> Callable[[Row], None]:
        variables = [engine.input_variable(name) for name in ctl.inputs]

        def set_inputs(x: Row) -> None:
            for variable, v in zip(variables, x, strict=True):
                variable.value = v

        return set_inputs

    set_plain, set_native = setter(plain), setter(native)
    plain_fuzzy = plain.output_variable("BH").fuzzy
    native_fuzzy = native.output_variable("BH").fuzzy
    vector_fuzzy = vectorised.output_variable("BH").fuzzy

    def strengths(x: Row) -> list[float]:
        set_plain(x)
        plain.process()
        groups = plain_fuzzy.grouped_terms()
        return [float(groups[t].degree) if t in groups else 0.0 for t in TERMS]

    def via_strengths(x: Row) -> int:
        set_plain(x)
        plain.process()
        g = plain_fuzzy.grouped_terms()
        pt, oa, rp, lo = (float(g[t].degree) if t in g else 0.0 for t in TERMS)
        return select(pt, oa, rp, lo)

    def native_decide(x: Row) -> int:
        set_native(x)
        native.process()
        return index[str(native_fuzzy.highest_activated_term().term.name)]

    def batch(x: F64) -> I64:
        vectorised.input_values = x
        vectorised.process()
        g = vector_fuzzy.grouped_terms()
        zero = np.zeros(len(x))
        s = np.column_stack([np.broadcast_to(g[t].degree, zero.shape) if t in g else zero for t in TERMS])
        return select_batch(s)

    return Library(
        key="pyfuzzylite",
        name="pyfuzzylite",
        version=metadata.version("pyfuzzylite"),
        encoding="peer-check.fll (TSK, Constant terms); native: any-rule first + highest_activated_term()",
        strengths=strengths,
        tolerance=PEER_TOL,
        single=[
            SinglePath(
                "any-rule + highest_activated_term()", peer_block(native_decide), native_decide, tuple
            ),
            SinglePath(
                "grouped_terms() degrees + selection", peer_block(via_strengths), via_strengths, tuple
            ),
        ],
        batch=[BatchPath("vectorised engine.input_values = X + numpy selection", batch)],
    )


def simpful_system(sf: Any, ctl: Controller) -> Any:
    """The controller as a simpful ``FuzzySystem`` (Sugeno, crisp output values)."""
    system = sf.FuzzySystem(show_banner=False, verbose=False)
    for name, sets in zip(ctl.inputs, ctl.sets, strict=True):
        fuzzy_sets = [
            sf.TriangleFuzzySet(*p, term=term) if kind == "triangle" else sf.TrapezoidFuzzySet(*p, term=term)
            for term, kind, p in sets
        ]
        system.add_linguistic_variable(name, sf.LinguisticVariable(fuzzy_sets, universe_of_discourse=[0, 1]))
    for term, value in zip(TERMS, ctl.singletons, strict=True):
        system.set_crisp_output_value(term, value)
    system.add_rules(
        [f"IF ({a} IS {at}) AND ({b} IS {bt}) THEN (BH IS {out})" for (a, at), (b, bt), out in ctl.rules]
    )
    return system


def build_simpful(ctl: Controller, timed_rows: int) -> Library:
    """simpful: Sugeno crisp singletons, rule firing strengths, per-term max outside the library."""
    import simpful as sf

    with contextlib.redirect_stdout(io.StringIO()):  # it prints " * Detected Sugeno model type"
        system = simpful_system(sf, ctl)
    groups = [[i for i, r in enumerate(ctl.rules) if r[2] == t] for t in TERMS]
    oa_rules, rp_rules, lo_rules = groups[1], groups[2], groups[3]
    if groups[0]:
        raise ValueError("the peer-check controller has no PT rule")
    names = ctl.inputs
    set_variable, firing = system.set_variable, system.get_firing_strengths

    def fire(x: Row) -> list[float]:
        for name, v in zip(names, x, strict=True):
            set_variable(name, v)
        return [float(f) for f in firing()]

    def strengths(x: Row) -> list[float]:
        f = fire(x)
        return [0.0, *(max(f[i] for i in g) for g in groups[1:])]

    def decide(x: Row) -> int:
        for name, v in zip(names, x, strict=True):
            set_variable(name, v)
        f = firing()
        return select(
            0.0, max(f[i] for i in oa_rules), max(f[i] for i in rp_rules), max(f[i] for i in lo_rules)
        )

    def batch(x: F64) -> I64:
        f = np.array(
            firing(input_values={n: x[:, j].tolist() for j, n in enumerate(names)}), dtype=np.float64
        )
        s = np.zeros((len(x), 4))
        for k, g in enumerate(groups[1:], start=1):
            s[:, k] = f[:, g].max(axis=1)
        return select_batch(s)

    return Library(
        key="simpful",
        name="simpful",
        version=metadata.version("simpful"),
        encoding="Sugeno crisp singletons; get_firing_strengths(), per-term max outside the library",
        strengths=strengths,
        tolerance=PEER_TOL,
        single=[
            SinglePath(
                "set_variable x5 + get_firing_strengths() + selection", peer_block(decide), decide, tuple
            )
        ],
        batch=[
            BatchPath(
                "get_firing_strengths(input_values=...)",
                batch,
                timed_rows=timed_rows,
                note="loop, scaled",
            )
        ],
    )


def build_skfuzzy(ctl: Controller) -> Library:
    """scikit-fuzzy: Mamdani on sampled universes; 7 rules for the single point, 8 for array mode."""
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    u = np.linspace(0.0, 1.0, SKFUZZY_POINTS)
    hw = ctl.narrow_half_width

    def system(with_pt: bool) -> tuple[Any, Any]:
        antecedents: dict[str, Any] = {}
        for name, sets in zip(ctl.inputs, ctl.sets, strict=True):
            a = ctrl.Antecedent(u, name)
            for term, kind, p in sets:
                a[term] = fuzz.trimf(u, p) if kind == "triangle" else fuzz.trapmf(u, p)
            antecedents[name] = a
        out = ctrl.Consequent(u, "BH", defuzzify_method="som")
        for term, s in zip(TERMS, ctl.singletons, strict=True):
            if term != "PT" or with_pt:
                out[term] = fuzz.trimf(u, [s - hw, s, s + hw])
        rules = [
            ctrl.Rule(antecedents[a][at] & antecedents[b][bt], out[t]) for (a, at), (b, bt), t in ctl.rules
        ]
        if with_pt:
            antecedents["PA"]["ANY"] = np.ones_like(u)
            rules.append(ctrl.Rule(antecedents["PA"]["ANY"], out["PT"] % PT_DEFAULT))
        sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
        return sim, out

    scalar, out7 = system(with_pt=False)
    array, _ = system(with_pt=True)
    names = ctl.inputs
    inputs = scalar.input
    oa, rp, lo = (out7[t].membership_value for t in TERMS[1:])
    singletons = np.array(ctl.singletons)

    def infer(x: Row) -> tuple[float, float, float]:
        for name, v in zip(names, x, strict=True):
            inputs[name] = v
        scalar.compute()
        return float(oa[scalar]), float(rp[scalar]), float(lo[scalar])

    def strengths(x: Row) -> list[float]:
        return [0.0, *infer(x)]

    def decide(x: Row) -> int:
        for name, v in zip(names, x, strict=True):
            inputs[name] = v
        scalar.compute()
        return select(0.0, oa[scalar], rp[scalar], lo[scalar])

    def batch(x: F64) -> I64:
        with warnings.catch_warnings():  # "Input array is shape (n,), which is different from previous"
            warnings.simplefilter("ignore", UserWarning)
            for j, name in enumerate(names):
                array.input[name] = x[:, j]
        array.compute()
        crisp = np.asarray(array.output["BH"], dtype=np.float64)
        nearest: I64 = np.argmin(np.abs(crisp[:, None] - singletons[None, :]), axis=1).astype(np.int64)
        return nearest

    return Library(
        key="scikit-fuzzy",
        name="scikit-fuzzy",
        version=metadata.version("scikit-fuzzy"),
        encoding=f"Mamdani, {SKFUZZY_POINTS}-pt universes, narrow triangles, som; batch: 8th rule PT % 0.5",
        strengths=strengths,
        tolerance=SKFUZZY_TOL,
        single=[
            SinglePath(
                "input[...] x5 + compute() + membership_value + selection", peer_block(decide), decide, tuple
            )
        ],
        batch=[BatchPath("array inputs, 8th rule PT % 0.5, SOM -> nearest singleton", batch)],
        before_round=scalar.reset,
    )


PEERS: tuple[tuple[str, str, Callable[[Controller, Settings], Library]], ...] = (
    ("pyfuzzylite", "fuzzylite", lambda c, s: build_pyfuzzylite(c)),
    ("simpful", "simpful", lambda c, s: build_simpful(c, s.simpful_rows)),
    ("scikit-fuzzy", "skfuzzy", lambda c, s: build_skfuzzy(c)),
)


# --- checks -----------------------------------------------------------------------------------


def near_tie(degrees: F64, ours: int, theirs: int) -> bool:
    """Whether fuzzynav's degrees (PT default applied) of both choices are within ``NEAR_TIE``."""
    return abs(float(degrees[ours]) - float(degrees[theirs])) <= NEAR_TIE


def compare(what: str, x: F64, degrees: F64, ours: I64, theirs: I64) -> dict[str, Any]:
    """Mismatches of ``theirs`` against fuzzynav's decisions ``ours``; raises unless all are near-ties."""
    theirs = np.asarray(theirs, dtype=np.int64)
    if theirs.shape != ours.shape:
        raise DisagreementError(f"{what}: {theirs.shape} decisions for {ours.shape} rows")
    bad = np.flatnonzero(theirs != ours)
    ties = [int(i) for i in bad if near_tie(degrees[i], int(ours[i]), int(theirs[i]))]
    if len(ties) < len(bad):
        i = next(int(i) for i in bad if int(i) not in set(ties))
        raise DisagreementError(
            f"{what}: {len(bad)} of {len(ours)} decisions differ, first row {i} {x[i].tolist()!r}: "
            f"fuzzynav {TERMS[int(ours[i])]}, peer {TERMS[int(theirs[i])]}, degrees {degrees[i].tolist()!r}"
        )
    return {
        "rows": len(ours),
        "mismatches": len(bad),
        "near_ties": [{"row": i, "x": x[i].tolist(), "degrees": degrees[i].tolist()} for i in ties[:10]],
    }


def check_reference(lib: Library, ctl: Controller) -> dict[str, Any]:
    """Per-term strengths and every decision path on the 28 reference inputs; raises on disagreement."""
    x = np.array(ctl.reference_inputs, dtype=np.float64)
    rows = [tuple(float(v) for v in r) for r in ctl.reference_inputs]
    got = np.array([lib.strengths(r) for r in rows], dtype=np.float64)
    diff = float(np.max(np.abs(got - ctl.expected_strengths)))
    if lib.extra_check is not None:
        diff = max(diff, lib.extra_check(ctl))
    if not diff <= lib.tolerance:
        i = int(np.argmax(np.max(np.abs(got - ctl.expected_strengths), axis=1)))
        raise DisagreementError(
            f"{lib.name}: per-term strengths differ from the expected by {diff!r} "
            f"(tolerance {lib.tolerance:g}), "
            f"worst input #{i} {rows[i]!r}: {got[i].tolist()!r} vs {ctl.expected_strengths[i].tolist()!r}"
        )
    paths: list[tuple[str, I64]] = [
        (p.label, np.array([p.decide(p.convert(r)) for r in rows], dtype=np.int64)) for p in lib.single
    ]
    paths += [(b.label, np.asarray(b.run(x), dtype=np.int64)) for b in lib.batch]
    for label, decisions in paths:
        if not np.array_equal(decisions, ctl.expected_decisions):
            i = int(np.flatnonzero(decisions != ctl.expected_decisions)[0])
            raise DisagreementError(
                f"{lib.name} {label}: input #{i} {rows[i]!r} gives {TERMS[int(decisions[i])]}, "
                f"expected {TERMS[int(ctl.expected_decisions[i])]}"
            )
    return {"inputs": len(rows), "max_abs_term_diff": diff, "decisions_agree": len(rows), "paths": len(paths)}


# --- timing -----------------------------------------------------------------------------------


@dataclass
class SingleTiming:
    """Per-call times of one scalar path: each round's median and p99 over its blocks."""

    calls_per_block: int
    blocks_per_round: int
    warmup_us: float
    round_median_us: list[float] = field(default_factory=list)
    round_p99_us: list[float] = field(default_factory=list)

    @property
    def median_us(self) -> float:
        return statistics.median(self.round_median_us)

    @property
    def p99_us(self) -> float:
        return statistics.median(self.round_p99_us)


@dataclass
class BatchTiming:
    """Seconds per batch call of one batch path, every timed call."""

    rows: int
    first_call_s: float
    calls_per_round: int
    seconds: list[float] = field(default_factory=list)

    @property
    def best_rows_s(self) -> float:
        return self.rows / min(self.seconds)

    @property
    def worst_rows_s(self) -> float:
        return self.rows / max(self.seconds)


class GcOff:
    """Garbage collector off inside the ``with`` block (restored after)."""

    def __enter__(self) -> None:
        self.was_enabled = gc.isenabled()
        gc.collect()
        gc.disable()

    def __exit__(self, *exc: object) -> None:
        if self.was_enabled:
            gc.enable()


def calibrate(block: Block, pool: list[Any]) -> float:
    """Seconds per call from a warm-up: runs of 1, 2, 4, ... calls until one lasts 2 ms."""
    n = 1
    while True:
        xs = [pool[i % len(pool)] for i in range(n)]
        start = time.perf_counter_ns()
        block(xs)
        elapsed = time.perf_counter_ns() - start
        if elapsed >= 2_000_000 or n >= 8192:
            return elapsed / n / 1e9
        n *= 2


def time_blocks(block: Block, pool: list[Any], calls: int, blocks: int, start: int) -> list[float]:
    """µs per call of ``blocks`` blocks of ``calls`` calls each, inputs from ``pool[start:]`` cyclically."""
    n = len(pool)
    chunks = [[pool[(start + k * calls + i) % n] for i in range(calls)] for k in range(blocks)]
    ns: list[int] = []
    clock = time.perf_counter_ns
    with GcOff():
        for chunk in chunks:
            t0 = clock()
            block(chunk)
            ns.append(clock() - t0)
    return [t / calls / 1e3 for t in ns]


def time_batch(run: Callable[[F64], I64], x: F64, calls: int) -> list[float]:
    """Seconds of each of ``calls`` back-to-back calls of ``run(x)``."""
    out: list[float] = []
    with GcOff():
        for _ in range(calls):
            t0 = time.perf_counter()
            run(x)
            out.append(time.perf_counter() - t0)
    return out


# --- the benchmark ----------------------------------------------------------------------------


def run(cfg: Settings, log: Console) -> dict[str, Any]:
    """Builds every library, checks them against fuzzynav, then times single points and batches."""
    ctl = load_controller()
    x: F64 = np.random.default_rng(SEED).random((cfg.rows, len(ctl.inputs)))
    libs = [build_fuzzynav(ctl)]
    missing: dict[str, str] = {}
    for name, module, build in PEERS:
        try:
            libs.append(build(ctl, cfg))
        except ImportError as e:
            missing[name] = f"{module} not importable: {e}"
            log.log(f"[yellow]{name} is not installed ({e}): its rows are skipped[/yellow]")

    log.log(f"checking {', '.join(lib.name for lib in libs)} on the 28 reference inputs")
    for lib in libs:
        lib.check["reference"] = check_reference(lib, ctl)

    fz = libs[0]
    native = Engine.from_fll_text(with_rule(ctl.fll, ANY_RULE, first=False))
    ours = native.evaluate_batch(x).decisions
    degrees = native.evaluate_batch(x).term_degrees
    single_rows = [tuple(float(v) for v in r) for r in x[: cfg.check_rows]]
    batch_timings: dict[tuple[str, str], BatchTiming] = {}
    for lib in libs:
        log.log(f"{lib.name}: batch decisions on {cfg.rows:,} rows, single paths on {cfg.check_rows}")
        for b in lib.batch:
            t0 = time.perf_counter()
            theirs = b.run(x)
            first = time.perf_counter() - t0
            lib.check[f"batch: {b.label}"] = compare(f"{lib.name} {b.label}", x, degrees, ours, theirs)
            rows = min(b.timed_rows or cfg.rows, cfg.rows)
            per_call = first * rows / cfg.rows
            calls = max(1, min(10, math.ceil(BATCH_ROUND_S / max(per_call, 1e-9))))
            batch_timings[(lib.key, b.label)] = BatchTiming(
                rows=rows, first_call_s=first, calls_per_round=calls
            )
        for p in lib.single:
            theirs = np.array([p.decide(p.convert(r)) for r in single_rows], dtype=np.int64)
            lib.check[f"single: {p.label}"] = compare(
                f"{lib.name} {p.label}", x, degrees, ours[: cfg.check_rows], theirs
            )

    pool_rows = [tuple(float(v) for v in r) for r in x[:SINGLE_POOL]]
    single_timings: dict[tuple[str, str], SingleTiming] = {}
    pools: dict[tuple[str, str], list[Any]] = {}
    for lib in libs:
        for p in lib.single:
            pool = [p.convert(r) for r in pool_rows]
            if lib.before_round is not None:
                lib.before_round()
            per_call = calibrate(p.block, pool)
            calls = max(1, min(MAX_BLOCK_CALLS, round(BLOCK_S / per_call)))
            blocks = max(MIN_BLOCKS, math.ceil(cfg.single_round_s / (calls * per_call)))
            pools[(lib.key, p.label)] = pool
            single_timings[(lib.key, p.label)] = SingleTiming(calls, blocks, per_call * 1e6)
    starts = dict.fromkeys(single_timings, 0)
    for r in range(cfg.rounds):
        log.log(f"round {r + 1}/{cfg.rounds}: single points")
        for lib in libs:
            for p in lib.single:
                key = (lib.key, p.label)
                t = single_timings[key]
                if lib.before_round is not None:
                    lib.before_round()
                us = time_blocks(p.block, pools[key], t.calls_per_block, t.blocks_per_round, starts[key])
                starts[key] += t.calls_per_block * t.blocks_per_round
                t.round_median_us.append(statistics.median(us))
                t.round_p99_us.append(float(np.percentile(us, 99)))
        log.log(f"round {r + 1}/{cfg.rounds}: batches")
        for lib in libs:
            for b in lib.batch:
                bt = batch_timings[(lib.key, b.label)]
                bt.seconds += time_batch(b.run, x[: bt.rows], bt.calls_per_round)

    base_single = single_timings[(fz.key, fz.single[0].label)].median_us
    base_same = single_timings[(fz.key, fz.single[3].label)].median_us
    base_batch = batch_timings[(fz.key, fz.batch[0].label)].best_rows_s
    single_out, batch_out = [], []
    for lib in libs:
        for p in lib.single:
            t = single_timings[(lib.key, p.label)]
            single_out.append(
                {
                    "library": lib.name,
                    "path": p.label,
                    "median_us": t.median_us,
                    "p99_us": t.p99_us,
                    "median_us_per_round": t.round_median_us,
                    "p99_us_per_round": t.round_p99_us,
                    "calls_per_block": t.calls_per_block,
                    "blocks_per_round": t.blocks_per_round,
                    "warmup_us_per_call": t.warmup_us,
                    "ratio_vs_fuzzynav_decision": t.median_us / base_single,
                    "ratio_vs_fuzzynav_strengths_selection": t.median_us / base_same,
                    "check": lib.check[f"single: {p.label}"],
                }
            )
        for b in lib.batch:
            bt = batch_timings[(lib.key, b.label)]
            batch_out.append(
                {
                    "library": lib.name,
                    "path": b.label,
                    "rows_timed": bt.rows,
                    "note": b.note,
                    "best_s": min(bt.seconds),
                    "worst_s": max(bt.seconds),
                    "seconds": bt.seconds,
                    "first_call_s_all_rows": bt.first_call_s,
                    "rows_per_s": bt.best_rows_s,
                    "rows_per_s_worst": bt.worst_rows_s,
                    "ratio_vs_fuzzynav": base_batch / bt.best_rows_s,
                    "check": lib.check[f"batch: {b.label}"],
                }
            )
    return {
        "rows": cfg.rows,
        "seed": SEED,
        "libraries": {
            lib.key: {
                "name": lib.name,
                "version": lib.version,
                "encoding": lib.encoding,
                "reference_check": lib.check["reference"],
            }
            for lib in libs
        },
        "missing": missing,
        "single": single_out,
        "batch": batch_out,
    }


# --- output -----------------------------------------------------------------------------------


def us(v: float) -> str:
    """Microseconds with 3 significant digits."""
    return f"{v:.3f}" if v < 1.0 else f"{v:.3g}" if v < 1000.0 else f"{v:,.0f}"


def ratio(v: float) -> str:
    """A ratio as N.Nx or Nx."""
    return f"{v:.2f}x" if v < 10.0 else f"{v:,.0f}x"


def checked(c: dict[str, Any]) -> str:
    """Mismatches over rows checked, with the near-ties."""
    return f"{c['mismatches']}/{c['rows']:,}" + (
        f" ({len(c['near_ties'])} near-ties)" if c["near_ties"] else ""
    )


def targets(r: dict[str, Any]) -> list[dict[str, Any]]:
    """The issue's targets, each with whether it is met."""
    fz_single = [s for s in r["single"] if s["library"] == "fuzzynav" and "decision" in s["path"]]
    fz_batch = next(b for b in r["batch"] if b["library"] == "fuzzynav")
    goals = [
        {
            "name": f"single decision, fuzzynav {s['path']}, median",
            "target": f"<= {TARGET_SINGLE_US:g} µs",
            "value": s["median_us"],
            "unit": "µs",
            "met": s["median_us"] <= TARGET_SINGLE_US,
        }
        for s in fz_single
    ]
    goals.append(
        {
            "name": f"batch, fuzzynav {fz_batch['path']}, one core, best round",
            "target": f">= {TARGET_BATCH_ROWS_S / 1e6:g} M rows/s",
            "value": fz_batch["rows_per_s"],
            "unit": "rows/s",
            "met": fz_batch["rows_per_s"] >= TARGET_BATCH_ROWS_S,
        }
    )
    return goals


def render(out: Console, r: dict[str, Any], goals: list[dict[str, Any]], cfg: Settings, load: str) -> None:
    """Prints the tables."""
    single = Table(
        title="Single decision from Python (µs per call; ratio = library time / fuzzynav time)",
    )
    for name in (
        "library",
        "path",
        "calls/block",
        "median µs",
        "p99 µs",
        "÷ fz .decision",
        "÷ fz degrees+sel",
        "mismatch",
    ):
        single.add_column(name, justify="left" if name in ("library", "path") else "right")
    for s in r["single"]:
        single.add_row(
            s["library"],
            s["path"],
            str(s["calls_per_block"]),
            us(s["median_us"]),
            us(s["p99_us"]),
            ratio(s["ratio_vs_fuzzynav_decision"]),
            ratio(s["ratio_vs_fuzzynav_strengths_selection"]),
            checked(s["check"]),
        )
    single.caption = (
        f"median over {cfg.rounds} rounds of each round's median / p99 over blocks of ~1 ms "
        f"(per-call = block / calls); distinct inputs from a {SINGLE_POOL:,}-row pool; mismatch = decisions "
        f"vs fuzzynav's batch on the first {cfg.check_rows} rows (all paths also 28/28 on the reference "
        f"inputs); load average {load}"
    )
    out.print(single)

    batch = Table(
        title=f"Batch of {r['rows']:,} seeded random rows, one core (ratio = library time / fuzzynav time)"
    )
    for name in (
        "library",
        "path",
        "rows timed",
        "ms per 100k",
        "rows/s best (worst)",
        "÷ fuzzynav",
        "mismatch",
    ):
        batch.add_column(name, justify="left" if name in ("library", "path") else "right")
    for b in r["batch"]:
        batch.add_row(
            b["library"],
            b["path"] + (f" ({b['note']})" if b["note"] else ""),
            f"{b['rows_timed']:,}",
            f"{b['best_s'] / b['rows_timed'] * 1e8:,.1f}",
            f"{b['rows_per_s']:,.0f} ({b['rows_per_s_worst']:,.0f})",
            ratio(b["ratio_vs_fuzzynav"]),
            checked(b["check"]),
        )
    batch.caption = (
        f"best timed call of {cfg.rounds} interleaved rounds (worst in brackets); mismatch = decisions vs "
        f"fuzzynav's evaluate_batch(X).decisions over all {r['rows']:,} rows (the untimed first call)"
    )
    out.print(batch)
    if r["missing"]:
        out.print(
            "[yellow]skipped (not installed):[/yellow] "
            + "; ".join(f"{k}: {v}" for k, v in r["missing"].items())
        )
    checks = ", ".join(
        f"{v['name']} {v['version']} {v['reference_check']['max_abs_term_diff']:.1e}"
        for v in r["libraries"].values()
    )
    out.print(f"reference check (28 inputs, max |Δ term strength|): {checks}")

    goal_table = Table(title="Targets from the issue (reported, not asserted)")
    for name in ("target", "wanted", "measured", ""):
        goal_table.add_column(name, justify="left" if name == "target" else "right")
    for g in goals:
        shown = f"{g['value']:.3f} µs" if g["unit"] == "µs" else f"{g['value'] / 1e6:.2f} M rows/s"
        goal_table.add_row(g["name"], g["target"], shown, verdict(g["met"]))
    out.print(goal_table)


def versions() -> dict[str, str]:
    """Versions of numpy and of the peers and their dependencies that are installed."""
    found = {"numpy": np.__version__}
    for dist in ("pyfuzzylite", "simpful", "scikit-fuzzy", "scipy", "networkx", "packaging"):
        with contextlib.suppress(metadata.PackageNotFoundError):
            found[dist] = metadata.version(dist)
    return found


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--quick", action="store_true", help="smoke run: 10,000 rows, short rounds")
    parser.add_argument(
        "--json", type=Path, default=RESULTS_PATH, help=f"where to write (default {RESULTS_PATH})"
    )
    args = parser.parse_args(argv)
    cfg = QUICK if args.quick else FULL
    out = Console(width=None if sys.stdout.isatty() else 160)
    log = Console(stderr=True, log_path=False)
    meta = machine(**versions())
    started = time.perf_counter()
    try:
        result = run(cfg, log)
    except DisagreementError as e:
        out.print(f"[bold red]DISAGREEMENT[/bold red]: {e}")
        return 1
    goals = targets(result)
    meta["load_average_at_end"] = load_average()
    meta["wall_s"] = time.perf_counter() - started
    loads = [meta["load_average_at_start"], meta["load_average_at_end"]]
    load = " -> ".join(f"{a[0]:.2f}" for a in loads if a is not None) or "n/a"
    render(out, result, goals, cfg, load)
    payload = {
        "benchmark": "bench_fuzzy",
        "quick": args.quick,
        "settings": {
            **cfg.__dict__,
            "seed": SEED,
            "single_pool": SINGLE_POOL,
            "block_s": BLOCK_S,
            "max_block_calls": MAX_BLOCK_CALLS,
            "batch_round_s": BATCH_ROUND_S,
            "near_tie": NEAR_TIE,
            "tolerances": {"fuzzynav": FUZZYNAV_TOL, "peers": PEER_TOL, "scikit-fuzzy": SKFUZZY_TOL},
            "skfuzzy_universe_points": SKFUZZY_POINTS,
        },
        "machine": meta,
        "fuzzy": result,
        "targets": goals,
    }
    write_json(args.json, payload)
    out.print(f"figures written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
