"""Small synthetic frames with known answers, for tests and examples.

Every frame has one wall, the base ``y = 0`` with normal ``+y``, and is
periodic along x. Shapes are given by their vertices around their centroid,
counter-clockwise; masses are ``density`` times the polygon area.
"""
import numpy as np

from granular_slip.frame import Frame
from granular_slip.geometry.polygon import mass_properties_reference


def _area_and_inertia(vertices, density):
    """Area [m^2] and moment of inertia about the centroid [kg m] of a polygon."""
    area, _, polar_moment = mass_properties_reference(vertices)
    return area, density * polar_moment


def random_convex_polygon(rng, n_vertices, diameter):
    """A random convex polygon inscribed in a random ellipse (aspect ratio up to 2).

    Parameters
    ----------
    rng : numpy.random.Generator
    n_vertices : int
        >= 3.
    diameter : float
        Area-equivalent diameter sqrt(4 A / pi) [m].

    Returns
    -------
    ndarray of shape (n_vertices, 2)
        Counter-clockwise vertices around the centroid [m].
    """
    angles = 2.0 * np.pi * (np.arange(n_vertices) + 0.8 * rng.random(n_vertices)) / n_vertices
    aspect, tilt = 1.0 + rng.random(), np.pi * rng.random()
    points = np.column_stack((aspect * np.cos(angles), np.sin(angles)))
    rotation = np.array([[np.cos(tilt), -np.sin(tilt)], [np.sin(tilt), np.cos(tilt)]])
    points = points @ rotation.T
    area, centroid, _ = mass_properties_reference(points)
    return (points - centroid) * (np.sqrt(np.pi / 4.0) * diameter / np.sqrt(area))


def make_frame(
    *,
    shapes,
    positions,
    density,
    periodic_length,
    dt,
    angles=None,
    velocities=None,
    omegas=None,
    contact_bodies=None,
    contact_points=None,
    contact_normals=None,
    contact_impulses=None,
    time=0.0,
):
    """Assemble a :class:`Frame` from shapes, poses, velocities and contacts.

    Parameters
    ----------
    shapes : list of ndarray of shape (k_b, 2)
        Vertices of each body around its centroid, counter-clockwise [m].
    positions : ndarray of shape (n_bodies, 2)
        Centres [m].
    density : float
        [kg/m^3].
    periodic_length : float
        Period along x [m].
    dt : float
        Time step the impulses refer to [s].
    angles, omegas : ndarray of shape (n_bodies,), optional
        Orientations [rad] and angular velocities [rad/s]; zero by default.
    velocities : ndarray of shape (n_bodies, 2), optional
        [m/s]; zero by default.
    contact_bodies : ndarray of shape (n_contacts, 2), optional
        Body pairs; ``-1`` as body 0 is the base.
    contact_points, contact_normals, contact_impulses : ndarray of shape (n_contacts, 2), optional
        Points [m], unit normals from body 0 to body 1, and ``(r_n, r_t)`` [N s/m].
        The arms are computed from the points and the nearest periodic images of the centres.
    time : float
        [s].

    Returns
    -------
    Frame
    """
    positions = np.asarray(positions, dtype=np.float64)
    n_bodies = positions.shape[0]
    properties = np.array([_area_and_inertia(shape, density) for shape in shapes])
    areas, inertias = properties[:, 0], properties[:, 1]
    if contact_bodies is None:
        contact_bodies = np.zeros((0, 2), dtype=np.int64)
        contact_points = contact_normals = contact_impulses = np.zeros((0, 2))
    contact_bodies = np.asarray(contact_bodies, dtype=np.int64)
    contact_points = np.asarray(contact_points, dtype=np.float64)
    arms = np.zeros((contact_bodies.shape[0], 2, 2))
    for side in range(2):
        grain = contact_bodies[:, side] >= 0
        arm = contact_points[grain] - positions[contact_bodies[grain, side]]
        arm[:, 0] -= periodic_length * np.round(arm[:, 0] / periodic_length)
        arms[grain, side] = arm
    return Frame(
        time=time,
        dt=dt,
        positions=positions,
        angles=np.zeros(n_bodies) if angles is None else np.asarray(angles, dtype=np.float64),
        velocities=np.zeros((n_bodies, 2)) if velocities is None else np.asarray(velocities, dtype=np.float64),
        omegas=np.zeros(n_bodies) if omegas is None else np.asarray(omegas, dtype=np.float64),
        masses=density * areas,
        inertias=inertias,
        diameters=np.sqrt(4.0 * areas / np.pi),
        vertex_offsets=np.concatenate(([0], np.cumsum([len(shape) for shape in shapes]))).astype(np.int64),
        local_vertices=np.concatenate(shapes).astype(np.float64),
        wall_points=np.zeros((1, 2)),
        wall_normals=np.array([[0.0, 1.0]]),
        periodic_length=periodic_length,
        contact_bodies=contact_bodies,
        contact_points=contact_points,
        contact_normals=np.asarray(contact_normals, dtype=np.float64),
        contact_impulses=np.asarray(contact_impulses, dtype=np.float64),
        contact_arms=arms,
    )


