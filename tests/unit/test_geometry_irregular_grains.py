"""Irregular grains: each polygon on an ellipse of its own elliptic factor and vertex phase, drawn after
the diameters and orientations, of the area-equivalent diameter drawn for it."""
import numpy as np
import pytest
from scipy import stats

from granular_slip.geometry import (
    elliptic_polygon,
    equivalent_diameter,
    mass_properties,
    polydisperse_polygons,
    validate_convex,
)

N_BODIES = 400
FACTOR, SPREAD = 1.4, 0.2
ARGS = dict(n_vertices=5, elliptic_factor=FACTOR, diameter=1e-3, polydispersity=0.2)


def _irregular(seed=7, **options):
    options = {"vertex_phase": "random", "elliptic_factor_spread": SPREAD} | options
    return polydisperse_polygons(N_BODIES, rng=np.random.default_rng(seed), **ARGS, **options)


def _ellipse(vertices):
    """Factor ra / rb and vertex 0's parametric angle [rad] of the axis-aligned ellipse through ``vertices``,
    and the largest residual of its equation.

    Equally spaced parametric angles sum to a zero mean of (cos, sin), so the ellipse's centre is the mean
    of the vertices; A x^2 + B y^2 = 1 about it is then fitted by least squares.
    """
    v = vertices - vertices.mean(axis=0)
    squares = v**2
    (a, b), *_ = np.linalg.lstsq(squares, np.ones(len(v)), rcond=None)
    residual = np.max(np.abs(squares @ (a, b) - 1))
    return np.sqrt(b / a), np.arctan2(v[0, 1] * np.sqrt(b), v[0, 0] * np.sqrt(a)), residual


def test_every_grain_has_the_area_equivalent_diameter_drawn_for_it():
    shapes, diameters, _ = _irregular()
    offsets = np.cumsum([0] + [len(s) for s in shapes])
    areas, _, _ = mass_properties(np.concatenate(shapes), offsets)
    np.testing.assert_allclose(equivalent_diameter(areas), diameters, rtol=1e-12, atol=0)


def test_vertices_lie_on_an_ellipse_of_the_grain_own_factor():
    shapes, _, _ = _irregular()
    fits = [_ellipse(s) for s in shapes]
    assert max(residual for _, _, residual in fits) < 1e-12
    factors = np.array([factor for factor, _, _ in fits])
    # the factors are the ones drawn after the diameters, orientations and phases, in that order
    rng = np.random.default_rng(7)
    rng.uniform(size=3 * N_BODIES)
    np.testing.assert_allclose(factors, FACTOR * (1 + SPREAD * rng.uniform(-1.0, 1.0, N_BODIES)), rtol=1e-12)


def test_factors_fill_the_spread_interval_uniformly():
    factors = np.array([_ellipse(s)[0] for s in _irregular()[0]])
    low, high = FACTOR * (1 - SPREAD), FACTOR * (1 + SPREAD)
    assert np.all((factors >= low - 1e-12) & (factors <= high + 1e-12))
    # 400 uniform draws leave a gap of 2 % of the interval at an end with probability 0.98^400 = 3e-4
    assert factors.min() < low + 0.02 * (high - low) and factors.max() > high - 0.02 * (high - low)
    assert stats.kstest(factors, stats.uniform(low, high - low).cdf).pvalue > 0.01


def test_phases_fill_one_vertex_spacing_uniformly():
    spacing = 2 * np.pi / ARGS["n_vertices"]
    # the vertex-0 angle of a phase in [0, spacing) is itself, up to rounding, in atan2's (-pi, pi]
    phases = np.array([_ellipse(s)[1] for s in _irregular()[0]])
    assert np.all((phases >= -1e-12) & (phases < spacing + 1e-12))
    assert stats.kstest(phases, stats.uniform(0.0, spacing).cdf).pvalue > 0.01
    rng = np.random.default_rng(7)
    rng.uniform(size=2 * N_BODIES)
    np.testing.assert_allclose(phases, rng.uniform(0.0, spacing, N_BODIES), atol=1e-12)


