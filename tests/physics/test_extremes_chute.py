"""The chute at the edges of its parameter space: tiny ChuteRun and
chute_simulation cases (steepest and flat chute, a 100 d column, monodisperse
and very elongated grains, the time-step bounds), and a single layer of grains
on the base, below the thinnest bed of a run.

Each test checks, besides its physical fact, that the state stays finite, that
the mean interpenetration over the contacts of every step stays <= 1 % d and
that the count of unconverged steps equals the one measured (see
test_extremes_engine.py, whose helpers these tests share).
"""
import math
import re
import warnings

import numpy as np
import pytest
from test_extremes_engine import MEAN_OVERLAP, OverlapRecorder, assert_finite, assert_sane

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.analysis.steady import VELOCITY_DRIFT
from granular_slip.chute import at_rest, bed_height, chute_simulation
from granular_slip.chute_run import ChuteRun
from granular_slip.config import Base, Chute, Particles, RunConfig, RunSettings, SolverSection
from tests.conftest import deposit_scene

D = 1e-3  # particles.diameter default [m]
G = 9.81
DT_WARNING = r"dt sqrt\(g/d\) = .* is outside the documented range"

#: A tiny run: 0.1 s deposit (continued until at rest), 0.05 s of flow, the last 0.03 s averaged.
SHORT_RUN = RunSettings(settle_duration=0.1, duration=0.05, averaging_window=0.03, sampling_interval=0.002,
                        snapshot_interval=0.05, checkpoint_interval=100000)


def chute_config(*, particles=None, base_friction=0.8, angle_deg=0.0, height=4.0, length=8.0, dt_scaled=0.01,
                 tolerance=1e-4):
    return RunConfig(particles=particles or Particles(), base=Base(friction=base_friction),
                     chute=Chute(angle_deg=angle_deg, height=height, length=length),
                     solver=SolverSection(dt_scaled=dt_scaled, tolerance=tolerance), run=SHORT_RUN)


def settle(sim, recorder, *, min_steps=1000, max_steps=6000):
    """Step until at rest (checked every 100 steps after min_steps), as ChuteRun deposits."""
    while sim.step_count < max_steps:
        sim.run(100, callback=recorder)
        if sim.step_count >= min_steps and at_rest(sim):
            return True
    return False


def base_normal_impulse(sim):
    base = sim.contacts.bodies[:, 0] < 0
    return float(sim.impulses[base, 0].sum())


def weight_impulse(sim):
    """|g| M dt [N s/m]: the base impulse of a bed at rest."""
    return float(np.linalg.norm(sim.gravity)) * float(sim.masses.sum()) * sim.dt


def body_vertices(sim, b):
    c, s = math.cos(sim.angles[b]), math.sin(sim.angles[b])
    local = sim.scene.local_vertices[sim.scene.vertex_offsets[b]:sim.scene.vertex_offsets[b + 1]]
    return local @ np.array([[c, s], [-s, c]]) + sim.positions[b]


def resting_scene(sim, config, *, copies=1, pitch=0.0):
    """A scene of ``sim``'s grains at their current poses with zero velocities,
    ``copies`` times, copy k raised by k pitch [m]; the chute's base and laws."""
    scene = Scene(gravity=tuple(sim.gravity), periodic_length=sim.scene.periodic_length)
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    for k in range(copies):
        for b in range(sim.n_bodies):
            local = sim.scene.local_vertices[sim.scene.vertex_offsets[b]:sim.scene.vertex_offsets[b + 1]]
            scene.add_polygon(local, (sim.positions[b, 0], sim.positions[b, 1] + k * pitch), angle=sim.angles[b],
                              density=config.particles.density, material="grain")
    particles = config.particles
    scene.contact_law("grain", "grain", friction=particles.friction, restitution=particles.restitution)
    scene.contact_law("grain", "base", friction=config.base.friction, restitution=config.base.restitution)
    return scene


def series_overlaps_ok(run):
    """The run file's per-sample mean overlaps are within the bound."""
    return max(run.series["mean_overlap"]) <= MEAN_OVERLAP


