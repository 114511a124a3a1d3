"""Contact detection of a scene: cell-grid broad phase, then polygon-polygon and
polygon-wall narrow phases. Only what the scene declares runs: no wall pass
without walls, no periodic images without a period."""
from dataclasses import dataclass

import numpy as np

from granular_slip.contact import _broad, _narrow
from granular_slip.contact.relative_motion import relative_motion
from granular_slip.validation import check_choice

MAX_VERTICES = 64
#: The gap of a clipped face-to-face point: the clipped point's, or its incident vertex's (LMGC90).
FACE_GAPS = ("clipped", "vertex")
#: The points of a polygon at a wall line: every vertex within the alert, midway to the line, or
#: the two lowest vertices on the wall's side of the centre, at the vertex (LMGC90's polygon-line).
WALL_POINTS = ("all", "two-lowest")
#: Two contact points of a pair closer than this fraction of the largest bounding
#: radius are merged into one (their Delassus block would be nearly singular).
MERGE_DISTANCE = 1e-3


@dataclass
class Contacts:
    """Contact points found at one configuration (views into detector buffers).

    Attributes
    ----------
    bodies : ndarray of shape (n_contacts, 2), int64
        Body indices; a wall side is ``-1 - wall_index``.
    keys : ndarray of shape (n_contacts,), int64
        Identity of the point (bodies, face, slot) used to warm-start impulses.
    points, normals : ndarray of shape (n_contacts, 2)
        Contact points [m] and unit normals from body 0 to body 1.
    gaps : ndarray of shape (n_contacts,)
        Signed gaps [m], negative when overlapping.
    arms : ndarray of shape (n_contacts, 2, 2)
        Vectors from each body's centre to the point [m].
    """

    bodies: np.ndarray
    keys: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    gaps: np.ndarray
    arms: np.ndarray

    @property
    def n_contacts(self):
        return self.keys.shape[0]

    def take(self, order):
        """The contacts rearranged (copies): row k of the result is row order[k]."""
        return Contacts(self.bodies[order], self.keys[order], self.points[order], self.normals[order],
                        self.gaps[order], self.arms[order])


def edge_normals(local_vertices, offsets):
    """Outward unit normal of every edge k -> k+1 of every polygon.

    Returns ndarray of shape (n_vertices, 2).
    """
    nxt = np.arange(local_vertices.shape[0]) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    edges = local_vertices[nxt] - local_vertices
    normals = np.column_stack((edges[:, 1], -edges[:, 0]))
    return np.ascontiguousarray(normals / np.linalg.norm(normals, axis=1)[:, None])


