"""The weight on the wall slab: the expectation of a hydrostatic column, and the miss in standard errors."""
import doctest
import math

import numpy as np
import pytest

from granular_slip.analysis import stress_balance as module_under_test
from granular_slip.analysis.stress_balance import wall_slab_balance, wall_slab_weight


def test_docstring_examples_run():
    result = doctest.testmod(module_under_test)
    assert result.attempted > 0 and result.failed == 0


def test_a_uniform_column_weighs_its_depth_below_the_lowest_slab_centre():
    # phi uniform to the top: the mean of rho g cos(theta) phi (H - y) over [0, w] is at y = w / 2
    width, n, phi, rho, g, theta = 2e-3, 15, 0.8, 2500.0, 9.81, 25.0
    y = (np.arange(n) + 0.5) * width
    expected = rho * g * math.cos(math.radians(theta)) * phi * (n * width - width / 2)
    assert wall_slab_weight(y, np.full(n, phi), rho, g, theta) == pytest.approx(expected, rel=1e-14)


def test_a_single_slab_has_its_width_from_its_centre():
    assert wall_slab_weight(np.array([1e-3]), np.array([0.5]), 1000.0, 10.0, 0.0) == pytest.approx(5.0, rel=1e-14)  # 1e4 * 2e-3 * 0.25


def test_without_an_error_the_miss_is_not_a_number():
    y, phi = np.array([0.5, 1.5]), np.array([1.0, 1.0])
    stress, error = np.ones((2, 2, 2)), np.zeros((2, 2, 2))
    balance = wall_slab_balance({"y": y, "solid_fraction": phi, "stress": stress, "stress_sem": error}, 1.0, 1.0, 0.0)
    assert balance.ratio == pytest.approx(1 / 1.5, rel=1e-14)
    assert math.isnan(balance.residual)
