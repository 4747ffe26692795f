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
    mean = float(x.mean())
    if n == 1 or float(x.max()) == float(x.min()):
        return Estimate(mean, mean, mean, n)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(resamples, n))
    means = x[idx].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha])
    # Clip against floating-point rounding: the interval never leaves [min, max].
    lo = float(np.clip(low, x.min(), x.max()))
    hi = float(np.clip(high, x.min(), x.max()))
    return Estimate(mean, min(lo, hi), max(lo, hi), n)
