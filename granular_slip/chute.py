"""The inclined chute of the letter: a bed of polygons on a flat frictional base,
periodic along the flow (x), free surface on top.

Preparation: grains are placed without overlap on a lattice above the base,
deposited under gravity normal to the base until at rest, then gravity is tilted
to the chute angle, so the flow runs along +x. The bed thickness H is measured
from the deposit (see :func:`bed_height`), not assumed.
"""
import math

import numpy as np

from granular_slip.geometry import polydisperse_polygons
from granular_slip.scene import Scene
from granular_slip.simulation import Simulation
from granular_slip.solver import SolverSettings

#: Solid fraction assumed to size the number of grains from the requested H;
#: the actual H is measured after deposition.
DEPOSIT_SOLID_FRACTION = 0.80
#: The deposit is at rest when its kinetic energy per grain is below this
#: fraction of m g d.
REST_ENERGY = 1e-6
#: Deposition continues past settle_duration until at rest, at most this many times longer.
MAX_SETTLE_FACTOR = 4.0


def bed_grains(height, length):
    """The grains that fill a bed of ``height`` x ``length`` (both in d_p) at
    `DEPOSIT_SOLID_FRACTION`: H L phi / (pi / 4), not rounded (inf beyond floats).

    :func:`chute_scene` places ``max(1, round(bed_grains(H, L)))`` grains; configuration
    validation refuses a bed of more than :data:`granular_slip.config.MAX_GRAINS`.
    """
    return height * length * DEPOSIT_SOLID_FRACTION / (math.pi / 4)


def chute_scene(config):
    """The scene of a chute config, grains on a lattice, gravity normal to the base.

    Parameters
    ----------
    config : granular_slip.config.RunConfig

    Returns
    -------
    Scene
    """
    particles, chute = config.particles, config.chute
    d = particles.diameter
    length = chute.length * d
    n_bodies = max(1, round(bed_grains(chute.height, chute.length)))
    rng = np.random.default_rng(config.run.seed)
    shapes, _, angles = polydisperse_polygons(
        n_bodies, n_vertices=particles.n_vertices, elliptic_factor=particles.elliptic_factor,
        diameter=d, polydispersity=particles.polydispersity, rng=rng,
        vertex_axis=particles.vertex_axis or "minor", vertex_phase=particles.vertex_phase,
        elliptic_factor_spread=particles.elliptic_factor_spread)
    radius = max(float(np.linalg.norm(s, axis=1).max()) for s in shapes)
    n_columns = max(1, int(length // (2.05 * radius)))
    pitch_x = length / n_columns
    pitch_y = 2.05 * radius
    scene = Scene(gravity=(0.0, -chute.gravity), periodic_length=length)
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    for k, (shape, angle) in enumerate(zip(shapes, angles)):
        row, col = divmod(k, n_columns)
        # odd rows shifted by half a pitch so that columns do not align
        x = (col + 0.5 + 0.5 * (row % 2)) * pitch_x
        scene.add_polygon(shape, (x, (row + 0.5) * pitch_y + 0.05 * d), angle=angle,
                          density=particles.density, material="grain")
    scene.contact_law("grain", "grain", friction=particles.friction, restitution=particles.restitution)
    scene.contact_law("grain", "base", friction=config.base.friction, restitution=config.base.restitution)
    return scene


def chute_simulation(config, solver=None):
    """A :class:`Simulation` of the chute scene with the config's numerics.

    Parameters
    ----------
    config : granular_slip.config.RunConfig
    solver : SolverSettings, optional
        Overrides the config's [solver] tolerance, cap, criterion, Anderson extrapolation and threads;
        the alert distance, the runaway guard, the contact configuration, the face gap and the wall's contact points are the config's
        (``solver.alert_scaled``, ``solver.max_displacement``, ``solver.contact_configuration``,
        ``solver.face_gap``, ``solver.wall_contact_points``).
    """
    if solver is None:
        numerics = config.solver
        solver = SolverSettings(tolerance=numerics.tolerance, max_iterations=numerics.max_iterations,
                                criterion=numerics.criterion, anderson_memory=numerics.anderson_memory or 0,
                                anderson_period=numerics.anderson_period or 1, threads=numerics.threads or 1)
    scene = chute_scene(config)
    options = {}
    if config.solver.alert_scaled is not None:
        options["alert_distance"] = config.solver.alert_scaled * float(np.min(scene.compiled().diameters))
    if config.solver.max_displacement is not None:
        options["max_displacement"] = config.solver.max_displacement
    if config.solver.contact_configuration is not None:
        options["contact_configuration"] = config.solver.contact_configuration
    if config.solver.face_gap is not None:
        options["face_gap"] = config.solver.face_gap
    if config.solver.wall_contact_points is not None:
        options["wall_contact_points"] = config.solver.wall_contact_points
    return Simulation(scene, dt=config.dt(), theta=config.solver.theta, solver=solver, **options)


def tilted_gravity(angle_deg, gravity):
    """Gravity (g sin theta, -g cos theta) [m/s^2] of a chute inclined by angle_deg."""
    theta = math.radians(angle_deg)
    return (gravity * math.sin(theta), -gravity * math.cos(theta))


def at_rest(sim):
    """Whether the kinetic energy per grain is below REST_ENERGY m g d."""
    g = float(np.linalg.norm(sim.gravity))
    scale = float(np.mean(sim.masses * sim.scene.diameters)) * g * sim.n_bodies
    return sim.kinetic_energy() < REST_ENERGY * scale


def bed_height(positions, masses, density, periodic_length):
    """Thickness of the equivalent uniform bed H = (solid area) / (L phi_bulk) [m].

    phi_bulk is the solid fraction of the lower two thirds of the bed, measured
    from centre positions: the grains whose centres lie below (2/3) y_top carry
    that share of the area. This counts no free-surface roughness as thickness.

    Parameters
    ----------
    positions : ndarray of shape (n_bodies, 2)
        Centres [m], base at y = 0.
    masses : ndarray of shape (n_bodies,)
        [kg/m]
    density : float
        [kg/m^3]
    periodic_length : float
        [m]
    """
    areas = masses / density
    y_top = float(np.max(positions[:, 1]))
    lower = positions[:, 1] < (2.0 / 3.0) * y_top
    phi_bulk = areas[lower].sum() / (periodic_length * (2.0 / 3.0) * y_top)
    return float(areas.sum() / (periodic_length * phi_bulk))
