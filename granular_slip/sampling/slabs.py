"""Slabs parallel to the flat base of the chute."""
import math

import numpy as np


class SlabGrid:
    """Slabs of equal width stacked on the base ``y = 0``.

    The slab edges are ``0, w, 2 w, ..., n w`` with ``n`` the smallest integer
    such that ``n w >= y_max``. Slab ``s`` is ``[s w, (s + 1) w]``; each slab
    spans the whole periodic length of the chute and unit depth.

    Parameters
    ----------
    width : float
        Slab width ``w`` [m], > 0.
    y_max : float
        Height the slabs must reach [m], > 0.

    Examples
    --------
    >>> SlabGrid(width=0.25, y_max=0.6).edges
    array([0.  , 0.25, 0.5 , 0.75])
    """

    def __init__(self, width, y_max):
        if not (math.isfinite(width) and width > 0):
            raise ValueError(f"SlabGrid: width must be a finite number > 0 [m], got {width!r}")
        if not (math.isfinite(y_max) and y_max > 0):
            raise ValueError(f"SlabGrid: y_max must be a finite number > 0 [m], got {y_max!r}")
        n_slabs = max(1, math.ceil(y_max / width))
        if (n_slabs - 1) * width >= y_max:
            n_slabs -= 1
        self._width = float(width)
        self._y_max = float(y_max)
        self._edges = self._width * np.arange(n_slabs + 1, dtype=np.float64)
        self._edges.flags.writeable = False

    @property
    def width(self):
        """float: Slab width [m]."""
        return self._width

    @property
    def y_max(self):
        """float: Height the slabs were asked to reach [m] (``edges[-1] >= y_max``)."""
        return self._y_max

    @property
    def n_slabs(self):
        """int: Number of slabs."""
        return self._edges.shape[0] - 1

    @property
    def edges(self):
        """ndarray of shape (n_slabs + 1,): Slab edges [m], read-only."""
        return self._edges

    @property
    def centres(self):
        """ndarray of shape (n_slabs,): Slab mid-heights [m]."""
        return 0.5 * (self._edges[:-1] + self._edges[1:])

    def __repr__(self):
        return f"SlabGrid(width={self._width!r}, y_max={self._y_max!r})"
