"""The rule of the time-step study, on synthetic runs and tables with known answers."""
import json

import numpy as np
import pytest
from scipy import stats

from granular_slip.analysis.fit import slip_law
from granular_slip.analysis.time_step import (FIT_MAX_STEP, dt_zero, extrapolate, faster_convention, largest_step,
                                              main, step_table, study)
from granular_slip.campaign import DT_STUDY_MU_PW, DT_STUDY_STEPS, PARAMETER_COLUMNS, RESULT_COLUMNS, write_rows

#: r = mu_w / mu_pw of each mu_pw (high, middle, low).
RATIOS = dict(zip(DT_STUDY_MU_PW, (0.9, 0.7, 0.5)))
FLOW_RATES = dict(zip(DT_STUDY_MU_PW, (0.02, 0.03, 0.05)))  # [m^2/s] at dt -> 0


def _row(shape, mu_pw, dt, seed, *, A, B, flow_rate):
    name = f"{shape}_mupw{mu_pw:g}{f'_seed{seed}' if seed else ''}_dt{dt:g}"
    row = {column: 0.0 for column in (*PARAMETER_COLUMNS, *RESULT_COLUMNS)}
    row.update(name=name, run_id=name, shape=shape, elliptic_factor=1.0 if shape == "regular" else 1.175,
               mu_pw=mu_pw, mu_w=RATIOS[mu_pw] * mu_pw, seed=seed, dt_scaled=dt, steady=True, flowing=True,
               slip_number=float(slip_law(RATIOS[mu_pw], A, B)), flow_rate=flow_rate, v_rolling=0.1, v_sliding=0.4,
               steps=int(round(10 / dt)) + seed, iterations_mean=1 / dt, settled_at_rest=True)
    return row


def _campaign(law, flow_rate):
    """The runs of the study: seed 0 at every step, seeds 1 and 2 at the end steps; ``law(shape, dt,
    seed) -> (A, B)``, ``flow_rate(mu_pw, dt, seed)``."""
    cells = [(dt, seed) for dt in DT_STUDY_STEPS for seed in (0, 1, 2)
             if seed == 0 or dt in (DT_STUDY_STEPS[0], DT_STUDY_STEPS[-1])]
    return [_row(shape, m, dt, seed, A=law(shape, dt, seed)[0], B=law(shape, dt, seed)[1],
                 flow_rate=flow_rate(m, dt, seed)) for dt, seed in cells for shape in ("elongated", "regular")
            for m in DT_STUDY_MU_PW]


def _spread(seed):
    """-1, 0 or 1: realisations scattered symmetrically about seed 0."""
    return (0, 1, -1)[seed]


def _steady_law(shape, dt, seed):
    return (2.2, 0.42) if shape == "elongated" else (4.23, 0.33)


def test_a_value_linear_in_dt_extrapolates_exactly_and_the_largest_step_is_left_out():
    dts = np.array(DT_STUDY_STEPS)
    values = 0.03 + 0.4 * dts
    values[0] = 1.0  # dt 0.05 lies outside the fit
    limit = extrapolate(dts, values, [0.001, 0.0005, 0.0005, 0.0002])
    assert limit.value == pytest.approx(0.03, abs=1e-12) and limit.slope == pytest.approx(0.4, abs=1e-9)
    assert limit.linear and limit.error == 0.0002  # the fit's error is 0: the smallest step's scatter


def test_the_error_is_the_fits_standard_error_above_the_smallest_steps_scatter():
    dts, values = [0.025, 0.01, 0.005], [1.3, 1.08, 1.06]
    reference = stats.linregress(dts, values)
    limit = extrapolate(dts, values, [0.02, 0.02, 0.02])  # residuals within 2 errors, error below the fit's
    assert limit.value == pytest.approx(reference.intercept, rel=1e-12)
    assert limit.error == pytest.approx(reference.intercept_stderr, rel=1e-12)


def test_a_quadratic_trend_beyond_the_errors_falls_back_to_the_smallest_step():
    dts = np.array([0.025, 0.01, 0.005])
    values = 1.0 + 400 * dts ** 2  # residuals of the line about 0.01
    limit = extrapolate(dts, values, [1e-3, 1e-3, 2e-3])
    assert not limit.linear and limit.value == values[-1] and limit.error == 2e-3
    assert extrapolate(dts, values, [0.1, 0.1, 0.1]).linear  # within its errors it is a line


