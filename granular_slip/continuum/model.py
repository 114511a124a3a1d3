"""The steady, fully developed chute flow of a mu(I) continuum, and three boundary conditions at its base.

A layer of thickness H on a plane inclined at theta, y from the base. With the
solid fraction uniform along y (it is a function of I, and I turns out uniform)
the momentum balance gives ``sigma_xy = rho_p phi g sin(theta) (H - y)`` and
``sigma_yy = rho_p phi g cos(theta) (H - y)``: the stress ratio is tan(theta) at
every depth (the letter's ``sigma_xy = rho g sin(theta) (y - H)``, its density
the bulk one, rho_p phi). The rheology relates that ratio to the inertial number
``I = gamma_dot d / sqrt(sigma_yy / rho_p)``, so I solves ``mu(I) = tan(theta)``
and Bagnold's profile follows::

    v(y) = v_slip + (2/3) (I / d) sqrt(phi g cos(theta)) (H^(3/2) - (H - y)^(3/2))

(y and H in metres). The normal stress of the rheology is sigma_yy, the one the
momentum balance fixes: the letter finds sigma_xx != sigma_yy, so the pressure
(sigma_xx + sigma_yy) / 2 would need a closure the chute does not provide.

At the base (``BOUNDARY_CONDITIONS``):

* ``"no-slip"``: v(0) = 0;
* ``"coulomb"``: sliding friction mu_pw. The base's stress ratio is tan(theta):
  below mu_pw it sticks (v_slip = 0), at or above it slides and the flow
  accelerates, with no steady state (:class:`NoSteadyFlow`);
* ``"slip-law"``: the letter's ``v_slip = A (r / (1 - r))^B gamma_dot_w d`` with
  ``r = tan(theta) / mu_pw`` and gamma_dot_w the shear rate at y = 0; r >= 1 has
  no steady solution either.

The flow rate is that of the package's runs (:attr:`granular_slip.sampling.Profiles.flow_rate`):
``Q = integral_0^H phi v dy`` [m^2/s], volume of grains per unit time and unit
width of the chute.

>>> rheology = Rheology(mu_s=0.45, mu_2=1.05, I_0=0.8, phi_max=0.77, phi_min=0.54)
>>> flow = chute_flow(29.0, 33.0, 0.8, diameter=1e-3, gravity=9.81, density=1000.0,
...                   rheology=rheology, boundary="no-slip")
>>> round(flow.inertial_number, 4), round(flow.flow_rate, 5)
(0.1683, 0.0244)
"""
import math
from dataclasses import dataclass

import numpy as np

from granular_slip.analysis.fit import slip_law

#: The boundary conditions of :func:`chute_flow`.
BOUNDARY_CONDITIONS = ("no-slip", "coulomb", "slip-law")


class NoSteadyFlow(ValueError):
    """The base cannot hold the layer: tan(theta) >= mu_pw, and the flow accelerates."""


