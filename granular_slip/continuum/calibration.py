"""The continuum's parameters from a campaign's runs: mu(I) and phi(I) from the bulk, the slip law from the wall.

Rheology. Each steady, flowing run gives one point: the means over the bulk slabs
(from ``WALL_BAND`` above the base to ``SURFACE_BAND`` below the free surface of
:func:`granular_slip.analysis.shear.free_surface`) of mu = |sigma_xy / sigma_yy|,
I = |gamma_dot| d / sqrt(sigma_yy / rho_p) and phi. Runs that are one trajectory
(:data:`granular_slip.analysis.fit.TRAJECTORY_COLUMNS`) count once. The inverse
law ``I = I_0 (mu - mu_s) / (mu_2 - mu)`` is fitted by least squares on I, the
measured response to the imposed stress ratio, with 95 % intervals from the
covariance (Student t). A run fixes the rheology at one stress ratio only, tan(theta):
with runs at fewer than ``MIN_ANGLES`` angles, mu_s and mu_2 cannot be fitted, and
they are taken from the h_stop law of the stopping protocol (tan theta1, tan theta2,
as Jop, Forterre and Pouliquen 2005 do; ``processed/hstop_launch30deg1s/``), I_0
alone fitted. The solid fraction is linear in I (I_ref = 1) when the runs span two
angles or more and the slope's interval excludes 0; otherwise constant, the mean.

Slip law. A and B of the runs of one grain under a reading of
:mod:`granular_slip.analysis.readings`, by the functions of ``granular-slip fit``:
:func:`~granular_slip.analysis.fit.fit_runs` (``"package"``) or
:func:`~granular_slip.analysis.conventions.fit_convention` under the decision rule's
convention (``"letter"``), on the runs :func:`~granular_slip.analysis.fit.partition_runs` keeps.
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit
from scipy.stats import linregress
from scipy.stats import t as student_t

from granular_slip.analysis.fit import CONFIDENCE, TRAJECTORY_COLUMNS
from granular_slip.analysis.hstop import LAUNCH, hstop_directory, read_hstop
from granular_slip.analysis.hstop.law import fit_brackets
from granular_slip.analysis.readings import group_entry
from granular_slip.analysis.scaling import diameter
from granular_slip.analysis.shear import free_surface
from granular_slip.continuum.model import Rheology

#: The bulk: slabs at least this far above the base and below the free surface [d].
WALL_BAND, SURFACE_BAND = 5.0, 5.0
#: Fewest bulk slabs of a run's point.
MIN_SLABS = 4
#: Fewest distinct angles that fix mu_s, mu_2 and I_0 together.
MIN_ANGLES = 3


@dataclass(frozen=True)
class BulkPoint:
    """One run's bulk means and its amount of grains.

    Attributes
    ----------
    friction, inertial_number, solid_fraction : float
        |sigma_xy / sigma_yy|, |gamma_dot| d / sqrt(sigma_yy / rho_p) and phi, means over the bulk slabs.
    solid_height : float
        integral of phi dy over every slab [d]: the grains' area per unit width over d.
    """

    friction: float
    inertial_number: float
    solid_fraction: float
    solid_height: float


def read_profile(processed, row):
    """Every array of a run's ``processed/profiles/<name>.npz`` (see granular_slip.chute_run.PROFILE_UNITS)."""
    with np.load(Path(processed) / "profiles" / f"{row['name']}.npz") as data:
        return {name: data[name] for name in data.files if name != "units"}


def bulk_point(row, profile, *, wall_band=WALL_BAND, surface_band=SURFACE_BAND):
    """The :class:`BulkPoint` of a runs.csv row and its profiles.

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_SLABS` bulk slabs with a positive sigma_yy and a finite shear rate.
    """
    d = diameter(row)
    y, phi = profile["y"] / d, profile["solid_fraction"]
    normal, rate = profile["stress"][:, 1, 1], profile["shear_rate"]
    surface = free_surface(y, phi)
    chosen = (y >= wall_band) & (y <= surface - surface_band) & (normal > 0) & np.isfinite(rate)
    if np.count_nonzero(chosen) < MIN_SLABS:
        raise ValueError(f"{row['name']}: {np.count_nonzero(chosen)} bulk slabs between {wall_band} d and "
                         f"{surface - surface_band:.3g} d; at least {MIN_SLABS} are needed")
    inertial = np.abs(rate[chosen]) * d / np.sqrt(normal[chosen] / row["density"])
    return BulkPoint(friction=float(np.mean(np.abs(profile["sxy_over_syy"][chosen]))),
                     inertial_number=float(np.mean(inertial)), solid_fraction=float(np.mean(phi[chosen])),
                     solid_height=float(np.sum(phi) * (y[1] - y[0])))


def rheology_rows(rows):
    """The steady, flowing rows, one per trajectory (the first of each)."""
    seen, kept = set(), []
    for row in rows:
        key = tuple(row[column] for column in TRAJECTORY_COLUMNS)
        if row["steady"] is True and row["flowing"] is True and key not in seen:
            seen.add(key)
            kept.append(row)
    return kept


def hstop_closure(data_dir):
    """(mu_s, mu_2) = (tan theta1, tan theta2) of the h_stop law of the stopping protocol."""
    law = fit_brackets(read_hstop(Path(data_dir) / "processed" / hstop_directory(LAUNCH))).fit
    return math.tan(math.radians(law.theta1_deg)), math.tan(math.radians(law.theta2_deg))


def _interval(value, error, dof):
    """The 95 % Student-t interval, [NaN, NaN] without degrees of freedom."""
    if dof < 1 or not math.isfinite(error):
        return [math.nan, math.nan]
    half = float(student_t.ppf(0.5 + CONFIDENCE / 2, dof)) * error
    return [value - half, value + half]


