"""Bad polygons, scene parameters, time-stepping and solver settings are
rejected with a ValueError whose message names the parameter or the problem."""
import numpy as np
import pytest

from granular_slip import Scene, Simulation, SolverSettings
from granular_slip.geometry import regular_polygon, validate_convex

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
PENTAGRAM = [[np.cos(np.pi / 2 + 4 * np.pi * k / 5), np.sin(np.pi / 2 + 4 * np.pi * k / 5)] for k in range(5)]

BAD_POLYGONS = {
    "clockwise": (SQUARE[::-1], "clockwise"),
    "reflex": ([[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]], "convex"),
    "clockwise reflex": ([[0.0, 0.0], [0.0, 2.0], [2.0, 2.0], [1.0, 0.5], [2.0, 0.0]], "convex"),
    "bow tie": ([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]], "convex"),
    # every vertex angle is convex, but the loop winds twice
    "pentagram": (PENTAGRAM, "not a simple polygon"),
    "repeated vertex": ([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], "degenerate"),
    "collinear triple": ([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], "degenerate"),
    "spike back": ([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]], "degenerate"),
    "coincident": ([[1.0, 1.0]] * 3, "degenerate"),
    "two vertices": ([[0.0, 0.0], [1.0, 0.0]], r"n >= 3"),
    "empty": (np.zeros((0, 2)), r"n >= 3"),
    "nan": ([[0.0, 0.0], [np.nan, 0.0], [1.0, 1.0]], "finite"),
    "inf": ([[0.0, 0.0], [np.inf, 0.0], [1.0, 1.0]], "finite"),
    "three columns": ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]], "shape"),
    "flat": ([0.0, 1.0, 2.0, 3.0], "shape"),
}


@pytest.mark.parametrize("case", BAD_POLYGONS, ids=list(BAD_POLYGONS))
def test_validate_convex_rejects(case):
    vertices, problem = BAD_POLYGONS[case]
    with pytest.raises(ValueError, match=problem) as info:
        validate_convex(np.asarray(vertices, dtype=np.float64), name="shape")
    assert str(info.value).startswith("shape ")


@pytest.mark.parametrize("vertices", [SQUARE, regular_polygon(64, 1e-3), regular_polygon(3, 1e-3) + 1e3,
                                      [[0.0, 0.0], [1.0, 0.0], [0.0, 1e-3]]],
                         ids=["square", "64-gon", "far triangle", "thin triangle"])
def test_validate_convex_accepts(vertices):
    v = validate_convex(vertices)
    assert v.dtype == np.float64 and v.flags.c_contiguous
    np.testing.assert_array_equal(v, vertices)


def test_polygon_of_a_scene_is_validated():
    with pytest.raises(ValueError, match="vertices are clockwise"):
        Scene().add_polygon(SQUARE[::-1], (0.0, 0.0), density=1.0)


PENTAGON = regular_polygon(5, 1e-3)
BAD_BODIES = [
    (dict(density=0.0), "density"),
    (dict(density=-1000.0), "density"),
    (dict(density=np.nan), "density"),
    (dict(position=(np.nan, 0.0)), "position"),
    (dict(position=(0.0, np.inf)), "position"),
    (dict(position=(0.0, 0.0, 0.0)), "position"),
    (dict(velocity=(np.inf, 0.0)), "velocity"),
    (dict(angle=np.nan), "angle"),
    (dict(omega=np.inf), "omega"),
]


@pytest.mark.parametrize("bad, parameter", BAD_BODIES)
def test_scene_rejects_bad_body_and_keeps_no_trace(bad, parameter):
    scene = Scene()
    scene.add_polygon(PENTAGON, (0.0, 0.0), density=1000.0)
    args = dict(position=(0.0, 2e-3), density=1000.0) | bad
    with pytest.raises(ValueError, match=parameter):
        scene.add_polygon(PENTAGON, **args)
    # the rejected body is not half-added: the scene still compiles with one body
    assert scene.n_bodies == 1
    scene.contact_law("grain", "grain", friction=0.5)
    assert scene.compiled().masses.shape == (1,)


