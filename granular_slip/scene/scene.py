"""A scene: rigid convex polygons, wall lines, an optional period along x,
gravity and the contact law of every pair of materials."""
from dataclasses import dataclass

import numpy as np

from granular_slip.geometry.polygon import equivalent_diameter, mass_properties_reference, validate_convex
from granular_slip.validation import check_range, check_vector


@dataclass(frozen=True)
class ContactLaw:
    """Coulomb friction and Newton restitution between two materials."""

    friction: float
    restitution: float


class Scene:
    """Bodies, walls and laws of one simulation.

    Parameters
    ----------
    gravity : tuple of float
        Acceleration of gravity (g_x, g_y) [m/s^2].
    periodic_length : float or None
        Period along x [m]; None for an open domain. Bodies are wrapped into
        [0, periodic_length).

    Examples
    --------
    >>> from granular_slip import Scene
    >>> from granular_slip.geometry import regular_polygon
    >>> scene = Scene(gravity=(0.0, -9.81))
    >>> scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    0
    >>> scene.add_polygon(regular_polygon(5, 1e-3), (0.0, 1e-3), density=1000.0, material="grain")
    0
    >>> scene.contact_law("grain", "base", friction=0.8)
    >>> scene.n_bodies, scene.n_walls
    (1, 1)
    """

    def __init__(self, *, gravity=(0.0, -9.81), periodic_length=None):
        self.gravity = check_vector("gravity", gravity)
        if periodic_length is not None:
            periodic_length = check_range("periodic_length", periodic_length, low=0.0, low_open=True)
        self.periodic_length = periodic_length
        self._shapes = []
        self._positions = []
        self._angles = []
        self._velocities = []
        self._omegas = []
        self._densities = []
        self._body_materials = []
        self._wall_points = []
        self._wall_normals = []
        self._wall_materials = []
        self._laws = {}

    @property
    def n_bodies(self):
        return len(self._shapes)

    @property
    def n_walls(self):
        return len(self._wall_points)

    def add_polygon(self, vertices, position, *, angle=0.0, velocity=(0.0, 0.0), omega=0.0,
                    density, material="grain"):
        """Add a rigid convex polygon; returns its body index.

        Parameters
        ----------
        vertices : array_like of shape (n_vertices, 2)
            Counter-clockwise vertices about any origin [m]; the body's centre of
            mass is placed at ``position``.
        position : tuple of float
            Centre of mass (x, y) [m].
        angle : float
            Rotation applied to ``vertices`` about their centroid [rad].
        velocity : tuple of float
            Centre-of-mass velocity [m/s].
        omega : float
            Angular velocity [rad/s], counter-clockwise positive.
        density : float
            Mass density [kg/m^3] > 0 (bodies have unit depth).
        material : str
            Name used to look up contact laws.
        """
        shape = validate_convex(vertices)
        _, centroid, _ = mass_properties_reference(shape)
        # check every argument before appending any, so a rejected body leaves no trace
        position = check_vector("position", position)
        angle = check_range("angle", angle)
        velocity = check_vector("velocity", velocity)
        omega = check_range("omega", omega)
        density = check_range("density", density, low=0.0, low_open=True)
        self._shapes.append(shape - centroid)
        self._positions.append(position)
        self._angles.append(angle)
        self._velocities.append(velocity)
        self._omegas.append(omega)
        self._densities.append(density)
        self._body_materials.append(str(material))
        return self.n_bodies - 1

    def add_wall(self, point, normal, *, material="wall"):
        """Add an infinite wall line through ``point`` [m]; grains stay on the side
        ``normal`` points to. Returns the wall index."""
        normal = check_vector("normal", normal)
        length = np.hypot(*normal)
        if length == 0.0:
            raise ValueError("normal must be a non-zero vector")
        self._wall_points.append(check_vector("point", point))
        self._wall_normals.append(normal / length)
        self._wall_materials.append(str(material))
        return self.n_walls - 1

    def contact_law(self, material_a, material_b, *, friction, restitution=0.0):
        """Set the law of contacts between two materials (symmetric).

        Parameters
        ----------
        friction : float
            Coulomb coefficient >= 0.
        restitution : float
            Newton's normal restitution coefficient in [0, 1].
        """
        law = ContactLaw(
            friction=check_range("friction", friction, low=0.0),
            restitution=check_range("restitution", restitution, low=0.0, high=1.0),
        )
        self._laws[frozenset((str(material_a), str(material_b)))] = law

    def law(self, material_a, material_b):
        """The ContactLaw between two materials; KeyError naming them if unset."""
        try:
            return self._laws[frozenset((material_a, material_b))]
        except KeyError:
            raise KeyError(f"no contact_law for materials {material_a!r} and {material_b!r}") from None

    def compiled(self):
        """Arrays of the scene, as the engine uses them (see :class:`CompiledScene`)."""
        return CompiledScene.from_scene(self)


