"""The shear-rate exponent: free surface at half the bulk solid fraction, exact power laws recovered."""
import doctest

import numpy as np
import pytest

from granular_slip.analysis import shear as module_under_test
from granular_slip.analysis.shear import SHEAR_RATE_DEFINITIONS, free_surface, shear_rate_exponent, wall_shear_rates

Y = np.arange(0.5, 45.0)


def _phi(surface, bulk=0.73, wall=0.68):
    """A bulk solid fraction with a wall dip and a linear drop to zero over 2 d around ``surface``."""
    phi = np.clip(bulk * (surface + 1.0 - Y) / 2.0, 0.0, bulk)
    phi[0] = wall
    return phi


@pytest.mark.parametrize("surface", [20.0, 30.3, 33.24, 40.0])
def test_surface_at_half_the_bulk_fraction(surface):
    assert free_surface(Y, _phi(surface)) == pytest.approx(surface, abs=1e-12)


@pytest.mark.parametrize("exponent, surface", [(0.5, 33.24), (0.33, 30.3), (1.0, 25.0), (1.5, 40.0)])
def test_power_law_recovered(exponent, surface):
    rate = 11.0 * np.clip(surface - Y, 0.0, None) ** exponent
    rate[Y > surface] = np.nan
    fit = shear_rate_exponent(Y, _phi(surface), rate)
    assert fit.exponent == pytest.approx(exponent, abs=1e-9)
    assert fit.prefactor == pytest.approx(11.0, rel=1e-9)
    # slabs at y = 3.5 ... surface - 5
    assert fit.n_slabs == np.count_nonzero((Y >= 3.0) & (Y <= surface - 5.0))


def test_wall_and_surface_layers_do_not_enter():
    surface = 30.0
    rate = 7.0 * np.clip(surface - Y, 0.0, None) ** 0.5
    disturbed = rate.copy()
    disturbed[Y < 3.0] *= 0.5            # the wall layer shears less
    disturbed[Y > surface - 5.0] = 40.0  # the dilute surface layer keeps shearing
    assert shear_rate_exponent(Y, _phi(surface), disturbed).exponent == pytest.approx(0.5, abs=1e-9)
    assert shear_rate_exponent(Y, _phi(surface), disturbed, wall_band=0.0).exponent != pytest.approx(0.5, abs=1e-3)


def test_noise_moves_the_exponent_by_its_statistical_error():
    rng = np.random.default_rng(3)
    surface = 33.0
    rate = 7.0 * np.clip(surface - Y, 0.0, None) ** 0.5 * (1 + 0.03 * rng.standard_normal(Y.size))
    # 3 % scatter on 25 slabs whose log(h - y) spans ~2.2: standard error of the slope ~0.01
    assert shear_rate_exponent(Y, _phi(surface), rate).exponent == pytest.approx(0.5, abs=0.04)


def test_bad_input_rejected():
    with pytest.raises(ValueError, match="no slab holds grains"):
        free_surface(Y, np.zeros_like(Y))
    with pytest.raises(ValueError, match="1-D of one length"):
        free_surface(Y, _phi(30.0)[:-1])
    with pytest.raises(ValueError, match="wall_band and surface_band must be >= 0"):
        shear_rate_exponent(Y, _phi(30.0), np.ones_like(Y), wall_band=-1.0)
    with pytest.raises(ValueError, match="at least 4 are needed"):
        shear_rate_exponent(Y, _phi(10.0), np.ones_like(Y))


def test_docstring_examples_run():
    result = doctest.testmod(module_under_test)
    assert result.attempted > 0 and result.failed == 0


def test_wall_shear_rates_of_a_linear_profile_all_equal_its_slope():
    d, slip, rate = 1e-3, 0.3, 40.0
    y = Y * d
    phi = _phi(30.0)
    velocity = np.where(phi > 0, slip + rate * y, np.nan)  # empty slabs above the bed carry no velocity
    rates = wall_shear_rates(y, velocity, phi, slip, d)
    assert sorted(rates) == sorted([*SHEAR_RATE_DEFINITIONS, "depth average"])
    for name, value in rates.items():
        assert value == pytest.approx(rate, rel=1e-9), name


def test_wall_shear_rates_tell_a_sheared_first_layer_apart():
    # faster shear in the first layer than above: the bands that hold it see more of it
    d, slip = 1e-3, 0.3
    y = Y * d
    phi = _phi(30.0)
    velocity = np.where(phi > 0, slip + 40.0 * y + 0.02 * (y > d), np.nan)
    rates = wall_shear_rates(y, velocity, phi, slip, d)
    assert rates["layers 2-4"] == pytest.approx(40.0, rel=1e-9)
    assert rates["layers 1-2"] == pytest.approx(40.0 + 0.02 / d, rel=1e-9)
    assert 40.0 < rates["layers 1-4"] < rates["layers 1-2"]