@pytest.mark.parametrize("dts, values, errors", [
    ([0.05, 0.025, 0.01], [1, 2, 3], [0.1] * 3),  # two steps in the fit
    ([0.025, 0.01, 0.005], [1, 2], [0.1] * 3),  # lengths differ
    ([0.025, 0.01, 0.01], [1, 2, 3], [0.1] * 3),  # a step twice
    ([0.025, 0.01, 0.005], [1, np.nan, 3], [0.1] * 3),
    ([0.025, 0.01, 0.005], [1, 2, 3], [0.1, -0.1, 0.1]),
])
def test_extrapolate_rejects_bad_input(dts, values, errors):
    with pytest.raises(ValueError, match="extrapolate: (dts|values)"):
        extrapolate(dts, values, errors)


def test_the_slip_law_of_each_step_is_recovered_from_every_realisation():
    def law(shape, dt, seed):
        A, B = _steady_law(shape, dt, seed)
        return A * (1 + 3 * dt), B - dt

    table = step_table(_campaign(law, lambda m, dt, seed: FLOW_RATES[m]), n_bootstrap=0)
    assert table["steps"] == sorted(DT_STUDY_STEPS)
    for shape, entry in table["shapes"].items():
        for dt, fit in zip(table["steps"], entry["law"]):
            assert fit["n_points"] == (9 if dt in (0.05, 0.005) else 3)
            assert fit["A"] == pytest.approx(law(shape, dt, 0)[0], rel=1e-9)
            assert fit["B"] == pytest.approx(law(shape, dt, 0)[1], abs=1e-9)
        assert entry["A"]["n"] == [3, 1, 1, 3]  # one fit per realisation alone


def test_the_realisations_scatter_is_the_error_at_the_ends_and_its_mean_between():
    def flow_rate(m, dt, seed):
        return FLOW_RATES[m] * (1 + (0.01 if dt == 0.05 else 0.002) * _spread(seed))

    series = step_table(_campaign(_steady_law, flow_rate), n_bootstrap=0)["shapes"]["regular"]["mu_pw"]["0.8"]
    flow = series["flow_rate"]
    # seeds at 1 -+ eps: the sample standard deviation is eps times the flow rate
    assert flow["value"] == pytest.approx([0.03] * 4, rel=1e-12)
    assert flow["sd"][0] == pytest.approx(0.03 * 0.002, rel=1e-9) and flow["sd"][1:3] == [None, None]
    assert flow["error"][1] == flow["error"][2] == pytest.approx(0.03 * 0.006, rel=1e-9)
    assert series["rolling_share"]["value"] == [0.25] * 4
    assert series["iterations_mean"]["value"] == pytest.approx([200, 100, 40, 20])


def test_a_step_with_fewer_than_three_points_has_no_law():
    rows = [row for row in _campaign(_steady_law, lambda m, dt, seed: 0.03)
            if not (row["dt_scaled"] == 0.01 and row["shape"] == "regular" and row["mu_pw"] == 0.8)]
    entry = step_table(rows, n_bootstrap=0)["shapes"]["regular"]
    assert entry["law"][1] is None and entry["A"]["value"][1] is None
    assert entry["mu_pw"]["0.8"]["flow_rate"]["n"] == [3, 0, 1, 3]
    assert step_table([]) == {"steps": [], "shapes": {}} and dt_zero(step_table([])) == {}
    assert largest_step(step_table([]), {}) is None
    with pytest.raises(ValueError, match="step_table: slip"):
        step_table(rows, slip="letter")


def _table(A, flows, *, B=(0.4, 0.4, 0.4, 0.4), flow_error=1e-4):
    """A table of two shapes and two mu_pw over the four steps (ascending), and its dt -> 0 values
    (A 2, B 0.4, flow rates 1 of error 1e-4)."""
    steps = sorted(DT_STUDY_STEPS)
    series = {"flow_rate": {"value": list(flows), "error": [flow_error] * 4}}
    entry = {"A": {"value": list(A)}, "B": {"value": list(B)}, "mu_pw": {"0.63": series, "0.8": series}}
    limit = {"value": 1.0, "error": 1e-4}
    limits = {"A": {"value": 2.0}, "B": {"value": 0.4}, "mu_pw": {"0.63": {"flow_rate": limit},
                                                               "0.8": {"flow_rate": limit}}}
    return {"steps": steps, "shapes": {"elongated": entry, "regular": entry}}, {"elongated": limits,
                                                                                 "regular": limits}


