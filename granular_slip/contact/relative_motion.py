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
"""
from dataclasses import dataclass

import numpy as np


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


def _merge_close_layers(rows, y, layer):
    """Layer indices with each layer whose mean height lies within layer / 2 of the one below
    merged into it, bottom up: a row of grains split by a layer boundary would otherwise give two
    nodes at almost the same height and a needlessly steep field."""
    counts = np.bincount(rows)
    sums = np.bincount(rows, y)
    merged = np.empty(counts.shape[0], dtype=np.int64)
    group, group_count, group_sum = -1, 0, 0.0
    for k in range(counts.shape[0]):
        if group < 0 or sums[k] / counts[k] - group_sum / group_count >= 0.5 * layer:
            group, group_count, group_sum = group + 1, 0, 0.0
        group_count += counts[k]
        group_sum += sums[k]
        merged[k] = group
    return merged[rows]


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
    y = positions[:, 1]
    # only the filled layers: a grain far above the bed costs no empty ones
    _, rows = np.unique(np.floor((y - np.min(y)) / layer), return_inverse=True)
    rows = _merge_close_layers(rows, y, layer)
    counts = np.bincount(rows)
    heights = np.bincount(rows, y) / counts
    means = np.column_stack([np.bincount(rows, velocities[:, k]) / counts for k in (0, 1)])
    shear = 0.0
    if heights.shape[0] > 1:
        slopes = np.diff(means, axis=0) / np.diff(heights)[:, None]
        shear = float(np.max(np.hypot(slopes[:, 0], slopes[:, 1])))
        # the outer segments continue to the lowest and highest body
        ends = np.array([np.min(y), np.max(y)])
        heights = np.concatenate(([ends[0]], heights, [ends[1]]))
        means = np.vstack((means[0] + slopes[0] * (ends[0] - heights[1]), means,
                           means[-1] + slopes[-1] * (ends[1] - heights[-2])))
    flow = np.column_stack([np.interp(y, heights, means[:, k]) for k in (0, 1)])
    speeds = np.hypot(*(velocities[:, :2] - flow).T) + np.abs(velocities[:, 2]) * radii
    return RelativeMotion(speeds=speeds, shear=shear)
