"""The slip-law fit: recovery of known (A, B), bootstrap intervals, run selection, bad input."""
import doctest
import json
import math

import numpy as np
import pytest
import scipy.stats

from granular_slip.analysis import fit as module_under_test
from granular_slip.analysis.fit import (chi_square_bound, fit_runs, fit_slip_law, fit_table, partition_runs,
                                        reduced_chi_square, slip_law)
from granular_slip.campaign import PARAMETER_COLUMNS, RESULT_COLUMNS, write_rows
from granular_slip.cli import main

A_TRUE, B_TRUE = 2.2, 0.42


def _noisy(seed, n=40, noise=0.05):
    rng = np.random.default_rng(seed)
    ratio = rng.uniform(0.2, 0.9, n)
    return ratio, slip_law(ratio, A_TRUE, B_TRUE) * (1 + noise * rng.standard_normal(n))


@pytest.mark.parametrize("log_space", [False, True])
def test_exact_data_recovered(log_space):
    ratio = np.linspace(0.1, 0.95, 7)
    fit = fit_slip_law(ratio, slip_law(ratio, A_TRUE, B_TRUE), n_bootstrap=50, log_space=log_space)
    assert fit.A == pytest.approx(A_TRUE, abs=1e-8)
    assert fit.B == pytest.approx(B_TRUE, abs=1e-8)
    assert np.max(np.abs(fit.residuals)) < 1e-8
    assert fit.n_points == 7
    # every resample of exact points gives the same law back
    np.testing.assert_allclose(fit.A_ci, A_TRUE, atol=1e-8)
    np.testing.assert_allclose(fit.B_ci, B_TRUE, atol=1e-8)


@pytest.mark.parametrize("log_space", [False, True])
def test_bootstrap_interval_covers_truth_95_percent_of_the_time(log_space):
    n_sets = 60
    covered_A = covered_B = 0
    for seed in range(n_sets):
        ratio, slip = _noisy(seed)
        fit = fit_slip_law(ratio, slip, n_bootstrap=200, seed=seed, log_space=log_space)
        covered_A += fit.A_ci[0] < A_TRUE < fit.A_ci[1]
        covered_B += fit.B_ci[0] < B_TRUE < fit.B_ci[1]
        assert fit.A_ci[0] <= fit.A <= fit.A_ci[1] and fit.n_bootstrap == 200
    # binomial(60, 0.95): below 50 covered has probability < 1e-3; a biased or too narrow interval fails
    assert covered_A >= 50 and covered_B >= 50
    # 5 % noise on 40 points: the intervals are informative, not the whole axis
    assert fit.A_ci[1] - fit.A_ci[0] < 0.3 * A_TRUE
    assert fit.B_ci[1] - fit.B_ci[0] < 0.3 * B_TRUE


def test_linear_fit_minimises_linear_squares():
    ratio, slip = _noisy(7, noise=0.2)
    linear = fit_slip_law(ratio, slip, n_bootstrap=0)
    logarithmic = fit_slip_law(ratio, slip, n_bootstrap=0, log_space=True)
    assert (linear.A, linear.B) != pytest.approx((logarithmic.A, logarithmic.B), rel=1e-6)

    def squares(A, B):
        return float(np.sum((slip - slip_law(ratio, A, B)) ** 2))

    best = squares(linear.A, linear.B)
    assert best < squares(logarithmic.A, logarithmic.B)
    for dA, dB in [(1e-3, 0), (-1e-3, 0), (0, 1e-3), (0, -1e-3)]:
        assert best < squares(linear.A + dA, linear.B + dB)
    np.testing.assert_allclose(linear.residuals, slip - linear.predict(ratio))
    assert np.isnan(linear.A_ci).all() and linear.n_bootstrap == 0


def test_bootstrap_is_seeded():
    ratio, slip = _noisy(4)
    first = fit_slip_law(ratio, slip, n_bootstrap=100, seed=11)
    again = fit_slip_law(ratio, slip, n_bootstrap=100, seed=11)
    other = fit_slip_law(ratio, slip, n_bootstrap=100, seed=12)
    np.testing.assert_array_equal(first.A_ci, again.A_ci)
    assert not np.array_equal(first.A_ci, other.A_ci)