@pytest.mark.parametrize("A, B, flows, largest", [
    ((2.0, 2.1, 2.25, 2.35), (0.4,) * 4, (1.0, 1.01, 1.02, 1.04), 0.025),  # A 17.5 % off at 0.05
    ((2.0, 2.0, 2.0, 2.0), (0.4, 0.4, 0.44, 0.449), (1.0, 1.01, 1.02, 1.04), 0.05),
    ((2.0, 2.0, 2.0, 2.0), (0.4, 0.42, 0.46, 0.48), (1.0,) * 4, 0.01),  # B 0.06 off at 0.025
    ((2.0, 2.0, 2.0, 2.0), (0.4,) * 4, (1.0, 1.04, 1.06, 1.08), 0.01),  # a flow rate 6 % off at 0.025
    ((2.0, 2.0, 2.0, 2.0), (0.4,) * 4, (1.06, 1.06, 1.06, 1.06), None),
])
def test_the_largest_step_keeps_a_b_and_every_flow_rate_near_their_limits(A, B, flows, largest):
    assert largest_step(*_table(A, flows, B=B)) == largest


def test_the_faster_convention_is_the_nearer_one_beyond_the_combined_errors():
    near = ("near", *_table((2.0,) * 4, (1.0, 1.0, 1.0, 1.02)))
    far = ("far", *_table((2.0,) * 4, (1.0, 1.0, 1.0, 1.08)))
    assert faster_convention(near, far) == faster_convention(far, near) == "near"
    # an error of 0.05 on each of 4 terms: the means' standard errors 0.025, combined 0.035 > 1.05 - 1.02
    noisy = [(name, *_table((2.0,) * 4, (1.0, 1.0, 1.0, q), flow_error=0.05)) for name, q in (("a", 1.02), ("b", 1.05))]
    assert faster_convention(*noisy) is None


def test_the_study_reads_both_conventions_runs_under_the_packages_reading(tmp_path):
    def law(shape, dt, seed):
        A, B = _steady_law(shape, dt, seed)
        return A * (1 + 0.01 * _spread(seed)), B

    def flows(slope):
        return lambda m, dt, seed: FLOW_RATES[m] * (1 + slope * dt) * (1 + 0.002 * _spread(seed))

    for preset, slope in (("dt-study", 0.4), ("dt-study-package-contacts", 3.0)):
        (tmp_path / "processed" / preset).mkdir(parents=True)
        write_rows(tmp_path / "processed" / preset / "runs.csv", _campaign(law, flows(slope)))
    result = json.loads(json.dumps(study(tmp_path, reading="package", n_bootstrap=20), allow_nan=False))
    letter, package = result["conventions"]["dt-study"], result["conventions"]["dt-study-package-contacts"]
    limit = letter["dt_zero"]["elongated"]["mu_pw"]["0.8"]["flow_rate"]
    assert limit["linear"] and limit["value"] == pytest.approx(0.03, rel=1e-12)
    assert limit["slope"] == pytest.approx(0.03 * 0.4, rel=1e-9)
    assert letter["largest_step"] == 0.05 and package["largest_step"] == 0.01  # 7.5 % off at 0.025
    assert letter["flow_rate_offset"]["mean"] == pytest.approx(0.02, rel=1e-9)
    assert result["faster_convention"] == "dt-study"
    assert max(result["conventions"]["dt-study"]["table"]["steps"]) > FIT_MAX_STEP
    only = study(tmp_path, presets=("dt-study", "letter-clipped-gaps"), reading="package", n_bootstrap=0)
    assert list(only["conventions"]) == ["dt-study"] and only["faster_convention"] is None


def test_the_command_needs_the_letters_reading(tmp_path, capsys):
    assert main([str(tmp_path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
