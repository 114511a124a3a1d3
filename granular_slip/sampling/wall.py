"""Slip, shear rate, friction and inertial number at the base of the chute.

The base is the wall whose line is ``y = 0`` with normal ``+y``; x is the
flow direction. Over a window of frames:

* grains touching the base in a frame are the bodies with at least one base
  contact of positive normal impulse; each counts once per frame;
* ``v_slip`` = mean of v_x over those (grain, frame) samples;
* ``v_sliding`` = mean over the same samples of the x velocity of the grain's
  material point at its base contact, ``v_x - omega arm_y`` with ``arm`` the
  centre-to-point vector (``v + omega x arm``; the mean of the grain's base
  contact points when it has several). The base does not move, so this is
  the sliding velocity of the contact;
* ``v_rolling`` = mean of ``-omega d / 2`` (omega counter-clockwise
  positive, d the grain's area-equivalent diameter): the letter's
  ``omega d_p / 2`` with omega counted positive in the clockwise sense, that
  of rolling down the slope, so it adds to the sliding part. Exactly,
  ``v_slip - v_sliding - v_rolling = <omega (d / 2 - h)>`` with ``h = -arm_y``
  the depth of the contact below the centre: the split is exact when
  contacts lie half a diameter below the centres;
* ``shear_rate`` (gamma_dot_w) = slope of the least-squares line through the
  slab velocities v_x(y) at the slab centres in ``[band[0] d, band[1] d]``
  (`band_shear_rate`), d the mass-weighted mean diameter, default band
  ``[1 d, 4 d]``: with slabs one diameter wide its edges fall on slab faces,
  so the slabs it holds (the 2nd to 4th layers, centres 1.5, 2.5, 3.5 d) do
  not depend on d being a little above or below the slab width (a band edge
  on a slab centre, such as 0.5 d, would take or drop that slab with the
  polydispersity's shift of d). The first layer is left out: its slab holds
  the grains touching the base, whose velocity is the slip;
* ``mu_w`` with ``mu_w_method="contacts"`` (default) = ``|sum f_x| / sum f_y``
  over all base contacts of the window, f the force of the base on the
  grains: the tangential over the normal traction of the wall, exact whatever
  the slabs; with ``"stress"`` = ``|sigma_xy / sigma_yy|`` in the lowest slab,
  which equals it when the lowest slab lies below the centres of the grains
  touching the base and holds no velocity fluctuations (mirror branches);
* ``pressure`` = p of the lowest slab, and ``inertial_number`` =
  ``|shear_rate| d / sqrt(pressure / rho_p)`` (NaN if p <= 0);
* the contact picture of the slip: ``sliding_fraction`` = the fraction of the
  pressing base contact points at the Coulomb limit, ``|r_t| >= (1 - 1e-9)
  mu_pw r_n`` (needs ``friction`` = mu_pw; NaN without it), and
  ``points_per_grain`` = pressing base contact points per grain touching the
  base (1: on a vertex, 2: on a face).
"""
import math

import numpy as np

from granular_slip.sampling.branches import contact_forces
from granular_slip.sampling.profiles import Profiles

_MU_W_METHODS = ("contacts", "stress")
#: Relative slack of "at the Coulomb limit": the local solve projects onto the cone to rounding.
_AT_LIMIT = 1e-9


def _base_wall_index(frame):
    """Index of the wall y = 0 with normal +y."""
    scale = float(np.mean(frame.diameters)) if frame.n_bodies else 1.0
    for index, (point, normal) in enumerate(zip(frame.wall_points, frame.wall_normals)):
        if abs(point[1]) <= 1e-9 * scale and abs(normal[0]) <= 1e-12 and abs(normal[1] - 1.0) <= 1e-12:
            return index
    raise ValueError("WallSlip: the frame has no base wall (line y = 0 with normal +y)")


#: Heights of the slab centres of the wall shear-rate fit, in mean diameters (module docstring).
SHEAR_RATE_BAND = (1.0, 4.0)


