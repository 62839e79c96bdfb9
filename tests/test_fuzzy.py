"""The fuzzy engine through the Python API: the peer cross-check, batch vs single, bad input."""

import json
import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzzynav import ConfigError
from fuzzynav.fuzzy import Engine
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

PT_RULE = "rule: if PA is any then BH is PT with 0.5"


def fuzzy_dir() -> Path:
    """shared/reference/fuzzy beside the repository (FUZZYNAV_SHARED overrides shared/)."""
    env = os.environ.get("FUZZYNAV_SHARED")
    root = Path(env) if env else Path(__file__).resolve().parents[2] / "shared"
    return root / "reference" / "fuzzy"


@pytest.fixture(scope="module")
def fll_text() -> str:
    return (fuzzy_dir() / "peer-check.fll").read_text()


@pytest.fixture(scope="module")
def expected() -> dict[str, Any]:
    data: dict[str, Any] = json.loads((fuzzy_dir() / "peer-check-expected.json").read_text())
    return data


@pytest.fixture(scope="module")
def engine() -> Engine:
    return Engine.from_fll(fuzzy_dir() / "peer-check.fll")


def with_pt_rule(text: str) -> str:
    return text.replace("  rule: ", f"  {PT_RULE}\n  rule: ", 1)


def reference_inputs(expected: dict[str, Any]) -> list[list[float]]:
    inputs: list[list[float]] = expected["reference_inputs"]["random"] + expected["reference_inputs"]["edge"]
    return inputs


def test_engine_describes_itself(engine: Engine) -> None:
    assert engine.inputs == ("PA", "SI", "SD", "DS", "TL")
    assert engine.output == "BH"
    assert engine.terms == ("PT", "OA", "RP", "LO")
    assert engine.n_rules == 7
    assert "Engine(" in repr(engine)


def test_reference_strengths_and_decisions(engine: Engine, fll_text: str, expected: dict[str, Any]) -> None:
    inputs = reference_inputs(expected)
    want = expected["expected"]
    assert len(inputs) == 28
    with_pt = Engine.from_fll_text(with_pt_rule(fll_text))
    for i, x in enumerate(inputs):
        e = engine.evaluate(x)
        np.testing.assert_allclose(e.rule_strengths, want["rule_strengths"][i], rtol=0, atol=1e-12)
        np.testing.assert_allclose(e.term_degrees, want["term_strengths"][i], rtol=0, atol=1e-12)
        by_name = engine.evaluate(dict(zip(engine.inputs, x, strict=True)))
        np.testing.assert_array_equal(by_name.term_degrees, e.term_degrees)
        d = with_pt.evaluate(np.array(x))
        assert d.terms[d.decision] == want["selected"][i], f"input {i}"
    batch = with_pt.evaluate_batch(np.array(inputs))
    assert [batch.terms[d] for d in batch.decisions] == want["selected"]
    assert batch.decisions.dtype == np.int64


def test_fll_round_trip(engine: Engine, fll_text: str) -> None:
    for e in (engine, Engine.from_fll_text(with_pt_rule(fll_text))):
        text = e.to_fll()
        again = Engine.from_fll_text(text)
        assert again.to_fll() == text
    x = np.linspace(0.0, 1.0, 5 * 11).reshape(11, 5)
    np.testing.assert_array_equal(
        Engine.from_fll_text(engine.to_fll()).evaluate_batch(x).rule_strengths,
        engine.evaluate_batch(x).rule_strengths,
    )


def test_defuzzify_weighted_average(engine: Engine) -> None:
    # The peer-check output is singletons at 0.2, 0.4, 0.6, 0.8 with WeightedAverage.
    assert engine.defuzzify([0.0, 0.5, 0.0, 0.5]) == pytest.approx(0.6, abs=1e-15)
    assert math.isnan(engine.defuzzify([0.0, 0.0, 0.0, 0.0]))
    e = engine.evaluate([0.1, 0.7, 0.5, 0.3, 0.2])
    assert engine.defuzzify(e.term_degrees) == pytest.approx(0.4, abs=1e-15)
    with pytest.raises(ConfigError, match="term_degrees"):
        engine.defuzzify([0.5, 0.5])


