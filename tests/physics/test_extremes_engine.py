"""The engine at the edges of its parameter space: short scenes built with Scene
and Simulation, each checking a physical fact besides three sanity checks.

Every test asserts that

* positions, angles, velocities and angular velocities stay finite;
* the mean interpenetration over the contacts of every step, mean of
  max(-gap, 0) over the contacts present, stays <= 1 % d (the bound the engine is held to).
  The Signorini condition with the predicted gap lets a resting contact sink by
  nothing and an impact by at most (1 - theta) dt |u_n| (README), 0.5 % d at
  dt sqrt(g/d) = 0.01 and 1 sqrt(gd); the mean is dominated by resting contacts
  (the worst per-step mean measured 1e-15 to 4.3e-3 d in the scenes below);
* ``StepStatistics.n_unconverged`` is reported and equals the count measured
  for the scene (or 0 where the scene converges by construction): a change of
  that count is a change of the solver's behaviour, to be looked at.

`OverlapRecorder`, `assert_finite`, `assert_sane` and `MEAN_OVERLAP` are shared
with test_extremes_chute.py.
"""
import math
import warnings

import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import polydisperse_polygons, regular_polygon
from tests.conftest import DIAMETER, GRAVITY, deposit_scene, square

DT = 1e-4  # dt sqrt(g/d) = 0.0099 with d = 1 mm, g = 9.81
#: The bound on the mean interpenetration over contacts [m].
MEAN_OVERLAP = 0.01 * DIAMETER
VELOCITY_SCALE = math.sqrt(GRAVITY * DIAMETER)


class OverlapRecorder:
    """Callback of Simulation.run: the mean and the largest max(-gap, 0) over the
    contacts of every step [m]."""

    def __init__(self):
        self.means = []
        self.maxima = []

    def __call__(self, sim):
        overlap = np.maximum(-sim.contacts.gaps, 0.0)
        self.means.append(float(overlap.mean()) if overlap.size else 0.0)
        self.maxima.append(float(overlap.max()) if overlap.size else 0.0)

    @property
    def worst_mean(self):
        """Largest per-step mean overlap [m]."""
        return max(self.means, default=0.0)


def assert_finite(sim):
    for name in ("positions", "angles", "velocities", "omegas"):
        assert np.all(np.isfinite(getattr(sim, name))), name


def assert_sane(sim, recorder, stats, n_unconverged):
    """The three checks of every test (see the module docstring)."""
    assert_finite(sim)
    assert recorder.worst_mean <= MEAN_OVERLAP
    assert stats.n_unconverged == n_unconverged


def tilt(sim, angle_deg):
    theta = math.radians(angle_deg)
    sim.set_gravity((GRAVITY * math.sin(theta), -GRAVITY * math.cos(theta)))


def deposited_bed(*, base_friction=0.8, grain_friction=0.3, tolerance=1e-4, seed=1, recorder=None):
    """18 polydisperse pentagons (6 columns x 3 rows, periodic) after 1500 steps
    (0.15 s) of deposition under gravity normal to the base: at rest to KE = 2e-11
    (mu_pw = 0) to 3e-7 M g d (mu_pw = 1e-6)."""
    scene = deposit_scene(n_columns=6, n_rows=3, base_friction=base_friction, grain_friction=grain_friction,
                          seed=seed)
    sim = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=tolerance, max_iterations=2000))
    stats = sim.run(1500, callback=recorder)
    return sim, stats


def mean_velocity(sim):
    return float(sim.masses @ sim.velocities[:, 0] / sim.masses.sum())


def mechanical_energy(sim):
    """Kinetic plus potential energy in gravity along -y [J/m]."""
    return sim.kinetic_energy() + GRAVITY * float(sim.masses @ sim.positions[:, 1])