@pytest.mark.parametrize("n_vertices, factor, spread", [(3, 1.1, 0.05), (5, 1.4, 0.2), (5, 3.0, 0.5),
                                                        (8, 2.0, 0.5)])
def test_every_polygon_is_convex_and_counter_clockwise(n_vertices, factor, spread):
    shapes, _, _ = polydisperse_polygons(200, n_vertices=n_vertices, elliptic_factor=factor, diameter=1e-3,
                                         polydispersity=0.2, rng=np.random.default_rng(1),
                                         vertex_phase="random", elliptic_factor_spread=spread)
    for shape in shapes:
        validate_convex(shape)
        signed_area = 0.5 * np.sum(shape[:, 0] * np.roll(shape[:, 1], -1) - np.roll(shape[:, 0], -1) * shape[:, 1])
        assert signed_area > 0


@pytest.mark.parametrize("vertex_axis", ["minor", "major"])
@pytest.mark.parametrize("factor", [1.0, 1.4])
def test_fixed_shape_set_takes_the_diameters_and_orientations_alone(vertex_axis, factor):
    args = ARGS | {"elliptic_factor": factor}
    shapes, diameters, angles = polydisperse_polygons(50, rng=np.random.default_rng(3), vertex_axis=vertex_axis,
                                                      **args)
    rng = np.random.default_rng(3)
    expected_diameters = 1e-3 * (1 + 0.2 * rng.uniform(-1.0, 1.0, 50))
    expected_angles = rng.uniform(0.0, 2 * np.pi, 50)
    unit = elliptic_polygon(5, factor, 1.0, vertex_axis)
    np.testing.assert_array_equal(diameters, expected_diameters)
    np.testing.assert_array_equal(angles, expected_angles)
    for shape, d in zip(shapes, expected_diameters):
        np.testing.assert_array_equal(shape, unit * d)


def test_irregular_grains_keep_the_diameters_and_orientations_of_the_seed():
    _, fixed_diameters, fixed_angles = polydisperse_polygons(N_BODIES, rng=np.random.default_rng(7), **ARGS)
    for options in ({"vertex_phase": "random"}, {"elliptic_factor_spread": SPREAD}, {}):
        _, diameters, angles = _irregular(**options)
        np.testing.assert_array_equal(diameters, fixed_diameters)
        np.testing.assert_array_equal(angles, fixed_angles)


def test_phase_of_an_axis_gives_the_polygon_of_that_axis():
    np.testing.assert_array_equal(elliptic_polygon(5, 1.5, 1e-3, phase=np.pi / 2), elliptic_polygon(5, 1.5, 1e-3))
    np.testing.assert_array_equal(elliptic_polygon(5, 1.5, 1e-3, "minor", phase=0.0),
                                  elliptic_polygon(5, 1.5, 1e-3, "major"))


@pytest.mark.parametrize("phase", [np.nan, np.inf, -np.inf])
def test_elliptic_polygon_rejects_a_phase_that_is_not_finite(phase):
    with pytest.raises(ValueError, match="phase"):
        elliptic_polygon(5, 1.5, 1e-3, phase=phase)


@pytest.mark.parametrize("options, match", [
    ({"vertex_phase": "fixed"}, "vertex_phase"),
    ({"elliptic_factor_spread": 0.0}, r"elliptic_factor_spread = 0.0 must be in \(0, 1\)"),
    ({"elliptic_factor_spread": 1.0}, r"elliptic_factor_spread = 1.0 must be in \(0, 1\)"),
    ({"elliptic_factor_spread": 0.3}, r"<= 1 - 1 / elliptic_factor = 0.285714"),
])
def test_polydisperse_polygons_rejects_bad_irregular_options(options, match):
    with pytest.raises(ValueError, match=match):
        polydisperse_polygons(10, rng=np.random.default_rng(0), **ARGS, **options)
