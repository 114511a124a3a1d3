"""Area, centroid and polar moment of convex polygons against shapely and a
triangle-fan oracle; regular, elliptic-factor and polydisperse shapes."""
import numpy as np
import pytest
from shapely.geometry import MultiPoint, Polygon
from shapely.geometry.polygon import orient

from granular_slip import Scene
from granular_slip.geometry import (
    elliptic_polygon,
    equivalent_diameter,
    mass_properties,
    polydisperse_polygons,
    regular_polygon,
)
from granular_slip.geometry.polygon import mass_properties_reference

N_POLYGONS = 300


def random_hull(rng):
    """CCW convex hull of 3 to 40 random points, elongated and rotated at random.

    Returns (vertices near the origin, size) with size = sqrt(area) [m].
    """
    size = 10.0 ** rng.uniform(-4, 1)
    points = rng.normal(size=(rng.integers(3, 41), 2)) * (size * np.array([rng.uniform(1, 5), 1.0]))
    c, s = np.cos(a := rng.uniform(0, 2 * np.pi)), np.sin(a)
    points = points @ np.array([[c, s], [-s, c]])
    hull = orient(MultiPoint(points).convex_hull, 1.0)
    return np.array(hull.exterior.coords)[:-1], np.sqrt(hull.area)


def fan_polar_moment(vertices, centre):
    """Polar moment about ``centre`` summed over the triangles (centre, v_k, v_k+1):
    each one A (a^2 + b^2 + c^2) / 36 about its own centroid, plus A |c_tri - centre|^2."""
    p = vertices - centre
    q = np.roll(p, -1, axis=0)
    areas = 0.5 * (p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])
    sides = np.sum((q - p) ** 2, axis=1) + np.sum(p**2, axis=1) + np.sum(q**2, axis=1)
    centroids = (p + q) / 3.0
    return float(np.sum(areas * sides / 36.0 + areas * np.sum(centroids**2, axis=1)))


@pytest.fixture(scope="module")
def polygons():
    """Random hulls moved by offsets up to 1e3 x their size, with their oracle values.

    The oracle (shapely area and centroid, fan moment) is computed on the hull
    before the offset: GEOS's centroid of the moved polygon is itself only good
    to ~1e-12 relative at such offsets, while moving the oracle centroid by the
    offset costs one rounding of the offset (~2e-13 relative to the size).
    """
    rng = np.random.default_rng(20240611)
    cases = []
    for _ in range(N_POLYGONS):
        near, size = random_hull(rng)
        offset = rng.uniform(-1e3, 1e3, 2) * size
        shape = Polygon(near)
        centroid = np.array(shape.centroid.coords[0])
        cases.append(dict(vertices=near + offset, size=size, area=shape.area, centroid=centroid + offset,
                          moment=fan_polar_moment(near, centroid)))
    return cases


def flat(cases):
    vertices = np.concatenate([c["vertices"] for c in cases])
    offsets = np.concatenate(([0], np.cumsum([len(c["vertices"]) for c in cases])))
    return vertices, offsets


def test_kernel_matches_shapely_and_fan_oracle(polygons):
    areas, centroids, moments = mass_properties(*flat(polygons))
    for p, case in enumerate(polygons):
        # 1e-12: the kernel works relative to the first vertex (exact differences, Sterbenz),
        # so only a few roundings of O(size) terms remain; a kernel summing in absolute
        # coordinates at offsets of 1e3 sizes loses ~1e6 eps = 2e-10 and fails.
        assert areas[p] == pytest.approx(case["area"], rel=1e-12)
        assert np.max(np.abs(centroids[p] - case["centroid"])) <= 1e-12 * case["size"]
        assert moments[p] == pytest.approx(case["moment"], rel=1e-12)


def test_reference_equals_kernel(polygons):
    areas, centroids, moments = mass_properties(*flat(polygons))
    for p, case in enumerate(polygons):
        area, centroid, moment = mass_properties_reference(case["vertices"])
        # same formulas summed in a different order (pairwise in NumPy): a few eps apart
        assert area == pytest.approx(areas[p], rel=1e-12)
        assert np.max(np.abs(centroid - centroids[p])) <= 1e-12 * case["size"]
        assert moment == pytest.approx(moments[p], rel=1e-12)


def test_kernel_of_square():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    areas, centroids, moments = mass_properties(square, np.array([0, 4]))
    # area and centroid are sums of small integers: exact in floating point
    assert areas[0] == 4.0
    assert np.array_equal(centroids[0], [1.0, 1.0])
    # A (a^2 + b^2) / 12 = 8/3, to the rounding of the final division
    assert moments[0] == pytest.approx(8.0 / 3.0, rel=1e-15)


@pytest.mark.parametrize("n_vertices", [3, 4, 5, 6, 7, 12, 64])
@pytest.mark.parametrize("elliptic_factor", [1.0, 1.3, 2.0, 5.0])
def test_elliptic_polygon_shape(n_vertices, elliptic_factor):
    diameter = 1.7e-3
    v = elliptic_polygon(n_vertices, elliptic_factor, diameter)
    assert v.shape == (n_vertices, 2)
    area, centroid, _ = mass_properties_reference(v)
    # a handful of roundings of O(d) quantities
    assert equivalent_diameter(area) == pytest.approx(diameter, rel=1e-13)
    assert np.max(np.abs(centroid)) <= 1e-13 * diameter
    assert Polygon(v).exterior.is_ccw
    # vertex 0 is on +y: (0, rb); every vertex lies on the ellipse with ra = factor * rb
    rb = v[0, 1]
    assert abs(v[0, 0]) <= 1e-13 * diameter
    on_ellipse = (v[:, 0] / (elliptic_factor * rb)) ** 2 + (v[:, 1] / rb) ** 2
    np.testing.assert_allclose(on_ellipse, 1.0, rtol=0, atol=1e-13)
    # vertices at uniform parameter angle 2 pi k / n from +y
    phi = np.arctan2(v[:, 1] / rb, v[:, 0] / (elliptic_factor * rb))
    expected = np.pi / 2 + 2 * np.pi * np.arange(n_vertices) / n_vertices
    np.testing.assert_allclose(np.angle(np.exp(1j * (phi - expected))), 0.0, atol=1e-12)


