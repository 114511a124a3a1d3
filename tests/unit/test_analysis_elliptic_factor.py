"""The rule choosing the elongated grain's elliptic factor, on synthetic bands with known answers."""
import math

import pytest

from granular_slip.analysis.elliptic_factor import (CHECK_TOLERANCE_A, FULL_SERIES_POINTS, TARGET_RATIO, choose,
                                                    interpolated_factor, ratio_interval, step_check)


def test_the_ratio_interval_adds_log_half_widths_in_quadrature():
    # A = 2 [1, 4] and A_regular = 4 [2, 8]: both log half-widths are ln 2
    low, high = ratio_interval(2.0, (1.0, 4.0), 4.0, (2.0, 8.0))
    assert low == pytest.approx(0.5 * 2 ** -math.sqrt(2), rel=1e-12)
    assert high == pytest.approx(0.5 * 2 ** math.sqrt(2), rel=1e-12)
    # an exact regular A leaves the elongated interval alone, scaled
    assert ratio_interval(2.0, (1.5, 3.0), 4.0, (4.0, 4.0)) == pytest.approx((0.375, 0.75), rel=1e-12)


def band_of(ratios, n_points=4, width=0.1):
    """Band entries of the given {factor: ratio}, each interval ratio (1 -+ width)."""
    return [{"elliptic_factor": f, "n_points": n_points, "ratio": r, "ratio_ci": [r * (1 - width), r * (1 + width)],
             "A": 4.6 * r, "B": 0.3} for f, r in ratios.items()]


def test_the_crossing_interpolates_ln_ratio_linearly_between_the_bracketing_factors():
    # ratio = exp(-10 (f - 1)): ln ratio is linear in f, so the interpolation is exact
    ratios = {f: math.exp(-10 * (f - 1.0)) for f in (1.2, 1.0, 1.1, 1.05)}  # any order
    expected = 1.0 - math.log(TARGET_RATIO) / 10
    assert interpolated_factor(band_of(ratios)) == pytest.approx(expected, rel=1e-12)
    # a band that never reaches the target has no crossing; a factor without a law is skipped
    assert interpolated_factor(band_of({1.05: 0.9, 1.1: 0.8})) is None
    band = band_of({1.1: 0.8, 1.2: 0.3}) + [{"elliptic_factor": 1.15, "n_points": 2, "ratio": None, "ratio_ci": None}]
    assert 1.1 < interpolated_factor(band) < 1.2


def test_the_full_series_is_chosen_when_its_interval_holds_the_target():
    band = band_of({1.15: 0.68, 1.2: 0.38})
    band.append({**band_of({1.175: 0.50})[0], "n_points": FULL_SERIES_POINTS})  # 0.45-0.55 holds 0.520
    choice = choose(band, 1.175)
    assert choice["elliptic_factor"] == 1.175 and choice["holds_target"]
    assert choice["miss"] == pytest.approx(0.50 - TARGET_RATIO)


def test_the_nearest_ratio_is_chosen_when_the_full_series_misses_or_is_short():
    band = band_of({1.15: 0.68, 1.2: 0.38})
    band.append({**band_of({1.175: 0.60})[0], "n_points": FULL_SERIES_POINTS})  # 0.54-0.66 misses
    missed = choose(band, 1.175)
    assert missed["elliptic_factor"] == 1.175 and not missed["holds_target"]
    assert "misses" in missed["how"]
    short = choose(band_of({1.15: 0.68, 1.175: 0.53, 1.2: 0.38}), 1.175)  # 4 points: no full series
    assert short["elliptic_factor"] == 1.175 and "no full series" in short["how"]


def fit(A, B, n_points=4):
    return {"n_points": n_points, "A": A, "A_ci": [0.9 * A, 1.1 * A], "B": B, "B_ci": [B - 0.05, B + 0.05]}


@pytest.mark.parametrize("change, holds", [(CHECK_TOLERANCE_A * 0.5, True), (CHECK_TOLERANCE_A * 3, False)])
def test_the_check_at_the_fine_step_compares_the_ratio_and_b(change, holds):
    chosen = {"elliptic_factor": 1.175, "A": 2.4, "ratio": 0.52, "ratio_ci": [0.5, 0.54], "B": 0.4}
    regular, elongated = fit(4.0, 0.3), fit(4.0 * 0.52 * (1 + change), 0.42)
    check = step_check(chosen, regular, elongated)
    assert check["state"] == "complete" and check["holds"] is holds
    assert check["ratio_change"] == pytest.approx(change, rel=1e-12)
    assert step_check(chosen, regular, fit(4.0 * 0.52, 0.5))["holds"] is False  # B moved by 0.1
    partial = step_check(chosen, None, fit(2.4 * (1 + change), 0.4))
    assert partial["state"].startswith("partial") and partial["holds"] is holds
    assert step_check(chosen, regular, None) == {"state": "not run"}
