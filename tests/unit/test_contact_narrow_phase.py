"""Narrow phase (separating axes, clipping, walls) and broad phase (cell grid)
against shapely / brute-force NumPy oracles on seeded random configurations."""
import numpy as np
import pytest
from shapely.geometry import MultiPoint, Point, Polygon
from shapely.geometry.polygon import orient
from shapely.ops import nearest_points

from granular_slip.contact import ContactDetector, _broad, _narrow
from granular_slip.contact.relative_motion import relative_motion
from granular_slip.geometry import elliptic_polygon, regular_polygon, rotate

D = 1e-3  # reference diameter [m]
N_PAIRS = 4000
ALERT = 0.05 * D
# Rounding of a separation computed from world coordinates of size <= 1e3 d is
# ~1e-13 d; 1e-9 d leaves room for the detector's flip tolerance (1e-9 x the
# largest bounding radius, < 2 d here) while failing on any geometric error.
TOL = 1e-9 * D
# Pairs the oracle finds within this of touching are measure-zero contacts
# where the sign of the separation is a matter of rounding: skipped.
BAND = 1e-9 * D


def random_shape(rng, kind):
    """A body-frame polygon (centroid at the origin) of diameter ~ D:
    0 regular pentagon, 1 elongated pentagon, 2 hull of 3 to 11 random points."""
    if kind == 0:
        return regular_polygon(5, D * rng.uniform(0.5, 1.5))
    if kind == 1:
        return elliptic_polygon(5, rng.uniform(1.2, 3.0), D * rng.uniform(0.5, 1.5))
    points = rng.normal(size=(rng.integers(3, 12), 2)) * D * rng.uniform(0.2, 0.6) * [rng.uniform(1, 3), 1]
    hull = orient(MultiPoint(points).convex_hull, 1.0)
    return np.array(hull.exterior.coords)[:-1] - np.array(hull.centroid.coords[0])


def flatten(shapes):
    offsets = np.concatenate(([0], np.cumsum([len(s) for s in shapes]))).astype(np.int64)
    return np.ascontiguousarray(np.concatenate(shapes)), offsets


def make_detector(shapes, walls=((), ()), periodic_length=None, wall_contact_points="all"):
    vertices, offsets = flatten(shapes)
    points, normals = (np.asarray(w, dtype=np.float64).reshape(-1, 2) for w in walls)
    return ContactDetector(vertices, offsets, points, normals, periodic_length,
                           wall_contact_points=wall_contact_points)


def group_by_pair(contacts):
    groups = {}
    for c, (b0, b1) in enumerate(contacts.bodies):
        groups.setdefault((int(b0), int(b1)), []).append(c)
    return groups


