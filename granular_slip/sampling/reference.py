"""NumPy oracles of the compiled kernels, written for clarity, not speed.

Each returns dense arrays over all slabs and uses a different algorithm from
its kernel (clipping instead of edge integrals, interval intersection instead
of clamped sweeps, ``np.add.at`` instead of loops), so that a test comparing
the two checks the slab ranges as well as the arithmetic.
"""
import numpy as np


def _clip_half_plane(polygon, height, keep_below):
    """Sutherland-Hodgman clip of a polygon (k, 2) to ``y <= height`` or ``y >= height``."""
    sign = 1.0 if keep_below else -1.0
    inside = sign * (height - polygon[:, 1]) >= 0.0
    clipped = []
    for i in range(polygon.shape[0]):
        current, following = polygon[i], polygon[(i + 1) % polygon.shape[0]]
        current_in, following_in = inside[i], inside[(i + 1) % polygon.shape[0]]
        if current_in:
            clipped.append(current)
        if current_in != following_in:
            t = (height - current[1]) / (following[1] - current[1])
            clipped.append(current + t * (following - current))
    return np.array(clipped).reshape(-1, 2)


def _shoelace(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def polygon_slab_areas(vertex_offsets, xs, ys, edges):
    """Area of every counter-clockwise polygon in every slab, by clipping.

    Parameters
    ----------
    vertex_offsets : ndarray of shape (n_bodies + 1,)
    xs, ys : ndarray of shape (n_vertices,)
        Vertex coordinates [m] (``xs`` relative to any point).
    edges : ndarray of shape (n_slabs + 1,)
        Slab edges [m].

    Returns
    -------
    ndarray of shape (n_bodies, n_slabs)
        [m^2]
    """
    n_slabs = edges.shape[0] - 1
    vertices = np.column_stack((xs, ys))
    areas = np.zeros((vertex_offsets.shape[0] - 1, n_slabs))
    for b in range(areas.shape[0]):
        polygon = vertices[vertex_offsets[b] : vertex_offsets[b + 1]]
        for s in range(n_slabs):
            strip = _clip_half_plane(polygon, edges[s], keep_below=False)
            if strip.shape[0] >= 3:
                strip = _clip_half_plane(strip, edges[s + 1], keep_below=True)
            areas[b, s] = _shoelace(strip) if strip.shape[0] >= 3 else 0.0
    return areas


def segment_slab_fractions(y_from, y_to, edges):
    """Fraction of the length of every segment in every slab.

    Parameters
    ----------
    y_from, y_to : ndarray of shape (n_segments,)
        End-point heights [m].
    edges : ndarray of shape (n_slabs + 1,)

    Returns
    -------
    ndarray of shape (n_segments, n_slabs)
        Overlap of the height interval with each slab divided by its height
        range; a horizontal segment gets 1 in the slab ``[e_s, e_{s+1})`` holding it.
    """
    low = np.minimum(y_from, y_to)[:, None]
    high = np.maximum(y_from, y_to)[:, None]
    overlap = np.clip(np.minimum(high, edges[None, 1:]) - np.maximum(low, edges[None, :-1]), 0.0, None)
    span = high - low
    flat = (low >= edges[None, :-1]) & (low < edges[None, 1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(span > 0.0, overlap / span, flat.astype(np.float64))


def deposit(weights, values):
    """Slab sums of ``weights[i, s] * values[i, q]`` over items ``i``.

    Parameters
    ----------
    weights : ndarray of shape (n_items, n_slabs)
    values : ndarray of shape (n_items, n_quantities)

    Returns
    -------
    ndarray of shape (n_slabs, n_quantities)
    """
    items, slabs = np.nonzero(weights)
    sums = np.zeros((weights.shape[1], values.shape[1]))
    np.add.at(sums, slabs, weights[items, slabs, None] * values[items])
    return sums
