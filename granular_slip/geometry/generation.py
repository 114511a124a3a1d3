"""Random polydisperse sets of polygons, reproducible for a seed."""
import numpy as np

from granular_slip.geometry.polygon import elliptic_polygon


def polydisperse_polygons(n_bodies, *, n_vertices, elliptic_factor, diameter, polydispersity, rng,
                          vertex_axis="minor", vertex_phase=None, elliptic_factor_spread=None):
    """Shapes with area-equivalent diameters uniform in d (1 ± p) and random orientation.

    ``rng`` gives the diameters, then the orientations, then the phases and the
    elliptic factors only when asked for: a set of one fixed shape takes the diameters
    and orientations alone, the same for a seed whichever options exist.

    Parameters
    ----------
    n_bodies : int
        Number of polygons, >= 1.
    n_vertices : int
        Vertices per polygon, >= 3.
    elliptic_factor : float
        ra / rb >= 1 (1: regular polygons), or the mean one with ``elliptic_factor_spread``.
    diameter : float
        Mean area-equivalent diameter d [m], > 0.
    polydispersity : float
        p in [0, 1): diameters uniform in [d (1 - p), d (1 + p)].
    rng : numpy.random.Generator
        Source of the diameters, orientations, phases and factors.
    vertex_axis : {"minor", "major"}
        The ellipse axis vertex 0 lies on (:func:`elliptic_polygon`) when ``vertex_phase`` is None.
    vertex_phase : {None, "random"}
        "random": each polygon's phase phi0 (:func:`elliptic_polygon`) uniform in
        [0, 2 pi / n_vertices), in place of ``vertex_axis``.
    elliptic_factor_spread : float, optional
        s in (0, 1): each polygon's elliptic factor uniform in
        [elliptic_factor (1 - s), elliptic_factor (1 + s)], whose lower end must be >= 1.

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
    if vertex_phase not in (None, "random"):
        raise ValueError(f"vertex_phase = {vertex_phase!r} must be None or 'random'")
    _check_spread(elliptic_factor, elliptic_factor_spread)
    n = int(n_bodies)
    diameters = diameter * (1 + polydispersity * rng.uniform(-1.0, 1.0, n))
    angles = rng.uniform(0.0, 2 * np.pi, n)
    phases = rng.uniform(0.0, 2 * np.pi / n_vertices, n) if vertex_phase == "random" else [None] * n
    factors = (np.full(n, float(elliptic_factor)) if elliptic_factor_spread is None
               else elliptic_factor * (1 + elliptic_factor_spread * rng.uniform(-1.0, 1.0, n)))
    shapes = [elliptic_polygon(n_vertices, factor, 1.0, vertex_axis, phase=phase) * d
              for d, factor, phase in zip(diameters, factors, phases)]
    return shapes, diameters, angles


def _check_spread(elliptic_factor, spread):
    """Raise ValueError unless ``spread`` is None or in (0, 1) with every factor >= 1."""
    if spread is None:
        return
    if not 0 < spread < 1:
        raise ValueError(f"elliptic_factor_spread = {spread} must be in (0, 1)")
    if elliptic_factor * (1 - spread) < 1:
        raise ValueError(f"elliptic_factor_spread = {spread} must be <= 1 - 1 / elliptic_factor "
                         f"= {1 - 1 / elliptic_factor:g}: every factor elliptic_factor (1 - s) >= 1")