@dataclass(frozen=True, kw_only=True)
class CompiledScene:
    """A scene as flat arrays.

    Attributes
    ----------
    local_vertices : ndarray of shape (n_vertices, 2)
        Body-frame vertices, centroid at the origin, angle 0 [m].
    vertex_offsets : ndarray of shape (n_bodies + 1,), int64
    masses, inertias, diameters : ndarray of shape (n_bodies,)
        [kg/m], [kg m] (per unit depth), area-equivalent diameters [m].
    positions, velocities : ndarray of shape (n_bodies, 2)
    angles, omegas : ndarray of shape (n_bodies,)
    wall_points, wall_normals : ndarray of shape (n_walls, 2)
    friction, restitution : ndarray of shape (n_materials, n_materials)
        Law tables; NaN where no law was set.
    body_materials : ndarray of shape (n_bodies,), int64
    wall_materials : ndarray of shape (n_walls,), int64
    material_names : tuple of str
    gravity : ndarray of shape (2,)
    periodic_length : float or None
    """

    local_vertices: np.ndarray
    vertex_offsets: np.ndarray
    masses: np.ndarray
    inertias: np.ndarray
    diameters: np.ndarray
    positions: np.ndarray
    angles: np.ndarray
    velocities: np.ndarray
    omegas: np.ndarray
    wall_points: np.ndarray
    wall_normals: np.ndarray
    friction: np.ndarray
    restitution: np.ndarray
    body_materials: np.ndarray
    wall_materials: np.ndarray
    material_names: tuple
    gravity: np.ndarray
    periodic_length: float | None

    @classmethod
    def from_scene(cls, scene):
        if scene.n_bodies == 0:
            raise ValueError("the scene has no bodies: add_polygon at least once")
        names = tuple(sorted(set(scene._body_materials) | set(scene._wall_materials)))
        index = {name: k for k, name in enumerate(names)}
        friction = np.full((len(names), len(names)), np.nan)
        restitution = np.full_like(friction, np.nan)
        for pair, law in scene._laws.items():
            a, b = (tuple(pair) * 2)[:2]
            if a in index and b in index:
                for x, y in ((a, b), (b, a)):
                    friction[index[x], index[y]] = law.friction
                    restitution[index[x], index[y]] = law.restitution
        body_materials = np.array([index[m] for m in scene._body_materials], dtype=np.int64)
        wall_materials = np.array([index[m] for m in scene._wall_materials], dtype=np.int64)
        _check_laws(names, friction, body_materials, wall_materials)
        offsets = np.concatenate(([0], np.cumsum([len(s) for s in scene._shapes]))).astype(np.int64)
        local_vertices = np.ascontiguousarray(np.concatenate(scene._shapes))
        areas, moments = np.empty(scene.n_bodies), np.empty(scene.n_bodies)
        for b, shape in enumerate(scene._shapes):
            areas[b], _, moments[b] = mass_properties_reference(shape)
        densities = np.array(scene._densities)
        positions = np.array(scene._positions, dtype=np.float64).reshape(-1, 2)
        if scene.periodic_length is not None:
            positions[:, 0] %= scene.periodic_length
        return cls(
            local_vertices=local_vertices,
            vertex_offsets=offsets,
            masses=densities * areas,
            inertias=densities * moments,
            diameters=equivalent_diameter(areas),
            positions=positions,
            angles=np.array(scene._angles, dtype=np.float64),
            velocities=np.array(scene._velocities, dtype=np.float64).reshape(-1, 2),
            omegas=np.array(scene._omegas, dtype=np.float64),
            wall_points=np.array(scene._wall_points, dtype=np.float64).reshape(-1, 2),
            wall_normals=np.array(scene._wall_normals, dtype=np.float64).reshape(-1, 2),
            friction=friction,
            restitution=restitution,
            body_materials=body_materials,
            wall_materials=wall_materials,
            material_names=names,
            gravity=scene.gravity.copy(),
            periodic_length=scene.periodic_length,
        )


def _check_laws(names, friction, body_materials, wall_materials):
    """Every pair of materials that can touch needs a law (a material meets itself
    only if two bodies have it)."""
    kinds, counts = np.unique(body_materials, return_counts=True)
    for a, count in zip(kinds, counts):
        partners = set(kinds[kinds != a]) | set(wall_materials) | ({a} if count > 1 else set())
        for b in partners:
            if np.isnan(friction[a, b]):
                raise ValueError(f"no contact_law for materials {names[a]!r} and {names[b]!r}")
