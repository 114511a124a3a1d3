"""The h_stop law of Pouliquen (1999) and its fit to the brackets of a measurement.

``tan theta = tan theta1 + (tan theta2 - tan theta1) / (1 + h / L)`` with
h = h_stop / d is fitted by least squares on tan theta (scipy ``curve_fit``),
h taken as exact; the bracket widths are not propagated. Where every point lies
far above L the law's h >> L d form, tan theta1 + c / h, is fitted instead
(:func:`fit_hstop_asymptote`).
"""
import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit
from scipy.stats import linregress
from scipy.stats import t as student_t

#: Probability of the intervals of the h_stop fit.
CONFIDENCE = 0.95


def hstop_law(h_over_d, theta1_deg, theta2_deg, length):
    """tan theta of the h_stop law at h = h_stop / d (Pouliquen 1999).

    Parameters
    ----------
    h_over_d : float or ndarray
        h_stop / d, >= 0.
    theta1_deg, theta2_deg : float
        Angles where h_stop diverges and where it vanishes [degrees].
    length : float
        L, the decay length in diameters.

    Returns
    -------
    float or ndarray
        tan theta1 + (tan theta2 - tan theta1) / (1 + h / L).
    """
    tan1, tan2 = math.tan(math.radians(theta1_deg)), math.tan(math.radians(theta2_deg))
    return tan1 + (tan2 - tan1) / (1.0 + np.asarray(h_over_d, dtype=np.float64) / length)


def hstop_height(angle_deg, theta1_deg, theta2_deg, length):
    """h_stop / d at inclination theta from the law (inverse of :func:`hstop_law`).

    Returns
    -------
    float or ndarray
        L (tan theta2 - tan theta) / (tan theta - tan theta1): inf at theta <= theta1,
        0 at theta >= theta2.
    """
    tan = np.tan(np.radians(np.asarray(angle_deg, dtype=np.float64)))
    tan1, tan2 = math.tan(math.radians(theta1_deg)), math.tan(math.radians(theta2_deg))
    with np.errstate(divide="ignore", invalid="ignore"):
        height = length * (tan2 - tan) / (tan - tan1)
    return np.where(tan <= tan1, np.inf, np.maximum(height, 0.0))


@dataclass(frozen=True, eq=False)
class HStopFit:
    """The fitted h_stop law and its intervals.

    Attributes
    ----------
    theta1_deg, theta2_deg : float
        [degrees].
    length : float
        L [diameters].
    theta1_ci, theta2_ci, length_ci : ndarray of shape (2,)
        95 % intervals from the covariance of the fit (Student t with n - 3
        degrees of freedom); NaN with 3 points.
    residuals : ndarray of shape (n_points,)
        tan theta - law, in input order.
    n_points : int
    method : str
    """

    theta1_deg: float
    theta2_deg: float
    length: float
    theta1_ci: np.ndarray
    theta2_ci: np.ndarray
    length_ci: np.ndarray
    residuals: np.ndarray
    n_points: int
    method: str