# ------------------------------------------------------------------ chute runs
def test_chute_steeper_than_every_friction_accelerates_and_is_not_steady(tmp_path):
    """theta = 60 degrees, mu_pw = mu_p = 0.3 (tan theta = 1.73): 33 pentagons slide and
    accelerate; the steady-state verdict of the run says not steady."""
    config = chute_config(particles=Particles(friction=0.3), base_friction=0.3, angle_deg=60.0)
    run = ChuteRun(config, tmp_path / "run.h5")
    summary = run.execute(progress=False)
    assert not summary["steady"]
    assert summary["flowing"]
    # the velocity drifts by at least a T / t_end = 0.6 of its mean (measured 0.83), far above 5 %
    assert summary["velocity_drift"] > 5 * VELOCITY_DRIFT
    theta = math.radians(60.0)
    # The base traction is at most mu_pw times the normal one: the bed gains at least
    # g (sin - mu_pw cos) = 7.0 m/s^2; measured: every base contact slides, the slope is that bound
    # and the momentum balance error is 1 - mu_pw / tan(theta) = 0.8268 (to 1e-15)
    time, velocity = np.asarray(run.series["time"]), np.asarray(run.series["mean_velocity"])
    bound = G * (math.sin(theta) - 0.3 * math.cos(theta))
    # 0.98: the base normal impulse equals the weight only up to the change of vertical momentum
    assert np.polyfit(time, velocity, 1)[0] > 0.98 * bound
    assert summary["momentum_balance_error"] == pytest.approx(1 - 0.3 / math.tan(theta), abs=1e-3)
    assert series_overlaps_ok(run)
    assert_finite(run.sim)
    assert summary["unconverged_steps"] == 0


def test_flat_chute_is_a_static_bed_carrying_its_weight(tmp_path):
    """theta = 0 with Gauss-Seidel tolerance 1e-6: after the deposit the bed does
    not move and the base carries its weight at every step. (The overlaps of a ChuteRun
    are those of its series, sampled every 0.002 s of the flow.)"""
    config = chute_config(angle_deg=0.0, tolerance=1e-6)
    run = ChuteRun(config, tmp_path / "run.h5")
    summary = run.execute(progress=False)
    sim = run.sim
    assert summary["steady"]
    assert not summary["flowing"]
    assert run.settled_at_rest
    # the default tolerance, 1e-4; at rest the base impulse equals M g dt up to the change of
    # vertical momentum (measured 6e-13 on the last step, at most 5e-10 per sampling interval)
    assert base_normal_impulse(sim) == pytest.approx(weight_impulse(sim), rel=1e-4)
    weight_stress = float(sim.masses.sum()) * G / (config.chute.length * D)
    assert np.asarray(run.series["base_normal_stress"]) == pytest.approx(weight_stress, rel=1e-4)
    # no drift over the 0.05 s after the deposit: measured 7e-11 d
    tilt_frame = run.frames[0]
    assert np.abs(sim.positions - tilt_frame.positions).max() < 1e-6 * D
    assert series_overlaps_ok(run)
    assert_finite(sim)
    # measured: 3 deposit steps (landing impacts) reach the 20000-sweep cap at tolerance 1e-6, none after
    assert summary["unconverged_steps"] == 3
    assert np.all(sim.statistics.converged[run.tilt_step:])


# ----------------------------------------------------------------- tall column
def vertical_extent(sim):
    """(lowest, highest) vertex height of the grains [m]."""
    heights = np.concatenate([body_vertices(sim, b)[:, 1] for b in range(sim.n_bodies)])
    return float(heights.min()), float(heights.max())


def cold_start_iterations(sim, config, tolerance):
    """Sweeps one step needs from zero impulses at ``sim``'s configuration at rest:
    the cost of carrying the weight through the whole depth."""
    cold = Simulation(resting_scene(sim, config), dt=sim.dt,
                      solver=SolverSettings(tolerance=tolerance, max_iterations=200000, warm_start=False))
    report = cold.step()
    assert report.converged
    return report.iterations


