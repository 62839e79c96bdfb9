"""The paper's controller as shipped: the default rulebase and its variant readings, by name."""

import doctest
import shutil
from pathlib import Path

import numpy as np
import pytest
from fuzzynav import ConfigError
from fuzzynav import fuzzy as fuzzy_module
from fuzzynav.fuzzy import RULEBASES, Engine, load_rulebase, rulebase_path
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

INPUTS = ("PA", "SI", "SD", "DS", "TL")
#: Inputs at which no rule but PT's fires: a clear way, easy, matching, near, just localized.
QUIET = {"PA": 1.0, "SI": 0.0, "SD": 0.0, "DS": 0.3, "TL": 0.0}


def decide(engine: Engine, **changes: float) -> str:
    return engine.terms[engine.evaluate({**QUIET, **changes}).decision]


def test_module_examples_run() -> None:
    assert doctest.testmod(fuzzy_module).failed == 0


def test_names_files_and_order() -> None:
    assert RULEBASES[0] == "paper"
    assert len(set(RULEBASES)) == len(RULEBASES)
    shipped = sorted(p.stem for p in rulebase_path("paper").parent.glob("*.fll"))
    assert shipped == sorted(RULEBASES)
    for name in RULEBASES:
        engine = load_rulebase(name)
        assert engine.name == name
        assert engine.inputs == INPUTS
        assert engine.terms == ("PT", "RP", "LO", "OA"), "PT first, then SPEC §8's tie order"
        assert engine.n_rules == 8, "PT's fixed degree plus the paper's seven rules"


@pytest.mark.parametrize("name", RULEBASES)
def test_write_then_read_is_the_identity(name: str) -> None:
    engine = load_rulebase(name)
    again = Engine.from_fll_text(engine.to_fll())
    assert again.to_fll() == engine.to_fll()
    x = np.random.default_rng(5).uniform([0, 0, 0, 0, 0], [1, 32, 1, 4, 200], size=(500, 5))
    a, b = engine.evaluate_batch(x), again.evaluate_batch(x)
    assert np.array_equal(a.term_degrees, b.term_degrees)
    assert np.array_equal(a.rule_strengths, b.rule_strengths)


def test_pt_runs_unless_another_behavior_exceeds_one_half() -> None:
    engine = load_rulebase()
    e = engine.evaluate(QUIET)
    assert list(e.term_degrees) == [0.5, 0.0, 0.0, 0.0]
    assert decide(engine) == "PT"
    # PA 0.375 is exactly 0.5 normal: OA ties PT, and the tie goes to PT.
    e = engine.evaluate({**QUIET, "PA": 0.375})
    assert e.term_degrees[3] == 0.5
    assert decide(engine, PA=0.375) == "PT"
    assert decide(engine, PA=0.376) == "OA"


@pytest.mark.parametrize(
    ("changes", "behavior", "rule"),
    [
        ({"PA": 0.5}, "OA", 1),  # PA normal
        ({"PA": 0.75, "DS": 1.2}, "RP", 2),  # PA high and DS far
        ({"SD": 0.3}, "LO", 3),  # SD large
        ({"SD": 0.15, "TL": 60.0}, "LO", 4),  # SD medium and TL long
        ({"SI": 12.0, "TL": 30.0}, "LO", 5),  # SI difficult and TL medium
        ({"PA": 0.0, "TL": 10.0}, "RP", 6),  # PA very low and TL short
        ({"PA": 0.25, "TL": 10.0}, "RP", 7),  # PA low and TL short
    ],
)
def test_each_of_the_seven_rules_by_hand(changes: dict[str, float], behavior: str, rule: int) -> None:
    engine = load_rulebase("paper")
    e = engine.evaluate({**QUIET, **changes})
    assert e.rule_strengths[rule] == 1.0
    assert engine.terms[e.decision] == behavior
    # Each rule alone needs every one of its conditions.
    for var in changes:
        if len(changes) > 1:
            partial = {**changes, var: QUIET[var]}
            assert engine.evaluate({**QUIET, **partial}).rule_strengths[rule] < 1.0


def test_the_variants_differ_where_they_say() -> None:
    paper = load_rulebase("paper")
    assert decide(load_rulebase("paper-r1-pa-low"), PA=0.25, TL=200.0) == "OA"
    assert decide(paper, PA=0.25, TL=200.0) == "PT"
    assert decide(load_rulebase("paper-r1-si-difficult"), SI=12.0, TL=200.0) == "OA"
    assert decide(paper, SI=12.0, TL=200.0) == "PT"
    assert decide(load_rulebase("paper-r2-oa"), PA=0.75, DS=1.2) == "OA"
    assert decide(paper, PA=0.75, DS=1.2) == "RP"
    # ... and agree everywhere else that does not touch the changed rule.
    assert decide(load_rulebase("paper-r2-oa"), SD=0.3) == "LO"


@settings(max_examples=60, deadline=None)
@given(
    x=hnp.arrays(
        np.float64, (20, 5), elements=st.floats(-10.0, 700.0, allow_nan=False, allow_infinity=False)
    ),
    name=st.sampled_from(RULEBASES),
)
def test_degrees_in_unit_interval_and_batch_equals_singles(x: np.ndarray, name: str) -> None:
    engine = load_rulebase(name)
    batch = engine.evaluate_batch(x)
    assert np.all((batch.term_degrees >= 0) & (batch.term_degrees <= 1))
    assert np.all(batch.term_degrees[:, 0] == 0.5)
    for row, point in enumerate(x):
        e = engine.evaluate(point)
        assert np.array_equal(e.term_degrees, batch.term_degrees[row])
        assert np.array_equal(e.rule_strengths, batch.rule_strengths[row])
        assert e.decision == batch.decisions[row]


def test_load_by_path_and_bad_names(tmp_path: Path) -> None:
    copy = tmp_path / "mine.fll"
    shutil.copy(rulebase_path("paper-r2-oa"), copy)
    assert load_rulebase(copy).name == "paper-r2-oa"
    assert load_rulebase(str(copy)).name == "paper-r2-oa"
    with pytest.raises(ConfigError, match=r"^rulebase = 'papr': neither a shipped rulebase \(paper, "):
        load_rulebase("papr")
    with pytest.raises(ConfigError, match=r"^rulebase = 'nope': not a shipped rulebase"):
        rulebase_path("nope")
    broken = tmp_path / "broken.fll"
    broken.write_text(rulebase_path("paper").read_text().replace("then BH is OA", "then BH is XX"))
    with pytest.raises(ConfigError, match="unknown term XX of BH"):
        load_rulebase(broken)
