"""Binding of the compiled coarse-graining kernels.

The one module that imports :mod:`granular_slip.sampling._coarse`: it fixes
dtypes and contiguity, finds which slabs each item touches and allocates the
outputs. Weights come back in a sparse layout, :class:`SlabWeights`.
"""
from typing import NamedTuple

import numpy as np

from granular_slip.sampling import _coarse


class SlabWeights(NamedTuple):
    """Per-item weights on the few slabs each item touches.

    Attributes
    ----------
    first : ndarray of shape (n_items,), intp
        Lowest slab touched by each item.
    counts : ndarray of shape (n_items,), intp
        Number of consecutive slabs touched (0 for an item outside the grid).
    weights : ndarray of shape (n_items, n_span)
        ``weights[i, j]`` belongs to slab ``first[i] + j`` for ``j < counts[i]``; zero beyond.
    """

    first: np.ndarray
    counts: np.ndarray
    weights: np.ndarray

    def dense(self, n_slabs):
        """The same weights as a dense array.

        Parameters
        ----------
        n_slabs : int
            Number of slabs of the grid.

        Returns
        -------
        ndarray of shape (n_items, n_slabs)
        """
        out = np.zeros((self.first.shape[0], n_slabs))
        for j in range(self.weights.shape[1]):
            items = np.flatnonzero(self.counts > j)
            out[items, self.first[items] + j] = self.weights[items, j]
        return out


def slab_ranges(lows, highs, edges):
    """Slabs that an item spanning heights ``[low, high]`` overlaps.

    Slab ``s`` is touched when ``low < edges[s + 1]`` and ``high > edges[s]``.
    An item of zero height (``low == high``) belongs to the slab with
    ``edges[s] <= low < edges[s + 1]``. Parts outside ``[edges[0], edges[-1]]``
    touch no slab.

    Parameters
    ----------
    lows, highs : ndarray of shape (n_items,)
        Lowest and highest point of each item [m], ``lows <= highs``.
    edges : ndarray of shape (n_slabs + 1,)
        Increasing slab edges [m].

    Returns
    -------
    first, counts : ndarray of shape (n_items,), intp
    """
    n_slabs = edges.shape[0] - 1
    first = np.searchsorted(edges, lows, side="right") - 1
    last = np.searchsorted(edges, highs, side="left") - 1
    last = np.where(lows == highs, first, last)
    first_in = np.maximum(first, 0)
    counts = np.minimum(last, n_slabs - 1) - first_in + 1
    counts = np.where((counts > 0) & (first < n_slabs), counts, 0)
    return first_in.astype(np.intp), counts.astype(np.intp)


def polygon_slab_areas(vertex_offsets, xs, ys, edges):
    """Exact area of every polygon inside every slab it touches.

    Parameters
    ----------
    vertex_offsets : ndarray of shape (n_bodies + 1,), int64
        Polygon ``b`` owns vertices ``vertex_offsets[b]:vertex_offsets[b + 1]``,
        counter-clockwise.
    xs : ndarray of shape (n_vertices,)
        Vertex abscissae relative to a point of their polygon, e.g. its centre [m];
        the areas do not depend on that point, the rounding error does.
    ys : ndarray of shape (n_vertices,)
        Vertex heights [m].
    edges : ndarray of shape (n_slabs + 1,)
        Slab edges [m].

    Returns
    -------
    SlabWeights
        ``weights`` are areas [m^2] (per unit depth).
    """
    vertex_offsets = np.ascontiguousarray(vertex_offsets, dtype=np.int64)
    xs = np.ascontiguousarray(xs, dtype=np.float64)
    ys = np.ascontiguousarray(ys, dtype=np.float64)
    edges = np.ascontiguousarray(edges, dtype=np.float64)
    starts = vertex_offsets[:-1]
    first, counts = slab_ranges(np.minimum.reduceat(ys, starts), np.maximum.reduceat(ys, starts), edges)
    areas = np.zeros((first.shape[0], int(counts.max(initial=0))))
    _coarse.polygon_slab_areas(vertex_offsets, xs, ys, edges, first, counts, areas)
    return SlabWeights(first, counts, areas)


def segment_slab_fractions(y_from, y_to, edges):
    """Fraction of the length of every straight segment inside every slab it touches.

    Parameters
    ----------
    y_from, y_to : ndarray of shape (n_segments,)
        Heights of the two end points [m].
    edges : ndarray of shape (n_slabs + 1,)
        Slab edges [m].

    Returns
    -------
    SlabWeights
        ``weights`` are length fractions in [0, 1]; a horizontal segment inside
        the grid has fraction 1 in its slab.
    """
    y_from = np.ascontiguousarray(y_from, dtype=np.float64)
    y_to = np.ascontiguousarray(y_to, dtype=np.float64)
    edges = np.ascontiguousarray(edges, dtype=np.float64)
    first, counts = slab_ranges(np.minimum(y_from, y_to), np.maximum(y_from, y_to), edges)
    fractions = np.zeros((first.shape[0], int(counts.max(initial=0))))
    _coarse.segment_slab_fractions(y_from, y_to, edges, first, counts, fractions)
    return SlabWeights(first, counts, fractions)


def deposit(slab_weights, values, sums):
    """Add ``weight * value`` of every item to the sums of the slabs it touches.

    Parameters
    ----------
    slab_weights : SlabWeights
        Weights of ``n_items`` items.
    values : ndarray of shape (n_items, n_quantities)
        Quantities carried by each item.
    sums : ndarray of shape (n_slabs, n_quantities), float64, C-contiguous
        Slab sums, updated in place.

    Returns
    -------
    ndarray
        ``sums``.
    """
    if not (sums.dtype == np.float64 and sums.flags.c_contiguous):
        raise ValueError("deposit: sums must be a C-contiguous float64 array")
    values = np.ascontiguousarray(values, dtype=np.float64)
    _coarse.deposit(slab_weights.first, slab_weights.counts, slab_weights.weights, values, sums)
    return sums
