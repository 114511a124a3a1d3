"""The h_stop protocol: bisection against a known law, flow verdict, CSV round trip, fit."""
import doctest
import math

import numpy as np
import pytest

from granular_slip.analysis.hstop import protocol as module_under_test
from granular_slip.analysis.hstop import verdicts
from granular_slip.analysis.hstop import (AT_REST, FLOWING, HSTOP_BASE, LAUNCH_SAMPLE, MAX_OBSERVATION,
                                          MAX_OBSERVATION_AFTER_LAUNCH, OBSERVATION_AFTER_LAUNCH, SLOWING,
                                          VERDICT_WINDOW, VERDICT_WINDOW_AFTER_LAUNCH, WINDOW_LOSS, Bisection,
                                          HStopPoint, Trial,
                                          fit_brackets, fit_hstop, fit_hstop_asymptote, flow_verdict, hstop_directory,
                                          hstop_height, hstop_law, make_hstop_config, measure_hstop, merge_points,
                                          observation_chain, read_hstop, run_hstop_campaign, write_hstop)
from granular_slip.campaign import run_name
from granular_slip.config import RunConfig
from granular_slip.simulation import RunawayVelocity, SimulationError

THETA1, THETA2, LENGTH = 21.0, 33.0, 6.0


class FakeBed:
    """A bed that flows exactly when H > h_stop(theta) of a known law; records the calls."""

    def __init__(self):
        self.calls = []

    def __call__(self, angle_deg, height_over_d):
        self.calls.append((angle_deg, height_over_d))
        flows = height_over_d > hstop_height(angle_deg, THETA1, THETA2, LENGTH)
        return Trial(angle_deg, height_over_d, FLOWING if flows else AT_REST, 0.05 if flows else 0.0,
                     0.2, 6.0)  # as if launched at 0.2 m/s


@pytest.mark.parametrize("angle", [23.5, 24.0, 25.0, 26.5, 28.0])
def test_bisection_brackets_the_true_hstop(angle):
    truth = float(hstop_height(angle, THETA1, THETA2, LENGTH))
    assert 4 < truth < 32
    bed = FakeBed()
    (point,) = measure_hstop([angle], bed)
    assert point.bracketed
    assert point.low < truth <= point.high
    assert point.high - point.low < 2.0
    assert len(point.trials) == len(bed.calls) == 6  # both ends, then 4 midpoints of [4, 32] (width 1.75 d)
    assert bed.calls[:2] == [(angle, 32.0), (angle, 4.0)]
    assert all(4.0 <= h <= 32.0 for _, h in bed.calls)
    assert point.h_stop == pytest.approx(0.5 * (point.low + point.high))
    assert [t.flowing for t in point.trials] == [h > truth for _, h in bed.calls]


def test_bisection_stops_on_resolution_or_count():
    (coarse,) = measure_hstop([26.0], FakeBed(), resolution=10.0)
    assert coarse.high - coarse.low < 10.0 and len(coarse.trials) == 2 + 2  # 28 -> 14 -> 7
    (short,) = measure_hstop([26.0], FakeBed(), max_bisections=1)
    assert len(short.trials) == 3 and short.high - short.low == 14.0


def test_open_brackets_outside_the_start_interval():
    steep, gentle = measure_hstop([32.5, 21.5], FakeBed())
    assert hstop_height(32.5, THETA1, THETA2, LENGTH) < 4 and hstop_height(21.5, THETA1, THETA2, LENGTH) > 32
    assert (steep.low, steep.high) == (0.0, 4.0) and not steep.bracketed and math.isnan(steep.h_stop)
    assert (gentle.low, gentle.high) == (32.0, math.inf) and len(gentle.trials) == 1
    assert math.isnan(gentle.h_stop)


def test_bisection_refuses_out_of_order_trials():
    search = Bisection(25.0)
    with pytest.raises(ValueError, match="expected a trial at angle 25.0, height 32.0"):
        search.record(Trial(25.0, 4.0, AT_REST, 0.0))
    with pytest.raises(RuntimeError, match="not over"):
        search.result()
    with pytest.raises(ValueError, match="0 < low < high"):
        Bisection(25.0, low=10.0, high=5.0)
    with pytest.raises(ValueError, match="verdict must be one of 'flowing', 'at rest', 'slowing'; got True"):
        Trial(25.0, 4.0, True, 0.0)


