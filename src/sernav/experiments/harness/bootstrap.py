"""Percentile bootstrap confidence intervals of a mean over episodes (pure functions)."""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Resamples per interval: the percentile end points move by well under 0.5 points of SR
#: between seeds at this count, below the one decimal the tables print.
RESAMPLES = 2000
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    mean: float
    low: float
    high: float
    n: int


def stable_seed(text: str) -> int:
    """A seed from a name that is the same in every process (unlike ``hash(str)``)."""
    return zlib.crc32(text.encode("utf-8"))


def bootstrap_mean(
    values: Sequence[float],
    *,
    seed: int,
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
) -> Estimate:
    """Mean of ``values`` with a percentile bootstrap interval (resampling episodes).

    Deterministic for a given ``seed``. Empty input gives NaNs with ``n = 0``; a single
    value (or all equal) gives a zero-width interval at the mean.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence {confidence} is not in (0, 1)")
    x = np.asarray(values, dtype=np.float64)
    n = int(x.size)
    if n == 0:
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    lo_x, hi_x = float(x.min()), float(x.max())
    # Clip against floating-point rounding: neither the mean nor the interval leaves
    # [min, max] (the mean of three equal floats can come out one ulp below them).
    mean = float(np.clip(x.mean(), lo_x, hi_x))
    if lo_x == hi_x:
        return Estimate(lo_x, lo_x, lo_x, n)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    means = x[idx].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha])
    lo = float(np.clip(low, lo_x, hi_x))
    hi = float(np.clip(high, lo_x, hi_x))
    return Estimate(mean, min(lo, hi), max(lo, hi), n)
