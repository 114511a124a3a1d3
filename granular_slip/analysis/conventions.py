"""The conventions the letter leaves unstated, as named readings of a run's wall quantities.

The letter's slip number is v_slip / (gamma_dot d_p) "at the wall", with neither
reading defined. A :class:`Convention` names one reading of each, applied to a
run's ``runs.csv`` row and its committed profiles (``profiles/<name>.npz``): no
new simulation.

Shear rate gamma_dot (:data:`SHEAR_RATES`), from the slab profile v_x(y):

* ``"layers 2-4"`` (the package's): least-squares slope through the slab
  centres in [1 d, 4 d] (:func:`granular_slip.sampling.band_shear_rate`);
* ``"layers 1-2"``: the slope between the two lowest slab centres;
* ``"Bagnold at the wall"``: the wall value of the Bagnold profile fitted to the
  bulk (:func:`granular_slip.analysis.shear.bagnold_fit`);
* ``"depth average"``: (v_x(h) - v_slip) / h, h the free surface.

With ``strain_rate=True`` gamma_dot is read as the strain-rate component
D_xy = (1/2) dv_x/dy instead of the velocity gradient.

Slip velocity v_slip (:data:`SLIP_VELOCITIES`):

* ``"base grains"`` (the package's): the mean centre velocity of the grains
  pressing on the base (:mod:`granular_slip.sampling.wall`);
* ``"first layer"``: v_x of the lowest slab (centre 0.5 d), the velocity at the
  centre of gravity of the first layer of grains;
* ``"extrapolated"``: the line through the slabs of ``"layers 2-4"`` at y = 0;
* ``"Bagnold at the wall"``: the Bagnold fit of the bulk at y = 0;
* ``"sliding part"``: the velocity of the base grains' material points at
  their base contacts (the slip without its rolling part).

The rolling part is omega d / 2 of the same grains: the base grains' for
``"base grains"`` and ``"sliding part"`` (the latter then has no rolling part by
construction and reports the base grains' ratio), the lowest slab's mean omega
for the profile readings. The flow-rate excess is Q / (Q - v_slip int phi dy) - 1.

Wall friction mu_w of r = mu_w / mu_pw (:data:`WALL_FRICTIONS`): the base's tangential over
normal traction of every step of the window (the package's), |sigma_xy / sigma_yy| of the lowest
slab (the letter's definition, from the mirror-particle stress), or tan theta (its value under the
momentum balance, which the letter finds).

A reading that is not positive (a Bagnold extrapolation below zero) gives NaN,
and a convention with fewer than three positive points has no fit.
"""
import math
from dataclasses import dataclass

import numpy as np

from granular_slip.analysis.fit import LETTER_SLIP_LAWS, fit_slip_law
from granular_slip.analysis.scaling import diameter
from granular_slip.analysis.shear import bagnold_fit, free_surface
from granular_slip.sampling import SHEAR_RATE_BAND, band_shear_rate

SHEAR_RATES = ("layers 2-4", "layers 1-2", "Bagnold at the wall", "depth average")
SLIP_VELOCITIES = ("base grains", "first layer", "extrapolated", "Bagnold at the wall", "sliding part")
WALL_FRICTIONS = ("base traction", "wall-slab stress", "tan theta")
#: The band of ``"layers 1-2"`` [d].
FIRST_LAYERS_BAND = (0.0, 2.0)


@dataclass(frozen=True)
class Convention:
    """One reading of the slip number.

    Attributes
    ----------
    shear_rate : str
        A name of :data:`SHEAR_RATES`.
    slip_velocity : str
        A name of :data:`SLIP_VELOCITIES`.
    strain_rate : bool
        gamma_dot read as D_xy = (1/2) dv_x/dy.
    wall_friction : str
        A name of :data:`WALL_FRICTIONS`.
    """

    shear_rate: str = "layers 2-4"
    slip_velocity: str = "base grains"
    strain_rate: bool = False
    wall_friction: str = "base traction"

    def __post_init__(self):
        if self.shear_rate not in SHEAR_RATES:
            raise ValueError(f"Convention.shear_rate = {self.shear_rate!r} must be one of {', '.join(SHEAR_RATES)}")
        if self.slip_velocity not in SLIP_VELOCITIES:
            raise ValueError(f"Convention.slip_velocity = {self.slip_velocity!r} must be one of "
                             f"{', '.join(SLIP_VELOCITIES)}")
        if self.wall_friction not in WALL_FRICTIONS:
            raise ValueError(f"Convention.wall_friction = {self.wall_friction!r} must be one of "
                             f"{', '.join(WALL_FRICTIONS)}")

    @property
    def label(self):
        """str: "v_slip <reading> / gamma_dot <reading>", with "D_xy" when read as a strain rate, and
        the wall friction when it is not the base traction."""
        rate = f"D_xy of {self.shear_rate}" if self.strain_rate else self.shear_rate
        friction = "" if self.wall_friction == "base traction" else f", μ_w {self.wall_friction}"
        return f"v_slip {self.slip_velocity} / γ̇ {rate}{friction}"