def test_defuzzify_centroid_and_default(fll_text: str) -> None:
    text = (
        fll_text.replace("defuzzifier: WeightedAverage", "defuzzifier: Centroid 1000")
        .replace("default: nan", "default: 0.9")
        .replace("term: PT Constant 0.200", "term: PT Triangle 0.0 0.2 0.4")
        .replace("term: OA Constant 0.400", "term: OA Triangle 0.2 0.4 0.6")
    )
    engine = Engine.from_fll_text(text)
    assert engine.defuzzify([1.0, 0.0, 0.0, 0.0]) == pytest.approx(0.2, abs=1e-9)
    assert engine.defuzzify([0.5, 0.5, 0.0, 0.0]) == pytest.approx(0.3, abs=1e-9)
    assert engine.defuzzify([0.0, 0.0, 0.0, 0.0]) == 0.9


def test_nothing_firing_is_decision_zero(engine: Engine) -> None:
    e = engine.evaluate([0.5, 0.0, 0.0, 0.0, 0.0])
    assert e.decision == 0
    assert not e.term_degrees.any()


@settings(max_examples=50, deadline=None)
@given(arrays(np.float64, st.tuples(st.integers(0, 30), st.just(5)), elements=st.floats(-0.5, 1.5)))
def test_batch_equals_loop_of_singles(x: np.ndarray[Any, np.dtype[np.float64]]) -> None:
    engine = Engine.from_fll(fuzzy_dir() / "peer-check.fll")
    batch = engine.evaluate_batch(x)
    assert batch.term_degrees.shape == (len(x), 4)
    assert batch.rule_strengths.shape == (len(x), 7)
    assert batch.decisions.shape == (len(x),)
    for i, row in enumerate(x):
        e = engine.evaluate(row)
        np.testing.assert_array_equal(batch.term_degrees[i], e.term_degrees)
        np.testing.assert_array_equal(batch.rule_strengths[i], e.rule_strengths)
        assert batch.decisions[i] == e.decision
    assert ((batch.term_degrees >= 0.0) & (batch.term_degrees <= 1.0)).all()
    assert ((batch.rule_strengths >= 0.0) & (batch.rule_strengths <= 1.0)).all()


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6), min_size=5, max_size=5))
def test_degrees_in_unit_interval(x: list[float]) -> None:
    engine = Engine.from_fll(fuzzy_dir() / "peer-check.fll")
    e = engine.evaluate(x)
    assert all(0.0 <= d <= 1.0 for d in e.term_degrees)
    assert all(0.0 <= s <= 1.0 for s in e.rule_strengths)
    assert 0 <= e.decision < len(e.terms)


def test_lock_range_clamps_only_when_set(fll_text: str) -> None:
    point = [1.5, 0.0, 0.0, 0.0, 0.0]  # PA beyond its range: VH is 0 unless clamped to 1
    text = fll_text.replace("then BH is OA\n", "then BH is OA\n  rule: if PA is VH then BH is RP\n", 1)
    unlocked = Engine.from_fll_text(text)
    assert unlocked.evaluate(point).rule_strengths[1] == 0.0
    locked = Engine.from_fll_text(text.replace("lock-range: false", "lock-range: true", 1))
    assert locked.evaluate(point).rule_strengths[1] == 1.0


def test_nan_is_a_config_error_naming_the_variable(engine: Engine) -> None:
    with pytest.raises(ConfigError, match=r"^SD = NaN"):
        engine.evaluate([0.1, 0.2, math.nan, 0.3, 0.4])
    with pytest.raises(ConfigError, match=r"^TL = NaN"):
        engine.evaluate({"PA": 0.1, "SI": 0.2, "SD": 0.3, "DS": 0.4, "TL": math.nan})
    x = np.zeros((4, 5))
    x[2, 1] = math.nan
    with pytest.raises(ConfigError, match=r"^SI = NaN.*row 2"):
        engine.evaluate_batch(x)


