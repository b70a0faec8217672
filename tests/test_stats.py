"""The aggregate statistics of multi-seed results, on hand-made data with known answers."""

import math

import numpy as np
import pytest
from scipy import stats

from arl.stats import holm, iqm, stratified_bootstrap_ci, welch_test


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.arange(1, 9)) == 4.5  # mean of 3, 4, 5, 6
    assert iqm([[1, 2, 3, 4], [5, 6, 7, 800]]) == 4.5  # any shape; the outlier is trimmed
    assert iqm([2.0]) == 2.0 and math.isnan(iqm([]))


def test_stratified_bootstrap_resamples_runs_within_each_task():
    constant = np.array([[1.0, 5.0], [1.0, 5.0], [1.0, 5.0]])
    assert stratified_bootstrap_ci(constant, n_boot=200) == (iqm(constant), iqm(constant))
    rng = np.random.default_rng(1)
    x = np.stack([rng.random(10), 10 + rng.random(10)], axis=1)  # task 0 in [0, 1), task 1 in [10, 11)
    lo, hi = stratified_bootstrap_ci(x, statistic=lambda m: m[:, 0].mean(), n_boot=500)
    assert 0 <= lo < hi < 1  # task 0's runs never mix with task 1's
    one = rng.normal(3.0, 1.0, size=(40, 1))  # one task: the ordinary percentile bootstrap of the mean
    lo, hi = stratified_bootstrap_ci(one, statistic=np.mean, n_boot=20_000)
    ref = stats.bootstrap((one[:, 0],), np.mean, n_resamples=20_000, method="percentile", random_state=0).confidence_interval
    assert lo == pytest.approx(ref.low, abs=0.03) and hi == pytest.approx(ref.high, abs=0.03)
    assert stratified_bootstrap_ci(one, statistic=np.mean, seed=4) == stratified_bootstrap_ci(one, statistic=np.mean, seed=4)
    with pytest.raises(ValueError, match=r"scores: a \(runs, tasks\) matrix"):
        stratified_bootstrap_ci(np.ones(3))


def test_welch_test_matches_the_formula():
    a, b = [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0, 10.0]
    va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
    t = (np.mean(a) - np.mean(b)) / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    got_t, got_p = welch_test(a, b)
    assert got_t == pytest.approx(t) and got_p == pytest.approx(2 * stats.t.sf(abs(t), df))


def test_holm_adjusts_each_p_for_the_family_and_keeps_the_order():
    # sorted 0.01, 0.03, 0.04 -> 3 x 0.01, 2 x 0.03, max(0.06, 1 x 0.04); NaN is no test
    assert holm([0.04, float("nan"), 0.01, 0.03]) == pytest.approx([0.06, float("nan"), 0.03, 0.06], nan_ok=True)
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])  # capped at 1
    assert holm([]) == []
