"""The readings of the rolling and sliding parts of the base slip: analytic cases on hand-built frames."""
import dataclasses
import math

import numpy as np
import pytest

from granular_slip.analysis.rolling_readings import ROLLING_READINGS, rolling_readings
from granular_slip.sampling.synthetic import make_frame

SIDE = 1e-3  # square grains [m]
DIAMETER = math.sqrt(4.0 / math.pi) * SIDE  # their area-equivalent diameter [m]
PER_GRAIN = ("touching_signed", "touching_abs", "slab_signed", "slab_abs")


def _frame(heights, velocities_x, omegas, contacts, *, sides=None):
    """Squares 5 mm apart along x, centres at ``heights`` above the base y = 0 [m].

    ``contacts`` holds ``(grain, dx, r_n)``: a base contact at ``(x_grain + dx, 0)`` of normal impulse r_n.
    """
    n = len(heights)
    sides = [SIDE] * n if sides is None else sides
    xs = 5e-3 * (np.arange(n) + 0.5)
    return make_frame(
        shapes=[0.5 * side * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) for side in sides],
        positions=np.column_stack((xs, heights)), density=2500.0, periodic_length=5e-3 * n, dt=1e-4,
        velocities=np.column_stack((velocities_x, np.zeros(n))), omegas=omegas,
        contact_bodies=[(-1, grain) for grain, _, _ in contacts],
        contact_points=[(xs[grain] + dx, 0.0) for grain, dx, _ in contacts],
        contact_normals=[(0.0, 1.0)] * len(contacts), contact_impulses=[(r_n, 0.0) for _, _, r_n in contacts],
    )


def test_the_readings_are_documented():
    assert list(rolling_readings([_frame([0.5 * DIAMETER], [0.1], [-1.0], [(0, 0.0, 1e-6)])])) == list(ROLLING_READINGS)


def test_rolling_without_sliding_has_no_sliding_part():
    omegas = np.array([-30.0, -50.0, -10.0])
    frame = _frame([0.5 * DIAMETER] * 3, np.zeros(3), omegas, [(k, 0.0, 1e-6) for k in range(3)])
    frame = dataclasses.replace(frame, velocities=np.column_stack((-0.5 * omegas * frame.diameters, np.zeros(3))))
    results = rolling_readings([frame])
    for key in PER_GRAIN:  # the same sums of the same terms: exactly zero
        assert results[key]["v_sliding"] == 0.0
        assert results[key]["v_rolling"] == pytest.approx(15.0 * DIAMETER, rel=1e-12)
        assert results[key]["ratio"] == math.inf and math.isnan(results[key]["ratio_se"])
    for key in ("touching_contact", "profile"):  # the contact points lie d/2 below the centres; one diameter
        assert results[key]["v_sliding"] == pytest.approx(0.0, abs=1e-15)


def test_sliding_without_rotation_has_no_rolling_part():
    frame = _frame([0.5 * DIAMETER] * 2, [0.3, 0.5], [0.0, 0.0], [(0, 0.0, 1e-6), (1, 0.0, 1e-6)])
    for key, result in rolling_readings([frame]).items():
        assert result["v_rolling"] == 0.0 and result["ratio"] == 0.0, key
        assert result["v_sliding"] == pytest.approx(0.4, rel=1e-15) == result["v_slip"]


def test_two_grains_with_known_parts():
    # Grain 1 stands on two points; contact points lie h below the centres.
    heights = np.array([0.4, 0.45]) * DIAMETER
    frame = _frame(heights, [1.0, 0.4], [-400.0, 200.0], [(0, 0.0, 1e-6), (1, -1e-4, 1e-6), (1, 1e-4, 2e-6)])
    d = frame.diameters[0]
    results = rolling_readings([frame])
    expected = {  # (v_rolling, v_sliding)
        "touching_signed": (50.0 * d, 0.7 - 50.0 * d),
        "touching_abs": (150.0 * d, 0.7 - 150.0 * d),
        # v_x - omega (0 - h) over the three points
        "touching_contact": (50.0 * d, (1.0 - 400.0 * heights[0] + 2 * (0.4 + 200.0 * heights[1])) / 3),
        "slab_signed": (50.0 * d, 0.7 - 50.0 * d),
        "slab_abs": (150.0 * d, 0.7 - 150.0 * d),
        "profile": (50.0 * d, 0.7 - 50.0 * d),
    }
    for key, (v_rolling, v_sliding) in expected.items():
        assert results[key]["v_slip"] == pytest.approx(0.7, abs=1e-12)
        assert results[key]["v_rolling"] == pytest.approx(v_rolling, abs=1e-12)
        assert results[key]["v_sliding"] == pytest.approx(v_sliding, abs=1e-12)
        assert results[key]["ratio"] == pytest.approx(v_rolling / v_sliding, abs=1e-12)
        assert results[key]["n_frames"] == 1 and math.isnan(results[key]["v_slip_se"])


