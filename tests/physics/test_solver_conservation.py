"""Collisions in a gravity-free periodic box: momentum is conserved exactly, the
kinetic energy never rises for e = 0 and is kept for e = 1 binary collisions."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import polydisperse_polygons
from tests.conftest import DIAMETER


def gas(restitution, friction, n_side=8, seed=3, anderson_memory=0):
    rng = np.random.default_rng(seed)
    pitch = 2.0 * DIAMETER
    scene = Scene(gravity=(0.0, 0.0), periodic_length=n_side * pitch)
    shapes, _, angles = polydisperse_polygons(n_side * n_side, n_vertices=5, elliptic_factor=1.5,
                                              diameter=DIAMETER, polydispersity=0.1, rng=rng)
    speed = 0.05  # m/s
    for k, (shape, angle) in enumerate(zip(shapes, angles)):
        row, col = divmod(k, n_side)
        scene.add_polygon(shape, ((col + 0.5) * pitch, (row + 0.5) * pitch), angle=angle,
                          velocity=rng.normal(0.0, speed, 2), omega=rng.normal(0.0, speed / DIAMETER),
                          density=1000.0, material="grain")
    scene.contact_law("grain", "grain", friction=friction, restitution=restitution)
    return Simulation(scene, dt=1e-4, solver=SolverSettings(tolerance=1e-10, max_iterations=2000,
                                                            anderson_memory=anderson_memory))


@pytest.mark.parametrize("restitution, anderson_memory", [(0.0, 0), (0.5, 0), (0.0, 3)],
                         ids=["0", "0.5", "0-anderson"])
def test_momentum_is_conserved_in_periodic_box(restitution, anderson_memory):
    # Anderson mixes the velocities with weights summing to one: momentum is kept as well
    sim = gas(restitution, friction=0.3, anderson_memory=anderson_memory)
    p0 = sim.momentum()
    scale = np.sum(sim.masses * np.linalg.norm(sim.velocities, axis=1))
    stats = sim.run(1500)
    assert stats.n_contacts.max() > 0
    # impulses act in equal and opposite pairs: momentum changes only by round-off
    assert np.abs(sim.momentum() - p0).max() < 1e-12 * scale


def test_kinetic_energy_never_rises_without_restitution():
    sim = gas(0.0, friction=0.3)
    energies = [sim.kinetic_energy()]
    sim.run(1500, callback=lambda s: energies.append(s.kinetic_energy()))
    energies = np.array(energies)
    assert energies[-1] < 0.9 * energies[0]  # collisions happened and dissipated
    # each step may only lose energy, to the solver's tolerance (1e-10)
    assert np.diff(energies).max() <= 1e-9 * energies[0]


def test_elastic_frictionless_gas_keeps_energy():
    sim = gas(1.0, friction=0.0)
    e0 = sim.kinetic_energy()
    stats = sim.run(1500)
    assert stats.n_contacts.max() > 0
    # Newton's law with e = 1 conserves energy in binary collisions; simultaneous
    # contacts and the gap prediction allow a small loss, never a gain.
    assert sim.kinetic_energy() <= e0 * (1 + 1e-9)
    assert sim.kinetic_energy() > 0.95 * e0
