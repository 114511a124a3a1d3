"""Contact stress at the base equals the base traction; periodic branches do not wrap."""
import dataclasses

import numpy as np
import pytest

from granular_slip.sampling.profiles import Profiles
from granular_slip.sampling.slabs import SlabGrid
from granular_slip.sampling.synthetic import make_frame, random_convex_polygon

DIAMETER, DENSITY, DT, LENGTH = 1e-3, 1000.0, 1e-4, 25e-3


def _grains_on_the_base(seed, n_bodies=40, n_pairs=60):
    """Random polygons standing on the base by their lowest vertex, each pushed by the base at
    that vertex with random (r_n > 0, r_t), plus random grain-grain contacts; one velocity for all."""
    rng = np.random.default_rng(seed)
    shapes = [random_convex_polygon(rng, int(n), DIAMETER) for n in rng.integers(3, 9, n_bodies)]
    angles = 2 * np.pi * rng.random(n_bodies)
    rotated = [shape @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]]) for shape, a in zip(shapes, angles)]
    lowest = np.array([vertices[np.argmin(vertices[:, 1])] for vertices in rotated])  # relative to the centre
    positions = np.column_stack((LENGTH * rng.random(n_bodies), -lowest[:, 1]))
    pairs = rng.integers(0, n_bodies, (n_pairs, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    pair_normals = rng.normal(size=(pairs.shape[0], 2))
    pair_normals /= np.linalg.norm(pair_normals, axis=1)[:, None]
    base_impulses = np.column_stack((rng.random(n_bodies), rng.normal(0.0, 0.5, n_bodies))) * 1e-5
    return make_frame(
        shapes=shapes,
        positions=positions,
        angles=angles,
        velocities=np.tile([0.3, -0.1], (n_bodies, 1)),
        density=DENSITY,
        periodic_length=LENGTH,
        dt=DT,
        contact_bodies=np.vstack((np.column_stack((np.full(n_bodies, -1), np.arange(n_bodies))), pairs)),
        contact_points=np.vstack((positions + lowest,
                                  0.5 * (positions[pairs[:, 0]] + positions[pairs[:, 1]]))),
        contact_normals=np.vstack((np.tile([0.0, 1.0], (n_bodies, 1)), pair_normals)),
        contact_impulses=np.vstack((base_impulses, 1e-5 * rng.normal(size=(pairs.shape[0], 2)))),
    )


@pytest.mark.parametrize("seed", [21, 22, 23])
def test_stress_in_the_lowest_slab_is_the_base_traction(seed):
    frame = _grains_on_the_base(seed)
    width = 0.05 * DIAMETER
    assert frame.positions[:, 1].min() > width  # only mirror branches cross the lowest slab
    profiles = Profiles(SlabGrid(width, 5 * DIAMETER), DENSITY).accumulate(frame)
    base = frame.contact_bodies[:, 0] < 0
    r_n, r_t = frame.contact_impulses[base].T
    stress = profiles.stress[0]
    scale = np.abs(frame.contact_impulses[base]).sum() / (DT * LENGTH)
    # The base tangent is t = (-n_y, n_x) = (-1, 0): the base pushes the grains by -r_t along x.
    # Each mirror branch crosses the slab entirely: exact up to rounding, 1e-12 of the traction.
    assert stress[0, 1] == pytest.approx(-r_t.sum() / (DT * LENGTH), abs=1e-12 * scale)
    assert stress[1, 1] == pytest.approx(r_n.sum() / (DT * LENGTH), abs=1e-12 * scale)
    # Mirror branches are normal to the base and all grains move together: no xx, yx parts.
    assert stress[0, 0] == pytest.approx(0.0, abs=1e-12 * scale)
    assert stress[1, 0] == pytest.approx(0.0, abs=1e-12 * scale)


def test_branches_across_the_periodic_boundary_do_not_wrap():
    half = 0.5 * DIAMETER
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])

    def pair(x_left):
        """Two squares side by side touching at x_left + DIAMETER/2, pressed together horizontally."""
        positions = np.array([[x_left, 2 * DIAMETER], [x_left + DIAMETER, 2.3 * DIAMETER]])
        positions[:, 0] %= LENGTH
        return make_frame(shapes=[square, square], positions=positions, density=DENSITY, periodic_length=LENGTH,
                          dt=DT, contact_bodies=[[0, 1]],
                          contact_points=[[(x_left + half) % LENGTH, 2.15 * DIAMETER]],
                          contact_normals=[[1.0, 0.0]], contact_impulses=[[2e-6, 5e-7]])

    grid = SlabGrid(0.1 * DIAMETER, 4 * DIAMETER)
    inside = Profiles(grid, DENSITY).accumulate(pair(0.4 * LENGTH)).contact_stress
    across = pair(LENGTH - 0.5 * DIAMETER)  # the contact sits on x = 0 = L
    assert across.positions[1, 0] < across.positions[0, 0]
    wrapped = Profiles(grid, DENSITY).accumulate(across).contact_stress
    # Same physical pair: same stress to rounding. A wrapped branch would be ~L/d = 25 times larger.
    np.testing.assert_allclose(wrapped, inside, rtol=0, atol=1e-12 * np.abs(inside).max())
    # Branch (d, 0.3 d) over 3 slabs, force (2e-6, 5e-7)/dt: sigma_xx summed over slabs.
    total_xx = inside[:, 0, 0].sum() * grid.width * LENGTH
    assert total_xx == pytest.approx(2e-6 / DT * DIAMETER, rel=1e-12)


def test_walls_must_be_body_zero():
    frame = _grains_on_the_base(24)
    flipped = dataclasses.replace(frame, contact_bodies=frame.contact_bodies[:, ::-1].copy())
    with pytest.raises(ValueError, match="walls are body 0"):
        Profiles(SlabGrid(0.1 * DIAMETER, 5 * DIAMETER), DENSITY).accumulate(flipped)