@pytest.mark.parametrize("ratio, slip, message", [
    ([0.2, 0.5], [1.0, 2.0], "at least 3 points"),
    ([0.2, 0.5, 1.0], [1.0, 2.0, 3.0], r"ratio mu_w/mu_pw must be in \(0, 1\)"),
    ([0.0, 0.5, 0.7], [1.0, 2.0, 3.0], r"must be in \(0, 1\)"),
    ([0.2, float("nan"), 0.7], [1.0, 2.0, 3.0], r"must be in \(0, 1\)"),
    ([0.2, 0.5, 0.7], [1.0, 0.0, 3.0], "slip_number must be finite and > 0"),
    ([0.2, 0.5, 0.7], [1.0, -2.0, 3.0], "slip_number must be finite and > 0"),
    ([0.2, 0.5, 0.7], [1.0, 2.0, float("inf")], "slip_number must be finite and > 0"),
    ([0.2, 0.5, 0.7], [1.0, 2.0], "1-D of one length"),
])
def test_bad_input_rejected(ratio, slip, message):
    with pytest.raises(ValueError, match=message):
        fit_slip_law(ratio, slip)


def test_negative_bootstrap_rejected():
    with pytest.raises(ValueError, match="n_bootstrap must be an integer >= 0"):
        fit_slip_law([0.2, 0.5, 0.7], [1.0, 2.0, 3.0], n_bootstrap=-1)


def _row(name, shape, factor, ratio, *, A, B, steady=True, flowing=True, mu_pw=0.8):
    row = {column: 0.0 for column in (*PARAMETER_COLUMNS, *RESULT_COLUMNS)}
    row.update(name=name, run_id=name, shape=shape, elliptic_factor=factor, mu_pw=mu_pw, mu_w=ratio * mu_pw,
               slip_number=float(slip_law(ratio, A, B)) if 0 < ratio < 1 else 1.0, steady=steady, flowing=flowing,
               settled_at_rest=True)
    return row


def _rows():
    ratios = (0.3, 0.5, 0.6, 0.8, 0.9)
    rows = [_row(f"e{k}", "elongated", 1.5, r, A=2.2, B=0.42) for k, r in enumerate(ratios)]
    rows += [_row(f"f{k}", "elongated", 2.0, r, A=1.5, B=0.5) for k, r in enumerate(ratios)]
    rows += [_row(f"r{k}", "regular", 1.0, r, A=4.23, B=0.33) for k, r in enumerate(ratios)]
    rows += [_row("e-unsteady", "elongated", 1.5, 0.4, A=9.0, B=0.1, steady=False),
             dict(_row("e-jammed", "elongated", 1.5, 0.4, A=9.0, B=0.1, flowing=False),
                  iterations_mean=1.0),  # another flow than e-unsteady, whose wall values it shares
             _row("r-sliding", "regular", 1.0, 1.2, A=9.0, B=0.1)]
    return rows


def test_partition_names_every_left_out_run():
    fitted, excluded = partition_runs(_rows(), shape="elongated", elliptic_factor=1.5)
    assert len(fitted) == 5
    assert {row["name"]: reason for row, reason in excluded} == {"e-unsteady": "not steady",
                                                                  "e-jammed": "not flowing"}
    fitted, excluded = partition_runs(_rows(), shape="regular")
    assert [reason for _, reason in excluded] == ["mu_w/mu_pw outside (0, 1)"]
    fitted, excluded = partition_runs(_rows(), shape="elongated", elliptic_factor=1.5, steady_only=False)
    assert len(fitted) == 7 and not excluded


