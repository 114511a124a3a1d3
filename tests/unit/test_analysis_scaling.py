"""The g and rho_p scaling family: selection around the base case, dimensionless wall quantities."""
import doctest
import math

import pytest

from granular_slip.analysis import scaling as module_under_test
from granular_slip.analysis.scaling import WALL_DIMENSIONS, dimensionless_wall, scaling_family

BASE = {"shape": "elongated", "elliptic_factor": 1.5, "mu_pw": 0.8, "angle_deg": 29.0, "height": 30.0,
        "gravity": 9.81, "density": 1000.0}


def _row(gravity=9.81, density=1000.0, **changes):
    """A run at (gravity, density) with the base case's dimensionless state, in SI units."""
    d = 1e-3
    row = {**BASE, "gravity": gravity, "density": density, "bed_height": 30 * d, "bed_height_over_d": 30.0,
           "slip_number": 0.56, "v_slip": 0.37 * math.sqrt(gravity * d), "gamma_dot_wall": 0.66 * math.sqrt(gravity / d),
           "inertial_number_wall": 0.16, "mu_w": 0.55, "pressure_wall": 20.0 * density * gravity * d}
    row.update(changes)
    return row


def test_same_dimensionless_state_at_every_g_and_rho():
    reference = dimensionless_wall(_row())
    for gravity, density in [(19.62, 1000.0), (98.1, 1000.0), (9.81, 5000.0), (9.81, 10000.0)]:
        values = dimensionless_wall(_row(gravity, density))
        assert values == pytest.approx(reference, rel=1e-12)
    assert set(reference) == set(WALL_DIMENSIONS)
    assert reference["v_slip"] == pytest.approx(0.37) and reference["pressure_wall"] == pytest.approx(20.0)


def test_family_is_the_base_case_and_its_g_rho_variations():
    rows = [_row(98.1), _row(density=5000.0), _row(), _row(mu_pw=0.9), _row(angle_deg=28.0),
            _row(shape="regular", elliptic_factor=1.0), _row(19.62)]
    base, others = scaling_family(rows, BASE)
    assert base is rows[2]
    assert [(row["gravity"], row["density"]) for row in others] == [(9.81, 5000.0), (19.62, 1000.0),
                                                                    (98.1, 1000.0)]
    base, others = scaling_family(rows[:2], BASE)
    assert base is None and len(others) == 2
    assert scaling_family([], BASE) == (None, [])


def test_docstring_examples_run():
    result = doctest.testmod(module_under_test)
    assert result.attempted > 0 and result.failed == 0
