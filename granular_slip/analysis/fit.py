"""The slip law of the letter: v_slip / (gamma_dot_w d) = A (r / (1 - r))^B, r = mu_w / mu_pw.

Fitting. ``y = A x^B`` with ``x = r / (1 - r)`` is fitted by nonlinear least
squares in linear space, ``min sum (y_i - A x_i^B)^2``, with
`scipy.optimize.curve_fit` (Levenberg-Marquardt), started from the exact
least-squares line through ``(log x, log y)``. With ``log_space=True`` that line
is the answer: ``min sum (log y_i - log A - B log x_i)^2``, which weighs every
point by its relative rather than its absolute error. The two agree on exact
data; on noisy data the linear fit is pulled by the largest slip numbers (those
near r = 1), the logarithmic one is not.

Intervals. 95 % percentile bootstrap: ``n_bootstrap`` resamples of the points
with replacement (a seeded `numpy.random.Generator`), each refitted the same
way; the 2.5 and 97.5 percentiles of the refitted A and B. A resample with
fewer than two distinct x cannot fix two parameters: it is discarded and drawn
again (rare beyond a handful of points). With few points the interval is only
the spread of fits through subsets of the same points (3 points give at most 4
distinct fits): below :data:`FEW_POINTS` it understates the uncertainty, and
the report says so beside such a fit.

Goodness of fit. The published fit is unweighted (``errors`` weights it), but each run's
slip number has a standard error by batch means (``slip_number_sem``,
:mod:`granular_slip.chute_run`); `reduced_chi_square` of the fitted law against them says
whether the points scatter about it more than their own noise. The errors are themselves
estimates from a few batches, so that under the law each term (residual / error)^2 is t^2
with ``SLIP_BATCHES - 1`` degrees of freedom: the reduced chi^2 is then about 2 (for 5
batches), not 1, and heavy tailed; `chi_square_bound` gives its 95 % quantile.

Selecting runs. A run of ``runs.csv`` (see :mod:`granular_slip.campaign`)
enters a fit when it is steady and flowing (:mod:`granular_slip.analysis.steady`)
and its point lies where the law is defined, 0 < r < 1 and slip number > 0, and
it is not the same trajectory as a run already taken (:data:`TRAJECTORY_COLUMNS`:
the letter's rho_p = 5000 and 10000 differ by a factor 2, exact in binary, so
those two runs are one flow, bit for bit, and count once);
`partition_runs` says why each other run is left out, so figures can draw it.
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit

from granular_slip.campaign import PRESETS, read_rows
from granular_slip.chute_run import SLIP_BATCHES

#: Columns equal, bit for bit, in two rows that are one trajectory in units of d, sqrt(d / g) and
#: rho_p: runs whose rho_p differ by a power of two or g by a power of four (the time step goes as
#: 1/sqrt(g)), which scales every number exactly. Two chaotic flows that are not the same never
#: agree in all of them.
TRAJECTORY_COLUMNS = ("shape", "elliptic_factor", "mu_pw", "angle_deg", "height", "length", "slip_number", "mu_w",
                      "steps", "unconverged_steps", "iterations_mean")
#: The start of the reason `partition_runs` gives a run left out as the twin of another.
SAME_TRAJECTORY = "the same trajectory as"
#: The letter's best fits, (A, B) by shape, quoted for comparison (not fitted here).
LETTER_SLIP_LAWS = {"elongated": (2.2, 0.42), "regular": (4.23, 0.33)}
#: How close a fit must come to the letter's to reproduce it: A within this
#: relative difference, B within this absolute difference.
LETTER_TOLERANCE_A, LETTER_TOLERANCE_B = 0.15, 0.05
#: Probability of the bootstrap intervals.
CONFIDENCE = 0.95
#: Quantile of the reduced chi^2 that a law holding within the errors stays below (`chi_square_bound`).
CHI2_QUANTILE = 0.95
#: Below this many points a bootstrap interval is the spread of a few subset fits, not a confidence interval.
FEW_POINTS = 5
#: Draws of degenerate resamples allowed, as a multiple of n_bootstrap, before giving up.
_MAX_DRAWS_FACTOR = 20


def letter_agreement(shape, A, B):
    """How a fit (A, B) of ``shape`` compares with the letter's.

    Parameters
    ----------
    shape : {"elongated", "regular"}
    A, B : float

    Returns
    -------
    dict
        ``A_difference`` (relative, A / A_letter - 1), ``B_difference`` (B - B_letter) and
        ``reproduced``: both within :data:`LETTER_TOLERANCE_A` and :data:`LETTER_TOLERANCE_B`.

    Examples
    --------
    >>> agreement = letter_agreement("elongated", 2.4, 0.40)
    >>> round(agreement["A_difference"], 3), round(agreement["B_difference"], 3), agreement["reproduced"]
    (0.091, -0.02, True)
    """
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    a_difference, b_difference = A / letter_A - 1.0, B - letter_B
    return {"A_difference": a_difference, "B_difference": b_difference,
            "reproduced": bool(abs(a_difference) <= LETTER_TOLERANCE_A and abs(b_difference) <= LETTER_TOLERANCE_B)}


def slip_law(ratio, A, B):
    """The slip number A (r / (1 - r))^B of the letter.

    Parameters
    ----------
    ratio : float or ndarray
        r = mu_w / mu_pw, in (0, 1).
    A, B : float
        Prefactor and exponent.

    Returns
    -------
    float or ndarray
        v_slip / (gamma_dot_w d).

    Examples
    --------
    >>> round(float(slip_law(0.5, 2.2, 0.42)), 12)
    2.2
    """
    ratio = np.asarray(ratio, dtype=np.float64)
    return A * (ratio / (1.0 - ratio)) ** B


@dataclass(frozen=True, eq=False)
class SlipLawFit:
    """A fit of the slip law and its bootstrap intervals.

    Attributes
    ----------
    A, B : float
        Best-fit prefactor and exponent.
    A_ci, B_ci : ndarray of shape (2,)
        95 % percentile-bootstrap intervals (NaN when ``n_bootstrap`` = 0).
    residuals : ndarray of shape (n_points,)
        ``y - A x^B`` (linear space) or ``log y - log(A x^B)`` (``log_space``), in input order.
    n_points : int
        Number of points fitted.
    n_bootstrap : int
        Number of bootstrap refits behind the intervals.
    method : str
        One-line description of the estimator and the intervals.
    """

    A: float
    B: float
    A_ci: np.ndarray
    B_ci: np.ndarray
    residuals: np.ndarray
    n_points: int
    n_bootstrap: int
    method: str

    def predict(self, ratio):
        """The fitted slip number at ``ratio`` (see `slip_law`)."""
        return slip_law(ratio, self.A, self.B)


def _validated(ratio, slip_number):
    ratio = np.asarray(ratio, dtype=np.float64)
    slip_number = np.asarray(slip_number, dtype=np.float64)
    if ratio.ndim != 1 or slip_number.shape != ratio.shape:
        raise ValueError(f"fit_slip_law: ratio and slip_number must be 1-D of one length, got shapes "
                         f"{ratio.shape} and {slip_number.shape}")
    if ratio.shape[0] < 3:
        raise ValueError(f"fit_slip_law: at least 3 points are needed to fit A and B, got {ratio.shape[0]}")
    bad = ~(np.isfinite(ratio) & (ratio > 0) & (ratio < 1))
    if np.any(bad):
        raise ValueError(f"fit_slip_law: ratio mu_w/mu_pw must be in (0, 1), got {ratio[bad][0]!r} "
                         f"at index {int(np.flatnonzero(bad)[0])}")
    bad = ~(np.isfinite(slip_number) & (slip_number > 0))
    if np.any(bad):
        raise ValueError(f"fit_slip_law: slip_number must be finite and > 0, got {slip_number[bad][0]!r} "
                         f"at index {int(np.flatnonzero(bad)[0])}")
    return ratio, slip_number


def _log_line(x, y):
    """(A, B) of the least-squares line log y = log A + B log x."""
    B, log_A = np.polyfit(np.log(x), np.log(y), 1)
    return float(math.exp(log_A)), float(B)


def _power(x, A, B):
    return A * x ** B


def _estimate(x, y, log_space, errors=None):
    A, B = _log_line(x, y)
    if log_space:
        return A, B
    (A, B), _ = curve_fit(_power, x, y, p0=(A, B), sigma=errors, xtol=1e-12, ftol=1e-12, maxfev=10000)
    return float(A), float(B)


def fit_slip_law(ratio, slip_number, *, n_bootstrap=2000, seed=0, log_space=False, errors=None):
    """Fit v_slip / (gamma_dot_w d) = A (r / (1 - r))^B (method in the module docstring).

    Parameters
    ----------
    ratio : array_like of shape (n_points,)
        r = mu_w / mu_pw, each in (0, 1).
    slip_number : array_like of shape (n_points,)
        v_slip / (gamma_dot_w d), each finite and > 0.
    n_bootstrap : int
        Bootstrap resamples for the intervals, >= 0 (0: no intervals, NaN).
    seed : int
        Seed of the resampling generator.
    log_space : bool
        Least squares on log y instead of y.
    errors : array_like of shape (n_points,), optional
        Standard errors of the slip numbers, each finite and > 0: weighted least squares on y,
        min sum ((y_i - A x_i^B) / errors_i)^2 (not with ``log_space``). Default: unweighted.

    Returns
    -------
    SlipLawFit

    Raises
    ------
    ValueError
        Fewer than 3 points, r outside (0, 1), a slip number <= 0 or not
        finite, arrays of different shapes, n_bootstrap < 0, errors not > 0 or
        given with ``log_space``.

    Examples
    --------
    >>> import numpy as np
    >>> r = np.array([0.3, 0.5, 0.7, 0.9])
    >>> fit = fit_slip_law(r, slip_law(r, 2.2, 0.42), n_bootstrap=0)
    >>> round(fit.A, 8), round(fit.B, 8)
    (2.2, 0.42)
    """
    x_ratio, y = _validated(ratio, slip_number)
    if isinstance(n_bootstrap, bool) or int(n_bootstrap) != n_bootstrap or n_bootstrap < 0:
        raise ValueError(f"fit_slip_law: n_bootstrap must be an integer >= 0, got {n_bootstrap!r}")
    if errors is not None:
        errors = np.asarray(errors, dtype=np.float64)
        if log_space or errors.shape != y.shape or not np.all(np.isfinite(errors) & (errors > 0)):
            raise ValueError(f"fit_slip_law: errors must be finite and > 0, one per point, and only without "
                             f"log_space; got shape {errors.shape} (points: {y.shape}), log_space={log_space}")
    x = x_ratio / (1.0 - x_ratio)
    A, B = _estimate(x, y, log_space, errors)
    model = _power(x, A, B)
    residuals = np.log(y) - np.log(model) if log_space else y - model
    samples = _bootstrap(x, y, log_space, int(n_bootstrap), np.random.default_rng(seed), errors)
    tails = 100 * np.array([(1 - CONFIDENCE) / 2, (1 + CONFIDENCE) / 2])
    if samples.shape[0]:
        A_ci, B_ci = np.percentile(samples[:, 0], tails), np.percentile(samples[:, 1], tails)
    else:
        A_ci = B_ci = np.full(2, np.nan)
    space = ("log y (closed-form line in log-log)" if log_space else
             "y (scipy curve_fit, Levenberg-Marquardt" + (", weighted by 1/error^2)" if errors is not None else ")"))
    method = (f"least squares on {space}; {CONFIDENCE:.0%} percentile bootstrap over "
              f"{samples.shape[0]} resamples of the points (seed {seed})")
    return SlipLawFit(A=A, B=B, A_ci=A_ci, B_ci=B_ci, residuals=residuals, n_points=int(x.shape[0]),
                      n_bootstrap=int(samples.shape[0]), method=method)


def _bootstrap(x, y, log_space, n_bootstrap, rng, errors=None):
    """(n_bootstrap, 2) refitted (A, B) of resamples with replacement."""
    n = x.shape[0]
    samples = []
    draws = 0
    while len(samples) < n_bootstrap:
        draws += 1
        if draws > _MAX_DRAWS_FACTOR * n_bootstrap:
            raise ValueError(f"fit_slip_law: too many degenerate bootstrap resamples of {n} points "
                             "(fewer than two distinct ratios)")
        pick = rng.integers(0, n, n)
        if np.unique(x[pick]).shape[0] < 2:
            continue
        samples.append(_estimate(x[pick], y[pick], log_space, None if errors is None else errors[pick]))
    return np.array(samples, dtype=np.float64).reshape(-1, 2)


def wall_ratio(row):
    """mu_w / mu_pw of a runs.csv row (NaN if mu_pw <= 0)."""
    return row["mu_w"] / row["mu_pw"] if row["mu_pw"] > 0 else math.nan


def exclusion_reason(row, *, steady_only=True):
    """Why a runs.csv row cannot enter a slip-law fit, or None if it can.

    Parameters
    ----------
    row : dict
        A row of runs.csv (:func:`granular_slip.campaign.read_rows`).
    steady_only : bool
        Leave out runs that are not steady or not flowing.

    Returns
    -------
    str or None
    """
    if steady_only and row["steady"] is not True:
        return "not steady"
    if steady_only and row["flowing"] is not True:
        return "not flowing"
    ratio = wall_ratio(row)
    if not (math.isfinite(ratio) and 0 < ratio < 1):
        return "mu_w/mu_pw outside (0, 1)"
    slip = row["slip_number"]
    if not (isinstance(slip, float) and math.isfinite(slip) and slip > 0):
        return "slip number not > 0"
    return None


def select_rows(rows, *, shape=None, elliptic_factor=None):
    """The rows of one shape and elliptic factor (None: any)."""
    return [row for row in rows
            if (shape is None or row["shape"] == shape)
            and (elliptic_factor is None or row["elliptic_factor"] == elliptic_factor)]


def partition_runs(rows, *, shape=None, elliptic_factor=None, steady_only=True):
    """Split rows into those a fit uses and those it leaves out.

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv.
    shape : {"elongated", "regular"}, optional
    elliptic_factor : float, optional
    steady_only : bool
        See `exclusion_reason`.

    Returns
    -------
    fitted : list of dict
        Rows of that shape and factor that enter the fit.
    excluded : list of (dict, str)
        The other rows of that shape and factor, each with the reason.
    """
    fitted, excluded, seen = [], [], {}
    for row in select_rows(rows, shape=shape, elliptic_factor=elliptic_factor):
        reason = exclusion_reason(row, steady_only=steady_only)
        if reason is None:
            key = tuple(row[column] for column in TRAJECTORY_COLUMNS)
            if key in seen:
                reason = f"{SAME_TRAJECTORY} {seen[key]}"
            seen.setdefault(key, row["name"])
        if reason is None:
            fitted.append(row)
        else:
            excluded.append((row, reason))
    return fitted, excluded


def fit_runs(rows, *, shape=None, elliptic_factor=None, steady_only=True, n_bootstrap=2000, seed=0,
             log_space=False):
    """Fit the slip law to the eligible runs of one shape (see `partition_runs`).

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv.
    shape : {"elongated", "regular"}, optional
    elliptic_factor : float, optional
    steady_only : bool
    n_bootstrap, seed, log_space
        As in `fit_slip_law`.

    Returns
    -------
    SlipLawFit

    Raises
    ------
    ValueError
        Fewer than 3 eligible runs.
    """
    fitted, excluded = partition_runs(rows, shape=shape, elliptic_factor=elliptic_factor, steady_only=steady_only)
    if len(fitted) < 3:
        raise ValueError(f"fit_runs: {len(fitted)} eligible runs of shape={shape!r}, "
                         f"elliptic_factor={elliptic_factor!r} ({len(excluded)} left out): at least 3 are needed")
    return fit_slip_law([wall_ratio(row) for row in fitted], [row["slip_number"] for row in fitted],
                        n_bootstrap=n_bootstrap, seed=seed, log_space=log_space)


def normalized_residuals(rows, A, B):
    """(y - A x^B) / sigma of each row: its slip number's distance from the law (A, B) in its own
    standard errors (``slip_number_sem``; NaN for a row without one).

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv with ``slip_number``, ``mu_w``, ``mu_pw`` and ``slip_number_sem``.
    A, B : float

    Returns
    -------
    ndarray of shape (n_rows,)
    """
    errors = np.array([row.get("slip_number_sem", math.nan) for row in rows], dtype=np.float64)
    model = slip_law([wall_ratio(row) for row in rows], A, B)
    return (np.array([row["slip_number"] for row in rows], dtype=np.float64) - model) / errors


def reduced_chi_square(rows, A, B):
    """chi^2 per degree of freedom of the slip law (A, B) against rows and their standard errors.

    Parameters
    ----------
    rows : list of dict
        Rows of runs.csv with ``slip_number``, ``slip_number_sem`` (> 0), ``mu_w`` and ``mu_pw``.
    A, B : float
        The law, fitted to these rows (2 parameters).

    Returns
    -------
    float or None
        sum(((y - A x^B) / sigma)^2) / (n - 2): below `chi_square_bound` (n - 2) when the law
        holds and the errors are the whole scatter, larger when the law misses the points.
        None when a row has no positive, finite error or with fewer than 3 rows.
    """
    errors = np.array([row.get("slip_number_sem", math.nan) for row in rows], dtype=np.float64)
    if len(rows) < 3 or not np.all(np.isfinite(errors) & (errors > 0)):
        return None
    return float(np.sum(normalized_residuals(rows, A, B) ** 2) / (len(rows) - 2))


def chi_square_bound(degrees_of_freedom, *, batches=SLIP_BATCHES, quantile=CHI2_QUANTILE, draws=100_000, seed=0):
    """The reduced chi^2 that a law holding within batch-means errors stays below with
    probability ``quantile``.

    With each error estimated from ``batches`` batches, each term (residual / error)^2 is
    t^2 with ``batches - 1`` degrees of freedom (mean (b - 1) / (b - 3), 2 for 5 batches):
    the bound is the ``quantile`` of the mean of ``degrees_of_freedom`` such terms, drawn
    ``draws`` times (seeded, so the same for a seed). The correlation of a fit's residuals
    through its two parameters is neglected.

    Parameters
    ----------
    degrees_of_freedom : int
        Terms averaged, >= 1: the points less the fitted parameters.
    batches : int
        Batches of each error, >= 2.
    quantile : float
        In (0, 1).
    draws : int
        Samples of the mean, >= 1000.
    seed : int

    Returns
    -------
    float
    """
    if not (isinstance(degrees_of_freedom, int) and degrees_of_freedom >= 1):
        raise ValueError(f"chi_square_bound: degrees_of_freedom must be an integer >= 1, got {degrees_of_freedom!r}")
    if not (isinstance(batches, int) and batches >= 2):
        raise ValueError(f"chi_square_bound: batches must be an integer >= 2, got {batches!r}")
    if not 0 < quantile < 1:
        raise ValueError(f"chi_square_bound: quantile must lie in (0, 1), got {quantile!r}")
    if not (isinstance(draws, int) and draws >= 1000):
        raise ValueError(f"chi_square_bound: draws must be an integer >= 1000, got {draws!r}")
    terms = np.random.default_rng(seed).standard_t(batches - 1, size=(draws, degrees_of_freedom)) ** 2
    return float(np.quantile(terms.mean(axis=1), quantile))


def group_fit(rows, shape, elliptic_factor, n_bootstrap=2000, seed=0):
    """The `fit_table` entry of one (shape, elliptic factor) group of ``rows`` (see there)."""
    fitted, excluded = partition_runs(rows, shape=shape, elliptic_factor=elliptic_factor)
    entry = {"shape": shape, "elliptic_factor": elliptic_factor, "n_points": len(fitted),
             "n_excluded": len(excluded), "A": None, "B": None, "A_ci": None, "B_ci": None, "method": None,
             "reduced_chi2": None, "reduced_chi2_bound": None}
    if len(fitted) >= 3:
        fit = fit_runs(fitted, n_bootstrap=n_bootstrap, seed=seed)
        entry.update(A=fit.A, B=fit.B, A_ci=[float(v) for v in fit.A_ci], B_ci=[float(v) for v in fit.B_ci],
                     method=fit.method, reduced_chi2=reduced_chi_square(fitted, fit.A, fit.B),
                     reduced_chi2_bound=chi_square_bound(len(fitted) - 2))
    return entry


def campaign_rows(data_dir, preset):
    """The rows of a campaign's ``runs.csv``: ``data_dir/processed/<preset>/runs.csv``.

    Raises
    ------
    ValueError
        An unknown preset.
    """
    if preset not in PRESETS:
        raise ValueError(f"campaign_rows: unknown preset {preset!r}: presets are {', '.join(PRESETS)}")
    return read_rows(Path(data_dir) / "processed" / preset / "runs.csv")


def fit_groups(rows, preset):
    """The groups `fit_table` fits: ``{name: (shape, elliptic_factor)}``, those holding a row of ``rows``.

    ``"elongated"`` (the preset's base elliptic factor, :data:`granular_slip.campaign.PRESETS`,
    that of the letter's "elongated" pentagons), ``"regular"``, and ``"elongated_ef<f>"`` for
    every elongated factor present, in this order.
    """
    base_factor = float(PRESETS[preset].base["particles"]["elliptic_factor"])
    groups = [("elongated", "elongated", base_factor), ("regular", "regular", 1.0)]
    factors = sorted({row["elliptic_factor"] for row in select_rows(rows, shape="elongated")})
    groups += [(f"elongated_ef{factor:g}", "elongated", factor) for factor in factors]
    return {name: (shape, factor) for name, shape, factor in groups
            if select_rows(rows, shape=shape, elliptic_factor=factor)}


def fit_table(data_dir, preset, *, n_bootstrap=2000, seed=0):
    """Slip-law fits of a campaign's runs, by shape and by elliptic factor.

    Parameters
    ----------
    data_dir : path
        The repository's ``data/`` directory; reads ``processed/<preset>/runs.csv``.
    preset : str
        Campaign name; its base elliptic factor (:data:`granular_slip.campaign.PRESETS`)
        is the one of the letter's "elongated" pentagons.
    n_bootstrap, seed
        As in `fit_slip_law`.

    Returns
    -------
    dict of str to dict
        One entry per group of `fit_groups`, each with ``shape``, ``elliptic_factor``,
        ``n_points``, ``n_excluded``, ``A``, ``B``, ``A_ci``, ``B_ci`` (lists of two floats),
        ``method`` and ``reduced_chi2`` (`reduced_chi_square` over the runs' batch-means
        errors, None without them) and ``reduced_chi2_bound`` (`chi_square_bound` of its
        degrees of freedom); the fit values are None with fewer than 3 eligible runs. A group
        without any run is absent.

    Raises
    ------
    ValueError
        An unknown preset.
    """
    rows = campaign_rows(data_dir, preset)
    groups = fit_groups(rows, preset)
    # one fit per (shape, factor): "elongated" is also an "elongated_ef..." group
    entries = {group: group_fit(rows, *group, n_bootstrap, seed) for group in dict.fromkeys(groups.values())}
    return {name: dict(entries[group]) for name, group in groups.items()}