class ContactDetector:
    """Finds the contact points of a fixed set of polygons and walls.

    Parameters
    ----------
    local_vertices : ndarray of shape (n_vertices, 2)
        Body-frame vertices, counter-clockwise, centroid at the origin [m].
    offsets : ndarray of shape (n_bodies + 1,), int64
    wall_points, wall_normals : ndarray of shape (n_walls, 2)
        Wall lines [m] and unit normals into the grains.
    periodic_length : float or None
        Period along x [m].
    face_gap : {"clipped", "vertex"}
        The gap of a face-to-face point where the incident edge is clipped to the
        reference face: the clipped point's, or its incident vertex's (LMGC90's
        shadow overlap; see ``_narrow.polygon_contacts``).
    wall_contact_points : {"all", "two-lowest"}
        The points of a polygon at a wall (`WALL_POINTS`): one per vertex within the alert,
        midway between the vertex and the line; or, as LMGC90's polygon-line contact, the two
        lowest vertices within the alert among those on the wall's side of the body's centre,
        each point at its vertex (see ``_narrow.wall_contacts``).
    """

    def __init__(self, local_vertices, offsets, wall_points, wall_normals, periodic_length, face_gap="clipped",
                 wall_contact_points="all"):
        check_choice("face_gap", face_gap, FACE_GAPS)
        check_choice("wall_contact_points", wall_contact_points, WALL_POINTS)
        self.face_gap = face_gap
        self.wall_contact_points = wall_contact_points
        self._two_lowest = wall_contact_points == "two-lowest"
        self.local_vertices = np.ascontiguousarray(local_vertices, dtype=np.float64)
        self.offsets = np.ascontiguousarray(offsets, dtype=np.int64)
        if np.max(np.diff(self.offsets)) > MAX_VERTICES:
            raise ValueError(f"polygons may have at most {MAX_VERTICES} vertices")
        self.local_normals = edge_normals(self.local_vertices, self.offsets)
        owner = np.repeat(np.arange(self.n_bodies), np.diff(self.offsets))
        self.radii = np.zeros(self.n_bodies)
        np.maximum.at(self.radii, owner, np.linalg.norm(self.local_vertices, axis=1))
        self._largest_radius = float(np.max(self.radii)) if self.n_bodies else 0.0
        self.wall_points = np.ascontiguousarray(wall_points, dtype=np.float64).reshape(-1, 2)
        self.wall_normals = np.ascontiguousarray(wall_normals, dtype=np.float64).reshape(-1, 2)
        self.periodic_length = periodic_length
        self.world_vertices = np.empty_like(self.local_vertices)
        self.world_normals = np.empty_like(self.local_vertices)
        self._cell_of = np.empty(self.n_bodies, dtype=np.int64)
        self._sorted = np.empty(self.n_bodies, dtype=np.int64)
        self._cell_start = np.empty(1, dtype=np.int64)
        self._allocate_pairs(4 * self.n_bodies + 16)
        self._vertex_counts = np.diff(self.offsets)
        self._allocate_contacts(4 * self.n_bodies + 16)

    @property
    def n_bodies(self):
        return self.offsets.shape[0] - 1

    def _wall_rows(self, positions, wall_alerts):
        """Upper bound of the wall contacts: the vertices of the bodies whose
        bounding circle comes within their alert of a wall."""
        rows = 0
        for point, normal, alerts in zip(self.wall_points, self.wall_normals, wall_alerts):
            near = (positions - point) @ normal - self.radii <= alerts
            rows += int(self._vertex_counts[near].sum())
        return rows

    def _allocate_pairs(self, capacity):
        self._pairs = np.empty((capacity, 2), dtype=np.int64)
        self._shifts = np.empty(capacity)
        self._alerts = np.empty(capacity)

    def _allocate_contacts(self, capacity):
        self._bodies = np.empty((capacity, 2), dtype=np.int64)
        self._keys = np.empty(capacity, dtype=np.int64)
        self._points = np.empty((capacity, 2))
        self._normals = np.empty((capacity, 2))
        self._gaps = np.empty(capacity)
        self._arms = np.empty((capacity, 2, 2))

    def cell_size(self, positions, velocities, alert, horizon, motion=None):
        """Edge of the broad-phase cells [m]: the largest centre distance a kept pair can have.

        A pair is kept within r_i + r_j + max(alert, horizon w_ij), and w_ij is at most
        s_i + s_j + shear |y_i - y_j| (:mod:`~granular_slip.contact.relative_motion`),
        so its centre distance D obeys D <= max(2 r + alert, (2 r + 2 horizon s) / (1 - horizon shear))
        with r the largest radius and s the largest relative speed. ``motion`` is the
        :func:`~granular_slip.contact.relative_motion.relative_motion` of ``velocities`` in layers
        2 r high, if the caller has it (computed here otherwise).
        """
        reach = 2.0 * self._largest_radius
        if horizon == 0.0:
            return reach + alert
        if motion is None:
            motion = relative_motion(positions, velocities, self.radii, layer=reach)
        contraction = 1.0 - horizon * motion.shear
        if contraction <= 0.0:
            raise FloatingPointError(
                f"the flow shears at {motion.shear:.6g} 1/s: over the alert horizon of {horizon:.6g} s its "
                "layers slide past each other by more than their distance")
        return max(reach + alert, (reach + 2.0 * horizon * float(np.max(motion.speeds))) / contraction)

    def detect(self, positions, angles, alert, velocities=None, horizon=0.0, motion=None):
        """Contacts of the configuration (positions, angles).

        Parameters
        ----------
        positions : ndarray of shape (n_bodies, 2), C-contiguous float64
            Centres [m]; x in [0, periodic_length) when periodic.
        angles : ndarray of shape (n_bodies,)
            Orientations [rad].
        alert : float
            Points with gap <= alert are kept [m].
        velocities : ndarray of shape (n_bodies, 3), optional
            (v_x, v_y, omega) [m/s, m/s, rad/s]; with ``horizon`` they widen the alert
            of each pair to horizon times the fastest it can close,
            |v_i - v_j| + |omega_i| r_i + |omega_j| r_j, and of each body at a wall
            to horizon (|v . n| + |omega| r). Only relative motion counts: a bed moving
            as a whole finds the contacts of a bed at rest.
        horizon : float
            [s] >= 0; 0 keeps the fixed ``alert``.
        motion : RelativeMotion, optional
            The relative motion of ``velocities`` in layers two largest radii high, when the
            caller has computed it already (the simulation's guard does): see `cell_size`.

        Returns
        -------
        Contacts
        """
        if velocities is None:
            velocities = np.zeros((self.n_bodies, 3))
        velocities = np.ascontiguousarray(velocities, dtype=np.float64)
        _narrow.transform(self.local_vertices, self.local_normals, self.offsets,
                          positions, angles, self.world_vertices, self.world_normals)
        n_pairs = self._candidate_pairs(positions, velocities, alert, horizon, motion)
        spin = np.abs(velocities[:, 2]) * self.radii
        wall_alerts = np.ascontiguousarray(
            np.maximum(alert, horizon * (np.abs(velocities[:, :2] @ self.wall_normals.T).T + spin)))
        # the kernels write without bounds checks: room for the worst case
        needed = 2 * n_pairs + self._wall_rows(positions, wall_alerts)
        if needed > self._keys.shape[0]:
            self._allocate_contacts(needed + needed // 4)
        buffers = (self._bodies, self._keys, self._points, self._normals, self._gaps, self._arms)
        count = 0
        if n_pairs:
            scale = self._largest_radius
            count = _narrow.polygon_contacts(
                self.world_vertices, self.world_normals, self.offsets, positions,
                self._pairs, self._shifts, n_pairs, self._alerts, 1e-9 * scale, MERGE_DISTANCE * scale,
                self.face_gap == "vertex", *buffers)
        if self.wall_points.shape[0]:
            count = _narrow.wall_contacts(
                self.world_vertices, self.offsets, positions, self.radii,
                self.wall_points, self.wall_normals, wall_alerts, self._two_lowest,
                count, *buffers)
        return Contacts(*(b[:count] for b in buffers))

    def _candidate_pairs(self, positions, velocities, alert, horizon, motion):
        if self.n_bodies < 2:
            return 0
        cell = self.cell_size(positions, velocities, alert, horizon, motion)
        period = self.periodic_length or 0.0
        if period and period < cell:
            raise FloatingPointError(
                f"the relative motion widens the broad-phase cell to {cell:.6g} m, past the periodic length "
                f"{period:.6g} m: a grain could meet more than one image of another")
        n_cells = _broad.grid_cells(positions, cell, period)
        if n_cells > 64 * self.n_bodies + 1024:
            raise FloatingPointError(
                f"the bodies spread over {n_cells} broad-phase cells: a body has escaped the packing")
        if self._cell_start.shape[0] < n_cells + 1:
            self._cell_start = np.empty(2 * n_cells + 1, dtype=np.int64)
        while True:
            n_pairs = _broad.cell_pairs(positions, self.radii, velocities, cell, alert, horizon, period,
                                        self._cell_of, self._cell_start, self._sorted,
                                        self._pairs, self._shifts, self._alerts)
            if n_pairs <= self._pairs.shape[0]:
                return n_pairs
            self._allocate_pairs(2 * n_pairs)
