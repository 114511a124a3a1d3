"""Convex polygons: validation, mass properties, regular and elliptic-factor shapes.

Vertices are ``ndarray of shape (n_vertices, 2)`` in metres, counter-clockwise.
"""
import numpy as np

from granular_slip.geometry import _polygon

# A vertex turn is "straight" when |cross| <= this times the squared size of the
# polygon; such vertices make the polygon degenerate for the narrow phase.
_STRAIGHT_TURN = 1e-12


def validate_convex(vertices, name="vertices"):
    """Check that ``vertices`` is a strictly convex counter-clockwise polygon.

    Parameters
    ----------
    vertices : array_like of shape (n_vertices, 2)
        Polygon vertices [m], n_vertices >= 3.
    name : str
        Parameter name used in error messages.

    Returns
    -------
    ndarray of shape (n_vertices, 2), float64, C-contiguous

    Raises
    ------
    ValueError
        If the array has the wrong shape, non-finite entries, repeated or
        collinear vertices, a clockwise orientation or a reflex angle.
    """
    v = np.ascontiguousarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ValueError(f"{name} must have shape (n, 2) with n >= 3, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite")
    edges = np.roll(v, -1, axis=0) - v
    scale = np.max(np.ptp(v, axis=0)) ** 2
    if scale == 0.0:
        raise ValueError(f"{name} is degenerate: all vertices coincide")
    cross = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    if np.sum(cross) < 0 and np.all(cross < 0):
        raise ValueError(f"{name} are clockwise: give them counter-clockwise")
    if np.any(np.abs(cross) <= _STRAIGHT_TURN * scale):
        raise ValueError(f"{name} are degenerate: repeated or collinear consecutive vertices")
    if np.any(cross < 0):
        raise ValueError(f"{name} do not form a convex polygon (a reflex or clockwise turn)")
    # a star-shaped (self-intersecting) loop turns more than once
    turning = np.sum(np.arctan2(cross, np.einsum("ij,ij->i", edges, np.roll(edges, -1, axis=0))))
    if turning > 2 * np.pi * 1.5:
        raise ValueError(f"{name} wind more than once around the centre: not a simple polygon")
    return v


def mass_properties(vertices, offsets):
    """Area, centroid and polar second moment of area of many polygons.

    Parameters
    ----------
    vertices : ndarray of shape (n_vertices, 2)
        All vertices, polygon after polygon [m].
    offsets : ndarray of shape (n_polygons + 1,), int64
        Polygon ``p`` is ``vertices[offsets[p]:offsets[p + 1]]``.

    Returns
    -------
    areas : ndarray of shape (n_polygons,) [m^2]
    centroids : ndarray of shape (n_polygons, 2) [m]
    polar_moments : ndarray of shape (n_polygons,) [m^4]
        ∫ |x - centroid|² dA; the moment of inertia per unit depth is density times it.
    """
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    offsets = np.ascontiguousarray(offsets, dtype=np.int64)
    n = offsets.shape[0] - 1
    areas, moments = np.empty(n), np.empty(n)
    centroids = np.empty((n, 2))
    _polygon.mass_properties(vertices, offsets, areas, centroids, moments)
    return areas, centroids, moments


def mass_properties_reference(vertices):
    """NumPy oracle of :func:`mass_properties` for one polygon (shoelace formulas)."""
    v = np.asarray(vertices, dtype=np.float64)
    # relative to the first vertex, as the kernel, so a polygon far from the origin
    # keeps its precision
    origin = v[0]
    x0, y0 = v[:, 0] - origin[0], v[:, 1] - origin[1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    cross = x0 * y1 - x1 * y0
    area = 0.5 * cross.sum()
    centroid = np.array([((x0 + x1) * cross).sum(), ((y0 + y1) * cross).sum()]) / (6 * area)
    about_first = ((x0**2 + x0 * x1 + x1**2 + y0**2 + y0 * y1 + y1**2) * cross).sum() / 12
    return area, centroid + origin, about_first - area * centroid @ centroid


def equivalent_diameter(area):
    """Area-equivalent diameter sqrt(4 A / pi) [m] of an area [m^2]."""
    return np.sqrt(4.0 * np.asarray(area) / np.pi)


#: Where vertex 0 of :func:`elliptic_polygon` sits: the ellipse's minor axis (the package's
#: pentagons) or its major axis (LMGC90's ``rigidOvoidPolygon``). For an odd number of vertices
#: these are two different polygons, not one polygon rotated.
VERTEX_AXES = ("minor", "major")


def elliptic_polygon(n_vertices, elliptic_factor, diameter, vertex_axis="minor", *, phase=None):
    """Polygon whose vertices sit on an ellipse, centroid at the origin.

    Vertex ``k`` is at parametric angle ``2 pi k / n + phi0`` on the ellipse of
    semi-axes (ra, rb), (ra cos phi, rb sin phi), with ra / rb = ``elliptic_factor``;
    phi0 = pi / 2 puts vertex 0 on the minor axis, phi0 = 0 on the major axis, and
    ``phase`` sets any other phi0. The size is set so that the area-equivalent
    diameter is ``diameter``. ``elliptic_factor = 1`` gives the regular polygon
    (any phase: the same polygon rotated).

    Parameters
    ----------
    n_vertices : int
        Number of vertices, >= 3.
    elliptic_factor : float
        ra / rb >= 1.
    diameter : float
        Area-equivalent diameter [m], > 0.
    vertex_axis : {"minor", "major"}
        The axis vertex 0 lies on (:data:`VERTEX_AXES`).
    phase : float, optional
        The parametric angle phi0 of vertex 0 [rad], finite; when given, it replaces
        ``vertex_axis``.

    Returns
    -------
    ndarray of shape (n_vertices, 2) [m]
    """
    if vertex_axis not in VERTEX_AXES:
        raise ValueError(f"vertex_axis = {vertex_axis!r} must be one of {', '.join(VERTEX_AXES)}")
    if int(n_vertices) != n_vertices or n_vertices < 3:
        raise ValueError(f"n_vertices = {n_vertices} must be an integer >= 3")
    if not np.isfinite(elliptic_factor) or elliptic_factor < 1:
        raise ValueError(f"elliptic_factor = {elliptic_factor} must be >= 1")
    if not np.isfinite(diameter) or diameter <= 0:
        raise ValueError(f"diameter = {diameter} must be > 0")
    if phase is not None and not np.isfinite(phase):
        raise ValueError(f"phase = {phase} must be finite")
    if phase is None:
        phase = np.pi / 2 if vertex_axis == "minor" else 0.0
    phi = 2 * np.pi * np.arange(int(n_vertices)) / n_vertices + phase
    unit = np.column_stack((elliptic_factor * np.cos(phi), np.sin(phi)))
    area, centroid, _ = mass_properties_reference(unit)
    scale = 0.5 * diameter * np.sqrt(np.pi / area)
    return np.ascontiguousarray((unit - centroid) * scale)


def regular_polygon(n_vertices, diameter):
    """Regular polygon of area-equivalent ``diameter`` [m], centroid at the origin,
    one vertex on +y. Returns ndarray of shape (n_vertices, 2) [m]."""
    return elliptic_polygon(n_vertices, 1.0, diameter)


def rotate(vertices, angle):
    """Rotate vertices [m] by ``angle`` [rad] about the origin."""
    c, s = np.cos(angle), np.sin(angle)
    v = np.asarray(vertices, dtype=np.float64)
    return np.column_stack((c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]))
