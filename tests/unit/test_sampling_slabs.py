import numpy as np
import pytest

from granular_slip.sampling.slabs import SlabGrid


@pytest.mark.parametrize(
    ("width", "y_max", "n_slabs"),
    [(0.25, 0.6, 3), (0.1, 0.3, 3), (0.1, 0.7, 7), (1.0, 1.0, 1), (1.0, 0.2, 1), (1e-4, 3e-2, 300)],
)
def test_edges_are_multiples_of_the_width_reaching_y_max(width, y_max, n_slabs):
    grid = SlabGrid(width, y_max)
    assert grid.n_slabs == n_slabs
    np.testing.assert_array_equal(grid.edges, width * np.arange(n_slabs + 1))
    assert grid.edges[-1] >= y_max > grid.edges[-2]
    np.testing.assert_allclose(grid.centres, width * (np.arange(n_slabs) + 0.5), rtol=1e-15)


@pytest.mark.parametrize("width", [0.0, -1.0, np.nan, np.inf])
def test_width_must_be_positive(width):
    with pytest.raises(ValueError, match="width must be a finite number > 0"):
        SlabGrid(width, 1.0)


@pytest.mark.parametrize("y_max", [0.0, -1.0, np.nan])
def test_y_max_must_be_positive(y_max):
    with pytest.raises(ValueError, match="y_max must be a finite number > 0"):
        SlabGrid(0.1, y_max)


def test_edges_are_read_only():
    with pytest.raises(ValueError):
        SlabGrid(0.1, 1.0).edges[0] = 1.0
