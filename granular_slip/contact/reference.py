"""NumPy oracles of the compiled contact kernels, written for clarity, not speed."""
import numpy as np

from granular_slip.contact.relative_motion import RelativeMotion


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
    """Speeds of the bodies relative to the layer-averaged flow, by NumPy: the oracle of
    :func:`granular_slip.contact.relative_motion.relative_motion`, with its parameters and
    return value (np.unique, np.bincount and np.interp where the kernel walks the bodies
    sorted by height)."""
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
