"""A complete run file is summarized again without running (the campaign records a run whose row was lost);
mu_w is the window's base traction ratio of every step."""
import math

import numpy as np
import pytest
from _chute_configs import SMALL, write_config

from granular_slip.campaign import RESULT_COLUMNS
from granular_slip.chute_run import run_chute, summarize_run_file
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