def test_bad_points_are_config_errors(engine: Engine) -> None:
    with pytest.raises(ConfigError, match="missing input variable"):
        engine.evaluate({"PA": 0.1})
    with pytest.raises(ConfigError, match="unknown input variable"):
        engine.evaluate({"PA": 0.1, "SI": 0.2, "SD": 0.3, "DS": 0.4, "TL": 0.5, "XX": 1.0})
    with pytest.raises(ConfigError, match=re.escape("expected shape (5,)")):
        engine.evaluate([0.1, 0.2])
    with pytest.raises(ConfigError, match=re.escape("expected shape (n, 5)")):
        engine.evaluate_batch(np.zeros((3, 4)))


@pytest.mark.parametrize(
    ("edit", "line", "reason"),
    [
        (("term: M Triangle 0.300 0.500 0.700", "term: M Triangle 0.300 0.500"), 13, "expected Triangle"),
        (("enabled: true", "enabled: yes"), 8, "expected true or false"),
        (("range: 0.000 1.000", "range: 0.000"), 9, "expected `range: min max`"),
        (("if PA is VL and SI is H", "if PQ is VL and SI is H"), 75, "unknown input variable PQ"),
        (("if PA is VL and SI is H", "if PA is XL and SI is H"), 75, "unknown term XL of PA"),
        (("if PA is VL and SI is H", "if PA is VL SI is H"), 75, "expected `then`"),
    ],
)
def test_malformed_fll_names_the_line(fll_text: str, edit: tuple[str, str], line: int, reason: str) -> None:
    text = fll_text.replace(edit[0], edit[1], 1)
    assert text != fll_text
    with pytest.raises(ConfigError, match=rf"^line {line} = .*{re.escape(reason)}"):
        Engine.from_fll_text(text)


def test_missing_file_is_a_config_error_naming_the_path(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"^path = .*absent\.fll: cannot read the FLL file"):
        Engine.from_fll(tmp_path / "absent.fll")


MONOTONE_FLL = """Engine: monotone
InputVariable: A
  range: 0.000 1.000
  term: RISE Ramp 0.100 0.900
  term: PEAK Triangle 0.000 1.000 1.000
InputVariable: B
  range: 0.000 1.000
  term: RISE Ramp 0.200 0.700
  term: HIGH Trapezoid 0.300 0.600 1.000 1.000
OutputVariable: Y
  range: 0.000 1.000
  term: LOW Constant 0.000
  term: MID Constant 0.500
  term: TOP Constant 1.000
RuleBlock: rules
  conjunction: {conjunction}
  disjunction: Maximum
  rule: if A is RISE and B is RISE then Y is LOW
  rule: if A is PEAK and B is HIGH then Y is MID with 0.8
  rule: if (A is RISE or B is HIGH) and A is PEAK then Y is TOP
"""


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(["Minimum", "AlgebraicProduct"]),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
    st.booleans(),
)
def test_raising_an_antecedent_membership_never_lowers_a_rule_strength(
    conjunction: str, low: float, high: float, other: float, raise_a: bool
) -> None:
    # Every term of this controller rises with its input, so a larger input raises each
    # antecedent's membership; without NOT, no rule's strength may fall.
    engine = Engine.from_fll_text(MONOTONE_FLL.replace("{conjunction}", conjunction))
    low, high = sorted((low, high))
    before = [low, other] if raise_a else [other, low]
    after = [high, other] if raise_a else [other, high]
    s0 = engine.evaluate(np.array(before)).rule_strengths
    s1 = engine.evaluate(np.array(after)).rule_strengths
    assert (s1 >= s0).all(), (before, after, s0, s1)
    assert ((s1 >= 0.0) & (s1 <= 1.0)).all()
