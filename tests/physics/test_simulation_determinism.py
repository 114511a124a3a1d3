"""Runs are deterministic and resume bit for bit from a checkpoint."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SimulationError, SolverSettings
from granular_slip.contact.relative_motion import relative_motion
from granular_slip.simulation import RunawayVelocity
from granular_slip.geometry import polydisperse_polygons
from tests.conftest import deposit_scene


def settle(n_steps, seed=7):
    sim = Simulation(deposit_scene(n_columns=6, n_rows=4, seed=seed), dt=1e-4,
                     solver=SolverSettings(tolerance=1e-4, max_iterations=500))
    sim.run(n_steps)
    return sim


def state(sim):
    return np.concatenate((sim.positions.ravel(), sim.angles, sim.velocities.ravel(), sim.omegas))


def test_same_scene_and_seed_give_same_bits():
    a, b = settle(400), settle(400)
    assert np.array_equal(state(a), state(b))
    assert np.array_equal(a.impulses, b.impulses)


def test_other_seed_gives_other_run():
    assert not np.array_equal(state(settle(50, seed=7)), state(settle(50, seed=8)))


def test_checkpoint_resumes_bit_for_bit():
    straight = settle(400)
    first = settle(250)
    saved = first.checkpoint()
    resumed = Simulation(deposit_scene(n_columns=6, n_rows=4, seed=7), dt=1e-4,
                         solver=SolverSettings(tolerance=1e-4, max_iterations=500))
    resumed.restore(saved)
    resumed.run(150)
    assert np.array_equal(state(resumed), state(straight))
    assert np.array_equal(resumed.statistics.iterations, straight.statistics.iterations)


def test_runaway_velocity_stops_the_run_naming_step_and_bodies():
    scene = deposit_scene(n_columns=6, n_rows=2)
    sim = Simulation(scene, dt=1e-4)
    sim._state[3, 0] = 1e4  # body 3 would cross many diameters in one step
    with pytest.raises(RunawayVelocity, match=r"runaway velocity at step 1 .* bodies 3\b"):
        sim.step()


@pytest.mark.parametrize("fraction, stops", [(0.4, False), (0.6, True)])
def test_the_guard_lets_a_grain_fly_up_to_half_the_smallest_diameter_per_step_relative_to_the_flow(
        fraction, stops):
    # the whole bed moves along x at 3 d_min per step, which the guard ignores; one
    # top grain flies up at `fraction` d_min per step relative to its layer's mean
    # 8 columns: the periodic strip holds three broad-phase cells of the flying grain's alert
    sim = Simulation(deposit_scene(n_columns=8, n_rows=2), dt=1e-4)
    d_min = float(np.min(sim.scene.diameters))
    top = int(np.argmax(sim.positions[:, 1]))
    # its speed relative to the flow is proportional to its own (its layer's mean moves with it)
    unit = np.zeros((sim.n_bodies, 3))
    unit[top, 1] = 1.0
    per_unit = relative_motion(sim.positions, unit, sim.detector.radii, layer=sim.flow_layer).speeds[top]
    assert 0.5 < per_unit < 1.0  # shared with its layer mates
    sim._state[: sim.n_bodies, 0] = 3.0 * d_min / sim.dt  # and the bed slides as a whole
    sim._state[top, 1] = fraction * d_min / sim.dt / per_unit
    if stops:
        with pytest.raises(RunawayVelocity, match=rf"bodies {top}\b.*relative to the flow"):
            sim.step()
    else:
        sim.step()
        assert sim.velocities[top, 1] > 0.35 * d_min / sim.dt / per_unit


@pytest.mark.parametrize("fraction, stops", [(0.3, False), (0.6, True)])
def test_the_guard_stops_a_flow_shearing_layers_past_each_other(fraction, stops):
    # v_x = rate y, with rate dt d_max = fraction d_min: the layer means follow it
    # exactly; 12 columns hold three broad-phase cells of the sheared alert
    sim = Simulation(deposit_scene(n_columns=12, n_rows=3), dt=1e-4)
    rate = fraction * float(np.min(sim.scene.diameters)) / (sim.dt * float(np.max(sim.scene.diameters)))
    sim._state[: sim.n_bodies, 0] = rate * sim.positions[:, 1]
    if stops:
        with pytest.raises(RunawayVelocity, match=r"runaway velocity at step 1 .* flow shears"):
            sim.step()
    else:
        sim.step()


def test_a_bed_moving_as_a_whole_runs_as_the_bed_at_rest():
    # Galilean invariance: no walls, no gravity, grains colliding in a periodic
    # strip; the same run boosted by 5 d_min per step along x and 2 along y
    def strip(boost):
        rng = np.random.default_rng(3)
        scene = Scene(gravity=(0.0, 0.0), periodic_length=8 * 1.3e-3)
        shapes, _, angles = polydisperse_polygons(24, n_vertices=5, elliptic_factor=1.5, diameter=1e-3,
                                                  polydispersity=0.1, rng=rng)
        for k, (shape, angle) in enumerate(zip(shapes, angles)):
            row, col = divmod(k, 8)
            scene.add_polygon(shape, ((col + 0.5) * 1.3e-3, (row + 0.5) * 1.3e-3), angle=angle,
                              velocity=tuple(rng.normal(0.0, 0.3, 2) + boost), omega=rng.normal(0.0, 100.0),
                              density=1000.0, material="grain")
        scene.contact_law("grain", "grain", friction=0.3)
        return Simulation(scene, dt=1e-4, solver=SolverSettings(tolerance=1e-8, max_iterations=5000))

    rest = strip(np.zeros(2))
    boost = np.array([5.0, 2.0]) * float(np.min(rest.scene.diameters)) / rest.dt
    moving = strip(boost)
    contacts_rest = contacts_moving = 0
    for _ in range(200):
        rest.step()
        moving.step()
        contacts_rest += rest.statistics.n_contacts[-1]
        contacts_moving += moving.statistics.n_contacts[-1]
    assert contacts_rest == contacts_moving > 100  # the grains met, and the same contacts were found
    length = rest.scene.periodic_length
    shifted = moving.positions - boost * moving.time
    dx = (shifted[:, 0] - rest.positions[:, 0] + 0.5 * length) % length - 0.5 * length
    # rounding of positions of size |boost| t ~ 1e2 d grows through the collisions: 1e-9 d
    np.testing.assert_allclose(dx, 0.0, atol=1e-12)
    np.testing.assert_allclose(shifted[:, 1], rest.positions[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(moving.velocities - boost, rest.velocities, rtol=0, atol=1e-9)


def test_nan_stops_the_run():
    sim = Simulation(deposit_scene(n_columns=6, n_rows=2), dt=1e-4)
    sim._state[5, 2] = np.nan
    with pytest.raises(SimulationError, match=r"non-finite state at step 1 .* bodies 5\b") as raised:
        sim.step()
    assert not isinstance(raised.value, RunawayVelocity)


@pytest.mark.parametrize("dt", [2e-3, 1e-7])
def test_time_step_outside_documented_range_warns(dt):
    # d = 1 mm, g = 9.81: dt sqrt(g/d) = 0.2 and 3e-6, outside [1e-4, 0.05]
    with pytest.warns(UserWarning, match=r"dt sqrt\(g/d\) = .* outside the documented range"):
        Simulation(deposit_scene(n_columns=6, n_rows=1), dt=dt)
