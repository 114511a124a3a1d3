"""One instant of a simulation, as plain arrays: the exchange format between the
engine, the samplers, the run files and the VTK export.

Conventions (2D, unit depth: masses are per metre of depth, stresses in Pa):

* Body ``b`` has its centre of mass at ``positions[b]`` and world vertices
  ``positions[b] + R(angles[b]) @ local_vertices[k]`` for
  ``k in range(vertex_offsets[b], vertex_offsets[b + 1])``, counter-clockwise.
* Contact ``k`` joins ``bodies[k, 0]`` and ``bodies[k, 1]``. A wall contact has
  ``bodies[k, 0] == -1 - wall_index``. ``normals[k]`` points from body 0 to body 1;
  the tangent is ``(-n_y, n_x)``. ``impulses[k] = (r_n, r_t)``: body 1 receives
  ``r_n n + r_t t`` over the step, body 0 the opposite. Forces are ``impulses / dt``.
* ``arms[k, s]`` is the vector from the centre of body ``bodies[k, s]`` (its
  periodic image nearest the contact) to the contact point; zero for a wall side.
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, kw_only=True)
class Frame:
    """State of every body and contact at time ``time``.

    Attributes
    ----------
    time : float
        Simulated time [s].
    dt : float
        Time step that produced ``impulses`` [s].
    positions : ndarray of shape (n_bodies, 2)
        Centres of mass [m].
    angles : ndarray of shape (n_bodies,)
        Orientations [rad].
    velocities : ndarray of shape (n_bodies, 2)
        Velocities of the centres of mass [m/s].
    omegas : ndarray of shape (n_bodies,)
        Angular velocities [rad/s], counter-clockwise positive.
    masses : ndarray of shape (n_bodies,)
        Masses per unit depth [kg/m].
    inertias : ndarray of shape (n_bodies,)
        Moments of inertia about the centre of mass per unit depth [kg m].
    diameters : ndarray of shape (n_bodies,)
        Area-equivalent diameters sqrt(4 A / pi) [m].
    vertex_offsets : ndarray of shape (n_bodies + 1,), int64
        Body ``b`` owns ``local_vertices[vertex_offsets[b]:vertex_offsets[b + 1]]``.
    local_vertices : ndarray of shape (n_vertices, 2)
        Vertices in the body frame, centroid at the origin [m].
    wall_points, wall_normals : ndarray of shape (n_walls, 2)
        A point of each wall line [m] and its unit normal, pointing into the grains.
    periodic_length : float or None
        Period along x [m], or None.
    contact_bodies : ndarray of shape (n_contacts, 2), int64
    contact_points : ndarray of shape (n_contacts, 2)
        [m]
    contact_normals : ndarray of shape (n_contacts, 2)
    contact_impulses : ndarray of shape (n_contacts, 2)
        (normal, tangential) impulses over ``dt`` [N s/m].
    contact_arms : ndarray of shape (n_contacts, 2, 2)
        Centre-to-point vectors of both sides [m].
    """

    time: float
    dt: float
    positions: np.ndarray
    angles: np.ndarray
    velocities: np.ndarray
    omegas: np.ndarray
    masses: np.ndarray
    inertias: np.ndarray
    diameters: np.ndarray
    vertex_offsets: np.ndarray
    local_vertices: np.ndarray
    wall_points: np.ndarray
    wall_normals: np.ndarray
    periodic_length: float | None
    contact_bodies: np.ndarray
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_impulses: np.ndarray
    contact_arms: np.ndarray

    @property
    def n_bodies(self):
        return self.positions.shape[0]

    @property
    def n_contacts(self):
        return self.contact_bodies.shape[0]

    def world_vertices(self):
        """World coordinates of every vertex.

        Returns
        -------
        ndarray of shape (n_vertices, 2)
            [m], in the order of ``local_vertices``.
        """
        owner = np.repeat(np.arange(self.n_bodies), np.diff(self.vertex_offsets))
        cos, sin = np.cos(self.angles[owner]), np.sin(self.angles[owner])
        local = self.local_vertices
        return self.positions[owner] + np.column_stack(
            (cos * local[:, 0] - sin * local[:, 1], sin * local[:, 0] + cos * local[:, 1])
        )
