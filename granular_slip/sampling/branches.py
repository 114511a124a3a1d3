"""Contact forces and the branch segments that carry them into slabs.

The contact part of the stress in a slab of area ``A`` is
``sigma_ij = (1/A) sum_k f_i l_j * (fraction of branch k inside the slab)``
with ``f`` the force on body 1 and ``l`` the branch vector from the centre of
body 0 to the centre of body 1; ``f . l > 0`` for a compressive contact, so
compression is positive.

Contacts between grains. The branch runs between the centres of the two
periodic images nearest the contact, ``point - arms[k, 0]`` and
``point - arms[k, 1]``, so ``l = arms[k, 0] - arms[k, 1]`` never wraps.

Wall contacts: mirror particles (Zhu & Yu 2002). The force between a grain of
centre ``c`` and a wall is taken as a pair force between the grain and its
mirror image ``c'`` across the wall line: ``l = c - c' = 2 h n_w`` with ``h``
the distance of ``c`` to the wall and ``n_w`` the wall normal. The half of the
branch beyond the wall belongs to the mirror domain and is dropped, so only
the segment from the foot of ``c`` on the wall to ``c`` is deposited, carrying
``f l_j / 2 = f (h n_w)_j`` spread along its length.

Why this leaves no spurious jump at the base. A branch that fully crosses a
slab of width ``w`` deposits ``f_i l_j w / (|l_y| A)``, so the slab average of
``sigma_iy`` is the total force transmitted across the horizontal lines of
the slab per unit length, ``(1/L) sum f_i sign(l_y)`` over the branches
crossing them. Between the base and the centres of the grains touching it, the
only branches crossing are the inner halves of the mirror branches, so there
``sigma_iy = (1/L) sum f_i`` over the base contacts: exactly the wall traction,
which in equilibrium is the force that the grain-grain branches transmit
across the lines just above. Dropping the wall contacts would make
``sigma_yy`` fall to its kinetic part under the first layer, and a branch
along the contact arm would add a spurious ``sigma_yx = f_y l_x``; the mirror
branch is normal to the wall and gives neither.
"""
import numpy as np


def contact_forces(frame):
    """Force on body 1 of every contact.

    Parameters
    ----------
    frame : Frame

    Returns
    -------
    ndarray of shape (n_contacts, 2)
        ``(r_n n + r_t t) / dt`` with ``t = (-n_y, n_x)`` [N/m].
    """
    normals = frame.contact_normals
    tangents = np.column_stack((-normals[:, 1], normals[:, 0]))
    impulses = frame.contact_impulses
    return (impulses[:, :1] * normals + impulses[:, 1:] * tangents) / frame.dt


def contact_branches(frame):
    """Deposited branch segment and stress tensor of every contact.

    Parameters
    ----------
    frame : Frame

    Returns
    -------
    y_from, y_to : ndarray of shape (n_contacts,)
        Heights of the end points of the deposited segment [m]: the whole
        branch between grains, the part on the grains' side of the wall for a
        wall contact.
    tensors : ndarray of shape (n_contacts, 2, 2)
        ``f_i l_j`` times the share of the branch that is deposited (1 between
        grains, 1/2 at a wall) [N m/m]. It is spread over the segment in
        proportion to length.

    Raises
    ------
    ValueError
        If a wall is recorded as body 1 or a wall index is out of range.
    """
    bodies = frame.contact_bodies
    if np.any(bodies[:, 1] < 0):
        raise ValueError("contact_bodies[:, 1] must be grains (>= 0); walls are body 0")
    wall = bodies[:, 0] < 0
    wall_index = -1 - bodies[wall, 0]
    if np.any(wall_index >= frame.wall_points.shape[0]):
        raise ValueError("a wall contact refers to a wall index beyond wall_points")
    points, arms = frame.contact_points, frame.contact_arms
    start = points - arms[:, 0]
    end = points - arms[:, 1]
    branches = arms[:, 0] - arms[:, 1]
    # Wall side: the foot of the centre on the wall line, and half the mirror branch.
    wall_normals = frame.wall_normals[wall_index]
    heights = np.einsum("ij,ij->i", end[wall] - frame.wall_points[wall_index], wall_normals)
    start[wall] = end[wall] - heights[:, None] * wall_normals
    branches[wall] = heights[:, None] * wall_normals
    tensors = contact_forces(frame)[:, :, None] * branches[:, None, :]
    return start[:, 1], end[:, 1], tensors
