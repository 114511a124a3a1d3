"""The four segments of a step's contacts for the two-thread sweep.

The domain is cut into two strips along x (periodic: at x = 0 and x = L/2; open: at the median
of the body centres). Segments 0 and 1 hold the contacts inside strip 0 and strip 1 (a wall
contact belongs to its grain's strip), segments 2 and 3 the contacts across the cut at L/2 and
across the cut at 0. Segments 0 and 1 share no body, nor do 2 and 3 unless a body reaches
across both cuts (a domain of a few grains); then every crossing contact goes to segment 2 and
segment 3 is empty. The bodies are renumbered strip by strip for the sweep, so that the two
threads write apart in memory.
"""
import numpy as np


def strip_segments(bodies, points, positions, periodic_length):
    """The contacts' visiting order and the bounds of its four segments.

    Parameters
    ----------
    bodies : ndarray of shape (n_contacts, 2)
        Body indices of each contact, a wall as a negative index in column 0.
    points : ndarray of shape (n_contacts, 2)
        Contact points [m].
    positions : ndarray of shape (n_bodies, 2)
        Body centres [m].
    periodic_length : float or None
        Period along x [m]; None for an open domain.

    Returns
    -------
    order : ndarray of shape (n_contacts,), int64
        A permutation of the contacts, segment after segment, each segment in the contacts'
        own order.
    segments : ndarray of shape (5,), int64
        Bounds of the four segments in ``order``: 0, b1, b2, b3, n_contacts.
    body_order : ndarray of shape (n_bodies,), int64
        The bodies of strip 0, then those of strip 1, each in index order.
    """
    x = positions[:, 0]
    if periodic_length is not None:
        x = np.mod(x, periodic_length)
        strip = x >= 0.5 * periodic_length
    else:
        strip = x >= (np.median(x) if x.size else 0.0)
    side1 = strip[bodies[:, 1]]
    side0 = np.where(bodies[:, 0] >= 0, strip[np.maximum(bodies[:, 0], 0)], side1)
    segment = np.where(side1, 1, 0)
    crossing = side0 != side1
    if periodic_length is not None:
        px = np.mod(points[:, 0], periodic_length)
        at_zero = (px < 0.25 * periodic_length) | (px >= 0.75 * periodic_length)
    else:
        at_zero = np.zeros(bodies.shape[0], dtype=bool)
    segment = np.where(crossing, np.where(at_zero, 3, 2), segment)
    if _share_a_body(bodies[segment == 2], bodies[segment == 3]):
        segment[segment == 3] = 2
    order = np.argsort(segment, kind="stable").astype(np.int64)
    counts = np.bincount(segment, minlength=4)
    segments = np.concatenate(([0], np.cumsum(counts))).astype(np.int64)
    return order, segments, np.argsort(strip, kind="stable").astype(np.int64)


def _share_a_body(first, second):
    """Whether two sets of contacts (body index pairs) touch a common body (walls excluded)."""
    a = first[first >= 0]
    b = second[second >= 0]
    return bool(np.intersect1d(a, b).size)