def square_column(*, n_squares, side, density, gravity, periodic_length, dt, points_per_contact=2):
    """A resting vertical stack of squares on the base, with its exact contact impulses.

    Square ``i`` (from the bottom) is centred at ``(L/2, (i + 1/2) side)``.
    Every face-to-face contact, including the one with the base, carries the
    weight of the squares above it, ``r_n = (number above) m g dt``, split
    evenly between ``points_per_contact`` points: the two ends of the face, or
    its middle. Gravity points along -y; the squares do not move.

    Parameters
    ----------
    n_squares : int
    side : float
        [m].
    density, gravity : float
        [kg/m^3], [m/s^2].
    periodic_length : float
        [m], > side.
    dt : float
        [s].
    points_per_contact : {1, 2}

    Returns
    -------
    Frame
    """
    half = 0.5 * side
    x_centre = 0.5 * periodic_length
    square = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    positions = np.column_stack((np.full(n_squares, x_centre), (np.arange(n_squares) + 0.5) * side))
    offsets = np.array([0.0]) if points_per_contact == 1 else np.array([-half, half])
    weight = density * side * side * gravity
    bodies, points, impulses = [], [], []
    for face in range(n_squares):  # face below square `face`; body 0 is the square below or the base
        for dx in offsets:
            bodies.append((face - 1, face))
            points.append((x_centre + dx, face * side))
            impulses.append(((n_squares - face) * weight * dt / offsets.shape[0], 0.0))
    return make_frame(
        shapes=[square] * n_squares,
        positions=positions,
        density=density,
        periodic_length=periodic_length,
        dt=dt,
        contact_bodies=bodies,
        contact_points=points,
        contact_normals=np.tile([0.0, 1.0], (len(bodies), 1)),
        contact_impulses=impulses,
    )


def shear_lattice(
    *, n_rows, n_columns, row_spacing, shear_rate, slip, density, dt, base_impulses=(0.0, 0.0)
):
    """A lattice of touching diamonds in uniform shear, v_x = shear_rate y + slip.

    Diamonds (squares standing on a corner) of half-diagonal ``r = 1.5 b``, with
    ``b = row_spacing``: row ``i`` has its centres at height ``r + i b`` and
    abscissae ``(j + (i mod 3)/3) 6 b``; the period is ``L = 6 b n_columns``.
    Neighbouring diamonds touch without overlapping, the bottom row stands on
    the base by its lower corners. All rows are translates of each other and
    every diamond is symmetric about its centre, so in slabs of width ``b``
    whose neighbourhood ``[y - 2 b, y + 2 b]`` lies inside the lattice the
    mass-weighted velocity is exactly ``shear_rate y + slip`` at the slab centre.
    Grains spin at ``omega = -shear_rate / 2``, the vorticity of the shear.

    Parameters
    ----------
    n_rows, n_columns : int
    row_spacing : float
        b [m].
    shear_rate, slip : float
        [1/s], [m/s].
    density : float
        [kg/m^3].
    dt : float
        [s].
    base_impulses : tuple of float
        ``(r_n, r_t)`` of the contact of each bottom-row diamond with the base [N s/m].

    Returns
    -------
    Frame
    """
    radius = 1.5 * row_spacing
    period = 6.0 * row_spacing
    rows, columns = np.divmod(np.arange(n_rows * n_columns), n_columns)
    positions = np.column_stack(((columns + (rows % 3) / 3.0) * period, radius + rows * row_spacing))
    diamond = np.array([[0.0, -radius], [radius, 0.0], [0.0, radius], [-radius, 0.0]])
    bottom = np.arange(n_columns)
    return make_frame(
        shapes=[diamond] * positions.shape[0],
        positions=positions,
        density=density,
        periodic_length=n_columns * period,
        dt=dt,
        velocities=np.column_stack((shear_rate * positions[:, 1] + slip, np.zeros(positions.shape[0]))),
        omegas=np.full(positions.shape[0], -0.5 * shear_rate),
        contact_bodies=np.column_stack((np.full(n_columns, -1), bottom)),
        contact_points=np.column_stack((positions[bottom, 0], np.zeros(n_columns))),
        contact_normals=np.tile([0.0, 1.0], (n_columns, 1)),
        contact_impulses=np.tile(base_impulses, (n_columns, 1)),
    )