def test_hundred_diameter_column_deposits():
    """H = 100 d on L = 6 d: ten copies of a deposited 10 d column (61 pentagons each),
    stacked 0.05 d apart, fall onto each other and settle: 610 grains, H = 100 d.

    (Depositing 610 grains from the chute lattice, 198 d tall, costs 46 s: the collapse
    reaches 15 sqrt(gd) with ~3000 sweeps per step. The stacked copies land at at most
    ~1.5 sqrt(gd).) Gauss-Seidel tolerance 1e-3: at 1e-4 the landing costs 25 s."""
    config = chute_config(height=10.0, length=6.0, tolerance=1e-3)
    block = chute_simulation(config)
    recorder = OverlapRecorder()
    assert settle(block, recorder)
    low, high = vertical_extent(block)
    scene = resting_scene(block, config, copies=10, pitch=high - low + 0.05 * D)
    column = Simulation(scene, dt=block.dt, solver=SolverSettings(tolerance=1e-3, max_iterations=20000))
    kinetic = []
    stats = column.run(1200, callback=lambda s: (recorder(s), kinetic.append(s.kinetic_energy())))
    scale = float(column.masses.sum()) * G * D  # M g d
    height = bed_height(column.positions, column.masses, config.particles.density, config.chute.length * D)
    assert height == pytest.approx(100 * D, rel=0.05)  # measured 101.4 d
    # deposited: the landing peaks at KE = 1.5 M g d (the copies fall through the gaps between
    # a flat bottom and the rough top below); from 0.05 s on the column creeps, KE fluctuating
    # between 1e-4 and 1e-3 M g d through 2400 steps (measured, at most 8.9e-4 in the last 200)
    assert max(kinetic) > 0.5 * scale
    assert max(kinetic[-200:]) < 3e-3 * scale
    # resting contacts do not sink; the mean overlap rises with depth and creep to 7.7e-4 d
    # at 1200 steps (the largest single overlap 0.83 % d)
    assert_sane(column, recorder, stats, 0)
    assert block.statistics.n_unconverged == 0
    # Iterations grow with depth: from zero impulses at tolerance 1e-4, one step of the 100 d
    # column takes 14071 sweeps, of the 10 d one 641 (ratio 22; 6.1 at tolerance 1e-3), while
    # warm-started steps at rest cost 5 to 7 sweeps in both.
    ratio = cold_start_iterations(column, config, 1e-4) / cold_start_iterations(block, config, 1e-4)
    assert ratio > 1.0


# --------------------------------------------------------- grains at the edges
DEPOSITS = {
    "monodisperse": dict(particles=Particles(polydispersity=0.0)),
    "elliptic factor 3": dict(particles=Particles(shape="elongated", elliptic_factor=3.0)),
}


@pytest.mark.parametrize("name", sorted(DEPOSITS))
def test_deposit_at_shape_extremes(name):
    config = chute_config(**DEPOSITS[name])
    sim = chute_simulation(config)
    recorder = OverlapRecorder()
    assert settle(sim, recorder)
    sim.run(400, callback=recorder)
    # at rest the base carries the weight up to the change of vertical momentum, which decays
    # after the first at-rest check: measured 4e-4 (elliptic factor 3) at it, 2e-6 400 steps later
    assert base_normal_impulse(sim) == pytest.approx(weight_impulse(sim), rel=1e-4)
    contacts = sim.contacts
    if name == "monodisperse":
        assert np.ptp(sim.scene.diameters) < 1e-12 * D
    # measured: the largest single overlap (an impact) 2.1 % d for elliptic factor 3, whose tips
    # swing in fast, 0.35 % d monodisperse; per-step mean <= 2.8e-4 d
    assert_sane(sim, recorder, sim.statistics, 0)