# --------------------------------------------------------------- base friction
@pytest.mark.parametrize("base_friction", [0.0, 1e-6])
def test_bed_on_frictionless_base_slides_as_a_block(base_friction):
    recorder = OverlapRecorder()
    sim, deposit = deposited_bed(base_friction=base_friction, recorder=recorder)
    angle = 30.0
    tilt(sim, angle)
    times, velocities = [], []
    stats = sim.run(1000, callback=lambda s: (recorder(s), times.append(s.time),
                                              velocities.append(mean_velocity(s))))
    theta = math.radians(angle)
    expected = GRAVITY * (math.sin(theta) - base_friction * math.cos(theta))
    slope = np.polyfit(times, velocities, 1)[0]
    # The bed's momentum changes only by gravity and the base's tangential impulses,
    # |r_t| <= mu_pw r_n: the slope is exact for mu_pw = 0 and within mu_pw cot(theta)
    # = 1.7e-6 for mu_pw = 1e-6 even if some base contacts did not slide (measured
    # 9e-15 and 2e-16). 1e-5 is a thousand times the 1 % bound.
    assert slope == pytest.approx(expected, rel=1e-5)
    # As a block: with no shear at the base the contact network of the deposit is
    # the static one in the accelerating frame; spread of v_x over the grains
    # measured 6e-6 and 1e-6 of the velocity gained
    gained = expected * 1000 * DT
    assert np.ptp(sim.velocities[:, 0]) < 1e-4 * gained
    assert np.abs(sim.velocities[:, 1]).max() < 1e-6 * VELOCITY_SCALE  # no lift-off
    assert_sane(sim, recorder, stats, 0)
    assert deposit.n_unconverged == 0


def base_slip(sim):
    """(sum of r_n |u_t|, sum of r_n) over the base contacts with r_n > 0 of the
    last step, u_t the velocity at the end of the step of the grain's material
    point at the contact (the base is static)."""
    contacts = sim.contacts
    base = np.flatnonzero((contacts.bodies[:, 0] < 0) & (sim.impulses[:, 0] > 0))
    bodies = contacts.bodies[base, 1]
    arms = contacts.arms[base, 1]
    slip = np.abs(sim.velocities[bodies, 0] - sim.omegas[bodies] * arms[:, 1])
    normal = sim.impulses[base, 0]
    return float(normal @ slip), float(normal.sum())


def test_base_friction_ten_stops_sliding_at_the_base():
    """mu_pw = 10 on a bed tilted to 45 degrees: the bed flows (mean velocity
    0.53 sqrt(gd) over the 0.1 s after the tilt) but its grains roll on the base, not slide."""
    recorder = OverlapRecorder()
    sim, deposit = deposited_bed(base_friction=10.0, recorder=recorder)
    tilt(sim, 45.0)
    weighted_slip, base_impulse, velocities = 0.0, 0.0, []

    def sample(s):
        nonlocal weighted_slip, base_impulse
        recorder(s)
        slip, impulse = base_slip(s)
        weighted_slip += slip
        base_impulse += impulse
        velocities.append(mean_velocity(s))

    stats = sim.run(1000, callback=sample)
    bed_velocity = float(np.mean(velocities))
    assert bed_velocity > 0.1 * VELOCITY_SCALE  # the bed flows: the slip check is not trivial
    # Base-impulse-weighted sliding velocity over the base contacts of all steps, relative to
    # the bed's velocity: measured 6e-4 (seed 1; 1.3e-3 for seed 2), against 0.67 with mu_pw = 0.8.
    # It is not zero: 4 % of the loaded base contacts slide (|u_t| > 1e-4 sqrt(gd)), 265 of
    # those 270 on the Coulomb cone |r_t| = mu_pw r_n, as Coulomb allows (impacts at grazing
    # incidence, pivoting vertices with mu_pw W_nt / W_nn up to 8: the Painleve regime).
    assert weighted_slip / base_impulse < 1e-2 * bed_velocity
    # measured: 14 of the 1000 flow steps and 2 of the 1500 deposit steps (landing) reach
    # the 2000-sweep cap, against 0 and 0 with mu_pw = 0.8: the Painleve-regime contacts
    # slow Gauss-Seidel down
    assert_sane(sim, recorder, stats, 14)
    assert deposit.n_unconverged == 2


