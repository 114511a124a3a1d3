"""The shear-rate profile of a chute flow: its free surface and the exponent n of gamma_dot ~ (h - y)^n.

For a steady chute flow of constant solid fraction and a local rheology
mu(I), Bagnold's scaling gives gamma_dot proportional to (h - y)^(1/2) below a
free surface at y = h, hence a velocity deficit v(h) - v(y) proportional to
(h - y)^(3/2). The letter writes that the shear rate "has the typical
(H - y)^(3/2) behavior"; we measure the exponent n of the shear rate itself
(n = 1/2 is Bagnold's; n + 1 is the exponent of the velocity deficit).

Protocol (all lengths in mean diameters d):

* free surface h: where the solid fraction, coming down from the top, first
  reaches half its bulk value (linear interpolation between slab centres); the
  bulk value is :func:`granular_slip.sampling.bulk_solid_fraction`, the one the
  deposit's height H is measured with;
* fit: least squares of log gamma_dot against log(h - y) over the slabs with
  ``wall_band`` <= y <= h - ``surface_band`` (defaults 3 d and 5 d: the layered
  wall region where phi dips, and the dilute surface layer), every slab of
  finite, positive shear rate.

>>> import numpy as np
>>> y = np.arange(0.5, 40.0)
>>> phi = np.where(y < 30.0, 0.75, 0.0)
>>> round(free_surface(y, phi), 3)
30.0
>>> fit = shear_rate_exponent(y, phi, 7.0 * np.clip(30.0 - y, 0.0, None) ** 0.5)
>>> round(fit.exponent, 6), round(fit.prefactor, 6), fit.n_slabs
(0.5, 7.0, 22)
"""
from dataclasses import dataclass

import numpy as np

from granular_slip.sampling import SHEAR_RATE_BAND, band_shear_rate, bulk_solid_fraction

#: Slabs nearer the wall or the free surface than these (in d) are left out of the fit.
WALL_BAND, SURFACE_BAND = 3.0, 5.0
#: Fewest slabs a fit is made from.
MIN_SLABS = 4


@dataclass(frozen=True)
class ShearRateFit:
    """gamma_dot = prefactor (h - y)^exponent, y and h in d, gamma_dot in the profile's units.

    Attributes
    ----------
    exponent, prefactor : float
    surface : float
        The free surface h [d].
    n_slabs : int
        Slabs fitted.
    """

    exponent: float
    prefactor: float
    surface: float
    n_slabs: int


def free_surface(y, solid_fraction):
    """Height where the solid fraction first falls to half its bulk value, from the top.

    Parameters
    ----------
    y : ndarray of shape (n_slabs,)
        Slab centres, increasing [d].
    solid_fraction : ndarray of shape (n_slabs,)

    Returns
    -------
    float
        h [d], in the units of ``y``.

    Raises
    ------
    ValueError
        No slab holds grains, or the shapes differ.
    """
    y, phi = np.asarray(y, dtype=np.float64), np.asarray(solid_fraction, dtype=np.float64)
    if y.shape != phi.shape or y.ndim != 1:
        raise ValueError(f"free_surface: y and solid_fraction must be 1-D of one length, got {y.shape}, {phi.shape}")
    filled = np.flatnonzero(phi > 0)
    if filled.size == 0:
        raise ValueError("free_surface: no slab holds grains")
    top = y[filled[-1]]
    half = 0.5 * bulk_solid_fraction(y, phi)
    above = np.flatnonzero((phi >= half) & (y <= top))
    k = above[-1]
    if k + 1 >= y.size:
        return float(y[k])
    return float(np.interp(half, [phi[k + 1], phi[k]], [y[k + 1], y[k]]))


def _bulk_slabs(caller, y, solid_fraction, usable, wall_band, surface_band):
    """(free surface h, mask of the usable slabs with wall_band <= y <= h - surface_band) [d].

    Raises ValueError naming ``caller`` on negative bands or fewer than :data:`MIN_SLABS` slabs.
    """
    if not (wall_band >= 0 and surface_band >= 0):
        raise ValueError(f"{caller}: wall_band and surface_band must be >= 0 (diameters), "
                         f"got {wall_band!r}, {surface_band!r}")
    surface = free_surface(y, solid_fraction)
    chosen = (y >= wall_band) & (y <= surface - surface_band) & usable
    if np.count_nonzero(chosen) < MIN_SLABS:
        raise ValueError(f"{caller}: {np.count_nonzero(chosen)} slabs between {wall_band} d and "
                         f"h - {surface_band} d = {surface - surface_band:.3g} d; at least {MIN_SLABS} are needed")
    return surface, chosen


