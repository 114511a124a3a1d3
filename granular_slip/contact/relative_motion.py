"""How fast each body moves relative to the flow around it.

A chute's free surface can move at several metres per second while its grains
move slowly relative to each other. What matters for contact detection and for
an instability is the relative motion, so both are measured against a
reference flow field V(y): the mean velocity of the bodies in each horizontal
layer, interpolated linearly in y between the layers' mean heights and
continued along the outer segments to the lowest and highest body. A layer
whose mean height lies within half a layer of the one below joins it, so the
field's nodes are at least half a layer apart.

Because V is piecewise linear, |V(y) - V(y')| <= shear |y - y'|, with ``shear``
its steepest slope. For any two bodies i and j,

    |v_i - v_j| + |omega_i| r_i + |omega_j| r_j <= s_i + s_j + shear |y_i - y_j|,

with s_i = |v_i - V(y_i)| + |omega_i| r_i. The bound holds for any layering;
horizontal layers make it tight for flows along x, such as the chute.

The field is computed by the compiled kernel ``_relative.layered_speeds`` in one walk
of the bodies sorted by height; :func:`granular_slip.contact.reference.relative_motion`
is its NumPy oracle.
"""
from dataclasses import dataclass

import numpy as np

from granular_slip.contact import _relative


@dataclass(frozen=True)
class RelativeMotion:
    """Speeds relative to the layered flow field of one configuration.

    Attributes
    ----------
    speeds : ndarray of shape (n_bodies,)
        s_i = |v_i - V(y_i)| + |omega_i| r_i, the fastest vertex of body i in the
        frame of the local flow [m/s].
    shear : float
        Steepest slope |dV/dy| of the flow field [1/s].
    """

    speeds: np.ndarray
    shear: float


def relative_motion(positions, velocities, radii, layer):
    """Speeds of the bodies relative to the layer-averaged flow.

    Parameters
    ----------
    positions : ndarray of shape (n_bodies, 2)
        Centres [m].
    velocities : ndarray of shape (n_bodies, 3)
        (v_x, v_y, omega) [m/s, m/s, rad/s].
    radii : ndarray of shape (n_bodies,)
        Bounding radii [m].
    layer : float
        Height of the layers the flow field averages over [m] > 0.

    Returns
    -------
    RelativeMotion
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    n = positions.shape[0]
    order = np.argsort(positions[:, 1], kind="stable")
    speeds = np.empty(n)
    shear = _relative.layered_speeds(positions, np.ascontiguousarray(velocities, dtype=np.float64),
                                     np.ascontiguousarray(radii, dtype=np.float64), float(layer), order,
                                     np.empty(n, dtype=np.int64), np.empty((n + 2, 4)), speeds)
    return RelativeMotion(speeds=speeds, shear=shear)
