"""Slip velocity, its split, wall shear rate, wall friction and inertial number."""
import dataclasses
import math

import numpy as np
import pytest

from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import make_frame, shear_lattice
from granular_slip.sampling.wall import SHEAR_RATE_BAND, WallSlip, band_shear_rate

N_ROWS, N_COLUMNS, SPACING, DENSITY, DT = 20, 4, 4e-4, 1000.0, 1e-4
RADIUS = 1.5 * SPACING  # half-diagonal of the lattice diamonds
DIAMETER = math.sqrt(4 * 2 * RADIUS**2 / math.pi)
R_N, R_T = 3e-6, -1.2e-6


def _lattice(shear_rate, slip):
    return shear_lattice(n_rows=N_ROWS, n_columns=N_COLUMNS, row_spacing=SPACING, shear_rate=shear_rate, slip=slip,
                         density=DENSITY, dt=DT, base_impulses=(R_N, R_T))


def _wall(band=(1.1, 5.0), mu_w_method="contacts"):
    # Slab centres from 1.1 d = 2.6 b up lie in complete slabs of the lattice (see shear_lattice),
    # where the velocity profile is exactly linear.
    return WallSlip(SlabGrid(SPACING, (N_ROWS + 3) * SPACING), DENSITY, band=band, mu_w_method=mu_w_method)


@pytest.mark.parametrize(("shear_rate", "slip"), [(7.3, 0.41), (12.0, -6.0 * RADIUS), (0.0, 0.2)])
def test_slip_and_its_sliding_and_rolling_parts(shear_rate, slip):
    wall = _wall().compute([_lattice(shear_rate, slip)] * 2)
    # Bottom row: centre at height r, contact at its lower corner (arm = (0, -r)), omega = -shear_rate/2.
    assert wall.n_samples == 2 * N_COLUMNS
    # Exact sums of equal terms: rounding only.
    assert wall.v_slip == pytest.approx(shear_rate * RADIUS + slip, rel=1e-13, abs=1e-15)
    assert wall.v_sliding == pytest.approx(slip + 0.5 * shear_rate * RADIUS, rel=1e-13, abs=1e-15)
    assert wall.v_rolling == pytest.approx(0.25 * shear_rate * DIAMETER, rel=1e-13, abs=1e-15)
    # The documented remainder of the split, <omega (d/2 - h)> with h = r.
    remainder = -0.5 * shear_rate * (0.5 * DIAMETER - RADIUS)
    assert wall.v_slip - wall.v_sliding - wall.v_rolling == pytest.approx(remainder, abs=1e-13 * (abs(slip) + 1))


def test_rolling_without_sliding_has_no_sliding_part():
    shear_rate = 9.0
    wall = _wall().compute([_lattice(shear_rate, -0.5 * shear_rate * RADIUS)])  # contact points at rest
    assert wall.v_sliding == pytest.approx(0.0, abs=1e-15)
    assert wall.v_slip > 0 and wall.v_rolling > 0


def test_wall_shear_rate_is_the_slope_in_the_band():
    wall = _wall().compute([_lattice(7.3, 0.41)])
    # Least squares through exactly linear slab velocities: rounding only.
    assert wall.shear_rate == pytest.approx(7.3, rel=1e-10)
    # A band reaching down into the incomplete slabs next to the base, where the lattice's slab
    # velocities are not on the line, gives another slope: the band is used.
    low = _wall(band=(0.0, 3.0)).compute([_lattice(7.3, 0.41)])
    assert abs(low.shear_rate - 7.3) > 1e-3
    default = WallSlip(SlabGrid(SPACING, (N_ROWS + 3) * SPACING), DENSITY)
    assert default.band == SHEAR_RATE_BAND == (1.0, 4.0)


@pytest.mark.parametrize("mu_w_method", ["contacts", "stress"])
def test_wall_friction_by_both_methods(mu_w_method):
    wall = _wall(mu_w_method=mu_w_method).compute([_lattice(7.3, 0.41)])
    # The lowest slab holds only bottom-row diamonds, all with one velocity, and only mirror
    # branches: its stress is the base traction, so both methods give |r_t| / r_n to rounding.
    assert wall.mu_w == pytest.approx(abs(R_T) / R_N, rel=1e-12)
    assert wall.mu_w_method == mu_w_method


def test_pressure_and_inertial_number_at_the_wall():
    wall = _wall().compute([_lattice(7.3, 0.41)])
    length = N_COLUMNS * 6 * SPACING
    pressure = 0.5 * N_COLUMNS * R_N / DT / length  # sigma_xx = 0 in the lowest slab
    assert wall.pressure == pytest.approx(pressure, rel=1e-12)
    assert wall.inertial_number == pytest.approx(7.3 * DIAMETER / math.sqrt(pressure / DENSITY), rel=1e-10)
    assert wall.profiles.n_frames == 1


