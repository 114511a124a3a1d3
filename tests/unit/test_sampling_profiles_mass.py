"""Coarse-grained mass and solid fraction; errors before any frame."""
import numpy as np
import pytest

from granular_slip.sampling.profiles import Profiles
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import make_frame, random_convex_polygon

DENSITY = 2500.0
DIAMETER = 1e-3


def _random_frame(rng, n_bodies=200, length=20 * DIAMETER, height=8 * DIAMETER):
    sizes = DIAMETER * rng.uniform(0.9, 1.1, n_bodies)
    shapes = [random_convex_polygon(rng, int(n), size) for n, size in zip(rng.integers(3, 9, n_bodies), sizes)]
    reach = np.array([np.linalg.norm(shape, axis=1).max() for shape in shapes])
    positions = np.column_stack((length * rng.random(n_bodies), reach + (height - 2 * reach) * rng.random(n_bodies)))
    return make_frame(
        shapes=shapes,
        positions=positions,
        angles=2 * np.pi * rng.random(n_bodies),
        velocities=rng.normal(size=(n_bodies, 2)),
        density=DENSITY,
        periodic_length=length,
        dt=1e-4,
    )


def test_coarse_grained_mass_is_the_total_mass():
    rng = np.random.default_rng(5)
    frames = [_random_frame(rng) for _ in range(3)]
    profiles = Profiles(SlabGrid(0.13 * DIAMETER, 8 * DIAMETER), DENSITY)
    for frame in frames:
        profiles.accumulate(frame)
    assert all(0 < frame.world_vertices()[:, 1].min() and frame.world_vertices()[:, 1].max() < 8 * DIAMETER
               for frame in frames)
    expected = np.mean([frame.masses.sum() for frame in frames])
    # Exact areas; the only error is rounding in ~1e4 slab pieces: 1e-12 relative.
    assert profiles.total_mass() == pytest.approx(expected, rel=1e-12)


def test_bodies_partly_outside_the_grid_count_for_their_inside_part():
    rng = np.random.default_rng(6)
    frame = _random_frame(rng, height=8 * DIAMETER)
    grid = SlabGrid(0.25 * DIAMETER, 4 * DIAMETER)
    profiles = Profiles(grid, DENSITY).accumulate(frame)
    assert profiles.total_mass() < frame.masses.sum()
    assert profiles.total_mass() > np.sum(frame.masses[frame.positions[:, 1] < 3.2 * DIAMETER])


def test_solid_fraction_and_flow_rate_of_one_frame():
    rng = np.random.default_rng(7)
    frame = _random_frame(rng)
    grid = SlabGrid(0.2 * DIAMETER, 8 * DIAMETER)
    profiles = Profiles(grid, DENSITY).accumulate(frame)
    areas = frame.masses / DENSITY
    length = frame.periodic_length
    # Rounding only: 1e-12 relative.
    assert np.sum(profiles.solid_fraction) * grid.width * length == pytest.approx(areas.sum(), rel=1e-12)
    assert profiles.flow_rate == pytest.approx(areas @ frame.velocities[:, 0] / length, rel=1e-12)


def test_results_raise_before_any_frame():
    profiles = Profiles(SlabGrid(0.1, 1.0), DENSITY)
    assert profiles.n_frames == 0
    assert profiles.y.shape == (10,)
    for name in ("solid_fraction", "velocity", "omega", "granular_temperature", "stress", "pressure",
                 "mu_star", "shear_rate", "inertial_number", "flow_rate", "mean_diameter", "base_velocity"):
        with pytest.raises(RuntimeError, match="no frame accumulated yet"):
            getattr(profiles, name)
    with pytest.raises(RuntimeError, match="no frame accumulated yet"):
        profiles.total_mass()


def test_frames_must_share_one_period():
    rng = np.random.default_rng(8)
    profiles = Profiles(SlabGrid(0.2 * DIAMETER, 8 * DIAMETER), DENSITY).accumulate(_random_frame(rng))
    with pytest.raises(ValueError, match="differs"):
        profiles.accumulate(_random_frame(rng, length=21 * DIAMETER))


@pytest.mark.parametrize("density", [0.0, -1.0, np.nan])
def test_density_must_be_positive(density):
    with pytest.raises(ValueError, match="density must be a finite number > 0"):
        Profiles(SlabGrid(0.1, 1.0), density)
