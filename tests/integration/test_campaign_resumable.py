"""A campaign is resumable: rows and profiles land per run, finished runs are skipped,
``only`` restricts the runs (in its order) and rejects unknown names, and a run another
campaign process holds is left to it."""
import fcntl
import math

import numpy as np
import pytest
from _chute_configs import SMALL
from _interrupt import die_when

from granular_slip import SimulationError, campaign
from granular_slip.analysis import steady
from granular_slip.analysis.steady import is_steady
from granular_slip.campaign import PRESETS, Preset, read_rows, run_campaign
from granular_slip.chute_run import lengthened

TINY = Preset(
    description="two small chutes for the tests",
    base={**SMALL, "run": {**SMALL["run"], "duration": 0.02, "averaging_window": 0.01, "settle_duration": 0.05}},
    variations=({"base": {"friction": 0.7}}, {"base": {"friction": 0.9}}),
)


@pytest.fixture
def tiny_preset(monkeypatch):
    monkeypatch.setitem(PRESETS, "tiny", TINY)
    return "tiny"


def test_rows_land_per_run_and_a_second_call_skips_them(tiny_preset, tmp_path):
    done = run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False)
    names = sorted(campaign.preset_configs(tiny_preset))
    assert sorted(done) == names
    rows = read_rows(tmp_path / "processed" / tiny_preset / "runs.csv")
    assert sorted(row["name"] for row in rows) == names
    assert sorted(row["mu_pw"] for row in rows) == [0.7, 0.9]
    for name in names:
        with np.load(tmp_path / "processed" / tiny_preset / "profiles" / f"{name}.npz") as profiles:
            assert profiles["velocity"].shape[1] == 2
        assert not (tmp_path / "runs" / tiny_preset / f"{name}.h5.checkpoint").exists()
    assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False) == []


def test_only_runs_the_named_runs(tiny_preset, tmp_path):
    first = sorted(campaign.preset_configs(tiny_preset))[0]
    assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False, only=[first]) == [first]
    rows = read_rows(tmp_path / "processed" / tiny_preset / "runs.csv")
    assert [row["name"] for row in rows] == [first]


def test_only_rejects_a_name_outside_the_preset(tiny_preset, tmp_path):
    with pytest.raises(ValueError, match="only: no_such_run not in preset 'tiny'"):
        run_campaign(tiny_preset, root=tmp_path, only=["no_such_run"])
    assert not (tmp_path / "processed").exists()


def test_a_run_another_process_holds_is_skipped(tiny_preset, tmp_path):
    first, second = sorted(campaign.preset_configs(tiny_preset))
    (tmp_path / "runs" / tiny_preset).mkdir(parents=True)
    with open(tmp_path / "runs" / tiny_preset / f"{first}.h5.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)  # as a second campaign process running it would
        assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False) == [second]
    rows = read_rows(tmp_path / "processed" / tiny_preset / "runs.csv")
    assert [row["name"] for row in rows] == [second]
    assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False) == [first]
    assert len(read_rows(tmp_path / "processed" / tiny_preset / "runs.csv")) == 2


@pytest.mark.parametrize("error, reason", [
    (SimulationError("step 12: runaway velocity of bodies [3]"), "step 12: runaway velocity of bodies [3]"),
    # any other error of one run (here one raised while lengthening it) fails that run alone
    (ValueError("chute.height = 0.2 is out of range"), "ValueError: chute.height = 0.2 is out of range"),
])
def test_a_failed_run_is_recorded_and_skipped_and_the_others_go_on(tiny_preset, tmp_path, monkeypatch, error, reason):
    failing = sorted(campaign.preset_configs(tiny_preset))[0]
    real = campaign.run_chute

    def run_chute(config, path, **kwargs):
        if path.endswith(f"{failing}.h5"):
            raise error
        return real(config, path, **kwargs)

    monkeypatch.setattr(campaign, "run_chute", run_chute)
    done = run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False)
    out = tmp_path / "processed" / tiny_preset
    assert failing not in done and len(done) == 1
    failures = read_rows(out / "failures.csv")
    assert [(row["name"], row["reason"]) for row in failures] == [(failing, reason)]
    assert failures[0]["run_id"] == campaign.preset_configs(tiny_preset)[failing].run_id()
    assert [row["name"] for row in read_rows(out / "runs.csv")] == done
    assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False) == []


def test_a_run_another_preset_made_with_the_same_configuration_is_taken_not_rerun(tiny_preset, tmp_path, monkeypatch):
    first = sorted(campaign.preset_configs(tiny_preset))[0]
    run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False, only=[first])
    # a preset holding the same two configurations: one is made, the other is not
    monkeypatch.setitem(PRESETS, "twin", Preset(description="the same runs", base=TINY.base,
                                               variations=TINY.variations))

    def no_simulation(*args, **kwargs):
        raise AssertionError("a shared run was simulated again")

    monkeypatch.setattr(campaign, "run_chute", no_simulation)
    adopted = campaign.adopt_shared_runs("twin", campaign.preset_configs("twin"), tmp_path)
    assert adopted == {first: tiny_preset}
    source, taken = (read_rows(tmp_path / "processed" / p / "runs.csv") for p in (tiny_preset, "twin"))
    assert taken == source
    assert ((tmp_path / "processed" / "twin" / "profiles" / f"{first}.npz").read_bytes()
            == (tmp_path / "processed" / tiny_preset / "profiles" / f"{first}.npz").read_bytes())
    assert campaign.adopt_shared_runs("twin", campaign.preset_configs("twin"), tmp_path) == {}


