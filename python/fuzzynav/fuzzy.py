r"""The fuzzy controller's engine: fuzzylite-language rule files, single and batch evaluation.

``Engine.from_fll(path)`` reads a controller; ``Engine.evaluate(x)`` returns every output
term's activation degree, every rule's firing strength and the decision (the
highest-activated output term, ties to the earliest); ``Engine.evaluate_batch(X)`` does the
same for the rows of an (n, n_inputs) array without holding the GIL.

The paper's controller (SPEC §8) ships with the package: ``load_rulebase("paper")`` is the
default reading of its seven rules, and ``RULEBASES`` names the variant readings of the rules
the OCR garbled, each a separate FLL file in ``fuzzynav/rulebases/``.

Example:
    >>> from fuzzynav.fuzzy import Engine, load_rulebase
    >>> engine = Engine.from_fll_text(
    ...     "Engine: e\nInputVariable: A\n  range: 0 1\n  term: L Ramp 1 0\n"
    ...     "OutputVariable: Y\n  range: 0 1\n  term: P Constant 0\n  term: Q Constant 1\n"
    ...     "RuleBlock: r\n  rule: if A is any then Y is P with 0.5\n  rule: if A is L then Y is Q\n"
    ... )
    >>> engine.terms[engine.evaluate({"A": 0.25}).decision]
    'Q'
    >>> paper = load_rulebase("paper")
    >>> paper.terms[paper.evaluate({"PA": 0.5, "SI": 0, "SD": 0, "DS": 1, "TL": 5}).decision]
    'OA'
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from fuzzynav._fuzzynav import BatchEvaluation, ConfigError, Engine, Evaluation

__all__ = ["RULEBASES", "BatchEvaluation", "Engine", "Evaluation", "load_rulebase", "rulebase_path"]

RULEBASES: tuple[str, ...] = ("paper", "paper-r1-pa-low", "paper-r1-si-difficult", "paper-r2-oa")
"""The shipped rulebases: the paper's default reading first, then the variant readings."""


def rulebase_path(name: str) -> Path:
    """The FLL file of the shipped rulebase ``name`` (one of ``RULEBASES``).

    Raises:
        ConfigError: ``name`` is not a shipped rulebase.
    """
    if name not in RULEBASES:
        raise ConfigError(
            f"rulebase = {name!r}: not a shipped rulebase (expected one of {', '.join(RULEBASES)})"
        )
    return Path(str(resources.files("fuzzynav") / "rulebases" / f"{name}.fll"))


def load_rulebase(rulebase: str | os.PathLike[str] = "paper") -> Engine:
    """The engine of a shipped rulebase by name (``RULEBASES``), or of an FLL file by path.

    Raises:
        ConfigError: neither a shipped name nor a readable FLL file, or a malformed file.
    """
    if isinstance(rulebase, str) and rulebase in RULEBASES:
        return Engine.from_fll(rulebase_path(rulebase))
    path = Path(rulebase)
    if not path.is_file():
        shipped = ", ".join(RULEBASES)
        raise ConfigError(
            f"rulebase = {str(rulebase)!r}: neither a shipped rulebase ({shipped}) nor an FLL file"
        )
    return Engine.from_fll(path)