def test_the_same_trajectory_counts_once():
    rows = _rows()
    twin = dict(rows[2], name="e2-rho-times-2", density=2.0 * rows[2]["density"], pressure_wall=2.0)
    fitted, excluded = partition_runs([*rows, twin], shape="elongated", elliptic_factor=1.5)
    assert [row["name"] for row in fitted] == ["e0", "e1", "e2", "e3", "e4"]
    assert ("e2-rho-times-2", "the same trajectory as e2") in [(row["name"], reason) for row, reason in excluded]
    other = dict(twin, name="e2-another-flow", iterations_mean=twin["iterations_mean"] + 1e-9)
    assert len(partition_runs([*rows, other], shape="elongated", elliptic_factor=1.5)[0]) == 6


def test_weighted_fit_follows_the_errors():
    r = np.array([0.3, 0.5, 0.6, 0.8, 0.9])
    y = slip_law(r, 2.2, 0.42)
    exact = fit_slip_law(r, y, n_bootstrap=0, errors=np.full(5, 0.1))
    assert (exact.A, exact.B) == pytest.approx((2.2, 0.42), rel=1e-8)
    y_out = y.copy()
    y_out[2] *= 3.0  # an outlier
    unweighted = fit_slip_law(r, y_out, n_bootstrap=0)
    ignored = fit_slip_law(r, y_out, n_bootstrap=0, errors=[1e-3, 1e-3, 1e6, 1e-3, 1e-3])
    assert abs(unweighted.A - 2.2) > 0.1  # the outlier pulls the unweighted fit ...
    assert (ignored.A, ignored.B) == pytest.approx((2.2, 0.42), rel=1e-6)  # ... not one that knows its error
    assert "weighted" in ignored.method and "weighted" not in unweighted.method
    for errors, kwargs in (([0.1, 0.1, 0.0, 0.1, 0.1], {}), ([0.1] * 4, {}), ([0.1] * 5, {"log_space": True})):
        with pytest.raises(ValueError, match="errors must be finite and > 0"):
            fit_slip_law(r, y, n_bootstrap=0, errors=errors, **kwargs)


def test_reduced_chi_square_is_zero_on_the_law_and_one_on_its_noise():
    rows = [dict(row, slip_number_sem=0.05) for row in _rows()[:5]]  # e0..e4: on the law A=2.2, B=0.42
    assert reduced_chi_square(rows, 2.2, 0.42) == pytest.approx(0.0, abs=1e-20)
    rng = np.random.default_rng(7)
    ratios = rng.uniform(0.3, 0.9, 400)
    sigma = 0.04 * slip_law(ratios, 2.2, 0.42)  # 4 % errors, as the paper runs' median
    noisy = [dict(_row(f"n{k}", "elongated", 1.5, r, A=2.2, B=0.42), slip_number_sem=e)
             for k, (r, e) in enumerate(zip(ratios, sigma))]
    for row, noise in zip(noisy, rng.normal(0.0, sigma)):
        row["slip_number"] += noise
    fit = fit_runs(noisy, shape="elongated", elliptic_factor=1.5, n_bootstrap=0)
    # chi^2 / dof of 398 degrees of freedom has a standard deviation sqrt(2 / 398) = 0.071: 4 of them
    assert reduced_chi_square(noisy, fit.A, fit.B) == pytest.approx(1.0, abs=0.28)
    assert reduced_chi_square([dict(r, slip_number_sem=math.nan) for r in rows], 2.2, 0.42) is None


def test_fit_runs_selects_shape_and_factor():
    fit = fit_runs(_rows(), shape="elongated", elliptic_factor=2.0, n_bootstrap=20)
    assert (fit.A, fit.B) == pytest.approx((1.5, 0.5), abs=1e-8)
    fit = fit_runs(_rows(), shape="regular", n_bootstrap=20)
    assert (fit.A, fit.B) == pytest.approx((4.23, 0.33), abs=1e-8)
    with pytest.raises(ValueError, match="at least 3 are needed"):
        fit_runs(_rows()[:2], shape="elongated")