@dataclass(frozen=True, kw_only=True)
class Rheology:
    """mu(I) = mu_s + (mu_2 - mu_s) / (I_0 / I + 1) and phi(I) = phi_max - (phi_max - phi_min) I / I_ref.

    Attributes
    ----------
    mu_s, mu_2 : float
        Friction at I -> 0 and I -> infinity, 0 < mu_s < mu_2.
    I_0 : float
        I at which mu is halfway between them, > 0.
    phi_max : float
        Solid fraction at I = 0, in (0, 1].
    phi_min : float, optional
        Solid fraction at I = I_ref, in (0, phi_max]; default phi_max (a constant phi).
    I_ref : float
        > 0; default 1.
    """

    mu_s: float
    mu_2: float
    I_0: float
    phi_max: float
    phi_min: float | None = None
    I_ref: float = 1.0

    def __post_init__(self):
        if self.phi_min is None:
            object.__setattr__(self, "phi_min", self.phi_max)
        if not 0 < self.mu_s < self.mu_2 < math.inf:
            raise ValueError(f"Rheology: need 0 < mu_s < mu_2, got mu_s = {self.mu_s!r}, mu_2 = {self.mu_2!r}")
        if not 0 < self.I_0 < math.inf:
            raise ValueError(f"Rheology: I_0 must be finite and > 0, got {self.I_0!r}")
        if not 0 < self.phi_min <= self.phi_max <= 1:
            raise ValueError(f"Rheology: need 0 < phi_min <= phi_max <= 1, got phi_min = {self.phi_min!r}, "
                             f"phi_max = {self.phi_max!r}")
        if not 0 < self.I_ref < math.inf:
            raise ValueError(f"Rheology: I_ref must be finite and > 0, got {self.I_ref!r}")

    def friction(self, inertial_number):
        """mu(I), for I >= 0 (float or ndarray)."""
        inertial_number = np.asarray(inertial_number, dtype=np.float64)
        return self.mu_s + (self.mu_2 - self.mu_s) * inertial_number / (self.I_0 + inertial_number)

    def inertial_number(self, friction):
        """I with mu(I) = ``friction``: I_0 (mu - mu_s) / (mu_2 - mu).

        Raises
        ------
        ValueError
            ``friction`` outside (mu_s, mu_2): no flow below, no steady one above.
        """
        if not self.mu_s < friction < self.mu_2:
            raise ValueError(f"tan(theta) = {friction:.6g} must lie in (mu_s, mu_2) = "
                             f"({self.mu_s:.6g}, {self.mu_2:.6g}), theta in ({math.degrees(math.atan(self.mu_s)):.4g}, "
                             f"{math.degrees(math.atan(self.mu_2)):.4g}) degrees")
        return self.I_0 * (friction - self.mu_s) / (self.mu_2 - friction)

    def solid_fraction(self, inertial_number):
        """phi(I), clipped below at 0 (float or ndarray)."""
        inertial_number = np.asarray(inertial_number, dtype=np.float64)
        return np.maximum(self.phi_max - (self.phi_max - self.phi_min) * inertial_number / self.I_ref, 0.0)


@dataclass(frozen=True)
class SlipLaw:
    """v_slip / (gamma_dot_w d) = A (r / (1 - r))^B, r = mu_w / mu_pw (A > 0, B > 0)."""

    A: float
    B: float

    def __post_init__(self):
        if not (0 < self.A < math.inf and 0 < self.B < math.inf):
            raise ValueError(f"SlipLaw: A and B must be finite and > 0, got A = {self.A!r}, B = {self.B!r}")


@dataclass(frozen=True, eq=False)
class ChuteFlow:
    """A steady chute flow of :func:`chute_flow`.

    Attributes
    ----------
    y : ndarray of shape (n_points,)
        Heights from the base to the surface [m].
    velocity, solid_fraction, shear_rate, normal_stress, shear_stress : ndarray of shape (n_points,)
        v_x [m/s], phi, dv_x/dy [1/s], sigma_yy and sigma_xy [Pa] at ``y``.
    inertial_number : float
        I, uniform.
    v_slip : float
        v(0) [m/s].
    wall_shear_rate : float
        gamma_dot at y = 0 [1/s].
    flow_rate : float
        Q = integral of phi v dy [m^2/s], exact.
    """

    y: np.ndarray
    velocity: np.ndarray
    solid_fraction: np.ndarray
    shear_rate: np.ndarray
    normal_stress: np.ndarray
    shear_stress: np.ndarray
    inertial_number: float
    v_slip: float
    wall_shear_rate: float
    flow_rate: float


def _positive(name, value):
    if not (isinstance(value, (int, float)) and 0 < value < math.inf):
        raise ValueError(f"chute_flow: {name} must be finite and > 0, got {value!r}")


