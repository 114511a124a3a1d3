"""Contact stress sums given to the profiles in place of a frame's own contacts (run.contact_stress =
"every_step"): a frame's own sums reproduce its profile exactly; sums the grid cannot hold are refused."""
import numpy as np
import pytest

from granular_slip.sampling import Profiles, SlabGrid, WallSlip
from granular_slip.sampling.profiles import contact_stress_sums
from granular_slip.sampling.synthetic import square_column

SIDE = 1e-3


def _column():
    return square_column(n_squares=4, side=SIDE, density=1000.0, gravity=9.81, periodic_length=4 * SIDE, dt=1e-4)


def test_a_frames_own_sums_give_its_profile_bit_for_bit():
    frame = _column()
    grid = SlabGrid(width=0.5 * SIDE, y_max=6 * SIDE)  # a taller grid than the sums reach
    own = Profiles(grid, 1000.0).accumulate(frame)
    given = Profiles(grid, 1000.0).accumulate(frame, contact_stress_sums(frame, 0.5 * SIDE))
    np.testing.assert_array_equal(given.stress, own.stress)
    np.testing.assert_array_equal(given.solid_fraction, own.solid_fraction)
    assert np.any(own.contact_stress != 0)


def test_the_sums_reach_the_highest_branch_and_no_further():
    frame = _column()  # four squares stacked on the base: branches up to the top square's centre
    sums = contact_stress_sums(frame, 0.5 * SIDE)
    assert sums.shape == (8, 4)  # slabs of 0.5 mm to y = 3.5 mm, the highest centre at 3.5 mm
    assert np.any(sums[-2] != 0)


def test_sums_the_grid_cannot_hold_are_refused():
    frame = _column()
    grid = SlabGrid(width=SIDE, y_max=2 * SIDE)
    with pytest.raises(ValueError, match=r"contact_sums must be \(n, 4\) sums, zero beyond the grid's 2 slabs"):
        Profiles(grid, 1000.0).accumulate(frame, contact_stress_sums(frame, SIDE))
    with pytest.raises(ValueError, match="contact_sums must be"):
        Profiles(grid, 1000.0).accumulate(frame, np.zeros((2, 3)))


def test_wall_slip_needs_one_sum_per_frame():
    frame = _column()
    with pytest.raises(ValueError, match="WallSlip.compute: 1 contact_sums for 2 frames"):
        WallSlip(SlabGrid(width=SIDE, y_max=5 * SIDE), 1000.0).compute([frame, frame], [np.zeros((5, 4))])
