"""Does the coarse-grained stress at the base carry the weight of the bed?

In steady, fully developed chute flow the normal stress at height y balances the
weight of the grains above it, sigma_yy(y) = rho_p g cos(theta) integral_y^top phi dy'.
Averaged over the lowest slab [0, w], with phi uniform within each slab, the
weight is rho_p g cos(theta) w (phi_0 / 2 + sum_{k >= 1} phi_k). The layering of
grains on a flat base makes phi vary within the lowest slab, which this
expectation ignores.

The base stresses of a run's series (impulses summed over every step) balance
the weight to the change of momentum (``momentum_balance_error``). The profile
stresses instead average single-step contact forces of the window's frames, one
step in ``sampling_interval / dt``: their wall value scatters about the weight
by its sampling error, which the profiles' batch-means error ``stress_sem``
measures. :func:`wall_slab_balance` says by how many such errors a run misses.

>>> import numpy as np
>>> y = np.array([0.5e-3, 1.5e-3, 2.5e-3])
>>> phi = np.array([0.8, 0.8, 0.4])
>>> weight = wall_slab_weight(y, phi, density=1000.0, gravity=10.0, angle_deg=60.0)
>>> round(weight, 6)  # 1000 * 10 * 0.5 * 1e-3 * (0.4 + 0.8 + 0.4)
8.0
>>> stress = np.zeros((3, 2, 2)); stress[0, 1, 1] = 8.4
>>> error = np.zeros((3, 2, 2)); error[0, 1, 1] = 0.2
>>> balance = wall_slab_balance({"y": y, "solid_fraction": phi, "stress": stress, "stress_sem": error},
...                             density=1000.0, gravity=10.0, angle_deg=60.0)
>>> round(balance.ratio, 6), round(balance.error, 6), round(balance.residual, 6)
(1.05, 0.025, 2.0)
"""
import math
from dataclasses import dataclass

import numpy as np


def wall_slab_weight(y, solid_fraction, density, gravity, angle_deg):
    """The weight of the bed averaged over the lowest slab, normal to the base [Pa].

    Parameters
    ----------
    y : ndarray of shape (n_slabs,)
        Slab centres [m], equally spaced from half a slab above the base.
    solid_fraction : ndarray of shape (n_slabs,)
        phi of each slab.
    density : float
        rho_p [kg/m^3].
    gravity : float
        g [m/s^2].
    angle_deg : float
        Inclination theta [degrees].

    Returns
    -------
    float
        rho_p g cos(theta) w (phi_0 / 2 + sum_{k >= 1} phi_k), w the slab width.
    """
    phi = np.asarray(solid_fraction, dtype=np.float64)
    width = float(y[1] - y[0]) if len(y) > 1 else 2.0 * float(y[0])
    return float(density * gravity * math.cos(math.radians(angle_deg)) * width * (phi[0] / 2 + np.sum(phi[1:])))


@dataclass(frozen=True)
class WallSlabBalance:
    """sigma_yy of the lowest slab against the weight above it.

    Attributes
    ----------
    ratio : float
        sigma_yy / weight.
    error : float
        The batch-means error of sigma_yy, over the weight (NaN without it).
    residual : float
        (sigma_yy - weight) / error: the miss in standard errors.
    """

    ratio: float
    error: float
    residual: float


def wall_slab_balance(profile, density, gravity, angle_deg):
    """:class:`WallSlabBalance` of a run's profiles.

    Parameters
    ----------
    profile : mapping
        Arrays ``y``, ``solid_fraction``, ``stress`` (n_slabs, 2, 2) [Pa] and ``stress_sem``
        (n_slabs, 2, 2) [Pa], as in a campaign's ``profiles/<name>.npz``.
    density, gravity, angle_deg : float
        As :func:`wall_slab_weight`.

    Returns
    -------
    WallSlabBalance
    """
    weight = wall_slab_weight(profile["y"], profile["solid_fraction"], density, gravity, angle_deg)
    sigma, error = float(profile["stress"][0, 1, 1]), float(profile["stress_sem"][0, 1, 1])
    return WallSlabBalance(ratio=sigma / weight, error=error / weight,
                           residual=(sigma - weight) / error if error > 0 else math.nan)
