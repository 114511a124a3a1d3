"""A resting column of squares with its exact static contact impulses."""
import numpy as np
import pytest

from granular_slip.sampling.profiles import Profiles
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import square_column

N, SIDE, DENSITY, GRAVITY, LENGTH = 12, 1e-3, 1000.0, 9.81, 5e-3
WEIGHT = DENSITY * SIDE**2 * GRAVITY  # of one square, per unit depth [N/m]


def _profiles(width, points_per_contact):
    column = square_column(n_squares=N, side=SIDE, density=DENSITY, gravity=GRAVITY, periodic_length=LENGTH,
                           dt=1e-4, points_per_contact=points_per_contact)
    return Profiles(SlabGrid(width, (N + 2) * SIDE), DENSITY).accumulate(column)


@pytest.mark.parametrize("points_per_contact", [1, 2])
def test_normal_stress_is_the_weight_above(points_per_contact):
    # Branch stresses give, per slab, the mean over the slab of the force across horizontal lines,
    # a step function of y; it equals the linear rho g int_y^H phi at slab centres when the slabs
    # are one square high (the step function minus the line has zero mean over each square).
    profiles = _profiles(SIDE, points_per_contact)
    phi, width = profiles.solid_fraction, profiles.grid.width
    above = width * (0.5 * phi + (np.cumsum(phi[::-1])[::-1] - phi))  # int from the centre to the top
    expected = DENSITY * GRAVITY * above
    # Sums of ~N exact terms: rounding only; 1e-10 relative to the base stress.
    np.testing.assert_allclose(profiles.stress[:, 1, 1], expected, rtol=0, atol=1e-10 * N * WEIGHT / LENGTH)
    assert profiles.stress[0, 1, 1] == pytest.approx((N - 0.5) * WEIGHT / LENGTH, rel=1e-12)


@pytest.mark.parametrize("points_per_contact", [1, 2])
def test_no_stress_jump_at_the_base(points_per_contact):
    # Quarter-square slabs never contain a centre, so each holds the exact force across its lines:
    # the weight of the squares whose centres are above it. The two slabs under the first centre
    # are crossed only by the mirror branches and must carry the full weight, total / L.
    profiles = _profiles(0.25 * SIDE, points_per_contact)
    centres_above = np.array([np.count_nonzero((np.arange(N) + 0.5) * SIDE > y) for y in profiles.y])
    np.testing.assert_allclose(profiles.stress[:, 1, 1], centres_above * WEIGHT / LENGTH, rtol=1e-12, atol=0)
    np.testing.assert_allclose(profiles.stress[:2, 1, 1], N * WEIGHT / LENGTH, rtol=1e-12)


@pytest.mark.parametrize("width", [SIDE, 0.25 * SIDE, 0.3 * SIDE])
def test_no_shear_and_no_horizontal_stress(width):
    profiles = _profiles(width, 2)
    # Vertical branches and vertical forces only, no motion: these components are exactly zero.
    np.testing.assert_array_equal(profiles.stress[:, 0, 1], 0.0)
    np.testing.assert_array_equal(profiles.stress[:, 1, 0], 0.0)
    np.testing.assert_array_equal(profiles.stress[:, 0, 0], 0.0)
    np.testing.assert_array_equal(profiles.kinetic_stress, 0.0)
