"""The two-thread sweep: its segments share no body, and two threads give the impulses of one
thread visiting the segments in turn (those of the NumPy Gauss-Seidel in that order:
test_solver_sweep_reference.py)."""
import numpy as np
import pytest

from granular_slip import Simulation
from granular_slip.solver import GaussSeidel, SolverSettings, _nlgs
from granular_slip.solver.strips import strip_segments
from tests.conftest import deposit_scene


def _settled(n_columns, n_rows, periodic=True):
    sim = Simulation(deposit_scene(n_columns=n_columns, n_rows=n_rows, periodic=periodic), dt=1e-4)
    sim.run(300)  # grains in contact with the base and each other
    contacts = sim.detector.detect(sim.positions, sim.angles, sim.alert_distance, velocities=sim._state[: sim.n_bodies],
                                   horizon=2 * sim.dt)
    return sim, contacts


def _moving_bodies(bodies):
    return set(bodies[bodies >= 0].tolist())


@pytest.mark.parametrize("periodic", [True, False])
def test_segments_of_a_pair_share_no_moving_body(periodic):
    sim, contacts = _settled(12, 4, periodic)
    order, segments, body_order = strip_segments(contacts.bodies, contacts.points, sim.positions, sim.scene.periodic_length)
    assert sorted(order.tolist()) == list(range(contacts.n_contacts))
    parts = [order[segments[q]:segments[q + 1]] for q in range(4)]
    assert all(np.all(np.diff(part) > 0) for part in parts)  # each segment keeps the contacts' order
    touched = [_moving_bodies(contacts.bodies[part]) for part in parts]
    assert len(parts[0]) and len(parts[1]) and len(parts[2])
    assert not touched[0] & touched[1]
    assert not touched[2] & touched[3]
    assert sorted(body_order.tolist()) == list(range(sim.n_bodies))
    place = np.empty(sim.n_bodies, dtype=np.int64)
    place[body_order] = np.arange(sim.n_bodies)
    assert place[list(touched[0])].max() < place[list(touched[1])].min()  # the bodies of strip 0 first
    if periodic:
        assert len(parts[3])  # a crossing at each of the two cuts
    else:
        assert not len(parts[3])


def test_a_body_reaching_across_both_cuts_puts_every_crossing_on_one_thread():
    # period 4 m, cuts at 0 and 2: body 0 (strip 0) touches body 1 across the cut at 2 and
    # body 2 across the cut at 0 (through the period); a wall contact stays in its grain's strip
    positions = np.array([[1.0, 0.5], [2.5, 0.5], [3.5, 0.5]])
    bodies = np.array([[0, 1], [0, 2], [-1, 1]])
    points = np.array([[1.9, 0.5], [0.1, 0.5], [2.5, 0.0]])
    order, segments, body_order = strip_segments(bodies, points, positions, 4.0)
    assert segments.tolist() == [0, 0, 1, 3, 3]
    assert order.tolist() == [2, 0, 1]
    _, apart, _ = strip_segments(bodies[[0, 2]], points[[0, 2]], positions, 4.0)
    assert apart.tolist() == [0, 0, 1, 2, 2]


@pytest.mark.parametrize("memory", [0, 3])
def test_two_threads_match_one_thread_bit_for_bit(memory):
    sim, contacts = _settled(12, 4)
    m = contacts.n_contacts
    begin = sim._state.copy()
    rows = np.zeros((m, _nlgs.ROW_WIDTH))
    pair = np.zeros((m, 2), dtype=np.int64)
    _nlgs.prepare(contacts.bodies, contacts.normals, contacts.arms, contacts.gaps, np.full(m, 0.3), np.zeros(m),
                  begin, sim._inverse_mass, sim.dt, sim.theta, rows, pair)
    order, segments, _ = strip_segments(contacts.bodies, contacts.points, sim.positions, sim.scene.periodic_length)
    results = []
    for threads in (1, 2):
        v, r = begin + sim._gravity_step, rows.copy()
        anderson = _nlgs.Anderson(memory, m, v.shape[0], 2) if memory else None
        done, converged, updates = _nlgs.solve(r, pair, v, sim._inverse_mass, order, False, 1e-9, 400,
                                               _nlgs.CRITERION_QUAD, 1.0, True, 10, np.zeros(2), anderson,
                                               segments, threads)
        results.append((done, converged, updates, r[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1].copy(), v))
    assert results[0][:3] == results[1][:3]
    assert results[0][2] < results[0][0] * m  # zero-impulse contacts were skipped
    assert np.array_equal(results[0][3], results[1][3])
    assert np.array_equal(results[0][4], results[1][4])