def test_signed_and_absolute_spin_differ_when_omega_changes_sign():
    frame = _frame([0.5 * DIAMETER] * 2, [0.2, 0.2], [300.0, -300.0], [(0, 0.0, 1e-6), (1, 0.0, 1e-6)])
    results = rolling_readings([frame])
    d = frame.diameters[0]
    for grains in ("touching", "slab"):
        assert results[f"{grains}_signed"]["v_rolling"] == pytest.approx(0.0, abs=1e-15)
        assert results[f"{grains}_abs"]["v_rolling"] == pytest.approx(150.0 * d, rel=1e-12)


def test_the_profile_weights_by_mass():
    # Masses 1 : 4; both centres in the first slab, below the mass-weighted mean diameter.
    frame = _frame([0.5e-3, 1.0e-3], [1.0, 0.5], [-100.0, -200.0], [(0, 0.0, 1e-6), (1, 0.0, 1e-6)],
                   sides=[SIDE, 2 * SIDE])
    results = rolling_readings([frame])
    d_mean = (frame.diameters[0] + 4 * frame.diameters[1]) / 5
    assert results["slab_signed"]["v_slip"] == pytest.approx(0.75, abs=1e-12)
    assert results["profile"]["v_slip"] == pytest.approx(0.6, abs=1e-12)
    plain_rolling = 0.5 * (50.0 * frame.diameters[0] + 100.0 * frame.diameters[1])
    assert results["slab_signed"]["v_rolling"] == pytest.approx(plain_rolling, abs=1e-12)
    assert results["profile"]["v_rolling"] == pytest.approx(90.0 * d_mean, abs=1e-12)


def test_grains_above_the_slab_and_off_the_base_are_left_out():
    # Grain 2 lies high above; grain 3 lies above the slab on a base contact that does not press.
    heights = np.array([0.5, 0.5, 3.0, 1.5]) * DIAMETER
    velocities, omegas = np.array([0.3, 0.5, 9.0, 7.0]), np.array([-100.0, 50.0, 900.0, -700.0])
    contacts = [(0, 0.0, 1e-6), (1, 0.0, 1e-6), (3, 0.0, 0.0)]

    def window(n_grains):
        return [_frame(heights[:n_grains], velocities[:n_grains] + shift, omegas[:n_grains] * (1 + shift),
                       contacts[:n_grains]) for shift in (0.0, 0.1)]

    with_them, without = rolling_readings(window(4)), rolling_readings(window(2))
    for key in ROLLING_READINGS:
        assert with_them[key] == pytest.approx(without[key], rel=1e-14, abs=1e-15), key


def test_means_and_errors_over_frames():
    # Frame 1: rolling 0.1, sliding 0.1; frame 2: rolling 0.1, sliding 0.3. Ratio of the means 0.5.
    frames = [_frame([0.5 * DIAMETER], [v_x], [0.0], [(0, 0.0, 1e-6)]) for v_x in (0.2, 0.4)]
    frames = [dataclasses.replace(frame, omegas=-0.2 / frame.diameters) for frame in frames]
    result = rolling_readings(frames)["touching_signed"]
    assert result["n_frames"] == 2
    assert result["v_slip"] == pytest.approx(0.3, abs=1e-12)
    assert result["v_slip_se"] == pytest.approx(0.1, abs=1e-12)
    assert result["v_rolling"] == pytest.approx(0.1, abs=1e-12)
    assert result["v_rolling_se"] == pytest.approx(0.0, abs=1e-12)
    assert result["ratio"] == pytest.approx(0.5, abs=1e-12)
    # Delta method: std of rolling - 0.5 sliding = (0.05, -0.05) over sqrt(2), over the mean sliding 0.2.
    assert result["ratio_se"] == pytest.approx(0.25, abs=1e-12)


def test_bad_input_is_refused():
    frame = _frame([0.5 * DIAMETER], [0.1], [-1.0], [(0, 0.0, 1e-6)])
    with pytest.raises(ValueError, match="frames is empty"):
        rolling_readings([])
    with pytest.raises(ValueError, match="band must be"):
        rolling_readings([frame], band=0.0)
    with pytest.raises(ValueError, match="wall 0 must be the base"):
        rolling_readings([dataclasses.replace(frame, wall_normals=np.array([[0.0, -1.0]]))])
    with pytest.raises(ValueError, match="'touching_signed' has no grains"):
        rolling_readings([_frame([0.5 * DIAMETER], [0.1], [-1.0], [(0, 0.0, 0.0)])])