def shear_rate_exponent(y, solid_fraction, shear_rate, *, wall_band=WALL_BAND, surface_band=SURFACE_BAND):
    """Fit gamma_dot = C (h - y)^n between the wall band and the surface band.

    Parameters
    ----------
    y : ndarray of shape (n_slabs,)
        Slab centres [d].
    solid_fraction, shear_rate : ndarray of shape (n_slabs,)
        Profiles (shear rate in any unit; NaN where undefined).
    wall_band, surface_band : float
        Slabs below ``wall_band`` or above ``h - surface_band`` are left out [d], >= 0.

    Returns
    -------
    ShearRateFit

    Raises
    ------
    ValueError
        Negative bands, or fewer than :data:`MIN_SLABS` slabs to fit.
    """
    y = np.asarray(y, dtype=np.float64)
    rate = np.asarray(shear_rate, dtype=np.float64)
    surface, chosen = _bulk_slabs("shear_rate_exponent", y, solid_fraction, np.isfinite(rate) & (rate > 0),
                                  wall_band, surface_band)
    exponent, log_prefactor = np.polyfit(np.log(surface - y[chosen]), np.log(rate[chosen]), 1)
    return ShearRateFit(float(exponent), float(np.exp(log_prefactor)), surface, int(np.count_nonzero(chosen)))


@dataclass(frozen=True)
class BagnoldFit:
    """v_x(y) = wall_velocity + c (h^(3/2) - (h - y)^(3/2)), fitted to the bulk of a profile.

    Attributes
    ----------
    wall_velocity : float
        The fit at y = 0, in the profile's velocity unit.
    wall_shear_rate : float
        Its slope at y = 0, (3/2) c h^(1/2), in velocity units per d.
    surface : float
        The free surface h [d].
    n_slabs : int
    """

    wall_velocity: float
    wall_shear_rate: float
    surface: float
    n_slabs: int


def bagnold_fit(y, velocity_x, solid_fraction, *, wall_band=WALL_BAND, surface_band=SURFACE_BAND):
    """Fit Bagnold's velocity profile to the slabs between the wall band and the surface band.

    Linear least squares in (v0, c) of v_x = v0 + c (h^(3/2) - (h - y)^(3/2)), h the free
    surface (:func:`free_surface`), over the slabs with ``wall_band`` <= y <= h - ``surface_band``
    and a finite velocity: the bulk profile extended down to the wall.

    Parameters
    ----------
    y : ndarray of shape (n_slabs,)
        Slab centres [d].
    velocity_x, solid_fraction : ndarray of shape (n_slabs,)
        Profiles (NaN velocity in empty slabs).
    wall_band, surface_band : float
        [d], >= 0.

    Returns
    -------
    BagnoldFit

    Raises
    ------
    ValueError
        Negative bands, or fewer than :data:`MIN_SLABS` slabs to fit.

    >>> import numpy as np
    >>> y = np.arange(0.5, 40.0)
    >>> phi = np.where(y < 30.0, 0.75, 0.0)
    >>> v = np.where(y < 30.0, 0.2 + 0.01 * (30.0 ** 1.5 - np.clip(30.0 - y, 0, None) ** 1.5), np.nan)
    >>> fit = bagnold_fit(y, v, phi)
    >>> round(fit.wall_velocity, 9), round(fit.wall_shear_rate, 9)
    (0.2, 0.082158384)
    """
    y = np.asarray(y, dtype=np.float64)
    vx = np.asarray(velocity_x, dtype=np.float64)
    surface, chosen = _bulk_slabs("bagnold_fit", y, solid_fraction, np.isfinite(vx), wall_band, surface_band)
    design = np.column_stack((np.ones(np.count_nonzero(chosen)), surface ** 1.5 - (surface - y[chosen]) ** 1.5))
    (v0, c), *_ = np.linalg.lstsq(design, vx[chosen], rcond=None)
    return BagnoldFit(float(v0), float(1.5 * c * np.sqrt(surface)), surface, int(np.count_nonzero(chosen)))


#: Definitions of the wall shear rate gamma_dot_w compared by :func:`wall_shear_rates`: bands of slab
#: centres in diameters (least-squares slope, :func:`granular_slip.sampling.band_shear_rate`); the
#: campaign's is :data:`granular_slip.sampling.SHEAR_RATE_BAND`.
SHEAR_RATE_DEFINITIONS = {"layers 1-2": (0.0, 2.0), "layers 2-4": SHEAR_RATE_BAND, "layers 1-4": (0.0, 4.0)}


def wall_shear_rates(y, velocity_x, solid_fraction, v_slip, diameter):
    """The wall shear rate under each definition of :data:`SHEAR_RATE_DEFINITIONS`, and depth-averaged.

    The letter does not say how its gamma_dot at the wall is measured; these are the candidates
    whose slip laws the report compares.

    Parameters
    ----------
    y, velocity_x, solid_fraction : ndarray of shape (n_slabs,)
        Slab centres [m], velocity along the flow [m/s] (NaN in empty slabs), solid fraction.
    v_slip : float
        Slip velocity [m/s].
    diameter : float
        Mean diameter d [m].

    Returns
    -------
    dict of str to float
        [1/s], by definition name, and ``"depth average"``: ``(v_x(h) - v_slip) / h``, h the free
        surface (:func:`free_surface`) and v_x(h) interpolated between the filled slabs.
    """
    y, vx = np.asarray(y, dtype=np.float64), np.asarray(velocity_x, dtype=np.float64)
    rates = {name: band_shear_rate(y, vx, diameter, band) for name, band in SHEAR_RATE_DEFINITIONS.items()}
    surface = free_surface(y / diameter, solid_fraction) * diameter
    filled = np.isfinite(vx)
    rates["depth average"] = float((np.interp(surface, y[filled], vx[filled]) - v_slip) / surface)
    return rates