def test_fit_table_by_shape_and_factor(tmp_path):
    rows = _rows() + [_row("g0", "elongated", 1.25, 0.5, A=1.0, B=1.0)]
    directory = tmp_path / "processed" / "quick"
    directory.mkdir(parents=True)
    write_rows(directory / "runs.csv", rows)
    table = fit_table(tmp_path, "quick", n_bootstrap=20)
    assert set(table) == {"elongated", "regular", "elongated_ef1.25", "elongated_ef1.5", "elongated_ef2"}
    assert (table["elongated"]["A"], table["elongated"]["B"]) == pytest.approx((2.2, 0.42), abs=1e-8)
    assert table["elongated"] == table["elongated_ef1.5"]
    assert table["elongated"]["n_points"] == 5 and table["elongated"]["n_excluded"] == 2
    assert table["regular"]["B"] == pytest.approx(0.33, abs=1e-8)
    assert table["elongated_ef2"]["A"] == pytest.approx(1.5, abs=1e-8)
    assert table["elongated_ef1.25"]["A"] is None and table["elongated_ef1.25"]["n_points"] == 1
    assert all(len(entry["A_ci"]) == 2 for entry in table.values() if entry["A"] is not None)
    assert all(math.isfinite(v) for entry in table.values() if entry["A"] is not None for v in entry["B_ci"])
    with pytest.raises(ValueError, match="unknown preset"):
        fit_table(tmp_path, "nonsense")


def test_command_line_prints_and_writes_the_table(tmp_path, capsys):
    directory = tmp_path / "processed" / "paper"
    directory.mkdir(parents=True)
    write_rows(directory / "runs.csv", _rows())
    assert main(["fit", "--data", str(tmp_path), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert (printed["elongated"]["A"], printed["elongated"]["B"]) == pytest.approx((2.2, 0.42), abs=1e-8)
    assert (printed["regular"]["A"], printed["regular"]["B"]) == pytest.approx((4.23, 0.33), abs=1e-8)
    output = tmp_path / "fit.json"
    assert main(["fit", "--data", str(tmp_path), "--output", str(output)]) == 0
    assert json.loads(output.read_text()) == printed
    assert main(["fit", "--data", str(tmp_path / "nowhere")]) == 2
    assert "run 'granular-slip campaign paper' first" in capsys.readouterr().err


def test_docstring_examples_run():
    result = doctest.testmod(module_under_test)
    assert result.attempted > 0 and result.failed == 0


def test_chi_square_bound_of_one_term_is_the_f_quantile():
    # one term (z / s)^2 with s^2 a mean of 4 squares is F(1, 4); the 95 % quantile of 1e5 draws
    # scatters by 1.0 % over seeds (measured over 10), hence 4 %
    assert chi_square_bound(1) == pytest.approx(scipy.stats.f.ppf(0.95, 1, 4), rel=0.04)


def test_chi_square_bound_with_exact_errors_is_the_chi_square_quantile():
    # 2000 batches: the errors are all but exact; spread over seeds 0.2 %, hence 1 %
    assert chi_square_bound(10, batches=2000) == pytest.approx(scipy.stats.chi2.ppf(0.95, 10) / 10, rel=0.01)


def test_chi_square_bound_of_estimated_errors_exceeds_that_of_exact_ones():
    # t^2 with 4 degrees of freedom has mean 2: the bound under 5-batch errors is far above chi^2's
    assert chi_square_bound(12) > 2 * scipy.stats.chi2.ppf(0.95, 12) / 12
    assert chi_square_bound(12, seed=3) == chi_square_bound(12, seed=3)


@pytest.mark.parametrize("kwargs, name", [({"degrees_of_freedom": 0}, "degrees_of_freedom"),
                                          ({"degrees_of_freedom": 2.0}, "degrees_of_freedom"),
                                          ({"degrees_of_freedom": 3, "batches": 1}, "batches"),
                                          ({"degrees_of_freedom": 3, "quantile": 1.0}, "quantile"),
                                          ({"degrees_of_freedom": 3, "draws": 10}, "draws")])
def test_chi_square_bound_refuses_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=f"chi_square_bound: {name} must"):
        chi_square_bound(**kwargs)