def test_grains_count_once_and_only_when_pressed():
    half = 0.5e-3
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    frame = make_frame(
        shapes=[square, square], positions=[[1e-3, half], [3e-3, half]], velocities=[[0.2, 0.0], [5.0, 0.0]],
        omegas=[-10.0, 0.0], density=DENSITY, periodic_length=6e-3, dt=DT,
        contact_bodies=[[-1, 0], [-1, 0], [-1, 1]],
        contact_points=[[1e-3 - half, 0.0], [1e-3 + half, 0.0], [3e-3, 0.0]],
        contact_normals=[[0.0, 1.0]] * 3, contact_impulses=[[1e-6, 0.0], [2e-6, 1e-7], [0.0, 0.0]],
    )
    wall = _wall(band=(0.0, 3.0)).compute([frame])
    assert wall.n_samples == 1  # square 1 has a contact without normal impulse
    assert wall.v_slip == pytest.approx(0.2, rel=1e-14)
    assert wall.v_sliding == pytest.approx(0.2 - 10.0 * half, rel=1e-14)  # mean arm (0, -half)
    assert wall.mu_w == pytest.approx(1e-7 / 3e-6, rel=1e-12)
    assert wall.points_per_grain == 2.0 and math.isnan(wall.sliding_fraction)
    # |r_t| / r_n = 0 and 0.05 at the two pressing points of square 1
    assert WallSlip(SlabGrid(SPACING, 1e-2), DENSITY, band=(0.0, 3.0), friction=0.05).compute([frame]).sliding_fraction == 0.5
    assert WallSlip(SlabGrid(SPACING, 1e-2), DENSITY, band=(0.0, 3.0), friction=0.06).compute([frame]).sliding_fraction == 0.0


@pytest.mark.parametrize(("friction", "fraction"), [(abs(R_T) / R_N, 1.0), (0.9 * abs(R_T) / R_N, 1.0),
                                                     (1.01 * abs(R_T) / R_N, 0.0)])
def test_sliding_fraction_counts_points_at_the_coulomb_limit(friction, fraction):
    wall = WallSlip(SlabGrid(SPACING, (N_ROWS + 3) * SPACING), DENSITY, band=(1.1, 5.0), friction=friction)
    wall.compute([_lattice(7.3, 0.41)])
    assert wall.sliding_fraction == fraction and wall.points_per_grain == 1.0


def test_errors():
    with pytest.raises(RuntimeError, match="not computed yet"):
        _ = _wall().v_slip
    with pytest.raises(ValueError, match="band"):
        WallSlip(SlabGrid(SPACING, 1e-2), DENSITY, band=(3.0, 1.0))
    with pytest.raises(ValueError, match="friction must be a finite number >= 0"):
        WallSlip(SlabGrid(SPACING, 1e-2), DENSITY, friction=-0.1)
    with pytest.raises(ValueError, match="mu_w_method"):
        WallSlip(SlabGrid(SPACING, 1e-2), DENSITY, mu_w_method="slabs")
    with pytest.raises(ValueError, match="density"):
        WallSlip(SlabGrid(SPACING, 1e-2), -1.0)
    lattice = _lattice(7.3, 0.41)
    with pytest.raises(ValueError, match="no grain touches the base"):
        _wall().compute([dataclasses.replace(lattice, contact_impulses=np.zeros_like(lattice.contact_impulses))])
    with pytest.raises(ValueError, match="no base wall"):
        _wall().compute([dataclasses.replace(lattice, wall_points=np.array([[0.0, 1e-3]]))])
    with pytest.raises(ValueError, match="fewer than two slabs"):
        _wall(band=(30.0, 40.0)).compute([lattice])


def test_band_shear_rate_is_the_slope_over_the_band():
    y = (np.arange(10) + 0.5) * 1e-3
    velocity = 0.2 + 40.0 * y
    velocity[0] = 5.0  # outside the default band: ignored
    velocity[6] = np.nan  # an empty slab: skipped
    assert band_shear_rate(y, velocity, 1e-3) == pytest.approx(40.0, rel=1e-12)


@pytest.mark.parametrize("scale", [0.9, 0.999, 1.0, 1.001, 1.1])
def test_default_band_takes_the_same_slabs_whatever_the_polydispersity(scale):
    # Slabs one nominal diameter wide; the mass-weighted mean diameter sits a little above or below
    # it. The default band's edges lie on slab faces, so it always fits the 2nd to 4th layers.
    y = (np.arange(10) + 0.5) * 1e-3
    velocity = np.array([0.0, 1.0, 3.0, 4.0, 9.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    expected = np.polyfit(y[1:4], velocity[1:4], 1)[0]
    assert band_shear_rate(y, velocity, scale * 1e-3) == pytest.approx(expected, rel=1e-12)


def test_a_band_edge_on_a_slab_centre_depends_on_the_diameter():
    # Why the default is not (0.5, 3.5): a shift of d by 0.1 % takes or drops the first layer.
    y = (np.arange(10) + 0.5) * 1e-3
    velocity = np.array([0.0, 2.0, 3.0, 4.5, 9.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    below, above = (band_shear_rate(y, velocity, d, (0.5, 3.5)) for d in (0.999e-3, 1.001e-3))
    assert abs(below / above - 1) > 0.1


def test_band_shear_rate_needs_two_slabs():
    with pytest.raises(ValueError, match="fewer than two slabs"):
        band_shear_rate(np.array([0.5e-3, 1.5e-3]), np.array([0.0, 1.0]), 1e-3)
