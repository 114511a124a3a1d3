"""Anderson extrapolation of the Gauss-Seidel impulses: the compiled kernel against its plain
NumPy oracle, and its defining property on a linear problem."""
import numpy as np
import pytest

from granular_slip import Simulation, SolverSettings
from granular_slip.solver import _nlgs, reference
from tests.conftest import deposit_scene


def _pile_problem():
    """Rows, pair, free velocities and inverse masses of one step of a settled pile."""
    sim = Simulation(deposit_scene(n_columns=6, n_rows=4), dt=1e-4)
    sim.run(300)  # grains in contact with the base and each other
    contacts = sim.detector.detect(sim.positions, sim.angles, sim.alert_distance, velocities=sim._state[: sim.n_bodies],
                                   horizon=2 * sim.dt)
    m = contacts.n_contacts
    friction = np.full(m, 0.3)
    rows = np.zeros((m, _nlgs.ROW_WIDTH))
    pair = np.zeros((m, 2), dtype=np.int64)
    _nlgs.prepare(contacts.bodies, contacts.normals, contacts.arms, contacts.gaps, friction, np.zeros(m),
                  sim._state, sim._inverse_mass, sim.dt, sim.theta, rows, pair)
    return contacts, friction, rows, pair, sim._state + sim._gravity_step, sim._inverse_mass


@pytest.mark.parametrize("memory, period", [(3, 1), (2, 2)])
def test_compiled_anderson_matches_numpy_reference(memory, period):
    contacts, friction, rows, pair, free, inverse_mass = _pile_problem()
    m = contacts.n_contacts
    assert m > 20
    order = np.random.default_rng(0).permutation(m).astype(np.int64)
    n_sweeps = 12

    fast = free.copy()
    done, _, _ = _nlgs.solve(rows, pair, fast, inverse_mass, order, False, 1e-300, n_sweeps, _nlgs.CRITERION_QUAD,
                             1.0, False, 1, np.zeros(2), _nlgs.Anderson(memory, m, fast.shape[0], period))
    assert done == n_sweeps

    slow = free.copy()
    impulses = np.zeros((m, 2))
    reference.anderson_gauss_seidel(pair, contacts.normals, contacts.arms, rows[:, _nlgs.COLUMN_CN], friction, slow,
                                    inverse_mass, impulses, order, n_sweeps, memory, period)
    scale = np.abs(impulses).max()
    assert scale > 0
    fast_impulses = rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1]
    # the extrapolation solves a small least-squares problem each time: round-off grows to
    # about 1e-12 of the impulses over these sweeps, far below any convergence tolerance
    assert np.abs(fast_impulses - impulses).max() < 1e-9 * scale
    # the compiled kernel mixes the velocities with the impulses; the oracle recomputes them
    assert np.abs(fast - slow).max() < 1e-9 * np.abs(slow).max()
    # on the cones
    assert np.all(fast_impulses[:, 0] >= 0.0)
    assert np.all(np.abs(fast_impulses[:, 1]) <= friction * fast_impulses[:, 0] * (1 + 1e-12))


def _column_problem(n_bodies, mass=1e-3, dt=1e-4, g=9.81):
    """A frictionless vertical column of ``n_bodies`` touching bodies on a static wall, at rest,
    one step of gravity: the Gauss-Seidel map is affine, the solution r_k = (n - k) m g dt."""
    k = np.arange(n_bodies)
    bodies = np.column_stack([k - 1, k]).astype(np.int64)
    bodies[0, 0] = -1  # the wall
    normals = np.tile([0.0, 1.0], (n_bodies, 1))
    arms = np.zeros((n_bodies, 2, 2))
    arms[:, 0, 1] = 5e-4   # top of the body below
    arms[:, 1, 1] = -5e-4  # bottom of the body above
    arms[0, 0, 1] = 0.0
    inverse_mass = np.vstack([np.tile([1.0 / mass, 1.0 / (mass * 1e-7)], (n_bodies, 1)), [0.0, 0.0]])
    velocities = np.zeros((n_bodies + 1, 3))
    rows = np.zeros((n_bodies, _nlgs.ROW_WIDTH))
    pair = np.zeros((n_bodies, 2), dtype=np.int64)
    _nlgs.prepare(bodies, normals, arms, np.zeros(n_bodies), np.zeros(n_bodies), np.zeros(n_bodies), velocities,
                  inverse_mass, dt, 0.5, rows, pair)
    free = velocities.copy()
    free[:n_bodies, 1] = -g * dt
    return rows, pair, free, inverse_mass, (n_bodies - k) * mass * g * dt