@pytest.mark.parametrize("n_vertices", [3, 5, 8])
def test_regular_polygon_is_elliptic_factor_one(n_vertices):
    v = regular_polygon(n_vertices, 2e-3)
    np.testing.assert_array_equal(v, elliptic_polygon(n_vertices, 1.0, 2e-3))
    # every vertex at the circumradius: equal distances to the centroid
    r = np.hypot(*v.T)
    np.testing.assert_allclose(r, r[0], rtol=1e-14)
    area = 0.5 * n_vertices * r[0] ** 2 * np.sin(2 * np.pi / n_vertices)
    assert equivalent_diameter(area) == pytest.approx(2e-3, rel=1e-13)


@pytest.mark.parametrize("bad", [dict(n_vertices=2), dict(n_vertices=4.5), dict(elliptic_factor=0.9),
                                 dict(elliptic_factor=np.nan), dict(diameter=0.0), dict(diameter=-1.0)])
def test_elliptic_polygon_rejects_bad_input(bad):
    args = dict(n_vertices=5, elliptic_factor=1.5, diameter=1e-3) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        elliptic_polygon(**args)


def test_polydisperse_polygons_distribution():
    n, d, p = 4000, 1e-3, 0.2
    shapes, diameters, angles = polydisperse_polygons(
        n, n_vertices=6, elliptic_factor=1.5, diameter=d, polydispersity=p, rng=np.random.default_rng(7))
    assert len(shapes) == n and diameters.shape == (n,) and angles.shape == (n,)
    assert np.all(diameters >= d * (1 - p)) and np.all(diameters <= d * (1 + p))
    # uniform on d (1 +- p): std of the mean d p / sqrt(3 n) = 1.8e-6 m; allow 5 sigma
    assert abs(diameters.mean() - d) <= 5 * d * p / np.sqrt(3 * n)
    # and the spread really is uniform over the whole interval (std d p / sqrt 3, within 5 %)
    assert diameters.std() == pytest.approx(d * p / np.sqrt(3), rel=0.05)
    assert np.all((angles >= 0) & (angles < 2 * np.pi))
    areas, centroids, _ = mass_properties(np.concatenate(shapes), np.arange(n + 1) * 6)
    np.testing.assert_allclose(equivalent_diameter(areas), diameters, rtol=1e-13)
    assert np.max(np.abs(centroids)) <= 1e-13 * d


def test_polydisperse_polygons_deterministic_for_a_seed():
    args = dict(n_vertices=5, elliptic_factor=1.0, diameter=1e-3, polydispersity=0.3)
    first = polydisperse_polygons(50, rng=np.random.default_rng(3), **args)
    second = polydisperse_polygons(50, rng=np.random.default_rng(3), **args)
    other = polydisperse_polygons(50, rng=np.random.default_rng(4), **args)
    for a, b in zip(first[0], second[0]):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(first[1], second[1])
    np.testing.assert_array_equal(first[2], second[2])
    assert not np.array_equal(first[1], other[1])


def test_polydisperse_polygons_monodisperse():
    _, diameters, _ = polydisperse_polygons(10, n_vertices=5, elliptic_factor=1.0, diameter=1e-3,
                                            polydispersity=0.0, rng=np.random.default_rng(0))
    np.testing.assert_array_equal(diameters, 1e-3)


@pytest.mark.parametrize("bad", [dict(polydispersity=1.0), dict(polydispersity=-0.1),
                                 dict(polydispersity=np.nan), dict(n_bodies=0)])
def test_polydisperse_polygons_rejects_bad_input(bad):
    args = dict(n_bodies=5, n_vertices=5, elliptic_factor=1.0, diameter=1e-3, polydispersity=0.1) | bad
    with pytest.raises(ValueError, match=next(iter(bad))):
        polydisperse_polygons(**args, rng=np.random.default_rng(0))


def test_scene_mass_properties_do_not_depend_on_where_vertices_are_given():
    pentagon = elliptic_polygon(5, 1.4, 1e-3)
    scenes = []
    for origin in ((0.0, 0.0), (1.0, -0.7)):  # the second 1e3 diameters away
        scene = Scene()
        scene.add_polygon(pentagon + origin, (0.0, 0.0), density=2500.0)
        scene.contact_law("grain", "grain", friction=0.5)
        scenes.append(scene.compiled())
    near, far = scenes
    # same tolerance and reason as the kernel: differences of nearby coordinates are exact
    assert far.masses[0] == pytest.approx(near.masses[0], rel=1e-12)
    assert far.inertias[0] == pytest.approx(near.inertias[0], rel=1e-12)
    np.testing.assert_allclose(far.local_vertices, near.local_vertices, rtol=0, atol=1e-12 * 1e-3)
