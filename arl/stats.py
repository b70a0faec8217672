"""Summary statistics for evaluation tables: mean, sample std, 95% t confidence half-width; and the
aggregates of multi-seed results (interquartile mean, stratified bootstrap CIs, Welch's t test)."""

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


def iqm(values: np.ndarray | Sequence[float]) -> float:
    """Interquartile mean: the mean of the middle 50% of all values (rliable's robust aggregate;
    Agarwal et al. 2021), over every entry of ``values`` of any shape."""
    x = np.asarray(values, dtype=float).ravel()
    if x.size == 0:
        return math.nan
    return float(stats.trim_mean(x, 0.25))


def stratified_bootstrap_ci(scores: np.ndarray, statistic=iqm, n_boot: int = 10_000, confidence: float = 0.95,
                            seed: int = 0) -> tuple[float, float]:
    """Percentile CI of ``statistic`` over a ``(runs, tasks)`` score matrix (runs: training seeds or
    episodes; tasks: scenarios), resampling runs with replacement within each task independently,
    as rliable's stratified bootstrap does. ``statistic`` maps a ``(runs, tasks)`` matrix to a number."""
    x = np.asarray(scores, dtype=float)
    if x.ndim != 2 or x.shape[0] < 1:
        raise ValueError(f"scores: a (runs, tasks) matrix, got shape {x.shape}")
    rng = np.random.default_rng(seed)
    runs, tasks = x.shape
    draws = rng.integers(runs, size=(n_boot, runs, tasks))
    values = np.array([statistic(np.take_along_axis(x, d, axis=0)) for d in draws])
    alpha = 100 * (1 - confidence) / 2
    lo, hi = np.percentile(values, [alpha, 100 - alpha])
    return float(lo), float(hi)


def welch_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Welch's unequal-variance t test of mean(a) against mean(b): (t statistic, two-sided p)."""
    res = stats.ttest_ind(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_var=False)
    return float(res.statistic), float(res.pvalue)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm–Bonferroni adjusted p-values (same order; NaNs stay NaN and do not count as tests): an
    ablation compares several variants with one reference, so each p is adjusted for the family."""
    p = np.asarray(pvalues, dtype=float)
    tested = np.flatnonzero(~np.isnan(p))
    out = np.full(len(p), np.nan)
    running = 0.0
    for rank, i in enumerate(tested[np.argsort(p[tested], kind="stable")]):
        running = max(running, min(1.0, (len(tested) - rank) * p[i]))
        out[i] = running
    return out.tolist()
