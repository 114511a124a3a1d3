"""Uniform shear with slip, v_x = shear_rate y + slip, on a lattice of diamonds."""
import dataclasses

import numpy as np
import pytest

from granular_slip.sampling.profiles import Profiles
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import shear_lattice

N_ROWS, SPACING, SHEAR_RATE, SLIP, DENSITY = 24, 4e-4, 7.3, 0.41, 1000.0


def _advected(frame, time):
    """The same lattice after `time`: every grain carried along x by its velocity, wrapped
    into the period. Slab averages depend only on heights, so the profiles must not change."""
    positions = frame.positions + time * frame.velocities
    positions[:, 0] %= frame.periodic_length
    return dataclasses.replace(frame, time=time, positions=positions, angles=frame.angles + time * frame.omegas)


@pytest.fixture(scope="module")
def profiles():
    lattice = shear_lattice(n_rows=N_ROWS, n_columns=5, row_spacing=SPACING, shear_rate=SHEAR_RATE, slip=SLIP,
                            density=DENSITY, dt=1e-4)
    profiles = Profiles(SlabGrid(SPACING, (N_ROWS + 3) * SPACING), DENSITY)
    for time in (0.0, 3e-4, 1.1e-3):
        profiles.accumulate(_advected(lattice, time))
    return profiles


# Slabs s whose neighbourhood [y - 2b, y + 2b] lies inside the lattice (see shear_lattice).
COMPLETE = np.arange(2, N_ROWS)
INTERIOR = COMPLETE[1:-1]  # central differences reach one slab further


def test_velocity_is_the_shear_profile_in_complete_slabs(profiles):
    expected = SHEAR_RATE * profiles.y[COMPLETE] + SLIP
    # Exact in exact arithmetic; rounding of ~1e2 summed pieces: 1e-12 of the largest speed.
    np.testing.assert_allclose(profiles.velocity[COMPLETE, 0], expected, rtol=0, atol=1e-12 * expected.max())
    np.testing.assert_array_equal(profiles.velocity[COMPLETE, 1], 0.0)


def test_shear_rate_is_recovered_in_the_interior(profiles):
    # Differences of velocities ~ shear_rate H over 2 b: relative rounding ~1e-16 H/b ~ 1e-14.
    np.testing.assert_allclose(profiles.shear_rate[INTERIOR], SHEAR_RATE, rtol=1e-10)


def test_slip_is_the_intercept_of_the_interior_profile(profiles):
    slope, intercept = np.polyfit(profiles.y[INTERIOR], profiles.velocity[INTERIOR, 0], 1)
    # A least-squares line through exactly linear data: rounding only.
    assert intercept == pytest.approx(SLIP, rel=1e-10)
    assert slope == pytest.approx(SHEAR_RATE, rel=1e-10)


def test_rotation_and_solid_fraction(profiles):
    filled = profiles.solid_fraction > 1e-9
    # Every grain spins at -shear_rate/2, so every mass-weighted mean is that value up to rounding.
    np.testing.assert_allclose(profiles.omega[filled], -0.5 * SHEAR_RATE, rtol=1e-13)
    # Diamonds of area 2 (1.5 b)^2 per 6 b x b cell.
    np.testing.assert_allclose(profiles.solid_fraction[COMPLETE], 0.75, rtol=1e-12)


def test_flow_rate_with_and_without_slip(profiles):
    heights = 1.5 * SPACING + SPACING * np.arange(N_ROWS)
    length = 5 * 6 * SPACING
    area = 2 * (1.5 * SPACING) ** 2
    # Exact for one density: sum a_b v_b / L over the rows of 5 diamonds.
    expected = 5 * area * np.sum(SHEAR_RATE * heights + SLIP) / length
    assert profiles.flow_rate == pytest.approx(expected, rel=1e-12)
    expected_no_slip = 5 * area * np.sum(SHEAR_RATE * heights) / length
    assert profiles.flow_rate_no_slip(v_slip=SLIP) == pytest.approx(expected_no_slip, rel=1e-12)