# -------------------------------------------------------------- grain friction
@pytest.mark.parametrize("base_friction", [0.8, 0.0])
def test_frictionless_grains_settle_losing_energy(base_friction):
    recorder = OverlapRecorder()
    scene = deposit_scene(n_columns=6, n_rows=3, grain_friction=0.0, base_friction=base_friction, seed=1)
    sim = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-4, max_iterations=2000))
    scale = float(sim.masses.sum()) * GRAVITY * DIAMETER  # M g d
    energies, kinetic = [mechanical_energy(sim)], [sim.kinetic_energy()]
    stats = sim.run(3000, callback=lambda s: (recorder(s), energies.append(mechanical_energy(s)),
                                                kinetic.append(s.kinetic_energy())))
    # e = 0: the mechanical energy never rises. Per step it may, by the solver's
    # tolerance and the (omega dt)^2 r drift of rotating contacts: measured at most
    # 1.7e-7 (mu_pw = 0.8) and 4.8e-7 M g d (mu_pw = 0); pushing overlaps apart
    # (a push-out velocity) would add ~1e-4 M g d per event.
    assert np.diff(energies).max() < 5e-6 * scale
    # Settled: the fall released 1.5-1.6 M g d, the kinetic energy peaked at 0.6 M g d;
    # frictionless grains keep creeping (the bed compacts: its potential energy still falls
    # by 6e-5 to 2.4e-4 M g d over the last 0.1 s), at KE 8e-5 and 3e-4 M g d after 0.3 s.
    assert max(kinetic) > 0.1 * scale
    assert kinetic[-1] < 1e-3 * scale
    assert_sane(sim, recorder, stats, 0)


# ---------------------------------------------------------------------- scaling
#: Steps of the deposit below reaching the 2000-sweep cap at tolerance 1e-6 (measured,
#: the same in every rescaled run: the landing of the grains on the base and each other).
UNCONVERGED_DEPOSIT = 19


def scaled_deposit(gravity, density, tolerance=1e-6, n_steps=1200):
    """The deposit of 18 pentagons with dt = DT sqrt(9.81 / g): the same run in
    units of d, sqrt(d/g) and m sqrt(gd)."""
    scene = deposit_scene(n_columns=6, n_rows=3, gravity=(0.0, -gravity), density=density, seed=1)
    sim = Simulation(scene, dt=DT * math.sqrt(GRAVITY / gravity),
                     solver=SolverSettings(tolerance=tolerance, max_iterations=2000))
    recorder = OverlapRecorder()
    stats = sim.run(n_steps, callback=recorder)
    return sim, stats, recorder


@pytest.fixture(scope="module")
def reference_deposit():
    return scaled_deposit(GRAVITY, 1000.0)


@pytest.mark.parametrize("gravity, density", [(4 * GRAVITY, 1000.0), (GRAVITY, 16000.0)])
def test_power_of_two_rescaling_is_bit_exact(reference_deposit, gravity, density):
    """g x 4 (dt / 2) or rho x 16: every quantity of the engine scales by a power of
    two, exactly in floating point, and every tolerance of the engine (alert
    distance, solver norms, flip tolerance, runaway guard) is dimensionless, so the
    scaled runs are the same bits."""
    reference, reference_stats, _ = reference_deposit
    sim, stats, recorder = scaled_deposit(gravity, density)
    velocity_factor = math.sqrt(gravity / GRAVITY)
    impulse_factor = density / 1000.0 * velocity_factor
    assert np.array_equal(sim.positions, reference.positions)
    assert np.array_equal(sim.angles, reference.angles)
    assert np.array_equal(sim.velocities, velocity_factor * reference.velocities)
    assert np.array_equal(sim.omegas, velocity_factor * reference.omegas)
    assert np.array_equal(sim.impulses, impulse_factor * reference.impulses)
    assert np.array_equal(stats.iterations, reference_stats.iterations)
    assert_sane(sim, recorder, stats, UNCONVERGED_DEPOSIT)


