"""Kinetic stress and granular temperature against a direct computation with shapely areas."""
import numpy as np
import pytest
import shapely

from granular_slip.sampling.profiles import Profiles
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import make_frame, random_convex_polygon

DIAMETER, DENSITY, LENGTH, HEIGHT = 1e-3, 1500.0, 15e-3, 6e-3


def _frames(seed, n_frames=3, n_bodies=80):
    rng = np.random.default_rng(seed)
    frames = []
    for time in range(n_frames):
        sizes = DIAMETER * rng.uniform(0.8, 1.2, n_bodies)
        shapes = [random_convex_polygon(rng, int(n), size) for n, size in zip(rng.integers(3, 9, n_bodies), sizes)]
        reach = np.array([np.linalg.norm(shape, axis=1).max() for shape in shapes])
        heights = reach + (HEIGHT - 2 * reach) * rng.random(n_bodies)
        positions = np.column_stack((LENGTH * rng.random(n_bodies), heights))
        # A mean shear flow plus fluctuations, as in a chute.
        velocities = np.column_stack((2.0 + 300.0 * heights, np.zeros(n_bodies))) + rng.normal(0, 0.3, (n_bodies, 2))
        frames.append(make_frame(shapes=shapes, positions=positions, angles=2 * np.pi * rng.random(n_bodies),
                                 velocities=velocities, omegas=rng.normal(0, 50.0, n_bodies), density=DENSITY,
                                 periodic_length=LENGTH, dt=1e-4, time=1e-3 * time))
    return frames


def _direct(frames, edges):
    """Babic averages written out: masses in slabs from shapely, fluctuations about the time average."""
    strips = [shapely.box(-1.0, low, 1.0, high) for low, high in zip(edges[:-1], edges[1:])]
    weights, velocities = [], []
    for frame in frames:
        owner = np.repeat(np.arange(frame.n_bodies), np.diff(frame.vertex_offsets))
        vertices = frame.world_vertices()
        for b in range(frame.n_bodies):
            polygon = shapely.Polygon(vertices[owner == b])
            weights.append([frame.masses[b] * polygon.intersection(strip).area / polygon.area for strip in strips])
            velocities.append(frame.velocities[b])
    weights, velocities = np.array(weights), np.array(velocities)  # (n_samples, n_slabs), (n_samples, 2)
    slab_mass = weights.sum(axis=0)
    mean = weights.T @ velocities / slab_mass[:, None]
    fluctuations = velocities[:, None, :] - mean[None, :, :]  # (n_samples, n_slabs, 2)
    slab_area = LENGTH * (edges[1] - edges[0])
    stress = np.einsum("bs,bsi,bsj->sij", weights, fluctuations, fluctuations) / (len(frames) * slab_area)
    temperature = 0.5 * np.einsum("bs,bsi,bsi->s", weights, fluctuations, fluctuations) / slab_mass
    return mean, stress, temperature


@pytest.mark.parametrize("seed", [31, 32])
def test_kinetic_stress_and_temperature_match_the_direct_computation(seed):
    frames = _frames(seed)
    grid = SlabGrid(0.4 * DIAMETER, HEIGHT)
    profiles = Profiles(grid, DENSITY)
    for frame in frames:
        profiles.accumulate(frame)
    mean, stress, temperature = _direct(frames, grid.edges)
    # The one-pass sums lose ~eps <v^2>/<v'^2> ~ 1e-14 relative; shapely areas are exact to ~1e-15.
    np.testing.assert_allclose(profiles.velocity, mean, rtol=1e-12)
    np.testing.assert_allclose(profiles.kinetic_stress, stress, rtol=0, atol=1e-11 * np.abs(stress).max())
    np.testing.assert_allclose(profiles.granular_temperature, temperature, rtol=1e-11)
    # Fluctuations about the time average include frame-to-frame changes, and are not tiny here.
    assert np.all(temperature > 0.01)
    # No contacts in these frames: the total stress is the kinetic one, and it is symmetric.
    np.testing.assert_array_equal(profiles.stress, profiles.kinetic_stress)
    np.testing.assert_array_equal(profiles.stress[:, 0, 1], profiles.stress[:, 1, 0])