def test_text_columns_stay_text_when_they_look_like_numbers(tmp_path):
    path = tmp_path / "failures.csv"
    path.write_text("name,run_id,reason\n1e5,123456789012,7\n")
    assert read_rows(path) == [{"name": "1e5", "run_id": "123456789012", "reason": "7"}]



def test_rows_are_judged_steady_by_the_presets_bound(monkeypatch, tmp_path):
    # The tiny runs drift by 14-33 % over their window (energy 12-57 %), and their momentum
    # balance misses by 3-8 %, realisation by realisation (measured under two contact alerts).
    # The balance's bound is lifted so that the preset's velocity bound alone decides: under a
    # bound of 100 % (energy 200 %) both runs are steady, under the default 5 % neither.
    monkeypatch.setattr(steady, "MOMENTUM_BALANCE", 1.0)
    wide = Preset(description=TINY.description, base=TINY.base, variations=TINY.variations, velocity_drift_bound=1.0)
    monkeypatch.setitem(PRESETS, "wide", wide)
    run_campaign("wide", root=tmp_path, jobs=1, progress=False)
    rows = read_rows(tmp_path / "processed" / "wide" / "runs.csv")
    measures = [(row["velocity_drift"], row["energy_drift"], row["momentum_balance_error"], row["flowing"])
                for row in rows]
    assert [row["steady"] for row in rows] == [is_steady(*m, velocity_drift_bound=1.0) for m in measures]
    assert all(row["steady"] for row in rows) and not any(is_steady(*m) for m in measures)


def _window_extensions(row, preset):
    run = preset.base["run"]
    return round((row["duration"] - run["duration"]) / run["averaging_window"])


def test_an_unsteady_run_is_lengthened_window_by_window_and_ends_like_the_longer_run(monkeypatch, tmp_path):
    # the tiny runs still accelerate at the end (drift 20-33 % per window): not steady, each is
    # lengthened to the preset's limit unless it becomes steady on the way
    longer = Preset(description=TINY.description, base=TINY.base, variations=TINY.variations, max_extensions=2)
    monkeypatch.setitem(PRESETS, "longer", longer)
    run_campaign("longer", root=tmp_path, jobs=1, progress=False)
    rows = read_rows(tmp_path / "processed" / "longer" / "runs.csv")
    assert len(rows) == 2 and all(row["run_id"] == campaign.preset_configs("longer")[row["name"]].run_id()
                                  for row in rows)
    assert all(row["steady"] or _window_extensions(row, longer) == 2 for row in rows)
    assert any(_window_extensions(row, longer) > 0 for row in rows)
    for row in rows:  # the same numbers as a run of the lengthened configuration from the start
        config = campaign.preset_configs("longer")[row["name"]]
        config = lengthened(config, _window_extensions(row, longer) * config.run.averaging_window)
        summary = campaign.run_chute(config, str(tmp_path / "direct.h5"))
        for column in ("duration", "slip_number", "velocity_drift", "mu_w", "steps"):
            assert row[column] == summary[column], column


def test_a_row_left_unsteady_is_pending_when_the_preset_allows_more_windows(monkeypatch, tmp_path):
    monkeypatch.setitem(PRESETS, "tiny", TINY)
    run_campaign("tiny", root=tmp_path, jobs=1, progress=False)
    first = read_rows(tmp_path / "processed" / "tiny" / "runs.csv")
    assert [_window_extensions(row, TINY) for row in first] == [0, 0] and not any(row["steady"] for row in first)
    assert run_campaign("tiny", root=tmp_path, jobs=1, progress=False) == []
    one_more = Preset(description=TINY.description, base=TINY.base, variations=TINY.variations, max_extensions=1)
    monkeypatch.setitem(PRESETS, "tiny", one_more)
    assert sorted(run_campaign("tiny", root=tmp_path, jobs=1, progress=False)) == sorted(row["name"] for row in first)
    assert [_window_extensions(row, TINY) for row in read_rows(tmp_path / "processed" / "tiny" / "runs.csv")] == [1, 1]
    assert run_campaign("tiny", root=tmp_path, jobs=1, progress=False) == []


def test_counts_are_read_as_int_and_written_without_a_decimal_point(tmp_path):
    path = tmp_path / "runs.csv"
    campaign.write_rows(path, [{"name": "a", "seed": 0.0, "n_bodies": 611.0, "steps": 99, "mu_pw": 0.8}],
                        columns=("name", "seed", "n_bodies", "steps", "mu_pw"))
    assert path.read_text().splitlines()[1] == "a,0,611,99,0.8"
    (row,) = read_rows(path)
    assert [type(row[k]) for k in ("seed", "n_bodies", "steps", "mu_pw")] == [int, int, int, float]