def test_flow_verdict():
    t = np.linspace(0.0, 2.0, 201)
    scale = 0.1  # sqrt(g d) [m/s]
    assert flow_verdict(t, np.full_like(t, 0.05), window=0.5, velocity_scale=scale) == (FLOWING, pytest.approx(0.05))
    # too slow: at most 0.01 sqrt(g d), even while decelerating
    assert flow_verdict(t, np.full_like(t, 0.0009), window=0.5, velocity_scale=scale)[0] == AT_REST
    assert flow_verdict(t, 0.0009 * (2 - t), window=0.5, velocity_scale=scale)[0] == AT_REST
    # accelerating flows; decelerating by 10 % over the window is slowing; by 2 % still flows
    assert flow_verdict(t, 0.05 * (1 + t), window=0.5, velocity_scale=scale)[0] == FLOWING
    assert flow_verdict(t, 0.05 * (1 - 0.2 * (t - 1.5)), window=0.5, velocity_scale=scale)[0] == SLOWING
    assert flow_verdict(t, 0.05 * (1 - 0.04 * (t - 1.5)), window=0.5, velocity_scale=scale)[0] == FLOWING
    # flat within the window but a third below the window before (the 27 deg 19.75 d bed): slowing;
    # 6 % below, the fluctuation of a steady flow in the 20 d cell: flowing
    step_down = lambda loss: np.where(t < 1.0, 0.16, 0.16 * (1 - loss))  # noqa: E731
    assert flow_verdict(t, step_down(0.34), window=1.0, velocity_scale=scale)[0] == SLOWING
    assert flow_verdict(t, step_down(WINDOW_LOSS + 0.01), window=1.0, velocity_scale=scale)[0] == SLOWING
    assert flow_verdict(t, step_down(0.06), window=1.0, velocity_scale=scale)[0] == FLOWING
    # another threshold re-judges the same series
    assert flow_verdict(t, step_down(0.06), window=1.0, velocity_scale=scale, window_loss=0.05)[0] == SLOWING
    assert flow_verdict(t, step_down(0.34), window=1.0, velocity_scale=scale, window_loss=0.35)[0] == FLOWING
    for loss in (-0.1, 1.0):
        with pytest.raises(ValueError, match=r"window_loss = .* must be in \[0, 1\)"):
            flow_verdict(t, step_down(0.06), window=1.0, velocity_scale=scale, window_loss=loss)
    # a series shorter than two windows is judged on its slope alone
    early_step = np.where(t < 0.45, 0.16, 0.16 * (1 - 0.34))
    assert flow_verdict(t, early_step, window=1.5, velocity_scale=scale)[0] == FLOWING
    # covered by [0, 2] with its first sample at 0: two windows of 1 s, the step in the first
    assert flow_verdict(t, np.where(t < 0.45, 0.16, 0.16 * (1 - 0.34)), window=1.0, velocity_scale=scale)[0] == SLOWING
    with pytest.raises(ValueError, match="fewer than 3 samples"):
        flow_verdict(t, t, window=0.005, velocity_scale=scale)


def test_make_hstop_config_has_the_letters_parameters():
    config = make_hstop_config(27.0, 12.5)
    assert (config.chute.angle_deg, config.chute.height) == (27.0, 12.5)
    assert config.base.friction == 0.8 and config.particles.density == 1000.0
    assert config.particles.shape == "elongated"
    other = RunConfig.from_dict({**HSTOP_BASE, "base": {"friction": 0.5}})
    assert make_hstop_config(27.0, 12.5, other).base.friction == 0.5
    assert make_hstop_config(27.0, 12.5).run_id() != make_hstop_config(27.0, 13.0).run_id()


def test_a_launched_trial_observes_as_long_after_its_launch():
    plain, launched = make_hstop_config(27.0, 12.5), make_hstop_config(27.0, 12.5, launch=(30.0, 1.0))
    assert (launched.chute.launch_angle_deg, launched.chute.launch_duration) == (30.0, 1.0)
    assert launched.run.duration == 1.0 + OBSERVATION_AFTER_LAUNCH > plain.run.duration
    assert launched.run.averaging_window == plain.run.averaging_window
    # its own run file and output directory, beside the start protocol's
    assert run_name(launched) == run_name(plain) + "_launch30deg1s"
    assert (hstop_directory(), hstop_directory((30.0, 1.0))) == ("hstop", "hstop_launch30deg1s")


