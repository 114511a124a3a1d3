"""Coarse-grained profiles across slabs parallel to the base.

Space-weighted time averages (Babic 1997): in every frame, body ``b``
contributes to slab ``s`` in proportion to the fraction ``a_bs / a_b`` of its
area lying in the slab, computed exactly by clipping the polygon. Frames have
equal weight. Sums are accumulated frame by frame and divided when a result is
read, so profiles can be read at any time and keep accumulating.
"""
import math

import numpy as np

from granular_slip.sampling.branches import contact_branches
from granular_slip.sampling.coarse import deposit, polygon_slab_areas, segment_slab_fractions

# Columns of the body sums: per-unit-area quantities weighted by the area in the slab.
_SOLID, _MASS, _MOMENTUM_X, _MOMENTUM_Y, _SPIN, _FLUX_XX, _FLUX_XY, _FLUX_YY = range(8)
_N_BODY_SUMS = 8


def bulk_solid_fraction(y, solid_fraction):
    """The bed's bulk solid fraction: the median over the slabs between 20 % and 60 % of the
    highest slab holding grains (away from the wall layer and the dilute surface).

    Parameters
    ----------
    y : ndarray of shape (n_slabs,)
        Slab centres, increasing (any length unit).
    solid_fraction : ndarray of shape (n_slabs,)

    Returns
    -------
    float
        The median, or the largest solid fraction when no slab lies in that band.

    Examples
    --------
    >>> round(bulk_solid_fraction(np.arange(0.5, 10.0), np.r_[0.6, [0.75] * 7, 0.3, 0.0]), 3)
    0.75
    """
    y, phi = np.asarray(y, dtype=np.float64), np.asarray(solid_fraction, dtype=np.float64)
    top = y[np.flatnonzero(phi > 0)[-1]]
    bulk = (y > 0.2 * top) & (y < 0.6 * top)
    return float(np.median(phi[bulk])) if np.any(bulk) else float(phi.max())


def contact_stress_sums(frame, width):
    """The contact part of one frame's stress, summed per slab of the given width from the base.

    Parameters
    ----------
    frame : Frame
    width : float
        Slab width [m], > 0.

    Returns
    -------
    ndarray of shape (n_slabs, 4)
        sum over contacts of f_i l_j times the branch fraction in the slab [N m/m], flattened
        (xx, xy, yx, yy), for slabs ``[k w, (k + 1) w)`` from ``k = 0`` up to the highest slab a
        branch reaches: :meth:`Profiles.accumulate` takes such sums in place of the frame's own
        contacts (a slab grid that starts at the base holds the same slabs whatever its top).
    """
    y_from, y_to, tensors = contact_branches(frame)
    top = max(float(np.max(y_from, initial=0.0)), float(np.max(y_to, initial=0.0)))
    edges = width * np.arange(math.floor(top / width) + 2, dtype=np.float64)
    sums = np.zeros((edges.shape[0] - 1, 4))
    deposit(segment_slab_fractions(y_from, y_to, edges), tensors.reshape(-1, 4), sums)
    return sums


def _deposit_bodies(frame, edges, sums):
    """Add area, mass, momentum, angular velocity and momentum flux of every body to the slab sums."""
    offsets = frame.vertex_offsets
    owner = np.repeat(np.arange(frame.n_bodies), np.diff(offsets))
    relative = frame.world_vertices() - frame.positions[owner]
    following = np.arange(owner.shape[0]) + 1
    following[offsets[1:] - 1] = offsets[:-1]
    cross = relative[:, 0] * relative[following, 1] - relative[following, 0] * relative[:, 1]
    body_areas = 0.5 * np.add.reduceat(cross, offsets[:-1])
    slab_areas = polygon_slab_areas(offsets, relative[:, 0], frame.positions[owner, 1] + relative[:, 1], edges)
    density = frame.masses / body_areas
    vx, vy = frame.velocities[:, 0], frame.velocities[:, 1]
    values = np.empty((frame.n_bodies, _N_BODY_SUMS))
    values[:, _SOLID] = 1.0
    values[:, _MASS] = density
    values[:, _MOMENTUM_X] = density * vx
    values[:, _MOMENTUM_Y] = density * vy
    values[:, _SPIN] = density * frame.omegas
    values[:, _FLUX_XX] = density * vx * vx
    values[:, _FLUX_XY] = density * vx * vy
    values[:, _FLUX_YY] = density * vy * vy
    deposit(slab_areas, values, sums)


