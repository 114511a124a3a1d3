"""Runs are deterministic and resume bit for bit from a checkpoint."""
import numpy as np
import pytest

from granular_slip import Simulation, SimulationError, SolverSettings
from granular_slip.contact.relative_motion import relative_motion
from granular_slip.simulation import RunawayVelocity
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
    # one top grain flies up at `fraction` d_min per step relative to its layer's mean
    # (8 columns: the periodic strip holds three broad-phase cells of its alert)
    sim = Simulation(deposit_scene(n_columns=8, n_rows=2), dt=1e-4)
    d_min = float(np.min(sim.scene.diameters))
    top = int(np.argmax(sim.positions[:, 1]))
    # its speed relative to the flow is proportional to its own (its layer's mean moves with it)
    unit = np.zeros((sim.n_bodies, 3))
    unit[top, 1] = 1.0
    per_unit = relative_motion(sim.positions, unit, sim.detector.radii, layer=sim.flow_layer).speeds[top]
    assert 0.5 < per_unit < 1.0  # shared with its layer mates
    sim._state[top, 1] = fraction * d_min / sim.dt / per_unit
    if stops:
        with pytest.raises(RunawayVelocity, match=rf"bodies {top}\b.*relative to the flow"):
            sim.step()
    else:
        sim.step()
        assert sim.velocities[top, 1] > 0.35 * d_min / sim.dt / per_unit


def test_a_bed_moving_as_a_whole_faster_than_the_bound_runs_on():
    # the whole bed slides along the base at 0.8 d_min per step: no grain moves relative to
    # the flow around it (12 columns: the periodic strip holds three cells of this fast alert)
    sim = Simulation(deposit_scene(n_columns=12, n_rows=2), dt=1e-4)
    sim._state[: sim.n_bodies, 0] = 0.8 * float(np.min(sim.scene.diameters)) / sim.dt
    sim.run(3)
    assert sim.step_count == 3


@pytest.mark.parametrize("fraction, stops", [(0.3, False), (0.6, True)])
def test_the_guard_stops_a_flow_shearing_layers_past_each_other(fraction, stops):
    # v_x = rate y, with rate dt d_max = fraction d_min: the layer means follow it
    # exactly; 12 columns hold three broad-phase cells of the alert of the fastest grain
    sim = Simulation(deposit_scene(n_columns=12, n_rows=2), dt=1e-4)
    rate = fraction * float(np.min(sim.scene.diameters)) / (sim.dt * float(np.max(sim.scene.diameters)))
    sim._state[: sim.n_bodies, 0] = rate * sim.positions[:, 1]
    if stops:
        with pytest.raises(RunawayVelocity, match=r"runaway velocity at step 1 .* flow shears"):
            sim.step()
    else:
        sim.step()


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