def fit_hstop(angles_deg, h_stop_over_d):
    """Fit tan theta = tan theta1 + (tan theta2 - tan theta1) / (1 + h / L).

    Least squares on tan theta with `scipy.optimize.curve_fit`, started from a
    scan over L in which (tan theta1, tan theta2) enter linearly and are solved
    exactly.

    Parameters
    ----------
    angles_deg : array_like of shape (n_points,)
        Inclinations [degrees], in (0, 90).
    h_stop_over_d : array_like of shape (n_points,)
        h_stop / d at those angles, finite and > 0.

    Returns
    -------
    HStopFit

    Raises
    ------
    ValueError
        Fewer than 3 points, shapes that differ, angles outside (0, 90),
        heights not finite and > 0, or points that do not determine the law
        (the least squares does not converge).
    """
    angles, heights = _fit_points("fit_hstop", angles_deg, h_stop_over_d, "theta1, theta2, L")
    tan = np.tan(np.radians(angles))
    start = _scan(heights, tan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)  # 3 points: no degrees of freedom left, covariance inf
        try:
            params, covariance = curve_fit(hstop_law, heights, tan, p0=start, xtol=1e-12, ftol=1e-12,
                                           maxfev=20000)
        except RuntimeError as exc:
            raise ValueError(f"fit_hstop: the least squares did not converge ({exc}); the points "
                             f"{list(zip(angles.tolist(), heights.tolist()))} do not determine theta1, theta2, L") from None
    dof = angles.shape[0] - 3
    if dof > 0:
        half = student_t.ppf(0.5 + CONFIDENCE / 2, dof) * np.sqrt(np.diag(covariance))
        intervals = [np.array([p - h, p + h]) for p, h in zip(params, half)]
    else:
        intervals = [np.full(2, np.nan)] * 3
    theta1, theta2, length = (float(p) for p in params)
    return HStopFit(theta1_deg=theta1, theta2_deg=theta2, length=length, theta1_ci=intervals[0],
                    theta2_ci=intervals[1], length_ci=intervals[2],
                    residuals=tan - hstop_law(heights, theta1, theta2, length), n_points=int(angles.shape[0]),
                    method=f"least squares on tan(theta) (scipy curve_fit); {CONFIDENCE:.0%} intervals from the "
                           f"covariance, Student t with {dof} degrees of freedom")


def length_not_fixed(fit, h_stop_over_d):
    """Why a :func:`fit_hstop` does not fix L, so that only theta1 and (tan theta2 - tan theta1) L can be
    fitted, by the law's h >> L d form (:func:`fit_hstop_asymptote`); empty when it fixes L.

    Parameters
    ----------
    fit : HStopFit
    h_stop_over_d : array_like of shape (n_points,)
        The fitted points' h_stop / d.

    Returns
    -------
    str
        "3 angles fit the three parameters exactly, with no interval", "its interval reaches 0", or
        "every point lies above 10 L" (L below a tenth of the smallest h_stop); "" otherwise.
    """
    low = fit.length_ci[0]
    if not np.isfinite(low):
        return f"{fit.n_points} angles fit the three parameters exactly, with no interval"
    if low <= 0:
        return "its interval reaches 0"
    if fit.length < 0.1 * float(np.min(h_stop_over_d)):
        return "every point lies above 10 L"
    return ""


def _fit_points(caller, angles_deg, h_stop_over_d, parameters):
    """The points of an h_stop fit as float arrays, checked: 1-D of one length, at least as many as
    ``parameters`` (their names, comma-separated), angles in (0, 90), heights finite and > 0."""
    angles = np.asarray(angles_deg, dtype=np.float64)
    heights = np.asarray(h_stop_over_d, dtype=np.float64)
    if angles.ndim != 1 or heights.shape != angles.shape:
        raise ValueError(f"{caller}: angles and heights must be 1-D of one length, got shapes "
                         f"{angles.shape} and {heights.shape}")
    needed = len(parameters.split(","))
    if angles.shape[0] < needed:
        raise ValueError(f"{caller}: at least {needed} points are needed to fit {parameters}, got {angles.shape[0]}")
    if not np.all(np.isfinite(angles) & (angles > 0) & (angles < 90)):
        raise ValueError(f"{caller}: angles must be in (0, 90) degrees, got {angles.tolist()}")
    if not np.all(np.isfinite(heights) & (heights > 0)):
        raise ValueError(f"{caller}: h_stop / d must be finite and > 0, got {heights.tolist()}")
    return angles, heights


@dataclass(frozen=True)
class HStopAsymptote:
    """The h_stop law where every point lies far above L: tan theta = tan theta1 + c / h.

    For h >> L d the law tends to tan theta1 + (tan theta2 - tan theta1) L / h, so such points fix
    theta1 and the product c = (tan theta2 - tan theta1) L, not theta2 and L apart.

    Attributes
    ----------
    theta1_deg : float
        [degrees].
    c : float
        (tan theta2 - tan theta1) L [diameters].
    theta1_ci, c_ci : ndarray of shape (2,)
        95 % intervals (Student t with n - 2 degrees of freedom); NaN with 2 points.
    n_points : int
    method : str
    """

    theta1_deg: float
    c: float
    theta1_ci: np.ndarray
    c_ci: np.ndarray
    n_points: int
    method: str