#: The package's own reading.
PACKAGE_CONVENTION = Convention()


def all_conventions():
    """Every combination of :data:`SLIP_VELOCITIES`, :data:`SHEAR_RATES`, the strain-rate reading and
    :data:`WALL_FRICTIONS`."""
    return [Convention(rate, slip, strain, friction) for friction in WALL_FRICTIONS for slip in SLIP_VELOCITIES
            for rate in SHEAR_RATES for strain in (False, True)]


@dataclass(frozen=True)
class WallReading:
    """A run's wall quantities under one convention.

    Attributes
    ----------
    ratio : float
        r = mu_w / mu_pw [1].
    v_slip, v_rolling : float
        [m/s]; v_rolling = omega d / 2 of the grains read (clockwise positive).
    shear_rate : float
        gamma_dot [1/s] (D_xy when the convention reads a strain rate).
    slip_number : float
        v_slip / (shear_rate d) [1]; NaN when either reading is not positive.
    inertial_number : float
        shear_rate d / sqrt(p_w / rho_p) [1], p_w the pressure of the wall slab: the run's
        ``inertial_number_wall`` scaled by shear_rate / ``gamma_dot_wall``.
    rolling_over_sliding : float
        v_rolling / v_sliding [1]: v_sliding the base grains' contact-point velocity for the
        base-grain readings, v_slip - v_rolling for the profile readings.
    flow_rate_excess : float
        Q / (Q - v_slip int phi dy) - 1 [1].
    """

    ratio: float
    v_slip: float
    v_rolling: float
    shear_rate: float
    slip_number: float
    inertial_number: float
    rolling_over_sliding: float
    flow_rate_excess: float


def wall_reading(row, profile, convention):
    """Read a run's slip number under ``convention``.

    Parameters
    ----------
    row : dict
        A row of runs.csv (SI units).
    profile : mapping
        Its profiles: ``y`` (n_slabs,) [m], ``velocity`` (n_slabs, 2) [m/s], ``omega`` (n_slabs,)
        [rad/s], ``solid_fraction`` (n_slabs,), and for the wall-slab stress ``sxy_over_syy``
        (n_slabs,).
    convention : Convention

    Returns
    -------
    WallReading
    """
    d = diameter(row)
    y = np.asarray(profile["y"], dtype=np.float64)
    vx = np.asarray(profile["velocity"], dtype=np.float64)[:, 0]
    phi = np.asarray(profile["solid_fraction"], dtype=np.float64)
    first_rolling = -float(profile["omega"][0]) * d / 2
    # the Bagnold fit of the bulk, fitted once when either reading takes it
    if "Bagnold at the wall" in (convention.slip_velocity, convention.shear_rate):
        bulk = bagnold_fit(y / d, vx, phi)
    if convention.slip_velocity in ("base grains", "sliding part"):
        v_slip = row["v_slip"] if convention.slip_velocity == "base grains" else row["v_sliding"]
        v_rolling = row["v_rolling"]
        sliding = row["v_sliding"]
    else:
        if convention.slip_velocity == "first layer":
            v_slip = float(vx[0])
        elif convention.slip_velocity == "extrapolated":
            band = (y >= SHEAR_RATE_BAND[0] * d) & (y <= SHEAR_RATE_BAND[1] * d) & np.isfinite(vx)
            v_slip = float(np.polyval(np.polyfit(y[band], vx[band], 1), 0.0))
        else:
            v_slip = bulk.wall_velocity
        v_rolling, sliding = first_rolling, v_slip - first_rolling
    if convention.shear_rate == "layers 2-4":
        rate = band_shear_rate(y, vx, d, SHEAR_RATE_BAND)
    elif convention.shear_rate == "layers 1-2":
        rate = band_shear_rate(y, vx, d, FIRST_LAYERS_BAND)
    elif convention.shear_rate == "Bagnold at the wall":
        rate = bulk.wall_shear_rate / d
    else:
        surface = free_surface(y / d, phi) * d
        filled = np.isfinite(vx)
        rate = (float(np.interp(surface, y[filled], vx[filled])) - v_slip) / surface
    if convention.strain_rate:
        rate *= 0.5
    positive = v_slip > 0 and rate > 0
    if convention.wall_friction == "base traction":
        friction = row["mu_w"]
    elif convention.wall_friction == "wall-slab stress":
        friction = abs(float(profile["sxy_over_syy"][0]))
    else:
        friction = row["tan_theta"]
    solid = float(np.sum(np.where(np.isfinite(vx), phi, 0.0)) * (y[1] - y[0]))
    flow = row["flow_rate"]
    return WallReading(
        ratio=float(friction / row["mu_pw"]), v_slip=float(v_slip), v_rolling=float(v_rolling), shear_rate=float(rate),
        slip_number=float(v_slip / (rate * d)) if positive else math.nan,
        inertial_number=float(row["inertial_number_wall"] * abs(rate) / row["gamma_dot_wall"]),
        rolling_over_sliding=float(v_rolling / sliding) if sliding != 0 else math.nan,
        flow_rate_excess=float(flow / (flow - v_slip * solid) - 1.0),
    )


