"""The MATLAB `.fis` reader through the Python API: the peer cross-check, FIS vs FLL, bad files."""

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzzynav import ConfigError
from fuzzynav.fuzzy import Engine


def fuzzy_dir() -> Path:
    """shared/reference/fuzzy beside the repository (FUZZYNAV_SHARED overrides shared/)."""
    env = os.environ.get("FUZZYNAV_SHARED")
    root = Path(env) if env else Path(__file__).resolve().parents[2] / "shared"
    return root / "reference" / "fuzzy"


@pytest.fixture(scope="module")
def expected() -> dict[str, Any]:
    data: dict[str, Any] = json.loads((fuzzy_dir() / "peer-check-expected.json").read_text())
    return data


@pytest.fixture(scope="module")
def fis_engine() -> Engine:
    return Engine.from_fis(fuzzy_dir() / "peer-check.fis")


@pytest.fixture(scope="module")
def fll_engine() -> Engine:
    return Engine.from_fll(fuzzy_dir() / "peer-check.fll")


def test_fis_describes_itself(fis_engine: Engine) -> None:
    assert fis_engine.name == "fuzzynav"
    assert fis_engine.inputs == ("PA", "SI", "SD", "DS", "TL")
    assert fis_engine.output == "BH"
    assert fis_engine.terms == ("PT", "OA", "RP", "LO")
    assert fis_engine.n_rules == 7


def test_fis_reproduces_the_reference(fis_engine: Engine, expected: dict[str, Any]) -> None:
    inputs = expected["reference_inputs"]["random"] + expected["reference_inputs"]["edge"]
    assert len(inputs) == 28
    for i, x in enumerate(inputs):
        e = fis_engine.evaluate(x)
        np.testing.assert_allclose(
            e.rule_strengths, expected["expected"]["rule_strengths"][i], rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            e.term_degrees, expected["expected"]["term_strengths"][i], rtol=0, atol=1e-12
        )


def test_fis_and_fll_engines_agree(fis_engine: Engine, fll_engine: Engine) -> None:
    rng = np.random.default_rng(4)
    x = rng.uniform(-0.1, 1.1, size=(5000, 5))
    x[:100] = np.round(x[:100], 1)  # breakpoints
    a = fis_engine.evaluate_batch(x)
    b = fll_engine.evaluate_batch(x)
    np.testing.assert_allclose(a.rule_strengths, b.rule_strengths, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a.term_degrees, b.term_degrees, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(a.decisions, b.decisions)
    for row in x[:50]:
        ea, eb = fis_engine.evaluate(row), fll_engine.evaluate(row)
        assert fis_engine.defuzzify(ea.term_degrees) == pytest.approx(
            fll_engine.defuzzify(eb.term_degrees), abs=1e-15, nan_ok=True
        )


def test_missing_file_names_the_path(tmp_path: Path) -> None:
    path = tmp_path / "nope.fis"
    with pytest.raises(ConfigError, match=re.escape(str(path))):
        Engine.from_fis(path)


def test_malformed_file_names_the_line(tmp_path: Path) -> None:
    text = (fuzzy_dir() / "peer-check.fis").read_text()
    bad = text.replace("MF2='L':'trimf',[0.100 0.300 0.500]", "MF2='L':'trimf',[0.100 0.300]", 1)
    path = tmp_path / "bad.fis"
    path.write_text(bad)
    with pytest.raises(ConfigError, match=r"line 21 .*expected trimf with 3 parameters"):
        Engine.from_fis(path)
    path.write_text(text.replace("1.000 4.000 0.000 0.000 0.000 ,", "1.000 4.000 0.000 0.000 ,", 1))
    with pytest.raises(ConfigError, match=r"line \d+ .*expected 5 antecedent indices"):
        Engine.from_fis(path)
