"""A block on an incline (gravity tilted by theta over a flat wall): it sticks
when tan(theta) < mu and slides with a = g (sin theta - mu cos theta) otherwise."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import regular_polygon
from tests.conftest import DIAMETER, GRAVITY, square

SHAPES = {"square": square(DIAMETER), "pentagon": regular_polygon(5, DIAMETER)}
DT = 1e-4


def block_on_incline(shape, angle_deg, friction):
    theta = np.radians(angle_deg)
    scene = Scene(gravity=(GRAVITY * np.sin(theta), -GRAVITY * np.cos(theta)))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    vertices = SHAPES[shape]
    # rest a face on the base: the lowest vertex height is -min(y)
    scene.add_polygon(vertices, (0.0, -vertices[:, 1].min() + 0.0), density=2500.0, material="block")
    scene.contact_law("block", "base", friction=friction)
    # a tight tolerance: the stick test measures drift at the 1e-9 d level
    return Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-12, max_iterations=200))


@pytest.mark.parametrize("shape", sorted(SHAPES))
@pytest.mark.parametrize("angle_deg, friction", [(10, 0.3), (20, 0.5), (30, 0.6), (5, 0.1)])
def test_block_sticks_below_friction_angle(shape, angle_deg, friction):
    sim = block_on_incline(shape, angle_deg, friction)
    start = sim.positions.copy()
    stats = sim.run(int(round(1.0 / DT)))
    drift = np.abs(sim.positions - start).max()
    assert drift < 1e-9 * DIAMETER
    assert np.abs(sim.velocities).max() < 1e-9 * DIAMETER / 1.0
    assert stats.n_unconverged == 0


@pytest.mark.parametrize("shape", sorted(SHAPES))
@pytest.mark.parametrize("angle_deg, friction", [(20, 0.2), (30, 0.3), (45, 0.5), (25, 0.0)])
def test_block_slides_with_coulomb_acceleration(shape, angle_deg, friction):
    sim = block_on_incline(shape, angle_deg, friction)
    n_steps = 2000
    sim.run(n_steps)
    theta = np.radians(angle_deg)
    expected = GRAVITY * (np.sin(theta) - friction * np.cos(theta)) * n_steps * DT
    assert sim.velocities[0, 0] == pytest.approx(expected, rel=1e-6)
    # no lift-off and no sinking: the block slides on its face
    assert abs(sim.velocities[0, 1]) < 1e-9 * expected
    assert abs(sim.omegas[0]) < 1e-6 * expected / DIAMETER
