"""A complete run file is summarized again without running (the campaign records a run whose row was lost);
mu_w is the window's base traction ratio of every step; earlier windows of the file are summarized
as if the run had ended there (``granular-slip windows``)."""
import math

import numpy as np
import pytest
from _chute_configs import SMALL, write_config

from granular_slip.campaign import RESULT_COLUMNS, read_rows
from granular_slip.chute_run import PROFILE_ERROR_UNITS, SLIP_BATCHES, run_chute, summarize_run_file, window_summaries
from granular_slip.cli import main
from granular_slip.config import load_config
from granular_slip.io.runfile import load_run


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    directory = tmp_path_factory.mktemp("summary")
    config = load_config(write_config(directory))
    path = directory / "run.h5"
    summary = run_chute(config, path, progress=False)
    return config, path, summary


def test_summary_of_the_file_is_the_runs(finished):
    config, path, summary = finished
    before = load_run(path)
    again = summarize_run_file(config, path)
    for key in RESULT_COLUMNS:
        assert again[key] == summary[key] or (math.isnan(again[key]) and math.isnan(summary[key])), key
    after = load_run(path)
    assert after.provenance["git_commit"] == before.provenance["git_commit"]
    assert "summarized_by" in after.provenance
    np.testing.assert_array_equal(after.series["time"], before.series["time"])
    assert len(after.frames) == len(before.frames)
    assert after.wall == before.wall


def test_resume_of_a_complete_run_does_not_run_it_again(finished, monkeypatch):
    config, path, summary = finished
    import granular_slip.chute_run as module

    def refuse(*args, **kwargs):
        raise AssertionError("a complete run was started again")

    monkeypatch.setattr(module.ChuteRun, "execute", refuse)
    again = run_chute(config, path, resume=True)
    assert again["mu_w"] == summary["mu_w"] and again["v_slip"] == summary["v_slip"]


def test_mu_w_is_the_window_traction_ratio_of_every_step(finished):
    config, path, summary = finished
    series = load_run(path).series
    last = series["time"] >= series["time"][-1] - SMALL["run"]["averaging_window"] * (1 + 1e-9)
    ratio = np.mean(series["base_shear_stress"][last]) / np.mean(series["base_normal_stress"][last])
    assert summary["mu_w"] == pytest.approx(ratio, rel=1e-12)
    assert summary["momentum_balance_error"] == pytest.approx(abs(ratio / math.tan(math.radians(29.0)) - 1), rel=1e-12)


def test_a_file_of_another_run_is_refused(finished, tmp_path):
    config, path, _ = finished
    other = load_config(write_config(tmp_path, base={"friction": 0.9}))
    with pytest.raises(ValueError, match="not a complete run of run_id"):
        summarize_run_file(other, path)


def test_the_window_ending_with_the_run_is_its_summary(finished):
    config, path, summary = finished
    (last,) = window_summaries(config, path, config.run.averaging_window, [config.run.duration])
    for key in RESULT_COLUMNS:
        assert last[key] == summary[key] or (math.isnan(last[key]) and math.isnan(summary[key])), key


def test_earlier_windows_average_their_own_samples(finished):
    config, path, _ = finished
    run = load_run(path)
    time, velocity = np.asarray(run.series["time"]), np.asarray(run.series["mean_velocity"])
    ends = [0.04, 0.05, 0.06]
    for end, window in zip(ends, window_summaries(config, path, 0.01, ends)):
        inside = (time >= end - 0.01 - 1e-9) & (time <= end + 1e-9)
        assert window["window_end"] == end
        assert window["mean_velocity"] == pytest.approx(float(np.mean(velocity[inside])), rel=1e-12)


def test_slip_number_error_is_the_spread_of_the_windows_batches(finished):
    config, path, summary = finished
    window = config.run.averaging_window
    n_frames = round(window / config.run.sampling_interval)
    assert n_frames % SLIP_BATCHES == 0  # equal batches, each the frames of one shorter window
    batch = window / SLIP_BATCHES
    ends = [config.run.duration - window + (k + 1) * batch for k in range(SLIP_BATCHES)]
    slips = [part["slip_number"] for part in window_summaries(config, path, batch, ends)]
    expected = np.std(slips, ddof=1) / math.sqrt(SLIP_BATCHES)
    assert summary["slip_number_sem"] == pytest.approx(expected, rel=1e-12)
    assert 0 < summary["slip_number_sem"] < abs(summary["slip_number"])


