"""The layered flow field of relative_motion: exact on a linear shear, blind to a
uniform velocity, a true bound on every pair's closing speed, and the compiled
kernel equal to its NumPy oracle."""
import numpy as np
import pytest

from granular_slip.contact import reference
from granular_slip.contact.relative_motion import relative_motion

D = 1e-3


def random_bed(rng, n=500):
    positions = np.column_stack((rng.uniform(0, 30 * D, n), rng.uniform(0, 20 * D, n)))
    radii = rng.uniform(0.4, 0.7, n) * D
    return positions, radii


def test_a_linear_shear_has_no_relative_motion_and_its_rate_as_shear():
    rng = np.random.default_rng(0)
    positions, radii = random_bed(rng)
    velocities = np.column_stack((3.0 + 150.0 * positions[:, 1], -0.2 + 40.0 * positions[:, 1], np.zeros(500)))
    motion = relative_motion(positions, velocities, radii, layer=2 * D)
    # the layer means lie on the line, and so does their interpolation
    np.testing.assert_allclose(motion.speeds, 0.0, atol=1e-12)
    assert motion.shear == pytest.approx(np.hypot(150.0, 40.0), rel=1e-9)


def test_a_uniform_velocity_changes_nothing():
    rng = np.random.default_rng(1)
    positions, radii = random_bed(rng)
    velocities = np.column_stack((rng.normal(0, 0.3, 500), rng.normal(0, 0.3, 500), rng.normal(0, 300, 500)))
    still = relative_motion(positions, velocities, radii, layer=2 * D)
    moving = relative_motion(positions, velocities + [40.0, -7.0, 0.0], radii, layer=2 * D)
    np.testing.assert_allclose(moving.speeds, still.speeds, rtol=1e-9, atol=1e-12)
    assert moving.shear == pytest.approx(still.shear, rel=1e-9)
    # a spin adds its rim speed
    np.testing.assert_array_less(np.abs(velocities[:, 2]) * radii - 1e-15, still.speeds)


@pytest.mark.parametrize("seed", [2, 3, 4])
def test_the_bound_holds_for_every_pair(seed):
    # |v_i - v_j| + |omega_i| r_i + |omega_j| r_j <= s_i + s_j + shear |y_i - y_j|
    rng = np.random.default_rng(seed)
    positions, radii = random_bed(rng)
    y = positions[:, 1]
    velocities = np.column_stack((4.0 * (y / (20 * D)) ** 1.5 + rng.normal(0, 0.2, 500),
                                  rng.normal(0, 0.2, 500), rng.normal(0, 500, 500)))
    velocities[rng.integers(500)] += [3.0, 5.0, 0.0]  # one grain ejected
    motion = relative_motion(positions, velocities, radii, layer=rng.uniform(0.5, 4) * D)
    spin = np.abs(velocities[:, 2]) * radii
    closing = (np.hypot(*(velocities[:, None, :2] - velocities[None, :, :2]).transpose(2, 0, 1))
               + spin[:, None] + spin[None, :])
    bound = motion.speeds[:, None] + motion.speeds[None, :] + motion.shear * np.abs(y[:, None] - y[None, :])
    assert np.all(closing <= bound * (1 + 1e-12) + 1e-12)
    # and it is tight enough to be useful: the fluctuations, not the 4 m/s of the flow
    assert np.median(motion.speeds - spin) < 0.5


def test_one_body_has_no_shear():
    motion = relative_motion(np.array([[0.0, 1.0]]), np.array([[5.0, 1.0, 10.0]]), np.array([D]), layer=D)
    assert motion.shear == 0.0
    np.testing.assert_allclose(motion.speeds, [10.0 * D])


def test_a_row_split_by_a_layer_boundary_is_one_node():
    # a row of grains at y = 3 D straddling the boundary of 1.5 D layers by 1e-9 m, with
    # alternating velocities: split in two nodes 2e-9 m apart, the field would shear at ~1e8 1/s
    x = np.arange(8) * D
    y = np.concatenate((np.zeros(8), 3 * D + np.where(np.arange(8) % 2, 1e-9, -1e-9)))
    positions = np.column_stack((np.concatenate((x, x)), y))
    velocities = np.zeros((16, 3))
    velocities[8:, 0] = np.where(np.arange(8) % 2, 0.1, -0.1)
    motion = relative_motion(positions, velocities, np.full(16, 0.5 * D), layer=1.5 * D)
    assert motion.shear == 0.0  # one node at 3 D moving at the row's mean, 0
    np.testing.assert_allclose(motion.speeds[8:], 0.1, rtol=1e-9)


def oracle_cases():
    """Beds the kernel must agree on with the oracle: random, with an escaped grain (empty
    layers between), in exact rows (bodies on layer boundaries, merged nodes), one body, two
    at one height, a single lowest body (an outer node on a layer node)."""
    rng = np.random.default_rng(5)
    for n in (1, 2, 3, 40, 600):
        positions, radii = random_bed(rng, n)
        yield positions, radii
        escaped = positions.copy()
        escaped[rng.integers(n)] += [0.0, 5.0]
        yield escaped, radii
        yield np.column_stack((positions[:, 0], np.round(positions[:, 1] / D) * D)), radii
    yield np.array([[0.0, D], [2 * D, D]]), np.full(2, 0.5 * D)
    positions, radii = random_bed(rng, 100)
    positions[0, 1] = -2 * D
    yield positions, radii


@pytest.mark.parametrize("case", list(oracle_cases()), ids=lambda case: f"n{case[0].shape[0]}")
def test_kernel_equals_the_numpy_oracle(case):
    positions, radii = case
    rng = np.random.default_rng(positions.shape[0])
    n, y = positions.shape[0], positions[:, 1]
    velocities = np.column_stack((2.0 + 4.0 * y / (20 * D) + rng.normal(0, 0.2, n), rng.normal(0, 0.2, n),
                                  rng.normal(0, 300, n)))
    for layer in (0.7 * D, 2 * D, 3.3 * D):
        kernel = relative_motion(positions, velocities, radii, layer)
        oracle = reference.relative_motion(positions, velocities, radii, layer)
        # the same operations in the same order (they agree bit for bit today); the tolerance
        # allows a summation order of NumPy's own to change: a few hundred terms, 1e-12 relative
        scale = np.max(np.abs(velocities[:, :2]))
        np.testing.assert_allclose(kernel.speeds, oracle.speeds, rtol=1e-12, atol=1e-12 * scale)
        assert kernel.shear == pytest.approx(oracle.shear, rel=1e-12, abs=1e-12 * scale / D)
