"""The compiled Gauss-Seidel sweep equals the plain NumPy sweep on a real contact network, in one
order on one thread and in the two-thread sweep's segments."""
import numpy as np
import pytest

from granular_slip import Simulation
from granular_slip.solver import _nlgs, reference
from granular_slip.solver.strips import strip_segments
from tests.conftest import deposit_scene


@pytest.mark.parametrize("threads", [1, 2])
def test_compiled_sweeps_match_numpy_reference(threads):
    sim = Simulation(deposit_scene(n_columns=6 * threads, n_rows=4), dt=1e-4)
    sim.run(300)  # grains in contact with the base and each other
    contacts = sim.detector.detect(sim.positions, sim.angles, sim.alert_distance, velocities=sim._state[: sim.n_bodies],
                                   horizon=2 * sim.dt)
    assert contacts.n_contacts > 20
    m = contacts.n_contacts
    friction = np.full(m, 0.3)
    restitution = np.zeros(m)
    begin = sim._state.copy()
    rows = np.zeros((m, _nlgs.ROW_WIDTH))
    pair = np.zeros((m, 2), dtype=np.int64)
    _nlgs.prepare(contacts.bodies, contacts.normals, contacts.arms, contacts.gaps, friction, restitution,
                  begin, sim._inverse_mass, sim.dt, sim.theta, rows, pair)
    free = begin + sim._gravity_step
    if threads == 1:
        order, segments = np.random.default_rng(0).permutation(m).astype(np.int64), None
    else:  # the segments visit the contacts in turn, each pair of them on two threads at once
        order, segments, _ = strip_segments(contacts.bodies, contacts.points, sim.positions, sim.scene.periodic_length)
    n_sweeps = 7

    fast = free.copy()
    norms = np.zeros(2)
    done, _, updates = _nlgs.solve(rows, pair, fast, sim._inverse_mass, order, True, 1e-300, n_sweeps,
                                   _nlgs.CRITERION_QUAD, 1.0, False, 1, norms, None, segments, threads)
    assert done == n_sweeps
    assert updates == n_sweeps * m  # no skipping asked: every contact every sweep

    slow = free.copy()
    impulses = np.zeros((m, 2))
    reference.gauss_seidel(pair, contacts.normals, contacts.arms, rows[:, _nlgs.COLUMN_CN], friction, slow,
                           sim._inverse_mass, impulses, order, n_sweeps)
    scale = np.abs(impulses).max()
    assert scale > 0
    # same arithmetic in a different order of operations: agreement to round-off
    assert np.abs(rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1] - impulses).max() < 1e-10 * scale
    assert np.abs(fast - slow).max() < 1e-10 * np.abs(slow).max()
