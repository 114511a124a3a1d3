"""Nonlinear Gauss-Seidel contact solver: Python side of ``_nlgs``.

Holds the packed contact rows, warm-starts impulses from the previous step by
contact identity, orders the sweep and calls the compiled sweeps.
"""
from dataclasses import dataclass

import numpy as np

from granular_slip.solver import _nlgs
from granular_slip.solver.strips import strip_segments
from granular_slip.validation import check_choice, check_integer, check_range

CRITERIA = {"quad": _nlgs.CRITERION_QUAD, "maxm": _nlgs.CRITERION_MAXM, "qm16": _nlgs.CRITERION_QM16}
SWEEP_ORDERS = ("detection", "gravity", "gravity_up")


@dataclass(frozen=True, kw_only=True)
class SolverSettings:
    """How the Gauss-Seidel loop runs and when it stops.

    Parameters
    ----------
    tolerance : float
        Convergence threshold of the dimensionless norms, in (0, 1).
    max_iterations : int
        Sweep cap per step, >= 1. A step that reaches it is counted as not converged.
    criterion : {'quad', 'maxm', 'qm16'}
        LMGC90's quadratic-mean or maximum norms, or its 'QM/16' (the quadratic means
        below the tolerance and the maxima below 16.666 times it; see ``_nlgs.solve``).
    sweep_order : {'detection', 'gravity'}
        Contacts in detection order, sorted from top to bottom along gravity
        (weights travel down a pile within one sweep), or bottom to top.
    symmetric : bool
        Reverse the order every other sweep.
    relaxation : float
        Relaxation weight w in (0, 2): r <- proj_K(w r_local + (1 - w) r_old),
        projected on the Coulomb cone K; 1 is plain Gauss-Seidel, w > 1
        over-relaxation.
    warm_start : bool
        Start each step from the previous step's impulses of the same contacts.
    skip_zero : bool
        Visit contacts whose impulse stays zero less and less often; convergence
        is still judged on a sweep over every contact.
    check_interval : int
        Evaluate the convergence norms every this many sweeps, >= 1.
    anderson_memory : int
        Anderson extrapolation of the impulses between sweeps over this many past
        differences, >= 0; 0 runs plain Gauss-Seidel (see ``_nlgs.Anderson``).
    anderson_period : int
        Sweeps between two extrapolations, >= 1.
    threads : int
        1 or 2. With 2, each sweep visits the contacts inside two strips of the domain
        at once, then those across the strips (``solver.strips``): another Gauss-Seidel
        order than one thread's, the same impulses on any machine. Two threads need two
        free cores: their barriers spin, and beside busy processes a step takes several
        times longer than on one thread (a sleeping wait, ``OMP_WAIT_POLICY=passive``,
        loses the gain on free cores; ``docs/studies/two-threads.md``).
    """

    tolerance: float = 1e-4
    max_iterations: int = 2000
    criterion: str = "quad"
    sweep_order: str = "gravity"
    symmetric: bool = False
    relaxation: float = 1.0
    warm_start: bool = True
    skip_zero: bool = True
    check_interval: int = 10
    anderson_memory: int = 0
    anderson_period: int = 1
    threads: int = 1

    def __post_init__(self):
        check_range("tolerance", self.tolerance, low=0.0, high=1.0, low_open=True, high_open=True)
        check_integer("max_iterations", self.max_iterations, low=1)
        check_choice("criterion", self.criterion, tuple(CRITERIA))
        check_choice("sweep_order", self.sweep_order, SWEEP_ORDERS)
        check_range("relaxation", self.relaxation, low=0.0, high=2.0, low_open=True, high_open=True)
        check_integer("check_interval", self.check_interval, low=1)
        check_integer("anderson_memory", self.anderson_memory, low=0)
        check_integer("anderson_period", self.anderson_period, low=1)
        check_integer("threads", self.threads, low=1, high=2)


@dataclass(frozen=True)
class SolveReport:
    """Outcome of one contact solve: sweeps done, final norms, converged flag,
    contact updates done (visits of a contact by a sweep)."""

    iterations: int
    norms: tuple
    converged: bool
    updates: int