@dataclass(frozen=True)
class ConventionFit:
    """The slip law of a set of runs under one convention.

    Attributes
    ----------
    convention : Convention
    n_runs, n_points : int
        Runs read, and those with a positive slip number (the fit's points).
    A, B : float
        NaN when fewer than 3 points.
    A_ci, B_ci : tuple of float
        95 % bootstrap intervals (NaN without a fit).
    inertial_number, rolling_over_sliding, flow_rate_excess : tuple of float
        (min, max) over the runs.
    method : str or None
        The fit's estimator and intervals (``SlipLawFit.method``); None without a fit.
    """

    convention: Convention
    n_runs: int
    n_points: int
    A: float
    B: float
    A_ci: tuple
    B_ci: tuple
    inertial_number: tuple
    rolling_over_sliding: tuple
    flow_rate_excess: tuple
    method: str | None = None


def fit_convention(rows, profiles, convention, *, n_bootstrap=2000, seed=0):
    """Fit the slip law of ``rows`` read under ``convention``.

    Parameters
    ----------
    rows : list of dict
        runs.csv rows (the runs a published fit uses).
    profiles : list of mapping
        Their profiles, in the same order.
    convention : Convention
    n_bootstrap, seed : int
        As :func:`granular_slip.analysis.fit.fit_slip_law`.

    Returns
    -------
    ConventionFit
    """
    readings = [wall_reading(row, profile, convention) for row, profile in zip(rows, profiles)]
    points = [(reading.ratio, reading.slip_number) for reading in readings
              if math.isfinite(reading.slip_number) and 0 < reading.ratio < 1]
    nan2 = (math.nan, math.nan)
    if len(points) >= 3:
        fit = fit_slip_law(*zip(*points), n_bootstrap=n_bootstrap, seed=seed)
        A, B, A_ci, B_ci = fit.A, fit.B, tuple(map(float, fit.A_ci)), tuple(map(float, fit.B_ci))
        method = fit.method
    else:
        A, B, A_ci, B_ci, method = math.nan, math.nan, nan2, nan2, None

    def span(name):
        values = [getattr(r, name) for r in readings if math.isfinite(getattr(r, name))]
        return (float(min(values)), float(max(values))) if values else nan2

    return ConventionFit(convention, len(rows), len(points), float(A), float(B), A_ci, B_ci,
                         span("inertial_number"), span("rolling_over_sliding"), span("flow_rate_excess"), method)


def letter_score(fit, shape, *, floor_A, floor_B):
    """The decision rule's distance of a fit from the letter's law, in units of its uncertainty.

    z = max(|A - A_L| / s_A, |B - B_L| / s_B), s the half width of the fit's 95 % interval but at
    least the scatter between realisations: ``floor_A`` A (relative) and ``floor_B`` (absolute).

    Parameters
    ----------
    fit : ConventionFit or SlipLawFit-like
        With ``A``, ``B``, ``A_ci``, ``B_ci``.
    shape : {"elongated", "regular"}
    floor_A, floor_B : float
        >= 0.

    Returns
    -------
    float
        NaN without a fit.
    """
    if not (math.isfinite(fit.A) and math.isfinite(fit.B)):
        return math.nan
    letter_A, letter_B = LETTER_SLIP_LAWS[shape]
    s_A = max(0.5 * (fit.A_ci[1] - fit.A_ci[0]), floor_A * fit.A)
    s_B = max(0.5 * (fit.B_ci[1] - fit.B_ci[0]), floor_B)
    return float(max(abs(fit.A - letter_A) / s_A, abs(fit.B - letter_B) / s_B))
