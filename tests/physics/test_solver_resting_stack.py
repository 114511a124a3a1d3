"""Resting bodies: a tower of three polygons and a pile of 100 stay put, and the
base carries their weight: sum of base normal impulses = total weight x dt."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from tests.conftest import DIAMETER, GRAVITY, deposit_scene, square

DT = 1e-4


def base_impulse(sim):
    walls = sim.contacts.bodies[:, 0] < 0
    return sim.impulses[walls, 0].sum(), sim.impulses[walls, 1].sum()


@pytest.mark.parametrize("sides", [(1.0, 1.0, 1.0), (1.0, 0.8, 0.6)])
def test_tower_of_three_rests_and_base_carries_weight(sides):
    scene = Scene(gravity=(0.0, -GRAVITY))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    # squares exactly face on face (pentagons have no flat top to stack on)
    for level, side in enumerate(sides):
        y = (sum(sides[:level]) + side / 2) * DIAMETER
        scene.add_polygon(square(side * DIAMETER), (0.0, y), density=1000.0, material="grain")
    scene.contact_law("grain", "base", friction=0.5)
    scene.contact_law("grain", "grain", friction=0.5)
    sim = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-10))
    start = sim.positions.copy()
    stats = sim.run(2000)
    weight = sim.masses.sum() * GRAVITY
    normal, tangential = base_impulse(sim)
    assert normal == pytest.approx(weight * DT, rel=1e-9)
    assert abs(tangential) < 1e-9 * weight * DT
    assert np.abs(sim.positions - start).max() < 1e-9 * DIAMETER
    assert stats.n_unconverged == 0


@pytest.mark.parametrize("seed, anderson_memory", [(0, 0), (1, 0), (0, 3)], ids=["0", "1", "0-anderson"])
def test_pile_of_100_settles_and_base_carries_weight(seed, anderson_memory):
    scene = deposit_scene(n_columns=10, n_rows=10, periodic=True, seed=seed)
    sim = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-6, max_iterations=5000,
                                                         anderson_memory=anderson_memory))
    sim.run(2500)  # 0.25 s: the grains fall at most ~16 d and come to rest
    # at rest: the weight of the pile goes to the base through converged contacts
    weight = sim.masses.sum() * GRAVITY
    normal, _ = base_impulse(sim)
    assert normal == pytest.approx(weight * DT, rel=1e-4)  # tolerance 1e-6 on the impulses
    assert sim.kinetic_energy() < 1e-9 * weight * DIAMETER
    assert sim.run(10).n_unconverged == 0
    # Solved to 1e-6, a grain resting near its friction limit can creep by the error that
    # tolerance leaves in its impulses: on seeds 0-2 under two contact alerts, up to 1.2e-6 d in
    # the next 500 steps (2.5e-5 d in a pile settled under a higher iteration cap). The creep is
    # the solver's, not the contact law's: solved to 1e-8, the same pile comes to rest within
    # 500 steps, then moves by at most 7.5e-10 d in 500 more (measured on those six piles).
    tight = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-8, max_iterations=100000,
                                                           anderson_memory=anderson_memory))
    tight.restore(sim.checkpoint())
    tight.run(500)
    rest = tight.positions.copy()
    assert tight.run(500).n_unconverged == 0
    assert np.abs(tight.positions - rest).max() < 1e-8 * DIAMETER