def test_anderson_solves_a_linear_column_in_as_many_sweeps_as_unknowns():
    """On an affine fixed point Anderson with memory >= the unknowns is GMRES: exact after at
    most n + 1 extrapolations, where plain Gauss-Seidel bottom-up converges only geometrically."""
    n = 8
    rows, pair, free, inverse_mass, exact = _column_problem(n)
    order = np.arange(n, dtype=np.int64)  # bottom to top: the slow order for a column under gravity
    anderson = _nlgs.Anderson(2 * n, n, free.shape[0], 1)
    v = free.copy()
    done, converged, _ = _nlgs.solve(rows, pair, v, inverse_mass, order, False, 1e-12, 1000, _nlgs.CRITERION_QUAD,
                                     1.0, False, 1, np.zeros(2), anderson)
    assert converged and done <= n + 2
    assert np.abs(rows[:, _nlgs.COLUMN_RN] - exact).max() < 1e-9 * exact.max()
    assert np.abs(v[:n, 1]).max() < 1e-9 * 9.81 * 1e-4  # at rest at the end of the step

    rows, pair, free, inverse_mass, exact = _column_problem(n)
    v = free.copy()
    plain, converged, _ = _nlgs.solve(rows, pair, v, inverse_mass, order, False, 1e-12, 1000, _nlgs.CRITERION_QUAD,
                                      1.0, False, 1, np.zeros(2))
    assert plain > 3 * done


def _resting_grains(settings):
    """Ten elongated pentagons dropped 1 mm onto a frictional base (the README's example)."""
    from granular_slip import Scene
    from granular_slip.geometry import elliptic_polygon

    scene = Scene(gravity=(0.0, -9.81), periodic_length=0.02)
    scene.add_wall(point=(0.0, 0.0), normal=(0.0, 1.0), material="base")
    for k in range(10):
        scene.add_polygon(elliptic_polygon(5, 1.5, 1e-3), (2e-3 * k + 1e-3, 1e-3), angle=0.3 * k,
                          density=1000.0, material="grain")
    scene.contact_law("grain", "grain", friction=0.3, restitution=0.0)
    scene.contact_law("grain", "base", friction=0.8)
    return Simulation(scene, dt=1e-4, theta=0.5, solver=settings)


def test_a_drift_of_indeterminate_friction_converges_as_under_plain_sweeps():
    # step 406 of the settling grains: two base points of one resting face trade tangential impulse
    # (a direction of the operator's null space) at a constant rate per sweep until one reaches its
    # cone, ~650 plain sweeps; the differences cannot see a constant drift, the least-squares weights
    # and the jump grow huge and undo it (this step never converged in 20000 sweeps), so an
    # extrapolation larger than 1000 times the sweeps' own change restarts the history instead
    plain_settings = SolverSettings(tolerance=1e-4, max_iterations=20000)
    settling = _resting_grains(plain_settings)
    settling.run(405)
    state = settling.checkpoint()
    sweeps = {}
    for name, settings in (("plain", plain_settings),
                           ("anderson", SolverSettings(tolerance=1e-4, max_iterations=20000, anderson_memory=3,
                                                       anderson_period=2))):
        sim = _resting_grains(settings)
        sim.restore(state)
        stats = sim.run(1)
        assert stats.n_unconverged == 0, name
        sweeps[name] = int(stats.iterations[0])
    assert sweeps["plain"] > 500  # the drift is there
    assert sweeps["anderson"] <= 1.1 * sweeps["plain"] + 50
