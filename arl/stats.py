"""Summary statistics for evaluation tables: mean, sample std, 95% t confidence half-width."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from scipy import stats


def mean_std_ci(values: Sequence[float]) -> tuple[float, float, float]:
    """(mean, sample std, half-width of the 95% t confidence interval); NaN for no values,
    std and CI 0 for one value."""
    x = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    if x.size == 1:
        return float(x[0]), 0.0, 0.0
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.975, x.size - 1) * std / math.sqrt(x.size))
    return float(x.mean()), std, half


def censored_tct(tct: Sequence[float], success: Sequence[float], time_limit: Sequence[float]) -> list[float]:
    """Completion times where a failed episode counts at its time limit."""
    return [t if s else lim for t, s, lim in zip(tct, success, time_limit)]