def band_shear_rate(y, velocity_x, diameter, band=SHEAR_RATE_BAND):
    """Least-squares slope of v_x(y) over the slab centres in ``[band[0] d, band[1] d]``.

    Parameters
    ----------
    y, velocity_x : ndarray of shape (n_slabs,)
        Slab centres [m] and velocities along the flow [m/s]; NaN velocities (empty slabs) are skipped.
    diameter : float
        Mean diameter d [m].
    band : tuple of float
        In diameters.

    Returns
    -------
    float
        [1/s].

    Raises
    ------
    ValueError
        Fewer than two slabs with a velocity in the band.
    """
    y, velocity_x = np.asarray(y, dtype=float), np.asarray(velocity_x, dtype=float)
    in_band = (y >= band[0] * diameter) & (y <= band[1] * diameter) & np.isfinite(velocity_x)
    if np.count_nonzero(in_band) < 2:
        raise ValueError(f"band_shear_rate: fewer than two slabs with mass in the band {tuple(band)} diameters")
    y, vx = y[in_band], velocity_x[in_band]
    return float(np.sum((y - y.mean()) * (vx - vx.mean())) / np.sum((y - y.mean()) ** 2))


def band_floor(slab_width, band=SHEAR_RATE_BAND):
    """The height a bed must reach for `band_shear_rate` to have two slabs in ``band``, in diameters.

    The lower edge of the second slab whose centre ``(k + 1/2) w`` lies strictly inside ``band``: a
    centre on a band edge is left out, as the mean diameter d shifts it to either side of the edge.

    Parameters
    ----------
    slab_width : float
        Slab width w in diameters, > 0.
    band : tuple of float
        In diameters.

    Returns
    -------
    float or None
        None when fewer than two slab centres lie inside the band.

    Examples
    --------
    >>> band_floor(1.0), band_floor(0.5), band_floor(2.0)
    (2.0, 1.5, None)
    """
    low, high = band
    first = math.floor(low / slab_width - 0.5) + 1  # the lowest slab whose centre lies above low
    if (first + 1.5) * slab_width >= high:
        return None
    return (first + 1) * slab_width