def test_profile_errors_are_the_spread_of_the_windows_batches(finished):
    config, path, _ = finished
    profiles = load_run(path).profiles
    window = config.run.averaging_window
    batch = window / SLIP_BATCHES
    ends = [config.run.duration - window + (k + 1) * batch for k in range(SLIP_BATCHES)]
    parts = [part["_profiles"] for part in window_summaries(config, path, batch, ends)]
    # a window's slabs reach 2 d above its highest grain, so a batch alone may have fewer slabs
    # than the window, whose grid its error uses: the slabs up to the lowest top are the same
    n = min(part.grid.n_slabs for part in parts)
    assert n >= profiles["y"].size - 1  # the highest grain of a batch is within a slab of the window's
    for name in ("solid_fraction", "velocity", "stress", "syy_over_sxx"):
        batches = np.stack([getattr(part, name)[:n] for part in parts])
        expected = np.std(batches, axis=0, ddof=1) / math.sqrt(SLIP_BATCHES)
        np.testing.assert_allclose(profiles[f"{name}_sem"][:n], expected, rtol=1e-12, atol=0, err_msg=name)
    assert set(PROFILE_ERROR_UNITS) <= set(profiles)
    inside = profiles["solid_fraction"] > 0.3
    stress, error = profiles["stress"][inside, 1, 1], profiles["stress_sem"][inside, 1, 1]
    assert np.all((error > 0) & (error < stress))  # a real spread, smaller than the stress itself


def test_a_window_of_fewer_frames_than_batches_has_no_errors(finished):
    config, path, _ = finished
    short = (SLIP_BATCHES - 1) * config.run.sampling_interval
    (summary,) = window_summaries(config, path, short, [config.run.duration])
    assert math.isfinite(summary["slip_number"]) and math.isnan(summary["slip_number_sem"])
    profiles = summary["_profiles"]
    for name, error in summary["_profile_sem"].items():
        assert error.shape == np.shape(getattr(profiles, name.removesuffix("_sem"))) and np.all(np.isnan(error)), name


def test_windows_outside_the_frames_are_refused(finished):
    config, path, _ = finished
    with pytest.raises(ValueError, match=r"must lie in the run .* every sample: \[0\.030"):
        window_summaries(config, path, 0.01, [0.035])  # frames start at 0.03 s: the window would reach before
    with pytest.raises(ValueError, match="must lie in the run"):
        window_summaries(config, path, 0.01, [0.07])


def test_windows_command_writes_the_table(finished, tmp_path):
    config, path, summary = finished
    output = tmp_path / "windows.csv"
    assert main(["windows", str(path), "--window", "0.01", "--every", "0.01", "-o", str(output)]) == 0
    rows = read_rows(output)
    assert [row["window_end"] for row in rows] == pytest.approx([0.04, 0.05, 0.06])
    (last,) = window_summaries(config, path, 0.01, [0.06])
    assert rows[-1]["slip_number"] == last["slip_number"] and rows[-1]["slip_number_sem"] == last["slip_number_sem"]
    assert main(["windows", str(path), "--window", "0.05"]) == 2  # longer than the frames


def test_windows_before_the_averaging_window_are_read_from_the_snapshots(finished):
    config, path, _ = finished
    run = load_run(path)
    flow = [frame.time - run.frames[0].time for frame in run.frames]
    end = config.run.duration - config.run.averaging_window
    width = 2 * config.run.snapshot_interval
    # the snapshots alone do not hold every sample of a window before the averaging window
    with pytest.raises(ValueError, match="where its frames hold every sample"):
        window_summaries(config, path, width, [end])
    (early,) = window_summaries(config, path, width, [end], every_sample=False)
    inside = [t for t in flow if end - width + 1e-9 < t <= end + 1e-9]
    assert early["window_frames"] == len(inside) >= 2
    assert math.isfinite(early["slip_number"]) and early["window_end"] == end