def test_csv_round_trip(tmp_path):
    points = measure_hstop([24.0, 28.0, 32.5], FakeBed())
    write_hstop(tmp_path, points)
    assert (tmp_path / "hstop.csv").read_text().splitlines()[0] == "angle_deg,h_stop_low,h_stop_high,h_stop"
    assert (tmp_path / "trials.csv").read_text().splitlines()[0] == (
        "angle_deg,height,verdict,mean_velocity,launch_velocity,observed")
    back = read_hstop(tmp_path)
    assert [(p.angle_deg, p.low, p.high, p.trials) for p in back] == [
        (p.angle_deg, p.low, p.high, p.trials) for p in points]
    assert read_hstop(tmp_path / "absent") == []
    # a trials.csv of the two verdicts (a column 'flowing', no 'verdict' nor 'observed') is refused by name
    lines = (tmp_path / "trials.csv").read_text().splitlines()
    old = ["angle_deg,height,flowing,mean_velocity,launch_velocity"] + [
        ",".join([*line.split(",")[:2], "False", *line.split(",")[3:5]]) for line in lines[1:]]
    (tmp_path / "trials.csv").write_text("\n".join(old) + "\n")
    with pytest.raises(ValueError, match="trials.csv: no column observed, verdict; written by an older version"):
        read_hstop(tmp_path)


def test_a_campaign_at_some_angles_keeps_the_others():
    first = measure_hstop([24.0, 28.0], FakeBed())
    again = measure_hstop([28.0, 32.5], FakeBed(), max_bisections=1)
    merged = merge_points(first, again)
    assert [p.angle_deg for p in merged] == [24.0, 28.0, 32.5]
    assert merged[0] is first[0]
    assert merged[1] is again[0] and merged[2] is again[1]
    assert merge_points([], again) == again
    assert merge_points(first, []) == first


def test_a_lower_end_still_slowing_is_not_firm():
    flows, slowing, at_rest = Trial(28.0, 25.0, FLOWING, 0.5), Trial(28.0, 21.5, SLOWING, 0.34), \
        Trial(28.0, 18.0, AT_REST, 0.0)
    assert flows.flowing and not slowing.flowing and not at_rest.flowing  # the bisection counts slowing stopped
    assert not HStopPoint(28.0, 21.5, 25.0, (flows, at_rest, slowing)).low_is_firm
    assert HStopPoint(28.0, 18.0, 21.5, (flows, at_rest, slowing)).low_is_firm
    assert HStopPoint(28.0, 0.0, 4.0, (Trial(28.0, 4.0, FLOWING, 0.1),)).low_is_firm


def measured_by_fake(angle_deg, base_toml, run_dir, launch, protocol):
    """Stands in for _measure_angle in the campaign's worker processes (forked: they see the patch)."""
    return HStopPoint(angle_deg, 10.0, 12.0, (Trial(angle_deg, 12.0, FLOWING, 0.3),
                                              Trial(angle_deg, 10.0, AT_REST, 0.0)))


def test_the_campaign_writes_its_angles_beside_those_already_measured(monkeypatch, tmp_path):
    out = tmp_path / "processed" / hstop_directory()
    before = measure_hstop([24.0, 28.0], FakeBed())
    out.mkdir(parents=True)
    write_hstop(out, before)
    monkeypatch.setattr(module_under_test, "_measure_angle", measured_by_fake)
    run_hstop_campaign([30.0, 28.0], root=tmp_path, jobs=2, progress=False)
    after = read_hstop(out)
    assert [p.angle_deg for p in after] == [24.0, 28.0, 30.0]
    assert (after[0].low, after[0].high, after[0].trials) == (before[0].low, before[0].high, before[0].trials)
    assert [(p.low, p.high, len(p.trials)) for p in after[1:]] == [(10.0, 12.0, 2)] * 2


def test_fit_recovers_law_from_exact_points():
    angles = np.array([22.0, 23.5, 25.0, 27.0, 29.0, 31.0])
    heights = hstop_height(angles, THETA1, THETA2, LENGTH)
    fit = fit_hstop(angles, heights)
    assert fit.theta1_deg == pytest.approx(THETA1, abs=1e-6)
    assert fit.theta2_deg == pytest.approx(THETA2, abs=1e-6)
    assert fit.length == pytest.approx(LENGTH, rel=1e-6)
    assert np.max(np.abs(fit.residuals)) < 1e-10
    assert fit.theta1_ci[0] <= fit.theta1_deg <= fit.theta1_ci[1]
    assert fit.n_points == 6