def fit_hstop_asymptote(angles_deg, h_stop_over_d):
    """Fit tan theta = tan theta1 + c / h by linear least squares on tan theta against 1 / h.

    Parameters
    ----------
    angles_deg : array_like of shape (n_points,)
        Inclinations [degrees], in (0, 90).
    h_stop_over_d : array_like of shape (n_points,)
        h_stop / d at those angles, finite and > 0, not all equal.

    Returns
    -------
    HStopAsymptote

    Raises
    ------
    ValueError
        Fewer than 2 points, bad values as for :func:`fit_hstop`, or heights all equal.
    """
    angles, heights = _fit_points("fit_hstop_asymptote", angles_deg, h_stop_over_d, "tan theta1, c")
    if np.ptp(heights) == 0:
        raise ValueError(f"fit_hstop_asymptote: the heights must not all be equal, got {heights.tolist()}")
    result = linregress(1.0 / heights, np.tan(np.radians(angles)))
    dof = angles.shape[0] - 2
    quantile = student_t.ppf(0.5 + CONFIDENCE / 2, dof) if dof > 0 else np.nan
    tan1 = np.array([result.intercept - quantile * result.intercept_stderr,
                     result.intercept + quantile * result.intercept_stderr])
    return HStopAsymptote(theta1_deg=float(np.degrees(np.arctan(result.intercept))), c=float(result.slope),
                          theta1_ci=np.degrees(np.arctan(tan1)),
                          c_ci=np.array([result.slope - quantile * result.stderr, result.slope + quantile * result.stderr]),
                          n_points=int(angles.shape[0]),
                          method=f"linear least squares of tan(theta) on d/h (scipy linregress); {CONFIDENCE:.0%} "
                                 f"intervals, Student t with {dof} degrees of freedom")


@dataclass(frozen=True)
class HStopLaw:
    """The h_stop law fitted to the brackets of one protocol.

    Attributes
    ----------
    fit : HStopFit
        The three-parameter law.
    asymptote : HStopAsymptote or None
        The h >> L d law, when the three-parameter fit does not fix L: then it is the law to show.
    why_asymptote : str
        Why it does not (:func:`length_not_fixed`); empty exactly when ``asymptote`` is None.
    """

    fit: HStopFit
    asymptote: HStopAsymptote | None
    why_asymptote: str


def fit_brackets(points):
    """Fit the h_stop law to the midpoints of the bracketed angles of one protocol.

    Parameters
    ----------
    points : sequence of HStopPoint
        One protocol's points (:func:`~.files.read_hstop`); those whose bracket is open are left out.

    Returns
    -------
    HStopLaw

    Raises
    ------
    ValueError
        Fewer than 3 angles bracketed, or bracket midpoints that do not determine the law
        (:func:`fit_hstop`).
    """
    bracketed = [p for p in points if p.bracketed]
    if len(bracketed) < 3:
        raise ValueError(f"{len(bracketed)} angles bracketed, 3 needed")
    angles, heights = [p.angle_deg for p in bracketed], [p.h_stop for p in bracketed]
    fit = fit_hstop(angles, heights)
    why = length_not_fixed(fit, heights)
    return HStopLaw(fit, fit_hstop_asymptote(angles, heights) if why else None, why)


def _scan(heights, tan):
    """Starting (theta1, theta2, L): best L on a log grid, the two tangents solved linearly for each."""
    best = None
    for length in np.geomspace(1e-2, 1e2, 161) * float(np.median(heights)):
        weight = 1.0 / (1.0 + heights / length)
        design = np.column_stack([1.0 - weight, weight])
        (tan1, tan2), *_ = np.linalg.lstsq(design, tan, rcond=None)
        misfit = float(np.sum((design @ (tan1, tan2) - tan) ** 2))
        if best is None or misfit < best[0]:
            best = (misfit, tan1, tan2, length)
    _, tan1, tan2, length = best
    return math.degrees(math.atan(tan1)), math.degrees(math.atan(tan2)), float(length)
