"""Welch's comparison of two groups of realisations, against scipy's own test."""
import math

import numpy as np
import pytest
from scipy import stats

from granular_slip.analysis.realisations import group, welch


def test_welch_matches_scipy():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 0.02, 6), rng.normal(1.05, 0.05, 4)
    d = welch(group(a), group(b))
    reference = stats.ttest_ind(b, a, equal_var=False)
    assert d.t == pytest.approx(reference.statistic, rel=1e-12)
    # scipy's p-value and ours agree on resolution at 95 %
    assert d.resolved == (reference.pvalue < 0.05)
    # the smallest resolvable difference is where |t| meets the quantile
    assert d.resolvable == pytest.approx(stats.t.ppf(0.975, d.freedom) * d.error, rel=1e-12)
    assert d.difference == pytest.approx(b.mean() - a.mean(), rel=1e-12)


def test_one_realisation_has_no_scatter_to_test_against():
    g = group([1.2])
    assert g.n == 1 and math.isnan(g.sd)
    d = welch(g, group([1.0, 1.1, 1.05]))
    assert d.resolved is None and math.isnan(d.error)
    assert d.difference == pytest.approx(1.05 - 1.2)


def test_identical_groups_are_not_resolved_and_separated_ones_are():
    same = group([1.0, 1.1, 0.9])
    assert welch(same, same).resolved is False
    assert welch(group([1.0, 1.01, 0.99]), group([2.0, 2.01, 1.99])).resolved is True
    with pytest.raises(ValueError, match="at least one"):
        group([])