def test_fit_with_noise_has_intervals_and_three_points_none():
    rng = np.random.default_rng(3)
    angles = np.linspace(22.0, 31.0, 8)
    heights = hstop_height(angles, THETA1, THETA2, LENGTH) * (1 + 0.03 * rng.standard_normal(8))
    fit = fit_hstop(angles, heights)
    assert fit.theta1_ci[0] < THETA1 < fit.theta1_ci[1]
    assert fit.theta2_ci[0] < THETA2 < fit.theta2_ci[1]
    assert fit.length_ci[0] < LENGTH < fit.length_ci[1]
    np.testing.assert_allclose(np.tan(np.radians(angles)) - hstop_law(heights, fit.theta1_deg, fit.theta2_deg,
                                                                        fit.length), fit.residuals)
    three = fit_hstop(angles[[0, 3, 7]], heights[[0, 3, 7]])
    assert np.isnan(three.theta1_ci).all() and np.max(np.abs(three.residuals)) < 1e-8
    # three points close together at small angles cannot fix theta2
    with pytest.raises(ValueError, match="do not determine theta1, theta2, L"):
        fit_hstop(angles[:3], heights[:3])


def test_the_asymptote_fixes_theta1_and_the_product_where_every_point_lies_far_above_l():
    # h from 50 L to 500 L: tan theta = tan theta1 + c / (h + L) = tan theta1 + c x - c L x^2 + ...
    # with x = 1 / h; the best line through x^2 over [x1, x2] has a slope of about x1 + x2, so the
    # fitted c is low by about L (1 / h_min + 1 / h_max) = 2.2 %
    tan1, tan2 = math.tan(math.radians(THETA1)), math.tan(math.radians(THETA2))
    heights = LENGTH * np.geomspace(50.0, 500.0, 7)
    angles = np.degrees(np.arctan(hstop_law(heights, THETA1, THETA2, LENGTH)))
    fit = fit_hstop_asymptote(angles, heights)
    assert fit.theta1_deg == pytest.approx(THETA1, abs=0.02)
    assert fit.c == pytest.approx((tan2 - tan1) * LENGTH * (1 - 0.022), rel=0.005)
    assert fit.theta1_ci[0] < fit.theta1_deg < fit.theta1_ci[1] and fit.c_ci[0] < fit.c < fit.c_ci[1]
    exact = fit_hstop_asymptote(np.degrees(np.arctan(tan1 + 2.0 / heights)), heights)
    assert (exact.theta1_deg, exact.c) == (pytest.approx(THETA1, abs=1e-9), pytest.approx(2.0, rel=1e-9))
    two = fit_hstop_asymptote(angles[:2], heights[:2])
    assert np.isnan(two.theta1_ci).all() and np.isnan(two.c_ci).all()
    with pytest.raises(ValueError, match="must not all be equal"):
        fit_hstop_asymptote([25.0, 26.0], [10.0, 10.0])
    with pytest.raises(ValueError, match="at least 2 points are needed to fit tan theta1, c"):
        fit_hstop_asymptote([25.0], [10.0])


def _bracket_around(angle_deg, h_stop, half_width=0.5):
    """A bracketed HStopPoint centred on ``h_stop``."""
    return HStopPoint(angle_deg, h_stop - half_width, h_stop + half_width)


def test_fit_brackets_fits_the_midpoints_of_bracketed_angles_only():
    angles = np.array([22.0, 23.5, 25.0, 27.0, 29.0, 31.0])
    points = [_bracket_around(a, h) for a, h in zip(angles, hstop_height(angles, THETA1, THETA2, LENGTH))]
    points.insert(2, HStopPoint(24.0, 32.0, math.inf))  # open: left out
    law = fit_brackets(points)
    assert law.asymptote is None and law.why_asymptote == "" and law.fit.n_points == 6
    three = fit_brackets(points[:2] + points[-1:])  # no degree of freedom left: L is not fixed
    assert three.why_asymptote == "3 angles fit the three parameters exactly, with no interval"
    assert three.asymptote.n_points == 3
    assert (law.fit.theta1_deg, law.fit.length) == (pytest.approx(THETA1, abs=1e-6), pytest.approx(LENGTH, rel=1e-6))
    # every point far above L: the h >> L law is the one to show, fitted to the same midpoints
    heights = LENGTH * np.geomspace(50.0, 500.0, 7)
    far = [_bracket_around(a, h) for a, h in zip(np.degrees(np.arctan(hstop_law(heights, THETA1, THETA2, LENGTH))),
                                                  heights)]
    law = fit_brackets(far)
    assert law.why_asymptote in ("its interval reaches 0", "every point lies above 10 L")
    assert law.asymptote.theta1_deg == fit_hstop_asymptote([p.angle_deg for p in far], heights).theta1_deg
    with pytest.raises(ValueError, match="2 angles bracketed, 3 needed"):
        fit_brackets(points[:2] + [HStopPoint(30.0, 0.0, 4.0)])


