"""Random polydisperse sets of polygons, reproducible for a seed."""
import numpy as np

from granular_slip.geometry.polygon import elliptic_polygon


def polydisperse_polygons(n_bodies, *, n_vertices, elliptic_factor, diameter, polydispersity, rng,
                          vertex_axis="minor"):
    """Shapes with area-equivalent diameters uniform in d (1 ± p) and random orientation.

    Parameters
    ----------
    n_bodies : int
        Number of polygons, >= 1.
    n_vertices : int
        Vertices per polygon, >= 3.
    elliptic_factor : float
        ra / rb >= 1 (1: regular polygons).
    diameter : float
        Mean area-equivalent diameter d [m], > 0.
    polydispersity : float
        p in [0, 1): diameters uniform in [d (1 - p), d (1 + p)].
    rng : numpy.random.Generator
        Source of the diameters and orientations.
    vertex_axis : {"minor", "major"}
        The ellipse axis vertex 0 lies on (:func:`elliptic_polygon`).

    Returns
    -------
    shapes : list of ndarray of shape (n_vertices, 2)
        Vertices in the body frame (centroid at the origin) [m].
    diameters : ndarray of shape (n_bodies,) [m]
    angles : ndarray of shape (n_bodies,)
        Orientations uniform in [0, 2 pi) [rad], to be given to the bodies.
    """
    if not 0 <= polydispersity < 1:
        raise ValueError(f"polydispersity = {polydispersity} must be in [0, 1)")
    if int(n_bodies) != n_bodies or n_bodies < 1:
        raise ValueError(f"n_bodies = {n_bodies} must be an integer >= 1")
    diameters = diameter * (1 + polydispersity * rng.uniform(-1.0, 1.0, int(n_bodies)))
    angles = rng.uniform(0.0, 2 * np.pi, int(n_bodies))
    unit = elliptic_polygon(n_vertices, elliptic_factor, 1.0, vertex_axis)
    return [unit * d for d in diameters], diameters, angles
