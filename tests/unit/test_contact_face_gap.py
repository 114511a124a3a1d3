"""The gap of a face point whose incident edge reaches past the reference face: the clipped
point's (the package) or its incident vertex's (LMGC90's shadow overlap), on a square hanging
over the end of a larger one."""
import math

import numpy as np
import pytest

from granular_slip.contact import ContactDetector

MM = 1e-3
TILT = math.radians(5.0)
G0 = 0.01 * MM  # gap of the small square's lowest vertex above the large one's top face [m]


def _squares():
    """A 4 mm square at the origin and a 1 mm square tilted by TILT whose bottom edge starts
    G0 above the large square's top face, 0.1 mm before its end, and rises past it."""
    large = 2 * MM * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
    small = 0.5 * MM * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
    c, s = math.cos(TILT), math.sin(TILT)
    corner = np.array([c * small[0, 0] - s * small[0, 1], s * small[0, 0] + c * small[0, 1]])
    centre = np.array([1.9 * MM, 2 * MM + G0]) - corner
    vertices = np.concatenate((large, small))
    offsets = np.array([0, 4, 8], dtype=np.int64)
    positions = np.array([[0.0, 0.0], centre])
    return vertices, offsets, positions, np.array([0.0, TILT])


def _gaps(face_gap, alert):
    vertices, offsets, positions, angles = _squares()
    detector = ContactDetector(vertices, offsets, np.zeros((0, 2)), np.zeros((0, 2)), None, face_gap)
    contacts = detector.detect(positions, angles, alert)
    assert np.allclose(np.abs(contacts.normals[:, 1]), 1.0)  # the large square's top face is the reference
    return np.sort(contacts.gaps)


CLIPPED = G0 + 0.1 * MM * math.tan(TILT)  # the rising edge clipped at the face's end, x = 2 mm
VERTEX = G0 + 1 * MM * math.sin(TILT)  # the edge's far vertex, past the face's end


@pytest.mark.parametrize("face_gap, alert, expected", [
    ("clipped", 0.05 * MM, [G0, CLIPPED]),
    ("vertex", 0.05 * MM, [G0]),  # the far vertex is beyond the alert: one point
    ("clipped", 0.2 * MM, [G0, CLIPPED]),
    ("vertex", 0.2 * MM, [G0, VERTEX]),
])
def test_a_clipped_point_takes_the_gap_the_setting_names(face_gap, alert, expected):
    np.testing.assert_allclose(_gaps(face_gap, alert), expected, rtol=1e-9)