@pytest.mark.parametrize("gravity, density", [(98.1, 1000.0), (GRAVITY, 10000.0), (98.1, 10000.0)])
def test_rescaled_deposit_collapses(reference_deposit, gravity, density):
    """g = 98.1 and rho_p = 10000: positions in d, velocities in sqrt(gd) and
    impulses in m sqrt(gd) after the same scaled time (1200 steps, 11.9 sqrt(d/g))
    agree with the base case.

    Factors of 10 round differently from the base case (masses rho A, steps
    g dt), by ~1e-16 relative, and a deposit amplifies that: a frictional packing
    keeps any perturbation of its rest positions, and once a perturbation changes
    one Gauss-Seidel stopping decision the runs differ at the solver tolerance.
    Measured max deviation of the positions: 6.7e-9, 1.9e-9 and 5.4e-12 d at
    tolerance 1e-6 (seeds 1 and 2: at most 2.4e-8 d); at tolerance 1e-4 it reaches
    2.8e-3 d for rho x 10 (seed 1: the sweep counts first differ at step 231,
    until which the positions agree to 2.6e-14 d). Bound: 1e-6 d."""
    reference, _, _ = reference_deposit
    sim, stats, recorder = scaled_deposit(gravity, density)
    velocity_factor = math.sqrt(gravity / GRAVITY)
    assert np.abs(sim.positions - reference.positions).max() < 1e-6 * DIAMETER
    assert np.abs(sim.angles - reference.angles).max() < 1e-6
    # at rest by then: both velocities are ~1e-9 sqrt(gd) (measured difference 1e-10 sqrt(gd))
    scaled = sim.velocities / velocity_factor - reference.velocities
    assert np.abs(scaled).max() < 1e-6 * VELOCITY_SCALE
    # the base carries the weight in both: impulses scale with m sqrt(gd)
    weight = float(sim.masses.sum()) * gravity * sim.dt
    base = sim.contacts.bodies[:, 0] < 0
    assert sim.impulses[base, 0].sum() == pytest.approx(weight, rel=1e-4)
    assert_sane(sim, recorder, stats, UNCONVERGED_DEPOSIT)


# ------------------------------------------------------------------ elastic gas
def elastic_gas(pitch, speed, n_side=6, seed=3):
    """36 polydisperse elongated pentagons on a square lattice of the given pitch
    [d] in a gravity-free periodic box, random velocities of scale ``speed`` [m/s]
    and spins, e = 1, frictionless."""
    rng = np.random.default_rng(seed)
    scene = Scene(gravity=(0.0, 0.0), periodic_length=n_side * pitch * DIAMETER)
    shapes, _, angles = polydisperse_polygons(n_side * n_side, n_vertices=5, elliptic_factor=1.5,
                                              diameter=DIAMETER, polydispersity=0.1, rng=rng)
    for k, (shape, angle) in enumerate(zip(shapes, angles)):
        row, col = divmod(k, n_side)
        scene.add_polygon(shape, ((col + 0.5) * pitch * DIAMETER, (row + 0.5) * pitch * DIAMETER), angle=angle,
                          velocity=rng.normal(0.0, speed, 2), omega=rng.normal(0.0, speed / DIAMETER),
                          density=1000.0, material="grain")
    scene.contact_law("grain", "grain", friction=0.0, restitution=1.0)
    return Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-10, max_iterations=2000))


def run_gas(pitch, speed):
    sim = elastic_gas(pitch, speed)
    e0 = sim.kinetic_energy()
    recorder, energies, active = OverlapRecorder(), [], []
    stats = sim.run(400, callback=lambda s: (recorder(s), energies.append(s.kinetic_energy()),
                                             active.append(int(np.count_nonzero(s.impulses[:, 0] > 0)))))
    return sim, stats, recorder, np.array(energies) / e0, active