class GaussSeidel:
    """The contact solver of a simulation.

    Parameters
    ----------
    settings : SolverSettings
    gravity : ndarray of shape (2,)
        Used by the 'gravity' sweep order.
    """

    row_width = _nlgs.ROW_WIDTH

    def __init__(self, settings, gravity):
        self.settings = settings
        self.set_gravity(gravity)
        self.rows = np.zeros((0, self.row_width))
        self.pair = np.zeros((0, 2), dtype=np.int64)
        self.keys = np.zeros(0, dtype=np.int64)

    def set_gravity(self, gravity):
        """Direction of gravity, for the 'gravity' sweep order."""
        g = np.asarray(gravity, dtype=np.float64)
        self._up = -g / np.linalg.norm(g) if np.any(g) else np.array([0.0, 1.0])

    @property
    def impulses(self):
        """(normal, tangential) impulses of the current contacts, shape (n_contacts, 2) [N s/m]."""
        return self.rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1]

    def solve(self, contacts, friction, restitution, velocities_begin, velocities, inverse_mass, dt, theta,
              segments=None):
        """Impulses of the step; ``velocities`` (free velocities on entry) ends as v^{i+1}.

        Parameters
        ----------
        contacts : Contacts
        friction, restitution : ndarray of shape (n_contacts,)
        velocities_begin : ndarray of shape (n_bodies + 1, 3)
            (v_x, v_y, omega) at the start of the step, last row the static wall body.
        velocities : ndarray of shape (n_bodies + 1, 3)
            Free velocities v^i + dt M^-1 F on entry; end-of-step velocities on exit.
        inverse_mass : ndarray of shape (n_bodies + 1, 2)
        dt : float
            Time step [s].
        theta : float
            The Signorini condition reads each gap advanced by (1 - theta) dt u_n (the
            Moreau-Jean theta; 1 for gaps measured at the predicted configuration).
        segments : tuple, optional
            Segment bounds and body order of the two-thread sweep (from :meth:`in_sweep_order`).

        Returns
        -------
        SolveReport
        """
        m = contacts.n_contacts
        rows = np.empty((m, self.row_width))
        pair = np.empty((m, 2), dtype=np.int64)
        _nlgs.prepare(contacts.bodies, contacts.normals, contacts.arms, contacts.gaps, friction,
                      restitution, velocities_begin, inverse_mass, dt, theta, rows, pair)
        rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1] = self._warm_start(contacts.keys)
        self.rows, self.pair, self.keys = rows, pair, contacts.keys.copy()
        _nlgs.apply_impulses(rows, pair, velocities, inverse_mass)
        order = np.arange(m, dtype=np.int64)
        if segments is None:
            return iterate(self.settings, rows, pair, velocities, inverse_mass, order)
        bounds, body_order = segments
        # the sweep on bodies renumbered strip by strip, the static body last
        renumbered = np.append(body_order, velocities.shape[0] - 1)
        rank = np.empty_like(renumbered)
        rank[renumbered] = np.arange(renumbered.shape[0])
        local = np.ascontiguousarray(velocities[renumbered])
        report = iterate(self.settings, rows, np.ascontiguousarray(rank[pair]), local,
                         np.ascontiguousarray(inverse_mass[renumbered]), order, bounds)
        velocities[renumbered] = local
        return report

    def _warm_start(self, keys):
        impulses = np.zeros((keys.shape[0], 2))
        if not self.settings.warm_start or self.keys.shape[0] == 0 or keys.shape[0] == 0:
            return impulses
        order = np.argsort(self.keys, kind="stable")
        sorted_keys = self.keys[order]
        where = np.minimum(np.searchsorted(sorted_keys, keys), sorted_keys.shape[0] - 1)
        found = sorted_keys[where] == keys
        impulses[found] = self.impulses[order[where[found]]]
        return impulses

    def in_sweep_order(self, contacts, positions, periodic_length):
        """The contacts rearranged in the order the sweeps visit them (so that
        the sweep reads its rows sequentially).

        Parameters
        ----------
        contacts : Contacts
        positions : ndarray of shape (n_bodies, 2)
            Body centres [m], for the strips of the two-thread sweep.
        periodic_length : float or None
            Period along x [m].

        Returns
        -------
        contacts : Contacts
        segments : tuple or None
            With two threads, the bounds of the sweep's four segments and the order of the
            bodies (``solver.strips``).
        """
        order = None   # the detection order
        if self.settings.sweep_order != "detection":
            height = contacts.points @ self._up
            if self.settings.sweep_order == "gravity":
                height = -height
            order = np.argsort(height, kind="stable")
        if self.settings.threads == 1:
            return (contacts if order is None else contacts.take(order)), None
        if order is None:
            order = np.arange(contacts.n_contacts)
        # the strips' order of the contacts in sweep order, composed into one rearrangement
        strip_order, bounds, body_order = strip_segments(contacts.bodies[order], contacts.points[order], positions,
                                                         periodic_length)
        return contacts.take(order[strip_order]), (bounds, body_order)

    def forget(self):
        """Clear the warm-start memory: the next solve starts from zero impulses."""
        self.restore(np.zeros(0, dtype=np.int64), np.zeros((0, 2)))

    def restore(self, keys, impulses):
        """Set the warm-start memory (from a checkpoint)."""
        self.keys = np.asarray(keys, dtype=np.int64).copy()
        self.rows = np.zeros((self.keys.shape[0], self.row_width))
        self.rows[:, _nlgs.COLUMN_RN:_nlgs.COLUMN_RT + 1] = impulses
        self.pair = np.zeros((self.keys.shape[0], 2), dtype=np.int64)


