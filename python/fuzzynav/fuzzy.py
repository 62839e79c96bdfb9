r"""The fuzzy controller's engine: fuzzylite-language rule files, single and batch evaluation.

``Engine.from_fll(path)`` reads a controller; ``Engine.evaluate(x)`` returns every output
term's activation degree, every rule's firing strength and the decision (the
highest-activated output term, ties to the earliest); ``Engine.evaluate_batch(X)`` does the
same for the rows of an (n, n_inputs) array without holding the GIL.

Example:
    >>> from fuzzynav.fuzzy import Engine
    >>> engine = Engine.from_fll_text(
    ...     "Engine: e\nInputVariable: A\n  range: 0 1\n  term: L Ramp 1 0\n"
    ...     "OutputVariable: Y\n  range: 0 1\n  term: P Constant 0\n  term: Q Constant 1\n"
    ...     "RuleBlock: r\n  rule: if A is any then Y is P with 0.5\n  rule: if A is L then Y is Q\n"
    ... )
    >>> engine.terms[engine.evaluate({"A": 0.25}).decision]
    'Q'
"""

from fuzzynav._fuzzynav import BatchEvaluation, Engine, Evaluation

__all__ = ["BatchEvaluation", "Engine", "Evaluation"]