@pytest.mark.parametrize("bad, parameter", [
    (dict(friction=-0.1), "friction"),
    (dict(friction=np.nan), "friction"),
    (dict(restitution=-0.01), "restitution"),
    (dict(restitution=1.01), "restitution"),
])
def test_scene_rejects_bad_contact_law(bad, parameter):
    with pytest.raises(ValueError, match=parameter):
        Scene().contact_law("grain", "base", **(dict(friction=0.5) | bad))


@pytest.mark.parametrize("friction, restitution", [(0.0, 0.0), (2.0, 1.0)])
def test_scene_accepts_law_bounds(friction, restitution):
    scene = Scene()
    scene.contact_law("grain", "base", friction=friction, restitution=restitution)
    assert scene.law("base", "grain").restitution == restitution


@pytest.mark.parametrize("normal", [(0.0, 0.0), (np.nan, 1.0)])
def test_scene_rejects_bad_wall_normal(normal):
    scene = Scene()
    with pytest.raises(ValueError, match="normal"):
        scene.add_wall((0.0, 0.0), normal)
    assert scene.n_walls == 0


def test_scene_rejects_bad_wall_point():
    with pytest.raises(ValueError, match="point"):
        Scene().add_wall((np.inf, 0.0), (0.0, 1.0))


@pytest.mark.parametrize("period", [0.0, -1.0, np.inf])
def test_scene_rejects_bad_period(period):
    with pytest.raises(ValueError, match="periodic_length"):
        Scene(periodic_length=period)


def test_scene_rejects_bad_gravity():
    with pytest.raises(ValueError, match="gravity"):
        Scene(gravity=(0.0, np.nan))


def grain_on_base(*, grain_law=True, base_law=True):
    scene = Scene()
    scene.add_wall((0.0, 0.0), (0.0, 1.0), material="base")
    scene.add_polygon(PENTAGON, (0.0, 1e-3), density=1000.0)
    scene.add_polygon(PENTAGON, (2e-3, 1e-3), density=1000.0)
    if grain_law:
        scene.contact_law("grain", "grain", friction=0.5)
    if base_law:
        scene.contact_law("grain", "base", friction=0.8)
    return scene


@pytest.mark.parametrize("missing", ["grain_law", "base_law"])
def test_missing_contact_law_is_named(missing):
    scene = grain_on_base(**{missing: False})
    expected = "'grain' and 'grain'" if missing == "grain_law" else "'base' and 'grain'|'grain' and 'base'"
    with pytest.raises(ValueError, match=f"no contact_law for materials ({expected})"):
        Simulation(scene, dt=1e-4)


def test_empty_scene_is_rejected():
    with pytest.raises(ValueError, match="no bodies"):
        Scene().compiled()


@pytest.mark.parametrize("bad, parameter", [
    (dict(dt=0.0), "dt"),
    (dict(dt=-1e-4), "dt"),
    (dict(dt=np.nan), "dt"),
    (dict(theta=0.49), "theta"),
    (dict(theta=1.01), "theta"),
    (dict(alert_distance=0.0), "alert_distance"),
    (dict(max_displacement=0.0), "max_displacement"),
    (dict(max_displacement=1.5), "max_displacement"),
])
def test_simulation_rejects(bad, parameter):
    with pytest.raises(ValueError, match=parameter):
        Simulation(grain_on_base(), **(dict(dt=1e-4) | bad))


@pytest.mark.parametrize("theta", [0.5, 1.0])
def test_simulation_accepts_theta_bounds(theta):
    assert Simulation(grain_on_base(), dt=1e-4, theta=theta).theta == theta


@pytest.mark.parametrize("bad, parameter", [
    (dict(tolerance=0.0), "tolerance"),
    (dict(tolerance=1.0), "tolerance"),
    (dict(tolerance=-1e-4), "tolerance"),
    (dict(tolerance=np.nan), "tolerance"),
    (dict(max_iterations=0), "max_iterations"),
    (dict(max_iterations=2.5), "max_iterations"),
    (dict(max_iterations=np.nan), "max_iterations"),
    (dict(max_iterations=np.inf), "max_iterations"),
    (dict(max_iterations=None), "max_iterations"),
    (dict(max_iterations="many"), "max_iterations"),
    (dict(criterion="l2"), "criterion"),
    (dict(sweep_order="random"), "sweep_order"),
    (dict(relaxation=0.0), "relaxation"),
])
def test_solver_settings_rejects(bad, parameter):
    with pytest.raises(ValueError, match=parameter):
        SolverSettings(**bad)