class Profiles:
    """Solid fraction, velocity, rotation, granular temperature and stress in slabs.

    Parameters
    ----------
    grid : SlabGrid
        The slabs; each has area ``A = L w`` per unit depth, with ``L`` the
        periodic length of the frames.
    density : float
        Grain material density ``rho_p`` [kg/m^3], > 0; used by
        :attr:`inertial_number` and :meth:`total_mass`.

    Notes
    -----
    With ``m_bs = m_b a_bs / a_b`` the mass of body ``b`` in slab ``s`` and sums
    running over bodies and the ``n`` frames:

    * ``solid_fraction = sum a_bs / (n A)``;
    * ``velocity = sum m_bs v_b / M_s`` and ``omega = sum m_bs omega_b / M_s``
      with ``M_s = sum m_bs``;
    * fluctuations ``v' = v_b - velocity[s]`` are taken about the time-averaged
      slab velocity, not the slab mean of the same frame, so that the
      time-averaged fields obey the averaged momentum balance with
      ``stress`` as the full momentum flux (kinetic part = Reynolds stress).
      Frame-to-frame motion of a slab as a whole thus counts as fluctuation;
    * ``kinetic_stress = sum m_bs v'_i v'_j / (n A)``;
    * ``granular_temperature = sum m_bs |v'|^2 / (2 M_s)`` [m^2/s^2];
    * ``contact_stress = sum f_i l_j (length fraction of the branch) / (n A)``,
      with the mirror-particle treatment of walls described in
      :mod:`granular_slip.sampling.branches`.

    Stresses are in Pa (N/m per unit depth over m), compression positive.
    Slabs that never held mass have NaN velocity, rotation and temperature and
    zero kinetic stress; ratios of stresses that vanish are NaN.

    Examples
    --------
    >>> from granular_slip.sampling.slabs import SlabGrid
    >>> from granular_slip.sampling.synthetic import square_column
    >>> column = square_column(n_squares=3, side=1e-3, density=1000.0, gravity=9.81,
    ...                        periodic_length=4e-3, dt=1e-4)
    >>> profiles = Profiles(SlabGrid(width=1e-3, y_max=3e-3), density=1000.0).accumulate(column)
    >>> profiles.solid_fraction
    array([0.25, 0.25, 0.25])
    """

    def __init__(self, grid, density):
        if not (math.isfinite(density) and density > 0):
            raise ValueError(f"Profiles: density must be a finite number > 0 [kg/m^3], got {density!r}")
        self._grid = grid
        self._density = float(density)
        self._n_frames = 0
        self._periodic_length = None
        self._body_sums = np.zeros((grid.n_slabs, _N_BODY_SUMS))
        self._contact_sums = np.zeros((grid.n_slabs, 4))
        self._mass_diameter_sum = 0.0
        self._mass_sum = 0.0

    def accumulate(self, frame, contact_sums=None):
        """Add one frame to the averages.

        Parameters
        ----------
        frame : Frame
            Must be periodic along x, with the same period as the frames before.
        contact_sums : ndarray of shape (n, 4), optional
            The contact stress sums to count for this frame instead of its own contacts'
            (:func:`contact_stress_sums`, or their mean over several steps), for slabs from the
            base; slabs beyond this grid's must be zero.

        Returns
        -------
        Profiles
            ``self``.
        """
        length = frame.periodic_length
        if length is None or not length > 0:
            raise ValueError("Profiles.accumulate: the frame must be periodic along x (periodic_length > 0)")
        if self._periodic_length is not None and length != self._periodic_length:
            raise ValueError(
                f"Profiles.accumulate: periodic_length {length!r} differs from {self._periodic_length!r} "
                "of the frames already accumulated"
            )
        if not frame.dt > 0:
            raise ValueError(f"Profiles.accumulate: frame.dt must be > 0 [s], got {frame.dt!r}")
        edges = self._grid.edges
        if contact_sums is not None:
            contact_sums = np.asarray(contact_sums, dtype=np.float64)
            n = min(contact_sums.shape[0], self._grid.n_slabs)
            if contact_sums.ndim != 2 or contact_sums.shape[1] != 4 or np.any(contact_sums[n:] != 0):
                raise ValueError(f"Profiles.accumulate: contact_sums must be (n, 4) sums, zero beyond the grid's "
                                 f"{self._grid.n_slabs} slabs, got shape {contact_sums.shape}")
        _deposit_bodies(frame, edges, self._body_sums)
        if contact_sums is None:
            y_from, y_to, tensors = contact_branches(frame)
            deposit(segment_slab_fractions(y_from, y_to, edges), tensors.reshape(-1, 4), self._contact_sums)
        else:
            self._contact_sums[:n] += contact_sums[:n]
        self._mass_diameter_sum += float(frame.masses @ frame.diameters)
        self._mass_sum += float(frame.masses.sum())
        self._periodic_length = length
        self._n_frames += 1
        return self

    def _require_frames(self):
        if self._n_frames == 0:
            raise RuntimeError("Profiles: no frame accumulated yet; call accumulate(frame) first")

    def _normalised(self, sums):
        """Sums divided by the number of frames and the slab area."""
        self._require_frames()
        return sums / (self._n_frames * self._periodic_length * self._grid.width)

    def _per_mass(self, column):
        masses = self._body_sums[:, _MASS]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(masses > 0, self._body_sums[:, column] / masses, np.nan)

    def _fluctuation_sums(self):
        """sum m_bs v'_i v'_j per slab, shape (n_slabs, 2, 2), about the time-averaged velocity."""
        self._require_frames()
        sums = self._body_sums
        flux = sums[:, [_FLUX_XX, _FLUX_XY, _FLUX_XY, _FLUX_YY]].reshape(-1, 2, 2)
        momentum = sums[:, [_MOMENTUM_X, _MOMENTUM_Y]]
        masses = sums[:, _MASS]
        with np.errstate(divide="ignore", invalid="ignore"):
            mean_flux = np.where(
                (masses > 0)[:, None, None], momentum[:, :, None] * momentum[:, None, :] / masses[:, None, None], 0.0
            )
        return flux - mean_flux

    @property
    def grid(self):
        """SlabGrid: The slabs."""
        return self._grid

    @property
    def density(self):
        """float: Grain material density [kg/m^3]."""
        return self._density

    @property
    def n_frames(self):
        """int: Number of frames accumulated."""
        return self._n_frames

    @property
    def y(self):
        """ndarray of shape (n_slabs,): Slab mid-heights [m] (available before any frame)."""
        return self._grid.centres

    @property
    def solid_fraction(self):
        """ndarray of shape (n_slabs,): Time-averaged area fraction of solid phi."""
        return self._normalised(self._body_sums[:, _SOLID])

    @property
    def velocity(self):
        """ndarray of shape (n_slabs, 2): Mass-weighted mean velocity [m/s]."""
        self._require_frames()
        return np.column_stack((self._per_mass(_MOMENTUM_X), self._per_mass(_MOMENTUM_Y)))

    @property
    def omega(self):
        """ndarray of shape (n_slabs,): Mass-weighted mean angular velocity [rad/s], counter-clockwise positive."""
        self._require_frames()
        return self._per_mass(_SPIN)

    @property
    def granular_temperature(self):
        """ndarray of shape (n_slabs,): Mass-weighted <|v - velocity|^2> / 2 [m^2/s^2].

        Fluctuations are about the time-averaged slab velocity (see Notes of the class).
        """
        trace = np.trace(self._fluctuation_sums(), axis1=1, axis2=2)
        masses = self._body_sums[:, _MASS]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(masses > 0, 0.5 * trace / masses, np.nan)

    @property
    def kinetic_stress(self):
        """ndarray of shape (n_slabs, 2, 2): Streaming part sum m_bs v'_i v'_j / (n A) [Pa]."""
        return self._normalised(self._fluctuation_sums())

    @property
    def contact_stress(self):
        """ndarray of shape (n_slabs, 2, 2): Contact part sum f_i l_j (branch fraction) / (n A) [Pa]."""
        return self._normalised(self._contact_sums.reshape(-1, 2, 2))

    @property
    def stress(self):
        """ndarray of shape (n_slabs, 2, 2): Total stress sigma_ij [Pa], compression positive.

        ``stress[:, 0, 1]`` is sigma_xy = force along x across a horizontal line per unit length.
        """
        return self.kinetic_stress + self.contact_stress

    @property
    def pressure(self):
        """ndarray of shape (n_slabs,): p = (sigma_xx + sigma_yy) / 2 [Pa]."""
        stress = self.stress
        return 0.5 * (stress[:, 0, 0] + stress[:, 1, 1])

    @property
    def shear_stress(self):
        """ndarray of shape (n_slabs,): tau = (sigma_xy + sigma_yx) / 2 [Pa]."""
        stress = self.stress
        return 0.5 * (stress[:, 0, 1] + stress[:, 1, 0])

    def _ratio(self, numerator, denominator):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(denominator != 0, numerator / denominator, np.nan)

    @property
    def mu_star(self):
        """ndarray of shape (n_slabs,): Effective bulk friction tau / p."""
        return self._ratio(self.shear_stress, self.pressure)

    @property
    def sxy_over_syy(self):
        """ndarray of shape (n_slabs,): sigma_xy / sigma_yy."""
        stress = self.stress
        return self._ratio(stress[:, 0, 1], stress[:, 1, 1])

    @property
    def sxy_over_syx(self):
        """ndarray of shape (n_slabs,): sigma_xy / sigma_yx."""
        stress = self.stress
        return self._ratio(stress[:, 0, 1], stress[:, 1, 0])

    @property
    def syy_over_sxx(self):
        """ndarray of shape (n_slabs,): sigma_yy / sigma_xx."""
        stress = self.stress
        return self._ratio(stress[:, 1, 1], stress[:, 0, 0])

    @property
    def shear_rate(self):
        """ndarray of shape (n_slabs,): dv_x/dy [1/s].

        Central differences between neighbouring slabs, one-sided in the two end
        slabs (``numpy.gradient``); NaN next to slabs without mass.
        """
        return np.gradient(self.velocity[:, 0], self.y)

    @property
    def mean_diameter(self):
        """float: Mass-weighted mean area-equivalent diameter of all bodies of all frames [m]."""
        self._require_frames()
        return self._mass_diameter_sum / self._mass_sum

    @property
    def inertial_number(self):
        """ndarray of shape (n_slabs,): I = |dv_x/dy| d / sqrt(p / rho_p), d = :attr:`mean_diameter`.

        NaN where p <= 0.
        """
        pressure = self.pressure
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.sqrt(np.where(pressure > 0, pressure, np.nan) / self._density)
            return np.abs(self.shear_rate) * self.mean_diameter / scale

    def _flux_density(self, v_shift):
        """phi (v_x - v_shift) per slab, zero in slabs without mass."""
        velocity = self._per_mass(_MOMENTUM_X)
        return np.where(self._body_sums[:, _MASS] > 0, self.solid_fraction * (velocity - v_shift), 0.0)

    @property
    def flow_rate(self):
        """float: Q = integral of phi v_x dy over the slabs [m^2/s] (volume per unit time and depth).

        Midpoint sum over slabs; for grains of one density it equals exactly the
        time-averaged ``sum a_b v_x,b / L`` of the bodies inside the grid.
        """
        return float(np.sum(self._flux_density(0.0)) * self._grid.width)

    @property
    def base_velocity(self):
        """float: v_x extrapolated linearly to y = 0 from the two lowest slabs holding mass [m/s]."""
        self._require_frames()
        filled = np.flatnonzero(self._body_sums[:, _MASS] > 0)
        if filled.shape[0] < 2:
            raise ValueError("Profiles.base_velocity: fewer than two slabs hold mass")
        (y0, y1), (v0, v1) = self.y[filled[:2]], self._per_mass(_MOMENTUM_X)[filled[:2]]
        return float(v0 - y0 * (v1 - v0) / (y1 - y0))

    def flow_rate_no_slip(self, v_slip=None):
        """Flow rate of the same profile with its slip removed.

        Parameters
        ----------
        v_slip : float, optional
            Slip velocity to remove [m/s]; default :attr:`base_velocity`.

        Returns
        -------
        float
            integral of phi (v_x - v_slip) dy [m^2/s].
        """
        if v_slip is None:
            v_slip = self.base_velocity
        return float(np.sum(self._flux_density(v_slip)) * self._grid.width)

    def total_mass(self):
        """Coarse-grained mass per frame, rho_p sum_s phi_s A_s [kg/m].

        Equals the mean over frames of the mass of the bodies inside the grid
        when every body has mass ``rho_p`` times its area: a check of the slab areas.

        Returns
        -------
        float
        """
        self._require_frames()
        return self._density * float(self._body_sums[:, _SOLID].sum()) / self._n_frames