def iterate(settings, rows, pair, velocities, inverse_mass, order, segments=None):
    """The sweeps of ``settings`` (and their Anderson extrapolation) on prepared contact rows.

    Parameters
    ----------
    settings : SolverSettings
    rows : ndarray of shape (n_contacts, GaussSeidel.row_width)
        Packed rows of ``_nlgs.prepare`` with their starting impulses; the impulses are updated.
    pair : ndarray of shape (n_contacts, 2)
    velocities : ndarray of shape (n_bodies + 1, 3)
        Including the starting impulses; updated with every change of them.
    inverse_mass : ndarray of shape (n_bodies + 1, 2)
    order : ndarray of shape (n_contacts,)
        The order the sweeps visit the rows in.
    segments : ndarray of shape (5,), optional
        Bounds of the four segments of ``order`` swept on ``settings.threads`` threads.

    Returns
    -------
    SolveReport
    """
    anderson = None
    if settings.anderson_memory > 0:
        anderson = _nlgs.Anderson(settings.anderson_memory, rows.shape[0], velocities.shape[0],
                                  settings.anderson_period)
    norms = np.zeros(2)
    iterations, converged, updates = _nlgs.solve(
        rows, pair, velocities, inverse_mass, order, settings.symmetric, settings.tolerance,
        settings.max_iterations, CRITERIA[settings.criterion], settings.relaxation, settings.skip_zero,
        settings.check_interval, norms, anderson, segments, settings.threads if segments is not None else 1)
    return SolveReport(iterations=iterations, norms=tuple(norms), converged=bool(converged), updates=updates)


def local_solve(W, free_velocity, friction):
    """Exact local Signorini-Coulomb solution (compiled), for tests and analysis.

    Parameters
    ----------
    W : ndarray of shape (2, 2)
        Symmetric positive definite local Delassus block [1/kg].
    free_velocity : ndarray of shape (2,)
        (u_n, u_t) without this contact's impulse [m/s].
    friction : float

    Returns
    -------
    ndarray of shape (2,)
        (r_n, r_t) [N s/m].
    """
    return np.array(_nlgs.local_solve(W[0, 0], W[0, 1], W[1, 1], free_velocity[0], free_velocity[1], friction))