def test_single_layer_deposit_rests_on_the_base():
    """9 regular pentagons side by side above a periodic base of 12 d: a bed thinner than a run's
    (chute.height >= 2), so a scene rather than a chute configuration. Every grain comes to rest
    on the base, which carries the weight."""
    sim = Simulation(deposit_scene(n_columns=9, n_rows=1, elliptic_factor=1.0, spacing=12.0 / 9),
                     dt=0.01 * math.sqrt(D / G), solver=SolverSettings(tolerance=1e-4, max_iterations=20000))
    recorder = OverlapRecorder()
    assert settle(sim, recorder)
    sim.run(400, callback=recorder)
    assert base_normal_impulse(sim) == pytest.approx(weight_impulse(sim), rel=1e-4)
    contacts = sim.contacts
    loaded = contacts.bodies[(contacts.bodies[:, 0] < 0) & (sim.impulses[:, 0] > 0), 1]
    assert np.array_equal(np.unique(loaded), np.arange(sim.n_bodies))
    # measured: the largest single overlap 3.3e-5 d, per-step mean <= 2.2e-6 d
    assert_sane(sim, recorder, sim.statistics, 0)


# ------------------------------------------------------------- time-step bounds
def deposit_with_time_step(dt_scaled):
    """The monodisperse 33-grain deposit (d_min = d_p, so that the config's
    dt_scaled is the engine's dt sqrt(g/d)) for 20 sqrt(d/g); the warnings of
    the Simulation's construction."""
    config = chute_config(particles=Particles(polydispersity=0.0), dt_scaled=dt_scaled)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim = chute_simulation(config)
    recorder = OverlapRecorder()
    stats = sim.run(round(20 / dt_scaled), callback=recorder)
    return config, sim, stats, recorder, [str(w.message) for w in caught]


@pytest.mark.parametrize("dt_scaled, warns", [(0.01, False), (0.05, False), (0.1, True)])
def test_large_time_steps(dt_scaled, warns):
    """At the documented bound 0.05 and twice it: the deposit comes to rest and carries
    its weight. Overlaps grow with dt (impacts sink by up to (1 - theta) dt |u_n|): the
    worst per-step mean over the run measured 0.02, 0.11 and 0.27 % d, the worst single
    overlap 0.35, 1.6 and 4.1 % d, for dt sqrt(g/d) = 0.01, 0.05, 0.1."""
    _, sim, stats, recorder, messages = deposit_with_time_step(dt_scaled)
    assert any(re.search(DT_WARNING, m) for m in messages) == warns
    assert at_rest(sim)
    # at rest: the change of vertical momentum is small against the weight's impulse (measured
    # at most 4e-6 of it)
    assert base_normal_impulse(sim) == pytest.approx(weight_impulse(sim), rel=1e-4)
    assert_sane(sim, recorder, stats, 0)


def test_small_time_step_keeps_the_bed_at_rest():
    """dt sqrt(g/d) = 5e-5, below the documented 1e-4: the deposit, restarted at rest,
    stays put for 400 steps and the base carries its weight (the Signorini offsets
    gap / dt are large for the ~1e-10 d gaps of the deposit, and harmless)."""
    config, deposit, _, _, _ = deposit_with_time_step(0.01)
    dt = 5e-5 * math.sqrt(D / G)
    with pytest.warns(UserWarning, match=DT_WARNING):
        sim = Simulation(resting_scene(deposit, config), dt=dt, solver=SolverSettings(tolerance=1e-4))
    start = sim.positions.copy()
    recorder = OverlapRecorder()
    stats = sim.run(400, callback=recorder)
    assert np.abs(sim.positions - start).max() < 1e-8 * D  # measured 3.3e-10 d
    assert base_normal_impulse(sim) == pytest.approx(weight_impulse(sim), rel=1e-4)
    assert_sane(sim, recorder, stats, 0)


def test_config_at_the_documented_time_step_bound_does_not_warn():
    config = chute_config(dt_scaled=0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim = chute_simulation(config)
    recorder = OverlapRecorder()
    stats = sim.run(100, callback=recorder)
    assert_sane(sim, recorder, stats, 0)