@pytest.mark.parametrize("memory", [0, 3])
def test_the_solver_on_renumbered_bodies_gives_the_impulses_of_the_segments_order(memory):
    sim, contacts = _settled(12, 4)
    settings = SolverSettings(threads=2, tolerance=1e-8, max_iterations=300, anderson_memory=memory,
                              anderson_period=2)
    solver = GaussSeidel(settings, sim.scene.gravity)
    arranged, segments = solver.in_sweep_order(contacts, sim.positions, sim.scene.periodic_length)
    m = arranged.n_contacts
    friction, restitution = np.full(m, 0.3), np.zeros(m)
    begin = sim._state.copy()
    fast = begin + sim._gravity_step
    report = solver.solve(arranged, friction, restitution, begin, fast, sim._inverse_mass, sim.dt, sim.theta,
                          segments)
    rows = np.zeros((m, _nlgs.ROW_WIDTH))
    pair = np.zeros((m, 2), dtype=np.int64)
    _nlgs.prepare(arranged.bodies, arranged.normals, arranged.arms, arranged.gaps, friction, restitution, begin,
                  sim._inverse_mass, sim.dt, sim.theta, rows, pair)
    slow = begin + sim._gravity_step
    anderson = _nlgs.Anderson(memory, m, slow.shape[0], 2) if memory else None
    done, converged, _ = _nlgs.solve(rows, pair, slow, sim._inverse_mass, np.arange(m, dtype=np.int64), False,
                                     settings.tolerance, settings.max_iterations, _nlgs.CRITERION_QUAD, 1.0,
                                     settings.skip_zero, settings.check_interval, np.zeros(2), anderson,
                                     segments[0], 1)
    assert (report.iterations, report.converged) == (done, converged)
    assert np.array_equal(solver.impulses, rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1])
    assert np.array_equal(fast, slow)


def test_a_run_on_two_threads_repeats_itself_and_converges():
    runs = []
    for _ in range(2):
        sim = Simulation(deposit_scene(n_columns=12, n_rows=4), dt=1e-4,
                         solver=SolverSettings(threads=2, anderson_memory=3, anderson_period=2))
        stats = sim.run(200)
        assert stats.converged.all()
        runs.append(sim._state.copy())
    assert np.array_equal(runs[0], runs[1])


def test_bad_segments_are_refused():
    sim, contacts = _settled(12, 4)
    m = contacts.n_contacts
    rows = np.zeros((m, _nlgs.ROW_WIDTH))
    pair = np.zeros((m, 2), dtype=np.int64)
    order = np.arange(m, dtype=np.int64)
    with pytest.raises(ValueError, match="segments must be 5 ordered bounds"):
        _nlgs.solve(rows, pair, sim._state.copy(), sim._inverse_mass, order, False, 1e-4, 1, _nlgs.CRITERION_QUAD,
                    1.0, False, 1, np.zeros(2), None, np.array([0, 3, 2, m, m], dtype=np.int64), 2)
    with pytest.raises(ValueError, match="threads = 3"):
        SolverSettings(threads=3)


def test_the_configuration_sets_the_threads():
    from granular_slip.chute import chute_simulation
    from granular_slip.config import ConfigError, RunConfig

    data = {"particles": {"shape": "regular"}, "chute": {"height": 5.0, "length": 5.0},
            "run": {"duration": 1.0, "averaging_window": 0.5, "sampling_interval": 0.01,
                    "snapshot_interval": 0.1}, "solver": {"threads": 2}}
    assert chute_simulation(RunConfig.from_dict(data)).settings.threads == 2
    data["solver"]["threads"] = 3
    with pytest.raises(ConfigError, match=r"solver.threads = 3 is out of range: must be >= 1 and <= 2"):
        RunConfig.from_dict(data)