def _inverse_law(friction, mu_s, mu_2, I_0):
    return I_0 * (friction - mu_s) / (mu_2 - friction)


def _friction_fit(friction, inertial, n_angles, closure):
    """(mu_s, mu_2, I_0), their intervals and the names held at the closure."""
    n = friction.shape[0]
    mu_s, mu_2 = closure
    shape = (friction - mu_s) / (mu_2 - friction)
    I_0 = float(np.sum(inertial * shape) / np.sum(shape ** 2))
    if n_angles < MIN_ANGLES:
        error = math.sqrt(np.sum((inertial - I_0 * shape) ** 2) / (n - 1) / np.sum(shape ** 2)) if n > 1 else math.nan
        nan2 = [math.nan, math.nan]
        return (mu_s, mu_2, I_0), {"mu_s": nan2, "mu_2": nan2, "I_0": _interval(I_0, error, n - 1)}, ("mu_s", "mu_2")
    start = (min(mu_s, 0.9 * friction.min()), max(mu_2, 1.1 * friction.max()), max(I_0, 1e-3))
    params, covariance = curve_fit(_inverse_law, friction, inertial, p0=start, xtol=1e-12, ftol=1e-12,
                                   bounds=([0.0, friction.max(), 0.0], [friction.min(), np.inf, np.inf]))
    errors = np.sqrt(np.diag(covariance))
    intervals = {name: _interval(float(p), float(e), n - 3)
                 for name, p, e in zip(("mu_s", "mu_2", "I_0"), params, errors)}
    return tuple(float(p) for p in params), intervals, ()


def _phi_fit(inertial, phi, n_angles):
    """(phi_max, phi_min) of phi = phi_max - (phi_max - phi_min) I, and their intervals."""
    n = phi.shape[0]
    if n_angles >= 2 and np.ptp(inertial) > 0:
        line = linregress(inertial, phi)
        slope = _interval(line.slope, line.stderr, n - 2)
        if slope[1] < 0 or slope[0] > 0:
            covariance = -np.mean(inertial) * line.stderr ** 2
            at_one = math.sqrt(line.intercept_stderr ** 2 + line.stderr ** 2 + 2 * covariance)
            return ((line.intercept, line.intercept + line.slope),
                    {"phi_max": _interval(line.intercept, line.intercept_stderr, n - 2),
                     "phi_min": _interval(line.intercept + line.slope, at_one, n - 2)})
    mean = float(np.mean(phi))
    error = float(np.std(phi, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return (mean, mean), {"phi_max": _interval(mean, error, n - 1), "phi_min": _interval(mean, error, n - 1)}


def fit_rheology(points, angles_deg, closure):
    """mu(I) and phi(I) through the bulk points of a set of runs (module docstring).

    Parameters
    ----------
    points : sequence of BulkPoint
        One per run, at least 1.
    angles_deg : sequence of float
        Each run's theta [degrees].
    closure : (float, float)
        (mu_s, mu_2) when the runs span fewer than :data:`MIN_ANGLES` angles (:func:`hstop_closure`).

    Returns
    -------
    dict
        ``rheology`` (the keyword arguments of :class:`~granular_slip.continuum.model.Rheology`),
        ``intervals`` (95 %, NaN where not fitted), ``fixed`` (the names held at the closure),
        ``n_runs``, ``n_angles`` and ``phi_trend`` (phi linear in I).
    """
    if not points:
        raise ValueError("fit_rheology: no runs")
    friction = np.array([p.friction for p in points])
    inertial = np.array([p.inertial_number for p in points])
    phi = np.array([p.solid_fraction for p in points])
    n_angles = len(set(angles_deg))
    (mu_s, mu_2, I_0), intervals, fixed = _friction_fit(friction, inertial, n_angles, closure)
    (phi_max, phi_min), phi_intervals = _phi_fit(inertial, phi, n_angles)
    rheology = {"mu_s": mu_s, "mu_2": mu_2, "I_0": I_0, "phi_max": float(phi_max), "phi_min": float(phi_min),
                "I_ref": 1.0}
    Rheology(**rheology)
    return {"rheology": rheology, "intervals": {**intervals, **phi_intervals}, "fixed": list(fixed),
            "n_runs": len(points), "n_angles": n_angles, "phi_trend": phi_min != phi_max}


def fit_slip(rows, shape, elliptic_factor, reading, data_dir, processed, *, n_bootstrap=2000, seed=0):
    """The slip law of the rows of one grain under ``reading``, as ``granular-slip fit`` makes it.

    Parameters
    ----------
    rows : list of dict
        runs.csv rows.
    shape : {"elongated", "regular"}
    elliptic_factor : float
    reading : {"package", "letter"}
    data_dir, processed : path
        ``data/`` (the decision of the letter's reading) and ``data/processed/<preset>`` (the profiles).
    n_bootstrap, seed : int
        As :func:`granular_slip.analysis.fit.fit_slip_law`.

    Returns
    -------
    dict
        ``A``, ``B``, ``A_ci``, ``B_ci`` (None without a fit: fewer than 3 points), ``n_points``, ``reading``.
    """
    entry = group_entry(rows, shape, elliptic_factor, reading, data_dir, processed, n_bootstrap=n_bootstrap, seed=seed)
    return {**{key: entry[key] for key in ("A", "B", "A_ci", "B_ci", "n_points")}, "reading": reading}
    fit = fit_convention(fitted, load_profiles(processed, fitted), convention, n_bootstrap=n_bootstrap, seed=seed)
    entry["n_points"] = fit.n_points
    if math.isfinite(fit.A):
        entry.update(A=fit.A, B=fit.B, A_ci=list(fit.A_ci), B_ci=list(fit.B_ci))
    return entry
