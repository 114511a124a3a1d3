"""Moreau-Jean time stepping of a scene.

One step from t_i to t_i + dt:

1. detect contacts at the configuration q_i, or at the predicted configuration
   q_i + (1 - theta) dt v_i (``contact_configuration``) (gap <= alert distance,
   widened to twice the distance each pair can close in a step at its relative
   velocity, and to twice the step of the fastest grain relative to the flow);
2. free velocities v_free = v_i + dt g;
3. impulses r by nonlinear Gauss-Seidel on the exact Signorini-Coulomb law,
   warm-started from the previous step (see ``solver/_nlgs.pyx``);
4. v_{i+1} = v_free + M^-1 H r, q_{i+1} = q_i + dt ((1 - theta) v_i + theta v_{i+1}).
"""
import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from granular_slip.contact import ContactDetector
from granular_slip.contact.relative_motion import relative_motion
from granular_slip.frame import Frame
from granular_slip.solver import GaussSeidel, SolverSettings
from granular_slip.validation import check_choice, check_range, check_vector


#: Documented range of the dimensionless time step dt sqrt(|g| / d), d the mean
#: area-equivalent diameter (the d_p of the configurations): above
#: it a grain falls more than ~1e-3 d per step under gravity alone and impacts
#: sink by up to (1 - theta) dt |u_n| (measured in the extremes suite); below it
#: the cost grows with no gain in accuracy.
SCALED_DT_RANGE = (1e-4, 0.05)


class SimulationError(RuntimeError):
    """The state became invalid (NaN, runaway velocity): names the step and bodies."""


class RunawayVelocity(SimulationError):
    """A body would move more than the allowed fraction of d_min in one step relative to the flow
    around it: the motion outran the time step (the state is finite)."""


#: Where the contacts of a step are detected: at its start, with the gaps advanced
#: linearly by (1 - theta) dt u_n; or at the predicted configuration
#: q_i + (1 - theta) dt v_i, where points, normals, arms and gaps are measured
#: (LMGC90's choice).
CONTACT_CONFIGURATIONS = ("start", "predicted")

#: The alert of a pair covers this many steps of closing at its current relative
#: speed: twice the step, for the change of velocity within it.
ALERT_HORIZON_STEPS = 2.0


@dataclass
class StepStatistics:
    """Per-step solver statistics of a run, one entry per step (NumPy arrays)."""

    iterations: np.ndarray
    first_norm: np.ndarray
    second_norm: np.ndarray
    converged: np.ndarray
    n_contacts: np.ndarray
    updates: np.ndarray

    @property
    def n_steps(self):
        return self.iterations.shape[0]

    @property
    def n_unconverged(self):
        """Steps that reached the iteration cap."""
        return int(np.count_nonzero(~self.converged))