@pytest.mark.parametrize("angles, heights, message", [
    ([22.0, 25.0], [30.0, 10.0], "at least 3 points"),
    ([22.0, 25.0, 95.0], [30.0, 10.0, 5.0], r"angles must be in \(0, 90\)"),
    ([22.0, 25.0, 28.0], [30.0, float("nan"), 5.0], "finite and > 0"),
    ([22.0, 25.0, 28.0], [30.0, 10.0], "1-D of one length"),
])
def test_fit_rejects_bad_input(angles, heights, message):
    with pytest.raises(ValueError, match=message):
        fit_hstop(angles, heights)


def test_docstring_examples_run():
    result = doctest.testmod(verdicts)
    assert result.attempted > 0 and result.failed == 0


def test_a_dip_at_the_end_of_a_starting_flow_is_no_stop():
    # a bed speeding up from 0.14 to 0.18 m/s over 2 s whose last 0.3 s dip by 11 %: over half a
    # second the dip reads as a stop, over the verdict's window (1 s) the flow reads as flowing
    t = np.linspace(0.0, 2.0, 201)
    v = 0.14 + 0.02 * t - 0.025 * np.clip(t - 1.7, 0.0, None) / 0.3
    assert flow_verdict(t, v, window=0.5, velocity_scale=0.1)[0] == SLOWING
    assert flow_verdict(t, v, window=VERDICT_WINDOW, velocity_scale=0.1)[0] == FLOWING
    # a bed on its way to rest is slowing
    assert flow_verdict(t, 0.1 * np.exp(-t / 0.5), window=VERDICT_WINDOW, velocity_scale=0.1)[0] == SLOWING


def test_a_trial_that_outruns_the_time_step_flows(monkeypatch, tmp_path):
    class RunningAway:
        """Stands in for ChuteRun: the bed speeds up, then a grain outruns the time step."""

        def __init__(self, config, path, resume):
            self.series = {"time": np.linspace(0.01, 1.5, 150), "mean_velocity": np.linspace(0.1, 1.6, 150)}

        def execute(self, progress):
            raise RunawayVelocity("runaway velocity at step 9 (t = 1.5 s) for bodies 7: moved more than 0.25 d_min")

    monkeypatch.setattr(module_under_test, "ChuteRun", RunningAway)
    trial = module_under_test.run_hstop_point(32.0, 32.0, run_dir=tmp_path)
    last = RunningAway(None, None, None).series
    assert trial.verdict == FLOWING and trial.observed == pytest.approx(1.5)
    assert trial.mean_velocity == pytest.approx(np.mean(last["mean_velocity"][last["time"] >= 1.5 - VERDICT_WINDOW]))
    assert math.isnan(trial.launch_velocity)
    # launched for 1 s: the runaway at 1.5 s is after the launch, so the bed flows, and it was
    # flowing at the end of its launch (the samples of its last LAUNCH_SAMPLE)
    trial = module_under_test.run_hstop_point(32.0, 32.0, run_dir=tmp_path, launch=(35.0, 1.0))
    at_launch_end = (last["time"] <= 1.0 + 1e-9) & (last["time"] > 1.0 - LAUNCH_SAMPLE)
    assert trial.flowing and trial.launch_velocity == pytest.approx(np.mean(last["mean_velocity"][at_launch_end]))
    assert trial.observed == pytest.approx(0.5)
    assert np.count_nonzero(at_launch_end) == 10
    # launched for 1.5 s or more, the runaway is in the launch: the trial is not judged
    with pytest.raises(RunawayVelocity, match="during its launch at 35 deg"):
        module_under_test.run_hstop_point(32.0, 32.0, run_dir=tmp_path, launch=(35.0, 1.5))


