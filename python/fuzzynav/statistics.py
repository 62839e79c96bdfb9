"""Confidence intervals for the experiment's tables: scipy's bootstrap, seeded."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["bootstrap_mean_ci"]


def bootstrap_mean_ci(
    values: ArrayLike, *, seed: int, confidence: float = 0.95, resamples: int = 9999
) -> tuple[float, float]:
    """The bias-corrected and accelerated (BCa) bootstrap interval of the mean of ``values``.

    The resampling draws from ``numpy.random.default_rng(seed)``, so the same values and seed
    give the same interval. With fewer than two values there is no interval: (nan, nan). When
    all values are equal the interval is that value (the bootstrap distribution is a point).
    """
    # scipy.stats takes over a second to import; a sweep needs it only for its tables.
    from scipy.stats import bootstrap

    data = np.asarray(values, dtype=np.float64).ravel()
    if data.size < 2:
        return (math.nan, math.nan)
    if np.ptp(data) == 0.0:
        return (float(data[0]), float(data[0]))
    result = bootstrap(
        (data,),
        np.mean,
        n_resamples=resamples,
        confidence_level=confidence,
        method="BCa",
        rng=np.random.default_rng(seed),
    )
    interval = result.confidence_interval
    return (float(interval.low), float(interval.high))