@pytest.mark.parametrize("pitch, speed, n_impulses", [(2.0, 0.05, 33), (1.3, 0.1, 155)])
def test_elastic_frictionless_gas_keeps_its_energy(pitch, speed, n_impulses):
    """Newton's law with e = 1 and no friction conserves the kinetic energy of
    collisions: measured |E/E0 - 1| <= 4e-14 over 400 steps (0.04 s) with 33 and
    155 contact-steps carrying impulses, up to 3 at once. Bound 1e-9: the solver
    tolerance is 1e-10."""
    sim, stats, recorder, energies, active = run_gas(pitch, speed)
    assert sum(active) == n_impulses  # collisions happened (measured)
    assert np.abs(energies - 1.0).max() < 1e-9
    assert_sane(sim, recorder, stats, 0)


def test_elastic_gas_with_near_coincident_contact_points_keeps_its_energy():
    # pitch 1.5 d, 0.1 m/s, seed 3: at step 175 an incident edge is clipped to a
    # sliver 1.2e-4 d long; its two ends are merged into one point (narrow phase,
    # MERGE_DISTANCE), so the step converges and no energy is gained
    # (measured: 0 unconverged steps, max E/E0 - 1 = 2e-13)
    sim, stats, recorder, energies, _ = run_gas(1.5, 0.1)
    assert_sane(sim, recorder, stats, 0)
    assert energies.max() <= 1.0 + 1e-9


# ----------------------------------------------------------- degenerate geometry
PENTAGON = regular_polygon(5, DIAMETER)  # one vertex on +y, flat bottom face
PENTAGON_FOOT = -float(PENTAGON[:, 1].min())  # height of its centroid resting on its face
PENTAGON_TIP = float(PENTAGON[:, 1].max())  # centroid to top vertex


def degenerate_scene(name):
    """Two or six bodies touching exactly (gap 0) on a base, friction 0.5.

    Returns (scene, stable, pair): whether the configuration is an equilibrium
    that must hold, and the pair of bodies whose exact contact is tested."""
    scene = Scene(gravity=(0.0, -GRAVITY))
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    scene.contact_law("grain", "base", friction=0.5)
    scene.contact_law("grain", "grain", friction=0.5)
    cube = square(DIAMETER)
    d = DIAMETER
    if name == "parallel faces, offset":  # a square on a square, shifted by 0.3 d
        scene.add_polygon(cube, (0.0, 0.5 * d), density=1000.0)
        scene.add_polygon(cube, (0.3 * d, 1.5 * d), density=1000.0)
        return scene, True, (0, 1)
    if name == "block of squares, gap 0":  # 3 x 2 squares, every face on a face
        for row in range(2):
            for col in range(3):
                scene.add_polygon(cube, (col * d, (row + 0.5) * d), density=1000.0)
        return scene, True, (0, 1)
    if name == "square corner on corner":  # falls past the corner to the base
        scene.add_polygon(cube, (0.0, 0.5 * d), density=1000.0)
        scene.add_polygon(cube, (d, 1.5 * d), density=1000.0)
        return scene, False, (0, 1)
    if name == "pentagon vertex on vertex":  # an inverted pentagon balanced tip to tip: topples
        scene.add_polygon(PENTAGON, (0.0, PENTAGON_FOOT), density=1000.0)
        scene.add_polygon(PENTAGON, (0.0, PENTAGON_FOOT + 2 * PENTAGON_TIP), angle=math.pi, density=1000.0)
        return scene, False, (0, 1)
    if name == "pentagon vertex on edge midpoint":  # on the 36-degree edge of a pentagon: slides off
        scene.add_polygon(PENTAGON, (0.0, PENTAGON_FOOT), density=1000.0)
        middle = 0.5 * (PENTAGON[0] + PENTAGON[4])
        scene.add_polygon(PENTAGON, (middle[0], middle[1] + PENTAGON_FOOT + PENTAGON_TIP), angle=math.pi,
                          density=1000.0)
        return scene, False, (0, 1)
    if name == "pentagon vertex on square face midpoint":  # balanced, symmetric to round-off
        scene.add_polygon(cube, (0.0, 0.5 * d), density=1000.0)
        scene.add_polygon(PENTAGON, (0.0, d + PENTAGON_TIP), angle=math.pi, density=1000.0)
        return scene, True, (0, 1)
    raise ValueError(name)


