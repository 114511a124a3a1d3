"""Every compiled kernel against its NumPy oracle, on random data with a fixed seed."""
import numpy as np
import pytest

from granular_slip.sampling import coarse, reference
from granular_slip.sampling.synthetic import random_convex_polygon


def _edges(n_slabs=40, width=0.1):
    return width * np.arange(n_slabs + 1)


def test_polygon_slab_areas_matches_reference():
    rng = np.random.default_rng(11)
    shapes = [random_convex_polygon(rng, int(n), 0.7) for n in rng.integers(3, 9, 120)]
    angles = 2 * np.pi * rng.random(len(shapes))
    centres = rng.uniform(-0.5, 4.5, (len(shapes), 2))
    xs, ys = [], []
    for shape, angle, centre in zip(shapes, angles, centres):
        c, s = np.cos(angle), np.sin(angle)
        xs.append(c * shape[:, 0] - s * shape[:, 1])
        ys.append(centre[1] + s * shape[:, 0] + c * shape[:, 1])
    offsets = np.concatenate(([0], np.cumsum([len(shape) for shape in shapes])))
    xs, ys, edges = np.concatenate(xs), np.concatenate(ys), _edges()
    kernel = coarse.polygon_slab_areas(offsets, xs, ys, edges).dense(40)
    # Different algorithms (edge integrals vs clipping + shoelace): rounding-level agreement
    # relative to the polygon size squared (~0.4).
    np.testing.assert_allclose(kernel, reference.polygon_slab_areas(offsets, xs, ys, edges), rtol=0, atol=1e-14)


def test_segment_slab_fractions_matches_reference():
    rng = np.random.default_rng(12)
    edges = _edges()
    y_from = rng.uniform(-0.5, 4.5, 300)
    y_to = y_from + rng.normal(0.0, 0.4, 300)
    # Horizontal segments, end points on edges, a segment along a whole slab, outside the grid.
    y_to[:20] = y_from[:20]
    y_from[20:30] = edges[rng.integers(0, 41, 10)]
    y_to[30:40] = edges[rng.integers(0, 41, 10)]
    y_from[40:45], y_to[40:45] = edges[5:10], edges[6:11]
    y_from[45:48] = y_to[45:48] = edges[[0, 17, 40]]
    y_from[48:50], y_to[48:50] = -1.0, -0.5
    kernel = coarse.segment_slab_fractions(y_from, y_to, edges).dense(40)
    # Fractions lie in [0, 1] and are computed from the same clamped lengths: 1e-14 absolute.
    np.testing.assert_allclose(kernel, reference.segment_slab_fractions(y_from, y_to, edges), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(kernel[45:48].sum(axis=1), [1.0, 1.0, 0.0])  # top edge is outside
    np.testing.assert_array_equal(kernel[48:50], 0.0)


def test_deposit_matches_reference():
    rng = np.random.default_rng(13)
    y_from = rng.uniform(-0.5, 4.5, 200)
    fractions = coarse.segment_slab_fractions(y_from, y_from + rng.normal(0.0, 0.6, 200), _edges())
    values = rng.normal(size=(200, 5))
    sums = np.full((40, 5), 0.25)
    coarse.deposit(fractions, values, sums)
    expected = 0.25 + reference.deposit(fractions.dense(40), values)
    # Sums of ~10 terms of order 1 in a different order: 1e-13 absolute.
    np.testing.assert_allclose(sums, expected, rtol=0, atol=1e-13)


def test_deposit_refuses_non_contiguous_sums():
    fractions = coarse.segment_slab_fractions(np.array([0.05]), np.array([0.15]), _edges())
    with pytest.raises(ValueError, match="C-contiguous float64"):
        coarse.deposit(fractions, np.ones((1, 2)), np.zeros((2, 40)).T)


def test_slab_ranges_cover_exactly_the_touched_slabs():
    edges = _edges(4, 1.0)
    lows = np.array([0.5, 1.0, -1.0, 1.0, 3.5, 4.0, -2.0, 2.0])
    highs = np.array([0.7, 2.0, 5.0, 1.0, 4.5, 4.0, -1.0, 2.0])
    first, counts = coarse.slab_ranges(lows, highs, edges)
    np.testing.assert_array_equal(first, [0, 1, 0, 1, 3, 4, 0, 2])
    np.testing.assert_array_equal(counts, [1, 1, 4, 1, 1, 0, 0, 1])
