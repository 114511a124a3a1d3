"""Polygon-slab overlap areas against shapely's polygon intersections."""
import numpy as np
import pytest
import shapely

from granular_slip.sampling import coarse, reference
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import make_frame, random_convex_polygon

DIAMETER = 1e-3


def _random_frame(seed, n_bodies=250):
    """Random convex polygons, some straddling the bottom and the top of the grid, plus
    axis-aligned squares with vertices and edges exactly on slab edges."""
    rng = np.random.default_rng(seed)
    length = 30 * DIAMETER
    shapes = [random_convex_polygon(rng, int(n), DIAMETER) for n in rng.integers(3, 12, n_bodies)]
    positions = np.column_stack((length * rng.random(n_bodies), rng.uniform(-0.5, 6.5, n_bodies) * DIAMETER))
    angles = 2 * np.pi * rng.random(n_bodies)
    half = 0.5 * DIAMETER
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    for row in range(4):
        shapes.append(square)
        positions = np.vstack((positions, [[length * rng.random(), (row + 0.5) * DIAMETER]]))
        angles = np.append(angles, 0.0)
    return make_frame(shapes=shapes, positions=positions, angles=angles, density=1.0, periodic_length=length, dt=1.0)


def _vertex_arrays(frame):
    owner = np.repeat(np.arange(frame.n_bodies), np.diff(frame.vertex_offsets))
    vertices = frame.world_vertices()
    return owner, vertices, vertices[:, 0] - frame.positions[owner, 0], vertices[:, 1]


def _shapely_areas(frame, edges):
    owner, vertices, _, _ = _vertex_arrays(frame)
    polygons = [shapely.Polygon(vertices[owner == b]) for b in range(frame.n_bodies)]
    strips = [shapely.box(-1.0, low, 1.0, high) for low, high in zip(edges[:-1], edges[1:])]
    areas = np.array([[polygon.intersection(strip).area for strip in strips] for polygon in polygons])
    return areas, np.array([polygon.area for polygon in polygons])


@pytest.mark.parametrize(("seed", "width"), [(1, 0.1 * DIAMETER), (2, 0.37 * DIAMETER), (3, 1.3 * DIAMETER)])
def test_kernel_and_reference_match_shapely(seed, width):
    frame = _random_frame(seed)
    edges = SlabGrid(width, 6 * DIAMETER).edges
    expected, polygon_areas = _shapely_areas(frame, edges)
    _, _, xs, ys = _vertex_arrays(frame)
    kernel = coarse.polygon_slab_areas(frame.vertex_offsets, xs, ys, edges).dense(edges.shape[0] - 1)
    oracle = reference.polygon_slab_areas(frame.vertex_offsets, xs, ys, edges)
    # Both sides are exact up to rounding, a few ulps of (size x height) per edge: ~2e-15 of the
    # polygon area is observed. 1e-12 of the polygon area leaves a wide margin yet catches any
    # lost or misplaced piece: the smallest pieces cut off by slab edges here are ~2e-9 of the area.
    tolerance = 1e-12 * polygon_areas[:, None]
    assert np.all(np.abs(kernel - expected) <= tolerance)
    assert np.all(np.abs(oracle - expected) <= tolerance)
    straddling = np.count_nonzero(expected > 0, axis=1) >= 2
    assert np.count_nonzero(straddling) > frame.n_bodies // 2  # the test exercises slab edges


def test_areas_sum_to_the_polygon_area_inside_the_grid():
    frame = _random_frame(4)
    edges = SlabGrid(0.2 * DIAMETER, 6 * DIAMETER).edges
    _, _, xs, ys = _vertex_arrays(frame)
    areas = coarse.polygon_slab_areas(frame.vertex_offsets, xs, ys, edges)
    _, polygon_areas = _shapely_areas(frame, edges)
    starts = frame.vertex_offsets[:-1]
    inside = (np.minimum.reduceat(ys, starts) >= 0) & (np.maximum.reduceat(ys, starts) <= edges[-1])
    # Telescoping sum of per-slab integrals: rounding only, as above.
    np.testing.assert_allclose(areas.weights.sum(axis=1)[inside], polygon_areas[inside], rtol=1e-12, atol=0)
    assert np.all(areas.weights.sum(axis=1)[~inside] < polygon_areas[~inside])
