"""The steady-state verdict of a run's series: drifts, momentum balance and the base's traction ratio."""
import math

import numpy as np
import pytest

from granular_slip.analysis.steady import MOMENTUM_BALANCE, VELOCITY_DRIFT, is_steady, steady_state

TAN = math.tan(math.radians(29.0))
T = np.linspace(0.0, 3.0, 301)
SCALES = {"velocity_scale": 0.1, "energy_scale": 1.0}


def _verdict(velocity, shear_over_normal=TAN, window=1.0):
    normal = 100.0 + 5.0 * np.sin(40 * T)  # fluctuating, as an intermittent contact force is
    return steady_state(T, velocity, 0.5 * velocity ** 2, shear_over_normal * normal, normal, window=window,
                        tan_theta=TAN, **SCALES)


def test_uniform_flow_in_balance_is_steady():
    verdict = _verdict(np.full_like(T, 1.0))
    assert verdict.steady and verdict.flowing
    assert verdict.velocity_drift == pytest.approx(0.0, abs=1e-12)
    assert verdict.traction_ratio == pytest.approx(TAN, rel=1e-12)
    assert verdict.momentum_balance_error == pytest.approx(0.0, abs=1e-12)


def test_traction_ratio_is_the_ratio_of_the_window_means():
    normal = 100.0 + 50.0 * (T > 2.5)
    shear = 0.5 * normal + 10.0 * (T > 2.5)
    verdict = steady_state(T, np.ones_like(T), np.ones_like(T), shear, normal, window=1.0, tan_theta=TAN, **SCALES)
    last = T >= 2.0 - 1e-9
    assert verdict.traction_ratio == pytest.approx(shear[last].mean() / normal[last].mean(), rel=1e-12)


def test_accelerating_flow_is_not_steady():
    # 10 % more speed over the 1 s window: twice the drift allowed
    verdict = _verdict(1.0 + 0.1 * T)
    assert verdict.velocity_drift == pytest.approx(0.1 / 1.25, rel=1e-9) and verdict.velocity_drift > VELOCITY_DRIFT
    assert not verdict.steady and verdict.flowing


def test_unbalanced_base_is_not_steady():
    verdict = _verdict(np.ones_like(T), shear_over_normal=TAN * (1 + 2 * MOMENTUM_BALANCE))
    assert verdict.momentum_balance_error == pytest.approx(2 * MOMENTUM_BALANCE, rel=1e-9)
    assert not verdict.steady


def test_bed_at_rest_is_steady_and_not_flowing():
    verdict = _verdict(np.zeros_like(T), shear_over_normal=0.2)
    assert verdict.steady and not verdict.flowing


def test_window_of_fewer_than_three_samples_is_refused():
    with pytest.raises(ValueError, match="fewer than 3 samples"):
        _verdict(np.ones_like(T), window=0.015)


@pytest.mark.parametrize("drift, bound, steady", [(0.08, VELOCITY_DRIFT, False), (0.08, 0.15, True),
                                                  (0.16, 0.15, False)])
def test_a_wider_bound_admits_a_larger_drift_and_no_more(drift, bound, steady):
    # the energy drift of a drifting flow is about twice its velocity drift (KE ~ v^2)
    assert is_steady(drift, 2 * drift * 0.99, 0.0, True, velocity_drift_bound=bound) is steady


def test_energy_drift_bound_is_twice_the_velocity_bound():
    assert is_steady(0.01, 0.29, 0.0, True, velocity_drift_bound=0.15)
    assert not is_steady(0.01, 0.31, 0.0, True, velocity_drift_bound=0.15)


def test_verdict_of_the_series_is_is_steady_of_its_measures():
    verdict = _verdict(1.0 + 0.1 * T)
    assert verdict.steady is is_steady(verdict.velocity_drift, verdict.energy_drift, verdict.momentum_balance_error,
                                       verdict.flowing)


def test_bound_must_be_positive():
    with pytest.raises(ValueError, match="velocity_drift_bound must be > 0"):
        is_steady(0.0, 0.0, 0.0, True, velocity_drift_bound=0.0)
