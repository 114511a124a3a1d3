"""Shared scene builders for the tests (small, seeded)."""
import numpy as np
import pytest

from granular_slip import Scene
from granular_slip.geometry import polydisperse_polygons

GRAVITY = 9.81
DIAMETER = 1e-3


def square(side):
    """Counter-clockwise square of the given side [m], centred on the origin."""
    h = side / 2
    return np.array([[-h, -h], [h, -h], [h, h], [-h, h]])


def deposit_scene(*, n_columns, n_rows, periodic=True, elliptic_factor=1.5, seed=0, base_friction=0.8,
                  grain_friction=0.3, gravity=(0.0, -GRAVITY), density=1000.0, spacing=1.6):
    """A lattice of polydisperse pentagons above a base wall, ready to fall."""
    rng = np.random.default_rng(seed)
    pitch = spacing * DIAMETER
    scene = Scene(gravity=gravity, periodic_length=n_columns * pitch if periodic else None)
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    shapes, _, angles = polydisperse_polygons(n_columns * n_rows, n_vertices=5, elliptic_factor=elliptic_factor,
                                              diameter=DIAMETER, polydispersity=0.1, rng=rng)
    for k, (shape, angle) in enumerate(zip(shapes, angles)):
        row, col = divmod(k, n_columns)
        scene.add_polygon(shape, ((col + 0.5) * pitch, (row + 0.6) * pitch), angle=angle, density=density,
                          material="grain")
    scene.contact_law("grain", "base", friction=base_friction)
    scene.contact_law("grain", "grain", friction=grain_friction)
    return scene


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