DEGENERATE = ["parallel faces, offset", "block of squares, gap 0", "square corner on corner",
              "pentagon vertex on vertex", "pentagon vertex on edge midpoint",
              "pentagon vertex on square face midpoint"]


@pytest.mark.parametrize("name", DEGENERATE)
def test_exactly_touching_bodies(name):
    scene, stable, pair = degenerate_scene(name)
    # tolerance 1e-8: at 1e-10 the hyperstatic block of squares (redundant face-face
    # points, many impulse distributions) stalls in 124 of 500 steps; at 1e-6 two squares
    # landed side by side with friction saturated at the base stall in 107 of 500 steps
    sim = Simulation(scene, dt=DT, solver=SolverSettings(tolerance=1e-8, max_iterations=2000))
    start = sim.positions.copy()
    e0 = mechanical_energy(sim)
    sim.step()
    contacts = sim.contacts
    between = np.all(np.sort(contacts.bodies, axis=1) == pair, axis=1)
    # found at gap 0: the positions are exact up to the rounding of the vertex coordinates
    assert np.any(between)
    assert np.abs(contacts.gaps[between]).max() <= 1e-12 * DIAMETER
    assert np.any((contacts.bodies[:, 0] < 0) & (contacts.bodies[:, 1] == 0))  # the lower body on the base
    recorder, lowest = OverlapRecorder(), [float(sim.impulses[:, 0].min())]
    recorder(sim)
    stats = sim.run(499, callback=lambda s: (recorder(s), lowest.append(float(s.impulses[:, 0].min()))))
    assert min(lowest) >= 0.0  # Signorini: normal impulses never pull
    weight = float(sim.masses.sum()) * GRAVITY * DT
    base = sim.contacts.bodies[:, 0] < 0
    if stable:
        # stacking holds: measured drift 3e-14 to 1e-11 d; base carries the weight to 3e-13
        assert np.abs(sim.positions - start).max() < 1e-9 * DIAMETER
        assert sim.impulses[base, 0].sum() == pytest.approx(weight, rel=1e-9)
    else:
        # the upper body fell (potential energy released: 0.14 to 0.5 M g d) ...
        assert mechanical_energy(sim) < e0 - 0.1 * float(sim.masses.sum()) * GRAVITY * DIAMETER
        # ... without sinking into the lower one or the base
        assert max(recorder.maxima) < 0.01 * DIAMETER
    assert_sane(sim, recorder, stats, 0)


# ------------------------------------------------------------ time-step bounds
@pytest.mark.parametrize("seed, scaled_dt", [(0, 0.05), (1, 0.05), (2, 0.05), (3, 0.05), (0, 1e-4), (1, 1e-4),
                                             (2, 1e-4), (4, 1e-4)])
def test_time_step_at_the_documented_bounds_does_not_warn(seed, scaled_dt):
    """dt sqrt(g/d) exactly at either end of the documented range [1e-4, 0.05]
    (dt computed from the scene's mean diameter d) is inside it: no warning."""
    scene = deposit_scene(n_columns=6, n_rows=2, seed=seed)
    d_mean = float(np.mean(scene.compiled().diameters))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim = Simulation(scene, dt=scaled_dt * math.sqrt(d_mean / GRAVITY))
    recorder = OverlapRecorder()
    stats = sim.run(100, callback=recorder)
    assert_sane(sim, recorder, stats, 0)