class Simulation:
    """Integrates a :class:`~granular_slip.scene.Scene` in time.

    Parameters
    ----------
    scene : Scene
    dt : float
        Time step [s] > 0.
    theta : float
        Moreau-Jean parameter in [0.5, 1].
    solver : SolverSettings, optional
        Gauss-Seidel settings (tolerance, iteration cap, criterion, sweep order).
    alert_distance : float, optional
        Contacts with a gap below it are handed to the solver [m]; default 2 % of
        the smallest diameter. Each step a pair's alert is raised to at least
        2 dt times the fastest it can close, |v_i - v_j| + |omega_i| r_i +
        |omega_j| r_j, and every alert to 2 dt times the largest speed of a grain
        relative to the flow (a pair at rest may be struck by it within the step),
        so no contact the solver needs is left out (``bench/relative_alert.py``
        audits it); only relative motion counts, so a fast surface moving as a
        whole costs nothing extra.
    max_displacement : float
        The run stops (runaway velocity) when, in one step, a body's fastest
        vertex moves more than this fraction of the smallest diameter relative
        to the layer-averaged flow around it, or that flow shears layers one
        largest diameter apart past each other by more
        (:mod:`~granular_slip.contact.relative_motion`); in (0, 1], default 0.5.
        The alert follows the relative motion, so fast grains' contacts are
        still found: the guard stops an instability, which grows without bound
        and crosses 0.5 as surely as a smaller bound. At 0.25 one saltating
        surface grain (2.25 m/s at d = 1 mm, dt sqrt(g/d) = 0.01) stopped chute
        flows whose mean velocity had levelled off; measured against the
        absolute velocity, 0.5 stopped a steadily accelerating 80 d deep bed
        whose surface moved as a whole at 4.1 m/s.
    contact_configuration : {"start", "predicted"}
        Where contacts are detected (`CONTACT_CONFIGURATIONS`): at the step's start, with
        each gap advanced by (1 - theta) dt u_n (the default), or at q_i + (1 - theta) dt v_i,
        LMGC90's configuration, where rotations move the points and normals as well. The
        two agree exactly for bodies that do not rotate.
    face_gap : {"clipped", "vertex"}
        The gap of a face-to-face contact point where the incident edge reaches past the
        reference face and is clipped to it (`granular_slip.contact.detection.FACE_GAPS`): the
        clipped point's (the default), or that of the incident vertex it was clipped from,
        LMGC90's shadow overlap, which keeps fewer second points within the alert distance.
    wall_contact_points : {"all", "two-lowest"}
        The points of a grain at a wall (`granular_slip.contact.detection.WALL_POINTS`): every
        vertex within the alert distance (the default), or the two lowest of the vertices on the
        wall's side of the grain's centre, LMGC90's polygon-line contact.

    Attributes
    ----------
    positions : ndarray of shape (n_bodies, 2)
        Centres of mass [m].
    angles : ndarray of shape (n_bodies,) [rad]
    velocities : ndarray of shape (n_bodies, 2) [m/s]
    omegas : ndarray of shape (n_bodies,) [rad/s]
    time : float
        Simulated time [s].
    step_count : int
    flow_layer : float
        Height of the layers whose mean velocity is the flow the runaway guard measures
        against: the largest bounding diameter [m].
    timings : dict
        Cumulative wall seconds spent in 'detection' (with the relative-motion field of the
        step's initial state, which the alert and the broad-phase cells are computed from)
        and 'solver'.
    """

    def __init__(self, scene, *, dt, theta=0.5, solver=None, alert_distance=None, max_displacement=0.5,
                 contact_configuration="start", face_gap="clipped", wall_contact_points="all"):
        self.dt = check_range("dt", dt, low=0.0, low_open=True)
        self.theta = check_range("theta", theta, low=0.5, high=1.0)
        self.contact_configuration = check_choice("contact_configuration", contact_configuration,
                                                  CONTACT_CONFIGURATIONS)
        self.settings = solver if solver is not None else SolverSettings()
        self.max_displacement = check_range("max_displacement", max_displacement, low=0.0, high=1.0,
                                            low_open=True)
        compiled = scene.compiled()
        self.scene = compiled
        if alert_distance is None:
            alert_distance = 0.02 * float(np.min(compiled.diameters))
        self.alert_distance = check_range("alert_distance", alert_distance, low=0.0, low_open=True)
        self.n_bodies = compiled.masses.shape[0]
        g = float(np.linalg.norm(compiled.gravity))
        if g > 0:
            scaled = scaled_time_step(self.dt, compiled.gravity, float(np.mean(compiled.diameters)))
            low, high = SCALED_DT_RANGE
            # a relative margin of 1e-9: a step computed exactly at a bound is inside
            if not low * (1 - 1e-9) <= scaled <= high * (1 + 1e-9):
                warnings.warn(f"dt sqrt(g/d) = {scaled:.3g} is outside the documented range [{low}, {high}]: "
                              + ("impacts and missed contacts grow" if scaled > high else "the cost grows for no accuracy"),
                              stacklevel=2)
        self.detector = ContactDetector(compiled.local_vertices, compiled.vertex_offsets,
                                        compiled.wall_points, compiled.wall_normals,
                                        compiled.periodic_length, face_gap, wall_contact_points)
        self.flow_layer = 2.0 * float(np.max(self.detector.radii))
        reach = self.detector.cell_size(None, None, self.alert_distance, 0.0)
        if compiled.periodic_length is not None and self.n_bodies > 1 and compiled.periodic_length < reach:
            raise ValueError(f"periodic_length = {compiled.periodic_length:.6g} m must be >= {reach:.6g} m "
                             "(two largest bounding radii plus the alert distance): a grain would meet its own image")
        self.solver = GaussSeidel(self.settings, compiled.gravity)
        n = self.n_bodies
        # the extra last row is the static body every wall contact refers to
        self._state = np.zeros((n + 1, 3))
        self._state[:n, :2] = compiled.velocities
        self._state[:n, 2] = compiled.omegas
        self._inverse_mass = np.zeros((n + 1, 2))
        self._inverse_mass[:n, 0] = 1.0 / compiled.masses
        self._inverse_mass[:n, 1] = 1.0 / compiled.inertias
        self._gravity_step = np.zeros((n + 1, 3))
        self._gravity_step[:n, :2] = compiled.gravity * self.dt
        # material of a contact side: body b at [b], wall w (side -1 - w) at [-1 - w]
        self._side_materials = np.concatenate((compiled.body_materials, compiled.wall_materials[::-1]))
        self.positions = np.ascontiguousarray(compiled.positions.copy())
        self.angles = np.ascontiguousarray(compiled.angles.copy())
        self.time = 0.0
        self.step_count = 0
        self.timings = {"detection": 0.0, "solver": 0.0}
        self._contacts = None
        self._stats = []

    # ------------------------------------------------------------------ state
    @property
    def velocities(self):
        return self._state[: self.n_bodies, :2]

    @property
    def omegas(self):
        return self._state[: self.n_bodies, 2]

    @property
    def masses(self):
        return self.scene.masses

    @property
    def contacts(self):
        """Contacts of the last step (:class:`~granular_slip.contact.Contacts`) or None."""
        return self._contacts

    @property
    def impulses(self):
        """(normal, tangential) impulses of the last step's contacts, (n_contacts, 2) [N s/m]."""
        return self.solver.impulses

    def kinetic_energy(self):
        """Translational plus rotational kinetic energy [J/m]."""
        v = self._state[: self.n_bodies]
        return 0.5 * float(np.sum(self.scene.masses * (v[:, 0] ** 2 + v[:, 1] ** 2))
                           + np.sum(self.scene.inertias * v[:, 2] ** 2))

    def momentum(self):
        """Total linear momentum (p_x, p_y) [kg m/s per m]."""
        return self.scene.masses @ self.velocities

    @property
    def statistics(self):
        """Per-step solver statistics since the start (:class:`StepStatistics`)."""
        stats = np.array(self._stats, dtype=np.float64).reshape(-1, 6)
        return StepStatistics(
            iterations=stats[:, 0].astype(np.int64),
            first_norm=stats[:, 1],
            second_norm=stats[:, 2],
            converged=stats[:, 3].astype(bool),
            n_contacts=stats[:, 4].astype(np.int64),
            updates=stats[:, 5].astype(np.int64),
        )

    @property
    def gravity(self):
        """Acceleration of gravity (g_x, g_y) [m/s^2]."""
        return self._gravity_step[0, :2] / self.dt

    def set_gravity(self, gravity):
        """Change the gravity vector [m/s^2], e.g. to tilt a deposited bed."""
        g = check_vector("gravity", gravity)
        self._gravity_step[: self.n_bodies, :2] = g * self.dt
        self.solver.set_gravity(g)

    # --------------------------------------------------------------- stepping
    def run(self, n_steps, *, callback=None):
        """Advance ``n_steps`` steps; ``callback(self)`` after each one if given.

        Returns
        -------
        StepStatistics
            Statistics of these steps only.
        """
        start = len(self._stats)
        for _ in range(int(n_steps)):
            self.step()
            if callback is not None:
                callback(self)
        stats = self.statistics
        return StepStatistics(*(getattr(stats, f)[start:] for f in StepStatistics.__dataclass_fields__))

    def step(self):
        """Advance one time step; returns the solver's SolveReport."""
        n = self.n_bodies
        begin = self._state.copy()
        tic = time.perf_counter()
        motion = self._check_state(begin[:n], self.step_count + 1)
        # a pair at rest may be struck within the step by the fastest grain: no alert below
        # the horizon times the largest relative speed
        horizon = ALERT_HORIZON_STEPS * self.dt
        alert = max(self.alert_distance, horizon * float(np.max(motion.speeds)))
        positions, angles, gap_theta = self._contact_configuration(begin[:n])
        try:
            contacts = self.detector.detect(positions, angles, alert, velocities=begin[:n], horizon=horizon,
                                            motion=motion)
        except FloatingPointError as exc:
            self._stop(RunawayVelocity, "runaway velocity", self.step_count + 1, f": {exc}")
        toc = time.perf_counter()
        contacts, segments = self.solver.in_sweep_order(contacts, positions, self.scene.periodic_length)
        materials0 = self._side_materials[contacts.bodies[:, 0]]
        materials1 = self.scene.body_materials[contacts.bodies[:, 1]]
        friction = np.ascontiguousarray(self.scene.friction[materials0, materials1])
        restitution = np.ascontiguousarray(self.scene.restitution[materials0, materials1])
        self._state += self._gravity_step
        report = self.solver.solve(contacts, friction, restitution, begin, self._state,
                                   self._inverse_mass, self.dt, gap_theta, segments)
        self.timings["detection"] += toc - tic
        self.timings["solver"] += time.perf_counter() - toc
        mean = (1.0 - self.theta) * begin[:n] + self.theta * self._state[:n]
        self.positions += self.dt * mean[:, :2]
        self.angles += self.dt * mean[:, 2]
        if self.scene.periodic_length is not None:
            self.positions[:, 0] %= self.scene.periodic_length
        self.step_count += 1
        self.time = self.step_count * self.dt
        self._contacts = contacts
        self._stats.append((report.iterations, report.norms[0], report.norms[1], report.converged,
                            contacts.n_contacts, report.updates))
        self._check_state(mean, self.step_count)
        return report

    def _contact_configuration(self, velocities):
        """Positions and angles to detect the step's contacts at, and the theta that advances
        their gaps by (1 - theta) dt u_n (1: the gaps are those of the predicted configuration)."""
        if self.contact_configuration == "start":
            return self.positions, self.angles, self.theta
        lead = (1.0 - self.theta) * self.dt
        positions = self.positions + lead * velocities[:, :2]
        if self.scene.periodic_length is not None:
            positions[:, 0] %= self.scene.periodic_length
        return positions, self.angles + lead * velocities[:, 2], 1.0

    def _check_state(self, velocities, step):
        """Stop on NaN, or on a step that moves a body more than max_displacement d_min relative to
        the flow around it, or shears the flow by as much across one grain; returns the
        :class:`~granular_slip.contact.relative_motion.RelativeMotion` of ``velocities``."""
        limit = self.max_displacement * float(np.min(self.scene.diameters))
        if not np.isfinite(velocities).all():
            bad = ~np.all(np.isfinite(velocities), axis=1)
            self._stop(SimulationError, "non-finite state", step, f" for bodies {_listed(np.flatnonzero(bad))}: became NaN")
        motion = relative_motion(self.positions, velocities, self.detector.radii, layer=self.flow_layer)
        if np.max(motion.speeds) * self.dt > limit:
            bad = self.dt * motion.speeds > limit
            ids = np.flatnonzero(bad)
            self._stop(RunawayVelocity, "runaway velocity", step,
                       f" for bodies {_listed(ids[np.argsort(-motion.speeds[ids], kind='stable')])}: moved more than "
                       f"{self.max_displacement} d_min in one step relative to the flow around them (fastest first)")
        shear_step = self.dt * motion.shear * float(np.max(self.scene.diameters))
        if shear_step > limit:
            self._stop(RunawayVelocity, "runaway velocity", step,
                       f": the layer-averaged flow shears at {motion.shear:.6g} 1/s, sliding layers one largest "
                       f"diameter apart by {shear_step / limit * self.max_displacement:.3g} d_min in one step "
                       f"(limit {self.max_displacement})")
        return motion

    def _stop(self, kind, what, step, detail):
        raise kind(f"{what} at step {step} (t = {step * self.dt:.6g} s){detail}")

    # ------------------------------------------------------------ exchange
    def frame(self):
        """The current state as a :class:`~granular_slip.frame.Frame` (copies).

        Contacts and impulses are those of the step that ended at ``time``.
        """
        s = self.scene
        c = self._contacts
        empty = np.zeros((0, 2))
        return Frame(
            time=self.time, dt=self.dt,
            positions=self.positions.copy(), angles=self.angles.copy(),
            velocities=self.velocities.copy(), omegas=self.omegas.copy(),
            masses=s.masses, inertias=s.inertias, diameters=s.diameters,
            vertex_offsets=s.vertex_offsets, local_vertices=s.local_vertices,
            wall_points=s.wall_points, wall_normals=s.wall_normals,
            periodic_length=s.periodic_length,
            contact_bodies=c.bodies.copy() if c else np.zeros((0, 2), dtype=np.int64),
            contact_points=c.points.copy() if c else empty,
            contact_normals=c.normals.copy() if c else empty,
            contact_impulses=self.impulses.copy() if c else empty,
            contact_arms=c.arms.copy() if c else np.zeros((0, 2, 2)),
        )

    def checkpoint(self):
        """Everything needed to resume bit for bit, as a dict of arrays and scalars."""
        return {
            "positions": self.positions.copy(),
            "angles": self.angles.copy(),
            "state": self._state.copy(),
            "step_count": self.step_count,
            "gravity": self.gravity.copy(),
            "warm_keys": self.solver.keys.copy(),
            "warm_impulses": self.solver.impulses.copy(),
            "statistics": np.array(self._stats, dtype=np.float64).reshape(-1, 6),
            "timings": np.array([self.timings["detection"], self.timings["solver"]]),
        }

    def restore(self, checkpoint):
        """Resume from :meth:`checkpoint` output (same scene and settings)."""
        self.positions = np.ascontiguousarray(checkpoint["positions"], dtype=np.float64).copy()
        self.angles = np.ascontiguousarray(checkpoint["angles"], dtype=np.float64).copy()
        self._state = np.ascontiguousarray(checkpoint["state"], dtype=np.float64).copy()
        self.step_count = int(checkpoint["step_count"])
        self.time = self.step_count * self.dt
        self.set_gravity(checkpoint["gravity"])
        self.solver.restore(checkpoint["warm_keys"], checkpoint["warm_impulses"])
        statistics = np.asarray(checkpoint["statistics"])
        if statistics.ndim != 2 or statistics.shape[1] != 6:
            raise ValueError(f"checkpoint statistics have shape {statistics.shape}, expected (n_steps, 6): "
                             "the checkpoint comes from another version of granular_slip")
        self._stats = [tuple(row) for row in statistics]
        self.timings = dict(zip(("detection", "solver"), map(float, checkpoint["timings"])))


def _listed(ids):
    """The first ten body indices, comma-separated."""
    return ", ".join(map(str, ids[:10])) + (" ..." if ids.size > 10 else "")


def scaled_time_step(dt, gravity, diameter):
    """dt sqrt(g / d): the dimensionless time step."""
    return dt * math.sqrt(np.linalg.norm(gravity) / diameter)