class WallSlip:
    """Slip velocity and its sliding and rolling parts, wall shear rate, wall friction.

    Definitions in the module docstring.

    Parameters
    ----------
    grid : SlabGrid
        Slabs for the velocity and stress profiles.
    density : float
        Grain material density rho_p [kg/m^3], > 0.
    band : tuple of float
        Lower and upper bound of the heights of the slab centres used to fit
        the wall shear rate, in mean diameters; default ``(1.0, 4.0)``.
    mu_w_method : {"contacts", "stress"}
        How :attr:`mu_w` is measured; default ``"contacts"``.
    friction : float, optional
        The base's Coulomb coefficient mu_pw, >= 0, for :attr:`sliding_fraction`.
    """

    def __init__(self, grid, density, band=SHEAR_RATE_BAND, mu_w_method="contacts", friction=None):
        low, high = band
        if not (math.isfinite(low) and math.isfinite(high) and 0 <= low < high):
            raise ValueError(f"WallSlip: band must satisfy 0 <= band[0] < band[1] (diameters), got {band!r}")
        if mu_w_method not in _MU_W_METHODS:
            raise ValueError(f"WallSlip: mu_w_method must be one of {_MU_W_METHODS}, got {mu_w_method!r}")
        if not (math.isfinite(density) and density > 0):
            raise ValueError(f"WallSlip: density must be a finite number > 0 [kg/m^3], got {density!r}")
        if friction is not None and not (math.isfinite(friction) and friction >= 0):
            raise ValueError(f"WallSlip: friction must be a finite number >= 0 (mu_pw) or None, got {friction!r}")
        self._friction = None if friction is None else float(friction)
        self._grid = grid
        self._density = float(density)
        self._band = (float(low), float(high))
        self._mu_w_method = mu_w_method
        self._results = None

    def compute(self, frames, contact_sums=None):
        """Average over a window of frames.

        Parameters
        ----------
        frames : iterable of Frame
        contact_sums : sequence of ndarray, optional
            One per frame: the contact stress sums its profiles count instead of the frame's own
            contacts (see :meth:`Profiles.accumulate`); the wall quantities still come from the
            frames' base contacts.

        Returns
        -------
        WallSlip
            ``self``.

        Raises
        ------
        ValueError
            If no grain touches the base in any frame, or fewer than two slabs
            with mass have their centre in the band.
        """
        profiles = Profiles(self._grid, self._density)
        n_samples = 0
        slip = sliding = rolling = 0.0
        tangential = normal = 0.0
        n_points = n_at_limit = 0
        frames = list(frames)
        if contact_sums is not None and len(contact_sums) != len(frames):
            raise ValueError(f"WallSlip.compute: {len(contact_sums)} contact_sums for {len(frames)} frames")
        for k, frame in enumerate(frames):
            profiles.accumulate(frame, None if contact_sums is None else contact_sums[k])
            base = frame.contact_bodies[:, 0] == -1 - _base_wall_index(frame)
            forces = contact_forces(frame)[base]
            tangential += float(forces[:, 0].sum())
            normal += float(forces[:, 1].sum())
            pressing = base & (frame.contact_impulses[:, 0] > 0)
            grains, slot = np.unique(frame.contact_bodies[pressing, 1], return_inverse=True)
            if grains.shape[0] == 0:
                continue
            n_points += int(np.count_nonzero(pressing))
            if self._friction is not None:
                r_n, r_t = frame.contact_impulses[pressing, 0], frame.contact_impulses[pressing, 1]
                n_at_limit += int(np.count_nonzero(np.abs(r_t) >= (1 - _AT_LIMIT) * self._friction * r_n))
            arm_y = np.bincount(slot, frame.contact_arms[pressing, 1, 1]) / np.bincount(slot)
            vx, omega = frame.velocities[grains, 0], frame.omegas[grains]
            n_samples += grains.shape[0]
            slip += float(vx.sum())
            sliding += float(np.sum(vx - omega * arm_y))
            rolling += float(np.sum(-0.5 * omega * frame.diameters[grains]))
        if n_samples == 0:
            raise ValueError("WallSlip.compute: no grain touches the base in the frames given")
        diameter = profiles.mean_diameter
        centres = profiles.y
        shear_rate = band_shear_rate(centres, profiles.velocity[:, 0], diameter, self._band)
        stress = profiles.stress[0]
        pressure = float(0.5 * (stress[0, 0] + stress[1, 1]))
        if self._mu_w_method == "contacts":
            mu_w = abs(tangential) / normal
        else:
            mu_w = abs(float(stress[0, 1] / stress[1, 1]))
        self._results = {
            "profiles": profiles,
            "v_slip": slip / n_samples,
            "v_sliding": sliding / n_samples,
            "v_rolling": rolling / n_samples,
            "shear_rate": shear_rate,
            "mu_w": mu_w,
            "pressure": pressure,
            "inertial_number": (
                abs(shear_rate) * diameter / math.sqrt(pressure / self._density) if pressure > 0 else math.nan
            ),
            "n_samples": n_samples,
            "sliding_fraction": n_at_limit / n_points if self._friction is not None else math.nan,
            "points_per_grain": n_points / n_samples,
        }
        return self

    def _result(self, name):
        if self._results is None:
            raise RuntimeError("WallSlip: not computed yet; call compute(frames) first")
        return self._results[name]

    @property
    def band(self):
        """tuple of float: Heights of the shear-rate fit band, in mean diameters."""
        return self._band

    @property
    def mu_w_method(self):
        """str: How mu_w is measured, "contacts" or "stress"."""
        return self._mu_w_method

    @property
    def profiles(self):
        """Profiles: The slab profiles of the window."""
        return self._result("profiles")

    @property
    def n_samples(self):
        """int: Number of (grain touching the base, frame) samples."""
        return self._result("n_samples")

    @property
    def v_slip(self):
        """float: Mean x velocity of the grains touching the base [m/s]."""
        return self._result("v_slip")

    @property
    def v_sliding(self):
        """float: Mean x velocity of the grain material at the base contacts [m/s]."""
        return self._result("v_sliding")

    @property
    def v_rolling(self):
        """float: Mean -omega d / 2 of the grains touching the base [m/s]."""
        return self._result("v_rolling")

    @property
    def shear_rate(self):
        """float: Wall shear rate gamma_dot_w, least-squares slope of v_x(y) in the band [1/s]."""
        return self._result("shear_rate")

    @property
    def mu_w(self):
        """float: Effective wall friction coefficient, by :attr:`mu_w_method`."""
        return self._result("mu_w")

    @property
    def sliding_fraction(self):
        """float: Fraction of the pressing base contact points at the Coulomb limit (NaN without friction)."""
        return self._result("sliding_fraction")

    @property
    def points_per_grain(self):
        """float: Pressing base contact points per (grain touching the base, frame) sample."""
        return self._result("points_per_grain")

    @property
    def pressure(self):
        """float: Pressure p of the lowest slab [Pa]."""
        return self._result("pressure")

    @property
    def inertial_number(self):
        """float: |gamma_dot_w| d / sqrt(p / rho_p) at the wall."""
        return self._result("inertial_number")