@pytest.fixture(scope="module")
def random_pairs():
    """N_PAIRS pairs (bodies 2k, 2k + 1) on a grid far enough apart that pairs
    never meet, each at a random distance and angles; the oracle per pair."""
    rng = np.random.default_rng(99)
    shapes, positions = [], []
    for k in range(N_PAIRS):
        a, b = random_shape(rng, rng.integers(3)), random_shape(rng, rng.integers(3))
        reach = np.hypot(*a.T).max() + np.hypot(*b.T).max()
        centre = 12 * D * np.array([k % 64, k // 64])
        phi = rng.uniform(0, 2 * np.pi)
        shapes += [a, b]
        positions += [centre, centre + reach * rng.uniform(0.35, 1.05) * np.array([np.cos(phi), np.sin(phi)])]
    detector = make_detector(shapes)
    positions = np.ascontiguousarray(positions)
    angles = rng.uniform(0, 2 * np.pi, 2 * N_PAIRS)
    contacts = detector.detect(positions, angles, ALERT)
    world, normals, offsets = detector.world_vertices, detector.world_normals, detector.offsets
    cases = []
    for k in range(N_PAIRS):
        i, j = 2 * k, 2 * k + 1
        va, vb = world[offsets[i]:offsets[i + 1]], world[offsets[j]:offsets[j + 1]]
        a, b = Polygon(va), Polygon(vb)
        case = dict(i=i, j=j, separation=_narrow.pair_separation(world, normals, offsets, i, j, 0.0))
        if a.intersection(b).area > 0:
            # minimum translation distance: origin to the boundary of A + (-B)
            difference = MultiPoint((va[:, None, :] - vb[None, :, :]).reshape(-1, 2)).convex_hull
            case.update(overlap=True, oracle=-difference.exterior.distance(Point(0.0, 0.0)))
        else:
            pa, pb = nearest_points(a, b)
            vertex_vertex = (np.min(np.hypot(*(va - pa.coords[0]).T)) < BAND
                             and np.min(np.hypot(*(vb - pb.coords[0]).T)) < BAND)
            case.update(overlap=False, oracle=a.distance(b), vertex_vertex=vertex_vertex)
        cases.append(case)
    return dict(cases=cases, contacts=contacts, positions=positions, detector=detector)


def test_random_pairs_cover_both_sides(random_pairs):
    cases = [c for c in random_pairs["cases"] if abs(c["oracle"]) > BAND]
    overlapping = sum(c["overlap"] for c in cases)
    assert 0.35 * len(cases) < overlapping < 0.65 * len(cases)
    near = [c for c in cases if not c["overlap"] and c["oracle"] <= ALERT]
    assert len(near) > 50


def test_separation_sign_is_overlap(random_pairs):
    for c in random_pairs["cases"]:
        if abs(c["oracle"]) > BAND:
            assert (c["separation"] < 0) == c["overlap"], c


def test_penetration_is_minimum_translation_distance(random_pairs):
    for c in random_pairs["cases"]:
        if c["overlap"]:
            assert c["separation"] == pytest.approx(c["oracle"], abs=TOL), c


def test_separation_is_a_lower_bound_of_distance(random_pairs):
    face_cases = 0
    for c in random_pairs["cases"]:
        if not c["overlap"] and c["oracle"] > BAND:
            assert 0 < c["separation"] <= c["oracle"] + 1e-12 * D, c
            if not c["vertex_vertex"]:
                # nearest features vertex-face or face-face: the separating axis is exact
                face_cases += 1
                assert c["separation"] == pytest.approx(c["oracle"], abs=TOL), c
    assert face_cases > 500


@pytest.mark.parametrize("n_sides", [4, 5])
@pytest.mark.parametrize("gap", [1e-3 * D, 0.3 * D])
def test_separation_of_parallel_faces_is_their_distance(n_sides, gap):
    rng = np.random.default_rng(n_sides)
    base = regular_polygon(n_sides, D)
    if n_sides == 4:
        base = rotate(base, np.pi / 4)  # faces along the axes
    apothem = -base[:, 1].min()
    below = rotate(base, np.pi) if n_sides == 5 else base  # flat face on top
    for _ in range(20):
        rotation, slide = rng.uniform(0, 2 * np.pi), rng.uniform(-0.3, 0.3) * D
        centres = np.array([[0.0, 0.0], [slide, 2 * apothem + gap]])
        detector = make_detector([rotate(below, rotation), rotate(base, rotation)])
        detector.detect(np.ascontiguousarray(rotate(centres, rotation) + 0.2), np.zeros(2), ALERT)
        separation = _narrow.pair_separation(detector.world_vertices, detector.world_normals,
                                             detector.offsets, 0, 1, 0.0)
        distance = Polygon(detector.world_vertices[:n_sides]).distance(Polygon(detector.world_vertices[n_sides:]))
        assert separation == pytest.approx(distance, abs=1e-12 * D)
        assert separation == pytest.approx(gap, abs=1e-12 * D)


def test_detected_points_of_random_pairs(random_pairs):
    contacts, positions = random_pairs["contacts"], random_pairs["positions"]
    groups = group_by_pair(contacts)
    assert all(j == i + 1 and i % 2 == 0 for i, j in groups), "a point between bodies of two different pairs"
    # the detector's flip tolerance: body i's face is kept unless j's separates more by this
    flip = 1e-9 * float(np.max(random_pairs["detector"].radii))
    for c in random_pairs["cases"]:
        rows = groups.get((c["i"], c["j"]), [])
        if c["separation"] > ALERT:
            assert not rows, c
            continue
        # overlapping, within the alert distance, or a vertex near a vertex whose
        # separating-axis gap (a lower bound of the distance) is within it
        assert 1 <= len(rows) <= 2, c
        gaps, normals = contacts.gaps[rows], contacts.normals[rows]
        np.testing.assert_allclose(np.hypot(*normals.T), 1.0, rtol=0, atol=1e-15)
        assert np.all(gaps <= ALERT)
        assert gaps.min() >= c["separation"] - flip - 1e-12 * D
        if c["overlap"]:
            # the deepest point carries the whole penetration depth (the minimum
            # translation face's foot lies on the face, so the deepest vertex is kept)
            assert gaps.min() <= c["separation"] + flip + 1e-12 * D
        if c["oracle"] > -0.25 * D:
            # outside deep overlaps (where the axis is set by the shapes, not by
            # the centres) the normal points from body 0 to body 1
            assert np.all(normals @ (positions[c["j"]] - positions[c["i"]]) > 0), c
        # arms: point - arm is the centre (one rounding of coordinates < 1 m)
        np.testing.assert_allclose(contacts.points[rows] - contacts.arms[rows, 0], positions[[c["i"]] * len(rows)],
                                   rtol=0, atol=1e-12 * D)
        np.testing.assert_allclose(contacts.points[rows] - contacts.arms[rows, 1], positions[[c["j"]] * len(rows)],
                                   rtol=0, atol=1e-12 * D)


def test_keys_identify_points(random_pairs):
    keys = random_pairs["contacts"].keys
    assert np.unique(keys).shape == keys.shape


def pressed_pair(lower, upper, overlap, slide, rotation, swap=False):
    """Bodies ``lower`` (flat face on top) and ``upper`` (lowest point above it)
    pressed by ``overlap`` along y, ``upper`` moved by ``slide`` along x, the
    whole scene rotated by ``rotation``. Returns (contacts, positions, up)."""
    top = lower[:, 1].max()
    centres = np.array([[0.0, 0.0], [slide, top - upper[:, 1].min() - overlap]])
    shapes = [rotate(lower, rotation), rotate(upper, rotation)]
    centres = rotate(centres, rotation) + [0.3, -0.1]
    if swap:
        shapes, centres = shapes[::-1], centres[::-1]
    positions = np.ascontiguousarray(centres)
    contacts = make_detector(shapes).detect(positions, np.zeros(2), ALERT)
    return contacts, positions, np.array([-np.sin(rotation), np.cos(rotation)])


def square(side):
    return rotate(regular_polygon(4, side * np.sqrt(4 / np.pi)), np.pi / 4)


@pytest.mark.parametrize("swap", [False, True])
@pytest.mark.parametrize("rotation", [0.0, 0.7, 2.9])
@pytest.mark.parametrize("slide", [0.0, 0.31 * D, -0.45 * D])
def test_face_on_face_squares_give_two_equal_points(swap, rotation, slide):
    overlap = 1e-3 * D
    contacts, positions, up = pressed_pair(square(D), square(D), overlap, slide, rotation, swap)
    assert contacts.n_contacts == 2
    # both ends of the shared face, at the same depth
    np.testing.assert_allclose(contacts.gaps, -overlap, rtol=0, atol=1e-12 * D)
    np.testing.assert_allclose(contacts.normals, [-up if swap else up] * 2, rtol=0, atol=1e-14)
    along = (contacts.points - (positions[1] if swap else positions[0])) @ np.array([up[1], -up[0]])
    expected = [max(-0.5 * D, slide - 0.5 * D), min(0.5 * D, slide + 0.5 * D)]
    np.testing.assert_allclose(np.sort(along), expected, rtol=0, atol=1e-12 * D)


@pytest.mark.parametrize("swap", [False, True])
@pytest.mark.parametrize("rotation", [0.0, 1.3])
def test_face_on_face_pentagons_give_two_equal_points(swap, rotation):
    pentagon = regular_polygon(5, D)  # flat face at the bottom
    overlap = 2e-3 * D
    contacts, _, up = pressed_pair(rotate(pentagon, np.pi), pentagon, overlap, 0.1 * D, rotation, swap)
    assert contacts.n_contacts == 2
    np.testing.assert_allclose(contacts.gaps, -overlap, rtol=0, atol=1e-12 * D)
    np.testing.assert_allclose(contacts.normals, [-up if swap else up] * 2, rtol=0, atol=1e-14)


@pytest.mark.parametrize("swap", [False, True])
@pytest.mark.parametrize("gap", [-3e-3 * D, 0.0, 0.02 * D])
def test_tilted_square_corner_on_face_gives_one_point(swap, gap):
    tilted = rotate(square(0.6 * D), np.pi / 6)
    contacts, positions, up = pressed_pair(square(2 * D), tilted, -gap, 0.2 * D, 0.0, swap)
    assert contacts.n_contacts == 1
    assert contacts.gaps[0] == pytest.approx(gap, abs=1e-12 * D)
    np.testing.assert_allclose(contacts.normals[0], -up if swap else up, atol=1e-15)
    corner = positions[0 if swap else 1] + tilted[np.argmin(tilted[:, 1])]
    # the point is midway between the corner and the face
    np.testing.assert_allclose(contacts.points[0], corner - 0.5 * gap * up, rtol=0, atol=1e-12 * D)


def test_corner_near_corner_is_detected():
    # B's lowest corner just beyond A's top-right corner: the incident edge lies
    # wholly beside the reference face, yet the bodies are closer than the alert distance
    a = square(D)
    b = rotate(square(D), 0.2)
    corner = b[np.argmin(b[:, 1])]
    offset = np.array([0.5 * D + 0.01 * D, 0.5 * D + 0.01 * D]) - corner
    positions = np.ascontiguousarray([[0.0, 0.0], offset])
    contacts = make_detector([a, b]).detect(positions, np.zeros(2), ALERT)
    distance = Polygon(a).distance(Polygon(b + offset))
    assert distance < ALERT
    assert 1 <= contacts.n_contacts <= 2
    assert contacts.gaps.min() <= distance


@pytest.mark.parametrize("i_side", ["left", "right"])
def test_periodic_arms_point_to_the_image(i_side):
    length = 20 * D
    pentagon = regular_polygon(5, D)
    near_zero, near_length = [0.3 * D, 0.0], [length - 0.6 * D, 0.05 * D]
    positions = np.ascontiguousarray([near_zero, near_length] if i_side == "left" else [near_length, near_zero])
    detector = make_detector([pentagon, rotate(pentagon, 0.4)], periodic_length=length)
    contacts = detector.detect(positions, np.zeros(2), ALERT)
    n = contacts.n_contacts
    assert n >= 1 and np.all(contacts.bodies == [0, 1])
    # the image of body 1 next to body 0
    image = positions[1] + [-length if i_side == "left" else length, 0.0]
    np.testing.assert_allclose(contacts.points - contacts.arms[:, 0], [positions[0]] * n, rtol=0, atol=1e-12 * D)
    np.testing.assert_allclose(contacts.points - contacts.arms[:, 1], [image] * n, rtol=0, atol=1e-12 * D)
    # the points lie between body 0 and that image: arms shorter than a bounding radius
    assert np.all(np.hypot(*contacts.arms[:, 0].T) < D)
    assert np.all(np.hypot(*contacts.arms[:, 1].T) < D)


# ---------------------------------------------------------------- walls
@pytest.mark.parametrize("height", [-2e-3 * D, 0.0, 0.01 * D])
@pytest.mark.parametrize("tilt", [0.0, 0.35])
def test_pentagon_on_wall(height, tilt):
    pentagon = regular_polygon(5, D)  # flat face down
    circumradius = np.hypot(*pentagon[0])
    apothem = -pentagon[:, 1].min()
    wall_point, wall_normal = np.array([0.1 * D, -0.2 * D]), np.array([-np.sin(tilt), np.cos(tilt)])
    for down, expected_points in (("face", 2), ("vertex", 1)):
        angle = tilt + (0.0 if down == "face" else np.pi)
        reach = apothem if down == "face" else circumradius
        positions = np.ascontiguousarray([wall_point + (reach + height) * wall_normal])
        detector = make_detector([pentagon], walls=([wall_point], [wall_normal]))
        contacts = detector.detect(positions, np.array([angle]), ALERT)
        assert contacts.n_contacts == expected_points
        vertices = positions[0] + rotate(pentagon, angle)
        heights = (vertices - wall_point) @ wall_normal
        lowest = np.sort(heights)[:expected_points]
        np.testing.assert_allclose(np.sort(contacts.gaps), lowest, rtol=0, atol=1e-12 * D)
        np.testing.assert_allclose(contacts.gaps, height, rtol=0, atol=1e-12 * D)
        np.testing.assert_array_equal(contacts.bodies, [[-1, 0]] * expected_points)
        np.testing.assert_allclose(contacts.normals, [wall_normal] * expected_points, atol=1e-15)
        np.testing.assert_array_equal(contacts.arms[:, 0], 0.0)
        np.testing.assert_allclose(contacts.points - contacts.arms[:, 1], positions[[0] * expected_points],
                                   rtol=0, atol=1e-15)
        # midway between the vertex and the wall line
        on_wall = (contacts.points - wall_point) @ wall_normal
        np.testing.assert_allclose(on_wall, 0.5 * contacts.gaps, rtol=0, atol=1e-12 * D)


def random_bodies_at_walls(wall_contact_points):
    """300 random bodies 10 d apart between two walls, their contacts and world vertices."""
    rng = np.random.default_rng(11)
    shapes = [random_shape(rng, rng.integers(3)) for _ in range(300)]
    wall_points = np.array([[0.0, 0.0], [0.0, 3 * D]])
    wall_normals = np.array([[0.0, 1.0], [np.sin(0.2), -np.cos(0.2)]])
    detector = make_detector(shapes, walls=(wall_points, wall_normals), wall_contact_points=wall_contact_points)
    # bodies 10 d apart along x: they meet the walls, not each other
    positions = np.ascontiguousarray(np.column_stack((10 * D * np.arange(300), rng.uniform(0, 3 * D, 300))))
    angles = rng.uniform(0, 2 * np.pi, 300)
    contacts = detector.detect(positions, angles, ALERT)
    assert np.all(contacts.bodies[:, 0] < 0), "bodies far apart: only wall contacts"
    vertices = [positions[b] + rotate(shape, angles[b]) for b, shape in enumerate(shapes)]
    return contacts, positions, vertices, wall_points, wall_normals


def test_random_bodies_on_walls_against_vertex_heights():
    contacts, _, vertices, wall_points, wall_normals = random_bodies_at_walls("all")
    found = {key: sorted(contacts.gaps[rows]) for key, rows in group_by_pair(contacts).items()}
    expected = {}
    for b, corners in enumerate(vertices):
        for w in range(2):
            heights = (corners - wall_points[w]) @ wall_normals[w]
            if np.any(heights <= ALERT):
                expected[(-1 - w, b)] = sorted(heights[heights <= ALERT])
    assert len(expected) > 20
    assert found.keys() == expected.keys()
    for key in expected:
        np.testing.assert_allclose(found[key], expected[key], rtol=0, atol=1e-12 * D)


def test_two_lowest_wall_points_against_lmgc90s_rule():
    """LMGC90's polygon-line contact, brute force: of the vertices on the wall's side of the
    centre, the two lowest within the alert, each point at its vertex."""
    contacts, positions, vertices, wall_points, wall_normals = random_bodies_at_walls("two-lowest")
    groups = group_by_pair(contacts)
    expected = {}
    for b, corners in enumerate(vertices):
        for w in range(2):
            heights = (corners - wall_points[w]) @ wall_normals[w]
            below = (corners - positions[b]) @ wall_normals[w] < 0
            kept = np.flatnonzero(below & (heights <= ALERT))
            if kept.size:
                expected[(-1 - w, b)] = kept[np.argsort(heights[kept])][:2]
    assert sum(len(k) == 2 for k in expected.values()) > 10
    assert groups.keys() == expected.keys()
    for (wall, b), kept in expected.items():
        rows = groups[(wall, b)]
        w = -1 - wall
        order = np.argsort(contacts.gaps[rows])
        np.testing.assert_allclose(contacts.points[rows][order], vertices[b][kept], rtol=0, atol=1e-15)
        np.testing.assert_allclose(contacts.gaps[rows][order], (vertices[b][kept] - wall_points[w]) @ wall_normals[w],
                                   rtol=0, atol=1e-12 * D)
        np.testing.assert_allclose(contacts.arms[rows, 1][order], vertices[b][kept] - positions[b], rtol=0, atol=1e-15)


def test_a_pentagon_on_its_vertex_has_three_points_in_the_alert_but_two_lowest_keeps_two():
    """An elongated pentagon (factor 1.5, vertex 0 on the minor axis) standing on a vertex, turned
    0.02 rad, has both neighbours of that vertex within a letter-era alert (0.36 d) of the line,
    at 0.31 and 0.34 d: "all" gives three points, "two-lowest" the vertex and its lower neighbour."""
    pentagon = elliptic_polygon(5, 1.5, D, vertex_axis="minor")
    angle = np.pi + 0.02
    standing = rotate(pentagon, angle)
    position = np.ascontiguousarray([[0.0, -standing[:, 1].min()]])
    heights = np.sort(standing[:, 1] - standing[:, 1].min())
    assert heights[1] < heights[2] < 0.36 * D < heights[3], "the scene: three vertices within the alert"
    for rule, expected in (("all", 3), ("two-lowest", 2)):
        detector = make_detector([pentagon], walls=([[0.0, 0.0]], [[0.0, 1.0]]), wall_contact_points=rule)
        contacts = detector.detect(position, np.array([angle]), 0.36 * D)
        assert contacts.n_contacts == expected
        np.testing.assert_allclose(np.sort(contacts.gaps), heights[:expected], rtol=0, atol=1e-12 * D)


# ----------------------------------------------------------- broad phase
def brute_force_pairs(positions, radii, margin, period, velocities=None, horizon=0.0):
    """Every pair (i < j, x shift of j) within r_i + r_j + max(margin, horizon w_ij), by NumPy."""
    velocities = np.zeros((positions.shape[0], 3)) if velocities is None else velocities
    dx = positions[None, :, 0] - positions[:, None, 0]
    shift = -period * np.round(dx / period) if period else np.zeros_like(dx)
    dy = positions[None, :, 1] - positions[:, None, 1]
    closing = (np.hypot(velocities[None, :, 0] - velocities[:, None, 0], velocities[None, :, 1] - velocities[:, None, 1])
               + (np.abs(velocities[:, 2]) * radii)[:, None] + (np.abs(velocities[:, 2]) * radii)[None, :])
    reach = radii[:, None] + radii[None, :] + np.maximum(margin, horizon * closing)
    i, j = np.nonzero(np.triu((dx + shift) ** 2 + dy**2 <= reach**2, k=1))
    return {(int(a), int(b), float(s)) for a, b, s in zip(i, j, shift[i, j])}


def broad_phase(positions, radii, cell, margin, period, capacity=None, velocities=None, horizon=0.0):
    n_cells = _broad.grid_cells(positions, cell, period)
    n = positions.shape[0]
    velocities = np.zeros((n, 3)) if velocities is None else velocities
    capacity = capacity or 8 * n
    pairs, shifts, alerts = np.empty((capacity, 2), dtype=np.int64), np.empty(capacity), np.empty(capacity)
    count = _broad.cell_pairs(positions, radii, velocities, cell, margin, horizon, period, np.empty(n, dtype=np.int64),
                              np.empty(n_cells + 1, dtype=np.int64), np.empty(n, dtype=np.int64), pairs, shifts,
                              alerts)
    return count, pairs[:min(count, capacity)], shifts[:min(count, capacity)]


@pytest.mark.parametrize("period", [0.0, 24 * D])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_cell_pairs_equal_brute_force(period, seed):
    rng = np.random.default_rng(seed)
    n = 300
    shapes = [random_shape(rng, rng.integers(3)) for _ in range(n)]
    radii = np.array([np.hypot(*s.T).max() for s in shapes])
    margin = 0.05 * D
    width = period or 24 * D
    positions = np.column_stack((rng.uniform(0, width, n), rng.uniform(0, 12 * D, n)))
    # bodies on the edges of the period, where the cell index is clamped
    positions[:4, 0] = [0.0, np.nextafter(width, 0), 0.5 * radii[2], width - 0.5 * radii[3]]
    positions = np.ascontiguousarray(positions)
    expected = brute_force_pairs(positions, radii, margin, period)
    if period:
        assert sum(s > 0 for _, _, s in expected) > 5 and sum(s < 0 for _, _, s in expected) > 5
    for cell in (2 * radii.max() + margin, 3.1 * radii.max()):
        count, pairs, shifts = broad_phase(positions, radii, cell, margin, period)
        assert np.all(pairs[:, 0] < pairs[:, 1])
        found = {(int(a), int(b), float(s)) for (a, b), s in zip(pairs, shifts)}
        assert count == len(found), "a pair was reported twice"
        assert found == expected


def brute_force_images(positions, radii, margin, period, velocities, horizon):
    """Every pair (i < j) and image of j (x shift -L, 0 or L) within r_i + r_j + max(margin, horizon w_ij)."""
    found = set()
    for shift in (-period, 0.0, period):
        shifted = positions + [shift, 0.0]
        for i in range(positions.shape[0]):
            for j in range(i + 1, positions.shape[0]):
                closing = (np.hypot(*(velocities[j, :2] - velocities[i, :2]))
                           + abs(velocities[i, 2]) * radii[i] + abs(velocities[j, 2]) * radii[j])
                reach = radii[i] + radii[j] + max(margin, horizon * closing)
                if np.sum((shifted[j] - positions[i]) ** 2) <= reach**2:
                    found.add((i, j, float(shift)))
    return found


@pytest.mark.parametrize("cells_across", [2.5, 1.5, 1.0])
def test_cell_pairs_in_a_period_narrower_than_three_cells_find_every_image(cells_across):
    # a fast, spinning bed in a period of 5 d, its velocities scaled so that the widest
    # alert fills 0.95 of a cell: fewer than three cells fit across the period and the grid
    # becomes one column that visits the images j - L, j and j + L; at one cell across,
    # fast pairs reach past half the period and meet two images of the other grain
    rng = np.random.default_rng(7)
    n, period, horizon = 60, 5 * D, 2e-4
    radii = rng.uniform(0.45, 0.55, n) * D
    positions = np.ascontiguousarray(np.column_stack((rng.uniform(0, period, n), rng.uniform(0, 8 * D, n))))
    velocities = np.column_stack((rng.normal(0, 1.0, n), rng.normal(0, 1.0, n), rng.normal(0, 300.0, n)))
    closing = (np.hypot(*(velocities[None, :, :2] - velocities[:, None, :2]).transpose(2, 0, 1))
               + (np.abs(velocities[:, 2]) * radii)[:, None] + (np.abs(velocities[:, 2]) * radii)[None, :])
    cell = period / cells_across
    velocities *= (0.95 * cell - 2 * radii.max()) / (horizon * closing.max())
    expected = brute_force_images(positions, radii, ALERT, period, velocities, horizon)
    pairs_of = [(i, j) for i, j, _ in expected]
    if cells_across == 1.0:
        assert len(pairs_of) > len(set(pairs_of)), "no pair meets two images: the scene does not test them"
    count, pairs, shifts = broad_phase(positions, radii, cell, ALERT, period, capacity=40 * n, velocities=velocities,
                                       horizon=horizon)
    found = {(int(a), int(b), float(s)) for (a, b), s in zip(pairs, shifts)}
    assert count == len(found) and found == expected


def test_a_cell_wider_than_the_period_is_refused():
    detector = make_detector([square(D), square(D)], periodic_length=5 * D)
    positions = np.ascontiguousarray([[D, 0.0], [3 * D, 0.0]])
    with pytest.raises(FloatingPointError, match="past the periodic length"):
        detector.detect(positions, np.zeros(2), 6 * D)


@pytest.mark.parametrize("seed", [5, 6])
def test_pair_alerts_follow_relative_velocity_in_a_sheared_bed(seed):
    # a bed sheared at 2000 1/s over 12 d, moving at 8 m/s as a whole, with
    # 1 m/s fluctuations and spins: the cell grid the detector sizes from the
    # layered flow must hold every pair that can close within the horizon
    rng = np.random.default_rng(seed)
    n, period, horizon = 400, 24 * D, 2e-4
    shapes = [random_shape(rng, rng.integers(2)) for _ in range(n)]
    radii = np.array([np.hypot(*s.T).max() for s in shapes])
    positions = np.ascontiguousarray(np.column_stack((rng.uniform(0, period, n), rng.uniform(0, 12 * D, n))))
    velocities = np.column_stack((8.0 + 2000.0 * positions[:, 1] + rng.normal(0, 1.0, n),
                                  rng.normal(0, 1.0, n), rng.normal(0, 1000.0, n)))
    detector = make_detector(shapes, periodic_length=period)
    cell = detector.cell_size(positions, velocities, ALERT, horizon)
    # the relative motion a caller already has gives the same cell
    motion = relative_motion(positions, velocities, radii, layer=2 * radii.max())
    assert detector.cell_size(positions, velocities, ALERT, horizon, motion) == cell
    assert cell > 2 * radii.max() + 2 * ALERT  # the velocities widen some alerts
    count, pairs, shifts = broad_phase(positions, radii, cell, ALERT, period, capacity=40 * n, velocities=velocities,
                                       horizon=horizon)
    found = {(int(a), int(b), float(s)) for (a, b), s in zip(pairs, shifts)}
    expected = brute_force_pairs(positions, radii, ALERT, period, velocities, horizon)
    assert len(expected) > len(brute_force_pairs(positions, radii, ALERT, period)) + 50
    assert count == len(found) and found == expected
    # a uniform velocity changes nothing
    boosted = velocities + [30.0, -5.0, 0.0]
    assert detector.cell_size(positions, boosted, ALERT, horizon) == pytest.approx(cell, rel=1e-12)
    _, pairs_b, shifts_b = broad_phase(positions, radii, cell, ALERT, period, capacity=40 * n, velocities=boosted,
                                       horizon=horizon)
    assert {(int(a), int(b), float(s)) for (a, b), s in zip(pairs_b, shifts_b)} == found


def test_wall_alert_follows_the_normal_velocity():
    # a square 0.1 D above the base: kept when it falls at 0.1 D per horizon, not
    # when it slides along the wall at any speed
    detector = make_detector([square(D)], walls=([[0.0, 0.0]], [[0.0, 1.0]]))
    positions = np.array([[0.0, 0.6 * D]])
    horizon = 1e-4
    for velocity, kept in (((0.0, -1.01 * D / horizon, 0.0), True), ((50.0, 0.0, 0.0), False),
                           ((0.0, -0.99 * D / horizon, 0.0), False)):
        contacts = detector.detect(positions, np.zeros(1), ALERT, velocities=np.array([velocity]) * [1, 0.1, 1],
                                   horizon=horizon)
        assert (contacts.n_contacts == 2) == kept, velocity


def test_cell_pairs_report_overflow():
    rng = np.random.default_rng(4)
    positions = np.ascontiguousarray(rng.uniform(0, 10 * D, (300, 2)))
    radii = np.full(300, 0.5 * D)
    expected = brute_force_pairs(positions, radii, 0.0, 0.0)
    count, pairs, shifts = broad_phase(positions, radii, D, 0.0, 0.0, capacity=10)
    assert count == len(expected)
    assert {(int(a), int(b), float(s)) for (a, b), s in zip(pairs, shifts)} <= expected


@pytest.mark.parametrize("seed", [0, 1])
def test_detector_finds_pairs_across_the_period(seed):
    # two squares side by side, one just right of x = 0 and one just left of x = L:
    # they face each other only through the periodic boundary
    length, side = 10 * D, D
    rng = np.random.default_rng(seed)
    detector = make_detector([square(side), square(side)], periodic_length=length)
    n_touching = 0
    for _ in range(50):
        gap = rng.uniform(-0.01, 0.1) * D
        x = rng.uniform(0.0, 0.5 * side)
        positions = np.ascontiguousarray([[x, 0.0], [(x - side - gap) % length, rng.uniform(-0.3, 0.3) * side]])
        contacts = detector.detect(positions, np.zeros(2), ALERT)
        if gap <= ALERT:
            n_touching += 1
            assert contacts.n_contacts == 2
            np.testing.assert_allclose(contacts.gaps, gap, rtol=0, atol=1e-12 * D)
            np.testing.assert_allclose(contacts.normals, [[-1.0, 0.0]] * 2, atol=1e-15)
            np.testing.assert_allclose(contacts.points - contacts.arms[:, 1], [positions[1] - [length, 0.0]] * 2,
                                       rtol=0, atol=1e-12 * D)
        else:
            assert contacts.n_contacts == 0
    assert 0 < n_touching < 50