def test_the_status_says_where_each_run_stands(monkeypatch, tmp_path):
    from granular_slip.chute_run import ChuteRun

    checkpointing = Preset(description=TINY.description, variations=TINY.variations,
                           base={**TINY.base, "run": {**TINY.base["run"], "checkpoint_interval": 100}})
    monkeypatch.setitem(PRESETS, "tiny", checkpointing)
    first, second = sorted(campaign.preset_configs("tiny"))

    def states():
        return {entry["name"]: entry["state"] for entry in campaign.campaign_status("tiny", root=tmp_path)}

    assert states() == {first: "pending", second: "pending"}
    run_dir = tmp_path / "runs" / "tiny"
    run_dir.mkdir(parents=True)
    # the process dies in the deposit, after its checkpoints at 100 and 200 steps
    die_when(ChuteRun(campaign.preset_configs("tiny")[first], run_dir / f"{first}.h5"),
             lambda run: run.sim.step_count >= 250)
    (entry,) = [e for e in campaign.campaign_status("tiny", root=tmp_path) if e["name"] == first]
    assert (entry["state"], entry["flow_time"]) == ("interrupted", 0.0)
    assert entry["wall_seconds"] > 0 and math.isnan(entry["remaining_seconds"])  # no rate before the flow
    assert entry["duration"] == campaign.preset_configs("tiny")[first].run.duration
    # this one dies 150 steps into the flow, after a checkpoint there
    die_when(ChuteRun(campaign.preset_configs("tiny")[second], run_dir / f"{second}.h5"),
             lambda run: run.phase == "flow" and run.sim.step_count - run.tilt_step >= 150)
    (entry,) = [e for e in campaign.campaign_status("tiny", root=tmp_path) if e["name"] == second]
    assert entry["state"] == "interrupted" and 0 < entry["flow_time"] < entry["duration"]
    rate = entry["wall_seconds"] / entry["flow_time"]  # wall seconds per simulated second, deposit included
    assert entry["remaining_seconds"] == pytest.approx(rate * (entry["duration"] - entry["flow_time"]), rel=1e-12)
    failures = tmp_path / "processed" / "tiny" / "failures.csv"
    failures.parent.mkdir(parents=True, exist_ok=True)
    campaign.write_rows(failures, [{"name": second, "run_id": campaign.preset_configs("tiny")[second].run_id(),
                                    "reason": "x"}], campaign.FAILURE_COLUMNS)
    (entry,) = [e for e in campaign.campaign_status("tiny", root=tmp_path) if e["name"] == second]
    assert entry["state"] == "failed" and math.isnan(entry["remaining_seconds"])  # it will not run on
    failures.unlink()
    with open(run_dir / f"{first}.h5.lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        assert states()[first] == "running"
    run_campaign("tiny", root=tmp_path, jobs=1, progress=False)
    status = campaign.campaign_status("tiny", root=tmp_path)
    rows = {row["name"]: row for row in read_rows(tmp_path / "processed" / "tiny" / "runs.csv")}
    assert [(e["state"], e["flow_time"], e["slip_number"], e["wall_seconds"]) for e in status] == [
        ("done", rows[name]["duration"], rows[name]["slip_number"], rows[name]["wall_seconds"])
        for name in (first, second)]
    assert all(math.isnan(e["remaining_seconds"]) for e in status)
    monkeypatch.setitem(PRESETS, "tiny", Preset(description=TINY.description, variations=TINY.variations,
                                                base=checkpointing.base, max_extensions=1))
    assert states() == {first: "to lengthen", second: "to lengthen"}  # neither tiny run is steady
    campaign.write_rows(tmp_path / "processed" / "tiny" / "failures.csv",
                        [{"name": second, "run_id": campaign.preset_configs("tiny")[second].run_id(), "reason": "x"}],
                        campaign.FAILURE_COLUMNS)
    assert states()[second] == "failed"


def test_a_run_left_by_another_version_of_the_preset_starts_over(tiny_preset, tmp_path):
    # its end state (or checkpoint) belongs to a configuration the preset no longer has
    from granular_slip.chute_run import end_state_path, run_chute
    from granular_slip.config import RunConfig

    first = sorted(campaign.preset_configs(tiny_preset))[0]
    config = campaign.preset_configs(tiny_preset)[first]
    run_path = tmp_path / "runs" / tiny_preset / f"{first}.h5"
    run_path.parent.mkdir(parents=True)
    data = config.to_dict()
    run_chute(RunConfig.from_dict({**data, "run": {**data["run"], "seed": 7}}), str(run_path))
    assert end_state_path(run_path).exists()
    assert run_campaign(tiny_preset, root=tmp_path, jobs=1, progress=False, only=[first]) == [first]
    (row,) = read_rows(tmp_path / "processed" / tiny_preset / "runs.csv")
    direct = run_chute(config, str(tmp_path / "direct.h5"))
    assert (row["run_id"], row["slip_number"], row["steps"]) == (config.run_id(), direct["slip_number"], direct["steps"])
