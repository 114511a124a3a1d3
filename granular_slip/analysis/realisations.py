"""Two flows compared by the scatter between their independent realisations.

A flow measured in one run carries the batch errors of that run, which understate the scatter
between runs of the same flow (another deposit, or the same deposit perturbed). Two engines or two
settings are compared here by their realisations: each group's mean, the standard deviation between
its realisations, and Welch's test of the difference of the means. The difference is resolved when
|t| exceeds the two-sided quantile of Student's t at Welch's degrees of freedom; that quantile times
the standard error is the smallest difference the design resolves.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

#: Confidence of the two-sided test.
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Group:
    """Mean, sample standard deviation (NaN for one realisation) and number of realisations."""

    mean: float
    sd: float
    n: int


@dataclass(frozen=True)
class Difference:
    """second - first of two groups' means, its standard error, Welch's t and degrees of freedom,
    the smallest resolvable difference and whether this one is resolved (None: a group has fewer
    than two realisations, so no scatter to test against)."""

    difference: float
    error: float
    t: float
    freedom: float
    resolvable: float
    resolved: bool | None


def group(values):
    """:class:`Group` of a quantity's values over realisations, array_like of shape (n,)."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        raise ValueError("a group needs at least one realisation")
    sd = float(values.std(ddof=1)) if values.size > 1 else math.nan
    return Group(float(values.mean()), sd, int(values.size))


def welch(first, second, *, confidence=CONFIDENCE):
    """:class:`Difference` of two :class:`Group` by Welch's unequal-variance t test."""
    difference = second.mean - first.mean
    if first.n < 2 or second.n < 2:
        return Difference(difference, math.nan, math.nan, math.nan, math.nan, None)
    v1, v2 = first.sd ** 2 / first.n, second.sd ** 2 / second.n
    error = math.sqrt(v1 + v2)
    if error == 0.0:
        return Difference(difference, 0.0, math.copysign(math.inf, difference) if difference else 0.0,
                          math.inf, 0.0, difference != 0.0)
    freedom = (v1 + v2) ** 2 / (v1 ** 2 / (first.n - 1) + v2 ** 2 / (second.n - 1))
    quantile = float(stats.t.ppf(0.5 + confidence / 2, freedom))
    t = difference / error
    return Difference(difference, error, t, freedom, quantile * error, bool(abs(t) > quantile))
