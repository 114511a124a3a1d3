"""Newton restitution: a pentagon dropped flat on the base stays down for e = 0
and leaves with -e times its impact velocity for e = 0.9."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from tests.conftest import DIAMETER, GRAVITY, square

DT = 1e-5


def drop(restitution, height=0.5 * DIAMETER):
    scene = Scene(gravity=(0.0, -GRAVITY))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    scene.add_polygon(square(DIAMETER), (0.0, 0.5 * DIAMETER + height), density=1000.0, material="grain")
    scene.contact_law("grain", "base", friction=0.5, restitution=restitution)
    return Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-12, max_iterations=100))


def velocities_around_impact(sim, n_steps):
    history = []
    sim.run(n_steps, callback=lambda s: history.append(s.velocities[0, 1]))
    vy = np.array(history)
    impact = int(np.argmax(np.diff(vy) > 0))  # first step where v_y increases
    return vy[impact], vy[impact + 1:]


def test_inelastic_impact_does_not_rebound():
    sim = drop(0.0)
    before, after = velocities_around_impact(sim, 3000)
    assert before < -0.05
    # after the impact the square never moves up: v_y <= 0 to round-off
    assert after.max() <= 1e-12
    assert abs(sim.positions[0, 1] - 0.5 * DIAMETER) < 1e-9 * DIAMETER


def test_elastic_impact_rebounds_with_restitution():
    e = 0.9
    sim = drop(e)
    before, after = velocities_around_impact(sim, 3000)
    # Newton's law acts on the velocity at the start of the impact step; gravity
    # acts during that step, so agreement is to g dt relative to the impact speed.
    assert after[0] == pytest.approx(-e * before, abs=2 * GRAVITY * DT)
    # a face-down impact: both corners rebound together, no spin
    assert abs(sim.omegas[0]) < 1e-9