def test_a_launched_trial_is_judged_over_its_longer_window(monkeypatch, tmp_path):
    class Fluctuating:
        """Stands in for ChuteRun: a steady flow at 0.5 m/s fluctuating by 4 % with a 2 s period
        (as the 28 deg, 25 d trial of docs/studies/hstop.md), falling over its last second."""

        def __init__(self, config, path, resume):
            t = np.arange(1, 701) * 0.01
            self.series = {"time": t, "mean_velocity": 0.5 - 0.02 * np.sin(np.pi * (t - 6.5))}

        def execute(self, progress):
            pass

    monkeypatch.setattr(module_under_test, "ChuteRun", Fluctuating)
    assert VERDICT_WINDOW_AFTER_LAUNCH == 2 * VERDICT_WINDOW
    # over 1 s it loses 10 %, slowing; over 2 s (a whole period) it does not slow: a flow
    assert module_under_test.run_hstop_point(28.0, 25.0, run_dir=tmp_path).verdict == SLOWING
    trial = module_under_test.run_hstop_point(28.0, 25.0, run_dir=tmp_path, launch=(30.0, 1.0))
    assert trial.verdict == FLOWING and trial.mean_velocity == pytest.approx(0.5, rel=1e-3)


def test_a_trial_whose_state_breaks_is_not_judged(monkeypatch, tmp_path):
    class Broken:
        def __init__(self, config, path, resume):
            self.series = {"time": np.zeros(0), "mean_velocity": np.zeros(0)}

        def execute(self, progress):
            raise SimulationError("non-finite state at step 3")

    monkeypatch.setattr(module_under_test, "ChuteRun", Broken)
    with pytest.raises(SimulationError, match="non-finite"):
        module_under_test.run_hstop_point(30.0, 10.0, run_dir=tmp_path)


def test_the_observation_chain_lengthens_one_window_at_a_time_to_the_longest_observation():
    plain = observation_chain(make_hstop_config(27.0, 12.5))
    assert [c.run.duration for c in plain] == [2.0, 3.0, 4.0, 5.0, MAX_OBSERVATION]
    launched = observation_chain(make_hstop_config(27.0, 12.5, launch=(30.0, 1.0)))
    assert [c.run.duration for c in launched] == [7.0, 9.0, 11.0, 1.0 + MAX_OBSERVATION_AFTER_LAUNCH]
    # the same run continued: only the duration differs, the averaging window stays
    assert {(c.chute, c.particles, c.run.averaging_window) for c in launched} == {
        (launched[0].chute, launched[0].particles, launched[0].run.averaging_window)}
    longer = RunConfig.from_dict({**HSTOP_BASE, "run": {**HSTOP_BASE["run"], "duration": 8.0}})
    assert [c.run.duration for c in observation_chain(make_hstop_config(27.0, 12.5, longer))] == [8.0]


class Decelerating:
    """Stands in for ChuteRun: the bed's velocity history v(t), sampled every 0.01 s up to the
    configuration's duration; records the durations run and their resume flags."""

    history = None
    calls = []

    def __init__(self, config, path, resume):
        Decelerating.calls.append((config.run.duration, resume))
        t = np.arange(1, round(config.run.duration / 0.01) + 1) * 0.01
        self.series = {"time": t, "mean_velocity": Decelerating.history(t)}

    def execute(self, progress):
        pass


@pytest.mark.parametrize("history, verdict, observed", [
    # to rest at 3.5 s: slowing over [1, 2], [2, 3] and [3, 4] s (0.007 m/s > 0.00099), at rest over [4, 5]
    (lambda t: 0.2 * np.clip(1 - t / 3.5, 0.0, None), AT_REST, 5.0),
    # to a slower steady flow: slowing over [1, 2] s, losing 3 % over [2, 3]: flowing
    (lambda t: 0.1 + 0.2 * np.exp(-t / 0.5), FLOWING, 3.0),
    # slowing all along: still slowing when the longest observation ends, counted stopped
    (lambda t: 0.3 * np.exp(-t / 3.0), SLOWING, MAX_OBSERVATION),
])
def test_a_bed_still_slowing_is_observed_longer(monkeypatch, tmp_path, history, verdict, observed):
    monkeypatch.setattr(module_under_test, "ChuteRun", Decelerating)
    monkeypatch.setattr(Decelerating, "history", staticmethod(history))
    monkeypatch.setattr(Decelerating, "calls", [])
    trial = module_under_test.run_hstop_point(28.0, 12.0, run_dir=tmp_path)
    assert (trial.verdict, trial.observed) == (verdict, observed)
    assert trial.flowing == (verdict == FLOWING)
    # one run per window: 2 s, then lengthened (resumed) one second at a time
    assert Decelerating.calls == [(d, True) for d in np.arange(2.0, observed + 0.5, 1.0)]
    t = np.arange(1, round(observed / 0.01) + 1) * 0.01
    assert trial.mean_velocity == pytest.approx(np.mean(history(t)[t >= observed - VERDICT_WINDOW - 1e-9]))