def _slip_velocity(boundary, ratio, slip, wall_shear_rate, diameter):
    """v_slip [m/s] under ``boundary`` at r = tan(theta) / mu_pw."""
    if boundary == "no-slip":
        return 0.0
    if ratio >= 1.0:
        raise NoSteadyFlow(f"{boundary}: tan(theta) / mu_pw = {ratio:.6g} >= 1: the base slides and the layer "
                           "accelerates, no steady flow")
    if boundary == "coulomb":
        return 0.0
    return float(slip_law(ratio, slip.A, slip.B)) * wall_shear_rate * diameter


def chute_flow(angle_deg, height, mu_pw, *, diameter, gravity, density, rheology, boundary, slip=None,
               n_points=201):
    """The steady flow of a layer of ``height`` diameters at ``angle_deg`` (module docstring).

    Parameters
    ----------
    angle_deg : float
        theta [degrees], in (atan mu_s, atan mu_2) of the rheology.
    height : float
        H, the layer's thickness [d], > 0.
    mu_pw : float
        Particle-wall friction coefficient, > 0 (unused by ``"no-slip"``).
    diameter : float
        d [m], > 0.
    gravity : float
        g [m/s^2], > 0.
    density : float
        rho_p, the grains' density [kg/m^3], > 0 (enters the stresses only).
    rheology : Rheology
    boundary : {"no-slip", "coulomb", "slip-law"}
    slip : SlipLaw, optional
        Required by ``"slip-law"`` and only by it.
    n_points : int
        Points of the profiles, >= 2, evenly spaced from 0 to H.

    Returns
    -------
    ChuteFlow

    Raises
    ------
    NoSteadyFlow
        ``"coulomb"`` or ``"slip-law"`` with tan(theta) >= mu_pw.
    ValueError
        Any other input out of its range.
    """
    if boundary not in BOUNDARY_CONDITIONS:
        raise ValueError(f"chute_flow: boundary = {boundary!r} must be one of {', '.join(BOUNDARY_CONDITIONS)}")
    if (slip is not None) != (boundary == "slip-law"):
        raise ValueError(f"chute_flow: slip (a SlipLaw) is required by boundary 'slip-law' and only by it; "
                         f"got boundary = {boundary!r}, slip = {slip!r}")
    for name, value in (("height", height), ("mu_pw", mu_pw), ("diameter", diameter), ("gravity", gravity),
                        ("density", density)):
        _positive(name, value)
    if not (isinstance(n_points, int) and n_points >= 2):
        raise ValueError(f"chute_flow: n_points must be an integer >= 2, got {n_points!r}")
    if not 0 < angle_deg < 90:
        raise ValueError(f"chute_flow: angle_deg must lie in (0, 90), got {angle_deg!r}")
    theta = math.radians(angle_deg)
    try:
        inertial = rheology.inertial_number(math.tan(theta))
    except ValueError as error:
        raise ValueError(f"chute_flow: angle_deg = {angle_deg!r}: {error}") from None
    phi = float(rheology.solid_fraction(inertial))
    depth = height * diameter
    y = np.linspace(0.0, depth, n_points)
    scale = math.sqrt(phi * gravity * math.cos(theta))  # sqrt(sigma_yy / (rho_p (H - y))) [m^(1/2)/s]
    shear_rate = inertial / diameter * scale * np.sqrt(depth - y)
    wall_shear_rate = float(shear_rate[0])
    v_slip = _slip_velocity(boundary, math.tan(theta) / mu_pw, slip, wall_shear_rate, diameter)
    velocity = v_slip + (2.0 / 3.0) * inertial / diameter * scale * (depth ** 1.5 - (depth - y) ** 1.5)
    flow_rate = phi * (v_slip * depth + 0.4 * inertial / diameter * scale * depth ** 2.5)
    normal_stress = density * phi * gravity * math.cos(theta) * (depth - y)
    return ChuteFlow(y=y, velocity=velocity, solid_fraction=np.full(n_points, phi), shear_rate=shear_rate,
                     normal_stress=normal_stress, shear_stress=math.tan(theta) * normal_stress,
                     inertial_number=float(inertial), v_slip=float(v_slip), wall_shear_rate=wall_shear_rate,
                     flow_rate=float(flow_rate))
